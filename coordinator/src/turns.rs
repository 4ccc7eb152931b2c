//! Queries whose searches take turns in this process ([`planner::turns`]): a server's one
//! thread gives a long search a turn at a time while other queries wait, so that a short
//! query behind a long one waits for a turn, not for the whole search.

use planner::turns::Parked;
use planner::{EXPANSIONS_PER_CLOCK_LOOK, InProcessPlanner, PlanError, PlanOutcome, PlanRequest};
use std::collections::VecDeque;
use std::time::Instant;

/// Expansions a search goes on for between two looks at whether another query waits (and
/// at its deadline).
pub const TURN: u64 = EXPANSIONS_PER_CLOCK_LOOK;

/// Searches set aside at once at most: each keeps a search's state (up to 40 bytes a cell
/// of the map). A query that finds them all taken is started again when one ends.
pub const MAX_PARKED: usize = 8;

/// The queries taking turns, oldest first, each with the ticket `T` its answer goes back
/// with.
#[derive(Debug)]
pub struct Turns<T> {
    parked: VecDeque<(T, Parked)>,
    /// Requests whose first turn found [`MAX_PARKED`] searches set aside: started again.
    again: VecDeque<(T, PlanRequest, Instant)>,
}

impl<T> Default for Turns<T> {
    fn default() -> Self {
        Self {
            parked: VecDeque::new(),
            again: VecDeque::new(),
        }
    }
}

/// A query that ended its turns: the query of `ticket`, taken up at `taken`, and its answer
/// (or its failure).
#[derive(Debug)]
pub struct Ended<T> {
    pub ticket: T,
    pub request: PlanRequest,
    pub taken: Instant,
    pub answer: Result<PlanOutcome, PlanError>,
}

impl<T> Turns<T> {
    pub fn is_empty(&self) -> bool {
        self.parked.is_empty() && self.again.is_empty()
    }

    /// Queries taking turns.
    pub fn len(&self) -> usize {
        self.parked.len() + self.again.len()
    }

    /// Sets aside the search for `request` (of `ticket`, taken up at `taken`) that `planner`
    /// just gave up on within its first turn.
    pub fn set_aside(
        &mut self,
        planner: &mut InProcessPlanner,
        ticket: T,
        request: PlanRequest,
        taken: Instant,
    ) {
        if self.parked.len() < MAX_PARKED {
            self.parked
                .push_back((ticket, planner.park(request, taken)));
        } else {
            self.again.push_back((ticket, request, taken));
        }
    }

    /// The oldest query's turn: its search goes on until it ends (the query is returned)
    /// or `others_wait` says another query waits (looked at every [`TURN`] expansions).
    pub fn take(
        &mut self,
        planner: &mut InProcessPlanner,
        mut others_wait: impl FnMut() -> bool,
    ) -> Option<Ended<T>> {
        let Some((ticket, mut parked)) = self.parked.pop_front() else {
            return self.start_again(planner);
        };
        loop {
            let answer = match planner.take_turn(&mut parked, TURN) {
                Ok(None) if !self.is_empty() || others_wait() => {
                    self.parked.push_back((ticket, parked));
                    return None;
                }
                Ok(None) => continue,
                Ok(Some(outcome)) => Ok(outcome),
                Err(e) => Err(e),
            };
            let (request, taken) = (parked.request, parked.taken);
            planner.unpark(parked);
            return Some(Ended {
                ticket,
                request,
                taken,
                answer,
            });
        }
    }

    /// Starts the oldest request that found no room, as its first turn.
    fn start_again(&mut self, planner: &mut InProcessPlanner) -> Option<Ended<T>> {
        let (ticket, request, taken) = self.again.pop_front()?;
        self.start(planner, ticket, request, taken)
    }

    /// The first turn of `request` (of `ticket`, taken up at `taken`): it ends (and is
    /// returned), or it is set aside.
    pub fn start(
        &mut self,
        planner: &mut InProcessPlanner,
        ticket: T,
        request: PlanRequest,
        taken: Instant,
    ) -> Option<Ended<T>> {
        let answer = match planner.plan_within(request, TURN) {
            Ok(None) => {
                self.set_aside(planner, ticket, request, taken);
                return None;
            }
            Ok(Some(outcome)) => Ok(PlanOutcome {
                elapsed: taken.elapsed(),
                ..outcome
            }),
            Err(e) => Err(e),
        };
        Some(Ended {
            ticket,
            request,
            taken,
            answer,
        })
    }
}
