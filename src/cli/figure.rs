//! The options every `plot` figure takes: where it goes (a file, or `-`
//! for standard output with `--format`), its size in pixels or in
//! centimetres, millimetres or inches, the PNG resolution, title and model
//! order.

use std::path::{Path, PathBuf};

use clap::{Args, ValueEnum};

use affmetrics::plot::{CSS_PX_PER_INCH, FigureFormat, PlotOptions, Target, YRange};

use super::common::{CliError, usage};
use super::output::OutputPlan;
use super::paths::is_stdout;

/// Options every figure takes.
#[derive(Debug, Args)]
pub struct FigureArgs {
    /// Output file: `.png`, `.svg` or `.tex` (pgfplots, standalone); `-`
    /// writes to standard output in the `--format` given.
    #[arg(short = 'o', long = "output", value_name = "FILE")]
    pub output: PathBuf,
    /// The format when writing to standard output (`-o -`).
    #[arg(long, value_enum, value_name = "FORMAT")]
    pub format: Option<FormatArg>,
    /// Width: pixels (`800`, 100 to 10000), or a printed size in `cm`, `mm`
    /// or `in` (`8.5cm`, `3.3in`), which sets the PNG's pixels from `--dpi`
    /// and the `.tex` width, with text sized for print.
    #[arg(long, default_value = "800", value_parser = parse_length)]
    pub width: Length,
    /// Height, in the unit of the width (default 500 pixels, or 5/8 of a
    /// printed width).
    #[arg(long, value_parser = parse_length)]
    pub height: Option<Length>,
    /// Pixels per inch recorded in a PNG (and, with a printed width, the
    /// pixels it gets); default 300 with a printed width, none otherwise.
    #[arg(long, value_parser = parse_dpi)]
    pub dpi: Option<f64>,
    /// A title above the plot (papers usually leave it to the caption).
    #[arg(long)]
    pub title: Option<String>,
    /// Models in the order that fixes their colours (use the same list for
    /// every figure of a paper).
    #[arg(long, value_delimiter = ',', value_name = "A,B,C")]
    pub model_order: Vec<String>,
}

/// Formats on standard output.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum FormatArg {
    /// PNG image bytes.
    Png,
    /// SVG text.
    Svg,
    /// A standalone pgfplots LaTeX document.
    Tex,
}

/// A figure dimension: pixels or inches.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Length {
    /// Pixels (PNG) or SVG user units.
    Pixels(u32),
    /// A printed length.
    Inches(f64),
}

fn parse_length(s: &str) -> Result<Length, String> {
    let s = s.trim();
    let units = [
        ("cm", 1.0 / 2.54),
        ("mm", 0.1 / 2.54),
        ("in", 1.0),
        ("px", 0.0),
    ];
    let (num, per_inch) = units
        .iter()
        .find_map(|(u, f)| s.strip_suffix(u).map(|n| (n.trim(), *f)))
        .unwrap_or((s, 0.0));
    if per_inch == 0.0 {
        let px: u32 = num
            .parse()
            .map_err(|_| format!("{s:?} is not a size: give pixels (800) or cm, mm, in (8.5cm)"))?;
        if !(100..=10000).contains(&px) {
            return Err(format!("{px} pixels is outside 100 to 10000"));
        }
        return Ok(Length::Pixels(px));
    }
    let v: f64 = num
        .parse()
        .ok()
        .filter(|v: &f64| v.is_finite() && *v > 0.0)
        .ok_or_else(|| format!("{s:?} is not a positive length such as 8.5cm or 3.3in"))?;
    let inches = v * per_inch;
    if !(1.7..=100.0).contains(&inches) {
        return Err(format!(
            "{s} is outside 1.7 in (4.3 cm) to 100 in: text and lines are sized for print in that range"
        ));
    }
    Ok(Length::Inches(inches))
}

fn parse_dpi(s: &str) -> Result<f64, String> {
    s.parse::<f64>()
        .ok()
        .filter(|v| (10.0..=2400.0).contains(v))
        .ok_or_else(|| format!("{s:?} is not a resolution from 10 to 2400 dots per inch"))
}

impl FigureArgs {
    /// The plot options: the size in pixels (CSS pixels of a printed size).
    pub fn options(&self, category_label: Option<&str>, range: YRange) -> PlotOptions {
        let (w, h) = self.pixels();
        PlotOptions {
            width: w,
            height: h,
            title: self.title.clone(),
            y_range: range,
            category_label: category_label.map(String::from),
            model_order: self.model_order.clone(),
        }
    }

