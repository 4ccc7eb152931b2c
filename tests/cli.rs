//! The `twinstar` command line as a user runs it: outputs, JSON and exit codes.

mod common;

use common::*;
use std::f64::consts::SQRT_2;
use std::io::Write;
use std::process::{Command, Output, Stdio};

/// `plan --json` on `map`, which must succeed; its answer.
fn plan_json(map: &str, start: &str, goal: &str, extra: &[&str]) -> serde_json::Value {
    let out = plan_on(map, start, goal, &[&["--json"][..], extra].concat());
    assert_eq!(code(&out), 0, "{}", stderr(&out));
    json(&out)
}

/// The command failed with `expected` and said `message` on stderr.
fn assert_fails(output: &Output, expected: i32, message: &str) {
    assert_eq!(code(output), expected, "{}", stderr(output));
    assert!(stderr(output).contains(message), "{}", stderr(output));
}

/// A 6x4 map: a wall at x = 2 with a gap at the bottom row, and a walled-in cell at (5, 0).
const MAP: &str = "type octile\nheight 4\nwidth 6\nmap\n..@.@.\n..@.@@\n..@...\n......\n";

#[test]
fn plan_works_with_no_arguments_on_the_embedded_map() {
    let out = twinstar(&["plan"]);
    assert_eq!(code(&out), 0, "{}", stderr(&out));
    let text = stdout(&out);
    assert!(text.contains("embedded:warehouse-64x48"), "{text}");
    assert!(text.contains("cost"), "{text}");
    assert!(text.contains("admissible"), "{text}");
}

#[test]
fn plan_json_gives_a_valid_optimal_path() {
    let dir = tempfile::tempdir().unwrap();
    let map = write(dir.path(), "m.map", MAP);
    let out = plan_on(map.to_str().unwrap(), "0,0", "3,0", &["--json"]);
    assert_eq!(code(&out), 0, "{}", stderr(&out));
    let v = json(&out);
    // Through the gap at the bottom, with no corner cutting at the wall's end:
    // (0,0) -> (1,1) diagonal, then (1,2) (1,3) (2,3) (3,3) (3,2) (3,1) (3,0): 7 + sqrt 2.
    let cost = v["cost"].as_f64().unwrap();
    assert!((cost - (7.0 + SQRT_2)).abs() < 1e-9, "cost {cost}");
    assert_eq!(v["found"], true);
    assert_eq!(v["optimal"], true);
    let path: Vec<(i64, i64)> = v["path"]
        .as_array()
        .unwrap()
        .iter()
        .map(|c| (c[0].as_i64().unwrap(), c[1].as_i64().unwrap()))
        .collect();
    assert_eq!(path.first(), Some(&(0, 0)));
    assert_eq!(path.last(), Some(&(3, 0)));
    assert_eq!(v["path_cells"].as_u64().unwrap() as usize, path.len());
    for w in path.windows(2) {
        assert!((w[0].0 - w[1].0).abs() <= 1 && (w[0].1 - w[1].1).abs() <= 1);
    }
    assert!(v["expansions"].as_u64().unwrap() > 0);
    assert!(v["time_ms"].as_f64().is_some());

    // Corner cutting passes the wall's end diagonally: (1,2) -> (2,3) -> (3,2).
    let out = plan_on(
        map.to_str().unwrap(),
        "0,0",
        "3,0",
        &["--json", "--corner-cutting"],
    );
    let cost = json(&out)["cost"].as_f64().unwrap();
    assert!((cost - (3.0 + 3.0 * SQRT_2)).abs() < 1e-9, "cost {cost}");
    // 4-connected: no diagonals at all.
    let out = plan_on(
        map.to_str().unwrap(),
        "0,0",
        "3,0",
        &["--json", "--connectivity", "4"],
    );
    assert_eq!(json(&out)["cost"].as_f64(), Some(9.0));
}

