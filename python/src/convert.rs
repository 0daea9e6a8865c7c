//! The library's JSON documents as Python objects, and the library's errors
//! as Python exceptions.

use pyo3::IntoPyObjectExt;
use pyo3::exceptions::{PyFileNotFoundError, PyOSError, PyRuntimeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};
use serde_json::Value;

/// A JSON value as the Python object `json.loads` would give: `null` is
/// `None`, integers are `int`, other numbers `float` (the same `f64`).
pub fn to_py<'py>(py: Python<'py>, v: &Value) -> PyResult<Bound<'py, PyAny>> {
    Ok(match v {
        Value::Null => py.None().into_bound(py),
        Value::Bool(b) => b.into_bound_py_any(py)?,
        Value::Number(n) => {
            if let Some(u) = n.as_u64() {
                u.into_bound_py_any(py)?
            } else if let Some(i) = n.as_i64() {
                i.into_bound_py_any(py)?
            } else {
                n.as_f64().into_bound_py_any(py)?
            }
        }
        Value::String(s) => s.into_bound_py_any(py)?,
        Value::Array(items) => {
            let list = PyList::empty(py);
            for item in items {
                list.append(to_py(py, item)?)?;
            }
            list.into_any()
        }
        Value::Object(map) => {
            let dict = PyDict::new(py);
            for (k, item) in map {
                dict.set_item(k, to_py(py, item)?)?;
            }
            dict.into_any()
        }
    })
}

/// A library error as the Python exception it means: I/O problems are
/// `OSError` (`FileNotFoundError` for a missing path), everything about the
/// data or the settings is `ValueError`; the message is the command line's
/// in Python terms ([`python_terms`]).
pub fn py_err(e: affmetrics::Error) -> PyErr {
    let msg = python_terms(&e.to_string());
    match &e {
        affmetrics::Error::Io { source, .. } if source.kind() == std::io::ErrorKind::NotFound => {
            PyFileNotFoundError::new_err(msg)
        }
        affmetrics::Error::Io { .. } => PyOSError::new_err(msg),
        _ => PyValueError::new_err(msg),
    }
}

/// A session's refusal as a `ValueError` (every refusal is about the
/// arrays, the keys, the settings or the state given), with its message
/// in Python terms ([`python_terms`]: the library errors it wraps may name
/// command-line options).
pub fn session_err(e: affmetrics::session::SessionError) -> PyErr {
    PyValueError::new_err(python_terms(&e.to_string()))
}

/// A string as Python's `repr` shows it (`'gt'`, `"it's"`), for messages
/// that quote what the caller passed (never Rust's `"…"`).
pub fn py_repr(s: &str) -> String {
    affmetrics::session::python_repr(s)
}

/// A shape as Python shows it: `(2, 3)` (never Rust's `[2, 3]`).
pub fn py_shape(shape: &[usize]) -> String {
    affmetrics::session::python_shape(shape)
}

