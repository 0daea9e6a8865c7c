//! Resampling units other than the image: groups of images that are not
//! independent of each other (the frames of one video sequence, the renders
//! of one object), named from the image keys.
//!
//! A block (cluster) bootstrap draws `G` of the `G` groups with replacement
//! and every image of a drawn group enters with the group's multiplicity; the
//! permutation test swaps the two runs' records of a whole group at once.
//! Both are the image-level methods applied to the per-group sums of the
//! per-image rows, so with one image per group they are the image-level
//! methods exactly.
//!
//! ```
//! use affmetrics::stats::GroupBy;
//! let by: GroupBy = "dir:1".parse().unwrap();
//! assert_eq!(by.group_of("seq03/000117").unwrap(), "seq03");
//! let by: GroupBy = r"regex:^(.+)_\d+$".parse().unwrap();
//! assert_eq!(by.group_of("kitchen_02_0117").unwrap(), "kitchen_02");
//! assert!(by.group_of("kitchen").is_err());
//! ```

use std::collections::BTreeMap;

use crate::error::{Error, Result};
use crate::measure::ResamplingUnit;

/// The longest `regex:` pattern accepted (in bytes): a pattern is compiled in
/// time and memory proportional to its length, and a key-naming pattern is
/// a few dozen characters.
pub const MAX_PATTERN_LEN: usize = 1000;

/// Fewer groups than this make block-bootstrap intervals too narrow and
/// group-level p-values too coarse to trust: the command line warns.
pub const FEW_GROUPS: usize = 10;

/// How image keys are gathered into groups (`--group-by`).
#[derive(Debug, Clone)]
pub enum GroupBy {
    /// `dir:N`: the `N`th directory of the key, counted from 1
    /// (`dir:1` of `ho3d/seq01/0001` is `ho3d`, `dir:2` is `seq01`). The last
    /// component, the file's own name, is never a directory.
    Dir(usize),
    /// `regex:PATTERN`: the text of the pattern's first capture group in the
    /// key (the leftmost match). A key that does not match, or whose first
    /// group does not take part in the match, is an error.
    Regex(Pattern),
}

/// A compiled `regex:` pattern with its source text.
#[derive(Debug, Clone)]
pub struct Pattern {
    source: String,
    re: regex_lite::Regex,
}

impl std::str::FromStr for GroupBy {
    type Err = Error;

    /// Parses `dir:N` (N ≥ 1) or `regex:PATTERN` (a pattern with at least one
    /// capture group, at most [`MAX_PATTERN_LEN`] bytes).
    fn from_str(s: &str) -> Result<Self> {
        let bad = |why: String| Error::Config(format!("--group-by {s:?}: {why}"));
        if let Some(n) = s.strip_prefix("dir:") {
            let n: usize = n.trim().parse().map_err(|_| {
                bad(format!(
                    "{n:?} is not a directory number (dir:1 is the first directory of the key)"
                ))
            })?;
            if n == 0 {
                return Err(bad(
                    "directories count from 1 (dir:1 is the first directory of the key)".into(),
                ));
            }
            Ok(GroupBy::Dir(n))
        } else if let Some(p) = s.strip_prefix("regex:") {
            if p.len() > MAX_PATTERN_LEN {
                return Err(bad(format!(
                    "the pattern is {} bytes long; at most {MAX_PATTERN_LEN} are accepted",
                    p.len()
                )));
            }
            let re =
                regex_lite::Regex::new(p).map_err(|e| bad(format!("not a valid pattern: {e}")))?;
            if re.captures_len() < 2 {
                return Err(bad(
                    "the pattern has no capture group: put the part of the key that names the group in parentheses, e.g. regex:^([^/]+)/".into(),
                ));
            }
            Ok(GroupBy::Regex(Pattern {
                source: p.to_string(),
                re,
            }))
        } else {
            Err(bad(
                "expected dir:N (the Nth directory of the image key, from 1) or regex:PATTERN (its first capture group)".into(),
            ))
        }
    }
}

