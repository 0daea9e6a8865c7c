//! The boundary measures in the outputs beyond `score`'s own: bootstrap
//! intervals, and the commands that read summaries and per-image files.
//! (Their values against the reference code are in boundary_golden.rs.)

use serde_json::Value;

use crate::common::{affmetrics, root};

fn fixture(sub: &str) -> String {
    root()
        .join("fixtures/boundary")
        .join(sub)
        .display()
        .to_string()
}

/// `score` on the fixture (4 classes, ignore 255) with `extra`; stdout.
fn score(extra: &[&str]) -> String {
    let out = affmetrics()
        .args(["score", &fixture("pred"), &fixture("gt")])
        .args(["--classes", "4", "--ignore-index", "255", "--quiet"])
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

fn json(extra: &[&str]) -> Value {
    let mut args = extra.to_vec();
    args.extend(["--format", "json"]);
    serde_json::from_str(&score(&args)).unwrap()
}

/// The class entries and then the mean entry of a summary document.
fn entries(doc: &Value) -> Vec<&Value> {
    let mut v: Vec<&Value> = doc["classes"].as_array().unwrap().iter().collect();
    v.push(&doc["mean"]);
    v
}

const BOUNDARY: [&str; 4] = ["boundary_iou", "bf", "hd95", "assd"];
const REGION: [&str; 5] = ["jaccard", "precision", "recall", "dice", "fwb"];

#[test]
fn bootstrap_intervals_cover_the_boundary_measures() {
    let boot = ["--bootstrap", "200", "--seed", "3"];
    let with = json(&[&["--metrics", "all,boundary"][..], &boot].concat());
    let points = json(&["--metrics", "all,boundary"]);
    let region_only = json(&[&["--metrics", "all"][..], &boot].concat());
    let mut intervals = 0;
    for ((e, p), r) in entries(&with)
        .into_iter()
        .zip(entries(&points))
        .zip(entries(&region_only))
    {
        for m in BOUNDARY {
            // The point values are the run's own, exactly.
            assert_eq!(e[m], p[m], "{m}");
            let ci = &e[format!("{m}_ci").as_str()];
            if e[m].is_null() {
                assert!(ci.is_null(), "an undefined {m} has no interval");
                continue;
            }
            let (lo, hi) = (ci[0].as_f64().unwrap(), ci[1].as_f64().unwrap());
            assert!(0.0 <= lo && lo <= hi, "{m}: {ci}");
            if m == "boundary_iou" || m == "bf" {
                assert!(hi <= 1.0, "{m}: {ci}");
            }
            intervals += 1;
        }
        // The boundary measures do not change the resamples of the others.
        for m in REGION {
            let k = format!("{m}_ci");
            assert_eq!(e[k.as_str()], r[k.as_str()], "{k}");
        }
    }
    assert_eq!(intervals, 5 * 4, "every class and the mean have all four");
    // Any thread count gives the same document.
    let one = score(
        &[
            &["--metrics", "all,boundary", "-j", "1", "--format", "json"][..],
            &boot,
        ]
        .concat(),
    );
    let two = score(
        &[
            &["--metrics", "all,boundary", "-j", "2", "--format", "json"][..],
            &boot,
        ]
        .concat(),
    );
    assert_eq!(one, two);
}

#[test]
fn the_boundary_measures_alone_are_resampled() {
    // The bootstrap used to refuse a run without J or F-beta ("no measures
    // to resample") although the boundary columns were there.
    let doc = json(&["--metrics", "boundary", "--bootstrap", "100"]);
    assert!(doc["mean"]["boundary_iou_ci"].is_array(), "{}", doc["mean"]);
    assert!(doc["mean"].get("jaccard_ci").is_none());
    assert_eq!(doc["bootstrap"]["resamples"], 100);
}

#[test]
fn the_csv_and_table_show_the_boundary_intervals() {
    let args = ["--metrics", "all,boundary", "--bootstrap", "150"];
    let doc = json(&args);
    let csv = score(&[&args[..], &["--format", "csv"]].concat());
    let mut r = csv::Reader::from_reader(csv.as_bytes());
    let h = r.headers().unwrap().clone();
    let col = |n: &str| {
        h.iter()
            .position(|x| x == n)
            .unwrap_or_else(|| panic!("{n}"))
    };
    let rows: Vec<csv::StringRecord> = r.records().map(Result::unwrap).collect();
    for (row, e) in rows.iter().zip(entries(&doc)) {
        for m in BOUNDARY {
            let ci = &e[format!("{m}_ci").as_str()];
            for (end, i) in [("lo", 0), ("hi", 1)] {
                let cell = &row[col(&format!("{m}_{end}"))];
                assert_eq!(cell.parse::<f64>().ok(), ci[i].as_f64(), "{m}_{end}");
            }
        }
    }
    // The boundary columns follow the others, their intervals last.
    assert_eq!(h.len() - 8, col("boundary_iou_lo"));
    let table = score(&args);
    let mean = table
        .lines()
        .find(|l| l.trim_start().starts_with("mean"))
        .unwrap();
    assert_eq!(mean.matches('[').count(), 9, "{mean}");
    let without = score(&["--metrics", "all,boundary", "--format", "csv"]);
    assert!(!without.contains("boundary_iou_lo"));
}

/// The summary section of an HTML report.
#[cfg(feature = "plot")]
fn summary_section(html: &str) -> &str {
    let start = html.find("<section id=\"summary\">").unwrap();
    let end = start + html[start..].find("</section>").unwrap();
    &html[start..end]
}

#[cfg(feature = "plot")]
#[test]
fn the_html_report_shows_the_boundary_intervals_also_from_a_summary() {
    let d = tempfile::tempdir().unwrap();
    let summary = d.path().join("s.json");
    let per_image = d.path().join("pi.csv");
    affmetrics()
        .args(["score", &fixture("pred"), &fixture("gt")])
        .args(["--classes", "4", "--ignore-index", "255", "--quiet"])
        .args(["--metrics", "all,boundary", "--bootstrap", "100", "--json"])
        .arg(&summary)
        .arg("--per-image")
        .arg(&per_image)
        .assert()
        .success();
    let direct = d.path().join("direct.html");
    affmetrics()
        .args(["report", &fixture("pred"), &fixture("gt")])
        .args(["--classes", "4", "--ignore-index", "255", "--quiet"])
        .args(["--metrics", "all,boundary", "--bootstrap", "100", "-o"])
        .arg(&direct)
        .assert()
        .success();
    let from = d.path().join("from.html");
    affmetrics()
        .args(["report", "--from"])
        .arg(&summary)
        .arg("--per-image")
        .arg(&per_image)
        .arg("-o")
        .arg(&from)
        .assert()
        .success();
    for path in [direct, from] {
        let html = std::fs::read_to_string(&path).unwrap();
        let s = summary_section(&html);
        // Three classes and the mean, each with 5 region and 4 boundary intervals.
        assert_eq!(
            s.matches("class=\"ci\"").count(),
            4 * 9,
            "{}",
            path.display()
        );
    }
}

/// Summary JSONs in `dir`: `pred.json` (the fixture's predictions),
/// `perfect.json` (the annotations scored against themselves), both with the
/// boundary measures, and `region.json` (the predictions without them).
fn summaries(dir: &std::path::Path) {
    for (name, pred, metrics) in [
        ("pred.json", "pred", "all,boundary"),
        ("perfect.json", "gt", "all,boundary"),
        ("region.json", "pred", "all"),
    ] {
        affmetrics()
            .args(["score", &fixture(pred), &fixture("gt")])
            .args(["--classes", "4", "--ignore-index", "255", "--quiet"])
            .args(["--metrics", metrics, "--json"])
            .arg(dir.join(name))
            .assert()
            .success();
    }
}

fn read_json(path: &std::path::Path) -> Value {
    serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap()
}

#[test]
fn compare_shows_boundary_columns_and_ranks_distances_smallest_first() {
    let d = tempfile::tempdir().unwrap();
    summaries(d.path());
    let run =
        |model: &str, file: &str| format!("--run={model}:S={}", d.path().join(file).display());
    let table = d.path().join("table.json");
    let out = affmetrics()
        .args(["compare", &run("A", "pred.json"), &run("B", "perfect.json")])
        .args([
            "--metrics",
            "jaccard,biou,bf,hd95,assd",
            "--overall",
            "hd95",
        ])
        .args(["--format", "csv", "--json"])
        .arg(&table)
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let csv = String::from_utf8(out.stdout).unwrap();
    let doc = read_json(&table);
    let t = &doc["comparison"];
    assert_eq!(
        t["metrics"],
        serde_json::json!(["jaccard", "boundary_iou", "bf", "hd95", "assd"])
    );
    assert_eq!(t["overall"], "hd95");
    let pred = read_json(&d.path().join("pred.json"));
    let rows = t["groups"][0]["rows"].as_array().unwrap();
    let (a, b) = (&rows[0]["cells"], &rows[1]["cells"]);
    for (k, class) in pred["classes"].as_array().unwrap()[1..].iter().enumerate() {
        for (j, m) in ["jaccard", "boundary_iou", "bf", "hd95", "assd"]
            .iter()
            .enumerate()
        {
            let cell = &a[k * 5 + j];
            assert_eq!(cell["value"], class[*m], "{m}");
            // The perfect run is best everywhere: the largest J, BIoU, BF
            // and the smallest (zero) distances.
            assert_eq!(cell["best"], false, "{m}");
            assert_eq!(b[k * 5 + j]["best"], true, "{m}");
        }
        assert_eq!(b[k * 5 + 3]["value"], 0.0);
    }
    assert_eq!(a[15]["value"], pred["mean"]["hd95"]);
    assert_eq!(b[15]["best"], true);
    assert!(
        csv.contains(",hd95,") && csv.contains(",boundary_iou,"),
        "{csv}"
    );
    // Text, Markdown and LaTeX: distances with two decimals, not percent.
    let hd95 = pred["classes"][3]["hd95"].as_f64().unwrap();
    for format in ["table", "markdown", "latex"] {
        let out = affmetrics()
            .args(["compare", &run("A", "pred.json"), &run("B", "perfect.json")])
            .args(["--metrics", "biou,hd95", "--format", format])
            .output()
            .unwrap();
        let text = String::from_utf8(out.stdout).unwrap();
        assert!(
            text.contains("BIoU") && text.contains("HD95"),
            "{format}: {text}"
        );
        assert!(text.contains(&format!("{hd95:.2}")), "{format}: {text}");
        assert!(!text.contains(&format!("{:.2}", 100.0 * hd95)), "{format}");
        assert!(
            text.contains("smallest best"),
            "{format}: the legend says so"
        );
    }
}

#[test]
fn compare_says_what_lacks_the_boundary_measures() {
    let d = tempfile::tempdir().unwrap();
    summaries(d.path());
    let run =
        |model: &str, file: &str| format!("--run={model}:S={}", d.path().join(file).display());
    let out = affmetrics()
        .args(["compare", &run("A", "pred.json"), &run("R", "region.json")])
        .args(["--metrics", "biou", "--format", "json"])
        .output()
        .unwrap();
    assert!(out.status.success());
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("region.json holds no boundary_iou values"),
        "{err}"
    );
    let doc: Value = serde_json::from_slice(&out.stdout).unwrap();
    let cells = &doc["comparison"]["groups"][0]["rows"][1]["cells"];
    assert!(
        cells
            .as_array()
            .unwrap()
            .iter()
            .all(|c| c["value"].is_null() && c["best"] == false)
    );
    // Paired tests need per-image records, which carry no band counts.
    let pi = d.path().join("pi.csv");
    score(&["--per-image", pi.to_str().unwrap()]);
    let csv_run = format!("--run=A:S={}", pi.display());
    affmetrics()
        .args(["compare", &csv_run, &format!("--run=B:S={}", pi.display())])
        .args(["--metrics", "jaccard,hd95", "--paired"])
        .assert()
        .code(2)
        .stderr(predicates::str::contains(
            "--paired tests the region measures only",
        ));
}

