//! `score` with no class option: the classes are inferred from the ids seen,
//! in the run's one pass, and give the numbers of the same classes named.

use std::path::Path;

use predicates::prelude::*;
use serde_json::Value;

use crate::common::{affmetrics, root, write_gray, write_png};

/// Runs `score` in `dir` with `args`; returns (stdout, stderr), asserting
/// success.
fn score_ok(dir: &Path, args: &[&str]) -> (String, String) {
    let out = affmetrics()
        .current_dir(dir)
        .arg("score")
        .args(args)
        .output()
        .unwrap();
    let stderr = String::from_utf8(out.stderr).unwrap();
    assert!(out.status.success(), "score {args:?} failed: {stderr}");
    (String::from_utf8(out.stdout).unwrap(), stderr)
}

fn read_json(path: &Path) -> Value {
    serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap()
}

/// The document without `config.classes_inferred`, after checking it is
/// `true`.
fn without_inferred_key(mut doc: Value) -> Value {
    let config = doc["config"].as_object_mut().unwrap();
    assert_eq!(config.remove("classes_inferred"), Some(Value::Bool(true)));
    doc
}

/// Three pairs, keys a < b < c; class 5 is only in the last one (annotated
/// and predicted), class 3 nowhere.
fn late_class_dataset() -> tempfile::TempDir {
    let d = tempfile::tempdir().unwrap();
    let p = d.path();
    write_gray(&p.join("gt/a.png"), &[vec![0, 1, 1], vec![2, 2, 0]]);
    write_gray(&p.join("pred/a.png"), &[vec![0, 1, 2], vec![2, 2, 1]]);
    write_gray(&p.join("gt/b.png"), &[vec![1, 1, 0], vec![0, 4, 4]]);
    write_gray(&p.join("pred/b.png"), &[vec![1, 0, 0], vec![0, 4, 1]]);
    write_gray(&p.join("gt/c.png"), &[vec![5, 5, 0], vec![1, 0, 5]]);
    write_gray(&p.join("pred/c.png"), &[vec![5, 0, 0], vec![1, 5, 5]]);
    d
}

#[test]
fn inferred_classes_give_the_numbers_of_named_classes_on_umd_mini() {
    let dir = root().join("fixtures/umd-mini");
    let t = tempfile::tempdir().unwrap();
    let (inf_json, exp_json) = (t.path().join("inf.json"), t.path().join("exp.json"));
    let (inf_out, inf_err) = score_ok(&dir, &["pred", "gt", "--json", inf_json.to_str().unwrap()]);
    let (exp_out, _) = score_ok(
        &dir,
        &[
            "pred",
            "gt",
            "--classes",
            "8",
            "--json",
            exp_json.to_str().unwrap(),
        ],
    );
    assert_eq!(inf_out, exp_out);
    assert!(
        inf_err.contains("classes inferred from the ids seen: 0..=7 (8 classes)"),
        "{inf_err}"
    );
    // Named classes leave the key out: their documents are unchanged.
    let explicit = read_json(&exp_json);
    assert!(explicit["config"].get("classes_inferred").is_none());
    assert_eq!(without_inferred_key(read_json(&inf_json)), explicit);
    // And the umd preset's numbers are the same (only the names differ).
    let (preset_out, preset_err) = score_ok(&dir, &["pred", "gt", "--preset", "umd"]);
    assert!(!preset_err.contains("inferred"), "{preset_err}");
    let numbers = |s: &str| -> Vec<String> {
        s.lines()
            .map(|l| {
                l.split_whitespace()
                    .filter(|w| w.parse::<f64>().is_ok())
                    .collect()
            })
            .collect()
    };
    assert_eq!(numbers(&preset_out), numbers(&inf_out));
}

