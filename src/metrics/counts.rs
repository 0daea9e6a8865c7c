//! Confusion counts per class, and the Jaccard index, precision, recall and
//! Dice derived from them (docs/metrics.md §1).
//!
//! For a class `c`, with `Y = [G == c]` and `Ŷ = [P == c]`:
//! `TP = Σ Y·Ŷ`, `FP = Σ (1−Y)·Ŷ`, `FN = Σ Y·(1−Ŷ)`, `TN = Σ (1−Y)(1−Ŷ)`.
//! Pixels whose annotation is the ignore id count in none of them. A
//! prediction pixel holding the ignore id predicts no class: it is a false
//! negative for the annotated class and a true negative for every other.

use serde::{Deserialize, Serialize};

use super::errors::MeasureError;

/// Confusion counts of one class (over one image, or summed over many).
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize)]
pub struct ClassCounts {
    /// Pixels annotated and predicted as the class.
    pub tp: u64,
    /// Pixels predicted as the class but annotated otherwise.
    pub fp: u64,
    /// Pixels annotated as the class but predicted otherwise.
    #[serde(rename = "fn")]
    pub fn_: u64,
    /// Pixels neither annotated nor predicted as the class.
    pub tn: u64,
}

/// Divides, or `None` when the denominator is zero.
pub(super) fn ratio(num: u64, den: u64) -> Option<f64> {
    (den > 0).then(|| num as f64 / den as f64)
}

impl ClassCounts {
    /// Jaccard index (IoU) `TP / (TP + FP + FN)`; `None` when the class is
    /// neither annotated nor predicted.
    ///
    /// ```
    /// let c = affmetrics::ClassCounts { tp: 2, fp: 1, fn_: 1, tn: 6 };
    /// assert_eq!(c.jaccard(), Some(0.5));
    /// assert_eq!(affmetrics::ClassCounts::default().jaccard(), None);
    /// ```
    pub fn jaccard(&self) -> Option<f64> {
        ratio(self.tp, self.tp + self.fp + self.fn_)
    }

    /// Precision `TP / (TP + FP)`; `None` when the class is never predicted.
    pub fn precision(&self) -> Option<f64> {
        ratio(self.tp, self.tp + self.fp)
    }

    /// Recall `TP / (TP + FN)`; `None` when the class is never annotated.
    pub fn recall(&self) -> Option<f64> {
        ratio(self.tp, self.tp + self.fn_)
    }

    /// Dice / F1 `2TP / (2TP + FP + FN)`; `None` when the class is neither
    /// annotated nor predicted.
    ///
    /// ```
    /// let c = affmetrics::ClassCounts { tp: 2, fp: 1, fn_: 1, tn: 6 };
    /// assert_eq!(c.dice(), Some(4.0 / 6.0));
    /// ```
    pub fn dice(&self) -> Option<f64> {
        ratio(2 * self.tp, 2 * self.tp + self.fp + self.fn_)
    }

    /// Pixels counted (`TP + FP + FN + TN`): every pixel not ignored.
    pub fn total(&self) -> u64 {
        self.tp + self.fp + self.fn_ + self.tn
    }

    /// `TP + FP + FN + TN`, or `u64::MAX` if the sum overflows (counts read
    /// from a file may be anything).
    pub fn total_checked(&self) -> u64 {
        self.tp
            .checked_add(self.fp)
            .and_then(|v| v.checked_add(self.fn_))
            .and_then(|v| v.checked_add(self.tn))
            .unwrap_or(u64::MAX)
    }

    /// Adds another set of counts to this one; a sum that would overflow is
    /// an error and adds nothing.
    pub fn add(&mut self, other: &ClassCounts) -> Result<(), MeasureError> {
        *self = self
            .checked_sum(other)
            .ok_or_else(|| MeasureError::invalid("a confusion count would overflow"))?;
        Ok(())
    }

    /// The sum of two sets of counts, `None` if one would overflow.
    pub(super) fn checked_sum(&self, other: &ClassCounts) -> Option<ClassCounts> {
        Some(ClassCounts {
            tp: self.tp.checked_add(other.tp)?,
            fp: self.fp.checked_add(other.fp)?,
            fn_: self.fn_.checked_add(other.fn_)?,
            tn: self.tn.checked_add(other.tn)?,
        })
    }
}
