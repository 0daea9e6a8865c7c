//! Why a pair of masks (or a value handed to a metric) could not be
//! measured: the error type of the per-image functions and accumulators.

/// Ids outside the class range found in a mask, with their pixel counts.
///
/// ```
/// use ndarray::array;
/// let e = affmetrics::class_counts(array![[7u16]].view(), array![[0u16]].view(), 2, None)
///     .unwrap_err();
/// assert_eq!(e.to_string(), "the prediction holds label ids out of range: id 7 (1 px)");
/// ```
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("the {} holds label ids out of range: {}", if *.in_prediction { "prediction" } else { "annotation" }, counts(.offending))]
pub struct LabelError {
    /// True if the prediction holds them, false if the annotation does.
    pub in_prediction: bool,
    /// `(id, pixels)` ascending by id.
    pub offending: Vec<(u16, u64)>,
}

/// Why a per-image measure (or an accumulator) refused its input. Every
/// function of the crate that takes arrays, class counts or parameters
/// returns it instead of panicking.
///
/// ```
/// use ndarray::array;
/// use affmetrics::{Confusion, metrics::MeasureError};
/// let mut acc = Confusion::new(2);
/// let e = acc.add_masks(array![[0u16, 1]].view(), array![[0u16], [1]].view(), None).unwrap_err();
/// assert_eq!(e, MeasureError::SizeMismatch { pred: (1, 2), gt: (2, 1) });
/// assert_eq!(e.to_string(), "size mismatch: the prediction is 2x1 but the annotation is 1x2 (width x height)");
/// ```
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[non_exhaustive]
pub enum MeasureError {
    /// The prediction and the annotation differ in shape (`(rows, cols)`
    /// each).
    #[error(
        "size mismatch: the prediction is {}x{} but the annotation is {}x{} (width x height)",
        .pred.1, .pred.0, .gt.1, .gt.0
    )]
    SizeMismatch {
        /// The prediction's `(rows, cols)`.
        pred: (usize, usize),
        /// The annotation's `(rows, cols)`.
        gt: (usize, usize),
    },
    /// A mask holds ids that are neither a class nor the ignore id.
    #[error(transparent)]
    Labels(#[from] LabelError),
    /// A parameter or value outside its domain (an even kernel size, a
    /// negative β, a NaN in a prediction map, a slice of the wrong length,
    /// a sum that would overflow); the message says which and why.
    #[error("{0}")]
    Invalid(String),
}

impl MeasureError {
    /// [`MeasureError::Invalid`] with this message.
    pub(crate) fn invalid(msg: impl Into<String>) -> Self {
        MeasureError::Invalid(msg.into())
    }

    /// The label error inside, if that is what this is.
    pub fn labels(&self) -> Option<&LabelError> {
        match self {
            MeasureError::Labels(e) => Some(e),
            _ => None,
        }
    }
}

/// `Err(SizeMismatch)` unless the two shapes are equal.
pub(crate) fn same_size(pred: (usize, usize), gt: (usize, usize)) -> Result<(), MeasureError> {
    if pred == gt {
        Ok(())
    } else {
        Err(MeasureError::SizeMismatch { pred, gt })
    }
}

/// `Err(Invalid)` unless a class count lies in `1..=MAX_CLASSES` (the
/// per-pair histogram has `(classes + 2)²` cells).
pub(crate) fn class_count(classes: usize) -> Result<(), MeasureError> {
    if (1..=MAX_CLASSES).contains(&classes) {
        Ok(())
    } else {
        Err(MeasureError::invalid(format!(
            "{classes} classes: the count must lie in 1..={}",
            MAX_CLASSES
        )))
    }
}

/// `Err(Invalid)` unless a slice holds one entry per class.
pub(crate) fn one_per_class(what: &str, len: usize, classes: usize) -> Result<(), MeasureError> {
    if len == classes {
        Ok(())
    } else {
        Err(MeasureError::invalid(format!(
            "{what} hold {len} entries for {classes} classes (one per class)"
        )))
    }
}

fn counts(offending: &[(u16, u64)]) -> String {
    let mut shown: Vec<String> = offending
        .iter()
        .take(10)
        .map(|(id, n)| format!("id {id} ({n} px)"))
        .collect();
    if offending.len() > 10 {
        shown.push(format!("and {} more ids", offending.len() - 10));
    }
    shown.join(", ")
}

/// The most classes a [`ClassSet`](crate::classes::ClassSet) may hold (and every
/// per-class accumulator).
pub const MAX_CLASSES: usize = 1024;
