//! The option groups most commands share: pairing, input limits, summary
//! outputs, averages, measures, jobs and the bootstrap.

use std::path::PathBuf;

use clap::Args;

use affmetrics::metrics::{BoundaryParams, FbetaParams};
use affmetrics::run::{BoundaryRequest, Spelling};
use affmetrics::summary::MetricSet;

use super::error::{CliError, usage};
use super::values::*;

/// How predictions pair with annotations: shared by the commands that pair
/// two folders (`score`, `overlay`, `report`).
#[derive(Debug, Clone, Args)]
pub struct PairArgs {
    /// Suffix stripped from prediction file stems before pairing.
    #[arg(long, value_name = "SUFFIX")]
    pub pred_suffix: Option<String>,
    /// Suffix stripped from annotation file stems before pairing (UMD: `_label`).
    #[arg(long, value_name = "SUFFIX")]
    pub gt_suffix: Option<String>,
    /// Use the pairs found and report unpaired files instead of failing.
    #[arg(long)]
    pub allow_missing: bool,
}

impl PairArgs {
    /// The pairing options (`hidden`: read hidden files and folders too).
    pub fn options(&self, hidden: bool) -> affmetrics::PairOptions {
        affmetrics::PairOptions {
            pred_suffix: self.pred_suffix.clone(),
            gt_suffix: self.gt_suffix.clone(),
            allow_missing: self.allow_missing,
            hidden,
        }
    }
}

/// How input folders are read: shared by every command that reads masks.
#[derive(Debug, Clone, Args)]
pub struct InputArgs {
    /// Refuse a mask or image larger than N pixels (checked from its header
    /// before anything is allocated, so a corrupt header cannot exhaust
    /// memory); the default is 2^28 = 268435456 (16384 x 16384).
    #[arg(long, value_name = "N", default_value_t = affmetrics::io::DEFAULT_MAX_PIXELS)]
    pub max_pixels: u64,
    /// Also read hidden files and folders (names starting with `.`, such as
    /// `.ipynb_checkpoints/` or `.cache/`), which are skipped by default.
    #[arg(long)]
    pub hidden: bool,
}

impl InputArgs {
    /// Checks the options (a zero pixel limit would refuse everything).
    pub fn check(&self) -> Result<(), CliError> {
        if self.max_pixels == 0 {
            return Err(usage("--max-pixels must be at least 1"));
        }
        Ok(())
    }
}

/// `--show-background --format --json`: how a summary is shown and saved.
#[derive(Debug, Clone, Args)]
pub struct SummaryOutputArgs {
    /// Show the background class as a table row (it never counts in the mean).
    #[arg(long)]
    pub show_background: bool,
    /// What to print on stdout (table and markdown in percent, csv and json
    /// in fractions).
    #[arg(long, value_enum, default_value_t = FormatArg::Table)]
    pub format: FormatArg,
    /// Also write the JSON document to FILE (`-`: to standard output, in
    /// place of the table).
    #[arg(long, value_name = "FILE")]
    pub json: Option<PathBuf>,
    /// Which averages the tables show (set from [`AverageArgs`] by the
    /// commands that have them).
    #[arg(skip)]
    pub average: affmetrics::report::Average,
}

/// The `--average` option of the commands that summarise per-image counts.
#[derive(Debug, Clone, Args)]
pub struct AverageArgs {
    /// Which average to report: `dataset` (ΣTP/(ΣTP+ΣFP+ΣFN)), `images`
    /// (per-image values averaged over the images where each is defined;
    /// JSON `mean_over_images`), or `both`.
    #[arg(long, value_enum, value_name = "HOW", default_value_t = AverageArg::Dataset)]
    pub average: AverageArg,
    /// An undefined precision or recall of a class that is annotated or
    /// predicted somewhere: `skip` leaves it n/a and out of the means;
    /// `zero` counts it as 0 (torchmetrics' zero_division=0: a class never
    /// predicted has P 0, one never annotated R 0). Dataset averages only.
    #[arg(long, value_enum, value_name = "HOW", default_value_t = UndefinedArg::Skip)]
    pub undefined_as: UndefinedArg,
}

