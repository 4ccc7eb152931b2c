//! What a map patch costs the planner: rebuilt in place around it ([`MapSpec::patch`],
//! [`Planner::update_map`]) against built anew, as the service did before, on the patches of
//! a [`PatchSequence`]; the first few are also built anew, and the patched map and planner must equal the
//! new ones (the map cell for cell, the answers cost for cost).

use crate::costs::CostBenchError;
use planner::planning_map::{MapSpec, PlanningMap};
use planner::{InProcessPlanner, Planner, Settings};
use search::{Cell, Grid, MoveRules, Rect};
use std::time::Instant;

/// Patches of each size that are also built anew (a rebuild of a large map takes long).
const REBUILDS: usize = 3;

/// Queries asked of the patched planner and of the new one after each rebuild.
const CHECKED_QUERIES: usize = 8;

/// One patch size at one weight.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct PatchRow {
    pub weight: f64,
    /// The side of the square patched, cells (at most the map's).
    pub side: u32,
    pub patches: usize,
    /// Microseconds a patch took in place, mean and largest: the planning map (obstacles
    /// grown by the robot, the inflation) and the planner's tables rebuilt where it reaches.
    pub mean_us: f64,
    pub max_us: f64,
    /// Microseconds of building the planning map and the planner anew on the patched
    /// obstacles (the first few patches), mean.
    pub rebuild_mean_us: f64,
}

/// What a map is patched with.
pub struct PatchSetup<'a> {
    pub map: &'a str,
    pub obstacles: &'a Grid,
    pub spec: &'a MapSpec,
    pub weight: f64,
    pub settings: Settings,
    /// Queries whose answers a patched planner and a new one must agree on.
    pub queries: &'a [(Cell, Cell)],
}

/// Patches of a square of `side` cells (at most the map's): one blocks a random 30 % of a
/// random square's cells, the next puts them back, so the map stays the map.
#[derive(Debug, Clone)]
pub struct PatchSequence {
    side: u32,
    random: u64,
    /// The last patch's rectangle and its cells before it.
    put_back: Option<(Rect, Grid)>,
}

impl PatchSequence {
    pub fn new(side: u32, seed: u64) -> Self {
        Self {
            side,
            random: seed | 1,
            put_back: None,
        }
    }

    fn next_random(&mut self) -> u64 {
        self.random ^= self.random << 13;
        self.random ^= self.random >> 7;
        self.random ^= self.random << 17;
        self.random
    }

    /// Makes the next patch on `obstacles`; returns the rectangle it changed.
    pub fn next_on(&mut self, obstacles: &mut Grid) -> Rect {
        if let Some((rect, cells)) = self.put_back.take() {
            let whole = Rect::whole(rect.width, rect.height);
            obstacles.copy_rect(&cells, whole, Cell::new(rect.x, rect.y));
            return rect;
        }
        let (width, height) = (obstacles.width(), obstacles.height());
        let (side_x, side_y) = (self.side.min(width), self.side.min(height));
        let x = (self.next_random() % u64::from(width - side_x + 1)) as u32;
        let y = (self.next_random() % u64::from(height - side_y + 1)) as u32;
        let rect = Rect::new(x, y, side_x, side_y);
        self.put_back = Some((rect, obstacles.window(rect)));
        for cell in rect.cells() {
            if self.next_random() % 10 < 3 {
                obstacles.set_passable(cell, false);
            }
        }
        rect
    }
}

/// Measures `count` patches of a square of `side` cells.
pub fn measure(
    setup: &PatchSetup<'_>,
    side: u32,
    count: usize,
) -> Result<PatchRow, CostBenchError> {
    let mut obstacles = setup.obstacles.clone();
    let mut map = setup.spec.build(&obstacles)?;
    let mut planner = planner_on(&map, setup);
    let mut patches = PatchSequence::new(side, 0x9e37_79b9_7f4a_7c15 ^ u64::from(side));
    let (mut times, mut rebuilds) = (Vec::new(), Vec::new());
    for patch in 0..count {
        let rect = patches.next_on(&mut obstacles);
        let started = Instant::now();
        let changed = setup.spec.patch(&obstacles, &mut map, rect)?;
        planner
            .update_map(&map.grid, map.costs.as_ref(), changed)
            .map_err(|source| plan_error(setup, source))?;
        times.push(started.elapsed().as_secs_f64() * 1e6);
        if patch < REBUILDS {
            let started = Instant::now();
            let built = setup.spec.build(&obstacles)?;
            let mut fresh = planner_on(&built, setup);
            rebuilds.push(started.elapsed().as_secs_f64() * 1e6);
            if built != map {
                return Err(CostBenchError::PatchDiffers {
                    map: setup.map.to_string(),
                    side,
                    patch,
                });
            }
            check_answers(setup, &mut planner, &mut fresh, &built.grid)?;
        }
    }
    let mean = |values: &[f64]| values.iter().sum::<f64>() / values.len().max(1) as f64;
    Ok(PatchRow {
        weight: setup.weight,
        side,
        patches: count,
        mean_us: mean(&times),
        max_us: times.iter().copied().fold(0.0, f64::max),
        rebuild_mean_us: mean(&rebuilds),
    })
}

/// The planner the bench plans with on `map`, prepared for its engine.
fn planner_on(map: &PlanningMap, setup: &PatchSetup<'_>) -> InProcessPlanner {
    let costs = map.costs.as_ref().map(|layer| (layer, setup.weight));
    let mut planner =
        InProcessPlanner::new(map.grid.clone(), MoveRules::default()).weighted_by(costs);
    planner.prepare(setup.settings.engine);
    planner
}

fn plan_error(setup: &PatchSetup<'_>, source: planner::PlanError) -> CostBenchError {
    CostBenchError::Patch {
        map: setup.map.to_string(),
        source,
    }
}

/// The patched planner answers the first queries that fit `grid` at the new one's costs.
fn check_answers(
    setup: &PatchSetup<'_>,
    patched: &mut InProcessPlanner,
    fresh: &mut InProcessPlanner,
    grid: &Grid,
) -> Result<(), CostBenchError> {
    let fitting =
        (setup.queries.iter()).filter(|&&(start, goal)| grid.check_query(start, goal).is_ok());
    for &(start, goal) in fitting.take(CHECKED_QUERIES) {
        let request = setup.settings.request(start, goal);
        let cost = |planner: &mut InProcessPlanner| {
            let outcome = planner
                .plan(request)
                .map_err(|source| plan_error(setup, source))?;
            Ok::<_, CostBenchError>(outcome.path.map_or(f64::INFINITY, |path| path.cost))
        };
        let (found, expected) = (cost(patched)?, cost(fresh)?);
        if !(found == expected || (found - expected).abs() <= 1e-9 * expected.max(1.0)) {
            return Err(CostBenchError::PatchedAnswer {
                map: setup.map.to_string(),
                start,
                goal,
                found,
                expected,
            });
        }
    }
    Ok(())
}
