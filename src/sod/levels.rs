//! The per-image measures of a map of few distinct values: every 8- and
//! 16-bit PNG (at most [`MAX_LEVELS`] levels used), and a float map of at
//! most that many values.
//!
//! One pass counts the pixels of each value per S-measure quadrant and
//! annotation class; MAE, the adaptive threshold, the S-measure and the
//! curve counts all come from those counts, as sums over the values of
//! `count · f(value)` — the same per-pixel terms as the row-major sums of
//! [`super::kernels`], each added `count` times at once with a compensated
//! dot product ([`Dot`]), so both agree to about one rounding. The weighted
//! F-measure reads the same pixels through the value table and is the
//! row-major one bit for bit.

use super::curves::{THRESHOLDS, ThresholdCounts, emeasure_from_counts, fmeasure_from_counts};
use super::kernels::{centroid_split, quadrant_weights, s_object, ssim_from_moments};
use super::wfm::{Errors, WfmScratch, from_errors};
use super::{SodOptions, SodScores};
use crate::metrics::{FbetaParams, MeasureError};

/// The most distinct values a map may have for this path; maps with more
/// take the per-pixel one.
pub(crate) const MAX_LEVELS: usize = 4096;

/// Slots of the open-addressing table that finds a float map's values.
const SLOTS: usize = 2 * MAX_LEVELS;

/// A slot of that table not yet used (a NaN no map in `[0, 1]` holds).
const EMPTY: u64 = u64::MAX;

/// A compensated dot product of counts and values (Ogita, Rump and Oishi's
/// `Dot2`): each product split exactly with a fused multiply-add, the sum
/// by error-free transformations, so the result is as accurate as a sum in
/// twice the precision rounded once. Zero counts add nothing at all.
#[derive(Debug, Clone, Copy, Default)]
struct Dot {
    sum: f64,
    comp: f64,
}

impl Dot {
    /// Adds `count · v`.
    #[inline]
    fn add(&mut self, count: u64, v: f64) {
        if count == 0 {
            return;
        }
        let a = count as f64;
        let p = a * v;
        let p_err = a.mul_add(v, -p);
        let t = self.sum + p;
        let z = t - self.sum;
        let s_err = (self.sum - (t - z)) + (p - z);
        self.sum = t;
        self.comp += p_err + s_err;
    }

    /// The sum.
    fn value(self) -> f64 {
        self.sum + self.comp
    }
}

/// Reusable buffers of the path: keep one per thread (inside
/// [`super::SodScratch`]).
#[derive(Debug, Clone, Default)]
pub(crate) struct LevelScratch {
    /// Per pixel, the index of its value in `found` (float maps).
    index: Vec<u16>,
    /// Index (or integer level) → rank of its value among the distinct ones.
    rank: Vec<u16>,
    /// The distinct values, ascending.
    values: Vec<f64>,
    /// Float maps: the values in the order met, and the hash table.
    found: Vec<f64>,
    keys: Vec<u64>,
    slots: Vec<u16>,
    /// Pixels per (quadrant, class, rank).
    hist: Histogram,
    present: Vec<bool>,
}

impl LevelScratch {
    /// Indexes a float map: `Some(pixel indices)` (into `self.rank`) when it
    /// has at most [`MAX_LEVELS`] distinct values.
    fn index_floats(&mut self, pred: &[f64]) -> bool {
        self.keys.clear();
        self.keys.resize(SLOTS, EMPTY);
        self.slots.resize(SLOTS, 0);
        self.found.clear();
        // Every entry is written: a buffer of the same size needs no clearing.
        self.index.resize(pred.len(), 0);
        let (keys, slots, found) = (&mut self.keys[..], &mut self.slots[..], &mut self.found);
        let (mut last_bits, mut last) = (EMPTY, 0u16);
        for (&p, out) in pred.iter().zip(self.index.iter_mut()) {
            let bits = p.to_bits();
            if bits != last_bits {
                if bits == EMPTY {
                    return false;
                }
                let mut h = (bits.wrapping_mul(0x9E37_79B9_7F4A_7C15) >> 51) as usize;
                loop {
                    let k = keys[h];
                    if k == bits {
                        last = slots[h];
                        break;
                    }
                    if k == EMPTY {
                        if found.len() == MAX_LEVELS {
                            return false;
                        }
                        last = found.len() as u16;
                        keys[h] = bits;
                        slots[h] = last;
                        found.push(p);
                        break;
                    }
                    h = (h + 1) % SLOTS;
                }
                last_bits = bits;
            }
            *out = last;
        }
        let mut order: Vec<u16> = (0..self.found.len() as u16).collect();
        order.sort_unstable_by(|&a, &b| self.found[a as usize].total_cmp(&self.found[b as usize]));
        self.rank.clear();
        self.rank.resize(self.found.len(), 0);
        self.values.clear();
        for (r, &i) in order.iter().enumerate() {
            self.rank[i as usize] = r as u16;
            self.values.push(self.found[i as usize]);
        }
        true
    }

