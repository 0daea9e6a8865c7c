//! Crop geometry of the fast path: rectangles, the one pass over an image
//! pair that finds every class's object and complement boxes, and the
//! window buffers `y`, `e` of one class.

use ndarray::{ArrayView2, s};

use super::{FbetaParams, FbetaScratch};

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

/// Marks a row or column that is not uniformly one agreed class.
pub(super) const MIXED: u32 = u32::MAX;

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
    /// Per row / column: the class `c` if every pixel there has `G = P = c`.
    pub(super) row_uniform: Vec<u32>,
    pub(super) col_uniform: Vec<u32>,
    pub(super) gbuf: Vec<u16>,
    pub(super) pbuf: Vec<u16>,
}

/// Calls `f(label, start, end)` for every run of equal labels; returns the
/// number of runs.
#[inline]
pub(super) fn for_each_run(row: &[u16], mut f: impl FnMut(u16, usize, usize)) -> usize {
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
    pub(super) fn scan(&mut self, pred: ArrayView2<u16>, gt: ArrayView2<u16>, classes: usize) {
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

    /// Bounding box of the pixels where `G ≠ c` or `P ≠ c`.
    pub(super) fn complement_box(&self, c: usize) -> Rect {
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
    pub(super) fn fill_window(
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
