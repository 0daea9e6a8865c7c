//! One pass over each mask of a label pair that finds everything the
//! boundary measures read: the pixels with an 8-neighbour of another label
//! (Boundary IoU's seeds, as a bit map), and per class the surface pixels
//! (a 4-neighbour outside the class or outside the image, §8) and the
//! `seg2bmap` pixels (§9) as sparse lists.
//!
//! Blocks of [`CHUNK`] columns whose 3-row neighbourhood holds one label are
//! skipped whole: no pixel in them differs from a neighbour, so none is a
//! seed, a surface or a `seg2bmap` pixel. Only the blocks an edge crosses and
//! the image's frame are read pixel by pixel.
//!
//! When only Boundary IoU is computed, [`scan_seeds`] finds the seeds alone
//! by word operations on difference bits (see `seeds_of`), and the words of
//! each row that hold one id.

use super::bits::{Bits, pack};
use crate::metrics::{Label, Slots};

/// The effective label of a pixel that belongs to no class.
pub(crate) const NONE: u32 = u32::MAX;

/// Columns per block of the skip test.
const CHUNK: usize = 32;

/// A set of pixels in row-major order: their columns, and where each row's
/// run of columns starts.
#[derive(Debug, Clone, Default)]
pub(crate) struct PixelList {
    cols: Vec<u32>,
    /// `(row, index of its first column in cols)`, rows ascending.
    rows: Vec<(usize, usize)>,
}

impl PixelList {
    fn clear(&mut self) {
        self.cols.clear();
        self.rows.clear();
    }

    /// Appends pixel `(r, c)`; pixels come in row-major order.
    #[inline]
    fn push(&mut self, r: usize, c: usize) {
        if self.rows.last().map(|&(row, _)| row) != Some(r) {
            self.rows.push((r, self.cols.len()));
        }
        self.cols.push(c as u32);
    }

    /// The number of pixels.
    pub(crate) fn len(&self) -> usize {
        self.cols.len()
    }

    /// Whether the set is empty.
    pub(crate) fn is_empty(&self) -> bool {
        self.cols.is_empty()
    }

    /// The rows that hold pixels, with their columns (ascending).
    pub(crate) fn row_runs(&self) -> impl Iterator<Item = (usize, &[u32])> + '_ {
        self.rows.iter().enumerate().map(|(k, &(r, start))| {
            let end = self.rows.get(k + 1).map_or(self.cols.len(), |&(_, s)| s);
            (r, &self.cols[start..end])
        })
    }

    /// Every pixel `(row, column)` in row-major order.
    pub(crate) fn pixels(&self) -> impl Iterator<Item = (usize, usize)> + '_ {
        self.row_runs()
            .flat_map(|(r, cols)| cols.iter().map(move |&c| (r, c as usize)))
    }

    /// The bounding box `[row0, row1, col0, col1]` (inclusive) of a
    /// non-empty set.
    pub(crate) fn bbox(&self) -> Option<[usize; 4]> {
        let (r0, r1) = (self.rows.first()?.0, self.rows.last()?.0);
        let c0 = self.row_runs().map(|(_, c)| c[0]).min()? as usize;
        let c1 = self.row_runs().map(|(_, c)| c[c.len() - 1]).max()? as usize;
        Some([r0, r1, c0, c1])
    }
}

/// One class's pixel sets in the annotation (`[0]`) and the prediction
/// (`[1]`).
#[derive(Debug, Clone, Default)]
pub(crate) struct ClassPixels {
    /// Surface pixels of `G_c` and `P_c`.
    pub(crate) surface: [PixelList; 2],
    /// `seg2bmap` pixels of `G_c` and `P_c`.
    pub(crate) edges: [PixelList; 2],
}

/// What [`scan_pair`] finds, in reusable buffers.
#[derive(Debug, Clone, Default)]
pub(crate) struct PairScan {
    /// Per class.
    pub(crate) classes: Vec<ClassPixels>,
    /// The classes with a pixel in some list (to clear them cheaply).
    touched: Vec<usize>,
    /// Boundary IoU's seeds of the annotation and of the prediction: the
    /// pixels off the frame with an 8-neighbour of another id.
    pub(crate) seeds: [Bits; 2],
    /// Per mask, the 64-column words of each row known to hold one id (bit
    /// `j` of row `r`: columns `64j .. 64j + 64` of row `r`), so that the
    /// band counts take them whole. [`scan_seeds`] fills them; [`scan_pair`]
    /// leaves them empty (nothing known).
    pub(crate) uniform: [Bits; 2],
    /// Working rows of [`scan_seeds`].
    rows: SeedRows,
}

