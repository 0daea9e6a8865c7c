//! `affmetrics report`: score (or read back a run) and write one
//! self-contained HTML page.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use clap::Args;
use serde_json::Value;

use affmetrics::dataset::Pair;
use affmetrics::html::{OverlayImages, ReportData, report_html};
use affmetrics::labels::Conventions;
use affmetrics::overlay::OverlayOptions;
use affmetrics::per_image::{ImageScores, read_per_image_csv};
use affmetrics::run::default_objects;
use affmetrics::stats::BinEdges;
use affmetrics::stats::Resampling;
use affmetrics::summary::Summary;
use affmetrics::{ClassSet, EvalOptions, FolderRun, Metric, PairOptions, WorstImages};

use super::class_args::{refuse_when_inferred, tell_inferred};
use super::common::PairArgs;
use super::common::{
    BootstrapArgs, ClassArgs, CliError, InputArgs, MetricArgs, OutputPlan, RunArgs,
    check_interrupt, progress_bar, thread_pool, usage,
};
use super::labels::LabelArgs;

/// Width of the thumbnails and of the enlarged overlays, at most.
const THUMB_WIDTH: usize = 220;
const FULL_WIDTH: usize = 1200;

/// Write a self-contained HTML report: summary, figures, worst images.
///
/// One file that opens from disk with no network: the run's provenance
/// (version, options, input hash), the summary table (with intervals under
/// --bootstrap), per-class bars, the per-class counts, the occupancy box
/// plot and the measures per occupancy bin, the worst images per class with
/// their overlays (select one to enlarge), and a per-image table sorted by
/// a column header and filtered by key. Figures and pictures are embedded.
/// From folders it scores them first; with --from it reads a run back
/// (overlays then need PRED_DIR and GT_DIR too).
#[derive(Debug, Args)]
#[command(
    after_help = "Examples:\n  affmetrics report preds/ gt/ --preset umd -o report.html\n  affmetrics report preds/ gt/ --images rgb/ --preset umd \\\n      --bootstrap 1000 -o report.html\n  affmetrics report --from summary.json --per-image pi.csv \\\n      -o report.html"
)]
pub struct ReportArgs {
    /// Directory of predicted masks (optional with --from: for overlays).
    pub pred_dir: Option<PathBuf>,
    /// Directory of annotation masks (optional with --from: for overlays).
    pub gt_dir: Option<PathBuf>,
    /// The HTML file to write.
    #[arg(long, short = 'o', value_name = "FILE.html")]
    pub output: PathBuf,
    /// Read the run back from its JSON summary (`score --json`) instead of
    /// scoring; needs --per-image.
    #[arg(long, value_name = "FILE.json", requires = "per_image")]
    pub from: Option<PathBuf>,
    /// The run's per-image CSV (`score --per-image`), with --from.
    #[arg(long, value_name = "FILE.csv", requires = "from")]
    pub per_image: Option<PathBuf>,
    /// Directory of RGB images under the overlays, matched by key.
    #[arg(long, value_name = "DIR")]
    pub images: Option<PathBuf>,
    /// Suffix stripped from image file stems before matching (e.g. `_rgb`).
    #[arg(long, value_name = "SUFFIX")]
    pub image_suffix: Option<String>,
    /// Images listed per class among the worst.
    #[arg(long, value_name = "K", default_value_t = 5)]
    pub worst: usize,
    /// The most overlays embedded (the worst lists' images, in list order).
    #[arg(long, value_name = "N", default_value_t = 50)]
    pub max_images: usize,
    /// Occupancy bin edges in percent (when scoring folders).
    #[arg(long, value_name = "E0,E1,…", default_value = "0,1,2,5,10,20,100")]
    pub occupancy_bins: String,
    #[command(flatten)]
    pub classes: ClassArgs,
    #[command(flatten)]
    pub labels: LabelArgs,
    #[command(flatten)]
    pub pairing: PairArgs,
    #[command(flatten)]
    pub metrics: MetricArgs,
    #[command(flatten)]
    pub bootstrap: BootstrapArgs,
    #[command(flatten)]
    pub input: InputArgs,
    #[command(flatten)]
    pub run: RunArgs,
}

/// A run's values, scored here or read back.
struct Run {
    classes: ClassSet,
    summary: Summary,
    document: Value,
    images: Vec<ImageScores>,
    occupancies: Option<Vec<f64>>,
    pairs: Vec<Pair>,
    /// The confusion matrix, when the report scored the folders itself.
    matrix: Option<affmetrics::ConfusionMatrix>,
    /// The label conventions (read once; the overlays use them too).
    labels: affmetrics::LabelMapping,
}

