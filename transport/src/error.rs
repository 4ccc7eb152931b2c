//! The one error of the transport, for both wires.

use crate::folder::FolderError;
use std::error::Error;
use std::sync::Arc;

/// A failed iceoryx2 (or file system) operation: what was being done, with the cause as the
/// source. Cloneable, so that a broken group can give the same error to every later query.
#[derive(Debug, Clone, thiserror::Error)]
pub enum IpcError {
    #[error("{context}")]
    Failed {
        context: String,
        #[source]
        source: Arc<dyn Error + Send + Sync>,
    },
    /// iceoryx2's folder is not this user's alone.
    #[error(transparent)]
    Folder(#[from] Arc<FolderError>),
    /// A name a service or node cannot take.
    #[error("`{0}` is not a server name (1-32 letters, digits, `-` and `_`)")]
    BadName(String),
    /// A message that must arrive reached no receiver: its buffer is full or it is gone.
    #[error("{context}: no receiver took it (its buffer is full or it is gone)")]
    Undelivered { context: &'static str },
}

impl IpcError {
    /// The same error, saying which service it concerns.
    pub fn within(self, service: &str) -> Self {
        match self {
            IpcError::Failed { context, source } => IpcError::Failed {
                context: format!("{context} ({service})"),
                source,
            },
            other => other,
        }
    }
}

/// Maps an error into an [`IpcError`] that says what was being done.
pub fn ipc_err<E: Error + Send + Sync + 'static>(
    context: impl Into<String>,
) -> impl FnOnce(E) -> IpcError {
    move |source| IpcError::Failed {
        context: context.into(),
        source: Arc::new(source),
    }
}

impl From<FolderError> for IpcError {
    fn from(error: FolderError) -> Self {
        IpcError::Folder(Arc::new(error))
    }
}
