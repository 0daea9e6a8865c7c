//! `affmetrics plot occupancy|sweep|classes|bins|confusion`: figures from
//! the files the other commands write (or from masks directly).

use std::path::{Path, PathBuf};

use clap::{Args, Subcommand, ValueEnum};

use affmetrics::occupancy::{BoxStats, OccupancyTable, Whiskers, read_occupancy_table};
use affmetrics::plot::{self, BoxSeries, Value, YRange};
use affmetrics::report::read_bin_means;
use affmetrics::summary::Metric;

use super::common::{CliError, CurveArg, InputArgs, MeasureArg, MetricArg, usage};
use super::figure::FigureArgs;
use super::occupancy::{ObjectArgs, WhiskersArg, mask_occupancies};
use super::plot_series::{class_series, sweep_series};

/// Draw a figure (PNG, SVG or pgfplots `.tex`, by the output's extension).
#[derive(Debug, Args)]
pub struct PlotArgs {
    /// The kind of figure.
    #[command(subcommand)]
    pub figure: Figure,
}

/// The figures.
#[derive(Debug, Subcommand)]
pub enum Figure {
    /// Horizontal box plots of object occupancy, one per set.
    Occupancy(OccupancyPlot),
    /// A measure against the scale factor, one line per model.
    Sweep(SweepPlot),
    /// Grouped bars per class (and the average), one bar per model.
    Classes(ClassesPlot),
    /// A measure per bin of annotation occupancy, one bar per model.
    Bins(BinsPlot),
    /// A confusion matrix (`score --confusion`) as a heat map.
    Confusion(ConfusionPlot),
    /// Precision–recall curves of soft maps (`sod --curves`), one per model.
    Pr(super::plot_sod::PrPlot),
    /// F-measure (or E-measure, precision, recall) against the threshold
    /// (`sod --curves`), one line per model.
    Fcurve(super::plot_sod::FcurvePlot),
}

/// A heat map of a confusion matrix written by `score --confusion` (CSV or
/// JSON): annotation classes down the left, prediction classes along the
/// bottom, values in the cells when there are at most 20 classes, and
/// undefined (normalized) cells hatched and marked n/a.
#[derive(Debug, Args)]
#[command(
    after_help = "Examples:\n  affmetrics plot confusion cm.csv -o confusion.png\n  affmetrics plot confusion cm.json -o confusion.tex --width 8.5cm\n  affmetrics plot confusion cm.csv -o - --format svg > cm.svg"
)]
pub struct ConfusionPlot {
    /// The matrix: `score --confusion` CSV or JSON.
    #[arg(value_name = "MATRIX")]
    pub input: PathBuf,
    #[command(flatten)]
    pub figure: FigureArgs,
}

/// The mean of a measure per occupancy bin, from `score --occupancy-bins …
/// --bins-csv FILE` files (one per model; model = file stem, or NAME=FILE).
#[derive(Debug, Args)]
#[command(
    after_help = "Example:\n  affmetrics plot bins CNN=cnn_bins.csv M2F-AFF=m2f_bins.csv \\\n      -o by_occupancy.png"
)]
pub struct BinsPlot {
    /// Per-bin CSVs written by `score --bins-csv`, as FILE or MODEL=FILE.
    #[arg(required = true, value_name = "[MODEL=]FILE")]
    pub inputs: Vec<String>,
    #[command(flatten)]
    pub figure: FigureArgs,
    /// The measure.
    #[arg(long, value_enum, default_value = "jaccard")]
    pub metric: MetricArg,
    /// Value axis range.
    #[arg(long, value_enum, default_value_t = RangeArg::Percent)]
    pub y_range: RangeArg,
}

/// Value-axis range of curves and bars.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum RangeArg {
    /// 0 to 100 %.
    Percent,
    /// Fitted to the data.
    Auto,
}

