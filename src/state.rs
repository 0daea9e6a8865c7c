//! Saved partial states: what `score --shard K/N --save-state FILE` writes and
//! `merge` combines into the summary a single run would have given, bit for
//! bit (integer counts and exact F-beta sums merge without rounding).

use std::path::Path;

use serde::{Deserialize, Serialize};

use crate::classes::ClassSet;
use crate::dataset::Shard;
use crate::error::{Error, Result};
use crate::summary::Accumulator;

/// The `format` tag of a state file.
pub const STATE_FORMAT: &str = "affmetrics-state";
/// The state layout version this build reads and writes.
pub const STATE_VERSION: u32 = 1;

/// A mergeable partial result.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SavedState {
    /// Always [`STATE_FORMAT`].
    pub format: String,
    /// Always [`STATE_VERSION`].
    pub version: u32,
    /// The tool version that wrote it.
    pub affmetrics_version: String,
    /// The classes of the run.
    pub classes: ClassSet,
    /// The run's settings; states merge only when these are equal.
    pub config: serde_json::Value,
    /// Extra summary fields of the whole run (e.g. unpaired counts).
    pub extra: serde_json::Map<String, serde_json::Value>,
    /// Which shard this is (`None`: the whole set).
    pub shard: Option<Shard>,
    /// Number of pairs in the whole (unsharded) set.
    pub total_pairs: usize,
    /// The accumulated counts and sums of this shard.
    pub accumulator: Accumulator,
}

impl SavedState {
    /// Reads and checks a state file.
    pub fn load(path: &Path) -> Result<Self> {
        let text = std::fs::read_to_string(path).map_err(|e| Error::io(path, e))?;
        let probe: serde_json::Value = serde_json::from_str(&text)
            .map_err(|e| Error::format(path, format!("not a JSON state file: {e}")))?;
        if probe.get("format").and_then(|f| f.as_str()) != Some(STATE_FORMAT) {
            return Err(Error::format(
                path,
                "not an affmetrics state file (write one with `score --save-state`)",
            ));
        }
        let version = probe.get("version").and_then(|v| v.as_u64());
        if version != Some(u64::from(STATE_VERSION)) {
            return Err(Error::format(
                path,
                format!("state version {version:?}; this affmetrics reads version {STATE_VERSION}"),
            ));
        }
        serde_json::from_value(probe).map_err(|e| Error::format(path, format!("bad state: {e}")))
    }
}

/// Merges states of the same run (same classes and settings). With shards,
/// every shard `1..=N` must be present exactly once unless `allow_partial`.
pub fn merge_states(
    states: &[(std::path::PathBuf, SavedState)],
    allow_partial: bool,
) -> Result<SavedState> {
    let Some((first_path, first)) = states.first() else {
        return Err(Error::Config("no state files to merge".into()));
    };
    let mut merged = first.clone();
    for (path, s) in &states[1..] {
        let differ = |what: &str| {
            Error::Config(format!(
                "{} and {} were made with different {what}; only states of the same run merge",
                first_path.display(),
                path.display()
            ))
        };
        if s.classes != first.classes {
            return Err(differ("classes"));
        }
        if s.config != first.config {
            return Err(differ("settings"));
        }
        if s.total_pairs != first.total_pairs
            || s.shard.map(|x| x.count) != first.shard.map(|x| x.count)
        {
            return Err(differ("test sets or shard counts"));
        }
        merged.accumulator.merge(&s.accumulator);
    }
    if let Some(count) = first.shard.map(|s| s.count) {
        let mut seen = vec![Vec::new(); count + 1];
        for (p, s) in states {
            if let Some(sh) = s.shard {
                seen[sh.index].push(p.display().to_string());
            }
        }
        if let Some((k, files)) = seen.iter().enumerate().find(|(_, f)| f.len() > 1) {
            return Err(Error::Config(format!(
                "shard {k}/{count} appears more than once: {}",
                files.join(", ")
            )));
        }
        let missing: Vec<String> = (1..=count)
            .filter(|&k| seen[k].is_empty())
            .map(|k| format!("{k}/{count}"))
            .collect();
        if !missing.is_empty() && !allow_partial {
            return Err(Error::Config(format!(
                "missing shard(s) {} (use --allow-partial to merge what is there)",
                missing.join(", ")
            )));
        }
        if missing.is_empty() {
            merged.shard = None;
        }
    }
    Ok(merged)
}
