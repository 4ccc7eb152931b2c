//! One search in this process.

use crate::error::{MapChange, check_same_size};
use crate::{AnsweredBy, Cancel, Explored, PlanError, PlanOutcome, PlanRequest, Planner};
use search::costs::{CostLayer, MoveCosts};
use search::{
    Cell, Engine, Graph, GraphView, Grid, Heuristic, Jps, Jpsw, JumpMaps, MoveRules, Rect, Search,
    astar_resume, astar_within, jpsw_resume, jpsw_within,
};
use std::time::Instant;

/// Expansions between two looks at the clock in a search with a deadline: microseconds of
/// A*, at worst milliseconds of long jumps on a big map; a look costs some 20 ns.
pub const EXPANSIONS_PER_CLOCK_LOOK: u64 = 256;

/// One search in this process: the baseline and the reference for every other mode.
pub struct InProcessPlanner {
    grid: Grid,
    graph: Graph,
    /// Traversal costs, when moves are weighted by them (A* or weighted jump point search then
    /// runs).
    costs: Option<MoveCosts>,
    /// The state of the search under way.
    pub(crate) scratch: Scratch,
    /// The states of searches set aside and finished since, kept for the next one set aside
    /// ([`crate::turns`]).
    pub(crate) spares: Vec<Scratch>,
    jump_maps: JumpMaps,
    /// Looked at with the deadline by [`Self::plan_by`] and [`Self::resume_by`].
    cancel: Option<Cancel>,
}

