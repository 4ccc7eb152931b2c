//! The process group as real processes: coordinator, forward and backward workers over
//! iceoryx2. Every run checks afterwards that no worker and no iceoryx2 file of its group is
//! left (see `common`), and cleans up if a test fails.

mod common;

use common::*;
use maps::movingai::format_map;
use oracle::dijkstra;
use proptest::prelude::*;
use proptest::test_runner::Config;
use search::random::random_grid;
use search::{Cell, Graph, Grid, Heuristic, MoveRules, Search, astar};
use std::path::Path;
use std::process::Output;
use std::time::Duration;

/// `bench` with one pair that answers every query (`--inline 0`: these tests are of the
/// pair, not of the coordinator's own search), with `extra` arguments.
fn bench_on_one_pair(scen: &str, map: &str, extra: &[&str]) -> Run {
    let args = [
        "bench", "--scen", scen, "--map", map, "--inline", "0", "--pairs", "1",
    ];
    Run::start(&[&args[..], extra].concat())
}

/// `serve` on `map` with one pair that answers every query.
fn serve_on_one_pair(map: &Path) -> Run {
    Run::serve(&[
        "--map",
        map.to_str().unwrap(),
        "--inline",
        "0",
        "--pairs",
        "1",
    ])
}

/// A scenario file whose lengths are the single-process A*'s costs.
fn scenarios_from_astar(grid: &Grid, rules: MoveRules, queries: &[(Cell, Cell)]) -> String {
    let graph = Graph::new(grid, rules);
    let mut search = Search::new();
    let rows: Vec<_> = queries
        .iter()
        .filter_map(|&(s, g)| {
            let path = astar(&mut search, graph.view(), s, g, Heuristic::Octile).path?;
            Some((s.x, s.y, g.x, g.y, path.cost))
        })
        .collect();
    scen_rows("maps/x/random.map", (grid.width(), grid.height()), &rows)
}

/// `grid` and a scenario file of `queries` with the A*'s costs, written to `dir`.
fn random_bench(dir: &std::path::Path, grid: &Grid, queries: &[(Cell, Cell)]) -> (String, String) {
    let map = write(dir, "random.map", &format_map(grid));
    let scen = write(
        dir,
        "random.map.scen",
        &scenarios_from_astar(grid, MoveRules::default(), queries),
    );
    (map.display().to_string(), scen.display().to_string())
}

fn rules_strategy() -> impl Strategy<Value = MoveRules> {
    prop_oneof![
        Just(MoveRules::default()),
        Just(MoveRules {
            corner_cutting: true,
            ..MoveRules::default()
        }),
        Just(MoveRules {
            connectivity: search::Connectivity::Four,
            ..MoveRules::default()
        }),
    ]
}

proptest! {
    #![proptest_config(Config { cases: 6, ..Config::default() })]

    /// On random maps, every answer of the group costs what the single-process A* costs,
    /// with one pair and with two, and with tiny batches (many messages, long delays
    /// between the sides) as well as the default.
    #[test]
    fn group_costs_equal_single_process_astar(
        size in 20u32..70,
        density in 0.0f64..0.35,
        seed in any::<u64>(),
        rules in rules_strategy(),
        picks in prop::collection::vec((any::<prop::sample::Index>(), any::<prop::sample::Index>()), 40),
        pairs in 1u32..=2,
        batch in prop_oneof![Just(3u32), Just(64), Just(1024)],
    ) {
        let grid = random_grid(size, size, density, seed).unwrap();
        let free: Vec<Cell> = grid.passable_cells().collect();
        let queries: Vec<(Cell, Cell)> =
            picks.iter().map(|(a, b)| (*a.get(&free), *b.get(&free))).collect();
        let dir = tempfile::tempdir().unwrap();
        let map = write(dir.path(), "random.map", &format_map(&grid));
        let scen = write(dir.path(), "random.map.scen", &scenarios_from_astar(&grid, rules, &queries));
        let mut args = vec![
            "bench".to_string(), "--scen".into(), scen.display().to_string(),
            "--map".into(), map.display().to_string(), "--mode".into(), "group".into(),
            "--inline".into(), "0".into(), "--pairs".into(), pairs.to_string(), "--batch".into(), batch.to_string(), "--json".into(),
        ];
        if rules.corner_cutting {
            args.push("--corner-cutting".into());
        }
        if rules.connectivity == search::Connectivity::Four {
            args.extend(["--connectivity".into(), "4".into()]);
        }
        let args: Vec<&str> = args.iter().map(String::as_str).collect();
        let out = twinstar(&args);
        prop_assert_eq!(code(&out), 0, "{}{}", stdout(&out), stderr(&out));
        let v = json(&out);
        prop_assert_eq!(&v["mode"], "group");
        prop_assert_eq!(&v["mismatched"], 0);
        prop_assert_eq!(&v["matched"], &v["scenarios"]);
    }
}

