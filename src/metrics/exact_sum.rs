//! Exact summation of non-negative floating-point numbers.
//!
//! The sum is kept as a wide fixed-point integer (unit `2^-1074`, the
//! smallest positive `f64`), so adding is exact, the result does not depend on
//! the order of the additions or on how partial sums were merged, and the
//! final value is the exact sum rounded once to the nearest `f64`. This is
//! what makes per-image F-beta means byte-identical for any thread count and
//! for sharded runs merged afterwards.

use serde::{Deserialize, Serialize};

use super::errors::MeasureError;

/// Limbs of 64 bits: 2,098 bits span every finite `f64`, plus headroom for
/// 2^64 additions.
const LIMBS: usize = 34;

/// An exact, order-independent sum of finite non-negative `f64` values.
///
/// ```
/// use affmetrics::metrics::ExactSum;
/// let mut a = ExactSum::default();
/// for v in [1e16, 1.0, -0.0, 1.0] { a.add(v).unwrap(); }
/// // Naive left-to-right f64 addition gives 1e16 here; the exact sum is 1e16 + 2.
/// assert_eq!(a.value(), 1e16 + 2.0);
/// let mut b = ExactSum::default();
/// b.add(0.5).unwrap();
/// assert!(b.add(f64::NAN).is_err() && b.add(-1.0).is_err());
/// a.merge(&b);
/// assert_eq!(a.value(), 1e16 + 2.0); // 1e16 + 2.5 rounds to even
/// ```
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct ExactSum {
    limbs: Vec<u64>,
}

impl Default for ExactSum {
    fn default() -> Self {
        Self {
            limbs: vec![0; LIMBS],
        }
    }
}

/// `Ok` for the values an [`ExactSum`] holds: finite and not negative.
pub(crate) fn check_value(v: f64) -> Result<(), MeasureError> {
    if v.is_finite() && v.is_sign_positive() || v == 0.0 {
        Ok(())
    } else {
        Err(MeasureError::invalid(format!(
            "an exact sum takes finite values of at least 0, not {v}"
        )))
    }
}

impl ExactSum {
    /// A placeholder that holds no storage (and so allocates nothing); it
    /// must be [`ExactSum::reset`] before use.
    pub(crate) const fn unallocated() -> Self {
        Self { limbs: Vec::new() }
    }

    /// Back to zero, keeping (or making) the storage.
    pub(crate) fn reset(&mut self) {
        self.limbs.clear();
        self.limbs.resize(LIMBS, 0);
    }

    /// Adds `v` exactly; a negative, NaN or infinite `v` is an error (and
    /// adds nothing).
    pub fn add(&mut self, v: f64) -> Result<(), MeasureError> {
        check_value(v)?;
        self.add_value(v);
        Ok(())
    }

    /// [`ExactSum::add`] of a value known to be finite and not negative
    /// (the weighted errors of F-beta, by construction).
    pub(crate) fn add_value(&mut self, v: f64) {
        let bits = v.to_bits();
        let exp = ((bits >> 52) & 0x7ff) as usize;
        let frac = bits & ((1u64 << 52) - 1);
        let (mant, pos) = if exp == 0 {
            (frac, 0)
        } else {
            (frac | (1u64 << 52), exp - 1)
        };
        if mant == 0 {
            return;
        }
        let (idx, shift) = (pos / 64, pos % 64);
        let wide = u128::from(mant) << shift;
        self.add_at(idx, wide as u64);
        self.add_at(idx + 1, (wide >> 64) as u64);
    }

    fn add_at(&mut self, mut idx: usize, value: u64) {
        let (sum, mut carry) = self.limbs[idx].overflowing_add(value);
        self.limbs[idx] = sum;
        while carry {
            idx += 1;
            let (s, c) = self.limbs[idx].overflowing_add(1);
            self.limbs[idx] = s;
            carry = c;
        }
    }

    /// Adds everything another sum holds.
    pub fn merge(&mut self, other: &ExactSum) {
        let mut carry = false;
        for (a, &b) in self.limbs.iter_mut().zip(&other.limbs) {
            let (s1, c1) = a.overflowing_add(b);
            let (s2, c2) = s1.overflowing_add(u64::from(carry));
            *a = s2;
            carry = c1 || c2;
        }
    }

    /// Like [`ExactSum::merge`], but `None` (and `self` unchanged) if the
    /// sum would leave the representable range: only a sum read from a
    /// corrupt file can get there.
    pub fn checked_merge(&mut self, other: &ExactSum) -> Option<()> {
        if !self.is_well_formed() || !other.is_well_formed() {
            return None;
        }
        let mut out = self.clone();
        out.merge(other);
        if !out.is_well_formed() {
            return None;
        }
        *self = out;
        Some(())
    }

    /// Whether the sum has its fixed width and an empty top limb (the
    /// headroom no real sum reaches); a deserialized one might not.
    pub fn is_well_formed(&self) -> bool {
        self.limbs.len() == LIMBS && self.limbs[LIMBS - 1] == 0
    }

    /// The exact sum, rounded to the nearest `f64` (ties to even).
    pub fn value(&self) -> f64 {
        let Some(top) = self.limbs.iter().rposition(|&l| l != 0) else {
            return 0.0;
        };
        if top == 0 {
            return scale2(self.limbs[0] as f64, -1074);
        }
        let hi = (u128::from(self.limbs[top]) << 64) | u128::from(self.limbs[top - 1]);
        // A sticky bit below the 65+ significant bits of `hi` makes the single
        // u128 -> f64 rounding see whether anything lies below.
        let sticky = self.limbs[..top - 1].iter().any(|&l| l != 0);
        let hi = hi | u128::from(sticky);
        scale2(hi as f64, 64 * (top as i32 - 1) - 1074)
    }
}

/// `x · 2^k`, exact unless the result leaves the normal range.
fn scale2(mut x: f64, mut k: i32) -> f64 {
    while k > 0 {
        let step = k.min(1000);
        x *= f64::from_bits(((1023 + step) as u64) << 52);
        k -= step;
    }
    while k < 0 {
        let step = (-k).min(1000);
        x /= f64::from_bits(((1023 + step) as u64) << 52);
        k += step;
    }
    x
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    #[test]
    fn small_and_subnormal_values() {
        let mut s = ExactSum::default();
        s.add(f64::from_bits(1)).unwrap();
        s.add(f64::from_bits(1)).unwrap();
        assert_eq!(s.value(), f64::from_bits(2));
        let mut s = ExactSum::default();
        s.add(0.1).unwrap();
        s.add(0.2).unwrap();
        // Two-operand IEEE addition is correctly rounded, so it must agree.
        assert_eq!(s.value(), 0.1 + 0.2);
    }

    proptest! {
        #[test]
        fn order_and_grouping_do_not_matter(values in prop::collection::vec(0.0f64..1.0, 0..200), split in 0usize..200) {
            let mut whole = ExactSum::default();
            for &v in &values { whole.add(v).unwrap(); }
            let mut rev = ExactSum::default();
            for &v in values.iter().rev() { rev.add(v).unwrap(); }
            let k = split.min(values.len());
            let (mut a, mut b) = (ExactSum::default(), ExactSum::default());
            for &v in &values[..k] { a.add(v).unwrap(); }
            for &v in &values[k..] { b.add(v).unwrap(); }
            a.merge(&b);
            prop_assert_eq!(whole.value(), rev.value());
            prop_assert_eq!(whole.value(), a.value());
            // Close to the naive sum.
            let naive: f64 = values.iter().sum();
            prop_assert!((whole.value() - naive).abs() <= 1e-12 * (1.0 + naive));
        }
    }
}