impl PairScan {
    #[inline]
    fn lists(&mut self, class: u32) -> &mut ClassPixels {
        let c = class as usize;
        let p = &mut self.classes[c];
        if p.surface.iter().chain(&p.edges).all(PixelList::is_empty) {
            self.touched.push(c);
        }
        &mut self.classes[c]
    }
}

/// Scans a validated pair: `G_c = [G = c]`, `P_c = [P = c]` without the
/// pixels annotated with the ignore id (labels that are no class belong to
/// no list); the seeds come from the raw ids of each mask.
pub(crate) fn scan_pair<L: Label>(
    pred: &[L],
    gt: &[L],
    rows: usize,
    cols: usize,
    slots: &Slots,
    out: &mut PairScan,
) {
    let n = slots.classes();
    for c in std::mem::take(&mut out.touched) {
        let p = &mut out.classes[c];
        p.surface
            .iter_mut()
            .chain(&mut p.edges)
            .for_each(PixelList::clear);
    }
    out.classes.resize_with(n, ClassPixels::default);
    let class_of = |l: L| {
        let id = l.id();
        if id < n { id as u32 } else { NONE }
    };
    let eff_gt = |i: usize| {
        if slots.is_ignore(gt[i]) {
            NONE
        } else {
            class_of(gt[i])
        }
    };
    let eff_pred = |i: usize| {
        if slots.is_ignore(gt[i]) {
            NONE
        } else {
            class_of(pred[i])
        }
    };
    let words = cols.div_ceil(64);
    out.uniform.iter_mut().for_each(|u| u.reset(rows, words));
    let mut seeds = std::mem::take(&mut out.seeds);
    let img = Image { rows, cols };
    let [gt_seeds, pred_seeds] = &mut seeds;
    img.scan(gt, None, None, eff_gt, 0, gt_seeds, out);
    img.scan(pred, Some(gt), Some(gt_seeds), eff_pred, 1, pred_seeds, out);
    out.seeds = seeds;
}

/// Finds only Boundary IoU's seeds of a pair (the raw ids of each mask, as
/// [`scan_pair`] finds them) and the words of each row that hold one id;
/// the per-class lists are left as they are (stale).
pub(crate) fn scan_seeds<L: Label>(
    pred: &[L],
    gt: &[L],
    rows: usize,
    cols: usize,
    out: &mut PairScan,
) {
    let [gs, ps] = &mut out.seeds;
    let [gu, pu] = &mut out.uniform;
    seeds_of(gt, rows, cols, gs, gu, &mut out.rows);
    seeds_of(pred, rows, cols, ps, pu, &mut out.rows);
}

/// The seeds of one mask (pixels off the frame with an 8-neighbour of
/// another id) and its words of one id, by word operations on two kinds of
/// difference bits, each pair of pixels compared once: `h` (pixel `c`
/// differs from `c + 1` of its row) and `v` (pixel `c` of row `r` differs
/// from pixel `c` of row `r + 1`). Pixel `(r, c)` is a seed exactly when it
/// is `c` or `c + 1` of a set `h` bit of row `r`, or within one column of a
/// set `v` bit between rows `r` and `r ± 1`: a diagonal neighbour `(r + 1,
/// c + 1)` of another id either differs from `(r, c + 1)` (a `v` bit one
/// column over) or `(r, c + 1)` differs from `(r, c)` (an `h` bit), and
/// conversely a `v` bit at `c + 1` makes `(r + 1, c + 1)` or `(r, c + 1)`
/// differ from `(r, c)`. Rows equal to the next skip their `v` bits by one
/// slice compare.
fn seeds_of<L: Label>(
    raw: &[L],
    rows: usize,
    cols: usize,
    seeds: &mut Bits,
    uniform: &mut Bits,
    work: &mut SeedRows,
) {
    seeds.reset(rows, cols);
    let words = cols.div_ceil(64);
    uniform.reset(rows, words);
    if rows == 0 || cols == 0 {
        return;
    }
    let row = |r: usize| &raw[r * cols..(r + 1) * cols];
    let SeedRows {
        h,
        h_next,
        v_above,
        v_below,
        vert,
    } = work;
    for b in [
        &mut *h,
        &mut *h_next,
        &mut *v_above,
        &mut *v_below,
        &mut *vert,
    ] {
        b.clear();
        b.resize(words, 0);
    }
    // The bits of a word's columns.
    let valid = |j: usize| {
        let len = (cols - 64 * j).min(64);
        if len == 64 {
            u64::MAX
        } else {
            (1u64 << len) - 1
        }
    };
    // Row r's pairs are in `h` at the top of the loop; whether `h` and
    // `v_above` are all zero.
    let mut h_zero = pairs(row(0), h, uniform.row_mut(0));
    let mut above_zero = true;
    for r in 0..rows {
        let x = row(r);
        let (mut next_zero, mut below_zero) = (true, true);
        if r + 1 < rows {
            // Row r + 1's pairs and words, then its differences to row r:
            // none when the rows are equal, one compare for a word that
            // holds one id in both rows.
            let y = row(r + 1);
            if x == y {
                h_next.copy_from_slice(h);
                next_zero = h_zero;
                uniform.copy_row(r, r + 1);
                v_below.fill(0);
            } else {
                next_zero = pairs(y, h_next, uniform.row_mut(r + 1));
                for (j, w) in v_below.iter_mut().enumerate() {
                    let (lo, hi) = (64 * j, (64 * j + 64).min(cols));
                    *w = if uniform.get(r, j) && uniform.get(r + 1, j) {
                        if x[lo] == y[lo] { 0 } else { valid(j) }
                    } else if same(&x[lo..hi], &y[lo..hi]) {
                        0
                    } else {
                        ne_bits(&x[lo..hi], &y[lo..hi])
                    };
                    below_zero &= *w == 0;
                }
            }
        } else {
            v_below.fill(0);
        }
        let inner = r > 0 && r + 1 < rows && cols >= 3;
        if inner && !(h_zero && above_zero && below_zero) {
            seed_row(h, v_above, v_below, vert, cols, seeds.row_mut(r));
        }
        // Down one row.
        std::mem::swap(h, h_next);
        h_zero = next_zero;
        std::mem::swap(v_above, v_below);
        above_zero = below_zero;
    }
}

