//! Serving with the search in this process: one query at a time, and long ones taking
//! turns with those that wait when the feed asks for it ([`crate::turns`]).

use crate::feed::{Feed, Next};
use crate::group::{GroupError, interrupted};
use crate::serve::{IDLE_CHECK, Serve};
use crate::turns::Turns;
use iceoryx2::port::listener::ListenerWaitError;
use planner::{InProcessPlanner, PlanError, PlanOutcome, PlanRequest, Planner};
use shared::ipc_err;
use std::time::Instant;

/// Sleeps on the feed's listener when it is empty and nothing takes turns, and looks after
/// the planner ([`Planner::tend`]) at least every [`IDLE_CHECK`] then.
impl Serve for InProcessPlanner {
    fn serve(&mut self, feed: &mut dyn Feed) -> Result<(), PlanError> {
        let mut turns = Turns::default();
        let mut paused = false;
        loop {
            if interrupted() {
                return Err(PlanError::Interrupted);
            }
            if !paused {
                match feed.next() {
                    Next::Request(ticket, request) => {
                        take_up(self, feed, &mut turns, ticket, request)?
                    }
                    Next::Pause => paused = true,
                    Next::Empty if turns.is_empty() => {
                        idle(self, feed)?;
                        continue;
                    }
                    Next::Empty => {}
                }
            }
            if paused && turns.is_empty() {
                return Ok(());
            }
            let others_wait = || interrupted() || (!paused && feed.ready());
            if let Some(ended) = turns.take(self, others_wait) {
                give(feed, ended.ticket, ended.answer)?;
            }
        }
    }
}

/// Answers `request`, or, when the feed takes turns and it does not finish within its
/// first, sets it aside.
fn take_up(
    planner: &mut InProcessPlanner,
    feed: &mut dyn Feed,
    turns: &mut Turns<usize>,
    ticket: usize,
    request: PlanRequest,
) -> Result<(), PlanError> {
    if !feed.takes_turns() {
        return give(feed, ticket, planner.plan(request));
    }
    let ended = match turns.start(planner, ticket, request, Instant::now()) {
        // Alone, it goes on at once, without a round through the feed.
        None if turns.len() == 1 && !feed.ready() => {
            turns.take(planner, || interrupted() || feed.ready())
        }
        ended => ended,
    };
    match ended {
        Some(ended) => give(feed, ended.ticket, ended.answer),
        None => Ok(()),
    }
}

/// Waits for a request, at most [`IDLE_CHECK`], and looks after the planner.
fn idle(planner: &mut InProcessPlanner, feed: &dyn Feed) -> Result<(), PlanError> {
    if let Some(listener) = feed.listener() {
        match listener.timed_wait(|_| {}, IDLE_CHECK) {
            // A signal cut the wait short: seen at the next turn.
            Ok(_) | Err(ListenerWaitError::InterruptSignal) => {}
            Err(e) => {
                let error = GroupError::from(ipc_err("wait for requests")(e));
                return Err(error.into());
            }
        }
    }
    planner.tend()
}

/// Gives `answer` to the feed; an error that ends the planner is returned instead.
fn give(
    feed: &mut dyn Feed,
    ticket: usize,
    answer: Result<PlanOutcome, PlanError>,
) -> Result<(), PlanError> {
    match answer {
        Err(e) if e.ends_planner() => Err(e),
        answer => {
            feed.answer(ticket, answer);
            Ok(())
        }
    }
}
