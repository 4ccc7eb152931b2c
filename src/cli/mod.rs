//! Command line: argument types and one module per subcommand.

mod bench;
mod client;
mod client_bench;
mod convert;
mod cost_bench;
mod gen_map;
mod paper_table;
mod plan;
mod plan_report;
mod serve;
mod service_bench;
mod worker;

use crate::exit::{Exit, Usage};
use anyhow::Context;
use clap::{Args, Parser, Subcommand, ValueEnum};
use coordinator::Serve;
use coordinator::group::{DEFAULT_BATCH, DEFAULT_INLINE, GroupOptions};
use maps::rosmap::{LoadedMap, Unknown};
use planner::Settings;
use planner::planning_map::{CostSources, Costs, MapSpec};
use search::costs::CostLayer;
use search::range::{COORDINATE, RESOLUTION, Range};
use search::{Cell, Connectivity, Engine, Grid, Heuristic, MoveRules};
use shared::MeetRule;
use shared::roles;
use smoothing::robot::{self, Robot};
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
    /// Run a Moving AI scenario file and check every cost against the published optimum.
    Bench(bench::BenchArgs),
    /// Measure the service: latency of a trivial and of typical queries through it, against
    /// `serve` on stdin and the in-process call, and throughput with 1 to 8 clients.
    ServiceBench(service_bench::ServiceBenchArgs),
    /// Measure what costs buy: paths at several cost weights on nav2's inflation for a
    /// robot, on the embedded warehouse and converted Moving AI maps (clearance, length,
    /// cost integral, time per query).
    CostBench(cost_bench::CostBenchArgs),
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
        Command::Bench(args) => bench::run(args),
        Command::ServiceBench(args) => service_bench::run(args),
        Command::CostBench(args) => cost_bench::run(args),
        Command::Convert(args) => convert::run(args),
        Command::GenMap(args) => gen_map::run(args),
        Command::PaperTable(args) => paper_table::run(args),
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
            Command::PaperTable(_) | Command::ServiceBench(_) => return true,
            _ => return false,
        };
        search.mode == Mode::Group
    }
}

/// Search options shared by `plan` and `bench`.
#[derive(Debug, Clone, Args)]
struct SearchArgs {
    /// Distance estimate guiding the search.
    #[arg(long, value_enum, default_value_t = HeuristicArg::Octile)]
    heuristic: HeuristicArg,
    /// Search engine. `jps`, jump point search, is the default: it runs where it gives A*'s
    /// answers (8-connected moves without corner cutting; octile, euclidean or chebyshev
    /// heuristic; the optimal stopping rule) and A* runs elsewhere. `astar` always runs A*.
    #[arg(long, value_enum)]
    engine: Option<EngineArg>,
    /// 8-connected moves (diagonals cost sqrt 2) or 4-connected.
    #[arg(long, value_enum, default_value_t = ConnectivityArg::Eight)]
    connectivity: ConnectivityArg,
    /// Let a diagonal move pass one blocked orthogonal neighbour (never two).
    #[arg(long)]
    corner_cutting: bool,
    /// How the query is answered.
    #[arg(long, value_enum, default_value_t = Mode::Group)]
    mode: Mode,
    /// When the group may stop: `optimal` proves the cost optimal; `paper` is the paper's
    /// d1 + d2 < d test followed by the first node closed on both sides (not optimal).
    #[arg(long, value_enum, default_value_t = MeetArg::Optimal)]
    meet: MeetArg,
    /// Forward/backward pairs in the group (default: one per two cores).
    #[arg(long, value_name = "K", value_parser = clap::value_parser!(u32).range(1..=64))]
    pairs: Option<u32>,
    /// Expansions between two batches of closed nodes sent to the other side.
    #[arg(long, value_name = "N", default_value_t = DEFAULT_BATCH,
          value_parser = clap::value_parser!(u32).range(1..=1_000_000))]
    batch: u32,
    /// Turn off the workers' NBA* pruning with the other side's bounds.
    #[arg(long)]
    no_prune: bool,
    /// Expansions the coordinator spends on a query itself before it hands it to a pair
    /// (optimal rule; 0: every query goes to a pair). Short queries cost less answered
    /// there than the wake-ups of a pair's answer.
    #[arg(long, value_name = "N", default_value_t = DEFAULT_INLINE)]
    inline: u64,
}

