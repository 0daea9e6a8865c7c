//! From a figure to a file: pick the format from the extension, draw on a
//! bitmap (downscaled from the supersampled drawing, encoded as PNG with the
//! `png` crate) or an SVG string, and write
//! it atomically (temporary file in the same directory, then rename).

use std::path::Path;

use plotters::coord::Shift;
use plotters::prelude::*;

use super::frame::{AxesSpec, Frame};
use super::options::{PlotError, PlotOptions};
use super::theme::{Theme, ensure_font};

/// Output formats, chosen by file extension.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Format {
    Png,
    Svg,
}

impl Format {
    pub(crate) fn from_path(path: &Path) -> Result<Self, PlotError> {
        let ext = path
            .extension()
            .and_then(|e| e.to_str())
            .map(str::to_ascii_lowercase);
        match ext.as_deref() {
            Some("png") => Ok(Self::Png),
            Some("svg") => Ok(Self::Svg),
            _ => Err(PlotError::UnsupportedFormat {
                path: path.to_path_buf(),
            }),
        }
    }
}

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

/// Lays out and draws a whole figure on `root`.
fn draw_figure<DB: DrawingBackend>(
    spec: &AxesSpec<'_>,
    figure: &impl Figure,
    root: &DrawingArea<DB, Shift>,
    theme: &Theme,
    frame: &Frame,
) -> Result<(), DrawingAreaErrorKind<DB::ErrorType>> {
    frame.draw_grid(root, spec, theme)?;
    figure.draw_data(Canvas { root, theme, frame })?;
    frame.draw_decorations(root, spec, theme)
}

/// The layout of the axes `spec` at `factor` times the size in `opts`.
fn layout(
    spec: &AxesSpec<'_>,
    opts: &PlotOptions,
    path: &Path,
    raster: bool,
    factor: u32,
) -> Result<(Theme, Frame), PlotError> {
    let theme = Theme::new(opts.width, opts.height, raster, f64::from(factor));
    let (w, h) = (opts.width * factor, opts.height * factor);
    let frame = Frame::layout(spec, &theme, w, h).map_err(|m| PlotError::invalid(path, m))?;
    Ok((theme, frame))
}

/// Checks the format and size before any work is done.
pub(crate) fn check(opts: &PlotOptions, path: &Path) -> Result<Format, PlotError> {
    let format = Format::from_path(path)?;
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
    if !ensure_font() {
        return Err(PlotError::Draw {
            path: path.to_path_buf(),
            message: "the bundled font could not be loaded".into(),
        });
    }
    Ok(format)
}

/// Draws `figure` and writes it to `path` in `format`.
pub(crate) fn render(
    spec: &AxesSpec<'_>,
    figure: &impl Figure,
    format: Format,
    opts: &PlotOptions,
    path: &Path,
) -> Result<(), PlotError> {
    let (w, h) = (opts.width, opts.height);
    let draw_err = |e: &dyn std::fmt::Display| PlotError::Draw {
        path: path.to_path_buf(),
        message: e.to_string(),
    };
    let bytes = match format {
        Format::Png => {
            let factor = if u64::from(w) * u64::from(h) <= SUPERSAMPLE_MAX_PIXELS {
                SUPERSAMPLE
            } else {
                1
            };
            let (theme, frame) = layout(spec, opts, path, true, factor)?;
            let (bw, bh) = (w * factor, h * factor);
            let mut buf = vec![255u8; bw as usize * bh as usize * 3];
            {
                let root = BitMapBackend::with_buffer(&mut buf, (bw, bh)).into_drawing_area();
                draw_figure(spec, figure, &root, &theme, &frame).map_err(|e| draw_err(&e))?;
                root.present().map_err(|e| draw_err(&e))?;
            }
            let small = if factor == 1 {
                buf
            } else {
                let (bw, bh) = (bw as usize, bh as usize);
                super::downsample::resize_rgb(&buf, bw, bh, w as usize, h as usize)
            };
            crate::io::encode_rgb_png(&small, w as usize, h as usize).map_err(|e| {
                PlotError::Write {
                    path: path.to_path_buf(),
                    source: std::io::Error::other(e),
                }
            })?
        }
        Format::Svg => {
            let (theme, frame) = layout(spec, opts, path, false, 1)?;
            let mut svg = String::new();
            {
                let root = SVGBackend::with_string(&mut svg, (w, h)).into_drawing_area();
                draw_figure(spec, figure, &root, &theme, &frame).map_err(|e| draw_err(&e))?;
                root.present().map_err(|e| draw_err(&e))?;
            }
            svg.into_bytes()
        }
    };
    write_atomic(path, &bytes).map_err(|source| PlotError::Write {
        path: path.to_path_buf(),
        source,
    })
}

/// The crate's atomic writer (temporary file + rename; symlinks written
/// through, special files written directly), with an I/O error for `PlotError`.
fn write_atomic(path: &Path, bytes: &[u8]) -> std::io::Result<()> {
    crate::io::write_atomic(path, bytes).map_err(|e| match e {
        crate::Error::Io { source, .. } => source,
        other => std::io::Error::other(other.to_string()),
    })
}
