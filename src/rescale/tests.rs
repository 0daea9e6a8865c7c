//! Property tests of the rescale kernels.

use ndarray::{Array2, Array3, s};
use proptest::prelude::*;

use super::*;
use crate::occupancy::{ObjectSet, object_pixels};

fn factor() -> impl Strategy<Value = Factor> {
    (1u64..9, 1u64..9).prop_map(|(p, q)| Factor::new(p, q).expect("small positive terms"))
}

fn mask(max_side: usize, classes: u16) -> impl Strategy<Value = Array2<u16>> {
    (1..max_side, 1..max_side).prop_flat_map(move |(h, w)| {
        proptest::collection::vec(0..classes, h * w)
            .prop_map(move |v| Array2::from_shape_vec((h, w), v).expect("h*w values"))
    })
}

fn image(max_side: usize) -> impl Strategy<Value = Array3<u8>> {
    (1..max_side, 1..max_side, 1usize..5).prop_flat_map(|(h, w, c)| {
        proptest::collection::vec(any::<u8>(), h * w * c)
            .prop_map(move |v| Array3::from_shape_vec((h, w, c), v).expect("h*w*c values"))
    })
}

fn conventions() -> impl Strategy<Value = NearestConvention> {
    prop_oneof![
        Just(NearestConvention::PixelCentre),
        Just(NearestConvention::OpenCv)
    ]
}

fn interps() -> impl Strategy<Value = Interpolation> {
    prop_oneof![
        Just(Interpolation::Nearest),
        Just(Interpolation::Bilinear),
        Just(Interpolation::Area)
    ]
}

