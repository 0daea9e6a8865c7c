//! Dataset-level results: the mergeable [`Accumulator`] of per-image records
//! and the [`Summary`] it finishes into. Undefined values are `None`, never
//! `-1` or NaN; renderers decide how to show them. A summary JSON is read
//! back (and checked) by [`parse_summary_json`].

mod read;

use serde::{Deserialize, Serialize};

pub use crate::boundary_summary::{BoundaryIntervals, ClassBoundary, MeanBoundary};
use crate::classes::ClassSet;
use crate::measure::ResamplingUnit;
pub use crate::measure::{Intervals, Metric, PerMetric};
use crate::metrics::{
    BoundaryMeasures, BoundaryParams, BoundarySums, ClassCounts, Confusion, ConfusionMatrix,
    FbetaMeans, ImageMeans, MeasureError, one_per_class,
};
pub use read::{SummaryDocument, parse_summary_json};

/// Which measures a run computed.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub struct MetricSet {
    /// Confusion counts and the Jaccard index, precision, recall, Dice.
    pub jaccard: bool,
    /// Weighted F-beta.
    pub fwb: bool,
}

impl Default for MetricSet {
    fn default() -> Self {
        Self {
            jaccard: true,
            fwb: true,
        }
    }
}

/// Sums everything the dataset-level numbers need: integer confusion counts
/// and exact sums of per-image F-beta values. Adding images in any order and
/// merging partial accumulators in any grouping gives identical results.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Accumulator {
    metrics: MetricSet,
    images: u64,
    confusion: Confusion,
    // Flattened: the state files keep `fwb_sum` and `fwb_images` at this level.
    #[serde(flatten)]
    fwb: FbetaMeans,
    /// The full confusion matrix, when the run counted it (absent from the
    /// states of runs that did not, so their files are unchanged).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    matrix: Option<ConfusionMatrix>,
    /// Sums of per-image J, P, R, Dice, when the run averages over images.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    image_means: Option<ImageMeans>,
    /// Summed Boundary IoU counts, when the run computed them.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    boundary: Option<BoundarySums>,
}

impl Accumulator {
    /// An empty accumulator for `classes` classes.
    pub fn new(classes: usize, metrics: MetricSet) -> Self {
        Self {
            metrics,
            images: 0,
            confusion: Confusion::new(classes),
            fwb: FbetaMeans::new(classes),
            matrix: None,
            image_means: None,
            boundary: None,
        }
    }

    /// The same accumulator, also summing the boundary measures computed
    /// with `params` (fed by [`Accumulator::add_boundary`]).
    pub fn with_boundary(mut self, params: BoundaryParams) -> Self {
        self.boundary = Some(BoundarySums::new(self.confusion.classes(), params));
        self
    }

    /// Adds one image's boundary measures (ignored unless the accumulator
    /// was made [`with_boundary`](Accumulator::with_boundary)).
    ///
    /// # Errors
    /// Measures without one entry per class, or with a negative or
    /// non-finite value (nothing is added then).
    pub fn add_boundary(&mut self, m: &BoundaryMeasures) -> Result<(), MeasureError> {
        match &mut self.boundary {
            Some(b) => b.add_image(m),
            None => Ok(()),
        }
    }

    /// Whether [`Accumulator::add_boundary`] would take `m`, without adding
    /// it (so that an image can be refused before any of its parts is
    /// counted).
    ///
    /// # Errors
    /// What `add_boundary` refuses.
    pub fn check_boundary(&self, m: &BoundaryMeasures) -> Result<(), MeasureError> {
        match &self.boundary {
            Some(b) => b.check_image(m),
            None => Ok(()),
        }
    }

    /// The summed boundary measures, if the run computed them.
    pub fn boundary(&self) -> Option<&BoundarySums> {
        self.boundary.as_ref()
    }

    /// The same accumulator, also summing each image's J, P, R and Dice for
    /// the means over images (`--average images`).
    pub fn with_image_means(mut self) -> Self {
        self.image_means = Some(ImageMeans::new(self.confusion.classes()));
        self
    }

