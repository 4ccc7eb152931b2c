//! `twinstar bench`.

use super::SearchArgs;
use crate::exit::Exit;
use clap::Args;
use coordinator::InProcessPlanner;
use coordinator::bench::{self, BenchReport, Mismatch};
use indicatif::{ProgressBar, ProgressStyle};
use shared::movingai::{read_map, read_scenarios};
use std::path::PathBuf;

#[derive(Debug, Args)]
pub struct BenchArgs {
    /// Moving AI `.scen` file.
    #[arg(long)]
    scen: PathBuf,
    /// The map; by default the scenario file's map, found beside it by base name.
    #[arg(long)]
    map: Option<PathBuf>,
    /// Run only N scenarios, spread evenly over the file (every k-th row).
    #[arg(long, value_name = "N")]
    limit: Option<usize>,
    #[command(flatten)]
    search: SearchArgs,
    /// Also run the single-process A* on the same scenarios, alternating with the chosen
    /// mode in chunks of 50 so both see the same machine load, and report the speed ratio.
    #[arg(long)]
    compare: bool,
    /// Print the summary as JSON.
    #[arg(long)]
    json: bool,
}

/// Scenarios per turn when `--compare` alternates between the two planners.
const COMPARE_CHUNK: usize = 50;

/// `--compare` as JSON: both reports and the ratios (baseline over candidate: above 1 means
/// the candidate is faster).
#[derive(Debug, serde::Serialize)]
struct Comparison {
    baseline: BenchReport,
    candidate: BenchReport,
    speedup_mean: f64,
    speedup_median: f64,
    throughput_ratio: f64,
}

impl Comparison {
    fn new(baseline: BenchReport, candidate: BenchReport) -> Self {
        let ratio = |a: f64, b: f64| if b > 0.0 { a / b } else { 0.0 };
        Self {
            speedup_mean: ratio(baseline.mean_ms, candidate.mean_ms),
            speedup_median: ratio(baseline.median_ms, candidate.median_ms),
            throughput_ratio: ratio(candidate.queries_per_s, baseline.queries_per_s),
            baseline,
            candidate,
        }
    }
}

pub fn run(args: BenchArgs) -> anyhow::Result<Exit> {
    let file = read_scenarios(&args.scen)?;
    let map_path = match args.map.clone().or_else(|| file.map_path()) {
        Some(path) => path,
        None => anyhow::bail!("{} has no scenarios", args.scen.display()),
    };
    let grid = read_map(&map_path)?;
    let mut baseline = args
        .compare
        .then(|| InProcessPlanner::new(grid.clone(), args.search.rules()));
    let mut planner = args.search.planner(grid)?;
    let scenarios = bench::select(&file, args.limit);
    let bar = ProgressBar::new(scenarios.len() as u64).with_style(
        ProgressStyle::with_template("{prefix} {wide_bar} {pos}/{len} ({eta})")
            .expect("valid progress template"),
    );
    bar.set_prefix(
        args.scen
            .file_name()
            .map(|n| n.to_string_lossy().into_owned())
            .unwrap_or_default(),
    );
    let heuristic = args.search.heuristic();
    let mut progress = || bar.inc(1);
    let (mismatched, comparison) = match baseline.as_mut() {
        Some(baseline) => {
            let (base, cand) = bench::compare(
                baseline,
                &mut *planner,
                &file,
                &scenarios,
                heuristic,
                COMPARE_CHUNK,
                &mut progress,
            )?;
            let mismatched = base.mismatched + cand.mismatched;
            (mismatched, Some(Comparison::new(base, cand)))
        }
        None => {
            let report = bench::run(&mut *planner, &file, &scenarios, heuristic, &mut progress)?;
            bar.finish_and_clear();
            let mismatched = report.mismatched;
            if args.json {
                println!("{}", serde_json::to_string_pretty(&report)?);
            } else {
                print_text(&report);
            }
            (mismatched, None)
        }
    };
    bar.finish_and_clear();
    if let Some(comparison) = comparison {
        if args.json {
            println!("{}", serde_json::to_string_pretty(&comparison)?);
        } else {
            print_text(&comparison.baseline);
            println!();
            print_text(&comparison.candidate);
            println!();
            println!(
                "speedup     {:.2}x mean, {:.2}x median ({} against {}, same run); throughput {:.2}x",
                comparison.speedup_mean,
                comparison.speedup_median,
                comparison.candidate.mode,
                comparison.baseline.mode,
                comparison.throughput_ratio
            );
        }
    }
    Ok(if mismatched == 0 {
        Exit::Success
    } else {
        Exit::Mismatch
    })
}

fn print_listed(listed: &[Mismatch], total: usize) {
    for m in listed {
        let found = m.found.map_or("no path".to_string(), |c| format!("{c:.8}"));
        println!(
            "  line {}: {} -> {}: published {:.8}, found {found}: {}",
            m.line, m.start, m.goal, m.expected, m.problem
        );
    }
    if total > listed.len() {
        println!("  ... and {} more", total - listed.len());
    }
}

fn print_text(report: &BenchReport) {
    println!(
        "{}: {} scenarios ({}, {})",
        report.scen.display(),
        report.scenarios,
        report.mode,
        report.heuristic
    );
    println!(
        "matched     {} / {} (mismatched {})",
        report.matched, report.scenarios, report.mismatched
    );
    print_listed(&report.mismatches, report.mismatched);
    if report.shorter_than_published > 0 {
        println!(
            "shorter     {} valid paths shorter than the published optimum (errata of the data)",
            report.shorter_than_published
        );
        print_listed(&report.shorter, report.shorter_than_published);
    }
    if report.mismatched > 0 {
        let e = &report.worst_excess;
        println!(
            "worst       {:.4} cells ({:.2} %) over the optimum, line {}",
            e.cost,
            e.ratio * 100.0,
            e.line
        );
    }
    println!(
        "time/query  mean {:.3} ms, median {:.3} ms, p99 {:.3} ms (total {:.2} s)",
        report.mean_ms,
        report.median_ms,
        report.p99_ms,
        report.total_ms / 1e3
    );
    println!(
        "throughput  {:.1} queries/s (wall {:.2} s)",
        report.queries_per_s,
        report.wall_ms / 1e3
    );
    println!(
        "expansions  {} ({:.2} M/s)",
        report.expansions,
        report.expansions_per_s / 1e6
    );
    if let Some(g) = &report.group {
        println!(
            "sides       forward {} / backward {} expansions; per query {:.1} messages \
             ({:.1} batches, {:.1} reports, {:.0} nodes streamed); messaging {:.1} % of worker time",
            g.expansions_fwd,
            g.expansions_bwd,
            g.messages_per_query,
            g.batches_per_query,
            g.reports_per_query,
            g.nodes_streamed_per_query,
            g.messaging_share * 100.0
        );
    }
}
