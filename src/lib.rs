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
//! The exact definitions of every number are in `docs/metrics.md`.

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
pub use summary::{Accumulator, ClassSummary, MeanSummary, Summary};
