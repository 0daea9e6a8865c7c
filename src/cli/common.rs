//! Pieces shared by the subcommands: class options, output files, thread
//! pools, progress bars, and the error type that maps to exit codes.

use std::io::IsTerminal;
use std::path::{Path, PathBuf};

use clap::{Args, ValueEnum};
use indicatif::{ProgressBar, ProgressStyle};

use crate::metrics::FbetaParams;
use crate::report::Format;
use crate::summary::MetricSet;
use crate::{ClassSet, Preset};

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
                    e.downcast_ref::<crate::Error>(),
                    Some(crate::Error::Interrupted)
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

impl From<crate::Error> for CliError {
    fn from(e: crate::Error) -> Self {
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

impl From<MeasureArg> for crate::summary::Metric {
    fn from(m: MeasureArg) -> Self {
        use crate::summary::Metric;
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
    /// hold train ids (`*_labelTrainIds.png`); label ids need
    /// `--label-map` (see docs/metrics.md).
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
    /// place of every class but the background.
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
            let names = read_class_names(file)?;
            match ClassSet::named(names) {
                Ok(set) => Ok(set),
                Err(e) => {
                    return Err(CliError::from(crate::Error::Format {
                        path: file.clone(),
                        reason: e.to_string(),
                    }));
                }
            }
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
                    .map(|item| {
                        let item = item.trim();
                        item.parse::<u16>()
                            .ok()
                            .filter(|&i| usize::from(i) < set.len())
                            .or_else(|| {
                                set.names().iter().position(|n| n == item).map(|i| i as u16)
                            })
                            .ok_or_else(|| {
                                usage(format!(
                                    "--mean-classes: {item:?} is neither a class id (0..={}) nor a class name",
                                    set.len() - 1
                                ))
                            })
                    })
                    .collect::<Result<Vec<u16>, CliError>>()?;
                set.with_mean_classes(&ids)
                    .map_err(|e| usage(format!("--mean-classes: {e}")))
            }
        }
    }

    /// The preset given, if any.
    pub fn preset(&self) -> Option<Preset> {
        self.choice.preset.map(Preset::from)
    }
}

/// Reads `--class-names-file`: a JSON list of strings (`.json`) or one name
/// per line (surrounding blanks trimmed; blank lines at the end ignored).
fn read_class_names(path: &Path) -> Result<Vec<String>, CliError> {
    let text = std::fs::read_to_string(path).map_err(|e| crate::Error::io(path, e))?;
    let bad = |reason: String| {
        CliError::from(crate::Error::Format {
            path: path.to_path_buf(),
            reason,
        })
    };
    let is_json = path
        .extension()
        .is_some_and(|e| e.eq_ignore_ascii_case("json"));
    if is_json {
        let names: Vec<String> = serde_json::from_str(&text)
            .map_err(|e| bad(format!("expected a JSON list of class names: {e}")))?;
        return Ok(names.into_iter().map(|n| n.trim().to_string()).collect());
    }
    let mut names: Vec<String> = text.lines().map(|l| l.trim().to_string()).collect();
    while names.last().is_some_and(String::is_empty) {
        names.pop();
    }
    if let Some(i) = names.iter().position(String::is_empty) {
        return Err(bad(format!(
            "line {} is blank: one class name per line, in id order",
            i + 1
        )));
    }
    if names.is_empty() {
        return Err(bad("no class names".into()));
    }
    Ok(names)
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
    pub fn options(&self, hidden: bool) -> crate::PairOptions {
        crate::PairOptions {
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
    #[arg(long, value_name = "N", default_value_t = crate::io::DEFAULT_MAX_PIXELS)]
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
    pub average: crate::report::Average,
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
}

impl AverageArgs {
    /// The renderers' choice.
    pub fn average(&self) -> crate::report::Average {
        match self.average {
            AverageArg::Dataset => crate::report::Average::Dataset,
            AverageArg::Images => crate::report::Average::Images,
            AverageArg::Both => crate::report::Average::Both,
        }
    }

    /// Whether per-image means are reported.
    pub fn over_images(&self) -> bool {
        self.average != AverageArg::Dataset
    }
}

impl SummaryOutputArgs {
    /// The table options these arguments ask for.
    pub fn table(&self) -> crate::report::TableOptions {
        crate::report::TableOptions {
            show_background: self.show_background,
            average: self.average,
        }
    }
}

/// `--metrics --beta --fwb-legacy-beta`: which measures a run computes.
#[derive(Debug, Clone, Args)]
pub struct MeasureArgs {
    /// Measures to compute, comma-separated: `jaccard` (J, P, R, Dice and the
    /// confusion counts), `fwb` (weighted F-beta), `all`, or `none` (only read
    /// and validate the masks: the floor of the job's cost).
    #[arg(long, value_enum, value_delimiter = ',', default_value = "all")]
    pub metrics: Vec<MetricArg>,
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
    /// Everything.
    All,
    /// Nothing: read and validate only.
    None,
}

/// A per-image writer's I/O error, with the file it was writing named.
pub fn named(e: crate::Error, path: &std::path::Path) -> crate::Error {
    match e {
        crate::Error::Io { source, .. } => crate::Error::io(path, source),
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
    summary: &crate::Summary,
    output: &SummaryOutputArgs,
    info: &crate::report::RunInfo,
    others: Vec<crate::io::AtomicFile>,
) -> Result<(), CliError> {
    write_outputs(summary, output, info, others, None).map(|_| ())
}

/// Like [`write_summary_outputs`], but `stdout_doc` (the document of an
/// output flag given as `-`) takes standard output in place of the table.
/// Returns whether the table (or `--json -`) was printed.
pub fn write_outputs(
    summary: &crate::Summary,
    output: &SummaryOutputArgs,
    info: &crate::report::RunInfo,
    others: Vec<crate::io::AtomicFile>,
    stdout_doc: Option<Vec<u8>>,
) -> Result<bool, CliError> {
    use std::io::Write;
    let (format, table, json) = (output.format, output.table(), output.json.as_deref());
    let mut files = others;
    let to_stdout = json.is_some_and(is_stdout);
    if let Some(p) = json.filter(|p| !is_stdout(p)) {
        let text = crate::report::render(summary, Format::Json, table, info);
        files.push(new_output(p, text.as_bytes())?);
    }
    crate::io::commit_all(files)?;
    let mut out = std::io::stdout().lock();
    // A closed pipe (e.g. `| head`) is not an error worth reporting.
    if let Some(doc) = stdout_doc {
        let _ = out.write_all(&doc);
        return Ok(false);
    }
    // `--json -`: the JSON document takes standard output, instead of the table.
    let format = if to_stdout {
        Format::Json
    } else {
        format.into()
    };
    let text = crate::report::render(summary, format, table, info);
    let _ = out.write_all(text.as_bytes());
    Ok(!to_stdout)
}

/// An output file holding `bytes`, not yet committed (see
/// [`crate::io::commit_all`]).
pub fn new_output(path: &Path, bytes: &[u8]) -> Result<crate::io::AtomicFile, CliError> {
    use std::io::Write;
    let mut f = crate::io::AtomicFile::create(path)?;
    f.write_all(bytes)
        .map_err(|e| CliError::from(crate::Error::io(path, e)))?;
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
    pub fn options(&self) -> Result<Option<crate::stats::BootstrapOptions>, CliError> {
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
        Ok(Some(crate::stats::BootstrapOptions {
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
