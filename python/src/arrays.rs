//! Reading NumPy arrays: label masks borrowed without a copy when they are
//! C-contiguous `uint16` (the engine's type), every other integer dtype and
//! layout converted in one pass with range checks.

use std::collections::BTreeMap;

use affmetrics::session::{MaskRole, OutOfRangeLabels, PairProblem};
use ndarray::{ArrayD, ArrayViewD};
use numpy::prelude::*;
use numpy::{PyArrayDyn, PyReadonlyArrayDyn, PyUntypedArray};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;

use crate::convert::py_shape;

/// A label array: borrowed from NumPy, or converted to `u16`.
pub enum Labels<'py> {
    /// A C-contiguous `uint16` array, read in place.
    Borrowed(PyReadonlyArrayDyn<'py, u16>),
    /// Any other integer array, converted.
    Owned(ArrayD<u16>),
}

impl Labels<'_> {
    /// The labels as a view (no copy).
    pub fn view(&self) -> ArrayViewD<'_, u16> {
        match self {
            Labels::Borrowed(a) => a.as_array(),
            Labels::Owned(a) => a.view(),
        }
    }

    /// Whether the array was read in place (for the zero-copy test).
    pub fn is_borrowed(&self) -> bool {
        matches!(self, Labels::Borrowed(_))
    }
}

/// Label ids a mask holds that are not class ids, with their pixel counts,
/// ascending (ids as `i128` so negative and 64-bit values fit).
pub type Offending = Vec<(i128, u64)>;

/// The message of a mask holding ids outside the classes: the library's
/// words, after the pair's context.
pub fn label_message(
    context: &str,
    which: &str,
    classes: usize,
    ignore: Option<u16>,
    offending: &[(i128, u64)],
) -> String {
    let e = OutOfRangeLabels {
        role: mask_role(which),
        classes,
        ignore,
        offending: offending.to_vec(),
    };
    format!("{context}: {e}")
}

/// The library's name of a mask from the word messages use for it.
fn mask_role(which: &str) -> MaskRole {
    match which {
        "prediction" => MaskRole::Prediction,
        "annotation" => MaskRole::Annotation,
        _ => MaskRole::Mask,
    }
}

/// Ids of a `u16` mask that are neither `< classes` nor `ignore`.
pub fn offending_u16(mask: ArrayViewD<'_, u16>, classes: usize, ignore: Option<u16>) -> Offending {
    let mut counts = BTreeMap::<i128, u64>::new();
    for &l in mask.iter() {
        if usize::from(l) >= classes && Some(l) != ignore {
            *counts.entry(i128::from(l)).or_default() += 1;
        }
    }
    counts.into_iter().collect()
}

/// What a label array is, for messages: `prediction of key 'a'`.
pub struct Role<'a> {
    /// `prediction` or `annotation`.
    pub which: &'a str,
    /// Which pair: `key 'a'`, `batch item 3 (key 'a')`.
    pub context: &'a str,
    /// Number of classes (for out-of-range messages).
    pub classes: usize,
    /// The ignore id.
    pub ignore: Option<u16>,
}

fn value_error(role: &Role<'_>, what: String) -> PyErr {
    PyValueError::new_err(format!("{}: the {} {what}", role.context, role.which))
}

/// `obj` as a NumPy array (`numpy.asarray` for anything else: lists, CPU
/// torch tensors).
pub fn as_ndarray<'py>(obj: &Bound<'py, PyAny>) -> PyResult<Bound<'py, PyUntypedArray>> {
    if let Ok(a) = obj.cast::<PyUntypedArray>() {
        return Ok(a.clone());
    }
    let np = PyModule::import(obj.py(), "numpy")?;
    let a = np.getattr("asarray")?.call1((obj,))?;
    a.cast_into::<PyUntypedArray>()
        .map_err(|_| PyValueError::new_err("numpy.asarray did not return an array"))
}

