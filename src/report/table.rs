//! Summary tables: aligned text, Markdown, CSV.

use super::TableOptions;
use super::csv_doc::{CsvDoc, cell as csv_value};
use crate::summary::{Metric, Summary};
use crate::text::percent;

/// The measures shown, for the measures the run computed.
fn columns(summary: &Summary) -> Vec<Metric> {
    let mut cols = Vec::new();
    if summary.metrics.jaccard {
        cols.extend([
            Metric::Jaccard,
            Metric::Precision,
            Metric::Recall,
            Metric::Dice,
        ]);
    }
    if summary.metrics.fwb {
        cols.push(Metric::Fwb);
    }
    cols
}

/// A value in percent, followed by its interval when there is one:
/// `95.48 [95.31, 95.66]`.
fn cell(v: Option<f64>, ci: Option<[f64; 2]>) -> String {
    match (v, ci) {
        (Some(_), Some([lo, hi])) => format!(
            "{} [{}, {}]",
            percent(v),
            percent(Some(lo)),
            percent(Some(hi))
        ),
        _ => percent(v),
    }
}

/// The rows shown: every class but the background (unless asked), then the mean.
fn rows(summary: &Summary, opts: TableOptions) -> Vec<Vec<String>> {
    let cols = columns(summary);
    let mut out = Vec::new();
    for c in &summary.classes {
        if c.background && !opts.show_background {
            continue;
        }
        let mut row = vec![c.id.to_string(), c.name.clone()];
        row.extend(cols.iter().map(|m| cell(c.value(*m), c.interval(*m))));
        if summary.mean.boundary.is_some() {
            let b = c.boundary;
            let iv = b.map(|b| b.intervals).unwrap_or_default();
            row.push(cell(b.and_then(|b| b.boundary_iou), iv.boundary_iou_ci));
            row.push(cell(b.and_then(|b| b.bf), iv.bf_ci));
            row.push(distance(b.and_then(|b| b.hd95), iv.hd95_ci));
            row.push(distance(b.and_then(|b| b.assd), iv.assd_ci));
        }
        out.push(row);
    }
    let m = &summary.mean;
    let mut row = vec![String::new(), "mean".to_string()];
    row.extend(cols.iter().map(|k| cell(m.value(*k), m.interval(*k))));
    if let Some(b) = m.boundary {
        let iv = b.intervals;
        row.push(cell(b.boundary_iou, iv.boundary_iou_ci));
        row.push(cell(b.bf, iv.bf_ci));
        row.push(distance(b.hd95, iv.hd95_ci));
        row.push(distance(b.assd, iv.assd_ci));
    }
    out.push(row);
    out
}

fn header(summary: &Summary) -> Vec<String> {
    let mut h = vec!["id".to_string(), "class".to_string()];
    h.extend(columns(summary).iter().map(|m| m.short().to_string()));
    if summary.mean.boundary.is_some() {
        h.extend(["BIoU", "BF", "HD95", "ASSD"].map(String::from));
    }
    h
}

/// A distance (pixels or spacing units) with two decimals, `n/a` if
/// undefined, followed by its interval when there is one: `2.80 [1.41, 4.12]`.
fn distance(v: Option<f64>, ci: Option<[f64; 2]>) -> String {
    match (v, ci) {
        (Some(x), Some([lo, hi])) => format!("{x:.2} [{lo:.2}, {hi:.2}]"),
        (Some(x), None) => format!("{x:.2}"),
        (None, _) => "n/a".to_string(),
    }
}

fn footer(summary: &Summary, over_images: bool) -> String {
    let mut s = format!("{} images", summary.images);
    if summary.metrics.jaccard {
        s.push_str(&format!(
            "; pixel accuracy {}%",
            percent(summary.pixel_accuracy)
        ));
        s.push_str(&format!(
            "; fwIoU {}%",
            percent(summary.frequency_weighted_jaccard)
        ));
        s.push_str(&format!("; micro J {}%", percent(summary.micro_jaccard)));
    }
    let over = match &summary.mean_classes {
        Some(ids) => format!(
            "classes {}",
            ids.iter()
                .map(usize::to_string)
                .collect::<Vec<_>>()
                .join(",")
        ),
        None if summary.classes.iter().any(|c| c.background) => {
            "non-background classes".to_string()
        }
        None => "all classes".to_string(),
    };
    let values = match (over_images, summary.mean.boundary.is_some()) {
        (true, _) => "values in %, each the mean over the images where it is defined",
        (false, true) => "values in % (HD95 and ASSD: mean distances over images)",
        (false, false) => "values in %",
    };
    s.push_str(&format!(
        "; {values}, mean over {over} of the defined values (n/a = undefined)"
    ));
    if let Some(u) = &summary.interval_groups {
        s.push_str(&format!("; intervals resample {}", u.describe()));
    }
    s
}

