//! Weighted F-beta (Margolin, Zelnik-Manor, Tal, CVPR 2014), per image and
//! class, exactly as METRICS.md §2 defines it.
//!
//! With `Y` the annotation of the class and `Ŷ` the prediction (binary, or a
//! map in `[0, 1]`):
//!
//! ```text
//! E = |Ŷ − Y|        Et(x) = E(x) if Y(x) = 1, else E(idx(x))
//! EA = Et ∗ K        (7×7 Gaussian, σ = 5, zero padding, same size)
//! MIN_E_EA = min(E, EA) where Y = 1, else E
//! B = 1 where Y = 1, else 2 − exp(α·Δ),  α = ln(0.5)/5
//! Ew = MIN_E_EA · B
//! TPw = ΣY − Σ_{Y=1} Ew,  FPw = Σ_{Y=0} Ew,  FNw = Σ_{Y=1} Ew
//! R = 1 − mean_{Y=1}(Ew),  P = TPw / (eps + TPw + FPw)
//! F = (1+β²)·(R·P) / (eps + R + β²·P)      (legacy: … + β·P)
//! ```
//!
//! `Δ` and `idx` are the exact distance transform of `Y` and its nearest
//! annotation pixel ([`DistanceTransform`], ties → smallest column, then row).
//! The sums `FNw` and `FPw` are exact ([`ExactSum`]: the exact sum rounded
//! once, as Python's `math.fsum`), so they depend neither on the order of the
//! pixels nor on the image size (a naive left-to-right sum of 10⁴ terms is
//! already off by ~1e-10).
//!
//! Two implementations: [`weighted_fbeta`], the literal reference on the whole
//! image (direct 2-D convolution), and the fast path for label masks,
//! [`weighted_fbeta_class`] / [`weighted_fbeta_all`], which computes on a crop.
//!
//! **Why the crop is exact.** `Ew` is 0 wherever prediction and annotation
//! agree (`E = 0`). For the pixels where they disagree, every value needed
//! lies in the bounding box of `Y ∪ Ŷ` widened by the kernel radius `R`: the
//! box holds every annotation pixel, so distances and nearest pixels inside it
//! are the global ones (the tie rule is translation invariant), and `EA` at an
//! annotation pixel reads only `Et` within `R` of it. For a class covering
//! most of the image (the background) the box of the complement — pixels
//! where annotation or prediction is *not* the class — widened by
//! `max(R, 1)` works the same way: outside it every pixel is annotated and
//! predicted as the class (`Ew = 0`), every pixel outside the class has its
//! nearest class pixel within one pixel of that box, and `EA` again reads only
//! `R` around. Outside the crop the full-image sums would only add zeros,
//! and inside it every `Ew` comes out of the same arithmetic (the same taps
//! in the same order; the crop's edge only ever meets pixels whose `EA` is
//! unused), so the crop gives the full-image result **bit for bit**.
//!
//! **Only where they disagree.** Within the crop, the fast path evaluates the
//! measure at the disagreeing pixels alone: `EA` as the direct 7×7 sum at each
//! missed annotation pixel (the `Et` of its neighbours memoised), and `Δ`,
//! `idx` by searching squares of growing radius `r` around the pixel — a best
//! squared distance below `(r + 1)²` cannot be matched from outside the
//! square, and the key `(Δ², column, row)` applies the tie rule — with the
//! window's exact distance transform as the fallback for far pixels.
//!
//! **Ignored pixels** (fast path, annotation = the ignore id) are not judged:
//! `Y = 0` and `E = 0` there, so they add nothing to `FPw` whatever is
//! predicted; like any pixel outside the annotation they still take the error
//! of their nearest annotation pixel in `Et`. This equals the reference with
//! `Y = 0` and `Ŷ = 0` at those pixels.

use ndarray::{ArrayView2, s};
use serde::{Deserialize, Serialize};

use super::edt::DistanceTransform;
use super::exact_sum::ExactSum;
use super::filter::{GaussianFilter, convolve_same, gaussian_kernel};

/// `f64` machine epsilon (MATLAB's `eps`), used in the P and F denominators.
const EPS: f64 = f64::EPSILON;

/// `α = ln(0.5) / 5` of the pixel importance `B = 2 − exp(α·Δ)`.
fn alpha() -> f64 {
    0.5f64.ln() / 5.0
}

/// The weighted F-beta measure of one class in one image, with the weighted
/// counts it is made of.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct FbetaResult {
    /// Weighted true positives `TPw = ΣY − Σ_{Y=1} Ew`.
    pub tpw: f64,
    /// Weighted false positives `FPw = Σ_{Y=0} Ew`.
    pub fpw: f64,
    /// Weighted false negatives `FNw = Σ_{Y=1} Ew`.
    pub fnw: f64,
    /// Weighted recall `R^w = 1 − mean_{Y=1}(Ew)`.
    pub recall: f64,
    /// Weighted precision `P^w = TPw / (eps + TPw + FPw)`.
    pub precision: f64,
    /// `F^w_β = (1+β²)·R^w·P^w / (eps + R^w + β²·P^w)`.
    pub fbeta: f64,
}