/// Row `r`'s seeds into `out` from its pairs `h` and its differences to
/// the rows above and below (`vert` a working row).
fn seed_row(
    h: &[u64],
    v_above: &[u64],
    v_below: &[u64],
    vert: &mut [u64],
    cols: usize,
    out: &mut [u64],
) {
    for (o, (a, b)) in vert.iter_mut().zip(v_above.iter().zip(v_below)) {
        *o = a | b;
    }
    // Bit c from c − 1 (`<< 1`, carrying the previous word's top bit) and
    // from c + 1 (`>> 1`, carrying the next word's low bit).
    let mut prev = (0u64, 0u64);
    for j in 0..out.len() {
        let (hj, vj) = (h[j], vert[j]);
        let next = vert.get(j + 1).map_or(0, |&n| n << 63);
        out[j] =
            hj | (hj << 1) | (prev.0 >> 63) | vj | (vj << 1) | (prev.1 >> 63) | (vj >> 1) | next;
        prev = (hj, vj);
    }
    // Only the pixels off the frame: columns 1 ..= cols − 2.
    out[0] &= !1;
    let last = cols - 1;
    out[last / 64] &= (1u64 << (last % 64)) - 1;
}

/// The differences of each pixel of a row `x` to the next (`h`, bit `k`
/// of word `j` for columns `64j + k` and `64j + k + 1`) and the words that
/// hold one id (set in `uniform_row`); whether `h` is all zero.
fn pairs<L: Label>(x: &[L], h: &mut [u64], uniform_row: &mut [u64]) -> bool {
    let cols = x.len();
    let one_id = |w: &[L]| w.iter().fold(true, |a, &y| a & (y == w[0]));
    let mut zero = true;
    for (j, w) in h.iter_mut().enumerate() {
        let lo = 64 * j;
        let end = (lo + 64).min(cols);
        let hi = (lo + 64).min(cols - 1);
        if one_id(&x[lo..end]) {
            // Only the pair across to the next word can differ.
            *w = if hi == lo + 64 {
                u64::from(x[hi - 1] != x[hi]) << 63
            } else {
                0
            };
            uniform_row[j / 64] |= 1 << (j % 64);
        } else {
            *w = ne_bits(&x[lo..hi], &x[lo + 1..=hi]);
        }
        zero &= *w == 0;
    }
    zero
}

/// Per-row difference bits of [`seeds_of`], reused across masks.
#[derive(Debug, Clone, Default)]
pub(crate) struct SeedRows {
    h: Vec<u64>,
    h_next: Vec<u64>,
    v_above: Vec<u64>,
    v_below: Vec<u64>,
    /// `v_above | v_below`.
    vert: Vec<u64>,
}

