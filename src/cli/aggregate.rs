//! `affmetrics aggregate FILE…`: the dataset summary from saved per-image CSVs.

use std::collections::HashMap;
use std::path::{Path, PathBuf};

use clap::Args;

use affmetrics::per_image::{ImageScores, Layout, read_per_image_csv};
use affmetrics::report::RunInfo;
use affmetrics::run::AggregateConfig;
use affmetrics::summary::Accumulator;

use super::common::{
    AverageArgs, BootstrapArgs, ClassArgs, CliError, OutputPlan, SummaryOutputArgs, usage,
};
use super::groups::{GroupArgs, warn_few_groups};

/// Recompute the dataset summary from saved per-image CSV files.
///
/// Reads the tidy layout written by `score --per-image` and the legacy wide
/// layout of the paper's evaluator (`Image,TP0,FP0,…,FWB{S-1}`), detected from
/// the header; -1 cells in legacy files mean "not computed / undefined".
/// Several files are concatenated (an image appearing twice is an error). The
/// output is the same as `score` prints for the same data, bit for bit.
#[derive(Debug, Args)]
#[command(
    after_help = "Examples:\n  affmetrics aggregate m2f_chocb_per_image.csv --preset choc --format markdown\n  affmetrics aggregate shard1.csv shard2.csv --json summary.json\n  affmetrics aggregate per_image.csv --preset umd --worst 5"
)]
pub struct AggregateArgs {
    /// Per-image CSV files (either layout; all files must use the same classes).
    #[arg(required = true, value_name = "FILE")]
    pub files: Vec<PathBuf>,
    /// Class names/count (optional: long-layout files carry their names;
    /// legacy files are named class0, class1, … unless given).
    #[command(flatten)]
    pub classes: ClassArgs,
    #[command(flatten)]
    pub output: SummaryOutputArgs,
    #[command(flatten)]
    pub average: AverageArgs,
    #[command(flatten)]
    pub bootstrap: BootstrapArgs,
    #[command(flatten)]
    pub worst: super::worst::WorstArgs,
    #[command(flatten)]
    pub groups: GroupArgs,
    /// No notes on stderr.
    #[arg(long, short = 'q')]
    pub quiet: bool,
}

/// The per-image files read and merged, in the order given.
#[derive(Default)]
struct Merged {
    /// The merged counts (`None` without files).
    acc: Option<Accumulator>,
    /// The class names the files carry (legacy files carry none).
    names_from_file: Option<Vec<String>>,
    /// Every image's record, kept for the bootstrap and the worst list.
    images: Vec<ImageScores>,
    /// Each file's layout: `long` or `legacy`.
    layouts: Vec<&'static str>,
}

/// Reads every file and merges its counts, refusing an image found twice
/// and files that disagree on the classes or the measures.
fn read_and_merge(args: &AggregateArgs, keep_images: bool) -> Result<Merged, CliError> {
    let mut merged = Merged::default();
    let mut seen: HashMap<String, PathBuf> = HashMap::new();
    for file in &args.files {
        let table = read_per_image_csv(file)?;
        if table.boundary_columns && !args.quiet {
            eprintln!(
                "note: {}: the boundary columns (biou, bf, hd95, assd) are not aggregated: a per-image CSV holds each image's Boundary IoU ratio, not the band counts the dataset value sums; merge the runs' saved states (score --save-state) for exact boundary measures",
                file.display()
            );
        }
        for im in &table.images {
            if let Some(first) = seen.insert(im.key.clone(), file.clone()) {
                return Err(CliError::Data(anyhow::anyhow!(
                    "image {:?} appears twice: in {} and in {}",
                    im.key,
                    first.display(),
                    file.display()
                )));
            }
        }
        if let Some(names) = &table.class_names {
            match &merged.names_from_file {
                Some(prev) if prev != names => {
                    return Err(CliError::Data(anyhow::anyhow!(
                        "{}: classes {names:?} differ from {prev:?} in the earlier files",
                        file.display()
                    )));
                }
                _ => merged.names_from_file = Some(names.clone()),
            }
        }
        let mut part = Accumulator::new(table.classes, table.metrics);
        if args.average.over_images() && table.metrics.jaccard {
            part = part.with_image_means();
        }
        let part = table
            .accumulate_into(part)
            .map_err(|e| CliError::Data(anyhow::anyhow!("{}: {e}", file.display())))?;
        if keep_images {
            merged.images.extend(table.images.iter().cloned());
        }
        match &mut merged.acc {
            None => merged.acc = Some(part),
            Some(a) => merge_part(a, &part, file)?,
        }
        merged.layouts.push(match table.layout {
            Layout::Long => "long",
            Layout::Legacy => "legacy",
        });
    }
    Ok(merged)
}

