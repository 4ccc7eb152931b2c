//! The paper's Table 1 experiment, redone: random grids of several sizes at one obstacle
//! density, several seeds each, the query from one corner to the other, answered three ways:
//! the one-direction A* in process, the process group with the paper's stopping rule, and the
//! group with twinstar's optimal rule.

use crate::percentile;
use coordinator::group::{DEFAULT_BATCH, GroupOptions, GroupPlanner};
use planner::{InProcessPlanner, PlanError, PlanOutcome, PlanRequest, Planner};
use search::random::random_grid;
use search::range::Range;
use search::{Cell, Engine, GridError, Heuristic, MoveRules};
use shared::MeetRule;
use std::path::PathBuf;

/// Obstacle densities the experiment takes: at 1 every cell is blocked and no query can be
/// posed.
pub const DENSITY: Range = Range::new("density", 0.0, 0.99, "");

/// The three ways a query is answered, in table order.
pub const METHODS: [&str; 3] = ["one direction", "paper's rule", "twinstar optimal"];

/// The experiment.
#[derive(Debug, Clone)]
pub struct Experiment {
    /// Grid sizes (cells a side).
    pub scales: Vec<u32>,
    /// Probability that a cell is blocked.
    pub density: f64,
    /// Maps per scale (seeds 1..=N).
    pub seeds: u64,
    /// Runs of each query; the median time is reported.
    pub repeats: u32,
    /// The engine of the one-direction search and of the optimal group (the paper's rule
    /// is defined on closed cells, so its group runs A*).
    pub engine: Engine,
    /// The twinstar executable the groups' workers are started from.
    pub executable: PathBuf,
}

/// One answer.
#[derive(Debug, Clone, PartialEq)]
pub struct Row {
    pub scale: u32,
    pub seed: u64,
    /// Index into [`METHODS`].
    pub method: usize,
    /// The engine that ran.
    pub engine: Engine,
    pub found: bool,
    pub points: usize,
    pub cost: f64,
    pub expansions: u64,
    /// Median over the repeats.
    pub time_ms: f64,
}

#[derive(Debug, thiserror::Error)]
pub enum ExperimentError {
    #[error("scale {scale}")]
    Scale {
        scale: u32,
        #[source]
        source: GridError,
    },
    #[error(transparent)]
    Plan(#[from] PlanError),
}

/// Runs the experiment: one row per map and method.
pub fn run(experiment: &Experiment) -> Result<Vec<Row>, ExperimentError> {
    let rules = MoveRules::default();
    let mut rows = Vec::new();
    for &scale in &experiment.scales {
        for seed in 1..=experiment.seeds {
            let grid = random_grid(scale, scale, experiment.density, seed)
                .map_err(|source| ExperimentError::Scale { scale, source })?;
            let request = PlanRequest {
                start: Cell::new(0, 0),
                goal: Cell::new(scale - 1, scale - 1),
                heuristic: Heuristic::Octile,
                engine: experiment.engine,
                explored: false,
                time_limit: None,
            };
            let group = |meet| -> Result<Box<dyn Planner>, PlanError> {
                let options = GroupOptions {
                    pairs: 1,
                    meet,
                    batch: DEFAULT_BATCH,
                    prune: true,
                    inline: 0,
                    jump_pairs: None,
                    executable: experiment.executable.clone(),
                };
                let engine = match meet {
                    MeetRule::Optimal => experiment.engine,
                    MeetRule::Paper => Engine::Astar,
                };
                let local = InProcessPlanner::new(grid.clone(), rules);
                let group = GroupPlanner::start(local, options, engine)?;
                Ok(Box::new(group))
            };
            let mut planners: [Box<dyn Planner>; 3] = [
                Box::new(InProcessPlanner::new(grid.clone(), rules)),
                group(MeetRule::Paper)?,
                group(MeetRule::Optimal)?,
            ];
            for (method, planner) in planners.iter_mut().enumerate() {
                let (outcome, time_ms) = timed(&mut **planner, request, experiment.repeats)?;
                rows.push(Row {
                    scale,
                    seed,
                    method,
                    engine: outcome.engine,
                    found: outcome.path.is_some(),
                    points: outcome.path.as_ref().map_or(0, |p| p.cells.len()),
                    cost: outcome.path.as_ref().map_or(0.0, |p| p.cost),
                    expansions: outcome.expansions,
                    time_ms,
                });
            }
        }
    }
    Ok(rows)
}

/// The last answer, and the median time over `repeats` runs (at least one).
fn timed(
    planner: &mut dyn Planner,
    request: PlanRequest,
    repeats: u32,
) -> Result<(PlanOutcome, f64), PlanError> {
    let mut times = Vec::new();
    let mut outcome = planner.plan(request)?;
    times.push(outcome.elapsed.as_secs_f64() * 1e3);
    for _ in 1..repeats {
        outcome = planner.plan(request)?;
        times.push(outcome.elapsed.as_secs_f64() * 1e3);
    }
    times.sort_by(f64::total_cmp);
    Ok((outcome, percentile(&times, 0.5)))
}
