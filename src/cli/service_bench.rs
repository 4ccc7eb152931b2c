//! `twinstar service-bench`: what the service costs a query, measured in one run against
//! `serve` on stdin and against the in-process call, and its throughput with 1 to 8 client
//! processes.

use super::client_bench::Latency;
use super::patch_latency::{self, PatchLatency};
use super::{Queries, SearchArgs};
use crate::exit::Exit;
use anyhow::Context;
use bench::select;
use clap::Args;
use maps::movingai::{ScenarioFile, read_scenarios};
use search::{Cell, Grid};
use std::io::{BufRead, BufReader, Write};
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};
use twinstar_client::{Client, Query};

#[derive(Debug, Args)]
pub struct ServiceBenchArgs {
    /// Moving AI `.scen` file: its map is served, its queries are the typical ones.
    #[arg(long)]
    scen: PathBuf,
    /// Typical queries per way of asking, spread over the file.
    #[arg(long, default_value_t = 2000)]
    queries: usize,
    /// Times the trivial query (a start and its neighbour) is asked per way.
    #[arg(long, default_value_t = 5000)]
    trivial: usize,
    /// Queries each client process asks in the throughput runs.
    #[arg(long, default_value_t = 2000)]
    per_client: usize,
    /// A Python with the package `twinstar_client` installed: its calls are timed too,
    /// against the Rust client's.
    #[arg(long, env = "TWINSTAR_PYTHON")]
    python: Option<PathBuf>,
    /// Patches of each size (8 x 8 and 100 x 100 cells) whose acknowledgement is timed, on
    /// servers of the map with and without costs (at weight 2), in a group and in process
    /// (0 to 10,000; 0 times none).
    #[arg(long, value_name = "N", default_value_t = 100,
          value_parser = clap::value_parser!(u32).range(0..=10_000))]
    patches: u32,
    /// Print the report as JSON.
    #[arg(long)]
    json: bool,
}

/// The servers patches are timed on: their options besides the name and the map.
const PATCHED_SERVERS: [&[&str]; 4] = [
    &[],
    &["--cost-weight", "2"],
    &["--mode", "inproc"],
    &["--mode", "inproc", "--cost-weight", "2"],
];

/// Latency of one way of asking.
#[derive(Debug, serde::Serialize)]
struct Way {
    trivial_us: Latency,
    typical_us: Latency,
}

#[derive(Debug, serde::Serialize)]
struct Report {
    scen: PathBuf,
    /// The planner in this process, one search.
    in_process: Way,
    /// The process group, called in this process.
    group_in_process: Way,
    /// A `twinstar serve` process, one line on its stdin, one line back.
    stdin_serve: Way,
    /// A `twinstar serve --name` process, through the Rust client.
    service: Way,
    /// The same through the Python package (with --python).
    python: Option<Way>,
    /// The Python call's p50 over the Rust client's, microseconds.
    python_added_p50_us: Option<Added>,
    /// The service's p50 over the group called in process, microseconds.
    service_added_p50_us: Added,
    /// Queries a second with 1, 2, 4 and 8 client processes at once.
    throughput: Vec<(usize, f64)>,
    /// How long patches take to be acknowledged.
    patches: Vec<PatchLatency>,
}

#[derive(Debug, serde::Serialize)]
struct Added {
    trivial: f64,
    typical: f64,
}

impl Added {
    /// How much more `way` takes than `base` at p50.
    fn over(way: &Way, base: &Way) -> Self {
        Self {
            trivial: way.trivial_us.p50 - base.trivial_us.p50,
            typical: way.typical_us.p50 - base.typical_us.p50,
        }
    }
}

/// The queries of a run: the trivial one asked `trivial` times, then the typical ones.
struct Workload {
    trivial: (Cell, Cell),
    trivial_count: usize,
    typical: Vec<(Cell, Cell)>,
}