proptest! {
    #![proptest_config(Config { cases: 6, ..Config::default() })]

    /// Jump point search, in process and in the group (one pair and two, tiny batches and
    /// large, every query to a pair or routed), answers every query of a random map in both
    /// directions with the cost of an independent Dijkstra, on maps with water (a query runs
    /// on its start's terrain).
    #[test]
    fn jump_point_search_matches_dijkstra_in_both_modes(
        width in 20u32..90,
        height in 20u32..70,
        density in 0.0f64..0.4,
        seed in any::<u64>(),
        water in any::<bool>(),
        picks in prop::collection::vec((any::<prop::sample::Index>(), any::<prop::sample::Index>()), 25),
        pairs in 1u32..=2,
        batch in prop_oneof![Just(2u32), Just(1024)],
    ) {
        let mut grid = random_grid(width, height, density, seed).unwrap();
        if water {
            for y in 0..height / 2 {
                for x in 0..width / 3 {
                    if grid.is_passable(Cell::new(x, y)) {
                        grid.set_terrain(Cell::new(x, y), search::grid::Terrain::Water);
                    }
                }
            }
        }
        let free: Vec<Cell> = grid.passable_cells().collect();
        let rules = MoveRules::default();
        let mut rows = Vec::new();
        for (a, b) in &picks {
            let (s, g) = (*a.get(&free), *b.get(&free));
            for (from, to) in [(s, g), (g, s)] {
                let cost = dijkstra(&grid, rules, from)[(to.y * width + to.x) as usize];
                if cost.is_finite() {
                    rows.push((from.x, from.y, to.x, to.y, cost));
                }
            }
        }
        let dir = tempfile::tempdir().unwrap();
        let map = write(dir.path(), "random.map", &format_map(&grid));
        let scen = write(dir.path(), "random.map.scen", &scen_rows("maps/x/random.map", (width, height), &rows));
        // The group with `--inline 0` (every query to a pair with jump point search, racing
        // or meeting between jump points) and with its default budget (a query the
        // coordinator does not finish within it goes where the router says: the
        // coordinator, a jump point pair that races or meets, or an A* pair).
        let runs: [(&str, &str, &[&str]); 4] = [
            ("inproc", "0", &[]),
            ("group", "0", &[]),
            ("group", "0", &["--jump-pairs", "meet"]),
            ("group", "64", &[]),
        ];
        for (mode, inline, extra) in runs {
            let (pairs, batch) = (pairs.to_string(), batch.to_string());
            let mut args = vec![
                "bench", "--scen", scen.to_str().unwrap(), "--map", map.to_str().unwrap(),
                "--mode", mode, "--engine", "jps", "--inline", inline, "--pairs", &pairs, "--batch", &batch, "--json",
            ];
            args.extend_from_slice(extra);
            let out = twinstar(&args);
            prop_assert_eq!(code(&out), 0, "{}{}", stdout(&out), stderr(&out));
            let v = json(&out);
            prop_assert_eq!(&v["engine"], "jps");
            prop_assert_eq!(&v["mismatched"], 0, "{} {:?}", mode, extra);
            prop_assert_eq!(&v["matched"], rows.len());
            if !extra.is_empty() {
                // Every query a pair answered met between jump points.
                let group = &v["group"];
                prop_assert_eq!(&group["answered_by_meeting_pairs"], rows.len() as u64 - group["answered_by_coordinator"].as_u64().unwrap());
            }
        }
    }
}

