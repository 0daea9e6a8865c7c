//! The full confusion matrix: pixel counts by (annotated class, predicted
//! class), summed over any number of images (docs/metrics.md §1.4).
//!
//! Row `g` holds the pixels annotated `g`; column `p < classes` those
//! predicted `p`, and one last column those predicted as the ignore id.
//! Pixels annotated with the ignore id count nowhere, as in every other
//! measure. The per-class counts follow from it: `TP_c = M[c][c]`,
//! `FN_c = Σ_p M[c][p] − TP_c` (the ignore column included),
//! `FP_c = Σ_g M[g][c] − TP_c`.

use serde::{Deserialize, Serialize};

use super::counts::ClassCounts;
use super::errors::MeasureError;

/// Pixel counts by annotated class (rows) and predicted class (columns, the
/// last one the ignore id), mergeable like [`Confusion`](crate::metrics::Confusion).
///
/// ```
/// use ndarray::array;
/// let gt   = array![[0u16, 1, 1], [0, 2, 255]];
/// let pred = array![[0u16, 1, 0], [255, 2, 2]];
/// let m = affmetrics::metrics::confusion_matrix(pred.view(), gt.view(), 3, Some(255)).unwrap();
/// assert_eq!(m.get(1, 0), 1); // one pixel of class 1 predicted as 0
/// assert_eq!(m.ignored_prediction(0), 1); // one pixel of class 0 predicted as 255
/// assert_eq!(m.row(2), &[0, 0, 1, 0]); // the annotated-255 pixel counts nowhere
/// ```
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
#[serde(try_from = "MatrixFields")]
pub struct ConfusionMatrix {
    classes: usize,
    cells: Vec<u64>,
}

#[derive(Deserialize)]
struct MatrixFields {
    classes: usize,
    cells: Vec<u64>,
}

impl TryFrom<MatrixFields> for ConfusionMatrix {
    type Error = String;
    fn try_from(f: MatrixFields) -> Result<Self, String> {
        let n = f.cells.len();
        ConfusionMatrix::from_cells(f.classes, f.cells).ok_or_else(|| {
            format!(
                "a confusion matrix of {} classes has {} × {} cells, not {n}",
                f.classes,
                f.classes,
                f.classes.saturating_add(1)
            )
        })
    }
}

/// How [`ConfusionMatrix::normalized`] scales the counts.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub enum Normalize {
    /// Raw pixel counts.
    #[default]
    None,
    /// Each row divided by its sum: the share of class `g`'s annotated
    /// pixels predicted as each class (the diagonal is the recall).
    Gt,
    /// Each column divided by its sum: the share of class `p`'s predicted
    /// pixels annotated as each class (the diagonal is the precision).
    Pred,
}

impl Normalize {
    /// `none`, `gt` or `pred`.
    pub fn as_str(self) -> &'static str {
        match self {
            Normalize::None => "none",
            Normalize::Gt => "gt",
            Normalize::Pred => "pred",
        }
    }
}

impl ConfusionMatrix {
    /// An all-zero matrix of `classes` classes.
    pub fn new(classes: usize) -> Self {
        Self {
            classes,
            cells: vec![0; classes * (classes + 1)],
        }
    }

    /// A matrix from its cells, row by row (`classes` rows of `classes + 1`
    /// cells), or `None` if the length does not fit.
    pub fn from_cells(classes: usize, cells: Vec<u64>) -> Option<Self> {
        let want = classes.checked_mul(classes.checked_add(1)?)?;
        (cells.len() == want).then_some(Self { classes, cells })
    }

    /// The same counts as a matrix of `classes` classes (itself if it has
    /// as many or more): the new rows and columns are zero, the ignore
    /// column stays last. Exact when no pixel was annotated or predicted as
    /// a new class, as when the classes are inferred from the ids seen.
    pub fn widened(&self, classes: usize) -> ConfusionMatrix {
        if classes <= self.classes {
            return self.clone();
        }
        let mut out = ConfusionMatrix::new(classes);
        for g in 0..self.classes {
            let row = self.row(g);
            let w = classes + 1;
            out.cells[g * w..g * w + self.classes].copy_from_slice(&row[..self.classes]);
            out.cells[g * w + classes] = row[self.classes];
        }
        out
    }

    /// Number of classes (rows).
    pub fn classes(&self) -> usize {
        self.classes
    }

    /// Pixels annotated `gt` and predicted `pred` (`pred == classes` is the
    /// ignore column).
    ///
    /// # Panics
    /// If `gt >= classes` or `pred > classes`.
    pub fn get(&self, gt: usize, pred: usize) -> u64 {
        assert!(
            gt < self.classes && pred <= self.classes,
            "cell out of range"
        );
        self.cells[gt * (self.classes + 1) + pred]
    }

    /// Pixels annotated `gt` and predicted as the ignore id.
    pub fn ignored_prediction(&self, gt: usize) -> u64 {
        self.get(gt, self.classes)
    }

    /// Row `gt`: its `classes + 1` cells.
    pub fn row(&self, gt: usize) -> &[u64] {
        let w = self.classes + 1;
        &self.cells[gt * w..(gt + 1) * w]
    }

    /// Adds another matrix of the same size; another class count, or a
    /// cell that would overflow, is an error and adds nothing.
    pub fn add(&mut self, other: &ConfusionMatrix) -> Result<(), MeasureError> {
        if self.classes != other.classes {
            return Err(MeasureError::invalid(format!(
                "a confusion matrix of {} classes added to one of {}",
                other.classes, self.classes
            )));
        }
        let sum = self
            .checked_merge(other)
            .ok_or_else(|| MeasureError::invalid("a confusion matrix cell would overflow"))?;
        *self = sum;
        Ok(())
    }