/// Jump point search runs by default where it applies, and the output says which engine ran:
/// the same costs from all engines in both modes, A* where JPS does not apply, and an
/// explicit `--engine jps` or `jps+` with the paper's rule refused as a usage error.
#[test]
fn the_engine_that_ran_is_reported() {
    let dir = tempfile::tempdir().unwrap();
    let map = write(dir.path(), "m.map", MAP);
    let map = map.to_str().unwrap();
    for mode in ["inproc", "group"] {
        let run =
            |extra: &[&str]| plan_json(map, "0,0", "3,0", &[&["--mode", mode], extra].concat());
        let jps = run(&[]);
        assert_eq!(jps["engine"], "jps");
        let astar = run(&["--engine", "astar"]);
        assert_eq!(astar["engine"], "astar");
        assert_eq!(jps["cost"], astar["cost"]);
        let tables = run(&["--engine", "jps+"]);
        assert_eq!(tables["engine"], "jps+");
        assert_eq!(tables["cost"], jps["cost"]);
        assert_eq!(tables["expansions"], jps["expansions"]);
        for fallback in [
            &["--connectivity", "4"][..],
            &["--heuristic", "zero"],
            &["--corner-cutting"],
        ] {
            assert_eq!(run(fallback)["engine"], "astar", "{fallback:?}");
            let with_tables = [fallback, &["--engine", "jps+"]].concat();
            assert_eq!(run(&with_tables)["engine"], "astar", "{fallback:?}");
        }
    }
    let paper = plan_on(map, "0,0", "3,0", &["--json", "--meet", "paper"]);
    assert_eq!(json(&paper)["engine"], "astar");
    let refused = plan_on(map, "0,0", "3,0", &["--engine", "jps", "--meet", "paper"]);
    assert_eq!(code(&refused), 2, "{}", stderr(&refused));
    assert!(stderr(&refused).contains("--engine jps cannot run with --meet paper"));
    let refused = plan_on(map, "0,0", "3,0", &["--engine", "jps+", "--meet", "paper"]);
    assert_eq!(code(&refused), 2, "{}", stderr(&refused));
    assert!(stderr(&refused).contains("--engine jps+ cannot run with --meet paper"));
}

/// The group's coordinator answers a query itself when its own search finishes within the
/// inline budget, a pair answers the others, and the output says which: the same cost
/// either way.
#[test]
fn who_answered_is_reported() {
    let dir = tempfile::tempdir().unwrap();
    let map = write(dir.path(), "m.map", MAP);
    let map = map.to_str().unwrap();
    let run = |extra: &[&str]| plan_json(map, "0,0", "3,3", extra);
    let by_coordinator = run(&[]);
    assert_eq!(by_coordinator["answered_by"], "coordinator");
    assert!(by_coordinator["group"].is_null());
    let by_pair = run(&["--inline", "0"]);
    assert_eq!(by_pair["answered_by"], "pair");
    assert!(by_pair["group"]["expansions_fwd"].as_u64().is_some());
    assert_eq!(by_coordinator["cost"], by_pair["cost"]);
    // The paper's rule is the pairs' own: never answered inline.
    assert_eq!(run(&["--meet", "paper"])["answered_by"], "pair");
    assert_eq!(run(&["--mode", "inproc"])["answered_by"], "in_process");
    let text = stdout(&plan_on(map, "0,0", "3,3", &[]));
    assert!(text.contains("answered by the coordinator"), "{text}");
}

#[test]
fn manhattan_is_flagged_as_possibly_not_optimal() {
    let out = twinstar(&["plan", "--heuristic", "manhattan", "--json"]);
    assert_eq!(code(&out), 0, "{}", stderr(&out));
    assert_eq!(json(&out)["optimal"], false);
    let text = stdout(&twinstar(&["plan", "--heuristic", "manhattan"]));
    assert!(text.contains("may not be optimal"), "{text}");
}

#[test]
fn unreachable_goal_exits_5() {
    let dir = tempfile::tempdir().unwrap();
    let map = write(dir.path(), "m.map", MAP);
    let map = map.to_str().unwrap();
    let out = plan_on(map, "0,0", "5,0", &[]);
    assert_eq!(code(&out), 5, "{}", stdout(&out));
    assert!(stdout(&out).contains("no path"));
    let out = plan_on(map, "0,0", "5,0", &["--json"]);
    assert_eq!(code(&out), 5);
    assert_eq!(json(&out)["found"], false);
    assert_eq!(json(&out)["cost"], serde_json::Value::Null);
}

#[test]
fn bad_queries_exit_4_and_name_the_cell() {
    let dir = tempfile::tempdir().unwrap();
    let map = write(dir.path(), "m.map", MAP);
    let map = map.to_str().unwrap();
    let out = plan_on(map, "2,0", "0,0", &[]);
    assert_fails(&out, 4, "start (2, 0) is in an obstacle");
    let out = plan_on(map, "0,0", "6,1", &[]);
    assert_fails(&out, 4, "goal (6, 1) is outside the 6x4 map");
}

