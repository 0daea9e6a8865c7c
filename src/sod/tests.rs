//! Property tests: the fast kernels against literal versions.

use ndarray::Array2;
use proptest::prelude::*;

use super::*;
use crate::{metrics::FbetaParams, metrics::weighted_fbeta};

fn pair_strategy() -> impl Strategy<Value = (Array2<f64>, Array2<bool>)> {
    (1usize..12, 1usize..12).prop_flat_map(|(h, w)| {
        (
            proptest::collection::vec(0u8..=255, h * w),
            proptest::collection::vec(any::<bool>(), h * w),
        )
            .prop_map(move |(p, g)| {
                let pred = Array2::from_shape_vec(
                    (h, w),
                    p.iter().map(|&v| f64::from(v) / 255.0).collect(),
                )
                .unwrap();
                (pred, Array2::from_shape_vec((h, w), g).unwrap())
            })
    })
}

/// The curves' counts, literally: quantise, then count `q ≥ t`.
fn naive_positives(pred: &Array2<f64>, gt: &Array2<bool>, t: usize) -> (u64, u64) {
    let (mut tp, mut fp) = (0, 0);
    for (&p, &y) in pred.iter().zip(gt.iter()) {
        if ((p * 255.0).floor() as usize) >= t {
            if y { tp += 1 } else { fp += 1 }
        }
    }
    (tp, fp)
}

proptest! {
    #[test]
    fn soft_wfm_equals_the_reference((pred, gt) in pair_strategy()) {
        let p = FbetaParams::default();
        let fast = weighted_fmeasure(pred.view(), gt.view(), &p, &mut WfmScratch::default()).unwrap();
        let reference = weighted_fbeta(gt.view(), pred.view(), &p).unwrap();
        match (fast, reference) {
            (Some(a), Some(b)) => {
                prop_assert!((a.fbeta - b.fbeta).abs() <= 1e-12, "{} vs {}", a.fbeta, b.fbeta);
                prop_assert!((a.fpw - b.fpw).abs() <= 1e-12 && (a.fnw - b.fnw).abs() <= 1e-12);
            }
            (None, None) => prop_assert!(!gt.iter().any(|&y| y)),
            other => prop_assert!(false, "{other:?}"),
        }
    }

    #[test]
    fn curves_match_counting_each_threshold((pred, gt) in pair_strategy()) {
        let counts = ThresholdCounts::new(pred.view(), gt.view());
        let curves = counts.curves(0.3);
        let size = gt.len() as u64;
        let t_count = gt.iter().filter(|&&y| y).count() as u64;
        for t in [0usize, 1, 77, 128, 254, 255] {
            let (tp, fp) = naive_positives(&pred, &gt, t);
            prop_assert_eq!(counts.positives(t), (tp, fp));
            prop_assert_eq!(curves.emeasure[t], emeasure_from_counts(tp, fp, t_count, size));
            let p = if tp + fp == 0 { 0.0 } else { tp as f64 / (tp + fp) as f64 };
            prop_assert_eq!(curves.precision[t], p);
            prop_assert_eq!(curves.recall[t], tp as f64 / t_count.max(1) as f64);
            // The binary F-measure at the level itself: the same pixels.
            let binary = pred.mapv(|v| ((v * 255.0).floor()) / 255.0);
            let f = fmeasure_at(binary.view(), gt.view(), t as f64 / 255.0 - 1e-9, 0.3);
            prop_assert!((curves.fmeasure[t] - f).abs() <= 1e-15);
        }
    }

    #[test]
    fn mae_and_smeasure_are_bounded((pred, gt) in pair_strategy()) {
        let m = mae(pred.view(), gt.view());
        let naive: f64 = pred.iter().zip(gt.iter())
            .map(|(&p, &y)| (p - f64::from(u8::from(y))).abs()).sum::<f64>() / gt.len() as f64;
        prop_assert!((m - naive).abs() <= 1e-12 && (0.0..=1.0).contains(&m));
        let s = smeasure(pred.view(), gt.view(), 0.5);
        prop_assert!((0.0..=1.0 + 1e-9).contains(&s), "{s}");
    }

    #[test]
    fn merged_accumulators_equal_one_in_any_order(pairs in proptest::collection::vec(pair_strategy(), 1..6)) {
        let opts = SodOptions::default();
        let mut scratch = SodScratch::default();
        let scores: Vec<SodScores> = pairs.iter()
            .map(|(p, g)| measure_soft(p.view(), g.view(), &opts, &mut scratch).unwrap()).collect();
        let mut all = SodAccumulator::new();
        scores.iter().for_each(|s| all.add(s, &opts).unwrap());
        let (mut a, mut b) = (SodAccumulator::new(), SodAccumulator::new());
        for (i, s) in scores.iter().enumerate().rev() {
            if i % 2 == 0 { a.add(s, &opts).unwrap() } else { b.add(s, &opts).unwrap() }
        }
        b.merge(&a);
        prop_assert!(b.is_well_formed());
        prop_assert_eq!(all.finish(&opts), b.finish(&opts));
    }
}

