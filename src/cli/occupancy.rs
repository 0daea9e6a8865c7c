//! `affmetrics occupancy MASK_DIR`: object occupancy per mask and its box
//! statistics.

use std::path::PathBuf;

use clap::{Args, ValueEnum};
use serde_json::json;

use affmetrics::dataset::{key_of, list_masks};
use affmetrics::occupancy::{BoxStats, ObjectSet, Whiskers, pgfplots_table};
use affmetrics::report::{CsvDoc, python_float};

use super::common::{
    CliError, InputArgs, OutputPlan, RunArgs, check_interrupt, progress_bar, thread_pool, usage,
};

/// Which pixels are object pixels (shared with `rescale`).
#[derive(Debug, Clone, Args)]
pub struct ObjectArgs {
    /// Comma-separated class ids counted as object pixels (default: every id
    /// but the background, the ignore id and, in `rescale`, the pad label).
    #[arg(long, value_name = "ID,ID,…", value_delimiter = ',')]
    pub object_classes: Option<Vec<u16>>,
    /// The background class id, or `none`.
    #[arg(long, value_name = "ID|none", default_value = "0")]
    pub background: String,
    /// Pixels with this id are never object pixels (they still count in W·H).
    #[arg(long, value_name = "ID")]
    pub ignore_index: Option<u16>,
}

impl ObjectArgs {
    /// The background id (`None` for `none`).
    pub fn background(&self) -> Result<Option<u16>, CliError> {
        match self.background.trim() {
            "none" | "None" | "" => Ok(None),
            s => s.parse::<u16>().map(Some).map_err(|_| {
                usage(format!(
                    "--background takes a class id or `none`, not {s:?}"
                ))
            }),
        }
    }

    /// The object set; `extra_excluded` (e.g. the pad label) is left out of the
    /// default set.
    pub fn object_set(&self, extra_excluded: Option<u16>) -> Result<ObjectSet, CliError> {
        Ok(match &self.object_classes {
            Some(ids) if ids.is_empty() => return Err(usage("--object-classes is empty")),
            Some(ids) => ObjectSet::classes(ids),
            None => {
                let set = ObjectSet::non_background(self.background()?, self.ignore_index);
                match extra_excluded {
                    Some(id) => set.without(id),
                    None => set,
                }
            }
        })
    }

    /// A description of the object set for humans and JSON.
    pub fn describe(&self, extra_excluded: Option<u16>) -> String {
        match &self.object_classes {
            Some(ids) => format!(
                "classes {}",
                ids.iter().map(u16::to_string).collect::<Vec<_>>().join(",")
            ),
            None => {
                let mut out: Vec<String> = Vec::new();
                if let Ok(Some(b)) = self.background() {
                    out.push(format!("background {b}"));
                }
                if let Some(i) = self.ignore_index {
                    out.push(format!("ignore {i}"));
                }
                if let Some(p) = extra_excluded {
                    out.push(format!("pad {p}"));
                }
                out.dedup();
                if out.is_empty() {
                    "every class".into()
                } else {
                    format!("every class but {}", out.join(", "))
                }
            }
        }
    }
}

/// Output formats of the box statistics.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum StatsFormat {
    /// Aligned text table (percent, two decimals).
    Table,
    /// CSV `set,n,min,q1,median,q3,max,mean` at full precision.
    Csv,
    /// JSON at full precision.
    Json,
}

/// Whisker rule of the pgfplots export.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum WhiskersArg {
    /// Minimum and maximum (the paper's box plots).
    Minmax,
    /// Tukey: 1.5·IQR fences clipped to the data.
    Tukey,
}

impl From<WhiskersArg> for Whiskers {
    fn from(w: WhiskersArg) -> Self {
        match w {
            WhiskersArg::Minmax => Whiskers::MinMax,
            WhiskersArg::Tukey => Whiskers::Tukey,
        }
    }
}

/// Object occupancy of label masks: 100 × object pixels / all pixels.
///
/// Prints the box statistics over the masks (n, min, lower quartile, median,
/// upper quartile, max, mean; quartiles by linear interpolation, NumPy's
/// default). Object pixels are those of `--object-classes`, by default every
/// class but the background (and the ignore id).
#[derive(Debug, Args)]
#[command(
    after_help = "Examples:\n  affmetrics occupancy gt/\n  affmetrics occupancy gt/ --object-classes 1,2 --format json\n  affmetrics occupancy gt/ --per-image occ.csv --pgfplots occ_box.dat \\\n      --whiskers tukey"
)]
pub struct OccupancyArgs {
    /// Directory of label masks (`.png`, `.npy`; searched recursively).
    pub mask_dir: PathBuf,
    #[command(flatten)]
    pub objects: ObjectArgs,
    #[command(flatten)]
    pub input: InputArgs,
    /// What to print on stdout.
    #[arg(long, value_enum, default_value_t = StatsFormat::Table)]
    pub format: StatsFormat,
    /// Write `image,occupancy` per mask to FILE.
    #[arg(long, value_name = "FILE.csv")]
    pub per_image: Option<PathBuf>,
    /// Write the box statistics as a pgfplots table (`lw uw lq uq med`) to FILE.
    #[arg(long, value_name = "FILE")]
    pub pgfplots: Option<PathBuf>,
    /// Whiskers of the pgfplots table.
    #[arg(long, value_enum, default_value_t = WhiskersArg::Minmax)]
    pub whiskers: WhiskersArg,
    #[command(flatten)]
    pub run: RunArgs,
}

