//! The messages of the process group. Every type is `#[repr(C)]` and plain data, so that it
//! is written once into shared memory and read in place by the receiver. Kinds are `u32`
//! codes rather than Rust enums: the bytes come from another process, and an enum with an
//! unknown discriminant would be undefined behaviour, while an unknown code is just rejected.

use crate::grid::NodeId;
use crate::robot::Robot;
use iceoryx2::prelude::ZeroCopySend;

/// Marks "no node" in node fields.
pub const NO_NODE: NodeId = NodeId::MAX;

/// Which half of the bidirectional search a worker runs.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Side {
    /// From the start towards the goal.
    Forward,
    /// From the goal towards the start.
    Backward,
}

impl Side {
    pub const BOTH: [Side; 2] = [Side::Forward, Side::Backward];

    pub fn other(self) -> Side {
        match self {
            Side::Forward => Side::Backward,
            Side::Backward => Side::Forward,
        }
    }

    /// Index into per-side arrays.
    pub fn index(self) -> usize {
        self as usize
    }

    /// The code carried in messages.
    pub fn code(self) -> u32 {
        self as u32
    }

    pub fn from_code(code: u32) -> Option<Side> {
        match code {
            0 => Some(Side::Forward),
            1 => Some(Side::Backward),
            _ => None,
        }
    }

    /// The process role and service name component.
    pub fn name(self) -> &'static str {
        match self {
            Side::Forward => "fwd",
            Side::Backward => "bwd",
        }
    }
}

/// Header of the shared map: the mask table of [`crate::Graph`] is the payload.
#[repr(C)]
#[derive(Debug, Clone, Copy, Default, ZeroCopySend)]
#[type_name("twinstar::MapHeader")]
pub struct MapHeader {
    pub width: u32,
    pub height: u32,
}

/// [`Command::kind`]: start a query.
pub const COMMAND_START: u32 = 1;
/// [`Command::kind`]: stop the query and send the half path from `meet` back to the root
/// (`meet` is [`NO_NODE`] when there is no path).
pub const COMMAND_STOP: u32 = 2;
/// [`Command::kind`]: leave the process.
pub const COMMAND_SHUTDOWN: u32 = 3;

/// [`Command::meet_rule`]: run until the coordinator proves the best connection optimal.
pub const MEET_OPTIMAL: u32 = 0;
/// [`Command::meet_rule`]: the paper's rule (d1 + d2 >= d and a node closed on both sides).
pub const MEET_PAPER: u32 = 1;

/// From the coordinator to both workers of a pair.
#[repr(C)]
#[derive(Debug, Clone, Copy, Default, ZeroCopySend)]
#[type_name("twinstar::Command")]
pub struct Command {
    pub kind: u32,
    /// Heuristic code ([`crate::Heuristic::code`]).
    pub heuristic: u32,
    pub query: u64,
    pub start: NodeId,
    pub goal: NodeId,
    /// For [`COMMAND_STOP`]: the meeting node.
    pub meet: NodeId,
    pub meet_rule: u32,
    /// Expansions between two batches (and reports).
    pub batch: u32,
    /// 1: prune with the other side's bounds (NBA*), 0: plain A* on each side.
    pub prune: u32,
    /// 1: send every node this side closes with the half path (for pictures).
    pub explored: u32,
}

/// One closed node as streamed to the other side.
#[repr(C)]
#[derive(Debug, Clone, Copy, Default, PartialEq, ZeroCopySend)]
#[type_name("twinstar::ClosedNode")]
pub struct ClosedNode {
    pub node: NodeId,
    pub parent: NodeId,
    pub g: f64,
}

/// Header of a batch of [`ClosedNode`]s.
#[repr(C)]
#[derive(Debug, Clone, Copy, Default, ZeroCopySend)]
#[type_name("twinstar::BatchHeader")]
pub struct BatchHeader {
    pub query: u64,
    /// 1 for the first batch of a query, then consecutive.
    pub seq: u64,
    /// The sender's smallest f and best connection when it sent the batch: the receiver's
    /// pruning bounds. The receiver adopts the connection, so that the report showing a
    /// frontier raised by pruning always carries the connection that justified the pruning.
    pub fmin: f64,
    pub best: f64,
    pub best_node: NodeId,
    pub reserved: u32,
}

