//! `--confusion`: the full matrix from `score` and `merge`, checked against
//! the independent golden counts and across shards; `-` as standard output
//! for every output flag of `score`.

use crate::common::{affmetrics, root};

fn fixture(sub: &str) -> String {
    root()
        .join("fixtures/umd-mini")
        .join(sub)
        .display()
        .to_string()
}

fn score(extra: &[&str]) -> std::process::Output {
    let (p, g) = (fixture("pred"), fixture("gt"));
    let mut a = vec![
        "score",
        "--quiet",
        "--preset",
        "umd",
        p.as_str(),
        g.as_str(),
    ];
    a.extend_from_slice(extra);
    affmetrics().args(&a).output().unwrap()
}

fn ok(out: std::process::Output) -> String {
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    String::from_utf8(out.stdout).unwrap()
}

/// The matrix CSV as rows of integers (header and row names checked).
fn parse_counts(csv: &str, names: &[String]) -> Vec<Vec<u64>> {
    let mut lines = csv.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    assert_eq!(header[0], "gt\\pred");
    assert_eq!(
        header[1..],
        names.iter().map(String::as_str).collect::<Vec<_>>()[..]
    );
    lines
        .enumerate()
        .map(|(i, l)| {
            let cells: Vec<&str> = l.split(',').collect();
            assert_eq!(cells[0], names[i]);
            cells[1..].iter().map(|c| c.parse().unwrap()).collect()
        })
        .collect()
}

#[test]
fn matrix_agrees_with_the_golden_counts() {
    let golden: serde_json::Value = serde_json::from_str(
        &std::fs::read_to_string(root().join("fixtures/umd-mini/expected/summary.json")).unwrap(),
    )
    .unwrap();
    let classes = golden["classes"].as_array().unwrap();
    let names: Vec<String> = classes
        .iter()
        .map(|c| c["name"].as_str().unwrap().to_string())
        .collect();
    let m = parse_counts(&ok(score(&["--confusion", "-"])), &names);
    assert_eq!(m.len(), names.len());
    for (c, k) in classes.iter().enumerate() {
        let tp = m[c][c];
        let annotated: u64 = m[c].iter().sum();
        let predicted: u64 = m.iter().map(|r| r[c]).sum();
        assert_eq!(tp, k["tp"].as_u64().unwrap(), "class {c}");
        assert_eq!(annotated - tp, k["fn"].as_u64().unwrap(), "class {c}");
        assert_eq!(predicted - tp, k["fp"].as_u64().unwrap(), "class {c}");
    }
}

#[test]
fn files_by_extension_and_normalized_rows() {
    let d = tempfile::tempdir().unwrap();
    let csv = d.path().join("cm.csv");
    let json = d.path().join("cm.json");
    let table = ok(score(&["--confusion", csv.to_str().unwrap()]));
    // The file does not replace the table.
    assert!(table.contains("mean"), "{table}");
    ok(score(&[
        "--confusion",
        json.to_str().unwrap(),
        "--confusion-normalize",
        "gt",
    ]));
    let counts = std::fs::read_to_string(&csv).unwrap();
    assert_eq!(counts, ok(score(&["--confusion", "-"])));
    let v: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&json).unwrap()).unwrap();
    assert_eq!(v["normalize"], "gt");
    assert_eq!(v["rows"], v["columns"]);
    let summary: serde_json::Value = serde_json::from_str(&ok(score(&["--json", "-"]))).unwrap();
    for (c, row) in v["matrix"].as_array().unwrap().iter().enumerate() {
        let row: Vec<Option<f64>> = row.as_array().unwrap().iter().map(|x| x.as_f64()).collect();
        let recall = summary["classes"][c]["recall"].as_f64();
        match recall {
            // The diagonal of the gt-normalized matrix is the recall.
            Some(r) => {
                assert!((row[c].unwrap() - r).abs() < 1e-15, "class {c}");
                let s: f64 = row.iter().map(|x| x.unwrap()).sum();
                assert!((s - 1.0).abs() < 1e-12, "class {c} sums to {s}");
            }
            // A class never annotated: its row is undefined, not 0.
            None => assert!(row.iter().all(Option::is_none), "class {c}: {row:?}"),
        }
    }
}

/// Three shard states of the fixture written into `dir`: their paths.
fn shard_states(dir: &std::path::Path) -> Vec<String> {
    (1..=3)
        .map(|k| {
            let s = dir.join(format!("s{k}.json"));
            ok(score(&[
                "--shard",
                &format!("{k}/3"),
                "--save-state",
                s.to_str().unwrap(),
            ]));
            s.to_str().unwrap().to_string()
        })
        .collect()
}

