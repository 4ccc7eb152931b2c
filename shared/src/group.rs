//! A process group's identity and its files. All files of a group carry the group's
//! prefix, so two groups on one host never see each other's services and a group's
//! leftovers (after a crash) can be told apart.

use crate::services::{Ipc, IpcNode};
use iceoryx2::prelude::*;
use transport::IpcError;
pub use transport::folder::root_dir;

/// A process group's identity: lowercase letters and digits, short enough for file names.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct GroupId(String);

impl GroupId {
    /// A fresh id, unique on this host: the coordinator's pid and a random part.
    pub fn fresh() -> Self {
        Self(format!(
            "{:x}x{:08x}",
            std::process::id(),
            rand::random::<u32>()
        ))
    }

    /// Parses an id given on a command line.
    pub fn parse(text: &str) -> Result<Self, String> {
        let valid = !text.is_empty()
            && text.len() <= 32
            && text
                .bytes()
                .all(|b| b.is_ascii_lowercase() || b.is_ascii_digit());
        if valid {
            Ok(Self(text.to_string()))
        } else {
            Err(format!(
                "`{text}` is not a group id (1-32 lowercase letters and digits)"
            ))
        }
    }

    pub fn as_str(&self) -> &str {
        &self.0
    }

    /// The coordinator pid of a group, from the name of one of its files (`None` when the
    /// name is not a group file).
    pub fn coordinator_of_file(name: &str) -> Option<u32> {
        let rest = name.strip_prefix("iox2_ts")?;
        let (pid, _) = rest.split_once('x')?;
        u32::from_str_radix(pid, 16).ok()
    }

    /// Removes the group's files when its coordinator, the child's `parent`, is gone (it
    /// was killed and could not); called by each child as it leaves, after its own node is
    /// gone. A sibling still leaving keeps what it has mapped.
    pub fn remove_files_if_abandoned(&self, parent: u32) {
        if transport::parent::parent_alive(parent) {
            return;
        }
        let prefix = self.file_prefix();
        let removed = remove_group_files(|name| name.starts_with(&prefix));
        if removed > 0 {
            tracing::debug!(
                removed,
                "removed the files of the group its coordinator left"
            );
        }
    }

    /// The prefix of every file the group's iceoryx2 resources use.
    pub fn file_prefix(&self) -> String {
        format!("iox2_ts{}_", self.0)
    }

    /// iceoryx2 configuration for this group: the defaults with the group's prefix.
    pub fn config(&self) -> Result<Config, IpcError> {
        transport::service::config(&self.file_prefix())
    }

    /// A node of this group (one per process), in a root folder checked to be private. It
    /// lets iceoryx2 catch Ctrl-C and SIGTERM: every process of a group ends on them.
    pub fn node(&self, name: &str) -> Result<IpcNode, IpcError> {
        let signals = SignalHandlingMode::HandleTerminationRequests;
        transport::service::node(&self.file_prefix(), name, signals)
    }
}

impl std::fmt::Display for GroupId {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.0)
    }
}

/// Removes every iceoryx2 file whose name `doomed` accepts, in shared memory and in the root
/// folder with its node and service folders (and node folders left empty by it); returns
/// how many files went.
pub fn remove_group_files(doomed: impl Fn(&str) -> bool) -> usize {
    sweep(std::path::Path::new("/dev/shm"), 1, &doomed) + sweep(&root_dir(), 3, &doomed)
}

fn sweep(dir: &std::path::Path, depth: u32, doomed: &dyn Fn(&str) -> bool) -> usize {
    let Ok(entries) = std::fs::read_dir(dir) else {
        return 0;
    };
    let mut removed = 0;
    for path in entries.flatten().map(|e| e.path()) {
        let name = path.file_name().map(|n| n.to_string_lossy().into_owned());
        if name.as_deref().is_some_and(doomed) {
            removed += usize::from(std::fs::remove_file(&path).is_ok());
        } else if depth > 1 && path.is_dir() {
            let inside = sweep(&path, depth - 1, doomed);
            removed += inside;
            // A node's folder is empty once its files are gone.
            if inside > 0 && std::fs::read_dir(&path).is_ok_and(|mut d| d.next().is_none()) {
                let _ = std::fs::remove_dir(&path);
            }
        }
    }
    removed
}

/// Removes the group's last files when dropped: iceoryx2 keeps one small persistent segment
/// per prefix (a node counter), which would otherwise outlive every group, and a worker
/// killed in the middle of its start can leave node files iceoryx2 does not recognise as a
/// dead node. Must be dropped after every process of the group has left; the coordinator
/// holds it as its last field.
#[derive(Debug)]
pub struct GroupFiles {
    config: Config,
    prefix: String,
}

impl GroupFiles {
    pub fn new(group: &GroupId) -> Result<Self, IpcError> {
        Ok(Self {
            config: group.config()?,
            prefix: group.file_prefix(),
        })
    }
}

impl Drop for GroupFiles {
    fn drop(&mut self) {
        // SAFETY: the owner guarantees that no process of the group is left (the function's
        // precondition: nothing else uses this prefix, and the prefix is the group's own).
        if let Err(e) =
            unsafe { iceoryx2::testing::remove_global_mgmt_segment::<Ipc>(&self.config) }
        {
            tracing::warn!(?e, "could not remove the group's management segment");
        }
        // Whatever a worker killed half-way through its start left (its node was never
        // complete enough for iceoryx2's dead-node cleanup to find).
        let left = remove_group_files(|name| name.starts_with(&self.prefix));
        if left > 0 {
            tracing::debug!(left, "removed files the group's dead workers left");
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn group_files_name_their_coordinator() {
        let group = GroupId::fresh();
        let file = format!("{}abc.data", group.file_prefix());
        assert_eq!(
            GroupId::coordinator_of_file(&file),
            Some(std::process::id())
        );
        assert_eq!(GroupId::coordinator_of_file("iox2_other"), None);
        assert_eq!(GroupId::coordinator_of_file("iox2_tszzzx1_a"), None);
    }
}
