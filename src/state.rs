//! Saved partial states: what `score --shard K/N --save-state FILE` writes and
//! `merge` combines into the summary a single run would have given, bit for
//! bit (integer counts and exact F-beta sums merge without rounding).

use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};

use crate::classes::ClassSet;
use crate::config::RunConfig;
use crate::dataset::Shard;
use crate::error::{Error, Result};
use crate::summary::Accumulator;

/// The `format` tag of a state file.
pub const STATE_FORMAT: &str = "affmetrics-state";
/// The state layout version this build writes (it also reads version 1).
pub const STATE_VERSION: u32 = 2;

/// Which shards of a sharded run a state covers: `covered ⊆ 1..=count`,
/// ascending, without repeats.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct ShardSet {
    /// `N`: how many shards the set was split into.
    pub count: usize,
    /// The shards `K` this state holds, ascending.
    pub covered: Vec<usize>,
}

impl ShardSet {
    /// The set holding one shard.
    pub fn single(shard: Shard) -> Self {
        Self {
            count: shard.count,
            covered: vec![shard.index],
        }
    }

    /// The shards not covered, as `K/N`.
    pub fn missing(&self) -> Vec<String> {
        (1..=self.count)
            .filter(|k| self.covered.binary_search(k).is_err())
            .map(|k| format!("{k}/{}", self.count))
            .collect()
    }

    /// [`ShardSet::missing`] for a message: the first 20, then a count.
    pub fn missing_summary(&self) -> String {
        let missing = self.missing();
        let mut s = missing
            .iter()
            .take(20)
            .cloned()
            .collect::<Vec<_>>()
            .join(", ");
        if missing.len() > 20 {
            s.push_str(&format!(" and {} more", missing.len() - 20));
        }
        s
    }

    /// Whether every shard is covered.
    pub fn is_complete(&self) -> bool {
        self.covered.len() == self.count
    }

    /// Number of pairs the covered shards hold in a set of `total` pairs.
    pub fn pairs(&self, total: usize) -> usize {
        self.covered
            .iter()
            .map(|&k| {
                Shard {
                    index: k,
                    count: self.count,
                }
                .range(total)
                .len()
            })
            .sum()
    }

    fn check(&self) -> std::result::Result<(), String> {
        if self.count == 0 {
            return Err("shard count 0 (a run has at least one shard)".into());
        }
        if self.count > crate::dataset::MAX_SHARDS {
            return Err(format!(
                "{} shards, more than a run is split into (at most {})",
                self.count,
                crate::dataset::MAX_SHARDS
            ));
        }
        if self.covered.is_empty() {
            return Err("the state covers no shard".into());
        }
        if let Some(k) = self.covered.iter().find(|&&k| k == 0 || k > self.count) {
            return Err(format!(
                "shard {k}/{} does not exist (shards run from 1 to {})",
                self.count, self.count
            ));
        }
        if self.covered.windows(2).any(|w| w[0] >= w[1]) {
            return Err("the covered shards are not ascending and distinct".into());
        }
        Ok(())
    }
}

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
    /// Which shards this state covers (`None`: the whole set).
    pub shards: Option<ShardSet>,
    /// Number of pairs in the whole (unsharded) set.
    pub total_pairs: usize,
    /// The accumulated counts and sums of the covered shards.
    pub accumulator: Accumulator,
    /// Where the run read its masks (absent in version 1 states): states
    /// merge only when they read the same folders of the same files.
    #[serde(default)]
    pub sources: Option<RunSources>,
}

/// The folders a run read, resolved, and a fingerprint of its predictions.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct RunSources {
    /// The prediction folder, absolute, links resolved.
    pub pred_dir: std::path::PathBuf,
    /// The annotation folder, absolute, links resolved.
    pub gt_dir: std::path::PathBuf,
    /// SHA-256 of the prediction keys and file sizes
    /// ([`fingerprint_predictions`](crate::dataset::fingerprint_predictions)).
    pub pred_sha256: String,
}

/// Version 1 of the layout: one shard per state.
#[derive(Deserialize)]
struct SavedStateV1 {
    affmetrics_version: String,
    classes: ClassSet,
    config: serde_json::Value,
    extra: serde_json::Map<String, serde_json::Value>,
    shard: Option<Shard>,
    total_pairs: usize,
    accumulator: Accumulator,
}

