//! `affmetrics significance --run A=PATH --run B=PATH …`: which per-class
//! differences between two runs on one test set are more than noise.

use std::path::{Path, PathBuf};

use clap::Args;

use affmetrics::ClassSet;
use affmetrics::per_image::{PerImageTable, read_per_image_csv};
use affmetrics::report::{
    RunComparison, RunLabel, correct_significance, significance_csv, significance_json,
    significance_rows, significance_text,
};
use affmetrics::stats::{PairedOptions, Resampling, compare_paired_by};
use affmetrics::summary::Metric;
use affmetrics::summary::MetricSet;

use super::common::{
    ClassArgs, CliError, FormatArg, MetricArg, OutputPlan, RunArgs, SummaryOutputArgs,
    check_resamples, thread_pool, usage,
};
use super::groups::{GroupArgs, warn_few_groups};

/// Paired significance of the differences between runs on one test set.
///
/// Paired bootstrap intervals and p-values of the difference of every
/// measure, per class and for the mean. Each run is NAME=PATH, PATH a per-image CSV (`score --per-image`, or the
/// paper evaluator's legacy layout). Images are paired by key; both runs must
/// hold the same images. Every later run is compared with the first (B − A,
/// C − A, …). The paired bootstrap resamples images with replacement, the same
/// images for both runs, and recomputes each dataset-level value; its p-value
/// is twice the smaller share of resampled differences on either side of 0.
/// `--permutation R` adds an approximate randomisation test (each image's two
/// records swapped with probability ½). A difference is marked `*` when its
/// p-value (the larger of the two when both are computed), adjusted for the
/// number of tests in the table by `--correction` (Holm's by default), is
/// below 1 − the confidence level. With `--group-by`,
/// whole groups of images (e.g. the frames of one video) are resampled and
/// swapped instead. See docs/statistics.md.
#[derive(Debug, Args)]
#[command(
    after_help = "Examples:\n  affmetrics significance --run M2F=m2f_per_image.csv \\\n      --run ACANet=acanet_per_image.csv\n  affmetrics significance --run A=a.csv --run B=b.csv --bootstrap 10000 \\\n      --permutation 10000 --seed 7 --format markdown\n  affmetrics significance --run A=a.csv --run B=b.csv --group-by dir:1"
)]
pub struct SignificanceArgs {
    /// A run: NAME=PATH (repeat; at least two). PATH is a per-image CSV.
    #[arg(long = "run", value_name = "NAME=PATH", required = true)]
    pub runs: Vec<String>,
    /// Paired bootstrap resamples (0 = no bootstrap; then give --permutation).
    #[arg(long, value_name = "N", default_value_t = 1000)]
    pub bootstrap: usize,
    /// Also run an approximate randomisation test with R random permutations.
    #[arg(long, value_name = "R", default_value_t = 0)]
    pub permutation: usize,
    /// Seed of the resampling (same seed, same numbers, any thread count).
    #[arg(long, value_name = "S", default_value_t = 0)]
    pub seed: u64,
    /// Confidence level of the intervals; differences with p < 1 − level are marked.
    #[arg(long, value_name = "LEVEL", default_value_t = 0.95)]
    pub ci: f64,
    /// Measures, comma-separated: precision, recall, jaccard, dice, fwb
    /// (default: precision, recall, jaccard, and fwb when the files hold it).
    #[arg(long, value_enum, value_delimiter = ',')]
    pub metrics: Option<Vec<MetricArg>>,
    /// Class names for legacy-layout files (which carry none).
    #[command(flatten)]
    pub classes: ClassArgs,
    #[command(flatten)]
    pub output: SummaryOutputArgs,
    /// Correction for multiple comparisons over every test the table shows
    /// (each class and the mean, each measure, each run against the first):
    /// holm (step-down, never less powerful than bonferroni), bonferroni, or
    /// none (each test on its own: with 28 tests at α = 0.05, about one
    /// false star is expected where nothing differs).
    #[arg(long, value_enum, value_name = "METHOD", default_value_t = CorrectionArg::Holm)]
    pub correction: CorrectionArg,
    #[command(flatten)]
    pub groups: GroupArgs,
    #[command(flatten)]
    pub run: RunArgs,
}

/// `--correction`: how p-values are adjusted for the number of tests.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum CorrectionArg {
    /// Holm's step-down procedure.
    Holm,
    /// Bonferroni: each p-value times the number of tests.
    Bonferroni,
    /// No correction.
    None,
}

impl From<CorrectionArg> for affmetrics::stats::Correction {
    fn from(c: CorrectionArg) -> Self {
        match c {
            CorrectionArg::Holm => Self::Holm,
            CorrectionArg::Bonferroni => Self::Bonferroni,
            CorrectionArg::None => Self::None,
        }
    }
}

