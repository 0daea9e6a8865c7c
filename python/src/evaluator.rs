//! `Evaluator`: the accumulator of a validation loop, a thin wrapper over
//! the library's in-memory session (`affmetrics::session::Session`). This
//! file converts arrays, keys and errors; the session measures, keys,
//! merges, computes and saves.

use std::sync::{Arc, Mutex};

use affmetrics::metrics::Normalize;
use affmetrics::session::MaskRole;
use affmetrics::{BootstrapOptions, FbetaParams, Session, SessionOptions};
use ndarray::{Array2, ArrayViewD, Dimension};
use numpy::prelude::*;
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::PyBytes;

use crate::arrays::{Labels, Role, labels};
use crate::convert::{guarded, py_shape, python_terms, session_err, to_py};
use crate::logits::{Channels, argmax_labels, refuse_scores};
use crate::options;

/// The accumulating evaluator (wrapped by `affmetrics.Evaluator`).
#[pyclass(module = "affmetrics._affmetrics", name = "_Evaluator")]
pub struct PyEvaluator {
    session: Session,
}

#[pymethods]
impl PyEvaluator {
    /// See `affmetrics.Evaluator`.
    #[new]
    #[pyo3(signature = (num_classes=None, class_names=None, class_names_file=None, preset=None, background=None, background_default=true, ignore_index=None, mean_classes=None, label_map=None, label_map_file=None, label_map_on="gt", label_map_strict=false, reduce_zero_label=false, metrics=None, boundary_ratio=None, boundary_px=None, spacing=None, bf_tolerance=None, beta=1.0, fwb_legacy_beta=false, keep_per_image=true))]
    #[allow(clippy::too_many_arguments)]
    fn new(
        num_classes: Option<usize>,
        class_names: Option<Vec<String>>,
        class_names_file: Option<std::path::PathBuf>,
        preset: Option<&str>,
        background: Option<u16>,
        background_default: bool,
        ignore_index: Option<u16>,
        mean_classes: Option<Vec<options::MeanClass>>,
        label_map: Option<Vec<(u16, u16)>>,
        label_map_file: Option<std::path::PathBuf>,
        label_map_on: &str,
        label_map_strict: bool,
        reduce_zero_label: bool,
        metrics: Option<Vec<String>>,
        boundary_ratio: Option<f64>,
        boundary_px: Option<u32>,
        spacing: Option<Vec<f64>>,
        bf_tolerance: Option<f64>,
        beta: f64,
        fwb_legacy_beta: bool,
        keep_per_image: bool,
    ) -> PyResult<Self> {
        let background = options::Background::from_args(background, background_default);
        let others = num_classes.is_some() || preset.is_some();
        let class_names = options::class_names(class_names, class_names_file, others)?;
        let mut conventions =
            options::conventions(num_classes, class_names, preset, background, ignore_index)?;
        conventions.classes = options::mean_classes(conventions.classes, mean_classes)?;
        let map = options::map_source(label_map, label_map_file)?;
        let (labels, labels_config) = options::label_mapping(
            &conventions,
            map,
            label_map_on,
            label_map_strict,
            reduce_zero_label,
        )?;
        let classes = conventions.classes;
        let measures = options::measure_list(metrics)?;
        let request = options::boundary_request(
            measures.boundary,
            boundary_ratio,
            boundary_px,
            spacing,
            bf_tolerance,
        );
        let boundary = options::boundary_params(&request, measures.boundary_iou_only)?;
        let session = Session::new(SessionOptions {
            classes,
            metrics: measures.metrics,
            fbeta: FbetaParams {
                beta,
                legacy_beta: fwb_legacy_beta,
                ..FbetaParams::default()
            },
            keep_per_image,
            labels,
            labels_config,
            boundary,
        })
        .map_err(session_err)?;
        Ok(Self { session })
    }

