//! Serving planners: where queries are answered ([`Mode`]), the planner a mode starts, and
//! how a planner answers a [`Feed`] whose requests come as they come.

use crate::feed::Feed;
use crate::group::{GroupError, GroupOptions, GroupPlanner};
use planner::{InProcessPlanner, PlanError, Planner};
use search::costs::CostLayer;
use search::{Engine, Grid, MoveRules};
use std::time::Duration;

/// How long a planner waiting for requests goes at most without looking after itself.
pub const IDLE_CHECK: Duration = Duration::from_millis(100);

/// A planner that answers the requests of a feed.
pub trait Serve: Planner {
    /// Answers the requests of `feed` as they come, until it pauses and nothing is left in
    /// flight.
    fn serve(&mut self, feed: &mut dyn Feed) -> Result<(), PlanError>;
}

/// Where queries are answered.
#[derive(Debug, Clone)]
pub enum Mode {
    /// One search in this process.
    InProcess,
    /// The process group.
    Group(GroupOptions),
}

/// The planner `mode` asks for, on `grid` (a group's workers are started and up), prepared
/// for queries with `engine` ([`InProcessPlanner::prepare`]), its moves weighted by `costs`
/// (a cost layer and its weight) when given.
pub fn start_planner(
    grid: Grid,
    rules: MoveRules,
    mode: Mode,
    engine: Engine,
    costs: Option<(&CostLayer, f64)>,
) -> Result<Box<dyn Serve>, GroupError> {
    start_planner_on(
        InProcessPlanner::new(grid, rules).weighted_by(costs),
        mode,
        engine,
    )
}

/// The planner `mode` asks for around `local`, the search in this process on the map (and
/// the costs) every query is planned on, prepared for queries with `engine`.
pub fn start_planner_on(
    mut local: InProcessPlanner,
    mode: Mode,
    engine: Engine,
) -> Result<Box<dyn Serve>, GroupError> {
    Ok(match mode {
        Mode::InProcess => {
            local.prepare(engine);
            Box::new(local)
        }
        Mode::Group(options) => Box::new(GroupPlanner::start(local, options, engine)?),
    })
}
