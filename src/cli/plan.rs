//! `twinstar plan`.

use super::plan_report::Report;
use super::{
    Acting, CostArgs, DEFAULT_COST_WEIGHT, PictureArgs, Queries, RobotArgs, SearchArgs, UnknownArg,
    embedded_map, load_map, parse_cell, parse_point, refuse_idle,
};
use crate::exit::Exit;
use anyhow::Context;
use clap::{ArgGroup, Args};
use costmap::{CostGrid, Inflation, split_costmap};
use maps::costmap_image::read_costmap;
use maps::default_map::{DEFAULT_GOAL, DEFAULT_MAP_NAME, DEFAULT_START};
use maps::rosmap::{LoadedMap, MapFrame};
use planner::ends::Ends;
use planner::planning_map::PlanningMap;
use planner::{Finish, OnCosts, PlanRequest, RobotPlan, Settings, plan_for_robot};
use search::{Cell, QueryError};
use std::path::PathBuf;

#[derive(Debug, Args)]
#[command(group(ArgGroup::new("start_any").args(["start", "start_m"])))]
#[command(group(ArgGroup::new("goal_any").args(["goal", "goal_m"])))]
pub struct PlanArgs {
    /// The map: Moving AI `.map`, map_server `.yaml` (with its PGM/PNG image), or a plain
    /// `.png`/`.pgm` image (at --resolution). Without it the embedded warehouse map is used.
    #[arg(long, requires_all = ["start_any", "goal_any"])]
    map: Option<PathBuf>,
    /// A costmap saved by nav2 (`map_saver_cli -t <costmap topic> --mode scale`: a
    /// map_server YAML file and its image), planned on as it is: its lethal and inscribed
    /// cells are closed to the robot's centre, and its costs weigh the moves (--cost-weight,
    /// default 2). The map is not grown again or inflated.
    #[arg(long, conflicts_with = "map", requires_all = ["start_any", "goal_any"])]
    costmap: Option<PathBuf>,
    /// What unknown cells of a map_server map or image are.
    #[arg(long, value_enum, default_value_t = UnknownArg::Blocked)]
    unknown: UnknownArg,
    /// Start cell X,Y (column, row; 0,0 is the top left). Defaults only on the embedded map.
    #[arg(long, value_parser = parse_cell)]
    start: Option<Cell>,
    /// Goal cell X,Y.
    #[arg(long, value_parser = parse_cell)]
    goal: Option<Cell>,
    /// Start X,Y in metres in the map frame (the cell containing it).
    #[arg(long, value_name = "X,Y", value_parser = parse_point, allow_hyphen_values = true)]
    start_m: Option<[f64; 2]>,
    /// Goal X,Y in metres in the map frame.
    #[arg(long, value_name = "X,Y", value_parser = parse_point, allow_hyphen_values = true)]
    goal_m: Option<[f64; 2]>,
    #[command(flatten)]
    pub(super) search: SearchArgs,
    /// Smooth the path for the robot: plan on the map grown by the robot's radius, reduce the
    /// path to key points, join them with polar-polynomial corners.
    #[arg(long)]
    smooth: bool,
    /// Also simulate the robot following the smooth path and the key-point polyline
    /// (implies --smooth).
    #[arg(long)]
    track: bool,
    #[command(flatten)]
    robot: RobotArgs,
    #[command(flatten)]
    costs: CostArgs,
    #[command(flatten)]
    picture: PictureArgs,
    /// Print the result as JSON (schema in docs/manual.md).
    #[arg(long)]
    json: bool,
}

/// `twinstar demo`: the main job on the embedded map, with the process group.
#[derive(Debug, Args)]
pub struct DemoArgs {
    #[command(flatten)]
    pub(super) search: SearchArgs,
    #[command(flatten)]
    robot: RobotArgs,
    #[command(flatten)]
    costs: CostArgs,
    #[command(flatten)]
    picture: PictureArgs,
}

/// Where the demo's picture goes unless --svg or --png says otherwise.
const DEMO_PICTURE: &str = "twinstar-demo.png";

pub fn demo(args: DemoArgs) -> anyhow::Result<Exit> {
    let mut picture = args.picture;
    if !picture.wanted() {
        picture.png = Some(PathBuf::from(DEMO_PICTURE));
    }
    let acting = Acting {
        smooth: true,
        track: true,
        costs: args.costs.cost_weight.is_some(),
        saved_costmap: false,
    };
    refuse_idle(acting)?;
    let job = Job {
        map: embedded_map(&args.robot.scale),
        costmap: None,
        map_name: DEFAULT_MAP_NAME.to_string(),
        start: DEFAULT_START,
        goal: DEFAULT_GOAL,
        smoothing: true,
        track: true,
        footprint: true,
        metres: [None, None],
        json: false,
    };
    let options = Options {
        search: &args.search,
        robot: &args.robot,
        costs: &args.costs,
        picture: &picture,
    };
    let exit = execute(job, options)?;
    for path in [&picture.svg, &picture.png].into_iter().flatten() {
        println!(
            "picture     {} (explored cells, paths, curvature and tracking error)",
            path.display()
        );
    }
    Ok(exit)
}

