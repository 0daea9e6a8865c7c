//! The [`Evaluator`]: reads each pair, validates it, computes the per-image
//! measures in parallel, and streams the records in key order to a callback
//! while accumulating the dataset-level summary.

use std::path::PathBuf;
use std::sync::Mutex;

use rayon::prelude::*;

pub use crate::class_inference::{InferredClasses, MAX_INFERRED_CLASSES};
use crate::class_inference::{pad_boundary, pad_counts, pad_undefined, pair_classes};
use crate::classes::ClassSet;
use crate::dataset::Pair;
use crate::error::{Error, Result};
use crate::io::{LabelMask, Mask, MaskReader};
use crate::labels::LabelMapping;
use crate::metrics::{
    BoundaryBuffers, BoundaryMeasures, BoundaryParams, ClassCounts, ConfusionMatrix, FbetaParams,
    FbetaResult, FbetaScratch, Histogram, Label, LabelError, MeasureError, Slots, measure_boundary,
    same_size,
};
use crate::occupancy::{ObjectSet, occupancy};
use crate::per_image::{ImageScores, LegacyCsvWriter, LongCsvWriter};
use crate::summary::{Accumulator, MetricSet};

/// Pairs evaluated per parallel batch: big enough to keep every thread busy,
/// small enough that memory does not grow with the dataset.
const BATCH: usize = 256;

/// The most memory the confusion matrices of one batch's records may take.
const MATRIX_BATCH_BYTES: usize = 256 << 20;

/// The measures of one decoded pair, as [`measure_pair`] returns them.
#[derive(Debug, Clone, PartialEq)]
pub struct PairMeasures {
    /// Per-class confusion counts (when J is computed).
    pub counts: Option<Vec<ClassCounts>>,
    /// Per-class weighted F-beta (when F-beta is computed; `None` for a
    /// class the annotation does not hold).
    pub fwb: Option<Vec<Option<FbetaResult>>>,
    /// The full confusion matrix (when asked for).
    pub matrix: Option<ConfusionMatrix>,
    /// The boundary measures (when asked for; [`measure_pair`] leaves them
    /// out, the [`Evaluator`] adds them).
    pub boundary: Option<BoundaryMeasures>,
}

/// The measures of one decoded pair of equal size, as the [`Evaluator`]
/// computes them: one validating confusion pass (it runs even when only
/// F-beta is asked for, so bad labels never pass; it also yields the full
/// confusion matrix when `matrix` is set), then weighted F-beta of every
/// class the annotation holds. Views of different shapes, and F-beta
/// parameters outside their domain when F-beta is computed, are an error.
pub fn measure_pair(
    pred: ndarray::ArrayView2<u16>,
    gt: ndarray::ArrayView2<u16>,
    classes: &ClassSet,
    metrics: MetricSet,
    fbeta: &FbetaParams,
    scratch: &mut FbetaScratch,
    matrix: bool,
) -> std::result::Result<PairMeasures, MeasureError> {
    same_size(pred.dim(), gt.dim())?;
    if metrics.fwb {
        fbeta.check()?;
    }
    Ok(measure_labels(
        pred, gt, classes, metrics, fbeta, scratch, matrix,
    )?)
}

/// [`measure_pair`] on labels of either width (8-bit masks are measured as
/// decoded). One pass over the pixels validates every id (a 256-entry slot
/// table for 8-bit labels: invalid ids land in a slot of their own), counts
/// the joint histogram, finds every class's crop and lists the disagreeing
/// runs that the classes' F-beta then shares. Nothing is allocated here
/// once `scratch` has grown, except the returned vectors.
pub(crate) fn measure_labels<L: Label>(
    pred: ndarray::ArrayView2<L>,
    gt: ndarray::ArrayView2<L>,
    classes: &ClassSet,
    metrics: MetricSet,
    fbeta: &FbetaParams,
    scratch: &mut FbetaScratch,
    matrix: bool,
) -> std::result::Result<PairMeasures, LabelError> {
    let n = (classes.len(), classes.ignore());
    measure_ids(pred, gt, n, metrics, fbeta, scratch, matrix)
}

