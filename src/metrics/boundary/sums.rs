//! Exact, mergeable sums of the per-class boundary measures: integer
//! Boundary IoU counts and exact sums of the per-image surface distances.

use serde::{Deserialize, Serialize};

use super::BoundaryParams;
use super::surface::SurfaceDistances;
use crate::metrics::{ExactSum, MeasureError};

/// One class's Boundary IoU counts over one image or a set:
/// `I = |B(G) ∩ B(P)|` and `U = |B(G) ∪ B(P)|`, ignore pixels left out.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize)]
pub struct BoundaryCounts {
    /// Pixels in both boundary bands.
    pub intersection: u64,
    /// Pixels in either boundary band.
    pub union: u64,
}

impl BoundaryCounts {
    /// Boundary IoU `I / U`; `None` when `U = 0` (neither mask has a
    /// boundary pixel outside the ignore pixels).
    ///
    /// ```
    /// use affmetrics::metrics::BoundaryCounts;
    /// let k = BoundaryCounts { intersection: 3, union: 4 };
    /// assert_eq!(k.boundary_iou(), Some(0.75));
    /// assert_eq!(BoundaryCounts::default().boundary_iou(), None);
    /// ```
    pub fn boundary_iou(&self) -> Option<f64> {
        (self.union > 0).then(|| self.intersection as f64 / self.union as f64)
    }
}

/// The boundary measures of one image pair, per class.
#[derive(Debug, Clone, PartialEq)]
pub struct BoundaryMeasures {
    /// Boundary IoU counts, one entry per class.
    pub counts: Vec<BoundaryCounts>,
    /// HD95 and ASSD, one entry per class: `None` unless both masks hold
    /// the class.
    pub distances: Vec<Option<SurfaceDistances>>,
    /// Boundary F, one entry per class: `None` when neither mask holds it.
    pub bf: Vec<Option<f64>>,
}

/// Per-class boundary measures summed over images, with the settings they
/// were computed with: integer Boundary IoU counts, and exact sums of the
/// per-image HD95 and ASSD with the number of images that have them.
/// Adding images in any order and merging in any grouping gives identical
/// results.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct BoundarySums {
    /// The settings of every image counted.
    #[serde(flatten)]
    pub params: BoundaryParams,
    /// Boundary IoU counts, one entry per class.
    pub counts: Vec<BoundaryCounts>,
    /// Sums of the per-image HD95, one per class.
    pub hd95_sum: Vec<ExactSum>,
    /// Sums of the per-image ASSD, one per class.
    pub assd_sum: Vec<ExactSum>,
    /// Images whose masks both hold the class, one per class.
    pub distance_images: Vec<u64>,
    /// Sums of the per-image boundary F, one per class.
    pub bf_sum: Vec<ExactSum>,
    /// Images where either mask holds the class, one per class.
    pub bf_images: Vec<u64>,
}

impl BoundarySums {
    /// Empty sums of `classes` classes.
    pub fn new(classes: usize, params: BoundaryParams) -> Self {
        Self {
            params,
            counts: vec![BoundaryCounts::default(); classes],
            hd95_sum: vec![ExactSum::default(); classes],
            assd_sum: vec![ExactSum::default(); classes],
            distance_images: vec![0; classes],
            bf_sum: vec![ExactSum::default(); classes],
            bf_images: vec![0; classes],
        }
    }

    /// Whether [`BoundarySums::add_image`] would take `m`, without adding
    /// it: the same checks, so that a caller adding several parts of one
    /// image can refuse the image before any part is counted.
    ///
    /// # Errors
    /// Measures without one entry per class, a union smaller than its
    /// intersection, a negative or non-finite distance or F, or a sum that
    /// would overflow.
    pub fn check_image(&self, m: &BoundaryMeasures) -> Result<(), MeasureError> {
        let n = self.counts.len();
        if m.counts.len() != n || m.distances.len() != n || m.bf.len() != n {
            return Err(MeasureError::Invalid(format!(
                "boundary measures of {}, {} and {} classes for an accumulator of {n}",
                m.counts.len(),
                m.distances.len(),
                m.bf.len()
            )));
        }
        let ok = |v: f64| v.is_finite() && v >= 0.0;
        let values_ok = m
            .distances
            .iter()
            .flatten()
            .all(|d| ok(d.hd95) && ok(d.assd))
            && m.bf.iter().flatten().all(|&f| ok(f));
        if !values_ok {
            return Err(MeasureError::Invalid(
                "a boundary distance or F that is negative or not finite".into(),
            ));
        }
        for (a, b) in self.counts.iter().zip(&m.counts) {
            if b.union < b.intersection {
                return Err(MeasureError::Invalid(format!(
                    "a boundary union of {} below its intersection {}",
                    b.union, b.intersection
                )));
            }
            a.intersection
                .checked_add(b.intersection)
                .ok_or_else(overflow)?;
            a.union.checked_add(b.union).ok_or_else(overflow)?;
        }
        Ok(())
    }

