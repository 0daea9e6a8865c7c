//! Surface distances between two binary masks as `medpy.metric.binary`
//! defines them (`hd95`, `assd`): the surface of a mask is the mask minus its
//! erosion by the cross (connectivity 1, SciPy's `binary_erosion` with
//! pixels beyond the image outside the mask); the directed distances are
//! those from every surface pixel of one mask to the nearest surface pixel
//! of the other (docs/metrics.md §8).

use ndarray::ArrayView2;

use crate::metrics::{DistanceTransform, ExactSum};

/// HD95 and ASSD of one pair of non-empty masks, in pixels or in the units
/// of the spacing.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SurfaceDistances {
    /// The 95th percentile (NumPy's linear interpolation) of the union of
    /// both directed distance sets.
    pub hd95: f64,
    /// The mean of the union of both directed distance sets.
    pub assd: f64,
}

/// HD95 and ASSD of `pred` against `gt`; `None` when either mask is empty
/// (undefined, never infinity). `spacing` is the pixel size `[row, column]`
/// (`None`: 1 × 1).
///
/// ```
/// use ndarray::array;
/// use affmetrics::metrics::surface_distances;
///
/// let gt = array![[true, true, false, false],
///                 [true, true, false, false]];
/// let pred = array![[false, true, true, false],
///                   [false, true, true, false]];
/// // Every surface pixel is one column from the other mask's surface,
/// // or on it.
/// let d = surface_distances(pred.view(), gt.view(), None).unwrap();
/// assert_eq!(d.assd, 0.5);
/// assert_eq!(d.hd95, 1.0);
/// let wide = surface_distances(pred.view(), gt.view(), Some([1.0, 3.0])).unwrap();
/// assert_eq!(wide.hd95, 3.0);
/// let empty = ndarray::Array2::from_elem((2, 4), false);
/// assert!(surface_distances(pred.view(), empty.view(), None).is_none());
/// ```
pub fn surface_distances(
    pred: ArrayView2<bool>,
    gt: ArrayView2<bool>,
    spacing: Option<[f64; 2]>,
) -> Option<SurfaceDistances> {
    assert_eq!(pred.dim(), gt.dim(), "masks differ in size");
    let (rows, cols) = gt.dim();
    let p: Vec<bool> = pred.iter().copied().collect();
    let g: Vec<bool> = gt.iter().copied().collect();
    SurfaceScratch::default().distances(&p, &g, rows, cols, spacing)
}

/// Reusable buffers of the surface distances.
#[derive(Debug, Clone, Default)]
pub(crate) struct SurfaceScratch {
    pred_surface: Vec<bool>,
    gt_surface: Vec<bool>,
    dt: DistanceTransform,
    column: Vec<(f64, u32)>,
    values: Vec<f64>,
}

impl SurfaceScratch {
    /// [`surface_distances`] of two row-major `rows × cols` masks.
    pub(crate) fn distances(
        &mut self,
        pred: &[bool],
        gt: &[bool],
        rows: usize,
        cols: usize,
        spacing: Option<[f64; 2]>,
    ) -> Option<SurfaceDistances> {
        if !pred.iter().any(|&v| v) || !gt.iter().any(|&v| v) {
            return None;
        }
        let mut ps = std::mem::take(&mut self.pred_surface);
        let mut gs = std::mem::take(&mut self.gt_surface);
        surface_into(pred, rows, cols, &mut ps);
        surface_into(gt, rows, cols, &mut gs);
        self.values.clear();
        self.directed(&ps, &gs, rows, cols, spacing);
        self.directed(&gs, &ps, rows, cols, spacing);
        self.pred_surface = ps;
        self.gt_surface = gs;
        Some(summarize(&mut self.values))
    }