/// The largest state file read (a state is a few kilobytes per class).
const MAX_STATE_BYTES: u64 = 256 << 20;

impl SavedState {
    /// The extra fields of the JSON summary of this state: those it was
    /// saved with, and for a partial merge (`shards` is set) `shard` (in
    /// words), `"complete": false` and `missing_shards` (as `K/N`).
    pub fn summary_extra(&self) -> serde_json::Map<String, serde_json::Value> {
        let mut extra = self.extra.clone();
        if let Some(set) = &self.shards {
            let words = format!(
                "partial merge of {} shard(s) of {}",
                set.covered.len(),
                set.count
            );
            extra.insert("shard".into(), words.into());
            extra.insert("complete".into(), false.into());
            extra.insert("missing_shards".into(), serde_json::json!(set.missing()));
        }
        extra
    }

    /// The state of a run: one shard of it, or the whole set.
    pub fn new(
        classes: ClassSet,
        config: serde_json::Value,
        extra: serde_json::Map<String, serde_json::Value>,
        shard: Option<Shard>,
        total_pairs: usize,
        accumulator: Accumulator,
    ) -> Self {
        Self {
            format: STATE_FORMAT.to_string(),
            version: STATE_VERSION,
            affmetrics_version: env!("CARGO_PKG_VERSION").to_string(),
            classes,
            config,
            extra,
            shards: shard.map(ShardSet::single),
            total_pairs,
            accumulator,
            sources: None,
        }
    }

    /// The same state, recording the folders it read.
    pub fn with_sources(mut self, sources: RunSources) -> Self {
        self.sources = Some(sources);
        self
    }

    /// Reads and checks a state file: its format and version, its classes,
    /// its shards, and that its counts are consistent (one pixel total for
    /// every class, F-beta sums within what the image counts allow, as many
    /// images as its shards hold). Every problem is an error naming the file.
    pub fn load(path: &Path) -> Result<Self> {
        let text = crate::io::read_text_limited(path, MAX_STATE_BYTES)?;
        Self::parse(path, &text)
    }

    /// Parses and checks the text of a state file (`path` names it in errors).
    pub fn parse(path: &Path, text: &str) -> Result<Self> {
        let probe: serde_json::Value = serde_json::from_str(text).map_err(|e| {
            Error::format(
                path,
                format!(
                    "not a JSON state file (line {}, column {}: {})",
                    e.line(),
                    e.column(),
                    json_reason(&e)
                ),
            )
        })?;
        if probe.get("format").and_then(|f| f.as_str()) != Some(STATE_FORMAT) {
            return Err(Error::format(
                path,
                "not an affmetrics state file (write one with `score --save-state`)",
            ));
        }
        let bad = |e: serde_json::Error| Error::format(path, format!("bad state: {e}"));
        let state = match probe.get("version").and_then(|v| v.as_u64()) {
            Some(2) => serde_json::from_value::<SavedState>(probe).map_err(bad)?,
            Some(1) => {
                let v1: SavedStateV1 = serde_json::from_value(probe).map_err(bad)?;
                SavedState {
                    format: STATE_FORMAT.to_string(),
                    version: STATE_VERSION,
                    affmetrics_version: v1.affmetrics_version,
                    classes: v1.classes,
                    config: v1.config,
                    extra: v1.extra,
                    shards: v1.shard.map(ShardSet::single),
                    total_pairs: v1.total_pairs,
                    accumulator: v1.accumulator,
                    sources: None,
                }
            }
            other => {
                return Err(Error::format(
                    path,
                    format!(
                        "state version {}; this affmetrics reads versions 1 and {STATE_VERSION}",
                        other.map_or("missing".to_string(), |v| v.to_string())
                    ),
                ));
            }
        };
        state
            .check()
            .map_err(|reason| Error::format(path, format!("inconsistent state: {reason}")))?;
        Ok(state)
    }

