//! Threshold measures of a soft map: the histograms PySODMetrics bins the
//! map into, the F-measure (Achanta et al., CVPR 2009) and the E-measure
//! (Fan et al., IJCAI 2018) at one threshold or at all 256.

use ndarray::ArrayView2;
use serde::{Deserialize, Serialize};

use super::kernels::{EPS, contiguous};

/// The number of thresholds of the curves: `0, 1, …, 255`.
pub const THRESHOLDS: usize = 256;

/// A map quantised as PySODMetrics does, `q = ⌊255 · p⌋` (NumPy's
/// `(pred * 255).astype(np.uint8)`), counted per level inside and outside
/// the annotation. Threshold `t` keeps the pixels with `q ≥ t`.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct ThresholdCounts {
    /// Annotation pixels per level `q`.
    pub fg: Vec<u64>,
    /// Other pixels per level `q`.
    pub bg: Vec<u64>,
}

impl ThresholdCounts {
    /// Bins `pred` (values in `[0, 1]`) inside and outside `gt`.
    ///
    /// ```
    /// use ndarray::array;
    /// use affmetrics::sod::ThresholdCounts;
    /// let c = ThresholdCounts::new(array![[1.0, 0.5, 0.999]].view(), array![[true, false, true]].view());
    /// // 0.5 · 255 = 127.5 → 127; 0.999 · 255 = 254.7 → 254 (truncated).
    /// assert_eq!((c.fg[255], c.fg[254], c.bg[127]), (1, 1, 1));
    /// assert_eq!(c.positives(128), (2, 0));
    /// assert_eq!(c.positives(0), (2, 1));
    /// ```
    ///
    /// # Panics
    /// If the shapes differ.
    pub fn new(pred: ArrayView2<f64>, gt: ArrayView2<bool>) -> Self {
        assert_eq!(
            pred.dim(),
            gt.dim(),
            "prediction and annotation differ in size"
        );
        let (mut fg, mut bg) = (vec![0u64; THRESHOLDS], vec![0u64; THRESHOLDS]);
        let (pred, gt) = (contiguous(pred), contiguous(gt));
        for (&p, &y) in pred.iter().zip(gt.iter()) {
            // Truncation toward zero, saturating at the ends, as the cast
            // to uint8 of a value in [0, 255].
            let q = usize::from((p * 255.0) as u8);
            if y {
                fg[q] += 1;
            } else {
                bg[q] += 1;
            }
        }
        Self { fg, bg }
    }

    /// Annotation pixels.
    pub fn gt_count(&self) -> u64 {
        self.fg.iter().sum()
    }

    /// All pixels.
    pub fn size(&self) -> u64 {
        self.gt_count() + self.bg.iter().sum::<u64>()
    }

    /// `(TP, FP)` at threshold `t`: annotation and other pixels with `q ≥ t`.
    pub fn positives(&self, t: usize) -> (u64, u64) {
        (self.fg[t..].iter().sum(), self.bg[t..].iter().sum())
    }

    /// The four curves over thresholds `0..=255`, in threshold order (PySODMetrics
    /// stores them from threshold 255 down to 0).
    pub fn curves(&self, beta2: f64) -> ImageCurves {
        let (gt, size) = (self.gt_count(), self.size());
        let mut out = ImageCurves::default();
        let (mut tp, mut fp) = (0u64, 0u64);
        let mut points = [PrPoint::default(); THRESHOLDS];
        let mut ems = [0.0; THRESHOLDS];
        for t in (0..THRESHOLDS).rev() {
            tp += self.fg[t];
            fp += self.bg[t];
            points[t] = pr_point(tp, fp, gt, beta2);
            ems[t] = emeasure_from_counts(tp, fp, gt, size);
        }
        out.precision = points.iter().map(|p| p.precision).collect();
        out.recall = points.iter().map(|p| p.recall).collect();
        out.fmeasure = points.iter().map(|p| p.fmeasure).collect();
        out.emeasure = ems.to_vec();
        out
    }
}

/// One image's curves, indexed by threshold `0..=255`.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct ImageCurves {
    /// Precision `TP / P` (`P = 0` counts as 1).
    pub precision: Vec<f64>,
    /// Recall `TP / max(T, 1)`.
    pub recall: Vec<f64>,
    /// F-measure of the two.
    pub fmeasure: Vec<f64>,
    /// E-measure.
    pub emeasure: Vec<f64>,
}

#[derive(Debug, Clone, Copy, Default)]
struct PrPoint {
    precision: f64,
    recall: f64,
    fmeasure: f64,
}

/// PySODMetrics' `cal_pr` at one threshold: `P = TP / max(TP + FP, 1)`,
/// `R = TP / max(T, 1)`, `F = (1 + β²)·P·R / (β²·P + R)`, 0 where the
/// numerator is 0.
fn pr_point(tp: u64, fp: u64, gt: u64, beta2: f64) -> PrPoint {
    let pos = (tp + fp).max(1);
    let precision = tp as f64 / pos as f64;
    let recall = tp as f64 / gt.max(1) as f64;
    let num = (1.0 + beta2) * precision * recall;
    let den = if num == 0.0 {
        1.0
    } else {
        beta2 * precision + recall
    };
    PrPoint {
        precision,
        recall,
        fmeasure: num / den,
    }
}

