//! Criterion benches of the per-image kernels on a 640×480 label mask whose
//! object covers ~4 % of the image: distance transform, Gaussian filter,
//! weighted F-beta (crop, complement, whole image, all classes) and the
//! 8-class confusion pass. `cargo bench --bench kernels`.
//!
//! The masks are generated with integer arithmetic only, identically in
//! `scripts/bench_pysod.py`, which times PySODMetrics on the same pairs.

use std::hint::black_box;
use std::time::Duration;

use affmetrics::{
    FbetaParams, class_counts, metrics::DistanceTransform, metrics::FbetaScratch,
    metrics::GaussianFilter, metrics::convolve_same, metrics::weighted_fbeta,
    metrics::weighted_fbeta_all, weighted_fbeta_class,
};
use criterion::{Criterion, criterion_group, criterion_main};
use ndarray::Array2;

const H: usize = 480;
const W: usize = 640;
const SEED: u64 = 1;

fn splitmix64(x: u64) -> u64 {
    let mut z = x.wrapping_add(0x9E37_79B9_7F4A_7C15);
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

fn inside(r: usize, c: usize, cy: i64, cx: i64, a: i64, b: i64) -> bool {
    let (dr, dc) = (r as i64 - cy, c as i64 - cx);
    dr * dr * a * a + dc * dc * b * b <= a * a * b * b
}

/// A tool-like ellipse (~4.3 % of the image) split into class 1 (handle) and
/// class 2 (blade); the prediction shifted, resized, split elsewhere, with
/// ragged edges.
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
        if band && splitmix64((SEED << 32) + (r * W + c) as u64) % 10 < 3 {
            label = if label != 0 { 0 } else { side };
        }
        label
    });
    (gt, pred)
}

fn kernels(cr: &mut Criterion) {
    let (gt, pred) = masks();
    let params = FbetaParams::default();
    let y1: Vec<bool> = gt.iter().map(|&g| g == 1).collect();
    let e1: Vec<f64> = gt
        .iter()
        .zip(pred.iter())
        .map(|(&g, &p)| f64::from(u8::from((g == 1) != (p == 1))))
        .collect();

    let mut dt = DistanceTransform::new();
    cr.bench_function("edt/full 640x480", |b| {
        b.iter(|| dt.compute_slice(black_box(&y1), H, W).expect("valid map"))
    });

    let mut filter = GaussianFilter::new(7, 5.0).expect("valid kernel");
    let mut out = Vec::new();
    cr.bench_function("filter/separable 7x7 640x480", |b| {
        b.iter(|| filter.apply(black_box(&e1), H, W, &mut out))
    });
    let e1_map = Array2::from_shape_vec((H, W), e1.clone()).expect("shape");
    let kernel = filter.kernel().to_owned();
    let mut slow = cr.benchmark_group("slow");
    slow.sample_size(10);
    slow.bench_function("filter/direct 7x7 640x480", |b| {
        b.iter(|| convolve_same(black_box(e1_map.view()), kernel.view()))
    });
    let yb = gt.mapv(|g| g == 1);
    let pb = pred.mapv(|p| f64::from(u8::from(p == 1)));
    slow.bench_function("fbeta/reference full image class 1", |b| {
        b.iter(|| weighted_fbeta(black_box(yb.view()), pb.view(), &params).expect("valid input"))
    });
    slow.finish();

    let mut scratch = FbetaScratch::new();
    for (name, class) in [
        ("fbeta/class 1 crop", 1u16),
        ("fbeta/class 2 crop", 2),
        ("fbeta/class 0 complement", 0),
    ] {
        cr.bench_function(name, |b| {
            b.iter(|| {
                weighted_fbeta_class(
                    black_box(pred.view()),
                    gt.view(),
                    class,
                    None,
                    &params,
                    &mut scratch,
                )
                .expect("valid input")
            })
        });
    }
    cr.bench_function("fbeta/all 8 classes (3 present)", |b| {
        b.iter(|| {
            weighted_fbeta_all(
                black_box(pred.view()),
                gt.view(),
                8,
                None,
                &params,
                &mut scratch,
            )
            .expect("valid input")
        })
    });
    let mut full = FbetaScratch::new();
    full.set_crop(false);
    cr.bench_function("fbeta/class 1 whole image (no crop)", |b| {
        b.iter(|| {
            weighted_fbeta_class(
                black_box(pred.view()),
                gt.view(),
                1,
                None,
                &params,
                &mut full,
            )
            .expect("valid input")
        })
    });

    cr.bench_function("confusion/class_counts 8 classes 640x480", |b| {
        b.iter(|| class_counts(black_box(pred.view()), gt.view(), 8, None))
    });
}

criterion_group! {
    name = benches;
    config = Criterion::default()
        .sample_size(20)
        .warm_up_time(Duration::from_millis(500))
        .measurement_time(Duration::from_secs(2));
    targets = kernels
}
criterion_main!(benches);
