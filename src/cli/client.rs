//! `twinstar client`: the service of a running `twinstar serve --name NAME`, from the shell.

use super::parse_point;
use crate::exit::Exit;
use clap::{Args, Subcommand, ValueEnum};
use std::time::Duration;
use twinstar_client::{
    Answer, CellState, Client, ClientError, EngineChoice, HeuristicChoice, MapPatch, Query, Status,
};

#[derive(Debug, Args)]
pub struct ClientArgs {
    #[command(subcommand)]
    command: ClientCommand,
}

#[derive(Debug, Subcommand)]
enum ClientCommand {
    /// Plan one path and print the answer as JSON.
    Plan(PlanArgs),
    /// Set a rectangle of the server's map free or blocked, as a new map version.
    Map(MapArgs),
    /// Print the server's status as JSON: its map, its map version, the last patch refused.
    Status(Server),
    /// Run a scenario file's queries through the server: every answer checked against the
    /// published optimum, latency as this client sees it.
    Bench(super::client_bench::BenchArgs),
    /// Print the layout of the service's payloads and codes as JSON (what other languages'
    /// clients are checked against).
    Layout,
}

#[derive(Debug, Args)]
pub(super) struct Server {
    /// The server's name (`twinstar serve --name NAME`).
    #[arg(long)]
    name: String,
    /// How long to wait for the server, in milliseconds.
    #[arg(long, default_value_t = 5000)]
    timeout_ms: u64,
}

impl Server {
    pub(super) fn client(&self) -> Result<Client, ClientError> {
        Ok(Client::new(&self.name)?.with_timeout(Duration::from_millis(self.timeout_ms)))
    }
}

#[derive(Debug, Args)]
struct PlanArgs {
    #[command(flatten)]
    server: Server,
    /// Start X,Y: a cell (column, row), or metres in the map frame with --metres.
    #[arg(long, value_parser = parse_point, allow_hyphen_values = true)]
    start: [f64; 2],
    /// Goal X,Y.
    #[arg(long, value_parser = parse_point, allow_hyphen_values = true)]
    goal: [f64; 2],
    /// Start and goal are metres in the map frame.
    #[arg(long)]
    metres: bool,
    /// The engine; the server's without it.
    #[arg(long, value_parser = super::engine_arg())]
    engine: Option<search::Engine>,
    /// The heuristic; the server's without it.
    #[arg(long, value_parser = super::heuristic_arg())]
    heuristic: Option<search::Heuristic>,
    /// Also the smooth path (a server started with `serve --smooth`), in the map frame.
    #[arg(long)]
    smooth: bool,
    /// Also the robot's simulated run along the smooth path (implies --smooth).
    #[arg(long)]
    track: bool,
    #[arg(long, value_name = "S",
          help = planner::MAX_PLANNING_TIME.help("Most time the server may take, at most its own \
                 --max-planning-time (the server's without it); past it exit 9"),
          value_parser = |s: &str| planner::MAX_PLANNING_TIME.parse(s))]
    max_planning_time: Option<f64>,
}

#[derive(Debug, Args)]
struct MapArgs {
    #[command(flatten)]
    server: Server,
    /// The rectangle's top left cell X,Y.
    #[arg(long, value_parser = super::parse_cell, allow_hyphen_values = true)]
    at: search::Cell,
    /// The rectangle's width and height in cells, W,H; it must lie on the server's map.
    #[arg(long, value_parser = super::parse_cell, allow_hyphen_values = true)]
    size: search::Cell,
    /// What its cells become.
    #[arg(long, value_enum)]
    set: StateName,
    /// The map version the patch makes: the map's next (its current one plus one, the
    /// default); any other is refused, so that a patch made on an older map undoes nothing.
    #[arg(long)]
    version: Option<u64>,
}

#[derive(Debug, Clone, Copy, ValueEnum)]
enum StateName {
    Free,
    Blocked,
}

/// The JSON form of an answer.
#[derive(Debug, serde::Serialize)]
struct AnswerJson<'a> {
    found: bool,
    cost: Option<f64>,
    cost_m: Option<f64>,
    /// The path's length in metres (the cost is weighted on a server with costs).
    length_m: Option<f64>,
    optimal: bool,
    map_version: u64,
    engine: &'static str,
    answered_by: &'static str,
    expansions: u64,
    server_us: f64,
    path: &'a [[u32; 2]],
    /// The path's cell centres in the map frame, metres.
    path_m: Vec<[f64; 2]>,
    #[serde(skip_serializing_if = "Option::is_none")]
    smooth: Option<SmoothJson<'a>>,
}

/// The JSON form of a smooth path (metres, radians, in the map frame).
#[derive(Debug, serde::Serialize)]
struct SmoothJson<'a> {
    valid: bool,
    length_m: f64,
    min_clearance_m: f64,
    peak_curvature: f64,
    key_points: &'a [[f64; 2]],
    /// `[x, y, heading, curvature]`.
    samples: Vec<[f64; 4]>,
    #[serde(skip_serializing_if = "Option::is_none")]
    tracking_max_m: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    time_to_goal_s: Option<f64>,
}

