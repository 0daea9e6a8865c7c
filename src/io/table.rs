//! Reading back the small CSV tables the tool writes (occupancy, bins):
//! a header and rows of cells, bounded in line length like every reader.

use std::path::Path;

use crate::error::{Error, Result};

/// A CSV file read whole: its header and its rows, cells trimmed.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct CsvTable {
    /// The header cells.
    pub(crate) header: Vec<String>,
    /// The rows, in file order (row `i` is on line `i + 2`).
    pub(crate) rows: Vec<Vec<String>>,
}

impl CsvTable {
    /// Reads `path`; errors name the file and the line.
    pub(crate) fn read(path: &Path) -> Result<Self> {
        let file = std::fs::File::open(path).map_err(|e| Error::io(path, e))?;
        let mut r = csv::ReaderBuilder::new()
            .trim(csv::Trim::All)
            .from_reader(super::LineLimited::new(file, super::MAX_CSV_LINE));
        let header = r
            .headers()
            .map_err(|e| crate::text::csv_error(path, e))?
            .iter()
            .map(|c| crate::text::cell_text(c).to_string())
            .collect();
        let rows = r
            .records()
            .map(|rec| {
                rec.map(|r| {
                    r.iter()
                        .map(|c| crate::text::cell_text(c).to_string())
                        .collect()
                })
                .map_err(|e| crate::text::csv_error(path, e))
            })
            .collect::<Result<_>>()?;
        Ok(Self { header, rows })
    }

    /// The index of the column named `name`.
    pub(crate) fn column(&self, name: &str) -> Option<usize> {
        self.header.iter().position(|h| h == name)
    }

    /// The cell of row `row` in column `col` (empty when the row is short).
    pub(crate) fn cell(&self, row: usize, col: usize) -> &str {
        self.rows[row].get(col).map_or("", String::as_str)
    }
}

/// Parses the finite number `s` of row `row` of `path`.
pub(crate) fn table_number(path: &Path, row: usize, s: &str) -> Result<f64> {
    s.parse::<f64>()
        .ok()
        .filter(|v| v.is_finite())
        .ok_or_else(|| Error::format(path, format!("line {}: {s:?} is not a number", row + 2)))
}

/// A temporary file holding `text` (for the readers' tests).
#[cfg(test)]
pub(crate) fn text_file(text: &str) -> tempfile::NamedTempFile {
    let f = tempfile::NamedTempFile::new().expect("a temporary file");
    std::fs::write(f.path(), text).expect("writing a temporary file");
    f
}
