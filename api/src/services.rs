//! The services of a server named NAME: their names, their payload types and their quality
//! of service, defined once so that the server, which creates them, and the clients, which
//! open them, always agree; and the iceoryx2 configuration every participant uses.

use crate::payloads::{MapPatch, PatchAck, PlanAnswer, PlanQuery, Point, ServerStatus};
use iceoryx2::prelude::*;
use iceoryx2::service::port_factory::request_response;
use transport::folder::euid;
pub use transport::service::Ipc;
use transport::service::{
    Access as Reach, EventPorts, EventService, PubSub, Qos, event, pub_sub, service_name,
};
use transport::{IpcError, ipc_err};

pub type PlanService = request_response::PortFactory<Ipc, PlanQuery, (), [Point], PlanAnswer>;
pub type MapService = PubSub<[u8], MapPatch>;
pub type StatusService = PubSub<ServerStatus, ()>;
pub type AckService = PubSub<PatchAck, ()>;
pub type WakeService = EventService;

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

/// iceoryx2 configuration for the service: the defaults with this user's folder and prefix.
/// A Python client sets the same two values.
pub fn config() -> Result<Config, IpcError> {
    transport::service::config(&file_prefix())
}

/// A node of this user's service participants, in a root folder checked to be private. A
/// server lets iceoryx2 catch Ctrl-C and SIGTERM (its waits end on them); a client library
/// leaves the signals to its program (`SignalHandlingMode::Disabled`).
pub fn node(name: &str, signals: SignalHandlingMode) -> Result<Node<Ipc>, IpcError> {
    transport::service::node(&file_prefix(), name, signals)
}

/// Whether to create the service if it is missing (the server; a restarted server finds the
/// services its clients kept) or only open it (clients: no service, no server).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Access {
    OpenOrCreate,
    Open,
}

impl Access {
    /// How to reach a service this server makes with `qos` if it is missing.
    fn reach<Q>(self, qos: Q) -> Reach<Q> {
        match self {
            Access::OpenOrCreate => Reach::OpenOrCreate(qos),
            Access::Open => Reach::Open,
        }
    }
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

/// Map patches: never overwritten, a publisher whose patch finds the queue full is told so.
pub fn map_service(node: &Node<Ipc>, server: &str, access: Access) -> Result<MapService, IpcError> {
    let qos = Qos {
        nodes: MAX_MAP_PUBLISHERS + 3,
        ..Qos::queue(MAP_QUEUE, MAX_MAP_PUBLISHERS, 2)
    };
    pub_sub(node, &names::map(server), access.reach(qos))
}

/// The server's word on each patch. A publisher that reads its acks late loses the oldest
/// (the server never waits for one).
pub fn ack_service(node: &Node<Ipc>, server: &str, access: Access) -> Result<AckService, IpcError> {
    let qos = Qos {
        overwrite: true,
        nodes: MAX_MAP_PUBLISHERS + 3,
        ..Qos::queue(MAP_QUEUE, 2, MAX_MAP_PUBLISHERS + 2)
    };
    pub_sub(node, &names::map_acks(server), access.reach(qos))
}

/// The server's status, the latest kept for clients that connect later.
pub fn status_service(
    node: &Node<Ipc>,
    server: &str,
    access: Access,
) -> Result<StatusService, IpcError> {
    let subscribers = MAX_CLIENTS + MAX_MAP_PUBLISHERS + 2;
    let qos = Qos {
        nodes: MAX_CLIENTS + MAX_MAP_PUBLISHERS + 3,
        // Clients may hold the status as long as they like.
        borrowed: None,
        ..Qos::latest(2, subscribers)
    };
    pub_sub(node, &names::status(server), access.reach(qos))
}

/// The server's wake-up: every client and map publisher may notify it.
pub fn wake_service(
    node: &Node<Ipc>,
    server: &str,
    access: Access,
) -> Result<WakeService, IpcError> {
    let notifiers = MAX_CLIENTS + MAX_MAP_PUBLISHERS;
    let ports = EventPorts {
        notifiers,
        listeners: 2,
        nodes: notifiers + 3,
    };
    event(node, &names::wake(server), access.reach(ports))
}

/// A client's wake-up, which the client creates and the server notifies.
pub fn client_wake_service(
    node: &Node<Ipc>,
    server: &str,
    client: u64,
    access: Access,
) -> Result<WakeService, IpcError> {
    let ports = EventPorts {
        notifiers: 2,
        listeners: 1,
        nodes: 4,
    };
    event(
        node,
        &names::client_wake(server, client),
        access.reach(ports),
    )
}
