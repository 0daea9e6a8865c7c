//! Layout and decoration shared by the figures: the plot rectangle, sized
//! from the measured text around it; grid, frame, ticks, tick labels, axis
//! labels, the legend (in a band above the plot) and the title.

use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, VPos};

use super::axis::{Fit, ValueAxis};
use super::labels::{CategoryLabels, centre_within, ellipsize, fit_below, fit_beside};
use super::legend::{Legend, LegendEntry};
use super::options::{PlotOptions, YRange};
use super::theme::{AXIS, GRID, Place, Theme};

type DrawResult<DB> = Result<(), DrawingAreaErrorKind<<DB as DrawingBackend>::ErrorType>>;

/// Which way the categories run.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Orientation {
    /// Categories along x (left to right), values on y.
    Vertical,
    /// Categories along y (first on top), values on x.
    Horizontal,
}

/// What a figure asks of its axes.
pub(crate) struct AxesSpec<'a> {
    pub orientation: Orientation,
    pub categories: &'a [String],
    pub category_label: Option<&'a str>,
    pub value_label: &'a str,
    pub range: YRange,
    pub fit: Fit,
    /// Smallest and largest finite data value.
    pub data: (f64, f64),
    /// Grid lines at the categories too (curves).
    pub category_grid: bool,
    /// Space before the first and after the last category, in steps between
    /// categories: 0.5 gives each category a full slot (bars, boxes), less
    /// brings the end points of curves closer to the frame.
    pub category_inset: f64,
    pub legend: Vec<LegendEntry>,
    pub title: Option<&'a str>,
}

impl<'a> AxesSpec<'a> {
    /// Vertical value axis over `categories`, labels, range and title from
    /// `opts`; each category a full slot, no category grid (bars). Curves
    /// override `fit`, `category_inset` and `category_grid`.
    pub fn vertical(
        categories: &'a [String],
        value_label: &'a str,
        opts: &'a PlotOptions,
        data: (f64, f64),
        legend: Vec<LegendEntry>,
    ) -> Self {
        Self {
            orientation: Orientation::Vertical,
            categories,
            category_label: opts.category_label.as_deref(),
            value_label,
            range: opts.y_range,
            fit: Fit::Bars,
            data,
            category_grid: false,
            category_inset: 0.5,
            legend,
            title: opts.title.as_deref(),
        }
    }
}

/// The value axis of a `width`×`height` figure: about one tick per 52
/// (vertical) or 95 (horizontal) pixels of the default figure.
pub(crate) fn value_axis(
    spec: &AxesSpec<'_>,
    theme: &Theme,
    width: u32,
    height: u32,
) -> Result<ValueAxis, String> {
    let target = match spec.orientation {
        Orientation::Vertical => f64::from(height) * 0.62 / (52.0 * theme.scale),
        Orientation::Horizontal => f64::from(width) * 0.70 / (95.0 * theme.scale),
    };
    ValueAxis::new(
        spec.range,
        spec.fit,
        spec.data,
        target.round().clamp(3.0, 10.0) as usize,
    )
}

/// The laid-out axes: the plot rectangle in pixels and where everything
/// around it goes.
#[derive(Debug, Clone)]
pub(crate) struct Frame {
    pub left: i32,
    pub top: i32,
    pub right: i32,
    pub bottom: i32,
    pub axis: ValueAxis,
    orientation: Orientation,
    width: i32,
    height: i32,
    n: usize,
    inset: f64,
    cats: CategoryLabels,
    legend: Option<Legend>,
}