pub fn run(args: ReportArgs) -> Result<(), CliError> {
    args.input.check()?;
    super::worst::WorstArgs {
        worst: Some(args.worst),
    }
    .check()?;
    if args.max_images > 10_000 {
        return Err(usage(format!(
            "--max-images {}: at most 10000 overlays fit in one page",
            args.max_images
        )));
    }
    let m = args.metrics.metric_set();
    if args.from.is_none() && !(m.jaccard || m.fwb) {
        return Err(usage(
            "--metrics none: a report needs measures (jaccard, fwb or all)",
        ));
    }
    let edges = BinEdges::parse(&args.occupancy_bins)
        .map_err(|e| usage(format!("--occupancy-bins: {e}")))?;
    let dirs = match (&args.pred_dir, &args.gt_dir) {
        (Some(p), Some(g)) => Some((p.clone(), g.clone())),
        (None, None) if args.from.is_some() => None,
        _ => {
            return Err(usage(
                "give PRED_DIR and GT_DIR (or --from summary.json --per-image pi.csv)",
            ));
        }
    };
    let mut inputs: Vec<&Path> = Vec::new();
    if let Some((p, g)) = &dirs {
        inputs.extend([p.as_path(), g.as_path()]);
    }
    inputs.extend(args.images.as_deref());
    inputs.extend(args.from.as_deref());
    inputs.extend(args.per_image.as_deref());
    inputs.extend(args.classes.files().chain(args.labels.files()));
    let mut out = OutputPlan::files_only(&[&args.output], &inputs)?;
    let pool = thread_pool(args.run.jobs)?;
    let run = match &args.from {
        Some(from) => read_back(&args, from, dirs.as_ref())?,
        None => pool.install(|| score(&args, dirs.as_ref()))?,
    };
    let metrics = run.summary.metrics;
    let mut worst = WorstImages::new(&run.classes, metrics, args.worst);
    for im in &run.images {
        worst.add(&im.key, im.counts.as_deref(), im.fwb.as_deref());
    }
    let bins = match &run.occupancies {
        Some(occ) => Some(affmetrics::stats::occupancy_bins(
            &run.images,
            occ,
            &edges,
            &run.classes,
            metrics,
        )?),
        None => None,
    };
    let overlays = pool.install(|| draw_overlays(&args, &run, &worst))?;
    let data = ReportData {
        summary: &run.summary,
        document: &run.document,
        classes: &run.classes,
        images: &run.images,
        occupancies: run.occupancies.as_deref(),
        bins: bins.as_ref(),
        worst: &worst,
        overlays: &overlays,
        confusion: run.matrix.as_ref(),
    };
    let html = report_html(&data).map_err(|e| CliError::Data(e.into()))?;
    check_interrupt()?;
    let kb = html.len().div_ceil(1024);
    out.add(&args.output, html.into_bytes())?;
    out.finish(|| None)?;
    if !args.run.quiet {
        eprintln!(
            "wrote {} ({} KB, {} overlay(s))",
            args.output.display(),
            kb,
            overlays.len()
        );
    }
    Ok(())
}

fn pair_options(args: &ReportArgs) -> PairOptions {
    args.pairing.options(args.input.hidden)
}

/// Scores the folders as `score` does (with occupancy and the bootstrap).
fn score(args: &ReportArgs, dirs: Option<&(PathBuf, PathBuf)>) -> Result<Run, CliError> {
    let (conventions, inferred) = args.classes.conventions_or_inferred()?;
    let classes = conventions.classes.clone();
    let metrics = args.metrics.metric_set();
    let Some((pred, gt)) = dirs else {
        return Err(usage("give PRED_DIR and GT_DIR"));
    };
    refuse_when_inferred(
        inferred,
        &[
            ("--label-map", args.labels.label_map.is_some()),
            ("--reduce-zero-label", args.labels.reduce_zero_label),
        ],
    )?;
    let (labels, labels_config) = args.labels.mapping(&conventions)?;
    let run = FolderRun {
        pairing: pair_options(args),
        eval: EvalOptions {
            metrics,
            fbeta: args.metrics.fbeta()?,
            occupancy: Some(default_objects(&classes)),
            max_pixels: args.input.max_pixels,
            confusion_matrix: metrics.jaccard,
            labels: labels.clone(),
            boundary: args.metrics.boundary()?,
            infer_classes: inferred,
            ..EvalOptions::new(classes.clone())
        },
        labels_config,
        bootstrap: args.bootstrap.options()?.map(|b| (b, Resampling::Images)),
        keep_images: true,
        command: Some("report".into()),
        ..FolderRun::new(pred, gt, classes.clone())
    };
    let paired = run.pair()?;
    let bar = progress_bar(paired.pairs().len() as u64, args.run.quiet, "scoring");
    let result = paired.evaluate(&|| bar.inc(1), |_| check_interrupt());
    bar.finish_and_clear();
    let result = result?;
    tell_inferred(result.inferred.as_ref(), args.run.quiet);
    Ok(Run {
        classes: result.classes.clone(),
        document: result.document(),
        matrix: result.accumulator.matrix().cloned(),
        summary: result.summary,
        images: result.images,
        occupancies: result.occupancies,
        pairs: result.pairs,
        labels,
    })
}

