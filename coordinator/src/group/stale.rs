//! Files of crashed groups. A coordinator killed outright cannot remove its iceoryx2 files;
//! the next coordinator on the host does, before it starts its own group. A group's files
//! carry its coordinator's pid (see [`GroupId`]), so they are removed only when no process
//! with that pid is alive.

use shared::ipc::GroupId;
use std::path::{Path, PathBuf};

/// Removes the files of every group whose coordinator is no longer running; returns how
/// many files went. iceoryx2 keeps them in shared memory and in its root folder, with the
/// node and service folders.
pub fn remove_dead_groups() -> usize {
    sweep(Path::new("/dev/shm"), 1) + sweep(&shared::ipc::root_dir(), 3)
}

fn sweep(dir: &Path, depth: u32) -> usize {
    let mut removed = 0;
    let entries: Vec<PathBuf> = match std::fs::read_dir(dir) {
        Ok(entries) => entries.flatten().map(|e| e.path()).collect(),
        Err(_) => return 0,
    };
    for path in entries {
        let name = path.file_name().map(|n| n.to_string_lossy().into_owned());
        let dead = name
            .as_deref()
            .and_then(GroupId::coordinator_of_file)
            .is_some_and(|pid| !Path::new(&format!("/proc/{pid}")).exists());
        if dead {
            if std::fs::remove_file(&path).is_ok() {
                removed += 1;
            }
        } else if depth > 1 && path.is_dir() {
            let inside = sweep(&path, depth - 1);
            removed += inside;
            // A node's folder of a dead group is empty once its files are gone.
            if inside > 0 && std::fs::read_dir(&path).is_ok_and(|mut d| d.next().is_none()) {
                let _ = std::fs::remove_dir(&path);
            }
        }
    }
    removed
}
