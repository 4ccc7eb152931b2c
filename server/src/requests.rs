//! From the wire to a plan request and from an outcome back: the service's queries in the
//! planner's terms, each refusal with its reason.

use maps::rosmap::MapFrame;
use planner::Settings;
use planner::ends::Ends;
use planner::{AnsweredBy, PlanError, PlanOutcome, PlanRequest};
use search::{Cell, Engine, Heuristic};
use std::time::Duration;
use twinstar_api::{
    Answerer, EngineChoice, HeuristicChoice, PlanAnswer, PlanQuery, Point, Status, Units,
};

/// The plan request a query asks for, or why it is refused.
pub fn request(
    query: &PlanQuery,
    frame: &MapFrame,
    defaults: Settings,
) -> Result<PlanRequest, String> {
    let units = query.units().map_err(|e| e.to_string())?;
    // The wire's codes are the engines' and the heuristics' own, with 0 for the server's.
    let engine = match query.engine().map_err(|e| e.to_string())? {
        EngineChoice::Server => defaults.engine,
        choice => Engine::from_code(choice.code()).ok_or_else(|| format!("no engine {choice}"))?,
    };
    let heuristic = match query.heuristic().map_err(|e| e.to_string())? {
        HeuristicChoice::Server => defaults.heuristic,
        choice => {
            Heuristic::from_code(choice.code()).ok_or_else(|| format!("no heuristic {choice}"))?
        }
    };
    Ok(PlanRequest {
        start: cell("start", query.start, units, frame)?,
        goal: cell("goal", query.goal, units, frame)?,
        heuristic,
        engine,
        explored: false,
        time_limit: time_limit(query.max_planning_time, defaults.time_limit)?,
    })
}

/// The time limit a query asks for (`asked` seconds): its own, or the server's `limit`
/// when it asks for none (0); more than the server's is refused.
fn time_limit(asked: f64, limit: Option<Duration>) -> Result<Option<Duration>, String> {
    let server = limit.map_or(f64::INFINITY, |limit| limit.as_secs_f64());
    match asked {
        0.0 => Ok(limit),
        _ if asked > 0.0 && asked <= server => Ok(Duration::try_from_secs_f64(asked).ok()),
        _ if asked > server => Err(format!(
            "max planning time {asked} s is more than the server's {server} s (its \
             --max-planning-time)"
        )),
        _ => Err(format!(
            "max planning time {asked} s is not a number of seconds above 0 (0 takes the \
             server's)"
        )),
    }
}

/// The cell a query's end names: a whole column and row, or the cell a point in metres lies
/// in. Whether it is on the map and free is the planner's check.
fn cell(what: &str, [x, y]: [f64; 2], units: Units, frame: &MapFrame) -> Result<Cell, String> {
    match units {
        Units::Cells => {
            let whole = |v: f64| {
                v.is_finite() && v.fract() == 0.0 && (0.0..=f64::from(u32::MAX)).contains(&v)
            };
            if whole(x) && whole(y) {
                Ok(Cell::new(x as u32, y as u32))
            } else {
                Err(format!(
                    "{what} ({x}, {y}) is not a cell: cells are whole numbers from 0"
                ))
            }
        }
        Units::Metres => frame
            .cell_at([x, y])
            .ok_or_else(|| format!("{what} ({x}, {y}) m lies off the map")),
    }
}

/// The header of the answer to a query, and the path's cells (the header's `points` is
/// set where the payload is written); a refused start or goal is said with what closes it
/// (`ends`).
pub fn answer<'a>(
    result: &'a Result<PlanOutcome, PlanError>,
    map_version: u64,
    resolution: f64,
    ends: &Ends<'_>,
) -> (PlanAnswer, &'a [Cell]) {
    let outcome = match result {
        Ok(outcome) => outcome,
        Err(PlanError::Query(e)) => {
            let reason = ends
                .explain(e.clone())
                .map_or_else(|e| e.to_string(), |e| e.to_string());
            return (
                PlanAnswer::refusal(Status::Refused, map_version, &reason),
                &[],
            );
        }
        Err(e) => {
            let status = match e {
                PlanError::OutOfTime { .. } => Status::OutOfTime,
                _ => Status::Failed,
            };
            return (PlanAnswer::refusal(status, map_version, &chain(e)), &[]);
        }
    };
    let cost = outcome.path.as_ref().map_or(f64::NAN, |path| path.cost);
    let length = outcome
        .path
        .as_ref()
        .map_or(f64::NAN, |path| search::moves::path_length(&path.cells));
    let header = PlanAnswer {
        map_version,
        cost,
        cost_m: cost * resolution,
        length_m: length * resolution,
        expansions: outcome.expansions,
        status: match outcome.path {
            Some(_) => Status::Found,
            None => Status::NoPath,
        }
        .code(),
        answered_by: match outcome.answered_by {
            AnsweredBy::InProcess => Answerer::InProcess,
            AnsweredBy::Coordinator => Answerer::Coordinator,
            AnsweredBy::Pair => Answerer::Pair,
        }
        .code(),
        engine: outcome.engine.code(),
        optimal: u32::from(outcome.optimal),
        ..PlanAnswer::default()
    };
    let cells = outcome
        .path
        .as_ref()
        .map_or(&[][..], |path| &path.cells[..]);
    (header, cells)
}