/// The F-measure of the binary map `pred ≥ threshold` (PySODMetrics'
/// `cal_adaptive_fm`): with `I` the annotated pixels kept,
/// `F = (1 + β²)·P·R / (β²·P + R)`, `P = I / kept`, `R = I / T`; 0 when `I = 0`.
///
/// ```
/// use ndarray::array;
/// let gt = array![[true, true, false, false]];
/// let pred = array![[0.9, 0.2, 0.8, 0.1]];
/// // Kept at 0.5: one of two annotated pixels, one false positive: P = R = 1/2.
/// let f = affmetrics::sod::fmeasure_at(pred.view(), gt.view(), 0.5, 0.3);
/// assert!((f - 0.5).abs() < 1e-15);
/// ```
pub fn fmeasure_at(pred: ArrayView2<f64>, gt: ArrayView2<bool>, threshold: f64, beta2: f64) -> f64 {
    let (tp, fp, gt_count) = binary_counts(pred, gt, threshold);
    fmeasure_from_counts(tp, fp, gt_count, beta2)
}

/// [`fmeasure_at`] from the counts `TP`, `FP` of the kept pixels and the
/// annotated pixels `T`.
pub(crate) fn fmeasure_from_counts(tp: u64, fp: u64, gt_count: u64, beta2: f64) -> f64 {
    if tp == 0 {
        return 0.0;
    }
    let pre = tp as f64 / (tp + fp) as f64;
    let rec = tp as f64 / gt_count as f64;
    (1.0 + beta2) * pre * rec / (beta2 * pre + rec)
}

/// The E-measure of the binary map `pred ≥ threshold` (PySODMetrics'
/// `cal_em_with_threshold`); see [`emeasure_from_counts`].
///
/// ```
/// use ndarray::array;
/// let gt = array![[true, false], [false, false]];
/// let pred = array![[1.0, 0.0], [0.0, 0.0]];
/// // A perfect map: Σ enhanced alignment = N = 4, divided by N − 1 + eps.
/// let e = affmetrics::sod::emeasure_at(pred.view(), gt.view(), 0.5);
/// assert!((e - 4.0 / 3.0).abs() < 1e-12);
/// ```
pub fn emeasure_at(pred: ArrayView2<f64>, gt: ArrayView2<bool>, threshold: f64) -> f64 {
    let (tp, fp, gt_count) = binary_counts(pred, gt, threshold);
    emeasure_from_counts(tp, fp, gt_count, gt.len() as u64)
}

/// `(TP, FP, T)` of `pred ≥ threshold` against `gt`.
pub(crate) fn binary_counts(
    pred: ArrayView2<f64>,
    gt: ArrayView2<bool>,
    threshold: f64,
) -> (u64, u64, u64) {
    assert_eq!(
        pred.dim(),
        gt.dim(),
        "prediction and annotation differ in size"
    );
    let (mut tp, mut fp, mut t) = (0u64, 0u64, 0u64);
    let (pred, gt) = (contiguous(pred), contiguous(gt));
    for (&p, &y) in pred.iter().zip(gt.iter()) {
        let kept = p >= threshold;
        tp += u64::from(kept && y);
        fp += u64::from(kept && !y);
        t += u64::from(y);
    }
    (tp, fp, t)
}

/// The enhanced-alignment measure from the counts of a binary map: `TP`
/// and `FP` kept pixels inside and outside the annotation of `gt` pixels,
/// in an image of `size` pixels.
///
/// ```text
/// φ = demeaned map and annotation values of each of the four parts
///     (TP, FP, FN, TN), a = 1 or 0 minus the mean of the map, b likewise
/// ξ = 2ab / (a² + b² + eps),   enhanced = (ξ + 1)² / 4
/// E = Σ_parts enhanced · count / (size − 1 + eps)
/// ```
///
/// An empty annotation gives `E = (pixels not kept) / (size − 1 + eps)`, a
/// full one `E = (pixels kept) / (size − 1 + eps)`: the denominator is
/// `size − 1`, as in the original MATLAB code, so a perfect map scores
/// `size / (size − 1)`, slightly above 1.
pub fn emeasure_from_counts(tp: u64, fp: u64, gt: u64, size: u64) -> f64 {
    let kept = tp + fp;
    let dropped = size - kept;
    let sum = if gt == 0 {
        dropped as f64
    } else if gt == size {
        kept as f64
    } else {
        let fn_ = gt - tp;
        let tn = dropped - fn_;
        let mean_pred = kept as f64 / size as f64;
        let mean_gt = gt as f64 / size as f64;
        let (p_fg, p_bg) = (1.0 - mean_pred, 0.0 - mean_pred);
        let (g_fg, g_bg) = (1.0 - mean_gt, 0.0 - mean_gt);
        let part = |a: f64, b: f64, count: u64| {
            let align = 2.0 * (a * b) / (a * a + b * b + EPS);
            let enhanced = (align + 1.0) * (align + 1.0) / 4.0;
            enhanced * count as f64
        };
        0.0 + part(p_fg, g_fg, tp)
            + part(p_fg, g_bg, fp)
            + part(p_bg, g_fg, fn_)
            + part(p_bg, g_bg, tn)
    };
    sum / (size.saturating_sub(1) as f64 + EPS)
}
