//! Weighted F-beta (Margolin, Zelnik-Manor, Tal, CVPR 2014), per image and
//! class, exactly as METRICS.md §2 defines it.

use serde::{Deserialize, Serialize};

/// The weighted F-beta measure of one class in one image, with the weighted
/// counts it is made of.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct FbetaResult {
    /// Weighted true positives `TPw = ΣY − Σ_{Y=1} Ew`.
    pub tpw: f64,
    /// Weighted false positives `FPw = Σ_{Y=0} Ew`.
    pub fpw: f64,
    /// Weighted false negatives `FNw = Σ_{Y=1} Ew`.
    pub fnw: f64,
    /// Weighted recall `R^w = 1 − mean_{Y=1}(Ew)`.
    pub recall: f64,
    /// Weighted precision `P^w = TPw / (eps + TPw + FPw)`.
    pub precision: f64,
    /// `F^w_β = (1+β²)·R^w·P^w / (eps + R^w + β²·P^w)`.
    pub fbeta: f64,
}
