//! From a figure to its target: draw on a bitmap (downscaled from the
//! supersampled drawing, encoded as PNG with the `png` crate), an SVG
//! string or a pgfplots document, and write it atomically to a file (or to
//! standard output).

use plotters::coord::Shift;
use plotters::prelude::*;

use super::frame::{AxesSpec, Frame};
use super::options::{PlotError, PlotOptions};
use super::output::{FigureFormat, Target};
use super::theme::{FAMILY, SvgText, Theme, ensure_font};

/// PNGs are drawn this many times larger and scaled down, which smooths
/// the edges of lines, markers and text (plotters' bitmap lines are aliased);
/// figures above [`SUPERSAMPLE_MAX_PIXELS`] are drawn directly.
const SUPERSAMPLE: u32 = 2;
const SUPERSAMPLE_MAX_PIXELS: u64 = 4096 * 4096;

/// The data of a figure, drawn on any plotters backend inside the axes
/// laid out from its [`AxesSpec`].
pub(crate) trait Figure {
    /// Draws the data between the grid and the frame.
    fn draw_data<DB: DrawingBackend>(&self, canvas: Canvas<'_, DB>) -> DrawResult<DB>;
    /// The figure on the axes of `spec` as a standalone pgfplots document.
    fn tex(&self, spec: &AxesSpec<'_>, opts: &PlotOptions, target: &Target) -> String;
}

/// Where a figure's data is drawn: the drawing area, the theme (sizes,
/// fonts) and the laid-out axes.
pub(crate) struct Canvas<'a, DB: DrawingBackend> {
    pub(crate) root: &'a DrawingArea<DB, Shift>,
    pub(crate) theme: &'a Theme,
    pub(crate) frame: &'a Frame,
}

/// The result of drawing on backend `DB`.
pub(crate) type DrawResult<DB> =
    Result<(), DrawingAreaErrorKind<<DB as DrawingBackend>::ErrorType>>;

/// A whole figure: laid out for a size, drawn on any plotters backend, or
/// written as a pgfplots document.
pub(crate) trait Picture {
    /// What the layout computes (positions of everything).
    type Layout;
    /// Lays the figure out at `width`×`height` pixels; an error says why it
    /// does not fit.
    fn layout(&self, theme: &Theme, width: u32, height: u32) -> Result<Self::Layout, String>;
    /// Draws everything.
    fn paint<DB: DrawingBackend>(
        &self,
        layout: &Self::Layout,
        root: &DrawingArea<DB, Shift>,
        theme: &Theme,
    ) -> DrawResult<DB>;
    /// The figure as a standalone LaTeX document.
    fn tex(&self, opts: &PlotOptions, target: &Target) -> String;
}

/// A figure on value and category axes: the axes laid out from `spec`,
/// the data drawn by `figure` between grid and frame.
pub(crate) struct OnAxes<'a, F> {
    pub spec: AxesSpec<'a>,
    pub figure: F,
}

impl<F: Figure> Picture for OnAxes<'_, F> {
    type Layout = Frame;

    fn layout(&self, theme: &Theme, width: u32, height: u32) -> Result<Frame, String> {
        Frame::layout(&self.spec, theme, width, height)
    }

    fn paint<DB: DrawingBackend>(
        &self,
        frame: &Frame,
        root: &DrawingArea<DB, Shift>,
        theme: &Theme,
    ) -> DrawResult<DB> {
        frame.draw_grid(root, &self.spec, theme)?;
        self.figure.draw_data(Canvas { root, theme, frame })?;
        frame.draw_decorations(root, &self.spec, theme)
    }

    fn tex(&self, opts: &PlotOptions, target: &Target) -> String {
        self.figure.tex(&self.spec, opts, target)
    }
}

/// Checks the size before any work is done and returns the format.
pub(crate) fn check(opts: &PlotOptions, target: &Target) -> Result<FigureFormat, PlotError> {
    let path = target.path();
    const MIN: (u32, u32) = (160, 120);
    const MAX: u32 = 8192;
    if opts.width < MIN.0 || opts.height < MIN.1 || opts.width > MAX || opts.height > MAX {
        return Err(PlotError::invalid(
            path,
            format!(
                "figure size {}×{} is outside {}×{} to {MAX}×{MAX}",
                opts.width, opts.height, MIN.0, MIN.1
            ),
        ));
    }
    let (pw, ph) = target.pixels(opts.width, opts.height);
    if pw > 4 * MAX || ph > 4 * MAX {
        return Err(PlotError::invalid(
            path,
            format!("a {pw}×{ph} pixel image is too large; lower the DPI"),
        ));
    }
    if !ensure_font() {
        return Err(PlotError::Draw {
            path: path.to_path_buf(),
            message: "the bundled font could not be loaded".into(),
        });
    }
    Ok(target.format())
}

