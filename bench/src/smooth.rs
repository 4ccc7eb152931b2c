//! `bench --smooth`: plan every scenario on the map grown by the robot's radius, smooth each
//! path against the real obstacles, and count what a robot would suffer: collisions,
//! curvature-limit breaks, heading jumps; with tracking, how closely the simulated robot
//! follows and how fast it could go.

use crate::percentile;
use coordinator::group::GroupError;
use maps::movingai::Scenario;
use planner::{PlanError, Planner};
use search::Grid;
use smoothing::pipeline;
use smoothing::robot::Robot;
use std::path::PathBuf;

/// `bench --smooth`: what smoothing (and tracking) made of every path of a scenario file.
#[derive(Debug, Default, serde::Serialize)]
pub struct SmoothReport {
    pub scen: PathBuf,
    pub robot: Option<Robot>,
    pub scenarios: usize,
    /// Start or goal closer to an obstacle than the robot's radius: not planned.
    pub robot_does_not_fit: usize,
    pub no_path: usize,
    pub smoothed: usize,
    /// Curvature-continuous, within the limit and collision free.
    pub valid: usize,
    /// Paths with a corner that got no curve (reported sharp).
    pub with_sharp_corners: usize,
    pub collisions: usize,
    pub over_curvature_limit: usize,
    pub peak_curvature_over_limit: f64,
    pub max_curvature_jump: f64,
    /// Paths without a sharp corner whose heading still jumps where two pieces meet.
    pub heading_breaks: usize,
    pub min_clearance: f64,
    /// Smooth length over optimal grid length: quantiles 0, 0.1, 0.5, 0.9, 1.
    pub length_ratio: [f64; 5],
    /// The scenario line of the smallest ratio.
    pub shortest_ratio_line: usize,
    pub tracking: Option<TrackingSummary>,
}

#[derive(Debug, Default, serde::Serialize)]
pub struct TrackingSummary {
    /// Metres: the RMS over all runs, and the largest error of any run.
    pub smooth_rms: f64,
    pub smooth_max: f64,
    /// The largest error on the paths that are valid (a sharp corner is not meant to be
    /// followed by this controller).
    pub smooth_max_valid: f64,
    pub polyline_rms: f64,
    pub polyline_max: f64,
    /// Runs whose largest error stayed below a tenth of the robot's radius.
    pub smooth_within_tenth_radius: usize,
    pub polyline_within_tenth_radius: usize,
    pub runs: usize,
    /// Over up to [`SPEED_SWEEP_PATHS`] valid paths spread over the file: the highest speed
    /// (m/s) at which the largest error stays below a tenth of the radius, median and minimum.
    pub fastest_smooth_median: f64,
    pub fastest_smooth_min: f64,
    pub fastest_polyline_median: f64,
    pub fastest_polyline_min: f64,
    pub speed_sweep_paths: usize,
}

/// Paths the speed sweep of `bench --smooth --track` runs on.
const SPEED_SWEEP_PATHS: usize = 30;

impl SmoothReport {
    /// No collision, no curvature-limit break and no heading jump on any path.
    pub fn passed(&self) -> bool {
        self.collisions == 0 && self.over_curvature_limit == 0 && self.heading_breaks == 0
    }
}

