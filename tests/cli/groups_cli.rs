//! `--group-by` on the command line: what each output says about the
//! resampling unit, the errors (exit codes, the key named, no partial
//! outputs), and determinism across thread counts.

use std::path::Path;

use predicates::prelude::*;

use crate::common::{affmetrics, root, write_gray};
use crate::groups_golden::per_image_csv;

fn fixture(p: &str) -> String {
    root()
        .join("fixtures/sequences")
        .join(p)
        .display()
        .to_string()
}

fn ok(args: &[&str]) -> (String, String) {
    let out = affmetrics().args(args).output().unwrap();
    assert!(
        out.status.success(),
        "{args:?}: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    (
        String::from_utf8(out.stdout).unwrap(),
        String::from_utf8(out.stderr).unwrap(),
    )
}

/// `score` on the sequence fixture (model A) with `extra` options.
fn score(extra: &[&str]) -> String {
    let (p, g) = (fixture("pred_a"), fixture("gt"));
    let mut args = vec!["score", &p, &g, "--classes", "3", "-q"];
    args.extend(extra);
    ok(&args).0
}

/// A dataset whose pairs have the given keys (2×2 masks, a little noise).
fn dataset(keys: &[&str]) -> tempfile::TempDir {
    let dir = tempfile::tempdir().unwrap();
    for (i, k) in keys.iter().enumerate() {
        let v = (i % 2) as u8;
        write_gray(
            &dir.path().join(format!("gt/{k}.png")),
            &[vec![0, 1], vec![1, 1]],
        );
        write_gray(
            &dir.path().join(format!("pred/{k}.png")),
            &[vec![v, 1], vec![1, 0]],
        );
    }
    dir
}

fn score_in(dir: &Path, extra: &[&str]) -> assert_cmd::assert::Assert {
    let (p, g) = (dir.join("pred"), dir.join("gt"));
    let mut args = vec![
        "score".to_string(),
        p.display().to_string(),
        g.display().to_string(),
        "--classes".into(),
        "2".into(),
        "--bootstrap".into(),
        "200".into(),
    ];
    args.extend(extra.iter().map(|s| s.to_string()));
    affmetrics().args(&args).assert()
}

/// The header ends with `after` then `,resampling_unit,groups`, every row
/// with `,group (dir:1),12`.
fn assert_unit_columns(csv: &str, after: &str) {
    let mut lines = csv.lines();
    let header = lines.next().unwrap();
    assert!(
        header.ends_with(&format!("{after},resampling_unit,groups")),
        "{header}"
    );
    assert!(lines.all(|l| l.ends_with(",group (dir:1),12")), "{csv}");
}

#[test]
fn every_output_names_the_unit_and_the_group_count() {
    let base = ["--bootstrap", "500", "--group-by", "dir:1"];
    let table = score(&base);
    assert!(
        table.contains("intervals resample 12 groups (dir:1) of images"),
        "{table}"
    );
    let mut md = base.to_vec();
    md.extend(["--format", "markdown"]);
    assert!(score(&md).contains("intervals resample 12 groups (dir:1) of images"));
    let mut csv = base.to_vec();
    csv.extend(["--format", "csv"]);
    assert_unit_columns(&score(&csv), ",fwb_hi");
    // Without --group-by nothing changes: no unit in any output.
    let plain = score(&["--bootstrap", "500", "--format", "csv"]);
    assert!(!plain.contains("resampling_unit") && !plain.contains("group ("));
    assert!(!score(&["--bootstrap", "500"]).contains("intervals resample"));
}

