//! Answering one query at a time.

use crate::feed::{Feed, ListFeed, Next};
use crate::group::GroupError;
use iceoryx2::port::listener::ListenerWaitError;
use search::costs::{CostLayer, MoveCosts};
use search::{
    Cell, Engine, Graph, GraphView, Grid, Heuristic, Jps, JumpMaps, MoveRules, Path, QueryError,
    Search, astar_resume, astar_within,
};
use shared::robot::Robot;
use shared::{HalfHeader, ipc_err};
use std::time::{Duration, Instant};
use tracker::costs::{CostAware, DEFAULT_TOLERANCE};
use tracker::pipeline::Outcome;

/// One planning query.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PlanRequest {
    pub start: Cell,
    pub goal: Cell,
    pub heuristic: Heuristic,
    /// The engine asked for; A* runs where it does not apply ([`Engine::resolve`]).
    pub engine: Engine,
    /// Also return the cells each side closed (for pictures; costs a copy of them).
    pub explored: bool,
}

/// The answer to a query.
#[derive(Debug, Clone, PartialEq)]
pub struct PlanOutcome {
    /// `None` when the goal cannot be reached from the start.
    pub path: Option<Path>,
    /// The engine that ran.
    pub engine: Engine,
    /// Nodes (jump points, for jump point search) expanded, over all searches of the query.
    pub expansions: u64,
    /// Time spent answering, validation included.
    pub elapsed: Duration,
    /// The cost is provably the optimum: the heuristic is admissible under the move rules
    /// (and, in the group, the stopping rule is the optimal one).
    pub optimal: bool,
    /// Who searched.
    pub answered_by: AnsweredBy,
    /// How the two sides shared the work, when a pair of the group answered.
    pub group: Option<GroupStats>,
    /// When the request asked for it.
    pub explored: Option<Explored>,
}

/// Who answered a query.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum AnsweredBy {
    /// The one-process planner.
    InProcess,
    /// The group's coordinator, with its own search: the query took no more than the
    /// inline budget of expansions.
    Coordinator,
    /// A forward/backward pair of the group.
    Pair,
}

/// The cells a query's searches closed, and where the two sides met.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Explored {
    pub forward: Vec<Cell>,
    /// Empty for the single-process A*.
    pub backward: Vec<Cell>,
    pub meet: Option<Cell>,
}

/// How a query was shared between the two workers of a pair.
#[derive(Debug, Clone, Copy, Default, PartialEq, serde::Serialize)]
pub struct GroupStats {
    pub expansions_fwd: u64,
    pub expansions_bwd: u64,
    /// Batches of closed nodes, both directions.
    pub batches: u64,
    /// Closed nodes streamed, both directions.
    pub nodes_streamed: u64,
    /// Frontier reports received by the coordinator.
    pub reports: u64,
    /// Every message of the query: the start and stop commands (to two workers each),
    /// the batches, the reports sent and the two half paths.
    pub messages: u64,
    /// Worker time spent sending and receiving, and spent expanding (both workers).
    pub messaging_ns: u64,
    pub search_ns: u64,
}

impl GroupStats {
    pub fn from_halves(fwd: &HalfHeader, bwd: &HalfHeader, reports_received: u64) -> Self {
        let batches = fwd.batches_sent + bwd.batches_sent;
        Self {
            expansions_fwd: fwd.expansions,
            expansions_bwd: bwd.expansions,
            batches,
            nodes_streamed: fwd.nodes_sent + bwd.nodes_sent,
            reports: reports_received,
            messages: 4 + batches + fwd.reports_sent + bwd.reports_sent + 2,
            messaging_ns: fwd.messaging_ns + bwd.messaging_ns,
            search_ns: fwd.search_ns + bwd.search_ns,
        }
    }
}

