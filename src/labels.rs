//! Label conventions applied to decoded masks before they are measured
//! (docs/metrics.md §1.5): a label map (`from → to`, e.g. Cityscapes label
//! ids → train ids) and reduce-zero-label (ADE20K), composed into one
//! lookup table per mask side.

use std::collections::BTreeMap;
use std::path::Path;
use std::sync::Arc;

use serde::{Deserialize, Serialize};

use crate::classes::{ClassSet, Preset};
use crate::error::{Error, Result};
use crate::io::Mask;

/// A label map: each listed id `from` becomes `to`; ids not listed keep
/// their value, or are an error when the map is strict.
///
/// ```
/// let m = affmetrics::labels::LabelMap::from_pairs([(7, 0), (8, 1)], false).unwrap();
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
    /// lines starting with `#` are comments; a UTF-8 byte-order mark, as
    /// Excel writes it, is skipped), or JSON — an object `{"7": 0, …}` or a
    /// list of `[from, to]` pairs — chosen by the `.json` extension. Ids are
    /// integers in `0..=65535`; an id listed twice is an error in every
    /// form. Only a regular file of at most [`MAX_LABEL_MAP_BYTES`] is read.
    pub fn read(path: &Path, strict: bool) -> Result<Self> {
        let text = crate::user_text::read_user_text(path, MAX_LABEL_MAP_BYTES, "label map")?;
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

/// The largest label map file read (16 MiB: every one of the 65536 ids
/// listed takes some 1.3 MB; the rest is room for comments).
pub const MAX_LABEL_MAP_BYTES: u64 = 16 << 20;

fn json_id(v: &serde_json::Value, what: &str) -> std::result::Result<u16, String> {
    v.as_u64()
        .and_then(|n| u16::try_from(n).ok())
        .ok_or_else(|| format!("{what}: {v} is not a label id (an integer in 0..=65535)"))
}

/// The pairs of a JSON map, read by a visitor that sees every key of an
/// object as it is parsed: `serde_json::Value` keeps only the last of a
/// repeated key, which would let `{"7": 0, "7": 3}` pass as `7 → 3`.
struct JsonPairs;

impl<'de> serde::de::Visitor<'de> for JsonPairs {
    type Value = Vec<(u16, u16)>;

    fn expecting(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
        f.write_str("an object {\"from\": to, …} or a list of [from, to] pairs")
    }

    fn visit_map<A: serde::de::MapAccess<'de>>(
        self,
        mut map: A,
    ) -> std::result::Result<Self::Value, A::Error> {
        use serde::de::Error as _;
        let mut seen: BTreeMap<u16, u16> = BTreeMap::new();
        let mut out = Vec::new();
        while let Some(k) = map.next_key::<String>()? {
            let to: serde_json::Value = map.next_value()?;
            let from = k
                .parse::<u16>()
                .map_err(|_| A::Error::custom(format!("key {k:?} is not a label id")))?;
            let to = json_id(&to, &format!("the value of {k:?}")).map_err(A::Error::custom)?;
            if let Some(prev) = seen.insert(from, to) {
                return Err(A::Error::custom(format!(
                    "label map: id {from} is mapped twice (to {prev} and to {to})"
                )));
            }
            out.push((from, to));
        }
        Ok(out)
    }

    fn visit_seq<A: serde::de::SeqAccess<'de>>(
        self,
        mut seq: A,
    ) -> std::result::Result<Self::Value, A::Error> {
        use serde::de::Error as _;
        let mut out = Vec::new();
        while let Some(item) = seq.next_element::<serde_json::Value>()? {
            let i = out.len();
            let pair = match item.as_array().map(Vec::as_slice) {
                Some([from, to]) => (
                    json_id(from, &format!("entry {i}")).map_err(A::Error::custom)?,
                    json_id(to, &format!("entry {i}")).map_err(A::Error::custom)?,
                ),
                _ => {
                    return Err(A::Error::custom(format!(
                        "entry {i}: expected a pair [from, to], found {item}"
                    )));
                }
            };
            out.push(pair);
        }
        Ok(out)
    }
}

