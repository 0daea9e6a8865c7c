//! Scale sweeps: score each model on every rescaled test set that `rescale
//! --factors` made (`GT_ROOT/x0.5/masks`, …) and tabulate a measure against
//! the scale factor.

use std::path::{Path, PathBuf};

use crate::error::{Error, Result};
use crate::report::CsvDoc;
use crate::report::csv_cell_of as cell;
use crate::summary::Metric;
use crate::summary::{ClassSummary, MeanSummary, Summary};

/// A measure a sweep tabulates and plots against the scale factor: one of
/// the summary measures, or a boundary measure (`--metrics …,boundary`).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum CurveMeasure {
    /// J, P, R, Dice or F-beta.
    Measure(Metric),
    /// Boundary IoU.
    BoundaryIou,
    /// The boundary F-score.
    BoundaryF,
}

impl CurveMeasure {
    /// The sweep CSV column: `jaccard`, …, `boundary_iou`, `bf`.
    pub fn name(self) -> &'static str {
        match self {
            CurveMeasure::Measure(m) => m.name(),
            CurveMeasure::BoundaryIou => "boundary_iou",
            CurveMeasure::BoundaryF => "bf",
        }
    }

    /// The short label: `J`, …, `BIoU`, `BF`.
    pub fn short(self) -> &'static str {
        match self {
            CurveMeasure::Measure(m) => m.short(),
            CurveMeasure::BoundaryIou => "BIoU",
            CurveMeasure::BoundaryF => "BF",
        }
    }

    /// Whether a run with these measures computes it.
    pub fn computed(self, metrics: crate::summary::MetricSet, boundary: bool) -> bool {
        match self {
            CurveMeasure::Measure(Metric::Fwb) => metrics.fwb,
            CurveMeasure::Measure(_) => metrics.jaccard,
            CurveMeasure::BoundaryIou | CurveMeasure::BoundaryF => boundary,
        }
    }

    fn of_class(self, c: &ClassSummary) -> Option<f64> {
        match self {
            CurveMeasure::Measure(m) => c.value(m),
            CurveMeasure::BoundaryIou => c.boundary.and_then(|b| b.boundary_iou),
            CurveMeasure::BoundaryF => c.boundary.and_then(|b| b.bf),
        }
    }

    fn of_mean(self, m: &MeanSummary) -> Option<f64> {
        match self {
            CurveMeasure::Measure(k) => m.value(k),
            CurveMeasure::BoundaryIou => m.boundary.and_then(|b| b.boundary_iou),
            CurveMeasure::BoundaryF => m.boundary.and_then(|b| b.bf),
        }
    }
}

/// One rescaled test set found under a root.
#[derive(Debug, Clone, PartialEq)]
pub struct FactorSet {
    /// The folder name, e.g. `x0.667`.
    pub name: String,
    /// The factor as written in the name, e.g. `0.667`.
    pub label: String,
    /// Its value, for ordering.
    pub value: f64,
}

/// The folder holding a set's masks: `DIR/masks` when it exists (the layout
/// `rescale` writes), else `DIR` itself.
#[doc(hidden)]
pub fn masks_dir(dir: &Path) -> PathBuf {
    let m = dir.join("masks");
    if m.is_dir() { m } else { dir.to_path_buf() }
}

/// Parses a set folder name `x<F>` into its label and value.
#[doc(hidden)]
pub fn parse_set_name(name: &str) -> Option<FactorSet> {
    let label = name.strip_prefix('x')?;
    let value: f64 = label.parse().ok()?;
    (value > 0.0 && value.is_finite()).then(|| FactorSet {
        name: name.to_string(),
        label: label.to_string(),
        value,
    })
}

