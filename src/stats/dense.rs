//! The dense per-image matrix the resampling methods work on, and the
//! dataset-level statistic computed from its (weighted) column sums.
//!
//! One row per image; per class the columns `TP, FP, FN` (Jaccard family),
//! `F·[present], [present]` (weighted F-beta) and, with the boundary
//! measures, `I, U, BF·[defined], [defined], HD95·[defined],
//! ASSD·[defined], [defined]`, as `f64`. A resample is a
//! vector of per-image weights (multiplicities); its dataset-level values come
//! from the weighted column sums `Σ_i w_i·row_i`, which are exact integers for
//! the counts as long as they stay below 2^53 (14,000 images of 640×480 sum to
//! 4.3·10⁹).

use crate::classes::ClassSet;
use crate::error::{Error, Result};
use crate::metrics::BoundaryParams;
use crate::per_image::ImageScores;
use crate::summary::{Accumulator, MetricSet};

use super::METRICS;

/// Values per class (and for the mean) in a statistic vector: one per
/// [`METRICS`] entry.
pub(crate) const M: usize = METRICS.len();
const J: usize = 0;
const P: usize = 1;
const R: usize = 2;
const DICE: usize = 3;
const FWB: usize = 4;

/// Boundary values per class (and for the mean) in a statistic vector:
/// Boundary IoU, boundary F, HD95, ASSD, in [`BOUNDARY_VALUES`] order.
pub(crate) const B: usize = 4;
/// Dense columns per class of the boundary measures.
const BOUNDARY_COLUMNS: usize = 7;

/// The boundary values of a statistic vector, in their order there.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum BoundaryValue {
    Iou,
    Bf,
    Hd95,
    Assd,
}

/// Every boundary value, in statistic order.
pub(crate) const BOUNDARY_VALUES: [BoundaryValue; B] = [
    BoundaryValue::Iou,
    BoundaryValue::Bf,
    BoundaryValue::Hd95,
    BoundaryValue::Assd,
];

/// Column layout of the dense matrix.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Layout {
    pub classes: usize,
    pub metrics: MetricSet,
    /// Whether the rows hold the boundary measures.
    pub boundary: bool,
    /// Bit `c` set: class `c` enters the means.
    pub in_mean: [u64; crate::classes::MAX_CLASSES / 64],
}

impl Layout {
    pub fn new(classes: &ClassSet, metrics: MetricSet) -> Self {
        Self {
            classes: classes.len(),
            metrics,
            boundary: false,
            in_mean: std::array::from_fn(|w| {
                (0..64)
                    .filter(|b| classes.in_mean(w * 64 + b))
                    .fold(0u64, |m, b| m | 1 << b)
            }),
        }
    }

    /// The same layout, with the boundary columns when `boundary`.
    pub fn with_boundary(mut self, boundary: bool) -> Self {
        self.boundary = boundary;
        self
    }

    fn in_mean(&self, c: usize) -> bool {
        self.in_mean[c / 64] >> (c % 64) & 1 == 1
    }

    fn per_class(&self) -> usize {
        3 * usize::from(self.metrics.jaccard)
            + 2 * usize::from(self.metrics.fwb)
            + BOUNDARY_COLUMNS * usize::from(self.boundary)
    }

    /// Columns per image.
    pub fn width(&self) -> usize {
        self.classes * self.per_class()
    }

    /// Length of a statistic vector: `M` values per class, then `M` means;
    /// with the boundary measures, then `B` boundary values per class and
    /// `B` boundary means.
    pub fn stat_len(&self) -> usize {
        (self.classes + 1) * (M + B * usize::from(self.boundary))
    }

    /// The position of boundary value `v` of class `c` (`c = classes`: of
    /// the mean) in a statistic vector.
    pub fn boundary_col(&self, c: usize, v: BoundaryValue) -> usize {
        (self.classes + 1) * M + c * B + v as usize
    }

