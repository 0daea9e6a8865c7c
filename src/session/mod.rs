//! The in-memory keyed session: the evaluator of a validation loop. Each
//! [`Session::update`] measures one pair of label arrays (or a batch, in
//! parallel) exactly as `affmetrics score` measures a pair of files;
//! [`Session::compute`] finishes into the `score --json` document.
//!
//! ```
//! use ndarray::array;
//! use affmetrics::{ClassSet, Session, SessionOptions};
//!
//! let mut session = Session::new(SessionOptions::new(ClassSet::numbered(3)?))?;
//! let gt = array![[0u16, 1, 1], [0, 2, 2]];
//! let pred = array![[0u16, 1, 0], [0, 2, 2]];
//! session.update(Some("a"), pred.view(), gt.view())?;
//! let doc = session.compute();
//! assert_eq!(doc["images"], 1);
//! assert_eq!(doc["classes"][1]["jaccard"], 0.5);
//! assert_eq!(doc["mean_classes"], serde_json::json!([1, 2]));
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```
//!
//! Every pair has a key: the one given, or an automatic one (`000000`,
//! `000001`, …, skipping every number a given key spells). A key is counted
//! once: a repeat is refused, across [`merge`](Session::merge)s too, so
//! that a sampler padding its last batch cannot count a pair twice. The
//! session keeps the per-image measures (counts, F-beta and boundary values,
//! never masks) unless told not to; they feed [`per_image_csv`](Session::per_image_csv)
//! and the bootstrap. With [`SessionOptions::boundary`] set, each pair's
//! boundary measures (Boundary IoU, boundary F, HD95, ASSD) are computed by
//! the kernel `score --metrics …,boundary` calls, and the document holds
//! them where the folder run's does. Sessions merge exactly (integer
//! counts, exact F-beta and distance sums) and save to bytes ([`to_state_bytes`](Session::to_state_bytes)), the
//! format the Python `Evaluator` pickles.
//!
//! Every refusal is a [`SessionError`] and counts nothing of the call.

#[cfg(test)]
mod boundary_tests;
mod compute;
mod error;
mod keys;
#[cfg(test)]
mod label_tests;
mod record;
mod state;
#[cfg(test)]
mod tests;

use std::collections::HashSet;

use ndarray::{ArrayView2, ArrayView3, Axis};
use rayon::prelude::*;

use crate::classes::ClassSet;
use crate::evaluate::measure_pair;
use crate::labels::{LabelConfig, LabelMapping};
use crate::metrics::{
    BoundaryBuffers, BoundaryMeasures, BoundaryParams, ClassCounts, ConfusionMatrix, FbetaParams,
    FbetaResult, FbetaScratch, MeasureError, Slots, measure_boundary,
};
use crate::summary::{Accumulator, MetricSet};

/// Which averages [`Session::compute_averaged`] reports (`score
/// --average`'s choice; `Images` and `Both` give the same document).
pub use crate::report::Average;
pub use error::{MaskRole, OutOfRangeLabels, PairProblem, SessionError};
pub use keys::{PairAt, python_repr, python_shape};
use keys::{Quoted, auto_number, next_free_auto};
pub use record::SessionRecord;
use record::fbeta_values;

/// What a [`Session`] computes.
#[derive(Debug, Clone, PartialEq)]
pub struct SessionOptions {
    /// The classes (with background and ignore ids).
    pub classes: ClassSet,
    /// Which measures to compute.
    pub metrics: MetricSet,
    /// Weighted F-beta parameters (checked by [`Session::new`] even when
    /// F-beta is not computed).
    pub fbeta: FbetaParams,
    /// Keep each pair's measures, for [`Session::per_image_csv`] and the
    /// bootstrap (a few hundred bytes per pair).
    pub keep_per_image: bool,
    /// The label transforms applied to each side as pairs are added (from
    /// [`LabelOptions::resolve`](crate::labels::LabelOptions::resolve)).
    pub labels: LabelMapping,
    /// What the config records of them (`None`: nothing is remapped).
    pub labels_config: Option<LabelConfig>,
    /// Also compute the boundary measures (Boundary IoU, boundary F, HD95,
    /// ASSD), with these settings, as `score --metrics …,boundary` does
    /// (`None`: not computed). Checked by [`Session::new`].
    pub boundary: Option<BoundaryParams>,
}

