//! Object occupancy of label masks (percent of pixels that belong to the
//! object classes) and the box statistics that describe a set of them
//! (docs/metrics.md §3).
//!
//! ```
//! use ndarray::array;
//! use affmetrics::{BoxStats, occupancy::ObjectSet, occupancy};
//!
//! let objects = ObjectSet::non_background(Some(0), None);
//! let mask = array![[0u16, 1], [2, 0]];
//! assert_eq!(occupancy(mask.view(), &objects), Some(50.0));
//! let stats = BoxStats::from_values(&[50.0, 10.0, 30.0]).unwrap();
//! assert_eq!((stats.min, stats.median, stats.max), (10.0, 30.0, 50.0));
//! ```

use std::fmt::Write as _;

use ndarray::ArrayView2;
use serde::Serialize;

use std::path::Path;

use crate::error::{Error, Result};
use crate::io::{CsvTable, table_number};
use crate::metrics::ExactSum;

/// Which class ids count as "object" pixels.
#[derive(Clone, PartialEq, Eq)]
pub struct ObjectSet {
    /// `table[id]`: whether `id` is an object class, for every `u16` id.
    table: Box<[bool]>,
}

impl std::fmt::Debug for ObjectSet {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let excluded = self.table.iter().filter(|&&b| !b).count();
        if excluded <= self.table.len() / 2 {
            let ids: Vec<usize> = (0..self.table.len()).filter(|&i| !self.table[i]).collect();
            write!(f, "ObjectSet(all ids but {ids:?})")
        } else {
            write!(f, "ObjectSet({:?})", self.ids())
        }
    }
}

impl ObjectSet {
    /// Exactly the given class ids are objects.
    ///
    /// ```
    /// let s = affmetrics::occupancy::ObjectSet::classes(&[1, 2]);
    /// assert!(s.contains(2) && !s.contains(3) && !s.contains(0));
    /// ```
    pub fn classes(ids: &[u16]) -> Self {
        let mut table = vec![false; 1 << 16].into_boxed_slice();
        for &id in ids {
            table[usize::from(id)] = true;
        }
        Self { table }
    }

    /// Every id is an object except the background and the ignore id (either
    /// may be `None`). This is docs/metrics.md's default: "all non-background
    /// classes"; ignored pixels are not objects either.
    ///
    /// ```
    /// let s = affmetrics::occupancy::ObjectSet::non_background(Some(0), Some(255));
    /// assert!(s.contains(1) && s.contains(7) && !s.contains(0) && !s.contains(255));
    /// ```
    pub fn non_background(background: Option<u16>, ignore: Option<u16>) -> Self {
        let mut table = vec![true; 1 << 16].into_boxed_slice();
        for id in [background, ignore].into_iter().flatten() {
            table[usize::from(id)] = false;
        }
        Self { table }
    }

    /// The same set without `id` (e.g. the pad label of a rescaled set).
    pub fn without(mut self, id: u16) -> Self {
        self.table[usize::from(id)] = false;
        self
    }

    /// Whether `id` is an object class.
    pub fn contains(&self, id: u16) -> bool {
        self.table[usize::from(id)]
    }

    /// The object ids, ascending (up to 65,536 of them).
    pub fn ids(&self) -> Vec<u16> {
        (0..=u16::MAX).filter(|&i| self.contains(i)).collect()
    }
}

/// Number of pixels of `mask` whose class is in `objects`.
///
/// ```
/// use affmetrics::{occupancy::ObjectSet, occupancy::object_pixels};
/// let m = ndarray::array![[0u16, 1, 2], [3, 1, 0]];
/// assert_eq!(object_pixels(m.view(), &ObjectSet::classes(&[1, 2])), 3);
/// ```
pub fn object_pixels(mask: ArrayView2<u16>, objects: &ObjectSet) -> u64 {
    let table = &objects.table;
    let count_slice = |s: &[u16]| s.iter().filter(|&&v| table[usize::from(v)]).count() as u64;
    match mask.as_slice_memory_order() {
        Some(s) => count_slice(s),
        None => mask.iter().filter(|&&v| table[usize::from(v)]).count() as u64,
    }
}

