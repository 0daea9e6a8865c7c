//! The pieces the subcommands share, gathered under one name: the error
//! type, option groups and their values, outputs, thread pools and
//! progress. Each lives in its own module; this one only hands them on.

pub use super::class_args::ClassArgs;
pub use super::error::{CliError, named, usage};
pub use super::output::{OutputPlan, OutputSink};
pub use super::paths::is_stdout;
pub use super::paths::{check_inputs_exist, overlap, resolved};
pub use super::progress::{progress_bar, thread_pool};
pub use super::run_args::*;
pub use super::signals::check_interrupt;
pub use super::values::*;
