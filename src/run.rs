//! A folder run, the use case "score these two folders": pair the files,
//! apply the label conventions, evaluate every pair, summarise, and give
//! the summary document with everything the run was asked to keep (per-image
//! records, the confusion matrix, worst lists, occupancy bins, bootstrap
//! intervals, a mergeable state).
//!
//! Every front door (`affmetrics score`, `affmetrics report`, Python's
//! `score()`) is a thin caller of [`FolderRun`], so their documents agree.
//!
//! ```
//! # let dir = tempfile::tempdir().unwrap();
//! # let (pred, gt) = (dir.path().join("pred"), dir.path().join("gt"));
//! # std::fs::create_dir_all(&pred).unwrap();
//! # std::fs::create_dir_all(&gt).unwrap();
//! use affmetrics::io::{encode_png_mask, PngMaskFormat};
//! let png = |m: ndarray::Array2<u16>| {
//!     encode_png_mask(m.view(), &PngMaskFormat { bit_depth: 8, palette: None, trns: None }).unwrap()
//! };
//! std::fs::write(pred.join("a.png"), png(ndarray::array![[0, 1], [1, 1]])).unwrap();
//! std::fs::write(gt.join("a.png"), png(ndarray::array![[0, 1], [1, 0]])).unwrap();
//!
//! use affmetrics::{ClassSet, FolderRun};
//! let run = FolderRun::new(&pred, &gt, ClassSet::numbered(2).unwrap());
//! let result = run.pair().unwrap().evaluate(&|| {}, |_| Ok(())).unwrap();
//! assert_eq!(result.summary.classes[1].values.jaccard, Some(2.0 / 3.0));
//! assert_eq!(result.document()["config"]["classes"], serde_json::json!(["class0", "class1"]));
//! ```

mod measures;
mod request;

pub use measures::{MeasureList, MeasureName};
pub use request::{BoundaryRequest, ConfusionForm, MAX_WORST, OptionError, RunRequest, Spelling};

use std::path::{Path, PathBuf};

use serde_json::{Map, Value, json};

use crate::class_inference::widen_scores;
use crate::classes::ClassSet;
use crate::dataset::{Pair, PairOptions, Pairing, Shard, pair_directories};
use crate::error::Result;
use crate::evaluate::{EvalOptions, Evaluator, ImageRecord, InferredClasses};
use crate::labels::LabelConfig;
use crate::occupancy::ObjectSet;
use crate::per_image::ImageScores;
use crate::report::{RunInfo, bins_json, summary_json};
use crate::state::{RunSources, SavedState};
use crate::stats::{BinEdges, BootstrapOptions, BootstrapSummary, OccupancyBins, Resampling};
use crate::summary::{Accumulator, MetricSet, Summary, UndefinedAs};
use crate::worst::WorstImages;

pub use crate::config::{AggregateConfig, MeasureConfig, RunConfig};

/// A folder run, described: what to pair, how to evaluate, what to keep.
/// [`FolderRun::new`] gives `score`'s defaults; change fields directly.
#[derive(Debug, Clone)]
pub struct FolderRun {
    /// The prediction folder (searched recursively).
    pub pred_dir: PathBuf,
    /// The annotation folder (searched recursively).
    pub gt_dir: PathBuf,
    /// How files are paired.
    pub pairing: PairOptions,
    /// How each pair is evaluated (classes, measures, label conventions…).
    pub eval: EvalOptions,
    /// What the config records of the label conventions in
    /// [`EvalOptions::labels`] (from [`LabelOptions::resolve`](crate::labels::LabelOptions::resolve)).
    pub labels_config: Option<LabelConfig>,
    /// Score only this shard of the pairs sorted by key.
    pub shard: Option<Shard>,
    /// Bootstrap intervals, resampling images or whole groups of them.
    pub bootstrap: Option<(BootstrapOptions, Resampling)>,
    /// The measures per bin of annotation occupancy.
    pub bins: Option<BinEdges>,
    /// The worst images, collected during the run.
    pub worst: Option<WorstImages>,
    /// Keep every image's scores (and occupancy, when measured) in the
    /// result, beyond what the bootstrap and the bins need.
    pub keep_images: bool,
    /// Report the means over images (`mean_over_images`) too.
    pub over_images: bool,
    /// How undefined values enter the means.
    pub undefined_as: UndefinedAs,
    /// Also give the mergeable state of the run ([`RunResult::state`]).
    pub save_state: bool,
    /// The command named in the config (`None` for `score`).
    pub command: Option<String>,
}

