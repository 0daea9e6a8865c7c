//! Class sets: names, the background id (left out of means) and the ignore id
//! (pixels that count nowhere), with the presets of the paper's datasets.

use serde::{Deserialize, Serialize};

use crate::error::{Error, Result};

/// UMD part-affordance classes (Myers et al., ICRA 2015), in label order.
pub const UMD: [&str; 8] = [
    "background",
    "grasp",
    "cut",
    "scoop",
    "contain",
    "pound",
    "support",
    "wrap-grasp",
];

/// CHOC-AFF / hand-occluded affordance classes, in label order.
pub const CHOC: [&str; 4] = ["background", "graspable", "contain", "arm"];

/// Cityscapes' 19 evaluation classes ("train ids", Cordts et al., CVPR
/// 2016), in train-id order; every other label is the ignore id 255.
pub const CITYSCAPES: [&str; 19] = [
    "road",
    "sidewalk",
    "building",
    "wall",
    "fence",
    "pole",
    "traffic light",
    "traffic sign",
    "vegetation",
    "terrain",
    "sky",
    "person",
    "rider",
    "car",
    "truck",
    "bus",
    "train",
    "motorcycle",
    "bicycle",
];

/// ADE20K SceneParsing's 150 classes (Zhou et al., CVPR 2017), in the
/// order of the reduced ids 0..=149 (annotation id − 1; annotation 0 is
/// "other" and is ignored).
#[rustfmt::skip]
pub const ADE20K: [&str; 150] = [
    "wall", "building", "sky", "floor", "tree", "ceiling", "road", "bed", "windowpane", "grass",
    "cabinet", "sidewalk", "person", "earth", "door", "table", "mountain", "plant", "curtain",
    "chair", "car", "water", "painting", "sofa", "shelf", "house", "sea", "mirror", "rug", "field",
    "armchair", "seat", "fence", "desk", "rock", "wardrobe", "lamp", "bathtub", "railing",
    "cushion", "base", "box", "column", "signboard", "chest of drawers", "counter", "sand", "sink",
    "skyscraper", "fireplace", "refrigerator", "grandstand", "path", "stairs", "runway", "case",
    "pool table", "pillow", "screen door", "stairway", "river", "bridge", "bookcase", "blind",
    "coffee table", "toilet", "flower", "book", "hill", "bench", "countertop", "stove", "palm",
    "kitchen island", "computer", "swivel chair", "boat", "bar", "arcade machine", "hovel", "bus",
    "towel", "light", "truck", "tower", "chandelier", "awning", "streetlight", "booth",
    "television receiver", "airplane", "dirt track", "apparel", "pole", "land", "bannister",
    "escalator", "ottoman", "bottle", "buffet", "poster", "stage", "van", "ship", "fountain",
    "conveyer belt", "canopy", "washer", "plaything", "swimming pool", "stool", "barrel",
    "basket", "waterfall", "tent", "bag", "minibike", "cradle", "oven", "ball", "food", "step",
    "tank", "trade name", "microwave", "pot", "animal", "bicycle", "lake", "dishwasher", "screen",
    "blanket", "sculpture", "hood", "sconce", "vase", "traffic light", "tray", "ashcan", "fan",
    "pier", "crt screen", "plate", "monitor", "bulletin board", "shower", "radiator", "glass",
    "clock", "flag",
];

pub use crate::metrics::MAX_CLASSES;

/// The largest class name file read (1 MiB: 1024 names of up to a
/// kilobyte each).
pub const MAX_CLASS_NAMES_BYTES: u64 = 1 << 20;

fn too_many_classes(n: usize) -> Error {
    Error::Config(format!(
        "{n} classes is more than affmetrics handles ({MAX_CLASSES}: the confusion matrix has classes² cells per image)"
    ))
}

