//! The kernels and accumulators of the public API refuse values they cannot
//! hold with an error, and count nothing of what they refuse: each call
//! here panicked before (or, for a sum, wrapped).

use affmetrics::{
    Accumulator, ClassCounts, Confusion, MetricSet, distance_transform, metrics::DistanceTransform,
    metrics::ExactSum, metrics::FbetaMeans, metrics::GaussianFilter, metrics::ImageMeans,
    metrics::MeasureError, metrics::confusion_matrix, metrics::convolve_same,
    metrics::convolve_same_separable, metrics::gaussian_factor, metrics::gaussian_kernel,
    per_image::ImageScores, per_image::Layout, per_image::PerImageTable,
};
use ndarray::{Array2, array};

fn invalid(e: MeasureError, what: &str) -> bool {
    matches!(&e, MeasureError::Invalid(m) if m.contains(what))
}

#[test]
fn gaussian_kernels_outside_their_domain_are_an_error() {
    for (size, sigma, what) in [
        (0, 1.0, "kernel size 0"),
        (1_000_001, 1.0, "kernel size 1000001"),
        (7, 0.0, "sigma"),
        (7, -1.0, "sigma"),
        (7, f64::NAN, "sigma"),
        (7, f64::INFINITY, "sigma"),
    ] {
        assert!(gaussian_kernel(size, sigma).is_err_and(|e| invalid(e, what)));
        assert!(gaussian_factor(size, sigma).is_err_and(|e| invalid(e, what)));
        assert!(GaussianFilter::new(size, sigma).is_err_and(|e| invalid(e, what)));
    }
    // fspecial takes even sides; a filter needs a centre.
    assert!(gaussian_kernel(6, 1.0).is_ok());
    assert!(GaussianFilter::new(6, 1.0).is_err_and(|e| invalid(e, "kernel size 6")));
}

#[test]
fn convolutions_refuse_kernels_without_a_centre_and_inputs_of_the_wrong_length() {
    let x = Array2::<f64>::ones((3, 4));
    let e = convolve_same(x.view(), Array2::ones((2, 3)).view()).unwrap_err();
    assert!(invalid(e, "2x3 kernel"));
    let e = convolve_same(x.view(), Array2::ones((2, 2)).view()).unwrap_err();
    assert!(invalid(e, "side 2"));
    let e = convolve_same_separable(x.view(), &[0.5, 0.5], &[1.0]).unwrap_err();
    assert!(invalid(e, "side 2"));
    let mut f = GaussianFilter::new(3, 1.0).unwrap();
    let mut out = vec![7.0];
    let e = f.apply(&[0.0; 5], 2, 3, &mut out).unwrap_err();
    assert!(invalid(e, "5 values is not 2 rows × 3 columns"));
    assert_eq!(out, vec![7.0]);
    let e = f.apply(&[], usize::MAX, 2, &mut out).unwrap_err();
    assert!(invalid(e, "is not"));
    assert!(f.apply(&[0.0; 6], 2, 3, &mut out).is_ok());
}

#[test]
fn the_distance_transform_refuses_slices_of_the_wrong_length_and_sides_past_2_31() {
    let mut dt = DistanceTransform::new();
    let e = dt.compute_slice(&[true; 5], 2, 3).unwrap_err();
    assert!(invalid(e, "5 values is not 2 rows × 3 columns"));
    // A map with no pixels has no nearest pixel, whatever its sides.
    let empty = Array2::<bool>::from_elem((1 << 31, 0), false);
    assert_eq!(dt.compute(empty.view()), Ok(false));
    assert_eq!(distance_transform(empty.view()), Ok(None));
    assert_eq!(dt.compute(array![[false, true]].view()), Ok(true));
}

#[test]
fn an_exact_sum_refuses_what_it_cannot_hold_and_keeps_its_value() {
    let mut s = ExactSum::default();
    s.add(0.5).unwrap();
    for v in [f64::NAN, f64::INFINITY, -1.0, -f64::MIN_POSITIVE] {
        assert!(
            s.add(v)
                .is_err_and(|e| invalid(e, "finite values of at least 0"))
        );
    }
    s.add(-0.0).unwrap();
    assert_eq!(s.value(), 0.5);
}

