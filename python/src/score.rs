//! `score`, the whole-folder evaluation of `affmetrics score`: the options
//! resolved by the library's [`RunRequest`] (the same checks and the same
//! run as the command's), and the output files written as the command
//! writes them: checked against every input before any work, streamed into
//! temporary files, and committed together (all or none) once everything
//! succeeded.

use std::io::Write;
use std::path::{Path, PathBuf};

use affmetrics::io::{AtomicFile, DEFAULT_MAX_PIXELS, commit_all};
use affmetrics::labels::Conventions;
use affmetrics::metrics::Normalize;
use affmetrics::per_image::{LegacyCsvWriter, LongCsvWriter};
use affmetrics::report::Average;
use affmetrics::run::{ConfusionForm, OptionError};
use affmetrics::stats::{BinEdges, GroupBy};
use affmetrics::summary::UndefinedAs;
use affmetrics::{BootstrapOptions, ClassSet, PairOptions, RunRequest, RunResult};
use pyo3::exceptions::{PyFileNotFoundError, PyValueError};
use pyo3::prelude::*;

use crate::convert::{guarded, py_err, to_py};
use crate::options::{self, option_err};

/// `pred_dir` and `gt_dir` are directories, or a `FileNotFoundError` names
/// the argument.
fn check_dirs(pred_dir: &Path, gt_dir: &Path) -> PyResult<()> {
    for (name, dir) in [("pred_dir", pred_dir), ("gt_dir", gt_dir)] {
        if !dir.is_dir() {
            return Err(PyFileNotFoundError::new_err(format!(
                "{name}: {} is not a directory",
                dir.display()
            )));
        }
    }
    Ok(())
}

/// One of the string `choices` of keyword `name`, by position.
fn choice(name: &str, value: &str, choices: &[&str]) -> PyResult<usize> {
    choices.iter().position(|c| *c == value).ok_or_else(|| {
        let listed: Vec<String> = choices.iter().map(|c| format!("{c:?}")).collect();
        PyValueError::new_err(format!(
            "{name} must be one of {}, not {value:?}",
            listed.join(", ")
        ))
    })
}

/// The class set of the class keywords: `class_names_file` is read here
/// (one name a line, or a JSON list) and counts as one of the four ways
/// to give the classes; `mean_classes` items are ids or names.
fn conventions(c: ClassKeywords, background: options::Background) -> PyResult<Conventions> {
    let others = c.num_classes.is_some() || c.preset.is_some();
    let names = options::class_names(c.class_names, c.class_names_file, others)?;
    let mut conventions = options::conventions(
        c.num_classes,
        names,
        c.preset.as_deref(),
        background,
        c.ignore_index,
    )?;
    let items = c
        .mean_classes
        .map(|items| items.into_iter().map(options::MeanClass::Text).collect());
    conventions.classes = options::mean_classes(conventions.classes, items)?;
    Ok(conventions)
}

/// The class keywords of `score`.
struct ClassKeywords {
    num_classes: Option<usize>,
    class_names: Option<Vec<String>>,
    class_names_file: Option<PathBuf>,
    preset: Option<String>,
    ignore_index: Option<u16>,
    mean_classes: Option<Vec<String>>,
}

/// The files a run writes (each `None` when not asked for).
#[derive(Default)]
struct OutputFiles {
    per_image: Option<PathBuf>,
    per_image_legacy: Option<PathBuf>,
    save_state: Option<PathBuf>,
    bins_csv: Option<PathBuf>,
    confusion: Option<PathBuf>,
}

impl OutputFiles {
    /// The paths given, with their keywords.
    fn named(&self) -> Vec<(&'static str, &Path)> {
        [
            ("per_image", &self.per_image),
            ("per_image_legacy", &self.per_image_legacy),
            ("save_state", &self.save_state),
            ("bins_csv", &self.bins_csv),
            ("confusion", &self.confusion),
        ]
        .into_iter()
        .filter_map(|(k, p)| p.as_deref().map(|p| (k, p)))
        .collect()
    }

