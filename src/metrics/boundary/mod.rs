//! Boundary measures of label masks: Boundary IoU's bands and counts
//! (docs/metrics.md §7) and the surface distances HD95 and ASSD (§8).

mod band;
mod bf;
mod sums;
mod surface;

use ndarray::ArrayView2;
use serde::{Deserialize, Serialize};

use crate::metrics::{Label, Slots};

use band::{BoundaryScratch, boundary_counts};
pub use band::{BoundaryWidth, boundary_width, edge_distance, mask_boundary};
use bf::BfScratch;
pub use bf::{BfTolerance, boundary_f};
pub use sums::{BoundaryCounts, BoundaryMeasures, BoundarySums};
use surface::SurfaceScratch;
pub use surface::{SurfaceDistances, surface_distances};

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
    band: BoundaryScratch,
    surface: SurfaceScratch,
    bf: BfScratch,
    gt_crop: Vec<bool>,
    pred_crop: Vec<bool>,
}

/// Where a class lies in a pair: the bounding box `[row0, row1, col0,
/// col1]` (inclusive) of `G_c ∪ P_c`, and whether each is non-empty.
#[derive(Debug, Clone, Copy)]
struct ClassBox {
    bbox: [usize; 4],
    in_gt: bool,
    in_pred: bool,
}

/// The boundary measures of a label pair whose ids passed the validating
/// pass: Boundary IoU counts, surface distances and boundary F of every
/// class. `G_c = [G == c]`; for the distances and F, `P_c = [P == c]`
/// without the pixels annotated with the ignore id (DAVIS's void pixels).
/// Distances and F of a class are computed on the bounding box of
/// `G_c ∪ P_c` widened by one pixel: every surface and `seg2bmap` pixel
/// lies in it, and the widening is outside both masks as the image's
/// outside is, so the values are those of the whole image and the cost
/// follows the object.
pub(crate) fn measure_boundary<L: Label>(
    pred: ArrayView2<L>,
    gt: ArrayView2<L>,
    slots: &Slots,
    params: &BoundaryParams,
    buffers: &mut BoundaryBuffers,
) -> BoundaryMeasures {
    let (rows, cols) = gt.dim();
    let n = slots.classes();
    let mut counts = vec![BoundaryCounts::default(); n];
    let d = params.width.pixels(rows, cols);
    boundary_counts(pred, gt, slots, d, &mut buffers.band, &mut counts);
    let radius = params.bf_tolerance.radius(rows, cols);
    let mut distances = Vec::with_capacity(n);
    let mut bf = Vec::with_capacity(n);
    for (class, b) in class_boxes(pred, gt, slots).into_iter().enumerate() {
        if !(b.in_gt || b.in_pred) {
            distances.push(None);
            bf.push(None);
            continue;
        }
        let [r0, r1, c0, c1] = b.bbox;
        let (r0, r1) = (r0.saturating_sub(1), (r1 + 1).min(rows - 1));
        let (c0, c1) = (c0.saturating_sub(1), (c1 + 1).min(cols - 1));
        let (g, p) = (&mut buffers.gt_crop, &mut buffers.pred_crop);
        g.clear();
        p.clear();
        let window = ndarray::s![r0..=r1, c0..=c1];
        for (&gl, &pl) in gt.slice(window).iter().zip(pred.slice(window).iter()) {
            let keep = !slots.is_ignore(gl);
            g.push(gl.id() == class && keep);
            p.push(pl.id() == class && keep);
        }
        let (h, w) = (r1 - r0 + 1, c1 - c0 + 1);
        distances.push(
            (b.in_gt && b.in_pred)
                .then(|| buffers.surface.distances(p, g, h, w, params.spacing))
                .flatten(),
        );
        bf.push(Some(buffers.bf.f_measure(p, g, h, w, radius)));
    }
    BoundaryMeasures {
        counts,
        distances,
        bf,
    }
}

/// Every class's [`ClassBox`] (ignore pixels belong to no class).
fn class_boxes<L: Label>(pred: ArrayView2<L>, gt: ArrayView2<L>, slots: &Slots) -> Vec<ClassBox> {
    let n = slots.classes();
    let mut boxes = vec![
        ClassBox {
            bbox: [usize::MAX, 0, usize::MAX, 0],
            in_gt: false,
            in_pred: false,
        };
        n
    ];
    for (r, (grow, prow)) in gt.rows().into_iter().zip(pred.rows()).enumerate() {
        for (c, (&g, &p)) in grow.iter().zip(prow.iter()).enumerate() {
            if slots.is_ignore(g) {
                continue;
            }
            for (is_gt, id) in [(true, g.id()), (false, p.id())] {
                if id < n {
                    let b = &mut boxes[id];
                    if is_gt {
                        b.in_gt = true;
                    } else {
                        b.in_pred = true;
                    }
                    let k = &mut b.bbox;
                    *k = [k[0].min(r), k[1].max(r), k[2].min(c), k[3].max(c)];
                }
            }
        }
    }
    boxes
}

#[cfg(test)]
mod tests {
    use super::*;
    use ndarray::Array2;
    use proptest::prelude::*;

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(400))]

        /// The cropped per-class values equal those of the whole masks.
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
}
