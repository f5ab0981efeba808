//! How `basepos` writes a file the user names (a joint track, a map, a report): atomically and
//! without surprises.
//!
//! - The bytes go to a temporary file beside the target, are synced, and replace the target by
//!   a rename: an interrupted write leaves the old file or nothing, never half a file.
//! - A symbolic link is followed to its target, which is written; the link stays. A file the
//!   tool owns (the map cache) is written with [`Links::Replace`]: a link at its place is
//!   replaced by the file, never followed.
//! - A directory, a device, a pipe or a socket is refused, and so is an existing file without
//!   write permission (even for root, who could otherwise replace it).
//! - An existing file keeps its mode; a new one gets the process's default.
//! - Errors name the path as the user typed it, never the temporary file.
//! - Missing folders are not created: a target in a folder that does not exist is refused
//!   with the folder named (a caller that makes its own folder, as the map cache and
//!   `cover --out-dir` do, creates it first).
//! - A temporary file in progress is registered, so that an interrupted program can remove it
//!   ([`remove_pending`], called on Ctrl-C); one left by a process that died (killed) is removed
//!   by the next write of the same target.
#![forbid(unsafe_code)]

pub mod lock;

pub mod escape;
pub mod input;

use std::fs::{self, OpenOptions};
use std::io::{self, Write};
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Mutex, MutexGuard};

/// Temporary files being written now, for [`remove_pending`].
static PENDING: Mutex<Vec<PathBuf>> = Mutex::new(Vec::new());

/// Set by [`remove_pending`]: the program is ending, and no new temporary may be made.
static CLOSING: AtomicBool = AtomicBool::new(false);

/// The pending list, even if a thread panicked while holding it.
fn pending() -> MutexGuard<'static, Vec<PathBuf>> {
    PENDING.lock().unwrap_or_else(|e| e.into_inner())
}

/// Creates the temporary file `path` (it must not exist) and registers it, in one step under
/// the pending list's lock: an interrupt either removes it or finds it not yet made, and once
/// the program is ending, none is made.
fn create_registered(path: &Path) -> io::Result<fs::File> {
    let mut p = pending();
    if CLOSING.load(Ordering::SeqCst) {
        return Err(io::Error::new(io::ErrorKind::Interrupted, "interrupted"));
    }
    let file = OpenOptions::new().write(true).create_new(true).open(path)?;
    p.push(path.to_path_buf());
    Ok(file)
}

/// Forgets `path` (written or removed).
fn unregister(path: &Path) {
    pending().retain(|q| q != path);
}

/// Removes every temporary file being written, for a program that is being interrupted:
/// what it leaves is then the old files or nothing. A set of files being put in place
/// ([`write_set`]) is finished first.
pub fn remove_pending() {
    let mut p = pending();
    CLOSING.store(true, Ordering::SeqCst);
    for path in p.drain(..) {
        let _ = fs::remove_file(path);
    }
}

/// Whether process `pid` is alive (on Linux, by `/proc`; elsewhere always assumed so).
pub(crate) fn process_alive(pid: u32) -> bool {
    if cfg!(target_os = "linux") {
        Path::new(&format!("/proc/{pid}")).exists()
    } else {
        true
    }
}

/// Removes the temporaries `.NAME.PID.tmp` of `target` left by processes that died.
fn remove_stale_temporaries(target: &Path, name: &str) {
    let Some(dir) = target.parent() else { return };
    let dir = if dir.as_os_str().is_empty() {
        Path::new(".")
    } else {
        dir
    };
    let Ok(entries) = fs::read_dir(dir) else {
        return;
    };
    let prefix = format!(".{name}.");
    for e in entries.flatten() {
        let file = e.file_name();
        let Some(pid) = file
            .to_str()
            .and_then(|f| f.strip_prefix(&prefix))
            .and_then(|f| f.strip_suffix(".tmp"))
            .and_then(|p| p.parse::<u32>().ok())
        else {
            continue;
        };
        if pid != std::process::id() && !process_alive(pid) {
            let _ = fs::remove_file(e.path());
        }
    }
}

