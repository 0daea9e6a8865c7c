//! Exact Euclidean distance transform of a binary map, with the nearest
//! feature pixel of every pixel (docs/metrics.md §2 step 2).
//!
//! Algorithm: Felzenszwalb & Huttenlocher, "Distance Transforms of Sampled
//! Functions", Theory of Computing 8 (2012): a 1-D pass down every column
//! (nearest feature in the same column), then, along every row, the lower
//! envelope of the parabolas `c ↦ f(j) + (c − j)²`. Linear time, integer
//! arithmetic only, so distances are exact.
//!
//! **Tie rule.** Among equidistant nearest feature pixels the one with the
//! smallest column is taken, then the smallest row — what SciPy's
//! `distance_transform_edt(…, return_indices=True)` returns. The column pass
//! keeps the upper of two equidistant features; the envelope pops a parabola
//! on an equal intersection and the query only moves on to a strictly nearer
//! one, which together give the smallest column.

use super::errors::MeasureError;
use ndarray::{Array2, ArrayView2};

/// Marks "no feature in this column" in the column pass.
const NONE: u32 = u32::MAX;

/// Reusable exact Euclidean distance transform with nearest-pixel indices.
///
/// Keep one per thread and call [`compute`](Self::compute) (or
/// [`compute_slice`](Self::compute_slice)) for every map: the buffers grow to
/// the largest map seen and are then reused, so nothing is allocated per call.
///
/// ```
/// use ndarray::array;
/// use affmetrics::metrics::DistanceTransform;
///
/// let y = array![[false, false, true ],
///                [false, false, false],
///                [true,  false, false]];
/// let mut dt = DistanceTransform::new();
/// assert_eq!(dt.compute(y.view()), Ok(true));
/// // (1, 1), (0, 0) and (2, 2) are equidistant from (0, 2) and (2, 0):
/// // the smallest column wins.
/// assert_eq!(dt.nearest(1, 1), (2, 0));
/// assert_eq!(dt.nearest(0, 0), (2, 0));
/// assert_eq!(dt.nearest(2, 2), (2, 0));
/// assert_eq!(dt.squared_distance(2, 2), 4);
/// assert_eq!(dt.nearest(1, 2), (0, 2));
/// assert_eq!(dt.distance(1, 1), 2f64.sqrt());
/// // Same column, one above and one below: the smaller row wins.
/// let v = array![[true], [false], [true]];
/// assert_eq!(dt.compute(v.view()), Ok(true));
/// assert_eq!(dt.nearest(1, 0), (0, 0));
/// // An empty map has no nearest pixel.
/// assert_eq!(dt.compute(ndarray::Array2::from_elem((2, 2), false).view()), Ok(false));
/// assert_eq!(dt.rows(), 0);
/// ```
#[derive(Debug, Clone, Default)]
pub struct DistanceTransform {
    rows: usize,
    cols: usize,
    /// Row of the nearest feature, row-major. In the column pass: the nearest
    /// feature row within the pixel's own column (`NONE` if the column is empty).
    col_pass: Vec<u32>,
    near_row: Vec<u32>,
    near_col: Vec<u32>,
    /// Column-pass scratch: per column, the feature row last met in a sweep.
    sweep: Vec<u32>,
    /// Lower-envelope scratch: column `j`, `f(j)` and `f(j) + j²`.
    env: Vec<(i64, i64, i64)>,
}

impl DistanceTransform {
    /// An empty transform (buffers allocated on first use).
    pub fn new() -> Self {
        Self::default()
    }

    /// Computes the transform of `features` (`true` = feature pixel, e.g.
    /// `Y = 1`). Returns `false`, and leaves the transform empty
    /// (`rows() == cols() == 0`), when no pixel is a feature: distances are
    /// then undefined. A non-contiguous view is copied first. A map with a
    /// side of `2³¹` or more (and pixels) is an error.
    pub fn compute(&mut self, features: ArrayView2<bool>) -> Result<bool, MeasureError> {
        let (rows, cols) = features.dim();
        match features.as_slice() {
            Some(s) => self.compute_slice(s, rows, cols),
            None => {
                let owned: Vec<bool> = features.iter().copied().collect();
                self.compute_slice(&owned, rows, cols)
            }
        }
    }

