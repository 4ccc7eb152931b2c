//! Why a query could not be answered.

use search::{Grid, QueryError};

/// Why a query could not be answered.
#[derive(Debug, thiserror::Error)]
pub enum PlanError {
    #[error(transparent)]
    Query(#[from] QueryError),
    #[error(transparent)]
    MapChange(#[from] MapChange),
    /// The query ran past its time limit ([`crate::PlanRequest::time_limit`]).
    #[error("planning took longer than its time limit of {limit:?}")]
    OutOfTime { limit: std::time::Duration },
    /// The query's [`crate::Cancel`] was raised while the planner worked on it.
    #[error("canceled")]
    Cancelled,
    /// Ctrl-C or SIGTERM arrived while the planner worked.
    #[error("interrupted")]
    Interrupted,
    /// The planner itself failed (a process group: its error is the source); every later
    /// query fails too.
    #[error("the planner failed")]
    Failed(#[source] Box<dyn std::error::Error + Send + Sync>),
}

impl PlanError {
    /// Whether the error ends the planner (every later query would fail too), rather than
    /// this one query.
    pub fn ends_planner(&self) -> bool {
        matches!(self, PlanError::Failed(_) | PlanError::Interrupted)
    }
}

/// A new map must have the size of the one it replaces: queries and clients hold cells.
pub fn check_same_size(old: &Grid, new: &Grid) -> Result<(), MapChange> {
    if (old.width(), old.height()) == (new.width(), new.height()) {
        Ok(())
    } else {
        Err(MapChange::Size {
            old: (old.width(), old.height()),
            new: (new.width(), new.height()),
        })
    }
}

/// A change of the map a planner cannot take.
#[derive(Debug, Clone, thiserror::Error)]
pub enum MapChange {
    #[error("a {}x{} map cannot replace the {}x{} one", new.0, new.1, old.0, old.1)]
    Size { old: (u32, u32), new: (u32, u32) },
    /// The planner weighs its moves by costs and the change brought none.
    #[error("the map's moves are weighted by costs, and its change brought none")]
    NoCosts,
}
