//! `affmetrics rescale`: zoom-in / zoom-out test sets of images and masks,
//! with the object occupancy of every set.

use std::path::{Path, PathBuf};

use clap::{ArgGroup, Args, ValueEnum};
use serde_json::json;

use affmetrics::io::write_atomic;
use affmetrics::occupancy::{BoxStats, Whiskers, pgfplots_table};
use affmetrics::rescale::batch::{
    self, BatchOptions, BatchOutcome, Item, ItemResult, Sources, Staging,
};
use affmetrics::rescale::{Factor, ImageOptions, Interpolation, MaskOptions, NearestConvention};

use super::common::{
    CliError, InputArgs, OutputPlan, RunArgs, check_inputs_exist, check_interrupt, overlap,
    progress_bar, resolved, thread_pool, usage,
};
use super::occupancy::{ObjectArgs, StatsFormat, WhiskersArg, render_stats};

/// Image resampling filters.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum InterpArg {
    /// Nearest neighbour.
    Nearest,
    /// Bilinear, pixel-centre aligned (OpenCV INTER_LINEAR).
    Bilinear,
    /// Box average (OpenCV INTER_AREA when shrinking): best for zoom-out.
    Area,
}

/// Nearest-neighbour conventions.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum NearestArg {
    /// Source = floor((dst + 0.5) / s) (PIL, scikit-image).
    #[value(alias = "center", alias = "pixel-centre", alias = "pixel-center")]
    Centre,
    /// Source = floor(dst / s) (OpenCV INTER_NEAREST).
    Opencv,
}

/// Rescale test sets: zoom-out (s < 1) or zoom-in (s > 1) at the same size.
///
/// The content is resized to round(W·s) × round(H·s), then centred on a W×H
/// canvas (zoom-out, padded with black / the pad label) or centre-cropped to
/// W×H (zoom-in). Masks use nearest neighbour only, so they never gain a class
/// id except the pad label. Files keep their relative paths, names and
/// formats (8/16-bit gray, palette PNG, RGB, NPY; JPEG is re-encoded at
/// --jpeg-quality, and copied byte for byte at s = 1). With masks, the output
/// also holds occupancy.csv (set,image,occupancy) and occupancy_summary.csv
/// (set,n,min,q1,median,q3,max,mean). Nothing appears in OUT until every file
/// is done.
#[derive(Debug, Args)]
#[command(group(ArgGroup::new("scale").required(true).args(["factor", "factors"])))]
#[command(
    after_help = "Examples:\n  affmetrics rescale --factor 0.5 --images rgb/ --masks gt/ --out umd_x0.5/\n  affmetrics rescale --factors 0.5,2/3,1,1.5,2 --images rgb/ --masks gt/ \\\n      --out umd_scales/\n  affmetrics rescale --factors 0.5,2/3 --masks gt/ --pad-label 255 \\\n      --out scales/ --pgfplots occ.dat"
)]
pub struct RescaleArgs {
    /// One factor (decimal or fraction, e.g. 0.5, 2/3): writes OUT/images, OUT/masks.
    #[arg(long, value_name = "F")]
    pub factor: Option<Factor>,
    /// Several factors: writes OUT/x<F>/images, OUT/x<F>/masks per factor
    /// (<F> rounded to 3 decimals: x0.5, x0.667, x1, x1.5, x2).
    #[arg(long, value_name = "F1,F2,…", value_delimiter = ',')]
    pub factors: Option<Vec<Factor>>,
    /// Directory of images (.png, .jpg, .jpeg; searched recursively).
    #[arg(long, value_name = "DIR")]
    pub images: Option<PathBuf>,
    /// Directory of label masks (.png, .npy; searched recursively).
    #[arg(long, value_name = "DIR")]
    pub masks: Option<PathBuf>,
    /// Output directory.
    #[arg(long, value_name = "DIR")]
    pub out: PathBuf,
    /// Suffix stripped from image stems before pairing (e.g. `_rgb`).
    #[arg(long, value_name = "SUFFIX")]
    pub image_suffix: Option<String>,
    /// Suffix stripped from mask stems before pairing (e.g. `_label`).
    #[arg(long, value_name = "SUFFIX")]
    pub mask_suffix: Option<String>,
    /// Rescale only the image/mask pairs found and report unpaired files.
    #[arg(long)]
    pub allow_missing: bool,
    /// Image filter.
    #[arg(long, value_enum, default_value_t = InterpArg::Bilinear)]
    pub interp: InterpArg,
    /// Nearest-neighbour convention (masks, and images with --interp nearest).
    #[arg(long, value_enum, default_value_t = NearestArg::Centre)]
    pub nearest_convention: NearestArg,
    /// Mask label of the padding when zooming out (default: the background id).
    #[arg(long, value_name = "ID")]
    pub pad_label: Option<u16>,
    #[command(flatten)]
    pub objects: ObjectArgs,
    #[command(flatten)]
    pub input: InputArgs,
    /// JPEG quality of rescaled JPEG images (1–100).
    #[arg(long, value_name = "Q", default_value_t = 95, value_parser = clap::value_parser!(u8).range(1..=100))]
    pub jpeg_quality: u8,
    /// Also write the occupancy box statistics (one row per set: original,
    /// then each factor) as a pgfplots table `lw uw lq uq med` to FILE.
    #[arg(long, value_name = "FILE")]
    pub pgfplots: Option<PathBuf>,
    /// Whiskers of the pgfplots table.
    #[arg(long, value_enum, default_value_t = WhiskersArg::Minmax)]
    pub whiskers: WhiskersArg,
    /// Write into OUT even if it is not empty (files of the same name are replaced).
    #[arg(long)]
    pub force: bool,
    /// Skip bad input files (and report them) instead of stopping.
    #[arg(long)]
    pub keep_going: bool,
    #[command(flatten)]
    pub run: RunArgs,
}

