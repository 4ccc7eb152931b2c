//! `twinstar plan`.

use super::{RobotArgs, SearchArgs, parse_cell};
use crate::exit::Exit;
use anyhow::Context;
use anyhow::bail;
use clap::Args;
use coordinator::{GroupStats, PlanOutcome, PlanRequest, Planner};
use shared::default_map::{DEFAULT_GOAL, DEFAULT_MAP_NAME, DEFAULT_START, default_map};
use shared::movingai::read_map;
use shared::{Cell, Heuristic, MoveRules};
use std::path::PathBuf;
use tracker::pipeline::Outcome;
use tracker::robot::Robot;

#[derive(Debug, Args)]
pub struct PlanArgs {
    /// Moving AI `.map` file; without it the embedded warehouse map is used.
    #[arg(long, requires_all = ["start", "goal"])]
    map: Option<PathBuf>,
    /// Start cell X,Y (column, row; 0,0 is the top left). Defaults only on the embedded map.
    #[arg(long, value_parser = parse_cell)]
    start: Option<Cell>,
    /// Goal cell X,Y.
    #[arg(long, value_parser = parse_cell)]
    goal: Option<Cell>,
    #[command(flatten)]
    search: SearchArgs,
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
    found: bool,
    /// Path cost in cells; `null` without a path.
    cost: Option<f64>,
    /// The cost is provably optimal (admissible heuristic).
    optimal: bool,
    path: Vec<[u32; 2]>,
    path_cells: usize,
    expansions: u64,
    time_ms: f64,
    /// How the group's two sides shared the work (`null` in inproc mode).
    group: Option<GroupStats>,
    /// With --smooth: the robot, and what smoothing and tracking made of the path.
    robot: Option<Robot>,
    smooth: Option<&'a Outcome>,
}

pub fn run(args: PlanArgs) -> anyhow::Result<Exit> {
    let (grid, map_name, start, goal) = match &args.map {
        Some(path) => {
            // clap enforces both with --map.
            let (Some(start), Some(goal)) = (args.start, args.goal) else {
                bail!("--start and --goal are required with --map");
            };
            (read_map(path)?, path.display().to_string(), start, goal)
        }
        None => (
            default_map(),
            DEFAULT_MAP_NAME.to_string(),
            args.start.unwrap_or(DEFAULT_START),
            args.goal.unwrap_or(DEFAULT_GOAL),
        ),
    };
    let heuristic = args.search.heuristic();
    // A bad query is refused before any worker is started for it.
    grid.check_query(start, goal)?;
    let smoothing = args.smooth || args.track;
    let robot = args.robot.robot()?;
    let obstacles = grid.clone();
    let grid = if smoothing {
        // The robot's centre must keep its radius from every obstacle.
        let inflated = tracker::clearance::inflate(&grid, robot.radius_cells());
        inflated.check_query(start, goal).with_context(|| {
            format!(
                "the robot (radius {} m, {:.2} cells) does not fit at the start or the goal",
                robot.radius,
                robot.radius_cells()
            )
        })?;
        inflated
    } else {
        grid
    };
    let mut planner = args.search.planner(grid)?;
    let outcome = planner.plan(PlanRequest {
        start,
        goal,
        heuristic,
    })?;
    let smoothed = match (&outcome.path, smoothing) {
        (Some(path), true) => Some(planner.smooth(&obstacles, &path.cells, &robot, args.track)?),
        _ => None,
    };
    if args.json {
        let mut json = to_json(&*planner, &map_name, start, goal, heuristic, &outcome);
        json.robot = smoothing.then_some(robot);
        json.smooth = smoothed.as_ref();
        println!("{}", serde_json::to_string_pretty(&json)?);
    } else {
        print_text(&*planner, &map_name, start, goal, heuristic, &outcome);
        if let Some(smoothed) = &smoothed {
            print_smooth(smoothed, &robot);
        }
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

fn to_json<'a>(
    planner: &dyn Planner,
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
    PlanJson {
        map,
        width: planner.grid().width(),
        height: planner.grid().height(),
        start: [start.x, start.y],
        goal: [goal.x, goal.y],
        heuristic,
        moves: planner.rules(),
        mode: planner.mode(),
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
    }
}

fn print_text(
    planner: &dyn Planner,
    map: &str,
    start: Cell,
    goal: Cell,
    heuristic: Heuristic,
    outcome: &PlanOutcome,
) {
    let grid = planner.grid();
    println!("map         {map} ({}x{})", grid.width(), grid.height());
    println!("query       {start} -> {goal}");
    match &outcome.path {
        Some(path) => {
            println!("cost        {:.6} cells", path.cost);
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
    println!(
        "time        {:.3} ms ({})",
        outcome.elapsed.as_secs_f64() * 1e3,
        planner.mode()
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
