//! # affmetrics
//!
//! Exact, fast evaluation of semantic and affordance segmentation masks.
//!
//! Data flows one way, one module per stage:
//!
//! ```text
//! io (read masks) ─► dataset (pair files) ─► metrics (per image, in parallel)
//!     ─► summary (accumulate, exact) ─► report (table, CSV, JSON, …)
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
//! | stage | items |
//! |---|---|
//! | read masks | [`io::read_mask`], [`io::MaskReader`] (reused buffers, pixel limit) |
//! | pair files | [`pair_directories`], [`PairOptions`], [`dataset::Shard`] |
//! | classes | [`ClassSet`], [`Preset`] |
//! | per-image measures | [`metrics::class_counts`], [`metrics::weighted_fbeta_class`], [`metrics::weighted_fbeta_all`], [`metrics::weighted_fbeta`] (reference), [`metrics::distance_transform`] |
//! | accumulate | [`Confusion`], [`Accumulator`], [`ExactSum`] |
//! | evaluate folders | [`Evaluator`], [`EvalOptions`], [`ImageRecord`] |
//! | summarise | [`Summary`], [`ClassSummary`], [`summary::Metric`] |
//! | report | [`report::render`], [`report::LongCsvWriter`], [`report::LegacyCsvWriter`] |
//! | read back | [`records::read_per_image_csv`], [`summary::parse_summary_json`], [`state::SavedState`], [`state::merge_states`] |
//! | scale studies | [`rescale::rescale_mask`], [`rescale::Factor`], [`occupancy::occupancy`], [`occupancy::BoxStats`] |
//! | statistics | [`stats::bootstrap`], [`stats::compare_paired`], [`stats::occupancy_bins`] |
//! | figures (feature `plot`) | `plot::occupancy_boxes`, `plot::sweep_curves`, `plot::class_bars` |
//!
//! `docs/library.md` has an example per stage. The exact definitions of
//! every number are in `docs/metrics.md`.

#![warn(missing_docs)]

pub mod classes;
pub mod compare;
pub mod dataset;
pub mod error;
pub mod evaluate;
#[doc(hidden)]
pub mod fuzzing;
pub mod io;
pub mod metrics;
pub mod occupancy;
#[cfg(feature = "plot")]
pub mod plot;
pub mod records;
pub mod report;
pub mod rescale;
pub mod state;
pub mod stats;
pub mod summary;
pub mod sweep;

pub use classes::{ClassSet, Preset};
pub use dataset::{Pair, PairOptions, Pairing, pair_directories};
pub use error::{Error, Result};
pub use evaluate::{EvalOptions, EvalScratch, Evaluator, ImageRecord};
pub use metrics::{ClassCounts, Confusion, ExactSum};
pub use summary::{Accumulator, ClassSummary, MeanSummary, Metric, Summary};

/// The examples of `docs/library.md`, compiled and run as doctests.
#[cfg(doctest)]
#[doc = include_str!("../docs/library.md")]
pub struct LibraryGuide;
