//! One side of one pair of the process group: an A* search that streams the nodes it closes
//! to the other side, mirrors the other side's closed nodes, detects connections, and reports
//! its frontier to the coordinator. The forward and the backward worker run this same loop;
//! their [`Side`] decides only which end of the query is the root.
//!
//! A connection is looked for at two moments: when this side closes a node the mirror already
//! holds, and when a batch brings a node this side has reached (open or closed). The second
//! alone already finds every connection between the two closed sets that the coordinator's
//! stopping rule relies on (ARCHITECTURE.md, "Why the stop is safe").

use crate::error::GridError;
use crate::grid::{Cell, NodeId, check_size};
use crate::heuristic::Heuristic;
use crate::ipc::*;
use crate::meeting::{Connection, Mirror};
use crate::moves::GraphView;
use crate::search::{Pruning, Search, SearchSpec, Status};
use iceoryx2::port::listener::Listener;
use iceoryx2::port::notifier::Notifier;
use iceoryx2::port::publisher::Publisher;
use iceoryx2::port::subscriber::Subscriber;
use iceoryx2::prelude::*;
use iceoryx2::waitset::WaitSetRunResult;
use iceoryx2_bb_posix::signal::SignalHandler;
use std::time::{Duration, Instant};

/// How long an idle worker sleeps before it checks on its parent again.
const IDLE_CHECK: Duration = Duration::from_millis(100);
/// How long an idle worker polls before it blocks.
const IDLE_SPIN: Duration = Duration::from_micros(50);
/// Expansions in a query's first step (the step doubles from there up to the batch size).
const FIRST_BATCH: u64 = 64;
/// Slice length a batch publisher starts with (it grows on demand).
const INITIAL_BATCH_LEN: usize = 4096;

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
    #[error("the shared map is malformed: {0}")]
    Map(String),
    #[error(transparent)]
    MapSize(#[from] GridError),
}

/// Runs a worker until the coordinator shuts it down, goes away, or a termination signal
/// arrives.
pub fn run(side: Side, args: &WorkerArgs) -> Result<(), WorkerError> {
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
    // Sleeps until a message arrives; false on a termination request.
    let idle = || -> Result<bool, WorkerError> {
        if !parent_alive(args.parent) {
            return Err(WorkerError::Orphaned(args.parent));
        }
        if ports.spin_for_input()? {
            return Ok(true);
        }
        let result = waitset
            .wait_and_process_once_with_timeout(|_| CallbackProgression::Stop, IDLE_CHECK)
            .map_err(ipc_err("wait for work"))?;
        drain(&ports.wake)?;
        Ok(result != WaitSetRunResult::TerminationRequest)
    };

    ports.send_report(&state_report(args.pair, side, 0, STATE_READY))?;
    let map = loop {
        if let Some(map) = ports.map.receive().map_err(ipc_err("receive the map"))? {
            break map;
        }
        if !idle()? {
            return Ok(());
        }
    };
    let graph = map_view(*map.user_header(), map.payload())?;
    let mut worker = Worker::new(side, args.pair, graph);
    loop {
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
        }
    }
}

/// The mask table of the shared map, checked before use: it comes from another process.
fn map_view(header: MapHeader, masks: &[u8]) -> Result<GraphView<'_>, WorkerError> {
    check_size(header.width, header.height)?;
    let expected = (header.width as usize + 2) * (header.height as usize + 2);
    if masks.len() != expected {
        return Err(WorkerError::Map(format!(
            "{}x{} needs {expected} mask bytes, got {}",
            header.width,
            header.height,
            masks.len()
        )));
    }
    Ok(GraphView::new(header.width, header.height, masks))
}

/// A report that carries only a state: ready (query 0), or a rejected job.
fn state_report(pair: u32, side: Side, query: u64, state: u32) -> Report {
    Report {
        query,
        pair,
        side: side.code(),
        state,
        meet: NO_NODE,
        meet_closed: NO_NODE,
        pid: std::process::id(),
        sent: 0,
        seen: 0,
        fmin: 0.0,
        gmin: 0.0,
        cost: f64::INFINITY,
        cost_closed: f64::INFINITY,
        reach: 0.0,
        expansions: 0,
    }
}

/// The worker's ports.
struct Ports {
    map: Subscriber<Ipc, [u8], MapHeader>,
    commands: Subscriber<Ipc, Command, ()>,
    closed_out: Publisher<Ipc, [ClosedNode], BatchHeader>,
    closed_in: Subscriber<Ipc, [ClosedNode], BatchHeader>,
    reports: Publisher<Ipc, Report, ()>,
    halves: Publisher<Ipc, [NodeId], HalfHeader>,
    wake: Listener<Ipc>,
    wake_peer: Notifier<Ipc>,
    wake_coordinator: Notifier<Ipc>,
}

