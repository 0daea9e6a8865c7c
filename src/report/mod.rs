//! Renderers: the summary as a terminal table, Markdown, CSV or JSON, and the
//! per-image records as the tidy long CSV or the legacy wide CSV.

mod bins;
mod compare;
mod confusion;
mod csv_doc;
mod json;

mod occupancy;
mod significance;
mod table;

pub use crate::text::latex_escape;
#[doc(hidden)]
pub use crate::text::percent;
pub use crate::text::python_float;
pub(crate) use crate::text::{cell_text, safe_cell};
pub use bins::{BinMeans, read_bin_means};
pub use bins::{bins_csv, bins_json, bins_table};
pub use compare::{compare_csv, compare_json, compare_latex, compare_markdown, compare_text};
pub use confusion::{confusion_csv, confusion_json};
pub use csv_doc::{CsvDoc, cell as csv_cell_of};
pub use json::{RunInfo, summary_json};
pub use occupancy::{occupancy_json, occupancy_table};

#[doc(hidden)]
pub use significance::significance_rows;
pub use significance::{
    RunComparison, RunLabel, correct_significance, significance_csv, significance_json,
    significance_text,
};
pub use table::column_widths;
pub use table::render_csv;

use crate::summary::Summary;

/// How the summary is printed.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Format {
    /// An aligned plain-text table (percent, two decimals).
    #[default]
    Table,
    /// A GitHub-flavoured Markdown table (percent, two decimals).
    Markdown,
    /// Machine-readable CSV (fractions, full precision, empty = undefined).
    Csv,
    /// The JSON summary document (fractions, `null` = undefined).
    Json,
}

/// Which averages the table renderers show (`--average`).
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub enum Average {
    /// Dataset-level values (counts summed over images, then divided).
    #[default]
    Dataset,
    /// The means of per-image values over the images where each is defined.
    Images,
    /// Both: the dataset table, then the image-averaged one.
    Both,
}

/// What the table renderers show.
#[derive(Debug, Clone, Copy, Default)]
pub struct TableOptions {
    /// Include the background class as a row (it never counts in the mean).
    pub show_background: bool,
    /// Which averages to show (the image averages need a summary that
    /// holds them; see [`Summary::over_images`](crate::summary::Summary::over_images)).
    pub average: Average,
}

/// Renders `summary` in `format`. `info` supplies the JSON document's
/// provenance fields.
pub fn render(summary: &Summary, format: Format, opts: TableOptions, info: &RunInfo) -> String {
    let view = summary.over_images();
    let tables = |one: fn(&Summary, TableOptions, bool) -> String| match (opts.average, &view) {
        (Average::Images, Some(v)) => one(v, opts, true),
        (Average::Both, Some(v)) => format!(
            "{}\nmean over images:\n{}",
            one(summary, opts, false),
            one(v, opts, true)
        ),
        _ => one(summary, opts, false),
    };
    match format {
        Format::Table => tables(table::render_table),
        Format::Markdown => tables(table::render_markdown),
        Format::Csv => render_csv(summary),
        Format::Json => {
            let mut s = serde_json::to_string_pretty(&summary_json(summary, info))
                .unwrap_or_else(|e| format!("{{\"error\": \"{e}\"}}"));
            s.push('\n');
            s
        }
    }
}