/// A named preset: the class set of a dataset and its conventions.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Preset {
    /// [`UMD`]: 8 classes, background 0 (left out of the mean).
    Umd,
    /// [`CHOC`]: 4 classes, background 0.
    Choc,
    /// [`CITYSCAPES`]: 19 train ids, ignore 255, no background (every
    /// class counts in the mean, as cityscapesScripts and mmseg report).
    Cityscapes,
    /// [`ADE20K`]: 150 classes, reduce-zero-label (annotation 0 → ignore
    /// 255, other ids − 1, as mmseg's ADE20K pipeline), no background.
    Ade20k,
}

impl Preset {
    /// The class names of the preset, in label order.
    pub fn names(self) -> &'static [&'static str] {
        match self {
            Preset::Umd => &UMD,
            Preset::Choc => &CHOC,
            Preset::Cityscapes => &CITYSCAPES,
            Preset::Ade20k => &ADE20K,
        }
    }

    /// The background id (left out of means), if the dataset has one.
    pub fn background(self) -> Option<u16> {
        match self {
            Preset::Umd | Preset::Choc => Some(0),
            Preset::Cityscapes | Preset::Ade20k => None,
        }
    }

    /// The ignore id, if the dataset has one.
    pub fn ignore(self) -> Option<u16> {
        match self {
            Preset::Umd | Preset::Choc => None,
            Preset::Cityscapes | Preset::Ade20k => Some(255),
        }
    }

    /// Whether annotations are read with reduce-zero-label (see
    /// [`LabelTransform::reduce_zero_label`](crate::labels::LabelTransform::reduce_zero_label)).
    pub fn reduce_zero_label(self) -> bool {
        self == Preset::Ade20k
    }

    /// Parses `umd`, `choc`, `cityscapes` or `ade20k` (any case).
    pub fn parse(s: &str) -> Option<Self> {
        match s.to_ascii_lowercase().as_str() {
            "umd" => Some(Preset::Umd),
            "choc" | "choc-aff" | "chocaff" => Some(Preset::Choc),
            "cityscapes" => Some(Preset::Cityscapes),
            "ade20k" | "ade" => Some(Preset::Ade20k),
            _ => None,
        }
    }
}

/// The classes of an evaluation: ids `0..len()`, their names, which id is the
/// background and which (if any) is ignored.
///
/// Deserializing checks the same rules as the constructors (a saved state
/// cannot smuggle in 10^6 classes or a background id outside the range).
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
#[serde(try_from = "ClassSetFields")]
pub struct ClassSet {
    names: Vec<String>,
    background: Option<u16>,
    ignore: Option<u16>,
    /// The classes that enter the means, when chosen (`--mean-classes`);
    /// absent from the files of runs that did not choose.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    mean_classes: Option<Vec<u16>>,
}

/// The serialized fields of a [`ClassSet`], before they are checked.
#[derive(Deserialize)]
struct ClassSetFields {
    names: Vec<String>,
    background: Option<u16>,
    ignore: Option<u16>,
    #[serde(default)]
    mean_classes: Option<Vec<u16>>,
}

impl TryFrom<ClassSetFields> for ClassSet {
    type Error = Error;
    fn try_from(f: ClassSetFields) -> Result<Self> {
        let set = ClassSet::named(f.names)?
            .with_background(f.background)?
            .with_ignore(f.ignore)?;
        match f.mean_classes {
            Some(ids) => set.with_mean_classes(&ids),
            None => Ok(set),
        }
    }
}

impl ClassSet {
    /// `n` classes named `class0`, `class1`, …, background 0, no ignore id.
    pub fn numbered(n: usize) -> Result<Self> {
        // Checked before the names are built: `--classes 10000000000` must
        // be refused at once, not after allocating ten billion names.
        if n > MAX_CLASSES {
            return Err(too_many_classes(n));
        }
        Self::named((0..n).map(|i| format!("class{i}")).collect())
    }