    /// The sums of per-image values, if kept.
    pub fn image_means(&self) -> Option<&ImageMeans> {
        self.image_means.as_ref()
    }

    /// The same accumulator, also summing the full confusion matrix (fed by
    /// [`Accumulator::add_matrix`]).
    pub fn with_matrix(mut self) -> Self {
        self.matrix = Some(ConfusionMatrix::new(self.confusion.classes()));
        self
    }

    /// Adds one image's confusion matrix (ignored unless the accumulator
    /// was made [`with_matrix`](Accumulator::with_matrix)); the errors of
    /// [`ConfusionMatrix::add`].
    pub fn add_matrix(&mut self, m: &ConfusionMatrix) -> Result<(), MeasureError> {
        match &mut self.matrix {
            Some(acc) => acc.add(m),
            None => Ok(()),
        }
    }

    /// The summed confusion matrix, if the run counted it.
    pub fn matrix(&self) -> Option<&ConfusionMatrix> {
        self.matrix.as_ref()
    }

    /// Counts one image: its per-class confusion counts (if J was computed)
    /// and its per-class F-beta values (`None` where the class is absent
    /// from the annotation). A slice without one entry per class, an F-beta
    /// value that is negative, NaN or infinite, or a count that would
    /// overflow is an error, and nothing of the image is counted.
    pub fn add_image(
        &mut self,
        counts: Option<&[ClassCounts]>,
        fwb: Option<&[Option<f64>]>,
    ) -> Result<(), MeasureError> {
        let classes = self.confusion.classes();
        if let Some(c) = counts {
            one_per_class("the image's counts", c.len(), classes)?;
        }
        if let Some(f) = fwb {
            one_per_class("the image's F-beta values", f.len(), classes)?;
            if let Some(v) = f.iter().flatten().find(|v| !(v.is_finite() && **v >= 0.0)) {
                return Err(MeasureError::Invalid(format!(
                    "an F-beta value of {v}: values are finite and at least 0"
                )));
            }
        }
        let images = self
            .images
            .checked_add(1)
            .ok_or_else(|| MeasureError::Invalid("the image count would overflow".into()))?;
        if let Some(c) = counts {
            // The only refusal left: a count overflow, before anything is added.
            self.confusion.add_counts(c)?;
            if let Some(m) = &mut self.image_means {
                m.add_image(c)?;
            }
        }
        if let Some(f) = fwb {
            self.fwb.add_image(f)?;
        }
        self.images = images;
        Ok(())
    }

    /// Widens to `classes` classes (nothing changes if it has as many): the
    /// new classes are ones no image counted so far held in its annotation
    /// or prediction (TP = FP = FN = 0, TN = every pixel counted, every
    /// per-image value undefined). The result equals counting the same
    /// images with `classes` classes from the start, which is how a run
    /// that infers its classes meets a class late and loses nothing.
    pub fn widen(&mut self, classes: usize) {
        if classes <= self.confusion.classes() {
            return;
        }
        self.confusion.widen(classes);
        self.fwb.widen(classes);
        if let Some(m) = &mut self.matrix {
            *m = m.widened(classes);
        }
        if let Some(m) = &mut self.image_means {
            m.widen(classes);
        }
        if let Some(b) = &mut self.boundary {
            b.counts.resize(classes, Default::default());
            for sums in [&mut b.hd95_sum, &mut b.assd_sum, &mut b.bf_sum] {
                sums.resize(classes, Default::default());
            }
            b.distance_images.resize(classes, 0);
            b.bf_images.resize(classes, 0);
        }
    }

    /// Merges another accumulator of the same class count and measures;
    /// anything else, or a count that would overflow, is an error and
    /// merges nothing (as [`checked_merge`](Accumulator::checked_merge)).
    pub fn merge(&mut self, other: &Accumulator) -> Result<(), MeasureError> {
        self.checked_merge(other).map_err(MeasureError::Invalid)
    }

