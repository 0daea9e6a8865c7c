//! Per-image CSV writers: the tidy long layout and the legacy wide layout.

use std::io::Write;

use crate::classes::ClassSet;
use crate::error::{Error, Result};
use crate::metrics::{BoundaryMeasures, ClassCounts, FbetaResult};
use crate::text::{python_float, safe_cell};

fn io_err(e: std::io::Error) -> Error {
    Error::io("<per-image output>", e)
}

/// Writes `image,class,tp,fp,fn,tn,iou,tpw,fpw,fnw,fwb`, one row per image
/// and class: image is the pair's key, class the class name, empty cells where
/// undefined or not computed. Floats are written with the shortest text that
/// reads back to the same `f64`, so `aggregate` reproduces `score` exactly.
/// A run with the boundary measures adds the columns `biou` (the image's
/// Boundary IoU `I/U` of the class, empty when `U = 0`), `bf` (empty when
/// neither mask holds the class), `hd95` and `assd` (empty unless both
/// masks hold it).
#[derive(Debug)]
pub struct LongCsvWriter<W: Write> {
    out: csv::Writer<W>,
    names: Vec<String>,
    boundary: bool,
}

impl<W: Write> LongCsvWriter<W> {
    /// Writes the header.
    pub fn new(out: W, classes: &ClassSet) -> Result<Self> {
        Self::with_boundary(out, classes, false)
    }

    /// Writes the header, with the boundary column when `boundary`.
    pub fn with_boundary(out: W, classes: &ClassSet, boundary: bool) -> Result<Self> {
        let mut out = csv::Writer::from_writer(out);
        let mut header = vec![
            "image", "class", "tp", "fp", "fn", "tn", "iou", "tpw", "fpw", "fnw", "fwb",
        ];
        if boundary {
            header.extend(["biou", "bf", "hd95", "assd"]);
        }
        out.write_record(header).map_err(csv_err)?;
        Ok(Self {
            out,
            names: classes.names().to_vec(),
            boundary,
        })
    }

    /// Writes the rows of one image from its key and measures (one entry
    /// per class in each slice given), for records that name no files.
    pub fn write_measures(
        &mut self,
        key: &str,
        counts: Option<&[ClassCounts]>,
        fwb: Option<&[Option<FbetaResult>]>,
        boundary: Option<&BoundaryMeasures>,
    ) -> Result<()> {
        let n = self.names.len();
        let lens = [counts.map(<[_]>::len), fwb.map(<[_]>::len)];
        let b_lens = boundary
            .filter(|_| self.boundary)
            .map(|b| [b.counts.len(), b.bf.len(), b.distances.len()]);
        if lens
            .iter()
            .flatten()
            .chain(b_lens.iter().flatten())
            .any(|&l| l != n)
        {
            return Err(Error::Config(format!(
                "the measures of image {key:?} do not hold one value per class ({n} classes)"
            )));
        }
        for (c, name) in self.names.iter().enumerate() {
            let k = counts.map(|v| v[c]);
            let int = |f: fn(&crate::metrics::ClassCounts) -> u64| {
                k.map(|k| f(&k).to_string()).unwrap_or_default()
            };
            let iou = k
                .and_then(|k| k.jaccard())
                .map(|v| v.to_string())
                .unwrap_or_default();
            let w = fwb.and_then(|v| v[c]);
            let wf = |f: fn(&crate::metrics::FbetaResult) -> f64| {
                w.map(|w| f(&w).to_string()).unwrap_or_default()
            };
            let cells = [
                int(|k| k.tp),
                int(|k| k.fp),
                int(|k| k.fn_),
                int(|k| k.tn),
                iou,
                wf(|w| w.tpw),
                wf(|w| w.fpw),
                wf(|w| w.fnw),
                wf(|w| w.fbeta),
            ];
            let text = |v: Option<f64>| v.map(|v| v.to_string()).unwrap_or_default();
            let b = boundary;
            let d = b.and_then(|b| b.distances[c]);
            let boundary = self.boundary.then(|| {
                [
                    text(b.and_then(|b| b.counts[c].boundary_iou())),
                    text(b.and_then(|b| b.bf[c])),
                    text(d.map(|d| d.hd95)),
                    text(d.map(|d| d.assd)),
                ]
            });
            let (key, name) = (safe_cell(key), safe_cell(name));
            let row = [&*key, &*name]
                .into_iter()
                .chain(cells.iter().map(String::as_str))
                .chain(boundary.iter().flatten().map(String::as_str));
            self.out.write_record(row).map_err(csv_err)?;
        }
        Ok(())
    }

