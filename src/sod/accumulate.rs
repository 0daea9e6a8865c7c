//! The mergeable, exact accumulator of the salient-object measures and the
//! summary it gives.

use serde::{Deserialize, Serialize};

use super::curves::THRESHOLDS;
use super::{SodOptions, SodScores};
use crate::metrics::{ExactSum, MeasureError};

/// Sums of every measure over images: per-image values are added exactly
/// ([`ExactSum`]), curves per threshold, so the means do not depend on the
/// order of the images, on the thread count, or on how shards were merged.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SodAccumulator {
    images: u64,
    /// Images whose annotation has a pixel (the weighted F-measure is defined).
    wfm_defined: u64,
    mae: ExactSum,
    smeasure: ExactSum,
    wfmeasure: ExactSum,
    fm_adaptive: ExactSum,
    em_adaptive: ExactSum,
    precision: Vec<ExactSum>,
    recall: Vec<ExactSum>,
    fmeasure: Vec<ExactSum>,
    emeasure: Vec<ExactSum>,
}

impl Default for SodAccumulator {
    fn default() -> Self {
        let curve = || vec![ExactSum::default(); THRESHOLDS];
        Self {
            images: 0,
            wfm_defined: 0,
            mae: ExactSum::default(),
            smeasure: ExactSum::default(),
            wfmeasure: ExactSum::default(),
            fm_adaptive: ExactSum::default(),
            em_adaptive: ExactSum::default(),
            precision: curve(),
            recall: curve(),
            fmeasure: curve(),
            emeasure: curve(),
        }
    }
}

/// A measure summarised three ways: at the adaptive threshold, and the mean
/// and the maximum over the 256 thresholds of the mean curve.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct ThresholdSummary {
    /// Mean over images of the value at each image's adaptive threshold.
    pub adaptive: f64,
    /// Mean over thresholds of the mean curve.
    pub mean: f64,
    /// Maximum over thresholds of the mean curve.
    pub max: f64,
}

/// The mean curves over images, indexed by threshold `0..=255`.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct SodCurves {
    /// Mean precision.
    pub precision: Vec<f64>,
    /// Mean recall.
    pub recall: Vec<f64>,
    /// Mean F-measure.
    pub fmeasure: Vec<f64>,
    /// Mean E-measure.
    pub emeasure: Vec<f64>,
}

/// The dataset's salient-object measures: means over images.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SodSummary {
    /// Images evaluated.
    pub images: u64,
    /// Mean absolute error.
    pub mae: f64,
    /// S-measure.
    pub smeasure: f64,
    /// Weighted F-measure: the mean over every image with an empty
    /// annotation counted as 0 (PySODMetrics), or over the images with an
    /// annotated pixel only ([`SodOptions::wfm_skip_empty`]); `None` when
    /// no image is left.
    pub wfmeasure: Option<f64>,
    /// F-measure (β² = 0.3 by default).
    pub fmeasure: ThresholdSummary,
    /// E-measure.
    pub emeasure: ThresholdSummary,
    /// The mean curves.
    pub curves: SodCurves,
}

impl SodAccumulator {
    /// An empty accumulator.
    pub fn new() -> Self {
        Self::default()
    }

    /// Images added so far.
    pub fn images(&self) -> u64 {
        self.images
    }

    /// Adds one image's scores (`beta2` weighs the F-measure curve).
    ///
    /// # Errors
    /// A value that is negative, NaN or infinite (scores built by hand; the
    /// measures never give one): nothing is added then.
    pub fn add(&mut self, scores: &SodScores, opts: &SodOptions) -> Result<(), MeasureError> {
        let c = scores.counts.curves(opts.fm_beta2);
        let values = [
            scores.mae,
            scores.smeasure,
            scores.fm_adaptive,
            scores.em_adaptive,
        ]
        .into_iter()
        .chain(scores.wfmeasure)
        .chain(
            c.precision
                .iter()
                .chain(&c.recall)
                .chain(&c.fmeasure)
                .chain(&c.emeasure)
                .copied(),
        );
        for v in values {
            if !(v.is_finite() && v >= 0.0) {
                return Err(MeasureError::Invalid(format!(
                    "a soft-map score of {v} cannot be averaged (scores are finite and not negative)"
                )));
            }
        }
        self.images += 1;
        self.mae.add_value(scores.mae);
        self.smeasure.add_value(scores.smeasure);
        if let Some(w) = scores.wfmeasure {
            self.wfm_defined += 1;
            self.wfmeasure.add_value(w);
        }
        self.fm_adaptive.add_value(scores.fm_adaptive);
        self.em_adaptive.add_value(scores.em_adaptive);
        for t in 0..THRESHOLDS {
            self.precision[t].add_value(c.precision[t]);
            self.recall[t].add_value(c.recall[t]);
            self.fmeasure[t].add_value(c.fmeasure[t]);
            self.emeasure[t].add_value(c.emeasure[t]);
        }
        Ok(())
    }

