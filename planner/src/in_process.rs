//! One search in this process.

use crate::error::check_same_size;
use crate::{AnsweredBy, Explored, PlanError, PlanOutcome, PlanRequest, Planner};
use search::costs::{CostLayer, MoveCosts};
use search::{
    Cell, Engine, Graph, GraphView, Grid, Heuristic, Jps, JumpMaps, MoveRules, Search,
    astar_resume, astar_within,
};
use std::time::Instant;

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
