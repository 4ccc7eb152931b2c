//! Text files read with a bound on their size: a device or a pipe that never ends, or a file
//! far larger than any map, is refused with the limit it broke instead of exhausting memory.

use crate::error::{LoadError, ParseErrorKind};
use search::grid::{MAX_CELLS, MAX_SIDE};
use std::path::Path;

/// Longest `.map` file read: the largest map's cells, a line ending per row, and a header.
pub const MAP_FILE_LIMIT: u64 = MAX_CELLS + 2 * MAX_SIDE as u64 * 2 + 4096;
/// Longest `.scen` file read: about two million rows.
pub const SCEN_FILE_LIMIT: u64 = 256 << 20;
/// Longest map_server YAML file read (a handful of keys).
pub const YAML_FILE_LIMIT: u64 = 1 << 20;

/// Reads at most `limit` bytes of `path` (a device or pipe that never ends, too), as text.
pub fn read_text(path: &Path, what: &'static str, limit: u64) -> Result<String, LoadError> {
    use std::io::Read;
    let io = |source| LoadError::Io {
        path: path.to_path_buf(),
        source,
    };
    let mut bytes = Vec::new();
    open_file(path)
        .and_then(|file| file.take(limit + 1).read_to_end(&mut bytes))
        .map_err(io)?;
    if bytes.len() as u64 > limit {
        return Err(LoadError::TooLarge {
            path: path.to_path_buf(),
            what,
            limit,
        });
    }
    String::from_utf8(bytes).map_err(|e| {
        let before = &e.as_bytes()[..e.utf8_error().valid_up_to()];
        LoadError::Parse {
            path: path.to_path_buf(),
            line: before.iter().filter(|&&b| b == b'\n').count() + 1,
            kind: ParseErrorKind::NotText,
        }
    })
}

/// Opens `path` to read, refusing a FIFO or a socket: opening a FIFO waits, with no end and
/// deaf to Ctrl-C, until something writes to it, and neither holds a map. The open itself
/// does not wait (`O_NONBLOCK`, which does nothing to files and devices).
pub fn open_file(path: &Path) -> std::io::Result<std::fs::File> {
    use std::os::unix::fs::{FileTypeExt, OpenOptionsExt};
    let file = std::fs::OpenOptions::new()
        .read(true)
        .custom_flags(libc::O_NONBLOCK)
        .open(path)?;
    let kind = file.metadata()?.file_type();
    let refused = if kind.is_fifo() {
        "a FIFO (named pipe)"
    } else if kind.is_socket() {
        "a socket"
    } else {
        return Ok(file);
    };
    Err(std::io::Error::new(
        std::io::ErrorKind::InvalidInput,
        format!("it is {refused}, not a file"),
    ))
}
