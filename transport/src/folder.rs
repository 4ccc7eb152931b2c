//! iceoryx2's folder for node and service files, one per user (`/tmp/iceoryx2-<uid>/`): the
//! shared default would belong to whichever user ran first and lock every other user out, and
//! whoever can write there can replace a server's sockets and service files. Every file in it
//! and every shared-memory segment is created readable and writable by its owner only.

use std::path::{Path, PathBuf};

/// The folder of the user this process acts as.
pub fn root_dir() -> PathBuf {
    PathBuf::from(format!("/tmp/iceoryx2-{}/", euid()))
}

/// The user this process acts as.
pub fn euid() -> u32 {
    // SAFETY: geteuid has no preconditions and cannot fail.
    unsafe { libc::geteuid() }
}

/// Why a folder cannot hold this user's iceoryx2 files.
#[derive(Debug, thiserror::Error)]
pub enum FolderError {
    #[error("cannot create or inspect {}", folder.display())]
    Io {
        folder: PathBuf,
        #[source]
        source: std::io::Error,
    },
    #[error(
        "iceoryx2's folder {} is unsafe: {problem}; remove it (`rm -r {}`) and start again, \
         twinstar then creates it for this user alone", folder.display(), folder.display()
    )]
    Unsafe { folder: PathBuf, problem: String },
}

/// Makes sure `dir` is this user's alone and usable: creates it owner-only when it is
/// missing, refuses one that another user owns or that others may write to (what they may
/// have put there cannot be trusted), and makes one of this user's mode 700.
pub fn ensure_private_dir(dir: &Path) -> Result<(), FolderError> {
    use std::os::unix::fs::{DirBuilderExt, MetadataExt, PermissionsExt};
    let io = |source| FolderError::Io {
        folder: dir.to_path_buf(),
        source,
    };
    match std::fs::DirBuilder::new().mode(0o700).create(dir) {
        Ok(()) => return Ok(()),
        Err(e) if e.kind() == std::io::ErrorKind::AlreadyExists => {}
        Err(e) => return Err(io(e)),
    }
    let meta = std::fs::symlink_metadata(dir).map_err(io)?;
    let uid = euid();
    let problem = if !meta.is_dir() {
        Some("it is not a folder".to_string())
    } else if meta.uid() != uid {
        Some(format!("it belongs to user {}, not to {uid}", meta.uid()))
    } else if meta.mode() & 0o022 != 0 {
        Some(format!(
            "others may write to it (mode {:o})",
            meta.mode() & 0o777
        ))
    } else {
        None
    };
    if let Some(problem) = problem {
        return Err(FolderError::Unsafe {
            folder: dir.to_path_buf(),
            problem,
        });
    }
    // Others' right to look in is taken away, and the owner's to read, write and enter it
    // given back (a folder of mode 500 made iceoryx2 fail with an "InternalError").
    if meta.mode() & 0o777 != 0o700 {
        std::fs::set_permissions(dir, std::fs::Permissions::from_mode(0o700)).map_err(io)?;
    }
    Ok(())
}

/// Takes group and other permissions off the shared-memory files whose names start with
/// `prefix`. iceoryx2 creates every segment owner-only except its node-counter segment
/// (`global_mgmt`), which it makes world-writable.
pub fn make_private(prefix: &str) -> std::io::Result<()> {
    for entry in std::fs::read_dir("/dev/shm")?.flatten() {
        if entry.file_name().to_string_lossy().starts_with(prefix) {
            make_file_private(&entry.path())?;
        }
    }
    Ok(())
}

/// Takes group and other permissions off the file at `path`. One that is gone by then (its
/// process left, or iceoryx2's cleanup took it while the folder was being walked) needs
/// nothing: other participants come and go under the same prefix.
fn make_file_private(path: &Path) -> std::io::Result<()> {
    use std::os::unix::fs::PermissionsExt;
    let gone = |e: std::io::Error| {
        if e.kind() == std::io::ErrorKind::NotFound {
            Ok(())
        } else {
            Err(e)
        }
    };
    let mode = match std::fs::metadata(path) {
        Ok(meta) => meta.permissions().mode(),
        Err(e) => return gone(e),
    };
    if mode & 0o077 == 0 {
        return Ok(());
    }
    std::fs::set_permissions(path, std::fs::Permissions::from_mode(mode & 0o700)).or_else(gone)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A file that vanishes while the folder is walked is no failure; one that is there
    /// loses its group and other permissions.
    #[test]
    fn a_file_gone_before_it_is_made_private_is_skipped() {
        use std::os::unix::fs::PermissionsExt;
        let dir = tempfile_dir("private");
        let file = dir.join("segment");
        std::fs::write(&file, b"").unwrap();
        std::fs::set_permissions(&file, std::fs::Permissions::from_mode(0o666)).unwrap();
        make_file_private(&file).unwrap();
        let mode = std::fs::metadata(&file).unwrap().permissions().mode();
        assert_eq!(mode & 0o777, 0o600);
        std::fs::remove_file(&file).unwrap();
        make_file_private(&file).unwrap();
        std::fs::remove_dir_all(&dir).unwrap();
    }

    fn tempfile_dir(tag: &str) -> PathBuf {
        let dir = std::env::temp_dir().join(format!("twinstar-{tag}-test-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(&dir).unwrap();
        dir
    }

    #[test]
    fn a_root_folder_others_can_write_to_is_refused() {
        use std::os::unix::fs::PermissionsExt;
        let dir = std::env::temp_dir().join(format!("twinstar-root-test-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        ensure_private_dir(&dir).unwrap();
        let mode = std::fs::metadata(&dir).unwrap().permissions().mode();
        assert_eq!(mode & 0o777, 0o700);
        // Others may look in: that is taken away.
        std::fs::set_permissions(&dir, std::fs::Permissions::from_mode(0o755)).unwrap();
        ensure_private_dir(&dir).unwrap();
        let mode = std::fs::metadata(&dir).unwrap().permissions().mode();
        assert_eq!(mode & 0o777, 0o700);
        // One its owner may not write to or enter is made usable again.
        for unusable in [0o500, 0o600, 0o000] {
            std::fs::set_permissions(&dir, std::fs::Permissions::from_mode(unusable)).unwrap();
            ensure_private_dir(&dir).unwrap();
            let mode = std::fs::metadata(&dir).unwrap().permissions().mode();
            assert_eq!(mode & 0o777, 0o700, "from {unusable:o}");
        }
        std::fs::set_permissions(&dir, std::fs::Permissions::from_mode(0o777)).unwrap();
        let error = ensure_private_dir(&dir).unwrap_err().to_string();
        assert!(
            error.contains("others may write") && error.contains("remove it"),
            "{error}"
        );
        // SAFETY: chown takes a path we own and plain ids; as root this makes the folder
        // another user's (elsewhere the call fails and the check is skipped).
        let path = std::ffi::CString::new(dir.to_string_lossy().as_bytes()).unwrap();
        std::fs::set_permissions(&dir, std::fs::Permissions::from_mode(0o700)).unwrap();
        if unsafe { libc::chown(path.as_ptr(), 65534, 65534) } == 0 {
            let error = ensure_private_dir(&dir).unwrap_err().to_string();
            assert!(error.contains("belongs to user 65534"), "{error}");
        }
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
