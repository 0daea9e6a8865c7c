//! Paired comparison of two runs on the same test set: the paired bootstrap of
//! the difference `B − A` of every dataset-level value, with a two-sided
//! p-value, and the approximate randomisation (permutation) test.

use crate::measure::PerMetric;
use serde::Serialize;

use super::correction::{Correction, adjust_p_values};

use crate::classes::ClassSet;
use crate::error::{Error, Result};
use crate::per_image::ImageScores;
use crate::summary::Metric;
use crate::summary::{MetricSet, Summary};

use super::bootstrap::draw_weights;
use super::dense::{self, Dense, Layout, M};
use super::groups::{Resampling, gather};
use super::pairing::pair_by_key;
use super::rng::{Rng, STREAM_PERMUTATION};
use super::{Estimate, check_draws, check_level, column, estimate, metric_index, replicate_rows};
use crate::measure::ResamplingUnit;

/// Differences smaller than this count as equal in the permutation test
/// (absorbs the rounding of F-beta sums taken in another order).
const TIE: f64 = 1e-12;

/// Settings of a paired comparison.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct PairedOptions {
    /// Paired bootstrap resamples (0: no bootstrap; then `permutations` > 0).
    pub resamples: usize,
    /// Random permutations of the approximate randomisation test (0: none).
    pub permutations: usize,
    /// Confidence level of the intervals; differences are significant when
    /// `p < 1 − level`.
    pub level: f64,
    /// Seed of both methods (they draw from separate streams).
    pub seed: u64,
}

impl Default for PairedOptions {
    /// 1000 bootstrap resamples, no permutation test, 95 %, seed 0.
    fn default() -> Self {
        Self {
            resamples: 1000,
            permutations: 0,
            level: 0.95,
            seed: 0,
        }
    }
}

/// One measure of one class (or of the mean) in both runs, and their difference.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Difference {
    /// Run A's value, with its interval from the paired resamples.
    pub a: Estimate,
    /// Run B's value, with its interval from the paired resamples.
    pub b: Estimate,
    /// `B − A`, with the percentile interval of the paired bootstrap
    /// replicates of `B* − A*` (resamples in which either is undefined left out).
    pub diff: Estimate,
    /// Paired bootstrap two-sided p-value
    /// `min(1, 2·min(#{d* ≤ 0}, #{d* ≥ 0}) / B')` over the `B'` replicates
    /// that define the difference; `None` without a bootstrap or a difference.
    pub p_bootstrap: Option<f64>,
    /// Approximate randomisation p-value `(1 + #{|d*| ≥ |d|}) / (1 + R')`
    /// over the `R'` permutations that define the difference.
    pub p_permutation: Option<f64>,
    /// `R'`: permutations in which the difference was defined.
    pub permutations_defined: usize,
    /// The deciding p-value ([`Difference::deciding_p`]) adjusted over the
    /// family of tests it was reported with ([`correct_family`]); `None`
    /// until a correction is applied, and for a difference outside the
    /// family or with no p-value. Absent from JSON when `None`.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub p_adjusted: Option<f64>,
}

impl Difference {
    /// Whether the difference is significant at level `alpha` (e.g. 0.05):
    /// every p-value computed is below `alpha`. `None` when none was computed.
    ///
    /// ```
    /// let mut d = affmetrics::stats::Difference {
    ///     a: affmetrics::stats::Estimate::UNDEFINED,
    ///     b: affmetrics::stats::Estimate::UNDEFINED,
    ///     diff: affmetrics::stats::Estimate::UNDEFINED,
    ///     p_bootstrap: Some(0.01), p_permutation: None, permutations_defined: 0,
    ///     p_adjusted: None,
    /// };
    /// assert_eq!(d.significant(0.05), Some(true));
    /// d.p_permutation = Some(0.2);
    /// assert_eq!(d.significant(0.05), Some(false));
    /// // After a correction, the adjusted p-value decides.
    /// d.p_permutation = None;
    /// d.p_adjusted = Some(0.08);
    /// assert_eq!(d.significant(0.05), Some(false));
    /// ```
    ///
    /// Once [`correct_family`] has set [`p_adjusted`](Self::p_adjusted),
    /// it decides: significant when `p_adjusted < alpha`.
    pub fn significant(&self, alpha: f64) -> Option<bool> {
        if let Some(p) = self.p_adjusted {
            return Some(p < alpha);
        }
        self.deciding_p().map(|p| p < alpha)
    }

