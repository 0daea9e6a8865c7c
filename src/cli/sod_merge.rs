//! `affmetrics sod-merge STATE...`: the summary of a sharded `sod` run.

use std::path::PathBuf;

use clap::Args;

use super::common::{CliError, FormatArg, OutputPlan, usage};
use super::sod::{SOD_STATE_FORMAT, SodState, render};

/// Merge the saved states of sharded `sod` runs into one summary.
///
/// Every shard `K/N` of one run, each once (`sod --shard K/N
/// --save-state FILE`); the result equals the unsharded run's bit for bit.
#[derive(Debug, Args)]
#[command(
    after_help = "Example:\n  affmetrics sod-merge s1.json s2.json --format json --curves curves.csv"
)]
pub struct SodMergeArgs {
    /// The saved states.
    #[arg(required = true)]
    pub states: Vec<PathBuf>,
    /// What to print on stdout.
    #[arg(long, value_enum, default_value_t = FormatArg::Table)]
    pub format: FormatArg,
    /// Also write the JSON document to FILE (`-`: standard output).
    #[arg(long, value_name = "FILE")]
    pub json: Option<PathBuf>,
    /// Write the mean curves to FILE (as `sod --curves`).
    #[arg(long, value_name = "FILE.csv")]
    pub curves: Option<PathBuf>,
}

/// The largest state file read (a real one is ~200 kB).
const MAX_STATE_BYTES: u64 = 64 << 20;

pub fn run(args: SodMergeArgs) -> Result<(), CliError> {
    let inputs: Vec<&std::path::Path> = args.states.iter().map(PathBuf::as_path).collect();
    let out = OutputPlan::new(
        &[("--json", &args.json), ("--curves", &args.curves)],
        &inputs,
    )?;
    let mut states = Vec::new();
    for p in &args.states {
        let text = affmetrics::io::read_text_limited(p, MAX_STATE_BYTES)?;
        let bad = |reason: String| CliError::from(affmetrics::Error::format(p, reason));
        let state: SodState = serde_json::from_str(&text)
            .map_err(|e| bad(format!("not a saved `sod` state: {e}")))?;
        if state.format != SOD_STATE_FORMAT {
            return Err(bad(format!(
                "is a {:?} file, not a saved `sod` state",
                state.format
            )));
        }
        states.push((p, state));
    }
    let (first_path, first) = &states[0];
    let count = match &first.shard {
        Some(s) => {
            s.parse::<affmetrics::dataset::Shard>()
                .map_err(|e| usage(format!("{}: {e}", first_path.display())))?
                .count
        }
        None => 1,
    };
    let mut seen = vec![false; count];
    let mut merged = first.clone();
    merged.accumulator = affmetrics::sod::SodAccumulator::new();
    for (p, s) in &states {
        let same = s.options == first.options
            && s.input_sha256 == first.input_sha256
            && s.total_pairs == first.total_pairs;
        if !same {
            return Err(usage(format!(
                "{} comes from another run than {} (other options or input files)",
                p.display(),
                first_path.display()
            )));
        }
        let shard = match &s.shard {
            Some(t) => t
                .parse::<affmetrics::dataset::Shard>()
                .map_err(|e| usage(format!("{}: {e}", p.display())))?,
            None => affmetrics::dataset::Shard { index: 1, count: 1 },
        };
        if shard.count != count || seen[shard.index - 1] {
            return Err(usage(format!(
                "{}: shard {shard} given twice or from another split than {count} shards",
                p.display()
            )));
        }
        seen[shard.index - 1] = true;
        merged
            .accumulator
            .checked_merge(&s.accumulator)
            .ok_or_else(|| {
                CliError::from(affmetrics::Error::format(*p, "the saved sums are corrupt"))
            })?;
    }
    if let Some(missing) = seen.iter().position(|&s| !s) {
        return Err(usage(format!("shard {}/{count} is missing", missing + 1)));
    }
    if let Some(c) = merged.config.as_object_mut() {
        c.insert("shard".into(), serde_json::Value::Null);
    }
    merged.shard = None;
    let summary = merged
        .accumulator
        .finish(&merged.options)
        .ok_or_else(|| usage("the states hold no image"))?;
    render(
        &summary,
        &merged,
        &args.format,
        &args.json,
        &args.curves,
        out,
    )
}