    /// Checks every output before any work: no `-` (standard output is the
    /// command line's), and none onto, or inside, what the run reads.
    fn check(&self, inputs: &[&Path]) -> PyResult<()> {
        let named = self.named();
        if let Some((k, _)) = named.iter().find(|(_, p)| p.as_os_str() == "-") {
            return Err(PyValueError::new_err(format!(
                "{k}='-': score() writes files, not standard output: give a file name"
            )));
        }
        let paths: Vec<&Path> = named.iter().map(|(_, p)| *p).collect();
        affmetrics::io::check_outputs(&paths, inputs).map_err(py_err)
    }
}

/// A file written whole: `bytes` into a temporary file beside `path`.
fn file_of(path: &Path, bytes: &[u8]) -> affmetrics::Result<AtomicFile> {
    let mut f = AtomicFile::create(path)?;
    f.write_all(bytes)
        .map_err(|e| affmetrics::Error::io(path, e))?;
    Ok(f)
}

/// The run's per-image writers: the tidy CSV (a file, or text for the
/// returned rows) and the legacy layout.
struct PerImage {
    file: Option<LongCsvWriter<AtomicFile>>,
    text: Option<LongCsvWriter<Vec<u8>>>,
    legacy: Option<LegacyCsvWriter<AtomicFile>>,
}

impl PerImage {
    fn new(
        out: &OutputFiles,
        rows: bool,
        classes: &ClassSet,
        boundary: bool,
    ) -> affmetrics::Result<Self> {
        Ok(Self {
            file: match &out.per_image {
                Some(p) => Some(LongCsvWriter::with_boundary(
                    AtomicFile::create(p)?,
                    classes,
                    boundary,
                )?),
                None => None,
            },
            text: match rows {
                true => Some(LongCsvWriter::with_boundary(Vec::new(), classes, boundary)?),
                false => None,
            },
            legacy: match &out.per_image_legacy {
                Some(p) => Some(LegacyCsvWriter::new(AtomicFile::create(p)?, classes)?),
                None => None,
            },
        })
    }

    fn write(&mut self, rec: &affmetrics::ImageRecord) -> affmetrics::Result<()> {
        if let Some(w) = self.file.as_mut() {
            w.write(rec)?;
        }
        if let Some(w) = self.text.as_mut() {
            w.write(rec)?;
        }
        if let Some(w) = self.legacy.as_mut() {
            w.write(rec)?;
        }
        Ok(())
    }
}

/// The documents of the finished run, every file ready to commit, and
/// the per-image text when the rows are returned.
fn finish(
    per_image: PerImage,
    out: &OutputFiles,
    result: &RunResult,
    classes: &ClassSet,
    normalize: Normalize,
) -> affmetrics::Result<(Vec<AtomicFile>, Option<String>)> {
    let mut files = Vec::new();
    if let Some(w) = per_image.file {
        files.push(w.finish()?);
    }
    if let Some(w) = per_image.legacy {
        files.push(w.finish()?);
    }
    if let (Some(p), Some(b)) = (&out.bins_csv, &result.bins) {
        files.push(file_of(p, affmetrics::report::bins_csv(b).as_bytes())?);
    }
    if let (Some(p), Some(state)) = (&out.save_state, &result.state) {
        let text =
            serde_json::to_string(state).map_err(|e| affmetrics::Error::Config(e.to_string()))?;
        files.push(file_of(p, text.as_bytes())?);
    }
    if let (Some(p), Some(m)) = (&out.confusion, result.accumulator.matrix()) {
        // The form was checked before the run.
        let form = ConfusionForm::of_path(p).unwrap_or(ConfusionForm::Csv);
        files.push(file_of(p, form.render(m, classes, normalize).as_bytes())?);
    }
    let text = match per_image.text {
        Some(w) => Some(
            String::from_utf8(w.finish()?).map_err(|e| affmetrics::Error::Config(e.to_string()))?,
        ),
        None => None,
    };
    Ok((files, text))
}