/// Object occupancy of one mask in percent:
/// `occupancy = 100 · #{x : mask(x) ∈ objects} / (W·H)`.
///
/// `None` for a mask with no pixels. The value is `(100·count) / (W·H)`
/// computed as one correctly rounded `f64` division (the same as NumPy's
/// `100 * count / size`).
///
/// ```
/// use affmetrics::{occupancy::ObjectSet, occupancy};
/// let m = ndarray::array![[0u16, 0, 0, 1], [0, 0, 2, 3]];
/// // object set {1, 2}: 2 of 8 pixels
/// assert_eq!(occupancy(m.view(), &ObjectSet::classes(&[1, 2])), Some(25.0));
/// ```
pub fn occupancy(mask: ArrayView2<u16>, objects: &ObjectSet) -> Option<f64> {
    let total = mask.len() as u64;
    (total > 0).then(|| (100 * object_pixels(mask, objects)) as f64 / total as f64)
}

/// Which values a box plot's whiskers show.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Whiskers {
    /// The minimum and the maximum (the paper's box plots).
    #[default]
    MinMax,
    /// Tukey's rule: the most extreme values within `q1 − 1.5·IQR` and
    /// `q3 + 1.5·IQR` (the fences clipped to the data).
    Tukey,
}

/// Box statistics of a set of values: five-number summary and mean.
///
/// Quartiles interpolate linearly between order statistics, NumPy's default
/// (Hyndman & Fan type 7): with the values sorted as `x_0 ≤ … ≤ x_{n−1}`, the
/// `p`-quantile is at `h = (n−1)·p`, `x_⌊h⌋ + (h − ⌊h⌋)·(x_{⌊h⌋+1} − x_⌊h⌋)`,
/// evaluated as `numpy.percentile` does so that the results are bit-identical.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct BoxStats {
    /// Number of values.
    pub n: usize,
    /// Smallest value.
    pub min: f64,
    /// Lower quartile (25th percentile).
    pub q1: f64,
    /// Median (50th percentile).
    pub median: f64,
    /// Upper quartile (75th percentile).
    pub q3: f64,
    /// Largest value.
    pub max: f64,
    /// Mean: the exact sum rounded once, divided by `n`.
    pub mean: f64,
    /// The lower Tukey whisker: the smallest value `≥ q1 − 1.5·(q3 − q1)`.
    pub tukey_low: f64,
    /// The upper Tukey whisker: the largest value `≤ q3 + 1.5·(q3 − q1)`.
    pub tukey_high: f64,
}

impl BoxStats {
    /// The statistics of `values` (any order); `None` if it is empty or holds
    /// a value that is not finite.
    ///
    /// ```
    /// use affmetrics::BoxStats;
    /// // numpy.percentile([1, 2, 3, 4, 100], [0, 25, 50, 75, 100]) = [1, 2, 3, 4, 100]
    /// let s = BoxStats::from_values(&[4.0, 100.0, 1.0, 3.0, 2.0]).unwrap();
    /// assert_eq!((s.min, s.q1, s.median, s.q3, s.max), (1.0, 2.0, 3.0, 4.0, 100.0));
    /// assert_eq!(s.mean, 22.0);
    /// // IQR = 2, upper fence 4 + 3 = 7: the Tukey whisker stops at 4.
    /// assert_eq!((s.tukey_low, s.tukey_high), (1.0, 4.0));
    /// // Interpolation: h = (4 − 1)·0.25 = 0.75 → 10 + 0.75·(20 − 10).
    /// let s = BoxStats::from_values(&[10.0, 20.0, 30.0, 40.0]).unwrap();
    /// assert_eq!((s.q1, s.median, s.q3), (17.5, 25.0, 32.5));
    /// ```
    pub fn from_values(values: &[f64]) -> Option<Self> {
        if values.is_empty() || values.iter().any(|v| !v.is_finite()) {
            return None;
        }
        let mut x = values.to_vec();
        x.sort_by(f64::total_cmp);
        let n = x.len();
        let (mut pos, mut neg) = (ExactSum::default(), ExactSum::default());
        for &v in &x {
            if v >= 0.0 {
                pos.add_value(v);
            } else {
                neg.add_value(-v);
            }
        }
        let mean = (pos.value() - neg.value()) / n as f64;
        let (q1, median, q3) = (
            quantile_sorted(&x, 0.25),
            quantile_sorted(&x, 0.5),
            quantile_sorted(&x, 0.75),
        );
        let iqr = q3 - q1;
        let (lo_fence, hi_fence) = (q1 - 1.5 * iqr, q3 + 1.5 * iqr);
        let tukey_low = x.iter().copied().find(|&v| v >= lo_fence).unwrap_or(x[0]);
        let tukey_high = x
            .iter()
            .rev()
            .copied()
            .find(|&v| v <= hi_fence)
            .unwrap_or(x[n - 1]);
        Some(Self {
            n,
            min: x[0],
            q1,
            median,
            q3,
            max: x[n - 1],
            mean,
            tukey_low,
            tukey_high,
        })
    }

