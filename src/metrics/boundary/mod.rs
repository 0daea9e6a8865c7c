//! Boundary measures of label masks: Boundary IoU's bands and counts
//! (docs/metrics.md §7) and the surface distances HD95 and ASSD (§8).

mod band;
mod bf;
mod bits;
mod scan;
mod sparse;
mod sums;
mod surface;
#[cfg(test)]
mod test_masks;

use ndarray::ArrayView2;
use serde::{Deserialize, Serialize};

use crate::metrics::{Label, Slots};

use band::contiguous;
pub use band::{BoundaryWidth, boundary_width, edge_distance, mask_boundary};
use bf::{BfScratch, f_of_counts};
pub use bf::{BfTolerance, boundary_f};
use bits::{BandMaps, band_counts};
use scan::{ClassPixels, PairScan, scan_pair, scan_seeds};
use sparse::{Budget, RowIndex};
pub use sums::{BoundaryCounts, BoundaryMeasures, BoundarySums};
pub use surface::{SurfaceDistances, surface_distances};
use surface::{SurfaceScratch, summarize};

/// The settings of the boundary measures (`--metrics …,boundary`).
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize)]
pub struct BoundaryParams {
    /// Boundary IoU's band width.
    #[serde(rename = "boundary")]
    pub width: BoundaryWidth,
    /// The pixel size `[row, column]` of the surface distances (`None`:
    /// distances in pixels).
    #[serde(default)]
    pub spacing: Option<[f64; 2]>,
    /// The boundary F-score's match tolerance.
    #[serde(default)]
    pub bf_tolerance: BfTolerance,
    /// Only Boundary IoU is computed (`--metrics boundary-iou`): the
    /// boundary F and the surface distances are left out (`None`), and the
    /// settings record `boundary_iou_only: true` (absent when `false`, so
    /// the documents of the whole family are unchanged).
    #[serde(
        default,
        rename = "boundary_iou_only",
        skip_serializing_if = "std::ops::Not::not"
    )]
    pub iou_only: bool,
}

impl BoundaryParams {
    /// Checks settings read from a file (or given by a caller).
    pub fn check(&self) -> Result<(), String> {
        match self.width {
            BoundaryWidth::Ratio(r) if !(r.is_finite() && r > 0.0) => {
                return Err(format!("boundary ratio {r} is not a positive number"));
            }
            BoundaryWidth::Pixels(0) => return Err("boundary width of 0 pixels".into()),
            _ => {}
        }
        if let Some(s) = self.spacing {
            if !s.iter().all(|v| v.is_finite() && *v > 0.0) {
                return Err(format!("pixel spacing {s:?} is not two positive numbers"));
            }
        }
        match self.bf_tolerance {
            BfTolerance::Fraction(f) if !(f.is_finite() && f > 0.0 && f < 1.0) => Err(format!(
                "boundary F tolerance {f} is not a fraction in (0, 1)"
            )),
            _ => Ok(()),
        }
    }
}

/// Per-thread buffers of [`measure_boundary`].
#[derive(Debug, Clone, Default)]
pub(crate) struct BoundaryBuffers {
    scan: PairScan,
    bands: BandMaps,
    index: [RowIndex; 2],
    squared: Vec<u64>,
    values: Vec<f64>,
    surface: SurfaceScratch,
    bf: BfScratch,
    gt_crop: Vec<bool>,
    pred_crop: Vec<bool>,
}