impl std::fmt::Display for GroupBy {
    /// The spec as given: `dir:2`, `regex:^(.+)_\d+$`.
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            GroupBy::Dir(n) => write!(f, "dir:{n}"),
            GroupBy::Regex(p) => write!(f, "regex:{}", p.source),
        }
    }
}

impl GroupBy {
    /// The group of the image `key`, or an error naming the key and what is
    /// wrong.
    pub fn group_of<'k>(&self, key: &'k str) -> Result<&'k str> {
        let bad = |why: String| Error::Config(format!("--group-by {self}: image {key:?} {why}"));
        match self {
            GroupBy::Dir(n) => {
                let parts: Vec<&str> = key.split('/').collect();
                let dirs = parts.len() - 1;
                if *n > dirs {
                    return Err(bad(match dirs {
                        0 => "has no directory (keys are relative paths; use regex:PATTERN to take the group from the file name)".into(),
                        1 => "has only 1 directory (dir:1 is the first; the file name is never a group)".into(),
                        d => format!("has only {d} directories (dir:1 is the first; the file name is never a group)"),
                    }));
                }
                Ok(parts[*n - 1])
            }
            GroupBy::Regex(p) => match p.re.captures(key) {
                None => Err(bad(format!("does not match the pattern {:?}", p.source))),
                Some(c) => match c.get(1) {
                    Some(m) => Ok(m.as_str()),
                    None => Err(bad(format!(
                        "matches {:?} but its first capture group takes no part in the match",
                        p.source
                    ))),
                },
            },
        }
    }
}

/// The images of a run gathered into groups.
///
/// Groups are numbered in ascending order of their names; `member[i]` is
/// the group of the `i`th image in the order given.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Groups {
    names: Vec<String>,
    member: Vec<usize>,
}

impl Groups {
    /// Gathers the images named by `keys` (in that order) with `by`. At
    /// least two groups are needed (with one, every resample would be the
    /// whole test set); the error says so.
    pub fn new<'k>(keys: impl IntoIterator<Item = &'k str>, by: &GroupBy) -> Result<Self> {
        let labels: Vec<&str> = keys
            .into_iter()
            .map(|k| by.group_of(k))
            .collect::<Result<_>>()?;
        let mut index: BTreeMap<&str, usize> = labels.iter().map(|&l| (l, 0)).collect();
        for (i, v) in index.values_mut().enumerate() {
            *v = i;
        }
        if index.len() < 2 {
            return Err(Error::Config(format!(
                "--group-by {by}: {} image(s) in {} group(s){}: resampling groups needs at least 2 (with one, every resample is the whole test set and the interval has no width)",
                labels.len(),
                index.len(),
                index
                    .keys()
                    .next()
                    .map(|g| format!(" ({g:?})"))
                    .unwrap_or_default()
            )));
        }
        Ok(Self {
            member: labels.iter().map(|l| index[l]).collect(),
            names: index.into_keys().map(String::from).collect(),
        })
    }

    /// Number of groups.
    pub fn len(&self) -> usize {
        self.names.len()
    }

    /// Always false: there are at least two groups.
    pub fn is_empty(&self) -> bool {
        self.names.is_empty()
    }

    /// The group names, ascending.
    pub fn names(&self) -> &[String] {
        &self.names
    }

    /// The group of each image, in the order the keys were given.
    pub fn member(&self) -> &[usize] {
        &self.member
    }
}

/// What a resampling method drew: every image on its own, or whole groups.
#[derive(Debug, Clone, Default)]
pub enum Resampling {
    /// Images, independently (the default).
    #[default]
    Images,
    /// Whole groups of images (block bootstrap; group-wise swaps).
    Groups(GroupBy),
}

