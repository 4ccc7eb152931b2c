//! The group's request loop: it takes requests while a pair is free, tries each itself
//! within the inline budget, hands the rest to a pair (or keeps them, as the router says),
//! sleeps until there is news, and turns the pairs' reports and half paths into answers.

use super::pairs::PairSlot;
use super::query::{Pending, Routed};
use super::router::{self, Route, Took};
use super::{
    BUSY_SUPERVISION_PERIOD, GroupError, GroupPlanner, NEWS_SPIN, SUPERVISION_PERIOD, interrupted,
};
use crate::feed::{Feed, Next};
use crate::turns::Ended;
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
        let give_up = self.next_give_up();
        let due = give_up.is_some_and(|at| at <= Instant::now());
        if !busy && !due {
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
            paused |= self.feed_pairs(feed, paused)?;
            paused |= self.take_while_busy(feed, paused);
            if paused && self.nothing_in_flight() {
                return Ok(());
            }
            // New requests matter only while a pair, or the coordinator, can take them.
            let taking = !paused && (self.free_pair().is_some() || self.can_hold(feed));
            if self.turns.is_empty() {
                self.sleep(taking.then_some(&*feed))?;
            } else {
                self.take_turn(feed, taking)?;
            }
            self.take_reports()?;
            for pair in self.take_halves()? {
                self.answer_pair(pair, feed)?;
            }
            self.give_up_late_tries(feed)?;
            self.replace_silent_pairs()?;
        }
    }

    /// Hands queries to every free pair: those to run again, the one held, then the feed's
    /// (each tried by the coordinator first). True when the feed paused.
    fn feed_pairs(&mut self, feed: &mut dyn Feed, paused: bool) -> Result<bool, GroupError> {
        while let Some(pair) = self.free_pair() {
            let job = match self.retry.pop_front().or_else(|| self.held.take()) {
                Some(job) => job,
                None if paused => break,
                None => match feed.next() {
                    Next::Request(index, request) => match self.take_up(index, request, feed) {
                        TakenUp::ToPair(pending) => pending,
                        TakenUp::Answered(answer) => {
                            feed.answer(index, answer);
                            continue;
                        }
                        TakenUp::SetAside => continue,
                    },
                    Next::Empty => break,
                    Next::Pause => return Ok(true),
                },
            };
            self.dispatch(pair, job)?;
        }
        Ok(false)
    }

    /// Whether the coordinator takes a request while every pair is busy, holding at most
    /// one for the next free pair: for a feed whose requests take turns, and for a list
    /// while every busy pair is only stopping a try given up on (a pair takes the stop only
    /// between its steps, and the coordinator need not idle meanwhile).
    fn can_hold(&self, feed: &dyn Feed) -> bool {
        let stopping = || (self.pairs.iter()).all(|p| p.active().is_none_or(|a| a.abandoned));
        (feed.takes_turns() || stopping()) && self.held.is_none() && self.retry.is_empty()
    }

    /// Takes one request while every pair is busy ([`Self::can_hold`]): the coordinator
    /// answers it, sets its search aside, or holds it for the next free pair, so that a
    /// long query on a pair does not hold up the short ones behind it. True when the feed
    /// paused.
    fn take_while_busy(&mut self, feed: &mut dyn Feed, paused: bool) -> bool {
        if paused || self.free_pair().is_some() || !self.can_hold(feed) {
            return false;
        }
        match feed.next() {
            Next::Request(index, request) => match self.take_up(index, request, feed) {
                TakenUp::ToPair(pending) => self.held = Some(pending),
                TakenUp::Answered(answer) => feed.answer(index, answer),
                TakenUp::SetAside => {}
            },
            Next::Empty => {}
            Next::Pause => return true,
        }
        false
    }

    /// The answer of `pair`, whose half paths are in, to its query (none for a query the
    /// coordinator answered itself); a pair whose halves do not make one is replaced.
    fn answer_pair(&mut self, pair: usize, feed: &mut dyn Feed) -> Result<(), GroupError> {
        let Some(active) = self.pairs[pair].take_active() else {
            return Ok(());
        };
        if active.abandoned {
            return Ok(()); // answered by the coordinator
        }
        match self.finish(&active) {
            Ok(outcome) => {
                if let Some(routed) = active.routed {
                    let (request, asked) = (&active.request, active.asked);
                    self.record_pair(request, routed, asked, outcome.elapsed);
                }
                feed.answer(active.index, Ok(outcome));
                Ok(())
            }
            Err(violation) => {
                self.pairs[pair] = PairSlot::Busy(active);
                self.replace_pair(pair, violation.into())
            }
        }
    }

    /// One turn of the coordinator's own searches set aside ([`crate::turns`]): the oldest
    /// goes on until a worker has news, or a request waits that a free pair could take
    /// (`taking`); the answer of one that ended goes to `feed`. The workers are looked
    /// after meanwhile.
    fn take_turn(&mut self, feed: &mut dyn Feed, taking: bool) -> Result<(), GroupError> {
        let ports = &self.ports;
        let others_wait = || interrupted() || ports.has_news() || (taking && feed.ready());
        let turn = self.turns.take(&mut self.local, others_wait);
        if let Some(Ended {
            ticket,
            request,
            taken,
            answer,
        }) = turn
        {
            if let Ok(outcome) = &answer {
                let (asked, spent) = (taken, outcome.elapsed);
                match ticket.after_try {
                    Some(routed) => self.record_pair(&request, routed, asked, spent),
                    None => self.record_route(&request, Route::Coordinator, Took::Answered(spent)),
                }
            }
            feed.answer(ticket.index, own(answer));
        }
        // After the answer: a search that ended as Ctrl-C came is not thrown away.
        if interrupted() {
            return Err(GroupError::Interrupted);
        }
        if self.supervised.elapsed() >= SUPERVISION_PERIOD {
            self.supervised = Instant::now();
            self.supervise()?;
        }
        Ok(())
    }

    /// Takes up `request`: the query for a pair, or its answer when it is refused or the
    /// coordinator answers it itself, or nothing yet when the coordinator's search is set
    /// aside to take turns with others (a feed that asks for it).
    fn take_up(&mut self, index: usize, request: PlanRequest, feed: &dyn Feed) -> TakenUp {
        let asked = Instant::now();
        if let Err(e) = self.local.grid().check_query(request.start, request.goal) {
            return TakenUp::Answered(Err(e.into()));
        }
        let routed = if self.inline_applies(&request) {
            match self.answer_itself(request, asked) {
                OwnTry::Answered(answer) => return TakenUp::Answered(answer),
                OwnTry::ToPair(routed) => Some(routed),
                OwnTry::Keep if feed.takes_turns() => {
                    let ticket = OwnSearch {
                        index,
                        after_try: None,
                    };
                    self.turns
                        .set_aside(&mut self.local, ticket, request, asked);
                    return TakenUp::SetAside;
                }
                OwnTry::Keep => return TakenUp::Answered(self.answer_alone(request, asked)),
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

    /// The coordinator's own try at `request`, taken up at `asked`: its answer when its
    /// search finds it within the inline budget; else the router's choice, a pair or the
    /// coordinator (whose search then goes on where the try stopped).
    fn answer_itself(&mut self, request: PlanRequest, asked: Instant) -> OwnTry {
        let answer = match self.local.plan_within(request, self.options.inline) {
            Ok(None) => {
                let engine = self.engine_for(&request);
                let distance = router::distance(request.start, request.goal);
                let choice = self.router.choose(engine, distance);
                return match choice.route {
                    Route::Pair(search) => OwnTry::ToPair(Routed {
                        search,
                        give_up_at: choice.give_up_after.map(|after| asked + after),
                    }),
                    Route::Coordinator => OwnTry::Keep,
                };
            }
            Ok(Some(outcome)) => Ok(outcome),
            Err(e) => Err(e),
        };
        OwnTry::Answered(own(answer))
    }

    /// The rest of the coordinator's search for `request` (taken up at `asked`), to its end
    /// or its deadline; its time, counted from `asked`, goes into the router's measure.
    fn answer_alone(
        &mut self,
        request: PlanRequest,
        asked: Instant,
    ) -> Result<PlanOutcome, PlanError> {
        let deadline = request.deadline(asked);
        own(self.local.resume_by(request, deadline).map(|outcome| {
            let elapsed = asked.elapsed();
            self.record_route(&request, Route::Coordinator, Took::Answered(elapsed));
            PlanOutcome { elapsed, ..outcome }
        }))
    }

    fn free_pair(&self) -> Option<usize> {
        (0..self.pairs.len()).find(|&k| self.pairs[k].is_free())
    }
}

/// The answer of the coordinator's own search.
pub(super) fn own(answer: Result<PlanOutcome, PlanError>) -> Result<PlanOutcome, PlanError> {
    answer.map(|outcome| PlanOutcome {
        answered_by: AnsweredBy::Coordinator,
        ..outcome
    })
}

/// A search of the coordinator's own taking turns: the request's index, and the pair's try
/// given up on before it, if any, whose route's measure takes the query's time (else the
/// coordinator's route does).
#[derive(Debug, Clone, Copy)]
pub(super) struct OwnSearch {
    pub index: usize,
    pub after_try: Option<Routed>,
}

/// What came of taking up a request.
enum TakenUp {
    /// A pair is to answer it.
    ToPair(Pending),
    /// It is answered (or refused).
    Answered(Result<PlanOutcome, PlanError>),
    /// The coordinator's search for it takes turns with other queries.
    SetAside,
}

/// What came of the coordinator's own try at a query.
enum OwnTry {
    /// It answered (or refused) the query.
    Answered(Result<PlanOutcome, PlanError>),
    /// The router sends the query to a pair.
    ToPair(Routed),
    /// The router keeps the query on the coordinator, whose search goes on.
    Keep,
}
