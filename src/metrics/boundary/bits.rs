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
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub(crate) struct Bits {
    cols: usize,
    words: usize,
    data: Vec<u64>,
}

impl Bits {
    /// Clears the map to `rows × cols` zeros.
    pub(crate) fn reset(&mut self, rows: usize, cols: usize) {
        self.cols = cols;
        self.words = cols.div_ceil(64);
        self.data.clear();
        self.data.resize(rows * self.words, 0);
    }

    /// Sizes the map to `rows × cols` pixels, its words left as they are
    /// (for a map whose every word is written next).
    pub(crate) fn shape(&mut self, rows: usize, cols: usize) {
        self.cols = cols;
        self.words = cols.div_ceil(64);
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

    /// Row `to` set as row `from`.
    pub(crate) fn copy_row(&mut self, from: usize, to: usize) {
        let w = self.words;
        self.data.copy_within(from * w..(from + 1) * w, to * w);
    }

    /// Whether pixel `(r, c)` is set.
    #[inline]
    pub(crate) fn get(&self, r: usize, c: usize) -> bool {
        self.data[r * self.words + c / 64] >> (c % 64) & 1 == 1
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

    pub(crate) fn row_mut(&mut self, r: usize) -> &mut [u64] {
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
#[cfg(test)]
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

/// The runs `(start, length)` of set bits of one word, ascending.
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
        let src = seeds.row(r);
        if src.iter().all(|&w| w == 0) {
            continue;
        }
        let dst = h.row_mut(r);
        // Each run of seeds `c0 ..= c1` becomes `c0 − k ..= c1 + k`;
        // overlapping or touching intervals are merged before they are set.
        let mut open: Option<(usize, usize)> = None;
        for (j, &word) in src.iter().enumerate() {
            for (t, len) in runs(word) {
                let (c0, c1) = (j * 64 + t, j * 64 + t + len - 1);
                let (lo, hi) = (c0.saturating_sub(k), c1.saturating_add(k).min(cols - 1));
                open = match open {
                    Some((a, b)) if lo <= b.saturating_add(1) => Some((a, hi)),
                    Some((a, b)) => {
                        set_range(dst, a, b);
                        Some((lo, hi))
                    }
                    None => Some((lo, hi)),
                };
            }
        }
        if let Some((a, b)) = open {
            set_range(dst, a, b);
        }
    }
    let w = k.saturating_mul(2).saturating_add(1);
    // Every word of these maps is written below: no clearing.
    prefix.shape(rows, cols);
    suffix.shape(rows, cols);
    out.shape(rows, cols);
    let words = h.words;
    // `pos` = r mod w, kept by counting (no division a row).
    let mut pos = 0;
    for r in 0..rows {
        let o = r * words;
        let src = &h.data[o..o + words];
        let (done, rest) = prefix.data.split_at_mut(o);
        let dst = &mut rest[..words];
        if pos == 0 {
            dst.copy_from_slice(src);
        } else {
            let above = &done[o - words..];
            for ((x, &v), &a) in dst.iter_mut().zip(src).zip(above) {
                *x = a | v;
            }
        }
        pos = if pos + 1 == w { 0 } else { pos + 1 };
    }
    // Counting down from the last row, at position (rows − 1) mod w.
    let mut pos = (rows - 1) % w;
    for r in (0..rows).rev() {
        let end = pos + 1 == w || r + 1 == rows;
        pos = if pos == 0 { w - 1 } else { pos - 1 };
        let o = r * words;
        let src = &h.data[o..o + words];
        let (head, done) = suffix.data.split_at_mut(o + words);
        let dst = &mut head[o..];
        if end {
            dst.copy_from_slice(src);
        } else {
            for ((x, &v), &b) in dst.iter_mut().zip(src).zip(&done[..words]) {
                *x = b | v;
            }
        }
    }
    let edge = d.min(cols);
    // Rows off the ring: d ≤ r < rows − d, so the window r − k ..= r + k
    // (w rows, k = d − 1) lies inside the image. It is one block when it
    // starts one (prefix of its last row), else the suffix of its first
    // row and the prefix of its last.
    let mut a_pos = 0;
    for r in 0..rows {
        let row = out.row_mut(r);
        if r < d || r >= rows.saturating_sub(d) {
            // The words were left from an earlier map: the bits past the
            // last column too.
            row.fill(0);
            set_range(row, 0, cols - 1);
            continue;
        }
        let (a, b) = (r - k, r + k);
        if r == d {
            a_pos = a % w;
        }
        let last = &prefix.data[b * words..(b + 1) * words];
        if a_pos == 0 {
            row.copy_from_slice(last);
        } else {
            let first = &suffix.data[a * words..(a + 1) * words];
            for ((x, &p), &q) in row.iter_mut().zip(last).zip(first) {
                *x = p | q;
            }
        }
        set_range(row, 0, edge - 1);
        set_range(row, cols - edge, cols - 1);
        a_pos = if a_pos + 1 == w { 0 } else { a_pos + 1 };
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
    uniform: &[Bits; 2],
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
    let known = uniform
        .iter()
        .all(|u| u.data.len() == rows * words.div_ceil(64));
    let mut labels = WordLabels::default();
    for r in 0..rows {
        let (bg, bp) = (bands[0].row(r), bands[1].row(r));
        for j in 0..words {
            let (wg, wp) = (bg[j], bp[j]);
            if wg | wp == 0 {
                continue;
            }
            let base = r * cols + j * 64;
            let one = |side: usize| known && uniform[side].get(r, j);
            let (g_one, p_one) = (one(0), one(1));
            if g_one && p_one {
                // One id in each mask: the counts are the bands' popcounts.
                count.uniform(base, wg, wp);
                continue;
            }
            let len = (cols - j * 64).min(64);
            count.word(base, len, [wg, wp], [g_one, p_one], &mut labels);
        }
    }
    work.bands = bands;
}

/// Adds the pixels of band words to the counts.
struct Counter<'a, L> {
    pred: &'a [L],
    gt: &'a [L],
    slots: &'a Slots,
    n: usize,
    out: &'a mut [BoundaryCounts],
}

impl<L: Label> Counter<'_, L> {
    /// The band pixels of one word whose pixels (from `start`) hold one id
    /// in each mask: `gt` and `pred` the bands' bits.
    #[inline]
    fn uniform(&mut self, start: usize, gt: u64, pred: u64) {
        let (gl, pl) = (self.gt[start], self.pred[start]);
        if self.slots.is_ignore(gl) || (gt | pred) == 0 {
            return;
        }
        let (gc, pc) = (gl.id(), pl.id());
        let both = u64::from((gt & pred).count_ones());
        let (g_only, p_only) = (
            u64::from((gt & !pred).count_ones()),
            u64::from((pred & !gt).count_ones()),
        );
        let (in_g, in_p) = (gc < self.n, pc < self.n);
        if in_g && in_p && gc == pc {
            self.out[gc].intersection += both;
            self.out[gc].union += both + g_only + p_only;
            return;
        }
        if in_g {
            self.out[gc].union += both + g_only;
        }
        if in_p {
            self.out[pc].union += both + p_only;
        }
    }

    /// The band pixels of one word `start .. start + len` (`bands`: the
    /// annotation's and the prediction's bits; `one`: whether each mask is
    /// known to hold one id there). Per id `c` of each mask, `M_c` the bits
    /// of its pixels: `I_c += |Bg ∩ Gm_c ∩ Bp ∩ Pm_c|`, `U_c += |(Bg ∩ Gm_c)
    /// ∪ (Bp ∩ Pm_c)|`, the annotation's ignore pixels left out.
    fn word(
        &mut self,
        start: usize,
        len: usize,
        [bg, bp]: [u64; 2],
        one: [bool; 2],
        labels: &mut WordLabels<L>,
    ) {
        let all = if len == 64 {
            u64::MAX
        } else {
            (1u64 << len) - 1
        };
        let (g, p) = (&self.gt[start..start + len], &self.pred[start..start + len]);
        labels.split(g, all, one[0], 0);
        labels.split(p, all, one[1], 1);
        let ignored = labels.sides[0]
            .iter()
            .filter(|(l, _)| self.slots.is_ignore(*l))
            .fold(0u64, |a, &(_, m)| a | m);
        let keep = !ignored;
        for &(l, m) in &labels.sides[0] {
            let c = l.id();
            if c >= self.n || self.slots.is_ignore(l) {
                continue;
            }
            let gc = bg & m;
            let pc = labels.sides[1]
                .iter()
                .find(|(pl, _)| *pl == l)
                .map_or(0, |&(_, pm)| bp & pm & keep);
            self.out[c].intersection += u64::from((gc & pc).count_ones());
            self.out[c].union += u64::from((gc | pc).count_ones());
        }
        for &(l, m) in &labels.sides[1] {
            let c = l.id();
            // Classes the annotation also holds here were counted above
            // (unless the id is the ignore id, whose annotated pixels the
            // annotation's loop leaves out).
            let counted =
                !self.slots.is_ignore(l) && labels.sides[0].iter().any(|(gl, _)| *gl == l);
            if c >= self.n || counted {
                continue;
            }
            self.out[c].union += u64::from((bp & m & keep).count_ones());
        }
    }
}

/// The ids of one word of each mask with the bits of their pixels.
#[derive(Debug)]
struct WordLabels<L> {
    sides: [Vec<(L, u64)>; 2],
}

impl<L> Default for WordLabels<L> {
    fn default() -> Self {
        Self {
            sides: [Vec::new(), Vec::new()],
        }
    }
}

impl<L: Label> WordLabels<L> {
    /// Splits the pixels `x` (bits `all`) of one mask by id (`one`: known
    /// to hold one id).
    fn split(&mut self, x: &[L], all: u64, one: bool, side: usize) {
        let out = &mut self.sides[side];
        out.clear();
        if one {
            out.push((x[0], all));
            return;
        }
        let mut left = all;
        while left != 0 {
            let v = x[left.trailing_zeros() as usize];
            let m = eq_bits(x, v);
            out.push((v, m));
            left &= !m;
        }
    }
}

/// Bit `k` set where `x[k] == v` (`x` at most 64 long).
#[inline]
fn eq_bits<L: Label>(x: &[L], v: L) -> u64 {
    let mut flags = [0u8; 64];
    // A whole word has a length known here, so the compares vectorise.
    if let Ok(x) = <&[L; 64]>::try_from(x) {
        for k in 0..64 {
            flags[k] = u8::from(x[k] == v);
        }
    } else {
        for (f, &y) in flags.iter_mut().zip(x) {
            *f = u8::from(y == v);
        }
    }
    pack(&flags)
}

/// Flags of 0 or 1 as bits (flag `k` the bit `k`).
#[inline]
pub(crate) fn pack(flags: &[u8; 64]) -> u64 {
    let mut m = 0u64;
    for (k, chunk) in flags.chunks_exact(8).enumerate() {
        let bytes: [u8; 8] = std::array::from_fn(|i| chunk[i]);
        // Bytes of 0 or 1: the multiply gathers bit 8i into bit 56 + i
        // (the partial products fall on distinct bits, so nothing carries).
        let b = u64::from_le_bytes(bytes).wrapping_mul(0x0102_0408_1020_4080) >> 56;
        m |= b << (8 * k);
    }
    m
}

#[cfg(test)]
mod tests {
    use super::super::band::{BoundaryScratch, boundary_counts};
    use super::super::scan::{PairScan, scan_pair, scan_seeds};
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
            // The ignore id apart from the classes, or shared with one.
            ignore in prop_oneof![3 => Just(test_masks::IGNORE), 1 => Just(3u8)],
        ) {
            let slots = Slots::new(4, Some(ignore.into()));
            let (rows, cols) = g.dim();
            let mut want = vec![BoundaryCounts::default(); 4];
            boundary_counts(p.view(), g.view(), &slots, d, &mut BoundaryScratch::default(), &mut want);
            let mut scan = PairScan::default();
            let (gs, ps) = (g.as_slice().unwrap(), p.as_slice().unwrap());
            scan_pair(ps, gs, rows, cols, &slots, &mut scan);
            let mut got = vec![BoundaryCounts::default(); 4];
            band_counts(ps, gs, rows, cols, &slots, d, &scan.seeds, &scan.uniform, &mut BandMaps::default(), &mut got);
            prop_assert_eq!(&got, &want);
            // The seeds-only scan: the same seeds, and the words it knows to
            // hold one id counted whole give the same counts.
            let full = scan.seeds.clone();
            scan_seeds(ps, gs, rows, cols, &mut scan);
            prop_assert_eq!(&scan.seeds, &full);
            let mut got = vec![BoundaryCounts::default(); 4];
            band_counts(ps, gs, rows, cols, &slots, d, &scan.seeds, &scan.uniform, &mut BandMaps::default(), &mut got);
            prop_assert_eq!(&got, &want);
            // Maps and scans reused from a larger pair carry nothing over.
            let (big_g, big_p) = (ndarray::Array2::<u8>::from_elem((rows + 3, cols + 70), 1), ndarray::Array2::<u8>::zeros((rows + 3, cols + 70)));
            let (bg, bp) = (big_g.as_slice().unwrap(), big_p.as_slice().unwrap());
            let mut maps = BandMaps::default();
            let mut big = vec![BoundaryCounts::default(); 4];
            scan_seeds(bp, bg, rows + 3, cols + 70, &mut scan);
            band_counts(bp, bg, rows + 3, cols + 70, &slots, d, &scan.seeds, &scan.uniform, &mut maps, &mut big);
            scan_seeds(ps, gs, rows, cols, &mut scan);
            let mut again = vec![BoundaryCounts::default(); 4];
            band_counts(ps, gs, rows, cols, &slots, d, &scan.seeds, &scan.uniform, &mut maps, &mut again);
            prop_assert_eq!(&again, &want);
        }

