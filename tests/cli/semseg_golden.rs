//! Cityscapes- and ADE20K-style fixtures scored with the preset alone equal
//! the independent NumPy implementation of mmseg's IoUMetric conventions
//! (scripts/golden_mmseg.py) exactly: dataset and image averages, aAcc,
//! fwIoU and the confusion matrix.

use crate::common::{affmetrics, root};
use serde_json::Value;

fn dir(sub: &str) -> String {
    root()
        .join("fixtures/semseg")
        .join(sub)
        .display()
        .to_string()
}

fn run(args: &[&str]) -> String {
    let out = affmetrics().args(args).output().unwrap();
    assert!(
        out.status.success(),
        "{args:?}: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    String::from_utf8(out.stdout).unwrap()
}

fn golden(name: &str) -> Value {
    serde_json::from_str(
        &std::fs::read_to_string(root().join("fixtures/semseg").join(name)).unwrap(),
    )
    .unwrap()
}

/// Our measure names for the golden file's.
const MEASURES: [(&str, &str); 4] = [
    ("iou", "jaccard"),
    ("acc", "recall"),
    ("precision", "precision"),
    ("dice", "dice"),
];

fn check(ours: &Value, g: &Value, what: &str) {
    let n = g["classes"].as_u64().unwrap() as usize;
    let classes = ours["classes"].as_array().unwrap();
    assert_eq!(classes.len(), n, "{what}");
    assert_eq!(ours["images"], g["images"], "{what}");
    assert_eq!(ours["pixel_accuracy"], g["aAcc"], "{what}: aAcc");
    assert_eq!(
        ours["frequency_weighted_jaccard"], g["fwIoU"],
        "{what}: fwIoU"
    );
    assert_eq!(ours["micro_jaccard"], g["micro_iou"], "{what}: micro IoU");
    // mmseg's mFscore is the mean Dice over the classes with a true
    // positive (its f_score is NaN, and dropped, wherever precision or
    // recall is undefined or both are 0): docs/metrics.md's mapping.
    let with_tp: Vec<f64> = ours["classes"]
        .as_array()
        .unwrap()
        .iter()
        .filter(|c| c["tp"].as_u64().unwrap() > 0)
        .map(|c| c["dice"].as_f64().unwrap())
        .collect();
    let mapped = with_tp.iter().sum::<f64>() / with_tp.len() as f64;
    let mfscore = g["mFscore"].as_f64().unwrap();
    assert!(
        (mapped - mfscore).abs() < 1e-12,
        "{what}: mFscore {mapped} vs {mfscore}"
    );
    for (theirs, mine) in MEASURES {
        for c in 0..n {
            assert_eq!(
                classes[c][mine], g["dataset"][theirs][c],
                "{what}: class {c} {mine} (dataset)"
            );
            assert_eq!(
                classes[c]["mean_over_images"][mine], g["over_images"][theirs][c],
                "{what}: class {c} {mine} (over images)"
            );
        }
        assert_eq!(
            ours["mean"][mine], g["dataset_mean"][theirs],
            "{what}: mean {mine}"
        );
        assert_eq!(
            ours["mean"]["mean_over_images"][mine], g["over_images_mean"][theirs],
            "{what}: mean {mine} over images"
        );
    }
    // No background: every class is in the mean.
    assert!(classes.iter().all(|c| c["background"] == false), "{what}");
}

fn matrix(csv: &str) -> Vec<Vec<u64>> {
    csv.lines()
        .skip(1)
        .map(|l| {
            // Names may be quoted but hold no comma here.
            l.split(',').skip(1).map(|c| c.parse().unwrap()).collect()
        })
        .collect()
}

#[test]
fn cityscapes_preset_matches_mmseg_conventions() {
    let g = golden("cityscapes/expected.json");
    let (pred, gt) = (dir("cityscapes/pred"), dir("cityscapes/gt"));
    let base = ["score", "-q", &pred, &gt, "--preset", "cityscapes"];
    let mut a = base.to_vec();
    a.extend(["--average", "both", "--json", "-"]);
    let ours: Value = serde_json::from_str(&run(&a)).unwrap();
    check(&ours, &g, "cityscapes");
    assert_eq!(ours["config"]["ignore_index"], 255);
    let mut a = base.to_vec();
    a.extend(["--confusion", "-"]);
    let csv = run(&a);
    assert!(csv.starts_with("gt\\pred,road,sidewalk,"), "{csv}");
    assert!(csv.lines().next().unwrap().ends_with(",bicycle,ignore:255"));
    let want: Vec<Vec<u64>> = serde_json::from_value(g["confusion"].clone()).unwrap();
    assert_eq!(matrix(&csv), want);
}

#[test]
fn cityscapes_label_ids_through_a_label_map_match_too() {
    let g = golden("cityscapes/expected_labelids.json");
    let (pred, gt, map) = (
        dir("cityscapes/pred"),
        dir("cityscapes/gt_labelids"),
        dir("cityscapes/labelid_to_trainid.csv"),
    );
    let args = [
        "score",
        "-q",
        &pred,
        &gt,
        "--preset",
        "cityscapes",
        "--label-map",
        &map,
        "--label-map-on",
        "gt",
        "--average",
        "both",
        "--json",
        "-",
    ];
    let ours: Value = serde_json::from_str(&run(&args)).unwrap();
    check(&ours, &g, "cityscapes label ids");
    assert_eq!(ours["config"]["label_map"]["on"], "gt");
    // Without the map the label ids are out of range for 19 classes.
    let out = affmetrics()
        .args(["score", "-q", &pred, &gt, "--preset", "cityscapes"])
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(1));
    // Strict: a map without id 0 names the annotation and the map.
    let d = tempfile::tempdir().unwrap();
    let partial = d.path().join("partial.csv");
    let text = std::fs::read_to_string(&map).unwrap();
    std::fs::write(&partial, text.replace("\n0,255\n", "\n")).unwrap();
    let out = affmetrics()
        .args([
            "score",
            "-q",
            &pred,
            &gt,
            "--preset",
            "cityscapes",
            "--label-map-on",
            "gt",
        ])
        .args([
            "--label-map",
            partial.to_str().unwrap(),
            "--label-map-strict",
        ])
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(1));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("gt_labelids") && err.contains("label id 0") && err.contains("partial.csv"),
        "{err}"
    );
}

