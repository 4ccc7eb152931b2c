//! The planning service with real processes: `twinstar serve --name NAME` and its clients
//! (the `twinstar-client` crate in this process, `twinstar client` processes).

mod common;

use common::{Run, data_dir, dijkstra, leftovers};
use search::{Cell, Grid, MoveRules};
use std::collections::HashMap;
use std::os::unix::process::CommandExt;
use std::path::Path;
use std::process::{Command, Output, Stdio};
use std::time::{Duration, Instant};
use twinstar_client::{
    CellState, Client, ClientError, EngineChoice, HeuristicChoice, MapPatch, Query, Status,
};

/// A running server, stopped (and checked for leftovers) when the test ends it.
struct Server {
    run: Run,
    name: String,
}

impl Server {
    /// Starts `twinstar serve --name NAME args` and waits until its status is out.
    fn start(tag: &str, args: &[&str]) -> Self {
        let name = format!("t{}-{tag}", std::process::id());
        let run = Run::start(&[&["serve", "--name", name.as_str()], args].concat());
        let mut client = Client::new(&name)
            .unwrap()
            .with_timeout(Duration::from_millis(200));
        let deadline = Instant::now() + Duration::from_secs(60);
        loop {
            match client.status() {
                Ok(status) if status.pid == run.pid() => break,
                _ if Instant::now() < deadline => std::thread::sleep(Duration::from_millis(20)),
                other => panic!("server {name} did not come up: {other:?}"),
            }
        }
        Self { run, name }
    }

    fn client(&self) -> Client {
        Client::new(&self.name)
            .unwrap()
            .with_timeout(Duration::from_secs(60))
    }

    /// Stops the server as Ctrl-C does and checks it left no worker and no group file.
    fn stop(self) -> Output {
        self.run.signal(libc::SIGINT);
        let output = self.run.finish();
        assert_eq!(output.status.code(), Some(0), "{output:?}");
        output
    }
}

/// `twinstar client args` as a process of its own.
fn client_process(args: &[&str]) -> Command {
    let mut command = Command::new(env!("CARGO_BIN_EXE_twinstar"));
    command
        .arg("client")
        .args(args)
        .stdin(Stdio::null())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped());
    command
}

/// The optimal cost from `start` to `goal` on `grid` (infinite when unreachable).
fn optimum(grid: &Grid, start: Cell, goal: Cell) -> f64 {
    let distances = dijkstra(grid, MoveRules::default(), start);
    distances[(goal.y * grid.width() + goal.x) as usize]
}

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
                    reason.contains("start (0, 0) is a blocked cell"),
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
        let wall = MapPatch {
            version: 1,
            publisher: 0,
            x: 30,
            y: 0,
            width: 2,
            height: grid.height(),
        };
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
                assert!(reason.contains("not newer than the map's 1"), "{reason}")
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
    let Some(dir) = data_dir() else {
        eprintln!("SKIPPED: no Moving AI data");
        return;
    };
    let map = dir.join("Berlin_1_256.map");
    let scen = dir.join("Berlin_1_256.map.scen");
    let server = Server::start("eight", &["--map", map.to_str().unwrap()]);
    let clients: Vec<_> = (0..8)
        .map(|_| {
            client_process(&[
                "bench",
                "--name",
                &server.name,
                "--scen",
                scen.to_str().unwrap(),
                "--queries",
                "1000",
                "--json",
                "--timeout-ms",
                "60000",
            ])
            .spawn()
            .unwrap()
        })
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

