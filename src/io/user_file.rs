//! Opening a file the user named on the command line (a case file, an image, an archive),
//! so that a wrong path is reported as bad input: [`open_user_file`], [`read_user_file`],
//! [`read_user_file_limited`] (with a size limit, for case files).
//!
//! Only regular files are opened (after following symlinks): a FIFO would block the read
//! forever and a device such as `/dev/zero` never ends, so both are refused before opening.

use crate::{Error, Result};
use std::io::Read;
use std::path::Path;

/// Open `path` for reading; `what` names it in the message ("image", "archive"). A missing,
/// unreadable or directory path, or one that is not a regular file, is an [`Error::Input`]
/// (exit 2, see [`Error::user_file`]).
pub fn open_user_file(path: &Path, what: &str) -> Result<std::fs::File> {
    // Opening a directory succeeds on Linux and only its first read fails, inside whatever
    // decoder reads it: say so here instead of as a format error.
    let meta = std::fs::metadata(path).map_err(|e| Error::user_file(path, what, e))?;
    if meta.is_dir() {
        return Err(Error::user_file(
            path,
            what,
            std::io::ErrorKind::IsADirectory.into(),
        ));
    }
    if !meta.is_file() {
        return Err(Error::input(
            path,
            format!(
                "cannot read the {what}: it is not a regular file (a FIFO, device or socket, \
                 perhaps behind a symlink); give the file itself"
            ),
        ));
    }
    std::fs::File::open(path).map_err(|e| Error::user_file(path, what, e))
}

/// The whole content of `path`, opened as [`open_user_file`] does.
pub fn read_user_file(path: &Path, what: &str) -> Result<Vec<u8>> {
    let mut bytes = Vec::new();
    open_user_file(path, what)?
        .read_to_end(&mut bytes)
        .map_err(|e| Error::user_file(path, what, e))?;
    Ok(bytes)
}

/// The content of `path` (opened as [`open_user_file`] does), refused when it holds more
/// than `max_bytes`: the read stops there, so a file that grows while read cannot exhaust
/// the memory either.
pub fn read_user_file_limited(path: &Path, what: &str, max_bytes: u64) -> Result<Vec<u8>> {
    let mut bytes = Vec::new();
    open_user_file(path, what)?
        .take(max_bytes + 1)
        .read_to_end(&mut bytes)
        .map_err(|e| Error::user_file(path, what, e))?;
    if bytes.len() as u64 > max_bytes {
        return Err(Error::input(
            path,
            format!(
                "the {what} is larger than {} KiB: check the path (a {what} is a short text file)",
                max_bytes / 1024
            ),
        ));
    }
    Ok(bytes)
}