impl FolderRun {
    /// `score`'s defaults for `classes`: every measure, pairing by
    /// identical keys, nothing kept beyond the summary.
    pub fn new(pred_dir: impl AsRef<Path>, gt_dir: impl AsRef<Path>, classes: ClassSet) -> Self {
        Self {
            pred_dir: pred_dir.as_ref().to_path_buf(),
            gt_dir: gt_dir.as_ref().to_path_buf(),
            pairing: PairOptions::default(),
            eval: EvalOptions::new(classes),
            labels_config: None,
            shard: None,
            bootstrap: None,
            bins: None,
            worst: None,
            keep_images: false,
            over_images: false,
            undefined_as: UndefinedAs::default(),
            save_state: false,
            command: None,
        }
    }

    /// The config its documents record (when the classes are inferred,
    /// those known before the run: [`RunResult::info`] holds the classes
    /// inferred).
    pub fn config(&self) -> RunConfig {
        self.config_of(&self.eval.classes)
    }

    /// The config, with these classes.
    fn config_of(&self, classes: &ClassSet) -> RunConfig {
        let e = &self.eval;
        RunConfig {
            command: self.command.clone(),
            pred_dir: self.pred_dir.clone(),
            gt_dir: self.gt_dir.clone(),
            pred_suffix: self.pairing.pred_suffix.clone(),
            gt_suffix: self.pairing.gt_suffix.clone(),
            measures: MeasureConfig::new(classes, e.metrics, e.fbeta),
            boundary: self.eval.boundary,
            labels: self.labels_config.clone(),
            undefined_as: (self.undefined_as != UndefinedAs::default())
                .then_some(self.undefined_as),
            classes_inferred: e.infer_classes,
        }
    }

    /// Pairs the folders (when the bootstrap resamples groups, every key of
    /// the run's pairs must have one), before any mask is read.
    pub fn pair(self) -> Result<PairedRun> {
        let pairing = pair_directories(&self.pred_dir, &self.gt_dir, &self.pairing)?;
        let paired = PairedRun { run: self, pairing };
        if let Some((_, Resampling::Groups(by))) = &paired.run.bootstrap {
            crate::stats::Groups::new(paired.pairs().iter().map(|p| p.key.as_str()), by)?;
        }
        Ok(paired)
    }
}

/// A folder run whose files are paired: look at the pairing (warnings,
/// counts), then [`PairedRun::evaluate`].
#[derive(Debug)]
pub struct PairedRun {
    run: FolderRun,
    pairing: Pairing,
}

/// Everything a folder run computed.
#[derive(Debug)]
pub struct RunResult {
    /// The dataset-level results (intervals attached under a bootstrap).
    pub summary: Summary,
    /// The document's provenance: its config and the other top-level fields
    /// (`unpaired`, `input_sha256`, `shard`, `bootstrap`, `worst`, …).
    pub info: RunInfo,
    /// The exact sums of the pairs evaluated (with the confusion matrix when
    /// [`EvalOptions::confusion_matrix`]).
    pub accumulator: Accumulator,
    /// Every image's scores, in key order, when kept.
    pub images: Vec<ImageScores>,
    /// Every image's annotation occupancy (`NaN` where undefined), when
    /// measured and kept.
    pub occupancies: Option<Vec<f64>>,
    /// The bootstrap, when one was run.
    pub bootstrap: Option<BootstrapSummary>,
    /// The measures per occupancy bin, when asked for.
    pub bins: Option<OccupancyBins>,
    /// The worst images, when collected.
    pub worst: Option<WorstImages>,
    /// The mergeable state, when asked for.
    pub state: Option<SavedState>,
    /// The pairs evaluated.
    pub pairs: Vec<Pair>,
    /// The classes of the run: those it was given, or those it inferred.
    pub classes: ClassSet,
    /// What was inferred, when the classes were.
    pub inferred: Option<InferredClasses>,
}

