//! The Python client's own tests (`python/tests`, pytest) against this build's executable:
//! plans through a real server, refusals, threads, servers that die or stop.
//!
//! The interpreter is `TWINSTAR_PYTHON` (`.ci/run` makes a virtual environment with the
//! package built and installed), or one this test makes under `target/python-venv`, where
//! it installs the package from `python/` on every run (maturin builds the Rust module;
//! cargo rebuilds only what changed), so that the tests run the code as it is.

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
    if !python.exists() {
        run(Command::new("python3").args(["-m", "venv"]).arg(&venv))?;
    }
    run(Command::new(&python)
        .args(["-m", "pip", "install", "--quiet"])
        .arg(format!("{}[test]", repository().join("python").display())))?;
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
            repository()
                .join("python/tests")
                .to_str()
                .expect("a UTF-8 path"),
        ])
        // Not from the repository's folder: `python/twinstar_client` there has no built
        // module, and the installed package must be the one imported.
        .current_dir(repository().join("target"))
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
