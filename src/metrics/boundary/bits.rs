//! Boundary IoU's bands as bit maps, one bit a pixel, and the per-class
//! counts read off them.
//!
//! A mask's band is the set of pixels within chessboard distance `d − 1` of
//! a seed (a pixel with an 8-neighbour of another id) or within `d` of the
//! outside of the image (band.rs proves it is `mask_to_boundary`'s band).
//! The chessboard dilation is separable: along each row every seed becomes
//! the interval `[c − k, c + k]` (`k = d − 1`), then down the columns each
//! row is the OR of the rows within `k`, by van Herk and Gil & Werman's
//! block prefix and suffix ORs (three word operations a row whatever `k`).
//! The frame's part is a ring of width `d`, set directly. The counts then
//! walk only the band's pixels, in runs of equal labels.

use super::sums::BoundaryCounts;
use crate::metrics::{Label, Slots};

/// A bit map of `rows × cols` pixels, each row a whole number of words.
#[derive(Debug, Clone, Default)]
pub(crate) struct Bits {
    words: usize,
    data: Vec<u64>,
}

impl Bits {
    /// Clears the map to `rows × cols` zeros.
    pub(crate) fn reset(&mut self, rows: usize, cols: usize) {
        self.words = cols.div_ceil(64);
        self.data.clear();
        self.data.resize(rows * self.words, 0);
    }

    /// Sets pixels `(r, s + k)` for the set bits `k` of `m` (`s + k` within
    /// the row).
    #[inline]
    pub(crate) fn or_bits(&mut self, r: usize, s: usize, m: u64) {
        let (w, off) = (r * self.words + s / 64, s % 64);
        self.data[w] |= m << off;
        if off > 0 && m >> (64 - off) != 0 {
            self.data[w + 1] |= m >> (64 - off);
        }
    }

    /// Pixels `(r, s .. s + len)` as the low `len` bits (`len ≤ 64`).
    #[inline]
    pub(crate) fn bits(&self, r: usize, s: usize, len: usize) -> u64 {
        let (j, off) = (s / 64, s % 64);
        let row = self.row(r);
        let mut v = row[j] >> off;
        if off > 0 && j + 1 < row.len() {
            v |= row[j + 1] << (64 - off);
        }
        if len < 64 { v & ((1 << len) - 1) } else { v }
    }

    fn row(&self, r: usize) -> &[u64] {
        &self.data[r * self.words..(r + 1) * self.words]
    }

    fn row_mut(&mut self, r: usize) -> &mut [u64] {
        &mut self.data[r * self.words..(r + 1) * self.words]
    }
}

/// Sets bits `lo ..= hi` of a row.
fn set_range(row: &mut [u64], lo: usize, hi: usize) {
    let (w0, w1) = (lo / 64, hi / 64);
    let low = u64::MAX << (lo % 64);
    let high = u64::MAX >> (63 - hi % 64);
    if w0 == w1 {
        row[w0] |= low & high;
        return;
    }
    row[w0] |= low;
    row[w0 + 1..w1].fill(u64::MAX);
    row[w1] |= high;
}

/// The set bits of a row, ascending.
fn ones(row: &[u64]) -> impl Iterator<Item = usize> + '_ {
    row.iter().enumerate().flat_map(|(j, &w)| {
        let mut m = w;
        std::iter::from_fn(move || {
            (m != 0).then(|| {
                let t = m.trailing_zeros() as usize;
                m &= m - 1;
                j * 64 + t
            })
        })
    })
}

/// The runs `(start, length)` of set bits of one word.
fn runs(w: u64) -> impl Iterator<Item = (usize, usize)> {
    let mut m = w;
    std::iter::from_fn(move || {
        (m != 0).then(|| {
            let t = m.trailing_zeros() as usize;
            let len = ((!(m >> t)).trailing_zeros() as usize).min(64 - t);
            m = if t + len >= 64 {
                0
            } else {
                m & !((1u64 << (t + len)) - 1)
            };
            (t, len)
        })
    })
}

/// Working maps of [`band_counts`].
#[derive(Debug, Clone, Default)]
pub(crate) struct BandMaps {
    bands: [Bits; 2],
    rows_dilated: Bits,
    prefix: Bits,
    suffix: Bits,
}

