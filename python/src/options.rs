//! Settings shared by the evaluator and `score`: classes, measures, F-beta
//! parameters and the resampling unit, from Python arguments.

use std::path::PathBuf;

use affmetrics::labels::{
    Conventions, LabelConfig, LabelMap, LabelOptions, LabelOptionsError, MapSide,
};
use affmetrics::metrics::BoundaryParams;
use affmetrics::metrics::Normalize;
use affmetrics::report::Average;
use affmetrics::run::{BoundaryRequest, MeasureList, OptionError, Spelling};
use affmetrics::summary::UndefinedAs;
use affmetrics::{ClassSet, FbetaParams, LabelMapping, Preset, stats::GroupBy, stats::Resampling};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;

use crate::convert::{py_err, py_repr};

/// The background id as the caller gave it: [`Background::Default`] when
/// not given (the preset's, else 0, as `score` without `--background`),
/// [`Background::Given`] otherwise (`None`: every class counts in the means).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Background {
    /// Not given: the preset's background, else class 0.
    Default,
    /// Given (`None`: no background).
    Given(Option<u16>),
}

impl Background {
    /// From the two native arguments `background` and `background_default`.
    pub fn from_args(background: Option<u16>, default: bool) -> Self {
        match default {
            true => Self::Default,
            false => Self::Given(background),
        }
    }
}

/// The conventions of exactly one of `num_classes`, `class_names`,
/// `preset` (a preset's [`Conventions`], or those of the classes given),
/// with the background and ignore ids overridden when given, checked as
/// `score --classes/--class-names/--preset` checks them.
pub fn conventions(
    num_classes: Option<usize>,
    class_names: Option<Vec<String>>,
    preset: Option<&str>,
    background: Background,
    ignore_index: Option<u16>,
) -> PyResult<Conventions> {
    let parsed = match preset {
        None => None,
        Some(p) => Some(Preset::parse(p).ok_or_else(|| {
            PyValueError::new_err(format!(
                "unknown preset {}: the presets are umd, choc, cityscapes, ade20k",
                py_repr(p)
            ))
        })?),
    };
    let given = [
        num_classes.is_some(),
        class_names.is_some(),
        preset.is_some(),
    ];
    let conventions = match (num_classes, class_names, parsed) {
        _ if given.iter().filter(|&&g| g).count() > 1 => {
            return Err(PyValueError::new_err(
                "give one of num_classes, class_names, preset (not several)",
            ));
        }
        (Some(0), _, _) => return Err(PyValueError::new_err("num_classes must be at least 1")),
        (Some(n), _, _) => Conventions::new(ClassSet::numbered(n).map_err(py_err)?),
        (_, Some(names), _) => Conventions::new(ClassSet::named(names).map_err(py_err)?),
        (_, _, Some(p)) => p.conventions(),
        (None, None, None) => {
            return Err(PyValueError::new_err(
                "say which classes the masks hold: num_classes=N, class_names=[...], or preset='umd'|'choc'|'cityscapes'|'ade20k'",
            ));
        }
    };
    // Given ids override the preset's (or a class list's background 0 and
    // no ignore id).
    let mut set = conventions.classes;
    if let Background::Given(b) = background {
        set = set.with_background(b).map_err(py_err)?;
    }
    if let Some(i) = ignore_index {
        set = set.with_ignore(Some(i)).map_err(py_err)?;
    }
    Ok(Conventions {
        classes: set,
        labels: conventions.labels,
    })
}

/// The class names of `class_names=` (a list) or `class_names_file=` (a
/// path in the command line's `--class-names-file` formats: one name per
/// line, or a JSON list of strings for `.json`), at most one of them (and
/// not with `num_classes=` or `preset=`: `others`); the file read and
/// checked by the library, its errors naming the file.
pub fn class_names(
    names: Option<Vec<String>>,
    file: Option<PathBuf>,
    others: bool,
) -> PyResult<Option<Vec<String>>> {
    match (names, file) {
        (Some(_), Some(_)) => Err(PyValueError::new_err(
            "give class_names or class_names_file, not both",
        )),
        (None, Some(_)) if others => Err(PyValueError::new_err(
            "give one of num_classes, class_names, class_names_file, preset (not several)",
        )),
        (names, None) => Ok(names),
        (None, Some(path)) => ClassSet::read_names(&path).map(Some).map_err(py_err),
    }
}