/// Why a file could not be written; the path is the one the caller was given.
#[derive(Debug, thiserror::Error)]
pub enum OutFileError {
    /// The target is something other than a regular file.
    #[error("{path}: {what}; not replaced")]
    NotAFile {
        /// The path as given.
        path: PathBuf,
        /// What it is instead.
        what: &'static str,
    },
    /// The target exists and has no write permission.
    #[error("{path}: is read-only; not replaced")]
    ReadOnly {
        /// The path as given.
        path: PathBuf,
    },
    /// The target's folder does not exist.
    #[error("{path}: the folder {folder} does not exist; create it first")]
    NoFolder {
        /// The path as given.
        path: PathBuf,
        /// The missing folder.
        folder: PathBuf,
    },
    /// The link chain does not end (a loop, or more than 40 links).
    #[error("{path}: too many levels of symbolic links")]
    LinkLoop {
        /// The path as given.
        path: PathBuf,
    },
    /// The system refused (no such folder, no permission, disk full, ...); the message names
    /// the system's reason after the path.
    #[error("{path}: {cause}")]
    Io {
        /// The path as given.
        path: PathBuf,
        /// The system's error.
        cause: io::Error,
    },
}

/// Follows `path` through symbolic links to the file that a write should replace.
fn final_target(path: &Path) -> Result<PathBuf, OutFileError> {
    let mut target = path.to_path_buf();
    for _ in 0..40 {
        match fs::symlink_metadata(&target) {
            Ok(m) if m.file_type().is_symlink() => {
                let link = fs::read_link(&target).map_err(|cause| OutFileError::Io {
                    path: path.to_path_buf(),
                    cause,
                })?;
                target = match target.parent() {
                    Some(dir) if link.is_relative() => dir.join(link),
                    _ => link,
                };
            }
            _ => return Ok(target),
        }
    }
    Err(OutFileError::LinkLoop {
        path: path.to_path_buf(),
    })
}

/// What a write does with a symbolic link at the target's place.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Links {
    /// Follow it and write its target (a path the user typed).
    Follow,
    /// Replace the link itself (a file the tool owns, such as the map cache).
    Replace,
}

/// Checks that `path` may be written, and returns the file to replace and its mode to keep,
/// if it exists.
fn writable_target(
    path: &Path,
    links: Links,
) -> Result<(PathBuf, Option<fs::Permissions>), OutFileError> {
    let target = match links {
        Links::Follow => final_target(path)?,
        Links::Replace => path.to_path_buf(),
    };
    let meta = match links {
        Links::Follow => fs::metadata(&target),
        Links::Replace => fs::symlink_metadata(&target),
    };
    match meta {
        Ok(m) if m.file_type().is_symlink() => Ok((target, None)),
        Err(e) if e.kind() == io::ErrorKind::NotFound => Ok((target, None)),
        Err(cause) => Err(OutFileError::Io {
            path: path.to_path_buf(),
            cause,
        }),
        Ok(m) => {
            let not = |what| OutFileError::NotAFile {
                path: path.to_path_buf(),
                what,
            };
            if m.is_dir() {
                return Err(not("is a directory"));
            }
            if !m.is_file() {
                return Err(not("is not a regular file (a device, pipe or socket)"));
            }
            if m.permissions().readonly() {
                return Err(OutFileError::ReadOnly {
                    path: path.to_path_buf(),
                });
            }
            Ok((target, Some(m.permissions())))
        }
    }
}

fn io_error(path: &Path) -> impl Fn(io::Error) -> OutFileError + '_ {
    move |cause| OutFileError::Io {
        path: path.to_path_buf(),
        cause,
    }
}

/// The file to replace, its mode to keep if it exists, and a fresh temporary file's path
/// beside it; the target's folder must exist.
fn prepare(
    path: &Path,
    links: Links,
) -> Result<(PathBuf, Option<fs::Permissions>, PathBuf), OutFileError> {
    let (target, mode) = writable_target(path, links)?;
    if let Some(dir) = target.parent().filter(|d| !d.as_os_str().is_empty())
        && !dir.is_dir()
    {
        return Err(OutFileError::NoFolder {
            path: path.to_path_buf(),
            folder: dir.to_path_buf(),
        });
    }
    let name = target
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_else(|| "out".into());
    remove_stale_temporaries(&target, &name);
    let tmp = target.with_file_name(format!(".{name}.{}.tmp", std::process::id()));
    Ok((target, mode, tmp))
}

