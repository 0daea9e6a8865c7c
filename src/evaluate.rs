//! The [`Evaluator`]: reads each pair, validates it, computes the per-image
//! measures in parallel, and streams the records in key order to a callback
//! while accumulating the dataset-level summary.

use std::path::PathBuf;

use rayon::prelude::*;

use crate::classes::ClassSet;
use crate::dataset::Pair;
use crate::error::{Error, Result};
use crate::io::{Mask, MaskReader};
use crate::metrics::{
    ClassCounts, FbetaParams, FbetaResult, FbetaScratch, LabelError, class_counts,
    weighted_fbeta_all,
};
use crate::occupancy::{ObjectSet, occupancy};
use crate::per_image::ImageScores;
use crate::summary::{Accumulator, MetricSet};

/// Pairs evaluated per parallel batch: big enough to keep every thread busy,
/// small enough that memory does not grow with the dataset.
const BATCH: usize = 256;

/// The measures of one decoded pair: per-class confusion counts (if J is
/// computed) and per-class weighted F-beta (if F-beta is computed; `None`
/// for a class the annotation does not hold).
pub type PairMeasures = (Option<Vec<ClassCounts>>, Option<Vec<Option<FbetaResult>>>);

/// The measures of one decoded pair of equal size, as the [`Evaluator`]
/// computes them: one validating confusion pass (it runs even when only
/// F-beta is asked for, so bad labels never pass), then weighted F-beta of
/// every class the annotation holds.
pub fn measure_pair(
    pred: ndarray::ArrayView2<u16>,
    gt: ndarray::ArrayView2<u16>,
    classes: &ClassSet,
    metrics: MetricSet,
    fbeta: &FbetaParams,
    scratch: &mut FbetaScratch,
) -> std::result::Result<PairMeasures, LabelError> {
    let (n, ignore) = (classes.len(), classes.ignore());
    let counts = class_counts(pred, gt, n, ignore)?;
    let fwb = metrics
        .fwb
        .then(|| weighted_fbeta_all(pred, gt, n, ignore, fbeta, scratch));
    Ok((metrics.jaccard.then_some(counts), fwb))
}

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
}

impl ImageRecord {
    /// The per-image values the dataset-level numbers (and the bootstrap)
    /// are made from.
    pub fn scores(&self) -> ImageScores {
        ImageScores {
            key: self.key.clone(),
            counts: self.counts.clone(),
            fwb: self.fwb_values(),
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
    gt: Mask,
    pred: Mask,
}

impl Default for EvalScratch {
    fn default() -> Self {
        Self::with_max_pixels(crate::io::DEFAULT_MAX_PIXELS)
    }
}

impl EvalScratch {
    /// The prediction and annotation of the pair read last (by
    /// [`Evaluator::evaluate_pair`]), e.g. to draw them.
    pub fn masks(&self) -> (&Mask, &Mask) {
        (&self.pred, &self.gt)
    }

    /// Buffers whose mask reader refuses masks over `max_pixels` pixels.
    pub fn with_max_pixels(max_pixels: u64) -> Self {
        Self {
            reader: MaskReader::with_max_pixels(max_pixels),
            fbeta: FbetaScratch::new(),
            gt: Mask::zeros((0, 0)),
            pred: Mask::zeros((0, 0)),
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
        let EvalScratch {
            reader,
            fbeta,
            gt,
            pred,
        } = scratch;
        reader.read_into(&pair.gt, gt)?;
        reader.read_into(&pair.pred, pred)?;
        self.evaluate_masks(pair, pred, gt, fbeta)
    }

    /// Computes the measures of an already decoded pair.
    pub fn evaluate_masks(
        &self,
        pair: &Pair,
        pred: &Mask,
        gt: &Mask,
        fbeta: &mut FbetaScratch,
    ) -> Result<ImageRecord> {
        if pred.dim() != gt.dim() {
            return Err(Error::SizeMismatch {
                pred: pair.pred.clone(),
                pred_w: pred.ncols(),
                pred_h: pred.nrows(),
                gt: pair.gt.clone(),
                gt_w: gt.ncols(),
                gt_h: gt.nrows(),
            });
        }
        let o = &self.opts;
        let (counts, fwb) = measure_pair(
            pred.view(),
            gt.view(),
            &o.classes,
            o.metrics,
            &o.fbeta,
            fbeta,
        )
        .map_err(|e| self.label_error(pair, e))?;
        Ok(ImageRecord {
            key: pair.key.clone(),
            pred: pair.pred.clone(),
            gt: pair.gt.clone(),
            size: (gt.ncols(), gt.nrows()),
            counts,
            occupancy: o
                .occupancy
                .as_ref()
                .and_then(|objects| occupancy(gt.view(), objects)),
            fwb,
        })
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
        let mut acc = Accumulator::new(self.opts.classes.len(), self.opts.metrics);
        for batch in pairs.chunks(BATCH) {
            let records: Vec<Result<ImageRecord>> = batch
                .par_iter()
                .map_init(
                    || EvalScratch::with_max_pixels(self.opts.max_pixels),
                    |scratch, pair| {
                        let r = self.evaluate_pair(pair, scratch);
                        progress();
                        r
                    },
                )
                .collect();
            for record in records {
                let record = record?;
                acc.add_image(record.counts.as_deref(), record.fwb_values().as_deref());
                on_record(&record)?;
            }
        }
        Ok(acc)
    }
}
