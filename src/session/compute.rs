//! What a [`Session`] answers from its sums: the summary document (with
//! the means over images and the bootstrap when asked), the confusion
//! matrix and the per-image CSV.

use serde_json::{Value, json};

use super::{Session, SessionError, SessionRecord};
use crate::metrics::ConfusionMatrix;
use crate::per_image::{ImageScores, LongCsvWriter};
use crate::report::{Average, RunInfo, summary_json};
use crate::run::MeasureConfig;
use crate::stats::{BootstrapOptions, BootstrapSummary, Resampling, bootstrap_by};
use crate::summary::{Summary, UndefinedAs};

impl Session {
    /// The dataset-level values (without the means over images).
    pub fn summary(&self) -> Summary {
        self.acc.finish(&self.classes).without_image_means()
    }

    /// The summary document: the schema of `score --json` (its `config`
    /// holds the classes and the measures), plus `mean_classes`, the ids
    /// of the classes the means are over.
    pub fn compute(&self) -> Value {
        self.document(&self.summary(), None)
    }

    /// The values of [`summary`](Self::summary), with the means over images
    /// (`mean_over_images`, summed by the library's accumulator as `score
    /// --average images` sums them) when `average` asks for them. These
    /// need the Jaccard family, and a session that counted them from its
    /// first pair (not one read from the state of an earlier version).
    pub fn summary_averaged(&self, average: Average) -> Result<Summary, SessionError> {
        match average {
            Average::Dataset => Ok(self.summary()),
            // The JSON holds the dataset values either way: `images` and
            // `both` add the same `mean_over_images` blocks.
            Average::Images | Average::Both => match self.acc.image_means() {
                Some(_) => Ok(self.acc.finish(&self.classes)),
                None if !self.metrics.jaccard => {
                    Err(SessionError::NeedsJaccard("the means over images"))
                }
                None => Err(SessionError::NotCounted("the means over images")),
            },
        }
    }

    /// The summary document of [`compute`](Self::compute) with the
    /// averages `average` chooses, undefined precisions and recalls as
    /// `undefined_as` says, and with percentile bootstrap intervals when
    /// `bootstrap` is given (as
    /// [`compute_with_bootstrap`](Self::compute_with_bootstrap)): `score
    /// --json --average A --undefined-as U --bootstrap B --group-by G`.
    /// As there, [`UndefinedAs::Zero`] applies to the dataset means only:
    /// with the means over images or the bootstrap it is refused.
    pub fn compute_averaged(
        &self,
        average: Average,
        undefined_as: UndefinedAs,
        bootstrap: Option<(&BootstrapOptions, &Resampling)>,
    ) -> Result<Value, SessionError> {
        if undefined_as == UndefinedAs::Zero {
            if bootstrap.is_some() {
                return Err(SessionError::UndefinedAsZero(
                    "the bootstrap intervals are of the means that leave undefined values out; drop bootstrap= or undefined_as=",
                ));
            }
            if average != Average::Dataset {
                return Err(SessionError::UndefinedAsZero(
                    "average='images' or 'both' would mix the two conventions",
                ));
            }
        }
        let summary = self
            .summary_averaged(average)?
            .with_undefined_as(undefined_as, &self.classes);
        let boot = match bootstrap {
            None => None,
            Some((options, resampling)) => Some(self.bootstrap(options, resampling)?),
        };
        let mut doc = self.document(&summary, boot.as_ref());
        if undefined_as == UndefinedAs::Zero {
            // Recorded as a folder run's config records it.
            if let Some(config) = doc.get_mut("config").and_then(Value::as_object_mut) {
                config.insert("undefined_as".into(), json!(undefined_as));
            }
        }
        Ok(doc)
    }