    /// The p-value that decides: the largest of those computed (both tests
    /// must agree for a difference to count), `None` when none was.
    /// "Every p-value below α" is "the largest below α", so this one value
    /// is what a multiple-comparison correction adjusts.
    pub fn deciding_p(&self) -> Option<f64> {
        [self.p_bootstrap, self.p_permutation]
            .into_iter()
            .flatten()
            .reduce(f64::max)
    }
}

/// Applies `correction` over one family of tests: the deciding p-values of
/// `family` are adjusted together ([`adjust_p_values`]) and stored in each
/// difference's [`p_adjusted`](Difference::p_adjusted), which then decides
/// [`Difference::significant`]. Returns the number of tests in the family
/// (the differences with a p-value). With [`Correction::None`] the adjusted
/// value is the deciding one, so significance is unchanged.
///
/// ```
/// use affmetrics::{stats::Correction, stats::Difference, stats::Estimate, stats::correct_family};
/// let d = |p| Difference {
///     a: Estimate::UNDEFINED, b: Estimate::UNDEFINED, diff: Estimate::UNDEFINED,
///     p_bootstrap: Some(p), p_permutation: None, permutations_defined: 0, p_adjusted: None,
/// };
/// let (mut x, mut y) = (d(0.02), d(0.04));
/// assert_eq!(correct_family(vec![&mut x, &mut y], Correction::Holm), 2);
/// assert_eq!((x.p_adjusted, y.p_adjusted), (Some(0.04), Some(0.04)));
/// assert_eq!(x.significant(0.05), Some(true));
/// ```
pub fn correct_family(family: Vec<&mut Difference>, correction: Correction) -> usize {
    let raw: Vec<Option<f64>> = family.iter().map(|d| d.deciding_p()).collect();
    let adjusted = adjust_p_values(&raw, correction);
    for (d, p) in family.into_iter().zip(adjusted) {
        d.p_adjusted = p;
    }
    raw.iter().flatten().count()
}

/// One class's differences.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ClassDifferences {
    /// Class id.
    pub id: usize,
    /// Class name.
    pub name: String,
    /// Whether it is the background (left out of the means).
    pub background: bool,
    /// Each measure's difference.
    pub metrics: PerMetric<Difference>,
}

/// The result of [`compare_paired`].
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct PairedComparison {
    /// The settings used.
    pub options: PairedOptions,
    /// Number of paired images.
    pub images: usize,
    /// What was resampled and swapped: the images, or whole groups of them
    /// (and how many groups); in JSON `"resampling_unit"` and `"groups"`,
    /// left out for the image unit (documents without grouping unchanged).
    #[serde(flatten, skip_serializing_if = "ResamplingUnit::is_image")]
    pub unit: ResamplingUnit,
    /// Run A's point estimates (`Accumulator::finish`).
    pub a: Summary,
    /// Run B's point estimates.
    pub b: Summary,
    /// Per class, in id order (background included).
    pub classes: Vec<ClassDifferences>,
    /// The means over the non-background classes.
    pub mean: PerMetric<Difference>,
}

impl PairedComparison {
    /// The difference of measure `m` for class `id`.
    ///
    /// # Panics
    /// If `id` is not a class id.
    pub fn class(&self, id: usize, m: Metric) -> &Difference {
        self.classes[id].metrics.get(m)
    }

    /// The difference of the mean of measure `m`.
    pub fn mean(&self, m: Metric) -> &Difference {
        self.mean.get(m)
    }

    /// The significance level `α = 1 − level`.
    pub fn alpha(&self) -> f64 {
        self.options.alpha()
    }
}

impl PairedOptions {
    /// The significance level `α = 1 − level`.
    pub fn alpha(&self) -> f64 {
        // `1 − 0.95` is 0.050000000000000044 in binary floating point; the
        // level was given in decimal, so its complement is rounded back to
        // the decimal it stands for (12 significant digits).
        let a = 1.0 - self.level;
        format!("{a:.12e}").parse().unwrap_or(a)
    }
}