#[test]
fn a_class_met_only_in_the_last_image_loses_nothing() {
    let d = late_class_dataset();
    let p = d.path();
    let extra = [
        "--average",
        "both",
        "--bootstrap",
        "200",
        "--seed",
        "7",
        "--occupancy-bins",
        "0,50,100",
        "--metrics",
        "all,boundary",
        "--worst",
        "2",
    ];
    let mut inf: Vec<&str> = vec!["pred", "gt", "--json", "inf.json", "--confusion", "inf.csv"];
    inf.extend(extra);
    let mut exp: Vec<&str> = vec!["pred", "gt", "--classes", "6", "--json", "exp.json"];
    exp.extend(["--confusion", "exp.csv"]);
    exp.extend(extra);
    let (inf_out, inf_err) = score_ok(p, &inf);
    let (exp_out, _) = score_ok(p, &exp);
    assert_eq!(inf_out, exp_out);
    assert!(inf_err.contains("0..=5 (6 classes)"), "{inf_err}");
    let doc = read_json(&p.join("inf.json"));
    assert_eq!(without_inferred_key(doc), read_json(&p.join("exp.json")));
    assert_eq!(
        std::fs::read(p.join("inf.csv")).unwrap(),
        std::fs::read(p.join("exp.csv")).unwrap()
    );
    // Class 5 by hand, in c: TP at (0,0) and (1,2), FP at (1,1), FN at
    // (0,1); its TN the other 2 pixels of c and the 12 of a and b.
    let doc = read_json(&p.join("exp.json"));
    let c5 = &doc["classes"][5];
    assert_eq!(c5["tp"], 2);
    assert_eq!(c5["fp"], 1);
    assert_eq!(c5["fn"], 1);
    assert_eq!(c5["tn"], 12 + 2);
}

#[test]
fn thread_count_does_not_change_an_inferred_run() {
    let d = late_class_dataset();
    let p = d.path();
    let run = |jobs: &str, json: &str, state: &str| {
        score_ok(
            p,
            &[
                "pred",
                "gt",
                "-j",
                jobs,
                "--json",
                json,
                "--save-state",
                state,
            ],
        )
        .0
    };
    let one = run("1", "j1.json", "s1.json");
    let two = run("2", "j2.json", "s2.json");
    assert_eq!(one, two);
    for (a, b) in [("j1.json", "j2.json"), ("s1.json", "s2.json")] {
        assert_eq!(
            std::fs::read(p.join(a)).unwrap(),
            std::fs::read(p.join(b)).unwrap(),
            "{a} vs {b}"
        );
    }
}

#[test]
fn an_id_far_above_the_others_is_named_as_a_likely_ignore_label() {
    let d = tempfile::tempdir().unwrap();
    let p = d.path();
    write_gray(&p.join("gt/a.png"), &[vec![0, 1, 255], vec![2, 7, 255]]);
    write_gray(&p.join("pred/a.png"), &[vec![0, 1, 1], vec![2, 7, 0]]);
    let (_, err) = score_ok(p, &["pred", "gt"]);
    assert!(err.contains("0..=255 (256 classes)"), "{err}");
    assert!(
        err.contains("warning: id 255 is far above the other ids seen (0, 1, 2, 7)")
            && err.contains("pass --ignore-index 255"),
        "{err}"
    );
    // With the advice taken: classes 0..=7, no warning.
    let (_, err) = score_ok(
        p,
        &["pred", "gt", "--ignore-index", "255", "--json", "s.json"],
    );
    assert!(
        err.contains("0..=7 (8 classes)") && !err.contains("warning"),
        "{err}"
    );
    assert_eq!(
        read_json(&p.join("s.json"))["config"]["classes"]
            .as_array()
            .unwrap()
            .len(),
        8
    );
    // --quiet says nothing.
    let (_, err) = score_ok(p, &["pred", "gt", "--quiet"]);
    assert_eq!(err, "");
}

/// Writes a 16-bit grayscale PNG of `ids` (one row).
fn write_gray16(path: &Path, ids: &[u16]) {
    let bytes: Vec<u8> = ids.iter().flat_map(|v| v.to_be_bytes()).collect();
    write_png(
        path,
        ids.len(),
        1,
        png::ColorType::Grayscale,
        png::BitDepth::Sixteen,
        &bytes,
    );
}

