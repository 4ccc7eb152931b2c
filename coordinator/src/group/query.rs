//! The query protocol: a start command to a free pair, the stopping rule on the pair's
//! reports, the stop command, and the two half paths joined into the answer. Every message
//! from a worker is checked; one that breaks the protocol is a [`ProtocolError`], and the
//! pair that sent it is replaced and its query run again.

use super::GroupPlanner;
use super::error::{GroupError, ProtocolError};
use super::router::{self, Route, Took};
use super::stopping::{Decision, Frontiers};
use crate::feed::Feed;
use crate::planner::{AnsweredBy, Explored, GroupStats, PlanOutcome, PlanRequest, Planner};
use search::meeting::Connection;
use search::{Cell, Engine, NodeId, Path};
use shared::*;
use std::time::{Duration, Instant};

/// A half path as a worker sent it.
#[derive(Debug)]
pub struct Half {
    header: HalfHeader,
    nodes: Vec<NodeId>,
    /// The nodes the side closed, when the query asked for them.
    explored: Vec<NodeId>,
}

/// A query a pair is working on.
#[derive(Debug)]
pub struct Active {
    pub index: usize,
    pub query: u64,
    pub request: PlanRequest,
    /// The engine both sides run.
    engine: Engine,
    /// Earlier runs of this request that a replaced pair cut short.
    pub attempts: u32,
    /// [`Pending::asked`].
    pub asked: Instant,
    /// [`Pending::routed`].
    pub routed: Option<Routed>,
    /// A worker reported that the try's time ran out: the coordinator gives up on it now.
    out_of_time: bool,
    /// The coordinator gave up on the pair ([`Routed::give_up_at`]) and answered the query
    /// itself: the pair's halves, once in, only free the pair.
    pub abandoned: bool,
    /// When the pair last showed progress: the dispatch, then each report of the query.
    heard: Instant,
    frontiers: Frontiers,
    /// Set once the stop command is out.
    stop: Option<Stop>,
    reports: u64,
    halves: [Option<Half>; 2],
}

/// The stop command of a query: where the halves meet, and when it went out.
#[derive(Debug, Clone, Copy)]
struct Stop {
    meet: Connection,
    at: Instant,
}

/// How long a pair may go without a report while it searches, or without its half paths
/// after the stop command; then it is replaced (a worker that is alive but stuck or silent
/// would otherwise hold the query for ever). A searching worker reports after every step of
/// at most `--batch` expansions, and answers a stop at once: far within this.
const QUIET_TIMEOUT: Duration = Duration::from_secs(10);

/// A job waiting for a pair.
#[derive(Debug, Clone, Copy)]
pub struct Pending {
    /// The request's index in the caller's list.
    pub index: usize,
    pub request: PlanRequest,
    /// Earlier runs that a replaced pair cut short.
    pub attempts: u32,
    /// When the coordinator took the query up: its time counts from here, the coordinator's
    /// own try and a first run a crash cut short included.
    pub asked: Instant,
    /// The router sent it to a pair (it did not finish within the inline budget): its time
    /// goes into the router's measure of that route.
    pub routed: Option<Routed>,
}

/// How the router sent a query to a pair.
#[derive(Debug, Clone, Copy)]
pub struct Routed {
    /// The engine both sides search with.
    pub engine: Engine,
    /// For a try of a route that may not be the best: when the coordinator stops waiting
    /// for the pair and answers the query itself.
    pub give_up_at: Option<Instant>,
}

impl Routed {
    /// What the query, taken up at `asked`, took over the pair: an answer that came after
    /// the time it was given (the coordinator did not get a core in time to give up) is
    /// measured as one given up on.
    pub fn took(&self, asked: Instant, spent: Duration) -> Took {
        match self
            .give_up_at
            .map(|at| at.saturating_duration_since(asked))
        {
            Some(after) if spent > after => Took::GaveUp { after, spent },
            _ => Took::Answered(spent),
        }
    }
}

impl GroupPlanner {
    /// The engine that answers `request`: the one asked for where it applies, and A* for the
    /// paper's rule, which is defined on the cells both sides closed. The router may send
    /// the query to a pair with A* instead ([`Pending::routed`]).
    pub(super) fn engine_for(&self, request: &PlanRequest) -> Engine {
        match self.options.meet {
            MeetRule::Paper => Engine::Astar,
            MeetRule::Optimal => self.local.engine_for(request),
        }
    }

