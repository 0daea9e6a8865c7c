//! `affmetrics.sod.Evaluator`'s engine: soft maps in, PySODMetrics'
//! measures out (the crate's `affmetrics::sod`), the GIL released while
//! measuring.

use affmetrics::sod::{
    SodAccumulator, SodOptions, SodScores, SodScratch, gt_foreground, measure_levels, measure_soft,
};
use ndarray::{Array2, ArrayD, ArrayViewD, Axis, Ix2};
use numpy::PyReadonlyArrayDyn;
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::PyBytes;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};

use crate::convert::{guarded, py_repr, py_shape};

const PICKLE_FORMAT: &str = "affmetrics-python-sod-evaluator";
const PICKLE_VERSION: u32 = 1;

/// The pickled form.
#[derive(Serialize, Deserialize)]
struct Pickled {
    format: String,
    version: u32,
    options: SodOptions,
    accumulator: SodAccumulator,
}

/// The accumulating soft-map evaluator (wrapped by `affmetrics.sod.Evaluator`).
#[pyclass(module = "affmetrics._affmetrics", name = "_SodEvaluator")]
pub struct PySodEvaluator {
    opts: SodOptions,
    acc: SodAccumulator,
    scratch: SodScratch,
}

/// A prediction as values in `[0, 1]`: `uint8` / 255, `uint16` / 65535,
/// `bool` as 0/1, floats as given (checked).
fn prediction(obj: &Bound<'_, PyAny>) -> PyResult<Prediction> {
    // Integer maps stay integer levels: the library measures them from their
    // counts per level, as the command line measures PNGs.
    if let Ok(a) = obj.extract::<PyReadonlyArrayDyn<'_, u8>>() {
        return Ok(Prediction::Levels(a.as_array().mapv(u16::from), 255));
    }
    if let Ok(a) = obj.extract::<PyReadonlyArrayDyn<'_, u16>>() {
        return Ok(Prediction::Levels(a.as_array().to_owned(), 65535));
    }
    if let Ok(a) = obj.extract::<PyReadonlyArrayDyn<'_, bool>>() {
        return Ok(Prediction::Levels(a.as_array().mapv(u16::from), 1));
    }
    let floats = if let Ok(a) = obj.extract::<PyReadonlyArrayDyn<'_, f64>>() {
        a.as_array().to_owned()
    } else if let Ok(a) = obj.extract::<PyReadonlyArrayDyn<'_, f32>>() {
        a.as_array().mapv(f64::from)
    } else {
        return Err(PyValueError::new_err(
            "the prediction must be a uint8 (0..255), uint16 (0..65535), bool or float (0..1) array",
        ));
    };
    if let Some((i, v)) = floats
        .iter()
        .enumerate()
        .find(|(_, v)| !(0.0..=1.0).contains(*v))
    {
        return Err(PyValueError::new_err(format!(
            "the prediction holds {v} (flat index {i}): a float prediction must lie in [0, 1] \
             (apply the sigmoid first; NaN is not a score)"
        )));
    }
    Ok(Prediction::Floats(floats))
}

/// A prediction as given: integer levels over their maximum (uint8 over
/// 255, uint16 over 65535, bool over 1), or a float map in [0, 1].
enum Prediction {
    Levels(ArrayD<u16>, u16),
    Floats(ArrayD<f64>),
}

impl Prediction {
    fn shape(&self) -> &[usize] {
        match self {
            Prediction::Levels(a, _) => a.shape(),
            Prediction::Floats(a) => a.shape(),
        }
    }

    fn ndim(&self) -> usize {
        self.shape().len()
    }

    /// Pair `i` of a batch (`None`: the whole (H, W) array).
    fn view(&self, i: Option<usize>) -> PredictionView<'_> {
        match (self, i) {
            (Prediction::Levels(a, m), None) => PredictionView::Levels(a.view(), *m),
            (Prediction::Levels(a, m), Some(i)) => {
                PredictionView::Levels(a.index_axis(Axis(0), i), *m)
            }
            (Prediction::Floats(a), None) => PredictionView::Floats(a.view()),
            (Prediction::Floats(a), Some(i)) => PredictionView::Floats(a.index_axis(Axis(0), i)),
        }
    }
}

