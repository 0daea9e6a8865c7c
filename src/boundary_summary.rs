//! The dataset-level boundary measures of a class and of the mean, as the
//! JSON summary holds them (fields of the class and mean entries, present
//! only when the run computed them).

use serde::{Deserialize, Deserializer, Serialize};

use crate::metrics::BoundarySums;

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
    /// The mean HD95 over the images whose masks both hold the class
    /// (docs/metrics.md §8), `null` when there are none.
    #[serde(deserialize_with = "nullable")]
    pub hd95: Option<f64>,
    /// The mean ASSD over the same images.
    #[serde(deserialize_with = "nullable")]
    pub assd: Option<f64>,
    /// The number of those images.
    pub distance_images: u64,
    /// The mean boundary F over the images where either mask holds the
    /// class (docs/metrics.md §9), `null` when there are none.
    #[serde(deserialize_with = "nullable")]
    pub bf: Option<f64>,
    /// The number of those images.
    pub bf_images: u64,
}

impl ClassBoundary {
    /// Class `c`'s values from the summed measures.
    pub fn of_class(sums: &BoundarySums, c: usize) -> Self {
        let k = sums.counts[c];
        let d = sums.mean_distances(c);
        Self {
            boundary_iou: k.boundary_iou(),
            boundary_intersection: k.intersection,
            boundary_union: k.union,
            hd95: d.map(|d| d.hd95),
            assd: d.map(|d| d.assd),
            distance_images: sums.distance_images[c],
            bf: sums.mean_bf(c),
            bf_images: sums.bf_images[c],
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
    /// The mean HD95 over the classes of the mean that have one.
    #[serde(deserialize_with = "nullable")]
    pub hd95: Option<f64>,
    /// The mean ASSD over the classes of the mean that have one.
    #[serde(deserialize_with = "nullable")]
    pub assd: Option<f64>,
    /// The mean boundary F over the classes of the mean that have one.
    #[serde(deserialize_with = "nullable")]
    pub bf: Option<f64>,
}

/// A field that must be present but may be `null` (so a summary without
/// boundary measures does not read as one whose values are undefined).
fn nullable<'de, D: Deserializer<'de>>(d: D) -> Result<Option<f64>, D::Error> {
    Option::<f64>::deserialize(d)
}
