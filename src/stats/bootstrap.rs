//! The percentile bootstrap over images (Efron and Tibshirani, "An
//! Introduction to the Bootstrap", 1993, ch. 13) of every dataset-level value.

use crate::measure::PerMetric;
use serde::Serialize;

use crate::classes::ClassSet;
use crate::error::{Error, Result};
use crate::measure::{Intervals, Metric};
use crate::per_image::ImageScores;
use crate::summary::{MetricSet, Summary};

use super::dense::{self, Dense, Layout, M};
use super::groups::{Resampling, gather};
use super::rng::{Rng, STREAM_BOOTSTRAP};
use super::{Estimate, METRICS, check_draws, check_level, estimate, metric_index, replicate_rows};
use crate::measure::ResamplingUnit;

/// Settings of a bootstrap.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct BootstrapOptions {
    /// Number of resamples `B` (e.g. 1000; 10,000 for p-values near 0.01).
    pub resamples: usize,
    /// Confidence level of the intervals, in `(0, 1)` (e.g. 0.95).
    pub level: f64,
    /// Seed: the same seed gives the same intervals on any machine and with
    /// any number of threads.
    pub seed: u64,
}

impl Default for BootstrapOptions {
    /// 1000 resamples, 95 % intervals, seed 0.
    fn default() -> Self {
        Self {
            resamples: 1000,
            level: 0.95,
            seed: 0,
        }
    }
}

impl BootstrapOptions {
    /// The options, checked: at least one and at most
    /// [`MAX_RESAMPLES`](super::MAX_RESAMPLES) resamples, a level strictly
    /// between 0 and 1.
    ///
    /// ```
    /// use affmetrics::BootstrapOptions;
    /// assert!(BootstrapOptions::new(1000, 0.95, 7).is_ok());
    /// let e = BootstrapOptions::new(1000, 1.0, 7).unwrap_err();
    /// assert!(e.to_string().contains("strictly between 0 and 1"));
    /// ```
    pub fn new(resamples: usize, level: f64, seed: u64) -> Result<Self> {
        let o = Self {
            resamples,
            level,
            seed,
        };
        o.check().map(|()| o)
    }

    /// `Ok` when the options lie in their domains (see [`BootstrapOptions::new`]).
    pub fn check(&self) -> Result<()> {
        if self.resamples == 0 {
            return Err(Error::Config(
                "the bootstrap needs at least one resample".into(),
            ));
        }
        check_draws("bootstrap resamples", self.resamples)?;
        check_level(self.level)
    }
}

/// One class's values and intervals.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ClassEstimates {
    /// Class id.
    pub id: usize,
    /// Class name.
    pub name: String,
    /// Whether it is the background (left out of the means).
    pub background: bool,
    /// Each measure's estimate.
    pub metrics: PerMetric<Estimate>,
}

/// The result of [`bootstrap`].
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct BootstrapSummary {
    /// The settings used.
    pub options: BootstrapOptions,
    /// Number of images resampled.
    pub images: usize,
    /// What was resampled: the images, or whole groups of them (and how
    /// many groups); in JSON `"resampling_unit"` and `"groups"`,
    /// left out for the image unit (documents without grouping unchanged).
    #[serde(flatten, skip_serializing_if = "ResamplingUnit::is_image")]
    pub unit: ResamplingUnit,
    /// The point estimates: exactly `Accumulator::finish` of all images.
    pub summary: Summary,
    /// Per class, in id order (background included).
    pub classes: Vec<ClassEstimates>,
    /// The means over the non-background classes.
    pub mean: PerMetric<Estimate>,
}

impl BootstrapSummary {
    /// The estimate of measure `m` for class `id`.
    ///
    /// # Panics
    /// If `id` is not a class id.
    pub fn class(&self, id: usize, m: Metric) -> &Estimate {
        self.classes[id].metrics.get(m)
    }

    /// The estimate of the mean of measure `m` over the non-background classes.
    pub fn mean(&self, m: Metric) -> &Estimate {
        self.mean.get(m)
    }

    /// The `bootstrap` object of a JSON summary document: `{"resamples",
    /// "level", "seed"}`, and `"resampling_unit"`, `"groups"` when whole
    /// groups of images were resampled.
    pub fn settings_json(&self) -> serde_json::Value {
        let o = &self.options;
        let mut v = serde_json::json!({"resamples": o.resamples, "level": o.level, "seed": o.seed});
        super::groups::add_unit_json(&mut v, &self.unit);
        v
    }
}

