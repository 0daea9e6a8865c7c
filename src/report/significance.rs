//! Rendering paired comparisons of runs (`affmetrics significance`): text
//! and Markdown tables, a long CSV, and the JSON document.

use std::fmt::Write as _;
use std::path::PathBuf;

use serde_json::json;

use super::{CsvDoc, csv_cell_of, percent};
use crate::stats::{Correction, Difference, PairedComparison, PairedOptions, correct_family};
use crate::summary::Metric;

/// A run as the comparison names it: its label and its file.
#[derive(Debug, Clone, PartialEq)]
pub struct RunLabel {
    /// The name given on the command line (`--run NAME=PATH`).
    pub name: String,
    /// The per-image file it was read from.
    pub path: PathBuf,
}

/// Run B compared with run A on the same images.
#[derive(Debug, Clone)]
pub struct RunComparison {
    /// The reference run.
    pub a: RunLabel,
    /// The run compared with it.
    pub b: RunLabel,
    /// The paired comparison (`B − A`).
    pub result: PairedComparison,
}

/// The rows shown: (class label, difference per measure); the mean last.
pub fn significance_rows<'c>(
    r: &'c PairedComparison,
    shown: &[Metric],
    show_background: bool,
) -> Vec<(String, Metric, &'c Difference)> {
    let mut out = Vec::new();
    for c in r
        .classes
        .iter()
        .filter(|c| show_background || !c.background)
    {
        for &m in shown {
            out.push((c.name.clone(), m, c.metrics.get(m)));
        }
    }
    for &m in shown {
        out.push(("mean".to_string(), m, r.mean.get(m)));
    }
    out
}

/// The family of tests one significance document reports, and how its
/// p-values were corrected for their number.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct TestFamily {
    /// The correction applied over the family.
    pub correction: Correction,
    /// The number of tests (rows shown with a p-value, over every comparison).
    pub tests: usize,
}

/// Corrects the p-values of every row shown ([`significance_rows`] of every
/// comparison, the same measures and background choice) as one family: the
/// document's stars then hold for the whole table at once. Rows not shown
/// are not tests and keep no adjusted value.
pub fn correct_significance(
    cs: &mut [RunComparison],
    shown: &[Metric],
    show_background: bool,
    correction: Correction,
) -> TestFamily {
    let mut family: Vec<&mut Difference> = Vec::new();
    for c in cs.iter_mut() {
        let r = &mut c.result;
        for class in r
            .classes
            .iter_mut()
            .filter(|c| show_background || !c.background)
        {
            family.extend(
                class
                    .metrics
                    .iter_mut()
                    .filter(|(m, _)| shown.contains(m))
                    .map(|(_, d)| d),
            );
        }
        family.extend(
            r.mean
                .iter_mut()
                .filter(|(m, _)| shown.contains(m))
                .map(|(_, d)| d),
        );
    }
    let tests = correct_family(family, correction);
    TestFamily { correction, tests }
}

/// The footer's sentence on what a star means, in plain words.
fn star_rule(family: &TestFamily, alpha: f64) -> String {
    let which = "its p-value (the larger of p boot and p perm where both are computed)";
    match family.correction {
        Correction::None => format!(
            "* = significant: {which} is below {}; each of the {} tests is taken on its own (no correction for their number)",
            short(alpha),
            family.tests
        ),
        c => format!(
            "* = significant: {which}, after {} for the {} tests of this table (p adj), is below {}",
            c.describe(),
            family.tests,
            short(alpha)
        ),
    }
}

/// A p-value: three decimals, `<1/N` when no replicate crossed zero.
/// A p-value one way everywhere: `<0.001` below 0.001 (also for a p of 0,
/// which only says that no replicate reached the observed difference), three
/// significant digits otherwise (`0.0432`, `0.500`), `n/a` when not computed.
fn fmt_p(p: Option<f64>) -> String {
    match p {
        None => "n/a".into(),
        Some(p) if p < 0.001 => "<0.001".into(),
        Some(p) => {
            // Digits after the point for three significant ones.
            let decimals = (2 - p.log10().floor() as i32).max(2) as usize;
            format!("{p:.decimals$}")
        }
    }
}

fn signed_percent(v: Option<f64>) -> String {
    match v {
        Some(x) => format!("{:+.2}", 100.0 * x),
        None => "n/a".into(),
    }
}

/// `x` without the binary noise of `1 − 0.95` (nine decimals at most).
fn short(x: f64) -> String {
    format!("{}", (x * 1e9).round() / 1e9)
}

