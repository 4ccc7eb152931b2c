//! `twinstar bench`.

use super::{Queries, RobotArgs, SearchArgs, UnknownArg, load_map};
use crate::exit::Exit;
use bench::{self, BenchReport, Mismatch, Optima};
use clap::Args;
use indicatif::{ProgressBar, ProgressStyle};
use maps::movingai::read_scenarios;
use maps::movingai::weighted::{read_costs, read_weighted_map};
use maps::movingai::{Scenario, ScenarioFile};
use planner::InProcessPlanner;
use planner::Settings;
use planner::planning_map::MapSpec;
use search::{Engine, Grid};
use std::path::{Path, PathBuf};

#[derive(Debug, Args)]
pub struct BenchArgs {
    /// Moving AI `.scen` file.
    #[arg(long)]
    scen: PathBuf,
    /// The map; by default the scenario file's map, found beside it by base name. Any
    /// format `plan --map` reads (costs are checked in cells).
    #[arg(long)]
    map: Option<PathBuf>,
    /// What unknown cells of a map_server map or image are.
    #[arg(long, value_enum, default_value_t = UnknownArg::Blocked)]
    unknown: UnknownArg,
    /// Run only N scenarios, spread evenly over the file (every k-th row).
    #[arg(long, value_name = "N")]
    limit: Option<usize>,
    #[command(flatten)]
    pub(super) search: SearchArgs,
    /// Also run A* and jump point search in this process on the same scenarios, taking turns
    /// with the chosen mode and engine in chunks of 50 so all see the same machine load, and
    /// report each one's speed against the in-process A*.
    #[arg(long)]
    compare: bool,
    /// Instead of costs, check smoothing: plan every scenario on the map grown by the robot's
    /// radius, smooth the path, and count collisions, curvature-limit breaks and joint jumps.
    #[arg(long, conflicts_with = "compare")]
    smooth: bool,
    /// With --smooth, also simulate the robot on the smooth path and on the key-point
    /// polyline.
    #[arg(long, requires = "smooth")]
    track: bool,
    #[command(flatten)]
    robot: RobotArgs,
    /// Terrain costs, as Warthog's `--costs` reads them: one `<terrain> <cost>` a line (0
    /// closes a terrain). The map's characters are then terrains priced by it: a straight move
    /// costs the mean of its two cells', a diagonal sqrt 2 times the mean of its 2 x 2 block's;
    /// A* answers every query, in process or in the group, each checked against the
    /// scenario file's optimal costs in the costs file's units.
    #[arg(long, value_name = "FILE", conflicts_with_all = ["smooth", "compare"])]
    costs: Option<PathBuf>,
    /// Print the summary as JSON.
    #[arg(long)]
    json: bool,
}

/// What a cost bench produced.
#[allow(clippy::large_enum_variant)] // one value per run
enum Summary {
    Single(BenchReport),
    Compared(Comparison),
}

/// Scenarios per turn when `--compare` takes turns between the planners.
const COMPARE_CHUNK: usize = 50;

/// `--compare` as JSON: the baseline (A* in process) and each other run with its ratios
/// (baseline over candidate: above 1 means the candidate is faster).
#[derive(Debug, serde::Serialize)]
struct Comparison {
    baseline: BenchReport,
    candidates: Vec<Candidate>,
}

#[derive(Debug, serde::Serialize)]
struct Candidate {
    report: BenchReport,
    speedup_mean: f64,
    speedup_median: f64,
    throughput_ratio: f64,
}

impl Comparison {
    fn new(mut reports: Vec<BenchReport>) -> Self {
        let baseline = reports.remove(0);
        let ratio = |a: f64, b: f64| if b > 0.0 { a / b } else { 0.0 };
        let candidates = reports
            .into_iter()
            .map(|report| Candidate {
                speedup_mean: ratio(baseline.mean_ms, report.mean_ms),
                speedup_median: ratio(baseline.median_ms, report.median_ms),
                throughput_ratio: ratio(report.queries_per_s, baseline.queries_per_s),
                report,
            })
            .collect();
        Self {
            baseline,
            candidates,
        }
    }

    fn mismatched(&self) -> usize {
        self.baseline.mismatched
            + self
                .candidates
                .iter()
                .map(|c| c.report.mismatched)
                .sum::<usize>()
    }
}

