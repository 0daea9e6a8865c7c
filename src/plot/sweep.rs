//! Metric-versus-scale-factor curves, one line with markers per model, as in
//! the paper's robustness figure.

use std::path::Path;

use plotters::prelude::*;

use super::axis::Fit;
use super::bars::value_table;
use super::frame::AxesSpec;
use super::legend::{LegendEntry, Swatch};
use super::marks::{NA, error_bar};
use super::options::{PlotError, PlotOptions};
use super::output::Target;
use super::render::{Canvas, DrawResult, Figure, OnAxes, check, render};
use super::series::{ModelSeries, Series, from_pairs, prepare};
use super::tex::{axes_doc, mark, num};
use super::theme::{Marker, model_colour};

/// Draws one line with markers per model over categorical x ticks (the scale
/// factors, labelled exactly as given, e.g. `"0.5"`, `"0.667"`, `"1"`), with a
/// legend above the plot and a grid, and writes a PNG, SVG or pgfplots
/// `.tex` file chosen by the extension of `path`.
///
/// `series` holds `(model, values)` with one value per factor, in percent;
/// `None` (or a non-finite value) leaves a gap in that model's line. Colours
/// and markers follow [`PlotOptions::model_order`]; `y_label` names the
/// metric, [`PlotOptions::category_label`] the x axis (e.g. "Scaling factor").
///
/// ```no_run
/// use std::path::Path;
/// use affmetrics::plot::{PlotOptions, YRange, sweep_curves};
///
/// let factors = ["0.5", "0.667", "1", "1.5", "2"].map(String::from);
/// let series = vec![
///     ("DRNAtt".to_string(), vec![Some(21.0), Some(35.5), Some(58.2), Some(64.0), Some(60.1)]),
///     ("M2F-AFF".to_string(), vec![Some(18.4), None, Some(66.9), Some(73.2), Some(71.0)]),
/// ];
/// let opts = PlotOptions {
///     y_range: YRange::Percent0To100,
///     category_label: Some("Scaling factor".into()),
///     ..Default::default()
/// };
/// sweep_curves(&factors, &series, "Average J (%)", &opts, Path::new("sweep.svg"))?;
/// # Ok::<(), affmetrics::plot::PlotError>(())
/// ```
///
/// # Errors
/// An unsupported extension, no factors or models, a model whose value count
/// differs from the factor count, no finite value at all, a figure too small
/// for its labels, or an I/O error; each names `path`.
pub fn sweep_curves(
    factors: &[String],
    series: &[(String, Vec<Option<f64>>)],
    y_label: &str,
    opts: &PlotOptions,
    path: &Path,
) -> Result<(), PlotError> {
    sweep_curves_to(
        factors,
        &from_pairs(series),
        y_label,
        opts,
        &Target::file(path)?,
    )
}

/// [`sweep_curves`] with [`Series`] (an undefined value breaks the line and
/// is marked by a hollow circle and "n/a" at the foot of the plot; intervals
/// are error bars), written to `target`: a file or standard output, as PNG,
/// SVG or a pgfplots `.tex` document (one plot per model, the values
/// inline).
///
/// # Errors
/// As [`sweep_curves`] (also an interval that is not an ordered pair of
/// numbers), naming the target.
pub fn sweep_curves_to(
    factors: &[String],
    series: &[Series],
    y_label: &str,
    opts: &PlotOptions,
    target: &Target,
) -> Result<(), PlotError> {
    check(opts, target)?;
    let (models, data) = prepare(
        factors.len(),
        "scale factors",
        series,
        &opts.model_order,
        target.path(),
    )?;
    let legend = models
        .iter()
        .map(|m| LegendEntry {
            label: m.name.to_string(),
            swatch: Swatch::Line(
                model_colour(m.style_index),
                Marker::for_index(m.style_index),
            ),
        })
        .collect();
    let spec = AxesSpec {
        fit: Fit::Spread,
        category_inset: 0.3,
        category_grid: true,
        ..AxesSpec::vertical(factors, y_label, opts, data, legend)
    };
    let picture = OnAxes {
        spec,
        figure: Curves { models },
    };
    render(&picture, opts, target)
}

struct Curves<'a> {
    models: Vec<ModelSeries<'a>>,
}

impl Curves<'_> {
    /// Undefined values: at the foot of the plot, per factor one row per
    /// model that lacks a value there (stacked upwards), a hollow circle and "n/a" beside it, in the model's colour.
    fn draw_undefined<DB: DrawingBackend>(
        &self,
        root: &plotters::drawing::DrawingArea<DB, plotters::coord::Shift>,
        theme: &super::theme::Theme,
        f: &super::frame::Frame,
    ) -> DrawResult<DB> {
        use plotters::style::text_anchor::{HPos, VPos};
        let font = theme.tick_font * 0.8;
        let row = theme.text_size(NA, font).1.max(2 * theme.marker_radius) + theme.pad / 2;
        let n = self.models.first().map_or(0, |m| m.values.len());
        for i in 0..n {
            for (k, m) in self.models.iter().filter(|m| m.undefined[i]).enumerate() {
                let k = k as i32;
                let colour = model_colour(m.style_index);
                let x = f.category_px(i).round() as i32;
                let y = f.bottom - theme.pad - row / 2 - k * row;
                let r = theme.marker_radius;
                let hollow = colour.stroke_width(theme.px(1.5).max(1) as u32);
                root.draw(&Circle::new((x - r, y), r, hollow))?;
                let place =
                    super::theme::Place::new((x + theme.pad / 2, y), HPos::Left, VPos::Center);
                theme.text_in(root, NA, font, place, &colour)?;
            }
        }
        Ok(())
    }
}

