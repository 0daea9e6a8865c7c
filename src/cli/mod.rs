//! The command line: clap definitions and one small module per subcommand.
//! No maths lives here: each subcommand parses, calls the library, renders.

/// Diagnostics on standard error are best-effort: std's `eprintln!` panics
/// when stderr cannot be written (`2> /dev/full`, a closed terminal), which
/// would abort with exit 101 a run whose outputs are fine. This one, in
/// scope in every subcommand module below, drops the line instead.
macro_rules! eprintln {
    ($($arg:tt)*) => {{
        use std::io::Write as _;
        let _ = writeln!(std::io::stderr(), $($arg)*);
    }};
}

mod aggregate;
mod class_args;
mod common;
mod compare;
mod confusion;
mod error;
mod figure;
mod groups;
mod labels;
mod merge;
mod occupancy;
mod output;
mod overlay;
mod paths;
mod plot;
mod plot_series;
mod plot_sod;
mod progress;
mod report;
mod rescale;
mod run_args;
mod score;
mod shell;
mod signals;
mod significance;
mod sod;
mod sod_merge;
mod sweep;
mod values;
mod worst;

use clap::{Parser, Subcommand};

pub use common::CliError;

/// Exact, fast evaluation of segmentation masks.
///
/// affmetrics scores folders of predicted label masks against annotations
/// with the measures segmentation papers report: per-class Jaccard index
/// (IoU), precision, recall, Dice, and the weighted F-beta measure.
#[derive(Debug, Parser)]
#[command(name = "affmetrics", version, about, long_about = None)]
#[command(
    after_help = "Examples:\n  affmetrics score preds/ gt/ --preset umd\n  affmetrics score preds/ gt/ --classes 8 --per-image per_image.csv \\\n      --json summary.json\n\nRun `affmetrics <command> --help` for the options of each command."
)]
pub struct Cli {
    /// The command to run.
    #[command(subcommand)]
    pub command: Command,
}

/// The subcommands.
#[derive(Debug, Subcommand)]
pub enum Command {
    /// Score predicted masks against annotations (J, P, R, Dice per class).
    Score(Box<score::ScoreArgs>),
    /// Recompute the summary from saved per-image CSVs (ours or the legacy layout).
    Aggregate(aggregate::AggregateArgs),
    /// Compare models across test sets in one paper-style table.
    Compare(compare::CompareArgs),
    /// Score models on rescaled test sets and tabulate a measure against scale.
    Sweep(sweep::SweepArgs),
    /// Draw a figure: occupancy box plots, scale curves, per-class bars,
    /// confusion heat maps (PNG, SVG or pgfplots .tex).
    Plot(plot::PlotArgs),
    /// Merge the partial states of sharded runs (`score --shard K/N --save-state`).
    Merge(merge::MergeArgs),
    // The doc comments of these three live on their argument structs (first
    // line: the summary; the rest: `--help`).
    Rescale(rescale::RescaleArgs),
    Occupancy(occupancy::OccupancyArgs),
    Significance(significance::SignificanceArgs),
    // These two also document themselves on their argument structs.
    Overlay(overlay::OverlayArgs),
    Report(report::ReportArgs),
    // These two document themselves on their argument structs.
    Sod(Box<sod::SodArgs>),
    SodMerge(sod_merge::SodMergeArgs),
    /// Print a shell completion script (bash, zsh, fish, powershell, elvish).
    Completions(shell::CompletionsArgs),
    /// Print the man page of affmetrics or of one of its commands (roff).
    Man(shell::ManArgs),
}

/// Parses the process arguments, runs the command and maps its error to
/// the exit code documented in the README (`error: …` on stderr).
pub fn main() -> std::process::ExitCode {
    let args = Cli::parse();
    match run(args) {
        Ok(()) => std::process::ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {e}");
            std::process::ExitCode::from(e.exit_code())
        }
    }
}

/// Runs the parsed command line.
pub fn run(cli: Cli) -> Result<(), CliError> {
    signals::install_interrupt_handler();
    match cli.command {
        Command::Score(args) => score::run(*args),
        Command::Aggregate(args) => aggregate::run(args),
        Command::Merge(args) => merge::run(args),
        Command::Compare(args) => compare::run(args),
        Command::Sweep(args) => sweep::run(args),
        Command::Plot(args) => plot::run(args),
        Command::Rescale(args) => rescale::run(args),
        Command::Occupancy(args) => occupancy::run(args),
        Command::Significance(args) => significance::run(args),
        Command::Overlay(args) => overlay::run(args),
        Command::Report(args) => report::run(args),
        Command::Sod(args) => sod::run(*args),
        Command::SodMerge(args) => sod_merge::run(args),
        Command::Completions(args) => shell::completions(args),
        Command::Man(args) => shell::man(args),
    }
}
