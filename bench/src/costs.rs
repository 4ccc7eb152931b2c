//! `twinstar cost-bench`: what weighing costs buys. Each map's queries are planned at several
//! cost weights on nav2's inflation of the map for a robot, and every weight's paths are
//! measured on the same cost layer and the same distances to obstacles: clearance, length,
//! cost integral and time per query, each weight against the first (the baseline, 0).

use costmap::{Inflation, InflationError, PathCosts, obstacle_distances};
use planner::InProcessPlanner;
use planner::planning_map::{CostSources, Costs, MapSpec};
use planner::{PlanError, Planner};
use search::costs::CostLayer;
use search::{Cell, Engine, Grid, MoveRules, Path};
use smoothing::costs::CostAware;
use smoothing::robot::Robot;

use crate::patch_times::{self, PatchRow, PatchSetup};
use planner::Settings;

/// A map to measure: its obstacles (at `resolution` metres a cell) and queries in cells.
#[derive(Debug, Clone)]
pub struct CostCase {
    pub name: String,
    pub obstacles: Grid,
    pub resolution: f64,
    pub queries: Vec<(Cell, Cell)>,
}

/// How a map is planned on.
#[derive(Debug, Clone)]
pub struct CostSetup {
    /// The robot's radius, metres: the map is grown by it, and it is the inscribed radius
    /// of the inflation.
    pub robot_radius: f64,
    pub inflation_radius: f64,
    pub cost_scaling_factor: f64,
    /// The first is the baseline the others are compared with.
    pub weights: Vec<f64>,
    pub settings: Settings,
    /// The tolerance of the smoothing's cost-aware shortcuts ([`CostAware`]).
    pub shortcut_tolerance: f64,
    /// Patches of each of [`PATCH_SIDES`] timed at every weight (0: none).
    pub patches: usize,
}

/// The sides of the square patches timed, cells.
pub const PATCH_SIDES: [u32; 2] = [8, 100];

/// One weight's paths on one map.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct WeightRow {
    pub weight: f64,
    /// The mean of the paths' mean clearance, and its ratio to the baseline's.
    pub mean_clearance_m: f64,
    pub mean_clearance_ratio: f64,
    /// The mean of the paths' smallest clearance, and the smallest of all.
    pub mean_min_clearance_m: f64,
    pub lowest_clearance_m: f64,
    /// All paths' length, and how much longer than the baseline's (a fraction); the largest
    /// increase of any one path.
    pub length_m: f64,
    pub length_increase: f64,
    pub max_length_increase: f64,
    /// The mean cost integral of a path (cost units x metres), and its ratio to the
    /// baseline's.
    pub mean_cost_integral: f64,
    pub cost_integral_ratio: f64,
    /// The engine that ran ([`Engine::resolve`] of the one asked for on this weight).
    pub engine: Engine,
    /// Mean time a query took, microseconds (the planner's own time, validation included).
    pub mean_us: f64,
    /// On a weighted row whose engine is not A*: A* on the same queries in the same run, mean
    /// microseconds (each of its costs checked against the engine's).
    pub astar_mean_us: Option<f64>,
    pub smoothing: SmoothingRow,
}

/// What smoothing did to the cost of one weight's paths: with shortcuts held to the cost of
/// the cells they replace, and with every shortcut the obstacles allow.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct SmoothingRow {
    /// All smooth paths' cost integral over all grid paths'.
    pub cost_ratio: f64,
    pub cost_ratio_unchecked: f64,
    /// Key points a path, on average.
    pub key_points: f64,
    pub key_points_unchecked: f64,
}

/// One map's figures.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct CostReport {
    pub name: String,
    pub width: u32,
    pub height: u32,
    pub resolution: f64,
    /// Queries given, those whose start and goal the robot fits on, and those of these with
    /// a path (the ones measured: a weight never changes whether a path exists).
    pub queries: usize,
    pub robot_fits: usize,
    pub measured: usize,
    pub rows: Vec<WeightRow>,
    /// What patches cost, per weight and size.
    pub patches: Vec<PatchRow>,
}

