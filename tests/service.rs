//! The planning service with real processes: `twinstar serve --name NAME` and its clients
//! (the `twinstar-client` crate in this process, `twinstar client` processes).

mod common;

use common::movingai_files;
use common::server::{Server, bench_process, client_process, optimum, wall};
use search::{Cell, Grid, MoveRules};
use std::os::unix::process::CommandExt;
use std::path::Path;
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};
use twinstar_client::{CellState, Client, ClientError, EngineChoice, MapPatch, Query, Status};

#[test]
fn the_rust_client_plans_through_a_running_server() {
    let grid = maps::default_map::default_map();
    let (start, goal) = (
        maps::default_map::DEFAULT_START,
        maps::default_map::DEFAULT_GOAL,
    );
    let best = optimum(&grid, start, goal);
    for mode in ["group", "inproc"] {
        let server = Server::start(mode, &["--mode", mode]);
        let mut client = server.client();
        let answer = client
            .plan(Query::cells([start.x, start.y], [goal.x, goal.y]))
            .unwrap();
        assert_eq!(answer.status, Status::Found, "{mode}");
        assert!((answer.cost - best).abs() < 1e-9, "{mode}: {answer:?}");
        assert!((answer.cost_m - best * 0.05).abs() < 1e-9, "{mode}");
        assert!(answer.optimal && answer.map_version == 0, "{mode}");
        assert_eq!(answer.path.first(), Some(&[start.x, start.y]), "{mode}");
        assert_eq!(answer.path.last(), Some(&[goal.x, goal.y]), "{mode}");
        let cells: Vec<Cell> = answer.path.iter().map(|&[x, y]| Cell::new(x, y)).collect();
        search::moves::check_path(&grid, MoveRules::default(), &cells).unwrap();
        // The same query in metres (cell centres at the default 0.05 m), and with A*.
        let centre = |c: Cell| {
            [
                0.05 * (f64::from(c.x) + 0.5),
                0.05 * (48.0 - f64::from(c.y) - 0.5),
            ]
        };
        let metres = client
            .plan(Query::metres(centre(start), centre(goal)))
            .unwrap();
        assert_eq!(metres.path, answer.path, "{mode}");
        let astar = client
            .plan(Query::cells([start.x, start.y], [goal.x, goal.y]).engine(EngineChoice::Astar))
            .unwrap();
        assert_eq!(astar.engine, EngineChoice::Astar, "{mode}");
        assert!((astar.cost - best).abs() < 1e-9, "{mode}");
        // A refused query says why, and the server goes on.
        match client.plan(Query::cells([0, 0], [goal.x, goal.y])) {
            Err(ClientError::Refused(reason)) => {
                assert!(
                    reason.contains("start (0, 0) is in an obstacle"),
                    "{reason}"
                )
            }
            other => panic!("{mode}: {other:?}"),
        }
        match client.plan(Query::metres([-1.0, 0.2], centre(goal))) {
            Err(ClientError::Refused(reason)) => {
                assert!(reason.contains("off the map"), "{reason}")
            }
            other => panic!("{mode}: {other:?}"),
        }
        // A wall across the map: the same query finds no path on version 1.
        let wall = wall(1);
        let status = client
            .patch_map(wall, &[CellState::Blocked.code() as u8; 2 * 48])
            .unwrap();
        assert_eq!((status.map_version, status.patches_applied), (1, 1));
        let walled = client
            .plan(Query::cells([start.x, start.y], [goal.x, goal.y]))
            .unwrap();
        assert_eq!(
            (walled.status, walled.map_version),
            (Status::NoPath, 1),
            "{mode}"
        );
        // A stale version is refused, with the reason.
        match client.patch_map(MapPatch { version: 1, ..wall }, &[0; 96]) {
            Err(ClientError::PatchRefused { version: 1, reason }) => {
                assert!(reason.contains("not the map's next version, 2"), "{reason}")
            }
            other => panic!("{mode}: {other:?}"),
        }
        // The shell's client.
        let output = client_process(&[
            "plan",
            "--name",
            &server.name,
            "--start",
            "2,2",
            "--goal",
            "20,2",
        ])
        .output()
        .unwrap();
        assert_eq!(output.status.code(), Some(0), "{output:?}");
        let json: serde_json::Value = serde_json::from_slice(&output.stdout).unwrap();
        assert_eq!(json["map_version"], 1);
        let best = optimum(&walled_map(&grid), Cell::new(2, 2), Cell::new(20, 2));
        assert!(
            (json["cost"].as_f64().unwrap() - best).abs() < 1e-9,
            "{json}"
        );
        server.stop();
    }
}

