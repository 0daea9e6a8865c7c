//! Confusion matrices as `score --confusion` writes them, read back for
//! the heat map: rows are annotation classes, columns prediction classes
//! (plus, last, an `ignore:<id>` column when an ignore id is configured).
//!
//! CSV: a header `gt\pred,<column>,…`, then `<row>,<v>,…` per annotation
//! class; integers when not normalized, fractions when normalized (an empty
//! cell is an undefined fraction). JSON: `{"normalize": "none"|"gt"|"pred",
//! "rows": […], "columns": […], "matrix": [[number|null, …], …]}`; other keys
//! are ignored.

use std::path::Path;

use crate::error::{Error, Result};

/// How the cells of a confusion matrix were normalized.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Normalization {
    /// Pixel counts.
    None,
    /// Each row (annotation class) divided by its sum.
    Gt,
    /// Each column (prediction class) divided by its sum.
    Pred,
}

/// A confusion matrix read from a file.
#[derive(Debug, Clone, PartialEq)]
pub struct ConfusionTable {
    /// Annotation classes, top to bottom.
    pub rows: Vec<String>,
    /// Prediction classes, left to right (as many as `rows`, or one more
    /// named `ignore:<id>`).
    pub columns: Vec<String>,
    /// `rows.len()` rows of `columns.len()` cells; `None` where a
    /// normalized cell is undefined (its row or column sum is 0).
    pub cells: Vec<Vec<Option<f64>>>,
    /// Counts or fractions.
    pub normalization: Normalization,
}

impl ConfusionTable {
    /// The counts of a run's matrix, as `score --confusion` writes them:
    /// the class names, and the `ignore:<id>` column when there is an
    /// ignore id.
    pub fn from_matrix(
        m: &crate::metrics::ConfusionMatrix,
        classes: &crate::classes::ClassSet,
    ) -> Self {
        let rows = classes.names().to_vec();
        let mut columns = rows.clone();
        if let Some(i) = classes.ignore() {
            columns.push(format!("ignore:{i}"));
        }
        let cells = (0..m.classes())
            .map(|g| {
                m.row(g)[..columns.len()]
                    .iter()
                    .map(|&v| Some(v as f64))
                    .collect()
            })
            .collect();
        Self {
            rows,
            columns,
            cells,
            normalization: Normalization::None,
        }
    }

    /// Checks shape and values; `path` names the file in errors.
    fn checked(self, path: &Path) -> Result<Self> {
        let bad = |m: String| Error::format(path, m);
        let (k, c) = (self.rows.len(), self.columns.len());
        if k == 0 {
            return Err(bad(
                "no rows: a confusion matrix needs at least one class".into()
            ));
        }
        let ignore_column = c == k + 1 && self.columns[k].starts_with("ignore:");
        if c != k && !ignore_column {
            return Err(bad(format!(
                "{k} annotation rows but {c} prediction columns: expected {k}, or {} with a last `ignore:<id>` column",
                k + 1
            )));
        }
        if self.cells.len() != k {
            return Err(bad(format!(
                "{} matrix rows for {k} row names",
                self.cells.len()
            )));
        }
        for (i, row) in self.cells.iter().enumerate() {
            let name = &self.rows[i];
            if row.len() != c {
                return Err(bad(format!(
                    "row {name:?} has {} cells for {c} columns",
                    row.len()
                )));
            }
            for (j, v) in row.iter().enumerate() {
                let at = || format!("row {name:?}, column {:?}", self.columns[j]);
                match (self.normalization, v) {
                    (Normalization::None, None) => {
                        return Err(bad(format!(
                            "{}: an empty cell in a matrix of counts",
                            at()
                        )));
                    }
                    (_, Some(x)) if !x.is_finite() || *x < 0.0 => {
                        return Err(bad(format!("{}: {x} is negative or not finite", at())));
                    }
                    (Normalization::None, Some(x)) if x.fract() != 0.0 => {
                        return Err(bad(format!("{}: {x} is not a whole count", at())));
                    }
                    (Normalization::Gt | Normalization::Pred, Some(x)) if *x > 1.0 + 1e-9 => {
                        return Err(bad(format!(
                            "{}: {x} is not a fraction in [0, 1] (the matrix is normalized)",
                            at()
                        )));
                    }
                    _ => {}
                }
            }
        }
        Ok(self)
    }