impl SessionOptions {
    /// Every measure but the boundary ones, the paper's F-beta settings,
    /// per-image values kept.
    /// Change fields with struct-update syntax:
    /// `SessionOptions { keep_per_image: false, ..SessionOptions::new(c) }`.
    pub fn new(classes: ClassSet) -> Self {
        Self {
            classes,
            metrics: MetricSet::default(),
            fbeta: FbetaParams::default(),
            keep_per_image: true,
            labels: LabelMapping::default(),
            labels_config: None,
            boundary: None,
        }
    }
}

/// One measured pair, before it is counted.
struct Measured {
    size: (usize, usize),
    counts: Option<Vec<ClassCounts>>,
    fwb: Option<Vec<Option<FbetaResult>>>,
    /// The pair's full confusion matrix (with the Jaccard family).
    matrix: Option<ConfusionMatrix>,
    /// The boundary measures (when computed).
    boundary: Option<BoundaryMeasures>,
}

/// Buffers reused from one pair to the next (one set per thread).
#[derive(Debug, Clone, Default)]
struct PairScratch {
    fbeta: FbetaScratch,
    boundary: BoundaryBuffers,
}

/// Counts one measured pair into `acc`, all of it or (refused: an overflow
/// of corrupt counts) none of it.
fn count(acc: &mut Accumulator, key: &str, m: &Measured) -> Result<(), SessionError> {
    let overflow = |reason| SessionError::Overflow {
        key: key.to_string(),
        reason,
    };
    // The boundary sums are checked first and the counts added next, which
    // fail before anything is counted; after them nothing can fail.
    if let Some(b) = &m.boundary {
        acc.check_boundary(b).map_err(overflow)?;
    }
    acc.add_image(m.counts.as_deref(), fbeta_values(&m.fwb).as_deref())
        .map_err(overflow)?;
    // Every cell of the summed matrix is at most a summed TP or FN of its
    // row's class, which did not overflow: this cannot fail after the
    // counts were added.
    if let Some(matrix) = &m.matrix {
        acc.add_matrix(matrix).map_err(overflow)?;
    }
    if let Some(b) = &m.boundary {
        acc.add_boundary(b).map_err(overflow)?;
    }
    Ok(())
}

/// The in-memory keyed evaluator (see the [module docs](self)).
#[derive(Clone)]
pub struct Session {
    classes: ClassSet,
    metrics: MetricSet,
    fbeta: FbetaParams,
    labels: LabelMapping,
    labels_config: Option<LabelConfig>,
    boundary: Option<BoundaryParams>,
    acc: Accumulator,
    /// Per-image records (`None` when not kept).
    records: Option<Vec<SessionRecord>>,
    /// The keys given by the caller (automatic ones are not listed).
    keys: HashSet<String>,
    /// The counter of automatic keys.
    next_auto: u64,
    scratch: PairScratch,
}

impl std::fmt::Debug for Session {
    /// The settings and what was counted; not the reused buffers.
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Session")
            .field("classes", &self.classes)
            .field("metrics", &self.metrics)
            .field("fbeta", &self.fbeta)
            .field("boundary", &self.boundary)
            .field("pairs", &self.acc.images())
            .field("records", &self.records.as_ref().map(Vec::len))
            .field("given_keys", &self.keys.len())
            .field("next_auto", &self.next_auto)
            .finish()
    }
}

impl Session {
    /// An empty session; F-beta parameters or boundary settings outside
    /// their domain are refused.
    pub fn new(options: SessionOptions) -> Result<Self, SessionError> {
        options.fbeta.check().map_err(SessionError::Options)?;
        if let Some(b) = &options.boundary {
            b.check()
                .map_err(|e| SessionError::Options(MeasureError::Invalid(e)))?;
        }
        Ok(Self::empty(options))
    }

    fn empty(o: SessionOptions) -> Self {
        let mut acc = Accumulator::new(o.classes.len(), o.metrics);
        if o.metrics.jaccard {
            // What `--confusion` and `--average images` need: a session
            // counts both always, as `score --save-state` does.
            acc = acc.with_matrix().with_image_means();
        }
        if let Some(params) = o.boundary {
            acc = acc.with_boundary(params);
        }
        Self {
            acc,
            classes: o.classes,
            metrics: o.metrics,
            fbeta: o.fbeta,
            labels: o.labels,
            labels_config: o.labels_config,
            boundary: o.boundary,
            records: o.keep_per_image.then(Vec::new),
            keys: HashSet::new(),
            next_auto: 0,
            scratch: PairScratch::default(),
        }
    }