/// Why a query could not be answered.
#[derive(Debug, thiserror::Error)]
pub enum PlanError {
    #[error(transparent)]
    Query(#[from] QueryError),
    #[error("process group failed")]
    Group(#[from] GroupError),
    #[error(transparent)]
    MapChange(#[from] MapChange),
}

/// Something that answers planning queries on one map.
pub trait Planner {
    fn grid(&self) -> &Grid;
    fn rules(&self) -> MoveRules;
    fn mode(&self) -> &'static str;
    fn plan(&mut self, request: PlanRequest) -> Result<PlanOutcome, PlanError>;

    /// Forward/backward pairs the planner runs (0 for one process).
    fn pairs(&self) -> usize {
        0
    }

    /// Pairs of workers replaced after a crash (their queries were run again).
    fn restarts(&self) -> u64 {
        0
    }

    /// Looks after the planner between queries (the group replaces workers that died).
    fn tend(&mut self) -> Result<(), PlanError> {
        Ok(())
    }

    /// Smooths a path planned by this planner against the real obstacles `obstacles` (the
    /// planner's own grid is grown by the robot's radius), keeping to the traversal `costs`
    /// it was planned on when given, and simulates the robot when `track` is set. In process
    /// by default; the group hands it to its tracker process.
    fn smooth(
        &mut self,
        obstacles: &Grid,
        path: &[Cell],
        robot: &Robot,
        track: bool,
        costs: Option<&CostLayer>,
    ) -> Result<Outcome, PlanError> {
        let costs = costs.map(|layer| CostAware {
            layer,
            tolerance: DEFAULT_TOLERANCE,
        });
        Ok(tracker::pipeline::run(obstacles, path, robot, track, costs))
    }

    /// Plans on `grid`, of the same size as the map it replaces, from now on, its moves
    /// weighted by `costs` when given (as they were or were not before: the layout of a
    /// group's shared map does not change), prepared for queries with `engine`. Called
    /// between queries (none is in flight).
    fn replace_map(
        &mut self,
        grid: Grid,
        engine: Engine,
        costs: Option<(&CostLayer, f64)>,
    ) -> Result<(), PlanError>;

    /// Answers many queries, calling `done` with each request's index as its answer is
    /// ready (not necessarily in order: a planner may work on several at once). Errors of
    /// one query go to `done`; an error that stops the planner itself is returned.
    fn plan_all(
        &mut self,
        requests: &[PlanRequest],
        done: &mut dyn FnMut(usize, Result<PlanOutcome, PlanError>),
    ) -> Result<(), PlanError> {
        self.serve(&mut ListFeed::new(requests, done))
    }

    /// Answers the requests of `feed` as they come, until it pauses and nothing is left in
    /// flight. One at a time by default, sleeping on the feed's listener when it is empty
    /// and looking after the planner ([`Planner::tend`]) at least every [`IDLE_CHECK`].
    fn serve(&mut self, feed: &mut dyn Feed) -> Result<(), PlanError> {
        loop {
            match feed.next() {
                Next::Request(ticket, request) => match self.plan(request) {
                    Err(PlanError::Group(e)) => return Err(PlanError::Group(e)),
                    outcome => feed.answer(ticket, outcome),
                },
                Next::Pause => return Ok(()),
                Next::Empty => {
                    if crate::group::interrupted() {
                        return Err(GroupError::Interrupted.into());
                    }
                    if let Some(listener) = feed.listener() {
                        match listener.timed_wait(|_| {}, IDLE_CHECK) {
                            // A signal cut the wait short: seen at the next turn.
                            Ok(_) | Err(ListenerWaitError::InterruptSignal) => {}
                            Err(e) => {
                                return Err(
                                    GroupError::from(ipc_err("wait for requests")(e)).into()
                                );
                            }
                        }
                    }
                    self.tend()?;
                }
            }
        }
    }
}

/// How long a planner waiting for requests goes at most without looking after itself.
pub const IDLE_CHECK: Duration = Duration::from_millis(100);

/// Where queries are answered.
#[derive(Debug, Clone)]
pub enum Mode {
    /// One search in this process.
    InProcess,
    /// The process group.
    Group(crate::group::GroupOptions),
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
) -> Result<Box<dyn Planner>, GroupError> {
    let mut local = InProcessPlanner::new(grid, rules).weighted_by(costs);
    Ok(match mode {
        Mode::InProcess => {
            local.prepare(engine);
            Box::new(local)
        }
        Mode::Group(options) => {
            Box::new(crate::group::GroupPlanner::start(local, options, engine)?)
        }
    })
}

/// One search in this process: the baseline and the reference for every other mode.
pub struct InProcessPlanner {
    grid: Grid,
    graph: Graph,
    /// Traversal costs, when moves are weighted by them (A* then runs for every query).
    costs: Option<MoveCosts>,
    search: Search,
    jps: Jps,
    jump_maps: JumpMaps,
}

/// The graph a search runs on: the moves, weighted by the costs when there are any.
fn weighted<'a>(graph: &'a Graph, costs: &'a Option<MoveCosts>) -> GraphView<'a> {
    match costs {
        Some(costs) => graph.view().with_costs(costs.view()),
        None => graph.view(),
    }
}

impl InProcessPlanner {
    pub fn new(grid: Grid, rules: MoveRules) -> Self {
        let graph = Graph::new(&grid, rules);
        Self {
            grid,
            graph,
            costs: None,
            search: Search::new(),
            jps: Jps::new(),
            jump_maps: Default::default(),
        }
    }

    /// The same planner with every move weighted by the traversal costs of `layer` at
    /// `weight` ([`search::costs`]); a weight of 0 leaves the moves as they are.
    pub fn with_costs(self, layer: &CostLayer, weight: f64) -> Self {
        let costs = (weight > 0.0).then(|| MoveCosts::new(&self.grid, layer, weight));
        Self { costs, ..self }
    }

    /// [`Self::with_costs`] when `costs` (a layer and its weight) are given.
    pub fn weighted_by(self, costs: Option<(&CostLayer, f64)>) -> Self {
        match costs {
            Some((layer, weight)) => self.with_costs(layer, weight),
            None => self,
        }
    }

    /// The move costs, when moves are weighted.
    pub fn costs(&self) -> Option<&MoveCosts> {
        self.costs.as_ref()
    }

    /// The graph its searches run on (weighted by its costs, when it has any).
    pub fn view(&self) -> GraphView<'_> {
        weighted(&self.graph, &self.costs)
    }

    /// The engine that answers `request` here: A* on weighted moves (jump point search
    /// assumes uniform ones), else the one asked for where it applies.
    pub fn engine_for(&self, request: &PlanRequest) -> Engine {
        match self.costs {
            Some(_) => Engine::Astar,
            None => request.engine.resolve(self.rules(), request.heuristic),
        }
    }

    /// A planner that has built what `engine` needs ([`Self::prepare`]).
    pub fn prepared(grid: Grid, rules: MoveRules, engine: Engine) -> Self {
        let mut planner = Self::new(grid, rules);
        planner.prepare(engine);
        planner
    }

    /// Builds what `engine` needs for every terrain of the map (the jump tables of `jps+`:
    /// tens of milliseconds on a million cells), so that no query pays for it.
    pub fn prepare(&mut self, engine: Engine) {
        if self.costs.is_some() {
            return; // A* runs for every query: no tables to build
        }
        let engine = engine.resolve(self.rules(), Heuristic::Octile);
        let grid = &self.grid;
        let terrain = |x, y| grid.terrain(Cell::new(x, y)).code();
        self.jump_maps
            .prepare(engine, grid.width(), grid.height(), terrain);
    }

    /// The move table of the planner's grid.
    pub fn graph(&self) -> &Graph {
        &self.graph
    }

    /// Answers `request` unless that takes more than `limit` expansions (`Ok(None)`).
    pub fn plan_within(
        &mut self,
        request: PlanRequest,
        limit: u64,
    ) -> Result<Option<PlanOutcome>, PlanError> {
        self.search_within(request, limit, true)
    }

    /// Goes on with the search for `request` that [`Self::plan_within`] gave up on (no other
    /// query since), for at most `limit` more expansions.
    pub fn resume_within(
        &mut self,
        request: PlanRequest,
        limit: u64,
    ) -> Result<Option<PlanOutcome>, PlanError> {
        self.search_within(request, limit, false)
    }

    fn search_within(
        &mut self,
        request: PlanRequest,
        limit: u64,
        fresh: bool,
    ) -> Result<Option<PlanOutcome>, PlanError> {
        let started = Instant::now();
        self.grid.check_query(request.start, request.goal)?;
        let engine = self.engine_for(&request);
        let (start, goal, heuristic) = (request.start, request.goal, request.heuristic);
        let outcome = match engine {
            Engine::Astar if fresh => astar_within(
                &mut self.search,
                weighted(&self.graph, &self.costs),
                start,
                goal,
                heuristic,
                limit,
            ),
            Engine::Astar => astar_resume(
                &mut self.search,
                weighted(&self.graph, &self.costs),
                goal,
                limit,
            ),
            Engine::Jps | Engine::JpsPlus => {
                let grid = &self.grid;
                let (code, width, height) =
                    (grid.terrain(start).code(), grid.width(), grid.height());
                let terrain = |x, y| grid.terrain(Cell::new(x, y)).code();
                let jumps = self.jump_maps.source(engine, code, width, height, terrain);
                if fresh {
                    jumps.search_within(&mut self.jps, start, goal, heuristic, limit)
                } else {
                    jumps.resume(&mut self.jps, goal, limit)
                }
            }
        };
        let Some(outcome) = outcome else {
            return Ok(None);
        };
        let explored = request.explored.then(|| {
            let view = self.graph.view();
            let closed = |node| match engine {
                Engine::Astar => self.search.is_closed(node),
                Engine::Jps | Engine::JpsPlus => self.jps.is_closed(node),
            };
            let forward = (0..self.grid.height())
                .flat_map(|y| (0..self.grid.width()).map(move |x| Cell::new(x, y)))
                .filter(|&cell| closed(view.node(cell)))
                .collect();
            Explored {
                forward,
                ..Explored::default()
            }
        });
        Ok(Some(PlanOutcome {
            path: outcome.path,
            engine,
            expansions: outcome.expansions,
            elapsed: started.elapsed(),
            optimal: request.heuristic.is_admissible(self.graph.rules()),
            answered_by: AnsweredBy::InProcess,
            group: None,
            explored,
        }))
    }
}

impl Planner for InProcessPlanner {
    fn grid(&self) -> &Grid {
        &self.grid
    }

    fn rules(&self) -> MoveRules {
        self.graph.rules()
    }

    fn mode(&self) -> &'static str {
        "inproc"
    }

    fn plan(&mut self, request: PlanRequest) -> Result<PlanOutcome, PlanError> {
        let outcome = self.plan_within(request, u64::MAX)?;
        Ok(outcome.expect("a search without a limit finishes"))
    }

    fn replace_map(
        &mut self,
        grid: Grid,
        engine: Engine,
        costs: Option<(&CostLayer, f64)>,
    ) -> Result<(), PlanError> {
        check_same_size(&self.grid, &grid)?;
        *self = Self::new(grid, self.rules()).weighted_by(costs);
        self.prepare(engine);
        Ok(())
    }
}

/// A new map must have the size of the one it replaces: queries and clients hold cells.
pub(crate) fn check_same_size(old: &Grid, new: &Grid) -> Result<(), MapChange> {
    if (old.width(), old.height()) == (new.width(), new.height()) {
        Ok(())
    } else {
        Err(MapChange {
            old: (old.width(), old.height()),
            new: (new.width(), new.height()),
        })
    }
}

/// A map replaced by one of another size.
#[derive(Debug, Clone, thiserror::Error)]
#[error("a {}x{} map cannot replace the {}x{} one", new.0, new.1, old.0, old.1)]
pub struct MapChange {
    old: (u32, u32),
    new: (u32, u32),
}

#[cfg(test)]
mod tests {
    use super::*;
    use search::random::random_grid;