/// Why a map could not be measured.
#[derive(Debug, thiserror::Error)]
pub enum CostBenchError {
    #[error(transparent)]
    Inflation(#[from] InflationError),
    #[error("{map}: query {start} to {goal}")]
    Plan {
        map: String,
        start: Cell,
        goal: Cell,
        #[source]
        source: PlanError,
    },
    #[error(
        "{map}: query {start} to {goal} at weight {weight} costs {found} by {engine} and {astar} by A*"
    )]
    Disagree {
        map: String,
        start: Cell,
        goal: Cell,
        weight: f64,
        engine: Engine,
        found: f64,
        astar: f64,
    },
    #[error("{map}: patch {patch} of {side} x {side} cells made another map than a rebuild")]
    PatchDiffers {
        map: String,
        side: u32,
        patch: usize,
    },
    #[error("{map}: a patch")]
    Patch {
        map: String,
        #[source]
        source: PlanError,
    },
    #[error(
        "{map}: query {start} to {goal} costs {found} after patches and {expected} on a new planner"
    )]
    PatchedAnswer {
        map: String,
        start: Cell,
        goal: Cell,
        found: f64,
        expected: f64,
    },
    #[error(
        "{map}: query {start} to {goal} has a path at weight {found} and none at weight {missing}"
    )]
    Inconsistent {
        map: String,
        start: Cell,
        goal: Cell,
        found: f64,
        missing: f64,
    },
}

/// Measures `case` under `setup`.
pub fn run(case: &CostCase, setup: &CostSetup) -> Result<CostReport, CostBenchError> {
    let inflation = Inflation {
        inscribed_radius: setup.robot_radius,
        inflation_radius: setup.inflation_radius,
        cost_scaling_factor: setup.cost_scaling_factor,
    };
    let robot = Robot {
        radius: setup.robot_radius,
        resolution: case.resolution,
        ..Robot::default()
    };
    // The map for the robot on nav2's inflation (the layer does not depend on the weight:
    // each weight below is a planner of its own).
    let sources = CostSources {
        inflation,
        map_costs: None,
    };
    let costs = Costs {
        sources,
        weight: 0.0,
    };
    let spec = MapSpec::for_robot(robot, Some(costs), case.resolution);
    let distances = obstacle_distances(&case.obstacles);
    let map = spec.build_on_distances(&case.obstacles, &distances)?;
    let (grid, layer) = (map.grid, map.costs.expect("the spec has costs"));
    let fitting: Vec<(Cell, Cell)> = case
        .queries
        .iter()
        .copied()
        .filter(|&(start, goal)| grid.check_query(start, goal).is_ok())
        .collect();
    // Per weight, per query: the path (if any) and its time; and A*'s times, where another
    // engine ran on a weight.
    let mut answers: Vec<Vec<(Option<Path>, f64)>> = Vec::new();
    let mut astar_times: Vec<Option<Vec<f64>>> = Vec::new();
    let mut engines = Vec::new();
    for &weight in &setup.weights {
        let settings = setup.settings;
        let planner = InProcessPlanner::new(grid.clone(), MoveRules::default());
        let mut planner = planner.with_costs(&layer, weight);
        planner.prepare(settings.engine);
        let row = plan_row(&mut planner, settings, &fitting, &case.name)?;
        let engine = settings.engine_on(&planner);
        let astar = (planner.is_weighted() && engine != Engine::Astar)
            .then(|| {
                let astar = Settings {
                    engine: Engine::Astar,
                    ..settings
                };
                let astar = plan_row(&mut planner, astar, &fitting, &case.name)?;
                check_costs(&row, &astar, &fitting, (&case.name, weight, engine))?;
                Ok::<_, CostBenchError>(astar.iter().map(|(_, us)| *us).collect())
            })
            .transpose()?;
        answers.push(row);
        astar_times.push(astar);
        engines.push(engine);
    }
    // The queries with a path: the same at every weight, or the planner is wrong.
    let mut measured = Vec::new();
    for (i, &(start, goal)) in fitting.iter().enumerate() {
        let found: Vec<bool> = answers.iter().map(|row| row[i].0.is_some()).collect();
        if let (Some(a), Some(b)) = (
            found.iter().position(|&f| f),
            found.iter().position(|&f| !f),
        ) {
            return Err(CostBenchError::Inconsistent {
                map: case.name.clone(),
                start,
                goal,
                found: setup.weights[a],
                missing: setup.weights[b],
            });
        }
        if found.first() == Some(&true) {
            measured.push(i);
        }
    }
    let figures: Vec<Vec<PathCosts>> = answers
        .iter()
        .map(|row| {
            measured
                .iter()
                .map(|&i| {
                    let path = row[i].0.as_ref().expect("measured queries have paths");
                    costmap::path_costs(&path.cells, &layer, &distances, case.resolution)
                })
                .collect()
        })
        .collect();
    let rows = setup
        .weights
        .iter()
        .zip(&figures)
        .zip(&answers)
        .enumerate()
        .map(|(w, ((&weight, paths), row))| {
            let times: Vec<f64> = measured.iter().map(|&i| row[i].1).collect();
            let astar = astar_times[w]
                .as_ref()
                .map(|all| average(measured.iter().map(|&i| all[i])));
            let cells: Vec<&[Cell]> = measured
                .iter()
                .map(|&i| &row[i].0.as_ref().expect("measured").cells[..])
                .collect();
            let smoothing = smoothing_row(case, &robot, &layer, &cells, setup.shortcut_tolerance);
            let timing = Timing {
                engine: engines[w],
                times: &times,
                astar,
            };
            weight_row(weight, paths, &figures[0], timing, smoothing)
        })
        .collect();
    let mut patches = Vec::new();
    for &weight in setup.weights.iter().filter(|_| setup.patches > 0) {
        let patch_setup = PatchSetup {
            map: &case.name,
            obstacles: &case.obstacles,
            spec: &spec,
            weight,
            settings: setup.settings,
            queries: &fitting,
        };
        for side in PATCH_SIDES {
            patches.push(patch_times::measure(&patch_setup, side, setup.patches)?);
        }
    }
    Ok(CostReport {
        patches,
        name: case.name.clone(),
        width: case.obstacles.width(),
        height: case.obstacles.height(),
        resolution: case.resolution,
        queries: case.queries.len(),
        robot_fits: fitting.len(),
        measured: measured.len(),
        rows,
    })
}

