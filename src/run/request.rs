//! A folder run as its front doors receive it ([`RunRequest`]): every
//! option of `affmetrics score` (and of Python's `score()`), checked and
//! combined into a [`FolderRun`] by one set of rules, so that a setting the
//! command refuses is refused in Python too, with the option spelled as
//! each front door spells it ([`Spelling`]).

use std::path::{Path, PathBuf};

use crate::classes::ClassSet;
use crate::dataset::{PairOptions, Shard};
use crate::evaluate::EvalOptions;
use crate::labels::{LabelConfig, LabelMapping};
use crate::metrics::{
    BfTolerance, BoundaryParams, BoundaryWidth, ConfusionMatrix, FbetaParams, Normalize,
};
use crate::occupancy::ObjectSet;
use crate::report::Average;
use crate::stats::{BinEdges, BootstrapOptions, GroupBy, Resampling};
use crate::summary::{MetricSet, UndefinedAs};
use crate::worst::WorstImages;

use super::FolderRun;

/// The most images a worst list may hold.
pub const MAX_WORST: usize = 100_000;

/// How a front door spells its options in messages.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Spelling {
    /// Command-line flags: `--max-pixels 0`.
    Flags,
    /// Python keywords: `max_pixels=0`.
    Keywords,
}

impl Spelling {
    /// The option `name` (snake_case): `--name-with-dashes` or `name`.
    pub fn option(self, name: &str) -> String {
        match self {
            Spelling::Flags => format!("--{}", name.replace('_', "-")),
            Spelling::Keywords => name.to_string(),
        }
    }

    /// The option `name` set to `value`: `--name value` or `name=value`
    /// (`text`: a string value, quoted in Python).
    pub fn setting(self, name: &str, value: &str, text: bool) -> String {
        match (self, text) {
            (Spelling::Flags, _) => format!("{} {value}", self.option(name)),
            (Spelling::Keywords, true) => format!("{name}={value:?}"),
            (Spelling::Keywords, false) => format!("{name}={value}"),
        }
    }
}

impl Spelling {
    /// The option `name` set to one of the strings `values`:
    /// `--name a|b` or `name="a"|"b"`.
    pub fn choices(self, name: &str, values: &[&str]) -> String {
        match self {
            Spelling::Flags => format!("{} {}", self.option(name), values.join("|")),
            Spelling::Keywords => {
                let quoted: Vec<String> = values.iter().map(|v| format!("{v:?}")).collect();
                format!("{name}={}", quoted.join("|"))
            }
        }
    }
}

