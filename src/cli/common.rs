//! Pieces shared by the subcommands: class options, output files, thread
//! pools, progress bars, and the error type that maps to exit codes.

use std::io::IsTerminal;
use std::path::{Path, PathBuf};

use clap::{Args, ValueEnum};
use indicatif::{ProgressBar, ProgressStyle};

use affmetrics::metrics::{BfTolerance, BoundaryParams, BoundaryWidth, FbetaParams};
use affmetrics::report::Format;
use affmetrics::summary::MetricSet;
use affmetrics::{ClassSet, Preset};

pub use super::signals::check_interrupt;
use super::signals::interrupt_exit_code;

pub use super::paths::{
    OutputSink, Outputs, Overlap, check_inputs_exist, check_outputs, input_reach, is_stdout,
    json_file, overlap, resolved, split_outputs,
};

/// An error of the command line, with the exit code it maps to.
#[derive(Debug)]
pub enum CliError {
    /// Bad input data or a failed read/write: exit code 1.
    Data(anyhow::Error),
    /// Arguments that do not fit together: exit code 2.
    Usage(String),
}

impl CliError {
    /// The process exit code.
    pub fn exit_code(&self) -> u8 {
        match self {
            CliError::Data(e)
                if matches!(
                    e.downcast_ref::<affmetrics::Error>(),
                    Some(affmetrics::Error::Interrupted)
                ) =>
            {
                interrupt_exit_code()
            }
            CliError::Data(_) => 1,
            CliError::Usage(_) => 2,
        }
    }
}

impl std::fmt::Display for CliError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            // Library errors say everything in their own message (path and
            // cause), so the chain of sources is not repeated.
            CliError::Data(e) => write!(f, "{e}"),
            CliError::Usage(s) => write!(f, "{s}"),
        }
    }
}

impl From<affmetrics::Error> for CliError {
    fn from(e: affmetrics::Error) -> Self {
        CliError::Data(e.into())
    }
}

impl From<anyhow::Error> for CliError {
    fn from(e: anyhow::Error) -> Self {
        CliError::Data(e)
    }
}

/// A usage error.
pub fn usage(msg: impl Into<String>) -> CliError {
    CliError::Usage(msg.into())
}

/// Output formats on stdout.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum FormatArg {
    /// Aligned text table, percent with two decimals.
    Table,
    /// Markdown table, percent with two decimals.
    Markdown,
    /// CSV with fractions at full precision.
    Csv,
    /// The JSON summary document.
    Json,
}

impl From<FormatArg> for Format {
    fn from(f: FormatArg) -> Self {
        match f {
            FormatArg::Table => Format::Table,
            FormatArg::Markdown => Format::Markdown,
            FormatArg::Csv => Format::Csv,
            FormatArg::Json => Format::Json,
        }
    }
}

/// A dataset-level measure, by the names users type (`iou` and `miou` are
/// the Jaccard index, `fbw` and `wfm` the weighted F-beta, as other
/// evaluators call them).
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum MeasureArg {
    /// Jaccard index (IoU).
    #[value(alias = "iou", alias = "miou", alias = "j")]
    Jaccard,
    /// Precision.
    #[value(alias = "p")]
    Precision,
    /// Recall.
    #[value(alias = "r")]
    Recall,
    /// Dice (F1).
    #[value(alias = "f1")]
    Dice,
    /// Weighted F-beta.
    #[value(alias = "fbw", alias = "wfm", alias = "fbeta", alias = "wfb")]
    Fwb,
}

/// A measure a sweep tabulates and `plot sweep` draws against scale.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum CurveArg {
    /// Jaccard index (IoU).
    #[value(alias = "iou", alias = "miou", alias = "j")]
    Jaccard,
    /// Precision.
    #[value(alias = "p")]
    Precision,
    /// Recall.
    #[value(alias = "r")]
    Recall,
    /// Dice (F1).
    #[value(alias = "f1")]
    Dice,
    /// Weighted F-beta.
    #[value(alias = "fbeta", alias = "wfb", alias = "fbw", alias = "wfm")]
    Fwb,
    /// Boundary IoU (needs boundary in --metrics).
    #[value(name = "boundary-iou", alias = "biou", alias = "boundary_iou")]
    BoundaryIou,
    /// Boundary F-score (needs boundary in --metrics).
    #[value(alias = "boundary-f")]
    Bf,
}

