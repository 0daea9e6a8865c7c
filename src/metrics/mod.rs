//! Per-image measures: confusion counts and the scores derived from them,
//! the exact distance transform, the Gaussian filter, and weighted F-beta.

mod boundary;
mod confusion;
mod counts;
mod edt;
mod errors;
mod exact_sum;
mod fbeta_means;
mod filter;
mod histogram;
mod image_means;
mod label;
mod matrix;

pub use boundary::{
    BfTolerance, BoundaryCounts, BoundaryMeasures, BoundaryParams, BoundarySums, BoundaryWidth,
    SurfaceDistances, boundary_f, boundary_width, edge_distance, mask_boundary, surface_distances,
};
pub(crate) use boundary::{BoundaryBuffers, measure_boundary};
pub use confusion::Confusion;
pub use counts::ClassCounts;
pub(crate) use edt::BoxColumns;
pub use edt::{DistanceMaps, DistanceTransform, distance_transform};
pub use errors::{LabelError, MAX_CLASSES, MeasureError};
pub(crate) use errors::{one_per_class, same_size};
pub use exact_sum::ExactSum;
pub use fbeta_means::FbetaMeans;
pub(crate) use histogram::Histogram;
pub use histogram::{class_counts, confusion_matrix};
pub use image_means::ImageMeans;
pub(crate) use label::{Label, Slots};
pub use matrix::{ConfusionMatrix, Normalize};
mod fbeta;

pub use fbeta::fbeta_cost_inputs;
pub use fbeta::{
    FbetaParams, FbetaPath, FbetaResult, FbetaScratch, weighted_fbeta, weighted_fbeta_all,
    weighted_fbeta_class,
};
pub use filter::{GaussianFilter, gaussian_kernel};
// The filter's building blocks, public for the tests and benchmarks that
// hold them to their references; not API.
#[doc(hidden)]
pub use filter::{convolve_same, convolve_same_separable, gaussian_factor};
