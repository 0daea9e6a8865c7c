//! Where outputs may go: every path resolved through its links (and
//! compared by device and inode) so that no output lands on an input, a
//! link into one, or a bind mount of one. Exit 2 names both paths.

use std::path::{Path, PathBuf};

use super::common::{CliError, usage};

/// Whether an output path means standard output (`-`).
pub fn is_stdout(p: &Path) -> bool {
    p.as_os_str() == "-"
}

/// The `--json` output as a file to write, `None` when it is absent or `-`
/// (standard output, written instead of the table).
pub fn json_file(json: &Option<PathBuf>) -> Option<PathBuf> {
    json.clone().filter(|p| !is_stdout(p))
}

/// A command's output flags split into the files to write and the one flag
/// (if any) given as `-`: its document takes standard output in place of
/// the table. Two flags given `-` is a usage error.
pub fn split_outputs<'a>(
    flags: &[(&'static str, &'a Option<PathBuf>)],
) -> Result<(Vec<&'a Path>, Option<&'static str>), CliError> {
    let mut files = Vec::new();
    let mut stdout: Option<&'static str> = None;
    for (flag, path) in flags {
        let Some(p) = path else { continue };
        if !is_stdout(p) {
            files.push(p.as_path());
        } else if let Some(first) = stdout {
            return Err(usage(format!(
                "{first} - and {flag} - both ask for standard output; give one of them a file name"
            )));
        } else {
            stdout = Some(flag);
        }
    }
    Ok((files, stdout))
}

/// Where a streamed output goes: a file committed with the others, or
/// memory printed on standard output once everything succeeded (so a failed
/// run prints no partial document either).
pub enum OutputSink {
    /// A file, committed at the end.
    File(affmetrics::io::AtomicFile),
    /// Bytes for standard output.
    Stdout(Vec<u8>),
}

impl OutputSink {
    /// A sink for `path` (`-` is standard output).
    pub fn create(path: &Path) -> Result<Self, CliError> {
        if is_stdout(path) {
            Ok(OutputSink::Stdout(Vec::new()))
        } else {
            Ok(OutputSink::File(affmetrics::io::AtomicFile::create(path)?))
        }
    }
}

/// The outputs of a command, gathered before any is committed: the files,
/// and the document of the one flag given as `-`.
#[derive(Default)]
pub struct Outputs {
    /// Files to commit together (all or none).
    pub files: Vec<affmetrics::io::AtomicFile>,
    /// The document for standard output, in place of the table.
    pub stdout: Option<Vec<u8>>,
}

impl Outputs {
    /// Adds the document `bytes` for `path` (`-`: standard output).
    pub fn add(&mut self, path: &Path, bytes: Vec<u8>) -> Result<(), CliError> {
        if is_stdout(path) {
            self.stdout = Some(bytes);
        } else {
            self.files.push(super::common::new_output(path, &bytes)?);
        }
        Ok(())
    }

    /// Adds a finished streamed output.
    pub fn add_sink(&mut self, sink: OutputSink) {
        match sink {
            OutputSink::File(f) => self.files.push(f),
            OutputSink::Stdout(b) => self.stdout = Some(b),
        }
    }
}

impl std::io::Write for OutputSink {
    fn write(&mut self, buf: &[u8]) -> std::io::Result<usize> {
        match self {
            OutputSink::File(f) => f.write(buf),
            OutputSink::Stdout(b) => b.write(buf),
        }
    }
    fn flush(&mut self) -> std::io::Result<()> {
        match self {
            OutputSink::File(f) => f.flush(),
            OutputSink::Stdout(b) => b.flush(),
        }
    }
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

/// Writes `bytes` to standard output and flushes it. A write error (a full
/// disk behind `> file`, `> /dev/full`, a closed terminal) is exit 1 naming
/// standard output, so a lost document is never reported as success; a
/// closed pipe (`| head`) ends the output quietly, as `rg` and `grep` do:
/// the reader asked for no more.
pub fn print_stdout(bytes: &[u8]) -> Result<(), CliError> {
    use std::io::Write;
    let mut out = std::io::stdout().lock();
    match out.write_all(bytes).and_then(|()| out.flush()) {
        Err(e) if e.kind() != std::io::ErrorKind::BrokenPipe => Err(CliError::Data(
            anyhow::anyhow!("cannot write to standard output: {e}"),
        )),
        _ => Ok(()),
    }
}
