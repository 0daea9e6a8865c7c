//! `affmetrics sod PRED_DIR GT_DIR`: salient-object measures of soft maps.

use std::path::PathBuf;

use clap::{Args, ValueEnum};
use serde_json::{Value, json};

use affmetrics::dataset::{Pair, Shard, fingerprint};
use affmetrics::sod::{
    SodAccumulator, SodCsvWriter, SodOptions, SodRun, SodSummary, curves_csv, sod_csv, sod_json,
    sod_table,
};
use affmetrics::{Pairing, pair_directories};

use super::common::{
    CliError, FormatArg, InputArgs, OutputPlan, OutputSink, PairArgs, RunArgs, check_interrupt,
    named, progress_bar, thread_pool,
};

/// Score soft maps (saliency, probability) with the salient-object measures.
///
/// MAE, S-measure, weighted F-measure, and the F- and E-measure at the
/// adaptive threshold and over 256 thresholds (mean, max), exactly as
/// PySODMetrics computes them (docs/sod.md). Predictions are 8/16-bit
/// grayscale PNGs (divided by 255 or 65535) or float NPY maps in [0, 1],
/// min–max normalised unless constant; annotations are grayscale PNG or NPY,
/// foreground above --gt-threshold. Files pair as in `score`.
#[derive(Debug, Args)]
#[command(
    after_help = "Examples:\n  affmetrics sod preds/ gt/\n  affmetrics sod preds/ gt/ --format json --curves curves.csv --per-image per_image.csv\n  affmetrics sod preds/ gt/ --shard 1/4 --save-state s1.json"
)]
pub struct SodArgs {
    /// Directory of predicted maps (searched recursively).
    pub pred_dir: PathBuf,
    /// Directory of annotations (searched recursively).
    pub gt_dir: PathBuf,
    #[command(flatten)]
    pub input: InputArgs,
    #[command(flatten)]
    pub pairing: PairArgs,
    /// Annotation foreground: values above T on the 8-bit scale (a 16-bit
    /// value v counts as v / 257; a float NPY value as 255 · v).
    #[arg(long, value_name = "T", default_value_t = 128)]
    pub gt_threshold: u8,
    /// Use each prediction as read, without PySODMetrics' min–max
    /// normalisation (which stretches every non-constant map to [0, 1]).
    #[arg(long)]
    pub no_normalize: bool,
    /// The weighted F-measure of an image whose annotation is empty:
    /// `zero` counts it as 0 (PySODMetrics), `skip` leaves it out of the mean
    /// (the measure is undefined there).
    #[arg(long, value_enum, value_name = "HOW", default_value_t = EmptyGt::Zero)]
    pub wfm_empty_gt: EmptyGt,
    /// What to print on stdout (fractions; csv and json at full precision).
    #[arg(long, value_enum, default_value_t = FormatArg::Table)]
    pub format: FormatArg,
    /// Also write the JSON document to FILE (`-`: standard output, in place
    /// of the table).
    #[arg(long, value_name = "FILE")]
    pub json: Option<PathBuf>,
    /// Write one row per image to FILE: `image,mae,smeasure,wfmeasure,
    /// fm_adaptive,fm_mean,fm_max,em_adaptive,em_mean,em_max`.
    #[arg(long, value_name = "FILE.csv")]
    pub per_image: Option<PathBuf>,
    /// Write the mean curves to FILE: `threshold,precision,recall,fmeasure,
    /// emeasure`, one row per threshold 0..255 (for `plot pr`, `plot fcurve`).
    #[arg(long, value_name = "FILE.csv")]
    pub curves: Option<PathBuf>,
    /// Score only shard K of N (contiguous slices of the pairs sorted by key).
    #[arg(long, value_name = "K/N")]
    pub shard: Option<Shard>,
    /// Write the mergeable partial state to FILE; combine the shards' states
    /// with `affmetrics sod-merge`.
    #[arg(long, value_name = "FILE.json")]
    pub save_state: Option<PathBuf>,
    #[command(flatten)]
    pub run: RunArgs,
}

/// `--wfm-empty-gt`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum EmptyGt {
    /// Count the image as 0 (PySODMetrics).
    Zero,
    /// Leave the image out of the weighted F-measure's mean.
    Skip,
}

/// The saved state of a (sharded) `sod` run.
#[derive(Debug, Clone, serde::Serialize, serde::Deserialize)]
pub struct SodState {
    /// Always [`SOD_STATE_FORMAT`].
    pub format: String,
    /// The run's options.
    pub options: SodOptions,
    /// The `config` of the JSON document.
    pub config: Value,
    /// The fingerprint of every pair of the run (all shards).
    pub input_sha256: String,
    /// `K/N`, or `None` for a whole run.
    pub shard: Option<String>,
    /// Pairs in the whole run.
    pub total_pairs: usize,
    /// The sums.
    pub accumulator: SodAccumulator,
}

/// The `format` of a saved `sod` state.
pub const SOD_STATE_FORMAT: &str = "affmetrics-sod-state-1";

/// The measures' options from the command line.
fn sod_options(args: &SodArgs) -> SodOptions {
    SodOptions {
        gt_threshold: args.gt_threshold,
        normalize: !args.no_normalize,
        wfm_skip_empty: args.wfm_empty_gt == EmptyGt::Skip,
        ..SodOptions::default()
    }
}

/// Warns (unless `-q`) of suffixes that matched no file and of unpaired
/// files; returns the numbers of unpaired predictions and annotations.
fn warn_unpaired(args: &SodArgs, pairing: &Pairing) -> (usize, usize) {
    let skipped = (pairing.unpaired_pred.len(), pairing.unpaired_gt.len());
    if !args.run.quiet {
        for what in &pairing.unmatched_suffixes {
            eprintln!("warning: {what}");
        }
        if skipped.0 > 0 || skipped.1 > 0 {
            eprintln!(
                "warning: skipped {} unpaired prediction(s) and {} unpaired annotation(s) (--allow-missing)",
                skipped.0, skipped.1
            );
        }
    }
    skipped
}

