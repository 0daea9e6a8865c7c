//! Weighted F-measure of a soft map over the whole image, with the crate's
//! exact distance transform and separable Gaussian filter.
//!
//! `EA = Et ∗ K` is read only at annotation pixels, so it is filtered on
//! the annotation's bounding box widened by the kernel radius (clipped to
//! the image): every annotation pixel's taps lie in that window or outside
//! the image, where both skip them, so each `EA` value is the whole-image
//! one bit for bit (the argument of the label-mask crop in
//! `metrics::fbeta`).

use ndarray::ArrayView2;

use super::kernels::{Lanes, Sum, contiguous};
use crate::metrics::{BoxColumns, FbetaParams, FbetaResult, GaussianFilter, MeasureError};

/// Reusable buffers of [`weighted_fmeasure`]: keep one per thread.
#[derive(Debug, Clone, Default)]
pub struct WfmScratch {
    dt: BoxColumns,
    filter: Option<GaussianFilter>,
    /// `E = |Ŷ − Y|`, row-major (maps measured pixel by pixel).
    e: Vec<f64>,
    et: Vec<f64>,
    ea: Vec<f64>,
    /// One row's runs of pixels with the same nearest annotation pixel.
    runs: Vec<(u32, u32)>,
    /// One row's importances `B` and terms of `FPw`.
    bs: Vec<f64>,
    terms: Vec<f64>,
}

/// Where [`from_errors`] reads `E = |Ŷ − Y|`.
pub(super) trait Errors {
    /// `E` at pixel `i` (row-major), whose annotation is `y`.
    fn at(&self, i: usize, y: bool) -> f64;

    /// For the pixels `start..start + gt.len()`: `out[j] = E·b[j]` where
    /// `gt[j]` is background, `+0` on the annotation (slices of one length).
    fn background_terms(&self, start: usize, gt: &[bool], b: &[f64], out: &mut [f64]);
}

/// `E` of every pixel, row-major.
struct Dense<'a>(&'a [f64]);

impl Errors for Dense<'_> {
    #[inline]
    fn at(&self, i: usize, _y: bool) -> f64 {
        self.0[i]
    }

    // Not inlined: alone, the loop keeps its slices in registers.
    #[inline(never)]
    fn background_terms(&self, start: usize, gt: &[bool], b: &[f64], out: &mut [f64]) {
        let e = &self.0[start..start + gt.len()];
        for (((t, &e), &y), &b) in out.iter_mut().zip(e).zip(gt).zip(b) {
            // E·1 is E and E·0 is +0 (E ≥ 0): a select without a branch.
            *t = e * f64::from(u8::from(!y)) * b;
        }
    }
}

/// Rows and columns of offsets whose importance is tabulated.
const TABLE_SIDE: usize = 1024;

/// `B = 2 − exp(α·√(dr² + dc²))`, `α = ln(0.5)/5`: the importance of a
/// pixel `(dr, dc)` away from its nearest annotation pixel.
fn importance_of(dr: usize, dc: usize) -> f64 {
    let alpha = 0.5f64.ln() / 5.0;
    let d2 = dr * dr + dc * dc;
    2.0 - (alpha * (d2 as f64).sqrt()).exp()
}

/// The rows `dr < min(rows, TABLE_SIDE)` of a table of [`importance_of`]
/// made once per process, each row when first needed (the table holds what
/// the function returns). Along an image row the offsets of neighbouring
/// pixels are neighbouring entries, where a table by `d²` would be read
/// about `2·dc` entries apart.
fn importance_rows(rows: usize) -> Vec<&'static [f64]> {
    static ROWS: [std::sync::OnceLock<Box<[f64]>>; TABLE_SIDE] =
        [const { std::sync::OnceLock::new() }; TABLE_SIDE];
    ROWS.iter()
        .take(rows)
        .enumerate()
        .map(|(dr, row)| {
            &**row.get_or_init(|| (0..TABLE_SIDE).map(|dc| importance_of(dr, dc)).collect())
        })
        .collect()
}

