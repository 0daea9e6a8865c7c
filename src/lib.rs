//! # affmetrics
//!
//! Exact, fast evaluation of semantic and affordance segmentation masks.
//!
//! Data flows one way, one (private) module per stage:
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
//! Everything is exported at the crate root; the modules behind it are
//! private, so each item has exactly one path.
//!
//! | stage | items |
//! |---|---|
//! | read masks | [`read_mask`], [`MaskReader`] (reused buffers, pixel limit), [`Mask`], [`parse_npy`], [`encode_mask`], [`read_image`] |
//! | pair files | [`pair_directories`], [`PairOptions`], [`Pairing`], [`Pair`], [`Shard`], [`list_masks`], [`key_of`] |
//! | classes | [`ClassSet`], [`Preset`] |
//! | per-image measures | [`class_counts`], [`weighted_fbeta_class`], [`weighted_fbeta_all`], [`weighted_fbeta`] (reference), [`FbetaParams`], [`distance_transform`], [`GaussianFilter`] |
//! | accumulate | [`Confusion`], [`FbetaMeans`], [`Accumulator`], [`ExactSum`], [`MetricSet`] |
//! | evaluate folders | [`Evaluator`], [`EvalOptions`], [`EvalScratch`], [`ImageRecord`] |
//! | summarise | [`Summary`], [`ClassSummary`], [`MeanSummary`], [`Metric`], [`PerMetric`] |
//! | report | [`render`], [`summary_json`], [`LongCsvWriter`], [`LegacyCsvWriter`], [`write_atomic`], [`AtomicFile`] |
//! | read back | [`read_per_image_csv`], [`parse_summary_json`], [`SavedState`], [`merge_states`] |
//! | scale studies | [`rescale_mask`], [`rescale_image`], [`Factor`], [`occupancy`], [`ObjectSet`], [`BoxStats`] |
//! | soft maps (salient objects) | `sod::measure_soft`, `sod::SodAccumulator`, `sod::SodRun`, `sod::smeasure`, `sod::emeasure_at`, `sod::weighted_fmeasure` |
//! | worst images | [`WorstImages`], [`WorstList`], [`WorstImage`] |
//! | statistics | [`bootstrap`], [`compare_paired`], [`occupancy_bins`], [`quantile_sorted`]; over sequences [`bootstrap_by`], [`compare_paired_by`] with [`GroupBy`] |
//! | figures (feature `plot`) | `plot::occupancy_boxes`, `plot::sweep_curves`, `plot::class_bars` |
//! | error overlays (feature `plot`) | `overlay::render_overlay`, `overlay::overlay_pair` |
//! | HTML report (feature `plot`) | `html::report_html`, `html::ReportData` |
//!
//! `docs/library.md` has an example per stage. The exact definitions of
//! every number are in `docs/metrics.md`.

#![warn(missing_docs)]
// Without the command line some helpers exist only for it (renderers of
// the sweep and compare tables, batch rescaling); they are not API.
#![cfg_attr(not(feature = "cli"), allow(dead_code, unused_imports))]

mod boundary_summary;
mod classes;
mod compare;
mod dataset;
mod error;
mod evaluate;
mod io;
mod labels;
mod measure;
mod metrics;
mod occupancy;
mod per_image;
mod report;
mod rescale;
mod state;
mod stats;
mod summary;
mod sweep;
mod user_text;
mod worst;

pub mod sod;

#[cfg(feature = "plot")]
pub mod html;
#[cfg(feature = "plot")]
pub mod overlay;
#[cfg(feature = "plot")]
pub mod plot;

/// The command line, wired over this library (feature `cli`). Not API: its
/// items change without notice; run the `affmetrics` binary instead.
// Its doc comments are `--help` text (clap), not rustdoc.
#[cfg(feature = "cli")]
#[doc(hidden)]
#[allow(rustdoc::invalid_html_tags, rustdoc::broken_intra_doc_links)]
pub mod cli;

/// Hooks for the fuzz targets and the integration tests. Not API.
#[doc(hidden)]
pub mod fuzzing;