/// One pair's prediction, borrowed.
enum PredictionView<'a> {
    Levels(ArrayViewD<'a, u16>, u16),
    Floats(ArrayViewD<'a, f64>),
}

/// An annotation's foreground: `bool` as given, `uint8`/`uint16` above the
/// threshold on the 8-bit scale, floats above `threshold / 255`.
fn annotation(obj: &Bound<'_, PyAny>, threshold: u8) -> PyResult<ArrayD<bool>> {
    if let Ok(a) = obj.extract::<PyReadonlyArrayDyn<'_, bool>>() {
        return Ok(a.as_array().to_owned());
    }
    if let Ok(a) = obj.extract::<PyReadonlyArrayDyn<'_, u8>>() {
        // `gt_foreground` at 8 bits (v · 255 > t · 255), in one pass
        // without widening the array first.
        return Ok(a.as_array().mapv(|v| v > threshold));
    }
    if let Ok(a) = obj.extract::<PyReadonlyArrayDyn<'_, u16>>() {
        return Ok(gt_foreground(a.as_array(), u16::MAX, threshold));
    }
    let t = f64::from(threshold) / 255.0;
    if let Ok(a) = obj.extract::<PyReadonlyArrayDyn<'_, f64>>() {
        return finite(a.as_array().mapv(|v| v), t);
    }
    if let Ok(a) = obj.extract::<PyReadonlyArrayDyn<'_, f32>>() {
        return finite(a.as_array().mapv(f64::from), t);
    }
    Err(PyValueError::new_err(
        "the annotation must be a bool, uint8, uint16 or float array",
    ))
}

fn finite(a: ArrayD<f64>, t: f64) -> PyResult<ArrayD<bool>> {
    if let Some(v) = a.iter().find(|v| !v.is_finite()) {
        return Err(PyValueError::new_err(format!(
            "the annotation holds {v}: it must be finite"
        )));
    }
    Ok(a.mapv(|v| v > t))
}

/// Measures one prepared pair.
fn measure(
    pred: PredictionView<'_>,
    gt: ArrayViewD<'_, bool>,
    opts: &SodOptions,
    scratch: &mut SodScratch,
) -> Result<SodScores, String> {
    let g = gt.into_dimensionality::<Ix2>().map_err(|e| e.to_string())?;
    if g.is_empty() {
        return Err("the arrays have no pixel".into());
    }
    match pred {
        PredictionView::Levels(p, max) => {
            let p = p.into_dimensionality::<Ix2>().map_err(|e| e.to_string())?;
            measure_levels(p, max, g, opts, scratch).map_err(|e| e.to_string())
        }
        PredictionView::Floats(p) => {
            let p = p.into_dimensionality::<Ix2>().map_err(|e| e.to_string())?;
            let p: Array2<f64> = if opts.normalize {
                affmetrics::sod::normalize_prediction(p)
            } else {
                p.to_owned()
            };
            measure_soft(p.view(), g, opts, scratch).map_err(|e| e.to_string())
        }
    }
}

#[pymethods]
impl PySodEvaluator {
    /// See `affmetrics.sod.Evaluator`.
    #[new]
    #[pyo3(signature = (gt_threshold=128, normalize=true, wfm_skip_empty=false))]
    fn new(gt_threshold: u8, normalize: bool, wfm_skip_empty: bool) -> Self {
        Self {
            opts: SodOptions {
                gt_threshold,
                normalize,
                wfm_skip_empty,
                ..SodOptions::default()
            },
            acc: SodAccumulator::new(),
            scratch: SodScratch::default(),
        }
    }