    /// As [`compute`](Self::compute), for a row-major `rows × cols` slice;
    /// a slice of another length is an error too.
    pub fn compute_slice(
        &mut self,
        features: &[bool],
        rows: usize,
        cols: usize,
    ) -> Result<bool, MeasureError> {
        if rows.checked_mul(cols) != Some(features.len()) {
            return Err(MeasureError::invalid(format!(
                "a slice of {} values is not {rows} rows × {cols} columns",
                features.len()
            )));
        }
        if !features.is_empty() && (rows >= 1 << 31 || cols >= 1 << 31) {
            return Err(MeasureError::invalid(format!(
                "a {rows} × {cols} map: the distance transform takes sides below 2^31"
            )));
        }
        Ok(self.fill(features, rows, cols))
    }

    /// [`compute_slice`](Self::compute_slice) of a checked slice.
    pub(crate) fn fill(&mut self, features: &[bool], rows: usize, cols: usize) -> bool {
        self.rows = 0;
        self.cols = 0;
        let n = rows * cols;
        if n == 0 || !features.contains(&true) {
            return false;
        }
        self.column_pass(features, rows, cols);
        self.near_row.resize(n, 0);
        self.near_col.resize(n, 0);
        let wide = rows.max(cols) >= 1 << 20;
        for (r, ((vrow, nr), nc)) in self
            .col_pass
            .chunks_exact(cols)
            .zip(self.near_row.chunks_exact_mut(cols))
            .zip(self.near_col.chunks_exact_mut(cols))
            .enumerate()
        {
            if wide {
                Self::row_envelope::<true>(vrow, r, &mut self.env, nr, nc);
            } else {
                Self::row_envelope::<false>(vrow, r, &mut self.env, nr, nc);
            }
        }
        self.rows = rows;
        self.cols = cols;
        true
    }

    /// Only the first pass of [`fill`](Self::fill): for every pixel of the
    /// row-major `rows × cols` map, the nearest feature row in its own
    /// column (`u32::MAX` where the column has none; ties to the upper one).
    /// The transform is left empty (`rows() == 0`) until the next `fill`.
    /// Read them with [`column_rows`](Self::column_rows); a later `fill` of
    /// the same map keeps them.
    pub(crate) fn fill_columns(&mut self, features: &[bool], rows: usize, cols: usize) {
        self.rows = 0;
        self.cols = 0;
        self.column_pass(features, rows, cols);
    }

    /// The first pass's nearest feature rows (row-major, `u32::MAX` for
    /// none) of the map last given to [`fill_columns`](Self::fill_columns)
    /// or [`fill`](Self::fill).
    pub(crate) fn column_rows(&self) -> &[u32] {
        &self.col_pass
    }

    /// Row `r` of the transform of the map last given to
    /// [`fill_columns`](Self::fill_columns), as runs, without keeping the
    /// whole image's indices: `runs` receives `(first column, nearest
    /// column)` for each run of pixels whose nearest feature pixel is the
    /// same, left to right (the first run starts at column 0, each lasts
    /// until the next one starts or the row ends). The nearest pixel of a
    /// run is `(column_rows()[r · cols + nearest column], nearest column)`:
    /// the same pixels, and tie rule, as [`fill`](Self::fill). `false`,
    /// with `runs` empty, when the map has no feature pixel or `r` lies
    /// outside it.
    ///
    /// The reference of [`BoxColumns::nearest_runs_in_row`] in the tests.
    #[cfg(test)]
    pub(crate) fn nearest_runs_in_row(
        &mut self,
        r: usize,
        cols: usize,
        runs: &mut Vec<(u32, u32)>,
    ) -> bool {
        runs.clear();
        let Some(vrow) = self.col_pass.get(r * cols..(r + 1) * cols) else {
            return false;
        };
        if cols == 0 || vrow.iter().all(|&v| v == NONE) {
            return false;
        }
        let rows = self.col_pass.len() / cols;
        if rows.max(cols) >= 1 << 20 {
            Self::envelope::<true>(vrow, 0, r, &mut self.env);
        } else {
            Self::envelope::<false>(vrow, 0, r, &mut self.env);
        }
        // Where `row_envelope`'s walk moves from parabola p to the next, q:
        // at the first column c with f(q) + (c − q)² < f(p) + (c − p)², i.e.
        // c > s(p, q) = (g_q − g_p) / 2(q − p), the first integer above the
        // intersection. The envelope keeps the intersections strictly
        // increasing, so these starts never decrease; a parabola whose
        // run is empty is passed over at once, as the walk passes it.
        runs_of_envelope(&self.env, cols, runs);
        true
    }

