//! Files of crashed groups. A coordinator killed outright cannot remove its iceoryx2 files;
//! the next coordinator on the host does, before it starts its own group. A group's files
//! carry its coordinator's pid (see [`GroupId`]), so they are removed only when no process
//! with that pid is alive.

use shared::GroupId;
use transport::process::process_alive;

/// Removes the files of every group whose coordinator is no longer running; returns how
/// many files went.
pub fn remove_dead_groups() -> usize {
    shared::group::remove_group_files(|name| {
        GroupId::coordinator_of_file(name).is_some_and(|pid| !process_alive(pid))
    })
}
