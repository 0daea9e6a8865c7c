//! Pairing prediction and annotation files by relative path without extension.
//!
//! Both directories are walked recursively; a file `a/b/0001.png` under the
//! prediction root pairs with `a/b/0001.npy` (or `.png`) under the annotation
//! root. Optional suffixes are stripped from stems first (UMD annotations are
//! named `xxx_label.png`). Pairs come out sorted by key, so every run sees the
//! same order.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use crate::error::{Error, Result};
use crate::io::is_mask_file;

/// One prediction/annotation pair.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Pair {
    /// Relative path without extension, `/`-separated (after suffix stripping).
    pub key: String,
    /// The prediction file.
    pub pred: PathBuf,
    /// The annotation file.
    pub gt: PathBuf,
}

/// How to pair the two directories.
#[derive(Debug, Clone, Default)]
pub struct PairOptions {
    /// Suffix stripped from prediction stems (e.g. `_pred`).
    pub pred_suffix: Option<String>,
    /// Suffix stripped from annotation stems (e.g. `_label`).
    pub gt_suffix: Option<String>,
    /// Score the pairs found and report unpaired files instead of failing.
    pub allow_missing: bool,
    /// Also read hidden files and folders (names starting with `.`, such as
    /// `.ipynb_checkpoints/`); they are skipped by default.
    pub hidden: bool,
}

/// The result of pairing: the pairs (sorted by key) and the unpaired files.
#[derive(Debug, Clone, Default)]
pub struct Pairing {
    /// Paired files, sorted by key.
    pub pairs: Vec<Pair>,
    /// Predictions without an annotation.
    pub unpaired_pred: Vec<PathBuf>,
    /// Annotations without a prediction.
    pub unpaired_gt: Vec<PathBuf>,
    /// The suffix options that matched no file name (only with
    /// [`PairOptions::allow_missing`]; otherwise that is an error), e.g.
    /// `--gt-suffix "_label"`.
    pub unmatched_suffixes: Vec<String>,
}

/// Lists the mask files under `root` by key (relative stem, suffix stripped).
/// Hidden files and folders (names starting with `.`) are skipped unless
/// `hidden`.
///
/// Errors if `root` is not a readable directory, holds no mask file, or holds
/// two files with the same key (e.g. `x.png` and `x.npy`).
pub fn list_masks(
    root: &Path,
    suffix: Option<&str>,
    hidden: bool,
) -> Result<BTreeMap<String, PathBuf>> {
    list_files(
        root,
        suffix,
        hidden,
        is_mask_file,
        "masks",
        "mask files (.png or .npy)",
    )
}

/// Whether a file or folder name is hidden (starts with `.`).
fn is_hidden(name: &std::ffi::OsStr) -> bool {
    name.as_encoded_bytes().first() == Some(&b'.')
}

/// Lists the files under `root` that `wanted` accepts, by key (relative
/// stem, suffix stripped), skipping hidden files and folders unless
/// `hidden`. `plural` and `kinds` name them in errors ("masks", "mask files
/// (.png or .npy)"): when `root` is not a directory, holds none, or holds
/// two with the same key. An entry that cannot be read (a dangling symbolic
/// link, a folder without read permission, a link loop) is an error naming
/// it and saying why.
#[doc(hidden)]
pub fn list_files(
    root: &Path,
    suffix: Option<&str>,
    hidden: bool,
    wanted: fn(&Path) -> bool,
    plural: &str,
    kinds: &str,
) -> Result<BTreeMap<String, PathBuf>> {
    let meta = std::fs::metadata(root).map_err(|e| Error::io(root, e))?;
    if !meta.is_dir() {
        return Err(Error::Pairing(format!(
            "{} is not a directory",
            root.display()
        )));
    }
    let mut out = BTreeMap::new();
    let walk = walkdir::WalkDir::new(root)
        .follow_links(true)
        .sort_by_file_name()
        .into_iter()
        .filter_entry(|e| hidden || e.depth() == 0 || !is_hidden(e.file_name()));
    for entry in walk {
        let entry = entry.map_err(|e| walk_error(root, e))?;
        let path = entry.path();
        let kind = entry.file_type();
        if !kind.is_file() && !kind.is_dir() && wanted(path) {
            // A FIFO, socket or device named like a mask: skipping it would
            // blame its partner on the other side as unpaired.
            return Err(Error::Pairing(format!(
                "{}: is not a regular file (a FIFO, socket or device), so it cannot be read as one of the {plural}: remove it or replace it with a file",
                path.display()
            )));
        }
        if !kind.is_file() || !wanted(path) {
            continue;
        }
        let key = key_of(root, path, suffix)?;
        if let Some(previous) = out.insert(key.clone(), path.to_path_buf()) {
            return Err(Error::Pairing(format!(
                "two {plural} in {} have the key {key:?}: {} and {} (keep one)",
                root.display(),
                previous.display(),
                path.display()
            )));
        }
    }
    if out.is_empty() {
        return Err(Error::Pairing(format!(
            "{} holds no {kinds}",
            root.display()
        )));
    }
    Ok(out)
}

