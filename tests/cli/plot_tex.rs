//! The pgfplots (`.tex`) figures, checked by structure: a standalone
//! document loading pgfplots, balanced environments, one inline table per
//! model whose rows are the values given, one legend entry per model. When
//! `pdflatex` is on the machine, each document is also compiled.

use std::path::Path;

use affmetrics::plot::{
    BoxSeries, PlotOptions, Target, class_bars, confusion_heatmap, occupancy_boxes, read_confusion,
    sweep_curves,
};

use crate::common::root;

/// `(model, values)` as the plot functions take them.
type Series = Vec<(String, Vec<Option<f64>>)>;

fn series() -> (Vec<String>, Series) {
    let groups = ["grasp", "wrap-grasp", "a_b", "average"]
        .map(String::from)
        .to_vec();
    let series = vec![
        (
            "CNN".to_string(),
            vec![Some(62.5), None, Some(0.0), Some(41.2)],
        ),
        (
            "M2F_AFF & co".to_string(),
            vec![Some(70.25), Some(55.0), Some(12.0), Some(45.75)],
        ),
    ];
    (groups, series)
}

/// Checks the document frame and that every `\begin{x}` has its `\end{x}`
/// in order; returns the text.
fn check_document(path: &Path) -> String {
    let tex = std::fs::read_to_string(path).unwrap();
    assert!(tex.contains("\\documentclass{standalone}"), "{tex}");
    assert!(tex.contains("\\usepackage{pgfplots}"), "{tex}");
    let mut stack: Vec<&str> = Vec::new();
    let mut rest = tex.as_str();
    while let Some(i) = rest.find('\\') {
        rest = &rest[i + 1..];
        for (word, open) in [("begin{", true), ("end{", false)] {
            if let Some(after) = rest.strip_prefix(word) {
                let name = &after[..after.find('}').unwrap()];
                if open {
                    stack.push(name);
                } else {
                    assert_eq!(stack.pop(), Some(name), "{}: unbalanced", path.display());
                }
            }
        }
    }
    assert!(stack.is_empty(), "{}: unclosed {stack:?}", path.display());
    tex
}

/// The rows of each inline `\addplot … table {…}`, header first.
fn tables(tex: &str) -> Vec<Vec<String>> {
    let mut out = Vec::new();
    for block in tex.split("\\addplot[").skip(1) {
        let Some(start) = block.find("] {\n") else {
            continue;
        };
        let body = &block[start + 4..block.find("};").unwrap()];
        out.push(body.lines().map(String::from).collect());
    }
    out
}

fn legend(tex: &str) -> Vec<String> {
    tex.lines()
        .filter_map(|l| l.strip_prefix("\\addlegendentry{"))
        .map(|l| l.trim_end_matches('}').to_string())
        .collect()
}

/// Compiles `path` with pdflatex when it is installed.
fn compiles(path: &Path) {
    let Ok(out) = std::process::Command::new("pdflatex")
        .args(["-interaction=nonstopmode", "-halt-on-error"])
        .arg(path.file_name().unwrap())
        .current_dir(path.parent().unwrap())
        .output()
    else {
        eprintln!(
            "pdflatex not found: {} checked by structure only",
            path.display()
        );
        return;
    };
    assert!(
        out.status.success(),
        "{}: pdflatex failed:\n{}",
        path.display(),
        String::from_utf8_lossy(&out.stdout)
    );
}

fn expected_rows(values: &[Option<f64>]) -> Vec<String> {
    let mut rows = vec!["x y".to_string()];
    rows.extend(values.iter().enumerate().map(|(i, v)| match v {
        Some(v) => format!("{i} {v}"),
        None => format!("{i} nan"),
    }));
    rows
}

