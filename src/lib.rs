//! # affmetrics
//!
//! Exact, fast evaluation of semantic and affordance segmentation masks.
//!
//! Data flows one way, one public module per stage:
//!
//! ```text
//! read masks ─► pair files ─► per-image measures (in parallel)
//!     ─► accumulate (exact) ─► summarise ─► report (table, CSV, JSON, …)
//! ```
//!
//! Every metric is a plain function over [`ndarray`] views, and every
//! dataset-level number comes from a mergeable accumulator, so you can build
//! your own evaluator from the pieces:
//!
//! ```
//! use ndarray::array;
//! use affmetrics::{ClassSet, Confusion};
//!
//! let gt   = array![[0u16, 1, 1], [0, 2, 2]];
//! let pred = array![[0u16, 1, 0], [0, 2, 2]];
//! let mut acc = Confusion::new(3);
//! acc.add_masks(pred.view(), gt.view(), None).unwrap();
//! assert_eq!(acc.class(1).jaccard(), Some(0.5));
//! assert_eq!(acc.class(1).precision(), Some(1.0));
//! ```
//!
//! ## The API by pipeline stage
//!
//! The items most programs need are at the crate root; everything else
//! lives in the public module that names its stage (imageproc-style
//! namespaces: `affmetrics::metrics::edge_distance`). A root item is the
//! same item as its module path, re-exported.
//!
//! | stage | module | headline items (at the root) |
//! |---|---|---|
//! | read and write masks | [`io`] | [`read_mask`], [`MaskReader`] (reused buffers, pixel limit), [`Mask`] |
//! | pair files | [`dataset`] | [`pair_directories`], [`PairOptions`], [`Pairing`] |
//! | classes and label conventions | [`classes`], [`labels`] | [`ClassSet`], [`Preset`], [`LabelMapping`] |
//! | per-image measures, accumulators | [`metrics`] | [`class_counts`], [`ClassCounts`], [`Confusion`], [`ConfusionMatrix`], [`weighted_fbeta_class`], [`FbetaParams`], [`distance_transform`] |
//! | evaluate folders | [`evaluate`] | [`Evaluator`], [`EvalOptions`], [`ImageRecord`] |
//! | the use cases | [`run`], [`session`] | [`FolderRun`] (pair two folders, evaluate, summarise: what `score` does), [`RunConfig`], [`RunResult`]; [`Session`] (in memory, keyed: what Python's `Evaluator` wraps), [`SessionOptions`] |
//! | summarise | [`summary`] | [`Accumulator`], [`MetricSet`], [`Metric`], [`Summary`], [`SummaryDocument`], [`parse_summary_json`] |
//! | render (table, Markdown, CSV, JSON, LaTeX) | [`report`] | `report::render`, `report::summary_json` |
//! | per-image records | [`per_image`] | `per_image::LongCsvWriter`, `per_image::read_per_image_csv` |
//! | shard states | [`state`] | [`SavedState`], [`merge_states`] |
//! | statistics | [`stats`] | [`bootstrap`], [`BootstrapOptions`]; `stats::compare_paired`, `stats::occupancy_bins` |
//! | scale studies | [`rescale`], [`occupancy`](mod@occupancy), [`sweep`], [`compare`] | [`rescale_mask`], [`Factor`], [`occupancy()`](crate::occupancy()), [`BoxStats`] |
//! | worst images | [`worst`] | [`WorstImages`] |
//! | soft maps (salient objects) | [`sod`] | `sod::measure_soft`, `sod::SodAccumulator`, `sod::SodRun` |
//! | figures (feature `plot`) | `plot` | `plot::occupancy_boxes`, `plot::sweep_curves`, `plot::class_bars` |
//! | error overlays (feature `plot`) | `overlay` | `overlay::render_overlay`, `overlay::overlay_pair` |
//! | HTML report (feature `plot`) | `html` | `html::report_html`, `html::ReportData` |
//!
//! `docs/library.md` has an example per stage. The exact definitions of
//! every number are in `docs/metrics.md`.

#![warn(missing_docs)]

mod boundary_summary;
mod class_inference;
mod compare_measure;
mod config;
mod error;
mod measure;
mod text;
mod user_text;

pub mod classes;
pub mod compare;
pub mod dataset;
pub mod evaluate;
pub mod io;
pub mod labels;
pub mod metrics;
pub mod occupancy;
pub mod per_image;
pub mod report;
pub mod rescale;
pub mod run;
pub mod session;
pub mod sod;
pub mod state;
pub mod stats;
pub mod summary;
pub mod sweep;
pub mod worst;

#[cfg(feature = "plot")]
pub mod html;
#[cfg(feature = "plot")]
pub mod overlay;
#[cfg(feature = "plot")]
pub mod plot;

/// Hooks for the fuzz targets and the integration tests. Not API.
#[doc(hidden)]
pub mod fuzzing;

// The headline items.
pub use classes::{ClassSet, Preset};
pub use dataset::{PairOptions, Pairing, pair_directories};
pub use error::{Error, Result};
pub use evaluate::{EvalOptions, Evaluator, ImageRecord};
pub use io::{Mask, MaskReader, read_mask};
pub use labels::LabelMapping;
pub use metrics::{
    ClassCounts, Confusion, ConfusionMatrix, FbetaParams, class_counts, distance_transform,
    weighted_fbeta_class,
};
pub use occupancy::{BoxStats, occupancy};
pub use rescale::{Factor, rescale_mask};
pub use run::{FolderRun, RunConfig, RunRequest, RunResult};
pub use session::{Session, SessionOptions};
pub use state::{SavedState, merge_states};
pub use stats::{BootstrapOptions, bootstrap};
pub use summary::{Accumulator, Metric, MetricSet, Summary, SummaryDocument, parse_summary_json};
pub use worst::WorstImages;

/// The examples of `docs/library.md`, compiled and run as doctests.
#[cfg(doctest)]
#[doc = include_str!("../docs/library.md")]
pub struct LibraryGuide;
