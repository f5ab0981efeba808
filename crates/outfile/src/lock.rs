//! A lock beside a file being built (the map cache), so that programs started at once build it
//! once: the first takes the lock and builds, the others wait for it and then use its file.
//!
//! The lock is the operating system's lock on the file `TARGET.lock` ([`std::fs::File::lock`]):
//! it ends with its holder, however that ends (a crash, a kill), so a lock file left behind,
//! empty, or holding anything at all never blocks anyone. The file holds the holder's process
//! id, for the note of those who wait. A link at the lock's place is replaced, never followed
//! (the cache folder is the tool's own).

use std::fs::{self, File, OpenOptions, TryLockError};
use std::io::{self, Read, Seek, Write};
use std::path::{Path, PathBuf};

/// A held lock; dropping it (or the process ending) lets it go.
#[derive(Debug)]
pub struct FileLock {
    file: File,
}

/// The lock for building `target`: `target.lock`.
fn lock_path(target: &Path) -> PathBuf {
    let mut name = target.file_name().unwrap_or_default().to_os_string();
    name.push(".lock");
    target.with_file_name(name)
}

/// The lock file opened (created when missing), a link at its place removed first.
fn open_lock_file(path: &Path) -> io::Result<File> {
    if fs::symlink_metadata(path).is_ok_and(|m| m.file_type().is_symlink()) {
        fs::remove_file(path)?;
    }
    let file = OpenOptions::new()
        .read(true)
        .write(true)
        .create(true)
        .truncate(false)
        .open(path)?;
    if !file.metadata()?.is_file() {
        return Err(io::Error::other(format!(
            "{}: is not a regular file; remove it",
            path.display()
        )));
    }
    Ok(file)
}

/// The process id the lock file holds, if it holds one.
fn holder(file: &mut File) -> Option<u32> {
    let mut text = String::new();
    file.rewind().ok()?;
    file.take(32).read_to_string(&mut text).ok()?;
    text.trim().parse().ok()
}

/// Takes the lock of `target`, waiting while another process holds it (calling `waiting` once
/// with its process id, 0 when unknown). Whoever holds the lock checks again whether the file
/// is there before building it: another process may have built it while this one waited.
pub fn lock_or_wait(target: &Path, waiting: impl FnOnce(u32)) -> io::Result<FileLock> {
    let mut file = open_lock_file(&lock_path(target))?;
    match file.try_lock() {
        Ok(()) => {}
        Err(TryLockError::WouldBlock) => {
            waiting(holder(&mut file).unwrap_or(0));
            file.lock()?;
        }
        Err(TryLockError::Error(e)) => return Err(e),
    }
    file.set_len(0)?;
    file.rewind()?;
    write!(file, "{}", std::process::id())?;
    Ok(FileLock { file })
}

impl Drop for FileLock {
    fn drop(&mut self) {
        let _ = self.file.unlock();
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn dir(name: &str) -> PathBuf {
        let d = std::env::temp_dir().join(format!("basepos-lock-{name}-{}", std::process::id()));
        let _ = fs::remove_dir_all(&d);
        fs::create_dir_all(&d).unwrap();
        d
    }

    #[test]
    fn a_lock_is_held_once_and_waited_for_by_the_next() {
        let d = dir("held");
        let target = d.join("map.bpmap");
        let held = lock_or_wait(&target, |_| panic!("nobody holds it")).unwrap();
        assert_eq!(
            fs::read_to_string(lock_path(&target)).unwrap(),
            std::process::id().to_string()
        );
        // A second holder waits, told the holder's id, until the first lets go.
        let t = target.clone();
        let (tx, rx) = std::sync::mpsc::channel();
        let waiter = std::thread::spawn(move || {
            let _l = lock_or_wait(&t, |pid| tx.send(pid).unwrap()).unwrap();
        });
        assert_eq!(rx.recv().unwrap(), std::process::id());
        drop(held);
        waiter.join().unwrap();
        let _ = fs::remove_dir_all(&d);
    }

    #[test]
    fn an_empty_or_foreign_lock_file_or_a_planted_link_never_blocks() {
        let d = dir("foreign");
        let target = d.join("map.bpmap");
        for text in ["", "not a pid", "4294967295", "1"] {
            fs::write(lock_path(&target), text).unwrap();
            drop(lock_or_wait(&target, |_| panic!("{text:?} is nobody's lock")).unwrap());
        }
        let victim = d.join("victim.txt");
        fs::write(&victim, "the user's file").unwrap();
        fs::remove_file(lock_path(&target)).unwrap();
        std::os::unix::fs::symlink(&victim, lock_path(&target)).unwrap();
        drop(lock_or_wait(&target, |_| panic!("no holder")).unwrap());
        assert_eq!(fs::read_to_string(&victim).unwrap(), "the user's file");
        let _ = fs::remove_dir_all(&d);
    }
}
