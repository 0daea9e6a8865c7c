//! `affmetrics plot …` end to end on fixture data: every figure as PNG and
//! SVG, from the files the other commands write, plus the input errors.

use std::path::Path;

use crate::common::{affmetrics, root};
use predicates::prelude::*;

fn run_ok(args: &[&str]) {
    let out = affmetrics().args(args).output().unwrap();
    assert!(
        out.status.success(),
        "{args:?}: {}",
        String::from_utf8_lossy(&out.stderr)
    );
}

fn s(p: &Path) -> String {
    p.display().to_string()
}

fn check_png(path: &Path, w: u32, h: u32) {
    let img = image::open(path).unwrap().to_rgb8();
    assert_eq!(img.dimensions(), (w, h));
    let mut colours: Vec<[u8; 3]> = img.pixels().map(|p| p.0).collect();
    colours.sort();
    colours.dedup();
    assert!(
        colours.len() > 8,
        "{}: only {} colours",
        path.display(),
        colours.len()
    );
}

fn check_svg(path: &Path, texts: &[&str]) {
    let svg = std::fs::read_to_string(path).unwrap();
    let doc = roxmltree::Document::parse(&svg).unwrap();
    let all: String = doc
        .descendants()
        .filter_map(|n| n.text())
        .collect::<Vec<_>>()
        .join("|");
    for t in texts {
        assert!(
            all.contains(t),
            "{}: no text {t:?} in {all}",
            path.display()
        );
    }
}

#[test]
fn every_figure_renders_from_command_outputs() {
    let d = tempfile::tempdir().unwrap();
    let t = d.path();
    let f = root().join("fixtures/umd-mini");
    let (gt, pred) = (s(&f.join("gt")), s(&f.join("pred")));
    run_ok(&[
        "rescale",
        "-q",
        "--factors",
        "0.5,1,2",
        "--masks",
        &gt,
        "--out",
        &s(&t.join("gts")),
    ]);
    run_ok(&[
        "rescale",
        "-q",
        "--factors",
        "0.5,1,2",
        "--masks",
        &pred,
        "--out",
        &s(&t.join("preds")),
    ]);
    run_ok(&[
        "sweep",
        "-q",
        "--gt-root",
        &s(&t.join("gts")),
        "--model",
        &format!("M2F-AFF={}", s(&t.join("preds"))),
        "--preset",
        "umd",
        "--out",
        &s(&t.join("sweep.csv")),
    ]);
    run_ok(&[
        "score",
        "-q",
        &pred,
        &gt,
        "--preset",
        "umd",
        "--json",
        &s(&t.join("a.json")),
    ]);
    run_ok(&[
        "compare",
        "-q",
        "--run",
        &format!("DRNAtt:UMD={}", s(&t.join("a.json"))),
        "--json",
        &s(&t.join("cmp.json")),
    ]);
    for ext in ["png", "svg"] {
        let occ = t.join(format!("occ.{ext}"));
        run_ok(&[
            "plot",
            "occupancy",
            &s(&t.join("gts/occupancy_summary.csv")),
            "-o",
            &s(&occ),
            "--width",
            "640",
            "--height",
            "400",
        ]);
        let tukey = t.join(format!("tukey.{ext}"));
        run_ok(&[
            "plot",
            "occupancy",
            &s(&t.join("gts/occupancy.csv")),
            "-o",
            &s(&tukey),
            "--whiskers",
            "tukey",
        ]);
        let dir = t.join(format!("dir.{ext}"));
        run_ok(&["plot", "occupancy", &gt, "-q", "-o", &s(&dir)]);
        let curve = t.join(format!("curve.{ext}"));
        run_ok(&["plot", "sweep", &s(&t.join("sweep.csv")), "-o", &s(&curve)]);
        let bars = t.join(format!("bars.{ext}"));
        run_ok(&[
            "plot",
            "classes",
            &s(&t.join("cmp.json")),
            "-o",
            &s(&bars),
            "--title",
            "UMD-mini",
        ]);
        let bars2 = t.join(format!("bars2.{ext}"));
        run_ok(&[
            "plot",
            "classes",
            &s(&t.join("a.json")),
            "-o",
            &s(&bars2),
            "--metric",
            "fwb",
        ]);
        if ext == "png" {
            check_png(&occ, 640, 400);
            for p in [&tukey, &dir, &curve, &bars, &bars2] {
                check_png(p, 800, 500);
            }
        } else {
            check_svg(&occ, &["Object occupancy (%)", "original", "x0.5", "x2"]);
            check_svg(
                &curve,
                &["Scaling factor", "Average J (%)", "M2F-AFF", "0.5", "2"],
            );
            check_svg(
                &bars,
                &[
                    "UMD-mini",
                    "DRNAtt",
                    "grasp",
                    "wrap-grasp",
                    "average",
                    "J (%)",
                ],
            );
            check_svg(&bars2, &["Fwb (%)", "a"]);
        }
    }
}

