//! What a [`Session`](super::Session) keeps of each pair, and how its
//! boundary measures are written in the state bytes.

use serde::{Deserialize, Serialize};

use crate::metrics::{BoundaryMeasures, ClassCounts, FbetaResult};
use crate::per_image::ImageScores;

/// The measures of one pair that a [`Session`](super::Session) keeps
/// (counts, F-beta and boundary values, never masks).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SessionRecord {
    /// The pair's key.
    pub key: String,
    /// The key was made up (`000000`, …): numbered again when merged.
    #[serde(rename = "auto")]
    pub automatic: bool,
    /// Width and height in pixels.
    pub size: (usize, usize),
    /// Per-class confusion counts, when the Jaccard family is computed.
    pub counts: Option<Vec<ClassCounts>>,
    /// Per-class weighted F-beta, when computed: `None` for the classes
    /// absent from the pair's annotation.
    pub fwb: Option<Vec<Option<FbetaResult>>>,
    /// The boundary measures, when computed (absent from the state bytes
    /// of a session without them, so that those keep their bytes).
    #[serde(default, skip_serializing_if = "Option::is_none", with = "saved")]
    pub boundary: Option<BoundaryMeasures>,
}

impl SessionRecord {
    /// The values the dataset-level numbers (and the bootstrap) are made of.
    pub(super) fn scores(&self) -> ImageScores {
        ImageScores {
            key: self.key.clone(),
            counts: self.counts.clone(),
            fwb: fbeta_values(&self.fwb),
            boundary: self.boundary.clone(),
        }
    }
}

/// The F-beta values alone (what the accumulator sums).
pub(super) fn fbeta_values(fwb: &Option<Vec<Option<FbetaResult>>>) -> Option<Vec<Option<f64>>> {
    fwb.as_ref()
        .map(|v| v.iter().map(|r| r.map(|r| r.fbeta)).collect())
}

/// A record's boundary measures in the state bytes: the Boundary IoU
/// counts `I`, `U` as integers and each class's HD95, ASSD and boundary F
/// as JSON numbers (which read back to the same `f64`), `null` where
/// undefined. The dataset sums are the accumulator's own serialisation
/// (the `boundary` of the saved state, as `score --save-state` writes it).
mod saved {
    use serde::{Deserialize, Deserializer, Serialize, Serializer};

    use crate::metrics::{BoundaryCounts, BoundaryMeasures, SurfaceDistances};

    #[derive(Serialize, Deserialize)]
    struct Distances {
        hd95: f64,
        assd: f64,
    }

    #[derive(Serialize, Deserialize)]
    struct Boundary {
        counts: Vec<BoundaryCounts>,
        distances: Vec<Option<Distances>>,
        bf: Vec<Option<f64>>,
    }

    pub fn serialize<S: Serializer>(m: &Option<BoundaryMeasures>, s: S) -> Result<S::Ok, S::Error> {
        m.as_ref()
            .map(|m| Boundary {
                counts: m.counts.clone(),
                distances: m
                    .distances
                    .iter()
                    .map(|d| {
                        d.map(|d| Distances {
                            hd95: d.hd95,
                            assd: d.assd,
                        })
                    })
                    .collect(),
                bf: m.bf.clone(),
            })
            .serialize(s)
    }

    pub fn deserialize<'de, D: Deserializer<'de>>(
        d: D,
    ) -> Result<Option<BoundaryMeasures>, D::Error> {
        let saved = Option::<Boundary>::deserialize(d)?;
        Ok(saved.map(|b| BoundaryMeasures {
            counts: b.counts,
            distances: b
                .distances
                .into_iter()
                .map(|d| {
                    d.map(|d| SurfaceDistances {
                        hd95: d.hd95,
                        assd: d.assd,
                    })
                })
                .collect(),
            bf: b.bf,
        }))
    }
}