/// Reads a label array of `ndims` accepted dimensions (e.g. `[2]` or
/// `[2, 3]`): `uint16` C-contiguous in place, any other integer dtype
/// converted (negative ids and ids above 65535 are errors naming the ids).
pub fn labels<'py>(
    py: Python<'py>,
    obj: &Bound<'py, PyAny>,
    ndims: &[usize],
    role: &Role<'_>,
) -> PyResult<Labels<'py>> {
    let arr = as_ndarray(obj)?;
    // The dtype first: float scores of shape (N, C, H, W) need an argmax
    // over the class axis, not the squeeze a shape message would suggest.
    let dtype = arr.dtype();
    let kind = dtype.kind();
    if kind != b'i' && kind != b'u' {
        let hint = match kind {
            b'f' | b'c' => {
                " (label masks hold integer class ids: for scores or logits take the argmax over the class axis, e.g. logits.argmax(1) for (N, C, H, W) or .argmax(0) for (C, H, W); for rounded ids cast with .astype(np.int64))"
            }
            b'b' => {
                " (a boolean mask: cast it with .astype(np.uint8), or use weighted_fbeta for one class)"
            }
            _ => "",
        };
        return Err(value_error(
            role,
            format!("has dtype {}, not an integer dtype{hint}", dtype_name(&arr)),
        ));
    }
    check_ndim(&arr, ndims, role)?;
    macro_rules! convert {
        ($t:ty) => {{
            let a = arr
                .cast::<PyArrayDyn<$t>>()
                .map_err(|e| PyValueError::new_err(e.to_string()))?;
            let ro = a
                .try_readonly()
                .map_err(|e| value_error(role, e.to_string()))?;
            let view = ro.as_array();
            let converted = py.detach(|| convert_checked(view, role.classes, role.ignore));
            match converted {
                Ok(a) => Ok(Labels::Owned(a)),
                Err(offending) => Err(PyValueError::new_err(label_message(
                    role.context,
                    role.which,
                    role.classes,
                    role.ignore,
                    &offending,
                ))),
            }
        }};
    }
    match (kind, dtype.itemsize()) {
        (b'u', 2) => {
            let a = arr
                .cast::<PyArrayDyn<u16>>()
                .map_err(|e| PyValueError::new_err(e.to_string()))?;
            let ro = a
                .try_readonly()
                .map_err(|e| value_error(role, e.to_string()))?;
            if arr.is_c_contiguous() && ro.as_slice().is_ok() {
                Ok(Labels::Borrowed(ro))
            } else {
                let view = ro.as_array();
                let owned = py.detach(|| view.as_standard_layout().into_owned());
                Ok(Labels::Owned(owned))
            }
        }
        (b'u', 1) => convert!(u8),
        (b'u', 4) => convert!(u32),
        (b'u', 8) => convert!(u64),
        (b'i', 1) => convert!(i8),
        (b'i', 2) => convert!(i16),
        (b'i', 4) => convert!(i32),
        (b'i', 8) => convert!(i64),
        _ => Err(value_error(
            role,
            format!("has an unsupported dtype {}", dtype_name(&arr)),
        )),
    }
}

/// A boolean (or integer 0/1) mask of one class as `u16` 0/1. Any other
/// value is an error naming the values found: a label mask of several
/// classes would otherwise be binarised without a word (all 7s against all
/// 3s scoring 1.0).
pub fn binary<'py>(obj: &Bound<'py, PyAny>, role: &Role<'_>) -> PyResult<ArrayD<u16>> {
    let arr = as_ndarray(obj)?;
    let dtype = arr.dtype();
    let (kind, size) = (dtype.kind(), dtype.itemsize());
    if !matches!((kind, size), (b'b', 1) | (b'u' | b'i', 1 | 2 | 4 | 8)) {
        return Err(value_error(
            role,
            format!(
                "has dtype {}; a class mask is boolean or integer 0/1 (threshold scores first, e.g. probs > 0.5)",
                dtype_name(&arr)
            ),
        ));
    }
    check_ndim(&arr, &[2], role)?;
    macro_rules! zero_one {
        ($t:ty) => {{
            let a = arr
                .cast::<PyArrayDyn<$t>>()
                .map_err(|e| PyValueError::new_err(e.to_string()))?;
            let ro = a
                .try_readonly()
                .map_err(|e| value_error(role, e.to_string()))?;
            let view = ro.as_array();
            arr.py()
                .detach(|| convert_zero_one(view))
                .map_err(|found| not_zero_one(role, &found))
        }};
    }
    match (kind, size) {
        (b'b', _) => {
            let a = arr
                .cast::<PyArrayDyn<bool>>()
                .map_err(|e| PyValueError::new_err(e.to_string()))?;
            let ro = a
                .try_readonly()
                .map_err(|e| value_error(role, e.to_string()))?;
            let view = ro.as_array();
            Ok(arr
                .py()
                .detach(|| view.mapv(u16::from).as_standard_layout().into_owned()))
        }
        (b'u', 1) => zero_one!(u8),
        (b'u', 2) => zero_one!(u16),
        (b'u', 4) => zero_one!(u32),
        (b'u', 8) => zero_one!(u64),
        (b'i', 1) => zero_one!(i8),
        (b'i', 2) => zero_one!(i16),
        (b'i', 4) => zero_one!(i32),
        _ => zero_one!(i64),
    }
}