/// Box plots of object occupancy (x = occupancy in %), one per set, with
/// whiskers at the minimum and maximum as in the paper (or Tukey fences).
///
/// INPUT is an `occupancy_summary.csv` (set,n,min,q1,median,q3,max,mean) or
/// `occupancy.csv` (set,image,occupancy) written by `rescale`, a per-image
/// file written by `occupancy --per-image` (image,occupancy), or a directory
/// of masks. Several inputs draw one box each (labelled by file or folder
/// name), top to bottom in the order given.
#[derive(Debug, Args)]
#[command(
    after_help = "Examples:\n  affmetrics plot occupancy umd_scales/occupancy_summary.csv -o occupancy.png\n  affmetrics plot occupancy umd_scales/occupancy.csv -o occupancy.svg \\\n      --whiskers tukey\n  affmetrics plot occupancy gt_umd/ gt_ho3d/ -o occupancy.png"
)]
pub struct OccupancyPlot {
    /// Summary CSV, per-image CSV, or mask directory (repeat for more sets).
    #[arg(required = true, value_name = "INPUT")]
    pub inputs: Vec<PathBuf>,
    #[command(flatten)]
    pub figure: FigureArgs,
    /// Whiskers: `minmax` (the paper's) or `tukey` (1.5·IQR fences clipped to
    /// the data, outliers as points; needs per-image values).
    #[arg(long, value_enum, default_value_t = WhiskersArg::Minmax)]
    pub whiskers: WhiskersArg,
    #[command(flatten)]
    pub objects: ObjectArgs,
    #[command(flatten)]
    pub input: InputArgs,
    /// Worker threads when reading masks (0 = one per core).
    #[arg(long, short = 'j', default_value_t = 0)]
    pub jobs: usize,
    /// No progress bar.
    #[arg(long, short = 'q')]
    pub quiet: bool,
}

/// A measure against the scale factor from a `sweep --out` CSV: one line per
/// model, categorical x ticks labelled with the factors.
#[derive(Debug, Args)]
#[command(
    after_help = "Example:\n  affmetrics plot sweep sweep.csv -o scale_curve.svg --metric jaccard"
)]
pub struct SweepPlot {
    /// The long CSV written by `affmetrics sweep --out`.
    #[arg(value_name = "SWEEP.csv")]
    pub input: PathBuf,
    #[command(flatten)]
    pub figure: FigureArgs,
    /// The measure (dice is not in a sweep CSV; boundary-iou and bf are
    /// when the sweep computed the boundary measures).
    #[arg(long, value_enum, default_value = "jaccard")]
    pub metric: CurveArg,
    /// The class to plot (`mean`: the mean over the classes).
    #[arg(long, default_value = "mean")]
    pub class: String,
    /// Draw intervals as error bars, from `<measure>_lo` and `<measure>_hi`
    /// columns of the CSV (an error when it has none).
    #[arg(long)]
    pub intervals: bool,
    /// Value axis range.
    #[arg(long, value_enum, default_value_t = RangeArg::Percent)]
    pub y_range: RangeArg,
}

/// Grouped per-class bars, one bar per model, from a `compare --json` table
/// or several summary JSONs (`score --json`; model = NAME of NAME=FILE, or
/// the file stem).
#[derive(Debug, Args)]
#[command(
    after_help = "Examples:\n  affmetrics plot classes compare.json -o per_class.png\n  affmetrics plot classes CNN=cnn.json M2F-AFF=m2f.json -o per_class.svg --metric fwb\n  affmetrics plot classes cnn.json m2f.json -o per_class.tex --intervals"
)]
pub struct ClassesPlot {
    /// A compare JSON, or one summary JSON per model, each FILE or
    /// NAME=FILE (NAME labels the model in the legend).
    #[arg(required = true, value_name = "[NAME=]JSON")]
    pub inputs: Vec<String>,
    #[command(flatten)]
    pub figure: FigureArgs,
    /// The measure: a region measure, or boundary-iou, bf, hd95, assd
    /// (from summaries of `score --metrics …,boundary`; HD95 and ASSD are
    /// drawn as distances, not percent).
    #[arg(long, value_enum, default_value = "jaccard")]
    pub metric: MeasureArg,
    /// With a compare JSON: the test set to draw (default: the first).
    #[arg(long, value_name = "NAME")]
    pub test_set: Option<String>,
    /// Draw the bootstrap intervals of summary JSONs (`score --bootstrap`,
    /// the `<measure>_ci` keys) as error bars.
    #[arg(long)]
    pub intervals: bool,
    /// Value axis range (default: percent; auto for HD95 and ASSD, which
    /// are distances).
    #[arg(long, value_enum)]
    pub y_range: Option<RangeArg>,
}

fn range(r: RangeArg) -> YRange {
    match r {
        RangeArg::Percent => YRange::Percent0To100,
        RangeArg::Auto => YRange::Auto,
    }
}

fn plot_err(e: plot::PlotError) -> CliError {
    CliError::Data(anyhow::anyhow!("{e}"))
}

fn data_err(path: &Path, msg: impl std::fmt::Display) -> CliError {
    CliError::Data(anyhow::anyhow!("{}: {msg}", path.display()))
}

pub fn run(args: PlotArgs) -> Result<(), CliError> {
    match args.figure {
        Figure::Occupancy(a) => occupancy(a),
        Figure::Sweep(a) => sweep(a),
        Figure::Classes(a) => classes(a),
        Figure::Bins(a) => bins(a),
        Figure::Confusion(a) => confusion(a),
        Figure::Pr(a) => super::plot_sod::pr(a),
        Figure::Fcurve(a) => super::plot_sod::fcurve(a),
    }
}

