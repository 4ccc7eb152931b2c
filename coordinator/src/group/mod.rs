//! The process group: K pairs of forward and backward workers, each a process of this same
//! executable, fed over iceoryx2. The coordinator (this process) shares the map once, hands
//! each query to a free pair, applies the stopping rule to the pair's reports, and joins the
//! two half paths it gets back.

mod children;
mod stale;
pub mod stopping;

use crate::planner::{Explored, GroupStats, PlanError, PlanOutcome, PlanRequest, Planner};
use children::{Children, WorkerExit};
use iceoryx2::port::listener::{Listener, ListenerWaitError};
use iceoryx2::port::notifier::Notifier;
use iceoryx2::port::publisher::Publisher;
use iceoryx2::port::subscriber::Subscriber;
use iceoryx2::port::update_connections::UpdateConnections;
use iceoryx2_bb_posix::signal::SignalHandler;
use shared::ipc::*;
use shared::meeting::Connection;
use shared::moves::check_path;
use shared::{Cell, Graph, Grid, MoveRules, NodeId, Path};
use std::path::PathBuf;
use std::time::{Duration, Instant};
pub use stopping::MeetRule;
use stopping::{Decision, Frontiers};
use tracker::pipeline::Outcome;
use tracker::robot::Robot;

/// How long the coordinator sleeps at most before it checks on its workers.
const SUPERVISION_PERIOD: Duration = Duration::from_millis(20);
/// Runs of one query that may end in a worker crash before the group gives up on it.
const MAX_ATTEMPTS: u32 = 3;
/// How long workers may take to come up.
const STARTUP_TIMEOUT: Duration = Duration::from_secs(20);
/// Expansions per batch when not given: measured (ARCHITECTURE.md, "Batch size").
pub const DEFAULT_BATCH: u32 = 1024;

/// Whether Ctrl-C or SIGTERM has arrived since the last check. Once a group has started,
/// iceoryx2's handler catches both signals, so long work outside the group's own waits (for
/// example smoothing every path of a file) must ask.
pub fn interrupted() -> bool {
    SignalHandler::termination_requested()
}

/// How to run the group.
#[derive(Debug, Clone)]
pub struct GroupOptions {
    /// Forward/backward pairs, each answering one query at a time.
    pub pairs: usize,
    pub meet: MeetRule,
    /// Expansions between two batches of closed nodes (and two reports).
    pub batch: u32,
    /// NBA* pruning with the other side's bounds (optimal rule only).
    pub prune: bool,
    /// The twinstar executable the workers are started from.
    pub executable: PathBuf,
}

impl GroupOptions {
    /// One pair per two cores: each pair keeps two cores busy.
    pub fn default_pairs() -> usize {
        let cores = std::thread::available_parallelism().map_or(1, |n| n.get());
        (cores / 2).max(1)
    }
}

