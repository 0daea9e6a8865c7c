//! Weighted F-measure of a soft map over the whole image, with the crate's
//! exact distance transform and separable Gaussian filter.
//!
//! `EA = Et ∗ K` is read only at annotation pixels, so it is filtered on
//! the annotation's bounding box widened by the kernel radius (clipped to
//! the image): every annotation pixel's taps lie in that window or outside
//! the image, where both skip them, so each `EA` value is the whole-image
//! one bit for bit (the argument of the label-mask crop in
//! `metrics::fbeta`).

use ndarray::ArrayView2;

use super::kernels::{Sum, contiguous};
use crate::metrics::{DistanceTransform, FbetaParams, FbetaResult, GaussianFilter, MeasureError};

/// Reusable buffers of [`weighted_fmeasure`]: keep one per thread.
#[derive(Debug, Clone, Default)]
pub struct WfmScratch {
    dt: DistanceTransform,
    filter: Option<GaussianFilter>,
    pub(super) gt: Vec<bool>,
    /// `E = |Ŷ − Y|`, row-major.
    pub(super) e: Vec<f64>,
    et: Vec<f64>,
    ea: Vec<f64>,
}

/// Rows and columns of offsets whose importance is tabulated.
const TABLE_SIDE: usize = 1024;

/// `B = 2 − exp(α·√(dr² + dc²))`, `α = ln(0.5)/5`: the importance of a
/// pixel `(dr, dc)` away from its nearest annotation pixel.
fn importance_of(dr: usize, dc: usize) -> f64 {
    let alpha = 0.5f64.ln() / 5.0;
    let d2 = dr * dr + dc * dc;
    2.0 - (alpha * (d2 as f64).sqrt()).exp()
}

/// The rows `dr < min(rows, TABLE_SIDE)` of a table of [`importance_of`]
/// made once per process, each row when first needed (the table holds what
/// the function returns). Along an image row the offsets of neighbouring
/// pixels are neighbouring entries, where a table by `d²` would be read
/// about `2·dc` entries apart.
fn importance_rows(rows: usize) -> Vec<&'static [f64]> {
    static ROWS: [std::sync::OnceLock<Box<[f64]>>; TABLE_SIDE] =
        [const { std::sync::OnceLock::new() }; TABLE_SIDE];
    ROWS.iter()
        .take(rows)
        .enumerate()
        .map(|(dr, row)| {
            &**row.get_or_init(|| (0..TABLE_SIDE).map(|dc| importance_of(dr, dc)).collect())
        })
        .collect()
}

/// The weighted F-measure (Margolin, Zelnik-Manor, Tal, CVPR 2014) of a map
/// `pred` in `[0, 1]` against `gt`, as [`weighted_fbeta`](crate::metrics::weighted_fbeta)
/// defines it (docs/metrics.md §2), computed over the whole image with the
/// separable 7×7 filter (equal to the direct convolution within a few ulps)
/// and compensated sums in row-major order (equal to the exact sums within
/// about one rounding). `None` when `gt` has no pixel.
///
/// `params.beta` is the β of `F = (1+β²)·R·P / (eps + R + β²·P)`:
/// PySODMetrics' `WeightedFmeasure(beta=b)` weighs with `b` where this
/// formula has β², i.e. it equals `beta = √b` here (the same at `b = 1`).
///
/// ```
/// use ndarray::array;
/// use affmetrics::{FbetaParams, metrics::weighted_fbeta};
/// use affmetrics::sod::{WfmScratch, weighted_fmeasure};
/// let gt = array![[false, true, true, false], [false, true, false, false]];
/// let pred = array![[0.1, 0.9, 0.6, 0.0], [0.3, 0.8, 0.2, 0.0]];
/// let p = FbetaParams::default();
/// let fast = weighted_fmeasure(pred.view(), gt.view(), &p, &mut WfmScratch::default())
///     .unwrap()
///     .unwrap();
/// let reference = weighted_fbeta(gt.view(), pred.view(), &p).unwrap().unwrap();
/// assert!((fast.fbeta - reference.fbeta).abs() < 1e-12);
/// ```
///
/// # Errors
/// [`MeasureError::SizeMismatch`] when the shapes differ;
/// [`MeasureError::Invalid`] for parameters outside their domain (an even
/// kernel size, a bad σ or β). `Ok(None)` when the annotation is empty.
pub fn weighted_fmeasure(
    pred: ArrayView2<f64>,
    gt: ArrayView2<bool>,
    params: &FbetaParams,
    scratch: &mut WfmScratch,
) -> Result<Option<FbetaResult>, MeasureError> {
    if pred.dim() != gt.dim() {
        return Err(MeasureError::SizeMismatch {
            pred: pred.dim(),
            gt: gt.dim(),
        });
    }
    params.check()?;
    let (rows, cols) = gt.dim();
    let s = scratch;
    s.gt.clear();
    s.gt.extend_from_slice(&contiguous(gt));
    // E = |Ŷ − Y|.
    s.e.clear();
    s.e.extend(
        contiguous(pred)
            .iter()
            .zip(&s.gt)
            .map(|(&p, &y)| (p - f64::from(u8::from(y))).abs()),
    );
    from_errors(s, rows, cols, params)
}