fn json_pairs(text: &str) -> std::result::Result<Vec<(u16, u16)>, String> {
    use serde::Deserializer as _;
    let mut de = serde_json::Deserializer::from_str(text);
    let pairs = de.deserialize_any(JsonPairs).and_then(|p| {
        de.end()?;
        Ok(p)
    });
    pairs.map_err(|e| match e.classify() {
        serde_json::error::Category::Data => e.to_string(),
        _ => format!("not valid JSON: {e}"),
    })
}

/// Marks an id that a strict label map does not list.
const UNMAPPED: u32 = u32::MAX;

/// Marks an annotation id that reduce-zero-label would send onto the ignore
/// id without being 0 (16-bit 256 with ignore 255): out of range, since its
/// pixels would silently count nowhere.
const ONTO_IGNORE: u32 = u32::MAX - 1;

/// Why a [`LabelTransform`] refused a mask.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum LabelRefusal {
    /// Reduce-zero-label takes this id (not 0) down onto the ignore id:
    /// the annotation holds an id past the classes.
    OntoIgnore,
    /// A strict label map does not list the id the mask holds after
    /// reduce-zero-label (`reduced`: that id, when reduce-zero-label
    /// changed it).
    Unlisted {
        /// The id after reduce-zero-label, when it differs from the one read.
        reduced: Option<u16>,
    },
}

/// The smallest id of a mask a [`LabelTransform`] refused, as the file
/// holds it, with its pixel count and the step that refused it.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct RefusedLabel {
    /// The id as read from the mask.
    pub id: u16,
    /// Pixels holding it.
    pub pixels: u64,
    /// Which step refused it.
    pub why: LabelRefusal,
}

/// One lookup table over every 16-bit id: reduce-zero-label first (as
/// mmseg's `LoadAnnotations` does), then the label map.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct LabelTransform {
    lut: Arc<Vec<u32>>,
    reduce_zero: Option<u16>,
}