    /// Merges another accumulator read from a file: like
    /// [`Accumulator::merge`], but a different class count or a count that
    /// would overflow is an error (and `self` is left unchanged).
    pub fn checked_merge(&mut self, other: &Accumulator) -> Result<(), String> {
        let classes = self.confusion.classes();
        if other.confusion.classes() != classes || other.fwb.classes() != classes {
            return Err(format!(
                "it holds {} classes, the other states {classes}",
                other.confusion.classes()
            ));
        }
        if other.metrics != self.metrics || other.boundary.is_some() != self.boundary.is_some() {
            return Err("it was made with other --metrics".into());
        }
        if let (Some(a), Some(b)) = (&self.boundary, &other.boundary) {
            if a.params != b.params {
                return Err(format!(
                    "its boundary settings ({:?}) differ from the other states' ({:?})",
                    b.params, a.params
                ));
            }
        }
        let overflow = || "merged counts overflow 64 bits: the counts are corrupt".to_string();
        let mut out = self.clone();
        out.images = out.images.checked_add(other.images).ok_or_else(overflow)?;
        out.confusion = out
            .confusion
            .checked_merge(&other.confusion)
            .ok_or_else(overflow)?;
        out.fwb.checked_merge(&other.fwb).ok_or_else(overflow)?;
        out.matrix = match (&self.matrix, &other.matrix) {
            (Some(a), Some(b)) => Some(a.checked_merge(b).ok_or_else(overflow)?),
            _ => None,
        };
        out.image_means = match (&self.image_means, &other.image_means) {
            (Some(a), Some(b)) => {
                let mut a = a.clone();
                a.checked_merge(b).ok_or_else(overflow)?;
                Some(a)
            }
            _ => None,
        };
        out.boundary = match (&self.boundary, &other.boundary) {
            (Some(a), Some(b)) => Some(a.checked_merge(b).ok_or_else(overflow)?),
            _ => None,
        };
        *self = out;
        Ok(())
    }

    /// Checks that an accumulator read from a file could have been made by a
    /// run over `classes` classes: one entry per class everywhere, the same
    /// pixel total for every class (`TP+FP+FN+TN`, without overflow), every
    /// annotated pixel in exactly one class (`Σ_c TP+FN` = the total), no
    /// more F-beta images than images, and F-beta sums of values in `[0, 1]`.
    pub fn check(&self, classes: usize) -> Result<(), String> {
        if self.confusion.classes() != classes {
            return Err(format!(
                "its counts are for {} classes, its class list has {classes}",
                self.confusion.classes()
            ));
        }
        let counts = self.confusion.counts();
        let mut total = None;
        let (mut annotated, mut predicted) = (0u64, 0u64);
        for (c, k) in counts.iter().enumerate() {
            let t =
                k.tp.checked_add(k.fp)
                    .and_then(|v| v.checked_add(k.fn_))
                    .and_then(|v| v.checked_add(k.tn))
                    .ok_or_else(|| format!("class {c}: TP+FP+FN+TN overflows 64 bits"))?;
            match total {
                None => total = Some(t),
                Some(t0) if t0 != t => {
                    return Err(format!(
                        "class {c} counts {t} pixels (TP+FP+FN+TN) but class 0 counts {t0}; every class counts every pixel"
                    ));
                }
                Some(_) => {}
            }
            annotated = annotated
                .checked_add(k.tp + k.fn_)
                .ok_or("the annotated pixels overflow 64 bits")?;
            predicted = predicted
                .checked_add(k.tp + k.fp)
                .ok_or("the predicted pixels overflow 64 bits")?;
        }
        let total = total.unwrap_or(0);
        if self.metrics.jaccard && (annotated != total || predicted > total) {
            return Err(format!(
                "the classes' annotated pixels (ΣTP+FN = {annotated}) or predicted pixels (ΣTP+FP = {predicted}) do not fit the {total} pixels counted"
            ));
        }
        if !self.metrics.jaccard && total != 0 {
            return Err("it holds confusion counts although J was not computed".into());
        }
        if let Some(m) = &self.matrix {
            if !self.metrics.jaccard {
                return Err("it holds a confusion matrix although J was not computed".into());
            }
            if m.class_counts().as_deref() != Some(counts) {
                return Err("its confusion matrix does not add up to its per-class counts".into());
            }
        }
        if let Some(m) = &self.image_means {
            if !self.metrics.jaccard {
                return Err("it holds per-image means although J was not computed".into());
            }
            m.check(classes, self.images)?;
        }
        if let Some(b) = &self.boundary {
            b.check(classes, self.images)?;
        }
        self.fwb.check(classes, self.images)
    }