fn header_line(c: &RunComparison, opts: &PairedOptions) -> String {
    let mut s = format!(
        "{} vs {}: {} (B) against {} (A), {} images paired by key; ",
        c.b.name,
        c.a.name,
        c.b.path.display(),
        c.a.path.display(),
        c.result.images
    );
    if c.result.unit.is_grouped() {
        let _ = write!(s, "resampling {}; ", c.result.unit.describe());
    }
    if opts.resamples > 0 {
        let _ = write!(
            s,
            "paired bootstrap {} resamples, {}% percentile intervals",
            opts.resamples,
            short(100.0 * opts.level)
        );
    }
    if opts.permutations > 0 {
        if opts.resamples > 0 {
            s.push_str("; ");
        }
        let _ = write!(s, "permutation test {} permutations", opts.permutations);
    }
    let _ = write!(s, "; seed {}", opts.seed);
    s
}

/// The comparisons as aligned text tables (or Markdown), values in
/// percent, differences in percentage points.
pub fn significance_text(
    cs: &[RunComparison],
    shown: &[Metric],
    bg: bool,
    markdown: bool,
    family: &TestFamily,
) -> String {
    let adjusted = family.correction != Correction::None;
    let mut out = String::new();
    for (k, c) in cs.iter().enumerate() {
        let r = &c.result;
        let o = &r.options;
        let level = format!("{}%", short(100.0 * o.level));
        let header: Vec<String> = [
            "class".to_string(),
            "metric".into(),
            c.a.name.clone(),
            c.b.name.clone(),
            format!("{}−{}", c.b.name, c.a.name),
            format!("{level} CI"),
            "p boot".into(),
            "p perm".into(),
        ]
        .into_iter()
        .chain(adjusted.then(|| "p adj".to_string()))
        .chain(["sig".to_string()])
        .collect();
        let mut body: Vec<Vec<String>> = Vec::new();
        let mut last = String::new();
        for (class, m, d) in significance_rows(r, shown, bg) {
            let label = if class == last {
                String::new()
            } else {
                class.clone()
            };
            last = class;
            let ci = d.diff.ci.map_or("-".into(), |i| {
                format!("[{:+.2}, {:+.2}]", 100.0 * i.lo, 100.0 * i.hi)
            });
            let sig = match d.significant(r.alpha()) {
                Some(true) => "*",
                _ => "",
            };
            let mut row = vec![
                label,
                m.short().into(),
                percent(d.a.value),
                percent(d.b.value),
                signed_percent(d.diff.value),
                ci,
                fmt_p(d.p_bootstrap),
                fmt_p(d.p_permutation),
            ];
            if adjusted {
                row.push(fmt_p(d.p_adjusted));
            }
            row.push(sig.into());
            body.push(row);
        }
        if k > 0 {
            out.push('\n');
        }
        let foot = format!(
            "values in %, differences in percentage points; {}; mean over the non-background classes of the defined values",
            star_rule(family, r.alpha())
        );
        if markdown {
            let _ = writeln!(out, "{}\n", header_line(c, o));
            let _ = writeln!(out, "| {} |", header.join(" | "));
            let align: Vec<&str> = (0..header.len())
                .map(|i| if i < 2 { ":---" } else { "---:" })
                .collect();
            let _ = writeln!(out, "| {} |", align.join(" | "));
            for row in &body {
                let _ = writeln!(out, "| {} |", row.join(" | "));
            }
            let _ = writeln!(out, "\n{foot}");
        } else {
            let _ = writeln!(out, "{}", header_line(c, o));
            out.push_str(&aligned(&header, &body));
            let _ = writeln!(out, "{foot}");
        }
    }
    out
}

/// An aligned text table: first two columns left-aligned, the rest right.
fn aligned(header: &[String], body: &[Vec<String>]) -> String {
    let widths = super::column_widths(header, body);
    let line = |cells: &[String]| {
        let parts: Vec<String> = cells
            .iter()
            .enumerate()
            .map(|(i, c)| {
                let pad = widths[i].saturating_sub(c.chars().count());
                if i < 2 {
                    format!("{c}{}", " ".repeat(pad))
                } else {
                    format!("{}{c}", " ".repeat(pad))
                }
            })
            .collect();
        parts.join("  ").trim_end().to_string()
    };
    let rule = "-".repeat(widths.iter().sum::<usize>() + 2 * (widths.len() - 1));
    let mut out = format!("{}\n{rule}\n", line(header));
    for r in body {
        out.push_str(&line(r));
        out.push('\n');
    }
    out.push_str(&rule);
    out.push('\n');
    out
}

