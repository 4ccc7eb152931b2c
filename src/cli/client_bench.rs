//! `twinstar client bench`: a scenario file's queries through a running server, each answer
//! checked against the published optimum, with the latency as this client sees it.

use super::client::Server;
use crate::exit::Exit;
use bench::{Optima, Verdict, judge, percentile, select};
use clap::Args;
use maps::movingai::{Scenario, ScenarioFile, read_scenarios};
use search::{Cell, Grid, MoveRules, Path};
use std::path::PathBuf;
use std::time::Instant;
use twinstar_client::{Answer, Query, Status};

#[derive(Debug, Args)]
pub struct BenchArgs {
    #[command(flatten)]
    server: Server,
    /// Moving AI `.scen` file of the server's map (the map is read from beside it to check
    /// every path).
    #[arg(long)]
    scen: PathBuf,
    /// Ask this many queries (1 to 1,000,000), taking the file's scenarios in turn (spread
    /// over the file when fewer); all of them once without it.
    #[arg(long, value_parser = clap::value_parser!(u32).range(1..=MAX_QUERIES))]
    queries: Option<u32>,
    /// Print the report as JSON.
    #[arg(long)]
    json: bool,
}

/// Most queries one run asks: each keeps its two latencies for the percentiles.
const MAX_QUERIES: i64 = 1_000_000;

/// What a run through the service measured.
#[derive(Debug, serde::Serialize)]
struct Report {
    scen: PathBuf,
    queries: usize,
    matched: usize,
    mismatches: usize,
    /// Round trips as this client saw them, microseconds.
    latency_us: Latency,
    /// The server's own time per query (from taking the request to sending the answer).
    server_us: Latency,
    queries_per_second: f64,
}

#[derive(Debug, serde::Serialize)]
pub(super) struct Latency {
    pub p50: f64,
    pub p90: f64,
    pub p99: f64,
    pub mean: f64,
}

impl Latency {
    pub fn of(mut values: Vec<f64>) -> Self {
        values.sort_by(f64::total_cmp);
        let mean = values.iter().sum::<f64>() / values.len().max(1) as f64;
        Self {
            p50: percentile(&values, 0.5),
            p90: percentile(&values, 0.9),
            p99: percentile(&values, 0.99),
            mean,
        }
    }
}

pub fn run(args: BenchArgs) -> anyhow::Result<Exit> {
    let file = read_scenarios(&args.scen)?;
    let Some(map_path) = file.map_path() else {
        anyhow::bail!("{} has no scenarios", args.scen.display());
    };
    let grid = maps::movingai::read_map(&map_path)?;
    let mut client = args.server.client()?;
    let status = client.status()?;
    if (status.width, status.height) != (grid.width(), grid.height()) {
        anyhow::bail!(
            "the server `{}` plans on a {}x{} map, and {} is a {}x{} map's: start it with \
             `twinstar serve --name {} --map {}`",
            client.name(),
            status.width,
            status.height,
            args.scen.display(),
            grid.width(),
            grid.height(),
            client.name(),
            map_path.display()
        );
    }
    let all = select(&file, None);
    let scenarios = match args.queries.map(|n| n as usize) {
        Some(n) if n < all.len() => select(&file, Some(n)),
        Some(n) => all.iter().copied().cycle().take(n).collect(),
        None => all,
    };
    let (mut latency, mut server) = (Vec::new(), Vec::new());
    let mut mismatches = 0;
    let started = Instant::now();
    for scenario in &scenarios {
        let query = Query::cells(
            [scenario.start.x, scenario.start.y],
            [scenario.goal.x, scenario.goal.y],
        );
        let asked = Instant::now();
        let answer = client.plan(query)?;
        latency.push(asked.elapsed().as_secs_f64() * 1e6);
        server.push(answer.server_time.as_secs_f64() * 1e6);
        if let Some(problem) = mismatch(&grid, &file, scenario, &answer) {
            mismatches += 1;
            let (line, published) = (scenario.line, scenario.optimal_length);
            let (scen, cost) = (args.scen.display(), answer.cost);
            eprintln!("{scen} line {line}: {problem} (cost {cost:.6}, published {published:.6})");
        }
    }
    let elapsed = started.elapsed().as_secs_f64();
    let report = Report {
        scen: args.scen,
        queries: scenarios.len(),
        matched: scenarios.len() - mismatches,
        mismatches,
        latency_us: Latency::of(latency),
        server_us: Latency::of(server),
        queries_per_second: scenarios.len() as f64 / elapsed.max(1e-9),
    };
    print_report(&report, args.json)?;
    Ok(if mismatches > 0 {
        Exit::Mismatch
    } else {
        Exit::Success
    })
}

/// What is wrong with the service's `answer` to `scenario`, if anything.
fn mismatch(
    grid: &Grid,
    file: &ScenarioFile,
    scenario: &Scenario,
    answer: &Answer,
) -> Option<String> {
    let path = (answer.status == Status::Found).then(|| Path {
        cells: answer.path.iter().map(|&[x, y]| Cell::new(x, y)).collect(),
        cost: answer.cost,
    });
    match judge(
        grid,
        MoveRules::default(),
        file,
        scenario,
        path.as_ref(),
        Optima::Lengths,
    ) {
        Verdict::Mismatch(problem) => Some(problem),
        Verdict::Matched | Verdict::ShorterThanPublished => None,
    }
}

fn print_report(report: &Report, json: bool) -> anyhow::Result<()> {
    if json {
        println!("{}", serde_json::to_string(report)?);
    } else {
        println!(
            "{}: {} queries, {} matched, {} mismatches; latency p50 {:.1} us, p99 {:.1} us \
             (server p50 {:.1} us); {:.0} queries/s",
            report.scen.display(),
            report.queries,
            report.matched,
            report.mismatches,
            report.latency_us.p50,
            report.latency_us.p99,
            report.server_us.p50,
            report.queries_per_second
        );
    }
    Ok(())
}