    /// Number of images counted.
    pub fn images(&self) -> u64 {
        self.images
    }

    /// The summed confusion counts.
    pub fn confusion(&self) -> &Confusion {
        &self.confusion
    }

    /// The F-beta sums per class.
    pub fn fbeta_means(&self) -> &FbetaMeans {
        &self.fwb
    }

    /// The measures this accumulator holds.
    pub fn metrics(&self) -> MetricSet {
        self.metrics
    }

    /// Finishes into dataset-level values (docs/metrics.md §1 and §2):
    /// `J_c = ΣTP/(ΣTP+ΣFP+ΣFN)`, `P_c`, `R_c`, `Dice_c` from summed counts;
    /// `F^w_β(c)` = mean over the images whose annotation holds `c`; means over
    /// the classes that are not the background, of the defined values only.
    ///
    /// # Panics
    /// If `classes` has fewer classes than the accumulator (it names each
    /// class by id: pass the class set the accumulator was made for).
    pub fn finish(&self, classes: &ClassSet) -> Summary {
        let bg = classes.background().map(usize::from);
        let j = self.metrics.jaccard;
        let fwb = self.metrics.fwb;
        let rows: Vec<ClassSummary> = (0..self.confusion.classes())
            .map(|c| {
                let k = self.confusion.class(c);
                let n = self.fwb.images(c);
                ClassSummary {
                    id: c,
                    name: classes.name(c).to_string(),
                    background: Some(c) == bg,
                    values: PerMetric {
                        jaccard: k.jaccard().filter(|_| j),
                        precision: k.precision().filter(|_| j),
                        recall: k.recall().filter(|_| j),
                        dice: k.dice().filter(|_| j),
                        fwb: self.fwb.mean(c).filter(|_| fwb),
                    },
                    tp: j.then_some(k.tp),
                    fp: j.then_some(k.fp),
                    fn_: j.then_some(k.fn_),
                    tn: j.then_some(k.tn),
                    fwb_images: fwb.then_some(n),
                    intervals: None,
                    mean_over_images: self.image_means.as_ref().map(|m| PerMetric {
                        jaccard: m.jaccard(c),
                        precision: m.precision(c),
                        recall: m.recall(c),
                        dice: m.dice(c),
                        // The dataset-level F-beta is already a mean over images.
                        fwb: self.fwb.mean(c).filter(|_| fwb),
                    }),
                    boundary: self
                        .boundary
                        .as_ref()
                        .map(|b| ClassBoundary::of_class(b, c)),
                }
            })
            .collect();
        let in_mean: Vec<&ClassSummary> = rows.iter().filter(|r| classes.in_mean(r.id)).collect();
        let mean_of = |pick: &dyn Fn(&ClassSummary) -> Option<f64>| {
            let vals: Vec<f64> = in_mean.iter().filter_map(|r| pick(r)).collect();
            (!vals.is_empty()).then(|| vals.iter().sum::<f64>() / vals.len() as f64)
        };
        let mean = MeanSummary {
            values: PerMetric::from_fn(|m| mean_of(&|r| r.value(m))),
            intervals: None,
            mean_over_images: self.image_means.as_ref().map(|_| {
                PerMetric::from_fn(|m| {
                    mean_of(&|r| r.mean_over_images.as_ref().and_then(|v| *v.get(m)))
                })
            }),
            boundary: self.boundary.as_ref().map(|_| MeanBoundary {
                boundary_iou: mean_of(&|r| r.boundary.and_then(|b| b.boundary_iou)),
                hd95: mean_of(&|r| r.boundary.and_then(|b| b.hd95)),
                assd: mean_of(&|r| r.boundary.and_then(|b| b.assd)),
                bf: mean_of(&|r| r.boundary.and_then(|b| b.bf)),
                intervals: Default::default(),
            }),
        };
        // Frequency-weighted IoU over the classes of the mean: each class's
        // J weighted by its share of their annotated pixels.
        let annotated = |r: &ClassSummary| r.tp.unwrap_or(0) + r.fn_.unwrap_or(0);
        let total: u64 = in_mean.iter().map(|r| annotated(r)).sum();
        let frequency_weighted_jaccard = (j && total > 0).then(|| {
            in_mean
                .iter()
                .filter_map(|r| Some(annotated(r) as f64 * r.value(Metric::Jaccard)?))
                .sum::<f64>()
                / total as f64
        });
        // Micro-averaged Jaccard index over the classes of the mean: their
        // counts pooled, then divided (torchmetrics' average="micro").
        let pooled = |f: &dyn Fn(&ClassSummary) -> u64| in_mean.iter().map(|r| f(r)).sum::<u64>();
        let micro_tp = pooled(&|r| r.tp.unwrap_or(0));
        let micro_all = pooled(&|r| r.tp.unwrap_or(0) + r.fp.unwrap_or(0) + r.fn_.unwrap_or(0));
        let micro_jaccard = (j && micro_all > 0).then(|| micro_tp as f64 / micro_all as f64);
        Summary {
            images: self.images,
            metrics: self.metrics,
            pixel_accuracy: self.confusion.pixel_accuracy().filter(|_| j),
            frequency_weighted_jaccard,
            micro_jaccard,
            classes: rows,
            mean,
            mean_classes: classes
                .mean_classes()
                .map(|ids| ids.iter().map(|&i| usize::from(i)).collect()),
            interval_groups: None,
        }
    }
}

