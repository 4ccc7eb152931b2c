//! `cost-bench` and `convert` as real processes, on the embedded map (no files needed).

mod common;

use common::{code, json, stderr, twinstar};

/// The warehouse at 0.05 m a cell with a 0.2 m robot: weight 2 against weight 0 on the same
/// queries, and smoothing with and without its cost check.
#[test]
fn cost_bench_measures_what_costs_buy_on_the_warehouse() {
    let output = twinstar(&["cost-bench", "--queries", "40", "--json"]);
    assert_eq!(code(&output), 0, "{}", stderr(&output));
    let reports = json(&output);
    let [warehouse] = reports.as_array().unwrap().as_slice() else {
        panic!("one map: {reports}")
    };
    assert_eq!(
        (warehouse["width"].as_u64(), warehouse["height"].as_u64()),
        (Some(320), Some(240))
    );
    let measured = warehouse["measured"].as_u64().unwrap();
    assert!(measured >= 10, "{warehouse}");
    let [flat, weighted] = warehouse["rows"].as_array().unwrap().as_slice() else {
        panic!("two weights: {warehouse}")
    };
    let get = |row: &serde_json::Value, key: &str| row[key].as_f64().unwrap();
    assert_eq!((get(flat, "weight"), get(weighted, "weight")), (0.0, 2.0));
    assert_eq!(get(flat, "length_increase"), 0.0);
    // Jump point search on the weights is the weighted one, beside A* on the same queries
    // (whose costs it matched, or the run fails); without weights there is no A* beside it.
    assert_eq!(
        (flat["engine"].as_str(), weighted["engine"].as_str()),
        (Some("jps+"), Some("jpsw"))
    );
    assert!(flat["astar_mean_us"].is_null() && get(weighted, "astar_mean_us") > 0.0);
    // Away from the walls, for a little more length and far less cost.
    assert!(get(weighted, "mean_clearance_ratio") > 1.1, "{weighted}");
    assert!(get(weighted, "mean_min_clearance_m") > get(flat, "mean_min_clearance_m"));
    let longer = get(weighted, "length_increase");
    assert!(longer > 0.0 && longer < 0.1, "{weighted}");
    assert!(get(weighted, "cost_integral_ratio") < 0.5, "{weighted}");
    // Smoothing held to the costs keeps most of what they bought; unchecked, it does not.
    let smoothing = &weighted["smoothing"];
    assert!(get(smoothing, "cost_ratio") < 1.5, "{smoothing}");
    assert!(get(smoothing, "cost_ratio_unchecked") > 2.0 * get(smoothing, "cost_ratio"));
    // Patches of 8 x 8 and 100 x 100 cells (at most the map's 240 rows) at both weights, each
    // size's first ones also built anew and found equal (or the run fails).
    let patches = warehouse["patches"].as_array().unwrap();
    let sizes: Vec<(f64, u64)> = (patches.iter())
        .map(|row| (get(row, "weight"), row["side"].as_u64().unwrap()))
        .collect();
    assert_eq!(sizes, [(0.0, 8), (0.0, 100), (2.0, 8), (2.0, 100)]);
    for row in patches {
        assert_eq!(row["patches"].as_u64(), Some(20), "{row}");
        assert!(
            get(row, "mean_us") > 0.0 && get(row, "max_us") >= get(row, "mean_us"),
            "{row}"
        );
        assert!(get(row, "rebuild_mean_us") > 0.0, "{row}");
    }
}

#[test]
fn cost_bench_refuses_an_inflation_inside_the_robot() {
    let output = twinstar(&["cost-bench", "--inflation-radius", "0.1"]);
    assert_eq!(code(&output), 2);
    assert!(
        stderr(&output).contains("smaller than the robot's radius 0.2 m"),
        "{}",
        stderr(&output)
    );
}

