//! The sparse evaluation: the measure at the disagreeing pixels alone, `EA`
//! as the direct 7×7 sum at each missed annotation pixel (with `Et`
//! memoised) and `Δ`, `idx` from a local nearest-pixel search.

use ndarray::ArrayView2;

use super::{
    DENSE_COST_PER_PIXEL, FbetaParams, FbetaPath, FbetaResult, FbetaScratch, LOCAL_SEARCH_MAX,
    Rect, SPARSE_COST_FALSE_POSITIVE, SPARSE_COST_MISSED, UNKNOWN, alpha,
};
use crate::metrics::edt::nearest_feature_local;
use crate::metrics::filter::kernel_of;
use crate::metrics::label::Label;

impl FbetaScratch {
    /// Class `c` (present in the annotation, not the ignore id) on `win`.
    ///
    /// With `listed`, the disagreeing pixels are read from the list the
    /// pair's one pass made ([`Extents::disagreements`](super::window::Extents))
    /// instead of found by scanning the window: the same pixels, so the same
    /// sums bit for bit (they are exact, whatever the order).
    #[allow(clippy::too_many_arguments)]
    pub(super) fn class_on_window<L: Label>(
        &mut self,
        pred: ArrayView2<L>,
        gt: ArrayView2<L>,
        class: u16,
        ignore: Option<u16>,
        mut win: Rect,
        params: &FbetaParams,
        listed: bool,
    ) -> FbetaResult {
        let sum_y = self.extents.gt_count[usize::from(class)] as f64;
        if win.area() == 0 {
            // Prediction equals annotation everywhere: Ew = 0.
            return FbetaResult::from_weighted_errors(sum_y, 0.0, 0.0, params);
        }
        if !self.fill_window(pred, gt, class, ignore, win) {
            // Cannot happen (the window always holds annotation pixels), but
            // the whole image is always right.
            win = Rect {
                r0: 0,
                r1: self.extents.rows,
                c0: 0,
                c1: self.extents.cols,
            };
            self.fill_window(pred, gt, class, ignore, win);
        }
        let (h, w) = (win.r1 - win.r0, win.c1 - win.c0);
        // Dense (EDT and filter over the window) or sparse (only at the
        // disagreeing pixels): both exact. The choice rests on quantities
        // that do not depend on the crop flag (the disagreeing pixels all lie
        // in the crop), so crop and whole image still agree bit for bit.
        let listed = listed && self.crop && win == self.crop_window(usize::from(class), params);
        let (missed, false_pos) = if listed {
            self.listed_disagreements(class)
        } else {
            self.disagreements()
        };
        let crop_area = self.crop_window(usize::from(class), params).area() as u64;
        let dense = match self.path {
            FbetaPath::Auto => {
                SPARSE_COST_MISSED * missed + SPARSE_COST_FALSE_POSITIVE * false_pos
                    >= DENSE_COST_PER_PIXEL * crop_area
            }
            FbetaPath::Dense => true,
            FbetaPath::Sparse => false,
        };
        if dense {
            return self.dense_on_window(sum_y, h, w, params);
        }
        let k = params.kernel_size;
        let half = k / 2;
        if self
            .kernel
            .as_ref()
            .is_none_or(|(size, sigma, _)| *size != k || *sigma != params.sigma)
        {
            let kern = kernel_of(k, params.sigma);
            self.kernel = Some((k, params.sigma, kern.iter().copied().collect()));
        }
        // Et is needed only around the missed annotation pixels; memoised
        // (0 or 1 once known, UNKNOWN before: the listed path clears the
        // rows it reads as it meets them).
        if listed {
            self.et_memo.resize(h * w, UNKNOWN);
        } else {
            self.et_memo.clear();
            self.et_memo.resize(h * w, UNKNOWN);
        }
        self.full_edt = false;
        let a = alpha();
        // 5.–8. Only pixels with E = 1 have Ew > 0: there Ew = min(1, EA) on
        // Y (a missed annotation pixel) and B = 2 − exp(α·Δ) off Y.
        let missed_at = |s: &mut Self, r, c| 1.0f64.min(s.ea_at(r, c, h, w, half, k));
        let false_pos_at = |s: &mut Self, r, c| {
            let (d2, _) = s.nearest(r, c, h, w);
            2.0 - (a * (d2 as f64).sqrt()).exp()
        };
        let (fnw, fpw) = if listed {
            self.listed_sparse_errors(class, win, h, w, params)
        } else {
            self.weighted_errors(
                h,
                w,
                |s, r, c, _| missed_at(s, r, c),
                |s, r, c, _| false_pos_at(s, r, c),
            )
        };
        FbetaResult::from_weighted_errors(sum_y, fnw, fpw, params)
    }