#[test]
fn bad_files_exit_3_and_name_the_file_and_line() {
    let dir = tempfile::tempdir().unwrap();
    let missing = dir.path().join("missing.map");
    let out = plan_on(missing.to_str().unwrap(), "0,0", "1,1", &[]);
    assert_fails(&out, 3, "missing.map");

    let bad = write(
        dir.path(),
        "bad.map",
        "type octile\nheight 2\nwidth 2\nmap\n..\n.?\n",
    );
    let out = plan_on(bad.to_str().unwrap(), "0,0", "1,1", &[]);
    assert_fails(&out, 3, "bad.map:6: unknown terrain '?' at column 2");

    let scen = write(
        dir.path(),
        "bad.map.scen",
        "version 1\n0\tbad.map\t2\t2\t0\t0\t1\n",
    );
    let out = twinstar(&["bench", "--scen", scen.to_str().unwrap()]);
    assert_fails(&out, 3, "bad.map.scen:2: expected 9 fields");
}

#[test]
fn bad_arguments_are_usage_errors() {
    let out = twinstar(&["plan", "--start", "1;2"]);
    assert_eq!(code(&out), 2);
    let out = twinstar(&["plan", "--map", "x.map"]);
    assert_fails(&out, 2, "--start <START>|--start-m");
    let out = twinstar(&[
        "gen-map",
        "--size",
        "10",
        "--density",
        "1.5",
        "--out",
        "x.map",
    ]);
    assert_eq!(code(&out), 2);
}

/// Rows for the empty 10x10 map of the bench tests.
fn open_scen(rows: &[(u32, u32, u32, u32, f64)]) -> String {
    scen_rows("maps/x/open.map", (10, 10), rows)
}

#[test]
fn bench_checks_costs_and_reports_json() {
    let dir = tempfile::tempdir().unwrap();
    let out = twinstar(&[
        "gen-map",
        "--size",
        "10",
        "--density",
        "0",
        "--out",
        dir.path().join("open.map").to_str().unwrap(),
    ]);
    assert_eq!(code(&out), 0, "{}", stderr(&out));
    let rows = [
        (0, 0, 9, 9, 9.0 * SQRT_2),
        (0, 0, 9, 0, 9.0),
        (0, 0, 3, 7, 4.0 + 3.0 * SQRT_2),
        (4, 4, 4, 4, 0.0),
    ];
    let scen = write(dir.path(), "open.map.scen", &open_scen(&rows));
    let out = twinstar(&["bench", "--scen", scen.to_str().unwrap(), "--json"]);
    assert_eq!(code(&out), 0, "{}{}", stdout(&out), stderr(&out));
    let v = json(&out);
    assert_eq!(v["scenarios"], 4);
    assert_eq!(v["matched"], 4);
    assert_eq!(v["mismatched"], 0);
    assert_eq!(v["mode"], "group");
    for field in [
        "mean_ms",
        "median_ms",
        "p99_ms",
        "expansions",
        "expansions_per_s",
    ] {
        assert!(v[field].as_f64().is_some(), "{field} missing");
    }

    for field in ["expansions_fwd", "expansions_bwd", "messages_per_query"] {
        assert!(
            v["group"][field].as_f64().is_some(),
            "group.{field} missing"
        );
    }

    // --compare runs A* and jump point search (scans and tables) in process beside the group,
    // on the same rows; bench's default engine is jps+.
    let out = twinstar(&[
        "bench",
        "--scen",
        scen.to_str().unwrap(),
        "--compare",
        "--json",
    ]);
    assert_eq!(code(&out), 0, "{}{}", stdout(&out), stderr(&out));
    let v = json(&out);
    assert_eq!(v["baseline"]["mode"], "inproc");
    assert_eq!(v["baseline"]["engine"], "astar");
    assert_eq!(v["baseline"]["matched"], 4);
    assert_eq!(v["baseline"]["group"], serde_json::Value::Null);
    let runs: Vec<_> = v["candidates"].as_array().unwrap().iter().collect();
    let kinds: Vec<_> = runs
        .iter()
        .map(|c| (c["report"]["mode"].clone(), c["report"]["engine"].clone()))
        .collect();
    assert_eq!(
        kinds,
        [
            (serde_json::json!("inproc"), serde_json::json!("jps")),
            (serde_json::json!("inproc"), serde_json::json!("jps+")),
            (serde_json::json!("group"), serde_json::json!("jps+"))
        ]
    );
    for run in runs {
        assert_eq!(run["report"]["matched"], 4);
        assert!(run["speedup_mean"].as_f64().unwrap() > 0.0);
    }

    // --limit spreads the rows: 2 of 4 takes rows 1 and 3.
    let out = twinstar(&[
        "bench",
        "--scen",
        scen.to_str().unwrap(),
        "--limit",
        "2",
        "--json",
    ]);
    assert_eq!(json(&out)["scenarios"], 2);

    // A row that claims less than the optimum is a mismatch: exit 6, listed with its line.
    let wrong = write(
        dir.path(),
        "wrong.map.scen",
        &open_scen(&[(0, 0, 9, 0, 8.0), (0, 0, 9, 9, 9.0 * SQRT_2)]),
    );
    let out = twinstar(&["bench", "--scen", wrong.to_str().unwrap()]);
    assert_eq!(code(&out), 6);
    assert!(stdout(&out).contains("line 2"), "{}", stdout(&out));
    assert!(
        stdout(&out).contains("matched     1 / 2"),
        "{}",
        stdout(&out)
    );
    // The found path (9) is 1 cell over the claimed 8: the worst excess names that row.
    let out = twinstar(&["bench", "--scen", wrong.to_str().unwrap(), "--json"]);
    let worst = &json(&out)["worst_excess"];
    assert_eq!(worst["line"], 2);
    assert!((worst["cost"].as_f64().unwrap() - 1.0).abs() < 1e-9);
    assert!((worst["ratio"].as_f64().unwrap() - 0.125).abs() < 1e-9);
}

