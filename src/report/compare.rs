//! Renderers of comparison tables: text, Markdown, LaTeX (booktabs), CSV, JSON.

use super::CsvDoc;
use crate::compare::{Cell, CompareTable, Measure};
use crate::text::{latex_escape, percent};

/// A value in percent (a distance with two decimals); `n/a` when the run
/// has it but it is undefined, `-` when the run has no such class.
fn cell_text(c: &Cell, m: Measure) -> String {
    match c.value {
        Some(v) if !m.is_fraction() => format!("{v:.2}"),
        Some(_) => percent(c.value),
        None if c.absent => "-".to_string(),
        None => "n/a".to_string(),
    }
}

/// The cells of a row with the measure of each column.
fn cells_with_measures<'a>(
    t: &'a CompareTable,
    cells: &'a [Cell],
) -> impl Iterator<Item = (&'a Cell, Measure)> + 'a {
    cells
        .iter()
        .enumerate()
        .map(|(i, c)| (c, t.column(i).metric))
}

/// `" HD95 and ASSD: distances in pixels (or --spacing units), lower is
/// best."`-like words for the legends, when the table shows a distance.
fn distance_note(t: &CompareTable) -> &'static str {
    let shown = t.metrics.iter().chain([&t.overall]);
    if shown.clone().any(|m| !m.is_fraction()) {
        "HD95 and ASSD in pixels or --spacing units, the smallest best"
    } else {
        ""
    }
}

/// Header cells: `Testing set, Model, <class>:<metric>…, overall:<metric>`.
fn flat_header(t: &CompareTable) -> Vec<String> {
    let mut h = vec!["test set".to_string(), "model".to_string()];
    for c in &t.classes {
        for m in &t.metrics {
            h.push(format!("{c} {}", m.short()));
        }
    }
    h.push(format!("overall {}", t.overall.short()));
    h
}

/// An aligned text table; the best value of each column within a test set is
/// followed by `*`.
pub fn compare_text(t: &CompareTable) -> String {
    let header = flat_header(t);
    let mut rows: Vec<Vec<String>> = Vec::new();
    let mut group_starts = Vec::new();
    for g in &t.groups {
        group_starts.push(rows.len());
        for (i, r) in g.rows.iter().enumerate() {
            let mut row = vec![
                if i == 0 {
                    g.test_set.clone()
                } else {
                    String::new()
                },
                r.model.clone(),
            ];
            row.extend(cells_with_measures(t, &r.cells).map(|(c, m)| {
                let mut s = cell_text(c, m);
                s.push(if c.best { '*' } else { ' ' });
                if c.significant {
                    s.push('†');
                }
                s
            }));
            rows.push(row);
        }
    }
    let widths: Vec<usize> = (0..header.len())
        .map(|i| {
            rows.iter()
                .map(|r| r[i].chars().count())
                .chain([header[i].chars().count() + usize::from(i >= 2)])
                .max()
                .unwrap_or(0)
        })
        .collect();
    let line = |cells: &[String], header_row: bool| {
        let parts: Vec<String> = cells
            .iter()
            .enumerate()
            .map(|(i, c)| {
                if i < 2 {
                    format!("{c:<w$}", w = widths[i])
                } else if header_row {
                    format!("{c:>w$}", w = widths[i] - 1) + " "
                } else {
                    format!("{c:>w$}", w = widths[i])
                }
            })
            .collect();
        parts.join("  ").trim_end().to_string()
    };
    let rule = "-".repeat(widths.iter().sum::<usize>() + 2 * (widths.len() - 1));
    let mut out = line(&header, true) + "\n";
    for (i, r) in rows.iter().enumerate() {
        if group_starts.contains(&i) {
            out.push_str(&rule);
            out.push('\n');
        }
        out.push_str(&line(r, false));
        out.push('\n');
    }
    let distances = match distance_note(t) {
        "" => String::new(),
        note => format!(", {note}"),
    };
    out.push_str(&format!(
        "values in %{distances}; * best of the defined values in its column within a test set; n/a undefined; - no such class in the run; overall = mean {} over the classes{}\n",
        t.overall.short(),
        significance_note(t)
    ));
    out
}

/// A Markdown table; the best values are in bold.
pub fn compare_markdown(t: &CompareTable) -> String {
    let header = flat_header(t);
    let mut out = format!("| {} |\n", header.join(" | "));
    let align: Vec<&str> = (0..header.len())
        .map(|i| if i < 2 { ":---" } else { "---:" })
        .collect();
    out.push_str(&format!("| {} |\n", align.join(" | ")));
    for g in &t.groups {
        for (i, r) in g.rows.iter().enumerate() {
            let mut cells = vec![
                if i == 0 {
                    format!("**{}**", md_escape(&g.test_set))
                } else {
                    String::new()
                },
                md_escape(&r.model),
            ];
            cells.extend(cells_with_measures(t, &r.cells).map(|(c, m)| {
                let s = cell_text(c, m);
                let s = if c.best { format!("**{s}**") } else { s };
                if c.significant { format!("{s}†") } else { s }
            }));
            out.push_str(&format!("| {} |\n", cells.join(" | ")));
        }
    }
    let distances = match distance_note(t) {
        "" => String::new(),
        note => format!(" {note}."),
    };
    out.push_str(&format!(
        "\nValues in %.{distances} **Bold**: best of the defined values in its column within a test set. n/a: undefined; `-`: no such class in the run. Overall: mean {} over the classes{}.\n",
        t.overall.short(),
        significance_note(t)
    ));
    out
}