    /// Appends the row of one (validated) image to `out`.
    fn push_row(&self, im: &ImageScores, out: &mut Vec<f64>) {
        for c in 0..self.classes {
            if self.metrics.jaccard {
                let k = im.counts.as_ref().expect("validated")[c];
                out.extend([k.tp as f64, k.fp as f64, k.fn_ as f64]);
            }
            if self.metrics.fwb {
                match im.fwb.as_ref().expect("validated")[c] {
                    Some(f) => out.extend([f, 1.0]),
                    None => out.extend([0.0, 0.0]),
                }
            }
            if self.boundary {
                let b = im.boundary.as_ref().expect("validated");
                let k = b.counts[c];
                out.extend([k.intersection as f64, k.union as f64]);
                match b.bf[c] {
                    Some(f) => out.extend([f, 1.0]),
                    None => out.extend([0.0, 0.0]),
                }
                match b.distances[c] {
                    Some(d) => out.extend([d.hd95, d.assd, 1.0]),
                    None => out.extend([0.0, 0.0, 0.0]),
                }
            }
        }
    }

    /// The dataset-level values of the column sums `sums`, written to `out`
    /// (`stat_len()` values, NaN where undefined): per class J, P, R, Dice,
    /// F^w_β as in [`Accumulator::finish`], then the means over the
    /// non-background classes of the defined values.
    pub fn statistic(&self, sums: &[f64], out: &mut [f64]) {
        let ratio = |num: f64, den: f64| if den > 0.0 { num / den } else { f64::NAN };
        let pc = self.per_class();
        for c in 0..self.classes {
            let s = &sums[c * pc..(c + 1) * pc];
            let o = &mut out[c * M..(c + 1) * M];
            let mut i = 0;
            if self.metrics.jaccard {
                let (tp, fp, fn_) = (s[0], s[1], s[2]);
                o[J] = ratio(tp, tp + fp + fn_);
                o[P] = ratio(tp, tp + fp);
                o[R] = ratio(tp, tp + fn_);
                o[DICE] = ratio(2.0 * tp, 2.0 * tp + fp + fn_);
                i = 3;
            } else {
                o[..FWB].fill(f64::NAN);
            }
            o[FWB] = if self.metrics.fwb {
                i += 2;
                ratio(s[i - 2], s[i - 1])
            } else {
                f64::NAN
            };
            if self.boundary {
                let b = &s[i..i + BOUNDARY_COLUMNS];
                let at = self.boundary_col(c, BoundaryValue::Iou);
                let o = &mut out[at..at + B];
                o[BoundaryValue::Iou as usize] = ratio(b[0], b[1]);
                o[BoundaryValue::Bf as usize] = ratio(b[2], b[3]);
                o[BoundaryValue::Hd95 as usize] = ratio(b[4], b[6]);
                o[BoundaryValue::Assd as usize] = ratio(b[5], b[6]);
            }
        }
        for m in 0..M {
            out[self.classes * M + m] = self.class_mean(out, |c| c * M + m);
        }
        if self.boundary {
            for v in BOUNDARY_VALUES {
                let mean = self.class_mean(out, |c| self.boundary_col(c, v));
                out[self.boundary_col(self.classes, v)] = mean;
            }
        }
    }

    /// The mean over the classes of the means of the defined (non-NaN)
    /// values `out[col(c)]`; NaN when none is defined.
    fn class_mean(&self, out: &[f64], col: impl Fn(usize) -> usize) -> f64 {
        let (mut sum, mut n) = (0.0, 0usize);
        for c in (0..self.classes).filter(|&c| self.in_mean(c)) {
            let v = out[col(c)];
            if !v.is_nan() {
                sum += v;
                n += 1;
            }
        }
        if n > 0 { sum / n as f64 } else { f64::NAN }
    }
}

/// Per-image rows, row-major.
#[derive(Debug, Clone)]
pub(crate) struct Dense {
    pub layout: Layout,
    pub rows: usize,
    pub data: Vec<f64>,
}

impl Dense {
    /// The rows of `images`, in the order given.
    pub fn new(layout: Layout, images: &[&ImageScores]) -> Self {
        let mut data = Vec::with_capacity(images.len() * layout.width());
        for im in images {
            layout.push_row(im, &mut data);
        }
        Self {
            layout,
            rows: images.len(),
            data,
        }
    }

