//! The boundary F-score as DAVIS computes it (`davis2017-evaluation`,
//! `davis2017/metrics.py`, `f_measure`; Perazzi et al., CVPR 2016): one-pixel
//! boundary maps (`seg2bmap`), a boundary pixel matched when the other
//! map has a pixel within the tolerance (dilation by a disk), then
//! precision, recall and F (docs/metrics.md §9).

use ndarray::ArrayView2;

use crate::metrics::DistanceTransform;

/// The tolerance of the boundary match.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum BfTolerance {
    /// `ceil(fraction · √(H² + W²))` pixels (DAVIS's default 0.008).
    Fraction(f64),
    /// A fixed radius in pixels.
    Pixels(u32),
}

impl Default for BfTolerance {
    fn default() -> Self {
        BfTolerance::Fraction(0.008)
    }
}

impl BfTolerance {
    /// The disk radius for an image of `rows × cols` pixels: DAVIS's
    /// `np.ceil(bound_th * np.linalg.norm(shape))` (saturating).
    ///
    /// ```
    /// use affmetrics::metrics::BfTolerance;
    /// // 480×854 (DAVIS): 0.008 · 979.7 = 7.84 → 8.
    /// assert_eq!(BfTolerance::Fraction(0.008).radius(480, 854), 8);
    /// assert_eq!(BfTolerance::Pixels(3).radius(480, 854), 3);
    /// ```
    pub fn radius(self, rows: usize, cols: usize) -> u64 {
        match self {
            BfTolerance::Fraction(f) => {
                let (h, w) = (rows as f64, cols as f64);
                (f * (h * h + w * w).sqrt()).ceil() as u64
            }
            BfTolerance::Pixels(p) => u64::from(p),
        }
    }
}

/// DAVIS's `seg2bmap` of a row-major `rows × cols` mask: a pixel is on the
/// boundary when it differs from its east, south or south-east neighbour;
/// on the last row only the east neighbour counts, on the last column only
/// the south one, and the last pixel never is.
pub(crate) fn seg2bmap_into(seg: &[bool], rows: usize, cols: usize, out: &mut Vec<bool>) {
    out.clear();
    out.resize(rows * cols, false);
    for r in 0..rows {
        let last_row = r + 1 == rows;
        for c in 0..cols {
            let i = r * cols + c;
            let v = seg[i];
            out[i] = match (last_row, c + 1 == cols) {
                (true, true) => false,
                (true, false) => v != seg[i + 1],
                (false, true) => v != seg[i + cols],
                (false, false) => v != seg[i + 1] || v != seg[i + cols] || v != seg[i + cols + 1],
            };
        }
    }
}

/// The boundary F-score of `pred` against `gt` with disk radius `radius`,
/// as DAVIS's `f_measure` (no void pixels): both boundaries empty gives 1,
/// one empty gives 0.
///
/// ```
/// use ndarray::array;
/// use affmetrics::metrics::boundary_f;
///
/// let gt = array![[true, true, false, false],
///                 [true, true, false, false],
///                 [false, false, false, false]];
/// // The same square one column to the right: every boundary pixel has
/// // one within 1 pixel.
/// let pred = array![[false, true, true, false],
///                   [false, true, true, false],
///                   [false, false, false, false]];
/// assert_eq!(boundary_f(pred.view(), gt.view(), 1), 1.0);
/// assert!(boundary_f(pred.view(), gt.view(), 0) < 1.0);
/// ```
pub fn boundary_f(pred: ArrayView2<bool>, gt: ArrayView2<bool>, radius: u64) -> f64 {
    assert_eq!(pred.dim(), gt.dim(), "masks differ in size");
    let (rows, cols) = gt.dim();
    let p: Vec<bool> = pred.iter().copied().collect();
    let g: Vec<bool> = gt.iter().copied().collect();
    BfScratch::default().f_measure(&p, &g, rows, cols, radius)
}

/// DAVIS's F from the boundary pixel counts `[prediction, annotation]` and
/// how many of each are matched: both boundaries empty gives 1, one empty 0.
pub(crate) fn f_of_counts(pixels: [u64; 2], matched: [u64; 2]) -> f64 {
    let (precision, recall) = match pixels {
        [0, 0] => (1.0, 1.0),
        [0, _] => (1.0, 0.0),
        [_, 0] => (0.0, 1.0),
        [n_fg, n_gt] => (
            matched[0] as f64 / n_fg as f64,
            matched[1] as f64 / n_gt as f64,
        ),
    };
    if precision + recall == 0.0 {
        0.0
    } else {
        2.0 * precision * recall / (precision + recall)
    }
}

/// Reusable buffers of the boundary F-score.
#[derive(Debug, Clone, Default)]
pub(crate) struct BfScratch {
    fg: Vec<bool>,
    gt: Vec<bool>,
    dt: DistanceTransform,
}

