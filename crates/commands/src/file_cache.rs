//! What a process keeps of the input files it has read: robot files and meshes, by their path,
//! length and modification time, so that a process planning many variants of one booth (a
//! study's worker) reads and builds each once. A file changed since (another length or time)
//! is read again. URDF robots are not kept (their meshes and overlay are more files).

use std::path::{Path, PathBuf};
use std::sync::Mutex;
use std::time::SystemTime;

use anyhow::Result;

/// A file as it is now: where, how long, when last changed.
#[derive(Debug, Clone, PartialEq, Eq)]
pub(crate) struct FileKey {
    path: PathBuf,
    len: u64,
    modified: Option<SystemTime>,
}

impl FileKey {
    /// The key of the file at `path`, or `None` when it cannot be looked at (then it is read
    /// and not kept, and the read says what is wrong).
    pub(crate) fn of(path: &Path) -> Option<FileKey> {
        let meta = std::fs::metadata(path).ok()?;
        Some(FileKey {
            path: std::fs::canonicalize(path).ok()?,
            len: meta.len(),
            modified: meta.modified().ok(),
        })
    }
}

/// Values kept by key.
pub(crate) type Store<K, T> = Mutex<Vec<(K, T)>>;

/// The value kept for `key` in `store`, else `load`'s (kept when `key` is known).
pub(crate) fn kept<K: PartialEq, T: Clone>(
    store: &Store<K, T>,
    key: Option<K>,
    load: impl FnOnce() -> Result<T>,
) -> Result<T> {
    let Some(key) = key else {
        return load();
    };
    {
        let held = store.lock().unwrap_or_else(|p| p.into_inner());
        if let Some((_, v)) = held.iter().find(|(k, _)| *k == key) {
            return Ok(v.clone());
        }
    }
    let value = load()?;
    let mut held = store.lock().unwrap_or_else(|p| p.into_inner());
    held.push((key, value.clone()));
    Ok(value)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_file_is_read_once_until_it_changes() {
        let dir = std::env::temp_dir().join(format!("basepos-file-cache-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let file = dir.join("a.txt");
        std::fs::write(&file, "one").unwrap();
        let store: Store<FileKey, String> = Mutex::new(Vec::new());
        let read = || Ok(std::fs::read_to_string(&file)?);
        assert_eq!(kept(&store, FileKey::of(&file), read).unwrap(), "one");
        // Kept: the loader is not called.
        let never = || -> Result<String> { panic!("read again") };
        assert_eq!(kept(&store, FileKey::of(&file), never).unwrap(), "one");
        // Another length: read again.
        std::fs::write(&file, "three").unwrap();
        assert_eq!(kept(&store, FileKey::of(&file), read).unwrap(), "three");
        let _ = std::fs::remove_dir_all(&dir);
    }
}
