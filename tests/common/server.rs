//! A planning server for the tests: `twinstar serve --name NAME` started and stopped as a
//! user runs it, and its clients.

use super::Run;
use oracle::dijkstra;
use search::{Cell, Grid, MoveRules};
use std::process::{Command, Output, Stdio};
use std::time::{Duration, Instant};
use twinstar_client::{Client, MapPatch};

/// A running server, stopped (and checked for leftovers) when the test ends it.
pub struct Server {
    pub run: Run,
    pub name: String,
}

impl Server {
    /// Starts `twinstar serve --name NAME args` and waits until its status is out.
    pub fn start(tag: &str, args: &[&str]) -> Self {
        let name = format!("t{}-{tag}", std::process::id());
        let run = Run::start(&[&["serve", "--name", name.as_str()], args].concat());
        let mut client = Client::new(&name)
            .unwrap()
            .with_timeout(Duration::from_millis(200));
        let deadline = Instant::now() + Duration::from_secs(60);
        loop {
            match client.status() {
                Ok(status) if status.pid == run.pid() => break,
                _ if Instant::now() < deadline => std::thread::sleep(Duration::from_millis(20)),
                other => panic!("server {name} did not come up: {other:?}"),
            }
        }
        Self { run, name }
    }

    pub fn client(&self) -> Client {
        Client::new(&self.name)
            .unwrap()
            .with_timeout(Duration::from_secs(60))
    }

    /// Stops the server as Ctrl-C does and checks it left no worker and no group file, and
    /// that it says it was interrupted (exit 130).
    pub fn stop(self) -> Output {
        self.run.signal(libc::SIGINT);
        let output = self.run.finish();
        assert_eq!(output.status.code(), Some(130), "{output:?}");
        output
    }
}

/// `twinstar client args` as a process of its own.
pub fn client_process(args: &[&str]) -> Command {
    let mut command = Command::new(env!("CARGO_BIN_EXE_twinstar"));
    command
        .arg("client")
        .args(args)
        .stdin(Stdio::null())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped());
    command
}

/// `twinstar client bench` against `server` with the first `queries` scenarios of `scen`
/// (each answer checked against the published optimum), JSON out, a minute's patience.
pub fn bench_process(server: &Server, scen: &std::path::Path, queries: usize) -> Command {
    let queries = queries.to_string();
    let scen = scen.to_str().expect("a UTF-8 path");
    client_process(&[
        "bench",
        "--name",
        &server.name,
        "--scen",
        scen,
        "--queries",
        &queries,
        "--json",
        "--timeout-ms",
        "60000",
    ])
}

/// The optimal cost from `start` to `goal` on `grid` (infinite when unreachable).
pub fn optimum(grid: &Grid, start: Cell, goal: Cell) -> f64 {
    let distances = dijkstra(grid, MoveRules::default(), start);
    distances[(goal.y * grid.width() + goal.x) as usize]
}

/// A patch of the embedded map as version `version`: the wall two cells wide across it at
/// column 30 (its cells are the caller's).
pub fn wall(version: u64) -> MapPatch {
    MapPatch {
        version,
        publisher: 0,
        x: 30,
        y: 0,
        width: 2,
        height: 48,
        ..MapPatch::default()
    }
}