    /// Measures one (H, W) pair or a (N, H, W) batch (in parallel) and adds
    /// it; with `argmax=True` the prediction is float scores, (C, H, W) or
    /// (N, C, H, W), and its labels their argmax over C. Nothing is added
    /// when any pair of the call is invalid. Returns whether the prediction
    /// was read in place (no copy) — for tests.
    #[pyo3(signature = (pred, gt, key=None, keys=None, argmax=false))]
    fn update<'py>(
        &mut self,
        py: Python<'py>,
        pred: &Bound<'py, PyAny>,
        gt: &Bound<'py, PyAny>,
        key: Option<String>,
        keys: Option<Vec<String>>,
        argmax: bool,
    ) -> PyResult<bool> {
        let at = self.session.pair_at(key.as_deref());
        let context = at.to_string();
        let classes = self.session.classes();
        let session_ref = &self.session;
        // A side the label conventions rewrite may hold any 16-bit id: the
        // session checks the ids it measures, after the rewrite.
        let role = |which, remapped: MaskRole| match session_ref.remaps(remapped) {
            true => Role {
                which,
                context: &context,
                classes: usize::from(u16::MAX) + 1,
                ignore: None,
            },
            false => Role {
                which,
                context: &context,
                classes: classes.len(),
                ignore: classes.ignore(),
            },
        };
        let gt_l: Labels<'py> = labels(py, gt, &[2, 3], &role("annotation", MaskRole::Annotation))?;
        let pred_role = role("prediction", MaskRole::Prediction);
        let pred_l: Labels<'py> = if argmax {
            // The argmax's ids are class ids unless a label map rewrites them.
            let channels =
                Channels((!session_ref.remaps(MaskRole::Prediction)).then(|| classes.len()));
            let pool = batch_pool()?;
            Labels::Owned(argmax_labels(py, pred, &pred_role, channels, &pool)?)
        } else {
            refuse_scores(pred, &pred_role)?;
            labels(py, pred, &[2, 3], &pred_role)?
        };
        let (pv, gv) = (pred_l.view(), gt_l.view());
        if let Err(e) = Session::check_shapes(&at, pv.shape(), gv.shape()) {
            if !argmax {
                return Err(session_err(e));
            }
            // The labels' shape is not the one passed: say both.
            let scores = crate::arrays::as_ndarray(pred)?.shape().to_vec();
            return Err(PyValueError::new_err(format!(
                "{} (the prediction's labels: the argmax over the class axis of scores of shape {})",
                python_terms(&e.to_string()),
                py_shape(&scores)
            )));
        }
        let borrowed = pred_l.is_borrowed();
        let session = &mut self.session;
        if gv.ndim() == 2 {
            if keys.is_some() {
                return Err(PyValueError::new_err(
                    "keys= is for a (N, H, W) batch; give key= for one pair",
                ));
            }
            let (p, g) = (fixed(pv)?, fixed(gv)?);
            guarded(py, || session.update(key.as_deref(), p, g))?.map_err(session_err)?;
        } else {
            if key.is_some() {
                return Err(PyValueError::new_err(
                    "key= is for one (H, W) pair; give keys=[...] for a (N, H, W) batch",
                ));
            }
            let (p, g) = (fixed(pv)?, fixed(gv)?);
            let pool = batch_pool()?;
            guarded(py, || {
                pool.install(|| session.update_batch(keys.as_deref(), p, g))
            })?
            .map_err(session_err)?;
        }
        Ok(borrowed)
    }

    /// The summary document (`score --json`'s schema) as JSON-like Python
    /// objects; with `average="images"|"both"`, the means over images too
    /// (`--average`); with `bootstrap=B`, percentile intervals over the
    /// images (with `group_by`, over whole groups of them: `--group-by`).
    #[pyo3(signature = (bootstrap=None, seed=0, level=0.95, group_by=None, average="dataset", undefined_as="skip"))]
    // The keywords of Python's compute(), one argument each.
    #[allow(clippy::too_many_arguments)]
    fn compute<'py>(
        &self,
        py: Python<'py>,
        bootstrap: Option<usize>,
        seed: u64,
        level: f64,
        group_by: Option<&str>,
        average: &str,
        undefined_as: &str,
    ) -> PyResult<Bound<'py, PyAny>> {
        let resampling = options::resampling(group_by, bootstrap)?;
        let average = options::average(average)?;
        let undefined_as = options::undefined_as(undefined_as)?;
        let opts = bootstrap.map(|resamples| BootstrapOptions {
            resamples,
            level,
            seed,
        });
        let session = &self.session;
        let doc = guarded(py, || {
            session.compute_averaged(
                average,
                undefined_as,
                opts.as_ref().map(|o| (o, &resampling)),
            )
        })?
        .map_err(session_err)?;
        to_py(py, &doc)
    }

    /// The set's confusion matrix as `score --confusion` writes it: rows the
    /// annotated classes, columns the predicted classes and, when an ignore
    /// id is set, a last column of the pixels predicted as it. `int64`
    /// counts, or with `normalize="gt"|"pred"` `float64` shares of each row
    /// or column (NaN where that row or column holds no pixel: the CLI's
    /// empty cell).
    #[pyo3(signature = (normalize=None))]
    fn confusion_matrix<'py>(
        &self,
        py: Python<'py>,
        normalize: Option<&str>,
    ) -> PyResult<Bound<'py, PyAny>> {
        let how = options::normalize(normalize)?;
        let m = self.session.confusion_matrix().map_err(session_err)?;
        let classes = self.session.classes();
        let (rows, width) = (
            classes.len(),
            classes.len() + usize::from(classes.ignore().is_some()),
        );
        if how == Normalize::None {
            let mut out = Array2::<i64>::zeros((rows, width));
            for (g, mut row) in out.rows_mut().into_iter().enumerate() {
                for (cell, &v) in row.iter_mut().zip(&m.row(g)[..width]) {
                    *cell = i64::try_from(v).map_err(|_| {
                        PyValueError::new_err(format!(
                            "a confusion matrix cell of {v} pixels does not fit int64"
                        ))
                    })?;
                }
            }
            return Ok(out.into_pyarray(py).into_any());
        }
        let shares = m.normalized(how);
        let out = Array2::from_shape_fn((rows, width), |(g, p)| shares[g][p].unwrap_or(f64::NAN));
        Ok(out.into_pyarray(py).into_any())
    }

    /// The per-image values as the tidy CSV of `score --per-image`
    /// (`image,class,tp,fp,fn,tn,iou,tpw,fpw,fnw,fwb`, then
    /// `biou,bf,hd95,assd` with the boundary measures), header included.
    fn per_image_csv(&self, py: Python<'_>) -> PyResult<String> {
        let session = &self.session;
        guarded(py, || session.per_image_csv())?.map_err(session_err)
    }

    /// Adds everything `other` counted (exact: integer counts and exact
    /// F-beta and boundary sums). Both must have the same classes and
    /// settings (the boundary ones too); keys
    /// given by the caller must not repeat across the two.
    fn merge(&mut self, other: &PyEvaluator) -> PyResult<()> {
        self.session.merge(&other.session).map_err(session_err)
    }

    /// Forgets every pair counted (the settings stay).
    fn reset(&mut self) {
        self.session.reset();
    }

    /// Number of pairs counted.
    #[getter]
    fn num_images(&self) -> u64 {
        self.session.len()
    }

    /// The class names, in id order.
    #[getter]
    fn class_names(&self) -> Vec<String> {
        self.session.classes().names().to_vec()
    }

    /// Whether per-image values are kept.
    #[getter]
    fn keeps_per_image(&self) -> bool {
        self.session.keeps_per_image()
    }

    /// The whole state as bytes (JSON), the session's state bytes;
    /// `from_state` reads them back.
    fn state<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyBytes>> {
        let bytes = self.session.to_state_bytes().map_err(session_err)?;
        Ok(PyBytes::new(py, &bytes))
    }

    /// An evaluator from `state()` bytes, checked by the session.
    #[staticmethod]
    fn from_state(data: &[u8]) -> PyResult<Self> {
        let session = Session::from_state_bytes(data).map_err(session_err)?;
        Ok(Self { session })
    }
}

