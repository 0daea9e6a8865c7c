//! The JSON summary document.

use serde_json::{Value, json};

use crate::summary::Summary;

/// Provenance recorded in every JSON summary.
#[derive(Debug, Clone, Default)]
pub struct RunInfo {
    /// The run's settings (command-line configuration).
    pub config: Value,
    /// Extra top-level fields (e.g. skipped-pair counts).
    pub extra: serde_json::Map<String, Value>,
}

/// The summary as the JSON document `score` writes: fractions in `[0, 1]`,
/// `null` for undefined values.
///
/// Schema: `{"affmetrics_version", "images", "config", "metrics",
/// "pixel_accuracy", "classes": [{"id", "name", "background", "jaccard",
/// "precision", "recall", "dice", "fwb", "fwb_images", "tp", "fp", "fn",
/// "tn"}], "mean": {"jaccard", "precision", "recall", "dice", "fwb"}}`.
pub fn summary_json(summary: &Summary, info: &RunInfo) -> Value {
    let mut doc = json!({
        "affmetrics_version": env!("CARGO_PKG_VERSION"),
        "images": summary.images,
        "config": info.config,
        "metrics": summary.metrics,
        "pixel_accuracy": summary.pixel_accuracy,
        "frequency_weighted_jaccard": summary.frequency_weighted_jaccard,
        "micro_jaccard": summary.micro_jaccard,
        "classes": summary.classes,
        "mean": summary.mean,
    });
    if let (Some(ids), Value::Object(map)) = (&summary.mean_classes, &mut doc) {
        map.insert("mean_classes".into(), json!(ids));
    }
    if let Value::Object(map) = &mut doc {
        for (k, v) in &info.extra {
            map.insert(k.clone(), v.clone());
        }
    }
    doc
}
