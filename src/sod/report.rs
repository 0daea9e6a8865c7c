//! Renderers of a salient-object summary: the JSON document, a table,
//! Markdown, CSV; the per-image and the curve CSVs.

use std::io::Write;

use serde_json::{Map, Value, json};

use super::curves::THRESHOLDS;
use super::{SodImageRecord, SodSummary};
use crate::error::{Error, Result};

/// The JSON document: exactly `mae`, `smeasure`, `wfmeasure`,
/// `fmeasure {adaptive, mean, max}`, `emeasure {adaptive, mean, max}`,
/// `images`, `config` and `input_sha256` (`wfmeasure` is `null` when no
/// image is left to average).
pub fn sod_json(summary: &SodSummary, config: Value, input_sha256: &str) -> Value {
    let three =
        |t: &super::ThresholdSummary| json!({"adaptive": t.adaptive, "mean": t.mean, "max": t.max});
    let mut doc = Map::new();
    doc.insert("mae".into(), json!(summary.mae));
    doc.insert("smeasure".into(), json!(summary.smeasure));
    doc.insert("wfmeasure".into(), json!(summary.wfmeasure));
    doc.insert("fmeasure".into(), three(&summary.fmeasure));
    doc.insert("emeasure".into(), three(&summary.emeasure));
    doc.insert("images".into(), json!(summary.images));
    doc.insert("config".into(), config);
    doc.insert("input_sha256".into(), json!(input_sha256));
    Value::Object(doc)
}

/// The measures in the order SOD papers tabulate them, with their column
/// names and values.
fn columns(s: &SodSummary) -> [(&'static str, &'static str, Option<f64>); 9] {
    [
        ("mae", "MAE", Some(s.mae)),
        ("smeasure", "S-measure", Some(s.smeasure)),
        ("wfmeasure", "wF-measure", s.wfmeasure),
        ("fm_adaptive", "adaptive F", Some(s.fmeasure.adaptive)),
        ("fm_mean", "mean F", Some(s.fmeasure.mean)),
        ("fm_max", "max F", Some(s.fmeasure.max)),
        ("em_adaptive", "adaptive E", Some(s.emeasure.adaptive)),
        ("em_mean", "mean E", Some(s.emeasure.mean)),
        ("em_max", "max E", Some(s.emeasure.max)),
    ]
}

/// An aligned text table (`markdown`: a Markdown table), values as
/// fractions with four decimals, `n/a` where undefined.
///
/// ```
/// use affmetrics::sod::{SodAccumulator, SodOptions, SodScratch, measure_soft, sod_table};
/// let gt = ndarray::array![[true, false]];
/// let pred = ndarray::array![[1.0, 0.0]];
/// let opts = SodOptions::default();
/// let mut acc = SodAccumulator::new();
/// let scores = measure_soft(pred.view(), gt.view(), &opts, &mut SodScratch::default()).unwrap();
/// acc.add(&scores, &opts).unwrap();
/// let table = sod_table(&acc.finish(&opts).unwrap(), false);
/// assert!(table.contains("MAE         0.0000"));
/// ```
pub fn sod_table(summary: &SodSummary, markdown: bool) -> String {
    let cell = |v: Option<f64>| v.map_or("n/a".to_string(), |v| format!("{v:.4}"));
    let mut out = String::new();
    if markdown {
        out.push_str("| measure | value |\n|---|---:|\n");
        for (_, name, v) in columns(summary) {
            out.push_str(&format!("| {name} | {} |\n", cell(v)));
        }
    } else {
        for (_, name, v) in columns(summary) {
            out.push_str(&format!("{name:<11} {}\n", cell(v)));
        }
    }
    out.push_str(&format!("\n{} images\n", summary.images));
    out
}

/// One header line and one row, `images` then every measure at full
/// precision (the shortest text that reads back to the same number).
pub fn sod_csv(summary: &SodSummary) -> String {
    let cols = columns(summary);
    let header: Vec<&str> = cols.iter().map(|c| c.0).collect();
    let values: Vec<String> = cols
        .iter()
        .map(|c| c.2.map(|v| v.to_string()).unwrap_or_default())
        .collect();
    format!(
        "images,{}\n{},{}\n",
        header.join(","),
        summary.images,
        values.join(",")
    )
}