impl Ports {
    fn open(node: &IpcNode, pair: u32, side: Side) -> Result<Self, IpcError> {
        let growing = AllocationStrategy::PowerOfTwo;
        Ok(Self {
            map: map_service(node, Access::Open)?
                .subscriber_builder()
                .create()
                .map_err(ipc_err("subscribe to the map"))?,
            commands: command_service(node, pair, Access::Open)?
                .subscriber_builder()
                .create()
                .map_err(ipc_err("subscribe to commands"))?,
            closed_out: closed_service(node, pair, side, Access::Open)?
                .publisher_builder()
                .initial_max_slice_len(INITIAL_BATCH_LEN)
                .allocation_strategy(growing)
                .backpressure_strategy(BackpressureStrategy::DiscardData)
                .create()
                .map_err(ipc_err("publish closed nodes"))?,
            closed_in: closed_service(node, pair, side.other(), Access::Open)?
                .subscriber_builder()
                .create()
                .map_err(ipc_err("subscribe to the other side's closed nodes"))?,
            reports: report_service(node, Access::Open)?
                .publisher_builder()
                .create()
                .map_err(ipc_err("publish reports"))?,
            halves: half_service(node, Access::Open)?
                .publisher_builder()
                .initial_max_slice_len(INITIAL_BATCH_LEN)
                .allocation_strategy(growing)
                .backpressure_strategy(BackpressureStrategy::DiscardData)
                .create()
                .map_err(ipc_err("publish half paths"))?,
            wake: wake_service(node, &names::wake(pair, side), Access::Open)?
                .listener_builder()
                .create()
                .map_err(ipc_err("listen for wake-ups"))?,
            wake_peer: wake_service(node, &names::wake(pair, side.other()), Access::Open)?
                .notifier_builder()
                .create()
                .map_err(ipc_err("notify the other side"))?,
            wake_coordinator: wake_service(node, names::COORDINATOR_WAKE, Access::Open)?
                .notifier_builder()
                .create()
                .map_err(ipc_err("notify the coordinator"))?,
        })
    }

    /// Polls for a command or a batch for a short while before the worker blocks: an idle
    /// worker is usually about to get its next command, and waking a blocked process costs
    /// far more (measured: 12 to over 100 us here) than the spin.
    fn spin_for_input(&self) -> Result<bool, IpcError> {
        let until = Instant::now() + IDLE_SPIN;
        while Instant::now() < until {
            let commands = self.commands.has_samples();
            let batches = self.closed_in.has_samples();
            if commands.map_err(ipc_err("poll commands"))?
                || batches.map_err(ipc_err("poll batches"))?
            {
                return Ok(true);
            }
            std::hint::spin_loop();
        }
        Ok(false)
    }

    /// Publishes a report, and wakes the coordinator when the report can end the query.
    /// Until some connection is known and while the side searches, no rule can stop, so the
    /// coordinator sleeps on (it reads those reports later, for the g test's history): a
    /// wake-up per batch cost a context switch on a core the workers need.
    fn send_report(&self, report: &Report) -> Result<(), IpcError> {
        self.reports
            .send_copy(*report)
            .map_err(ipc_err("send a report"))?;
        let decisive = report.state != STATE_SEARCHING
            || report.cost.is_finite()
            || report.cost_closed.is_finite();
        if decisive {
            wake(&self.wake_coordinator)?;
        }
        Ok(())
    }

    /// Publishes one batch; false when the other side's buffer is full (or it is not
    /// connected yet) and the batch must be offered again later.
    fn send_batch(&self, header: BatchHeader, nodes: &[ClosedNode]) -> Result<bool, IpcError> {
        let mut sample = self
            .closed_out
            .loan_slice_uninit(nodes.len())
            .map_err(ipc_err("loan a batch"))?;
        *sample.user_header_mut() = header;
        let delivered = sample
            .write_from_slice(nodes)
            .send()
            .map_err(ipc_err("send a batch"))?;
        if delivered > 0 {
            wake(&self.wake_peer)?;
        }
        Ok(delivered > 0)
    }