/// [`measure_labels`] with the classes given as their count and ignore id
/// (`(n, ignore)`): ids `0..n` are classes.
fn measure_ids<L: Label>(
    pred: ndarray::ArrayView2<L>,
    gt: ndarray::ArrayView2<L>,
    (n, ignore): (usize, Option<u16>),
    metrics: MetricSet,
    fbeta: &FbetaParams,
    scratch: &mut FbetaScratch,
    matrix: bool,
) -> std::result::Result<PairMeasures, LabelError> {
    assert_eq!(
        pred.dim(),
        gt.dim(),
        "prediction and annotation differ in size"
    );
    let slots = Slots::new(n, ignore);
    let cells = scratch.pair_pass(pred, gt, &slots, metrics.fwb);
    let hist = match Histogram::from_pass(n, cells, pred, gt, ignore) {
        Ok(h) => h,
        Err((cells, e)) => {
            scratch.return_cells(cells);
            return Err(e);
        }
    };
    let counts = metrics.jaccard.then(|| {
        let mut v = Vec::with_capacity(n);
        hist.class_counts_into(&mut v);
        v
    });
    let matrix = matrix.then(|| hist.matrix());
    scratch.return_cells(hist.into_cells());
    let fwb = metrics.fwb.then(|| {
        let mut out = Vec::with_capacity(n);
        scratch.fbeta_after_pass(pred, gt, n, ignore, fbeta, &mut out);
        out
    });
    Ok(PairMeasures {
        counts,
        fwb,
        matrix,
        boundary: None,
    })
}

/// The boundary measures of a pair whose ids passed the validating pass.
fn boundary_of<L: Label>(
    pred: ndarray::ArrayView2<L>,
    gt: ndarray::ArrayView2<L>,
    (n, ignore): (usize, Option<u16>),
    params: &BoundaryParams,
    buffers: &mut BoundaryBuffers,
) -> BoundaryMeasures {
    let slots = Slots::new(n, ignore);
    measure_boundary(pred, gt, &slots, params, buffers)
}

/// The most worker threads a run starts (`--jobs`, Python's `jobs=`);
/// 0 means one per core.
pub const MAX_JOBS: usize = 1024;

/// What to compute.
#[derive(Debug, Clone)]
pub struct EvalOptions {
    /// The classes (with background and ignore ids).
    pub classes: ClassSet,
    /// Which measures to compute.
    pub metrics: MetricSet,
    /// Weighted F-beta parameters (used when `metrics.fwb`).
    pub fbeta: FbetaParams,
    /// When set, each record also holds the annotation's object occupancy
    /// (percent of pixels whose class is in the set).
    pub occupancy: Option<ObjectSet>,
    /// The largest mask decoded, in pixels (see
    /// [`DEFAULT_MAX_PIXELS`](crate::io::DEFAULT_MAX_PIXELS)).
    pub max_pixels: u64,
    /// Also count the full confusion matrix of each pair (into
    /// [`ImageRecord::matrix`] and the run's [`Accumulator`]).
    pub confusion_matrix: bool,
    /// Also sum each image's J, P, R and Dice, for the means over images
    /// (see [`Accumulator::with_image_means`]).
    pub image_means: bool,
    /// Label conventions applied to each decoded mask before it is
    /// measured (label map, reduce-zero-label); the default changes nothing.
    pub labels: LabelMapping,
    /// Also compute the boundary measures, with these settings (`None`:
    /// not computed).
    pub boundary: Option<BoundaryParams>,
    /// Infer the classes from the ids seen: `classes` then gives the
    /// background, the ignore id and the fewest classes, each pair is
    /// measured with the classes `0..=` its largest id (at most
    /// [`MAX_INFERRED_CLASSES`]; an id above the ignore id is refused), and
    /// [`Evaluator::run`] widens its sums as larger ids are met, so its
    /// accumulator holds the classes `0..=` the largest id of the run.
    /// Label conventions need the classes up front and are refused then.
    pub infer_classes: bool,
}

impl EvalOptions {
    /// The default options for `classes`: every measure, the paper's F-beta
    /// settings, no occupancy, the default pixel limit, no confusion
    /// matrix, no image means, no label remapping, no boundary measures.
    /// Change fields with
    /// struct-update syntax: `EvalOptions { image_means: true, ..EvalOptions::new(c) }`.
    pub fn new(classes: ClassSet) -> Self {
        Self {
            classes,
            metrics: MetricSet::default(),
            fbeta: FbetaParams::default(),
            occupancy: None,
            max_pixels: crate::io::DEFAULT_MAX_PIXELS,
            confusion_matrix: false,
            image_means: false,
            labels: LabelMapping::default(),
            boundary: None,
            infer_classes: false,
        }
    }
}