impl RunResult {
    /// The summary document, as `score --json` writes it.
    pub fn document(&self) -> Value {
        summary_json(&self.summary, &self.info)
    }
}

impl PairedRun {
    /// The pairing: the pairs and what was left unpaired.
    pub fn pairing(&self) -> &Pairing {
        &self.pairing
    }

    /// The pairs this run evaluates (its shard's, when sharded).
    pub fn pairs(&self) -> &[Pair] {
        match self.run.shard {
            Some(s) => &self.pairing.pairs[s.range(self.pairing.pairs.len())],
            None => &self.pairing.pairs,
        }
    }

    /// Evaluates every pair in parallel (in the current rayon pool) and
    /// summarises. `progress` is called once per pair as it is measured;
    /// `on_record` sees each record in key order (to stream per-image
    /// files, or to stop the run with an error).
    pub fn evaluate(
        self,
        progress: &(dyn Fn() + Sync),
        mut on_record: impl FnMut(&ImageRecord) -> Result<()>,
    ) -> Result<RunResult> {
        let extra = self.provenance()?;
        let sources = match self.run.save_state {
            true => Some(RunSources {
                pred_dir: crate::io::resolved(&self.run.pred_dir),
                gt_dir: crate::io::resolved(&self.run.gt_dir),
                pred_sha256: crate::dataset::fingerprint_predictions(&self.pairing.pairs)?,
            }),
            false => None,
        };
        let run = &self.run;
        // With inferred classes the worst lists are ranked at the end, from
        // every image's scores: their classes are known only then.
        let rank_at_end = run.eval.infer_classes && run.worst.is_some();
        let keep = run.keep_images || run.bootstrap.is_some() || run.bins.is_some() || rank_at_end;
        let measure_occupancy = run.eval.occupancy.is_some();
        let (mut images, mut occupancies) = (Vec::new(), Vec::new());
        let mut worst = run.worst.clone().filter(|_| !rank_at_end);
        let evaluator = Evaluator::new(run.eval.clone());
        let acc = evaluator.run(self.pairs(), progress, |rec| {
            if let Some(w) = worst.as_mut() {
                w.add(&rec.key, rec.counts.as_deref(), rec.fwb_values().as_deref());
            }
            if keep {
                images.push(rec.scores());
                occupancies.push(rec.occupancy.unwrap_or(f64::NAN));
            }
            on_record(rec)
        })?;
        let (classes, inferred) = &run_classes(&run.eval, &acc, &mut images)?;
        if rank_at_end {
            worst = run
                .worst
                .as_ref()
                .map(|w| worst_of(&images, classes, run.eval.metrics, w.k()));
        }
        let run_config = run.config_of(classes);
        let config = run_config.to_json();
        let mut summary = acc
            .finish(classes)
            .with_undefined_as(run.undefined_as, classes);
        if !run.over_images {
            summary = summary.without_image_means();
        }
        let bootstrap = match &run.bootstrap {
            Some((opts, resampling)) => Some(crate::stats::bootstrap_by(
                &images,
                classes,
                run.eval.metrics,
                opts,
                resampling,
            )?),
            None => None,
        };
        if let Some(b) = &bootstrap {
            summary.attach_intervals(b);
        }
        let bins = match &run.bins {
            Some(edges) => Some(crate::stats::occupancy_bins(
                &images,
                &occupancies,
                edges,
                classes,
                run.eval.metrics,
            )?),
            None => None,
        };
        let state = sources.map(|s| {
            SavedState::new(
                classes.clone(),
                run_config.without_undefined_as().to_json(),
                extra.clone(),
                run.shard,
                self.pairing.pairs.len(),
                acc.clone(),
            )
            .with_sources(s)
        });
        let extra = self.document_fields(extra, bootstrap.as_ref(), bins.as_ref(), worst.as_ref());
        let pairs = self.pairs().to_vec();
        Ok(RunResult {
            summary,
            info: RunInfo { config, extra },
            accumulator: acc,
            images,
            occupancies: (keep && measure_occupancy).then_some(occupancies),
            bootstrap,
            bins,
            worst,
            state,
            pairs,
            classes: classes.clone(),
            inferred: inferred.clone(),
        })
    }

