//! The library's error type: every variant names the file (or files) and what is wrong.

use std::path::PathBuf;

/// Everything that can go wrong while reading, pairing, validating or writing.
///
/// Each variant carries the path(s) involved so a message can always tell the
/// user *which* file is at fault and *what* is wrong with it.
#[derive(Debug, thiserror::Error)]
pub enum Error {
    /// A file or directory could not be read or written.
    #[error("{path}: {source}")]
    Io {
        /// The file or directory involved.
        path: PathBuf,
        /// The underlying I/O error.
        #[source]
        source: std::io::Error,
    },
    /// A mask file could not be decoded (corrupt, truncated, unsupported).
    #[error("{path}: {reason}")]
    Decode {
        /// The mask file.
        path: PathBuf,
        /// What is wrong with it.
        reason: String,
    },
    /// A prediction and its annotation have different sizes.
    #[error(
        "size mismatch: {pred} is {pred_w}x{pred_h} but {gt} is {gt_w}x{gt_h} (width x height)"
    )]
    SizeMismatch {
        /// The prediction file.
        pred: PathBuf,
        /// Prediction width.
        pred_w: usize,
        /// Prediction height.
        pred_h: usize,
        /// The annotation file.
        gt: PathBuf,
        /// Annotation width.
        gt_w: usize,
        /// Annotation height.
        gt_h: usize,
    },
    /// A mask holds class ids outside `0..classes` (other than the ignore id).
    #[error("{path}: label ids out of range for {classes} classes (valid: 0..={max}{ignore}): {found}{hint}", max = classes.saturating_sub(1), ignore = ignore.map(|i| format!(", ignore {i}")).unwrap_or_default(), found = format_counts(.offending), hint = ignore_hint(*ignore, .offending))]
    LabelOutOfRange {
        /// The mask file.
        path: PathBuf,
        /// The configured class count.
        classes: usize,
        /// The ignore id, if one is set.
        ignore: Option<u16>,
        /// Offending ids with their pixel counts, ascending by id.
        offending: Vec<(u16, u64)>,
    },
    /// The classes could not be inferred from a mask's ids (an id too large
    /// to be a class, or above the ignore id).
    #[error("{path}: {reason}")]
    ClassInference {
        /// The mask file.
        path: PathBuf,
        /// What is wrong with its ids.
        reason: String,
    },
    /// Pairing the prediction and annotation directories failed.
    #[error("{0}")]
    Pairing(String),
    /// A setting is inconsistent (e.g. a background id outside the class range).
    #[error("{0}")]
    Config(String),
    /// The run was interrupted (Ctrl-C, SIGTERM or SIGHUP); no output file was
    /// written.
    #[error("interrupted: no output file was written")]
    Interrupted,
    /// A saved file (CSV, JSON state) is malformed.
    #[error("{path}: {reason}")]
    Format {
        /// The file.
        path: PathBuf,
        /// What is wrong with it.
        reason: String,
    },
}

/// With no ignore id set, a hint naming the largest offending id as the
/// likely void label (255 in most datasets).
fn ignore_hint(ignore: Option<u16>, offending: &[(u16, u64)]) -> String {
    match (ignore, offending.last()) {
        (None, Some((id, _))) => {
            format!("; if {id} marks pixels to ignore (void, boundary), pass --ignore-index {id}")
        }
        _ => String::new(),
    }
}

fn format_counts(offending: &[(u16, u64)]) -> String {
    let shown: Vec<String> = offending
        .iter()
        .take(10)
        .map(|(id, n)| format!("id {id} ({n} px)"))
        .collect();
    let mut s = shown.join(", ");
    if offending.len() > 10 {
        s.push_str(&format!(", and {} more ids", offending.len() - 10));
    }
    s
}

impl Error {
    /// Wraps an I/O error with the path it concerns.
    pub fn io(path: impl Into<PathBuf>, source: std::io::Error) -> Self {
        Error::Io {
            path: path.into(),
            source,
        }
    }

    /// A decoding error for `path`.
    pub fn decode(path: impl Into<PathBuf>, reason: impl Into<String>) -> Self {
        Error::Decode {
            path: path.into(),
            reason: reason.into(),
        }
    }

    /// A malformed saved file.
    pub fn format(path: impl Into<PathBuf>, reason: impl Into<String>) -> Self {
        Error::Format {
            path: path.into(),
            reason: reason.into(),
        }
    }
}

/// The library's result type.
pub type Result<T, E = Error> = std::result::Result<T, E>;