/// A 3x3 room walled in at the start, in a 300x300 open map: the forward side exhausts its
/// room at once, and the query ends with "no path" before the backward side floods the map.
#[test]
fn unreachable_goal_ends_when_one_side_is_exhausted() {
    let mut grid = Grid::new(300, 300).unwrap();
    for i in 0..5 {
        for (x, y) in [(i, 4), (4, i)] {
            grid.set_passable(Cell::new(x, y), false);
        }
    }
    let dir = tempfile::tempdir().unwrap();
    let map = write(dir.path(), "walled.map", &format_map(&grid));
    let out = twinstar(&[
        "plan",
        "--map",
        map.to_str().unwrap(),
        "--start",
        "1,1",
        "--goal",
        "299,299",
        "--inline",
        "0",
        "--json",
    ]);
    assert_eq!(code(&out), 5, "{}", stderr(&out));
    let v = json(&out);
    assert_eq!(v["found"], false);
    assert_eq!(v["mode"], "group");
    let forward = v["group"]["expansions_fwd"].as_u64().unwrap();
    let backward = v["group"]["expansions_bwd"].as_u64().unwrap();
    assert!(
        forward <= 16,
        "the forward side's room has 16 cells: {forward}"
    );
    let outside = 300 * 300 - 25;
    assert!(
        backward < outside,
        "the backward side flooded all {outside} cells of its region before the stop"
    );
}

#[test]
fn start_equal_to_goal_costs_nothing() {
    let out = twinstar(&["plan", "--start", "5,5", "--goal", "5,5", "--json"]);
    assert_eq!(code(&out), 0, "{}", stderr(&out));
    let v = json(&out);
    assert_eq!(v["cost"], 0.0);
    assert_eq!(v["path"], serde_json::json!([[5, 5]]));
    assert_eq!(v["mode"], "group");
}

/// The paper's rule runs and returns valid paths; on the embedded map it is marked as not
/// provably optimal.
#[test]
fn paper_rule_returns_a_valid_path() {
    let out = twinstar(&["plan", "--meet", "paper", "--json"]);
    assert_eq!(code(&out), 0, "{}", stderr(&out));
    let v = json(&out);
    assert_eq!(v["found"], true);
    assert_eq!(v["optimal"], false);
    let optimal = json(&twinstar(&["plan", "--json"]));
    assert!(v["cost"].as_f64().unwrap() >= optimal["cost"].as_f64().unwrap() - 1e-9);
}

/// Two groups on one host at once: each has its own services (its own file prefix), so
/// neither sees the other's messages and both answer everything right.
#[test]
fn two_groups_run_at_once() {
    let grid = random_grid(120, 120, 0.25, 7).unwrap();
    let free: Vec<Cell> = grid.passable_cells().collect();
    let queries: Vec<(Cell, Cell)> = (0..150)
        .map(|i| (free[i * 37 % free.len()], free[i * 91 % free.len()]))
        .collect();
    let dir = tempfile::tempdir().unwrap();
    let (map, scen) = random_bench(dir.path(), &grid, &queries);
    let args = ["--batch", "16", "--json"];
    let first = bench_on_one_pair(&scen, &map, &args);
    let second = bench_on_one_pair(&scen, &map, &args);
    for out in [first.finish(), second.finish()] {
        assert_eq!(code(&out), 0, "{}{}", stdout(&out), stderr(&out));
        let v = json(&out);
        assert_eq!(v["matched"], v["scenarios"]);
    }
}

