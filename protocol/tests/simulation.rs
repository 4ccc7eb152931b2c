//! A deterministic simulation of the pair protocol: the forward and the backward
//! [`Worker`] of one or two pairs and the coordinator's [`Exchange`] of each query, in one
//! thread, with every message delivered when a seeded scheduler says so. Each service is a
//! queue per publisher, as iceoryx2 keeps them: the order within a queue holds, and nothing
//! else does (a side runs many steps before the other hears of them; the coordinator takes
//! reports and half paths of every worker in any interleaving, and routes each by the pair
//! and side it names). Reports are overwritten
//! oldest first when a queue is full, batches are refused when the other side's queue is
//! full and offered again, and batch sizes vary from 1 expansion up.
//!
//! Every answer is checked against the independent Dijkstra: equal cost under the optimal
//! rule (every engine, with and without pruning, with and without the closed nodes asked
//! for), a real path no shorter under the paper's. `TWINSTAR_SIM_CASES` sets the number of
//! schedules (2,000 by default); `TWINSTAR_SIM_SEED` replays one.

use protocol::exchange::{Exchange, Filed, Heard};
use protocol::worker::{Carry, Commands, Direction, Outbox, SharedMap, Step, Worker};
use rand::{Rng, RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use search::moves::check_path;
use search::random::{random_grid, random_queries};
use search::{Cell, Connectivity, Engine, Graph, Grid, Heuristic, MoveRules, NodeId};
use shared::{
    BatchHeader, ClosedNode, Command, HalfHeader, Job, MeetRule, Report, Side, UnknownCode,
};
use std::collections::VecDeque;
use std::convert::Infallible;
use std::time::Instant;

/// Scheduler turns a case may take before it counts as hung.
const MAX_TURNS: usize = 400_000;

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

/// One case: a map, its rules, the group's settings and the queries.
#[derive(Debug)]
struct Case {
    grid: Grid,
    rules: MoveRules,
    pairs: usize,
    engine: Engine,
    heuristic: Heuristic,
    meet_rule: MeetRule,
    prune: bool,
    /// Jump point search that meets between jump points ([`Job::meet_at_cells`]).
    meet_at_cells: bool,
    batch: u32,
    explored: bool,
    queries: Vec<(Cell, Cell)>,
    /// Capacity of a report queue (older reports are overwritten) and of a batch queue
    /// (a full one refuses the batch).
    report_capacity: usize,
    batch_capacity: usize,
}

impl Case {
    fn draw(rng: &mut ChaCha8Rng) -> Case {
        let (width, height) = (rng.random_range(2..36), rng.random_range(2..28));
        let density = rng.random_range(0.0..0.45);
        let grid = random_grid(width, height, density, rng.next_u64()).unwrap();
        let engine = Engine::ALL[rng.random_range(0..Engine::ALL.len())];
        let meet_rule = match engine {
            Engine::Astar if rng.random_bool(0.2) => MeetRule::Paper,
            _ => MeetRule::Optimal,
        };
        let rules = match engine {
            Engine::Astar => MoveRules {
                connectivity: match rng.random_bool(0.25) {
                    true => Connectivity::Four,
                    false => Connectivity::Eight,
                },
                corner_cutting: rng.random_bool(0.25),
            },
            _ => MoveRules::default(),
        };
        let admissible: Vec<Heuristic> = (Heuristic::ALL.into_iter())
            .filter(|h| h.is_admissible(rules) && engine.resolve(rules, *h, false) == engine)
            .collect();
        let heuristic = admissible[rng.random_range(0..admissible.len())];
        let queries = random_queries(&grid, rng.random_range(1..5), rng.next_u64());
        let meet_at_cells = engine.is_jump_point_search() && rng.random_bool(0.6);
        Case {
            rules,
            pairs: rng.random_range(1..3),
            engine,
            heuristic,
            meet_rule,
            prune: rng.random_bool(0.7),
            meet_at_cells,
            batch: [1, 2, 3, 8, 64, 1024][rng.random_range(0..6)],
            explored: rng.random_bool(0.15),
            queries,
            report_capacity: rng.random_range(1..6),
            batch_capacity: rng.random_range(1..8),
            grid,
        }
    }
}

impl Case {
    /// A case for a jump point pair that meets between jump points: larger and more open
    /// maps and longer queries than [`Case::draw`]'s, with small batches, so that the sides
    /// meet far from both ends and the g test, not a side reaching its target, decides.
    fn draw_meeting(rng: &mut ChaCha8Rng) -> Case {
        let (width, height) = (rng.random_range(12..64), rng.random_range(8..48));
        let density = rng.random_range(0.0..0.35);
        let grid = random_grid(width, height, density, rng.next_u64()).unwrap();
        let engine = [Engine::Jps, Engine::JpsPlus][rng.random_range(0..2)];
        let rules = MoveRules::default();
        let heuristics = [
            Heuristic::Octile,
            Heuristic::Euclidean,
            Heuristic::Chebyshev,
        ];
        Case {
            rules,
            pairs: rng.random_range(1..3),
            engine,
            heuristic: heuristics[rng.random_range(0..heuristics.len())],
            meet_rule: MeetRule::Optimal,
            prune: rng.random_bool(0.7),
            meet_at_cells: true,
            batch: [1, 2, 4, 16, 64][rng.random_range(0..5)],
            explored: rng.random_bool(0.1),
            queries: random_queries(&grid, rng.random_range(1..4), rng.next_u64()),
            report_capacity: rng.random_range(1..6),
            batch_capacity: rng.random_range(1..8),
            grid,
        }
    }
}

/// The queues of one pair: index 0 is the forward side's, 1 the backward side's.
#[derive(Default)]
struct PairWires {
    commands: [VecDeque<Command>; 2],
    /// Batches a side sent, to the other.
    batches: [VecDeque<(BatchHeader, Vec<ClosedNode>)>; 2],
    reports: [VecDeque<Report>; 2],
    halves: [VecDeque<(HalfHeader, Vec<NodeId>)>; 2],
}

/// A worker's outbox in the simulation: its pair's queues.
struct SimOutbox<'a> {
    side: usize,
    wires: &'a mut PairWires,
    report_capacity: usize,
    batch_capacity: usize,
}

