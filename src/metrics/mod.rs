//! Per-image measures: confusion counts and the scores derived from them,
//! the exact distance transform, the Gaussian filter, and weighted F-beta.

pub mod confusion;
pub mod edt;
pub mod exact_sum;
pub mod filter;

pub use confusion::{ClassCounts, Confusion, LabelError, class_counts};
pub use edt::{DistanceMaps, DistanceTransform, distance_transform};
pub use exact_sum::ExactSum;
pub mod fbeta;

pub use fbeta::{
    FbetaParams, FbetaResult, FbetaScratch, weighted_fbeta, weighted_fbeta_all,
    weighted_fbeta_class,
};
pub use filter::{
    GaussianFilter, convolve_same, convolve_same_separable, gaussian_factor, gaussian_kernel,
};