    /// Ranks the levels `0..=max` an integer map uses, valued as a
    /// prediction (divided by `max`, then min–max normalised when
    /// `normalize` and not constant, as [`super::normalize_prediction`]);
    /// `false` when it uses more than [`MAX_LEVELS`].
    fn rank_integers(&mut self, levels: &[u16], max: u16, normalize: bool) -> bool {
        self.present.clear();
        self.present.resize(usize::from(max) + 1, false);
        // A level above `max` is out of the table: take the other path.
        // Its mark goes to `max` meanwhile; the slice is borrowed once, so
        // its length stays in a register rather than being read back
        // after every store.
        let (present, mut above) = (&mut self.present[..], false);
        for &v in levels {
            above |= v > max;
            present[usize::from(v.min(max))] = true;
        }
        if above {
            return false;
        }
        let used: Vec<u16> = (0..=max)
            .filter(|&v| self.present[usize::from(v)])
            .collect();
        if used.len() > MAX_LEVELS || used.is_empty() {
            return false;
        }
        let scale = f64::from(max);
        let lo = f64::from(used[0]) / scale;
        let hi = f64::from(used[used.len() - 1]) / scale;
        let span = hi - lo;
        self.rank.clear();
        self.rank.resize(usize::from(max) + 1, 0);
        self.values.clear();
        for &v in &used {
            let f = f64::from(v) / scale;
            let p = if normalize && lo != hi {
                (f - lo) / span
            } else {
                f
            };
            // Equal values share a rank, as they would as floats.
            if self.values.last() != Some(&p) {
                self.values.push(p);
            }
            self.rank[usize::from(v)] = (self.values.len() - 1) as u16;
        }
        true
    }
}

/// [`super::measure_soft`] of a float map through this path, or `None`
/// when it has more than [`MAX_LEVELS`] distinct values or no pixel.
/// Shapes checked.
pub(crate) fn measure_floats(
    pred: &[f64],
    gt: &[bool],
    (rows, cols): (usize, usize),
    opts: &SodOptions,
    levels: &mut LevelScratch,
    wfm: &mut WfmScratch,
) -> Option<Result<SodScores, MeasureError>> {
    // A map without pixels has no value to count: the per-pixel path.
    if gt.is_empty() || gt.len() > u32::MAX as usize || !levels.index_floats(pred) {
        return None;
    }
    let mut hist = std::mem::take(&mut levels.hist);
    let map = Indexed {
        index: &levels.index,
        rank: &levels.rank,
        values: &levels.values,
    };
    let out = measure_indexed(&map, gt, (rows, cols), opts, &mut hist, wfm);
    levels.hist = hist;
    Some(out)
}

/// The measures of an integer map of levels `0..=max` (a PNG's), valued as
/// [`measure_floats`] would value the map divided by `max` and normalised
/// as `opts` says; `None` when it uses more than [`MAX_LEVELS`] levels (or
/// a level above `max`). Shapes checked.
pub(crate) fn measure_integers(
    pred: &[u16],
    max: u16,
    gt: &[bool],
    (rows, cols): (usize, usize),
    opts: &SodOptions,
    levels: &mut LevelScratch,
    wfm: &mut WfmScratch,
) -> Option<Result<SodScores, MeasureError>> {
    if gt.len() > u32::MAX as usize || !levels.rank_integers(pred, max, opts.normalize) {
        return None;
    }
    let mut hist = std::mem::take(&mut levels.hist);
    let map = Indexed {
        index: pred,
        rank: &levels.rank,
        values: &levels.values,
    };
    let out = measure_indexed(&map, gt, (rows, cols), opts, &mut hist, wfm);
    levels.hist = hist;
    Some(out)
}