impl SearchArgs {
    fn rules(&self) -> MoveRules {
        MoveRules {
            connectivity: match self.connectivity {
                ConnectivityArg::Four => Connectivity::Four,
                ConnectivityArg::Eight => Connectivity::Eight,
            },
            corner_cutting: self.corner_cutting,
        }
    }

    /// The planner these options ask for, on `grid`, ready for the engine `queries` default
    /// to.
    fn planner(&self, grid: Grid, queries: Queries) -> anyhow::Result<Box<dyn Serve>> {
        self.planner_on_costs(grid, queries, None)
    }

    /// The planner, its moves weighted by a cost layer and its weight when given.
    fn planner_on_costs(
        &self,
        grid: Grid,
        queries: Queries,
        costs: Option<(&CostLayer, f64)>,
    ) -> anyhow::Result<Box<dyn Serve>> {
        if self.mode == Mode::Group && coordinator::group::interrupted() {
            return Err(coordinator::group::GroupError::Interrupted.into());
        }
        let mode = match self.mode {
            Mode::Inproc => coordinator::Mode::InProcess,
            Mode::Group => coordinator::Mode::Group(GroupOptions {
                pairs: self
                    .pairs
                    .map_or_else(GroupOptions::default_pairs, |k| k as usize),
                meet: match self.meet {
                    MeetArg::Optimal => MeetRule::Optimal,
                    MeetArg::Paper => MeetRule::Paper,
                },
                batch: self.batch,
                prune: !self.no_prune,
                inline: self.inline,
                executable: std::env::current_exe()
                    .context("cannot find the twinstar executable to start workers from")?,
            }),
        };
        let engine = self.engine(queries)?;
        Ok(coordinator::start_planner(
            grid,
            self.rules(),
            mode,
            engine,
            costs,
        )?)
    }

    /// The engine asked for (an explicit `jps` with the paper's rule is refused).
    fn engine(&self, queries: Queries) -> Result<Engine, Usage> {
        match (self.engine, self.meet) {
            (Some(engine @ (EngineArg::Jps | EngineArg::JpsPlus)), MeetArg::Paper)
                if self.mode == Mode::Group =>
            {
                Err(Usage::JpsWithPaperRule(engine.into()))
            }
            (engine, _) => Ok(engine.map_or(queries.default_engine(), Engine::from)),
        }
    }

    fn in_group(&self) -> bool {
        self.mode == Mode::Group
    }

    /// How every query is asked.
    fn settings(&self, queries: Queries) -> Result<Settings, Usage> {
        Ok(Settings {
            heuristic: self.heuristic(),
            engine: self.engine(queries)?,
        })
    }

    fn heuristic(&self) -> Heuristic {
        match self.heuristic {
            HeuristicArg::Octile => Heuristic::Octile,
            HeuristicArg::Euclidean => Heuristic::Euclidean,
            HeuristicArg::Chebyshev => Heuristic::Chebyshev,
            HeuristicArg::Manhattan => Heuristic::Manhattan,
            HeuristicArg::Zero => Heuristic::Zero,
        }
    }
}

#[derive(Debug, Clone, Copy, ValueEnum)]
enum HeuristicArg {
    Octile,
    Euclidean,
    Chebyshev,
    Manhattan,
    Zero,
}

/// How many queries a command asks of one map, which sets the default engine.
#[derive(Debug, Clone, Copy)]
enum Queries {
    /// `plan`, `demo`: jump point search with scans, nothing to build first.
    One,
    /// `bench`, `serve`: jump point search with the jump tables, built once when the planner
    /// starts (tens of milliseconds on a million cells) and then 1.2-1.6 times faster.
    Many,
}

