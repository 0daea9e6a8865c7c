//! `--confusion FILE --confusion-normalize`: the full confusion matrix of a
//! run (`score`, `merge`), as CSV or JSON chosen by the file's extension.

use std::path::{Path, PathBuf};

use clap::{Args, ValueEnum};

use affmetrics::ClassSet;
use affmetrics::metrics::{ConfusionMatrix, Normalize};
use affmetrics::run::{ConfusionForm, Spelling};

use super::common::{CliError, is_stdout, usage};

/// How the written matrix is scaled.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum NormalizeArg {
    /// Pixel counts.
    None,
    /// Each row divided by its sum (share of the annotated class).
    Gt,
    /// Each column divided by its sum (share of the predicted class).
    Pred,
}

impl From<NormalizeArg> for Normalize {
    fn from(n: NormalizeArg) -> Self {
        match n {
            NormalizeArg::None => Normalize::None,
            NormalizeArg::Gt => Normalize::Gt,
            NormalizeArg::Pred => Normalize::Pred,
        }
    }
}

/// `--confusion` and `--confusion-normalize`.
#[derive(Debug, Clone, Args)]
pub struct ConfusionArgs {
    /// Write the confusion matrix to FILE (`.csv` or `.json`; `-`: CSV on
    /// standard output in place of the table). Rows are annotated classes,
    /// columns predicted classes, plus `ignore:ID` (annotated pixels
    /// predicted as the ignore id) when there is an ignore id; pixels
    /// annotated with the ignore id count nowhere.
    #[arg(long, value_name = "FILE.csv|FILE.json")]
    pub confusion: Option<PathBuf>,
    /// Scale the written matrix: `none` (counts), `gt` (rows sum to 1:
    /// the diagonal is the recall), `pred` (columns sum to 1: precision).
    #[arg(long, value_enum, default_value_t = NormalizeArg::None, requires = "confusion")]
    pub confusion_normalize: NormalizeArg,
}

impl ConfusionArgs {
    /// Checks the file name's extension (before any work).
    pub fn check(&self) -> Result<(), CliError> {
        match &self.confusion {
            Some(p) => form(p).map(|_| ()),
            None => Ok(()),
        }
    }

    /// The document for `m`, if `--confusion` was given.
    pub fn render(
        &self,
        m: &ConfusionMatrix,
        classes: &ClassSet,
    ) -> Result<Option<Vec<u8>>, CliError> {
        let Some(p) = &self.confusion else {
            return Ok(None);
        };
        let text = form(p)?.render(m, classes, self.confusion_normalize.into());
        Ok(Some(text.into_bytes()))
    }
}

/// The form of `p`: CSV on standard output for `-`, else by extension.
fn form(p: &Path) -> Result<ConfusionForm, CliError> {
    if is_stdout(p) {
        return Ok(ConfusionForm::Csv);
    }
    ConfusionForm::of_path(p)
        .map_err(|e| usage(e.message(Spelling::Flags) + " (or - for CSV on standard output)"))
}
