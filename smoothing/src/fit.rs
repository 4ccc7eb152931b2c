//! Which curve fits each corner of a key-point path: the tangent length each corner may
//! take of its two segments, and the largest curve within it that the robot can turn, that
//! clears the obstacles and (on costs) keeps to them.

use crate::clearance::{Obstacles, Point};
use crate::corner::{Corner, Profile, unit_profile};
use crate::costs::CostAware;
use crate::smooth::{
    CHECK_SPACING, CornerKind, CornerReport, Limits, Piece, SHRINK, collision_free,
};

/// Deflection at each interior key point (0 where the path runs straight on).
fn corner_deflections(keys: &[Point]) -> Vec<f64> {
    keys.windows(3)
        .map(|w| {
            let (a, b) = (w[1] - w[0], w[2] - w[1]);
            let angle = a.angle(&b);
            if angle < 1e-9 { 0.0 } else { angle }
        })
        .collect()
}

/// Tangent length a corner that needs `mine` may use on a segment of `length`: all of an
/// end segment; of one it shares with a corner that needs `theirs` (`first`: this corner
/// comes first, which breaks ties), half, unless one of the two needs more, in which case
/// each gets its need and half the slack; where the two needs do not fit, the smaller is
/// met and the other corner gets the rest. The two shares never overlap, and never exceed
/// the segment: a curve is only ever tried where it fits, so the work of a corner is
/// bounded by its segments whatever the curvature limit.
fn segment_share(length: f64, mine: f64, other: Option<(f64, bool)>) -> f64 {
    let Some((theirs, first)) = other else {
        return length;
    };
    let slack = length - mine - theirs;
    let share = if mine <= length / 2.0 && theirs <= length / 2.0 {
        length / 2.0
    } else if slack >= 0.0 {
        mine + slack / 2.0
    } else if mine < theirs || (mine == theirs && first) {
        mine
    } else {
        length - theirs
    };
    share.clamp(0.0, length)
}

/// What became of one interior key point.
pub(crate) struct Planned {
    /// The curve, if one fits.
    pub(crate) curve: Option<Corner>,
    /// `None` where the path runs straight on.
    pub(crate) report: Option<CornerReport>,
}

/// The curve at each interior key point, where one fits.
pub(crate) fn plan_corners(
    keys: &[Point],
    obstacles: &Obstacles<'_>,
    limits: Limits,
    costs: Option<&CostAware<'_>>,
) -> Vec<Planned> {
    let lengths: Vec<f64> = keys.windows(2).map(|w| (w[1] - w[0]).norm()).collect();
    let deflections = corner_deflections(keys);
    let n = deflections.len();
    let units: Vec<Option<Profile>> = deflections
        .iter()
        .map(|&d| (d > 0.0).then(|| unit_profile(d)))
        .collect();
    // Peak curvature at unit radius (computed numerically, so once per corner).
    let unit_peaks: Vec<f64> = units
        .iter()
        .map(|u| u.map_or(0.0, |u| u.peak_curvature()))
        .collect();
    let needed: Vec<f64> = (0..n)
        .map(|i| unit_peaks[i] / limits.max_curvature * (deflections[i] / 2.0).tan())
        .collect();
    let share = |segment: usize, me: usize, other: Option<usize>| {
        segment_share(
            lengths[segment],
            needed[me],
            other.map(|o| (needed[o], me < o)),
        )
    };
    (0..n)
        .map(|i| {
            let Some(unit) = units[i] else {
                return Planned {
                    curve: None,
                    report: None,
                };
            };
            let before = share(i, i, i.checked_sub(1).filter(|&p| units[p].is_some()));
            let after = share(
                i + 1,
                i,
                (i + 1 < n && units[i + 1].is_some()).then_some(i + 1),
            );
            let half_angle_tan = (deflections[i] / 2.0).tan();
            let mut radius = before.min(after).max(0.0) / half_angle_tan;
            let min_radius = unit_peaks[i] / limits.max_curvature;
            let incoming = (keys[i + 1] - keys[i]).normalize();
            let outgoing = (keys[i + 2] - keys[i + 1]).normalize();
            let beta = match unit {
                Profile::Piecewise { beta, .. } => Some(beta),
                Profile::Symmetric { .. } => None,
            };
            let report = CornerReport {
                at: [keys[i + 1].x, keys[i + 1].y],
                deflection_deg: deflections[i].to_degrees(),
                kind: CornerKind::Sharp,
                radius: 0.0,
                arc_radius: None,
                beta: None,
                peak_curvature: None,
                problem: Some(
                    "no curve fits: the neighbouring segments are too short for the curvature \
                     limit, or every curve that fits collides"
                        .to_string(),
                ),
            };
            // The largest curve that fits and keeps to the costs; or the largest that fits.
            let keeps_to_costs = |corner: &Corner| {
                costs.is_none_or(|costs| {
                    let curve: Vec<Point> = Piece::Curve(*corner)
                        .poses(CHECK_SPACING)
                        .iter()
                        .map(|p| p.position)
                        .collect();
                    let t = corner.tangent_length();
                    let at = keys[i + 1];
                    costs.allows_curve(&curve, &[at - incoming * t, at, at + outgoing * t])
                })
            };
            let mut fitting = None;
            while radius >= min_radius {
                let corner = Corner::new(keys[i + 1], incoming, outgoing, unit.with_radius(radius));
                if collision_free(&[Piece::Curve(corner)], obstacles, limits.radius) {
                    if keeps_to_costs(&corner) {
                        fitting = Some((corner, radius));
                        break;
                    }
                    fitting.get_or_insert((corner, radius));
                }
                radius *= SHRINK;
            }
            match fitting {
                Some((corner, radius)) => Planned {
                    curve: Some(corner),
                    report: Some(CornerReport {
                        kind: if beta.is_some() {
                            CornerKind::Piecewise
                        } else {
                            CornerKind::Polynomial
                        },
                        radius,
                        arc_radius: beta.map(|b| Profile::arc_radius(radius, b)),
                        beta,
                        peak_curvature: Some(unit_peaks[i] / radius),
                        problem: None,
                        ..report
                    }),
                },
                None => Planned {
                    curve: None,
                    report: Some(report),
                },
            }
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_share_never_exceeds_its_segment() {
        assert_eq!(segment_share(2.0, 40.0, Some((40.0, true))), 2.0);
        assert_eq!(segment_share(2.0, 40.0, Some((1.0, true))), 1.0);
        assert_eq!(segment_share(2.0, 0.5, None), 2.0);
        assert_eq!(segment_share(2.0, 0.5, Some((0.5, false))), 1.0);
    }
}
