//! The per-image record the dataset-level numbers, the statistics and the
//! worst lists are made from: what a run keeps of each image (counts, F-beta
//! and boundary values, never masks), and what the readers give back.

use crate::metrics::{BoundaryMeasures, ClassCounts};

/// The per-image values the dataset-level numbers are made from.
#[derive(Debug, Clone, PartialEq)]
pub struct ImageScores {
    /// The image key (relative path without extension; the file name with its
    /// extension in legacy files).
    pub key: String,
    /// Per-class confusion counts, when the Jaccard family was computed.
    pub counts: Option<Vec<ClassCounts>>,
    /// Per-class weighted F-beta (`None` where the class is absent from the
    /// image's annotation), when F-beta was computed.
    pub fwb: Option<Vec<Option<f64>>>,
    /// Per-class boundary measures (Boundary IoU counts, surface distances,
    /// boundary F), when the run computed them (`--metrics …,boundary`):
    /// the bootstrap then resamples them too.
    pub boundary: Option<BoundaryMeasures>,
}
