//! The options several commands share: how to search (`SearchArgs`), the robot
//! (`RobotArgs`), traversal costs (`CostArgs`) and the map's scale, and the planning map they
//! ask for together.

use crate::exit::Usage;
use anyhow::Context;
use clap::builder::{PossibleValuesParser, TypedValueParser};
use clap::{Args, ValueEnum};
use coordinator::Serve;
use coordinator::group::{DEFAULT_BATCH, DEFAULT_INLINE, GroupOptions, JumpPairs};
use maps::rosmap::LoadedMap;
use planner::planning_map::{CostSources, Costs, MapSpec};
use planner::{InProcessPlanner, MAX_PLANNING_TIME, Settings};
use search::costs::CostLayer;
use search::range::{RESOLUTION, Range};
use search::{Connectivity, Engine, Grid, Heuristic, MoveRules};
use shared::MeetRule;
use smoothing::robot::{self, Robot};
use std::time::Duration;

/// Search options shared by `plan` and `bench`.
#[derive(Debug, Clone, Args)]
pub(super) struct SearchArgs {
    /// Distance estimate guiding the search.
    #[arg(long, value_parser = heuristic_arg(), default_value = "octile")]
    pub(super) heuristic: Heuristic,
    /// Search engine: `jps`, jump point search with scans (the default of `plan` and `demo`),
    /// `jps+`, the same search reading jumps from tables built once (the default of `bench`
    /// and `serve`), or `astar`. Jump point search runs where it gives A*'s answers
    /// (8-connected moves without corner cutting; octile, euclidean or chebyshev heuristic;
    /// the optimal stopping rule) and A* runs elsewhere.
    #[arg(long, value_parser = engine_arg())]
    pub(super) engine: Option<Engine>,
    /// 8-connected moves (diagonals cost sqrt 2) or 4-connected.
    #[arg(long, value_enum, default_value_t = ConnectivityArg::Eight)]
    pub(super) connectivity: ConnectivityArg,
    /// Let a diagonal move pass one blocked orthogonal neighbour (never two).
    #[arg(long)]
    pub(super) corner_cutting: bool,
    /// How the query is answered.
    #[arg(long, value_enum, default_value_t = Mode::Group)]
    pub(super) mode: Mode,
    /// When the group may stop: `optimal` proves the cost optimal; `paper` is the paper's
    /// d1 + d2 < d test followed by the first node closed on both sides (not optimal).
    #[arg(long, value_enum, default_value_t = MeetArg::Optimal)]
    pub(super) meet: MeetArg,
    /// Forward/backward pairs in the group (default: one per two cores).
    #[arg(long, value_name = "K", value_parser = clap::value_parser!(u32).range(1..=64))]
    pub(super) pairs: Option<u32>,
    /// Expansions between two batches of closed nodes sent to the other side.
    #[arg(long, value_name = "N", default_value_t = DEFAULT_BATCH,
          value_parser = clap::value_parser!(u32).range(1..=1_000_000))]
    pub(super) batch: u32,
    /// Turn off the workers' NBA* pruning with the other side's bounds.
    #[arg(long)]
    pub(super) no_prune: bool,
    #[arg(long, value_name = "S",
          help = MAX_PLANNING_TIME.help("Most time one query may take (its search; on the service its smoothing too); \
                 past it the query fails (exit 9). `serve`: 5 s unless told"),
          value_parser = |s: &str| MAX_PLANNING_TIME.parse(s))]
    pub(super) max_planning_time: Option<f64>,
    /// Expansions the coordinator spends on a query itself before it hands it to a pair
    /// (optimal rule; 0: every query goes to a pair). Short queries cost less answered
    /// there than the wake-ups of a pair's answer.
    #[arg(long, value_name = "N", default_value_t = DEFAULT_INLINE)]
    pub(super) inline: u64,
    /// How a pair of jump point searches (`jps`, `jps+`) finds its answer: `race`, each side
    /// alone until one proves its path, or `meet`, meeting between jump points at any cell
    /// one side's scans cover next to the other's lines. Without it the router measures both
    /// and a query sent straight to a pair (`--inline 0`) races.
    #[arg(long, value_enum)]
    pub(super) jump_pairs: Option<JumpPairsArg>,
}

