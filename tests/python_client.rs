//! The Python client's own tests (`python/tests`, pytest) against this build's executable:
//! the payload layouts against the Rust side's table, and plans through a real server.
//!
//! The interpreter is `TWINSTAR_PYTHON` (`.ci/run` makes a virtual environment with the
//! package installed), or one this test makes once under `target/python-venv` with the
//! package's dependencies from the Python registry.

use std::path::{Path, PathBuf};
use std::process::Command;

fn repository() -> &'static Path {
    Path::new(env!("CARGO_MANIFEST_DIR"))
}

/// The Python to test with, or why there is none.
fn python() -> Result<PathBuf, String> {
    if let Some(python) = std::env::var_os("TWINSTAR_PYTHON") {
        return Ok(PathBuf::from(python));
    }
    let venv = repository().join("target/python-venv");
    let python = venv.join("bin/python");
    if python.exists() {
        return Ok(python);
    }
    let run = |command: &mut Command| -> Result<(), String> {
        let output = command.output().map_err(|e| format!("{command:?}: {e}"))?;
        if output.status.success() {
            Ok(())
        } else {
            Err(format!(
                "{command:?}: {}",
                String::from_utf8_lossy(&output.stderr)
            ))
        }
    };
    run(Command::new("python3").args(["-m", "venv"]).arg(&venv))?;
    let installed = run(Command::new(&python).args([
        "-m",
        "pip",
        "install",
        "--quiet",
        "iceoryx2==0.10.0",
        "pytest",
    ]));
    if let Err(e) = installed {
        let _ = std::fs::remove_dir_all(&venv);
        return Err(e);
    }
    Ok(python)
}

#[test]
fn python_client_tests_pass() {
    let python = match python() {
        Ok(python) => python,
        Err(why) => {
            let ci = std::env::var_os("CI").is_some_and(|v| !v.is_empty() && v != "false");
            assert!(!ci, "no Python to test the Python client with: {why}");
            eprintln!("SKIPPED: no Python to test the Python client with: {why}");
            return;
        }
    };
    let output = Command::new(&python)
        .args([
            "-m",
            "pytest",
            "-q",
            "-p",
            "no:cacheprovider",
            "python/tests",
        ])
        .current_dir(repository())
        // The package's source, ahead of any installed copy.
        .env("PYTHONPATH", repository().join("python"))
        .env("TWINSTAR_BIN", env!("CARGO_BIN_EXE_twinstar"))
        .output()
        .unwrap();
    let text = String::from_utf8_lossy(&output.stdout);
    eprintln!("{text}");
    assert!(
        output.status.success(),
        "{text}\n{}",
        String::from_utf8_lossy(&output.stderr)
    );
    assert!(text.contains(" passed"), "{text}");
}