impl FbetaResult {
    /// Steps 8–10 from `ΣY` (annotation pixels, `≥ 1`), `FNw = Σ_{Y=1} Ew` and
    /// `FPw = Σ_{Y=0} Ew`: `TPw = ΣY − FNw`, `R = 1 − FNw/ΣY`,
    /// `P = TPw / (eps + TPw + FPw)`,
    /// `F = (1+β²)·(R·P) / (eps + R + β²·P)` (`β·P` with `legacy_beta`).
    ///
    /// ```
    /// use affmetrics::metrics::{FbetaParams, FbetaResult};
    /// let r = FbetaResult::from_weighted_errors(4.0, 1.0, 3.0, &FbetaParams::default());
    /// assert_eq!((r.tpw, r.recall), (3.0, 0.75));
    /// assert!((r.precision - 0.5).abs() < 1e-15);
    /// assert!((r.fbeta - 0.6).abs() < 1e-15); // 2·0.375 / 1.25
    /// ```
    pub fn from_weighted_errors(sum_y: f64, fnw: f64, fpw: f64, params: &FbetaParams) -> Self {
        let tpw = sum_y - fnw;
        let recall = 1.0 - fnw / sum_y;
        let precision = tpw / (EPS + tpw + fpw);
        let b2 = params.beta * params.beta;
        let weight = if params.legacy_beta { params.beta } else { b2 };
        let fbeta = (1.0 + b2) * (recall * precision) / (EPS + recall + weight * precision);
        Self {
            tpw,
            fpw,
            fnw,
            recall,
            precision,
            fbeta,
        }
    }
}

/// Parameters of weighted F-beta.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct FbetaParams {
    /// β (default 1): weight of recall against precision.
    pub beta: f64,
    /// Side of the Gaussian kernel `K` (default 7); must be odd.
    pub kernel_size: usize,
    /// σ of the Gaussian kernel (default 5); must be positive and finite.
    pub sigma: f64,
    /// Use the original code's denominator `eps + R + β·P` instead of the
    /// correct `eps + R + β²·P` (identical at β = 1). Default false.
    pub legacy_beta: bool,
}

impl Default for FbetaParams {
    fn default() -> Self {
        Self {
            beta: 1.0,
            kernel_size: 7,
            sigma: 5.0,
            legacy_beta: false,
        }
    }
}

/// The reference weighted F-beta: METRICS.md §2 steps 1–10 literally, on the
/// whole image, with the direct 2-D convolution. `gt` is the annotation `Y`
/// of one class, `pred` the prediction `Ŷ` with values in `[0, 1]`. `None`
/// when `Y` has no pixel (the measure is undefined).
///
/// Allocates full-size maps; for label masks use [`weighted_fbeta_class`].
///
/// ```
/// use ndarray::array;
/// use affmetrics::metrics::{FbetaParams, weighted_fbeta};
/// // One annotated pixel, found; one false positive 5 pixels away:
/// // B = 2 − exp(5α) = 1.5, so FPw = 1.5, TPw = 1, P = 1/2.5, R = 1, F = 4/7.
/// let gt = array![[true, false, false, false, false, false]];
/// let pred = array![[1.0, 0.0, 0.0, 0.0, 0.0, 1.0]];
/// let r = weighted_fbeta(gt.view(), pred.view(), &FbetaParams::default()).unwrap();
/// assert!((r.fpw - 1.5).abs() < 1e-12 && r.fnw == 0.0 && r.recall == 1.0);
/// assert!((r.fbeta - 4.0 / 7.0).abs() < 1e-12);
/// assert_eq!(weighted_fbeta(array![[false]].view(), array![[1.0]].view(), &FbetaParams::default()), None);
/// ```
///
/// # Panics
/// If the shapes differ, `pred` holds a value that is not finite, or `params`
/// has an even kernel size or a bad σ.
pub fn weighted_fbeta(
    gt: ArrayView2<bool>,
    pred: ArrayView2<f64>,
    params: &FbetaParams,
) -> Option<FbetaResult> {
    assert_eq!(
        gt.dim(),
        pred.dim(),
        "prediction and annotation differ in size"
    );
    let sum_y = gt.iter().filter(|&&y| y).count();
    let mut dt = DistanceTransform::new();
    if sum_y == 0 || !dt.compute(gt) {
        return None;
    }
    // 1. E = |Ŷ − Y|
    let e = ndarray::Zip::from(&pred)
        .and(&gt)
        .map_collect(|&p, &y| (p - f64::from(u8::from(y))).abs());
    // 3. Et
    let et = ndarray::Array2::from_shape_fn(gt.dim(), |(r, c)| {
        if gt[[r, c]] {
            e[[r, c]]
        } else {
            e[dt.nearest(r, c)]
        }
    });
    // 4. EA = Et ∗ K
    let ea = convolve_same(
        et.view(),
        gaussian_kernel(params.kernel_size, params.sigma).view(),
    );
    let a = alpha();
    let (mut fnw, mut fpw) = (ExactSum::default(), ExactSum::default());
    for ((r, c), &y) in gt.indexed_iter() {
        // 5.–7.
        let (min_e_ea, b) = if y {
            (e[[r, c]].min(ea[[r, c]]), 1.0)
        } else {
            (e[[r, c]], 2.0 - (a * dt.distance(r, c)).exp())
        };
        let ew = min_e_ea * b;
        // 8.
        if y {
            fnw.add(ew);
        } else {
            fpw.add(ew);
        }
    }
    Some(FbetaResult::from_weighted_errors(
        sum_y as f64,
        fnw.value(),
        fpw.value(),
        params,
    ))
}

/// A rectangle of pixels `[r0, r1) × [c0, c1)`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
struct Rect {
    r0: usize,
    r1: usize,
    c0: usize,
    c1: usize,
}

impl Rect {
    const EMPTY: Rect = Rect {
        r0: 0,
        r1: 0,
        c0: 0,
        c1: 0,
    };

    fn area(&self) -> usize {
        (self.r1 - self.r0) * (self.c1 - self.c0)
    }

    /// Widened by `m` on every side, clipped to `rows × cols`; empty stays empty.
    fn widen(self, m: usize, rows: usize, cols: usize) -> Rect {
        if self.area() == 0 {
            return Rect::EMPTY;
        }
        Rect {
            r0: self.r0.saturating_sub(m),
            r1: (self.r1 + m).min(rows),
            c0: self.c0.saturating_sub(m),
            c1: (self.c1 + m).min(cols),
        }
    }
}