    /// A search given up on and then resumed goes on where it stopped and gives the answer of
    /// one that ran through, with every engine.
    #[test]
    fn a_resumed_search_gives_the_whole_search_answer() {
        let mut grid = random_grid(80, 60, 0.3, 5).unwrap();
        let (start, goal) = (Cell::new(0, 0), Cell::new(79, 59));
        grid.set_passable(start, true);
        grid.set_passable(goal, true);
        let mut planner = InProcessPlanner::new(grid, MoveRules::default());
        for engine in Engine::ALL {
            planner.prepare(engine);
            let request = PlanRequest {
                start,
                goal,
                heuristic: Heuristic::Octile,
                engine,
                explored: false,
            };
            let whole = planner.plan_within(request, u64::MAX).unwrap().unwrap();
            assert!(whole.expansions > 3, "{engine}: {}", whole.expansions);
            // 3 expansions, then the rest but the goal's pop, then that pop: only a search that
            // goes on where it stopped finishes on the last one.
            assert_eq!(planner.plan_within(request, 3).unwrap(), None, "{engine}");
            let rest = whole.expansions - 3;
            assert_eq!(
                planner.resume_within(request, rest).unwrap(),
                None,
                "{engine}"
            );
            let resumed = planner.resume_within(request, 1).unwrap().unwrap();
            assert_eq!(resumed.path, whole.path, "{engine}");
            assert_eq!(resumed.expansions, whole.expansions, "{engine}");
        }
    }
}