    /// Starts a query on `pair`.
    pub(super) fn dispatch(
        &mut self,
        pair: usize,
        Pending {
            index,
            request,
            attempts,
            asked,
            routed,
        }: Pending,
    ) -> Result<(), GroupError> {
        self.next_query += 1;
        let query = self.next_query;
        tracing::debug!(query, pair, ?request, "dispatch");
        let engine = routed.map_or_else(|| self.engine_for(&request), |r| r.engine);
        let job = Job {
            start: self.local.grid().node(request.start),
            goal: self.local.grid().node(request.goal),
            heuristic: request.heuristic,
            meet_rule: self.options.meet,
            engine,
            batch: self.options.batch.max(1),
            prune: self.options.prune,
            explored: request.explored,
            time_limit: routed
                .and_then(|r| r.give_up_at)
                .map(|at| at.saturating_duration_since(Instant::now())),
            map_version: self.map_version,
        };
        self.ports.command(pair, Command::start(query, job))?;
        let distance = {
            let dx = f64::from(request.start.x) - f64::from(request.goal.x);
            let dy = f64::from(request.start.y) - f64::from(request.goal.y);
            dx.hypot(dy)
        };
        self.pairs[pair] = Some(Active {
            index,
            query,
            request,
            engine,
            attempts,
            asked,
            routed,
            out_of_time: false,
            abandoned: false,
            heard: Instant::now(),
            frontiers: Frontiers::new(self.options.meet, distance),
            stop: None,
            reports: 0,
            halves: [None, None],
        });
        Ok(())
    }

    /// Applies the stopping rule to every report that has arrived.
    pub(super) fn take_reports(&mut self) -> Result<(), GroupError> {
        while let Some(sample) = self
            .ports
            .reports
            .receive()
            .map_err(ipc_err("receive a report"))?
        {
            let report = *sample.payload();
            let pair = report.pair as usize;
            if let Some(violation) = self.take_report(report)? {
                self.replace_pair(pair, violation.into())?;
            }
        }
        Ok(())
    }

    /// One report; a protocol violation of the pair's current query is returned.
    fn take_report(&mut self, report: Report) -> Result<Option<ProtocolError>, GroupError> {
        let side = match report.side() {
            Ok(side) => side,
            Err(code) => {
                tracing::error!(%code, ?report, "rejected a report");
                return Ok(None);
            }
        };
        let pair = report.pair as usize;
        let state = report.state();
        if state == Ok(WorkerState::Ready) {
            self.worker_ready(pair, side, report.pid)?;
            return Ok(None);
        }
        let Some(Some(active)) = self.pairs.get_mut(pair) else {
            tracing::debug!(?report, "ignored a report of a pair without a query");
            return Ok(None);
        };
        if active.query != report.query || active.stop.is_some() {
            return Ok(None); // late news of a query that has ended or is ending
        }
        let state = match state {
            Ok(WorkerState::Rejected) => {
                return Ok(Some(ProtocolError::Rejected {
                    query: report.query,
                    side,
                }));
            }
            Ok(WorkerState::OutOfTime) => {
                // Given up on in this round ([`GroupPlanner::give_up_late_tries`]).
                if active.routed.is_some_and(|r| r.give_up_at.is_some()) {
                    active.out_of_time = true;
                    return Ok(None);
                }
                return Ok(Some(ProtocolError::OutOfTime {
                    query: report.query,
                    side,
                }));
            }
            Ok(state) => state,
            Err(code) => {
                return Ok(Some(ProtocolError::Code {
                    query: report.query,
                    side,
                    what: "report",
                    code,
                }));
            }
        };
        active.reports += 1;
        active.heard = Instant::now();
        match active.frontiers.add(side, state, report) {
            Ok(Decision::Continue) => Ok(None),
            Ok(Decision::Stop(meet)) => {
                tracing::debug!(query = active.query, pair, ?meet, "stop");
                active.stop = Some(Stop {
                    meet,
                    at: Instant::now(),
                });
                let stop = Command::stop(active.query, meet.node);
                self.ports.command(pair, stop)?;
                Ok(None)
            }
            Err(violation) => Ok(Some(violation)),
        }
    }

    /// When the coordinator must next give up on a pair's try ([`Routed::give_up_at`]).
    pub(super) fn next_give_up(&self) -> Option<Instant> {
        (self.pairs.iter().flatten())
            .filter(|active| active.stop.is_none())
            .filter_map(|active| active.routed.and_then(|r| r.give_up_at))
            .min()
    }

