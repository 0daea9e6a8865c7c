//! Per-model value series shared by the curve and bar figures: checks,
//! non-finite values dropped, undefined values and intervals kept apart,
//! and each model's colour index.

use std::path::Path;

use super::options::PlotError;

/// One value of a model in a category of a bar or curve figure.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Value {
    /// A number (in the unit of the value axis, usually percent).
    Number(f64),
    /// The model has the category but the value is undefined (for instance
    /// J of a class that is neither annotated nor predicted): drawn as a
    /// hatched stub marked "n/a" (bars) or an "n/a" mark (curves), never
    /// like 0.
    Undefined,
    /// The model has no such category: nothing is drawn.
    Absent,
}

/// One model's values for [`class_bars_to`](super::class_bars_to) and
/// [`sweep_curves_to`](super::sweep_curves_to): a value per category and,
/// optionally, an interval per category drawn as an error bar.
///
/// ```
/// use affmetrics::plot::{Series, Value};
///
/// let s = Series::new("CNN", vec![Value::Number(61.5), Value::Undefined])
///     .with_intervals(vec![Some([58.0, 64.9]), None]);
/// assert_eq!(s.intervals.len(), 2);
/// let plain = Series::from_options("CNN", &[Some(61.5), None]);
/// assert_eq!(plain.values[1], Value::Absent);
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct Series {
    /// The model's name (legend entry; looked up in
    /// [`PlotOptions::model_order`](super::PlotOptions::model_order)).
    pub name: String,
    /// One value per category.
    pub values: Vec<Value>,
    /// Empty, or one `[lo, hi]` per category (`None` where there is none).
    pub intervals: Vec<Option<[f64; 2]>>,
}

impl Series {
    /// A series without intervals.
    pub fn new(name: impl Into<String>, values: Vec<Value>) -> Self {
        Self {
            name: name.into(),
            values,
            intervals: Vec::new(),
        }
    }

    /// The series with an interval per category.
    pub fn with_intervals(mut self, intervals: Vec<Option<[f64; 2]>>) -> Self {
        self.intervals = intervals;
        self
    }

    /// The plain form the older functions take: `None` (or a non-finite
    /// value) is [`Value::Absent`], drawn as nothing.
    pub fn from_options(name: impl Into<String>, values: &[Option<f64>]) -> Self {
        let values = values
            .iter()
            .map(|v| match v {
                Some(x) if x.is_finite() => Value::Number(*x),
                _ => Value::Absent,
            })
            .collect();
        Self::new(name, values)
    }
}

/// The plain `(model, values)` pairs of the older functions as series.
pub(crate) fn from_pairs(pairs: &[(String, Vec<Option<f64>>)]) -> Vec<Series> {
    pairs
        .iter()
        .map(|(name, values)| Series::from_options(name.clone(), values))
        .collect()
}

/// One model's values, one per category, checked.
pub(crate) struct ModelSeries<'a> {
    pub name: &'a str,
    /// `None` where undefined, absent or not finite.
    pub values: Vec<Option<f64>>,
    /// Where the value is undefined (to be marked).
    pub undefined: Vec<bool>,
    /// Finite, ordered intervals (`None` elsewhere).
    pub intervals: Vec<Option<[f64; 2]>>,
    /// Index into the palette and the marker list.
    pub style_index: usize,
}

impl ModelSeries<'_> {
    /// Whether any value is marked undefined.
    pub(crate) fn any_undefined(&self) -> bool {
        self.undefined.iter().any(|u| *u)
    }

    /// Whether any interval is drawn.
    pub(crate) fn any_interval(&self) -> bool {
        self.intervals.iter().any(Option::is_some)
    }
}

/// Checks `series` against `n` categories (`what` names them in errors) and
/// returns the series with the range of their finite values and intervals.
pub(crate) fn prepare<'a>(
    n: usize,
    what: &str,
    series: &'a [Series],
    order: &[String],
    path: &Path,
) -> Result<(Vec<ModelSeries<'a>>, (f64, f64)), PlotError> {
    if n == 0 {
        return Err(PlotError::empty(path, format!("no {what}")));
    }
    if series.is_empty() {
        return Err(PlotError::empty(path, "no models"));
    }
    let mut unknown = 0;
    let mut out = Vec::with_capacity(series.len());
    let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
    for s in series {
        let name = &s.name;
        if s.values.len() != n {
            return Err(PlotError::invalid(
                path,
                format!(
                    "model {name:?} has {} values for {n} {what}",
                    s.values.len()
                ),
            ));
        }
        if !s.intervals.is_empty() && s.intervals.len() != n {
            return Err(PlotError::invalid(
                path,
                format!(
                    "model {name:?} has {} intervals for {n} {what}",
                    s.intervals.len()
                ),
            ));
        }
        let style_index = match order.iter().position(|m| m == name) {
            Some(i) => i,
            None => {
                unknown += 1;
                order.len() + unknown - 1
            }
        };
        let values: Vec<Option<f64>> = s
            .values
            .iter()
            .map(|v| match v {
                Value::Number(x) if x.is_finite() => Some(*x),
                _ => None,
            })
            .collect();
        let undefined = s.values.iter().map(|v| *v == Value::Undefined).collect();
        let mut intervals = vec![None; n];
        for (i, iv) in s.intervals.iter().enumerate() {
            let Some([a, b]) = *iv else { continue };
            if !(a.is_finite() && b.is_finite() && a <= b) {
                return Err(PlotError::invalid(
                    path,
                    format!(
                        "model {name:?}: the interval [{a}, {b}] of category {} is not an ordered pair of numbers",
                        i + 1
                    ),
                ));
            }
            intervals[i] = Some([a, b]);
            lo = lo.min(a);
            hi = hi.max(b);
        }
        for v in values.iter().flatten() {
            lo = lo.min(*v);
            hi = hi.max(*v);
        }
        out.push(ModelSeries {
            name,
            values,
            undefined,
            intervals,
            style_index,
        });
    }
    if lo > hi {
        if out.iter().any(ModelSeries::any_undefined) {
            // Only undefined values: an axis from 0 to 100 shows their marks.
            return Ok((out, (0.0, 100.0)));
        }
        return Err(PlotError::empty(path, "no model has a finite value"));
    }
    Ok((out, (lo, hi)))
}