    /// Adds one image's per-class measures.
    ///
    /// # Errors
    /// What [`BoundarySums::check_image`] refuses: nothing is added then.
    pub fn add_image(&mut self, m: &BoundaryMeasures) -> Result<(), MeasureError> {
        self.check_image(m)?;
        for (a, b) in self.counts.iter_mut().zip(&m.counts) {
            // Checked above: neither sum overflows.
            a.intersection += b.intersection;
            a.union += b.union;
        }
        for (c, d) in m.distances.iter().enumerate() {
            if let Some(d) = d {
                self.hd95_sum[c].add_value(d.hd95);
                self.assd_sum[c].add_value(d.assd);
                self.distance_images[c] += 1;
            }
        }
        for (c, f) in m.bf.iter().enumerate() {
            if let Some(f) = f {
                self.bf_sum[c].add_value(*f);
                self.bf_images[c] += 1;
            }
        }
        Ok(())
    }

    /// The mean boundary F of class `c` over the images where either mask
    /// holds it.
    pub fn mean_bf(&self, c: usize) -> Option<f64> {
        let n = self.bf_images[c];
        (n > 0).then(|| self.bf_sum[c].value() / n as f64)
    }

    /// The mean HD95 and ASSD of class `c` over the images that have them.
    pub fn mean_distances(&self, c: usize) -> Option<SurfaceDistances> {
        let n = self.distance_images[c];
        (n > 0).then(|| SurfaceDistances {
            hd95: self.hd95_sum[c].value() / n as f64,
            assd: self.assd_sum[c].value() / n as f64,
        })
    }

    /// Adds another sum of the same classes and settings; `None` if the
    /// classes or settings differ or a count overflows.
    pub fn checked_merge(&self, other: &BoundarySums) -> Option<BoundarySums> {
        if self.params != other.params || self.counts.len() != other.counts.len() {
            return None;
        }
        let counts = self
            .counts
            .iter()
            .zip(&other.counts)
            .map(|(a, b)| {
                Some(BoundaryCounts {
                    intersection: a.intersection.checked_add(b.intersection)?,
                    union: a.union.checked_add(b.union)?,
                })
            })
            .collect::<Option<Vec<_>>>()?;
        let mut out = self.clone();
        out.counts = counts;
        for (a, b) in out.hd95_sum.iter_mut().zip(&other.hd95_sum) {
            a.checked_merge(b)?;
        }
        for (a, b) in out.assd_sum.iter_mut().zip(&other.assd_sum) {
            a.checked_merge(b)?;
        }
        for (a, b) in out.distance_images.iter_mut().zip(&other.distance_images) {
            *a = a.checked_add(*b)?;
        }
        for (a, b) in out.bf_sum.iter_mut().zip(&other.bf_sum) {
            a.checked_merge(b)?;
        }
        for (a, b) in out.bf_images.iter_mut().zip(&other.bf_images) {
            *a = a.checked_add(*b)?;
        }
        Some(out)
    }

    /// Checks sums read from a file of `images` images: one entry per
    /// class, `I ≤ U`, no more distance images than images, well-formed
    /// distance sums, valid settings.
    pub fn check(&self, classes: usize, images: u64) -> Result<(), String> {
        let lens = [
            self.counts.len(),
            self.hd95_sum.len(),
            self.assd_sum.len(),
            self.distance_images.len(),
            self.bf_sum.len(),
            self.bf_images.len(),
        ];
        if lens.iter().any(|&n| n != classes) {
            return Err(format!(
                "its boundary sums are for {} classes, not {classes}",
                self.counts.len()
            ));
        }
        if let Some(c) = self.counts.iter().position(|k| k.intersection > k.union) {
            return Err(format!(
                "class {c}: boundary intersection above the boundary union"
            ));
        }
        for c in 0..classes {
            if self.distance_images[c] > images {
                return Err(format!(
                    "class {c} has surface distances of more images than the {images} counted"
                ));
            }
            if !self.hd95_sum[c].is_well_formed() || !self.assd_sum[c].is_well_formed() {
                return Err(format!("class {c}: a surface-distance sum is corrupt"));
            }
            let n = self.bf_images[c];
            if n > images || !self.bf_sum[c].is_well_formed() || self.bf_sum[c].value() > n as f64 {
                return Err(format!(
                    "class {c}: the boundary F sum is not a sum of {n} values in [0, 1] of at most {images} images"
                ));
            }
        }
        self.params.check()
    }
}

fn overflow() -> MeasureError {
    MeasureError::Invalid("the boundary counts would overflow 64 bits".into())
}