impl SearchArgs {
    pub(super) fn rules(&self) -> MoveRules {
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
    pub(super) fn planner(&self, grid: Grid, queries: Queries) -> anyhow::Result<Box<dyn Serve>> {
        self.planner_on_costs(grid, queries, None)
    }

    /// The planner, its moves weighted by a cost layer and its weight when given.
    pub(super) fn planner_on_costs(
        &self,
        grid: Grid,
        queries: Queries,
        costs: Option<(&CostLayer, f64)>,
    ) -> anyhow::Result<Box<dyn Serve>> {
        let local = InProcessPlanner::new(grid, self.rules()).weighted_by(costs);
        self.planner_on(local, queries)
    }

    /// The planner around `local`, the search in this process on the map and costs every
    /// query is planned on.
    pub(super) fn planner_on(
        &self,
        local: InProcessPlanner,
        queries: Queries,
    ) -> anyhow::Result<Box<dyn Serve>> {
        if self.mode == Mode::Group && coordinator::group::interrupted() {
            return Err(coordinator::group::GroupError::Interrupted.into());
        }
        if let Some(jump_pairs) = self.jump_pairs {
            let why = match (self.mode, self.meet) {
                (Mode::Inproc, _) => Some("one search in this process has no pairs"),
                (_, MeetArg::Paper) => Some("the paper's rule runs A* on both sides"),
                _ => None,
            };
            if let Some(why) = why {
                let option = format!("--jump-pairs {}", jump_pairs.name());
                return Err(Usage::Idle { option, why }.into());
            }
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
                jump_pairs: self.jump_pairs.map(|arg| match arg {
                    JumpPairsArg::Race => JumpPairs::Race,
                    JumpPairsArg::Meet => JumpPairs::Meet,
                }),
                executable: std::env::current_exe()
                    .context("cannot find the twinstar executable to start workers from")?,
            }),
        };
        let engine = self.engine(queries)?;
        Ok(coordinator::start_planner_on(local, mode, engine)?)
    }

    /// The engine asked for (an explicit `jps` with the paper's rule is refused).
    pub(super) fn engine(&self, queries: Queries) -> Result<Engine, Usage> {
        match (self.engine, self.meet) {
            (Some(engine), MeetArg::Paper)
                if engine.is_jump_point_search() && self.mode == Mode::Group =>
            {
                Err(Usage::JpsWithPaperRule(engine))
            }
            (engine, _) => Ok(engine.unwrap_or(queries.default_engine())),
        }
    }

    pub(super) fn in_group(&self) -> bool {
        self.mode == Mode::Group
    }

    /// How every query is asked.
    pub(super) fn settings(&self, queries: Queries) -> Result<Settings, Usage> {
        Ok(Settings {
            heuristic: self.heuristic,
            engine: self.engine(queries)?,
            time_limit: (self.max_planning_time).map(Duration::from_secs_f64),
        })
    }
}

/// `--engine`: the engines by name.
pub(super) fn engine_arg() -> impl TypedValueParser<Value = Engine> {
    let names = PossibleValuesParser::new(Engine::ALL.map(Engine::name));
    names.map(|name| Engine::from_name(&name).expect("one of the engines' names"))
}

/// `--heuristic`: the heuristics by name.
pub(super) fn heuristic_arg() -> impl TypedValueParser<Value = Heuristic> {
    let names = PossibleValuesParser::new(Heuristic::ALL.map(Heuristic::name));
    names.map(|name| Heuristic::from_name(&name).expect("one of the heuristics' names"))
}

/// How many queries a command asks of one map, which sets the default engine.
#[derive(Debug, Clone, Copy)]
pub(super) enum Queries {
    /// `plan`, `demo`: jump point search with scans, nothing to build first.
    One,
    /// `bench`, `serve`: jump point search with the jump tables, built once when the planner
    /// starts (tens of milliseconds on a million cells) and then 1.2-1.6 times faster.
    Many,
}

impl Queries {
    pub(super) fn default_engine(self) -> Engine {
        match self {
            Queries::One => Engine::Jps,
            Queries::Many => Engine::JpsPlus,
        }
    }
}

#[derive(Debug, Clone, Copy, ValueEnum)]
pub(super) enum ConnectivityArg {
    #[value(name = "4")]
    Four,
    #[value(name = "8")]
    Eight,
}

/// Where the search runs.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub(super) enum Mode {
    /// Bidirectional search by a forward and a backward worker process per pair.
    Group,
    /// One search (the engine chosen, jump point search by default) in this process.
    Inproc,
}

#[derive(Debug, Clone, Copy, ValueEnum)]
pub(super) enum JumpPairsArg {
    Race,
    Meet,
}

