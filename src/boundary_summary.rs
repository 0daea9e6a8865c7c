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
    /// Bootstrap confidence intervals, when asked for (`--bootstrap`).
    #[serde(default, flatten)]
    pub intervals: BoundaryIntervals,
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
            intervals: BoundaryIntervals::default(),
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
    /// Bootstrap confidence intervals, when asked for (`--bootstrap`).
    #[serde(default, flatten)]
    pub intervals: BoundaryIntervals,
}

/// Bootstrap percentile intervals `[lo, hi]` of the boundary measures of a
/// class or of the mean (see [`crate::stats::bootstrap`]); `None` where not
/// computed or undefined. In JSON each defined interval is a field
/// `<measure>_ci` of the class or mean entry (`"boundary_iou_ci": [0.41,
/// 0.47]`), as the other measures' are; undefined ones are left out.
///
/// ```
/// use affmetrics::summary::BoundaryIntervals;
/// let iv = BoundaryIntervals { hd95_ci: Some([1.5, 4.0]), ..Default::default() };
/// assert_eq!(serde_json::to_string(&iv).unwrap(), r#"{"hd95_ci":[1.5,4.0]}"#);
/// ```
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize)]
pub struct BoundaryIntervals {
    /// The interval of Boundary IoU.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub boundary_iou_ci: Option<[f64; 2]>,
    /// The interval of the mean boundary F.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub bf_ci: Option<[f64; 2]>,
    /// The interval of the mean HD95.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub hd95_ci: Option<[f64; 2]>,
    /// The interval of the mean ASSD.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub assd_ci: Option<[f64; 2]>,
}

/// A field that must be present but may be `null` (so a summary without
/// boundary measures does not read as one whose values are undefined).
fn nullable<'de, D: Deserializer<'de>>(d: D) -> Result<Option<f64>, D::Error> {
    Option::<f64>::deserialize(d)
}
