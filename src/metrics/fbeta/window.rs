//! Crop geometry of the fast path: rectangles, the one pass over an image
//! pair that finds every class's object and complement boxes, and the
//! window buffers `y`, `e` of one class.

use ndarray::{ArrayView2, s};

use super::{FbetaParams, FbetaScratch};
use crate::metrics::label::{Label, Slots};

/// A rectangle of pixels `[r0, r1) × [c0, c1)`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(super) struct Rect {
    pub(super) r0: usize,
    pub(super) r1: usize,
    pub(super) c0: usize,
    pub(super) c1: usize,
}

impl Rect {
    const EMPTY: Rect = Rect {
        r0: 0,
        r1: 0,
        c0: 0,
        c1: 0,
    };

    pub(super) fn area(&self) -> usize {
        (self.r1 - self.r0) * (self.c1 - self.c0)
    }

    /// Widened by `m` on every side, clipped to `rows × cols`; empty stays empty.
    pub(super) fn widen(self, m: usize, rows: usize, cols: usize) -> Rect {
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

/// Marks a row that is not uniformly one agreed class.
pub(super) const MIXED: u32 = u32::MAX;

/// How a row begins and ends: the slot of its first and last run of pixels
/// where annotation and prediction agree on one id (`MIXED` when the run's
/// two ids differ), the end of the first run and the start of the last.
#[derive(Debug, Clone, Copy)]
pub(super) struct RowEnds {
    first: u32,
    first_end: u32,
    last: u32,
    last_start: u32,
}

/// A run of pixels `[c0, c1)` of row `r` where annotation and prediction
/// disagree, with their slots (the annotation is never the ignore id).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) struct Disagreement {
    pub(crate) r: u32,
    pub(crate) c0: u32,
    pub(crate) c1: u32,
    pub(crate) gt: u32,
    pub(crate) pred: u32,
}

/// Per-class extents of one image pair, from a single pass.
#[derive(Debug, Clone, Default)]
pub(super) struct Extents {
    pub(super) rows: usize,
    pub(super) cols: usize,
    /// Annotation pixels per class.
    pub(super) gt_count: Vec<u64>,
    /// Bounding box (inclusive) of `G == c ∪ P == c`; `rmin > rmax` if none.
    pub(super) rmin: Vec<usize>,
    pub(super) rmax: Vec<usize>,
    pub(super) cmin: Vec<usize>,
    pub(super) cmax: Vec<usize>,
    /// Per row: the class `c` if every pixel there has `G = P = c`.
    pub(super) row_uniform: Vec<u32>,
    /// Per row: its first and last runs (for the complement boxes' columns).
    pub(super) row_ends: Vec<RowEnds>,
    /// Every run of disagreeing, judged pixels, row by row (when listed).
    pub(super) disagreements: Vec<Disagreement>,
}

/// Calls `f(g, p, start, end)` for every maximal run of pixels where the
/// annotation is `g` and the prediction `p` throughout; returns the number
/// of runs. Uniform stretches are skipped 16 pixels at a time.
#[inline]
pub(super) fn for_each_joint_run<L: Label>(
    g: &[L],
    p: &[L],
    mut f: impl FnMut(L, L, usize, usize),
) -> usize {
    let n = g.len().min(p.len());
    let (g, p) = (&g[..n], &p[..n]);
    let (mut j, mut runs) = (0, 0);
    while j < n {
        let (gl, pl, start) = (g[j], p[j], j);
        j += 1;
        while j + 16 <= n
            && g[j..j + 16]
                .iter()
                .zip(&p[j..j + 16])
                .fold(true, |a, (&gv, &pv)| a & (gv == gl) & (pv == pl))
        {
            j += 16;
        }
        while j < n && g[j] == gl && p[j] == pl {
            j += 1;
        }
        f(gl, pl, start, j);
        runs += 1;
    }
    runs
}

/// What one [`Extents::scan_with`] pass also produces besides the extents.
pub(super) struct PassOutputs<'a> {
    /// The joint histogram (`side × side`, row = annotation slot), added to.
    pub(super) hist: Option<&'a mut [u64]>,
    /// Whether to list the disagreeing runs.
    pub(super) list_disagreements: bool,
}

impl Extents {
    /// The extents of classes `0..classes` (ids `≥ classes` count as none).
    pub(super) fn scan<L: Label>(
        &mut self,
        pred: ArrayView2<L>,
        gt: ArrayView2<L>,
        classes: usize,
    ) {
        let slots = Slots::new(classes, None);
        let out = PassOutputs {
            hist: None,
            list_disagreements: false,
        };
        self.scan_with(pred, gt, &slots, out);
    }

