//! Tests of the weighted F-beta: reference against fast path, crop against
//! whole image, and special cases.

use super::*;
use crate::metrics::filter::kernel_of;
use ndarray::{Array2, array, s};
use proptest::prelude::*;

fn binary(
    gt: &Array2<u16>,
    pred: &Array2<u16>,
    c: u16,
    ignore: Option<u16>,
) -> (Array2<bool>, Array2<f64>) {
    let y = gt.mapv(|g| g == c);
    let p = ndarray::Zip::from(pred).and(gt).map_collect(|&p, &g| {
        if Some(g) == ignore || p != c {
            0.0
        } else {
            1.0
        }
    });
    (y, p)
}

fn fast(
    gt: &Array2<u16>,
    pred: &Array2<u16>,
    c: u16,
    ignore: Option<u16>,
    crop: bool,
) -> Option<FbetaResult> {
    let mut s = FbetaScratch::new();
    s.set_crop(crop);
    weighted_fbeta_class(
        pred.view(),
        gt.view(),
        c,
        ignore,
        &FbetaParams::default(),
        &mut s,
    )
    .expect("valid input")
}

fn close(a: &FbetaResult, b: &FbetaResult, tol: f64) -> bool {
    [
        (a.tpw, b.tpw),
        (a.fpw, b.fpw),
        (a.fnw, b.fnw),
        (a.recall, b.recall),
        (a.precision, b.precision),
        (a.fbeta, b.fbeta),
    ]
    .iter()
    .all(|(x, y)| (x - y).abs() <= tol)
}

#[test]
fn missed_pixel_costs_the_kernel_centre() {
    // Y = [1 1 1], Ŷ = [1 1 0]: Et = E = [0 0 1]; EA(0, 2) = K(3, 3) alone.
    let gt = array![[1u16, 1, 1]];
    let pred = array![[1u16, 1, 0]];
    let k33 = kernel_of(7, 5.0)[[3, 3]];
    let (y, p) = binary(&gt, &pred, 1, None);
    let r = weighted_fbeta(y.view(), p.view(), &FbetaParams::default())
        .expect("valid input")
        .unwrap();
    assert_eq!(r.fnw, k33);
    assert_eq!(r.tpw, 3.0 - k33);
    assert_eq!(r.fpw, 0.0);
    assert_eq!(r.recall, 1.0 - k33 / 3.0);
    assert!((r.precision - 1.0).abs() < 1e-15);
    let f = fast(&gt, &pred, 1, None, true).unwrap();
    assert!(close(&r, &f, 1e-16));
}

#[test]
fn false_positive_weighted_by_distance() {
    // Annotation at (0, 0); false positives at distance 1 and 2 (column)
    // and √2 (diagonal).
    let gt = array![[1u16, 0, 0], [0, 0, 0]];
    let pred = array![[1u16, 1, 1], [0, 1, 0]];
    let a = 0.5f64.ln() / 5.0;
    let fpw = (2.0 - a.exp()) + (2.0 - (2.0 * a).exp()) + (2.0 - (a * 2f64.sqrt()).exp());
    let r = fast(&gt, &pred, 1, None, true).unwrap();
    assert!((r.fpw - fpw).abs() < 1e-15);
    assert_eq!((r.tpw, r.fnw, r.recall), (1.0, 0.0, 1.0));
    assert!((r.precision - 1.0 / (1.0 + fpw)).abs() < 1e-15);
    // Background: annotated at 5 pixels, 3 of them predicted as class 1.
    let b = fast(&gt, &pred, 0, None, true).unwrap();
    let (y, p) = binary(&gt, &pred, 0, None);
    let rb = weighted_fbeta(y.view(), p.view(), &FbetaParams::default())
        .expect("valid input")
        .unwrap();
    assert!(close(&b, &rb, 1e-15));
    assert!(b.fnw > 0.0 && b.fpw == 0.0);
}

#[test]
fn beta_forms() {
    let gt = array![[1u16, 1, 0, 0], [1, 1, 0, 0]];
    let pred = array![[1u16, 0, 1, 0], [1, 1, 0, 0]];
    let mut s = FbetaScratch::new();
    for beta in [0.5, 2.0] {
        let p = FbetaParams {
            beta,
            ..Default::default()
        };
        let l = FbetaParams {
            legacy_beta: true,
            ..p
        };
        let r = weighted_fbeta_class(pred.view(), gt.view(), 1, None, &p, &mut s)
            .expect("valid input")
            .unwrap();
        let rl = weighted_fbeta_class(pred.view(), gt.view(), 1, None, &l, &mut s)
            .expect("valid input")
            .unwrap();
        let (rw, pw) = (r.recall, r.precision);
        assert_eq!(
            r.fbeta,
            (1.0 + beta * beta) * (rw * pw) / (EPS + rw + beta * beta * pw)
        );
        assert_eq!(
            rl.fbeta,
            (1.0 + beta * beta) * (rw * pw) / (EPS + rw + beta * pw)
        );
        assert_ne!(r.fbeta, rl.fbeta);
    }
    let one = FbetaParams::default();
    let leg = FbetaParams {
        legacy_beta: true,
        ..one
    };
    let a =
        weighted_fbeta_class(pred.view(), gt.view(), 1, None, &one, &mut s).expect("valid input");
    assert_eq!(
        a,
        weighted_fbeta_class(pred.view(), gt.view(), 1, None, &leg, &mut s).expect("valid input")
    );
}