pub fn run(args: BenchArgs) -> anyhow::Result<Exit> {
    let file = read_scenarios(&args.scen)?;
    let map_path = match args.map.clone().or_else(|| file.map_path()) {
        Some(path) => path,
        None => anyhow::bail!("{} has no scenarios", args.scen.display()),
    };
    if let Some(costs) = &args.costs {
        return weighted_bench(&args, &file, &map_path, costs);
    }
    let map = load_map(&map_path, args.unknown, args.robot.scale.resolution)?;
    let grid = map.grid;
    if args.smooth {
        return smooth_bench(&args, &file, grid, map.frame.resolution);
    }
    let settings = args.search.settings(Queries::Many)?;
    let mut in_process = match args.compare {
        true => baselines(&args, &grid, settings),
        false => Vec::new(),
    };
    let mut planner = args.search.planner(grid, Queries::Many)?;
    let scenarios = bench::select(&file, args.limit);
    let bar = progress_bar(&args.scen, &scenarios);
    // Called once per scenario, in their order (also when --compare takes them in chunks).
    let mut work = scenarios.iter().map(|s| work_of(s));
    let mut progress = || bar.inc(work.next().unwrap_or(1));
    let summary = if args.compare {
        let mut contenders: Vec<bench::Contender> = (in_process.iter_mut())
            .map(|(planner, settings)| bench::Contender {
                planner,
                settings: *settings,
            })
            .collect();
        let planner = &mut *planner;
        contenders.push(bench::Contender { planner, settings });
        let chunk = COMPARE_CHUNK;
        let optima = Optima::Lengths;
        let reports = bench::compare(
            &mut contenders,
            &file,
            &scenarios,
            chunk,
            optima,
            &mut progress,
        )?;
        Summary::Compared(Comparison::new(reports))
    } else {
        let planner = &mut *planner;
        Summary::Single(bench::run(
            planner,
            &file,
            &scenarios,
            settings,
            Optima::Lengths,
            &mut progress,
        )?)
    };
    bar.finish_and_clear();
    let mismatched = match &summary {
        Summary::Compared(c) => c.mismatched(),
        Summary::Single(report) => report.mismatched,
    };
    print_summary(&summary, args.json)?;
    Ok(if mismatched == 0 {
        Exit::Success
    } else {
        Exit::Mismatch
    })
}

/// `bench --costs`: the scenario file's map priced by a costs file ([`maps::movingai::weighted`]),
/// with the engine asked for (jump point search is the weighted one here).
fn weighted_bench(
    args: &BenchArgs,
    file: &ScenarioFile,
    map_path: &Path,
    costs_path: &Path,
) -> anyhow::Result<Exit> {
    let map = read_weighted_map(map_path, &read_costs(costs_path)?)?;
    let settings = args.search.settings(Queries::Many)?;
    let costs = map.move_costs();
    let local = InProcessPlanner::new(map.grid, args.search.rules()).with_move_costs(costs);
    let mut planner = args.search.planner_on(local, Queries::Many)?;
    let scenarios = bench::select(file, args.limit);
    let bar = progress_bar(&args.scen, &scenarios);
    let mut work = scenarios.iter().map(|s| work_of(s));
    let mut progress = || bar.inc(work.next().unwrap_or(1));
    let optima = Optima::Costs {
        scale: map.lowest_cost,
    };
    let report = bench::run(
        &mut *planner,
        file,
        &scenarios,
        settings,
        optima,
        &mut progress,
    )?;
    bar.finish_and_clear();
    let mismatched = report.mismatched;
    print_summary(&Summary::Single(report), args.json)?;
    Ok(if mismatched == 0 {
        Exit::Success
    } else {
        Exit::Mismatch
    })
}

/// What `--compare` measures the chosen run against: the baseline (A* in process), and jump
/// point search in process (with scans and with the table) where it applies, unless one of
/// them is the chosen run.
fn baselines(
    args: &BenchArgs,
    grid: &Grid,
    settings: Settings,
) -> Vec<(InProcessPlanner, Settings)> {
    let (rules, heuristic) = (args.search.rules(), settings.heuristic);
    let chosen = settings.engine.resolve(rules, heuristic, false);
    [Engine::Astar, Engine::Jps, Engine::JpsPlus]
        .into_iter()
        .filter(|&engine| engine.resolve(rules, heuristic, false) == engine)
        .filter(|&engine| engine == Engine::Astar || args.search.in_group() || engine != chosen)
        .map(|engine| {
            let planner = InProcessPlanner::prepared(grid.clone(), rules, engine);
            (planner, Settings { engine, ..settings })
        })
        .collect()
}

/// The work a scenario is counted as, for the time left: the square of its optimal length
/// (cells), as a best-first search explores a region about the path whose width grows with
/// its length. Scenario files put their long queries last, so counting queries said "13 s
/// left" at 45 % and again at 87 % of a run, and counting length alone "17 s" at a quarter
/// of a minute's run.
fn work_of(scenario: &Scenario) -> u64 {
    let length = scenario.optimal_length.clamp(0.0, 1e6);
    1 + (length * length) as u64
}

/// A bar over `scenarios` of the file `scen`, by their work; it shows the share done and
/// the time left.
fn progress_bar(scen: &Path, scenarios: &[&Scenario]) -> ProgressBar {
    let style = ProgressStyle::with_template("{prefix} {wide_bar} {percent:>3}% ({eta} left)")
        .expect("valid progress template");
    let total = scenarios.iter().map(|s| work_of(s)).sum();
    let bar = ProgressBar::new(total).with_style(style);
    let name = scen.file_name().map(|n| n.to_string_lossy().into_owned());
    bar.set_prefix(name.unwrap_or_default());
    bar
}

