//! The dataset-level weighted F-beta of each class: the mean of its
//! per-image values over the images whose annotation holds the class
//! (docs/metrics.md §2), kept as exact sums so that any order of images and
//! any grouping of merges gives the same mean bit for bit.

use serde::{Deserialize, Serialize};

use super::ExactSum;
use super::errors::MeasureError;
use super::errors::one_per_class;
use super::exact_sum::check_value;

/// Per-class exact sums and counts of per-image F-beta values; the F-beta
/// counterpart of [`Confusion`](super::Confusion).
///
/// ```
/// use affmetrics::metrics::FbetaMeans;
/// let mut m = FbetaMeans::new(3);
/// m.add_image(&[Some(1.0), Some(0.5), None]).unwrap(); // class 2 not annotated
/// m.add_image(&[Some(0.5), None, None]).unwrap();
/// assert!(m.add_image(&[Some(f64::NAN), None, None]).is_err()); // nothing counted
/// assert!(m.add_image(&[None]).is_err()); // one value per class
/// assert_eq!(m.mean(0), Some(0.75));
/// assert_eq!((m.mean(1), m.images(1)), (Some(0.5), 1));
/// assert_eq!(m.mean(2), None); // never annotated: undefined, not 0
/// ```
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct FbetaMeans {
    // Field names are those of the state files (docs/cluster.md).
    fwb_sum: Vec<ExactSum>,
    fwb_images: Vec<u64>,
}

impl FbetaMeans {
    /// Nothing counted yet, for `classes` classes.
    pub fn new(classes: usize) -> Self {
        Self {
            fwb_sum: vec![ExactSum::default(); classes],
            fwb_images: vec![0; classes],
        }
    }

    /// The number of classes.
    pub fn classes(&self) -> usize {
        self.fwb_sum.len()
    }

    /// Widens to `classes` classes (nothing changes if it has as many): the
    /// new classes were held by no image counted so far.
    pub fn widen(&mut self, classes: usize) {
        if classes > self.fwb_sum.len() {
            self.fwb_sum.resize(classes, ExactSum::default());
            self.fwb_images.resize(classes, 0);
        }
    }

    /// Counts one image's per-class values (`None` where its annotation does
    /// not hold the class). A slice without one entry per class, or a
    /// value that is negative, NaN or infinite, is an error and counts
    /// nothing.
    pub fn add_image(&mut self, values: &[Option<f64>]) -> Result<(), MeasureError> {
        one_per_class("the image's values", values.len(), self.classes())?;
        for (&v, &n) in values.iter().zip(&self.fwb_images) {
            if let Some(v) = v {
                check_value(v)?;
                if n == u64::MAX {
                    return Err(MeasureError::invalid("an image count would overflow"));
                }
            }
        }
        for (c, v) in values.iter().enumerate() {
            if let Some(v) = v {
                self.fwb_sum[c].add(*v)?;
                self.fwb_images[c] += 1;
            }
        }
        Ok(())
    }

    /// Adds the images counted by `other`. Another class count (which
    /// would merge only the classes both have), or a count that would
    /// overflow, is an error and merges nothing.
    pub fn merge(&mut self, other: &FbetaMeans) -> Result<(), MeasureError> {
        self.checked_merge(other).ok_or_else(|| {
            MeasureError::Invalid(format!(
                "cannot merge F-beta means of {} classes into {} classes (or a count overflows)",
                other.classes(),
                self.classes()
            ))
        })
    }

    /// Like [`FbetaMeans::merge`], but `None` (and `self` unchanged) when a
    /// count would overflow or the class counts differ.
    pub fn checked_merge(&mut self, other: &FbetaMeans) -> Option<()> {
        if other.classes() != self.classes() || other.fwb_images.len() != self.classes() {
            return None;
        }
        let mut out = self.clone();
        for (a, b) in out.fwb_sum.iter_mut().zip(&other.fwb_sum) {
            a.checked_merge(b)?;
        }
        for (a, b) in out.fwb_images.iter_mut().zip(&other.fwb_images) {
            *a = a.checked_add(*b)?;
        }
        *self = out;
        Some(())
    }

    /// The mean F-beta of class `c`; `None` if no image's annotation held it.
    pub fn mean(&self, c: usize) -> Option<f64> {
        let n = self.fwb_images[c];
        (n > 0).then(|| self.fwb_sum[c].value() / n as f64)
    }

    /// The number of images whose annotation holds class `c`.
    pub fn images(&self, c: usize) -> u64 {
        self.fwb_images[c]
    }

    /// Checks sums read from a file against `classes` classes and `images`
    /// images: one entry per class, no class in more images than there are,
    /// and each sum a well-formed sum of that many values in `[0, 1]`.
    pub(crate) fn check(&self, classes: usize, images: u64) -> Result<(), String> {
        if self.fwb_sum.len() != classes || self.fwb_images.len() != classes {
            return Err(format!(
                "its F-beta sums are for {} classes, its class list has {classes}",
                self.fwb_sum.len()
            ));
        }
        for c in 0..classes {
            let n = self.fwb_images[c];
            if n > images {
                return Err(format!(
                    "class {c} has F-beta values for {n} images, more than the {images} images counted"
                ));
            }
            if !self.fwb_sum[c].is_well_formed() || self.fwb_sum[c].value() > n as f64 {
                return Err(format!(
                    "class {c}: the F-beta sum is not a sum of {n} values in [0, 1]"
                ));
            }
        }
        Ok(())
    }
}