impl JumpPairsArg {
    fn name(self) -> &'static str {
        match self {
            JumpPairsArg::Race => "race",
            JumpPairsArg::Meet => "meet",
        }
    }
}

#[derive(Debug, Clone, Copy, ValueEnum)]
pub(super) enum MeetArg {
    Optimal,
    Paper,
}

/// The robot, for `--smooth` and `--track` (metres, seconds; defaults documented in
/// docs/manual.md).
/// Each value's accepted range is [`smoothing::robot`]'s, shown in the help and checked here.
#[derive(Debug, Clone, Args)]
pub(super) struct RobotArgs {
    #[arg(long, value_name = "METRES", default_value_t = Robot::default().radius,
          help = robot::RADIUS.help("Robot radius"), value_parser = |s: &str| robot::RADIUS.parse(s))]
    pub(super) robot_radius: f64,
    #[arg(long, value_name = "PER_METRE", default_value_t = Robot::default().max_curvature,
          help = robot::MAX_CURVATURE.help("Largest curvature the robot can follow (1 / minimum turning radius)"),
          value_parser = |s: &str| robot::MAX_CURVATURE.parse(s))]
    pub(super) max_curvature: f64,
    #[arg(long, value_name = "M_PER_S", default_value_t = Robot::default().speed,
          help = robot::SPEED.help("Forward speed"), value_parser = |s: &str| robot::SPEED.parse(s))]
    pub(super) speed: f64,
    #[arg(long, value_name = "RAD_PER_S", default_value_t = Robot::default().max_angular_speed,
          help = robot::MAX_ANGULAR_SPEED.help("Largest turning rate"),
          value_parser = |s: &str| robot::MAX_ANGULAR_SPEED.parse(s))]
    pub(super) max_angular_speed: f64,
    #[arg(long, value_name = "RAD_PER_S2", default_value_t = Robot::default().max_angular_accel,
          help = robot::MAX_ANGULAR_ACCEL.help("Largest change of turning rate"),
          value_parser = |s: &str| robot::MAX_ANGULAR_ACCEL.parse(s))]
    pub(super) max_angular_accel: f64,
    #[arg(long, value_name = "S", default_value_t = Robot::default().control_period,
          help = robot::CONTROL_PERIOD.help("Controller period"),
          value_parser = |s: &str| robot::CONTROL_PERIOD.parse(s))]
    pub(super) control_period: f64,
    #[command(flatten)]
    pub(super) scale: ScaleArg,
}

/// Planning on traversal costs: nav2's inflation layer of the map's obstacles.
#[derive(Debug, Clone, Args)]
pub(super) struct CostArgs {
    /// Weigh distance against the cost of the cells passed: a move costs its length times
    /// 1 + W * (the mean of its ends' costs) / 252, the costs those of nav2's inflation
    /// layer for the robot (--robot-radius); 0 plans on distance alone. With it the map is
    /// grown by the robot's radius, A* runs, and the answer reports the path's cost
    /// integral and clearance.
    #[arg(long, value_name = "W", num_args = 0..=1, default_missing_value = "2",
          help = COST_WEIGHT.help("Weight of traversal costs against distance (2 when given alone, as Smac 2D's cost_travel_multiplier)"),
          value_parser = |s: &str| COST_WEIGHT.parse(s))]
    pub(super) cost_weight: Option<f64>,
    /// How far from obstacles costs reach, metres (nav2's inflation_radius).
    #[arg(long, value_name = "METRES", default_value_t = 0.55)]
    pub(super) inflation_radius: f64,
    /// How fast costs fall off away from the robot's radius, per metre (nav2's
    /// cost_scaling_factor).
    #[arg(long, value_name = "PER_METRE", default_value_t = 10.0)]
    pub(super) cost_scaling_factor: f64,
}

/// The cost weight `--cost-weight` defaults to when costs are asked for.
pub(crate) const DEFAULT_COST_WEIGHT: f64 = 2.0;

/// From no weight to costs a hundred times the distance.
pub(super) const COST_WEIGHT: Range = Range::new("cost weight", 0.0, 100.0, "");

impl CostArgs {
    /// The inflation for a robot of `radius` metres, checked.
    pub(super) fn inflation(&self, radius: f64) -> anyhow::Result<costmap::Inflation> {
        let inflation = costmap::Inflation {
            inscribed_radius: radius,
            inflation_radius: self.inflation_radius,
            cost_scaling_factor: self.cost_scaling_factor,
        };
        inflation.check().map_err(Usage::from)?;
        Ok(inflation)
    }
}

