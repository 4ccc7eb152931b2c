//! What `twinstar plan` prints and draws: the plan as text or JSON, and its picture.

use super::PictureArgs;
use costmap::Inflation;
use maps::rosmap::MapFrame;
use planner::{AnsweredBy, GroupStats, Planner, RobotPlan};
use search::costs::CostLayer;
use search::{Cell, Engine, Grid, Heuristic, MoveRules};
use smoothing::Robot;
use smoothing::pipeline::Outcome;
use std::path::Path;

/// A plan and what it was made with.
#[derive(Clone, Copy)]
pub(super) struct Report<'a> {
    pub planner: &'a dyn Planner,
    pub frame: &'a MapFrame,
    pub map_name: &'a str,
    pub start: Cell,
    pub goal: Cell,
    pub heuristic: Heuristic,
    pub plan: &'a RobotPlan,
    /// With --smooth.
    pub robot: Option<&'a Robot>,
    /// With costs: their weight, and the inflation they came from (`None` on a costmap
    /// read from a file).
    pub costs: Option<(f64, Option<Inflation>)>,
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
    /// Path cost in cells, and in metres; `null` without a path. With costs the cost is
    /// weighted (each move's length times 1 + W × cost / 252), and `cost_m` is it times
    /// the resolution: a weighted figure in metre units, not a length (`length_m` is).
    cost: Option<f64>,
    cost_m: Option<f64>,
    /// The path's length in metres; `null` without a path.
    length_m: Option<f64>,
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

impl<'a> Report<'a> {
    /// Prints the plan as JSON or as text.
    pub fn print(&self, json: bool) -> anyhow::Result<()> {
        match json {
            true => println!("{}", serde_json::to_string_pretty(&self.json())?),
            false => self.print_text(),
        }
        Ok(())
    }

    fn print_text(&self) {
        print_outcome(self);
        if let (Some(smoothed), Some(robot)) = (&self.plan.smoothed, self.robot) {
            print_smooth(smoothed, robot);
        }
        let Some(c) = self.costs_json() else {
            return;
        };
        println!(
            "costs       weight {}: length {:.3} m, cost integral {:.1}, clearance min {:.3} m, mean {:.3} m",
            c.weight,
            c.path.length_m,
            c.path.cost_integral,
            c.path.min_clearance_m,
            c.path.mean_clearance_m
        );
        if let Some(s) = self.plan.smoothed.as_ref().and_then(|s| s.costs) {
            let m = self.frame.resolution;
            println!(
                "            cost integral {:.1} on the grid path, {:.1} on its key points, {:.1} on the smooth path",
                s.grid_path * m,
                s.key_points * m,
                s.smooth * m
            );
        }
    }

    /// Draws the plan over `obstacles` (with the `unknown` cells, the map `grown` by the
    /// robot's radius and the cost `layer` when there are any) as `picture` asks.
    pub fn draw(
        &self,
        picture: &PictureArgs,
        obstacles: &Grid,
        unknown: Option<&[bool]>,
        grown: Option<&Grid>,
        layer: Option<&CostLayer>,
    ) -> anyhow::Result<()> {
        let (outcome, frame) = (&self.plan.outcome, self.frame);
        let (start, goal) = (self.start, self.goal);
        let name = Path::new(self.map_name)
            .file_name()
            .map_or(self.map_name.to_string(), |n| {
                n.to_string_lossy().into_owned()
            });
        let path = outcome.path.as_ref().map_or(&[][..], |p| &p.cells[..]);
        let title = match &outcome.path {
            Some(p) => format!(
                "{name}: {start} to {goal}, {}, {} nodes expanded",
                cost_text(p, frame.resolution, self.costs.is_some()),
                outcome.expansions
            ),
            None => format!("{name}: {start} to {goal}, no path"),
        };
        picture.write(&picture::Scene {
            title,
            obstacles,
            frame,
            unknown,
            grown,
            start,
            goal,
            path,
            explored: outcome.explored.as_ref(),
            smooth: self.plan.smoothed.as_ref(),
            robot: self.robot,
            costs: layer,
        })
    }

    /// The path on the cost layer, with the weight and the inflation.
    fn costs_json(&self) -> Option<CostsJson> {
        let (weight, inflation) = self.costs?;
        Some(CostsJson {
            weight,
            inflation_radius: inflation.map(|i| i.inflation_radius),
            cost_scaling_factor: inflation.map(|i| i.cost_scaling_factor),
            path: self.plan.on_costs?,
        })
    }

    /// The JSON form (schema in docs/manual.md).
    fn json(&self) -> PlanJson<'a> {
        let Report {
            planner,
            frame,
            start,
            goal,
            heuristic,
            ..
        } = *self;
        let outcome = &self.plan.outcome;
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
            map: self.map_name,
            frame: *frame,
            start_m: frame.cell_centre(start),
            goal_m: frame.cell_centre(goal),
            cost_m: outcome.path.as_ref().map(|p| p.cost * frame.resolution),
            length_m: outcome
                .path
                .as_ref()
                .map(|p| search::moves::path_length(&p.cells) * frame.resolution),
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
            robot: self.robot.copied(),
            smooth: self.plan.smoothed.as_ref(),
            costs: self.costs_json(),
        }
    }
}

/// A path's cost: its length in cells and metres, or on costs the weighted cost (which is
/// no length) and the path's length.
fn cost_text(path: &search::Path, resolution: f64, weighted: bool) -> String {
    if weighted {
        let length = search::moves::path_length(&path.cells);
        format!(
            "{:.6} weighted (length {length:.3} cells, {:.4} m)",
            path.cost,
            length * resolution
        )
    } else {
        format!(
            "{:.6} cells ({:.4} m at {resolution} m per cell)",
            path.cost,
            path.cost * resolution
        )
    }
}

/// The grid path, how it was found, and how long it took.
fn print_outcome(report: &Report<'_>) {
    let Report {
        planner,
        frame,
        start,
        goal,
        heuristic,
        ..
    } = *report;
    let outcome = &report.plan.outcome;
    let grid = planner.grid();
    let map = report.map_name;
    println!("map         {map} ({}x{})", grid.width(), grid.height());
    let [sx, sy] = frame.cell_centre(start);
    let [gx, gy] = frame.cell_centre(goal);
    println!("query       {start} -> {goal} (({sx:.3}, {sy:.3}) -> ({gx:.3}, {gy:.3}) m)");
    match &outcome.path {
        Some(path) => {
            let weighted = report.costs.is_some();
            println!(
                "cost        {}",
                cost_text(path, frame.resolution, weighted)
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

/// What smoothing and tracking made of the path.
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