/// Adds `"resampling_unit"` and `"groups"` to the JSON object `obj`
/// describing a resampling method, when whole groups were resampled
/// (documents without grouping stay as they were).
pub(crate) fn add_unit_json(obj: &mut serde_json::Value, unit: &ResamplingUnit) {
    if let (serde_json::Value::Object(map), true) = (obj, unit.is_grouped()) {
        map.insert("resampling_unit".into(), serde_json::json!(unit.unit));
        map.insert("groups".into(), serde_json::json!(unit.groups));
    }
}

/// The groups of `keys` under `r` (`None` for the image unit) and the unit
/// to report.
pub(crate) fn gather<'k>(
    keys: impl IntoIterator<Item = &'k str>,
    r: &Resampling,
) -> Result<(Option<Groups>, ResamplingUnit)> {
    match r {
        Resampling::Images => Ok((None, ResamplingUnit::image())),
        Resampling::Groups(by) => {
            let g = Groups::new(keys, by)?;
            let unit = ResamplingUnit {
                unit: format!("group ({by})"),
                groups: Some(g.len()),
            };
            Ok((Some(g), unit))
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn err(spec: &str) -> String {
        spec.parse::<GroupBy>().unwrap_err().to_string()
    }

    #[test]
    fn specs_parse_or_say_what_is_wrong() {
        assert!(matches!("dir:2".parse::<GroupBy>(), Ok(GroupBy::Dir(2))));
        assert!(err("dir:0").contains("count from 1"), "{}", err("dir:0"));
        assert!(err("dir:x").contains("not a directory number"));
        assert!(err("dir:99999999999999999999999").contains("not a directory number"));
        assert!(err("seq").contains("expected dir:N"));
        assert!(err("regex:seq").contains("no capture group"));
        assert!(err("regex:(").contains("not a valid pattern"));
        let long = format!("regex:({})", "a".repeat(MAX_PATTERN_LEN));
        assert!(err(&long).contains("at most 1000"));
        // Within the length limit, but compiling to a huge automaton:
        // regex-lite's size limit refuses it.
        assert!(err("regex:((a{1000}){1000})").contains("not a valid pattern"));
        let by: GroupBy = r"regex:^(\w+)-\d+$".parse().unwrap();
        assert_eq!(by.to_string(), r"regex:^(\w+)-\d+$");
    }

    #[test]
    fn keys_without_the_group_are_errors_naming_the_key() {
        let d2 = GroupBy::Dir(2);
        assert_eq!(d2.group_of("a/b/c").unwrap(), "b");
        let e = d2.group_of("a/c").unwrap_err().to_string();
        assert!(e.contains("\"a/c\" has only 1 directory"), "{e}");
        let e = GroupBy::Dir(1).group_of("c").unwrap_err().to_string();
        assert!(e.contains("\"c\" has no directory"), "{e}");
        let e = GroupBy::Dir(usize::MAX).group_of("a/b/c").unwrap_err();
        assert!(e.to_string().contains("only 2 directories"), "{e}");
        let by: GroupBy = "regex:^(a)?b".parse().unwrap();
        let e = by.group_of("bx").unwrap_err().to_string();
        assert!(
            e.contains("\"bx\" matches") && e.contains("takes no part"),
            "{e}"
        );
        let e = by.group_of("zz").unwrap_err().to_string();
        assert!(e.contains("\"zz\" does not match"), "{e}");
    }

    #[test]
    fn groups_are_numbered_by_name_and_need_two() {
        let by = GroupBy::Dir(1);
        let g = Groups::new(["s2/1", "s1/1", "s2/2", "s10/1"], &by).unwrap();
        assert_eq!(g.names(), ["s1", "s10", "s2"]);
        assert_eq!(g.member(), [2, 0, 2, 1]);
        let e = Groups::new(["s1/1", "s1/2"], &by).unwrap_err().to_string();
        assert!(e.contains("2 image(s) in 1 group(s) (\"s1\")"), "{e}");
        assert!(e.contains("at least 2"), "{e}");
        let e = Groups::new([], &by).unwrap_err().to_string();
        assert!(e.contains("0 image(s) in 0 group(s):"), "{e}");
    }
}
