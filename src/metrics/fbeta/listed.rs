//! The sparse evaluation along the pass's list of disagreeing runs, the
//! evaluator's path: the same values as the per-pixel evaluation of
//! `sparse` (its reference, held to it bit for bit by the tests), computed
//! with less work per pixel.
//!
//! - **`EA` from a sliding tap mask.** Along a run of missed pixels the 7×7
//!   neighbourhood moves one column at a time: the `k²` bits "`Et ≠ 0` at
//!   this tap" shift by one and take in one new column of `k` memoised `Et`
//!   values. `EA` is the sum of the kernel's taps at the set bits, added in
//!   ascending bit order — row by row, the direct sum's order, so the same
//!   bits. A mask of every tap (inside a missed region) is one constant,
//!   and the sums of the other masks met are cached by mask.
//! - **Nearest annotation pixels from the transform's first pass**
//!   ([`nearest_by_columns`]): `O(d)` reads for a pixel `d` away, so a
//!   false positive far from the annotation no longer forces the window's
//!   whole distance transform. Only when the reads of one class-image
//!   exceed [`READS_PER_PIXEL`] times its window's area is the transform
//!   completed (and used from then on): the same answers either way.

use super::columns::{nearest_by_columns, run_squared_distances};
use super::{FbetaParams, FbetaScratch, LOCAL_SEARCH_MAX, Rect, UNKNOWN, alpha};
use crate::metrics::edt::nearest_feature_local;
use crate::metrics::exact_sum::ExactSum;

/// Entries of the cache of tap sums (direct-mapped by a hash of the mask).
const TAP_CACHE: usize = 1 << 12;

/// Column reads of the nearest-pixel searches per window pixel after which
/// the whole transform is computed instead (a read costs a fraction of a
/// transform's pixel).
const READS_PER_PIXEL: u64 = 4;

/// Radius of the square searches for a false positive before the window's
/// first pass is computed (a distance below 5 settles within it).
const FALSE_POSITIVE_SQUARE: usize = 4;

/// A mask no kernel of at most 63 taps has: an empty cache entry.
const NO_MASK: u64 = u64::MAX;

/// Which rows of the `Et` memo the current window has cleared: the memo is
/// cleared a row at a time when the missed pixels first need it, not over
/// the whole window.
#[derive(Debug, Clone, Default)]
pub(super) struct MemoRows {
    /// Per row, the window (epoch) that last cleared it.
    cleared: Vec<u32>,
    epoch: u32,
}

impl MemoRows {
    /// A new window of `h` rows: no row cleared.
    fn start(&mut self, h: usize) {
        self.epoch = self.epoch.wrapping_add(1);
        if self.epoch == 0 {
            self.cleared.fill(0);
            self.epoch = 1;
        }
        if self.cleared.len() < h {
            self.cleared.resize(h, 0);
        }
    }

    /// Whether row `r` is met for the first time in this window (and is
    /// then to be cleared).
    #[inline]
    fn first_use(&mut self, r: usize) -> bool {
        let first = self.cleared[r] != self.epoch;
        self.cleared[r] = self.epoch;
        first
    }
}

/// Sums of the kernel's taps by mask of taps, for kernels of fewer than 64
/// taps.
#[derive(Debug, Clone, Default)]
pub(super) struct TapSums {
    /// `(side, σ bits)` of the kernel summed.
    kernel: Option<(usize, u64)>,
    /// The mask of every tap, and its sum.
    all: u64,
    full: f64,
    cache: Vec<(u64, f64)>,
}

impl TapSums {
    /// Ready for the `k × k` kernel `kern` (row-major) of width `σ`.
    fn prepare(&mut self, k: usize, sigma: f64, kern: &[f64]) {
        if self.kernel == Some((k, sigma.to_bits())) {
            return;
        }
        self.kernel = Some((k, sigma.to_bits()));
        self.all = (1u64 << (k * k)) - 1;
        self.full = Self::sum(self.all, kern);
        self.cache.clear();
        self.cache.resize(TAP_CACHE, (NO_MASK, 0.0));
    }

    /// `Σ kern[b]` over the set bits `b` of `mask`, ascending from `0.0`:
    /// the taps in the order the direct sum adds them.
    fn sum(mask: u64, kern: &[f64]) -> f64 {
        let (mut ea, mut m) = (0.0, mask);
        while m != 0 {
            ea += kern[m.trailing_zeros() as usize];
            m &= m - 1;
        }
        ea
    }