/// The boundary measures of a label pair whose ids passed the validating
/// pass: Boundary IoU counts, surface distances and boundary F of every
/// class. `G_c = [G == c]`; for the distances and F, `P_c = [P == c]`
/// without the pixels annotated with the ignore id (DAVIS's void pixels).
///
/// With [`BoundaryParams::iou_only`], one word-level pass of each mask
/// finds the seeds alone and the distances and F are `None`. Otherwise
/// one scan of each mask finds the seeds of Boundary IoU's bands and, per
/// class, the surface and `seg2bmap` pixels as sparse lists; distances
/// and matches are then searched among those pixels (exact integers). A
/// class whose search would cost more than a distance transform of its
/// box, and the distances with a pixel spacing, are computed on the
/// bounding box of `G_c ∪ P_c` widened by one pixel instead: every surface
/// and `seg2bmap` pixel lies in it, and the widening is outside both masks
/// as the image's outside is, so the values are those of the whole image.
pub(crate) fn measure_boundary<L: Label>(
    pred: ArrayView2<L>,
    gt: ArrayView2<L>,
    slots: &Slots,
    params: &BoundaryParams,
    buffers: &mut BoundaryBuffers,
) -> BoundaryMeasures {
    measure(pred, gt, slots, params, buffers, Path::Sparse)
}

/// How [`measure`] computes the distances and F.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Path {
    /// Searches among the sparse pixels, the box's transforms past the budget.
    Sparse,
    /// Always the transforms over the class's box (the reference).
    #[cfg(test)]
    Dense,
}

fn measure<L: Label>(
    pred: ArrayView2<L>,
    gt: ArrayView2<L>,
    slots: &Slots,
    params: &BoundaryParams,
    buffers: &mut BoundaryBuffers,
    path: Path,
) -> BoundaryMeasures {
    let (rows, cols) = gt.dim();
    let n = slots.classes();
    let (g, p) = (contiguous(gt), contiguous(pred));
    if params.iou_only {
        scan_seeds(&p, &g, rows, cols, &mut buffers.scan);
    } else {
        scan_pair(&p, &g, rows, cols, slots, &mut buffers.scan);
    }
    let mut counts = vec![BoundaryCounts::default(); n];
    let d = params.width.pixels(rows, cols);
    let seeds = &buffers.scan.seeds;
    band_counts(
        &p,
        &g,
        rows,
        cols,
        slots,
        d,
        seeds,
        &buffers.scan.uniform,
        &mut buffers.bands,
        &mut counts,
    );
    if params.iou_only {
        return BoundaryMeasures {
            counts,
            distances: vec![None; n],
            bf: vec![None; n],
        };
    }
    let radius = params.bf_tolerance.radius(rows, cols);
    let mut distances = Vec::with_capacity(n);
    let mut bf = Vec::with_capacity(n);
    for class in 0..n {
        let px = &buffers.scan.classes[class];
        let (in_gt, in_pred) = (!px.surface[0].is_empty(), !px.surface[1].is_empty());
        let boxes = [px.surface[0].bbox(), px.surface[1].bbox()];
        let Some(bbox) = boxes.into_iter().flatten().reduce(|a, b| {
            [
                a[0].min(b[0]),
                a[1].max(b[1]),
                a[2].min(b[2]),
                a[3].max(b[3]),
            ]
        }) else {
            distances.push(None);
            bf.push(None);
            continue;
        };
        let crop = Crop::around(bbox, rows, cols);
        let budget = (crop.h * crop.w) as u64;
        let sparse = path == Path::Sparse;
        let mut dist = None;
        if in_gt && in_pred && sparse && params.spacing.is_none() {
            dist = sparse_distances(
                px,
                &mut buffers.index,
                budget,
                &mut buffers.squared,
                &mut buffers.values,
            );
        }
        let mut f = None;
        if sparse {
            f = sparse_bf(px, &mut buffers.index, radius, budget);
        }
        if (in_gt && in_pred && dist.is_none()) || f.is_none() {
            crop.fill(
                pred,
                gt,
                slots,
                class,
                &mut buffers.pred_crop,
                &mut buffers.gt_crop,
            );
            let (pc, gc) = (&buffers.pred_crop, &buffers.gt_crop);
            if in_gt && in_pred && dist.is_none() {
                dist = buffers
                    .surface
                    .distances(pc, gc, crop.h, crop.w, params.spacing);
            }
            if f.is_none() {
                f = Some(buffers.bf.f_measure(pc, gc, crop.h, crop.w, radius));
            }
        }
        distances.push(dist);
        bf.push(f);
    }
    BoundaryMeasures {
        counts,
        distances,
        bf,
    }
}

