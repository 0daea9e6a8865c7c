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

use super::errors::{LabelError, MeasureError, class_count, one_per_class, same_size};
use super::label::Label;
use super::matrix::ConfusionMatrix;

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
fn ratio(num: u64, den: u64) -> Option<f64> {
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
    fn checked_sum(&self, other: &ClassCounts) -> Option<ClassCounts> {
        Some(ClassCounts {
            tp: self.tp.checked_add(other.tp)?,
            fp: self.fp.checked_add(other.fp)?,
            fn_: self.fn_.checked_add(other.fn_)?,
            tn: self.tn.checked_add(other.tn)?,
        })
    }
}

/// Per-class confusion counts of one prediction against its annotation, in a
/// single pass over the pixels (a full confusion matrix whose extra rows and
/// columns stand for the ignore id and for invalid ids).
///
/// Every label must be `< classes` or equal to `ignore`; otherwise the error
/// lists the offending ids. Views of different shapes, or a class count
/// outside `1..=`[`MAX_CLASSES`](crate::MAX_CLASSES), are an error too.
///
/// ```
/// use ndarray::array;
/// let gt   = array![[0u16, 1, 1], [0, 2, 2]];
/// let pred = array![[0u16, 1, 0], [1, 2, 2]];
/// let c = affmetrics::class_counts(pred.view(), gt.view(), 3, None).unwrap();
/// assert_eq!(c[1], affmetrics::ClassCounts { tp: 1, fp: 1, fn_: 1, tn: 3 });
/// assert_eq!(c[2].jaccard(), Some(1.0));
/// ```
pub fn class_counts(
    pred: ArrayView2<u16>,
    gt: ArrayView2<u16>,
    classes: usize,
    ignore: Option<u16>,
) -> Result<Vec<ClassCounts>, MeasureError> {
    class_count(classes)?;
    Ok(Histogram::count(pred, gt, classes, ignore)?.class_counts())
}

/// The validated joint histogram of one pair: `side × side` cells with
/// `side = classes + 2`, row = annotation slot, column = prediction slot;
/// slots `0..classes` are the classes, slot `classes` the ignore id (the
/// invalid slot `classes + 1` is empty once validated).
pub(crate) struct Histogram {
    classes: usize,
    cells: Vec<u64>,
}

impl Histogram {
    /// Counts every pixel pair in one pass; an id that is neither a class
    /// nor the ignore id makes it an error listing the offending ids, and
    /// so do views of different shapes.
    pub(crate) fn count(
        pred: ArrayView2<u16>,
        gt: ArrayView2<u16>,
        classes: usize,
        ignore: Option<u16>,
    ) -> Result<Self, MeasureError> {
        same_size(pred.dim(), gt.dim())?;
        let s = classes;
        // Slots: 0..s the classes, s the ignore id, s + 1 anything else (invalid).
        let side = s + 2;
        let ignore_slot = ignore.map_or(usize::MAX, usize::from);
        let slot = |l: u16| -> usize {
            let v = usize::from(l);
            if v < s {
                v
            } else if v == ignore_slot {
                s
            } else {
                s + 1
            }
        };
        // Two interleaved histograms break the dependency between neighbouring
        // pixels that hit the same bin (most pixels are background).
        let mut hist = [vec![0u64; side * side], vec![0u64; side * side]];
        match (pred.as_slice(), gt.as_slice()) {
            (Some(ps), Some(gs)) => {
                let (h0, h1) = hist.split_at_mut(1);
                let (h0, h1) = (&mut h0[0], &mut h1[0]);
                let mut pairs = ps.chunks_exact(2).zip(gs.chunks_exact(2));
                for (p2, g2) in &mut pairs {
                    h0[slot(g2[0]) * side + slot(p2[0])] += 1;
                    h1[slot(g2[1]) * side + slot(p2[1])] += 1;
                }
                if ps.len() % 2 == 1 {
                    let (p, g) = (ps[ps.len() - 1], gs[gs.len() - 1]);
                    h0[slot(g) * side + slot(p)] += 1;
                }
            }
            _ => {
                for (&p, &g) in pred.iter().zip(gt.iter()) {
                    hist[0][slot(g) * side + slot(p)] += 1;
                }
            }
        }
        let [mut hist, h1] = hist;
        for (a, b) in hist.iter_mut().zip(&h1) {
            *a += b;
        }
        let invalid_row = &hist[(s + 1) * side..];
        let invalid_col = (0..side).map(|g| hist[g * side + s + 1]);
        if invalid_row.iter().any(|&n| n > 0) || invalid_col.into_iter().any(|n| n > 0) {
            return Err(find_invalid(pred, gt, s, ignore).into());
        }
        Ok(Self {
            classes,
            cells: hist,
        })
    }