/// The measures of one image pair.
#[derive(Debug, Clone, PartialEq)]
pub struct ImageRecord {
    /// The pair's key (relative path without extension).
    pub key: String,
    /// The prediction file.
    pub pred: PathBuf,
    /// The annotation file.
    pub gt: PathBuf,
    /// Width and height in pixels.
    pub size: (usize, usize),
    /// Per-class confusion counts, when the Jaccard family was computed.
    pub counts: Option<Vec<ClassCounts>>,
    /// Per-class weighted F-beta, when computed: `None` for the classes
    /// absent from this image's annotation.
    pub fwb: Option<Vec<Option<FbetaResult>>>,
    /// Object occupancy of the annotation in percent, when asked for.
    pub occupancy: Option<f64>,
    /// The pair's full confusion matrix, when asked for.
    pub matrix: Option<ConfusionMatrix>,
    /// The boundary measures, when asked for.
    pub boundary: Option<BoundaryMeasures>,
}

impl ImageRecord {
    /// Pads a record measured with fewer classes to `classes` classes (the
    /// classes it lacks are in neither of its masks), as if it had been
    /// measured with them.
    pub(crate) fn widen(&mut self, classes: usize) {
        pad_counts(&mut self.counts, classes);
        pad_undefined(&mut self.fwb, classes);
        if let Some(m) = self.matrix.as_mut().filter(|m| m.classes() < classes) {
            *m = m.widened(classes);
        }
        pad_boundary(&mut self.boundary, classes);
    }

    /// The per-image values the dataset-level numbers (and the bootstrap)
    /// are made from.
    pub fn scores(&self) -> ImageScores {
        ImageScores {
            key: self.key.clone(),
            counts: self.counts.clone(),
            fwb: self.fwb_values(),
            boundary: self.boundary.clone(),
        }
    }

    /// The per-class F-beta values alone (what the accumulator needs).
    pub fn fwb_values(&self) -> Option<Vec<Option<f64>>> {
        self.fwb
            .as_ref()
            .map(|v| v.iter().map(|r| r.map(|r| r.fbeta)).collect())
    }
}

/// Per-thread buffers reused from one pair to the next.
#[derive(Debug)]
pub struct EvalScratch {
    reader: MaskReader,
    fbeta: FbetaScratch,
    boundary: BoundaryBuffers,
    gt: Mask,
    pred: Mask,
    gt_labels: LabelMask,
    pred_labels: LabelMask,
    /// The last pair was measured from its 8-bit labels: `gt` and `pred`
    /// are widened only when asked for.
    narrow: bool,
}

impl Default for EvalScratch {
    fn default() -> Self {
        Self::with_max_pixels(crate::io::DEFAULT_MAX_PIXELS)
    }
}

impl EvalScratch {
    /// The prediction and annotation of the pair read last (by
    /// [`Evaluator::evaluate_pair`], label conventions applied), e.g. to
    /// draw them.
    pub fn masks(&mut self) -> (&Mask, &Mask) {
        if std::mem::take(&mut self.narrow) {
            self.gt_labels.widen_into(&mut self.gt);
            self.pred_labels.widen_into(&mut self.pred);
        }
        (&self.pred, &self.gt)
    }

    /// Buffers whose mask reader refuses masks over `max_pixels` pixels.
    pub fn with_max_pixels(max_pixels: u64) -> Self {
        Self {
            reader: MaskReader::with_max_pixels(max_pixels),
            fbeta: FbetaScratch::new(),
            boundary: BoundaryBuffers::default(),
            gt: Mask::zeros((0, 0)),
            pred: Mask::zeros((0, 0)),
            gt_labels: LabelMask::default(),
            pred_labels: LabelMask::default(),
            narrow: false,
        }
    }
}

