//! `twinstar cost-bench`.

use crate::exit::Exit;
use anyhow::Context;
use bench::costs::{self, CostCase, CostReport, CostSetup};
use clap::Args;
use maps::default_map::default_map;
use maps::map_saver::write_ros_map;
use maps::movingai::{read_map, read_scenarios};
use maps::resample::{crop, upsample};
use maps::rosmap::{MapFrame, Unknown, read_ros_map};
use planner::Settings;
use search::random::random_queries;
use search::{Heuristic, range::RESOLUTION};
use std::path::{Path, PathBuf};

#[derive(Debug, Args)]
pub struct CostBenchArgs {
    /// Moving AI maps to measure besides the embedded warehouse, each converted to a
    /// map_saver map at --resolution and read back as one; their queries come from the
    /// `.scen` file beside them. `MAP=CELL_METRES` says how large a cell of the map is: a map
    /// of coarser cells is resampled to --resolution, cropped from its top left to at most
    /// 1024 x 1024 cells, and asked random queries.
    #[arg(long = "movingai", value_name = "MAP[=CELL_METRES]", value_parser = parse_source)]
    maps: Vec<Source>,
    /// Metres per cell of the converted maps (the warehouse is drawn at 0.25 m a cell and
    /// resampled to this).
    #[arg(long, value_name = "M_PER_CELL", default_value_t = 0.05,
          value_parser = |s: &str| RESOLUTION.parse(s))]
    resolution: f64,
    /// Cost weights to compare; the first is the baseline.
    #[arg(long, value_delimiter = ',', default_values_t = [0.0, super::DEFAULT_COST_WEIGHT],
          value_parser = |s: &str| super::COST_WEIGHT.parse(s))]
    weights: Vec<f64>,
    /// The robot's radius, metres (nav2's inscribed radius).
    #[arg(long, value_name = "METRES", default_value_t = 0.2,
          value_parser = |s: &str| smoothing::robot::RADIUS.parse(s))]
    robot_radius: f64,
    #[arg(long, value_name = "METRES", default_value_t = 0.55)]
    inflation_radius: f64,
    #[arg(long, value_name = "PER_METRE", default_value_t = 10.0)]
    cost_scaling_factor: f64,
    /// Queries a map (1 to 100,000), spread evenly over its scenario file (or drawn at
    /// random on the warehouse).
    #[arg(long, value_name = "N", default_value_t = 100,
          value_parser = clap::value_parser!(u32).range(1..=MAX_QUERIES))]
    queries: u32,
    /// The engine asked for at every weight: jump point search runs the weighted one on costs,
    /// and then A* runs the same queries too, for its time (and its costs, which must match).
    #[arg(long, value_parser = super::engine_arg(), default_value = "jps+")]
    engine: search::Engine,
    /// How much more than the cells it replaces a smoothing shortcut may cost (a fraction).
    #[arg(long, value_name = "FRACTION", default_value_t = smoothing::costs::DEFAULT_TOLERANCE,
          help = SHORTCUT_TOLERANCE.help("How much more than the cells it replaces a smoothing shortcut may cost, a fraction"),
          value_parser = |s: &str| SHORTCUT_TOLERANCE.parse(s))]
    shortcut_tolerance: f64,
    /// Patches timed on every map at every weight, of each size (8 x 8 and 100 x 100 cells,
    /// at most the map): in place against a rebuild of the map and the planner (0 to 1,000;
    /// 0 times none).
    #[arg(long, value_name = "N", default_value_t = 20,
          value_parser = clap::value_parser!(u32).range(0..=1000))]
    patches: u32,
    /// Print the reports as JSON.
    #[arg(long)]
    json: bool,
}

/// Most queries a map is asked: every query is planned at every weight and smoothed.
const MAX_QUERIES: i64 = 100_000;

/// A shortcut may cost from nothing more to ten times the cells it replaces.
const SHORTCUT_TOLERANCE: search::range::Range =
    search::range::Range::new("shortcut tolerance", 0.0, 10.0, "");

