//! Figures for papers (feature `plot`, on by default): occupancy box plots,
//! metric-versus-scale curves, per-class bar charts and confusion-matrix
//! heat maps, as PNG, SVG or pgfplots/TikZ (`.tex`, standalone-compilable,
//! data inline).
//!
//! | function | draws |
//! | --- | --- |
//! | [`occupancy_boxes`] | horizontal box plots, one per set, whiskers where the caller puts them |
//! | [`sweep_curves`] | one line with markers per model over categorical scale factors |
//! | [`class_bars`] | grouped vertical bars, one group per class, one bar per model |
//! | [`confusion_heatmap`] | a confusion matrix ([`read_confusion`]) as a heat map |
//! | [`pr_curves_to`], [`threshold_curves_to`] | precision–recall curves and a measure against the threshold (soft maps), one line per model |
//!
//! The format follows the extension of the output path (`.png`, `.svg` or
//! `.tex`) and files are written atomically; the `…_to` variants take a
//! [`Target`] instead: standard output in a given format, a DPI recorded in
//! the PNG, a physical size. Inputs are plain values (labels, five
//! numbers, `Option<f64>` per category), so any result type converts to
//! them in a line; [`Series`] adds undefined values (marked "n/a", never
//! drawn like 0) and intervals (error bars) for bars and curves.
//!
//! Text is set in the bundled DejaVu Sans (`assets/fonts/`, Bitstream Vera
//! licence), so PNGs render identically on machines without any system
//! font; SVGs draw it as the font's glyph outlines (with a transparent
//! `<text>` on each for search, selection and screen readers), so they look
//! the same in every viewer, browser, Inkscape or rsvg alike. Models are
//! coloured from the colour-blind-safe Okabe–Ito [`PALETTE`] by their index in
//! [`PlotOptions::model_order`], and curves also get distinct markers, so a
//! model looks the same in every figure drawn with the same order.
//!
//! ```no_run
//! use std::path::Path;
//! use affmetrics::plot::{PlotOptions, class_bars};
//!
//! let groups = ["grasp", "cut", "average"].map(String::from);
//! let series = vec![("DRNAtt".to_string(), vec![Some(70.0), Some(52.5), Some(61.2)])];
//! class_bars(&groups, &series, "J (%)", &PlotOptions::default(), Path::new("bars.svg"))?;
//! # Ok::<(), affmetrics::plot::PlotError>(())
//! ```

mod axis;
mod bars;
mod boxes;
mod confusion;
mod downsample;
mod frame;
mod heatmap;
mod heatmap_tex;
mod labels;
mod legend;
mod marks;
mod options;
mod output;
mod render;
mod series;
mod sweep;
mod tex;
mod text;
mod theme;
mod xy;

pub use bars::{class_bars, class_bars_to};
pub use boxes::{BoxSeries, occupancy_boxes, occupancy_boxes_to};
pub use confusion::{ConfusionTable, Normalization, read_confusion};
pub use heatmap::{MAX_LABELLED, confusion_heatmap};
pub use options::{PlotError, PlotOptions, YRange};
pub use output::{CSS_PX_PER_INCH, DEFAULT_DPI, FigureFormat, Target};
pub use series::{Series, Value};
pub use sweep::{sweep_curves, sweep_curves_to};
pub use theme::PALETTE;
pub use xy::{XyCurve, pr_curves, pr_curves_to, threshold_curves_to};
// The bundled font, also used by the overlays' legend strip.
pub(crate) use theme::DEJAVU_SANS;