impl Queries {
    fn default_engine(self) -> Engine {
        match self {
            Queries::One => Engine::Jps,
            Queries::Many => Engine::JpsPlus,
        }
    }
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
enum EngineArg {
    Jps,
    Astar,
    #[value(name = "jps+")]
    JpsPlus,
}

impl From<EngineArg> for Engine {
    fn from(engine: EngineArg) -> Engine {
        match engine {
            EngineArg::Jps => Engine::Jps,
            EngineArg::Astar => Engine::Astar,
            EngineArg::JpsPlus => Engine::JpsPlus,
        }
    }
}

#[derive(Debug, Clone, Copy, ValueEnum)]
enum ConnectivityArg {
    #[value(name = "4")]
    Four,
    #[value(name = "8")]
    Eight,
}

/// Where the search runs.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
enum Mode {
    /// Bidirectional search by a forward and a backward worker process per pair.
    Group,
    /// Single-process A* in this process.
    Inproc,
}

#[derive(Debug, Clone, Copy, ValueEnum)]
enum MeetArg {
    Optimal,
    Paper,
}

/// The robot, for `--smooth` and `--track` (metres, seconds; defaults documented in the README).
/// Each value's accepted range is [`smoothing::robot`]'s, shown in the help and checked here.
#[derive(Debug, Clone, Args)]
struct RobotArgs {
    #[arg(long, value_name = "METRES", default_value_t = Robot::default().radius,
          help = robot::RADIUS.help("Robot radius"), value_parser = |s: &str| robot::RADIUS.parse(s))]
    robot_radius: f64,
    #[arg(long, value_name = "PER_METRE", default_value_t = Robot::default().max_curvature,
          help = robot::MAX_CURVATURE.help("Largest curvature the robot can follow (1 / minimum turning radius)"),
          value_parser = |s: &str| robot::MAX_CURVATURE.parse(s))]
    max_curvature: f64,
    #[arg(long, value_name = "M_PER_S", default_value_t = Robot::default().speed,
          help = robot::SPEED.help("Forward speed"), value_parser = |s: &str| robot::SPEED.parse(s))]
    speed: f64,
    #[arg(long, value_name = "RAD_PER_S", default_value_t = Robot::default().max_angular_speed,
          help = robot::MAX_ANGULAR_SPEED.help("Largest turning rate"),
          value_parser = |s: &str| robot::MAX_ANGULAR_SPEED.parse(s))]
    max_angular_speed: f64,
    #[arg(long, value_name = "RAD_PER_S2", default_value_t = Robot::default().max_angular_accel,
          help = robot::MAX_ANGULAR_ACCEL.help("Largest change of turning rate"),
          value_parser = |s: &str| robot::MAX_ANGULAR_ACCEL.parse(s))]
    max_angular_accel: f64,
    #[arg(long, value_name = "S", default_value_t = Robot::default().control_period,
          help = robot::CONTROL_PERIOD.help("Controller period"),
          value_parser = |s: &str| robot::CONTROL_PERIOD.parse(s))]
    control_period: f64,
    #[command(flatten)]
    scale: ScaleArg,
}

/// Planning on traversal costs: nav2's inflation layer of the map's obstacles.
#[derive(Debug, Clone, Args)]
struct CostArgs {
    /// Weigh distance against the cost of the cells passed: a move costs its length times
    /// 1 + W * (the mean of its ends' costs) / 252, the costs those of nav2's inflation
    /// layer for the robot (--robot-radius); 0 plans on distance alone. With it the map is
    /// grown by the robot's radius, A* runs, and the answer reports the path's cost
    /// integral and clearance.
    #[arg(long, value_name = "W", num_args = 0..=1, default_missing_value = "2",
          help = COST_WEIGHT.help("Weight of traversal costs against distance (2 when given alone, as Smac 2D's cost_travel_multiplier)"),
          value_parser = |s: &str| COST_WEIGHT.parse(s))]
    cost_weight: Option<f64>,
    /// How far from obstacles costs reach, metres (nav2's inflation_radius).
    #[arg(long, value_name = "METRES", default_value_t = 0.55)]
    inflation_radius: f64,
    /// How fast costs fall off away from the robot's radius, per metre (nav2's
    /// cost_scaling_factor).
    #[arg(long, value_name = "PER_METRE", default_value_t = 10.0)]
    cost_scaling_factor: f64,
}

