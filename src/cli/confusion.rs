//! `--confusion FILE --confusion-normalize`: the full confusion matrix of a
//! run (`score`, `merge`), as CSV or JSON chosen by the file's extension.

use std::path::{Path, PathBuf};

use clap::{Args, ValueEnum};

use affmetrics::ClassSet;
use affmetrics::metrics::{ConfusionMatrix, Normalize};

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

/// The two file forms.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Form {
    Csv,
    Json,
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
        let how = self.confusion_normalize.into();
        let text = match form(p)? {
            Form::Csv => affmetrics::report::confusion_csv(m, classes, how),
            Form::Json => {
                let mut t = serde_json::to_string_pretty(&affmetrics::report::confusion_json(
                    m, classes, how,
                ))
                .map_err(|e| CliError::Data(e.into()))?;
                t.push('\n');
                t
            }
        };
        Ok(Some(text.into_bytes()))
    }
}

fn form(p: &Path) -> Result<Form, CliError> {
    if is_stdout(p) {
        return Ok(Form::Csv);
    }
    match p
        .extension()
        .and_then(|e| e.to_str())
        .map(str::to_ascii_lowercase)
        .as_deref()
    {
        Some("csv") => Ok(Form::Csv),
        Some("json") => Ok(Form::Json),
        _ => Err(usage(format!(
            "--confusion {}: name a .csv or .json file (or - for CSV on standard output)",
            p.display()
        ))),
    }
}
