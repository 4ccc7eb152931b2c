//! The services of a server named NAME: their names, their payload types and their quality
//! of service, defined once so that the server, which creates them, and the clients, which
//! open them, always agree; and the iceoryx2 configuration every participant uses.

use crate::payloads::{MapPatch, PatchAck, PlanAnswer, PlanQuery, Point, ServerStatus};
use iceoryx2::prelude::*;
use iceoryx2::service::port_factory::{event, publish_subscribe, request_response};
use transport::folder::{ensure_private_dir, euid, root_dir};
use transport::{IpcError, ipc_err};

/// The iceoryx2 service flavour: shared memory between processes.
pub type Ipc = iceoryx2::service::ipc::Service;
pub type PlanService = request_response::PortFactory<Ipc, PlanQuery, (), [Point], PlanAnswer>;
pub type MapService = publish_subscribe::PortFactory<Ipc, [u8], MapPatch>;
pub type StatusService = publish_subscribe::PortFactory<Ipc, ServerStatus, ()>;
pub type AckService = publish_subscribe::PortFactory<Ipc, PatchAck, ()>;
pub type WakeService = event::PortFactory<Ipc>;

/// Client processes a server takes at once.
pub const MAX_CLIENTS: usize = 64;
/// Requests one client may have in flight.
pub const MAX_REQUESTS_PER_CLIENT: usize = 4;
/// Processes that may publish map patches at once.
pub const MAX_MAP_PUBLISHERS: usize = 8;
/// Map patches the server can have pending; a publisher whose patch finds the queue full is
/// told so (it is never dropped in silence).
pub const MAP_QUEUE: usize = 64;

/// The names of a server's services.
pub mod names {
    /// Checks a server name: short, and made of characters every file system and service
    /// name takes.
    pub fn check(name: &str) -> Result<(), transport::IpcError> {
        let valid = !name.is_empty()
            && name.len() <= 32
            && name
                .bytes()
                .all(|b| b.is_ascii_alphanumeric() || b == b'-' || b == b'_');
        if valid {
            Ok(())
        } else {
            Err(transport::IpcError::BadName(name.to_string()))
        }
    }

    pub fn plan(server: &str) -> String {
        format!("twinstar/{server}/plan")
    }

    pub fn map(server: &str) -> String {
        format!("twinstar/{server}/map")
    }

    pub fn map_acks(server: &str) -> String {
        format!("twinstar/{server}/map_acks")
    }

    pub fn status(server: &str) -> String {
        format!("twinstar/{server}/status")
    }

    /// The event clients notify after each request (and map publishers after each patch).
    pub fn wake(server: &str) -> String {
        format!("twinstar/{server}/wake")
    }

    /// The event the server notifies when it has answered the client `client`.
    pub fn client_wake(server: &str, client: u64) -> String {
        format!("twinstar/{server}/client/{client:016x}/wake")
    }
}

/// The prefix of every shared-memory file of this user's servers and clients: `/dev/shm` is
/// shared by every user, so the user is part of it.
pub fn file_prefix() -> String {
    format!("iox2_twinstar{}_", euid())
}

/// iceoryx2 configuration for the service: the defaults (no config file is read, so no
/// host-wide file changes it) with this user's folder and prefix. A Python client sets the
/// same two values.
pub fn config() -> Result<Config, IpcError> {
    let mut config = Config::default();
    config.global.prefix =
        FileName::new(file_prefix().as_bytes()).map_err(ipc_err("service file prefix"))?;
    let root = root_dir();
    config.global.set_root_path(
        &Path::new(root.to_string_lossy().as_bytes()).map_err(ipc_err("iceoryx2 root folder"))?,
    );
    Ok(config)
}

/// A node of this user's service participants, in a root folder checked to be private. A
/// server lets iceoryx2 catch Ctrl-C and SIGTERM (its waits end on them); a client library
/// leaves the signals to its program (`SignalHandlingMode::Disabled`).
pub fn node(name: &str, signals: SignalHandlingMode) -> Result<Node<Ipc>, IpcError> {
    ensure_private_dir(&root_dir())?;
    let name = NodeName::new(name).map_err(ipc_err("node name"))?;
    let node = NodeBuilder::new()
        .name(&name)
        .config(&config()?)
        .signal_handling_mode(signals)
        .create::<Ipc>()
        .map_err(ipc_err("create an iceoryx2 node"))?;
    // The first node of the prefix made its counter segment, world-writable.
    transport::folder::make_private(&file_prefix())
        .map_err(ipc_err("make the service's files private"))?;
    Ok(node)
}

fn service_name(name: &str) -> Result<ServiceName, IpcError> {
    ServiceName::new(name).map_err(ipc_err(format!("service name {name}")))
}

