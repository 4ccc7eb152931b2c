//! When may a bidirectional query stop? Decided from the workers' reports, which arrive late
//! and out of step with each other.
//!
//! `optimal`: stop when U <= max(fminF, fminB), using each side's latest report, or when
//! U <= gminF + gminB, using a *paired* F and B report: each must be older than what the
//! other side had processed when it sent its latest report. Why that pairing makes the g test
//! sound with delayed messages is argued in ARCHITECTURE.md ("The stopping rule, and why it
//! is safe with delayed messages").
//!
//! `paper`: the paper's steps 4-6: keep searching while d1 + d2 < d, then stop at the best
//! node closed on both sides, if there is one. Not optimal; kept for comparison.

use crate::ProtocolError;
use search::astar::F_TOLERANCE;
use search::meeting::Connection;
use shared::{MeetRule, Report, Side, WorkerState};

/// What the coordinator should do after a report.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Decision {
    Continue,
    /// Stop and merge through this connection ([`Connection::NONE`]: there is no path).
    Stop(Connection),
}

/// The reports of one query, per side, in arrival order.
#[derive(Debug)]
pub struct Frontiers {
    rule: MeetRule,
    /// Straight-line start-goal distance (the paper's d).
    distance: f64,
    reports: [Vec<Report>; 2],
}

impl Frontiers {
    pub fn new(rule: MeetRule, distance: f64) -> Self {
        Self {
            rule,
            distance,
            reports: [Vec::new(), Vec::new()],
        }
    }

    /// Takes in one report (of this query) and decides. A report older than the side's last
    /// one (fewer batches sent or seen) breaks the protocol: the g test's pairing relies on
    /// each side's reports coming in order.
    pub fn add(
        &mut self,
        side: Side,
        state: WorkerState,
        report: Report,
    ) -> Result<Decision, ProtocolError> {
        if let Some(last) = self.reports[side.index()].last()
            && (report.sent < last.sent || report.seen < last.seen)
        {
            return Err(ProtocolError::ReportOutOfOrder {
                query: report.query,
                side,
                sent: report.sent,
                seen: report.seen,
                last_sent: last.sent,
                last_seen: last.seen,
            });
        }
        let pick = match self.rule {
            MeetRule::Optimal => |r: &Report| (r.cost, r.meet),
            MeetRule::Paper => |r: &Report| (r.cost_closed, r.meet_closed),
        };
        // A side that has closed its target has the answer (A* itself proves that g; and in
        // the paper's rule its d1 = d). A side that has run out of nodes has proved the other
        // end unreachable, or, after pruning, that no connection beats the best known one.
        // Either way the other side is not needed.
        if matches!(state, WorkerState::Reached | WorkerState::Exhausted) {
            let other = self.reports[side.other().index()].last();
            return Ok(Decision::Stop(best_of(
                std::iter::once(&report).chain(other),
                pick,
            )));
        }
        self.reports[side.index()].push(report);
        let (Some(f), Some(b)) = (self.reports[0].last(), self.reports[1].last()) else {
            return Ok(Decision::Continue);
        };
        Ok(match self.rule {
            MeetRule::Optimal => self.optimal(f, b),
            MeetRule::Paper => paper(self.distance, f, b),
        })
    }

    fn optimal(&self, f: &Report, b: &Report) -> Decision {
        let best = best_of([f, b], |r| (r.cost, r.meet));
        if best.exists() && best.cost <= f.fmin.max(b.fmin) + F_TOLERANCE {
            return Decision::Stop(best);
        }
        if best.exists()
            && let (Some(f_old), Some(b_old)) = (
                latest_covered(&self.reports[0], b.seen),
                latest_covered(&self.reports[1], f.seen),
            )
            && best.cost <= f_old.gmin + b_old.gmin + F_TOLERANCE
        {
            return Decision::Stop(best);
        }
        Decision::Continue
    }
}

fn paper(distance: f64, f: &Report, b: &Report) -> Decision {
    let best = best_of([f, b], |r| (r.cost_closed, r.meet_closed));
    if f.reach + b.reach >= distance && best.exists() {
        return Decision::Stop(best);
    }
    Decision::Continue
}

/// The cheapest of the reports' connections.
fn best_of<'a>(
    reports: impl IntoIterator<Item = &'a Report>,
    pick: impl Fn(&Report) -> (f64, u32),
) -> Connection {
    let mut best = Connection::NONE;
    for report in reports {
        let (cost, node) = pick(report);
        best.improve(Connection { cost, node });
    }
    best
}

/// The latest report that had published no more than `seen` batches, that is, whose closed
/// nodes the other side had all processed.
fn latest_covered(reports: &[Report], seen: u64) -> Option<&Report> {
    let covered = reports.partition_point(|r| r.sent <= seen);
    covered.checked_sub(1).map(|i| &reports[i])
}

#[cfg(test)]
mod tests {
    use super::*;
    use shared::NO_NODE;

    fn report(sent: u64, seen: u64, fmin: f64, gmin: f64, cost: f64) -> Report {
        Report {
            query: 1,
            pair: 0,
            side: 0,
            state: WorkerState::Searching.code(),
            meet: if cost.is_finite() { 7 } else { NO_NODE },
            meet_closed: NO_NODE,
            pid: 0,
            sent,
            seen,
            fmin,
            gmin,
            cost,
            cost_closed: f64::INFINITY,
            reach: 0.0,
            expansions: 0,
        }
    }

    const INF: f64 = f64::INFINITY;

    /// Adds a well-formed report.
    fn add(frontiers: &mut Frontiers, side: Side, report: Report) -> Decision {
        let state = report.state().unwrap();
        frontiers.add(side, state, report).unwrap()
    }