/// Clients killed while they wait for an answer (more of them than the service has client
/// slots) disturb neither a client running beside them nor the next one.
#[test]
fn clients_killed_in_the_middle_of_a_request_disturb_nobody() {
    let Some(dir) = data_dir() else {
        eprintln!("SKIPPED: no Moving AI data");
        return;
    };
    let map = dir.join("maze512-1-0.map");
    let scen = dir.join("maze512-1-0.map.scen");
    let server = Server::start("killed-clients", &["--map", map.to_str().unwrap()]);
    let steady = client_process(&[
        "bench",
        "--name",
        &server.name,
        "--scen",
        scen.to_str().unwrap(),
        "--queries",
        "300",
        "--json",
        "--timeout-ms",
        "60000",
    ])
    .spawn()
    .unwrap();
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

/// The files of the service and of its process group are this user's alone, and another
/// user can read none of them.
#[test]
fn only_the_user_who_started_the_server_can_reach_it() {
    use std::os::unix::fs::MetadataExt;
    let server = Server::start("private", &[]);
    let mut client = server.client();
    client.plan(Query::cells([2, 2], [60, 38])).unwrap();
    let uid = unsafe { libc::geteuid() };
    let root = twinstar_api::folder::root_dir();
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

/// A thousand map patches, opening and closing a passage, while two clients plan: every
/// answer is checked on the map version it names, and the server's and workers' memory stays
/// flat.
#[test]
fn map_patches_while_queries_run_are_planned_on_the_version_they_name() {
    let base = maps::default_map::default_map();
    let server = Server::start("patches", &["--inline", "0"]);
    // Patches stay within columns 20 to 43; the queries go between the sides of the map.
    let patches = patch_sequence(1000);
    let starts = [Cell::new(2, 2), Cell::new(2, 44)];
    let goals = [Cell::new(60, 38), Cell::new(60, 4)];
    for &cell in starts.iter().chain(&goals) {
        assert!(base.is_passable(cell));
    }
    let stop = std::sync::Arc::new(std::sync::atomic::AtomicBool::new(false));
    let planners: Vec<_> = (0..2)
        .map(|k| {
            let name = server.name.clone();
            let stop = stop.clone();
            std::thread::spawn(move || {
                let mut client = Client::new(&name).unwrap();
                let mut answers = Vec::new();
                let mut i: usize = k;
                while !stop.load(std::sync::atomic::Ordering::Relaxed) {
                    let (start, goal) = (starts[i % 2], goals[(i / 2) % 2]);
                    let answer = client
                        .plan(Query::cells([start.x, start.y], [goal.x, goal.y]))
                        .unwrap();
                    answers.push((start, goal, answer));
                    i += 1;
                }
                answers
            })
        })
        .collect();
    let mut patcher = server.client();
    let mut memory = Vec::new();
    for (k, (patch, cells)) in patches.iter().enumerate() {
        let status = patcher.patch_map(*patch, cells).unwrap();
        assert!(status.map_version >= patch.version);
        if k + 1 == 100 || k + 1 == patches.len() {
            memory.push(group_memory_kib(server.run.pid()));
        }
    }
    stop.store(true, std::sync::atomic::Ordering::Relaxed);
    let answers: Vec<_> = planners
        .into_iter()
        .flat_map(|p| p.join().unwrap())
        .collect();
    // The map of every version, and the checks.
    let mut maps = vec![base.clone()];
    for (patch, cells) in &patches {
        let mut next = maps.last().unwrap().clone();
        apply(&mut next, patch, cells);
        maps.push(next);
    }
    let mut distances: HashMap<(u64, Cell), Vec<f64>> = HashMap::new();
    let mut versions = std::collections::HashSet::new();
    let mut found = 0;
    for (start, goal, answer) in &answers {
        let v = answer.map_version;
        versions.insert(v);
        let grid = &maps[v as usize];
        let dist = distances
            .entry((v, *start))
            .or_insert_with(|| dijkstra(grid, MoveRules::default(), *start));
        let best = dist[(goal.y * grid.width() + goal.x) as usize];
        match answer.status {
            Status::Found => {
                found += 1;
                assert!(
                    (answer.cost - best).abs() < 1e-9,
                    "version {v}: {} against {best}",
                    answer.cost
                );
                let cells: Vec<Cell> = answer.path.iter().map(|&[x, y]| Cell::new(x, y)).collect();
                assert_eq!((cells[0], *cells.last().unwrap()), (*start, *goal));
                search::moves::check_path(grid, MoveRules::default(), &cells)
                    .unwrap_or_else(|e| panic!("version {v}: {e}"));
            }
            Status::NoPath => assert!(best.is_infinite(), "version {v}: no path, but {best}"),
            other => panic!("{other:?}"),
        }
    }
    let no_path = answers.len() - found;
    eprintln!(
        "{} answers on {} map versions ({found} paths, {no_path} without); group memory {memory:?} KiB",
        answers.len(),
        versions.len()
    );
    assert!(
        versions.len() > 20 && found > 0 && no_path > 0,
        "{} versions",
        versions.len()
    );
    let (after_100, after_all) = (memory[0], memory[1]);
    assert!(
        after_all <= after_100 + 4096,
        "memory grew from {after_100} to {after_all} KiB over 900 patches"
    );
    server.stop();
}

/// `count` patches: odd versions close a wall across the map's middle, even ones open it,
/// each with a 3x3 block of random cells beside it.
fn patch_sequence(count: u64) -> Vec<(MapPatch, Vec<u8>)> {
    let mut seed = 0x2545_f491_4f6c_dd1d_u64;
    let mut random = move || {
        seed ^= seed << 13;
        seed ^= seed >> 7;
        seed ^= seed << 17;
        seed
    };
    (1..=count)
        .map(|version| {
            if version % 2 == 1 || random() % 3 > 0 {
                let state = if version % 2 == 1 {
                    CellState::Blocked
                } else {
                    CellState::Free
                };
                let wall = MapPatch {
                    version,
                    publisher: 0,
                    x: 30,
                    y: 0,
                    width: 2,
                    height: 48,
                };
                (wall, vec![state.code() as u8; 96])
            } else {
                let (x, y) = (20 + (random() % 22) as u32, (random() % 45) as u32);
                let cells = (0..9).map(|_| (random() % 2) as u8).collect();
                (
                    MapPatch {
                        version,
                        publisher: 0,
                        x,
                        y,
                        width: 3,
                        height: 3,
                    },
                    cells,
                )
            }
        })
        .collect()
}

fn apply(grid: &mut Grid, patch: &MapPatch, cells: &[u8]) {
    for (i, &code) in cells.iter().enumerate() {
        let cell = Cell::new(
            patch.x + i as u32 % patch.width,
            patch.y + i as u32 / patch.width,
        );
        grid.set_passable(cell, code == CellState::Free.code() as u8);
    }
}

/// Resident memory of the coordinator `pid` and its workers, KiB.
fn group_memory_kib(pid: u32) -> u64 {
    let rss = |pid: u32| {
        let status = std::fs::read_to_string(format!("/proc/{pid}/status")).unwrap_or_default();
        status
            .lines()
            .find_map(|l| l.strip_prefix("VmRSS:"))
            .and_then(|v| v.trim().trim_end_matches("kB").trim().parse::<u64>().ok())
            .unwrap_or(0)
    };
    rss(pid) + leftovers(pid).workers.into_iter().map(rss).sum::<u64>()
}