/// The state of one search, for either engine: reused from query to query, and set aside
/// with a long query while others take their turn.
#[derive(Debug, Default)]
pub(crate) struct Scratch {
    search: Search,
    jps: Jps,
    jpsw: Jpsw,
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
            scratch: Scratch::default(),
            spares: Vec::new(),
            jump_maps: Default::default(),
            cancel: None,
        }
    }

    /// The same planner with every move weighted by the traversal costs of `layer` at
    /// `weight` ([`search::costs`]); a weight of 0 leaves the moves as they are.
    pub fn with_costs(self, layer: &CostLayer, weight: f64) -> Self {
        let costs = (weight > 0.0).then(|| MoveCosts::new(&self.grid, layer, weight));
        Self { costs, ..self }
    }

    /// The same planner with every move weighted by `costs` (a table's factors:
    /// [`MoveCosts::with_factors`]).
    pub fn with_move_costs(self, costs: MoveCosts) -> Self {
        let costs = Some(costs);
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

    /// The engine that answers `request` here: the one asked for where it applies, jump
    /// point search on weighted moves the weighted one ([`Engine::resolve`]).
    pub fn engine_for(&self, request: &PlanRequest) -> Engine {
        let weighted = self.costs.is_some();
        request
            .engine
            .resolve(self.rules(), request.heuristic, weighted)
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
        let engine = engine.resolve(self.rules(), Heuristic::Octile, self.costs.is_some());
        let grid = &self.grid;
        let terrain = |x, y| grid.terrain(Cell::new(x, y)).code();
        let costs = self.costs.as_ref().map(MoveCosts::view);
        self.jump_maps
            .prepare(engine, grid.width(), grid.height(), terrain, costs);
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

    /// Answers `request`, failing with [`PlanError::OutOfTime`] once `deadline` has passed
    /// (looked at every [`EXPANSIONS_PER_CLOCK_LOOK`] expansions).
    pub fn plan_by(
        &mut self,
        request: PlanRequest,
        deadline: Option<Instant>,
    ) -> Result<PlanOutcome, PlanError> {
        self.search_by(request, deadline, true)
    }

    /// Goes on with the search for `request` that [`Self::plan_within`] gave up on (no other
    /// query since) until it ends or `deadline` passes, as [`Self::plan_by`].
    pub fn resume_by(
        &mut self,
        request: PlanRequest,
        deadline: Option<Instant>,
    ) -> Result<PlanOutcome, PlanError> {
        self.search_by(request, deadline, false)
    }

    fn search_by(
        &mut self,
        request: PlanRequest,
        deadline: Option<Instant>,
        mut fresh: bool,
    ) -> Result<PlanOutcome, PlanError> {
        let started = Instant::now();
        let slice = match deadline.is_some() || self.cancel.is_some() {
            true => EXPANSIONS_PER_CLOCK_LOOK,
            false => u64::MAX,
        };
        loop {
            if let Some(outcome) = self.search_within(request, slice, fresh)? {
                let elapsed = started.elapsed();
                return Ok(PlanOutcome { elapsed, ..outcome });
            }
            fresh = false;
            if self.cancel.as_ref().is_some_and(Cancel::is_raised) {
                return Err(PlanError::Cancelled);
            }
            if deadline.is_some_and(|at| Instant::now() >= at) {
                let limit = request.time_limit.unwrap_or_default();
                return Err(PlanError::OutOfTime { limit });
            }
        }
    }

    pub(crate) fn search_within(
        &mut self,
        request: PlanRequest,
        limit: u64,
        fresh: bool,
    ) -> Result<Option<PlanOutcome>, PlanError> {
        let started = Instant::now();
        self.grid.check_query(request.start, request.goal)?;
        let engine = self.engine_for(&request);
        let (start, goal, heuristic) = (request.start, request.goal, request.heuristic);
        // The jump point searches run on the maps of the start's terrain.
        let grid = &self.grid;
        let (code, width, height) = (grid.terrain(start).code(), grid.width(), grid.height());
        let terrain = |x, y| grid.terrain(Cell::new(x, y)).code();
        let outcome = match engine {
            Engine::Astar if fresh => astar_within(
                &mut self.scratch.search,
                weighted(&self.graph, &self.costs),
                start,
                goal,
                heuristic,
                limit,
            ),
            Engine::Astar => astar_resume(
                &mut self.scratch.search,
                weighted(&self.graph, &self.costs),
                goal,
                limit,
            ),
            Engine::Jps | Engine::JpsPlus => {
                let jumps = self.jump_maps.source(engine, code, width, height, terrain);
                if fresh {
                    jumps.search_within(&mut self.scratch.jps, start, goal, heuristic, limit)
                } else {
                    jumps.resume(&mut self.scratch.jps, goal, limit)
                }
            }
            Engine::Jpsw => {
                let costs = self.costs.as_ref().map(MoveCosts::view);
                let maps = &mut self.jump_maps;
                let cells = maps.cost_cells(code, width, height, terrain, costs);
                let search = &mut self.scratch.jpsw;
                if fresh {
                    jpsw_within(search, cells, start, goal, heuristic, limit)
                } else {
                    jpsw_resume(search, cells, goal, limit)
                }
            }
        };
        let Some(outcome) = outcome else {
            return Ok(None);
        };
        let explored = request.explored.then(|| {
            let view = self.graph.view();
            let closed = |node| match engine {
                Engine::Astar => self.scratch.search.is_closed(node),
                Engine::Jps | Engine::JpsPlus => self.scratch.jps.is_closed(node),
                Engine::Jpsw => self.scratch.jpsw.is_closed(node),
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

    fn is_weighted(&self) -> bool {
        self.costs.is_some()
    }

    fn plan(&mut self, request: PlanRequest) -> Result<PlanOutcome, PlanError> {
        self.plan_by(request, request.deadline(Instant::now()))
    }

    fn cancel_with(&mut self, cancel: Cancel) {
        self.cancel = Some(cancel);
    }

    fn update_map(
        &mut self,
        grid: &Grid,
        costs: Option<&CostLayer>,
        changed: Rect,
    ) -> Result<(), PlanError> {
        check_same_size(&self.grid, grid)?;
        let costs = match &self.costs {
            Some(_) => Some(costs.ok_or(MapChange::NoCosts)?),
            None => None,
        };
        (self.grid).copy_rect(grid, changed, Cell::new(changed.x, changed.y));
        if let (Some(moves), Some(layer)) = (&mut self.costs, costs) {
            moves.update(&self.grid, layer, changed);
        }
        self.graph.update(&self.grid, changed);
        let grid = &self.grid;
        let terrain = |x, y| grid.terrain(Cell::new(x, y)).code();
        let costs = self.costs.as_ref().map(MoveCosts::view);
        (self.jump_maps).update(changed, grid.width(), grid.height(), terrain, costs);
        Ok(())
    }
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;
    use crate::Settings;
    use search::random::random_grid;
    use std::time::Duration;

    /// Settings of the tests: the octile heuristic, `engine`, `time_limit`.
    pub(crate) fn octile(engine: Engine, time_limit: Option<Duration>) -> Settings {
        Settings {
            heuristic: Heuristic::Octile,
            engine,
            time_limit,
        }
    }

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
            let request = octile(engine, None).request(start, goal);
            let whole = planner.plan_within(request, u64::MAX).unwrap().unwrap();
            assert!(whole.expansions > 3, "{engine}: {}", whole.expansions);
            // 3 expansions, then the rest but the goal's pop, then that pop: only a search that
            // goes on where it stopped finishes on the last one.
            assert_eq!(planner.plan_within(request, 3).unwrap(), None, "{engine}");
            let rest = whole.expansions - 3;
            let resume = |planner: &mut InProcessPlanner, limit| {
                planner.search_within(request, limit, false).unwrap()
            };
            assert_eq!(resume(&mut planner, rest), None, "{engine}");
            let resumed = resume(&mut planner, 1).unwrap();
            assert_eq!(resumed.path, whole.path, "{engine}");
            assert_eq!(resumed.expansions, whole.expansions, "{engine}");
        }
    }

    /// A planner on a random 300 x 300 map and a query across it that takes more than one
    /// look at the clock; the start's right neighbour is free too.
    fn long_query() -> (InProcessPlanner, Cell, Cell) {
        let mut grid = random_grid(300, 300, 0.3, 5).unwrap();
        let (start, goal) = (Cell::new(0, 0), Cell::new(299, 299));
        for cell in [start, goal, Cell::new(1, 0)] {
            grid.set_passable(cell, true);
        }
        (
            InProcessPlanner::new(grid, MoveRules::default()),
            start,
            goal,
        )
    }

    /// A query past its time limit fails at the next look at the clock; one within it gets
    /// the answer of a search without a limit; one of fewer expansions than go between two
    /// looks is answered whatever its limit.
    #[test]
    fn a_search_stops_at_its_time_limit() {
        let (mut planner, start, goal) = long_query();
        for engine in Engine::ALL {
            planner.prepare(engine);
            let request = |goal, time_limit| octile(engine, time_limit).request(start, goal);
            let whole = planner.plan(request(goal, None)).unwrap();
            assert!(whole.expansions > EXPANSIONS_PER_CLOCK_LOOK, "{engine}");
            let none = Some(Duration::ZERO);
            match planner.plan(request(goal, none)) {
                Err(PlanError::OutOfTime { limit }) => assert_eq!(limit, Duration::ZERO),
                other => panic!("{engine}: {other:?}"),
            }
            let hour = Some(Duration::from_secs(3600));
            let within = planner.plan(request(goal, hour)).unwrap();
            assert_eq!(within.path, whole.path, "{engine}");
            assert_eq!(within.expansions, whole.expansions, "{engine}");
            let near = planner.plan(request(Cell::new(1, 0), none)).unwrap();
            assert_eq!(near.path.map(|p| p.cost), Some(1.0), "{engine}");
        }
    }

    #[test]
    fn a_raised_cancel_stops_the_search_and_a_lowered_one_does_not() {
        let (mut planner, start, goal) = long_query();
        let cancel = Cancel::default();
        planner.cancel_with(cancel.clone());
        for engine in Engine::ALL {
            planner.prepare(engine);
            let request = octile(engine, None).request(start, goal);
            let whole = planner.plan(request).unwrap();
            assert!(whole.expansions > EXPANSIONS_PER_CLOCK_LOOK, "{engine}");
            cancel.raise();
            assert!(
                matches!(planner.plan(request), Err(PlanError::Cancelled)),
                "{engine}"
            );
            cancel.lower();
            assert_eq!(planner.plan(request).unwrap().path, whole.path, "{engine}");
        }
    }
}
