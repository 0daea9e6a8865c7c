//! Label conventions applied to decoded masks before they are measured
//! (docs/metrics.md §1.5): a label map (`from → to`, e.g. Cityscapes label
//! ids → train ids) and reduce-zero-label (ADE20K), composed into one
//! lookup table per mask side.

use std::collections::BTreeMap;
use std::path::Path;
use std::sync::Arc;

use crate::error::{Error, Result};
use crate::io::Mask;

/// A label map: each listed id `from` becomes `to`; ids not listed keep
/// their value, or are an error when the map is strict.
///
/// ```
/// let m = affmetrics::LabelMap::from_pairs([(7, 0), (8, 1)], false).unwrap();
/// assert_eq!(m.get(7), Some(0));
/// assert_eq!(m.get(9), None);
/// ```
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct LabelMap {
    entries: BTreeMap<u16, u16>,
    strict: bool,
}

impl LabelMap {
    /// A map from `(from, to)` pairs; an id listed twice is an error.
    pub fn from_pairs(pairs: impl IntoIterator<Item = (u16, u16)>, strict: bool) -> Result<Self> {
        let mut entries = BTreeMap::new();
        for (from, to) in pairs {
            if let Some(prev) = entries.insert(from, to) {
                return Err(Error::Config(format!(
                    "label map: id {from} is mapped twice (to {prev} and to {to})"
                )));
            }
        }
        Ok(Self { entries, strict })
    }

    /// Reads a map file: CSV rows `from,to` (an optional header `from,to`;
    /// lines starting with `#` are comments), or JSON — an object
    /// `{"7": 0, …}` or a list of `[from, to]` pairs — chosen by the `.json`
    /// extension. Ids are integers in `0..=65535`.
    pub fn read(path: &Path, strict: bool) -> Result<Self> {
        let text = std::fs::read_to_string(path).map_err(|e| Error::io(path, e))?;
        let bad = |reason: String| Error::Format {
            path: path.to_path_buf(),
            reason,
        };
        let is_json = path
            .extension()
            .is_some_and(|e| e.eq_ignore_ascii_case("json"));
        let pairs = if is_json {
            json_pairs(&text).map_err(bad)?
        } else {
            csv_pairs(&text).map_err(bad)?
        };
        if pairs.is_empty() {
            return Err(bad("the label map lists no ids".into()));
        }
        Self::from_pairs(pairs, strict).map_err(|e| bad(e.to_string()))
    }

    /// Where `id` goes, if listed.
    pub fn get(&self, id: u16) -> Option<u16> {
        self.entries.get(&id).copied()
    }

    /// Whether ids not listed are an error.
    pub fn is_strict(&self) -> bool {
        self.strict
    }

    /// The `(from, to)` pairs, ascending by `from`.
    pub fn pairs(&self) -> impl Iterator<Item = (u16, u16)> + '_ {
        self.entries.iter().map(|(&f, &t)| (f, t))
    }
}

fn id(cell: &str, line: usize) -> std::result::Result<u16, String> {
    cell.trim().parse::<u16>().map_err(|_| {
        format!(
            "line {line}: {:?} is not a label id (an integer in 0..=65535)",
            cell.trim()
        )
    })
}

fn csv_pairs(text: &str) -> std::result::Result<Vec<(u16, u16)>, String> {
    let mut out = Vec::new();
    for (i, line) in text.lines().enumerate() {
        let (n, line) = (i + 1, line.trim());
        if line.is_empty() || line.starts_with('#') {
            continue;
        }
        let cells: Vec<&str> = line.split(',').collect();
        if cells.len() != 2 {
            return Err(format!(
                "line {n}: expected two cells `from,to`, found {}",
                cells.len()
            ));
        }
        if out.is_empty() && cells[0].trim() == "from" && cells[1].trim() == "to" {
            continue;
        }
        out.push((id(cells[0], n)?, id(cells[1], n)?));
    }
    Ok(out)
}

fn json_pairs(text: &str) -> std::result::Result<Vec<(u16, u16)>, String> {
    let v: serde_json::Value =
        serde_json::from_str(text).map_err(|e| format!("not valid JSON: {e}"))?;
    let num = |v: &serde_json::Value, what: &str| -> std::result::Result<u16, String> {
        v.as_u64()
            .and_then(|n| u16::try_from(n).ok())
            .ok_or_else(|| format!("{what}: {v} is not a label id (an integer in 0..=65535)"))
    };
    match v {
        serde_json::Value::Object(m) => m
            .iter()
            .map(|(k, to)| {
                let from = k
                    .parse::<u16>()
                    .map_err(|_| format!("key {k:?} is not a label id"))?;
                Ok((from, num(to, &format!("the value of {k:?}"))?))
            })
            .collect(),
        serde_json::Value::Array(items) => items
            .iter()
            .enumerate()
            .map(|(i, item)| match item.as_array().map(Vec::as_slice) {
                Some([from, to]) => Ok((
                    num(from, &format!("entry {i}"))?,
                    num(to, &format!("entry {i}"))?,
                )),
                _ => Err(format!(
                    "entry {i}: expected a pair [from, to], found {item}"
                )),
            })
            .collect(),
        _ => Err("expected an object {\"from\": to, …} or a list of [from, to] pairs".into()),
    }
}

/// Marks an id that a strict label map does not list.
const UNMAPPED: u32 = u32::MAX;

/// One lookup table over every 16-bit id: reduce-zero-label first (as
/// mmseg's `LoadAnnotations` does), then the label map.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct LabelTransform {
    lut: Arc<Vec<u32>>,
}

