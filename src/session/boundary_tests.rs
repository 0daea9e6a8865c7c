//! Tests of a session's boundary measures: the document, the per-image CSV
//! and the bootstrap of a folder run over the same masks (fixtures/boundary:
//! thin parts, border pixels, empty masks, ignore pixels), exact state
//! bytes, merges equal to one session, and the settings a merge refuses.

use std::path::PathBuf;

use ndarray::{Array2, Axis, stack};
use serde_json::Value;

use super::*;
use crate::FolderRun;
use crate::metrics::{BfTolerance, BoundaryWidth};
use crate::per_image::LongCsvWriter;
use crate::report::Average;
use crate::stats::{BootstrapOptions, Resampling};
use crate::summary::UndefinedAs;

fn fixtures() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("fixtures/boundary")
}

/// fixtures/boundary's classes: 0–3, ignore 255.
fn classes() -> ClassSet {
    ClassSet::numbered(4)
        .and_then(|c| c.with_ignore(Some(255)))
        .unwrap()
}

/// The settings the tests try: the defaults, and every one changed.
fn settings() -> [BoundaryParams; 2] {
    [
        BoundaryParams::default(),
        BoundaryParams {
            width: BoundaryWidth::Pixels(3),
            spacing: Some([0.5, 0.25]),
            bf_tolerance: BfTolerance::Pixels(2),
            ..BoundaryParams::default()
        },
    ]
}

fn with_boundary(params: BoundaryParams) -> Session {
    Session::new(SessionOptions {
        boundary: Some(params),
        ..SessionOptions::new(classes())
    })
    .unwrap()
}

/// The fixture pairs, in the run's key order: `(key, pred, gt)`.
fn pairs() -> Vec<(String, Array2<u16>, Array2<u16>)> {
    let run = FolderRun::new(fixtures().join("pred"), fixtures().join("gt"), classes());
    let paired = run.pair().unwrap();
    paired
        .pairs()
        .iter()
        .map(|p| {
            let read = |path: &std::path::Path| crate::io::read_mask(path).unwrap();
            (p.key.clone(), read(&p.pred), read(&p.gt))
        })
        .collect()
}

/// A session with boundary `params` fed the fixture pairs one by one.
fn fed(params: BoundaryParams) -> Session {
    let mut s = with_boundary(params);
    for (key, pred, gt) in pairs() {
        s.update(Some(&key), pred.view(), gt.view()).unwrap();
    }
    s
}

/// What `score --metrics all,boundary` gives on the fixtures: the document
/// (with the means over images when `over_images`, intervals with
/// `bootstrap`) and the per-image CSV.
fn run(
    params: BoundaryParams,
    over_images: bool,
    bootstrap: Option<BootstrapOptions>,
) -> (Value, String) {
    let mut run = FolderRun::new(fixtures().join("pred"), fixtures().join("gt"), classes());
    run.eval.boundary = Some(params);
    run.eval.image_means = over_images;
    run.over_images = over_images;
    run.bootstrap = bootstrap.map(|b| (b, Resampling::Images));
    let mut csv = LongCsvWriter::with_boundary(Vec::new(), &classes(), true).unwrap();
    let result = run
        .pair()
        .unwrap()
        .evaluate(&|| {}, |rec| csv.write(rec))
        .unwrap();
    let csv = String::from_utf8(csv.finish().unwrap()).unwrap();
    (result.document(), csv)
}

/// A document without what only one of the two front doors writes: the
/// folders and file provenance of a run, the session's `mean_classes`.
fn comparable(mut doc: Value) -> Value {
    let map = doc.as_object_mut().unwrap();
    for key in ["unpaired", "input_sha256", "mean_classes"] {
        map.remove(key);
    }
    let config = map.get_mut("config").unwrap().as_object_mut().unwrap();
    for key in ["pred_dir", "gt_dir", "pred_suffix", "gt_suffix"] {
        config.remove(key);
    }
    doc
}