#[test]
fn a_perfect_map_scores_perfectly() {
    let gt = ndarray::array![
        [false, true, true],
        [false, true, false],
        [false, false, false]
    ];
    let pred = gt.mapv(|y| f64::from(u8::from(y)));
    let opts = SodOptions::default();
    let s = measure_soft(pred.view(), gt.view(), &opts, &mut SodScratch::default()).unwrap();
    assert_eq!(s.mae, 0.0);
    assert!((s.smeasure - 1.0).abs() < 1e-9, "{}", s.smeasure);
    assert!((s.wfmeasure.unwrap() - 1.0).abs() < 1e-12);
    assert!((s.fm_adaptive - 1.0).abs() < 1e-15);
    // E = N / (N − 1) for a perfect map (the MATLAB denominator).
    assert!((s.em_adaptive - 9.0 / 8.0).abs() < 1e-12);
}

#[test]
fn an_empty_quadrant_adds_nothing() {
    // The centroid in the last row: the bottom quadrants have no pixel.
    let gt = ndarray::array![[false, false], [true, true]];
    let pred = ndarray::array![[0.2, 0.1], [0.9, 0.7]];
    let s = smeasure(pred.view(), gt.view(), 0.5);
    assert!(s.is_finite() && s > 0.0, "{s}");
}

/// One file of a reused-reader sequence: its size, bit depth and levels.
fn level_file_strategy() -> impl Strategy<Value = (usize, usize, u8, Vec<u16>)> {
    (
        1usize..9,
        1usize..9,
        prop_oneof![Just(1u8), Just(4), Just(8), Just(16)],
    )
        .prop_flat_map(|(h, w, depth)| {
            let max = ((1u32 << depth) - 1) as u16;
            proptest::collection::vec(0..=max, h * w).prop_map(move |v| (h, w, depth, v))
        })
}

fn levels_of(p: read::Prediction) -> (Array2<u16>, u16) {
    match p {
        read::Prediction::Levels { values, max } => (values, max),
        read::Prediction::Map(_) => panic!("a PNG read as a float map"),
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]
    /// One reader reading PNGs of changing sizes and depths in turn, its
    /// buffers given back after each, reads what a new reader reads.
    #[test]
    fn a_reused_reader_reads_what_a_new_one_reads(
        files in proptest::collection::vec(level_file_strategy(), 1..6),
        threshold in 0u8..=255,
    ) {
        let dir = tempfile::tempdir().unwrap();
        let mut reused = SoftReader::default();
        for (i, (h, w, depth, values)) in files.into_iter().enumerate() {
            let mask = Array2::from_shape_vec((h, w), values).unwrap();
            let format = crate::io::PngMaskFormat { bit_depth: depth, palette: None, trns: None };
            let png = crate::io::encode_png_mask(mask.view(), &format).unwrap();
            let path = dir.path().join(format!("{i}.png"));
            std::fs::write(&path, png).unwrap();
            let (levels, max) = levels_of(reused.read_prediction_levels(&path).unwrap());
            let (fresh, fresh_max) =
                levels_of(SoftReader::default().read_prediction_levels(&path).unwrap());
            prop_assert_eq!(&levels, &fresh);
            prop_assert_eq!(&levels, &mask);
            prop_assert_eq!(max, fresh_max);
            let gt = reused.read_annotation(&path, threshold).unwrap();
            let fresh_gt = SoftReader::default().read_annotation(&path, threshold).unwrap();
            prop_assert_eq!(&gt, &fresh_gt);
            prop_assert_eq!(&gt, &gt_foreground(mask.view(), max, threshold));
            reused.give_back(Some(levels), Some(gt));
        }
    }
}