/// The embedded warehouse's scale: its 64 x 48 cells are a 16 x 12 m floor.
const WAREHOUSE_CELL: f64 = 0.25;

/// The largest side of a resampled map, cells.
const MAX_RESAMPLED_SIDE: u32 = 1024;

/// A Moving AI map and the size of its cells.
#[derive(Debug, Clone)]
struct Source {
    map: PathBuf,
    cell: Option<f64>,
}

fn parse_source(text: &str) -> Result<Source, String> {
    match text.rsplit_once('=') {
        Some((map, cell)) => Ok(Source {
            map: PathBuf::from(map),
            cell: Some(RESOLUTION.parse(cell)?),
        }),
        None => Ok(Source {
            map: PathBuf::from(text),
            cell: None,
        }),
    }
}

pub fn run(args: CostBenchArgs) -> anyhow::Result<Exit> {
    costmap::Inflation {
        inscribed_radius: args.robot_radius,
        inflation_radius: args.inflation_radius,
        cost_scaling_factor: args.cost_scaling_factor,
    }
    .check()
    .map_err(crate::exit::Usage::from)?;
    let setup = CostSetup {
        robot_radius: args.robot_radius,
        inflation_radius: args.inflation_radius,
        cost_scaling_factor: args.cost_scaling_factor,
        weights: args.weights.clone(),
        settings: Settings {
            heuristic: Heuristic::Octile,
            engine: args.engine,
            time_limit: None,
        },
        shortcut_tolerance: args.shortcut_tolerance,
        patches: args.patches as usize,
    };
    let queries = args.queries as usize;
    let mut cases = vec![warehouse(args.resolution, queries)?];
    let folder = std::env::temp_dir().join(format!("twinstar-cost-bench-{}", std::process::id()));
    std::fs::create_dir_all(&folder)
        .with_context(|| format!("cannot make {}", folder.display()))?;
    let converted = args
        .maps
        .iter()
        .map(|source| converted_case(source, &folder, args.resolution, queries))
        .collect::<anyhow::Result<Vec<_>>>();
    let _ = std::fs::remove_dir_all(&folder);
    cases.extend(converted?);
    let mut reports = Vec::new();
    for case in &cases {
        let report = costs::run(case, &setup)?;
        if !args.json {
            print_report(&report);
        }
        reports.push(report);
    }
    if args.json {
        println!("{}", serde_json::to_string_pretty(&reports)?);
    }
    Ok(Exit::Success)
}

/// The embedded warehouse at `resolution`, with `count` random queries.
fn warehouse(resolution: f64, count: usize) -> anyhow::Result<CostCase> {
    let factor = (WAREHOUSE_CELL / resolution).round().max(1.0) as u32;
    let obstacles = upsample(&default_map(), factor).context("the resampled warehouse")?;
    let queries = random_queries(&obstacles, count, 1);
    Ok(CostCase {
        name: format!("warehouse (embedded, x{factor})"),
        obstacles,
        resolution,
        queries,
    })
}