#[test]
fn a_session_fed_the_boundary_fixtures_gives_the_document_and_csv_of_the_run() {
    for params in settings() {
        let s = fed(params);
        let (doc, csv) = run(params, false, None);
        assert!(doc["classes"][1]["boundary_iou"].is_number(), "{doc}");
        assert_eq!(comparable(s.compute()), comparable(doc), "{params:?}");
        assert_eq!(s.per_image_csv().unwrap(), csv, "{params:?}");
        let (over, _) = run(params, true, None);
        let averaged = s
            .compute_averaged(Average::Images, UndefinedAs::Skip, None)
            .unwrap();
        assert_eq!(comparable(averaged), comparable(over), "{params:?}");
    }
}

#[test]
fn the_bootstrap_of_a_session_with_boundary_is_the_runs() {
    let opts = BootstrapOptions {
        resamples: 200,
        level: 0.9,
        seed: 7,
    };
    let s = fed(BoundaryParams::default());
    let ours = s
        .compute_with_bootstrap(&opts, &Resampling::Images)
        .unwrap();
    let (theirs, _) = run(BoundaryParams::default(), false, Some(opts));
    assert!(ours["classes"][1]["boundary_iou_ci"].is_array(), "{ours}");
    assert!(ours["mean"]["hd95_ci"].is_array(), "{ours}");
    assert_eq!(comparable(ours), comparable(theirs));
}

#[test]
fn a_session_with_boundary_round_trips_its_state_bytes_exactly() {
    for params in settings() {
        let s = fed(params);
        let bytes = s.to_state_bytes().unwrap();
        let back = Session::from_state_bytes(&bytes).unwrap();
        assert_eq!(back.to_state_bytes().unwrap(), bytes);
        assert_eq!(back.options(), s.options());
        assert_eq!(back.compute(), s.compute());
        assert_eq!(back.per_image_csv().unwrap(), s.per_image_csv().unwrap());
        assert_eq!(back.accumulator(), s.accumulator());
        // The dataset sums are the accumulator's serialisation, as a
        // folder run's saved state holds them.
        let doc: Value = serde_json::from_slice(&bytes).unwrap();
        let sums = &doc["state"]["accumulator"]["boundary"];
        let want = serde_json::to_value(s.accumulator().boundary().unwrap()).unwrap();
        assert_eq!(sums, &want);
        assert_eq!(
            doc["state"]["config"]["boundary"],
            doc_config(&s)["boundary"]
        );
    }
}

fn doc_config(s: &Session) -> Value {
    s.compute()["config"].clone()
}

#[test]
fn merged_halves_give_the_bytes_of_one_session() {
    let all = pairs();
    for params in settings() {
        let one = fed(params);
        for cut in [0, 4, all.len()] {
            let (mut a, mut b) = (with_boundary(params), with_boundary(params));
            for (i, (key, pred, gt)) in all.iter().enumerate() {
                let half = if i < cut { &mut a } else { &mut b };
                half.update(Some(key), pred.view(), gt.view()).unwrap();
            }
            a.merge(&b).unwrap();
            assert_eq!(a.to_state_bytes().unwrap(), one.to_state_bytes().unwrap());
            assert_eq!(a.compute(), one.compute());
            assert_eq!(a.per_image_csv().unwrap(), one.per_image_csv().unwrap());
        }
    }
}

/// Crafted masks of one shape: stripes one pixel thin, a class on the
/// border, an empty class (3), ignore pixels.
fn crafted(seed: u16) -> (Array2<u16>, Array2<u16>) {
    let gt = Array2::from_shape_fn((13, 17), |(r, c)| match (r, c) {
        (_, 0) => 1,
        (r, _) if r == usize::from(seed % 5) + 4 => 2,
        (r, c) if r > 8 && c > 10 => 255,
        _ => 0,
    });
    let pred = Array2::from_shape_fn((13, 17), |(r, c)| match (r, c) {
        (_, c) if c < usize::from(seed % 3) + 1 => 1,
        (r, c) if r == 5 && c > 2 => 2,
        _ => 0,
    });
    (pred, gt)
}