    /// Appends the distance of every pixel of `from` to the nearest pixel
    /// of `to`, in row-major order of `from`.
    fn directed(
        &mut self,
        from: &[bool],
        to: &[bool],
        rows: usize,
        cols: usize,
        spacing: Option<[f64; 2]>,
    ) {
        match spacing {
            None => {
                // `to` is rows × cols by construction.
                let _ = self.dt.compute_slice(to, rows, cols);
                for (i, _) in from.iter().enumerate().filter(|(_, v)| **v) {
                    let d = self.dt.squared_distance(i / cols, i % cols);
                    self.values.push((d as f64).sqrt());
                }
            }
            Some([sy, sx]) => {
                let near = weighted_nearest(to, rows, cols, sy, sx, &mut self.column);
                for (i, _) in from.iter().enumerate().filter(|(_, v)| **v) {
                    let (r, c) = (i / cols, i % cols);
                    let (nr, nc) = near[i];
                    let dy = (r as f64 - nr as f64) * sy;
                    let dx = (c as f64 - nc as f64) * sx;
                    self.values.push((dy * dy + dx * dx).sqrt());
                }
            }
        }
    }
}

/// HD95 and ASSD of the union of both directed distance sets (not empty;
/// reordered).
pub(crate) fn summarize(values: &mut [f64]) -> SurfaceDistances {
    let mut sum = ExactSum::default();
    for &x in values.iter() {
        // Distances: finite and not negative.
        sum.add_value(x);
    }
    let assd = sum.value() / values.len() as f64;
    values.sort_unstable_by(f64::total_cmp);
    SurfaceDistances {
        hd95: percentile_linear(values, 0.95),
        assd,
    }
}

/// The surface of a row-major mask: its pixels with a 4-neighbour outside
/// the mask or outside the image.
fn surface_into(mask: &[bool], rows: usize, cols: usize, out: &mut Vec<bool>) {
    out.clear();
    out.resize(rows * cols, false);
    for r in 0..rows {
        for c in 0..cols {
            let i = r * cols + c;
            out[i] = mask[i]
                && (r == 0
                    || c == 0
                    || r + 1 == rows
                    || c + 1 == cols
                    || !mask[i - 1]
                    || !mask[i + 1]
                    || !mask[i - cols]
                    || !mask[i + cols]);
        }
    }
}

/// The nearest feature of every pixel under the metric
/// `√((Δr·sy)² + (Δc·sx)²)`: Felzenszwalb & Huttenlocher's two passes
/// (nearest feature row within each column, then the lower envelope of the
/// parabolas `c ↦ f(j) + ((c − j)·sx)²` along each row) in floating point.
/// `features` must hold at least one `true`.
fn weighted_nearest(
    features: &[bool],
    rows: usize,
    cols: usize,
    sy: f64,
    sx: f64,
    column: &mut Vec<(f64, u32)>,
) -> Vec<(u32, u32)> {
    // Column pass: (squared weighted row distance, nearest row) per pixel.
    column.clear();
    column.resize(rows * cols, (f64::INFINITY, 0));
    for c in 0..cols {
        let mut last: Option<usize> = None;
        for r in 0..rows {
            if features[r * cols + c] {
                last = Some(r);
            }
            if let Some(f) = last {
                let d = (r - f) as f64 * sy;
                column[r * cols + c] = (d * d, f as u32);
            }
        }
        last = None;
        for r in (0..rows).rev() {
            if features[r * cols + c] {
                last = Some(r);
            }
            if let Some(f) = last {
                let d = (f - r) as f64 * sy;
                if d * d < column[r * cols + c].0 {
                    column[r * cols + c] = (d * d, f as u32);
                }
            }
        }
    }
    let mut near = vec![(0u32, 0u32); rows * cols];
    let (mut v, mut z) = (Vec::with_capacity(cols), Vec::with_capacity(cols + 1));
    let s2 = sx * sx;
    for r in 0..rows {
        let f = |j: usize| column[r * cols + j].0;
        v.clear();
        z.clear();
        for q in (0..cols).filter(|&q| f(q).is_finite()) {
            let key = |j: usize| f(j) + s2 * (j * j) as f64;
            let mut s = f64::NEG_INFINITY;
            while let Some(&top) = v.last() {
                s = (key(q) - key(top)) / (2.0 * s2 * (q - top) as f64);
                if s <= *z.last().unwrap_or(&f64::NEG_INFINITY) {
                    v.pop();
                    z.pop();
                    s = f64::NEG_INFINITY;
                } else {
                    break;
                }
            }
            v.push(q);
            z.push(s);
        }
        // v[k] holds on [z[k], z[k+1]).
        let mut k = 0;
        for c in 0..cols {
            while k + 1 < v.len() && z[k + 1] < c as f64 {
                k += 1;
            }
            let j = v[k];
            near[r * cols + c] = (column[r * cols + j].1, j as u32);
        }
    }
    near
}

