//! The percentile bootstrap over images (Efron and Tibshirani, "An
//! Introduction to the Bootstrap", 1993, ch. 13) of every dataset-level value.

use crate::measure::PerMetric;
use serde::Serialize;

use crate::classes::ClassSet;
use crate::error::{Error, Result};
use crate::measure::{Intervals, Metric};
use crate::per_image::ImageScores;
use crate::summary::{BoundaryIntervals, MetricSet, Summary};

use super::dense::{self, BOUNDARY_VALUES, BoundaryValue, Dense, Layout, M};
use super::groups::{Resampling, gather};
#[cfg(test)]
use super::interval_of;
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
    /// The boundary measures' estimates, when the images held them.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub boundary: Option<BoundaryEstimates>,
}

/// The estimates of the boundary measures of a class or of the mean
/// (docs/metrics.md §7–§9), each resampled as the other measures are:
/// Boundary IoU as `ΣI / ΣU` of the drawn images, the boundary F, HD95 and
/// ASSD as means over the drawn images where each is defined.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct BoundaryEstimates {
    /// Boundary IoU.
    pub boundary_iou: Estimate,
    /// The mean boundary F.
    pub bf: Estimate,
    /// The mean HD95.
    pub hd95: Estimate,
    /// The mean ASSD.
    pub assd: Estimate,
}

impl BoundaryEstimates {
    fn from_fn(mut f: impl FnMut(BoundaryValue) -> Estimate) -> Self {
        Self {
            boundary_iou: f(BoundaryValue::Iou),
            bf: f(BoundaryValue::Bf),
            hd95: f(BoundaryValue::Hd95),
            assd: f(BoundaryValue::Assd),
        }
    }

    fn intervals(&self) -> BoundaryIntervals {
        let pick = |e: &Estimate| e.ci.map(|i| [i.lo, i.hi]);
        BoundaryIntervals {
            boundary_iou_ci: pick(&self.boundary_iou),
            bf_ci: pick(&self.bf),
            hd95_ci: pick(&self.hd95),
            assd_ci: pick(&self.assd),
        }
    }
}

/// The point value `v` of a class's or the mean's boundary measures.
fn boundary_value(
    iou: Option<f64>,
    bf: Option<f64>,
    hd95: Option<f64>,
    assd: Option<f64>,
    v: BoundaryValue,
) -> Option<f64> {
    match v {
        BoundaryValue::Iou => iou,
        BoundaryValue::Bf => bf,
        BoundaryValue::Hd95 => hd95,
        BoundaryValue::Assd => assd,
    }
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
    /// The means of the boundary measures, when the images held them.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub mean_boundary: Option<BoundaryEstimates>,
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
/// annotation holds `c`; when the images hold the boundary measures (every
/// one or none must), Boundary IoU `ΣI/ΣU` and the means of the boundary F,
/// HD95 and ASSD over the drawn images where each is defined; and per measure the mean over the non-background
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
///     key: format!("{i}"), counts: None, fwb: Some(vec![None, v]), boundary: None,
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
///         boundary: None,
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
    let boundary = dense::holds_boundary(&sorted, "the run")?;
    dense::validate(&sorted, classes, metrics, boundary, "the run")?;
    let (groups, unit) = gather(sorted.iter().map(|im| im.key.as_str()), resampling)?;
    let summary = dense::accumulate(&sorted, classes.len(), metrics, boundary)?.finish(classes);
    let layout = Layout::new(classes, metrics).with_boundary(boundary);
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
    Ok(assemble(summary, *opts, sorted.len(), unit, &reps, &layout))
}

