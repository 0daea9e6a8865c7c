//! `--group-by` against the independent NumPy block bootstrap of
//! `scripts/golden_block_bootstrap.py` on `fixtures/sequences` (12 sequences
//! of 8 near-duplicate frames): the block-bootstrap intervals, the paired
//! block bootstrap and the group-wise permutation test agree with NumPy
//! within Monte-Carlo error (bands and tolerances derived from N = 20,000
//! resamples; `fixtures/sequences/README.md`), and the group-level interval
//! is wider, and the p-value of B − A larger, than at the frame level.

use std::path::PathBuf;

use serde_json::Value;

use crate::common::{affmetrics, root};

const NAMES: [&str; 3] = ["background", "object", "hand"];
const METRICS: [&str; 5] = ["jaccard", "precision", "recall", "dice", "fwb"];

fn fixture(p: &str) -> PathBuf {
    root().join("fixtures/sequences").join(p)
}

fn expected(name: &str) -> Value {
    let text = std::fs::read_to_string(fixture(&format!("expected/{name}"))).unwrap();
    serde_json::from_str(&text).unwrap()
}

/// A number written by the script (a string holding Python's `repr`), or null.
fn opt(v: &Value) -> Option<f64> {
    match v {
        Value::Null => None,
        Value::String(s) => Some(s.parse().unwrap()),
        other => other.as_f64(),
    }
}

fn num(v: &Value) -> f64 {
    opt(v).unwrap()
}

fn json_of(args: &[&str]) -> Value {
    let out = affmetrics().args(args).output().unwrap();
    assert!(
        out.status.success(),
        "{args:?}: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    serde_json::from_slice(&out.stdout).unwrap()
}

/// The point estimate: exact for the count-based measures, within 1e-12 for
/// F-beta (NumPy's kernel is another implementation).
fn check_value(what: &str, metric: &str, got: Option<f64>, want: Option<f64>) {
    match (got, want) {
        (Some(g), Some(w)) if metric == "fwb" => {
            assert!((g - w).abs() <= 1e-12, "{what}: {g} vs NumPy {w}")
        }
        _ => assert_eq!(got, want, "{what}: point estimate"),
    }
}

/// Checks an interval `[lo, hi]` (or none) against a NumPy entry with its
/// bands; returns the width.
fn check_interval(what: &str, got: Option<(f64, f64)>, want: &Value) -> Option<f64> {
    match (got, want["lo"].is_null()) {
        (None, true) => None,
        (Some((lo, hi)), false) => {
            let band = |k: &str| (num(&want[k][0]), num(&want[k][1]));
            let ((l0, l1), (h0, h1)) = (band("lo_band"), band("hi_band"));
            assert!(
                l0 <= lo && lo <= l1,
                "{what}: lower end {lo} outside NumPy's band [{l0}, {l1}]"
            );
            assert!(
                h0 <= hi && hi <= h1,
                "{what}: upper end {hi} outside NumPy's band [{h0}, {h1}]"
            );
            Some(hi - lo)
        }
        (got, _) => panic!("{what}: interval {got:?}, NumPy {want}"),
    }
}

/// The summary entry of `name` (a class or `mean`) in a `score --json` document.
fn entry<'a>(doc: &'a Value, name: &str) -> &'a Value {
    if name == "mean" {
        return &doc["mean"];
    }
    doc["classes"]
        .as_array()
        .unwrap()
        .iter()
        .find(|c| c["name"] == name)
        .unwrap()
}

fn score_json(pred: &str, extra: &[&str]) -> Value {
    let (p, g) = (fixture(pred), fixture("gt"));
    let mut args = vec![
        "score",
        p.to_str().unwrap(),
        g.to_str().unwrap(),
        "--class-names",
        "background,object,hand",
        "--bootstrap",
        "20000",
        "--seed",
        "3",
        "--json",
        "-",
        "-q",
    ];
    args.extend(extra);
    json_of(&args)
}

/// Checks every class and measure of a `score --json` document against a
/// NumPy bootstrap file; returns the widths of the mean J and F^w_β intervals.
fn check_score(doc: &Value, want: &Value) -> [f64; 2] {
    let mut widths = [0.0; 2];
    let mut intervals = 0;
    for name in NAMES.iter().copied().chain(["mean"]) {
        for m in METRICS {
            let what = format!("{name} {m}");
            let e = entry(doc, name);
            let w = &want["values"][name][m];
            check_value(&what, m, e[m].as_f64(), opt(&w["value"]));
            let ci = e.get(format!("{m}_ci")).map(|v| {
                let v = v.as_array().unwrap();
                (v[0].as_f64().unwrap(), v[1].as_f64().unwrap())
            });
            if let Some(width) = check_interval(&what, ci, w) {
                intervals += 1;
                match (name, m) {
                    ("mean", "jaccard") => widths[0] = width,
                    ("mean", "fwb") => widths[1] = width,
                    _ => {}
                }
            }
        }
    }
    assert!(intervals >= 18, "{intervals}");
    widths
}