/// A Moving AI map, resampled and cropped when its cells are coarser than `resolution`,
/// written as a map_saver map in `folder` and read back, with the queries of its scenario
/// file that lie on it.
fn converted_case(
    source: &Source,
    folder: &Path,
    resolution: f64,
    count: usize,
) -> anyhow::Result<CostCase> {
    let map = &source.map;
    let mut grid = read_map(map)?;
    let mut name = map.file_name().map_or_else(
        || map.display().to_string(),
        |n| n.to_string_lossy().into_owned(),
    );
    let factor = source
        .cell
        .map_or(1, |cell| (cell / resolution).round().max(1.0) as u32);
    let (width, height) = (
        grid.width().min(MAX_RESAMPLED_SIDE / factor).max(1),
        grid.height().min(MAX_RESAMPLED_SIDE / factor).max(1),
    );
    if factor > 1 {
        grid = upsample(&crop(&grid, width, height)?, factor)?;
        name = format!("{name} ({width} x {height} cells of it, x{factor})");
    }
    let yaml = folder.join(format!(
        "{}.yaml",
        map.display().to_string().replace('/', "_")
    ));
    write_ros_map(&grid, &MapFrame::at_origin(&grid, resolution), &yaml)?;
    let loaded = read_ros_map(&yaml, Unknown::Blocked)?;
    // The scenarios of a resampled crop are few and short: it is asked random queries.
    let queries = if factor > 1 {
        random_queries(&loaded.grid, count, 1)
    } else {
        let file = read_scenarios(&PathBuf::from(format!("{}.scen", map.display())))?;
        bench::select(&file, Some(count))
            .into_iter()
            .map(|s| (s.start, s.goal))
            .collect()
    };
    Ok(CostCase {
        name,
        obstacles: loaded.grid,
        resolution: loaded.frame.resolution,
        queries,
    })
}

fn print_report(report: &CostReport) {
    let line = format!(
        "{} ({} x {} cells at {} m): {} queries, the robot fits at both ends of {}, {} with a path",
        report.name,
        report.width,
        report.height,
        report.resolution,
        report.queries,
        report.robot_fits,
        report.measured
    );
    if report.measured == 0 {
        println!("{line}: nothing to measure");
        return;
    }
    println!("{line}");
    println!(
        "  {:>6}  {:>22}  {:>22}  {:>18}  {:>22}  {:>6} {:>9}  {:>17}  {:>27}",
        "weight",
        "mean clearance m (x)",
        "min clearance m mean/min",
        "length +% (max)",
        "cost integral (x)",
        "engine",
        "us/query",
        "A* us/query (x)",
        "smooth/grid cost, keys a path"
    );
    // A figure with nothing to measure (a ratio to a baseline of 0) shows as "-".
    let f = |value: f64, precision: usize| {
        if value.is_finite() {
            format!("{value:.precision$}")
        } else {
            "-".to_string()
        }
    };
    for row in &report.rows {
        let s = &row.smoothing;
        println!(
            "  {:>6}  {:>14} ({:>5})  {:>14} / {:>5}  {:>8} ({:>6})  {:>14} ({:>5})  {:>6} {:>9}  {:>9} ({:>5})  {:>5} {:>5} (unchecked {:>4} {:>5})",
            search::range::show(row.weight),
            f(row.mean_clearance_m, 3),
            f(row.mean_clearance_ratio, 2),
            f(row.mean_min_clearance_m, 3),
            f(row.lowest_clearance_m, 3),
            f(100.0 * row.length_increase, 1),
            f(100.0 * row.max_length_increase, 1),
            f(row.mean_cost_integral, 1),
            f(row.cost_integral_ratio, 2),
            row.engine.name(),
            f(row.mean_us, 1),
            row.astar_mean_us.map_or("-".into(), |us| f(us, 1)),
            row.astar_mean_us
                .map_or("-".into(), |us| f(us / row.mean_us, 2)),
            f(s.cost_ratio, 2),
            f(s.key_points, 1),
            f(s.cost_ratio_unchecked, 2),
            f(s.key_points_unchecked, 1)
        );
    }
    if !report.patches.is_empty() {
        println!(
            "  {:>6}  {:>9}  {:>7}  {:>16}  {:>15}  {:>9}",
            "weight", "patch", "patches", "in place us mean", "(max)", "rebuild us"
        );
    }
    for row in &report.patches {
        println!(
            "  {:>6}  {:>9}  {:>7}  {:>16}  {:>15}  {:>9} ({:.0}x)",
            search::range::show(row.weight),
            format!("{0} x {0}", row.side),
            row.patches,
            f(row.mean_us, 1),
            f(row.max_us, 1),
            f(row.rebuild_mean_us, 0),
            row.rebuild_mean_us / row.mean_us
        );
    }
}