fn confusion(a: ConfusionPlot) -> Result<(), CliError> {
    let out = a.figure.target(&[&a.input])?;
    let table = plot::read_confusion(&a.input)?;
    let opts = a.figure.options(None, YRange::Auto);
    plot::confusion_heatmap(&table, &opts, &out.target).map_err(plot_err)?;
    out.commit()
}

/// Reads a CSV into its header and rows of cells.
fn label_of(path: &Path) -> String {
    path.file_stem()
        .or_else(|| path.file_name())
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_else(|| path.display().to_string())
}

fn box_series(label: String, values: &[f64], whiskers: Whiskers) -> Option<BoxSeries> {
    let s = BoxStats::from_values(values)?;
    let (lo, hi) = s.whiskers(whiskers);
    let outliers = if whiskers == Whiskers::Tukey {
        values
            .iter()
            .copied()
            .filter(|&v| v < lo || v > hi)
            .collect()
    } else {
        Vec::new()
    };
    Some(BoxSeries {
        label,
        min: lo,
        q1: s.q1,
        median: s.median,
        q3: s.q3,
        max: hi,
        outliers,
    })
}

fn occupancy(a: OccupancyPlot) -> Result<(), CliError> {
    let inputs: Vec<&Path> = a.inputs.iter().map(PathBuf::as_path).collect();
    let out = a.figure.target(&inputs)?;
    let whiskers: Whiskers = a.whiskers.into();
    let mut series: Vec<BoxSeries> = Vec::new();
    for input in &a.inputs {
        if input.is_dir() {
            let objects = a.objects.object_set(None)?;
            let (_, values) = mask_occupancies(input, &objects, &a.input, a.jobs, a.quiet)?;
            let values: Vec<f64> = values.into_iter().flatten().collect();
            let label = label_of(input);
            series.push(
                box_series(label, &values, whiskers)
                    .ok_or_else(|| data_err(input, "no mask has any pixels"))?,
            );
            continue;
        }
        match read_occupancy_table(input, &label_of(input))? {
            OccupancyTable::Boxes(_) if whiskers == Whiskers::Tukey => {
                return Err(usage(format!(
                    "{} holds box statistics only; --whiskers tukey needs per-image values (occupancy.csv, or a mask directory)",
                    input.display()
                )));
            }
            OccupancyTable::Boxes(sets) => {
                series.extend(sets.into_iter().map(|(label, [min, q1, med, q3, max])| {
                    BoxSeries::new(label, min, q1, med, q3, max)
                }));
            }
            OccupancyTable::Values(groups) => {
                series.extend(
                    groups
                        .into_iter()
                        .filter_map(|(set, values)| box_series(set, &values, whiskers)),
                );
            }
        }
    }
    if series.is_empty() {
        return Err(CliError::Data(anyhow::anyhow!(
            "no occupancy values to plot"
        )));
    }
    merge_identity_set(&mut series);
    let opts = a.figure.options(Some("Set"), YRange::Auto);
    plot::occupancy_boxes_to(&series, "Object occupancy (%)", &opts, &out.target)
        .map_err(plot_err)?;
    out.commit()
}

/// `rescale --factors …,1,…` writes the set `x1`, a copy of `original`: the
/// figure drew two identical boxes. When `x1` equals `original` (the same
/// five numbers and outliers), one box stays, labelled `original = x1`.
fn merge_identity_set(series: &mut Vec<BoxSeries>) {
    let find = |s: &[BoxSeries], l: &str| s.iter().position(|b| b.label == l);
    let (Some(o), Some(x)) = (find(series, "original"), find(series, "x1")) else {
        return;
    };
    let (a, b) = (&series[o], &series[x]);
    let same = [a.min, a.q1, a.median, a.q3, a.max] == [b.min, b.q1, b.median, b.q3, b.max]
        && a.outliers == b.outliers;
    if same {
        series[o].label = "original = x1".to_string();
        series.remove(x);
    }
}

fn sweep(a: SweepPlot) -> Result<(), CliError> {
    let out = a.figure.target(&[&a.input])?;
    let metric = affmetrics::sweep::CurveMeasure::from(a.metric);
    let (ticks, series) = sweep_series(&a.input, metric, &a.class, a.intervals)?;
    let what = if a.class == "mean" {
        format!("Average {} (%)", metric.short())
    } else {
        format!("{} {} (%)", a.class, metric.short())
    };
    let opts = a.figure.options(Some("Scaling factor"), range(a.y_range));
    plot::sweep_curves_to(&ticks, &series, &what, &opts, &out.target).map_err(plot_err)?;
    out.commit()
}

