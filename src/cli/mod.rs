//! Command line: argument types and one module per subcommand.

mod bench;
mod client;
mod client_bench;
mod convert;
mod cost_bench;
mod gen_map;
mod options;
mod pair_bound;
mod paper_table;
mod patch_latency;
mod plan;
mod plan_report;
mod ros;
mod ros_bench;
mod serve;
mod service_bench;
mod worker;

use crate::exit::{Exit, Usage};
use clap::{Args, Parser, Subcommand, ValueEnum};
use maps::rosmap::{LoadedMap, Unknown};
use options::*;
use search::Cell;
use search::range::COORDINATE;
use shared::roles;
use std::path::{Path, PathBuf};

#[derive(Debug, Parser)]
#[command(
    name = "twinstar",
    version,
    about = "Grid path planner for mobile robots"
)]
pub struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Debug, Subcommand)]
enum Command {
    /// Plan one path (on the embedded warehouse map unless --map is given).
    Plan(plan::PlanArgs),
    /// The main job on the embedded map: plan with the process group, smooth, track, draw
    /// the picture (twinstar-demo.png unless --svg/--png say otherwise) and summarise.
    Demo(plan::DemoArgs),
    /// Answer queries read from stdin (`SX SY GX GY` per line) with one long-lived process
    /// group, one JSON line per answer.
    Serve(serve::ServeArgs),
    /// Call a running `serve --name NAME`: plan, patch its map, read its status.
    Client(client::ClientArgs),
    /// A ROS 2 node in nav2's planner server's place, over rmw_zenoh: nav2's planner
    /// actions, /plan, the map or a costmap topic, /tf.
    Ros(ros::RosArgs),
    /// Measure the ROS 2 node on loopback: goal round trips, and costmap updates to the
    /// first answer on them.
    RosBench(ros_bench::RosBenchArgs),
    /// Run a Moving AI scenario file and check every cost against the published optimum.
    Bench(bench::BenchArgs),
    /// Measure the service: latency of a trivial and of typical queries through it, against
    /// `serve` on stdin and the in-process call, and throughput with 1 to 8 clients.
    ServiceBench(service_bench::ServiceBenchArgs),
    /// Measure what costs buy: paths at several cost weights on nav2's inflation for a
    /// robot, on the embedded warehouse and converted Moving AI maps (clearance, length,
    /// cost integral, time per query).
    CostBench(cost_bench::CostBenchArgs),
    /// What a pair could give at best on a Moving AI scenario file (jump point searches
    /// racing and meeting between jump points, A* searches meeting in the middle): both
    /// sides in one thread in lockstep against the search in this process, every answer
    /// checked.
    PairBound(pair_bound::PairBoundArgs),
    /// Write a map as a map_server map (YAML and PGM), resampled to a finer scale if asked.
    Convert(convert::ConvertArgs),
    /// Write a random obstacle map in Moving AI format.
    GenMap(gen_map::GenMapArgs),
    /// Redo the paper's Table 1: random grids of several sizes, A* against the group with
    /// the paper's and with the optimal stopping rule.
    PaperTable(paper_table::PaperTableArgs),
    /// Forward search worker of a process group (started by the coordinator).
    #[command(hide = true, name = roles::PLANNER_FWD)]
    PlannerFwd(worker::WorkerCli),
    /// Backward search worker of a process group (started by the coordinator).
    #[command(hide = true, name = roles::PLANNER_BWD)]
    PlannerBwd(worker::WorkerCli),
    /// Tracker of a process group: smooths paths and simulates the robot (started by the
    /// coordinator).
    #[command(hide = true, name = roles::TRACKER)]
    Tracker(worker::ChildOf),
}

/// The options given on the command line (not defaulted), of the command that runs.
static GIVEN: std::sync::OnceLock<std::collections::HashSet<String>> = std::sync::OnceLock::new();

