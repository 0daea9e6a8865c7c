//! `affmetrics compare --run MODEL:TESTSET=PATH …`: the paper-style table.

use std::path::{Path, PathBuf};

use clap::{Args, ValueEnum};

use affmetrics::compare::{CompareTable, Measure, Run};
use affmetrics::per_image::read_per_image_csv;
use affmetrics::report;
use affmetrics::summary::Metric;

use super::common::{ClassArgs, CliError, MeasureArg, OutputPlan, check_resamples, usage};
use super::groups::GroupArgs;

/// Output formats of `compare`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum CompareFormat {
    /// Aligned text; best values marked with `*`.
    Table,
    /// Markdown; best values in bold.
    Markdown,
    /// LaTeX tabular (booktabs, multirow); best values in bold.
    Latex,
    /// Long CSV: test_set,model,class,metric,value,best.
    Csv,
    /// JSON.
    Json,
}

/// Compare models across test sets in one table, like the paper's.
///
/// Each run is `MODEL:TESTSET=PATH`, where PATH is a summary JSON written by
/// `score`/`aggregate`/`merge --json` or a per-image CSV (either layout). Rows
/// are grouped by test set (in the order given), one row per model; columns
/// are the chosen measures per class plus the overall mean. The best value of
/// each column within a test set is marked; a class a run lacks shows as `-`
/// and is never best (nor is that run's overall mean, taken over fewer classes).
#[derive(Debug, Args)]
#[command(
    after_help = "Example:\n  affmetrics compare --run M2F-AFF:CHOC-B=runs/m2f_chocb.json \\\n      --run ACANet:CHOC-B=runs/acanet_chocb.csv --format latex"
)]
pub struct CompareArgs {
    /// A run: MODEL:TESTSET=PATH (repeat). `MODEL=PATH` puts it in an unnamed test set.
    #[arg(long = "run", value_name = "MODEL:TESTSET=PATH", required = true)]
    pub runs: Vec<String>,
    /// Measures per class, comma-separated: precision, recall, jaccard,
    /// dice, fwb, and the boundary measures boundary-iou, bf, hd95, assd
    /// (from summary JSONs of `score --metrics …,boundary`; for HD95 and
    /// ASSD, distances, the smallest value is best).
    #[arg(
        long,
        value_enum,
        value_delimiter = ',',
        default_value = "precision,recall,jaccard"
    )]
    pub metrics: Vec<MeasureArg>,
    /// Measure of the overall column (default: jaccard if shown, else the first).
    #[arg(long, value_enum, value_name = "METRIC")]
    pub overall: Option<MeasureArg>,
    /// Class names for per-image CSVs in the legacy layout (which carry none).
    #[command(flatten)]
    pub classes: ClassArgs,
    /// Output format.
    #[arg(long, value_enum, default_value_t = CompareFormat::Table)]
    pub format: CompareFormat,
    /// Also write the table as JSON to FILE (the input of `plot classes`;
    /// `-`: to standard output, in place of the table).
    #[arg(long, value_name = "FILE")]
    pub json: Option<PathBuf>,
    /// Test whether each best cell is significantly better than the
    /// runner-up's (paired bootstrap over the images, paired by key; needs
    /// per-image CSVs as runs). Marked † in the table.
    #[arg(long)]
    pub paired: bool,
    /// Resamples of the paired bootstrap.
    #[arg(long, value_name = "N", default_value_t = 1000)]
    pub bootstrap: usize,
    /// Also require an approximate randomisation test with R shuffles.
    #[arg(long, value_name = "R", default_value_t = 0)]
    pub permutation: usize,
    /// Seed of the resampling.
    #[arg(long, default_value_t = 0)]
    pub seed: u64,
    /// Confidence level (the test's level is 1 − LEVEL).
    #[arg(long, value_name = "LEVEL", default_value_t = 0.95)]
    pub ci: f64,
    /// With --paired: correction for multiple comparisons over every tested
    /// best cell of the table (holm, bonferroni or none).
    #[arg(long, value_enum, value_name = "METHOD", default_value_t = super::significance::CorrectionArg::Holm)]
    pub correction: super::significance::CorrectionArg,
    #[command(flatten)]
    pub groups: GroupArgs,
    /// No warnings on stderr.
    #[arg(long, short = 'q')]
    pub quiet: bool,
}

