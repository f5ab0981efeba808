//! How `basepos` reads a file from outside (a path, a robot, a URDF, a mesh, a list of bases):
//! only a regular file, and only up to a size limit, so that a FIFO cannot block a run (or a
//! batch) forever and `/dev/zero` or a huge file cannot grow the program to the memory limit.
//!
//! - The path is followed through links to what it names; that must be a regular file: a
//!   folder, a FIFO, a socket or a device is refused, named as what it is.
//! - A file larger than the reader's limit is refused before it is read, and a file that
//!   grows while it is read stops at the limit and is refused.

use std::fs;
use std::io::{self, Read};
use std::path::{Path, PathBuf};

/// Why an input file was not read; the path is the one the caller was given.
#[derive(Debug, thiserror::Error)]
pub enum InputError {
    /// It is not a regular file.
    #[error("{path}: is {what}, not a regular file")]
    NotAFile {
        /// The path as given.
        path: PathBuf,
        /// What it is.
        what: &'static str,
    },
    /// It holds more than the reader takes.
    #[error("{path}: {size} bytes is more than a {kind} may hold ({limit}; docs/limits.md)")]
    TooLarge {
        /// The path as given.
        path: PathBuf,
        /// Its size (at least), bytes.
        size: u64,
        /// The limit, bytes.
        limit: u64,
        /// What kind of file it was read as ("mesh file").
        kind: &'static str,
    },
    /// The system refused (no such file, no permission, ...).
    #[error("{path}: {cause}")]
    Io {
        /// The path as given.
        path: PathBuf,
        /// The system's error.
        cause: io::Error,
    },
}

/// What a file that is not a regular one is.
fn what_it_is(t: fs::FileType) -> &'static str {
    use std::os::unix::fs::FileTypeExt;
    if t.is_dir() {
        "a folder"
    } else if t.is_fifo() {
        "a FIFO (a named pipe)"
    } else if t.is_socket() {
        "a socket"
    } else if t.is_char_device() || t.is_block_device() {
        "a device"
    } else {
        "something else"
    }
}

/// Reads the whole file at `path`, a regular file of at most `limit` bytes, as a `kind`.
pub fn read_bounded(path: &Path, limit: u64, kind: &'static str) -> Result<Vec<u8>, InputError> {
    let io = |cause| InputError::Io {
        path: path.to_path_buf(),
        cause,
    };
    let meta = fs::metadata(path).map_err(io)?;
    if !meta.is_file() {
        return Err(InputError::NotAFile {
            path: path.to_path_buf(),
            what: what_it_is(meta.file_type()),
        });
    }
    let too_large = |size| InputError::TooLarge {
        path: path.to_path_buf(),
        size,
        limit,
        kind,
    };
    if meta.len() > limit {
        return Err(too_large(meta.len()));
    }
    let mut bytes = Vec::with_capacity(meta.len() as usize);
    fs::File::open(path)
        .and_then(|f| f.take(limit.saturating_add(1)).read_to_end(&mut bytes))
        .map_err(io)?;
    if bytes.len() as u64 > limit {
        return Err(too_large(bytes.len() as u64));
    }
    Ok(bytes)
}

/// [`read_bounded`] of UTF-8 text.
pub fn read_text_bounded(
    path: &Path,
    limit: u64,
    kind: &'static str,
) -> Result<String, InputError> {
    let bytes = read_bounded(path, limit, kind)?;
    String::from_utf8(bytes).map_err(|e| InputError::Io {
        path: path.to_path_buf(),
        cause: io::Error::new(io::ErrorKind::InvalidData, format!("not UTF-8 text ({e})")),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn only_a_regular_file_within_its_limit_is_read() {
        let d = std::env::temp_dir().join(format!("basepos-input-{}", std::process::id()));
        let _ = fs::remove_dir_all(&d);
        fs::create_dir_all(&d).unwrap();
        let f = d.join("path.csv");
        fs::write(&f, "x,y,z\n").unwrap();
        assert_eq!(read_bounded(&f, 6, "path file").unwrap(), b"x,y,z\n");
        let e = read_bounded(&f, 5, "path file").unwrap_err().to_string();
        assert!(
            e.ends_with("path.csv: 6 bytes is more than a path file may hold (5; docs/limits.md)"),
            "{e}"
        );
        let e = read_bounded(&d, 5, "path file").unwrap_err().to_string();
        assert!(e.ends_with("is a folder, not a regular file"), "{e}");
        let e = read_bounded(Path::new("/dev/zero"), 5, "robot file")
            .unwrap_err()
            .to_string();
        assert!(e.contains("/dev/zero: is a device"), "{e}");
        let e = read_bounded(&d.join("none"), 5, "x")
            .unwrap_err()
            .to_string();
        assert!(e.contains("No such file"), "{e}");
        let _ = fs::remove_dir_all(&d);
    }
}
