//! `twinstar plan`.

use super::{
    CostArgs, DEFAULT_COST_WEIGHT, PictureArgs, Queries, RobotArgs, SearchArgs, UnknownArg,
    load_map, parse_cell, parse_point,
};
use crate::exit::Exit;
use anyhow::Context;
use clap::{ArgGroup, Args};
use costmap::{CostGrid, split_costmap};
use maps::costmap_image::read_costmap;
use maps::default_map::{DEFAULT_GOAL, DEFAULT_MAP_NAME, DEFAULT_START, default_map};
use maps::rosmap::{DEFAULT_RESOLUTION, LoadedMap, MapFrame};
use planner::Settings;
use planner::planning_map::PlanningMap;
use planner::{AnsweredBy, GroupStats, PlanOutcome, PlanRequest, Planner};
use search::{Cell, Engine, Heuristic, MoveRules, QueryError};
use smoothing::pipeline::Outcome;
use smoothing::robot::Robot;
use std::path::{Path, PathBuf};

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
    /// Print the result as JSON (schema in the README).
    #[arg(long)]
    json: bool,
}

/// The JSON form of a plan.
#[derive(Debug, serde::Serialize)]
struct PlanJson<'a> {
    map: &'a str,
    width: u32,
    height: u32,
    start: [u32; 2],
    goal: [u32; 2],
    heuristic: Heuristic,
    moves: MoveRules,
    mode: &'static str,
    /// The engine that ran (`astar` where jump point search does not apply).
    engine: Engine,
    /// Who searched: `in_process`, the group's `coordinator` (a query within its inline
    /// budget) or a `pair` of workers.
    answered_by: AnsweredBy,
    found: bool,
    /// Where the map lies in the world (metres, radians).
    frame: MapFrame,
    /// Centres of the start and goal cells in metres.
    start_m: [f64; 2],
    goal_m: [f64; 2],
    /// Path cost in cells, and in metres; `null` without a path.
    cost: Option<f64>,
    cost_m: Option<f64>,
    /// The cost is provably optimal (admissible heuristic).
    optimal: bool,
    path: Vec<[u32; 2]>,
    /// The path's cell centres in metres.
    path_m: Vec<[f64; 2]>,
    path_cells: usize,
    expansions: u64,
    time_ms: f64,
    /// How the group's two sides shared the work (`null` unless a pair answered).
    group: Option<GroupStats>,
    /// With --smooth: the robot, and what smoothing and tracking made of the path.
    robot: Option<Robot>,
    smooth: Option<&'a Outcome>,
    /// With --cost-weight: the weight, and the path's figures on the cost layer.
    costs: Option<CostsJson>,
}

/// The path on the cost layer.
#[derive(Debug, serde::Serialize)]
struct CostsJson {
    weight: f64,
    /// The inflation's parameters (`null` on a costmap read from a file).
    inflation_radius: Option<f64>,
    cost_scaling_factor: Option<f64>,
    #[serde(flatten)]
    path: costmap::PathCosts,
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
    let grid = default_map();
    let resolution = args.robot.scale.resolution.unwrap_or(DEFAULT_RESOLUTION);
    let frame = MapFrame::at_origin(&grid, resolution);
    let mut picture = args.picture;
    if !picture.wanted() {
        picture.png = Some(PathBuf::from(DEMO_PICTURE));
    }
    let exit = execute(
        Job {
            map: LoadedMap {
                grid,
                frame,
                costs: None,
                unknown: None,
            },
            costmap: None,
            map_name: DEFAULT_MAP_NAME.to_string(),
            start: DEFAULT_START,
            goal: DEFAULT_GOAL,
            smoothing: true,
            track: true,
            json: false,
        },
        &args.search,
        &args.robot,
        &args.costs,
        &picture,
    )?;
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
    json: bool,
}

pub fn run(args: PlanArgs) -> anyhow::Result<Exit> {
    let mut costmap = None;
    let (map, map_name) = match (&args.map, &args.costmap) {
        (Some(path), _) => (
            load_map(path, args.unknown, args.robot.scale.resolution)?,
            path.display().to_string(),
        ),
        (None, Some(path)) => {
            let saved = read_costmap(path)?;
            let (width, height) = (saved.frame.width, saved.frame.height);
            let split = split_costmap(
                width,
                height,
                &saved.values,
                matches!(args.unknown, UnknownArg::Free),
            )
            .with_context(|| path.display().to_string())?;
            let map = LoadedMap {
                grid: split.obstacles.clone(),
                frame: saved.frame,
                costs: None,
                unknown: None,
            };
            costmap = Some(split);
            (map, path.display().to_string())
        }
        (None, None) => {
            let grid = default_map();
            let resolution = args.robot.scale.resolution.unwrap_or(DEFAULT_RESOLUTION);
            let frame = MapFrame::at_origin(&grid, resolution);
            let map = LoadedMap {
                grid,
                frame,
                costs: None,
                unknown: None,
            };
            (map, DEFAULT_MAP_NAME.to_string())
        }
    };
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
        smoothing: args.smooth || args.track,
        track: args.track,
        json: args.json,
    };
    execute(job, &args.search, &args.robot, &args.costs, &args.picture)
}

