//! The worker's part of a query: start, expand in steps, exchange closed nodes with the
//! other side, report, and send the half path when the coordinator stops the query.

use crate::Direction;
use crate::engine::{Searcher, SharedMap};
use crate::ports::Ports;
use search::grid::Terrain;
use search::meeting::{Connection, Mirror};
use search::{Cell, Engine, NodeId, Pruning, SearchSpec, Status};
use shared::*;
use std::time::{Duration, Instant};

/// Expansions in a query's first batch (batches double from there up to the job's size).
const FIRST_BATCH: u64 = 64;
/// How far the target's cost may lie above the best connection for the whole path to stand
/// as the answer: floating-point noise between equal sums of 1 and sqrt 2 only.
const WHOLE_PATH_SLACK: f64 = 1e-9;

/// What the loop should do next.
pub enum Step {
    /// More work is ready.
    Busy,
    /// Nothing to do until a message arrives.
    Idle,
    Shutdown,
    /// A start command names a newer map: the worker takes it ([`Worker::into_carry`]).
    NewMap,
}

/// What a worker hands to the one that replaces it on a newer map.
#[derive(Default)]
pub struct Carry {
    last_query: u64,
    early: Vec<(BatchHeader, Vec<ClosedNode>)>,
    /// The start command that named the newer map, to run first.
    start: Option<Command>,
}

impl Carry {
    /// The map version the waiting start command names.
    pub fn wanted_version(&self) -> Option<u64> {
        self.start.map(|command| command.map_version)
    }
}

/// What the commands asked for.
enum Commands {
    Continue,
    Shutdown,
    NewMap,
}

/// The query being answered.
struct Running {
    query: u64,
    root: Cell,
    target: NodeId,
    meet_rule: MeetRule,
    /// Expansions in the next batch: starts small and doubles up to `batch_max`, so that a
    /// short query exchanges its first nodes early and a long one sends few messages.
    batch: u64,
    batch_max: u64,
    /// The search's expansion count when the last batch went out.
    flushed_at: u64,
    state: WorkerState,
    /// Batches published and batches of the other side processed, in this query.
    sent: u64,
    seen: u64,
    best: Connection,
    best_closed: Connection,
    reach: f64,
    /// The closed nodes and a report go out next: a batch is full, the state changed, or
    /// the other side's news moved the bounds. A report always follows every node closed
    /// so far (the coordinator's rule counts on `sent`), so no step expands until then.
    report_due: bool,
    prune: bool,
    /// The other side's fmin, from its latest batch.
    peer_fmin: f64,
    /// Every node closed in this query, when the start command asked for them.
    explored: Option<Vec<NodeId>>,
    /// The whole path went out when the target was reached: the stop needs no answer.
    answered: bool,
    /// When the side stops at the job's time limit.
    give_up_at: Option<Instant>,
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

pub struct Worker<'map> {
    side: Side,
    /// This side's root and target from a query's start and goal ([`Direction`]).
    ends: fn(NodeId, NodeId) -> (NodeId, NodeId),
    pair: u32,
    map: SharedMap<'map>,
    /// The map's version ([`MapHeader::version`]).
    map_version: u64,
    search: Searcher,
    mirror: Mirror,
    job: Option<Running>,
    /// The last query started (queries arrive in increasing order).
    last_query: u64,
    /// A start command to run before any other (it named this map).
    start: Option<Command>,
    /// Batches of a query that has not started here yet (the other side was quicker).
    early: Vec<(BatchHeader, Vec<ClosedNode>)>,
    /// Closed nodes not yet published.
    outbox: Vec<ClosedNode>,
    /// Scratch list of the nodes closed by one expansion step.
    closed: Vec<NodeId>,
    counters: Counters,
}

impl<'map> Worker<'map> {
    /// A worker on `map` of `map_version`, going on from `carry`.
    pub fn new<D: Direction>(
        pair: u32,
        map: SharedMap<'map>,
        map_version: u64,
        carry: Carry,
    ) -> Self {
        Self {
            side: D::SIDE,
            ends: D::root_and_target,
            pair,
            map,
            map_version,
            search: Searcher::default(),
            mirror: Mirror::default(),
            job: None,
            last_query: carry.last_query,
            start: carry.start,
            early: carry.early,
            outbox: Vec::new(),
            closed: Vec::new(),
            counters: Counters::default(),
        }
    }

    /// Builds what queries with `engine` need, before the first one arrives.
    pub fn prepare(&mut self, engine: Engine) {
        self.search.prepare(self.map, engine);
    }

    /// What the next worker needs: no query runs between two maps.
    pub fn into_carry(self) -> Carry {
        Carry {
            last_query: self.last_query,
            early: self.early,
            start: self.start,
        }
    }