/// A run: its name, file and records.
struct RunData {
    name: String,
    path: PathBuf,
    table: PerImageTable,
}

fn parse_run(spec: &str) -> Result<(String, PathBuf), CliError> {
    match spec.split_once('=') {
        Some((name, path)) if !name.trim().is_empty() && !path.trim().is_empty() => {
            Ok((name.trim().to_string(), PathBuf::from(path)))
        }
        _ => Err(usage(format!("--run {spec:?}: expected NAME=PATH"))),
    }
}

fn data_err(path: &Path, msg: impl std::fmt::Display) -> CliError {
    CliError::Data(anyhow::anyhow!("{}: {msg}", path.display()))
}

/// The runs' names and files, each name once, at least two of them.
fn parse_runs(args: &SignificanceArgs) -> Result<Vec<(String, PathBuf)>, CliError> {
    let specs = args
        .runs
        .iter()
        .map(|s| parse_run(s))
        .collect::<Result<Vec<_>, _>>()?;
    if specs.len() < 2 {
        return Err(usage("give at least two runs: --run A=PATH --run B=PATH"));
    }
    for (i, (name, _)) in specs.iter().enumerate() {
        if specs[..i].iter().any(|(n, _)| n == name) {
            return Err(usage(format!("run name {name:?} is given twice")));
        }
    }
    Ok(specs)
}

/// Checks the level and the resample counts; returns how images are
/// resampled.
fn check_resampling(args: &SignificanceArgs) -> Result<Resampling, CliError> {
    if !(args.ci > 0.0 && args.ci < 1.0) {
        return Err(usage(format!(
            "--ci {} must lie strictly between 0 and 1 (e.g. 0.95)",
            args.ci
        )));
    }
    check_resamples("--bootstrap", args.bootstrap, true)?;
    let resampling = args.groups.resampling()?;
    check_resamples("--permutation", args.permutation, true)?;
    if args.bootstrap == 0 && args.permutation == 0 {
        return Err(usage(
            "nothing to compute: --bootstrap 0 needs --permutation R (R > 0)",
        ));
    }
    Ok(resampling)
}

/// The measures of `--metrics`, each once, in the order given (`None`
/// without the option).
fn requested_metrics(args: &SignificanceArgs) -> Result<Option<Vec<Metric>>, CliError> {
    let Some(list) = &args.metrics else {
        return Ok(None);
    };
    let mut v: Vec<Metric> = Vec::new();
    for m in list.iter().map(|&m| Metric::from(m)) {
        if !v.contains(&m) {
            v.push(m);
        }
    }
    if v.is_empty() {
        return Err(usage("--metrics needs at least one measure"));
    }
    Ok(Some(v))
}

/// The measures the table shows: the requested ones, which every run must
/// hold, or by default those of precision, recall, jaccard and fwb that
/// every run holds.
fn shown_metrics(
    requested: Option<Vec<Metric>>,
    runs: &[RunData],
    available: MetricSet,
) -> Result<Vec<Metric>, CliError> {
    let has = |m: Metric| match m {
        Metric::Fwb => available.fwb,
        _ => available.jaccard,
    };
    let shown: Vec<Metric> = match requested {
        Some(v) => {
            if let Some(m) = v.iter().find(|m| !has(**m)) {
                let lacking = runs
                    .iter()
                    .find(|r| match m {
                        Metric::Fwb => !r.table.metrics.fwb,
                        _ => !r.table.metrics.jaccard,
                    })
                    .expect("some run lacks it");
                return Err(data_err(
                    &lacking.path,
                    format!(
                        "holds no {} values (score it with --metrics {})",
                        m.name(),
                        if *m == Metric::Fwb { "fwb" } else { "jaccard" }
                    ),
                ));
            }
            v
        }
        None => [
            Metric::Precision,
            Metric::Recall,
            Metric::Jaccard,
            Metric::Fwb,
        ]
        .into_iter()
        .filter(|m| has(*m))
        .collect(),
    };
    if shown.is_empty() {
        return Err(CliError::Data(anyhow::anyhow!(
            "the runs hold no measure in common"
        )));
    }
    Ok(shown)
}

/// What every comparison of a later run with the first shares.
struct Comparing<'a> {
    classes: &'a ClassSet,
    available: MetricSet,
    opts: &'a PairedOptions,
    resampling: &'a Resampling,
}