fn md_escape(s: &str) -> String {
    s.replace('|', "\\|")
}

/// The key sentence for significance marks, when any cell has one.
fn significance_note(t: &CompareTable) -> String {
    let unit = paired_unit(t);
    if any_significant(t) {
        format!(
            "; † significantly better than the runner-up (paired test{unit}{})",
            correction_note(t)
        )
    } else if !unit.is_empty() {
        // Only with --group-by: say what the tests resampled even when they
        // found nothing (without it the legend stays as it was).
        format!("; paired tests{unit}: no best value significantly better than the runner-up")
    } else {
        String::new()
    }
}

/// `"; Holm's correction over the 8 tested best cells"` when the tests were
/// corrected, `""` otherwise (or when no correction is recorded).
fn correction_note(t: &CompareTable) -> String {
    let tests: Vec<&crate::compare::CellTest> = t
        .groups
        .iter()
        .flat_map(|g| &g.rows)
        .flat_map(|r| &r.cells)
        .filter_map(|c| c.paired.as_ref())
        .collect();
    match tests.first().and_then(|c| c.correction) {
        Some(c) if c != crate::stats::Correction::None => format!(
            "; {} over the {} tested best cells",
            c.describe(),
            tests.iter().filter(|c| c.p_value.is_some()).count()
        ),
        _ => String::new(),
    }
}

fn any_significant(t: &CompareTable) -> bool {
    t.groups
        .iter()
        .flat_map(|g| &g.rows)
        .flat_map(|r| &r.cells)
        .any(|c| c.significant)
}

/// `" over 12 groups (dir:1) of images"` when the paired tests resampled
/// whole groups (`--group-by`; every distinct count once), else empty.
fn paired_unit(t: &CompareTable) -> String {
    let mut units: Vec<String> = Vec::new();
    for test in t
        .groups
        .iter()
        .flat_map(|g| &g.rows)
        .flat_map(|r| &r.cells)
        .filter_map(|c| c.paired.as_ref())
    {
        if let (Some(unit), Some(groups)) = (&test.resampling_unit, test.groups) {
            let u = crate::stats::ResamplingUnit {
                unit: unit.clone(),
                groups: Some(groups),
            }
            .describe();
            if !units.contains(&u) {
                units.push(u);
            }
        }
    }
    if units.is_empty() {
        String::new()
    } else {
        format!(" over {}", units.join(", "))
    }
}

fn latex_metric(m: Measure) -> &'static str {
    use crate::summary::Metric;
    match m {
        Measure::Region(Metric::Precision) => "$P$",
        Measure::Region(Metric::Recall) => "$R$",
        Measure::Region(Metric::Jaccard) => "$J$",
        Measure::Region(Metric::Dice) => "Dice",
        Measure::Region(Metric::Fwb) => "$F^w_\\beta$",
        Measure::BoundaryIou => "BIoU",
        Measure::Bf => "BF",
        Measure::Hd95 => "HD95",
        Measure::Assd => "ASSD",
    }
}

/// The legend's key to a measure.
fn latex_key(m: Measure) -> &'static str {
    use crate::summary::Metric;
    match m {
        Measure::Region(Metric::Precision) => "P: per-class precision",
        Measure::Region(Metric::Recall) => "R: per-class recall",
        Measure::Region(Metric::Jaccard) => "J: per-class Jaccard index",
        Measure::Region(Metric::Dice) => "Dice: per-class Dice coefficient",
        Measure::Region(Metric::Fwb) => "$F^w_\\beta$: weighted F-beta measure",
        Measure::BoundaryIou => "BIoU: per-class Boundary IoU",
        Measure::Bf => "BF: per-class boundary F-score",
        Measure::Hd95 => "HD95: per-class 95th-percentile Hausdorff distance (px, lower is better)",
        Measure::Assd => "ASSD: per-class average symmetric surface distance (px, lower is better)",
    }
}