fn execute(
    job: Job,
    search: &SearchArgs,
    robot_args: &RobotArgs,
    cost_args: &CostArgs,
    picture: &PictureArgs,
) -> anyhow::Result<Exit> {
    let Job {
        map,
        costmap,
        map_name,
        start,
        goal,
        smoothing,
        track,
        json,
    } = job;
    let LoadedMap {
        grid: obstacles,
        frame,
        costs: map_costs,
        unknown,
    } = map;
    let Settings { heuristic, engine } = search.settings(Queries::One)?;
    // A bad query is refused before any worker is started for it.
    obstacles.check_query(start, goal)?;
    let robot = robot_args.robot(frame.resolution)?;
    let (map, inflation) = match costmap {
        Some(split) => {
            let weight = cost_args.cost_weight.unwrap_or(DEFAULT_COST_WEIGHT);
            let map = PlanningMap::saved_costmap(split.planning, split.costs, weight);
            (map, None)
        }
        None => {
            let spec = super::map_spec(
                robot_args,
                smoothing,
                cost_args,
                map_costs,
                frame.resolution,
            )?;
            let map = spec.build(&obstacles).map_err(crate::exit::Usage::from)?;
            (map, spec.costs.map(|costs| costs.sources.inflation))
        }
    };
    let for_robot = smoothing || map.weight.is_some();
    if for_robot {
        map.grid.check_query(start, goal).with_context(|| {
            format!(
                "the robot (radius {} m, {:.2} cells) does not fit at the start or the goal",
                robot.radius,
                robot.radius_cells()
            )
        })?;
    }
    let costs = map.costs.as_ref().zip(map.weight);
    let mut planner = search.planner_on_costs(map.grid, Queries::One, costs)?;
    let outcome = planner.plan(PlanRequest {
        start,
        goal,
        heuristic,
        engine,
        // Under costs a picture shows the cost gradient instead of the explored cells.
        explored: picture.wanted() && costs.is_none(),
    })?;
    let smoothed = match (&outcome.path, smoothing) {
        (Some(path), true) => {
            let layer = costs.map(|(layer, _)| layer);
            Some(planner.smooth(&obstacles, &path.cells, &robot, track, layer)?)
        }
        _ => None,
    };
    let on_costs = match (costs, &outcome.path) {
        (Some((layer, weight)), Some(path)) => {
            let distances = costmap::obstacle_distances(&obstacles);
            let figures = costmap::path_costs(&path.cells, layer, &distances, frame.resolution);
            Some(CostsJson {
                weight,
                inflation_radius: inflation.map(|i| i.inflation_radius),
                cost_scaling_factor: inflation.map(|i| i.cost_scaling_factor),
                path: figures,
            })
        }
        _ => None,
    };
    if json {
        let mut json = to_json(
            &*planner, &frame, &map_name, start, goal, heuristic, &outcome,
        );
        json.robot = smoothing.then_some(robot);
        json.smooth = smoothed.as_ref();
        json.costs = on_costs;
        println!("{}", serde_json::to_string_pretty(&json)?);
    } else {
        print_text(
            &*planner, &frame, &map_name, start, goal, heuristic, &outcome,
        );
        if let Some(smoothed) = &smoothed {
            print_smooth(smoothed, &robot);
        }
        if let Some(c) = &on_costs {
            println!(
                "costs       weight {}: length {:.3} m, cost integral {:.1}, clearance min {:.3} m, mean {:.3} m",
                c.weight,
                c.path.length_m,
                c.path.cost_integral,
                c.path.min_clearance_m,
                c.path.mean_clearance_m
            );
            if let Some(s) = smoothed.as_ref().and_then(|s| s.costs) {
                let m = frame.resolution;
                println!(
                    "            cost integral {:.1} on the grid path, {:.1} on its key points, {:.1} on the smooth path",
                    s.grid_path * m,
                    s.key_points * m,
                    s.smooth * m
                );
            }
        }
    }
    if picture.wanted() {
        let name = Path::new(&map_name)
            .file_name()
            .map_or(map_name.clone(), |n| n.to_string_lossy().into_owned());
        let path = outcome.path.as_ref().map_or(&[][..], |p| &p.cells[..]);
        let title = match &outcome.path {
            Some(p) => format!(
                "{name}: {start} to {goal}, cost {:.3} cells ({:.3} m), {} nodes expanded",
                p.cost,
                p.cost * frame.resolution,
                outcome.expansions
            ),
            None => format!("{name}: {start} to {goal}, no path"),
        };
        picture.write(&picture::Scene {
            title,
            obstacles: &obstacles,
            frame: &frame,
            unknown: unknown.as_deref(),
            grown: for_robot.then(|| planner.grid()),
            start,
            goal,
            path,
            explored: outcome.explored.as_ref(),
            smooth: smoothed.as_ref(),
            robot: smoothing.then_some(&robot),
            costs: costs.map(|(layer, _)| layer),
        })?;
    }
    if let Some(smoothed) = &smoothed
        && !smoothed.smooth.valid
    {
        eprintln!(
            "twinstar: warning: the smooth path breaks a limit or collides at a corner \
             (see the corners marked sharp); follow the key-point path instead"
        );
    }
    Ok(if outcome.path.is_some() {
        Exit::Success
    } else {
        Exit::NoPath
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

fn to_json<'a>(
    planner: &dyn Planner,
    frame: &MapFrame,
    map: &'a str,
    start: Cell,
    goal: Cell,
    heuristic: Heuristic,
    outcome: &PlanOutcome,
) -> PlanJson<'a> {
    let path: Vec<[u32; 2]> = outcome
        .path
        .iter()
        .flat_map(|p| p.cells.iter().map(|c| [c.x, c.y]))
        .collect();
    let path_m = outcome
        .path
        .iter()
        .flat_map(|p| p.cells.iter().map(|&c| frame.cell_centre(c)))
        .collect();
    PlanJson {
        map,
        frame: *frame,
        start_m: frame.cell_centre(start),
        goal_m: frame.cell_centre(goal),
        cost_m: outcome.path.as_ref().map(|p| p.cost * frame.resolution),
        path_m,
        width: planner.grid().width(),
        height: planner.grid().height(),
        start: [start.x, start.y],
        goal: [goal.x, goal.y],
        heuristic,
        moves: planner.rules(),
        mode: planner.mode(),
        engine: outcome.engine,
        answered_by: outcome.answered_by,
        found: outcome.path.is_some(),
        cost: outcome.path.as_ref().map(|p| p.cost),
        optimal: outcome.optimal,
        path_cells: path.len(),
        path,
        expansions: outcome.expansions,
        time_ms: outcome.elapsed.as_secs_f64() * 1e3,
        group: outcome.group,
        robot: None,
        smooth: None,
        costs: None,
    }
}

fn print_text(
    planner: &dyn Planner,
    frame: &MapFrame,
    map: &str,
    start: Cell,
    goal: Cell,
    heuristic: Heuristic,
    outcome: &PlanOutcome,
) {
    let grid = planner.grid();
    println!("map         {map} ({}x{})", grid.width(), grid.height());
    let [sx, sy] = frame.cell_centre(start);
    let [gx, gy] = frame.cell_centre(goal);
    println!("query       {start} -> {goal} (({sx:.3}, {sy:.3}) -> ({gx:.3}, {gy:.3}) m)");
    match &outcome.path {
        Some(path) => {
            println!(
                "cost        {:.6} cells ({:.4} m at {} m per cell)",
                path.cost,
                path.cost * frame.resolution,
                frame.resolution
            );
            println!("path        {} cells", path.cells.len());
        }
        None => println!("no path     the goal cannot be reached from the start"),
    }
    match &outcome.group {
        Some(g) => println!(
            "expanded    {} nodes (forward {}, backward {}; {} messages)",
            outcome.expansions, g.expansions_fwd, g.expansions_bwd, g.messages
        ),
        None => println!("expanded    {} nodes", outcome.expansions),
    }
    if outcome.engine.is_jump_point_search() {
        println!(
            "engine      {} (the nodes expanded are jump points)",
            outcome.engine
        );
    }
    let by = match outcome.answered_by {
        AnsweredBy::Coordinator => ", answered by the coordinator",
        AnsweredBy::InProcess | AnsweredBy::Pair => "",
    };
    println!(
        "time        {:.3} ms ({}, {}{by})",
        outcome.elapsed.as_secs_f64() * 1e3,
        planner.mode(),
        outcome.engine
    );
    if outcome.optimal {
        println!("heuristic   {heuristic} (admissible: the cost is optimal)");
    } else {
        println!(
            "heuristic   {heuristic} (overestimates diagonal moves: the cost may not be optimal)"
        );
    }
}

fn print_smooth(outcome: &Outcome, robot: &Robot) {
    let s = &outcome.smooth;
    let m = robot.resolution;
    println!(
        "smooth      {} key points, {} corners, length {:.3} cells ({:.3} m; key-point polyline {:.3})",
        outcome.key_points.len(),
        s.corners.len(),
        s.length,
        s.length * m,
        s.length_polyline
    );
    println!(
        "curvature   peak {:.4} /cell ({:.3} /m, limit {:.3} /m), largest jump at a joint {:.2e}",
        s.peak_curvature,
        s.peak_curvature / m,
        robot.max_curvature,
        s.max_curvature_jump
    );
    println!(
        "clearance   {:.3} cells from the nearest obstacle (robot radius {:.3}); {}",
        s.min_clearance,
        robot.radius_cells(),
        if s.valid { "valid" } else { "NOT valid" }
    );
    for (name, run) in [
        ("smooth", &outcome.tracking),
        ("polyline", &outcome.tracking_polyline),
    ] {
        if let Some(run) = run {
            let time = run
                .time_to_goal
                .map_or("not reached".to_string(), |t| format!("{t:.1} s"));
            println!(
                "tracking    {name:8} cross-track RMS {:.4} m, max {:.4} m; heading error max {:.1} deg; goal {time}",
                run.cross_track_rms * m,
                run.cross_track_max * m,
                run.heading_error_max.to_degrees()
            );
        }
    }
}