#[test]
fn gen_map_is_reproducible() {
    let dir = tempfile::tempdir().unwrap();
    let a = dir.path().join("a.map");
    let b = dir.path().join("b.map");
    for p in [&a, &b] {
        let out = twinstar(&[
            "gen-map",
            "--size",
            "30",
            "--density",
            "0.25",
            "--seed",
            "42",
            "--out",
            p.to_str().unwrap(),
        ]);
        assert_eq!(code(&out), 0, "{}", stderr(&out));
    }
    let text = std::fs::read_to_string(&a).unwrap();
    assert_eq!(text, std::fs::read_to_string(&b).unwrap());
    assert!(text.starts_with("type octile\nheight 30\nwidth 30\nmap\n"));
    let blocked = text
        .lines()
        .skip(4)
        .flat_map(|l| l.chars())
        .filter(|&c| c == '@')
        .count();
    assert!((150..300).contains(&blocked), "{blocked} blocked of 900");
}

/// `plan --track` on the embedded map: a valid smooth path within the limit, G2 at every
/// joint, samples at most 0.1 cell apart, and the robot following it far more closely than
/// it follows the key-point polyline.
#[test]
fn plan_track_smooths_and_follows_the_path() {
    let out = twinstar(&["plan", "--track", "--json"]);
    assert_eq!(code(&out), 0, "{}", stderr(&out));
    let v = json(&out);
    let robot = &v["robot"];
    let limit = robot["max_curvature"].as_f64().unwrap() * robot["resolution"].as_f64().unwrap();
    let s = &v["smooth"]["smooth"];
    assert_eq!(s["valid"], true, "{}", s["corners"]);
    assert!(s["peak_curvature"].as_f64().unwrap() <= limit);
    assert!(s["max_curvature_jump"].as_f64().unwrap() < 1e-6 * limit);
    let samples = s["samples"].as_array().unwrap();
    for pair in samples.windows(2) {
        let (a, b) = (pair[0].as_array().unwrap(), pair[1].as_array().unwrap());
        let gap = (b[0].as_f64().unwrap() - a[0].as_f64().unwrap())
            .hypot(b[1].as_f64().unwrap() - a[1].as_f64().unwrap());
        assert!(gap <= 0.1 + 1e-9, "samples {gap} apart");
    }
    let min_clearance = s["min_clearance"].as_f64().unwrap();
    let radius_cells = robot["radius"].as_f64().unwrap() / robot["resolution"].as_f64().unwrap();
    assert!(min_clearance >= radius_cells);
    let smooth_max = v["smooth"]["tracking"]["cross_track_max"].as_f64().unwrap();
    let poly_max = v["smooth"]["tracking_polyline"]["cross_track_max"]
        .as_f64()
        .unwrap();
    assert!(smooth_max * 5.0 <= poly_max, "{smooth_max} vs {poly_max}");
    assert!(v["smooth"]["tracking"]["time_to_goal"].as_f64().is_some());
}

