//! Confusion counts per class, and the Jaccard index, precision, recall and
//! Dice derived from them (docs/metrics.md §1).
//!
//! For a class `c`, with `Y = [G == c]` and `Ŷ = [P == c]`:
//! `TP = Σ Y·Ŷ`, `FP = Σ (1−Y)·Ŷ`, `FN = Σ Y·(1−Ŷ)`, `TN = Σ (1−Y)(1−Ŷ)`.
//! Pixels whose annotation is the ignore id count in none of them. A
//! prediction pixel holding the ignore id predicts no class: it is a false
//! negative for the annotated class and a true negative for every other.

use ndarray::ArrayView2;
use serde::{Deserialize, Serialize};

use super::counts::{ClassCounts, ratio};
use super::errors::{MeasureError, one_per_class};
pub(crate) use super::histogram::class_counts;

/// Confusion counts per class summed over any number of images: the
/// mergeable accumulator behind the dataset-level J, P, R and Dice.
///
/// ```
/// use ndarray::array;
/// use affmetrics::Confusion;
/// let gt = array![[0u16, 1], [1, 1]];
/// let pred = array![[1u16, 1], [0, 1]];
/// let mut a = Confusion::new(2);
/// a.add_masks(pred.view(), gt.view(), None).unwrap();
/// let mut b = Confusion::new(2);
/// b.add_masks(gt.view(), gt.view(), None).unwrap();
/// a.merge(&b).unwrap();
/// // Class 1 over both images: TP = 2 + 3, FP = 1, FN = 1.
/// assert_eq!(a.class(1).jaccard(), Some(5.0 / 7.0));
/// ```
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct Confusion {
    counts: Vec<ClassCounts>,
}

impl Confusion {
    /// An empty accumulator for `classes` classes.
    pub fn new(classes: usize) -> Self {
        Self {
            counts: vec![ClassCounts::default(); classes],
        }
    }

    /// Number of classes.
    pub fn classes(&self) -> usize {
        self.counts.len()
    }

    /// Counts one image pair in; returns that image's per-class counts.
    /// Nothing is counted when the pair is refused ([`class_counts`]'s
    /// errors).
    pub fn add_masks(
        &mut self,
        pred: ArrayView2<u16>,
        gt: ArrayView2<u16>,
        ignore: Option<u16>,
    ) -> Result<Vec<ClassCounts>, MeasureError> {
        let counts = class_counts(pred, gt, self.classes(), ignore)?;
        self.add_counts(&counts)?;
        Ok(counts)
    }

    /// Adds one image's per-class counts (e.g. read back from a CSV). A
    /// slice without one entry per class, or a sum that would overflow, is
    /// an error and adds nothing.
    pub fn add_counts(&mut self, counts: &[ClassCounts]) -> Result<(), MeasureError> {
        one_per_class("the image's counts", counts.len(), self.counts.len())?;
        // Checked before anything is added (no allocation per image).
        if self
            .counts
            .iter()
            .zip(counts)
            .any(|(a, b)| a.checked_sum(b).is_none())
        {
            return Err(MeasureError::invalid("a confusion count would overflow"));
        }
        for (a, b) in self.counts.iter_mut().zip(counts) {
            a.add(b)?;
        }
        Ok(())
    }

    /// Merges another accumulator into this one; another class count, or a
    /// sum that would overflow, is an error and merges nothing.
    pub fn merge(&mut self, other: &Confusion) -> Result<(), MeasureError> {
        self.add_counts(&other.counts)
    }

    /// Like [`Confusion::merge`] into a copy, or `None` if the class counts
    /// differ or a sum overflows (counts read from files may be anything).
    pub fn checked_merge(&self, other: &Confusion) -> Option<Confusion> {
        if other.counts.len() != self.counts.len() {
            return None;
        }
        let counts = self
            .counts
            .iter()
            .zip(&other.counts)
            .map(|(a, b)| a.checked_sum(b))
            .collect::<Option<Vec<_>>>()?;
        Some(Confusion { counts })
    }