fn checked_factors(args: &RescaleArgs) -> Result<(Vec<Factor>, bool), CliError> {
    let (factors, per_dir) = match (&args.factor, &args.factors) {
        (Some(f), None) => (vec![*f], false),
        (None, Some(fs)) if !fs.is_empty() => (fs.clone(), true),
        _ => return Err(usage("give --factor F or --factors F1,F2,…")),
    };
    let mut names: Vec<(String, Factor)> = Vec::new();
    for &f in &factors {
        let name = f.set_name().ok_or_else(|| {
            usage(format!(
                "factor {f} is below 0.0005: too small to name its set"
            ))
        })?;
        if let Some((_, g)) = names.iter().find(|(n, _)| *n == name) {
            return Err(usage(if *g == f {
                format!("factor {f} is given twice")
            } else {
                format!("factors {g} and {f} both round to the set name {name}")
            }));
        }
        names.push((name, f));
    }
    Ok((factors, per_dir))
}

/// Checks the input directories, the output directory and `--pgfplots`.
/// Checks the arguments and plans the `--pgfplots` output (the folder
/// OUT is checked too, and committed on its own).
fn check_arguments(args: &RescaleArgs) -> Result<OutputPlan, CliError> {
    args.input.check()?;
    if args.images.is_none() && args.masks.is_none() {
        return Err(usage(
            "nothing to rescale: give --images DIR and/or --masks DIR",
        ));
    }
    let inputs: Vec<&Path> = [&args.images, &args.masks]
        .into_iter()
        .flatten()
        .map(PathBuf::as_path)
        .collect();
    check_inputs_exist(&inputs)?;
    for i in &inputs {
        if !i.is_dir() {
            return Err(usage(format!("{} is not a directory", i.display())));
        }
    }
    if let [a, b] = inputs[..] {
        if resolved(a) == resolved(b) {
            return Err(usage("--images and --masks are the same directory"));
        }
    }
    OutputPlan::check_folder(&args.out, &inputs, args.force)?;
    if args.pgfplots.is_some() && args.masks.is_none() {
        return Err(usage(
            "--pgfplots plots mask occupancy: it needs --masks DIR",
        ));
    }
    let plan = OutputPlan::new(&[("--pgfplots", &args.pgfplots)], &inputs)?;
    if let Some(p) = &args.pgfplots {
        check_pgfplots_outside(args, p)?;
    }
    Ok(plan)
}

