//! The confusion-matrix heat map: annotation classes down the left,
//! prediction classes along the bottom, values printed in the cells of
//! matrices of at most [`MAX_LABELLED`] classes, undefined cells hatched and
//! marked "n/a", and a colour bar on the right.
//!
//! Cells are shaded from white to the palette's blue by their share: a
//! normalized matrix by its value, a matrix of counts by the count over its
//! row's sum (the share of the annotation class's pixels), since raw counts
//! would leave every class but the background white.

use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, VPos};

use super::axis::{Fit, ValueAxis};
use super::confusion::{ConfusionTable, Normalization};
use super::labels::{CategoryLabels, fit_below, fit_beside};
use super::marks::hatch;
use super::options::{PlotError, PlotOptions, YRange};
use super::output::Target;
use super::render::{DrawResult, Picture, check, render};
use super::theme::{AXIS, PALETTE, Place, Theme};

/// Matrices with at most this many rows and columns get their values
/// printed in the cells.
pub const MAX_LABELLED: usize = 20;

/// Draws the heat map of `table` (rows = annotation, columns = prediction)
/// and writes it to `target` as PNG, SVG or a pgfplots `.tex` document.
///
/// ```no_run
/// use std::path::Path;
/// use affmetrics::plot::{PlotOptions, Target, confusion_heatmap, read_confusion};
///
/// let table = read_confusion(Path::new("cm.csv"))?;
/// let target = Target::file(Path::new("cm.png"))?;
/// confusion_heatmap(&table, &PlotOptions::default(), &target)?;
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
///
/// # Errors
/// A table with no rows, rows of the wrong length, a figure too small for
/// its labels, or an I/O error; each names the target.
pub fn confusion_heatmap(
    table: &ConfusionTable,
    opts: &PlotOptions,
    target: &Target,
) -> Result<(), PlotError> {
    check(opts, target)?;
    let path = target.path();
    if table.rows.is_empty() || table.columns.is_empty() {
        return Err(PlotError::empty(path, "no classes in the confusion matrix"));
    }
    if table.cells.len() != table.rows.len()
        || table.cells.iter().any(|r| r.len() != table.columns.len())
    {
        return Err(PlotError::invalid(
            path,
            "the matrix does not have one cell per row and column",
        ));
    }
    let bar = ValueAxis::new(
        YRange::Fixed { min: 0.0, max: 1.0 },
        Fit::Bars,
        (0.0, 1.0),
        5,
    )
    .map_err(|m| PlotError::invalid(path, m))?;
    let row_sums = table
        .cells
        .iter()
        .map(|r| r.iter().flatten().sum::<f64>())
        .collect();
    let title = opts.title.clone();
    render(
        &Heatmap {
            table,
            row_sums,
            bar,
            title,
        },
        opts,
        target,
    )
}

pub(super) struct Heatmap<'a> {
    pub(super) table: &'a ConfusionTable,
    /// Per row, the sum of its cells.
    row_sums: Vec<f64>,
    /// Ticks of the colour bar.
    bar: ValueAxis,
    title: Option<String>,
}

/// Where everything goes.
pub(super) struct Layout {
    left: i32,
    top: i32,
    cell: f64,
    rows: CategoryLabels,
    cols: CategoryLabels,
    bar_left: i32,
    bar_width: i32,
    width: i32,
    height: i32,
}

impl Layout {
    /// The left edge of grid column `j` (`j` = the number of columns: the
    /// grid's right edge).
    fn x(&self, j: usize) -> i32 {
        self.left + (j as f64 * self.cell).round() as i32
    }

    /// The top edge of grid row `i` (`i` = the number of rows: the grid's
    /// bottom edge).
    fn y(&self, i: usize) -> i32 {
        self.top + (i as f64 * self.cell).round() as i32
    }
}

/// The colour of fraction `t` (0 white, 1 the palette's blue).
pub(super) fn shade(t: f64) -> RGBColor {
    let t = t.clamp(0.0, 1.0);
    let [r, g, b] = PALETTE[0];
    let mix = |c: u8| (255.0 + t * (f64::from(c) - 255.0)).round() as u8;
    RGBColor(mix(r), mix(g), mix(b))
}