/// The default map with the wall of the test above.
fn walled_map(grid: &Grid) -> Grid {
    let mut walled = grid.clone();
    for y in 0..grid.height() {
        for x in 30..32 {
            walled.set_passable(Cell::new(x, y), false);
        }
    }
    walled
}

/// A server for a robot plans on the map grown by its radius and smooths on request: the
/// smooth path in metres in the map frame, from the start's centre to the goal's, valid, and
/// the robot's simulated run.
#[test]
fn a_server_for_a_robot_sends_smooth_paths_in_the_map_frame() {
    let grid = maps::default_map::default_map();
    let (start, goal) = (
        maps::default_map::DEFAULT_START,
        maps::default_map::DEFAULT_GOAL,
    );
    let server = Server::start("smooth", &["--smooth", "--robot-radius", "0.05"]);
    let mut client = server.client();
    assert_eq!(client.status().unwrap().robot_radius, 0.05);
    let query = Query::cells([start.x, start.y], [goal.x, goal.y]);
    let answer = client.plan(query.smooth(true)).unwrap();
    let smooth = answer.smooth.expect("asked for");
    assert!(smooth.valid, "{smooth:?}");
    assert!(smooth.key_points.len() >= 2 && smooth.samples.len() > 10);
    // The map is 48 rows of 0.05 m with its origin at the bottom left.
    let centre = |c: Cell| {
        [
            0.05 * (f64::from(c.x) + 0.5),
            0.05 * (48.0 - f64::from(c.y) - 0.5),
        ]
    };
    let (first, last) = (smooth.samples[0], *smooth.samples.last().unwrap());
    for (sample, cell) in [(first, start), (last, goal)] {
        let [x, y] = centre(cell);
        assert!(
            (sample.x - x).hypot(sample.y - y) < 1e-6,
            "{sample:?} is not at {cell:?}"
        );
    }
    assert!(
        smooth.min_clearance_m >= 0.05 - 1e-9,
        "{}",
        smooth.min_clearance_m
    );
    assert!(smooth.peak_curvature <= 20.0 + 1e-9);
    assert!(
        smooth.length_m >= answer.cost_m * 0.9,
        "{} against {}",
        smooth.length_m,
        answer.cost_m
    );
    let (max_error, time) = smooth.tracking.expect("tracked");
    assert!(max_error < 0.05 && time.is_some_and(|t| t > smooth.length_m / 0.03 * 0.9));
    // The grown map: the path keeps a cell from every wall, so it is no shorter than on the
    // map as it is.
    assert!(answer.cost >= optimum(&grid, start, goal) - 1e-9);
    // A limit of the query's own is checked like the server's.
    let limits = twinstar_client::RobotLimits {
        speed: 99.0,
        ..Default::default()
    };
    match client.plan(query.smooth(false).limits(limits)) {
        Err(ClientError::Refused(reason)) => assert!(reason.contains("speed"), "{reason}"),
        other => panic!("{other:?}"),
    }
    server.stop();
    // A server for no robot says how to get smooth paths.
    let plain = Server::start("no-robot", &[]);
    match plain.client().plan(query.smooth(false)) {
        Err(ClientError::Refused(reason)) => assert!(reason.contains("--smooth"), "{reason}"),
        other => panic!("{other:?}"),
    }
    plain.stop();
}