#[test]
fn a_regex_naming_the_same_groups_gives_the_same_intervals() {
    let by_dir = score(&["--bootstrap", "300", "--group-by", "dir:1", "--json", "-"]);
    let by_re = score(&[
        "--bootstrap",
        "300",
        "--group-by",
        "regex:^(seq[0-9]+)/",
        "--json",
        "-",
    ]);
    let strip = |s: &str| {
        let mut v: serde_json::Value = serde_json::from_str(s).unwrap();
        v["bootstrap"]["resampling_unit"].take()
    };
    assert_eq!(strip(&by_dir), "group (dir:1)");
    assert_eq!(strip(&by_re), "group (regex:^(seq[0-9]+)/)");
    let ci = |s: &str| {
        let v: serde_json::Value = serde_json::from_str(s).unwrap();
        (v["classes"].clone(), v["mean"].clone())
    };
    assert_eq!(ci(&by_dir), ci(&by_re));
    // Grouping frame by frame is the image-level bootstrap.
    let per_frame = score(&[
        "--bootstrap",
        "300",
        "--group-by",
        "regex:^(.*)$",
        "--json",
        "-",
    ]);
    let plain = score(&["--bootstrap", "300", "--json", "-"]);
    assert_eq!(ci(&per_frame), ci(&plain));
}

#[test]
fn identical_whatever_the_thread_count() {
    let run = |jobs: &str| {
        score(&[
            "--bootstrap",
            "1000",
            "--group-by",
            "dir:1",
            "--json",
            "-",
            "--jobs",
            jobs,
        ])
    };
    assert_eq!(run("1"), run("2"));
    let dir = tempfile::tempdir().unwrap();
    let csv = |pred: &str| format!("{pred}={}", per_image_csv(dir.path(), pred).display());
    let (a, b) = (csv("pred_a"), csv("pred_b"));
    let sig = |jobs: &str| {
        ok(&[
            "significance",
            "--run",
            &a,
            "--run",
            &b,
            "--permutation",
            "1000",
            "--group-by",
            "dir:1",
            "--json",
            "-",
            "--jobs",
            jobs,
        ])
        .0
    };
    assert_eq!(sig("1"), sig("2"));
}

#[test]
fn significance_and_compare_report_the_groups() {
    let dir = tempfile::tempdir().unwrap();
    let (a, b) = (
        per_image_csv(dir.path(), "pred_a"),
        per_image_csv(dir.path(), "pred_b"),
    );
    let ra = format!("A={}", a.display());
    let rb = format!("B={}", b.display());
    let sig = |extra: &[&str]| {
        let mut v = vec!["significance", "--run", &ra, "--run", &rb, "--group-by"];
        v.extend(extra);
        ok(&v)
    };
    let (text, _) = sig(&["dir:1", "--bootstrap", "500", "--permutation", "500"]);
    assert!(
        text.contains("96 images paired by key; resampling 12 groups (dir:1) of images;"),
        "{text}"
    );
    let (csv_out, _) = sig(&["dir:1", "--bootstrap", "500", "--format", "csv"]);
    assert_unit_columns(&csv_out, ",images,level,correction");

    // compare --paired: each tested cell records the unit; the legend says it.
    let ca = format!("A:seq={}", a.display());
    let cb = format!("B:seq={}", b.display());
    let cmp = |extra: &[&str]| {
        let mut v = vec![
            "compare",
            "--run",
            &ca,
            "--run",
            &cb,
            "--paired",
            "--bootstrap",
            "500",
            "-q",
        ];
        v.extend(extra);
        ok(&v).0
    };
    let json: serde_json::Value =
        serde_json::from_str(&cmp(&["--group-by", "dir:1", "--json", "-"])).unwrap();
    let tests: Vec<&serde_json::Value> = json["comparison"]["groups"][0]["rows"]
        .as_array()
        .unwrap()
        .iter()
        .flat_map(|r| r["cells"].as_array().unwrap())
        .filter_map(|c| c.get("paired"))
        .collect();
    assert!(!tests.is_empty(), "{json}");
    for t in tests {
        assert_eq!(t["resampling_unit"], "group (dir:1)", "{t}");
        assert_eq!(t["groups"], 12, "{t}");
    }
    let table = cmp(&["--group-by", "dir:1"]);
    assert!(
        table.contains("(paired test over 12 groups (dir:1) of images; Holm's correction over the 4 tested best cells)")
            || table.contains("paired tests over 12 groups (dir:1) of images: no best"),
        "{table}"
    );
    let plain: serde_json::Value = serde_json::from_str(&cmp(&["--json", "-"])).unwrap();
    assert!(!plain.to_string().contains("resampling_unit"));
}