/// Plans every query of `queries` on `planner`: each path (if any) and its time, microseconds.
fn plan_row(
    planner: &mut InProcessPlanner,
    settings: Settings,
    queries: &[(Cell, Cell)],
    map: &str,
) -> Result<Vec<(Option<Path>, f64)>, CostBenchError> {
    queries
        .iter()
        .map(|&(start, goal)| {
            let outcome = planner
                .plan(settings.request(start, goal))
                .map_err(|source| CostBenchError::Plan {
                    map: map.to_string(),
                    start,
                    goal,
                    source,
                })?;
            Ok((outcome.path, outcome.elapsed.as_secs_f64() * 1e6))
        })
        .collect()
}

/// Every path of `row` costs what A*'s in `astar` does (`of`: the map, weight and engine).
fn check_costs(
    row: &[(Option<Path>, f64)],
    astar: &[(Option<Path>, f64)],
    queries: &[(Cell, Cell)],
    (map, weight, engine): (&str, f64, Engine),
) -> Result<(), CostBenchError> {
    let cost = |answer: &(Option<Path>, f64)| answer.0.as_ref().map_or(f64::INFINITY, |p| p.cost);
    for ((mine, theirs), &(start, goal)) in row.iter().zip(astar).zip(queries) {
        let (found, astar) = (cost(mine), cost(theirs));
        let same = found == astar || (found - astar).abs() <= 1e-9 * astar.max(1.0);
        if !same {
            let map = map.to_string();
            return Err(CostBenchError::Disagree {
                map,
                start,
                goal,
                weight,
                engine,
                found,
                astar,
            });
        }
    }
    Ok(())
}

fn average(values: impl ExactSizeIterator<Item = f64>) -> f64 {
    let n = values.len().max(1) as f64;
    values.sum::<f64>() / n
}

/// How long one weight's queries took.
struct Timing<'a> {
    engine: Engine,
    times: &'a [f64],
    astar: Option<f64>,
}

/// Smooths every path of `cells` with cost-aware shortcuts of `tolerance` and with none.
fn smoothing_row(
    case: &CostCase,
    robot: &Robot,
    layer: &CostLayer,
    cells: &[&[Cell]],
    tolerance: f64,
) -> SmoothingRow {
    let smooth = |tolerance: f64| {
        let (mut grid_path, mut smooth, mut keys) = (0.0, 0.0, 0);
        for path in cells {
            let aware = CostAware { layer, tolerance };
            let outcome =
                smoothing::pipeline::run(&case.obstacles, path, robot, false, Some(aware));
            let costs = outcome.costs.expect("smoothed on costs");
            (grid_path, smooth) = (grid_path + costs.grid_path, smooth + costs.smooth);
            keys += outcome.key_points.len();
        }
        (smooth / grid_path, keys as f64 / cells.len().max(1) as f64)
    };
    let (cost_ratio, key_points) = smooth(tolerance);
    let (cost_ratio_unchecked, key_points_unchecked) = smooth(f64::INFINITY);
    SmoothingRow {
        cost_ratio,
        cost_ratio_unchecked,
        key_points,
        key_points_unchecked,
    }
}