    /// `(missed annotation pixels, false positives)` of class `class` from
    /// the pass's list of disagreeing runs.
    fn listed_disagreements(&self, class: u16) -> (u64, u64) {
        let (mut missed, mut false_pos) = (0u64, 0u64);
        for d in &self.extents.disagreements {
            let n = u64::from(d.c1 - d.c0);
            missed += if d.gt == u32::from(class) { n } else { 0 };
            false_pos += if d.pred == u32::from(class) { n } else { 0 };
        }
        (missed, false_pos)
    }

    /// `(missed annotation pixels, false positives)` of the filled window.
    pub(super) fn disagreements(&self) -> (u64, u64) {
        let (mut missed, mut false_pos) = (0u64, 0u64);
        for (&y, &e) in self.y.iter().zip(&self.e) {
            missed += u64::from(e && y);
            false_pos += u64::from(e && !y);
        }
        (missed, false_pos)
    }

    /// `EA(r, c) = Σ K(i, j) · Et(r + i − R, c + j − R)` with zero padding, the
    /// taps summed row by row: the direct 2-D correlation at one pixel (the
    /// Gaussian is symmetric, so correlation = convolution).
    pub(super) fn ea_at(
        &mut self,
        r: usize,
        c: usize,
        h: usize,
        w: usize,
        half: usize,
        k: usize,
    ) -> f64 {
        let mut ea = 0.0;
        for ki in 0..k {
            let Some(rr) = (r + ki).checked_sub(half).filter(|&v| v < h) else {
                continue;
            };
            for kj in 0..k {
                let Some(cc) = (c + kj).checked_sub(half).filter(|&v| v < w) else {
                    continue;
                };
                let et = self.et_at(rr, cc, h, w);
                if et != 0 {
                    let kern = &self.kernel.as_ref().expect("set by the caller").2;
                    ea += kern[ki * k + kj];
                }
            }
        }
        ea
    }

    /// `Et` at one window pixel: `E` there on the annotation, else `E` at the
    /// nearest annotation pixel.
    pub(super) fn et_at(&mut self, r: usize, c: usize, h: usize, w: usize) -> u8 {
        let i = r * w + c;
        let m = self.et_memo[i];
        if m != UNKNOWN {
            return m;
        }
        let v = if self.y[i] {
            u8::from(self.e[i])
        } else {
            let (_, j) = self.nearest(r, c, h, w);
            u8::from(self.e[j])
        };
        self.et_memo[i] = v;
        v
    }

    /// The nearest annotation pixel of window pixel `(r, c)` (not itself an
    /// annotation pixel) as (squared distance, window index), ties → smallest
    /// column, then smallest row (SciPy's rule): the local search of
    /// [`nearest_feature_local`] for near pixels, the exact distance
    /// transform of the whole window (computed once) for far ones.
    pub(super) fn nearest(&mut self, r: usize, c: usize, h: usize, w: usize) -> (u64, usize) {
        if !self.full_edt {
            if let Some((d2, rr, cc)) = nearest_feature_local(&self.y, h, w, r, c, LOCAL_SEARCH_MAX)
            {
                return (d2, rr * w + cc);
            }
        }
        self.nearest_by_transform(r, c, h, w)
    }

    /// [`FbetaScratch::nearest`] from the exact distance transform of the
    /// whole window (computed on first use).
    pub(super) fn nearest_by_transform(
        &mut self,
        r: usize,
        c: usize,
        h: usize,
        w: usize,
    ) -> (u64, usize) {
        if !self.full_edt {
            self.dt.fill(&self.y, h, w);
            self.full_edt = true;
        }
        let (nr, nc) = (self.dt.nearest_rows(), self.dt.nearest_cols());
        let i = r * w + c;
        let (rr, cc) = (nr[i] as usize, nc[i] as usize);
        (self.dt.squared_distance(r, c), rr * w + cc)
    }
}
