//! Why a [`Session`](super::Session) refused a call. Nothing of a refused
//! call is counted: the session is left as it was.

use std::fmt;

use super::keys::{PairAt, Quoted, python_shape};
use crate::metrics::{BfTolerance, BoundaryParams, BoundaryWidth, MeasureError};
use crate::text::python_float;

/// Which mask of a pair a message is about.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum MaskRole {
    /// The prediction.
    Prediction,
    /// The annotation (ground truth).
    Annotation,
    /// A single mask (not one of a pair).
    Mask,
}

impl fmt::Display for MaskRole {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            MaskRole::Prediction => "prediction",
            MaskRole::Annotation => "annotation",
            MaskRole::Mask => "mask",
        })
    }
}

/// A mask holding ids that are neither a class id nor the ignore id, with
/// the facts a user needs: which mask, which ids, how many pixels of each
/// (ids as `i128`, so that the negative or 64-bit values of a caller's
/// integer array can be named too).
///
/// ```
/// use affmetrics::session::{MaskRole, OutOfRangeLabels};
/// let e = OutOfRangeLabels {
///     role: MaskRole::Annotation,
///     classes: 3,
///     ignore: Some(255),
///     offending: vec![(-1, 2), (5, 1)],
/// };
/// assert_eq!(
///     e.to_string(),
///     "the annotation holds label ids out of range for 3 classes (valid: 0..=2, ignore 255): id -1 (2 px), id 5 (1 px)"
/// );
/// ```
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub struct OutOfRangeLabels {
    /// The mask holding them.
    pub role: MaskRole,
    /// The number of classes (valid ids are `0..classes`).
    pub classes: usize,
    /// The ignore id, if one is set.
    pub ignore: Option<u16>,
    /// `(id, pixels)`, ascending by id; the first ten are named.
    pub offending: Vec<(i128, u64)>,
}

impl fmt::Display for OutOfRangeLabels {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let mut found: Vec<String> = self
            .offending
            .iter()
            .take(10)
            .map(|(id, n)| format!("id {id} ({n} px)"))
            .collect();
        if self.offending.len() > 10 {
            found.push(format!("and {} more ids", self.offending.len() - 10));
        }
        write!(
            f,
            "the {} holds label ids out of range for {} classes (valid: 0..={}{}): {}",
            self.role,
            self.classes,
            self.classes.saturating_sub(1),
            self.ignore
                .map(|i| format!(", ignore {i}"))
                .unwrap_or_default(),
            found.join(", ")
        )
    }
}

/// What is wrong with one pair (or one batch) of masks.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum PairProblem {
    /// A mask without pixels (`(0, W)`, `(H, 0)`): it would count as an
    /// image with nothing in it.
    #[error("the {role} has shape {}: an empty mask has no pixels to score", python_shape(.shape))]
    Empty {
        /// The empty mask.
        role: MaskRole,
        /// Its shape (`[H, W]`, or `[N, H, W]` for a batch).
        shape: Vec<usize>,
    },
    /// The prediction and the annotation differ in shape.
    #[error(
        "shape mismatch: the prediction has shape {} but the annotation {}",
        python_shape(.pred),
        python_shape(.gt)
    )]
    ShapeMismatch {
        /// The prediction's shape.
        pred: Vec<usize>,
        /// The annotation's shape.
        gt: Vec<usize>,
    },
    /// A mask holds ids that are not class ids.
    #[error(transparent)]
    Labels(#[from] OutOfRangeLabels),
    /// A label convention refused an id of a mask (a strict label map does
    /// not list it, or reduce-zero-label would send it onto the ignore id).
    #[error("{}", refused_words(*.role, .refused))]
    Refused {
        /// The mask holding it.
        role: MaskRole,
        /// The id as given, its pixels and why.
        refused: crate::labels::RefusedLabel,
    },
    /// The measures refused the pair for another reason.
    #[error(transparent)]
    Measure(MeasureError),
}

fn refused_words(role: MaskRole, r: &crate::labels::RefusedLabel) -> String {
    use crate::labels::LabelRefusal;
    let (id, n) = (r.id, r.pixels);
    match r.why {
        LabelRefusal::OntoIgnore => format!(
            "the {role} holds id {id} ({n} px), which reduce-zero-label would make the ignore id: an id past the classes"
        ),
        LabelRefusal::Unlisted { reduced: Some(to) } => format!(
            "the {role} holds id {id} ({n} px), which reduce-zero-label made {to}, and the strict label map does not list it (the map applies after reduce-zero-label: list the reduced ids)"
        ),
        LabelRefusal::Unlisted { reduced: None } => {
            format!("the {role} holds id {id} ({n} px), which the strict label map does not list")
        }
    }
}

impl PairProblem {
    /// [`PairProblem::Empty`] when `shape` (`[H, W]` or `[N, H, W]`) has
    /// no pixels, i.e. its last two sides are not both positive.
    ///
    /// ```
    /// use affmetrics::session::{MaskRole, PairProblem};
    /// assert!(PairProblem::empty_mask(MaskRole::Mask, &[2, 3]).is_none());
    /// let p = PairProblem::empty_mask(MaskRole::Annotation, &[0, 3]).unwrap();
    /// assert_eq!(p.to_string(), "the annotation has shape (0, 3): an empty mask has no pixels to score");
    /// ```
    pub fn empty_mask(role: MaskRole, shape: &[usize]) -> Option<Self> {
        let n = shape.len();
        (n >= 2 && (shape[n - 2] == 0 || shape[n - 1] == 0)).then(|| PairProblem::Empty {
            role,
            shape: shape.to_vec(),
        })
    }
}

