//! What a worker's message can do wrong in the coordinator's eyes.

use shared::{Side, UnknownCode};
use std::time::Duration;

/// A message from a worker that breaks the protocol. The pair that sent it is replaced and
/// its query run again.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ProtocolError {
    #[error("query {query}: worker {} sent a {what} with a bad code", side.name())]
    Code {
        query: u64,
        side: Side,
        what: &'static str,
        #[source]
        code: UnknownCode,
    },
    #[error("query {query}: worker {} rejected the query", side.name())]
    Rejected { query: u64, side: Side },
    #[error("query {query}: worker {} ran out of a time limit the query did not set", side.name())]
    OutOfTime { query: u64, side: Side },
    #[error(
        "query {query}: worker {} sent a report older than its last (sent {sent}, seen {seen} after {last_sent}, {last_seen})",
        side.name()
    )]
    ReportOutOfOrder {
        query: u64,
        side: Side,
        sent: u64,
        seen: u64,
        last_sent: u64,
        last_seen: u64,
    },
    #[error("query {query}: worker {} sent its half path before the query was stopped", side.name())]
    EarlyHalf { query: u64, side: Side },
    #[error("query {query}: no report from the pair for {waited:?}")]
    NoReports { query: u64, waited: Duration },
    #[error("query {query}: no half paths within {waited:?} of the stop command")]
    NoHalves { query: u64, waited: Duration },
    #[error("query {query}: worker {} sent a second half path", side.name())]
    DuplicateHalf { query: u64, side: Side },
    #[error("query {query}: a half path claims {explored} explored nodes in {len}")]
    ExploredCount {
        query: u64,
        explored: u32,
        len: usize,
    },
    #[error("query {query}: the half paths do not join start, the meeting node and goal")]
    HalvesDoNotJoin { query: u64 },
    #[error("query {query}: the merged path is invalid")]
    InvalidPath {
        query: u64,
        #[source]
        source: search::moves::InvalidPath,
    },
}