/// [`Report::state`]: still expanding.
pub const STATE_SEARCHING: u32 = 0;
/// [`Report::state`]: the side closed its target.
pub const STATE_REACHED: u32 = 1;
/// [`Report::state`]: the side's open list is empty.
pub const STATE_EXHAUSTED: u32 = 2;
/// [`Report::state`]: the worker is up and connected, before any query (`query` is 0).
pub const STATE_READY: u32 = 3;
/// [`Report::state`]: the worker refused the job (a malformed command).
pub const STATE_REJECTED: u32 = 4;

/// A worker's frontier, sent to the coordinator after every batch it publishes.
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, ZeroCopySend)]
#[type_name("twinstar::Report")]
pub struct Report {
    pub query: u64,
    pub pair: u32,
    pub side: u32,
    pub state: u32,
    /// Best connection through any node known to both sides.
    pub meet: NodeId,
    /// Best connection through a node closed on both sides (the paper's merge).
    pub meet_closed: NodeId,
    /// The sender's process id: tells a restarted worker's reports from those its dead
    /// predecessor sent just before it died.
    pub pid: u32,
    /// Batches this side has published in this query (all nodes closed before this report).
    pub sent: u64,
    /// Batches of the other side this side has processed.
    pub seen: u64,
    /// Smallest f and g on the open list (infinite when it is empty).
    pub fmin: f64,
    pub gmin: f64,
    /// Cost through `meet` (infinite when none).
    pub cost: f64,
    /// Cost through `meet_closed` (infinite when none).
    pub cost_closed: f64,
    /// Straight-line distance of the last expanded node from this side's root (the paper's
    /// d1 or d2).
    pub reach: f64,
    pub expansions: u64,
}

/// Header of a half path: the payload runs from the worker's root to the meeting node.
#[repr(C)]
#[derive(Debug, Clone, Copy, Default, ZeroCopySend)]
#[type_name("twinstar::HalfHeader")]
pub struct HalfHeader {
    pub query: u64,
    pub pair: u32,
    pub side: u32,
    /// 1 when the payload holds the path, 0 when there is none (no path, or the meeting
    /// node is unknown to this side: a protocol error the coordinator reports).
    pub found: u32,
    /// The payload's last `explored` nodes are the nodes this side closed (when the start
    /// command asked for them); the path comes before them.
    pub explored: u32,
    pub expansions: u64,
    pub batches_sent: u64,
    pub nodes_sent: u64,
    pub batches_received: u64,
    pub reports_sent: u64,
    /// Time spent sending and receiving, and time spent expanding, in nanoseconds.
    pub messaging_ns: u64,
    pub search_ns: u64,
}

/// Header of a request to the tracker: the robot, and whether to simulate it. The payload is
/// the grid path as node ids (the padded ids of [`crate::Grid`]).
#[repr(C)]
#[derive(Debug, Clone, Copy, Default, ZeroCopySend)]
#[type_name("twinstar::TrackRequest")]
pub struct TrackRequest {
    /// 1 and up; 0 asks the tracker to leave.
    pub query: u64,
    pub robot: Robot,
    /// 1: also simulate the robot.
    pub track: u32,
    pub reserved: u32,
}

/// Header of the tracker's answer. The payload is the result as JSON: one message per query,
/// of variable shape (corners, samples, trajectories), so it is not worth a fixed layout.
#[repr(C)]
#[derive(Debug, Clone, Copy, Default, ZeroCopySend)]
#[type_name("twinstar::TrackResult")]
pub struct TrackResult {
    pub query: u64,
    /// 1 when the payload is the result, 0 when the request was rejected (the payload is
    /// then the reason, as text).
    pub ok: u32,
    pub reserved: u32,
}
