//! Exit codes, one per kind of outcome, so that scripts can tell them apart.

use bench::BenchError;
use coordinator::group::GroupError;
use maps::LoadError;
use planner::PlanError;
use search::{GridError, QueryError};
use server::ServeError;
use std::process::ExitCode;
use twinstar_client::ClientError;

/// The exit codes of `twinstar` (documented in docs/manual.md).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[repr(u8)]
pub enum Exit {
    Success = 0,
    /// Anything not covered below (for example an output file that cannot be written).
    Failure = 1,
    /// A bad command line: clap's own code, and values that clap cannot judge alone
    /// ([`Usage`]).
    BadUsage = 2,
    /// A map or scenario file is missing or malformed, or a map size is out of range.
    BadInput = 3,
    /// Start or goal outside the map, in an obstacle or unknown space, or where the robot
    /// does not fit.
    BadQuery = 4,
    /// The goal cannot be reached from the start.
    NoPath = 5,
    /// A benchmark answer differs from the published optimum.
    Mismatch = 6,
    /// The process group failed: a worker could not start or died, or broke the protocol.
    GroupFailure = 7,
    /// `twinstar client`: no server of that name, it died during the call, or it did not
    /// answer in time.
    NoServer = 8,
    /// The query ran past its time limit (`--max-planning-time`, the server's or its own).
    OutOfTime = 9,
    /// Stopped by Ctrl-C or SIGTERM (128 + SIGINT, as shells report it).
    Interrupted = 130,
}

impl From<Exit> for ExitCode {
    fn from(exit: Exit) -> Self {
        ExitCode::from(exit as u8)
    }
}

/// A command-line value that is wrong only together with others or with the input (a
/// robot too wide for the map's scale, a `--resolution` that contradicts the map's own).
#[derive(Debug, thiserror::Error)]
pub enum Usage {
    #[error(transparent)]
    Robot(#[from] smoothing::robot::RobotError),
    #[error("--resolution {given} contradicts {}, which sets {set} m per cell", map.display())]
    Resolution {
        given: f64,
        map: std::path::PathBuf,
        set: f64,
    },
    #[error(
        "--engine {0} cannot run with --meet paper: the paper's rule stops at a cell both sides \
         closed, and jump point search closes only jump points (leave --engine out, or use \
         --engine astar)"
    )]
    JpsWithPaperRule(search::Engine),
    #[error("{option} would do nothing here: {why}")]
    Idle { option: String, why: &'static str },
    #[error("--start and --goal are cells (whole numbers from 0) unless --metres is given")]
    NotCells,
    #[error(transparent)]
    Inflation(#[from] costmap::InflationError),
    #[error(
        "--at {},{} --size {},{} does not lie on the server's {width}x{height} map (a \
         rectangle of at least one cell, columns 0 to {} and rows 0 to {})",
        at.x, at.y, size.x, size.y, width.saturating_sub(1), height.saturating_sub(1)
    )]
    PatchOffMap {
        at: search::Cell,
        size: search::Cell,
        width: u32,
        height: u32,
    },
}

/// The exit code for an error, by what went wrong.
pub fn classify(error: &anyhow::Error) -> Exit {
    for cause in error.chain() {
        if cause.is::<Usage>() {
            return Exit::BadUsage;
        }
        if cause.is::<LoadError>() || cause.is::<GridError>() {
            return Exit::BadInput;
        }
        if cause.is::<QueryError>() || cause.is::<planner::ends::EndError>() {
            return Exit::BadQuery;
        }
        // A server's planning error is transparent: it is not among the causes itself.
        let plan = cause.downcast_ref::<PlanError>().or_else(|| {
            match cause.downcast_ref::<ServeError>() {
                Some(ServeError::Plan(e)) => Some(e),
                _ => None,
            }
        });
        match plan {
            Some(PlanError::Query(_)) => return Exit::BadQuery,
            Some(PlanError::MapChange(_)) => return Exit::BadInput,
            Some(PlanError::Interrupted | PlanError::Cancelled) => return Exit::Interrupted,
            Some(PlanError::OutOfTime { .. }) => return Exit::OutOfTime,
            // Only the process group fails as a planner.
            Some(PlanError::Failed(_)) => return Exit::GroupFailure,
            None => {}
        }
        match cause.downcast_ref::<GroupError>() {
            Some(GroupError::Interrupted) => return Exit::Interrupted,
            Some(_) => return Exit::GroupFailure,
            None => {}
        }
        if let Some(BenchError::MapSize { .. }) = cause.downcast_ref::<BenchError>() {
            return Exit::BadInput;
        }
        if let Some(error) = cause.downcast_ref::<ClientError>() {
            return match error {
                ClientError::NoServer { .. }
                | ClientError::ServerDied { .. }
                | ClientError::Timeout { .. }
                | ClientError::Full { .. } => Exit::NoServer,
                ClientError::Refused(_) => Exit::BadQuery,
                ClientError::OutOfTime(_) => Exit::OutOfTime,
                // A server name the service cannot take, as `serve` says of it.
                ClientError::Service(transport::IpcError::BadName(_)) => Exit::BadUsage,
                ClientError::PatchRefused { .. } | ClientError::PatchSize { .. } => Exit::BadInput,
                _ => Exit::Failure,
            };
        }
    }
    Exit::Failure
}
