//! `score` on the bundled fixture dataset against golden values computed by an
//! independent NumPy implementation (scripts/golden_scores.py; the command is
//! in fixtures/umd-mini/expected/README.md).

use std::collections::BTreeMap;

use crate::common::{affmetrics, root};
use serde_json::Value;

const UMD: [&str; 8] = [
    "background",
    "grasp",
    "cut",
    "scoop",
    "contain",
    "pound",
    "support",
    "wrap-grasp",
];

fn fixture(sub: &str) -> String {
    root()
        .join("fixtures/umd-mini")
        .join(sub)
        .display()
        .to_string()
}

/// Runs `score` on the fixture with extra args; returns stdout.
fn score(extra: &[&str]) -> String {
    let out = affmetrics()
        .args([
            "score",
            &fixture("pred"),
            &fixture("gt"),
            "--preset",
            "umd",
            "--quiet",
        ])
        .args(extra)
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    String::from_utf8(out.stdout).unwrap()
}

fn read_csv(path: &std::path::Path) -> Vec<BTreeMap<String, String>> {
    let mut r = csv::Reader::from_path(path).unwrap();
    let headers = r.headers().unwrap().clone();
    r.records()
        .map(|rec| {
            let rec = rec.unwrap();
            headers
                .iter()
                .zip(rec.iter())
                .map(|(h, v)| (h.to_string(), v.to_string()))
                .collect()
        })
        .collect()
}

fn num(s: &str) -> Option<f64> {
    (!s.is_empty()).then(|| s.parse::<f64>().unwrap())
}

#[test]
fn per_image_counts_match_numpy() {
    let dir = tempfile::tempdir().unwrap();
    let ours = dir.path().join("per_image.csv");
    score(&[
        "--metrics",
        "jaccard",
        "--per-image",
        ours.to_str().unwrap(),
    ]);
    let ours = read_csv(&ours);
    let golden = read_csv(&root().join("fixtures/umd-mini/expected/per_image.csv"));
    assert_eq!(ours.len(), golden.len());
    assert_eq!(ours.len(), 20 * 8);
    for (o, g) in ours.iter().zip(&golden) {
        assert_eq!(o["image"], g["image"]);
        let id: usize = g["class"].parse().unwrap();
        assert_eq!(o["class"], UMD[id]);
        for k in ["tp", "fp", "fn", "tn"] {
            assert_eq!(o[k], g[k], "{} {} {k}", o["image"], o["class"]);
        }
        // Both sides divide the same integers: correctly rounded, so equal.
        assert_eq!(
            num(&o["iou"]),
            num(&g["iou"]),
            "{} {}",
            o["image"],
            o["class"]
        );
    }
}

fn opt(v: &Value) -> Option<f64> {
    v.as_f64()
}

#[test]
fn dataset_summary_matches_numpy() {
    let dir = tempfile::tempdir().unwrap();
    let json_path = dir.path().join("summary.json");
    let stdout = score(&[
        "--metrics",
        "jaccard",
        "--json",
        json_path.to_str().unwrap(),
        "--format",
        "json",
    ]);
    let ours: Value = serde_json::from_str(&std::fs::read_to_string(&json_path).unwrap()).unwrap();
    let printed: Value = serde_json::from_str(&stdout).unwrap();
    assert_eq!(ours, printed, "--format json prints the --json document");
    let golden: Value = serde_json::from_str(
        &std::fs::read_to_string(root().join("fixtures/umd-mini/expected/summary.json")).unwrap(),
    )
    .unwrap();
    assert_eq!(ours["images"], golden["images"]);
    assert_eq!(opt(&ours["pixel_accuracy"]), opt(&golden["pixel_accuracy"]));
    for (o, g) in ours["classes"]
        .as_array()
        .unwrap()
        .iter()
        .zip(golden["classes"].as_array().unwrap())
    {
        assert_eq!(o["id"], g["id"]);
        assert_eq!(o["name"], g["name"]);
        for k in ["tp", "fp", "fn", "tn"] {
            assert_eq!(o[k], g[k], "class {} {k}", g["id"]);
        }
        for k in ["jaccard", "precision", "recall", "dice"] {
            assert_eq!(opt(&o[k]), opt(&g[k]), "class {} {k}", g["id"]);
            assert_eq!(o[k].is_null(), g[k].is_null(), "class {} {k}", g["id"]);
        }
    }
    for k in ["jaccard", "precision", "recall", "dice"] {
        let (a, b) = (
            opt(&ours["mean"][k]).unwrap(),
            opt(&golden["mean"][k]).unwrap(),
        );
        // Means of 5-6 values: summation order may differ in the last bit.
        assert!((a - b).abs() <= 1e-15, "mean {k}: {a} vs {b}");
    }
    // The schema names the issue asks for.
    assert!(ours["affmetrics_version"].is_string());
    assert!(ours["config"].is_object());
}

