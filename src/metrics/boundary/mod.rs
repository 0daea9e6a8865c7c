//! Boundary measures of label masks: the boundary bands of Boundary IoU
//! (docs/metrics.md §7) and their per-class counts.

mod band;
mod sums;

pub(crate) use band::{BoundaryScratch, boundary_counts};
pub use band::{BoundaryWidth, boundary_width, edge_distance, mask_boundary};
pub use sums::{BoundaryCounts, BoundarySums};