/// An item of `mean_classes=`: a class id (an `int`), or text as an item
/// of `--mean-classes` (`"id:N"`, `"name:TEXT"`, or a bare id or name).
#[derive(Debug, Clone, FromPyObject)]
pub enum MeanClass {
    /// A class id.
    Id(u16),
    /// An item as the command line takes it.
    Text(String),
}

/// `classes` with the means over the classes `mean_classes=` names
/// (`None`: every class but the background), resolved by the library as
/// `--mean-classes` is; an ambiguous bare item is refused.
pub fn mean_classes(classes: ClassSet, items: Option<Vec<MeanClass>>) -> PyResult<ClassSet> {
    let Some(items) = items else {
        return Ok(classes);
    };
    let items: Vec<String> = items
        .into_iter()
        .map(|item| match item {
            MeanClass::Id(id) => format!("id:{id}"),
            MeanClass::Text(text) => text,
        })
        .collect();
    classes
        .with_mean_class_items(&items)
        .map_err(|e| PyValueError::new_err(format!("mean_classes: {e}")))
}

/// A label map as Python gives it: `{from: to}` pairs, or a file in the
/// command line's formats (CSV rows, or JSON).
#[derive(Debug, Clone)]
pub enum MapSource {
    /// Pairs from a dict.
    Pairs(Vec<(u16, u16)>),
    /// A file.
    File(PathBuf),
}

/// The label map of the native arguments `label_map` (a dict's pairs) and
/// `label_map_file` (a path), at most one of them.
pub fn map_source(
    pairs: Option<Vec<(u16, u16)>>,
    file: Option<PathBuf>,
) -> PyResult<Option<MapSource>> {
    match (pairs, file) {
        (Some(pairs), None) => Ok(Some(MapSource::Pairs(pairs))),
        (None, Some(path)) => Ok(Some(MapSource::File(path))),
        (None, None) => Ok(None),
        (Some(_), Some(_)) => Err(PyValueError::new_err(
            "label_map takes a dict or a path, not both",
        )),
    }
}

/// What a dict label map is recorded as in the config's `label_map.file`.
pub const DICT_MAP_FILE: &str = "<dict>";

/// The label conventions of `label_map=`, `label_map_on=`,
/// `label_map_strict=`, `reduce_zero_label=` over `base` (a preset's
/// reduce-zero-label), resolved by the library against its classes.
pub fn label_mapping(
    base: &Conventions,
    map: Option<MapSource>,
    map_on: &str,
    strict: bool,
    reduce_zero_label: bool,
) -> PyResult<(LabelMapping, Option<LabelConfig>)> {
    let map_on = match map_on {
        "gt" => MapSide::Gt,
        "pred" => MapSide::Pred,
        "both" => MapSide::Both,
        other => {
            return Err(PyValueError::new_err(format!(
                "label_map_on must be 'gt', 'pred' or 'both', not {}",
                py_repr(other)
            )));
        }
    };
    if map.is_none() && (strict || map_on != MapSide::Gt) {
        return Err(PyValueError::new_err(
            "label_map_strict= and label_map_on= say how a label map applies: give label_map= too",
        ));
    }
    let map = match map {
        None => None,
        Some(MapSource::File(path)) => {
            let m = LabelMap::read(&path, strict).map_err(py_err)?;
            Some((path, m))
        }
        Some(MapSource::Pairs(pairs)) => {
            if pairs.is_empty() {
                return Err(PyValueError::new_err("label_map: the dict lists no ids"));
            }
            let m = LabelMap::from_pairs(pairs, strict)
                .map_err(|e| PyValueError::new_err(format!("label_map: {e}")))?;
            Some((PathBuf::from(DICT_MAP_FILE), m))
        }
    };
    let opts = LabelOptions {
        reduce_zero_label: reduce_zero_label || base.labels.reduce_zero_label,
        map,
        map_on,
    };
    opts.resolve(&base.classes).map_err(|e| match e {
        LabelOptionsError::ReduceWithoutIgnore => PyValueError::new_err(
            "reduce_zero_label=True sends annotation 0 to the ignore id: give one with ignore_index= (mmseg uses 255)",
        ),
    })
}

