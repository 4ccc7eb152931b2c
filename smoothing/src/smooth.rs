//! The smooth path: straight segments between key points, joined at each key point by a
//! polar-polynomial corner as large as the neighbouring segments allow, no tighter than the
//! robot can turn, and checked against the obstacles.

use crate::clearance::{Obstacles, Point};
use crate::corner::{Corner, Pose};
use crate::costs::CostAware;
use crate::fit::plan_corners;

/// Spacing of the samples handed out (cells).
pub const SAMPLE_SPACING: f64 = 0.1;
/// Spacing of the samples the collision check uses (cells); the check widens the disc by
/// this much, so nothing between two samples is missed.
pub const CHECK_SPACING: f64 = 0.02;
/// Largest heading change where two pieces of a valid path meet (radians; rounding only).
pub const HEADING_TOLERANCE: f64 = 1e-6;
/// Each shrink step of a corner that collides.
pub(crate) const SHRINK: f64 = 0.8;

/// What the smoother must respect, in cells.
#[derive(Debug, Clone, Copy)]
pub struct Limits {
    pub radius: f64,
    pub max_curvature: f64,
}

/// The form a corner took.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum CornerKind {
    /// Eq. (9).
    Polynomial,
    /// Eqs. (11)-(12).
    Piecewise,
    /// No curve fits: the key point is kept as a sharp vertex, and the path is not valid.
    Sharp,
}

/// One corner of the result.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct CornerReport {
    pub at: [f64; 2],
    pub deflection_deg: f64,
    pub kind: CornerKind,
    /// `R`: radius of the circle tangent to both legs (cells); 0 for a sharp corner.
    pub radius: f64,
    /// `R_b` and `β` of a piecewise corner.
    pub arc_radius: Option<f64>,
    pub beta: Option<f64>,
    /// Of the curve (`None` for a sharp corner, whose curvature is unbounded).
    pub peak_curvature: Option<f64>,
    /// Why the corner is sharp.
    pub problem: Option<String>,
}

/// A smoothed path.
#[derive(Debug, Clone, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Smoothed {
    /// `[x, y, heading, curvature]` in cell units, at most [`SAMPLE_SPACING`] apart.
    pub samples: Vec<[f64; 4]>,
    pub corners: Vec<CornerReport>,
    pub length_polyline: f64,
    pub length: f64,
    pub peak_curvature: f64,
    /// Largest curvature jump where two pieces meet (0 for a G2 path, up to rounding).
    pub max_curvature_jump: f64,
    /// Largest heading change where two pieces meet (radians): 0 for a G1 path, up to
    /// rounding; a sharp corner's deflection otherwise.
    pub max_heading_jump: f64,
    /// Smallest distance from the path to an obstacle (cells), searched up to 5 cells out.
    pub min_clearance: f64,
    /// Curvature-continuous, within the curvature limit and collision free.
    pub valid: bool,
}

#[derive(Debug, Clone, Copy)]
pub(crate) enum Piece {
    Line(Point, Point),
    Curve(Corner),
}

impl Piece {
    fn length(&self) -> f64 {
        match self {
            Piece::Line(a, b) => (b - a).norm(),
            Piece::Curve(c) => c.length,
        }
    }

    /// Poses at least every `spacing` along the piece, ends included.
    pub(crate) fn poses(&self, spacing: f64) -> Vec<Pose> {
        let steps = (self.length() / spacing).ceil().max(1.0) as usize;
        match *self {
            Piece::Line(a, b) => {
                let d = b - a;
                let heading = d.y.atan2(d.x);
                (0..=steps)
                    .map(|i| Pose {
                        position: a + d * (i as f64 / steps as f64),
                        heading,
                        curvature: 0.0,
                    })
                    .collect()
            }
            Piece::Curve(corner) => {
                // φ is not proportional to arc length; twice the steps keeps every gap
                // under the spacing (the speed |dp/dφ| varies by far less than 2x).
                let steps = 2 * steps;
                let sweep = corner.profile.sweep();
                (0..=steps)
                    .map(|i| corner.pose(sweep * i as f64 / steps as f64))
                    .collect()
            }
        }
    }
}

/// Smooths the polyline through `keys`.
pub fn smooth(keys: &[Point], obstacles: &Obstacles<'_>, limits: Limits) -> Smoothed {
    smooth_on_costs(keys, obstacles, limits, None)
}