/// A setting that does not fit (a usage error of the command line, a
/// `ValueError` in Python); [`OptionError::message`] spells it.
#[derive(Debug, Clone, PartialEq)]
pub enum OptionError {
    /// `max_pixels` is 0: every mask would be refused.
    MaxPixelsZero,
    /// An average over images without the confusion counts.
    ImageAverageNeedsJaccard,
    /// A confusion matrix without the confusion counts.
    ConfusionNeedsJaccard,
    /// `undefined_as` zero beside a bootstrap.
    UndefinedAsZeroWithBootstrap,
    /// `undefined_as` zero beside an average over images.
    UndefinedAsZeroWithImageAverage,
    /// `group_by` without a bootstrap.
    GroupByWithoutBootstrap(String),
    /// An object class that is not a class id.
    ObjectClassNotAClass(u16),
    /// A bins CSV without bins.
    BinsCsvWithoutBins,
    /// A worst-list length out of range.
    WorstOutOfRange(usize),
    /// A worst list without a measure to rank by.
    WorstNeedsMeasure,
    /// A boundary setting without the boundary measures.
    BoundaryWithoutMetric,
    /// Both band widths given.
    BoundaryTwoWidths,
    /// Another bad boundary setting: the option, and what is wrong.
    Boundary(&'static str, String),
    /// A value refused: the option, and what is wrong with its value.
    Refused(&'static str, String),
    /// A confusion file that is neither `.csv` nor `.json`.
    ConfusionForm(PathBuf),
}

impl OptionError {
    /// The message, with the options spelled as `s` spells them.
    pub fn message(&self, s: Spelling) -> String {
        let o = |n: &str| s.option(n);
        match self {
            Self::MaxPixelsZero => format!("{} must be at least 1", o("max_pixels")),
            Self::ImageAverageNeedsJaccard => format!(
                "{} averages the per-image J, P, R and Dice: add jaccard to {} (F-beta is a mean over images already)",
                s.choices("average", &["images", "both"]),
                o("metrics")
            ),
            Self::ConfusionNeedsJaccard => format!(
                "{} needs the confusion counts: add jaccard to {}",
                o("confusion"),
                o("metrics")
            ),
            Self::UndefinedAsZeroWithBootstrap => format!(
                "{}: the bootstrap intervals are of the means that leave undefined values out; drop {} or {}",
                s.setting("undefined_as", "zero", true),
                o("bootstrap"),
                o("undefined_as")
            ),
            Self::UndefinedAsZeroWithImageAverage => format!(
                "{} applies to the dataset averages; {} would mix the two conventions",
                s.setting("undefined_as", "zero", true),
                s.choices("average", &["images", "both"])
            ),
            Self::GroupByWithoutBootstrap(spec) => format!(
                "{} changes only what is resampled: add {}",
                s.setting("group_by", spec, true),
                s.setting("bootstrap", "N", false)
            ),
            Self::ObjectClassNotAClass(id) => {
                format!("{}: {id} is not a class id", o("object_classes"))
            }
            Self::BinsCsvWithoutBins => format!(
                "{} writes the per-bin values: give {} too",
                o("bins_csv"),
                o("occupancy_bins")
            ),
            Self::WorstOutOfRange(k) => format!(
                "{}: give a number of images between 1 and {MAX_WORST}",
                s.setting("worst", &k.to_string(), false)
            ),
            Self::WorstNeedsMeasure => format!(
                "{} ranks images by IoU or F-beta: it needs {} jaccard, fwb or all",
                o("worst"),
                o("metrics")
            ),
            Self::BoundaryWithoutMetric => format!(
                "{}, {}, {} and {} set the boundary measures: add boundary to {}",
                o("boundary_ratio"),
                o("boundary_px"),
                o("spacing"),
                o("bf_tolerance"),
                o("metrics")
            ),
            Self::BoundaryTwoWidths => format!(
                "{} and {} both set Boundary IoU's band width: give one",
                o("boundary_ratio"),
                o("boundary_px")
            ),
            Self::Boundary(name, what) => format!("{} {what}", o(name)),
            Self::Refused(name, what) => format!("{}: {what}", o(name)),
            Self::ConfusionForm(p) => format!(
                "{}: name a .csv or .json file",
                s.setting("confusion", &p.display().to_string(), true)
            ),
        }
    }
}

/// The boundary settings as given (`asked`: `boundary` is among the
/// measures); [`BoundaryRequest::params`] checks them.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct BoundaryRequest {
    /// Whether the boundary measures are asked for.
    pub asked: bool,
    /// Boundary IoU's band as a fraction of the diagonal.
    pub ratio: Option<f64>,
    /// Boundary IoU's band in pixels.
    pub px: Option<u32>,
    /// The pixel size (row height, column width).
    pub spacing: Option<Vec<f64>>,
    /// The boundary F-score's tolerance: a fraction below 1, else pixels.
    pub bf_tolerance: Option<f64>,
}

impl BoundaryRequest {
    /// The settings of the boundary measures when asked for (the paper's
    /// band ratio 0.02 unless set, distances in pixels unless `spacing`),
    /// or the setting that does not fit (also a setting given without
    /// `boundary`).
    pub fn params(&self) -> Result<Option<BoundaryParams>, OptionError> {
        self.params_for(false)
    }