/// What can go wrong with the group itself (as opposed to one query).
#[derive(Debug, Clone, thiserror::Error)]
pub enum GroupError {
    #[error(transparent)]
    Ipc(#[from] IpcError),
    #[error("cannot start a worker from {executable}: {message}")]
    Spawn { executable: String, message: String },
    #[error(transparent)]
    WorkerExit(#[from] WorkerExit),
    #[error("the workers did not come up within {0:?}")]
    StartupTimeout(Duration),
    #[error("interrupted")]
    Interrupted,
    #[error("protocol error: {0}")]
    Protocol(String),
}

/// The coordinator's ports.
struct Ports {
    map: Publisher<Ipc, [u8], MapHeader>,
    commands: Vec<Publisher<Ipc, Command, ()>>,
    reports: Subscriber<Ipc, Report, ()>,
    halves: Subscriber<Ipc, [NodeId], HalfHeader>,
    wake: Listener<Ipc>,
    /// Per pair, the forward and the backward worker's wake-up.
    wake_workers: Vec<[Notifier<Ipc>; 2]>,
    /// The closed-set streams run between workers only; the coordinator keeps them alive.
    _closed: Vec<ClosedService>,
}

impl Ports {
    fn create(node: &IpcNode, pairs: usize, map_len: usize) -> Result<Self, IpcError> {
        let access = Access::Create { pairs };
        let mut ports = Ports {
            map: map_service(node, access)?
                .publisher_builder()
                .initial_max_slice_len(map_len)
                .create()
                .map_err(ipc_err("publish the map"))?,
            commands: Vec::new(),
            reports: report_service(node, access)?
                .subscriber_builder()
                .create()
                .map_err(ipc_err("subscribe to reports"))?,
            halves: half_service(node, access)?
                .subscriber_builder()
                .create()
                .map_err(ipc_err("subscribe to half paths"))?,
            wake: wake_service(node, names::COORDINATOR_WAKE, access)?
                .listener_builder()
                .create()
                .map_err(ipc_err("listen for wake-ups"))?,
            wake_workers: Vec::new(),
            _closed: Vec::new(),
        };
        for pair in 0..pairs as u32 {
            ports.commands.push(
                command_service(node, pair, access)?
                    .publisher_builder()
                    .create()
                    .map_err(ipc_err("publish commands"))?,
            );
            let notifier = |side| -> Result<Notifier<Ipc>, IpcError> {
                wake_service(node, &names::wake(pair, side), access)?
                    .notifier_builder()
                    .create()
                    .map_err(ipc_err("notify a worker"))
            };
            ports
                .wake_workers
                .push([notifier(Side::Forward)?, notifier(Side::Backward)?]);
            for side in Side::BOTH {
                ports
                    ._closed
                    .push(closed_service(node, pair, side, access)?);
            }
        }
        Ok(ports)
    }

    /// Sends a command to both workers of a pair and wakes them.
    fn command(&self, pair: usize, command: Command) -> Result<(), GroupError> {
        let delivered = self.commands[pair]
            .send_copy(command)
            .map_err(ipc_err("send a command"))?;
        if delivered != 2 {
            return Err(GroupError::Protocol(format!(
                "pair {pair}: a command reached {delivered} of its 2 workers"
            )));
        }
        for notifier in &self.wake_workers[pair] {
            wake(notifier)?;
        }
        Ok(())
    }
}

/// A half path as a worker sent it.
#[derive(Debug)]
struct Half {
    header: HalfHeader,
    nodes: Vec<NodeId>,
    /// The nodes the side closed, when the query asked for them.
    explored: Vec<NodeId>,
}

/// A pair coming up.
#[derive(Debug, Clone, Copy)]
struct Starting {
    ready: [bool; 2],
    since: Instant,
    /// Starts of this pair in a row that died before it was ready (0 for the first).
    failed: u32,
}

impl Starting {
    fn new(failed: u32) -> Self {
        Self {
            ready: [false; 2],
            since: Instant::now(),
            failed,
        }
    }
}

/// A query a pair is working on.
#[derive(Debug)]
struct Active {
    index: usize,
    query: u64,
    request: PlanRequest,
    /// Earlier runs of this request that a worker crash cut short.
    attempts: u32,
    started: Instant,
    frontiers: Frontiers,
    /// Set once the stop command is out.
    meet: Option<Connection>,
    reports: u64,
    halves: [Option<Half>; 2],
}

/// The coordinator's ports to the tracker process.
struct TrackerPorts {
    requests: Publisher<Ipc, [NodeId], TrackRequest>,
    results: Subscriber<Ipc, [u8], TrackResult>,
    wake: Notifier<Ipc>,
    /// The terrain, sent once: a tracker gets it from the service's history.
    terrain: Publisher<Ipc, [u8], MapHeader>,
    process: TrackerProcess,
}

/// Where the tracker process is.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum TrackerProcess {
    Starting,
    Running,
    /// Died; a new one is started for the next path.
    Dead,
}

/// Answers queries with the process group.
pub struct GroupPlanner {
    grid: Grid,
    rules: MoveRules,
    options: GroupOptions,
    group: GroupId,
    pairs: Vec<Option<Active>>,
    /// Pairs whose workers are (re)starting: which of the two have reported ready, and since
    /// when. A starting pair takes no queries.
    starting: Vec<Option<Starting>>,
    /// Queries taken from a pair whose worker died, to be run again (request index, request,
    /// attempts so far).
    retry: std::collections::VecDeque<(usize, PlanRequest, u32)>,
    /// Pairs replaced after a worker crash, over the planner's life.
    restarts: u64,
    next_query: u64,
    /// Set after a group error: every later query fails with it.
    broken: Option<GroupError>,
    /// The tracker process, once a path has been smoothed.
    tracker: Option<TrackerPorts>,
    next_track: u64,
    // Dropped in this order: the shutdown in `Drop` runs first, then the ports close, then
    // any worker still running is killed and reaped, then the node goes, then the group's
    // last file.
    ports: Ports,
    children: Children,
    _node: IpcNode,
    _files: GroupFiles,
}

impl GroupPlanner {
    /// Starts the workers and shares the map with them.
    pub fn start(grid: Grid, rules: MoveRules, options: GroupOptions) -> Result<Self, GroupError> {
        // Take over SIGINT/SIGTERM so that Ctrl-C ends the group cleanly.
        let _ = SignalHandler::termination_requested();
        let removed = stale::remove_dead_groups();
        if removed > 0 {
            tracing::info!(removed, "removed the files of crashed groups");
        }
        let graph = Graph::new(&grid, rules);
        let pairs = options.pairs.max(1);
        let group = GroupId::fresh();
        let files = GroupFiles::new(&group)?;
        let node = group.node("coordinator")?;
        files.make_private().map_err(|e| {
            GroupError::Ipc(IpcError::new(
                "make the group's files private",
                e.to_string(),
            ))
        })?;
        let ports = Ports::create(&node, pairs, graph.view().masks().len())?;
        let children =
            Children::spawn(&options.executable, &group, pairs).map_err(|e| GroupError::Spawn {
                executable: options.executable.display().to_string(),
                message: e.to_string(),
            })?;
        let mut planner = Self {
            grid,
            rules,
            options: GroupOptions { pairs, ..options },
            group,
            pairs: (0..pairs).map(|_| None).collect(),
            starting: vec![Some(Starting::new(0)); pairs],
            retry: Default::default(),
            restarts: 0,
            next_query: 0,
            broken: None,
            tracker: None,
            next_track: 0,
            ports,
            children,
            _node: node,
            _files: files,
        };
        planner.await_workers()?;
        planner.share_map(&graph)?;
        Ok(planner)
    }

