//! Where outputs may go: every path resolved through its links (and
//! compared by device and inode) so that no output lands on an input, a
//! link into one, or a bind mount of one. Every front door (the command
//! line, Python's `score()`) checks its output files here before any work.

use std::path::{Path, PathBuf};

use super::{AtomicFile, resolved};
use crate::error::{Error, Result};

/// An input path that does not exist is an error naming it (and saying
/// when it is a link whose target is missing).
pub fn check_inputs_exist(inputs: &[&Path]) -> Result<()> {
    for input in inputs {
        if !input.exists() {
            let dangling = std::fs::symlink_metadata(input).is_ok();
            return Err(Error::Config(format!(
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

/// Checks, before any work, that the output files can be written and that
/// writing them harms nothing the run reads: every input exists; no output
/// is a folder, is or lies inside an input (after resolving every symbolic
/// link, also those inside input folders: we never overwrite what the user
/// gave us to read, not even through a link); each output's folder exists
/// and is writable; no two outputs are the same file. Every failure is an
/// [`Error::Config`] naming the paths.
///
/// ```
/// # let dir = tempfile::tempdir().unwrap();
/// let input = dir.path().join("gt");
/// std::fs::create_dir(&input).unwrap();
/// let inside = input.join("out.csv");
/// let err = affmetrics::io::check_outputs(&[&inside], &[&input]).unwrap_err();
/// assert!(err.to_string().contains("inside the input directory"));
/// affmetrics::io::check_outputs(&[&dir.path().join("out.csv")], &[&input]).unwrap();
/// ```
pub fn check_outputs(outputs: &[&Path], inputs: &[&Path]) -> Result<()> {
    check_inputs_exist(inputs)?;
    let reaches: Vec<Vec<PathBuf>> = if outputs.is_empty() {
        Vec::new()
    } else {
        inputs.iter().map(|i| input_reach(i)).collect()
    };
    for (i, a) in outputs.iter().enumerate() {
        if a.is_dir() {
            return Err(Error::Config(format!(
                "{} is a directory, expected a file path",
                a.display()
            )));
        }
        for (input, reach) in inputs.iter().zip(&reaches) {
            if let Some(msg) = output_hits_input(a, input, reach) {
                return Err(Error::Config(msg));
            }
        }
        let parent = a.parent().filter(|q| !q.as_os_str().is_empty());
        if let Some(dir) = parent {
            if !dir.is_dir() {
                return Err(Error::Config(format!(
                    "cannot write {}: directory {} does not exist",
                    a.display(),
                    dir.display()
                )));
            }
        }
        // Unwritable (read-only directory, /proc, …): refuse before any work,
        // so no output is committed before another one fails.
        AtomicFile::check_writable(a)
            .map_err(|e| Error::Config(format!("cannot write {}: {e}", a.display())))?;
        for b in &outputs[..i] {
            if resolved(a) == resolved(b) {
                return Err(Error::Config(format!(
                    "{} and {} are the same file, named as two different outputs",
                    b.display(),
                    a.display()
                )));
            }
        }
    }
    Ok(())
}
