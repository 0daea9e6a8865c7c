//! Text measured and rasterised with the bundled font.
//!
//! plotters' own ab_glyph text drops each glyph's left side bearing (letters
//! drift: "con tain") and sets the baseline higher than SVG viewers do, so
//! PNG text is drawn here instead: glyphs at their exact (sub-pixel) pen
//! positions with kerning, and the baseline where an SVG viewer puts it for
//! the same anchor, so a figure looks the same in both formats. Sizes follow
//! plotters' convention: a font "size" `s` means an em of `s / 1.24` pixels.

use std::sync::OnceLock;

use ab_glyph::{Font, FontRef, PxScale, ScaleFont, point};
use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, VPos};

/// The bundled face and its x-height (for centred text), parsed once.
struct Face {
    font: FontRef<'static>,
    /// x-height over units per em.
    x_height: f32,
}

fn face(bytes: &'static [u8]) -> Option<&'static Face> {
    static FACE: OnceLock<Option<Face>> = OnceLock::new();
    FACE.get_or_init(|| {
        let font = FontRef::try_from_slice(bytes).ok()?;
        let upem = font.units_per_em()?;
        // ab_glyph keeps the top of an unscaled outline in `bounds.min.y`.
        let x_height = font
            .outline(font.glyph_id('x'))
            .map_or(0.55, |o| o.bounds.min.y.max(o.bounds.max.y) / upem);
        Some(Face { font, x_height })
    })
    .as_ref()
}

/// Text in the bundled font at one size.
pub(crate) struct Typeset {
    face: &'static Face,
    scale: PxScale,
    em: f32,
}

impl Typeset {
    pub(crate) fn new(bytes: &'static [u8], size: f64) -> Option<Self> {
        let face = face(bytes)?;
        let em = (size / 1.24) as f32;
        let upem = face.font.units_per_em()?;
        let scale = PxScale::from(em * face.font.height_unscaled() / upem);
        Some(Self { face, scale, em })
    }

    /// Pen positions of each glyph and the total advance width.
    fn layout(&self, text: &str) -> (Vec<(ab_glyph::GlyphId, f32)>, f32) {
        let font = self.face.font.as_scaled(self.scale);
        let mut x = 0.0;
        let mut prev = None;
        let mut out = Vec::with_capacity(text.len());
        for c in text.chars() {
            let id = font.glyph_id(c);
            if let Some(p) = prev {
                x += font.kern(p, id);
            }
            out.push((id, x));
            x += font.h_advance(id);
            prev = Some(id);
        }
        (out, x)
    }

    /// Width (advance) and height (the em box plotters reserves) in pixels.
    pub(crate) fn size(&self, text: &str) -> (i32, i32) {
        let (_, w) = self.layout(text);
        (w.ceil() as i32, self.em.round() as i32)
    }

    /// The pen offset for horizontal anchor `h` and the baseline for
    /// vertical anchor `v`, relative to the anchor point, in pixels.
    fn origin(&self, width: f32, (h, v): (HPos, VPos)) -> (f32, f32) {
        let dx = match h {
            HPos::Left => 0.0,
            HPos::Center => -width / 2.0,
            HPos::Right => -width,
        };
        // Baselines as SVG viewers place them for plotters' `dy` values:
        // 0.76em below a top anchor, half an x-height below a centre anchor
        // and half an x-height above a bottom anchor.
        let half_ex = 0.5 * self.face.x_height * self.em;
        let baseline = match v {
            VPos::Top => 0.76 * self.em,
            VPos::Center => half_ex,
            VPos::Bottom => -half_ex,
        };
        (dx, baseline)
    }

    /// `text` at `place` as SVG path data: the glyph outlines of the
    /// bundled font, placed exactly as [`Typeset::draw`] rasterises them,
    /// so an SVG shows the PNG's text without needing the font.
    pub(crate) fn svg_path(&self, text: &str, place: Place) -> String {
        use std::fmt::Write;
        let (glyphs, width) = self.layout(text);
        let (dx, baseline) = self.origin(width, place.anchor);
        let Some(upem) = self.face.font.units_per_em() else {
            return String::new();
        };
        let k = self.em / upem;
        let (ax, ay) = (place.at.0 as f32, place.at.1 as f32);
        let screen = |pen: f32, p: ab_glyph::Point| {
            let (tx, ty) = (pen + p.x * k, baseline - p.y * k);
            if place.vertical {
                (ax + ty, ay - tx)
            } else {
                (ax + tx, ay + ty)
            }
        };
        let mut d = String::new();
        let mut put = |cmd: char, pts: &[(f32, f32)]| {
            d.push(cmd);
            for (i, (x, y)) in pts.iter().enumerate() {
                let sep = if i == 0 { "" } else { " " };
                let _ = write!(d, "{sep}{x:.1} {y:.1}");
            }
        };
        for (id, pen) in glyphs {
            let Some(outline) = self.face.font.outline(id) else {
                continue;
            };
            let x = dx + pen;
            let mut last: Option<ab_glyph::Point> = None;
            for c in &outline.curves {
                let (start, end) = match c {
                    ab_glyph::OutlineCurve::Line(a, b) => (*a, *b),
                    ab_glyph::OutlineCurve::Quad(a, _, b) => (*a, *b),
                    ab_glyph::OutlineCurve::Cubic(a, _, _, b) => (*a, *b),
                };
                if last != Some(start) {
                    if last.is_some() {
                        put('Z', &[]);
                    }
                    put('M', &[screen(x, start)]);
                }
                match c {
                    ab_glyph::OutlineCurve::Line(_, b) => put('L', &[screen(x, *b)]),
                    ab_glyph::OutlineCurve::Quad(_, c1, b) => {
                        put('Q', &[screen(x, *c1), screen(x, *b)])
                    }
                    ab_glyph::OutlineCurve::Cubic(_, c1, c2, b) => {
                        put('C', &[screen(x, *c1), screen(x, *c2), screen(x, *b)])
                    }
                }
                last = Some(end);
            }
            if last.is_some() {
                put('Z', &[]);
            }
        }
        d
    }

    /// Draws `text` on a raster area at `place`.
    pub(crate) fn draw<DB: DrawingBackend>(
        &self,
        area: &DrawingArea<DB, Shift>,
        text: &str,
        place: Place,
        colour: &RGBColor,
    ) -> Result<(), DrawingAreaErrorKind<DB::ErrorType>> {
        let (glyphs, width) = self.layout(text);
        let (dx, baseline) = self.origin(width, place.anchor);
        let font = self.face.font.as_scaled(self.scale);
        let mut pixels = Vec::new();
        for (id, x) in glyphs {
            let glyph = id.with_scale_and_position(self.scale, point(dx + x, baseline));
            if let Some(outline) = font.outline_glyph(glyph) {
                let b = outline.px_bounds();
                outline.draw(|gx, gy, c| {
                    if c > 0.0 {
                        let (x, y) = (b.min.x as i32 + gx as i32, b.min.y as i32 + gy as i32);
                        pixels.push((x, y, c.min(1.0)));
                    }
                });
            }
        }
        let (px, py) = place.at;
        for (x, y, c) in pixels {
            let (x, y) = if place.vertical { (y, -x) } else { (x, y) };
            area.draw_pixel((px + x, py + y), &colour.mix(f64::from(c)))?;
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn measures_dejavu_sans() {
        let t = Typeset::new(super::super::theme::DEJAVU_SANS, 12.4).unwrap();
        // DejaVu Sans: x-height 1120/2048 em; "0" advances 1303/2048 em.
        assert!(
            (t.face.x_height - 0.547).abs() < 0.01,
            "{}",
            t.face.x_height
        );
        assert_eq!(t.size("00"), (13, 10));
        assert_eq!(t.size(""), (0, 10));
    }
}

/// Where a text goes: the anchor point `at`, which point of the text sits
/// there, and whether the text is turned to read bottom to top (the anchor
/// is then taken in the text's own frame, as plotters' `Rotate270`).
#[derive(Clone, Copy)]
pub(crate) struct Place {
    pub at: (i32, i32),
    pub anchor: (HPos, VPos),
    pub vertical: bool,
}

impl Place {
    pub(crate) fn new(at: (i32, i32), h: HPos, v: VPos) -> Self {
        Self {
            at,
            anchor: (h, v),
            vertical: false,
        }
    }

    /// The same place with the text reading bottom to top.
    pub(crate) fn turned(self) -> Self {
        Self {
            vertical: true,
            ..self
        }
    }
}