#[test]
fn ade20k_preset_reduces_zero_label_as_mmseg() {
    let g = golden("ade20k/expected.json");
    let (pred, gt) = (dir("ade20k/pred"), dir("ade20k/gt"));
    let args = [
        "score",
        "-q",
        &pred,
        &gt,
        "--preset",
        "ade20k",
        "--average",
        "both",
        "--json",
        "-",
    ];
    let ours: Value = serde_json::from_str(&run(&args)).unwrap();
    check(&ours, &g, "ade20k");
    assert_eq!(ours["config"]["reduce_zero_label"], true);
    assert_eq!(ours["classes"][0]["name"], "wall");
    // The same numbers from the explicit options.
    let d = tempfile::tempdir().unwrap();
    let names = d.path().join("ade20k_classes.txt");
    std::fs::write(&names, affmetrics::classes::ADE20K.join("\n") + "\n").unwrap();
    let explicit = [
        "score",
        "-q",
        &pred,
        &gt,
        "--class-names-file",
        names.to_str().unwrap(),
        "--background",
        "none",
        "--ignore-index",
        "255",
        "--reduce-zero-label",
        "--average",
        "both",
        "--json",
        "-",
    ];
    let again: Value = serde_json::from_str(&run(&explicit)).unwrap();
    assert_eq!(again["classes"], ours["classes"]);
    assert_eq!(again["mean"], ours["mean"]);
}

#[test]
fn mean_classes_choose_the_mean_and_aggregate_averages_images_too() {
    let (pred, gt) = (dir("cityscapes/pred"), dir("cityscapes/gt"));
    let d = tempfile::tempdir().unwrap();
    let pi = d.path().join("pi.csv");
    let args = [
        "score",
        "-q",
        &pred,
        &gt,
        "--preset",
        "cityscapes",
        "--mean-classes",
        "road,2,car",
        "--average",
        "both",
        "--json",
        "-",
        "--per-image",
        pi.to_str().unwrap(),
    ];
    let ours: Value = serde_json::from_str(&run(&args)).unwrap();
    let j = |c: usize| ours["classes"][c]["jaccard"].as_f64().unwrap();
    assert_eq!(
        ours["mean"]["jaccard"].as_f64().unwrap(),
        (j(0) + j(2) + j(13)) / 3.0
    );
    assert_eq!(ours["mean_classes"], serde_json::json!([0, 2, 13]));
    let again: Value = serde_json::from_str(&run(&[
        "aggregate",
        "-q",
        pi.to_str().unwrap(),
        "--preset",
        "cityscapes",
        "--mean-classes",
        "road,2,car",
        "--average",
        "both",
        "--json",
        "-",
    ]))
    .unwrap();
    assert_eq!(again["classes"], ours["classes"]);
    assert_eq!(again["mean"], ours["mean"]);
    let out = affmetrics()
        .args([
            "score",
            "-q",
            &pred,
            &gt,
            "--preset",
            "cityscapes",
            "--mean-classes",
            "road,plane",
        ])
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("\"plane\""));
}