#[test]
fn ignored_pixels_are_not_judged() {
    let gt = array![[1u16, 9, 0, 0], [1, 9, 0, 0], [0, 0, 0, 1]];
    let pred = array![[1u16, 1, 1, 0], [0, 1, 0, 0], [0, 1, 0, 1]];
    for c in [0u16, 1] {
        let f = fast(&gt, &pred, c, Some(9), true).unwrap();
        let (y, p) = binary(&gt, &pred, c, Some(9));
        let r = weighted_fbeta(y.view(), p.view(), &FbetaParams::default())
            .expect("valid input")
            .unwrap();
        assert!(close(&f, &r, 1e-15), "class {c}");
    }
    assert_eq!(fast(&gt, &pred, 9, Some(9), true), None);
    let all = weighted_fbeta_all(
        pred.view(),
        gt.view(),
        10,
        Some(9),
        &FbetaParams::default(),
        &mut FbetaScratch::new(),
    )
    .expect("valid input");
    assert_eq!(all[9], None);
    assert_eq!(all[1], fast(&gt, &pred, 1, Some(9), true));
}

#[test]
fn degenerate_images() {
    let p = FbetaParams::default();
    let mut s = FbetaScratch::new();
    let empty = Array2::<u16>::zeros((0, 0));
    assert_eq!(
        weighted_fbeta_all(empty.view(), empty.view(), 3, None, &p, &mut s).expect("valid input"),
        vec![None; 3]
    );
    // The class covers the whole image and is predicted everywhere.
    let full = Array2::<u16>::from_elem((4, 5), 2);
    let r = weighted_fbeta_class(full.view(), full.view(), 2, None, &p, &mut s)
        .expect("valid input")
        .unwrap();
    assert_eq!((r.tpw, r.fpw, r.fnw, r.recall), (20.0, 0.0, 0.0, 1.0));
    assert_eq!(Some(r), fast(&full, &full, 2, None, false));
    // Nothing of the class predicted. Away from the border EA = 1 and
    // TPw = 0; here zero padding keeps EA < 1 at the border, so TPw > 0.
    let zero = Array2::<u16>::zeros((4, 5));
    let r = weighted_fbeta_class(zero.view(), full.view(), 2, None, &p, &mut s)
        .expect("valid input")
        .unwrap();
    assert!(r.recall < 1.0 && r.tpw > 0.0 && r.fpw == 0.0);
    let big = Array2::<u16>::from_shape_fn((30, 30), |(r, c)| {
        u16::from((8..22).contains(&r) && (8..22).contains(&c))
    });
    let none = Array2::<u16>::zeros((30, 30));
    let r = weighted_fbeta_class(none.view(), big.view(), 1, None, &p, &mut s)
        .expect("valid input")
        .unwrap();
    assert!(r.tpw.abs() < 1e-12 && r.fbeta.abs() < 1e-12);
}