#[cfg(feature = "plot")]
#[test]
fn plot_classes_draws_boundary_measures_from_summaries_and_tables() {
    let d = tempfile::tempdir().unwrap();
    summaries(d.path());
    let p = |f: &str| d.path().join(f).display().to_string();
    let table = d.path().join("table.json");
    affmetrics()
        .args(["compare", &format!("--run=A:S={}", p("pred.json"))])
        .arg(format!("--run=B:S={}", p("perfect.json")))
        .args(["--metrics", "biou,hd95", "--json"])
        .arg(&table)
        .assert()
        .success();
    // A table with distances above 1 is read back (not "not a fraction").
    for (input, metric) in [
        (table.display().to_string(), "hd95"),
        (p("pred.json"), "biou"),
    ] {
        let svg = d.path().join(format!("{metric}.svg"));
        affmetrics()
            .args(["plot", "classes", &input, "--metric", metric, "-o"])
            .arg(&svg)
            .assert()
            .success();
        let text = std::fs::read_to_string(&svg).unwrap();
        let label = if metric == "hd95" { "HD95" } else { "BIoU (%)" };
        assert!(text.contains(label), "{metric}: the axis names the measure");
    }
    // A table whose distance is negative, or whose fraction exceeds 1, is refused.
    for (cell, value, what) in [
        (1, -1.0, "hd95 value -1 is not a distance"),
        (0, 1.5, "boundary_iou value 1.5 is not a fraction"),
    ] {
        let mut doc = read_json(&table);
        doc["comparison"]["groups"][0]["rows"][0]["cells"][cell]["value"] =
            serde_json::json!(value);
        let bad = d.path().join("bad.json");
        std::fs::write(&bad, doc.to_string()).unwrap();
        affmetrics()
            .args([
                "plot",
                "classes",
                bad.to_str().unwrap(),
                "--metric",
                "hd95",
                "-o",
            ])
            .arg(d.path().join("bad.svg"))
            .assert()
            .code(1)
            .stderr(predicates::str::contains(what));
    }
    // A measure the table does not hold is named with the ones it does.
    affmetrics()
        .args([
            "plot",
            "classes",
            table.to_str().unwrap(),
            "--metric",
            "assd",
            "-o",
        ])
        .arg(d.path().join("z.svg"))
        .assert()
        .code(1)
        .stderr(predicates::str::contains(
            "holds no assd values (it has boundary_iou, hd95)",
        ));
    let intervals = d.path().join("iv.svg");
    affmetrics()
        .args([
            "plot",
            "classes",
            &p("pred.json"),
            "--metric",
            "hd95",
            "--intervals",
            "-o",
        ])
        .arg(&intervals)
        .assert()
        .code(1)
        .stderr(predicates::str::contains(
            "no hd95 intervals (`hd95_ci` keys)",
        ));
    affmetrics()
        .args(["plot", "classes", &p("region.json"), "--metric", "bf", "-o"])
        .arg(d.path().join("x.svg"))
        .assert()
        .code(1)
        .stderr(predicates::str::contains("no bf values"));
    affmetrics()
        .args([
            "plot",
            "classes",
            &p("pred.json"),
            "--metric",
            "assd",
            "--y-range",
            "percent",
            "-o",
        ])
        .arg(d.path().join("y.svg"))
        .assert()
        .code(2)
        .stderr(predicates::str::contains("assd is a distance"));
    assert!(!d.path().join("x.svg").exists() && !d.path().join("y.svg").exists());
}

