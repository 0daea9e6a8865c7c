//! Bootstrap and paired comparison on 14,000 images × 8 classes (the size of
//! CHOC-B), 1,000 resamples: `cargo bench --bench stats`.

use std::hint::black_box;

use criterion::{Criterion, criterion_group, criterion_main};

use affmetrics::ClassCounts;
use affmetrics::ClassSet;
use affmetrics::MetricSet;
use affmetrics::per_image::ImageScores;
use affmetrics::{BootstrapOptions, bootstrap, stats::PairedOptions, stats::compare_paired};

/// Synthetic per-image records: 640×480 images, counts and F-beta values from
/// a fixed linear congruential generator; classes 1..8 present in about half
/// of the images.
fn images(n: usize, classes: usize, salt: u64) -> Vec<ImageScores> {
    let mut state = 0x2545_f491_4f6c_dd1d_u64 ^ salt;
    let mut next = move |m: u64| {
        state = state
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        (state >> 33) % m
    };
    (0..n)
        .map(|i| {
            let mut counts = Vec::with_capacity(classes);
            let mut fwb = Vec::with_capacity(classes);
            for c in 0..classes {
                let present = c == 0 || next(2) == 0;
                let area = if present { 1000 + next(20_000) } else { 0 };
                let tp = area * (50 + next(50)) / 100;
                let fp = next(2_000);
                let fn_ = area - tp;
                counts.push(ClassCounts {
                    tp,
                    fp,
                    fn_,
                    tn: 307_200 - tp - fp - fn_,
                });
                fwb.push(present.then(|| next(1000) as f64 / 1000.0));
            }
            ImageScores {
                key: format!("{i:06}"),
                counts: Some(counts),
                fwb: Some(fwb),
                boundary: None,
            }
        })
        .collect()
}

fn bench(c: &mut Criterion) {
    let classes = ClassSet::numbered(8).unwrap();
    let a = images(14_000, 8, 1);
    let b = images(14_000, 8, 2);
    let metrics = MetricSet::default();
    let mut g = c.benchmark_group("stats_14000x8");
    g.sample_size(10);
    let opts = BootstrapOptions {
        resamples: 1000,
        level: 0.95,
        seed: 1,
    };
    g.bench_function("bootstrap_1000", |bench| {
        bench.iter(|| black_box(bootstrap(&a, &classes, metrics, &opts).unwrap()))
    });
    let one_thread = rayon::ThreadPoolBuilder::new()
        .num_threads(1)
        .build()
        .unwrap();
    g.bench_function("bootstrap_1000_one_thread", |bench| {
        bench.iter(|| {
            one_thread.install(|| black_box(bootstrap(&a, &classes, metrics, &opts).unwrap()))
        })
    });
    let jaccard_only = MetricSet {
        jaccard: true,
        fwb: false,
    };
    g.bench_function("bootstrap_1000_jaccard_only", |bench| {
        bench.iter(|| black_box(bootstrap(&a, &classes, jaccard_only, &opts).unwrap()))
    });
    let paired = PairedOptions {
        resamples: 1000,
        permutations: 1000,
        level: 0.95,
        seed: 1,
    };
    g.bench_function("paired_1000_boot_1000_perm", |bench| {
        bench.iter(|| black_box(compare_paired(&a, &b, &classes, metrics, &paired).unwrap()))
    });
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