fn assemble(
    summary: Summary,
    options: BootstrapOptions,
    images: usize,
    unit: ResamplingUnit,
    reps: &[f64],
    layout: &Layout,
) -> BootstrapSummary {
    let width = layout.stat_len();
    let n_classes = summary.classes.len();
    let boundary_of = |c: usize, value: &dyn Fn(BoundaryValue) -> Option<f64>| {
        layout.boundary.then(|| {
            BoundaryEstimates::from_fn(|v| {
                let col = layout.boundary_col(c, v);
                estimate(value(v), reps, width, col, options.level)
            })
        })
    };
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
            boundary: boundary_of(c.id, &|v| {
                let b = c.boundary?;
                boundary_value(b.boundary_iou, b.bf, b.hd95, b.assd, v)
            }),
        })
        .collect();
    let mean = PerMetric::from_fn(|m| {
        let col = n_classes * M + metric_index(m);
        estimate(summary.mean.value(m), reps, width, col, options.level)
    });
    let mean_boundary = boundary_of(n_classes, &|v| {
        let b = summary.mean.boundary?;
        boundary_value(b.boundary_iou, b.bf, b.hd95, b.assd, v)
    });
    debug_assert_eq!(METRICS.len(), M);
    debug_assert_eq!(BOUNDARY_VALUES.len(), dense::B);
    BootstrapSummary {
        options,
        images,
        unit,
        summary,
        classes,
        mean,
        mean_boundary,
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
            if let (Some(cb), Some(eb)) = (c.boundary.as_mut(), &b.classes[c.id].boundary) {
                cb.intervals = eb.intervals();
            }
        }
        self.mean.intervals = Some(Intervals(PerMetric::from_fn(|m| pick(b.mean(m)))));
        if let (Some(mb), Some(eb)) = (self.mean.boundary.as_mut(), &b.mean_boundary) {
            mb.intervals = eb.intervals();
        }
        self.interval_groups = b.unit.is_grouped().then(|| b.unit.clone());
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::metrics::{
        BoundaryCounts, BoundaryMeasures, BoundaryParams, BoundarySums, SurfaceDistances,
    };
    use crate::summary::ClassBoundary;

    /// Image `i` of a small set with every kind of boundary value: class 1
    /// always present, class 2 with undefined distances and F in some
    /// images, and no union at all in others.
    fn boundary_image(i: u64) -> ImageScores {
        let counts = vec![
            BoundaryCounts {
                intersection: 50,
                union: 60,
            },
            BoundaryCounts {
                intersection: i % 7,
                union: 10 + i % 5,
            },
            BoundaryCounts {
                intersection: 0,
                union: if i % 3 == 0 { 0 } else { 4 + i % 4 },
            },
        ];
        let d = |x: f64| {
            Some(SurfaceDistances {
                hd95: x,
                assd: x / 3.0,
            })
        };
        let distances = vec![
            d(1.0),
            d(0.5 + (i % 6) as f64),
            if i % 3 == 1 { d(9.0 + i as f64) } else { None },
        ];
        let bf = vec![
            Some(0.9),
            Some(0.1 * (i % 10) as f64),
            (i % 3 != 0).then_some(0.05 * i as f64),
        ];
        ImageScores {
            key: format!("im{i:02}"),
            counts: None,
            fwb: None,
            boundary: Some(BoundaryMeasures {
                counts,
                distances,
                bf,
            }),
        }
    }

    /// The bootstrap of the boundary measures equals a naive one: each
    /// resample's images added one by one, as often as drawn, to exact
    /// sums, the per-class values read as a run reads them, the means of
    /// the defined ones taken, and the percentiles of the replicate values.
    #[test]
    fn boundary_intervals_equal_a_naive_resampling() {
        let images: Vec<ImageScores> = (0..17).map(boundary_image).collect();
        let classes = ClassSet::numbered(3).unwrap();
        let metrics = MetricSet {
            jaccard: false,
            fwb: false,
        };
        let opts = BootstrapOptions {
            resamples: 300,
            level: 0.9,
            seed: 11,
        };
        let b = bootstrap(&images, &classes, metrics, &opts).unwrap();
        let values = |k: &ClassBoundary| [k.boundary_iou, k.bf, k.hd95, k.assd];
        // reps[c][v]: the replicate values of value v of class c (c = 3: mean).
        let mut reps = vec![vec![Vec::new(); 4]; 4];
        let mut w = vec![0u32; images.len()];
        for r in 0..opts.resamples {
            draw_weights(opts.seed, r, &mut w);
            let mut sums = BoundarySums::new(3, BoundaryParams::default());
            for (im, &k) in images.iter().zip(&w) {
                for _ in 0..k {
                    sums.add_image(im.boundary.as_ref().unwrap()).unwrap();
                }
            }
            let per: Vec<_> = (0..3)
                .map(|c| values(&ClassBoundary::of_class(&sums, c)))
                .collect();
            for v in 0..4 {
                for c in 0..3 {
                    reps[c][v].extend(per[c][v]);
                }
                let defined: Vec<f64> = (1..3).filter_map(|c| per[c][v]).collect();
                if !defined.is_empty() {
                    reps[3][v].push(defined.iter().sum::<f64>() / defined.len() as f64);
                }
            }
        }
        let estimates = |e: &BoundaryEstimates| [e.boundary_iou, e.bf, e.hd95, e.assd];
        for (c, class_reps) in reps.iter().enumerate() {
            let got = match c {
                3 => estimates(b.mean_boundary.as_ref().unwrap()),
                _ => estimates(b.classes[c].boundary.as_ref().unwrap()),
            };
            for (v, value_reps) in class_reps.iter().enumerate() {
                let mut want = value_reps.clone();
                assert_eq!(got[v].defined, want.len(), "class {c} value {v}");
                let ci = interval_of(&mut want, opts.level).unwrap();
                let ci_got = got[v].ci.unwrap();
                let close = |a: f64, b: f64| (a - b).abs() <= 1e-12 * b.abs().max(1.0);
                assert!(
                    close(ci_got.lo, ci.lo) && close(ci_got.hi, ci.hi),
                    "class {c} value {v}: {ci_got:?} vs {ci:?}"
                );
                if v == 0 && c < 3 {
                    assert_eq!(ci_got, ci, "Boundary IoU is a ratio of integer sums");
                }
            }
        }
        // The point values are the exact sums of all images.
        let mut all = BoundarySums::new(3, BoundaryParams::default());
        for im in &images {
            all.add_image(im.boundary.as_ref().unwrap()).unwrap();
        }
        for c in 0..3 {
            let want = values(&ClassBoundary::of_class(&all, c));
            let got = estimates(b.classes[c].boundary.as_ref().unwrap()).map(|e| e.value);
            assert_eq!(got, want, "class {c}");
        }
    }

    #[test]
    fn images_with_and_without_boundary_measures_are_refused() {
        let mut images: Vec<ImageScores> = (0..5).map(boundary_image).collect();
        images[3].boundary = None;
        let classes = ClassSet::numbered(3).unwrap();
        let metrics = MetricSet {
            jaccard: false,
            fwb: false,
        };
        let e = bootstrap(&images, &classes, metrics, &BootstrapOptions::default()).unwrap_err();
        assert!(
            e.to_string().contains("\"im03\": no boundary measures"),
            "{e}"
        );
        images[3] = boundary_image(3);
        images[2].boundary.as_mut().unwrap().bf.pop();
        let e = bootstrap(&images, &classes, metrics, &BootstrapOptions::default()).unwrap_err();
        assert!(
            e.to_string().contains("\"im02\": boundary measures for"),
            "{e}"
        );
    }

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