    /// For every pixel, the nearest feature row in its column; ties (one
    /// above, one below at the same distance) go to the upper one.
    fn column_pass(&mut self, features: &[bool], rows: usize, cols: usize) {
        self.col_pass.resize(rows * cols, NONE);
        self.sweep.clear();
        self.sweep.resize(cols, NONE);
        // Top-down: the last feature row at or above.
        let above = &mut self.sweep[..cols];
        for (r, (out, f)) in self
            .col_pass
            .chunks_exact_mut(cols)
            .zip(features.chunks_exact(cols))
            .enumerate()
        {
            let r32 = r as u32;
            for ((o, a), &is_f) in out.iter_mut().zip(above.iter_mut()).zip(f) {
                *a = if is_f { r32 } else { *a };
                *o = *a;
            }
        }
        // Bottom-up: the next feature row at or below; it replaces the one
        // above only when strictly nearer. `NONE` below gives a distance
        // ≥ 2³¹ (rows < 2³¹), `NONE` above the largest one.
        let below = above;
        below.fill(NONE);
        for (r, (out, f)) in self
            .col_pass
            .chunks_exact_mut(cols)
            .zip(features.chunks_exact(cols))
            .enumerate()
            .rev()
        {
            let r32 = r as u32;
            for ((o, b), &is_f) in out.iter_mut().zip(below.iter_mut()).zip(f) {
                *b = if is_f { r32 } else { *b };
                let down = b.wrapping_sub(r32);
                let up = if *o == NONE { u32::MAX } else { r32 - *o };
                *o = if down < up { *b } else { *o };
            }
        }
    }

    /// Lower envelope along row `r` of the parabolas `c ↦ f(j) + (c − j)²` of
    /// the non-empty columns `j` (`f(j)` = squared distance to the column's
    /// nearest feature) into `env`: `(j, f(j), f(j) + j²)` left to right.
    ///
    /// `WIDE`: cross-multiply in `i128`, needed once a side reaches 2²⁰
    /// (below that the products stay under 2⁶²).
    /// `vrow` holds the columns from `first_col` on.
    fn envelope<const WIDE: bool>(
        vrow: &[u32],
        first_col: usize,
        r: usize,
        env: &mut Vec<(i64, i64, i64)>,
    ) {
        env.clear();
        let r64 = r as i64;
        for (j, &fr) in (first_col..).zip(vrow) {
            if fr == NONE {
                continue;
            }
            let dr = i64::from(fr) - r64;
            let q = j as i64;
            let (f, g) = (dr * dr, dr * dr + q * q);
            // Pop the top `b` while its interval is empty: the intersection of
            // b and q lies at or left of the intersection of a and b, where
            // s(p, q) = (g_q − g_p) / 2(q − p) with g = f + column²; compared
            // by cross-multiplying the positive denominators. Popping on
            // equality is safe: there a, b and q meet and a, the smallest
            // column, wins.
            while let [.., (a, _, ga), (b, _, gb)] = env[..] {
                let empty = if WIDE {
                    i128::from(g - gb) * i128::from(b - a)
                        <= i128::from(gb - ga) * i128::from(q - b)
                } else {
                    (g - gb) * (b - a) <= (gb - ga) * (q - b)
                };
                if empty {
                    env.pop();
                } else {
                    break;
                }
            }
            env.push((q, f, g));
        }
    }

