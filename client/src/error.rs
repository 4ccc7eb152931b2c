//! What can go wrong with a call.

use std::time::Duration;
use twinstar_api::{IpcError, UnknownCode};

#[derive(Debug, thiserror::Error)]
pub enum ClientError {
    /// No server of that name is up (for this user).
    #[error(
        "no twinstar server `{name}` is running (start one with `twinstar serve --name {name}`)"
    )]
    NoServer { name: String },
    /// The server died while the call waited for it.
    #[error("the twinstar server `{name}` (pid {pid}) died during the call")]
    ServerDied { name: String, pid: u32 },
    /// The server lives but did not answer in time: it is busy (with a long query) or
    /// stopped.
    #[error(
        "the twinstar server `{name}` (pid {pid}) is running but did not answer within \
         {waited:?} (busy with a long query, or stopped)"
    )]
    Timeout {
        name: String,
        pid: u32,
        waited: Duration,
    },
    /// The server takes as many clients (or map publishers) as are connected already.
    #[error(
        "the twinstar server `{name}` is full: it takes {} client processes and {} map \
         publishers at once ({context})",
        twinstar_api::services::MAX_CLIENTS,
        twinstar_api::services::MAX_MAP_PUBLISHERS
    )]
    Full { name: String, context: String },
    /// The server refused the query: a cell off the map or blocked, a value out of range.
    #[error("query refused: {0}")]
    Refused(String),
    /// The query ran past its time limit (the server's `--max-planning-time` or the
    /// query's own); the reason says which.
    #[error("{0}")]
    OutOfTime(String),
    /// The server could not plan (its process group failed).
    #[error("the server failed: {0}")]
    Failed(String),
    /// The server refused a map patch.
    #[error("map patch version {version} refused: {reason}")]
    PatchRefused { version: u64, reason: String },
    /// A patch whose cells do not match its rectangle, refused before it is sent.
    #[error("map patch version {version}: {cells} cells for a {width}x{height} rectangle")]
    PatchSize {
        version: u64,
        cells: usize,
        width: u32,
        height: u32,
    },
    /// The server's queue of map patches is full.
    #[error("the server's map patch queue is full")]
    PatchQueueFull,
    /// An answer with a code this client does not know: server and client differ in version.
    #[error("the server's answer is malformed")]
    Malformed(#[from] UnknownCode),
    /// An answer whose payload does not have the length its header says.
    #[error("the server's answer says {said} points and holds {sent}")]
    PathLength { said: usize, sent: usize },
    #[error(transparent)]
    Service(#[from] IpcError),
}

impl ClientError {
    /// Whether the connection is of no more use: the server is gone or broken.
    pub(crate) fn drops_connection(&self) -> bool {
        matches!(
            self,
            ClientError::NoServer { .. }
                | ClientError::ServerDied { .. }
                | ClientError::Full { .. }
                | ClientError::Timeout { .. }
                | ClientError::Service(_)
                | ClientError::Malformed(_)
                | ClientError::PathLength { .. }
        )
    }
}