    /// [`TapSums::sum`] of `mask`, from the cache when it holds it.
    #[inline]
    fn get(&mut self, mask: u64, kern: &[f64]) -> f64 {
        if mask == self.all {
            return self.full;
        }
        let slot = (mask.wrapping_mul(0x9E37_79B9_7F4A_7C15) >> 52) as usize % TAP_CACHE;
        let (key, v) = self.cache[slot];
        if key == mask {
            return v;
        }
        let v = Self::sum(mask, kern);
        self.cache[slot] = (mask, v);
        v
    }
}

impl FbetaScratch {
    /// `(FNw, FPw)` of class `class` over its listed disagreeing pixels, in
    /// window coordinates of `win` (its crop, `h × w`, filled), with the
    /// 2-D kernel and the memo of `Et` already set up by the caller.
    pub(super) fn listed_sparse_errors(
        &mut self,
        class: u16,
        win: Rect,
        h: usize,
        w: usize,
        params: &FbetaParams,
    ) -> (f64, f64) {
        let k = params.kernel_size;
        let sliding = k * k < 64;
        if sliding {
            let kern = &self.kernel.as_ref().expect("set by the caller").2;
            self.taps.prepare(k, params.sigma, kern);
        }
        self.columns_ready = false;
        self.search_reads = 0;
        self.memo_rows.start(h);
        let a = alpha();
        let class = u32::from(class);
        let (mut fnw, mut fpw) = self.take_sums();
        let list = std::mem::take(&mut self.extents.disagreements);
        for d in &list {
            let is_missed = d.gt == class;
            if !is_missed && d.pred != class {
                continue;
            }
            let r = d.r as usize - win.r0;
            let (c0, c1) = (d.c0 as usize - win.c0, d.c1 as usize - win.c0);
            if !is_missed {
                self.false_positive_run(r, (c0, c1), h, w, a, &mut fpw);
            } else if sliding {
                self.missed_run(r, c0, c1, h, w, k, &mut fnw);
            } else {
                self.clear_memo_rows(r, k / 2, h, w);
                for c in c0..c1 {
                    fnw.add_value(1.0f64.min(self.ea_at(r, c, h, w, k / 2, k)));
                }
            }
        }
        self.extents.disagreements = list;
        let sums = (fnw.value(), fpw.value());
        self.sums = [fnw, fpw];
        sums
    }

    /// Adds `min(1, EA)` of the missed pixels `c0..c1` of window row `r` to
    /// `fnw`, `EA` from the sliding mask of the `k × k` taps (bit
    /// `ki·k + kj` = tap `(ki, kj)`, `k² < 64`).
    #[allow(clippy::too_many_arguments)]
    fn missed_run(
        &mut self,
        r: usize,
        c0: usize,
        c1: usize,
        h: usize,
        w: usize,
        k: usize,
        fnw: &mut ExactSum,
    ) {
        let (half, last) = (k / 2, k - 1);
        self.clear_memo_rows(r, half, h, w);
        let last_col = (0..k).fold(0u64, |m, ki| m | 1 << (ki * k + last));
        let mut mask = 0u64;
        for kj in 0..last {
            mask |= self.tap_column(r, (c0 + kj).checked_sub(half), h, w, k) << kj;
        }
        for c in c0..c1 {
            mask |= self.tap_column(r, Some(c + half), h, w, k) << last;
            let kern = &self.kernel.as_ref().expect("set by the caller").2;
            fnw.add_value(1.0f64.min(self.taps.get(mask, kern)));
            mask = (mask >> 1) & !last_col;
        }
    }

    /// Clears the memo's rows `r − half ..= r + half` (within the window)
    /// that this window has not cleared yet.
    fn clear_memo_rows(&mut self, r: usize, half: usize, h: usize, w: usize) {
        for rr in r.saturating_sub(half)..(r + half + 1).min(h) {
            if self.memo_rows.first_use(rr) {
                self.et_memo[rr * w..(rr + 1) * w].fill(UNKNOWN);
            }
        }
    }

    /// The bits `ki·k` (`ki = 0..k`) set where `Et ≠ 0` in window column
    /// `cc`, rows `r − k/2 ..= r + k/2`; 0 outside the window (zero padding).
    #[inline]
    fn tap_column(&mut self, r: usize, cc: Option<usize>, h: usize, w: usize, k: usize) -> u64 {
        let Some(cc) = cc.filter(|&v| v < w) else {
            return 0;
        };
        let half = k / 2;
        let mut bits = 0u64;
        for ki in 0..k {
            let Some(rr) = (r + ki).checked_sub(half).filter(|&v| v < h) else {
                continue;
            };
            bits |= u64::from(self.et_by_columns(rr, cc, h, w)) << (ki * k);
        }
        bits
    }