/// Renders named box statistics in `format`; `whiskers` decides the JSON
/// whisker values.
pub fn render_stats(
    rows: &[(String, BoxStats)],
    format: StatsFormat,
    whiskers: Whiskers,
    info: serde_json::Value,
) -> String {
    match format {
        StatsFormat::Table => affmetrics::report::occupancy_table(rows),
        StatsFormat::Csv => {
            let names: Vec<String> = rows.iter().map(|(n, _)| n.clone()).collect();
            let stats: Vec<Option<BoxStats>> = rows.iter().map(|(_, b)| Some(*b)).collect();
            affmetrics::rescale::batch::occupancy_summary_csv(&names, &stats)
        }
        StatsFormat::Json => affmetrics::report::occupancy_json(rows, whiskers, info),
    }
}

/// Masks (key, path) and their occupancies (`None`: a mask without pixels).
pub type MaskOccupancies = (Vec<(String, PathBuf)>, Vec<Option<f64>>);

/// The masks under `dir` (key, path; sorted by key) and the occupancy of
/// each (`None` for a mask without pixels), read in parallel.
pub fn mask_occupancies(
    dir: &std::path::Path,
    objects: &ObjectSet,
    input: &InputArgs,
    jobs: usize,
    quiet: bool,
) -> Result<MaskOccupancies, CliError> {
    input.check()?;
    let masks: Vec<(String, PathBuf)> = list_masks(dir, None, input.hidden)?.into_iter().collect();
    let bar = progress_bar(masks.len() as u64, quiet, "reading");
    let pool = thread_pool(jobs)?;
    let paths: Vec<&std::path::Path> = masks.iter().map(|(_, p)| p.as_path()).collect();
    let values = pool.install(|| {
        affmetrics::occupancy::occupancies_of_files(
            &paths,
            objects,
            input.max_pixels,
            &|| bar.inc(1),
            &check_interrupt,
        )
    });
    bar.finish_and_clear();
    Ok((masks, values?))
}

pub fn run(args: OccupancyArgs) -> Result<(), CliError> {
    let objects = args.objects.object_set(None)?;
    let mut out = OutputPlan::new(
        &[
            ("--per-image", &args.per_image),
            ("--pgfplots", &args.pgfplots),
        ],
        &[&args.mask_dir],
    )?;
    let (masks, values) = mask_occupancies(
        &args.mask_dir,
        &objects,
        &args.input,
        args.run.jobs,
        args.run.quiet,
    )?;

    let defined: Vec<f64> = values.iter().copied().flatten().collect();
    let stats = BoxStats::from_values(&defined).ok_or_else(|| {
        CliError::Data(anyhow::anyhow!(
            "{}: no mask has any pixels",
            args.mask_dir.display()
        ))
    })?;
    if let Some(p) = &args.per_image {
        let mut doc = CsvDoc::new(["image", "occupancy"]);
        for ((_, path), v) in masks.iter().zip(&values) {
            let key = key_of(&args.mask_dir, path, None)?;
            let ext = path.extension().and_then(|e| e.to_str()).unwrap_or("");
            let name = if ext.is_empty() {
                key
            } else {
                format!("{key}.{ext}")
            };
            doc.row([name, v.map(python_float).unwrap_or_default()]);
        }
        out.add(p, doc.finish().into_bytes())?;
    }
    let whiskers: Whiskers = args.whiskers.into();
    if let Some(p) = &args.pgfplots {
        out.add(p, pgfplots_table(&[stats], whiskers).into_bytes())?;
    }
    // Both files or neither; an output given as `-` takes stdout.
    out.finish(|| {
        let set = args.mask_dir.display().to_string();
        let info = json!({
            "mask_dir": args.mask_dir,
            "object_classes": args.objects.describe(None),
        });
        Some(render_stats(&[(set, stats)], args.format, whiskers, info))
    })?;
    Ok(())
}