/// Lists the `x<F>` folders directly under `root`, ascending by factor.
pub fn discover_sets(root: &Path) -> Result<Vec<FactorSet>> {
    let entries = std::fs::read_dir(root).map_err(|e| Error::io(root, e))?;
    let mut sets = Vec::new();
    for e in entries {
        let e = e.map_err(|e| Error::io(root, e))?;
        if !e.path().is_dir() {
            continue;
        }
        if let Some(set) = e.file_name().to_str().and_then(parse_set_name) {
            sets.push(set);
        }
    }
    if sets.is_empty() {
        return Err(Error::Pairing(format!(
            "{} holds no rescaled sets (folders named x0.5, x1, …, as `affmetrics rescale --factors` writes)",
            root.display()
        )));
    }
    sets.sort_by(|a, b| {
        a.value
            .total_cmp(&b.value)
            .then_with(|| a.name.cmp(&b.name))
    });
    // `x0.5` and `x0.50` are one factor: two folders for it would give two
    // points at one x (and a pgfplots table with a repeated row).
    if let Some(w) = sets.windows(2).find(|w| w[0].value == w[1].value) {
        return Err(Error::Pairing(format!(
            "{} holds two folders for the factor {}: {} and {} (keep one)",
            root.display(),
            w[0].value,
            w[0].name,
            w[1].name
        )));
    }
    Ok(sets)
}

/// The summary of one model on one rescaled set.
#[derive(Debug, Clone)]
pub struct SweepPoint {
    /// Model label.
    pub model: String,
    /// The set.
    pub set: FactorSet,
    /// Its dataset-level summary.
    pub summary: Summary,
}

/// Long CSV: `model,factor,class,jaccard,precision,recall,fwb` with one row
/// per class (background included) and a `mean` row; fractions at full
/// precision, empty where undefined. When the summaries carry bootstrap
/// intervals (`sweep --bootstrap`), the columns `jaccard_lo, jaccard_hi, …,
/// fwb_lo, fwb_hi` follow (what `plot sweep --intervals` draws). When they
/// carry the boundary measures, the columns `boundary_iou,bf` come last,
/// with intervals then `boundary_iou_lo,boundary_iou_hi,bf_lo,bf_hi`.
pub fn sweep_csv(points: &[SweepPoint]) -> String {
    const SHOWN: [Metric; 4] = [
        Metric::Jaccard,
        Metric::Precision,
        Metric::Recall,
        Metric::Fwb,
    ];
    let with_ci = points.iter().any(|p| p.summary.mean.intervals.is_some());
    let mut header: Vec<String> = ["model", "factor", "class"].map(String::from).to_vec();
    header.extend(SHOWN.map(|m| m.name().to_string()));
    if with_ci {
        for m in SHOWN {
            header.extend([format!("{}_lo", m.name()), format!("{}_hi", m.name())]);
        }
    }
    const BOUNDARY: [CurveMeasure; 2] = [CurveMeasure::BoundaryIou, CurveMeasure::BoundaryF];
    let boundary = points.iter().any(|p| p.summary.mean.boundary.is_some());
    if boundary {
        header.extend(BOUNDARY.map(|m| m.name().to_string()));
        if with_ci {
            for m in BOUNDARY {
                header.extend([format!("{}_lo", m.name()), format!("{}_hi", m.name())]);
            }
        }
    }
    let bounds = |iv: Option<[f64; 2]>| [cell(iv.map(|i| i[0])), cell(iv.map(|i| i[1]))];
    let mut doc = CsvDoc::new(header);
    for p in points {
        let lead = [p.model.clone(), p.set.label.clone()];
        for c in &p.summary.classes {
            let mut row = lead.to_vec();
            row.push(c.name.clone());
            row.extend(SHOWN.map(|m| cell(c.value(m))));
            if with_ci {
                row.extend(SHOWN.into_iter().flat_map(|m| bounds(c.interval(m))));
            }
            if boundary {
                row.extend(BOUNDARY.map(|m| cell(m.of_class(c))));
                if with_ci {
                    let iv = c.boundary.map(|b| b.intervals).unwrap_or_default();
                    row.extend([iv.boundary_iou_ci, iv.bf_ci].into_iter().flat_map(bounds));
                }
            }
            doc.row(row);
        }
        let mut row = lead.to_vec();
        row.push("mean".into());
        row.extend(SHOWN.map(|m| cell(p.summary.mean.value(m))));
        if with_ci {
            row.extend(
                SHOWN
                    .into_iter()
                    .flat_map(|m| bounds(p.summary.mean.interval(m))),
            );
        }
        if boundary {
            row.extend(BOUNDARY.map(|m| cell(m.of_mean(&p.summary.mean))));
            if with_ci {
                let iv = p
                    .summary
                    .mean
                    .boundary
                    .map(|b| b.intervals)
                    .unwrap_or_default();
                row.extend([iv.boundary_iou_ci, iv.bf_ci].into_iter().flat_map(bounds));
            }
        }
        doc.row(row);
    }
    doc.finish()
}