    /// The session's settings.
    pub fn options(&self) -> SessionOptions {
        SessionOptions {
            classes: self.classes.clone(),
            metrics: self.metrics,
            fbeta: self.fbeta,
            keep_per_image: self.records.is_some(),
            labels: self.labels.clone(),
            labels_config: self.labels_config.clone(),
            boundary: self.boundary,
        }
    }

    /// Whether the label conventions rewrite this side's ids before they
    /// are measured (then any 16-bit id may be given on that side).
    pub fn remaps(&self, role: MaskRole) -> bool {
        match role {
            MaskRole::Annotation => self.labels.gt.is_some(),
            MaskRole::Prediction => self.labels.pred.is_some(),
            MaskRole::Mask => false,
        }
    }

    /// The classes.
    pub fn classes(&self) -> &ClassSet {
        &self.classes
    }

    /// Number of pairs counted.
    pub fn len(&self) -> u64 {
        self.acc.images()
    }

    /// Whether no pair was counted.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// Whether per-image values are kept (they are not after a merge with a
    /// session that did not keep them).
    pub fn keeps_per_image(&self) -> bool {
        self.records.is_some()
    }

    /// The per-image records, in the order counted (`None` when not kept).
    pub fn records(&self) -> Option<&[SessionRecord]> {
        self.records.as_deref()
    }

    /// The exact sums everything is computed from.
    pub fn accumulator(&self) -> &Accumulator {
        &self.acc
    }

    /// How messages name the next pair given with `key` (or the next
    /// batch, with `None`): `key 'a'`, or `pair N` after `N` pairs.
    pub fn pair_at(&self, key: Option<&str>) -> PairAt {
        match key {
            Some(k) => PairAt::Key(k.to_string()),
            None => PairAt::Counted(self.len()),
        }
    }

    /// Checks the shapes of a pair (`[H, W]`) or a batch (`[N, H, W]`): no
    /// mask without pixels (annotation first), the same shape for both.
    /// [`update`](Self::update) and [`update_batch`](Self::update_batch)
    /// check this themselves; a front end that converts arrays of any
    /// dimension calls it first to report a mismatch in the same words.
    pub fn check_shapes(at: &PairAt, pred: &[usize], gt: &[usize]) -> Result<(), SessionError> {
        let problem = |problem| SessionError::Pair {
            at: at.clone(),
            problem,
        };
        for (role, shape) in [(MaskRole::Annotation, gt), (MaskRole::Prediction, pred)] {
            if let Some(empty) = PairProblem::empty_mask(role, shape) {
                return Err(problem(empty));
            }
        }
        if pred != gt {
            return Err(problem(PairProblem::ShapeMismatch {
                pred: pred.to_vec(),
                gt: gt.to_vec(),
            }));
        }
        Ok(())
    }

    /// Measures one pair and counts it under `key` (`None`: the next
    /// automatic key). An invalid pair or a repeated key is an error, and
    /// nothing is counted.
    pub fn update(
        &mut self,
        key: Option<&str>,
        pred: ArrayView2<'_, u16>,
        gt: ArrayView2<'_, u16>,
    ) -> Result<(), SessionError> {
        let at = self.pair_at(key);
        Self::check_shapes(&at, pred.shape(), gt.shape())?;
        let given = key.map(|k| vec![k.to_string()]);
        let (keys, next_auto) = self.new_keys(given.as_deref(), 1)?;
        let mut scratch = std::mem::take(&mut self.scratch);
        let measured = self.measure(pred, gt, &mut scratch, || at);
        self.scratch = scratch;
        let measured = measured?;
        let (key, automatic) = keys.into_iter().next().unwrap_or_default();
        count(&mut self.acc, &key, &measured)?;
        self.next_auto = next_auto;
        self.keep(key, automatic, measured);
        Ok(())
    }