impl AverageArgs {
    /// The policy for undefined precision and recall.
    pub fn undefined_as(&self) -> affmetrics::summary::UndefinedAs {
        match self.undefined_as {
            UndefinedArg::Skip => affmetrics::summary::UndefinedAs::Skip,
            UndefinedArg::Zero => affmetrics::summary::UndefinedAs::Zero,
        }
    }

    /// Refuses `--undefined-as zero` beside what it cannot change: the
    /// bootstrap intervals (of the means without zeros) and the
    /// image averages.
    pub fn check_undefined_as(&self, bootstrap: bool) -> Result<(), CliError> {
        if self.undefined_as == UndefinedArg::Skip {
            return Ok(());
        }
        if bootstrap {
            return Err(usage(
                "--undefined-as zero: the bootstrap intervals are of the means that leave undefined values out; drop --bootstrap or --undefined-as",
            ));
        }
        if self.over_images() {
            return Err(usage(
                "--undefined-as zero applies to the dataset averages; --average images|both would mix the two conventions",
            ));
        }
        Ok(())
    }

    /// What a run's config records of `--undefined-as` (nothing for the
    /// default, so such documents stay as they were).
    pub fn undefined_config(&self) -> Option<(String, serde_json::Value)> {
        (self.undefined_as == UndefinedArg::Zero)
            .then(|| ("undefined_as".to_string(), serde_json::json!("zero")))
    }
    /// The renderers' choice.
    pub fn average(&self) -> affmetrics::report::Average {
        match self.average {
            AverageArg::Dataset => affmetrics::report::Average::Dataset,
            AverageArg::Images => affmetrics::report::Average::Images,
            AverageArg::Both => affmetrics::report::Average::Both,
        }
    }

    /// Whether per-image means are reported.
    pub fn over_images(&self) -> bool {
        self.average != AverageArg::Dataset
    }
}

impl SummaryOutputArgs {
    /// The table options these arguments ask for.
    pub fn table(&self) -> affmetrics::report::TableOptions {
        affmetrics::report::TableOptions {
            show_background: self.show_background,
            average: self.average,
        }
    }
}

/// `--metrics --beta --fwb-legacy-beta`: which measures a run computes.
#[derive(Debug, Clone, Args)]
pub struct MetricArgs {
    /// Measures to compute, comma-separated: `jaccard` (J, P, R, Dice and the
    /// confusion counts), `fwb` (weighted F-beta), `all` (both), `boundary`
    /// (Boundary IoU, boundary F, HD95, ASSD; not part of `all`: `--metrics all,boundary`),
    /// `boundary-iou` (Boundary IoU alone; BF, HD95 and ASSD left out), or `none`
    /// (only read and validate the masks: the floor of the job's cost).
    #[arg(long, value_enum, value_delimiter = ',', default_value = "all")]
    pub metrics: Vec<MetricSetArg>,
    /// Boundary IoU's band width as a fraction of the image diagonal:
    /// d = max(1, round(RATIO·√(H²+W²))) pixels, per image.
    #[arg(long, value_name = "RATIO", conflicts_with = "boundary_px")]
    pub boundary_ratio: Option<f64>,
    /// Boundary IoU's band width in pixels, the same for every image.
    #[arg(long, value_name = "N")]
    pub boundary_px: Option<u32>,
    /// The pixel size (row height, column width) of the surface distances
    /// HD95 and ASSD, e.g. `0.5,0.5` (mm); default: distances in pixels.
    #[arg(long, value_name = "SY,SX", value_delimiter = ',', num_args = 1)]
    pub spacing: Option<Vec<f64>>,
    /// The boundary F-score's match tolerance: below 1 a fraction of the
    /// image diagonal (radius ceil(T·√(H²+W²)), DAVIS's 0.008), else a
    /// whole number of pixels.
    #[arg(long, value_name = "T")]
    pub bf_tolerance: Option<f64>,
    /// β of the weighted F-beta measure (β > 0; 1 weighs precision and
    /// recall equally).
    #[arg(long, value_name = "B", default_value_t = 1.0)]
    pub beta: f64,
    /// Use the original code's F-beta denominator `eps + R + β·P` instead of
    /// the correct `eps + R + β²·P` (they agree at β = 1).
    #[arg(long)]
    pub fwb_legacy_beta: bool,
}

impl MetricArgs {
    /// The measures asked for.
    pub fn metric_set(&self) -> MetricSet {
        measure_list(&self.metrics).metrics
    }

