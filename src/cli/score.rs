//! `affmetrics score PRED_DIR GT_DIR`: pair, evaluate, summarise, render.

use std::path::PathBuf;

use clap::Args;

use affmetrics::dataset::Shard;
use affmetrics::labels::Conventions;
use affmetrics::per_image::{LegacyCsvWriter, LongCsvWriter};
use affmetrics::report;
use affmetrics::run::{OptionError, Spelling};
use affmetrics::stats::{BinEdges, Resampling};
use affmetrics::{FolderRun, RunRequest, RunResult};

use super::class_args::{refuse_when_inferred, tell_inferred};
use super::common::PairArgs;
use super::common::{
    AverageArgs, BootstrapArgs, ClassArgs, CliError, FormatArg, InputArgs, MetricArgs, OutputPlan,
    OutputSink, RunArgs, SummaryOutputArgs, check_interrupt, named, progress_bar, thread_pool,
    usage,
};
use super::confusion::ConfusionArgs;
use super::groups::{GroupArgs, warn_few_groups};
use super::labels::LabelArgs;

/// Score predicted label masks against annotations.
///
/// Files are paired by relative path without extension (`a/0001.png` pairs
/// with `a/0001.npy`); masks are 8/16-bit grayscale or palette PNGs (read as
/// palette indices) or 2-D NPY arrays of class ids. Dataset-level values sum
/// the per-image counts first, then divide (J = ΣTP / (ΣTP+ΣFP+ΣFN)); the
/// mean is over the non-background classes whose value is defined.
#[derive(Debug, Args)]
#[command(
    after_help = "Examples:\n  affmetrics score preds/ gt/ --preset umd\n  affmetrics score preds/ gt/   # classes inferred from the ids seen\n  affmetrics score preds/ gt/ --class-names background,graspable,contain,arm \\\n      --per-image per_image.csv --json summary.json\n  affmetrics score preds/ gt/ --classes 8 --gt-suffix _label \\\n      --per-image-legacy legacy.csv --format markdown\n  affmetrics score preds/ gt/ --preset umd --worst 10 --json summary.json"
)]
pub struct ScoreArgs {
    /// Directory of predicted masks (searched recursively).
    pub pred_dir: PathBuf,
    /// Directory of annotation masks (searched recursively).
    pub gt_dir: PathBuf,
    #[command(flatten)]
    pub classes: ClassArgs,
    #[command(flatten)]
    pub input: InputArgs,
    #[command(flatten)]
    pub output: SummaryOutputArgs,
    #[command(flatten)]
    pub pairing: PairArgs,
    #[command(flatten)]
    pub metrics: MetricArgs,
    /// Write per-image, per-class values to FILE: one row per image and class,
    /// `image,class,tp,fp,fn,tn,iou,tpw,fpw,fnw,fwb` (class by name; empty
    /// cells where undefined or not computed).
    #[arg(long, value_name = "FILE.csv")]
    pub per_image: Option<PathBuf>,
    /// Write per-image values in the paper evaluator's wide layout to FILE.
    #[arg(long, value_name = "FILE.csv")]
    pub per_image_legacy: Option<PathBuf>,
    /// Score only shard K of N: the K-th of N contiguous slices of the pairs
    /// sorted by key (the N shards partition the set exactly).
    #[arg(long, value_name = "K/N")]
    pub shard: Option<Shard>,
    /// Write the mergeable partial state (counts and exact F-beta sums) to
    /// FILE; combine states with `affmetrics merge`.
    #[arg(long, value_name = "FILE.json")]
    pub save_state: Option<PathBuf>,
    #[command(flatten)]
    pub bootstrap: BootstrapArgs,
    #[command(flatten)]
    pub groups: GroupArgs,
    /// Also report the measures per bin of annotation occupancy: bin edges in
    /// percent of the image, e.g. `0,1,2,5,10,20,100` (bin k holds
    /// e_k <= x < e_k+1; the last bin includes its upper edge).
    #[arg(long, value_name = "E0,E1,…")]
    pub occupancy_bins: Option<String>,
    /// Class ids counted as object pixels for --occupancy-bins (default:
    /// every class but the background).
    #[arg(long, value_name = "ID,ID,…", value_delimiter = ',')]
    pub object_classes: Option<Vec<u16>>,
    /// Write the per-bin values to FILE (long CSV).
    #[arg(long, value_name = "FILE.csv", requires = "occupancy_bins")]
    pub bins_csv: Option<PathBuf>,
    #[command(flatten)]
    pub worst: super::worst::WorstArgs,
    #[command(flatten)]
    pub average: AverageArgs,
    #[command(flatten)]
    pub labels: LabelArgs,
    #[command(flatten)]
    pub confusion: ConfusionArgs,
    #[command(flatten)]
    pub run: RunArgs,
}

