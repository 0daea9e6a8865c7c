//! `affmetrics overlay PRED_DIR GT_DIR --out DIR`: one TP/FP/FN picture per
//! image pair, written into a staging folder and committed at once.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use clap::{Args, ValueEnum};
use rayon::prelude::*;

use affmetrics::dataset::Pair;
use affmetrics::overlay::{OverlayOptions, Picture, overlay_pair};
use affmetrics::rescale::batch::{Staging, list_images};
use affmetrics::summary::MetricSet;
use affmetrics::{
    ClassSet, EvalOptions, Evaluator, Metric, WorstImages, evaluate::EvalScratch, worst::WorstImage,
};

use super::common::PairArgs;
use super::common::{
    ClassArgs, CliError, InputArgs, RunArgs, check_interrupt, progress_bar, resolved, thread_pool,
    usage,
};
use super::labels::LabelArgs;

/// Pairs drawn per parallel batch (memory: one picture per thread at a time).
const BATCH: usize = 64;

/// The measure `--only-worst` ranks by.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum RankBy {
    /// Per-image Jaccard index (IoU).
    #[value(alias = "iou", alias = "j")]
    Jaccard,
    /// Per-image weighted F-beta.
    #[value(alias = "fbeta", alias = "wfb")]
    Fwb,
}

/// Draw TP/FP/FN overlays: one PNG per image pair, OUT/<key>.png.
///
/// Each pixel of the chosen classes is coloured by what it counts as:
/// blue TP, vermillion FP, yellow FN, reddish purple annotated as one chosen
/// class and predicted as another (an FN and an FP), light grey ignored;
/// every other pixel shows the image in dark grey (or, without --images,
/// the annotation in shades of grey), white on annotation boundaries. A
/// legend strip below gives the image's IoU per chosen class. Images are
/// matched to the masks by key (.png, .jpg, .jpeg). OUT must be new or
/// empty (--force writes into it); nothing appears in it until every
/// picture is drawn.
#[derive(Debug, Args)]
#[command(
    after_help = "Examples:\n  affmetrics overlay preds/ gt/ --preset umd --out overlays/\n  affmetrics overlay preds/ gt/ --images rgb/ --preset umd \\\n      --out worst/ --only-worst 20 --by jaccard --class grasp\n  affmetrics overlay preds/ gt/ --preset umd --out panels/ --side-by-side"
)]
pub struct OverlayArgs {
    /// Directory of predicted masks (searched recursively).
    pub pred_dir: PathBuf,
    /// Directory of annotation masks (searched recursively).
    pub gt_dir: PathBuf,
    /// Directory of RGB (or gray) images, matched by key; without it the
    /// annotation is drawn under the errors.
    #[arg(long, value_name = "DIR")]
    pub images: Option<PathBuf>,
    /// Output directory.
    #[arg(long, value_name = "DIR")]
    pub out: PathBuf,
    #[command(flatten)]
    pub classes: ClassArgs,
    #[command(flatten)]
    pub labels: LabelArgs,
    /// The classes whose errors are drawn, by name or id (default: every
    /// class but the background).
    #[arg(long = "class", value_name = "NAME", value_delimiter = ',')]
    pub class: Vec<String>,
    /// Draw only the N worst images (by --by; of the one --class given, or
    /// overall), named by rank so that they list worst first
    /// (`OUT/001_<key>.png`, `/` in a key as `__`), with `OUT/worst.csv`
    /// (rank, key, measure, value, file).
    #[arg(long, value_name = "N")]
    pub only_worst: Option<usize>,
    /// The measure --only-worst ranks by.
    #[arg(long, value_enum, default_value_t = RankBy::Jaccard, requires = "only_worst")]
    pub by: RankBy,
    /// Annotation | prediction | errors panels side by side.
    #[arg(long)]
    pub side_by_side: bool,
    #[command(flatten)]
    pub pairing: PairArgs,
    /// Suffix stripped from image file stems before matching (e.g. `_rgb`).
    #[arg(long, value_name = "SUFFIX")]
    pub image_suffix: Option<String>,
    /// Write into OUT even if it is not empty (files of the same name are replaced).
    #[arg(long)]
    pub force: bool,
    #[command(flatten)]
    pub input: InputArgs,
    #[command(flatten)]
    pub run: RunArgs,
}

