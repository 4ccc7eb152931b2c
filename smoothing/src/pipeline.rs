//! From a grid path to a smooth path and a simulated run along it: what `twinstar plan
//! --smooth --track` and `twinstar bench --smooth` do with every path.

use crate::Robot;
use crate::clearance::{Obstacles, Point};
use crate::costs::{CostAware, SmoothCosts};
use crate::follow::{Tracking, follow};
use crate::keypoints::key_points;
use crate::repair::repair;
use crate::smooth::{CornerKind, Limits, SAMPLE_SPACING, Smoothed, smooth_on_costs};
use search::{Cell, Grid};
use std::time::Instant;

/// Extra clearance (cells) asked of the key-point segments beyond the robot's radius, so that
/// rounding a corner, which cuts inside it, has room. Where no segment longer than one step
/// has it, the radius alone is asked.
pub const KEY_POINT_MARGIN: f64 = 0.5;

/// What the pipeline made of one grid path.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Outcome {
    pub key_points: Vec<[f64; 2]>,
    pub smooth: Smoothed,
    /// Following the smooth path, and following the key-point polyline with the same
    /// controller, for comparison (when asked for).
    pub tracking: Option<Tracking>,
    pub tracking_polyline: Option<Tracking>,
    /// On costs: the path's cost integral before and after smoothing.
    pub costs: Option<SmoothCosts>,
}

/// Smooths `path` (planned on the map inflated by the robot's radius) against the real
/// obstacles of `grid`, keeping to `costs` when given, and simulates the robot when `track`
/// is set.
pub fn run(
    grid: &Grid,
    path: &[Cell],
    robot: &Robot,
    track: bool,
    costs: Option<CostAware<'_>>,
) -> Outcome {
    run_by(grid, path, robot, track, costs, None).expect("a run without a deadline finishes")
}

/// [`run`], given up (`None`) once `deadline` has passed: it is looked at between the
/// stages (key points, smoothing, repair, each simulated run), each bounded by the path's
/// length.
pub fn run_by(
    grid: &Grid,
    path: &[Cell],
    robot: &Robot,
    track: bool,
    costs: Option<CostAware<'_>>,
    deadline: Option<Instant>,
) -> Option<Outcome> {
    let in_time = || deadline.is_none_or(|at| Instant::now() < at).then_some(());
    let Some(&first) = path.first() else {
        return Some(Outcome {
            key_points: Vec::new(),
            smooth: Smoothed::default(),
            tracking: None,
            tracking_polyline: None,
            costs: None,
        });
    };
    let obstacles = Obstacles::on(grid, grid.terrain(first));
    let radius = robot.radius_cells();
    let limits = Limits {
        radius,
        max_curvature: robot.max_curvature_cells(),
    };
    let radii = [radius + KEY_POINT_MARGIN, radius];
    let mut keys = key_points(path, &obstacles, &radii, costs.as_ref());
    in_time()?;
    let mut smoothed = smooth_on_costs(&keys, &obstacles, limits, costs.as_ref());
    // Most paths smooth as they are; the others get other key points where a corner has no
    // room, and are smoothed again.
    if smoothed.corners.iter().any(|c| c.kind == CornerKind::Sharp) {
        in_time()?;
        keys = repair(keys, &obstacles, limits);
        in_time()?;
        smoothed = smooth_on_costs(&keys, &obstacles, limits, costs.as_ref());
    }
    let (tracking, tracking_polyline) = if track {
        in_time()?;
        let smooth = follow(&smoothed.samples, robot);
        in_time()?;
        (Some(smooth), Some(follow(&polyline_samples(&keys), robot)))
    } else {
        (None, None)
    };
    let costs = costs.map(|costs| SmoothCosts {
        grid_path: costs.cells(path),
        key_points: costs.polyline(&keys),
        smooth: costs.along(smoothed.samples.iter().map(|s| Point::new(s[0], s[1]))),
    });
    Some(Outcome {
        key_points: keys.iter().map(|p| [p.x, p.y]).collect(),
        smooth: smoothed,
        tracking,
        tracking_polyline,
        costs,
    })
}

/// The key-point polyline as samples (curvature 0; the heading jumps at each key point).
pub fn polyline_samples(keys: &[Point]) -> Vec<[f64; 4]> {
    let mut samples: Vec<[f64; 4]> = Vec::new();
    for pair in keys.windows(2) {
        let d = pair[1] - pair[0];
        let heading = d.y.atan2(d.x);
        let steps = (d.norm() / SAMPLE_SPACING).ceil().max(1.0) as usize;
        let skip = usize::from(!samples.is_empty());
        samples.extend((skip..=steps).map(|i| {
            let p = pair[0] + d * (i as f64 / steps as f64);
            [p.x, p.y, heading, 0.0]
        }));
    }
    samples
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A run that has time gives [`run`]'s outcome; one whose deadline has passed is given
    /// up at the first look, and no path needs no time.
    #[test]
    fn a_run_past_its_deadline_is_given_up() {
        let grid = Grid::new(40, 40).unwrap();
        let path: Vec<Cell> = (0..30)
            .map(|x| Cell::new(x, 5))
            .chain((6..30).map(|y| Cell::new(29, y)))
            .collect();
        let robot = Robot::default();
        let whole = run(&grid, &path, &robot, true, None);
        let later = Instant::now() + std::time::Duration::from_secs(3600);
        let in_time = run_by(&grid, &path, &robot, true, None, Some(later));
        assert_eq!(in_time.as_ref(), Some(&whole));
        let passed = Some(Instant::now());
        assert_eq!(run_by(&grid, &path, &robot, true, None, passed), None);
        assert!(run_by(&grid, &[], &robot, true, None, passed).is_some());
    }
}