/// Ctrl-C (SIGINT) or SIGTERM to the coordinator in the middle of a bench: it shuts its
/// workers down, removes its files and exits with 130.
#[test]
fn interrupted_coordinator_cleans_up() {
    let dir = tempfile::tempdir().unwrap();
    let (map, scen) = long_bench(dir.path());
    for signal in [libc::SIGINT, libc::SIGTERM] {
        let run = bench_on_one_pair(&scen, &map, &[]);
        wait_for_workers(run.pid());
        run.signal(signal);
        let out = run.finish();
        assert_eq!(code(&out), 130, "{}", stderr(&out));
        assert!(stderr(&out).contains("interrupted"), "{}", stderr(&out));
    }
}

/// A coordinator killed outright (SIGKILL) cannot clean up; its workers notice the dead
/// parent and leave within a second.
#[test]
fn workers_leave_when_the_coordinator_is_killed() {
    let dir = tempfile::tempdir().unwrap();
    let (map, scen) = long_bench(dir.path());
    let run = bench_on_one_pair(&scen, &map, &[]);
    let pid = run.pid();
    wait_for_workers(pid);
    run.signal(libc::SIGKILL);
    let deadline = std::time::Instant::now() + Duration::from_secs(1);
    while !leftovers(pid).workers.is_empty() && std::time::Instant::now() < deadline {
        std::thread::sleep(Duration::from_millis(10));
    }
    assert_eq!(leftovers(pid).workers, Vec::<u32>::new());
    // The guard (drop of `run`) removes the files the killed coordinator could not.
}

/// A bench that runs for many seconds (5000 corner-to-corner queries on an open 400x400
/// map, a cell away from the edges so that a robot of one cell's radius fits). Its published
/// lengths are placeholders: the tests that use it stop it early.
fn long_bench(dir: &std::path::Path) -> (String, String) {
    let grid = Grid::new(400, 400).unwrap();
    let rows: Vec<_> = (0..5000)
        .map(|i| (1 + i % 7, 1, 398, 398 - i % 5, 1.0))
        .collect();
    let map = write(dir, "open.map", &format_map(&grid));
    let scen = write(
        dir,
        "open.map.scen",
        &scen_rows("maps/x/open.map", (400, 400), &rows),
    );
    (map.display().to_string(), scen.display().to_string())
}

/// A group started after a crashed one comes up cleanly and removes the crashed group's
/// files (its coordinator is dead), but not those of a group still running.
#[test]
fn a_new_group_removes_the_files_of_a_crashed_one() {
    let dir = tempfile::tempdir().unwrap();
    let (map, scen) = long_bench(dir.path());
    let crashed = bench_on_one_pair(&scen, &map, &[]);
    let crashed_pid = crashed.pid();
    wait_for_workers(crashed_pid);
    let _guard = crashed.kill_leaving_files();
    let deadline = std::time::Instant::now() + Duration::from_secs(2);
    while !leftovers(crashed_pid).workers.is_empty() && std::time::Instant::now() < deadline {
        std::thread::sleep(Duration::from_millis(10));
    }
    // The crashed group's own files may already be gone: any coordinator that starts on the
    // host (another test's) removes them. One more file under its prefix makes sure there is
    // something to remove whatever the order.
    std::fs::write(format!("/dev/shm/iox2_ts{crashed_pid:x}x0_planted"), b"").unwrap();
    assert!(!leftovers(crashed_pid).files.is_empty());
    let running = bench_on_one_pair(&scen, &map, &[]);
    wait_for_workers(running.pid());
    let out = twinstar(&["plan", "--json"]);
    assert_eq!(code(&out), 0, "{}", stderr(&out));
    assert_eq!(
        leftovers(crashed_pid).files,
        Vec::<std::path::PathBuf>::new()
    );
    assert!(
        !leftovers(running.pid()).files.is_empty(),
        "a live group's files were removed"
    );
    running.signal(libc::SIGTERM);
    assert_eq!(code(&running.finish()), 130);
}

