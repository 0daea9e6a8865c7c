//! The look of every figure: the bundled font, the colour-blind-safe palette,
//! markers, and text and line sizes scaled with the figure.

use std::cell::RefCell;
use std::sync::OnceLock;

use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::text_anchor::Pos;
use plotters::style::{FontDesc, FontFamily, FontStyle, FontTransform};

pub(crate) use super::text::Place;
use super::text::Typeset;

/// The font family every text uses. In SVG files it becomes the
/// `font-family` attribute of the transparent text elements kept for
/// search and screen readers; what is seen are the glyph outlines.
pub(crate) const FAMILY: &str = "DejaVu Sans, sans-serif";

/// DejaVu Sans 2.37, unmodified; licence in `assets/fonts/LICENSE-DejaVu.txt`.
pub(crate) static DEJAVU_SANS: &[u8] = include_bytes!("../../assets/fonts/DejaVuSans.ttf");

/// Registers the bundled font with plotters (once per process). PNG text is
/// rasterised from it, so no system font, fontconfig or freetype is needed.
pub(crate) fn ensure_font() -> bool {
    static REGISTERED: OnceLock<bool> = OnceLock::new();
    *REGISTERED.get_or_init(|| {
        plotters::style::register_font(FAMILY, FontStyle::Normal, DEJAVU_SANS).is_ok()
    })
}

/// The Okabe–Ito palette (Okabe & Ito 2008, "Color Universal Design"),
/// distinguishable with every common form of colour blindness, in the order
/// models receive them: blue, vermillion, bluish green, orange, reddish
/// purple, sky blue, yellow, black. Model *i* (see
/// [`PlotOptions::model_order`](super::PlotOptions::model_order)) gets
/// `PALETTE[i % 8]` and marker `i % 5` (circle, square, triangle, diamond,
/// inverted triangle), so even the ninth model differs from the first.
pub const PALETTE: [[u8; 3]; 8] = [
    [0, 114, 178],
    [213, 94, 0],
    [0, 158, 115],
    [230, 159, 0],
    [204, 121, 167],
    [86, 180, 233],
    [240, 228, 66],
    [0, 0, 0],
];

pub(crate) fn model_colour(index: usize) -> RGBColor {
    let [r, g, b] = PALETTE[index % PALETTE.len()];
    RGBColor(r, g, b)
}

pub(crate) const TEXT: RGBColor = RGBColor(34, 34, 34);
pub(crate) const AXIS: RGBColor = RGBColor(51, 51, 51);
pub(crate) const GRID: RGBColor = RGBColor(222, 222, 222);
/// Box fill of the box plot: Okabe–Ito sky blue, lightened.
pub(crate) const BOX_FILL: RGBColor = RGBColor(204, 229, 245);

/// Marker shapes, assigned to models by index.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Marker {
    Circle,
    Square,
    TriangleUp,
    Diamond,
    TriangleDown,
}

impl Marker {
    pub(crate) fn for_index(index: usize) -> Self {
        [
            Self::Circle,
            Self::Square,
            Self::TriangleUp,
            Self::Diamond,
            Self::TriangleDown,
        ][index % 5]
    }
}

/// Sizes derived from the figure size: fonts, margins, line widths.
#[derive(Debug, Clone)]
pub(crate) struct Theme {
    /// 1.0 for the default 800×500 figure; proportional to the figure size
    /// above it, to its square root below.
    pub scale: f64,
    /// How many times larger than requested the figure is drawn.
    pub factor: f64,
    /// Raster output: text is rasterised by [`Typeset`], not plotters.
    pub raster: bool,
    pub tick_font: f64,
    pub label_font: f64,
    pub title_font: f64,
    pub legend_font: f64,
    pub margin: i32,
    pub pad: i32,
    pub tick_len: i32,
    pub line_width: u32,
    pub frame_width: u32,
    pub marker_radius: i32,
    /// SVG output: every text, written on top of the drawing once plotters
    /// is done.
    pub svg_glyphs: RefCell<Vec<SvgText>>,
}

/// A text of an SVG figure: its glyph outlines (what is seen) and the text
/// itself (kept transparent, for search, selection and screen readers).
#[derive(Clone)]
pub(crate) struct SvgText {
    /// Path data of the glyph outlines.
    pub path: String,
    pub colour: RGBColor,
    pub text: String,
    pub place: Place,
    pub size: f64,
}

impl std::fmt::Debug for SvgText {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("SvgText")
            .field("text", &self.text)
            .field("at", &self.place.at)
            .finish()
    }
}

