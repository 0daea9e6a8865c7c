//! `affmetrics plot pr|fcurve`: the curves of `sod --curves` files, one
//! line per model.

use std::path::{Path, PathBuf};

use clap::{Args, ValueEnum};

use affmetrics::plot::{self, XyCurve, YRange};
use affmetrics::sod::{SodCurves, read_curves_csv};

use super::common::CliError;
use super::figure::FigureArgs;

/// Precision–recall curves from `sod --curves` files (one per model;
/// model = file stem, or NAME=FILE): precision against recall over the 256
/// thresholds, as salient-object papers draw them.
#[derive(Debug, Args)]
#[command(after_help = "Example:\n  affmetrics plot pr A=a_curves.csv B=b_curves.csv -o pr.png")]
pub struct PrPlot {
    /// Curve CSVs written by `sod --curves`, as FILE or MODEL=FILE.
    #[arg(required = true, value_name = "[MODEL=]FILE")]
    pub inputs: Vec<String>,
    #[command(flatten)]
    pub figure: FigureArgs,
}

/// A measure against the threshold 0..255 from `sod --curves` files (one
/// per model; model = file stem, or NAME=FILE).
#[derive(Debug, Args)]
#[command(
    after_help = "Example:\n  affmetrics plot fcurve A=a_curves.csv B=b_curves.csv -o fcurve.svg"
)]
pub struct FcurvePlot {
    /// Curve CSVs written by `sod --curves`, as FILE or MODEL=FILE.
    #[arg(required = true, value_name = "[MODEL=]FILE")]
    pub inputs: Vec<String>,
    #[command(flatten)]
    pub figure: FigureArgs,
    /// The curve drawn.
    #[arg(long, value_enum, default_value_t = CurveArg::Fmeasure)]
    pub measure: CurveArg,
}

/// A curve of `sod --curves`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum CurveArg {
    /// The F-measure (β² = 0.3).
    Fmeasure,
    /// The E-measure.
    Emeasure,
    /// Precision.
    Precision,
    /// Recall.
    Recall,
}

/// The models and their curve files.
fn models(inputs: &[String]) -> Result<Vec<(String, PathBuf, SodCurves)>, CliError> {
    inputs
        .iter()
        .map(|s| {
            let (name, path) = match s.split_once('=') {
                Some((m, f)) if !m.is_empty() && !Path::new(s).exists() => {
                    (m.to_string(), PathBuf::from(f))
                }
                _ => {
                    let p = PathBuf::from(s);
                    let stem = p
                        .file_stem()
                        .map(|f| f.to_string_lossy().into_owned())
                        .unwrap_or_default();
                    (stem, p)
                }
            };
            let curves = read_curves_csv(&path)?;
            Ok((name, path, curves))
        })
        .collect()
}

fn plot_err(e: plot::PlotError) -> CliError {
    CliError::Data(anyhow::anyhow!("{e}"))
}

/// `plot pr`.
pub fn pr(a: PrPlot) -> Result<(), CliError> {
    let models = models(&a.inputs)?;
    let paths: Vec<&Path> = models.iter().map(|(_, p, _)| p.as_path()).collect();
    let out = a.figure.target(&paths)?;
    let curves: Vec<XyCurve> = models
        .into_iter()
        .map(|(name, _, c)| XyCurve {
            name,
            points: c
                .recall
                .iter()
                .copied()
                .zip(c.precision.iter().copied())
                .collect(),
        })
        .collect();
    let opts = a.figure.options(None, YRange::Fixed { min: 0.0, max: 1.0 });
    plot::pr_curves_to(&curves, &opts, &out.target).map_err(plot_err)?;
    out.commit()
}

/// `plot fcurve`.
pub fn fcurve(a: FcurvePlot) -> Result<(), CliError> {
    let models = models(&a.inputs)?;
    let paths: Vec<&Path> = models.iter().map(|(_, p, _)| p.as_path()).collect();
    let out = a.figure.target(&paths)?;
    let (label, pick): (&str, fn(&SodCurves) -> &Vec<f64>) = match a.measure {
        CurveArg::Fmeasure => ("F-measure", |c| &c.fmeasure),
        CurveArg::Emeasure => ("E-measure", |c| &c.emeasure),
        CurveArg::Precision => ("Precision", |c| &c.precision),
        CurveArg::Recall => ("Recall", |c| &c.recall),
    };
    let curves: Vec<XyCurve> = models
        .into_iter()
        .map(|(name, _, c)| XyCurve {
            name,
            points: pick(&c)
                .iter()
                .enumerate()
                .map(|(t, &v)| (t as f64, v))
                .collect(),
        })
        .collect();
    let opts = a.figure.options(None, YRange::Auto);
    plot::threshold_curves_to(&curves, label, &opts, &out.target).map_err(plot_err)?;
    out.commit()
}
