//! Figures for papers (feature `plot`, on by default): occupancy box plots,
//! metric-versus-scale curves and per-class bar charts, as PNG or SVG.
//!
//! | function | draws |
//! | --- | --- |
//! | [`occupancy_boxes`] | horizontal box plots, one per set, whiskers where the caller puts them |
//! | [`sweep_curves`] | one line with markers per model over categorical scale factors |
//! | [`class_bars`] | grouped vertical bars, one group per class, one bar per model |
//!
//! The format follows the extension of the output path (`.png` or `.svg`)
//! and files are written atomically. Inputs are plain values (labels, five
//! numbers, `Option<f64>` per category), so any result type converts to
//! them in a line.
//!
//! Text is set in the bundled DejaVu Sans (`assets/fonts/`, Bitstream Vera
//! licence), so PNGs render identically on machines without any system
//! font; SVGs name `DejaVu Sans, sans-serif`. Models are coloured from the
//! colour-blind-safe Okabe–Ito [`PALETTE`] by their index in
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
mod downsample;
mod frame;
mod labels;
mod legend;
mod options;
mod render;
mod series;
mod sweep;
mod text;
mod theme;

pub use bars::class_bars;
pub use boxes::{BoxSeries, occupancy_boxes};
pub use options::{PlotError, PlotOptions, YRange};
pub use sweep::sweep_curves;
pub use theme::PALETTE;