impl Theme {
    /// The theme of a `width`×`height` figure drawn `factor` times larger.
    pub(crate) fn new(width: u32, height: u32, raster: bool, factor: f64) -> Self {
        let s = (f64::from(width) / 800.0)
            .min(f64::from(height) / 500.0)
            .clamp(0.5, 4.0);
        // Below the default size, text and lines shrink more slowly than the
        // figure, so small figures stay legible.
        let s = factor * if s < 1.0 { s.sqrt() } else { s };
        let px = |v: f64| (v * s).round().max(1.0) as i32;
        Self {
            scale: s,
            factor,
            raster,
            // plotters' font size is the glyph box height; the em is size/1.24.
            tick_font: 19.0 * s,
            label_font: 21.0 * s,
            title_font: 23.0 * s,
            legend_font: 19.0 * s,
            margin: px(12.0),
            pad: px(8.0),
            tick_len: px(5.0),
            line_width: px(2.5) as u32,
            frame_width: px(1.2) as u32,
            marker_radius: px(5.0),
            svg_glyphs: RefCell::new(Vec::new()),
        }
    }

    pub(crate) fn px(&self, v: f64) -> i32 {
        (v * self.scale).round() as i32
    }

    /// The thin half-transparent black outline of bars (as in the paper).
    pub(crate) fn bar_outline(&self) -> ShapeStyle {
        BLACK.mix(0.5).stroke_width(self.px(1.0).max(1) as u32)
    }

    pub(crate) fn font(&self, size: f64) -> FontDesc<'static> {
        FontDesc::new(FontFamily::Name(FAMILY), size, FontStyle::Normal)
    }

    /// Width and height of `text` set horizontally at `size`.
    pub(crate) fn text_size(&self, text: &str, size: f64) -> (i32, i32) {
        Typeset::new(DEJAVU_SANS, size).map_or((0, 0), |t| t.size(text))
    }

    /// Draws `text` in the text colour at `size`, placed by `place`.
    pub(crate) fn text<DB: DrawingBackend>(
        &self,
        area: &DrawingArea<DB, Shift>,
        text: &str,
        size: f64,
        place: Place,
    ) -> Result<(), DrawingAreaErrorKind<DB::ErrorType>> {
        self.text_in(area, text, size, place, &TEXT)
    }

    /// Draws `text` in `colour` at `size`, placed by `place`.
    pub(crate) fn text_in<DB: DrawingBackend>(
        &self,
        area: &DrawingArea<DB, Shift>,
        text: &str,
        size: f64,
        place: Place,
        colour: &RGBColor,
    ) -> Result<(), DrawingAreaErrorKind<DB::ErrorType>> {
        if text.is_empty() {
            return Ok(());
        }
        if self.raster {
            if let Some(t) = Typeset::new(DEJAVU_SANS, size) {
                return t.draw(area, text, place, colour);
            }
        }
        // SVG: the text is drawn as glyph outlines (collected here, written
        // by the renderer), so it looks the same without the font.
        if !self.raster {
            if let Some(t) = Typeset::new(DEJAVU_SANS, size) {
                self.svg_glyphs.borrow_mut().push(SvgText {
                    path: t.svg_path(text, place),
                    colour: *colour,
                    text: text.to_string(),
                    place,
                    size,
                });
                return Ok(());
            }
        }
        let (h, v) = place.anchor;
        let mut style = self.font(size).color(colour).pos(Pos::new(h, v));
        if place.vertical {
            style = style.transform(FontTransform::Rotate270);
        }
        area.draw_text(text, &style, place.at)
    }

    /// Draws `marker` centred at `(x, y)` in pixels.
    pub(crate) fn marker<DB: DrawingBackend>(
        &self,
        area: &DrawingArea<DB, Shift>,
        marker: Marker,
        (x, y): (i32, i32),
        colour: &RGBColor,
    ) -> Result<(), DrawingAreaErrorKind<DB::ErrorType>> {
        let r = self.marker_radius;
        let fill = colour.filled();
        // Shapes of equal visual weight: squares and diamonds a bit smaller
        // than their circumscribed circle.
        let sq = (f64::from(r) * 0.85).round() as i32;
        let dia = (f64::from(r) * 1.2).round() as i32;
        let tri = (f64::from(r) * 1.2).round() as i32;
        let tri_h = (f64::from(tri) * 0.5).round() as i32;
        match marker {
            Marker::Circle => area.draw(&Circle::new((x, y), r, fill)),
            Marker::Square => {
                area.draw(&Rectangle::new([(x - sq, y - sq), (x + sq, y + sq)], fill))
            }
            Marker::TriangleUp => area.draw(&Polygon::new(
                vec![
                    (x, y - tri),
                    (x + tri, y + tri_h + 1),
                    (x - tri, y + tri_h + 1),
                ],
                fill,
            )),
            Marker::TriangleDown => area.draw(&Polygon::new(
                vec![
                    (x, y + tri),
                    (x + tri, y - tri_h - 1),
                    (x - tri, y - tri_h - 1),
                ],
                fill,
            )),
            Marker::Diamond => area.draw(&Polygon::new(
                vec![(x, y - dia), (x + dia, y), (x, y + dia), (x - dia, y)],
                fill,
            )),
        }
    }
}