/// A LaTeX `tabular` in the paper's style: booktabs rules, class headers
/// spanning their measures with `\cmidrule`, `\multirow` test-set labels,
/// bold best values and a key line. Needs `booktabs` and `multirow`.
pub fn compare_latex(t: &CompareTable) -> String {
    let k = t.metrics.len();
    let ncols = 2 + t.classes.len() * k + 1;
    let mut spec = String::from("@{}lr");
    for _ in &t.classes {
        spec.push(' ');
        spec.push_str(&"r".repeat(k));
    }
    spec.push_str(" r @{}");
    let mut out = format!("\\begin{{tabular}}{{{spec}}}\n\\toprule\n");
    let mut head = vec!["Testing set".to_string(), "Model".to_string()];
    for c in &t.classes {
        head.push(format!(
            "\\multicolumn{{{k}}}{{c}}{{\\textit{{{}}}}}",
            latex_escape(c)
        ));
    }
    head.push("\\multicolumn{1}{c}{\\textit{overall}}".to_string());
    out.push_str(&format!("{} \\\\\n", head.join(" & ")));
    // With one measure per class the class headers say it all; with several,
    // a rule under each class and a row naming the measures.
    if k > 1 {
        let rules: Vec<String> = (0..t.classes.len())
            .map(|i| format!("\\cmidrule(lr){{{}-{}}}", 3 + i * k, 2 + (i + 1) * k))
            .collect();
        out.push_str(&rules.join(""));
        out.push('\n');
        let mut sub = vec![String::new(), String::new()];
        for _ in &t.classes {
            for m in &t.metrics {
                sub.push(format!("\\multicolumn{{1}}{{c}}{{{}}}", latex_metric(*m)));
            }
        }
        sub.push(format!(
            "\\multicolumn{{1}}{{c}}{{{}}}",
            latex_metric(t.overall)
        ));
        out.push_str(&format!("{} \\\\\n", sub.join(" & ")));
    }
    for g in &t.groups {
        out.push_str("\\midrule\n");
        out.push_str(&format!(
            "\\multirow{{{}}}{{*}}{{{}}}\n",
            g.rows.len(),
            latex_escape(&g.test_set)
        ));
        for r in &g.rows {
            let mut cells = vec![String::new(), latex_escape(&r.model)];
            cells.extend(cells_with_measures(t, &r.cells).map(|(c, m)| {
                let s = cell_text(c, m);
                let s = if c.best {
                    format!("\\textbf{{{s}}}")
                } else {
                    s
                };
                if c.significant {
                    format!("{s}$^\\dagger$")
                } else {
                    s
                }
            }));
            out.push_str(&format!("{} \\\\\n", cells.join(" & ")));
        }
    }
    out.push_str("\\bottomrule\n\\addlinespace[\\belowrulesep]\n");
    let keys: Vec<String> = t
        .metrics
        .iter()
        .chain(std::iter::once(&t.overall))
        .map(|m| latex_key(*m))
        .fold(Vec::new(), |mut v, s| {
            if !v.iter().any(|x: &String| x == s) {
                v.push(s.to_string());
            }
            v
        });
    let unit = latex_escape(&paired_unit(t));
    let latex_dagger = if any_significant(t) {
        format!("; $^\\dagger$: significantly better than the runner-up (paired test{unit})")
    } else if !unit.is_empty() {
        format!("; paired tests{unit}: no best value significantly better than the runner-up")
    } else {
        String::new()
    };
    out.push_str(&format!(
        "\\multicolumn{{{ncols}}}{{l}}{{\\parbox{{0.95\\columnwidth}}{{\\scriptsize{{Values in \\%{}. Highlighted in \\textbf{{bold}} the best defined result per column within a testing set{}; n/a: undefined; -: no such class in the run. KEY -- {}; overall: mean over the classes.}}}}}}\n",
        if distance_note(t).is_empty() {
            ""
        } else {
            " (HD95, ASSD: pixels, the smallest best)"
        },
        latex_dagger,
        keys.join(", ")
    ));
    out.push_str("\\end{tabular}\n");
    out
}

/// Long CSV: `test_set,model,class,metric,value,best,significant` (fractions, full
/// precision; empty value when not available; class `overall` for the mean).
pub fn compare_csv(t: &CompareTable) -> String {
    let mut doc = CsvDoc::new([
        "test_set",
        "model",
        "class",
        "metric",
        "value",
        "best",
        "significant",
    ]);
    for g in &t.groups {
        for r in &g.rows {
            let columns = t
                .classes
                .iter()
                .flat_map(|c| t.metrics.iter().map(move |m| (c.as_str(), *m)))
                .chain([("overall", t.overall)]);
            for ((class, m), cell) in columns.zip(&r.cells) {
                doc.row([
                    g.test_set.clone(),
                    r.model.clone(),
                    class.to_string(),
                    m.name().to_string(),
                    cell.value.map(|v| v.to_string()).unwrap_or_default(),
                    cell.best.to_string(),
                    cell.significant.to_string(),
                ]);
            }
        }
    }
    doc.finish()
}

/// The table as JSON (fractions; `null` when not available).
pub fn compare_json(t: &CompareTable) -> String {
    let mut s = serde_json::to_string_pretty(&serde_json::json!({
        "affmetrics_version": env!("CARGO_PKG_VERSION"),
        "comparison": t,
    }))
    .unwrap_or_default();
    s.push('\n');
    s
}
