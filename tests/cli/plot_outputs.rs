//! `affmetrics plot confusion`, `-o -` (standard output with `--format`)
//! and the printed sizes (`--width 8.5cm`, `--dpi`): end to end.

use std::path::Path;

use crate::common::{affmetrics, root};
use predicates::prelude::*;

fn s(p: &Path) -> String {
    p.display().to_string()
}

fn fixture(name: &str) -> String {
    s(&root().join("fixtures/confusion").join(name))
}

/// The `pHYs` chunk of a PNG: (x, y pixels per unit, unit byte).
fn phys(png: &[u8]) -> Option<(u32, u32, u8)> {
    let i = png.windows(4).position(|w| w == b"pHYs")?;
    let d = &png[i + 4..i + 13];
    let be = |b: &[u8]| u32::from_be_bytes([b[0], b[1], b[2], b[3]]);
    Some((be(&d[0..4]), be(&d[4..8]), d[8]))
}

#[test]
fn confusion_heat_map_as_png_svg_and_on_stdout() {
    let d = tempfile::tempdir().unwrap();
    let png = d.path().join("cm.png");
    affmetrics()
        .args([
            "plot",
            "confusion",
            &fixture("umd_counts.csv"),
            "-o",
            &s(&png),
        ])
        .assert()
        .success();
    let img = image::open(&png).unwrap().to_rgb8();
    assert_eq!(img.dimensions(), (800, 500));
    // The darkest shade is the palette's blue: the diagonal cells of a good
    // model are mostly their row.
    assert!(img.pixels().any(|p| {
        let [r, g, b] = p.0;
        r < 40 && (100..140).contains(&g) && b > 160
    }));
    let out = affmetrics()
        .args([
            "plot",
            "confusion",
            &fixture("normalized_gt.csv"),
            "-o",
            "-",
            "--format",
            "svg",
        ])
        .output()
        .unwrap();
    assert!(out.status.success());
    let svg = String::from_utf8(out.stdout).unwrap();
    let doc = roxmltree::Document::parse(&svg).unwrap();
    let texts: Vec<&str> = doc
        .descendants()
        .filter(|n| n.is_element())
        .filter_map(|n| n.text())
        .collect();
    for want in [
        "background",
        "pound",
        "0.98",
        "0.75",
        "n/a",
        "Annotation",
        "Prediction",
    ] {
        assert!(
            texts.iter().any(|t| t.trim() == want),
            "{want} in {texts:?}"
        );
    }
    assert_eq!(texts.iter().filter(|t| t.trim() == "n/a").count(), 4);
    assert!(!Path::new("-").exists());
    // PNG bytes on stdout decode to the same image as the file.
    let out = affmetrics()
        .args([
            "plot",
            "confusion",
            &fixture("umd_counts.csv"),
            "-o",
            "-",
            "--format",
            "png",
        ])
        .output()
        .unwrap();
    assert_eq!(out.stdout, std::fs::read(&png).unwrap());
}

#[test]
fn stdout_needs_a_format_and_bad_matrices_leave_no_file() {
    let d = tempfile::tempdir().unwrap();
    affmetrics()
        .args(["plot", "confusion", &fixture("umd_counts.csv"), "-o", "-"])
        .assert()
        .code(2)
        .stdout(predicate::str::is_empty())
        .stderr(predicate::str::contains("--format png, svg or tex"));
    let bad = d.path().join("ragged.csv");
    std::fs::write(&bad, "gt\\pred,a,b\na,1,2\nb,3\n").unwrap();
    let out = d.path().join("cm.png");
    affmetrics()
        .args(["plot", "confusion", &s(&bad), "-o", &s(&out)])
        .assert()
        .code(1)
        .stderr(predicate::str::contains("ragged.csv"))
        .stderr(predicate::str::contains("line 3"));
    assert!(!out.exists());
    affmetrics()
        .args([
            "plot",
            "confusion",
            &fixture("umd_counts.csv"),
            "-o",
            &s(&d.path().join("cm.svg")),
            "--format",
            "png",
        ])
        .assert()
        .code(2)
        .stderr(predicate::str::contains("contradicts"));
}