/// Draws one bootstrap resample of `n` images as multiplicities: `weights[i]`
/// = how many of the `n` draws (uniform, with replacement) picked image `i`.
pub(crate) fn draw_weights(seed: u64, replicate: usize, weights: &mut [u32]) {
    let n = weights.len() as u64;
    weights.fill(0);
    let mut rng = Rng::for_replicate(seed, STREAM_BOOTSTRAP, replicate as u64);
    for _ in 0..n {
        weights[rng.below(n) as usize] += 1;
    }
}

/// Percentile bootstrap intervals of every dataset-level value.
///
/// The images are first sorted by key (so the result does not depend on file
/// order). Resample `b` (`b = 0..B`) draws `n` image indices uniformly with
/// replacement from a xoshiro256++ generator seeded by `(seed, b)`, and
/// computes from the resampled images, each counted as often as drawn:
/// `J_c = ΣTP/(ΣTP+ΣFP+ΣFN)`, `P_c`, `R_c`, `Dice_c` from the summed counts;
/// `F^w_β(c)` = mean of the per-image values over the drawn images whose
/// annotation holds `c`; and per measure the mean over the non-background
/// classes of the values defined in that resample. The interval of level
/// `1 − α` is `[Q(α/2), Q(1−α/2)]` of the `B` replicate values, `Q` the
/// linear-interpolation quantile ([`quantile_sorted`](super::quantile_sorted),
/// NumPy's default).
///
/// `metrics` says which families to resample; every image must hold them for
/// `classes.len()` classes. Resamples run in parallel (rayon, in the current
/// pool); each depends only on `(seed, b)`, so any thread count gives
/// identical results.
///
/// ```
/// use affmetrics::ClassSet;
/// use affmetrics::Metric;
/// use affmetrics::per_image::ImageScores;
/// use affmetrics::{BootstrapOptions, bootstrap};
/// use affmetrics::MetricSet;
///
/// // F-beta only: class 1 is in three of the four annotations.
/// let f = [Some(0.2), Some(0.4), None, Some(0.9)];
/// let images: Vec<ImageScores> = f.iter().enumerate().map(|(i, &v)| ImageScores {
///     key: format!("{i}"), counts: None, fwb: Some(vec![None, v]),
/// }).collect();
/// let metrics = MetricSet { jaccard: false, fwb: true };
/// let opts = BootstrapOptions { resamples: 500, level: 0.95, seed: 7 };
/// let b = bootstrap(&images, &ClassSet::numbered(2).unwrap(), metrics, &opts).unwrap();
/// let e = b.class(1, Metric::Fwb);
/// assert_eq!(e.value, Some(0.5)); // (0.2 + 0.4 + 0.9) / 3
/// let ci = e.ci.unwrap();
/// assert!(0.2 <= ci.lo && ci.lo < 0.5 && 0.5 < ci.hi && ci.hi <= 0.9);
/// assert!(e.defined < 500); // a few resamples drew image 2 only
/// assert_eq!(b.mean(Metric::Fwb).value, Some(0.5));
/// assert_eq!(b.class(1, Metric::Jaccard).ci, None); // not computed
/// ```
pub fn bootstrap(
    images: &[ImageScores],
    classes: &ClassSet,
    metrics: MetricSet,
    opts: &BootstrapOptions,
) -> Result<BootstrapSummary> {
    bootstrap_by(images, classes, metrics, opts, &Resampling::Images)
}

