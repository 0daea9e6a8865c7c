//! `--metrics boundary-iou`: Boundary IoU alone of the boundary measures.
//! Its counts are the whole family's (whose values boundary_golden.rs holds
//! to the reference code); BF, HD95 and ASSD are null and the settings say
//! so, and its states merge only with states of Boundary IoU alone.

use serde_json::Value;

use crate::common::{affmetrics, root};

fn fixture(sub: &str) -> String {
    root()
        .join("fixtures/boundary")
        .join(sub)
        .display()
        .to_string()
}

/// `score` on the boundary fixture (4 classes, ignore 255) with `extra`.
fn score(extra: &[&str]) -> std::process::Output {
    affmetrics()
        .args(["score", &fixture("pred"), &fixture("gt")])
        .args(["--classes", "4", "--ignore-index", "255", "--quiet"])
        .args(extra)
        .output()
        .unwrap()
}

/// The summary JSON and the per-image CSV of a run with `metrics`.
fn run(metrics: &str, extra: &[&str]) -> (Value, String) {
    let d = tempfile::tempdir().unwrap();
    let csv = d.path().join("per_image.csv");
    let mut args = vec![
        "--metrics",
        metrics,
        "--per-image",
        csv.to_str().unwrap(),
        "--format",
        "json",
    ];
    args.extend(extra);
    let out = score(&args);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let doc = serde_json::from_slice(&out.stdout).unwrap();
    (doc, std::fs::read_to_string(csv).unwrap())
}

/// The per-image CSV's rows as `(key columns, biou, bf, hd95, assd)`.
fn boundary_cells(csv: &str) -> Vec<(String, Vec<String>)> {
    let mut lines = csv.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    let at = |name: &str| header.iter().position(|h| *h == name).unwrap();
    let cols = [at("biou"), at("bf"), at("hd95"), at("assd")];
    lines
        .map(|l| {
            let cells: Vec<&str> = l.split(',').collect();
            (
                format!("{},{}", cells[0], cells[1]),
                cols.iter().map(|&c| cells[c].to_string()).collect(),
            )
        })
        .collect()
}

#[test]
fn boundary_iou_alone_has_the_family_s_counts_and_nulls_for_the_rest() {
    for px in [&[][..], &["--boundary-px", "3"]] {
        let (family, family_csv) = run("boundary", px);
        let (alone, alone_csv) = run("boundary-iou", px);
        let (alias, alias_csv) = run("biou", px);
        assert_eq!(alias, alone);
        assert_eq!(alias_csv, alone_csv);
        let classes = |d: &Value| d["classes"].as_array().unwrap().clone();
        let mut defined = 0;
        for (a, f) in classes(&alone).iter().zip(&classes(&family)) {
            for key in ["boundary_iou", "boundary_intersection", "boundary_union"] {
                assert_eq!(a[key], f[key], "{key} of class {}", a["id"]);
            }
            defined += usize::from(a["boundary_iou"].is_f64());
            for key in ["bf", "hd95", "assd"] {
                assert!(a[key].is_null(), "{key} of class {}: {}", a["id"], a[key]);
            }
            assert_eq!(a["bf_images"], 0);
            assert_eq!(a["distance_images"], 0);
        }
        assert!(defined >= 2, "the fixture has Boundary IoU values");
        assert_eq!(
            alone["mean"]["boundary_iou"],
            family["mean"]["boundary_iou"]
        );
        assert!(family["mean"]["bf"].is_f64());
        for key in ["bf", "hd95", "assd"] {
            assert!(alone["mean"][key].is_null());
        }
        assert_eq!(alone["config"]["boundary_iou_only"], true);
        assert!(family["config"].get("boundary_iou_only").is_none());
        assert_eq!(alone["config"]["boundary"], family["config"]["boundary"]);
        // Per image: the same Boundary IoU cells, the others empty.
        let (a, f) = (boundary_cells(&alone_csv), boundary_cells(&family_csv));
        assert_eq!(a.len(), f.len());
        assert!(f.iter().any(|(_, c)| !c[1].is_empty()));
        for ((ka, ca), (kf, cf)) in a.iter().zip(&f) {
            assert_eq!((ka, &ca[0]), (kf, &cf[0]));
            assert!(ca[1..].iter().all(String::is_empty), "{ka}: {ca:?}");
        }
    }
    // Beside `boundary`, `boundary-iou` changes nothing.
    assert_eq!(run("boundary,boundary-iou", &[]).0, run("boundary", &[]).0);
}

#[test]
fn boundary_iou_alone_refuses_the_settings_only_the_others_read() {
    for (flag, value) in [("--spacing", "0.5,0.5"), ("--bf-tolerance", "2")] {
        let out = score(&["--metrics", "boundary-iou", flag, value]);
        assert_eq!(out.status.code(), Some(2), "{flag}");
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(
            err.contains(flag) && err.contains("Boundary IoU alone"),
            "{err}"
        );
        assert!(out.stdout.is_empty());
    }
    // With the whole family they are taken.
    let out = score(&["--metrics", "boundary,boundary-iou", "--spacing", "0.5,0.5"]);
    assert!(out.status.success());
}

#[test]
fn states_of_boundary_iou_alone_merge_only_with_their_own() {
    let d = tempfile::tempdir().unwrap();
    let state = |name: &str, metrics: &str, shard: &str| {
        let p = d.path().join(name).display().to_string();
        let out = score(&["--metrics", metrics, "--shard", shard, "--save-state", &p]);
        assert!(out.status.success());
        p
    };
    let parts = [
        state("a1.json", "all,boundary-iou", "1/2"),
        state("a2.json", "all,boundary-iou", "2/2"),
    ];
    let merged = d.path().join("merged.json");
    affmetrics()
        .arg("merge")
        .args(&parts)
        .args(["--json", merged.to_str().unwrap()])
        .assert()
        .success();
    let m: Value = serde_json::from_str(&std::fs::read_to_string(&merged).unwrap()).unwrap();
    let (whole, _) = run("all,boundary-iou", &[]);
    assert_eq!(m["classes"], whole["classes"]);
    assert_eq!(m["mean"], whole["mean"]);
    let family = state("f2.json", "all,boundary", "2/2");
    affmetrics()
        .args(["merge", &parts[0], &family])
        .assert()
        .code(1);
}
