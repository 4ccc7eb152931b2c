//! `twinstar serve`: one process group, many queries, read from stdin as they come.
//!
//! Each input line is `SX SY GX GY` (cells; blank lines and lines starting with `#` are
//! skipped). Each answer is one JSON line on stdout, in input order and flushed at once, so
//! a robot's software can keep the planner running and ask as it goes. A bad line gets an
//! error line naming it, and the planner goes on; a worker that crashes is replaced and the
//! query run again.

use super::{SearchArgs, UnknownArg, load_map};
use crate::exit::Exit;
use clap::Args;
use coordinator::{PlanError, PlanRequest};
use maps::default_map::default_map;
use maps::rosmap::{DEFAULT_RESOLUTION, MapFrame};
use search::Cell;
use std::io::{BufRead, Write};
use std::path::PathBuf;
use std::time::Duration;

/// How often an idle server looks after its group and for Ctrl-C.
const IDLE_CHECK: Duration = Duration::from_millis(20);

#[derive(Debug, Args)]
pub struct ServeArgs {
    /// The map (any format `plan --map` reads); the embedded map without it.
    #[arg(long)]
    map: Option<PathBuf>,
    /// What unknown cells of a map_server map or image are.
    #[arg(long, value_enum, default_value_t = UnknownArg::Blocked)]
    unknown: UnknownArg,
    /// Metres per cell for maps that carry none.
    #[arg(long, value_name = "M_PER_CELL")]
    resolution: Option<f64>,
    #[command(flatten)]
    search: SearchArgs,
    /// Include each path's cells in its answer.
    #[arg(long)]
    paths: bool,
}

/// One answer line.
#[derive(Debug, serde::Serialize)]
struct Answer {
    /// The input line it answers (1-based).
    line: usize,
    #[serde(skip_serializing_if = "Option::is_none")]
    error: Option<String>,
    #[serde(skip_serializing_if = "Option::is_none")]
    found: Option<bool>,
    #[serde(skip_serializing_if = "Option::is_none")]
    cost: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    cost_m: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    expansions: Option<u64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    time_ms: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    path: Option<Vec<[u32; 2]>>,
}

impl Answer {
    fn error(line: usize, message: String) -> Self {
        Self {
            line,
            error: Some(message),
            found: None,
            cost: None,
            cost_m: None,
            expansions: None,
            time_ms: None,
            path: None,
        }
    }
}

/// Parses `SX SY GX GY`.
fn parse_query(text: &str) -> Result<(Cell, Cell), String> {
    let numbers: Vec<u32> = text
        .split_whitespace()
        .map(|w| {
            w.parse::<u32>()
                .map_err(|_| format!("`{w}` is not a cell coordinate"))
        })
        .collect::<Result<_, _>>()?;
    match numbers[..] {
        [sx, sy, gx, gy] => Ok((Cell::new(sx, sy), Cell::new(gx, gy))),
        _ => Err(format!(
            "expected `SX SY GX GY`, found {} numbers",
            numbers.len()
        )),
    }
}

pub fn run(args: ServeArgs) -> anyhow::Result<Exit> {
    let (grid, frame) = match &args.map {
        Some(path) => {
            let map = load_map(path, args.unknown, args.resolution)?;
            (map.grid, map.frame)
        }
        None => {
            let grid = default_map();
            let frame = MapFrame::at_origin(&grid, args.resolution.unwrap_or(DEFAULT_RESOLUTION));
            (grid, frame)
        }
    };
    let mut planner = args.search.planner(grid)?;
    let heuristic = args.search.heuristic();
    // Lines come from a thread, so that between queries the group is still watched (a
    // worker that dies is replaced at once) and Ctrl-C is still heard.
    let (lines, input) = std::sync::mpsc::channel();
    std::thread::spawn(move || {
        for line in std::io::stdin().lock().lines() {
            if lines.send(line).is_err() {
                break;
            }
        }
    });
    let mut stdout = std::io::stdout().lock();
    let mut answered = 0u64;
    let mut number = 0;
    loop {
        let line = match input.recv_timeout(IDLE_CHECK) {
            Ok(line) => line?,
            Err(std::sync::mpsc::RecvTimeoutError::Timeout) => {
                if coordinator::group::interrupted() {
                    return Err(coordinator::group::GroupError::Interrupted.into());
                }
                planner.tend()?;
                continue;
            }
            Err(std::sync::mpsc::RecvTimeoutError::Disconnected) => break,
        };
        number += 1;
        let text = line.trim();
        if text.is_empty() || text.starts_with('#') {
            continue;
        }
        let answer = match parse_query(text) {
            Err(message) => Answer::error(number, message),
            Ok((start, goal)) => {
                let request = PlanRequest {
                    start,
                    goal,
                    heuristic,
                    explored: false,
                };
                match planner.plan(request) {
                    Ok(outcome) => Answer {
                        line: number,
                        error: None,
                        found: Some(outcome.path.is_some()),
                        cost: outcome.path.as_ref().map(|p| p.cost),
                        cost_m: outcome.path.as_ref().map(|p| p.cost * frame.resolution),
                        expansions: Some(outcome.expansions),
                        time_ms: Some(outcome.elapsed.as_secs_f64() * 1e3),
                        path: args.paths.then(|| {
                            outcome
                                .path
                                .iter()
                                .flat_map(|p| p.cells.iter().map(|c| [c.x, c.y]))
                                .collect()
                        }),
                    },
                    Err(PlanError::Query(e)) => Answer::error(number, e.to_string()),
                    Err(e) => return Err(e.into()),
                }
            }
        };
        serde_json::to_writer(&mut stdout, &answer)?;
        stdout.write_all(b"\n")?;
        stdout.flush()?;
        answered += 1;
    }
    tracing::info!(answered, restarts = planner.restarts(), "input ended");
    Ok(Exit::Success)
}