/// [`bootstrap`] with a choice of resampling unit. With
/// [`Resampling::Groups`] it is the block (cluster) bootstrap: the images
/// (sorted by key) are gathered into `G` groups, numbered by name, and
/// resample `b` draws `G` group indices uniformly with replacement from the
/// generator of [`bootstrap`]; every image of a drawn group enters with the
/// group's multiplicity. The values are recomputed as in [`bootstrap`].
/// Fewer than two groups is an error. With [`Resampling::Images`] it is
/// [`bootstrap`], bit for bit.
///
/// ```
/// use affmetrics::{BootstrapOptions, ClassCounts, ClassSet, per_image::ImageScores};
/// use affmetrics::{stats::GroupBy, Metric, MetricSet, stats::Resampling, stats::bootstrap_by};
///
/// // Four sequences of five identical frames each.
/// let images: Vec<_> = (0..20).map(|i| {
///     let tp = [2, 5, 6, 9][i / 5];
///     ImageScores {
///         key: format!("seq{}/{:03}", i / 5, i % 5),
///         counts: Some(vec![
///             ClassCounts { tp: 90, fp: 0, fn_: 0, tn: 10 },
///             ClassCounts { tp, fp: 10 - tp, fn_: 10 - tp, tn: 80 + tp },
///         ]),
///         fwb: None,
///     }
/// }).collect();
/// let classes = ClassSet::numbered(2).unwrap();
/// let metrics = MetricSet { jaccard: true, fwb: false };
/// let opts = BootstrapOptions { resamples: 1000, level: 0.9, seed: 1 };
/// let by_seq = Resampling::Groups("dir:1".parse::<GroupBy>().unwrap());
/// let g = bootstrap_by(&images, &classes, metrics, &opts, &by_seq).unwrap();
/// assert_eq!(g.unit.groups, Some(4));
/// assert_eq!(g.unit.unit, "group (dir:1)");
/// let f = bootstrap_by(&images, &classes, metrics, &opts, &Resampling::Images).unwrap();
/// let width = |b: &affmetrics::stats::BootstrapSummary| {
///     let ci = b.class(1, Metric::Jaccard).ci.unwrap();
///     ci.hi - ci.lo
/// };
/// assert!(width(&g) > 1.5 * width(&f));
/// ```
pub fn bootstrap_by(
    images: &[ImageScores],
    classes: &ClassSet,
    metrics: MetricSet,
    opts: &BootstrapOptions,
    resampling: &Resampling,
) -> Result<BootstrapSummary> {
    opts.check()?;
    let sorted = dense::sorted_by_key(images, "the run")?;
    dense::validate(&sorted, classes, metrics, "the run")?;
    let (groups, unit) = gather(sorted.iter().map(|im| im.key.as_str()), resampling)?;
    let summary = dense::accumulate(&sorted, classes.len(), metrics)?.finish(classes);
    let layout = Layout::new(classes, metrics);
    let data = Dense::new(layout, &sorted);
    let data = match &groups {
        Some(g) => data.grouped(g.member(), g.len()),
        None => data,
    };
    let width = layout.stat_len();
    let n = data.rows;
    let reps = replicate_rows(
        opts.resamples,
        width,
        || (vec![0u32; n], vec![0.0; layout.width()]),
        |(weights, sums), b, row| {
            draw_weights(opts.seed, b, weights);
            data.weighted_sums(weights, sums);
            layout.statistic(sums, row);
        },
    )?;
    Ok(assemble(summary, *opts, sorted.len(), unit, &reps, width))
}

fn assemble(
    summary: Summary,
    options: BootstrapOptions,
    images: usize,
    unit: ResamplingUnit,
    reps: &[f64],
    width: usize,
) -> BootstrapSummary {
    let n_classes = summary.classes.len();
    let classes = summary
        .classes
        .iter()
        .map(|c| ClassEstimates {
            id: c.id,
            name: c.name.clone(),
            background: c.background,
            metrics: PerMetric::from_fn(|m| {
                let col = c.id * M + metric_index(m);
                estimate(c.value(m), reps, width, col, options.level)
            }),
        })
        .collect();
    let mean = PerMetric::from_fn(|m| {
        let col = n_classes * M + metric_index(m);
        estimate(summary.mean.value(m), reps, width, col, options.level)
    });
    debug_assert_eq!(METRICS.len(), M);
    BootstrapSummary {
        options,
        images,
        unit,
        summary,
        classes,
        mean,
    }
}

// Defined here rather than in summary.rs so that the arrows run one way:
// the bootstrap reads summaries; a summary knows nothing of the bootstrap.
impl Summary {
    /// Attaches the percentile intervals of a bootstrap of the same run to
    /// every class and to the mean (what `score --bootstrap` shows).
    pub fn attach_intervals(&mut self, b: &BootstrapSummary) {
        let pick = |e: &Estimate| e.ci.map(|i| [i.lo, i.hi]);
        for c in &mut self.classes {
            c.intervals = Some(Intervals(PerMetric::from_fn(|m| pick(b.class(c.id, m)))));
        }
        self.mean.intervals = Some(Intervals(PerMetric::from_fn(|m| pick(b.mean(m)))));
        self.interval_groups = b.unit.is_grouped().then(|| b.unit.clone());
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn weights_are_a_resample() {
        let mut w = vec![0u32; 50];
        draw_weights(3, 9, &mut w);
        assert_eq!(w.iter().sum::<u32>(), 50);
        let mut again = vec![7u32; 50];
        draw_weights(3, 9, &mut again);
        assert_eq!(w, again);
        draw_weights(3, 10, &mut again);
        assert_ne!(w, again);
    }
}