        /// The words the seeds-only scan marks as holding one id do, and
        /// every row of one id is marked whole.
        #[test]
        fn uniform_words_hold_one_id((g, p) in test_masks::pair(4)) {
            let (rows, cols) = g.dim();
            let mut scan = PairScan::default();
            let (gs, ps) = (g.as_slice().unwrap(), p.as_slice().unwrap());
            scan_seeds(ps, gs, rows, cols, &mut scan);
            for (m, u) in [gs, ps].into_iter().zip(&scan.uniform) {
                for r in 0..rows {
                    let row = &m[r * cols..(r + 1) * cols];
                    for (j, w) in row.chunks(64).enumerate() {
                        let one = w.iter().all(|&x| x == w[0]);
                        prop_assert!(one || !u.get(r, j), "row {} word {}", r, j);
                        if row.iter().all(|&x| x == row[0]) {
                            prop_assert!(u.get(r, j));
                        }
                    }
                }
            }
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
        assert_eq!(
            pack(&std::array::from_fn(|k| u8::from(k % 3 == 0))),
            0x9249_2492_4924_9249
        );
        assert_eq!(eq_bits(&[1u8, 2, 1, 1], 1), 0b1101);
        let mut b = Bits::default();
        b.reset(2, 130);
        b.or_bits(1, 50, 0b1011 << 12);
        assert_eq!(ones(b.row(1)).collect::<Vec<_>>(), [62, 63, 65]);
        assert_eq!(b.bits(1, 60, 8), 0b10_1100);
        assert_eq!(b.bits(1, 63, 2), 0b01);
        assert_eq!(b.bits(0, 0, 64), 0);
    }
}
