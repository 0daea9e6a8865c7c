//! A folder evaluation of soft maps: read, prepare, measure in parallel,
//! accumulate in the order of the pairs.

use std::sync::Mutex;

use rayon::prelude::*;

use super::read::Prediction;
use super::{
    SodAccumulator, SodOptions, SodScores, SodScratch, SoftReader, measure_levels, measure_soft,
};
use crate::dataset::Pair;
use crate::error::{Error, Result};

/// Pairs evaluated in parallel between two calls of the record callback.
const BATCH: usize = 256;

/// One evaluated pair.
#[derive(Debug, Clone, PartialEq)]
pub struct SodImageRecord {
    /// The pair's key (relative path without extension).
    pub key: String,
    /// Its measures.
    pub scores: SodScores,
}

/// Evaluates prediction/annotation pairs of soft maps.
#[derive(Debug, Clone)]
pub struct SodRun {
    opts: SodOptions,
    max_pixels: u64,
}

impl SodRun {
    /// A run with these options, refusing files of more than `max_pixels`.
    pub fn new(opts: SodOptions, max_pixels: u64) -> Self {
        Self { opts, max_pixels }
    }

    /// The options.
    pub fn options(&self) -> &SodOptions {
        &self.opts
    }

    /// Reads and measures one pair (the prediction normalised as the
    /// options say).
    pub fn evaluate_pair(
        &self,
        pair: &Pair,
        reader: &mut SoftReader,
        scratch: &mut SodScratch,
    ) -> Result<SodImageRecord> {
        let pred = reader.read_prediction_levels(&pair.pred)?;
        let gt = reader.read_annotation(&pair.gt, self.opts.gt_threshold)?;
        let (pred_h, pred_w) = match &pred {
            Prediction::Levels { values, .. } => values.dim(),
            Prediction::Map(map) => map.dim(),
        };
        if (pred_h, pred_w) != gt.dim() {
            return Err(Error::SizeMismatch {
                pred: pair.pred.clone(),
                pred_w,
                pred_h,
                gt: pair.gt.clone(),
                gt_w: gt.ncols(),
                gt_h: gt.nrows(),
            });
        }
        let scores = match pred {
            Prediction::Levels { values, max } => {
                let scores = measure_levels(values.view(), max, gt.view(), &self.opts, scratch);
                reader.give_back(Some(values), Some(gt));
                scores
            }
            Prediction::Map(map) if self.opts.normalize => {
                let map = super::normalize_prediction(map.view());
                measure_soft(map.view(), gt.view(), &self.opts, scratch)
            }
            Prediction::Map(map) => measure_soft(map.view(), gt.view(), &self.opts, scratch),
        };
        Ok(SodImageRecord {
            key: pair.key.clone(),
            scores: scores.map_err(|e| crate::error::Error::format(&pair.pred, e.to_string()))?,
        })
    }

    /// Evaluates every pair on the current rayon pool, calling `on_record`
    /// with each record in the order of `pairs` and `progress` once per
    /// finished pair. Stops at the first error in `pairs` order.
    pub fn run(
        &self,
        pairs: &[Pair],
        progress: &(dyn Fn() + Sync),
        mut on_record: impl FnMut(&SodImageRecord) -> Result<()>,
    ) -> Result<SodAccumulator> {
        let mut acc = SodAccumulator::new();
        let pool = Pool {
            free: Mutex::new(Vec::new()),
            max_pixels: self.max_pixels,
        };
        for batch in pairs.chunks(BATCH) {
            let records: Vec<Result<SodImageRecord>> = batch
                .par_iter()
                .map_init(
                    || pool.take(),
                    |buffers, pair| {
                        let (reader, scratch) = buffers.get();
                        let r = self.evaluate_pair(pair, reader, scratch);
                        progress();
                        r
                    },
                )
                .collect();
            for record in records {
                let record = record?;
                acc.add(&record.scores, &self.opts)
                    .map_err(|e| crate::error::Error::format(&record.key, e.to_string()))?;
                on_record(&record)?;
            }
        }
        Ok(acc)
    }
}

/// A reader and scratch buffers of one piece of work.
type Buffers = (SoftReader, SodScratch);

/// Buffers that outlive rayon's pieces of work: `map_init` makes a new
/// state for every piece it splits a batch into, and new buffers would grow
/// again on each. A piece takes grown ones from the pool and gives them back
/// when done; no result depends on what a buffer held before.
struct Pool {
    free: Mutex<Vec<Buffers>>,
    max_pixels: u64,
}

/// A piece's buffers, back to their pool when dropped.
struct Pooled<'a> {
    pool: &'a Pool,
    buffers: Option<Buffers>,
}

impl Pool {
    fn take(&self) -> Pooled<'_> {
        let reused = self.free.lock().unwrap_or_else(|e| e.into_inner()).pop();
        Pooled {
            pool: self,
            buffers: reused,
        }
    }
}

impl Pooled<'_> {
    fn get(&mut self) -> &mut Buffers {
        let max_pixels = self.pool.max_pixels;
        self.buffers.get_or_insert_with(|| {
            (
                SoftReader::with_max_pixels(max_pixels),
                SodScratch::default(),
            )
        })
    }
}

impl Drop for Pooled<'_> {
    fn drop(&mut self) {
        if let Some(b) = self.buffers.take() {
            let mut free = self.pool.free.lock().unwrap_or_else(|e| e.into_inner());
            free.push(b);
        }
    }
}