#[test]
fn sixteen_bit_ids_are_inferred_up_to_a_limit() {
    let d = tempfile::tempdir().unwrap();
    let p = d.path();
    write_gray16(&p.join("gt/a.png"), &[0, 1, 1023, 2]);
    write_gray16(&p.join("pred/a.png"), &[0, 1, 1023, 1]);
    let (_, err) = score_ok(p, &["pred", "gt", "--json", "s.json", "--quiet"]);
    assert_eq!(err, "");
    let doc = read_json(&p.join("s.json"));
    assert_eq!(doc["classes"].as_array().unwrap().len(), 1024);
    assert_eq!(doc["classes"][1023]["jaccard"], 1.0);
    // One more id and it is refused, naming the file: no output written.
    write_gray16(&p.join("gt/b.png"), &[0, 1, 40000, 2]);
    write_gray16(&p.join("pred/b.png"), &[0, 1, 1, 2]);
    affmetrics()
        .current_dir(p)
        .args(["score", "pred", "gt", "--json", "t.json"])
        .assert()
        .code(1)
        .stderr(
            predicate::str::contains("b.png: id 40000 would make 40001 classes")
                .and(predicate::str::contains("pass --classes N")),
        );
    assert!(!p.join("t.json").exists());
    // Named, the same id is an ordinary out-of-range label.
    affmetrics()
        .current_dir(p)
        .args(["score", "pred", "gt", "--ignore-index", "40000", "--quiet"])
        .assert()
        .success();
}

#[test]
fn an_id_above_the_ignore_id_is_refused() {
    let d = tempfile::tempdir().unwrap();
    let p = d.path();
    write_gray(&p.join("gt/a.png"), &[vec![0, 1, 3, 5]]);
    write_gray(&p.join("pred/a.png"), &[vec![0, 1, 1, 1]]);
    affmetrics()
        .current_dir(p)
        .args(["score", "pred", "gt", "--ignore-index", "3"])
        .assert()
        .code(1)
        .stderr(predicate::str::contains(
            "a.png: id 5 is above the ignore id 3",
        ));
}

#[test]
fn options_that_need_the_classes_up_front_say_so() {
    let d = late_class_dataset();
    for args in [
        ["--per-image", "x.csv"],
        ["--per-image-legacy", "x.csv"],
        ["--mean-classes", "1,2"],
    ] {
        affmetrics()
            .current_dir(d.path())
            .args(["score", "pred", "gt"])
            .args(args)
            .assert()
            .code(2)
            .stderr(predicate::str::contains("--classes N"));
    }
    assert!(!d.path().join("x.csv").exists());
}