#[test]
fn legacy_layout_matches_cell_for_cell() {
    let dir = tempfile::tempdir().unwrap();
    let legacy = dir.path().join("legacy.csv");
    score(&[
        "--metrics",
        "jaccard",
        "--per-image-legacy",
        legacy.to_str().unwrap(),
    ]);
    let ours = std::fs::read_to_string(&legacy).unwrap();
    let golden =
        std::fs::read_to_string(root().join("fixtures/umd-mini/expected/legacy.csv")).unwrap();
    assert_eq!(
        ours.lines().collect::<Vec<_>>(),
        golden.lines().collect::<Vec<_>>()
    );
}

#[test]
fn outputs_are_identical_for_any_thread_count() {
    let dir = tempfile::tempdir().unwrap();
    let mut outputs = Vec::new();
    for jobs in ["1", "2", "3"] {
        let pi = dir.path().join(format!("pi{jobs}.csv"));
        let lg = dir.path().join(format!("lg{jobs}.csv"));
        let js = dir.path().join(format!("s{jobs}.json"));
        let stdout = score(&[
            "--jobs",
            jobs,
            "--per-image",
            pi.to_str().unwrap(),
            "--per-image-legacy",
            lg.to_str().unwrap(),
            "--json",
            js.to_str().unwrap(),
        ]);
        let js_text = std::fs::read_to_string(&js).unwrap();
        outputs.push((
            stdout,
            std::fs::read(&pi).unwrap(),
            std::fs::read(&lg).unwrap(),
            js_text,
        ));
    }
    assert_eq!(outputs[0], outputs[1]);
    assert_eq!(outputs[0], outputs[2]);
}

#[test]
fn table_shows_undefined_as_na_and_hides_background() {
    let table = score(&["--metrics", "jaccard"]);
    let support = table.lines().find(|l| l.contains("support")).unwrap();
    assert_eq!(support.matches("n/a").count(), 4, "{support}");
    assert!(!table.contains(" background "), "{table}");
    assert!(table.contains("20 images"));
    let mean = table
        .lines()
        .find(|l| l.trim_start().starts_with("mean"))
        .unwrap();
    assert!(mean.contains("40.86"), "{mean}");
    let with_bg = score(&["--metrics", "jaccard", "--show-background"]);
    assert!(with_bg.contains(" background "));
    let md = score(&["--metrics", "jaccard", "--format", "markdown"]);
    assert!(md.starts_with("| id | class | J | P | R | Dice |"), "{md}");
    assert!(md.contains("| **mean** |"));
    let csv_out = score(&["--metrics", "jaccard", "--format", "csv"]);
    let mut r = csv::Reader::from_reader(csv_out.as_bytes());
    let rows: Vec<_> = r.records().map(|r| r.unwrap()).collect();
    assert_eq!(rows.len(), 9);
    assert_eq!(&rows[6][1], "support");
    assert_eq!(&rows[6][2], "", "undefined is an empty cell");
}