    /// Classes with the given names (ids in order), background 0, no ignore id.
    ///
    /// ```
    /// let c = affmetrics::ClassSet::named(vec!["bg".into(), "cup".into()]).unwrap();
    /// assert_eq!(c.len(), 2);
    /// assert_eq!(c.name(1), "cup");
    /// assert_eq!(c.foreground().collect::<Vec<_>>(), vec![1]);
    /// ```
    pub fn named(names: Vec<String>) -> Result<Self> {
        if names.is_empty() {
            return Err(Error::Config("a class set needs at least one class".into()));
        }
        if names.len() > MAX_CLASSES {
            return Err(too_many_classes(names.len()));
        }
        for (i, n) in names.iter().enumerate() {
            if n.trim().is_empty() {
                return Err(Error::Config(format!("class {i} has an empty name")));
            }
            // Control characters break the table layout; bidirectional
            // controls (U+202A–U+202E, U+2066–U+2069) reorder what a
            // terminal or a spreadsheet shows.
            let hidden = |c: &char| {
                c.is_control() || matches!(c, '\u{202A}'..='\u{202E}' | '\u{2066}'..='\u{2069}')
            };
            if let Some(c) = n.chars().find(hidden) {
                return Err(Error::Config(format!(
                    "class {i} ({n:?}) holds the control character {c:?}: class names are one line of text"
                )));
            }
            if names[..i].contains(n) {
                return Err(Error::Config(format!("class name {n:?} appears twice")));
            }
        }
        Ok(Self {
            names,
            background: Some(0),
            ignore: None,
            mean_classes: None,
        })
    }

    /// Reads class names in id order from `path`: a JSON list of strings
    /// (`.json`) or one name per line (surrounding blanks trimmed; blank
    /// lines at the end ignored; a UTF-8 byte-order mark skipped). Only a
    /// regular file of at most [`MAX_CLASS_NAMES_BYTES`] is read; the names
    /// are checked as [`ClassSet::named`] checks them, with errors naming
    /// the file.
    pub fn read_names(path: &std::path::Path) -> Result<Vec<String>> {
        let text =
            crate::user_text::read_user_text(path, MAX_CLASS_NAMES_BYTES, "class name file")?;
        let bad = |reason: String| Error::format(path, reason);
        let is_json = path
            .extension()
            .is_some_and(|e| e.eq_ignore_ascii_case("json"));
        let names: Vec<String> = if is_json {
            let names: Vec<String> = serde_json::from_str(&text)
                .map_err(|e| bad(format!("expected a JSON list of class names: {e}")))?;
            names.into_iter().map(|n| n.trim().to_string()).collect()
        } else {
            let mut names: Vec<String> = text.lines().map(|l| l.trim().to_string()).collect();
            while names.last().is_some_and(String::is_empty) {
                names.pop();
            }
            if let Some(i) = names.iter().position(String::is_empty) {
                return Err(bad(format!(
                    "line {} is blank: one class name per line, in id order",
                    i + 1
                )));
            }
            names
        };
        if names.is_empty() {
            return Err(bad("no class names".into()));
        }
        Self::named(names.clone()).map_err(|e| bad(e.to_string()))?;
        Ok(names)
    }

    /// The preset's classes, background and ignore id.
    pub fn preset(p: Preset) -> Self {
        Self {
            names: p.names().iter().map(|s| s.to_string()).collect(),
            background: p.background(),
            ignore: p.ignore(),
            mean_classes: None,
        }
    }

    /// Sets the background id (`None`: every class counts in the means).
    pub fn with_background(mut self, background: Option<u16>) -> Result<Self> {
        if let Some(b) = background {
            if usize::from(b) >= self.len() {
                return Err(Error::Config(format!(
                    "background id {b} is not a class (ids are 0..={})",
                    self.len() - 1
                )));
            }
        }
        self.background = background;
        Ok(self)
    }

    /// Sets the ignore id: annotation pixels with this id count in no measure.
    /// It must not be a class id.
    pub fn with_ignore(mut self, ignore: Option<u16>) -> Result<Self> {
        if let Some(i) = ignore {
            if usize::from(i) < self.len() {
                // Suggest the usual 255 when it is free, else the first id
                // after the classes.
                let free = if self.len() <= 255 { 255 } else { self.len() };
                return Err(Error::Config(format!(
                    "ignore id {i} is also class {i} ({:?}); choose an id outside 0..={} (e.g. {free})",
                    self.names[usize::from(i)],
                    self.len() - 1
                )));
            }
        }
        self.ignore = ignore;
        Ok(self)
    }