/// Whether two slices of equal length (at most 64) are equal: a whole
/// word is compared as arrays of a length known here, inline.
#[inline]
fn same<L: Label>(a: &[L], b: &[L]) -> bool {
    match (<&[L; 64]>::try_from(a), <&[L; 64]>::try_from(b)) {
        (Ok(a), Ok(b)) => a.iter().zip(b).fold(true, |e, (x, y)| e & (x == y)),
        _ => a == b,
    }
}

/// Bit `k` set where `a[k] != b[k]` (slices of equal length, at most 64).
#[inline]
fn ne_bits<L: Label>(a: &[L], b: &[L]) -> u64 {
    let mut flags = [0u8; 64];
    // A whole word has a length known here, so the compares vectorise.
    if let (Ok(a), Ok(b)) = (<&[L; 64]>::try_from(a), <&[L; 64]>::try_from(b)) {
        for k in 0..64 {
            flags[k] = u8::from(a[k] != b[k]);
        }
    } else {
        for (f, (x, y)) in flags.iter_mut().zip(a.iter().zip(b)) {
            *f = u8::from(x != y);
        }
    }
    pack(&flags)
}

/// The shape of the pair.
#[derive(Debug, Clone, Copy)]
struct Image {
    rows: usize,
    cols: usize,
}

impl Image {
    /// Scans one mask `raw` whose effective labels are `eff` (side 0 the
    /// annotation, 1 the prediction); `guard` is a second mask the
    /// effective labels also depend on (the annotation's ignore pixels),
    /// and `guard_seeds` its seeds.
    #[allow(clippy::too_many_arguments)]
    fn scan<L: Label, F: Fn(usize) -> u32>(
        self,
        raw: &[L],
        guard: Option<&[L]>,
        guard_seeds: Option<&Bits>,
        eff: F,
        side: usize,
        seeds: &mut Bits,
        out: &mut PairScan,
    ) {
        let Image { rows, cols } = self;
        seeds.reset(rows, cols);
        let flat_rows =
            |x: &[L], r: usize| self.flat_with_next(x, r - 1) && self.flat_with_next(x, r);
        for r in 0..rows {
            if r == 0 || r + 1 == rows || cols < 3 {
                for c in 0..cols {
                    self.frame_pixel(r, c, &eff, side, out);
                }
                continue;
            }
            self.frame_pixel(r, 0, &eff, side, out);
            if flat_rows(raw, r) && guard.is_none_or(|g| flat_rows(g, r)) {
                self.frame_pixel(r, cols - 1, &eff, side, out);
                continue;
            }
            let mut s = 1;
            while s < cols - 1 {
                let e = (s + CHUNK).min(cols - 1);
                let flat =
                    self.uniform(raw, r, s, e) && guard.is_none_or(|g| self.uniform(g, r, s, e));
                if !flat {
                    let mut changes = [false; CHUNK];
                    self.changes(raw, r, s, e, &mut changes);
                    let changed = changes
                        .iter()
                        .enumerate()
                        .fold(0u64, |m, (k, &f)| m | (u64::from(f) << k));
                    seeds.or_bits(r, s, changed);
                    // The pixels whose ids or whose annotation's ids (the
                    // ignore pixels) change around them: only those can
                    // reach a list.
                    let mut todo = changed | guard_seeds.map_or(0, |g| g.bits(r, s, e - s));
                    while todo != 0 {
                        let k = todo.trailing_zeros() as usize;
                        todo &= todo - 1;
                        self.inner_pixel(r, s + k, &eff, side, out);
                    }
                }
                s = e;
            }
            self.frame_pixel(r, cols - 1, &eff, side, out);
        }
    }

    /// Whether row `r` holds one id and row `r + 1` the same ids (compared
    /// as slices, which the standard library does with `memcmp`).
    #[inline]
    fn flat_with_next<L: Label>(self, raw: &[L], r: usize) -> bool {
        let cols = self.cols;
        let row = &raw[r * cols..(r + 1) * cols];
        row[..cols - 1] == row[1..] && *row == raw[(r + 1) * cols..(r + 2) * cols]
    }

    /// Whether rows `r − 1 ..= r + 1`, columns `s − 1 ..= e` hold one id.
    #[inline]
    fn uniform<L: Label>(self, raw: &[L], r: usize, s: usize, e: usize) -> bool {
        let cols = self.cols;
        let v = raw[(r - 1) * cols + s - 1];
        let mut differs = false;
        for rr in r - 1..=r + 1 {
            let row = &raw[rr * cols + s - 1..=rr * cols + e];
            // A whole block has a length known here, so the compiler
            // unrolls its compares.
            differs |= match <&[L; CHUNK + 2]>::try_from(row) {
                Ok(block) => block.iter().fold(false, |a, &x| a | (x != v)),
                Err(_) => row.iter().fold(false, |a, &x| a | (x != v)),
            };
        }
        !differs
    }

