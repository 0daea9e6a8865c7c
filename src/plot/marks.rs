//! Marks shared by the figures: hatching (undefined cells and bars), the
//! "n/a" stub of an undefined bar, and error bars for intervals.

use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, VPos};

use super::render::DrawResult;
use super::theme::{Place, TEXT, Theme};

/// The label of an undefined value.
pub(crate) const NA: &str = "n/a";

/// Diagonal lines across `rect`, `step` pixels apart.
pub(crate) fn hatch<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    [(x0, y0), (x1, y1)]: [(i32, i32); 2],
    step: f64,
    style: ShapeStyle,
) -> DrawResult<DB> {
    let (w, h) = (f64::from(x1 - x0), f64::from(y1 - y0));
    let mut d = step;
    while d < w + h {
        // The line x + y = d (from the bottom-left towards the top-right),
        // clipped to the cell.
        let a = (d.min(w), d - d.min(w));
        let b = ((d - h).max(0.0), d.min(h));
        let p = |(x, y): (f64, f64)| (x0 + x.round() as i32, y1 - y.round() as i32);
        root.draw(&PathElement::new(vec![p(a), p(b)], style))?;
        d += step;
    }
    Ok(())
}

/// An undefined bar: a short hatched stub standing on `base` between `x0`
/// and `x1`, outlined in `colour`, with "n/a" above it (turned to read
/// bottom to top when the bar is narrower than the text).
pub(crate) fn undefined_bar<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    theme: &Theme,
    (x0, x1): (i32, i32),
    base: i32,
    colour: &RGBColor,
) -> DrawResult<DB> {
    let stub = theme.px(12.0).max(4);
    let rect = [(x0, base - stub), (x1, base)];
    root.draw(&Rectangle::new(rect, WHITE.filled()))?;
    let line = colour.stroke_width(theme.px(1.0).max(1) as u32);
    hatch(root, rect, f64::from(theme.px(4.0).max(2)), line)?;
    root.draw(&Rectangle::new(
        rect,
        colour.stroke_width(theme.px(1.5).max(1) as u32),
    ))?;
    let font = theme.tick_font * 0.8;
    let (tw, _) = theme.text_size(NA, font);
    let cx = (x0 + x1) / 2;
    let above = base - stub - theme.pad / 2;
    let place = if tw <= x1 - x0 {
        Place::new((cx, above), HPos::Center, VPos::Bottom)
    } else {
        Place::new((cx, above), HPos::Left, VPos::Center).turned()
    };
    theme.text_in(root, NA, font, place, &TEXT)
}

/// A vertical error bar from pixel `y0` to `y1` at `x`, with caps
/// `half` pixels to each side.
pub(crate) fn error_bar<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    x: i32,
    (y0, y1): (i32, i32),
    half: i32,
    style: ShapeStyle,
) -> DrawResult<DB> {
    root.draw(&PathElement::new(vec![(x, y0), (x, y1)], style))?;
    for y in [y0, y1] {
        root.draw(&PathElement::new(vec![(x - half, y), (x + half, y)], style))?;
    }
    Ok(())
}
