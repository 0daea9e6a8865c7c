//! Salient-object measures of soft maps, equal to PySODMetrics' (to 1e-12): MAE,
//! S-measure, E-measure, F-measure (adaptive, mean, max, precision–recall
//! curves) and the weighted F-measure; docs/metrics.md §10 and docs/sod.md.
//!
//! A prediction is a map in `[0, 1]` (8/16-bit PNGs divided by 255 or
//! 65535, float NPY as is), min–max normalised unless constant; the
//! annotation is foreground where it exceeds a threshold (128 on the 8-bit
//! scale). Every function here takes the prepared map and annotation as
//! [`ndarray`] views; [`measure_soft`] computes them all for one image, and
//! [`SodAccumulator`] averages images exactly and merges across shards.
//!
//! ```
//! use ndarray::array;
//! use affmetrics::sod::{SodAccumulator, SodOptions, SodScratch, measure_soft};
//! let opts = SodOptions::default();
//! let gt = array![[false, true], [true, true]];
//! let pred = array![[0.0, 1.0], [1.0, 1.0]];
//! let scores = measure_soft(pred.view(), gt.view(), &opts, &mut SodScratch::default()).unwrap();
//! assert_eq!(scores.mae, 0.0);
//! let mut acc = SodAccumulator::new();
//! acc.add(&scores, &opts).unwrap();
//! let summary = acc.finish(&opts).unwrap();
//! assert_eq!(summary.fmeasure.max, 1.0);
//! ```

mod accumulate;
mod curves;
mod kernels;
#[cfg(test)]
mod level_tests;
mod levels;
mod npy;
mod read;
mod report;
mod run;
#[cfg(test)]
mod tests;
mod wfm;

use ndarray::ArrayView2;
use serde::{Deserialize, Serialize};

pub use accumulate::{SodAccumulator, SodCurves, SodSummary, ThresholdSummary};
pub use curves::{
    ImageCurves, THRESHOLDS, ThresholdCounts, emeasure_at, emeasure_from_counts, fmeasure_at,
};
pub use kernels::{adaptive_threshold, mae, normalize_prediction, smeasure};
pub use npy::NpyKind;
pub use npy::parse_npy_f64;
pub use read::{SoftReader, gt_foreground};
pub use report::{SodCsvWriter, curves_csv, read_curves_csv, sod_csv, sod_json, sod_table};
pub use run::{SodImageRecord, SodRun};
pub use wfm::{WfmScratch, weighted_fmeasure};

use crate::metrics::FbetaParams;

/// The choices of an evaluation; the defaults are PySODMetrics'.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct SodOptions {
    /// Annotation foreground: values above this on the 8-bit scale (128;
    /// a 16-bit value `v` is compared as `v / 257`).
    pub gt_threshold: u8,
    /// Min–max normalise each prediction unless constant (PySODMetrics'
    /// `prepare_data`; default true).
    pub normalize: bool,
    /// α of the S-measure (0.5).
    pub alpha: f64,
    /// β² of the F-measure (0.3; PySODMetrics calls it `beta`).
    pub fm_beta2: f64,
    /// β of the weighted F-measure (1: PySODMetrics' `beta` is this β²).
    pub wfm_beta: f64,
    /// Leave images whose annotation is empty out of the weighted
    /// F-measure's mean, where PySODMetrics counts them as 0 (default false).
    pub wfm_skip_empty: bool,
}

impl Default for SodOptions {
    fn default() -> Self {
        Self {
            gt_threshold: 128,
            normalize: true,
            alpha: 0.5,
            fm_beta2: 0.3,
            wfm_beta: 1.0,
            wfm_skip_empty: false,
        }
    }
}

/// One image's measures.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SodScores {
    /// Mean absolute error.
    pub mae: f64,
    /// S-measure.
    pub smeasure: f64,
    /// Weighted F-measure; `None` when the annotation is empty (PySODMetrics
    /// counts those images as 0).
    pub wfmeasure: Option<f64>,
    /// F-measure at the adaptive threshold.
    pub fm_adaptive: f64,
    /// E-measure at the adaptive threshold.
    pub em_adaptive: f64,
    /// The per-level counts the curves come from.
    pub counts: ThresholdCounts,
}

impl SodScores {
    /// The image's own curves (F-measure weighted by `beta2`).
    pub fn curves(&self, beta2: f64) -> ImageCurves {
        self.counts.curves(beta2)
    }
}

/// Reusable buffers of [`measure_soft`]: keep one per thread.
#[derive(Debug, Clone, Default)]
pub struct SodScratch {
    wfm: WfmScratch,
    levels: levels::LevelScratch,
}

