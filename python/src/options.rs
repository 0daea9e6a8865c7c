//! Settings shared by the evaluator and `score`: classes, measures, F-beta
//! parameters and the resampling unit, from Python arguments.

use affmetrics::{ClassSet, FbetaParams, MetricSet, Preset, stats::GroupBy, stats::Resampling};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;

use crate::convert::py_err;

/// The class set from exactly one of `num_classes`, `class_names`, `preset`,
/// with the background (`None`: every class counts in the means) and ignore
/// ids, checked as `score --classes/--class-names/--preset` checks them.
pub fn class_set(
    num_classes: Option<usize>,
    class_names: Option<Vec<String>>,
    preset: Option<&str>,
    background: Option<u16>,
    ignore_index: Option<u16>,
) -> PyResult<ClassSet> {
    let given = [
        num_classes.is_some(),
        class_names.is_some(),
        preset.is_some(),
    ];
    let set = match (num_classes, class_names, preset) {
        _ if given.iter().filter(|&&g| g).count() > 1 => {
            return Err(PyValueError::new_err(
                "give one of num_classes, class_names, preset (not several)",
            ));
        }
        (Some(0), _, _) => return Err(PyValueError::new_err("num_classes must be at least 1")),
        (Some(n), _, _) => ClassSet::numbered(n).map_err(py_err)?,
        (_, Some(names), _) => ClassSet::named(names).map_err(py_err)?,
        (_, _, Some(p)) => match Preset::parse(p) {
            Some(p @ (Preset::Umd | Preset::Choc)) => ClassSet::preset(p),
            // Their conventions (no background, ignore 255, ADE20K's
            // reduce-zero-label) are the CLI's for now: refused rather than
            // scored as if they had a background 0.
            Some(_) => {
                return Err(PyValueError::new_err(format!(
                    "preset {p:?} is not in the Python package yet (its label conventions are the CLI's: affmetrics score --preset {p}); give class_names=, background=None, ignore_index=255"
                )));
            }
            None => {
                return Err(PyValueError::new_err(format!(
                    "unknown preset {p:?}: the presets are umd, choc"
                )));
            }
        },
        (None, None, None) => {
            return Err(PyValueError::new_err(
                "say which classes the masks hold: num_classes=N, class_names=[...], or preset='umd'|'choc'",
            ));
        }
    };
    set.with_background(background)
        .and_then(|s| s.with_ignore(ignore_index))
        .map_err(py_err)
}

/// The measures from `jaccard` and `fwb` flags.
pub fn metric_set(jaccard: bool, fwb: bool) -> MetricSet {
    MetricSet { jaccard, fwb }
}

/// F-beta parameters, β checked by the library (as `--beta` is).
pub fn fbeta_params(beta: f64, legacy_beta: bool) -> PyResult<FbetaParams> {
    FbetaParams::new(beta, legacy_beta).map_err(|e| PyValueError::new_err(e.to_string()))
}

/// The resampling unit of `group_by=` (`"dir:N"` or `"regex:PATTERN"`, as
/// `--group-by`; `None`: the images). A malformed spec, or `group_by`
/// without `bootstrap`, is a `ValueError`.
pub fn resampling(group_by: Option<&str>, bootstrap: Option<usize>) -> PyResult<Resampling> {
    match group_by {
        None => Ok(Resampling::Images),
        Some(_) if bootstrap.is_none() => Err(PyValueError::new_err(
            "group_by changes only what the bootstrap resamples: give bootstrap=B too",
        )),
        Some(spec) => spec
            .parse::<GroupBy>()
            .map(Resampling::Groups)
            .map_err(|e| {
                PyValueError::new_err(e.to_string().replacen("--group-by", "group_by", 1))
            }),
    }
}