/// The class ids named by `--class` (names or ids), or every class but the
/// background.
pub fn chosen_classes(names: &[String], classes: &ClassSet) -> Result<Vec<usize>, CliError> {
    if names.is_empty() {
        return Ok(classes.foreground().collect());
    }
    let mut out = Vec::new();
    for n in names {
        let n = n.trim();
        let id = classes
            .names()
            .iter()
            .position(|c| c == n)
            .or_else(|| n.parse::<usize>().ok().filter(|&i| i < classes.len()))
            .ok_or_else(|| {
                usage(format!(
                    "--class {n:?} is not one of the classes [{}]",
                    classes.names().join(", ")
                ))
            })?;
        if !out.contains(&id) {
            out.push(id);
        }
    }
    Ok(out)
}

/// The image of every pair, by key (an error naming the key when one is missing).
pub fn images_of(
    pairs: &[Pair],
    dir: &Path,
    suffix: Option<&str>,
    hidden: bool,
) -> Result<BTreeMap<String, PathBuf>, CliError> {
    let mut all = list_images(dir, suffix, hidden)?;
    let mut out = BTreeMap::new();
    for p in pairs {
        let image = all.remove(&p.key).ok_or_else(|| {
            CliError::Data(anyhow::anyhow!(
                "{}: no image for the pair {:?} (looked for {}.png, .jpg or .jpeg; \
                 --image-suffix strips a suffix such as _rgb)",
                dir.display(),
                p.key,
                dir.join(&p.key).display()
            ))
        })?;
        out.insert(p.key.clone(), image);
    }
    Ok(out)
}

/// The evaluator behind overlays: the Jaccard family (the counts), and
/// F-beta when `fwb`, with the run's label conventions (so the colours
/// are those of the ids `score` counts).
pub fn overlay_evaluator(
    classes: &ClassSet,
    fwb: bool,
    max_pixels: u64,
    labels: affmetrics::LabelMapping,
) -> Evaluator {
    Evaluator::new(EvalOptions {
        metrics: MetricSet { jaccard: true, fwb },
        max_pixels,
        labels,
        ..EvalOptions::new(classes.clone())
    })
}

/// Draws the overlay of every pair on the current rayon pool (with its
/// image from `images`, when given) and hands each picture to `then`;
/// results come back in the order of `pairs`.
pub fn draw_each<T: Send>(
    pairs: &[Pair],
    images: Option<&BTreeMap<String, PathBuf>>,
    evaluator: &Evaluator,
    opts: &OverlayOptions,
    then: impl Fn(&Pair, Picture) -> affmetrics::Result<T> + Sync,
) -> affmetrics::Result<Vec<T>> {
    let max_pixels = evaluator.options().max_pixels;
    pairs
        .par_iter()
        .map_init(
            || EvalScratch::with_max_pixels(max_pixels),
            |scratch, pair| {
                let image = images.and_then(|m| m.get(&pair.key)).map(PathBuf::as_path);
                let (picture, _) = overlay_pair(pair, image, evaluator, opts, scratch)?;
                then(pair, picture)
            },
        )
        .collect()
}

/// `--only-worst N`: N within the limit, and at most one `--class`.
fn check_only_worst(args: &OverlayArgs) -> Result<(), CliError> {
    let Some(n) = args.only_worst else {
        return Ok(());
    };
    if !(1..=super::worst::MAX_WORST).contains(&n) {
        return Err(usage(format!(
            "--only-worst {n}: give a number of images between 1 and {}",
            super::worst::MAX_WORST
        )));
    }
    if args.class.len() > 1 {
        return Err(usage(
            "--only-worst ranks one class (or, without --class, the mean over the classes): give at most one --class",
        ));
    }
    Ok(())
}