    pub fn group_id(&self) -> &GroupId {
        &self.group
    }

    pub fn worker_pids(&self) -> Vec<u32> {
        self.children.pids()
    }

    pub fn options(&self) -> &GroupOptions {
        &self.options
    }

    /// Waits until every pair has come up (a worker that dies meanwhile is replaced, a few
    /// times at most: see [`Self::supervise`]).
    fn await_workers(&mut self) -> Result<(), GroupError> {
        while self.starting.iter().any(Option::is_some) {
            self.check_startup()?;
            self.sleep()?;
            self.take_reports()?;
        }
        Ok(())
    }

    /// A pair that has not come up within [`STARTUP_TIMEOUT`] fails the group.
    fn check_startup(&self) -> Result<(), GroupError> {
        if self
            .starting
            .iter()
            .flatten()
            .any(|s| s.since.elapsed() > STARTUP_TIMEOUT)
        {
            return Err(GroupError::StartupTimeout(STARTUP_TIMEOUT));
        }
        Ok(())
    }

    /// Replaces the pair of every worker that has died: its partner is stopped too, the dead
    /// nodes' iceoryx2 resources are removed, two fresh workers start, and the pair's query
    /// goes back to be run again. A query that keeps crashing its workers, or a pair that
    /// keeps dying before it is ready, fails the group.
    fn supervise(&mut self) -> Result<(), GroupError> {
        loop {
            let exit = match self.children.check() {
                Ok(()) => return Ok(()),
                Err(exit) => exit,
            };
            let Some(pair) = exit.pair else {
                // The tracker: a new one starts for the path it was smoothing, which is sent
                // again (a few times at most: see `smooth_in_tracker`).
                let Some(tracker) = self.tracker.as_mut() else {
                    return Err(exit.into());
                };
                tracker.process = TrackerProcess::Dead;
                tracing::warn!(%exit, "the tracker died; a new one will take its work");
                self.children.remove(None);
                self._node.try_cleanup_dead_nodes();
                continue;
            };
            if let Some(active) = self.pairs[pair].take() {
                if active.attempts + 1 >= MAX_ATTEMPTS {
                    return Err(GroupError::Protocol(format!(
                        "query {} crashed its workers {MAX_ATTEMPTS} times; last: {exit}",
                        active.query
                    )));
                }
                self.retry
                    .push_back((active.index, active.request, active.attempts + 1));
            }
            // A pair that keeps dying before it is ready (a broken executable, say) is not
            // started for ever.
            let failed = self.starting[pair].map_or(0, |s| s.failed + 1);
            if failed >= MAX_ATTEMPTS {
                return Err(GroupError::Protocol(format!(
                    "pair {pair} died {MAX_ATTEMPTS} times in a row before it was ready; last: {exit}"
                )));
            }
            tracing::warn!(%exit, pair, "restarting the pair");
            self.children.remove(Some(pair));
            let cleaned = self._node.try_cleanup_dead_nodes();
            tracing::info!(
                pair,
                cleaned = cleaned.cleanups,
                failed = cleaned.failed_cleanups,
                "removed the dead workers' iceoryx2 resources"
            );
            self.children
                .spawn_pair(&self.options.executable, &self.group, pair)
                .map_err(|e| GroupError::Spawn {
                    executable: self.options.executable.display().to_string(),
                    message: e.to_string(),
                })?;
            self.starting[pair] = Some(Starting::new(failed));
            self.restarts += 1;
        }
    }

