//! Horizontal box plots of object occupancy, one box per set, as in the
//! paper's occupancy figure.

use std::path::Path;

use plotters::prelude::*;

use super::axis::Fit;
use super::frame::{AxesSpec, Orientation};
use super::options::{PlotError, PlotOptions};
use super::output::Target;
use super::render::{Canvas, DrawResult, Figure, OnAxes, check, render};
use super::tex::{axes_doc, num};
use super::theme::{BOX_FILL, TEXT};

/// The five numbers (and any outliers) of one box, in the unit of the axis
/// (percent of the image for occupancy).
///
/// The caller decides what the whiskers mean: the paper draws them at the
/// minimum and maximum; with Tukey fences, put the fences in `min`/`max` and
/// the points beyond them in `outliers`.
#[derive(Debug, Clone, PartialEq)]
pub struct BoxSeries {
    /// Tick label of the box, e.g. a test set or a scale factor (`"0.667"`).
    pub label: String,
    /// End of the left whisker.
    pub min: f64,
    /// First quartile: left edge of the box.
    pub q1: f64,
    /// Median: the line inside the box.
    pub median: f64,
    /// Third quartile: right edge of the box.
    pub q3: f64,
    /// End of the right whisker.
    pub max: f64,
    /// Values drawn as hollow circles beyond the whiskers; non-finite ones
    /// are skipped.
    pub outliers: Vec<f64>,
}

impl BoxSeries {
    /// A box without outliers, whiskers at `min` and `max`.
    ///
    /// ```
    /// let b = affmetrics::plot::BoxSeries::new("1", 0.8, 2.1, 3.0, 4.2, 9.5);
    /// assert!(b.outliers.is_empty());
    /// ```
    pub fn new(
        label: impl Into<String>,
        min: f64,
        q1: f64,
        median: f64,
        q3: f64,
        max: f64,
    ) -> Self {
        Self {
            label: label.into(),
            min,
            q1,
            median,
            q3,
            max,
            outliers: Vec::new(),
        }
    }

    fn check(&self) -> Result<(), String> {
        let v = [self.min, self.q1, self.median, self.q3, self.max];
        if v.iter().any(|x| !x.is_finite()) {
            return Err(format!(
                "box {:?} has a statistic that is not a finite number",
                self.label
            ));
        }
        if v.windows(2).any(|p| p[0] > p[1]) {
            return Err(format!(
                "box {:?} needs min ≤ q1 ≤ median ≤ q3 ≤ max, got {} {} {} {} {}",
                self.label, self.min, self.q1, self.median, self.q3, self.max
            ));
        }
        Ok(())
    }
}

/// Draws horizontal box plots, one per set, the first at the top, with the
/// values (e.g. object occupancy in %) along x, and writes a PNG, SVG or
/// pgfplots `.tex` file chosen by the extension of `path`.
///
/// Each box spans `q1..q3` with a line at the median and whiskers with caps
/// at `min` and `max`; outliers are hollow circles. `x_label` names the
/// value axis, [`PlotOptions::category_label`] the sets (e.g. "Scaling
/// factor"); [`PlotOptions::y_range`] scales the value axis (here x).
///
/// ```no_run
/// use std::path::Path;
/// use affmetrics::plot::{BoxSeries, PlotOptions, occupancy_boxes};
///
/// let sets = [
///     BoxSeries::new("0.5", 0.3, 0.9, 1.2, 1.6, 3.1),
///     BoxSeries::new("1", 1.1, 3.5, 4.9, 6.2, 12.4),
///     BoxSeries::new("2", 4.6, 14.1, 19.5, 24.8, 36.0),
/// ];
/// let opts = PlotOptions { category_label: Some("Scaling factor".into()), ..Default::default() };
/// occupancy_boxes(&sets, "Object occupancy (%)", &opts, Path::new("occupancy.png"))?;
/// # Ok::<(), affmetrics::plot::PlotError>(())
/// ```
///
/// # Errors
/// An unsupported extension, no sets, a non-finite or unordered statistic,
/// a figure too small for its labels, or an I/O error; each names `path`.
pub fn occupancy_boxes(
    series: &[BoxSeries],
    x_label: &str,
    opts: &PlotOptions,
    path: &Path,
) -> Result<(), PlotError> {
    occupancy_boxes_to(series, x_label, opts, &Target::file(path)?)
}