    fn send_half(&self, header: HalfHeader, path: &[NodeId]) -> Result<(), IpcError> {
        let mut sample = self
            .halves
            .loan_slice_uninit(path.len())
            .map_err(ipc_err("loan a half path"))?;
        *sample.user_header_mut() = header;
        let delivered = sample
            .write_from_slice(path)
            .send()
            .map_err(ipc_err("send a half path"))?;
        if delivered == 0 {
            return Err(IpcError::new(
                "send a half path",
                "the coordinator's buffer is full or it is gone",
            ));
        }
        wake(&self.wake_coordinator)
    }
}

/// What the loop should do next.
enum Step {
    /// More work is ready.
    Busy,
    /// Nothing to do until a message arrives.
    Idle,
    Shutdown,
}

/// The query being answered.
struct Job {
    query: u64,
    root: Cell,
    meet_rule: u32,
    /// Expansions in the next step: starts small and doubles up to `batch_max`, so that a
    /// short query exchanges its first nodes early and a long one sends few messages.
    batch: u64,
    batch_max: u64,
    state: u32,
    /// Batches published and batches of the other side processed, in this query.
    sent: u64,
    seen: u64,
    best: Connection,
    best_closed: Connection,
    reach: f64,
    report_due: bool,
    prune: bool,
    /// The other side's fmin, from its latest batch.
    peer_fmin: f64,
    /// Every node closed in this query, when the start command asked for them.
    explored: Option<Vec<NodeId>>,
}

#[derive(Default)]
struct Counters {
    batches_sent: u64,
    nodes_sent: u64,
    batches_received: u64,
    reports_sent: u64,
    messaging: Duration,
    search: Duration,
}

struct Worker<'map> {
    side: Side,
    pair: u32,
    graph: GraphView<'map>,
    search: Search,
    mirror: Mirror,
    job: Option<Job>,
    /// The last query started (queries arrive in increasing order).
    last_query: u64,
    /// Batches of a query that has not started here yet (the other side was quicker).
    early: Vec<(BatchHeader, Vec<ClosedNode>)>,
    /// Closed nodes not yet published.
    outbox: Vec<ClosedNode>,
    /// Scratch list of the nodes closed by one expansion step.
    closed: Vec<NodeId>,
    counters: Counters,
}

impl<'map> Worker<'map> {
    fn new(side: Side, pair: u32, graph: GraphView<'map>) -> Self {
        Self {
            side,
            pair,
            graph,
            search: Search::new(),
            mirror: Mirror::default(),
            job: None,
            last_query: 0,
            early: Vec::new(),
            outbox: Vec::new(),
            closed: Vec::new(),
            counters: Counters::default(),
        }
    }

    fn step(&mut self, ports: &Ports) -> Result<Step, IpcError> {
        let started = Instant::now();
        if self.take_commands(ports)? {
            return Ok(Step::Shutdown);
        }
        self.take_batches(ports)?;
        let searched = Instant::now();
        self.counters.messaging += searched - started;
        if self.outbox.is_empty() {
            self.expand();
        }
        let flushing = Instant::now();
        self.counters.search += flushing - searched;
        self.flush(ports)?;
        self.counters.messaging += flushing.elapsed();
        Ok(match &self.job {
            Some(job) if job.state == STATE_SEARCHING || !self.outbox.is_empty() => Step::Busy,
            _ => Step::Idle,
        })
    }

    /// Handles pending commands; true on shutdown.
    fn take_commands(&mut self, ports: &Ports) -> Result<bool, IpcError> {
        while let Some(sample) = ports
            .commands
            .receive()
            .map_err(ipc_err("receive a command"))?
        {
            let command = *sample.payload();
            match command.kind {
                COMMAND_START => {
                    if !self.start(command) {
                        // Say so, or the coordinator would wait for this query forever.
                        let report =
                            state_report(self.pair, self.side, command.query, STATE_REJECTED);
                        ports.send_report(&report)?;
                    }
                }
                COMMAND_STOP => self.stop(ports, command)?,
                COMMAND_SHUTDOWN => return Ok(true),
                kind => tracing::error!(kind, "rejected a command of unknown kind"),
            }
        }
        Ok(false)
    }

