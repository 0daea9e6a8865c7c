//! The public API refuses what it cannot measure with an error, never a
//! panic: each call here panicked (or returned NaN as a value) before.

use std::error::Error as StdError;

use affmetrics::{
    ClassSet, Confusion, FbetaParams, MetricSet, class_counts, evaluate::measure_pair,
    metrics::FbetaScratch, metrics::MeasureError, metrics::confusion_matrix,
    metrics::weighted_fbeta, metrics::weighted_fbeta_all, weighted_fbeta_class,
};
use ndarray::{Array2, array};

fn wide() -> Array2<u16> {
    array![[0u16, 1, 1], [0, 1, 0]]
}

fn tall() -> Array2<u16> {
    array![[0u16, 1], [1, 1], [0, 0]]
}

fn size_mismatch() -> MeasureError {
    MeasureError::SizeMismatch {
        pred: (2, 3),
        gt: (3, 2),
    }
}

#[test]
fn counting_a_pair_of_different_shapes_is_an_error_and_counts_nothing() {
    let (p, g) = (wide(), tall());
    assert_eq!(
        class_counts(p.view(), g.view(), 2, None),
        Err(size_mismatch())
    );
    assert_eq!(
        confusion_matrix(p.view(), g.view(), 2, None),
        Err(size_mismatch())
    );
    let mut acc = Confusion::new(2);
    assert_eq!(
        acc.add_masks(p.view(), g.view(), None),
        Err(size_mismatch())
    );
    assert_eq!(acc, Confusion::new(2));
    assert_eq!(
        size_mismatch().to_string(),
        "size mismatch: the prediction is 3x2 but the annotation is 2x3 (width x height)"
    );
}

#[test]
fn weighted_fbeta_of_a_pair_of_different_shapes_is_an_error() {
    let (p, g) = (wide(), tall());
    let (params, mut s) = (FbetaParams::default(), FbetaScratch::new());
    assert_eq!(
        weighted_fbeta_class(p.view(), g.view(), 1, None, &params, &mut s),
        Err(size_mismatch())
    );
    assert_eq!(
        weighted_fbeta_all(p.view(), g.view(), 2, None, &params, &mut s),
        Err(size_mismatch())
    );
    let y = g.mapv(|v| v == 1);
    let pm = p.mapv(f64::from);
    assert!(matches!(
        weighted_fbeta(y.view(), pm.view(), &params),
        Err(MeasureError::SizeMismatch { .. })
    ));
    let classes = ClassSet::numbered(2).unwrap();
    for metrics in [
        MetricSet::default(),
        MetricSet {
            jaccard: true,
            fwb: false,
        },
    ] {
        let r = measure_pair(p.view(), g.view(), &classes, metrics, &params, &mut s, true);
        assert_eq!(r, Err(size_mismatch()));
    }
}

#[test]
fn a_class_count_outside_one_to_max_classes_is_an_error() {
    let m = wide();
    for classes in [0, affmetrics::classes::MAX_CLASSES + 1, usize::MAX] {
        let e = class_counts(m.view(), m.view(), classes, None).unwrap_err();
        assert!(
            matches!(&e, MeasureError::Invalid(msg) if msg.contains(&format!("{classes} classes"))),
            "{e}"
        );
        assert!(confusion_matrix(m.view(), m.view(), classes, None).is_err());
    }
    assert!(class_counts(m.view(), m.view(), affmetrics::classes::MAX_CLASSES, None).is_ok());
}

fn bad_params() -> Vec<(FbetaParams, &'static str)> {
    let d = FbetaParams::default();
    vec![
        (
            FbetaParams {
                kernel_size: 6,
                ..d
            },
            "kernel size 6",
        ),
        (
            FbetaParams {
                kernel_size: 0,
                ..d
            },
            "kernel size 0",
        ),
        (
            FbetaParams {
                kernel_size: 1_000_001,
                ..d
            },
            "kernel size 1000001",
        ),
        (FbetaParams { sigma: 0.0, ..d }, "sigma"),
        (
            FbetaParams {
                sigma: f64::NAN,
                ..d
            },
            "sigma",
        ),
        (
            FbetaParams {
                beta: f64::NAN,
                ..d
            },
            "beta",
        ),
        (FbetaParams { beta: -1.0, ..d }, "beta"),
        (
            FbetaParams {
                beta: f64::INFINITY,
                ..d
            },
            "beta",
        ),
    ]
}

