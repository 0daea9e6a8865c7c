//! The image-averaged Jaccard index, precision, recall and Dice of each
//! class (`--average images`, docs/metrics.md §1.3): the mean of the
//! per-image values over the images where the value is defined, kept as
//! exact sums so that any order and any grouping of merges agree bit for bit.

use serde::{Deserialize, Serialize};

use super::errors::{MeasureError, one_per_class};
use super::{ClassCounts, FbetaMeans};

/// Per-class exact sums and counts of per-image J, P, R and Dice.
///
/// ```
/// use affmetrics::{ClassCounts, metrics::ImageMeans};
/// let mut m = ImageMeans::new(1);
/// m.add_image(&[ClassCounts { tp: 1, fp: 1, fn_: 0, tn: 2 }]).unwrap(); // J = 1/2
/// m.add_image(&[ClassCounts { tp: 3, fp: 0, fn_: 0, tn: 1 }]).unwrap(); // J = 1
/// m.add_image(&[ClassCounts { tp: 0, fp: 0, fn_: 0, tn: 4 }]).unwrap(); // J undefined
/// assert_eq!(m.jaccard(0), Some(0.75));
/// ```
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ImageMeans {
    jaccard: FbetaMeans,
    precision: FbetaMeans,
    recall: FbetaMeans,
    dice: FbetaMeans,
}

impl ImageMeans {
    /// Nothing counted yet, for `classes` classes.
    pub fn new(classes: usize) -> Self {
        Self {
            jaccard: FbetaMeans::new(classes),
            precision: FbetaMeans::new(classes),
            recall: FbetaMeans::new(classes),
            dice: FbetaMeans::new(classes),
        }
    }

    fn parts(&self) -> [&FbetaMeans; 4] {
        [&self.jaccard, &self.precision, &self.recall, &self.dice]
    }

    /// Widens to `classes` classes (nothing changes if it has as many): the
    /// new classes were in no image counted so far, so every per-image
    /// value of theirs was undefined.
    pub fn widen(&mut self, classes: usize) {
        for part in [
            &mut self.jaccard,
            &mut self.precision,
            &mut self.recall,
            &mut self.dice,
        ] {
            part.widen(classes);
        }
    }

    /// Counts one image's per-class counts in; a slice without one entry
    /// per class is an error and counts nothing.
    pub fn add_image(&mut self, counts: &[ClassCounts]) -> Result<(), MeasureError> {
        one_per_class("the image's counts", counts.len(), self.jaccard.classes())?;
        let of = |f: fn(&ClassCounts) -> Option<f64>| counts.iter().map(f).collect::<Vec<_>>();
        // Ratios of counts are finite and in [0, 1], so once the length is
        // right no part can refuse (short of 2⁶⁴ images).
        self.jaccard.add_image(&of(ClassCounts::jaccard))?;
        self.precision.add_image(&of(ClassCounts::precision))?;
        self.recall.add_image(&of(ClassCounts::recall))?;
        self.dice.add_image(&of(ClassCounts::dice))
    }

    /// Adds the images counted by `other`; the errors of
    /// [`FbetaMeans::merge`], and nothing merged then.
    pub fn merge(&mut self, other: &ImageMeans) -> Result<(), MeasureError> {
        self.checked_merge(other).ok_or_else(|| {
            MeasureError::Invalid(format!(
                "cannot merge image means of {} classes into {} classes (or a count overflows)",
                other.jaccard.classes(),
                self.jaccard.classes()
            ))
        })
    }

    /// Like [`ImageMeans::merge`], but `None` (and `self` unchanged) when a
    /// count would overflow or the class counts differ.
    pub fn checked_merge(&mut self, other: &ImageMeans) -> Option<()> {
        let mut out = self.clone();
        out.jaccard.checked_merge(&other.jaccard)?;
        out.precision.checked_merge(&other.precision)?;
        out.recall.checked_merge(&other.recall)?;
        out.dice.checked_merge(&other.dice)?;
        *self = out;
        Some(())
    }

    /// Checks sums read from a file (see [`FbetaMeans`]).
    pub(crate) fn check(&self, classes: usize, images: u64) -> Result<(), String> {
        for part in self.parts() {
            part.check(classes, images)?;
        }
        Ok(())
    }

    /// Mean per-image Jaccard index of class `c` over the images where it
    /// is defined (the class annotated or predicted).
    pub fn jaccard(&self, c: usize) -> Option<f64> {
        self.jaccard.mean(c)
    }

    /// Mean per-image precision of class `c` (images that predict it).
    pub fn precision(&self, c: usize) -> Option<f64> {
        self.precision.mean(c)
    }

    /// Mean per-image recall of class `c` (images that annotate it).
    pub fn recall(&self, c: usize) -> Option<f64> {
        self.recall.mean(c)
    }

    /// Mean per-image Dice of class `c` (images that annotate or predict it).
    pub fn dice(&self, c: usize) -> Option<f64> {
        self.dice.mean(c)
    }
}