/// `threshold,precision,recall,fmeasure,emeasure`: the mean curves, one
/// row per threshold `0..=255`.
pub fn curves_csv(summary: &SodSummary) -> String {
    let c = &summary.curves;
    let mut out = String::from("threshold,precision,recall,fmeasure,emeasure\n");
    for t in 0..THRESHOLDS {
        out.push_str(&format!(
            "{t},{},{},{},{}\n",
            c.precision[t], c.recall[t], c.fmeasure[t], c.emeasure[t]
        ));
    }
    out
}

/// Writes `image,mae,smeasure,wfmeasure,fm_adaptive,fm_mean,fm_max,em_adaptive,em_mean,em_max`,
/// one row per image (the mean and max of the image's own curves; `wfmeasure`
/// empty where the annotation is empty).
#[derive(Debug)]
pub struct SodCsvWriter<W: Write> {
    out: csv::Writer<W>,
    beta2: f64,
}

impl<W: Write> SodCsvWriter<W> {
    /// Writes the header; `beta2` weighs the F-measure curves.
    pub fn new(out: W, beta2: f64) -> Result<Self> {
        let mut out = csv::Writer::from_writer(out);
        out.write_record([
            "image",
            "mae",
            "smeasure",
            "wfmeasure",
            "fm_adaptive",
            "fm_mean",
            "fm_max",
            "em_adaptive",
            "em_mean",
            "em_max",
        ])
        .map_err(csv_err)?;
        Ok(Self { out, beta2 })
    }

    /// Writes one image's row.
    pub fn write(&mut self, rec: &SodImageRecord) -> Result<()> {
        let s = &rec.scores;
        let curves = s.curves(self.beta2);
        let (fm_mean, fm_max) = mean_max(&curves.fmeasure);
        let (em_mean, em_max) = mean_max(&curves.emeasure);
        let f = |v: f64| v.to_string();
        self.out
            .write_record([
                crate::report::safe_cell(&rec.key).into_owned(),
                f(s.mae),
                f(s.smeasure),
                s.wfmeasure.map(f).unwrap_or_default(),
                f(s.fm_adaptive),
                f(fm_mean),
                f(fm_max),
                f(s.em_adaptive),
                f(em_mean),
                f(em_max),
            ])
            .map_err(csv_err)
    }

    /// Flushes and returns the inner writer.
    pub fn finish(self) -> Result<W> {
        self.out
            .into_inner()
            .map_err(|e| Error::io("<per-image output>", std::io::Error::other(e.to_string())))
    }
}

/// The mean (exact sum, rounded once, over the count) and the maximum.
fn mean_max(curve: &[f64]) -> (f64, f64) {
    let mean = super::kernels::exact_mean(curve.iter().copied());
    (
        mean,
        curve.iter().copied().fold(f64::NEG_INFINITY, f64::max),
    )
}

fn csv_err(e: csv::Error) -> Error {
    Error::io("<per-image output>", std::io::Error::other(e.to_string()))
}

/// Reads a `--curves` file back ([`curves_csv`]'s layout: the header, then
/// thresholds 0..=255 in order, finite values in `[0, ∞)`); the error names
/// the file and the line.
pub fn read_curves_csv(path: &std::path::Path) -> Result<super::SodCurves> {
    let text = crate::io::read_text_limited(path, 1 << 20)?;
    let bad = |reason: String| Error::format(path, reason);
    let mut lines = text.lines();
    if lines.next().map(str::trim) != Some("threshold,precision,recall,fmeasure,emeasure") {
        return Err(bad(
            "not a curves file of `affmetrics sod --curves` (header threshold,precision,recall,fmeasure,emeasure)".into(),
        ));
    }
    let mut c = super::SodCurves::default();
    for (t, line) in lines.enumerate() {
        let cells: Vec<&str> = line.trim().split(',').collect();
        let nums: Option<Vec<f64>> = cells.iter().map(|v| v.parse::<f64>().ok()).collect();
        let ok = match &nums {
            Some(v) => {
                v.len() == 5
                    && v[0] == t as f64
                    && v[1..].iter().all(|x| x.is_finite() && *x >= 0.0)
            }
            None => false,
        };
        if !ok || t >= THRESHOLDS {
            return Err(bad(format!(
                "line {}: expected threshold {t} and four finite non-negative numbers, got {line:?}",
                t + 2
            )));
        }
        let v = nums.unwrap_or_default();
        c.precision.push(v[1]);
        c.recall.push(v[2]);
        c.fmeasure.push(v[3]);
        c.emeasure.push(v[4]);
    }
    if c.precision.len() != THRESHOLDS {
        return Err(bad(format!(
            "{} thresholds, expected 256 (0..255)",
            c.precision.len()
        )));
    }
    Ok(c)
}
