//! Property tests of the fast paths: the counted measures against the
//! per-pixel ones, integer levels against the float map they stand for,
//! and the weighted F-measure's filter window against the whole image.

use ndarray::Array2;
use proptest::prelude::*;

use super::kernels::Sum;
use super::levels::MAX_LEVELS;
use super::*;
use crate::metrics::{DistanceTransform, FbetaResult, GaussianFilter};

/// Maps of `h × w` levels `0..=max` (few distinct ones when `max` is
/// large) and an annotation: a rectangle with scattered pixels, so that
/// the filter window is often a true crop of the image.
fn level_strategy() -> impl Strategy<Value = (Array2<u16>, u16, Array2<bool>)> {
    let max = prop_oneof![Just(1u16), Just(3), Just(15), Just(255), Just(65535)];
    (1usize..28, 1usize..28, max).prop_flat_map(|(h, w, max)| {
        (
            proptest::collection::vec(0..=max, h * w),
            proptest::collection::vec(0u8..40, h * w),
            (0..h, 0..h, 0..w, 0..w),
        )
            .prop_map(move |(p, noise, (r0, r1, c0, c1))| {
                let gt = Array2::from_shape_fn((h, w), |(r, c)| {
                    let inside = (r0.min(r1)..=r0.max(r1)).contains(&r)
                        && (c0.min(c1)..=c0.max(c1)).contains(&c);
                    (inside && noise[r * w + c] > 3) || noise[r * w + c] == 0
                });
                (Array2::from_shape_vec((h, w), p).unwrap(), max, gt)
            })
    })
}

/// The float map a prediction of levels stands for (as the reader divides
/// it), normalised as `opts` says.
fn as_map(levels: &Array2<u16>, max: u16, normalize: bool) -> Array2<f64> {
    let map = levels.mapv(|v| f64::from(v) / f64::from(max));
    if normalize {
        normalize_prediction(map.view())
    } else {
        map
    }
}

/// The weighted F-measure literally on the whole image: `Et` and the
/// filter everywhere, `B` by `exp` at every pixel where `E ≠ 0`, the sums
/// in row-major order.
fn whole_image_wfm(pred: &Array2<f64>, gt: &Array2<bool>) -> Option<f64> {
    let (rows, cols) = gt.dim();
    let mut dt = DistanceTransform::new();
    if !dt.compute(gt.view()).unwrap() {
        return None;
    }
    let e: Vec<f64> = pred
        .iter()
        .zip(gt.iter())
        .map(|(&p, &y)| (p - f64::from(u8::from(y))).abs())
        .collect();
    let et: Vec<f64> = (0..rows * cols)
        .map(|i| {
            let (r, c) = dt.nearest(i / cols, i % cols);
            e[r * cols + c]
        })
        .collect();
    let mut ea = Vec::new();
    let mut filter = GaussianFilter::new(7, 5.0).unwrap();
    filter.apply(&et, rows, cols, &mut ea).unwrap();
    let alpha = 0.5f64.ln() / 5.0;
    let (mut fnw, mut fpw) = (Sum::default(), Sum::default());
    for (i, &y) in gt.iter().enumerate() {
        if y {
            fnw.add(e[i].min(ea[i]));
        } else if e[i] != 0.0 {
            let d = dt.distance(i / cols, i % cols);
            fpw.add(e[i] * (2.0 - (alpha * d).exp()));
        }
    }
    let sum_y = gt.iter().filter(|&&y| y).count() as f64;
    let params = crate::metrics::FbetaParams::default();
    Some(FbetaResult::from_weighted_errors(sum_y, fnw.value(), fpw.value(), &params).fbeta)
}

