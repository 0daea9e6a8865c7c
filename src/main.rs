//! The `affmetrics` binary: the command line, a client of the library's
//! public API (it reaches nothing `affmetrics::` does not export).

use std::process::ExitCode;

// Its doc comments are `--help` text (clap), not rustdoc.
#[allow(rustdoc::invalid_html_tags, rustdoc::broken_intra_doc_links)]
mod cli;

fn main() -> ExitCode {
    cli::main()
}
