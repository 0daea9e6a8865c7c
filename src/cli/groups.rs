//! `--group-by dir:N|regex:PATTERN`: resample whole groups of images (the
//! frames of one video sequence) in every command that resamples.

use clap::Args;

use affmetrics::stats::{FEW_GROUPS, GroupBy, Resampling, ResamplingUnit};

use super::common::{CliError, usage};

/// The `--group-by` option, flattened into every command that resamples.
#[derive(Debug, Clone, Default, Args)]
pub struct GroupArgs {
    /// Resample whole groups of images instead of images (block bootstrap;
    /// the paired tests swap whole groups): `dir:N`, the Nth directory of
    /// the image key counted from 1 (`dir:1` of `seq01/0001` is `seq01`), or
    /// `regex:PATTERN`, the first capture group of PATTERN in the key (e.g.
    /// `regex:^(.+)_[0-9]+$`). Frames of one video are not independent;
    /// grouping them gives honest intervals and p-values. A key without the
    /// group is an error. See docs/statistics.md.
    #[arg(long, value_name = "dir:N|regex:PATTERN")]
    pub group_by: Option<String>,
}

impl GroupArgs {
    /// The resampling unit asked for; a malformed spec is a usage error.
    pub fn resampling(&self) -> Result<Resampling, CliError> {
        match &self.group_by {
            None => Ok(Resampling::Images),
            Some(s) => s
                .parse::<GroupBy>()
                .map(Resampling::Groups)
                .map_err(|e| usage(e.to_string())),
        }
    }

    /// A usage error when `--group-by` is given but nothing resamples
    /// (`needs`: the option that would, e.g. `--bootstrap N`).
    pub fn require(&self, resampling: bool, needs: &str) -> Result<(), CliError> {
        match &self.group_by {
            Some(s) if !resampling => Err(usage(format!(
                "--group-by {s} changes only what is resampled: add {needs}"
            ))),
            _ => Ok(()),
        }
    }
}

/// Warns on stderr when the groups are few (intervals too narrow).
pub fn warn_few_groups(what: &str, unit: &ResamplingUnit, quiet: bool) {
    if let Some(g) = unit.groups.filter(|&g| g < FEW_GROUPS && !quiet) {
        eprintln!(
            "warning: {what}only {g} groups ({}): with fewer than {FEW_GROUPS} groups block-bootstrap intervals are too narrow and p-values coarse",
            unit.unit
        );
    }
}