    /// Answers itself every query whose try over a pair has run past its time (or whose
    /// worker said so), and stops that pair (it takes a query again once its halves are in).
    /// The whole time of the query, the wait included, goes into the router's exploration
    /// budget.
    pub(super) fn give_up_late_tries(&mut self, feed: &mut dyn Feed) -> Result<(), GroupError> {
        let now = Instant::now();
        for pair in 0..self.pairs.len() {
            let Some(active) = &mut self.pairs[pair] else {
                continue;
            };
            let Some(routed) = active.routed else {
                continue;
            };
            let due = active.out_of_time || routed.give_up_at.is_some_and(|at| now >= at);
            if active.stop.is_some() || !due {
                continue;
            }
            let late = routed.give_up_at.map(|at| now - at);
            tracing::debug!(query = active.query, pair, ?late, "gave up on a try");
            active.stop = Some(Stop {
                meet: Connection::NONE,
                at: now,
            });
            active.abandoned = true;
            let (index, request, asked) = (active.index, active.request, active.asked);
            self.ports
                .command(pair, Command::stop(active.query, NO_NODE))?;
            let answer = self.local.plan(request).map(|outcome| PlanOutcome {
                elapsed: asked.elapsed(),
                answered_by: AnsweredBy::Coordinator,
                ..outcome
            });
            if let Ok(outcome) = &answer {
                self.record_pair(&request, routed, asked, outcome.elapsed);
            }
            feed.answer(index, answer);
        }
        Ok(())
    }

    /// Takes what a long query took over `route` into the router's measure.
    pub(super) fn record_route(&mut self, request: &PlanRequest, route: Route, took: Took) {
        let distance = router::distance(request.start, request.goal);
        let engine = self.engine_for(request);
        self.router.record(engine, distance, route, took);
    }

    /// Takes the time `spent` on a query the router sent to a pair, taken up at `asked`
    /// (answered by the pair, or by the coordinator after giving up), into its measure.
    pub(super) fn record_pair(
        &mut self,
        request: &PlanRequest,
        routed: Routed,
        asked: Instant,
        spent: Duration,
    ) {
        self.record_route(
            request,
            Route::Pair(routed.engine),
            routed.took(asked, spent),
        );
    }

    /// Collects half paths; returns the pairs whose query has both.
    pub(super) fn take_halves(&mut self) -> Result<Vec<usize>, GroupError> {
        let mut complete = Vec::new();
        while let Some(sample) = self
            .ports
            .halves
            .receive()
            .map_err(ipc_err("receive a half path"))?
        {
            let header = *sample.user_header();
            let pair = header.pair as usize;
            let (Ok(side), Some(slot)) = (header.side(), self.pairs.get_mut(pair)) else {
                tracing::error!(?header, "rejected a half path from an unknown worker");
                continue;
            };
            // A half of a query cut short, or already answered by the other side's whole
            // path (its stop crossed the news that the path was out).
            let Some(active) = slot.as_mut().filter(|a| a.query == header.query) else {
                continue;
            };
            let payload = sample.payload();
            match take_half(active, side, header, payload) {
                Ok(true) if active.stop.is_none() => {
                    // A whole path before the stop: the other side is still searching.
                    active.stop = Some(Stop {
                        meet: Connection::NONE,
                        at: Instant::now(),
                    });
                    self.ports
                        .post(pair, Command::stop(active.query, NO_NODE))?;
                    complete.push(pair);
                }
                Ok(true) => complete.push(pair),
                Ok(false) => {}
                Err(violation) => self.replace_pair(pair, violation.into())?,
            }
        }
        Ok(complete)
    }

    /// Replaces every pair that has been quiet for too long: no report while it searches, or
    /// no half paths after the stop.
    pub(super) fn replace_silent_pairs(&mut self) -> Result<(), GroupError> {
        for pair in 0..self.pairs.len() {
            let Some(active) = &self.pairs[pair] else {
                continue;
            };
            let (query, waited) = (active.query, QUIET_TIMEOUT);
            let silence = match active.stop {
                Some(stop) if stop.at.elapsed() > waited => {
                    ProtocolError::NoHalves { query, waited }
                }
                None if active.heard.elapsed() > waited => {
                    ProtocolError::NoReports { query, waited }
                }
                _ => continue,
            };
            self.replace_pair(pair, silence.into())?;
        }
        Ok(())
    }