impl LabelTransform {
    /// The transform of reduce-zero-label (when `reduce_zero` holds the
    /// ignore id) followed by `map`. Reduce-zero-label sends 0 and the
    /// ignore id to the ignore id and every other id `v` to `v − 1`, as
    /// mmseg's ADE20K pipeline does with ignore 255; an id that `v − 1`
    /// would send onto the ignore id (256 with ignore 255) is refused.
    ///
    /// ```
    /// use affmetrics::labels::LabelTransform;
    /// let t = LabelTransform::new(Some(255), None);
    /// let mut m = ndarray::array![[0u16, 1, 2], [150, 255, 151]];
    /// t.apply(&mut m).unwrap();
    /// assert_eq!(m, ndarray::array![[255u16, 0, 1], [149, 255, 150]]);
    /// let mut m = ndarray::array![[1u16, 256]];
    /// assert_eq!(t.apply(&mut m).unwrap_err().id, 256);
    /// ```
    pub fn new(reduce_zero: Option<u16>, map: Option<&LabelMap>) -> Self {
        let lut = (0..=u16::MAX)
            .map(|v| {
                let v = match reduce_zero {
                    Some(ignore) if v == 0 || v == ignore => ignore,
                    Some(ignore) if v - 1 == ignore => return ONTO_IGNORE,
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
        Self {
            lut: Arc::new(lut),
            reduce_zero,
        }
    }

    /// Reduce-zero-label alone, with ignore id `ignore`.
    pub fn reduce_zero_label(ignore: u16) -> Self {
        Self::new(Some(ignore), None)
    }

    /// Rewrites every pixel of `mask`; an id refused (one a strict map does
    /// not list, or one reduce-zero-label would send onto the ignore id)
    /// leaves the mask partly rewritten and returns the smallest such id,
    /// as read, with its pixels (the caller names the file).
    pub fn apply(&self, mask: &mut Mask) -> std::result::Result<(), RefusedLabel> {
        // The smallest refused id and its pixels.
        let mut refused: Option<(u16, u64)> = None;
        for v in mask.iter_mut() {
            let to = self.lut[usize::from(*v)];
            if to < ONTO_IGNORE {
                *v = to as u16;
                continue;
            }
            refused = match refused {
                Some((id, n)) if id == *v => Some((id, n + 1)),
                Some((id, n)) if id < *v => Some((id, n)),
                _ => Some((*v, 1)),
            };
        }
        let Some((id, pixels)) = refused else {
            return Ok(());
        };
        let why = if self.lut[usize::from(id)] == ONTO_IGNORE {
            LabelRefusal::OntoIgnore
        } else {
            let reduced = match self.reduce_zero {
                Some(ignore) if id == 0 || id == ignore => ignore,
                Some(_) => id - 1,
                None => id,
            };
            LabelRefusal::Unlisted {
                reduced: (reduced != id).then_some(reduced),
            }
        };
        Err(RefusedLabel { id, pixels, why })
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
    /// Applies the side's transform to a mask read from `path`, whose ids
    /// must then be one of the `classes` (or the ignore id).
    pub(crate) fn apply(
        &self,
        gt_side: bool,
        mask: &mut Mask,
        path: &Path,
        classes: &crate::classes::ClassSet,
    ) -> Result<()> {
        let t = if gt_side { &self.gt } else { &self.pred };
        let Some(t) = t else { return Ok(()) };
        t.apply(mask).map_err(|r| self.refusal(r, path, classes))
    }

    fn refusal(&self, r: RefusedLabel, path: &Path, classes: &crate::classes::ClassSet) -> Error {
        let RefusedLabel { id, pixels, why } = r;
        let reduced = match why {
            LabelRefusal::OntoIgnore => {
                return Error::LabelOutOfRange {
                    path: path.to_path_buf(),
                    classes: classes.len(),
                    ignore: classes.ignore(),
                    offending: vec![(id, pixels)],
                };
            }
            LabelRefusal::Unlisted { reduced } => reduced,
        };
        let file = self
            .map_file
            .as_ref()
            .map(|p| format!(" {}", p.display()))
            .unwrap_or_default();
        let step = match reduced {
            Some(r) => format!(
                ", which reduce-zero-label made {r}, and the map applies after it: list the reduced ids"
            ),
            None => ": list every id the masks hold".to_string(),
        };
        Error::Format {
            path: path.to_path_buf(),
            reason: format!(
                "label id {id} ({pixels} pixels) is not in the strict label map{file}{step}"
            ),
        }
    }
}

/// Which masks a label map rewrites.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum MapSide {
    /// Annotations only, as mmseg applies its `label_map` (predictions
    /// already hold the train ids a model outputs).
    #[default]
    Gt,
    /// Predictions only.
    Pred,
    /// Both (predictions in the annotations' ids, e.g. cityscapesScripts'
    /// label-id predictions).
    Both,
}

/// A run's label conventions as given, before they meet its classes:
/// reduce-zero-label (a preset's, or asked for) and a label map read from
/// a file. [`LabelOptions::resolve`] turns them, once, into the transforms
/// each side applies and what the run's config records of them.
#[derive(Debug, Clone, Default)]
pub struct LabelOptions {
    /// Read annotations as mmseg's `reduce_zero_label` does (0 → the
    /// ignore id, every other id − 1); needs an ignore id.
    pub reduce_zero_label: bool,
    /// The label map and the file it was read from.
    pub map: Option<(std::path::PathBuf, LabelMap)>,
    /// Which masks the label map rewrites.
    pub map_on: MapSide,
}

/// What a run's config records of its label conventions (the keys
/// `reduce_zero_label` and `label_map`, beside the other settings).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct LabelConfig {
    /// Whether annotations were reduced.
    pub reduce_zero_label: bool,
    /// The label map, when one was given.
    pub label_map: Option<LabelMapConfig>,
}

/// A label map as a run's config records it.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct LabelMapConfig {
    /// The file it was read from.
    pub file: std::path::PathBuf,
    /// Which masks it rewrote.
    pub on: MapSide,
    /// Whether an unlisted id was an error.
    pub strict: bool,
    /// Its `[from, to]` pairs, ascending by `from`.
    pub pairs: Vec<[u16; 2]>,
}

/// Why label conventions cannot apply to a class set.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum LabelOptionsError {
    /// Reduce-zero-label sends annotation 0 to the ignore id, and the
    /// classes have none.
    #[error(
        "reduce-zero-label sends annotation 0 to the ignore id: the classes need one (mmseg uses 255)"
    )]
    ReduceWithoutIgnore,
}

