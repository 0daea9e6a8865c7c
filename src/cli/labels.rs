//! `--label-map --label-map-strict --label-map-on --reduce-zero-label`: the
//! label conventions `score` applies to masks as it reads them.

use std::path::PathBuf;

use clap::{Args, ValueEnum};

use affmetrics::LabelMapping;
use affmetrics::labels::{
    Conventions, LabelConfig, LabelMap, LabelOptions, LabelOptionsError, MapSide,
};

use super::common::{CliError, usage};

/// Which masks the label map rewrites (`--label-map-on`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum MapSideArg {
    /// Annotations only.
    Gt,
    /// Predictions only.
    Pred,
    /// Both.
    Both,
}

impl From<MapSideArg> for MapSide {
    fn from(a: MapSideArg) -> Self {
        match a {
            MapSideArg::Gt => MapSide::Gt,
            MapSideArg::Pred => MapSide::Pred,
            MapSideArg::Both => MapSide::Both,
        }
    }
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
    #[arg(long, value_enum, value_name = "SIDE", default_value_t = MapSideArg::Gt, requires = "label_map")]
    pub label_map_on: MapSideArg,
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

    /// The label conventions as given over `base` (a preset's): the label
    /// map read, reduce-zero-label when asked for or the preset's.
    pub fn options(&self, base: &LabelOptions) -> Result<LabelOptions, CliError> {
        let map = match &self.label_map {
            Some(p) => {
                // A path argument that does not exist is exit 2 in every command.
                super::common::check_inputs_exist(&[p])?;
                Some((p.clone(), LabelMap::read(p, self.label_map_strict)?))
            }
            None => None,
        };
        Ok(LabelOptions {
            reduce_zero_label: self.reduce_zero_label || base.reduce_zero_label,
            map,
            map_on: self.label_map_on.into(),
        })
    }

    /// The transforms for each side, and what the run's config records of
    /// them (resolved by the library; this only words its error in flags).
    pub fn mapping(
        &self,
        base: &Conventions,
    ) -> Result<(LabelMapping, Option<LabelConfig>), CliError> {
        let conventions = Conventions {
            classes: base.classes.clone(),
            labels: self.options(&base.labels)?,
        };
        resolve(&conventions)
    }
}

/// [`Conventions::resolve`], its error in the command line's words.
pub fn resolve(conventions: &Conventions) -> Result<(LabelMapping, Option<LabelConfig>), CliError> {
    conventions.resolve().map_err(|e| match e {
        LabelOptionsError::ReduceWithoutIgnore => usage(
            "--reduce-zero-label sends annotation 0 to the ignore id: give one with --ignore-index (mmseg uses 255)",
        ),
    })
}
