//! Uncertainty of dataset-level scores: percentile bootstrap intervals over
//! images, paired comparisons of two runs on the same test set (paired
//! bootstrap and approximate randomisation), and scores binned by object
//! occupancy. Everything works on the per-image records
//! ([`ImageScores`](crate::per_image::ImageScores)), never on masks.
//!
//! The resampling unit is the image — a resample draws `n` of the `n` images
//! with replacement — or, with [`Resampling::Groups`], a group of images
//! named from the keys (the frames of one video: [`bootstrap_by`],
//! [`compare_paired_by`]). Each resample recomputes every dataset-level value exactly as
//! [`Accumulator::finish`](crate::summary::Accumulator::finish) does — J, P,
//! R and Dice from the summed counts, F^w_β as the mean over the images whose
//! annotation holds the class, and the means over the non-background classes
//! of the defined values. `docs/statistics.md` says what the intervals and
//! p-values mean and how to report them.
//!
//! ```
//! use affmetrics::ClassSet;
//! use affmetrics::Metric;
//! use affmetrics::ClassCounts;
//! use affmetrics::per_image::ImageScores;
//! use affmetrics::{BootstrapOptions, bootstrap};
//! use affmetrics::MetricSet;
//!
//! let image = |key: &str, tp| ImageScores {
//!     key: key.into(),
//!     counts: Some(vec![
//!         ClassCounts { tp: 90, fp: 0, fn_: 0, tn: 10 },
//!         ClassCounts { tp, fp: 10 - tp, fn_: 10 - tp, tn: 80 + tp },
//!     ]),
//!     fwb: None,
//!     boundary: None,
//! };
//! let images: Vec<_> = (0..10).map(|i| image(&format!("im{i}"), i)).collect();
//! let classes = ClassSet::numbered(2).unwrap();
//! let metrics = MetricSet { jaccard: true, fwb: false };
//! let opts = BootstrapOptions { resamples: 200, level: 0.9, seed: 1 };
//! let b = bootstrap(&images, &classes, metrics, &opts).unwrap();
//! let j = b.class(1, Metric::Jaccard);
//! assert_eq!(j.value, Some(45.0 / 155.0)); // ΣTP / (ΣTP + ΣFP + ΣFN)
//! let ci = j.ci.unwrap();
//! assert!(ci.lo < 45.0 / 155.0 && 45.0 / 155.0 < ci.hi);
//! ```

mod bins;
mod bootstrap;
mod correction;
mod dense;
mod groups;
mod paired;
mod pairing;
mod quantile;
mod rng;

use serde::Serialize;

use crate::measure::Metric;

pub use crate::measure::ResamplingUnit;
pub use bins::{BinEdges, BinSummary, OccupancyBins, occupancy_bins};
pub use bootstrap::{
    BootstrapOptions, BootstrapSummary, BoundaryEstimates, ClassEstimates, bootstrap, bootstrap_by,
};
pub use correction::{Correction, adjust_p_values};
pub(crate) use groups::add_unit_json;
pub use groups::{FEW_GROUPS, GroupBy, Groups, MAX_PATTERN_LEN, Pattern, Resampling};
pub use paired::{
    ClassDifferences, Difference, FEW_PAIRED_IMAGES, PairedComparison, PairedOptions,
    compare_paired, compare_paired_by, correct_family,
};
pub use quantile::{Interval, percentile_interval, quantile_sorted};
pub(crate) use quantile::{interval_of, quantile_of};

/// The measures the resampling methods compute, in [`Metric::ALL`] order.
pub(crate) const METRICS: [Metric; 5] = Metric::ALL;

fn metric_index(m: Metric) -> usize {
    m.index()
}

/// A dataset-level value with its bootstrap percentile interval.
///
/// `value` is the point estimate on the full test set (exactly what
/// [`Accumulator::finish`](crate::summary::Accumulator::finish) gives).
/// `ci` is `[Q(α/2), Q(1−α/2)]` of the replicate values, `α = 1 − level`,
/// `Q` the linear-interpolation quantile ([`quantile_sorted`]). A replicate
/// in which the value is undefined (e.g. a recall whose class no resampled
/// annotation holds) is left out, so the interval is conditional on the value
/// being defined; `defined` says in how many replicates it was.
///
/// ```
/// let e = affmetrics::stats::Estimate { value: Some(0.5), ci: None, defined: 0 };
/// assert_eq!(serde_json::to_string(&e).unwrap(), r#"{"value":0.5,"ci":null,"defined":0}"#);
/// ```
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Estimate {
    /// The point estimate; `None` where undefined or not computed.
    pub value: Option<f64>,
    /// The percentile interval; `None` when `value` is `None` or no replicate
    /// defines the value.
    pub ci: Option<Interval>,
    /// Number of replicates in which the value was defined.
    pub defined: usize,
}