#[test]
fn aggregate_says_it_cannot_rebuild_the_boundary_measures() {
    let d = tempfile::tempdir().unwrap();
    let (with, without) = (d.path().join("with.csv"), d.path().join("without.csv"));
    score(&[
        "--metrics",
        "all,boundary",
        "--per-image",
        with.to_str().unwrap(),
    ]);
    score(&["--per-image", without.to_str().unwrap()]);
    let aggregate = |file: &std::path::Path, quiet: bool| {
        let mut cmd = affmetrics();
        cmd.args(["aggregate", "--format", "json"]).arg(file);
        if quiet {
            cmd.arg("-q");
        }
        let out = cmd.output().unwrap();
        assert!(
            out.status.success(),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
        (out.stdout, String::from_utf8(out.stderr).unwrap())
    };
    let (doc, err) = aggregate(&with, false);
    assert!(
        err.contains("the boundary columns (biou, bf, hd95, assd) are not aggregated"),
        "{err}"
    );
    assert!(err.contains("--save-state"), "{err}");
    // The region measures are those of the file without the columns.
    let (plain, plain_err) = aggregate(&without, false);
    assert!(!plain_err.contains("boundary"), "{plain_err}");
    let strip = |bytes: &[u8]| {
        let mut v: Value = serde_json::from_slice(bytes).unwrap();
        v.as_object_mut().unwrap().remove("inputs");
        v.as_object_mut().unwrap().remove("input_sha256");
        v
    };
    let (a, b) = (strip(&doc), strip(&plain));
    assert_eq!(a["classes"], b["classes"]);
    assert_eq!(a["mean"], b["mean"]);
    assert!(a["mean"].get("boundary_iou").is_none());
    assert!(aggregate(&with, true).1.is_empty(), "-q silences the note");
}

#[test]
fn a_summary_with_boundary_values_out_of_their_domain_is_refused() {
    let d = tempfile::tempdir().unwrap();
    summaries(d.path());
    let good = read_json(&d.path().join("pred.json"));
    let tampered = [
        (
            "/classes/1/hd95",
            serde_json::json!(-5.0),
            "class 1 (class1) has a boundary value",
        ),
        (
            "/classes/2/boundary_iou",
            serde_json::json!(3.0),
            "class 2 (class2) has a boundary value",
        ),
        (
            "/classes/2/boundary_intersection",
            serde_json::json!(1u64 << 40),
            "class 2 (class2) has a boundary value",
        ),
        (
            "/mean/bf",
            serde_json::json!(1.5),
            "a mean boundary value outside its domain",
        ),
    ];
    for (pointer, value, message) in tampered {
        let mut doc = good.clone();
        *doc.pointer_mut(pointer).unwrap() = value;
        let bad = d.path().join("bad.json");
        std::fs::write(&bad, doc.to_string()).unwrap();
        affmetrics()
            .args(["compare", &format!("--run=A:S={}", bad.display())])
            .arg(format!(
                "--run=B:S={}",
                d.path().join("perfect.json").display()
            ))
            .args(["--metrics", "biou,hd95"])
            .assert()
            .code(1)
            .stderr(predicates::str::contains(message));
    }
}

#[cfg(feature = "plot")]
#[test]
fn a_bootstrapped_sweep_gives_boundary_intervals_against_scale() {
    let d = tempfile::tempdir().unwrap();
    let (gt_root, pred_root) = (d.path().join("gt"), d.path().join("pred"));
    for (masks, out) in [(fixture("gt"), &gt_root), (fixture("pred"), &pred_root)] {
        affmetrics()
            .args(["rescale", "--factors", "0.5,1", "--masks", &masks, "--out"])
            .arg(out)
            .assert()
            .success();
    }
    let csv_path = d.path().join("sweep.csv");
    affmetrics()
        .args(["sweep", "--gt-root", gt_root.to_str().unwrap()])
        .arg(format!("--model=M={}", pred_root.display()))
        .args(["--classes", "4", "--ignore-index", "255", "-q"])
        .args([
            "--metrics",
            "all,boundary",
            "--bootstrap",
            "100",
            "--metric",
            "biou",
            "--out",
        ])
        .arg(&csv_path)
        .assert()
        .success();
    let mut r = csv::Reader::from_path(&csv_path).unwrap();
    let h = r.headers().unwrap().clone();
    let col = |n: &str| {
        h.iter()
            .position(|x| x == n)
            .unwrap_or_else(|| panic!("{n}"))
    };
    let rows: Vec<csv::StringRecord> = r.records().map(Result::unwrap).collect();
    let mean_at_1 = rows
        .iter()
        .find(|x| &x[col("factor")] == "1" && &x[col("class")] == "mean")
        .unwrap();
    // At scale 1 the sweep resamples the fixture's own images with the same seed.
    let whole = json(&["--metrics", "all,boundary", "--bootstrap", "100"]);
    for (m, key) in [("boundary_iou", "boundary_iou_ci"), ("bf", "bf_ci")] {
        for (end, i) in [("lo", 0), ("hi", 1)] {
            let cell: f64 = mean_at_1[col(&format!("{m}_{end}"))].parse().unwrap();
            assert_eq!(Some(cell), whole["mean"][key][i].as_f64(), "{m}_{end}");
        }
    }
    let fig = d.path().join("curve.svg");
    affmetrics()
        .args([
            "plot",
            "sweep",
            csv_path.to_str().unwrap(),
            "--metric",
            "boundary-iou",
            "--intervals",
            "-o",
        ])
        .arg(&fig)
        .assert()
        .success();
}
