//! The exact nearest annotation pixel of one window pixel from the first
//! pass of the distance transform alone ([`DistanceTransform::fill_columns`]:
//! every pixel's nearest annotation row in its own column): the columns are
//! visited outwards from the pixel until the column offset alone exceeds the
//! best distance. A pixel `d` away from the annotation costs `2⌊d⌋ + 1`
//! reads, against the `O(d²)` pixels of a square search and the row
//! envelopes of the whole transform.
//!
//! The answer is the transform's, tie rule included (smallest column, then
//! smallest row): in each column the first pass keeps the nearest row, the
//! upper one of two equidistant, and the key `(Δ², column, row)` picks among
//! the columns. A property test holds it to [`DistanceTransform`].

#[cfg(doc)]
use crate::metrics::edt::DistanceTransform;

/// "No annotation pixel in this column" in the first pass.
const NONE: u32 = u32::MAX;

/// The nearest annotation pixel of `(r, c)` as `(Δ², row, column)` from the
/// first pass `col_rows` of a `w`-column window, and the number of columns
/// read; `None` when the window has no annotation. `ties`: also read the
/// columns whose offset's square equals the best distance, where an
/// equidistant pixel of a smaller column may lie (not needed for `Δ²` alone).
pub(super) fn nearest_by_columns(
    col_rows: &[u32],
    w: usize,
    r: usize,
    c: usize,
    ties: bool,
) -> (Option<(u64, usize, usize)>, u64) {
    let row = &col_rows[r * w..(r + 1) * w];
    let mut best: Option<(u64, usize, u32)> = None; // (Δ², column, row)
    let mut reads = 0u64;
    for dc in 0..w {
        let dc2 = (dc * dc) as u64;
        if let Some((d2, _, _)) = best {
            if dc2 > d2 || (!ties && dc2 == d2) {
                break;
            }
        }
        let left = c.checked_sub(dc);
        let right = (dc > 0 && c + dc < w).then_some(c + dc);
        if left.is_none() && right.is_none() {
            break;
        }
        for cc in [left, right].into_iter().flatten() {
            reads += 1;
            let fr = row[cc];
            if fr == NONE {
                continue;
            }
            let dr = u64::from(fr.abs_diff(r as u32));
            let key = (dc2 + dr * dr, cc, fr);
            if best.is_none_or(|b| key < b) {
                best = Some(key);
            }
        }
    }
    (best.map(|(d2, cc, rr)| (d2, rr as usize, cc)), reads)
}