/// Why a [`Session`](super::Session) call was refused.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum SessionError {
    /// A setting is outside its domain (e.g. β not positive).
    #[error("{0}")]
    Options(MeasureError),
    /// A pair (or a batch) could not be measured.
    #[error("{at}: {problem}")]
    Pair {
        /// Which pair.
        at: PairAt,
        /// What is wrong with it.
        problem: PairProblem,
    },
    /// A batch with another number of keys than pairs.
    #[error("{keys} keys for a batch of {pairs} pairs")]
    KeyCount {
        /// Keys given.
        keys: usize,
        /// Pairs in the batch.
        pairs: usize,
    },
    /// A key already counted (or given twice in one batch).
    #[error("key {} was already counted: each pair is counted once (keys must be unique)", Quoted(.0))]
    RepeatedKey(String),
    /// A given key equal to an automatic key already handed out.
    #[error("key {} is the automatic key of an earlier pair given without a key: give every pair a key, or none", Quoted(.0))]
    AutomaticKeyTaken(String),
    /// A count would pass 2⁶⁴ (the counts are corrupt).
    #[error("key {}: {reason}", Quoted(.key))]
    Overflow {
        /// The pair's key.
        key: String,
        /// What would overflow.
        reason: MeasureError,
    },
    /// Per-image values were asked for but not kept.
    #[error(
        "per-image values were not kept (keep_per_image off, or merged with a session that did not keep them)"
    )]
    PerImageNotKept,
    /// A measure of the Jaccard family was asked for but not computed.
    #[error("{0} needs the confusion counts: include 'jaccard' in metrics=")]
    NeedsJaccard(&'static str),
    /// A measure the session did not count from its first pair (it was
    /// read from the state of an earlier version, or merged with one).
    #[error(
        "{0} was not counted: this evaluator was restored from (or merged with) the state of an earlier version"
    )]
    NotCounted(&'static str),
    /// `undefined_as="zero"` was combined with what it cannot apply to.
    #[error("undefined_as='zero' applies to the dataset means: {0}")]
    UndefinedAsZero(&'static str),
    /// The bootstrap was asked for but the per-image values were not kept.
    #[error("the bootstrap needs the per-image values: keep_per_image=True")]
    BootstrapNeedsPerImage,
    /// The library refused: the bootstrap its settings or the keys'
    /// groups; the per-image CSV or the state could not be written.
    #[error(transparent)]
    Library(crate::error::Error),
    /// Merging sessions of different classes.
    #[error("cannot merge evaluators of different classes: {mine} and {theirs}")]
    MergeClasses {
        /// This session's classes, in words.
        mine: String,
        /// The other session's classes, in words.
        theirs: String,
    },
    /// Merging sessions of different measures or F-beta settings.
    #[error("cannot merge evaluators that compute different measures (metrics, beta)")]
    MergeMeasures,
    /// Merging sessions whose boundary measures have other settings: the
    /// first setting that differs, as each session has it
    /// (`bf_tolerance=0.008`, …).
    #[error("cannot merge evaluators of different boundary settings: {mine} and {theirs}")]
    MergeBoundary {
        /// This session's setting, as `keyword=value`.
        mine: String,
        /// The other session's setting, as `keyword=value`.
        theirs: String,
    },
    /// Merging sessions of different label conventions.
    #[error(
        "cannot merge evaluators that apply different label conventions (label_map, reduce_zero_label)"
    )]
    MergeLabels,
    /// A key given to both sessions of a merge.
    #[error(
        "key {} was counted by both evaluators: merging would count it twice (with DistributedSampler, padding repeats samples: pass drop_last=True or skip repeats)",
        Quoted(.0)
    )]
    MergeRepeatedKey(String),
    /// Merged counts would overflow.
    #[error("cannot merge: {0}")]
    MergeOverflow(String),
    /// State bytes that no session wrote, or that were changed since.
    #[error("not an affmetrics evaluator state: {0}")]
    State(String),
}

/// The first boundary setting in which `mine` and `theirs` differ, each as
/// `keyword=value` in the Python keywords' words (`None`: they are equal).
///
/// Which boundary measures come first (`'boundary'`, the family, or
/// `'boundary-iou'`, Boundary IoU alone), then the band width
/// (`boundary_ratio=` or `boundary_px=`), then `spacing=`, then
/// `bf_tolerance=`.
pub(super) fn differing_boundary(
    mine: &BoundaryParams,
    theirs: &BoundaryParams,
) -> Option<(String, String)> {
    let width = |w: BoundaryWidth| match w {
        BoundaryWidth::Ratio(r) => format!("boundary_ratio={}", python_float(r)),
        BoundaryWidth::Pixels(d) => format!("boundary_px={d}"),
    };
    let spacing = |s: Option<[f64; 2]>| match s {
        None => "spacing=None".to_string(),
        Some([y, x]) => format!("spacing=[{}, {}]", python_float(y), python_float(x)),
    };
    let tolerance = |t: BfTolerance| match t {
        BfTolerance::Fraction(f) => format!("bf_tolerance={}", python_float(f)),
        BfTolerance::Pixels(p) => format!("bf_tolerance={p}"),
    };
    let measures = |iou_only: bool| match iou_only {
        false => "metrics 'boundary'".to_string(),
        true => "metrics 'boundary-iou'".to_string(),
    };
    let pairs = [
        (measures(mine.iou_only), measures(theirs.iou_only)),
        (width(mine.width), width(theirs.width)),
        (spacing(mine.spacing), spacing(theirs.spacing)),
        (tolerance(mine.bf_tolerance), tolerance(theirs.bf_tolerance)),
    ];
    pairs.into_iter().find(|(a, b)| a != b)
}
