//! Weighted F-beta (Margolin, Zelnik-Manor, Tal, CVPR 2014), per image and
//! class, exactly as docs/metrics.md §2 defines it.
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
//!
//! The module family: `reference` (the literal definition), `window` (crop
//! geometry and the pass that finds every class's box), `sparse` (evaluation
//! at the disagreeing pixels only, pixel by pixel), `listed` (the same
//! values along the pass's list of disagreeing runs: sliding tap masks,
//! nearest pixels from `columns`, the transform's first pass), `dense`
//! (distance transform and filter over the whole window); the cost model
//! that picks sparse or dense is in [`FbetaScratch`]'s private constants.

use ndarray::ArrayView2;
use serde::{Deserialize, Serialize};

use super::edt::DistanceTransform;
use super::errors::{MeasureError, same_size};
use super::exact_sum::ExactSum;
use super::filter::GaussianFilter;

mod columns;
mod dense;
mod listed;
#[cfg(test)]
mod pass_tests;
mod reference;
mod sparse;
#[cfg(test)]
mod tests;
mod window;

use crate::metrics::label::{Label, Slots};
pub use reference::weighted_fbeta;
use window::{Extents, PassOutputs, Rect};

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
    /// use affmetrics::{FbetaParams, metrics::FbetaResult};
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

impl FbetaParams {
    /// The largest kernel side accepted (its 2-D form has `side²` weights).
    pub const MAX_KERNEL_SIZE: usize = super::filter::MAX_KERNEL_SIZE;

    /// The paper's kernel (7, σ = 5) with this β and denominator, checked
    /// as [`FbetaParams::check`] checks (β positive and at most `1e100`).
    ///
    /// ```
    /// use affmetrics::FbetaParams;
    /// assert_eq!(FbetaParams::new(0.5, false).unwrap().beta, 0.5);
    /// let e = FbetaParams::new(f64::NAN, false).unwrap_err();
    /// assert_eq!(e.to_string(), "beta must be a positive number up to 1e100, not NaN");
    /// ```
    pub fn new(beta: f64, legacy_beta: bool) -> Result<Self, MeasureError> {
        let p = Self {
            beta,
            legacy_beta,
            ..Self::default()
        };
        p.check().map(|()| p)
    }

    /// `Ok` when every parameter lies in its domain: β positive and at most
    /// `1e100` (as `--beta`), an odd kernel side in
    /// `1..=`[`MAX_KERNEL_SIZE`](Self::MAX_KERNEL_SIZE), σ positive and
    /// finite. Every function taking parameters checks them.
    ///
    /// ```
    /// let p = affmetrics::FbetaParams { kernel_size: 6, ..Default::default() };
    /// assert!(p.check().unwrap_err().to_string().contains("kernel size 6"));
    /// assert!(affmetrics::FbetaParams::default().check().is_ok());
    /// ```
    pub fn check(&self) -> Result<(), MeasureError> {
        let Self {
            beta,
            kernel_size,
            sigma,
            ..
        } = *self;
        if !(beta.is_finite() && beta > 0.0 && beta <= 1e100) {
            return Err(MeasureError::invalid(format!(
                "beta must be a positive number up to 1e100, not {beta}"
            )));
        }
        super::filter::check_kernel(kernel_size, sigma, true)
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
    /// The rows of `et_memo` cleared for the current window (listed path).
    memo_rows: listed::MemoRows,
    /// Whether `dt` holds the transform of the current window.
    full_edt: bool,
    /// Columns read by the nearest-pixel searches of the current window
    /// (listed path).
    search_reads: u64,
    /// Whether `dt` holds the first pass of the current window (listed path).
    columns_ready: bool,
    /// The lower envelope and the distances of a run of false positives.
    env: Vec<(i64, i64, i64)>,
    run_d2: Vec<u64>,
    /// The sums of the 2-D kernel's taps by mask (listed path).
    taps: listed::TapSums,
    /// Which evaluation the cost model may pick (calibration forces one).
    path: FbetaPath,
    /// The joint histogram of the evaluator's pass, reused.
    cells: Vec<u64>,
    /// The exact sums of `FNw` and `FPw`, reused.
    sums: [ExactSum; 2],
}

/// Which evaluation of a class's crop [`FbetaScratch`] uses: the cost
/// model's choice (the default), or always one of the two. Both follow the
/// definition exactly and agree within a few ulps (the sparse one sums the
/// 2-D kernel's taps, the dense one applies the separable filter); forcing
/// one exists for `scripts/bench/calibrate.py`, which times both to fit the
/// cost model's constants.
#[doc(hidden)]
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub enum FbetaPath {
    /// The cheaper one by the cost model.
    #[default]
    Auto,
    /// The distance transform and filter over the whole crop.
    Dense,
    /// Only at the disagreeing pixels.
    Sparse,
}

/// Cost model of the choice between the sparse and the dense evaluation of
/// a crop, in nanoseconds: the sparse path pays per missed annotation pixel
/// (49 taps and the nearest-pixel searches of its neighbours) and per false
/// positive (one search); the dense path per crop pixel (distance transform,
/// filter, passes). Fitted by `scripts/bench/calibrate.py` (least squares of
/// the measured sparse − dense time of 814 class-images of the bench set):
/// the rule then costs 1.06× the faster of the two per class-image, against
/// 1.07× for the earlier guess (200, 60, 16) and 1.18× for always sparse.
const SPARSE_COST_MISSED: u64 = 289;
/// See [`SPARSE_COST_MISSED`].
const SPARSE_COST_FALSE_POSITIVE: u64 = 179;
/// See [`SPARSE_COST_MISSED`].
const DENSE_COST_PER_PIXEL: u64 = 25;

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
            memo_rows: listed::MemoRows::default(),
            full_edt: false,
            search_reads: 0,
            columns_ready: false,
            env: Vec::new(),
            run_d2: Vec::new(),
            taps: listed::TapSums::default(),
            path: FbetaPath::Auto,
            cells: Vec::new(),
            sums: [ExactSum::unallocated(), ExactSum::unallocated()],
        }
    }
}

