//! Who finishes a query that the coordinator's inline try did not, and how: a pair with the
//! query's engine, a pair with A*, or the coordinator's own search.
//!
//! A pair's answer pays wake-ups in three processes, and on two cores the pair's race of two
//! jump point searches does not always beat one search (a map where both directions cost the
//! same, say), while two A* searches that meet in the middle and prune each other (NBA*) can
//! beat jump point search where jumps are short (a maze of one-cell corridors). Which wins
//! depends on the map, the machine and the length of the query (the pair's fixed cost
//! weighs on short ones), so the router measures.
//!
//! Queries are grouped by their start-goal distance into classes a power of two wide. In
//! each class the router keeps, per route, a moving average of the logarithm of the time per
//! cell of distance (one slow run, a worker's first query that fills its tables or a
//! preempted one, moves it by at most a factor of [`STEP_AT_MOST`]), sends each long query
//! the cheapest way and now and then another way, so that every average stays current as
//! the queries change. A route `ratio` times slower than the best is tried after [`EXPLORE`]
//! x ratio² long queries of its class, so trying it costs at most 1/(4 x EXPLORE) of the
//! time (the worst case is ratio 2). The first class takes turns until every route has
//! [`WARM_UP`] measurements and starts from their median; a new class starts from the
//! averages of the nearest measured one, which count as one measurement.

use search::{Cell, Engine, Heuristic};
use std::time::Duration;

/// Long queries between two tries of a slower route, per unit of the square of the ratio of
/// its average to the best one's.
const EXPLORE: f64 = 16.0;
/// Whatever the ratio, a slower route is tried again after this many long queries.
const EXPLORE_AT_MOST: f64 = 1024.0;
/// The weight of a new measurement in a route's average, once it has 8 (before, the
/// average is the mean of the measurements so far).
const WEIGHT: f64 = 1.0 / 8.0;
/// The most one measurement moves an average, as a factor.
const STEP_AT_MOST: f64 = 4.0;
/// Measurements of every route before the first class's averages decide, from their
/// median.
const WARM_UP: u32 = 3;
/// Distance classes: 1 cell, up to 2, up to 4, ..., and the rest.
const CLASSES: usize = 14;

/// A way to finish a long query.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Route {
    /// A pair, both sides searching with this engine.
    Pair(Engine),
    /// The coordinator's search goes on where its inline try stopped.
    Coordinator,
}

/// One route's measure in one class.
#[derive(Debug, Clone, Copy)]
struct Slot {
    route: Route,
    /// The moving average of ln(seconds per cell of distance).
    log_rate: f64,
    /// The first measurements, whose median starts the average.
    first: [f64; WARM_UP as usize],
    /// Measurements in the average.
    samples: u32,
    /// Long queries of the class routed elsewhere since this route was last tried.
    since_tried: u32,
}

/// The routes of the queries of one engine (the one they resolve to) and distance class.
#[derive(Debug, Clone)]
struct Routes {
    engine: Engine,
    class: usize,
    /// Measurements every route needs before the averages decide.
    warm_up: u32,
    slots: Vec<Slot>,
}

/// The measures of every route, kept apart for each engine that queries resolve to and
/// each distance class.
#[derive(Debug, Default)]
pub struct Router {
    routes: Vec<Routes>,
}

impl Routes {
    /// A pair with the query's engine, the coordinator, and for jump point search a pair
    /// with A*; nothing measured yet.
    fn new(engine: Engine, class: usize) -> Self {
        let mut routes = vec![Route::Pair(engine), Route::Coordinator];
        if engine.is_jump_point_search() {
            routes.push(Route::Pair(Engine::Astar));
        }
        let slot = |route| Slot {
            route,
            log_rate: 0.0,
            first: [0.0; WARM_UP as usize],
            samples: 0,
            since_tried: 0,
        };
        Self {
            engine,
            class,
            warm_up: WARM_UP,
            slots: routes.into_iter().map(slot).collect(),
        }
    }

    /// A new class that starts from this one's averages, each as one measurement.
    fn seed(&self, class: usize) -> Self {
        let mut seeded = self.clone();
        seeded.class = class;
        seeded.warm_up = 1;
        for slot in &mut seeded.slots {
            slot.samples = 1;
            slot.since_tried = 0;
        }
        seeded
    }

    fn choose(&mut self) -> Route {
        let fewest = self.slots.iter().min_by_key(|s| s.samples).expect("routes");
        if fewest.samples < self.warm_up {
            return fewest.route;
        }
        let best = self
            .slots
            .iter()
            .map(|s| s.log_rate)
            .fold(f64::INFINITY, f64::min);
        let mut chosen = None;
        for slot in &mut self.slots {
            if slot.log_rate == best {
                continue;
            }
            let ratio = (slot.log_rate - best).exp();
            let wait = (EXPLORE * ratio * ratio).min(EXPLORE_AT_MOST);
            if chosen.is_none() && f64::from(slot.since_tried) >= wait {
                slot.since_tried = 0;
                chosen = Some(slot.route);
            } else {
                slot.since_tried = slot.since_tried.saturating_add(1);
            }
        }
        chosen.unwrap_or_else(|| {
            let fastest = self.slots.iter().find(|s| s.log_rate == best);
            fastest.expect("a route has the best average").route
        })
    }