/// A random label-mask pair: objects (rectangles and ellipses, some
/// crossing the border) of classes 1..S on background 0, noise, or one
/// class everywhere; the prediction shifted, with flips, a relabelled
/// object and spurious blobs; sometimes an ignore region.
fn pair(seed: u64, h: usize, w: usize, kind: u8) -> (Array2<u16>, Array2<u16>, Option<u16>) {
    let mut st = seed | 1;
    let mut rnd = move |n: usize| {
        st ^= st << 13;
        st ^= st >> 7;
        st ^= st << 17;
        (st % n.max(1) as u64) as usize
    };
    let classes = 2 + rnd(4) as u16;
    let mut gt = Array2::<u16>::zeros((h, w));
    let blob = |m: &mut Array2<u16>, rnd: &mut dyn FnMut(usize) -> usize, label: u16| {
        let (cr, cc) = (rnd(h + 4) as i64 - 2, rnd(w + 4) as i64 - 2);
        let (hr, hc) = (1 + rnd(h / 2 + 1) as i64, 1 + rnd(w / 2 + 1) as i64);
        let ellipse = rnd(2) == 0;
        for ((r, c), v) in m.indexed_iter_mut() {
            let (dr, dc) = (r as i64 - cr, c as i64 - cc);
            let inside = if ellipse {
                dr * dr * hc * hc + dc * dc * hr * hr <= hr * hr * hc * hc
            } else {
                dr.abs() <= hr && dc.abs() <= hc
            };
            if inside {
                *v = label;
            }
        }
    };
    match kind {
        0 => gt.map_inplace(|v| {
            *v = if rnd(3) == 0 {
                rnd(classes as usize) as u16
            } else {
                0
            }
        }),
        1 => gt.fill(rnd(classes as usize) as u16),
        _ => {
            for _ in 0..1 + rnd(3) {
                let l = 1 + rnd(classes as usize - 1) as u16;
                blob(&mut gt, &mut rnd, l);
            }
        }
    }
    let (dr, dc) = (rnd(5) as i64 - 2, rnd(5) as i64 - 2);
    let mut pred = Array2::from_shape_fn((h, w), |(r, c)| {
        let (sr, sc) = (r as i64 - dr, c as i64 - dc);
        if sr >= 0 && sc >= 0 && (sr as usize) < h && (sc as usize) < w {
            gt[[sr as usize, sc as usize]]
        } else {
            0
        }
    });
    let flips = rnd(4);
    pred.map_inplace(|v| {
        if rnd(20) < flips {
            *v = rnd(classes as usize) as u16;
        }
    });
    if rnd(2) == 0 {
        let l = rnd(classes as usize) as u16;
        blob(&mut pred, &mut rnd, l);
    }
    let ignore = (rnd(4) == 0).then_some(255u16);
    if ignore.is_some() {
        let (r0, c0) = (rnd(h), rnd(w));
        for r in r0..(r0 + 1 + rnd(4)).min(h) {
            for c in c0..(c0 + 1 + rnd(6)).min(w) {
                gt[[r, c]] = 255;
            }
        }
    }
    (gt, pred, ignore)
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(300))]
    #[test]
    fn crop_is_bit_exact_and_matches_reference(
        seed in any::<u64>(), h in 1usize..40, w in 1usize..40, kind in 0u8..5,
    ) {
        let (gt, pred, ignore) = pair(seed, h, w, kind);
        let p = FbetaParams::default();
        let mut s = FbetaScratch::new();
        let all = weighted_fbeta_all(pred.view(), gt.view(), 6, ignore, &p, &mut s).expect("valid input");
        for c in 0..6u16 {
            let cropped = fast(&gt, &pred, c, ignore, true);
            let full = fast(&gt, &pred, c, ignore, false);
            prop_assert_eq!(cropped, full, "class {}", c);
            prop_assert_eq!(all[usize::from(c)], cropped);
            let (y, pm) = binary(&gt, &pred, c, ignore);
            let reference = weighted_fbeta(y.view(), pm.view(), &p).expect("valid input");
            prop_assert_eq!(reference.is_some(), cropped.is_some());
            if let (Some(a), Some(b)) = (reference, cropped) {
                prop_assert!(close(&a, &b, 1e-12), "class {}: {:?} vs {:?}", c, a, b);
                prop_assert!((0.0..=1.0).contains(&b.fbeta));
                prop_assert!(b.recall <= 1.0 && b.precision <= 1.0);
            }
            // Perfect prediction: F = 1 up to eps.
            if let Some(r) = fast(&gt, &gt, c, ignore, true) {
                prop_assert_eq!((r.fpw, r.fnw, r.recall), (0.0, 0.0, 1.0));
                prop_assert!(r.fbeta > 1.0 - 1e-12);
            }
        }
    }
}

#[test]
fn background_uses_the_complement_window() {
    let p = FbetaParams::default();
    // A small object near the middle, another touching the top-left corner.
    let mut gt = Array2::<u16>::zeros((60, 80));
    gt.slice_mut(s![20..30, 30..45]).fill(1);
    gt.slice_mut(s![0..4, 0..5]).fill(2);
    let mut pred = gt.clone();
    pred.slice_mut(s![22..31, 28..44]).fill(1);
    pred[[5, 1]] = 2;
    let mut sc = FbetaScratch::new();
    sc.extents.scan(pred.view(), gt.view(), 3);
    let win = sc.window(0, &p);
    let object = Rect {
        r0: 0,
        r1: 34,
        c0: 0,
        c1: 48,
    };
    assert_eq!(win, object, "complement of both objects, widened by 3");
    assert_eq!(sc.extents.object_box(0).area(), 60 * 80);
    assert_eq!(
        sc.window(1, &p),
        Rect {
            r0: 17,
            r1: 34,
            c0: 25,
            c1: 48
        }
    );
    for c in 0..3 {
        assert_eq!(
            fast(&gt, &pred, c, None, true),
            fast(&gt, &pred, c, None, false)
        );
    }
    // Prediction equal to the annotation: the complement window is empty.
    let r = fast(&gt, &gt, 0, None, true).unwrap();
    assert_eq!(Some(r), fast(&gt, &gt, 0, None, false));
    assert_eq!((r.fpw, r.fnw), (0.0, 0.0));
}

#[test]
fn non_contiguous_views_agree() {
    let (gt, pred, _) = pair(42, 23, 31, 2);
    let p = FbetaParams::default();
    let mut s = FbetaScratch::new();
    let a = weighted_fbeta_all(pred.t(), gt.t(), 6, None, &p, &mut s).expect("valid input");
    let (gt_t, pred_t) = (gt.t().to_owned(), pred.t().to_owned());
    let b =
        weighted_fbeta_all(pred_t.view(), gt_t.view(), 6, None, &p, &mut s).expect("valid input");
    assert_eq!(a, b);
}