#[test]
fn bad_robot_values_are_refused() {
    // Each value outside its range is a bad command line (exit 2), named with the range,
    // before any map is read or group started: nothing runs without end.
    for (flag, value, says) in [
        ("--speed", "0", "speed 0 m/s is outside 0.001..=10 m/s"),
        ("--speed", "1e-300", "speed 1e-300 m/s is outside"),
        (
            "--control-period",
            "1e-9",
            "control period 1e-9 s is outside 0.0001..=10 s",
        ),
        ("--robot-radius", "1e308", "robot radius 1e308 m is outside"),
        (
            "--resolution",
            "1e-300",
            "resolution 1e-300 m per cell is outside",
        ),
        ("--max-curvature", "NaN", "max curvature NaN 1/m is outside"),
        ("--start-m", "1e308,0.5", "coordinate 1e308 m is outside"),
    ] {
        let out = twinstar(&["plan", "--smooth", "--track", flag, value]);
        assert_fails(&out, 2, says);
    }
    // In range each, too wide together: 5 m at 1 cm a cell is 500 cells of inflation.
    let out = twinstar(&[
        "plan",
        "--smooth",
        "--robot-radius",
        "5",
        "--resolution",
        "0.01",
    ]);
    assert_fails(&out, 2, "more than 64");
    // A robot too big for the start cell's surroundings: exit 4, saying why.
    let out = twinstar(&["plan", "--smooth", "--robot-radius", "0.5"]);
    assert_fails(&out, 4, "of an obstacle: the robot does not fit there");
}

/// `bench --smooth --track` on a generated map: every planned path is smoothed without a
/// collision or a curvature-limit break, and tracked.
#[test]
fn bench_smooth_checks_every_path() {
    let dir = tempfile::tempdir().unwrap();
    let map = dir.path().join("open.map");
    let out = twinstar(&[
        "gen-map",
        "--size",
        "40",
        "--density",
        "0.04",
        "--seed",
        "3",
        "--out",
        map.to_str().unwrap(),
    ]);
    assert_eq!(code(&out), 0, "{}", stderr(&out));
    let rows: Vec<(u32, u32, u32, u32, f64)> =
        (0..8).map(|i| (2 + i, 3, 36 - i, 35, 1.0)).collect();
    let scen = write(
        dir.path(),
        "open.map.scen",
        &scen_rows("open.map", (40, 40), &rows),
    );
    let out = twinstar(&[
        "bench",
        "--scen",
        scen.to_str().unwrap(),
        "--map",
        map.to_str().unwrap(),
        "--smooth",
        "--track",
        "--json",
    ]);
    assert_eq!(code(&out), 0, "{}{}", stdout(&out), stderr(&out));
    let v = json(&out);
    assert_eq!(v["scenarios"], 8);
    let planned = v["smoothed"].as_u64().unwrap();
    assert!(planned > 0, "{v}");
    assert_eq!(v["collisions"], 0);
    assert_eq!(v["over_curvature_limit"], 0);
    assert_eq!(v["tracking"]["runs"], planned);
    assert!(v["length_ratio"][4].as_f64().unwrap() <= 1.0 + 1e-9);
}