/// One measure of one class from a sweep CSV ([`sweep_csv`]): the factors in
/// ascending order (value, as written) and, per model in order of first
/// appearance, its value at each factor (`None` where undefined or absent).
#[derive(Debug, Clone, PartialEq)]
pub struct SweepCurves {
    /// `(value, label)`, ascending.
    pub factors: Vec<(f64, String)>,
    /// `(model, one value per factor)`, fractions in `[0, 1]`.
    pub models: Vec<(String, Vec<Option<f64>>)>,
    /// Per model and factor: whether the CSV has the row with its value
    /// empty (undefined), as opposed to no row at all.
    pub undefined: Vec<Vec<bool>>,
    /// Per model and factor, the interval from `<measure>_lo` and
    /// `<measure>_hi` columns; `None` when the CSV has no such columns.
    pub intervals: Option<Vec<Vec<Option<[f64; 2]>>>>,
}

/// A point of a curve: the value and its interval.
type Point = (Option<f64>, Option<[f64; 2]>);

/// The columns of a sweep CSV that the curves of one measure read.
struct CurveColumns {
    model: usize,
    factor: usize,
    class: usize,
    value: usize,
    /// `<measure>_lo` and `<measure>_hi`, when both are there.
    interval: Option<(usize, usize)>,
}

impl CurveColumns {
    /// Finds the columns in `header`, refusing a CSV that lacks one.
    fn find(header: &csv::StringRecord, path: &Path, metric: CurveMeasure) -> Result<Self> {
        let col = |n: &str| {
            header.iter().position(|h| h == n).ok_or_else(|| {
                Error::format(
                    path,
                    format!("no column `{n}` (expected a `sweep --out` CSV)"),
                )
            })
        };
        let (model, factor, class, value) = (
            col("model")?,
            col("factor")?,
            col("class")?,
            col(metric.name())?,
        );
        let interval = match (
            header
                .iter()
                .position(|h| h == format!("{}_lo", metric.name())),
            header
                .iter()
                .position(|h| h == format!("{}_hi", metric.name())),
        ) {
            (Some(lo), Some(hi)) => Some((lo, hi)),
            _ => None,
        };
        Ok(Self {
            model,
            factor,
            class,
            value,
            interval,
        })
    }
}

/// The rows of one class read so far from a sweep CSV.
struct CurveReader<'a> {
    path: &'a Path,
    metric: CurveMeasure,
    class: &'a str,
    cols: CurveColumns,
    /// `(value, spelling)` in order of first appearance.
    factors: Vec<(f64, String)>,
    /// Models in order of first appearance.
    models: Vec<String>,
    values: std::collections::BTreeMap<(String, String), Point>,
}

