//! Properties of the statistics functions (`bootstrap`, `compare_paired`, `occupancy_bins`): determinism for a seed across thread
//! counts and input orders, the permutation test on identical and on clearly
//! different runs, pairing errors, and bins that partition the images.

use proptest::prelude::*;

use affmetrics::ClassCounts;
use affmetrics::ClassSet;
use affmetrics::Metric;
use affmetrics::{Accumulator, MetricSet};
use affmetrics::{
    BootstrapOptions, bootstrap, stats::BinEdges, stats::PairedOptions, stats::compare_paired,
    stats::occupancy_bins,
};
use affmetrics::{per_image::ImageScores, per_image::PerImageTable, per_image::read_per_image_csv};

fn fixture(name: &str) -> (PerImageTable, ClassSet) {
    let t = read_per_image_csv(&crate::common::root().join("fixtures/stats").join(name)).unwrap();
    let classes = ClassSet::named(t.class_names.clone().unwrap()).unwrap();
    (t, classes)
}

fn pool(threads: usize) -> rayon::ThreadPool {
    rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .unwrap()
}

#[test]
fn same_seed_same_result_for_any_thread_count_and_input_order() {
    let (a, classes) = fixture("synth_a.csv");
    let (b, _) = fixture("synth_b.csv");
    let opts = BootstrapOptions {
        resamples: 400,
        level: 0.9,
        seed: 42,
    };
    let run = |threads: usize, images: &[ImageScores]| {
        pool(threads).install(|| bootstrap(images, &classes, a.metrics, &opts).unwrap())
    };
    let one = run(1, &a.images);
    let two = run(2, &a.images);
    assert_eq!(one, two);
    let mut reversed = a.images.clone();
    reversed.reverse();
    assert_eq!(one, run(2, &reversed));
    let other_seed = pool(2).install(|| {
        let o = BootstrapOptions { seed: 43, ..opts };
        bootstrap(&a.images, &classes, a.metrics, &o).unwrap()
    });
    assert_ne!(one.mean, other_seed.mean);
    assert_eq!(one.summary, other_seed.summary);

    let popts = PairedOptions {
        resamples: 300,
        permutations: 300,
        level: 0.95,
        seed: 9,
    };
    let paired = |threads: usize, x: &[ImageScores]| {
        pool(threads).install(|| compare_paired(x, &b.images, &classes, a.metrics, &popts).unwrap())
    };
    let p1 = paired(1, &a.images);
    assert_eq!(p1, paired(2, &a.images));
    assert_eq!(p1, paired(2, &reversed));
    // The paired bootstrap draws the resamples of `bootstrap` with the same seed.
    let single = pool(2).install(|| {
        let o = BootstrapOptions {
            resamples: 300,
            level: 0.95,
            seed: 9,
        };
        bootstrap(&a.images, &classes, a.metrics, &o).unwrap()
    });
    assert_eq!(p1.mean(Metric::Jaccard).a, *single.mean(Metric::Jaccard));
}

#[test]
fn identical_runs_give_p_one_and_a_zero_interval() {
    let (a, classes) = fixture("umd_a.csv");
    let opts = PairedOptions {
        resamples: 500,
        permutations: 500,
        level: 0.95,
        seed: 1,
    };
    let r = compare_paired(&a.images, &a.images, &classes, a.metrics, &opts).unwrap();
    let mut checked = 0;
    let all = r
        .classes
        .iter()
        .flat_map(|c| Metric::ALL.iter().map(move |&m| c.metrics.get(m)))
        .chain(Metric::ALL.iter().map(|&m| r.mean(m)));
    for d in all {
        if d.diff.value.is_none() {
            assert_eq!(d.p_permutation, None);
            continue;
        }
        assert_eq!(d.diff.value, Some(0.0));
        assert_eq!(d.p_permutation, Some(1.0));
        assert_eq!(d.p_bootstrap, Some(1.0));
        let ci = d.diff.ci.unwrap();
        assert_eq!((ci.lo, ci.hi), (0.0, 0.0));
        assert_eq!(d.significant(r.alpha()), Some(false));
        checked += 1;
    }
    assert!(checked > 25, "{checked}");
}

