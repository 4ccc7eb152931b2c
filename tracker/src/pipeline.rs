//! From a grid path to a smooth path and a simulated run along it: what `twinstar plan
//! --smooth --track` and `twinstar bench --smooth` do with every path.

use crate::clearance::{Obstacles, Point};
use crate::follow::{Tracking, follow};
use crate::keypoints::key_points;
use crate::robot::Robot;
use crate::smooth::{CornerKind, Limits, SAMPLE_SPACING, Smoothed, smooth};
use shared::{Cell, Grid};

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
}

/// Smooths `path` (planned on the map inflated by the robot's radius) against the real
/// obstacles of `grid`, and simulates the robot when `track` is set.
pub fn run(grid: &Grid, path: &[Cell], robot: &Robot, track: bool) -> Outcome {
    let Some(&first) = path.first() else {
        return Outcome {
            key_points: Vec::new(),
            smooth: Smoothed::default(),
            tracking: None,
            tracking_polyline: None,
        };
    };
    let obstacles = Obstacles::on(grid, grid.terrain(first));
    let radius = robot.radius_cells();
    let limits = Limits {
        radius,
        max_curvature: robot.max_curvature_cells(),
    };
    let mut keys = key_points(path, &obstacles, &[radius + KEY_POINT_MARGIN, radius]);
    let mut smoothed = smooth(&keys, &obstacles, limits);
    // A corner with too little room for the curvature limit: try other key points there,
    // while that leaves fewer such corners.
    while !smoothed.valid
        && let Some(merged) = merge_sharp_pair(&keys, &smoothed, &obstacles, radius)
    {
        let candidate = smooth(&merged, &obstacles, limits);
        if sharp_count(&candidate) >= sharp_count(&smoothed) {
            break;
        }
        keys = merged;
        smoothed = candidate;
    }
    let (tracking, tracking_polyline) = if track {
        (
            Some(follow(&smoothed.samples, robot)),
            Some(follow(&polyline_samples(&keys), robot)),
        )
    } else {
        (None, None)
    };
    Outcome {
        key_points: keys.iter().map(|p| [p.x, p.y]).collect(),
        smooth: smoothed,
        tracking,
        tracking_polyline,
    }
}

fn sharp_count(s: &Smoothed) -> usize {
    s.corners
        .iter()
        .filter(|c| c.kind == CornerKind::Sharp)
        .count()
}

/// Another key-point path around the first sharp corner that can have one: without that
/// key point, or with it and a neighbour replaced by the point where the legs around them
/// meet; the new segments must be free for the robot.
fn merge_sharp_pair(
    keys: &[Point],
    smoothed: &Smoothed,
    obstacles: &Obstacles<'_>,
    radius: f64,
) -> Option<Vec<Point>> {
    let sharp: Vec<usize> = (1..keys.len().saturating_sub(1))
        .filter(|&i| {
            smoothed
                .corners
                .iter()
                .any(|c| c.kind == CornerKind::Sharp && c.at == [keys[i].x, keys[i].y])
        })
        .collect();
    for &i in &sharp {
        // Drop the key point, if the robot fits past it (without the margin).
        if obstacles.segment_is_free(keys[i - 1], keys[i + 1], radius) {
            let mut fewer = keys.to_vec();
            fewer.remove(i);
            return Some(fewer);
        }
        for (a, b) in [(i, i + 1), (i - 1, i)] {
            // Corners a and b (key indices) become one: legs (a-1 -> a) and (b -> b+1).
            if a == 0 || b + 1 >= keys.len() {
                continue;
            }
            let Some(meet) = intersect(keys[a - 1], keys[a], keys[b + 1], keys[b]) else {
                continue;
            };
            if obstacles.segment_is_free(keys[a - 1], meet, radius)
                && obstacles.segment_is_free(meet, keys[b + 1], radius)
            {
                let mut merged = keys[..a].to_vec();
                merged.push(meet);
                merged.extend_from_slice(&keys[b + 1..]);
                return Some(merged);
            }
        }
    }
    None
}

/// Where the ray from `p0` through `p1` meets the ray from `q0` through `q1`, if ahead of
/// both.
fn intersect(p0: Point, p1: Point, q0: Point, q1: Point) -> Option<Point> {
    let (d, e) = (p1 - p0, q1 - q0);
    let denominator = d.perp(&e);
    if denominator.abs() < 1e-12 {
        return None;
    }
    let t = (q0 - p0).perp(&e) / denominator;
    let u = (q0 - p0).perp(&d) / denominator;
    (t >= 1.0 && u >= 1.0).then(|| p0 + d * t)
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