#[test]
fn malformed_specs_are_usage_errors() {
    let dir = dataset(&["s1/a", "s2/b"]);
    for (spec, msg) in [
        ("dir:0", "directories count from 1"),
        ("dir:two", "not a directory number"),
        ("dir:99999999999999999999999", "not a directory number"),
        ("seq", "expected dir:N"),
        ("regex:seq[0-9]+", "no capture group"),
        ("regex:(seq", "not a valid pattern"),
    ] {
        score_in(dir.path(), &["--group-by", spec])
            .code(2)
            .stderr(predicate::str::contains(msg));
    }
    let long = format!("regex:({})", "a".repeat(2000));
    score_in(dir.path(), &["--group-by", &long])
        .code(2)
        .stderr(predicate::str::contains("at most 1000"));
    // Nothing resampled: --group-by alone is refused, not ignored.
    let (p, g) = (dir.path().join("pred"), dir.path().join("gt"));
    affmetrics()
        .args(["score", p.to_str().unwrap(), g.to_str().unwrap()])
        .args(["--classes", "2", "--group-by", "dir:1"])
        .assert()
        .code(2)
        .stderr(predicate::str::contains("add --bootstrap N"));
}

#[test]
fn keys_without_a_group_are_data_errors_naming_the_key_with_no_output() {
    let dir = dataset(&["s1/a", "s1/b", "flat"]);
    let json = dir.path().join("out.json");
    let per_image = dir.path().join("per_image.csv");
    let j = json.to_str().unwrap();
    let pi = per_image.to_str().unwrap();
    score_in(
        dir.path(),
        &["--group-by", "dir:1", "--json", j, "--per-image", pi],
    )
    .code(1)
    .stderr(predicate::str::contains(
        "--group-by dir:1: image \"flat\" has no directory",
    ));
    score_in(dir.path(), &["--group-by", "dir:2", "--json", j])
        .code(1)
        .stderr(predicate::str::contains("image \"flat\" has no directory"));
    score_in(dir.path(), &["--group-by", "regex:^(s[0-9])/", "--json", j])
        .code(1)
        .stderr(predicate::str::contains(
            "image \"flat\" does not match the pattern \"^(s[0-9])/\"",
        ));
    assert!(!json.exists() && !per_image.exists());
    let deep = dataset(&["s1/a", "s2/b"]);
    score_in(deep.path(), &["--group-by", "dir:2"])
        .code(1)
        .stderr(predicate::str::contains("\"s1/a\" has only 1 directory"));
}

#[test]
fn one_group_is_refused_and_few_groups_warn() {
    let one = dataset(&["s1/a", "s1/b", "s1/c"]);
    score_in(one.path(), &["--group-by", "dir:1"])
        .code(1)
        .stderr(predicate::str::contains(
            "3 image(s) in 1 group(s) (\"s1\"): resampling groups needs at least 2",
        ));
    let few = dataset(&["s1/a", "s1/b", "s2/a", "s3/a"]);
    score_in(few.path(), &["--group-by", "dir:1"])
        .success()
        .stderr(predicate::str::contains("only 3 groups (group (dir:1))"));
    score_in(few.path(), &["--group-by", "dir:1", "-q"])
        .success()
        .stderr(predicate::str::is_empty());
}

#[test]
fn aggregate_resamples_the_same_groups_as_score() {
    let dir = tempfile::tempdir().unwrap();
    let csv = dir.path().join("a.csv");
    let grouped = ["--bootstrap", "400", "--seed", "4", "--group-by", "dir:1"];
    let mut args = grouped.to_vec();
    let c = csv.to_str().unwrap();
    args.extend(["--per-image", c, "--format", "csv"]);
    let from_score = score(&args);
    let mut agg = vec!["aggregate", c, "--classes", "3", "-q", "--format", "csv"];
    agg.extend(grouped);
    assert_eq!(ok(&agg).0, from_score);
    // compare without --paired: --group-by would do nothing.
    let run = format!("A={c}");
    affmetrics()
        .args(["compare", "--run", &run, "--group-by", "dir:1"])
        .assert()
        .code(2)
        .stderr(predicate::str::contains("add --paired"));
}
