//! The legend: entries flowed into centred rows in a band above the plot,
//! so it never covers the data.

use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, VPos};

use super::labels::centre_within;
use super::theme::{Marker, Place, Theme};

/// What a legend entry shows next to its label.
#[derive(Debug, Clone, Copy)]
pub(crate) enum Swatch {
    /// A line with the model's marker (curves).
    Line(RGBColor, Marker),
    /// A filled square (bars).
    Bar(RGBColor),
}

#[derive(Debug, Clone)]
pub(crate) struct LegendEntry {
    pub label: String,
    pub swatch: Swatch,
}

#[derive(Debug, Clone)]
pub(crate) struct Legend {
    entries: Vec<LegendEntry>,
    /// Per row: (entry index, x of the swatch's left edge).
    rows: Vec<Vec<(usize, i32)>>,
    top: i32,
    row_height: i32,
    swatch_width: i32,
    gap: i32,
}

impl Legend {
    /// Flows `entries` into rows starting at `top`, each centred over the
    /// plot (`left..right`) or, when wider, within the figure's margins.
    /// `None` when there is nothing to show.
    pub(crate) fn layout(
        entries: &[LegendEntry],
        theme: &Theme,
        (left, right): (i32, i32),
        width: i32,
        top: i32,
    ) -> Option<Self> {
        if entries.is_empty() {
            return None;
        }
        let em = theme.legend_font / 1.24;
        let lines = entries.iter().any(|e| matches!(e.swatch, Swatch::Line(..)));
        let swatch_width = (em * if lines { 2.2 } else { 0.9 }).round() as i32;
        let gap = (em * 0.4).round() as i32;
        let spacing = (em * 1.3).round() as i32;
        let max_row = (width - 2 * theme.margin).max(1);
        let widths: Vec<i32> = entries
            .iter()
            .map(|e| swatch_width + gap + theme.text_size(&e.label, theme.legend_font).0)
            .collect();
        // Greedy rows: (entry indices, total width).
        let mut rows: Vec<(Vec<usize>, i32)> = Vec::new();
        for (i, &w) in widths.iter().enumerate() {
            match rows.last_mut() {
                Some((row, used)) if *used + spacing + w <= max_row => {
                    row.push(i);
                    *used += spacing + w;
                }
                _ => rows.push((vec![i], w)),
            }
        }
        let rows = rows
            .into_iter()
            .map(|(row, total)| {
                let mut x =
                    centre_within((left + right) / 2, total, width, theme.margin) - total / 2;
                row.into_iter()
                    .map(|i| {
                        let at = (i, x);
                        x += widths[i] + spacing;
                        at
                    })
                    .collect()
            })
            .collect();
        let row_height = (f64::from(theme.text_size("Ag", theme.legend_font).1) * 1.45).round();
        Some(Self {
            entries: entries.to_vec(),
            rows,
            top,
            row_height: row_height as i32,
            swatch_width,
            gap,
        })
    }

    /// Height of the band the legend takes.
    pub(crate) fn height(&self) -> i32 {
        self.rows.len() as i32 * self.row_height
    }

    pub(crate) fn draw<DB: DrawingBackend>(
        &self,
        area: &DrawingArea<DB, Shift>,
        theme: &Theme,
    ) -> Result<(), DrawingAreaErrorKind<DB::ErrorType>> {
        let sw = self.swatch_width;
        for (r, row) in self.rows.iter().enumerate() {
            let cy = self.top + r as i32 * self.row_height + self.row_height / 2;
            for &(i, x) in row {
                let entry = &self.entries[i];
                match entry.swatch {
                    Swatch::Line(colour, marker) => {
                        let style = colour.stroke_width(theme.line_width);
                        area.draw(&PathElement::new(vec![(x, cy), (x + sw, cy)], style))?;
                        theme.marker(area, marker, (x + sw / 2, cy), &colour)?;
                    }
                    Swatch::Bar(colour) => {
                        let rect = [(x, cy - sw / 2), (x + sw, cy + sw / 2)];
                        area.draw(&Rectangle::new(rect, colour.filled()))?;
                        area.draw(&Rectangle::new(rect, theme.bar_outline()))?;
                    }
                }
                let place = Place::new((x + sw + self.gap, cy), HPos::Left, VPos::Center);
                theme.text(area, &entry.label, theme.legend_font, place)?;
            }
        }
        Ok(())
    }
}
