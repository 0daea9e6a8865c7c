//! The evaluator's one pass and the F-beta it shares between the classes
//! against the per-class path, bit for bit: 300 random pairs × 8 classes,
//! with background, ignore pixels and 8- and 16-bit labels.

use ndarray::Array2;

use super::*;
use crate::classes::ClassSet;
use crate::evaluate::measure_labels;
use crate::metrics::class_counts;
use crate::summary::MetricSet;

/// A seeded pair of `h × w` masks with `classes` classes: blobs on
/// background 0, the prediction shifted, relabelled in places and noisy;
/// every other pair holds ignore pixels (id 255) in the annotation and the
/// prediction.
fn random_pair(seed: u64, classes: u16) -> (Array2<u16>, Array2<u16>, Option<u16>) {
    let mut st = seed.wrapping_mul(0x9E37_79B9_7F4A_7C15) | 1;
    let mut rnd = move |n: u64| {
        st ^= st << 13;
        st ^= st >> 7;
        st ^= st << 17;
        st % n.max(1)
    };
    let (h, w) = (8 + rnd(56) as usize, 8 + rnd(72) as usize);
    let mut gt = Array2::<u16>::zeros((h, w));
    for _ in 0..1 + rnd(4) {
        let label = 1 + rnd(u64::from(classes) - 1) as u16;
        let (r0, c0) = (rnd(h as u64) as usize, rnd(w as u64) as usize);
        let (r1, c1) = (
            (r0 + 1 + rnd(h as u64 / 2) as usize).min(h),
            (c0 + 1 + rnd(w as u64 / 2) as usize).min(w),
        );
        gt.slice_mut(ndarray::s![r0..r1, c0..c1]).fill(label);
    }
    let (dr, dc) = (rnd(5) as usize, rnd(5) as usize);
    let mut pred = Array2::from_shape_fn((h, w), |(r, c)| {
        let (sr, sc) = ((r + dr).saturating_sub(2), (c + dc).saturating_sub(2));
        gt[[sr.min(h - 1), sc.min(w - 1)]]
    });
    let noise = rnd(8);
    pred.map_inplace(|v| {
        if rnd(100) < noise {
            *v = rnd(u64::from(classes)) as u16;
        }
    });
    let ignore = (seed % 2 == 0).then_some(255u16);
    if ignore.is_some() {
        for _ in 0..1 + rnd(3) {
            let (r, c) = (rnd(h as u64) as usize, rnd(w as u64) as usize);
            let target = if rnd(2) == 0 { &mut gt } else { &mut pred };
            let (r1, c1) = (
                (r + 1 + rnd(5) as usize).min(h),
                (c + 1 + rnd(9) as usize).min(w),
            );
            target.slice_mut(ndarray::s![r..r1, c..c1]).fill(255);
        }
    }
    (gt, pred, ignore)
}

#[test]
fn shared_pass_equals_the_per_class_path_bit_for_bit() {
    let classes = 8u16;
    let params = FbetaParams::default();
    let (mut shared, mut per_class) = (FbetaScratch::new(), FbetaScratch::new());
    let (mut judged, mut with_ignore, mut sparse_or_dense) = (0, 0, 0);
    for seed in 0..300u64 {
        let (gt, pred, ignore) = random_pair(seed, classes);
        with_ignore += usize::from(gt.iter().any(|&v| v == 255));
        let set = ClassSet::numbered(usize::from(classes))
            .and_then(|s| s.with_ignore(ignore))
            .expect("255 is outside the classes");
        let all = weighted_fbeta_all(pred.view(), gt.view(), 8, ignore, &params, &mut shared)
            .expect("valid input");
        let (g8, p8) = (gt.mapv(|v| v as u8), pred.mapv(|v| v as u8));
        let narrow = measure_labels(
            p8.view(),
            g8.view(),
            &set,
            MetricSet::default(),
            &params,
            &mut shared,
            false,
        )
        .expect("valid labels");
        let wide = measure_labels(
            pred.view(),
            gt.view(),
            &set,
            MetricSet::default(),
            &params,
            &mut shared,
            false,
        )
        .expect("valid labels");
        assert_eq!(narrow, wide, "pair {seed}: 8-bit and 16-bit labels");
        let counts = class_counts(pred.view(), gt.view(), 8, ignore).expect("valid labels");
        assert_eq!(wide.counts.as_deref(), Some(&counts[..]), "pair {seed}");
        let fwb = wide.fwb.expect("F-beta asked for");
        for c in 0..classes {
            let one =
                weighted_fbeta_class(pred.view(), gt.view(), c, ignore, &params, &mut per_class)
                    .expect("valid input");
            let i = usize::from(c);
            // Bit for bit: the same f64 values, not merely close ones.
            assert_eq!(all[i].map(bits), one.map(bits), "pair {seed} class {c}");
            assert_eq!(fwb[i].map(bits), one.map(bits), "pair {seed} class {c}");
            if let Some(r) = one {
                judged += 1;
                sparse_or_dense += usize::from(r.fnw > 0.0 || r.fpw > 0.0);
            }
        }
    }
    // The pairs exercise what they claim to: many class-images with errors,
    // background among them, and ignore pixels.
    assert!(
        judged > 900 && sparse_or_dense > 800,
        "{judged} {sparse_or_dense}"
    );
    assert!(with_ignore > 100, "{with_ignore}");
}

