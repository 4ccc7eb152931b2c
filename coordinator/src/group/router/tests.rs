//! The router against made-up route times: turns, the budget of tries, classes.

use super::*;

const JPS: Route = Route::Pair(PairSearch::race(Engine::JpsPlus));
const MEET: Route = Route::Pair(PairSearch::meeting(Engine::JpsPlus));
const ASTAR: Route = Route::Pair(PairSearch::race(Engine::Astar));
const FAR: f64 = 100.0;

fn count(routes: &[Route], route: Route) -> usize {
    routes.iter().filter(|&&r| r == route).count()
}

/// The routes in the order they were first chosen.
fn first_seen(routes: &[Route]) -> Vec<Route> {
    let mut seen = Vec::new();
    for &route in routes {
        if !seen.contains(&route) {
            seen.push(route);
        }
    }
    seen
}

/// What a query sent as `choice` took when its route needs `elapsed`: if that is past the
/// try's limit, the limit and then the coordinator's own answer (`own`).
fn took(choice: Choice, elapsed: Duration, own: impl FnOnce() -> Duration) -> Took {
    match choice.give_up_after {
        Some(after) if elapsed > after => Took::GaveUp {
            after,
            spent: after + own(),
        },
        _ => Took::Answered(elapsed),
    }
}

/// Routes `n` `jps+` queries of `FAR` cells, each taking the time (us) `cost` gives its
/// route, or its limit and then the coordinator's time.
fn run(router: &mut Router, n: usize, cost: impl FnMut(Route) -> u64) -> Vec<Route> {
    run_as(router, Engine::JpsPlus, n, cost)
}

/// [`run`] for queries of `engine`.
fn run_as(
    router: &mut Router,
    engine: Engine,
    n: usize,
    mut cost: impl FnMut(Route) -> u64,
) -> Vec<Route> {
    (0..n)
        .map(|_| {
            let choice = router.choose(engine, FAR);
            let elapsed = Duration::from_micros(cost(choice.route));
            let own = || Duration::from_micros(cost(Route::Coordinator));
            router.record(engine, FAR, choice.route, took(choice, elapsed, own));
            choice.route
        })
        .collect()
}

/// Jump point pairs race and meet, unless one way is asked for; the weighted engine and
/// A* only race.
#[test]
fn jump_point_pairs_race_and_meet_unless_told() {
    let warm_up = |jump_pairs| first_seen(&run(&mut Router::new(jump_pairs), 1000, |_| 1000));
    assert_eq!(warm_up(None), [Route::Coordinator, ASTAR, JPS, MEET]);
    let meet_only = warm_up(Some(JumpPairs::Meet));
    assert_eq!(meet_only, [Route::Coordinator, ASTAR, MEET]);
    let weighted = run_as(&mut Router::new(None), Engine::Jpsw, 1000, |_| 1000);
    let jpsw_pair = Route::Pair(PairSearch::race(Engine::Jpsw));
    assert_eq!(
        first_seen(&weighted),
        [Route::Coordinator, ASTAR, jpsw_pair]
    );
}

#[test]
fn takes_turns_then_the_fastest_route_and_tries_the_others_within_a_budget() {
    let mut router = Router::new(Some(JumpPairs::Race));
    let costs = |route| match route {
        JPS => 4000,
        Route::Coordinator => 1000,
        _ => 2000,
    };
    let warm_up = run(&mut router, 500, costs);
    assert_eq!(first_seen(&warm_up), [Route::Coordinator, ASTAR, JPS]);
    // The coordinator is fastest; the others are tried for 1/32 of its time, shared out
    // evenly (in runs of queries): the A* pair (1 ms dearer) about one query in 64, the
    // jps pair (3 ms) one in 192.
    let routes = run(&mut router, 1000, costs);
    let (jps, astar) = (count(&routes, JPS), count(&routes, ASTAR));
    assert!((3..=8).contains(&jps), "{jps} {routes:?}");
    assert!((11..=20).contains(&astar), "{astar} {routes:?}");
    // One run ten times slower than usual: the coordinator stays the best.
    router.record(
        Engine::JpsPlus,
        FAR,
        Route::Coordinator,
        Took::Answered(Duration::from_millis(10)),
    );
    let class = router.routes(Engine::JpsPlus, FAR);
    assert_eq!(class.best(), Some(Route::Coordinator));
    // The A* pair turns faster: once tried, it takes over.
    let routes = run(&mut router, 400, |route| match route {
        ASTAR => 200,
        other => costs(other),
    });
    assert_eq!(routes.last(), Some(&ASTAR), "{:?}", &routes[300..]);
    // Short queries are measured apart, starting from what the longer ones measured.
    assert_eq!(router.choose(Engine::JpsPlus, 3.0).route, ASTAR);
}

