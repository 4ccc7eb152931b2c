//! A differential-drive (unicycle) robot following a sampled path.
//!
//! Controller: a kinematic path-following law in the path's Frenet frame with curvature
//! feed-forward, `ω = v (κ_ref - k_d d - k_θ sin θ_e)`, where `d` is the signed lateral
//! offset (positive to the left of the path) and `θ_e` the heading error. Linearised in arc
//! length it gives `d'' + k_θ d' + k_d d = 0`: with `k_d = 1/L²` and `k_θ = 2/L` the error
//! decays critically damped over the length `L` ([`SETTLING_LENGTH`]). The command is then
//! limited by the robot's angular speed and angular acceleration, and held for one control
//! period; the motion over the period is integrated exactly (a circular arc).

use crate::Robot;
use crate::clearance::{Point, point_to_segment};
use std::f64::consts::PI;

/// `L` of the controller, in cells.
pub const SETTLING_LENGTH: f64 = 2.0;

/// How a run went, in cells, radians and seconds.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Tracking {
    pub cross_track_rms: f64,
    pub cross_track_max: f64,
    pub heading_error_max: f64,
    /// `None` when the robot did not reach the goal in the time allowed.
    pub time_to_goal: Option<f64>,
    /// `[t, x, y, heading]` at every control period.
    pub trajectory: Vec<[f64; 4]>,
    /// The signed cross-track error at each pose of `trajectory` (positive to the left).
    pub cross_track: Vec<f64>,
}

/// The reference point nearest to the robot.
struct Projection {
    index: usize,
    offset: f64,
    heading: f64,
    curvature: f64,
    at_end: bool,
}

fn wrap(angle: f64) -> f64 {
    (angle + PI).rem_euclid(2.0 * PI) - PI
}

/// Projects `(x, y)` onto the polyline of samples, searching forward from `from`.
fn project(samples: &[[f64; 4]], from: usize, x: f64, y: f64) -> Projection {
    let last = samples.len() - 1;
    let window = (from + 200).min(last);
    let mut best: Option<(f64, Projection)> = None;
    for i in from..window.max(from + 1).min(last) {
        let (a, b) = (samples[i], samples[i + 1]);
        let (dx, dy) = (b[0] - a[0], b[1] - a[1]);
        let len2 = dx * dx + dy * dy;
        let raw = if len2 > 0.0 {
            ((x - a[0]) * dx + (y - a[1]) * dy) / len2
        } else {
            0.0
        };
        let t = raw.clamp(0.0, 1.0);
        let (px, py) = (a[0] + t * dx, a[1] + t * dy);
        let distance = (x - px).hypot(y - py);
        // On a tie (a vertex) the later segment wins: the robot is heading there.
        if best.as_ref().is_none_or(|(d, _)| distance <= *d) {
            let heading = if len2 > 0.0 { dy.atan2(dx) } else { a[2] };
            // The cross-track error is the offset across the segment's direction, or the
            // distance to the nearest vertex when the robot is past a segment's end (beyond a
            // kink); only running past the path's last point is along-track and does not count.
            let side = dx * (y - a[1]) - dy * (x - a[0]);
            let past_end = raw > 1.0 && i + 1 == last;
            let across = if len2 > 0.0 && ((0.0..=1.0).contains(&raw) || past_end) {
                side / len2.sqrt()
            } else {
                distance.copysign(side)
            };
            best = Some((
                distance,
                Projection {
                    index: i,
                    offset: across,
                    heading,
                    curvature: a[3] + t * (b[3] - a[3]),
                    at_end: i + 1 == last && t >= 1.0,
                },
            ));
        }
    }
    best.map(|(_, p)| p).unwrap_or(Projection {
        index: last,
        offset: 0.0,
        heading: samples[last][2],
        curvature: 0.0,
        at_end: true,
    })
}

/// How near the goal (cells) the robot must come to have arrived, at least: its radius, when
/// larger. A step must take it there (within half a step of the goal, for short steps), or
/// it must run past the path's end that near the goal; one that flies past the end farther
/// to the side has not arrived.
pub const ARRIVAL: f64 = 0.5;