/// Marks a row or column that is not uniformly one agreed class.
const MIXED: u32 = u32::MAX;

/// Per-class extents of one image pair, from a single pass.
#[derive(Debug, Clone, Default)]
struct Extents {
    rows: usize,
    cols: usize,
    /// Annotation pixels per class.
    gt_count: Vec<u64>,
    /// Bounding box (inclusive) of `G == c ∪ P == c`; `rmin > rmax` if none.
    rmin: Vec<usize>,
    rmax: Vec<usize>,
    cmin: Vec<usize>,
    cmax: Vec<usize>,
    /// Per row / column: the class `c` if every pixel there has `G = P = c`.
    row_uniform: Vec<u32>,
    col_uniform: Vec<u32>,
    gbuf: Vec<u16>,
    pbuf: Vec<u16>,
}

/// Calls `f(label, start, end)` for every run of equal labels; returns the
/// number of runs.
#[inline]
fn for_each_run(row: &[u16], mut f: impl FnMut(u16, usize, usize)) -> usize {
    let n = row.len();
    let (mut j, mut runs) = (0, 0);
    while j < n {
        let (l, start) = (row[j], j);
        j += 1;
        while j + 16 <= n && row[j..j + 16].iter().fold(true, |a, &v| a & (v == l)) {
            j += 16;
        }
        while j < n && row[j] == l {
            j += 1;
        }
        f(l, start, j);
        runs += 1;
    }
    runs
}

impl Extents {
    fn scan(&mut self, pred: ArrayView2<u16>, gt: ArrayView2<u16>, classes: usize) {
        let (rows, cols) = gt.dim();
        self.rows = rows;
        self.cols = cols;
        for v in [&mut self.rmin, &mut self.cmin] {
            v.clear();
            v.resize(classes, usize::MAX);
        }
        for v in [&mut self.rmax, &mut self.cmax] {
            v.clear();
            v.resize(classes, 0);
        }
        self.gt_count.clear();
        self.gt_count.resize(classes, 0);
        self.row_uniform.clear();
        self.col_uniform.clear();
        self.col_uniform.resize(cols, MIXED);
        let mut gbuf = std::mem::take(&mut self.gbuf);
        let mut pbuf = std::mem::take(&mut self.pbuf);
        for (r, (grow, prow)) in gt.rows().into_iter().zip(pred.rows()).enumerate() {
            let g = match grow.as_slice() {
                Some(g) => g,
                None => {
                    gbuf.clear();
                    gbuf.extend(grow.iter());
                    &gbuf
                }
            };
            let p = match prow.as_slice() {
                Some(p) => p,
                None => {
                    pbuf.clear();
                    pbuf.extend(prow.iter());
                    &pbuf
                }
            };
            let mut g_label = MIXED;
            let g_runs = for_each_run(g, |l, a, b| {
                g_label = u32::from(l);
                if let Some(n) = self.gt_count.get_mut(usize::from(l)) {
                    *n += (b - a) as u64;
                    self.extend(usize::from(l), r, a, b);
                }
            });
            let mut p_label = MIXED;
            let p_runs = for_each_run(p, |l, a, b| {
                p_label = u32::from(l);
                if usize::from(l) < classes {
                    self.extend(usize::from(l), r, a, b);
                }
            });
            let uniform = g_runs == 1 && p_runs == 1 && g_label == p_label;
            self.row_uniform.push(if uniform { g_label } else { MIXED });
            for ((u, &gv), &pv) in self.col_uniform.iter_mut().zip(g).zip(p) {
                let keep = gv == pv && (r == 0 || *u == u32::from(gv));
                *u = if keep { u32::from(gv) } else { MIXED };
            }
        }
        self.gbuf = gbuf;
        self.pbuf = pbuf;
    }

    #[inline]
    fn extend(&mut self, c: usize, r: usize, a: usize, b: usize) {
        self.rmin[c] = self.rmin[c].min(r);
        self.rmax[c] = self.rmax[c].max(r);
        self.cmin[c] = self.cmin[c].min(a);
        self.cmax[c] = self.cmax[c].max(b - 1);
    }

    /// Bounding box of `G == c ∪ P == c`.
    fn object_box(&self, c: usize) -> Rect {
        if self.rmin[c] > self.rmax[c] {
            return Rect::EMPTY;
        }
        Rect {
            r0: self.rmin[c],
            r1: self.rmax[c] + 1,
            c0: self.cmin[c],
            c1: self.cmax[c] + 1,
        }
    }

    /// Bounding box of the pixels where `G ≠ c` or `P ≠ c`.
    fn complement_box(&self, c: usize) -> Rect {
        let c = c as u32;
        let first = |v: &[u32]| v.iter().position(|&u| u != c);
        let last = |v: &[u32]| v.iter().rposition(|&u| u != c);
        match (
            first(&self.row_uniform),
            last(&self.row_uniform),
            first(&self.col_uniform),
            last(&self.col_uniform),
        ) {
            (Some(r0), Some(r1), Some(c0), Some(c1)) => Rect {
                r0,
                r1: r1 + 1,
                c0,
                c1: c1 + 1,
            },
            _ => Rect::EMPTY,
        }
    }
}

/// Reusable buffers of the fast weighted F-beta path: keep one per thread
/// (e.g. rayon's `map_init`) so that nothing is allocated per image once the
/// buffers have grown to the largest crop.
#[derive(Debug, Clone)]
pub struct FbetaScratch {
    crop: bool,
    extents: Extents,
    dt: DistanceTransform,
    /// The 2-D kernel `(size, σ, row-major taps)` last used (sparse path).
    kernel: Option<(usize, f64, Vec<f64>)>,
    /// The separable filter last used (dense path).
    filter: Option<GaussianFilter>,
    et: Vec<f64>,
    ea: Vec<f64>,
    y: Vec<bool>,
    e: Vec<bool>,
    et_memo: Vec<u8>,
    /// Whether `dt` holds the transform of the current window.
    full_edt: bool,
}

