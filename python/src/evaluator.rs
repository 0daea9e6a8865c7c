//! `Evaluator`: the accumulator of a validation loop. Each `update` measures
//! one pair (or a batch, in parallel) exactly as `affmetrics score` measures
//! a pair of files; `compute` finishes into the `score --json` document.

use std::collections::HashSet;
use std::path::PathBuf;
use std::sync::{Arc, Mutex};

use affmetrics::{
    Accumulator, BootstrapOptions, ClassCounts, ClassSet, FbetaParams, ImageRecord, MetricSet,
    SavedState, evaluate::measure_pair, metrics::FbetaResult, metrics::FbetaScratch,
    per_image::ImageScores, per_image::LongCsvWriter,
};
use ndarray::{ArrayView2, Axis, Ix2};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::PyBytes;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};

use crate::arrays::{Labels, Role, check_not_empty, label_message, labels};
use crate::convert::{guarded, py_err, to_py};
use crate::keys::{auto_number, context_of, next_free_auto, quoted};
use crate::options;

/// The measures of one pair, kept for `per_image` (counts and F-beta
/// values, never masks).
#[derive(Debug, Clone, Serialize, Deserialize)]
struct Record {
    key: String,
    /// The key was made up (`000000`, …): renumbered when merged.
    auto: bool,
    /// Width and height.
    size: (usize, usize),
    counts: Counts,
    fwb: Fwb,
}

/// What `update` needs, shared read-only by the threads of a batch.
struct Engine<'a> {
    classes: &'a ClassSet,
    metrics: MetricSet,
    fbeta: &'a FbetaParams,
}

impl Engine<'_> {
    /// The measures of one pair, through the library's `measure_pair` (what
    /// `Evaluator::evaluate_masks` computes from files).
    fn measure(
        &self,
        pred: ArrayView2<'_, u16>,
        gt: ArrayView2<'_, u16>,
        context: &str,
        scratch: &mut FbetaScratch,
    ) -> Result<(Counts, Fwb), String> {
        if pred.dim() != gt.dim() {
            return Err(format!(
                "{context}: size mismatch: the prediction is {}x{} but the annotation is {}x{} (width x height)",
                pred.ncols(),
                pred.nrows(),
                gt.ncols(),
                gt.nrows()
            ));
        }
        let (n, ignore) = (self.classes.len(), self.classes.ignore());
        measure_pair(
            pred,
            gt,
            self.classes,
            self.metrics,
            self.fbeta,
            scratch,
            false,
        )
        .map(|m| (m.counts, m.fwb))
        .map_err(|e| {
            let Some(e) = e.labels() else {
                return format!("{context}: {e}");
            };
            let which = if e.in_prediction {
                "prediction"
            } else {
                "annotation"
            };
            let found: Vec<(i128, u64)> = e
                .offending
                .iter()
                .map(|&(id, px)| (i128::from(id), px))
                .collect();
            label_message(context, which, n, ignore, &found)
        })
    }
}

/// The pickled form: the library's saved state (classes, settings, the
/// exact accumulator) plus what the state does not hold.
#[derive(Serialize, Deserialize)]
struct Pickled {
    format: String,
    version: u32,
    state: serde_json::Value,
    fbeta: FbetaParams,
    records: Option<Vec<Record>>,
    next_auto: u64,
    /// The keys given by the caller (sorted), kept also without records so
    /// that a repeat is refused either way.
    #[serde(default)]
    keys: Vec<String>,
}

const PICKLE_FORMAT: &str = "affmetrics-python-evaluator";
const PICKLE_VERSION: u32 = 1;

/// The accumulating evaluator (wrapped by `affmetrics.Evaluator`).
#[pyclass(module = "affmetrics._affmetrics", name = "_Evaluator")]
pub struct PyEvaluator {
    classes: ClassSet,
    metrics: MetricSet,
    fbeta: FbetaParams,
    acc: Accumulator,
    /// Per-image records (`None` when not kept).
    records: Option<Vec<Record>>,
    keys: HashSet<String>,
    next_auto: u64,
    scratch: FbetaScratch,
}

