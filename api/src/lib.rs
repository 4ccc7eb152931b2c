//! The planning service's wire, shared by the server (`twinstar serve --name NAME`), the Rust
//! client (`twinstar-client`) and, through the layout table, the Python client.
//!
//! A server named NAME offers, under the service names of [`names`]:
//! - `plan`, request-response: a [`PlanQuery`] answered by one response, a [`PlanAnswer`]
//!   header with a slice of [`Point`]s (the path's cells, then with smoothing the key points
//!   and the samples), so a path of any length fits one answer;
//! - `map`, publish-subscribe: [`MapPatch`] headers with the new cells as bytes, and
//!   `map_acks`, the server's [`PatchAck`] for each (applied, or refused and why);
//! - `status`, publish-subscribe with the latest sample kept: [`ServerStatus`], which says
//!   that the server is up and which map version it plans on;
//! - `wake`, an event a client notifies after each request, and per client an event
//!   ([`names::client_wake`]) the server notifies after each answer, so neither side polls.
//!
//! Every payload is `#[repr(C)]` plain data with a type name, read in place by the receiver;
//! codes travel as `u32` and are read through the enums here, which refuse unknown values.

mod codes;
pub mod layout;
mod payloads;
pub mod services;

pub use codes::*;
pub use payloads::*;
pub use services::{Ipc, names};
pub use transport::{IpcError, UnknownCode};