/// A map as per-pixel indices, the rank of each index's value, and the
/// distinct values by rank (ascending).
struct Indexed<'a> {
    index: &'a [u16],
    rank: &'a [u16],
    values: &'a [f64],
}

/// Pixel counts of a map by (quadrant, class, rank): `hist[(q·2 + y)·L + k]`.
struct Counts<'a> {
    hist: &'a [u64],
    levels: usize,
}

impl Counts<'_> {
    /// The counts of quadrant `q`, class `y`, by rank.
    fn of(&self, q: usize, y: bool) -> &[u64] {
        let start = (q * 2 + usize::from(y)) * self.levels;
        &self.hist[start..start + self.levels]
    }

    /// Pixels of class `y` at rank `k`, all quadrants.
    fn class(&self, y: bool, k: usize) -> u64 {
        (0..4).map(|q| self.of(q, y)[k]).sum()
    }
}

/// Pixel counts by (quadrant, class, rank), in [`COPIES`] interleaved
/// copies while counting: a run of equal pixels then increments four
/// counters in turn rather than waiting on one.
#[derive(Debug, Clone, Default)]
pub(crate) struct Histogram {
    copies: Vec<u32>,
    total: Vec<u64>,
    /// `E` per index of the map ([`IndexedErrors`]).
    by_index: Vec<[f64; 2]>,
}

/// Interleaved copies of the counts.
const COPIES: usize = 4;

/// Counts the pixels of `map` per quadrant (split at `(cy, cx)`), class and
/// rank into `hist.total` (`(q·2 + y)·L + k`). Fewer than 2³² pixels.
fn count_pixels(
    map: &Indexed<'_>,
    gt: &[bool],
    (rows, cols): (usize, usize),
    (cy, cx): (usize, usize),
    hist: &mut Histogram,
) {
    let levels = map.values.len();
    let stride = 8 * levels;
    hist.copies.clear();
    hist.copies.resize(COPIES * stride, 0);
    // The copies as separate slices, and every table borrowed once: their
    // lengths stay in registers rather than being read back after every
    // increment.
    let (a, rest) = hist.copies.split_at_mut(stride);
    let (b, rest) = rest.split_at_mut(stride);
    let (c, d) = rest.split_at_mut(stride);
    let rank = map.rank;
    let split = cx.min(cols);
    for r in 0..rows {
        let top = if r < cy { 0 } else { 2 };
        let start = r * cols;
        for (q, range) in [(top, 0..split), (top + 1, split..cols)] {
            let span = start + range.start..start + range.end;
            let base = q * 2 * levels;
            let slot = |ix: u16, y: bool| {
                base + usize::from(y) * levels + usize::from(rank[usize::from(ix)])
            };
            let (index, classes) = (&map.index[span.clone()], &gt[span]);
            let mut quads = index.chunks_exact(COPIES).zip(classes.chunks_exact(COPIES));
            for (ix, y) in &mut quads {
                a[slot(ix[0], y[0])] += 1;
                b[slot(ix[1], y[1])] += 1;
                c[slot(ix[2], y[2])] += 1;
                d[slot(ix[3], y[3])] += 1;
            }
            let done = index.len() / COPIES * COPIES;
            for (&ix, &y) in index[done..].iter().zip(&classes[done..]) {
                a[slot(ix, y)] += 1;
            }
        }
    }
    hist.total.clear();
    hist.total.resize(stride, 0);
    for copy in hist.copies.chunks_exact(stride) {
        for (t, &c) in hist.total.iter_mut().zip(copy) {
            *t += u64::from(c);
        }
    }
}

/// `E = |p − y|` of an indexed map: per index (not rank), the error where
/// the annotation is 0 and where it is 1.
struct IndexedErrors<'a> {
    index: &'a [u16],
    by_index: &'a [[f64; 2]],
}