/// The definition, pixel by pixel, with the nearest index in `f64` where
/// that is exact enough for these small factors.
fn naive_mask(m: &Array2<u16>, s: Factor, pad: u16) -> Array2<u16> {
    let (h, w) = m.dim();
    let (ay, ax) = (Axis::new(h, s), Axis::new(w, s));
    Array2::from_shape_fn((h, w), |(y, x)| {
        let (dy, dx) = (y as isize + ay.shift, x as isize + ax.shift);
        if dy < 0 || dx < 0 || dy >= ay.resized as isize || dx >= ax.resized as isize {
            return pad;
        }
        let src = |d: isize, n: usize| {
            let v = ((d as f64 + 0.5) * s.denom() as f64 / s.numer() as f64 + 1e-9).floor();
            (v as usize).min(n - 1)
        };
        m[(src(dy, h), src(dx, w))]
    })
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(200))]

    #[test]
    fn size_is_preserved(m in mask(24, 5), img in image(24), s in factor(), conv in conventions(), interp in interps()) {
        let out = rescale_mask(m.view(), s, &MaskOptions { pad_label: 9, nearest: conv });
        prop_assert_eq!(out.dim(), m.dim());
        let out = rescale_image(img.view(), s, &ImageOptions { interp, nearest: conv });
        prop_assert_eq!(out.dim(), img.dim());
    }

    #[test]
    fn factor_one_is_the_identity(m in mask(24, 300), img in image(24), interp in interps()) {
        let one: Factor = "3/3".parse().unwrap();
        prop_assert_eq!(rescale_mask(m.view(), one, &MaskOptions { pad_label: 7, ..Default::default() }), m.clone());
        prop_assert_eq!(rescale_image(img.view(), one, &ImageOptions { interp, ..Default::default() }), img.clone());
        // The general kernels are the identity at s = 1 too (not only the fast path).
        prop_assert_eq!(resample::nearest_2d(m.view(), one, NearestConvention::OpenCv, 7), m.clone());
        prop_assert_eq!(resample::smooth_3d(img.view(), one, resample::Smooth::Bilinear), img.clone());
        prop_assert_eq!(resample::smooth_3d(img.view(), one, resample::Smooth::Area), img);
    }

    #[test]
    fn masks_gain_no_class_id(m in mask(24, 6), s in factor(), conv in conventions()) {
        let pad = 255;
        let out = rescale_mask(m.view(), s, &MaskOptions { pad_label: pad, nearest: conv });
        for &v in &out {
            prop_assert!(v == pad || m.iter().any(|&u| u == v), "new id {}", v);
        }
    }

    #[test]
    fn matches_the_pixel_by_pixel_definition(m in mask(20, 4), s in factor()) {
        let out = rescale_mask(m.view(), s, &MaskOptions { pad_label: 9, ..Default::default() });
        prop_assert_eq!(out, naive_mask(&m, s, 9));
    }

    #[test]
    fn smooth_images_stay_within_the_source_range(img in image(20), s in factor(), interp in interps()) {
        let out = rescale_image(img.view(), s, &ImageOptions { interp, ..Default::default() });
        let lo = *img.iter().min().unwrap();
        let hi = *img.iter().max().unwrap();
        let (h, w, _) = img.dim();
        let (vy, vx) = (Axis::new(h, s).valid(), Axis::new(w, s).valid());
        for ((y, x, _), &v) in out.indexed_iter() {
            if vy.contains(&y) && vx.contains(&x) {
                prop_assert!(lo <= v && v <= hi);
            } else {
                prop_assert_eq!(v, 0);
            }
        }
    }

    #[test]
    fn half_scale_quarters_the_occupancy_of_inner_objects(
        (h, w) in (12usize..60, 16usize..60),
        rects in proptest::collection::vec((0.0f64..1.0, 0.0f64..1.0, 0.0f64..1.0, 0.0f64..1.0, 1u16..4), 1..5),
    ) {
        // Up to four disjoint rectangles, one per vertical strip, 2 px from the border.
        let mut m = Array2::<u16>::zeros((h, w));
        let strip = w / 4;
        let mut slack = 0.0;
        for (i, &(fy, fx, fh, fw, id)) in rects.iter().enumerate() {
            let rh = 1 + (fh * (h - 5) as f64) as usize;
            let rw = 1 + (fw * (strip - 2) as f64) as usize;
            let y0 = 2 + (fy * (h - 4 - rh) as f64) as usize;
            let x0 = i * strip + 1 + (fx * (strip - 1 - rw) as f64) as usize;
            m.slice_mut(s![y0..y0 + rh, x0..x0 + rw]).fill(id);
            // A run of L pixels keeps floor(L/2) or ceil(L/2) samples:
            // |kept − rh·rw/4| ≤ (rh + rw)/4 + 1/4.
            slack += (rh + rw) as f64 / 4.0 + 0.25;
        }
        let objects = ObjectSet::non_background(Some(0), None);
        let total = (h * w) as f64;
        let before = 100.0 * object_pixels(m.view(), &objects) as f64 / total;
        let half: Factor = "0.5".parse().unwrap();
        let out = rescale_mask(m.view(), half, &MaskOptions::default());
        let after = 100.0 * object_pixels(out.view(), &objects) as f64 / total;
        prop_assert!((after - before / 4.0).abs() <= 100.0 * slack / total + 1e-9,
            "before {} after {} slack {}", before, after, slack);
    }

    #[test]
    fn zoom_in_then_zoom_out_keeps_the_centre(k in 2u64..5, (a, b) in (1usize..6, 1usize..6), seed in any::<u64>(), conv in conventions()) {
        let (h, w) = (a * 2 * k as usize, b * 2 * k as usize);
        let m = Array2::from_shape_fn((h, w), |(y, x)| ((seed >> ((y * 7 + x * 3) % 60)) & 7) as u16);
        let opts = MaskOptions { pad_label: 99, nearest: conv };
        let zin = rescale_mask(m.view(), Factor::new(k, 1).unwrap(), &opts);
        let back = rescale_mask(zin.view(), Factor::new(1, k).unwrap(), &opts);
        let (ay, ax) = (Axis::new(h, Factor::new(1, k).unwrap()), Axis::new(w, Factor::new(1, k).unwrap()));
        let (vy, vx) = (ay.valid(), ax.valid());
        prop_assert_eq!(vy.len(), h / k as usize);
        prop_assert_eq!(back.slice(s![vy.clone(), vx.clone()]), m.slice(s![vy, vx]));
    }

    #[test]
    fn decimal_and_fraction_spellings_agree(p in 1u64..2000, q in 1u64..2000) {
        let f = Factor::new(p, q).unwrap();
        prop_assert_eq!(format!("{p}/{q}").parse::<Factor>().unwrap(), f);
        // p/1000 as a decimal string
        let dec = format!("{}.{:03}", p / 1000, p % 1000);
        prop_assert_eq!(dec.parse::<Factor>().unwrap(), Factor::new(p, 1000).unwrap());
    }
}

#[test]
fn float_reciprocal_pitfall_is_avoided() {
    // With 1/s = 0.666… in f64, 1.5·(1/s) is 0.999…; the exact index is 1.
    let s: Factor = "1.5".parse().unwrap();
    assert_eq!(s.nearest_source(1, 10, NearestConvention::PixelCentre), 1);
    let t: Factor = "3/2".parse().unwrap();
    assert_eq!(t.nearest_source(3, 10, NearestConvention::OpenCv), 2);
    assert_eq!(s, t);
}

#[test]
fn parse_errors_are_explained() {
    for bad in [
        "",
        "abc",
        "0",
        "0/3",
        "-1",
        "1/0",
        "1e3",
        "0.1234567",
        "2000000",
    ] {
        let e = bad.parse::<Factor>().unwrap_err();
        assert!(e.contains("factor"), "{bad}: {e}");
    }
    assert_eq!(
        " 2 / 3 ".parse::<Factor>().unwrap(),
        Factor::new(2, 3).unwrap()
    );
    assert_eq!(".5".parse::<Factor>().unwrap(), Factor::new(1, 2).unwrap());
    assert_eq!(
        "0.75/1.5".parse::<Factor>().unwrap(),
        Factor::new(1, 2).unwrap()
    );
    assert_eq!(Factor::new(1, 3_000_000), None);
    assert_eq!("1/3000".parse::<Factor>().unwrap().set_name(), None);
}