/// Remembers which options of the command that runs the user gave, so that one that would
/// not act can be refused ([`options::refuse_idle`]).
pub fn remember_given(matches: &clap::ArgMatches) {
    let mut leaf = matches;
    while let Some((_, sub)) = leaf.subcommand() {
        leaf = sub;
    }
    let given = leaf
        .ids()
        .filter(|id| leaf.value_source(id.as_str()) == Some(clap::parser::ValueSource::CommandLine))
        .map(|id| id.to_string())
        .collect();
    let _ = GIVEN.set(given);
}

/// Whether the user gave the option whose field is `id` (`robot_radius`).
fn given(id: &str) -> bool {
    GIVEN.get().is_some_and(|given| given.contains(id))
}

pub fn run(cli: Cli) -> anyhow::Result<Exit> {
    if cli.command.starts_groups() {
        // Take over SIGINT and SIGTERM now, not when the group starts: one that comes while
        // the map is read or grown then still ends the command as an interruption (130),
        // once that bounded work is done, with nothing left behind.
        let _ = coordinator::group::interrupted();
    }
    match cli.command {
        Command::Plan(args) => plan::run(args),
        Command::Demo(args) => plan::demo(args),
        Command::Serve(args) => serve::run(args),
        Command::Client(args) => client::run(args),
        Command::Ros(args) => ros::run(args),
        Command::RosBench(args) => ros_bench::run(args),
        Command::Bench(args) => bench::run(args),
        Command::ServiceBench(args) => service_bench::run(args),
        Command::CostBench(args) => cost_bench::run(args),
        Command::Convert(args) => convert::run(args),
        Command::GenMap(args) => gen_map::run(args),
        Command::PaperTable(args) => paper_table::run(args),
        Command::PairBound(args) => pair_bound::run(args),
        Command::PlannerFwd(args) => worker::run(&args, planner_fwd::run),
        Command::PlannerBwd(args) => worker::run(&args, planner_bwd::run),
        Command::Tracker(args) => worker::run_tracker(&args),
    }
}

impl Command {
    /// Whether the command runs process groups.
    fn starts_groups(&self) -> bool {
        let search = match self {
            Command::Plan(args) => &args.search,
            Command::Demo(args) => &args.search,
            Command::Serve(args) => &args.search,
            Command::Bench(args) => &args.search,
            Command::PaperTable(_) | Command::ServiceBench(_) | Command::Ros(_) => return true,
            _ => return false,
        };
        search.mode == Mode::Group
    }
}

/// Where to draw the plan.
#[derive(Debug, Clone, Args)]
struct PictureArgs {
    /// Draw the map, the cells each side closed, the paths and the robot's run, with the
    /// curvature and tracking-error plots, as SVG.
    #[arg(long, value_name = "FILE")]
    svg: Option<PathBuf>,
    /// The same picture as PNG.
    #[arg(long, value_name = "FILE")]
    png: Option<PathBuf>,
    /// Pixels of the map drawing's longer side.
    #[arg(long, value_name = "PX", default_value_t = picture::DEFAULT_SIZE,
          value_parser = clap::value_parser!(u32).range(100..=8000))]
    picture_size: u32,
    /// Draw the whole map; by default a picture shows the cells of known occupancy (free or
    /// occupied) and the query, with a margin.
    #[arg(long)]
    whole_map: bool,
}

impl PictureArgs {
    fn wanted(&self) -> bool {
        self.svg.is_some() || self.png.is_some()
    }

    fn write(&self, scene: &picture::Scene<'_>) -> anyhow::Result<()> {
        let options = picture::Options {
            size: self.picture_size,
            whole_map: self.whole_map,
        };
        if let Some(path) = &self.svg {
            picture::write_svg(path, scene, options)?;
        }
        if let Some(path) = &self.png {
            picture::write_png(path, scene, options)?;
        }
        Ok(())
    }
}

