//! Renderers of occupancy-binned results: per bin, the dataset-level means
//! and the number of images.

use serde_json::{Value, json};

use super::csv_doc::{CsvDoc, cell};
use super::numbers::percent;
use crate::stats::OccupancyBins;
use crate::summary::{Metric, MetricSet};

fn metrics_of(m: MetricSet) -> Vec<Metric> {
    let mut v = Vec::new();
    if m.jaccard {
        v.extend([Metric::Jaccard, Metric::Precision, Metric::Recall]);
    }
    if m.fwb {
        v.push(Metric::Fwb);
    }
    v
}

fn label(b: &crate::stats::BinSummary) -> String {
    format!(
        "[{}, {}{}",
        b.lo,
        b.hi,
        if b.upper_inclusive { ']' } else { ')' }
    )
}

/// An aligned text (or Markdown) table: one row per bin of annotation
/// occupancy (%), the number of images, and the mean of each measure.
pub fn bins_table(bins: &OccupancyBins, metrics: MetricSet, markdown: bool) -> String {
    let ms = metrics_of(metrics);
    let mut header = vec!["occupancy (%)".to_string(), "images".to_string()];
    header.extend(ms.iter().map(|m| format!("mean {}", m.short())));
    let rows: Vec<Vec<String>> = bins
        .bins
        .iter()
        .map(|b| {
            let mut r = vec![label(b), b.images.to_string()];
            r.extend(ms.iter().map(|m| percent(b.summary.mean.value(*m))));
            r
        })
        .collect();
    let mut out = String::new();
    if markdown {
        out.push_str(&format!("| {} |\n", header.join(" | ")));
        let align: Vec<&str> = (0..header.len())
            .map(|i| if i == 0 { ":---" } else { "---:" })
            .collect();
        out.push_str(&format!("| {} |\n", align.join(" | ")));
        for r in &rows {
            out.push_str(&format!("| {} |\n", r.join(" | ")));
        }
    } else {
        let widths = super::table::column_widths(&header, &rows);
        let line = |cells: &[String]| {
            cells
                .iter()
                .enumerate()
                .map(|(i, c)| {
                    if i == 0 {
                        format!("{c:<w$}", w = widths[i])
                    } else {
                        format!("{c:>w$}", w = widths[i])
                    }
                })
                .collect::<Vec<_>>()
                .join("  ")
        };
        out.push_str(&line(&header));
        out.push('\n');
        for r in &rows {
            out.push_str(&line(r));
            out.push('\n');
        }
    }
    if !bins.outside.is_empty() {
        out.push_str(&format!(
            "{} image(s) outside every bin\n",
            bins.outside.len()
        ));
    }
    out
}

/// Long CSV: `bin_lo,bin_hi,images,class,jaccard,precision,recall,dice,fwb`,
/// one row per bin and class plus a `mean` row per bin (fractions, empty
/// where undefined).
pub fn bins_csv(bins: &OccupancyBins) -> String {
    let mut header = vec!["bin_lo", "bin_hi", "images", "class"];
    header.extend(Metric::ALL.map(Metric::name));
    let mut doc = CsvDoc::new(header);
    for b in &bins.bins {
        let lead = [b.lo.to_string(), b.hi.to_string(), b.images.to_string()];
        for c in &b.summary.classes {
            let mut row = lead.to_vec();
            row.push(c.name.clone());
            row.extend(Metric::ALL.map(|m| cell(c.value(m))));
            doc.row(row);
        }
        let mut row = lead.to_vec();
        row.push("mean".into());
        row.extend(Metric::ALL.map(|m| cell(b.summary.mean.value(m))));
        doc.row(row);
    }
    doc.finish()
}

/// The bins as JSON: edges, per bin its interval, image count, per-class
/// values and means; the images outside every bin.
pub fn bins_json(bins: &OccupancyBins) -> Value {
    json!({
        "edges": bins.edges,
        "bins": bins.bins.iter().map(|b| json!({
            "lo": b.lo,
            "hi": b.hi,
            "upper_inclusive": b.upper_inclusive,
            "images": b.images,
            "classes": b.summary.classes,
            "mean": b.summary.mean,
        })).collect::<Vec<_>>(),
        "outside": bins.outside.iter().map(|(k, v)| json!({"image": k, "occupancy": v})).collect::<Vec<_>>(),
    })
}
