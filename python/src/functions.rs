//! Single functions (confusion matrix, weighted F-beta, rescaling,
//! occupancy) and `score`, the whole-folder evaluation of the command line.

use std::path::PathBuf;

use affmetrics::{
    BootstrapOptions, EvalOptions, Factor, FolderRun, PairOptions, io::DEFAULT_MAX_PIXELS,
    metrics::FbetaScratch, occupancy::ObjectSet, per_image::LongCsvWriter, rescale::MaskOptions,
    weighted_fbeta_class,
};
use ndarray::{Array2, Ix2};
use numpy::{IntoPyArray, PyArray2};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;

use crate::arrays::{Role, binary, check_labels, check_not_empty, labels};
use crate::convert::{guarded, py_err, to_py};
use crate::options;

fn two_d<'a>(a: ndarray::ArrayViewD<'a, u16>) -> PyResult<ndarray::ArrayView2<'a, u16>> {
    a.into_dimensionality::<Ix2>()
        .map_err(|e| PyValueError::new_err(e.to_string()))
}

fn role<'a>(which: &'a str, context: &'a str, classes: usize, ignore: Option<u16>) -> Role<'a> {
    Role {
        which,
        context,
        classes,
        ignore,
    }
}

fn same_shape(pred: &[usize], gt: &[usize], context: &str) -> PyResult<()> {
    if pred == gt {
        return Ok(());
    }
    Err(PyValueError::new_err(format!(
        "{context}: shape mismatch: the prediction has shape {pred:?} but the annotation {gt:?}"
    )))
}

/// The (C, C) confusion matrix, rows = annotation, columns = prediction.
/// Annotation pixels equal to `ignore_index` count nowhere; a prediction
/// equal to it falls in no column (it is a miss of the annotated class).
#[pyfunction]
#[pyo3(signature = (pred, gt, num_classes, ignore_index=None))]
pub fn confusion<'py>(
    py: Python<'py>,
    pred: &Bound<'py, PyAny>,
    gt: &Bound<'py, PyAny>,
    num_classes: usize,
    ignore_index: Option<u16>,
) -> PyResult<Bound<'py, PyArray2<i64>>> {
    if num_classes == 0 || num_classes > affmetrics::classes::MAX_CLASSES {
        return Err(PyValueError::new_err(format!(
            "num_classes must lie in 1..={}, not {num_classes}",
            affmetrics::classes::MAX_CLASSES
        )));
    }
    if let Some(i) = ignore_index.filter(|&i| usize::from(i) < num_classes) {
        return Err(PyValueError::new_err(format!(
            "ignore_index {i} is also class {i} of 0..{num_classes}: choose an id outside the classes (e.g. 255)"
        )));
    }
    let ctx = "confusion";
    let g = labels(
        py,
        gt,
        &[2],
        &role("annotation", ctx, num_classes, ignore_index),
    )?;
    let p = labels(
        py,
        pred,
        &[2],
        &role("prediction", ctx, num_classes, ignore_index),
    )?;
    check_not_empty(
        g.view().shape(),
        &role("annotation", ctx, num_classes, ignore_index),
    )?;
    check_not_empty(
        p.view().shape(),
        &role("prediction", ctx, num_classes, ignore_index),
    )?;
    same_shape(p.view().shape(), g.view().shape(), ctx)?;
    let (pv, gv) = (p.view(), g.view());
    let (p2, g2) = (two_d(p.view())?, two_d(g.view())?);
    let m = guarded(py, || -> Result<Array2<i64>, String> {
        check_labels(gv.view(), num_classes, ignore_index, ctx, "annotation")?;
        check_labels(pv.view(), num_classes, ignore_index, ctx, "prediction")?;
        // With an ignore id, one more column: annotated pixels predicted as
        // the ignore id (they predict no class: false negatives, as in the
        // Evaluator), so that every row sums to the class's annotated pixels.
        let cols = num_classes + usize::from(ignore_index.is_some());
        let counts = affmetrics::metrics::confusion_matrix(p2, g2, num_classes, ignore_index)
            .map_err(|e| format!("{ctx}: {e}"))?;
        let m = Array2::from_shape_fn((num_classes, cols), |(g, p)| counts.get(g, p) as i64);
        Ok(m)
    })?
    .map_err(PyValueError::new_err)?;
    Ok(m.into_pyarray(py))
}

