//! `twinstar plan`.

use super::{SearchArgs, parse_cell};
use crate::exit::Exit;
use anyhow::bail;
use clap::Args;
use coordinator::{GroupStats, PlanOutcome, PlanRequest, Planner};
use shared::default_map::{DEFAULT_GOAL, DEFAULT_MAP_NAME, DEFAULT_START, default_map};
use shared::movingai::read_map;
use shared::{Cell, Heuristic, MoveRules};
use std::path::PathBuf;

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
    let mut planner = args.search.planner(grid)?;
    let outcome = planner.plan(PlanRequest {
        start,
        goal,
        heuristic,
    })?;
    if args.json {
        let json = to_json(&*planner, &map_name, start, goal, heuristic, &outcome);
        println!("{}", serde_json::to_string_pretty(&json)?);
    } else {
        print_text(&*planner, &map_name, start, goal, heuristic, &outcome);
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
