//! A lock file beside a file being built (the map cache), so that programs started at once
//! build it once: the first takes the lock and builds, the others wait for it and then use its
//! file. The lock holds the owner's process id; a lock whose owner died is taken over.

use std::fs::{self, OpenOptions};
use std::io::{self, Write};
use std::path::{Path, PathBuf};
use std::time::Duration;

use crate::{process_alive, register, unregister};

/// A held lock; dropping it removes the lock file.
#[derive(Debug)]
pub struct FileLock {
    path: PathBuf,
}

/// How waiting for a lock ended.
#[derive(Debug)]
pub enum Locked {
    /// This process holds it now.
    Held(FileLock),
    /// Another process held it and let it go: what it built is there to use.
    Released,
}

/// The lock for building `target`: `target.lock`.
fn lock_path(target: &Path) -> PathBuf {
    let mut name = target.file_name().unwrap_or_default().to_os_string();
    name.push(".lock");
    target.with_file_name(name)
}

/// Takes the lock of `target`, or waits while another live process holds it (calling
/// `waiting` once with its id) and returns [`Locked::Released`] when it lets go. A lock of a
/// dead process is removed and taken. Whoever holds the lock checks again whether the file is
/// there before building it: another process may have built it just before.
pub fn lock_or_wait(target: &Path, waiting: impl FnOnce(u32)) -> io::Result<Locked> {
    let path = lock_path(target);
    let mut waiting = Some(waiting);
    loop {
        match OpenOptions::new().write(true).create_new(true).open(&path) {
            Ok(mut f) => {
                register(&path);
                // Held from here: a failed write below removes the lock with it.
                let lock = FileLock { path };
                write!(f, "{}", std::process::id())?;
                return Ok(Locked::Held(lock));
            }
            Err(e) if e.kind() == io::ErrorKind::AlreadyExists => {
                let owner = fs::read_to_string(&path)
                    .ok()
                    .and_then(|t| t.trim().parse::<u32>().ok());
                match owner {
                    Some(pid) if process_alive(pid) => {
                        if let Some(w) = waiting.take() {
                            w(pid);
                        }
                        std::thread::sleep(Duration::from_millis(200));
                        if !path.exists() {
                            return Ok(Locked::Released);
                        }
                    }
                    // An owner that died, or a lock being written this instant: take it over
                    // only when its owner is known dead.
                    Some(_) => {
                        let _ = fs::remove_file(&path);
                    }
                    None => std::thread::sleep(Duration::from_millis(50)),
                }
            }
            Err(e) => return Err(e),
        }
    }
}

impl Drop for FileLock {
    fn drop(&mut self) {
        let _ = fs::remove_file(&self.path);
        unregister(&self.path);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_lock_is_held_once_and_a_dead_owners_lock_is_taken_over() {
        let dir = std::env::temp_dir().join(format!("basepos-lock-{}", std::process::id()));
        fs::create_dir_all(&dir).unwrap();
        let target = dir.join("map.bpmap");
        let held = match lock_or_wait(&target, |_| panic!("nobody holds it")).unwrap() {
            Locked::Held(l) => l,
            Locked::Released => panic!("not held"),
        };
        assert!(lock_path(&target).exists());
        drop(held);
        assert!(!lock_path(&target).exists());
        // A lock left by a process that is gone (pid beyond any real one).
        fs::write(lock_path(&target), "4294967295").unwrap();
        assert!(matches!(
            lock_or_wait(&target, |_| panic!("its owner is dead")).unwrap(),
            Locked::Held(_)
        ));
        let _ = fs::remove_dir_all(&dir);
    }
}