    /// `Et` at one window pixel (0 or 1, memoised), the nearest annotation
    /// pixel found by [`nearest_by_columns`].
    #[inline]
    fn et_by_columns(&mut self, r: usize, c: usize, h: usize, w: usize) -> u8 {
        let i = r * w + c;
        let m = self.et_memo[i];
        if m != UNKNOWN {
            return m;
        }
        let v = if self.y[i] {
            u8::from(self.e[i])
        } else {
            let near = if self.columns_ready {
                self.nearest_in_budget(r, c, w)
            } else if self.full_edt {
                None
            } else {
                nearest_feature_local(&self.y, h, w, r, c, LOCAL_SEARCH_MAX)
            };
            let j = match near {
                Some((_, rr, cc)) => rr * w + cc,
                None => self.nearest_by_transform(r, c, h, w).1,
            };
            u8::from(self.e[j])
        };
        self.et_memo[i] = v;
        v
    }

    /// Adds the importance `B = 2 − exp(α·Δ)` of the false positives
    /// `c0..c1` of window row `r` to `fpw`. Near pixels by square searches
    /// on the window; from the first one that does not settle on, by the
    /// window's first pass: the two ends of the run by column reads, the rest
    /// from the lower envelope of the columns within reach of the run
    /// (`O(run + reach)`, not `O(run · reach)`).
    fn false_positive_run(
        &mut self,
        r: usize,
        (c0, c1): (usize, usize),
        h: usize,
        w: usize,
        a: f64,
        fpw: &mut ExactSum,
    ) {
        let importance = |d2: u64| 2.0 - (a * (d2 as f64).sqrt()).exp();
        let mut c = c0;
        if !self.columns_ready && !self.full_edt {
            while c < c1 {
                match nearest_feature_local(&self.y, h, w, r, c, FALSE_POSITIVE_SQUARE) {
                    Some((d2, _, _)) => fpw.add_value(importance(d2)),
                    None => break,
                }
                c += 1;
            }
            if c == c1 {
                return;
            }
            self.dt.fill_columns(&self.y, h, w);
            self.columns_ready = true;
        }
        let ends = if c + 2 < c1 && self.searches_in_budget() && h.max(w) < 1 << 20 {
            let cols = self.dt.column_rows();
            let (first, n1) = nearest_by_columns(cols, w, r, c, false);
            let (last, n2) = nearest_by_columns(cols, w, r, c1 - 1, false);
            self.search_reads += n1 + n2;
            first.zip(last)
        } else {
            None
        };
        if let Some(((d2a, _, _), (d2b, _, _))) = ends {
            let up = |d2: u64| d2.isqrt() as usize + 1;
            let reach = (up(d2a) + up(d2b) + (c1 - 1 - c)) / 2 + 1;
            let row = &self.dt.column_rows()[r * w..(r + 1) * w];
            if run_squared_distances(row, r, (c, c1), reach, &mut self.env, &mut self.run_d2) {
                self.search_reads += (c1 - c + 2 * reach) as u64;
                for &d2 in &self.run_d2 {
                    fpw.add_value(importance(d2));
                }
                return;
            }
        }
        for c in c..c1 {
            fpw.add_value(importance(self.squared_distance_by_columns(r, c, h, w)));
        }
    }

    /// Whether the searches may still read columns (the transform is not
    /// complete and they stayed within their budget).
    fn searches_in_budget(&self) -> bool {
        !self.full_edt && self.search_reads <= READS_PER_PIXEL * self.et_memo.len() as u64
    }

    /// The nearest annotation pixel of `(r, c)` by [`nearest_by_columns`]
    /// within the budget; `None` after it (or when the window has no
    /// annotation): the transform answers instead.
    fn nearest_in_budget(&mut self, r: usize, c: usize, w: usize) -> Option<(u64, usize, usize)> {
        if !self.searches_in_budget() {
            return None;
        }
        let (near, reads) = nearest_by_columns(self.dt.column_rows(), w, r, c, true);
        self.search_reads += reads;
        near
    }

    /// The squared distance from `(r, c)` to the nearest annotation pixel:
    /// by [`nearest_by_columns`] within the budget, else from the transform.
    fn squared_distance_by_columns(&mut self, r: usize, c: usize, h: usize, w: usize) -> u64 {
        if self.searches_in_budget() {
            let (near, reads) = nearest_by_columns(self.dt.column_rows(), w, r, c, false);
            self.search_reads += reads;
            if let Some((d2, _, _)) = near {
                return d2;
            }
        }
        self.nearest_by_transform(r, c, h, w).0
    }
}