impl CurveReader<'_> {
    /// An error at `line` of the file.
    fn bad(&self, line: usize, what: String) -> Error {
        Error::format(self.path, format!("line {line}: {what}"))
    }

    /// A finite number, or an error at `line`.
    fn number(&self, line: usize, s: &str) -> Result<f64> {
        s.parse::<f64>()
            .ok()
            .filter(|v| v.is_finite())
            .ok_or_else(|| self.bad(line, format!("{s:?} is not a number")))
    }

    /// Reads one record (file line `line`), skipping other classes.
    fn read_row(&mut self, r: &csv::StringRecord, line: usize) -> Result<()> {
        let cell = |k: usize| crate::report::cell_text(r.get(k).unwrap_or(""));
        if cell(self.cols.class) != self.class {
            return Ok(());
        }
        let f = cell(self.cols.factor).to_string();
        self.add_factor(line, &f)?;
        let model = cell(self.cols.model).to_string();
        if !self.models.contains(&model) {
            self.models.push(model.clone());
        }
        let point = self.point(line, &cell)?;
        if self
            .values
            .insert((model.clone(), f.clone()), point)
            .is_some()
        {
            return Err(self.bad(
                line,
                format!(
                    "a second row for model {model:?} at factor {f} (class {:?})",
                    self.class
                ),
            ));
        }
        Ok(())
    }

    /// Checks the factor `f` of `line` (positive, one spelling) and records
    /// it on first sight.
    fn add_factor(&mut self, line: usize, f: &str) -> Result<()> {
        let fv = self.number(line, f)?;
        if fv <= 0.0 {
            return Err(self.bad(line, format!("factor {f} is not a scale factor (> 0)")));
        }
        // One factor, one spelling: `0.5` and `0.50` would be two points.
        match self.factors.iter().find(|x| x.0 == fv) {
            Some(x) if x.1 != f => Err(self.bad(
                line,
                format!("factor {f} is written {} on an earlier line", x.1),
            )),
            Some(_) => Ok(()),
            None => {
                self.factors.push((fv, f.to_string()));
                Ok(())
            }
        }
    }

    /// The value (a fraction, or empty) and interval (an ordered pair of
    /// fractions) of `line`.
    fn point<'r>(&self, line: usize, cell: &dyn Fn(usize) -> &'r str) -> Result<Point> {
        let v = match cell(self.cols.value) {
            "" => None,
            s => {
                let x = self.number(line, s)?;
                if !(0.0..=1.0).contains(&x) {
                    return Err(self.bad(
                        line,
                        format!("{} {x} is not a fraction in [0, 1]", self.metric.name()),
                    ));
                }
                Some(x)
            }
        };
        let interval = match self.cols.interval {
            Some((ilo, ihi)) if !cell(ilo).is_empty() || !cell(ihi).is_empty() => {
                let (lo, hi) = (self.number(line, cell(ilo))?, self.number(line, cell(ihi))?);
                if !(0.0..=1.0).contains(&lo) || !(0.0..=1.0).contains(&hi) || lo > hi {
                    return Err(self.bad(
                        line,
                        format!("interval [{lo}, {hi}] is not an ordered pair of fractions"),
                    ));
                }
                Some([lo, hi])
            }
            _ => None,
        };
        Ok((v, interval))
    }

    /// The curves, factors ascending; an error when the class had no row.
    fn finish(mut self) -> Result<SweepCurves> {
        if self.models.is_empty() {
            return Err(Error::format(
                self.path,
                format!("no rows for class {:?}", self.class),
            ));
        }
        self.factors.sort_by(|x, y| x.0.total_cmp(&y.0));
        let (models, factors, values) = (&self.models, &self.factors, &self.values);
        let point = |m: &String, f: &String| values.get(&(m.clone(), f.clone()));
        let per_model = |g: &dyn Fn(Option<&Point>) -> _| -> Vec<Vec<_>> {
            models
                .iter()
                .map(|m| factors.iter().map(|(_, f)| g(point(m, f))).collect())
                .collect()
        };
        let undefined = per_model(&|p| matches!(p, Some((None, _))));
        let intervals = self.cols.interval.map(|_| {
            models
                .iter()
                .map(|m| {
                    factors
                        .iter()
                        .map(|(_, f)| point(m, f).and_then(|p| p.1))
                        .collect()
                })
                .collect()
        });
        let curves = models
            .iter()
            .map(|m| {
                let vals = factors
                    .iter()
                    .map(|(_, f)| point(m, f).and_then(|p| p.0))
                    .collect();
                (m.clone(), vals)
            })
            .collect();
        Ok(SweepCurves {
            factors: self.factors,
            models: curves,
            undefined,
            intervals,
        })
    }
}