impl LabelTransform {
    /// The transform of reduce-zero-label (when `reduce_zero` holds the
    /// ignore id) followed by `map`. Reduce-zero-label sends 0 and the
    /// ignore id to the ignore id and every other id `v` to `v − 1`, as
    /// mmseg's ADE20K pipeline does with ignore 255.
    ///
    /// ```
    /// use affmetrics::LabelTransform;
    /// let t = LabelTransform::new(Some(255), None);
    /// let mut m = ndarray::array![[0u16, 1, 2], [150, 255, 151]];
    /// t.apply(&mut m).unwrap();
    /// assert_eq!(m, ndarray::array![[255u16, 0, 1], [149, 255, 150]]);
    /// ```
    pub fn new(reduce_zero: Option<u16>, map: Option<&LabelMap>) -> Self {
        let lut = (0..=u16::MAX)
            .map(|v| {
                let v = match reduce_zero {
                    Some(ignore) if v == 0 || v == ignore => ignore,
                    Some(_) => v - 1,
                    None => v,
                };
                match map {
                    Some(m) => match m.get(v) {
                        Some(to) => u32::from(to),
                        None if m.is_strict() => UNMAPPED,
                        None => u32::from(v),
                    },
                    None => u32::from(v),
                }
            })
            .collect();
        Self { lut: Arc::new(lut) }
    }

    /// Reduce-zero-label alone, with ignore id `ignore`.
    pub fn reduce_zero_label(ignore: u16) -> Self {
        Self::new(Some(ignore), None)
    }

    /// Rewrites every pixel of `mask`; an id a strict map does not list
    /// leaves the mask partly rewritten and returns `Err((id, pixels))` for
    /// the smallest such id (the caller names the file).
    pub fn apply(&self, mask: &mut Mask) -> std::result::Result<(), (u16, u64)> {
        // The smallest unmapped id and its pixels.
        let mut unmapped: Option<(u16, u64)> = None;
        for v in mask.iter_mut() {
            let to = self.lut[usize::from(*v)];
            if to != UNMAPPED {
                *v = to as u16;
                continue;
            }
            unmapped = match unmapped {
                Some((id, n)) if id == *v => Some((id, n + 1)),
                Some((id, n)) if id < *v => Some((id, n)),
                _ => Some((*v, 1)),
            };
        }
        unmapped.map_or(Ok(()), Err)
    }
}

/// The transforms applied to each side of a pair (`None`: as read).
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub struct LabelMapping {
    /// Applied to annotations.
    pub gt: Option<LabelTransform>,
    /// Applied to predictions.
    pub pred: Option<LabelTransform>,
    /// The label map's file, named in errors.
    pub map_file: Option<std::path::PathBuf>,
}

impl LabelMapping {
    /// Applies the side's transform to a mask read from `path`.
    pub(crate) fn apply(&self, gt_side: bool, mask: &mut Mask, path: &Path) -> Result<()> {
        let t = if gt_side { &self.gt } else { &self.pred };
        let Some(t) = t else { return Ok(()) };
        t.apply(mask).map_err(|(id, pixels)| Error::Format {
            path: path.to_path_buf(),
            reason: format!(
                "label id {id} ({pixels} pixels) is not in the strict label map{}: list every id the masks hold",
                self.map_file
                    .as_ref()
                    .map(|p| format!(" {}", p.display()))
                    .unwrap_or_default()
            ),
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn csv_and_json_forms_agree_and_errors_name_the_line() {
        let d = tempfile::tempdir().unwrap();
        let csv = d.path().join("m.csv");
        std::fs::write(&csv, "# labelIds -> trainIds\nfrom,to\n7,0\n8, 1\n0,255\n").unwrap();
        let json = d.path().join("m.json");
        std::fs::write(&json, r#"{"7": 0, "8": 1, "0": 255}"#).unwrap();
        let pairs = d.path().join("p.json");
        std::fs::write(&pairs, "[[7, 0], [8, 1], [0, 255]]").unwrap();
        let a = LabelMap::read(&csv, false).unwrap();
        assert_eq!(a, LabelMap::read(&json, false).unwrap());
        assert_eq!(a, LabelMap::read(&pairs, false).unwrap());
        assert_eq!(
            a.pairs().collect::<Vec<_>>(),
            vec![(0, 255), (7, 0), (8, 1)]
        );
        for (text, needle) in [
            ("7,0\n8,x\n", "line 2"),
            ("7,0,1\n", "two cells"),
            ("7,0\n7,1\n", "mapped twice"),
            ("70000,1\n", "0..=65535"),
            ("# nothing\n", "no ids"),
        ] {
            std::fs::write(&csv, text).unwrap();
            let e = LabelMap::read(&csv, false).unwrap_err().to_string();
            assert!(e.contains("m.csv") && e.contains(needle), "{text:?}: {e}");
        }
        std::fs::write(&json, r#"{"7": -1}"#).unwrap();
        assert!(LabelMap::read(&json, false).is_err());
    }

    #[test]
    fn reduce_then_map_and_strict_maps() {
        // mmseg order: reduce-zero-label, then the map.
        let m = LabelMap::from_pairs([(0, 5)], false).unwrap();
        let t = LabelTransform::new(Some(255), Some(&m));
        let mut mask = ndarray::array![[1u16, 0, 2]];
        t.apply(&mut mask).unwrap();
        assert_eq!(mask, ndarray::array![[5u16, 255, 1]]);

        let strict = LabelMap::from_pairs([(1, 0)], true).unwrap();
        let t = LabelTransform::new(None, Some(&strict));
        let mut mask = ndarray::array![[1u16, 9, 9, 4]];
        assert_eq!(t.apply(&mut mask), Err((4, 1)));
    }
}
