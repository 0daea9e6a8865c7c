//! Grouped vertical bars: one group per class (and the average), one bar per
//! model, as in the paper's per-class comparison figures.

use std::path::Path;

use plotters::prelude::*;

use super::frame::AxesSpec;
use super::legend::{LegendEntry, Swatch};
use super::marks::{error_bar, undefined_bar};
use super::options::{PlotError, PlotOptions};
use super::output::Target;
use super::render::{Canvas, DrawResult, Figure, OnAxes, check, render};
use super::series::{ModelSeries, Series, from_pairs, prepare};
use super::tex::{axes_doc, num};
use super::theme::model_colour;

/// Draws grouped vertical bars, one group per entry of `groups` (class names,
/// typically ending with `"average"`) and one bar per model within a group,
/// with a legend above the plot and horizontal grid lines, and writes a PNG,
/// SVG or pgfplots `.tex` file chosen by the extension of `path`.
///
/// `series` holds `(model, values)` with one value per group, in percent;
/// `None` (or a non-finite value) draws no bar, leaving its place empty so
/// bars of one model stay at the same position in every group. Colours follow
/// [`PlotOptions::model_order`]. Bars start at 0 (or at the bottom of a
/// [`YRange::Fixed`](super::YRange::Fixed) range above 0).
///
/// ```no_run
/// use std::path::Path;
/// use affmetrics::plot::{PlotOptions, class_bars};
///
/// let groups = ["grasp", "cut", "wrap-grasp", "average"].map(String::from);
/// let series = vec![
///     ("CNN".to_string(), vec![Some(68.1), Some(55.0), None, Some(61.5)]),
///     ("M2F-AFF".to_string(), vec![Some(74.9), Some(70.2), Some(80.3), Some(75.1)]),
/// ];
/// class_bars(&groups, &series, "J (%)", &PlotOptions::default(), Path::new("classes.png"))?;
/// # Ok::<(), affmetrics::plot::PlotError>(())
/// ```
///
/// # Errors
/// An unsupported extension, no groups or models, a model whose value count
/// differs from the group count, no finite value at all, a figure too small
/// for its labels, or an I/O error; each names `path`.
pub fn class_bars(
    groups: &[String],
    series: &[(String, Vec<Option<f64>>)],
    y_label: &str,
    opts: &PlotOptions,
    path: &Path,
) -> Result<(), PlotError> {
    class_bars_to(
        groups,
        &from_pairs(series),
        y_label,
        opts,
        &Target::file(path)?,
    )
}

/// [`class_bars`] with [`Series`] (undefined values drawn as hatched "n/a"
/// stubs, intervals as error bars), written to `target`: a file or standard
/// output, as PNG, SVG or a pgfplots `.tex` document (one `ybar` plot per
/// model, the values inline).
///
/// # Errors
/// As [`class_bars`] (also an interval that is not an ordered pair of
/// numbers), naming the target.
pub fn class_bars_to(
    groups: &[String],
    series: &[Series],
    y_label: &str,
    opts: &PlotOptions,
    target: &Target,
) -> Result<(), PlotError> {
    check(opts, target)?;
    let path = target.path();
    let (models, data) = prepare(groups.len(), "classes", series, &opts.model_order, path)?;
    let legend = models
        .iter()
        .map(|m| LegendEntry {
            label: m.name.to_string(),
            swatch: Swatch::Bar(model_colour(m.style_index)),
        })
        .collect();
    let spec = AxesSpec::vertical(groups, y_label, opts, data, legend);
    let picture = OnAxes {
        spec,
        figure: Bars { models },
    };
    render(&picture, opts, target)
}

struct Bars<'a> {
    models: Vec<ModelSeries<'a>>,
}

