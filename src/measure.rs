//! The measures, named once: [`Metric`] lists them and [`PerMetric`] holds
//! one value of any type per measure. Summaries, confidence intervals,
//! occupancy bins, bootstrap estimates and paired differences all use
//! `PerMetric`, so adding a measure is one variant here plus its formula.

use serde::de::{self, MapAccess, Visitor};
use serde::ser::SerializeMap;
use serde::{Deserialize, Deserializer, Serialize, Serializer};

/// A dataset-level measure of a class (or its mean over the classes).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Metric {
    /// Precision `P`.
    Precision,
    /// Recall `R`.
    Recall,
    /// Jaccard index `J`.
    Jaccard,
    /// Dice.
    Dice,
    /// Weighted F-beta.
    Fwb,
}

impl Metric {
    /// Every measure, in the order of [`PerMetric`]'s fields and of the
    /// columns of the per-image tables.
    pub const ALL: [Metric; 5] = [
        Metric::Jaccard,
        Metric::Precision,
        Metric::Recall,
        Metric::Dice,
        Metric::Fwb,
    ];

    /// The position of this measure in [`Metric::ALL`].
    pub fn index(self) -> usize {
        match self {
            Metric::Jaccard => 0,
            Metric::Precision => 1,
            Metric::Recall => 2,
            Metric::Dice => 3,
            Metric::Fwb => 4,
        }
    }

    /// Parses a measure name as users type it (case-insensitive):
    /// `jaccard` (`j`, `iou`, `miou`), `precision` (`p`), `recall` (`r`),
    /// `dice` (`f1`), `fwb` (`fbeta`, `wfb`, `fbw`, `wfm`).
    ///
    /// ```
    /// use affmetrics::Metric;
    /// assert_eq!(Metric::parse("mIoU"), Some(Metric::Jaccard));
    /// assert_eq!(Metric::parse("wfm"), Some(Metric::Fwb));
    /// assert_eq!(Metric::parse("accuracy"), None);
    /// ```
    pub fn parse(s: &str) -> Option<Self> {
        Some(match s.trim().to_ascii_lowercase().as_str() {
            "precision" | "p" => Metric::Precision,
            "recall" | "r" => Metric::Recall,
            "jaccard" | "j" | "iou" | "miou" => Metric::Jaccard,
            "dice" | "f1" => Metric::Dice,
            "fwb" | "fbeta" | "wfb" | "fbw" | "wfm" => Metric::Fwb,
            _ => return None,
        })
    }

    /// The short column label: `P`, `R`, `J`, `Dice`, `Fwb`.
    pub fn short(self) -> &'static str {
        match self {
            Metric::Precision => "P",
            Metric::Recall => "R",
            Metric::Jaccard => "J",
            Metric::Dice => "Dice",
            Metric::Fwb => "Fwb",
        }
    }

    /// The full name used in keys and CSV columns.
    pub fn name(self) -> &'static str {
        match self {
            Metric::Precision => "precision",
            Metric::Recall => "recall",
            Metric::Jaccard => "jaccard",
            Metric::Dice => "dice",
            Metric::Fwb => "fwb",
        }
    }

    /// Whether the measure comes from the confusion counts (J, P, R, Dice)
    /// rather than from weighted F-beta.
    pub fn from_counts(self) -> bool {
        self != Metric::Fwb
    }
}

/// One value of type `T` per measure. Serialises as a map from measure name
/// to value (`{"jaccard": …, "precision": …, …}`).
///
/// ```
/// use affmetrics::{Metric, summary::PerMetric};
/// let mut p = PerMetric::from_fn(|m| m.short());
/// assert_eq!(*p.get(Metric::Recall), "R");
/// *p.get_mut(Metric::Recall) = "recall";
/// assert_eq!(p.map(|s| s.len()).fwb, 3);
/// ```
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize)]
pub struct PerMetric<T> {
    /// Jaccard index.
    pub jaccard: T,
    /// Precision.
    pub precision: T,
    /// Recall.
    pub recall: T,
    /// Dice.
    pub dice: T,
    /// Weighted F-beta.
    pub fwb: T,
}

impl<T> PerMetric<T> {
    /// Builds the value of each measure with `f`, in [`Metric::ALL`] order.
    pub fn from_fn(mut f: impl FnMut(Metric) -> T) -> Self {
        Self {
            jaccard: f(Metric::Jaccard),
            precision: f(Metric::Precision),
            recall: f(Metric::Recall),
            dice: f(Metric::Dice),
            fwb: f(Metric::Fwb),
        }
    }

    /// The value of measure `m`.
    pub fn get(&self, m: Metric) -> &T {
        match m {
            Metric::Jaccard => &self.jaccard,
            Metric::Precision => &self.precision,
            Metric::Recall => &self.recall,
            Metric::Dice => &self.dice,
            Metric::Fwb => &self.fwb,
        }
    }

    /// The value of measure `m`, mutably.
    pub fn get_mut(&mut self, m: Metric) -> &mut T {
        match m {
            Metric::Jaccard => &mut self.jaccard,
            Metric::Precision => &mut self.precision,
            Metric::Recall => &mut self.recall,
            Metric::Dice => &mut self.dice,
            Metric::Fwb => &mut self.fwb,
        }
    }

