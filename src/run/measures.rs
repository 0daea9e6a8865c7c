//! The names of `--metrics` (and Python's `metrics=`): one vocabulary, read
//! in one place, so that every front door means the same by each name.

use super::OptionError;
use crate::summary::MetricSet;

/// What a list of measure names asks a run for.
///
/// | name | aliases | asks for |
/// |---|---|---|
/// | `jaccard` | `j`, `iou`, `miou` | J, P, R, Dice and the confusion counts |
/// | `fwb` | `fbeta`, `fbw`, `wfb`, `wfm` | weighted F-beta |
/// | `all` | | `jaccard` and `fwb` (not the boundary measures) |
/// | `boundary` | | Boundary IoU, boundary F, HD95, ASSD |
/// | `boundary-iou` | `biou` | Boundary IoU alone (unless `boundary` is named too) |
/// | `none` | | nothing: read and validate the masks only |
///
/// Names are matched after trimming and in any letter case; an empty list
/// asks for nothing, as `none` does.
///
/// ```
/// use affmetrics::run::MeasureList;
///
/// let m = MeasureList::parse(["all", "biou"])?;
/// assert!(m.metrics.jaccard && m.metrics.fwb);
/// assert!(m.boundary && m.boundary_iou_only);
/// assert!(MeasureList::parse(["boundry"]).is_err());
/// # Ok::<(), affmetrics::run::OptionError>(())
/// ```
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct MeasureList {
    /// The region measures.
    pub metrics: MetricSet,
    /// Any boundary measure is asked for ([`BoundaryRequest::asked`](super::BoundaryRequest::asked)).
    pub boundary: bool,
    /// Of the boundary measures, Boundary IoU alone
    /// ([`RunRequest::boundary_iou_only`](super::RunRequest::boundary_iou_only)).
    pub boundary_iou_only: bool,
}

/// One name of the vocabulary: its canonical spelling and its aliases.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct MeasureName {
    /// How `--help` spells it.
    pub name: &'static str,
    /// The other spellings accepted.
    pub aliases: &'static [&'static str],
}

#[derive(Clone, Copy, PartialEq, Eq)]
enum Asks {
    Jaccard,
    Fwb,
    All,
    Boundary,
    BoundaryIou,
    Nothing,
}

const VOCABULARY: [(MeasureName, Asks); 6] = [
    (
        MeasureName {
            name: "jaccard",
            aliases: &["j", "iou", "miou"],
        },
        Asks::Jaccard,
    ),
    (
        MeasureName {
            name: "fwb",
            aliases: &["fbeta", "fbw", "wfb", "wfm"],
        },
        Asks::Fwb,
    ),
    (
        MeasureName {
            name: "all",
            aliases: &[],
        },
        Asks::All,
    ),
    (
        MeasureName {
            name: "boundary",
            aliases: &[],
        },
        Asks::Boundary,
    ),
    (
        MeasureName {
            name: "boundary-iou",
            aliases: &["biou"],
        },
        Asks::BoundaryIou,
    ),
    (
        MeasureName {
            name: "none",
            aliases: &[],
        },
        Asks::Nothing,
    ),
];

impl MeasureList {
    /// Every name, in the order `--help` lists them.
    pub fn vocabulary() -> impl Iterator<Item = MeasureName> {
        VOCABULARY.iter().map(|(n, _)| *n)
    }

    /// Reads a list of names (see the table above), or refuses the first
    /// name that is not one, naming it and the choices.
    pub fn parse<I, S>(names: I) -> Result<Self, OptionError>
    where
        I: IntoIterator<Item = S>,
        S: AsRef<str>,
    {
        let mut asked = Vec::new();
        for name in names {
            let word = name.as_ref().trim().to_ascii_lowercase();
            let found = VOCABULARY
                .iter()
                .find(|(n, _)| n.name == word || n.aliases.contains(&word.as_str()));
            match found {
                Some((_, asks)) => asked.push(*asks),
                None => {
                    let choices: Vec<String> = Self::vocabulary()
                        .map(|n| format!("'{}'", n.name))
                        .collect();
                    return Err(OptionError::Refused(
                        "metrics",
                        format!(
                            "unknown measure '{}': say {} (or several)",
                            name.as_ref(),
                            choices.join(", ")
                        ),
                    ));
                }
            }
        }
        let has = |a: Asks| asked.contains(&a);
        Ok(Self {
            metrics: MetricSet {
                jaccard: has(Asks::Jaccard) || has(Asks::All),
                fwb: has(Asks::Fwb) || has(Asks::All),
            },
            boundary: has(Asks::Boundary) || has(Asks::BoundaryIou),
            boundary_iou_only: has(Asks::BoundaryIou) && !has(Asks::Boundary),
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::run::Spelling;

    fn of(names: &[&str]) -> MeasureList {
        MeasureList::parse(names).unwrap()
    }

    #[test]
    fn all_is_the_region_measures_without_the_boundary_ones() {
        let m = of(&["all"]);
        assert_eq!(m.metrics, MetricSet::default());
        assert!(!m.boundary && !m.boundary_iou_only);
    }

    #[test]
    fn boundary_iou_narrows_the_boundary_measures_unless_boundary_is_named() {
        let only = of(&["biou"]);
        assert!(only.boundary && only.boundary_iou_only);
        assert!(!only.metrics.jaccard && !only.metrics.fwb);
        for names in [["boundary", "boundary-iou"], ["boundary-iou", "boundary"]] {
            let both = of(&names);
            assert!(both.boundary && !both.boundary_iou_only);
        }
    }

    #[test]
    fn aliases_case_and_spaces_mean_their_name() {
        assert_eq!(of(&[" IoU "]), of(&["jaccard"]));
        assert_eq!(of(&["wfm"]), of(&["fwb"]));
        assert_eq!(of(&["j", "fbeta"]), of(&["all"]));
        assert_eq!(of(&["none"]), of(&[]));
        assert!(!of(&["none"]).metrics.jaccard && !of(&["none"]).boundary);
    }

    #[test]
    fn an_unknown_name_is_refused_by_name_with_the_choices() {
        let e = MeasureList::parse(["all", "boundry"]).unwrap_err();
        let m = e.message(Spelling::Keywords);
        assert!(m.contains("unknown measure 'boundry'"), "{m}");
        assert!(m.contains("'boundary-iou'") && m.contains("metrics"), "{m}");
    }
}
