//! `twinstar serve`: one process group, many queries, read from stdin as they come, or
//! (with `--name`) asked by other programs over iceoryx2 ([`coordinator::service`]).
//!
//! Each input line is `SX SY GX GY` (cells; blank lines and lines starting with `#` are
//! skipped). Each answer is one JSON line on stdout, in input order and flushed at once, so
//! a robot's software can keep the planner running and ask as it goes. A bad line gets an
//! error line naming it, and the planner goes on; a worker that crashes is replaced and the
//! query run again.

use super::{
    Acting, CostArgs, DEFAULT_COST_WEIGHT, Queries, RobotArgs, SearchArgs, UnknownArg, load_map,
    refuse_idle,
};
use crate::exit::Exit;
use anyhow::Context;
use clap::Args;
use costmap::split_costmap;
use crossbeam_channel::RecvTimeoutError;
use maps::costmap_image::read_costmap;
use maps::queries::{self as lines, Line, LineError};
use maps::rosmap::MapFrame;
use planner::Settings;
use planner::planning_map::MapSpec;
use planner::{AnsweredBy, PlanError, Planner};
use search::Cell;
use server::{ServeOptions, ServedMap};
use std::io::Write;
use std::path::{Path, PathBuf};
use std::time::Duration;

/// How often an idle server looks after its group and for Ctrl-C: often enough that a dead
/// worker is replaced and Ctrl-C heard within a blink, rarely enough that an idle server
/// costs nothing measurable (at 20 ms it used 0.3 % of a core).
const IDLE_CHECK: Duration = Duration::from_millis(100);
/// How long one query may take on a server unless `--max-planning-time` says.
const DEFAULT_MAX_PLANNING_TIME: Duration = Duration::from_secs(5);
/// Input lines handed from the reader thread in one message at most.
const LINE_BATCH: usize = 256;

#[derive(Debug, Args)]
pub struct ServeArgs {
    /// The map (any format `plan --map` reads); the embedded map without it.
    #[arg(long)]
    map: Option<PathBuf>,
    /// A costmap saved by nav2 (`map_saver_cli -t <costmap topic> --mode scale`), planned on
    /// as it is, as `plan --costmap` does (its costs weigh the moves at --cost-weight, default
    /// 2); with --name, patches may carry nav2 costmap values as well as free and blocked
    /// cells.
    #[arg(long, conflicts_with = "map")]
    costmap: Option<PathBuf>,
    /// What unknown cells of a map_server map or image are.
    #[arg(long, value_enum, default_value_t = UnknownArg::Blocked)]
    unknown: UnknownArg,
    #[command(flatten)]
    pub(super) search: SearchArgs,
    /// Plan for the robot (--robot-radius and the other robot options): every query on the
    /// map grown by its radius, and (with --name) clients may ask for the smooth path and
    /// the simulated run.
    #[arg(long)]
    smooth: bool,
    #[command(flatten)]
    robot: RobotArgs,
    #[command(flatten)]
    costs: CostArgs,
    /// Include each path's cells in its answer (stdin mode; the service always sends them).
    #[arg(long)]
    paths: bool,
    /// Serve other programs of this user over iceoryx2 under this name (1-32 letters,
    /// digits, `-`, `_`) instead of reading stdin, until Ctrl-C or SIGTERM: queries on the
    /// `plan` service, map patches on `map` (`twinstar client`, the Rust crate
    /// `twinstar-client` and the Python package `twinstar_client` call it).
    #[arg(long, value_parser = parse_name)]
    name: Option<String>,
}

fn parse_name(text: &str) -> Result<String, String> {
    twinstar_api::names::check(text)
        .map(|()| text.to_string())
        .map_err(|e| e.to_string())
}