/// Most control steps one simulation runs (its trajectory then holds about 48 MB): a robot
/// that would need more (a long path, a slow robot, a short control period) stops there and
/// is reported as not at the goal.
pub const MAX_STEPS: usize = 1_000_000;

/// Simulates `robot` following `samples` (`[x, y, heading, curvature]` in cells) from the
/// first sample, with the first sample's heading.
pub fn follow(samples: &[[f64; 4]], robot: &Robot) -> Tracking {
    let Some(&[x0, y0, heading0, _]) = samples.first() else {
        return Tracking {
            cross_track_rms: 0.0,
            cross_track_max: 0.0,
            heading_error_max: 0.0,
            time_to_goal: Some(0.0),
            trajectory: Vec::new(),
            cross_track: Vec::new(),
        };
    };
    let goal = samples[samples.len() - 1];
    let v = robot.speed / robot.resolution;
    let dt = robot.control_period;
    let length: f64 = samples
        .windows(2)
        .map(|w| (w[1][0] - w[0][0]).hypot(w[1][1] - w[0][1]))
        .sum();
    // Three times the nominal time, and never more than MAX_STEPS steps.
    let time_limit = (3.0 * length / v + 60.0).min(MAX_STEPS as f64 * dt);
    let (k_d, k_theta) = (1.0 / SETTLING_LENGTH.powi(2), 2.0 / SETTLING_LENGTH);
    let reach = robot.radius_cells().max(ARRIVAL);
    let (mut x, mut y, mut theta, mut omega) = (x0, y0, heading0, 0.0f64);
    let (mut t, mut index) = (0.0, 0usize);
    let (mut sum_sq, mut max_err, mut max_heading, mut steps) = (0.0, 0.0f64, 0.0f64, 0usize);
    let mut trajectory = vec![[t, x, y, theta]];
    let mut cross_track = Vec::new();
    let mut time_to_goal = None;
    while t < time_limit {
        let p = project(samples, index, x, y);
        index = p.index;
        cross_track.push(p.offset);
        let heading_error = wrap(theta - p.heading);
        sum_sq += p.offset * p.offset;
        max_err = max_err.max(p.offset.abs());
        max_heading = max_heading.max(heading_error.abs());
        steps += 1;
        // Where the robot starts does not count: only a step it made can reach the goal
        // (a step longer than the path once "arrived" before the robot moved).
        let arrived = match trajectory.len() {
            1 => p.at_end && length == 0.0,
            n => {
                let [_, fx, fy, _] = trajectory[n - 2];
                // How near the chord of the last step passed the goal.
                let near = point_to_segment(
                    Point::new(goal[0], goal[1]),
                    Point::new(fx, fy),
                    Point::new(x, y),
                );
                near <= reach.min(v * dt / 2.0) || (p.at_end && near <= reach)
            }
        };
        if arrived {
            time_to_goal = Some(t);
            break;
        }
        let wanted = v * (p.curvature - k_d * p.offset - k_theta * heading_error.sin());
        let max_step = robot.max_angular_accel * dt;
        omega = wanted
            .clamp(omega - max_step, omega + max_step)
            .clamp(-robot.max_angular_speed, robot.max_angular_speed);
        if omega.abs() < 1e-12 {
            x += v * dt * theta.cos();
            y += v * dt * theta.sin();
        } else {
            let turned = theta + omega * dt;
            x += v / omega * (turned.sin() - theta.sin());
            y -= v / omega * (turned.cos() - theta.cos());
            theta = wrap(turned);
        }
        t += dt;
        trajectory.push([t, x, y, theta]);
    }
    // Out of time: the last pose was never measured.
    trajectory.truncate(cross_track.len());
    Tracking {
        cross_track_rms: (sum_sq / steps.max(1) as f64).sqrt(),
        cross_track_max: max_err,
        heading_error_max: max_heading,
        time_to_goal,
        trajectory,
        cross_track,
    }
}

