//! Where outputs may go, as usage errors (exit 2 names both paths): output
//! files are checked by the library's guard ([`affmetrics::io::check_outputs`])
//! for [`super::output::OutputPlan`], and output folders (committed whole
//! from a staging folder) by [`check_out_dir`].

use std::path::Path;

use super::error::{CliError, usage};
use affmetrics::rescale::batch::Staging;

/// Whether an output path means standard output (`-`).
pub fn is_stdout(p: &Path) -> bool {
    p.as_os_str() == "-"
}

pub use affmetrics::io::{Overlap, input_reach, overlap, resolved};

/// A path argument that does not exist is a usage error (exit 2), naming it.
pub fn check_inputs_exist(inputs: &[&Path]) -> Result<(), CliError> {
    affmetrics::io::check_inputs_exist(inputs).map_err(|e| usage(e.to_string()))
}

/// Checks the output files against the inputs (see
/// [`affmetrics::io::check_outputs`]); every refusal is a usage error
/// (exit 2), and so is an input path that does not exist, the same in every
/// command. These outputs do not take `-` (standard output).
pub fn check_outputs(outputs: &[&Path], inputs: &[&Path]) -> Result<(), CliError> {
    check_inputs_exist(inputs)?;
    if outputs.iter().any(|o| is_stdout(o)) {
        return Err(usage(
            "this output does not take `-` (standard output): give it a file name",
        ));
    }
    affmetrics::io::check_outputs(outputs, inputs).map_err(|e| usage(e.to_string()))
}

/// Refuses an output directory that is (inside) an input directory or
/// contains one, that is a file, or that is not empty (without `--force`).
pub fn check_out_dir(out: &Path, inputs: &[&Path], force: bool) -> Result<(), CliError> {
    let o = resolved(out);
    for input in inputs {
        // The input itself and every target of a link inside it.
        let message = match overlap(&o, input, &input_reach(input)) {
            None => continue,
            Some((Overlap::Same, through)) => format!(
                "the output directory {} is the input directory {}{through}",
                out.display(),
                input.display()
            ),
            Some((Overlap::Inside, through)) => format!(
                "the output directory {} lies inside the input directory {}{through}",
                out.display(),
                input.display()
            ),
            Some((Overlap::Contains, through)) => format!(
                "the input directory {}{through} lies inside the output directory {}",
                input.display(),
                out.display()
            ),
        };
        return Err(usage(message));
    }
    // A staging folder left by a run that was killed (kill -9, power loss)
    // is ours to remove: beside OUT (a new set) or inside it (--force).
    if let Some(parent) = std::path::absolute(out)
        .ok()
        .as_deref()
        .and_then(Path::parent)
    {
        for stale in Staging::remove_stale(parent)? {
            eprintln!(
                "note: removed {}, left by an interrupted run",
                stale.display()
            );
        }
    }
    if out.exists() {
        if !out.is_dir() {
            return Err(usage(format!("{} is not a directory", out.display())));
        }
        for stale in Staging::remove_stale(out)? {
            eprintln!(
                "note: removed {}, left by an interrupted run",
                stale.display()
            );
        }
        let entries: Vec<_> = std::fs::read_dir(out)
            .map_err(|e| CliError::from(affmetrics::Error::io(out, e)))?
            .filter_map(|e| e.ok())
            .collect();
        if let Some(busy) = entries
            .iter()
            .find(|e| Staging::is_staging_name(&e.file_name()))
        {
            return Err(usage(format!(
                "{} is being written by another running affmetrics ({}); wait for it to finish",
                out.display(),
                busy.path().display()
            )));
        }
        if !entries.is_empty() && !force {
            return Err(usage(format!(
                "the output directory {} is not empty (use --force to write into it)",
                out.display()
            )));
        }
        refuse_links_into_inputs(out, inputs)?;
    }
    Ok(())
}

/// With `--force`, files are replaced in place: a symbolic link inside
/// `out` that leads into (or around) an input would make us overwrite the
/// input, so it is refused.
fn refuse_links_into_inputs(out: &Path, inputs: &[&Path]) -> Result<(), CliError> {
    for entry in walkdir::WalkDir::new(out).min_depth(1) {
        let Ok(entry) = entry else { continue };
        if !entry.path_is_symlink() {
            continue;
        }
        let target = resolved(entry.path());
        for input in inputs {
            let i = resolved(input);
            if target == i || target.starts_with(&i) || i.starts_with(&target) {
                return Err(usage(format!(
                    "refusing to write into {}: it is a symbolic link to {}, inside the input {}",
                    entry.path().display(),
                    target.display(),
                    input.display()
                )));
            }
        }
    }
    Ok(())
}
