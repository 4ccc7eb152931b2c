//! The Python client's own tests (`python/tests`, pytest) against this build's executable:
//! plans through a real server, refusals, threads, servers that die or stop.
//!
//! The interpreter is `TWINSTAR_PYTHON` (`.ci/run` makes a virtual environment with the
//! package built and installed), or one this test makes under `target/python-venv`, where
//! it installs the package from `python/` on every run (maturin builds the Rust module;
//! cargo rebuilds only what changed), so that the tests run the code as it is.

mod common;

use std::path::Path;
use std::process::Command;

fn repository() -> &'static Path {
    Path::new(env!("CARGO_MANIFEST_DIR"))
}

#[test]
fn python_client_tests_pass() {
    let package = format!("{}[test]", repository().join("python").display());
    let Some(python) = common::python::python(
        "TWINSTAR_PYTHON",
        "python-venv",
        &[package.into()],
        "to test the Python client with",
    ) else {
        return;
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
