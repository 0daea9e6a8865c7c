//! `merge` tells runs apart by content, not by path (shards of one set read
//! at two mount points merge; other data never does), and folds thousands
//! of states one at a time into the one-run result.

use std::path::Path;

use crate::common::{affmetrics, root, write_gray};

/// Runs affmetrics in `dir`; returns stdout, failing on a non-zero exit.
fn ok(dir: &Path, args: &[&str]) -> String {
    let out = affmetrics().current_dir(dir).args(args).output().unwrap();
    assert!(
        out.status.success(),
        "{args:?}: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    String::from_utf8(out.stdout).unwrap()
}

/// Copies the files of `from` into `to`, recursively.
fn copy_tree(from: &Path, to: &Path) {
    std::fs::create_dir_all(to).unwrap();
    for e in std::fs::read_dir(from).unwrap() {
        let e = e.unwrap();
        if e.file_type().unwrap().is_dir() {
            copy_tree(&e.path(), &to.join(e.file_name()));
        } else {
            std::fs::copy(e.path(), to.join(e.file_name())).unwrap();
        }
    }
}

/// `d/a` holds the UMD fixture (pred, gt); `d/b` is a copy of it.
fn two_copies(d: &Path) {
    for side in ["pred", "gt"] {
        for at in ["a", "b"] {
            copy_tree(
                &root().join("fixtures/umd-mini").join(side),
                &d.join(at).join(side),
            );
        }
    }
}

fn shard(d: &Path, at: &str, k: &str, state: &str) {
    ok(
        d,
        &[
            "score",
            &format!("{at}/pred"),
            &format!("{at}/gt"),
            "--preset",
            "umd",
            "-q",
            "--shard",
            k,
            "--save-state",
            state,
        ],
    );
}

/// (exit code, stderr) of `merge` over `states`.
fn merge_fails(d: &Path, states: &[&str]) -> (i32, String) {
    let out = affmetrics()
        .current_dir(d)
        .arg("merge")
        .args(states)
        .args(["--json", "refused.json"])
        .output()
        .unwrap();
    assert!(
        !d.join("refused.json").exists(),
        "a refused merge wrote its output"
    );
    (
        out.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

#[test]
fn shards_of_one_set_at_two_paths_merge_to_the_one_run_bit_for_bit() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    two_copies(d);
    ok(
        d,
        &[
            "score", "a/pred", "a/gt", "--preset", "umd", "-q", "--json", "one.json",
        ],
    );
    // Shard 1 read at a/, shard 2 at b/ (another node's mount point).
    shard(d, "a", "1/2", "s1.json");
    shard(d, "b", "2/2", "s2.json");
    ok(
        d,
        &["merge", "s1.json", "s2.json", "--json", "m.json", "-q"],
    );
    assert_eq!(
        std::fs::read(d.join("m.json")).unwrap(),
        std::fs::read(d.join("one.json")).unwrap()
    );
    // The folder moved after shard 1 ran: the same.
    std::fs::rename(d.join("a"), d.join("moved")).unwrap();
    shard(d, "moved", "2/2", "s2m.json");
    ok(
        d,
        &["merge", "s1.json", "s2m.json", "--json", "m2.json", "-q"],
    );
    assert_eq!(
        std::fs::read(d.join("m2.json")).unwrap(),
        std::fs::read(d.join("one.json")).unwrap()
    );
}

#[test]
fn other_annotations_at_another_path_never_merge() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    two_copies(d);
    // b/gt: one annotation redrawn (another file, another size).
    let p = d.join("b/gt/hammer_01/hammer_01_00000001.png");
    let rows = vec![vec![0u8, 1, 1], vec![1, 2, 0]];
    write_gray(&p, &rows);
    shard(d, "a", "1/2", "s1.json");
    shard(d, "b", "2/2", "s2.json");
    let (code, err) = merge_fails(d, &["s1.json", "s2.json"]);
    assert_eq!(code, 1, "{err}");
    assert!(
        err.contains("s1.json and s2.json were made with different test sets")
            && err.contains("input_sha256"),
        "{err}"
    );
}

#[test]
fn other_predictions_at_another_path_never_merge() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    two_copies(d);
    // b/pred: another model (here: the annotations as predictions).
    std::fs::remove_dir_all(d.join("b/pred")).unwrap();
    copy_tree(&d.join("b/gt"), &d.join("b/pred"));
    shard(d, "a", "1/2", "s1.json");
    shard(d, "b", "2/2", "s2.json");
    let (code, err) = merge_fails(d, &["s1.json", "s2.json"]);
    assert_eq!(code, 1, "{err}");
    assert!(
        err.contains("different predictions")
            && err.contains("a/pred")
            && err.contains("b/pred")
            && err.contains("pred_sha256"),
        "{err}"
    );
}