    /// Lower envelope along row `r` of the parabolas `c ↦ f(j) + (c − j)²` of
    /// the non-empty columns `j` (`f(j)` = squared distance to the column's
    /// nearest feature), then the nearest one for every column.
    ///
    /// `WIDE`: cross-multiply in `i128`, needed once a side reaches 2²⁰
    /// (below that the products stay under 2⁶²).
    fn row_envelope<const WIDE: bool>(
        vrow: &[u32],
        r: usize,
        env: &mut Vec<(i64, i64, i64)>,
        near_row: &mut [u32],
        near_col: &mut [u32],
    ) {
        Self::envelope::<WIDE>(vrow, 0, r, env);
        // Walk the envelope left to right, moving on only to a strictly
        // nearer parabola (ties keep the smaller column).
        let mut k = 0;
        let (mut pc, mut pf, _) = env[0];
        for (c, (nr, nc)) in near_row.iter_mut().zip(near_col.iter_mut()).enumerate() {
            let ci = c as i64;
            let mut best = pf + (ci - pc) * (ci - pc);
            while let Some(&(qc, qf, _)) = env.get(k + 1) {
                let d = qf + (ci - qc) * (ci - qc);
                if d >= best {
                    break;
                }
                (best, pc, pf, k) = (d, qc, qf, k + 1);
            }
            *nc = pc as u32;
            *nr = vrow[pc as usize];
        }
    }

    /// Rows of the last map computed (0 if it had no feature pixel).
    pub fn rows(&self) -> usize {
        self.rows
    }

    /// Columns of the last map computed (0 if it had no feature pixel).
    pub fn cols(&self) -> usize {
        self.cols
    }

    /// The nearest feature pixel `(row, col)` of pixel `(r, c)`.
    ///
    /// # Panics
    /// If `(r, c)` lies outside the last map computed.
    #[inline]
    pub fn nearest(&self, r: usize, c: usize) -> (usize, usize) {
        assert!(r < self.rows && c < self.cols, "pixel outside the map");
        let i = r * self.cols + c;
        (self.near_row[i] as usize, self.near_col[i] as usize)
    }

    /// The squared distance from `(r, c)` to its nearest feature pixel.
    #[inline]
    pub fn squared_distance(&self, r: usize, c: usize) -> u64 {
        let (nr, nc) = self.nearest(r, c);
        let (dr, dc) = (nr.abs_diff(r) as u64, nc.abs_diff(c) as u64);
        dr * dr + dc * dc
    }

    /// The Euclidean distance from `(r, c)` to its nearest feature pixel:
    /// the correctly rounded square root of the exact squared distance.
    #[inline]
    pub fn distance(&self, r: usize, c: usize) -> f64 {
        (self.squared_distance(r, c) as f64).sqrt()
    }

    /// Rows of the nearest feature pixels, row-major (`rows × cols`).
    pub fn nearest_rows(&self) -> &[u32] {
        &self.near_row[..self.rows * self.cols]
    }

    /// Columns of the nearest feature pixels, row-major (`rows × cols`).
    pub fn nearest_cols(&self) -> &[u32] {
        &self.near_col[..self.rows * self.cols]
    }
}

/// The runs of a row of `cols` pixels from its lower envelope (not empty):
/// see `DistanceTransform::nearest_runs_in_row`.
fn runs_of_envelope(env: &[(i64, i64, i64)], cols: usize, runs: &mut Vec<(u32, u32)>) {
    runs.push((0, env[0].0 as u32));
    for w in env.windows(2) {
        let ((p, _, gp), (q, _, gq)) = (w[0], w[1]);
        let start = (gq - gp).div_euclid(2 * (q - p)) + 1;
        if start >= cols as i64 {
            break;
        }
        runs.push((start.max(0) as u32, q as u32));
    }
}

/// The first pass of the distance transform kept on the feature pixels'
/// bounding box only, with the rows of `DistanceTransform::nearest_runs_in_row`.
///
/// Outside the box's columns a column holds no feature (its nearest row is
/// none); above the box every column's nearest feature is its top one —
/// the box's first row of the pass — and below it its bottom one, the
/// box's last row. So the box holds the whole first pass, and the rows'
/// envelopes are built over the box's columns alone: the same parabolas,
/// in the same order, hence the same runs and ties.
#[derive(Debug, Clone, Default)]
pub(crate) struct BoxColumns {
    /// Rows and columns of the map, and its box `(r0, r1, c0, c1)` (inclusive).
    rows: usize,
    cols: usize,
    bbox: (usize, usize, usize, usize),
    /// The first pass on the box, row-major (`NONE` for a column without a
    /// feature), rows numbered in the whole map.
    col_pass: Vec<u32>,
    sweep: Vec<u32>,
    env: Vec<(i64, i64, i64)>,
}

