//! Figure options shared by every plot, and the plot error type.

use std::path::{Path, PathBuf};

/// How the value axis (y for curves and bars, x for the box plot) is scaled.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub enum YRange {
    /// 0 to 100 with ticks every 20 (or 10 on tall figures): values are
    /// percentages and figures side by side share one scale.
    Percent0To100,
    /// Fitted to the data and rounded out to whole tick steps. Bars always
    /// start at 0; curves and boxes start at 0 when the data are close to it.
    #[default]
    Auto,
    /// Exactly `min..max` (as `ymin`/`ymax` in pgfplots), for instance 20 to
    /// 100 to match a figure of the paper. Values outside are clipped.
    Fixed {
        /// Lower end of the axis.
        min: f64,
        /// Upper end of the axis.
        max: f64,
    },
}

/// Size, title and axis choices for one figure.
///
/// ```
/// use affmetrics::plot::{PlotOptions, YRange};
///
/// let opts = PlotOptions {
///     title: Some("UMD".into()),
///     y_range: YRange::Percent0To100,
///     category_label: Some("Scaling factor".into()),
///     ..PlotOptions::default()
/// };
/// assert_eq!((opts.width, opts.height), (800, 500));
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct PlotOptions {
    /// Width in pixels (PNG) or user units (SVG), 160 to 8192. Text and
    /// lines grow with the figure, so a larger figure is a sharper one.
    pub width: u32,
    /// Height in pixels (PNG) or user units (SVG), 120 to 8192.
    pub height: u32,
    /// A title centred above the plot; `None` draws none (papers put it in
    /// the caption).
    pub title: Option<String>,
    /// Scale of the value axis.
    pub y_range: YRange,
    /// Label of the category axis: the sets of a box plot (y), the scale
    /// factors of a sweep or the classes of a bar chart (x), for instance
    /// `"Scaling factor"`. `None` leaves that axis without a label.
    pub category_label: Option<String>,
    /// The models in the order that fixes their colours and markers: a model
    /// gets the colour of its index in this list, so figures drawn with the
    /// same list show each model in the same colour even when some figures
    /// lack some models. Models not in the list (or every model, when the
    /// list is empty) take the next indices in the order they are given.
    pub model_order: Vec<String>,
}

impl Default for PlotOptions {
    fn default() -> Self {
        Self {
            width: 800,
            height: 500,
            title: None,
            y_range: YRange::Auto,
            category_label: None,
            model_order: Vec::new(),
        }
    }
}

/// Everything that can go wrong while drawing a figure; each variant names
/// the output file.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum PlotError {
    /// The file name does not end in a supported extension.
    #[error("{}: cannot tell the figure format from the file name; use a name ending in .png, .svg or .tex", path.display())]
    UnsupportedFormat {
        /// The requested output file.
        path: PathBuf,
    },
    /// Nothing to draw (no sets, models, classes, or no finite value).
    #[error("{}: nothing to plot: {what}", path.display())]
    Empty {
        /// The requested output file.
        path: PathBuf,
        /// What is missing.
        what: String,
    },
    /// Input that cannot be drawn (mismatched lengths, unordered box
    /// statistics, a bad axis range or figure size).
    #[error("{}: {message}", path.display())]
    InvalidInput {
        /// The requested output file.
        path: PathBuf,
        /// What is wrong.
        message: String,
    },
    /// The drawing library failed.
    #[error("{}: cannot draw the figure: {message}", path.display())]
    Draw {
        /// The requested output file.
        path: PathBuf,
        /// The drawing library's message.
        message: String,
    },
    /// The figure could not be encoded or written.
    #[error("{}: cannot write the figure: {source}", path.display())]
    Write {
        /// The requested output file.
        path: PathBuf,
        /// The underlying I/O error.
        #[source]
        source: std::io::Error,
    },
}

impl PlotError {
    /// The output file the error is about.
    pub fn path(&self) -> &Path {
        match self {
            Self::UnsupportedFormat { path }
            | Self::Empty { path, .. }
            | Self::InvalidInput { path, .. }
            | Self::Draw { path, .. }
            | Self::Write { path, .. } => path,
        }
    }

    pub(crate) fn empty(path: &Path, what: impl Into<String>) -> Self {
        Self::Empty {
            path: path.to_path_buf(),
            what: what.into(),
        }
    }

    pub(crate) fn invalid(path: &Path, message: impl Into<String>) -> Self {
        Self::InvalidInput {
            path: path.to_path_buf(),
            message: message.into(),
        }
    }
}