/// The band of width `d` of a mask with seeds `seeds` into `out`.
fn band(seeds: &Bits, rows: usize, cols: usize, d: usize, work: &mut BandMaps, out: &mut Bits) {
    let k = d - 1;
    let BandMaps {
        rows_dilated: h,
        prefix,
        suffix,
        ..
    } = work;
    h.reset(rows, cols);
    for r in 0..rows {
        let mut open: Option<(usize, usize)> = None;
        for c in ones(seeds.row(r)) {
            let (lo, hi) = (c.saturating_sub(k), c.saturating_add(k).min(cols - 1));
            open = match open {
                Some((a, b)) if lo <= b.saturating_add(1) => Some((a, hi)),
                Some((a, b)) => {
                    set_range(h.row_mut(r), a, b);
                    Some((lo, hi))
                }
                None => Some((lo, hi)),
            };
        }
        if let Some((a, b)) = open {
            set_range(h.row_mut(r), a, b);
        }
    }
    let w = k.saturating_mul(2).saturating_add(1);
    prefix.reset(rows, cols);
    suffix.reset(rows, cols);
    let words = h.words;
    for r in 0..rows {
        let start = r % w == 0;
        for j in 0..words {
            let v = h.data[r * words + j];
            prefix.data[r * words + j] = if start {
                v
            } else {
                prefix.data[(r - 1) * words + j] | v
            };
        }
    }
    for r in (0..rows).rev() {
        let end = r % w == w - 1 || r + 1 == rows;
        for j in 0..words {
            let v = h.data[r * words + j];
            suffix.data[r * words + j] = if end {
                v
            } else {
                suffix.data[(r + 1) * words + j] | v
            };
        }
    }
    out.reset(rows, cols);
    let edge = d.min(cols);
    for r in 0..rows {
        let (a, b) = (r.saturating_sub(k), r.saturating_add(k).min(rows - 1));
        let o = r * words;
        for j in 0..words {
            out.data[o + j] = if a / w != b / w {
                suffix.data[a * words + j] | prefix.data[b * words + j]
            } else if a % w == 0 {
                prefix.data[b * words + j]
            } else {
                suffix.data[a * words + j]
            };
        }
        let row = out.row_mut(r);
        if r < d || r >= rows.saturating_sub(d) {
            set_range(row, 0, cols - 1);
        } else {
            set_range(row, 0, edge - 1);
            set_range(row, cols - edge, cols - 1);
        }
    }
}

/// Adds one validated pair's per-class Boundary IoU counts to `out` (one
/// entry per class), the bands of width `d` grown from the seeds of the
/// annotation (`seeds[0]`) and the prediction (`seeds[1]`): `I_c = |B(G_c)
/// ∩ B(P_c)|`, `U_c = |B(G_c) ∪ B(P_c)|` over the pixels not annotated with
/// the ignore id. A predicted id that is no class belongs to no band count.
#[allow(clippy::too_many_arguments)]
pub(crate) fn band_counts<L: Label>(
    pred: &[L],
    gt: &[L],
    rows: usize,
    cols: usize,
    slots: &Slots,
    d: usize,
    seeds: &[Bits; 2],
    work: &mut BandMaps,
    out: &mut [BoundaryCounts],
) {
    if rows == 0 || cols == 0 {
        return;
    }
    let d = d.max(1);
    let mut bands = std::mem::take(&mut work.bands);
    for (s, b) in seeds.iter().zip(bands.iter_mut()) {
        band(s, rows, cols, d, work, b);
    }
    let n = slots.classes();
    let mut count = Counter {
        pred,
        gt,
        slots,
        n,
        out,
    };
    let words = bands[0].words;
    for r in 0..rows {
        let (bg, bp) = (bands[0].row(r), bands[1].row(r));
        for j in 0..words {
            let base = r * cols + j * 64;
            for (t, len) in runs(bg[j] & bp[j]) {
                count.both(base + t, len);
            }
            for (t, len) in runs(bg[j] & !bp[j]) {
                count.gt_only(base + t, len);
            }
            for (t, len) in runs(bp[j] & !bg[j]) {
                count.pred_only(base + t, len);
            }
        }
    }
    work.bands = bands;
}

/// The end of the run of `v` in `x` from `j` on (blocks of 16 compared
/// at once, then one by one).
#[inline]
fn same_until<L: Label>(x: &[L], v: L, mut j: usize) -> usize {
    while j + 16 <= x.len() && x[j..j + 16].iter().fold(true, |a, &y| a & (y == v)) {
        j += 16;
    }
    while j < x.len() && x[j] == v {
        j += 1;
    }
    j
}

