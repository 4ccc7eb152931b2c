//! A forward worker against hostile or broken peers: jobs it must refuse, batches it must
//! drop, claims it must not believe, and the notices that end a query early. The test plays
//! the coordinator and the backward side; every message the worker sends is recorded.

use super::*;
use crate::testing::job;
use search::{Graph, Grid, MoveRules};
use std::convert::Infallible;

struct Forward;
impl Direction for Forward {
    const SIDE: Side = Side::Forward;
    fn root_and_target(start: NodeId, goal: NodeId) -> (NodeId, NodeId) {
        (start, goal)
    }
}

struct Backward;
impl Direction for Backward {
    const SIDE: Side = Side::Backward;
    fn root_and_target(start: NodeId, goal: NodeId) -> (NodeId, NodeId) {
        (goal, start)
    }
}

/// What the worker sent.
#[derive(Default)]
struct Recorder {
    reports: Vec<Report>,
    batches: Vec<BatchHeader>,
    halves: Vec<(HalfHeader, Vec<NodeId>)>,
}

impl Outbox for Recorder {
    type Error = Infallible;

    fn report(&mut self, report: &Report) -> Result<(), Infallible> {
        self.reports.push(*report);
        Ok(())
    }

    fn batch(&mut self, header: BatchHeader, _: &[ClosedNode]) -> Result<bool, Infallible> {
        self.batches.push(header);
        Ok(true)
    }

    fn half(&mut self, header: HalfHeader, path: &[NodeId]) -> Result<(), Infallible> {
        self.halves.push((header, path.to_vec()));
        Ok(())
    }
}

/// An open 60 x 60 map; the query (2, 3) -> (50, 41) costs 38 sqrt 2 + 10.
struct Bench {
    grid: Grid,
    graph: Graph,
    terrain: Vec<u8>,
}

impl Bench {
    fn new() -> Self {
        let grid = Grid::new(60, 60).unwrap();
        let graph = Graph::new(&grid, MoveRules::default());
        let terrain = grid.padded_terrain_codes().to_vec();
        Self {
            grid,
            graph,
            terrain,
        }
    }

    fn worker(&self) -> Worker<'_> {
        self.worker_of::<Forward>()
    }

    fn worker_of<D: Direction>(&self) -> Worker<'_> {
        let map = SharedMap {
            graph: self.graph.view(),
            terrain: &self.terrain,
        };
        Worker::new::<D>(0, map, 0, Carry::default())
    }

    fn ends(&self) -> (NodeId, NodeId) {
        let node = |x, y| self.grid.node(Cell::new(x, y));
        (node(2, 3), node(50, 41))
    }

    fn start(&self, query: u64) -> Command {
        let (start, goal) = self.ends();
        Command::start(query, job(start, goal))
    }
}

fn batch(query: u64, seq: u64, nodes: &[ClosedNode]) -> (BatchHeader, Vec<ClosedNode>) {
    let header = BatchHeader {
        query,
        seq,
        fmin: 0.0,
        best: f64::INFINITY,
        best_node: NO_NODE,
        answered: 0,
    };
    (header, nodes.to_vec())
}

/// Hands the worker a command; it must go on.
fn command(worker: &mut Worker<'_>, out: &mut Recorder, command: Command) {
    let Ok(asked) = worker.on_command(command, Instant::now(), out);
    assert_eq!(asked, Commands::Continue);
}

/// Steps until the worker is idle (at most `limit` steps).
fn run(worker: &mut Worker<'_>, out: &mut Recorder, limit: usize) {
    for _ in 0..limit {
        let Ok(step) = worker.step(Instant::now(), out);
        if step == Step::Idle {
            return;
        }
    }
    panic!("the worker was still busy after {limit} steps");
}

fn states(out: &Recorder, query: u64) -> Vec<WorkerState> {
    let of_query = out.reports.iter().filter(|r| r.query == query);
    of_query.map(|r| r.state().unwrap()).collect()
}

