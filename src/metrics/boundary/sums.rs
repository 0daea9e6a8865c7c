//! Exact, mergeable sums of the per-class Boundary IoU counts.

use serde::{Deserialize, Serialize};

use super::band::BoundaryWidth;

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
    /// use affmetrics::BoundaryCounts;
    /// let k = BoundaryCounts { intersection: 3, union: 4 };
    /// assert_eq!(k.boundary_iou(), Some(0.75));
    /// assert_eq!(BoundaryCounts::default().boundary_iou(), None);
    /// ```
    pub fn boundary_iou(&self) -> Option<f64> {
        (self.union > 0).then(|| self.intersection as f64 / self.union as f64)
    }
}

/// Per-class Boundary IoU counts summed over images, with the band width
/// they were counted with. Sums are integers: adding images in any order
/// and merging in any grouping gives identical results.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct BoundarySums {
    /// The band width of every image counted.
    pub width: BoundaryWidth,
    /// One entry per class.
    pub counts: Vec<BoundaryCounts>,
}

impl BoundarySums {
    /// Empty sums of `classes` classes.
    pub fn new(classes: usize, width: BoundaryWidth) -> Self {
        Self {
            width,
            counts: vec![BoundaryCounts::default(); classes],
        }
    }

    /// Adds one image's per-class counts.
    ///
    /// # Panics
    /// If `counts` does not hold one entry per class.
    pub fn add_image(&mut self, counts: &[BoundaryCounts]) {
        assert_eq!(counts.len(), self.counts.len(), "one entry per class");
        for (a, b) in self.counts.iter_mut().zip(counts) {
            a.intersection += b.intersection;
            a.union += b.union;
        }
    }

    /// Adds another sum of the same classes and width; `None` (and `self`
    /// unchanged) if the classes or widths differ or a count overflows.
    pub fn checked_merge(&self, other: &BoundarySums) -> Option<BoundarySums> {
        if self.width != other.width || self.counts.len() != other.counts.len() {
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
        Some(BoundarySums {
            width: self.width,
            counts,
        })
    }

    /// Checks sums read from a file: one entry per class and `I ≤ U`.
    pub fn check(&self, classes: usize) -> Result<(), String> {
        if self.counts.len() != classes {
            return Err(format!(
                "its boundary counts are for {} classes, not {classes}",
                self.counts.len()
            ));
        }
        if let Some(c) = self.counts.iter().position(|k| k.intersection > k.union) {
            return Err(format!(
                "class {c}: boundary intersection above the boundary union"
            ));
        }
        match self.width {
            BoundaryWidth::Ratio(r) if !(r.is_finite() && r > 0.0) => {
                Err(format!("boundary ratio {r} is not a positive number"))
            }
            BoundaryWidth::Pixels(0) => Err("boundary width of 0 pixels".into()),
            _ => Ok(()),
        }
    }
}
