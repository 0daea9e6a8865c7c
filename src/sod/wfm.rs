//! Weighted F-measure of a soft map over the whole image, with the crate's
//! exact distance transform and separable Gaussian filter.

use ndarray::ArrayView2;

use super::kernels::{Sum, contiguous};
use crate::metrics::{DistanceTransform, FbetaParams, FbetaResult, GaussianFilter, MeasureError};

/// Reusable buffers of [`weighted_fmeasure`]: keep one per thread.
#[derive(Debug, Clone, Default)]
pub struct WfmScratch {
    dt: DistanceTransform,
    filter: Option<GaussianFilter>,
    gt: Vec<bool>,
    e: Vec<f64>,
    et: Vec<f64>,
    ea: Vec<f64>,
    /// `2 − exp(α·√d²)` by squared distance `d²`, filled as met (NaN: not
    /// yet): the same values as computing them, one `exp` per distance.
    importance: Vec<f64>,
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
    let sum_y = s.gt.iter().filter(|&&y| y).count();
    if sum_y == 0 || !s.dt.compute_slice(&s.gt, rows, cols)? {
        return Ok(None);
    }
    // E = |Ŷ − Y|; Et(x) = E(x) on the annotation, else E at its nearest pixel.
    s.e.clear();
    s.e.extend(
        contiguous(pred)
            .iter()
            .zip(&s.gt)
            .map(|(&p, &y)| (p - f64::from(u8::from(y))).abs()),
    );
    s.et.clear();
    let (near_r, near_c) = (s.dt.nearest_rows(), s.dt.nearest_cols());
    let e = &s.e;
    s.et.extend(
        near_r
            .iter()
            .zip(near_c)
            .map(|(&r, &c)| e[r as usize * cols + c as usize]),
    );
    // EA = Et ∗ K.
    let filter = match &mut s.filter {
        Some(f) if f.matches(params.kernel_size, params.sigma) => f,
        slot => slot.insert(GaussianFilter::new(params.kernel_size, params.sigma)?),
    };
    filter.apply(&s.et, rows, cols, &mut s.ea)?;
    let alpha = 0.5f64.ln() / 5.0;
    let (mut fnw, mut fpw) = (Sum::default(), Sum::default());
    for r in 0..rows {
        for c in 0..cols {
            let i = r * cols + c;
            if s.gt[i] {
                fnw.add(s.e[i].min(s.ea[i]));
            } else if s.e[i] != 0.0 {
                // Where the prediction is right (E = 0) Ew is 0 whatever B is.
                let dr = r.abs_diff(near_r[i] as usize);
                let dc = c.abs_diff(near_c[i] as usize);
                let d2 = dr * dr + dc * dc;
                if d2 >= s.importance.len() {
                    s.importance.resize(d2 + 1, f64::NAN);
                }
                let mut b = s.importance[d2];
                if b.is_nan() {
                    b = 2.0 - (alpha * (d2 as f64).sqrt()).exp();
                    s.importance[d2] = b;
                }
                fpw.add(s.e[i] * b);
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
