//! `affmetrics significance` on the fixture runs: outputs, exit codes and
//! error messages.

use crate::common::{affmetrics, root};
use predicates::prelude::*;

fn run(name: &str, file: &str) -> String {
    format!(
        "{name}={}",
        root().join("fixtures/stats").join(file).display()
    )
}

fn ok(args: &[&str]) -> String {
    let out = affmetrics().args(args).output().unwrap();
    assert!(
        out.status.success(),
        "{args:?}: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    String::from_utf8(out.stdout).unwrap()
}

#[test]
fn marks_the_significant_differences() {
    let (a, w) = (run("A", "umd_a.csv"), run("worse", "umd_worse.csv"));
    let text = ok(&[
        "significance",
        "--run",
        &a,
        "--run",
        &w,
        "--metrics",
        "jaccard",
        "--permutation",
        "2000",
        "-q",
    ]);
    let mean = text.lines().find(|l| l.starts_with("mean")).unwrap();
    assert!(mean.trim_end().ends_with('*'), "{text}");
    assert!(mean.contains("40.86") && mean.contains("22.41"), "{mean}");
    let scoop = text.lines().find(|l| l.starts_with("scoop")).unwrap();
    assert!(!scoop.contains('*') && scoop.contains(" 1.00 "), "{scoop}");
    assert!(text.contains("worse vs A"), "{text}");
    assert!(
        text.contains(
            "after Holm's correction for the 7 tests of this table (p adj), is below 0.05"
        ),
        "{text}"
    );

    // Identical runs: nothing is significant, every p-value is 1.
    let same = ok(&[
        "significance",
        "--run",
        &a,
        "--run",
        &run("again", "umd_a.csv"),
        "--permutation",
        "500",
        "-q",
    ]);
    let rows: Vec<&str> = same.lines().filter(|l| l.contains('[')).collect();
    assert!(rows.len() > 10, "{same}");
    for l in rows {
        assert!(!l.trim_end().ends_with('*'), "{l}");
        // p = 1 in three significant digits, for both tests and adjusted.
        assert!(l.matches(" 1.00").count() == 3, "{l}");
    }
}

#[test]
fn json_and_csv_carry_the_same_numbers_and_jobs_do_not_matter() {
    let (a, b) = (run("A", "umd_a.csv"), run("B", "umd_b.csv"));
    let base = [
        "significance",
        "--run",
        &a,
        "--run",
        &b,
        "--seed",
        "5",
        "-q",
    ];
    let json = |jobs: &str| {
        let mut args = base.to_vec();
        args.extend(["--format", "json", "--jobs", jobs]);
        ok(&args)
    };
    let one = json("1");
    assert_eq!(one, json("2"));
    let doc: serde_json::Value = serde_json::from_str(&one).unwrap();
    let r = &doc["comparisons"][0]["result"];
    // Printed as given (1 − 0.95), not as 0.050000000000000044.
    assert!(
        one.contains("\"alpha\":0.05,") || one.contains("\"alpha\": 0.05,"),
        "{one}"
    );
    let grasp = &r["classes"][1]["metrics"]["jaccard"];
    assert_eq!(r["classes"][1]["name"], "grasp");
    let ci = grasp["diff"]["ci"].as_array().unwrap();
    assert_eq!(ci.len(), 2);
    let mut args = base.to_vec();
    args.extend(["--format", "csv", "--metrics", "jaccard"]);
    let csv = ok(&args);
    let mut lines = csv.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    assert_eq!(&header[..4], ["a", "b", "class", "metric"]);
    let row: Vec<&str> = lines
        .find(|l| l.contains(",grasp,"))
        .unwrap()
        .split(',')
        .collect();
    let col = |name: &str| header.iter().position(|h| *h == name).unwrap();
    let p: f64 = row[col("p_bootstrap")].parse().unwrap();
    assert_eq!(p, grasp["p_bootstrap"].as_f64().unwrap());
    let lo: f64 = row[col("diff_lo")].parse().unwrap();
    assert!((lo - ci[0].as_f64().unwrap()).abs() < 1e-15);
}

#[test]
fn usage_errors_exit_2() {
    let (a, b) = (run("A", "umd_a.csv"), run("B", "umd_b.csv"));
    for (args, msg) in [
        (vec!["--run", a.as_str()], "at least two runs"),
        (vec!["--run", &a, "--run", &b, "--ci", "1.5"], "--ci 1.5"),
        (
            vec!["--run", &a, "--run", &b, "--bootstrap", "0"],
            "--permutation",
        ),
        (
            vec!["--run", &a, "--run", &b, "--metrics", "accuracy"],
            "invalid value 'accuracy' for '--metrics",
        ),
        (vec!["--run", &a, "--run", "no-equals-sign"], "NAME=PATH"),
        (vec!["--run", &a, "--run", &a], "given twice"),
    ] {
        let mut full = vec!["significance"];
        full.extend(args);
        affmetrics()
            .args(&full)
            .assert()
            .code(2)
            .stderr(predicate::str::contains(msg));
    }
}

#[test]
fn data_errors_exit_1_and_name_the_file() {
    let a = run("A", "umd_a.csv");
    let missing = "B=/nonexistent/run_b.csv";
    affmetrics()
        .args(["significance", "--run", &a, "--run", missing])
        .assert()
        .code(2)
        .stderr(predicate::str::contains("/nonexistent/run_b.csv"));
    // Different image sets: both files and the differing keys are named.
    let d = tempfile::tempdir().unwrap();
    let src = std::fs::read_to_string(root().join("fixtures/stats/umd_b.csv")).unwrap();
    let cut: String = src
        .lines()
        .filter(|l| !l.starts_with("mug_02/mug_02_00000007,"))
        .map(|l| format!("{l}\n"))
        .collect();
    let short = d.path().join("short.csv");
    std::fs::write(&short, cut).unwrap();
    affmetrics()
        .args(["significance", "--run", &a, "--run"])
        .arg(format!("B={}", short.display()))
        .assert()
        .code(1)
        .stderr(
            predicate::str::contains("short.csv")
                .and(predicate::str::contains("umd_a.csv"))
                .and(predicate::str::contains(
                    "only in A: \"mug_02/mug_02_00000007\"",
                )),
        );
    // A measure the file lacks.
    let jaccard_only: String = src
        .lines()
        .map(|l| {
            let cells: Vec<&str> = l.split(',').collect();
            format!("{}\n", cells[..7].join(","))
        })
        .collect();
    let j = d.path().join("jaccard_only.csv");
    std::fs::write(&j, jaccard_only).unwrap();
    affmetrics()
        .args(["significance", "--run", &a, "--metrics", "fwb", "--run"])
        .arg(format!("B={}", j.display()))
        .assert()
        .code(1)
        .stderr(
            predicate::str::contains("jaccard_only.csv")
                .and(predicate::str::contains("no fwb values")),
        );
    // Without --metrics, only the measures both files hold are compared.
    let text = affmetrics()
        .args(["significance", "-q", "--run", &a, "--run"])
        .arg(format!("B={}", j.display()))
        .output()
        .unwrap();
    assert!(text.status.success());
    let text = String::from_utf8(text.stdout).unwrap();
    assert!(!text.contains("Fwb") && text.contains(" J "), "{text}");
}

/// The deciding p-value of a difference in the JSON: the largest computed.
fn deciding(d: &serde_json::Value) -> Option<f64> {
    ["p_bootstrap", "p_permutation"]
        .iter()
        .filter_map(|k| d[*k].as_f64())
        .reduce(f64::max)
}

/// Every shown difference of the document (classes but the background, and
/// the mean), in order, with the measures given.
fn shown_differences<'v>(
    doc: &'v serde_json::Value,
    metrics: &[&str],
) -> Vec<&'v serde_json::Value> {
    let mut out = Vec::new();
    for c in doc["comparisons"].as_array().unwrap() {
        let r = &c["result"];
        for class in r["classes"].as_array().unwrap() {
            if class["background"] == true {
                continue;
            }
            out.extend(metrics.iter().map(|m| &class["metrics"][*m]));
        }
        out.extend(metrics.iter().map(|m| &r["mean"][*m]));
    }
    out
}