/// Plans `scenarios` with `planner` (whose grid is the robot's: the obstacles grown by its
/// radius), smooths every path against `obstacles`, and simulates the robot when `track` is
/// set.
pub fn run(
    planner: &mut dyn Planner,
    obstacles: &Grid,
    scen: PathBuf,
    scenarios: &[&Scenario],
    settings: planner::Settings,
    robot: &Robot,
    track: bool,
) -> Result<SmoothReport, PlanError> {
    let mut report = SmoothReport {
        scen,
        robot: Some(*robot),
        scenarios: scenarios.len(),
        min_clearance: f64::INFINITY,
        ..SmoothReport::default()
    };
    let fitting: Vec<_> = scenarios
        .iter()
        .filter(|s| planner.grid().check_query(s.start, s.goal).is_ok())
        .collect();
    let requests = crate::requests(fitting.iter().map(|s| **s), settings);
    report.robot_does_not_fit = scenarios.len() - requests.len();
    let mut paths = vec![None; requests.len()];
    planner.plan_all(&requests, &mut |i, outcome| {
        paths[i] = outcome.ok().and_then(|o| o.path);
    })?;
    let mut ratios = Vec::new();
    let (mut tracking, mut sq_smooth, mut sq_poly, mut steps) =
        (TrackingSummary::default(), 0.0, 0.0, 0.0);
    let tenth = robot.radius_cells() / 10.0;
    let limit = robot.max_curvature_cells();
    let mut sweep_candidates = Vec::new();
    for (path, scenario) in paths.iter().zip(&fitting) {
        if coordinator::group::interrupted() {
            return Err(GroupError::Interrupted.into());
        }
        let Some(path) = path else {
            report.no_path += 1;
            continue;
        };
        let outcome = planner.smooth(obstacles, &path.cells, robot, track, None)?;
        let s = &outcome.smooth;
        report.smoothed += 1;
        report.valid += usize::from(s.valid);
        let sharp = s
            .corners
            .iter()
            .any(|c| c.kind == smoothing::smooth::CornerKind::Sharp);
        report.with_sharp_corners += usize::from(sharp);
        let curved_peak = s
            .corners
            .iter()
            .filter(|c| c.kind != smoothing::smooth::CornerKind::Sharp)
            .filter_map(|c| c.peak_curvature)
            .fold(s.peak_curvature, f64::max);
        report.over_curvature_limit += usize::from(curved_peak > limit * (1.0 + 1e-9));
        report.peak_curvature_over_limit =
            report.peak_curvature_over_limit.max(curved_peak / limit);
        report.max_curvature_jump = report.max_curvature_jump.max(s.max_curvature_jump);
        report.heading_breaks +=
            usize::from(!sharp && s.max_heading_jump > smoothing::smooth::HEADING_TOLERANCE);
        report.min_clearance = report.min_clearance.min(s.min_clearance);
        report.collisions += usize::from(s.min_clearance < robot.radius_cells());
        if path.cost > 0.0 {
            ratios.push((s.length / path.cost, scenario.line));
        }
        if track && s.valid {
            sweep_candidates.push(outcome.clone());
        }
        if let (Some(smooth), Some(poly)) = (&outcome.tracking, &outcome.tracking_polyline) {
            let n = smooth.trajectory.len() as f64;
            sq_smooth += smooth.cross_track_rms.powi(2) * n;
            sq_poly += poly.cross_track_rms.powi(2) * poly.trajectory.len() as f64;
            steps += n;
            tracking.smooth_max = tracking.smooth_max.max(smooth.cross_track_max);
            if s.valid {
                tracking.smooth_max_valid = tracking.smooth_max_valid.max(smooth.cross_track_max);
            }
            tracking.polyline_max = tracking.polyline_max.max(poly.cross_track_max);
            tracking.smooth_within_tenth_radius += usize::from(smooth.cross_track_max < tenth);
            tracking.polyline_within_tenth_radius += usize::from(poly.cross_track_max < tenth);
            tracking.runs += 1;
        }
    }
    ratios.sort_by(|a, b| a.0.total_cmp(&b.0));
    report.shortest_ratio_line = ratios.first().map_or(0, |r| r.1);
    let sorted: Vec<f64> = ratios.iter().map(|r| r.0).collect();
    report.length_ratio = [0.0, 0.1, 0.5, 0.9, 1.0].map(|q| percentile(&sorted, q));
    if !sweep_candidates.is_empty() {
        let picked: Vec<_> = (0..SPEED_SWEEP_PATHS.min(sweep_candidates.len()))
            .map(|i| {
                &sweep_candidates
                    [i * sweep_candidates.len() / SPEED_SWEEP_PATHS.min(sweep_candidates.len())]
            })
            .collect();
        let sweep = |samples: &dyn Fn(&pipeline::Outcome) -> Vec<[f64; 4]>| {
            let mut speeds: Vec<f64> = picked
                .iter()
                .map(|o| smoothing::follow::fastest_within(&samples(o), robot, tenth))
                .collect();
            speeds.sort_by(f64::total_cmp);
            (percentile(&speeds, 0.5), percentile(&speeds, 0.0))
        };
        let (median, min) = sweep(&|o| o.smooth.samples.clone());
        tracking.fastest_smooth_median = median;
        tracking.fastest_smooth_min = min;
        let (median, min) = sweep(&|o| {
            let keys: Vec<_> = o
                .key_points
                .iter()
                .map(|k| smoothing::clearance::Point::new(k[0], k[1]))
                .collect();
            pipeline::polyline_samples(&keys)
        });
        tracking.fastest_polyline_median = median;
        tracking.fastest_polyline_min = min;
        tracking.speed_sweep_paths = picked.len();
    }
    if tracking.runs > 0 {
        let m = robot.resolution;
        tracking.smooth_rms = (sq_smooth / steps).sqrt() * m;
        tracking.polyline_rms = (sq_poly / steps).sqrt() * m;
        tracking.smooth_max *= m;
        tracking.smooth_max_valid *= m;
        tracking.polyline_max *= m;
        report.tracking = Some(tracking);
    }
    Ok(report)
}