    /// The histogram of the pair's one pass ([`crate::metrics::fbeta`]'s
    /// scan, `cells` counted there), validated: an id that is neither a
    /// class nor the ignore id makes it an error listing the offending ids
    /// (and `cells` is handed back through `Err` for reuse).
    pub(crate) fn from_pass<L: Label>(
        classes: usize,
        cells: Vec<u64>,
        pred: ArrayView2<L>,
        gt: ArrayView2<L>,
        ignore: Option<u16>,
    ) -> Result<Self, (Vec<u64>, LabelError)> {
        let (s, side) = (classes, classes + 2);
        let invalid_row = &cells[(s + 1) * side..];
        let mut invalid_col = (0..side).map(|g| cells[g * side + s + 1]);
        if invalid_row.iter().any(|&n| n > 0) || invalid_col.any(|n| n > 0) {
            return Err((cells, find_invalid(pred, gt, s, ignore)));
        }
        Ok(Self { classes, cells })
    }

    /// The cells, for reuse by the next pair.
    pub(crate) fn into_cells(self) -> Vec<u64> {
        self.cells
    }

    fn side(&self) -> usize {
        self.classes + 2
    }

    /// [`Histogram::class_counts`] into `out` (its allocation reused).
    pub(crate) fn class_counts_into(&self, out: &mut Vec<ClassCounts>) {
        let (s, side, hist) = (self.classes, self.side(), &self.cells);
        let total: u64 = hist[..s * side].iter().sum();
        out.clear();
        out.extend((0..s).map(|c| {
            let tp = hist[c * side + c];
            let annotated: u64 = hist[c * side..(c + 1) * side].iter().sum();
            let predicted: u64 = (0..s).map(|g| hist[g * side + c]).sum();
            let (fn_, fp) = (annotated - tp, predicted - tp);
            ClassCounts {
                tp,
                fp,
                fn_,
                tn: total - tp - fp - fn_,
            }
        }));
    }

    /// The per-class TP, FP, FN, TN (row `classes`, annotation = ignore id,
    /// counts nowhere).
    pub(crate) fn class_counts(&self) -> Vec<ClassCounts> {
        let (s, side, hist) = (self.classes, self.side(), &self.cells);
        let total: u64 = hist[..s * side].iter().sum();
        let mut out = vec![ClassCounts::default(); s];
        for (c, counts) in out.iter_mut().enumerate() {
            let tp = hist[c * side + c];
            let annotated: u64 = hist[c * side..(c + 1) * side].iter().sum();
            let predicted: u64 = (0..s).map(|g| hist[g * side + c]).sum();
            let fn_ = annotated - tp;
            let fp = predicted - tp;
            *counts = ClassCounts {
                tp,
                fp,
                fn_,
                tn: total - tp - fp - fn_,
            };
        }
        out
    }

    /// The annotated rows as a [`ConfusionMatrix`] (the class columns and
    /// the predicted-ignore column).
    pub(crate) fn matrix(&self) -> ConfusionMatrix {
        let (s, side) = (self.classes, self.side());
        let cells = (0..s)
            .flat_map(|g| self.cells[g * side..g * side + s + 1].iter().copied())
            .collect();
        ConfusionMatrix::from_cells(s, cells).expect("one row of classes + 1 cells per class")
    }
}

/// The slow path: which ids are out of range, and in which mask (the
/// annotation is reported first).
fn find_invalid<L: Label>(
    pred: ArrayView2<L>,
    gt: ArrayView2<L>,
    classes: usize,
    ignore: Option<u16>,
) -> LabelError {
    let ignore = ignore.map_or(usize::MAX, usize::from);
    let bad = |m: ArrayView2<L>| {
        let mut counts = std::collections::BTreeMap::<u16, u64>::new();
        for &l in m.iter() {
            if l.id() >= classes && l.id() != ignore {
                *counts.entry(l.id() as u16).or_default() += 1;
            }
        }
        counts.into_iter().collect::<Vec<_>>()
    };
    let in_gt = bad(gt);
    if !in_gt.is_empty() {
        return LabelError {
            in_prediction: false,
            offending: in_gt,
        };
    }
    LabelError {
        in_prediction: true,
        offending: bad(pred),
    }
}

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
