//! The per-image measures of a soft map that read every pixel: preparation
//! (PySODMetrics' `prepare_data`), MAE, S-measure and the adaptive threshold.

use ndarray::{Array2, ArrayView2};

/// `f64` machine epsilon, NumPy's `np.spacing(1)` and MATLAB's `eps`.
pub(crate) const EPS: f64 = f64::EPSILON;

/// The mean of `values`: [`signed_sum`] divided by the count (`0` for none).
pub(crate) fn exact_mean(values: impl Iterator<Item = f64>) -> f64 {
    let (sum, n) = signed_sum(values);
    if n == 0 { 0.0 } else { sum / n as f64 }
}

/// The sum of `values` in their order and their count (see [`Sum`]).
pub(crate) fn signed_sum(values: impl Iterator<Item = f64>) -> (f64, usize) {
    let (mut sum, mut n) = (Sum::default(), 0usize);
    for v in values {
        sum.add(v);
        n += 1;
    }
    (sum.value(), n)
}

/// Compensated (Neumaier) summation: deterministic for a fixed order, and
/// within about one rounding of the exact sum at the sizes of images
/// (NumPy's pairwise sums, which PySODMetrics uses, are within a few), at a
/// fraction of the cost of an exact sum.
#[derive(Debug, Clone, Copy, Default)]
pub(crate) struct Sum {
    sum: f64,
    comp: f64,
}

impl Sum {
    /// Adds `v`.
    #[inline]
    pub(crate) fn add(&mut self, v: f64) {
        let t = self.sum + v;
        self.comp += if self.sum.abs() >= v.abs() {
            (self.sum - t) + v
        } else {
            (v - t) + self.sum
        };
        self.sum = t;
    }

    /// The sum.
    pub(crate) fn value(self) -> f64 {
        self.sum + self.comp
    }
}

/// [`LANES`] compensated sums taken in turn, so that consecutive terms do
/// not wait on one another: term `j` of a slice goes to lane `j % LANES`,
/// and [`Lanes::value`] combines the lanes in lane order, so the result
/// depends only on the terms and their order, never on timing.
#[derive(Debug, Clone, Copy, Default)]
pub(crate) struct Lanes([Sum; LANES]);

/// Lanes of [`Lanes`].
const LANES: usize = 4;

impl Lanes {
    /// Adds the terms of `terms`, the first to lane 0.
    #[inline]
    pub(crate) fn add_slice(&mut self, terms: &[f64]) {
        let mut chunks = terms.chunks_exact(LANES);
        for chunk in &mut chunks {
            for (lane, &t) in self.0.iter_mut().zip(chunk) {
                lane.add(t);
            }
        }
        for (lane, &t) in self.0.iter_mut().zip(chunks.remainder()) {
            lane.add(t);
        }
    }

    /// The sum: the lanes' sums added in lane order with compensation,
    /// then their compensations.
    pub(crate) fn value(self) -> f64 {
        let mut total = Sum::default();
        for lane in &self.0 {
            total.add(lane.sum);
        }
        for lane in &self.0 {
            total.add(lane.comp);
        }
        total.value()
    }
}