#[test]
fn malformed_jobs_are_rejected_and_do_not_use_up_their_query_number() {
    let bench = Bench::new();
    let (mut worker, mut out) = (bench.worker(), Recorder::default());
    let (s, g) = bench.ends();
    let off_map = Command::start(1, job(s, NodeId::MAX - 7));
    let unknown_heuristic = Command {
        heuristic: 99,
        ..bench.start(2)
    };
    let unknown_engine = Command {
        engine: 7,
        ..bench.start(2)
    };
    let no_batch = Command {
        batch: 0,
        ..bench.start(2)
    };
    for bad in [off_map, unknown_heuristic, unknown_engine, no_batch] {
        command(&mut worker, &mut out, bad);
        let last = out.reports.last().unwrap();
        assert_eq!(
            (last.query, last.state()),
            (bad.query, Ok(WorkerState::Rejected))
        );
    }
    // Query 2 is still free: the good one runs, to the whole path.
    command(&mut worker, &mut out, Command::start(2, job(s, g)));
    run(&mut worker, &mut out, 1000);
    let (header, path) = out.halves.last().unwrap();
    assert_eq!((header.query, header.whole), (2, 1));
    assert_eq!((path.first(), path.last()), (Some(&s), Some(&g)));
}

#[test]
fn a_start_on_a_newer_map_waits_for_it() {
    let bench = Bench::new();
    let (mut worker, mut out) = (bench.worker(), Recorder::default());
    let (s, g) = bench.ends();
    let newer = Command::start(
        1,
        Job {
            map_version: 1,
            ..job(s, g)
        },
    );
    let Ok(asked) = worker.on_command(newer, Instant::now(), &mut out);
    assert_eq!(asked, Commands::NewMap);
    let carry = worker.into_carry();
    assert_eq!(carry.wanted_version(), Some(1));
}

#[test]
fn bad_batches_are_dropped_and_the_query_is_answered_alone() {
    let bench = Bench::new();
    let (mut worker, mut out) = (bench.worker(), Recorder::default());
    let (s, g) = bench.ends();
    command(&mut worker, &mut out, bench.start(3));
    let near_goal = ClosedNode {
        node: bench.grid.node(Cell::new(49, 40)),
        parent: g,
        g: 1.0,
    };
    let off_map = ClosedNode {
        node: NodeId::MAX - 1,
        ..near_goal
    };
    let not_a_number = ClosedNode {
        g: f64::NAN,
        ..near_goal
    };
    // A claim that a much cheaper path exists, through a node the worker has not reached:
    // a worker only takes connections it can trace.
    let unreached = ClosedNode {
        node: bench.grid.node(Cell::new(58, 1)),
        parent: g,
        g: 0.0,
    };
    for (header, nodes) in [
        batch(3, 5, &[near_goal]), // out of order: the first batch has seq 1
        batch(3, 1, &[off_map]),
        batch(3, 1, &[not_a_number]),
        batch(2, 1, &[near_goal]), // a query that never ran here
        batch(3, 1, &[unreached]),
    ] {
        worker.on_batch(header, &nodes);
    }
    run(&mut worker, &mut out, 1000);
    // Only the well-formed batch (the unreached claim) was taken in, and it connected
    // nothing: the worker's best connection is its own path to the target.
    let last = out.reports.last().unwrap();
    assert_eq!((last.seen, last.meet), (1, NO_NODE));
    let (header, path) = out.halves.last().unwrap();
    assert_eq!((header.query, header.whole, header.found), (3, 1, 1));
    let cells: Vec<Cell> = path.iter().map(|&n| bench.grid.cell(n)).collect();
    assert_eq!((path.first(), path.last()), (Some(&s), Some(&g)));
    let cost = search::moves::check_path(&bench.grid, MoveRules::default(), &cells).unwrap();
    let optimum = 38.0 * std::f64::consts::SQRT_2 + 10.0;
    assert!((cost - optimum).abs() < 1e-9, "{cost} vs {optimum}");
}