/// A cell's text: counts in full below 10 000, then with k/M/G and three
/// significant digits; fractions with two decimals.
pub(super) fn cell_text(v: f64, normalization: Normalization) -> String {
    if normalization != Normalization::None {
        return format!("{v:.2}");
    }
    if v < 10_000.0 {
        return format!("{v:.0}");
    }
    let (d, s) = [(1e9, "G"), (1e6, "M"), (1e3, "k")]
        .into_iter()
        .find(|(d, _)| v >= *d)
        .unwrap_or((1.0, ""));
    let x = v / d;
    let decimals = if x >= 100.0 {
        0
    } else if x >= 10.0 {
        1
    } else {
        2
    };
    format!("{x:.decimals$}{s}")
}

impl Heatmap<'_> {
    fn bar_label(&self, v: f64) -> String {
        self.bar.label(v)
    }

    /// Width of the widest colour-bar tick label.
    fn bar_labels_width(&self, theme: &Theme) -> i32 {
        self.bar
            .ticks
            .iter()
            .map(|t| theme.text_size(&self.bar_label(*t), theme.tick_font).0)
            .max()
            .unwrap_or(0)
    }

    /// What the colour bar measures.
    pub(super) fn bar_title(&self) -> &'static str {
        match self.table.normalization {
            Normalization::Pred => "Share of the column",
            _ => "Share of the row",
        }
    }

    /// The share that shades cell `(i, j)` of value `v`.
    pub(super) fn share(&self, i: usize, v: f64) -> f64 {
        match self.table.normalization {
            Normalization::None if self.row_sums[i] > 0.0 => v / self.row_sums[i],
            Normalization::None => 0.0,
            _ => v,
        }
    }

    pub(super) fn labelled(&self) -> bool {
        self.table.rows.len() <= MAX_LABELLED
    }
}

impl Picture for Heatmap<'_> {
    type Layout = Layout;

    fn layout(&self, theme: &Theme, width: u32, height: u32) -> Result<Layout, String> {
        let (w, h) = (width as i32, height as i32);
        let (m, pad, tl) = (theme.margin, theme.pad, theme.tick_len);
        let (nr, nc) = (self.table.rows.len(), self.table.columns.len());
        let label_h = theme.text_size("Ag", theme.label_font).1 + pad;
        let title_h = match &self.title() {
            Some(t) => theme.text_size(t, theme.title_font).1 + pad,
            None => 0,
        };
        let rows = fit_beside(&self.table.rows, theme, f64::from(w) * 0.25);
        let bar_width = theme.px(16.0).max(4);
        let bar_labels = self.bar_labels_width(theme);
        let bar_title = theme.text_size("Ag", theme.tick_font).1 + pad;
        let right_band = 2 * pad + bar_width + tl + pad / 2 + bar_labels + pad + bar_title;
        let left = m + label_h + rows.extent + pad / 2 + tl;
        let avail_w = f64::from(w - m - right_band - left);
        let top = m + title_h + theme.text_size("0", theme.tick_font).1 / 2;
        // The column labels take what they need of the height; cells stay
        // square.
        let mut cell = avail_w / nc as f64;
        let mut cols = fit_below(
            &self.table.columns,
            theme,
            cell,
            (cell, cell),
            f64::from(h) * 0.3,
        );
        for _ in 0..2 {
            let avail_h = f64::from(h - m - label_h - cols.extent - pad / 2 - tl - top);
            cell = (avail_w / nc as f64).min(avail_h / nr as f64);
            cols = fit_below(
                &self.table.columns,
                theme,
                cell,
                (cell, cell),
                f64::from(h) * 0.3,
            );
        }
        if cell < f64::from(theme.px(4.0)) {
            return Err(format!(
                "a {}×{} figure leaves no room for {nr}×{nc} cells beside their labels; make it larger",
                f64::from(width) / theme.factor,
                f64::from(height) / theme.factor
            ));
        }
        // Centre the block of labels, cells and colour bar.
        let grid_w = (cell * nc as f64).round() as i32;
        let left = left + ((avail_w - f64::from(grid_w)) / 2.0).max(0.0) as i32;
        let bar_left = left + grid_w + 2 * pad;
        Ok(Layout {
            left,
            top,
            cell,
            rows,
            cols,
            bar_left,
            bar_width,
            width: w,
            height: h,
        })
    }

    fn paint<DB: DrawingBackend>(
        &self,
        l: &Layout,
        root: &DrawingArea<DB, Shift>,
        theme: &Theme,
    ) -> DrawResult<DB> {
        root.fill(&WHITE)?;
        self.paint_cells(l, root, theme)?;
        let t = self.table;
        let (right, bottom) = (l.x(t.columns.len()), l.y(t.rows.len()));
        let frame = AXIS.stroke_width(theme.frame_width);
        root.draw(&Rectangle::new([(l.left, l.top), (right, bottom)], frame))?;
        self.paint_labels(l, root, theme, bottom)?;
        self.paint_axis_names(l, root, theme, (right, bottom))?;
        self.paint_bar(l, root, theme, (l.top, bottom))
    }

    fn tex(&self, opts: &PlotOptions, target: &Target) -> String {
        self.tex_document(opts, target)
    }
}