/// A server on traversal costs answers at the weighted optimum on the map of each version
/// (its costs computed again from the patched obstacles).
#[test]
fn a_server_on_costs_plans_at_the_weighted_optimum_of_each_version() {
    let mut obstacles = maps::default_map::default_map();
    let (start, goal) = (
        maps::default_map::DEFAULT_START,
        maps::default_map::DEFAULT_GOAL,
    );
    let server = Server::start("costs", &["--cost-weight", "4"]);
    let mut client = server.client();
    assert_eq!(client.status().unwrap().cost_weight, 4.0);
    // What the server should plan: nav2's inflation for the default robot (0.05 m) on the
    // map grown by its radius, at weight 4.
    let expected = |obstacles: &Grid| {
        let robot = smoothing::robot::Robot::default();
        let inflation = costmap::Inflation::nav2_defaults(robot.radius);
        let layer = costmap::inflation_layer(obstacles, 0.05, &inflation).unwrap();
        let grown = smoothing::clearance::inflate_for(obstacles, &robot);
        let mut planner =
            planner::InProcessPlanner::new(grown, MoveRules::default()).with_costs(&layer, 4.0);
        let request = planner::PlanRequest {
            start,
            goal,
            heuristic: search::Heuristic::Octile,
            engine: search::Engine::Astar,
            explored: false,
            time_limit: None,
        };
        planner::Planner::plan(&mut planner, request)
            .unwrap()
            .path
            .unwrap()
            .cost
    };
    let query = Query::cells([start.x, start.y], [goal.x, goal.y]);
    let answer = client.plan(query).unwrap();
    assert!(
        (answer.cost - expected(&obstacles)).abs() < 1e-9,
        "{}",
        answer.cost
    );
    // Jump point search on costs is the weighted one: the first query of its class is
    // measured on the coordinator (the router tries the pairs later).
    assert_eq!(answer.engine, EngineChoice::Jpsw);
    // The weighted cost is more than the length, which the answer gives in metres.
    let cells: Vec<Cell> = answer.path.iter().map(|&[x, y]| Cell::new(x, y)).collect();
    let length = search::moves::path_length(&cells) * 0.05;
    assert!(
        (answer.length_m - length).abs() < 1e-9,
        "{}",
        answer.length_m
    );
    assert!(answer.cost_m > answer.length_m + 1e-6);
    // A block in the middle of the map moves the costs with it.
    let block = MapPatch {
        version: 1,
        publisher: 0,
        x: 28,
        y: 18,
        width: 6,
        height: 6,
        ..MapPatch::default()
    };
    client
        .patch_map(block, &[CellState::Blocked.code() as u8; 36])
        .unwrap();
    for y in 18..24 {
        for x in 28..34 {
            obstacles.set_passable(Cell::new(x, y), false);
        }
    }
    let patched = client.plan(query).unwrap();
    assert_eq!(patched.map_version, 1);
    assert!(
        patched.cost > answer.cost + 1e-6,
        "{} against {}",
        patched.cost,
        answer.cost
    );
    assert!(
        (patched.cost - expected(&obstacles)).abs() < 1e-9,
        "{}",
        patched.cost
    );
    server.stop();
}

/// Weight 0 weighs nothing: the group plans unweighted, and a patch keeps it so (the group
/// once compared the costs given with the planner's and stopped on the patch).
#[test]
fn a_server_at_cost_weight_0_takes_patches() {
    let server = Server::start("weight0", &["--cost-weight", "0"]);
    let mut client = server.client();
    let block = MapPatch {
        version: 1,
        publisher: 0,
        x: 28,
        y: 18,
        width: 6,
        height: 6,
        ..MapPatch::default()
    };
    client
        .patch_map(block, &[CellState::Blocked.code() as u8; 36])
        .unwrap();
    let query = Query::cells([2, 2], [60, 38]);
    let answer = client.plan(query).unwrap();
    assert_eq!(answer.map_version, 1);
    // Unweighted: the cost is the length.
    assert!((answer.cost_m - answer.length_m).abs() < 1e-9, "{answer:?}");
    server.stop();
}