/// Compares every later run with the first (on the current thread pool).
fn compare_with_first(runs: &[RunData], how: &Comparing) -> Result<Vec<RunComparison>, CliError> {
    let first = &runs[0];
    let label = |r: &RunData| RunLabel {
        name: r.name.clone(),
        path: r.path.clone(),
    };
    runs[1..]
        .iter()
        .map(|b| {
            let result = compare_paired_by(
                &first.table.images,
                &b.table.images,
                how.classes,
                how.available,
                how.opts,
                how.resampling,
            )
            .map_err(|e| {
                CliError::Data(anyhow::anyhow!(
                    "{} (run {}) and {} (run {}): {e}",
                    first.path.display(),
                    first.name,
                    b.path.display(),
                    b.name
                ))
            })?;
            Ok(RunComparison {
                a: label(first),
                b: label(b),
                result,
            })
        })
        .collect()
}

/// Corrects the p-values for the number of tests shown, writes `--json`
/// and prints the table in the format asked for.
fn write_outputs(
    args: &SignificanceArgs,
    comparisons: &mut [RunComparison],
    shown: &[Metric],
    opts: &PairedOptions,
    mut out: OutputPlan,
) -> Result<(), CliError> {
    let show_background = args.output.show_background;
    let family = correct_significance(comparisons, shown, show_background, args.correction.into());
    let comparisons = &*comparisons;
    let doc = || significance_json(comparisons, shown, opts, &family);
    // `--json -`: the JSON document takes standard output.
    if let Some(p) = &args.output.json {
        out.add(p, doc().into_bytes())?;
    }
    let text = || match args.output.format {
        FormatArg::Table => significance_text(comparisons, shown, show_background, false, &family),
        FormatArg::Markdown => {
            significance_text(comparisons, shown, show_background, true, &family)
        }
        FormatArg::Csv => significance_csv(comparisons, shown, show_background, &family),
        FormatArg::Json => doc(),
    };
    out.finish(|| Some(text()))?;
    Ok(())
}

pub fn run(args: SignificanceArgs) -> Result<(), CliError> {
    let specs = parse_runs(&args)?;
    let resampling = check_resampling(&args)?;
    let requested = requested_metrics(&args)?;
    let mut inputs: Vec<&Path> = specs.iter().map(|s| s.1.as_path()).collect();
    inputs.extend(args.classes.files());
    let out = OutputPlan::new(&[("--json", &args.output.json)], &inputs)?;

    let runs = specs
        .into_iter()
        .map(|(name, path)| {
            let table = read_per_image_csv(&path)?;
            Ok(RunData { name, path, table })
        })
        .collect::<Result<Vec<_>, CliError>>()?;
    let tables: Vec<(&Path, &PerImageTable)> =
        runs.iter().map(|r| (r.path.as_path(), &r.table)).collect();
    let names = affmetrics::per_image::common_class_names(&tables)?;
    let n = runs[0].table.classes;
    let classes = args
        .classes
        .class_set_for_files(names.clone(), n, "the files")?;
    let available = MetricSet {
        jaccard: runs.iter().all(|r| r.table.metrics.jaccard),
        fwb: runs.iter().all(|r| r.table.metrics.fwb),
    };
    let shown = shown_metrics(requested, &runs, available)?;
    let opts = PairedOptions {
        resamples: args.bootstrap,
        permutations: args.permutation,
        level: args.ci,
        seed: args.seed,
    };
    let how = Comparing {
        classes: &classes,
        available,
        opts: &opts,
        resampling: &resampling,
    };
    let pool = thread_pool(args.run.jobs)?;
    let mut comparisons = pool.install(|| compare_with_first(&runs, &how))?;
    if !args.run.quiet {
        notes(&comparisons, &shown);
    }
    write_outputs(&args, &mut comparisons, &shown, &opts, out)
}

/// Notes on stderr: intervals conditional on a value being defined.
fn notes(cs: &[RunComparison], shown: &[Metric]) {
    for c in cs {
        let r = &c.result;
        if r.images < affmetrics::stats::FEW_PAIRED_IMAGES {
            eprintln!(
                "warning: {} vs {}: only {} paired images; resampling p-values and intervals are unreliable below {}",
                c.b.name,
                c.a.name,
                r.images,
                affmetrics::stats::FEW_PAIRED_IMAGES
            );
        }
        warn_few_groups(&format!("{} vs {}: ", c.b.name, c.a.name), &r.unit, false);
        let b = r.options.resamples;
        let mut partial = Vec::new();
        for (class, m, d) in significance_rows(r, shown, true) {
            if d.diff.value.is_some() && b > 0 && d.diff.defined < b {
                partial.push(format!("{class} {} ({}/{b})", m.short(), d.diff.defined));
            }
        }
        if !partial.is_empty() {
            eprintln!(
                "note: {} vs {}: some differences are undefined in part of the resamples; their intervals and p-values use the resamples that define them: {}",
                c.b.name,
                c.a.name,
                partial.join(", ")
            );
        }
    }
}
