//! The boundary band of a mask as the official `boundary-iou-api` computes
//! it (`mask_to_boundary`: the mask minus its erosion by a 3×3 square
//! repeated `d` times, the image padded by one pixel of zeros), computed as
//! a chessboard distance: a mask pixel is in the band exactly when a
//! non-mask pixel or the padding lies within chessboard distance `d` of it.
//!
//! Why they agree: eroding `d` times by a 3×3 square erodes once by the
//! `(2d+1)×(2d+1)` square, so a pixel survives the erosion exactly when
//! every pixel within chessboard distance `d` (the padding included) is in
//! the mask. The property test below holds the distance form against the
//! literal repeated erosion.
//!
//! One distance map serves every class of a label mask: for a pixel of
//! label `c` the nearest pixel of another label (or the padding) is the
//! nearest non-mask pixel of class `c`'s mask.

use ndarray::{Array2, ArrayView2};

#[cfg(test)]
use super::sums::BoundaryCounts;
#[cfg(test)]
use crate::metrics::{Label, Slots};

/// Larger than any distance in an image (rows and columns are far below it).
const FAR: u32 = u32::MAX / 2;

/// How wide the boundary band is.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum BoundaryWidth {
    /// `d = max(1, round(ratio · √(H² + W²)))`, rounding half to even as
    /// Python's `round` does (`--boundary-ratio`; the paper's default 0.02).
    Ratio(f64),
    /// A fixed `d` in pixels (`--boundary-px`).
    Pixels(u32),
}

impl Default for BoundaryWidth {
    fn default() -> Self {
        BoundaryWidth::Ratio(0.02)
    }
}

impl BoundaryWidth {
    /// The band width `d` of an image of `rows × cols` pixels.
    pub fn pixels(self, rows: usize, cols: usize) -> usize {
        match self {
            BoundaryWidth::Ratio(r) => boundary_width(rows, cols, r),
            BoundaryWidth::Pixels(d) => d as usize,
        }
    }
}

/// The band width `d = max(1, int(round(ratio · √(H² + W²))))` of
/// `mask_to_boundary` for an image of `rows × cols` pixels: the diagonal in
/// `f64` as NumPy computes it, ties rounded to even like Python's `round`.
/// A non-finite or huge product saturates.
///
/// ```
/// use affmetrics::metrics::boundary_width;
/// // 640×480: 0.02 · 800 = 16.
/// assert_eq!(boundary_width(480, 640, 0.02), 16);
/// // 3×4: 0.5 · 5 = 2.5 rounds to 2 (half to even), 0.7 · 5 = 3.5 to 4.
/// assert_eq!(boundary_width(3, 4, 0.5), 2);
/// assert_eq!(boundary_width(3, 4, 0.7), 4);
/// // Never below one pixel.
/// assert_eq!(boundary_width(3, 4, 0.0), 1);
/// ```
pub fn boundary_width(rows: usize, cols: usize, ratio: f64) -> usize {
    let (h, w) = (rows as f64, cols as f64);
    let d = (ratio * (h * h + w * w).sqrt()).round_ties_even();
    // `as` saturates (NaN gives 0), then the floor of one pixel.
    (d as usize).max(1)
}

/// Chessboard distance from every pixel to the nearest pixel of another
/// label, or to the one-pixel frame around the image (so a pixel on the
/// border is at distance 1). Two raster passes of the 3×3 chamfer mask with
/// unit weights, exact for the chessboard metric (Rosenfeld & Pfaltz,
/// "Sequential operations in digital picture processing", J. ACM 13, 1966),
/// started from the pixels that touch another label or the frame (value 1).
///
/// ```
/// use ndarray::array;
/// use affmetrics::metrics::edge_distance;
///
/// let labels = array![[0, 0, 0, 0, 0],
///                     [0, 0, 0, 0, 0],
///                     [0, 0, 0, 0, 0],
///                     [0, 0, 0, 0, 7]];
/// assert_eq!(edge_distance(labels.view()), array![[1, 1, 1, 1, 1],
///                                                 [1, 2, 2, 2, 1],
///                                                 [1, 2, 2, 1, 1],
///                                                 [1, 1, 1, 1, 1]]);
/// ```
pub fn edge_distance<T: Copy + PartialEq>(labels: ArrayView2<T>) -> Array2<u32> {
    let mut out = Vec::new();
    let (rows, cols) = labels.dim();
    edge_distance_into(&contiguous(labels), rows, cols, &mut out);
    Array2::from_shape_vec((rows, cols), out).unwrap_or_else(|_| Array2::zeros((rows, cols)))
}