    fn stop_at(cost: f64, node: u32) -> Decision {
        Decision::Stop(Connection { cost, node })
    }

    #[test]
    fn waits_for_both_sides() {
        let mut frontiers = Frontiers::new(MeetRule::Optimal, 10.0);
        let decision = add(&mut frontiers, Side::Forward, report(1, 0, 20.0, 5.0, 10.0));
        assert_eq!(decision, Decision::Continue);
    }

    #[test]
    fn a_side_that_closed_its_target_ends_the_query_alone() {
        let mut frontiers = Frontiers::new(MeetRule::Optimal, 10.0);
        let mut reached = report(3, 0, 12.0, 4.0, 12.0);
        reached.state = WorkerState::Reached.code();
        let decision = add(&mut frontiers, Side::Backward, reached);
        assert_eq!(decision, stop_at(12.0, 7));
    }

    #[test]
    fn stops_when_a_side_fmin_reaches_u() {
        let mut frontiers = Frontiers::new(MeetRule::Optimal, 10.0);
        add(&mut frontiers, Side::Forward, report(1, 0, 9.0, 1.0, INF));
        let decision = add(
            &mut frontiers,
            Side::Backward,
            report(1, 0, 12.0, 1.0, 12.0),
        );
        assert_eq!(decision, stop_at(12.0, 7));
    }

    /// fmin comes rounded to 2^-20; a connection that equals it to that grain is optimal.
    #[test]
    fn fmin_is_compared_within_its_rounding() {
        let mut frontiers = Frontiers::new(MeetRule::Optimal, 10.0);
        let u = 35.14213562373095;
        add(
            &mut frontiers,
            Side::Forward,
            report(1, 0, 35.142135620117, 1.0, u),
        );
        let decision = add(&mut frontiers, Side::Backward, report(1, 0, 3.0, 1.0, INF));
        assert_eq!(decision, stop_at(u, 7));
    }

    #[test]
    fn without_a_connection_only_exhaustion_stops() {
        let mut frontiers = Frontiers::new(MeetRule::Optimal, 10.0);
        add(&mut frontiers, Side::Forward, report(1, 0, 50.0, 50.0, INF));
        assert_eq!(
            add(
                &mut frontiers,
                Side::Backward,
                report(1, 1, 50.0, 50.0, INF)
            ),
            Decision::Continue
        );
        let mut exhausted = report(2, 1, INF, INF, INF);
        exhausted.state = WorkerState::Exhausted.code();
        assert_eq!(
            add(&mut frontiers, Side::Forward, exhausted),
            Decision::Stop(Connection::NONE)
        );
    }

    /// The g test uses only reports the other side had caught up with: fresh g values whose
    /// closed nodes are still in flight must not stop the query.
    #[test]
    fn g_test_pairs_reports_the_other_side_has_seen() {
        let mut frontiers = Frontiers::new(MeetRule::Optimal, 100.0);
        add(&mut frontiers, Side::Forward, report(1, 0, 1.0, 2.0, INF));
        add(&mut frontiers, Side::Backward, report(1, 0, 1.0, 2.0, INF));
        // Both sides are now deep (g 30 each, U 50), but neither has seen the other's
        // second batch: only the first reports (gmin 2 + 2) pair up.
        add(&mut frontiers, Side::Forward, report(2, 1, 1.0, 30.0, 50.0));
        let decision = add(
            &mut frontiers,
            Side::Backward,
            report(2, 1, 1.0, 30.0, 50.0),
        );
        assert_eq!(decision, Decision::Continue);
        // Once each side has processed the other's second batch, 30 + 30 >= 50.
        add(&mut frontiers, Side::Forward, report(2, 2, 1.0, 31.0, 50.0));
        let decision = add(
            &mut frontiers,
            Side::Backward,
            report(2, 2, 1.0, 31.0, 50.0),
        );
        assert_eq!(decision, stop_at(50.0, 7));
    }

    #[test]
    fn paper_rule_needs_the_distance_test_and_a_common_closed_node() {
        let mut frontiers = Frontiers::new(MeetRule::Paper, 10.0);
        let mut f = report(1, 0, 1.0, 0.0, 14.0);
        f.reach = 4.0;
        f.meet_closed = 3;
        f.cost_closed = 15.0;
        let mut b = report(1, 0, 1.0, 0.0, INF);
        b.reach = 5.0;
        add(&mut frontiers, Side::Forward, f);
        assert_eq!(add(&mut frontiers, Side::Backward, b), Decision::Continue);
        b.reach = 6.0;
        b.state = WorkerState::Reached.code();
        let decision = add(&mut frontiers, Side::Backward, b);
        // The paper merges at the common closed node, not at the cheaper open one.
        assert_eq!(decision, stop_at(15.0, 3));
    }

    #[test]
    fn a_report_older_than_the_last_breaks_the_protocol() {
        let mut frontiers = Frontiers::new(MeetRule::Optimal, 10.0);
        add(&mut frontiers, Side::Forward, report(3, 2, 1.0, 1.0, INF));
        // The same report again is harmless; one with fewer batches is not.
        add(&mut frontiers, Side::Forward, report(3, 2, 1.0, 1.0, INF));
        let older = report(2, 2, 1.0, 1.0, INF);
        let result = frontiers.add(Side::Forward, WorkerState::Searching, older);
        assert!(matches!(
            result,
            Err(ProtocolError::ReportOutOfOrder {
                sent: 2,
                last_sent: 3,
                ..
            })
        ));
    }
}