/// The fewest paired images a paired comparison accepts.
pub const MIN_PAIRED_IMAGES: usize = 2;

/// Below this many paired images, resampling tests are unreliable: the
/// command line warns.
pub const FEW_PAIRED_IMAGES: usize = 10;

/// Compares run B with run A on the same images: every dataset-level value
/// of both, the difference `d = B − A` per class and measure and for the
/// means, the paired bootstrap interval of `d` and two p-values.
///
/// - **Paired bootstrap** (`opts.resamples` = B > 0): resample `b` draws the
///   same image multiplicities for both runs (the generator of [`bootstrap`](super::bootstrap()),
///   so the resamples are identical to its resamples of either run), and
///   computes `d*_b = M(B*) − M(A*)`. The interval is the percentile interval
///   of the `d*`; the two-sided p-value is
///   `p = min(1, 2·min(#{d* ≤ 0}, #{d* ≥ 0}) / B')` — twice the smaller tail
///   beyond zero, i.e. the inverted percentile interval: `p < α` exactly when
///   the `1 − α` interval built from the same replicates lies on one side of
///   0 (up to one replicate of interpolation). It needs no assumption about
///   the shape of the null distribution, unlike the shift method
///   `#{|d* − d| ≥ |d|} / B`, which assumes the sampling distribution of `d`
///   does not depend on the true difference.
/// - **Approximate randomisation** (`opts.permutations` = R > 0; Noreen 1989,
///   Yeh 2000): under H0 "A and B are exchangeable on every image", each
///   image's two records are swapped with probability ½ (independently, from
///   a generator seeded by `(seed, r)`), giving pseudo-runs A*, B* and
///   `d*_r = M(B*) − M(A*)`; `p = (1 + #{|d*| ≥ |d|}) / (1 + R')`, never 0.
///
/// With both, [`Difference::significant`] asks both to agree.
///
/// ```
/// use affmetrics::ClassSet;
/// use affmetrics::Metric;
/// use affmetrics::ClassCounts;
/// use affmetrics::per_image::ImageScores;
/// use affmetrics::{stats::PairedOptions, stats::compare_paired};
/// use affmetrics::MetricSet;
///
/// let run = |miss: u64| -> Vec<ImageScores> {
///     (0..30).map(|i| ImageScores {
///         key: format!("im{i}"),
///         counts: Some(vec![
///             ClassCounts { tp: 50, fp: 0, fn_: 0, tn: 50 },
///             ClassCounts { tp: 20 + i % 5 - miss, fp: 2, fn_: miss + i % 3, tn: 70 },
///         ]),
///         fwb: None,
///         boundary: None,
///     }).collect()
/// };
/// let (a, b) = (run(0), run(4)); // B misses 4 more pixels of class 1 per image
/// let metrics = MetricSet { jaccard: true, fwb: false };
/// let opts = PairedOptions { resamples: 500, permutations: 500, level: 0.95, seed: 3 };
/// let c = compare_paired(&a, &b, &ClassSet::numbered(2).unwrap(), metrics, &opts).unwrap();
/// let d = c.class(1, Metric::Recall);
/// assert!(d.diff.value.unwrap() < 0.0);
/// assert!(d.diff.ci.unwrap().hi < 0.0);
/// assert_eq!(d.p_bootstrap, Some(0.0));
/// assert_eq!(d.p_permutation, Some(1.0 / 501.0));
/// assert_eq!(d.significant(c.alpha()), Some(true));
/// // Identical runs: nothing to see.
/// let same = compare_paired(&a, &a, &ClassSet::numbered(2).unwrap(), metrics, &opts).unwrap();
/// assert_eq!(same.mean(Metric::Jaccard).p_permutation, Some(1.0));
/// assert_eq!(same.mean(Metric::Jaccard).p_bootstrap, Some(1.0));
/// ```
pub fn compare_paired(
    a: &[ImageScores],
    b: &[ImageScores],
    classes: &ClassSet,
    metrics: MetricSet,
    opts: &PairedOptions,
) -> Result<PairedComparison> {
    compare_paired_by(a, b, classes, metrics, opts, &Resampling::Images)
}