impl Heatmap<'_> {
    fn title(&self) -> Option<String> {
        self.title.clone().filter(|t| !t.is_empty())
    }

    /// The cells: shaded by their share, hatched grey where undefined,
    /// with their values when they fit.
    fn paint_cells<DB: DrawingBackend>(
        &self,
        l: &Layout,
        root: &DrawingArea<DB, Shift>,
        theme: &Theme,
    ) -> DrawResult<DB> {
        let t = self.table;
        let (x, y) = (|j| l.x(j), |i| l.y(i));
        let value_font = {
            let widest = t
                .cells
                .iter()
                .flatten()
                .map(|v| v.map_or("n/a".to_string(), |v| cell_text(v, t.normalization)))
                .map(|s| theme.text_size(&s, theme.tick_font).0)
                .max()
                .unwrap_or(1)
                .max(1);
            let fit = l.cell * 0.85 / f64::from(widest);
            (theme.tick_font * fit.min(1.0)).min(l.cell * 0.5 * 1.24)
        };
        let show_values = self.labelled() && value_font >= theme.tick_font * 0.45;
        let hatch_line = RGBColor(150, 150, 150).stroke_width(theme.px(1.0).max(1) as u32);
        for (i, row) in t.cells.iter().enumerate() {
            for (j, v) in row.iter().enumerate() {
                let rect = [(x(j), y(i)), (x(j + 1), y(i + 1))];
                let centre = ((x(j) + x(j + 1)) / 2, (y(i) + y(i + 1)) / 2);
                let Some(v) = v else {
                    root.draw(&Rectangle::new(rect, RGBColor(240, 240, 240).filled()))?;
                    hatch(root, rect, (l.cell / 4.0).max(3.0), hatch_line)?;
                    if show_values {
                        let place = Place::new(centre, HPos::Center, VPos::Center);
                        theme.text(root, "n/a", value_font, place)?;
                    }
                    continue;
                };
                let f = self.share(i, *v);
                root.draw(&Rectangle::new(rect, shade(f).filled()))?;
                if show_values {
                    let place = Place::new(centre, HPos::Center, VPos::Center);
                    let text = cell_text(*v, t.normalization);
                    if f > 0.55 {
                        theme.text_in(root, &text, value_font, place, &WHITE)?;
                    } else {
                        theme.text(root, &text, value_font, place)?;
                    }
                }
            }
        }
        Ok(())
    }

    /// The row labels, right-aligned before their ticks, and the column
    /// labels below theirs (the grid ends at `bottom`).
    fn paint_labels<DB: DrawingBackend>(
        &self,
        l: &Layout,
        root: &DrawingArea<DB, Shift>,
        theme: &Theme,
        bottom: i32,
    ) -> DrawResult<DB> {
        let (x, y) = (|j| l.x(j), |i| l.y(i));
        let tick = AXIS.stroke_width(theme.frame_width);
        let (tl, gap) = (theme.tick_len, theme.pad / 2);
        for (i, lines) in l.rows.lines.iter().enumerate() {
            let cy = (y(i) + y(i + 1)) / 2;
            root.draw(&PathElement::new(
                vec![(l.left - tl, cy), (l.left, cy)],
                tick,
            ))?;
            let place = Place::new((l.left - tl - gap, cy), HPos::Right, VPos::Center);
            theme.text(root, &lines[0], l.rows.font, place)?;
        }
        for (j, lines) in l.cols.lines.iter().enumerate() {
            let cx = (x(j) + x(j + 1)) / 2;
            root.draw(&PathElement::new(
                vec![(cx, bottom), (cx, bottom + tl)],
                tick,
            ))?;
            let at = (cx, bottom + tl + gap);
            if l.cols.vertical {
                let turned = Place::new(at, HPos::Right, VPos::Center).turned();
                theme.text(root, &lines[0], l.cols.font, turned)?;
                continue;
            }
            for (k, line) in lines.iter().enumerate() {
                let at = (at.0, at.1 + k as i32 * l.cols.line_height);
                theme.text(
                    root,
                    line,
                    l.cols.font,
                    Place::new(at, HPos::Center, VPos::Top),
                )?;
            }
        }
        Ok(())
    }

    /// The axis names (Annotation, Prediction) and the title, around the
    /// grid that ends at `(right, bottom)`.
    fn paint_axis_names<DB: DrawingBackend>(
        &self,
        l: &Layout,
        root: &DrawingArea<DB, Shift>,
        theme: &Theme,
        (right, bottom): (i32, i32),
    ) -> DrawResult<DB> {
        let font = theme.label_font;
        let mid_y = (l.top + bottom) / 2;
        let x_label = (l.left - l.rows.extent - theme.tick_len - theme.pad / 2 - theme.pad)
            .min(l.left)
            - theme.text_size("Ag", font).1;
        let place =
            Place::new((x_label.max(theme.margin), mid_y), HPos::Center, VPos::Top).turned();
        theme.text(root, "Annotation", font, place)?;
        let place = Place::new(
            ((l.left + right) / 2, l.height - theme.margin),
            HPos::Center,
            VPos::Bottom,
        );
        theme.text(root, "Prediction", font, place)?;
        if let Some(title) = self.title() {
            let place = Place::new((l.width / 2, theme.margin), HPos::Center, VPos::Top);
            theme.text(root, &title, theme.title_font, place)?;
        }
        Ok(())
    }

    fn paint_bar<DB: DrawingBackend>(
        &self,
        l: &Layout,
        root: &DrawingArea<DB, Shift>,
        theme: &Theme,
        (top, bottom): (i32, i32),
    ) -> DrawResult<DB> {
        let (x0, x1) = (l.bar_left, l.bar_left + l.bar_width);
        let steps = (bottom - top).max(1);
        for k in 0..steps {
            let f = 1.0 - (f64::from(k) + 0.5) / f64::from(steps);
            let v = self.bar.lo + f * (self.bar.hi - self.bar.lo);
            root.draw(&Rectangle::new(
                [(x0, top + k), (x1, top + k + 1)],
                shade(v).filled(),
            ))?;
        }
        let frame = AXIS.stroke_width(theme.frame_width);
        root.draw(&Rectangle::new([(x0, top), (x1, bottom)], frame))?;
        for t in &self.bar.ticks {
            let f = self.bar.fraction(*t);
            let py = (f64::from(bottom) - f * f64::from(bottom - top)).round() as i32;
            root.draw(&PathElement::new(
                vec![(x1, py), (x1 + theme.tick_len, py)],
                frame,
            ))?;
            let at = (x1 + theme.tick_len + theme.pad / 2, py);
            theme.text(
                root,
                &self.bar_label(*t),
                theme.tick_font,
                Place::new(at, HPos::Left, VPos::Center),
            )?;
        }
        let widest = self.bar_labels_width(theme);
        let x = x1 + theme.tick_len + theme.pad / 2 + widest + theme.pad;
        let place = Place::new((x, (top + bottom) / 2), HPos::Center, VPos::Top).turned();
        theme.text(root, self.bar_title(), theme.tick_font, place)?;
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn cell_texts_stay_short() {
        assert_eq!(cell_text(9_999.0, Normalization::None), "9999");
        assert_eq!(cell_text(12_345.0, Normalization::None), "12.3k");
        assert_eq!(cell_text(123_456_789.0, Normalization::None), "123M");
        assert_eq!(cell_text(0.126, Normalization::Gt), "0.13");
    }

    #[test]
    fn shades_run_from_white_to_blue() {
        assert_eq!(shade(0.0), RGBColor(255, 255, 255));
        let [r, g, b] = PALETTE[0];
        assert_eq!(shade(1.0), RGBColor(r, g, b));
    }
}