/// The figures of one weight's `paths` against the baseline's, path for path.
fn weight_row(
    weight: f64,
    paths: &[PathCosts],
    baseline: &[PathCosts],
    timing: Timing<'_>,
    smoothing: SmoothingRow,
) -> WeightRow {
    let n = paths.len().max(1) as f64;
    let mean = |f: fn(&PathCosts) -> f64, of: &[PathCosts]| of.iter().map(f).sum::<f64>() / n;
    let mean_clearance_m = mean(|p| p.mean_clearance_m, paths);
    let mean_cost_integral = mean(|p| p.cost_integral, paths);
    let length_m: f64 = paths.iter().map(|p| p.length_m).sum();
    let baseline_length: f64 = baseline.iter().map(|p| p.length_m).sum();
    let max_length_increase = paths
        .iter()
        .zip(baseline)
        .map(|(p, b)| p.length_m / b.length_m.max(f64::MIN_POSITIVE) - 1.0)
        .fold(0.0, f64::max);
    WeightRow {
        weight,
        mean_clearance_m,
        mean_clearance_ratio: mean_clearance_m / mean(|p| p.mean_clearance_m, baseline),
        mean_min_clearance_m: mean(|p| p.min_clearance_m, paths),
        lowest_clearance_m: paths
            .iter()
            .map(|p| p.min_clearance_m)
            .fold(f64::INFINITY, f64::min),
        length_m,
        length_increase: length_m / baseline_length - 1.0,
        max_length_increase,
        mean_cost_integral,
        cost_integral_ratio: mean_cost_integral / mean(|p| p.cost_integral, baseline),
        engine: timing.engine,
        mean_us: average(timing.times.iter().copied()),
        astar_mean_us: timing.astar,
        smoothing,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use search::Heuristic;

    /// A corridor 1.5 m wide at 0.05 m a cell, walls above and below, queried end to end.
    fn corridor() -> CostCase {
        let mut grid = Grid::new(80, 32).unwrap();
        for x in 0..80 {
            grid.set_passable(Cell::new(x, 0), false);
            grid.set_passable(Cell::new(x, 31), false);
        }
        CostCase {
            name: "corridor".into(),
            obstacles: grid,
            resolution: 0.05,
            queries: vec![
                (Cell::new(5, 5), Cell::new(74, 5)),
                (Cell::new(5, 1), Cell::new(8, 5)),
            ],
        }
    }

    #[test]
    fn costs_move_a_wall_hugging_path_to_the_middle() {
        let setup = CostSetup {
            robot_radius: 0.2,
            inflation_radius: 0.55,
            cost_scaling_factor: 10.0,
            weights: vec![0.0, 5.0],
            settings: Settings {
                heuristic: Heuristic::Octile,
                engine: Engine::default(),
                time_limit: None,
            },
            shortcut_tolerance: 0.1,
            patches: 0,
        };
        let report = run(&corridor(), &setup).unwrap();
        // The second query starts inside the robot's radius of the wall.
        assert_eq!(
            (report.queries, report.robot_fits, report.measured),
            (2, 1, 1)
        );
        let [flat, weighted] = &report.rows[..] else {
            panic!("two rows: {report:?}")
        };
        // Row 5 is 0.25 m from the wall's centre line; the weighted path leaves it.
        assert!((flat.mean_clearance_m - 0.25).abs() < 1e-9, "{flat:?}");
        assert!(weighted.mean_clearance_ratio > 1.5, "{weighted:?}");
        assert!(weighted.length_increase > 0.0 && weighted.length_increase < 0.25);
        assert!(weighted.cost_integral_ratio < 0.5, "{weighted:?}");
        assert_eq!(flat.mean_clearance_ratio, 1.0);
        // The weighted path leaves the wall and comes back: its smooth path costs no more
        // than twice the grid path's.
        assert!(weighted.smoothing.cost_ratio < 2.0, "{weighted:?}");
    }
}