#[test]
fn hostile_label_and_class_options_get_clear_errors() {
    let (pred, gt) = (dir("cityscapes/pred"), dir("cityscapes/gt"));
    let d = tempfile::tempdir().unwrap();
    let file = |name: &str, text: &str| {
        let p = d.path().join(name);
        std::fs::write(&p, text).unwrap();
        p.display().to_string()
    };
    let blank = file("blank.txt", "a\n\nb\n");
    let dup = file("dup.txt", "a\na\n");
    let notlist = file("names.json", "{\"a\": 1}");
    let badmap = file("bad.csv", "7,0\n8,one\n");
    let twice = file("twice.json", "[[7, 0], [7, 1]]");
    let missing = d.path().join("missing.csv").display().to_string();
    let cases: Vec<(Vec<&str>, i32, &str)> = vec![
        (
            vec!["--classes", "19", "--reduce-zero-label"],
            2,
            "--ignore-index",
        ),
        (vec!["--class-names-file", &blank], 1, "line 2 is blank"),
        (vec!["--class-names-file", &dup], 1, "appears twice"),
        (vec!["--class-names-file", &notlist], 1, "JSON list"),
        (
            vec!["--preset", "cityscapes", "--label-map", &badmap],
            1,
            "line 2",
        ),
        (
            vec!["--preset", "cityscapes", "--label-map", &twice],
            1,
            "mapped twice",
        ),
        (
            vec!["--preset", "cityscapes", "--label-map", &missing],
            2,
            "missing.csv does not exist",
        ),
        (
            vec!["--preset", "cityscapes", "--label-map-strict"],
            2,
            "--label-map",
        ),
        (
            vec!["--preset", "cityscapes", "--mean-classes", "0,0"],
            2,
            "listed twice",
        ),
        (
            vec!["--preset", "cityscapes", "--mean-classes", "19"],
            2,
            "neither a class id",
        ),
        (vec!["--preset", "umd", "--preset", "choc"], 2, "--preset"),
        (
            vec!["--preset", "cityscapes", "--class-names", "a,b"],
            2,
            "cannot be used",
        ),
    ];
    for (extra, code, needle) in cases {
        let out = affmetrics()
            .args(["score", "-q", &pred, &gt])
            .args(&extra)
            .output()
            .unwrap();
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(code), "{extra:?}: {err}");
        assert!(err.contains(needle), "{extra:?}: {err}");
    }
}

#[test]
fn overlay_and_report_apply_the_presets_label_conventions() {
    let g = golden("ade20k/expected.json");
    let (pred, gt) = (dir("ade20k/pred"), dir("ade20k/gt"));
    let d = tempfile::tempdir().unwrap();
    // Without reduce-zero-label the annotations hold id 150, out of range:
    // these commands failed on the ADE20K preset before they applied it.
    let ov = d.path().join("ov");
    run(&[
        "overlay",
        "-q",
        &pred,
        &gt,
        "--preset",
        "ade20k",
        "--out",
        ov.to_str().unwrap(),
    ]);
    assert_eq!(std::fs::read_dir(&ov).unwrap().count(), 5);
    let page = d.path().join("r.html");
    run(&[
        "report",
        "-q",
        &pred,
        &gt,
        "--preset",
        "ade20k",
        "-o",
        page.to_str().unwrap(),
    ]);
    let html = std::fs::read_to_string(&page).unwrap();
    let mean = 100.0 * g["dataset_mean"]["iou"].as_f64().unwrap();
    assert!(
        html.contains(&format!("{mean:.2}")),
        "mean J {mean:.2} not in the page"
    );
    assert!(
        html.contains("too large for this page"),
        "150 classes: no heat map"
    );
}