impl BoxColumns {
    /// The first pass of the row-major `rows × cols` map `features`, whose
    /// feature pixels all lie in `bbox = (r0, r1, c0, c1)` (inclusive, in
    /// the map, at least one of them a feature pixel; sides below 2³¹).
    pub(crate) fn fill(
        &mut self,
        features: &[bool],
        rows: usize,
        cols: usize,
        bbox: (usize, usize, usize, usize),
    ) {
        let (r0, r1, c0, c1) = bbox;
        debug_assert!(r0 <= r1 && r1 < rows && c0 <= c1 && c1 < cols);
        (self.rows, self.cols, self.bbox) = (rows, cols, bbox);
        let bw = c1 - c0 + 1;
        let box_row = |i: usize| {
            let r = r0 + i;
            (r as u32, &features[r * cols + c0..=r * cols + c1])
        };
        self.col_pass.clear();
        self.col_pass.resize((r1 - r0 + 1) * bw, NONE);
        self.sweep.clear();
        self.sweep.resize(bw, NONE);
        // As `DistanceTransform::column_pass`, on the box: no feature lies
        // above or below it.
        let above = &mut self.sweep[..];
        for (i, out) in self.col_pass.chunks_exact_mut(bw).enumerate() {
            let (r32, f) = box_row(i);
            for ((o, a), &is_f) in out.iter_mut().zip(above.iter_mut()).zip(f) {
                *a = if is_f { r32 } else { *a };
                *o = *a;
            }
        }
        let below = above;
        below.fill(NONE);
        for (i, out) in self.col_pass.chunks_exact_mut(bw).enumerate().rev() {
            let (r32, f) = box_row(i);
            for ((o, b), &is_f) in out.iter_mut().zip(below.iter_mut()).zip(f) {
                *b = if is_f { r32 } else { *b };
                let down = b.wrapping_sub(r32);
                let up = if *o == NONE { u32::MAX } else { r32 - *o };
                *o = if down < up { *b } else { *o };
            }
        }
    }

    /// Row `r`'s nearest feature rows in their own columns, for the box's
    /// columns (`u32::MAX` for a column without a feature): the row of the
    /// whole first pass, from the first column of the box on.
    pub(crate) fn column_rows(&self, r: usize) -> &[u32] {
        let (r0, r1, c0, c1) = self.bbox;
        let bw = c1 - c0 + 1;
        let br = r.clamp(r0, r1) - r0;
        &self.col_pass[br * bw..(br + 1) * bw]
    }

    /// Row `r` of the transform as runs, as
    /// `DistanceTransform::nearest_runs_in_row` gives them: `(first
    /// column, nearest column)`, the nearest row of a run
    /// `column_rows(r)[nearest column − c0]` (`c0` the box's first column). `r` lies in the map.
    pub(crate) fn nearest_runs_in_row(&mut self, r: usize, runs: &mut Vec<(u32, u32)>) {
        runs.clear();
        let c0 = self.bbox.2;
        let wide = self.rows.max(self.cols) >= 1 << 20;
        let mut env = std::mem::take(&mut self.env);
        let vrow = self.column_rows(r);
        if wide {
            DistanceTransform::envelope::<true>(vrow, c0, r, &mut env);
        } else {
            DistanceTransform::envelope::<false>(vrow, c0, r, &mut env);
        }
        runs_of_envelope(&env, self.cols, runs);
        self.env = env;
    }
}

/// The distance of every pixel to its nearest feature pixel, and that
/// pixel's `(row, col)`, as returned by [`distance_transform`].
pub type DistanceMaps = (Array2<f64>, Array2<(usize, usize)>);

/// Distance transform of `features` as arrays: the Euclidean distance of every
/// pixel to its nearest feature pixel, and that pixel's `(row, col)`, with the
/// tie rule of the module docs. `None` when no pixel is a feature.
///
/// Allocates its result; on a hot path use a [`DistanceTransform`].
///
/// ```
/// use ndarray::array;
/// let y = array![[true, false, false, false]];
/// let (d, idx) = affmetrics::distance_transform(y.view()).unwrap().unwrap();
/// assert_eq!(d, array![[0.0, 1.0, 2.0, 3.0]]);
/// assert_eq!(idx[[0, 3]], (0, 0));
/// ```
///
/// The errors of [`DistanceTransform::compute`].
pub fn distance_transform(
    features: ArrayView2<bool>,
) -> Result<Option<DistanceMaps>, MeasureError> {
    let mut dt = DistanceTransform::new();
    if !dt.compute(features)? {
        return Ok(None);
    }
    let dim = features.dim();
    let dist = Array2::from_shape_fn(dim, |(r, c)| dt.distance(r, c));
    let idx = Array2::from_shape_fn(dim, |(r, c)| dt.nearest(r, c));
    Ok(Some((dist, idx)))
}