    fn share_map(&self, graph: &Graph) -> Result<(), GroupError> {
        let masks = graph.view().masks();
        let mut sample = self
            .ports
            .map
            .loan_slice_uninit(masks.len())
            .map_err(ipc_err("loan the map"))?;
        *sample.user_header_mut() = MapHeader {
            width: self.grid.width(),
            height: self.grid.height(),
        };
        sample
            .write_from_slice(masks)
            .send()
            .map_err(ipc_err("send the map"))?;
        for notifiers in &self.ports.wake_workers {
            for notifier in notifiers {
                wake(notifier)?;
            }
        }
        Ok(())
    }

    /// Sleeps until a worker has news or the supervision period ends, then checks on the
    /// workers and on Ctrl-C.
    fn sleep(&mut self) -> Result<(), GroupError> {
        match self.ports.wake.timed_wait(|_| {}, SUPERVISION_PERIOD) {
            // A signal cut the wait short: a termination request is seen just below.
            Ok(_) | Err(ListenerWaitError::InterruptSignal) => {}
            Err(e) => return Err(ipc_err("wait for the workers")(e).into()),
        }
        if SignalHandler::termination_requested() {
            return Err(GroupError::Interrupted);
        }
        self.supervise()
    }

    fn dispatch(
        &mut self,
        pair: usize,
        (index, request, attempts): (usize, PlanRequest, u32),
    ) -> Result<(), GroupError> {
        self.next_query += 1;
        let query = self.next_query;
        tracing::debug!(query, pair, ?request, "dispatch");
        self.ports.command(
            pair,
            Command {
                kind: COMMAND_START,
                heuristic: request.heuristic.code(),
                query,
                start: self.grid.node(request.start),
                goal: self.grid.node(request.goal),
                meet: NO_NODE,
                meet_rule: match self.options.meet {
                    MeetRule::Optimal => MEET_OPTIMAL,
                    MeetRule::Paper => MEET_PAPER,
                },
                batch: self.options.batch.max(1),
                prune: u32::from(self.options.prune),
                explored: u32::from(request.explored),
            },
        )?;
        let distance = {
            let dx = f64::from(request.start.x) - f64::from(request.goal.x);
            let dy = f64::from(request.start.y) - f64::from(request.goal.y);
            dx.hypot(dy)
        };
        self.pairs[pair] = Some(Active {
            index,
            query,
            request,
            attempts,
            started: Instant::now(),
            frontiers: Frontiers::new(self.options.meet, distance),
            meet: None,
            reports: 0,
            halves: [None, None],
        });
        Ok(())
    }