    /// The boundary settings as given, for the library to check
    /// ([`BoundaryRequest::params`]).
    pub fn boundary_request(&self) -> BoundaryRequest {
        BoundaryRequest {
            asked: measure_list(&self.metrics).boundary,
            ratio: self.boundary_ratio,
            px: self.boundary_px,
            spacing: self.spacing.clone(),
            bf_tolerance: self.bf_tolerance,
        }
    }

    /// The settings of the boundary measures when `boundary` (or
    /// `boundary-iou`, then Boundary IoU alone) is asked for
    /// (Boundary IoU's band at the paper's ratio 0.02 unless set, distances
    /// in pixels unless `--spacing`), or a usage error for a bad setting or
    /// a setting given without `boundary`.
    pub fn boundary(&self) -> Result<Option<BoundaryParams>, CliError> {
        self.boundary_request()
            .params_for(self.boundary_iou_only())
            .map_err(|e| usage(e.message(Spelling::Flags)))
    }

    /// Whether `boundary-iou` narrows the boundary measures to Boundary
    /// IoU (it does unless `boundary` is asked for too).
    pub fn boundary_iou_only(&self) -> bool {
        measure_list(&self.metrics).boundary_iou_only
    }

    /// The F-beta parameters, or a usage error for a bad β.
    pub fn fbeta(&self) -> Result<FbetaParams, CliError> {
        fbeta_params(self.beta, self.fwb_legacy_beta)
    }
}

/// `--jobs --quiet`: threads and chatter.
#[derive(Debug, Clone, Args)]
pub struct RunArgs {
    /// Worker threads (0 = one per core); results do not depend on it.
    #[arg(long, short = 'j', value_name = "N", default_value_t = 0)]
    pub jobs: usize,
    /// No progress bar, notes or warnings on stderr.
    #[arg(long, short = 'q')]
    pub quiet: bool,
}

/// F-beta parameters from `--beta` and `--fwb-legacy-beta`.
pub fn fbeta_params(beta: f64, legacy_beta: bool) -> Result<FbetaParams, CliError> {
    // The library's message names the parameter; the flag is `--` + it.
    FbetaParams::new(beta, legacy_beta).map_err(|e| usage(format!("--{e}")))
}

pub use affmetrics::stats::MAX_RESAMPLES;

/// Checks a resample count: 0 allowed only where `zero_ok` (the test is then
/// skipped); otherwise at least 100, so that p-values and percentile
/// intervals mean something, and at most [`MAX_RESAMPLES`].
pub fn check_resamples(flag: &str, n: usize, zero_ok: bool) -> Result<(), CliError> {
    if n == 0 && zero_ok {
        return Ok(());
    }
    if !(100..=MAX_RESAMPLES).contains(&n) {
        return Err(usage(format!(
            "{flag} {n}: use between 100 and {MAX_RESAMPLES} (1000 is usual; 10000 for p-values near 0.01)"
        )));
    }
    Ok(())
}

/// `--bootstrap N --seed S --ci LEVEL`: percentile confidence intervals.
#[derive(Debug, Clone, Args)]
pub struct BootstrapArgs {
    /// Add bootstrap confidence intervals from N resamples of the images
    /// (e.g. 1000); see docs/statistics.md.
    #[arg(long, value_name = "N")]
    pub bootstrap: Option<usize>,
    /// Seed of the resampling (same seed, same intervals, any thread count).
    #[arg(long, value_name = "S", default_value_t = 0)]
    pub seed: u64,
    /// Confidence level of the intervals.
    #[arg(long, value_name = "LEVEL", default_value_t = 0.95)]
    pub ci: f64,
}

impl BootstrapArgs {
    /// The options, or `None` without `--bootstrap`.
    pub fn options(&self) -> Result<Option<affmetrics::stats::BootstrapOptions>, CliError> {
        let Some(n) = self.bootstrap else {
            return Ok(None);
        };
        check_resamples("--bootstrap", n, false)?;
        // The resample count is in range: only the level can be refused.
        affmetrics::stats::BootstrapOptions::new(n, self.ci, self.seed)
            .map(Some)
            .map_err(|_| {
                usage(format!(
                    "--ci must lie strictly between 0 and 1, not {}",
                    self.ci
                ))
            })
    }
}