#[test]
fn a_converted_map_is_planned_on_at_its_new_scale() {
    let dir = tempfile::tempdir().unwrap();
    let yaml = dir.path().join("warehouse.yaml");
    let out = yaml.to_str().unwrap();
    let output = twinstar(&[
        "convert",
        "--upsample",
        "2",
        "--resolution",
        "0.1",
        "--out",
        out,
    ]);
    assert_eq!(code(&output), 0, "{}", stderr(&output));
    assert!(dir.path().join("warehouse.pgm").exists());
    // The embedded query, each cell now a 2 x 2 block: the same way, twice as many cells.
    let plan = |map: Option<&str>, start: &str, goal: &str| {
        let mut args = vec![
            "plan", "--mode", "inproc", "--json", "--start", start, "--goal", goal,
        ];
        if let Some(map) = map {
            args.extend(["--map", map]);
        }
        let output = twinstar(&args);
        assert_eq!(code(&output), 0, "{}", stderr(&output));
        json(&output)
    };
    let fine = plan(Some(out), "4,4", "120,76");
    let coarse = plan(None, "2,2", "60,38");
    assert_eq!(
        (fine["width"].as_u64(), fine["height"].as_u64()),
        (Some(128), Some(96))
    );
    assert_eq!(fine["frame"]["resolution"], 0.1);
    let (fine, coarse) = (
        fine["cost"].as_f64().unwrap(),
        coarse["cost"].as_f64().unwrap(),
    );
    // Twice the cells (each of them twice the size: 0.1 m against 0.05 m), to within the
    // ends' rounding.
    assert!(
        (fine - 2.0 * coarse).abs() < 2.0,
        "{fine} against {coarse} cells"
    );
}

/// Values cost-bench cannot measure with are refused (exit 2) before anything is allocated,
/// and a weight prints as a number a table can hold.
#[test]
fn cost_bench_refuses_what_it_cannot_measure_and_prints_weights_compactly() {
    for (args, says) in [
        (
            vec!["--queries", "1000000000"],
            "1000000000 is not in 1..=100000",
        ),
        (vec!["--queries", "0"], "0 is not in 1..=100000"),
        (
            vec!["--shortcut-tolerance", "nan"],
            "shortcut tolerance NaN is outside",
        ),
        (
            vec!["--robot-radius", "nan"],
            "robot radius NaN m is outside",
        ),
    ] {
        let output = twinstar(&[&["cost-bench"][..], &args].concat());
        assert_eq!(code(&output), 2, "{args:?}: {}", stderr(&output));
        assert!(stderr(&output).contains(says), "{}", stderr(&output));
    }
    let output = twinstar(&["cost-bench", "--weights", "0,1e-300", "--queries", "10"]);
    assert_eq!(code(&output), 0, "{}", stderr(&output));
    let text = common::stdout(&output);
    let row = text
        .lines()
        .find(|l| l.trim_start().starts_with("1e-300"))
        .unwrap_or_else(|| panic!("no row of weight 1e-300: {text}"));
    assert!(row.len() < 200, "{row}");
    assert!(!text.contains("NaN"), "{text}");
}

/// `convert` writes the image and its YAML or neither: an image without its YAML is no map.
#[test]
fn convert_leaves_nothing_when_it_cannot_write_the_yaml() {
    let dir = tempfile::tempdir().unwrap();
    let yaml = dir.path().join("map.yaml");
    std::fs::create_dir(&yaml).unwrap(); // a YAML path that cannot be written
    let output = twinstar(&["convert", "--out", yaml.to_str().unwrap()]);
    assert_eq!(code(&output), 1, "{}", stderr(&output));
    assert!(
        stderr(&output).contains("cannot write"),
        "{}",
        stderr(&output)
    );
    let left: Vec<_> = std::fs::read_dir(dir.path())
        .unwrap()
        .map(|e| e.unwrap().file_name())
        .collect();
    assert_eq!(
        left,
        [std::ffi::OsString::from("map.yaml")],
        "left behind: {left:?}"
    );
}
