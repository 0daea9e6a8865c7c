//! The typed settings a document's `config` records: one struct per kind
//! of run, each the one place that decides its keys. A folder run and a
//! session share [`MeasureConfig`]; [`RunConfig`] is what `score` (and a
//! saved state) records, [`AggregateConfig`] what `aggregate` records.
//! Below both the run and the saved state, so a merge compares typed
//! settings.

use std::path::PathBuf;

use serde::{Deserialize, Serialize};
use serde_json::{Value, json};

use crate::classes::ClassSet;
use crate::labels::LabelConfig;
use crate::metrics::{BoundaryParams, FbetaParams};
use crate::summary::{MetricSet, UndefinedAs};

/// A config as JSON. Serialising these plain structs cannot fail; were it
/// to, the document says so rather than the run panicking.
fn config_json(config: &impl Serialize) -> Value {
    serde_json::to_value(config).unwrap_or_else(|e| json!({ "error": e.to_string() }))
}

/// What every run's config records of its measures: the classes and what
/// was computed (the part a folder run and an in-memory session share).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct MeasureConfig {
    /// The class names.
    pub classes: Vec<String>,
    /// The background class id.
    pub background: Option<u16>,
    /// The ignore id.
    pub ignore_index: Option<u16>,
    /// The measures computed.
    pub metrics: MetricSet,
    /// The weighted F-beta parameters, when it was computed.
    pub fwb: Option<FbetaParams>,
}

impl MeasureConfig {
    /// The config of `classes`, `metrics` and `fbeta` (recorded only when
    /// F-beta is computed).
    pub fn new(classes: &ClassSet, metrics: MetricSet, fbeta: FbetaParams) -> Self {
        Self {
            classes: classes.names().to_vec(),
            background: classes.background(),
            ignore_index: classes.ignore(),
            metrics,
            fwb: metrics.fwb.then_some(fbeta),
        }
    }

    /// The config as the JSON documents hold it.
    pub fn to_json(&self) -> Value {
        config_json(self)
    }
}

/// What a folder run's JSON `config` records, typed: the one place that
/// decides its keys (`pred_dir`, `gt_dir`, the suffixes, the measures'
/// [`MeasureConfig`], and when set the boundary settings, the label
/// conventions, `undefined_as` and the command).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RunConfig {
    /// The command that made a document other than `score`'s (`report`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub command: Option<String>,
    /// The prediction folder, as given.
    pub pred_dir: PathBuf,
    /// The annotation folder, as given.
    pub gt_dir: PathBuf,
    /// The suffix stripped from prediction file stems.
    pub pred_suffix: Option<String>,
    /// The suffix stripped from annotation file stems.
    pub gt_suffix: Option<String>,
    /// The classes and measures.
    #[serde(flatten)]
    pub measures: MeasureConfig,
    /// The boundary settings, when the boundary measures were computed.
    #[serde(flatten, default, skip_serializing_if = "Option::is_none")]
    pub boundary: Option<BoundaryParams>,
    /// The label conventions, when masks were remapped.
    #[serde(flatten, default, skip_serializing_if = "Option::is_none")]
    pub labels: Option<LabelConfig>,
    /// How undefined values enter the means, when not the default.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub undefined_as: Option<UndefinedAs>,
    /// The classes were inferred from the ids seen (absent when they were
    /// named).
    #[serde(default, skip_serializing_if = "std::ops::Not::not")]
    pub classes_inferred: bool,
}

/// What `aggregate`'s JSON `config` records, typed: the per-image files it
/// read and their layouts (`long` or `legacy`), the classes and measures.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct AggregateConfig {
    /// Always `aggregate`.
    pub command: String,
    /// The per-image files, as given.
    pub files: Vec<PathBuf>,
    /// Each file's layout, in the same order.
    pub layouts: Vec<String>,
    /// The class names.
    pub classes: Vec<String>,
    /// The background class id.
    pub background: Option<u16>,
    /// The measures the files hold.
    pub metrics: MetricSet,
    /// How undefined values enter the means, when not the default.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub undefined_as: Option<UndefinedAs>,
}

impl AggregateConfig {
    /// The config of an aggregation of `files` (with their `layouts`) over
    /// `classes`.
    pub fn new(
        files: Vec<PathBuf>,
        layouts: Vec<String>,
        classes: &ClassSet,
        metrics: MetricSet,
        undefined_as: UndefinedAs,
    ) -> Self {
        Self {
            command: "aggregate".into(),
            files,
            layouts,
            classes: classes.names().to_vec(),
            background: classes.background(),
            metrics,
            undefined_as: (undefined_as != UndefinedAs::default()).then_some(undefined_as),
        }
    }

    /// The config as the JSON documents hold it.
    pub fn to_json(&self) -> Value {
        config_json(self)
    }
}

impl RunConfig {
    /// The config as the JSON documents hold it.
    pub fn to_json(&self) -> Value {
        config_json(self)
    }
}
