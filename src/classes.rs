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

/// The most classes a [`ClassSet`] may hold.
pub const MAX_CLASSES: usize = 1024;

fn too_many_classes(n: usize) -> Error {
    Error::Config(format!(
        "{n} classes is more than affmetrics handles ({MAX_CLASSES}: the confusion matrix has classes² cells per image)"
    ))
}

/// A named preset class set.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Preset {
    /// [`UMD`]: 8 classes.
    Umd,
    /// [`CHOC`]: 4 classes.
    Choc,
}

impl Preset {
    /// The class names of the preset, in label order.
    pub fn names(self) -> &'static [&'static str] {
        match self {
            Preset::Umd => &UMD,
            Preset::Choc => &CHOC,
        }
    }

    /// Parses `umd` or `choc` (any case).
    pub fn parse(s: &str) -> Option<Self> {
        match s.to_ascii_lowercase().as_str() {
            "umd" => Some(Preset::Umd),
            "choc" | "choc-aff" | "chocaff" => Some(Preset::Choc),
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
}

/// The serialized fields of a [`ClassSet`], before they are checked.
#[derive(Deserialize)]
struct ClassSetFields {
    names: Vec<String>,
    background: Option<u16>,
    ignore: Option<u16>,
}

impl TryFrom<ClassSetFields> for ClassSet {
    type Error = Error;
    fn try_from(f: ClassSetFields) -> Result<Self> {
        ClassSet::named(f.names)?
            .with_background(f.background)?
            .with_ignore(f.ignore)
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
            if names[..i].contains(n) {
                return Err(Error::Config(format!("class name {n:?} appears twice")));
            }
        }
        Ok(Self {
            names,
            background: Some(0),
            ignore: None,
        })
    }

    /// The preset's classes.
    pub fn preset(p: Preset) -> Self {
        Self {
            names: p.names().iter().map(|s| s.to_string()).collect(),
            background: Some(0),
            ignore: None,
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

    /// Ids of the classes that count in means (all but the background).
    pub fn foreground(&self) -> impl Iterator<Item = usize> + '_ {
        (0..self.len()).filter(move |&c| Some(c) != self.background.map(usize::from))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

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
}