/// Runs `f` with the GIL released; a panic inside it (a bug) becomes a
/// `RuntimeError` instead of unwinding into Python.
pub fn guarded<T, F>(py: Python<'_>, f: F) -> PyResult<T>
where
    T: Send,
    F: FnOnce() -> T + Send,
{
    py.detach(|| std::panic::catch_unwind(std::panic::AssertUnwindSafe(f)))
        .map_err(|payload| {
            let msg = payload
                .downcast_ref::<&str>()
                .map(|s| s.to_string())
                .or_else(|| payload.downcast_ref::<String>().cloned())
                .unwrap_or_else(|| "unknown panic".into());
            PyRuntimeError::new_err(format!(
                "affmetrics internal error (a bug, please report it): {msg}"
            ))
        })
}

/// The command-line options that library messages name, as the Python
/// arguments that mean the same: `(flag, argument, takes a value)`. A flag
/// without a value (`--allow-missing`) reads `allow_missing=True`.
const OPTION_NAMES: &[(&str, &str, bool)] = &[
    ("allow-missing", "allow_missing", false),
    ("hidden", "hidden", false),
    ("reduce-zero-label", "reduce_zero_label", false),
    ("label-map-strict", "label_map_strict", false),
    ("fwb-legacy-beta", "fwb_legacy_beta", false),
    ("pred-suffix", "pred_suffix", true),
    ("gt-suffix", "gt_suffix", true),
    ("ignore-index", "ignore_index", true),
    ("max-pixels", "max_pixels", true),
    ("group-by", "group_by", true),
    ("metrics", "metrics", true),
    ("label-map-on", "label_map_on", true),
    ("label-map", "label_map", true),
    ("classes", "num_classes", true),
    ("class-names-file", "class_names_file", true),
    ("class-names", "class_names", true),
    ("mean-classes", "mean_classes", true),
    ("background", "background", true),
    ("preset", "preset", true),
    ("bootstrap", "bootstrap", true),
    ("seed", "seed", true),
    ("ci", "level", true),
    ("beta", "beta", true),
    ("jobs", "jobs", true),
    ("average", "average", true),
];

/// A library message in Python terms: every command-line option it names
/// (`--allow-missing`, `--ignore-index 255`, `--pred-suffix "_x"`) becomes
/// the argument of the same meaning (`allow_missing=True`,
/// `ignore_index=255`, `pred_suffix='_x'`); a quoted value is shown as
/// Python shows a string. Options that have no Python spelling are left as
/// they are, and so is a `--` inside a word (a path's). Every library
/// error reaches Python through here.
pub fn python_terms(msg: &str) -> String {
    let mut out = String::with_capacity(msg.len());
    let mut rest = msg;
    while let Some(at) = rest.find("--") {
        out.push_str(&rest[..at]);
        let after = &rest[at + 2..];
        // An option starts a word (`(--max-pixels`, ` --hidden`); a `--`
        // inside a word is text, e.g. of a path (`run--seed-3/`).
        let starts_word = match out.chars().next_back() {
            None => true,
            Some(c) => c.is_whitespace() || c == '(' || c == '`',
        };
        if !starts_word {
            out.push_str("--");
            rest = after;
            continue;
        }
        let len = after
            .find(|c: char| !(c.is_ascii_lowercase() || c == '-'))
            .unwrap_or(after.len());
        let flag = after[..len].trim_end_matches('-');
        let Some(&(_, name, takes_value)) = OPTION_NAMES.iter().find(|(f, _, _)| *f == flag) else {
            out.push_str("--");
            rest = after;
            continue;
        };
        rest = &after[flag.len()..];
        if !takes_value {
            out.push_str(name);
            out.push_str("=True");
            continue;
        }
        out.push_str(name);
        out.push('=');
        // A value after the flag: a quoted string (Rust's `"…"` form), or
        // one word of digits or a placeholder in capitals (`N`, `ID`).
        if let Some(quoted) = rest.strip_prefix(" \"") {
            if let Some((value, tail)) = rust_string(quoted) {
                out.push_str(&py_repr(&value));
                rest = tail;
            }
        } else if let Some(word) = rest.strip_prefix(' ') {
            // An unquoted value: digits or a placeholder (`255`, `N`) as
            // they are, a spec such as `dir:1` as a Python string; English
            // after the flag (`/ --pred-suffix`, `to score`) is no value.
            let raw = word
                .find(|c: char| !(c.is_ascii_digit() || c.is_ascii_uppercase()))
                .unwrap_or(word.len());
            let end = word.find(char::is_whitespace).unwrap_or(word.len());
            let spec = word[..end]
                .strip_suffix([':', ',', ';'])
                .unwrap_or(&word[..end]);
            let after_raw = word[raw..].chars().next();
            if raw > 0 && !after_raw.is_some_and(|c| c.is_alphanumeric()) {
                out.push_str(&word[..raw]);
                rest = &word[raw..];
            } else if spec.contains(':') && spec.starts_with(|c: char| c.is_ascii_alphabetic()) {
                out.push_str(&py_repr(spec));
                rest = &word[spec.len()..];
            }
        }
    }
    out.push_str(rest);
    out
}

/// The value of a Rust `Debug`-quoted string whose opening quote was
/// consumed, and the text after its closing quote.
fn rust_string(s: &str) -> Option<(String, &str)> {
    let mut value = String::new();
    let mut chars = s.char_indices();
    while let Some((i, c)) = chars.next() {
        match c {
            '"' => return Some((value, &s[i + 1..])),
            '\\' => match chars.next()?.1 {
                'n' => value.push('\n'),
                'r' => value.push('\r'),
                't' => value.push('\t'),
                '0' => value.push('\0'),
                other => value.push(other),
            },
            c => value.push(c),
        }
    }
    None
}