#[test]
fn block_bootstrap_agrees_with_numpy_and_is_wider_than_by_frame() {
    let grouped = score_json("pred_a", &["--group-by", "dir:1"]);
    let boot = &grouped["bootstrap"];
    assert_eq!(boot["resampling_unit"], "group (dir:1)", "{boot}");
    assert_eq!(boot["groups"], 12, "{boot}");
    assert_eq!(grouped["images"], 96);
    let by_group = check_score(&grouped, &expected("block_bootstrap_a.json"));

    let frames = score_json("pred_a", &[]);
    assert!(frames["bootstrap"].get("resampling_unit").is_none());
    let by_frame = check_score(&frames, &expected("frame_bootstrap_a.json"));
    // NumPy: 0.111 against 0.038 (J), 0.082 against 0.029 (F-beta).
    for (g, f) in by_group.iter().zip(&by_frame) {
        assert!(*g > 2.0 * f, "group width {g}, frame width {f}");
    }
}

/// Writes `score --per-image` of `pred` (a model of the fixture) to
/// `dir/pred.csv` and returns its path.
pub(crate) fn per_image_csv(dir: &std::path::Path, pred: &str) -> PathBuf {
    let out = dir.join(format!("{pred}.csv"));
    let (p, g) = (fixture(pred), fixture("gt"));
    let status = affmetrics()
        .args([
            "score",
            p.to_str().unwrap(),
            g.to_str().unwrap(),
            "--class-names",
            "background,object,hand",
            "--per-image",
            out.to_str().unwrap(),
            "-q",
        ])
        .output()
        .unwrap();
    assert!(status.status.success());
    out
}

/// Mean J's and mean F^w_β's (p_bootstrap, p_permutation) after checking
/// every difference of a `significance --json` document against NumPy.
fn check_paired(doc: &Value, want: &Value) -> Vec<(f64, f64)> {
    let r = &doc["comparisons"][0]["result"];
    let mut out = Vec::new();
    let mut checked = 0;
    for name in NAMES.iter().copied().chain(["mean"]) {
        let e = if name == "mean" {
            &r["mean"]
        } else {
            r["classes"]
                .as_array()
                .unwrap()
                .iter()
                .find(|c| c["name"] == name)
                .map(|c| &c["metrics"])
                .unwrap()
        };
        for m in METRICS {
            let (d, w) = (&e[m], &want["values"][name][m]);
            let what = format!("{name} {m}");
            check_value(&what, m, d["a"]["value"].as_f64(), opt(&w["a"]));
            check_value(&what, m, d["b"]["value"].as_f64(), opt(&w["b"]));
            let ci = d["diff"]["ci"]
                .as_array()
                .map(|v| (v[0].as_f64().unwrap(), v[1].as_f64().unwrap()));
            check_interval(&what, ci, &w["diff"]);
            let mut ps = Vec::new();
            for key in ["p_bootstrap", "p_permutation"] {
                match (d[key].as_f64(), opt(&w[key])) {
                    (None, None) => {}
                    (Some(g), Some(x)) => {
                        let tol = num(&w[format!("{key}_tol")]);
                        assert!((g - x).abs() <= tol, "{what}: {key} {g}, NumPy {x} ± {tol}");
                        checked += 1;
                        ps.push(g);
                    }
                    other => panic!("{what}: {key} {other:?}"),
                }
            }
            if name == "mean" && (m == "jaccard" || m == "fwb") {
                out.push((ps[0], ps[1]));
            }
        }
    }
    assert!(checked >= 30, "{checked}");
    out
}

#[test]
fn paired_block_tests_agree_with_numpy_and_are_less_significant_than_by_frame() {
    let dir = tempfile::tempdir().unwrap();
    let spec = |pred: &str| format!("{pred}={}", per_image_csv(dir.path(), pred).display());
    let (a, b) = (spec("pred_a"), spec("pred_b"));
    let args = |extra: &[&str]| {
        let mut v = vec![
            "significance",
            "--run",
            &a,
            "--run",
            &b,
            "--bootstrap",
            "20000",
            "--permutation",
            "20000",
            "--seed",
            "9",
            "--metrics",
            "jaccard,precision,recall,dice,fwb",
            "--json",
            "-",
            "-q",
        ]
        .into_iter()
        .map(String::from)
        .collect::<Vec<_>>();
        v.extend(extra.iter().map(|s| s.to_string()));
        v
    };
    let run = |extra: &[&str]| {
        let v = args(extra);
        json_of(&v.iter().map(String::as_str).collect::<Vec<_>>())
    };
    let grouped = run(&["--group-by", "dir:1"]);
    assert_eq!(grouped["resampling_unit"], "group (dir:1)");
    assert_eq!(grouped["groups"], 12);
    assert_eq!(grouped["comparisons"][0]["result"]["groups"], 12);
    let by_group = check_paired(&grouped, &expected("block_paired.json"));
    let frames = run(&[]);
    assert!(frames.get("resampling_unit").is_none());
    let by_frame = check_paired(&frames, &expected("frame_paired.json"));
    // NumPy, mean J: p 0.0013 / 0.00095 by frame, 0.25 / 0.26 by group.
    let (g, f) = (by_group[0], by_frame[0]);
    assert!(f.0 < 0.01 && f.1 < 0.01, "by frame {f:?}");
    assert!(g.0 > 0.1 && g.1 > 0.1, "by group {g:?}");
    for (g, f) in by_group.iter().zip(&by_frame) {
        assert!(g.0 > f.0 && g.1 > f.1, "by group {g:?}, by frame {f:?}");
    }
}
