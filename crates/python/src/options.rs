//! Keyword options as the CLI's words: `grid=(5, 5, 5)` is `--grid=5,5,5`, `no_map=True` is
//! `--no-map`, `part=[a, b]` is `--part=a --part=b`. The words are then parsed by the CLI's own
//! clap definitions, so Python takes the same options, defaults and checks, with the same
//! messages.

use clap::Parser;
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyString};

/// Options that may be given more than once on the command line (a list in Python).
const REPEATED: [&str; 2] = ["part", "obstacle"];

/// Options of the CLI that have no meaning for a Python call, and why.
const NOT_FROM_PYTHON: [(&str, &str); 2] = [
    ("format", "the answer is a dict"),
    (
        "report",
        "write the HTML report with the CLI (`basepos plan --report`)",
    ),
];

/// The CLI words of `options`, after `positional` (the command name first).
pub fn words(positional: &[String], options: Option<&Bound<'_, PyDict>>) -> PyResult<Vec<String>> {
    let mut out = positional.to_vec();
    let Some(options) = options else {
        return Ok(out);
    };
    for (key, value) in options.iter() {
        let name: String = key.extract()?;
        if let Some((_, why)) = NOT_FROM_PYTHON.iter().find(|(n, _)| *n == name) {
            return Err(PyValueError::new_err(format!(
                "{name}: not an option from Python: {why}"
            )));
        }
        let flag = format!("--{}", name.replace('_', "-"));
        if value.is_none() {
            continue;
        }
        if let Ok(on) = value.cast::<pyo3::types::PyBool>() {
            if on.is_true() {
                out.push(flag);
            }
            continue;
        }
        if let Ok(robot) = value.cast::<crate::robot::Robot>() {
            // `robot=Robot(...)`: its file and URDF options; the bundled robot is none.
            if name != "robot" {
                return Err(PyValueError::new_err(format!(
                    "{name}: a Robot is given as robot="
                )));
            }
            out.extend(robot.get().source.words());
            continue;
        }
        let items = sequence(&value)?;
        match (items, REPEATED.contains(&name.as_str())) {
            (Some(items), true) => out.extend(items.into_iter().map(|i| format!("{flag}={i}"))),
            (Some(items), false) => out.push(format!("{flag}={}", items.join(","))),
            (None, _) => out.push(format!("{flag}={}", scalar(&value)?)),
        }
    }
    Ok(out)
}

/// The items of a list, tuple or array as words; `None` for anything else.
fn sequence(value: &Bound<'_, PyAny>) -> PyResult<Option<Vec<String>>> {
    if value.is_instance_of::<PyString>() || value.hasattr("__fspath__")? {
        return Ok(None);
    }
    // A numpy array (or anything with `tolist`) as its Python list.
    let listed = match value.hasattr("tolist")? {
        true => value.call_method0("tolist")?,
        false => value.clone(),
    };
    let sequence = listed.cast::<pyo3::types::PyList>().is_ok()
        || listed.cast::<pyo3::types::PyTuple>().is_ok();
    if !sequence {
        return Ok(None);
    }
    let items: Vec<Bound<'_, PyAny>> = listed.try_iter()?.collect::<PyResult<_>>()?;
    Ok(Some(items.iter().map(scalar).collect::<PyResult<_>>()?))
}

/// One value as a word: a path's text, or `str(value)`.
fn scalar(value: &Bound<'_, PyAny>) -> PyResult<String> {
    if value.hasattr("__fspath__")? {
        let os = value.py().import("os")?;
        return os.call_method1("fspath", (value,))?.extract();
    }
    value.str()?.extract()
}

/// `words` parsed as the options of `T`, or a `ValueError` with clap's message.
pub fn parse<T: Parser>(words: &[String]) -> PyResult<T> {
    T::try_parse_from(words).map_err(|e| {
        let text = e.render().to_string();
        let first = text.lines().next().unwrap_or("").trim_start_matches("error: ");
        PyValueError::new_err(format!(
            "{first} (keyword options are the CLI's, `run_up=` for `--run-up`: see `basepos {} --help`)",
            words.first().map_or("plan", String::as_str)
        ))
    })
}
