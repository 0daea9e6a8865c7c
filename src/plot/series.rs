//! Per-model value series shared by the curve and bar figures: checks,
//! non-finite values dropped, and each model's colour index.

use std::path::Path;

use super::options::PlotError;

/// One model's values, one per category; `None` where undefined or not finite.
pub(crate) struct ModelSeries<'a> {
    pub name: &'a str,
    pub values: Vec<Option<f64>>,
    /// Index into the palette and the marker list.
    pub style_index: usize,
}

/// Checks `series` against `n` categories (`what` names them in errors) and
/// returns the series with the range of their finite values.
pub(crate) fn prepare<'a>(
    n: usize,
    what: &str,
    series: &'a [(String, Vec<Option<f64>>)],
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
    for (name, values) in series {
        if values.len() != n {
            return Err(PlotError::invalid(
                path,
                format!("model {name:?} has {} values for {n} {what}", values.len()),
            ));
        }
        let style_index = match order.iter().position(|m| m == name) {
            Some(i) => i,
            None => {
                unknown += 1;
                order.len() + unknown - 1
            }
        };
        let values: Vec<Option<f64>> = values.iter().map(|v| v.filter(|x| x.is_finite())).collect();
        for v in values.iter().flatten() {
            lo = lo.min(*v);
            hi = hi.max(*v);
        }
        out.push(ModelSeries {
            name,
            values,
            style_index,
        });
    }
    if lo > hi {
        return Err(PlotError::empty(path, "no model has a finite value"));
    }
    Ok((out, (lo, hi)))
}