    /// Number of classes.
    pub fn len(&self) -> usize {
        self.names.len()
    }

    /// Always false: a class set has at least one class.
    pub fn is_empty(&self) -> bool {
        self.names.is_empty()
    }

    /// Name of class `id`.
    pub fn name(&self, id: usize) -> &str {
        &self.names[id]
    }

    /// All names, in id order.
    pub fn names(&self) -> &[String] {
        &self.names
    }

    /// The background id, if any.
    pub fn background(&self) -> Option<u16> {
        self.background
    }

    /// The ignore id, if any.
    pub fn ignore(&self) -> Option<u16> {
        self.ignore
    }

    /// Ids of the classes that count in means: those chosen with
    /// [`with_mean_classes`](ClassSet::with_mean_classes), else all but the
    /// background.
    pub fn foreground(&self) -> impl Iterator<Item = usize> + '_ {
        (0..self.len()).filter(move |&c| self.in_mean(c))
    }

    /// Whether class `c` counts in the means.
    pub fn in_mean(&self, c: usize) -> bool {
        match &self.mean_classes {
            Some(ids) => ids.iter().any(|&i| usize::from(i) == c),
            None => Some(c) != self.background.map(usize::from),
        }
    }

    /// The classes chosen to enter the means, if chosen.
    pub fn mean_classes(&self) -> Option<&[u16]> {
        self.mean_classes.as_deref()
    }

    /// Chooses the classes that enter the means (in place of "all but the
    /// background"); each id must be a class, listed once.
    ///
    /// ```
    /// let c = affmetrics::ClassSet::numbered(4).unwrap().with_mean_classes(&[1, 3]).unwrap();
    /// assert_eq!(c.foreground().collect::<Vec<_>>(), vec![1, 3]);
    /// ```
    pub fn with_mean_classes(mut self, ids: &[u16]) -> Result<Self> {
        if ids.is_empty() {
            return Err(Error::Config("the mean needs at least one class".into()));
        }
        for (i, &id) in ids.iter().enumerate() {
            if usize::from(id) >= self.len() {
                return Err(Error::Config(format!(
                    "mean class {id} is not a class (ids are 0..={})",
                    self.len() - 1
                )));
            }
            if ids[..i].contains(&id) {
                return Err(Error::Config(format!("mean class {id} is listed twice")));
            }
        }
        let mut ids = ids.to_vec();
        ids.sort_unstable();
        self.mean_classes = Some(ids);
        Ok(self)
    }

    /// Chooses the classes that enter the means from items that name them:
    /// `id:N`, `name:TEXT`, or a bare id or name (surrounding blanks
    /// trimmed), as `--mean-classes` and the Python `mean_classes=` take
    /// them; then as [`with_mean_classes`](ClassSet::with_mean_classes).
    ///
    /// ```
    /// let c = affmetrics::ClassSet::named(vec!["bg".into(), "cup".into(), "1".into()]).unwrap();
    /// let c2 = c.clone().with_mean_class_items(&["cup", "name:1"]).unwrap();
    /// assert_eq!(c2.foreground().collect::<Vec<_>>(), vec![1, 2]);
    /// // "1" is class id 1 and also the name of class 2.
    /// assert!(c.with_mean_class_items(&["1"]).is_err());
    /// ```
    pub fn with_mean_class_items<S: AsRef<str>>(self, items: &[S]) -> Result<Self> {
        let ids = items
            .iter()
            .map(|item| self.mean_class_id(item.as_ref().trim()))
            .collect::<Result<Vec<u16>>>()?;
        self.with_mean_classes(&ids)
    }

    /// The class id an item of a mean-class list names: `id:N`,
    /// `name:TEXT`, or a bare id or name. A bare item that is both an id and
    /// the name of another class (`1` when class 2 is named "1") is
    /// ambiguous and refused.
    fn mean_class_id(&self, item: &str) -> Result<u16> {
        let by_id = |s: &str| {
            s.parse::<u16>()
                .ok()
                .filter(|&i| usize::from(i) < self.len())
        };
        let by_name = |s: &str| {
            self.names
                .iter()
                .position(|n| n == s)
                .and_then(|i| u16::try_from(i).ok())
        };
        let (id, name) = match (item.strip_prefix("id:"), item.strip_prefix("name:")) {
            (Some(s), _) => (by_id(s.trim()), None),
            (_, Some(s)) => (None, by_name(s.trim())),
            _ => (by_id(item), by_name(item)),
        };
        match (id, name) {
            (Some(i), Some(n)) if i != n => Err(Error::Config(format!(
                "{item:?} is both class id {i} (named {:?}) and the name of class {n}: write id:{i} or name:{item}",
                self.name(usize::from(i))
            ))),
            (Some(i), _) | (None, Some(i)) => Ok(i),
            (None, None) => Err(Error::Config(format!(
                "{item:?} is neither a class id (0..={}) nor a class name",
                self.len() - 1
            ))),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn control_characters_in_names_are_refused_and_files_are_read_in_the_library() {
        for bad in [
            "a\nb",
            "a\tb",
            "a\rb",
            "\u{1b}[31m",
            "a\u{7f}",
            "a\u{202e}b",
            "\u{2066}x",
        ] {
            let e = ClassSet::named(vec!["bg".into(), bad.into()]).unwrap_err();
            assert!(e.to_string().contains("control character"), "{bad:?}: {e}");
        }
        let d = tempfile::tempdir().unwrap();
        let p = d.path().join("n.txt");
        std::fs::write(&p, "\u{feff}bg\r\ncup\n\n").unwrap();
        assert_eq!(ClassSet::read_names(&p).unwrap(), ["bg", "cup"]);
        std::fs::write(&p, "bg\nc\u{7}up\n").unwrap();
        let e = ClassSet::read_names(&p).unwrap_err().to_string();
        assert!(
            e.contains("n.txt") && e.contains("control character"),
            "{e}"
        );
        let e = ClassSet::read_names(std::path::Path::new("/dev/zero"))
            .unwrap_err()
            .to_string();
        assert!(e.contains("not a regular file"), "{e}");
    }

    #[test]
    fn presets_and_validation() {
        assert_eq!(ClassSet::preset(Preset::Umd).len(), 8);
        assert_eq!(ClassSet::preset(Preset::Choc).name(3), "arm");
        assert!(ClassSet::named(vec![]).is_err());
        assert!(ClassSet::named(vec!["a".into(), "a".into()]).is_err());
        let c = ClassSet::numbered(4).unwrap();
        assert!(c.clone().with_background(Some(4)).is_err());
        assert!(c.clone().with_ignore(Some(3)).is_err());
        let c = c.with_background(None).unwrap();
        assert_eq!(c.foreground().count(), 4);
    }

    #[test]
    fn dataset_presets_are_valid_class_sets_with_their_conventions() {
        for p in [
            Preset::Umd,
            Preset::Choc,
            Preset::Cityscapes,
            Preset::Ade20k,
        ] {
            let names: Vec<String> = p.names().iter().map(|s| s.to_string()).collect();
            // Unique, non-empty names; the ignore id outside the classes.
            let set = ClassSet::named(names)
                .and_then(|s| s.with_background(p.background()))
                .and_then(|s| s.with_ignore(p.ignore()))
                .unwrap();
            assert_eq!(set, ClassSet::preset(p));
        }
        assert_eq!(CITYSCAPES.len(), 19);
        assert_eq!(ADE20K.len(), 150);
        let c = ClassSet::preset(Preset::Cityscapes);
        assert_eq!((c.background(), c.ignore()), (None, Some(255)));
        assert_eq!(c.foreground().count(), 19);
        assert!(Preset::Ade20k.reduce_zero_label() && !Preset::Cityscapes.reduce_zero_label());
        assert_eq!(Preset::parse("ADE20K"), Some(Preset::Ade20k));
    }
}