impl From<CurveArg> for affmetrics::sweep::CurveMeasure {
    fn from(m: CurveArg) -> Self {
        use affmetrics::summary::Metric;
        use affmetrics::sweep::CurveMeasure;
        match m {
            CurveArg::Jaccard => CurveMeasure::Measure(Metric::Jaccard),
            CurveArg::Precision => CurveMeasure::Measure(Metric::Precision),
            CurveArg::Recall => CurveMeasure::Measure(Metric::Recall),
            CurveArg::Dice => CurveMeasure::Measure(Metric::Dice),
            CurveArg::Fwb => CurveMeasure::Measure(Metric::Fwb),
            CurveArg::BoundaryIou => CurveMeasure::BoundaryIou,
            CurveArg::Bf => CurveMeasure::BoundaryF,
        }
    }
}

impl From<MeasureArg> for affmetrics::summary::Metric {
    fn from(m: MeasureArg) -> Self {
        use affmetrics::summary::Metric;
        match m {
            MeasureArg::Jaccard => Metric::Jaccard,
            MeasureArg::Precision => Metric::Precision,
            MeasureArg::Recall => Metric::Recall,
            MeasureArg::Dice => Metric::Dice,
            MeasureArg::Fwb => Metric::Fwb,
        }
    }
}

/// Preset class sets, each with its dataset's conventions.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum PresetArg {
    /// UMD: 8 classes (background, grasp, cut, scoop, contain, pound,
    /// support, wrap-grasp); background 0 left out of the mean; no ignore id.
    Umd,
    /// CHOC-AFF / hand-occluded sets: 4 classes (background, graspable,
    /// contain, arm); background 0 left out of the mean; no ignore id.
    Choc,
    /// Cityscapes: the 19 train ids (road … bicycle); ignore 255; no
    /// background: every class, road included, counts in the mean. Masks
    /// hold train ids (`*_labelTrainIds.png`); annotations in label ids need
    /// `--label-map` (it rewrites annotations only, by default); add
    /// `--label-map-on both` when the predictions are in label ids too, as
    /// cityscapesScripts expects them (see docs/metrics.md).
    Cityscapes,
    /// ADE20K: 150 classes (wall … flag); reduce-zero-label (annotation 0
    /// becomes the ignore id 255, every other id − 1, as mmseg reads
    /// ADE20K; predictions are taken as already in 0..=149); no background.
    Ade20k,
}

impl From<PresetArg> for Preset {
    fn from(p: PresetArg) -> Self {
        match p {
            PresetArg::Umd => Preset::Umd,
            PresetArg::Choc => Preset::Choc,
            PresetArg::Cityscapes => Preset::Cityscapes,
            PresetArg::Ade20k => Preset::Ade20k,
        }
    }
}

/// How the classes are given (at most one of the four).
#[derive(Debug, Clone, Args)]
#[group(required = false, multiple = false)]
pub struct ClassChoice {
    /// Number of classes (ids 0..N-1, named class0, class1, …).
    #[arg(long, value_name = "N")]
    pub classes: Option<usize>,
    /// Comma-separated class names in id order (the count is implied).
    #[arg(long, value_name = "A,B,C", value_delimiter = ',')]
    pub class_names: Option<Vec<String>>,
    /// Class names in id order from FILE: one name per line, or a JSON
    /// list of strings (`.json`).
    #[arg(long, value_name = "FILE")]
    pub class_names_file: Option<PathBuf>,
    /// A preset: the classes of a dataset and its conventions (background,
    /// ignore id, reduce-zero-label); explicit options override them.
    #[arg(long, value_enum)]
    pub preset: Option<PresetArg>,
}

/// Class options shared by the commands that read label masks.
#[derive(Debug, Clone, Args)]
pub struct ClassArgs {
    #[command(flatten)]
    pub choice: ClassChoice,
    /// The background class id, left out of means and of the default table
    /// rows; `none` makes every class count. Default: 0, or the preset's
    /// (none for cityscapes and ade20k).
    #[arg(long, value_name = "ID|none")]
    pub background: Option<String>,
    /// Annotation pixels with this id count in no measure (e.g. 255). It must
    /// not be a class id. Default: none, or the preset's (255 for
    /// cityscapes and ade20k).
    #[arg(long, value_name = "ID")]
    pub ignore_index: Option<u16>,
    /// The classes that enter the means (ids or names, comma-separated), in
    /// place of every class but the background. `id:N` and `name:TEXT` say
    /// which is meant; a bare item that is an id and also another class's
    /// name is refused as ambiguous.
    #[arg(long, value_name = "A,B,…", value_delimiter = ',')]
    pub mean_classes: Option<Vec<String>>,
}

impl ClassArgs {
    /// Whether any class option was given (not only the defaults).
    pub fn given(&self) -> bool {
        let c = &self.choice;
        c.classes.is_some()
            || c.class_names.is_some()
            || c.class_names_file.is_some()
            || c.preset.is_some()
            || self.background.as_deref().is_some_and(|b| b.trim() != "0")
            || self.ignore_index.is_some()
            || self.mean_classes.is_some()
    }