impl PyEvaluator {
    fn from_parts(
        classes: ClassSet,
        metrics: MetricSet,
        fbeta: FbetaParams,
        keep_per_image: bool,
    ) -> Self {
        Self {
            acc: Accumulator::new(classes.len(), metrics),
            classes,
            metrics,
            fbeta,
            records: keep_per_image.then(Vec::new),
            keys: HashSet::new(),
            next_auto: 0,
            scratch: FbetaScratch::new(),
        }
    }

    fn config(&self) -> serde_json::Value {
        options::config(&self.classes, self.metrics, &self.fbeta)
    }

    /// Keys for `n` new pairs: the given ones (checked for repeats, within
    /// the call, against the keys already given and against the automatic
    /// keys already handed out), or made-up ones that skip every given key.
    /// Also the automatic counter once these are added.
    fn new_keys(
        &self,
        given: Option<Vec<String>>,
        n: usize,
    ) -> PyResult<(Vec<(String, bool)>, u64)> {
        match given {
            None => {
                let mut next = self.next_auto;
                let keys = (0..n)
                    .map(|_| (next_free_auto(&mut next, &self.keys), true))
                    .collect();
                Ok((keys, next))
            }
            Some(keys) => {
                if keys.len() != n {
                    return Err(PyValueError::new_err(format!(
                        "{} keys for a batch of {n} pairs",
                        keys.len()
                    )));
                }
                let mut seen = HashSet::new();
                for k in &keys {
                    if self.keys.contains(k) || !seen.insert(k) {
                        return Err(PyValueError::new_err(format!(
                            "key {} was already counted: each pair is counted once (keys must be unique)",
                            quoted(k)
                        )));
                    }
                    if auto_number(k).is_some_and(|i| i < self.next_auto) {
                        return Err(PyValueError::new_err(format!(
                            "key {} is the automatic key of an earlier pair given without a key: give every pair a key, or none",
                            quoted(k)
                        )));
                    }
                }
                Ok((
                    keys.into_iter().map(|k| (k, false)).collect(),
                    self.next_auto,
                ))
            }
        }
    }

    /// Adds measured pairs. The engine's measures always fit; the one
    /// refusal left, a count past 2⁶⁴, is an error rather than a wrap.
    fn add(
        &mut self,
        keys: Vec<(String, bool)>,
        next_auto: u64,
        measured: Vec<MeasuredPair>,
    ) -> PyResult<()> {
        self.next_auto = next_auto;
        for ((key, auto), (size, counts, fwb)) in keys.into_iter().zip(measured) {
            let fwb_values: Option<Vec<Option<f64>>> = fwb
                .as_ref()
                .map(|v| v.iter().map(|r| r.map(|r| r.fbeta)).collect());
            self.acc
                .add_image(counts.as_deref(), fwb_values.as_deref())
                .map_err(|e| PyValueError::new_err(format!("key {}: {e}", quoted(&key))))?;
            if !auto {
                self.keys.insert(key.clone());
            }
            if let Some(records) = &mut self.records {
                records.push(Record {
                    key,
                    auto,
                    size,
                    counts,
                    fwb,
                });
            }
        }
        Ok(())
    }

    fn records(&self) -> PyResult<&[Record]> {
        self.records.as_deref().ok_or_else(|| {
            PyValueError::new_err(
                "per-image values were not kept (Evaluator(keep_per_image=False), or merged with one that did not keep them)",
            )
        })
    }
}

/// Per-class confusion counts of a pair, when the Jaccard family is computed.
type Counts = Option<Vec<ClassCounts>>;
/// Per-class weighted F-beta of a pair, when computed.
type Fwb = Option<Vec<Option<FbetaResult>>>;
/// A measured pair: (width, height), counts, F-beta.
type MeasuredPair = ((usize, usize), Counts, Fwb);

#[pymethods]
impl PyEvaluator {
    /// See `affmetrics.Evaluator`.
    #[new]
    #[pyo3(signature = (num_classes=None, class_names=None, preset=None, background=Some(0), ignore_index=None, jaccard=true, fwb=true, beta=1.0, fwb_legacy_beta=false, keep_per_image=true))]
    #[allow(clippy::too_many_arguments)]
    fn new(
        num_classes: Option<usize>,
        class_names: Option<Vec<String>>,
        preset: Option<&str>,
        background: Option<u16>,
        ignore_index: Option<u16>,
        jaccard: bool,
        fwb: bool,
        beta: f64,
        fwb_legacy_beta: bool,
        keep_per_image: bool,
    ) -> PyResult<Self> {
        let classes =
            options::class_set(num_classes, class_names, preset, background, ignore_index)?;
        let fbeta = options::fbeta_params(beta, fwb_legacy_beta)?;
        Ok(Self::from_parts(
            classes,
            options::metric_set(jaccard, fwb),
            fbeta,
            keep_per_image,
        ))
    }

