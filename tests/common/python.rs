//! Pythons for the tests that run Python code: the one an environment variable names
//! (`.ci/run` makes it), or a virtual environment this makes under `target/` with what the
//! test needs installed (on every run, so that it is the code as it is). Under CI a missing
//! one fails the test; elsewhere the test is skipped.

use std::ffi::OsString;
use std::path::{Path, PathBuf};
use std::process::Command;

/// The Python `env` names, or the one of `target/<venv>` with pip's `install` arguments
/// installed; `None` (said as SKIPPED) outside CI when there is none: `what` says what for.
pub fn python(env: &str, venv: &str, install: &[OsString], what: &str) -> Option<PathBuf> {
    match made(env, venv, install) {
        Ok(python) => Some(python),
        Err(why) => {
            assert!(!super::under_ci(), "no Python {what}: {why}");
            eprintln!("SKIPPED: no Python {what}: {why}");
            None
        }
    }
}

fn made(env: &str, venv: &str, install: &[OsString]) -> Result<PathBuf, String> {
    if let Some(python) = std::env::var_os(env) {
        return Ok(PathBuf::from(python));
    }
    let venv = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("target")
        .join(venv);
    let python = venv.join("bin/python");
    let run = |command: &mut Command| -> Result<(), String> {
        let output = command.output().map_err(|e| format!("{command:?}: {e}"))?;
        match output.status.success() {
            true => Ok(()),
            false => Err(format!(
                "{command:?}: {}",
                String::from_utf8_lossy(&output.stderr)
            )),
        }
    };
    if !python.exists() {
        run(Command::new("python3").args(["-m", "venv"]).arg(&venv))?;
    }
    run(Command::new(&python)
        .args(["-m", "pip", "install", "--quiet"])
        .args(install))?;
    Ok(python)
}