/// One plan to make, its map loaded and its query resolved to cells.
struct Job {
    /// The obstacles (a costmap's lethal cells), and the costs the map file gives.
    map: LoadedMap,
    /// A costmap read from a file, which is planned on as it is.
    costmap: Option<CostGrid>,
    map_name: String,
    start: Cell,
    goal: Cell,
    smoothing: bool,
    track: bool,
    /// The map is grown by the robot's radius ([`Acting::footprint`]).
    footprint: bool,
    /// The start and the goal as given in metres, if so (refusals say them so).
    metres: [Option<[f64; 2]>; 2],
    json: bool,
}

impl Job {
    /// What a refusal of the query's ends can tell of this map, for a robot of `robot_radius`
    /// metres (`None`: the map as it is).
    fn ends(&self, robot_radius: Option<f64>) -> Ends<'_> {
        Ends {
            obstacles: &self.map.grid,
            unknown: self.map.unknown.as_deref(),
            robot_radius,
            metres: self.metres,
        }
    }
}

pub fn run(args: PlanArgs) -> anyhow::Result<Exit> {
    let acting = Acting {
        smooth: args.smooth || args.track,
        track: args.track,
        costs: args.costs.cost_weight.is_some() || args.costmap.is_some(),
        saved_costmap: args.costmap.is_some(),
    };
    refuse_idle(acting)?;
    let (map, costmap, map_name) = read_plan_map(&args)?;
    let embedded = args.map.is_none() && args.costmap.is_none();
    let start = query_cell(
        &map.frame,
        "start",
        args.start,
        args.start_m,
        embedded.then_some(DEFAULT_START),
    )?;
    let goal = query_cell(
        &map.frame,
        "goal",
        args.goal,
        args.goal_m,
        embedded.then_some(DEFAULT_GOAL),
    )?;
    let job = Job {
        map,
        costmap,
        map_name,
        start,
        goal,
        smoothing: acting.smooth,
        track: acting.track,
        footprint: acting.footprint(),
        metres: [args.start_m, args.goal_m],
        json: args.json,
    };
    let options = Options {
        search: &args.search,
        robot: &args.robot,
        costs: &args.costs,
        picture: &args.picture,
    };
    execute(job, options)
}

/// Warns when the smooth path is not one the robot can follow.
fn warn_if_invalid(plan: &RobotPlan) {
    if plan.smoothed.as_ref().is_some_and(|s| !s.smooth.valid) {
        eprintln!(
            "twinstar: warning: the smooth path breaks a limit or collides at a corner \
             (see the corners marked sharp); follow the key-point path instead"
        );
    }
}

/// The map `plan` is given: a map file, a saved costmap (its lethal cells as the obstacles,
/// and the costmap itself), or the embedded map; with its name.
fn read_plan_map(args: &PlanArgs) -> anyhow::Result<(LoadedMap, Option<CostGrid>, String)> {
    let Some(path) = args.costmap.as_ref() else {
        return Ok(match &args.map {
            Some(path) => {
                let map = load_map(path, args.unknown, args.robot.scale.resolution)?;
                (map, None, path.display().to_string())
            }
            None => (
                embedded_map(&args.robot.scale),
                None,
                DEFAULT_MAP_NAME.to_string(),
            ),
        });
    };
    let saved = read_costmap(path)?;
    let (width, height) = (saved.frame.width, saved.frame.height);
    let unknown_free = matches!(args.unknown, UnknownArg::Free);
    let split = split_costmap(width, height, &saved.values, unknown_free)
        .with_context(|| path.display().to_string())?;
    let map = LoadedMap {
        grid: split.obstacles.clone(),
        frame: saved.frame,
        costs: None,
        unknown: None,
        warnings: saved.warnings,
    };
    super::warn_of(&map);
    Ok((map, Some(split), path.display().to_string()))
}

/// The options every plan is made with.
#[derive(Clone, Copy)]
struct Options<'a> {
    search: &'a SearchArgs,
    robot: &'a RobotArgs,
    costs: &'a CostArgs,
    picture: &'a PictureArgs,
}