    fn record(&mut self, route: Route, rate: f64) {
        let warm_up = self.warm_up;
        let Some(slot) = self.slots.iter_mut().find(|s| s.route == route) else {
            return;
        };
        let log_rate = rate.max(f64::MIN_POSITIVE).ln();
        slot.samples = slot.samples.saturating_add(1);
        if slot.samples <= warm_up {
            let first = &mut slot.first[..warm_up as usize];
            first[slot.samples as usize - 1] = log_rate;
            if slot.samples == warm_up {
                first.sort_by(f64::total_cmp);
                slot.log_rate = first[first.len() / 2];
            }
        } else {
            let weight = (1.0 / f64::from(slot.samples)).max(WEIGHT);
            let step = STEP_AT_MOST.ln();
            slot.log_rate += weight * (log_rate - slot.log_rate).clamp(-step, step);
        }
        tracing::trace!(
            ?route,
            rate,
            average = slot.log_rate.exp(),
            "route measured"
        );
    }
}

impl Router {
    fn routes(&mut self, engine: Engine, distance: f64) -> &mut Routes {
        let class = (distance.max(1.0).log2() as usize).min(CLASSES - 1);
        let at = match self
            .routes
            .iter()
            .position(|r| r.engine == engine && r.class == class)
        {
            Some(at) => at,
            None => {
                let nearest = self
                    .routes
                    .iter()
                    .filter(|r| {
                        r.engine == engine && r.slots.iter().all(|s| s.samples >= r.warm_up)
                    })
                    .min_by_key(|r| r.class.abs_diff(class));
                let routes = match nearest {
                    Some(nearest) => nearest.seed(class),
                    None => Routes::new(engine, class),
                };
                self.routes.push(routes);
                self.routes.len() - 1
            }
        };
        &mut self.routes[at]
    }

    /// The route for a long query whose engine is `engine`, over a start-goal distance of
    /// `distance` cells ([`distance`]).
    pub fn choose(&mut self, engine: Engine, distance: f64) -> Route {
        self.routes(engine, distance).choose()
    }

    /// Takes in the time a long query of `engine` over `distance` cells took over `route`.
    pub fn record(&mut self, engine: Engine, distance: f64, route: Route, elapsed: Duration) {
        let rate = elapsed.as_secs_f64() / distance.max(1.0);
        self.routes(engine, distance).record(route, rate);
    }
}

/// The octile distance from `start` to `goal`: what the router divides a query's time by.
pub fn distance(start: Cell, goal: Cell) -> f64 {
    let (dx, dy) = (start.x.abs_diff(goal.x), start.y.abs_diff(goal.y));
    Heuristic::Octile.estimate(f64::from(dx), f64::from(dy))
}

#[cfg(test)]
mod tests {
    use super::*;

    const JPS: Route = Route::Pair(Engine::JpsPlus);
    const ASTAR: Route = Route::Pair(Engine::Astar);
    const FAR: f64 = 100.0;

    fn count(routes: &[Route], route: Route) -> usize {
        routes.iter().filter(|&&r| r == route).count()
    }

    fn record(router: &mut Router, route: Route, us: u64) {
        router.record(Engine::JpsPlus, FAR, route, Duration::from_micros(us));
    }

    #[test]
    fn takes_turns_then_the_fastest_route_and_sometimes_the_others() {
        let mut router = Router::default();
        let choose = |router: &mut Router| router.choose(Engine::JpsPlus, FAR);
        for turn in 0..WARM_UP {
            assert_eq!(choose(&mut router), JPS);
            record(&mut router, JPS, 4000);
            assert_eq!(choose(&mut router), Route::Coordinator);
            record(&mut router, Route::Coordinator, 1000);
            assert_eq!(choose(&mut router), ASTAR);
            // A slow first run is outvoted by the median.
            record(&mut router, ASTAR, if turn == 0 { 100_000 } else { 2000 });
        }
        // The jps pair measures 4 times slower than the coordinator: tried after every
        // 16 * EXPLORE other queries; the A* pair, twice as slow, after every 4 * EXPLORE.
        let n = 16 * EXPLORE as usize + 4;
        let routes: Vec<Route> = (0..n).map(|_| choose(&mut router)).collect();
        assert_eq!(count(&routes, JPS), 1, "{routes:?}");
        assert_eq!(count(&routes, ASTAR), 4, "{routes:?}");
        // One slow run moves an average by a factor of 4 at most.
        record(&mut router, Route::Coordinator, 1_000_000);
        assert_eq!(choose(&mut router), Route::Coordinator);
        // The A* pair turns faster: after a few measurements it takes over.
        for _ in 0..4 {
            record(&mut router, ASTAR, 200);
        }
        assert_eq!(choose(&mut router), ASTAR);
        // Short queries are measured apart, starting from what the longer ones measured.
        assert_eq!(router.choose(Engine::JpsPlus, 3.0), ASTAR);
        for _ in 0..8 {
            router.record(Engine::JpsPlus, 3.0, JPS, Duration::from_micros(1));
        }
        assert_eq!(router.choose(Engine::JpsPlus, 3.0), JPS);
        assert_eq!(choose(&mut router), ASTAR);
    }

    #[test]
    fn an_astar_query_has_no_second_pair_route_and_its_own_measures() {
        let mut router = Router::default();
        let mut seen = Vec::new();
        for _ in 0..2 * WARM_UP as usize {
            let route = router.choose(Engine::Astar, FAR);
            seen.push(route);
            router.record(Engine::Astar, FAR, route, Duration::from_millis(1));
        }
        assert_eq!(count(&seen, ASTAR), WARM_UP as usize, "{seen:?}");
        assert_eq!(count(&seen, Route::Coordinator), WARM_UP as usize);
        // A jump point query starts its own warm-up.
        assert_eq!(router.choose(Engine::JpsPlus, FAR), JPS);
    }
}