fn print_summary(summary: &Summary, json: bool) -> anyhow::Result<()> {
    match summary {
        Summary::Compared(comparison) if json => {
            println!("{}", serde_json::to_string_pretty(comparison)?)
        }
        Summary::Compared(comparison) => {
            print_text(&comparison.baseline);
            for candidate in &comparison.candidates {
                println!();
                print_text(&candidate.report);
            }
            println!();
            for candidate in &comparison.candidates {
                println!(
                    "speedup     {:.3}x mean, {:.3}x median ({} {} against {} {}, same run); throughput {:.3}x",
                    candidate.speedup_mean,
                    candidate.speedup_median,
                    candidate.report.mode,
                    candidate.report.engine,
                    comparison.baseline.mode,
                    comparison.baseline.engine,
                    candidate.throughput_ratio
                );
            }
        }
        Summary::Single(report) if json => println!("{}", serde_json::to_string_pretty(report)?),
        Summary::Single(report) => print_text(report),
    }
    Ok(())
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
        "{}: {} scenarios ({} {}, {})",
        report.scen.display(),
        report.scenarios,
        report.mode,
        report.engine,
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
        print_group(report, g);
    }
}

/// How the process group shared the run.
fn print_group(report: &BenchReport, g: &bench::GroupSummary) {
    let astar = if report.engine.is_jump_point_search() {
        format!(
            " ({} of them with A*, {} meeting between jump points)",
            g.answered_by_astar_pairs, g.answered_by_meeting_pairs
        )
    } else {
        String::new()
    };
    println!(
        "answered    {} by the coordinator itself (within --inline, or kept by the router), {} by a pair{astar}",
        g.answered_by_coordinator,
        report.scenarios as u64 - g.answered_by_coordinator
    );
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

fn smooth_bench(
    args: &BenchArgs,
    file: &ScenarioFile,
    grid: Grid,
    resolution: f64,
) -> anyhow::Result<Exit> {
    let robot = args.robot.robot(resolution)?;
    let map = MapSpec::for_robot(robot, None, resolution).build(&grid)?;
    let mut planner = args.search.planner(map.grid, Queries::Many)?;
    let scenarios = bench::select(file, args.limit);
    let report = bench::smooth::run(
        &mut *planner,
        &grid,
        args.scen.clone(),
        &scenarios,
        args.search.settings(Queries::Many)?,
        &robot,
        args.track,
    )?;
    match args.json {
        true => println!("{}", serde_json::to_string_pretty(&report)?),
        false => print_smooth_report(&report, &robot),
    }
    Ok(if report.passed() {
        Exit::Success
    } else {
        Exit::Mismatch
    })
}

fn print_smooth_report(report: &bench::smooth::SmoothReport, robot: &smoothing::Robot) {
    println!(
        "{}: {} scenarios; robot radius {} m, curvature limit {} /m",
        report.scen.display(),
        report.scenarios,
        robot.radius,
        robot.max_curvature
    );
    println!(
        "planned     {} (robot does not fit at start or goal: {}, no path: {})",
        report.smoothed, report.robot_does_not_fit, report.no_path
    );
    println!(
        "valid       {} of {}; with sharp corners {}; collisions {}; over the curvature limit {}; \
         heading breaks {}",
        report.valid,
        report.smoothed,
        report.with_sharp_corners,
        report.collisions,
        report.over_curvature_limit,
        report.heading_breaks
    );
    println!(
        "curvature   peak/limit {:.3}; largest joint jump {:.2e} /cell; min clearance {:.3} cells",
        report.peak_curvature_over_limit, report.max_curvature_jump, report.min_clearance
    );
    let r = report.length_ratio;
    println!(
        "length      smooth / optimal grid: min {:.4}, p10 {:.4}, median {:.4}, p90 {:.4}, max {:.4}",
        r[0], r[1], r[2], r[3], r[4]
    );
    if let Some(t) = &report.tracking {
        println!(
            "tracking    smooth RMS {:.5} m, max {:.5} m ({:.5} m on valid paths); polyline RMS \
             {:.5} m, max {:.5} m; max below radius/10: smooth {} / polyline {} of {}",
            t.smooth_rms,
            t.smooth_max,
            t.smooth_max_valid,
            t.polyline_rms,
            t.polyline_max,
            t.smooth_within_tenth_radius,
            t.polyline_within_tenth_radius,
            t.runs
        );
        println!(
            "fastest     error below radius/10 up to (median, min over {} paths): smooth {:.3} / {:.3} m/s, polyline {:.3} / {:.3} m/s",
            t.speed_sweep_paths,
            t.fastest_smooth_median,
            t.fastest_smooth_min,
            t.fastest_polyline_median,
            t.fastest_polyline_min
        );
    }
}
