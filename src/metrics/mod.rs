//! Per-image measures: confusion counts and the scores derived from them,
//! the exact distance transform, the Gaussian filter, and weighted F-beta.

pub mod confusion;
pub mod exact_sum;

pub use confusion::{ClassCounts, Confusion, LabelError, class_counts};
pub use exact_sum::ExactSum;
pub mod fbeta;

pub use fbeta::FbetaResult;
