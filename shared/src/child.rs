//! What every child process of a group (a worker, the tracker) does around its work: it lets
//! iceoryx2 catch Ctrl-C and SIGTERM, leaves when its coordinator does, and the last child to
//! leave a group whose coordinator was killed takes the group's files with it.

use crate::GroupId;
use iceoryx2_bb_posix::signal::SignalHandler;
use transport::parent::{die_with_parent, parent_alive};

/// The coordinator a child belongs to is gone.
#[derive(Debug, Clone, Copy, PartialEq, Eq, thiserror::Error)]
#[error("the coordinator (pid {0}) is gone")]
pub struct Orphaned(pub u32);

/// A child of the coordinator `parent`.
#[derive(Debug, Clone, Copy)]
pub struct Child {
    parent: u32,
}

impl Child {
    /// Whether the child should go on: its coordinator lives (`Err` when it is gone) and no
    /// termination signal has come (`Ok(false)`).
    pub fn wanted(&self) -> Result<bool, Orphaned> {
        if !parent_alive(self.parent) {
            return Err(Orphaned(self.parent));
        }
        Ok(!SignalHandler::termination_requested())
    }
}

/// Runs `work` as a child of the coordinator `parent` of `group`, and removes the group's
/// files as it leaves if that coordinator is gone.
pub fn run_child<E: From<Orphaned>>(
    group: &GroupId,
    parent: u32,
    work: impl FnOnce(Child) -> Result<(), E>,
) -> Result<(), E> {
    // iceoryx2's SIGINT/SIGTERM handlers first, then SIGTERM when the parent dies, then the
    // check that it has not died already (the race prctl leaves open).
    let _ = SignalHandler::termination_requested();
    let result = match die_with_parent(parent) {
        true => work(Child { parent }),
        false => Err(Orphaned(parent).into()),
    };
    group.remove_files_if_abandoned(parent);
    result
}