#[test]
fn holm_is_the_default_and_removes_the_stars_chance_explains() {
    let (a, b) = (run("A", "umd_a.csv"), run("B", "umd_b.csv"));
    let base = ["significance", "--run", &a, "--run", &b, "-q"];
    let with = |extra: &[&str]| {
        let mut v = base.to_vec();
        v.extend(extra);
        ok(&v)
    };
    // Uncorrected, wrap-grasp's J (p = 0.024) is starred; among the 25 tests
    // of the table Holm's correction lifts it to 0.529: no star.
    let line = |text: &str| {
        text.lines()
            .skip_while(|l| !l.starts_with("wrap-grasp"))
            .find(|l| l.trim_start().starts_with("J "))
            .unwrap()
            .to_string()
    };
    let none = with(&["--correction", "none"]);
    assert!(line(&none).trim_end().ends_with('*'), "{none}");
    assert!(none.contains("no correction for their number"), "{none}");
    let holm = with(&[]);
    assert!(!line(&holm).trim_end().ends_with('*'), "{holm}");
    assert!(line(&holm).contains("0.529"), "{holm}");
    assert!(holm.contains("p adj"), "{holm}");

    // The JSON: the family and, per shown difference, the adjusted p-value
    // equal to the library's adjustment of the deciding p-values (which
    // tests/cli/stats_golden.rs holds against statsmodels).
    let metrics = ["precision", "recall", "jaccard", "fwb"];
    for (method, correction) in [
        ("holm", affmetrics::stats::Correction::Holm),
        ("bonferroni", affmetrics::stats::Correction::Bonferroni),
        ("none", affmetrics::stats::Correction::None),
    ] {
        let json = with(&["--format", "json", "--correction", method]);
        let doc: serde_json::Value = serde_json::from_str(&json).unwrap();
        assert_eq!(doc["correction"], method);
        let diffs = shown_differences(&doc, &metrics);
        let raw: Vec<Option<f64>> = diffs.iter().map(|d| deciding(d)).collect();
        let tests = raw.iter().flatten().count();
        assert_eq!(doc["tests"].as_u64(), Some(tests as u64));
        assert_eq!(tests, 25);
        let want = affmetrics::stats::adjust_p_values(&raw, correction);
        for (d, w) in diffs.iter().zip(&want) {
            assert_eq!(d["p_adjusted"].as_f64(), *w, "{method}: {d}");
        }
        // The background is not shown, so it is not a test.
        let bg = &doc["comparisons"][0]["result"]["classes"][0]["metrics"]["jaccard"];
        assert!(bg.get("p_adjusted").is_none(), "{bg}");
    }

    // CSV: p_adjusted after p_permutation, the correction after the level;
    // `significant` follows the adjusted value.
    let csv = with(&["--format", "csv", "--metrics", "jaccard"]);
    let mut lines = csv.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    let col = |name: &str| header.iter().position(|h| *h == name).unwrap();
    assert_eq!(col("p_adjusted"), col("p_permutation") + 1);
    assert_eq!(col("correction"), col("level") + 1);
    for l in lines {
        let cells: Vec<&str> = l.split(',').collect();
        assert_eq!(cells[col("correction")], "holm");
        if let Ok(p) = cells[col("p_adjusted")].parse::<f64>() {
            assert_eq!(cells[col("significant")], (p < 0.05).to_string(), "{l}");
        }
    }
}

#[test]
fn a_bad_correction_is_a_usage_error() {
    let (a, b) = (run("A", "umd_a.csv"), run("B", "umd_b.csv"));
    affmetrics()
        .args([
            "significance",
            "--run",
            &a,
            "--run",
            &b,
            "--correction",
            "sidak",
        ])
        .assert()
        .code(2)
        .stderr(predicate::str::contains("holm"));
}