/// A run's per-image values and classes, when it was read from a CSV.
type PerImage = Option<(
    Vec<affmetrics::per_image::ImageScores>,
    affmetrics::ClassSet,
)>;

/// Splits `MODEL:TESTSET=PATH`.
fn parse_run(spec: &str) -> Result<(String, String, PathBuf), CliError> {
    let (label, path) = spec
        .split_once('=')
        .ok_or_else(|| usage(format!("--run {spec:?}: expected MODEL:TESTSET=PATH")))?;
    let (model, set) = label.split_once(':').unwrap_or((label, ""));
    if model.trim().is_empty() || path.trim().is_empty() {
        return Err(usage(format!(
            "--run {spec:?}: expected MODEL:TESTSET=PATH"
        )));
    }
    Ok((
        model.trim().to_string(),
        set.trim().to_string(),
        PathBuf::from(path),
    ))
}

/// A JSON summary keeps the classes it was scored with: class options that
/// say otherwise are refused (not silently ignored).
fn check_json_classes(
    path: &Path,
    summary: &affmetrics::Summary,
    classes: &ClassArgs,
) -> Result<(), CliError> {
    if !classes.given() {
        return Ok(());
    }
    let mut names = classes
        .choice
        .class_names
        .clone()
        .unwrap_or_default()
        .into_iter()
        .map(|s| s.trim().to_string())
        .collect::<Vec<_>>();
    if names.is_empty() {
        // --classes N or --preset alone: the JSON's own names stand for them.
        names = summary.classes.iter().map(|c| c.name.clone()).collect();
    }
    let set = classes.class_set_or(Some(names))?;
    let json_names: Vec<&str> = summary.classes.iter().map(|c| c.name.as_str()).collect();
    let json_bg = summary.classes.iter().find(|c| c.background).map(|c| c.id);
    let want_names: Vec<&str> = set.names().iter().map(String::as_str).collect();
    let preset_or_names = classes.choice.class_names.is_some() || classes.choice.preset.is_some();
    if set.len() != json_names.len()
        || (preset_or_names && want_names != json_names)
        || set.background().map(usize::from) != json_bg
    {
        return Err(usage(format!(
            "{} was scored with {} classes [{}] (background {}), but the class options say {} classes [{}] (background {}): \
             a JSON summary keeps the classes it was made with; drop the class options, or compare per-image CSVs to relabel",
            path.display(),
            json_names.len(),
            json_names.join(", "),
            json_bg.map_or("none".into(), |b| b.to_string()),
            set.len(),
            want_names.join(", "),
            set.background().map_or("none".into(), |b| b.to_string()),
        )));
    }
    Ok(())
}

/// Loads a summary from a JSON document or a per-image CSV.
pub fn load_summary(
    path: &Path,
    classes: &ClassArgs,
) -> Result<(affmetrics::Summary, Option<String>, PerImage), CliError> {
    let is_json = path
        .extension()
        .is_some_and(|e| e.eq_ignore_ascii_case("json"));
    if is_json {
        let text = affmetrics::io::read_text_limited(path, 256 << 20)?;
        let affmetrics::summary::SummaryDocument {
            summary,
            input_sha256: hash,
        } = affmetrics::summary::parse_summary_json(path, &text)?;
        check_json_classes(path, &summary, classes)?;
        return Ok((summary, hash, None));
    }
    let table = read_per_image_csv(path)?;
    let acc = table
        .accumulate()
        .map_err(|e| CliError::Data(anyhow::anyhow!("{}: {e}", path.display())))?;
    let set = classes.class_set_for_files(
        table.class_names.clone(),
        table.classes,
        &path.display().to_string(),
    )?;
    let summary = acc.finish(&set);
    Ok((summary, None, Some((table.images, set))))
}

/// The measures of `--metrics` (each once, in the order given) and the
/// one `--overall` ranks by.
fn chosen_metrics(args: &CompareArgs) -> Result<(Vec<Measure>, Measure), CliError> {
    let mut metrics: Vec<Measure> = Vec::new();
    for m in args.metrics.iter().map(|&m| Measure::from(m)) {
        if !metrics.contains(&m) {
            metrics.push(m);
        }
    }
    if metrics.is_empty() {
        return Err(usage("--metrics needs at least one measure"));
    }
    let jaccard = Measure::Region(Metric::Jaccard);
    let overall = match &args.overall {
        Some(m) => Measure::from(*m),
        None if metrics.contains(&jaccard) => jaccard,
        None => metrics[0],
    };
    if args.paired {
        if let Some(m) = metrics.iter().chain([&overall]).find(|m| m.is_boundary()) {
            return Err(usage(format!(
                "--paired tests the region measures only: the {} column comes from summary JSONs, and a per-image CSV holds no band counts to resample; drop --paired or the boundary measures",
                m.name()
            )));
        }
    }
    Ok((metrics, overall))
}