/// The tracker process too leaves when its coordinator is killed, also in the middle of a
/// long job (a simulation of over a million control steps), and the last child to leave
/// takes the group's files with it: within a second, nothing of the group is left.
#[test]
fn the_tracker_leaves_when_the_coordinator_is_killed() {
    let dir = tempfile::tempdir().unwrap();
    let (map, _) = long_bench(dir.path());
    let run = Run::start(&[
        "plan",
        "--map",
        &map,
        "--start",
        "1,1",
        "--goal",
        "398,398",
        "--smooth",
        "--track",
        "--control-period",
        "0.001",
    ]);
    let pid = run.pid();
    wait_for_children(pid, 3);
    run.signal(libc::SIGKILL);
    let deadline = std::time::Instant::now() + Duration::from_secs(1);
    while leftovers(pid) != Leftovers::default() && std::time::Instant::now() < deadline {
        std::thread::sleep(Duration::from_millis(10));
    }
    assert_eq!(leftovers(pid), Leftovers::default());
}

/// Waits until the coordinator's two workers are running.
fn wait_for_workers(coordinator: u32) {
    wait_for_children(coordinator, 2);
}

/// Waits until `count` children of the coordinator are running.
fn wait_for_children(coordinator: u32, count: usize) {
    let deadline = std::time::Instant::now() + Duration::from_secs(60);
    while leftovers(coordinator).workers.len() < count {
        assert!(
            std::time::Instant::now() < deadline,
            "workers did not start"
        );
        std::thread::sleep(Duration::from_millis(10));
    }
    // Let the group get into its queries.
    std::thread::sleep(Duration::from_millis(200));
}

/// The role of a worker process, from its command line.
fn role_of(pid: u32) -> String {
    let cmdline = std::fs::read(format!("/proc/{pid}/cmdline")).unwrap_or_default();
    cmdline
        .split(|&b| b == 0)
        .nth(1)
        .map(|r| String::from_utf8_lossy(r).into_owned())
        .unwrap_or_default()
}

/// A bench of `count` queries spread over the free cells of `grid` through one pair, its
/// answers in JSON, once both workers run.
fn bench_under_faults(dir: &Path, grid: &Grid, count: usize) -> Run {
    let free: Vec<Cell> = grid.passable_cells().collect();
    let queries: Vec<(Cell, Cell)> = (0..count)
        .map(|i| {
            let a = free[(i * 7919) % free.len()];
            let b = free[(i * 104_729 + free.len() / 2) % free.len()];
            (a, b)
        })
        .collect();
    let (map, scen) = random_bench(dir, grid, &queries);
    let run = bench_on_one_pair(&scen, &map, &["--json"]);
    wait_for_workers(run.pid());
    run
}

/// Sends `signal` to the worker of `role` among `workers` (the coordinator's children).
fn signal_worker(workers: &[u32], role: &str, signal: i32) {
    let Some(&victim) = workers.iter().find(|&&w| role_of(w) == role) else {
        panic!("no {role} among {workers:?}: did the bench end early?");
    };
    // SAFETY: kill(2) on a pid this test found as the coordinator's child.
    unsafe {
        libc::kill(victim as i32, signal);
    }
}

/// The JSON of a bench that exited 0 with every answer at the published optimum.
fn every_answer_matched(out: &Output) -> serde_json::Value {
    assert_eq!(code(out), 0, "{}", stderr(out));
    let v = json(out);
    assert_eq!(v["scenarios"], v["matched"], "{v}");
    assert_eq!(v["mismatched"], 0);
    v
}