    /// The one pass over a pair: per run of equal (annotation, prediction)
    /// slots, the histogram cell, the class boxes and annotation counts, the
    /// rows' uniformity and ends, and (if asked) the disagreeing runs.
    pub(super) fn scan_with<L: Label>(
        &mut self,
        pred: ArrayView2<L>,
        gt: ArrayView2<L>,
        slots: &Slots,
        mut out: PassOutputs<'_>,
    ) {
        let classes = slots.classes();
        let side = classes + 2;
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
        self.row_ends.clear();
        self.disagreements.clear();
        // Copies of non-contiguous rows (transposed views); empty otherwise.
        let (mut gbuf, mut pbuf) = (Vec::new(), Vec::new());
        for (r, (grow, prow)) in gt.rows().into_iter().zip(pred.rows()).enumerate() {
            let g = row_slice(grow, &mut gbuf);
            let p = row_slice(prow, &mut pbuf);
            let mut ends = RowEnds {
                first: MIXED,
                first_end: 0,
                last: MIXED,
                last_start: 0,
            };
            let runs = for_each_joint_run(g, p, |gl, pl, a, b| {
                let (sg, sp) = (slots.slot(gl), slots.slot(pl));
                let agreed = if sg == sp { sg as u32 } else { MIXED };
                if a == 0 {
                    ends.first = agreed;
                    ends.first_end = b as u32;
                }
                ends.last = agreed;
                ends.last_start = a as u32;
                if let Some(h) = out.hist.as_deref_mut() {
                    h[sg * side + sp] += (b - a) as u64;
                }
                if sg < classes {
                    self.gt_count[sg] += (b - a) as u64;
                    self.extend(sg, r, a, b);
                }
                if sp < classes && sp != sg {
                    self.extend(sp, r, a, b);
                }
                if out.list_disagreements && sg != sp && !slots.is_ignore(gl) {
                    self.disagreements.push(Disagreement {
                        r: r as u32,
                        c0: a as u32,
                        c1: b as u32,
                        gt: sg as u32,
                        pred: sp as u32,
                    });
                }
            });
            let uniform = runs == 1 && ends.first != MIXED;
            self.row_uniform
                .push(if uniform { ends.first } else { MIXED });
            self.row_ends.push(ends);
        }
    }

    #[inline]
    pub(super) fn extend(&mut self, c: usize, r: usize, a: usize, b: usize) {
        self.rmin[c] = self.rmin[c].min(r);
        self.rmax[c] = self.rmax[c].max(r);
        self.cmin[c] = self.cmin[c].min(a);
        self.cmax[c] = self.cmax[c].max(b - 1);
    }

    /// Bounding box of `G == c ∪ P == c`.
    pub(super) fn object_box(&self, c: usize) -> Rect {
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

    /// Bounding box of the pixels where `G ≠ c` or `P ≠ c`: its rows are the
    /// first and last rows not uniformly `c`; in each such row the first
    /// such pixel is the end of its first run if that run is `c` on both
    /// sides, else column 0 (the last likewise).
    pub(super) fn complement_box(&self, c: usize) -> Rect {
        let c = c as u32;
        let (Some(r0), Some(r1)) = (
            self.row_uniform.iter().position(|&u| u != c),
            self.row_uniform.iter().rposition(|&u| u != c),
        ) else {
            return Rect::EMPTY;
        };
        let (mut c0, mut c1) = (self.cols, 0);
        for (u, e) in self.row_uniform[r0..=r1]
            .iter()
            .zip(&self.row_ends[r0..=r1])
        {
            if *u == c {
                continue;
            }
            let first = if e.first == c {
                e.first_end as usize
            } else {
                0
            };
            let last = if e.last == c {
                e.last_start as usize
            } else {
                self.cols
            };
            c0 = c0.min(first);
            c1 = c1.max(last);
        }
        Rect {
            r0,
            r1: r1 + 1,
            c0,
            c1,
        }
    }
}

/// A row as a slice: itself when contiguous, else copied into `buf`.
fn row_slice<'a, L: Label>(row: ndarray::ArrayView1<'a, L>, buf: &'a mut Vec<L>) -> &'a [L] {
    match row.to_slice() {
        Some(s) => s,
        None => {
            buf.clear();
            buf.extend(row.iter());
            buf
        }
    }
}

impl FbetaScratch {
    /// The window to compute class `c` on (the whole image with cropping off).
    pub(super) fn window(&self, c: usize, params: &FbetaParams) -> Rect {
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
    pub(super) fn crop_window(&self, c: usize, params: &FbetaParams) -> Rect {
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

    /// Fills `y`, `e` on `win`; false if the window holds no annotation pixel.
    pub(super) fn fill_window<L: Label>(
        &mut self,
        pred: ArrayView2<L>,
        gt: ArrayView2<L>,
        class: u16,
        ignore: Option<u16>,
        win: Rect,
    ) -> bool {
        let (class, ignore) = (usize::from(class), ignore.map_or(usize::MAX, usize::from));
        let w = win.c1 - win.c0;
        let n = win.area();
        // Every cell is written below: resize without clearing first.
        self.y.resize(n, false);
        self.e.resize(n, false);
        let fill = |ys: &mut [bool], es: &mut [bool], gv: L, pv: L| {
            let y = gv.id() == class;
            ys[0] = y;
            es[0] = gv.id() != ignore && y != (pv.id() == class);
        };
        // The class and the ignore id as labels (`judged_all`: no ignore id
        // this label type can hold); `None` when the class does not fit.
        let narrow = L::of_id(class).map(|cl| match L::of_id(ignore) {
            Some(ig) => (cl, ig, false),
            None => (cl, cl, true),
        });
        for (i, r) in (win.r0..win.r1).enumerate() {
            let g = gt.slice(s![r, win.c0..win.c1]);
            let p = pred.slice(s![r, win.c0..win.c1]);
            let (ys, es) = (
                &mut self.y[i * w..(i + 1) * w],
                &mut self.e[i * w..(i + 1) * w],
            );
            match (g.as_slice(), p.as_slice(), narrow) {
                (Some(g), Some(p), Some((cl, ig, judged_all))) => {
                    // Compared in the labels' own width (vectorised).
                    for (((y, e), &gv), &pv) in ys.iter_mut().zip(es.iter_mut()).zip(g).zip(p) {
                        let is = gv == cl;
                        *y = is;
                        *e = (judged_all | (gv != ig)) & (is != (pv == cl));
                    }
                }
                _ => {
                    for (j, (&gv, &pv)) in g.iter().zip(p.iter()).enumerate() {
                        fill(&mut ys[j..], &mut es[j..], gv, pv);
                    }
                }
            }
        }
        self.y.contains(&true)
    }
}
