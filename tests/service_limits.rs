//! The service's limits as a careless or hostile client meets them, with real processes:
//! map versions that cannot run out, a busy server told from a gone one, full servers, a
//! dead server's last status, and the shell client's refusals.

mod common;

use common::server::{Server, client_process, wall};
use std::time::{Duration, Instant};
use twinstar_client::{CellState, Client, ClientError, MapPatch, Query};

fn blocked() -> [u8; 96] {
    [CellState::Blocked.code() as u8; 96]
}

/// A patch that skips to u64::MAX would leave the map no next version; it is refused, and
/// the map goes on taking patches (the shell's default version included).
#[test]
fn a_version_that_skips_ahead_is_refused_and_the_map_goes_on() {
    let server = Server::start("versions", &[]);
    let mut client = server.client();
    for skipping in [u64::MAX, 2, 0] {
        match client.patch_map(wall(skipping), &blocked()) {
            Err(ClientError::PatchRefused { version, reason }) => {
                assert_eq!(version, skipping);
                assert!(reason.contains("not the map's next version, 1"), "{reason}");
            }
            other => panic!("version {skipping}: {other:?}"),
        }
    }
    let status = client.patch_map(wall(1), &blocked()).unwrap();
    assert_eq!(status.map_version, 1);
    let shell = |extra: &[&str]| {
        let args = [
            &[
                "map",
                "--name",
                &server.name,
                "--at",
                "30,0",
                "--size",
                "2,48",
            ][..],
            extra,
        ]
        .concat();
        client_process(&args).output().unwrap()
    };
    let refused = shell(&["--set", "free", "--version", "18446744073709551615"]);
    assert_eq!(refused.status.code(), Some(3), "{refused:?}");
    let next = shell(&["--set", "free"]);
    assert_eq!(next.status.code(), Some(0), "{next:?}");
    let json: serde_json::Value = serde_json::from_slice(&next.stdout).unwrap();
    assert_eq!(json["map_version"], 2);
    server.stop();
}

/// A stopped server (SIGSTOP: as busy as a server gets) is running, and a client says so
/// after the timeout it was given, with the server's pid; once it goes on, it answers.
#[test]
fn a_busy_server_is_told_from_a_gone_one() {
    let server = Server::start("busy", &[]);
    let pid = server.run.pid();
    server.run.signal(libc::SIGSTOP);
    let started = Instant::now();
    let mut fresh = Client::new(&server.name)
        .unwrap()
        .with_timeout(Duration::from_millis(50));
    match fresh.status() {
        Err(ClientError::Timeout {
            pid: said, waited, ..
        }) => {
            assert_eq!(said, pid);
            assert_eq!(waited, Duration::from_millis(50));
        }
        other => panic!("a fresh client of a stopped server: {other:?}"),
    }
    assert!(started.elapsed() >= Duration::from_millis(50));
    let shell = client_process(&["status", "--name", &server.name, "--timeout-ms", "50"])
        .output()
        .unwrap();
    assert_eq!(shell.status.code(), Some(8), "{shell:?}");
    let said = String::from_utf8_lossy(&shell.stderr);
    assert!(
        said.contains(&format!(
            "(pid {pid}) is running but did not answer within 50ms"
        )),
        "{said}"
    );
    server.run.signal(libc::SIGCONT);
    let mut client = server.client();
    client.plan(Query::cells([2, 2], [60, 38])).unwrap();
    server.stop();
}

/// The status a killed server left in the service is not handed out as a live one.
#[test]
fn a_dead_servers_status_is_not_reported() {
    let server = Server::start("dead-status", &[]);
    let mut client = server.client();
    let pid = client.status().unwrap().pid;
    let run_pid = server.run.pid();
    let guard = server.run.kill_leaving_files();
    common::assert_no_leftovers(run_pid, Duration::from_secs(5));
    match client.status() {
        Err(ClientError::ServerDied { pid: died, .. }) => assert_eq!(died, pid),
        other => panic!("the status of a killed server: {other:?}"),
    }
    drop(guard);
}

/// The 65th client process and the 9th map publisher hear that the server is full, with its
/// limits; the clients already connected go on.
#[test]
fn a_full_server_says_so() {
    let server = Server::start("full", &[]);
    let limit = twinstar_api::services::MAX_CLIENTS;
    let mut clients: Vec<Client> = (0..limit).map(|_| server.client()).collect();
    for client in &mut clients {
        client.status().unwrap();
    }
    let mut extra = server.client();
    match extra.plan(Query::cells([2, 2], [60, 38])) {
        Err(error @ ClientError::Full { .. }) => {
            let said = error.to_string();
            assert!(said.contains("takes 64 client processes"), "{said}");
        }
        other => panic!("client {}: {other:?}", limit + 1),
    }
    drop(extra);
    let publishers = twinstar_api::services::MAX_MAP_PUBLISHERS;
    for (k, client) in clients.iter_mut().take(publishers + 1).enumerate() {
        let version = client.status().unwrap().map_version + 1;
        let cell = MapPatch {
            width: 1,
            height: 1,
            ..wall(version)
        };
        match client.patch_map(cell, &[CellState::Free.code() as u8]) {
            Ok(status) => assert!(k < publishers, "publisher {}: {status:?}", k + 1),
            Err(ClientError::Full { .. }) if k == publishers => {}
            Err(other) => panic!("publisher {}: {other:?}", k + 1),
        }
    }
    clients[0].plan(Query::cells([2, 2], [60, 38])).unwrap();
    drop(clients);
    server.stop();
}