/// The overlays to draw and how.
struct Drawing<'a> {
    pairs: &'a [Pair],
    images: Option<&'a BTreeMap<String, PathBuf>>,
    evaluator: &'a Evaluator,
    opts: &'a OverlayOptions,
    /// With `--only-worst`: the ranked list, and what it ranks by.
    ranked: Option<&'a (Vec<WorstImage>, String)>,
}

impl Drawing<'_> {
    /// The file name of the overlay of image `key`.
    fn file_of(&self, key: &str) -> String {
        match self.ranked {
            Some((list, _)) => ranked_name(list, key),
            None => format!("{key}.png"),
        }
    }

    /// Draws every overlay into `dir` in batches, stopping when
    /// interrupted; `done` is called after each picture is written.
    fn draw_into(&self, dir: &Path, done: &(dyn Fn() + Sync)) -> affmetrics::Result<()> {
        for batch in self.pairs.chunks(BATCH) {
            check_interrupt()?;
            draw_each(
                batch,
                self.images,
                self.evaluator,
                self.opts,
                |pair, picture| {
                    let target = dir.join(self.file_of(&pair.key));
                    let png = picture
                        .to_png()
                        .map_err(|e| affmetrics::Error::io(&target, e))?;
                    affmetrics::io::write_in_temporary(|| {
                        if let Some(dir) = target.parent() {
                            std::fs::create_dir_all(dir)
                                .map_err(|e| affmetrics::Error::io(dir, e))?;
                        }
                        affmetrics::io::write_atomic(&target, &png)
                    })?;
                    done();
                    Ok(())
                },
            )?;
        }
        Ok(())
    }

    /// With `--only-worst`, writes the index of the ranked pictures into `dir`.
    fn write_index(&self, dir: &Path) -> affmetrics::Result<()> {
        match self.ranked {
            Some((list, what)) => {
                let index = dir.join(WORST_INDEX);
                let csv = worst_index_csv(list, what, &|key| self.file_of(key));
                affmetrics::io::write_in_temporary(|| {
                    affmetrics::io::write_atomic(&index, csv.as_bytes())
                })
            }
            None => Ok(()),
        }
    }
}

pub fn run(args: OverlayArgs) -> Result<(), CliError> {
    let conventions = args.classes.named_conventions(
        "overlays are drawn as each pair is read, with the colours and the --class choice of classes known up front",
    )?;
    let classes = conventions.classes.clone();
    args.input.check()?;
    let chosen = chosen_classes(&args.class, &classes)?;
    check_only_worst(&args)?;
    let mut inputs: Vec<&Path> = vec![&args.pred_dir, &args.gt_dir];
    inputs.extend(args.images.as_deref());
    inputs.extend(args.classes.files().chain(args.labels.files()));
    super::common::check_inputs_exist(&inputs)?;
    super::output::OutputPlan::check_folder(&args.out, &inputs, args.force)?;

    let pairing = affmetrics::pair_directories(
        &args.pred_dir,
        &args.gt_dir,
        &args.pairing.options(args.input.hidden),
    )?;
    let evaluator = overlay_evaluator(
        &classes,
        args.only_worst.is_some() && args.by == RankBy::Fwb,
        args.input.max_pixels,
        args.labels.mapping(&conventions)?.0,
    );
    let pool = thread_pool(args.run.jobs)?;
    let mut pairs = pairing.pairs.clone();
    // With --only-worst: the ranked list, and each pair's file name.
    let mut ranked: Option<(Vec<WorstImage>, String)> = None;
    if let Some(n) = args.only_worst {
        let (list, what) = pool.install(|| worst_list(&evaluator, &pairs, n, &chosen, &args))?;
        let keys: Vec<&str> = list.iter().map(|w| w.key.as_str()).collect();
        pairs.retain(|p| keys.contains(&p.key.as_str()));
        ranked = Some((list, what));
    }
    let images = match &args.images {
        Some(dir) => Some(images_of(
            &pairs,
            dir,
            args.image_suffix.as_deref(),
            args.input.hidden,
        )?),
        None => None,
    };
    let opts = OverlayOptions {
        classes,
        chosen,
        side_by_side: args.side_by_side,
    };
    let drawing = Drawing {
        pairs: &pairs,
        images: images.as_ref(),
        evaluator: &evaluator,
        opts: &opts,
        ranked: ranked.as_ref(),
    };
    let staging = Staging::new(&args.out)?;
    let bar = progress_bar(pairs.len() as u64, args.run.quiet, "drawing");
    let result = pool.install(|| drawing.draw_into(staging.path(), &|| bar.inc(1)));
    bar.finish_and_clear();
    let result = result.and_then(|()| drawing.write_index(staging.path()));
    if let Err(e) = result.and_then(|()| check_interrupt()) {
        staging.abandon();
        return Err(e.into());
    }
    let written = staging.commit()?;
    if !args.run.quiet {
        eprintln!(
            "wrote {written} overlay(s) into {}",
            resolved(&args.out).display()
        );
    }
    Ok(())
}

