//! The one way both wires make their iceoryx2 nodes and services: a node in this user's
//! private folder under a prefix of its own, and every publish-subscribe and event service
//! from its name, how it is opened and its quality of service.

use crate::folder::{ensure_private_dir, make_private, root_dir};
use crate::{IpcError, ipc_err};
use iceoryx2::prelude::*;
use iceoryx2::service::builder::publish_subscribe::Builder;
use iceoryx2::service::port_factory::{event, publish_subscribe};
use std::fmt::Debug;

/// The iceoryx2 service flavour: shared memory between processes.
pub type Ipc = iceoryx2::service::ipc::Service;
pub type IpcNode = Node<Ipc>;
pub type PubSub<P, H> = publish_subscribe::PortFactory<Ipc, P, H>;
pub type EventService = event::PortFactory<Ipc>;

/// iceoryx2's configuration for the files under `prefix`: the defaults (no config file is
/// read, so no host-wide file changes it) with this user's folder and the prefix.
pub fn config(prefix: &str) -> Result<Config, IpcError> {
    let mut config = Config::default();
    config.global.prefix = FileName::new(prefix.as_bytes()).map_err(ipc_err("file prefix"))?;
    let root = root_dir();
    let root = Path::new(root.to_string_lossy().as_bytes()).map_err(ipc_err("iceoryx2 folder"))?;
    config.global.set_root_path(&root);
    Ok(config)
}

/// A node named `name` under `prefix`, in a root folder checked to be private. The first node
/// of a prefix makes its counter segment world-writable: it is made the owner's alone here.
/// A process that lets iceoryx2 catch Ctrl-C and SIGTERM says so with `signals`; a client
/// library leaves the signals to its program (`SignalHandlingMode::Disabled`).
pub fn node(prefix: &str, name: &str, signals: SignalHandlingMode) -> Result<IpcNode, IpcError> {
    ensure_private_dir(&root_dir())?;
    let name = NodeName::new(name).map_err(ipc_err("node name"))?;
    let node = NodeBuilder::new()
        .name(&name)
        .config(&config(prefix)?)
        .signal_handling_mode(signals)
        .create::<Ipc>()
        .map_err(ipc_err("create an iceoryx2 node"))?;
    make_private(prefix).map_err(ipc_err("make the files private"))?;
    Ok(node)
}

/// How a participant reaches a service, with the quality of service `Q` it makes it with.
/// Opening asks nothing of the quality of service: the participant that made the service
/// knew the numbers (how many pairs, how many clients).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Access<Q> {
    /// Make it: the one participant that owns it.
    Create(Q),
    /// Make it if it is missing: a server, whose clients may have kept it across a restart.
    OpenOrCreate(Q),
    /// Open it as its owner made it.
    Open,
}

impl<Q> Access<Q> {
    /// The quality of service this participant makes the service with, and whether it must
    /// be the one that makes it; `None` when it only opens it.
    fn making(self) -> Option<(Q, bool)> {
        match self {
            Access::Create(qos) => Some((qos, true)),
            Access::OpenOrCreate(qos) => Some((qos, false)),
            Access::Open => None,
        }
    }
}

/// Ports of an event service (a wake-up).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct EventPorts {
    pub notifiers: usize,
    pub listeners: usize,
    /// Nodes that may hold one of them (and the owner's).
    pub nodes: usize,
}

/// Quality of service of a publish-subscribe service.
#[derive(Debug, Clone, Copy)]
pub struct Qos {
    /// Overwrite the oldest sample when a subscriber's buffer is full (else the send fails).
    pub overwrite: bool,
    /// Samples a subscriber holds.
    pub buffer: usize,
    /// Samples kept for a subscriber that connects late.
    pub history: usize,
    pub publishers: usize,
    pub subscribers: usize,
    /// Nodes that may hold a port of it (the publishers' and subscribers', and the owner's).
    pub nodes: usize,
    /// Samples a subscriber may hold at once, when it must be bounded (a latest-value
    /// service's subscribers hold its one sample for good).
    pub borrowed: Option<usize>,
}

impl Qos {
    /// Never overwritten, no history.
    pub const fn queue(buffer: usize, publishers: usize, subscribers: usize) -> Self {
        Self {
            overwrite: false,
            buffer,
            history: 0,
            publishers,
            subscribers,
            nodes: publishers + subscribers + 1,
            borrowed: None,
        }
    }