/// Whether a file at `path` could be written now (links followed, the same refusals as
/// [`write_atomically`]), found by creating and removing a temporary file beside it: the
/// check to run before a long computation whose result goes there.
pub fn check_writable(path: &Path) -> Result<(), OutFileError> {
    check_writable_with(path, Links::Follow)
}

/// [`check_writable`] with `links` as the write will treat them.
pub fn check_writable_with(path: &Path, links: Links) -> Result<(), OutFileError> {
    let (_, _, probe) = prepare(path, links)?;
    OpenOptions::new()
        .write(true)
        .create_new(true)
        .open(&probe)
        .map_err(io_error(path))?;
    fs::remove_file(&probe).map_err(io_error(path))
}

/// Writes the file at `path` atomically: `fill` writes the contents into a temporary file
/// beside the target, which then replaces it (see the crate's rules).
pub fn write_atomically(
    path: &Path,
    fill: impl FnOnce(&mut dyn Write) -> io::Result<()>,
) -> Result<(), OutFileError> {
    write_atomically_with(path, Links::Follow, fill)
}

/// [`write_atomically`] with a link at `path` followed or replaced as `links` says.
pub fn write_atomically_with(
    path: &Path,
    links: Links,
    fill: impl FnOnce(&mut dyn Write) -> io::Result<()>,
) -> Result<(), OutFileError> {
    let (target, mode, tmp) = prepare(path, links)?;
    let result = fill_temporary(&tmp, mode, fill).and_then(|()| fs::rename(&tmp, &target));
    unregister(&tmp);
    if let Err(e) = result {
        let _ = fs::remove_file(&tmp);
        return Err(io_error(path)(e));
    }
    Ok(())
}

/// Makes the temporary `tmp`, fills it, gives it `mode` and syncs it.
fn fill_temporary(
    tmp: &Path,
    mode: Option<fs::Permissions>,
    fill: impl FnOnce(&mut dyn Write) -> io::Result<()>,
) -> io::Result<()> {
    let mut file = create_registered(tmp)?;
    {
        let mut out = io::BufWriter::new(&mut file);
        fill(&mut out)?;
        out.flush()?;
    }
    if let Some(mode) = mode {
        file.set_permissions(mode)?;
    }
    file.sync_all()
}

/// Writes several files all or nothing: every target is checked, then every file's bytes go
/// to its temporary and are synced; only when all are written do they replace their targets,
/// one rename each, which an interrupt waits for. A failure before that (a full disk) leaves
/// every target as it was, and names the file and the system's reason.
pub fn write_set(files: &[(PathBuf, Vec<u8>)]) -> Result<(), OutFileError> {
    let mut prepared = Vec::with_capacity(files.len());
    for (path, _) in files {
        prepared.push(prepare(path, Links::Follow)?);
    }
    let mut made: Vec<&Path> = Vec::new();
    let undo = |made: &[&Path]| {
        for tmp in made {
            let _ = fs::remove_file(tmp);
            unregister(tmp);
        }
    };
    for ((path, bytes), (_, mode, tmp)) in files.iter().zip(&prepared) {
        let written = fill_temporary(tmp, mode.clone(), |out| out.write_all(bytes));
        if fs::symlink_metadata(tmp).is_ok() {
            made.push(tmp);
        }
        if let Err(e) = written {
            undo(&made);
            return Err(io_error(path)(e));
        }
    }
    let mut p = pending();
    for ((path, _), (target, _, tmp)) in files.iter().zip(&prepared) {
        if let Err(e) = fs::rename(tmp, target) {
            drop(p);
            undo(&made);
            return Err(io_error(path)(e));
        }
        p.retain(|q| q != tmp);
        made.retain(|m| m != tmp);
    }
    Ok(())
}