    /// Applies the stopping rule to every report that has arrived.
    fn take_reports(&mut self) -> Result<(), GroupError> {
        while let Some(sample) = self
            .ports
            .reports
            .receive()
            .map_err(ipc_err("receive a report"))?
        {
            let report = *sample.payload();
            let Some(side) = Side::from_code(report.side) else {
                tracing::error!(?report, "rejected a report from an unknown side");
                continue;
            };
            let pair = report.pair as usize;
            if report.state == STATE_READY {
                self.worker_ready(pair, side, report.pid)?;
                continue;
            }
            let Some(Some(active)) = self.pairs.get_mut(pair) else {
                continue;
            };
            if active.query != report.query || active.meet.is_some() {
                continue; // late news of a query that has ended or is ending
            }
            if report.state == STATE_REJECTED {
                return Err(GroupError::Protocol(format!(
                    "worker {} of pair {pair} rejected query {}",
                    side.name(),
                    report.query
                )));
            }
            active.reports += 1;
            if let Decision::Stop(meet) = active.frontiers.add(side, report) {
                tracing::debug!(query = active.query, pair, ?meet, "stop");
                active.meet = Some(meet);
                let command = Command {
                    kind: COMMAND_STOP,
                    query: active.query,
                    meet: meet.node,
                    ..Command::default()
                };
                self.ports.command(pair, command)?;
            }
        }
        Ok(())
    }

    /// A (re)started worker has connected: once both of its pair have, the pair takes
    /// queries. The report must come from the worker running now, not from one that died
    /// after it sent its report (its pair is starting again). A restarted worker gets the map from the map service's history, delivered
    /// when the publisher updates its connections.
    fn worker_ready(&mut self, pair: usize, side: Side, pid: u32) -> Result<(), GroupError> {
        if self.children.pid_of(pair, side) != Some(pid) {
            // Sent by a worker that has died since (it was replaced).
            tracing::debug!(pair, pid, "ignored a ready report from a replaced worker");
            return Ok(());
        }
        let Some(Some(starting)) = self.starting.get_mut(pair) else {
            tracing::error!(
                pair,
                "rejected a ready report from a pair that is not starting"
            );
            return Ok(());
        };
        starting.ready[side.index()] = true;
        if starting.ready == [true, true] {
            self.starting[pair] = None;
            self.ports
                .map
                .update_connections()
                .map_err(ipc_err("hand the map to restarted workers"))?;
            for notifier in &self.ports.wake_workers[pair] {
                wake(notifier)?;
            }
        }
        Ok(())
    }

    /// Collects half paths; returns the queries that are complete.
    fn take_halves(&mut self) -> Result<Vec<Active>, GroupError> {
        let mut complete = Vec::new();
        while let Some(sample) = self
            .ports
            .halves
            .receive()
            .map_err(ipc_err("receive a half path"))?
        {
            let header = *sample.user_header();
            let (Some(side), Some(slot)) = (
                Side::from_code(header.side),
                self.pairs.get_mut(header.pair as usize),
            ) else {
                tracing::error!(?header, "rejected a half path from an unknown worker");
                continue;
            };
            let Some(active) = slot.as_mut().filter(|a| a.query == header.query) else {
                continue;
            };
            let payload = sample.payload();
            let Some(split) = payload.len().checked_sub(header.explored as usize) else {
                return Err(GroupError::Protocol(format!(
                    "query {}: a half path claims {} explored nodes in {}",
                    header.query,
                    header.explored,
                    payload.len()
                )));
            };
            active.halves[side.index()] = Some(Half {
                header,
                nodes: payload[..split].to_vec(),
                explored: payload[split..].to_vec(),
            });
            if active.halves.iter().all(Option::is_some) {
                complete.extend(slot.take());
            }
        }
        Ok(complete)
    }