/// Reads the curves of `metric` for `class` (`mean` for the mean row) from
/// a sweep CSV, refusing impossible or contradictory rows with the line
/// named: a factor that is not positive, one factor spelt two ways, a value
/// outside `[0, 1]`, two rows for one point.
pub fn read_sweep_curves(path: &Path, metric: CurveMeasure, class: &str) -> Result<SweepCurves> {
    let file = std::fs::File::open(path).map_err(|e| Error::io(path, e))?;
    let mut reader = csv::ReaderBuilder::new()
        .trim(csv::Trim::All)
        .from_reader(crate::io::LineLimited::new(file, crate::io::MAX_CSV_LINE));
    let csv_err = |e| crate::text::csv_error(path, e);
    let header = reader.headers().map_err(csv_err)?.clone();
    let mut curves = CurveReader {
        path,
        metric,
        class,
        cols: CurveColumns::find(&header, path, metric)?,
        factors: Vec::new(),
        models: Vec::new(),
        values: Default::default(),
    };
    for (i, rec) in reader.records().enumerate() {
        curves.read_row(&rec.map_err(csv_err)?, i + 2)?;
    }
    curves.finish()
}

/// A column name pgfplots accepts: spaces and braces become `_`.
#[doc(hidden)]
pub fn pgfplots_name(s: &str) -> String {
    s.chars()
        .map(|c| {
            if c.is_whitespace() || "{}[],=%#\\".contains(c) {
                '_'
            } else {
                c
            }
        })
        .collect()
}

/// The table the paper's scale curves read (`\pgfplotstableread`):
/// whitespace-separated, header `CoID factor <model>…`, one row per factor
/// (CoID from 1), each model's mean of `metric` in percent (`nan` when
/// undefined or missing).
pub fn sweep_pgfplots(
    models: &[String],
    sets: &[FactorSet],
    points: &[SweepPoint],
    metric: CurveMeasure,
) -> String {
    let mut out = String::from("CoID factor");
    for m in models {
        out.push(' ');
        out.push_str(&pgfplots_name(m));
    }
    out.push('\n');
    for (i, s) in sets.iter().enumerate() {
        out.push_str(&format!("{} {}", i + 1, s.label));
        for m in models {
            let v = points
                .iter()
                .find(|p| &p.model == m && p.set.name == s.name)
                .and_then(|p| metric.of_mean(&p.summary.mean));
            match v {
                Some(v) => out.push_str(&format!(" {:.2}", 100.0 * v)),
                None => out.push_str(" nan"),
            }
        }
        out.push('\n');
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn set_names_parse_and_sort() {
        let d = tempfile::tempdir().unwrap();
        for n in ["x2", "x0.5", "x1", "x0.667", "notes", "x1.5", "xabc"] {
            std::fs::create_dir(d.path().join(n)).unwrap();
        }
        std::fs::write(d.path().join("x3"), "a file, not a set").unwrap();
        let sets = discover_sets(d.path()).unwrap();
        let labels: Vec<&str> = sets.iter().map(|s| s.label.as_str()).collect();
        assert_eq!(labels, ["0.5", "0.667", "1", "1.5", "2"]);
        assert!(discover_sets(&d.path().join("notes")).is_err());
        assert_eq!(pgfplots_name("M2F AFF{x}"), "M2F_AFF_x_");
    }
}