/// HD95 and ASSD from the sparse surfaces (both non-empty); `None` past the
/// budget.
fn sparse_distances(
    px: &ClassPixels,
    index: &mut [RowIndex; 2],
    budget: u64,
    squared: &mut Vec<u64>,
    values: &mut Vec<f64>,
) -> Option<SurfaceDistances> {
    let mut budget = Budget(budget);
    index[0].build(&px.surface[0]);
    index[1].build(&px.surface[1]);
    squared.clear();
    sparse::squared_distances(&px.surface[1], &mut index[0], &mut budget, squared)?;
    sparse::squared_distances(&px.surface[0], &mut index[1], &mut budget, squared)?;
    values.clear();
    values.extend(squared.iter().map(|&d| (d as f64).sqrt()));
    Some(summarize(values))
}

/// The boundary F from the sparse `seg2bmap` pixels; `None` past the budget.
fn sparse_bf(px: &ClassPixels, index: &mut [RowIndex; 2], radius: u64, budget: u64) -> Option<f64> {
    let [gt_edges, pred_edges] = &px.edges;
    let pixels = [pred_edges.len() as u64, gt_edges.len() as u64];
    if pixels.contains(&0) {
        return Some(f_of_counts(pixels, [0, 0]));
    }
    let mut budget = Budget(budget);
    index[0].build(gt_edges);
    index[1].build(pred_edges);
    let fg = sparse::matched(pred_edges, &mut index[0], radius, &mut budget)?;
    let gm = sparse::matched(gt_edges, &mut index[1], radius, &mut budget)?;
    Some(f_of_counts(pixels, [fg, gm]))
}

/// A class's bounding box widened by one pixel (clipped to the image).
#[derive(Debug, Clone, Copy)]
struct Crop {
    r0: usize,
    c0: usize,
    h: usize,
    w: usize,
}

impl Crop {
    fn around([r0, r1, c0, c1]: [usize; 4], rows: usize, cols: usize) -> Self {
        let (r0, r1) = (r0.saturating_sub(1), (r1 + 1).min(rows - 1));
        let (c0, c1) = (c0.saturating_sub(1), (c1 + 1).min(cols - 1));
        Crop {
            r0,
            c0,
            h: r1 - r0 + 1,
            w: c1 - c0 + 1,
        }
    }

    /// `P_c` and `G_c` over the crop, row-major.
    fn fill<L: Label>(
        &self,
        pred: ArrayView2<L>,
        gt: ArrayView2<L>,
        slots: &Slots,
        class: usize,
        p: &mut Vec<bool>,
        g: &mut Vec<bool>,
    ) {
        g.clear();
        p.clear();
        let window = ndarray::s![self.r0..self.r0 + self.h, self.c0..self.c0 + self.w];
        for (&gl, &pl) in gt.slice(window).iter().zip(pred.slice(window).iter()) {
            let keep = !slots.is_ignore(gl);
            g.push(gl.id() == class && keep);
            p.push(pl.id() == class && keep);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use ndarray::Array2;
    use proptest::prelude::*;

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(400))]

