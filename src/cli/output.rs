//! Writing a command's outputs, all through [`OutputPlan`]: files
//! committed together (all or none), or the one document given `-` on
//! standard output, whose write errors are exit 1. Output folders (rescale,
//! overlay) are guarded through it and committed whole on their own.

use std::path::{Path, PathBuf};

use affmetrics::io::AtomicFile;
use affmetrics::report::Format;

use super::error::{CliError, usage};
use super::paths::{check_out_dir, check_outputs, is_stdout};
use super::run_args::SummaryOutputArgs;

/// A command's output flags split into the files to write and the one flag
/// (if any) given as `-`: its document takes standard output in place of
/// the table. Two flags given `-` is a usage error.
fn split_outputs<'a>(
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

/// Where a streamed output goes (see [`OutputPlan::sink`]): a file
/// committed with the others, or memory printed on standard output once
/// everything succeeded (so a failed run prints no partial document either).
pub enum OutputSink {
    /// A file, committed at the end.
    File(AtomicFile),
    /// Bytes for standard output.
    Stdout(Vec<u8>),
}

/// A command's outputs, from its flags to the end of the run: the one type
/// every command writes through. Built from the output flags and every
/// path the run reads, it refuses two flags given `-`, and any output that
/// would land on an input (see [`check_outputs`]), before any work; then
/// it gathers the documents and streamed files, and at the end commits
/// every file together (all or none) before printing the standard output
/// document through [`print_stdout`].
pub struct OutputPlan {
    /// The flag given as `-`, if any.
    stdout_flag: Option<&'static str>,
    /// Files to commit together (all or none).
    files: Vec<AtomicFile>,
    /// The document for standard output, in place of the table.
    stdout: Option<Vec<u8>>,
}