/// `--pgfplots FILE` (neither an input, which the plan checks, nor)
/// inside OUT.
fn check_pgfplots_outside(args: &RescaleArgs, p: &Path) -> Result<(), CliError> {
    // Not inside OUT either: it could replace a file of the set itself.
    if overlap(&resolved(p), &args.out, &[resolved(&args.out)]).is_some() {
        return Err(usage(format!(
            "--pgfplots {} lies inside the output directory {}: write it elsewhere",
            p.display(),
            args.out.display()
        )));
    }
    Ok(())
}

impl From<NearestArg> for NearestConvention {
    fn from(arg: NearestArg) -> Self {
        match arg {
            NearestArg::Centre => NearestConvention::PixelCentre,
            NearestArg::Opencv => NearestConvention::OpenCv,
        }
    }
}

impl From<InterpArg> for Interpolation {
    fn from(arg: InterpArg) -> Self {
        match arg {
            InterpArg::Nearest => Interpolation::Nearest,
            InterpArg::Bilinear => Interpolation::Bilinear,
            InterpArg::Area => Interpolation::Area,
        }
    }
}

/// The library's batch options from the command line.
fn batch_options(
    args: &RescaleArgs,
    factors: Vec<Factor>,
    per_factor_dirs: bool,
) -> Result<BatchOptions, CliError> {
    let background = args.objects.background()?;
    let pad_label = args.pad_label.or(background).unwrap_or(0);
    Ok(BatchOptions {
        factors,
        per_factor_dirs,
        mask: MaskOptions {
            pad_label,
            nearest: args.nearest_convention.into(),
        },
        image: ImageOptions {
            interp: args.interp.into(),
            nearest: args.nearest_convention.into(),
        },
        jpeg_quality: args.jpeg_quality,
        objects: args.objects.object_set(Some(pad_label))?,
        max_pixels: args.input.max_pixels,
    })
}

/// The folders to read and how to pair their files.
fn sources(args: &RescaleArgs) -> Sources {
    Sources {
        images: args.images.clone(),
        masks: args.masks.clone(),
        image_suffix: args.image_suffix.clone(),
        mask_suffix: args.mask_suffix.clone(),
        allow_missing: args.allow_missing,
        hidden: args.input.hidden,
    }
}

/// Rescales every item into the staging folder; fails when no item
/// succeeded. Warns about the items skipped with `--keep-going`.
fn rescale_items(
    args: &RescaleArgs,
    items: &[Item],
    sources: &Sources,
    opts: &BatchOptions,
    staging: &Staging,
    pool: &rayon::ThreadPool,
) -> Result<BatchOutcome, CliError> {
    let bar = progress_bar(items.len() as u64, args.run.quiet, "rescaling");
    let outcome = pool.install(|| {
        batch::run(
            items,
            sources,
            opts,
            staging.path(),
            args.keep_going,
            &|| bar.inc(1),
            &check_interrupt,
        )
    });
    bar.finish_and_clear();
    let outcome = outcome?;
    if outcome.results.is_empty() {
        let first = outcome.failures.first().map(|(_, e)| format!(": {e:#}"));
        return Err(CliError::Data(anyhow::anyhow!(
            "every input file failed, nothing written{}",
            first.unwrap_or_default()
        )));
    }
    if !outcome.failures.is_empty() {
        eprintln!(
            "warning: skipped {} bad item(s) (--keep-going):",
            outcome.failures.len()
        );
        for (_, e) in &outcome.failures {
            eprintln!("  {e}");
        }
    }
    Ok(outcome)
}