/// A readable error for an entry the directory walk could not read.
fn walk_error(root: &Path, e: walkdir::Error) -> Error {
    let path = e.path().unwrap_or(root).to_path_buf();
    let reason = if let Some(ancestor) = e.loop_ancestor() {
        format!(
            "symbolic link loop: it leads back to {}",
            ancestor.display()
        )
    } else if std::fs::symlink_metadata(&path).is_ok_and(|m| m.file_type().is_symlink())
        && std::fs::metadata(&path).is_err()
    {
        match std::fs::read_link(&path) {
            Ok(target) => format!(
                "is a symbolic link to {}, which does not exist (a dangling link: remove it or fix its target)",
                target.display()
            ),
            Err(_) => "is a dangling symbolic link".to_string(),
        }
    } else {
        match e.io_error() {
            Some(io) if io.kind() == std::io::ErrorKind::PermissionDenied => {
                "cannot be read: permission denied".to_string()
            }
            Some(io) => format!("cannot be read: {io}"),
            None => "cannot be read".to_string(),
        }
    };
    Error::Pairing(format!("{}: {reason}", path.display()))
}

/// The key of `path` under `root`: the relative path, `/`-separated, without
/// the extension and without `suffix` at the end of the stem.
pub fn key_of(root: &Path, path: &Path, suffix: Option<&str>) -> Result<String> {
    let rel = path.strip_prefix(root).unwrap_or(path).with_extension("");
    let parts: Vec<&str> = rel
        .components()
        .map(|c| {
            c.as_os_str().to_str().ok_or_else(|| {
                Error::Pairing(format!("{}: file name is not valid UTF-8", path.display()))
            })
        })
        .collect::<Result<_>>()?;
    let mut key = parts.join("/");
    if let Some(s) = suffix.filter(|s| !s.is_empty()) {
        if let Some(stripped) = key.strip_suffix(s) {
            key.truncate(stripped.len());
        }
    }
    Ok(key)
}

/// Pairs the mask files of `pred_root` and `gt_root` by key.
///
/// Unpaired files are an error listing them (the first 10 per side and a
/// count) unless [`PairOptions::allow_missing`] is set, in which case they are
/// returned in [`Pairing`]. Finding no pair at all is always an error.
pub fn pair_directories(pred_root: &Path, gt_root: &Path, opts: &PairOptions) -> Result<Pairing> {
    let preds = list_masks(pred_root, opts.pred_suffix.as_deref(), opts.hidden)?;
    let mut gts = list_masks(gt_root, opts.gt_suffix.as_deref(), opts.hidden)?;
    let mut pairing = Pairing::default();
    // A suffix that no file name carries is a mistake (a typo, or the wrong
    // side), not something to ignore silently.
    for (flag, suffix, files, root) in [
        ("--pred-suffix", &opts.pred_suffix, &preds, pred_root),
        ("--gt-suffix", &opts.gt_suffix, &gts, gt_root),
    ] {
        let Some(s) = suffix.as_deref().filter(|s| !s.is_empty()) else {
            continue;
        };
        let carries = |p: &PathBuf| {
            p.file_stem()
                .is_some_and(|stem| stem.to_string_lossy().ends_with(s))
        };
        if !files.is_empty() && !files.values().any(carries) {
            let what = format!(
                "{flag} {s:?} matches no file name in {} (no stem ends with it)",
                root.display()
            );
            if !opts.allow_missing {
                return Err(Error::Pairing(format!(
                    "{what}: check the option (or pass --allow-missing to score anyway)"
                )));
            }
            pairing.unmatched_suffixes.push(what);
        }
    }
    for (key, pred) in preds {
        match gts.remove(&key) {
            Some(gt) => pairing.pairs.push(Pair { key, pred, gt }),
            None => pairing.unpaired_pred.push(pred),
        }
    }
    pairing.unpaired_gt = gts.into_values().collect();
    let unpaired = !pairing.unpaired_pred.is_empty() || !pairing.unpaired_gt.is_empty();
    if pairing.pairs.is_empty() {
        return Err(Error::Pairing(format!(
            "no prediction in {} has an annotation in {} with the same relative name{}\n{}",
            pred_root.display(),
            gt_root.display(),
            suffix_hint(opts),
            describe_unpaired(&pairing, pred_root, gt_root)
        )));
    }
    if unpaired && !opts.allow_missing {
        return Err(Error::Pairing(format!(
            "unpaired files (use --allow-missing to score only the pairs{}):\n{}",
            suffix_hint(opts),
            describe_unpaired(&pairing, pred_root, gt_root)
        )));
    }
    Ok(pairing)
}

