//! The confusion matrix as CSV or JSON (docs/metrics.md §1.4): rows are the
//! annotated classes, columns the predicted classes, plus a last column
//! `ignore:<id>` (pixels predicted as the ignore id) when the run has one.

use serde_json::{Value, json};

use super::csv_doc::{CsvDoc, cell};
use crate::classes::ClassSet;
use crate::metrics::{ConfusionMatrix, Normalize};

/// The column names: the classes, then `ignore:<id>` if there is an ignore id.
fn columns(classes: &ClassSet) -> Vec<String> {
    let mut cols = classes.names().to_vec();
    if let Some(i) = classes.ignore() {
        cols.push(format!("ignore:{i}"));
    }
    cols
}

/// The rows of values shown: without an ignore id the ignore column (always
/// 0 then) is left out.
fn values(m: &ConfusionMatrix, classes: &ClassSet, how: Normalize) -> Vec<Vec<Option<f64>>> {
    let mut rows = m.normalized(how);
    if classes.ignore().is_none() {
        for r in &mut rows {
            r.pop();
        }
    }
    rows
}

/// The matrix as CSV: a header `gt\pred,<column names>`, then one row per
/// annotated class, its name first; counts as integers, shares at full
/// precision, an empty cell where a share is undefined. No totals.
///
/// ```
/// use ndarray::array;
/// let classes = affmetrics::ClassSet::named(vec!["bg".into(), "cup".into()]).unwrap();
/// let gt = array![[0u16, 1], [1, 1]];
/// let pred = array![[0u16, 0], [1, 1]];
/// let m = affmetrics::metrics::confusion_matrix(pred.view(), gt.view(), 2, None).unwrap();
/// let csv = affmetrics::report::confusion_csv(&m, &classes, affmetrics::metrics::Normalize::None);
/// assert_eq!(csv, "gt\\pred,bg,cup\nbg,1,0\ncup,1,2\n");
/// ```
pub fn confusion_csv(m: &ConfusionMatrix, classes: &ClassSet, how: Normalize) -> String {
    let mut doc = CsvDoc::new(std::iter::once("gt\\pred".to_string()).chain(columns(classes)));
    let width = columns(classes).len();
    for (g, row) in values(m, classes, how).into_iter().enumerate() {
        let cells: Vec<String> = match how {
            // Counts print as the exact integers, not through a float.
            Normalize::None => m.row(g)[..width].iter().map(u64::to_string).collect(),
            _ => row.into_iter().map(cell).collect(),
        };
        doc.row(std::iter::once(classes.name(g).to_string()).chain(cells));
    }
    doc.finish()
}

/// The matrix as JSON: `{"normalize", "rows", "columns", "matrix"}`, the
/// matrix a list of rows (`null` where a share is undefined).
pub fn confusion_json(m: &ConfusionMatrix, classes: &ClassSet, how: Normalize) -> Value {
    let cols = columns(classes);
    let matrix: Vec<Value> = match how {
        Normalize::None => (0..m.classes())
            .map(|g| json!(m.row(g)[..cols.len()]))
            .collect(),
        _ => values(m, classes, how)
            .into_iter()
            .map(|r| json!(r))
            .collect(),
    };
    json!({
        "normalize": how.as_str(),
        "rows": classes.names(),
        "columns": cols,
        "matrix": matrix,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_ignore_column_and_shares() {
        let classes = ClassSet::named(vec!["a".into(), "b,c".into()])
            .unwrap()
            .with_ignore(Some(255))
            .unwrap();
        // Row a: 3 a, 1 b, 0 ignore; row b: 0, 0, 2 predicted as 255.
        let m = ConfusionMatrix::from_cells(2, vec![3, 1, 0, 0, 0, 2]).unwrap();
        assert_eq!(
            confusion_csv(&m, &classes, Normalize::None),
            "gt\\pred,a,\"b,c\",ignore:255\na,3,1,0\n\"b,c\",0,0,2\n"
        );
        assert_eq!(
            confusion_csv(&m, &classes, Normalize::Pred),
            "gt\\pred,a,\"b,c\",ignore:255\na,1,1,0\n\"b,c\",0,0,1\n"
        );
        let j = confusion_json(&m, &classes, Normalize::Gt);
        assert_eq!(j["columns"], json!(["a", "b,c", "ignore:255"]));
        assert_eq!(j["matrix"], json!([[0.75, 0.25, 0.0], [0.0, 0.0, 1.0]]));
        let empty = ConfusionMatrix::new(2);
        let j = confusion_json(&empty, &classes, Normalize::Gt);
        assert_eq!(j["matrix"], json!([[null, null, null], [null, null, null]]));
    }
}