impl Outbox for SimOutbox<'_> {
    type Error = Infallible;

    fn report(&mut self, report: &Report) -> Result<(), Infallible> {
        let queue = &mut self.wires.reports[self.side];
        if queue.len() == self.report_capacity {
            queue.pop_front();
        }
        queue.push_back(*report);
        Ok(())
    }

    fn batch(&mut self, header: BatchHeader, nodes: &[ClosedNode]) -> Result<bool, Infallible> {
        let queue = &mut self.wires.batches[self.side];
        if queue.len() >= self.batch_capacity {
            return Ok(false);
        }
        queue.push_back((header, nodes.to_vec()));
        Ok(true)
    }

    fn half(&mut self, header: HalfHeader, path: &[NodeId]) -> Result<(), Infallible> {
        self.wires.halves[self.side].push_back((header, path.to_vec()));
        Ok(())
    }
}

/// How many of `len` waiting messages have arrived: often all, often none, sometimes some.
fn arrived(rng: &mut ChaCha8Rng, len: usize) -> usize {
    match rng.random_range(0..4) {
        0 => 0,
        1 => rng.random_range(0..=len),
        _ => len,
    }
}

/// A query a pair works on.
struct Running {
    index: usize,
    exchange: Exchange,
}

/// Runs `case` under the schedule `rng` picks; the answers, by query, or what went wrong.
fn simulate(case: &Case, rng: &mut ChaCha8Rng) -> Result<Vec<Option<f64>>, String> {
    let graph = Graph::new(&case.grid, case.rules);
    let terrain = case.grid.padded_terrain_codes();
    let map = SharedMap {
        graph: graph.view(),
        terrain,
    };
    let now = Instant::now();
    let mut workers: Vec<[Worker<'_>; 2]> = (0..case.pairs as u32)
        .map(|pair| {
            let mut sides = [
                Worker::new::<Forward>(pair, map, 0, Carry::default()),
                Worker::new::<Backward>(pair, map, 0, Carry::default()),
            ];
            sides.iter_mut().for_each(|w| w.take_map(case.engine, None));
            sides
        })
        .collect();
    let mut wires: Vec<PairWires> = (0..case.pairs).map(|_| PairWires::default()).collect();
    let mut running: Vec<Option<Running>> = (0..case.pairs).map(|_| None).collect();
    let mut answers = vec![None; case.queries.len()];
    let (mut next, mut done, mut next_query) = (0, 0, 0);
    for _ in 0..MAX_TURNS {
        if done == case.queries.len() {
            return Ok(answers.into_iter().map(Option::unwrap).collect());
        }
        // The coordinator hands waiting queries to free pairs.
        for (pair, slot) in running.iter_mut().enumerate() {
            if slot.is_none() && next < case.queries.len() {
                next_query += 1;
                let (start, goal) = case.queries[next];
                let distance =
                    f64::from(start.x.abs_diff(goal.x)).hypot(f64::from(start.y.abs_diff(goal.y)));
                let exchange = Exchange::new(next_query, job(case, (start, goal)), distance);
                send(&mut wires[pair], exchange.start_command());
                *slot = Some(Running {
                    index: next,
                    exchange,
                });
                next += 1;
            }
        }
        let pair = rng.random_range(0..case.pairs);
        let turn = rng.random_range(0..3);
        if turn < 2 {
            let mut out = SimOutbox {
                side: turn,
                wires: &mut wires[pair],
                report_capacity: case.report_capacity,
                batch_capacity: case.batch_capacity,
            };
            worker_turn(&mut workers[pair][turn], &mut out, rng, now)?;
            continue;
        }
        let Some(finished) = coordinator_turn(&mut running, &mut wires, rng)? else {
            continue;
        };
        let joined = finished
            .exchange
            .finish(graph.view())
            .map_err(|e| e.to_string())?;
        let (start, goal) = case.queries[finished.index];
        if let Some(path) = &joined.path {
            let cost =
                check_path(&case.grid, case.rules, &path.cells).map_err(|e| e.to_string())?;
            let ends = (path.cells.first(), path.cells.last());
            if ends != (Some(&start), Some(&goal)) || (cost - path.cost).abs() > 1e-9 {
                return Err(format!(
                    "path {:?} does not join {start} and {goal}",
                    path.cells
                ));
            }
        }
        answers[finished.index] = Some(joined.path.map(|p| p.cost));
        done += 1;
    }
    Err(format!("no answer after {MAX_TURNS} turns"))
}

/// The job the coordinator would send for `(start, goal)`.
fn job(case: &Case, (start, goal): (Cell, Cell)) -> Job {
    Job {
        start: case.grid.node(start),
        goal: case.grid.node(goal),
        heuristic: case.heuristic,
        meet_rule: case.meet_rule,
        engine: case.engine,
        batch: case.batch,
        prune: case.prune,
        explored: case.explored,
        meet_at_cells: case.meet_at_cells,
        time_limit: None,
        map_version: 0,
    }
}

/// A worker takes what has arrived of its commands and batches, then steps a few times.
fn worker_turn(
    worker: &mut Worker<'_>,
    out: &mut SimOutbox<'_>,
    rng: &mut ChaCha8Rng,
    now: Instant,
) -> Result<(), String> {
    let side = out.side;
    for _ in 0..arrived(rng, out.wires.commands[side].len()) {
        let command = out.wires.commands[side].pop_front().unwrap();
        let Ok(asked) = worker.on_command(command, now, out);
        if asked != Commands::Continue {
            return Err(format!("a worker was asked to leave by {command:?}"));
        }
    }
    let other = 1 - side;
    for _ in 0..arrived(rng, out.wires.batches[other].len()) {
        let (header, nodes) = out.wires.batches[other].pop_front().unwrap();
        worker.on_batch(header, &nodes);
    }
    for _ in 0..rng.random_range(1..4) {
        let Ok(step) = worker.step(now, out);
        if step == Step::Idle {
            break;
        }
    }
    Ok(())
}

/// The coordinator takes what has arrived of every worker's reports and half paths, in an
/// interleaving the scheduler picks, and hands each to the query its own pair and side name
/// (as the group routes them); the first query that has its answer, its pair left free.
fn coordinator_turn(
    running: &mut [Option<Running>],
    wires: &mut [PairWires],
    rng: &mut ChaCha8Rng,
) -> Result<Option<Running>, String> {
    // Per worker (pair, side): how many of its reports and half paths have arrived.
    let mut reports: Vec<[usize; 2]> = (wires.iter())
        .map(|w| [0, 1].map(|side| arrived(rng, w.reports[side].len())))
        .collect();
    let mut halves: Vec<[usize; 2]> = (wires.iter())
        .map(|w| [0, 1].map(|side| arrived(rng, w.halves[side].len())))
        .collect();
    while reports.iter().chain(&halves).flatten().any(|&n| n > 0) {
        let (from, side) = (rng.random_range(0..wires.len()), rng.random_range(0..2));
        if rng.random_bool(0.5) && reports[from][side] > 0 {
            reports[from][side] -= 1;
            let report = wires[from].reports[side].pop_front().unwrap();
            let (pair, which) = route(report.pair, report.side(), from, side)?;
            let slot = &mut running[pair];
            let Some(query) = slot.as_mut().filter(|q| q.exchange.query() == report.query) else {
                continue; // late news of an earlier query
            };
            match query.exchange.on_report(which, report) {
                Ok(Heard::Continue) => {}
                Ok(Heard::Stop(stop)) => send(&mut wires[pair], stop),
                Ok(Heard::OutOfTime) => return Err("out of time without a time limit".into()),
                Err(violation) => return Err(violation.to_string()),
            }
        } else if halves[from][side] > 0 {
            halves[from][side] -= 1;
            let (header, payload) = wires[from].halves[side].pop_front().unwrap();
            let (pair, which) = route(header.pair, header.side(), from, side)?;
            let slot = &mut running[pair];
            let Some(query) = slot.as_mut().filter(|q| q.exchange.query() == header.query) else {
                continue;
            };
            match query.exchange.on_half(which, header, &payload) {
                Ok(Filed::Pending) => {}
                Ok(Filed::Complete(stop)) => {
                    stop.into_iter()
                        .for_each(|stop| send(&mut wires[pair], stop));
                    return Ok(slot.take());
                }
                Err(violation) => return Err(violation.to_string()),
            }
        }
    }
    Ok(None)
}

/// The pair and side a message names, checked against the worker that sent it.
fn route(
    pair: u32,
    side: Result<Side, UnknownCode>,
    from: usize,
    sent_by: usize,
) -> Result<(usize, Side), String> {
    match side {
        Ok(side) if pair as usize == from && side.index() == sent_by => Ok((from, side)),
        named => Err(format!(
            "worker {from}/{sent_by} sent a message that names pair {pair}, side {named:?}"
        )),
    }
}

/// A command to both workers of a pair.
fn send(wires: &mut PairWires, command: Command) {
    wires.commands.iter_mut().for_each(|q| q.push_back(command));
}

/// Runs one seeded case drawn by `draw` and checks its answers against Dijkstra's.
fn check(seed: u64, draw: fn(&mut ChaCha8Rng) -> Case) -> Result<(), String> {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let case = draw(&mut rng);
    let answers = simulate(&case, &mut rng)?;
    for (&(start, goal), answer) in case.queries.iter().zip(answers) {
        let truth =
            oracle::dijkstra(&case.grid, case.rules, start)[oracle::index(&case.grid, goal)];
        let fine = match (answer, case.meet_rule) {
            (None, _) => truth.is_infinite(),
            (Some(cost), MeetRule::Optimal) => (cost - truth).abs() < 1e-9,
            (Some(cost), MeetRule::Paper) => cost >= truth - 1e-9,
        };
        if !fine {
            return Err(format!(
                "{start} -> {goal}: answered {answer:?}, Dijkstra says {truth} ({:?} {:?}, {} pairs, batch {}, prune {}, at cells {}, explored {})",
                case.engine,
                case.meet_rule,
                case.pairs,
                case.batch,
                case.prune,
                case.meet_at_cells,
                case.explored
            ));
        }
    }
    Ok(())
}

/// Runs the seeds the environment names (`TWINSTAR_SIM_SEED`, `TWINSTAR_SIM_CASES`, else
/// `cases`) and fails with the first few that answer unlike Dijkstra.
fn check_seeds(cases: u64, draw: fn(&mut ChaCha8Rng) -> Case) {
    let seeds: Vec<u64> = match std::env::var("TWINSTAR_SIM_SEED") {
        Ok(seed) => vec![seed.parse().expect("TWINSTAR_SIM_SEED is a number")],
        Err(_) => {
            let cases = std::env::var("TWINSTAR_SIM_CASES").map_or(cases, |n| {
                n.parse().expect("TWINSTAR_SIM_CASES is a number")
            });
            (0..cases).collect()
        }
    };
    let failures: Vec<String> = (seeds.iter())
        .filter_map(|&seed| check(seed, draw).err().map(|e| format!("seed {seed}: {e}")))
        .collect();
    assert!(
        failures.is_empty(),
        "{} of {} schedules failed (replay one with TWINSTAR_SIM_SEED):\n{}",
        failures.len(),
        seeds.len(),
        failures[..failures.len().min(10)].join("\n")
    );
}

#[test]
fn every_schedule_answers_as_dijkstra() {
    check_seeds(2000, Case::draw);
}

#[test]
fn every_schedule_of_a_pair_that_meets_between_jump_points_answers_as_dijkstra() {
    check_seeds(1000, Case::draw_meeting);
}
