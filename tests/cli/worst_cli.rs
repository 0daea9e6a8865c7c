//! `score --worst K` and `aggregate --worst K` against the plain-Python
//! ranking of the NumPy golden per-image values
//! (fixtures/umd-mini/expected/worst_k3.json, scripts/golden_worst.py).

use predicates::prelude::*;
use serde_json::Value;

use crate::common::{affmetrics, root};

fn umd() -> std::path::PathBuf {
    root().join("fixtures/umd-mini")
}

/// The `worst` object of `score --worst K` on the fixture.
pub fn score_worst(k: &str, extra: &[&str]) -> Value {
    let out = affmetrics()
        .arg("score")
        .arg(umd().join("pred"))
        .arg(umd().join("gt"))
        .args(["--preset", "umd", "--worst", k, "--json", "-", "-q"])
        .args(extra)
        .assert()
        .success()
        .get_output()
        .stdout
        .clone();
    let doc: Value = serde_json::from_slice(&out).unwrap();
    doc["worst"].clone()
}

/// Keys, candidates and counts exactly; values to 1e-12 (the overall mean
/// is summed in another order).
fn assert_same_worst(ours: &Value, golden: &Value) {
    assert_eq!(ours["k"], golden["k"]);
    for metric in ["jaccard", "fwb"] {
        let (a, b) = (
            ours[metric].as_array().unwrap(),
            golden[metric].as_array().unwrap(),
        );
        assert_eq!(a.len(), b.len(), "{metric}");
        for (la, lb) in a.iter().zip(b) {
            for field in ["class", "id", "candidates"] {
                assert_eq!(la[field], lb[field], "{metric} {}", lb["class"]);
            }
            let (ia, ib) = (
                la["images"].as_array().unwrap(),
                lb["images"].as_array().unwrap(),
            );
            assert_eq!(ia.len(), ib.len(), "{metric} {}", lb["class"]);
            for (x, y) in ia.iter().zip(ib) {
                for field in ["key", "tp", "fp", "fn"] {
                    assert_eq!(x[field], y[field], "{metric} {}: {x} vs {y}", lb["class"]);
                }
                let (vx, vy) = (x["value"].as_f64().unwrap(), y["value"].as_f64().unwrap());
                assert!(
                    (vx - vy).abs() < 1e-12,
                    "{metric} {}: {vx} vs {vy}",
                    lb["class"]
                );
            }
        }
    }
}

fn golden() -> Value {
    let text =
        std::fs::read_to_string(umd().join("expected/worst_k3.json")).expect("golden worst lists");
    serde_json::from_str(&text).unwrap()
}

#[test]
fn score_worst_matches_the_python_ranking_of_the_numpy_values() {
    assert_same_worst(&score_worst("3", &[]), &golden());
}

#[test]
fn score_worst_does_not_depend_on_the_thread_count() {
    assert_eq!(
        score_worst("3", &["--jobs", "1"]),
        score_worst("3", &["--jobs", "2"])
    );
}

#[test]
fn aggregate_worst_from_a_per_image_file_equals_score() {
    let dir = tempfile::tempdir().unwrap();
    let pi = dir.path().join("pi.csv");
    affmetrics()
        .arg("score")
        .arg(umd().join("pred"))
        .arg(umd().join("gt"))
        .args(["--preset", "umd", "-q", "--per-image"])
        .arg(&pi)
        .assert()
        .success();
    let out = affmetrics()
        .arg("aggregate")
        .arg(&pi)
        .args(["--worst", "3", "--json", "-", "-q"])
        .assert()
        .success()
        .get_output()
        .stdout
        .clone();
    let doc: Value = serde_json::from_slice(&out).unwrap();
    assert_same_worst(&doc["worst"], &golden());
}

#[test]
fn worst_is_printed_after_the_table_with_counts() {
    let out = affmetrics()
        .arg("score")
        .arg(umd().join("pred"))
        .arg(umd().join("gt"))
        .args([
            "--preset",
            "umd",
            "--worst",
            "1",
            "-q",
            "--metrics",
            "jaccard",
        ])
        .assert()
        .success()
        .get_output()
        .stdout
        .clone();
    let text = String::from_utf8(out).unwrap();
    let (table, worst) = text.split_once("worst 1 image(s) by per-image J").unwrap();
    assert!(table.contains("grasp"), "{table}");
    assert!(
        !text.contains("F-beta (%), among"),
        "F-beta was not computed"
    );
    // pound is never predicted: its worst image has tp 0 and fn > 0.
    assert!(
        worst.contains(
            "pound (6 images)\n    hammer_01/hammer_01_00000001    0.00  tp 0 fp 0 fn 763"
        ),
        "{worst}"
    );
    assert!(worst.contains("support (0 images)\n    none"), "{worst}");
}

#[test]
fn worst_refuses_zero_and_absurd_k_before_reading() {
    for k in ["0", "100001", "-3", "many"] {
        affmetrics()
            .args(["score", "missing_pred/", "missing_gt/", "--preset", "umd"])
            .arg(format!("--worst={k}"))
            .assert()
            .code(2)
            .stderr(predicate::str::contains("--worst"));
    }
    affmetrics()
        .arg("score")
        .arg(umd().join("pred"))
        .arg(umd().join("gt"))
        .args(["--preset", "umd", "--worst", "2", "--metrics", "none"])
        .assert()
        .code(2)
        .stderr(predicate::str::contains("needs --metrics"));
}

#[test]
fn a_key_with_a_line_break_stays_on_its_line_of_the_worst_list() {
    let d = tempfile::tempdir().unwrap();
    for side in ["pred", "gt"] {
        let last = if side == "gt" { 1 } else { 0 };
        crate::common::write_gray(
            &d.path().join(side).join("a\nb\tc.png"),
            &[vec![0, 1], vec![1, last]],
        );
    }
    let out = affmetrics()
        .arg("score")
        .arg(d.path().join("pred"))
        .arg(d.path().join("gt"))
        .args(["--classes", "2", "--worst", "1", "-q"])
        .assert()
        .success()
        .get_output()
        .stdout
        .clone();
    let text = String::from_utf8(out).unwrap();
    // Every line of the list is its own: the key is shown escaped.
    assert!(text.contains("    a\\nb\\tc  "), "{text}");
    assert!(!text.lines().any(|l| l.starts_with('b')), "{text}");
}
