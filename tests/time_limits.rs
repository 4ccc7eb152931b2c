//! Time limits per query (`--max-planning-time`, and a query's own on the service), with
//! real processes: in process, on the coordinator's own search and on a pair; a query past
//! its limit fails with its reason and the next one is answered.

mod common;

use common::server::{Server, client_process};
use common::*;
use maps::movingai::format_map;
use search::random::random_grid;
use search::{Cell, Grid};
use std::path::{Path, PathBuf};
use std::time::Duration;
use twinstar_client::{ClientError, Query};

/// A 600 x 600 map of random blocks cut in two by a wall down the middle: a query from one
/// half to the other floods the start's half (some 140,000 cells) before it ends with no
/// path, far more than a millisecond's work. (0, 0) and its neighbour (1, 0) are free.
fn split_map(dir: &Path) -> PathBuf {
    let mut grid: Grid = random_grid(600, 600, 0.2, 11).unwrap();
    for y in 0..600 {
        grid.set_passable(Cell::new(300, y), false);
    }
    for (x, y) in [(0, 0), (1, 0), (599, 599)] {
        grid.set_passable(Cell::new(x, y), true);
    }
    write(dir, "split.map", &format_map(&grid))
}

/// Where queries are answered: in process, the group's coordinator first (its defaults),
/// and a pair for every query.
const MODES: [&[&str]; 3] = [
    &["--mode", "inproc"],
    &[],
    &["--inline", "0", "--pairs", "1"],
];

/// `plan` past its limit exits 9 saying the limit, in every mode, and leaves no process.
#[test]
fn a_plan_past_its_time_limit_exits_9_with_the_limit() {
    let dir = tempfile::tempdir().unwrap();
    let map = split_map(dir.path());
    for mode in MODES {
        let out = plan_on(
            map.to_str().unwrap(),
            "0,0",
            "599,599",
            &[&["--engine", "astar", "--max-planning-time", "0.001"], mode].concat(),
        );
        assert_eq!(code(&out), 9, "{mode:?}: {}", stderr(&out));
        assert!(
            stderr(&out).contains("longer than its time limit of 1ms"),
            "{mode:?}: {}",
            stderr(&out)
        );
    }
    let out = twinstar(&["plan", "--max-planning-time", "0"]);
    assert_eq!(code(&out), 2, "{}", stderr(&out));
    assert!(stderr(&out).contains("max planning time 0 s is outside"));
}

/// `serve` on its input: a query past the limit gets an error line, and the query after it
/// is answered (on a pair, once the pair gave the late query up).
#[test]
fn serve_fails_a_late_query_and_answers_the_next() {
    let dir = tempfile::tempdir().unwrap();
    let map = split_map(dir.path());
    for mode in MODES {
        let args = ["--map", map.to_str().unwrap(), "--engine", "astar"];
        let limit = ["--max-planning-time", "0.002"];
        let mut serve = Run::serve(&[&args[..], &limit, mode].concat());
        let late = serve.ask("0 0 599 599");
        let error = late["error"].as_str().unwrap_or_else(|| panic!("{late}"));
        assert!(error.contains("time limit of 2ms"), "{mode:?}: {error}");
        for _ in 0..2 {
            let next = serve.ask("0 0 1 0");
            assert_eq!(next["found"], true, "{mode:?}: {next}");
            assert_eq!(next["cost"], 1.0, "{mode:?}: {next}");
        }
        serve.close_input();
        let out = serve.finish();
        assert_eq!(code(&out), 0, "{mode:?}: {}", stderr(&out));
    }
}