    pub fn step(&mut self, ports: &Ports) -> Result<Step, IpcError> {
        let started = Instant::now();
        match self.take_commands(ports)? {
            Commands::Continue => {}
            Commands::Shutdown => return Ok(Step::Shutdown),
            Commands::NewMap => return Ok(Step::NewMap),
        }
        self.take_batches(ports)?;
        let searched = Instant::now();
        self.counters.messaging += searched - started;
        if !self.job.as_ref().is_some_and(|job| job.report_due) {
            self.expand();
        }
        let flushing = Instant::now();
        self.counters.search += flushing - searched;
        self.send_whole(ports)?;
        self.flush(ports)?;
        self.counters.messaging += flushing.elapsed();
        Ok(match &self.job {
            Some(job) if job.state == WorkerState::Searching || !self.outbox.is_empty() => {
                Step::Busy
            }
            _ => Step::Idle,
        })
    }

    /// Handles pending commands, up to a shutdown or a start on a newer map.
    fn take_commands(&mut self, ports: &Ports) -> Result<Commands, IpcError> {
        loop {
            let command = match self.start.take() {
                Some(command) => command,
                None => match ports
                    .commands
                    .receive()
                    .map_err(ipc_err("receive a command"))?
                {
                    Some(sample) => *sample.payload(),
                    None => return Ok(Commands::Continue),
                },
            };
            match command.kind() {
                Ok(CommandKind::Start) if command.map_version > self.map_version => {
                    self.start = Some(command);
                    return Ok(Commands::NewMap);
                }
                Ok(CommandKind::Start) => {
                    if !self.start(&command) {
                        // Say so, or the coordinator would wait for this query forever.
                        let report = Report::state_only(
                            self.pair,
                            self.side,
                            command.query,
                            WorkerState::Rejected,
                        );
                        ports.send_report(&report)?;
                    }
                }
                Ok(CommandKind::Stop) => self.stop(ports, command)?,
                Ok(CommandKind::Shutdown) => return Ok(Commands::Shutdown),
                Err(unknown) => tracing::error!("rejected a command: {unknown}"),
            }
        }
    }

