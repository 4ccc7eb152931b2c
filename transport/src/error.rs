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
    /// Whether a service or port could not be reached because as many participants as it
    /// takes are there already (its nodes, clients, publishers, subscribers, notifiers or
    /// listeners): it exists and is full, which is not "gone".
    pub fn is_full(&self) -> bool {
        use iceoryx2::port::listener::ListenerCreateError as Listener;
        use iceoryx2::port::notifier::NotifierCreateError as Notifier;
        use iceoryx2::port::publisher::PublisherCreateError as Publisher;
        use iceoryx2::port::subscriber::SubscriberCreateError as Subscriber;
        use iceoryx2::service::builder::event::EventOpenError as Event;
        use iceoryx2::service::builder::publish_subscribe::PublishSubscribeOpenError as PubSub;
        use iceoryx2::service::builder::request_response::RequestResponseOpenError as ReqRes;
        use iceoryx2::service::port_factory::client::ClientCreateError as Client;
        let IpcError::Failed { source, .. } = self else {
            return false;
        };
        matches!(
            source.downcast_ref::<ReqRes>(),
            Some(ReqRes::ExceedsMaxNumberOfNodes)
        ) || matches!(
            source.downcast_ref::<PubSub>(),
            Some(PubSub::ExceedsMaxNumberOfNodes)
        ) || matches!(
            source.downcast_ref::<Event>(),
            Some(Event::ExceedsMaxNumberOfNodes)
        ) || matches!(
            source.downcast_ref::<Client>(),
            Some(Client::ExceedsMaxSupportedClients)
        ) || matches!(
            source.downcast_ref::<Publisher>(),
            Some(Publisher::ExceedsMaxSupportedPublishers)
        ) || matches!(
            source.downcast_ref::<Subscriber>(),
            Some(Subscriber::ExceedsMaxSupportedSubscribers)
        ) || matches!(
            source.downcast_ref::<Notifier>(),
            Some(Notifier::ExceedsMaxSupportedNotifiers)
        ) || matches!(
            source.downcast_ref::<Listener>(),
            Some(Listener::ExceedsMaxSupportedListeners)
        )
    }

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