    /// The fields every document and state of the run carries: what was
    /// left unpaired and the test set's fingerprint.
    fn provenance(&self) -> Result<Map<String, Value>> {
        let p = &self.pairing;
        let mut extra = Map::new();
        extra.insert(
            "unpaired".into(),
            json!({"predictions": p.unpaired_pred.len(), "annotations": p.unpaired_gt.len()}),
        );
        extra.insert(
            "input_sha256".into(),
            json!(crate::dataset::fingerprint(&p.pairs)?),
        );
        Ok(extra)
    }

    /// The document's fields beyond the state's: the shard, the bootstrap
    /// settings, the bins, the worst lists.
    fn document_fields(
        &self,
        mut extra: Map<String, Value>,
        bootstrap: Option<&BootstrapSummary>,
        bins: Option<&OccupancyBins>,
        worst: Option<&WorstImages>,
    ) -> Map<String, Value> {
        if let Some(shard) = self.run.shard {
            extra.insert("shard".into(), json!(shard.to_string()));
            extra.insert("complete".into(), json!(shard.count == 1));
        }
        if let Some(b) = bootstrap {
            extra.insert("bootstrap".into(), b.settings_json());
        }
        if let Some(b) = bins {
            extra.insert("occupancy_bins".into(), bins_json(b));
        }
        if let Some(w) = worst {
            extra.insert("worst".into(), w.to_json());
        }
        extra
    }
}

impl RunConfig {
    /// The config without `undefined_as`: a saved state holds sums, which
    /// any choice can report (`merge --undefined-as`).
    fn without_undefined_as(mut self) -> Self {
        self.undefined_as = None;
        self
    }
}

/// The classes of a run once it is over: those it was given, or those it
/// inferred and what it saw (the kept `images` then widened to them).
fn run_classes(
    eval: &EvalOptions,
    acc: &Accumulator,
    images: &mut [ImageScores],
) -> Result<(ClassSet, Option<InferredClasses>)> {
    if !eval.infer_classes {
        return Ok((eval.classes.clone(), None));
    }
    let found = InferredClasses::of(acc);
    for s in images.iter_mut() {
        widen_scores(s, found.count);
    }
    let classes = crate::class_inference::inferred_set(&eval.classes, found.count)?;
    Ok((classes, Some(found)))
}

/// The worst lists of `images` (in key order) over `classes`: what a
/// [`WorstImages`] fed during the run holds.
fn worst_of(
    images: &[ImageScores],
    classes: &ClassSet,
    metrics: MetricSet,
    k: usize,
) -> WorstImages {
    let mut worst = WorstImages::new(classes, metrics, k);
    for s in images {
        worst.add(&s.key, s.counts.as_deref(), s.fwb.as_deref());
    }
    worst
}

/// The default object classes of occupancy: every class but the
/// background and the ignore id.
pub fn default_objects(classes: &ClassSet) -> ObjectSet {
    ObjectSet::non_background(classes.background(), classes.ignore())
}
