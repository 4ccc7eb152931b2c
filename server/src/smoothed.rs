//! Smooth paths for the service's answers: the tracker's pipeline on the server's obstacle
//! map, its results turned from cell units into the map frame.

use maps::rosmap::MapFrame;
use search::costs::CostLayer;
use search::{Cell, Grid};
use smoothing::Robot;
use smoothing::costs::{CostAware, DEFAULT_TOLERANCE};
use std::time::Instant;
use twinstar_api::{PlanAnswer, PlanQuery, Point, SmoothChoice, Smoothing};

/// What a query asks beyond its path.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SmoothJob {
    pub robot: Robot,
    pub track: bool,
}

/// The smoothing `query` asks of a server that plans for `robot` (`None`: for no robot),
/// or why it cannot have it.
pub fn job(query: &PlanQuery, robot: Option<&Robot>) -> Result<Option<SmoothJob>, String> {
    let track = match query.smooth().map_err(|e| e.to_string())? {
        SmoothChoice::None => return Ok(None),
        SmoothChoice::Smooth => false,
        SmoothChoice::Track => true,
    };
    let Some(robot) = robot else {
        return Err(
            "this server plans for no robot: start it with `serve --smooth` \
                    (and the robot's --robot-radius) to smooth paths"
                .to_string(),
        );
    };
    let or = |asked: f64, own: f64| if asked == 0.0 { own } else { asked };
    let robot = Robot {
        max_curvature: or(query.max_curvature, robot.max_curvature),
        speed: or(query.speed, robot.speed),
        max_angular_speed: or(query.max_angular_speed, robot.max_angular_speed),
        max_angular_accel: or(query.max_angular_accel, robot.max_angular_accel),
        control_period: or(query.control_period, robot.control_period),
        ..*robot
    };
    robot.validate().map_err(|e| e.to_string())?;
    Ok(Some(SmoothJob { robot, track }))
}

/// What paths are smoothed against: the obstacles, the costs the planner weighs, and where
/// the map lies.
pub struct Map<'a> {
    pub obstacles: &'a Grid,
    pub costs: Option<&'a CostLayer>,
    pub frame: &'a MapFrame,
}

/// Smooths `cells` (planned on the map grown by the robot's radius) against `map`, writes
/// the figures into `header` and appends the key points and the samples to `points`, all in
/// the map frame; false, with nothing written, when `deadline` passed first.
pub fn smooth_into(
    header: &mut PlanAnswer,
    points: &mut Vec<Point>,
    map: &Map<'_>,
    cells: &[Cell],
    job: &SmoothJob,
    deadline: Option<Instant>,
) -> bool {
    let costs = map.costs.map(|layer| CostAware {
        layer,
        tolerance: DEFAULT_TOLERANCE,
    });
    let (robot, track) = (&job.robot, job.track);
    let run = smoothing::pipeline::run_by(map.obstacles, cells, robot, track, costs, deadline);
    let Some(outcome) = run else {
        return false;
    };
    let frame = map.frame;
    let metres = frame.resolution;
    let yaw = frame.origin[2];
    let world = |x: f64, y: f64| {
        let [x, y] = frame.to_world(x, y);
        Point { x, y }
    };
    points.extend(outcome.key_points.iter().map(|&[x, y]| world(x, y)));
    for &[x, y, heading, curvature] in &outcome.smooth.samples {
        points.push(world(x, y));
        // Cell rows grow downwards: the map frame mirrors headings and curvatures.
        points.push(Point {
            x: yaw - heading,
            y: -curvature / metres,
        });
    }
    let smooth = &outcome.smooth;
    header.key_points = outcome.key_points.len() as u32;
    header.samples = smooth.samples.len() as u32;
    header.smoothing = if smooth.valid {
        Smoothing::Valid
    } else {
        Smoothing::Invalid
    }
    .code();
    header.smooth_length_m = smooth.length * metres;
    header.min_clearance_m = smooth.min_clearance * metres;
    header.peak_curvature = smooth.peak_curvature / metres;
    if let Some(run) = &outcome.tracking {
        header.tracking_max_m = run.cross_track_max * metres;
        header.time_to_goal_s = run.time_to_goal.unwrap_or(f64::NAN);
    }
    true
}