    /// The class set of files that hold `n` classes, named `file_names` when
    /// the files name them (`what` says which files, for messages). Class
    /// options may add what the files lack (names, background, ignore id)
    /// but never contradict them: a count or names that differ are refused.
    pub fn class_set_for_files(
        &self,
        file_names: Option<Vec<String>>,
        n: usize,
        what: &str,
    ) -> Result<ClassSet, CliError> {
        let fallback = match &file_names {
            Some(names) => Some(names.clone()),
            None => ClassSet::numbered(n).ok().map(|set| set.names().to_vec()),
        };
        let set = self.class_set_or(fallback)?;
        if set.len() != n {
            return Err(usage(format!(
                "{what}: {n} classes, but the class options name {}",
                set.len()
            )));
        }
        let named = self.choice.class_names.is_some()
            || self.choice.class_names_file.is_some()
            || self.choice.preset.is_some();
        if let (Some(file_names), true) = (&file_names, named) {
            if set.names() != file_names.as_slice() {
                return Err(usage(format!(
                    "{what}: the classes are named [{}] but the class options say [{}]: \
                     drop the class options (the names are in the file), or relabel the file itself",
                    file_names.join(", "),
                    set.names().join(", ")
                )));
            }
        }
        Ok(set)
    }

    /// Builds the class set, or a usage error explaining what does not fit.
    /// One of `--classes`, `--class-names`, `--preset` is required.
    pub fn class_set(&self) -> Result<ClassSet, CliError> {
        self.class_set_or(None)
    }

    /// Like [`ClassArgs::class_set`], but with names to fall back on (e.g.
    /// read from a file) when no class option is given.
    pub fn class_set_or(&self, fallback: Option<Vec<String>>) -> Result<ClassSet, CliError> {
        let c = &self.choice;
        let none_given = c.classes.is_none()
            && c.class_names.is_none()
            && c.class_names_file.is_none()
            && c.preset.is_none();
        let set = if none_given {
            match fallback {
                Some(names) => ClassSet::named(names),
                None => {
                    return Err(usage(
                        "say which classes the masks hold: --classes N, --class-names a,b,c, --class-names-file FILE, or --preset umd|choc|cityscapes|ade20k",
                    ));
                }
            }
        } else if let Some(n) = c.classes {
            if n == 0 {
                return Err(usage("--classes must be at least 1"));
            }
            ClassSet::numbered(n)
        } else if let Some(names) = &c.class_names {
            ClassSet::named(names.iter().map(|s| s.trim().to_string()).collect())
        } else if let Some(file) = &c.class_names_file {
            // A path argument that does not exist is exit 2 in every command.
            check_inputs_exist(&[file])?;
            ClassSet::named(ClassSet::read_names(file)?)
        } else {
            Ok(ClassSet::preset(c.preset.unwrap_or(PresetArg::Umd).into()))
        }
        .map_err(|e| usage(e.to_string()))?;
        let preset = c.preset.map(Preset::from);
        let background = match self.background.as_deref().map(str::trim) {
            Some("none" | "None" | "") => None,
            Some(s) => Some(s.parse::<u16>().map_err(|_| {
                usage(format!(
                    "--background takes a class id or `none`, not {s:?}"
                ))
            })?),
            None => preset.map_or(Some(0), Preset::background),
        };
        let ignore = self.ignore_index.or(preset.and_then(Preset::ignore));
        let set = set
            .with_background(background)
            .and_then(|s| s.with_ignore(ignore))
            .map_err(|e| usage(e.to_string()))?;
        match &self.mean_classes {
            None => Ok(set),
            Some(list) => {
                let ids = list
                    .iter()
                    .map(|item| mean_class_id(&set, item.trim()))
                    .collect::<Result<Vec<u16>, CliError>>()?;
                set.with_mean_classes(&ids)
                    .map_err(|e| usage(format!("--mean-classes: {e}")))
            }
        }
    }

    /// The files the class options read (`--class-names-file`), which the
    /// output guard protects like every other input.
    pub fn files(&self) -> impl Iterator<Item = &Path> {
        self.choice.class_names_file.as_deref().into_iter()
    }

    /// The preset given, if any.
    pub fn preset(&self) -> Option<Preset> {
        self.choice.preset.map(Preset::from)
    }
}

