//! The command line's error type and the exit codes it maps to (1: bad
//! data or a failed read or write; 2: arguments that do not fit; 130/143:
//! interrupted).

use super::signals::interrupt_exit_code;

/// An error of the command line, with the exit code it maps to.
#[derive(Debug)]
pub enum CliError {
    /// Bad input data or a failed read/write: exit code 1.
    Data(anyhow::Error),
    /// Arguments that do not fit together: exit code 2.
    Usage(String),
}

impl CliError {
    /// The process exit code.
    pub fn exit_code(&self) -> u8 {
        match self {
            CliError::Data(e)
                if matches!(
                    e.downcast_ref::<affmetrics::Error>(),
                    Some(affmetrics::Error::Interrupted)
                ) =>
            {
                interrupt_exit_code()
            }
            CliError::Data(_) => 1,
            CliError::Usage(_) => 2,
        }
    }
}

impl std::fmt::Display for CliError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            // Library errors say everything in their own message (path and
            // cause), so the chain of sources is not repeated.
            CliError::Data(e) => write!(f, "{e}"),
            CliError::Usage(s) => write!(f, "{s}"),
        }
    }
}

impl From<affmetrics::Error> for CliError {
    fn from(e: affmetrics::Error) -> Self {
        CliError::Data(e.into())
    }
}

impl From<anyhow::Error> for CliError {
    fn from(e: anyhow::Error) -> Self {
        CliError::Data(e)
    }
}

/// A usage error.
pub fn usage(msg: impl Into<String>) -> CliError {
    CliError::Usage(msg.into())
}

/// A per-image writer's I/O error, with the file it was writing named.
pub fn named(e: affmetrics::Error, path: &std::path::Path) -> affmetrics::Error {
    match e {
        affmetrics::Error::Io { source, .. } => affmetrics::Error::io(path, source),
        other => other,
    }
}