impl Errors for IndexedErrors<'_> {
    #[inline]
    fn at(&self, i: usize, y: bool) -> f64 {
        self.by_index[usize::from(self.index[i])][usize::from(y)]
    }

    // Not inlined: alone, the loop keeps its slices in registers.
    #[inline(never)]
    fn background_terms(&self, start: usize, gt: &[bool], b: &[f64], out: &mut [f64]) {
        let (index, table) = (&self.index[start..start + gt.len()], self.by_index);
        for (((t, &ix), &y), &b) in out.iter_mut().zip(index).zip(gt).zip(b) {
            // E·1 is E and E·0 is +0 (E ≥ 0): a select without a branch.
            *t = table[usize::from(ix)][0] * f64::from(u8::from(!y)) * b;
        }
    }
}

/// Every measure of one indexed map.
fn measure_indexed(
    map: &Indexed<'_>,
    gt: &[bool],
    (rows, cols): (usize, usize),
    opts: &SodOptions,
    hist: &mut Histogram,
    wfm: &mut WfmScratch,
) -> Result<SodScores, MeasureError> {
    let params = FbetaParams {
        beta: opts.wfm_beta,
        ..FbetaParams::default()
    };
    params.check()?;
    let n = gt.len();
    let (fg, (cy, cx)) = annotation_split(gt, (rows, cols));
    // One pass: the counts per quadrant, class and value.
    let levels = map.values.len();
    let e_of: Vec<[f64; 2]> = map
        .values
        .iter()
        .map(|&v| [(v - 0.0).abs(), (v - 1.0).abs()])
        .collect();
    count_pixels(map, gt, (rows, cols), (cy, cx), hist);
    let counts = Counts {
        hist: &hist.total,
        levels,
    };
    let v = map.values;
    let (total, abs_err, curve) = value_sums(&counts, v, &e_of);
    let mean = if n == 0 {
        0.0
    } else {
        total.value() / n as f64
    };
    let threshold = (2.0 * mean).min(1.0);
    let (mut tp, mut fp) = (0u64, 0u64);
    for (k, _) in v.iter().enumerate().filter(|(_, p)| **p >= threshold) {
        tp += counts.class(true, k);
        fp += counts.class(false, k);
    }
    let smeasure = if fg == 0 {
        1.0 - mean
    } else if fg as usize == n {
        mean
    } else {
        let object = object_score(&counts, v, fg, n as u64) * opts.alpha;
        let region = region_score(&counts, v, (cy, cx), (rows, cols)) * (1.0 - opts.alpha);
        (object + region).max(0.0)
    };
    // The weighted F-measure reads E = |Ŷ − Y| through the values.
    hist.by_index.clear();
    hist.by_index
        .extend(map.rank.iter().map(|&k| e_of[usize::from(k)]));
    let errors = IndexedErrors {
        index: map.index,
        by_index: &hist.by_index,
    };
    let wfmeasure = from_errors(wfm, gt, &errors, (rows, cols), &params)?.map(|r| r.fbeta);
    Ok(SodScores {
        mae: if n == 0 {
            0.0
        } else {
            abs_err.value() / n as f64
        },
        smeasure,
        wfmeasure,
        fm_adaptive: fmeasure_from_counts(tp, fp, fg, opts.fm_beta2),
        em_adaptive: emeasure_from_counts(tp, fp, fg, n as u64),
        counts: curve,
    })
}

/// The annotation's pixel count and the S-measure's split: the centroid's
/// row and column plus one, `(0, 0)` (one quadrant) when the annotation is
/// empty or full.
fn annotation_split(gt: &[bool], (rows, cols): (usize, usize)) -> (u64, (usize, usize)) {
    let (mut row_sum, mut col_sum, mut fg) = (0u128, 0u128, 0u64);
    for (r, row) in gt.chunks_exact(cols.max(1)).enumerate() {
        let (mut count, mut cs) = (0u64, 0u64);
        for (c, &y) in row.iter().enumerate() {
            count += u64::from(y);
            cs += if y { c as u64 } else { 0 };
        }
        fg += count;
        row_sum += r as u128 * u128::from(count);
        col_sum += u128::from(cs);
    }
    let split = if fg == 0 || fg as usize == gt.len() {
        (0, 0)
    } else {
        centroid_split(row_sum, col_sum, u128::from(fg), rows, cols)
    };
    (fg, split)
}