/// A label view of the dimension the session's call takes (2 for a pair,
/// 3 for a batch; the caller checked which).
fn fixed<D: Dimension>(a: ArrayViewD<'_, u16>) -> PyResult<ndarray::ArrayView<'_, u16, D>> {
    a.into_dimensionality::<D>()
        .map_err(|e| PyValueError::new_err(e.to_string()))
}

/// The thread pool of batch updates, one per process: a child forked from a
/// process that already ran a batch (e.g. a `multiprocessing` worker) gets
/// a pool of its own, where rayon's global pool would wait forever for
/// threads that did not survive the fork.
fn batch_pool() -> PyResult<Arc<rayon::ThreadPool>> {
    static POOL: Mutex<Option<(u32, Arc<rayon::ThreadPool>)>> = Mutex::new(None);
    let pid = std::process::id();
    let mut slot = POOL.lock().unwrap_or_else(|e| e.into_inner());
    if let Some((owner, pool)) = slot.as_ref() {
        if *owner == pid {
            return Ok(Arc::clone(pool));
        }
    }
    let pool = Arc::new(
        rayon::ThreadPoolBuilder::new()
            .thread_name(|i| format!("affmetrics-{i}"))
            .build()
            .map_err(|e| pyo3::exceptions::PyRuntimeError::new_err(format!("thread pool: {e}")))?,
    );
    *slot = Some((pid, Arc::clone(&pool)));
    Ok(pool)
}