impl Workload {
    /// Latency of each query through `ask`, the trivial ones and the typical ones apart.
    fn time(&self, mut ask: impl FnMut(Cell, Cell) -> anyhow::Result<()>) -> anyhow::Result<Way> {
        let mut timed = |pairs: &mut dyn Iterator<Item = (Cell, Cell)>| -> anyhow::Result<Latency> {
            let mut times = Vec::new();
            for (start, goal) in pairs {
                let asked = Instant::now();
                ask(start, goal)?;
                times.push(asked.elapsed().as_secs_f64() * 1e6);
            }
            Ok(Latency::of(times))
        };
        Ok(Way {
            trivial_us: timed(&mut std::iter::repeat_n(self.trivial, self.trivial_count))?,
            typical_us: timed(&mut self.typical.iter().copied())?,
        })
    }
}

impl Workload {
    /// The trivial query at the first scenario's start, and the scenarios of `file`.
    fn of(file: &ScenarioFile, grid: &Grid, args: &ServiceBenchArgs) -> anyhow::Result<Self> {
        let typical: Vec<_> = (select(file, Some(args.queries)).into_iter())
            .map(|s| (s.start, s.goal))
            .collect();
        let trivial = trivial_query(grid, typical[0].0)
            .context("the first scenario's start has no free neighbour")?;
        Ok(Workload {
            trivial,
            trivial_count: args.trivial,
            typical,
        })
    }
}

/// `serve`'s search options, all at their defaults: every way of asking plans the same way.
#[derive(Debug, clap::Parser)]
struct Defaults {
    #[command(flatten)]
    search: SearchArgs,
}

pub fn run(args: ServiceBenchArgs) -> anyhow::Result<Exit> {
    let search = <Defaults as clap::Parser>::parse_from(["serve"]).search;
    let file = read_scenarios(&args.scen)?;
    let Some(map) = file.map_path() else {
        anyhow::bail!("{} has no scenarios", args.scen.display());
    };
    let grid = maps::movingai::read_map(&map)?;
    let work = Workload::of(&file, &grid, &args)?;
    let settings = search.settings(Queries::Many)?;
    let request = |start, goal| settings.request(start, goal);
    let in_process = {
        let mut planner =
            planner::InProcessPlanner::prepared(grid.clone(), search.rules(), settings.engine);
        work.time(|s, g| Ok(planner::Planner::plan(&mut planner, request(s, g)).map(drop)?))?
    };
    let group_in_process = {
        let mut planner = search.planner(grid.clone(), Queries::Many)?;
        work.time(|s, g| Ok(planner.plan(request(s, g)).map(drop)?))?
    };
    let me = std::env::current_exe().context("cannot find the twinstar executable")?;
    let stdin_serve = {
        let mut serve = StdinServe::start(&me, &map)?;
        let way = work.time(|s, g| serve.ask(s, g))?;
        serve.stop()?;
        way
    };
    let (service, python, throughput) = through_the_service(&me, &map, &work, &args)?;
    let mut patches = Vec::new();
    for options in PATCHED_SERVERS.iter().filter(|_| args.patches > 0) {
        let name = format!("patch-bench-{}", std::process::id());
        let mut server = start_server(&me, &name, &map, options)?;
        let timed = patch_latency::measure(&name, &grid, &options.join(" "), args.patches as usize);
        stop(&mut server)?;
        patches.extend(timed?);
    }
    let report = Report {
        patches,
        scen: args.scen.clone(),
        service_added_p50_us: Added::over(&service, &group_in_process),
        python_added_p50_us: python.as_ref().map(|python| Added::over(python, &service)),
        python,
        in_process,
        group_in_process,
        stdin_serve,
        service,
        throughput,
    };
    if args.json {
        println!("{}", serde_json::to_string_pretty(&report)?);
    } else {
        print_report(&report);
    }
    Ok(Exit::Success)
}

/// What went through the service: the Rust client's latency, Python's (with `--python`),
/// and queries a second with 1, 2, 4 and 8 client processes.
type Served = (Way, Option<Way>, Vec<(usize, f64)>);