/// [`edge_distance`] of a row-major `rows × cols` slice into `out`.
fn edge_distance_into<T: Copy + PartialEq>(
    labels: &[T],
    rows: usize,
    cols: usize,
    out: &mut Vec<u32>,
) {
    out.clear();
    out.resize(rows * cols, FAR);
    if rows == 0 || cols == 0 {
        return;
    }
    mark_seeds(labels, rows, cols, out);
    // Every border pixel is a seed (value 1), so only interior pixels
    // change and their eight neighbours always exist.
    for r in 1..rows.saturating_sub(1) {
        for c in 1..cols - 1 {
            let i = r * cols + c;
            let up = i - cols;
            let near = out[i - 1].min(out[up - 1]).min(out[up]).min(out[up + 1]);
            out[i] = out[i].min(near + 1);
        }
    }
    for r in (1..rows.saturating_sub(1)).rev() {
        for c in (1..cols - 1).rev() {
            let i = r * cols + c;
            let down = i + cols;
            let near = out[i + 1]
                .min(out[down - 1])
                .min(out[down])
                .min(out[down + 1]);
            out[i] = out[i].min(near + 1);
        }
    }
}

/// Sets to 1 every pixel on the border or with an 8-neighbour of another
/// label (each adjacent pair compared once).
fn mark_seeds<T: Copy + PartialEq>(labels: &[T], rows: usize, cols: usize, out: &mut [u32]) {
    out[..cols].fill(1);
    out[(rows - 1) * cols..].fill(1);
    for r in 0..rows {
        out[r * cols] = 1;
        out[r * cols + cols - 1] = 1;
    }
    for r in 0..rows {
        let row = &labels[r * cols..(r + 1) * cols];
        for c in 0..cols - 1 {
            if row[c] != row[c + 1] {
                out[r * cols + c] = 1;
                out[r * cols + c + 1] = 1;
            }
        }
        if r + 1 == rows {
            break;
        }
        let next = &labels[(r + 1) * cols..(r + 2) * cols];
        for c in 0..cols {
            let v = row[c];
            if v != next[c] {
                out[r * cols + c] = 1;
                out[(r + 1) * cols + c] = 1;
            }
            if c + 1 < cols && v != next[c + 1] {
                out[r * cols + c] = 1;
                out[(r + 1) * cols + c + 1] = 1;
            }
            if c > 0 && v != next[c - 1] {
                out[r * cols + c] = 1;
                out[(r + 1) * cols + c - 1] = 1;
            }
        }
    }
}

/// The boundary band of a binary mask as `mask_to_boundary` defines it:
/// the mask pixels within chessboard distance `d` of a non-mask pixel or of
/// the image border (the border counts as outside).
///
/// ```
/// use ndarray::array;
/// use affmetrics::metrics::mask_boundary;
///
/// let m = array![[false, true, true, true, true],
///                [false, true, true, true, true],
///                [false, true, true, true, true],
///                [false, true, true, true, true]];
/// // d = 1: the interior 2×2 block (rows 1–2, columns 2–3) survives.
/// let b = mask_boundary(m.view(), 1);
/// assert_eq!(b, array![[false, true, true,  true,  true],
///                      [false, true, false, false, true],
///                      [false, true, false, false, true],
///                      [false, true, true,  true,  true]]);
/// // d = 2 takes the whole mask.
/// assert_eq!(mask_boundary(m.view(), 2), m);
/// ```
pub fn mask_boundary(mask: ArrayView2<bool>, d: usize) -> Array2<bool> {
    let dist = edge_distance(mask);
    ndarray::Zip::from(&mask)
        .and(&dist)
        .map_collect(|&m, &t| m && t as usize <= d)
}