/// The rows and columns (inclusive) of the annotation's bounding box, or
/// `None` when it has no pixel.
fn bounding_box(gt: &[bool], cols: usize) -> Option<(usize, usize, usize, usize)> {
    let mut bbox: Option<(usize, usize, usize, usize)> = None;
    for (r, row) in gt.chunks_exact(cols).enumerate() {
        let (Some(first), Some(last)) = (row.iter().position(|&y| y), row.iter().rposition(|&y| y))
        else {
            continue;
        };
        bbox = Some(match bbox {
            None => (r, r, first, last),
            Some((r0, _, c0, c1)) => (r0, r, c0.min(first), c1.max(last)),
        });
    }
    bbox
}

/// [`weighted_fmeasure`] from the annotation `s.gt` and the errors `s.e`
/// (both row-major `rows × cols`, filled by the caller); `params` checked.
pub(super) fn from_errors(
    s: &mut WfmScratch,
    rows: usize,
    cols: usize,
    params: &FbetaParams,
) -> Result<Option<FbetaResult>, MeasureError> {
    let Some((r0, r1, c0, c1)) = bounding_box(&s.gt, cols.max(1)) else {
        return Ok(None);
    };
    let sum_y = s.gt.iter().filter(|&&y| y).count();
    if !s.dt.compute_slice(&s.gt, rows, cols)? {
        return Ok(None);
    }
    let (near_r, near_c) = (s.dt.nearest_rows(), s.dt.nearest_cols());
    // The filter's window: the box widened by the kernel radius.
    let radius = params.kernel_size / 2;
    let (wr0, wr1) = (r0.saturating_sub(radius), (r1 + radius).min(rows - 1));
    let (wc0, wc1) = (c0.saturating_sub(radius), (c1 + radius).min(cols - 1));
    let (wrows, wcols) = (wr1 - wr0 + 1, wc1 - wc0 + 1);
    // Et(x) = E(x) on the annotation, else E at its nearest pixel.
    s.et.clear();
    let e = &s.e;
    for r in wr0..=wr1 {
        let span = r * cols + wc0..r * cols + wc1 + 1;
        s.et.extend(
            near_r[span.clone()]
                .iter()
                .zip(&near_c[span])
                .map(|(&nr, &nc)| e[nr as usize * cols + nc as usize]),
        );
    }
    // EA = Et ∗ K on the window.
    let filter = match &mut s.filter {
        Some(f) if f.matches(params.kernel_size, params.sigma) => f,
        slot => slot.insert(GaussianFilter::new(params.kernel_size, params.sigma)?),
    };
    filter.apply(&s.et, wrows, wcols, &mut s.ea)?;
    let table = importance_rows(rows);
    let (mut fnw, mut fpw) = (Sum::default(), Sum::default());
    for r in 0..rows {
        let start = r * cols;
        let row_e = &s.e[start..start + cols];
        let row_gt = &s.gt[start..start + cols];
        let (row_nr, row_nc) = (&near_r[start..start + cols], &near_c[start..start + cols]);
        let pixels = row_e.iter().zip(row_gt).zip(row_nr.iter().zip(row_nc));
        for (c, ((&e, &y), (&nr, &nc))) in pixels.enumerate() {
            if y {
                fnw.add(e.min(s.ea[(r - wr0) * wcols + (c - wc0)]));
            } else {
                // Where the prediction is right (E = +0) the term is +0,
                // which leaves both parts of the sum as they were: adding
                // it rather than branching on it is the same sum, without
                // a branch that a noisy map mispredicts half the time.
                let dr = r.abs_diff(nr as usize);
                let dc = c.abs_diff(nc as usize);
                let b = match table.get(dr) {
                    Some(row) if dc < TABLE_SIDE => row[dc],
                    _ => importance_of(dr, dc),
                };
                fpw.add(e * b);
            }
        }
    }
    Ok(Some(FbetaResult::from_weighted_errors(
        sum_y as f64,
        fnw.value(),
        fpw.value(),
        params,
    )))
}