/// The class id an item of `--mean-classes` names: `id:N`, `name:TEXT`, or
/// a bare id or name. A bare item that is both an id and the name of
/// another class (`1` when class 2 is named "1") is ambiguous and refused.
fn mean_class_id(set: &ClassSet, item: &str) -> Result<u16, CliError> {
    let by_id = |s: &str| {
        s.parse::<u16>()
            .ok()
            .filter(|&i| usize::from(i) < set.len())
    };
    let by_name = |s: &str| set.names().iter().position(|n| n == s).map(|i| i as u16);
    let (id, name) = match (item.strip_prefix("id:"), item.strip_prefix("name:")) {
        (Some(s), _) => (by_id(s.trim()), None),
        (_, Some(s)) => (None, by_name(s.trim())),
        _ => (by_id(item), by_name(item)),
    };
    match (id, name) {
        (Some(i), Some(n)) if i != n => Err(usage(format!(
            "--mean-classes: {item:?} is both class id {i} (named {:?}) and the name of class {n}: write id:{i} or name:{item}",
            set.name(usize::from(i))
        ))),
        (Some(i), _) | (None, Some(i)) => Ok(i),
        (None, None) => Err(usage(format!(
            "--mean-classes: {item:?} is neither a class id (0..={}) nor a class name",
            set.len() - 1
        ))),
    }
}

/// How predictions pair with annotations: shared by the commands that pair
/// two folders (`score`, `overlay`, `report`).
#[derive(Debug, Clone, Args)]
pub struct PairArgs {
    /// Suffix stripped from prediction file stems before pairing.
    #[arg(long, value_name = "SUFFIX")]
    pub pred_suffix: Option<String>,
    /// Suffix stripped from annotation file stems before pairing (UMD: `_label`).
    #[arg(long, value_name = "SUFFIX")]
    pub gt_suffix: Option<String>,
    /// Use the pairs found and report unpaired files instead of failing.
    #[arg(long)]
    pub allow_missing: bool,
}

impl PairArgs {
    /// The pairing options (`hidden`: read hidden files and folders too).
    pub fn options(&self, hidden: bool) -> affmetrics::PairOptions {
        affmetrics::PairOptions {
            pred_suffix: self.pred_suffix.clone(),
            gt_suffix: self.gt_suffix.clone(),
            allow_missing: self.allow_missing,
            hidden,
        }
    }
}

/// How input folders are read: shared by every command that reads masks.
#[derive(Debug, Clone, Args)]
pub struct InputArgs {
    /// Refuse a mask or image larger than N pixels (checked from its header
    /// before anything is allocated, so a corrupt header cannot exhaust
    /// memory); the default is 2^28 = 268435456 (16384 x 16384).
    #[arg(long, value_name = "N", default_value_t = affmetrics::io::DEFAULT_MAX_PIXELS)]
    pub max_pixels: u64,
    /// Also read hidden files and folders (names starting with `.`, such as
    /// `.ipynb_checkpoints/` or `.cache/`), which are skipped by default.
    #[arg(long)]
    pub hidden: bool,
}

impl InputArgs {
    /// Checks the options (a zero pixel limit would refuse everything).
    pub fn check(&self) -> Result<(), CliError> {
        if self.max_pixels == 0 {
            return Err(usage("--max-pixels must be at least 1"));
        }
        Ok(())
    }
}

/// `--show-background --format --json`: how a summary is shown and saved.
#[derive(Debug, Clone, Args)]
pub struct SummaryOutputArgs {
    /// Show the background class as a table row (it never counts in the mean).
    #[arg(long)]
    pub show_background: bool,
    /// What to print on stdout (table and markdown in percent, csv and json
    /// in fractions).
    #[arg(long, value_enum, default_value_t = FormatArg::Table)]
    pub format: FormatArg,
    /// Also write the JSON document to FILE (`-`: to standard output, in
    /// place of the table).
    #[arg(long, value_name = "FILE")]
    pub json: Option<PathBuf>,
    /// Which averages the tables show (set from [`AverageArgs`] by the
    /// commands that have them).
    #[arg(skip)]
    pub average: affmetrics::report::Average,
}

/// `--average`: dataset-level values, means over images, or both.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum AverageArg {
    /// Sum the counts over images, then divide (the paper's and mmseg's
    /// numbers).
    Dataset,
    /// The mean of each image's value over the images where it is defined
    /// (e.g. J over the images that annotate or predict the class).
    Images,
    /// Both, each under its own name.
    Both,
}