    /// [`BoundaryRequest::params`], narrowed to Boundary IoU alone when
    /// `iou_only` (`--metrics boundary-iou`): a pixel spacing or a boundary
    /// F tolerance, which only the measures left out read, is refused then.
    pub fn params_for(&self, iou_only: bool) -> Result<Option<BoundaryParams>, OptionError> {
        if iou_only && self.asked {
            let unused = "sets HD95, ASSD or the boundary F, which Boundary IoU alone does not compute: ask for all the boundary measures";
            if self.spacing.is_some() {
                return Err(OptionError::Boundary("spacing", unused.into()));
            }
            if self.bf_tolerance.is_some() {
                return Err(OptionError::Boundary("bf_tolerance", unused.into()));
            }
        }
        let set = self.ratio.is_some() || self.px.is_some();
        if !self.asked && (set || self.spacing.is_some() || self.bf_tolerance.is_some()) {
            return Err(OptionError::BoundaryWithoutMetric);
        }
        let bad = |name, what: String| Err(OptionError::Boundary(name, what));
        let bf_tolerance = match self.bf_tolerance {
            None => BfTolerance::default(),
            Some(t) if t > 0.0 && t < 1.0 => BfTolerance::Fraction(t),
            Some(t) if t >= 1.0 && t <= f64::from(u32::MAX) && t.fract() == 0.0 => {
                BfTolerance::Pixels(t as u32)
            }
            Some(t) => {
                return bad(
                    "bf_tolerance",
                    format!(
                        "must be a fraction of the diagonal in (0, 1) or a whole number of pixels, not {t}"
                    ),
                );
            }
        };
        let spacing = match self.spacing.as_deref() {
            None => None,
            Some(&[sy, sx])
                if [sy, sx]
                    .iter()
                    .all(|v| v.is_finite() && *v > 0.0 && *v <= 1e100) =>
            {
                Some([sy, sx])
            }
            Some(s) => {
                return bad(
                    "spacing",
                    format!(
                        "takes two positive numbers SY,SX (row height, column width), not {s:?}"
                    ),
                );
            }
        };
        let width = match (self.ratio, self.px) {
            (Some(_), Some(_)) => return Err(OptionError::BoundaryTwoWidths),
            (Some(r), _) if !(r.is_finite() && r > 0.0 && r <= 1.0) => {
                return bad(
                    "boundary_ratio",
                    format!("must be a fraction of the diagonal in (0, 1], not {r}"),
                );
            }
            (Some(r), _) => BoundaryWidth::Ratio(r),
            (None, Some(0)) => return bad("boundary_px", "must be at least 1".into()),
            (None, Some(d)) => BoundaryWidth::Pixels(d),
            (None, None) => BoundaryWidth::default(),
        };
        Ok(self.asked.then_some(BoundaryParams {
            width,
            spacing,
            bf_tolerance,
            iou_only,
        }))
    }
}

/// The two forms of a written confusion matrix, by the file's extension.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ConfusionForm {
    /// `.csv`.
    Csv,
    /// `.json` (pretty, with a final newline).
    Json,
}

impl ConfusionForm {
    /// The form of `path` by its extension (`.csv` or `.json`, any case).
    pub fn of_path(path: &Path) -> Result<Self, OptionError> {
        match path
            .extension()
            .and_then(|e| e.to_str())
            .map(str::to_ascii_lowercase)
            .as_deref()
        {
            Some("csv") => Ok(Self::Csv),
            Some("json") => Ok(Self::Json),
            _ => Err(OptionError::ConfusionForm(path.to_path_buf())),
        }
    }

    /// The document of `m` in this form.
    pub fn render(self, m: &ConfusionMatrix, classes: &ClassSet, how: Normalize) -> String {
        match self {
            Self::Csv => crate::report::confusion_csv(m, classes, how),
            Self::Json => {
                let doc = crate::report::confusion_json(m, classes, how);
                let mut t = serde_json::to_string_pretty(&doc)
                    .unwrap_or_else(|e| format!("{{\"error\": {:?}}}", e.to_string()));
                t.push('\n');
                t
            }
        }
    }
}

/// A `score` run as a front door receives it, every value typed but not yet
/// checked against the others: [`RunRequest::folder_run`] checks and
/// combines them as `affmetrics score` does. [`RunRequest::new`] gives
/// `score`'s defaults.
#[derive(Debug, Clone)]
pub struct RunRequest {
    /// The prediction folder.
    pub pred_dir: PathBuf,
    /// The annotation folder.
    pub gt_dir: PathBuf,
    /// The classes (with their background, ignore id and mean classes).
    pub classes: ClassSet,
    /// How files pair.
    pub pairing: PairOptions,
    /// The measures.
    pub metrics: MetricSet,
    /// The weighted F-beta parameters.
    pub fbeta: FbetaParams,
    /// The boundary settings.
    pub boundary: BoundaryRequest,
    /// Of the boundary measures, compute Boundary IoU alone
    /// (`--metrics boundary-iou`; see [`BoundaryRequest::params_for`]).
    pub boundary_iou_only: bool,
    /// The pixel limit of one mask.
    pub max_pixels: u64,
    /// The label conventions, resolved, and what the config records of them.
    pub labels: (LabelMapping, Option<LabelConfig>),
    /// Which averages are reported.
    pub average: Average,
    /// How undefined precision and recall enter the dataset means.
    pub undefined_as: UndefinedAs,
    /// Whether the confusion matrix is written.
    pub confusion: bool,
    /// Whether the mergeable state is written.
    pub save_state: bool,
    /// Score only this shard.
    pub shard: Option<Shard>,
    /// Bootstrap intervals.
    pub bootstrap: Option<BootstrapOptions>,
    /// Resample whole groups of keys.
    pub group_by: Option<GroupBy>,
    /// The occupancy bin edges.
    pub occupancy_bins: Option<BinEdges>,
    /// The object classes of occupancy (default: all but the background
    /// and the ignore id).
    pub object_classes: Option<Vec<u16>>,
    /// Whether the per-bin values are written.
    pub bins_csv: bool,
    /// The length of the worst lists.
    pub worst: Option<usize>,
    /// Infer the classes from the ids seen (`classes` then holds the
    /// fewest a run starts from; see [`EvalOptions::infer_classes`]).
    pub infer_classes: bool,
}