#[test]
fn bars_and_curves_carry_their_data_inline() {
    let d = tempfile::tempdir().unwrap();
    let (groups, series) = series();
    let opts = PlotOptions {
        category_label: Some("Scaling factor".into()),
        ..PlotOptions::default()
    };
    let bars = d.path().join("bars.tex");
    class_bars(&groups, &series, "J (%)", &opts, &bars).unwrap();
    let curves = d.path().join("curves.tex");
    sweep_curves(&groups, &series, "Average J (%)", &opts, &curves).unwrap();
    for path in [&bars, &curves] {
        let tex = check_document(path);
        let t = tables(&tex);
        assert_eq!(t.len(), 2, "{}", path.display());
        for (table, (_, values)) in t.iter().zip(&series) {
            assert_eq!(table, &expected_rows(values), "{}", path.display());
        }
        assert_eq!(legend(&tex), ["CNN", "M2F\\_AFF \\& co"]);
        assert!(tex.contains("xticklabels={{grasp},{wrap-grasp},{a\\_b},{average}}"));
        assert!(tex.contains("ylabel={J (\\%)}") || tex.contains("ylabel={Average J (\\%)}"));
        compiles(path);
    }
}

#[test]
fn boxes_and_confusion_documents() {
    let d = tempfile::tempdir().unwrap();
    let boxes = d.path().join("boxes.tex");
    let sets = [
        BoxSeries::new("x0.5", 0.25, 0.9, 1.2, 1.6, 2.3),
        BoxSeries {
            outliers: vec![40.5, 44.0],
            ..BoxSeries::new("x2", 4.1, 13.9, 19.2, 24.6, 36.2)
        },
    ];
    occupancy_boxes(
        &sets,
        "Object occupancy (%)",
        &PlotOptions::default(),
        &boxes,
    )
    .unwrap();
    let tex = check_document(&boxes);
    assert!(tex.contains(
        "lower whisker=0.25, lower quartile=0.9, median=1.2, upper quartile=1.6, upper whisker=2.3"
    ));
    assert!(tex.contains("\nv\n40.5\n44\n};"), "{tex}");
    compiles(&boxes);

    let table = read_confusion(&root().join("fixtures/confusion/normalized_gt.csv")).unwrap();
    let cm = d.path().join("cm.tex");
    let target = Target::file(&cm).unwrap();
    confusion_heatmap(&table, &PlotOptions::default(), &target).unwrap();
    let tex = check_document(&cm);
    // One filled cell per value, and the undefined row hatched and marked.
    assert_eq!(tex.matches("\\fill[").count(), 16);
    assert_eq!(tex.matches("pattern=north east lines").count(), 4);
    assert_eq!(tex.matches("{n/a}").count(), 4);
    assert!(tex.contains("% cell grasp background: 0.0622"));
    compiles(&cm);
}

#[test]
fn undefined_values_and_intervals_in_tex() {
    use affmetrics::plot::{Series, Value, class_bars_to, sweep_curves_to};
    let d = tempfile::tempdir().unwrap();
    let groups = ["grasp", "cut", "average"].map(String::from).to_vec();
    let series = vec![
        Series::new(
            "CNN",
            vec![Value::Number(50.5), Value::Undefined, Value::Number(0.0)],
        )
        .with_intervals(vec![Some([45.0, 55.25]), None, Some([0.0, 3.0])]),
        Series::new(
            "M2F",
            vec![Value::Absent, Value::Number(20.0), Value::Number(30.0)],
        ),
    ];
    let opts = PlotOptions::default();
    for (name, bars) in [("bars.tex", true), ("curves.tex", false)] {
        let path = d.path().join(name);
        let target = Target::file(&path).unwrap();
        if bars {
            class_bars_to(&groups, &series, "J (%)", &opts, &target).unwrap();
        } else {
            sweep_curves_to(&groups, &series, "J (%)", &opts, &target).unwrap();
        }
        let tex = check_document(&path);
        let t = tables(&tex);
        // CNN with error columns (plus = hi - v, minus = v - lo), its n/a
        // marks, then M2F without intervals.
        assert_eq!(
            t[0],
            ["x y ep em", "0 50.5 4.75 5.5", "1 nan nan nan", "2 0 3 0"],
            "{name}"
        );
        assert_eq!(t[1].len(), 2, "{name}: one undefined value: {:?}", t[1]);
        assert!(t[1][1].starts_with("1 "), "{name}: {:?}", t[1]);
        assert_eq!(t[2], expected_rows(&[None, Some(20.0), Some(30.0)]));
        assert!(tex.contains("nodes near coords={n/a}"), "{name}");
        assert!(tex.contains("y error plus=ep, y error minus=em"), "{name}");
        assert_eq!(legend(&tex), ["CNN", "M2F"]);
        compiles(&path);
    }
}