/// The workload through a server of this executable on `map`, from the Rust client and
/// (with `--python`) from Python; then the throughput with 1 to 8 client processes.
fn through_the_service(
    me: &Path,
    map: &Path,
    work: &Workload,
    args: &ServiceBenchArgs,
) -> anyhow::Result<Served> {
    let name = format!("service-bench-{}", std::process::id());
    let mut server = start_server(me, &name, map, &[])?;
    let result = (|| -> anyhow::Result<Served> {
        let mut client = Client::new(&name)?.with_timeout(Duration::from_secs(60));
        let service = work.time(|s, g| {
            client.plan(Query::cells([s.x, s.y], [g.x, g.y]))?;
            Ok(())
        })?;
        drop(client);
        let python = match &args.python {
            Some(python) => Some(work.time_in_python(python, &name)?),
            None => None,
        };
        let throughput = [1, 2, 4, 8]
            .into_iter()
            .map(|k| Ok((k, throughput(me, &name, &args.scen, k, args.per_client)?)))
            .collect::<anyhow::Result<_>>()?;
        Ok((service, python, throughput))
    })();
    stop(&mut server)?;
    result
}

impl Workload {
    /// Latency of each query from `python`'s `twinstar_client` to the server `name`.
    fn time_in_python(&self, python: &Path, name: &str) -> anyhow::Result<Way> {
        let as_list = |pairs: &mut dyn Iterator<Item = (Cell, Cell)>| -> Vec<[u32; 4]> {
            pairs.map(|(s, g)| [s.x, s.y, g.x, g.y]).collect()
        };
        let queries = serde_json::json!({
            "trivial": as_list(&mut std::iter::repeat_n(self.trivial, self.trivial_count)),
            "typical": as_list(&mut self.typical.iter().copied()),
        });
        let file =
            std::env::temp_dir().join(format!("twinstar-latency-{}.json", std::process::id()));
        std::fs::write(&file, queries.to_string())
            .with_context(|| format!("cannot write {}", file.display()))?;
        let output = Command::new(python)
            .args(["-m", "twinstar_client.latency", name])
            .arg(&file)
            .stdin(Stdio::null())
            .output()
            .with_context(|| format!("cannot run {}", python.display()));
        let _ = std::fs::remove_file(&file);
        let output = output?;
        anyhow::ensure!(
            output.status.success(),
            "{} -m twinstar_client.latency failed: {}",
            python.display(),
            String::from_utf8_lossy(&output.stderr)
        );
        let mut timed: std::collections::HashMap<String, Vec<f64>> =
            serde_json::from_slice(&output.stdout).context("the Python latencies")?;
        let mut take = |kind: &str| Latency::of(timed.remove(kind).unwrap_or_default());
        Ok(Way {
            trivial_us: take("trivial"),
            typical_us: take("typical"),
        })
    }
}

fn print_report(r: &Report) {
    println!("{}: latency in microseconds (p50 / p99)", r.scen.display());
    println!("{:<22} {:>20} {:>20}", "", "trivial", "typical");
    let ways = [
        ("in process (1 search)", Some(&r.in_process)),
        ("group, in process", Some(&r.group_in_process)),
        ("serve on stdin", Some(&r.stdin_serve)),
        ("service (Rust client)", Some(&r.service)),
        ("service (Python)", r.python.as_ref()),
    ];
    for (name, way) in ways.into_iter().filter_map(|(n, w)| Some((n, w?))) {
        let cell = |l: &Latency| format!("{:.1} / {:.1}", l.p50, l.p99);
        println!(
            "{name:<22} {:>20} {:>20}",
            cell(&way.trivial_us),
            cell(&way.typical_us)
        );
    }
    println!(
        "the service adds {:.1} us (trivial) and {:.1} us (typical) at p50 to the group in process",
        r.service_added_p50_us.trivial, r.service_added_p50_us.typical
    );
    if let Some(added) = &r.python_added_p50_us {
        println!(
            "a Python call adds {:.1} us (trivial) and {:.1} us (typical) at p50 to the Rust client's",
            added.trivial, added.typical
        );
    }
    for (clients, qps) in &r.throughput {
        println!("throughput with {clients} client process(es): {qps:.0} queries/s");
    }
    for row in &r.patches {
        let options = if row.server.is_empty() {
            "(defaults)"
        } else {
            &row.server
        };
        println!(
            "patches of {0} x {0} cells, serve {options}: acknowledged in {1:.0} us mean, {2:.0} us p50, {3:.0} us p99 ({4} patches)",
            row.side, row.ack_us.mean, row.ack_us.p50, row.ack_us.p99, row.patches
        );
    }
}