/// One answer line: an error naming the line, or the answer (`cost` and `cost_m` are `null`
/// when there is no path, as in `plan --json`).
#[derive(Debug, serde::Serialize)]
#[serde(untagged)]
enum Answer {
    Error {
        /// The input line it answers (1-based).
        line: usize,
        error: String,
    },
    Planned {
        line: usize,
        found: bool,
        cost: Option<f64>,
        cost_m: Option<f64>,
        /// The engine that ran.
        engine: search::Engine,
        /// Who searched ([`AnsweredBy`]).
        answered_by: AnsweredBy,
        expansions: u64,
        time_ms: f64,
        #[serde(skip_serializing_if = "Option::is_none")]
        path: Option<Vec<[u32; 2]>>,
    },
}

pub fn run(args: ServeArgs) -> anyhow::Result<Exit> {
    // Queries may ask a server started with --smooth for the smooth path and the run.
    let acting = Acting {
        smooth: args.smooth,
        track: args.smooth,
        costs: args.costs.cost_weight.is_some() || args.costmap.is_some(),
        saved_costmap: args.costmap.is_some(),
    };
    refuse_idle(acting)?;
    let (map, frame, spec) = match &args.costmap {
        Some(path) => served_costmap(path, &args, acting)?,
        None => served_map(&args, acting)?,
    };
    let weighted = map.planning.costs.as_ref().zip(map.planning.weight);
    let grid = map.planning.grid.clone();
    let mut planner = (args.search).planner_on_costs(grid, Queries::Many, weighted)?;
    let mut settings = args.search.settings(Queries::Many)?;
    // A server answers many clients: none of them may hold it for long unless told.
    settings.time_limit.get_or_insert(DEFAULT_MAX_PLANNING_TIME);
    if let Some(name) = args.name {
        let options = ServeOptions {
            name,
            defaults: settings,
            pairs: planner.pairs() as u32,
            spec,
        };
        let served = server::serve(&mut *planner, map, frame, &options)?;
        tracing::info!(?served, restarts = planner.restarts(), "stopped serving");
        // It serves until Ctrl-C or SIGTERM, and says so as `serve` on its input does.
        return Ok(Exit::Interrupted);
    }
    serve_stdin(&mut *planner, settings, &frame, args.paths)
}

/// The occupancy map `serve` is given (or the embedded one), and the spec its options plan
/// on it by.
fn served_map(args: &ServeArgs, acting: Acting) -> anyhow::Result<(ServedMap, MapFrame, MapSpec)> {
    let map = match &args.map {
        Some(path) => load_map(path, args.unknown, args.robot.scale.resolution)?,
        None => super::embedded_map(&args.robot.scale),
    };
    let resolution = map.frame.resolution;
    let spec = super::map_spec(
        &args.robot,
        acting.footprint(),
        &args.costs,
        map.costs,
        resolution,
    )?;
    let planning = spec.build(&map.grid).map_err(crate::exit::Usage::from)?;
    Ok((
        ServedMap::occupancy(map.grid, map.unknown, planning),
        map.frame,
        spec,
    ))
}

/// The saved costmap at `path`, planned on as it is; the spec gives smoothing its robot.
fn served_costmap(
    path: &Path,
    args: &ServeArgs,
    acting: Acting,
) -> anyhow::Result<(ServedMap, MapFrame, MapSpec)> {
    let saved = read_costmap(path)?;
    for warning in &saved.warnings {
        eprintln!("twinstar: warning: {warning}");
    }
    let (width, height) = (saved.frame.width, saved.frame.height);
    let unknown_free = matches!(args.unknown, UnknownArg::Free);
    let split = split_costmap(width, height, &saved.values, unknown_free)
        .with_context(|| path.display().to_string())?;
    let weight = args.costs.cost_weight.unwrap_or(DEFAULT_COST_WEIGHT);
    let resolution = saved.frame.resolution;
    let spec = match acting.smooth {
        true => MapSpec::for_robot(args.robot.robot(resolution)?, None, resolution),
        false => MapSpec::point(resolution),
    };
    let map = ServedMap::costmap(saved.values, unknown_free, split, weight);
    Ok((map, saved.frame, spec))
}