/// An aligned plain-text table: one row per class, J, P, R, Dice (and F^w_β)
/// in percent with two decimals, a mean row, and the number of images.
/// `over_images`: the summary's values are image means (the footer says so).
pub fn render_table(summary: &Summary, opts: TableOptions, over_images: bool) -> String {
    let header = header(summary);
    let rows = rows(summary, opts);
    let widths = column_widths(&header, &rows);
    let line = |cells: &[String]| {
        let parts: Vec<String> = cells
            .iter()
            .enumerate()
            .map(|(i, c)| {
                if i == 1 {
                    format!("{c:<w$}", w = widths[i])
                } else {
                    format!("{c:>w$}", w = widths[i])
                }
            })
            .collect();
        parts.join("  ").trim_end().to_string()
    };
    let mut out = String::new();
    out.push_str(&line(&header));
    out.push('\n');
    let total: usize = widths.iter().sum::<usize>() + 2 * (widths.len() - 1);
    let rule = "-".repeat(total);
    out.push_str(&rule);
    out.push('\n');
    let n = rows.len();
    for (i, r) in rows.iter().enumerate() {
        if i + 1 == n {
            out.push_str(&rule);
            out.push('\n');
        }
        out.push_str(&line(r));
        out.push('\n');
    }
    out.push_str(&footer(summary, over_images));
    out.push('\n');
    out
}

/// A Markdown table (percent, two decimals; the mean row in bold).
/// `over_images` as for [`render_table`].
pub fn render_markdown(summary: &Summary, opts: TableOptions, over_images: bool) -> String {
    let header = header(summary);
    let rows = rows(summary, opts);
    let mut out = format!("| {} |\n", header.join(" | "));
    let align: Vec<&str> = (0..header.len())
        .map(|i| if i == 1 { ":---" } else { "---:" })
        .collect();
    out.push_str(&format!("| {} |\n", align.join(" | ")));
    let n = rows.len();
    for (i, r) in rows.iter().enumerate() {
        let cells: Vec<String> = if i + 1 == n {
            r.iter()
                .map(|c| {
                    if c.is_empty() {
                        c.clone()
                    } else {
                        format!("**{c}**")
                    }
                })
                .collect()
        } else {
            r.clone()
        };
        out.push_str(&format!("| {} |\n", cells.join(" | ")));
    }
    out.push_str(&format!("\n{}\n", footer(summary, over_images)));
    out
}