/// What the tables and means make of a precision or recall that is
/// undefined for a class the run annotates or predicts somewhere.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum UndefinedAs {
    /// Left undefined and out of the means (the default).
    #[default]
    Skip,
    /// Counted as 0, as torchmetrics' `zero_division=0` does: a class never
    /// predicted gets precision 0, one never annotated recall 0. A class
    /// neither annotated nor predicted stays undefined and out of the
    /// means (torchmetrics gives it weight 0 too).
    Zero,
}

impl Summary {
    /// The same summary under `policy`: with [`UndefinedAs::Zero`], the
    /// undefined precision and recall of every class with
    /// `ΣTP + ΣFP + ΣFN > 0` become 0 and the means are taken again over
    /// `classes`' classes of the mean (J and Dice are defined for those
    /// classes anyway; F-beta, the image averages and any intervals are
    /// left as they are).
    ///
    /// ```
    /// use affmetrics::{Accumulator, ClassSet, Metric, MetricSet, summary::UndefinedAs, class_counts};
    /// let classes = ClassSet::numbered(3).unwrap().with_background(None).unwrap();
    /// let mut acc = Accumulator::new(3, MetricSet { jaccard: true, fwb: false });
    /// // Class 2 is annotated but never predicted: its precision is 0/0.
    /// let gt = ndarray::array![[0u16, 1, 2, 2]];
    /// let pred = ndarray::array![[0u16, 1, 1, 1]];
    /// acc.add_image(Some(&class_counts(pred.view(), gt.view(), 3, None).unwrap()), None);
    /// let skip = acc.finish(&classes);
    /// assert_eq!(skip.classes[2].value(Metric::Precision), None);
    /// let zero = skip.clone().with_undefined_as(UndefinedAs::Zero, &classes);
    /// assert_eq!(zero.classes[2].value(Metric::Precision), Some(0.0));
    /// // Means over the three classes: P = (1 + 1/3 + 0) / 3 against (1 + 1/3) / 2.
    /// assert_eq!(zero.mean.value(Metric::Precision), Some((1.0 + 1.0 / 3.0) / 3.0));
    /// assert_eq!(skip.mean.value(Metric::Precision), Some((1.0 + 1.0 / 3.0) / 2.0));
    /// ```
    pub fn with_undefined_as(mut self, policy: UndefinedAs, classes: &ClassSet) -> Summary {
        if policy == UndefinedAs::Skip || !self.metrics.jaccard {
            return self;
        }
        for c in &mut self.classes {
            let seen = c.tp.unwrap_or(0) + c.fp.unwrap_or(0) + c.fn_.unwrap_or(0) > 0;
            if seen {
                for m in [Metric::Precision, Metric::Recall] {
                    let v = c.values.get_mut(m);
                    if v.is_none() {
                        *v = Some(0.0);
                    }
                }
            }
        }
        let in_mean: Vec<&ClassSummary> = self
            .classes
            .iter()
            .filter(|r| classes.in_mean(r.id))
            .collect();
        for m in [Metric::Precision, Metric::Recall] {
            let vals: Vec<f64> = in_mean.iter().filter_map(|r| r.value(m)).collect();
            *self.mean.values.get_mut(m) =
                (!vals.is_empty()).then(|| vals.iter().sum::<f64>() / vals.len() as f64);
        }
        self
    }
}