#[test]
fn a_clearly_worse_copy_is_significantly_worse() {
    let (a, classes) = fixture("umd_a.csv");
    let (w, _) = fixture("umd_worse.csv");
    let opts = PairedOptions {
        resamples: 2000,
        permutations: 2000,
        level: 0.99,
        seed: 2,
    };
    let r = compare_paired(&a.images, &w.images, &classes, a.metrics, &opts).unwrap();
    let mut cases = vec![
        r.mean(Metric::Jaccard),
        r.mean(Metric::Recall),
        r.mean(Metric::Fwb),
    ];
    let id = |name: &str| {
        (0..classes.len())
            .find(|&c| classes.name(c) == name)
            .unwrap()
    };
    cases.push(r.class(id("grasp"), Metric::Jaccard));
    cases.push(r.class(id("cut"), Metric::Jaccard));
    cases.push(r.class(id("grasp"), Metric::Fwb));
    // `contain` is annotated in 6 of the 20 images, `cut`'s F-beta defined in
    // 7: a permutation test on k informative images cannot go below
    // 2/2^k (1/32, 1/64), however large the difference.
    let floor = r
        .class(id("contain"), Metric::Jaccard)
        .p_permutation
        .unwrap();
    assert!(floor >= 1.0 / 32.0, "{floor}");
    let floor = r.class(id("cut"), Metric::Fwb).p_permutation.unwrap();
    assert!(floor >= 1.0 / 64.0, "{floor}");
    for d in cases {
        assert!(d.diff.value.unwrap() < 0.0, "{d:?}");
        assert!(d.diff.ci.unwrap().hi < 0.0, "{d:?}");
        assert!(d.p_bootstrap.unwrap() < 0.01, "{d:?}");
        assert!(d.p_permutation.unwrap() < 0.01, "{d:?}");
        assert_eq!(d.significant(0.01), Some(true));
    }
}

#[test]
fn a_uniformly_worse_copy_is_worse_in_every_class_of_300_images() {
    let (a, classes) = fixture("synth_a.csv");
    let mut worse = a.images.clone();
    for im in &mut worse {
        for k in im.counts.as_mut().unwrap() {
            let moved = k.tp / 5;
            k.tp -= moved;
            k.fn_ += moved;
        }
        for f in im.fwb.as_mut().unwrap().iter_mut().flatten() {
            *f *= 0.9;
        }
    }
    let opts = PairedOptions {
        resamples: 1000,
        permutations: 1000,
        level: 0.99,
        seed: 8,
    };
    let r = compare_paired(&a.images, &worse, &classes, a.metrics, &opts).unwrap();
    for m in [Metric::Jaccard, Metric::Recall, Metric::Dice, Metric::Fwb] {
        for d in r
            .classes
            .iter()
            .map(|c| c.metrics.get(m))
            .chain([r.mean(m)])
        {
            assert!(d.diff.ci.unwrap().hi < 0.0, "{m:?} {d:?}");
            assert!(d.p_bootstrap.unwrap() < 0.01, "{m:?} {d:?}");
            assert!(d.p_permutation.unwrap() < 0.01, "{m:?} {d:?}");
        }
    }
}

#[test]
fn runs_must_hold_the_same_images() {
    let (a, classes) = fixture("umd_a.csv");
    let mut b = a.images.clone();
    b.pop();
    b[0].key = "somewhere/else".into();
    let e = compare_paired(
        &a.images,
        &b,
        &classes,
        a.metrics,
        &PairedOptions::default(),
    )
    .unwrap_err()
    .to_string();
    assert!(
        e.contains("only in A: \"hammer_01/hammer_01_00000001\", \"mug_02/mug_02_00000007\""),
        "{e}"
    );
    assert!(e.contains("only in B: \"somewhere/else\""), "{e}");
    let bad = PairedOptions {
        resamples: 0,
        permutations: 0,
        ..PairedOptions::default()
    };
    assert!(compare_paired(&a.images, &a.images, &classes, a.metrics, &bad).is_err());
    let bad = BootstrapOptions {
        level: 1.0,
        ..BootstrapOptions::default()
    };
    assert!(bootstrap(&a.images, &classes, a.metrics, &bad).is_err());
    // F-beta requested from records that have none.
    let mut no_f = a.images.clone();
    no_f[3].fwb = None;
    let e = bootstrap(&no_f, &classes, a.metrics, &BootstrapOptions::default()).unwrap_err();
    assert!(e.to_string().contains("no F-beta values"), "{e}");
}