/// The nearest feature pixel of `(r, c)` in a `rows × cols` row-major
/// feature map, found without the whole transform: squares of growing
/// radius `ρ = 1, 2, 4, …` up to `max_radius` are searched around the
/// pixel, and a best squared distance below `(ρ + 1)²` is final (no pixel
/// outside the square can be closer). The key `(Δ², column, row)` applies
/// the same tie rule as [`DistanceTransform`] (smallest column, then row),
/// so the answer is the transform's whenever one is given.
///
/// Returns `(Δ², row, column)`, or `None` when the search did not settle
/// within `max_radius` (the caller then computes the whole transform).
/// Meant for a pixel with few, near features: it costs `O(ρ²)`.
pub(crate) fn nearest_feature_local(
    features: &[bool],
    rows: usize,
    cols: usize,
    r: usize,
    c: usize,
    max_radius: usize,
) -> Option<(u64, usize, usize)> {
    let mut radius = 1usize;
    while radius <= max_radius {
        let (r0, r1) = (r.saturating_sub(radius), (r + radius + 1).min(rows));
        let (c0, c1) = (c.saturating_sub(radius), (c + radius + 1).min(cols));
        let mut best: Option<(u64, usize, usize)> = None; // (d², col, row)
        // Row-major for locality; the key, not the visiting order, decides.
        for rr in r0..r1 {
            for cc in c0..c1 {
                if !features[rr * cols + cc] {
                    continue;
                }
                let (dr, dc) = (rr.abs_diff(r) as u64, cc.abs_diff(c) as u64);
                let key = (dr * dr + dc * dc, cc, rr);
                if best.is_none_or(|b| key < b) {
                    best = Some(key);
                }
            }
        }
        let covers_map = r0 == 0 && c0 == 0 && r1 == rows && c1 == cols;
        if let Some((d2, cc, rr)) = best {
            let bound = (radius as u64 + 1) * (radius as u64 + 1);
            if d2 < bound || covers_map {
                return Some((d2, rr, cc));
            }
        } else if covers_map {
            return None;
        }
        radius *= 2;
    }
    None
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    /// Brute force: smallest squared distance, then smallest column, then row.
    fn brute(y: &Array2<bool>) -> Option<Array2<(u64, usize, usize)>> {
        let feats: Vec<(usize, usize)> = y
            .indexed_iter()
            .filter(|(_, v)| **v)
            .map(|(p, _)| p)
            .collect();
        if feats.is_empty() {
            return None;
        }
        Some(Array2::from_shape_fn(y.dim(), |(r, c)| {
            feats
                .iter()
                .map(|&(fr, fc)| {
                    let (dr, dc) = (fr.abs_diff(r) as u64, fc.abs_diff(c) as u64);
                    (dr * dr + dc * dc, fc, fr)
                })
                .min()
                .map(|(d, fc, fr)| (d, fr, fc))
                .unwrap_or((0, 0, 0))
        }))
    }

    fn check(y: &Array2<bool>, dt: &mut DistanceTransform) -> Result<(), TestCaseError> {
        let expected = brute(y);
        let found = dt.compute(y.view()).unwrap();
        prop_assert_eq!(found, expected.is_some());
        if let Some(exp) = expected {
            for ((r, c), &(d2, er, ec)) in exp.indexed_iter() {
                prop_assert_eq!(dt.nearest(r, c), (er, ec), "pixel ({}, {})", r, c);
                prop_assert_eq!(dt.squared_distance(r, c), d2);
            }
        } else {
            prop_assert_eq!(dt.rows(), 0);
        }
        Ok(())
    }

    /// A random mask of a given kind: 0 density noise, 1 single pixel, 2 thin
    /// line, 3 full, 4 empty, 5 symmetric pairs (many ties).
    fn mask_strategy() -> impl Strategy<Value = Array2<bool>> {
        (1usize..14, 1usize..14, 0u8..6, 0.0f64..1.0, any::<u64>()).prop_map(
            |(h, w, kind, dens, seed)| {
                let mut s = seed | 1;
                let mut next = move || {
                    s ^= s << 13;
                    s ^= s >> 7;
                    s ^= s << 17;
                    s
                };
                let mut y = Array2::from_elem((h, w), false);
                match kind {
                    0 => y.map_inplace(|v| *v = (next() % 1000) as f64 / 1000.0 < dens * dens),
                    1 => y[[next() as usize % h, next() as usize % w]] = true,
                    2 => {
                        if next() % 2 == 0 {
                            y.row_mut(next() as usize % h).fill(true)
                        } else {
                            y.column_mut(next() as usize % w).fill(true)
                        }
                    }
                    3 => y.fill(true),
                    4 => {}
                    _ => {
                        for _ in 0..1 + next() % 3 {
                            let (r, c) = (next() as usize % h, next() as usize % w);
                            y[[r, c]] = true;
                            y[[h - 1 - r, w - 1 - c]] = true;
                            y[[r, w - 1 - c]] = next() % 2 == 0;
                        }
                    }
                }
                y
            },
        )
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(2000))]
        #[test]
        fn equals_brute_force_with_ties(y in mask_strategy()) {
            let mut dt = DistanceTransform::new();
            check(&y, &mut dt)?;
        }
    }

    /// The rows as runs give every pixel the nearest pixel of the whole
    /// transform (so the same ties), and nothing for an empty map.
    fn check_runs(y: &Array2<bool>, dt: &mut DistanceTransform) -> Result<(), TestCaseError> {
        let (rows, cols) = y.dim();
        let cells: Vec<bool> = y.iter().copied().collect();
        let mut whole = DistanceTransform::new();
        let any = whole.compute_slice(&cells, rows, cols).unwrap();
        dt.fill_columns(&cells, rows, cols);
        let mut runs = Vec::new();
        for r in 0..rows {
            let found = dt.nearest_runs_in_row(r, cols, &mut runs);
            prop_assert_eq!(found, any);
            if !any {
                prop_assert!(runs.is_empty());
                continue;
            }
            prop_assert_eq!(runs[0].0, 0);
            for (j, &(first, nc)) in runs.iter().enumerate() {
                let end = runs.get(j + 1).map_or(cols, |&(next, _)| next as usize);
                prop_assert!(first as usize <= end && end <= cols);
                for c in first as usize..end {
                    let nr = dt.column_rows()[r * cols + nc as usize] as usize;
                    prop_assert_eq!(
                        (nr, nc as usize),
                        whole.nearest(r, c),
                        "pixel ({}, {})",
                        r,
                        c
                    );
                }
            }
        }
        prop_assert!(!dt.nearest_runs_in_row(rows, cols, &mut runs));
        check_box_runs(y, &cells, dt)
    }

    /// The first pass on the bounding box gives each row the runs, and the
    /// nearest rows, of the whole first pass (`dt` holds it).
    fn check_box_runs(
        y: &Array2<bool>,
        cells: &[bool],
        dt: &mut DistanceTransform,
    ) -> Result<(), TestCaseError> {
        let (rows, cols) = y.dim();
        let on = y.indexed_iter().filter(|&(_, &v)| v).map(|(i, _)| i);
        let Some(bbox) = on.fold(None, |b: Option<(usize, usize, usize, usize)>, (r, c)| {
            Some(b.map_or((r, r, c, c), |(r0, r1, c0, c1)| {
                (r0.min(r), r1.max(r), c0.min(c), c1.max(c))
            }))
        }) else {
            return Ok(());
        };
        let mut boxed = BoxColumns::default();
        // Twice: a second map through the same buffers.
        for _ in 0..2 {
            boxed.fill(cells, rows, cols, bbox);
            let (mut runs, mut box_runs) = (Vec::new(), Vec::new());
            for r in 0..rows {
                dt.nearest_runs_in_row(r, cols, &mut runs);
                boxed.nearest_runs_in_row(r, &mut box_runs);
                prop_assert_eq!(&runs, &box_runs, "row {}", r);
                let whole = &dt.column_rows()[r * cols..(r + 1) * cols];
                prop_assert_eq!(&whole[bbox.2..=bbox.3], boxed.column_rows(r), "row {}", r);
                let outside = whole[..bbox.2].iter().chain(&whole[bbox.3 + 1..]);
                prop_assert!(outside.into_iter().all(|&v| v == NONE));
            }
        }
        Ok(())
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(2000))]
        #[test]
        fn runs_of_a_row_equal_the_transform(y in mask_strategy()) {
            check_runs(&y, &mut DistanceTransform::new())?;
        }
    }

    #[test]
    fn runs_of_a_row_with_far_features_and_reused_buffers() {
        let mut dt = DistanceTransform::new();
        let mut y = Array2::from_elem((9, 300), false);
        y[[8, 0]] = true;
        y[[0, 299]] = true;
        y[[4, 150]] = true;
        check_runs(&y, &mut dt).unwrap();
        let mut small = Array2::from_elem((3, 2), false);
        small[[1, 1]] = true;
        check_runs(&small, &mut dt).unwrap();
        check_runs(&Array2::from_elem((4, 5), false), &mut dt).unwrap();
    }

    #[test]
    fn reused_buffers_across_sizes() {
        let mut dt = DistanceTransform::new();
        for (h, w) in [(9, 9), (3, 12), (12, 3), (1, 1), (7, 5)] {
            let y = Array2::from_shape_fn((h, w), |(r, c)| (r * 7 + c * 3) % 5 == 0);
            check(&y, &mut dt).unwrap();
            let empty = Array2::from_elem((h, w), false);
            check(&empty, &mut dt).unwrap();
        }
    }

    #[test]
    fn wide_maps_use_exact_wide_products() {
        let cols = (1 << 20) + 5;
        let feats = [3usize, 1000, 1001, 524_288, 524_300, cols - 2];
        let mut y = vec![false; cols];
        feats.iter().for_each(|&c| y[c] = true);
        let mut dt = DistanceTransform::new();
        assert_eq!(dt.compute_slice(&y, 1, cols), Ok(true));
        for c in (0..cols)
            .step_by(997)
            .chain([0, 500, 262_145, 262_146, cols - 1])
        {
            let want = feats.iter().map(|&f| (f.abs_diff(c), f)).min().map(|p| p.1);
            assert_eq!(Some(dt.nearest(0, c).1), want, "column {c}");
        }
        // 524294 is equidistant from 524288 and 524300: the smaller column.
        assert_eq!(dt.nearest(0, 524_294), (0, 524_288));
        assert_eq!(dt.squared_distance(0, 524_294), 36);
    }

    #[test]
    fn diagonal_line_and_transposed_view() {
        let y = Array2::from_shape_fn((11, 8), |(r, c)| r == c + 2);
        let mut dt = DistanceTransform::new();
        check(&y, &mut dt).unwrap();
        let t = y.t().to_owned();
        check(&t, &mut dt).unwrap();
        // A non-contiguous view gives the same as its owned copy.
        assert_eq!(dt.compute(y.t()), Ok(true));
        let a: Vec<u32> = dt.nearest_cols().to_vec();
        assert_eq!(dt.compute(t.view()), Ok(true));
        assert_eq!(a, dt.nearest_cols());
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(1000))]

        /// The local search agrees with the whole transform, tie rule
        /// included, whenever it answers, and always answers given room.
        #[test]
        fn local_nearest_search_equals_the_transform(
            (rows, cols, cells) in (1usize..24, 1usize..24).prop_flat_map(|(r, c)| {
                (Just(r), Just(c), proptest::collection::vec(proptest::bool::weighted(0.08), r * c))
            }),
            pick in any::<proptest::sample::Index>(),
            max_radius in prop_oneof![Just(1usize), Just(4), Just(64)],
        ) {
            prop_assume!(cells.iter().any(|&f| f));
            let mut dt = DistanceTransform::new();
            dt.compute_slice(&cells, rows, cols).unwrap();
            let i = pick.index(rows * cols);
            let (r, c) = (i / cols, i % cols);
            let local = nearest_feature_local(&cells, rows, cols, r, c, max_radius);
            let whole = (
                dt.squared_distance(r, c),
                dt.nearest_rows()[i] as usize,
                dt.nearest_cols()[i] as usize,
            );
            if let Some(found) = local {
                prop_assert_eq!(found, whole);
            }
            if max_radius >= 64 {
                prop_assert!(local.is_some());
            }
        }
    }
}