    /// `out = Σ_i weights[i]·row_i` (branch-free: zero weights are multiplied
    /// too, which is faster than skipping them unpredictably).
    pub fn weighted_sums(&self, weights: &[u32], out: &mut [f64]) {
        out.fill(0.0);
        let w = self.layout.width();
        if w == 0 {
            return;
        }
        for (row, &k) in self.data.chunks_exact(w).zip(weights) {
            let k = f64::from(k);
            for (o, &x) in out.iter_mut().zip(row) {
                *o += k * x;
            }
        }
    }

    /// `out = Σ_i row_i` over the rows whose `mask` bit is set.
    pub fn masked_sums(&self, mask: &[bool], out: &mut [f64]) {
        out.fill(0.0);
        let w = self.layout.width();
        if w == 0 {
            return;
        }
        for (row, &on) in self.data.chunks_exact(w).zip(mask) {
            let k = f64::from(u8::from(on));
            for (o, &x) in out.iter_mut().zip(row) {
                *o += k * x;
            }
        }
    }

    /// The per-group sums of the rows: row `g` of the result is the sum of
    /// the rows `i` with `member[i] == g` (`groups` rows; every group must
    /// have a member for the result to mean anything). Resampling these rows
    /// with group weights is resampling the images with their group's weight.
    pub fn grouped(&self, member: &[usize], groups: usize) -> Dense {
        let w = self.layout.width();
        let mut data = vec![0.0; groups * w];
        if w > 0 {
            for (row, &g) in self.data.chunks_exact(w).zip(member) {
                for (o, &x) in data[g * w..(g + 1) * w].iter_mut().zip(row) {
                    *o += x;
                }
            }
        }
        Dense {
            layout: self.layout,
            rows: groups,
            data,
        }
    }

    /// `Σ_i row_i`.
    pub fn totals(&self) -> Vec<f64> {
        let mut out = vec![0.0; self.layout.width()];
        self.masked_sums(&vec![true; self.rows], &mut out);
        out
    }
}

/// The images sorted by key; a key that appears twice is an error.
pub(crate) fn sorted_by_key<'a>(
    images: &'a [ImageScores],
    what: &str,
) -> Result<Vec<&'a ImageScores>> {
    let mut sorted: Vec<&ImageScores> = images.iter().collect();
    sorted.sort_by(|a, b| a.key.cmp(&b.key));
    if let Some(w) = sorted.windows(2).find(|w| w[0].key == w[1].key) {
        return Err(Error::Config(format!(
            "{what}: image {:?} appears twice",
            w[0].key
        )));
    }
    Ok(sorted)
}

/// Whether the images hold the boundary measures: every one does (`true`)
/// or none does (`false`); a mix is an error naming an image without them.
pub(crate) fn holds_boundary(images: &[&ImageScores], what: &str) -> Result<bool> {
    let with = images.iter().filter(|im| im.boundary.is_some()).count();
    if with == 0 || with == images.len() {
        return Ok(with > 0);
    }
    let im = images.iter().find(|im| im.boundary.is_none());
    Err(Error::Config(format!(
        "{what}: image {:?}: no boundary measures, which other images have",
        im.map_or("", |im| im.key.as_str())
    )))
}

/// Checks that there are images and that every one holds what `metrics`
/// (and `boundary`: the boundary measures) needs for `classes` classes (one
/// entry per class, F-beta values in `[0, 1]`).
pub(crate) fn validate(
    images: &[&ImageScores],
    classes: &ClassSet,
    metrics: MetricSet,
    boundary: bool,
    what: &str,
) -> Result<()> {
    if images.is_empty() {
        return Err(Error::Config(format!("{what} holds no images")));
    }
    if !metrics.jaccard && !metrics.fwb && !boundary {
        return Err(Error::Config("no measures to resample".into()));
    }
    let n = classes.len();
    for im in images {
        let bad = |msg: String| Error::Config(format!("{what}: image {:?}: {msg}", im.key));
        if metrics.jaccard {
            match &im.counts {
                None => return Err(bad("no confusion counts".into())),
                Some(c) if c.len() != n => {
                    return Err(bad(format!("counts for {} classes, expected {n}", c.len())));
                }
                Some(_) => {}
            }
        }
        if metrics.fwb {
            match &im.fwb {
                None => return Err(bad("no F-beta values".into())),
                Some(f) if f.len() != n => {
                    return Err(bad(format!(
                        "F-beta values for {} classes, expected {n}",
                        f.len()
                    )));
                }
                Some(f) => {
                    if let Some(v) = f.iter().flatten().find(|v| !(0.0..=1.0).contains(*v)) {
                        return Err(bad(format!("F-beta value {v} outside [0, 1]")));
                    }
                }
            }
        }
        if boundary {
            match &im.boundary {
                None => return Err(bad("no boundary measures".into())),
                Some(b) if [b.counts.len(), b.bf.len(), b.distances.len()] != [n; 3] => {
                    return Err(bad(format!(
                        "boundary measures for {} classes, expected {n}",
                        b.counts.len()
                    )));
                }
                Some(_) => {}
            }
        }
    }
    Ok(())
}