/// Reads a run back from its JSON summary and per-image CSV.
fn read_back(
    args: &ReportArgs,
    from: &Path,
    dirs: Option<&(PathBuf, PathBuf)>,
) -> Result<Run, CliError> {
    let text = affmetrics::io::read_text_limited(from, 256 << 20)?;
    let parsed = affmetrics::parse_summary_json(from, &text)?;
    let document: Value = serde_json::from_str(&text).map_err(|e| CliError::Data(e.into()))?;
    let Some(pi) = &args.per_image else {
        return Err(usage("--from needs --per-image FILE.csv"));
    };
    let table = read_per_image_csv(pi)?;
    let names: Vec<String> = parsed
        .summary
        .classes
        .iter()
        .map(|c| c.name.clone())
        .collect();
    let background = parsed
        .summary
        .classes
        .iter()
        .position(|c| c.background)
        .map(|b| b as u16);
    let conventions = args.classes.conventions_for_files(
        Some(names),
        table.classes,
        &pi.display().to_string(),
    )?;
    let classes = conventions.classes;
    let classes = if args.classes.given() {
        classes
    } else {
        classes
            .with_background(background)
            .map_err(|e| usage(e.to_string()))?
    };
    if table.metrics != parsed.summary.metrics {
        return Err(CliError::Data(anyhow::anyhow!(
            "{} and {} hold different measures: are they of the same run?",
            from.display(),
            pi.display()
        )));
    }
    let labels = args
        .labels
        .mapping(&Conventions {
            classes: classes.clone(),
            labels: conventions.labels,
        })?
        .0;
    let pairs = match dirs {
        Some((p, g)) => affmetrics::pair_directories(p, g, &pair_options(args))?.pairs,
        None => Vec::new(),
    };
    Ok(Run {
        classes,
        summary: parsed.summary,
        document,
        images: table.images,
        occupancies: None,
        pairs,
        matrix: None,
        labels,
    })
}

/// Draws the overlays of the worst lists' images (at most --max-images in
/// all, in list order), each with its list's class only (the overall list:
/// every class), when the pairs are known.
fn draw_overlays(
    args: &ReportArgs,
    run: &Run,
    worst: &WorstImages,
) -> Result<BTreeMap<(Option<usize>, String), OverlayImages>, CliError> {
    let metric = if run.summary.metrics.jaccard {
        Metric::Jaccard
    } else {
        Metric::Fwb
    };
    let by_key: BTreeMap<&str, &Pair> = run.pairs.iter().map(|p| (p.key.as_str(), p)).collect();
    // (class of the list, its pairs), within the overall budget.
    let mut budget = args.max_images;
    let mut lists: Vec<(Option<usize>, Vec<Pair>)> = Vec::new();
    for list in worst.lists(metric) {
        let pairs: Vec<Pair> = list
            .images
            .iter()
            .filter_map(|im| by_key.get(im.key.as_str()).map(|p| (*p).clone()))
            .take(budget)
            .collect();
        budget -= pairs.len();
        if !pairs.is_empty() {
            lists.push((list.class, pairs));
        }
    }
    if lists.is_empty() {
        return Ok(BTreeMap::new());
    }
    let all: Vec<Pair> = lists.iter().flat_map(|(_, p)| p.iter().cloned()).collect();
    let images = match &args.images {
        Some(dir) => Some(super::overlay::images_of(
            &all,
            dir,
            args.image_suffix.as_deref(),
            args.input.hidden,
        )?),
        None => None,
    };
    let evaluator = super::overlay::overlay_evaluator(
        &run.classes,
        false,
        args.input.max_pixels,
        run.labels.clone(),
    );
    let mut out = BTreeMap::new();
    for (class, pairs) in lists {
        let opts = OverlayOptions {
            classes: run.classes.clone(),
            chosen: class.map_or_else(|| run.classes.foreground().collect(), |c| vec![c]),
            side_by_side: false,
        };
        let drawn = super::overlay::draw_each(
            &pairs,
            images.as_ref(),
            &evaluator,
            &opts,
            |pair, picture| {
                let png = |p: affmetrics::overlay::Picture| {
                    p.to_png()
                        .map_err(|e| affmetrics::Error::io(&args.output, e))
                };
                Ok((
                    (class, pair.key.clone()),
                    OverlayImages {
                        thumbnail: png(picture.shrunk_to(THUMB_WIDTH))?,
                        full: png(picture.shrunk_to(FULL_WIDTH))?,
                    },
                ))
            },
        )?;
        out.extend(drawn);
    }
    Ok(out)
}