/// A cell as an answer's point.
pub fn point(cell: Cell) -> Point {
    Point {
        x: f64::from(cell.x),
        y: f64::from(cell.y),
    }
}

/// An error and its sources, on one line.
fn chain(error: &dyn std::error::Error) -> String {
    let mut text = error.to_string();
    let mut source = error.source();
    while let Some(cause) = source {
        text.push_str(": ");
        text.push_str(&cause.to_string());
        source = cause.source();
    }
    text
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Both wires carry an engine or a heuristic by the same code and name.
    #[test]
    fn the_service_carries_the_engines_and_heuristics_codes() {
        for engine in Engine::ALL {
            let choice = EngineChoice::from_code(engine.code()).unwrap();
            assert_eq!(choice.name(), engine.name());
        }
        for heuristic in Heuristic::ALL {
            let choice = HeuristicChoice::from_code(heuristic.code()).unwrap();
            assert_eq!(choice.name(), heuristic.name());
        }
        assert_eq!(EngineChoice::ALL.len(), Engine::ALL.len() + 1);
        assert_eq!(HeuristicChoice::ALL.len(), Heuristic::ALL.len() + 1);
    }
    use search::Grid;

    fn frame() -> MapFrame {
        MapFrame::at_origin(&Grid::new(10, 8).unwrap(), 0.5)
    }

    #[test]
    fn queries_in_cells_and_metres_name_the_same_cells() {
        let defaults = Settings {
            heuristic: Heuristic::Octile,
            engine: Engine::JpsPlus,
            time_limit: None,
        };
        let cells = PlanQuery::new(1, Units::Cells, [1.0, 7.0], [9.0, 0.0]);
        let planned = request(&cells, &frame(), defaults).unwrap();
        assert_eq!(
            (planned.start, planned.goal),
            (Cell::new(1, 7), Cell::new(9, 0))
        );
        assert_eq!(planned.engine, Engine::JpsPlus);
        // Row 7 is the bottom row: its centre lies 0.25 m above the origin.
        let metres = PlanQuery::new(1, Units::Metres, [0.75, 0.25], [4.75, 3.75]);
        assert_eq!(request(&metres, &frame(), defaults).unwrap(), planned);
    }

    #[test]
    fn bad_ends_and_codes_are_refused_with_the_value() {
        let defaults = Settings {
            heuristic: Heuristic::Octile,
            engine: Engine::Jps,
            time_limit: None,
        };
        let half = PlanQuery::new(1, Units::Cells, [1.5, 0.0], [2.0, 2.0]);
        let error = request(&half, &frame(), defaults).unwrap_err();
        assert!(error.contains("start (1.5, 0)"), "{error}");
        let off = PlanQuery::new(1, Units::Metres, [0.0, 0.0], [50.0, 2.0]);
        let error = request(&off, &frame(), defaults).unwrap_err();
        assert!(error.contains("goal (50, 2) m lies off the map"), "{error}");
        let mut coded = PlanQuery::new(1, Units::Cells, [0.0, 0.0], [2.0, 2.0]);
        coded.heuristic = 17;
        let error = request(&coded, &frame(), defaults).unwrap_err();
        assert_eq!(error, "unknown heuristic code 17");
    }

    /// A query's own time limit: 0 takes the server's, one within it is kept, and more than
    /// the server's, NaN or below 0 is refused with the value.
    #[test]
    fn a_querys_time_limit_is_its_own_within_the_servers() {
        let server = Some(Duration::from_millis(500));
        assert_eq!(time_limit(0.0, server), Ok(server));
        assert_eq!(time_limit(-0.0, server), Ok(server));
        assert_eq!(
            time_limit(0.25, server),
            Ok(Some(Duration::from_millis(250)))
        );
        assert_eq!(time_limit(1e-300, server), Ok(Some(Duration::ZERO)));
        for (asked, says) in [
            (0.75, "0.75 s is more than the server's 0.5 s"),
            (f64::INFINITY, "inf s is more than the server's 0.5 s"),
            (f64::NAN, "NaN s is not a number of seconds above 0"),
            (-1.0, "-1 s is not a number of seconds above 0"),
        ] {
            let error = time_limit(asked, server).unwrap_err();
            assert!(error.contains(says), "{asked}: {error}");
        }
        assert_eq!(time_limit(0.0, None), Ok(None));
        assert_eq!(time_limit(3.0, None), Ok(Some(Duration::from_secs(3))));
    }
}