#[test]
fn a_try_of_a_pair_is_given_up_on_after_three_times_the_best_expected_time() {
    let mut router = Router::new(Some(JumpPairs::Race));
    let costs = |route| match route {
        Route::Coordinator => 1000,
        _ => 1_000_000,
    };
    // Warming up: the coordinator first, then, once the budget covers the most a try can
    // cost beyond the coordinator's 1 ms (its 3 ms limit and the coordinator's own answer),
    // a pair limited by the coordinator's time so far: after 96 queries, each adding 1/32 ms.
    let first = router.choose(Engine::JpsPlus, FAR);
    assert_eq!(first, Choice::best(Route::Coordinator));
    let mut second = first;
    for query in 1..=200 {
        let took = Took::Answered(Duration::from_micros(1000));
        router.record(Engine::JpsPlus, FAR, second.route, took);
        second = router.choose(Engine::JpsPlus, FAR);
        if second.route != Route::Coordinator {
            assert!(
                (96..=97).contains(&query),
                "the first try after {query} queries"
            );
            break;
        }
        assert_eq!(second, Choice::best(Route::Coordinator));
    }
    assert_eq!(second.route, ASTAR);
    let limit = second.give_up_after.expect("a try").as_secs_f64();
    assert!((limit - 3e-3).abs() < 1e-9, "{limit}");
    router.record(
        Engine::JpsPlus,
        FAR,
        JPS,
        Took::Answered(Duration::from_micros(4000)),
    );
    run(&mut router, 100, costs);
    for _ in 0..1000 {
        let choice = router.choose(Engine::JpsPlus, FAR);
        match choice.route {
            Route::Coordinator => assert_eq!(choice.give_up_after, None),
            _ => {
                let limit = choice.give_up_after.expect("a try").as_secs_f64();
                assert!((limit - 3e-3).abs() < 1e-4, "{limit}");
            }
        }
        // The tries are given up on: 3 ms, and 1 ms for the coordinator's answer.
        let took = match choice.give_up_after {
            Some(after) => Took::GaveUp {
                after,
                spent: after + Duration::from_millis(1),
            },
            None => Took::Answered(Duration::from_millis(1)),
        };
        router.record(Engine::JpsPlus, FAR, choice.route, took);
    }
}

#[test]
fn a_route_seeded_too_cheap_pays_for_its_try_with_the_budget() {
    let mut router = Router::new(Some(JumpPairs::Race));
    // Short queries: every route costs the same.
    for _ in 0..3 {
        let route = router.choose(Engine::JpsPlus, 3.0).route;
        router.record(
            Engine::JpsPlus,
            3.0,
            route,
            Took::Answered(Duration::from_micros(10)),
        );
    }
    // Long ones: the A* pair costs 100 times the others, which the seed does not know.
    let routes = run(&mut router, 2000, |route| {
        if route == ASTAR { 100_000 } else { 1000 }
    });
    let astar = count(&routes, ASTAR);
    let total: u64 = routes
        .iter()
        .map(|&r| if r == ASTAR { 100_000 } else { 1000 })
        .sum();
    let tries = astar as u64 * 100_000;
    assert!(astar >= 1, "{routes:?}");
    assert!(tries * 10 < total, "tries {tries} us of {total} us");
}

#[test]
fn an_astar_query_has_no_second_pair_route_and_its_own_measures() {
    let mut router = Router::new(Some(JumpPairs::Race));
    let seen = run_as(&mut router, Engine::Astar, 200, |_| 1000);
    assert_eq!(first_seen(&seen), [Route::Coordinator, ASTAR], "{seen:?}");
    // A jump point query starts its own warm-up, with the coordinator.
    let choice = router.choose(Engine::JpsPlus, FAR);
    assert_eq!(choice, Choice::best(Route::Coordinator));
}

#[test]
fn the_best_pair_is_given_up_on_after_three_times_the_coordinators_expected_time() {
    let mut router = Router::new(Some(JumpPairs::Race));
    // A given-up try's time is only a lower bound: the A* pair looks fastest.
    let warm_up = run(&mut router, 500, |route| match route {
        ASTAR => 200,
        _ => 1000,
    });
    assert_eq!(first_seen(&warm_up), [Route::Coordinator, ASTAR, JPS]);
    let choice = router.choose(Engine::JpsPlus, FAR);
    assert_eq!(choice.route, ASTAR);
    let after = choice.give_up_after.expect("a limit");
    assert!((after.as_secs_f64() - 3e-3).abs() < 1e-9, "{after:?}");
    // Given up on, it measures at least that: within a few such queries (each 4 ms, not
    // the pair's true time; the first may be taken cold) it is not the best any more.
    for _ in 0..9 {
        let spent = after + Duration::from_millis(1);
        router.record(Engine::JpsPlus, FAR, ASTAR, Took::GaveUp { after, spent });
        if router.routes(Engine::JpsPlus, FAR).best() != Some(ASTAR) {
            return;
        }
    }
    panic!("the A* pair stays the best route");
}