    /// One sample, kept for whoever connects later.
    pub const fn latest(publishers: usize, subscribers: usize) -> Self {
        Self {
            overwrite: true,
            buffer: 1,
            history: 1,
            publishers,
            subscribers,
            nodes: publishers + subscribers + 1,
            borrowed: Some(1),
        }
    }
}

/// The two shapes of payload (one value, or a slice of them), which iceoryx2 creates and
/// opens through different methods.
pub trait Shape<P: Debug + IceoryxSend + ?Sized, H: Debug + ZeroCopySend> {
    fn create_service(self) -> Result<PubSub<P, H>, IpcError>;
    fn open_or_create_service(self) -> Result<PubSub<P, H>, IpcError>;
    fn open_service(self) -> Result<PubSub<P, H>, IpcError>;
}

impl<P: Debug + ZeroCopySend + IceoryxSend, H: Debug + ZeroCopySend> Shape<P, H>
    for Builder<P, H, Ipc>
{
    fn create_service(self) -> Result<PubSub<P, H>, IpcError> {
        self.create().map_err(ipc_err("create a service"))
    }

    fn open_or_create_service(self) -> Result<PubSub<P, H>, IpcError> {
        self.open_or_create().map_err(ipc_err("open a service"))
    }

    fn open_service(self) -> Result<PubSub<P, H>, IpcError> {
        self.open().map_err(ipc_err("open a service"))
    }
}

impl<T: Debug + ZeroCopySend + IceoryxSend, H: Debug + ZeroCopySend> Shape<[T], H>
    for Builder<[T], H, Ipc>
{
    fn create_service(self) -> Result<PubSub<[T], H>, IpcError> {
        self.create().map_err(ipc_err("create a service"))
    }

    fn open_or_create_service(self) -> Result<PubSub<[T], H>, IpcError> {
        self.open_or_create().map_err(ipc_err("open a service"))
    }

    fn open_service(self) -> Result<PubSub<[T], H>, IpcError> {
        self.open().map_err(ipc_err("open a service"))
    }
}

/// The service name `name`, checked.
pub fn service_name(name: &str) -> Result<ServiceName, IpcError> {
    ServiceName::new(name).map_err(ipc_err(format!("service name {name}")))
}

/// The publish-subscribe service `name`, reached with `access`.
pub fn pub_sub<P, H>(
    node: &IpcNode,
    name: &str,
    access: Access<Qos>,
) -> Result<PubSub<P, H>, IpcError>
where
    P: Debug + IceoryxSend + ?Sized,
    H: Debug + ZeroCopySend,
    Builder<P, H, Ipc>: Shape<P, H>,
{
    let builder = node
        .service_builder(&service_name(name)?)
        .publish_subscribe::<P>()
        .user_header::<H>();
    let Some((qos, create)) = access.making() else {
        return builder.open_service().map_err(|e| e.within(name));
    };
    let builder = builder
        .enable_safe_overflow(qos.overwrite)
        .subscriber_max_buffer_size(qos.buffer.max(1))
        .history_size(qos.history)
        .max_publishers(qos.publishers)
        .max_subscribers(qos.subscribers)
        .max_nodes(qos.nodes);
    let builder = match qos.borrowed {
        Some(borrowed) => builder.subscriber_max_borrowed_samples(borrowed),
        None => builder,
    };
    let result = match create {
        true => builder.create_service(),
        false => builder.open_or_create_service(),
    };
    result.map_err(|e| e.within(name))
}

/// The event service `name` (a wake-up), reached with `access`.
pub fn event(
    node: &IpcNode,
    name: &str,
    access: Access<EventPorts>,
) -> Result<EventService, IpcError> {
    let builder = node.service_builder(&service_name(name)?).event();
    let Some((ports, create)) = access.making() else {
        let service = builder.open().map_err(ipc_err("open a wake-up service"));
        return service.map_err(|e| e.within(name));
    };
    let builder = builder
        .max_notifiers(ports.notifiers)
        .max_listeners(ports.listeners)
        .max_nodes(ports.nodes);
    let result = match create {
        true => builder
            .create()
            .map_err(ipc_err("create a wake-up service")),
        false => (builder.open_or_create()).map_err(ipc_err("open a wake-up service")),
    };
    result.map_err(|e| e.within(name))
}