/// The highest speed (metres per second, tried in steps of 1.25x from 1 cm/s to 10 m/s) at
/// which the robot follows `samples` to the goal with a cross-track error below `tolerance`
/// cells throughout; 0 when even the slowest fails. Faster is not always worse for every
/// path, so the search runs up from slow and stops at the first failure.
pub fn fastest_within(samples: &[[f64; 4]], robot: &Robot, tolerance: f64) -> f64 {
    let mut best = 0.0;
    let mut speed = 0.01;
    while speed <= 10.0 {
        let run = follow(samples, &Robot { speed, ..*robot });
        if run.time_to_goal.is_none() || run.cross_track_max >= tolerance {
            break;
        }
        best = speed;
        speed *= 1.25;
    }
    best
}

#[cfg(test)]
mod tests {
    use super::*;

    fn line(n: usize) -> Vec<[f64; 4]> {
        (0..=n).map(|i| [i as f64 * 0.1, 0.0, 0.0, 0.0]).collect()
    }

    #[test]
    fn a_straight_line_is_followed_exactly_and_in_time() {
        let robot = Robot::default();
        let run = follow(&line(100), &robot);
        assert!(run.cross_track_max < 1e-9);
        let nominal = 10.0 / (robot.speed / robot.resolution);
        let time = run.time_to_goal.expect("reaches the goal");
        assert!(
            (time - nominal).abs() < 2.0 * robot.control_period,
            "{time} vs {nominal}"
        );
    }

    /// A circle of radius 5 cells, sampled with its curvature: feed-forward keeps the robot
    /// on it to within 0.02 cells (1 mm at the default resolution).
    #[test]
    fn curvature_feed_forward_holds_a_circle() {
        let r = 5.0;
        let samples: Vec<[f64; 4]> = (0..=300)
            .map(|i| {
                let a = i as f64 / 300.0 * PI;
                [r * a.sin(), r * (1.0 - a.cos()), a, 1.0 / r]
            })
            .collect();
        let run = follow(&samples, &Robot::default());
        assert!(run.time_to_goal.is_some());
        assert!(run.cross_track_max < 0.02, "{}", run.cross_track_max);
    }

    /// A straight line is followed within a tolerance at any speed tried; a right-angle kink
    /// at none: the law turns the robot along a curve whose size does not depend on the
    /// speed, so it cuts the kink by more than 0.1 cell however slowly it drives.
    #[test]
    fn the_fastest_speed_within_a_tolerance_falls_at_a_kink() {
        let robot = Robot::default();
        assert!(fastest_within(&line(100), &robot, 0.1) > 5.0);
        let mut kinked = line(50);
        kinked.extend((1..=50).map(|i| [5.0, i as f64 * 0.1, PI / 2.0, 0.0]));
        assert_eq!(fastest_within(&kinked, &robot, 0.1), 0.0);
        assert!(fastest_within(&kinked, &robot, 3.0) > 0.0);
    }

    /// A control step longer than the path: the start is no arrival (it was, when the goal
    /// lay within half a step), and a robot that flies past a turn never arrives.
    #[test]
    fn a_step_longer_than_the_path_does_not_arrive_where_it_starts() {
        let mut kinked = line(50);
        kinked.extend((1..=50).map(|i| [5.0, i as f64 * 0.1, PI / 2.0, 0.0]));
        let coarse = Robot {
            speed: 10.0,
            control_period: 10.0,
            ..Robot::default()
        };
        let run = follow(&kinked, &coarse);
        assert_ne!(run.time_to_goal, Some(0.0), "{:?}", run.trajectory);
        assert!(run.trajectory.len() > 1);
        // On a straight line the first step runs past the end: it arrives then.
        let run = follow(&line(100), &coarse);
        assert_eq!(run.time_to_goal, Some(10.0));
        // A path of one point is reached where it starts.
        assert_eq!(follow(&line(0), &coarse).time_to_goal, Some(0.0));
    }

    /// A robot started off the path converges back onto it.
    #[test]
    fn an_offset_start_converges() {
        let mut samples = line(300);
        for s in &mut samples {
            s[1] = 0.5;
        }
        samples[0][1] = 0.5;
        let mut shifted = samples.clone();
        shifted[0][1] = 0.0; // the robot starts half a cell to the side
        let run = follow(&shifted, &Robot::default());
        let end = run.trajectory.last().unwrap();
        assert!((end[2] - 0.5).abs() < 0.02, "ended at y = {}", end[2]);
    }
}