pub fn run(args: ClientArgs) -> anyhow::Result<Exit> {
    match args.command {
        ClientCommand::Plan(args) => plan(args),
        ClientCommand::Map(args) => patch(args),
        ClientCommand::Bench(args) => super::client_bench::run(args),
        ClientCommand::Status(server) => {
            let status = server.client()?.status()?;
            println!("{}", serde_json::to_string_pretty(&status_json(&status))?);
            Ok(Exit::Success)
        }
        ClientCommand::Layout => {
            println!(
                "{}",
                serde_json::to_string_pretty(&twinstar_api::layout::layout())?
            );
            Ok(Exit::Success)
        }
    }
}

fn plan(args: PlanArgs) -> anyhow::Result<Exit> {
    let mut query = if args.metres {
        Query::metres(args.start, args.goal)
    } else {
        let cell = |[x, y]: [f64; 2]| [x as u32, y as u32];
        let whole = |[x, y]: [f64; 2]| x.fract() == 0.0 && y.fract() == 0.0 && x >= 0.0 && y >= 0.0;
        if !whole(args.start) || !whole(args.goal) {
            anyhow::bail!(crate::exit::Usage::NotCells);
        }
        Query::cells(cell(args.start), cell(args.goal))
    };
    // The service carries the engines' and the heuristics' own codes.
    if let Some(engine) = args.engine {
        query = query.engine(EngineChoice::from_code(engine.code())?);
    }
    if let Some(heuristic) = args.heuristic {
        query = query.heuristic(HeuristicChoice::from_code(heuristic.code())?);
    }
    if args.smooth || args.track {
        query = query.smooth(args.track);
    }
    if let Some(seconds) = args.max_planning_time {
        query = query.max_planning_time(Duration::from_secs_f64(seconds));
    }
    let answer = args.server.client()?.plan(query)?;
    println!("{}", serde_json::to_string(&answer_json(&answer))?);
    Ok(match answer.status {
        Status::Found => Exit::Success,
        _ => Exit::NoPath,
    })
}

fn answer_json(answer: &Answer) -> AnswerJson<'_> {
    let found = answer.status == Status::Found;
    AnswerJson {
        found,
        cost: found.then_some(answer.cost),
        cost_m: found.then_some(answer.cost_m),
        length_m: found.then_some(answer.length_m),
        optimal: answer.optimal,
        map_version: answer.map_version,
        engine: answer.engine.name(),
        answered_by: answer.answered_by.name(),
        expansions: answer.expansions,
        server_us: answer.server_time.as_secs_f64() * 1e6,
        path: &answer.path,
        path_m: answer.path_m(),
        smooth: answer.smooth.as_ref().map(|s| SmoothJson {
            valid: s.valid,
            length_m: s.length_m,
            min_clearance_m: s.min_clearance_m,
            peak_curvature: s.peak_curvature,
            key_points: &s.key_points,
            samples: s
                .samples
                .iter()
                .map(|p| [p.x, p.y, p.heading, p.curvature])
                .collect(),
            tracking_max_m: s.tracking.map(|(max, _)| max),
            time_to_goal_s: s.tracking.and_then(|(_, time)| time),
        }),
    }
}

fn patch(args: MapArgs) -> anyhow::Result<Exit> {
    let mut client = args.server.client()?;
    let status = client.status()?;
    let (width, height) = (args.size.x, args.size.y);
    // Checked against the server's map before a cell is allocated: the server would refuse
    // it, after a patch of up to 2^64 cells had been built and sent.
    let (x_end, y_end) = (
        u64::from(args.at.x) + u64::from(width),
        u64::from(args.at.y) + u64::from(height),
    );
    if width == 0
        || height == 0
        || x_end > u64::from(status.width)
        || y_end > u64::from(status.height)
    {
        anyhow::bail!(crate::exit::Usage::PatchOffMap {
            at: args.at,
            size: args.size,
            width: status.width,
            height: status.height,
        });
    }
    let version = match args.version {
        Some(version) => version,
        None => status.map_version.checked_add(1).ok_or_else(|| {
            anyhow::anyhow!(
                "the map is at version {}, which has no next",
                status.map_version
            )
        })?,
    };
    let state = match args.set {
        StateName::Free => CellState::Free,
        StateName::Blocked => CellState::Blocked,
    };
    let cells = vec![state.code() as u8; width as usize * height as usize];
    let patch = MapPatch {
        version,
        publisher: 0, // the client's own id
        x: args.at.x,
        y: args.at.y,
        width,
        height,
        ..MapPatch::default()
    };
    let status = client.patch_map(patch, &cells)?;
    println!("{}", serde_json::to_string_pretty(&status_json(&status))?);
    Ok(Exit::Success)
}

fn status_json(status: &twinstar_client::ServerStatus) -> serde_json::Value {
    serde_json::json!({
        "pid": status.pid,
        "map_version": status.map_version,
        "width": status.width,
        "height": status.height,
        "resolution": status.resolution,
        "origin": status.origin,
        "pairs": status.pairs,
        "robot_radius": (status.robot_radius > 0.0).then_some(status.robot_radius),
        "cost_weight": (status.cost_weight > 0.0).then_some(status.cost_weight),
        "max_planning_time": (status.max_planning_time > 0.0).then_some(status.max_planning_time),
        "patches_applied": status.patches_applied,
    })
}
