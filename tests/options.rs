//! Every option a user gives either acts or is refused with the reason (no option is
//! silently ignored), and what the commands print says what it means.

mod common;

use common::*;
use search::{Cell, Grid};

/// The cells of a `plan --json` path.
fn path_cells(json: &serde_json::Value) -> Vec<Cell> {
    json["path"]
        .as_array()
        .unwrap()
        .iter()
        .map(|p| Cell::new(p[0].as_u64().unwrap() as u32, p[1].as_u64().unwrap() as u32))
        .collect()
}

/// `--robot-radius` alone plans for a robot of that radius: every cell of the path clears
/// the obstacles by it, where a point robot's path grazes them.
#[test]
fn a_robot_radius_alone_plans_for_the_robot() {
    let grid: Grid = maps::default_map::default_map();
    let grown = smoothing::clearance::inflate(&grid, 1.5);
    let point = twinstar(&["plan", "--json"]);
    assert_eq!(code(&point), 0, "{}", stderr(&point));
    let point = json(&point);
    assert!(
        path_cells(&point).iter().any(|&c| !grown.is_passable(c)),
        "the point robot's path keeps 1.5 cells from every obstacle: the test shows nothing"
    );
    let robot = twinstar(&["plan", "--json", "--robot-radius", "0.075"]);
    assert_eq!(code(&robot), 0, "{}", stderr(&robot));
    let robot = json(&robot);
    assert_eq!(robot["robot"]["radius"], 0.075, "{robot}");
    for cell in path_cells(&robot) {
        assert!(
            grown.is_passable(cell),
            "{cell:?} is within 1.5 cells of an obstacle"
        );
    }
    assert!(robot["cost"].as_f64().unwrap() >= point["cost"].as_f64().unwrap());
}

/// An option that the others leave nothing to do is refused (exit 2), naming what it needs.
#[test]
fn options_that_would_do_nothing_are_refused() {
    let costmap_dir = tempfile::tempdir().unwrap();
    std::fs::write(
        costmap_dir.path().join("costmap.pgm"),
        b"P5\n2 1\n255\n\x00\xff",
    )
    .unwrap();
    let yaml = map_server_yaml(
        costmap_dir.path(),
        "costmap",
        "costmap.pgm",
        0.05,
        "mode: scale\n",
    );
    let costmap = yaml.to_str().unwrap();
    let on_costmap = [
        "plan",
        "--costmap",
        costmap,
        "--start",
        "0,0",
        "--goal",
        "1,0",
    ];
    let cases: Vec<(Vec<&str>, &str)> = vec![
        (
            vec!["plan", "--speed", "0.1"],
            "--speed would do nothing here",
        ),
        (
            vec!["plan", "--smooth", "--control-period", "0.05"],
            "add --track",
        ),
        (
            vec!["plan", "--max-curvature", "5"],
            "--max-curvature would do nothing here: it shapes the smooth path: add --smooth",
        ),
        (vec!["plan", "--inflation-radius", "1"], "add --cost-weight"),
        (
            vec!["plan", "--smooth", "--cost-scaling-factor", "3"],
            "add --cost-weight",
        ),
        (vec!["demo", "--inflation-radius", "1"], "add --cost-weight"),
        (vec!["serve", "--max-angular-speed", "2"], "add --track"),
        (
            [&on_costmap[..], &["--robot-radius", "0.1"]].concat(),
            "a saved costmap is planned on as it is",
        ),
        (
            [&on_costmap[..], &["--inflation-radius", "1"]].concat(),
            "carries its own inflation",
        ),
    ];
    for (args, says) in cases {
        let out = twinstar(&args);
        assert_eq!(code(&out), 2, "{args:?}: {}", stderr(&out));
        assert!(stderr(&out).contains(says), "{args:?}: {}", stderr(&out));
    }
    // Where they act they are taken.
    for args in [
        vec!["plan", "--track", "--speed", "0.1"],
        vec!["plan", "--cost-weight", "--inflation-radius", "0.3"],
        vec!["demo", "--max-angular-speed", "2", "--svg", "/dev/null"],
    ] {
        let out = twinstar(&args);
        assert_eq!(code(&out), 0, "{args:?}: {}", stderr(&out));
    }
}

/// A weighted cost is no length: `plan` prints it as weighted with the path's real length,
/// and its JSON gives that length beside the cost.
#[test]
fn a_weighted_cost_is_not_printed_as_metres() {
    let out = twinstar(&["plan", "--json", "--cost-weight", "2"]);
    assert_eq!(code(&out), 0, "{}", stderr(&out));
    let planned = json(&out);
    let length_m = planned["length_m"].as_f64().unwrap();
    assert!((length_m - planned["costs"]["length_m"].as_f64().unwrap()).abs() < 1e-9);
    let weighted_m = planned["cost_m"].as_f64().unwrap();
    assert!(weighted_m > length_m * 1.2, "{planned}");
    let text = stdout(&twinstar(&["plan", "--cost-weight", "2"]));
    let line = text.lines().find(|l| l.starts_with("cost ")).unwrap();
    assert!(line.contains("weighted"), "{line}");
    assert!(line.contains(&format!("{length_m:.4} m")), "{line}");
    assert!(!line.contains(&format!("{weighted_m:.4} m")), "{line}");
    // Without costs the cost is the length, in cells and metres.
    let plain = json(&twinstar(&["plan", "--json"]));
    assert!((plain["cost_m"].as_f64().unwrap() - plain["length_m"].as_f64().unwrap()).abs() < 1e-9);
}

/// A control step longer than the whole path (10 m/s held for 10 s): the robot's start is
/// no arrival, and a robot that flies off the path is reported as not at the goal.
#[test]
fn a_coarse_controller_does_not_arrive_where_it_starts() {
    let out = twinstar(&[
        "plan",
        "--json",
        "--track",
        "--speed",
        "10",
        "--control-period",
        "10",
    ]);
    assert_eq!(code(&out), 0, "{}", stderr(&out));
    let tracking = &json(&out)["smooth"]["tracking"];
    assert!(
        tracking["trajectory"].as_array().unwrap().len() > 1,
        "{tracking}"
    );
    assert_ne!(tracking["time_to_goal"], 0.0, "{tracking}");
    if let Some(time) = tracking["time_to_goal"].as_f64() {
        // Arrived only if a step took it to the goal.
        assert!(
            time >= 10.0 && tracking["cross_track_max"].as_f64().unwrap() < 1.0,
            "{tracking}"
        );
    }
}