    /// Joins the halves of a finished query into the answer.
    fn finish(&self, active: Active) -> Result<PlanOutcome, GroupError> {
        let [Some(fwd), Some(bwd)] = &active.halves else {
            unreachable!("finish is called with both halves");
        };
        let meet = active.meet.expect("halves follow the stop command");
        let path = if meet.exists() {
            Some(self.join(&active, meet.node, fwd, bwd)?)
        } else {
            None
        };
        let stats = GroupStats::from_halves(&fwd.header, &bwd.header, active.reports);
        let explored = active.request.explored.then(|| {
            let cells = |half: &Half| {
                half.explored
                    .iter()
                    .filter(|&&n| self.grid.is_map_node(n))
                    .map(|&n| self.grid.cell(n))
                    .collect()
            };
            Explored {
                forward: cells(fwd),
                backward: cells(bwd),
                meet: meet.exists().then(|| self.grid.cell(meet.node)),
            }
        });
        Ok(PlanOutcome {
            explored,
            path,
            expansions: fwd.header.expansions + bwd.header.expansions,
            elapsed: active.started.elapsed(),
            optimal: self.options.meet == MeetRule::Optimal
                && active.request.heuristic.is_admissible(self.rules),
            group: Some(stats),
        })
    }

    fn join(
        &self,
        active: &Active,
        meet: NodeId,
        fwd: &Half,
        bwd: &Half,
    ) -> Result<Path, GroupError> {
        let start = self.grid.node(active.request.start);
        let goal = self.grid.node(active.request.goal);
        let joins = |half: &Half, root: NodeId| {
            half.header.found == 1
                && half.nodes.first() == Some(&root)
                && half.nodes.last() == Some(&meet)
                && half
                    .nodes
                    .iter()
                    .all(|&n| (n as usize) < self.grid.node_count())
        };
        if !joins(fwd, start) || !joins(bwd, goal) {
            return Err(GroupError::Protocol(format!(
                "query {}: the half paths do not join start, {} and goal",
                active.query,
                self.grid.cell(meet)
            )));
        }
        let cells: Vec<Cell> = fwd
            .nodes
            .iter()
            .chain(bwd.nodes.iter().rev().skip(1))
            .map(|&n| self.grid.cell(n))
            .collect();
        let cost = check_path(&self.grid, self.rules, &cells).map_err(|e| {
            GroupError::Protocol(format!(
                "query {}: merged path is invalid: {e}",
                active.query
            ))
        })?;
        Ok(Path { cells, cost })
    }

    /// Starts a tracker process, creating its services and sharing `obstacles` (the map's
    /// terrain) the first time; false when it died before it was up.
    fn start_tracker(&mut self, obstacles: &Grid) -> Result<bool, GroupError> {
        if self.tracker.is_none() {
            self.tracker = Some(self.tracker_ports(obstacles)?);
        }
        self.tracker.as_mut().expect("created above").process = TrackerProcess::Starting;
        self.children
            .spawn_tracker(&self.options.executable, &self.group)
            .map_err(|e| GroupError::Spawn {
                executable: self.options.executable.display().to_string(),
                message: e.to_string(),
            })?;
        // The tracker says it is up with an empty result for query 0.
        let deadline = Instant::now() + STARTUP_TIMEOUT;
        loop {
            let ports = self.tracker.as_ref().expect("created above");
            if ports
                .results
                .receive()
                .map_err(ipc_err("receive a track result"))?
                .is_some_and(|r| r.user_header().query == 0)
            {
                break;
            }
            if Instant::now() > deadline {
                return Err(GroupError::StartupTimeout(STARTUP_TIMEOUT));
            }
            self.sleep()?;
            if self.tracker.as_ref().expect("created above").process == TrackerProcess::Dead {
                return Ok(false);
            }
        }
        let ports = self.tracker.as_mut().expect("created above");
        // Hands the terrain's history to the tracker that has just connected.
        ports
            .terrain
            .update_connections()
            .map_err(ipc_err("hand the terrain to the tracker"))?;
        wake(&ports.wake)?;
        ports.process = TrackerProcess::Running;
        Ok(true)
    }

