//! `affmetrics sweep`: score models on every rescaled test set and tabulate
//! a measure against the scale factor.

use std::path::{Path, PathBuf};

use clap::Args;

use affmetrics::sweep::{
    CurveMeasure, FactorSet, SweepPoint, discover_sets, masks_dir, sweep_csv, sweep_pgfplots,
};
use affmetrics::{EvalOptions, FolderRun, PairOptions};

use super::common::{
    BootstrapArgs, ClassArgs, CliError, CurveArg, InputArgs, MetricArgs, OutputPlan, RunArgs,
    check_interrupt, progress_bar, thread_pool, usage,
};
use super::labels::LabelArgs;

/// Score models on rescaled test sets and tabulate a measure against scale.
///
/// GT_ROOT holds the sets that `affmetrics rescale --factors` wrote
/// (`GT_ROOT/x0.5/masks`, `GT_ROOT/x1/masks`, …). Each model's PRED_ROOT holds
/// its predictions on each set under the same folder names, either directly
/// (`PRED_ROOT/x0.5/…`) or in a `masks` subfolder (`PRED_ROOT/x0.5/masks/…`),
/// with the same file names as the annotations.
#[derive(Debug, Args)]
#[command(
    after_help = "Example:\n  affmetrics sweep --gt-root umd_scales/ --model CNN=preds/cnn/ \\\n      --model M2F-AFF=preds/m2f/ --preset umd --out sweep.csv \\\n      --pgfplots sweep.txt"
)]
pub struct SweepArgs {
    /// Root of the rescaled annotation sets (x0.5/, x1/, …).
    #[arg(long, value_name = "DIR")]
    pub gt_root: PathBuf,
    /// A model and the root of its predictions: NAME=PRED_ROOT (repeat).
    #[arg(long = "model", value_name = "NAME=PRED_ROOT", required = true)]
    pub models: Vec<String>,
    #[command(flatten)]
    pub classes: ClassArgs,
    #[command(flatten)]
    pub input: InputArgs,
    #[command(flatten)]
    pub metrics: MetricArgs,
    #[command(flatten)]
    pub labels: LabelArgs,
    /// The measure whose mean the pgfplots table and the printed table show.
    #[arg(long, value_enum, value_name = "METRIC", default_value = "jaccard")]
    pub metric: CurveArg,
    /// Write the long table (model,factor,class,jaccard,precision,recall,fwb;
    /// then boundary_iou,bf with boundary in --metrics).
    #[arg(long, value_name = "FILE.csv")]
    pub out: Option<PathBuf>,
    /// Write the pgfplots table (CoID factor <models…>, mean in percent).
    #[arg(long, value_name = "FILE")]
    pub pgfplots: Option<PathBuf>,
    /// Skip a factor folder a model lacks instead of failing.
    #[arg(long)]
    pub allow_missing: bool,
    /// Suffix stripped from prediction file stems before pairing.
    #[arg(long, value_name = "SUFFIX")]
    pub pred_suffix: Option<String>,
    /// Suffix stripped from annotation file stems before pairing.
    #[arg(long, value_name = "SUFFIX")]
    pub gt_suffix: Option<String>,
    #[command(flatten)]
    pub bootstrap: BootstrapArgs,
    #[command(flatten)]
    pub run: RunArgs,
}

/// The models' names and prediction roots, each name once and each with
/// its own pgfplots column.
fn parse_models(args: &SweepArgs) -> Result<Vec<(String, PathBuf)>, CliError> {
    let mut models: Vec<(String, PathBuf)> = Vec::new();
    for spec in &args.models {
        let (name, root) = spec
            .split_once('=')
            .filter(|(n, r)| !n.trim().is_empty() && !r.trim().is_empty())
            .ok_or_else(|| usage(format!("--model {spec:?}: expected NAME=PRED_ROOT")))?;
        if models.iter().any(|(n, _)| n == name.trim()) {
            return Err(usage(format!("model {name:?} is given twice")));
        }
        let name = name.trim().to_string();
        let column = affmetrics::sweep::pgfplots_name(&name);
        if let Some((other, _)) = models
            .iter()
            .find(|(n, _)| affmetrics::sweep::pgfplots_name(n) == column)
        {
            return Err(usage(format!(
                "models {other:?} and {name:?} would share the pgfplots column {column:?}; rename one"
            )));
        }
        models.push((name, PathBuf::from(root.trim())));
    }
    Ok(models)
}

/// One model on one set: the folders to pair.
struct Job {
    model: String,
    set: FactorSet,
    pred_dir: PathBuf,
    gt_dir: PathBuf,
}