    /// The largest value (0 when none is defined).
    pub fn max(&self) -> f64 {
        self.cells
            .iter()
            .flatten()
            .flatten()
            .fold(0.0, |a, &b| a.max(b))
    }
}

/// Reads a confusion matrix from a `.json` file or a CSV (any other name),
/// refusing ragged rows, non-numeric or negative cells, fractional counts
/// and size mismatches, with the file named.
pub fn read_confusion(path: &Path) -> Result<ConfusionTable> {
    let text = crate::io::read_text_limited(path, 256 << 20)?;
    let is_json = path
        .extension()
        .is_some_and(|e| e.eq_ignore_ascii_case("json"))
        || text.trim_start().starts_with('{');
    let table = if is_json {
        parse_json(path, &text)?
    } else {
        parse_csv(path, &text)?
    };
    table.checked(path)
}

fn parse_json(path: &Path, text: &str) -> Result<ConfusionTable> {
    #[derive(serde::Deserialize)]
    struct Doc {
        normalize: String,
        rows: Vec<String>,
        columns: Vec<String>,
        matrix: Vec<Vec<Option<f64>>>,
    }
    let doc: Doc = serde_json::from_str(text).map_err(|e| {
        Error::format(
            path,
            format!("not a confusion matrix JSON (`normalize`, `rows`, `columns`, `matrix`): {e}"),
        )
    })?;
    let normalization = match doc.normalize.as_str() {
        "none" => Normalization::None,
        "gt" => Normalization::Gt,
        "pred" => Normalization::Pred,
        other => {
            return Err(Error::format(
                path,
                format!("normalize is {other:?}; expected \"none\", \"gt\" or \"pred\""),
            ));
        }
    };
    Ok(ConfusionTable {
        rows: doc.rows,
        columns: doc.columns,
        cells: doc.matrix,
        normalization,
    })
}

fn parse_csv(path: &Path, text: &str) -> Result<ConfusionTable> {
    let mut reader = csv::ReaderBuilder::new()
        .has_headers(false)
        .flexible(true)
        .trim(csv::Trim::All)
        .from_reader(text.as_bytes());
    let mut records = reader.records();
    let csv_err = |e| crate::text::csv_error(path, e);
    let header = match records.next() {
        Some(h) => h.map_err(csv_err)?,
        None => return Err(Error::format(path, "empty file: no header row")),
    };
    if header.get(0) != Some("gt\\pred") {
        return Err(Error::format(
            path,
            format!(
                "the header starts with {:?}; a confusion CSV starts with `gt\\pred`",
                header.get(0).unwrap_or("")
            ),
        ));
    }
    let columns: Vec<String> = header
        .iter()
        .skip(1)
        .map(|c| crate::report::cell_text(c).to_string())
        .collect();
    let (mut rows, mut cells) = (Vec::new(), Vec::new());
    let mut fractional = false;
    for (i, rec) in records.enumerate() {
        let r = rec.map_err(csv_err)?;
        let line = i + 2;
        if r.len() != columns.len() + 1 {
            return Err(Error::format(
                path,
                format!(
                    "line {line}: {} cells, but the header has {} (a row name and {} values)",
                    r.len(),
                    columns.len() + 1,
                    columns.len()
                ),
            ));
        }
        rows.push(crate::report::cell_text(r.get(0).unwrap_or("")).to_string());
        let mut row = Vec::with_capacity(columns.len());
        for (j, cell) in r.iter().skip(1).enumerate() {
            if cell.is_empty() {
                fractional = true;
                row.push(None);
                continue;
            }
            let v: f64 = cell.parse().map_err(|_| {
                Error::format(
                    path,
                    format!(
                        "line {line}, column {:?}: {cell:?} is not a number",
                        columns[j]
                    ),
                )
            })?;
            fractional |= cell.contains(['.', 'e', 'E']);
            row.push(Some(v));
        }
        cells.push(row);
    }
    // Counts are written as integers; a fraction or an empty (undefined)
    // cell means the matrix was normalized. The CSV does not say by what:
    // columns summing to 1 (and rows not) mean by prediction.
    let normalization = if !fractional {
        Normalization::None
    } else if sums_to_one(&cells, false) && !sums_to_one(&cells, true) {
        Normalization::Pred
    } else {
        Normalization::Gt
    };
    Ok(ConfusionTable {
        rows,
        columns,
        cells,
        normalization,
    })
}