#[test]
fn states_without_fingerprints_still_compare_their_folders() {
    // Version 1 states record no prediction fingerprint: the folders are
    // all that tells two models apart, so they must match.
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    two_copies(d);
    shard(d, "a", "1/2", "s1.json");
    shard(d, "b", "2/2", "s2.json");
    for name in ["s1.json", "s2.json"] {
        let text = std::fs::read_to_string(d.join(name)).unwrap();
        let mut v: serde_json::Value = serde_json::from_str(&text).unwrap();
        let o = v.as_object_mut().unwrap();
        o.remove("sources");
        let shards = o.remove("shards").unwrap();
        let k = shards["covered"][0].clone();
        o.insert(
            "shard".into(),
            serde_json::json!({"index": k, "count": shards["count"]}),
        );
        o.insert("version".into(), 1.into());
        std::fs::write(d.join(name), v.to_string()).unwrap();
    }
    let (code, err) = merge_fails(d, &["s1.json", "s2.json", "-q"]);
    assert_eq!(code, 1, "{err}");
    assert!(err.contains("different settings: gt_dir"), "{err}");
}

#[test]
fn two_thousand_states_fold_into_the_one_run() {
    // 2,000 identical 3×2 pairs, one per shard: every shard state is the
    // state of shard 1 with its shard number changed.
    const N: usize = 2000;
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let rows = vec![vec![0u8, 1, 2], vec![2, 1, 1]];
    let pred = vec![vec![0u8, 1, 1], vec![2, 2, 1]];
    for i in 0..N {
        write_gray(&d.join(format!("gt/{i:04}.png")), &rows);
        write_gray(&d.join(format!("pred/{i:04}.png")), &pred);
    }
    let common = ["pred", "gt", "--classes", "3", "-q"];
    ok(
        d,
        &[&["score"], &common[..], &["--json", "one.json"]].concat(),
    );
    let shard1 = format!("1/{N}");
    ok(
        d,
        &[
            &["score"],
            &common[..],
            &["--shard", &shard1, "--save-state", "s.json"],
        ]
        .concat(),
    );
    let text = std::fs::read_to_string(d.join("s.json")).unwrap();
    let mut state: serde_json::Value = serde_json::from_str(&text).unwrap();
    std::fs::create_dir_all(d.join("states")).unwrap();
    let mut names = Vec::new();
    for k in 1..=N {
        state["shards"]["covered"] = serde_json::json!([k]);
        let name = format!("states/{k}.json");
        std::fs::write(d.join(&name), state.to_string()).unwrap();
        names.push(name);
    }
    let mut merge: Vec<&str> = vec!["merge"];
    merge.extend(names.iter().map(String::as_str));
    merge.extend(["--json", "m.json", "-q"]);
    ok(d, &merge);
    assert_eq!(
        std::fs::read(d.join("m.json")).unwrap(),
        std::fs::read(d.join("one.json")).unwrap()
    );
    // One shard left out: refused, naming it.
    let (code, err) = merge_fails(
        d,
        &names[..N - 1]
            .iter()
            .map(String::as_str)
            .collect::<Vec<_>>(),
    );
    assert_eq!(code, 1);
    assert!(err.contains(&format!("missing shard(s) {N}/{N}")), "{err}");
}

/// Rewrites the state file `name` in `d` with `edit` applied to its config.
fn edit_config(
    d: &Path,
    name: &str,
    edit: impl Fn(&mut serde_json::Map<String, serde_json::Value>),
) {
    let text = std::fs::read_to_string(d.join(name)).unwrap();
    let mut v: serde_json::Value = serde_json::from_str(&text).unwrap();
    edit(v["config"].as_object_mut().unwrap());
    std::fs::write(d.join(name), v.to_string()).unwrap();
}

#[test]
fn settings_compare_as_typed_values_not_as_their_json_spelling() {
    // β written `1` in one state and `1.0` in the other is one setting; the
    // merge equals the one run.
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    two_copies(d);
    ok(
        d,
        &[
            "score", "a/pred", "a/gt", "--preset", "umd", "-q", "--json", "one.json",
        ],
    );
    shard(d, "a", "1/2", "s1.json");
    shard(d, "a", "2/2", "s2.json");
    edit_config(d, "s2.json", |c| {
        assert_eq!(c["fwb"]["beta"], serde_json::json!(1.0));
        c["fwb"]["beta"] = serde_json::json!(1);
    });
    ok(
        d,
        &["merge", "s1.json", "s2.json", "--json", "m.json", "-q"],
    );
    assert_eq!(
        std::fs::read(d.join("m.json")).unwrap(),
        std::fs::read(d.join("one.json")).unwrap()
    );
}

#[test]
fn a_setting_this_version_does_not_know_is_refused_by_name() {
    // Ignoring it would merge states that may differ in it: both states
    // carry it, with other values, and the merge still refuses, naming the
    // file and the key.
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    two_copies(d);
    shard(d, "a", "1/2", "s1.json");
    shard(d, "a", "2/2", "s2.json");
    for (name, value) in [("s1.json", 1), ("s2.json", 2)] {
        edit_config(d, name, |c| {
            c.insert("future_setting".into(), value.into());
        });
    }
    let (code, err) = merge_fails(d, &["s1.json", "s2.json", "-q"]);
    assert_eq!(code, 1, "{err}");
    assert!(err.contains("s1.json"), "{err}");
    assert!(
        err.contains("settings this version does not know: future_setting"),
        "{err}"
    );
    // A config that is no score run's settings at all.
    edit_config(d, "s1.json", |c| {
        c.remove("future_setting");
        c.insert("classes".into(), "all of them".into());
    });
    let (code, err) = merge_fails(d, &["s1.json", "-q"]);
    assert_eq!(code, 1, "{err}");
    assert!(err.contains("not the settings of a score run"), "{err}");
}