    /// Measures a batch of `N` pairs (`[N, H, W]` each) in parallel, on the
    /// current rayon pool, and counts them in batch order under `keys` (one
    /// per pair; `None`: automatic keys). The result does not depend on the
    /// number of threads. When any pair is invalid the first one in batch
    /// order is the error, and nothing of the batch is counted.
    pub fn update_batch(
        &mut self,
        keys: Option<&[String]>,
        pred: ArrayView3<'_, u16>,
        gt: ArrayView3<'_, u16>,
    ) -> Result<(), SessionError> {
        Self::check_shapes(&self.pair_at(None), pred.shape(), gt.shape())?;
        let n = gt.len_of(Axis(0));
        let (new_keys, next_auto) = self.new_keys(keys, n)?;
        let measured = (0..n)
            .into_par_iter()
            .map_init(PairScratch::default, |scratch, i| {
                let (p, g) = (pred.index_axis(Axis(0), i), gt.index_axis(Axis(0), i));
                self.measure(p, g, scratch, || PairAt::Batch {
                    index: i,
                    key: (!new_keys[i].1).then(|| new_keys[i].0.clone()),
                })
            })
            .collect::<Vec<_>>()
            .into_iter()
            .collect::<Result<Vec<_>, _>>()?;
        let mut acc = self.acc.clone();
        for ((key, _), m) in new_keys.iter().zip(&measured) {
            count(&mut acc, key, m)?;
        }
        self.acc = acc;
        self.next_auto = next_auto;
        for ((key, automatic), m) in new_keys.into_iter().zip(measured) {
            self.keep(key, automatic, m);
        }
        Ok(())
    }

    /// The measures of one pair of equal shape, through the library's
    /// [`measure_pair`] and, when asked for, the boundary kernel the
    /// folder evaluator calls after it (what it computes from files).
    fn measure(
        &self,
        pred: ArrayView2<'_, u16>,
        gt: ArrayView2<'_, u16>,
        scratch: &mut PairScratch,
        at: impl FnOnce() -> PairAt,
    ) -> Result<Measured, SessionError> {
        let (classes, ignore) = (self.classes.len(), self.classes.ignore());
        let (pred_owned, gt_owned);
        let (pred, gt) = match (&self.labels.pred, &self.labels.gt) {
            (None, None) => (pred, gt),
            (p, g) => {
                let mut refused = None;
                pred_owned = remapped(p.as_ref(), pred, MaskRole::Prediction, &mut refused);
                gt_owned = remapped(g.as_ref(), gt, MaskRole::Annotation, &mut refused);
                if let Some(problem) = refused {
                    return Err(SessionError::Pair { at: at(), problem });
                }
                (
                    pred_owned.as_ref().map_or(pred, |m| m.view()),
                    gt_owned.as_ref().map_or(gt, |m| m.view()),
                )
            }
        };
        let m = measure_pair(
            pred,
            gt,
            &self.classes,
            self.metrics,
            &self.fbeta,
            &mut scratch.fbeta,
            self.metrics.jaccard,
        )
        .map_err(|e| {
            let problem = match e {
                MeasureError::Labels(l) => PairProblem::Labels(OutOfRangeLabels {
                    role: if l.in_prediction {
                        MaskRole::Prediction
                    } else {
                        MaskRole::Annotation
                    },
                    classes,
                    ignore,
                    offending: l.offending.iter().map(|&(id, n)| (id.into(), n)).collect(),
                }),
                other => PairProblem::Measure(other),
            };
            SessionError::Pair { at: at(), problem }
        })?;
        // Every id passed the validating pass above.
        let boundary = self.boundary.as_ref().map(|params| {
            let slots = Slots::new(classes, ignore);
            measure_boundary(pred, gt, &slots, params, &mut scratch.boundary)
        });
        Ok(Measured {
            size: (gt.ncols(), gt.nrows()),
            counts: m.counts,
            fwb: m.fwb,
            matrix: m.matrix,
            boundary,
        })
    }

    /// Keys for `n` new pairs: the given ones (checked for repeats within
    /// the call, against the keys already given and against the automatic
    /// keys already handed out), or made-up ones that skip every given key;
    /// each with whether it is automatic. Also the automatic counter once
    /// these are counted.
    fn new_keys(
        &self,
        given: Option<&[String]>,
        n: usize,
    ) -> Result<(Vec<(String, bool)>, u64), SessionError> {
        let Some(keys) = given else {
            let mut next = self.next_auto;
            let keys = (0..n)
                .map(|_| (next_free_auto(&mut next, &self.keys), true))
                .collect();
            return Ok((keys, next));
        };
        if keys.len() != n {
            return Err(SessionError::KeyCount {
                keys: keys.len(),
                pairs: n,
            });
        }
        let mut seen = HashSet::new();
        for k in keys {
            if self.keys.contains(k) || !seen.insert(k) {
                return Err(SessionError::RepeatedKey(k.clone()));
            }
            if auto_number(k).is_some_and(|i| i < self.next_auto) {
                return Err(SessionError::AutomaticKeyTaken(k.clone()));
            }
        }
        let keys = keys.iter().map(|k| (k.clone(), false)).collect();
        Ok((keys, self.next_auto))
    }