/// The `--average` option of the commands that summarise per-image counts.
#[derive(Debug, Clone, Args)]
pub struct AverageArgs {
    /// Which average to report: `dataset` (ΣTP/(ΣTP+ΣFP+ΣFN)), `images`
    /// (per-image values averaged over the images where each is defined;
    /// JSON `mean_over_images`), or `both`.
    #[arg(long, value_enum, value_name = "HOW", default_value_t = AverageArg::Dataset)]
    pub average: AverageArg,
    /// An undefined precision or recall of a class that is annotated or
    /// predicted somewhere: `skip` leaves it n/a and out of the means;
    /// `zero` counts it as 0 (torchmetrics' zero_division=0: a class never
    /// predicted has P 0, one never annotated R 0). Dataset averages only.
    #[arg(long, value_enum, value_name = "HOW", default_value_t = UndefinedArg::Skip)]
    pub undefined_as: UndefinedArg,
}

/// `--undefined-as`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum UndefinedArg {
    /// Left out (n/a).
    Skip,
    /// Counted as 0.
    Zero,
}

impl AverageArgs {
    /// The policy for undefined precision and recall.
    pub fn undefined_as(&self) -> affmetrics::summary::UndefinedAs {
        match self.undefined_as {
            UndefinedArg::Skip => affmetrics::summary::UndefinedAs::Skip,
            UndefinedArg::Zero => affmetrics::summary::UndefinedAs::Zero,
        }
    }

    /// Refuses `--undefined-as zero` beside what it cannot change: the
    /// bootstrap intervals (of the means without zeros) and the
    /// image averages.
    pub fn check_undefined_as(&self, bootstrap: bool) -> Result<(), CliError> {
        if self.undefined_as == UndefinedArg::Skip {
            return Ok(());
        }
        if bootstrap {
            return Err(usage(
                "--undefined-as zero: the bootstrap intervals are of the means that leave undefined values out; drop --bootstrap or --undefined-as",
            ));
        }
        if self.over_images() {
            return Err(usage(
                "--undefined-as zero applies to the dataset averages; --average images|both would mix the two conventions",
            ));
        }
        Ok(())
    }

    /// What a run's config records of `--undefined-as` (nothing for the
    /// default, so such documents stay as they were).
    pub fn undefined_config(&self) -> Option<(String, serde_json::Value)> {
        (self.undefined_as == UndefinedArg::Zero)
            .then(|| ("undefined_as".to_string(), serde_json::json!("zero")))
    }
    /// The renderers' choice.
    pub fn average(&self) -> affmetrics::report::Average {
        match self.average {
            AverageArg::Dataset => affmetrics::report::Average::Dataset,
            AverageArg::Images => affmetrics::report::Average::Images,
            AverageArg::Both => affmetrics::report::Average::Both,
        }
    }

    /// Whether per-image means are reported.
    pub fn over_images(&self) -> bool {
        self.average != AverageArg::Dataset
    }
}

impl SummaryOutputArgs {
    /// The table options these arguments ask for.
    pub fn table(&self) -> affmetrics::report::TableOptions {
        affmetrics::report::TableOptions {
            show_background: self.show_background,
            average: self.average,
        }
    }
}

/// `--metrics --beta --fwb-legacy-beta`: which measures a run computes.
#[derive(Debug, Clone, Args)]
pub struct MeasureArgs {
    /// Measures to compute, comma-separated: `jaccard` (J, P, R, Dice and the
    /// confusion counts), `fwb` (weighted F-beta), `all` (both), `boundary`
    /// (Boundary IoU, boundary F, HD95, ASSD; not part of `all`: `--metrics all,boundary`), or `none`
    /// (only read and validate the masks: the floor of the job's cost).
    #[arg(long, value_enum, value_delimiter = ',', default_value = "all")]
    pub metrics: Vec<MetricArg>,
    /// Boundary IoU's band width as a fraction of the image diagonal:
    /// d = max(1, round(RATIO·√(H²+W²))) pixels, per image.
    #[arg(long, value_name = "RATIO", conflicts_with = "boundary_px")]
    pub boundary_ratio: Option<f64>,
    /// Boundary IoU's band width in pixels, the same for every image.
    #[arg(long, value_name = "N")]
    pub boundary_px: Option<u32>,
    /// The pixel size (row height, column width) of the surface distances
    /// HD95 and ASSD, e.g. `0.5,0.5` (mm); default: distances in pixels.
    #[arg(long, value_name = "SY,SX", value_delimiter = ',', num_args = 1)]
    pub spacing: Option<Vec<f64>>,
    /// The boundary F-score's match tolerance: below 1 a fraction of the
    /// image diagonal (radius ceil(T·√(H²+W²)), DAVIS's 0.008), else a
    /// whole number of pixels.
    #[arg(long, value_name = "T")]
    pub bf_tolerance: Option<f64>,
    /// β of the weighted F-beta measure (β > 0; 1 weighs precision and
    /// recall equally).
    #[arg(long, value_name = "B", default_value_t = 1.0)]
    pub beta: f64,
    /// Use the original code's F-beta denominator `eps + R + β·P` instead of
    /// the correct `eps + R + β²·P` (they agree at β = 1).
    #[arg(long)]
    pub fwb_legacy_beta: bool,
}