fn execute(mut job: Job, options: Options<'_>) -> anyhow::Result<Exit> {
    let Settings {
        heuristic,
        engine,
        time_limit,
    } = options.search.settings(Queries::One)?;
    // A bad query is refused before any worker is started for it, saying what closes it.
    let (start, goal) = (job.start, job.goal);
    job.ends(None).check(&job.map.grid, start, goal)?;
    let saved_costmap = job.costmap.is_some();
    let JobMap {
        planning: map,
        inflation,
        distances,
    } = job_map(&mut job, options)?;
    let (obstacles, frame) = (&job.map.grid, &job.map.frame);
    let robot = options.robot.robot(frame.resolution)?;
    let for_robot = job.footprint || map.weight.is_some();
    if for_robot {
        let radius = (!saved_costmap).then_some(robot.radius);
        job.ends(radius).check(&map.grid, start, goal)?;
    }
    let (layer, weight) = (map.costs, map.weight);
    let search = options.search;
    let mut planner =
        search.planner_on_costs(map.grid, Queries::One, layer.as_ref().zip(weight))?;
    // Under costs a picture shows the cost gradient instead of the explored cells.
    let explored = options.picture.wanted() && layer.is_none();
    let request = PlanRequest {
        start,
        goal,
        heuristic,
        engine,
        explored,
        time_limit,
    };
    let finish = Finish {
        obstacles,
        resolution: frame.resolution,
        smooth: job.smoothing.then_some((&robot, job.track)),
        costs: (layer.as_ref().zip(distances.as_deref()))
            .map(|(layer, distances)| OnCosts { layer, distances }),
    };
    let plan = plan_for_robot(&mut *planner, request, finish)?;
    let report = Report {
        planner: &*planner,
        frame,
        map_name: &job.map_name,
        start,
        goal,
        heuristic,
        plan: &plan,
        robot: job.footprint.then_some(&robot),
        costs: weight.map(|weight| (weight, inflation)),
    };
    report.print(job.json)?;
    if options.picture.wanted() {
        let grown = for_robot.then(|| planner.grid());
        let unknown = job.map.unknown.as_deref();
        report.draw(options.picture, obstacles, unknown, grown, layer.as_ref())?;
    }
    warn_if_invalid(&plan);
    Ok(match plan.outcome.path {
        Some(_) => Exit::Success,
        None => Exit::NoPath,
    })
}

/// What a job plans on.
struct JobMap {
    planning: PlanningMap,
    /// The inflation its costs came from (none on a saved costmap).
    inflation: Option<Inflation>,
    /// With costs: each cell's distance to the obstacles, computed once for the inflation
    /// and the path's clearance.
    distances: Option<Vec<f64>>,
}

/// The map the job plans on: a saved costmap as it is, or the map the options make of the
/// obstacles. The costmap and the map file's costs are taken out of the job.
fn job_map(job: &mut Job, options: Options<'_>) -> anyhow::Result<JobMap> {
    let obstacles = &job.map.grid;
    if let Some(split) = job.costmap.take() {
        let weight = options.costs.cost_weight.unwrap_or(DEFAULT_COST_WEIGHT);
        return Ok(JobMap {
            planning: PlanningMap::saved_costmap(split.planning, split.costs, weight),
            inflation: None,
            distances: Some(costmap::obstacle_distances(obstacles)),
        });
    }
    let (map_costs, resolution) = (job.map.costs.take(), job.map.frame.resolution);
    let spec = super::map_spec(
        options.robot,
        job.footprint,
        options.costs,
        map_costs,
        resolution,
    )?;
    let distances = spec
        .costs
        .is_some()
        .then(|| costmap::obstacle_distances(obstacles));
    let on = distances.as_deref().unwrap_or_default();
    let planning = spec.build_on_distances(obstacles, on);
    Ok(JobMap {
        planning: planning.map_err(crate::exit::Usage::from)?,
        inflation: spec.costs.map(|costs| costs.sources.inflation),
        distances,
    })
}

/// The query cell from `--start`/`--goal` or their metric forms, or the embedded map's
/// default.
fn query_cell(
    frame: &MapFrame,
    which: &'static str,
    cell: Option<Cell>,
    metres: Option<[f64; 2]>,
    default: Option<Cell>,
) -> anyhow::Result<Cell> {
    match (cell, metres, default) {
        (Some(cell), _, _) => Ok(cell),
        (None, Some([x, y]), _) => frame.cell_at([x, y]).ok_or_else(|| {
            let low = frame.to_world(0.0, f64::from(frame.height));
            let high = frame.to_world(f64::from(frame.width), 0.0);
            QueryError::OutsideFrame {
                which,
                x,
                y,
                low,
                high,
            }
            .into()
        }),
        (None, None, Some(cell)) => Ok(cell),
        // clap asks for one of the two with --map.
        (None, None, None) => anyhow::bail!("--{which} X,Y or --{which}-m X,Y is required"),
    }
}