#[test]
fn fbeta_parameters_outside_their_domain_are_an_error_not_a_panic_or_a_nan() {
    let m = wide();
    let y = m.mapv(|v| v == 1);
    let pm = m.mapv(f64::from);
    let classes = ClassSet::numbered(2).unwrap();
    let mut s = FbetaScratch::new();
    for (params, what) in bad_params() {
        let is_bad = |e: MeasureError| matches!(&e, MeasureError::Invalid(m) if m.contains(what));
        assert!(params.check().is_err_and(is_bad), "{params:?}");
        let r = weighted_fbeta_class(m.view(), m.view(), 1, None, &params, &mut s);
        assert!(r.is_err_and(is_bad), "{params:?}");
        let r = weighted_fbeta_all(m.view(), m.view(), 2, None, &params, &mut s);
        assert!(r.is_err_and(is_bad), "{params:?}");
        assert!(weighted_fbeta(y.view(), pm.view(), &params).is_err_and(is_bad));
        let r = measure_pair(
            m.view(),
            m.view(),
            &classes,
            MetricSet::default(),
            &params,
            &mut s,
            false,
        );
        assert!(r.is_err_and(is_bad), "{params:?}");
        // Without F-beta the parameters play no part.
        let jaccard_only = MetricSet {
            jaccard: true,
            fwb: false,
        };
        let r = measure_pair(
            m.view(),
            m.view(),
            &classes,
            jaccard_only,
            &params,
            &mut s,
            false,
        );
        assert!(r.is_ok());
    }
}

#[test]
fn the_reference_fbeta_refuses_prediction_values_outside_0_1() {
    let y = array![[true, false], [false, false]];
    for v in [f64::NAN, f64::INFINITY, -0.5, 1.5] {
        let p = array![[1.0, v], [0.0, 0.0]];
        let e = weighted_fbeta(y.view(), p.view(), &FbetaParams::default()).unwrap_err();
        assert!(e.to_string().contains("[0, 1]"), "{e}");
    }
    let p = array![[1.0, 0.25], [0.0, 1.0]];
    assert!(matches!(
        weighted_fbeta(y.view(), p.view(), &FbetaParams::default()),
        Ok(Some(_))
    ));
}

#[test]
fn the_evaluator_refuses_bad_fbeta_parameters_before_reading_a_pair() {
    let opts = affmetrics::EvalOptions {
        fbeta: FbetaParams {
            kernel_size: 4,
            ..FbetaParams::default()
        },
        ..affmetrics::EvalOptions::new(ClassSet::numbered(2).unwrap())
    };
    let e = affmetrics::Evaluator::new(opts)
        .run(&[], &|| {}, |_| Ok(()))
        .unwrap_err();
    assert!(e.to_string().contains("kernel size 4"), "{e}");
}

/// Compiles only if every error type converts into `Box<dyn Error>`.
fn question_mark_into_box_dyn_error() -> Result<(), Box<dyn StdError>> {
    let m = wide();
    let mut acc = Confusion::new(2);
    acc.add_masks(m.view(), m.view(), None)?;
    class_counts(m.view(), m.view(), 2, None)?;
    let mut s = FbetaScratch::new();
    weighted_fbeta_class(m.view(), m.view(), 1, None, &FbetaParams::default(), &mut s)?;
    ClassSet::numbered(2)?;
    acc.add_masks(array![[5u16]].view(), array![[0u16]].view(), None)?;
    Ok(())
}

#[test]
fn every_error_type_is_a_std_error() {
    let e = question_mark_into_box_dyn_error().unwrap_err();
    assert_eq!(
        e.to_string(),
        "the prediction holds label ids out of range: id 5 (1 px)"
    );
    let labels = e
        .downcast_ref::<MeasureError>()
        .and_then(MeasureError::labels);
    assert_eq!(labels.map(|l| l.offending.clone()), Some(vec![(5, 1)]));
    // LabelError on its own is an Error too.
    let l: &dyn StdError = labels.unwrap();
    assert!(l.to_string().contains("id 5 (1 px)"));
}
