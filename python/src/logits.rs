//! Float scores (logits, probabilities) as label masks: the argmax over
//! the class axis of a `(C, H, W)` or `(N, C, H, W)` array of `float32` or
//! `float64`, as `numpy.argmax(scores, axis=-3)` gives it — ties to the
//! lowest class index, and a NaN counts as the maximum (the first NaN of a
//! pixel wins). The scores are read in place (any layout); only the
//! `uint16` labels (one per pixel, a `C`-th of the scores' size at most
//! half as wide) and one row of running maxima per thread are allocated.

use ndarray::{ArrayD, ArrayView3, ArrayViewMut2, Axis, IxDyn, Zip};
use numpy::prelude::*;
use numpy::{PyArrayDyn, PyUntypedArray};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use rayon::prelude::*;

use crate::arrays::{Role, as_ndarray};
use crate::convert::py_shape;

/// What the argmax's ids must fit: the number of channels the scores must
/// have (`None`: any number up to 65536, when a label map rewrites the
/// predicted ids before they are measured).
pub struct Channels(pub Option<usize>);

/// The scores' dtype as messages name it.
fn dtype_name(arr: &Bound<'_, PyUntypedArray>) -> String {
    arr.dtype()
        .str()
        .map(|s| s.to_string())
        .unwrap_or_else(|_| "?".into())
}

fn value_error(role: &Role<'_>, what: String) -> PyErr {
    PyValueError::new_err(format!("{}: the {} {what}", role.context, role.which))
}

/// Refuses float scores given as a prediction without `argmax=True`: they
/// are never rounded or truncated into ids. Any other array is left to the
/// label reader.
pub fn refuse_scores(obj: &Bound<'_, PyAny>, role: &Role<'_>) -> PyResult<()> {
    let arr = as_ndarray(obj)?;
    if arr.dtype().kind() != b'f' {
        return Ok(());
    }
    Err(value_error(
        role,
        format!(
            "has dtype {}, not an integer dtype: for float scores (logits or probabilities) of shape (N, C, H, W) or (C, H, W) pass argmax=True (the argmax over the class axis, ties to the lowest index, as numpy and torch); for rounded ids cast with .astype(np.int64)",
            dtype_name(&arr)
        ),
    ))
}

/// The labels of float scores `obj` (`(C, H, W)` → `(H, W)`, `(N, C, H, W)`
/// → `(N, H, W)`), computed without the GIL on `pool` (one image per task).
/// Integer or boolean arrays, other float widths and other shapes are
/// refused with a message saying what to pass.
pub fn argmax_labels(
    py: Python<'_>,
    obj: &Bound<'_, PyAny>,
    role: &Role<'_>,
    channels: Channels,
    pool: &rayon::ThreadPool,
) -> PyResult<ArrayD<u16>> {
    let arr = as_ndarray(obj)?;
    let dtype = arr.dtype();
    let (kind, size) = (dtype.kind(), dtype.itemsize());
    if kind != b'f' {
        return Err(value_error(
            role,
            format!(
                "has dtype {}: argmax=True takes float scores (float32 or float64); pass class ids without argmax=True",
                dtype_name(&arr)
            ),
        ));
    }
    let shape = arr.shape().to_vec();
    if !matches!(shape.len(), 3 | 4) {
        return Err(value_error(
            role,
            format!(
                "has shape {} ({}-D); argmax=True takes scores of shape (C, H, W) or (N, C, H, W)",
                py_shape(&shape),
                shape.len()
            ),
        ));
    }
    let c = shape[shape.len() - 3];
    let fits = match channels.0 {
        Some(want) => c == want,
        None => (1..=usize::from(u16::MAX) + 1).contains(&c),
    };
    if !fits {
        let want = match channels.0 {
            Some(want) => format!("one per class: {want}"),
            None => "1 to 65536".to_string(),
        };
        return Err(value_error(
            role,
            format!(
                "has {c} channels on its class axis (axis {} of shape {}); argmax=True needs {want}",
                shape.len() - 3,
                py_shape(&shape)
            ),
        ));
    }
    macro_rules! run {
        ($t:ty) => {{
            let a = arr
                .cast::<PyArrayDyn<$t>>()
                .map_err(|e| PyValueError::new_err(e.to_string()))?;
            let ro = a
                .try_readonly()
                .map_err(|e| value_error(role, e.to_string()))?;
            let view = ro.as_array();
            py.detach(|| pool.install(|| argmax(view)))
        }};
    }
    match size {
        4 => run!(f32),
        8 => run!(f64),
        _ => Err(value_error(
            role,
            format!(
                "has dtype {}: argmax=True takes float32 or float64 scores (cast with .astype(np.float32))",
                dtype_name(&arr)
            ),
        )),
    }
}