    fn check(&self) -> std::result::Result<(), String> {
        if let Some(s) = &self.shards {
            s.check()?;
        }
        self.accumulator.check(self.classes.len())?;
        let expected = match &self.shards {
            Some(s) => s.pairs(self.total_pairs),
            None => self.total_pairs,
        };
        if self.accumulator.images() != expected as u64 {
            return Err(format!(
                "it counts {} image(s), but its shards of a {}-pair set hold {expected}",
                self.accumulator.images(),
                self.total_pairs
            ));
        }
        Ok(())
    }

    /// Whether the state covers the whole set.
    pub fn is_complete(&self) -> bool {
        self.shards.as_ref().is_none_or(ShardSet::is_complete)
    }
}

/// A serde_json error without its own "at line … column …" tail.
fn json_reason(e: &serde_json::Error) -> String {
    let s = e.to_string();
    match s.rfind(" at line ") {
        Some(i) => s[..i].to_string(),
        None => s,
    }
}

/// A path setting in a comparable form: absolute and resolved when it
/// exists here, else with `.` parts and trailing separators removed.
fn normal_path(p: &Path) -> PathBuf {
    if let Ok(c) = p.canonicalize() {
        return c;
    }
    p.components()
        .filter(|c| !matches!(c, std::path::Component::CurDir))
        .collect()
}

/// The settings of a state read from `path`, typed: a score run's
/// [`RunConfig`]. Settings this version does not know are refused by name
/// rather than ignored, since two states that differ only in them could
/// not be told apart.
pub(crate) fn typed_config(path: &Path, config: &serde_json::Value) -> Result<RunConfig> {
    let typed = RunConfig::deserialize(config).map_err(|e| {
        Error::format(
            path,
            format!(
                "its config is not the settings of a score run: {}",
                json_reason(&e)
            ),
        )
    })?;
    let mut unknown = Vec::new();
    unknown_keys(config, &typed.to_json(), "", &mut unknown);
    if !unknown.is_empty() {
        return Err(Error::format(
            path,
            format!(
                "its config holds settings this version does not know: {} (written by another affmetrics version, or edited)",
                unknown.join(", ")
            ),
        ));
    }
    Ok(typed)
}

/// The keys of `given` (dotted paths for nested ones) that reading it as a
/// typed config did not keep, `known` being the typed config written back.
/// A `null` the typed config leaves out is no setting.
fn unknown_keys(
    given: &serde_json::Value,
    known: &serde_json::Value,
    prefix: &str,
    out: &mut Vec<String>,
) {
    let (Some(given), Some(known)) = (given.as_object(), known.as_object()) else {
        return;
    };
    for (key, value) in given {
        let name = if prefix.is_empty() {
            key.clone()
        } else {
            format!("{prefix}.{key}")
        };
        match known.get(key) {
            Some(kept) => unknown_keys(value, kept, &name, out),
            None if value.is_null() => {}
            None => out.push(name),
        }
    }
}

/// The first setting in which two configs differ, by name (`None`: they
/// are equal). The folders are provenance, not identity: states that
/// record their fingerprints ([`RunSources`]) merge whatever the folders
/// say (the same set mounted elsewhere, a moved folder, a scratch copy),
/// so the paths are compared, as resolved folders (`preds/`, `preds` and
/// `/abs/preds` are one), only when `compare_paths`.
fn differing_setting(a: &RunConfig, b: &RunConfig, compare_paths: bool) -> Option<String> {
    let comparable = |c: &RunConfig| {
        let mut c = c.clone();
        for dir in [&mut c.pred_dir, &mut c.gt_dir] {
            *dir = if compare_paths {
                normal_path(dir)
            } else {
                PathBuf::new()
            };
        }
        c
    };
    let (a, b) = (comparable(a), comparable(b));
    if a == b {
        return None;
    }
    // Equal typed configs are equal JSON, so some key differs: name it.
    let (a, b) = (a.to_json(), b.to_json());
    let (Some(a), Some(b)) = (a.as_object(), b.as_object()) else {
        return Some("settings".to_string());
    };
    let mut keys: Vec<&String> = a.keys().chain(b.keys()).collect();
    keys.sort();
    keys.dedup();
    let show = |v: Option<&serde_json::Value>| v.map_or("(unset)".into(), |v| v.to_string());
    keys.into_iter()
        .find(|k| a.get(*k) != b.get(*k))
        .map(|k| format!("{k} ({} vs {})", show(a.get(k)), show(b.get(k))))
        .or_else(|| Some("settings".to_string()))
}