    /// Adds everything `other` holds.
    pub fn merge(&mut self, other: &SodAccumulator) {
        self.images += other.images;
        self.wfm_defined += other.wfm_defined;
        for (a, b) in self.sums_mut().into_iter().zip(other.sums()) {
            a.merge(b);
        }
    }

    /// Like [`SodAccumulator::merge`], but `None` (and `self` unchanged)
    /// when either is not well formed or a sum would overflow: only a
    /// corrupt saved state gets there.
    pub fn checked_merge(&mut self, other: &SodAccumulator) -> Option<()> {
        if !self.is_well_formed() || !other.is_well_formed() {
            return None;
        }
        let mut out = self.clone();
        out.images = out.images.checked_add(other.images)?;
        out.wfm_defined = out.wfm_defined.checked_add(other.wfm_defined)?;
        for (a, b) in out.sums_mut().into_iter().zip(other.sums()) {
            a.checked_merge(b)?;
        }
        *self = out;
        Some(())
    }

    /// Whether every sum has its fixed shape (a deserialized accumulator
    /// might not), so that [`SodAccumulator::merge`] is safe.
    pub fn is_well_formed(&self) -> bool {
        let curves = [
            &self.precision,
            &self.recall,
            &self.fmeasure,
            &self.emeasure,
        ];
        curves.iter().all(|c| c.len() == THRESHOLDS)
            && self.sums().iter().all(|s| s.is_well_formed())
            && self.wfm_defined <= self.images
    }

    fn sums(&self) -> Vec<&ExactSum> {
        let mut v = vec![
            &self.mae,
            &self.smeasure,
            &self.wfmeasure,
            &self.fm_adaptive,
            &self.em_adaptive,
        ];
        for c in [
            &self.precision,
            &self.recall,
            &self.fmeasure,
            &self.emeasure,
        ] {
            v.extend(c.iter());
        }
        v
    }

    fn sums_mut(&mut self) -> Vec<&mut ExactSum> {
        let mut v = vec![
            &mut self.mae,
            &mut self.smeasure,
            &mut self.wfmeasure,
            &mut self.fm_adaptive,
            &mut self.em_adaptive,
        ];
        for c in [
            &mut self.precision,
            &mut self.recall,
            &mut self.fmeasure,
            &mut self.emeasure,
        ] {
            v.extend(c.iter_mut());
        }
        v
    }

    /// The means; `None` before the first image.
    pub fn finish(&self, opts: &SodOptions) -> Option<SodSummary> {
        if self.images == 0 {
            return None;
        }
        let n = self.images as f64;
        let mean = |s: &ExactSum| s.value() / n;
        let curve = |c: &[ExactSum]| c.iter().map(mean).collect::<Vec<f64>>();
        let curves = SodCurves {
            precision: curve(&self.precision),
            recall: curve(&self.recall),
            fmeasure: curve(&self.fmeasure),
            emeasure: curve(&self.emeasure),
        };
        let wfm_images = if opts.wfm_skip_empty {
            self.wfm_defined
        } else {
            self.images
        };
        Some(SodSummary {
            images: self.images,
            mae: mean(&self.mae),
            smeasure: mean(&self.smeasure),
            wfmeasure: (wfm_images > 0).then(|| self.wfmeasure.value() / wfm_images as f64),
            fmeasure: summarise(mean(&self.fm_adaptive), &curves.fmeasure),
            emeasure: summarise(mean(&self.em_adaptive), &curves.emeasure),
            curves,
        })
    }
}

/// The adaptive value with the mean and the maximum of `curve`.
fn summarise(adaptive: f64, curve: &[f64]) -> ThresholdSummary {
    let mut sum = ExactSum::default();
    // Curve points are fractions in [0, 1] by construction.
    curve.iter().for_each(|&v| sum.add_value(v));
    ThresholdSummary {
        adaptive,
        mean: sum.value() / curve.len() as f64,
        max: curve.iter().copied().fold(f64::NEG_INFINITY, f64::max),
    }
}