/// Whether to create the service if it is missing (the server; a restarted server finds the
/// services its clients kept) or only open it (clients: no service, no server).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Access {
    OpenOrCreate,
    Open,
}

pub fn plan_service(
    node: &Node<Ipc>,
    server: &str,
    access: Access,
) -> Result<PlanService, IpcError> {
    let name = names::plan(server);
    let builder = node
        .service_builder(&service_name(&name)?)
        .request_response::<PlanQuery, [Point]>()
        .response_user_header::<PlanAnswer>()
        .max_servers(1)
        .max_clients(MAX_CLIENTS)
        .max_active_requests_per_client(MAX_REQUESTS_PER_CLIENT)
        .max_response_buffer_size(1)
        .max_nodes(MAX_CLIENTS + 2);
    let context = format!("open the service {name}");
    match access {
        Access::OpenOrCreate => builder.open_or_create().map_err(ipc_err(context)),
        Access::Open => builder.open().map_err(ipc_err(context)),
    }
}

pub fn map_service(node: &Node<Ipc>, server: &str, access: Access) -> Result<MapService, IpcError> {
    let name = names::map(server);
    let builder = node
        .service_builder(&service_name(&name)?)
        .publish_subscribe::<[u8]>()
        .user_header::<MapPatch>()
        .enable_safe_overflow(false)
        .subscriber_max_buffer_size(MAP_QUEUE)
        .history_size(0)
        .max_publishers(MAX_MAP_PUBLISHERS)
        .max_subscribers(2)
        .max_nodes(MAX_MAP_PUBLISHERS + 3);
    let context = format!("open the service {name}");
    match access {
        Access::OpenOrCreate => builder.open_or_create().map_err(ipc_err(context)),
        Access::Open => builder.open().map_err(ipc_err(context)),
    }
}

/// The server's word on each patch. A publisher that reads its acks late loses the oldest
/// (the server never waits for one).
pub fn ack_service(node: &Node<Ipc>, server: &str, access: Access) -> Result<AckService, IpcError> {
    let name = names::map_acks(server);
    let builder = node
        .service_builder(&service_name(&name)?)
        .publish_subscribe::<PatchAck>()
        .enable_safe_overflow(true)
        .subscriber_max_buffer_size(MAP_QUEUE)
        .history_size(0)
        .max_publishers(2)
        .max_subscribers(MAX_MAP_PUBLISHERS + 2)
        .max_nodes(MAX_MAP_PUBLISHERS + 3);
    let context = format!("open the service {name}");
    match access {
        Access::OpenOrCreate => builder.open_or_create().map_err(ipc_err(context)),
        Access::Open => builder.open().map_err(ipc_err(context)),
    }
}

pub fn status_service(
    node: &Node<Ipc>,
    server: &str,
    access: Access,
) -> Result<StatusService, IpcError> {
    let name = names::status(server);
    let builder = node
        .service_builder(&service_name(&name)?)
        .publish_subscribe::<ServerStatus>()
        .enable_safe_overflow(true)
        .subscriber_max_buffer_size(1)
        .history_size(1)
        .max_publishers(2)
        .max_subscribers(MAX_CLIENTS + MAX_MAP_PUBLISHERS + 2)
        .max_nodes(MAX_CLIENTS + MAX_MAP_PUBLISHERS + 3);
    let context = format!("open the service {name}");
    match access {
        Access::OpenOrCreate => builder.open_or_create().map_err(ipc_err(context)),
        Access::Open => builder.open().map_err(ipc_err(context)),
    }
}

/// The server's wake-up: every client and map publisher may notify it.
pub fn wake_service(
    node: &Node<Ipc>,
    server: &str,
    access: Access,
) -> Result<WakeService, IpcError> {
    event_service(
        node,
        &names::wake(server),
        access,
        MAX_CLIENTS + MAX_MAP_PUBLISHERS,
        2,
    )
}

/// A client's wake-up, which the client creates and the server notifies.
pub fn client_wake_service(
    node: &Node<Ipc>,
    server: &str,
    client: u64,
    access: Access,
) -> Result<WakeService, IpcError> {
    event_service(node, &names::client_wake(server, client), access, 2, 1)
}

fn event_service(
    node: &Node<Ipc>,
    name: &str,
    access: Access,
    notifiers: usize,
    listeners: usize,
) -> Result<WakeService, IpcError> {
    let builder = node
        .service_builder(&service_name(name)?)
        .event()
        .max_notifiers(notifiers)
        .max_listeners(listeners)
        .max_nodes(notifiers + listeners + 1);
    let context = format!("open the service {name}");
    match access {
        Access::OpenOrCreate => builder.open_or_create().map_err(ipc_err(context)),
        Access::Open => builder.open().map_err(ipc_err(context)),
    }
}