impl MeasureArgs {
    /// The measures asked for.
    pub fn metric_set(&self) -> MetricSet {
        metric_set(&self.metrics)
    }

    /// The settings of the boundary measures when `boundary` is asked for
    /// (Boundary IoU's band at the paper's ratio 0.02 unless set, distances
    /// in pixels unless `--spacing`), or a usage error for a bad setting or
    /// a setting given without `boundary`.
    pub fn boundary(&self) -> Result<Option<BoundaryParams>, CliError> {
        let asked = self.metrics.contains(&MetricArg::Boundary);
        let set = self.boundary_ratio.is_some() || self.boundary_px.is_some();
        if !asked && (set || self.spacing.is_some() || self.bf_tolerance.is_some()) {
            return Err(usage(
                "--boundary-ratio, --boundary-px, --spacing and --bf-tolerance set the boundary measures: add boundary to --metrics",
            ));
        }
        let bf_tolerance = match self.bf_tolerance {
            None => BfTolerance::default(),
            Some(t) if t > 0.0 && t < 1.0 => BfTolerance::Fraction(t),
            Some(t) if t >= 1.0 && t <= f64::from(u32::MAX) && t.fract() == 0.0 => {
                BfTolerance::Pixels(t as u32)
            }
            Some(t) => {
                return Err(usage(format!(
                    "--bf-tolerance must be a fraction of the diagonal in (0, 1) or a whole number of pixels, not {t}"
                )));
            }
        };
        let spacing = match self.spacing.as_deref() {
            None => None,
            Some(&[sy, sx])
                if [sy, sx]
                    .iter()
                    .all(|v| v.is_finite() && *v > 0.0 && *v <= 1e100) =>
            {
                Some([sy, sx])
            }
            Some(s) => {
                return Err(usage(format!(
                    "--spacing takes two positive numbers SY,SX (row height, column width), not {s:?}"
                )));
            }
        };
        let width = match (self.boundary_ratio, self.boundary_px) {
            (Some(r), _) if !(r.is_finite() && r > 0.0 && r <= 1.0) => {
                return Err(usage(format!(
                    "--boundary-ratio must be a fraction of the diagonal in (0, 1], not {r}"
                )));
            }
            (Some(r), _) => BoundaryWidth::Ratio(r),
            (None, Some(0)) => return Err(usage("--boundary-px must be at least 1")),
            (None, Some(d)) => BoundaryWidth::Pixels(d),
            (None, None) => BoundaryWidth::default(),
        };
        Ok(asked.then_some(BoundaryParams {
            width,
            spacing,
            bf_tolerance,
        }))
    }

    /// The F-beta parameters, or a usage error for a bad β.
    pub fn fbeta(&self) -> Result<FbetaParams, CliError> {
        fbeta_params(self.beta, self.fwb_legacy_beta)
    }
}

/// `--jobs --quiet`: threads and chatter.
#[derive(Debug, Clone, Args)]
pub struct RunArgs {
    /// Worker threads (0 = one per core); results do not depend on it.
    #[arg(long, short = 'j', value_name = "N", default_value_t = 0)]
    pub jobs: usize,
    /// No progress bar, notes or warnings on stderr.
    #[arg(long, short = 'q')]
    pub quiet: bool,
}

/// A measure for `--metrics`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum MetricArg {
    /// Jaccard index, precision, recall, Dice, confusion counts.
    Jaccard,
    /// Weighted F-beta.
    Fwb,
    /// Jaccard and F-beta (not the boundary measures).
    All,
    /// The boundary measures: Boundary IoU, boundary F, HD95, ASSD.
    Boundary,
    /// Nothing: read and validate only.
    None,
}

/// A per-image writer's I/O error, with the file it was writing named.
pub fn named(e: affmetrics::Error, path: &std::path::Path) -> affmetrics::Error {
    match e {
        affmetrics::Error::Io { source, .. } => affmetrics::Error::io(path, source),
        other => other,
    }
}

/// F-beta parameters from `--beta` and `--fwb-legacy-beta`.
pub fn fbeta_params(beta: f64, legacy_beta: bool) -> Result<FbetaParams, CliError> {
    if !(beta.is_finite() && beta > 0.0 && beta <= 1e100) {
        return Err(usage(format!(
            "--beta must be a positive number up to 1e100, not {beta}"
        )));
    }
    Ok(FbetaParams {
        beta,
        legacy_beta,
        ..FbetaParams::default()
    })
}