    /// Widens to `classes` classes (nothing changes if it has as many):
    /// each new class is one that no pixel counted so far was annotated or
    /// predicted as, so its TP, FP and FN are 0 and its TN is every pixel
    /// counted. The result equals counting the same images with `classes`
    /// classes from the start.
    pub fn widen(&mut self, classes: usize) {
        let total = self.counts.first().map_or(0, ClassCounts::total);
        let absent = ClassCounts {
            tn: total,
            ..ClassCounts::default()
        };
        if classes > self.counts.len() {
            self.counts.resize(classes, absent);
        }
    }

    /// The summed counts of class `c`.
    pub fn class(&self, c: usize) -> ClassCounts {
        self.counts[c]
    }

    /// The summed counts of every class, in id order.
    pub fn counts(&self) -> &[ClassCounts] {
        &self.counts
    }

    /// Pixel accuracy `Σ_c TP_c / pixels counted`; `None` if no pixel counted.
    pub fn pixel_accuracy(&self) -> Option<f64> {
        let correct: u64 = self.counts.iter().map(|c| c.tp).sum();
        ratio(correct, self.counts.first().map_or(0, ClassCounts::total))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use ndarray::array;

    #[test]
    fn ignore_in_annotation_and_prediction() {
        let gt = array![[255u16, 1], [0, 1]];
        let pred = array![[1u16, 255], [0, 1]];
        let c = class_counts(pred.view(), gt.view(), 2, Some(255)).unwrap();
        // Pixel (0,0) ignored; (0,1): annotated 1, predicted nothing.
        assert_eq!(
            c[1],
            ClassCounts {
                tp: 1,
                fp: 0,
                fn_: 1,
                tn: 1
            }
        );
        assert_eq!(
            c[0],
            ClassCounts {
                tp: 1,
                fp: 0,
                fn_: 0,
                tn: 2
            }
        );
    }

    #[test]
    fn out_of_range_labels_are_reported() {
        let gt = array![[0u16, 9], [9, 7]];
        let pred = array![[0u16, 0], [0, 0]];
        let e = class_counts(pred.view(), gt.view(), 3, None).unwrap_err();
        let e = e.labels().expect("a label error");
        assert!(!e.in_prediction);
        assert_eq!(e.offending, vec![(7, 1), (9, 2)]);
        let e = class_counts(gt.view(), pred.view(), 3, None).unwrap_err();
        assert!(e.labels().expect("a label error").in_prediction);
    }

    #[test]
    fn non_contiguous_views_agree() {
        let gt = array![[0u16, 1, 2], [2, 1, 0], [1, 1, 1]];
        let pred = array![[0u16, 1, 1], [2, 2, 0], [1, 0, 1]];
        let a = class_counts(pred.t(), gt.t(), 3, None).unwrap();
        let b = class_counts(pred.view(), gt.view(), 3, None).unwrap();
        assert_eq!(a, b);
    }

    use proptest::prelude::*;

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(300))]

        /// The one-pass histogram equals a naive count, class by class and
        /// pixel by pixel, including ignore pixels in either mask.
        #[test]
        fn histogram_equals_a_naive_count(
            (h, w, classes, cells) in (1usize..12, 1usize..12, 1usize..6).prop_flat_map(|(h, w, k)| {
                let ids = 0u16..(k as u16 + 1); // k = the ignore id
                (Just(h), Just(w), Just(k), proptest::collection::vec((ids.clone(), ids), h * w))
            }),
        ) {
            let ignore = classes as u16;
            let gt = ndarray::Array2::from_shape_vec((h, w), cells.iter().map(|c| c.0).collect()).unwrap();
            let pred = ndarray::Array2::from_shape_vec((h, w), cells.iter().map(|c| c.1).collect()).unwrap();
            let got = class_counts(pred.view(), gt.view(), classes, Some(ignore)).unwrap();
            for (c, k) in got.iter().enumerate() {
                let c = c as u16;
                let mut naive = ClassCounts::default();
                for (&g, &p) in gt.iter().zip(pred.iter()) {
                    if g == ignore {
                        continue;
                    }
                    match (g == c, p == c) {
                        (true, true) => naive.tp += 1,
                        (false, true) => naive.fp += 1,
                        (true, false) => naive.fn_ += 1,
                        (false, false) => naive.tn += 1,
                    }
                }
                prop_assert_eq!(*k, naive, "class {}", c);
            }
        }
    }
}
