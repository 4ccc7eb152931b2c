//! Map files as users hand them over: keys nav2 does not know, and files that are not files.

mod common;

use common::*;
use std::ffi::CString;
use std::os::unix::ffi::OsStrExt;
use std::path::Path;
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

fn mkfifo(path: &Path) {
    let name = CString::new(path.as_os_str().as_bytes()).unwrap();
    // SAFETY: a valid NUL-terminated path and a mode; no memory is shared.
    assert_eq!(unsafe { libc::mkfifo(name.as_ptr(), 0o600) }, 0);
}

/// `twinstar args`, which must end within a minute (a hang fails the test, and is killed).
fn ends(args: &[&str]) -> std::process::Output {
    let mut child = Command::new(env!("CARGO_BIN_EXE_twinstar"))
        .args(args)
        .stdin(Stdio::null())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let deadline = Instant::now() + Duration::from_secs(60);
    while child.try_wait().unwrap().is_none() {
        if Instant::now() > deadline {
            child.kill().unwrap();
            panic!("twinstar {args:?} did not end: it waits on the FIFO");
        }
        std::thread::sleep(Duration::from_millis(20));
    }
    child.wait_with_output().unwrap()
}

/// A FIFO as the map, or as a YAML map's image, is refused at once (exit 3), naming it.
#[test]
fn a_fifo_is_refused_as_a_map_not_waited_on() {
    let dir = tempfile::tempdir().unwrap();
    let fifo = dir.path().join("map.pgm");
    mkfifo(&fifo);
    let yaml = map_server_yaml(dir.path(), "map", "map.pgm", 0.05, "");
    let scen_fifo = dir.path().join("a.scen");
    mkfifo(&scen_fifo);
    let fifo_arg = fifo.to_str().unwrap();
    for args in [
        vec!["plan", "--map", fifo_arg, "--start", "0,0", "--goal", "1,1"],
        vec![
            "plan",
            "--map",
            yaml.to_str().unwrap(),
            "--start",
            "0,0",
            "--goal",
            "1,1",
        ],
        vec!["bench", "--scen", scen_fifo.to_str().unwrap()],
    ] {
        let out = ends(&args);
        assert_eq!(code(&out), 3, "{args:?}: {}", stderr(&out));
        assert!(
            stderr(&out).contains("a FIFO (named pipe), not a file"),
            "{}",
            stderr(&out)
        );
    }
}

/// A map YAML with keys map_server does not know plans as map_server reads it, with a
/// warning naming each key.
#[test]
fn unknown_yaml_keys_are_warned_of_and_the_map_is_read() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(dir.path().join("m.pgm"), b"P5\n3 1\n255\n\xff\xff\xff").unwrap();
    let yaml = map_server_yaml(dir.path(), "m", "m.pgm", 0.05, "saved_by: map_saver\n");
    let out = plan_on(yaml.to_str().unwrap(), "0,0", "2,0", &[]);
    assert_eq!(code(&out), 0, "{}", stderr(&out));
    assert!(
        stderr(&out).contains("twinstar: warning:")
            && stderr(&out).contains("ignored the key `saved_by`"),
        "{}",
        stderr(&out)
    );
}

/// A start in unknown space is refused as such (not as "a blocked cell"), in the metres the
/// user gave.
#[test]
fn an_end_in_unknown_space_is_said_to_be() {
    let dir = tempfile::tempdir().unwrap();
    // Three pixels: free, unknown (grey 128: occupancy 0.5), free.
    std::fs::write(dir.path().join("u.pgm"), b"P5\n3 1\n255\n\xff\x80\xff").unwrap();
    let yaml = map_server_yaml(dir.path(), "u", "u.pgm", 1.0, "");
    let out = twinstar(&[
        "plan",
        "--map",
        yaml.to_str().unwrap(),
        "--start-m",
        "1.5,0.5",
        "--goal",
        "2,0",
    ]);
    assert_eq!(code(&out), 4, "{}", stderr(&out));
    assert!(
        stderr(&out).contains("start (1.5, 0.5) m (cell (1, 0)) is in unknown space"),
        "{}",
        stderr(&out)
    );
}