impl Figure for Curves<'_> {
    fn draw_data<DB: DrawingBackend>(&self, canvas: Canvas<'_, DB>) -> DrawResult<DB> {
        let (root, theme, f) = (canvas.root, canvas.theme, canvas.frame);
        for m in &self.models {
            let colour = model_colour(m.style_index);
            let style = colour.stroke_width(theme.line_width);
            let point = |i: usize, v: f64| (f.category_px(i), v);
            // Consecutive defined values form a line; a gap breaks it.
            for pair in m.values.windows(2).enumerate() {
                if let (i, [Some(a), Some(b)]) = pair {
                    let (x0, v0) = point(i, *a);
                    let (x1, v1) = point(i + 1, *b);
                    if let Some(((xa, va), (xb, vb))) =
                        clip((x0, v0), (x1, v1), f.axis.lo, f.axis.hi)
                    {
                        let pa = (xa.round() as i32, f.value_px(va).round() as i32);
                        let pb = (xb.round() as i32, f.value_px(vb).round() as i32);
                        root.draw(&PathElement::new(vec![pa, pb], style))?;
                    }
                }
            }
            let bar = colour.stroke_width(theme.px(1.5).max(1) as u32);
            for (i, iv) in m.intervals.iter().enumerate() {
                let Some([lo, hi]) = *iv else { continue };
                let y = |v: f64| f.value_px(f.clamp(v)).round() as i32;
                let x = f.category_px(i).round() as i32;
                error_bar(root, x, (y(lo), y(hi)), theme.marker_radius, bar)?;
            }
            let marker = Marker::for_index(m.style_index);
            for (i, v) in m.values.iter().enumerate() {
                if let Some(v) = v.filter(|v| f.in_range(*v)) {
                    let at = (
                        f.category_px(i).round() as i32,
                        f.value_px(v).round() as i32,
                    );
                    theme.marker(root, marker, at, &colour)?;
                }
            }
        }
        self.draw_undefined(root, theme, f)
    }

    fn tex(&self, spec: &AxesSpec<'_>, opts: &PlotOptions, target: &Target) -> String {
        let (mut doc, axis) = axes_doc("Curves over scale factors", spec, opts, target);
        doc.option("unbounded coords=jump");
        let step = 0.06 * (axis.hi - axis.lo);
        let mut stacked = vec![0usize; spec.categories.len()];
        for m in &self.models {
            let name = format!("model{}", m.style_index);
            doc.colour(&name, model_colour(m.style_index));
            let style = format!(
                "color={name}, line width=1.4pt, {}, mark size=2.5pt",
                mark(Marker::for_index(m.style_index))
            );
            value_table(
                &mut doc,
                m,
                &style,
                &format!("draw={name}, line width=0.8pt"),
            );
            if m.any_undefined() {
                doc.push("% undefined values (n/a): hollow marks at the foot of the plot");
                let rows: Vec<Vec<String>> = (0..m.values.len())
                    .filter(|&i| m.undefined[i])
                    .map(|i| {
                        stacked[i] += 1;
                        let y = axis.lo + step * stacked[i] as f64;
                        vec![i.to_string(), num(Some(y))]
                    })
                    .collect();
                let style = format!(
                    "only marks, mark=o, color={name}, nodes near coords={{n/a}}, \
                     every node near coord/.append style={{font=\\scriptsize, anchor=west, text={name}}}"
                );
                doc.table(&style, &["x", "y"], &rows, None);
            }
        }
        doc.finish(&[])
    }
}

/// The part of the segment from `a` to `b` (x in pixels, value in data
/// units) whose value lies in `lo..=hi`.
type Point = (f64, f64);
fn clip(a: Point, b: Point, lo: f64, hi: f64) -> Option<(Point, Point)> {
    let (mut t0, mut t1) = (0.0f64, 1.0f64);
    let dv = b.1 - a.1;
    for (p, q) in [(-dv, a.1 - lo), (dv, hi - a.1)] {
        if p == 0.0 {
            if q < 0.0 {
                return None;
            }
        } else {
            let r = q / p;
            if p < 0.0 {
                t0 = t0.max(r);
            } else {
                t1 = t1.min(r);
            }
        }
    }
    if t0 > t1 {
        return None;
    }
    let at = |t: f64| (a.0 + t * (b.0 - a.0), a.1 + t * dv);
    Some((at(t0), at(t1)))
}

#[cfg(test)]
mod tests {
    use super::clip;

    #[test]
    fn clips_to_the_value_range() {
        assert_eq!(
            clip((0.0, 50.0), (10.0, 60.0), 0.0, 100.0),
            Some(((0.0, 50.0), (10.0, 60.0)))
        );
        assert_eq!(
            clip((0.0, 50.0), (10.0, 150.0), 0.0, 100.0),
            Some(((0.0, 50.0), (5.0, 100.0)))
        );
        assert_eq!(clip((0.0, 110.0), (10.0, 120.0), 0.0, 100.0), None);
        assert_eq!(
            clip((0.0, -10.0), (10.0, 10.0), 0.0, 100.0),
            Some(((5.0, 0.0), (10.0, 10.0)))
        );
    }
}