/// A generated map as a map_server pair: `plan` by metric start and goal finds the cells the
/// frame puts there and the same cost as on the `.map`, times the resolution, in metres.
#[test]
fn ros_maps_plan_in_metres() {
    let dir = tempfile::tempdir().unwrap();
    let map = dir.path().join("g.map");
    let out = twinstar(&[
        "gen-map",
        "--size",
        "60",
        "--density",
        "0.2",
        "--seed",
        "5",
        "--out",
        map.to_str().unwrap(),
    ]);
    assert_eq!(code(&out), 0, "{}", stderr(&out));
    let text = std::fs::read_to_string(&map).unwrap();
    let yaml = movingai_to_ros(&text, dir.path(), "g", 0.5, [-10.0, 4.0, 0.0]);
    let mut planned = 0;
    for (start, goal) in [((1, 1), (58, 57)), ((5, 50), (50, 5)), ((30, 2), (31, 58))] {
        let cells = |(x, y): (u32, u32)| format!("{x},{y}");
        let on_map = plan_on(
            map.to_str().unwrap(),
            &cells(start),
            &cells(goal),
            &["--json"],
        );
        if code(&on_map) == 4 {
            continue; // an end on an obstacle of this random map
        }
        let metres = |(x, y): (u32, u32)| {
            format!(
                "{},{}",
                -10.0 + (f64::from(x) + 0.5) * 0.5,
                4.0 + (60.0 - f64::from(y) - 0.5) * 0.5
            )
        };
        let out = twinstar(&[
            "plan",
            "--map",
            yaml.to_str().unwrap(),
            "--start-m",
            &metres(start),
            "--goal-m",
            &metres(goal),
            "--json",
        ]);
        assert_eq!(code(&out), code(&on_map), "{}", stderr(&out));
        let (a, b) = (json(&on_map), json(&out));
        assert_eq!(b["start"], serde_json::json!([start.0, start.1]));
        assert_eq!(b["goal"], serde_json::json!([goal.0, goal.1]));
        assert_eq!(a["cost"], b["cost"]);
        if let Some(cost) = a["cost"].as_f64() {
            assert!((b["cost_m"].as_f64().unwrap() - cost * 0.5).abs() < 1e-9);
            let first = &b["path_m"][0];
            assert_eq!(
                first,
                &serde_json::json!([
                    -10.0 + (f64::from(start.0) + 0.5) * 0.5,
                    4.0 + (59.5 - f64::from(start.1)) * 0.5
                ])
            );
            planned += 1;
        }
    }
    assert!(planned > 0, "no query could be planned on the random map");
    // Outside the map, in metres: exit 4, saying where the map is.
    let out = twinstar(&[
        "plan",
        "--map",
        yaml.to_str().unwrap(),
        "--start-m",
        "-11,5",
        "--goal-m",
        "0,10",
    ]);
    assert_fails(&out, 4, "start (-11, 5) m is outside the map");
    // A resolution that contradicts the map's own.
    let out = twinstar(&[
        "plan",
        "--map",
        yaml.to_str().unwrap(),
        "--start",
        "1,1",
        "--goal",
        "2,2",
        "--resolution",
        "0.1",
    ]);
    assert_fails(&out, 2, "contradicts");
    // A malformed YAML file: exit 3, naming the file and line.
    let bad = write(dir.path(), "bad.yaml", "image: g.pgm\nresolution: x\n");
    let out = twinstar(&[
        "plan",
        "--map",
        bad.to_str().unwrap(),
        "--start",
        "1,1",
        "--goal",
        "2,2",
    ]);
    assert_fails(&out, 3, "bad.yaml:2");
}

/// `twinstar demo` plans with the group, smooths, tracks and draws: the SVG carries the
/// legend, the map raster and the paths; the PNG decodes at the SVG's size.
#[test]
fn demo_plans_and_draws_the_picture() {
    let dir = tempfile::tempdir().unwrap();
    let (svg, png) = (dir.path().join("d.svg"), dir.path().join("d.png"));
    let out = twinstar(&[
        "demo",
        "--svg",
        svg.to_str().unwrap(),
        "--png",
        png.to_str().unwrap(),
    ]);
    assert_eq!(code(&out), 0, "{}", stderr(&out));
    let text = stdout(&out);
    for line in ["cost", "smooth", "tracking", "picture"] {
        assert!(text.contains(line), "{text}");
    }
    let picture = std::fs::read_to_string(&svg).unwrap();
    for part in [
        "closed by the forward search",
        "meeting node",
        "Curvature along the smooth path",
        "Cross-track error",
        "data:image/png;base64,",
    ] {
        assert!(picture.contains(part), "the SVG lacks {part}");
    }
    // Grid path, smooth path, trajectory, and the plot lines.
    assert!(picture.matches("<polyline").count() >= 6);
    let width: u32 = picture
        .split("width=\"")
        .nth(1)
        .and_then(|w| w.split('"').next())
        .and_then(|w| w.parse().ok())
        .unwrap();
    let decoded = image::open(&png).unwrap();
    assert_eq!(decoded.width(), width);
}

/// `plan --svg` without smoothing, in process: the map and the forward side's closed cells.
#[test]
fn plan_draws_an_inproc_search() {
    let dir = tempfile::tempdir().unwrap();
    let map = write(dir.path(), "m.map", MAP);
    let svg = dir.path().join("p.svg");
    let out = plan_on(
        map.to_str().unwrap(),
        "0,0",
        "5,3",
        &["--mode", "inproc", "--svg", svg.to_str().unwrap()],
    );
    assert_eq!(code(&out), 0, "{}", stderr(&out));
    let picture = std::fs::read_to_string(&svg).unwrap();
    assert!(picture.contains("closed by the forward search"));
    assert!(!picture.contains("closed by the backward search"));
    assert!(!picture.contains("Curvature"));
    // An unwritable picture is an error naming the file, not a panic.
    let out = plan_on(
        map.to_str().unwrap(),
        "0,0",
        "5,3",
        &["--svg", "/nonexistent/dir/p.svg"],
    );
    assert_fails(&out, 1, "/nonexistent/dir/p.svg");
}

