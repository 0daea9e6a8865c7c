//! Everything `score` writes reads back exactly: per-image CSVs (both
//! layouts, nested sets, odd keys) through `aggregate`, states through
//! `merge` in any nesting, bit for bit the one-run result.

use super::helpers::*;

fn json_of(dir: &std::path::Path, file: &str) -> serde_json::Value {
    let mut v: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join(file)).unwrap()).unwrap();
    // The settings and provenance differ by command; the numbers must not.
    for k in [
        "config",
        "affmetrics_version",
        "input_sha256",
        "unpaired",
        "shard",
        "complete",
    ] {
        v.as_object_mut().unwrap().remove(k);
    }
    v
}

#[test]
fn nested_partial_merges_equal_one_run_bit_for_bit() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    umd(d);
    ok_in(
        d,
        &[
            "score", "pred", "gt", "--preset", "umd", "--json", "one.json", "-q",
        ],
    );
    for k in 1..=8 {
        shard_state(d, k, 8, &format!("s{k}.json"));
    }
    let m = |files: &[&str], out: &str| {
        let mut a = vec!["merge"];
        a.extend(files);
        a.extend(["--allow-partial", "--save-state", out, "-q"]);
        ok_in(d, &a);
    };
    m(&["s1.json", "s2.json", "s3.json"], "a.json");
    m(&["s4.json", "s5.json"], "b.json");
    m(&["a.json", "b.json"], "ab.json");
    m(&["s8.json", "s6.json", "s7.json"], "c.json");
    ok_in(
        d,
        &["merge", "ab.json", "c.json", "--json", "nested.json", "-q"],
    );
    let one = std::fs::read_to_string(d.join("one.json")).unwrap();
    let nested = std::fs::read_to_string(d.join("nested.json")).unwrap();
    assert_eq!(one, nested, "nested merges differ from one run");
    // A partial state says which shards it holds, and is refused with any
    // of them again.
    let ab: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(d.join("ab.json")).unwrap()).unwrap();
    assert_eq!(ab["shards"]["covered"], serde_json::json!([1, 2, 3, 4, 5]));
    let (code, _, err) = run_in(
        d,
        &args(&["merge", "ab.json", "s5.json", "--allow-partial"]),
    );
    assert_eq!(code, 1);
    assert!(
        err.contains("shard 5/8 is in both ab.json and s5.json"),
        "{err}"
    );
}

#[test]
fn version_1_states_still_merge() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    umd(d);
    ok_in(
        d,
        &[
            "score", "pred", "gt", "--preset", "umd", "--json", "one.json", "-q",
        ],
    );
    for k in 1..=2 {
        let name = format!("s{k}.json");
        ok_in(
            d,
            &[
                "score",
                "pred",
                "gt",
                "--preset",
                "umd",
                "--shard",
                &format!("{k}/2"),
                "--save-state",
                &name,
                "-q",
            ],
        );
        // Rewrite as the version-1 layout wave 1 wrote.
        let mut v: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(d.join(&name)).unwrap()).unwrap();
        let o = v.as_object_mut().unwrap();
        o.insert("version".into(), serde_json::json!(1));
        o.remove("shards");
        o.insert("shard".into(), serde_json::json!({"index": k, "count": 2}));
        std::fs::write(d.join(&name), serde_json::to_string(&v).unwrap()).unwrap();
    }
    ok_in(
        d,
        &["merge", "s1.json", "s2.json", "--json", "m.json", "-q"],
    );
    assert_eq!(
        std::fs::read_to_string(d.join("one.json")).unwrap(),
        std::fs::read_to_string(d.join("m.json")).unwrap()
    );
}

#[test]
fn legacy_csv_of_a_nested_set_with_repeated_names_reads_back() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    // scene1/0001 and scene2/0001: the same base name in two folders.
    for scene in ["scene1", "scene2"] {
        for side in ["pred", "gt"] {
            let v = if scene == "scene1" { 1u8 } else { 2 };
            let rows = vec![vec![0, v, v], vec![v, 0, if side == "gt" { v } else { 0 }]];
            gray_png(&d.join(side).join(scene).join("0001.png"), &rows);
        }
    }
    ok_in(
        d,
        &[
            "score",
            "pred",
            "gt",
            "--classes",
            "3",
            "--metrics",
            "jaccard",
            "--json",
            "s.json",
            "--per-image-legacy",
            "l.csv",
            "--per-image",
            "p.csv",
            "-q",
        ],
    );
    let legacy = std::fs::read_to_string(d.join("l.csv")).unwrap();
    assert!(
        legacy.contains("\nscene1/0001.png,") && legacy.contains("\nscene2/0001.png,"),
        "{legacy}"
    );
    for file in ["l.csv", "p.csv"] {
        ok_in(
            d,
            &[
                "aggregate",
                file,
                "--classes",
                "3",
                "--json",
                "a.json",
                "-q",
            ],
        );
        assert_eq!(json_of(d, "a.json"), json_of(d, "s.json"), "{file}");
    }
}

#[test]
fn keys_that_differ_by_surrounding_spaces_read_back() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    for name in ["a.png", " a.png"] {
        for side in ["pred", "gt"] {
            let rows = vec![vec![0, 1], vec![1, if side == "gt" { 1 } else { 0 }]];
            gray_png(&d.join(side).join(name), &rows);
        }
    }
    ok_in(
        d,
        &[
            "score",
            "pred",
            "gt",
            "--classes",
            "2",
            "--json",
            "s.json",
            "--per-image",
            "p.csv",
            "--per-image-legacy",
            "l.csv",
            "-q",
        ],
    );
    for file in ["p.csv", "l.csv"] {
        ok_in(
            d,
            &[
                "aggregate",
                file,
                "--classes",
                "2",
                "--json",
                "a.json",
                "-q",
            ],
        );
        assert_eq!(json_of(d, "a.json"), json_of(d, "s.json"), "{file}");
    }
}