/// `--label-map` rewrites the annotations only unless told otherwise, as
/// mmseg applies its label_map: predictions that already hold train ids
/// were silently rewritten too (IoU 0.955 apart on a user's set).
#[test]
fn the_label_map_rewrites_annotations_only_by_default() {
    let g = golden("cityscapes/expected_labelids.json");
    let (pred, gt, map) = (
        dir("cityscapes/pred"),
        dir("cityscapes/gt_labelids"),
        dir("cityscapes/labelid_to_trainid.csv"),
    );
    let score = |extra: &[&str]| -> Value {
        let mut args = vec![
            "score",
            "-q",
            &pred,
            &gt,
            "--preset",
            "cityscapes",
            "--label-map",
            &map,
            "--average",
            "both",
            "--json",
            "-",
        ];
        args.extend(extra);
        serde_json::from_str(&run(&args)).unwrap()
    };
    let default = score(&[]);
    check(&default, &g, "cityscapes label ids, default side");
    assert_eq!(default["config"]["label_map"]["on"], "gt");
    // `both` also maps the train-id predictions through the label-id map:
    // other numbers.
    let both = score(&["--label-map-on", "both"]);
    assert_eq!(both["config"]["label_map"]["on"], "both");
    assert_ne!(both["mean"]["jaccard"], default["mean"]["jaccard"]);
}

/// `--undefined-as zero` reproduces torchmetrics' macro precision and recall
/// (zero_division=0), whose numbers were 0.112 and 0.135 from ours with no
/// option to match them; `score`, `aggregate` and `merge` agree; the default
/// is unchanged; the bootstrap, whose intervals are of the other means, is
/// refused beside it.
#[test]
fn undefined_as_zero_gives_torchmetrics_macro_means() {
    let g = golden("ade20k/expected.json");
    let want = &g["torchmetrics_macro_zero_division"];
    let (pred, gt) = (dir("ade20k/pred"), dir("ade20k/gt"));
    let d = tempfile::tempdir().unwrap();
    let pi = d.path().join("pi.csv");
    let st = d.path().join("s.json");
    let score = |extra: &[&str]| -> Value {
        let mut args = vec![
            "score", "-q", &pred, &gt, "--preset", "ade20k", "--json", "-",
        ];
        args.extend(extra);
        serde_json::from_str(&run(&args)).unwrap()
    };
    let skip = score(&[
        "--per-image",
        pi.to_str().unwrap(),
        "--save-state",
        st.to_str().unwrap(),
    ]);
    let zero = score(&["--undefined-as", "zero"]);
    assert_eq!(zero["config"]["undefined_as"], "zero");
    assert!(skip["config"].get("undefined_as").is_none());
    assert_eq!(skip["mean"]["recall"], g["dataset_mean"]["acc"]);
    for m in ["precision", "recall"] {
        let (ours, theirs) = (zero["mean"][m].as_f64().unwrap(), want[m].as_f64().unwrap());
        assert!((ours - theirs).abs() < 1e-12, "{m}: {ours} vs {theirs}");
    }
    assert!(
        (zero["mean"]["recall"].as_f64().unwrap() - skip["mean"]["recall"].as_f64().unwrap()).abs()
            > 0.1
    );
    // J is defined wherever the class is seen: unchanged.
    assert_eq!(zero["mean"]["jaccard"], skip["mean"]["jaccard"]);
    // The same from the per-image file and from the saved state.
    let agg: Value = serde_json::from_str(&run(&[
        "aggregate",
        "-q",
        pi.to_str().unwrap(),
        "--preset",
        "ade20k",
        "--undefined-as",
        "zero",
        "--format",
        "json",
    ]))
    .unwrap();
    let merged: Value = serde_json::from_str(&run(&[
        "merge",
        "-q",
        st.to_str().unwrap(),
        "--undefined-as",
        "zero",
        "--json",
        "-",
    ]))
    .unwrap();
    for doc in [&agg, &merged] {
        assert_eq!(doc["mean"], zero["mean"]);
    }
    affmetrics()
        .args([
            "score",
            "-q",
            &pred,
            &gt,
            "--preset",
            "ade20k",
            "--undefined-as",
            "zero",
        ])
        .args(["--bootstrap", "100"])
        .assert()
        .code(2)
        .stderr(predicates::str::contains("--undefined-as"));
}