/// The measures a `--metrics` list asks for.
pub fn metric_set(list: &[MetricArg]) -> MetricSet {
    let has = |m| list.contains(&m) || list.contains(&MetricArg::All);
    MetricSet {
        jaccard: has(MetricArg::Jaccard),
        fwb: has(MetricArg::Fwb),
    }
}

/// Builds the rayon pool for `--jobs` (0 = one thread per core).
pub fn thread_pool(jobs: usize) -> Result<rayon::ThreadPool, CliError> {
    if jobs > MAX_JOBS {
        return Err(usage(format!(
            "--jobs {jobs} is more threads than makes sense (at most {MAX_JOBS}; 0 = one per core)"
        )));
    }
    rayon::ThreadPoolBuilder::new()
        .num_threads(jobs)
        .build()
        .map_err(|e| CliError::Data(anyhow::anyhow!("cannot start {jobs} threads: {e}")))
}

/// A progress bar on stderr when it is a terminal and not `--quiet`.
pub fn progress_bar(len: u64, quiet: bool, what: &str) -> ProgressBar {
    if quiet {
        return ProgressBar::hidden();
    }
    if !std::io::stderr().is_terminal() {
        // Slurm, CI, nohup: plain lines instead of a bar nobody sees.
        let bar = ProgressBar::hidden();
        bar.set_length(len);
        plain_progress(&bar, what);
        return bar;
    }
    let bar = ProgressBar::new(len);
    let style = ProgressStyle::with_template(&format!(
        "{{spinner}} {what} [{{bar:30}}] {{pos}}/{{len}} ({{per_sec}}, eta {{eta}})"
    ))
    .unwrap_or_else(|_| ProgressStyle::default_bar())
    .progress_chars("=> ");
    bar.set_style(style);
    bar
}

/// The seconds between two plain progress lines (`AFFMETRICS_PROGRESS_SECS`
/// overrides the 10 s, e.g. for tests).
fn plain_interval() -> std::time::Duration {
    let secs = std::env::var("AFFMETRICS_PROGRESS_SECS")
        .ok()
        .and_then(|s| s.parse::<f64>().ok())
        .filter(|s| s.is_finite() && *s >= 0.0)
        .unwrap_or(10.0);
    std::time::Duration::from_secs_f64(secs.min(3600.0))
}

/// Progress on a stderr that is not a terminal: a line when the work starts,
/// then one every ~10 s or at each tenth of the work, whichever comes first
/// (`scoring: 1200/13824 (8 %), 410/s, eta 30s`). A thread watches the bar
/// and ends with it.
fn plain_progress(bar: &ProgressBar, what: &str) {
    let len = bar.length().unwrap_or(0);
    if len == 0 {
        return;
    }
    eprintln!("{what}: 0/{len}");
    let (weak, what, every) = (bar.downgrade(), what.to_string(), plain_interval());
    let start = std::time::Instant::now();
    std::thread::spawn(move || {
        let (mut last, mut tenth) = (start, 0u64);
        loop {
            std::thread::sleep(every.clamp(
                std::time::Duration::from_millis(5),
                std::time::Duration::from_millis(500),
            ));
            let Some(bar) = weak.upgrade() else { return };
            let pos = bar.position();
            if bar.is_finished() || pos >= len {
                return;
            }
            let now = std::time::Instant::now();
            let decile = pos * 10 / len;
            if now - last < every && decile <= tenth {
                continue;
            }
            (last, tenth) = (now, decile);
            let elapsed = (now - start).as_secs_f64();
            let rate = pos as f64 / elapsed.max(1e-9);
            let eta = if rate > 0.0 {
                format_duration((len - pos) as f64 / rate)
            } else {
                "?".into()
            };
            eprintln!(
                "{what}: {pos}/{len} ({} %), {rate:.0}/s, eta {eta}",
                pos * 100 / len
            );
        }
    });
}

/// `4m41s`, `1h02m`, `12s`.
fn format_duration(secs: f64) -> String {
    let s = secs.round() as u64;
    match s {
        0..60 => format!("{s}s"),
        60..3600 => format!("{}m{:02}s", s / 60, s % 60),
        _ => format!("{}h{:02}m", s / 3600, (s % 3600) / 60),
    }
}

/// Writes the JSON summary file (if asked) together with the command's
/// other output files `others` — all of them or none — and then prints the
/// summary in `format` on stdout.
pub fn write_summary_outputs(
    summary: &affmetrics::Summary,
    output: &SummaryOutputArgs,
    info: &affmetrics::report::RunInfo,
    others: Vec<affmetrics::io::AtomicFile>,
) -> Result<(), CliError> {
    write_outputs(summary, output, info, others, None).map(|_| ())
}

