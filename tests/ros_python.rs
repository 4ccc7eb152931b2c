//! ROS 2 from code that is not ours: `tests/ros/peer.py` (zenoh's own Python API and rosbags'
//! CDR) publishes a map as map_server does, asks `twinstar ros` for a path through the
//! action's services and reads `/plan`, checking our bytes and the path by code of its own;
//! and rosbags still writes ros-msgs' committed golden bytes. The Python is
//! `TWINSTAR_ROS_PYTHON` (`.ci/run` installs `tests/ros/requirements.txt` in its virtual
//! environment), or one this file makes under `target/ros-venv`; under CI a missing one fails.

mod common;

use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

fn repository() -> &'static Path {
    Path::new(env!("CARGO_MANIFEST_DIR"))
}

/// A Python with the peer's packages, or `None` (the test is skipped) outside CI.
fn python() -> Option<PathBuf> {
    let requirements = repository().join("tests/ros/requirements.txt");
    let install = ["-r".into(), requirements.into_os_string()];
    common::python::python(
        "TWINSTAR_ROS_PYTHON",
        "ros-venv",
        &install,
        "with zenoh and rosbags",
    )
}

#[test]
fn a_python_rmw_zenoh_peer_gets_an_optimal_path_and_reads_it_on_plan() {
    let Some(python) = python() else { return };
    let port = common::ros::free_port();
    let dir = tempfile::tempdir().unwrap();
    let node = common::ros::Ros::start_node(dir.path(), port, "{}\n", &[]);
    let mut peer = Command::new(&python)
        .arg(repository().join("tests/ros/peer.py"))
        .arg(port.to_string())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("the peer runs");
    // The peer gives up on the node after 30 s; past a minute it is stuck.
    let deadline = Instant::now() + Duration::from_secs(60);
    while peer.try_wait().expect("the peer's state").is_none() {
        if Instant::now() > deadline {
            let _ = peer.kill();
        }
        std::thread::sleep(Duration::from_millis(50));
    }
    let output = peer.wait_with_output().expect("the peer's output");
    let said = String::from_utf8_lossy(&output.stdout);
    assert!(
        output.status.success(),
        "{said}\n{}",
        String::from_utf8_lossy(&output.stderr)
    );
    let report: serde_json::Value = serde_json::from_str(said.trim()).expect("the peer's report");
    let (cost, optimum) = (
        report["cost"].as_f64().unwrap(),
        report["optimum"].as_f64().unwrap(),
    );
    assert!((cost - optimum).abs() < 1e-9, "{report}");
    node.signal(libc::SIGTERM);
    assert_eq!(common::code(&node.finish()), 130);
}

#[test]
fn the_golden_bytes_of_ros_msgs_are_rosbags_own() {
    let Some(python) = python() else { return };
    let golden = repository().join("ros-msgs/golden");
    let out = tempfile::tempdir().expect("a temporary folder");
    let status = Command::new(&python)
        .arg(golden.join("write.py"))
        .arg(out.path())
        .status()
        .expect("runs write.py");
    assert!(status.success(), "write.py failed");
    let mut names: Vec<_> = std::fs::read_dir(&golden)
        .expect("golden folder")
        .filter_map(|entry| entry.ok()?.file_name().into_string().ok())
        .filter(|name| name.ends_with(".cdr"))
        .collect();
    names.sort();
    for name in &names {
        let committed = std::fs::read(golden.join(name)).expect("committed copy");
        let written = std::fs::read(out.path().join(name)).ok();
        assert_eq!(written.as_ref(), Some(&committed), "{name}");
    }
    let count = std::fs::read_dir(out.path()).expect("written").count();
    assert_eq!(
        count,
        names.len(),
        "write.py writes every committed file, no other"
    );
}