#[test]
fn a_batch_with_boundary_equals_one_by_one_whatever_the_thread_count() {
    let (preds, gts): (Vec<_>, Vec<_>) = (0..9).map(crafted).unzip();
    let stacked = |m: &[Array2<u16>]| {
        let views: Vec<_> = m.iter().map(|m| m.view()).collect();
        stack(Axis(0), &views).unwrap()
    };
    let (pred, gt) = (stacked(&preds), stacked(&gts));
    let params = settings()[1];
    let mut single = with_boundary(params);
    for (p, g) in preds.iter().zip(&gts) {
        single.update(None, p.view(), g.view()).unwrap();
    }
    let want = single.to_state_bytes().unwrap();
    let doc = single.compute();
    assert_eq!(doc["classes"][3]["boundary_iou"], Value::Null);
    assert_eq!(doc["classes"][3]["bf_images"], 0);
    assert!(doc["classes"][2]["hd95"].is_number(), "{doc}");
    for threads in [1, 2, 3] {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap();
        let mut s = with_boundary(params);
        pool.install(|| s.update_batch(None, pred.view(), gt.view()))
            .unwrap();
        assert_eq!(s.to_state_bytes().unwrap(), want, "{threads} threads");
    }
}

#[test]
fn merging_other_boundary_settings_is_refused_naming_the_setting() {
    let (p, g) = crafted(1);
    let session = |params: Option<BoundaryParams>| {
        let mut s = Session::new(SessionOptions {
            boundary: params,
            ..SessionOptions::new(classes())
        })
        .unwrap();
        s.update(None, p.view(), g.view()).unwrap();
        s
    };
    let base = BoundaryParams::default();
    let cases = [
        (
            BoundaryParams {
                iou_only: true,
                ..base
            },
            "metrics 'boundary' and metrics 'boundary-iou'",
        ),
        (
            BoundaryParams {
                width: BoundaryWidth::Pixels(3),
                ..base
            },
            "boundary_ratio=0.02 and boundary_px=3",
        ),
        (
            BoundaryParams {
                width: BoundaryWidth::Ratio(0.05),
                ..base
            },
            "boundary_ratio=0.02 and boundary_ratio=0.05",
        ),
        (
            BoundaryParams {
                spacing: Some([1.0, 2.5]),
                ..base
            },
            "spacing=None and spacing=[1.0, 2.5]",
        ),
        (
            BoundaryParams {
                bf_tolerance: BfTolerance::Pixels(3),
                ..base
            },
            "bf_tolerance=0.008 and bf_tolerance=3",
        ),
    ];
    let mut a = session(Some(base));
    let before = a.to_state_bytes().unwrap();
    for (other, words) in cases {
        let e = a.merge(&session(Some(other))).unwrap_err().to_string();
        assert_eq!(
            e,
            format!("cannot merge evaluators of different boundary settings: {words}")
        );
    }
    assert_eq!(
        a.merge(&session(None)).unwrap_err().to_string(),
        "cannot merge evaluators that compute different measures (metrics, beta)"
    );
    assert_eq!(a.to_state_bytes().unwrap(), before);
    let mut plain = session(None);
    assert!(plain.merge(&a).is_err());
}

#[test]
fn boundary_settings_outside_their_domain_are_refused() {
    let bad = [
        (
            BoundaryParams {
                width: BoundaryWidth::Pixels(0),
                ..BoundaryParams::default()
            },
            "boundary width of 0 pixels",
        ),
        (
            BoundaryParams {
                spacing: Some([1.0, f64::NAN]),
                ..BoundaryParams::default()
            },
            "pixel spacing",
        ),
    ];
    for (params, want) in bad {
        let o = SessionOptions {
            boundary: Some(params),
            ..SessionOptions::new(classes())
        };
        let e = Session::new(o).unwrap_err().to_string();
        assert!(e.contains(want), "{want:?} not in {e}");
    }
}