/// The shell client refuses what it cannot send before it allocates or asks anything.
#[test]
fn the_shell_client_refuses_bad_values_with_their_reason() {
    let server = Server::start("shell", &[]);
    let run = |args: &[&str]| client_process(args).output().unwrap();
    let map = |at: &str, size: &str| {
        run(&[
            "map",
            "--name",
            &server.name,
            "--at",
            at,
            "--size",
            size,
            "--set",
            "blocked",
        ])
    };
    let cases = [
        (map("-1,0", "1,1"), "`-1` is not a cell coordinate"),
        (
            map("0,0", "4294967295,4294967295"),
            "does not lie on the server's 64x48 map",
        ),
        (map("63,0", "2,1"), "does not lie on the server's 64x48 map"),
        (map("0,0", "0,5"), "does not lie on the server's 64x48 map"),
        (
            run(&["status", "--name", "no such/name"]),
            "is not a server name",
        ),
    ];
    // A query from a cell to itself: a path of one cell, of length 0 (not -0).
    let same = run(&[
        "plan",
        "--name",
        &server.name,
        "--start",
        "2,2",
        "--goal",
        "2,2",
    ]);
    assert_eq!(same.status.code(), Some(0), "{same:?}");
    let said = String::from_utf8_lossy(&same.stdout);
    assert!(
        said.contains("\"length_m\":0.0") && !said.contains("-0.0"),
        "{said}"
    );
    for (output, expected) in cases {
        assert_eq!(output.status.code(), Some(2), "{output:?}");
        let said = String::from_utf8_lossy(&output.stderr);
        assert!(said.contains(expected), "{said}");
        assert!(!said.contains("panicked"), "{said}");
    }
    server.stop();
}

/// `client bench` asks a bounded number of queries, and only of a server on the scenario's
/// map.
#[test]
fn client_bench_is_bounded_and_checks_the_map() {
    let dir = tempfile::tempdir().unwrap();
    let map = dir.path().join("open.map");
    maps::movingai::write_map(&search::Grid::new(10, 10).unwrap(), &map).unwrap();
    let scen = dir.path().join("open.map.scen");
    std::fs::write(
        &scen,
        "version 1\n0\topen.map\t10\t10\t0\t0\t9\t9\t12.72792206\n",
    )
    .unwrap();
    let server = Server::start("bench-map", &[]);
    let bench = |queries: &str| {
        client_process(&[
            "bench",
            "--name",
            &server.name,
            "--scen",
            scen.to_str().unwrap(),
            "--queries",
            queries,
        ])
        .output()
        .unwrap()
    };
    let many = bench("100000000");
    assert_eq!(many.status.code(), Some(2), "{many:?}");
    let other_map = bench("1");
    assert_ne!(other_map.status.code(), Some(0), "{other_map:?}");
    let said = String::from_utf8_lossy(&other_map.stderr);
    assert!(said.contains("plans on a 64x48 map"), "{said}");
    server.stop();
}

/// A start or goal the server cannot use is refused saying what closes it, in the units
/// the query gave: an obstacle, or (on a server for a robot) the robot's radius.
#[test]
fn refusals_say_what_closes_an_end_in_the_units_given() {
    let grid = maps::default_map::default_map();
    let server = Server::start("reasons", &["--smooth", "--robot-radius", "0.05"]);
    let mut client = server.client();
    let refused = |client: &mut Client, query| match client.plan(query) {
        Err(ClientError::Refused(reason)) => reason,
        other => panic!("{other:?}"),
    };
    let goal = [60, 38];
    let said = refused(&mut client, Query::cells([0, 0], goal));
    assert_eq!(said, "start (0, 0) is in an obstacle");
    // Cell (0, 47) (the bottom left corner) in metres, at 0.05 m a cell.
    let said = refused(&mut client, Query::metres([0.01, 0.01], [3.025, 0.475]));
    assert_eq!(
        said,
        "start (0.01, 0.01) m (cell (0, 47)) is in an obstacle"
    );
    // A free cell beside an obstacle: open on the map, closed to the robot's centre.
    let beside = (0..grid.height())
        .flat_map(|y| (0..grid.width()).map(move |x| search::Cell::new(x, y)))
        .find(|&c| {
            grid.is_passable(c) && c.x > 0 && !grid.is_passable(search::Cell::new(c.x - 1, c.y))
        })
        .unwrap();
    let said = refused(&mut client, Query::cells(goal, [beside.x, beside.y]));
    assert_eq!(
        said,
        format!(
            "goal {beside} is within the robot's radius (0.05 m) of an obstacle: the robot \
             does not fit there"
        )
    );
    server.stop();
}