/// Cost model of the choice between the sparse and the dense evaluation of
/// a crop, in rough nanoseconds measured here: the sparse path pays per
/// missed annotation pixel (49 taps and the nearest-pixel searches of its
/// neighbours) and per false positive (one search); the dense path per crop
/// pixel (distance transform, filter, passes).
const SPARSE_COST_MISSED: u64 = 200;
/// See [`SPARSE_COST_MISSED`].
const SPARSE_COST_FALSE_POSITIVE: u64 = 60;
/// See [`SPARSE_COST_MISSED`].
const DENSE_COST_PER_PIXEL: u64 = 16;

/// `et_memo` entry of a pixel whose `Et` is not known yet.
const UNKNOWN: u8 = u8::MAX;

/// Largest square radius searched around a pixel for its nearest annotation
/// pixel before the whole window's distance transform is computed instead.
const LOCAL_SEARCH_MAX: usize = 16;

impl Default for FbetaScratch {
    fn default() -> Self {
        Self {
            crop: true,
            extents: Extents::default(),
            dt: DistanceTransform::new(),
            kernel: None,
            filter: None,
            et: Vec::new(),
            ea: Vec::new(),
            y: Vec::new(),
            e: Vec::new(),
            et_memo: Vec::new(),
            full_edt: false,
        }
    }
}

impl FbetaScratch {
    /// Empty buffers, cropping on.
    pub fn new() -> Self {
        Self::default()
    }

    /// Whether to compute on the crop (the default) or on the whole image.
    /// Both give the same bits (see the module docs); the whole image is
    /// slower and exists to check that claim.
    pub fn set_crop(&mut self, crop: bool) {
        self.crop = crop;
    }

    /// The window to compute class `c` on (the whole image with cropping off).
    fn window(&self, c: usize, params: &FbetaParams) -> Rect {
        if self.crop {
            self.crop_window(c, params)
        } else {
            Rect {
                r0: 0,
                r1: self.extents.rows,
                c0: 0,
                c1: self.extents.cols,
            }
        }
    }

    /// The crop of class `c`: the smaller of its object box and its
    /// complement box, widened by the kernel radius (at least 1).
    fn crop_window(&self, c: usize, params: &FbetaParams) -> Rect {
        let (rows, cols) = (self.extents.rows, self.extents.cols);
        let m = (params.kernel_size / 2).max(1);
        let object = self.extents.object_box(c).widen(m, rows, cols);
        let complement = self.extents.complement_box(c).widen(m, rows, cols);
        if complement.area() < object.area() {
            complement
        } else {
            object
        }
    }

    /// Class `c` (present in the annotation, not the ignore id) on `win`.
    fn class_on_window(
        &mut self,
        pred: ArrayView2<u16>,
        gt: ArrayView2<u16>,
        class: u16,
        ignore: Option<u16>,
        mut win: Rect,
        params: &FbetaParams,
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
        let (mut missed, mut false_pos) = (0u64, 0u64);
        for (&y, &e) in self.y.iter().zip(&self.e) {
            missed += u64::from(e && y);
            false_pos += u64::from(e && !y);
        }
        let crop_area = self.crop_window(usize::from(class), params).area() as u64;
        if SPARSE_COST_MISSED * missed + SPARSE_COST_FALSE_POSITIVE * false_pos
            >= DENSE_COST_PER_PIXEL * crop_area
        {
            return self.dense_on_window(sum_y, h, w, params);
        }
        let k = params.kernel_size;
        let half = k / 2;
        if self
            .kernel
            .as_ref()
            .is_none_or(|(size, sigma, _)| *size != k || *sigma != params.sigma)
        {
            let kern = gaussian_kernel(k, params.sigma);
            self.kernel = Some((k, params.sigma, kern.iter().copied().collect()));
        }
        // Et is needed only around the missed annotation pixels; memoised
        // (0 or 1 once known, UNKNOWN before).
        self.et_memo.clear();
        self.et_memo.resize(h * w, UNKNOWN);
        self.full_edt = false;
        let a = alpha();
        let (mut fnw, mut fpw) = (ExactSum::default(), ExactSum::default());
        // 5.–8. Only pixels with E = 1 have Ew > 0: there Ew = min(1, EA) on
        // Y (a missed annotation pixel) and B = 2 − exp(α·Δ) off Y.
        for r in 0..h {
            for c in 0..w {
                let i = r * w + c;
                if !self.e[i] {
                    continue;
                }
                if self.y[i] {
                    let ea = self.ea_at(r, c, h, w, half, k);
                    fnw.add(1.0f64.min(ea));
                } else {
                    let (d2, _) = self.nearest(r, c, h, w);
                    fpw.add(2.0 - (a * (d2 as f64).sqrt()).exp());
                }
            }
        }
        FbetaResult::from_weighted_errors(sum_y, fnw.value(), fpw.value(), params)
    }