/// `paper-table` on two small scales: one CSV row per map and method; the optimal rule gives
/// the A* costs, the paper's rule never less.
#[test]
fn paper_table_compares_the_three_methods() {
    let dir = tempfile::tempdir().unwrap();
    let csv = dir.path().join("t.csv");
    let out = twinstar(&[
        "paper-table",
        "--scales",
        "30,50",
        "--seeds",
        "3",
        "--repeats",
        "1",
        "--csv",
        csv.to_str().unwrap(),
    ]);
    assert_eq!(code(&out), 0, "{}", stderr(&out));
    let text = stdout(&out);
    for name in ["one direction", "paper's rule", "twinstar optimal"] {
        assert_eq!(text.matches(name).count(), 2, "{text}");
    }
    let rows: Vec<Vec<String>> = std::fs::read_to_string(&csv)
        .unwrap()
        .lines()
        .skip(1)
        .map(|l| l.split(',').map(str::to_string).collect())
        .collect();
    assert_eq!(rows.len(), 2 * 3 * 3);
    for map in rows.chunks(3) {
        let cost = |r: &Vec<String>| r[7].parse::<f64>().unwrap();
        // The default engine: jump point search, and A* for the paper's rule.
        let engines: Vec<&str> = map.iter().map(|r| r[4].as_str()).collect();
        assert_eq!(engines, ["jps", "astar", "jps"], "{map:?}");
        assert_eq!(map[0][5], map[2][5], "{map:?}");
        assert!((cost(&map[0]) - cost(&map[2])).abs() < 1e-9, "{map:?}");
        assert!(cost(&map[1]) >= cost(&map[0]) - 1e-9, "{map:?}");
    }
}

/// `serve` reads its input with a bound per line: a line that is not UTF-8 or is ten
/// megabytes long gets its own error (without repeating the line), and the lines after it
/// are answered. A query without a path gives `cost: null`, as `plan --json` does.
#[test]
fn serve_answers_past_bad_and_huge_lines() {
    let dir = tempfile::tempdir().unwrap();
    let map = write(dir.path(), "m.map", MAP);
    let mut input = b"0 0 1 3\n\xff\xfe\n".to_vec();
    input.extend(std::iter::repeat_n(b'9', 10_000_000));
    input.extend(b"\n0 0 0 5\n0 0 5 0\n0 0 3 3 junk-and-more-junk-and-more-junk-and-more\n");
    let mut child = Command::new(env!("CARGO_BIN_EXE_twinstar"))
        .args(["serve", "--map", map.to_str().unwrap(), "--pairs", "1"])
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let mut stdin = child.stdin.take().unwrap();
    let writer = std::thread::spawn(move || stdin.write_all(&input));
    let out = child.wait_with_output().unwrap();
    writer.join().unwrap().unwrap();
    assert_eq!(code(&out), 0, "{}", stderr(&out));
    let answers: Vec<serde_json::Value> = stdout(&out)
        .lines()
        .map(|l| serde_json::from_str(l).unwrap())
        .collect();
    assert_eq!(answers.len(), 6, "{answers:?}");
    assert_eq!(answers[0]["found"], true);
    assert!(answers[1]["error"].as_str().unwrap().contains("not UTF-8"));
    let huge = answers[2]["error"].as_str().unwrap();
    assert!(
        huge.contains("longer than 4096 bytes") && huge.len() < 100,
        "{huge}"
    );
    assert!(answers[3]["error"].as_str().unwrap().contains("outside"));
    assert_eq!(answers[4]["found"], false);
    assert!(answers[4]["cost"].is_null() && answers[4].get("cost").is_some());
    let junk = answers[5]["error"].as_str().unwrap();
    assert!(
        junk.contains("`junk-and-more-junk-and-more-junk...`"),
        "{junk}"
    );
    assert_eq!(answers[5]["line"], 6);
}