impl RunRequest {
    /// `score`'s defaults for two folders and `classes`.
    pub fn new(pred_dir: impl AsRef<Path>, gt_dir: impl AsRef<Path>, classes: ClassSet) -> Self {
        Self {
            pred_dir: pred_dir.as_ref().to_path_buf(),
            gt_dir: gt_dir.as_ref().to_path_buf(),
            classes,
            pairing: PairOptions::default(),
            metrics: MetricSet::default(),
            fbeta: FbetaParams::default(),
            boundary: BoundaryRequest::default(),
            boundary_iou_only: false,
            max_pixels: crate::io::DEFAULT_MAX_PIXELS,
            labels: (LabelMapping::default(), None),
            average: Average::Dataset,
            undefined_as: UndefinedAs::default(),
            confusion: false,
            save_state: false,
            shard: None,
            bootstrap: None,
            group_by: None,
            occupancy_bins: None,
            object_classes: None,
            bins_csv: false,
            worst: None,
            infer_classes: false,
        }
    }

    /// The worst-image collector, or `None` without `worst`.
    pub fn worst_images(&self) -> Result<Option<WorstImages>, OptionError> {
        let Some(k) = self.worst else { return Ok(None) };
        if !(1..=MAX_WORST).contains(&k) {
            return Err(OptionError::WorstOutOfRange(k));
        }
        if !(self.metrics.jaccard || self.metrics.fwb) {
            return Err(OptionError::WorstNeedsMeasure);
        }
        Ok(Some(WorstImages::new(&self.classes, self.metrics, k)))
    }