/// The other side claims the start at cost 0 (sent before the start command): the worker
/// still closes its target, but its path is not the best connection, so it must not send it
/// as the answer; it reports and answers the stop with the half through the connection.
#[test]
fn a_target_dearer_than_a_known_connection_waits_for_the_stop() {
    let bench = Bench::new();
    let (mut worker, mut out) = (bench.worker(), Recorder::default());
    let (s, _) = bench.ends();
    let (header, nodes) = batch(
        4,
        1,
        &[ClosedNode {
            node: s,
            parent: s,
            g: 0.0,
        }],
    );
    worker.on_batch(header, &nodes);
    command(&mut worker, &mut out, bench.start(4));
    run(&mut worker, &mut out, 1000);
    let last = out.reports.last().unwrap();
    assert_eq!(last.state(), Ok(WorkerState::Reached));
    assert_eq!((last.meet, last.cost), (s, 0.0));
    assert!(
        out.halves.is_empty(),
        "sent a path that is not the best connection"
    );
    command(&mut worker, &mut out, Command::stop(4, s));
    let (header, path) = out.halves.last().unwrap();
    assert_eq!(
        (header.whole, header.found, path.as_slice()),
        (0, 1, &[s][..])
    );
}

/// The other side says it has sent query 5's whole path before query 5 starts here: the
/// worker drops the query without searching it.
#[test]
fn a_query_the_other_side_answered_is_not_searched() {
    let bench = Bench::new();
    let (mut worker, mut out) = (bench.worker(), Recorder::default());
    let (s, _) = bench.ends();
    let (mut answered, _) = batch(5, 1, &[]);
    answered.best_node = s;
    answered.answered = 1;
    worker.on_batch(answered, &[]);
    command(&mut worker, &mut out, bench.start(5));
    run(&mut worker, &mut out, 10);
    assert!(states(&out, 5).is_empty() && out.halves.is_empty());
}

/// A job whose time limit runs out: the worker stops and says so, then answers the stop with
/// an empty half.
#[test]
fn a_job_out_of_time_says_so_and_answers_the_stop() {
    let bench = Bench::new();
    let (mut worker, mut out) = (bench.worker(), Recorder::default());
    let (s, g) = bench.ends();
    let limited = Job {
        time_limit: Some(Duration::from_secs(60)),
        ..job(s, g)
    };
    let started = Instant::now();
    let Ok(_) = worker.on_command(Command::start(7, limited), started, &mut out);
    // The first step reports its batch; the next, a minute on, finds the time over.
    let Ok(_) = worker.step(started, &mut out);
    let Ok(_) = worker.step(started + Duration::from_secs(61), &mut out);
    assert_eq!(states(&out, 7).last(), Some(&WorkerState::OutOfTime));
    command(&mut worker, &mut out, Command::stop(7, NO_NODE));
    let (header, path) = out.halves.last().unwrap();
    assert_eq!((header.whole, header.found, path.len()), (0, 0, 0));
}

/// The backward side of a pair that meets between jump points rebuilds the forward side's
/// lines from its batches: a line from a node off the map (here the border) is refused with
/// its batch, and a good one that reaches the cells this side covered is a connection.
#[test]
fn a_meeting_backward_side_refuses_lines_off_the_map_and_meets_good_ones() {
    let bench = Bench::new();
    let (mut worker, mut out) = (bench.worker_of::<Backward>(), Recorder::default());
    worker.take_map(Engine::JpsPlus, None);
    let (s, g) = bench.ends();
    let meeting = Job {
        engine: Engine::JpsPlus,
        meet_at_cells: true,
        batch: 1,
        ..job(s, g)
    };
    command(&mut worker, &mut out, Command::start(4, meeting));
    // The first step expands the root alone, whose scans cover the whole open map.
    let Ok(_) = worker.step(Instant::now(), &mut out);
    let from_border = ClosedNode {
        node: s,
        parent: 0,
        g: 0.0,
    };
    let root_line = ClosedNode {
        node: s,
        parent: s,
        g: 0.0,
    };
    for (header, nodes) in [batch(4, 1, &[from_border]), batch(4, 1, &[root_line])] {
        worker.on_batch(header, &nodes);
    }
    let Ok(_) = worker.step(Instant::now(), &mut out);
    let last = out.reports.last().unwrap();
    let optimum = 38.0 * std::f64::consts::SQRT_2 + 10.0;
    // The meeting cell: the forward root or a covered cell one move from it, at the optimum.
    let (meet, root) = (bench.grid.cell(last.meet), bench.grid.cell(s));
    assert_eq!(last.seen, 1);
    assert!(
        meet.x.abs_diff(root.x).max(meet.y.abs_diff(root.y)) <= 1,
        "{meet:?}"
    );
    assert!(
        (last.cost - optimum).abs() < 1e-9,
        "{} vs {optimum}",
        last.cost
    );
}
