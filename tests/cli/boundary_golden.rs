//! The boundary measures on fixtures/boundary against the values of their
//! reference code (scripts/golden_boundary.py runs the official
//! `mask_to_boundary` and MedPy's `hd95`/`assd`; the command is in
//! fixtures/boundary/expected/README.md).

use predicates::prelude::*;
use serde_json::Value;

use crate::common::{affmetrics, root, write_gray};

fn fixture(sub: &str) -> String {
    root()
        .join("fixtures/boundary")
        .join(sub)
        .display()
        .to_string()
}

fn golden() -> Value {
    let path = root().join("fixtures/boundary/expected/boundary.json");
    serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap()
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

fn ints(v: &Value) -> Vec<u64> {
    v.as_array()
        .unwrap()
        .iter()
        .map(|x| x.as_u64().unwrap())
        .collect()
}

/// The golden runs and the flags that ask for their band width.
const RUNS: [(&str, &[&str]); 3] = [
    ("ratio_0.02", &[]),
    ("ratio_0.05", &["--boundary-ratio", "0.05"]),
    ("px_3", &["--boundary-px", "3"]),
];

#[test]
fn boundary_iou_sums_equal_the_official_mask_to_boundary() {
    let g = golden();
    for (run, flags) in RUNS {
        let want = &g["boundary_iou"][run];
        let (wi, wu) = (ints(&want["intersection"]), ints(&want["union"]));
        let mut args = vec!["--metrics", "boundary"];
        args.extend(flags);
        let doc = json(&args);
        let classes = doc["classes"].as_array().unwrap();
        let mut defined = Vec::new();
        for (c, entry) in classes.iter().enumerate() {
            assert_eq!(entry["boundary_intersection"], wi[c], "{run} class {c}");
            assert_eq!(entry["boundary_union"], wu[c], "{run} class {c}");
            let biou = wi[c] as f64 / wu[c] as f64;
            assert_eq!(
                entry["boundary_iou"].as_f64(),
                Some(biou),
                "{run} class {c}"
            );
            if c > 0 {
                defined.push(biou);
            }
        }
        let mean = defined.iter().sum::<f64>() / defined.len() as f64;
        assert_eq!(doc["mean"]["boundary_iou"].as_f64(), Some(mean), "{run}");
        assert_eq!(doc["config"]["boundary"], want["width"], "{run}");
    }
}

#[test]
fn per_image_biou_is_each_images_own_ratio() {
    let g = golden();
    let d = tempfile::tempdir().unwrap();
    let csv_path = d.path().join("per_image.csv");
    score(&[
        "--metrics",
        "all,boundary",
        "--per-image",
        csv_path.to_str().unwrap(),
    ]);
    let mut r = csv::Reader::from_path(&csv_path).unwrap();
    let h = r.headers().unwrap().clone();
    let tail: Vec<&str> = h.iter().skip(h.len() - 4).collect();
    assert_eq!(tail, ["biou", "bf", "hd95", "assd"]);
    let (ik, ic, ib) = (0, 1, h.len() - 4);
    let mut rows = 0;
    for rec in r.records() {
        let rec = rec.unwrap();
        let class: usize = rec[ic].trim_start_matches("class").parse().unwrap();
        let img = &g["boundary_iou"]["ratio_0.02"]["images"][&rec[ik]];
        let (i, u) = (
            img["intersection"][class].as_u64().unwrap(),
            img["union"][class].as_u64().unwrap(),
        );
        let want = if u == 0 {
            String::new()
        } else {
            (i as f64 / u as f64).to_string()
        };
        assert_eq!(&rec[ib], want, "{} class {class}", &rec[ik]);
        rows += 1;
    }
    assert_eq!(rows, 9 * 4);
}

#[test]
fn undefined_boundary_iou_is_null_and_out_of_the_mean() {
    // Class 3 is in neither mask; class 2 only in the prediction.
    let d = tempfile::tempdir().unwrap();
    write_gray(&d.path().join("gt/a.png"), &[vec![0, 1, 1], vec![0, 1, 1]]);
    write_gray(
        &d.path().join("pred/a.png"),
        &[vec![2, 1, 1], vec![0, 1, 1]],
    );
    let out = affmetrics()
        .args(["score", d.path().join("pred").to_str().unwrap()])
        .args([d.path().join("gt").to_str().unwrap(), "--classes", "4"])
        .args(["--metrics", "boundary", "--format", "json"])
        .output()
        .unwrap();
    assert!(out.status.success());
    let doc: Value = serde_json::from_slice(&out.stdout).unwrap();
    let c = &doc["classes"];
    assert_eq!(c[3]["boundary_iou"], Value::Null);
    assert_eq!(c[3]["boundary_union"], 0);
    assert_eq!(c[2]["boundary_iou"].as_f64(), Some(0.0));
    assert_eq!(c[1]["boundary_iou"].as_f64(), Some(1.0));
    // Mean over classes 1 and 2 (3 is undefined).
    assert_eq!(doc["mean"]["boundary_iou"].as_f64(), Some(0.5));
    assert_eq!(doc["metrics"]["jaccard"], false);
    assert!(c[1].get("jaccard").is_some_and(Value::is_null));
}

/// Every key of the boundary measures in `v`, removed (recursively).
fn without_boundary(mut v: Value) -> Value {
    match &mut v {
        Value::Object(m) => {
            const FAMILY: [&str; 8] = [
                "hd95",
                "assd",
                "distance_images",
                "bf",
                "bf_images",
                "spacing",
                "bf_tolerance",
                "boundary",
            ];
            m.retain(|k, _| !k.starts_with("boundary") && !FAMILY.contains(&k.as_str()));
            for x in m.values_mut() {
                *x = without_boundary(x.take());
            }
        }
        Value::Array(a) => {
            for x in a.iter_mut() {
                *x = without_boundary(x.take());
            }
        }
        _ => {}
    }
    v
}

#[test]
fn all_is_unchanged_and_boundary_only_adds_its_fields() {
    let all = json(&["--metrics", "all"]);
    assert_eq!(without_boundary(all.clone()), all);
    let with = json(&["--metrics", "all,boundary"]);
    assert_ne!(with, all);
    assert_eq!(without_boundary(with), all);
    assert!(!score(&[]).contains("BIoU"));
    let table = score(&["--metrics", "all,boundary"]);
    let header = table.lines().next().unwrap();
    let cols: Vec<&str> = header.split_whitespace().collect();
    assert_eq!(
        cols[cols.len() - 5..],
        ["Fwb", "BIoU", "BF", "HD95", "ASSD"],
        "{header}"
    );
    let csv = score(&["--metrics", "boundary", "--format", "csv"]);
    let tail =
        ",boundary_iou,boundary_intersection,boundary_union,bf,bf_images,hd95,assd,distance_images";
    assert!(csv.lines().next().unwrap().ends_with(tail), "{csv}");
}

#[test]
fn bad_band_widths_are_usage_errors() {
    for (flags, says) in [
        (
            &["--metrics", "boundary", "--boundary-ratio", "0"][..],
            "--boundary-ratio",
        ),
        (
            &["--metrics", "boundary", "--boundary-ratio=-0.1"],
            "--boundary-ratio",
        ),
        (
            &["--metrics", "boundary", "--boundary-ratio", "NaN"],
            "--boundary-ratio",
        ),
        (
            &["--metrics", "boundary", "--boundary-ratio", "inf"],
            "--boundary-ratio",
        ),
        (
            &["--metrics", "boundary", "--boundary-ratio", "1.5"],
            "--boundary-ratio",
        ),
        (
            &["--metrics", "boundary", "--boundary-px", "0"],
            "--boundary-px",
        ),
        (
            &["--metrics", "boundary", "--boundary-px=-3"],
            "--boundary-px",
        ),
        (&["--boundary-px", "3"], "add boundary to --metrics"),
        (
            &[
                "--metrics",
                "boundary",
                "--boundary-px",
                "3",
                "--boundary-ratio",
                "0.1",
            ],
            "cannot be used with",
        ),
    ] {
        affmetrics()
            .args(["score", &fixture("pred"), &fixture("gt"), "--classes", "4"])
            .args(["--ignore-index", "255"])
            .args(flags)
            .assert()
            .code(2)
            .stderr(predicate::str::contains(says));
    }
}

#[test]
fn a_band_wider_than_the_image_takes_every_mask_pixel() {
    // d far beyond the image: every class pixel is boundary, so BIoU is J.
    let doc = json(&["--metrics", "all,boundary", "--boundary-px", "4000000000"]);
    for c in doc["classes"].as_array().unwrap() {
        assert_eq!(c["boundary_intersection"], c["tp"], "{c}");
        assert_eq!(
            c["boundary_union"].as_u64().unwrap(),
            ["tp", "fp", "fn"]
                .iter()
                .map(|k| c[k].as_u64().unwrap())
                .sum::<u64>()
        );
    }
}

#[test]
fn sharded_states_merge_to_the_exact_sums() {
    let d = tempfile::tempdir().unwrap();
    let state = |name: &str, extra: &[&str]| {
        let p = d.path().join(name).display().to_string();
        let mut args = vec!["--metrics", "all,boundary", "--save-state", &p];
        args.extend(extra);
        score(&args);
        p
    };
    let whole = json(&["--metrics", "all,boundary"]);
    let parts = [
        state("s1.json", &["--shard", "1/3"]),
        state("s2.json", &["--shard", "2/3"]),
        state("s3.json", &["--shard", "3/3"]),
    ];
    let merged = d.path().join("merged.json");
    affmetrics()
        .arg("merge")
        .args(&parts)
        .args(["--json", merged.to_str().unwrap()])
        .assert()
        .success();
    let m: Value = serde_json::from_str(&std::fs::read_to_string(&merged).unwrap()).unwrap();
    assert_eq!(m["classes"], whole["classes"]);
    assert_eq!(m["mean"], whole["mean"]);
    // A state without the boundary sums, or with another width, does not merge.
    let plain = {
        let p = d.path().join("plain.json").display().to_string();
        score(&["--shard", "2/3", "--save-state", &p]);
        p
    };
    let wide = state("wide.json", &["--shard", "2/3", "--boundary-px", "5"]);
    for other in [plain, wide] {
        affmetrics()
            .args(["merge", &parts[0], &other, &parts[2]])
            .assert()
            .code(1);
    }
}

/// `|got - want| <= 1e-12` (relative above 1).
fn close(got: f64, want: f64) -> bool {
    (got - want).abs() <= 1e-12 * want.abs().max(1.0)
}

#[test]
fn surface_distances_equal_medpy_per_image_and_on_average() {
    let g = golden();
    for (run, flags) in [
        ("unit", &[][..]),
        ("spacing_0.5_2", &["--spacing", "0.5,2"]),
    ] {
        let want = &g["distances"][run];
        let d = tempfile::tempdir().unwrap();
        let csv_path = d.path().join("per_image.csv");
        let mut args = vec![
            "--metrics",
            "boundary",
            "--per-image",
            csv_path.to_str().unwrap(),
        ];
        args.extend(flags);
        args.extend(["--format", "json"]);
        let doc: Value = serde_json::from_str(&score(&args)).unwrap();
        let mut r = csv::Reader::from_path(&csv_path).unwrap();
        let h = r.headers().unwrap().clone();
        let col = |name: &str| h.iter().position(|x| x == name).unwrap();
        let (ih, ia) = (col("hd95"), col("assd"));
        let mut sums = [[0.0f64; 2]; 4];
        let mut counts = [0u64; 4];
        for rec in r.records() {
            let rec = rec.unwrap();
            let class: usize = rec[1].trim_start_matches("class").parse().unwrap();
            let img = &want[&rec[0]];
            for (i, key) in [(ih, "hd95"), (ia, "assd")] {
                match img[key][class].as_f64() {
                    None => assert_eq!(&rec[i], "", "{run} {} class {class} {key}", &rec[0]),
                    Some(v) => {
                        let got: f64 = rec[i].parse().unwrap();
                        assert!(
                            close(got, v),
                            "{run} {} class {class} {key}: {got} vs {v}",
                            &rec[0]
                        );
                    }
                }
            }
            if let Some(v) = img["hd95"][class].as_f64() {
                sums[class][0] += v;
                sums[class][1] += img["assd"][class].as_f64().unwrap();
                counts[class] += 1;
            }
        }
        for (c, entry) in doc["classes"].as_array().unwrap().iter().enumerate() {
            assert_eq!(entry["distance_images"], counts[c], "{run} class {c}");
            let n = counts[c] as f64;
            assert!(
                close(entry["hd95"].as_f64().unwrap(), sums[c][0] / n),
                "{run} class {c}"
            );
            assert!(
                close(entry["assd"].as_f64().unwrap(), sums[c][1] / n),
                "{run} class {c}"
            );
        }
        assert_eq!(
            doc["config"]["spacing"],
            if flags.is_empty() {
                Value::Null
            } else {
                serde_json::json!([0.5, 2.0])
            }
        );
    }
}

#[test]
fn distances_without_a_shared_class_are_null_never_infinite() {
    // Class 2 only in the prediction, class 3 nowhere, class 1 in both.
    let d = tempfile::tempdir().unwrap();
    write_gray(&d.path().join("gt/a.png"), &[vec![0, 1, 1], vec![0, 1, 1]]);
    write_gray(
        &d.path().join("pred/a.png"),
        &[vec![2, 1, 1], vec![0, 0, 1]],
    );
    let out = affmetrics()
        .args(["score", d.path().join("pred").to_str().unwrap()])
        .args([d.path().join("gt").to_str().unwrap(), "--classes", "4"])
        .args(["--metrics", "boundary", "--format", "json"])
        .output()
        .unwrap();
    assert!(out.status.success());
    let doc: Value = serde_json::from_slice(&out.stdout).unwrap();
    for c in [2, 3] {
        assert_eq!(doc["classes"][c]["hd95"], Value::Null);
        assert_eq!(doc["classes"][c]["assd"], Value::Null);
        assert_eq!(doc["classes"][c]["distance_images"], 0);
    }
    // Class 1: every pixel of both masks is surface (2 rows); the
    // prediction's (1,1) lies one column from the annotation's (1,1)... and
    // every other surface pixel is on the other surface.
    assert_eq!(doc["classes"][1]["distance_images"], 1);
    assert!(doc["classes"][1]["hd95"].as_f64().unwrap() > 0.0);
    assert_eq!(doc["mean"]["hd95"], doc["classes"][1]["hd95"]);
}

#[test]
fn bad_spacings_are_usage_errors() {
    for s in ["0,1", "1", "1,2,3", "-1,1", "nan,1", "inf,1", "a,b"] {
        affmetrics()
            .args(["score", &fixture("pred"), &fixture("gt"), "--classes", "4"])
            .args(["--ignore-index", "255", "--metrics", "boundary"])
            .arg(format!("--spacing={s}"))
            .assert()
            .code(2)
            .stderr(predicate::str::contains("--spacing"));
    }
}

#[test]
fn boundary_f_equals_davis_per_image_and_on_average() {
    let g = golden();
    for (run, flags) in [
        ("tolerance_0.008", &[][..]),
        ("tolerance_2px", &["--bf-tolerance", "2"]),
    ] {
        let want = &g["bf"][run];
        let d = tempfile::tempdir().unwrap();
        let csv_path = d.path().join("per_image.csv");
        let mut args = vec![
            "--metrics",
            "boundary",
            "--per-image",
            csv_path.to_str().unwrap(),
        ];
        args.extend(flags);
        args.extend(["--format", "json"]);
        let doc: Value = serde_json::from_str(&score(&args)).unwrap();
        let mut r = csv::Reader::from_path(&csv_path).unwrap();
        let ib = r.headers().unwrap().iter().position(|x| x == "bf").unwrap();
        let (mut sums, mut counts) = ([0.0f64; 4], [0u64; 4]);
        for rec in r.records() {
            let rec = rec.unwrap();
            let class: usize = rec[1].trim_start_matches("class").parse().unwrap();
            match want[&rec[0]][class].as_f64() {
                None => assert_eq!(&rec[ib], "", "{run} {} class {class}", &rec[0]),
                Some(v) => {
                    let got: f64 = rec[ib].parse().unwrap();
                    assert!(
                        close(got, v),
                        "{run} {} class {class}: {got} vs {v}",
                        &rec[0]
                    );
                    sums[class] += v;
                    counts[class] += 1;
                }
            }
        }
        for (c, entry) in doc["classes"].as_array().unwrap().iter().enumerate() {
            assert_eq!(entry["bf_images"], counts[c], "{run} class {c}");
            let mean = sums[c] / counts[c] as f64;
            assert!(
                close(entry["bf"].as_f64().unwrap(), mean),
                "{run} class {c}"
            );
        }
    }
}

#[test]
fn bad_bf_tolerances_are_usage_errors() {
    for t in ["0", "-0.1", "1.5", "nan", "inf", "1e300"] {
        affmetrics()
            .args(["score", &fixture("pred"), &fixture("gt"), "--classes", "4"])
            .args(["--ignore-index", "255", "--metrics", "boundary"])
            .arg(format!("--bf-tolerance={t}"))
            .assert()
            .code(2)
            .stderr(predicate::str::contains("--bf-tolerance"));
    }
}

#[cfg(feature = "plot")]
#[test]
fn the_html_report_shows_the_boundary_columns_only_when_computed() {
    let d = tempfile::tempdir().unwrap();
    let html = |name: &str, metrics: &str| {
        let out = d.path().join(name);
        affmetrics()
            .args(["report", &fixture("pred"), &fixture("gt"), "--classes", "4"])
            .args([
                "--ignore-index",
                "255",
                "--quiet",
                "--metrics",
                metrics,
                "-o",
            ])
            .arg(&out)
            .assert()
            .success();
        std::fs::read_to_string(out).unwrap()
    };
    let with = html("with.html", "all,boundary");
    for head in ["BIoU", "BF", "HD95", "ASSD"] {
        assert!(
            with.contains(&format!("<th scope=\"col\">{head}</th>")),
            "{head}"
        );
    }
    let without = html("without.html", "all");
    assert!(!without.contains("<th scope=\"col\">BIoU</th>"));
}

#[cfg(feature = "plot")]
#[test]
fn a_sweep_over_the_rescaled_fixture_plots_boundary_iou_against_scale() {
    let d = tempfile::tempdir().unwrap();
    let (gt_root, pred_root) = (d.path().join("gt"), d.path().join("pred"));
    for (masks, out) in [(fixture("gt"), &gt_root), (fixture("pred"), &pred_root)] {
        affmetrics()
            .args([
                "rescale",
                "--factors",
                "0.5,1,2",
                "--masks",
                &masks,
                "--out",
            ])
            .arg(out)
            .assert()
            .success();
    }
    let csv_path = d.path().join("sweep.csv");
    let out = affmetrics()
        .args(["sweep", "--gt-root", gt_root.to_str().unwrap()])
        .arg(format!("--model=M={}", pred_root.display()))
        .args(["--classes", "4", "--ignore-index", "255", "-q"])
        .args([
            "--metrics",
            "all,boundary",
            "--metric",
            "boundary-iou",
            "--out",
        ])
        .arg(&csv_path)
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let mut r = csv::Reader::from_path(&csv_path).unwrap();
    let h = r.headers().unwrap().clone();
    let col = |n: &str| h.iter().position(|x| x == n).unwrap();
    let (ifac, icl, ib) = (col("factor"), col("class"), col("boundary_iou"));
    let rows: Vec<csv::StringRecord> = r.records().map(Result::unwrap).collect();
    let mean_at = |f: &str| -> f64 {
        let row = rows
            .iter()
            .find(|x| &x[ifac] == f && &x[icl] == "mean")
            .unwrap();
        row[ib].parse().unwrap()
    };
    // At scale 1 the sweep scores the fixture itself.
    let whole = json(&["--metrics", "boundary"]);
    assert_eq!(Some(mean_at("1")), whole["mean"]["boundary_iou"].as_f64());
    for f in ["0.5", "2"] {
        assert!((0.0..=1.0).contains(&mean_at(f)), "{f}");
    }
    let fig = d.path().join("curve.svg");
    affmetrics()
        .args([
            "plot",
            "sweep",
            csv_path.to_str().unwrap(),
            "--metric",
            "boundary-iou",
            "-o",
        ])
        .arg(&fig)
        .assert()
        .success();
    let svg = std::fs::read_to_string(&fig).unwrap();
    assert!(svg.contains("BIoU"), "the y axis names the measure");
    // Without boundary in --metrics, the sweep refuses to tabulate it.
    affmetrics()
        .args(["sweep", "--gt-root", gt_root.to_str().unwrap()])
        .arg(format!("--model=M={}", pred_root.display()))
        .args([
            "--classes",
            "4",
            "--ignore-index",
            "255",
            "-q",
            "--metric",
            "biou",
        ])
        .assert()
        .code(2)
        .stderr(predicate::str::contains("not among the --metrics computed"));
}

/// The fixture's masks rewritten as 16-bit PNGs (the widened path).
fn sixteen_bit_copy(dir: &std::path::Path) {
    for sub in ["gt", "pred"] {
        for e in std::fs::read_dir(root().join("fixtures/boundary").join(sub)).unwrap() {
            let path = e.unwrap().path();
            let decoder =
                png::Decoder::new(std::io::BufReader::new(std::fs::File::open(&path).unwrap()));
            let mut reader = decoder.read_info().unwrap();
            let mut buf = vec![0; reader.output_buffer_size().unwrap()];
            let info = reader.next_frame(&mut buf).unwrap();
            let wide: Vec<u8> = buf[..info.buffer_size()]
                .iter()
                .flat_map(|&v| u16::from(v).to_be_bytes())
                .collect();
            crate::common::write_png(
                &dir.join(sub).join(path.file_name().unwrap()),
                info.width as usize,
                info.height as usize,
                png::ColorType::Grayscale,
                png::BitDepth::Sixteen,
                &wide,
            );
        }
    }
}

#[test]
fn sixteen_bit_masks_give_the_same_boundary_measures() {
    let d = tempfile::tempdir().unwrap();
    sixteen_bit_copy(d.path());
    let out = affmetrics()
        .args(["score", d.path().join("pred").to_str().unwrap()])
        .args([d.path().join("gt").to_str().unwrap()])
        .args(["--classes", "4", "--ignore-index", "255", "--quiet"])
        .args(["--metrics", "boundary", "--format", "json"])
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let wide: Value = serde_json::from_slice(&out.stdout).unwrap();
    let narrow = json(&["--metrics", "boundary"]);
    assert_eq!(wide["classes"], narrow["classes"]);
    assert_eq!(wide["mean"], narrow["mean"]);
}

#[test]
fn a_one_pixel_image_is_measured_not_a_crash() {
    let d = tempfile::tempdir().unwrap();
    write_gray(&d.path().join("gt/a.png"), &[vec![1]]);
    write_gray(&d.path().join("pred/a.png"), &[vec![1]]);
    let out = affmetrics()
        .args(["score", d.path().join("pred").to_str().unwrap()])
        .args([d.path().join("gt").to_str().unwrap(), "--classes", "2"])
        .args(["--metrics", "boundary", "--format", "json"])
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let doc: Value = serde_json::from_slice(&out.stdout).unwrap();
    let c = &doc["classes"][1];
    assert_eq!(c["boundary_iou"].as_f64(), Some(1.0));
    assert_eq!(c["hd95"].as_f64(), Some(0.0));
    // seg2bmap never marks the last pixel: both maps empty, DAVIS's F = 1.
    assert_eq!(c["bf"].as_f64(), Some(1.0));
    assert_eq!(doc["classes"][0]["bf"], Value::Null);
}

#[test]
fn a_state_with_tampered_boundary_sums_is_refused() {
    let d = tempfile::tempdir().unwrap();
    let state = d.path().join("s.json");
    score(&[
        "--metrics",
        "boundary",
        "--save-state",
        state.to_str().unwrap(),
    ]);
    let text = std::fs::read_to_string(&state).unwrap();
    let mut v: Value = serde_json::from_str(&text).unwrap();
    // Find the boundary counts wherever the state keeps the accumulator.
    fn tamper(v: &mut Value) -> bool {
        match v {
            Value::Object(m) => {
                if let Some(Value::Array(counts)) = m.get_mut("counts") {
                    if let Some(first) = counts.first_mut().and_then(Value::as_object_mut) {
                        if first.contains_key("intersection") {
                            first.insert("intersection".into(), serde_json::json!(u64::MAX));
                            return true;
                        }
                    }
                }
                m.values_mut().any(tamper)
            }
            Value::Array(a) => a.iter_mut().any(tamper),
            _ => false,
        }
    }
    assert!(tamper(&mut v), "the state holds boundary counts");
    std::fs::write(&state, serde_json::to_string(&v).unwrap()).unwrap();
    affmetrics()
        .args(["merge", state.to_str().unwrap()])
        .assert()
        .code(1)
        .stderr(predicate::str::contains("boundary"));
}