#[test]
fn printed_sizes_set_pixels_and_dpi() {
    let d = tempfile::tempdir().unwrap();
    let png = d.path().join("cm.png");
    let run = |extra: &[&str]| {
        let mut args = vec![
            "plot".to_string(),
            "confusion".into(),
            fixture("normalized_gt.csv"),
            "-o".into(),
            s(&png),
        ];
        args.extend(extra.iter().map(|a| a.to_string()));
        affmetrics().args(&args).assert().success();
        std::fs::read(&png).unwrap()
    };
    // 8.5 cm at the default 300 dpi, 5/8 as high.
    let bytes = run(&["--width", "8.5cm"]);
    let img = image::load_from_memory(&bytes).unwrap();
    let inches = 8.5 / 2.54;
    let px = |v: f64| (v * 300.0).round() as u32;
    assert_eq!(
        (img.width(), img.height()),
        (px(inches), px(inches * 5.0 / 8.0))
    );
    // 300 dpi = 11811 pixels per metre (unit 1).
    assert_eq!(phys(&bytes), Some((11811, 11811, 1)));
    let bytes = run(&["--width", "3in", "--height", "2in", "--dpi", "150"]);
    let img = image::load_from_memory(&bytes).unwrap();
    assert_eq!((img.width(), img.height()), (450, 300));
    assert_eq!(phys(&bytes), Some((5906, 5906, 1)));
    // Pixels with --dpi: the size stays, the resolution is recorded.
    let bytes = run(&["--width", "640", "--height", "400", "--dpi", "200"]);
    let img = image::load_from_memory(&bytes).unwrap();
    assert_eq!((img.width(), img.height()), (640, 400));
    assert_eq!(phys(&bytes), Some((7874, 7874, 1)));
    // Without either, no pHYs chunk (as before).
    assert_eq!(phys(&run(&[])), None);
    let tex = d.path().join("cm.tex");
    affmetrics()
        .args([
            "plot",
            "confusion",
            &fixture("normalized_gt.csv"),
            "-o",
            &s(&tex),
            "--width",
            "85mm",
        ])
        .assert()
        .success();
    let text = std::fs::read_to_string(&tex).unwrap();
    assert!(text.contains("width=3.346in"), "{text}");
    affmetrics()
        .args([
            "plot",
            "confusion",
            &fixture("normalized_gt.csv"),
            "-o",
            &s(&png),
            "--width",
            "8cm",
            "--height",
            "400",
        ])
        .assert()
        .code(2)
        .stderr(predicate::str::contains(
            "both be pixels or both printed sizes",
        ));
}

#[test]
fn intervals_come_from_bootstrap_summaries() {
    let d = tempfile::tempdir().unwrap();
    let t = d.path();
    let f = root().join("fixtures/umd-mini");
    let (pred, gt) = (s(&f.join("pred")), s(&f.join("gt")));
    let boot = t.join("boot.json");
    let plain = t.join("plain.json");
    for (json, extra) in [(&boot, vec!["--bootstrap", "100"]), (&plain, vec![])] {
        let mut args = vec!["score", "-q", &pred, &gt, "--preset", "umd", "--json"];
        let j = s(json);
        args.push(&j);
        args.extend(extra);
        affmetrics().args(&args).assert().success();
    }
    let tex = t.join("classes.tex");
    affmetrics()
        .args(["plot", "classes", &s(&boot), "-o", &s(&tex), "--intervals"])
        .assert()
        .success();
    let text = std::fs::read_to_string(&tex).unwrap();
    // The average's row carries the mean's interval, in percent.
    let doc: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&boot).unwrap()).unwrap();
    let mean = &doc["mean"];
    let j = 100.0 * mean["jaccard"].as_f64().unwrap();
    let ci = mean["jaccard_ci"].as_array().unwrap();
    let (lo, hi) = (
        100.0 * ci[0].as_f64().unwrap(),
        100.0 * ci[1].as_f64().unwrap(),
    );
    let classes = doc["classes"].as_array().unwrap().len() - 1;
    let row = text
        .lines()
        .find(|l| l.starts_with(&format!("{classes} ")))
        .unwrap();
    let cells: Vec<f64> = row.split(' ').map(|c| c.parse().unwrap()).collect();
    assert!((cells[1] - j).abs() < 1e-9, "{row} vs {j}");
    assert!((cells[2] - (hi - j)).abs() < 1e-9 && (cells[3] - (j - lo)).abs() < 1e-9);
    // The fixture's `support` is undefined: an n/a stub, not a 0 bar.
    assert!(text.contains("nodes near coords={n/a}"));
    affmetrics()
        .args(["plot", "classes", &s(&plain), "-o", &s(&tex), "--intervals"])
        .assert()
        .code(1)
        .stderr(predicate::str::contains("plain.json"))
        .stderr(predicate::str::contains("--bootstrap"));
    let sweep = t.join("sweep.csv");
    std::fs::write(
        &sweep,
        "model,factor,class,jaccard,precision,recall,fwb\nA,1,mean,0.5,0.5,0.5,0.5\n",
    )
    .unwrap();
    affmetrics()
        .args(["plot", "sweep", &s(&sweep), "-o", &s(&tex), "--intervals"])
        .assert()
        .code(1)
        .stderr(predicate::str::contains(
            "no `jaccard_lo` and `jaccard_hi` columns",
        ));
}