impl OutputPlan {
    /// The plan for the output `flags` (name, path given; `-` is standard
    /// output, for one flag at most) of a run that reads `inputs`: every
    /// positional input and every file or folder read through an option.
    pub fn new(
        flags: &[(&'static str, &Option<PathBuf>)],
        inputs: &[&Path],
    ) -> Result<Self, CliError> {
        let (files, stdout_flag) = split_outputs(flags)?;
        check_outputs(&files, inputs)?;
        Ok(OutputPlan {
            stdout_flag,
            files: Vec::new(),
            stdout: None,
        })
    }

    /// The plan for output files that do not take `-` (a usage error
    /// naming it), of a run that reads `inputs`.
    pub fn files_only(outputs: &[&Path], inputs: &[&Path]) -> Result<Self, CliError> {
        check_outputs(outputs, inputs)?;
        Ok(OutputPlan {
            stdout_flag: None,
            files: Vec::new(),
            stdout: None,
        })
    }

    /// Checks an output folder `out` of a run that reads `inputs` (see
    /// [`check_out_dir`]): the folder is written into a staging folder and
    /// committed whole, on its own; the files beside it go through a plan.
    pub fn check_folder(out: &Path, inputs: &[&Path], force: bool) -> Result<(), CliError> {
        check_out_dir(out, inputs, force)
    }

    /// The flag given as `-` (standard output), if any.
    pub fn stdout_flag(&self) -> Option<&'static str> {
        self.stdout_flag
    }

    /// Whether a document for standard output has been added (it then
    /// takes standard output in place of the table).
    pub fn has_stdout_document(&self) -> bool {
        self.stdout.is_some()
    }

    /// A streamed output for `path` (`-`: standard output), to hand back
    /// with [`OutputPlan::add_sink`] once finished.
    pub fn sink(&self, path: &Path) -> Result<OutputSink, CliError> {
        if is_stdout(path) {
            Ok(OutputSink::Stdout(Vec::new()))
        } else {
            Ok(OutputSink::File(AtomicFile::create(path)?))
        }
    }

    /// Adds the document `bytes` for `path` (`-`: standard output).
    pub fn add(&mut self, path: &Path, bytes: Vec<u8>) -> Result<(), CliError> {
        if is_stdout(path) {
            self.stdout = Some(bytes);
        } else {
            self.files.push(new_output(path, &bytes)?);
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

    /// Makes every file ready to commit (written and synced) without
    /// committing it, so that a folder committed before the files fails
    /// for lack of space before anything lands.
    pub fn prepare(&mut self) -> Result<(), CliError> {
        for f in &mut self.files {
            f.prepare()?;
        }
        Ok(())
    }

    /// Commits every file (all or none); what is left to print.
    pub fn commit(self) -> Result<Committed, CliError> {
        affmetrics::io::commit_all(self.files)?;
        Ok(Committed {
            stdout: self.stdout,
        })
    }

    /// Commits every file (all or none), then prints the standard output
    /// document, or else `text()` if it gives one. Returns whether `text`
    /// was printed.
    pub fn finish(self, text: impl FnOnce() -> Option<String>) -> Result<bool, CliError> {
        self.commit()?.print(text)
    }

    /// Adds the JSON summary of `--json` (a file, or `-`: the JSON takes
    /// standard output), then finishes, printing the summary in the format
    /// asked for, followed by `tail()`, unless a document took standard
    /// output.
    pub fn finish_summary(
        mut self,
        summary: &affmetrics::Summary,
        output: &SummaryOutputArgs,
        info: &affmetrics::report::RunInfo,
        tail: impl FnOnce() -> String,
    ) -> Result<(), CliError> {
        let table = output.table();
        if let Some(p) = &output.json {
            let text = affmetrics::report::render(summary, Format::Json, table, info);
            self.add(p, text.into_bytes())?;
        }
        self.finish(|| {
            let text = affmetrics::report::render(summary, output.format.into(), table, info);
            Some(text + &tail())
        })
        .map(|_| ())
    }
}

/// The outputs once every file is committed: the standard output
/// document, if a flag was given `-`.
pub struct Committed {
    stdout: Option<Vec<u8>>,
}

impl Committed {
    /// Prints the standard output document, or else `text()` if it gives
    /// one. Returns whether `text` was printed.
    pub fn print(self, text: impl FnOnce() -> Option<String>) -> Result<bool, CliError> {
        if let Some(doc) = self.stdout {
            print_stdout(&doc)?;
            return Ok(false);
        }
        match text() {
            Some(t) => print_stdout(t.as_bytes()).map(|()| true),
            None => Ok(false),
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

/// Writes `bytes` to standard output and flushes it. A write error (a full
/// disk behind `> file`, `> /dev/full`, a closed terminal) is exit 1 naming
/// standard output, so a lost document is never reported as success; a
/// closed pipe (`| head`) ends the output quietly, as `rg` and `grep` do:
/// the reader asked for no more.
fn print_stdout(bytes: &[u8]) -> Result<(), CliError> {
    use std::io::Write;
    let mut out = std::io::stdout().lock();
    match out.write_all(bytes).and_then(|()| out.flush()) {
        Err(e) if e.kind() != std::io::ErrorKind::BrokenPipe => Err(CliError::Data(
            anyhow::anyhow!("cannot write to standard output: {e}"),
        )),
        _ => Ok(()),
    }
}

/// An output file holding `bytes`, not yet committed (see
/// [`affmetrics::io::commit_all`]).
fn new_output(path: &Path, bytes: &[u8]) -> Result<AtomicFile, CliError> {
    use std::io::Write;
    let mut f = AtomicFile::create(path)?;
    f.write_all(bytes)
        .map_err(|e| CliError::from(affmetrics::Error::io(path, e)))?;
    Ok(f)
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::io::Write;

    #[test]
    fn two_flags_given_dash_are_a_usage_error_naming_both() {
        let dash = Some(PathBuf::from("-"));
        let Err(e) = OutputPlan::new(&[("--json", &dash), ("--per-image", &dash)], &[]) else {
            panic!("two `-` accepted")
        };
        assert_eq!(e.exit_code(), 2);
        assert!(e.to_string().contains("--json - and --per-image -"), "{e}");
    }

    #[test]
    fn an_output_onto_a_read_path_is_refused_before_any_work() {
        let d = tempfile::tempdir().unwrap();
        let map = d.path().join("m.csv");
        std::fs::write(&map, "0,0\n").unwrap();
        let json = Some(map.clone());
        let Err(e) = OutputPlan::new(&[("--json", &json)], &[&map]) else {
            panic!("output onto an input accepted")
        };
        assert_eq!(e.exit_code(), 2);
        assert!(
            e.to_string().contains("refusing to overwrite the input"),
            "{e}"
        );
        assert_eq!(std::fs::read_to_string(&map).unwrap(), "0,0\n");
    }

    #[test]
    fn files_land_together_at_the_commit_and_the_dash_document_is_kept_for_stdout() {
        let d = tempfile::tempdir().unwrap();
        let (a, b) = (Some(d.path().join("a.csv")), Some(d.path().join("b.csv")));
        let dash = Some(PathBuf::from("-"));
        let flags = [("--a", &a), ("--b", &b), ("--c", &dash)];
        let mut plan = OutputPlan::new(&flags, &[]).unwrap();
        assert_eq!(plan.stdout_flag(), Some("--c"));
        plan.add(a.as_deref().unwrap(), b"one".to_vec()).unwrap();
        let mut sink = plan.sink(b.as_deref().unwrap()).unwrap();
        sink.write_all(b"two").unwrap();
        plan.add_sink(sink);
        assert!(!plan.has_stdout_document());
        plan.add(Path::new("-"), b"doc".to_vec()).unwrap();
        assert!(plan.has_stdout_document());
        plan.prepare().unwrap();
        assert!(!a.as_deref().unwrap().exists() && !b.as_deref().unwrap().exists());
        let committed = plan.commit().unwrap();
        assert_eq!(std::fs::read(a.unwrap()).unwrap(), b"one");
        assert_eq!(std::fs::read(b.unwrap()).unwrap(), b"two");
        assert_eq!(committed.stdout.as_deref(), Some(&b"doc"[..]));
    }
}