/// Draws `picture` and writes it to `target`.
pub(crate) fn render<P: Picture>(
    picture: &P,
    opts: &PlotOptions,
    target: &Target,
) -> Result<(), PlotError> {
    let path = target.path();
    let (w, h) = (opts.width, opts.height);
    let draw_err = |e: &dyn std::fmt::Display| PlotError::Draw {
        path: path.to_path_buf(),
        message: e.to_string(),
    };
    let layout_err = |m: String| PlotError::invalid(path, m);
    let bytes = match target.format() {
        FigureFormat::Png => {
            let (pw, ph) = target.pixels(w, h);
            let ss = if u64::from(pw) * u64::from(ph) <= SUPERSAMPLE_MAX_PIXELS {
                SUPERSAMPLE
            } else {
                1
            };
            let (bw, bh) = (pw * ss, ph * ss);
            let factor = f64::from(bw) / f64::from(w);
            let theme = Theme::new(w, h, true, factor);
            let layout = picture.layout(&theme, bw, bh).map_err(layout_err)?;
            let mut buf = vec![255u8; bw as usize * bh as usize * 3];
            {
                let root = BitMapBackend::with_buffer(&mut buf, (bw, bh)).into_drawing_area();
                picture
                    .paint(&layout, &root, &theme)
                    .map_err(|e| draw_err(&e))?;
                root.present().map_err(|e| draw_err(&e))?;
            }
            let small = if ss == 1 {
                buf
            } else {
                let (bw, bh) = (bw as usize, bh as usize);
                super::downsample::resize_rgb(&buf, bw, bh, pw as usize, ph as usize)
            };
            encode_png(&small, pw, ph, target.dpi()).map_err(|source| PlotError::Write {
                path: path.to_path_buf(),
                source,
            })?
        }
        FigureFormat::Svg => {
            let theme = Theme::new(w, h, false, 1.0);
            let layout = picture.layout(&theme, w, h).map_err(layout_err)?;
            let mut svg = String::new();
            {
                let root = SVGBackend::with_string(&mut svg, (w, h)).into_drawing_area();
                picture
                    .paint(&layout, &root, &theme)
                    .map_err(|e| draw_err(&e))?;
                root.present().map_err(|e| draw_err(&e))?;
            }
            with_glyphs(svg, &theme.svg_glyphs.borrow()).into_bytes()
        }
        FigureFormat::Tex => picture.tex(opts, target).into_bytes(),
    };
    target.write(&bytes)
}

/// `svg` with its texts added on top (before `</svg>`): each as a
/// transparent `<text>` element (found by search, selection and screen
/// readers, in the font the viewer has) and the glyph outlines of the
/// bundled font that are seen, so the figure looks the same everywhere.
fn with_glyphs(mut svg: String, texts: &[SvgText]) -> String {
    use plotters::style::text_anchor::{HPos, VPos};
    use std::fmt::Write;
    let Some(end) = svg.rfind("</svg>") else {
        return svg;
    };
    let mut g = String::new();
    for t in texts.iter().filter(|t| !t.path.is_empty()) {
        let (x, y) = t.place.at;
        let anchor = match t.place.anchor.0 {
            HPos::Left => "start",
            HPos::Center => "middle",
            HPos::Right => "end",
        };
        let dy = match t.place.anchor.1 {
            VPos::Top => "0.76em",
            VPos::Center => "0.5ex",
            VPos::Bottom => "-0.5ex",
        };
        let turn = if t.place.vertical {
            format!(" transform=\"rotate(270, {x}, {y})\"")
        } else {
            String::new()
        };
        let _ = writeln!(
            g,
            "<text x=\"{x}\" y=\"{y}\" dy=\"{dy}\" text-anchor=\"{anchor}\" font-family=\"{FAMILY}\" \
             font-size=\"{:.1}\" fill-opacity=\"0\"{turn}>{}</text>",
            t.size / 1.24,
            xml_escape(&t.text)
        );
        let c = t.colour;
        let _ = writeln!(
            g,
            "<path aria-hidden=\"true\" fill=\"#{:02X}{:02X}{:02X}\" d=\"{}\"/>",
            c.0, c.1, c.2, t.path
        );
    }
    svg.insert_str(end, &g);
    svg
}

fn xml_escape(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
}

/// Encodes an RGB image as PNG; with `dpi`, a `pHYs` chunk records it
/// (in pixels per metre, as PNG stores it).
fn encode_png(rgb: &[u8], w: u32, h: u32, dpi: Option<f64>) -> std::io::Result<Vec<u8>> {
    let mut png = Vec::new();
    let mut enc = ::png::Encoder::new(&mut png, w, h);
    enc.set_color(::png::ColorType::Rgb);
    enc.set_depth(::png::BitDepth::Eight);
    if let Some(dpi) = dpi {
        let ppm = (dpi / 0.0254).round() as u32;
        enc.set_pixel_dims(Some(::png::PixelDimensions {
            xppu: ppm,
            yppu: ppm,
            unit: ::png::Unit::Meter,
        }));
    }
    let mut writer = enc.write_header().map_err(std::io::Error::other)?;
    writer
        .write_image_data(rgb)
        .map_err(std::io::Error::other)?;
    writer.finish().map_err(std::io::Error::other)?;
    Ok(png)
}