/// What cells of unknown occupancy in a map_server map or image are.
#[derive(Debug, Clone, Copy, Default, ValueEnum)]
enum UnknownArg {
    /// Never entered.
    #[default]
    Blocked,
    Free,
}

/// Reads `path` (Moving AI, map_server YAML, or a PNG/PGM image), refusing a `--resolution`
/// that contradicts the map's own.
/// Tells the user what the map's reader ignored.
fn warn_of(map: &LoadedMap) {
    for warning in &map.warnings {
        eprintln!("twinstar: warning: {warning}");
    }
}

fn load_map(
    path: &Path,
    unknown: UnknownArg,
    resolution: Option<f64>,
) -> anyhow::Result<LoadedMap> {
    let unknown = match unknown {
        UnknownArg::Blocked => Unknown::Blocked,
        UnknownArg::Free => Unknown::Free,
    };
    let map = maps::rosmap::load_map(path, unknown, resolution)?;
    warn_of(&map);
    if let Some(r) = resolution
        && r != map.frame.resolution
    {
        return Err(Usage::Resolution {
            given: r,
            map: path.to_path_buf(),
            set: map.frame.resolution,
        }
        .into());
    }
    Ok(map)
}

/// Parses `X,Y` in metres, each within [`COORDINATE`].
fn parse_point(text: &str) -> Result<[f64; 2], String> {
    let (x, y) = text
        .split_once(',')
        .ok_or_else(|| format!("`{text}` is not X,Y (metres)"))?;
    Ok([COORDINATE.parse(x)?, COORDINATE.parse(y)?])
}

/// Parses `X,Y` into a cell.
fn parse_cell(text: &str) -> Result<Cell, String> {
    let (x, y) = text
        .split_once(',')
        .ok_or_else(|| format!("`{text}` is not X,Y"))?;
    let coordinate = |v: &str| {
        v.trim().parse::<u32>().map_err(|_| {
            format!(
                "`{}` is not a cell coordinate (a whole number >= 0)",
                v.trim()
            )
        })
    };
    Ok(Cell::new(coordinate(x)?, coordinate(y)?))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn cells_parse_from_x_comma_y() {
        assert_eq!(parse_cell("3,4"), Ok(Cell::new(3, 4)));
        assert_eq!(parse_cell(" 3, 4"), Ok(Cell::new(3, 4)));
        assert!(parse_cell("3").is_err());
        assert!(parse_cell("-1,2").is_err());
        assert!(parse_cell("a,2").is_err());
    }

    /// The coordinator builds its children's command lines from `shared::roles`; each must
    /// parse as the role it names.
    #[test]
    fn children_command_lines_parse() {
        use shared::roles::Role;
        use shared::{GroupId, Side};
        let group = GroupId::parse("abc1").unwrap();
        for role in [
            Role::Search {
                side: Side::Forward,
                pair: 3,
            },
            Role::Search {
                side: Side::Backward,
                pair: 0,
            },
            Role::Tracker,
        ] {
            let args = std::iter::once("twinstar".to_string()).chain(role.args(&group, 42));
            let cli = Cli::try_parse_from(args).unwrap();
            let parsed = match cli.command {
                Command::PlannerFwd(w) => format!("fwd {} {} {}", w.of.group, w.pair, w.of.parent),
                Command::PlannerBwd(w) => format!("bwd {} {} {}", w.of.group, w.pair, w.of.parent),
                Command::Tracker(t) => format!("tracker {} {}", t.group, t.parent),
                other => panic!("{role:?} parsed as {other:?}"),
            };
            let expected = match role {
                Role::Search { side, pair } => format!("{} abc1 {pair} 42", side.name()),
                Role::Tracker => "tracker abc1 42".to_string(),
            };
            assert_eq!(parsed, expected);
        }
    }

    #[test]
    fn command_line_is_consistent() {
        use clap::CommandFactory;
        Cli::command().debug_assert();
    }
}