    /// Every measure with its value, mutably, in [`Metric::ALL`] order.
    pub fn iter_mut(&mut self) -> impl Iterator<Item = (Metric, &mut T)> {
        [
            (Metric::Jaccard, &mut self.jaccard),
            (Metric::Precision, &mut self.precision),
            (Metric::Recall, &mut self.recall),
            (Metric::Dice, &mut self.dice),
            (Metric::Fwb, &mut self.fwb),
        ]
        .into_iter()
    }

    /// Applies `f` to every value, in [`Metric::ALL`] order.
    pub fn map<U>(&self, mut f: impl FnMut(&T) -> U) -> PerMetric<U> {
        PerMetric::from_fn(|m| f(self.get(m)))
    }
}

/// Bootstrap confidence intervals `[lo, hi]` of the measures of a class or of
/// the mean (see [`crate::stats::bootstrap`]); `None` where not computed or
/// undefined. In JSON each defined interval is a field `<measure>_ci` of the
/// class or mean entry (`"jaccard_ci": [0.41, 0.47]`); undefined ones are
/// left out.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct Intervals(pub PerMetric<Option<[f64; 2]>>);

impl Intervals {
    /// The interval of measure `m`.
    pub fn get(&self, m: Metric) -> Option<[f64; 2]> {
        *self.0.get(m)
    }

    /// Sets the interval of measure `m`.
    pub fn set(&mut self, m: Metric, v: Option<[f64; 2]>) {
        *self.0.get_mut(m) = v;
    }
}

/// The JSON key of the interval of `m`.
fn ci_key(m: Metric) -> &'static str {
    match m {
        Metric::Jaccard => "jaccard_ci",
        Metric::Precision => "precision_ci",
        Metric::Recall => "recall_ci",
        Metric::Dice => "dice_ci",
        Metric::Fwb => "fwb_ci",
    }
}

impl Serialize for Intervals {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        let defined = Metric::ALL.iter().filter(|m| self.get(**m).is_some());
        let mut map = s.serialize_map(Some(defined.clone().count()))?;
        for &m in defined {
            map.serialize_entry(ci_key(m), &self.get(m))?;
        }
        map.end()
    }
}

impl<'de> Deserialize<'de> for Intervals {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct V;
        impl<'de> Visitor<'de> for V {
            type Value = Intervals;
            fn expecting(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
                f.write_str("a map of `<measure>_ci` intervals")
            }
            fn visit_map<A: MapAccess<'de>>(self, mut map: A) -> Result<Intervals, A::Error> {
                let mut out = Intervals::default();
                while let Some(key) = map.next_key::<String>()? {
                    match Metric::ALL.into_iter().find(|m| ci_key(*m) == key) {
                        Some(m) => out.set(m, map.next_value()?),
                        // Other fields of the enclosing (flattened) entry.
                        None => {
                            map.next_value::<de::IgnoredAny>()?;
                        }
                    }
                }
                Ok(out)
            }
        }
        d.deserialize_map(V)
    }
}

/// The resampling unit a result was computed with, as outputs report it.
///
/// ```
/// let u = affmetrics::stats::ResamplingUnit::image();
/// assert_eq!(serde_json::to_string(&u).unwrap(), r#"{"resampling_unit":"image","groups":null}"#);
/// ```
#[derive(Debug, Clone, PartialEq, Eq, Serialize)]
pub struct ResamplingUnit {
    /// `image`, or `group (SPEC)` with the `--group-by` spec (`group (dir:1)`).
    #[serde(rename = "resampling_unit")]
    pub unit: String,
    /// Number of groups; `None` for the image unit.
    pub groups: Option<usize>,
}

impl ResamplingUnit {
    /// The image unit.
    pub fn image() -> Self {
        Self {
            unit: "image".into(),
            groups: None,
        }
    }

    /// Whether whole groups were resampled.
    pub fn is_grouped(&self) -> bool {
        self.groups.is_some()
    }

    /// Whether images were resampled, each on its own.
    pub fn is_image(&self) -> bool {
        !self.is_grouped()
    }

    /// A phrase for table legends: `images` or `12 groups (dir:1) of images`.
    pub fn describe(&self) -> String {
        match self.groups {
            None => "images".into(),
            Some(g) => format!(
                "{g} groups ({}) of images",
                self.unit
                    .strip_prefix("group (")
                    .and_then(|s| s.strip_suffix(')'))
                    .unwrap_or(&self.unit)
            ),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn index_is_the_position_in_all() {
        for (i, m) in Metric::ALL.into_iter().enumerate() {
            assert_eq!(m.index(), i);
            assert_eq!(Metric::parse(m.name()), Some(m));
        }
    }

    #[test]
    fn intervals_round_trip_with_ci_keys() {
        let mut iv = Intervals::default();
        iv.set(Metric::Recall, Some([0.25, 0.5]));
        let json = serde_json::to_string(&iv).unwrap();
        assert_eq!(json, r#"{"recall_ci":[0.25,0.5]}"#);
        let back: Intervals = serde_json::from_str(&json).unwrap();
        assert_eq!(back, iv);
    }
}
