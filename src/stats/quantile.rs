//! Sample quantiles by linear interpolation between order statistics
//! (Hyndman and Fan 1996, definition 7; NumPy's and R's default), and the
//! percentile interval built from them.

use serde::{Serialize, Serializer};

use crate::metrics::MeasureError;

/// A confidence interval `[lo, hi]` (fractions, like the values it brackets).
/// Serialises as the two-element array `[lo, hi]`.
///
/// ```
/// let i = affmetrics::stats::Interval { lo: 0.25, hi: 0.5 };
/// assert!(i.contains(0.3) && !i.contains(0.0));
/// assert_eq!(serde_json::to_string(&i).unwrap(), "[0.25,0.5]");
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Interval {
    /// Lower end.
    pub lo: f64,
    /// Upper end.
    pub hi: f64,
}

impl Interval {
    /// Whether `lo ≤ x ≤ hi`.
    pub fn contains(&self, x: f64) -> bool {
        self.lo <= x && x <= self.hi
    }
}

impl Serialize for Interval {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        [self.lo, self.hi].serialize(s)
    }
}

/// The `q`-quantile of `sorted` (ascending, no NaN), definition 7 of Hyndman
/// and Fan: with `h = (m − 1)·q` over the `m` values indexed from 0,
/// `Q(q) = x[⌊h⌋] + (h − ⌊h⌋)·(x[⌊h⌋ + 1] − x[⌊h⌋])` (an `h` within 10⁻⁹
/// of an integer is taken as that integer, so that levels like `(1 − 0.9)/2`
/// hit their order statistic). `None` for an empty slice.
///
/// ```
/// use affmetrics::stats::quantile_sorted;
/// let x = [1.0, 2.0, 3.0, 4.0, 5.0];
/// assert_eq!(quantile_sorted(&x, 0.5), Ok(Some(3.0)));
/// assert_eq!(quantile_sorted(&x, 0.1), Ok(Some(1.4))); // h = 0.4
/// assert_eq!(quantile_sorted(&x, 1.0), Ok(Some(5.0)));
/// assert_eq!(quantile_sorted(&[], 0.5), Ok(None));
/// assert!(quantile_sorted(&x, 1.5).is_err());
/// ```
///
/// A level `q` outside `[0, 1]` (NaN included) is an error.
pub fn quantile_sorted(sorted: &[f64], q: f64) -> Result<Option<f64>, MeasureError> {
    if !(0.0..=1.0).contains(&q) {
        return Err(MeasureError::Invalid(format!(
            "quantile level {q}: it must lie in [0, 1]"
        )));
    }
    Ok(quantile_of(sorted, q))
}

/// [`quantile_sorted`] of a level in `[0, 1]`.
pub(crate) fn quantile_of(sorted: &[f64], q: f64) -> Option<f64> {
    let m = sorted.len();
    if m == 0 {
        return None;
    }
    let mut h = (m - 1) as f64 * q;
    // Levels such as 1 − 0.9 are not exact in binary; a position within
    // rounding of an order statistic is that order statistic.
    if (h - h.round()).abs() < 1e-9 {
        h = h.round();
    }
    let i = (h.floor() as usize).min(m - 1);
    let frac = h - i as f64;
    if i + 1 >= m || frac == 0.0 {
        return Some(sorted[i]);
    }
    // NumPy's `_lerp`, operation for operation, so that box statistics
    // equal NumPy's bit for bit: `a + (b−a)·t` below t = ½, `b − (b−a)·(1−t)`
    // from there.
    let (a, b) = (sorted[i], sorted[i + 1]);
    let d = b - a;
    Some(if frac >= 0.5 {
        b - d * (1.0 - frac)
    } else {
        a + d * frac
    })
}

/// The percentile interval at confidence `level` of the replicate values:
/// `[Q(α/2), Q(1 − α/2)]` with `α = 1 − level` and `Q` as in
/// [`quantile_sorted`]. Sorts `values` in place; `None` if it is empty.
///
/// ```
/// use affmetrics::{stats::Interval, stats::percentile_interval};
/// let mut v: Vec<f64> = (0..=100).rev().map(f64::from).collect();
/// let i = percentile_interval(&mut v, 0.9).unwrap().unwrap();
/// assert_eq!(i, Interval { lo: 5.0, hi: 95.0 });
/// assert!(percentile_interval(&mut v, 1.5).is_err());
/// ```
///
/// A `level` outside `(0, 1)` (NaN included) is an error.
pub fn percentile_interval(
    values: &mut [f64],
    level: f64,
) -> Result<Option<Interval>, MeasureError> {
    if !(level > 0.0 && level < 1.0) {
        return Err(MeasureError::Invalid(format!(
            "confidence level {level}: it must lie strictly between 0 and 1"
        )));
    }
    Ok(interval_of(values, level))
}

/// [`percentile_interval`] of a level in `(0, 1)`.
pub(crate) fn interval_of(values: &mut [f64], level: f64) -> Option<Interval> {
    values.sort_unstable_by(f64::total_cmp);
    let alpha = 1.0 - level;
    Some(Interval {
        lo: quantile_of(values, alpha / 2.0)?,
        hi: quantile_of(values, 1.0 - alpha / 2.0)?,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn matches_numpy_linear_quantiles() {
        // np.quantile([3, 1, 4, 1, 5, 9, 2, 6], [0.025, 0.3, 0.975]) with
        // the default method='linear'.
        let mut x = [3.0, 1.0, 4.0, 1.0, 5.0, 9.0, 2.0, 6.0];
        x.sort_unstable_by(f64::total_cmp);
        assert_eq!(quantile_of(&x, 0.025), Some(1.0));
        assert!((quantile_of(&x, 0.3).unwrap() - 2.1).abs() < 1e-12);
        assert!((quantile_of(&x, 0.975).unwrap() - 8.475).abs() < 1e-12);
        assert_eq!(quantile_of(&[7.0], 0.3), Some(7.0));
    }
}