/// Every field of a result as bits.
fn bits(r: FbetaResult) -> [u64; 6] {
    [r.tpw, r.fpw, r.fnw, r.recall, r.precision, r.fbeta].map(f64::to_bits)
}

#[test]
fn the_pass_reports_invalid_ids_like_the_confusion_counts() {
    let gt = ndarray::array![[0u8, 9, 1], [200, 1, 1]];
    let pred = ndarray::array![[0u8, 1, 1], [1, 1, 7]];
    let set = ClassSet::numbered(3).expect("3 classes");
    let params = FbetaParams::default();
    let mut s = FbetaScratch::new();
    let e = measure_labels(
        pred.view(),
        gt.view(),
        &set,
        MetricSet::default(),
        &params,
        &mut s,
        false,
    )
    .unwrap_err();
    assert!(!e.in_prediction);
    assert_eq!(e.offending, vec![(9, 1), (200, 1)]);
    let e = measure_labels(
        gt.view(),
        gt.mapv(|v| v.min(2)).view(),
        &set,
        MetricSet::default(),
        &params,
        &mut s,
        false,
    )
    .unwrap_err();
    assert!(e.in_prediction);
    // The scratch is fine afterwards.
    let ok = measure_labels(
        pred.mapv(|v| v % 3).view(),
        gt.mapv(|v| v % 3).view(),
        &set,
        MetricSet::default(),
        &params,
        &mut s,
        false,
    );
    assert!(ok.is_ok());
}

#[test]
fn an_ignore_id_inside_the_class_range_is_never_judged() {
    // weighted_fbeta_all takes any ignore id; one that is also a class id
    // must be left out of the shared list exactly as the per-class path
    // leaves its pixels out.
    let params = FbetaParams::default();
    let (mut shared, mut per_class) = (FbetaScratch::new(), FbetaScratch::new());
    for seed in 0..60u64 {
        let (gt, pred, _) = random_pair(seed, 8);
        let ignore = Some(3);
        let all = weighted_fbeta_all(pred.view(), gt.view(), 8, ignore, &params, &mut shared)
            .expect("valid input");
        for c in 0..8u16 {
            let one =
                weighted_fbeta_class(pred.view(), gt.view(), c, ignore, &params, &mut per_class)
                    .expect("valid input");
            assert_eq!(
                all[usize::from(c)].map(bits),
                one.map(bits),
                "pair {seed} class {c}"
            );
        }
    }
}