    /// Measures one (H, W) pair or a (N, H, W) batch (in parallel) and adds
    /// it. Nothing is added when any pair of the call is invalid. Returns
    /// whether the prediction was read in place (no copy) — for tests.
    #[pyo3(signature = (pred, gt, key=None, keys=None))]
    fn update<'py>(
        &mut self,
        py: Python<'py>,
        pred: &Bound<'py, PyAny>,
        gt: &Bound<'py, PyAny>,
        key: Option<String>,
        keys: Option<Vec<String>>,
    ) -> PyResult<bool> {
        let context = key
            .as_deref()
            .map(|k| context_of(k, None))
            .unwrap_or_else(|| format!("pair {}", self.acc.images()));
        let role = |which| Role {
            which,
            context: &context,
            classes: self.classes.len(),
            ignore: self.classes.ignore(),
        };
        let gt_l: Labels<'py> = labels(py, gt, &[2, 3], &role("annotation"))?;
        let pred_l: Labels<'py> = labels(py, pred, &[2, 3], &role("prediction"))?;
        let (pv, gv) = (pred_l.view(), gt_l.view());
        check_not_empty(gv.shape(), &role("annotation"))?;
        check_not_empty(pv.shape(), &role("prediction"))?;
        if pv.shape() != gv.shape() {
            return Err(PyValueError::new_err(format!(
                "{context}: shape mismatch: the prediction has shape {:?} but the annotation {:?}",
                pv.shape(),
                gv.shape()
            )));
        }
        let engine = Engine {
            classes: &self.classes,
            metrics: self.metrics,
            fbeta: &self.fbeta,
        };
        let borrowed = pred_l.is_borrowed();
        if gv.ndim() == 2 {
            if keys.is_some() {
                return Err(PyValueError::new_err(
                    "keys= is for a (N, H, W) batch; give key= for one pair",
                ));
            }
            let (new_keys, next_auto) = self.new_keys(key.map(|k| vec![k]), 1)?;
            let (p2, g2) = (
                pv.into_dimensionality::<Ix2>().map_err(dim_err)?,
                gv.into_dimensionality::<Ix2>().map_err(dim_err)?,
            );
            let scratch = &mut self.scratch;
            let ctx = context.as_str();
            let r = guarded(py, || engine.measure(p2, g2, ctx, scratch))?;
            let (counts, fwb) = r.map_err(PyValueError::new_err)?;
            self.add(
                new_keys,
                next_auto,
                vec![((g2.ncols(), g2.nrows()), counts, fwb)],
            )?;
            return Ok(borrowed);
        }
        if key.is_some() {
            return Err(PyValueError::new_err(
                "key= is for one (H, W) pair; give keys=[...] for a (N, H, W) batch",
            ));
        }
        let n = gv.len_of(Axis(0));
        let (new_keys, next_auto) = self.new_keys(keys, n)?;
        let pool = batch_pool()?;
        let results: Vec<Result<MeasuredPair, String>> = guarded(py, || {
            pool.install(|| {
                (0..n)
                    .into_par_iter()
                    .map_init(FbetaScratch::new, |scratch, i| {
                        let p = pv.index_axis(Axis(0), i).into_dimensionality::<Ix2>();
                        let g = gv.index_axis(Axis(0), i).into_dimensionality::<Ix2>();
                        let (p, g) = match (p, g) {
                            (Ok(p), Ok(g)) => (p, g),
                            _ => return Err("internal: batch slice is not 2-D".to_string()),
                        };
                        let ctx = match new_keys[i] {
                            (_, true) => format!("batch index {i}"),
                            (ref k, false) => context_of(k, Some(i)),
                        };
                        engine
                            .measure(p, g, &ctx, scratch)
                            .map(|(c, f)| ((g.ncols(), g.nrows()), c, f))
                    })
                    .collect()
            })
        })?;
        // The first invalid pair in batch order; nothing is added then.
        let measured = results
            .into_iter()
            .collect::<Result<Vec<_>, String>>()
            .map_err(PyValueError::new_err)?;
        self.add(new_keys, next_auto, measured)?;
        Ok(borrowed)
    }

    /// The summary document (`score --json`'s schema) as JSON-like Python
    /// objects; with `bootstrap=B`, percentile intervals over the images
    /// (with `group_by`, over whole groups of them: `--group-by`).
    #[pyo3(signature = (bootstrap=None, seed=0, level=0.95, group_by=None))]
    fn compute<'py>(
        &self,
        py: Python<'py>,
        bootstrap: Option<usize>,
        seed: u64,
        level: f64,
        group_by: Option<&str>,
    ) -> PyResult<Bound<'py, PyAny>> {
        let resampling = options::resampling(group_by, bootstrap)?;
        let summary = self.acc.finish(&self.classes);
        let boot = match bootstrap {
            None => None,
            Some(resamples) => {
                let images: Vec<ImageScores> = self
                    .records()
                    .map_err(|_| {
                        PyValueError::new_err(
                            "the bootstrap needs the per-image values: keep_per_image=True",
                        )
                    })?
                    .iter()
                    .map(|r| ImageScores {
                        key: r.key.clone(),
                        counts: r.counts.clone(),
                        fwb: r
                            .fwb
                            .as_ref()
                            .map(|v| v.iter().map(|x| x.map(|x| x.fbeta)).collect()),
                    })
                    .collect();
                let opts = BootstrapOptions {
                    resamples,
                    level,
                    seed,
                };
                let (classes, metrics) = (&self.classes, self.metrics);
                let b = guarded(py, || {
                    affmetrics::stats::bootstrap_by(&images, classes, metrics, &opts, &resampling)
                })?;
                Some(b.map_err(py_err)?)
            }
        };
        let mut extra = serde_json::Map::new();
        extra.insert("mean_classes".into(), options::mean_classes(&self.classes));
        let doc = options::summary_document(&summary, self.config(), extra, boot.as_ref());
        to_py(py, &doc)
    }

    /// The per-image values as the tidy CSV of `score --per-image`
    /// (`image,class,tp,fp,fn,tn,iou,tpw,fpw,fnw,fwb`), header included.
    fn per_image_csv(&self, py: Python<'_>) -> PyResult<String> {
        let records = self.records()?;
        let classes = &self.classes;
        let bytes = guarded(py, || -> affmetrics::Result<Vec<u8>> {
            let mut w = LongCsvWriter::new(Vec::new(), classes)?;
            for r in records {
                w.write(&ImageRecord {
                    key: r.key.clone(),
                    pred: PathBuf::new(),
                    gt: PathBuf::new(),
                    size: r.size,
                    counts: r.counts.clone(),
                    fwb: r.fwb.clone(),
                    occupancy: None,
                    matrix: None,
                    boundary: None,
                })?;
            }
            w.finish()
        })?
        .map_err(py_err)?;
        String::from_utf8(bytes).map_err(|e| PyValueError::new_err(e.to_string()))
    }

    /// Adds everything `other` counted (exact: integer counts and exact
    /// F-beta sums). Both must have the same classes and settings; keys
    /// given by the caller must not repeat across the two.
    fn merge(&mut self, other: &PyEvaluator) -> PyResult<()> {
        if other.classes != self.classes {
            return Err(PyValueError::new_err(format!(
                "cannot merge evaluators of different classes: [{}] (background {:?}, ignore {:?}) and [{}] (background {:?}, ignore {:?})",
                self.classes.names().join(", "),
                self.classes.background(),
                self.classes.ignore(),
                other.classes.names().join(", "),
                other.classes.background(),
                other.classes.ignore()
            )));
        }
        if other.metrics != self.metrics || other.fbeta != self.fbeta {
            return Err(PyValueError::new_err(
                "cannot merge evaluators that compute different measures (metrics, beta)",
            ));
        }
        let mut clash: Vec<&String> = other.keys.intersection(&self.keys).collect();
        clash.sort();
        if let Some(k) = clash.first() {
            return Err(PyValueError::new_err(format!(
                "key {} was counted by both evaluators: merging would count it twice \
                 (with DistributedSampler, padding repeats samples: pass drop_last=True or skip repeats)",
                quoted(k)
            )));
        }
        let given: HashSet<String> = self.keys.union(&other.keys).cloned().collect();
        let mut records = None;
        if let (Some(mine), Some(theirs)) = (&self.records, &other.records) {
            // The automatic keys of both, numbered again in order (this
            // evaluator's first) past every key given to either: a key
            // given to one never meets an automatic key of the other.
            let mut next = 0;
            let mut merged: Vec<Record> = mine.iter().chain(theirs).cloned().collect();
            for r in merged.iter_mut().filter(|r| r.auto) {
                r.key = next_free_auto(&mut next, &given);
            }
            records = Some((merged, next));
        }
        let mut acc = self.acc.clone();
        acc.checked_merge(&other.acc)
            .map_err(|e| PyValueError::new_err(format!("cannot merge: {e}")))?;
        self.acc = acc;
        self.keys = given;
        match records {
            Some((merged, next)) => {
                self.records = Some(merged);
                self.next_auto = next;
            }
            None => {
                self.records = None;
                self.next_auto = self.next_auto.saturating_add(other.next_auto);
            }
        }
        Ok(())
    }

    /// Forgets every pair counted (the settings stay).
    fn reset(&mut self) {
        let keep = self.records.is_some();
        *self = Self::from_parts(self.classes.clone(), self.metrics, self.fbeta, keep);
    }

    /// Number of pairs counted.
    #[getter]
    fn num_images(&self) -> u64 {
        self.acc.images()
    }

    /// The class names, in id order.
    #[getter]
    fn class_names(&self) -> Vec<String> {
        self.classes.names().to_vec()
    }

    /// Whether per-image values are kept.
    #[getter]
    fn keeps_per_image(&self) -> bool {
        self.records.is_some()
    }

    /// The whole state as bytes (JSON): the library's saved state of the
    /// accumulator plus the per-image values. `from_state` reads it back.
    fn state<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyBytes>> {
        let state = SavedState::new(
            self.classes.clone(),
            self.config(),
            Default::default(),
            None,
            usize::try_from(self.acc.images()).unwrap_or(usize::MAX),
            self.acc.clone(),
        );
        let p = Pickled {
            format: PICKLE_FORMAT.into(),
            version: PICKLE_VERSION,
            state: serde_json::to_value(&state)
                .map_err(|e| PyValueError::new_err(e.to_string()))?,
            fbeta: self.fbeta,
            records: self.records.clone(),
            next_auto: self.next_auto,
            keys: {
                let mut keys: Vec<String> = self.keys.iter().cloned().collect();
                keys.sort();
                keys
            },
        };
        let bytes = serde_json::to_vec(&p).map_err(|e| PyValueError::new_err(e.to_string()))?;
        Ok(PyBytes::new(py, &bytes))
    }

    /// An evaluator from `state()` bytes, checked like a state file
    /// (classes, consistent counts).
    #[staticmethod]
    fn from_state(data: &[u8]) -> PyResult<Self> {
        let bad =
            |e: String| PyValueError::new_err(format!("not an affmetrics evaluator state: {e}"));
        let p: Pickled = serde_json::from_slice(data).map_err(|e| bad(e.to_string()))?;
        if p.format != PICKLE_FORMAT || p.version != PICKLE_VERSION {
            return Err(bad(format!("format {:?} version {}", p.format, p.version)));
        }
        let text = serde_json::to_string(&p.state).map_err(|e| bad(e.to_string()))?;
        let state = SavedState::parse("<evaluator state>".as_ref(), &text)
            .map_err(|e| bad(e.to_string()))?;
        let metrics = state.accumulator.metrics();
        let images = state.accumulator.images();
        // The F-beta settings are those the constructor makes from β.
        let fbeta = options::fbeta_params(p.fbeta.beta, p.fbeta.legacy_beta)
            .map_err(|e| bad(e.to_string()))?;
        if fbeta != p.fbeta {
            return Err(bad("F-beta settings other than the constructor's".into()));
        }
        let user_keys: HashSet<String> = p.keys.iter().cloned().collect();
        if user_keys.len() != p.keys.len() {
            return Err(bad("a key appears twice".into()));
        }
        // The automatic counter skips the numbers given keys spell, so it
        // may run ahead of the pairs counted without a key (never behind),
        // by at most one number per given key.
        let auto_images = images.checked_sub(p.keys.len() as u64);
        if auto_images.is_none_or(|a| a > p.next_auto) || p.next_auto > images {
            return Err(bad(format!(
                "{} given keys and an automatic counter of {} for {images} images",
                p.keys.len(),
                p.next_auto
            )));
        }
        let mut ev = Self::from_parts(state.classes, metrics, fbeta, p.records.is_some());
        if let Some(records) = &p.records {
            // The records must add up to the state, exactly.
            let n = ev.classes.len();
            let mut acc = Accumulator::new(n, metrics);
            let mut keys = HashSet::new();
            let mut all_keys = HashSet::new();
            for r in records {
                let counts_ok = match &r.counts {
                    Some(c) => metrics.jaccard && c.len() == n,
                    None => !metrics.jaccard,
                };
                let fwb_ok = match &r.fwb {
                    Some(f) => metrics.fwb && f.len() == n,
                    None => !metrics.fwb,
                };
                if !counts_ok || !fwb_ok {
                    return Err(bad(format!(
                        "the record of key {} does not hold one value per class of the measures computed",
                        quoted(&r.key)
                    )));
                }
                if !all_keys.insert(r.key.as_str()) {
                    return Err(bad(format!("key {} appears twice", quoted(&r.key))));
                }
                if r.auto && auto_number(&r.key).is_none_or(|i| i >= p.next_auto) {
                    return Err(bad(format!(
                        "key {} is marked automatic but is not one the counter handed out",
                        quoted(&r.key)
                    )));
                }
                if !r.auto {
                    keys.insert(r.key.clone());
                }
                let fwb: Option<Vec<Option<f64>>> = r
                    .fwb
                    .as_ref()
                    .map(|v| v.iter().map(|x| x.map(|x| x.fbeta)).collect());
                acc.add_image(r.counts.as_deref(), fwb.as_deref())
                    .map_err(|e| bad(format!("the record of key {}: {e}", quoted(&r.key))))?;
            }
            if keys != user_keys {
                return Err(bad("the records' keys differ from the keys counted".into()));
            }
            // Exact sums may be held in other partials after merges, but
            // their values are exact: compare counts and values.
            let (a, s) = (acc.fbeta_means(), state.accumulator.fbeta_means());
            let same_fwb = (0..n).all(|c| {
                a.images(c) == s.images(c)
                    && a.mean(c).map(f64::to_bits) == s.mean(c).map(f64::to_bits)
            });
            if acc.images() != images
                || acc.confusion() != state.accumulator.confusion()
                || !same_fwb
            {
                return Err(bad(
                    "the per-image records do not add up to the counts (a tampered state)".into(),
                ));
            }
        }
        ev.keys = user_keys;
        ev.acc = state.accumulator;
        ev.records = p.records;
        ev.next_auto = p.next_auto;
        Ok(ev)
    }
}

/// The thread pool of batch updates, one per process: a child forked from a
/// process that already ran a batch (e.g. a `multiprocessing` worker) gets
/// a pool of its own, where rayon's global pool would wait forever for
/// threads that did not survive the fork.
fn batch_pool() -> PyResult<Arc<rayon::ThreadPool>> {
    static POOL: Mutex<Option<(u32, Arc<rayon::ThreadPool>)>> = Mutex::new(None);
    let pid = std::process::id();
    let mut slot = POOL.lock().unwrap_or_else(|e| e.into_inner());
    if let Some((owner, pool)) = slot.as_ref() {
        if *owner == pid {
            return Ok(Arc::clone(pool));
        }
    }
    let pool = Arc::new(
        rayon::ThreadPoolBuilder::new()
            .thread_name(|i| format!("affmetrics-{i}"))
            .build()
            .map_err(|e| pyo3::exceptions::PyRuntimeError::new_err(format!("thread pool: {e}")))?,
    );
    *slot = Some((pid, Arc::clone(&pool)));
    Ok(pool)
}

fn dim_err(e: ndarray::ShapeError) -> PyErr {
    PyValueError::new_err(e.to_string())
}