/// The run's `config` object of the JSON document and the saved state.
fn run_config(args: &SodArgs, opts: &SodOptions, skipped: (usize, usize)) -> Value {
    json!({
        "pred_dir": args.pred_dir,
        "gt_dir": args.gt_dir,
        "pred_suffix": args.pairing.pred_suffix,
        "gt_suffix": args.pairing.gt_suffix,
        "gt_threshold": opts.gt_threshold,
        "normalize": opts.normalize,
        "alpha": opts.alpha,
        "fm_beta2": opts.fm_beta2,
        "wfm_beta": opts.wfm_beta,
        "wfm_empty_gt": if opts.wfm_skip_empty { "skip" } else { "zero" },
        "unpaired": {"predictions": skipped.0, "annotations": skipped.1},
        "shard": args.shard.map(|s| s.to_string()),
    })
}

/// Scores `pairs`, writing the `--per-image` rows as they come; returns
/// the accumulated measures and the (unfinished) per-image writer.
fn score_pairs(
    args: &SodArgs,
    opts: SodOptions,
    pairs: &[Pair],
    out: &OutputPlan,
) -> Result<(SodAccumulator, Option<SodCsvWriter<OutputSink>>), CliError> {
    let mut per_image = match &args.per_image {
        Some(p) => Some(SodCsvWriter::new(out.sink(p)?, opts.fm_beta2)?),
        None => None,
    };
    let bar = progress_bar(pairs.len() as u64, args.run.quiet, "scoring");
    let pool = thread_pool(args.run.jobs)?;
    let evaluation = SodRun::new(opts, args.input.max_pixels);
    let acc = pool.install(|| {
        evaluation.run(pairs, &|| bar.inc(1), |rec| {
            check_interrupt()?;
            if let (Some(w), Some(p)) = (per_image.as_mut(), &args.per_image) {
                w.write(rec).map_err(|e| named(e, p))?;
            }
            Ok(())
        })
    });
    bar.finish_and_clear();
    let acc = acc?;
    check_interrupt()?;
    Ok((acc, per_image))
}

pub fn run(args: SodArgs) -> Result<(), CliError> {
    args.input.check()?;
    let mut out = OutputPlan::new(
        &[
            ("--json", &args.json),
            ("--per-image", &args.per_image),
            ("--curves", &args.curves),
            ("--save-state", &args.save_state),
        ],
        &[&args.pred_dir, &args.gt_dir],
    )?;
    let opts = sod_options(&args);
    let pairing = pair_directories(
        &args.pred_dir,
        &args.gt_dir,
        &args.pairing.options(args.input.hidden),
    )?;
    let skipped = warn_unpaired(&args, &pairing);
    let config = run_config(&args, &opts, skipped);
    let input_sha256 = fingerprint(&pairing.pairs)?;
    let total_pairs = pairing.pairs.len();
    let pairs = match args.shard {
        Some(shard) => &pairing.pairs[shard.range(total_pairs)],
        None => &pairing.pairs[..],
    };
    let (acc, per_image) = score_pairs(&args, opts, pairs, &out)?;
    let state = SodState {
        format: SOD_STATE_FORMAT.into(),
        options: opts,
        config,
        input_sha256,
        shard: args.shard.map(|s| s.to_string()),
        total_pairs,
        accumulator: acc,
    };
    if let (Some(w), Some(p)) = (per_image, &args.per_image) {
        out.add_sink(w.finish().map_err(|e| named(e, p))?);
    }
    if let Some(p) = &args.save_state {
        let text = serde_json::to_string(&state).map_err(|e| CliError::Data(e.into()))?;
        out.add(p, text.into_bytes())?;
    }
    debug_assert_eq!(
        out.has_stdout_document(),
        matches!(out.stdout_flag(), Some("--per-image" | "--save-state"))
    );
    let Some(summary) = state.accumulator.finish(&opts) else {
        // An empty shard: its state is written, there is nothing to print.
        if args.json.is_some() || args.curves.is_some() {
            return Err(CliError::Usage(
                "this shard holds no pair: --json and --curves need at least one (use --save-state and sod-merge)".into(),
            ));
        }
        return out.finish(|| None).map(|_| ());
    };
    render(
        &summary,
        &state,
        &args.format,
        &args.json,
        &args.curves,
        out,
    )
}

/// Adds the summary documents to the outputs, commits them all (or none),
/// then prints the summary in `format` unless a document takes stdout.
pub fn render(
    summary: &SodSummary,
    state: &SodState,
    format: &FormatArg,
    json_out: &Option<PathBuf>,
    curves: &Option<PathBuf>,
    mut out: OutputPlan,
) -> Result<(), CliError> {
    let doc = sod_json(summary, state.config.clone(), &state.input_sha256);
    let json_text = format!(
        "{}\n",
        serde_json::to_string_pretty(&doc).map_err(|e| CliError::Data(e.into()))?
    );
    if let Some(p) = json_out {
        out.add(p, json_text.clone().into_bytes())?;
    }
    if let Some(p) = curves {
        out.add(p, curves_csv(summary).into_bytes())?;
    }
    out.finish(|| {
        Some(match format {
            FormatArg::Table => sod_table(summary, false),
            FormatArg::Markdown => sod_table(summary, true),
            FormatArg::Csv => sod_csv(summary),
            FormatArg::Json => json_text,
        })
    })
    .map(|_| ())
}