/// Merges states of the same run: the same classes and settings, and the
/// same data, told by content (the fingerprints of the annotations,
/// `input_sha256`, and of the predictions, [`RunSources::pred_sha256`]), not
/// by the folders it was read from. States must cover disjoint shards (a
/// shard counted twice is refused, also through nested merges); unless
/// `allow_partial`, together they must cover every shard. The result of
/// merging partial merges equals the one-run result bit for bit; a partial
/// result keeps the set of shards it covers. See [`StateMerger`] to merge
/// states one at a time as they are read.
pub fn merge_states(
    states: &[(std::path::PathBuf, SavedState)],
    allow_partial: bool,
) -> Result<SavedState> {
    let mut merger = StateMerger::new();
    for (path, state) in states {
        merger.add(path, state)?;
    }
    merger.finish(allow_partial)
}

/// Merges states one at a time, checking each as it is added (the rules of
/// [`merge_states`]): memory holds the running sum and which shards are
/// covered, never the states added, however many.
///
/// The merged state keeps the settings of the first state added, its paths
/// included (they are provenance: where that shard was read).
#[derive(Debug, Default)]
pub struct StateMerger {
    /// The running sum, from the first state added.
    merged: Option<SavedState>,
    /// The files added, in order (for messages).
    paths: Vec<std::path::PathBuf>,
    /// Which added file holds each shard (an index into `paths`).
    owner: std::collections::BTreeMap<usize, usize>,
    /// The added file holding the whole set, if any.
    whole: Option<usize>,
}

impl StateMerger {
    /// A merger holding nothing yet.
    pub fn new() -> Self {
        Self::default()
    }

    /// Checks `state` (read from `path`) against the states added before
    /// and adds it to the running sum.
    pub fn add(&mut self, path: &Path, state: &SavedState) -> Result<()> {
        let index = self.paths.len();
        if self.merged.is_none() {
            typed_config(path, &state.config)?;
            self.paths.push(path.to_path_buf());
            self.claim_shards(index, state)?;
            self.merged = Some(state.clone());
            return Ok(());
        }
        let widened = self
            .merged
            .as_mut()
            .and_then(|first| widen_inferred(first, state));
        let state = widened.as_ref().unwrap_or(state);
        if let Some(first) = &self.merged {
            check_same_run(&self.paths[0], first, path, state)?;
        }
        self.paths.push(path.to_path_buf());
        self.claim_shards(index, state)?;
        if let Some(merged) = self.merged.as_mut() {
            merged
                .accumulator
                .checked_merge(&state.accumulator)
                .map_err(|reason| Error::format(path, reason))?;
        }
        Ok(())
    }

    /// Records the shards of the state `index`, refusing any counted before.
    fn claim_shards(&mut self, index: usize, state: &SavedState) -> Result<()> {
        let path = &self.paths[index];
        let whole_error = |whole: &Path, other: &Path| {
            Error::Config(format!(
                "{} holds the whole set, so merging it with {} would count images twice",
                whole.display(),
                other.display()
            ))
        };
        if let Some(w) = self.whole {
            return Err(whole_error(&self.paths[w], path));
        }
        let Some(set) = &state.shards else {
            if index > 0 {
                return Err(whole_error(path, &self.paths[0]));
            }
            self.whole = Some(index);
            return Ok(());
        };
        for &k in &set.covered {
            if let Some(&other) = self.owner.get(&k) {
                let other = &self.paths[other];
                if other == path {
                    return Err(Error::Config(format!(
                        "{} appears more than once: merging would count shard {k}/{} twice",
                        path.display(),
                        set.count
                    )));
                }
                return Err(Error::Config(format!(
                    "shard {k}/{} is in both {} and {}: merging would count its images twice",
                    set.count,
                    other.display(),
                    path.display()
                )));
            }
            self.owner.insert(k, index);
        }
        Ok(())
    }