/// An integer 0/1 mask as `u16`; otherwise every value that is neither,
/// with its pixel count.
fn convert_zero_one<T: Label>(view: ArrayViewD<'_, T>) -> Result<ArrayD<u16>, Offending> {
    let mut bad = false;
    let out = view.mapv(|v| match v.wide() {
        0 => 0,
        1 => 1,
        _ => {
            bad = true;
            0
        }
    });
    if !bad {
        return Ok(out.as_standard_layout().into_owned());
    }
    let mut counts = BTreeMap::<i128, u64>::new();
    for &v in view.iter() {
        let w = v.wide();
        if w != 0 && w != 1 {
            *counts.entry(w).or_default() += 1;
        }
    }
    Err(counts.into_iter().collect())
}

fn not_zero_one(role: &Role<'_>, found: &[(i128, u64)]) -> PyErr {
    let mut shown: Vec<String> = found
        .iter()
        .take(10)
        .map(|(v, n)| format!("{v} ({n} px)"))
        .collect();
    if found.len() > 10 {
        shown.push(format!("and {} more values", found.len() - 10));
    }
    value_error(
        role,
        format!(
            "holds values other than 0 and 1: {}; it is the mask of one class (boolean or 0/1): for a label mask pass pred == c and gt == c",
            shown.join(", ")
        ),
    )
}

/// Refuses a mask without pixels (`(0, W)`, `(H, 0)`), as the session
/// and the command line refuse one, in the session's words.
pub fn check_not_empty(shape: &[usize], role: &Role<'_>) -> PyResult<()> {
    match PairProblem::empty_mask(mask_role(role.which), shape) {
        Some(problem) => Err(PyValueError::new_err(format!(
            "{}: {problem}",
            role.context
        ))),
        None => Ok(()),
    }
}

fn dtype_name(arr: &Bound<'_, PyUntypedArray>) -> String {
    arr.dtype()
        .str()
        .map(|s| s.to_string())
        .unwrap_or_else(|_| "?".into())
}

fn check_ndim(arr: &Bound<'_, PyUntypedArray>, ndims: &[usize], role: &Role<'_>) -> PyResult<()> {
    if ndims.contains(&arr.ndim()) {
        return Ok(());
    }
    let want = match ndims {
        [2] => "a 2-D (H, W) array".to_string(),
        [2, 3] => "a 2-D (H, W) array or a 3-D (N, H, W) batch".to_string(),
        _ => format!("{ndims:?}-D"),
    };
    let max = ndims.iter().copied().max().unwrap_or(2);
    let hint = if arr.ndim() > max && arr.shape().contains(&1) {
        " (squeeze the size-1 channel axis, e.g. mask[..., 0] or mask.squeeze(1))"
    } else if arr.ndim() > max {
        " (one class id per pixel: for one-hot or score maps take the argmax over the class axis, e.g. .argmax(1) for (N, C, H, W))"
    } else {
        ""
    };
    Err(value_error(
        role,
        format!(
            "has shape {} ({}-D); expected {want} of class ids{hint}",
            py_shape(arr.shape()),
            arr.ndim()
        ),
    ))
}

/// Integer conversion to `u16` in one pass; on failure, every id that is not
/// a class id (with its pixel count), so the message can list them.
trait Label: Copy + Send + Sync {
    fn to_u16(self) -> Option<u16>;
    fn wide(self) -> i128;
}

macro_rules! impl_label {
    ($($t:ty),*) => {$(
        impl Label for $t {
            #[inline]
            fn to_u16(self) -> Option<u16> {
                u16::try_from(self).ok()
            }
            fn wide(self) -> i128 {
                i128::from(self)
            }
        }
    )*};
}
impl_label!(u8, u16, u32, u64, i8, i16, i32, i64);

fn convert_checked<T: Label>(
    view: ArrayViewD<'_, T>,
    classes: usize,
    ignore: Option<u16>,
) -> Result<ArrayD<u16>, Offending> {
    let mut bad = false;
    let out = view.mapv(|v| match v.to_u16() {
        Some(l) => l,
        None => {
            bad = true;
            0
        }
    });
    if !bad {
        // `mapv` of any layout is in logical order; make it C order.
        return Ok(out.as_standard_layout().into_owned());
    }
    // The slow path, on error only: every id that is not a class id.
    let mut counts = BTreeMap::<i128, u64>::new();
    for &v in view.iter() {
        let w = v.wide();
        let is_class = w >= 0 && (w as u128) < classes as u128;
        let is_ignore = ignore.is_some_and(|i| i128::from(i) == w);
        if !is_class && !is_ignore {
            *counts.entry(w).or_default() += 1;
        }
    }
    Err(counts.into_iter().collect())
}

/// Ids of a checked `u16` mask that are not class ids (used by `confusion`).
pub fn check_labels(
    mask: ArrayViewD<'_, u16>,
    classes: usize,
    ignore: Option<u16>,
    context: &str,
    which: &str,
) -> Result<(), String> {
    let bad = offending_u16(mask, classes, ignore);
    if bad.is_empty() {
        Ok(())
    } else {
        Err(label_message(context, which, classes, ignore, &bad))
    }
}
