//! Round trips: score → per-image CSV → aggregate, and sharded score →
//! merge, must reproduce the single run's summary bit for bit.

use crate::common::{affmetrics, root};
use predicates::prelude::*;

fn fixture(sub: &str) -> String {
    root()
        .join("fixtures/umd-mini")
        .join(sub)
        .display()
        .to_string()
}

fn run_ok(args: &[&str]) -> String {
    let out = affmetrics().args(args).output().unwrap();
    assert!(
        out.status.success(),
        "{args:?}: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    String::from_utf8(out.stdout).unwrap()
}

fn score(extra: &[&str]) -> String {
    let mut a = vec!["score", "--quiet", "--preset", "umd"];
    let (p, g) = (fixture("pred"), fixture("gt"));
    a.push(&p);
    a.push(&g);
    a.extend_from_slice(extra);
    run_ok(&a)
}

/// Summary JSON without the fields that name the command's inputs.
fn values(json: &str) -> serde_json::Value {
    let mut v: serde_json::Value = serde_json::from_str(json).unwrap();
    let m = v.as_object_mut().unwrap();
    for k in ["config", "unpaired", "input_sha256"] {
        m.remove(k);
    }
    v
}

#[test]
fn aggregate_reproduces_score_for_both_layouts() {
    let d = tempfile::tempdir().unwrap();
    let long = d.path().join("long.csv");
    let legacy = d.path().join("legacy.csv");
    for metrics in ["all", "jaccard", "fwb"] {
        let table = score(&[
            "--metrics",
            metrics,
            "--per-image",
            long.to_str().unwrap(),
            "--per-image-legacy",
            legacy.to_str().unwrap(),
        ]);
        let json = score(&["--metrics", metrics, "--format", "json"]);
        for (file, class_opts) in [(&long, vec![]), (&legacy, vec!["--preset", "umd"])] {
            let mut a = vec!["aggregate", "--quiet", file.to_str().unwrap()];
            a.extend(class_opts.iter());
            assert_eq!(run_ok(&a), table, "{metrics} {}", file.display());
            a.extend(["--format", "json"]);
            assert_eq!(
                values(&run_ok(&a)),
                values(&json),
                "{metrics} {}",
                file.display()
            );
        }
    }
}

#[test]
fn aggregate_concatenates_and_refuses_duplicates() {
    let d = tempfile::tempdir().unwrap();
    let whole = d.path().join("whole.csv");
    let table = score(&["--per-image", whole.to_str().unwrap()]);
    let mut parts = Vec::new();
    for k in 1..=2 {
        let p = d.path().join(format!("part{k}.csv"));
        score(&[
            "--shard",
            &format!("{k}/2"),
            "--per-image",
            p.to_str().unwrap(),
        ]);
        parts.push(p);
    }
    let out = run_ok(&[
        "aggregate",
        "-q",
        parts[0].to_str().unwrap(),
        parts[1].to_str().unwrap(),
    ]);
    assert_eq!(out, table);
    affmetrics()
        .args([
            "aggregate",
            parts[0].to_str().unwrap(),
            whole.to_str().unwrap(),
        ])
        .assert()
        .code(1)
        .stderr(predicate::str::contains("appears twice"));
    // The legacy golden file of the NumPy reference aggregates to the same table.
    let golden = root().join("fixtures/umd-mini/expected/legacy.csv");
    let ours = score(&["--metrics", "jaccard"]);
    assert_eq!(
        run_ok(&[
            "aggregate",
            "-q",
            golden.to_str().unwrap(),
            "--preset",
            "umd"
        ]),
        ours
    );
}

#[test]
fn aggregate_reports_bad_files() {
    let d = tempfile::tempdir().unwrap();
    let bad = d.path().join("bad.csv");
    std::fs::write(&bad, "image,class,tp,fp,fn,tn,iou\na,bg,1,zz,0,0,\n").unwrap();
    affmetrics()
        .args(["aggregate", bad.to_str().unwrap()])
        .assert()
        .code(1)
        .stderr(predicate::str::contains("bad.csv"))
        .stderr(predicate::str::contains("line 2, column fp"));
    affmetrics()
        .args(["aggregate", "/nonexistent.csv"])
        .assert()
        .code(2)
        .stderr(predicate::str::contains("/nonexistent.csv"));
    let long = d.path().join("long.csv");
    score(&["--per-image", long.to_str().unwrap()]);
    affmetrics()
        .args(["aggregate", long.to_str().unwrap(), "--classes", "4"])
        .assert()
        .code(2)
        .stderr(predicate::str::contains("8 classes"));
}

#[test]
fn sharded_states_merge_to_the_single_run_bit_for_bit() {
    let d = tempfile::tempdir().unwrap();
    let whole_json = d.path().join("whole.json");
    let table = score(&["--json", whole_json.to_str().unwrap()]);
    for n in [1usize, 3, 7] {
        let mut states = Vec::new();
        for k in 1..=n {
            let s = d.path().join(format!("s{k}of{n}.json"));
            score(&[
                "--shard",
                &format!("{k}/{n}"),
                "--save-state",
                s.to_str().unwrap(),
                "--jobs",
                "1",
            ]);
            states.push(s.display().to_string());
        }
        let merged_json = d.path().join(format!("merged{n}.json"));
        let mut a = vec!["merge".to_string()];
        a.extend(states.iter().rev().cloned());
        a.extend(["--json".to_string(), merged_json.display().to_string()]);
        let args: Vec<&str> = a.iter().map(String::as_str).collect();
        assert_eq!(run_ok(&args), table, "{n} shards");
        assert_eq!(
            std::fs::read(&merged_json).unwrap(),
            std::fs::read(&whole_json).unwrap(),
            "{n} shards: JSON differs"
        );
    }
}

#[test]
fn merge_refuses_mismatched_or_incomplete_states() {
    let d = tempfile::tempdir().unwrap();
    let s = |name: &str, extra: &[&str]| {
        let p = d.path().join(name);
        let mut a = vec!["--save-state", p.to_str().unwrap()];
        a.extend_from_slice(extra);
        score(&a);
        p.display().to_string()
    };
    let a1 = s("a1.json", &["--shard", "1/2"]);
    let a2 = s("a2.json", &["--shard", "2/2"]);
    let b2 = s("b2.json", &["--shard", "2/2", "--metrics", "jaccard"]);
    affmetrics()
        .args(["merge", &a1])
        .assert()
        .code(1)
        .stderr(predicate::str::contains("missing shard(s) 2/2"));
    affmetrics()
        .args(["merge", &a1, "--allow-partial"])
        .assert()
        .success();
    affmetrics()
        .args(["merge", &a1, &b2])
        .assert()
        .code(1)
        .stderr(predicate::str::contains("different settings"));
    affmetrics()
        .args(["merge", &a1, &a2, &a2])
        .assert()
        .code(1)
        .stderr(predicate::str::contains("more than once"));
    let junk = d.path().join("junk.json");
    std::fs::write(&junk, "{\"hello\": 1}").unwrap();
    affmetrics()
        .args(["merge", junk.to_str().unwrap()])
        .assert()
        .code(1)
        .stderr(predicate::str::contains("junk.json"))
        .stderr(predicate::str::contains("not an affmetrics state file"));
    affmetrics()
        .args(["score", "a", "b", "--classes", "2", "--shard", "3/2"])
        .assert()
        .code(2);
}