/// [`occupancy_boxes`] written to `target`: a file or standard output, as
/// PNG, SVG or a pgfplots `.tex` document (`boxplot prepared`, one per set).
///
/// # Errors
/// As [`occupancy_boxes`], naming the target.
pub fn occupancy_boxes_to(
    series: &[BoxSeries],
    x_label: &str,
    opts: &PlotOptions,
    target: &Target,
) -> Result<(), PlotError> {
    check(opts, target)?;
    let path = target.path();
    if series.is_empty() {
        return Err(PlotError::empty(path, "no sets to draw as boxes"));
    }
    for b in series {
        b.check().map_err(|m| PlotError::invalid(path, m))?;
    }
    let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
    for b in series {
        for v in b
            .outliers
            .iter()
            .copied()
            .filter(|v| v.is_finite())
            .chain([b.min, b.max])
        {
            lo = lo.min(v);
            hi = hi.max(v);
        }
    }
    let categories: Vec<String> = series.iter().map(|b| b.label.clone()).collect();
    let spec = AxesSpec {
        orientation: Orientation::Horizontal,
        categories: &categories,
        category_label: opts.category_label.as_deref(),
        value_label: x_label,
        range: opts.y_range,
        fit: Fit::Spread,
        data: (lo, hi),
        category_inset: 0.5,
        category_grid: false,
        legend: Vec::new(),
        title: opts.title.as_deref(),
    };
    let picture = OnAxes {
        spec,
        figure: Boxes { series },
    };
    render(&picture, opts, target)
}

struct Boxes<'a> {
    series: &'a [BoxSeries],
}

impl Figure for Boxes<'_> {
    fn draw_data<DB: DrawingBackend>(&self, canvas: Canvas<'_, DB>) -> DrawResult<DB> {
        let (root, theme, f) = (canvas.root, canvas.theme, canvas.frame);
        let half = (f.slot() * 0.25).min(theme.px(32.0) as f64).max(3.0);
        let cap = half * 0.5;
        let line = TEXT.stroke_width(theme.px(1.5).max(1) as u32);
        let median = TEXT.stroke_width(theme.px(3.0).max(2) as u32);
        let x = |v: f64| f.value_px(f.clamp(v)).round() as i32;
        for (i, b) in self.series.iter().enumerate() {
            let cy = f.category_px(i);
            let (top, bottom) = ((cy - half).round() as i32, (cy + half).round() as i32);
            let (cap_t, cap_b) = ((cy - cap).round() as i32, (cy + cap).round() as i32);
            let cy = cy.round() as i32;
            // Whiskers and their caps.
            root.draw(&PathElement::new(vec![(x(b.min), cy), (x(b.q1), cy)], line))?;
            root.draw(&PathElement::new(vec![(x(b.q3), cy), (x(b.max), cy)], line))?;
            for v in [b.min, b.max] {
                if f.in_range(v) {
                    root.draw(&PathElement::new(vec![(x(v), cap_t), (x(v), cap_b)], line))?;
                }
            }
            // The box, then the median over it.
            let rect = [(x(b.q1), top), (x(b.q3), bottom)];
            root.draw(&Rectangle::new(rect, BOX_FILL.filled()))?;
            root.draw(&Rectangle::new(rect, line))?;
            if f.in_range(b.median) {
                root.draw(&PathElement::new(
                    vec![(x(b.median), top), (x(b.median), bottom)],
                    median,
                ))?;
            }
            for v in b
                .outliers
                .iter()
                .copied()
                .filter(|v| v.is_finite() && f.in_range(*v))
            {
                let style = TEXT.stroke_width(theme.px(1.3).max(1) as u32);
                root.draw(&Circle::new((x(v), cy), theme.px(3.5).max(2), style))?;
            }
        }
        Ok(())
    }

    fn tex(&self, spec: &AxesSpec<'_>, opts: &PlotOptions, target: &Target) -> String {
        let (mut doc, _) = axes_doc("Box plots", spec, opts, target);
        doc.colour("boxfill", BOX_FILL);
        doc.colour("boxline", TEXT);
        doc.option("boxplot/draw direction=x");
        for (i, b) in self.series.iter().enumerate() {
            let prepared = format!(
                "boxplot prepared={{draw position={i}, lower whisker={}, lower quartile={}, \
                 median={}, upper quartile={}, upper whisker={}, box extend=0.5}}",
                num(Some(b.min)),
                num(Some(b.q1)),
                num(Some(b.median)),
                num(Some(b.q3)),
                num(Some(b.max)),
            );
            let style = format!(
                "{prepared}, fill=boxfill, draw=boxline, mark=o, mark options={{draw=boxline}}"
            );
            let outliers: Vec<Vec<String>> = b
                .outliers
                .iter()
                .filter(|v| v.is_finite())
                .map(|v| vec![num(Some(*v))])
                .collect();
            doc.push(&format!("% box {i}: {}", super::tex::escape(&b.label)));
            if outliers.is_empty() {
                doc.push(&format!("\\addplot[{style}] coordinates {{}};"));
            } else {
                let mut t = format!("\\addplot[{style}] table[y index=0] {{\nv\n");
                for r in outliers {
                    t.push_str(&r[0]);
                    t.push('\n');
                }
                t.push_str("};");
                doc.push(&t);
            }
        }
        doc.finish(&["statistics"])
    }
}
