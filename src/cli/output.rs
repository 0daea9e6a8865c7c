//! Writing a command's outputs: files committed together (all or none),
//! or the one document given `-` on standard output, whose write errors
//! are exit 1.

use std::path::{Path, PathBuf};

use affmetrics::report::Format;

use affmetrics::io::AtomicFile;

use super::error::{CliError, usage};
use super::paths::check_outputs;
use super::run_args::SummaryOutputArgs;

/// Writes the JSON summary file (if asked) together with the command's
/// other output files `others` — all of them or none — and then prints the
/// summary in `format` on stdout.
pub fn write_summary_outputs(
    summary: &affmetrics::Summary,
    output: &SummaryOutputArgs,
    info: &affmetrics::report::RunInfo,
    others: Vec<affmetrics::io::AtomicFile>,
) -> Result<(), CliError> {
    write_outputs(summary, output, info, others, None).map(|_| ())
}

/// Like [`write_summary_outputs`], but `stdout_doc` (the document of an
/// output flag given as `-`) takes standard output in place of the table.
/// Returns whether the table (or `--json -`) was printed.
pub fn write_outputs(
    summary: &affmetrics::Summary,
    output: &SummaryOutputArgs,
    info: &affmetrics::report::RunInfo,
    others: Vec<affmetrics::io::AtomicFile>,
    stdout_doc: Option<Vec<u8>>,
) -> Result<bool, CliError> {
    let (format, table, json) = (output.format, output.table(), output.json.as_deref());
    let mut files = others;
    let to_stdout = json.is_some_and(is_stdout);
    if let Some(p) = json.filter(|p| !is_stdout(p)) {
        let text = affmetrics::report::render(summary, Format::Json, table, info);
        files.push(new_output(p, text.as_bytes())?);
    }
    affmetrics::io::commit_all(files)?;
    if let Some(doc) = stdout_doc {
        print_stdout(&doc)?;
        return Ok(false);
    }
    // `--json -`: the JSON document takes standard output, instead of the table.
    let format = if to_stdout {
        Format::Json
    } else {
        format.into()
    };
    let text = affmetrics::report::render(summary, format, table, info);
    print_stdout(text.as_bytes())?;
    Ok(!to_stdout)
}

/// An output file holding `bytes`, not yet committed (see
/// [`affmetrics::io::commit_all`]).
pub fn new_output(path: &Path, bytes: &[u8]) -> Result<affmetrics::io::AtomicFile, CliError> {
    use std::io::Write;
    let mut f = affmetrics::io::AtomicFile::create(path)?;
    f.write_all(bytes)
        .map_err(|e| CliError::from(affmetrics::Error::io(path, e)))?;
    Ok(f)
}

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

    /// Commits every file (all or none), then prints the standard output
    /// document, or else `text()` if it gives one. Returns whether `text`
    /// was printed.
    pub fn finish(self, text: impl FnOnce() -> Option<String>) -> Result<bool, CliError> {
        affmetrics::io::commit_all(self.files)?;
        if let Some(doc) = self.stdout {
            print_stdout(&doc)?;
            return Ok(false);
        }
        match text() {
            Some(t) => print_stdout(t.as_bytes()).map(|()| true),
            None => Ok(false),
        }
    }

    /// Adds the JSON summary of `--json` (a file, or `-`: the JSON takes
    /// standard output), then finishes, printing the summary in the format
    /// asked for unless a document took standard output. Returns whether
    /// the summary was printed in that format.
    pub fn finish_summary(
        mut self,
        summary: &affmetrics::Summary,
        output: &SummaryOutputArgs,
        info: &affmetrics::report::RunInfo,
    ) -> Result<bool, CliError> {
        let table = output.table();
        if let Some(p) = &output.json {
            let text = affmetrics::report::render(summary, Format::Json, table, info);
            self.add(p, text.into_bytes())?;
        }
        self.finish(|| {
            Some(affmetrics::report::render(
                summary,
                output.format.into(),
                table,
                info,
            ))
        })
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
