//! Real Moving AI benchmark maps (../shared/data/movingai beside the repository, or the folder
//! named by TWINSTAR_MOVINGAI): a sample of every scenario file must match the published
//! optimal lengths. The full files run in release mode from `.ci/run`.

mod common;

use common::{code, data_dir, json, movingai_to_ros, stderr, twinstar};
use std::path::PathBuf;
use std::process::Command;

#[test]
fn sampled_scenarios_match_published_optima() {
    let Some(dir) = data_dir() else {
        eprintln!(
            "SKIPPED: no Moving AI data (set TWINSTAR_MOVINGAI or place it in ../shared/data/movingai)"
        );
        return;
    };
    let mut files: Vec<PathBuf> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "scen"))
        .collect();
    files.sort();
    assert!(!files.is_empty(), "no .scen files in {}", dir.display());
    for scen in files {
        let out = Command::new(env!("CARGO_BIN_EXE_twinstar"))
            .args([
                "bench",
                "--scen",
                scen.to_str().unwrap(),
                "--limit",
                "20",
                "--json",
            ])
            .output()
            .unwrap();
        let text = String::from_utf8_lossy(&out.stdout);
        assert!(
            out.status.success(),
            "{}: {text}{}",
            scen.display(),
            String::from_utf8_lossy(&out.stderr)
        );
        let v: serde_json::Value = serde_json::from_str(&text).unwrap();
        assert_eq!(v["scenarios"], 20, "{}", scen.display());
        assert_eq!(v["mismatched"], 0, "{}: {text}", scen.display());
        let matched =
            v["matched"].as_u64().unwrap() + v["shorter_than_published"].as_u64().unwrap();
        assert_eq!(matched, 20, "{}", scen.display());
        eprintln!(
            "{}: 20 of 20 match",
            scen.file_name().unwrap().to_string_lossy()
        );
    }
}

/// A street map converted to a map_server pair (by the test): the same optimal costs, in
/// cells through `bench`, and in metres (cost times the resolution) through `plan` with
/// metric start and goal.
#[test]
fn a_movingai_map_as_a_ros_map_gives_the_same_optima_in_metres() {
    let Some(dir) = data_dir() else {
        eprintln!(
            "SKIPPED: no Moving AI data (set TWINSTAR_MOVINGAI or place it in ../shared/data/movingai)"
        );
        return;
    };
    let tmp = tempfile::tempdir().unwrap();
    let text = std::fs::read_to_string(dir.join("Berlin_1_256.map")).unwrap();
    let (resolution, origin) = (0.25, [3.0, -2.0, 0.0]);
    let yaml = movingai_to_ros(&text, tmp.path(), "berlin", resolution, origin);
    let scen = dir.join("Berlin_1_256.map.scen");
    let out = twinstar(&[
        "bench",
        "--scen",
        scen.to_str().unwrap(),
        "--map",
        yaml.to_str().unwrap(),
        "--limit",
        "200",
        "--json",
    ]);
    assert_eq!(code(&out), 0, "{}", stderr(&out));
    let v = json(&out);
    assert_eq!(v["scenarios"], 200);
    assert_eq!(v["mismatched"], 0, "{v}");
    // Metric queries: the centre of each cell in the map frame (image row 0 on top).
    let rows: Vec<Vec<String>> = std::fs::read_to_string(&scen)
        .unwrap()
        .lines()
        .skip(1)
        .map(|l| l.split_whitespace().map(str::to_string).collect())
        .filter(|r: &Vec<String>| r.len() == 9)
        .collect();
    let height = 256.0;
    let metres = |x: &str, y: &str| {
        let (x, y): (f64, f64) = (x.parse().unwrap(), y.parse().unwrap());
        format!(
            "{},{}",
            origin[0] + (x + 0.5) * resolution,
            origin[1] + (height - y - 0.5) * resolution
        )
    };
    for row in rows.iter().step_by(rows.len() / 12) {
        let out = twinstar(&[
            "plan",
            "--map",
            yaml.to_str().unwrap(),
            "--start-m",
            &metres(&row[4], &row[5]),
            "--goal-m",
            &metres(&row[6], &row[7]),
            "--json",
        ]);
        assert_eq!(code(&out), 0, "{row:?}: {}", stderr(&out));
        let v = json(&out);
        assert_eq!(
            v["start"],
            serde_json::json!([
                row[4].parse::<u32>().unwrap(),
                row[5].parse::<u32>().unwrap()
            ])
        );
        let published: f64 = row[8].parse().unwrap();
        let cost_m = v["cost_m"].as_f64().unwrap();
        assert!(
            (cost_m - published * resolution).abs() < 1e-4,
            "{row:?}: {cost_m} m"
        );
    }
}
