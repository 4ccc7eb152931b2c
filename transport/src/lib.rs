//! The layer under both wires (the process group's, `shared`, and the planning service's,
//! `twinstar-api`): the per-user iceoryx2 folder (`folder`), the one transport error
//! ([`IpcError`]), codes on the wire ([`code_enum!`]), whether a process lives and whether a
//! child's parent does (`process`, `parent`), polling before blocking (`spin`), and the one
//! way nodes and services are made (`service`).

mod codes;
mod error;
pub mod folder;
pub mod parent;
pub mod process;
pub mod service;
pub mod spin;

pub use codes::UnknownCode;
pub use error::{IpcError, ipc_err};
pub use service::{Access, Ipc, IpcNode};
