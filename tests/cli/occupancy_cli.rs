//! `affmetrics occupancy` and `BoxStats` against NumPy values
//! (fixtures/rescale/expected, from `scripts/golden_rescale.py`).

use std::fs;
use std::path::PathBuf;

use assert_cmd::Command;
use predicates::prelude::*;

use affmetrics::{BoxStats, occupancy::Whiskers};

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

fn gt() -> PathBuf {
    root().join("fixtures/umd-mini/gt")
}

fn bin() -> Command {
    Command::cargo_bin("affmetrics").unwrap()
}

fn close(a: f64, b: f64) -> bool {
    (a - b).abs() <= 1e-12 * b.abs().max(1.0)
}

#[test]
fn box_stats_match_numpy_percentile() {
    let text = fs::read_to_string(root().join("fixtures/rescale/expected/boxstats.json")).unwrap();
    let doc: serde_json::Value = serde_json::from_str(&text).unwrap();
    let cases = doc["cases"].as_array().unwrap();
    assert_eq!(cases.len(), 30);
    for case in cases {
        // Numbers are stored as strings: Rust's `str::parse` rounds exactly.
        let floats = |v: &serde_json::Value| -> Vec<f64> {
            v.as_array()
                .unwrap()
                .iter()
                .map(|x| x.as_str().unwrap().parse().unwrap())
                .collect()
        };
        let (values, pct, tukey) = (
            floats(&case["values"]),
            floats(&case["percentiles"]),
            floats(&case["tukey"]),
        );
        let s = BoxStats::from_values(&values).unwrap();
        assert_eq!(s.n, values.len());
        // Bit-identical to numpy.percentile (linear, type 7).
        assert_eq!(vec![s.min, s.q1, s.median, s.q3, s.max], pct, "{values:?}");
        assert_eq!(s.whiskers(Whiskers::Tukey), (tukey[0], tukey[1]));
        assert_eq!(s.whiskers(Whiskers::MinMax), (pct[0], pct[4]));
        let mean: f64 = case["mean"].as_str().unwrap().parse().unwrap();
        assert!(close(s.mean, mean), "mean {} vs numpy {mean}", s.mean);
    }
}

/// `set,image,occupancy` rows of the golden file for the `original` set.
fn golden_original() -> Vec<(String, String)> {
    let text = fs::read_to_string(root().join("fixtures/rescale/expected/umd-mini/occupancy.csv"))
        .unwrap();
    text.lines()
        .skip(1)
        .filter_map(|l| {
            let f: Vec<&str> = l.split(',').collect();
            (f[0] == "original").then(|| (f[1].to_string(), f[2].to_string()))
        })
        .collect()
}

#[test]
fn per_image_csv_and_summary_match_numpy() {
    let tmp = tempfile::tempdir().unwrap();
    let per_image = tmp.path().join("occ.csv");
    let out = bin()
        .arg("occupancy")
        .arg(gt())
        .args(["--format", "csv", "--per-image"])
        .arg(&per_image)
        .assert()
        .success()
        .get_output()
        .stdout
        .clone();
    let text = fs::read_to_string(&per_image).unwrap();
    // `--per-image -`: the same CSV on stdout, in place of the summary.
    let printed = bin()
        .arg("occupancy")
        .arg(gt())
        .args(["--format", "csv", "--per-image", "-"])
        .assert()
        .success()
        .get_output()
        .stdout
        .clone();
    assert_eq!(String::from_utf8(printed).unwrap(), text);
    let mut lines = text.lines();
    assert_eq!(lines.next(), Some("image,occupancy"));
    let rows: Vec<(String, String)> = lines
        .map(|l| {
            let (a, b) = l.split_once(',').unwrap();
            (a.to_string(), b.to_string())
        })
        .collect();
    assert_eq!(rows, golden_original());

    let summary =
        fs::read_to_string(root().join("fixtures/rescale/expected/umd-mini/occupancy_summary.csv"))
            .unwrap();
    let want: Vec<&str> = summary.lines().nth(1).unwrap().split(',').collect();
    let stdout = String::from_utf8(out).unwrap();
    let mut lines = stdout.lines();
    assert_eq!(lines.next(), Some("set,n,min,q1,median,q3,max,mean"));
    let got: Vec<&str> = lines.next().unwrap().split(',').collect();
    assert_eq!(got[1..7], want[1..7]);
    assert!(close(got[7].parse().unwrap(), want[7].parse().unwrap()));
}

#[test]
fn json_object_classes_and_pgfplots() {
    let tmp = tempfile::tempdir().unwrap();
    let pgf = tmp.path().join("box.dat");
    let out = bin()
        .arg("occupancy")
        .arg(gt())
        .args([
            "--object-classes",
            "1,2",
            "--format",
            "json",
            "--whiskers",
            "tukey",
        ])
        .arg("--pgfplots")
        .arg(&pgf)
        .assert()
        .success()
        .get_output()
        .stdout
        .clone();
    let doc: serde_json::Value = serde_json::from_slice(&out).unwrap();
    let set = &doc["sets"][0];
    assert_eq!(set["n"], 20);
    assert_eq!(doc["object_classes"], "classes 1,2");
    assert_eq!(set["whiskers"]["rule"], "tukey");
    let median = set["median"].as_f64().unwrap();
    // grasp + cut is less than every non-background class.
    let all = golden_original();
    let mut v: Vec<f64> = all.iter().map(|(_, x)| x.parse().unwrap()).collect();
    v.sort_by(f64::total_cmp);
    assert!(median < BoxStats::from_values(&v).unwrap().median);
    let table = fs::read_to_string(&pgf).unwrap();
    let lines: Vec<&str> = table.lines().collect();
    assert_eq!(lines.len(), 2);
    assert_eq!(lines[0], "lw uw lq uq med");
    let cols: Vec<f64> = lines[1].split(' ').map(|x| x.parse().unwrap()).collect();
    assert_eq!(cols[0], set["whiskers"]["low"].as_f64().unwrap());
    assert_eq!(cols[1], set["whiskers"]["high"].as_f64().unwrap());
    assert_eq!(cols[4], median);
}

#[test]
fn table_is_the_default() {
    bin()
        .arg("occupancy")
        .arg(gt())
        .assert()
        .success()
        .stdout(predicate::str::contains("median").and(predicate::str::contains("20")));
}

#[test]
fn bad_inputs_name_the_file() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path().join("gt");
    fs::create_dir_all(&dir).unwrap();
    fs::copy(
        gt().join("hammer_01/hammer_01_00000001.png"),
        dir.join("ok.png"),
    )
    .unwrap();
    fs::write(dir.join("broken.png"), b"\x89PNG\r\n\x1a\nnot really").unwrap();
    bin()
        .arg("occupancy")
        .arg(&dir)
        .assert()
        .code(1)
        .stderr(predicate::str::contains("broken.png"));
    bin()
        .arg("occupancy")
        .arg(tmp.path().join("nowhere"))
        .assert()
        .code(2)
        .stderr(predicate::str::contains("nowhere"));
    bin()
        .arg("occupancy")
        .arg(gt())
        .arg("--per-image")
        .arg(tmp.path().join("no/such/dir/occ.csv"))
        .assert()
        .code(2)
        .stderr(predicate::str::contains("does not exist"));
    bin()
        .arg("occupancy")
        .arg(gt())
        .args(["--object-classes", "1,x"])
        .assert()
        .code(2);
    bin()
        .arg("occupancy")
        .arg(gt())
        .args(["--background", "bg"])
        .assert()
        .code(2)
        .stderr(predicate::str::contains("--background"));
}