/// Answers the queries of standard input, a line each, until it ends.
fn serve_stdin(
    planner: &mut dyn Planner,
    settings: Settings,
    frame: &MapFrame,
    paths: bool,
) -> anyhow::Result<Exit> {
    let input = read_lines();
    let mut stdout = std::io::stdout().lock();
    let (mut answered, mut number) = (0u64, 0);
    loop {
        let batch = match input.recv_timeout(IDLE_CHECK) {
            Ok(batch) => batch,
            Err(RecvTimeoutError::Timeout) => {
                if coordinator::group::interrupted() {
                    return Err(coordinator::group::GroupError::Interrupted.into());
                }
                planner.tend()?;
                continue;
            }
            Err(RecvTimeoutError::Disconnected) => break,
        };
        for line in batch {
            let line = line?;
            number += 1;
            let query = match &line {
                Line::Text(text) => match text.trim() {
                    "" => continue,
                    comment if comment.starts_with('#') => continue,
                    query => lines::parse_query(query),
                },
                Line::NotText => Err(LineError::NotText),
                Line::TooLong => Err(LineError::TooLong),
            };
            let answer = answer(planner, number, query, settings, frame, paths)?;
            serde_json::to_writer(&mut stdout, &answer)?;
            stdout.write_all(b"\n")?;
            stdout.flush()?;
            answered += 1;
        }
    }
    tracing::info!(answered, restarts = planner.restarts(), "input ended");
    Ok(Exit::Success)
}

/// The lines of standard input, from a thread, so that between queries the group is still
/// watched (a worker that dies is replaced at once) and Ctrl-C is still heard. Each line is
/// read with a bound on its length. The lines already read in travel as one message: a
/// message per line woke the reader once per query, taking a core from the group's workers
/// (measured: 12.6 against 8 us per query back to back).
fn read_lines() -> crossbeam_channel::Receiver<Vec<Result<Line, std::io::Error>>> {
    let (lines, input) = crossbeam_channel::bounded(4);
    std::thread::spawn(move || {
        let mut stdin = std::io::BufReader::with_capacity(1 << 16, std::io::stdin());
        let mut ended = false;
        while !ended {
            let mut batch = Vec::new();
            while batch.len() < LINE_BATCH {
                match lines::read_line(&mut stdin).transpose() {
                    Some(line) => batch.push(line),
                    None => {
                        ended = true;
                        break;
                    }
                }
                if stdin.buffer().is_empty() {
                    break;
                }
            }
            if !batch.is_empty() && lines.send(batch).is_err() {
                break;
            }
        }
    });
    input
}

/// The answer to input line `number`, whose query is `query`; an error only when the
/// planner itself failed (a bad query is an answer).
fn answer(
    planner: &mut dyn Planner,
    number: usize,
    query: Result<(Cell, Cell), LineError>,
    settings: Settings,
    frame: &MapFrame,
    paths: bool,
) -> anyhow::Result<Answer> {
    let refused = |error: &dyn std::fmt::Display| Answer::Error {
        line: number,
        error: error.to_string(),
    };
    let (start, goal) = match query {
        Ok(ends) => ends,
        Err(error) => return Ok(refused(&error)),
    };
    let outcome = match planner.plan(settings.request(start, goal)) {
        Ok(outcome) => outcome,
        Err(error @ (PlanError::Query(_) | PlanError::OutOfTime { .. })) => {
            return Ok(refused(&error));
        }
        Err(error) => return Err(error.into()),
    };
    Ok(Answer::Planned {
        line: number,
        found: outcome.path.is_some(),
        cost: outcome.path.as_ref().map(|p| p.cost),
        cost_m: outcome.path.as_ref().map(|p| p.cost * frame.resolution),
        engine: outcome.engine,
        answered_by: outcome.answered_by,
        expansions: outcome.expansions,
        time_ms: outcome.elapsed.as_secs_f64() * 1e3,
        path: paths.then(|| {
            outcome
                .path
                .iter()
                .flat_map(|p| p.cells.iter().map(|c| [c.x, c.y]))
                .collect()
        }),
    })
}