/// Workers killed with SIGKILL in the middle of a batch of queries, forward and backward in
/// turn, one of them while its pair is still coming up: the coordinator replaces the pair,
/// runs the cut query again, and every answer is still the optimum; none is lost, and
/// nothing of the dead workers is left behind.
#[test]
fn killed_workers_are_replaced_and_no_answer_is_lost() {
    let dir = tempfile::tempdir().unwrap();
    let grid = random_grid(300, 300, 0.2, 11).unwrap();
    let run = bench_under_faults(dir.path(), &grid, 2500);
    let pid = run.pid();
    let mut replaced = Vec::new();
    for round in 0..4 {
        let workers = leftovers(pid).workers;
        let wanted = if round % 2 == 0 {
            "planner-fwd"
        } else {
            "planner-bwd"
        };
        signal_worker(&workers, wanted, libc::SIGKILL);
        let killed = std::time::Instant::now();
        // Until two workers run again, neither of them one that was there before.
        loop {
            let now = leftovers(pid).workers;
            if now.len() == 2 && now.iter().all(|w| !workers.contains(w)) {
                break;
            }
            if killed.elapsed() > Duration::from_secs(10) {
                let out = run.finish();
                panic!(
                    "the pair was not replaced; the coordinator exited {}:\n{}",
                    code(&out),
                    stderr(&out)
                );
            }
            std::thread::sleep(Duration::from_millis(1));
        }
        replaced.push(killed.elapsed());
        // Round 1's replacement is killed at once, most likely before it is ready.
        if round != 1 {
            std::thread::sleep(Duration::from_millis(100));
        }
    }
    let v = every_answer_matched(&run.finish());
    assert_eq!(v["worker_restarts"], 4);
    eprintln!("kill to replacement pair running: {replaced:?}");
}

/// A backward worker stopped (SIGSTOP) in the middle of a batch of queries while its forward
/// partner answers alone: its command buffer fills, and the coordinator, which waited for
/// room for ever, gives the command up after a while, replaces the pair and answers every
/// query. (Killed workers, above, showed the hang at times: the dead worker's buffer filled
/// before the coordinator looked for exits.)
#[test]
fn a_stuck_worker_is_replaced_and_no_answer_is_lost() {
    let dir = tempfile::tempdir().unwrap();
    let grid = random_grid(120, 120, 0.2, 5).unwrap();
    let run = bench_under_faults(dir.path(), &grid, 3000);
    signal_worker(&leftovers(run.pid()).workers, "planner-bwd", libc::SIGSTOP);
    let out = run.finish_within(Duration::from_secs(120));
    let v = every_answer_matched(&out);
    assert!(v["worker_restarts"].as_u64() >= Some(1), "{v}");
    assert!(
        stderr(&out).contains("of the pair's 2 workers"),
        "{}",
        stderr(&out)
    );
}

/// The cost the single-process A* gives for a query.
fn astar_cost(grid: &Grid, start: Cell, goal: Cell) -> Option<f64> {
    let graph = Graph::new(grid, MoveRules::default());
    astar(
        &mut Search::new(),
        graph.view(),
        start,
        goal,
        Heuristic::Octile,
    )
    .path
    .map(|p| p.cost)
}

/// Waits until the coordinator runs two workers, none of them one of `before`; returns how
/// long that took.
fn wait_for_new_pair(coordinator: u32, before: &[u32]) -> Duration {
    let started = std::time::Instant::now();
    loop {
        let now = leftovers(coordinator).workers;
        if now.len() == 2 && now.iter().all(|w| !before.contains(w)) {
            return started.elapsed();
        }
        assert!(
            started.elapsed() < Duration::from_secs(10),
            "the pair was not replaced"
        );
        std::thread::sleep(Duration::from_millis(1));
    }
}