    /// Joins the halves of a finished query into the answer. A whole path that a side sent
    /// when it reached its target joins the one-node half of the other side's root (whose
    /// counters are not waited for: they count as zero).
    pub(super) fn finish(&self, active: &Active) -> Result<PlanOutcome, ProtocolError> {
        let query = active.query;
        let whole = Side::BOTH.into_iter().find(|side| {
            active.halves[side.index()]
                .as_ref()
                .is_some_and(|h| h.header.whole == 1)
        });
        let root_only = |cell: Cell| Half {
            header: HalfHeader {
                found: 1,
                ..HalfHeader::default()
            },
            nodes: vec![self.local.grid().node(cell)],
            explored: Vec::new(),
        };
        let (start, goal) = (active.request.start, active.request.goal);
        let (fwd_root, bwd_root);
        let (fwd, bwd, meet) = match (whole, &active.halves, active.stop) {
            (Some(Side::Forward), [Some(fwd), _], _) => {
                bwd_root = root_only(goal);
                (fwd, &bwd_root, Some(self.local.grid().node(goal)))
            }
            (Some(Side::Backward), [_, Some(bwd)], _) => {
                fwd_root = root_only(start);
                (&fwd_root, bwd, Some(self.local.grid().node(start)))
            }
            (None, [Some(fwd), Some(bwd)], Some(Stop { meet, .. })) => {
                (fwd, bwd, meet.exists().then_some(meet.node))
            }
            _ => return Err(ProtocolError::HalvesDoNotJoin { query }),
        };
        let path = match meet {
            Some(meet) => Some(self.join(active, meet, fwd, bwd)?),
            None => None,
        };
        let stats = GroupStats::from_halves(&fwd.header, &bwd.header, active.reports);
        let explored = active.request.explored.then(|| {
            let cells = |half: &Half| {
                half.explored
                    .iter()
                    .filter(|&&n| self.local.grid().is_map_node(n))
                    .map(|&n| self.local.grid().cell(n))
                    .collect()
            };
            Explored {
                forward: cells(fwd),
                backward: cells(bwd),
                meet: meet.map(|node| self.local.grid().cell(node)),
            }
        });
        Ok(PlanOutcome {
            explored,
            path,
            engine: active.engine,
            expansions: fwd.header.expansions + bwd.header.expansions,
            elapsed: active.asked.elapsed(),
            optimal: self.options.meet == MeetRule::Optimal
                && active.request.heuristic.is_admissible(self.local.rules()),
            answered_by: AnsweredBy::Pair,
            group: Some(stats),
        })
    }

    fn join(
        &self,
        active: &Active,
        meet: NodeId,
        fwd: &Half,
        bwd: &Half,
    ) -> Result<Path, ProtocolError> {
        let query = active.query;
        let start = self.local.grid().node(active.request.start);
        let goal = self.local.grid().node(active.request.goal);
        let joins = |half: &Half, root: NodeId| {
            half.header.found == 1
                && half.nodes.first() == Some(&root)
                && half.nodes.last() == Some(&meet)
                && half.nodes.iter().all(|&n| self.local.grid().is_map_node(n))
        };
        if !joins(fwd, start) || !joins(bwd, goal) {
            return Err(ProtocolError::HalvesDoNotJoin { query });
        }
        let nodes: Vec<NodeId> = fwd
            .nodes
            .iter()
            .chain(bwd.nodes.iter().rev().skip(1))
            .copied()
            .collect();
        // The start was checked with the query: the move table checks the rest.
        let cost = self
            .local
            .view()
            .path_cost(&nodes)
            .map_err(|source| ProtocolError::InvalidPath { query, source })?;
        let cells = nodes.iter().map(|&n| self.local.grid().cell(n)).collect();
        Ok(Path { cells, cost })
    }
}

/// Files one half path with its query; true when the query has its answer: both halves, or
/// a whole path. A half path is the answer to a stop command: one that comes before it
/// (unless it is the whole path of a side that reached its target), or twice, breaks the
/// protocol.
fn take_half(
    active: &mut Active,
    side: Side,
    header: HalfHeader,
    payload: &[NodeId],
) -> Result<bool, ProtocolError> {
    let query = active.query;
    let whole = header.whole == 1;
    if active.stop.is_none() && !whole {
        return Err(ProtocolError::EarlyHalf { query, side });
    }
    let slot = &mut active.halves[side.index()];
    if slot.is_some() {
        return Err(ProtocolError::DuplicateHalf { query, side });
    }
    let split = payload.len().checked_sub(header.explored as usize).ok_or(
        ProtocolError::ExploredCount {
            query,
            explored: header.explored,
            len: payload.len(),
        },
    )?;
    *slot = Some(Half {
        header,
        nodes: payload[..split].to_vec(),
        explored: payload[split..].to_vec(),
    });
    Ok(whole || active.halves.iter().all(Option::is_some))
}