/// [`smooth`], each corner's curve held to `costs` when given: of the curves that fit, the
/// largest whose cost is no more than the corner it rounds (within the tolerance), or the
/// largest that fits when none is.
pub fn smooth_on_costs(
    keys: &[Point],
    obstacles: &Obstacles<'_>,
    limits: Limits,
    costs: Option<&CostAware<'_>>,
) -> Smoothed {
    let Some(&first) = keys.first() else {
        return Smoothed::default();
    };
    let corners = plan_corners(keys, obstacles, limits, costs);
    let mut pieces = Vec::new();
    let mut from = first;
    for (i, planned) in corners.iter().enumerate() {
        match &planned.curve {
            Some(c) => {
                let t = c.tangent_length();
                let incoming = (keys[i + 1] - keys[i]).normalize();
                let outgoing = (keys[i + 2] - keys[i + 1]).normalize();
                pieces.push(Piece::Line(from, keys[i + 1] - incoming * t));
                pieces.push(Piece::Curve(*c));
                from = keys[i + 1] + outgoing * t;
            }
            None => {
                pieces.push(Piece::Line(from, keys[i + 1]));
                from = keys[i + 1];
            }
        }
    }
    if let Some(&last) = keys.last() {
        pieces.push(Piece::Line(from, last));
    }
    let pieces: Vec<Piece> = pieces.into_iter().filter(|p| p.length() > 1e-12).collect();

    let mut samples: Vec<[f64; 4]> = Vec::new();
    let mut max_jump: f64 = 0.0;
    let mut max_heading_jump: f64 = 0.0;
    let mut previous_end: Option<Pose> = None;
    for piece in &pieces {
        let poses = piece.poses(SAMPLE_SPACING);
        if let (Some(end), Some(start)) = (previous_end, poses.first()) {
            max_jump = max_jump.max((end.curvature - start.curvature).abs());
            let turn = (start.heading - end.heading).rem_euclid(std::f64::consts::TAU);
            max_heading_jump = max_heading_jump.max(turn.min(std::f64::consts::TAU - turn));
        }
        previous_end = poses.last().copied();
        let skip = usize::from(!samples.is_empty());
        samples.extend(
            poses
                .iter()
                .skip(skip)
                .map(|p| [p.position.x, p.position.y, p.heading, p.curvature]),
        );
    }
    let reports: Vec<CornerReport> = corners.into_iter().filter_map(|c| c.report).collect();
    let peak_curvature = samples.iter().map(|s| s[3].abs()).fold(0.0, f64::max);
    let reach = limits.radius + 5.0;
    let min_clearance = samples
        .iter()
        .map(|s| Point::new(s[0], s[1]))
        .chain(std::iter::once(first))
        .map(|p| obstacles.clearance(p, reach))
        .fold(reach, f64::min);
    let all_fit = reports.iter().all(|r| r.kind != CornerKind::Sharp);
    Smoothed {
        // Folded from +0: `sum` of no pieces is -0, which prints as `-0.000`.
        length_polyline: keys
            .windows(2)
            .map(|w| (w[1] - w[0]).norm())
            .fold(0.0, |a, b| a + b),
        length: pieces.iter().map(Piece::length).fold(0.0, |a, b| a + b),
        valid: all_fit
            && max_heading_jump <= HEADING_TOLERANCE
            && peak_curvature <= limits.max_curvature * (1.0 + 1e-9)
            && collision_free(&pieces, obstacles, limits.radius),
        samples,
        corners: reports,
        peak_curvature,
        max_curvature_jump: max_jump,
        max_heading_jump,
        min_clearance,
    }
}

/// For each interior key point of `keys`, whether its corner is sharp (no curve fits). A
/// corner depends only on the two key points either side of it, so this may be asked of a
/// window of a longer path.
pub fn sharp_corners(keys: &[Point], obstacles: &Obstacles<'_>, limits: Limits) -> Vec<bool> {
    plan_corners(keys, obstacles, limits, None)
        .iter()
        .map(|p| {
            p.report
                .as_ref()
                .is_some_and(|r| r.kind == CornerKind::Sharp)
        })
        .collect()
}