/// The exact dataset-level accumulator of `images` (the point estimates),
/// with their boundary measures when `boundary` (summed as a run sums them;
/// the settings they were computed with do not enter the values).
pub(crate) fn accumulate(
    images: &[&ImageScores],
    classes: usize,
    metrics: MetricSet,
    boundary: bool,
) -> Result<Accumulator> {
    let mut acc = Accumulator::new(classes, metrics);
    if boundary {
        acc = acc.with_boundary(BoundaryParams::default());
    }
    for im in images {
        let bad =
            |e: crate::metrics::MeasureError| Error::Config(format!("image {:?}: {e}", im.key));
        acc.add_image(
            im.counts.as_deref().filter(|_| metrics.jaccard),
            im.fwb.as_deref().filter(|_| metrics.fwb),
        )
        .map_err(bad)?;
        if let Some(b) = im.boundary.as_ref().filter(|_| boundary) {
            acc.add_boundary(b).map_err(bad)?;
        }
    }
    Ok(acc)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::metrics::ClassCounts;

    fn image(key: &str, tp: u64, fp: u64, fn_: u64, f: Option<f64>) -> ImageScores {
        let bg = ClassCounts {
            tp: 10,
            fp: 0,
            fn_: 0,
            tn: 0,
        };
        ImageScores {
            key: key.into(),
            counts: Some(vec![bg, ClassCounts { tp, fp, fn_, tn: 0 }]),
            fwb: Some(vec![Some(1.0), f]),
            boundary: None,
        }
    }

    #[test]
    fn statistic_of_the_totals_equals_finish() {
        let classes = ClassSet::numbered(2).unwrap();
        let metrics = MetricSet::default();
        let ims = [
            image("b", 1, 2, 3, Some(0.25)),
            image("a", 4, 0, 1, None),
            image("c", 0, 1, 0, Some(0.5)),
        ];
        let sorted = sorted_by_key(&ims, "run").unwrap();
        validate(&sorted, &classes, metrics, false, "run").unwrap();
        assert_eq!(sorted[0].key, "a");
        let layout = Layout::new(&classes, metrics);
        let d = Dense::new(layout, &sorted);
        let mut out = vec![0.0; layout.stat_len()];
        layout.statistic(&d.totals(), &mut out);
        let s = accumulate(&sorted, 2, metrics, false)
            .unwrap()
            .finish(&classes);
        let c = &s.classes[1];
        let expect = [
            c.values.jaccard,
            c.values.precision,
            c.values.recall,
            c.values.dice,
            c.values.fwb,
        ];
        for (m, e) in expect.iter().enumerate() {
            assert_eq!(Some(out[M + m]), *e, "metric {m}");
        }
        assert_eq!(Some(out[2 * M]), s.mean.values.jaccard);
        // Weights 2, 0, 1 = the resample {a, a, c}.
        let mut sums = vec![0.0; layout.width()];
        d.weighted_sums(&[2, 0, 1], &mut sums);
        layout.statistic(&sums, &mut out);
        assert_eq!(out[M], 8.0 / 11.0);
        assert_eq!(out[M + 4], 0.5);
        let dup = [image("a", 1, 1, 1, None), image("a", 1, 1, 1, None)];
        let e = sorted_by_key(&dup, "run A").unwrap_err();
        assert!(e.to_string().contains("\"a\" appears twice"), "{e}");
    }
}