/// The comparisons as one long CSV, fractions at full precision; with
/// `--group-by`, the columns `resampling_unit,groups` follow.
/// The columns `p_adjusted` (after `p_permutation`) and `correction` (after
/// `level`) say how the `significant` column was decided.
pub fn significance_csv(
    cs: &[RunComparison],
    shown: &[Metric],
    bg: bool,
    family: &TestFamily,
) -> String {
    let grouped = cs.iter().any(|c| c.result.unit.is_grouped());
    let mut header = vec![
        "a",
        "b",
        "class",
        "metric",
        "a_value",
        "b_value",
        "diff",
        "diff_lo",
        "diff_hi",
        "a_lo",
        "a_hi",
        "b_lo",
        "b_hi",
        "p_bootstrap",
        "p_permutation",
        "p_adjusted",
        "significant",
        "images",
        "level",
        "correction",
    ];
    if grouped {
        header.extend(["resampling_unit", "groups"]);
    }
    let mut doc = CsvDoc::new(header);
    let f = csv_cell_of;
    for c in cs {
        let r = &c.result;
        for (class, m, d) in significance_rows(r, shown, bg) {
            let lohi = |e: &crate::stats::Estimate| (f(e.ci.map(|i| i.lo)), f(e.ci.map(|i| i.hi)));
            let (dl, dh) = lohi(&d.diff);
            let (al, ah) = lohi(&d.a);
            let (bl, bh) = lohi(&d.b);
            let sig = d
                .significant(r.alpha())
                .map_or(String::new(), |s| s.to_string());
            let cells = [
                c.a.name.clone(),
                c.b.name.clone(),
                class,
                m.name().to_string(),
                f(d.a.value),
                f(d.b.value),
                f(d.diff.value),
                dl,
                dh,
                al,
                ah,
                bl,
                bh,
                f(d.p_bootstrap),
                f(d.p_permutation),
                f(d.p_adjusted),
                sig,
                r.images.to_string(),
                r.options.level.to_string(),
                family.correction.name().to_string(),
            ];
            let unit = [
                r.unit.unit.clone(),
                r.unit.groups.map(|g| g.to_string()).unwrap_or_default(),
            ];
            doc.row(
                cells
                    .into_iter()
                    .chain(unit.into_iter().filter(|_| grouped)),
            );
        }
    }
    doc.finish()
}

/// The comparisons as the JSON document of `affmetrics significance`.
/// `correction` and `tests` at the top level say how each difference's
/// `p_adjusted` (which decides significance) was computed.
pub fn significance_json(
    cs: &[RunComparison],
    shown: &[Metric],
    opts: &PairedOptions,
    family: &TestFamily,
) -> String {
    let comparisons: Vec<serde_json::Value> = cs
        .iter()
        .map(|c| {
            json!({
                "a": {"name": c.a.name, "path": c.a.path},
                "b": {"name": c.b.name, "path": c.b.path},
                "alpha": c.result.alpha(),
                "result": c.result,
            })
        })
        .collect();
    let doc = json!({
        "command": "significance",
        "metrics": shown.iter().map(|m| m.name()).collect::<Vec<_>>(),
        "bootstrap": opts.resamples,
        "permutation": opts.permutations,
        "seed": opts.seed,
        "ci": opts.level,
        "correction": family.correction.name(),
        "tests": family.tests,
        "comparisons": comparisons,
    });
    let mut doc = doc;
    if let Some(c) = cs.first() {
        crate::stats::add_unit_json(&mut doc, &c.result.unit);
    }
    let mut s =
        serde_json::to_string_pretty(&doc).unwrap_or_else(|e| format!("{{\"error\": \"{e}\"}}"));
    s.push('\n');
    s
}

#[cfg(test)]
mod tests {
    use super::fmt_p;

    #[test]
    fn p_values_print_one_way() {
        let cases = [
            (Some(0.0), "<0.001"),
            (Some(0.0004), "<0.001"),
            (Some(0.001), "0.00100"),
            (Some(0.00432), "0.00432"),
            (Some(0.0432), "0.0432"),
            (Some(0.05), "0.0500"),
            (Some(0.5), "0.500"),
            (Some(1.0), "1.00"),
            (None, "n/a"),
        ];
        for (p, want) in cases {
            assert_eq!(fmt_p(p), want, "{p:?}");
        }
    }
}