/// A view as one row-major slice (copied when it is not contiguous).
pub(crate) fn contiguous<T: Clone>(a: ArrayView2<'_, T>) -> std::borrow::Cow<'_, [T]> {
    match a.to_slice() {
        Some(s) => std::borrow::Cow::Borrowed(s),
        None => std::borrow::Cow::Owned(a.iter().cloned().collect()),
    }
}

/// PySODMetrics' `prepare_data` for the prediction: `pred` already divided
/// by its format's maximum (255, 65535, or 1 for float maps), then min–max
/// normalised to `[0, 1]` unless it is constant (MATLAB's
/// `mapminmax(im2double(…))`): `p' = (p − min) / (max − min)`.
///
/// ```
/// use ndarray::array;
/// let p = affmetrics::sod::normalize_prediction(array![[0.25, 0.5], [0.75, 0.25]].view());
/// assert_eq!(p, array![[0.0, 0.5], [1.0, 0.0]]);
/// // A constant map is left as it is.
/// let c = affmetrics::sod::normalize_prediction(array![[0.5, 0.5]].view());
/// assert_eq!(c, array![[0.5, 0.5]]);
/// ```
pub fn normalize_prediction(pred: ArrayView2<f64>) -> Array2<f64> {
    let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
    for &v in pred {
        lo = lo.min(v);
        hi = hi.max(v);
    }
    if pred.is_empty() || lo == hi {
        return pred.to_owned();
    }
    let span = hi - lo;
    pred.mapv(|v| (v - lo) / span)
}

/// Mean absolute error `MAE = (1/N) Σ |p − y|` (Perazzi et al., CVPR 2012)
/// of a map `pred` in `[0, 1]` against the annotation `gt`.
///
/// ```
/// use ndarray::array;
/// let gt = array![[true, false], [false, false]];
/// let pred = array![[0.5, 0.0], [0.25, 0.25]];
/// assert_eq!(affmetrics::sod::mae(pred.view(), gt.view()), 0.25);
/// ```
///
/// # Panics
/// If the shapes differ.
pub fn mae(pred: ArrayView2<f64>, gt: ArrayView2<bool>) -> f64 {
    assert_eq!(
        pred.dim(),
        gt.dim(),
        "prediction and annotation differ in size"
    );
    let (p, g) = (contiguous(pred), contiguous(gt));
    exact_mean(
        p.iter()
            .zip(g.iter())
            .map(|(&p, &y)| (p - f64::from(u8::from(y))).abs()),
    )
}

/// PySODMetrics' adaptive threshold `min(2 · mean(pred), 1)`.
///
/// ```
/// use ndarray::array;
/// assert_eq!(affmetrics::sod::adaptive_threshold(array![[0.1, 0.3]].view()), 0.4);
/// assert_eq!(affmetrics::sod::adaptive_threshold(array![[0.9, 0.7]].view()), 1.0);
/// ```
pub fn adaptive_threshold(pred: ArrayView2<f64>) -> f64 {
    (2.0 * exact_mean(contiguous(pred).iter().copied())).min(1.0)
}

/// The structure measure (S-measure, Fan et al., "Structure-measure: A new
/// way to evaluate foreground maps", ICCV 2017), as PySODMetrics computes it:
///
/// ```text
/// ȳ = mean(gt)
/// ȳ = 0: S = 1 − mean(p)      ȳ = 1: S = mean(p)
/// else:  S = max(0, α·S_o + (1 − α)·S_r)
/// S_o = ȳ·o(p[gt]) + (1 − ȳ)·o((1 − p)[¬gt]),  o(x) = 2x̄ / (x̄² + 1 + σ_x + eps)
/// S_r = Σ_q w_q · ssim_q   over the four quadrants split at the annotation
///       centroid (row and column rounded half to even, plus one)
/// ssim = 4 x̄ȳ σ_xy / ((x̄² + ȳ²)(σ_x² + σ_y²) + eps)   (1 if both factors are 0)
/// ```
///
/// `σ_x` of `o` is the standard deviation with `n − 1` (0 for one pixel);
/// the variances of `ssim` divide by `N − 1 + eps`. A quadrant without pixels
/// (the centroid in the last row or column) has weight 0 and adds nothing
/// here, where PySODMetrics' mean of an empty slice makes S NaN.
///
/// ```
/// use ndarray::array;
/// let gt = array![[true, false], [false, false]];
/// // A perfect binary prediction scores 1 (up to the eps of the formula).
/// let pred = array![[1.0, 0.0], [0.0, 0.0]];
/// assert!((affmetrics::sod::smeasure(pred.view(), gt.view(), 0.5) - 1.0).abs() < 1e-12);
/// // An empty annotation scores 1 − mean(pred).
/// let none = array![[false, false]];
/// assert_eq!(affmetrics::sod::smeasure(array![[0.5, 0.0]].view(), none.view(), 0.5), 0.75);
/// ```
///
/// # Panics
/// If the shapes differ.
pub fn smeasure(pred: ArrayView2<f64>, gt: ArrayView2<bool>, alpha: f64) -> f64 {
    assert_eq!(
        pred.dim(),
        gt.dim(),
        "prediction and annotation differ in size"
    );
    let (h, w) = gt.dim();
    let (p, g) = (contiguous(pred), contiguous(gt));
    let n = g.len();
    let fg = g.iter().filter(|&&y| y).count();
    if fg == 0 {
        return 1.0 - exact_mean(p.iter().copied());
    }
    if fg == n {
        return exact_mean(p.iter().copied());
    }
    let object = object_score(&p, &g, fg as f64 / n as f64) * alpha;
    let region = region_score(&p, &g, h, w) * (1.0 - alpha);
    (object + region).max(0.0)
}

/// `S_o`: the object-aware score of the foreground and of the background.
fn object_score(pred: &[f64], gt: &[bool], gt_mean: f64) -> f64 {
    let (mut fg, mut bg, mut n_fg) = (Sum::default(), Sum::default(), 0usize);
    for (&p, &y) in pred.iter().zip(gt) {
        if y {
            fg.add(p);
            n_fg += 1;
        } else {
            bg.add(1.0 - p);
        }
    }
    let n_bg = pred.len() - n_fg;
    let (m_fg, m_bg) = (fg.value() / n_fg as f64, bg.value() / n_bg as f64);
    let (mut sq_fg, mut sq_bg) = (Sum::default(), Sum::default());
    for (&p, &y) in pred.iter().zip(gt) {
        if y {
            sq_fg.add((p - m_fg) * (p - m_fg));
        } else {
            let q = 1.0 - p;
            sq_bg.add((q - m_bg) * (q - m_bg));
        }
    }
    s_object(m_fg, sq_fg.value(), n_fg) * gt_mean
        + s_object(m_bg, sq_bg.value(), n_bg) * (1.0 - gt_mean)
}

/// `o(x) = 2x̄ / (x̄² + 1 + σ_x + eps)` from the mean, the centred sum of
/// squares and the count; `σ_x` with `n − 1` (0 for one value).
pub(super) fn s_object(mean: f64, squares: f64, n: usize) -> f64 {
    let std = if n > 1 {
        (squares / (n - 1) as f64).sqrt()
    } else {
        0.0
    };
    2.0 * mean / (mean * mean + 1.0 + std + EPS)
}

/// `S_r`: the area-weighted SSIM of the four quadrants around the centroid.
fn region_score(pred: &[f64], gt: &[bool], h: usize, w: usize) -> f64 {
    let (mut rows, mut cols, mut count) = (0u128, 0u128, 0u128);
    for (i, _) in gt.iter().enumerate().filter(|(_, y)| **y) {
        rows += (i / w) as u128;
        cols += (i % w) as u128;
        count += 1;
    }
    let (cy, cx) = centroid_split(rows, cols, count, h, w);
    let [w_lt, w_rt, w_lb, w_rb] = quadrant_weights(cy, cx, h, w);
    let q = |r: std::ops::Range<usize>, c: std::ops::Range<usize>| ssim(pred, gt, w, r, c);
    q(0..cy, 0..cx) * w_lt
        + q(0..cy, cx..w) * w_rt
        + q(cy..h, 0..cx) * w_lb
        + q(cy..h, cx..w) * w_rb
}

/// The row and column the quadrants split at, from the sums of the rows and
/// of the columns of the `count > 0` annotation pixels of an `h × w` map:
/// NumPy's `argwhere(gt).mean(axis=0).round()` (the sums are exact
/// integers, one division, round half to even) plus one.
pub(super) fn centroid_split(
    rows: u128,
    cols: u128,
    count: u128,
    h: usize,
    w: usize,
) -> (usize, usize) {
    let cy = ((rows as f64 / count as f64).round_ties_even() as usize + 1).min(h);
    let cx = ((cols as f64 / count as f64).round_ties_even() as usize + 1).min(w);
    (cy, cx)
}

/// The area weights of the quadrants split at `(cy, cx)`: left-top,
/// right-top, left-bottom, right-bottom.
pub(super) fn quadrant_weights(cy: usize, cx: usize, h: usize, w: usize) -> [f64; 4] {
    let area = (h * w) as f64;
    let w_lt = (cx * cy) as f64 / area;
    let w_rt = (cy * (w - cx)) as f64 / area;
    let w_lb = ((h - cy) * cx) as f64 / area;
    [w_lt, w_rt, w_lb, 1.0 - w_lt - w_rt - w_lb]
}

/// SSIM of the quadrant `rows × cols` of the row-major `· × w` maps, as
/// PySODMetrics writes it (0 for an empty quadrant).
fn ssim(
    pred: &[f64],
    gt: &[bool],
    w: usize,
    rows: std::ops::Range<usize>,
    cols: std::ops::Range<usize>,
) -> f64 {
    let n = rows.len() * cols.len();
    if n == 0 {
        return 0.0;
    }
    let quadrant = || {
        rows.clone().flat_map(move |r| {
            let span = r * w + cols.start..r * w + cols.end;
            pred[span.clone()].iter().zip(&gt[span])
        })
    };
    let (mut sum, mut fg) = (Sum::default(), 0usize);
    for (&p, &g) in quadrant() {
        sum.add(p);
        fg += usize::from(g);
    }
    let x = sum.value() / n as f64;
    let y = fg as f64 / n as f64;
    let (mut sx, mut sy, mut sxy) = (Sum::default(), Sum::default(), Sum::default());
    for (&p, &g) in quadrant() {
        let (dp, dg) = (p - x, f64::from(u8::from(g)) - y);
        sx.add(dp * dp);
        sy.add(dg * dg);
        sxy.add(dp * dg);
    }
    ssim_from_moments(x, y, sx.value(), sy.value(), sxy.value(), n)
}

/// The SSIM of a quadrant of `n > 0` pixels from the means `x` (map) and
/// `y` (annotation) and the centred sums of squares and of products.
pub(super) fn ssim_from_moments(x: f64, y: f64, sx: f64, sy: f64, sxy: f64, n: usize) -> f64 {
    let denom = n as f64 - 1.0 + EPS;
    let (sigma_x, sigma_y, sigma_xy) = (sx / denom, sy / denom, sxy / denom);
    let alpha = 4.0 * x * y * sigma_xy;
    let beta = (x * x + y * y) * (sigma_x + sigma_y);
    if alpha != 0.0 {
        alpha / (beta + EPS)
    } else if beta == 0.0 {
        1.0
    } else {
        0.0
    }
}
