//! `compare` and `sweep` on fixture runs with known best cells.

use std::path::Path;

use crate::common::{affmetrics, root};
use predicates::prelude::*;

fn fixture(sub: &str) -> std::path::PathBuf {
    root().join("fixtures/umd-mini").join(sub)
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

fn copy_dir(from: &Path, to: &Path) {
    for e in std::fs::read_dir(from).unwrap() {
        let p = e.unwrap().path();
        let dest = to.join(p.file_name().unwrap());
        if p.is_dir() {
            std::fs::create_dir_all(&dest).unwrap();
            copy_dir(&p, &dest);
        } else {
            std::fs::create_dir_all(to).unwrap();
            std::fs::copy(&p, &dest).unwrap();
        }
    }
}

/// Two runs on one test set: the fixture predictions ("Model") and the
/// annotations scored against themselves ("Oracle", perfect where defined).
fn two_runs(dir: &Path) -> (String, String) {
    let model = dir.join("model.json");
    let oracle = dir.join("oracle.json");
    let (p, g) = (fixture("pred"), fixture("gt"));
    run_ok(&[
        "score",
        "-q",
        "--preset",
        "umd",
        p.to_str().unwrap(),
        g.to_str().unwrap(),
        "--json",
        model.to_str().unwrap(),
    ]);
    run_ok(&[
        "score",
        "-q",
        "--preset",
        "umd",
        g.to_str().unwrap(),
        g.to_str().unwrap(),
        "--json",
        oracle.to_str().unwrap(),
    ]);
    (model.display().to_string(), oracle.display().to_string())
}

#[test]
fn compare_marks_the_best_cells() {
    let d = tempfile::tempdir().unwrap();
    let (model, oracle) = two_runs(d.path());
    let md = run_ok(&[
        "compare",
        "-q",
        "--run",
        &format!("Model:UMD-mini={model}"),
        "--run",
        &format!("Oracle:UMD-mini={oracle}"),
        "--metrics",
        "jaccard",
        "--format",
        "markdown",
    ]);
    let lines: Vec<&str> = md.lines().collect();
    assert_eq!(
        lines[0],
        "| test set | model | grasp J | cut J | scoop J | contain J | pound J | support J | wrap-grasp J | overall J |"
    );
    // Model: scoop J is 0 (predicted, never annotated) and the oracle's scoop
    // J is undefined, so the model's 0.00 has nothing to beat and is not
    // bold; support is undefined for both: undefined is `n/a` (`-` is for a
    // class the run does not have).
    assert_eq!(
        lines[2],
        "| **UMD-mini** | Model | 53.20 | 60.75 | 0.00 | 56.85 | 0.00 | n/a | 74.35 | 40.86 |"
    );
    assert_eq!(
        lines[3],
        "|  | Oracle | **100.00** | **100.00** | n/a | **100.00** | **100.00** | n/a | **100.00** | **100.00** |"
    );
    let text = run_ok(&[
        "compare",
        "-q",
        "--run",
        &format!("Model:UMD-mini={model}"),
        "--run",
        &format!("Oracle:UMD-mini={oracle}"),
    ]);
    assert!(text.contains("100.00*"), "{text}");
    let csv = run_ok(&[
        "compare",
        "-q",
        "--run",
        &format!("Model:S={model}"),
        "--run",
        &format!("Oracle:S={oracle}"),
        "--format",
        "csv",
    ]);
    assert!(
        csv.contains("S,Oracle,grasp,jaccard,1,true,false\n"),
        "{csv}"
    );
    assert!(
        csv.contains("S,Model,overall,jaccard,0.4085789285439376,false,false\n"),
        "{csv}"
    );
}

#[test]
fn compare_latex_snapshot() {
    let d = tempfile::tempdir().unwrap();
    let (model, oracle) = two_runs(d.path());
    let tex = run_ok(&[
        "compare",
        "-q",
        "--run",
        &format!("Model_A:UMD & co={model}"),
        "--run",
        &format!("Oracle:UMD & co={oracle}"),
        "--metrics",
        "precision,recall,jaccard",
        "--format",
        "latex",
    ]);
    // Read by hand once; the structure a paper needs: booktabs rules, one
    // \cmidrule per class, a \multirow test-set label, escaped names, bold best.
    let expected_start = "\\begin{tabular}{@{}lr rrr rrr rrr rrr rrr rrr rrr r @{}}\n\\toprule\nTesting set & Model & \\multicolumn{3}{c}{\\textit{grasp}} & \\multicolumn{3}{c}{\\textit{cut}} & \\multicolumn{3}{c}{\\textit{scoop}} & \\multicolumn{3}{c}{\\textit{contain}} & \\multicolumn{3}{c}{\\textit{pound}} & \\multicolumn{3}{c}{\\textit{support}} & \\multicolumn{3}{c}{\\textit{wrap-grasp}} & \\multicolumn{1}{c}{\\textit{overall}} \\\\\n\\cmidrule(lr){3-5}\\cmidrule(lr){6-8}\\cmidrule(lr){9-11}\\cmidrule(lr){12-14}\\cmidrule(lr){15-17}\\cmidrule(lr){18-20}\\cmidrule(lr){21-23}\n";
    assert!(tex.starts_with(expected_start), "{tex}");
    assert!(
        tex.contains(
            "\\midrule\n\\multirow{2}{*}{UMD \\& co}\n & Model\\_A & 61.12 & 80.41 & 53.20 &"
        ),
        "{tex}"
    );
    assert!(
        tex.contains(" & Oracle & \\textbf{100.00} & \\textbf{100.00} & \\textbf{100.00} &"),
        "{tex}"
    );
    assert!(tex.ends_with("\\end{tabular}\n"));
    for rule in ["\\toprule", "\\midrule", "\\bottomrule"] {
        assert_eq!(tex.matches(rule).count(), 1, "{rule}");
    }
    let opens = tex.matches('{').count() - tex.matches("\\{").count();
    let closes = tex.matches('}').count() - tex.matches("\\}").count();
    assert_eq!(opens, closes, "balanced braces");
    // Every body row has the header's number of cells.
    for line in tex.lines().filter(|l| l.starts_with(" & ")) {
        assert_eq!(line.matches(" & ").count(), 23, "{line}");
    }
}

#[test]
fn compare_errors() {
    let d = tempfile::tempdir().unwrap();
    let (model, _) = two_runs(d.path());
    affmetrics()
        .args(["compare", "--run", "no-equals-sign"])
        .assert()
        .code(2);
    affmetrics()
        .args([
            "compare",
            "--run",
            &format!("A:S={model}"),
            "--run",
            &format!("A:S={model}"),
        ])
        .assert()
        .code(2)
        .stderr(predicate::str::contains("given twice"));
    affmetrics()
        .args([
            "compare",
            "--run",
            &format!("A:S={model}"),
            "--metrics",
            "accuracy",
        ])
        .assert()
        .code(2)
        .stderr(predicate::str::contains(
            "invalid value 'accuracy' for '--metrics",
        ));
    let junk = d.path().join("junk.json");
    std::fs::write(&junk, "[1, 2]").unwrap();
    affmetrics()
        .args(["compare", "--run", &format!("A:S={}", junk.display())])
        .assert()
        .code(1)
        .stderr(predicate::str::contains("junk.json"))
        .stderr(predicate::str::contains("not an affmetrics summary"));
    // Runs labelled with the same test set but made on different annotations.
    let other = d.path().join("other.json");
    let half = d.path().join("half");
    copy_dir(&fixture("gt/knife_01"), &half);
    run_ok(&[
        "score",
        "-q",
        "--preset",
        "umd",
        half.to_str().unwrap(),
        half.to_str().unwrap(),
        "--json",
        other.to_str().unwrap(),
    ]);
    affmetrics()
        .args([
            "compare",
            "--run",
            &format!("A:S={model}"),
            "--run",
            &format!("B:S={}", other.display()),
        ])
        .assert()
        .success()
        .stderr(predicate::str::contains("did not see the same files"));
}

#[test]
fn sweep_tabulates_mean_jaccard_per_factor() {
    let d = tempfile::tempdir().unwrap();
    let gt_root = d.path().join("scales");
    let pred_root = d.path().join("preds");
    for set in ["x1", "x2", "x0.5"] {
        copy_dir(&fixture("gt"), &gt_root.join(set).join("masks"));
    }
    // The model's predictions: the fixture at x1, perfect at x2 (in a
    // `masks` subfolder, as `rescale --masks` writes), missing at x0.5.
    copy_dir(&fixture("pred"), &pred_root.join("x1"));
    copy_dir(&fixture("gt"), &pred_root.join("x2").join("masks"));
    let (g, p) = (
        gt_root.display().to_string(),
        pred_root.display().to_string(),
    );
    affmetrics()
        .args([
            "sweep",
            "--gt-root",
            &g,
            "--model",
            &format!("M={p}"),
            "--preset",
            "umd",
            "-q",
        ])
        .assert()
        .code(1)
        .stderr(predicate::str::contains("x0.5"))
        .stderr(predicate::str::contains("--allow-missing"));
    let out_csv = d.path().join("sweep.csv");
    let pgf = d.path().join("sweep.txt");
    run_ok(&[
        "sweep",
        "--gt-root",
        &g,
        "--model",
        &format!("M={p}"),
        "--model",
        &format!("Same={p}"),
        "--preset",
        "umd",
        "-q",
        "--allow-missing",
        "--out",
        out_csv.to_str().unwrap(),
        "--pgfplots",
        pgf.to_str().unwrap(),
        "--metrics",
        "jaccard",
    ]);
    let table = std::fs::read_to_string(&pgf).unwrap();
    assert_eq!(
        table,
        "CoID factor M Same\n1 0.5 nan nan\n2 1 40.86 40.86\n3 2 100.00 100.00\n"
    );
    let csv = std::fs::read_to_string(&out_csv).unwrap();
    assert!(csv.starts_with("model,factor,class,jaccard,precision,recall,fwb\n"));
    assert!(csv.contains("M,1,mean,0.4085789285439376,"), "{csv}");
    assert_eq!(csv.lines().count(), 1 + 2 * 2 * 9);
    // `--pgfplots -`: the table on stdout in place of the printed one, and
    // the CSV file written as before.
    std::fs::remove_file(&out_csv).unwrap();
    let printed = run_ok(&[
        "sweep",
        "--gt-root",
        &g,
        "--model",
        &format!("M={p}"),
        "--model",
        &format!("Same={p}"),
        "--preset",
        "umd",
        "-q",
        "--allow-missing",
        "--out",
        out_csv.to_str().unwrap(),
        "--pgfplots",
        "-",
        "--metrics",
        "jaccard",
    ]);
    assert_eq!(printed, table);
    assert_eq!(std::fs::read_to_string(&out_csv).unwrap(), csv);
    assert!(!d.path().join("-").exists());

    // `--bootstrap`: interval columns, the same intervals as `score
    // --bootstrap` of that set, and what `plot sweep --intervals` draws.
    let boot_csv = d.path().join("boot.csv");
    run_ok(&[
        "sweep",
        "--gt-root",
        &g,
        "--model",
        &format!("M={p}"),
        "--preset",
        "umd",
        "-q",
        "--allow-missing",
        "--out",
        boot_csv.to_str().unwrap(),
        "--bootstrap",
        "200",
    ]);
    let boot = std::fs::read_to_string(&boot_csv).unwrap();
    let header: Vec<&str> = boot.lines().next().unwrap().split(',').collect();
    assert_eq!(&header[7..9], &["jaccard_lo", "jaccard_hi"], "{header:?}");
    let mean_x1: Vec<&str> = boot
        .lines()
        .find(|l| l.starts_with("M,1,mean,"))
        .unwrap()
        .split(',')
        .collect();
    let (pf, gf) = (
        fixture("pred").display().to_string(),
        fixture("gt").display().to_string(),
    );
    let json: serde_json::Value = serde_json::from_str(&run_ok(&[
        "score",
        &pf,
        &gf,
        "--preset",
        "umd",
        "-q",
        "--bootstrap",
        "200",
        "--json",
        "-",
    ]))
    .unwrap();
    let ci = json["mean"]["jaccard_ci"].as_array().unwrap();
    assert_eq!(mean_x1[7].parse::<f64>().unwrap(), ci[0].as_f64().unwrap());
    assert_eq!(mean_x1[8].parse::<f64>().unwrap(), ci[1].as_f64().unwrap());
    let fig = d.path().join("curve.svg");
    run_ok(&[
        "plot",
        "sweep",
        boot_csv.to_str().unwrap(),
        "--intervals",
        "-o",
        fig.to_str().unwrap(),
    ]);
    assert!(fig.exists());
}

#[test]
fn compare_paired_marks_significant_best_cells() {
    let s = root().join("fixtures/stats");
    let run = |m: &str, f: &str| format!("{m}:UMD={}", s.join(f).display());
    let md = run_ok(&[
        "compare",
        "-q",
        "--paired",
        "--preset",
        "umd",
        "--metrics",
        "jaccard",
        "--format",
        "markdown",
        "--run",
        &run("A", "umd_a.csv"),
        "--run",
        &run("B", "umd_b.csv"),
        "--run",
        &run("W", "umd_worse.csv"),
    ]);
    let row = |m: &str| {
        md.lines()
            .find(|l| l.contains(&format!("| {m} |")))
            .unwrap()
            .to_string()
    };
    // grasp: A (53.20) beats B (50.22) with paired bootstrap p = 0.004 (see
    // `significance` on the same files); cut: B's 0.5-point lead is noise.
    assert!(row("A").contains("| **53.20**† |"), "{md}");
    assert!(row("B").contains("| **61.28** |"), "{md}");
    assert!(md.contains("† significantly better than the runner-up"));
    // Corrected for the number of tested best cells (Holm by default).
    assert!(
        md.contains("Holm's correction over the 6 tested best cells"),
        "{md}"
    );
    let csv = run_ok(&[
        "compare",
        "-q",
        "--paired",
        "--preset",
        "umd",
        "--metrics",
        "jaccard",
        "--format",
        "csv",
        "--run",
        &run("A", "umd_a.csv"),
        "--run",
        &run("B", "umd_b.csv"),
    ]);
    assert!(
        csv.contains("UMD,A,grasp,jaccard,0.5319840689262781,true,true\n"),
        "{csv}"
    );
    assert!(csv.contains("UMD,B,cut,jaccard,"), "{csv}");
    // The JSON carries, per tested best cell, the runner-up, the test and
    // its p-value (the same as `significance` gives on these files).
    let json = run_ok(&[
        "compare",
        "-q",
        "--paired",
        "--preset",
        "umd",
        "--metrics",
        "jaccard",
        "--format",
        "json",
        "--run",
        &run("A", "umd_a.csv"),
        "--run",
        &run("B", "umd_b.csv"),
    ]);
    let doc: serde_json::Value = serde_json::from_str(&json).unwrap();
    let rows = &doc["comparison"]["groups"][0]["rows"];
    let grasp = &rows[0]["cells"][0];
    assert_eq!(grasp["significant"], true, "{json}");
    assert_eq!(grasp["paired"]["runner_up"], "B", "{json}");
    assert_eq!(grasp["paired"]["test"], "paired bootstrap", "{json}");
    let p = grasp["paired"]["p_value"].as_f64().unwrap();
    assert!(p > 0.0 && p < 0.05, "{json}");
    // The adjusted p-values are Holm's over every tested cell of the table.
    assert_eq!(grasp["paired"]["correction"], "holm", "{json}");
    let tested: Vec<&serde_json::Value> = doc["comparison"]["groups"][0]["rows"]
        .as_array()
        .unwrap()
        .iter()
        .flat_map(|r| r["cells"].as_array().unwrap())
        .filter_map(|c| c.get("paired"))
        .collect();
    let raw: Vec<Option<f64>> = tested.iter().map(|t| t["p_value"].as_f64()).collect();
    let adjusted = affmetrics::stats::adjust_p_values(&raw, affmetrics::stats::Correction::Holm);
    for (t, a) in tested.iter().zip(adjusted) {
        assert_eq!(t["p_adjusted"].as_f64(), a, "{t}");
    }
    let cut = &rows[1]["cells"][1];
    assert_eq!(cut["significant"], false, "{json}");
    assert!(cut["paired"]["p_value"].as_f64().unwrap() >= 0.05, "{json}");
    assert!(
        rows[1]["cells"][0].get("paired").is_none(),
        "only best cells are tested"
    );
    let d = tempfile::tempdir().unwrap();
    let (model, _) = two_runs(d.path());
    affmetrics()
        .args(["compare", "--paired", "--run", &format!("A:S={model}")])
        .assert()
        .code(2)
        .stderr(predicate::str::contains("--paired needs per-image values"));
}

#[test]
fn compare_tells_a_missing_class_from_an_undefined_value() {
    let d = crate::common::tiny_dataset();
    let summary = |names: &str, out: &str| {
        let p = d.path().join(out);
        crate::common::affmetrics()
            .current_dir(d.path())
            .args([
                "score",
                "pred",
                "gt",
                "-q",
                "--class-names",
                names,
                "--json",
            ])
            .arg(&p)
            .assert()
            .success();
        p.display().to_string()
    };
    let (a, b) = (summary("bg,x,y", "a.json"), summary("bg,x,z", "b.json"));
    let md = run_ok(&[
        "compare",
        "-q",
        "--run",
        &format!("A:T={a}"),
        "--run",
        &format!("B:T={b}"),
        "--metrics",
        "jaccard",
        "--format",
        "markdown",
    ]);
    let row = |name: &str| {
        md.lines()
            .find(|l| l.contains(&format!("| {name} |")))
            .unwrap()
            .to_string()
    };
    // Columns x, y, z, overall: A has no z, B has no y; the overall mean of a
    // run lacking a class is not available either. A value alone in its
    // column has nothing to beat: only x, where both runs have one, is bold.
    assert!(
        row("A").ends_with("| **100.00** | 100.00 | - | - |"),
        "{md}"
    );
    assert!(
        row("B").ends_with("| **100.00** | - | 100.00 | - |"),
        "{md}"
    );
    assert!(
        md.contains("n/a: undefined; `-`: no such class in the run"),
        "{md}"
    );
}

/// A 0.00 beside n/a is not "best": a value wins only against another
/// defined one (it was bold, and so was its overall cell).
#[test]
fn compare_bolds_only_among_defined_values() {
    let d = tempfile::tempdir().unwrap();
    // One 4-pixel image annotated all background. A predicts 3 cup pixels
    // (cup J = 0, defined); B predicts none (cup J undefined).
    let a = d.path().join("a.csv");
    let b = d.path().join("b.csv");
    std::fs::write(
        &a,
        "image,class,tp,fp,fn,tn,iou\na,bg,1,0,3,0,\na,cup,0,3,0,1,\n",
    )
    .unwrap();
    std::fs::write(
        &b,
        "image,class,tp,fp,fn,tn,iou\na,bg,4,0,0,0,\na,cup,0,0,0,4,\n",
    )
    .unwrap();
    let ra = format!("A:S={}", a.display());
    let rb = format!("B:S={}", b.display());
    let md = run_ok(&[
        "compare",
        "--run",
        &ra,
        "--run",
        &rb,
        "--metrics",
        "jaccard",
        "--format",
        "markdown",
    ]);
    assert!(md.contains("| **S** | A | 0.00 | 0.00 |"), "{md}");
    assert!(!md.contains("**0.00**"), "{md}");
    assert!(md.contains("best of the defined values"), "{md}");
    let json = run_ok(&[
        "compare",
        "--run",
        &ra,
        "--run",
        &rb,
        "--metrics",
        "jaccard",
        "--format",
        "json",
    ]);
    let doc: serde_json::Value = serde_json::from_str(&json).unwrap();
    for row in doc["comparison"]["groups"][0]["rows"].as_array().unwrap() {
        for cell in row["cells"].as_array().unwrap() {
            assert_eq!(cell["best"], false, "{json}");
        }
    }
}