    /// The tracker's services, with the terrain already sent (into the service's history).
    fn tracker_ports(&self, obstacles: &Grid) -> Result<TrackerPorts, GroupError> {
        let access = Access::Create { pairs: 1 };
        let node = &self._node;
        let terrain = terrain_service(node, access)?
            .publisher_builder()
            .initial_max_slice_len(obstacles.width() as usize * obstacles.height() as usize)
            .create()
            .map_err(ipc_err("publish the terrain"))?;
        let requests = track_request_service(node, access)?
            .publisher_builder()
            .initial_max_slice_len(1 << 12)
            .allocation_strategy(iceoryx2::prelude::AllocationStrategy::PowerOfTwo)
            .create()
            .map_err(ipc_err("publish track requests"))?;
        let results = track_result_service(node, access)?
            .subscriber_builder()
            .create()
            .map_err(ipc_err("subscribe to track results"))?;
        let wake_tracker = wake_service(node, names::TRACKER_WAKE, access)?
            .notifier_builder()
            .create()
            .map_err(ipc_err("notify the tracker"))?;
        let codes = obstacles.terrain_codes();
        let mut sample = terrain
            .loan_slice_uninit(codes.len())
            .map_err(ipc_err("loan the terrain"))?;
        *sample.user_header_mut() = MapHeader {
            width: obstacles.width(),
            height: obstacles.height(),
        };
        sample
            .write_from_slice(&codes)
            .send()
            .map_err(ipc_err("send the terrain"))?;
        Ok(TrackerPorts {
            requests,
            results,
            wake: wake_tracker,
            terrain,
            process: TrackerProcess::Dead,
        })
    }

    /// Has the tracker process smooth `path` (and simulate the robot when `track` is set).
    fn smooth_in_tracker(
        &mut self,
        obstacles: &Grid,
        path: &[Cell],
        robot: &Robot,
        track: bool,
    ) -> Result<Outcome, GroupError> {
        let nodes: Vec<NodeId> = path.iter().map(|&c| obstacles.node(c)).collect();
        for _ in 0..MAX_ATTEMPTS {
            let running = self
                .tracker
                .as_ref()
                .is_some_and(|t| t.process == TrackerProcess::Running);
            if !running && !self.start_tracker(obstacles)? {
                continue;
            }
            if let Some(outcome) = self.track_once(&nodes, robot, track)? {
                return Ok(outcome);
            }
        }
        Err(GroupError::Protocol(format!(
            "the tracker died {MAX_ATTEMPTS} times in a row on one path"
        )))
    }

    /// Sends one request to the running tracker and waits for its answer; `None` when the
    /// tracker died first.
    fn track_once(
        &mut self,
        nodes: &[NodeId],
        robot: &Robot,
        track: bool,
    ) -> Result<Option<Outcome>, GroupError> {
        self.next_track += 1;
        let query = self.next_track;
        {
            let ports = self.tracker.as_ref().expect("started by the caller");
            let mut sample = ports
                .requests
                .loan_slice_uninit(nodes.len())
                .map_err(ipc_err("loan a track request"))?;
            *sample.user_header_mut() = TrackRequest {
                query,
                robot: *robot,
                track: u32::from(track),
                reserved: 0,
            };
            sample
                .write_from_slice(nodes)
                .send()
                .map_err(ipc_err("send a track request"))?;
            wake(&ports.wake)?;
        }
        loop {
            self.sleep()?;
            let ports = self.tracker.as_ref().expect("started by the caller");
            if ports.process == TrackerProcess::Dead {
                return Ok(None);
            }
            while let Some(result) = ports
                .results
                .receive()
                .map_err(ipc_err("receive a track result"))?
            {
                let header = *result.user_header();
                if header.query != query {
                    continue;
                }
                let text = String::from_utf8_lossy(result.payload());
                if header.ok != 1 {
                    return Err(GroupError::Protocol(format!(
                        "the tracker rejected the path: {text}"
                    )));
                }
                return serde_json::from_str(&text).map(Some).map_err(|e| {
                    GroupError::Protocol(format!("the tracker's answer is malformed: {e}"))
                });
            }
        }
    }

