//! The process group's iceoryx2 services: their names, their payload types and their quality
//! of service, defined once here so that the coordinator, which creates every service, and
//! the workers, which open them, always agree.

use crate::messages::*;
use iceoryx2::prelude::*;
use iceoryx2::service::builder::publish_subscribe::Builder;
use search::NodeId;
use std::fmt::Debug;
use transport::IpcError;
use transport::service::{self, Access as Reach, EventPorts, PubSub, Qos, Shape};
pub use transport::service::{Ipc, IpcNode};
pub type MapService = PubSub<[u8], MapHeader>;
pub type CommandService = PubSub<Command, ()>;
pub type ClosedService = PubSub<[ClosedNode], BatchHeader>;
pub type ReportService = PubSub<Report, ()>;
pub type HalfService = PubSub<[NodeId], HalfHeader>;
pub type WakeService = service::EventService;
pub type TerrainService = PubSub<[u8], MapHeader>;
pub type TrackRequestService = PubSub<[NodeId], TrackRequest>;
pub type TrackResultService = PubSub<[u8], TrackResult>;

/// Batches a subscriber can hold before the sender has to wait (and drain its own input).
pub const CLOSED_BUFFER: usize = 64;
/// Commands (and half paths, and tracker messages) a receiver can have pending.
const COMMAND_BUFFER: usize = 16;
/// Reports the coordinator can have pending per worker. Older ones are overwritten, which
/// is safe: the stopping rule only ever gets more conservative with fewer reports.
const REPORT_BUFFER: usize = 256;
/// Extra ports on every service, for tools and fault-injection tests.
const SPARE_PORTS: usize = 2;

/// Whether to create a service with its quality of service (the coordinator) or open the
/// existing one (the workers).
#[derive(Debug, Clone, Copy)]
pub enum Access {
    Create { pairs: usize },
    Open,
}

/// Service names of one group. Names need not carry the group: the file prefix separates
/// groups already.
pub mod names {
    use crate::messages::Side;

    pub const MAP: &str = "map";
    pub const REPORTS: &str = "reports";
    pub const HALVES: &str = "halves";
    pub const COORDINATOR_WAKE: &str = "coordinator/wake";
    pub const TERRAIN: &str = "tracker/terrain";
    pub const TRACK_REQUESTS: &str = "tracker/requests";
    pub const TRACK_RESULTS: &str = "tracker/results";
    pub const TRACKER_WAKE: &str = "tracker/wake";

    pub fn commands(pair: u32) -> String {
        format!("pair/{pair}/commands")
    }

    pub fn closed(pair: u32, side: Side) -> String {
        format!("pair/{pair}/{}/closed", side.name())
    }

    pub fn wake(pair: u32, side: Side) -> String {
        format!("pair/{pair}/{}/wake", side.name())
    }
}

/// Creates (with `qos`, for a group of `pairs` pairs) or opens the service `name`: the one
/// constructor of every publish-subscribe service of the group. Every service gets
/// [`SPARE_PORTS`] more ports than it needs.
fn pubsub<P, H>(
    node: &IpcNode,
    name: &str,
    access: Access,
    qos: impl FnOnce(usize) -> Qos,
) -> Result<PubSub<P, H>, IpcError>
where
    P: Debug + IceoryxSend + ?Sized,
    H: Debug + ZeroCopySend,
    Builder<P, H, Ipc>: Shape<P, H>,
{
    let name = format!("twinstar/{name}");
    match access {
        Access::Create { pairs } => {
            let qos = qos(pairs);
            let qos = Qos {
                publishers: qos.publishers + SPARE_PORTS,
                subscribers: qos.subscribers + SPARE_PORTS,
                nodes: qos.nodes + SPARE_PORTS,
                ..qos
            };
            service::pub_sub(node, &name, Reach::Create(qos))
        }
        Access::Open => service::pub_sub(node, &name, Reach::Open),
    }
}

/// The map: one sample, kept in history for every worker that connects.
pub fn map_service(node: &IpcNode, access: Access) -> Result<MapService, IpcError> {
    pubsub(node, names::MAP, access, |pairs| Qos::latest(1, 2 * pairs))
}

/// Commands from the coordinator to one pair.
pub fn command_service(
    node: &IpcNode,
    pair: u32,
    access: Access,
) -> Result<CommandService, IpcError> {
    pubsub(node, &names::commands(pair), access, |_| {
        Qos::queue(COMMAND_BUFFER, 1, 2)
    })
}

/// The closed-set stream of one side of one pair. Never overwrites: a lost batch would make
/// the stopping rule unsound, so a full buffer makes the sender wait and retry.
pub fn closed_service(
    node: &IpcNode,
    pair: u32,
    side: Side,
    access: Access,
) -> Result<ClosedService, IpcError> {
    pubsub(node, &names::closed(pair, side), access, |_| {
        Qos::queue(CLOSED_BUFFER, 1, 1)
    })
}

/// Frontier reports from every worker to the coordinator. May overwrite: fewer reports only
/// make the rule stop later.
pub fn report_service(node: &IpcNode, access: Access) -> Result<ReportService, IpcError> {
    pubsub(node, names::REPORTS, access, |pairs| Qos {
        overwrite: true,
        ..Qos::queue(REPORT_BUFFER, 2 * pairs, 1)
    })
}

/// Half paths from the workers to the coordinator.
pub fn half_service(node: &IpcNode, access: Access) -> Result<HalfService, IpcError> {
    pubsub(node, names::HALVES, access, |pairs| {
        Qos::queue(COMMAND_BUFFER, 2 * pairs, 1)
    })
}

/// The map's terrain for the tracker (which needs obstacles, not moves), shared once.
pub fn terrain_service(node: &IpcNode, access: Access) -> Result<TerrainService, IpcError> {
    pubsub(node, names::TERRAIN, access, |_| Qos::latest(1, 1))
}

/// Paths to smooth, from the coordinator to the tracker.
pub fn track_request_service(
    node: &IpcNode,
    access: Access,
) -> Result<TrackRequestService, IpcError> {
    pubsub(node, names::TRACK_REQUESTS, access, |_| {
        Qos::queue(COMMAND_BUFFER, 1, 1)
    })
}

/// Smoothed and tracked paths, from the tracker to the coordinator.
pub fn track_result_service(
    node: &IpcNode,
    access: Access,
) -> Result<TrackResultService, IpcError> {
    pubsub(node, names::TRACK_RESULTS, access, |_| {
        Qos::queue(COMMAND_BUFFER, 1, 1)
    })
}

/// The event a process sleeps on. Every message is followed by a notification of its
/// receiver, so that a process with nothing to do blocks instead of polling.
pub fn wake_service(node: &IpcNode, name: &str, access: Access) -> Result<WakeService, IpcError> {
    let name = format!("twinstar/{name}");
    match access {
        // Every process of the group (2 per pair, the tracker, the coordinator) may wake a
        // receiver through up to two senders of its own.
        Access::Create { pairs } => {
            let ports = EventPorts {
                notifiers: 2 * (2 * pairs + 2) + SPARE_PORTS,
                listeners: 1 + SPARE_PORTS,
                nodes: 2 * pairs + 1 + SPARE_PORTS,
            };
            service::event(node, &name, Reach::Create(ports))
        }
        Access::Open => service::event(node, &name, Reach::Open),
    }
}