impl Frame {
    /// Lays out a `width`×`height` figure. Errors say why it cannot be drawn.
    pub(crate) fn layout(
        spec: &AxesSpec<'_>,
        theme: &Theme,
        width: u32,
        height: u32,
    ) -> Result<Self, String> {
        let (w, h) = (width as i32, height as i32);
        let (m, pad, tl) = (theme.margin, theme.pad, theme.tick_len);
        let tick_h = theme.text_size("0", theme.tick_font).1;
        let label_band = |l: Option<&str>| match l {
            Some(l) if !l.is_empty() => theme.text_size(l, theme.label_font).1 + pad,
            _ => 0,
        };
        let axis = value_axis(spec, theme, width, height)?;
        let tick_widths: Vec<i32> = axis
            .ticks
            .iter()
            .map(|t| theme.text_size(&axis.label(*t), theme.tick_font).0)
            .collect();
        let title_band = match spec.title {
            Some(t) if !t.is_empty() => theme.text_size(t, theme.title_font).1 + pad,
            _ => 0,
        };
        let top0 = m + title_band;
        let n = spec.categories.len();
        let legend_at = |left, right| Legend::layout(&spec.legend, theme, (left, right), w, top0);
        let band = |l: &Option<Legend>| l.as_ref().map_or(0, |l| l.height() + pad);

        let (left, right, top, bottom, cats, legend);
        match spec.orientation {
            Orientation::Vertical => {
                let widest_tick = tick_widths.iter().copied().max().unwrap_or(0);
                left = m + label_band(Some(spec.value_label)) + widest_tick + pad / 2 + tl;
                right = w - m;
                legend = legend_at(left, right);
                // The top tick label reaches half its height above the frame.
                top = top0 + band(&legend) + tick_h / 2 + 1;
                let slot = f64::from(right - left) / (n as f64 - 1.0 + 2.0 * spec.category_inset);
                let inset = spec.category_inset * slot;
                let room = (
                    inset + f64::from(left - m),
                    inset + f64::from(w - right - m),
                );
                cats = fit_below(spec.categories, theme, slot, room, f64::from(h) * 0.3);
                bottom = h - m - label_band(spec.category_label) - cats.extent - pad / 2 - tl;
            }
            Orientation::Horizontal => {
                cats = fit_beside(spec.categories, theme, f64::from(w) * 0.3);
                left = m + label_band(spec.category_label) + cats.extent + pad / 2 + tl;
                // The last tick label reaches half its width past the frame.
                right = w - m - tick_widths.last().copied().unwrap_or(0) / 2;
                legend = legend_at(left, right);
                top = top0 + band(&legend) + pad / 2;
                bottom = h - m - label_band(Some(spec.value_label)) - tick_h - pad / 2 - tl;
            }
        }
        if right - left < theme.px(80.0) || bottom - top < theme.px(60.0) {
            let (w0, h0) = (
                f64::from(width) / theme.factor,
                f64::from(height) / theme.factor,
            );
            return Err(format!(
                "a {w0}×{h0} figure leaves no room to plot beside its labels; make it larger"
            ));
        }
        Ok(Self {
            left,
            top,
            right,
            bottom,
            axis,
            orientation: spec.orientation,
            width: w,
            height: h,
            n,
            inset: spec.category_inset,
            cats,
            legend,
        })
    }

    /// Pixel position of value `v` along the value axis (not clamped).
    pub(crate) fn value_px(&self, v: f64) -> f64 {
        let f = self.axis.fraction(v);
        match self.orientation {
            Orientation::Vertical => f64::from(self.bottom) - f * f64::from(self.bottom - self.top),
            Orientation::Horizontal => f64::from(self.left) + f * f64::from(self.right - self.left),
        }
    }

    /// `v` clamped to the drawn range.
    pub(crate) fn clamp(&self, v: f64) -> f64 {
        v.clamp(self.axis.lo, self.axis.hi)
    }

    pub(crate) fn in_range(&self, v: f64) -> bool {
        v >= self.axis.lo && v <= self.axis.hi
    }

    /// Distance between neighbouring categories in pixels (the slot of a
    /// bar group or a box).
    pub(crate) fn slot(&self) -> f64 {
        let len = match self.orientation {
            Orientation::Vertical => self.right - self.left,
            Orientation::Horizontal => self.bottom - self.top,
        };
        f64::from(len) / (self.n as f64 - 1.0 + 2.0 * self.inset)
    }

    /// Pixel position of the centre of category `i`.
    pub(crate) fn category_px(&self, i: usize) -> f64 {
        let start = match self.orientation {
            Orientation::Vertical => self.left,
            Orientation::Horizontal => self.top,
        };
        f64::from(start) + (i as f64 + self.inset) * self.slot()
    }

    /// Draws the background and grid lines; call before the data.
    pub(crate) fn draw_grid<DB: DrawingBackend>(
        &self,
        area: &DrawingArea<DB, Shift>,
        spec: &AxesSpec<'_>,
        theme: &Theme,
    ) -> DrawResult<DB> {
        area.fill(&WHITE)?;
        let grid = GRID.stroke_width(theme.px(1.0).max(1) as u32);
        for t in &self.axis.ticks {
            let p = self.value_px(*t).round() as i32;
            area.draw(&PathElement::new(self.across_value(p), grid))?;
        }
        if spec.category_grid {
            for i in 0..self.n {
                let p = self.category_px(i).round() as i32;
                area.draw(&PathElement::new(self.across_category(p), grid))?;
            }
        }
        Ok(())
    }

    /// Draws frame, ticks, labels, legend and title; call after the data.
    pub(crate) fn draw_decorations<DB: DrawingBackend>(
        &self,
        area: &DrawingArea<DB, Shift>,
        spec: &AxesSpec<'_>,
        theme: &Theme,
    ) -> DrawResult<DB> {
        let frame = AXIS.stroke_width(theme.frame_width);
        let corners = [(self.left, self.top), (self.right, self.bottom)];
        area.draw(&Rectangle::new(corners, frame))?;
        self.draw_value_ticks(area, theme)?;
        self.draw_category_ticks(area, theme)?;
        self.draw_axis_labels(area, spec, theme)?;
        if let Some(legend) = &self.legend {
            legend.draw(area, theme)?;
        }
        if let Some(t) = spec.title.filter(|t| !t.is_empty()) {
            let place = |x| Place::new((x, theme.margin), HPos::Center, VPos::Top);
            self.centred_text(area, theme, t, theme.title_font, place)?;
        }
        Ok(())
    }