/// Buffers that outlive the pieces of work of a run: rayon's `map_init`
/// makes a new state for every piece it splits a batch into, and new
/// buffers grow again (allocation, page faults, zeroing) to the largest crop
/// on every piece — tens of MB at 1920 × 1440, and page faults of two
/// threads serialise in the kernel. Each piece takes grown buffers from the
/// pool and gives them back when done. Results never depend on what a
/// buffer held before.
struct ScratchPool {
    free: Mutex<Vec<EvalScratch>>,
    max_pixels: u64,
}

/// A piece's buffers, back to their pool when dropped.
struct PooledScratch<'a> {
    pool: &'a ScratchPool,
    scratch: Option<EvalScratch>,
}

impl ScratchPool {
    fn new(max_pixels: u64) -> Self {
        Self {
            free: Mutex::new(Vec::new()),
            max_pixels,
        }
    }

    /// Grown buffers if the pool holds some, else new ones.
    fn take(&self) -> PooledScratch<'_> {
        let reused = self.free.lock().unwrap_or_else(|e| e.into_inner()).pop();
        PooledScratch {
            pool: self,
            scratch: Some(reused.unwrap_or_else(|| EvalScratch::with_max_pixels(self.max_pixels))),
        }
    }
}

impl PooledScratch<'_> {
    fn get(&mut self) -> &mut EvalScratch {
        self.scratch
            .get_or_insert_with(|| EvalScratch::with_max_pixels(self.pool.max_pixels))
    }
}

impl Drop for PooledScratch<'_> {
    fn drop(&mut self) {
        if let Some(s) = self.scratch.take() {
            let mut free = self.pool.free.lock().unwrap_or_else(|e| e.into_inner());
            free.push(s);
        }
    }
}

/// Runs the measures of [`EvalOptions`] over pairs of mask files.
#[derive(Debug, Clone)]
pub struct Evaluator {
    opts: EvalOptions,
}

impl Evaluator {
    /// An evaluator with the given options.
    pub fn new(opts: EvalOptions) -> Self {
        Self { opts }
    }

    /// The options.
    pub fn options(&self) -> &EvalOptions {
        &self.opts
    }

    /// Reads one pair and computes its measures.
    pub fn evaluate_pair(&self, pair: &Pair, scratch: &mut EvalScratch) -> Result<ImageRecord> {
        self.check_options()?;
        let EvalScratch {
            reader,
            fbeta,
            boundary,
            gt,
            pred,
            gt_labels,
            pred_labels,
            narrow,
        } = scratch;
        *narrow = false;
        reader.read_labels_into(&pair.gt, gt_labels)?;
        reader.read_labels_into(&pair.pred, pred_labels)?;
        // Two 8-bit masks without label conventions: measured as decoded.
        // Anything else is widened to 16 bits and remapped first.
        let conventions = self.opts.labels.gt.is_some() || self.opts.labels.pred.is_some();
        if let (LabelMask::U8(g), LabelMask::U8(p), false) =
            (&*gt_labels, &*pred_labels, conventions)
        {
            if p.dim() != g.dim() {
                return Err(self.size_mismatch(pair, p.dim(), g.dim()));
            }
            let o = &self.opts;
            let classes = self.pair_classes(pair, p.view(), g.view())?;
            let mut measures = measure_ids(
                p.view(),
                g.view(),
                classes,
                o.metrics,
                &o.fbeta,
                fbeta,
                o.confusion_matrix,
            )
            .map_err(|e| self.label_error(pair, e))?;
            measures.boundary = o
                .boundary
                .as_ref()
                .map(|b| boundary_of(p.view(), g.view(), classes, b, boundary));
            *narrow = true;
            let occupancy = o.occupancy.as_ref().and_then(|objects| {
                gt_labels.widen_into(gt);
                occupancy(gt.view(), objects)
            });
            return Ok(self.record(pair, (g.ncols(), g.nrows()), measures, occupancy));
        }
        gt_labels.widen_into(gt);
        pred_labels.widen_into(pred);
        self.opts
            .labels
            .apply(true, gt, &pair.gt, &self.opts.classes)?;
        self.opts
            .labels
            .apply(false, pred, &pair.pred, &self.opts.classes)?;
        self.measure_masks(pair, pred, gt, fbeta, boundary)
    }

