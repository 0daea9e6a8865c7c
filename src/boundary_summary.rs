//! The dataset-level boundary measures of a class and of the mean, as the
//! JSON summary holds them (fields of the class and mean entries, present
//! only when the run computed them).

use serde::{Deserialize, Deserializer, Serialize};

use crate::metrics::BoundaryCounts;

/// Boundary IoU of one class over the set: `ΣI / ΣU` of the per-image band
/// counts (docs/metrics.md §7), `None` when `ΣU = 0`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct ClassBoundary {
    /// `ΣI_c / ΣU_c`, `null` when `ΣU_c = 0`.
    #[serde(deserialize_with = "nullable")]
    pub boundary_iou: Option<f64>,
    /// `ΣI_c`: pixels in both boundary bands.
    pub boundary_intersection: u64,
    /// `ΣU_c`: pixels in either boundary band.
    pub boundary_union: u64,
}

impl ClassBoundary {
    /// The class's values from its summed counts.
    pub fn from_counts(k: BoundaryCounts) -> Self {
        Self {
            boundary_iou: k.boundary_iou(),
            boundary_intersection: k.intersection,
            boundary_union: k.union,
        }
    }
}

/// The mean boundary measures over the classes of the mean, of the defined
/// values only.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct MeanBoundary {
    /// The mean Boundary IoU, `null` when no class of the mean has one.
    #[serde(deserialize_with = "nullable")]
    pub boundary_iou: Option<f64>,
}

/// A field that must be present but may be `null` (so a summary without
/// boundary measures does not read as one whose values are undefined).
fn nullable<'de, D: Deserializer<'de>>(d: D) -> Result<Option<f64>, D::Error> {
    Option::<f64>::deserialize(d)
}