    /// The run, every option checked against the others before any file is
    /// read, and what each implies: the confusion matrix counted for
    /// `confusion` and every saved state (so `merge --confusion` can write
    /// it), the image means kept for an image average and every state.
    pub fn folder_run(self) -> Result<FolderRun, OptionError> {
        let metrics = self.metrics;
        let over_images = self.average != Average::Dataset;
        if self.max_pixels == 0 {
            return Err(OptionError::MaxPixelsZero);
        }
        let worst = self.worst_images()?;
        let boundary = self.boundary.params_for(self.boundary_iou_only)?;
        if over_images && !metrics.jaccard {
            return Err(OptionError::ImageAverageNeedsJaccard);
        }
        if self.confusion && !metrics.jaccard {
            return Err(OptionError::ConfusionNeedsJaccard);
        }
        if self.undefined_as != UndefinedAs::Skip {
            if self.bootstrap.is_some() {
                return Err(OptionError::UndefinedAsZeroWithBootstrap);
            }
            if over_images {
                return Err(OptionError::UndefinedAsZeroWithImageAverage);
            }
        }
        let resampling = match (&self.group_by, self.bootstrap.is_some()) {
            (Some(g), false) => return Err(OptionError::GroupByWithoutBootstrap(g.to_string())),
            (Some(g), true) => Resampling::Groups(g.clone()),
            (None, _) => Resampling::Images,
        };
        if self.bins_csv && self.occupancy_bins.is_none() {
            return Err(OptionError::BinsCsvWithoutBins);
        }
        let classes = self.classes;
        let objects = match &self.object_classes {
            Some(ids) => {
                // Inferred classes are not known yet: an id no mask holds
                // counts no pixel.
                let known = |i: u16| self.infer_classes || usize::from(i) < classes.len();
                if let Some(&bad) = ids.iter().find(|&&i| !known(i)) {
                    return Err(OptionError::ObjectClassNotAClass(bad));
                }
                ObjectSet::classes(ids)
            }
            None => ObjectSet::non_background(classes.background(), classes.ignore()),
        };
        let (labels, labels_config) = self.labels;
        Ok(FolderRun {
            pairing: self.pairing,
            eval: EvalOptions {
                classes: classes.clone(),
                metrics,
                fbeta: self.fbeta,
                occupancy: self.occupancy_bins.is_some().then_some(objects),
                max_pixels: self.max_pixels,
                confusion_matrix: metrics.jaccard && (self.confusion || self.save_state),
                image_means: over_images || self.save_state,
                labels,
                boundary,
                infer_classes: self.infer_classes,
            },
            labels_config,
            shard: self.shard,
            bootstrap: self.bootstrap.map(|b| (b, resampling)),
            bins: self.occupancy_bins,
            worst,
            over_images,
            undefined_as: self.undefined_as,
            save_state: self.save_state,
            ..FolderRun::new(&self.pred_dir, &self.gt_dir, classes)
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn request() -> RunRequest {
        RunRequest::new("p", "g", ClassSet::numbered(3).unwrap())
    }

    #[test]
    fn each_front_door_reads_its_own_spelling() {
        let e = OptionError::ImageAverageNeedsJaccard;
        assert!(
            e.message(Spelling::Flags)
                .starts_with("--average images|both averages")
        );
        assert!(
            e.message(Spelling::Keywords)
                .starts_with("average=\"images\"|\"both\" averages")
        );
        let e = OptionError::GroupByWithoutBootstrap("dir:1".into());
        assert_eq!(
            e.message(Spelling::Flags),
            "--group-by dir:1 changes only what is resampled: add --bootstrap N"
        );
        assert_eq!(
            e.message(Spelling::Keywords),
            "group_by=\"dir:1\" changes only what is resampled: add bootstrap=N"
        );
        assert_eq!(
            OptionError::MaxPixelsZero.message(Spelling::Flags),
            "--max-pixels must be at least 1"
        );
    }

    #[test]
    fn what_each_option_implies_and_refuses() {
        let run = RunRequest {
            save_state: true,
            ..request()
        }
        .folder_run()
        .unwrap();
        // A saved state carries the matrix and the image means for `merge`.
        assert!(run.eval.confusion_matrix && run.eval.image_means && run.save_state);
        let run = request().folder_run().unwrap();
        assert!(!run.eval.confusion_matrix && !run.eval.image_means && !run.over_images);
        let fwb_only = MetricSet {
            jaccard: false,
            fwb: true,
        };
        for (r, want) in [
            (
                RunRequest {
                    average: Average::Both,
                    metrics: fwb_only,
                    ..request()
                },
                OptionError::ImageAverageNeedsJaccard,
            ),
            (
                RunRequest {
                    bins_csv: true,
                    ..request()
                },
                OptionError::BinsCsvWithoutBins,
            ),
            (
                RunRequest {
                    object_classes: Some(vec![3]),
                    ..request()
                },
                OptionError::ObjectClassNotAClass(3),
            ),
            (
                RunRequest {
                    worst: Some(MAX_WORST + 1),
                    ..request()
                },
                OptionError::WorstOutOfRange(MAX_WORST + 1),
            ),
        ] {
            assert_eq!(r.folder_run().unwrap_err(), want);
        }
    }

    #[test]
    fn boundary_settings_need_the_boundary_measures_and_one_width() {
        let given = BoundaryRequest {
            px: Some(2),
            ..BoundaryRequest::default()
        };
        assert_eq!(given.params(), Err(OptionError::BoundaryWithoutMetric));
        let both = BoundaryRequest {
            asked: true,
            ratio: Some(0.1),
            px: Some(2),
            ..BoundaryRequest::default()
        };
        assert_eq!(both.params(), Err(OptionError::BoundaryTwoWidths));
        let ok = BoundaryRequest {
            asked: true,
            px: Some(2),
            ..BoundaryRequest::default()
        };
        assert_eq!(
            ok.params().unwrap().unwrap().width,
            BoundaryWidth::Pixels(2)
        );
    }
}
