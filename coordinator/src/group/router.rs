//! Who finishes a query that the coordinator's inline try did not: a pair, or the
//! coordinator's own search.
//!
//! A pair's answer pays wake-ups in three processes, and on two cores the pair's race of two
//! searches does not always beat one search (a map where both directions cost the same, say).
//! Which wins depends on the map and the machine, so the router measures: it keeps, for each
//! route, a moving average of the time a query took per cell of its start-goal distance, and
//! sends each long query the cheaper way and now and then the other way, so that both
//! averages stay current as the queries change: the slower that way measures, the more
//! rarely (after [`EXPLORE`] queries times the ratio of the averages), so that trying it
//! costs a few per cent at most.

use search::{Cell, Heuristic};
use std::time::Duration;

/// Long queries between two tries of the slower route, per unit of the ratio of the two
/// routes' averages.
const EXPLORE: f64 = 16.0;
/// Whatever the ratio, the slower route is tried again after this many long queries.
const EXPLORE_AT_MOST: f64 = 1024.0;
/// The weight of a new measurement in a route's average.
const WEIGHT: f64 = 1.0 / 8.0;
/// Measurements each route needs before the averages decide.
const WARM_UP: u32 = 4;

/// The two ways to finish a long query.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Route {
    Pair,
    Coordinator,
}

#[derive(Debug, Default)]
pub struct Router {
    /// Per route (pair, coordinator): seconds per cell of distance, and measurements taken.
    average: [f64; 2],
    samples: [u32; 2],
    /// Long queries routed the faster way since the slower one was last tried.
    since_tried: u32,
}

impl Route {
    fn index(self) -> usize {
        match self {
            Route::Pair => 0,
            Route::Coordinator => 1,
        }
    }

    fn other(self) -> Route {
        match self {
            Route::Pair => Route::Coordinator,
            Route::Coordinator => Route::Pair,
        }
    }
}

impl Router {
    /// The route for the next long query.
    pub fn choose(&mut self) -> Route {
        // Until both routes are measured, take turns.
        if self.samples.iter().any(|&n| n < WARM_UP) {
            return if self.samples[0] <= self.samples[1] {
                Route::Pair
            } else {
                Route::Coordinator
            };
        }
        let (faster, ratio) = if self.average[0] <= self.average[1] {
            (Route::Pair, self.average[1] / self.average[0])
        } else {
            (Route::Coordinator, self.average[0] / self.average[1])
        };
        let wait = (EXPLORE * ratio).min(EXPLORE_AT_MOST);
        if f64::from(self.since_tried) >= wait {
            self.since_tried = 0;
            faster.other()
        } else {
            self.since_tried += 1;
            faster
        }
    }

    /// Takes in a long query's time over `route`, for a start-goal distance of `distance`
    /// cells.
    pub fn record(&mut self, route: Route, elapsed: Duration, distance: f64) {
        let rate = elapsed.as_secs_f64() / distance.max(1.0);
        let i = route.index();
        self.average[i] = if self.samples[i] == 0 {
            rate
        } else {
            self.average[i] + WEIGHT * (rate - self.average[i])
        };
        self.samples[i] = self.samples[i].saturating_add(1);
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

    #[test]
    fn takes_turns_then_the_faster_route_and_sometimes_the_other() {
        let mut router = Router::default();
        let ms = Duration::from_millis;
        for _ in 0..WARM_UP {
            assert_eq!(router.choose(), Route::Pair);
            router.record(Route::Pair, ms(4), 10.0);
            assert_eq!(router.choose(), Route::Coordinator);
            router.record(Route::Coordinator, ms(1), 10.0);
        }
        // The pair measures 4 times slower: it is tried once every 4 * EXPLORE queries.
        let routes: Vec<Route> = (0..8 * EXPLORE as usize + 2)
            .map(|_| router.choose())
            .collect();
        let pairs = routes.iter().filter(|&&r| r == Route::Pair).count();
        assert_eq!(pairs, 2, "{routes:?}");
        // The pair turns faster: after a few measurements it takes over.
        for _ in 0..20 {
            router.record(Route::Pair, ms(1), 100.0);
        }
        assert_eq!(router.choose(), Route::Pair);
    }
}
