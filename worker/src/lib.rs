//! One side of one pair of the process group: an A* search that streams the nodes it closes
//! to the other side, mirrors the other side's closed nodes, detects connections, and reports
//! its frontier to the coordinator. The forward and the backward worker run this same loop;
//! what makes them differ is a [`Direction`], which each of their crates defines.
//!
//! A connection is looked for at three moments: when a batch brings a node this side has
//! reached (open or closed), when this side closes (or prunes) a node the mirror holds, and
//! when it closes its target. The first alone already finds every connection between the two
//! closed sets that the coordinator's stopping rule relies on (ARCHITECTURE.md, "The stopping
//! rule, and why it is safe with delayed messages").

mod engine;
mod ports;
mod query;

use engine::SharedMap;
use iceoryx2::prelude::*;
use iceoryx2::waitset::WaitSetRunResult;
use iceoryx2_bb_posix::signal::SignalHandler;
use ports::Ports;
use query::{Carry, Step, Worker};
use search::costs::{CostView, Factors};
use search::grid::check_size;
use search::{Engine, GraphView, GridError, NodeId};
use shared::parent::{die_with_parent, parent_alive};
use shared::{GroupId, Ipc, IpcError, MapHeader, Side, drain, ipc_err};
use std::time::Duration;

/// How long an idle worker sleeps before it checks on its parent again.
const IDLE_CHECK: Duration = Duration::from_millis(100);

/// What makes a worker the forward or the backward one.
pub trait Direction {
    const SIDE: Side;

    /// This side's root and target, from the query's start and goal.
    fn root_and_target(start: NodeId, goal: NodeId) -> (NodeId, NodeId);
}

/// Where a worker belongs.
#[derive(Debug, Clone)]
pub struct WorkerArgs {
    pub group: GroupId,
    pub pair: u32,
    /// The coordinator's pid: the worker leaves when its parent is no longer this process.
    pub parent: u32,
}

#[derive(Debug, thiserror::Error)]
pub enum WorkerError {
    #[error(transparent)]
    Ipc(#[from] IpcError),
    #[error("the coordinator (pid {0}) is gone")]
    Orphaned(u32),
    #[error(
        "the shared map is malformed: {width}x{height} needs {expected} bytes (masks, terrain and any costs), got {found}"
    )]
    MapLength {
        width: u32,
        height: u32,
        expected: usize,
        found: usize,
    },
    #[error("the shared map is malformed")]
    MapSize(#[from] GridError),
    #[error("the shared map names engine code {0}, which is none")]
    MapEngine(u32),
    #[error("a start command names map version {0}, and no such map came")]
    MapMissing(u64),
    #[error("the shared map's cost weight {0} is not a finite number from 0")]
    CostWeight(f64),
}

/// Runs a worker until the coordinator shuts it down, goes away, or a termination signal
/// arrives. A worker whose coordinator was killed removes the group's files as it leaves.
pub fn run<D: Direction>(args: &WorkerArgs) -> Result<(), WorkerError> {
    let result = serve::<D>(args);
    args.group.remove_files_if_abandoned(args.parent);
    result
}

fn serve<D: Direction>(args: &WorkerArgs) -> Result<(), WorkerError> {
    let side = D::SIDE;
    // Install iceoryx2's SIGINT/SIGTERM handlers first, then ask for SIGTERM when the parent
    // dies, then check that it has not died already (the race prctl leaves open).
    let _ = SignalHandler::termination_requested();
    if !die_with_parent(args.parent) {
        return Err(WorkerError::Orphaned(args.parent));
    }
    let node = args.group.node(&format!("{}-{}", side.name(), args.pair))?;
    let ports = Ports::open(&node, args.pair, side)?;
    let waitset = WaitSetBuilder::new()
        .signal_handling_mode(SignalHandlingMode::HandleTerminationRequests)
        .create::<Ipc>()
        .map_err(ipc_err("create a waitset"))?;
    let _guard = waitset
        .attach_notification(&ports.wake)
        .map_err(ipc_err("attach the wake listener"))?;
    // Sleeps until a message arrives; false on a termination request. It polls first only
    // when it was busy until now (its next message is then usually imminent): a worker that
    // wakes to check on its parent and finds nothing goes straight back to sleep, so that an
    // idle group uses no CPU.
    let mut busy = true;
    let mut idle = || -> Result<bool, WorkerError> {
        if !parent_alive(args.parent) {
            return Err(WorkerError::Orphaned(args.parent));
        }
        if std::mem::take(&mut busy) && ports.spin_for_input()? {
            busy = true;
            return Ok(true);
        }
        let result = waitset
            .wait_and_process_once_with_timeout(
                |_| {
                    busy = true;
                    CallbackProgression::Stop
                },
                IDLE_CHECK,
            )
            .map_err(ipc_err("wait for work"))?;
        drain(&ports.wake)?;
        Ok(result != WaitSetRunResult::TerminationRequest)
    };

    ports.send_ready(args.pair, side)?;
    let mut carry = Carry::default();
    loop {
        // The newest map: the one a start command waits for, or the first.
        let map = loop {
            if let Some(map) = ports.map.receive().map_err(ipc_err("receive the map"))? {
                break map;
            }
            // The coordinator publishes a map before any command names it.
            if let Some(version) = carry.wanted_version() {
                return Err(WorkerError::MapMissing(version));
            }
            if !idle()? {
                return Ok(());
            }
        };
        let header = *map.user_header();
        let weight = header.cost_weight;
        if !(weight.is_finite() && weight >= 0.0) {
            return Err(WorkerError::CostWeight(weight));
        }
        let factors = search::costs::factors(weight);
        let shared = map_view(header, map.payload(), &factors)?;
        let engine =
            Engine::from_code(header.engine).ok_or(WorkerError::MapEngine(header.engine))?;
        let mut worker = Worker::new::<D>(args.pair, shared, header.version, carry);
        worker.prepare(engine);
        carry = loop {
            if SignalHandler::termination_requested() {
                return Ok(());
            }
            match worker.step(&ports)? {
                Step::Busy => {}
                Step::Idle => {
                    if !idle()? {
                        return Ok(());
                    }
                }
                Step::Shutdown => return Ok(()),
                Step::NewMap => break worker.into_carry(),
            }
        };
        // The old map's sample goes back here, before the new one is taken.
    }
}

/// The shared map, checked before use: it comes from another process. The payload is the
/// mask table, then the terrain code of every node, both over the padded grid.
fn map_view<'a>(
    header: MapHeader,
    payload: &'a [u8],
    factors: &'a Factors,
) -> Result<SharedMap<'a>, WorkerError> {
    check_size(header.width, header.height)?;
    let nodes = (header.width as usize + 2) * (header.height as usize + 2);
    let weighted = header.cost_weight > 0.0;
    let layers = if weighted { 3 } else { 2 };
    if payload.len() != layers * nodes {
        return Err(WorkerError::MapLength {
            width: header.width,
            height: header.height,
            expected: layers * nodes,
            found: payload.len(),
        });
    }
    let (masks, rest) = payload.split_at(nodes);
    let (terrain, costs) = rest.split_at(nodes);
    let graph = GraphView::new(header.width, header.height, masks);
    let graph = match weighted {
        true => graph.with_costs(CostView::new(costs, factors)),
        false => graph,
    };
    Ok(SharedMap { graph, terrain })
}
