//! The reference weighted F-beta: the definition step by step on the whole
//! image, with the direct 2-D convolution (slow, literal, the yardstick of
//! the fast path).

use ndarray::ArrayView2;

use super::{FbetaParams, FbetaResult, alpha};
use crate::metrics::edt::DistanceTransform;
use crate::metrics::errors::{MeasureError, same_size};
use crate::metrics::exact_sum::ExactSum;
use crate::metrics::filter::{convolve, kernel_of};

/// The reference weighted F-beta: docs/metrics.md §2 steps 1–10 literally, on the
/// whole image, with the direct 2-D convolution. `gt` is the annotation `Y`
/// of one class, `pred` the prediction `Ŷ` with values in `[0, 1]`. `None`
/// when `Y` has no pixel (the measure is undefined).
///
/// Allocates full-size maps; for label masks use [`weighted_fbeta_class`](super::weighted_fbeta_class).
///
/// ```
/// use ndarray::array;
/// use affmetrics::{FbetaParams, metrics::weighted_fbeta};
/// // One annotated pixel, found; one false positive 5 pixels away:
/// // B = 2 − exp(5α) = 1.5, so FPw = 1.5, TPw = 1, P = 1/2.5, R = 1, F = 4/7.
/// let gt = array![[true, false, false, false, false, false]];
/// let pred = array![[1.0, 0.0, 0.0, 0.0, 0.0, 1.0]];
/// let r = weighted_fbeta(gt.view(), pred.view(), &FbetaParams::default()).unwrap().unwrap();
/// assert!((r.fpw - 1.5).abs() < 1e-12 && r.fnw == 0.0 && r.recall == 1.0);
/// assert!((r.fbeta - 4.0 / 7.0).abs() < 1e-12);
/// assert_eq!(weighted_fbeta(array![[false]].view(), array![[1.0]].view(), &FbetaParams::default()), Ok(None));
/// ```
///
/// Views of different shapes, a prediction value outside `[0, 1]` (NaN
/// included) and parameters outside their domain ([`FbetaParams::check`])
/// are an error.
pub fn weighted_fbeta(
    gt: ArrayView2<bool>,
    pred: ArrayView2<f64>,
    params: &FbetaParams,
) -> Result<Option<FbetaResult>, MeasureError> {
    same_size(pred.dim(), gt.dim())?;
    params.check()?;
    if let Some(v) = pred.iter().find(|v| !(0.0..=1.0).contains(*v)) {
        return Err(MeasureError::invalid(format!(
            "the prediction map holds {v}: its values must lie in [0, 1]"
        )));
    }
    let sum_y = gt.iter().filter(|&&y| y).count();
    let mut dt = DistanceTransform::new();
    if sum_y == 0 || !dt.compute(gt)? {
        return Ok(None);
    }
    // 1. E = |Ŷ − Y|
    let e = ndarray::Zip::from(&pred)
        .and(&gt)
        .map_collect(|&p, &y| (p - f64::from(u8::from(y))).abs());
    // 3. Et
    let et = ndarray::Array2::from_shape_fn(gt.dim(), |(r, c)| {
        if gt[[r, c]] {
            e[[r, c]]
        } else {
            e[dt.nearest(r, c)]
        }
    });
    // 4. EA = Et ∗ K
    let ea = convolve(
        et.view(),
        kernel_of(params.kernel_size, params.sigma).view(),
    );
    let a = alpha();
    let (mut fnw, mut fpw) = (ExactSum::default(), ExactSum::default());
    for ((r, c), &y) in gt.indexed_iter() {
        // 5.–7.
        let (min_e_ea, b) = if y {
            (e[[r, c]].min(ea[[r, c]]), 1.0)
        } else {
            (e[[r, c]], 2.0 - (a * dt.distance(r, c)).exp())
        };
        let ew = min_e_ea * b;
        // 8.
        if y {
            fnw.add_value(ew);
        } else {
            fpw.add_value(ew);
        }
    }
    Ok(Some(FbetaResult::from_weighted_errors(
        sum_y as f64,
        fnw.value(),
        fpw.value(),
        params,
    )))
}
