//! Where a figure goes: a file (format from its extension) or standard
//! output (format given), and the physical size and resolution it carries.

use std::io::Write;
use std::path::{Path, PathBuf};
use std::sync::OnceLock;

use super::options::PlotError;

/// The formats a figure is written in.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum FigureFormat {
    /// A raster image, anti-aliased.
    Png,
    /// Scalable vector graphics, text drawn as glyph outlines of the
    /// bundled font (no font needed to view it).
    Svg,
    /// A standalone-compilable LaTeX document drawing the figure with
    /// pgfplots/TikZ, data inline, in the same colours.
    Tex,
}

impl FigureFormat {
    /// The format named by a file extension (`png`, `svg`, `tex`; any case).
    ///
    /// ```
    /// use affmetrics::plot::FigureFormat;
    /// assert_eq!(FigureFormat::from_extension("TEX"), Some(FigureFormat::Tex));
    /// assert_eq!(FigureFormat::from_extension("pdf"), None);
    /// ```
    pub fn from_extension(ext: &str) -> Option<Self> {
        match ext.to_ascii_lowercase().as_str() {
            "png" => Some(Self::Png),
            "svg" => Some(Self::Svg),
            "tex" => Some(Self::Tex),
            _ => None,
        }
    }
}

/// A figure's destination: a file, standard output or memory (the bytes
/// kept for the caller to write, [`Target::in_memory`]), its format, and
/// optionally the physical size it is meant to be printed at.
///
/// ```
/// use std::path::Path;
/// use affmetrics::plot::{FigureFormat, Target};
///
/// let t = Target::file(Path::new("fig.tex"))?;
/// assert_eq!(t.format(), FigureFormat::Tex);
/// let t = Target::stdout(FigureFormat::Png).with_dpi(300.0);
/// assert_eq!(t.dpi(), Some(300.0));
///
/// // Drawn in memory: the caller writes the bytes where it wants.
/// use affmetrics::plot::{class_bars_to, PlotOptions, Series};
/// let t = Target::file(Path::new("bars.svg"))?.in_memory();
/// let groups = ["grasp".to_string()];
/// let series = [Series::from_options("model", &[Some(70.0)])];
/// class_bars_to(&groups, &series, "J (%)", &PlotOptions::default(), &t)?;
/// assert!(t.into_bytes().unwrap().starts_with(b"<svg"));
/// assert!(!Path::new("bars.svg").exists());
/// # Ok::<(), affmetrics::plot::PlotError>(())
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct Target {
    path: PathBuf,
    format: FigureFormat,
    destination: Destination,
    dpi: Option<f64>,
    inches: Option<(f64, f64)>,
    /// The figure drawn to a memory target.
    bytes: OnceLock<Vec<u8>>,
}

/// Where [`Target::write`] puts the figure.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Destination {
    File,
    Stdout,
    Memory,
}

impl Target {
    /// The file `path`, in the format its extension names.
    ///
    /// # Errors
    /// [`PlotError::UnsupportedFormat`] when the extension is not `.png`,
    /// `.svg` or `.tex`.
    pub fn file(path: &Path) -> Result<Self, PlotError> {
        let format = path
            .extension()
            .and_then(|e| e.to_str())
            .and_then(FigureFormat::from_extension)
            .ok_or_else(|| PlotError::UnsupportedFormat {
                path: path.to_path_buf(),
            })?;
        Ok(Self {
            path: path.to_path_buf(),
            format,
            destination: Destination::File,
            dpi: None,
            inches: None,
            bytes: OnceLock::new(),
        })
    }

    /// Standard output, in `format`; errors name it "standard output".
    pub fn stdout(format: FigureFormat) -> Self {
        Self {
            path: PathBuf::from("standard output"),
            format,
            destination: Destination::Stdout,
            dpi: None,
            inches: None,
            bytes: OnceLock::new(),
        }
    }

    /// The same target drawn in memory: nothing is written, and
    /// [`Target::into_bytes`] gives the figure; errors still name the file
    /// (or standard output) it was meant for.
    pub fn in_memory(mut self) -> Self {
        self.destination = Destination::Memory;
        self
    }

    /// The figure drawn to a memory target (`None`: none was drawn, or the
    /// target is not in memory).
    pub fn into_bytes(self) -> Option<Vec<u8>> {
        self.bytes.into_inner()
    }

    /// Records `dpi` pixels per inch in a PNG (its `pHYs` chunk); ignored
    /// by the other formats.
    pub fn with_dpi(mut self, dpi: f64) -> Self {
        self.dpi = Some(dpi);
        self
    }

    /// The figure is meant to be `width`×`height` inches: a PNG gets that
    /// many inches times its DPI in pixels (see [`Target::pixels`]) and a
    /// `.tex` figure that size; [`PlotOptions`](super::PlotOptions) then
    /// holds the size in CSS pixels (96 to the inch), which sets text and
    /// line sizes.
    pub fn with_inches(mut self, width: f64, height: f64) -> Self {
        self.inches = Some((width, height));
        self
    }

    /// The format.
    pub fn format(&self) -> FigureFormat {
        self.format
    }

    /// The file (or "standard output"), as errors name it.
    pub fn path(&self) -> &Path {
        &self.path
    }

    /// The resolution recorded in a PNG, if any.
    pub fn dpi(&self) -> Option<f64> {
        self.dpi
    }

    /// The physical size in inches, if one was given.
    pub fn inches(&self) -> Option<(f64, f64)> {
        self.inches
    }

    /// The pixel size of a PNG of a figure laid out at `width`×`height`:
    /// that size, or the physical size times the DPI (300 when none is set).
    pub fn pixels(&self, width: u32, height: u32) -> (u32, u32) {
        match self.inches {
            Some((w, h)) => {
                let dpi = self.dpi.unwrap_or(DEFAULT_DPI);
                let px = |v: f64| ((v * dpi).round() as u32).max(1);
                (px(w), px(h))
            }
            None => (width, height),
        }
    }

    /// Writes the finished figure: atomically to a file, all at once to
    /// standard output, or kept in memory (one figure per target).
    pub(crate) fn write(&self, bytes: &[u8]) -> Result<(), PlotError> {
        let err = |source| PlotError::Write {
            path: self.path.clone(),
            source,
        };
        if self.destination == Destination::Memory {
            return self.bytes.set(bytes.to_vec()).map_err(|_| {
                err(std::io::Error::other(
                    "a figure was already drawn to this target",
                ))
            });
        }
        if self.destination == Destination::Stdout {
            let mut out = std::io::stdout().lock();
            // A closed pipe (`| head`) ends the output quietly, as in every
            // command; any other write error is one.
            return match out.write_all(bytes).and_then(|()| out.flush()) {
                Err(e) if e.kind() != std::io::ErrorKind::BrokenPipe => Err(err(e)),
                _ => Ok(()),
            };
        }
        crate::io::write_atomic(&self.path, bytes).map_err(|e| {
            err(match e {
                crate::error::Error::Io { source, .. } => source,
                other => std::io::Error::other(other.to_string()),
            })
        })
    }
}

/// The resolution of a PNG whose size is given in inches or centimetres
/// and no DPI.
pub const DEFAULT_DPI: f64 = 300.0;

/// CSS pixels per inch: the unit of [`PlotOptions`](super::PlotOptions)
/// sizes when a physical size is given.
pub const CSS_PX_PER_INCH: f64 = 96.0;