/// The cost weight `--cost-weight` defaults to when costs are asked for.
pub(crate) const DEFAULT_COST_WEIGHT: f64 = 2.0;

/// From no weight to costs a hundred times the distance.
const COST_WEIGHT: Range = Range::new("cost weight", 0.0, 100.0, "");

impl CostArgs {
    /// The inflation for a robot of `radius` metres, checked.
    fn inflation(&self, radius: f64) -> anyhow::Result<costmap::Inflation> {
        let inflation = costmap::Inflation {
            inscribed_radius: radius,
            inflation_radius: self.inflation_radius,
            cost_scaling_factor: self.cost_scaling_factor,
        };
        inflation.check().map_err(Usage::from)?;
        Ok(inflation)
    }
}

/// How the planning map is made for these options, on a map of `resolution` metres a cell
/// whose file gives `map_costs`: for the robot when its path is smoothed or costs are asked
/// for (both plan for its footprint), on nav2's inflation of the obstacles for it (raised to
/// the map's own costs) when costs are asked for, on the obstacles as they are otherwise.
fn map_spec(
    robot: &RobotArgs,
    smooth: bool,
    costs: &CostArgs,
    map_costs: Option<CostLayer>,
    resolution: f64,
) -> anyhow::Result<MapSpec> {
    if !smooth && costs.cost_weight.is_none() {
        return Ok(MapSpec::point(resolution));
    }
    let robot = robot.robot(resolution)?;
    let costs = match costs.cost_weight {
        Some(weight) => Some(Costs {
            sources: CostSources {
                inflation: costs.inflation(robot.radius)?,
                map_costs,
            },
            weight,
        }),
        None => None,
    };
    Ok(MapSpec::for_robot(robot, costs, resolution))
}

/// The embedded warehouse map, at `--resolution` (default 0.05 m a cell), its origin at
/// the bottom left corner.
fn embedded_map(scale: &ScaleArg) -> LoadedMap {
    let grid = maps::default_map::default_map();
    let resolution = scale.resolution.unwrap_or(maps::rosmap::DEFAULT_RESOLUTION);
    let frame = maps::rosmap::MapFrame::at_origin(&grid, resolution);
    LoadedMap {
        grid,
        frame,
        costs: None,
        unknown: None,
    }
}

/// `--resolution`, for maps that carry no scale.
#[derive(Debug, Clone, Args)]
struct ScaleArg {
    /// Map scale, for maps that do not carry one (Moving AI maps, plain images; default
    /// 0.05). A map_server YAML map sets its own.
    #[arg(long, value_name = "M_PER_CELL",
          help = RESOLUTION.help("Map scale, metres per cell, for maps that carry none (Moving AI maps, plain images; default 0.05); a map_server YAML map sets its own"),
          value_parser = |s: &str| RESOLUTION.parse(s))]
    resolution: Option<f64>,
}

impl RobotArgs {
    /// The robot on a map of `resolution` metres per cell.
    fn robot(&self, resolution: f64) -> anyhow::Result<Robot> {
        let robot = Robot {
            radius: self.robot_radius,
            max_curvature: self.max_curvature,
            speed: self.speed,
            max_angular_speed: self.max_angular_speed,
            max_angular_accel: self.max_angular_accel,
            control_period: self.control_period,
            resolution,
        };
        robot.validate().map_err(Usage::from)?;
        Ok(robot)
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