#[cfg(test)]
/// Marks in `out` the pixels within chessboard distance `d` of another
/// label or of the frame, i.e. [`edge_distance`] `≤ d`, by separable
/// passes instead of the sequential chamfer: `edge_distance = 1 +` the
/// chessboard distance to the seeds (the pixels next to another label or
/// the frame), and a pixel is within `reach = d − 1` of a seed exactly when
/// some row within `reach` of it has a seed within `reach` columns; so one
/// pass along the rows finds each pixel's nearest seed column, and one
/// down and one up the columns (independent per column, so they vectorise)
/// dilate by `reach`.
fn band_into<T: Copy + PartialEq>(
    labels: &[T],
    rows: usize,
    cols: usize,
    d: u32,
    buf: &mut BandBuffers,
    out: &mut Vec<bool>,
) {
    out.clear();
    out.resize(rows * cols, false);
    if rows == 0 || cols == 0 {
        return;
    }
    let BandBuffers { seeds, near, since } = buf;
    seeds.clear();
    seeds.resize(rows * cols, FAR);
    mark_seeds(labels, rows, cols, seeds);
    let reach = d.saturating_sub(1);
    near.clear();
    near.resize(rows * cols, FAR);
    for r in 0..rows {
        let (s, h) = (
            &seeds[r * cols..(r + 1) * cols],
            &mut near[r * cols..(r + 1) * cols],
        );
        let mut last = FAR;
        for c in 0..cols {
            last = if s[c] == 1 { 0 } else { last.saturating_add(1) };
            h[c] = last;
        }
        last = FAR;
        for c in (0..cols).rev() {
            last = if s[c] == 1 { 0 } else { last.saturating_add(1) };
            h[c] = h[c].min(last);
        }
    }
    since.clear();
    since.resize(cols, FAR);
    for r in 0..rows {
        let (h, o) = (
            &near[r * cols..(r + 1) * cols],
            &mut out[r * cols..(r + 1) * cols],
        );
        for c in 0..cols {
            since[c] = if h[c] <= reach {
                0
            } else {
                since[c].saturating_add(1)
            };
            o[c] = since[c] <= reach;
        }
    }
    since.fill(FAR);
    for r in (0..rows).rev() {
        let (h, o) = (
            &near[r * cols..(r + 1) * cols],
            &mut out[r * cols..(r + 1) * cols],
        );
        for c in 0..cols {
            since[c] = if h[c] <= reach {
                0
            } else {
                since[c].saturating_add(1)
            };
            o[c] |= since[c] <= reach;
        }
    }
}

#[cfg(test)]
/// The buffers of [`band_into`].
#[derive(Debug, Clone, Default)]
struct BandBuffers {
    seeds: Vec<u32>,
    near: Vec<u32>,
    since: Vec<u32>,
}

#[cfg(test)]
/// Per-thread buffers of [`boundary_counts`].
#[derive(Debug, Clone, Default)]
pub(super) struct BoundaryScratch {
    gt: Vec<bool>,
    pred: Vec<bool>,
    buf: BandBuffers,
}

#[cfg(test)]
/// Adds one pair's per-class Boundary IoU counts to `out` (one entry per
/// class): `I_c = |B(G_c) ∩ B(P_c)|`, `U_c = |B(G_c) ∪ B(P_c)|` over the
/// pixels not annotated with the ignore id, with bands of width `d`. The
/// ids must have passed the validating pass (every id a class or the
/// ignore id); a predicted ignore id belongs to no class.
pub(super) fn boundary_counts<L: Label>(
    pred: ArrayView2<L>,
    gt: ArrayView2<L>,
    slots: &Slots,
    d: usize,
    scratch: &mut BoundaryScratch,
    out: &mut [BoundaryCounts],
) {
    let (rows, cols) = gt.dim();
    let d = u32::try_from(d).unwrap_or(u32::MAX);
    let n = slots.classes();
    let BoundaryScratch {
        gt: bg,
        pred: bp,
        buf,
    } = scratch;
    let g = contiguous(gt);
    band_into(&g, rows, cols, d, buf, bg);
    let p = contiguous(pred);
    band_into(&p, rows, cols, d, buf, bp);
    for (((&gl, &pl), &tg), &tp) in g.iter().zip(p.iter()).zip(bg.iter()).zip(bp.iter()) {
        if slots.is_ignore(gl) {
            continue;
        }
        let (gc, pc) = (gl.id(), pl.id());
        let in_g = tg && gc < n;
        let in_p = tp && pc < n;
        if in_g && in_p && gc == pc {
            out[gc].intersection += 1;
            out[gc].union += 1;
            continue;
        }
        if in_g {
            out[gc].union += 1;
        }
        if in_p {
            out[pc].union += 1;
        }
    }
}