impl FbetaScratch {
    /// Empty buffers, cropping on.
    pub fn new() -> Self {
        Self::default()
    }

    /// `(FNw, FPw)` of the `h × w` window: the exact sums of `missed(r, c, i)`
    /// over the disagreeing annotation pixels and of `false_pos(r, c, i)`
    /// over the disagreeing others, visited row by row (`i = r·w + c`);
    /// pixels where prediction and annotation agree have `Ew = 0`.
    fn weighted_errors(
        &mut self,
        h: usize,
        w: usize,
        mut missed: impl FnMut(&mut Self, usize, usize, usize) -> f64,
        mut false_pos: impl FnMut(&mut Self, usize, usize, usize) -> f64,
    ) -> (f64, f64) {
        let (mut fnw, mut fpw) = self.take_sums();
        for r in 0..h {
            for c in 0..w {
                let i = r * w + c;
                if !self.e[i] {
                    continue;
                }
                if self.y[i] {
                    fnw.add_value(missed(self, r, c, i));
                } else {
                    fpw.add_value(false_pos(self, r, c, i));
                }
            }
        }
        let sums = (fnw.value(), fpw.value());
        self.sums = [fnw, fpw];
        sums
    }

    /// The two exact sums `(FNw, FPw)`, zeroed, without allocating once they
    /// exist (put them back into `sums` when done).
    fn take_sums(&mut self) -> (ExactSum, ExactSum) {
        let [mut a, mut b] = std::mem::replace(
            &mut self.sums,
            [ExactSum::unallocated(), ExactSum::unallocated()],
        );
        a.reset();
        b.reset();
        (a, b)
    }

    /// Whether to compute on the crop (the default) or on the whole image.
    /// Both give the same bits (see the module docs); the whole image is
    /// slower and exists to check that claim.
    pub fn set_crop(&mut self, crop: bool) {
        self.crop = crop;
    }

    /// Forces the dense or the sparse evaluation (for calibration); see
    /// [`FbetaPath`].
    #[doc(hidden)]
    pub fn set_path(&mut self, path: FbetaPath) {
        self.path = path;
    }
}