/// Weighted F-beta of one class given as two boolean (or 0/1) masks;
/// `None` when the annotation has no pixel of the class (undefined).
#[pyfunction]
#[pyo3(signature = (pred, gt, beta=1.0, fwb_legacy_beta=false))]
pub fn weighted_fbeta<'py>(
    py: Python<'py>,
    pred: &Bound<'py, PyAny>,
    gt: &Bound<'py, PyAny>,
    beta: f64,
    fwb_legacy_beta: bool,
) -> PyResult<Option<f64>> {
    let params = options::fbeta_params(beta, fwb_legacy_beta)?;
    let ctx = "weighted_fbeta";
    let g = binary(gt, &role("annotation", ctx, 2, None))?;
    let p = binary(pred, &role("prediction", ctx, 2, None))?;
    check_not_empty(g.shape(), &role("annotation", ctx, 2, None))?;
    check_not_empty(p.shape(), &role("prediction", ctx, 2, None))?;
    same_shape(p.shape(), g.shape(), ctx)?;
    let (p, g) = (two_d(p.view())?, two_d(g.view())?);
    guarded(py, || {
        let mut scratch = FbetaScratch::new();
        weighted_fbeta_class(p, g, 1, None, &params, &mut scratch)
            .map(|r| r.map(|r| r.fbeta))
            .map_err(|e| PyValueError::new_err(format!("{ctx}: {e}")))
    })?
}

/// The label mask rescaled by an exact rational factor (`"2/3"`, `"0.5"`,
/// `"1.5"`) as `affmetrics rescale` rescales masks: zoom-out shrinks and
/// pads with `pad_label`, zoom-in enlarges and centre-crops; nearest
/// neighbour, so no new label appears.
#[pyfunction]
#[pyo3(signature = (mask, factor, pad_label=0))]
pub fn rescale_mask<'py>(
    py: Python<'py>,
    mask: &Bound<'py, PyAny>,
    factor: &str,
    pad_label: u16,
) -> PyResult<Bound<'py, PyArray2<u16>>> {
    let f: Factor = factor
        .parse()
        .map_err(|e| PyValueError::new_err(format!("factor {factor:?}: {e}")))?;
    let m = labels(
        py,
        mask,
        &[2],
        &role("mask", "rescale_mask", usize::from(u16::MAX) + 1, None),
    )?;
    let v = two_d(m.view())?;
    let opts = MaskOptions {
        pad_label,
        ..MaskOptions::default()
    };
    let out = guarded(py, || affmetrics::rescale_mask(v, f, &opts))?;
    Ok(out.into_pyarray(py))
}

/// Object occupancy of a label mask in percent: the share of pixels whose
/// class is in `object_classes` (default: every class but `background`
/// and `ignore_index`); `None` for an empty mask.
#[pyfunction]
#[pyo3(signature = (mask, object_classes=None, background=Some(0), ignore_index=None))]
pub fn occupancy<'py>(
    py: Python<'py>,
    mask: &Bound<'py, PyAny>,
    object_classes: Option<Vec<u16>>,
    background: Option<u16>,
    ignore_index: Option<u16>,
) -> PyResult<Option<f64>> {
    let m = labels(
        py,
        mask,
        &[2],
        &role("mask", "occupancy", usize::from(u16::MAX) + 1, None),
    )?;
    let v = two_d(m.view())?;
    let objects = match object_classes {
        Some(ids) => ObjectSet::classes(&ids),
        None => ObjectSet::non_background(background, ignore_index),
    };
    guarded(py, || affmetrics::occupancy(v, &objects))
}

/// `pred_dir` and `gt_dir` are directories, or a `FileNotFoundError` names
/// the argument.
fn check_dirs(pred_dir: &std::path::Path, gt_dir: &std::path::Path) -> PyResult<()> {
    for (name, dir) in [("pred_dir", pred_dir), ("gt_dir", gt_dir)] {
        if !dir.is_dir() {
            return Err(pyo3::exceptions::PyFileNotFoundError::new_err(format!(
                "{name}: {} is not a directory",
                dir.display()
            )));
        }
    }
    Ok(())
}