/// The index `overlay --only-worst` writes beside the pictures.
const WORST_INDEX: &str = "worst.csv";

/// `--only-worst`'s file name of `key`: its rank, zero-padded so that the
/// names sort as the ranks (`001_…`, at least three digits), then the key
/// with `/` as `__` (the pictures sit side by side, worst first).
fn ranked_name(list: &[WorstImage], key: &str) -> String {
    let width = list.len().to_string().len().max(3);
    let rank = list.iter().position(|w| w.key == key).map_or(0, |i| i + 1);
    format!("{rank:0width$}_{}.png", key.replace('/', "__"))
}

/// `rank,key,ranked_by,value,file`: which picture is which image, and why.
fn worst_index_csv(list: &[WorstImage], what: &str, file_of: &dyn Fn(&str) -> String) -> String {
    let mut doc =
        affmetrics::report::CsvDoc::new(vec!["rank", "key", "ranked_by", "value", "file"]);
    for (i, w) in list.iter().enumerate() {
        doc.row([
            (i + 1).to_string(),
            w.key.clone(),
            what.to_string(),
            affmetrics::report::csv_cell_of(Some(w.value)),
            file_of(&w.key),
        ]);
    }
    doc.finish()
}

/// The `n` worst pairs by `--by` (of the one `--class`, or overall), worst
/// first, and what ranked them (`grasp jaccard`, `mean jaccard`).
fn worst_list(
    evaluator: &Evaluator,
    pairs: &[Pair],
    n: usize,
    chosen: &[usize],
    args: &OverlayArgs,
) -> Result<(Vec<WorstImage>, String), CliError> {
    let classes = &evaluator.options().classes;
    let mut worst = WorstImages::new(classes, evaluator.options().metrics, n);
    evaluator.run(pairs, &|| {}, |rec| {
        check_interrupt()?;
        worst.add(&rec.key, rec.counts.as_deref(), rec.fwb_values().as_deref());
        Ok(())
    })?;
    let metric = match args.by {
        RankBy::Jaccard => Metric::Jaccard,
        RankBy::Fwb => Metric::Fwb,
    };
    let target = (!args.class.is_empty()).then(|| chosen[0]);
    let list = worst
        .lists(metric)
        .into_iter()
        .find(|l| l.class == target)
        .ok_or_else(|| {
            usage(format!(
                "--only-worst ranks the non-background classes; {} is the background",
                target.map_or("", |c| classes.name(c))
            ))
        })?;
    let what = format!(
        "{} {}",
        target.map_or("mean", |c| classes.name(c)),
        metric.name()
    );
    Ok((list.images, what))
}