    /// Records a pair already added to the accumulator.
    fn keep(&mut self, key: String, automatic: bool, m: Measured) {
        if !automatic {
            self.keys.insert(key.clone());
        }
        if let Some(records) = &mut self.records {
            records.push(SessionRecord {
                key,
                automatic,
                size: m.size,
                counts: m.counts,
                fwb: m.fwb,
                boundary: m.boundary,
            });
        }
    }

    /// Adds everything `other` counted (exact: the result equals one
    /// session that saw every pair). Both must have the same classes,
    /// measures, F-beta and boundary settings, and no key given to both. The
    /// automatic keys of both are numbered again in order (this session's
    /// first) past every given key. Per-image values stay kept only when
    /// both kept them. On error nothing changes.
    pub fn merge(&mut self, other: &Session) -> Result<(), SessionError> {
        if other.classes != self.classes {
            // As Python literals: the names a list, the ids ints or None.
            let words = |c: &ClassSet| {
                let id = |i: Option<u16>| i.map_or("None".to_string(), |i| i.to_string());
                let names: Vec<String> = c.names().iter().map(|n| python_repr(n)).collect();
                format!(
                    "[{}] (background={}, ignore_index={})",
                    names.join(", "),
                    id(c.background()),
                    id(c.ignore())
                )
            };
            return Err(SessionError::MergeClasses {
                mine: words(&self.classes),
                theirs: words(&other.classes),
            });
        }
        let boundary_differs = other.boundary.is_some() != self.boundary.is_some();
        if other.metrics != self.metrics || other.fbeta != self.fbeta || boundary_differs {
            return Err(SessionError::MergeMeasures);
        }
        if let (Some(mine), Some(theirs)) = (&self.boundary, &other.boundary) {
            if let Some((mine, theirs)) = error::differing_boundary(mine, theirs) {
                return Err(SessionError::MergeBoundary { mine, theirs });
            }
        }
        if other.labels_config != self.labels_config {
            return Err(SessionError::MergeLabels);
        }
        let mut clash: Vec<&String> = other.keys.intersection(&self.keys).collect();
        clash.sort();
        if let Some(k) = clash.first() {
            return Err(SessionError::MergeRepeatedKey((*k).clone()));
        }
        let mut acc = self.acc.clone();
        acc.checked_merge(&other.acc)
            .map_err(SessionError::MergeOverflow)?;
        let given: HashSet<String> = self.keys.union(&other.keys).cloned().collect();
        match (&self.records, &other.records) {
            (Some(mine), Some(theirs)) => {
                let mut next = 0;
                let mut merged: Vec<SessionRecord> = mine.iter().chain(theirs).cloned().collect();
                for r in merged.iter_mut().filter(|r| r.automatic) {
                    r.key = next_free_auto(&mut next, &given);
                }
                self.records = Some(merged);
                self.next_auto = next;
            }
            _ => {
                self.records = None;
                self.next_auto = self.next_auto.saturating_add(other.next_auto);
            }
        }
        self.acc = acc;
        self.keys = given;
        Ok(())
    }

    /// Forgets every pair counted (the settings stay).
    pub fn reset(&mut self) {
        *self = Self::empty(self.options());
    }
}

/// Kept for the error messages of the state reader.
/// `mask` rewritten by `transform` (`None` when there is none, or when a
/// refusal was already found: the first, the prediction's, is reported).
fn remapped(
    transform: Option<&crate::labels::LabelTransform>,
    mask: ArrayView2<'_, u16>,
    role: MaskRole,
    refused: &mut Option<PairProblem>,
) -> Option<crate::io::Mask> {
    let t = transform.filter(|_| refused.is_none())?;
    let mut owned = mask.to_owned();
    match t.apply(&mut owned) {
        Ok(()) => Some(owned),
        Err(r) => {
            *refused = Some(PairProblem::Refused { role, refused: r });
            None
        }
    }
}

fn quoted(key: &str) -> String {
    Quoted(key).to_string()
}