/// Same counts and weighted F-measure; the sums to about one rounding.
fn assert_close(fast: &SodScores, pixels: &SodScores) -> Result<(), TestCaseError> {
    prop_assert_eq!(&fast.counts, &pixels.counts);
    prop_assert_eq!(
        fast.wfmeasure.map(f64::to_bits),
        pixels.wfmeasure.map(f64::to_bits)
    );
    prop_assert!(
        (fast.mae - pixels.mae).abs() <= 1e-15,
        "{} {}",
        fast.mae,
        pixels.mae
    );
    let ds = (fast.smeasure - pixels.smeasure).abs();
    prop_assert!(ds <= 1e-14, "{} {}", fast.smeasure, pixels.smeasure);
    prop_assert_eq!(fast.fm_adaptive, pixels.fm_adaptive);
    prop_assert_eq!(fast.em_adaptive, pixels.em_adaptive);
    Ok(())
}

proptest! {
    #[test]
    fn counted_measures_equal_the_pixel_ones((levels, max, gt) in level_strategy(), normalize in any::<bool>()) {
        let opts = SodOptions { normalize, ..SodOptions::default() };
        let map = as_map(&levels, max, normalize);
        let mut scratch = SodScratch::default();
        let fast = measure_soft(map.view(), gt.view(), &opts, &mut scratch).unwrap();
        let pixels = measure_pixels(map.view(), gt.view(), &opts, &mut scratch).unwrap();
        assert_close(&fast, &pixels)?;
    }

    #[test]
    fn integer_levels_equal_their_float_map((levels, max, gt) in level_strategy(), normalize in any::<bool>()) {
        let opts = SodOptions { normalize, ..SodOptions::default() };
        let map = as_map(&levels, max, normalize);
        let mut scratch = SodScratch::default();
        let from_levels = measure_levels(levels.view(), max, gt.view(), &opts, &mut scratch).unwrap();
        let from_map = measure_soft(map.view(), gt.view(), &opts, &mut scratch).unwrap();
        prop_assert_eq!(from_levels, from_map);
    }

    #[test]
    fn windowed_wfm_is_the_whole_image_one_bit_for_bit((levels, max, gt) in level_strategy()) {
        let map = as_map(&levels, max, true);
        let params = crate::metrics::FbetaParams::default();
        let fast = weighted_fmeasure(map.view(), gt.view(), &params, &mut WfmScratch::default()).unwrap();
        let whole = whole_image_wfm(&map, &gt);
        prop_assert_eq!(fast.map(|r| r.fbeta.to_bits()), whole.map(f64::to_bits));
    }
}

/// A map of more distinct values than the counted path takes.
fn many_valued(h: usize, w: usize) -> (Array2<u16>, Array2<bool>) {
    let levels = Array2::from_shape_fn((h, w), |(r, c)| ((r * w + c) * 7 % 65536) as u16);
    let gt = Array2::from_shape_fn((h, w), |(r, c)| r > h / 3 && c < w / 2);
    (levels, gt)
}

#[test]
fn maps_of_many_values_take_the_pixel_path_and_agree() {
    let (levels, gt) = many_valued(80, 80);
    let distinct: std::collections::BTreeSet<u16> = levels.iter().copied().collect();
    assert!(distinct.len() > MAX_LEVELS);
    let opts = SodOptions::default();
    let map = as_map(&levels, u16::MAX, true);
    let mut scratch = SodScratch::default();
    let soft = measure_soft(map.view(), gt.view(), &opts, &mut scratch).unwrap();
    let pixels = measure_pixels(map.view(), gt.view(), &opts, &mut scratch).unwrap();
    // Too many values: the per-pixel path itself, bit for bit.
    assert_eq!(soft, pixels);
    let from_levels =
        measure_levels(levels.view(), u16::MAX, gt.view(), &opts, &mut scratch).unwrap();
    assert_eq!(from_levels, pixels);
}

#[test]
fn exactly_max_levels_values_take_the_counted_path() {
    let (h, w) = (64, 64);
    let levels = Array2::from_shape_fn((h, w), |(r, c)| (r * w + c) as u16);
    let gt = Array2::from_shape_fn((h, w), |(r, c)| r < 20 && c > 10);
    let opts = SodOptions::default();
    let map = as_map(&levels, 4095, true);
    let mut scratch = SodScratch::default();
    let fast = measure_soft(map.view(), gt.view(), &opts, &mut scratch).unwrap();
    let pixels = measure_pixels(map.view(), gt.view(), &opts, &mut scratch).unwrap();
    assert_close(&fast, &pixels).unwrap();
    let from_levels = measure_levels(levels.view(), 4095, gt.view(), &opts, &mut scratch).unwrap();
    assert_eq!(from_levels, fast);
}