/// `serve` keeps one group for many queries. A worker killed while the group is idle is
/// replaced without a query to notice it, and one killed just before a query is replaced
/// while that query waits; every answer is the optimum.
#[test]
fn serve_replaces_workers_killed_between_queries() {
    let dir = tempfile::tempdir().unwrap();
    let grid = random_grid(120, 120, 0.2, 5).unwrap();
    let map = write(dir.path(), "r.map", &format_map(&grid));
    let free: Vec<Cell> = grid.passable_cells().collect();
    let mut run = serve_on_one_pair(&map);
    let pid = run.pid();
    let check = |run: &mut Run, i: usize| {
        let (s, g) = (free[i * 31 % free.len()], free[(i * 57 + 999) % free.len()]);
        let answer = run.ask(&format!("{} {} {} {}", s.x, s.y, g.x, g.y));
        let expected = astar_cost(&grid, s, g);
        assert_eq!(answer["found"], expected.is_some(), "{answer}");
        if let Some(cost) = expected {
            assert!(
                (answer["cost"].as_f64().unwrap() - cost).abs() < 1e-9,
                "{answer}"
            );
        }
    };
    check(&mut run, 1);
    for (round, victim_role) in ["planner-fwd", "planner-bwd", "planner-fwd"]
        .iter()
        .enumerate()
    {
        let workers = leftovers(pid).workers;
        let victim = *workers
            .iter()
            .find(|&&w| role_of(w) == *victim_role)
            .unwrap();
        // SAFETY: kill(2) on the coordinator's own worker.
        unsafe {
            libc::kill(victim as i32, libc::SIGKILL);
        }
        if round == 1 {
            // Ask at once: the query waits for the replacement.
            check(&mut run, 10 + round);
            wait_for_new_pair(pid, &workers);
        } else {
            let took = wait_for_new_pair(pid, &workers);
            eprintln!("idle worker killed, pair replaced after {took:?}");
            check(&mut run, 10 + round);
        }
    }
    // Bad lines get an error line and the server goes on.
    let answer = run.ask("1 2 three 4");
    assert!(
        answer["error"].as_str().unwrap().contains("three"),
        "{answer}"
    );
    check(&mut run, 20);
    run.close_input();
    let out = run.finish();
    assert_eq!(code(&out), 0, "{}", stderr(&out));
}

/// Resident memory of a process, in KiB.
fn rss_kib(pid: u32) -> u64 {
    std::fs::read_to_string(format!("/proc/{pid}/status"))
        .unwrap_or_default()
        .lines()
        .find_map(|l| l.strip_prefix("VmRSS:"))
        .and_then(|v| v.split_whitespace().next()?.parse().ok())
        .unwrap_or(0)
}

/// 10,000 queries through one group: the resident memory of the coordinator and its workers
/// after the first 1,000 and after all of them.
#[test]
fn ten_thousand_queries_through_one_group_in_bounded_memory() {
    let dir = tempfile::tempdir().unwrap();
    let grid = random_grid(64, 64, 0.2, 9).unwrap();
    let map = write(dir.path(), "r.map", &format_map(&grid));
    let free: Vec<Cell> = grid.passable_cells().collect();
    let mut run = serve_on_one_pair(&map);
    let pid = run.pid();
    let total_rss = || {
        rss_kib(pid)
            + leftovers(pid)
                .workers
                .iter()
                .map(|&w| rss_kib(w))
                .sum::<u64>()
    };
    let mut warm = 0;
    for i in 0..10_000usize {
        let (s, g) = (free[i * 13 % free.len()], free[(i * 101 + 7) % free.len()]);
        let answer = run.ask(&format!("{} {} {} {}", s.x, s.y, g.x, g.y));
        assert!(answer["error"].is_null(), "{answer}");
        if i % 500 == 0 {
            let expected = astar_cost(&grid, s, g).expect("the random map is connected here");
            let cost = answer["cost"].as_f64().unwrap();
            assert!((cost - expected).abs() < 1e-9, "query {i}: {answer}");
        }
        if i == 999 {
            warm = total_rss();
        }
    }
    let end = total_rss();
    eprintln!(
        "resident memory of the group: {warm} KiB after 1,000 queries, {end} KiB after 10,000"
    );
    assert!(warm > 0 && end > 0);
    assert!(
        end <= warm + 4096,
        "the group grew by {} KiB over 9,000 queries",
        end - warm
    );
    run.close_input();
    assert_eq!(code(&run.finish()), 0);
}

