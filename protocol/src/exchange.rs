//! The coordinator's side of one query on one pair, as a state machine without I/O: it makes
//! the start command, takes the pair's reports (the stopping rule decides when to stop),
//! files the half paths, and joins them into the answer. Every message is checked; one that
//! breaks the protocol is a [`ProtocolError`] (the caller replaces the pair and runs the
//! query again). Routing messages to their query, timeouts and retries are the caller's.

use crate::ProtocolError;
use crate::stopping::{Decision, Frontiers};
use search::meeting::Connection;
use search::{GraphView, NodeId, Path};
use shared::*;

/// One query as the coordinator follows it.
#[derive(Debug)]
pub struct Exchange {
    query: u64,
    job: Job,
    frontiers: Frontiers,
    /// Where the halves meet, once the stop command is out.
    stop: Option<Connection>,
    reports: u64,
    halves: [Option<Half>; 2],
}

/// What a report asks of the coordinator.
#[derive(Debug, Clone, Copy)]
pub enum Heard {
    /// Nothing yet.
    Continue,
    /// Send this stop command to both workers, and wake them: they answer with half paths.
    Stop(Command),
    /// A side ran out of the job's time limit: the coordinator gives up on the pair's try.
    OutOfTime,
}

/// What a half path completes.
#[derive(Debug, Clone, Copy)]
pub enum Filed {
    /// The other half is still to come.
    Pending,
    /// The query has its answer ([`Exchange::finish`]). A stop the other side needs, which
    /// wants no answer, comes with it: post it without waking that side (a searching worker
    /// reads its commands after every step).
    Complete(Option<Command>),
}

/// A half path as a worker sent it.
#[derive(Debug)]
struct Half {
    header: HalfHeader,
    nodes: Vec<NodeId>,
    /// The nodes the side closed, when the query asked for them.
    explored: Vec<NodeId>,
}

/// The answer a finished query gives.
#[derive(Debug, Clone)]
pub struct Joined {
    /// The path through the meeting node, checked move by move; `None`: there is none.
    pub path: Option<Path>,
    /// Each side's half path header (its counters): forward, backward.
    pub headers: [HalfHeader; 2],
    /// Reports taken for this query.
    pub reports: u64,
    /// The nodes each side closed, when the query asked for them: forward, backward.
    pub explored: Option<[Vec<NodeId>; 2]>,
    pub meet: Option<NodeId>,
}

impl Exchange {
    /// A query `query` with `job`; `distance` is the straight start-goal distance (the
    /// paper's d).
    pub fn new(query: u64, job: Job, distance: f64) -> Self {
        Self {
            query,
            job,
            frontiers: Frontiers::new(job.meet_rule, distance),
            stop: None,
            reports: 0,
            halves: [None, None],
        }
    }

    pub fn query(&self) -> u64 {
        self.query
    }

    /// The command that starts the query on both workers.
    pub fn start_command(&self) -> Command {
        Command::start(self.query, self.job)
    }

    /// Whether the stop command is out (after it, reports are late news).
    pub fn stopped(&self) -> bool {
        self.stop.is_some()
    }

    /// The job both workers run.
    pub fn job(&self) -> &Job {
        &self.job
    }

    /// One report of this query from `side` (a ready report is the caller's).
    pub fn on_report(&mut self, side: Side, report: Report) -> Result<Heard, ProtocolError> {
        let query = self.query;
        if self.stopped() {
            return Ok(Heard::Continue); // late news of a query that is ending
        }
        let state = match report.state() {
            Ok(WorkerState::Rejected) => return Err(ProtocolError::Rejected { query, side }),
            Ok(WorkerState::OutOfTime) if self.job.time_limit.is_some() => {
                return Ok(Heard::OutOfTime);
            }
            Ok(WorkerState::OutOfTime) => return Err(ProtocolError::OutOfTime { query, side }),
            Ok(state) => state,
            Err(code) => {
                let what = "report";
                return Err(ProtocolError::Code {
                    query,
                    side,
                    what,
                    code,
                });
            }
        };
        self.reports += 1;
        match self.frontiers.add(side, state, report)? {
            Decision::Continue => Ok(Heard::Continue),
            Decision::Stop(meet) => {
                tracing::debug!(query, ?meet, "stop");
                self.stop = Some(meet);
                Ok(Heard::Stop(Command::stop(query, meet.node)))
            }
        }
    }

