//! Exit codes, one per kind of outcome, so that scripts can tell them apart.

use coordinator::PlanError;
use coordinator::bench::BenchError;
use shared::{GridError, LoadError, QueryError};
use std::process::ExitCode;

/// The exit codes of `twinstar` (documented in the README).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[repr(u8)]
pub enum Exit {
    Success = 0,
    /// Anything not covered below (for example an output file that cannot be written).
    Failure = 1,
    // 2 is clap's code for a bad command line.
    /// A map or scenario file is missing or malformed, or a map size is out of range.
    BadInput = 3,
    /// Start or goal outside the map or on a blocked cell.
    BadQuery = 4,
    /// The goal cannot be reached from the start.
    NoPath = 5,
    /// A benchmark answer differs from the published optimum.
    Mismatch = 6,
}

impl From<Exit> for ExitCode {
    fn from(exit: Exit) -> Self {
        ExitCode::from(exit as u8)
    }
}

/// The exit code for an error, by what went wrong.
pub fn classify(error: &anyhow::Error) -> Exit {
    for cause in error.chain() {
        if cause.is::<LoadError>() || cause.is::<GridError>() {
            return Exit::BadInput;
        }
        if cause.is::<QueryError>() || cause.is::<PlanError>() {
            return Exit::BadQuery;
        }
        if let Some(bench) = cause.downcast_ref::<BenchError>() {
            return match bench {
                BenchError::MapSize { .. } => Exit::BadInput,
                BenchError::Query { .. } => Exit::BadQuery,
            };
        }
    }
    Exit::Failure
}