#[test]
fn merged_shards_give_the_single_runs_matrix() {
    let d = tempfile::tempdir().unwrap();
    let states = shard_states(d.path());
    let mut a = vec!["merge", "--quiet", "--confusion", "-"];
    a.extend(states.iter().map(String::as_str));
    let merged = ok(affmetrics().args(&a).output().unwrap());
    assert_eq!(merged, ok(score(&["--confusion", "-"])));

    // A state whose matrix disagrees with its counts is refused.
    let text = std::fs::read_to_string(&states[0]).unwrap();
    let mut v: serde_json::Value = serde_json::from_str(&text).unwrap();
    let cells = v["accumulator"]["matrix"]["cells"].as_array_mut().unwrap();
    cells[1] = serde_json::json!(cells[1].as_u64().unwrap() + 1);
    std::fs::write(&states[0], v.to_string()).unwrap();
    let out = affmetrics().args(&a).output().unwrap();
    assert_eq!(out.status.code(), Some(1));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("s1.json") && err.contains("confusion matrix"),
        "{err}"
    );

    // A state without a matrix (as older versions wrote): merged without
    // --confusion, refused with it.
    let cells = v["accumulator"].as_object_mut().unwrap();
    cells.remove("matrix");
    std::fs::write(&states[0], v.to_string()).unwrap();
    let out = affmetrics().args(&a).output().unwrap();
    assert_eq!(out.status.code(), Some(1));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("not every state holds a confusion matrix"),
        "{err}"
    );
    let mut plain = vec!["merge", "--quiet"];
    plain.extend(states.iter().map(String::as_str));
    ok(affmetrics().args(&plain).output().unwrap());
}

#[test]
fn usage_errors_come_before_any_work() {
    let d = tempfile::tempdir().unwrap();
    let txt = d.path().join("cm.txt");
    for (args, needle) in [
        (vec!["--confusion", txt.to_str().unwrap()], ".csv or .json"),
        (
            vec!["--confusion", "-", "--metrics", "fwb"],
            "add jaccard to --metrics",
        ),
        (
            vec!["--confusion", "-", "--per-image", "-"],
            "both ask for standard output",
        ),
        (vec!["--confusion-normalize", "gt"], "--confusion"),
        (
            vec!["--average", "images", "--metrics", "fwb"],
            "add jaccard to --metrics",
        ),
    ] {
        let out = score(&args);
        assert_eq!(out.status.code(), Some(2), "{args:?}");
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(err.contains(needle), "{args:?}: {err}");
    }
    assert!(!txt.exists());
}

#[test]
fn every_score_output_flag_takes_a_dash() {
    let d = tempfile::tempdir().unwrap();
    let bins = ["--occupancy-bins", "0,5,100"];
    for flag in [
        "--per-image",
        "--per-image-legacy",
        "--bins-csv",
        "--save-state",
    ] {
        let file = d.path().join(format!("{}.out", &flag[2..]));
        let mut to_file = vec![flag, file.to_str().unwrap()];
        to_file.extend(bins);
        let table = ok(score(&to_file));
        let mut to_stdout = vec![flag, "-"];
        to_stdout.extend(bins);
        let printed = ok(score(&to_stdout));
        assert_eq!(printed, std::fs::read_to_string(&file).unwrap(), "{flag}");
        assert!(!printed.contains("by annotation occupancy"), "{flag}");
        assert!(table.contains("by annotation occupancy"), "{flag}");
        assert!(!d.path().join("-").exists());
    }
    // `--json -` with occupancy bins prints one JSON document, nothing after it.
    let mut a = vec!["--json", "-"];
    a.extend(bins);
    let text = ok(score(&a));
    serde_json::from_str::<serde_json::Value>(&text).unwrap();
}

#[test]
fn merged_shards_average_over_images_as_one_run() {
    let d = tempfile::tempdir().unwrap();
    let states = shard_states(d.path());
    let mut a = vec!["merge", "--quiet", "--average", "both", "--json", "-"];
    a.extend(states.iter().map(String::as_str));
    let merged: serde_json::Value =
        serde_json::from_str(&ok(affmetrics().args(&a).output().unwrap())).unwrap();
    let single: serde_json::Value =
        serde_json::from_str(&ok(score(&["--average", "both", "--json", "-"]))).unwrap();
    assert_eq!(merged["classes"], single["classes"]);
    assert_eq!(merged["mean"], single["mean"]);
    assert!(single["mean"]["mean_over_images"]["jaccard"].is_number());
    // Without --average the document has no image means (the state keeps them).
    let mut plain = vec!["merge", "--quiet", "--json", "-"];
    plain.extend(states.iter().map(String::as_str));
    let doc: serde_json::Value =
        serde_json::from_str(&ok(affmetrics().args(&plain).output().unwrap())).unwrap();
    assert!(doc["mean"].get("mean_over_images").is_none());
    // A per-image mean sum above its image count is refused by name.
    let mut v: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&states[1]).unwrap()).unwrap();
    let sums = &mut v["accumulator"]["image_means"]["jaccard"]["fwb_sum"];
    assert!(sums.is_array(), "{sums}");
    v["accumulator"]["image_means"]["jaccard"]["fwb_images"][1] = serde_json::json!(0);
    std::fs::write(&states[1], v.to_string()).unwrap();
    let out = affmetrics().args(&a).output().unwrap();
    assert_eq!(out.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&out.stderr).contains("s2.json"));
}