    /// A tick mark outside the frame at pixel `p` of the x axis (bottom) or
    /// the y axis (left), and the anchor for its label.
    fn tick<DB: DrawingBackend>(
        &self,
        area: &DrawingArea<DB, Shift>,
        theme: &Theme,
        on_x: bool,
        p: i32,
    ) -> Result<Place, DrawingAreaErrorKind<DB::ErrorType>> {
        let style = AXIS.stroke_width(theme.frame_width);
        let (tl, gap) = (theme.tick_len, theme.pad / 2);
        if on_x {
            area.draw(&PathElement::new(
                vec![(p, self.bottom), (p, self.bottom + tl)],
                style,
            ))?;
            Ok(Place::new(
                (p, self.bottom + tl + gap),
                HPos::Center,
                VPos::Top,
            ))
        } else {
            area.draw(&PathElement::new(
                vec![(self.left - tl, p), (self.left, p)],
                style,
            ))?;
            Ok(Place::new(
                (self.left - tl - gap, p),
                HPos::Right,
                VPos::Center,
            ))
        }
    }

    fn draw_value_ticks<DB: DrawingBackend>(
        &self,
        area: &DrawingArea<DB, Shift>,
        theme: &Theme,
    ) -> DrawResult<DB> {
        let on_x = self.orientation == Orientation::Horizontal;
        for t in &self.axis.ticks {
            let place = self.tick(area, theme, on_x, self.value_px(*t).round() as i32)?;
            theme.text(area, &self.axis.label(*t), theme.tick_font, place)?;
        }
        Ok(())
    }

    fn draw_category_ticks<DB: DrawingBackend>(
        &self,
        area: &DrawingArea<DB, Shift>,
        theme: &Theme,
    ) -> DrawResult<DB> {
        let on_x = self.orientation == Orientation::Vertical;
        let font = self.cats.font;
        for (i, lines) in self.cats.lines.iter().enumerate() {
            let place = self.tick(area, theme, on_x, self.category_px(i).round() as i32)?;
            if self.cats.vertical {
                // Reads bottom to top, its end just below the tick.
                let turned = Place::new(place.at, HPos::Right, VPos::Center).turned();
                theme.text(area, &lines[0], font, turned)?;
                continue;
            }
            for (k, line) in lines.iter().enumerate() {
                let (x, y) = place.at;
                let at = (x, y + k as i32 * self.cats.line_height);
                theme.text(area, line, font, Place { at, ..place })?;
            }
        }
        Ok(())
    }

    /// The y label reads bottom to top at the left edge; the x label is
    /// centred under the plot at the bottom edge.
    fn draw_axis_labels<DB: DrawingBackend>(
        &self,
        area: &DrawingArea<DB, Shift>,
        spec: &AxesSpec<'_>,
        theme: &Theme,
    ) -> DrawResult<DB> {
        let (y_label, x_label) = match self.orientation {
            Orientation::Vertical => (Some(spec.value_label), spec.category_label),
            Orientation::Horizontal => (spec.category_label, Some(spec.value_label)),
        };
        let font = theme.label_font;
        if let Some(l) = y_label.filter(|l| !l.is_empty()) {
            let l = ellipsize(theme, l, font, f64::from(self.height - 2 * theme.margin));
            let at = (theme.margin, (self.top + self.bottom) / 2);
            theme.text(
                area,
                &l,
                font,
                Place::new(at, HPos::Center, VPos::Top).turned(),
            )?;
        }
        if let Some(l) = x_label.filter(|l| !l.is_empty()) {
            let bottom = self.height - theme.margin;
            let place = |x| Place::new((x, bottom), HPos::Center, VPos::Bottom);
            self.centred_text(area, theme, l, font, place)?;
        }
        Ok(())
    }

    /// Draws `text` centred over the plot but inside the figure's margins,
    /// shortened with an ellipsis when wider than the figure.
    fn centred_text<DB: DrawingBackend>(
        &self,
        area: &DrawingArea<DB, Shift>,
        theme: &Theme,
        text: &str,
        font: f64,
        place: impl Fn(i32) -> Place,
    ) -> DrawResult<DB> {
        let text = ellipsize(theme, text, font, f64::from(self.width - 2 * theme.margin));
        let tw = theme.text_size(&text, font).0;
        let x = centre_within((self.left + self.right) / 2, tw, self.width, theme.margin);
        theme.text(area, &text, font, place(x))
    }

    /// A line across the plot at value pixel `p`.
    fn across_value(&self, p: i32) -> Vec<(i32, i32)> {
        match self.orientation {
            Orientation::Vertical => vec![(self.left, p), (self.right, p)],
            Orientation::Horizontal => vec![(p, self.top), (p, self.bottom)],
        }
    }

    /// A line across the plot at category pixel `p`.
    fn across_category(&self, p: i32) -> Vec<(i32, i32)> {
        match self.orientation {
            Orientation::Vertical => vec![(p, self.top), (p, self.bottom)],
            Orientation::Horizontal => vec![(self.left, p), (self.right, p)],
        }
    }
}
