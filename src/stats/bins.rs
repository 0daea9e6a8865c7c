//! Dataset-level scores per bin of object occupancy: how accuracy changes
//! with object size on one test set, without rescaling it.

use serde::Serialize;

use crate::classes::ClassSet;
use crate::error::{Error, Result};
use crate::per_image::ImageScores;
use crate::summary::{MetricSet, Summary};

use super::dense;

/// Increasing bin edges `e_0 < e_1 < … < e_m` (percent of image pixels),
/// defining `m` bins. Bin `k` holds the values `e_k ≤ x < e_{k+1}`; the last
/// bin also holds its upper edge, `e_{m−1} ≤ x ≤ e_m`. So the bins partition
/// `[e_0, e_m]`, and a value outside it (or NaN) is in no bin.
///
/// ```
/// use affmetrics::stats::BinEdges;
/// let e = BinEdges::parse("0,1,2,5,10,20,100").unwrap();
/// assert_eq!(e.len(), 6);
/// assert_eq!(e.bin_of(0.0), Some(0));
/// assert_eq!(e.bin_of(1.0), Some(1)); // lower edges are inclusive
/// assert_eq!(e.bin_of(19.99), Some(4));
/// assert_eq!(e.bin_of(100.0), Some(5)); // the last bin includes its upper edge
/// assert_eq!(e.bin_of(100.5), None);
/// assert_eq!(e.label(0), "[0, 1)");
/// assert_eq!(e.label(5), "[20, 100]");
/// ```
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct BinEdges {
    edges: Vec<f64>,
}

impl BinEdges {
    /// At least two finite, strictly increasing edges.
    pub fn new(edges: Vec<f64>) -> Result<Self> {
        if edges.len() < 2 {
            return Err(Error::Config(format!(
                "bin edges need at least two values (one bin), got {}",
                edges.len()
            )));
        }
        if let Some(e) = edges.iter().find(|e| !e.is_finite()) {
            return Err(Error::Config(format!(
                "bin edge {e} is not a finite number"
            )));
        }
        if let Some(w) = edges.windows(2).find(|w| w[0] >= w[1]) {
            return Err(Error::Config(format!(
                "bin edges must increase strictly: {} is followed by {}",
                w[0], w[1]
            )));
        }
        Ok(Self { edges })
    }

    /// Parses comma-separated edges, e.g. `0,1,2,5,10,20,100`.
    pub fn parse(s: &str) -> Result<Self> {
        let edges = s
            .split(',')
            .map(|t| {
                t.trim().parse::<f64>().map_err(|_| {
                    Error::Config(format!(
                        "bin edge {:?} is not a number (in {s:?})",
                        t.trim()
                    ))
                })
            })
            .collect::<Result<Vec<f64>>>()?;
        Self::new(edges)
    }

    /// The edges.
    pub fn edges(&self) -> &[f64] {
        &self.edges
    }

    /// Number of bins (one fewer than the edges).
    pub fn len(&self) -> usize {
        self.edges.len() - 1
    }

    /// Always false: there is at least one bin.
    pub fn is_empty(&self) -> bool {
        false
    }

    /// The bin holding `x`, or `None` if `x` lies outside `[e_0, e_m]` or is NaN.
    pub fn bin_of(&self, x: f64) -> Option<usize> {
        let e = &self.edges;
        let last = e.len() - 1;
        if !(x >= e[0] && x <= e[last]) {
            return None;
        }
        // Number of edges ≤ x, minus one; the top edge folds into the last bin.
        let k = e.partition_point(|&v| v <= x) - 1;
        Some(k.min(last - 1))
    }

    /// The bin as an interval: `[lo, hi)`, or `[lo, hi]` for the last.
    pub fn label(&self, k: usize) -> String {
        let close = if k + 1 == self.len() { ']' } else { ')' };
        format!("[{}, {}{close}", self.edges[k], self.edges[k + 1])
    }
}

/// The images of one bin and their dataset-level scores.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct BinSummary {
    /// Lower edge (inclusive).
    pub lo: f64,
    /// Upper edge (exclusive, except for the last bin).
    pub hi: f64,
    /// Whether `hi` belongs to the bin (the last bin only).
    pub upper_inclusive: bool,
    /// Number of images in the bin.
    pub images: usize,
    /// Their positions in the input slice, ascending (e.g. to bootstrap a bin).
    pub members: Vec<usize>,
    /// The bin's dataset-level values (`Accumulator::finish` of its images;
    /// every value undefined for an empty bin).
    pub summary: Summary,
}