/// The labels of `v` in row-major order, borrowed when already contiguous.
pub(super) fn contiguous<T: Copy>(v: ArrayView2<'_, T>) -> std::borrow::Cow<'_, [T]> {
    match v.to_slice() {
        Some(s) => std::borrow::Cow::Borrowed(s),
        None => std::borrow::Cow::Owned(v.iter().copied().collect()),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    /// `mask_to_boundary` literally: pad with one pixel of zeros, erode `d`
    /// times by a 3×3 square (cells beyond the padded frame do not erode,
    /// as OpenCV's default border for erosion), crop, subtract.
    fn naive_boundary(mask: &Array2<bool>, d: usize) -> Array2<bool> {
        let (h, w) = mask.dim();
        let mut m = Array2::from_elem((h + 2, w + 2), false);
        for ((r, c), &v) in mask.indexed_iter() {
            m[[r + 1, c + 1]] = v;
        }
        for _ in 0..d {
            let prev = m.clone();
            for r in 0..h + 2 {
                for c in 0..w + 2 {
                    let mut all = true;
                    for dr in -1i64..=1 {
                        for dc in -1i64..=1 {
                            let (rr, cc) = (r as i64 + dr, c as i64 + dc);
                            if rr >= 0 && cc >= 0 && rr < h as i64 + 2 && cc < w as i64 + 2 {
                                all &= prev[[rr as usize, cc as usize]];
                            }
                        }
                    }
                    m[[r, c]] = all;
                }
            }
        }
        Array2::from_shape_fn((h, w), |(r, c)| mask[[r, c]] && !m[[r + 1, c + 1]])
    }

    fn labels_strategy() -> impl Strategy<Value = Array2<u8>> {
        (1usize..12, 1usize..12).prop_flat_map(|(r, c)| {
            proptest::collection::vec(0u8..3, r * c)
                .prop_map(move |v| Array2::from_shape_vec((r, c), v).unwrap())
        })
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(1500))]

        /// The chessboard-distance band equals the repeated 3×3 erosion of
        /// every class mask, for every width.
        #[test]
        fn distance_band_is_the_repeated_erosion(labels in labels_strategy(), d in 1usize..7) {
            let dist = edge_distance(labels.view());
            let mut band = Vec::new();
            let (r, c) = labels.dim();
            band_into(labels.as_slice().unwrap(), r, c, d as u32, &mut BandBuffers::default(), &mut band);
            for (i, (&t, &b)) in dist.iter().zip(&band).enumerate() {
                prop_assert_eq!(t as usize <= d, b, "pixel {}", i);
            }
            for class in 0u8..3 {
                let mask = labels.mapv(|l| l == class);
                let fast = Array2::from_shape_fn(labels.dim(), |p| mask[p] && dist[p] as usize <= d);
                prop_assert_eq!(&fast, &naive_boundary(&mask, d));
                prop_assert_eq!(mask_boundary(mask.view(), d), naive_boundary(&mask, d));
            }
        }

        /// The counts are the band sizes of the class masks, ignore pixels
        /// dropped after the bands are computed.
        #[test]
        fn counts_are_band_intersections_and_unions(
            (gt, pred) in labels_strategy().prop_flat_map(|g| {
                let dim = g.dim();
                (Just(g), proptest::collection::vec(0u8..3, dim.0 * dim.1)
                    .prop_map(move |v| Array2::from_shape_vec(dim, v).unwrap()))
            }),
            d in 1usize..5,
        ) {
            // Id 2 is the ignore id in the annotation; classes 0 and 1.
            let slots = Slots::new(2, Some(2));
            let mut out = vec![BoundaryCounts::default(); 2];
            boundary_counts(pred.view(), gt.view(), &slots, d, &mut BoundaryScratch::default(), &mut out);
            for class in 0u8..2 {
                let bg = naive_boundary(&gt.mapv(|l| l == class), d);
                let bp = naive_boundary(&pred.mapv(|l| l == class), d);
                let (mut i, mut u) = (0, 0);
                for (p, &g) in gt.indexed_iter() {
                    if g == 2 {
                        continue;
                    }
                    i += u64::from(bg[p] && bp[p]);
                    u += u64::from(bg[p] || bp[p]);
                }
                prop_assert_eq!(out[class as usize], BoundaryCounts { intersection: i, union: u });
            }
        }
    }

    #[test]
    fn transposed_views_are_read_in_their_own_order() {
        let a = ndarray::array![[0u8, 0, 1], [0, 0, 0]];
        let t = a.t();
        assert_eq!(edge_distance(t), edge_distance(t.to_owned().view()));
    }
}
