//! The pieces the subcommands share, gathered under one name: the error
//! type, option groups and their values, outputs, thread pools and
//! progress. Each lives in its own module; this one only hands them on.

pub use super::class_args::ClassArgs;
pub use super::error::{CliError, named, usage};
pub use super::output::{
    OutputPlan, OutputSink, Outputs, is_stdout, json_file, new_output, split_outputs,
    write_outputs, write_summary_outputs,
};
pub use super::paths::{
    Overlap, check_inputs_exist, check_outputs, input_reach, overlap, resolved,
};
pub use super::progress::{progress_bar, thread_pool};
pub use super::run_args::*;
pub use super::signals::check_interrupt;
pub use super::values::*;