/// The result of [`occupancy_bins`].
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct OccupancyBins {
    /// The edges used.
    pub edges: Vec<f64>,
    /// One entry per bin, in edge order.
    pub bins: Vec<BinSummary>,
    /// `(key, occupancy)` of the images in no bin, in input order.
    pub outside: Vec<(String, f64)>,
}

/// Assigns each image to the bin of its occupancy ([`BinEdges::bin_of`]) and
/// computes each bin's dataset-level values from its images alone: `J_c`,
/// `P_c`, `R_c`, Dice from the counts summed over the bin, `F^w_β(c)` = mean
/// over the bin's images whose annotation holds `c`, means over the
/// non-background classes. `occupancies[i]` is image `i`'s annotation
/// occupancy in percent (docs/metrics.md §3, e.g. from
/// [`occupancy::occupancy`](crate::occupancy::occupancy) of the annotation);
/// values are compared with the edges as given, with no tolerance. Every
/// image lands in exactly one bin or in `outside`.
///
/// ```
/// use affmetrics::ClassSet;
/// use affmetrics::ClassCounts;
/// use affmetrics::per_image::ImageScores;
/// use affmetrics::{stats::BinEdges, stats::occupancy_bins};
/// use affmetrics::MetricSet;
///
/// let im = |k: &str, tp| ImageScores {
///     key: k.into(),
///     counts: Some(vec![ClassCounts::default(), ClassCounts { tp, fp: 1, fn_: 1, tn: 0 }]),
///     fwb: None,
///     boundary: None,
/// };
/// let images = [im("a", 1), im("b", 2), im("c", 8), im("d", 0)];
/// let occ = [0.5, 3.0, 12.0, 250.0];
/// let edges = BinEdges::parse("0,1,5,100").unwrap();
/// let metrics = MetricSet { jaccard: true, fwb: false };
/// let r = occupancy_bins(&images, &occ, &edges, &ClassSet::numbered(2).unwrap(), metrics).unwrap();
/// assert_eq!(r.bins.iter().map(|b| b.images).collect::<Vec<_>>(), [1, 1, 1]);
/// assert_eq!(r.bins[2].summary.classes[1].value(affmetrics::Metric::Jaccard), Some(0.8)); // 8 / (8 + 1 + 1)
/// assert_eq!(r.outside, [("d".to_string(), 250.0)]);
/// ```
pub fn occupancy_bins(
    images: &[ImageScores],
    occupancies: &[f64],
    edges: &BinEdges,
    classes: &ClassSet,
    metrics: MetricSet,
) -> Result<OccupancyBins> {
    if images.len() != occupancies.len() {
        return Err(Error::Config(format!(
            "{} images but {} occupancy values",
            images.len(),
            occupancies.len()
        )));
    }
    let all: Vec<&ImageScores> = images.iter().collect();
    dense::validate(&all, classes, metrics, false, "the run")?;
    let mut members: Vec<Vec<usize>> = vec![Vec::new(); edges.len()];
    let mut outside = Vec::new();
    for (i, (im, &x)) in images.iter().zip(occupancies).enumerate() {
        match edges.bin_of(x) {
            Some(k) => members[k].push(i),
            None => outside.push((im.key.clone(), x)),
        }
    }
    let bins = members
        .into_iter()
        .enumerate()
        .map(|(k, idx)| {
            let ims: Vec<&ImageScores> = idx.iter().map(|&i| &images[i]).collect();
            Ok(BinSummary {
                lo: edges.edges()[k],
                hi: edges.edges()[k + 1],
                upper_inclusive: k + 1 == edges.len(),
                images: idx.len(),
                summary: dense::accumulate(&ims, classes.len(), metrics, false)?.finish(classes),
                members: idx,
            })
        })
        .collect::<Result<Vec<_>>>()?;
    Ok(OccupancyBins {
        edges: edges.edges().to_vec(),
        bins,
        outside,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn edges_are_checked_and_bins_partition_the_range() {
        assert!(BinEdges::parse("0").is_err());
        assert!(BinEdges::parse("0,2,1").is_err());
        assert!(BinEdges::parse("0,1,1").is_err());
        assert!(BinEdges::parse("0,x").is_err());
        assert!(BinEdges::parse("0,inf").is_err());
        let e = BinEdges::parse(" 0, 0.5 ,2").unwrap();
        assert_eq!(e.edges(), [0.0, 0.5, 2.0]);
        for (x, k) in [
            (-0.1, None),
            (0.0, Some(0)),
            (0.4999, Some(0)),
            (0.5, Some(1)),
        ] {
            assert_eq!(e.bin_of(x), k, "{x}");
        }
        assert_eq!(e.bin_of(2.0), Some(1));
        assert_eq!(e.bin_of(f64::NAN), None);
        assert_eq!(e.bin_of(f64::INFINITY), None);
    }
}