    /// The merged state: an error when nothing was added, or when shards
    /// are missing and not `allow_partial`.
    pub fn finish(self, allow_partial: bool) -> Result<SavedState> {
        let Some(mut merged) = self.merged else {
            return Err(Error::Config("no state files to merge".into()));
        };
        if let Some(n) = merged.shards.as_ref().map(|s| s.count) {
            let covered: Vec<usize> = self.owner.keys().copied().collect();
            let set = ShardSet { count: n, covered };
            if !set.is_complete() && !allow_partial {
                return Err(Error::Config(format!(
                    "missing shard(s) {} (use --allow-partial to merge what is there)",
                    set.missing_summary()
                )));
            }
            merged.shards = (!set.is_complete()).then_some(set);
        }
        merged.version = STATE_VERSION;
        merged.affmetrics_version = env!("CARGO_PKG_VERSION").to_string();
        Ok(merged)
    }
}

/// Whether a state's classes were inferred from the ids its run saw.
fn classes_inferred(state: &SavedState) -> bool {
    state.config.get("classes_inferred") == Some(&serde_json::Value::Bool(true))
}

/// When both states' classes were inferred and `state` inferred more
/// (shards whose largest ids differ), widens `merged` to as many; when it
/// inferred fewer, the widened copy of `state` to merge. Exact, as a class
/// a shard never met counted no pixel of it there. A background or ignore
/// id that differs is left to [`check_same_run`] to refuse.
fn widen_inferred(merged: &mut SavedState, state: &SavedState) -> Option<SavedState> {
    if !(classes_inferred(merged) && classes_inferred(state)) {
        return None;
    }
    let widen = |s: &mut SavedState, count: usize| {
        if let Ok(classes) = crate::class_inference::inferred_set(&s.classes, count) {
            s.accumulator.widen(count);
            if let Some(config) = s.config.as_object_mut() {
                config.insert("classes".into(), serde_json::json!(classes.names()));
            }
            s.classes = classes;
        }
    };
    let (have, other) = (merged.classes.len(), state.classes.len());
    if other > have {
        widen(merged, other);
    }
    (other < have).then(|| {
        let mut s = state.clone();
        widen(&mut s, have);
        s
    })
}

/// Checks that `state` (from `path`) is of the same run as `first` (from
/// `first_path`): classes, settings, data (by fingerprint) and shard count.
fn check_same_run(
    first_path: &Path,
    first: &SavedState,
    path: &Path,
    state: &SavedState,
) -> Result<()> {
    let differ = |what: String| {
        Error::Config(format!(
            "{} and {} were made with different {what}; only states of the same run merge",
            first_path.display(),
            path.display()
        ))
    };
    if state.classes != first.classes {
        return Err(differ("classes".into()));
    }
    // Without the prediction fingerprint (older states) the folders are all
    // that tells two models apart.
    let fingerprinted = first.sources.is_some() && state.sources.is_some();
    let settings = (
        typed_config(first_path, &first.config)?,
        typed_config(path, &state.config)?,
    );
    if let Some(what) = differing_setting(&settings.0, &settings.1, !fingerprinted) {
        return Err(differ(format!("settings: {what}")));
    }
    if let (Some(a), Some(b)) = (&first.sources, &state.sources) {
        if a.pred_sha256 != b.pred_sha256 {
            return Err(differ(format!(
                "predictions ({} vs {}, other files: their fingerprints, pred_sha256, differ): shards of two models, or of predictions that changed between the runs",
                a.pred_dir.display(),
                b.pred_dir.display(),
            )));
        }
    }
    let fingerprint = |x: &SavedState| x.extra.get("input_sha256").cloned();
    if fingerprint(state) != fingerprint(first) {
        return Err(differ(
            "test sets (their input fingerprints, input_sha256, differ: other annotation files)"
                .into(),
        ));
    }
    if state.total_pairs != first.total_pairs {
        return Err(differ(format!(
            "test sets ({} vs {} pairs)",
            first.total_pairs, state.total_pairs
        )));
    }
    let count = |x: &SavedState| x.shards.as_ref().map(|s| s.count);
    if count(state) != count(first) {
        let show = |c: Option<usize>| c.map_or("no sharding".into(), |n| format!("{n} shards"));
        return Err(differ(format!(
            "shard counts ({} vs {})",
            show(count(first)),
            show(count(state))
        )));
    }
    Ok(())
}
