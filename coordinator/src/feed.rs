//! Where a serving planner takes its requests from and gives its answers to: a list known
//! from the start (a benchmark file) or a service whose clients ask as they go.

use iceoryx2::port::listener::Listener;
use planner::{PlanError, PlanOutcome, PlanRequest};
use shared::Ipc;

/// What a feed has for the planner.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Next {
    /// A request, with the ticket its answer goes back with.
    Request(usize, PlanRequest),
    /// Nothing yet: the planner may sleep until the feed's listener is notified.
    Empty,
    /// Take no more requests: finish the ones in flight and return (the feed has ended, or
    /// its map is about to change).
    Pause,
}

/// A source of requests and the sink of their answers.
pub trait Feed {
    fn next(&mut self) -> Next;

    /// The answer to the request of `ticket` (an error of that query alone).
    fn answer(&mut self, ticket: usize, answer: Result<PlanOutcome, PlanError>);

    /// Whether [`Feed::next`] would give something other than [`Next::Empty`]: a poll, for
    /// a planner that spins before it sleeps.
    fn ready(&self) -> bool;

    /// The event notified when a request arrives; `None` for a feed that never says
    /// [`Next::Empty`].
    fn listener(&self) -> Option<&Listener<Ipc>>;

    /// Whether a long search gives turns to the requests that wait ([`crate::turns`]): a
    /// service's clients each wait for their own answer; a list is answered for its
    /// throughput, one after another.
    fn takes_turns(&self) -> bool {
        false
    }
}

/// The requests of a list, each answered through `done` with its index.
pub struct ListFeed<'a> {
    requests: &'a [PlanRequest],
    next: usize,
    done: &'a mut dyn FnMut(usize, Result<PlanOutcome, PlanError>),
}

impl<'a> ListFeed<'a> {
    pub fn new(
        requests: &'a [PlanRequest],
        done: &'a mut dyn FnMut(usize, Result<PlanOutcome, PlanError>),
    ) -> Self {
        Self {
            requests,
            next: 0,
            done,
        }
    }
}

impl Feed for ListFeed<'_> {
    fn next(&mut self) -> Next {
        match self.requests.get(self.next) {
            Some(request) => {
                self.next += 1;
                Next::Request(self.next - 1, *request)
            }
            None => Next::Pause,
        }
    }

    fn answer(&mut self, ticket: usize, answer: Result<PlanOutcome, PlanError>) {
        (self.done)(ticket, answer);
    }

    fn ready(&self) -> bool {
        true
    }

    fn listener(&self) -> Option<&Listener<Ipc>> {
        None
    }
}