/// Every measure of one image: `pred` the prepared map in `[0, 1]` (after
/// [`normalize_prediction`] where wanted), `gt` the annotation.
///
/// A map of at most 4,096 distinct values (every map read from an 8-bit
/// image) is measured from its pixel counts per value: its sums add each
/// distinct term once, times its count, with a compensated dot product, and
/// agree with the per-pixel sums of [`mae`], [`smeasure`] and
/// [`adaptive_threshold`] to about one rounding; the weighted F-measure and
/// every count are the same either way.
///
/// # Errors
/// [`MeasureError::SizeMismatch`] when the shapes differ;
/// [`MeasureError::Invalid`] for a weighted F-measure β outside its domain.
///
/// [`MeasureError::SizeMismatch`]: crate::metrics::MeasureError::SizeMismatch
/// [`MeasureError::Invalid`]: crate::metrics::MeasureError::Invalid
pub fn measure_soft(
    pred: ArrayView2<f64>,
    gt: ArrayView2<bool>,
    opts: &SodOptions,
    scratch: &mut SodScratch,
) -> Result<SodScores, crate::metrics::MeasureError> {
    if pred.dim() != gt.dim() {
        return Err(crate::metrics::MeasureError::SizeMismatch {
            pred: pred.dim(),
            gt: gt.dim(),
        });
    }
    let (p, g) = (kernels::contiguous(pred), kernels::contiguous(gt));
    let fast = levels::measure_floats(
        &p,
        &g,
        pred.dim(),
        opts,
        &mut scratch.levels,
        &mut scratch.wfm,
    );
    match fast {
        Some(scores) => scores,
        None => measure_pixels(pred, gt, opts, scratch),
    }
}

/// [`measure_soft`] of an integer map: levels `0..=max` (a PNG's), divided
/// by `max` and min–max normalised when `opts.normalize` says, then
/// measured as [`measure_soft`] measures that map — without making it.
///
/// ```
/// use ndarray::array;
/// use affmetrics::sod::{SodOptions, SodScratch, measure_levels, measure_soft, normalize_prediction};
/// let (opts, mut scratch) = (SodOptions::default(), SodScratch::default());
/// let gt = array![[false, true], [true, true]];
/// let levels = array![[10u16, 200], [255, 90]];
/// let map = normalize_prediction(levels.mapv(|v| f64::from(v) / 255.0).view());
/// assert_eq!(
///     measure_levels(levels.view(), 255, gt.view(), &opts, &mut scratch),
///     measure_soft(map.view(), gt.view(), &opts, &mut scratch),
/// );
/// ```
///
/// # Errors
/// As [`measure_soft`]; [`MeasureError::Invalid`] for a level above `max`
/// or a `max` of 0.
///
/// [`MeasureError::Invalid`]: crate::metrics::MeasureError::Invalid
pub fn measure_levels(
    pred: ArrayView2<u16>,
    max: u16,
    gt: ArrayView2<bool>,
    opts: &SodOptions,
    scratch: &mut SodScratch,
) -> Result<SodScores, crate::metrics::MeasureError> {
    use crate::metrics::MeasureError;
    if pred.dim() != gt.dim() {
        return Err(MeasureError::SizeMismatch {
            pred: pred.dim(),
            gt: gt.dim(),
        });
    }
    if max == 0 {
        return Err(MeasureError::invalid(
            "the largest level of a map must be at least 1",
        ));
    }
    let (p, g) = (kernels::contiguous(pred), kernels::contiguous(gt));
    let fast = levels::measure_integers(
        &p,
        max,
        &g,
        pred.dim(),
        opts,
        &mut scratch.levels,
        &mut scratch.wfm,
    );
    if let Some(scores) = fast {
        return scores;
    }
    if let Some(v) = p.iter().find(|&&v| v > max) {
        return Err(MeasureError::invalid(format!(
            "a map of levels 0..={max} holds the level {v}"
        )));
    }
    let scale = f64::from(max);
    let map = pred.mapv(|v| f64::from(v) / scale);
    let map = if opts.normalize {
        normalize_prediction(map.view())
    } else {
        map
    };
    measure_soft(map.view(), gt, opts, scratch)
}

/// [`measure_soft`] pixel by pixel (shapes checked): the path of maps of
/// many distinct values, and the reference of the counted one.
fn measure_pixels(
    pred: ArrayView2<f64>,
    gt: ArrayView2<bool>,
    opts: &SodOptions,
    scratch: &mut SodScratch,
) -> Result<SodScores, crate::metrics::MeasureError> {
    let threshold = adaptive_threshold(pred);
    // The adaptive F- and E-measure keep the same pixels.
    let (tp, fp, gt_count) = curves::binary_counts(pred, gt, threshold);
    let params = FbetaParams {
        beta: opts.wfm_beta,
        ..FbetaParams::default()
    };
    let wfmeasure = weighted_fmeasure(pred, gt, &params, &mut scratch.wfm)?.map(|r| r.fbeta);
    Ok(SodScores {
        mae: mae(pred, gt),
        smeasure: smeasure(pred, gt, opts.alpha),
        wfmeasure,
        fm_adaptive: curves::fmeasure_from_counts(tp, fp, gt_count, opts.fm_beta2),
        em_adaptive: emeasure_from_counts(tp, fp, gt_count, gt.len() as u64),
        counts: ThresholdCounts::new(pred, gt),
    })
}