/// Over the whole map: the sum of the values, the sum of `E = |p − y|` and
/// the counts by quantised level `⌊255 · p⌋` of the curves.
fn value_sums(counts: &Counts<'_>, v: &[f64], e_of: &[[f64; 2]]) -> (Dot, Dot, ThresholdCounts) {
    let mut total = Dot::default();
    let mut abs_err = Dot::default();
    let mut curve = ThresholdCounts {
        fg: vec![0; THRESHOLDS],
        bg: vec![0; THRESHOLDS],
    };
    for (k, &p) in v.iter().enumerate() {
        let (f, b) = (counts.class(true, k), counts.class(false, k));
        total.add(f, p);
        total.add(b, p);
        abs_err.add(f, e_of[k][1]);
        abs_err.add(b, e_of[k][0]);
        // q = ⌊255 · p⌋, as ThresholdCounts::new quantises.
        let level = usize::from((p * 255.0) as u8);
        curve.fg[level] += f;
        curve.bg[level] += b;
    }
    (total, abs_err, curve)
}

/// `S_o` from the counts ([`super::kernels`]' `object_score`).
fn object_score(counts: &Counts<'_>, v: &[f64], n_fg: u64, n: u64) -> f64 {
    let n_bg = n - n_fg;
    let (mut fg, mut bg) = (Dot::default(), Dot::default());
    for (k, &p) in v.iter().enumerate() {
        fg.add(counts.class(true, k), p);
        bg.add(counts.class(false, k), 1.0 - p);
    }
    let (m_fg, m_bg) = (fg.value() / n_fg as f64, bg.value() / n_bg as f64);
    let (mut sq_fg, mut sq_bg) = (Dot::default(), Dot::default());
    for (k, &p) in v.iter().enumerate() {
        sq_fg.add(counts.class(true, k), (p - m_fg) * (p - m_fg));
        let q = 1.0 - p;
        sq_bg.add(counts.class(false, k), (q - m_bg) * (q - m_bg));
    }
    let gt_mean = n_fg as f64 / n as f64;
    s_object(m_fg, sq_fg.value(), n_fg as usize) * gt_mean
        + s_object(m_bg, sq_bg.value(), n_bg as usize) * (1.0 - gt_mean)
}

/// `S_r` from the counts ([`super::kernels`]' `region_score`).
fn region_score(
    counts: &Counts<'_>,
    v: &[f64],
    (cy, cx): (usize, usize),
    (h, w): (usize, usize),
) -> f64 {
    let weights = quadrant_weights(cy, cx, h, w);
    let sizes = [cy * cx, cy * (w - cx), (h - cy) * cx, (h - cy) * (w - cx)];
    let mut score = 0.0;
    for q in 0..4 {
        score += quadrant_ssim(counts, v, q, sizes[q]) * weights[q];
    }
    score
}

/// The SSIM of quadrant `q` of `n` pixels (0 when empty).
fn quadrant_ssim(counts: &Counts<'_>, v: &[f64], q: usize, n: usize) -> f64 {
    if n == 0 {
        return 0.0;
    }
    let (fg, bg) = (counts.of(q, true), counts.of(q, false));
    let mut sum = Dot::default();
    for (k, &p) in v.iter().enumerate() {
        sum.add(fg[k] + bg[k], p);
    }
    let fg_count: u64 = fg.iter().sum();
    let x = sum.value() / n as f64;
    let y = fg_count as f64 / n as f64;
    let (dg_fg, dg_bg) = (1.0 - y, 0.0 - y);
    let mut sy = Dot::default();
    sy.add(fg_count, dg_fg * dg_fg);
    sy.add(n as u64 - fg_count, dg_bg * dg_bg);
    let (mut sx, mut sxy) = (Dot::default(), Dot::default());
    for (k, &p) in v.iter().enumerate() {
        let dp = p - x;
        sx.add(fg[k] + bg[k], dp * dp);
        sxy.add(fg[k], dp * dg_fg);
        sxy.add(bg[k], dp * dg_bg);
    }
    ssim_from_moments(x, y, sx.value(), sy.value(), sxy.value(), n)
}