/// Rows of `[A*, B*, B* − A*]`, one per paired bootstrap resample.
fn paired_bootstrap(da: &Dense, db: &Dense, opts: &PairedOptions) -> Result<Vec<f64>> {
    let layout = da.layout;
    let (n, sl) = (da.rows, layout.stat_len());
    replicate_rows(
        opts.resamples,
        3 * sl,
        || (vec![0u32; n], vec![0.0; layout.width()]),
        |(weights, sums), r, row| {
            draw_weights(opts.seed, r, weights);
            let (ra, rest) = row.split_at_mut(sl);
            let (rb, rd) = rest.split_at_mut(sl);
            da.weighted_sums(weights, sums);
            layout.statistic(sums, ra);
            db.weighted_sums(weights, sums);
            layout.statistic(sums, rb);
            for ((d, x), y) in rd.iter_mut().zip(ra.iter()).zip(rb.iter()) {
                *d = y - x;
            }
        },
    )
}

/// The permutation test: the observed differences `B − A` and one row of
/// `B* − A*` per permutation, where A* = ΣA + Σ_{swapped} (B_i − A_i) and
/// B* = ΣB − the same.
fn permutation_rows(da: &Dense, db: &Dense, opts: &PairedOptions) -> Result<(Vec<f64>, Vec<f64>)> {
    let layout = da.layout;
    let (n, sl) = (da.rows, layout.stat_len());
    let (tot_a, tot_b) = (da.totals(), db.totals());
    let delta = Dense {
        layout,
        rows: n,
        data: db.data.iter().zip(&da.data).map(|(y, x)| y - x).collect(),
    };
    let mut observed = vec![0.0; sl];
    {
        let (mut oa, mut ob) = (vec![0.0; sl], vec![0.0; sl]);
        layout.statistic(&tot_a, &mut oa);
        layout.statistic(&tot_b, &mut ob);
        for ((d, x), y) in observed.iter_mut().zip(&oa).zip(&ob) {
            *d = y - x;
        }
    }
    let perm = replicate_rows(
        opts.permutations,
        sl,
        || {
            (
                vec![false; n],
                vec![0.0; layout.width()],
                vec![0.0; layout.width()],
                vec![0.0; sl],
            )
        },
        |(swap, shift, pseudo, sa_row), r, row| {
            let mut rng = Rng::for_replicate(opts.seed, STREAM_PERMUTATION, r as u64);
            for chunk in swap.chunks_mut(64) {
                let bits = rng.next_u64();
                for (j, s) in chunk.iter_mut().enumerate() {
                    *s = (bits >> j) & 1 == 1;
                }
            }
            delta.masked_sums(swap, shift);
            for ((p, t), s) in pseudo.iter_mut().zip(&tot_a).zip(shift.iter()) {
                *p = t + s;
            }
            layout.statistic(pseudo, sa_row);
            for ((p, t), s) in pseudo.iter_mut().zip(&tot_b).zip(shift.iter()) {
                *p = t - s;
            }
            layout.statistic(pseudo, row);
            for (d, x) in row.iter_mut().zip(sa_row.iter()) {
                *d -= x;
            }
        },
    )?;
    Ok((observed, perm))
}

/// The resampled statistics of a paired comparison, `sl` values a side.
struct PairedDraws {
    /// Bootstrap rows of `[A*, B*, B* − A*]`.
    boot: Vec<f64>,
    /// Permutation rows of `B* − A*`.
    perm: Vec<f64>,
    /// The observed `B − A`.
    observed: Vec<f64>,
    sl: usize,
    level: f64,
}

impl PairedDraws {
    /// Both runs' values of statistic `col`, their difference, intervals and
    /// p-values.
    fn difference(&self, va: Option<f64>, vb: Option<f64>, col: usize) -> Difference {
        let (boot, sl, level) = (&self.boot, self.sl, self.level);
        let diff = va.zip(vb).map(|(x, y)| y - x);
        let d = column(boot, 3 * sl, 2 * sl + col);
        let p_bootstrap = diff.filter(|_| !d.is_empty()).map(|_| {
            let le = d.iter().filter(|&&v| v <= 0.0).count();
            let ge = d.iter().filter(|&&v| v >= 0.0).count();
            (2.0 * le.min(ge) as f64 / d.len() as f64).min(1.0)
        });
        let p = column(&self.perm, sl, col);
        let obs = self.observed[col].abs();
        let p_permutation = diff.filter(|_| !p.is_empty()).map(|_| {
            let hits = p.iter().filter(|&&v| v.abs() >= obs - TIE).count();
            (1 + hits) as f64 / (1 + p.len()) as f64
        });
        Difference {
            a: estimate(va, boot, 3 * sl, col, level),
            b: estimate(vb, boot, 3 * sl, sl + col, level),
            diff: estimate(diff, boot, 3 * sl, 2 * sl + col, level),
            p_bootstrap,
            p_permutation,
            permutations_defined: p.len(),
            p_adjusted: None,
        }
    }
}

