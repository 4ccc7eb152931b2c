//! Real Moving AI benchmark maps (../shared/data/movingai beside the repository, or the folder
//! named by TWINSTAR_MOVINGAI): a sample of every scenario file must match the published
//! optimal lengths. The full files run in release mode from `.ci/run`.

use std::path::PathBuf;
use std::process::Command;

fn data_dir() -> Option<PathBuf> {
    let dir = std::env::var_os("TWINSTAR_MOVINGAI")
        .map(PathBuf::from)
        .unwrap_or_else(|| {
            PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../shared/data/movingai")
        });
    dir.is_dir().then_some(dir)
}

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