/// What the cost model of class `class` looks at, as `(missed annotation
/// pixels, false positives, crop area)`; `None` where F-beta is undefined.
/// For `scripts/bench/calibrate.py`.
#[doc(hidden)]
pub fn fbeta_cost_inputs(
    pred: ArrayView2<u16>,
    gt: ArrayView2<u16>,
    class: u16,
    ignore: Option<u16>,
    params: &FbetaParams,
    scratch: &mut FbetaScratch,
) -> Option<(u64, u64, u64)> {
    if Some(class) == ignore || pred.dim() != gt.dim() {
        return None;
    }
    let c = usize::from(class);
    scratch.extents.scan(pred, gt, c + 1);
    if scratch.extents.gt_count[c] == 0 {
        return None;
    }
    let win = scratch.crop_window(c, params);
    if win.area() == 0 {
        return Some((0, 0, 0));
    }
    scratch.fill_window(pred, gt, class, ignore, win);
    let (missed, false_pos) = scratch.disagreements();
    Some((missed, false_pos, win.area() as u64))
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
/// use affmetrics::{FbetaParams, metrics::FbetaScratch, weighted_fbeta_class};
/// let gt   = array![[0u16, 1, 1, 0], [0, 1, 1, 0]];
/// let pred = array![[0u16, 1, 1, 0], [0, 1, 1, 0]];
/// let mut scratch = FbetaScratch::new();
/// let p = FbetaParams::default();
/// let r = weighted_fbeta_class(pred.view(), gt.view(), 1, None, &p, &mut scratch).unwrap().unwrap();
/// assert_eq!((r.tpw, r.fpw, r.fnw, r.recall), (4.0, 0.0, 0.0, 1.0));
/// assert_eq!(weighted_fbeta_class(pred.view(), gt.view(), 2, None, &p, &mut scratch), Ok(None));
/// ```
///
/// Views of different shapes, and parameters outside their domain
/// ([`FbetaParams::check`]), are an error.
pub fn weighted_fbeta_class(
    pred: ArrayView2<u16>,
    gt: ArrayView2<u16>,
    class: u16,
    ignore: Option<u16>,
    params: &FbetaParams,
    scratch: &mut FbetaScratch,
) -> Result<Option<FbetaResult>, MeasureError> {
    same_size(pred.dim(), gt.dim())?;
    params.check()?;
    if Some(class) == ignore {
        return Ok(None);
    }
    let c = usize::from(class);
    scratch.extents.scan(pred, gt, c + 1);
    if scratch.extents.gt_count[c] == 0 {
        return Ok(None);
    }
    let win = scratch.window(c, params);
    Ok(Some(scratch.class_on_window(
        pred, gt, class, ignore, win, params, false,
    )))
}

/// Weighted F-beta of every class `0..classes` (see [`weighted_fbeta_class`]):
/// one pass over the image finds every class's crop, then each class present
/// in the annotation is computed on its own. Entry `c` is `None` when the
/// annotation has no pixel of class `c` (or `c` is the ignore id). Labels are
/// not validated here: an id `≥ classes` counts as no class.
///
/// ```
/// use ndarray::array;
/// use affmetrics::{FbetaParams, metrics::FbetaScratch, metrics::weighted_fbeta_all};
/// let gt   = array![[0u16, 1, 1], [0, 0, 0]];
/// let pred = array![[0u16, 1, 2], [0, 0, 0]];
/// let r = weighted_fbeta_all(pred.view(), gt.view(), 3, None, &FbetaParams::default(),
///                            &mut FbetaScratch::new()).unwrap();
/// assert_eq!(r.len(), 3);
/// assert!(r[0].unwrap().fbeta > 0.99);
/// assert!(r[1].unwrap().fnw > 0.0);
/// assert_eq!(r[2], None); // predicted, but not in the annotation
/// ```
///
/// The errors of [`weighted_fbeta_class`].
pub fn weighted_fbeta_all(
    pred: ArrayView2<u16>,
    gt: ArrayView2<u16>,
    classes: usize,
    ignore: Option<u16>,
    params: &FbetaParams,
    scratch: &mut FbetaScratch,
) -> Result<Vec<Option<FbetaResult>>, MeasureError> {
    same_size(pred.dim(), gt.dim())?;
    params.check()?;
    let classes = classes.min(usize::from(u16::MAX) + 1);
    let slots = Slots::new(classes, ignore);
    let outputs = PassOutputs {
        hist: None,
        list_disagreements: true,
    };
    scratch.extents.scan_with(pred, gt, &slots, outputs);
    let mut out = Vec::with_capacity(classes);
    scratch.fbeta_after_pass(pred, gt, classes, ignore, params, &mut out);
    Ok(out)
}

impl FbetaScratch {
    /// The one pass over a pair that the evaluator makes: returns the joint
    /// histogram of `slots` (`side × side` cells, `side = classes + 2`, row
    /// = annotation slot; hand it back with [`FbetaScratch::return_cells`]),
    /// and keeps every class's crop and, when `list_disagreements`, the
    /// disagreeing runs that [`FbetaScratch::fbeta_after_pass`] then shares
    /// between the classes.
    pub(crate) fn pair_pass<L: Label>(
        &mut self,
        pred: ArrayView2<L>,
        gt: ArrayView2<L>,
        slots: &Slots,
        list_disagreements: bool,
    ) -> Vec<u64> {
        let side = slots.classes() + 2;
        let mut cells = std::mem::take(&mut self.cells);
        cells.clear();
        cells.resize(side * side, 0);
        let outputs = PassOutputs {
            hist: Some(&mut cells),
            list_disagreements,
        };
        self.extents.scan_with(pred, gt, slots, outputs);
        cells
    }

    /// Gives back the cells of [`FbetaScratch::pair_pass`] for the next pair.
    pub(crate) fn return_cells(&mut self, cells: Vec<u64>) {
        self.cells = cells;
    }

    /// Weighted F-beta of every class `0..classes` into `out` (cleared; see
    /// [`weighted_fbeta_all`]), on the crops of the last pass over this
    /// pair, which must have listed the disagreeing runs: each disagreeing
    /// pixel is visited only by the two classes whose errors it is (its
    /// annotation's missed pixel, its prediction's false positive).
    pub(crate) fn fbeta_after_pass<L: Label>(
        &mut self,
        pred: ArrayView2<L>,
        gt: ArrayView2<L>,
        classes: usize,
        ignore: Option<u16>,
        params: &FbetaParams,
        out: &mut Vec<Option<FbetaResult>>,
    ) {
        out.clear();
        for c in 0..classes.min(self.extents.gt_count.len()) {
            let class = c as u16;
            if Some(class) == ignore || self.extents.gt_count[c] == 0 {
                out.push(None);
                continue;
            }
            let win = self.window(c, params);
            out.push(Some(
                self.class_on_window(pred, gt, class, ignore, win, params, true),
            ));
        }
    }
}