    /// The classes a pair is measured with, as `(count, ignore id)`: the
    /// run's, or when they are inferred `0..=` the pair's largest id.
    fn pair_classes<L: Label + Ord>(
        &self,
        pair: &Pair,
        pred: ndarray::ArrayView2<L>,
        gt: ndarray::ArrayView2<L>,
    ) -> Result<(usize, Option<u16>)> {
        let (n, ignore) = (self.opts.classes.len(), self.opts.classes.ignore());
        if !self.opts.infer_classes {
            return Ok((n, ignore));
        }
        let n = pair_classes((pred, &pair.pred), (gt, &pair.gt), n, ignore)?;
        Ok((n, ignore))
    }

    fn size_mismatch(&self, pair: &Pair, pred: (usize, usize), gt: (usize, usize)) -> Error {
        Error::SizeMismatch {
            pred: pair.pred.clone(),
            pred_w: pred.1,
            pred_h: pred.0,
            gt: pair.gt.clone(),
            gt_w: gt.1,
            gt_h: gt.0,
        }
    }

    fn record(
        &self,
        pair: &Pair,
        size: (usize, usize),
        measures: PairMeasures,
        occupancy: Option<f64>,
    ) -> ImageRecord {
        let PairMeasures {
            counts,
            fwb,
            matrix,
            boundary,
        } = measures;
        ImageRecord {
            key: pair.key.clone(),
            pred: pair.pred.clone(),
            gt: pair.gt.clone(),
            size,
            counts,
            occupancy,
            fwb,
            matrix,
            boundary,
        }
    }

    /// Computes the measures of an already decoded pair (the boundary
    /// measures too, when asked for).
    pub fn evaluate_masks(
        &self,
        pair: &Pair,
        pred: &Mask,
        gt: &Mask,
        fbeta: &mut FbetaScratch,
    ) -> Result<ImageRecord> {
        self.measure_masks(pair, pred, gt, fbeta, &mut BoundaryBuffers::default())
    }

    /// [`Evaluator::evaluate_masks`] with the boundary buffers of a thread.
    fn measure_masks(
        &self,
        pair: &Pair,
        pred: &Mask,
        gt: &Mask,
        fbeta: &mut FbetaScratch,
        boundary: &mut BoundaryBuffers,
    ) -> Result<ImageRecord> {
        if pred.dim() != gt.dim() {
            return Err(self.size_mismatch(pair, pred.dim(), gt.dim()));
        }
        let o = &self.opts;
        let classes = self.pair_classes(pair, pred.view(), gt.view())?;
        if o.metrics.fwb {
            // As measure_pair checks them (evaluate_masks is called alone).
            o.fbeta.check().map_err(|e| self.measure_error(pair, e))?;
        }
        let mut measures = measure_ids(
            pred.view(),
            gt.view(),
            classes,
            o.metrics,
            &o.fbeta,
            fbeta,
            o.confusion_matrix,
        )
        .map_err(|e| self.label_error(pair, e))?;
        measures.boundary = o
            .boundary
            .as_ref()
            .map(|b| boundary_of(pred.view(), gt.view(), classes, b, boundary));
        let occupancy = o
            .occupancy
            .as_ref()
            .and_then(|objects| occupancy(gt.view(), objects));
        Ok(self.record(pair, (gt.ncols(), gt.nrows()), measures, occupancy))
    }

    fn label_error(&self, pair: &Pair, e: LabelError) -> Error {
        Error::LabelOutOfRange {
            path: if e.in_prediction {
                pair.pred.clone()
            } else {
                pair.gt.clone()
            },
            classes: self.opts.classes.len(),
            ignore: self.opts.classes.ignore(),
            offending: e.offending,
        }
    }

    /// A [`measure_pair`] error as the library's, naming the pair's files
    /// (sizes were compared before, with the file names).
    fn measure_error(&self, pair: &Pair, e: MeasureError) -> Error {
        match e {
            MeasureError::Labels(e) => self.label_error(pair, e),
            other => Error::Config(format!(
                "{} / {}: {other}",
                pair.pred.display(),
                pair.gt.display()
            )),
        }
    }

    /// The F-beta parameters, checked when F-beta is computed: a bad kernel
    /// or β is a configuration error before any pair is read. So are label
    /// conventions with inferred classes.
    fn check_options(&self) -> Result<()> {
        let labels = &self.opts.labels;
        if self.opts.infer_classes && (labels.gt.is_some() || labels.pred.is_some()) {
            return Err(Error::Config(
                "label conventions (a label map, reduce-zero-label) need the classes up front: name the classes rather than infer them".into(),
            ));
        }
        if self.opts.metrics.fwb {
            self.opts
                .fbeta
                .check()
                .map_err(|e| Error::Config(format!("weighted F-beta: {e}")))?;
        }
        Ok(())
    }