impl Figure for Bars<'_> {
    fn draw_data<DB: DrawingBackend>(&self, canvas: Canvas<'_, DB>) -> DrawResult<DB> {
        let (root, theme, f) = (canvas.root, canvas.theme, canvas.frame);
        let n = self.models.len() as f64;
        let group = f.slot() * 0.8;
        let bar = group / n;
        let base = f.value_px(f.clamp(0.0)).round() as i32;
        let outline = theme.bar_outline();
        for (j, m) in self.models.iter().enumerate() {
            let colour = model_colour(m.style_index);
            for (i, v) in m.values.iter().enumerate() {
                let x0 = f.category_px(i) - group / 2.0 + j as f64 * bar;
                let (x0, x1) = (x0.round() as i32, (x0 + bar).round() as i32);
                if m.undefined[i] {
                    undefined_bar(root, theme, (x0, x1), base, &colour)?;
                    continue;
                }
                let Some(v) = v else { continue };
                let top = f.value_px(f.clamp(*v)).round() as i32;
                if top == base {
                    // A defined 0: a flat bar, so it reads as 0, not as missing.
                    let flat = theme.px(2.5).max(1);
                    root.draw(&Rectangle::new(
                        [(x0, base - flat), (x1, base)],
                        colour.filled(),
                    ))?;
                    continue;
                }
                let rect = [(x0, top), (x1, base)];
                root.draw(&Rectangle::new(rect, colour.filled()))?;
                root.draw(&Rectangle::new(rect, outline))?;
            }
        }
        // Error bars over every model's bars.
        let style = RGBColor(34, 34, 34).stroke_width(theme.px(1.5).max(1) as u32);
        for (j, m) in self.models.iter().enumerate() {
            for (i, iv) in m.intervals.iter().enumerate() {
                let Some([lo, hi]) = *iv else { continue };
                let x = f.category_px(i) - group / 2.0 + (j as f64 + 0.5) * bar;
                let y = |v: f64| f.value_px(f.clamp(v)).round() as i32;
                let half = ((bar * 0.25).round() as i32).max(1);
                error_bar(root, x.round() as i32, (y(lo), y(hi)), half, style)?;
            }
        }
        Ok(())
    }

    fn tex(&self, spec: &AxesSpec<'_>, opts: &PlotOptions, target: &Target) -> String {
        let (mut doc, axis) = axes_doc("Grouped bars", spec, opts, target);
        let n = self.models.len() as f64;
        let bar = 0.8 / n;
        doc.option(format!("ybar, bar width={}", num(Some(bar))));
        // An undefined value: a hatched stub 4 % of the axis high, "n/a" above.
        let stub = axis.lo.max(0.0) + 0.04 * (axis.hi - axis.lo);
        for (j, m) in self.models.iter().enumerate() {
            let name = format!("model{}", m.style_index);
            doc.colour(&name, model_colour(m.style_index));
            let shift = num(Some((j as f64 - (n - 1.0) / 2.0) * bar));
            let style = format!("fill={name}, draw=black!50, bar shift={shift}, area legend");
            value_table(&mut doc, m, &style, "draw=black!85, line width=0.6pt");
            if m.any_undefined() {
                let rows: Vec<Vec<String>> = (0..m.values.len())
                    .filter(|&i| m.undefined[i])
                    .map(|i| vec![i.to_string(), num(Some(stub))])
                    .collect();
                let style = format!(
                    "fill=white, draw={name}, pattern=north east lines, pattern color={name}, \
                     bar shift={shift}, nodes near coords={{n/a}}, \
                     every node near coord/.append style={{font=\\scriptsize, rotate=90, anchor=west}}"
                );
                doc.push("% undefined values (n/a): hatched stubs");
                doc.table(&style, &["x", "y"], &rows, None);
            }
        }
        doc.finish(&[])
    }
}

/// The `\addplot table` of a model's values (`nan` where there is none),
/// with `y error plus`/`y error minus` columns when it has intervals.
pub(crate) fn value_table(
    doc: &mut super::tex::TexDoc,
    m: &ModelSeries<'_>,
    style: &str,
    bars: &str,
) {
    let with_iv = m.any_interval();
    let rows: Vec<Vec<String>> = m
        .values
        .iter()
        .enumerate()
        .map(|(i, v)| {
            let mut row = vec![i.to_string(), num(*v)];
            if with_iv {
                let (plus, minus) = match (v, m.intervals[i]) {
                    (Some(v), Some([lo, hi])) => (Some(hi - v), Some(v - lo)),
                    _ => (None, None),
                };
                row.push(num(plus));
                row.push(num(minus));
            }
            row
        })
        .collect();
    if with_iv {
        let style =
            format!("{style}, error bars/.cd, y dir=both, y explicit, error bar style={{{bars}}}");
        doc.table_with(
            &style,
            &["x", "y", "ep", "em"],
            "y error plus=ep, y error minus=em",
            &rows,
            Some(m.name),
        );
    } else {
        doc.table(style, &["x", "y"], &rows, Some(m.name));
    }
}