    /// The dense computation on the window: the exact distance transform
    /// and the separable filter over every window pixel.
    fn dense_on_window(
        &mut self,
        sum_y: f64,
        h: usize,
        w: usize,
        params: &FbetaParams,
    ) -> FbetaResult {
        self.dt.compute_slice(&self.y, h, w);
        self.full_edt = true;
        // 3. Et
        self.et.clear();
        let (nr, nc) = (self.dt.nearest_rows(), self.dt.nearest_cols());
        for (i, (&y, &e)) in self.y.iter().zip(&self.e).enumerate() {
            let v = if y {
                e
            } else {
                self.e[nr[i] as usize * w + nc[i] as usize]
            };
            self.et.push(f64::from(u8::from(v)));
        }
        // 4. EA
        let filter = match &mut self.filter {
            Some(f) if f.matches(params.kernel_size, params.sigma) => f,
            slot => slot.insert(GaussianFilter::new(params.kernel_size, params.sigma)),
        };
        filter.apply(&self.et, h, w, &mut self.ea);
        // 5.–8. E is 0 or 1: Ew = min(1, EA) on Y, B off Y, 0 where E = 0.
        let a = alpha();
        let (mut fnw, mut fpw) = (ExactSum::default(), ExactSum::default());
        for r in 0..h {
            for c in 0..w {
                let i = r * w + c;
                if !self.e[i] {
                    continue;
                }
                if self.y[i] {
                    fnw.add(1.0f64.min(self.ea[i]));
                } else {
                    fpw.add(2.0 - (a * self.dt.distance(r, c)).exp());
                }
            }
        }
        FbetaResult::from_weighted_errors(sum_y, fnw.value(), fpw.value(), params)
    }