/// Weighted F-beta of every image and class against the independent SciPy
/// implementation (scripts/golden_fbeta.py), within 1e-9.
#[test]
fn per_image_fbeta_matches_scipy() {
    let dir = tempfile::tempdir().unwrap();
    let ours = dir.path().join("per_image.csv");
    score(&["--per-image", ours.to_str().unwrap()]);
    let ours = read_csv(&ours);
    let golden = read_csv(&root().join("fixtures/umd-mini/expected/fbeta_per_image.csv"));
    let mut checked = 0;
    for o in &ours {
        let id = UMD
            .iter()
            .position(|n| *n == o["class"])
            .unwrap()
            .to_string();
        let g = golden
            .iter()
            .find(|g| g["image"] == o["image"] && g["class"] == id);
        match g {
            None => {
                // Absent from the annotation: undefined, so empty.
                assert_eq!(o["fwb"], "", "{} {}", o["image"], o["class"]);
                let annotated: u64 =
                    o["tp"].parse::<u64>().unwrap() + o["fn"].parse::<u64>().unwrap();
                assert_eq!(annotated, 0);
            }
            Some(g) => {
                for k in ["tpw", "fpw", "fnw", "fwb"] {
                    let (a, b) = (num(&o[k]).unwrap(), num(&g[k]).unwrap());
                    assert!(
                        (a - b).abs() <= 1e-9,
                        "{} {} {k}: {a} vs {b}",
                        o["image"],
                        o["class"]
                    );
                }
                checked += 1;
            }
        }
    }
    assert_eq!(checked, golden.len());
}

#[test]
fn dataset_fbeta_matches_scipy() {
    let stdout = score(&["--format", "json"]);
    let ours: Value = serde_json::from_str(&stdout).unwrap();
    let golden: Value = serde_json::from_str(
        &std::fs::read_to_string(root().join("fixtures/umd-mini/expected/fbeta_summary.json"))
            .unwrap(),
    )
    .unwrap();
    for (o, g) in ours["classes"]
        .as_array()
        .unwrap()
        .iter()
        .zip(golden["classes"].as_array().unwrap())
    {
        assert_eq!(o["fwb_images"], g["images"], "class {}", g["id"]);
        match (opt(&o["fwb"]), opt(&g["fwb"])) {
            (Some(a), Some(b)) => assert!((a - b).abs() <= 1e-9, "class {}: {a} vs {b}", g["id"]),
            (a, b) => assert_eq!(a, b, "class {}", g["id"]),
        }
    }
    let (a, b) = (
        opt(&ours["mean"]["fwb"]).unwrap(),
        opt(&golden["mean"]["fwb"]).unwrap(),
    );
    assert!((a - b).abs() <= 1e-9, "mean: {a} vs {b}");
}

#[test]
fn legacy_layout_with_fbeta_matches_numpy_and_scipy() {
    let dir = tempfile::tempdir().unwrap();
    let legacy = dir.path().join("legacy.csv");
    score(&["--per-image-legacy", legacy.to_str().unwrap()]);
    let ours = std::fs::read_to_string(&legacy).unwrap();
    let jaccard_only =
        std::fs::read_to_string(root().join("fixtures/umd-mini/expected/legacy.csv")).unwrap();
    let golden = read_csv(&root().join("fixtures/umd-mini/expected/fbeta_per_image.csv"));
    for (o, j) in ours.lines().zip(jaccard_only.lines()).skip(1) {
        let (o, j): (Vec<&str>, Vec<&str>) = (o.split(',').collect(), j.split(',').collect());
        assert_eq!(o[0], j[0]);
        let key = golden
            .iter()
            .map(|g| g["image"].clone())
            .find(|k| k.ends_with(o[0].trim_end_matches(".png")))
            .unwrap_or_default();
        for c in 0..8 {
            // Counts and IoU exactly as the Jaccard-only golden file.
            assert_eq!(o[1 + 9 * c..6 + 9 * c], j[1 + 9 * c..6 + 9 * c]);
            let g = golden
                .iter()
                .find(|g| g["image"] == key && g["class"] == c.to_string());
            let w = &o[6 + 9 * c..10 + 9 * c];
            match g {
                None => assert_eq!(w, ["-1.0"; 4], "{} class {c}", o[0]),
                Some(g) => {
                    for (cell, k) in w.iter().zip(["tpw", "fpw", "fnw", "fwb"]) {
                        let (a, b) = (cell.parse::<f64>().unwrap(), num(&g[k]).unwrap());
                        assert!((a - b).abs() <= 1e-9, "{} class {c} {k}", o[0]);
                    }
                }
            }
        }
    }
}
