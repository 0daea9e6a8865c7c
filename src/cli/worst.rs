//! `--worst K` of `score` and `aggregate`: the K worst images per class and
//! overall, printed after the table and saved in the JSON as `worst`.

use clap::Args;

use affmetrics::run::{OptionError, Spelling};
use affmetrics::summary::MetricSet;
use affmetrics::{ClassSet, RunRequest, WorstImages};

use super::common::{CliError, FormatArg, usage};

pub use affmetrics::run::MAX_WORST;

/// `--worst K`.
#[derive(Debug, Clone, Args)]
pub struct WorstArgs {
    /// Also list, per class and overall, the K images with the lowest
    /// per-image IoU (and F-beta when computed) among the images where the
    /// class is annotated or predicted, with their counts; ties by key.
    /// Printed after the table, saved in the JSON as `worst`.
    #[arg(long, value_name = "K")]
    pub worst: Option<usize>,
}

impl WorstArgs {
    /// Checks K (1 to [`MAX_WORST`]) before any file is read.
    pub fn check(&self) -> Result<(), CliError> {
        match self.worst {
            Some(k) if !(1..=MAX_WORST).contains(&k) => Err(usage(
                OptionError::WorstOutOfRange(k).message(Spelling::Flags),
            )),
            _ => Ok(()),
        }
    }

    /// The collector, or `None` without `--worst` (K checked by the
    /// library: 1 to [`MAX_WORST`], and a measure to rank by).
    pub fn collector(
        &self,
        classes: &ClassSet,
        metrics: MetricSet,
    ) -> Result<Option<WorstImages>, CliError> {
        let request = RunRequest {
            metrics,
            worst: self.worst,
            ..RunRequest::new("", "", classes.clone())
        };
        request
            .worst_images()
            .map_err(|e| usage(e.message(Spelling::Flags)))
    }
}

/// The lists printed after the table (only for `--format
/// table|markdown`; empty otherwise).
pub fn worst_text(worst: &WorstImages, format: FormatArg) -> String {
    match format {
        FormatArg::Table | FormatArg::Markdown => worst.render_text(),
        _ => String::new(),
    }
}
