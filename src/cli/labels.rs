//! `--label-map --label-map-strict --label-map-on --reduce-zero-label`: the
//! label conventions `score` applies to masks as it reads them.

use std::path::PathBuf;

use clap::{Args, ValueEnum};
use serde_json::{Value, json};

use affmetrics::{ClassSet, LabelMapping, Preset, labels::LabelMap, labels::LabelTransform};

use super::common::{CliError, usage};

/// Which masks the label map rewrites.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum MapSide {
    /// Annotations only.
    Gt,
    /// Predictions only.
    Pred,
    /// Both.
    Both,
}

/// Label remapping options.
#[derive(Debug, Clone, Args)]
pub struct LabelArgs {
    /// Rewrite label ids as they are read: FILE lists `from,to` pairs (CSV
    /// rows, or JSON `{"7": 0, …}` / `[[7, 0], …]`); ids not listed keep
    /// their value; `to` may be the ignore id (e.g. Cityscapes label ids →
    /// train ids, every unused id → 255).
    #[arg(long, value_name = "FILE")]
    pub label_map: Option<PathBuf>,
    /// An id the label map does not list is an error naming the file.
    #[arg(long, requires = "label_map")]
    pub label_map_strict: bool,
    /// Which masks the label map rewrites: gt (annotations only, as mmseg
    /// applies its label_map; predictions already hold the train ids a
    /// model outputs), pred, or both (predictions in the same ids as the
    /// annotations, e.g. cityscapesScripts-style label-id predictions).
    #[arg(long, value_enum, value_name = "SIDE", default_value_t = MapSide::Gt, requires = "label_map")]
    pub label_map_on: MapSide,
    /// Read annotations as mmseg's reduce_zero_label does: 0 becomes the
    /// ignore id, every other id − 1 (the ignore id stays); predictions are
    /// taken as already reduced. Applied before --label-map. Implied by
    /// `--preset ade20k`.
    #[arg(long)]
    pub reduce_zero_label: bool,
}

impl LabelArgs {
    /// The files these options read (`--label-map`), which the output guard
    /// protects like every other input.
    pub fn files(&self) -> impl Iterator<Item = &std::path::Path> {
        self.label_map.as_deref().into_iter()
    }

    /// The transforms for each side, and what the run's config records of
    /// them (`None` when nothing is remapped, so that such runs keep their
    /// config unchanged).
    pub fn mapping(
        &self,
        classes: &ClassSet,
        preset: Option<Preset>,
    ) -> Result<(LabelMapping, Option<Value>), CliError> {
        let reduce = self.reduce_zero_label || preset.is_some_and(Preset::reduce_zero_label);
        let reduce_ignore = match (reduce, classes.ignore()) {
            (false, _) => None,
            (true, Some(i)) => Some(i),
            (true, None) => {
                return Err(usage(
                    "--reduce-zero-label sends annotation 0 to the ignore id: give one with --ignore-index (mmseg uses 255)",
                ));
            }
        };
        let map = match &self.label_map {
            Some(p) => {
                // A path argument that does not exist is exit 2 in every command.
                super::common::check_inputs_exist(&[p])?;
                Some(LabelMap::read(p, self.label_map_strict)?)
            }
            None => None,
        };
        if reduce_ignore.is_none() && map.is_none() {
            return Ok((LabelMapping::default(), None));
        }
        let on_gt = matches!(self.label_map_on, MapSide::Gt | MapSide::Both);
        let on_pred = matches!(self.label_map_on, MapSide::Pred | MapSide::Both);
        let gt_map = map.as_ref().filter(|_| on_gt);
        let pred_map = map.as_ref().filter(|_| on_pred);
        let gt = (reduce_ignore.is_some() || gt_map.is_some())
            .then(|| LabelTransform::new(reduce_ignore, gt_map));
        let pred = pred_map.map(|m| LabelTransform::new(None, Some(m)));
        let config = json!({
            "reduce_zero_label": reduce,
            "label_map": map.as_ref().map(|m| json!({
                "file": self.label_map,
                "on": format!("{:?}", self.label_map_on).to_ascii_lowercase(),
                "strict": m.is_strict(),
                "pairs": m.pairs().map(|(f, t)| [f, t]).collect::<Vec<_>>(),
            })),
        });
        Ok((
            LabelMapping {
                gt,
                pred,
                map_file: self.label_map.clone(),
            },
            Some(config),
        ))
    }
}