/// A float type the argmax reads.
pub trait Score: Copy + PartialOrd + Send + Sync {
    /// Whether the value is NaN.
    fn nan(self) -> bool;
}

impl Score for f32 {
    #[inline]
    fn nan(self) -> bool {
        self.is_nan()
    }
}

impl Score for f64 {
    #[inline]
    fn nan(self) -> bool {
        self.is_nan()
    }
}

/// Whether class score `v` replaces the running maximum `best`: when it is
/// strictly greater, or NaN while the maximum is not.
#[inline]
fn replaces<T: Score>(best: T, v: T) -> bool {
    // `&` and `|`, not `&&` and `||`: no branch, so the loop vectorises.
    !best.nan() & ((v > best) | v.nan())
}

/// The argmax over axis `-3` of a 3-D or 4-D view (checked by the caller),
/// each image on a rayon task.
fn argmax<T: Score>(scores: ndarray::ArrayViewD<'_, T>) -> PyResult<ArrayD<u16>> {
    let batch = scores.ndim() == 4;
    let scores = match batch {
        true => scores,
        false => scores.insert_axis(Axis(0)),
    };
    let images = scores.into_dimensionality::<ndarray::Ix4>().map_err(|_| {
        PyValueError::new_err("argmax=True: the scores are not (C, H, W) or (N, C, H, W)")
    })?;
    let (n, _, h, w) = images.dim();
    let mut out = vec![0u16; n * h * w];
    if h * w > 0 {
        out.par_chunks_mut(h * w)
            .enumerate()
            .for_each(|(i, labels)| {
                let labels = ArrayViewMut2::from_shape((h, w), labels)
                    .expect("one chunk per image of h * w labels");
                argmax_image(images.index_axis(Axis(0), i), labels);
            });
    }
    let shape = match batch {
        true => IxDyn(&[n, h, w]),
        false => IxDyn(&[h, w]),
    };
    ArrayD::from_shape_vec(shape, out).map_err(|e| PyValueError::new_err(e.to_string()))
}

/// One image's argmax: plane by plane against the running maximum (so
/// each plane is read in its own order, contiguous when the scores are).
/// A class replaces the maximum only when strictly greater, or when it is
/// NaN and the maximum is not: ties keep the lowest index, and the first
/// NaN of a pixel stays — `numpy.argmax` exactly.
fn argmax_image<T: Score>(image: ArrayView3<'_, T>, mut labels: ArrayViewMut2<'_, u16>) {
    let mut planes = image.axis_iter(Axis(0));
    let Some(first) = planes.next() else {
        return;
    };
    let mut best = first.to_owned();
    labels.fill(0);
    for (c, plane) in planes.enumerate() {
        // At most 65536 planes (checked by the caller): c + 1 fits u16.
        let id = (c + 1) as u16;
        match (best.as_slice_mut(), labels.as_slice_mut(), plane.as_slice()) {
            // Contiguous planes (C-ordered scores): one pass of selects the
            // compiler vectorises.
            (Some(b), Some(l), Some(p)) => {
                for ((b, l), &v) in b.iter_mut().zip(l.iter_mut()).zip(p) {
                    let take = replaces(*b, v);
                    *b = if take { v } else { *b };
                    *l = if take { id } else { *l };
                }
            }
            _ => Zip::from(&mut best)
                .and(&mut labels)
                .and(&plane)
                .for_each(|b, l, &v| {
                    if replaces(*b, v) {
                        *b = v;
                        *l = id;
                    }
                }),
        }
    }
}