/// NumPy's `percentile(values, 100·q)` with its default linear method on
/// sorted `values` (index `(n−1)·q`, NumPy's two-sided interpolation).
fn percentile_linear(sorted: &[f64], q: f64) -> f64 {
    let n = sorted.len();
    let at = (n - 1) as f64 * q;
    let below = at.floor();
    let (i, j) = if at >= (n - 1) as f64 {
        (n - 1, n - 1)
    } else {
        (below as usize, below as usize + 1)
    };
    let gamma = at - i as f64;
    let (a, b) = (sorted[i], sorted[j]);
    let diff = b - a;
    if gamma >= 0.5 {
        b - diff * (1.0 - gamma)
    } else {
        a + diff * gamma
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use ndarray::Array2;
    use proptest::prelude::*;

    /// Brute force: every directed distance by trying every surface pixel.
    fn naive(pred: &Array2<bool>, gt: &Array2<bool>, sp: [f64; 2]) -> Option<(Vec<f64>, f64)> {
        let surface = |m: &Array2<bool>| {
            let (h, w) = m.dim();
            let mut s = Vec::new();
            for ((r, c), &v) in m.indexed_iter() {
                let out = |dr: i64, dc: i64| {
                    let (rr, cc) = (r as i64 + dr, c as i64 + dc);
                    rr < 0
                        || cc < 0
                        || rr >= h as i64
                        || cc >= w as i64
                        || !m[[rr as usize, cc as usize]]
                };
                if v && (out(-1, 0) || out(1, 0) || out(0, -1) || out(0, 1)) {
                    s.push((r as f64, c as f64));
                }
            }
            s
        };
        let (sp_, sg) = (surface(pred), surface(gt));
        if sp_.is_empty() || sg.is_empty() {
            return None;
        }
        let dir = |a: &[(f64, f64)], b: &[(f64, f64)]| -> Vec<f64> {
            a.iter()
                .map(|&(r, c)| {
                    b.iter()
                        .map(|&(rr, cc)| {
                            let (dy, dx) = ((r - rr) * sp[0], (c - cc) * sp[1]);
                            (dy * dy + dx * dx).sqrt()
                        })
                        .fold(f64::INFINITY, f64::min)
                })
                .collect()
        };
        let mut all = dir(&sp_, &sg);
        all.extend(dir(&sg, &sp_));
        let mean = all.iter().sum::<f64>() / all.len() as f64;
        all.sort_by(f64::total_cmp);
        Some((all, mean))
    }

    fn mask(r: usize, c: usize) -> impl Strategy<Value = Array2<bool>> {
        proptest::collection::vec(proptest::bool::weighted(0.3), r * c)
            .prop_map(move |v| Array2::from_shape_vec((r, c), v).unwrap())
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(800))]

        #[test]
        fn distances_equal_brute_force(
            (p, g) in (1usize..10, 1usize..10).prop_flat_map(|(r, c)| (mask(r, c), mask(r, c))),
            sp in prop_oneof![Just(None), Just(Some([0.5, 2.0])), Just(Some([1.5, 0.3]))],
        ) {
            let got = surface_distances(p.view(), g.view(), sp);
            let want = naive(&p, &g, sp.unwrap_or([1.0, 1.0]));
            prop_assert_eq!(got.is_some(), want.is_some());
            if let (Some(got), Some((all, mean))) = (got, want) {
                prop_assert!((got.assd - mean).abs() <= 1e-12 * mean.max(1.0));
                prop_assert_eq!(got.hd95, percentile_linear(&all, 0.95));
            }
        }
    }

    #[test]
    fn percentile_interpolates_like_numpy() {
        // np.percentile([0, 1, 2, 10], 95) = 8.8 (index 2.85).
        let p = percentile_linear(&[0.0, 1.0, 2.0, 10.0], 0.95);
        assert!((p - 8.8).abs() < 1e-12);
        assert_eq!(percentile_linear(&[3.0], 0.95), 3.0);
        assert_eq!(
            percentile_linear(&[1.0, 2.0], 0.95),
            2.0 - 1.0 * (1.0 - 0.95)
        );
    }
}