/// `--paired`: the level and the resample counts.
fn check_paired(args: &CompareArgs) -> Result<(), CliError> {
    if args.paired && !(args.ci > 0.0 && args.ci < 1.0) {
        return Err(usage(format!(
            "--ci must lie strictly between 0 and 1, not {}",
            args.ci
        )));
    }
    args.groups.resampling()?;
    args.groups.require(args.paired, "--paired")?;
    if args.paired {
        check_resamples("--bootstrap", args.bootstrap, false)?;
        check_resamples("--permutation", args.permutation, true)?;
    }
    Ok(())
}

/// Loads every run (each model and test set once), warning of the
/// measures a run lacks; with the per-image values of each.
fn load_runs(
    args: &CompareArgs,
    specs: Vec<(String, String, PathBuf)>,
    metrics: &[Measure],
) -> Result<(Vec<Run>, Vec<PerImage>), CliError> {
    let mut runs = Vec::new();
    let mut per_image: Vec<PerImage> = Vec::new();
    for (model, test_set, path) in specs {
        if runs
            .iter()
            .any(|r: &Run| r.model == model && r.test_set == test_set)
        {
            return Err(usage(format!("run {model}:{test_set} is given twice")));
        }
        let (summary, input_sha256, images) = load_summary(&path, &args.classes)?;
        if args.paired && images.is_none() {
            return Err(usage(format!(
                "--paired needs per-image values: give {} as a per-image CSV (score --per-image), not a summary JSON",
                path.display()
            )));
        }
        per_image.push(images);
        for m in metrics {
            let has = match m {
                Measure::Region(Metric::Fwb) => summary.metrics.fwb,
                Measure::Region(_) => summary.metrics.jaccard,
                _ => summary.mean.boundary.is_some(),
            };
            if !has && !args.quiet {
                let hint = match m.is_boundary() {
                    true => " (the summary JSON of `score --metrics …,boundary` holds them)",
                    false => "",
                };
                eprintln!(
                    "warning: {} holds no {} values{hint}; its cells show n/a",
                    path.display(),
                    m.name()
                );
            }
        }
        runs.push(Run {
            model,
            test_set,
            summary,
            source: path,
            input_sha256,
        });
    }
    Ok((runs, per_image))
}

pub fn run(args: CompareArgs) -> Result<(), CliError> {
    let (metrics, overall) = chosen_metrics(&args)?;
    let specs = args
        .runs
        .iter()
        .map(|s| parse_run(s))
        .collect::<Result<Vec<_>, _>>()?;
    let mut inputs: Vec<&Path> = specs.iter().map(|s| s.2.as_path()).collect();
    inputs.extend(args.classes.files());
    let mut out = OutputPlan::new(&[("--json", &args.json)], &inputs)?;
    check_paired(&args)?;
    let (runs, per_image) = load_runs(&args, specs, &metrics)?;
    if !args.quiet {
        warn_on_different_test_sets(&runs);
    }
    let mut table = CompareTable::build(&runs, &metrics, overall);
    if args.paired {
        mark_significant(&mut table, &runs, &per_image, &args)?;
        let opts = affmetrics::stats::PairedOptions {
            level: args.ci,
            ..Default::default()
        };
        table.correct_tests(args.correction.into(), opts.alpha());
    }
    // `--json -`: the JSON document takes standard output.
    if let Some(p) = &args.json {
        out.add(p, report::compare_json(&table).into_bytes())?;
    }
    let text = match args.format {
        CompareFormat::Table => report::compare_text(&table),
        CompareFormat::Markdown => report::compare_markdown(&table),
        CompareFormat::Latex => report::compare_latex(&table),
        CompareFormat::Csv => report::compare_csv(&table),
        CompareFormat::Json => report::compare_json(&table),
    };
    out.finish(|| Some(text))?;
    Ok(())
}