#[test]
fn shards_that_inferred_different_classes_merge_by_widening() {
    let d = late_class_dataset();
    let p = d.path();
    // Shard 1/2 holds a (ids up to 2), 2/2 holds b and c (up to 5).
    score_ok(
        p,
        &[
            "pred",
            "gt",
            "--shard",
            "1/2",
            "--save-state",
            "s1.json",
            "-q",
        ],
    );
    score_ok(
        p,
        &[
            "pred",
            "gt",
            "--shard",
            "2/2",
            "--save-state",
            "s2.json",
            "-q",
        ],
    );
    let classes = |f: &str| {
        read_json(&p.join(f))["classes"]["names"]
            .as_array()
            .unwrap()
            .len()
    };
    assert_eq!((classes("s1.json"), classes("s2.json")), (3, 6));
    score_ok(
        p,
        &[
            "pred",
            "gt",
            "--json",
            "whole.json",
            "--save-state",
            "whole_state.json",
            "-q",
        ],
    );
    for order in [["s1.json", "s2.json"], ["s2.json", "s1.json"]] {
        let out = affmetrics()
            .current_dir(p)
            .arg("merge")
            .args(order)
            .args(["--json", "merged.json", "--save-state", "merged_state.json"])
            .output()
            .unwrap();
        assert!(
            out.status.success(),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
        let mut merged = read_json(&p.join("merged.json"));
        let mut whole = read_json(&p.join("whole.json"));
        // Provenance differs (merge names the command); the numbers do not.
        for doc in [&mut merged, &mut whole] {
            doc.as_object_mut().unwrap().remove("config");
        }
        assert_eq!(merged, whole, "merged {order:?}");
        let state = read_json(&p.join("merged_state.json"));
        assert_eq!(
            state["accumulator"],
            read_json(&p.join("whole_state.json"))["accumulator"]
        );
        assert_eq!(state["config"]["classes_inferred"], true);
    }
    // A state of named classes does not merge with an inferred one.
    score_ok(
        p,
        &[
            "pred",
            "gt",
            "--classes",
            "6",
            "--shard",
            "2/2",
            "--save-state",
            "n2.json",
            "-q",
        ],
    );
    affmetrics()
        .current_dir(p)
        .args(["merge", "s1.json", "n2.json"])
        .assert()
        .code(1)
        .stderr(
            predicate::str::contains("s1.json and n2.json were made with different")
                .and(predicate::str::contains("classes")),
        );
}

#[test]
fn report_infers_as_score_does() {
    let dir = root().join("fixtures/umd-mini");
    let t = tempfile::tempdir().unwrap();
    let page = |extra: &[&str], name: &str| -> (String, String) {
        let out = t.path().join(name);
        let o = affmetrics()
            .current_dir(&dir)
            .args(["report", "pred", "gt", "-o"])
            .arg(&out)
            .args(extra)
            .output()
            .unwrap();
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        (
            std::fs::read_to_string(&out).unwrap(),
            String::from_utf8(o.stderr).unwrap(),
        )
    };
    let (inferred, err) = page(&[], "inf.html");
    let (named, _) = page(&["--classes", "8", "-q"], "named.html");
    assert!(err.contains("0..=7 (8 classes)"), "{err}");
    // The same page but for the config's key in the embedded document.
    let key = "&quot;classes_inferred&quot;: true,";
    assert_eq!(inferred.matches(key).count(), 1);
    let without: String = inferred
        .lines()
        .filter(|l| !l.contains(key))
        .collect::<Vec<_>>()
        .join("\n");
    let named_lines = named.lines().collect::<Vec<_>>().join("\n");
    assert_eq!(without, named_lines);
}

#[test]
fn sweep_and_overlay_say_why_they_need_the_classes_named() {
    let dir = root().join("fixtures/umd-mini");
    let t = tempfile::tempdir().unwrap();
    affmetrics()
        .current_dir(&dir)
        .args(["sweep", "--gt-root", "gt", "--model", "M=pred"])
        .assert()
        .code(2)
        .stderr(predicate::str::contains(
            "a sweep's runs share one class list",
        ));
    affmetrics()
        .current_dir(&dir)
        .args(["overlay", "pred", "gt", "--out"])
        .arg(t.path().join("ov"))
        .assert()
        .code(2)
        .stderr(predicate::str::contains("--classes N").and(predicate::str::contains("colours")));
    assert!(!t.path().join("ov").exists());
}

#[test]
fn an_empty_shard_infers_the_fewest_classes_and_still_merges() {
    let d = tempfile::tempdir().unwrap();
    let p = d.path();
    write_gray(&p.join("gt/a.png"), &[vec![0, 3]]);
    write_gray(&p.join("pred/a.png"), &[vec![0, 3]]);
    // One pair, two shards: shard 1/2 is empty.
    let (_, err) = score_ok(
        p,
        &["pred", "gt", "--shard", "1/2", "--save-state", "s1.json"],
    );
    assert!(err.contains("0..=0 (1 class);"), "{err}");
    score_ok(
        p,
        &[
            "pred",
            "gt",
            "--shard",
            "2/2",
            "--save-state",
            "s2.json",
            "-q",
        ],
    );
    score_ok(p, &["pred", "gt", "--json", "whole.json", "-q"]);
    let out = affmetrics()
        .current_dir(p)
        .args(["merge", "s1.json", "s2.json", "--json", "merged.json", "-q"])
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let numbers = |f: &str| {
        let doc = read_json(&p.join(f));
        (doc["classes"].clone(), doc["mean"].clone())
    };
    assert_eq!(numbers("merged.json"), numbers("whole.json"));
}

#[test]
fn worst_lists_of_inferred_classes_are_those_of_the_named_classes() {
    let dir = root().join("fixtures/umd-mini");
    let t = tempfile::tempdir().unwrap();
    let (inf, exp) = (t.path().join("inf.json"), t.path().join("exp.json"));
    let (inf_out, _) = score_ok(
        &dir,
        &[
            "pred",
            "gt",
            "--worst",
            "3",
            "-q",
            "--json",
            inf.to_str().unwrap(),
        ],
    );
    let (exp_out, _) = score_ok(
        &dir,
        &[
            "pred",
            "gt",
            "--classes",
            "8",
            "--worst",
            "3",
            "-q",
            "--json",
            exp.to_str().unwrap(),
        ],
    );
    assert_eq!(inf_out, exp_out);
    let doc = without_inferred_key(read_json(&inf));
    assert_eq!(doc, read_json(&exp));
    assert_eq!(doc["worst"]["jaccard"].as_array().unwrap().len(), 8);
}