/// Whether every row (or column) with a defined cell sums to 1.
fn sums_to_one(cells: &[Vec<Option<f64>>], rows: bool) -> bool {
    let n = if rows {
        cells.len()
    } else {
        cells.iter().map(Vec::len).max().unwrap_or(0)
    };
    (0..n).all(|k| {
        let line: Vec<f64> = if rows {
            cells[k].iter().flatten().copied().collect()
        } else {
            cells
                .iter()
                .filter_map(|r| r.get(k).copied().flatten())
                .collect()
        };
        line.is_empty() || (line.iter().sum::<f64>() - 1.0).abs() < 1e-6
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn csv(text: &str) -> Result<ConfusionTable> {
        let d = tempfile::tempdir().unwrap();
        let p = d.path().join("cm.csv");
        std::fs::write(&p, text).unwrap();
        read_confusion(&p)
    }

    #[test]
    fn reads_counts_with_an_ignore_column() {
        let t = csv("gt\\pred,bg,grasp,ignore:255\nbg,90,3,1\ngrasp,4,20,0\n").unwrap();
        assert_eq!(t.rows, ["bg", "grasp"]);
        assert_eq!(t.columns, ["bg", "grasp", "ignore:255"]);
        assert_eq!(t.cells[1], [Some(4.0), Some(20.0), Some(0.0)]);
        assert_eq!(t.normalization, Normalization::None);
        assert_eq!(t.max(), 90.0);
    }

    #[test]
    fn empty_cells_are_undefined_fractions() {
        let t = csv("gt\\pred,a,b\na,0.75,0.25\nb,,\n").unwrap();
        assert_eq!(t.normalization, Normalization::Gt);
        assert_eq!(t.cells[1], [None, None]);
        // Columns summing to 1: normalized by prediction.
        let t = csv("gt\\pred,a,b\na,0.75,0.5\nb,0.25,0.5\n").unwrap();
        assert_eq!(t.normalization, Normalization::Pred);
    }

    #[test]
    fn bad_files_name_the_file_and_the_fault() {
        let cases = [
            ("gt\\pred,a,b\na,1,2\nb,3\n", "line 3: 2 cells"),
            ("gt\\pred,a,b\na,1,x\nb,3,4\n", "\"x\" is not a number"),
            ("gt\\pred,a,b\na,1,-2\nb,3,4\n", "negative"),
            (
                "gt\\pred,a,b,c\na,1,2,3\nb,3,4,5\n",
                "2 annotation rows but 3",
            ),
            ("gt\\pred,a,b\na,0.5,1.5\nb,0,1\n", "not a fraction"),
            ("class,a\na,1\n", "starts with `gt\\pred`"),
        ];
        for (text, wanted) in cases {
            let e = csv(text).unwrap_err().to_string();
            assert!(e.contains("cm.csv") && e.contains(wanted), "{text:?}: {e}");
        }
    }

    #[test]
    fn reads_json_and_ignores_other_keys() {
        let d = tempfile::tempdir().unwrap();
        let p = d.path().join("cm.json");
        std::fs::write(
            &p,
            r#"{"normalize":"pred","rows":["a","b"],"columns":["a","b"],"matrix":[[1.0,null],[0,0.5]],"classes":2}"#,
        )
        .unwrap();
        let t = read_confusion(&p).unwrap();
        assert_eq!(t.normalization, Normalization::Pred);
        assert_eq!(t.cells[0], [Some(1.0), None]);
        std::fs::write(
            &p,
            r#"{"normalize":"none","rows":["a"],"columns":["a"],"matrix":[[1,2]]}"#,
        )
        .unwrap();
        let e = read_confusion(&p).unwrap_err().to_string();
        assert!(
            e.contains("cm.json") && e.contains("2 cells for 1 columns"),
            "{e}"
        );
    }
}
