//! What can go wrong with the group itself (as opposed to one query).

use super::children::{SpawnError, WorkerExit};
use protocol::ProtocolError;
use shared::IpcError;
use std::sync::Arc;
use std::time::Duration;

#[derive(Debug, Clone, thiserror::Error)]
pub enum GroupError {
    #[error(transparent)]
    Ipc(#[from] IpcError),
    #[error(transparent)]
    Spawn(#[from] SpawnError),
    #[error(transparent)]
    WorkerExit(#[from] WorkerExit),
    #[error("the workers did not come up within {0:?}")]
    StartupTimeout(Duration),
    #[error("interrupted")]
    Interrupted,
    #[error("query {query} failed its workers {attempts} times")]
    QueryKeepsFailing {
        query: u64,
        attempts: u32,
        #[source]
        last: PairFault,
    },
    #[error("pair {pair} died {attempts} times in a row before it was ready")]
    PairKeepsDying {
        pair: usize,
        attempts: u32,
        #[source]
        last: PairFault,
    },
    #[error("the tracker died {0} times in a row on one path")]
    TrackerKeepsDying(u32),
    #[error("the tracker rejected the path: {0}")]
    TrackerRejected(String),
    #[error("the tracker's answer is malformed")]
    TrackerAnswer(#[source] Arc<serde_json::Error>),
}

/// Why a pair was replaced: one of its workers died, or broke the protocol.
#[derive(Debug, Clone, thiserror::Error)]
pub enum PairFault {
    #[error(transparent)]
    Died(#[from] WorkerExit),
    #[error(transparent)]
    Protocol(#[from] ProtocolError),
    #[error("a command reached {delivered} of the pair's 2 workers within {waited:?}")]
    Unresponsive { delivered: usize, waited: Duration },
}