/// Adds the pixels of band runs to the counts.
struct Counter<'a, L> {
    pred: &'a [L],
    gt: &'a [L],
    slots: &'a Slots,
    n: usize,
    out: &'a mut [BoundaryCounts],
}

impl<L: Label> Counter<'_, L> {
    /// Pixels in both bands.
    fn both(&mut self, start: usize, len: usize) {
        let (g, p) = (&self.gt[start..start + len], &self.pred[start..start + len]);
        let mut i = 0;
        while i < len {
            let (gl, pl) = (g[i], p[i]);
            let j = same_until(g, gl, i + 1).min(same_until(p, pl, i + 1));
            let m = (j - i) as u64;
            i = j;
            if self.slots.is_ignore(gl) {
                continue;
            }
            let (gc, pc) = (gl.id(), pl.id());
            let (in_g, in_p) = (gc < self.n, pc < self.n);
            if in_g && in_p && gc == pc {
                self.out[gc].intersection += m;
                self.out[gc].union += m;
                continue;
            }
            if in_g {
                self.out[gc].union += m;
            }
            if in_p {
                self.out[pc].union += m;
            }
        }
    }

    /// Pixels in the annotation's band only.
    fn gt_only(&mut self, start: usize, len: usize) {
        let g = &self.gt[start..start + len];
        let mut i = 0;
        while i < len {
            let gl = g[i];
            let j = same_until(g, gl, i + 1);
            let gc = gl.id();
            if gc < self.n && !self.slots.is_ignore(gl) {
                self.out[gc].union += (j - i) as u64;
            }
            i = j;
        }
    }

    /// Pixels in the prediction's band only.
    fn pred_only(&mut self, start: usize, len: usize) {
        let (g, p) = (&self.gt[start..start + len], &self.pred[start..start + len]);
        let mut i = 0;
        while i < len {
            let (ig, pl) = (self.slots.is_ignore(g[i]), p[i]);
            let j = same_until(p, pl, i + 1).min(same_until(g, g[i], i + 1));
            let pc = pl.id();
            if pc < self.n && !ig {
                self.out[pc].union += (j - i) as u64;
            }
            i = j;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::super::band::{BoundaryScratch, boundary_counts};
    use super::super::scan::{PairScan, scan_pair};
    use super::super::test_masks;
    use super::*;
    use proptest::prelude::*;

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(800))]

        /// The bit-map bands count exactly what the dense band maps count
        /// (which band.rs holds to the literal repeated erosion), for every
        /// width, huge ones included.
        #[test]
        fn bit_bands_count_as_the_dense_bands(
            (g, p) in test_masks::pair(4),
            d in prop_oneof![1usize..10, 30usize..100, Just(usize::MAX / 2)],
        ) {
            let slots = Slots::new(4, Some(test_masks::IGNORE.into()));
            let (rows, cols) = g.dim();
            let mut want = vec![BoundaryCounts::default(); 4];
            boundary_counts(p.view(), g.view(), &slots, d, &mut BoundaryScratch::default(), &mut want);
            let mut scan = PairScan::default();
            let (gs, ps) = (g.as_slice().unwrap(), p.as_slice().unwrap());
            scan_pair(ps, gs, rows, cols, &slots, &mut scan);
            let mut got = vec![BoundaryCounts::default(); 4];
            band_counts(ps, gs, rows, cols, &slots, d, &scan.seeds, &mut BandMaps::default(), &mut got);
            prop_assert_eq!(got, want);
        }
    }

    #[test]
    fn ranges_and_runs_span_words() {
        let mut row = [0u64; 3];
        set_range(&mut row, 60, 130);
        assert_eq!(
            ones(&row).collect::<Vec<_>>(),
            (60..=130).collect::<Vec<_>>()
        );
        assert_eq!(runs(u64::MAX).collect::<Vec<_>>(), [(0, 64)]);
        assert_eq!(runs(0b1110_0110).collect::<Vec<_>>(), [(1, 2), (5, 3)]);
        assert_eq!(runs(1 << 63).collect::<Vec<_>>(), [(63, 1)]);
        let mut b = Bits::default();
        b.reset(2, 130);
        b.or_bits(1, 50, 0b1011 << 12);
        assert_eq!(ones(b.row(1)).collect::<Vec<_>>(), [62, 63, 65]);
        assert_eq!(b.bits(1, 60, 8), 0b10_1100);
        assert_eq!(b.bits(1, 63, 2), 0b01);
        assert_eq!(b.bits(0, 0, 64), 0);
    }
}