/// Like [`write_summary_outputs`], but `stdout_doc` (the document of an
/// output flag given as `-`) takes standard output in place of the table.
/// Returns whether the table (or `--json -`) was printed.
pub fn write_outputs(
    summary: &affmetrics::Summary,
    output: &SummaryOutputArgs,
    info: &affmetrics::report::RunInfo,
    others: Vec<affmetrics::io::AtomicFile>,
    stdout_doc: Option<Vec<u8>>,
) -> Result<bool, CliError> {
    let (format, table, json) = (output.format, output.table(), output.json.as_deref());
    let mut files = others;
    let to_stdout = json.is_some_and(is_stdout);
    if let Some(p) = json.filter(|p| !is_stdout(p)) {
        let text = affmetrics::report::render(summary, Format::Json, table, info);
        files.push(new_output(p, text.as_bytes())?);
    }
    affmetrics::io::commit_all(files)?;
    if let Some(doc) = stdout_doc {
        super::paths::print_stdout(&doc)?;
        return Ok(false);
    }
    // `--json -`: the JSON document takes standard output, instead of the table.
    let format = if to_stdout {
        Format::Json
    } else {
        format.into()
    };
    let text = affmetrics::report::render(summary, format, table, info);
    super::paths::print_stdout(text.as_bytes())?;
    Ok(!to_stdout)
}

/// An output file holding `bytes`, not yet committed (see
/// [`affmetrics::io::commit_all`]).
pub fn new_output(path: &Path, bytes: &[u8]) -> Result<affmetrics::io::AtomicFile, CliError> {
    use std::io::Write;
    let mut f = affmetrics::io::AtomicFile::create(path)?;
    f.write_all(bytes)
        .map_err(|e| CliError::from(affmetrics::Error::io(path, e)))?;
    Ok(f)
}

/// The most worker threads `--jobs` accepts.
pub const MAX_JOBS: usize = 1024;

/// The most resamples or permutations accepted (memory grows with them).
pub const MAX_RESAMPLES: usize = 1_000_000;

/// Checks a resample count: 0 allowed only where `zero_ok` (the test is then
/// skipped); otherwise at least 100, so that p-values and percentile
/// intervals mean something, and at most [`MAX_RESAMPLES`].
pub fn check_resamples(flag: &str, n: usize, zero_ok: bool) -> Result<(), CliError> {
    if n == 0 && zero_ok {
        return Ok(());
    }
    if !(100..=MAX_RESAMPLES).contains(&n) {
        return Err(usage(format!(
            "{flag} {n}: use between 100 and {MAX_RESAMPLES} (1000 is usual; 10000 for p-values near 0.01)"
        )));
    }
    Ok(())
}

/// `--bootstrap N --seed S --ci LEVEL`: percentile confidence intervals.
#[derive(Debug, Clone, Args)]
pub struct BootstrapArgs {
    /// Add bootstrap confidence intervals from N resamples of the images
    /// (e.g. 1000); see docs/statistics.md.
    #[arg(long, value_name = "N")]
    pub bootstrap: Option<usize>,
    /// Seed of the resampling (same seed, same intervals, any thread count).
    #[arg(long, value_name = "S", default_value_t = 0)]
    pub seed: u64,
    /// Confidence level of the intervals.
    #[arg(long, value_name = "LEVEL", default_value_t = 0.95)]
    pub ci: f64,
}

impl BootstrapArgs {
    /// The options, or `None` without `--bootstrap`.
    pub fn options(&self) -> Result<Option<affmetrics::stats::BootstrapOptions>, CliError> {
        let Some(n) = self.bootstrap else {
            return Ok(None);
        };
        check_resamples("--bootstrap", n, false)?;
        if !(self.ci > 0.0 && self.ci < 1.0) {
            return Err(usage(format!(
                "--ci must lie strictly between 0 and 1, not {}",
                self.ci
            )));
        }
        Ok(Some(affmetrics::stats::BootstrapOptions {
            resamples: n,
            level: self.ci,
            seed: self.seed,
        }))
    }
}

#[cfg(test)]
mod tests {
    use super::format_duration;

    #[test]
    fn durations_read_like_a_clock() {
        assert_eq!(format_duration(0.4), "0s");
        assert_eq!(format_duration(59.0), "59s");
        assert_eq!(format_duration(281.0), "4m41s");
        assert_eq!(format_duration(3720.0), "1h02m");
    }
}