/// Input without end is read within bounds: `serve` on a stream of zero bytes keeps its
/// memory (the stream is one endless line, dropped as it comes), and `plan --map /dev/zero`
/// stops at the map file limit with an error naming it.
#[test]
fn endless_input_is_bounded() {
    let mut child = Command::new(env!("CARGO_BIN_EXE_twinstar"))
        .args(["serve", "--mode", "inproc"])
        .stdin(std::fs::File::open("/dev/zero").unwrap())
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
        .unwrap();
    std::thread::sleep(std::time::Duration::from_secs(2));
    let status = std::fs::read_to_string(format!("/proc/{}/status", child.id())).unwrap();
    let rss_kib: u64 = status
        .lines()
        .find_map(|l| l.strip_prefix("VmRSS:"))
        .and_then(|v| v.split_whitespace().next()?.parse().ok())
        .unwrap();
    child.kill().unwrap();
    child.wait().unwrap();
    assert!(
        rss_kib < 100_000,
        "serve holds {rss_kib} KiB reading /dev/zero"
    );
    let out = twinstar(&[
        "plan",
        "--map",
        "/dev/zero",
        "--start",
        "0,0",
        "--goal",
        "1,1",
    ]);
    assert_fails(&out, 3, "is larger than the");
}

/// Output into a pipe that closes early ends twinstar as it ends any Unix tool (by SIGPIPE),
/// without a panic.
#[test]
fn a_closed_output_pipe_ends_quietly() {
    let mut child = Command::new(env!("CARGO_BIN_EXE_twinstar"))
        .args(["serve", "--mode", "inproc"])
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    drop(child.stdout.take());
    let mut stdin = child.stdin.take().unwrap();
    // The first answer meets the closed pipe; the server may be gone before all is written.
    let _ = stdin.write_all("2 2 60 38\n".repeat(1000).as_bytes());
    drop(stdin);
    let out = child.wait_with_output().unwrap();
    use std::os::unix::process::ExitStatusExt;
    assert_eq!(out.status.signal(), Some(libc::SIGPIPE), "{}", stderr(&out));
    assert!(!stderr(&out).contains("panicked"), "{}", stderr(&out));
}

/// Values that would overflow the figures are refused where they come in: a map_server
/// YAML resolution of 1e308 with its file, line and value (exit 3).
#[test]
fn overflowing_map_values_are_refused() {
    let dir = tempfile::tempdir().unwrap();
    let yaml = movingai_to_ros(MAP, dir.path(), "m", 0.05, [0.0, 0.0, 0.0]);
    let text = std::fs::read_to_string(&yaml).unwrap();
    let huge = text
        .lines()
        .map(|l| {
            if l.starts_with("resolution") {
                "resolution: 1e308".to_string()
            } else {
                l.to_string()
            }
        })
        .collect::<Vec<_>>()
        .join("\n");
    std::fs::write(&yaml, huge).unwrap();
    let out = twinstar(&[
        "plan",
        "--map",
        yaml.to_str().unwrap(),
        "--start",
        "0,0",
        "--goal",
        "1,3",
    ]);
    assert_fails(&out, 3, "resolution");
    assert!(stderr(&out).contains("1e308"), "{}", stderr(&out));
}

/// A map that cannot be written is a write error (exit 1), said as such.
#[test]
fn gen_map_says_it_cannot_write() {
    let out = twinstar(&[
        "gen-map",
        "--size",
        "8",
        "--density",
        "0.1",
        "--out",
        "/nonexistent/x.map",
    ]);
    assert_fails(&out, 1, "cannot write /nonexistent/x.map");
}

/// Nothing prints as minus zero: a smoothed path from a cell to itself, and a bench of no
/// scenarios.
#[test]
fn no_minus_zero() {
    let out = twinstar(&[
        "plan", "--start", "2,2", "--goal", "2,2", "--smooth", "--mode", "inproc",
    ]);
    assert_eq!(code(&out), 0, "{}", stderr(&out));
    assert!(!stdout(&out).contains("-0.0"), "{}", stdout(&out));
    let dir = tempfile::tempdir().unwrap();
    let map = write(dir.path(), "m.map", MAP);
    let rows = scen_rows("m.map", (6, 4), &[(0, 0, 1, 3, 3.0)]);
    let scen = write(dir.path(), "m.map.scen", &rows);
    let (scen, map) = (scen.to_str().unwrap(), map.to_str().unwrap());
    let out = twinstar(&[
        "bench", "--scen", scen, "--map", map, "--mode", "inproc", "--limit", "0",
    ]);
    assert_eq!(code(&out), 0, "{}", stderr(&out));
    assert!(stdout(&out).contains("(total 0.00 s)"), "{}", stdout(&out));
}