/// The pgfplots table of the sets' occupancy box statistics.
fn pgfplots_text(rows: &[(String, BoxStats)], whiskers: Whiskers) -> String {
    let sets: Vec<BoxStats> = rows.iter().map(|(_, b)| *b).collect();
    pgfplots_table(&sets, whiskers)
}

/// The occupancy of every set: the per-image results and box statistics.
struct Occupancy<'a> {
    names: &'a [String],
    results: &'a [ItemResult],
    stats: &'a [Option<BoxStats>],
    /// The sets that have statistics, with their names.
    rows: Vec<(String, BoxStats)>,
}

/// Writes the occupancy files into the staging folder (with masks) and
/// makes the `--pgfplots` file ready (written, synced) before the set is
/// committed, so a full disk fails the run with nothing committed.
fn stage_occupancy(
    args: &RescaleArgs,
    staging: &Staging,
    occupancy: &Occupancy,
    whiskers: Whiskers,
    out: &mut OutputPlan,
) -> Result<(), CliError> {
    if args.masks.is_some() {
        let files = [
            (
                "occupancy.csv",
                batch::occupancy_csv(occupancy.names, occupancy.results),
            ),
            (
                "occupancy_summary.csv",
                batch::occupancy_summary_csv(occupancy.names, occupancy.stats),
            ),
        ];
        for (name, text) in files {
            write_atomic(&staging.path().join(name), text.as_bytes())?;
        }
    }
    check_interrupt()?;
    // `--pgfplots -`: printed in place of the table, after the commit.
    if let Some(p) = &args.pgfplots {
        out.add(p, pgfplots_text(&occupancy.rows, whiskers).into_bytes())?;
    }
    out.prepare()
}

pub fn run(args: RescaleArgs) -> Result<(), CliError> {
    let (factors, per_factor_dirs) = checked_factors(&args)?;
    let mut out = check_arguments(&args)?;
    let opts = batch_options(&args, factors, per_factor_dirs)?;
    let sources = sources(&args);
    let listing = batch::list_items(&sources)?;
    let (ui, um) = (listing.unpaired_images.len(), listing.unpaired_masks.len());
    if (ui > 0 || um > 0) && !args.run.quiet {
        eprintln!(
            "warning: skipped {ui} unpaired image(s) and {um} unpaired mask(s) (--allow-missing)"
        );
    }

    let pool = thread_pool(args.run.jobs)?;
    let staging = Staging::new(&args.out)?;
    let outcome = match rescale_items(&args, &listing.items, &sources, &opts, &staging, &pool) {
        Ok(o) => o,
        Err(e) => {
            staging.abandon();
            return Err(e);
        }
    };
    let names = opts.set_names();
    let stats = batch::occupancy_stats(&names, &outcome.results);
    let whiskers: Whiskers = args.whiskers.into();
    let occupancy = Occupancy {
        names: &names,
        results: &outcome.results,
        stats: &stats,
        rows: names
            .iter()
            .zip(&stats)
            .filter_map(|(n, b)| b.map(|b| (n.clone(), b)))
            .collect(),
    };
    if let Err(e) = stage_occupancy(&args, &staging, &occupancy, whiskers, &mut out) {
        staging.abandon();
        return Err(e);
    }
    let written = staging.commit()?;
    let committed = out.commit()?;
    if !args.run.quiet {
        eprintln!(
            "wrote {written} file(s) for {} item(s) and {} factor(s) into {}",
            outcome.results.len(),
            opts.factors.len(),
            args.out.display()
        );
    }
    committed.print(|| {
        (!occupancy.rows.is_empty())
            .then(|| render_stats(&occupancy.rows, StatsFormat::Table, whiskers, json!({})))
    })?;
    Ok(())
}