impl LabelOptions {
    /// The transforms for each side, and what the run's config records of
    /// them (`None` when nothing is remapped, so that such runs keep their
    /// config unchanged).
    ///
    /// ```
    /// use affmetrics::labels::{LabelOptions, LabelOptionsError};
    /// use affmetrics::ClassSet;
    /// let reduce = LabelOptions { reduce_zero_label: true, ..Default::default() };
    /// let classes = ClassSet::numbered(150).unwrap();
    /// assert_eq!(reduce.resolve(&classes).unwrap_err(), LabelOptionsError::ReduceWithoutIgnore);
    /// let classes = classes.with_ignore(Some(255)).unwrap();
    /// let (mapping, config) = reduce.resolve(&classes).unwrap();
    /// assert!(mapping.gt.is_some() && mapping.pred.is_none());
    /// assert!(config.unwrap().reduce_zero_label);
    /// ```
    pub fn resolve(
        &self,
        classes: &ClassSet,
    ) -> std::result::Result<(LabelMapping, Option<LabelConfig>), LabelOptionsError> {
        let reduce_ignore = match (self.reduce_zero_label, classes.ignore()) {
            (false, _) => None,
            (true, Some(i)) => Some(i),
            (true, None) => return Err(LabelOptionsError::ReduceWithoutIgnore),
        };
        if reduce_ignore.is_none() && self.map.is_none() {
            return Ok((LabelMapping::default(), None));
        }
        let on_gt = matches!(self.map_on, MapSide::Gt | MapSide::Both);
        let on_pred = matches!(self.map_on, MapSide::Pred | MapSide::Both);
        let map = self.map.as_ref().map(|(_, m)| m);
        let gt_map = map.filter(|_| on_gt);
        let pred_map = map.filter(|_| on_pred);
        let gt = (reduce_ignore.is_some() || gt_map.is_some())
            .then(|| LabelTransform::new(reduce_ignore, gt_map));
        let pred = pred_map.map(|m| LabelTransform::new(None, Some(m)));
        let config = LabelConfig {
            reduce_zero_label: self.reduce_zero_label,
            label_map: self.map.as_ref().map(|(file, m)| LabelMapConfig {
                file: file.clone(),
                on: self.map_on,
                strict: m.is_strict(),
                pairs: m.pairs().map(|(f, t)| [f, t]).collect(),
            }),
        };
        let mapping = LabelMapping {
            gt,
            pred,
            map_file: self.map.as_ref().map(|(file, _)| file.clone()),
        };
        Ok((mapping, Some(config)))
    }
}

/// A run's conventions as one value: its classes (names, background, ignore
/// id) and how its masks are read (reduce-zero-label, a label map). A
/// [`Preset`] yields one ([`Preset::conventions`]); a front end starts from
/// it, or from [`Conventions::new`] for classes given by name or count,
/// and overrides the fields its user set.
///
/// ```
/// use affmetrics::labels::Conventions;
/// use affmetrics::Preset;
/// let ade = Preset::Ade20k.conventions();
/// assert_eq!(ade.classes.len(), 150);
/// assert_eq!(ade.classes.ignore(), Some(255));
/// assert!(ade.labels.reduce_zero_label);
/// let (mapping, config) = ade.resolve().unwrap();
/// assert!(mapping.gt.is_some() && config.unwrap().reduce_zero_label);
/// let umd = Preset::Umd.conventions();
/// assert_eq!(umd.classes.background(), Some(0));
/// assert_eq!(umd.resolve().unwrap().1, None);
/// ```
#[derive(Debug, Clone)]
pub struct Conventions {
    /// The classes, with the background and ignore ids.
    pub classes: ClassSet,
    /// How masks are read before they are measured.
    pub labels: LabelOptions,
}