/// Dataset-level values of one class. Fractions in `[0, 1]`; `None` where
/// undefined or not computed.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ClassSummary {
    /// Class id.
    pub id: usize,
    /// Class name.
    pub name: String,
    /// Whether this is the background class (left out of means).
    pub background: bool,
    /// The measures (docs/metrics.md §1–§2): Jaccard `ΣTP/(ΣTP+ΣFP+ΣFN)`,
    /// precision `ΣTP/(ΣTP+ΣFP)` (undefined if the class was never
    /// predicted), recall `ΣTP/(ΣTP+ΣFN)` (undefined if never annotated),
    /// Dice `2ΣTP/(2ΣTP+ΣFP+ΣFN)`, and the mean weighted F-beta over the
    /// images whose annotation holds the class. In JSON, one field each.
    #[serde(flatten)]
    pub values: PerMetric<Option<f64>>,
    /// Summed true positives.
    pub tp: Option<u64>,
    /// Summed false positives.
    pub fp: Option<u64>,
    /// Summed false negatives.
    #[serde(rename = "fn")]
    pub fn_: Option<u64>,
    /// Summed true negatives.
    pub tn: Option<u64>,
    /// Number of images whose annotation holds the class (F-beta's denominator).
    pub fwb_images: Option<u64>,
    /// Bootstrap confidence intervals, when asked for (`--bootstrap`).
    #[serde(default, flatten, skip_serializing_if = "Option::is_none")]
    pub intervals: Option<Intervals>,
    /// The means of the per-image values over the images where each is
    /// defined (`--average images|both`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub mean_over_images: Option<PerMetric<Option<f64>>>,
    /// The boundary measures, when computed (`--metrics …,boundary`).
    #[serde(default, flatten, skip_serializing_if = "Option::is_none")]
    pub boundary: Option<ClassBoundary>,
}

impl ClassSummary {
    /// The value of measure `m`.
    pub fn value(&self, m: Metric) -> Option<f64> {
        *self.values.get(m)
    }

    /// The confidence interval of measure `m`, if computed.
    pub fn interval(&self, m: Metric) -> Option<[f64; 2]> {
        self.intervals.as_ref().and_then(|i| i.get(m))
    }
}

/// Means over the non-background classes of the defined values.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct MeanSummary {
    /// The mean of each measure over the non-background classes where it
    /// is defined. In JSON, one field each.
    #[serde(flatten)]
    pub values: PerMetric<Option<f64>>,
    /// Bootstrap confidence intervals, when asked for (`--bootstrap`).
    #[serde(default, flatten, skip_serializing_if = "Option::is_none")]
    pub intervals: Option<Intervals>,
    /// The means over the classes of their image-averaged values
    /// (`--average images|both`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub mean_over_images: Option<PerMetric<Option<f64>>>,
    /// The mean boundary measures, when computed.
    #[serde(default, flatten, skip_serializing_if = "Option::is_none")]
    pub boundary: Option<MeanBoundary>,
}