#[test]
fn a_level_above_the_maximum_is_an_error() {
    let opts = SodOptions::default();
    let gt = ndarray::array![[true, false]];
    let mut scratch = SodScratch::default();
    let err = measure_levels(
        ndarray::array![[3u16, 300]].view(),
        255,
        gt.view(),
        &opts,
        &mut scratch,
    );
    assert!(err.unwrap_err().to_string().contains("level 300"));
    let zero = measure_levels(
        ndarray::array![[0u16, 0]].view(),
        0,
        gt.view(),
        &opts,
        &mut scratch,
    );
    assert!(zero.is_err());
    let shape = measure_levels(
        ndarray::array![[0u16]].view(),
        255,
        gt.view(),
        &opts,
        &mut scratch,
    );
    assert!(matches!(
        shape,
        Err(crate::metrics::MeasureError::SizeMismatch { .. })
    ));
}

#[test]
fn distances_beyond_the_importance_table_are_computed() {
    // The annotation at the left end, errors 1,100 pixels to its right.
    let w = 1100;
    let gt = Array2::from_shape_fn((2, w), |(_, c)| c == 0);
    let pred = Array2::from_shape_fn((2, w), |(_, c)| if c > 1000 { 0.5 } else { 0.0 });
    let params = crate::metrics::FbetaParams::default();
    let fast = weighted_fmeasure(pred.view(), gt.view(), &params, &mut WfmScratch::default())
        .unwrap()
        .unwrap();
    assert_eq!(
        Some(fast.fbeta.to_bits()),
        whole_image_wfm(&pred, &gt).map(f64::to_bits)
    );
    let reference = crate::metrics::weighted_fbeta(gt.view(), pred.view(), &params)
        .unwrap()
        .unwrap();
    assert!((fast.fbeta - reference.fbeta).abs() < 1e-12);
}

#[test]
fn float_maps_with_negative_zero_or_reused_scratch_agree() {
    // -0.0 and 0.0 are distinct keys of the value table but equal values.
    let gt = ndarray::array![[true, false, false], [false, true, false]];
    let pred = ndarray::array![[-0.0, 0.0, 0.5], [1.0, 0.25, 0.0]];
    let opts = SodOptions {
        normalize: false,
        ..SodOptions::default()
    };
    let mut scratch = SodScratch::default();
    let fast = measure_soft(pred.view(), gt.view(), &opts, &mut scratch).unwrap();
    let pixels = measure_pixels(pred.view(), gt.view(), &opts, &mut scratch).unwrap();
    assert_close(&fast, &pixels).unwrap();
    // A second, smaller image through the same scratch.
    let small = ndarray::array![[0.3]];
    let one = ndarray::array![[true]];
    let again = measure_soft(small.view(), one.view(), &opts, &mut scratch).unwrap();
    let fresh = measure_soft(small.view(), one.view(), &opts, &mut SodScratch::default()).unwrap();
    assert_eq!(again, fresh);
}

#[test]
fn maps_without_pixels_agree_on_both_paths() {
    let opts = SodOptions::default();
    let mut scratch = SodScratch::default();
    for (h, w) in [(0, 3), (3, 0), (0, 0)] {
        let pred = Array2::<f64>::zeros((h, w));
        let gt = Array2::from_elem((h, w), false);
        let fast = measure_soft(pred.view(), gt.view(), &opts, &mut scratch).unwrap();
        let pixels = measure_pixels(pred.view(), gt.view(), &opts, &mut scratch).unwrap();
        assert_eq!(fast, pixels, "{h}x{w}");
        assert_eq!(fast.wfmeasure, None);
        let levels = Array2::<u16>::zeros((h, w));
        let from_levels = measure_levels(levels.view(), 255, gt.view(), &opts, &mut scratch);
        assert_eq!(from_levels.unwrap(), pixels, "{h}x{w}");
    }
}