    /// The set's full confusion matrix (rows the annotated classes, columns
    /// the predicted ones and then the ignore id), what `score --confusion`
    /// writes. It needs the Jaccard family, and a session that counted it
    /// from its first pair.
    pub fn confusion_matrix(&self) -> Result<&ConfusionMatrix, SessionError> {
        match self.acc.matrix() {
            Some(m) => Ok(m),
            None if !self.metrics.jaccard => {
                Err(SessionError::NeedsJaccard("the confusion matrix"))
            }
            None => Err(SessionError::NotCounted("the confusion matrix")),
        }
    }

    /// [`compute`](Self::compute) with percentile bootstrap intervals
    /// (`jaccard_ci`: `[lo, hi]`, … on each class and on the mean, absent
    /// where undefined) and the `bootstrap` settings, over the images or
    /// whole groups of their keys, as `score --bootstrap B --group-by G`.
    /// It needs the per-image values.
    pub fn compute_with_bootstrap(
        &self,
        options: &BootstrapOptions,
        resampling: &Resampling,
    ) -> Result<Value, SessionError> {
        let b = self.bootstrap(options, resampling)?;
        Ok(self.document(&self.summary(), Some(&b)))
    }

    fn bootstrap(
        &self,
        options: &BootstrapOptions,
        resampling: &Resampling,
    ) -> Result<BootstrapSummary, SessionError> {
        let records = self
            .records
            .as_deref()
            .ok_or(SessionError::BootstrapNeedsPerImage)?;
        let images: Vec<ImageScores> = records.iter().map(SessionRecord::scores).collect();
        bootstrap_by(&images, &self.classes, self.metrics, options, resampling)
            .map_err(SessionError::Library)
    }

    fn document(&self, summary: &Summary, boot: Option<&BootstrapSummary>) -> Value {
        let mut extra = serde_json::Map::new();
        let mean_classes: Vec<usize> = self.classes.foreground().collect();
        extra.insert("mean_classes".into(), json!(mean_classes));
        let info = |extra| RunInfo {
            config: self.config(),
            extra,
        };
        match boot {
            Some(b) => {
                extra.insert("bootstrap".into(), b.settings_json());
                let mut summary = summary.clone();
                summary.attach_intervals(b);
                summary_json(&summary, &info(extra))
            }
            None => summary_json(summary, &info(extra)),
        }
    }

    /// The `config` of the summary document and of the saved state.
    pub(super) fn config(&self) -> Value {
        let mut config = MeasureConfig::new(&self.classes, self.metrics, self.fbeta).to_json();
        // The boundary settings' keys (`boundary`, `spacing`, `bf_tolerance`)
        // and the label conventions' keys, as a folder run's config has them.
        if let Some(map) = config.as_object_mut() {
            if let Some(Ok(Value::Object(keys))) = self.boundary.map(serde_json::to_value) {
                map.extend(keys);
            }
            if let Some(Ok(Value::Object(keys))) =
                self.labels_config.as_ref().map(serde_json::to_value)
            {
                map.extend(keys);
            }
        }
        config
    }

    /// The per-image values as the tidy CSV of `score --per-image`
    /// (`image,class,tp,fp,fn,tn,iou,tpw,fpw,fnw,fwb`, then
    /// `biou,bf,hd95,assd` when the boundary measures are computed), header
    /// included, in the order counted.
    pub fn per_image_csv(&self) -> Result<String, SessionError> {
        let records = self
            .records
            .as_deref()
            .ok_or(SessionError::PerImageNotKept)?;
        let lib = SessionError::Library;
        let boundary = self.boundary.is_some();
        let mut w =
            LongCsvWriter::with_boundary(Vec::new(), &self.classes, boundary).map_err(lib)?;
        for r in records {
            let (counts, fwb) = (r.counts.as_deref(), r.fwb.as_deref());
            w.write_measures(&r.key, counts, fwb, r.boundary.as_ref())
                .map_err(lib)?;
        }
        let bytes = w.finish().map_err(lib)?;
        String::from_utf8(bytes).map_err(|e| lib(crate::error::Error::Config(e.to_string())))
    }
}
