//! `score`/`aggregate` with `--bootstrap` and `--occupancy-bins`.

use crate::common::{affmetrics, root};
use serde_json::Value;

fn fixture(sub: &str) -> String {
    root()
        .join("fixtures/umd-mini")
        .join(sub)
        .display()
        .to_string()
}

fn score(extra: &[&str]) -> String {
    let out = affmetrics()
        .args([
            "score",
            &fixture("pred"),
            &fixture("gt"),
            "--preset",
            "umd",
            "-q",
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

#[test]
fn bootstrap_intervals_are_deterministic_and_shared_by_aggregate() {
    let d = tempfile::tempdir().unwrap();
    let pi = d.path().join("pi.csv");
    let a = score(&[
        "--bootstrap",
        "400",
        "--seed",
        "7",
        "--format",
        "json",
        "--jobs",
        "1",
        "--per-image",
        pi.to_str().unwrap(),
    ]);
    let b = score(&[
        "--bootstrap",
        "400",
        "--seed",
        "7",
        "--format",
        "json",
        "--jobs",
        "2",
    ]);
    let c = score(&["--bootstrap", "400", "--seed", "8", "--format", "json"]);
    let (ja, jb, jc): (Value, Value, Value) = (
        serde_json::from_str(&a).unwrap(),
        serde_json::from_str(&b).unwrap(),
        serde_json::from_str(&c).unwrap(),
    );
    assert_eq!(ja["classes"], jb["classes"], "thread count changes nothing");
    assert_ne!(ja["classes"], jc["classes"], "the seed matters");
    assert_eq!(ja["bootstrap"]["resamples"], 400);
    for cl in ja["classes"].as_array().unwrap() {
        for m in ["jaccard", "precision", "recall", "dice", "fwb"] {
            let ci = &cl[format!("{m}_ci")];
            if cl[m].is_null() {
                assert!(
                    ci.is_null(),
                    "{} {m}: undefined value, no interval",
                    cl["name"]
                );
            } else {
                let (lo, hi) = (ci[0].as_f64().unwrap(), ci[1].as_f64().unwrap());
                assert!(
                    0.0 <= lo && lo <= hi && hi <= 1.0,
                    "{} {m}: {lo} {hi}",
                    cl["name"]
                );
            }
        }
    }
    assert!(ja["mean"]["jaccard_ci"].is_array());
    // Point estimates are untouched by the bootstrap.
    let plain: Value = serde_json::from_str(&score(&["--format", "json"])).unwrap();
    assert_eq!(ja["mean"]["jaccard"], plain["mean"]["jaccard"]);
    // aggregate resamples the same images the same way.
    let out = affmetrics()
        .args([
            "aggregate",
            "-q",
            pi.to_str().unwrap(),
            "--bootstrap",
            "400",
            "--seed",
            "7",
            "--format",
            "json",
        ])
        .output()
        .unwrap();
    let agg: Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(agg["classes"], ja["classes"]);
    // The table shows value [lo, hi].
    let table = score(&["--bootstrap", "200"]);
    let grasp = table
        .lines()
        .find(|l| l.contains("grasp") && !l.contains("wrap"))
        .unwrap();
    assert!(grasp.contains("53.20 ["), "{grasp}");
}

#[test]
fn occupancy_bins_partition_the_images() {
    let d = tempfile::tempdir().unwrap();
    let bins_csv = d.path().join("bins.csv");
    let json = score(&[
        "--occupancy-bins",
        "0,2,5,10,100",
        "--bins-csv",
        bins_csv.to_str().unwrap(),
        "--format",
        "json",
    ]);
    let j: Value = serde_json::from_str(&json).unwrap();
    let bins = j["occupancy_bins"]["bins"].as_array().unwrap();
    let total: u64 = bins.iter().map(|b| b["images"].as_u64().unwrap()).sum();
    assert_eq!(total, 20);
    assert!(
        j["occupancy_bins"]["outside"]
            .as_array()
            .unwrap()
            .is_empty()
    );
    // Cross-check one bin against `occupancy --per-image` + `aggregate` of
    // the same images.
    let occ = d.path().join("occ.csv");
    affmetrics()
        .args([
            "occupancy",
            &fixture("gt"),
            "-q",
            "--per-image",
            occ.to_str().unwrap(),
        ])
        .assert()
        .success();
    let pi = d.path().join("pi.csv");
    score(&["--per-image", pi.to_str().unwrap()]);
    let occ_text = std::fs::read_to_string(&occ).unwrap();
    let in_bin: Vec<String> = occ_text
        .lines()
        .skip(1)
        .filter_map(|l| {
            let (name, v) = l.split_once(',')?;
            let v: f64 = v.parse().ok()?;
            (5.0..10.0)
                .contains(&v)
                .then(|| name.trim_end_matches(".png").to_string())
        })
        .collect();
    let bin = bins.iter().find(|b| b["lo"] == 5.0).unwrap();
    assert_eq!(bin["images"].as_u64().unwrap() as usize, in_bin.len());
    let pi_text = std::fs::read_to_string(&pi).unwrap();
    let mut subset: Vec<&str> = vec![pi_text.lines().next().unwrap()];
    subset.extend(
        pi_text
            .lines()
            .skip(1)
            .filter(|l| in_bin.iter().any(|k| l.starts_with(&format!("{k},")))),
    );
    let sub = d.path().join("sub.csv");
    std::fs::write(&sub, subset.join("\n") + "\n").unwrap();
    let out = affmetrics()
        .args(["aggregate", "-q", sub.to_str().unwrap(), "--format", "json"])
        .output()
        .unwrap();
    let agg: Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(bin["mean"]["jaccard"], agg["mean"]["jaccard"]);
    assert_eq!(bin["mean"]["fwb"], agg["mean"]["fwb"]);
    let csv = std::fs::read_to_string(&bins_csv).unwrap();
    assert!(csv.starts_with("bin_lo,bin_hi,images,class,"));
    assert_eq!(csv.lines().count(), 1 + 4 * 9);
    let table = score(&["--occupancy-bins", "0,2,5,10,100"]);
    assert!(table.contains("by annotation occupancy:"), "{table}");
    assert!(table.contains("[10, 100]"), "{table}");
}

#[test]
fn bad_statistics_arguments_are_usage_errors() {
    let base = ["score", "x", "y", "--classes", "3"];
    for extra in [
        vec!["--bootstrap", "1"],
        vec!["--bootstrap", "100", "--ci", "1.5"],
        vec!["--occupancy-bins", "5,2"],
        vec!["--occupancy-bins", "0,a"],
        vec!["--bins-csv", "b.csv"],
        vec!["--occupancy-bins", "0,100", "--object-classes", "9"],
    ] {
        affmetrics().args(base).args(&extra).assert().code(2);
    }
}

#[test]
fn csv_output_carries_the_bootstrap_intervals_of_the_json() {
    let args = ["--bootstrap", "200", "--seed", "4", "--format"];
    let json: Value = serde_json::from_str(&score(&[&args[..], &["json"]].concat())).unwrap();
    let csv = score(&[&args[..], &["csv"]].concat());
    let mut rows = csv::Reader::from_reader(csv.as_bytes());
    let header = rows.headers().unwrap().clone();
    let col = |n: &str| header.iter().position(|h| h == n).unwrap();
    let records: Vec<csv::StringRecord> = rows.records().map(Result::unwrap).collect();
    // Row 1 is class 1 (grasp); the last row is the mean.
    for (row, doc) in [
        (&records[1], &json["classes"][1]),
        (records.last().unwrap(), &json["mean"]),
    ] {
        for m in ["jaccard", "precision", "recall", "dice", "fwb"] {
            let ci = &doc[format!("{m}_ci")];
            let (lo, hi) = (&row[col(&format!("{m}_lo"))], &row[col(&format!("{m}_hi"))]);
            if ci.is_null() {
                assert_eq!((lo, hi), ("", ""), "{m}: no interval, empty cells");
            } else {
                assert_eq!(
                    lo.parse::<f64>().unwrap(),
                    ci[0].as_f64().unwrap(),
                    "{m} lo"
                );
                assert_eq!(
                    hi.parse::<f64>().unwrap(),
                    ci[1].as_f64().unwrap(),
                    "{m} hi"
                );
            }
        }
    }
    // Without the bootstrap the columns are not there.
    assert!(
        !score(&["--format", "csv"])
            .lines()
            .next()
            .unwrap()
            .contains("_lo")
    );
}

#[test]
fn progress_is_plain_lines_when_stderr_is_not_a_terminal() {
    let run = |quiet: bool| {
        let mut c = affmetrics();
        c.args(["score", &fixture("pred"), &fixture("gt"), "--preset", "umd"])
            .env("AFFMETRICS_PROGRESS_SECS", "0");
        if quiet {
            c.arg("--quiet");
        }
        let out = c.output().unwrap();
        assert!(out.status.success());
        String::from_utf8(out.stderr).unwrap()
    };
    let err = run(false);
    // The start line always; later lines as the work goes (timing-dependent).
    assert!(err.lines().any(|l| l == "scoring: 0/20"), "{err}");
    for l in err
        .lines()
        .filter(|l| l.starts_with("scoring: ") && l != &"scoring: 0/20")
    {
        assert!(l.contains("/20 (") && l.contains("/s, eta "), "{l}");
    }
    assert!(!run(true).contains("scoring"), "--quiet silences progress");
}