/// A start and a free neighbour of it.
fn trivial_query(grid: &Grid, start: Cell) -> Option<(Cell, Cell)> {
    let neighbours = [(1, 0), (0, 1), (-1, 0), (0, -1)];
    neighbours.into_iter().find_map(|(dx, dy)| {
        let x = start.x.checked_add_signed(dx)?;
        let y = start.y.checked_add_signed(dy)?;
        let goal = Cell::new(x, y);
        (grid.contains(goal) && grid.is_passable(goal)).then_some((start, goal))
    })
}

/// `twinstar serve` asked line by line.
struct StdinServe {
    child: Child,
    output: BufReader<std::process::ChildStdout>,
}

impl StdinServe {
    fn start(me: &Path, map: &Path) -> anyhow::Result<Self> {
        let mut child = Command::new(me)
            .arg("serve")
            .arg("--map")
            .arg(map)
            .stdin(Stdio::piped())
            .stdout(Stdio::piped())
            .spawn()
            .context("start twinstar serve")?;
        let output = BufReader::new(child.stdout.take().expect("piped"));
        Ok(Self { child, output })
    }

    fn ask(&mut self, start: Cell, goal: Cell) -> anyhow::Result<()> {
        let input = self.child.stdin.as_mut().expect("piped");
        writeln!(input, "{} {} {} {}", start.x, start.y, goal.x, goal.y)?;
        input.flush()?;
        let mut line = String::new();
        if self.output.read_line(&mut line)? == 0 {
            anyhow::bail!("twinstar serve ended before it answered");
        }
        Ok(())
    }

    fn stop(mut self) -> anyhow::Result<()> {
        drop(self.child.stdin.take());
        let status = self.child.wait()?;
        anyhow::ensure!(status.success(), "twinstar serve failed: {status}");
        Ok(())
    }
}

fn start_server(me: &Path, name: &str, map: &Path, options: &[&str]) -> anyhow::Result<Child> {
    let mut server = Command::new(me)
        .args(["serve", "--name", name, "--map"])
        .arg(map)
        .args(options)
        .stdin(Stdio::null())
        .spawn()
        .context("start twinstar serve --name")?;
    let mut client = Client::new(name)?.with_timeout(Duration::from_millis(200));
    let deadline = Instant::now() + Duration::from_secs(120);
    loop {
        match client.status() {
            Ok(status) if status.pid == server.id() => return Ok(server),
            _ if Instant::now() < deadline && server.try_wait()?.is_none() => {
                std::thread::sleep(Duration::from_millis(20))
            }
            other => {
                let _ = server.kill();
                anyhow::bail!("the server did not come up: {other:?}");
            }
        }
    }
}

/// Stops the server as Ctrl-C does; it says it was interrupted (130).
fn stop(server: &mut Child) -> anyhow::Result<()> {
    // SAFETY: kill has no memory preconditions; the pid is our own child, not yet reaped.
    unsafe {
        libc::kill(server.id() as i32, libc::SIGINT);
    }
    let status = server.wait()?;
    anyhow::ensure!(
        status.code() == Some(crate::exit::Exit::Interrupted as i32),
        "the server failed: {status}"
    );
    Ok(())
}

/// Queries a second of `clients` `twinstar client bench` processes at once, `queries` each.
fn throughput(
    me: &Path,
    name: &str,
    scen: &Path,
    clients: usize,
    queries: usize,
) -> anyhow::Result<f64> {
    let started = Instant::now();
    let children = (0..clients)
        .map(|_| {
            Command::new(me)
                .args(["client", "bench", "--name", name, "--json", "--queries"])
                .arg(queries.to_string())
                .arg("--scen")
                .arg(scen)
                .stdout(Stdio::piped())
                .spawn()
                .context("start twinstar client bench")
        })
        .collect::<anyhow::Result<Vec<_>>>()?;
    for child in children {
        let output = child.wait_with_output()?;
        anyhow::ensure!(
            output.status.success(),
            "a client failed: {}",
            output.status
        );
    }
    Ok((clients * queries) as f64 / started.elapsed().as_secs_f64())
}