/// A seeded pair for the sparse paths: `h × w` up to 150 × 170, objects,
/// a shifted and noisy prediction, and spurious blobs of the prediction
/// far from any object (false positives whose nearest annotation pixel
/// is tens of pixels away).
fn pair_with_far_blobs(seed: u64) -> (Array2<u16>, Array2<u16>, Option<u16>) {
    let (mut gt, mut pred, ignore) = random_pair(seed, 8);
    let mut st = seed.wrapping_mul(0x2545_F491_4F6C_DD1D) | 1;
    let mut rnd = move |n: u64| {
        st ^= st << 13;
        st ^= st >> 7;
        st ^= st << 17;
        st % n.max(1)
    };
    let (h, w) = (
        gt.nrows() * (1 + rnd(3) as usize),
        gt.ncols() * (1 + rnd(3) as usize),
    );
    let (gh, gw) = gt.dim();
    // Upscaled by nearest neighbour (thick missed regions), then blobs.
    let up = |a: &Array2<u16>| Array2::from_shape_fn((h, w), |(r, c)| a[[r * gh / h, c * gw / w]]);
    (gt, pred) = (up(&gt), up(&pred));
    for _ in 0..rnd(4) {
        let label = rnd(8) as u16;
        let (r0, c0) = (rnd(h as u64) as usize, rnd(w as u64) as usize);
        let (r1, c1) = (
            (r0 + 1 + rnd(20) as usize).min(h),
            (c0 + 1 + rnd(30) as usize).min(w),
        );
        pred.slice_mut(ndarray::s![r0..r1, c0..c1]).fill(label);
    }
    (gt, pred, ignore)
}

#[test]
fn the_listed_sparse_path_equals_the_per_pixel_one_bit_for_bit() {
    // Both scratches forced to the sparse evaluation: the evaluator's
    // listed path (sliding tap masks, run searches, the transform once the
    // searches exceed their budget) against the per-pixel direct sums and
    // square searches, for kernels with fewer taps than a mask holds and
    // more (9 × 9 sums tap by tap).
    let (mut shared, mut per_class) = (FbetaScratch::new(), FbetaScratch::new());
    shared.set_path(FbetaPath::Sparse);
    per_class.set_path(FbetaPath::Sparse);
    let mut judged = 0;
    for seed in 0..160u64 {
        let (gt, pred, ignore) = pair_with_far_blobs(seed);
        let kernel_size = [7, 7, 7, 3, 1, 9][(seed % 6) as usize];
        let params = FbetaParams {
            kernel_size,
            sigma: [5.0, 1.5][(seed % 2) as usize],
            ..FbetaParams::default()
        };
        let all = weighted_fbeta_all(pred.view(), gt.view(), 8, ignore, &params, &mut shared)
            .expect("valid input");
        for c in 0..8u16 {
            let one =
                weighted_fbeta_class(pred.view(), gt.view(), c, ignore, &params, &mut per_class)
                    .expect("valid input");
            assert_eq!(
                all[usize::from(c)].map(bits),
                one.map(bits),
                "pair {seed} class {c} kernel {kernel_size}"
            );
            judged += usize::from(one.is_some_and(|r| r.fpw > 0.0 && r.fnw > 0.0));
        }
    }
    assert!(judged > 300, "{judged}");
}

#[test]
fn far_false_positives_take_the_envelope_or_the_transform_with_the_same_bits() {
    // A 12 × 12 annotation in one corner and, in the other, a 40 × 60 false
    // positive (long runs: the envelope of each run) or the same area in a
    // checkerboard (runs of one pixel, each searched: the searches exceed
    // their budget and the transform answers the rest).
    let mut gt = Array2::<u16>::zeros((200, 220));
    gt.slice_mut(ndarray::s![2..14, 3..15]).fill(1);
    let params = FbetaParams::default();
    for checkerboard in [false, true] {
        let mut pred = gt.clone();
        pred.slice_mut(ndarray::s![5..9, 3..15]).fill(0);
        for r in 150..190 {
            for c in 150..210 {
                if !checkerboard || (r + c) % 2 == 0 {
                    pred[[r, c]] = 1;
                }
            }
        }
        let (mut shared, mut per_class) = (FbetaScratch::new(), FbetaScratch::new());
        shared.set_path(FbetaPath::Sparse);
        per_class.set_path(FbetaPath::Sparse);
        let all = weighted_fbeta_all(pred.view(), gt.view(), 2, None, &params, &mut shared)
            .expect("valid input");
        assert_eq!(shared.full_edt, checkerboard, "checkerboard {checkerboard}");
        assert!(shared.columns_ready);
        let one = weighted_fbeta_class(pred.view(), gt.view(), 1, None, &params, &mut per_class)
            .expect("valid input");
        assert_eq!(all[1].map(bits), one.map(bits));
        assert!(one.is_some_and(|r| r.fpw > 1000.0 && r.fnw > 10.0));
    }
}