    /// The sum with another matrix, or `None` if the sizes differ or a cell
    /// overflows (matrices read from files may hold anything).
    pub fn checked_merge(&self, other: &ConfusionMatrix) -> Option<ConfusionMatrix> {
        if self.classes != other.classes {
            return None;
        }
        let cells = self
            .cells
            .iter()
            .zip(&other.cells)
            .map(|(a, b)| a.checked_add(*b))
            .collect::<Option<Vec<_>>>()?;
        Some(Self {
            classes: self.classes,
            cells,
        })
    }

    /// The per-class TP, FP, FN, TN the matrix implies, or `None` if a sum
    /// overflows.
    pub fn class_counts(&self) -> Option<Vec<ClassCounts>> {
        let s = self.classes;
        let mut total = 0u64;
        for &v in &self.cells {
            total = total.checked_add(v)?;
        }
        (0..s)
            .map(|c| {
                let tp = self.get(c, c);
                let annotated = self
                    .row(c)
                    .iter()
                    .try_fold(0u64, |a, &v| a.checked_add(v))?;
                let predicted = (0..s).try_fold(0u64, |a, g| a.checked_add(self.get(g, c)))?;
                let (fn_, fp) = (annotated - tp, predicted - tp);
                Some(ClassCounts {
                    tp,
                    fp,
                    fn_,
                    tn: total.checked_sub(tp + fp + fn_)?,
                })
            })
            .collect()
    }

    /// The matrix as rows of values: counts, or shares of a row or column
    /// sum (`None` where that sum is 0).
    pub fn normalized(&self, how: Normalize) -> Vec<Vec<Option<f64>>> {
        let w = self.classes + 1;
        let col_sums: Vec<u64> = (0..w)
            .map(|p| (0..self.classes).map(|g| self.get(g, p)).sum())
            .collect();
        (0..self.classes)
            .map(|g| {
                let row = self.row(g);
                let row_sum: u64 = row.iter().sum();
                row.iter()
                    .enumerate()
                    .map(|(p, &v)| match how {
                        Normalize::None => Some(v as f64),
                        Normalize::Gt => (row_sum > 0).then(|| v as f64 / row_sum as f64),
                        Normalize::Pred => (col_sums[p] > 0).then(|| v as f64 / col_sums[p] as f64),
                    })
                    .collect()
            })
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::metrics::{class_counts, confusion_matrix};
    use proptest::prelude::*;

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(200))]

        /// The matrix equals a naive count cell by cell, and the per-class
        /// counts it implies equal `class_counts`.
        #[test]
        fn matrix_equals_a_naive_count(
            (h, w, classes, cells) in (1usize..10, 1usize..10, 1usize..6).prop_flat_map(|(h, w, k)| {
                let ids = 0u16..(k as u16 + 1); // k = the ignore id
                (Just(h), Just(w), Just(k), proptest::collection::vec((ids.clone(), ids), h * w))
            }),
        ) {
            let ignore = classes as u16;
            let gt = ndarray::Array2::from_shape_vec((h, w), cells.iter().map(|c| c.0).collect()).unwrap();
            let pred = ndarray::Array2::from_shape_vec((h, w), cells.iter().map(|c| c.1).collect()).unwrap();
            let m = confusion_matrix(pred.view(), gt.view(), classes, Some(ignore)).unwrap();
            let mut naive = vec![0u64; classes * (classes + 1)];
            for (&g, &p) in gt.iter().zip(pred.iter()) {
                if g != ignore {
                    naive[usize::from(g) * (classes + 1) + usize::from(p)] += 1;
                }
            }
            prop_assert_eq!(&m.cells, &naive);
            let counts = class_counts(pred.view(), gt.view(), classes, Some(ignore)).unwrap();
            prop_assert_eq!(m.class_counts().unwrap(), counts);
        }
    }

    #[test]
    fn normalized_rows_and_columns() {
        // 2 classes: row 0 = [3, 1 | 0], row 1 = [0, 0 | 0].
        let m = ConfusionMatrix::from_cells(2, vec![3, 1, 0, 0, 0, 0]).unwrap();
        let gt = m.normalized(Normalize::Gt);
        assert_eq!(gt[0], vec![Some(0.75), Some(0.25), Some(0.0)]);
        assert_eq!(gt[1], vec![None, None, None]);
        let pred = m.normalized(Normalize::Pred);
        assert_eq!(pred[0], vec![Some(1.0), Some(1.0), None]);
        assert_eq!(pred[1], vec![Some(0.0), Some(0.0), None]);
    }

    #[test]
    fn wrong_sizes_and_overflow_are_refused() {
        assert!(ConfusionMatrix::from_cells(2, vec![0; 4]).is_none());
        assert!(ConfusionMatrix::from_cells(usize::MAX, vec![]).is_none());
        let text = r#"{"classes":2,"cells":[1,2,3]}"#;
        assert!(serde_json::from_str::<ConfusionMatrix>(text).is_err());
        let a = ConfusionMatrix::from_cells(1, vec![u64::MAX, 0]).unwrap();
        assert!(a.checked_merge(&a).is_none());
        assert!(a.class_counts().is_some());
        let b = ConfusionMatrix::from_cells(1, vec![u64::MAX, 1]).unwrap();
        assert!(b.class_counts().is_none());
    }
}