impl Estimate {
    /// No value, no interval.
    pub const UNDEFINED: Estimate = Estimate {
        value: None,
        ci: None,
        defined: 0,
    };
}

/// Checks a confidence level.
/// The most resamples (or permutations) one run draws, as the command
/// line's `--bootstrap` and `--permutations` allow: each draw keeps a row of
/// replicate values, so a count near `usize::MAX` would overflow the table.
pub const MAX_RESAMPLES: usize = 1_000_000;

/// `Err(Config)` unless `n ≤ MAX_RESAMPLES`.
fn check_draws(what: &str, n: usize) -> crate::error::Result<()> {
    if n <= MAX_RESAMPLES {
        Ok(())
    } else {
        Err(crate::error::Error::Config(format!(
            "{n} {what}: at most {MAX_RESAMPLES} (1000 is usual; 10000 for p-values near 0.01)"
        )))
    }
}

fn check_level(level: f64) -> crate::error::Result<()> {
    if level > 0.0 && level < 1.0 {
        Ok(())
    } else {
        Err(crate::error::Error::Config(format!(
            "confidence level {level} must lie strictly between 0 and 1 (e.g. 0.95)"
        )))
    }
}

/// The defined (non-NaN) values of column `col` of a row-major matrix of
/// replicate rows of `width` values.
fn column(reps: &[f64], width: usize, col: usize) -> Vec<f64> {
    reps.iter()
        .skip(col)
        .step_by(width.max(1))
        .copied()
        .filter(|v| !v.is_nan())
        .collect()
}

/// The estimate of `value` from column `col` of the replicates.
fn estimate(value: Option<f64>, reps: &[f64], width: usize, col: usize, level: f64) -> Estimate {
    let mut v = column(reps, width, col);
    let defined = v.len();
    Estimate {
        value,
        ci: value.and_then(|_| interval_of(&mut v, level)),
        defined,
    }
}

/// The flag that stops resampling early (see [`set_cancel_flag`]).
static CANCEL: std::sync::OnceLock<&'static std::sync::atomic::AtomicBool> =
    std::sync::OnceLock::new();

/// Makes the resampling methods ([`bootstrap`], [`compare_paired`]) watch
/// `flag`: once it is set (e.g. by a Ctrl-C handler) they stop between
/// replicates and return [`Error::Interrupted`](crate::error::Error::Interrupted).
/// Set once per process; later calls are ignored.
pub fn set_cancel_flag(flag: &'static std::sync::atomic::AtomicBool) {
    let _ = CANCEL.set(flag);
}

fn cancelled() -> bool {
    CANCEL
        .get()
        .is_some_and(|f| f.load(std::sync::atomic::Ordering::Relaxed))
}

/// Computes `count` replicate rows of `width` values in parallel (rayon),
/// row `b` written by `f(scratch, b, row)`. Each row depends only on `b`, so
/// the result is the same for any thread count. Stops early, with
/// `Err(Interrupted)`, once the cancel flag is set.
fn replicate_rows<S, I, F>(
    count: usize,
    width: usize,
    init: I,
    f: F,
) -> crate::error::Result<Vec<f64>>
where
    I: Fn() -> S + Sync + Send,
    F: Fn(&mut S, usize, &mut [f64]) + Sync + Send,
{
    use rayon::prelude::*;
    let cells = count.checked_mul(width).ok_or_else(|| {
        crate::error::Error::Config(format!("{count} replicates of {width} values overflow"))
    })?;
    let mut out = vec![f64::NAN; cells];
    if width > 0 {
        out.par_chunks_mut(width)
            .enumerate()
            .for_each_init(init, |s, (b, row)| {
                if !cancelled() {
                    f(s, b, row);
                }
            });
    }
    if cancelled() {
        return Err(crate::error::Error::Interrupted);
    }
    Ok(out)
}
