//! What a worker does between messages: expand a step, then send what is due.

use super::{Outbox, Running, Step, WHOLE_PATH_SLACK, Worker};
use search::meeting::Connection;
use search::{Pruning, Status};
use shared::*;
use std::time::Instant;

impl Worker<'_> {
    /// Expands one step of the running query (unless a report is due first) and sends what
    /// is due: the whole path when this side has reached its target, the batch of closed
    /// nodes and the report. `now` is the time the job's time limit is measured against.
    pub fn step<O: Outbox>(&mut self, now: Instant, out: &mut O) -> Result<Step, O::Error> {
        let searched = Instant::now();
        if !self.job.as_ref().is_some_and(|job| job.report_due) {
            self.expand(now);
        }
        let flushing = Instant::now();
        self.counters.search += flushing - searched;
        self.send_whole(out)?;
        self.flush(out)?;
        self.counters.messaging += flushing.elapsed();
        Ok(match &self.job {
            Some(job) if job.state == WorkerState::Searching || !self.outbox.is_empty() => {
                Step::Busy
            }
            _ => Step::Idle,
        })
    }

    /// The header of this side's half path of `job`, with the query's counters (which it
    /// resets for the next query).
    pub(super) fn half_header(&mut self, job: &Running, found: bool, whole: bool) -> HalfHeader {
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
    fn send_whole<O: Outbox>(&mut self, out: &mut O) -> Result<(), O::Error> {
        let Some(mut job) = self.job.take() else {
            return Ok(());
        };
        let reached = job.state == WorkerState::Reached;
        let target_g = self.search.g(job.target).unwrap_or(f64::INFINITY);
        let best = target_g <= job.best.cost + WHOLE_PATH_SLACK;
        if reached && best && !job.answered && job.explored.is_none() {
            let path = self.search.path_to(job.target).unwrap_or_default();
            let header = self.half_header(&job, !path.is_empty(), true);
            out.half(header, &path)?;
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
            out.batch(ended, &[])?;
        }
        self.job = Some(job);
        Ok(())
    }

    fn expand(&mut self, now: Instant) {
        let Some(job) = self.job.as_mut() else {
            return;
        };
        if job.state != WorkerState::Searching {
            return;
        }
        if job.give_up_at.is_some_and(|at| now >= at) {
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
        if !job.at_cells {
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
        }
        closed.clear();
        self.search.take_closed(&mut closed);
        if let Some(explored) = &mut job.explored {
            explored.extend_from_slice(&closed);
        }
        let last = closed.last().copied();
        for &node in &closed {
            let g = self.search.g(node).expect("closed nodes have g");
            let parent = (self.search.parent(node)).expect("closed nodes have a parent");
            let sent = ClosedNode { node, parent, g };
            self.outbox.push(sent);
            if job.at_cells {
                match self.side {
                    Side::Forward => self.cells.keep_line(self.map, sent),
                    // The target ends the search: what lies past it is of no use.
                    Side::Backward if node != job.target => {
                        let found = self.cells.cover(self.map, &self.search, node, g);
                        job.best.improve(found);
                    }
                    Side::Backward => {}
                }
            } else if let Some(other) = self.mirror.get(node) {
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
    fn flush<O: Outbox>(&mut self, out: &mut O) -> Result<(), O::Error> {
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
            if !out.batch(header, &self.outbox)? {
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
        let gmin = if job.at_cells {
            // The forward side's lines reach only the jump points it closed: what it has not
            // covered lies beyond the parent of an open one.
            let of_parents = self.side == Side::Forward;
            (self.search.jump_gmin_below(job.best.cost, of_parents)).unwrap_or(f64::INFINITY)
        } else if job.meet_rule == MeetRule::Optimal {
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
        out.report(&report)?;
        job.report_due = false;
        self.counters.reports_sent += 1;
        Ok(())
    }
}