/// A group's shared memory, event sockets and service files are its user's alone: no
/// permission bit for group or others, in a per-user iceoryx2 folder others cannot enter.
/// When the test runs as root it also shows that another user (nobody) cannot read a
/// segment, and so cannot inject anything into it.
#[test]
fn group_files_are_private_to_their_user() {
    use std::os::unix::fs::{MetadataExt, PermissionsExt};
    use std::os::unix::process::CommandExt;
    let dir = tempfile::tempdir().unwrap();
    let (map, scen) = long_bench(dir.path());
    let run = bench_on_one_pair(&scen, &map, &[]);
    wait_for_workers(run.pid());
    let files = leftovers(run.pid()).files;
    assert!(files.len() > 10, "{files:?}");
    for file in &files {
        let mode = std::fs::metadata(file).unwrap().permissions().mode();
        assert_eq!(mode & 0o077, 0, "{} has mode {mode:o}", file.display());
    }
    let root = shared::group::root_dir();
    let mode = std::fs::metadata(&root).unwrap().permissions().mode();
    assert_eq!(mode & 0o007, 0, "{} has mode {mode:o}", root.display());
    // SAFETY: geteuid has no preconditions.
    if unsafe { libc::geteuid() } == 0 {
        let segment = files
            .iter()
            .find(|f| f.starts_with("/dev/shm"))
            .expect("a shared-memory segment");
        assert_ne!(std::fs::metadata(segment).unwrap().uid(), 65534);
        let out = std::process::Command::new("cat")
            .arg(segment)
            .uid(65534)
            .gid(65534)
            .output()
            .unwrap();
        assert!(
            !out.status.success(),
            "nobody could read {}",
            segment.display()
        );
        assert!(
            String::from_utf8_lossy(&out.stderr).contains("Permission denied"),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
    } else {
        eprintln!("SKIPPED the other-user check: it needs root to act as another user");
    }
    run.signal(libc::SIGTERM);
    assert_eq!(code(&run.finish()), 130);
}

/// A tracker killed as it starts, and its replacement killed while it smooths a bench's
/// paths: each time a new one starts, gets the terrain from the service's history, the path
/// in hand is sent again, and every path of the file is smoothed.
#[test]
fn a_killed_tracker_is_replaced_and_no_path_is_lost() {
    let dir = tempfile::tempdir().unwrap();
    let grid = Grid::new(60, 60).unwrap();
    let rows: Vec<_> = (0..300u32)
        .map(|i| (1 + i % 9, 1 + i % 7, 58 - i % 11, 58 - i % 5, 1.0))
        .collect();
    let map = write(dir.path(), "open.map", &format_map(&grid));
    let scen = write(
        dir.path(),
        "open.map.scen",
        &scen_rows("maps/x/open.map", (60, 60), &rows),
    );
    let run = bench_on_one_pair(
        scen.to_str().unwrap(),
        map.to_str().unwrap(),
        &["--smooth", "--json"],
    );
    let pid = run.pid();
    let tracker = || {
        leftovers(pid)
            .workers
            .into_iter()
            .find(|&w| role_of(w) == "tracker")
    };
    let mut killed = Vec::new();
    for pause in [Duration::ZERO, Duration::from_millis(300)] {
        let since = std::time::Instant::now();
        let victim = loop {
            if let Some(t) = tracker().filter(|t| !killed.contains(t)) {
                break t;
            }
            if since.elapsed() > Duration::from_secs(30) {
                let out = run.finish();
                panic!("no new tracker; exit {}: {}", code(&out), stderr(&out));
            }
            std::thread::sleep(Duration::from_millis(1));
        };
        std::thread::sleep(pause);
        // SAFETY: kill(2) on the coordinator's own child.
        unsafe {
            libc::kill(victim as i32, libc::SIGKILL);
        }
        killed.push(victim);
    }
    let out = run.finish();
    assert_eq!(code(&out), 0, "{}", stderr(&out));
    let v = json(&out);
    assert_eq!(v["scenarios"], 300);
    assert_eq!(v["smoothed"], 300, "{v}");
    assert_eq!(v["valid"], 300, "{v}");
    assert_eq!(
        stderr(&out).matches("the tracker died").count(),
        2,
        "{}",
        stderr(&out)
    );
}