    /// Starts a job; false when it is rejected (and logged).
    fn start(&mut self, command: Command) -> bool {
        let n = self.graph.node_count();
        let Some(heuristic) = Heuristic::from_code(command.heuristic) else {
            tracing::error!(
                code = command.heuristic,
                "rejected a job: unknown heuristic"
            );
            return false;
        };
        let ends_valid =
            self.graph.is_map_node(command.start) && self.graph.is_map_node(command.goal);
        if command.query <= self.last_query || !ends_valid || command.batch == 0 {
            tracing::error!(?command, "rejected a job");
            return false;
        }
        let (root, target) = match self.side {
            Side::Forward => (command.start, command.goal),
            Side::Backward => (command.goal, command.start),
        };
        tracing::trace!(query = command.query, "start");
        let root = self.graph.cell(root);
        let target = self.graph.cell(target);
        self.search.begin(
            self.graph,
            SearchSpec {
                root,
                target,
                heuristic,
                track_gmin: command.meet_rule == MEET_OPTIMAL,
                record_closed: true,
            },
        );
        self.mirror.begin(n);
        self.outbox.clear();
        self.last_query = command.query;
        self.job = Some(Job {
            query: command.query,
            root,
            meet_rule: command.meet_rule,
            batch: FIRST_BATCH.min(u64::from(command.batch)),
            batch_max: u64::from(command.batch),
            state: STATE_SEARCHING,
            sent: 0,
            seen: 0,
            best: Connection::NONE,
            best_closed: Connection::NONE,
            reach: 0.0,
            report_due: true,
            prune: command.prune == 1 && command.meet_rule == MEET_OPTIMAL,
            peer_fmin: 0.0,
            explored: (command.explored == 1).then(Vec::new),
        });
        let early = std::mem::take(&mut self.early);
        for (header, nodes) in early {
            if header.query == command.query {
                self.absorb(header, &nodes);
            } else if header.query > command.query {
                self.early.push((header, nodes));
            }
        }
        true
    }

    fn stop(&mut self, ports: &Ports, command: Command) -> Result<(), IpcError> {
        let Some(mut job) = self.job.take_if(|job| job.query == command.query) else {
            tracing::debug!(query = command.query, "stop for a query not running here");
            return Ok(());
        };
        let path = if command.meet == NO_NODE {
            None
        } else {
            self.search.path_to(command.meet)
        };
        if command.meet != NO_NODE && path.is_none() {
            tracing::error!(
                query = job.query,
                meet = command.meet,
                "asked for a half path through a node this side never reached"
            );
        }
        tracing::trace!(query = job.query, "stop");
        let c = &self.counters;
        let header = HalfHeader {
            query: job.query,
            pair: self.pair,
            side: self.side.code(),
            found: u32::from(path.is_some()),
            explored: 0,
            expansions: self.search.expansions(),
            batches_sent: c.batches_sent,
            nodes_sent: c.nodes_sent,
            batches_received: c.batches_received,
            reports_sent: c.reports_sent,
            messaging_ns: c.messaging.as_nanos() as u64,
            search_ns: c.search.as_nanos() as u64,
        };
        self.counters = Counters::default();
        let explored = match job.explored.take() {
            Some(mut explored) => {
                // Nodes closed since the last flush have not been streamed yet.
                self.search.take_closed(&mut explored);
                explored
            }
            None => Vec::new(),
        };
        let header = HalfHeader {
            explored: explored.len() as u32,
            ..header
        };
        let mut payload = path.unwrap_or_default();
        payload.extend_from_slice(&explored);
        ports.send_half(header, &payload)
    }

    fn take_batches(&mut self, ports: &Ports) -> Result<(), IpcError> {
        while let Some(sample) = ports
            .closed_in
            .receive()
            .map_err(ipc_err("receive a batch"))?
        {
            let header = *sample.user_header();
            match &self.job {
                Some(job) if job.query == header.query => self.absorb(header, sample.payload()),
                _ if header.query > self.last_query => {
                    self.early.push((header, sample.payload().to_vec()))
                }
                _ => {} // a batch of a query that has ended here
            }
        }
        Ok(())
    }

    /// Takes in one batch of the other side's closed nodes.
    fn absorb(&mut self, header: BatchHeader, nodes: &[ClosedNode]) {
        let Some(job) = self.job.as_mut() else {
            return;
        };
        if header.seq != job.seen + 1 {
            tracing::error!(
                query = header.query,
                seq = header.seq,
                expected = job.seen + 1,
                "rejected a batch out of order"
            );
            return;
        }
        let n = self.mirror.node_count();
        if let Some(bad) = nodes
            .iter()
            .find(|c| c.node as usize >= n || !(c.g >= 0.0 && c.g.is_finite()))
        {
            tracing::error!(?bad, "rejected a batch with an invalid node");
            return;
        }
        for closed in nodes {
            self.mirror.insert(closed.node, closed.g);
            if let Some(own) = self.search.g(closed.node) {
                let candidate = Connection {
                    cost: own + closed.g,
                    node: closed.node,
                };
                job.best.improve(candidate);
                if self.search.is_closed(closed.node) {
                    job.best_closed.improve(candidate);
                }
            }
        }
        // Bounds only tighten: fmin grows and the best cost falls on each side.
        job.peer_fmin = job.peer_fmin.max(header.fmin);
        if header.best_node != NO_NODE && (header.best_node as usize) < n {
            job.best.improve(Connection {
                cost: header.best,
                node: header.best_node,
            });
        }
        job.seen += 1;
        job.report_due = true;
        self.counters.batches_received += 1;
    }