#[test]
fn mean_accumulators_refuse_a_wrong_length_or_value_and_count_nothing() {
    let mut m = FbetaMeans::new(2);
    assert!(
        m.add_image(&[Some(1.0)])
            .is_err_and(|e| invalid(e, "1 entries for 2 classes"))
    );
    assert!(m.add_image(&[Some(0.5), Some(f64::NAN)]).is_err());
    assert!(m.add_image(&[Some(0.5), Some(-0.5)]).is_err());
    assert_eq!((m.images(0), m.images(1)), (0, 0));
    m.add_image(&[Some(0.5), None]).unwrap();
    assert_eq!((m.images(0), m.mean(0)), (1, Some(0.5)));
    let mut means = ImageMeans::new(2);
    assert!(means.add_image(&[ClassCounts::default()]).is_err());
    assert_eq!(means, ImageMeans::new(2));
}

#[test]
fn confusion_accumulators_refuse_a_wrong_length_and_an_overflow() {
    let one = ClassCounts {
        tp: 1,
        fp: 0,
        fn_: 0,
        tn: 0,
    };
    let mut c = Confusion::new(2);
    assert!(
        c.add_counts(&[one])
            .is_err_and(|e| invalid(e, "1 entries for 2 classes"))
    );
    c.add_counts(&[one, one]).unwrap();
    let huge = ClassCounts {
        tp: u64::MAX,
        ..one
    };
    assert!(
        c.add_counts(&[one, huge])
            .is_err_and(|e| invalid(e, "overflow"))
    );
    assert_eq!(c.counts(), &[one, one]);
    assert!(c.merge(&Confusion::new(3)).is_err());
    let g = array![[0u16, 1]];
    let mut m2 = confusion_matrix(g.view(), g.view(), 2, None).unwrap();
    let m3 = confusion_matrix(g.view(), g.view(), 3, None).unwrap();
    let before = m2.clone();
    assert!(
        m2.add(&m3)
            .is_err_and(|e| invalid(e, "3 classes added to one of 2"))
    );
    assert_eq!(m2, before);
}

#[test]
fn the_accumulator_counts_an_image_whole_or_not_at_all() {
    let both = MetricSet::default();
    let mut acc = Accumulator::new(2, both).with_image_means().with_matrix();
    let counts = [ClassCounts::default(); 2];
    for (c, f) in [
        (&counts[..1], &[Some(0.5), None][..]),
        (&counts[..], &[Some(0.5)][..]),
        (&counts[..], &[Some(0.5), Some(f64::NAN)][..]),
        (&counts[..], &[Some(-0.5), None][..]),
    ] {
        assert!(acc.add_image(Some(c), Some(f)).is_err());
    }
    assert_eq!(acc.images(), 0);
    assert_eq!(
        acc,
        Accumulator::new(2, both).with_image_means().with_matrix()
    );
    let g = array![[0u16]];
    let m3 = confusion_matrix(g.view(), g.view(), 3, None).unwrap();
    assert!(acc.add_matrix(&m3).is_err());
    assert!(acc.merge(&Accumulator::new(3, both)).is_err());
    acc.add_image(Some(&counts), Some(&[Some(0.5), None]))
        .unwrap();
    assert_eq!(acc.images(), 1);
}

#[test]
fn a_hand_built_table_with_a_bad_value_is_an_error_naming_the_image() {
    let table = PerImageTable {
        layout: Layout::Long,
        class_names: None,
        classes: 2,
        metrics: MetricSet {
            jaccard: false,
            fwb: true,
        },
        images: vec![ImageScores {
            key: "a/b".into(),
            counts: None,
            fwb: Some(vec![Some(f64::NAN), None]),
            boundary: None,
        }],
        boundary_columns: false,
    };
    let e = table.accumulate().unwrap_err();
    assert!(e.to_string().contains("image \"a/b\""), "{e}");
}

