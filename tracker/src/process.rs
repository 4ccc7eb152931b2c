//! `twinstar tracker`: the group's tracker process. It receives the map's terrain once, then
//! grid paths with a robot, and answers each with the smooth path and the simulated runs.

use crossbeam_channel::RecvTimeoutError;
use iceoryx2::port::listener::ListenerWaitError;
use iceoryx2::port::subscriber::Subscriber;
use iceoryx2_bb_posix::signal::SignalHandler;
use search::costs::CostLayer;
use search::{Grid, NodeId};
use shared::*;
use smoothing::costs::{CostAware, DEFAULT_TOLERANCE};
use smoothing::pipeline;
use std::sync::Arc;
use std::time::Duration;

/// How long the tracker sleeps before it checks on its parent again.
const IDLE_CHECK: Duration = Duration::from_millis(100);
/// How often the tracker looks at its parent while a job runs.
const WATCH_PERIOD: Duration = Duration::from_millis(50);

#[derive(Debug, thiserror::Error)]
pub enum TrackerError {
    #[error(transparent)]
    Ipc(#[from] IpcError),
    #[error(transparent)]
    Orphaned(#[from] Orphaned),
    #[error("a smoothing job failed (its thread panicked)")]
    JobFailed,
    #[error("the shared terrain is malformed ({width}x{height}, {len} bytes)")]
    Terrain { width: u32, height: u32, len: usize },
}

/// Runs the tracker until the coordinator goes away or a termination signal arrives. A
/// tracker whose coordinator was killed removes the group's files as it leaves.
pub fn run(group: &GroupId, parent: u32) -> Result<(), TrackerError> {
    run_child(group, parent, |child| serve(group, child))
}

fn serve(group: &GroupId, child: Child) -> Result<(), TrackerError> {
    let node = group.node("tracker")?;
    let terrain = terrain_service(&node, Access::Open)?
        .subscriber_builder()
        .create()
        .map_err(ipc_err("subscribe to the terrain"))?;
    let requests = track_request_service(&node, Access::Open)?
        .subscriber_builder()
        .create()
        .map_err(ipc_err("subscribe to track requests"))?;
    let results = Sender::new(
        track_result_service(&node, Access::Open)?
            .publisher_builder()
            .initial_max_slice_len(1 << 16)
            .allocation_strategy(iceoryx2::prelude::AllocationStrategy::PowerOfTwo)
            .create()
            .map_err(ipc_err("publish track results"))?,
        vec![
            wake_service(&node, names::COORDINATOR_WAKE, Access::Open)?
                .notifier_builder()
                .create()
                .map_err(ipc_err("notify the coordinator"))?,
        ],
        "a track result",
    );
    let wake_me = wake_service(&node, names::TRACKER_WAKE, Access::Open)?
        .listener_builder()
        .create()
        .map_err(ipc_err("listen for wake-ups"))?;
    // Tell the coordinator the ports are up (it waits for this before sharing the map): a
    // result for query 0.
    results.send_slice(TrackResult::default(), &[])?;

    let sleep = || -> Result<bool, TrackerError> {
        if !child.wanted()? {
            return Ok(false);
        }
        match wake_me.timed_wait(|_| {}, IDLE_CHECK) {
            Ok(_) | Err(ListenerWaitError::InterruptSignal) => {}
            Err(e) => return Err(ipc_err("wait for requests")(e).into()),
        }
        Ok(!SignalHandler::termination_requested())
    };
    let mut map = loop {
        if let Some(map) = newest_terrain(&terrain)? {
            break map;
        }
        if !sleep()? {
            return Ok(());
        }
    };
    let smoother = Smoother::start();
    loop {
        while let Some(request) = requests
            .receive()
            .map_err(ipc_err("receive a track request"))?
        {
            let header = *request.user_header();
            if header.query == 0 {
                return Ok(()); // the coordinator's shutdown
            }
            if header.map_version != map.version
                && let Some(newer) = newest_terrain(&terrain)?
            {
                map = newer;
            }
            let answer = if header.map_version == map.version {
                smoother.run(child, &map, header, request.payload())?
            } else {
                let version = map.version;
                Some(Err(format!(
                    "no terrain of map version {} (have {version})",
                    header.map_version
                )))
            };
            let Some(answer) = answer else {
                return Ok(()); // a termination request
            };
            let (ok, bytes) = match &answer {
                Ok(json) => (1, json.as_bytes()),
                Err(reason) => {
                    tracing::error!(query = header.query, reason, "rejected a track request");
                    (0, reason.as_bytes())
                }
            };
            let result = TrackResult {
                query: header.query,
                ok,
                reserved: 0,
            };
            results.send_slice(result, bytes)?;
        }
        if !sleep()? {
            return Ok(());
        }
    }
}

/// The terrain of one map version.
struct Terrain {
    grid: Arc<Grid>,
    /// The costs paths keep to, when the map has any.
    costs: Option<Arc<CostLayer>>,
    version: u64,
}

/// The newest terrain published since the last call, if any.
fn newest_terrain(
    terrain: &Subscriber<Ipc, [u8], MapHeader>,
) -> Result<Option<Terrain>, TrackerError> {
    let mut newest = None;
    while let Some(sample) = terrain.receive().map_err(ipc_err("receive the terrain"))? {
        let header = *sample.user_header();
        let payload = sample.payload();
        let bad = || TrackerError::Terrain {
            width: header.width,
            height: header.height,
            len: payload.len(),
        };
        let cells = header.width as usize * header.height as usize;
        let (codes, costs) = match header.weighted != 0 {
            true if payload.len() == 2 * cells => payload.split_at(cells),
            false => (payload, &[][..]),
            true => return Err(bad()),
        };
        let grid = Grid::from_terrain_codes(header.width, header.height, codes).ok_or_else(bad)?;
        let costs = match header.weighted != 0 {
            true => Some(Arc::new(
                CostLayer::from_cells(header.width, header.height, costs.to_vec())
                    .map_err(|_| bad())?,
            )),
            false => None,
        };
        newest = Some(Terrain {
            grid: Arc::new(grid),
            costs,
            version: header.version,
        });
    }
    Ok(newest)
}

/// The thread that smooths, one for the tracker's life, so that the main thread can watch
/// the parent and for termination requests while a job runs: a long job never keeps the
/// tracker alive after its coordinator (an orphan leaves within [`WATCH_PERIOD`]).
struct Smoother {
    jobs: crossbeam_channel::Sender<Job>,
    answers: crossbeam_channel::Receiver<Result<String, String>>,
}

/// A path to smooth, with the terrain (and costs) to smooth it against.
type Job = (Arc<Grid>, Option<Arc<CostLayer>>, TrackRequest, Vec<NodeId>);

impl Smoother {
    fn start() -> Self {
        let (jobs, queue) = crossbeam_channel::bounded::<Job>(1);
        let (done, answers) = crossbeam_channel::bounded(1);
        std::thread::spawn(move || {
            for (grid, costs, header, nodes) in queue {
                if done
                    .send(answer(&grid, costs.as_deref(), &header, &nodes))
                    .is_err()
                {
                    break;
                }
            }
        });
        Self { jobs, answers }
    }

    /// The answer to one request; `None` on a termination request (the job's thread ends
    /// with the process).
    fn run(
        &self,
        child: Child,
        terrain: &Terrain,
        header: TrackRequest,
        nodes: &[NodeId],
    ) -> Result<Option<Result<String, String>>, TrackerError> {
        let job = (
            terrain.grid.clone(),
            terrain.costs.clone(),
            header,
            nodes.to_vec(),
        );
        self.jobs.send(job).map_err(|_| TrackerError::JobFailed)?;
        loop {
            match self.answers.recv_timeout(WATCH_PERIOD) {
                Ok(answer) => return Ok(Some(answer)),
                Err(RecvTimeoutError::Timeout) => {}
                Err(RecvTimeoutError::Disconnected) => return Err(TrackerError::JobFailed),
            }
            if !child.wanted()? {
                return Ok(None);
            }
        }
    }
}

/// The result for one request as JSON, or why the request is rejected.
fn answer(
    grid: &Grid,
    costs: Option<&CostLayer>,
    header: &TrackRequest,
    nodes: &[NodeId],
) -> Result<String, String> {
    let robot = header.robot.0;
    robot.validate().map_err(|e| e.to_string())?;
    let cells = nodes
        .iter()
        .map(|&n| {
            grid.is_map_node(n)
                .then(|| grid.cell(n))
                .ok_or_else(|| format!("node {n} is not a cell of the map"))
        })
        .collect::<Result<Vec<_>, _>>()?;
    let costs = costs.map(|layer| CostAware {
        layer,
        tolerance: DEFAULT_TOLERANCE,
    });
    let outcome = pipeline::run(grid, &cells, &robot, header.track == 1, costs);
    serde_json::to_string(&outcome).map_err(|e| e.to_string())
}