/// The averages of `average=`: `"dataset"`, `"images"` or `"both"`, as
/// `--average` (the JSON holds the dataset values either way; `images` and
/// `both` add `mean_over_images`).
pub fn average(average: &str) -> PyResult<Average> {
    match average {
        "dataset" => Ok(Average::Dataset),
        "images" => Ok(Average::Images),
        "both" => Ok(Average::Both),
        other => Err(PyValueError::new_err(format!(
            "average must be 'dataset', 'images' or 'both', not {}",
            py_repr(other)
        ))),
    }
}

/// How `undefined_as=` counts an undefined precision or recall of a class
/// annotated or predicted somewhere: `"skip"` (left out of the means, the
/// default) or `"zero"` (as torchmetrics' `zero_division=0`), as
/// `--undefined-as`.
pub fn undefined_as(undefined_as: &str) -> PyResult<UndefinedAs> {
    match undefined_as {
        "skip" => Ok(UndefinedAs::Skip),
        "zero" => Ok(UndefinedAs::Zero),
        other => Err(PyValueError::new_err(format!(
            "undefined_as must be 'skip' or 'zero', not {}",
            py_repr(other)
        ))),
    }
}

/// The scaling of `normalize=`: `None` (counts), `"gt"` (rows sum to 1)
/// or `"pred"` (columns sum to 1), as `--confusion-normalize`.
pub fn normalize(normalize: Option<&str>) -> PyResult<Normalize> {
    match normalize {
        None | Some("none") => Ok(Normalize::None),
        Some("gt") => Ok(Normalize::Gt),
        Some("pred") => Ok(Normalize::Pred),
        Some(other) => Err(PyValueError::new_err(format!(
            "normalize must be None, 'gt' or 'pred', not {}",
            py_repr(other)
        ))),
    }
}

/// An [`OptionError`] as the `ValueError` naming the Python keywords.
pub fn option_err(e: OptionError) -> PyErr {
    PyValueError::new_err(e.message(Spelling::Keywords))
}

/// The boundary keywords as the library's [`BoundaryRequest`] (`asked`:
/// `boundary` is among the measures), what `score()` hands its run.
pub fn boundary_request(
    asked: bool,
    ratio: Option<f64>,
    px: Option<u32>,
    spacing: Option<Vec<f64>>,
    bf_tolerance: Option<f64>,
) -> BoundaryRequest {
    BoundaryRequest {
        asked,
        ratio,
        px,
        spacing,
        bf_tolerance,
    }
}

/// The boundary settings of those keywords (`None`: not computed),
/// checked by the library as `score()`'s run checks them: a setting
/// without `boundary` among the measures, both widths, a value out of its
/// domain, or a setting Boundary IoU alone (`iou_only`) does not read is a
/// `ValueError` naming the keyword.
pub fn boundary_params(
    request: &BoundaryRequest,
    iou_only: bool,
) -> PyResult<Option<BoundaryParams>> {
    request.params_for(iou_only).map_err(option_err)
}

/// The measures of `metrics=` (a list of `--metrics`' names; `None`:
/// `["all"]`), read by the library's one vocabulary: an unknown name is a
/// `ValueError` naming it and the choices.
pub fn measure_list(metrics: Option<Vec<String>>) -> PyResult<MeasureList> {
    let names = metrics.unwrap_or_else(|| vec!["all".to_string()]);
    MeasureList::parse(&names).map_err(option_err)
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
            .map_err(py_err),
    }
}