    /// Measures one (H, W) pair or a (N, H, W) batch (in parallel) and adds
    /// it; nothing is added when a pair of the call is invalid. `normalize`
    /// overrides the evaluator's setting for this call.
    #[pyo3(signature = (pred, gt, normalize=None))]
    fn step(
        &mut self,
        py: Python<'_>,
        pred: &Bound<'_, PyAny>,
        gt: &Bound<'_, PyAny>,
        normalize: Option<bool>,
    ) -> PyResult<()> {
        let p = prediction(pred)?;
        let g = annotation(gt, self.opts.gt_threshold)?;
        if p.shape() != g.shape() {
            return Err(PyValueError::new_err(format!(
                "shape mismatch: the prediction has shape {} but the annotation {}",
                py_shape(p.shape()),
                py_shape(g.shape())
            )));
        }
        let mut opts = self.opts;
        opts.normalize = normalize.unwrap_or(opts.normalize);
        let scores: Vec<SodScores> = match p.ndim() {
            2 => {
                let scratch = &mut self.scratch;
                vec![
                    guarded(py, || measure(p.view(None), g.view(), &opts, scratch))?
                        .map_err(PyValueError::new_err)?,
                ]
            }
            3 => {
                let n = p.shape()[0];
                let results: Vec<Result<SodScores, String>> = guarded(py, || {
                    (0..n)
                        .into_par_iter()
                        .map_init(SodScratch::default, |scratch, i| {
                            measure(p.view(Some(i)), g.index_axis(Axis(0), i), &opts, scratch)
                        })
                        .collect()
                })?;
                let mut out = Vec::with_capacity(n);
                for (i, r) in results.into_iter().enumerate() {
                    out.push(r.map_err(|e| PyValueError::new_err(format!("batch item {i}: {e}")))?);
                }
                out
            }
            d => {
                return Err(PyValueError::new_err(format!(
                    "expected an (H, W) pair or an (N, H, W) batch, got {d} dimensions"
                )));
            }
        };
        for s in &scores {
            self.acc
                .add(s, &self.opts)
                .map_err(|e| PyValueError::new_err(e.to_string()))?;
        }
        Ok(())
    }

    /// Images added.
    fn images(&self) -> u64 {
        self.acc.images()
    }

    /// The summary (with the mean curves by threshold) as JSON, or `None`
    /// before the first image.
    fn summary_json(&self) -> PyResult<Option<String>> {
        self.acc
            .finish(&self.opts)
            .map(|s| serde_json::to_string(&s).map_err(|e| PyValueError::new_err(e.to_string())))
            .transpose()
    }

    /// The options as JSON (the `config` of `compute()`).
    fn options_json(&self) -> PyResult<String> {
        serde_json::to_string(&self.opts).map_err(|e| PyValueError::new_err(e.to_string()))
    }

    /// Adds everything `other` holds (exact); the options must agree.
    fn merge(&mut self, other: &PySodEvaluator) -> PyResult<()> {
        if other.opts != self.opts {
            return Err(PyValueError::new_err(
                "cannot merge evaluators with different options (gt_threshold, normalize, wfm_empty_gt)",
            ));
        }
        self.acc
            .checked_merge(&other.acc)
            .ok_or_else(|| PyValueError::new_err("the sums cannot be merged (a corrupt state)"))
    }

    /// The state as bytes (JSON), for pickling.
    fn state<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyBytes>> {
        let p = Pickled {
            format: PICKLE_FORMAT.into(),
            version: PICKLE_VERSION,
            options: self.opts,
            accumulator: self.acc.clone(),
        };
        let bytes = serde_json::to_vec(&p).map_err(|e| PyValueError::new_err(e.to_string()))?;
        Ok(PyBytes::new(py, &bytes))
    }

    /// An evaluator from `state()` bytes.
    #[staticmethod]
    fn from_state(data: &[u8]) -> PyResult<Self> {
        let bad = |e: String| {
            PyValueError::new_err(format!("not an affmetrics sod evaluator state: {e}"))
        };
        let p: Pickled = serde_json::from_slice(data).map_err(|e| bad(e.to_string()))?;
        if p.format != PICKLE_FORMAT || p.version != PICKLE_VERSION {
            return Err(bad(format!(
                "format {} version {}",
                py_repr(&p.format),
                p.version
            )));
        }
        if !p.accumulator.is_well_formed() {
            return Err(bad("the sums are malformed".into()));
        }
        Ok(Self {
            opts: p.options,
            acc: p.accumulator,
            scratch: SodScratch::default(),
        })
    }
}