    /// Marks in `out[k]` whether pixel `(r, s + k)` (off the frame) has an
    /// 8-neighbour of another id, for `s + k < e` (branch-free, so the
    /// compiler vectorises it).
    #[inline]
    fn changes<L: Label>(self, raw: &[L], r: usize, s: usize, e: usize, out: &mut [bool; CHUNK]) {
        let cols = self.cols;
        let row = |rr: usize| &raw[rr * cols + s - 1..rr * cols + e + 1];
        let (a, b, d) = (row(r - 1), row(r), row(r + 1));
        // A whole block (a constant length, unrolled) or the last, shorter one.
        if e - s == CHUNK {
            mark_changes(a, b, d, CHUNK, out);
        } else {
            mark_changes(a, b, d, e - s, out);
        }
    }

    /// The lists of a pixel off the frame (all eight neighbours exist)
    /// whose neighbourhood changes.
    #[inline]
    fn inner_pixel<F: Fn(usize) -> u32>(
        self,
        r: usize,
        c: usize,
        eff: &F,
        side: usize,
        out: &mut PairScan,
    ) {
        let cols = self.cols;
        let i = r * cols + c;
        let (up, down) = (i - cols, i + cols);
        let e = eff(i);
        let (east, south, south_east) = (eff(i + 1), eff(down), eff(down + 1));
        if e != NONE && (east != e || south != e || eff(up) != e || eff(i - 1) != e) {
            out.lists(e).surface[side].push(r, c);
        }
        push_edges(e, &[east, south, south_east], r, c, side, out);
    }

    /// A pixel on the image's frame: always on its class's surface; its
    /// `seg2bmap` neighbours as DAVIS takes them at the last row and column.
    #[inline]
    fn frame_pixel<F: Fn(usize) -> u32>(
        self,
        r: usize,
        c: usize,
        eff: &F,
        side: usize,
        out: &mut PairScan,
    ) {
        let Image { rows, cols } = self;
        let i = r * cols + c;
        let e = eff(i);
        if e != NONE {
            out.lists(e).surface[side].push(r, c);
        }
        let (last_row, last_col) = (r + 1 == rows, c + 1 == cols);
        match (last_row, last_col) {
            (true, true) => {}
            (true, false) => push_edges(e, &[eff(i + 1)], r, c, side, out),
            (false, true) => push_edges(e, &[eff(i + cols)], r, c, side, out),
            (false, false) => push_edges(
                e,
                &[eff(i + 1), eff(i + cols), eff(i + cols + 1)],
                r,
                c,
                side,
                out,
            ),
        }
    }
}

/// `out[k]` = whether pixel `k + 1` of row `b` differs from one of its 8
/// neighbours in rows `a`, `b` and `d` (each `len + 2` long).
#[inline(always)]
fn mark_changes<L: Label, const N: usize>(
    a: &[L],
    b: &[L],
    d: &[L],
    len: usize,
    out: &mut [bool; N],
) {
    let (a0, a1, a2) = (&a[..len], &a[1..=len], &a[2..len + 2]);
    let (b0, b1, b2) = (&b[..len], &b[1..=len], &b[2..len + 2]);
    let (d0, d1, d2) = (&d[..len], &d[1..=len], &d[2..len + 2]);
    let o = &mut out[..len];
    for k in 0..len {
        let v = b1[k];
        o[k] = (a0[k] != v)
            | (a1[k] != v)
            | (a2[k] != v)
            | (b0[k] != v)
            | (b2[k] != v)
            | (d0[k] != v)
            | (d1[k] != v)
            | (d2[k] != v);
    }
}

/// `seg2bmap` for every class at once: pixel `(r, c)` of label `e` is on
/// the map of class `k` when `[e = k]` differs from `[n = k]` for one of
/// its compared neighbours `n`, i.e. on `e`'s map when a neighbour differs
/// from `e`, and on the map of every other class a neighbour holds.
#[inline]
fn push_edges(e: u32, near: &[u32], r: usize, c: usize, side: usize, out: &mut PairScan) {
    if e != NONE && near.iter().any(|&x| x != e) {
        out.lists(e).edges[side].push(r, c);
    }
    for (k, &x) in near.iter().enumerate() {
        if x != e && x != NONE && !near[..k].contains(&x) {
            out.lists(x).edges[side].push(r, c);
        }
    }
}