/// Merges one file's counts into those of the earlier files.
fn merge_part(a: &mut Accumulator, part: &Accumulator, file: &Path) -> Result<(), CliError> {
    if a.confusion().classes() != part.confusion().classes() {
        return Err(CliError::Data(anyhow::anyhow!(
            "{}: {} classes, the earlier files have {}",
            file.display(),
            part.confusion().classes(),
            a.confusion().classes()
        )));
    }
    if a.metrics() != part.metrics() {
        return Err(CliError::Data(anyhow::anyhow!(
            "{}: holds {} but the earlier files hold {}",
            file.display(),
            describe(part.metrics()),
            describe(a.metrics())
        )));
    }
    a.merge(part)
        .map_err(|e| CliError::Data(anyhow::anyhow!("{}: {e}", file.display())))
}

pub fn run(args: AggregateArgs) -> Result<(), CliError> {
    args.worst.check()?;
    let mut inputs: Vec<&std::path::Path> = args.files.iter().map(PathBuf::as_path).collect();
    inputs.extend(args.classes.files());
    let out = OutputPlan::new(&[("--json", &args.output.json)], &inputs)?;

    let bootstrap = args.bootstrap.options()?;
    let resampling = args.groups.resampling()?;
    args.groups.require(bootstrap.is_some(), "--bootstrap N")?;
    let Merged {
        acc,
        names_from_file,
        images,
        layouts,
    } = read_and_merge(&args, bootstrap.is_some() || args.worst.worst.is_some())?;
    let acc = acc.ok_or_else(|| usage("no input files"))?;
    let n = acc.confusion().classes();
    let classes = args
        .classes
        .class_set_for_files(names_from_file, n, "the files")?;
    let metrics = acc.metrics();
    if !(args.quiet || metrics.jaccard && metrics.fwb) {
        eprintln!("note: the input holds {} only", describe(metrics));
    }
    if args.average.over_images() && !metrics.jaccard {
        return Err(CliError::Data(anyhow::anyhow!(
            "--average: the files hold no confusion counts (F-beta only), so there are no per-image J, P, R, Dice to average"
        )));
    }
    args.average.check_undefined_as(bootstrap.is_some())?;
    let mut summary = acc
        .finish(&classes)
        .with_undefined_as(args.average.undefined_as(), &classes);
    let mut extra = serde_json::Map::new();
    if let Some(opts) = &bootstrap {
        let b = affmetrics::stats::bootstrap_by(&images, &classes, metrics, opts, &resampling)?;
        warn_few_groups("", &b.unit, args.quiet);
        summary.attach_intervals(&b);
        extra.insert("bootstrap".to_string(), b.settings_json());
    }
    let worst = args.worst.collector(&classes, metrics)?.map(|mut w| {
        for im in &images {
            w.add(&im.key, im.counts.as_deref(), im.fwb.as_deref());
        }
        w
    });
    if let Some(w) = &worst {
        extra.insert("worst".to_string(), w.to_json());
    }
    let config = AggregateConfig::new(
        args.files.clone(),
        layouts.iter().map(|l| l.to_string()).collect(),
        &classes,
        metrics,
        args.average.undefined_as(),
    )
    .to_json();
    let info = RunInfo { config, extra };
    let mut output = args.output.clone();
    output.average = args.average.average();
    out.finish_summary(&summary, &output, &info, || {
        worst
            .as_ref()
            .map(|w| super::worst::worst_text(w, output.format))
            .unwrap_or_default()
    })
}

fn describe(m: affmetrics::summary::MetricSet) -> &'static str {
    match (m.jaccard, m.fwb) {
        (true, true) => "Jaccard-family and F-beta values",
        (true, false) => "Jaccard-family values (no F-beta)",
        (false, true) => "F-beta values (no Jaccard-family counts)",
        (false, false) => "no measures",
    }
}