fn suffix_hint(opts: &PairOptions) -> &'static str {
    if opts.pred_suffix.is_none() && opts.gt_suffix.is_none() {
        "; if names differ by a suffix such as `_label`, use --gt-suffix / --pred-suffix"
    } else {
        ""
    }
}

fn describe_unpaired(p: &Pairing, pred_root: &Path, gt_root: &Path) -> String {
    let side = |name: &str, root: &Path, files: &[PathBuf]| {
        if files.is_empty() {
            return String::new();
        }
        let mut s = format!(
            "  {} {name} file(s) in {} have no partner:\n",
            files.len(),
            root.display()
        );
        for f in files.iter().take(10) {
            s.push_str(&format!("    {}\n", f.display()));
        }
        if files.len() > 10 {
            s.push_str(&format!("    … and {} more\n", files.len() - 10));
        }
        s
    };
    let mut s = side("prediction", pred_root, &p.unpaired_pred);
    s.push_str(&side("annotation", gt_root, &p.unpaired_gt));
    s.trim_end().to_string()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn keys_strip_extension_and_suffix() {
        let root = Path::new("/data/gt");
        let k = key_of(
            root,
            Path::new("/data/gt/a/b/0001_label.png"),
            Some("_label"),
        )
        .unwrap();
        assert_eq!(k, "a/b/0001");
        let k = key_of(root, Path::new("/data/gt/x.npy"), None).unwrap();
        assert_eq!(k, "x");
    }
}

/// The most shards a run is split into (`--shard K/N`, N at most this).
pub const MAX_SHARDS: usize = 100_000;

/// A shard `K/N` of a sorted pair list: the `K`-th of `N` contiguous, nearly
/// equal slices (`K` from 1). The `N` shards partition the list exactly.
///
/// ```
/// use affmetrics::dataset::Shard;
/// let s: Shard = "2/3".parse().unwrap();
/// let items: Vec<u32> = (0..10).collect();
/// assert_eq!(s.range(items.len()), 3..6);
/// let all: Vec<_> = (1..=3).flat_map(|k| Shard { index: k, count: 3 }.range(10)).collect();
/// assert_eq!(all, items.iter().map(|&i| i as usize).collect::<Vec<_>>());
/// ```
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub struct Shard {
    /// Which shard, from 1.
    pub index: usize,
    /// How many shards.
    pub count: usize,
}

impl Shard {
    /// The index range of this shard in a list of `len` items:
    /// `floor((K−1)·len/N) .. floor(K·len/N)`.
    pub fn range(&self, len: usize) -> std::ops::Range<usize> {
        let at = |k: usize| (k as u128 * len as u128 / self.count as u128) as usize;
        at(self.index - 1)..at(self.index)
    }
}

impl std::str::FromStr for Shard {
    type Err = String;
    fn from_str(s: &str) -> std::result::Result<Self, String> {
        let bad = || format!("a shard is K/N with 1 <= K <= N (e.g. 3/8), not {s:?}");
        let (k, n) = s.split_once('/').ok_or_else(bad)?;
        let (index, count) = (
            k.trim().parse::<usize>().map_err(|_| bad())?,
            n.trim().parse::<usize>().map_err(|_| bad())?,
        );
        if index == 0 || count == 0 || index > count {
            return Err(bad());
        }
        if count > MAX_SHARDS {
            return Err(format!(
                "{count} shards is more than affmetrics splits a run into (at most {MAX_SHARDS})"
            ));
        }
        Ok(Shard { index, count })
    }
}

impl std::fmt::Display for Shard {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{}/{}", self.index, self.count)
    }
}

/// A fingerprint of the test set: SHA-256 (hex) of the sorted list of
/// `key \t annotation file size` lines. Runs of different models on the same
/// annotations share it; a different fingerprint means the runs did not see
/// the same annotation files.
pub fn fingerprint(pairs: &[Pair]) -> Result<String> {
    fingerprint_side(pairs, |p| &p.gt)
}

/// The same fingerprint of the prediction files (`key \t prediction size`):
/// shards of one run share it, runs of two models usually do not.
pub fn fingerprint_predictions(pairs: &[Pair]) -> Result<String> {
    fingerprint_side(pairs, |p| &p.pred)
}

fn fingerprint_side(pairs: &[Pair], file: fn(&Pair) -> &PathBuf) -> Result<String> {
    use sha2::{Digest, Sha256};
    let mut h = Sha256::new();
    for p in pairs {
        let path = file(p);
        let size = std::fs::metadata(path)
            .map(|m| m.len())
            .map_err(|e| Error::io(path, e))?;
        h.update(format!("{}\t{size}\n", p.key).as_bytes());
    }
    Ok(h.finalize().iter().map(|b| format!("{b:02x}")).collect())
}