#[test]
fn plots_what_score_confusion_writes() {
    let d = tempfile::tempdir().unwrap();
    let f = root().join("fixtures/umd-mini");
    let (pred, gt) = (s(&f.join("pred")), s(&f.join("gt")));
    for ext in ["csv", "json"] {
        let cm = d.path().join(format!("cm.{ext}"));
        let json = d.path().join("cm_check.json");
        // The file to plot, and the same matrix as JSON to count its nulls.
        for out in [&cm, &json] {
            let o = s(out);
            affmetrics()
                .args([
                    "score",
                    "-q",
                    &pred,
                    &gt,
                    "--preset",
                    "umd",
                    "--confusion",
                    &o,
                ])
                .args(["--confusion-normalize", "pred"])
                .assert()
                .success();
        }
        let doc: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(&json).unwrap()).unwrap();
        let undefined = doc["matrix"]
            .as_array()
            .unwrap()
            .iter()
            .flat_map(|r| r.as_array().unwrap())
            .filter(|v| v.is_null())
            .count();
        let out = affmetrics()
            .args(["plot", "confusion", &s(&cm), "-o", "-", "--format", "svg"])
            .output()
            .unwrap();
        assert!(
            out.status.success(),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
        let svg = String::from_utf8(out.stdout).unwrap();
        let doc2 = roxmltree::Document::parse(&svg).unwrap();
        let texts: Vec<&str> = doc2
            .descendants()
            .filter(|n| n.has_tag_name("text"))
            .filter_map(|n| n.text())
            .collect();
        assert_eq!(
            texts.iter().filter(|t| **t == "n/a").count(),
            undefined,
            "{ext}"
        );
        assert!(texts.contains(&"Share of the column"), "{ext}: {texts:?}");
        for name in doc["rows"].as_array().unwrap() {
            let name = name.as_str().unwrap();
            assert!(texts.iter().filter(|t| **t == name).count() >= 2, "{name}");
        }
    }
}

#[test]
fn values_leave_the_cells_of_large_matrices() {
    let d = tempfile::tempdir().unwrap();
    let names: Vec<String> = (0..21).map(|i| format!("c{i}")).collect();
    let mut csv = format!("gt\\pred,{}\n", names.join(","));
    for (i, n) in names.iter().enumerate() {
        let row: Vec<String> = (0..21).map(|j| (100 * i + j + 7).to_string()).collect();
        csv.push_str(&format!("{n},{}\n", row.join(",")));
    }
    let input = d.path().join("big.csv");
    std::fs::write(&input, csv).unwrap();
    let svg = d.path().join("big.svg");
    affmetrics()
        .args(["plot", "confusion", &s(&input), "-o", &s(&svg)])
        .args(["--width", "1200", "--height", "1000"])
        .assert()
        .success();
    let xml = std::fs::read_to_string(&svg).unwrap();
    let doc = roxmltree::Document::parse(&xml).unwrap();
    let texts: Vec<&str> = doc
        .descendants()
        .filter(|n| n.has_tag_name("text"))
        .filter_map(|n| n.text())
        .collect();
    // 21 classes: names on both axes, no cell values (7 is the first).
    assert!(texts.contains(&"c20"));
    assert!(
        !texts.contains(&"7") && !texts.contains(&"2027"),
        "{texts:?}"
    );
}
