//! Opening a file the user named on the command line (an image, an archive), so that a
//! wrong path is reported as bad input: [`open_user_file`], [`read_user_file`].

use crate::{Error, Result};
use std::io::Read;
use std::path::Path;

/// Open `path` for reading; `what` names it in the message ("image", "archive"). A missing,
/// unreadable or directory path is an [`Error::Input`] (exit 2, see [`Error::user_file`]).
pub fn open_user_file(path: &Path, what: &str) -> Result<std::fs::File> {
    // Opening a directory succeeds on Linux and only its first read fails, inside whatever
    // decoder reads it: say so here instead of as a format error.
    if path.is_dir() {
        return Err(Error::user_file(
            path,
            what,
            std::io::ErrorKind::IsADirectory.into(),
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