/// [`compare_paired`] with a choice of resampling unit. With
/// [`Resampling::Groups`] the paired images (sorted by key) are gathered into
/// `G` groups, numbered by name: the paired bootstrap draws `G` groups with
/// replacement (the draws of [`bootstrap_by`](super::bootstrap_by()) with
/// the same seed and groups), every image of a drawn group entering both runs
/// with the group's multiplicity, and the permutation test swaps the two
/// runs' records of each whole group with probability ½. Differences that
/// are correlated within groups then give wider intervals and larger
/// p-values than the image-level test, which takes them for independent
/// evidence. Fewer than two groups is an error; with
/// [`Resampling::Images`] it is [`compare_paired`], bit for bit.
pub fn compare_paired_by(
    a: &[ImageScores],
    b: &[ImageScores],
    classes: &ClassSet,
    metrics: MetricSet,
    opts: &PairedOptions,
    resampling: &Resampling,
) -> Result<PairedComparison> {
    check_level(opts.level)?;
    check_draws("paired bootstrap resamples", opts.resamples)?;
    check_draws("permutations", opts.permutations)?;
    if opts.resamples == 0 && opts.permutations == 0 {
        return Err(Error::Config(
            "a paired comparison needs bootstrap resamples or permutations (or both)".into(),
        ));
    }
    let pairs = pair_by_key(a, b)?;
    if pairs.len() < MIN_PAIRED_IMAGES {
        return Err(Error::Config(format!(
            "{} paired image(s): a paired test needs at least {MIN_PAIRED_IMAGES} (with one image every resample is that image, so any difference would look certain)",
            pairs.len()
        )));
    }
    let (sa, sb): (Vec<&ImageScores>, Vec<&ImageScores>) = pairs.into_iter().unzip();
    dense::validate(&sa, classes, metrics, false, "run A")?;
    dense::validate(&sb, classes, metrics, false, "run B")?;
    let (groups, unit) = gather(sa.iter().map(|im| im.key.as_str()), resampling)?;
    let sum_a = dense::accumulate(&sa, classes.len(), metrics, false)?.finish(classes);
    let sum_b = dense::accumulate(&sb, classes.len(), metrics, false)?.finish(classes);
    let layout = Layout::new(classes, metrics);
    let (da, db) = (Dense::new(layout, &sa), Dense::new(layout, &sb));
    let (da, db) = match &groups {
        Some(g) => (
            da.grouped(g.member(), g.len()),
            db.grouped(g.member(), g.len()),
        ),
        None => (da, db),
    };
    let images = sa.len();
    let boot = paired_bootstrap(&da, &db, opts)?;
    let (observed, perm) = permutation_rows(&da, &db, opts)?;
    let draws = PairedDraws {
        boot,
        perm,
        observed,
        sl: layout.stat_len(),
        level: opts.level,
    };
    let difference = |va, vb, col| draws.difference(va, vb, col);
    let classes_out = sum_a
        .classes
        .iter()
        .zip(&sum_b.classes)
        .map(|(ca, cb)| ClassDifferences {
            id: ca.id,
            name: ca.name.clone(),
            background: ca.background,
            metrics: PerMetric::from_fn(|m| {
                difference(ca.value(m), cb.value(m), ca.id * M + metric_index(m))
            }),
        })
        .collect();
    let nc = classes.len();
    let mean = PerMetric::from_fn(|m| {
        difference(
            sum_a.mean.value(m),
            sum_b.mean.value(m),
            nc * M + metric_index(m),
        )
    });
    Ok(PairedComparison {
        options: *opts,
        images,
        unit,
        a: sum_a,
        b: sum_b,
        classes: classes_out,
        mean,
    })
}