#[test]
fn plot_input_errors() {
    let d = tempfile::tempdir().unwrap();
    let t = d.path();
    let summary = t.join("occupancy_summary.csv");
    std::fs::write(
        &summary,
        "set,n,min,q1,median,q3,max,mean\nx1,3,1,2,3,4,5,3\n",
    )
    .unwrap();
    affmetrics()
        .args([
            "plot",
            "occupancy",
            &s(&summary),
            "-o",
            &s(&t.join("a.pdf")),
        ])
        .assert()
        .code(1)
        .stderr(predicate::str::contains("a.pdf"))
        .stderr(predicate::str::contains(".png, .svg or .tex"));
    affmetrics()
        .args([
            "plot",
            "occupancy",
            &s(&summary),
            "-o",
            &s(&t.join("a.png")),
            "--whiskers",
            "tukey",
        ])
        .assert()
        .code(2)
        .stderr(predicate::str::contains("per-image values"));
    let junk = t.join("junk.csv");
    std::fs::write(&junk, "a,b\n1,2\n").unwrap();
    affmetrics()
        .args(["plot", "occupancy", &s(&junk), "-o", &s(&t.join("b.png"))])
        .assert()
        .code(1)
        .stderr(predicate::str::contains("junk.csv"))
        .stderr(predicate::str::contains("not an occupancy file"));
    affmetrics()
        .args(["plot", "sweep", &s(&junk), "-o", &s(&t.join("c.png"))])
        .assert()
        .code(1)
        .stderr(predicate::str::contains("no column `model`"));
    let bad = t.join("bad.csv");
    std::fs::write(
        &bad,
        "set,n,min,q1,median,q3,max,mean\nx1,3,1,2,oops,4,5,3\n",
    )
    .unwrap();
    affmetrics()
        .args(["plot", "occupancy", &s(&bad), "-o", &s(&t.join("d.png"))])
        .assert()
        .code(1)
        .stderr(predicate::str::contains("line 2"));
    affmetrics()
        .args(["plot", "classes", &s(&junk), "-o", &s(&t.join("e.png"))])
        .assert()
        .code(1)
        .stderr(predicate::str::contains("not valid JSON"));
    assert!(!t.join("a.png").exists() && !t.join("b.png").exists());
}

#[test]
fn occupancy_bins_figure() {
    let d = tempfile::tempdir().unwrap();
    let t = d.path();
    let f = root().join("fixtures/umd-mini");
    let bins = t.join("bins.csv");
    run_ok(&[
        "score",
        "-q",
        &s(&f.join("pred")),
        &s(&f.join("gt")),
        "--preset",
        "umd",
        "--occupancy-bins",
        "0,2,5,10,100",
        "--bins-csv",
        &s(&bins),
    ]);
    let png = t.join("bins.png");
    let svg = t.join("bins.svg");
    run_ok(&[
        "plot",
        "bins",
        &format!("DRNAtt={}", s(&bins)),
        "-o",
        &s(&png),
    ]);
    run_ok(&[
        "plot",
        "bins",
        &format!("DRNAtt={}", s(&bins)),
        &s(&bins),
        "-o",
        &s(&svg),
        "--metric",
        "fwb",
    ]);
    let tex = t.join("bins.tex");
    run_ok(&[
        "plot",
        "bins",
        &format!("DRNAtt={}", s(&bins)),
        "-o",
        &s(&tex),
    ]);
    let text = std::fs::read_to_string(&tex).unwrap();
    assert!(text.contains("\\begin{axis}") && text.contains("\\addlegendentry{DRNAtt}"));
    // Each bin says how many images its bar rests on (the `images` column of
    // the bins CSV: 2, 2, 9 and 7 of the fixture's 20).
    let counts: Vec<String> = std::fs::read_to_string(&bins)
        .unwrap()
        .lines()
        .filter(|l| l.contains(",mean,"))
        .map(|l| l.split(',').nth(2).unwrap().to_string())
        .collect();
    assert_eq!(counts, ["2", "2", "9", "7"]);
    assert!(
        text.contains("xticklabels={{[0, 2) n=2},{[2, 5) n=2},{[5, 10) n=9},{[10, 100] n=7}}"),
        "{text}"
    );
    check_png(&png, 800, 500);
    check_svg(
        &svg,
        &[
            "[0, 2) n=2",
            "[10, 100] n=7",
            "DRNAtt",
            "bins",
            "Average Fwb (%)",
            "Object occupancy of the annotation (%)",
        ],
    );
}

