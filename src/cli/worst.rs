//! `--worst K` of `score` and `aggregate`: the K worst images per class and
//! overall, printed after the table and saved in the JSON as `worst`.

use clap::Args;

use affmetrics::summary::MetricSet;
use affmetrics::{ClassSet, WorstImages};

use super::common::{CliError, FormatArg, usage};

/// The most images a worst list may hold.
pub const MAX_WORST: usize = 100_000;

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
            Some(k) if !(1..=MAX_WORST).contains(&k) => Err(usage(format!(
                "--worst {k}: give a number of images between 1 and {MAX_WORST}"
            ))),
            _ => Ok(()),
        }
    }

    /// The collector, or `None` without `--worst`.
    pub fn collector(
        &self,
        classes: &ClassSet,
        metrics: MetricSet,
    ) -> Result<Option<WorstImages>, CliError> {
        self.check()?;
        let Some(k) = self.worst else { return Ok(None) };
        if !(metrics.jaccard || metrics.fwb) {
            return Err(usage(
                "--worst ranks images by IoU or F-beta: it needs --metrics jaccard, fwb or all",
            ));
        }
        Ok(Some(WorstImages::new(classes, metrics, k)))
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