/// The squared distances of the pixels `a..b` of window row `r` to the
/// nearest annotation pixel, into `out`, from the row `row` of the first
/// pass: the lower envelope of the parabolas `c ↦ g(j)² + (c − j)²` of the
/// columns `j` within `reach` of the run (Felzenszwalb and Huttenlocher's
/// second pass on that stretch alone). Exact when every pixel of the run
/// lies less than `reach` from the annotation; false (and `out` empty) when
/// no column of the stretch holds annotation. Sides below `2²⁰` (products
/// below `2⁶²`).
pub(super) fn run_squared_distances(
    row: &[u32],
    r: usize,
    (a, b): (usize, usize),
    reach: usize,
    env: &mut Vec<(i64, i64, i64)>,
    out: &mut Vec<u64>,
) -> bool {
    env.clear();
    out.clear();
    let (lo, hi) = (a.saturating_sub(reach), (b + reach).min(row.len()));
    let r64 = r as i64;
    for (j, &fr) in row[lo..hi].iter().enumerate() {
        if fr == NONE {
            continue;
        }
        let q = (lo + j) as i64;
        let dr = i64::from(fr) - r64;
        let (f, g) = (dr * dr, dr * dr + q * q);
        // Pop the top while its interval on the envelope is empty.
        while let [.., (pa, _, ga), (pb, _, gb)] = env[..] {
            if (g - gb) * (pb - pa) <= (gb - ga) * (q - pb) {
                env.pop();
            } else {
                break;
            }
        }
        env.push((q, f, g));
    }
    if env.is_empty() {
        return false;
    }
    let mut k = 0;
    for c in a..b {
        let ci = c as i64;
        let (pc, pf, _) = env[k];
        let mut best = pf + (ci - pc) * (ci - pc);
        while let Some(&(qc, qf, _)) = env.get(k + 1) {
            let d = qf + (ci - qc) * (ci - qc);
            if d > best {
                break;
            }
            (best, k) = (d, k + 1);
        }
        out.push(best as u64);
    }
    true
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::metrics::edt::DistanceTransform;
    use proptest::prelude::*;

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(300))]
        /// Every pixel of random sparse and dense maps: the transform's
        /// squared distance and nearest pixel, tie rule included.
        #[test]
        fn column_search_equals_the_transform(
            h in 1usize..40,
            w in 1usize..48,
            density in 0u32..100,
            seed in any::<u64>(),
        ) {
            let mut st = seed | 1;
            let y: Vec<bool> = (0..h * w).map(|_| {
                st ^= st << 13; st ^= st >> 7; st ^= st << 17;
                // Mostly sparse maps (far pixels, many ties), some dense ones.
                (st % 1000) < u64::from(density * density / 10)
            }).collect();
            let mut columns = DistanceTransform::new();
            columns.fill_columns(&y, h, w);
            let col_rows = columns.column_rows();
            let mut dt = DistanceTransform::new();
            let any = dt.fill(&y, h, w);
            for r in 0..h {
                for c in 0..w {
                    let (near, reads) = nearest_by_columns(col_rows, w, r, c, true);
                    let (d2, _) = nearest_by_columns(col_rows, w, r, c, false);
                    prop_assert!(reads >= 1);
                    if !any {
                        prop_assert_eq!(near, None);
                        prop_assert_eq!(d2, None);
                        continue;
                    }
                    let (nr, nc) = dt.nearest(r, c);
                    let want = (dt.squared_distance(r, c), nr, nc);
                    prop_assert_eq!(near, Some(want), "pixel ({}, {})", r, c);
                    prop_assert_eq!(d2.map(|n| n.0), Some(want.0));
                }
                if !any {
                    continue;
                }
                // Every run of the row, with the reach its two ends give.
                let (mut env, mut out) = (Vec::new(), Vec::new());
                for a in 0..w {
                    let b = (a + 1 + (seed as usize + r) % 9).min(w);
                    let ends = [a, b - 1].map(|c| dt.squared_distance(r, c).isqrt() + 1);
                    let reach = ((ends[0] + ends[1]) as usize + (b - 1 - a)) / 2 + 1;
                    let row = &col_rows[r * w..(r + 1) * w];
                    prop_assert!(run_squared_distances(row, r, (a, b), reach, &mut env, &mut out));
                    let want: Vec<u64> = (a..b).map(|c| dt.squared_distance(r, c)).collect();
                    prop_assert_eq!(&out, &want, "row {} run {}..{}", r, a, b);
                }
            }
        }
    }

    #[test]
    fn ties_go_to_the_smaller_column_then_row() {
        let search = |y: &[bool], r, c| {
            let mut dt = DistanceTransform::new();
            dt.fill_columns(y, 3, 3);
            nearest_by_columns(dt.column_rows(), 3, r, c, true).0
        };
        // (1, 1) is 1 away from (0, 1), (1, 0), (1, 2) and (2, 1): the
        // smallest column is (1, 0).
        let y = [false, true, false, true, false, true, false, true, false];
        assert_eq!(search(&y, 1, 1), Some((1, 1, 0)));
        // Column ties: (0, 1) and (2, 1) only: the smaller row.
        let y = [false, true, false, false, false, false, false, true, false];
        assert_eq!(search(&y, 1, 1), Some((1, 0, 1)));
        assert_eq!(search(&y, 1, 0), Some((2, 0, 1)));
    }
}