    /// Evaluates every pair on the current rayon pool, calling `on_record`
    /// with each record in the order of `pairs`, and `progress` once per
    /// finished pair (from any thread). Stops at the first error (the first
    /// in `pairs` order among those evaluated).
    pub fn run(
        &self,
        pairs: &[Pair],
        progress: &(dyn Fn() + Sync),
        mut on_record: impl FnMut(&ImageRecord) -> Result<()>,
    ) -> Result<Accumulator> {
        self.check_options()?;
        let classes = self.opts.classes.len();
        let mut acc = Accumulator::new(classes, self.opts.metrics);
        if self.opts.image_means && self.opts.metrics.jaccard {
            acc = acc.with_image_means();
        }
        if let Some(params) = self.opts.boundary {
            acc = acc.with_boundary(params);
        }
        let mut batch = BATCH;
        if self.opts.confusion_matrix {
            acc = acc.with_matrix();
            // Each record of a batch holds classes × (classes + 1) counts:
            // keep a batch's matrices within MATRIX_BATCH_BYTES (when the
            // classes are inferred, as many as any image may make).
            let most = match self.opts.infer_classes {
                true => MAX_INFERRED_CLASSES,
                false => classes,
            };
            let bytes = most * (most + 1) * 8;
            batch =
                (MATRIX_BATCH_BYTES / bytes.max(1)).clamp(2 * rayon::current_num_threads(), BATCH);
        }
        let pool = ScratchPool::new(self.opts.max_pixels);
        for batch in pairs.chunks(batch) {
            let records: Vec<Result<ImageRecord>> = batch
                .par_iter()
                .map_init(
                    || pool.take(),
                    |scratch, pair| {
                        let r = self.evaluate_pair(pair, scratch.get());
                        progress();
                        r
                    },
                )
                .collect();
            for record in records {
                let mut record = record?;
                if self.opts.infer_classes {
                    let width = record_classes(&record).unwrap_or(0);
                    acc.widen(width);
                    record.widen(acc.confusion().classes());
                }
                let internal = |e: MeasureError| Error::Config(format!("{}: {e}", record.key));
                acc.add_image(record.counts.as_deref(), record.fwb_values().as_deref())
                    .map_err(internal)?;
                if let Some(m) = &record.matrix {
                    acc.add_matrix(m).map_err(internal)?;
                }
                if let Some(b) = &record.boundary {
                    acc.add_boundary(b).map_err(internal)?;
                }
                on_record(&record)?;
            }
        }
        Ok(acc)
    }
}
/// The classes a record was measured with (from its counts or its F-beta
/// values), if it holds either.
fn record_classes(rec: &ImageRecord) -> Option<usize> {
    rec.counts
        .as_ref()
        .map(Vec::len)
        .or(rec.fwb.as_ref().map(Vec::len))
}

// The writers' methods for a record live here, beside the record, so that
// the per-image writers (a module below this one) never import it.
impl<W: std::io::Write> LongCsvWriter<W> {
    /// Writes the rows of one image.
    pub fn write(&mut self, rec: &ImageRecord) -> Result<()> {
        self.write_measures(
            &rec.key,
            rec.counts.as_deref(),
            rec.fwb.as_deref(),
            rec.boundary.as_ref(),
        )
    }
}

impl<W: std::io::Write> LegacyCsvWriter<W> {
    /// Writes the row of one image, named as the paper's evaluator names it:
    /// the key's folders (relative to the annotation root) and the
    /// annotation's file name.
    pub fn write(&mut self, rec: &ImageRecord) -> Result<()> {
        let file = rec
            .gt
            .file_name()
            .map(|n| n.to_string_lossy().into_owned())
            .unwrap_or_default();
        let name = match rec.key.rsplit_once('/') {
            Some((dirs, _)) => format!("{dirs}/{file}"),
            None => file,
        };
        self.write_row(&name, rec.counts.as_deref(), rec.fwb.as_deref())
    }
}