/// Resolves every model's folder for every set first, so a missing one
/// fails before any work (or is skipped with `--allow-missing`).
fn resolve_jobs(
    args: &SweepArgs,
    models: &[(String, PathBuf)],
    sets: &[FactorSet],
) -> Result<Vec<Job>, CliError> {
    let mut jobs = Vec::new();
    for (model, root) in models {
        // A model's folders pair with the annotation sets by factor value
        // (`x0.50` is `x0.5`), not by spelling.
        let own = match affmetrics::sweep::discover_sets(root) {
            Ok(own) => own,
            Err(_) if args.allow_missing => Vec::new(),
            Err(e) => return Err(e.into()),
        };
        for set in sets {
            let name = own
                .iter()
                .find(|m| m.value == set.value)
                .map_or(set.name.as_str(), |m| m.name.as_str());
            let dir = root.join(name);
            if !dir.is_dir() {
                if args.allow_missing {
                    if !args.run.quiet {
                        eprintln!(
                            "warning: {model}: no folder {} (skipped, --allow-missing)",
                            dir.display()
                        );
                    }
                    continue;
                }
                return Err(CliError::Data(anyhow::anyhow!(
                    "model {model}: folder {} is missing (predictions for set {}); use --allow-missing to skip it",
                    dir.display(),
                    set.name
                )));
            }
            jobs.push(Job {
                model: model.clone(),
                set: set.clone(),
                pred_dir: masks_dir(&dir),
                gt_dir: masks_dir(&args.gt_root.join(&set.name)),
            });
        }
    }
    Ok(jobs)
}

/// What scoring every job shares: the run each job repeats on its folders.
struct Scoring<'a> {
    args: &'a SweepArgs,
    template: FolderRun,
    pool: &'a rayon::ThreadPool,
}

/// Scores one model on one set: its summary, with intervals when asked.
fn score_job(job: Job, scoring: &Scoring) -> Result<SweepPoint, CliError> {
    let args = scoring.args;
    let run = FolderRun {
        pred_dir: job.pred_dir,
        gt_dir: job.gt_dir,
        ..scoring.template.clone()
    };
    let paired = run.pair()?;
    let bar = progress_bar(
        paired.pairs().len() as u64,
        args.run.quiet,
        &format!("{} {}", job.model, job.set.name),
    );
    let result = scoring
        .pool
        .install(|| paired.evaluate(&|| bar.inc(1), |_| check_interrupt()));
    bar.finish_and_clear();
    Ok(SweepPoint {
        model: job.model,
        set: job.set,
        summary: result?.summary,
    })
}

/// The pgfplots table, aligned for the terminal (without the CoID column).
fn terminal_table(pgf: &str, metric: CurveMeasure) -> String {
    let rows: Vec<Vec<&str>> = pgf
        .lines()
        .map(|l| l.split(' ').skip(1).collect())
        .collect();
    let widths: Vec<usize> = (0..rows[0].len())
        .map(|i| rows.iter().map(|r| r[i].len()).max().unwrap_or(0))
        .collect();
    let mut text = format!("mean {} (%) per scale factor\n", metric.short());
    for r in &rows {
        let cells: Vec<String> = r
            .iter()
            .zip(&widths)
            .map(|(c, w)| format!("{c:>w$}"))
            .collect();
        text.push_str(&cells.join("  "));
        text.push('\n');
    }
    text
}

pub fn run(args: SweepArgs) -> Result<(), CliError> {
    let conventions = args.classes.named_conventions(
        "a sweep's runs share one class list, so its per-class rows line up; each run would infer its own",
    )?;
    let classes = conventions.classes.clone();
    args.input.check()?;
    let metric = CurveMeasure::from(args.metric);
    let metrics = args.metrics.metric_set();
    let boundary = args.metrics.boundary()?;
    if !metric.computed(metrics, boundary.is_some()) {
        return Err(usage(format!(
            "--metric {} is not among the --metrics computed",
            metric.name()
        )));
    }
    let models = parse_models(&args)?;
    let mut inputs: Vec<&Path> = vec![args.gt_root.as_path()];
    inputs.extend(models.iter().map(|(_, p)| p.as_path()));
    inputs.extend(args.classes.files().chain(args.labels.files()));
    let mut out = OutputPlan::new(
        &[("--out", &args.out), ("--pgfplots", &args.pgfplots)],
        &inputs,
    )?;

    let sets = discover_sets(&args.gt_root)?;
    let jobs = resolve_jobs(&args, &models, &sets)?;
    let (labels, _) = args.labels.mapping(&conventions)?;
    let template = FolderRun {
        pairing: PairOptions {
            pred_suffix: args.pred_suffix.clone(),
            gt_suffix: args.gt_suffix.clone(),
            allow_missing: false,
            hidden: args.input.hidden,
        },
        eval: EvalOptions {
            metrics,
            fbeta: args.metrics.fbeta()?,
            max_pixels: args.input.max_pixels,
            labels,
            boundary,
            ..EvalOptions::new(classes.clone())
        },
        bootstrap: args
            .bootstrap
            .options()?
            .map(|b| (b, affmetrics::stats::Resampling::Images)),
        ..FolderRun::new(&args.gt_root, &args.gt_root, classes.clone())
    };
    let pool = thread_pool(args.run.jobs)?;
    let scoring = Scoring {
        args: &args,
        template,
        pool: &pool,
    };
    let points = jobs
        .into_iter()
        .map(|job| score_job(job, &scoring))
        .collect::<Result<Vec<_>, CliError>>()?;
    let names: Vec<String> = models.iter().map(|(n, _)| n.clone()).collect();
    let pgf = sweep_pgfplots(&names, &sets, &points, metric);
    // Both files or neither; an output given as `-` takes stdout.
    if let Some(p) = &args.out {
        out.add(p, sweep_csv(&points).into_bytes())?;
    }
    if let Some(p) = &args.pgfplots {
        out.add(p, pgf.clone().into_bytes())?;
    }
    out.finish(|| Some(terminal_table(&pgf, metric)))?;
    Ok(())
}