/// The weighted F-measure (Margolin, Zelnik-Manor, Tal, CVPR 2014) of a map
/// `pred` in `[0, 1]` against `gt`, as [`weighted_fbeta`](crate::metrics::weighted_fbeta)
/// defines it (docs/metrics.md §2), computed over the whole image with the
/// separable 7×7 filter (equal to the direct convolution within a few ulps)
/// and compensated sums in row-major order (equal to the exact sums within
/// about one rounding). `None` when `gt` has no pixel.
///
/// `params.beta` is the β of `F = (1+β²)·R·P / (eps + R + β²·P)`:
/// PySODMetrics' `WeightedFmeasure(beta=b)` weighs with `b` where this
/// formula has β², i.e. it equals `beta = √b` here (the same at `b = 1`).
///
/// ```
/// use ndarray::array;
/// use affmetrics::{FbetaParams, metrics::weighted_fbeta};
/// use affmetrics::sod::{WfmScratch, weighted_fmeasure};
/// let gt = array![[false, true, true, false], [false, true, false, false]];
/// let pred = array![[0.1, 0.9, 0.6, 0.0], [0.3, 0.8, 0.2, 0.0]];
/// let p = FbetaParams::default();
/// let fast = weighted_fmeasure(pred.view(), gt.view(), &p, &mut WfmScratch::default())
///     .unwrap()
///     .unwrap();
/// let reference = weighted_fbeta(gt.view(), pred.view(), &p).unwrap().unwrap();
/// assert!((fast.fbeta - reference.fbeta).abs() < 1e-12);
/// ```
///
/// # Errors
/// [`MeasureError::SizeMismatch`] when the shapes differ;
/// [`MeasureError::Invalid`] for parameters outside their domain (an even
/// kernel size, a bad σ or β). `Ok(None)` when the annotation is empty.
pub fn weighted_fmeasure(
    pred: ArrayView2<f64>,
    gt: ArrayView2<bool>,
    params: &FbetaParams,
    scratch: &mut WfmScratch,
) -> Result<Option<FbetaResult>, MeasureError> {
    if pred.dim() != gt.dim() {
        return Err(MeasureError::SizeMismatch {
            pred: pred.dim(),
            gt: gt.dim(),
        });
    }
    params.check()?;
    let (rows, cols) = gt.dim();
    let s = scratch;
    let gt = contiguous(gt);
    // E = |Ŷ − Y|.
    let mut e = std::mem::take(&mut s.e);
    e.clear();
    e.extend(
        contiguous(pred)
            .iter()
            .zip(gt.iter())
            .map(|(&p, &y)| (p - f64::from(u8::from(y))).abs()),
    );
    let out = from_errors(s, &gt, &Dense(&e), (rows, cols), params);
    s.e = e;
    out
}

/// The rows and columns (inclusive) of the annotation's bounding box, or
/// `None` when it has no pixel.
fn bounding_box(gt: &[bool], cols: usize) -> Option<(usize, usize, usize, usize)> {
    let mut bbox: Option<(usize, usize, usize, usize)> = None;
    for (r, row) in gt.chunks_exact(cols).enumerate() {
        let Some((first, last)) = first_and_last(row) else {
            continue;
        };
        bbox = Some(match bbox {
            None => (r, r, first, last),
            Some((r0, _, c0, c1)) => (r0, r, c0.min(first), c1.max(last)),
        });
    }
    bbox
}

/// The first and last `true` of `row`, looked for a block at a time (a
/// block's OR is one vector operation; most rows hold none).
fn first_and_last(row: &[bool]) -> Option<(usize, usize)> {
    const BLOCK: usize = 32;
    let any = |b: &[bool]| b.iter().fold(false, |a, &y| a | y);
    let first_block = row.chunks(BLOCK).position(any)?;
    let first = first_block * BLOCK + row[first_block * BLOCK..].iter().position(|&y| y)?;
    // `rchunks` aligns its blocks to the end of the row.
    let from_end = row.rchunks(BLOCK).position(any)?;
    let last = row[..row.len() - from_end * BLOCK]
        .iter()
        .rposition(|&y| y)?;
    Some((first, last))
}

