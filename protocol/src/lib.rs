//! The query protocol of a forward/backward pair as state machines without I/O.
//!
//! - [`worker::Worker`]: one side of a pair. It is handed each command and each batch of the
//!   other side, and steps its search; what it sends goes through an [`worker::Outbox`].
//! - [`exchange::Exchange`]: the coordinator's side of one query on one pair. It is handed
//!   each report and half path of that query and says when to stop and what the answer is.
//! - [`stopping`]: the stopping rule the exchange applies to the reports.
//!
//! The worker and the coordinator processes are thin loops around these that own the
//! iceoryx2 ports; a test runs both sides in one thread with messages delayed, reordered and
//! split as a seeded scheduler picks (`tests/simulation.rs`).

mod error;
pub mod exchange;
pub mod stopping;
#[cfg(test)]
mod testing;
pub mod worker;

pub use error::ProtocolError;
