//! What every process of a group shares: the wire. The messages and their codes, the
//! iceoryx2 services with their quality of service, the one send primitive, the group's
//! identity and files, the children's roles and command lines.
//!
//! No search and no map formats live here: those are `search` and `maps`, which build
//! without iceoryx2.

pub mod child;
pub mod group;
pub mod messages;
pub mod port;
pub mod roles;
pub mod services;

pub use child::{Child, Orphaned, run_child};
pub use group::{GroupFiles, GroupId};
pub use messages::*;
pub use port::{Sender, drain};
pub use services::*;
pub use transport::{IpcError, UnknownCode, ipc_err};