    /// Flushes and returns the inner writer.
    pub fn finish(self) -> Result<W> {
        self.out
            .into_inner()
            .map_err(|e| io_err(std::io::Error::other(e.to_string())))
    }
}

fn csv_err(e: csv::Error) -> Error {
    io_err(std::io::Error::other(e.to_string()))
}

/// Writes the legacy wide layout of the paper's evaluator (docs/metrics.md §6):
/// `Image, TP0, FP0, FN0, TN0, IOU0, TPw0, FPw0, FNw0, FWB0, TP1, …`; `Image`
/// is the annotation's path relative to the annotation folder, with its
/// extension (`0001_label.png` in a flat folder, as the paper's evaluator
/// writes it; `scene1/0001_label.png` in a nested one, so that images of
/// different folders keep distinct names), numbers are written as
/// Python floats (`225894.0`), an undefined per-image IoU is `0.0`, and every
/// value not computed is `-1.0`.
#[derive(Debug)]
pub struct LegacyCsvWriter<W: Write> {
    out: csv::Writer<W>,
    classes: usize,
}

impl<W: Write> LegacyCsvWriter<W> {
    /// Writes the header.
    pub fn new(out: W, classes: &ClassSet) -> Result<Self> {
        let mut out = csv::Writer::from_writer(out);
        let mut header = vec!["Image".to_string()];
        for c in 0..classes.len() {
            for name in ["TP", "FP", "FN", "TN", "IOU", "TPw", "FPw", "FNw", "FWB"] {
                header.push(format!("{name}{c}"));
            }
        }
        out.write_record(&header).map_err(csv_err)?;
        Ok(Self {
            out,
            classes: classes.len(),
        })
    }

    /// Writes the row of one image: its name in the legacy layout (the
    /// key's folders and the annotation's file name) and its measures (one
    /// entry per class in each slice given).
    pub fn write_row(
        &mut self,
        name: &str,
        counts: Option<&[ClassCounts]>,
        fwb: Option<&[Option<FbetaResult>]>,
    ) -> Result<()> {
        let n = self.classes;
        if [counts.map(<[_]>::len), fwb.map(<[_]>::len)]
            .iter()
            .flatten()
            .any(|&l| l != n)
        {
            return Err(Error::Config(format!(
                "{name}: a per-image row needs one value per class ({n})"
            )));
        }
        let mut cells = vec![safe_cell(name).into_owned()];
        let missing = python_float(-1.0);
        for c in 0..self.classes {
            match counts.map(|v| v[c]) {
                Some(k) => {
                    for v in [k.tp, k.fp, k.fn_, k.tn] {
                        cells.push(python_float(v as f64));
                    }
                    cells.push(python_float(k.jaccard().unwrap_or(0.0)));
                }
                None => cells.extend(std::iter::repeat_n(missing.clone(), 5)),
            }
            match fwb.and_then(|v| v[c]) {
                Some(w) => {
                    for v in [w.tpw, w.fpw, w.fnw, w.fbeta] {
                        cells.push(python_float(v));
                    }
                }
                None => cells.extend(std::iter::repeat_n(missing.clone(), 4)),
            }
        }
        self.out.write_record(&cells).map_err(csv_err)
    }

    /// Flushes and returns the inner writer.
    pub fn finish(self) -> Result<W> {
        self.out
            .into_inner()
            .map_err(|e| io_err(std::io::Error::other(e.to_string())))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_legacy_row_with_the_wrong_number_of_classes_is_an_error_not_a_panic() {
        let classes = ClassSet::numbered(3).unwrap();
        let mut w = LegacyCsvWriter::new(Vec::new(), &classes).unwrap();
        let two = [ClassCounts::default(); 2];
        let e = w.write_row("a.png", Some(&two), None).unwrap_err();
        assert!(e.to_string().contains("one value per class (3)"), "{e}");
        let three = [ClassCounts::default(); 3];
        w.write_row("a.png", Some(&three), None).unwrap();
        let text = String::from_utf8(w.finish().unwrap()).unwrap();
        assert_eq!(text.lines().count(), 2);
        assert!(
            text.lines()
                .nth(1)
                .unwrap()
                .starts_with("a.png,0.0,0.0,0.0,0.0,0.0,-1.0")
        );
    }
}