    /// `EA(r, c) = Σ K(i, j) · Et(r + i − R, c + j − R)` with zero padding, the
    /// taps summed row by row: the direct 2-D correlation at one pixel (the
    /// Gaussian is symmetric, so correlation = convolution).
    fn ea_at(&mut self, r: usize, c: usize, h: usize, w: usize, half: usize, k: usize) -> f64 {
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
    fn et_at(&mut self, r: usize, c: usize, h: usize, w: usize) -> u8 {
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
    /// column, then smallest row (SciPy's rule). Searches squares of growing
    /// radius `R` around the pixel: a best squared distance below `(R + 1)²`
    /// cannot be matched by any pixel outside the square. Far pixels fall
    /// back to the exact distance transform of the whole window.
    fn nearest(&mut self, r: usize, c: usize, h: usize, w: usize) -> (u64, usize) {
        let mut radius = 1usize;
        while !self.full_edt && radius <= LOCAL_SEARCH_MAX {
            let (r0, r1) = (r.saturating_sub(radius), (r + radius + 1).min(h));
            let (c0, c1) = (c.saturating_sub(radius), (c + radius + 1).min(w));
            let mut best: Option<(u64, usize, usize)> = None; // (d², col, row)
            // Row-major for locality; the key, not the visiting order,
            // decides ties.
            for rr in r0..r1 {
                for cc in c0..c1 {
                    if !self.y[rr * w + cc] {
                        continue;
                    }
                    let (dr, dc) = (rr.abs_diff(r) as u64, cc.abs_diff(c) as u64);
                    let key = (dr * dr + dc * dc, cc, rr);
                    if best.is_none_or(|b| key < b) {
                        best = Some(key);
                    }
                }
            }
            let covers_window = r0 == 0 && c0 == 0 && r1 == h && c1 == w;
            if let Some((d2, cc, rr)) = best {
                let bound = (radius as u64 + 1) * (radius as u64 + 1);
                if d2 < bound || covers_window {
                    return (d2, rr * w + cc);
                }
            }
            radius *= 2;
        }
        if !self.full_edt {
            self.dt.compute_slice(&self.y, h, w);
            self.full_edt = true;
        }
        let (nr, nc) = (self.dt.nearest_rows(), self.dt.nearest_cols());
        let i = r * w + c;
        let (rr, cc) = (nr[i] as usize, nc[i] as usize);
        (self.dt.squared_distance(r, c), rr * w + cc)
    }

    /// Fills `y`, `e` on `win`; false if the window holds no annotation pixel.
    fn fill_window(
        &mut self,
        pred: ArrayView2<u16>,
        gt: ArrayView2<u16>,
        class: u16,
        ignore: Option<u16>,
        win: Rect,
    ) -> bool {
        self.y.clear();
        self.e.clear();
        let mut push = |gv: u16, pv: u16| {
            let y = gv == class;
            self.y.push(y);
            self.e.push(Some(gv) != ignore && y != (pv == class));
        };
        for r in win.r0..win.r1 {
            let g = gt.slice(s![r, win.c0..win.c1]);
            let p = pred.slice(s![r, win.c0..win.c1]);
            match (g.as_slice(), p.as_slice()) {
                (Some(g), Some(p)) => g.iter().zip(p).for_each(|(&gv, &pv)| push(gv, pv)),
                _ => g.iter().zip(p.iter()).for_each(|(&gv, &pv)| push(gv, pv)),
            }
        }
        self.y.contains(&true)
    }
}

/// Weighted F-beta of class `class` between two label masks: `Y = [gt == class]`,
/// `Ŷ = [pred == class]`, pixels whose annotation is `ignore` not judged (see
/// the module docs). `None` when the annotation has no pixel of the class, or
/// the class is the ignore id.
///
/// Computed on the crop described in the module docs, with the separable
/// filter: equal to [`weighted_fbeta`] within a few ulps (the separable kernel
/// differs from the 2-D one in the last bits; tested ≤ 1e-12) and, bit for
/// bit, to the same computation on the whole image
/// ([`FbetaScratch::set_crop`]).
///
/// ```
/// use ndarray::array;
/// use affmetrics::metrics::{FbetaParams, FbetaScratch, weighted_fbeta_class};
/// let gt   = array![[0u16, 1, 1, 0], [0, 1, 1, 0]];
/// let pred = array![[0u16, 1, 1, 0], [0, 1, 1, 0]];
/// let mut scratch = FbetaScratch::new();
/// let p = FbetaParams::default();
/// let r = weighted_fbeta_class(pred.view(), gt.view(), 1, None, &p, &mut scratch).unwrap();
/// assert_eq!((r.tpw, r.fpw, r.fnw, r.recall), (4.0, 0.0, 0.0, 1.0));
/// assert_eq!(weighted_fbeta_class(pred.view(), gt.view(), 2, None, &p, &mut scratch), None);
/// ```
///
/// # Panics
/// If the shapes differ, or `params` has an even kernel size or a bad σ.
pub fn weighted_fbeta_class(
    pred: ArrayView2<u16>,
    gt: ArrayView2<u16>,
    class: u16,
    ignore: Option<u16>,
    params: &FbetaParams,
    scratch: &mut FbetaScratch,
) -> Option<FbetaResult> {
    assert_eq!(
        pred.dim(),
        gt.dim(),
        "prediction and annotation differ in size"
    );
    if Some(class) == ignore {
        return None;
    }
    let c = usize::from(class);
    scratch.extents.scan(pred, gt, c + 1);
    if scratch.extents.gt_count[c] == 0 {
        return None;
    }
    let win = scratch.window(c, params);
    Some(scratch.class_on_window(pred, gt, class, ignore, win, params))
}

/// Weighted F-beta of every class `0..classes` (see [`weighted_fbeta_class`]):
/// one pass over the image finds every class's crop, then each class present
/// in the annotation is computed on its own. Entry `c` is `None` when the
/// annotation has no pixel of class `c` (or `c` is the ignore id). Labels are
/// not validated here: an id `≥ classes` counts as no class.
///
/// ```
/// use ndarray::array;
/// use affmetrics::metrics::{FbetaParams, FbetaScratch, weighted_fbeta_all};
/// let gt   = array![[0u16, 1, 1], [0, 0, 0]];
/// let pred = array![[0u16, 1, 2], [0, 0, 0]];
/// let r = weighted_fbeta_all(pred.view(), gt.view(), 3, None, &FbetaParams::default(),
///                            &mut FbetaScratch::new());
/// assert_eq!(r.len(), 3);
/// assert!(r[0].unwrap().fbeta > 0.99);
/// assert!(r[1].unwrap().fnw > 0.0);
/// assert_eq!(r[2], None); // predicted, but not in the annotation
/// ```
///
/// # Panics
/// As [`weighted_fbeta_class`].
pub fn weighted_fbeta_all(
    pred: ArrayView2<u16>,
    gt: ArrayView2<u16>,
    classes: usize,
    ignore: Option<u16>,
    params: &FbetaParams,
    scratch: &mut FbetaScratch,
) -> Vec<Option<FbetaResult>> {
    assert_eq!(
        pred.dim(),
        gt.dim(),
        "prediction and annotation differ in size"
    );
    let classes = classes.min(usize::from(u16::MAX) + 1);
    scratch.extents.scan(pred, gt, classes);
    (0..classes)
        .map(|c| {
            let class = c as u16;
            if Some(class) == ignore || scratch.extents.gt_count[c] == 0 {
                return None;
            }
            let win = scratch.window(c, params);
            Some(scratch.class_on_window(pred, gt, class, ignore, win, params))
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use ndarray::{Array2, array};
    use proptest::prelude::*;

    fn binary(
        gt: &Array2<u16>,
        pred: &Array2<u16>,
        c: u16,
        ignore: Option<u16>,
    ) -> (Array2<bool>, Array2<f64>) {
        let y = gt.mapv(|g| g == c);
        let p = ndarray::Zip::from(pred).and(gt).map_collect(|&p, &g| {
            if Some(g) == ignore || p != c {
                0.0
            } else {
                1.0
            }
        });
        (y, p)
    }

    fn fast(
        gt: &Array2<u16>,
        pred: &Array2<u16>,
        c: u16,
        ignore: Option<u16>,
        crop: bool,
    ) -> Option<FbetaResult> {
        let mut s = FbetaScratch::new();
        s.set_crop(crop);
        weighted_fbeta_class(
            pred.view(),
            gt.view(),
            c,
            ignore,
            &FbetaParams::default(),
            &mut s,
        )
    }

    fn close(a: &FbetaResult, b: &FbetaResult, tol: f64) -> bool {
        [
            (a.tpw, b.tpw),
            (a.fpw, b.fpw),
            (a.fnw, b.fnw),
            (a.recall, b.recall),
            (a.precision, b.precision),
            (a.fbeta, b.fbeta),
        ]
        .iter()
        .all(|(x, y)| (x - y).abs() <= tol)
    }

    #[test]
    fn missed_pixel_costs_the_kernel_centre() {
        // Y = [1 1 1], Ŷ = [1 1 0]: Et = E = [0 0 1]; EA(0, 2) = K(3, 3) alone.
        let gt = array![[1u16, 1, 1]];
        let pred = array![[1u16, 1, 0]];
        let k33 = gaussian_kernel(7, 5.0)[[3, 3]];
        let (y, p) = binary(&gt, &pred, 1, None);
        let r = weighted_fbeta(y.view(), p.view(), &FbetaParams::default()).unwrap();
        assert_eq!(r.fnw, k33);
        assert_eq!(r.tpw, 3.0 - k33);
        assert_eq!(r.fpw, 0.0);
        assert_eq!(r.recall, 1.0 - k33 / 3.0);
        assert!((r.precision - 1.0).abs() < 1e-15);
        let f = fast(&gt, &pred, 1, None, true).unwrap();
        assert!(close(&r, &f, 1e-16));
    }

    #[test]
    fn false_positive_weighted_by_distance() {
        // Annotation at (0, 0); false positives at distance 1 and 2 (column)
        // and √2 (diagonal).
        let gt = array![[1u16, 0, 0], [0, 0, 0]];
        let pred = array![[1u16, 1, 1], [0, 1, 0]];
        let a = 0.5f64.ln() / 5.0;
        let fpw = (2.0 - a.exp()) + (2.0 - (2.0 * a).exp()) + (2.0 - (a * 2f64.sqrt()).exp());
        let r = fast(&gt, &pred, 1, None, true).unwrap();
        assert!((r.fpw - fpw).abs() < 1e-15);
        assert_eq!((r.tpw, r.fnw, r.recall), (1.0, 0.0, 1.0));
        assert!((r.precision - 1.0 / (1.0 + fpw)).abs() < 1e-15);
        // Background: annotated at 5 pixels, 3 of them predicted as class 1.
        let b = fast(&gt, &pred, 0, None, true).unwrap();
        let (y, p) = binary(&gt, &pred, 0, None);
        let rb = weighted_fbeta(y.view(), p.view(), &FbetaParams::default()).unwrap();
        assert!(close(&b, &rb, 1e-15));
        assert!(b.fnw > 0.0 && b.fpw == 0.0);
    }

    #[test]
    fn beta_forms() {
        let gt = array![[1u16, 1, 0, 0], [1, 1, 0, 0]];
        let pred = array![[1u16, 0, 1, 0], [1, 1, 0, 0]];
        let mut s = FbetaScratch::new();
        for beta in [0.5, 2.0] {
            let p = FbetaParams {
                beta,
                ..Default::default()
            };
            let l = FbetaParams {
                legacy_beta: true,
                ..p
            };
            let r = weighted_fbeta_class(pred.view(), gt.view(), 1, None, &p, &mut s).unwrap();
            let rl = weighted_fbeta_class(pred.view(), gt.view(), 1, None, &l, &mut s).unwrap();
            let (rw, pw) = (r.recall, r.precision);
            assert_eq!(
                r.fbeta,
                (1.0 + beta * beta) * (rw * pw) / (EPS + rw + beta * beta * pw)
            );
            assert_eq!(
                rl.fbeta,
                (1.0 + beta * beta) * (rw * pw) / (EPS + rw + beta * pw)
            );
            assert_ne!(r.fbeta, rl.fbeta);
        }
        let one = FbetaParams::default();
        let leg = FbetaParams {
            legacy_beta: true,
            ..one
        };
        let a = weighted_fbeta_class(pred.view(), gt.view(), 1, None, &one, &mut s);
        assert_eq!(
            a,
            weighted_fbeta_class(pred.view(), gt.view(), 1, None, &leg, &mut s)
        );
    }

    #[test]
    fn ignored_pixels_are_not_judged() {
        let gt = array![[1u16, 9, 0, 0], [1, 9, 0, 0], [0, 0, 0, 1]];
        let pred = array![[1u16, 1, 1, 0], [0, 1, 0, 0], [0, 1, 0, 1]];
        for c in [0u16, 1] {
            let f = fast(&gt, &pred, c, Some(9), true).unwrap();
            let (y, p) = binary(&gt, &pred, c, Some(9));
            let r = weighted_fbeta(y.view(), p.view(), &FbetaParams::default()).unwrap();
            assert!(close(&f, &r, 1e-15), "class {c}");
        }
        assert_eq!(fast(&gt, &pred, 9, Some(9), true), None);
        let all = weighted_fbeta_all(
            pred.view(),
            gt.view(),
            10,
            Some(9),
            &FbetaParams::default(),
            &mut FbetaScratch::new(),
        );
        assert_eq!(all[9], None);
        assert_eq!(all[1], fast(&gt, &pred, 1, Some(9), true));
    }

    #[test]
    fn degenerate_images() {
        let p = FbetaParams::default();
        let mut s = FbetaScratch::new();
        let empty = Array2::<u16>::zeros((0, 0));
        assert_eq!(
            weighted_fbeta_all(empty.view(), empty.view(), 3, None, &p, &mut s),
            vec![None; 3]
        );
        // The class covers the whole image and is predicted everywhere.
        let full = Array2::<u16>::from_elem((4, 5), 2);
        let r = weighted_fbeta_class(full.view(), full.view(), 2, None, &p, &mut s).unwrap();
        assert_eq!((r.tpw, r.fpw, r.fnw, r.recall), (20.0, 0.0, 0.0, 1.0));
        assert_eq!(Some(r), fast(&full, &full, 2, None, false));
        // Nothing of the class predicted. Away from the border EA = 1 and
        // TPw = 0; here zero padding keeps EA < 1 at the border, so TPw > 0.
        let zero = Array2::<u16>::zeros((4, 5));
        let r = weighted_fbeta_class(zero.view(), full.view(), 2, None, &p, &mut s).unwrap();
        assert!(r.recall < 1.0 && r.tpw > 0.0 && r.fpw == 0.0);
        let big = Array2::<u16>::from_shape_fn((30, 30), |(r, c)| {
            u16::from((8..22).contains(&r) && (8..22).contains(&c))
        });
        let none = Array2::<u16>::zeros((30, 30));
        let r = weighted_fbeta_class(none.view(), big.view(), 1, None, &p, &mut s).unwrap();
        assert!(r.tpw.abs() < 1e-12 && r.fbeta.abs() < 1e-12);
    }

    /// A random label-mask pair: objects (rectangles and ellipses, some
    /// crossing the border) of classes 1..S on background 0, noise, or one
    /// class everywhere; the prediction shifted, with flips, a relabelled
    /// object and spurious blobs; sometimes an ignore region.
    fn pair(seed: u64, h: usize, w: usize, kind: u8) -> (Array2<u16>, Array2<u16>, Option<u16>) {
        let mut st = seed | 1;
        let mut rnd = move |n: usize| {
            st ^= st << 13;
            st ^= st >> 7;
            st ^= st << 17;
            (st % n.max(1) as u64) as usize
        };
        let classes = 2 + rnd(4) as u16;
        let mut gt = Array2::<u16>::zeros((h, w));
        let blob = |m: &mut Array2<u16>, rnd: &mut dyn FnMut(usize) -> usize, label: u16| {
            let (cr, cc) = (rnd(h + 4) as i64 - 2, rnd(w + 4) as i64 - 2);
            let (hr, hc) = (1 + rnd(h / 2 + 1) as i64, 1 + rnd(w / 2 + 1) as i64);
            let ellipse = rnd(2) == 0;
            for ((r, c), v) in m.indexed_iter_mut() {
                let (dr, dc) = (r as i64 - cr, c as i64 - cc);
                let inside = if ellipse {
                    dr * dr * hc * hc + dc * dc * hr * hr <= hr * hr * hc * hc
                } else {
                    dr.abs() <= hr && dc.abs() <= hc
                };
                if inside {
                    *v = label;
                }
            }
        };
        match kind {
            0 => gt.map_inplace(|v| {
                *v = if rnd(3) == 0 {
                    rnd(classes as usize) as u16
                } else {
                    0
                }
            }),
            1 => gt.fill(rnd(classes as usize) as u16),
            _ => {
                for _ in 0..1 + rnd(3) {
                    let l = 1 + rnd(classes as usize - 1) as u16;
                    blob(&mut gt, &mut rnd, l);
                }
            }
        }
        let (dr, dc) = (rnd(5) as i64 - 2, rnd(5) as i64 - 2);
        let mut pred = Array2::from_shape_fn((h, w), |(r, c)| {
            let (sr, sc) = (r as i64 - dr, c as i64 - dc);
            if sr >= 0 && sc >= 0 && (sr as usize) < h && (sc as usize) < w {
                gt[[sr as usize, sc as usize]]
            } else {
                0
            }
        });
        let flips = rnd(4);
        pred.map_inplace(|v| {
            if rnd(20) < flips {
                *v = rnd(classes as usize) as u16;
            }
        });
        if rnd(2) == 0 {
            let l = rnd(classes as usize) as u16;
            blob(&mut pred, &mut rnd, l);
        }
        let ignore = (rnd(4) == 0).then_some(255u16);
        if ignore.is_some() {
            let (r0, c0) = (rnd(h), rnd(w));
            for r in r0..(r0 + 1 + rnd(4)).min(h) {
                for c in c0..(c0 + 1 + rnd(6)).min(w) {
                    gt[[r, c]] = 255;
                }
            }
        }
        (gt, pred, ignore)
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(300))]
        #[test]
        fn crop_is_bit_exact_and_matches_reference(
            seed in any::<u64>(), h in 1usize..40, w in 1usize..40, kind in 0u8..5,
        ) {
            let (gt, pred, ignore) = pair(seed, h, w, kind);
            let p = FbetaParams::default();
            let mut s = FbetaScratch::new();
            let all = weighted_fbeta_all(pred.view(), gt.view(), 6, ignore, &p, &mut s);
            for c in 0..6u16 {
                let cropped = fast(&gt, &pred, c, ignore, true);
                let full = fast(&gt, &pred, c, ignore, false);
                prop_assert_eq!(cropped, full, "class {}", c);
                prop_assert_eq!(all[usize::from(c)], cropped);
                let (y, pm) = binary(&gt, &pred, c, ignore);
                let reference = weighted_fbeta(y.view(), pm.view(), &p);
                prop_assert_eq!(reference.is_some(), cropped.is_some());
                if let (Some(a), Some(b)) = (reference, cropped) {
                    prop_assert!(close(&a, &b, 1e-12), "class {}: {:?} vs {:?}", c, a, b);
                    prop_assert!((0.0..=1.0).contains(&b.fbeta));
                    prop_assert!(b.recall <= 1.0 && b.precision <= 1.0);
                }
                // Perfect prediction: F = 1 up to eps.
                if let Some(r) = fast(&gt, &gt, c, ignore, true) {
                    prop_assert_eq!((r.fpw, r.fnw, r.recall), (0.0, 0.0, 1.0));
                    prop_assert!(r.fbeta > 1.0 - 1e-12);
                }
            }
        }
    }

    #[test]
    fn background_uses_the_complement_window() {
        let p = FbetaParams::default();
        // A small object near the middle, another touching the top-left corner.
        let mut gt = Array2::<u16>::zeros((60, 80));
        gt.slice_mut(s![20..30, 30..45]).fill(1);
        gt.slice_mut(s![0..4, 0..5]).fill(2);
        let mut pred = gt.clone();
        pred.slice_mut(s![22..31, 28..44]).fill(1);
        pred[[5, 1]] = 2;
        let mut sc = FbetaScratch::new();
        sc.extents.scan(pred.view(), gt.view(), 3);
        let win = sc.window(0, &p);
        let object = Rect {
            r0: 0,
            r1: 34,
            c0: 0,
            c1: 48,
        };
        assert_eq!(win, object, "complement of both objects, widened by 3");
        assert_eq!(sc.extents.object_box(0).area(), 60 * 80);
        assert_eq!(
            sc.window(1, &p),
            Rect {
                r0: 17,
                r1: 34,
                c0: 25,
                c1: 48
            }
        );
        for c in 0..3 {
            assert_eq!(
                fast(&gt, &pred, c, None, true),
                fast(&gt, &pred, c, None, false)
            );
        }
        // Prediction equal to the annotation: the complement window is empty.
        let r = fast(&gt, &gt, 0, None, true).unwrap();
        assert_eq!(Some(r), fast(&gt, &gt, 0, None, false));
        assert_eq!((r.fpw, r.fnw), (0.0, 0.0));
    }

    #[test]
    fn non_contiguous_views_agree() {
        let (gt, pred, _) = pair(42, 23, 31, 2);
        let p = FbetaParams::default();
        let mut s = FbetaScratch::new();
        let a = weighted_fbeta_all(pred.t(), gt.t(), 6, None, &p, &mut s);
        let (gt_t, pred_t) = (gt.t().to_owned(), pred.t().to_owned());
        let b = weighted_fbeta_all(pred_t.view(), gt_t.view(), 6, None, &p, &mut s);
        assert_eq!(a, b);
    }
}