#[test]
fn every_output_of_score_reads_back_exactly() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    umd(d);
    ok_in(
        d,
        &[
            "score",
            "pred",
            "gt",
            "--preset",
            "umd",
            "--json",
            "s.json",
            "--per-image",
            "p.csv",
            "--per-image-legacy",
            "l.csv",
            "--save-state",
            "st.json",
            "-q",
        ],
    );
    for file in ["p.csv", "l.csv"] {
        ok_in(
            d,
            &[
                "aggregate",
                file,
                "--preset",
                "umd",
                "--json",
                "a.json",
                "-q",
            ],
        );
        assert_eq!(json_of(d, "a.json"), json_of(d, "s.json"), "{file}");
    }
    ok_in(d, &["merge", "st.json", "--json", "m.json", "-q"]);
    assert_eq!(
        std::fs::read_to_string(d.join("m.json")).unwrap(),
        std::fs::read_to_string(d.join("s.json")).unwrap()
    );
    // compare reads the JSON (and the CSVs) of the same run to the same table.
    let table = |run: &str| ok_in(d, &["compare", "--run", run, "--format", "csv"]);
    let from_json = table("M:UMD=s.json");
    assert_eq!(from_json, table("M:UMD=p.csv").replace("p.csv", "s.json"));
}

#[test]
fn a_replaced_output_keeps_its_permissions() {
    use std::os::unix::fs::PermissionsExt;
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    umd(d);
    std::fs::write(d.join("p.csv"), "old").unwrap();
    std::fs::set_permissions(d.join("p.csv"), std::fs::Permissions::from_mode(0o600)).unwrap();
    ok_in(
        d,
        &[
            "score",
            "pred",
            "gt",
            "--preset",
            "umd",
            "--per-image",
            "p.csv",
            "-q",
        ],
    );
    let mode = std::fs::metadata(d.join("p.csv"))
        .unwrap()
        .permissions()
        .mode()
        & 0o777;
    assert_eq!(mode, 0o600, "a private output became {mode:o}");
    assert!(
        std::fs::read_to_string(d.join("p.csv"))
            .unwrap()
            .starts_with("image,class")
    );
}

#[test]
fn npy_descriptors_without_a_byte_order_mark_read_as_numpy_does() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    npy(&d.join("pred/a.npy"), "u1", "(1, 3)", &[0, 1, 1]);
    npy(
        &d.join("gt/a.npy"),
        "i8",
        "(1, 3)",
        &[
            0, 0, 0, 0, 0, 0, 0, 0, 1, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0,
        ],
    );
    let out = ok_in(
        d,
        &[
            "score",
            "pred",
            "gt",
            "--classes",
            "2",
            "--format",
            "csv",
            "-q",
        ],
    );
    // Class 1: predicted at columns 1, 2; annotated at column 1.
    assert!(out.contains("\n1,class1,0.5,0.5,1,"), "{out}");
}

#[test]
fn keys_and_names_that_look_like_formulas_are_neutralised_and_read_back() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let keys = [
        "=cmd|' calc'!A1",
        "+1+1",
        "@SUM(A1)",
        "-2+3",
        "'=y",
        "-1",
        "\tz",
    ];
    for (i, key) in keys.iter().enumerate() {
        for side in ["pred", "gt"] {
            let last = if side == "gt" || i % 2 == 0 { 1 } else { 0 };
            gray_png(
                &d.join(side).join(format!("{key}.png")),
                &[vec![0, 1], vec![1, last]],
            );
        }
    }
    let classes = ["--class-names", "bg,=HYPERLINK(\"x\")"];
    let mut score = vec!["score", "pred", "gt", "-q", "--worst", "10"];
    score.extend(classes);
    score.extend([
        "--json",
        "s.json",
        "--per-image",
        "p.csv",
        "--per-image-legacy",
        "l.csv",
        "--confusion",
        "c.csv",
    ]);
    ok_in(d, &score);
    // No cell of any CSV starts a formula (a number such as -1 is a number).
    for file in ["p.csv", "l.csv", "c.csv"] {
        let mut r = csv::ReaderBuilder::new()
            .has_headers(false)
            .flexible(true)
            .from_path(d.join(file))
            .unwrap();
        for rec in r.records() {
            for cell in rec.unwrap().iter() {
                let live = cell.starts_with(['=', '+', '-', '@', '\t', '\r'])
                    && cell.parse::<f64>().is_err();
                assert!(!live, "{file}: the cell {cell:?} is a live formula");
            }
        }
    }
    // aggregate reads every key and name back exactly.
    for file in ["p.csv", "l.csv"] {
        let mut agg = vec!["aggregate", file, "-q", "--worst", "10", "--json", "a.json"];
        if file == "l.csv" {
            agg.extend(classes);
        }
        ok_in(d, &agg);
        let (mut a, mut s) = (json_of(d, "a.json"), json_of(d, "s.json"));
        if file == "l.csv" {
            // The legacy layout names images by file name, extension included.
            for (v, strip) in [(&mut a, ".png"), (&mut s, "")] {
                let text = v["worst"].to_string().replace(strip, "");
                v["worst"] = serde_json::from_str(&text).unwrap();
            }
        }
        assert_eq!(a, s, "{file}");
    }
    let p = std::fs::read_to_string(d.join("p.csv")).unwrap();
    assert!(p.contains("\n'=cmd|' calc'!A1,bg,"), "{p}");
    assert!(p.contains("''=y,bg,") && p.contains("\n-1,bg,"), "{p}");
}