/// Scores two folders as `affmetrics score PRED GT --json` does (pairing,
/// reading, the engine, the bootstrap, every option's checks); writes the
/// files asked for, all or none; returns the summary document and, when
/// `per_image_rows`, the tidy per-image CSV text.
#[pyfunction]
#[pyo3(signature = (pred_dir, gt_dir, num_classes=None, class_names=None, class_names_file=None, preset=None, background=None, background_default=true, ignore_index=None, mean_classes=None, label_map=None, label_map_file=None, label_map_on="gt", label_map_strict=false, reduce_zero_label=false, pred_suffix=None, gt_suffix=None, allow_missing=false, hidden=false, metrics=None, boundary_ratio=None, boundary_px=None, spacing=None, bf_tolerance=None, beta=1.0, fwb_legacy_beta=false, jobs=0, bootstrap=None, seed=0, level=0.95, max_pixels=DEFAULT_MAX_PIXELS, per_image_rows=false, per_image=None, per_image_legacy=None, shard=None, save_state=None, group_by=None, occupancy_bins=None, object_classes=None, bins_csv=None, worst=None, average="dataset", undefined_as="skip", confusion=None, confusion_normalize="none"))]
#[allow(clippy::too_many_arguments)]
pub fn score<'py>(
    py: Python<'py>,
    pred_dir: PathBuf,
    gt_dir: PathBuf,
    num_classes: Option<usize>,
    class_names: Option<Vec<String>>,
    class_names_file: Option<PathBuf>,
    preset: Option<String>,
    background: Option<u16>,
    background_default: bool,
    ignore_index: Option<u16>,
    mean_classes: Option<Vec<String>>,
    label_map: Option<Vec<(u16, u16)>>,
    label_map_file: Option<PathBuf>,
    label_map_on: &str,
    label_map_strict: bool,
    reduce_zero_label: bool,
    pred_suffix: Option<String>,
    gt_suffix: Option<String>,
    allow_missing: bool,
    hidden: bool,
    metrics: Option<Vec<String>>,
    boundary_ratio: Option<f64>,
    boundary_px: Option<u32>,
    spacing: Option<Vec<f64>>,
    bf_tolerance: Option<f64>,
    beta: f64,
    fwb_legacy_beta: bool,
    jobs: usize,
    bootstrap: Option<usize>,
    seed: u64,
    level: f64,
    max_pixels: u64,
    per_image_rows: bool,
    per_image: Option<PathBuf>,
    per_image_legacy: Option<PathBuf>,
    shard: Option<&str>,
    save_state: Option<PathBuf>,
    group_by: Option<&str>,
    occupancy_bins: Option<&str>,
    object_classes: Option<Vec<u16>>,
    bins_csv: Option<PathBuf>,
    worst: Option<usize>,
    average: &str,
    undefined_as: &str,
    confusion: Option<PathBuf>,
    confusion_normalize: &str,
) -> PyResult<(Bound<'py, PyAny>, Option<String>)> {
    let measures = options::measure_list(metrics)?;
    let background = options::Background::from_args(background, background_default);
    let inputs_read: Vec<PathBuf> = [
        Some(pred_dir.clone()),
        Some(gt_dir.clone()),
        class_names_file.clone(),
        label_map_file.clone(),
    ]
    .into_iter()
    .flatten()
    .collect();
    let class_keywords = ClassKeywords {
        num_classes,
        class_names,
        class_names_file,
        preset,
        ignore_index,
        mean_classes,
    };
    let conventions = conventions(class_keywords, background)?;
    let map = options::map_source(label_map, label_map_file)?;
    let labels = options::label_mapping(
        &conventions,
        map,
        label_map_on,
        label_map_strict,
        reduce_zero_label,
    )?;
    let classes = conventions.classes;
    // Checked before any file is read, by the library's own rules (the
    // level also without a bootstrap: a wrong one is never silently unused).
    let checked = BootstrapOptions::new(bootstrap.unwrap_or(1), level, seed).map_err(py_err)?;
    let shard = match shard {
        Some(s) => Some(
            s.parse()
                .map_err(|e: String| option_err(OptionError::Refused("shard", e)))?,
        ),
        None => None,
    };
    let group_by = match group_by {
        // The library's error, in Python terms (group_by='dir:x').
        Some(s) => Some(s.parse::<GroupBy>().map_err(py_err)?),
        None => None,
    };
    let occupancy_bins = match occupancy_bins {
        Some(s) => Some(
            BinEdges::parse(s)
                .map_err(|e| option_err(OptionError::Refused("occupancy_bins", e.to_string())))?,
        ),
        None => None,
    };
    let average = [Average::Dataset, Average::Images, Average::Both]
        [choice("average", average, &["dataset", "images", "both"])?];
    let undefined_as = [UndefinedAs::Skip, UndefinedAs::Zero]
        [choice("undefined_as", undefined_as, &["skip", "zero"])?];
    let normalize = [Normalize::None, Normalize::Gt, Normalize::Pred][choice(
        "confusion_normalize",
        confusion_normalize,
        &["none", "gt", "pred"],
    )?];
    if normalize != Normalize::None && confusion.is_none() {
        return Err(PyValueError::new_err(
            "confusion_normalize scales the written matrix: give confusion='matrix.csv' too",
        ));
    }
    if let Some(p) = &confusion {
        ConfusionForm::of_path(p).map_err(option_err)?;
    }
    let out = OutputFiles {
        per_image,
        per_image_legacy,
        save_state,
        bins_csv,
        confusion,
    };
    let request = RunRequest {
        pairing: PairOptions {
            pred_suffix,
            gt_suffix,
            allow_missing,
            hidden,
        },
        metrics: measures.metrics,
        fbeta: options::fbeta_params(beta, fwb_legacy_beta)?,
        boundary_iou_only: measures.boundary_iou_only,
        boundary: options::boundary_request(
            measures.boundary,
            boundary_ratio,
            boundary_px,
            spacing,
            bf_tolerance,
        ),
        max_pixels,
        labels,
        average,
        undefined_as,
        confusion: out.confusion.is_some(),
        save_state: out.save_state.is_some(),
        shard,
        bootstrap: bootstrap.map(|_| checked),
        group_by,
        occupancy_bins,
        object_classes,
        bins_csv: out.bins_csv.is_some(),
        worst,
        ..RunRequest::new(&pred_dir, &gt_dir, classes.clone())
    };
    let run = request.folder_run().map_err(option_err)?;
    check_dirs(&pred_dir, &gt_dir)?;
    let inputs: Vec<&Path> = inputs_read.iter().map(PathBuf::as_path).collect();
    out.check(&inputs)?;
    let with_boundary = run.eval.boundary.is_some();
    let work = || -> Result<_, PyErr> {
        let paired = run.pair().map_err(py_err)?;
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(jobs)
            .build()
            .map_err(|e| PyValueError::new_err(format!("jobs={jobs}: {e}")))?;
        let mut writers =
            PerImage::new(&out, per_image_rows, &classes, with_boundary).map_err(py_err)?;
        let result = pool
            .install(|| paired.evaluate(&|| {}, |rec| writers.write(rec)))
            .map_err(py_err)?;
        let (files, text) = finish(writers, &out, &result, &classes, normalize).map_err(py_err)?;
        // Everything computed: every file lands, or none.
        commit_all(files).map_err(py_err)?;
        Ok((result.document(), text))
    };
    // PyErr is Send: the whole run happens with the GIL released.
    let (doc, text) = guarded(py, work)??;
    Ok((to_py(py, &doc)?, text))
}