/// Per image: `(tp, fp, fn)` of three classes, and an occupancy.
type Images = Vec<(Vec<(u64, u64, u64)>, f64)>;

fn images_strategy() -> impl Strategy<Value = Images> {
    let class = (0u64..50, 0u64..20, 0u64..20);
    let occ = prop_oneof![
        0.0f64..110.0,
        Just(0.0),
        Just(1.0),
        Just(5.0),
        Just(100.0),
        Just(-3.0),
        Just(f64::NAN),
    ];
    prop::collection::vec((prop::collection::vec(class, 3), occ), 1..40)
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]

    #[test]
    fn bins_partition_the_images(data in images_strategy(), cut in 1usize..4) {
        let classes = ClassSet::numbered(3).unwrap();
        let metrics = MetricSet { jaccard: true, fwb: false };
        let images: Vec<ImageScores> = data.iter().enumerate().map(|(i, (c, _))| ImageScores {
            key: format!("im{i}"),
            counts: Some(c.iter().map(|&(tp, fp, fn_)| ClassCounts { tp, fp, fn_, tn: 0 }).collect()),
            fwb: None,
            boundary: None,
        }).collect();
        let occ: Vec<f64> = data.iter().map(|d| d.1).collect();
        let all_edges = [0.0, 1.0, 2.0, 5.0, 10.0, 20.0, 100.0];
        let edges = BinEdges::new(all_edges[..=cut.min(6) + 2].to_vec()).unwrap();
        let r = occupancy_bins(&images, &occ, &edges, &classes, metrics).unwrap();
        let mut seen = vec![0u32; images.len()];
        let mut merged = Accumulator::new(3, metrics);
        for (k, b) in r.bins.iter().enumerate() {
            prop_assert_eq!(b.images, b.members.len());
            for &i in &b.members {
                seen[i] += 1;
                prop_assert_eq!(edges.bin_of(occ[i]), Some(k));
                merged.add_image(images[i].counts.as_deref(), None).unwrap();
            }
            prop_assert_eq!(b.summary.images as usize, b.images);
        }
        for (key, x) in &r.outside {
            let i: usize = key[2..].parse().unwrap();
            seen[i] += 1;
            prop_assert!(edges.bin_of(*x).is_none());
            prop_assert!(x.is_nan() || *x < 0.0 || *x > *edges.edges().last().unwrap());
        }
        prop_assert!(seen.iter().all(|&s| s == 1));
        // The bins' images together give the summary of the images in range.
        let mut inside = Accumulator::new(3, metrics);
        for (im, x) in images.iter().zip(&occ) {
            if edges.bin_of(*x).is_some() {
                inside.add_image(im.counts.as_deref(), None).unwrap();
            }
        }
        prop_assert_eq!(merged.finish(&classes), inside.finish(&classes));
    }

    #[test]
    fn intervals_are_ordered_and_point_estimates_exact(data in images_strategy(), seed in 0u64..1000) {
        let classes = ClassSet::numbered(3).unwrap();
        let metrics = MetricSet { jaccard: true, fwb: true };
        let images: Vec<ImageScores> = data.iter().enumerate().map(|(i, (c, _))| ImageScores {
            key: format!("im{i}"),
            counts: Some(c.iter().map(|&(tp, fp, fn_)| ClassCounts { tp, fp, fn_, tn: 0 }).collect()),
            fwb: Some(c.iter().map(|&(tp, _, fn_)| (tp + fn_ > 0).then(|| tp as f64 / 64.0)).collect()),
            boundary: None,
        }).collect();
        let opts = BootstrapOptions { resamples: 50, level: 0.9, seed };
        let b = bootstrap(&images, &classes, metrics, &opts).unwrap();
        let mut acc = Accumulator::new(3, metrics);
        for im in &images { acc.add_image(im.counts.as_deref(), im.fwb.as_deref()).unwrap(); }
        prop_assert_eq!(&b.summary, &acc.finish(&classes));
        for c in 0..3 {
            for m in Metric::ALL {
                let e = b.class(c, m);
                prop_assert_eq!(e.value, b.summary.classes[c].value(m));
                prop_assert!(e.defined <= 50);
                if let Some(ci) = e.ci {
                    prop_assert!(0.0 <= ci.lo && ci.lo <= ci.hi && ci.hi <= 1.0, "{:?}", ci);
                }
            }
        }
    }
}