/// `plot classes NAME=FILE` names the model in the legend (it failed with
/// "does not exist"); a file name holding `=` still works as a file; a
/// compare table, which names its own models, refuses a NAME.
#[test]
fn plot_classes_takes_named_models() {
    let d = tempfile::tempdir().unwrap();
    let t = d.path();
    let fx = root().join("fixtures/umd-mini");
    let score = |out: &Path| {
        run_ok(&[
            "score",
            &s(&fx.join("pred")),
            &s(&fx.join("gt")),
            "--preset",
            "umd",
            "-q",
            "--json",
            &s(out),
        ])
    };
    let cnn = t.join("cnn.json");
    let odd = t.join("m=2.json");
    score(&cnn);
    score(&odd);
    let svg = t.join("named.svg");
    run_ok(&[
        "plot",
        "classes",
        &format!("CNN={}", s(&cnn)),
        &format!("M2F-AFF={}", s(&cnn)),
        &s(&odd),
        "-o",
        &s(&svg),
    ]);
    check_svg(&svg, &["CNN", "M2F-AFF", "m=2", "grasp"]);
    let text = std::fs::read_to_string(&svg).unwrap();
    assert!(!text.contains(">cnn<"), "the stem is not the label");
    run_ok(&[
        "compare",
        "-q",
        "--run",
        &format!("A:UMD={}", s(&cnn)),
        "--json",
        &s(&t.join("cmp.json")),
    ]);
    affmetrics()
        .args([
            "plot",
            "classes",
            &format!("X={}", s(&t.join("cmp.json"))),
            "-o",
            &s(&t.join("x.svg")),
        ])
        .assert()
        .code(1)
        .stderr(predicate::str::contains("compare table"));
    assert!(!t.join("x.svg").exists());
    // A name without a file says so (it said " does not exist").
    for kind in ["classes", "bins"] {
        affmetrics()
            .args(["plot", kind, "CNN=", "-o", &s(&t.join("y.svg"))])
            .assert()
            .code(2)
            .stderr(predicate::str::contains("give the file after the name"));
    }
}

/// `rescale --factors …,1,…` writes `x1`, a copy of `original`: the
/// occupancy figure drew two identical boxes. One box now stands for both;
/// sets that differ stay apart.
#[test]
fn plot_occupancy_draws_original_and_an_identical_x1_once() {
    let d = tempfile::tempdir().unwrap();
    let t = d.path();
    let same = t.join("same.csv");
    std::fs::write(
        &same,
        "set,image,occupancy\noriginal,a,1.5\noriginal,b,4\nx1,a,1.5\nx1,b,4\nx2,a,6\nx2,b,16\n",
    )
    .unwrap();
    let svg = t.join("same.svg");
    run_ok(&["plot", "occupancy", &s(&same), "-o", &s(&svg)]);
    check_svg(&svg, &["original = x1", "x2"]);
    let text = std::fs::read_to_string(&svg).unwrap();
    assert!(!text.contains(">x1<"), "x1 drawn on its own");
    // A set named x1 that differs from the original stays a box of its own.
    let other = t.join("other.csv");
    std::fs::write(
        &other,
        "set,image,occupancy\noriginal,a,1.5\noriginal,b,4\nx1,a,1.5\nx1,b,5\n",
    )
    .unwrap();
    let svg = t.join("other.svg");
    run_ok(&["plot", "occupancy", &s(&other), "-o", &s(&svg)]);
    let text = std::fs::read_to_string(&svg).unwrap();
    assert!(
        text.contains(">x1<") && text.contains(">original<"),
        "{text}"
    );
}