pub fn run(args: ScoreArgs) -> Result<(), CliError> {
    let (conventions, inferred) = args.classes.conventions_or_inferred()?;
    let classes = conventions.classes.clone();
    let labels = &args.labels;
    refuse_when_inferred(
        inferred,
        &[
            ("--per-image", args.per_image.is_some()),
            ("--per-image-legacy", args.per_image_legacy.is_some()),
            ("--label-map", labels.label_map.is_some()),
            ("--reduce-zero-label", labels.reduce_zero_label),
        ],
    )?;
    args.input.check()?;
    args.worst.collector(&classes, args.metrics.metric_set())?;
    args.confusion.check()?;
    let mut out = check_paths(&args)?;
    let run = folder_run(&args, &conventions, inferred)?;
    let metrics = run.eval.metrics;
    let (result, PerImageFiles { long, legacy }) = evaluate(&args, run, &out)?;
    tell_inferred(result.inferred.as_ref(), args.run.quiet);
    let classes = result.classes.clone();
    if let Some(b) = &result.bootstrap {
        warn_few_groups("", &b.unit, args.run.quiet);
    }
    let RunResult {
        summary,
        info,
        accumulator: acc,
        bins: binned,
        worst,
        state,
        ..
    } = result;
    // Everything computed: commit every file (all or none), then print.
    if let (Some(w), Some(p)) = (long, &args.per_image) {
        out.add_sink(w.finish().map_err(|e| named(e, p))?);
    }
    if let (Some(w), Some(p)) = (legacy, &args.per_image_legacy) {
        out.add_sink(w.finish().map_err(|e| named(e, p))?);
    }
    if let (Some(p), Some(b)) = (&args.bins_csv, &binned) {
        out.add(p, report::bins_csv(b).into_bytes())?;
    }
    if let (Some(p), Some(state)) = (&args.save_state, state) {
        let text = serde_json::to_string(&state).map_err(|e| CliError::Data(e.into()))?;
        out.add(p, text.into_bytes())?;
    }
    if let (Some(p), Some(m)) = (&args.confusion.confusion, acc.matrix()) {
        if let Some(doc) = args.confusion.render(m, &classes)? {
            out.add(p, doc)?;
        }
    }
    debug_assert_eq!(
        out.has_stdout_document(),
        out.stdout_flag().is_some_and(|f| f != "--json")
    );
    let mut output = args.output.clone();
    output.average = args.average.average();
    // After the table: the worst lists, then the occupancy bins.
    out.finish_summary(&summary, &output, &info, || {
        let mut tail = String::new();
        if let Some(w) = &worst {
            tail += &super::worst::worst_text(w, args.output.format);
        }
        let bins = binned.as_ref().and_then(|b| match args.output.format {
            FormatArg::Table => Some(report::bins_table(b, metrics, false)),
            FormatArg::Markdown => Some(report::bins_table(b, metrics, true)),
            _ => None,
        });
        if let Some(t) = bins {
            tail += &format!("\nby annotation occupancy:\n{t}");
        }
        tail
    })
}

/// The outputs, checked: one `-` at most, and none onto what the run reads.
fn check_paths(args: &ScoreArgs) -> Result<OutputPlan, CliError> {
    let mut inputs = vec![args.pred_dir.as_path(), args.gt_dir.as_path()];
    inputs.extend(args.classes.files().chain(args.labels.files()));
    let plan = OutputPlan::new(
        &[
            ("--json", &args.output.json),
            ("--per-image", &args.per_image),
            ("--per-image-legacy", &args.per_image_legacy),
            ("--save-state", &args.save_state),
            ("--bins-csv", &args.bins_csv),
            ("--confusion", &args.confusion.confusion),
        ],
        &inputs,
    )?;
    if !args.run.quiet
        && args.pred_dir.exists()
        && args.pred_dir.canonicalize().ok() == args.gt_dir.canonicalize().ok()
    {
        eprintln!(
            "warning: PRED_DIR and GT_DIR are the same directory: every score will be perfect"
        );
    }
    Ok(plan)
}

