//! Corrections for multiple comparisons: p-values adjusted over a family of
//! tests so that the chance of any false "significant" in the whole family
//! (the family-wise error rate) stays at most α.
//!
//! With `m` defined p-values sorted ascending, `p(1) ≤ … ≤ p(m)`:
//! - **Bonferroni**: `p̃(i) = min(1, m·p(i))`.
//! - **Holm** (step-down; S. Holm, *A simple sequentially rejective multiple
//!   test procedure*, Scand. J. Statist. 6, 1979):
//!   `p̃(i) = min(1, max_{j ≤ i} (m − j + 1)·p(j))`. It controls the same
//!   error rate as Bonferroni and never rejects less.
//!
//! A test is significant at level α after correction when `p̃ < α`. Undefined
//! p-values (`None`) are not tests: they are left out of `m` and stay
//! undefined. These are the values of statsmodels'
//! `multipletests(p, method="holm" | "bonferroni")` (held against it by
//! `fixtures/stats/expected/multipletests.json`).

use serde::{Deserialize, Serialize};

/// How p-values are adjusted over a family of tests.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Correction {
    /// Holm's step-down procedure (the default).
    #[default]
    Holm,
    /// Bonferroni: each p-value times the number of tests.
    Bonferroni,
    /// No correction: each test at level α on its own.
    None,
}

impl Correction {
    /// The name used in documents and on the command line.
    pub fn name(self) -> &'static str {
        match self {
            Correction::Holm => "holm",
            Correction::Bonferroni => "bonferroni",
            Correction::None => "none",
        }
    }

    /// How a footer or legend says it, e.g. `Holm's correction`.
    pub fn describe(self) -> &'static str {
        match self {
            Correction::Holm => "Holm's correction",
            Correction::Bonferroni => "Bonferroni's correction",
            Correction::None => "no correction",
        }
    }
}

/// Adjusts the defined p-values of one family by `correction`, in place of
/// their positions (the input order is kept; `None` stays `None`).
///
/// ```
/// use affmetrics::{stats::Correction, stats::adjust_p_values};
/// let p = [Some(0.01), Some(0.04), None, Some(0.03)];
/// // m = 3: sorted 0.01, 0.03, 0.04 -> 3·0.01, max(0.03, 2·0.03), max(0.06, 1·0.04)
/// let holm = adjust_p_values(&p, Correction::Holm);
/// assert_eq!(holm, vec![Some(0.03), Some(0.06), None, Some(0.06)]);
/// let bonf = adjust_p_values(&p, Correction::Bonferroni);
/// assert_eq!(bonf, vec![Some(0.03), Some(0.12), None, Some(0.09)]);
/// assert_eq!(adjust_p_values(&p, Correction::None), p.to_vec());
/// ```
pub fn adjust_p_values(p: &[Option<f64>], correction: Correction) -> Vec<Option<f64>> {
    let defined: Vec<(usize, f64)> = p
        .iter()
        .enumerate()
        .filter_map(|(i, v)| v.map(|v| (i, v)))
        .collect();
    let m = defined.len() as f64;
    let mut out = p.to_vec();
    match correction {
        Correction::None => {}
        Correction::Bonferroni => {
            for (i, v) in defined {
                out[i] = Some((m * v).min(1.0));
            }
        }
        Correction::Holm => {
            let mut order = defined;
            // Ascending p; ties by position, so the result is one whatever
            // the sort (tied p-values get the same adjusted value anyway).
            order.sort_by(|a, b| a.1.total_cmp(&b.1).then(a.0.cmp(&b.0)));
            let mut running = 0.0_f64;
            for (rank, (i, v)) in order.into_iter().enumerate() {
                let step = (m - rank as f64) * v;
                running = running.max(step);
                out[i] = Some(running.min(1.0));
            }
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    /// Holm by its definition: reject H(i) step by step while
    /// p(i) < α/(m − i + 1); the adjusted value is the smallest α at which
    /// H(i) would be rejected — checked through the rejection sets.
    fn holm_rejects(p: &[f64], alpha: f64) -> Vec<bool> {
        let m = p.len();
        let mut idx: Vec<usize> = (0..m).collect();
        idx.sort_by(|&a, &b| p[a].total_cmp(&p[b]).then(a.cmp(&b)));
        let mut rejected = vec![false; m];
        for (k, &i) in idx.iter().enumerate() {
            if p[i] <= alpha / (m - k) as f64 {
                rejected[i] = true;
            } else {
                break;
            }
        }
        rejected
    }

    proptest! {
        #[test]
        fn holm_adjusted_values_reproduce_the_step_down_rejections(
            p in proptest::collection::vec(0.0f64..=1.0, 1..12),
            alpha in 0.001f64..0.5,
        ) {
            let adj = adjust_p_values(&p.iter().map(|&v| Some(v)).collect::<Vec<_>>(), Correction::Holm);
            let rejected = holm_rejects(&p, alpha);
            for (i, a) in adj.iter().enumerate() {
                let a = a.unwrap();
                // Away from the boundary the adjusted p decides exactly as
                // the sequential procedure does.
                if (a - alpha).abs() > 1e-9 {
                    prop_assert_eq!(a <= alpha, rejected[i], "p {:?} adj {:?}", p, adj);
                }
                prop_assert!(a >= p[i] && a <= 1.0);
            }
        }

        #[test]
        fn holm_never_exceeds_bonferroni_and_keeps_the_order(
            p in proptest::collection::vec(proptest::option::of(0.0f64..=1.0), 0..12),
        ) {
            let h = adjust_p_values(&p, Correction::Holm);
            let b = adjust_p_values(&p, Correction::Bonferroni);
            for i in 0..p.len() {
                prop_assert_eq!(h[i].is_some(), p[i].is_some());
                if let (Some(hi), Some(bi)) = (h[i], b[i]) {
                    prop_assert!(hi <= bi);
                    for j in 0..p.len() {
                        if let (Some(pi), Some(pj), Some(hj)) = (p[i], p[j], h[j]) {
                            if pi <= pj {
                                prop_assert!(hi <= hj);
                            }
                        }
                    }
                }
            }
        }
    }
}