    /// Gives up on the pair (the coordinator answers the query itself): the stop to post,
    /// which wants no answer (the halves, when they come, only free the pair).
    pub fn abandon(&mut self) -> Command {
        self.stop = Some(Connection::NONE);
        Command::stop(self.query, NO_NODE)
    }

    /// Files one half path of this query from `side`. A half path answers the stop command:
    /// one before it (unless it is the whole path of a side that reached its target), or a
    /// second from one side, breaks the protocol.
    pub fn on_half(
        &mut self,
        side: Side,
        header: HalfHeader,
        payload: &[NodeId],
    ) -> Result<Filed, ProtocolError> {
        let query = self.query;
        let whole = header.whole == 1;
        if self.stop.is_none() && !whole {
            return Err(ProtocolError::EarlyHalf { query, side });
        }
        let slot = &mut self.halves[side.index()];
        if slot.is_some() {
            return Err(ProtocolError::DuplicateHalf { query, side });
        }
        let explored = header.explored;
        let split = payload.len().checked_sub(explored as usize);
        let split = split.ok_or(ProtocolError::ExploredCount {
            query,
            explored,
            len: payload.len(),
        })?;
        *slot = Some(Half {
            header,
            nodes: payload[..split].to_vec(),
            explored: payload[split..].to_vec(),
        });
        if whole && self.stop.is_none() {
            // A whole path before the stop: the other side is still searching.
            self.stop = Some(Connection::NONE);
            return Ok(Filed::Complete(Some(Command::stop(query, NO_NODE))));
        }
        let complete = whole || self.halves.iter().all(Option::is_some);
        Ok(if complete {
            Filed::Complete(None)
        } else {
            Filed::Pending
        })
    }

    /// Joins the halves of a finished query into the answer, checked on `graph` (the
    /// coordinator's move table). A whole path that a side sent when it reached its target
    /// joins the one-node half of the other side's root (whose counters are not waited for:
    /// they count as zero).
    pub fn finish(&self, graph: GraphView<'_>) -> Result<Joined, ProtocolError> {
        let query = self.query;
        let (start, goal) = (self.job.start, self.job.goal);
        let whole = Side::BOTH.into_iter().find(|side| {
            let half = self.halves[side.index()].as_ref();
            half.is_some_and(|h| h.header.whole == 1)
        });
        let root_only = |node: NodeId| Half {
            header: HalfHeader {
                found: 1,
                ..HalfHeader::default()
            },
            nodes: vec![node],
            explored: Vec::new(),
        };
        let (fwd_root, bwd_root);
        let (fwd, bwd, meet) = match (whole, &self.halves, self.stop) {
            (Some(Side::Forward), [Some(fwd), _], _) => {
                bwd_root = root_only(goal);
                (fwd, &bwd_root, Some(goal))
            }
            (Some(Side::Backward), [_, Some(bwd)], _) => {
                fwd_root = root_only(start);
                (&fwd_root, bwd, Some(start))
            }
            (None, [Some(fwd), Some(bwd)], Some(meet)) => {
                (fwd, bwd, meet.exists().then_some(meet.node))
            }
            _ => return Err(ProtocolError::HalvesDoNotJoin { query }),
        };
        let path = match meet {
            Some(meet) => Some(self.join(graph, meet, fwd, bwd)?),
            None => None,
        };
        let explored = self.job.explored.then(|| {
            let nodes = |half: &Half| {
                let map_nodes = half.explored.iter().filter(|&&n| graph.is_map_node(n));
                map_nodes.copied().collect()
            };
            [nodes(fwd), nodes(bwd)]
        });
        Ok(Joined {
            path,
            headers: [fwd.header, bwd.header],
            reports: self.reports,
            explored,
            meet,
        })
    }