    fn expand(&mut self) {
        let Some(job) = self.job.as_mut() else {
            return;
        };
        if job.state != STATE_SEARCHING {
            return;
        }
        if job.prune && job.best.exists() {
            self.search.set_pruning(Some(Pruning {
                best: job.best.cost,
                other_fmin: job.peer_fmin,
            }));
        }
        let status = self.search.expand(self.graph, job.batch);
        job.batch = (job.batch * 2).min(job.batch_max);
        let mut closed = std::mem::take(&mut self.closed);
        // A pruned node the other side has closed is still a connection (and must be
        // counted before the report that shows the pruned frontier).
        self.search.take_pruned(&mut closed);
        for &node in &closed {
            if let Some(other) = self.mirror.get(node) {
                let cost = self.search.g(node).expect("pruned nodes have g") + other;
                let candidate = Connection { cost, node };
                job.best.improve(candidate);
                job.best_closed.improve(candidate);
            }
        }
        closed.clear();
        self.search.take_closed(&mut closed);
        if let Some(explored) = &mut job.explored {
            explored.extend_from_slice(&closed);
        }
        let last = closed.last().copied();
        for &node in &closed {
            let g = self.search.g(node).expect("closed nodes have g");
            self.outbox.push(ClosedNode {
                node,
                parent: self
                    .search
                    .parent(node)
                    .expect("closed nodes have a parent"),
                g,
            });
            if let Some(other) = self.mirror.get(node) {
                let candidate = Connection {
                    cost: g + other,
                    node,
                };
                job.best.improve(candidate);
                job.best_closed.improve(candidate);
            }
        }
        closed.clear();
        self.closed = closed;
        if status == Status::Reached {
            // The target is the other side's root (g = 0 there).
            let target = last.expect("the target was closed");
            let candidate = Connection {
                cost: self.search.g(target).expect("closed nodes have g"),
                node: target,
            };
            job.best.improve(candidate);
            job.best_closed.improve(candidate);
        }
        if let Some(node) = last {
            let cell = self.graph.cell(node);
            let dx = f64::from(cell.x) - f64::from(job.root.x);
            let dy = f64::from(cell.y) - f64::from(job.root.y);
            job.reach = dx.hypot(dy);
        }
        job.state = match status {
            Status::Searching => STATE_SEARCHING,
            Status::Reached => STATE_REACHED,
            Status::Exhausted => STATE_EXHAUSTED,
        };
        job.report_due = true;
    }

    /// Publishes the outbox, then a report when one is due and everything closed so far has
    /// gone out (the coordinator's rule counts on `sent` covering every closed node).
    fn flush(&mut self, ports: &Ports) -> Result<(), IpcError> {
        let Some(job) = self.job.as_mut() else {
            return Ok(());
        };
        let fmin = self.search.fmin().unwrap_or(f64::INFINITY);
        if !self.outbox.is_empty() {
            let header = BatchHeader {
                query: job.query,
                seq: job.sent + 1,
                fmin,
                best: job.best.cost,
                best_node: job.best.node,
                reserved: 0,
            };
            if !ports.send_batch(header, &self.outbox)? {
                return Ok(());
            }
            job.sent += 1;
            self.counters.batches_sent += 1;
            self.counters.nodes_sent += self.outbox.len() as u64;
            self.outbox.clear();
        }
        if !job.report_due {
            return Ok(());
        }
        let gmin = if job.meet_rule == MEET_OPTIMAL {
            self.search.gmin().unwrap_or(f64::INFINITY)
        } else {
            0.0
        };
        let report = Report {
            query: job.query,
            pair: self.pair,
            side: self.side.code(),
            state: job.state,
            meet: job.best.node,
            meet_closed: job.best_closed.node,
            pid: std::process::id(),
            sent: job.sent,
            seen: job.seen,
            fmin,
            gmin,
            cost: job.best.cost,
            cost_closed: job.best_closed.cost,
            reach: job.reach,
            expansions: self.search.expansions(),
        };
        tracing::trace!(?report, "report");
        ports.send_report(&report)?;
        job.report_due = false;
        self.counters.reports_sent += 1;
        Ok(())
    }
}