#[test]
fn tampered_boundary_records_are_refused() {
    let (p, g) = crafted(2);
    let mut s = with_boundary(BoundaryParams::default());
    s.update(Some("a"), p.view(), g.view()).unwrap();
    s.update(Some("b"), g.view(), p.view()).unwrap();
    let doc: Value = serde_json::from_slice(&s.to_state_bytes().unwrap()).unwrap();
    type Change = fn(&mut Value);
    let cases: [(Change, &str); 5] = [
        (
            |d| d["records"][0]["boundary"]["counts"][1]["intersection"] = 0.into(),
            "do not add up to the counts",
        ),
        (
            |d| d["records"][1]["boundary"]["bf"][0] = 0.5.into(),
            "do not add up to the counts",
        ),
        (
            |d| d["records"][1]["boundary"]["bf"][1] = 1.5.into(),
            "does not hold one value per class",
        ),
        (
            |d| {
                d["records"][0].as_object_mut().unwrap().remove("boundary");
            },
            "does not hold one value per class",
        ),
        (
            |d| d["records"][0]["boundary"]["counts"][1]["union"] = 0.into(),
            "the record of key 'a'",
        ),
    ];
    for (change, want) in cases {
        let mut d = doc.clone();
        change(&mut d);
        let e = Session::from_state_bytes(&serde_json::to_vec(&d).unwrap())
            .expect_err(want)
            .to_string();
        assert!(e.starts_with("not an affmetrics evaluator state: "), "{e}");
        assert!(e.contains(want), "{want:?} not in {e}");
    }
}

#[test]
fn the_boundary_measures_alone_give_the_runs_document() {
    let none = MetricSet {
        jaccard: false,
        fwb: false,
    };
    let mut s = Session::new(SessionOptions {
        metrics: none,
        boundary: Some(BoundaryParams::default()),
        ..SessionOptions::new(classes())
    })
    .unwrap();
    for (key, pred, gt) in pairs() {
        s.update(Some(&key), pred.view(), gt.view()).unwrap();
    }
    let mut run = FolderRun::new(fixtures().join("pred"), fixtures().join("gt"), classes());
    run.eval.metrics = none;
    run.eval.boundary = Some(BoundaryParams::default());
    let result = run.pair().unwrap().evaluate(&|| {}, |_| Ok(())).unwrap();
    let doc = result.document();
    assert!(doc["mean"]["bf"].is_number(), "{doc}");
    assert_eq!(comparable(s.compute()), comparable(doc));
}

#[test]
fn a_pair_whose_boundary_counts_would_overflow_counts_nothing() {
    let o = SessionOptions {
        boundary: Some(BoundaryParams::default()),
        keep_per_image: false,
        ..SessionOptions::new(classes())
    };
    let mut s = Session::new(o).unwrap();
    let (p, g) = crafted(0);
    s.update(Some("a"), p.view(), g.view()).unwrap();
    let mut doc: Value = serde_json::from_slice(&s.to_state_bytes().unwrap()).unwrap();
    doc["state"]["accumulator"]["boundary"]["counts"][1]["union"] = (u64::MAX - 1).into();
    let mut s = Session::from_state_bytes(&serde_json::to_vec(&doc).unwrap()).unwrap();
    let before = s.to_state_bytes().unwrap();
    let e = s
        .update(Some("b"), p.view(), g.view())
        .unwrap_err()
        .to_string();
    assert_eq!(e, "key 'b': the boundary counts would overflow 64 bits");
    assert!(
        s.to_state_bytes().unwrap() == before,
        "the refused pair was counted"
    );
    assert_eq!(s.len(), 1);
    // Nor does a batch, nor does it keep the key.
    let stacked = stack(Axis(0), &[g.view(), g.view()]).unwrap();
    let keys = ["c".to_string(), "d".to_string()];
    assert!(
        s.update_batch(Some(&keys), stacked.view(), stacked.view())
            .is_err()
    );
    assert!(
        s.to_state_bytes().unwrap() == before,
        "the refused batch was counted"
    );
    let zero = Array2::<u16>::zeros((13, 17));
    s.update(Some("b"), zero.view(), zero.view()).unwrap();
    assert_eq!(s.len(), 2);
}
