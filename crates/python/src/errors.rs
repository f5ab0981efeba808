//! Errors and notes across the boundary: a command's error becomes `OSError` when a file could
//! not be read or written, `ValueError` otherwise, with the CLI's message; its notes become
//! Python warnings.

use std::ffi::CString;
use std::sync::Mutex;

use pyo3::exceptions::{PyOSError, PyUserWarning, PyValueError};
use pyo3::prelude::*;

/// The Python exception of a command's error: `outer: inner: innermost`, as the CLI prints it.
pub fn to_py(e: anyhow::Error) -> PyErr {
    let text = e
        .chain()
        .map(|c| c.to_string())
        .collect::<Vec<_>>()
        .join(": ")
        .replace('\n', " ");
    // The system refused a file (no such file, no permission): an OSError, as Python's own.
    let io = e.chain().any(|c| {
        c.downcast_ref::<std::io::Error>().is_some()
            || matches!(
                c.downcast_ref::<basepos_outfile::input::InputError>(),
                Some(basepos_outfile::input::InputError::Io { .. })
            )
    });
    match io {
        true => PyOSError::new_err(text),
        false => PyValueError::new_err(text),
    }
}

/// The notes of one call, said while it runs without the GIL and given to `warnings` after.
#[derive(Default)]
pub struct Notes(Mutex<Vec<String>>);

impl Notes {
    /// Keeps one note.
    pub fn say(&self, text: &str) {
        self.0
            .lock()
            .unwrap_or_else(|poisoned| poisoned.into_inner())
            .push(text.to_string());
    }

    /// Each note kept as a `UserWarning` raised at the caller's line.
    pub fn warn(self, py: Python<'_>) -> PyResult<()> {
        let kept = self.0.into_inner().unwrap_or_else(|p| p.into_inner());
        let category = py.get_type::<PyUserWarning>();
        for text in kept {
            let message = CString::new(text.replace('\0', " ")).expect("no NUL left");
            PyErr::warn(py, category.as_any(), &message, 2)?;
        }
        Ok(())
    }
}