    fn pixels(&self) -> (u32, u32) {
        match self.inches() {
            Some((w, h)) => {
                let px = |v: f64| (v * CSS_PX_PER_INCH).round() as u32;
                (px(w), px(h))
            }
            None => match (self.width, self.height) {
                (Length::Pixels(w), Some(Length::Pixels(h))) => (w, h),
                (Length::Pixels(w), _) => (w, 500),
                _ => (800, 500),
            },
        }
    }

    fn inches(&self) -> Option<(f64, f64)> {
        match (self.width, self.height) {
            (Length::Inches(w), Some(Length::Inches(h))) => Some((w, h)),
            (Length::Inches(w), None) => Some((w, w * 5.0 / 8.0)),
            _ => None,
        }
    }

    /// Where the figure goes, after checking the output against `inputs`
    /// (never onto one) and the size and format options against each other:
    /// a target drawn in memory, which [`FigureOutput::commit`] writes.
    pub fn target(&self, inputs: &[&Path]) -> Result<FigureOutput, CliError> {
        if matches!(
            (self.width, self.height),
            (Length::Pixels(_), Some(Length::Inches(_)))
                | (Length::Inches(_), Some(Length::Pixels(_)))
        ) {
            return Err(usage(
                "--width and --height must both be pixels or both printed sizes (cm, mm, in)",
            ));
        }
        let stdout = is_stdout(&self.output);
        let plan = OutputPlan::new(&[("--output", &Some(self.output.clone()))], inputs)?;
        let target = match (stdout, self.format) {
            (true, Some(f)) => Target::stdout(match f {
                FormatArg::Png => FigureFormat::Png,
                FormatArg::Svg => FigureFormat::Svg,
                FormatArg::Tex => FigureFormat::Tex,
            }),
            (true, None) => {
                return Err(usage(
                    "-o - writes the figure to standard output: say which format with --format png, svg or tex",
                ));
            }
            (false, _) => {
                let t = Target::file(&self.output)
                    .map_err(|e| CliError::Data(anyhow::anyhow!("{e}")))?;
                if let Some(f) = self.format {
                    let wanted = format!("{f:?}").to_ascii_lowercase();
                    if format!("{:?}", t.format()).to_ascii_lowercase() != wanted {
                        return Err(usage(format!(
                            "--format {wanted} contradicts the extension of {}",
                            self.output.display()
                        )));
                    }
                }
                t
            }
        };
        let target = match self.inches() {
            Some((w, h)) => target.with_inches(w, h),
            None => target,
        };
        let target = match self.dpi {
            Some(d) => target.with_dpi(d),
            None if self.inches().is_some() => target.with_dpi(affmetrics::plot::DEFAULT_DPI),
            None => target,
        };
        Ok(FigureOutput {
            target: target.in_memory(),
            plan,
            output: self.output.clone(),
        })
    }
}

/// A figure to draw: its target, in memory, and the output plan that
/// writes it once drawn (the file committed atomically, or the bytes on
/// standard output), as every command writes.
pub struct FigureOutput {
    /// Where to draw the figure.
    pub target: Target,
    plan: OutputPlan,
    output: PathBuf,
}

impl FigureOutput {
    /// Writes the figure drawn to [`FigureOutput::target`].
    pub fn commit(self) -> Result<(), CliError> {
        let bytes = self.target.into_bytes().ok_or_else(|| {
            CliError::Data(anyhow::anyhow!(
                "{}: no figure was drawn",
                self.output.display()
            ))
        })?;
        let mut plan = self.plan;
        plan.add(&self.output, bytes)?;
        plan.finish(|| None)?;
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn lengths_in_pixels_and_print_units() {
        assert_eq!(parse_length("800"), Ok(Length::Pixels(800)));
        assert_eq!(parse_length("640px"), Ok(Length::Pixels(640)));
        assert_eq!(parse_length("3.5in"), Ok(Length::Inches(3.5)));
        let Ok(Length::Inches(cm)) = parse_length("8.5cm") else {
            panic!("8.5cm")
        };
        assert!((cm - 8.5 / 2.54).abs() < 1e-12);
        let Ok(Length::Inches(mm)) = parse_length("85mm") else {
            panic!("85mm")
        };
        assert!((mm - cm).abs() < 1e-12);
        for bad in ["8.5pt", "-3cm", "1cm", "50", "abc", "nancm"] {
            assert!(parse_length(bad).is_err(), "{bad}");
        }
    }
}