/// The disc slides along every piece without touching an obstacle. Samples are
/// [`CHECK_SPACING`] apart and the disc is widened by that much, which covers every point
/// between two samples (a chord's points are within half the spacing of a sample, and the
/// curves bend too little over 0.02 cells to add more).
pub(crate) fn collision_free(pieces: &[Piece], obstacles: &Obstacles<'_>, radius: f64) -> bool {
    pieces.iter().all(|piece| match piece {
        Piece::Line(a, b) => obstacles.segment_is_free(*a, *b, radius),
        Piece::Curve(_) => piece
            .poses(CHECK_SPACING)
            .iter()
            .all(|p| obstacles.disc_is_free(p.position, radius + CHECK_SPACING)),
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use search::{Cell, Grid};

    fn open(size: u32) -> Grid {
        Grid::new(size, size).unwrap()
    }

    /// `keys` smoothed on an empty `size` x `size` map for a robot of one cell's radius.
    fn smooth_on_open(size: u32, keys: &[Point], max_curvature: f64) -> Smoothed {
        let limits = Limits {
            radius: 1.0,
            max_curvature,
        };
        smooth(keys, &Obstacles::new(&open(size)), limits)
    }

    /// Two legs of 25 cells at a right angle, for a robot of one cell's radius.
    fn right_angle(max_curvature: f64) -> ([Point; 3], Limits) {
        let keys = [
            Point::new(5.5, 5.5),
            Point::new(30.5, 5.5),
            Point::new(30.5, 30.5),
        ];
        let limits = Limits {
            radius: 1.0,
            max_curvature,
        };
        (keys, limits)
    }

    #[test]
    fn a_right_angle_on_an_open_map_is_one_g2_polynomial_corner() {
        let grid = open(40);
        let obstacles = Obstacles::new(&grid);
        let (keys, limits) = right_angle(0.5);
        let s = smooth(&keys, &obstacles, limits);
        assert!(s.valid);
        assert_eq!(s.corners.len(), 1);
        assert_eq!(s.corners[0].kind, CornerKind::Polynomial);
        assert!(s.peak_curvature <= 0.5);
        assert!(s.max_curvature_jump < 1e-6 * limits.max_curvature);
        assert!(s.max_heading_jump < HEADING_TOLERANCE);
        assert!(s.length < s.length_polyline);
        for pair in s.samples.windows(2) {
            let gap = (pair[1][0] - pair[0][0]).hypot(pair[1][1] - pair[0][1]);
            assert!(gap <= SAMPLE_SPACING + 1e-9, "gap {gap}");
        }
        let last = s.samples.last().unwrap();
        assert!((last[0] - 30.5).abs() < 1e-9 && (last[1] - 30.5).abs() < 1e-9);
    }

    #[test]
    fn a_hairpin_uses_the_piecewise_form() {
        let keys = [
            Point::new(5.5, 5.5),
            Point::new(40.5, 5.5),
            Point::new(10.5, 25.5),
        ];
        let s = smooth_on_open(60, &keys, 0.5);
        assert!(s.valid, "{:?}", s.corners);
        assert_eq!(s.corners[0].kind, CornerKind::Piecewise);
        assert!(s.corners[0].beta.is_some());
    }

    /// A corner that would need more room than its segments give (curvature limit) is
    /// reported as sharp and the path is not valid.
    #[test]
    fn a_corner_without_room_is_reported_not_hidden() {
        let keys = [
            Point::new(5.5, 5.5),
            Point::new(7.5, 5.5),
            Point::new(7.5, 7.5),
        ];
        let s = smooth_on_open(40, &keys, 0.1);
        assert!(!s.valid);
        assert_eq!(s.corners[0].kind, CornerKind::Sharp);
        assert!(s.corners[0].problem.is_some());
    }

    /// Two corners on a segment too short for either (a jog): neither curve may take more
    /// of the segment than it has. Taking more overlapped the curves and, with a tight
    /// limit, sampled curves thousands of cells long (a minute on a 64 x 48 map).
    #[test]
    fn corners_on_a_short_segment_never_take_more_than_it_has() {
        let keys = [
            Point::new(5.5, 5.5),
            Point::new(30.5, 5.5),
            Point::new(30.5, 7.5),
            Point::new(55.5, 7.5),
        ];
        for max_curvature in [0.5, 0.05, 5e-5] {
            let s = smooth_on_open(60, &keys, max_curvature);
            assert!(
                s.length <= s.length_polyline + 1e-9,
                "limit {max_curvature}: smooth {} > polyline {}",
                s.length,
                s.length_polyline
            );
            let short = (keys[2] - keys[1]).norm();
            let taken: f64 = s
                .corners
                .iter()
                .map(|c| c.radius * (c.deflection_deg.to_radians() / 2.0).tan())
                .sum();
            assert!(
                taken <= short + 1e-9,
                "limit {max_curvature}: corners take {taken} of {short}"
            );
        }
    }

    /// An obstacle inside the turn makes the corner shrink until it clears it.
    #[test]
    fn a_corner_shrinks_to_clear_an_obstacle() {
        let mut grid = open(40);
        grid.set_passable(Cell::new(24, 11), false);
        let obstacles = Obstacles::new(&grid);
        let (keys, limits) = right_angle(2.0);
        let free = smooth(&keys, &Obstacles::new(&open(40)), limits);
        let s = smooth(&keys, &obstacles, limits);
        assert!(s.valid);
        assert!(s.corners[0].radius < free.corners[0].radius);
        assert!(s.min_clearance >= limits.radius);
    }
}
