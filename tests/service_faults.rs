//! The planning service when processes die: clients killed in the middle of a call, and the
//! server killed in the middle of one.

mod common;

use common::movingai_files;
use common::server::{Server, bench_process, client_process, optimum};
use search::Cell;
use std::time::{Duration, Instant};
use twinstar_client::{Client, ClientError, EngineChoice, HeuristicChoice, Query};

/// Clients killed while they wait for an answer (more of them than the service has client
/// slots) disturb neither a client running beside them nor the next one.
#[test]
fn clients_killed_in_the_middle_of_a_request_disturb_nobody() {
    let Some((map, scen)) = movingai_files("maze512-1-0.map") else {
        return;
    };
    let server = Server::start("killed-clients", &["--map", map.to_str().unwrap()]);
    let steady = bench_process(&server, &scen, 300).spawn().unwrap();
    // A long query each (Dijkstra across the maze), killed while it runs or waits.
    let slow = [
        "plan",
        "--name",
        &server.name,
        "--start",
        "45,58",
        "--goal",
        "107,506",
        "--engine",
        "astar",
        "--heuristic",
        "zero",
        "--timeout-ms",
        "60000",
    ];
    let mut killed = 0;
    for _ in 0..7 {
        let mut batch: Vec<_> = (0..10)
            .map(|_| client_process(&slow).spawn().unwrap())
            .collect();
        std::thread::sleep(Duration::from_millis(300));
        for child in &mut batch {
            if child.try_wait().unwrap().is_none() {
                killed += 1;
            }
            child.kill().unwrap();
            child.wait().unwrap();
        }
    }
    assert!(
        killed >= 60,
        "only {killed} clients were still in their call when killed"
    );
    let output = steady.wait_with_output().unwrap();
    assert_eq!(output.status.code(), Some(0), "{output:?}");
    let report: serde_json::Value = serde_json::from_slice(&output.stdout).unwrap();
    assert_eq!(report["matched"], 300, "{report}");
    // A new client after them all.
    let grid = maps::movingai::read_map(&map).unwrap();
    let (start, goal) = (Cell::new(416, 75), Cell::new(353, 14));
    let answer = server
        .client()
        .plan(Query::cells([416, 75], [353, 14]))
        .unwrap();
    assert!((answer.cost - optimum(&grid, start, goal)).abs() < 1e-9);
    server.stop();
}

/// A server killed outright while a client waits: the client says so within its timeout,
/// and its next call reaches the server started in its place.
#[test]
fn a_server_killed_in_the_middle_of_a_request_is_reported_and_its_successor_serves() {
    // A big map, where Dijkstra corner to corner takes long enough to be cut short.
    let dir = tempfile::tempdir().unwrap();
    let mut grid = search::random::random_grid(1000, 1000, 0.2, 7).unwrap();
    let (start, goal) = (Cell::new(0, 0), Cell::new(999, 999));
    grid.set_passable(start, true);
    grid.set_passable(goal, true);
    let map = dir.path().join("big.map");
    maps::movingai::write_map(&grid, &map).unwrap();
    let map_arg = ["--map", map.to_str().unwrap()];
    let server = Server::start("killed-server", &map_arg);
    let name = server.name.clone();
    let (asking, asked) = crossbeam_channel::bounded(0);
    let (restarted, successor_up) = crossbeam_channel::bounded(0);
    // Clients stay in the thread that made them.
    let caller = std::thread::spawn(move || {
        let mut client = Client::new(&name)
            .unwrap()
            .with_timeout(Duration::from_secs(60));
        let slow = Query::cells([0, 0], [999, 999])
            .engine(EngineChoice::Astar)
            .heuristic(HeuristicChoice::Zero);
        client.status().unwrap(); // connected before the kill
        asking.send(()).unwrap();
        let started = Instant::now();
        let killed = client.plan(slow);
        let waited = started.elapsed();
        let dead = client.plan(Query::cells([0, 0], [999, 999]));
        successor_up.recv().unwrap();
        let revived = client.plan(Query::cells([0, 0], [999, 999]));
        (killed, waited, dead, revived)
    });
    asked.recv().unwrap();
    std::thread::sleep(Duration::from_millis(200));
    let pid = server.run.pid();
    // SIGKILL to the coordinator alone: its workers follow it by themselves.
    let guard = server.run.kill_leaving_files();
    common::assert_no_leftovers(pid, Duration::from_secs(5));
    drop(guard);
    let successor = Server::start("killed-server", &map_arg);
    restarted.send(()).unwrap();
    let (killed, waited, dead, revived) = caller.join().unwrap();
    match killed {
        Err(ClientError::ServerDied { pid: died, .. }) => assert_eq!(died, pid),
        other => panic!("the call cut short by the kill: {other:?}"),
    }
    assert!(waited < Duration::from_secs(5), "{waited:?}");
    match dead {
        Err(ClientError::NoServer { .. }) => {}
        other => panic!("a call while no server runs: {other:?}"),
    }
    let answer = revived.unwrap();
    assert!((answer.cost - optimum(&grid, start, goal)).abs() < 1e-9);
    successor.stop();
}
