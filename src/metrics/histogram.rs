//! The per-pair pass: the validated joint histogram of a prediction against
//! its annotation, from which the per-class counts ([`class_counts`]) and
//! the per-pair confusion matrix ([`confusion_matrix`]) are read.

use ndarray::ArrayView2;

use super::counts::ClassCounts;
use super::errors::{LabelError, MeasureError, class_count, same_size};
use super::label::Label;
use super::matrix::ConfusionMatrix;

/// Per-class confusion counts of one prediction against its annotation, in a
/// single pass over the pixels (a full confusion matrix whose extra rows and
/// columns stand for the ignore id and for invalid ids).
///
/// Every label must be `< classes` or equal to `ignore`; otherwise the error
/// lists the offending ids. Views of different shapes, or a class count
/// outside `1..=`[`MAX_CLASSES`](crate::classes::MAX_CLASSES), are an error too.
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

/// The per-pair confusion matrix of a prediction against its annotation,
/// in one validating pass (every id must be `< classes` or the ignore id);
/// the errors of [`class_counts`](crate::metrics::class_counts).
pub fn confusion_matrix(
    pred: ArrayView2<u16>,
    gt: ArrayView2<u16>,
    classes: usize,
    ignore: Option<u16>,
) -> Result<ConfusionMatrix, MeasureError> {
    class_count(classes)?;
    Ok(Histogram::count(pred, gt, classes, ignore)?.matrix())
}
