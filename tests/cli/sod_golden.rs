//! `affmetrics sod` against PySODMetrics' own numbers on fixtures/sod
//! (scripts/golden_sod.py): every measure, per image and over the set, and
//! the mean curves, to 1e-12.

use serde_json::Value;

use crate::common::{affmetrics, root};

const TOL: f64 = 1e-12;

fn golden(name: &str) -> Value {
    let text = std::fs::read_to_string(root().join("fixtures/sod").join(name)).unwrap();
    serde_json::from_str(&text).unwrap()
}

fn close(what: &str, ours: f64, theirs: f64) {
    assert!(
        (ours - theirs).abs() <= TOL,
        "{what}: affmetrics {ours} vs PySODMetrics {theirs}"
    );
}

/// Runs `sod` on the fixtures with `extra` options: the JSON document, the
/// per-image CSV rows and the curve CSV rows.
fn run(extra: &[&str]) -> (Value, Vec<Vec<String>>, Vec<Vec<f64>>) {
    let dir = tempfile::tempdir().unwrap();
    let (per_image, curves) = (
        dir.path().join("per_image.csv"),
        dir.path().join("curves.csv"),
    );
    let fixtures = root().join("fixtures/sod");
    let out = affmetrics()
        .arg("sod")
        .arg(fixtures.join("pred"))
        .arg(fixtures.join("gt"))
        .args(["--format", "json", "-q", "--per-image"])
        .arg(&per_image)
        .arg("--curves")
        .arg(&curves)
        .args(extra)
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let doc: Value = serde_json::from_slice(&out.stdout).unwrap();
    let rows = |p: &std::path::Path| -> Vec<Vec<String>> {
        std::fs::read_to_string(p)
            .unwrap()
            .lines()
            .skip(1)
            .map(|l| l.split(',').map(str::to_string).collect())
            .collect()
    };
    let curve_rows = rows(&curves)
        .into_iter()
        .map(|r| r.iter().map(|v| v.parse().unwrap()).collect())
        .collect();
    (doc, rows(&per_image), curve_rows)
}

fn check_against(name: &str, extra: &[&str]) {
    let g = golden(name);
    let (doc, per_image, curves) = run(extra);
    let s = &g["summary"];
    for key in ["mae", "smeasure", "wfmeasure"] {
        close(key, doc[key].as_f64().unwrap(), s[key].as_f64().unwrap());
    }
    for measure in ["fmeasure", "emeasure"] {
        for key in ["adaptive", "mean", "max"] {
            let what = format!("{measure}.{key}");
            close(
                &what,
                doc[measure][key].as_f64().unwrap(),
                s[measure][key].as_f64().unwrap(),
            );
        }
    }
    let images = g["images"].as_array().unwrap();
    assert_eq!(doc["images"].as_u64(), Some(images.len() as u64));
    assert_eq!(per_image.len(), images.len());
    for (row, img) in per_image.iter().zip(images) {
        assert_eq!(row[0], img["key"].as_str().unwrap());
        // An empty wfm cell (empty annotation) is PySOD's 0.
        let cell = |i: usize| match row[i].as_str() {
            "" if i == 3 => 0.0,
            v => v.parse::<f64>().unwrap(),
        };
        for (i, key) in [
            (1, "mae"),
            (2, "sm"),
            (3, "wfm"),
            (4, "fm_adaptive"),
            (7, "em_adaptive"),
        ] {
            close(
                &format!("{} {key}", row[0]),
                cell(i),
                img[key].as_f64().unwrap(),
            );
        }
    }
    assert_eq!(curves.len(), 256);
    for (t, row) in curves.iter().enumerate() {
        assert_eq!(row[0], t as f64);
        for (i, key) in [
            (1, "precision"),
            (2, "recall"),
            (3, "fmeasure"),
            (4, "emeasure"),
        ] {
            close(
                &format!("{key}[{t}]"),
                row[i],
                g["curves"][key][t].as_f64().unwrap(),
            );
        }
    }
}

#[test]
fn sod_equals_pysodmetrics_on_the_fixtures() {
    check_against("golden.json", &[]);
}

#[test]
fn sod_no_normalize_equals_pysodmetrics_normalize_false() {
    check_against("golden_no_normalize.json", &["--no-normalize"]);
}

#[test]
fn sod_json_has_exactly_the_documented_keys() {
    let (doc, _, _) = run(&[]);
    let mut keys: Vec<&str> = doc
        .as_object()
        .unwrap()
        .keys()
        .map(String::as_str)
        .collect();
    keys.sort_unstable();
    assert_eq!(
        keys,
        [
            "config",
            "emeasure",
            "fmeasure",
            "images",
            "input_sha256",
            "mae",
            "smeasure",
            "wfmeasure"
        ]
    );
    for m in ["fmeasure", "emeasure"] {
        let mut k: Vec<&str> = doc[m]
            .as_object()
            .unwrap()
            .keys()
            .map(String::as_str)
            .collect();
        k.sort_unstable();
        assert_eq!(k, ["adaptive", "max", "mean"]);
    }
}

#[test]
fn sod_fixtures_cover_the_special_cases() {
    // The golden set holds the cases the docs promise: PySOD's rules on
    // them are what the other tests hold us to.
    let g = golden("golden.json");
    let img = |k: &str| {
        g["images"]
            .as_array()
            .unwrap()
            .iter()
            .find(|i| i["key"] == k)
            .unwrap()
            .clone()
    };
    assert_eq!(img("empty_gt_8bit")["wfm"].as_f64(), Some(0.0));
    assert_eq!(img("constant_8bit")["fm_adaptive"].as_f64(), Some(0.0));
    for k in [
        "black_8bit",
        "full_gt_8bit",
        "soft_16bit",
        "float32_npy",
        "float64_npy",
        "constant_npy",
    ] {
        assert!(img(k)["mae"].is_f64(), "{k}");
    }
}