    /// Starts a job; false when it is rejected (and logged).
    fn start(&mut self, command: &Command) -> bool {
        let graph = self.map.graph;
        let n = graph.node_count();
        let job = match command.job() {
            Ok(job) => job,
            Err(unknown) => {
                tracing::error!("rejected a job: {unknown}");
                return false;
            }
        };
        let (root, target) = (self.ends)(job.start, job.goal);
        // Jump point search assumes moves of uniform cost.
        let engine_valid = !(graph.is_weighted() && job.engine.is_jump_point_search());
        let ends_valid = engine_valid
            && graph.is_map_node(job.start)
            && graph.is_map_node(job.goal)
            // Jump point search runs on the map of the root's terrain.
            && Terrain::from_code(self.map.terrain[root as usize]).is_some_and(Terrain::is_passable);
        let this_map = job.map_version == self.map_version;
        if command.query <= self.last_query || !ends_valid || job.batch == 0 || !this_map {
            tracing::error!(?command, "rejected a job");
            return false;
        }
        tracing::trace!(query = command.query, "start");
        let root = graph.cell(root);
        let target = graph.cell(target);
        self.search.begin(
            self.map,
            job.engine,
            SearchSpec {
                root,
                target,
                heuristic: job.heuristic,
                track_gmin: job.meet_rule == MeetRule::Optimal && job.engine == Engine::Astar,
                record_closed: true,
            },
        );
        self.mirror.begin(n);
        self.outbox.clear();
        self.last_query = command.query;
        self.job = Some(Running {
            query: command.query,
            root,
            target: graph.node(target),
            meet_rule: job.meet_rule,
            batch: FIRST_BATCH.min(u64::from(job.batch)),
            batch_max: u64::from(job.batch),
            flushed_at: 0,
            state: WorkerState::Searching,
            sent: 0,
            seen: 0,
            best: Connection::NONE,
            best_closed: Connection::NONE,
            reach: 0.0,
            report_due: true,
            prune: job.prune && job.meet_rule == MeetRule::Optimal,
            peer_fmin: 0.0,
            explored: job.explored.then(Vec::new),
            answered: false,
            give_up_at: job.time_limit.map(|limit| Instant::now() + limit),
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
        if job.answered {
            return Ok(());
        }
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
        let header = self.half_header(&job, path.is_some(), false);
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

    /// The header of this side's half path of `job`, with the query's counters (which it
    /// resets for the next query).
    fn half_header(&mut self, job: &Running, found: bool, whole: bool) -> HalfHeader {
        let c = std::mem::take(&mut self.counters);
        HalfHeader {
            query: job.query,
            pair: self.pair,
            side: self.side.code(),
            found: u32::from(found),
            explored: 0,
            whole: u32::from(whole),
            reserved: 0,
            expansions: self.search.expansions(),
            batches_sent: c.batches_sent,
            nodes_sent: c.nodes_sent,
            batches_received: c.batches_received,
            reports_sent: c.reports_sent,
            messaging_ns: c.messaging.as_nanos() as u64,
            search_ns: c.search.as_nanos() as u64,
        }
    }

    /// Sends the whole path once this side has reached its target: the answer, without
    /// waiting for the coordinator's stop and the other half (a round trip of wake-ups).
    /// Only when the path is the best connection this side knows: after pruning, the target
    /// may be reached at a higher cost than a connection that justified a prune, and then the
    /// answer runs through that connection (the stop and the halves). Not when the query
    /// wants the closed nodes of both sides, which only the stop brings.
    fn send_whole(&mut self, ports: &Ports) -> Result<(), IpcError> {
        let Some(mut job) = self.job.take() else {
            return Ok(());
        };
        let reached = job.state == WorkerState::Reached;
        let target_g = self.search.g(job.target).unwrap_or(f64::INFINITY);
        let best = target_g <= job.best.cost + WHOLE_PATH_SLACK;
        if reached && best && !job.answered && job.explored.is_none() {
            let path = self.search.path_to(job.target).unwrap_or_default();
            let header = self.half_header(&job, !path.is_empty(), true);
            ports.send_half(header, &path)?;
            job.answered = true;
            let ended = BatchHeader {
                query: job.query,
                seq: job.sent + 1,
                fmin: f64::INFINITY,
                best: target_g,
                best_node: job.target,
                answered: 1,
            };
            // Best effort: if the other side's buffer is full, the coordinator's stop ends it.
            ports.send_batch(ended, &[])?;
        }
        self.job = Some(job);
        Ok(())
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
        if header.answered == 1 {
            tracing::trace!(query = job.query, "the other side answered");
            self.job = None;
            return;
        }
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
        let known = (job.best, job.best_closed);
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
        // A better connection may end the query: the coordinator hears of it now. Otherwise
        // the count of batches seen goes out with this side's next batch (a report per batch
        // received made the two sides answer each other's batches with tiny ones).
        job.report_due |= (job.best, job.best_closed) != known;
        self.counters.batches_received += 1;
    }

    fn expand(&mut self) {
        let Some(job) = self.job.as_mut() else {
            return;
        };
        if job.state != WorkerState::Searching {
            return;
        }
        if job.give_up_at.is_some_and(|at| Instant::now() >= at) {
            tracing::trace!(query = job.query, "out of time");
            job.state = WorkerState::OutOfTime;
            job.report_due = true;
            return;
        }
        if job.prune && job.best.exists() {
            self.search.set_pruning(Some(Pruning {
                best: job.best.cost,
                other_fmin: job.peer_fmin,
            }));
        }
        // A step runs to the end of the batch (a batch that went out early, with a report a
        // better connection asked for, leaves the rest of it).
        let budget = job
            .batch
            .saturating_sub(self.search.expansions() - job.flushed_at);
        let status = self.search.expand(self.map, budget.max(1));
        let unsent = self.search.expansions() - job.flushed_at;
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
            let cell = self.map.graph.cell(node);
            let dx = f64::from(cell.x) - f64::from(job.root.x);
            let dy = f64::from(cell.y) - f64::from(job.root.y);
            job.reach = dx.hypot(dy);
        }
        job.state = match status {
            Status::Searching => WorkerState::Searching,
            Status::Reached => WorkerState::Reached,
            Status::Exhausted => WorkerState::Exhausted,
        };
        job.report_due |= unsent >= job.batch || job.state != WorkerState::Searching;
    }

    /// Publishes the outbox, then a report when one is due and everything closed so far has
    /// gone out (the coordinator's rule counts on `sent` covering every closed node).
    fn flush(&mut self, ports: &Ports) -> Result<(), IpcError> {
        let Some(job) = self.job.as_mut() else {
            return Ok(());
        };
        if job.answered {
            // The whole path is out: the query is over for both sides.
            self.outbox.clear();
            return Ok(());
        }
        if !job.report_due {
            return Ok(());
        }
        let fmin = self.search.fmin().unwrap_or(f64::INFINITY);
        if !self.outbox.is_empty() {
            let header = BatchHeader {
                query: job.query,
                seq: job.sent + 1,
                fmin,
                best: job.best.cost,
                best_node: job.best.node,
                answered: 0,
            };
            if !ports.send_batch(header, &self.outbox)? {
                return Ok(());
            }
            job.sent += 1;
            self.counters.batches_sent += 1;
            self.counters.nodes_sent += self.outbox.len() as u64;
            self.outbox.clear();
        }
        let expansions = self.search.expansions();
        if expansions - job.flushed_at >= job.batch {
            job.batch = (job.batch * 2).min(job.batch_max);
        }
        job.flushed_at = expansions;
        let gmin = if job.meet_rule == MeetRule::Optimal {
            self.search.gmin().unwrap_or(f64::INFINITY)
        } else {
            0.0
        };
        let report = Report {
            query: job.query,
            pair: self.pair,
            side: self.side.code(),
            state: job.state.code(),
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