/// What a command does with the robot and cost options, which decides which of them act.
#[derive(Debug, Clone, Copy)]
pub(super) struct Acting {
    /// The path is smoothed (for `serve`: queries may ask for it).
    pub smooth: bool,
    /// The robot's run along it is simulated (for `serve`: queries may ask for it).
    pub track: bool,
    /// It plans on inflation costs (`--cost-weight`).
    pub costs: bool,
    /// It plans on a saved costmap as it is (`plan --costmap`).
    pub saved_costmap: bool,
}

impl Acting {
    /// Whether the map is grown by the robot's radius: for a smooth path, on costs, or
    /// because the radius was given (a robot of that size, not a point).
    pub(super) fn footprint(&self) -> bool {
        self.smooth || self.costs || super::given("robot_radius")
    }
}

/// Refuses an option the user gave that would not act with the others, naming what it
/// needs: an option either acts or is refused.
pub(super) fn refuse_idle(acting: Acting) -> Result<(), Usage> {
    let inflation = if acting.saved_costmap {
        Some("a saved costmap (--costmap) carries its own inflation")
    } else if !acting.costs {
        Some("it shapes the inflation costs, which only --cost-weight plans on: add --cost-weight")
    } else {
        None
    };
    let rules: [(&str, Option<&str>); 8] = [
        (
            "robot_radius",
            (acting.saved_costmap && !acting.smooth).then_some(
                "a saved costmap is planned on as it is (its inscribed cells are closed \
                 already); the radius acts there only with --smooth",
            ),
        ),
        (
            "max_curvature",
            (!acting.smooth).then_some("it shapes the smooth path: add --smooth"),
        ),
        ("speed", (!acting.track).then_some(TRACKING)),
        ("max_angular_speed", (!acting.track).then_some(TRACKING)),
        ("max_angular_accel", (!acting.track).then_some(TRACKING)),
        ("control_period", (!acting.track).then_some(TRACKING)),
        ("inflation_radius", inflation),
        ("cost_scaling_factor", inflation),
    ];
    match rules
        .into_iter()
        .find_map(|(id, why)| why.filter(|_| super::given(id)).map(|why| (id, why)))
    {
        Some((id, why)) => Err(Usage::Idle {
            option: format!("--{}", id.replace('_', "-")),
            why,
        }),
        None => Ok(()),
    }
}

/// Why a limit of the robot's run does nothing without one.
const TRACKING: &str = "it is a limit of the simulated robot's run: add --track";

/// How the planning map is made for these options, on a map of `resolution` metres a cell
/// whose file gives `map_costs`: for the robot's `footprint` (a smooth path, costs, or a
/// radius given), on nav2's inflation of the obstacles for it (raised to
/// the map's own costs) when costs are asked for, on the obstacles as they are otherwise.
pub(super) fn map_spec(
    robot: &RobotArgs,
    footprint: bool,
    costs: &CostArgs,
    map_costs: Option<CostLayer>,
    resolution: f64,
) -> anyhow::Result<MapSpec> {
    if !footprint && costs.cost_weight.is_none() {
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
pub(super) fn embedded_map(scale: &ScaleArg) -> LoadedMap {
    let grid = maps::default_map::default_map();
    let resolution = scale.resolution.unwrap_or(maps::rosmap::DEFAULT_RESOLUTION);
    let frame = maps::rosmap::MapFrame::at_origin(&grid, resolution);
    LoadedMap {
        grid,
        frame,
        costs: None,
        unknown: None,
        warnings: Vec::new(),
    }
}

/// `--resolution`, for maps that carry no scale.
#[derive(Debug, Clone, Args)]
pub(super) struct ScaleArg {
    /// Map scale, for maps that do not carry one (Moving AI maps, plain images; default
    /// 0.05). A map_server YAML map sets its own.
    #[arg(long, value_name = "M_PER_CELL",
          help = RESOLUTION.help("Map scale, metres per cell, for maps that carry none (Moving AI maps, plain images; default 0.05); a map_server YAML map sets its own"),
          value_parser = |s: &str| RESOLUTION.parse(s))]
    pub(super) resolution: Option<f64>,
}

impl RobotArgs {
    /// The robot on a map of `resolution` metres per cell.
    pub(super) fn robot(&self, resolution: f64) -> anyhow::Result<Robot> {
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