/// Scores two folders as `affmetrics score PRED GT --json` does (pairing,
/// reading, the engine, the bootstrap); returns the summary document and,
/// when `per_image`, the tidy per-image CSV text.
#[pyfunction]
#[pyo3(signature = (pred_dir, gt_dir, num_classes=None, class_names=None, preset=None, background=None, background_default=true, ignore_index=None, label_map=None, label_map_file=None, label_map_on="gt", label_map_strict=false, reduce_zero_label=false, pred_suffix=None, gt_suffix=None, allow_missing=false, hidden=false, jaccard=true, fwb=true, beta=1.0, fwb_legacy_beta=false, jobs=0, bootstrap=None, seed=0, level=0.95, max_pixels=DEFAULT_MAX_PIXELS, per_image=false, group_by=None, boundary=false))]
#[allow(clippy::too_many_arguments)]
pub fn score<'py>(
    py: Python<'py>,
    pred_dir: PathBuf,
    gt_dir: PathBuf,
    num_classes: Option<usize>,
    class_names: Option<Vec<String>>,
    preset: Option<&str>,
    background: Option<u16>,
    background_default: bool,
    ignore_index: Option<u16>,
    label_map: Option<Vec<(u16, u16)>>,
    label_map_file: Option<PathBuf>,
    label_map_on: &str,
    label_map_strict: bool,
    reduce_zero_label: bool,
    pred_suffix: Option<String>,
    gt_suffix: Option<String>,
    allow_missing: bool,
    hidden: bool,
    jaccard: bool,
    fwb: bool,
    beta: f64,
    fwb_legacy_beta: bool,
    jobs: usize,
    bootstrap: Option<usize>,
    seed: u64,
    level: f64,
    max_pixels: u64,
    per_image: bool,
    group_by: Option<&str>,
    boundary: bool,
) -> PyResult<(Bound<'py, PyAny>, Option<String>)> {
    let resampling = options::resampling(group_by, bootstrap)?;
    let background = options::Background::from_args(background, background_default);
    let (classes, preset) =
        options::class_set(num_classes, class_names, preset, background, ignore_index)?;
    let map = options::map_source(label_map, label_map_file)?;
    let (labels, labels_config) = options::label_mapping(
        &classes,
        preset,
        map,
        label_map_on,
        label_map_strict,
        reduce_zero_label,
    )?;
    let metrics = options::metric_set(jaccard, fwb);
    let fbeta = options::fbeta_params(beta, fwb_legacy_beta)?;
    // Checked before any file is read, by the library's own rules (the
    // level also without a bootstrap: a wrong one is never silently unused).
    let checked = BootstrapOptions::new(bootstrap.unwrap_or(1), level, seed).map_err(py_err)?;
    let boot = bootstrap.map(|_| checked);
    check_dirs(&pred_dir, &gt_dir)?;
    let run = FolderRun {
        pairing: PairOptions {
            pred_suffix,
            gt_suffix,
            allow_missing,
            hidden,
        },
        eval: EvalOptions {
            metrics,
            fbeta,
            max_pixels,
            labels,
            // `--metrics …,boundary` with its default settings.
            boundary: boundary.then(affmetrics::metrics::BoundaryParams::default),
            ..EvalOptions::new(classes.clone())
        },
        labels_config,
        bootstrap: boot.map(|opts| (opts, resampling)),
        ..FolderRun::new(&pred_dir, &gt_dir, classes.clone())
    };
    let work = || -> Result<_, PyErr> {
        let paired = run.pair().map_err(py_err)?;
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(jobs)
            .build()
            .map_err(|e| PyValueError::new_err(format!("jobs={jobs}: {e}")))?;
        let mut csv = match per_image {
            true => {
                Some(LongCsvWriter::with_boundary(Vec::new(), &classes, boundary).map_err(py_err)?)
            }
            false => None,
        };
        let result = pool
            .install(|| {
                paired.evaluate(&|| {}, |rec| match csv.as_mut() {
                    Some(w) => w.write(rec),
                    None => Ok(()),
                })
            })
            .map_err(py_err)?;
        let text = match csv {
            Some(w) => {
                let bytes = w.finish().map_err(py_err)?;
                Some(String::from_utf8(bytes).map_err(|e| PyValueError::new_err(e.to_string()))?)
            }
            None => None,
        };
        Ok((result.document(), text))
    };
    // PyErr is Send: the whole run happens with the GIL released.
    let (doc, text) = guarded(py, work)??;
    Ok((to_py(py, &doc)?, text))
}

/// A label mask read from a PNG (8/16-bit gray, palette indices) or a 2-D
/// NPY file as the command line reads it, as a `uint16` array.
#[pyfunction]
#[pyo3(signature = (path, max_pixels=DEFAULT_MAX_PIXELS))]
pub fn read_mask<'py>(
    py: Python<'py>,
    path: PathBuf,
    max_pixels: u64,
) -> PyResult<Bound<'py, PyArray2<u16>>> {
    let mask = guarded(py, || {
        affmetrics::MaskReader::with_max_pixels(max_pixels).read(&path)
    })?
    .map_err(py_err)?;
    Ok(mask.into_pyarray(py))
}

/// Panics inside the engine's guard: for the test that a Rust panic is a
/// Python exception, never an abort.
#[pyfunction]
pub fn _panic_for_tests(py: Python<'_>) -> PyResult<()> {
    guarded(py, || {
        if std::hint::black_box(true) {
            panic!("deliberate test panic");
        }
    })
}