    fn join(
        &self,
        graph: GraphView<'_>,
        meet: NodeId,
        fwd: &Half,
        bwd: &Half,
    ) -> Result<Path, ProtocolError> {
        let query = self.query;
        let joins = |half: &Half, root: NodeId| {
            half.header.found == 1
                && half.nodes.first() == Some(&root)
                && half.nodes.last() == Some(&meet)
                && half.nodes.iter().all(|&n| graph.is_map_node(n))
        };
        if !joins(fwd, self.job.start) || !joins(bwd, self.job.goal) {
            return Err(ProtocolError::HalvesDoNotJoin { query });
        }
        let backward = bwd.nodes.iter().rev().skip(1);
        let nodes: Vec<NodeId> = fwd.nodes.iter().chain(backward).copied().collect();
        // The start was checked with the query: the move table checks the rest.
        let cost = graph
            .path_cost(&nodes)
            .map_err(|source| ProtocolError::InvalidPath { query, source })?;
        let cells = nodes.iter().map(|&n| graph.cell(n)).collect();
        Ok(Path { cells, cost })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::testing::job;
    use search::{Cell, Graph, Grid, MoveRules};

    /// A 10 x 10 open map and the query (1, 1) -> (4, 1).
    struct Bench {
        grid: Grid,
        graph: Graph,
    }

    impl Bench {
        fn new() -> Self {
            let grid = Grid::new(10, 10).unwrap();
            let graph = Graph::new(&grid, MoveRules::default());
            Self { grid, graph }
        }

        fn node(&self, x: u32) -> NodeId {
            self.grid.node(Cell::new(x, 1))
        }

        fn exchange(&self) -> Exchange {
            Exchange::new(9, job(self.node(1), self.node(4)), 3.0)
        }
    }

    fn report(state: WorkerState, sent: u64, cost: f64, meet: NodeId) -> Report {
        Report {
            query: 9,
            meet,
            sent,
            cost,
            fmin: 1.0,
            ..Report::state_only(0, Side::Forward, 9, state)
        }
    }

    fn half(found: bool, whole: bool, explored: u32) -> HalfHeader {
        HalfHeader {
            query: 9,
            found: u32::from(found),
            whole: u32::from(whole),
            explored,
            ..HalfHeader::default()
        }
    }

    /// Stops the exchange at the connection through `meet` of cost `cost`.
    fn stopped(bench: &Bench, cost: f64, meet: NodeId) -> Exchange {
        let mut exchange = bench.exchange();
        let reached = report(WorkerState::Reached, 1, cost, meet);
        let heard = exchange.on_report(Side::Forward, reached).unwrap();
        assert!(matches!(heard, Heard::Stop(stop) if stop.meet == meet));
        exchange
    }

    #[test]
    fn the_halves_through_the_meeting_node_are_the_answer() {
        let bench = Bench::new();
        let (s, m, g) = (bench.node(1), bench.node(2), bench.node(4));
        let mut exchange = stopped(&bench, 3.0, m);
        let filed = exchange.on_half(Side::Forward, half(true, false, 0), &[s, m]);
        assert!(matches!(filed, Ok(Filed::Pending)));
        let back = [g, bench.node(3), m];
        let filed = exchange.on_half(Side::Backward, half(true, false, 0), &back);
        assert!(matches!(filed, Ok(Filed::Complete(None))));
        let joined = exchange.finish(bench.graph.view()).unwrap();
        let path = joined.path.unwrap();
        assert_eq!((path.cells.len(), path.cost), (4, 3.0));
        assert_eq!(joined.meet, Some(m));
        // Reports after the stop are late news.
        let late = report(WorkerState::Searching, 2, 1.0, m);
        assert!(matches!(
            exchange.on_report(Side::Backward, late),
            Ok(Heard::Continue)
        ));
    }

    #[test]
    fn a_whole_path_before_the_stop_answers_and_stops_the_other_side() {
        let bench = Bench::new();
        let (s, g) = (bench.node(1), bench.node(4));
        let mut exchange = bench.exchange();
        let whole = [s, bench.node(2), bench.node(3), g];
        let filed = exchange.on_half(Side::Forward, half(true, true, 0), &whole);
        let Ok(Filed::Complete(Some(stop))) = filed else {
            panic!("{filed:?}");
        };
        assert_eq!((stop.kind(), stop.meet), (Ok(CommandKind::Stop), NO_NODE));
        let joined = exchange.finish(bench.graph.view()).unwrap();
        assert_eq!(joined.path.unwrap().cost, 3.0);
    }

    #[test]
    fn messages_that_break_the_protocol_are_named() {
        let bench = Bench::new();
        let (s, m, g) = (bench.node(1), bench.node(2), bench.node(4));
        let mut exchange = bench.exchange();
        let early = exchange.on_half(Side::Forward, half(true, false, 0), &[s, m]);
        assert!(matches!(early, Err(ProtocolError::EarlyHalf { .. })));

        let searching = report(WorkerState::Searching, 3, f64::INFINITY, NO_NODE);
        exchange.on_report(Side::Forward, searching).unwrap();
        let older = report(WorkerState::Searching, 2, f64::INFINITY, NO_NODE);
        let out_of_order = exchange.on_report(Side::Forward, older);
        assert!(matches!(
            out_of_order,
            Err(ProtocolError::ReportOutOfOrder { .. })
        ));
        let bad_state = Report {
            state: 77,
            ..searching
        };
        let code = exchange.on_report(Side::Forward, bad_state);
        assert!(matches!(code, Err(ProtocolError::Code { .. })));
        let rejected = report(WorkerState::Rejected, 0, f64::INFINITY, NO_NODE);
        let rejected = exchange.on_report(Side::Backward, rejected);
        assert!(matches!(rejected, Err(ProtocolError::Rejected { .. })));
        let unasked = report(WorkerState::OutOfTime, 4, f64::INFINITY, NO_NODE);
        let unasked = exchange.on_report(Side::Forward, unasked);
        assert!(matches!(unasked, Err(ProtocolError::OutOfTime { .. })));

        let mut exchange = stopped(&bench, 3.0, m);
        let too_many = exchange.on_half(Side::Forward, half(true, false, 5), &[s, m]);
        assert!(matches!(too_many, Err(ProtocolError::ExploredCount { .. })));
        exchange
            .on_half(Side::Forward, half(true, false, 0), &[s, m])
            .unwrap();
        let twice = exchange.on_half(Side::Forward, half(true, false, 0), &[s, m]);
        assert!(matches!(twice, Err(ProtocolError::DuplicateHalf { .. })));
        // A backward half that does not end at the meeting node.
        exchange
            .on_half(Side::Backward, half(true, false, 0), &[g, bench.node(3)])
            .unwrap();
        let apart = exchange.finish(bench.graph.view());
        assert!(matches!(apart, Err(ProtocolError::HalvesDoNotJoin { .. })));

        // Halves that join but jump a cell.
        let mut exchange = stopped(&bench, 3.0, m);
        exchange
            .on_half(Side::Forward, half(true, false, 0), &[s, m])
            .unwrap();
        exchange
            .on_half(Side::Backward, half(true, false, 0), &[g, m])
            .unwrap();
        let jump = exchange.finish(bench.graph.view());
        assert!(matches!(jump, Err(ProtocolError::InvalidPath { .. })));
    }
}