#[test]
fn quantile_levels_outside_their_range_are_an_error() {
    use affmetrics::{stats::percentile_interval, stats::quantile_sorted};
    let x = [1.0, 2.0, 3.0];
    for q in [-0.1, 1.5, f64::NAN] {
        assert!(quantile_sorted(&x, q).is_err_and(|e| invalid(e, "quantile level")));
    }
    assert_eq!(quantile_sorted(&x, 0.5), Ok(Some(2.0)));
    let mut v = vec![3.0, 1.0, 2.0];
    for level in [0.0, 1.0, 1.5, -0.5, f64::NAN] {
        let e = percentile_interval(&mut v, level).unwrap_err();
        assert!(invalid(e, "confidence level"));
    }
    assert!(percentile_interval(&mut v, 0.5).unwrap().is_some());
}

#[cfg(feature = "plot")]
#[test]
fn an_overlay_of_masks_or_an_image_of_other_sizes_is_an_error() {
    use affmetrics::ClassSet;
    use affmetrics::overlay::{OverlayOptions, render_overlay};
    let opts = OverlayOptions {
        classes: ClassSet::numbered(2).unwrap(),
        chosen: vec![1],
        side_by_side: true,
    };
    let (a, b) = (Array2::<u16>::zeros((2, 3)), Array2::<u16>::zeros((3, 2)));
    let e = render_overlay(a.view(), b.view(), None, &[], &opts).unwrap_err();
    assert!(matches!(e, MeasureError::SizeMismatch { .. }));
    let image = affmetrics::io::ImagePixels::U8(ndarray::Array3::zeros((3, 3, 3)));
    let e = render_overlay(a.view(), a.view(), Some(&image), &[], &opts).unwrap_err();
    assert!(invalid(e, "the image is 3x3 but the annotation 3x2"));
    assert!(render_overlay(a.view(), a.view(), None, &[], &opts).is_ok());
}

#[test]
fn means_of_other_class_counts_do_not_merge_class_by_class() {
    let mut a = FbetaMeans::new(2);
    a.add_image(&[Some(1.0), Some(1.0)]).unwrap();
    let mut b = FbetaMeans::new(3);
    b.add_image(&[Some(0.0), Some(0.0), Some(0.0)]).unwrap();
    assert!(a.merge(&b).is_err_and(|e| invalid(e, "3 classes into 2")));
    assert_eq!((a.images(0), a.mean(0)), (1, Some(1.0)));
    let mut m = ImageMeans::new(2);
    assert!(m.merge(&ImageMeans::new(1)).is_err());
    assert!(m.merge(&ImageMeans::new(2)).is_ok());
}

#[test]
fn resample_counts_past_the_limit_are_an_error_not_an_overflow() {
    use affmetrics::{
        BootstrapOptions, ClassSet, bootstrap, stats::MAX_RESAMPLES, stats::PairedOptions,
        stats::compare_paired,
    };
    let images: Vec<ImageScores> = (0..4)
        .map(|i| ImageScores {
            key: format!("{i}"),
            counts: None,
            fwb: Some(vec![None, Some(0.25 * f64::from(i))]),
            boundary: None,
        })
        .collect();
    let classes = ClassSet::numbered(2).unwrap();
    let metrics = MetricSet {
        jaccard: false,
        fwb: true,
    };
    for resamples in [MAX_RESAMPLES + 1, usize::MAX] {
        let opts = BootstrapOptions {
            resamples,
            ..BootstrapOptions::default()
        };
        let e = bootstrap(&images, &classes, metrics, &opts).unwrap_err();
        assert!(e.to_string().contains("at most 1000000"), "{e}");
        for (resamples, permutations) in [(resamples, 0), (0, resamples)] {
            let opts = PairedOptions {
                resamples,
                permutations,
                ..PairedOptions::default()
            };
            let e = compare_paired(&images, &images, &classes, metrics, &opts).unwrap_err();
            assert!(e.to_string().contains("at most 1000000"), "{e}");
        }
    }
}

#[test]
fn class_counts_that_would_overflow_are_an_error_not_a_wrap() {
    let mut c = ClassCounts {
        tp: u64::MAX,
        fp: 1,
        fn_: 2,
        tn: 3,
    };
    let before = c;
    let one = ClassCounts {
        tp: 1,
        ..ClassCounts::default()
    };
    assert!(c.add(&one).is_err_and(|e| invalid(e, "overflow")));
    assert_eq!(c, before);
    c.add(&ClassCounts { tp: 0, ..before }).unwrap();
    assert_eq!((c.fp, c.fn_, c.tn), (2, 4, 6));
}