    /// Serves `requests`, keeping every pair busy.
    fn serve(
        &mut self,
        requests: &[PlanRequest],
        done: &mut dyn FnMut(usize, Result<PlanOutcome, PlanError>),
    ) -> Result<(), GroupError> {
        let mut next = 0;
        // A worker may have died since the last call; later deaths are seen in `sleep`.
        self.supervise()?;
        loop {
            self.check_startup()?;
            while let Some(pair) = self.free_pair() {
                let job = match self.retry.pop_front() {
                    Some(job) => job,
                    None if next < requests.len() => {
                        next += 1;
                        let request = requests[next - 1];
                        if let Err(e) = self.grid.check_query(request.start, request.goal) {
                            done(next - 1, Err(e.into()));
                            continue;
                        }
                        (next - 1, request, 0)
                    }
                    None => break,
                };
                self.dispatch(pair, job)?;
            }
            if next == requests.len()
                && self.retry.is_empty()
                && self.pairs.iter().all(Option::is_none)
            {
                return Ok(());
            }
            self.sleep()?;
            self.take_reports()?;
            for active in self.take_halves()? {
                tracing::trace!(query = active.query, "halves in");
                let index = active.index;
                done(index, Ok(self.finish(active)?));
            }
        }
    }

    /// Runs `work` unless an earlier group error broke the group; an error of `work` breaks
    /// it for every later call.
    fn unless_broken<T>(
        &mut self,
        work: impl FnOnce(&mut Self) -> Result<T, GroupError>,
    ) -> Result<T, PlanError> {
        if let Some(error) = &self.broken {
            return Err(error.clone().into());
        }
        work(self).map_err(|error| {
            self.broken = Some(error.clone());
            error.into()
        })
    }

    /// A pair that is up and has no query.
    fn free_pair(&self) -> Option<usize> {
        (0..self.pairs.len()).find(|&k| self.pairs[k].is_none() && self.starting[k].is_none())
    }
}

impl Planner for GroupPlanner {
    fn grid(&self) -> &Grid {
        &self.grid
    }

    fn rules(&self) -> MoveRules {
        self.rules
    }

    fn mode(&self) -> &'static str {
        "group"
    }

    fn restarts(&self) -> u64 {
        self.restarts
    }

    fn tend(&mut self) -> Result<(), PlanError> {
        self.unless_broken(|group| {
            group.supervise()?;
            group.check_startup()?;
            group.take_reports()
        })
    }

    fn plan(&mut self, request: PlanRequest) -> Result<PlanOutcome, PlanError> {
        let mut answer = None;
        self.plan_all(&[request], &mut |_, outcome| answer = Some(outcome))?;
        answer.expect("every request is answered")
    }

    fn smooth(
        &mut self,
        obstacles: &Grid,
        path: &[Cell],
        robot: &Robot,
        track: bool,
    ) -> Result<Outcome, PlanError> {
        self.unless_broken(|group| group.smooth_in_tracker(obstacles, path, robot, track))
    }

    fn plan_all(
        &mut self,
        requests: &[PlanRequest],
        done: &mut dyn FnMut(usize, Result<PlanOutcome, PlanError>),
    ) -> Result<(), PlanError> {
        self.unless_broken(|group| group.serve(requests, done))
    }
}

impl Drop for GroupPlanner {
    fn drop(&mut self) {
        let shutdown = Command {
            kind: COMMAND_SHUTDOWN,
            ..Command::default()
        };
        for pair in 0..self.pairs.len() {
            if let Err(e) = self.ports.command(pair, shutdown) {
                tracing::debug!(%e, "shutdown command not delivered");
            }
        }
        if let Some(tracker) = &self.tracker {
            let sent = tracker
                .requests
                .loan_slice_uninit(0)
                .map(|sample| sample.write_from_slice(&[]).send());
            if !matches!(sent, Ok(Ok(_))) || wake(&tracker.wake).is_err() {
                tracing::debug!("shutdown not delivered to the tracker");
            }
        }
        self.children.wait_all();
    }
}