        /// The per-class values (sparse searches, box transforms past the
        /// budget) equal those of the whole masks.
        #[test]
        fn crops_change_nothing(
            (g, p) in (1usize..12, 1usize..12).prop_flat_map(|(r, c)| (
                proptest::collection::vec(prop_oneof![4 => 0u8..3, 1 => Just(9u8)], r * c)
                    .prop_map(move |v| Array2::from_shape_vec((r, c), v).unwrap()),
                proptest::collection::vec(0u8..3, r * c)
                    .prop_map(move |v| Array2::from_shape_vec((r, c), v).unwrap()),
            )),
            radius in 0u32..3,
        ) {
            let slots = Slots::new(3, Some(9));
            let params = BoundaryParams {
                bf_tolerance: BfTolerance::Pixels(radius),
                ..BoundaryParams::default()
            };
            let m = measure_boundary(p.view(), g.view(), &slots, &params, &mut BoundaryBuffers::default());
            for class in 0..3u8 {
                let gm = g.mapv(|v| v == class);
                let pm = ndarray::Zip::from(&p).and(&g).map_collect(|&v, &gv| v == class && gv != 9);
                let c = class as usize;
                prop_assert_eq!(m.distances[c], surface_distances(pm.view(), gm.view(), None));
                let present = gm.iter().chain(pm.iter()).any(|&v| v);
                let want = present.then(|| boundary_f(pm.view(), gm.view(), u64::from(radius)));
                prop_assert_eq!(m.bf[c], want);
            }
        }
    }

    fn check_paths(
        g: &Array2<u8>,
        p: &Array2<u8>,
        params: &BoundaryParams,
    ) -> Result<(), TestCaseError> {
        let slots = Slots::new(4, Some(test_masks::IGNORE.into()));
        let mut buffers = BoundaryBuffers::default();
        let sparse = measure(
            p.view(),
            g.view(),
            &slots,
            params,
            &mut buffers,
            Path::Sparse,
        );
        let dense = measure(
            p.view(),
            g.view(),
            &slots,
            params,
            &mut buffers,
            Path::Dense,
        );
        prop_assert_eq!(&sparse, &dense);
        // The buffers carry nothing from one pair to the next.
        let fresh = measure(
            p.view(),
            g.view(),
            &slots,
            params,
            &mut BoundaryBuffers::default(),
            Path::Sparse,
        );
        prop_assert_eq!(&sparse, &fresh);
        Ok(())
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(600))]

        /// The sparse searches give exactly the transforms' values (the
        /// distances to the bit), on masks large enough for the scan to
        /// skip blocks, with ignore pixels in both masks.
        #[test]
        fn sparse_search_equals_the_transforms(
            (g, p) in test_masks::pair(4),
            radius in prop_oneof![0u32..4, Just(40u32)],
            spacing in prop_oneof![4 => Just(None), 1 => Just(Some([0.5, 2.0]))],
        ) {
            let params = BoundaryParams {
                bf_tolerance: BfTolerance::Pixels(radius),
                spacing,
                ..BoundaryParams::default()
            };
            check_paths(&g, &p, &params)?;
        }
    }

    /// Far-apart thin masks: the search outruns its budget and the
    /// transforms take over, with the same values.
    #[test]
    fn searches_past_the_budget_fall_back() {
        let mut g = Array2::<u8>::zeros((200, 320));
        let mut p = Array2::<u8>::zeros((200, 320));
        for r in 0..200 {
            g[[r, 1]] = 1;
            p[[r, 300]] = 1;
        }
        let slots = Slots::new(4, Some(test_masks::IGNORE.into()));
        let mut buffers = BoundaryBuffers::default();
        let (gs, ps) = (g.as_slice().unwrap(), p.as_slice().unwrap());
        scan_pair(ps, gs, 200, 320, &slots, &mut buffers.scan);
        let px = &buffers.scan.classes[1];
        let (budget, mut sq, mut v) = (200 * 302, Vec::new(), Vec::new());
        assert!(sparse_distances(px, &mut buffers.index, budget, &mut sq, &mut v).is_none());
        assert!(sparse_distances(px, &mut buffers.index, u64::MAX, &mut sq, &mut v).is_some());
        let params = BoundaryParams {
            bf_tolerance: BfTolerance::Pixels(500),
            ..BoundaryParams::default()
        };
        check_paths(&g, &p, &params).unwrap();
        let m = measure(
            p.view(),
            g.view(),
            &slots,
            &params,
            &mut buffers,
            Path::Sparse,
        );
        let d = m.distances[1].unwrap();
        assert_eq!((d.hd95, d.assd), (299.0, 299.0));
    }
}