/// Each bin's label with its number of images, `[0, 1) n=12`, so that a
/// bar resting on three images reads as such; models whose files count
/// different images per bin show each count (`n=12/13`).
fn with_image_counts(labels: &[String], counts: &[Vec<usize>]) -> Vec<String> {
    labels
        .iter()
        .enumerate()
        .map(|(i, l)| {
            let mut ns: Vec<usize> = counts.iter().map(|c| c[i]).collect();
            ns.dedup();
            let ns: Vec<String> = ns.iter().map(usize::to_string).collect();
            format!("{l} n={}", ns.join("/"))
        })
        .collect()
}

/// `NAME=FILE` or `FILE` (a file whose own name holds `=` stays a file).
/// `NAME=` with no file is a usage error saying so.
fn named_input(s: &str) -> Result<(Option<String>, PathBuf), CliError> {
    match s.split_once('=') {
        Some((m, "")) if !m.is_empty() && !Path::new(s).exists() => Err(usage(format!(
            "{s:?}: give the file after the name (NAME=FILE)"
        ))),
        Some((m, f)) if !m.is_empty() && !Path::new(s).exists() => {
            Ok((Some(m.to_string()), PathBuf::from(f)))
        }
        _ => Ok((None, PathBuf::from(s))),
    }
}

fn classes(a: ClassesPlot) -> Result<(), CliError> {
    let named: Vec<(Option<String>, PathBuf)> = a
        .inputs
        .iter()
        .map(|s| named_input(s))
        .collect::<Result<_, _>>()?;
    let inputs: Vec<&Path> = named.iter().map(|(_, p)| p.as_path()).collect();
    let out = a.figure.target(&inputs)?;
    let metric = affmetrics::compare::Measure::from(a.metric);
    let y_range = match (a.y_range, metric.is_fraction()) {
        (Some(RangeArg::Percent), false) => {
            return Err(usage(format!(
                "--y-range percent: {} is a distance, not a percentage (use --y-range auto)",
                metric.name()
            )));
        }
        (Some(r), _) => r,
        (None, true) => RangeArg::Percent,
        (None, false) => RangeArg::Auto,
    };
    let (labels, series) = class_series(&named, metric, a.test_set.as_deref(), a.intervals)?;
    let opts = a.figure.options(None, range(y_range));
    let ylabel = match metric.is_fraction() {
        true => format!("{} (%)", metric.short()),
        // Pixels, or the units of the run's --spacing.
        false => metric.short().to_string(),
    };
    plot::class_bars_to(&labels, &series, &ylabel, &opts, &out.target).map_err(plot_err)?;
    out.commit()
}

fn bins(a: BinsPlot) -> Result<(), CliError> {
    let metric = Metric::from(a.metric);
    let inputs: Vec<(String, PathBuf)> = a
        .inputs
        .iter()
        .map(|s| {
            let (name, path) = named_input(s)?;
            Ok((name.unwrap_or_else(|| label_of(&path)), path))
        })
        .collect::<Result<_, CliError>>()?;
    let paths: Vec<&Path> = inputs.iter().map(|(_, p)| p.as_path()).collect();
    let out = a.figure.target(&paths)?;
    let mut labels: Vec<String> = Vec::new();
    let mut counts: Vec<Vec<usize>> = Vec::new();
    let mut series: Vec<plot::Series> = Vec::new();
    for (model, path) in &inputs {
        let means = read_bin_means(path, metric)?;
        let (mine, fractions) = (means.labels, means.values);
        counts.push(means.images);
        // Every bin is in every file; an empty mean is undefined (no image
        // of the bin has the measure defined).
        let vals = fractions
            .into_iter()
            .map(|v| v.map_or(Value::Undefined, |x| Value::Number(100.0 * x)))
            .collect();
        if labels.is_empty() {
            labels = mine;
        } else if labels != mine {
            return Err(data_err(
                path,
                format!("its bins {mine:?} differ from {labels:?}"),
            ));
        }
        series.push(plot::Series::new(model.clone(), vals));
    }
    if labels.is_empty() {
        return Err(CliError::Data(anyhow::anyhow!("no bins to plot")));
    }
    let labels = with_image_counts(&labels, &counts);
    let opts = a.figure.options(
        Some("Object occupancy of the annotation (%)"),
        range(a.y_range),
    );
    let ylabel = format!("Average {} (%)", metric.short());
    plot::class_bars_to(&labels, &series, &ylabel, &opts, &out.target).map_err(plot_err)?;
    out.commit()
}