/// The run the arguments describe (inferring its classes when `inferred`),
/// every argument checked (by the library's [`RunRequest`]) before any file
/// is read.
fn folder_run(
    args: &ScoreArgs,
    conventions: &Conventions,
    inferred: bool,
) -> Result<FolderRun, CliError> {
    let spelled = |e: OptionError| usage(e.message(Spelling::Flags));
    let bins = match &args.occupancy_bins {
        Some(s) => Some(BinEdges::parse(s).map_err(|e| usage(format!("--occupancy-bins: {e}")))?),
        None => None,
    };
    let group_by = match args.groups.resampling()? {
        Resampling::Groups(g) => Some(g),
        Resampling::Images => None,
    };
    let request = RunRequest {
        pairing: args.pairing.options(args.input.hidden),
        metrics: args.metrics.metric_set(),
        fbeta: args.metrics.fbeta()?,
        boundary: args.metrics.boundary_request(),
        boundary_iou_only: args.metrics.boundary_iou_only(),
        max_pixels: args.input.max_pixels,
        labels: args.labels.mapping(conventions)?,
        average: args.average.average(),
        undefined_as: args.average.undefined_as(),
        confusion: args.confusion.confusion.is_some(),
        save_state: args.save_state.is_some(),
        shard: args.shard,
        bootstrap: args.bootstrap.options()?,
        group_by,
        occupancy_bins: bins,
        object_classes: args.object_classes.clone(),
        bins_csv: args.bins_csv.is_some(),
        worst: args.worst.worst,
        infer_classes: inferred,
        ..RunRequest::new(&args.pred_dir, &args.gt_dir, conventions.classes.clone())
    };
    request.folder_run().map_err(spelled)
}

/// Pairs the folders (warning of what was left unpaired), then evaluates,
/// streaming the per-image files.
fn evaluate(
    args: &ScoreArgs,
    run: FolderRun,
    out: &OutputPlan,
) -> Result<(RunResult, PerImageFiles), CliError> {
    let classes = run.eval.classes.clone();
    let boundary = run.eval.boundary;
    let paired = run.pair()?;
    let pairing = paired.pairing();
    if !args.run.quiet {
        for what in &pairing.unmatched_suffixes {
            eprintln!("warning: {what}");
        }
    }
    let skipped = (pairing.unpaired_pred.len(), pairing.unpaired_gt.len());
    if (skipped.0 > 0 || skipped.1 > 0) && !args.run.quiet {
        eprintln!(
            "warning: skipped {} unpaired prediction(s) and {} unpaired annotation(s) (--allow-missing)",
            skipped.0, skipped.1
        );
    }

    let mut long = match &args.per_image {
        Some(p) => Some(LongCsvWriter::with_boundary(
            out.sink(p)?,
            &classes,
            boundary.is_some(),
        )?),
        None => None,
    };
    let mut legacy = match &args.per_image_legacy {
        Some(p) => Some(LegacyCsvWriter::new(out.sink(p)?, &classes)?),
        None => None,
    };

    let bar = progress_bar(paired.pairs().len() as u64, args.run.quiet, "scoring");
    let pool = thread_pool(args.run.jobs)?;
    let result = pool.install(|| {
        paired.evaluate(&|| bar.inc(1), |rec| {
            check_interrupt()?;
            if let (Some(w), Some(p)) = (long.as_mut(), &args.per_image) {
                w.write(rec).map_err(|e| named(e, p))?;
            }
            if let (Some(w), Some(p)) = (legacy.as_mut(), &args.per_image_legacy) {
                w.write(rec).map_err(|e| named(e, p))?;
            }
            Ok(())
        })
    });
    bar.finish_and_clear();
    let result = result?;
    check_interrupt()?;
    Ok((result, PerImageFiles { long, legacy }))
}

/// The per-image files streamed during the run, finished at the end.
struct PerImageFiles {
    long: Option<LongCsvWriter<OutputSink>>,
    legacy: Option<LegacyCsvWriter<OutputSink>>,
}