impl Conventions {
    /// The conventions of `classes`, masks read as they are.
    pub fn new(classes: ClassSet) -> Self {
        Self {
            classes,
            labels: LabelOptions::default(),
        }
    }

    /// The transforms for each side and what the run's config records of
    /// them ([`LabelOptions::resolve`] against these classes).
    pub fn resolve(
        &self,
    ) -> std::result::Result<(LabelMapping, Option<LabelConfig>), LabelOptionsError> {
        self.labels.resolve(&self.classes)
    }
}

impl Preset {
    /// Everything the preset decides: its classes, background and ignore
    /// id, and reduce-zero-label (ADE20K's); no label map.
    pub fn conventions(self) -> Conventions {
        Conventions {
            classes: ClassSet::preset(self),
            labels: LabelOptions {
                reduce_zero_label: self.reduce_zero_label(),
                ..LabelOptions::default()
            },
        }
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
    fn a_repeated_json_key_is_mapped_twice_like_the_other_forms() {
        let d = tempfile::tempdir().unwrap();
        let json = d.path().join("m.json");
        for text in [
            r#"{"7": 0, "7": 3}"#,
            r#"{"7": 0, "8": 1, "7": 0}"#,
            "[[7, 0], [7, 3]]",
        ] {
            std::fs::write(&json, text).unwrap();
            let e = LabelMap::read(&json, false).unwrap_err().to_string();
            assert!(
                e.contains("m.json") && e.contains("id 7 is mapped twice"),
                "{text}: {e}"
            );
        }
        std::fs::write(&json, r#"{"7": 0"#).unwrap();
        let e = LabelMap::read(&json, false).unwrap_err().to_string();
        assert!(e.contains("not valid JSON"), "{e}");
        std::fs::write(&json, r#"{"7": 0} {"#).unwrap();
        assert!(LabelMap::read(&json, false).is_err());
    }

    #[test]
    fn a_byte_order_mark_is_skipped() {
        let d = tempfile::tempdir().unwrap();
        let (plain, bom) = (d.path().join("a.csv"), d.path().join("b.csv"));
        std::fs::write(&plain, "from,to\n7,0\n").unwrap();
        std::fs::write(&bom, "\u{feff}from,to\r\n7,0\r\n").unwrap();
        assert_eq!(
            LabelMap::read(&bom, false).unwrap(),
            LabelMap::read(&plain, false).unwrap()
        );
    }

    #[test]
    fn reduce_zero_label_refuses_an_id_it_would_send_onto_the_ignore_id() {
        let t = LabelTransform::reduce_zero_label(255);
        let mut mask = ndarray::array![[0u16, 255, 256, 256, 257]];
        let e = t.apply(&mut mask).unwrap_err();
        assert_eq!((e.id, e.pixels, e.why), (256, 2, LabelRefusal::OntoIgnore));
        // With a strict map after it, the refused id is the one read, and
        // the reduced id is named too.
        let strict = LabelMap::from_pairs([(0, 0)], true).unwrap();
        let t = LabelTransform::new(Some(255), Some(&strict));
        let mut mask = ndarray::array![[1u16, 2, 2]];
        let e = t.apply(&mut mask).unwrap_err();
        assert_eq!((e.id, e.pixels), (2, 2));
        assert_eq!(e.why, LabelRefusal::Unlisted { reduced: Some(1) });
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
        let e = t.apply(&mut mask).unwrap_err();
        assert_eq!((e.id, e.pixels), (4, 1));
        assert_eq!(e.why, LabelRefusal::Unlisted { reduced: None });
    }
}