/// Machine-readable CSV: `class_id,class,jaccard,precision,recall,dice,fwb,
/// tp,fp,fn,tn,fwb_images`, one row per class (background included) and a
/// final `mean` row; fractions at full precision, empty cells where undefined.
/// With bootstrap intervals (`--bootstrap`), the columns `jaccard_lo,
/// jaccard_hi, …, fwb_lo, fwb_hi` follow (empty where no interval), and
/// when they resampled whole groups of images (`--group-by`), the columns
/// `resampling_unit,groups` (`group (dir:1)`, `12`) on every row. With the
/// boundary measures, the columns `boundary_iou,boundary_intersection,
/// boundary_union,bf,bf_images,hd95,assd,distance_images` come last, and
/// with intervals then `boundary_iou_lo,boundary_iou_hi,bf_lo,bf_hi,
/// hd95_lo,hd95_hi,assd_lo,assd_hi`.
pub fn render_csv(summary: &Summary) -> String {
    let u = |v: Option<u64>| v.map(|x| x.to_string()).unwrap_or_default();
    let with_ci =
        summary.mean.intervals.is_some() || summary.classes.iter().any(|c| c.intervals.is_some());
    let bounds = |iv: Option<[f64; 2]>| [csv_value(iv.map(|i| i[0])), csv_value(iv.map(|i| i[1]))];
    let mut header: Vec<String> = vec!["class_id".into(), "class".into()];
    header.extend(Metric::ALL.map(|m| m.name().to_string()));
    header.extend(["tp", "fp", "fn", "tn", "fwb_images"].map(String::from));
    if with_ci {
        for m in Metric::ALL {
            header.extend([format!("{}_lo", m.name()), format!("{}_hi", m.name())]);
        }
    }
    let over_images = summary.mean.mean_over_images.is_some();
    let image_means = |v: &Option<crate::summary::PerMetric<Option<f64>>>| {
        Metric::ALL.map(|m| csv_value(v.as_ref().and_then(|v| *v.get(m))))
    };
    if over_images {
        header.extend(Metric::ALL.map(|m| format!("{}_over_images", m.name())));
    }
    let unit = summary.interval_groups.as_ref().map(|u| {
        [
            u.unit.clone(),
            u.groups.map(|g| g.to_string()).unwrap_or_default(),
        ]
    });
    if unit.is_some() {
        header.extend(["resampling_unit", "groups"].map(String::from));
    }
    let boundary = summary.mean.boundary.is_some();
    if boundary {
        header.extend(boundary_header(with_ci));
    }
    let mut doc = CsvDoc::new(header);
    for c in &summary.classes {
        let mut row = vec![c.id.to_string(), c.name.clone()];
        row.extend(Metric::ALL.map(|m| csv_value(c.value(m))));
        row.extend([u(c.tp), u(c.fp), u(c.fn_), u(c.tn), u(c.fwb_images)]);
        if with_ci {
            row.extend(Metric::ALL.into_iter().flat_map(|m| bounds(c.interval(m))));
        }
        if over_images {
            row.extend(image_means(&c.mean_over_images));
        }
        row.extend(unit.iter().flatten().cloned());
        if boundary {
            row.extend(class_boundary_cells(c.boundary, with_ci));
        }
        doc.row(row);
    }
    let mut row = vec![String::new(), "mean".to_string()];
    row.extend(Metric::ALL.map(|m| csv_value(summary.mean.value(m))));
    row.extend(std::iter::repeat_n(String::new(), 5));
    if with_ci {
        row.extend(
            Metric::ALL
                .into_iter()
                .flat_map(|m| bounds(summary.mean.interval(m))),
        );
    }
    if over_images {
        row.extend(image_means(&summary.mean.mean_over_images));
    }
    row.extend(unit.iter().flatten().cloned());
    if let Some(b) = summary.mean.boundary {
        row.extend([csv_value(b.boundary_iou), String::new(), String::new()]);
        row.extend([csv_value(b.bf), String::new()]);
        row.extend([csv_value(b.hd95), csv_value(b.assd), String::new()]);
        if with_ci {
            row.extend(interval_cells(b.intervals));
        }
    }
    doc.row(row);
    doc.finish()
}

/// The CSV summary's boundary columns, with their intervals' when `with_ci`.
fn boundary_header(with_ci: bool) -> Vec<String> {
    let mut h: Vec<String> = [
        "boundary_iou",
        "boundary_intersection",
        "boundary_union",
        "bf",
        "bf_images",
        "hd95",
        "assd",
        "distance_images",
    ]
    .map(String::from)
    .to_vec();
    if with_ci {
        for name in ["boundary_iou", "bf", "hd95", "assd"] {
            h.extend([format!("{name}_lo"), format!("{name}_hi")]);
        }
    }
    h
}

/// A class's cells under [`boundary_header`] (empty where not computed).
fn class_boundary_cells(b: Option<crate::summary::ClassBoundary>, with_ci: bool) -> Vec<String> {
    let u = |v: Option<u64>| v.map(|x| x.to_string()).unwrap_or_default();
    let mut row = vec![
        csv_value(b.and_then(|b| b.boundary_iou)),
        u(b.map(|b| b.boundary_intersection)),
        u(b.map(|b| b.boundary_union)),
        csv_value(b.and_then(|b| b.bf)),
        u(b.map(|b| b.bf_images)),
        csv_value(b.and_then(|b| b.hd95)),
        csv_value(b.and_then(|b| b.assd)),
        u(b.map(|b| b.distance_images)),
    ];
    if with_ci {
        row.extend(interval_cells(b.map(|b| b.intervals).unwrap_or_default()));
    }
    row
}

/// `lo, hi` of each boundary interval, empty where there is none.
fn interval_cells(iv: crate::summary::BoundaryIntervals) -> Vec<String> {
    [iv.boundary_iou_ci, iv.bf_ci, iv.hd95_ci, iv.assd_ci]
        .into_iter()
        .flat_map(|i| [csv_value(i.map(|i| i[0])), csv_value(i.map(|i| i[1]))])
        .collect()
}

/// The width (in characters) of each column of an aligned text table: the
/// longest of its header and its cells.
pub fn column_widths(header: &[String], rows: &[Vec<String>]) -> Vec<usize> {
    (0..header.len())
        .map(|i| {
            rows.iter()
                .map(|r| r[i].chars().count())
                .chain([header[i].chars().count()])
                .max()
                .unwrap_or(0)
        })
        .collect()
}
