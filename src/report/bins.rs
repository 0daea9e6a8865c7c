//! Renderers of occupancy-binned results: per bin, the dataset-level means
//! and the number of images.

use serde_json::{Value, json};

use std::path::Path;

use super::csv_doc::{CsvDoc, cell};
use crate::error::{Error, Result};
use crate::io::{CsvTable, table_number};
use crate::stats::OccupancyBins;
use crate::summary::{Metric, MetricSet};
use crate::text::percent;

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

/// The mean rows of a `bins_csv` file for measure `metric`: the bin labels
/// (`[lo, hi)`, the last `[lo, hi]`) and the mean values (fractions; `None`
/// where undefined). Bins must ascend and meet, each once, and values must
/// be fractions in `[0, 1]`.
pub fn read_bin_means(path: &Path, metric: Metric) -> Result<BinMeans> {
    let t = CsvTable::read(path)?;
    let col = |n: &str| {
        t.column(n).ok_or_else(|| {
            Error::format(
                path,
                format!("no column `{n}` (expected a `score --bins-csv` file)"),
            )
        })
    };
    let (ilo, ihi, icl, ival, iimg) = (
        col("bin_lo")?,
        col("bin_hi")?,
        col("class")?,
        col(metric.name())?,
        col("images")?,
    );
    let means: Vec<usize> = (0..t.rows.len())
        .filter(|&i| t.cell(i, icl) == "mean")
        .collect();
    let (mut labels, mut values, mut images) = (Vec::new(), Vec::new(), Vec::new());
    let mut previous_hi: Option<f64> = None;
    for (k, &i) in means.iter().enumerate() {
        let (slo, shi) = (t.cell(i, ilo), t.cell(i, ihi));
        // Bins ascend and meet: [e0, e1), [e1, e2), …, [e(n-1), en].
        let (lo, hi) = (table_number(path, i, slo)?, table_number(path, i, shi)?);
        if lo >= hi || previous_hi.is_some_and(|p| p != lo) {
            return Err(Error::format(
                path,
                format!(
                    "line {}: bin [{slo}, {shi}] does not follow the previous bin (bins ascend and meet, each once)",
                    i + 2
                ),
            ));
        }
        previous_hi = Some(hi);
        let close = if k + 1 == means.len() { ']' } else { ')' };
        labels.push(format!("[{slo}, {shi}{close}"));
        let n = t.cell(i, iimg);
        images.push(n.parse::<usize>().map_err(|_| {
            Error::format(path, format!("line {}: images {n:?} is not a count", i + 2))
        })?);
        values.push(match t.cell(i, ival) {
            "" => None,
            v => {
                let x = table_number(path, i, v)?;
                if !(0.0..=1.0).contains(&x) {
                    return Err(Error::format(
                        path,
                        format!(
                            "line {}: {} {x} is not a fraction in [0, 1]",
                            i + 2,
                            metric.name()
                        ),
                    ));
                }
                Some(x)
            }
        });
    }
    Ok(BinMeans {
        labels,
        values,
        images,
    })
}

/// One measure's mean per occupancy bin, read back from a `--bins-csv` file.
#[derive(Debug, Clone, PartialEq)]
pub struct BinMeans {
    /// The bins as intervals, `[lo, hi)` (the last `[lo, hi]`).
    pub labels: Vec<String>,
    /// The mean of the measure per bin (a fraction; `None` when undefined).
    pub values: Vec<Option<f64>>,
    /// The number of images per bin.
    pub images: Vec<usize>,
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

#[cfg(test)]
mod tests {
    use super::*;

    use crate::io::text_file as file;

    #[test]
    fn bin_means_read_back_labels_and_fractions() {
        let f = file(
            "bin_lo,bin_hi,images,class,jaccard,precision,recall,dice,fwb\n\
             0,10,2,grasp,0.5,,,,\n0,10,2,mean,0.25,,,,\n10,100,1,mean,,,,,\n",
        );
        let BinMeans { labels, values, .. } = read_bin_means(f.path(), Metric::Jaccard).unwrap();
        assert_eq!(labels, ["[0, 10)", "[10, 100]"]);
        assert_eq!(values, [Some(0.25), None]);
    }

    #[test]
    fn bins_that_do_not_meet_or_values_outside_0_1_are_refused() {
        let head = "bin_lo,bin_hi,images,class,jaccard,precision,recall,dice,fwb\n";
        let gap = file(&format!(
            "{head}0,10,1,mean,0.5,,,,\n20,30,1,mean,0.5,,,,\n"
        ));
        let e = read_bin_means(gap.path(), Metric::Jaccard).unwrap_err();
        assert!(e.to_string().contains("line 3: bin [20, 30]"), "{e}");
        let big = file(&format!("{head}0,10,1,mean,1.5,,,,\n"));
        let e = read_bin_means(big.path(), Metric::Jaccard).unwrap_err();
        assert!(e.to_string().contains("not a fraction"), "{e}");
        let none = file("a,b\n1,2\n");
        let e = read_bin_means(none.path(), Metric::Fwb).unwrap_err();
        assert!(e.to_string().contains("no column `bin_lo`"), "{e}");
    }
}