/// [`write_atomically`] of whole bytes.
pub fn write_bytes(path: &Path, bytes: &[u8]) -> Result<(), OutFileError> {
    write_atomically(path, |out| out.write_all(bytes))
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::os::unix::fs::{FileTypeExt, PermissionsExt, symlink};

    /// One test at a time: `remove_pending` removes every temporary in progress in the
    /// process, a parallel test's too.
    fn serial() -> std::sync::MutexGuard<'static, ()> {
        static SERIAL: Mutex<()> = Mutex::new(());
        SERIAL.lock().unwrap_or_else(|e| e.into_inner())
    }

    /// A new folder for one test: the process id alone can repeat across runs, and an earlier
    /// run's folder may hold read-only parts that cannot be removed.
    fn dir(name: &str) -> PathBuf {
        let nanos = std::time::SystemTime::now()
            .duration_since(std::time::UNIX_EPOCH)
            .map_or(0, |t| t.as_nanos());
        let d = std::env::temp_dir().join(format!(
            "basepos-outfile-{name}-{}-{nanos}",
            std::process::id()
        ));
        let _ = fs::remove_dir_all(&d);
        fs::create_dir_all(&d).unwrap();
        d
    }

    #[test]
    fn a_set_is_written_whole_or_not_at_all() {
        let _s = serial();
        let d = dir("set");
        let (a, b) = (d.join("station_01.csv"), d.join("station_02.csv"));
        fs::write(&a, "old 1").unwrap();
        fs::write(&b, "old 2").unwrap();
        // The third target is a folder: refused when checked, before anything is written.
        let c = d.join("station_03.csv");
        fs::create_dir(&c).unwrap();
        let set = |third: &Path| {
            vec![
                (a.clone(), b"new 1".to_vec()),
                (b.clone(), b"new 2".to_vec()),
                (third.to_path_buf(), b"new 3".to_vec()),
            ]
        };
        assert!(write_set(&set(&c)).is_err());
        assert_eq!(fs::read(&a).unwrap(), b"old 1");
        assert_eq!(fs::read(&b).unwrap(), b"old 2");
        // A temporary that cannot be made part-way (its name taken by a folder) undoes the
        // temporaries made before it.
        let ok = d.join("station_04.csv");
        fs::create_dir(d.join(format!(".station_04.csv.{}.tmp", std::process::id()))).unwrap();
        let e = write_set(&set(&ok)).unwrap_err().to_string();
        assert!(e.contains("station_04.csv"), "{e}");
        assert_eq!(fs::read(&a).unwrap(), b"old 1");
        let names: Vec<String> = fs::read_dir(&d)
            .unwrap()
            .flatten()
            .map(|e| e.file_name().to_string_lossy().into_owned())
            .filter(|n| n.ends_with(".tmp") && !n.starts_with(".station_04"))
            .collect();
        assert!(names.is_empty(), "{names:?}");
        fs::remove_dir(d.join(format!(".station_04.csv.{}.tmp", std::process::id()))).unwrap();
        write_set(&set(&ok)).unwrap();
        assert_eq!(fs::read(&a).unwrap(), b"new 1");
        assert_eq!(fs::read(&ok).unwrap(), b"new 3");
    }

    #[test]
    fn a_file_of_its_own_replaces_a_link_and_never_writes_through_it() {
        let _s = serial();
        let d = dir("own");
        let victim = d.join("victim.txt");
        fs::write(&victim, "the user's file").unwrap();
        let own = d.join("cache.bin");
        symlink(&victim, &own).unwrap();
        check_writable_with(&own, Links::Replace).unwrap();
        write_atomically_with(&own, Links::Replace, |w| w.write_all(b"map")).unwrap();
        assert_eq!(fs::read_to_string(&victim).unwrap(), "the user's file");
        assert!(fs::symlink_metadata(&own).unwrap().is_file());
        assert_eq!(fs::read(&own).unwrap(), b"map");
    }

    #[test]
    fn writes_new_files_and_replaces_old_ones_keeping_the_mode() {
        let _serial = serial();
        let d = dir("plain");
        let p = d.join("sub/out.csv");
        // A missing folder is refused, by name, and not made.
        let e = write_bytes(&p, b"one").unwrap_err().to_string();
        assert!(e.contains("sub does not exist; create it first"), "{e}");
        assert!(!d.join("sub").exists());
        fs::create_dir(d.join("sub")).unwrap();
        write_bytes(&p, b"one").unwrap();
        assert_eq!(fs::read(&p).unwrap(), b"one");
        fs::set_permissions(&p, fs::Permissions::from_mode(0o640)).unwrap();
        write_bytes(&p, b"two").unwrap();
        assert_eq!(fs::read(&p).unwrap(), b"two");
        assert_eq!(
            fs::metadata(&p).unwrap().permissions().mode() & 0o777,
            0o640
        );
        assert_eq!(
            fs::read_dir(p.parent().unwrap()).unwrap().count(),
            1,
            "no temporary left"
        );
    }

    #[test]
    fn writes_through_a_link_to_its_target() {
        let _serial = serial();
        let d = dir("link");
        let target = d.join("real.csv");
        fs::write(&target, "old").unwrap();
        let link = d.join("link.csv");
        symlink("real.csv", &link).unwrap();
        write_bytes(&link, b"new").unwrap();
        assert!(
            fs::symlink_metadata(&link)
                .unwrap()
                .file_type()
                .is_symlink()
        );
        assert_eq!(fs::read(&target).unwrap(), b"new");
        let dangling = d.join("dangling.csv");
        symlink("made.csv", &dangling).unwrap();
        write_bytes(&dangling, b"made").unwrap();
        assert_eq!(fs::read(d.join("made.csv")).unwrap(), b"made");
        let (a, b) = (d.join("a"), d.join("b"));
        symlink(&b, &a).unwrap();
        symlink(&a, &b).unwrap();
        assert!(matches!(
            write_bytes(&a, b"x"),
            Err(OutFileError::LinkLoop { .. })
        ));
    }

    #[test]
    fn refuses_directories_devices_and_read_only_files() {
        let _serial = serial();
        let d = dir("refuse");
        let e = write_bytes(&d, b"x").unwrap_err().to_string();
        assert!(e.contains("is a directory"), "{e}");
        let e = write_bytes(Path::new("/dev/null"), b"x")
            .unwrap_err()
            .to_string();
        assert!(e.starts_with("/dev/null: is not a regular file"), "{e}");
        assert!(
            fs::metadata("/dev/null")
                .unwrap()
                .file_type()
                .is_char_device()
        );
        let ro = d.join("ro.csv");
        fs::write(&ro, "keep").unwrap();
        fs::set_permissions(&ro, fs::Permissions::from_mode(0o444)).unwrap();
        let e = write_bytes(&ro, b"x").unwrap_err().to_string();
        assert!(e.ends_with("ro.csv: is read-only; not replaced"), "{e}");
        assert_eq!(fs::read(&ro).unwrap(), b"keep");
        let missing = d.join("no/such/../x").join("\0bad");
        assert!(write_bytes(&missing, b"x").is_err());
    }

    #[test]
    fn pending_temporaries_are_removed_on_interrupt_and_dead_ones_on_the_next_write() {
        let _serial = serial();
        let d = dir("pending");
        let tmp = d.join(".x.csv.1.tmp");
        create_registered(&tmp)
            .unwrap()
            .write_all(b"partial")
            .unwrap();
        remove_pending();
        assert!(!tmp.exists());
        // Once interrupted, no temporary is made any more (it would be left behind).
        let late = write_bytes(&d.join("late.csv"), b"x")
            .unwrap_err()
            .to_string();
        assert!(late.contains("interrupted"), "{late}");
        assert!(fs::read_dir(&d).unwrap().next().is_none());
        CLOSING.store(false, Ordering::SeqCst);
        let dead = d.join(".x.csv.4294967295.tmp");
        fs::write(&dead, "partial").unwrap();
        write_bytes(&d.join("x.csv"), b"whole").unwrap();
        assert!(!dead.exists());
    }

    #[test]
    fn check_writable_finds_an_unwritable_folder_before_any_work() {
        let _serial = serial();
        let d = dir("check");
        check_writable(&d.join("map.bpmap")).unwrap();
        assert!(check_writable(&d.join("cache/map.bpmap")).is_err());
        let file = d.join("file");
        fs::write(&file, "").unwrap();
        let e = check_writable(&file.join("map.bpmap"))
            .unwrap_err()
            .to_string();
        assert!(e.contains("file/map.bpmap"), "{e}");
    }
}