impl MeanSummary {
    /// The mean of measure `m`.
    pub fn value(&self, m: Metric) -> Option<f64> {
        *self.values.get(m)
    }

    /// The confidence interval of the mean of `m`, if computed.
    pub fn interval(&self, m: Metric) -> Option<[f64; 2]> {
        self.intervals.as_ref().and_then(|i| i.get(m))
    }
}

/// The dataset-level result of a run.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Summary {
    /// Number of image pairs scored.
    pub images: u64,
    /// Which measures were computed.
    pub metrics: MetricSet,
    /// `Σ_c ΣTP_c / pixels counted`.
    pub pixel_accuracy: Option<f64>,
    /// Frequency-weighted Jaccard index `Σ_c t_c·J_c / Σ_c t_c` over the
    /// classes of the mean, `t_c = ΣTP_c + ΣFN_c` the annotated pixels.
    #[serde(default)]
    pub frequency_weighted_jaccard: Option<f64>,
    /// Micro-averaged Jaccard index `Σ_c TP_c / Σ_c (TP_c + FP_c + FN_c)`
    /// over the classes of the mean (torchmetrics' `average="micro"`).
    #[serde(default)]
    pub micro_jaccard: Option<f64>,
    /// One entry per class, in id order (background included).
    pub classes: Vec<ClassSummary>,
    /// Means over the non-background classes.
    pub mean: MeanSummary,
    /// The classes of the means, when chosen (`--mean-classes`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub mean_classes: Option<Vec<usize>>,
    /// What the attached intervals resampled when it was whole groups of
    /// images (`--group-by`); `None` without intervals or for the image
    /// unit. Renderers print it with the intervals; not a field of the JSON
    /// summary (the document's `bootstrap` object says it).
    #[serde(skip)]
    pub interval_groups: Option<ResamplingUnit>,
}

impl Summary {
    /// The same summary with the image-averaged values in place of the
    /// dataset-level ones (for the `--average images` tables), if it holds
    /// them; intervals (which are of the dataset-level values) left out.
    pub fn over_images(&self) -> Option<Summary> {
        let mut v = self.clone();
        v.mean.values = v.mean.mean_over_images.take()?;
        v.mean.intervals = None;
        v.interval_groups = None;
        for c in &mut v.classes {
            c.values = c.mean_over_images.take()?;
            c.intervals = None;
        }
        Some(v)
    }

    /// Drops the image-averaged values (a run that keeps them for its saved
    /// state but reports the dataset average only).
    pub fn without_image_means(mut self) -> Summary {
        self.mean.mean_over_images = None;
        for c in &mut self.classes {
            c.mean_over_images = None;
        }
        self
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn undefined_values_stay_undefined_and_out_of_means() {
        let classes = ClassSet::numbered(3).unwrap();
        let mut acc = Accumulator::new(3, MetricSet::default());
        let counts = [
            ClassCounts {
                tp: 5,
                fp: 0,
                fn_: 0,
                tn: 5,
            },
            ClassCounts {
                tp: 1,
                fp: 1,
                fn_: 2,
                tn: 6,
            },
            ClassCounts {
                tp: 0,
                fp: 0,
                fn_: 0,
                tn: 10,
            },
        ];
        acc.add_image(Some(&counts), Some(&[Some(1.0), Some(0.25), None]))
            .unwrap();
        let s = acc.finish(&classes);
        assert_eq!(s.classes[2].values.jaccard, None);
        assert_eq!(s.classes[2].values.fwb, None);
        assert_eq!(s.classes[1].values.jaccard, Some(0.25));
        assert_eq!(s.mean.values.jaccard, Some(0.25));
        assert_eq!(s.mean.values.fwb, Some(0.25));
        assert_eq!(s.pixel_accuracy, Some(0.6));
    }
}
