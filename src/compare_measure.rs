//! The measures a comparison table (and a per-class plot) can show: the
//! region measures and the boundary measures, with which way is better and
//! how each is printed.

use serde::{Deserialize, Deserializer, Serialize, Serializer};

use crate::summary::{ClassSummary, MeanSummary, Metric};

/// A measure of a comparison table's columns.
///
/// In JSON, its name: `jaccard`, `precision`, `recall`, `dice`, `fwb` (as
/// [`Metric`]), `boundary_iou`, `bf`, `hd95`, `assd`.
///
/// ```
/// use affmetrics::compare::Measure;
/// use affmetrics::Metric;
/// assert_eq!(Measure::parse("biou"), Some(Measure::BoundaryIou));
/// assert_eq!(Measure::parse("IoU"), Some(Measure::Region(Metric::Jaccard)));
/// assert!(Measure::Hd95.lower_is_better() && !Measure::Hd95.is_fraction());
/// assert_eq!(serde_json::to_string(&Measure::Region(Metric::Fwb)).unwrap(), "\"fwb\"");
/// ```
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Measure {
    /// J, P, R, Dice or F-beta.
    Region(Metric),
    /// Boundary IoU (docs/metrics.md §7).
    BoundaryIou,
    /// The mean boundary F (§9).
    Bf,
    /// The mean HD95 (§8), a distance: lower is better.
    Hd95,
    /// The mean ASSD (§8), a distance: lower is better.
    Assd,
}

impl From<Metric> for Measure {
    fn from(m: Metric) -> Self {
        Measure::Region(m)
    }
}

impl Measure {
    /// The boundary measures, in column order.
    pub const BOUNDARY: [Measure; 4] = [
        Measure::BoundaryIou,
        Measure::Bf,
        Measure::Hd95,
        Measure::Assd,
    ];

    /// Parses a name as users type it: every [`Metric::parse`] name, and
    /// `boundary_iou` (`boundary-iou`, `biou`), `bf` (`boundary-f`),
    /// `hd95`, `assd` (case-insensitive).
    pub fn parse(s: &str) -> Option<Self> {
        if let Some(m) = Metric::parse(s) {
            return Some(Measure::Region(m));
        }
        Some(match s.trim().to_ascii_lowercase().as_str() {
            "boundary_iou" | "boundary-iou" | "biou" => Measure::BoundaryIou,
            "bf" | "boundary-f" => Measure::Bf,
            "hd95" => Measure::Hd95,
            "assd" => Measure::Assd,
            _ => return None,
        })
    }

    /// The name in JSON and CSV outputs.
    pub fn name(self) -> &'static str {
        match self {
            Measure::Region(m) => m.name(),
            Measure::BoundaryIou => "boundary_iou",
            Measure::Bf => "bf",
            Measure::Hd95 => "hd95",
            Measure::Assd => "assd",
        }
    }

    /// The short column label: `J`, …, `BIoU`, `BF`, `HD95`, `ASSD`.
    pub fn short(self) -> &'static str {
        match self {
            Measure::Region(m) => m.short(),
            Measure::BoundaryIou => "BIoU",
            Measure::Bf => "BF",
            Measure::Hd95 => "HD95",
            Measure::Assd => "ASSD",
        }
    }

    /// Whether it is a fraction in `[0, 1]` (shown in percent); HD95 and
    /// ASSD are distances (pixels or `--spacing` units, two decimals).
    pub fn is_fraction(self) -> bool {
        !matches!(self, Measure::Hd95 | Measure::Assd)
    }

    /// Whether smaller values are better (the distances).
    pub fn lower_is_better(self) -> bool {
        !self.is_fraction()
    }

    /// Whether it is one of the boundary measures (`--metrics …,boundary`).
    pub fn is_boundary(self) -> bool {
        !matches!(self, Measure::Region(_))
    }

    /// The value of a class; `None` where undefined or not computed.
    pub fn of_class(self, c: &ClassSummary) -> Option<f64> {
        let b = c.boundary;
        match self {
            Measure::Region(m) => c.value(m),
            Measure::BoundaryIou => b.and_then(|b| b.boundary_iou),
            Measure::Bf => b.and_then(|b| b.bf),
            Measure::Hd95 => b.and_then(|b| b.hd95),
            Measure::Assd => b.and_then(|b| b.assd),
        }
    }

    /// The bootstrap interval of a class's value, when attached.
    pub fn interval_of_class(self, c: &ClassSummary) -> Option<[f64; 2]> {
        let iv = c.boundary.map(|b| b.intervals).unwrap_or_default();
        match self {
            Measure::Region(m) => c.interval(m),
            Measure::BoundaryIou => iv.boundary_iou_ci,
            Measure::Bf => iv.bf_ci,
            Measure::Hd95 => iv.hd95_ci,
            Measure::Assd => iv.assd_ci,
        }
    }

    /// The mean over the classes; `None` where undefined or not computed.
    pub fn of_mean(self, m: &MeanSummary) -> Option<f64> {
        let b = m.boundary;
        match self {
            Measure::Region(k) => m.value(k),
            Measure::BoundaryIou => b.and_then(|b| b.boundary_iou),
            Measure::Bf => b.and_then(|b| b.bf),
            Measure::Hd95 => b.and_then(|b| b.hd95),
            Measure::Assd => b.and_then(|b| b.assd),
        }
    }

    /// The bootstrap interval of the mean, when attached.
    pub fn interval_of_mean(self, m: &MeanSummary) -> Option<[f64; 2]> {
        let iv = m.boundary.map(|b| b.intervals).unwrap_or_default();
        match self {
            Measure::Region(k) => m.interval(k),
            Measure::BoundaryIou => iv.boundary_iou_ci,
            Measure::Bf => iv.bf_ci,
            Measure::Hd95 => iv.hd95_ci,
            Measure::Assd => iv.assd_ci,
        }
    }
}

impl Serialize for Measure {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        s.serialize_str(self.name())
    }
}

impl<'de> Deserialize<'de> for Measure {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        let name = String::deserialize(d)?;
        Metric::ALL
            .into_iter()
            .map(Measure::Region)
            .chain(Measure::BOUNDARY)
            .find(|m| m.name() == name)
            .ok_or_else(|| serde::de::Error::custom(format!("unknown measure {name:?}")))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_round_trip() {
        for m in Metric::ALL
            .into_iter()
            .map(Measure::Region)
            .chain(Measure::BOUNDARY)
        {
            let json = serde_json::to_string(&m).unwrap();
            assert_eq!(serde_json::from_str::<Measure>(&json).unwrap(), m);
            assert_eq!(Measure::parse(m.name()), Some(m));
        }
        assert!(serde_json::from_str::<Measure>("\"accuracy\"").is_err());
    }
}