/// Warns when runs on the "same" test set saw different files or image counts.
fn warn_on_different_test_sets(runs: &[Run]) {
    for (i, a) in runs.iter().enumerate() {
        for b in &runs[i + 1..] {
            if a.test_set != b.test_set {
                continue;
            }
            let differ = match (&a.input_sha256, &b.input_sha256) {
                (Some(x), Some(y)) => x != y,
                _ => a.summary.images != b.summary.images,
            };
            if differ {
                eprintln!(
                    "warning: {} ({} images) and {} ({} images) are both labelled {:?} but did not see the same files",
                    a.source.display(),
                    a.summary.images,
                    b.source.display(),
                    b.summary.images,
                    a.test_set
                );
            }
        }
    }
}

/// Marks the best cells that a paired test finds significantly better than
/// the runner-up (all computed p-values below 1 − level, difference > 0).
fn mark_significant(
    table: &mut CompareTable,
    runs: &[Run],
    per_image: &[PerImage],
    args: &CompareArgs,
) -> Result<(), CliError> {
    use affmetrics::stats::{PairedComparison, PairedOptions, compare_paired_by};
    let resampling = args.groups.resampling()?;
    use std::collections::HashMap;
    // Row r of group g is the r-th run with that test set, in order.
    let mut index: Vec<Vec<usize>> = Vec::new();
    for g in &table.groups {
        index.push(
            runs.iter()
                .enumerate()
                .filter(|(_, r)| r.test_set == g.test_set)
                .map(|(i, _)| i)
                .collect(),
        );
    }
    let opts = PairedOptions {
        resamples: args.bootstrap,
        permutations: args.permutation,
        level: args.ci,
        seed: args.seed,
    };
    let mut cache: HashMap<(usize, usize), PairedComparison> = HashMap::new();
    table.mark_significant(
        |g, best, runner, column| -> Result<Option<affmetrics::compare::TestOutcome>, CliError> {
            let (b, r) = (index[g][best], index[g][runner]);
            let (Some((ib, cb)), Some((ir, cr))) = (&per_image[b], &per_image[r]) else {
                return Ok(None);
            };
            if cb != cr {
                return Err(usage(format!(
                    "--paired: {} and {} use different classes",
                    runs[b].source.display(),
                    runs[r].source.display()
                )));
            }
            let pc = match cache.entry((r, b)) {
                std::collections::hash_map::Entry::Occupied(e) => e.into_mut(),
                std::collections::hash_map::Entry::Vacant(v) => {
                    let metrics = runs[b].summary.metrics;
                    let pc = compare_paired_by(ir, ib, cb, metrics, &opts, &resampling);
                    let pc = pc.map_err(|e| {
                        CliError::Data(anyhow::anyhow!(
                            "--paired: {} vs {}: {e}",
                            runs[r].source.display(),
                            runs[b].source.display()
                        ))
                    })?;
                    let what = format!(
                        "--paired: {} vs {}: ",
                        runs[r].source.display(),
                        runs[b].source.display()
                    );
                    super::groups::warn_few_groups(&what, &pc.unit, args.quiet);
                    v.insert(pc)
                }
            };
            let Measure::Region(metric) = column.metric else {
                return Ok(None);
            };
            let d = match &column.class {
                Some(name) => match cb.names().iter().position(|n| n == name) {
                    Some(id) => pc.class(id, metric),
                    None => return Ok(None),
                },
                None => pc.mean(metric),
            };
            Ok(Some(test_outcome(d, pc)))
        },
    )
}

/// The table's verdict on difference `d` of comparison `pc`: significant
/// only when the best run is ahead, with the larger p-value when both tests
/// ran.
fn test_outcome(
    d: &affmetrics::stats::Difference,
    pc: &affmetrics::stats::PairedComparison,
) -> affmetrics::compare::TestOutcome {
    let better = d.diff.value.is_some_and(|v| v > 0.0);
    let test = match (d.p_bootstrap.is_some(), d.p_permutation.is_some()) {
        (true, true) => "paired bootstrap + approximate randomisation (largest p)",
        (false, true) => "approximate randomisation",
        _ => "paired bootstrap",
    };
    let p_value = [d.p_bootstrap, d.p_permutation]
        .into_iter()
        .flatten()
        .reduce(f64::max);
    affmetrics::compare::TestOutcome {
        significant: better && d.significant(pc.alpha()) == Some(true),
        p_value,
        test: test.to_string(),
        unit: pc.unit.clone(),
    }
}