impl BfScratch {
    /// [`boundary_f`] of two row-major masks.
    pub(crate) fn f_measure(
        &mut self,
        pred: &[bool],
        gt: &[bool],
        rows: usize,
        cols: usize,
        radius: u64,
    ) -> f64 {
        let mut fb = std::mem::take(&mut self.fg);
        let mut gb = std::mem::take(&mut self.gt);
        seg2bmap_into(pred, rows, cols, &mut fb);
        seg2bmap_into(gt, rows, cols, &mut gb);
        let n_fg = fb.iter().filter(|&&v| v).count() as u64;
        let n_gt = gb.iter().filter(|&&v| v).count() as u64;
        let matches = (n_fg > 0 && n_gt > 0).then(|| {
            let fg_match = self.matched(&fb, &gb, rows, cols, radius);
            let gt_match = self.matched(&gb, &fb, rows, cols, radius);
            [fg_match, gt_match]
        });
        self.fg = fb;
        self.gt = gb;
        f_of_counts([n_fg, n_gt], matches.unwrap_or_default())
    }

    /// The pixels of `from` within Euclidean distance `radius` of a pixel
    /// of `to` (the disk `x² + y² ≤ r²` of `skimage.morphology.disk`);
    /// `to` is not empty.
    fn matched(
        &mut self,
        from: &[bool],
        to: &[bool],
        rows: usize,
        cols: usize,
        radius: u64,
    ) -> u64 {
        // `to` is rows × cols by construction.
        let _ = self.dt.compute_slice(to, rows, cols);
        let r2 = radius.saturating_mul(radius);
        let mut n = 0;
        for (i, _) in from.iter().enumerate().filter(|(_, v)| **v) {
            n += u64::from(self.dt.squared_distance(i / cols, i % cols) <= r2);
        }
        n
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use ndarray::Array2;
    use proptest::prelude::*;

    /// DAVIS literally: seg2bmap by shifted copies, dilation by the disk
    /// with zeros beyond the image, sums.
    fn naive(pred: &Array2<bool>, gt: &Array2<bool>, r: i64) -> f64 {
        let bmap = |seg: &Array2<bool>| {
            let (h, w) = seg.dim();
            let at = |r: usize, c: usize| if r < h && c < w { seg[[r, c]] } else { false };
            let mut b = Array2::from_shape_fn((h, w), |(r, c)| {
                let v = seg[[r, c]];
                (v ^ at(r, c + 1)) | (v ^ at(r + 1, c)) | (v ^ at(r + 1, c + 1))
            });
            for c in 0..w {
                b[[h - 1, c]] = seg[[h - 1, c]] ^ at(h - 1, c + 1);
            }
            for r in 0..h {
                b[[r, w - 1]] = seg[[r, w - 1]] ^ at(r + 1, w - 1);
            }
            b[[h - 1, w - 1]] = false;
            b
        };
        let dil = |b: &Array2<bool>| {
            let (h, w) = b.dim();
            Array2::from_shape_fn((h, w), |(y, x)| {
                (-r..=r).any(|dy| {
                    (-r..=r).any(|dx| {
                        let (yy, xx) = (y as i64 + dy, x as i64 + dx);
                        dx * dx + dy * dy <= r * r
                            && yy >= 0
                            && xx >= 0
                            && yy < h as i64
                            && xx < w as i64
                            && b[[yy as usize, xx as usize]]
                    })
                })
            })
        };
        let (fb, gb) = (bmap(pred), bmap(gt));
        let (fd, gd) = (dil(&fb), dil(&gb));
        let n_fg = fb.iter().filter(|&&v| v).count() as f64;
        let n_gt = gb.iter().filter(|&&v| v).count() as f64;
        let gm = ndarray::Zip::from(&gb)
            .and(&fd)
            .map_collect(|&a, &b| a && b);
        let fm = ndarray::Zip::from(&fb)
            .and(&gd)
            .map_collect(|&a, &b| a && b);
        let (p, rc) = match (n_fg == 0.0, n_gt == 0.0) {
            (true, false) => (1.0, 0.0),
            (false, true) => (0.0, 1.0),
            (true, true) => (1.0, 1.0),
            _ => (
                fm.iter().filter(|&&v| v).count() as f64 / n_fg,
                gm.iter().filter(|&&v| v).count() as f64 / n_gt,
            ),
        };
        if p + rc == 0.0 {
            0.0
        } else {
            2.0 * p * rc / (p + rc)
        }
    }

    fn mask(r: usize, c: usize) -> impl Strategy<Value = Array2<bool>> {
        proptest::collection::vec(proptest::bool::weighted(0.4), r * c)
            .prop_map(move |v| Array2::from_shape_vec((r, c), v).unwrap())
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(800))]

        #[test]
        fn f_equals_the_literal_dilation(
            (p, g) in (1usize..10, 1usize..10).prop_flat_map(|(r, c)| (mask(r, c), mask(r, c))),
            radius in 0u64..4,
        ) {
            prop_assert_eq!(boundary_f(p.view(), g.view(), radius), naive(&p, &g, radius as i64));
        }
    }
}