#[test]
fn the_first_tries_are_paid_from_the_budget_too() {
    // The coordinator answers in 10 us; a pair's try, whatever its limit, costs 500 us
    // before the coordinator can answer (the pair's wake-ups, measured on short queries).
    let mut router = Router::new(None);
    let (mut tries, mut total) = (Duration::ZERO, Duration::ZERO);
    let own = Duration::from_micros(10);
    let wake_ups = Duration::from_micros(500);
    for _ in 0..2000 {
        let choice = router.choose(Engine::JpsPlus, FAR);
        let took = match choice.give_up_after {
            Some(after) => Took::GaveUp {
                after,
                spent: after.max(wake_ups) + own,
            },
            None => Took::Answered(own),
        };
        let spent = match took {
            Took::Answered(time) | Took::GaveUp { spent: time, .. } => time,
        };
        if choice.route != Route::Coordinator {
            tries += spent - own;
        }
        total += spent;
        router.record(Engine::JpsPlus, FAR, choice.route, took);
    }
    // 1/32 of the time and the last try's overdraft; not three tries to begin with.
    let allowed = total / 32 + wake_ups + own;
    assert!(
        tries > Duration::ZERO && tries <= allowed,
        "tries {tries:?} of {total:?}"
    );
}

#[test]
fn a_pair_slow_only_when_cold_is_found_by_a_run_of_tries() {
    // The A* pair takes 800 us after a query of its own and 3 ms after another route's (its
    // processes and tables gone cold: on maze512-1-0 its first query after idling took 3.0 ms
    // where the next took 1.1); the coordinator 1 ms. Tried one query at a time, it would only
    // ever be seen cold; with its cold measure in its average, slower than the coordinator.
    let mut router = Router::new(Some(JumpPairs::Race));
    let mut last = None;
    let routes = run(&mut router, 2000, |route| {
        let warm = last.replace(route) == Some(route);
        match route {
            ASTAR if warm => 800,
            ASTAR => 3000,
            Route::Coordinator => 1000,
            _ => 2000,
        }
    });
    let astar = count(&routes[1000..], ASTAR);
    assert!(
        astar > 900,
        "{astar} of the last 1000: {:?}",
        &routes[1000..1100]
    );
}

#[test]
fn the_best_pair_is_measured_cold_where_classes_take_turns() {
    // Far queries (100 cells): the coordinator takes 1 ms, the A* pair 600 us after a query of
    // its own and 3 ms after another route's. Near ones (10 cells): the coordinator 10 us, a
    // pair 1 ms. Alone the far ones go to the A* pair; taking turns with near ones, which the
    // coordinator answers, every far one finds the pair cold, and the coordinator is faster.
    const NEAR: f64 = 10.0;
    let mut router = Router::new(Some(JumpPairs::Race));
    let mut last = None;
    let mut query = |router: &mut Router, distance: f64| {
        let choice = router.choose(Engine::JpsPlus, distance);
        let warm = last.replace(choice.route) == Some(choice.route);
        let micros = match (choice.route, distance == NEAR) {
            (Route::Coordinator, true) => 10,
            (_, true) => 1000,
            (Route::Coordinator, false) => 1000,
            (ASTAR, false) if warm => 600,
            (ASTAR, false) => 3000,
            (_, false) => 2000,
        };
        let elapsed = Duration::from_micros(micros);
        let own = || Duration::from_micros(if distance == NEAR { 10 } else { 1000 });
        let took = took(choice, elapsed, own);
        router.record(Engine::JpsPlus, distance, choice.route, took);
        choice.route
    };
    let alone: Vec<Route> = (0..1000).map(|_| query(&mut router, FAR)).collect();
    assert!(count(&alone[500..], ASTAR) > 450, "{:?}", &alone[900..]);
    let mut far = Vec::new();
    for _ in 0..1000 {
        query(&mut router, NEAR);
        far.push(query(&mut router, FAR));
    }
    let astar = count(&far[500..], ASTAR);
    assert!(
        astar < 50,
        "{astar} of the last 500 far queries: {:?}",
        &far[900..]
    );
}
