//! Lines over a numeric x axis: precision–recall curves and measures
//! against the threshold, one line per model, as salient-object papers draw
//! them.

use std::path::Path;

use plotters::prelude::*;

use super::axis::Fit;
use super::frame::AxesSpec;
use super::legend::{LegendEntry, Swatch};
use super::options::{PlotError, PlotOptions, YRange};
use super::output::Target;
use super::render::{Canvas, DrawResult, Figure, OnAxes, check, render};
use super::tex::{axes_doc, num};
use super::theme::{Marker, model_colour};

/// One model's line: `(x, y)` points in drawing order.
#[derive(Debug, Clone, PartialEq)]
pub struct XyCurve {
    /// The model's name (legend entry; looked up in
    /// [`PlotOptions::model_order`]).
    pub name: String,
    /// The points; non-finite ones break the line.
    pub points: Vec<(f64, f64)>,
}

/// Precision (y) against recall (x), both from 0 to 1, one line per model
/// (`curves` hold `(recall, precision)` points, e.g. the 256 thresholds of
/// `affmetrics sod --curves`), written as PNG, SVG or pgfplots `.tex` by the
/// extension of `target`.
///
/// # Errors
/// No model, no finite point, an unsupported target or an I/O error, each
/// naming the target.
pub fn pr_curves_to(
    curves: &[XyCurve],
    opts: &PlotOptions,
    target: &Target,
) -> Result<(), PlotError> {
    let ticks: Vec<f64> = (0..=10).map(|i| f64::from(i) / 10.0).collect();
    let labels: Vec<String> = ticks.iter().map(|t| format!("{t:.1}")).collect();
    xy_curves_to(curves, &ticks, &labels, "Recall", "Precision", opts, target)
}

/// A measure (y, e.g. the F-measure) against the threshold 0..255 (x), one
/// line per model; otherwise as [`pr_curves_to`].
///
/// # Errors
/// As [`pr_curves_to`].
pub fn threshold_curves_to(
    curves: &[XyCurve],
    y_label: &str,
    opts: &PlotOptions,
    target: &Target,
) -> Result<(), PlotError> {
    let ticks: Vec<f64> = (0..=5).map(|i| f64::from(i) * 51.0).collect();
    let labels: Vec<String> = ticks.iter().map(|t| format!("{t}")).collect();
    xy_curves_to(curves, &ticks, &labels, "Threshold", y_label, opts, target)
}

/// Lines over evenly spaced x `ticks` (labelled `labels`): a point's x is
/// placed by linear interpolation between the first and the last tick.
fn xy_curves_to(
    curves: &[XyCurve],
    ticks: &[f64],
    labels: &[String],
    x_label: &str,
    y_label: &str,
    opts: &PlotOptions,
    target: &Target,
) -> Result<(), PlotError> {
    check(opts, target)?;
    if curves.is_empty() {
        return Err(PlotError::empty(target.path(), "no models"));
    }
    let (x0, x1) = (ticks[0], ticks[ticks.len() - 1]);
    let step = (x1 - x0) / (ticks.len() - 1) as f64;
    let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
    let mut unknown = 0;
    let mut lines = Vec::new();
    for c in curves {
        let style_index = match opts.model_order.iter().position(|m| *m == c.name) {
            Some(i) => i,
            None => {
                unknown += 1;
                opts.model_order.len() + unknown - 1
            }
        };
        let points: Vec<Option<(f64, f64)>> = c
            .points
            .iter()
            .map(|&(x, y)| (x.is_finite() && y.is_finite()).then(|| ((x - x0) / step, y)))
            .collect();
        for (_, y) in points.iter().flatten() {
            lo = lo.min(*y);
            hi = hi.max(*y);
        }
        lines.push(Line {
            name: &c.name,
            style_index,
            points,
        });
    }
    if lo > hi {
        return Err(PlotError::empty(
            target.path(),
            "no model has a finite point",
        ));
    }
    let legend = lines
        .iter()
        .map(|l| LegendEntry {
            label: l.name.to_string(),
            swatch: Swatch::Line(
                model_colour(l.style_index),
                Marker::for_index(l.style_index),
            ),
        })
        .collect();
    let mut opts = opts.clone();
    if opts.category_label.is_none() {
        opts.category_label = Some(x_label.to_string());
    }
    if opts.y_range == YRange::Percent0To100 {
        opts.y_range = YRange::Fixed { min: 0.0, max: 1.0 };
    }
    let spec = AxesSpec {
        fit: Fit::Spread,
        category_inset: 0.0,
        category_grid: true,
        ..AxesSpec::vertical(labels, y_label, &opts, (lo, hi), legend)
    };
    render(
        &OnAxes {
            spec,
            figure: XyLines { lines },
        },
        &opts,
        target,
    )
}

struct Line<'a> {
    name: &'a str,
    style_index: usize,
    /// `(x in tick steps from the first tick, y)`.
    points: Vec<Option<(f64, f64)>>,
}

struct XyLines<'a> {
    lines: Vec<Line<'a>>,
}

impl Figure for XyLines<'_> {
    fn draw_data<DB: DrawingBackend>(&self, canvas: Canvas<'_, DB>) -> DrawResult<DB> {
        let (root, theme, f) = (canvas.root, canvas.theme, canvas.frame);
        let (px0, px1) = (f.category_px(0), f.category_px(1));
        for l in &self.lines {
            let style = model_colour(l.style_index).stroke_width(theme.line_width);
            let mut run: Vec<(i32, i32)> = Vec::new();
            for p in l.points.iter().chain(std::iter::once(&None)) {
                match p {
                    Some((u, y)) if f.in_range(*y) => {
                        let x = px0 + u * (px1 - px0);
                        run.push((x.round() as i32, f.value_px(*y).round() as i32));
                    }
                    _ => {
                        if run.len() > 1 {
                            root.draw(&PathElement::new(std::mem::take(&mut run), style))?;
                        }
                        run.clear();
                    }
                }
            }
        }
        Ok(())
    }

    fn tex(&self, spec: &AxesSpec<'_>, opts: &PlotOptions, target: &Target) -> String {
        let (mut doc, _) = axes_doc("Curves", spec, opts, target);
        doc.option("unbounded coords=jump");
        for l in &self.lines {
            let name = format!("model{}", l.style_index);
            doc.colour(&name, model_colour(l.style_index));
            let rows: Vec<Vec<String>> = l
                .points
                .iter()
                .map(|p| match p {
                    Some((u, y)) => vec![num(Some(*u)), num(Some(*y))],
                    None => vec!["nan".into(), "nan".into()],
                })
                .collect();
            doc.table(
                &format!("color={name}, line width=1.4pt, no marks"),
                &["x", "y"],
                &rows,
                Some(l.name),
            );
        }
        doc.finish(&[])
    }
}

/// [`pr_curves_to`] to a file chosen by its extension.
///
/// # Errors
/// As [`pr_curves_to`].
pub fn pr_curves(curves: &[XyCurve], opts: &PlotOptions, path: &Path) -> Result<(), PlotError> {
    pr_curves_to(curves, opts, &Target::file(path)?)
}