// Read and write masks.
pub use io::{
    AtomicFile, DEFAULT_MAX_PIXELS, ImageFormat, ImagePixels, Mask, MaskFormat, MaskReader,
    NpyFormat, PngMaskFormat, decode_image, encode_image, encode_mask, encode_npy, encode_png_mask,
    is_image_file, is_mask_file, parse_npy, parse_npy_with_format, read_image, read_mask,
    write_atomic,
};
// Pair files.
pub use dataset::{
    MAX_SHARDS, Pair, PairOptions, Pairing, Shard, fingerprint, fingerprint_predictions, key_of,
    list_masks, pair_directories,
};
// Classes.
pub use classes::{
    ADE20K, CHOC, CITYSCAPES, ClassSet, MAX_CLASS_NAMES_BYTES, MAX_CLASSES, Preset, UMD,
};
pub use labels::{
    LabelMap, LabelMapping, LabelRefusal, LabelTransform, MAX_LABEL_MAP_BYTES, RefusedLabel,
};
// Per-image measures.
pub use metrics::{
    BfTolerance, BoundaryCounts, BoundaryMeasures, BoundaryParams, BoundaryWidth, SurfaceDistances,
    boundary_f, boundary_width, edge_distance, mask_boundary, surface_distances,
};
pub use metrics::{
    ClassCounts, DistanceMaps, DistanceTransform, FbetaParams, FbetaResult, FbetaScratch,
    GaussianFilter, LabelError, MeasureError, class_counts, convolve_same, convolve_same_separable,
    distance_transform, gaussian_factor, gaussian_kernel, weighted_fbeta, weighted_fbeta_all,
    weighted_fbeta_class,
};
#[doc(hidden)]
pub use metrics::{FbetaPath, fbeta_cost_inputs};
// Accumulate.
pub use metrics::{
    BoundarySums, Confusion, ConfusionMatrix, ExactSum, FbetaMeans, ImageMeans, Normalize,
    confusion_matrix,
};
pub use summary::{Accumulator, MetricSet};
// Evaluate folders.
pub use evaluate::{EvalOptions, EvalScratch, Evaluator, ImageRecord, PairMeasures, measure_pair};
// Summarise.
pub use summary::{
    ClassBoundary, ClassSummary, Intervals, MeanBoundary, MeanSummary, Metric, PerMetric, Summary,
    SummaryDocument, UndefinedAs, parse_summary_json,
};
// Report.
pub use report::{
    Format, RunInfo, TableOptions, confusion_csv, confusion_json, render, summary_json,
};
// Per-image records, written and read back.
pub use per_image::{
    ImageScores, Layout, LegacyCsvWriter, LongCsvWriter, PerImageTable, parse_per_image_csv,
    read_per_image_csv,
};
// Shard states.
pub use state::{
    RunSources, STATE_FORMAT, STATE_VERSION, SavedState, ShardSet, StateMerger, merge_states,
};
// Scale studies.
pub use occupancy::{BoxStats, ObjectSet, Whiskers, object_pixels, occupancy};
pub use rescale::{
    Axis, Factor, ImageOptions, Interpolation, MaskOptions, NearestConvention, rescale_image,
    rescale_mask,
};
// Statistics.
pub use stats::{
    BinEdges, BinSummary, BootstrapOptions, BootstrapSummary, ClassDifferences, ClassEstimates,
    Correction, Difference, Estimate, Interval, MAX_RESAMPLES, OccupancyBins, PairedComparison,
    PairedOptions, adjust_p_values, bootstrap, compare_paired, correct_family, occupancy_bins,
    percentile_interval, quantile_sorted,
};
// Worst images.
pub use worst::{WorstImage, WorstImages, WorstList};
// Statistics over groups of images (sequences).
pub use stats::{
    FEW_GROUPS, GroupBy, Groups, MAX_PATTERN_LEN, Pattern, Resampling, ResamplingUnit,
    bootstrap_by, compare_paired_by,
};
// Errors.
pub use error::{Error, Result};

/// The examples of `docs/library.md`, compiled and run as doctests.
#[cfg(doctest)]
#[doc = include_str!("../docs/library.md")]
pub struct LibraryGuide;
