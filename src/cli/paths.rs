//! Where outputs may go: every path resolved through its links (and
//! compared by device and inode) so that no output lands on an input, a
//! link into one, or a bind mount of one. Exit 2 names both paths. Output
//! files are checked here for [`super::output::OutputPlan`], and output
//! folders (committed whole from a staging folder) by [`check_out_dir`].

use std::path::{Path, PathBuf};

use super::error::{CliError, usage};
use affmetrics::rescale::batch::Staging;

/// Whether an output path means standard output (`-`).
pub fn is_stdout(p: &Path) -> bool {
    p.as_os_str() == "-"
}

pub use affmetrics::io::resolved;

/// A path argument that does not exist is a usage error (exit 2), naming it.
pub fn check_inputs_exist(inputs: &[&Path]) -> Result<(), CliError> {
    for input in inputs {
        if !input.exists() {
            let dangling = std::fs::symlink_metadata(input).is_ok();
            return Err(usage(format!(
                "{} does not exist{}",
                input.display(),
                if dangling {
                    " (it is a symbolic link whose target is missing)"
                } else {
                    ""
                }
            )));
        }
    }
    Ok(())
}

/// Everything an input reaches: the input itself and, for a folder, the
/// resolved target of every symbolic link found inside it (followed
/// recursively), since an output there would overwrite what is read.
pub fn input_reach(input: &Path) -> Vec<PathBuf> {
    let mut out = vec![resolved(input)];
    if input.is_dir() {
        for entry in walkdir::WalkDir::new(input)
            .follow_links(true)
            .into_iter()
            .flatten()
        {
            if entry.path_is_symlink() {
                out.push(resolved(entry.path()));
            }
        }
    }
    out.sort();
    out.dedup();
    out
}

/// How a resolved output path meets a path an input reaches.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Overlap {
    /// The output is that path.
    Same,
    /// The output lies inside that folder.
    Inside,
    /// That path lies inside the output (a folder).
    Contains,
}

/// The first way the resolved output `o` meets what `input` reaches
/// (`reach`, from [`input_reach`]), with a note naming the link when the
/// path was reached through one (empty otherwise).
pub fn overlap(o: &Path, input: &Path, reach: &[PathBuf]) -> Option<(Overlap, String)> {
    let top = resolved(input);
    // Paths compare by name, and existing folders also by (device, inode):
    // a bind mount shows one folder under two names that no link joins.
    let o_id = identity(o);
    let o_ancestors: Vec<(u64, u64)> = o.ancestors().skip(1).filter_map(identity).collect();
    reach.iter().find_map(|i| {
        let i_id = identity(i);
        let same_id = |a: Option<(u64, u64)>| a.is_some() && a == i_id;
        let kind = if o == i || same_id(o_id) {
            Overlap::Same
        } else if i.is_dir() && (o.starts_with(i) || o_ancestors.iter().any(|&a| same_id(Some(a))))
        {
            Overlap::Inside
        } else if i.starts_with(o)
            || o_id.is_some() && i.ancestors().skip(1).any(|a| identity(a) == o_id)
        {
            Overlap::Contains
        } else {
            return None;
        };
        let through = if *i != top {
            format!(
                " (reached through a symbolic link inside it: {})",
                i.display()
            )
        } else {
            String::new()
        };
        Some((kind, through))
    })
}

/// The (device, inode) of an existing path (following links).
fn identity(p: &Path) -> Option<(u64, u64)> {
    #[cfg(unix)]
    {
        use std::os::unix::fs::MetadataExt;
        std::fs::metadata(p).ok().map(|m| (m.dev(), m.ino()))
    }
    #[cfg(not(unix))]
    {
        let _ = p;
        None
    }
}

/// How an output file ends up on an input (whose reach is `reach`), if it does.
fn output_hits_input(output: &Path, input: &Path, reach: &[PathBuf]) -> Option<String> {
    let o = resolved(output);
    let via = if o != std::path::absolute(output).unwrap_or_default() {
        format!(" (it resolves to {})", o.display())
    } else {
        String::new()
    };
    match overlap(&o, input, reach)? {
        (Overlap::Same, through) => Some(format!(
            "refusing to overwrite the input {}{through} with the output {}{via}",
            input.display(),
            output.display()
        )),
        (Overlap::Inside, through) => Some(format!(
            "refusing to write the output {}{via} inside the input directory {}{through}: choose a path outside it",
            output.display(),
            input.display()
        )),
        // A file cannot hold an input.
        (Overlap::Contains, _) => None,
    }
}

/// Checks that the output files are distinct, and that none of them is, or
/// lies inside, one of the input paths, after resolving every symbolic link
/// (we never overwrite what the user gave us to read, not even through a
/// link).
///
/// An input path that does not exist is a usage error too (exit 2), the same
/// in every command.
pub fn check_outputs(outputs: &[&Path], inputs: &[&Path]) -> Result<(), CliError> {
    check_inputs_exist(inputs)?;
    if outputs.iter().any(|o| is_stdout(o)) {
        return Err(usage(
            "this output does not take `-` (standard output): give it a file name",
        ));
    }
    let reaches: Vec<Vec<PathBuf>> = if outputs.is_empty() {
        Vec::new()
    } else {
        inputs.iter().map(|i| input_reach(i)).collect()
    };
    for (i, a) in outputs.iter().enumerate() {
        if a.is_dir() {
            return Err(usage(format!(
                "{} is a directory, expected a file path",
                a.display()
            )));
        }
        for (input, reach) in inputs.iter().zip(&reaches) {
            if let Some(msg) = output_hits_input(a, input, reach) {
                return Err(usage(msg));
            }
        }
        let parent = a.parent().filter(|q| !q.as_os_str().is_empty());
        if let Some(dir) = parent {
            if !dir.is_dir() {
                return Err(usage(format!(
                    "cannot write {}: directory {} does not exist",
                    a.display(),
                    dir.display()
                )));
            }
        }
        // Unwritable (read-only directory, /proc, …): refuse before any work,
        // so no output is committed before another one fails.
        affmetrics::io::AtomicFile::check_writable(a)
            .map_err(|e| usage(format!("cannot write {}: {e}", a.display())))?;
        for b in &outputs[..i] {
            if resolved(a) == resolved(b) {
                return Err(usage(format!(
                    "{} and {} are the same file, named as two different outputs",
                    b.display(),
                    a.display()
                )));
            }
        }
    }
    Ok(())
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