/// [`weighted_fmeasure`] of the annotation `gt` (row-major `rows × cols`)
/// with the errors `e`; `params` checked.
///
/// The distance transform's first pass runs on the annotation's bounding
/// box alone (`BoxColumns`: the rows above and below it read its first and
/// last row, the columns beside it hold no annotation pixel). One sweep
/// down the rows finds each pixel's nearest annotation pixel a row at a
/// time (`BoxColumns::nearest_runs_in_row`, as runs of pixels sharing one,
/// from an envelope over the box's columns) and adds the background's `E·B` to `FPw` as it
/// goes, in row-major order over four compensated lanes (`Lanes`); the
/// rows of the filter's window also gather `Et` there. `FNw` is then summed
/// over the annotation's box in row-major order: the terms of the
/// whole-image formula, each once.
pub(super) fn from_errors(
    s: &mut WfmScratch,
    gt: &[bool],
    e: &impl Errors,
    (rows, cols): (usize, usize),
    params: &FbetaParams,
) -> Result<Option<FbetaResult>, MeasureError> {
    let Some((r0, r1, c0, c1)) = bounding_box(gt, cols.max(1)) else {
        return Ok(None);
    };
    if rows >= 1 << 31 || cols >= 1 << 31 {
        return Err(MeasureError::invalid(format!(
            "a {rows} × {cols} map: the distance transform takes sides below 2^31"
        )));
    }
    let sum_y: usize = gt.iter().map(|&y| usize::from(y)).sum();
    s.dt.fill(gt, rows, cols, (r0, r1, c0, c1));
    // The filter's window: the box widened by the kernel radius.
    let radius = params.kernel_size / 2;
    let (wr0, wr1) = (r0.saturating_sub(radius), (r1 + radius).min(rows - 1));
    let (wc0, wc1) = (c0.saturating_sub(radius), (c1 + radius).min(cols - 1));
    let (wrows, wcols) = (wr1 - wr0 + 1, wc1 - wc0 + 1);
    s.et.clear();
    s.et.reserve(wrows * wcols);
    s.terms.resize(cols, 0.0);
    s.bs.resize(cols, 0.0);
    let table = importance_rows(rows);
    let mut fpw = Lanes::default();
    for r in 0..rows {
        s.dt.nearest_runs_in_row(r, &mut s.runs);
        let start = r * cols;
        // The nearest rows of the box's columns c0..=c1.
        let near_rows = s.dt.column_rows(r);
        let in_window = (wr0..=wr1).contains(&r);
        // The row's importances B from the runs, then its terms E·B, then
        // their sum: three simple loops, the compensated sum alone
        // carrying a dependency.
        for (j, &(first, nc)) in s.runs.iter().enumerate() {
            let end = s.runs.get(j + 1).map_or(cols, |&(next, _)| next as usize);
            let (first, nc) = (first as usize, nc as usize);
            let nr = near_rows[nc - c0] as usize;
            let dr = r.abs_diff(nr);
            let row_b = table.get(dr).copied();
            // Left of the nearest column the offsets fall, right of it they rise.
            let mid = nc.clamp(first, end);
            match row_b {
                _ if mid == first => {}
                Some(row) if nc - first < TABLE_SIDE => {
                    let bs = &row[nc + 1 - mid..=nc - first];
                    for (out, &b) in s.bs[first..mid].iter_mut().zip(bs.iter().rev()) {
                        *out = b;
                    }
                }
                _ => {
                    for c in first..mid {
                        s.bs[c] = importance_of(dr, nc - c);
                    }
                }
            }
            match row_b {
                _ if mid == end => {}
                Some(row) if end - nc <= TABLE_SIDE => {
                    s.bs[mid..end].copy_from_slice(&row[mid - nc..end - nc]);
                }
                _ => {
                    for c in mid..end {
                        s.bs[c] = importance_of(dr, c - nc);
                    }
                }
            }
            // Et(x) = E(x) on the annotation, else E at its nearest pixel.
            let (lo, hi) = (first.max(wc0), end.min(wc1 + 1));
            if in_window && lo < hi {
                let et = e.at(nr * cols + nc, true);
                s.et.extend(std::iter::repeat_n(et, hi - lo));
            }
        }
        // An annotation pixel's term is +0, which leaves both parts of the
        // sum as they were (as does E = +0 where the prediction is right):
        // the sum over the background alone, without a branch.
        e.background_terms(start, &gt[start..start + cols], &s.bs, &mut s.terms);
        fpw.add_slice(&s.terms);
    }
    // EA = Et ∗ K on the window.
    let filter = match &mut s.filter {
        Some(f) if f.matches(params.kernel_size, params.sigma) => f,
        slot => slot.insert(GaussianFilter::new(params.kernel_size, params.sigma)?),
    };
    filter.apply(&s.et, wrows, wcols, &mut s.ea)?;
    let mut fnw = Sum::default();
    for r in r0..=r1 {
        let row_gt = &gt[r * cols + c0..=r * cols + c1];
        let row_ea = &s.ea[(r - wr0) * wcols + (c0 - wc0)..];
        for (c, (&y, &ea)) in (c0..).zip(row_gt.iter().zip(row_ea)) {
            if y {
                fnw.add(e.at(r * cols + c, true).min(ea));
            }
        }
    }
    Ok(Some(FbetaResult::from_weighted_errors(
        sum_y as f64,
        fnw.value(),
        fpw.value(),
        params,
    )))
}

#[cfg(test)]
mod tests {
    use super::{bounding_box, first_and_last};

    /// The blockwise search finds what a pixel-by-pixel one finds, for
    /// rows shorter than, equal to and longer than a block, with the
    /// pixels at every place.
    #[test]
    fn first_and_last_equal_a_plain_search() {
        for len in [1usize, 5, 31, 32, 33, 64, 65, 100] {
            for a in 0..len {
                for b in [a, (a + 7).min(len - 1), len - 1] {
                    let mut row = vec![false; len];
                    row[a] = true;
                    row[b] = true;
                    let plain = (
                        row.iter().position(|&y| y).unwrap(),
                        row.iter().rposition(|&y| y).unwrap(),
                    );
                    assert_eq!(
                        first_and_last(&row),
                        Some(plain),
                        "len {len}, pixels {a} {b}"
                    );
                }
            }
            assert_eq!(first_and_last(&vec![false; len]), None);
        }
    }

    #[test]
    fn bounding_box_of_pixels_in_several_rows() {
        let cols = 70;
        let mut gt = vec![false; 4 * cols];
        gt[cols + 40] = true;
        gt[3 * cols + 2] = true;
        gt[3 * cols + 69] = true;
        assert_eq!(bounding_box(&gt, cols), Some((1, 3, 2, 69)));
        assert_eq!(bounding_box(&vec![false; 4 * cols], cols), None);
    }
}
