//! The group's request loop: it takes requests while a pair is free, tries each itself
//! within the inline budget, hands the rest to a pair (or keeps them, as the router says),
//! sleeps until there is news, and turns the pairs' reports and half paths into answers.

use super::pairs::PairSlot;
use super::query::{Pending, Routed};
use super::router::{self, Route, Took};
use super::{BUSY_SUPERVISION_PERIOD, GroupError, GroupPlanner, NEWS_SPIN, SUPERVISION_PERIOD};
use crate::feed::{Feed, Next};
use iceoryx2::port::listener::ListenerWaitError;
use iceoryx2_bb_posix::signal::SignalHandler;
use planner::{AnsweredBy, PlanError, PlanOutcome, PlanRequest, Planner};
use shared::{MeetRule, ipc_err};
use std::time::Instant;

impl GroupPlanner {
    /// Sleeps until a worker has news, `feed` (when given) has a request, a try is to be
    /// given up on or the supervision period ends, then checks on the workers and on Ctrl-C.
    pub(super) fn sleep(&mut self, feed: Option<&dyn Feed>) -> Result<(), GroupError> {
        // News found by polling leaves its wake-up pending: the next wait takes it at once.
        let busy = self
            .ports
            .spin_for_news(NEWS_SPIN, || feed.is_some_and(|feed| feed.ready()))?;
        if !busy {
            let give_up = self.next_give_up();
            let wait = give_up.map_or(SUPERVISION_PERIOD, |at| {
                at.saturating_duration_since(Instant::now())
                    .min(SUPERVISION_PERIOD)
            });
            match feed.and_then(|feed| feed.listener()) {
                Some(requests) => {
                    if !self.ports.wait_with(requests, wait)? {
                        return Err(GroupError::Interrupted);
                    }
                }
                None => match self.ports.wake.timed_wait(|_| {}, wait) {
                    // A signal cut the wait short: a termination request is seen just below.
                    Ok(_) | Err(ListenerWaitError::InterruptSignal) => {}
                    Err(e) => return Err(ipc_err("wait for the workers")(e).into()),
                },
            }
        }
        if SignalHandler::termination_requested() {
            return Err(GroupError::Interrupted);
        }
        if busy && self.supervised.elapsed() < BUSY_SUPERVISION_PERIOD {
            return Ok(());
        }
        self.supervised = Instant::now();
        self.supervise()
    }

    /// Serves the requests of `feed`, keeping every pair busy, until it pauses and nothing
    /// is left in flight.
    pub(super) fn answer_feed(&mut self, feed: &mut dyn Feed) -> Result<(), GroupError> {
        let mut paused = false;
        // A worker may have died since the last call; later deaths are seen in `sleep`.
        self.supervise()?;
        loop {
            self.check_startup()?;
            while let Some(pair) = self.free_pair() {
                let job = match self.retry.pop_front() {
                    Some(job) => job,
                    None if paused => break,
                    None => match feed.next() {
                        Next::Request(index, request) => match self.take_up(index, request) {
                            TakenUp::ToPair(pending) => pending,
                            TakenUp::Answered(answer) => {
                                feed.answer(index, answer);
                                continue;
                            }
                        },
                        Next::Empty => break,
                        Next::Pause => {
                            paused = true;
                            break;
                        }
                    },
                };
                self.dispatch(pair, job)?;
            }
            if paused && self.nothing_in_flight() {
                return Ok(());
            }
            // New requests matter only while a pair can take them.
            let waiting_on_feed = !paused && self.free_pair().is_some();
            self.sleep(waiting_on_feed.then_some(&*feed))?;
            self.take_reports()?;
            for pair in self.take_halves()? {
                let Some(active) = self.pairs[pair].take_active() else {
                    continue;
                };
                if active.abandoned {
                    continue; // answered by the coordinator
                }
                match self.finish(&active) {
                    Ok(outcome) => {
                        if let Some(routed) = active.routed {
                            let (request, asked) = (&active.request, active.asked);
                            self.record_pair(request, routed, asked, outcome.elapsed);
                        }
                        feed.answer(active.index, Ok(outcome))
                    }
                    Err(violation) => {
                        self.pairs[pair] = PairSlot::Busy(active);
                        self.replace_pair(pair, violation.into())?;
                    }
                }
            }
            self.give_up_late_tries(feed)?;
            self.replace_silent_pairs()?;
        }
    }

    /// Takes up `request`: the query for a pair, or its answer when it is refused or the
    /// coordinator answers it itself.
    fn take_up(&mut self, index: usize, request: PlanRequest) -> TakenUp {
        let asked = Instant::now();
        if let Err(e) = self.local.grid().check_query(request.start, request.goal) {
            return TakenUp::Answered(Err(e.into()));
        }
        let routed = if self.inline_applies(&request) {
            match self.answer_itself(request, asked) {
                OwnTry::Answered(answer) => return TakenUp::Answered(answer),
                OwnTry::ToPair(routed) => Some(routed),
            }
        } else {
            None
        };
        TakenUp::ToPair(Pending {
            index,
            request,
            attempts: 0,
            asked,
            routed,
        })
    }

    /// Whether the coordinator tries `request` itself first: not for the paper's rule (its
    /// answers are the rule's own) nor for a request that wants both sides' closed cells.
    fn inline_applies(&self, request: &PlanRequest) -> bool {
        self.options.inline > 0 && self.options.meet == MeetRule::Optimal && !request.explored
    }

    /// The coordinator's own answer to `request`, taken up at `asked`: when its search
    /// finds it within the inline budget, or when the router keeps the query here (the
    /// search then goes on where the try stopped, and its time, counted from `asked`, goes
    /// into the router's measure).
    fn answer_itself(&mut self, request: PlanRequest, asked: Instant) -> OwnTry {
        let answer = match self.local.plan_within(request, self.options.inline) {
            Ok(None) => {
                let engine = self.engine_for(&request);
                let distance = router::distance(request.start, request.goal);
                let choice = self.router.choose(engine, distance);
                if let Route::Pair(engine) = choice.route {
                    return OwnTry::ToPair(Routed {
                        engine,
                        give_up_at: choice.give_up_after.map(|after| asked + after),
                    });
                }
                let deadline = request.deadline(asked);
                self.local.resume_by(request, deadline).map(|outcome| {
                    let elapsed = asked.elapsed();
                    self.record_route(&request, Route::Coordinator, Took::Answered(elapsed));
                    PlanOutcome { elapsed, ..outcome }
                })
            }
            Ok(Some(outcome)) => Ok(outcome),
            Err(e) => Err(e),
        };
        OwnTry::Answered(answer.map(|outcome| PlanOutcome {
            answered_by: AnsweredBy::Coordinator,
            ..outcome
        }))
    }

    fn free_pair(&self) -> Option<usize> {
        (0..self.pairs.len()).find(|&k| self.pairs[k].is_free())
    }
}

/// What came of taking up a request.
enum TakenUp {
    /// A pair is to answer it.
    ToPair(Pending),
    /// It is answered (or refused).
    Answered(Result<PlanOutcome, PlanError>),
}

/// What came of the coordinator's own try at a query.
enum OwnTry {
    /// It answered (or refused) the query.
    Answered(Result<PlanOutcome, PlanError>),
    /// The router sends the query to a pair.
    ToPair(Routed),
}
