//! Label pairs for the property tests: random rectangles of a few ids over
//! a background, sprinkled pixels, and the ignore id in the annotation, at
//! sizes where whole blocks of the scan are uniform and others are not.

use ndarray::Array2;
use proptest::prelude::*;

/// The ignore id of the annotations.
pub(super) const IGNORE: u8 = 9;

/// One painted rectangle: `(row, col, height, width, id)`.
type Shape = (usize, usize, usize, usize, u8);

fn paint(rows: usize, cols: usize, shapes: &[Shape], dots: &[(usize, u8)]) -> Array2<u8> {
    let mut m = Array2::zeros((rows, cols));
    for &(r, c, h, w, id) in shapes {
        for rr in r % rows..(r % rows + h).min(rows) {
            for cc in c % cols..(c % cols + w).min(cols) {
                m[[rr, cc]] = id;
            }
        }
    }
    for &(i, id) in dots {
        m[[i / cols % rows, i % cols]] = id;
    }
    m
}

/// `(annotation, prediction)` of one size, ids `0..classes`, the
/// annotation also holding [`IGNORE`] pixels and the prediction
/// occasionally the ignore id too.
pub(super) fn pair(classes: u8) -> impl Strategy<Value = (Array2<u8>, Array2<u8>)> {
    let shapes = || {
        proptest::collection::vec(
            (0usize..90, 0usize..90, 1usize..40, 1usize..50, 0..classes),
            0..6,
        )
    };
    let dots = |ids: BoxedStrategy<u8>| proptest::collection::vec((0usize..10_000, ids), 0..12);
    let gt_ids = prop_oneof![6 => 0..classes, 1 => Just(IGNORE)].boxed();
    let pred_ids = prop_oneof![12 => 0..classes, 1 => Just(IGNORE)].boxed();
    (
        1usize..70,
        1usize..90,
        shapes(),
        dots(gt_ids.clone()),
        shapes(),
        dots(pred_ids),
        0usize..3,
    )
        .prop_map(move |(rows, cols, gs, gd, ps, pd, ignore_box)| {
            let mut gs = gs;
            if ignore_box > 0 {
                gs.push((ignore_box * 7, ignore_box * 11, 5, 9, IGNORE));
            }
            (paint(rows, cols, &gs, &gd), paint(rows, cols, &ps, &pd))
        })
}