    /// The lower and upper whisker under the given rule.
    ///
    /// ```
    /// use affmetrics::{BoxStats, occupancy::Whiskers};
    /// let s = BoxStats::from_values(&[1.0, 2.0, 3.0, 4.0, 100.0]).unwrap();
    /// assert_eq!(s.whiskers(Whiskers::MinMax), (1.0, 100.0));
    /// assert_eq!(s.whiskers(Whiskers::Tukey), (1.0, 4.0));
    /// ```
    pub fn whiskers(&self, rule: Whiskers) -> (f64, f64) {
        match rule {
            Whiskers::MinMax => (self.min, self.max),
            Whiskers::Tukey => (self.tukey_low, self.tukey_high),
        }
    }
}

/// The `p`-quantile (type 7) of sorted, non-empty `x`: the one quantile of
/// the crate, [`crate::stats::quantile_sorted`] (NumPy's arithmetic).
fn quantile_sorted(x: &[f64], p: f64) -> f64 {
    crate::stats::quantile_of(x, p).unwrap_or(f64::NAN)
}

/// Renders box statistics as a pgfplots table (whitespace-separated, header
/// `lw uw lq uq med`, one row per set in the given order), ready for
/// `\pgfplotstableread` and `boxplot prepared from table`.
pub fn pgfplots_table(sets: &[BoxStats], whiskers: Whiskers) -> String {
    let mut s = String::from("lw uw lq uq med\n");
    for b in sets {
        let (lw, uw) = b.whiskers(whiskers);
        let _ = writeln!(s, "{lw} {uw} {} {} {}", b.q1, b.q3, b.median);
    }
    s
}

/// An occupancy CSV read back: either the box statistics per set that
/// `rescale` and `occupancy` write (`set,n,min,q1,median,q3,max,mean`), or
/// per-image values (`[set,]image,occupancy`, empty cells for masks without
/// pixels), grouped by set in file order.
#[derive(Debug, Clone, PartialEq)]
pub enum OccupancyTable {
    /// Per set: its label and `[min, q1, median, q3, max]`.
    Boxes(Vec<(String, [f64; 5])>),
    /// Per set: its label and the defined values, in file order.
    Values(Vec<(String, Vec<f64>)>),
}

/// Reads an occupancy CSV (see [`OccupancyTable`]); a per-image file
/// without a `set` column is one set named `default_set`.
pub fn read_occupancy_table(path: &Path, default_set: &str) -> Result<OccupancyTable> {
    let t = CsvTable::read(path)?;
    let col = |n: &str| t.column(n);
    if let (Some(is), Some(imin), Some(iq1), Some(imed), Some(iq3), Some(imax)) = (
        col("set"),
        col("min"),
        col("q1"),
        col("median"),
        col("q3"),
        col("max"),
    ) {
        let mut sets = Vec::with_capacity(t.rows.len());
        for i in 0..t.rows.len() {
            let mut five = [0.0; 5];
            for (v, c) in five.iter_mut().zip([imin, iq1, imed, iq3, imax]) {
                *v = table_number(path, i, t.cell(i, c))?;
            }
            sets.push((t.cell(i, is).to_string(), five));
        }
        Ok(OccupancyTable::Boxes(sets))
    } else if let Some(iocc) = col("occupancy") {
        let iset = col("set");
        let mut groups: Vec<(String, Vec<f64>)> = Vec::new();
        for i in 0..t.rows.len() {
            let cell = t.cell(i, iocc);
            if cell.is_empty() {
                continue;
            }
            let v = table_number(path, i, cell)?;
            let set = iset.map_or(default_set, |c| t.cell(i, c));
            match groups.iter_mut().find(|g| g.0 == set) {
                Some(g) => g.1.push(v),
                None => groups.push((set.to_string(), vec![v])),
            }
        }
        Ok(OccupancyTable::Values(groups))
    } else {
        Err(Error::format(
            path,
            "not an occupancy file: expected the columns set,n,min,q1,median,q3,max,mean or image,occupancy",
        ))
    }
}