#[test]
fn a_call_without_a_server_fails_at_once_and_names_it() {
    let started = Instant::now();
    let mut client = Client::new("nobody-serves-this").unwrap();
    match client.plan(Query::cells([0, 0], [1, 1])) {
        Err(ClientError::NoServer { name }) => assert_eq!(name, "nobody-serves-this"),
        other => panic!("{other:?}"),
    }
    assert!(started.elapsed() < Duration::from_secs(2));
    let output = client_process(&["status", "--name", "nobody-serves-this"])
        .output()
        .unwrap();
    assert_eq!(output.status.code(), Some(8), "{output:?}");
    assert!(Client::new("no spaces").is_err());
}

/// Eight client processes at once, a thousand queries each, on a shared Moving AI map:
/// every answer checked by the client against the published optimum, none lost.
#[test]
fn eight_clients_at_once_get_every_answer_optimal() {
    let Some((map, scen)) = movingai_files("Berlin_1_256.map") else {
        return;
    };
    let server = Server::start("eight", &["--map", map.to_str().unwrap(), "--pairs", "2"]);
    let clients: Vec<_> = (0..8)
        .map(|_| bench_process(&server, &scen, 1000).spawn().unwrap())
        .collect();
    for client in clients {
        let output = client.wait_with_output().unwrap();
        assert_eq!(output.status.code(), Some(0), "{output:?}");
        let report: serde_json::Value = serde_json::from_slice(&output.stdout).unwrap();
        assert_eq!(report["queries"], 1000, "{report}");
        assert_eq!(report["matched"], 1000, "{report}");
    }
    server.stop();
}

/// The files of the service and of its process group are this user's alone, and another
/// user can read none of them.
#[test]
fn only_the_user_who_started_the_server_can_reach_it() {
    use std::os::unix::fs::MetadataExt;
    let server = Server::start("private", &[]);
    let mut client = server.client();
    client.plan(Query::cells([2, 2], [60, 38])).unwrap();
    let uid = unsafe { libc::geteuid() };
    let root = transport::folder::root_dir();
    assert_eq!(std::fs::metadata(&root).unwrap().mode() & 0o777, 0o700);
    let prefix = format!("iox2_twinstar{uid}_");
    let mut files = Vec::new();
    collect(&root, &mut files);
    collect(Path::new("/dev/shm"), &mut files);
    let ours: Vec<_> = files
        .iter()
        .filter(|f| {
            f.file_name()
                .unwrap()
                .to_string_lossy()
                .starts_with(&prefix)
        })
        .collect();
    assert!(ours.len() > 5, "{ours:?}");
    for file in &ours {
        let mode = std::fs::metadata(file).unwrap().mode();
        assert_eq!(
            mode & 0o077,
            0,
            "{} has mode {:o}",
            file.display(),
            mode & 0o777
        );
    }
    // As another user (only root can act as one): no file can be opened.
    if uid == 0 {
        for file in ours.iter().filter(|f| f.starts_with("/dev/shm")) {
            let status = Command::new("cat")
                .arg(file)
                .uid(65534)
                .gid(65534)
                .stdout(Stdio::null())
                .stderr(Stdio::null())
                .status()
                .unwrap();
            assert!(!status.success(), "user 65534 read {}", file.display());
        }
    }
    server.stop();
}

fn collect(dir: &Path, into: &mut Vec<std::path::PathBuf>) {
    for entry in std::fs::read_dir(dir).into_iter().flatten().flatten() {
        let path = entry.path();
        if path.is_dir() {
            collect(&path, into);
        } else {
            into.push(path);
        }
    }
}
