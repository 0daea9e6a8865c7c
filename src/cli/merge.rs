//! `affmetrics merge STATE…`: combine the partial states of sharded runs.

use std::path::PathBuf;

use clap::Args;

use affmetrics::report::RunInfo;
use affmetrics::state::{SavedState, StateMerger};

use super::common::{AverageArgs, CliError, OutputPlan, SummaryOutputArgs};
use super::confusion::ConfusionArgs;

/// Merge the partial states written by `score --shard K/N --save-state FILE`.
///
/// The result (table, JSON) is identical, bit for bit, to a single run over
/// the whole set: counts are integers and F-beta sums are exact. States are
/// read one at a time (memory: one state and the running sum, however many).
/// States of other data (told by the files' fingerprints, not their
/// folders: copies at other paths merge) or made with different classes or
/// settings are refused, and so is an incomplete set of shards unless
/// `--allow-partial`.
#[derive(Debug, Args)]
#[command(
    after_help = "Example:\n  for k in 1 2 3 4; do affmetrics score preds/ gt/ --preset umd --shard $k/4 \\\n      --save-state s$k.json; done\n  affmetrics merge s1.json s2.json s3.json s4.json --json summary.json"
)]
pub struct MergeArgs {
    /// State files (from `score --save-state`).
    #[arg(required = true, value_name = "STATE")]
    pub states: Vec<PathBuf>,
    /// Merge even if some shards are missing.
    #[arg(long)]
    pub allow_partial: bool,
    #[command(flatten)]
    pub output: SummaryOutputArgs,
    /// Write the merged state to FILE (to merge further later: it records
    /// which shards it covers, so nested merges equal one run and a shard
    /// counted twice is refused).
    #[arg(long, value_name = "FILE.json")]
    pub save_state: Option<PathBuf>,
    #[command(flatten)]
    pub average: AverageArgs,
    #[command(flatten)]
    pub confusion: ConfusionArgs,
    /// No warnings on stderr.
    #[arg(long, short = 'q')]
    pub quiet: bool,
}

pub fn run(args: MergeArgs) -> Result<(), CliError> {
    args.confusion.check()?;
    let inputs: Vec<&std::path::Path> = args.states.iter().map(PathBuf::as_path).collect();
    let mut out = OutputPlan::new(
        &[
            ("--json", &args.output.json),
            ("--save-state", &args.save_state),
            ("--confusion", &args.confusion.confusion),
        ],
        &inputs,
    )?;
    // One state in memory at a time: read, checked, added, dropped.
    let mut merger = StateMerger::new();
    for path in &args.states {
        let state = SavedState::load(path)?;
        if state.sources.is_none() && !args.quiet {
            eprintln!(
                "warning: {} does not record the folders it read (an older state): cannot check that the states are of one model",
                path.display()
            );
        }
        merger.add(path, &state)?;
    }
    let merged = merger.finish(args.allow_partial)?;
    args.average.check_undefined_as(false)?;
    let mut summary = merged
        .accumulator
        .finish(&merged.classes)
        .with_undefined_as(args.average.undefined_as(), &merged.classes);
    if !args.average.over_images() {
        summary = summary.without_image_means();
    } else if merged.accumulator.image_means().is_none() {
        return Err(CliError::Data(anyhow::anyhow!(
            "--average: not every state holds per-image means (score --save-state keeps them when it computes the jaccard measures; older states have none)"
        )));
    }
    let extra = merged.summary_extra();
    if let Some(set) = &merged.shards {
        if !args.quiet {
            eprintln!(
                "warning: partial result: {} of {} shards merged; missing {} (--allow-partial)",
                set.covered.len(),
                set.count,
                set.missing_summary()
            );
        }
    }
    if let Some(p) = &args.save_state {
        let text = serde_json::to_string(&merged).map_err(|e| CliError::Data(e.into()))?;
        out.add(p, text.into_bytes())?;
    }
    if let Some(p) = &args.confusion.confusion {
        let Some(m) = merged.accumulator.matrix() else {
            return Err(CliError::Data(anyhow::anyhow!(
                "--confusion {}: not every state holds a confusion matrix (score --save-state writes one when it computes the jaccard measures; older states have none)",
                p.display()
            )));
        };
        if let Some(doc) = args.confusion.render(m, &merged.classes)? {
            out.add(p, doc)?;
        }
    }
    let mut config = merged.config.clone();
    if let (Some((k, v)), serde_json::Value::Object(c)) =
        (args.average.undefined_config(), &mut config)
    {
        c.insert(k, v);
    }
    let info = RunInfo { config, extra };
    let mut output = args.output.clone();
    output.average = args.average.average();
    out.finish_summary(&summary, &output, &info, String::new)
}
