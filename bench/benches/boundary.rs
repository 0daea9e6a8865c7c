//! Criterion benches of the boundary measures per pair against the
//! measures they sit beside, on the 640×480 pair of `kernels.rs` (an
//! object of ~4 % of the image in two classes, ragged edges): one pair
//! through `Evaluator::evaluate_masks` with J only, J + the boundary family,
//! and F-beta only, plus the public chessboard map `edge_distance` (the
//! form of Boundary IoU's band that band.rs proves equal to the official
//! erosion). `cargo bench -p affmetrics-bench --bench boundary`.

use std::hint::black_box;
use std::time::Duration;

use affmetrics::{
    ClassSet, EvalOptions, Evaluator, MetricSet, dataset::Pair, metrics::BoundaryParams,
    metrics::FbetaScratch, metrics::edge_distance,
};
use criterion::{Criterion, criterion_group, criterion_main};
use ndarray::Array2;

const H: usize = 480;
const W: usize = 640;

fn inside(r: usize, c: usize, cy: i64, cx: i64, a: i64, b: i64) -> bool {
    let (dr, dc) = (r as i64 - cy, c as i64 - cx);
    dr * dr * a * a + dc * dc * b * b <= a * a * b * b
}

fn splitmix64(x: u64) -> u64 {
    let mut z = x.wrapping_add(0x9E37_79B9_7F4A_7C15);
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

/// The pair of `kernels.rs` (same construction, seed 1).
fn masks() -> (Array2<u16>, Array2<u16>) {
    let gt = Array2::from_shape_fn((H, W), |(r, c)| {
        if inside(r, c, 240, 320, 110, 38) {
            if c < 340 { 1 } else { 2 }
        } else {
            0
        }
    });
    let pred = Array2::from_shape_fn((H, W), |(r, c)| {
        let side = if c < 330 { 1 } else { 2 };
        let mut label = if inside(r, c, 243, 316, 114, 35) {
            side
        } else {
            0
        };
        let band = inside(r, c, 243, 316, 116, 37) && !inside(r, c, 243, 316, 112, 33);
        if band && splitmix64((1 << 32) + (r * W + c) as u64) % 10 < 3 {
            label = if label != 0 { 0 } else { side };
        }
        label
    });
    (gt, pred)
}

fn per_pair(cr: &mut Criterion) {
    let (gt, pred) = masks();
    let classes = ClassSet::numbered(8).expect("8 classes");
    let pair = Pair {
        key: "a".into(),
        pred: "a.png".into(),
        gt: "a.png".into(),
    };
    let runs = [
        (
            "pair/J only",
            MetricSet {
                jaccard: true,
                fwb: false,
            },
            None,
        ),
        (
            "pair/J + boundary family",
            MetricSet {
                jaccard: true,
                fwb: false,
            },
            Some(BoundaryParams::default()),
        ),
        (
            "pair/F-beta only",
            MetricSet {
                jaccard: false,
                fwb: true,
            },
            None,
        ),
        ("pair/J + F-beta (all)", MetricSet::default(), None),
    ];
    for (name, metrics, boundary) in runs {
        let eval = Evaluator::new(EvalOptions {
            metrics,
            boundary,
            ..EvalOptions::new(classes.clone())
        });
        let mut scratch = FbetaScratch::new();
        cr.bench_function(name, |b| {
            b.iter(|| black_box(eval.evaluate_masks(&pair, &pred, &gt, &mut scratch).is_ok()))
        });
    }
    cr.bench_function("boundary/edge_distance 640x480", |b| {
        b.iter(|| black_box(edge_distance(gt.view())[[240, 320]]))
    });
}

criterion_group! {
    name = benches;
    config = Criterion::default().measurement_time(Duration::from_secs(3)).sample_size(30);
    targets = per_pair
}
criterion_main!(benches);