/// The service: the server's limit, a query's own below it, more than it refused; a late
/// query does not hold the server: another client's query is answered meanwhile or after.
#[test]
fn the_service_keeps_each_query_to_its_limit() {
    let dir = tempfile::tempdir().unwrap();
    let map = split_map(dir.path());
    for mode in [
        &["--mode", "inproc"][..],
        &["--inline", "0", "--pairs", "1"],
    ] {
        let args = ["--map", map.to_str().unwrap(), "--engine", "astar"];
        let limit = ["--max-planning-time", "0.05"];
        let server = Server::start("limits", &[&args[..], &limit, mode].concat());
        let mut client = server.client();
        assert_eq!(client.status().unwrap().max_planning_time, 0.05);
        let across = Query::cells([0, 0], [599, 599]);
        let late = std::thread::scope(|scope| {
            let other = scope.spawn(|| server.client().plan(across));
            let near = client.plan(Query::cells([0, 0], [1, 0])).unwrap();
            assert_eq!(near.cost, 1.0, "{mode:?}");
            other.join().unwrap()
        });
        match late {
            Err(ClientError::OutOfTime(reason)) => {
                assert!(reason.contains("time limit of 50ms"), "{mode:?}: {reason}")
            }
            other => panic!("{mode:?}: {other:?}"),
        }
        let own = across.max_planning_time(Duration::from_millis(3));
        match client.plan(own) {
            Err(ClientError::OutOfTime(reason)) => {
                assert!(reason.contains("time limit of 3ms"), "{mode:?}: {reason}")
            }
            other => panic!("{mode:?}: {other:?}"),
        }
        let more = across.max_planning_time(Duration::from_secs(1));
        match client.plan(more) {
            Err(ClientError::Refused(reason)) => assert!(
                reason.contains("max planning time 1 s is more than the server's 0.05 s"),
                "{mode:?}: {reason}"
            ),
            other => panic!("{mode:?}: {other:?}"),
        }
        let shell = client_process(&[
            "plan",
            "--name",
            &server.name,
            "--start",
            "0,0",
            "--goal",
            "599,599",
            "--max-planning-time",
            "0.01",
        ])
        .output()
        .unwrap();
        assert_eq!(code(&shell), 9, "{mode:?}: {}", stderr(&shell));
        assert!(
            stderr(&shell).contains("time limit of 10ms"),
            "{}",
            stderr(&shell)
        );
        server.stop();
    }
}

/// A long query sent first does not hold up a short one sent after it: the server's one
/// thread gives the long search turns, in process and on the group's coordinator (whose
/// router keeps it there or gives a pair's try up, and then takes requests while the pair
/// is busy). Both answers are right.
#[test]
fn a_long_query_does_not_hold_up_a_short_one() {
    let dir = tempfile::tempdir().unwrap();
    let mut grid: Grid = random_grid(1200, 1200, 0.2, 5).unwrap();
    for y in 0..1200 {
        grid.set_passable(Cell::new(600, y), false);
    }
    for (x, y) in [(0, 0), (1, 0), (1199, 1199)] {
        grid.set_passable(Cell::new(x, y), true);
    }
    let map = write(dir.path(), "wide.map", &format_map(&grid));
    for mode in [&["--mode", "inproc"][..], &[]] {
        let args = ["--map", map.to_str().unwrap(), "--engine", "astar"];
        let server = Server::start("turns", &[&args[..], mode].concat());
        let (done, order) = std::sync::mpsc::channel();
        let serving = &server;
        std::thread::scope(|scope| {
            let long = done.clone();
            let (connected, ready) = std::sync::mpsc::channel();
            scope.spawn(move || {
                // Connected first (a client stays in its thread), so that the long query
                // goes out the moment it is said to.
                let mut client = serving.client();
                client.status().unwrap();
                connected.send(()).unwrap();
                let answer = client.plan(Query::cells([0, 0], [1199, 1199]));
                long.send(("long", answer)).unwrap();
            });
            let mut client = serving.client();
            client.status().unwrap();
            ready.recv().unwrap();
            // The long query is under way (it floods 576,000 cells, half a second's work).
            std::thread::sleep(Duration::from_millis(150));
            let answer = client.plan(Query::cells([0, 0], [1, 0]));
            done.send(("short", answer)).unwrap();
        });
        let order: Vec<_> = order.try_iter().collect();
        assert_eq!(order[0].0, "short", "{mode:?}: {order:?}");
        let short = order[0].1.as_ref().unwrap();
        assert_eq!(short.cost, 1.0, "{mode:?}");
        let long = order[1].1.as_ref().unwrap();
        assert_eq!(long.status, twinstar_client::Status::NoPath, "{mode:?}");
        assert!(long.server_time > short.server_time, "{mode:?}: {order:?}");
        server.stop();
    }
}