/// The occupancy of every mask file in `paths` (`None` for a mask without
/// pixels), read in parallel on the current rayon pool, in the order given.
/// `progress` is called once per mask; `check` before each one, and its
/// error (e.g. an interrupt) stops the work.
pub fn occupancies_of_files(
    paths: &[&std::path::Path],
    objects: &ObjectSet,
    max_pixels: u64,
    progress: &(dyn Fn() + Sync),
    check: &(dyn Fn() -> crate::error::Result<()> + Sync),
) -> crate::error::Result<Vec<Option<f64>>> {
    use rayon::prelude::*;
    paths
        .par_iter()
        .map_init(
            || crate::io::MaskReader::with_max_pixels(max_pixels),
            |reader, path| {
                check()?;
                let m = reader.read(path)?;
                progress();
                Ok(occupancy(m.view(), objects))
            },
        )
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn quantiles_match_numpy_lerp() {
        // numpy.percentile([0.1, 0.2, 0.7], 25) == 0.15000000000000002
        let s = BoxStats::from_values(&[0.7, 0.1, 0.2]).unwrap();
        assert_eq!(s.q1, 0.15000000000000002);
        assert_eq!(s.q3, 0.44999999999999996);
        let one = BoxStats::from_values(&[3.5]).unwrap();
        assert_eq!(
            (one.min, one.q1, one.median, one.q3, one.max),
            (3.5, 3.5, 3.5, 3.5, 3.5)
        );
        assert!(BoxStats::from_values(&[]).is_none());
        assert!(BoxStats::from_values(&[1.0, f64::NAN]).is_none());
        let neg = BoxStats::from_values(&[-1.0, 3.0]).unwrap();
        assert_eq!(neg.mean, 1.0);
    }

    #[test]
    fn occupancy_of_strided_views() {
        let m = ndarray::array![[1u16, 0, 1], [0, 1, 0]];
        let objects = ObjectSet::classes(&[1]);
        let t = m.t();
        assert_eq!(object_pixels(t, &objects), 3);
        assert_eq!(
            occupancy(m.slice(ndarray::s![.., ..;2]), &objects),
            Some(50.0)
        );
        let empty = ndarray::Array2::<u16>::zeros((0, 3));
        assert_eq!(occupancy(empty.view(), &objects), None);
        assert!(
            !ObjectSet::non_background(Some(0), None)
                .without(5)
                .contains(5)
        );
    }
}

#[cfg(test)]
mod table_tests {
    use super::*;

    use crate::io::text_file as file;

    #[test]
    fn per_image_values_group_by_set_in_file_order() {
        let f = file(
            "set,image,occupancy
x2,a,3.5
x0.5,a,1
x2,b,
x2,c,4
",
        );
        let t = read_occupancy_table(f.path(), "unused").unwrap();
        let want = vec![
            ("x2".to_string(), vec![3.5, 4.0]),
            ("x0.5".to_string(), vec![1.0]),
        ];
        assert_eq!(t, OccupancyTable::Values(want));
        let f = file(
            "image,occupancy
a,2
",
        );
        let t = read_occupancy_table(f.path(), "gt").unwrap();
        assert_eq!(t, OccupancyTable::Values(vec![("gt".into(), vec![2.0])]));
    }

    #[test]
    fn box_rows_and_bad_files() {
        let f = file(
            "set,n,min,q1,median,q3,max,mean
x1,3,1,2,3,4,5,3
",
        );
        let t = read_occupancy_table(f.path(), "").unwrap();
        assert_eq!(
            t,
            OccupancyTable::Boxes(vec![("x1".into(), [1.0, 2.0, 3.0, 4.0, 5.0])])
        );
        let f = file(
            "set,n,min,q1,median,q3,max,mean
x1,3,1,2,inf,4,5,3
",
        );
        let e = read_occupancy_table(f.path(), "").unwrap_err();
        assert!(
            e.to_string().contains("line 2: \"inf\" is not a number"),
            "{e}"
        );
        let f = file(
            "a,b
1,2
",
        );
        let e = read_occupancy_table(f.path(), "").unwrap_err();
        assert!(e.to_string().contains("not an occupancy file"), "{e}");
    }
}

#[cfg(test)]
mod examples {
    //! The examples of this module's items (internal, so not doctests).

    #[test]
    fn example_pgfplots_table() {
        use crate::occupancy::{BoxStats, Whiskers, pgfplots_table};
        let s = BoxStats::from_values(&[1.0, 2.0, 3.0, 4.0, 100.0]).unwrap();
        assert_eq!(
            pgfplots_table(&[s], Whiskers::MinMax),
            "lw uw lq uq med\n1 100 2 4 3\n"
        );
    }
}
