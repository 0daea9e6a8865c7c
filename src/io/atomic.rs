//! Atomic output files: write to a temporary file beside the target, then
//! rename it into place, so an error or an interrupt never leaves a partial file.
//!
//! A target that is a symbolic link is written through: the file it points
//! to is replaced, the link stays. A target that exists but is not a regular
//! file (`/dev/stdout`, a named pipe) cannot be replaced by a rename; it is
//! written directly, once the content is complete.
//!
//! The temporary file is named `.affmetrics-<host>-<pid>-<random>.tmp`. One
//! left behind by a killed run (`kill -9`) is removed by the next run that
//! writes into the same folder; a second Ctrl-C removes the live ones before
//! the process exits (see [`remove_temporaries`](super::remove_temporaries)).

use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};

use tempfile::NamedTempFile;

use crate::error::{Error, Result};

/// A file being written atomically. Dropping it without [`AtomicFile::commit`]
/// removes the temporary file and leaves the target untouched.
#[derive(Debug)]
pub struct AtomicFile {
    target: PathBuf,
    sink: Sink,
}

#[derive(Debug)]
enum Sink {
    /// A temporary file renamed onto the (resolved) target at commit.
    Temp(BufWriter<NamedTempFile>, PathBuf),
    /// A special file (device, pipe): the content is kept in memory and
    /// written to it at commit.
    Special(Vec<u8>),
}

impl AtomicFile {
    /// Starts writing `target` (its directory must exist).
    pub fn create(target: &Path) -> Result<Self> {
        // A special file (device, pipe, /dev/stdout) is written directly; a
        // symbolic link to a regular file is followed, so the link survives.
        let resolved = match std::fs::metadata(target) {
            Ok(m) if m.is_dir() => {
                return Err(Error::io(
                    target,
                    std::io::Error::other("is a directory, expected a file path"),
                ));
            }
            Ok(m) if !m.is_file() => {
                return Ok(Self {
                    target: target.to_path_buf(),
                    sink: Sink::Special(Vec::new()),
                });
            }
            Ok(_)
                if std::fs::symlink_metadata(target).is_ok_and(|l| l.file_type().is_symlink()) =>
            {
                std::fs::canonicalize(target).map_err(|e| Error::io(target, e))?
            }
            _ => target.to_path_buf(),
        };
        let dir = match resolved.parent() {
            Some(p) if !p.as_os_str().is_empty() => p.to_path_buf(),
            _ => PathBuf::from("."),
        };
        super::leftovers::remove_stale(&dir, TEMP_PREFIX, TEMP_SUFFIX, false);
        let prefix = super::leftovers::owned_prefix(TEMP_PREFIX);
        let mut builder = tempfile::Builder::new();
        builder.prefix(&prefix).suffix(TEMP_SUFFIX);
        // Temporary files are private (0600) by default. A new output file
        // gets the usual permissions (0666 less the umask); a file that is
        // replaced keeps its own (a private file stays private).
        #[cfg(unix)]
        {
            use std::os::unix::fs::PermissionsExt;
            match std::fs::metadata(&resolved) {
                Ok(m) if m.is_file() => {
                    builder.permissions(m.permissions());
                }
                _ => {
                    builder.permissions(std::fs::Permissions::from_mode(0o666));
                }
            }
        }
        let tmp = builder.tempfile_in(&dir).map_err(|e| {
            Error::io(
                target,
                std::io::Error::new(
                    e.kind(),
                    format!("cannot create a file in {}: {e}", dir.display()),
                ),
            )
        })?;
        // A replaced file keeps its owner too (when we may set it: as root,
        // or when it is ours anyway).
        #[cfg(unix)]
        if let Ok(m) = std::fs::metadata(&resolved) {
            use std::os::unix::fs::MetadataExt;
            if m.is_file() {
                let _ = std::os::unix::fs::chown(tmp.path(), Some(m.uid()), Some(m.gid()));
            }
        }
        super::leftovers::register(tmp.path());
        Ok(Self {
            target: target.to_path_buf(),
            sink: Sink::Temp(BufWriter::with_capacity(1 << 16, tmp), resolved),
        })
    }

    /// Checks that `target` can be written, without leaving anything behind
    /// (used to refuse a run before it starts rather than after it).
    pub fn check_writable(target: &Path) -> Result<()> {
        drop(Self::create(target)?);
        Ok(())
    }

    /// The path this file will have once committed.
    pub fn target(&self) -> &Path {
        &self.target
    }

    /// Does everything of [`AtomicFile::commit`] that can fail for lack of
    /// space: flushes and syncs the temporary file, or writes a special file
    /// (which then needs nothing more). After it, `commit` only renames.
    pub fn prepare(&mut self) -> Result<()> {
        match &mut self.sink {
            Sink::Temp(w, _) => {
                w.flush().map_err(|e| Error::io(&self.target, e))?;
                w.get_ref()
                    .as_file()
                    .sync_all()
                    .map_err(|e| Error::io(&self.target, e))
            }
            Sink::Special(bytes) => {
                if bytes.is_empty() {
                    return Ok(());
                }
                let bytes = std::mem::take(bytes);
                let mut out = std::fs::OpenOptions::new()
                    .write(true)
                    .open(&self.target)
                    .map_err(|e| Error::io(&self.target, e))?;
                out.write_all(&bytes)
                    .map_err(|e| Error::io(&self.target, e))
            }
        }
    }

    /// Flushes and renames the temporary file onto the target (or writes a
    /// special file).
    pub fn commit(mut self) -> Result<()> {
        let target = std::mem::take(&mut self.target);
        let sink = std::mem::replace(&mut self.sink, Sink::Special(Vec::new()));
        match sink {
            Sink::Temp(writer, resolved) => {
                let tmp_path = writer.get_ref().path().to_path_buf();
                let tmp = writer.into_inner().map_err(|e| {
                    super::leftovers::unregister(&tmp_path);
                    Error::io(&target, e.into_error())
                })?;
                let _registered = Unregister(tmp_path);
                tmp.as_file()
                    .sync_all()
                    .map_err(|e| Error::io(&target, e))?;
                tmp.persist(&resolved)
                    .map_err(|e| Error::io(&target, e.error))?;
            }
            Sink::Special(bytes) if bytes.is_empty() => {}
            Sink::Special(bytes) => {
                let mut f = std::fs::OpenOptions::new()
                    .write(true)
                    .open(&target)
                    .map_err(|e| Error::io(&target, e))?;
                f.write_all(&bytes).map_err(|e| Error::io(&target, e))?;
            }
        }
        Ok(())
    }
}

/// Forgets a temporary file's registration when it goes out of scope (the
/// file itself is persisted or removed by `NamedTempFile`).
struct Unregister(PathBuf);

impl Drop for Unregister {
    fn drop(&mut self) {
        super::leftovers::unregister(&self.0);
    }
}

impl Drop for AtomicFile {
    fn drop(&mut self) {
        if let Sink::Temp(w, _) = &self.sink {
            // Removed before it is forgotten, so that an exit in between (a
            // second signal) still finds it registered and removes it.
            let path = w.get_ref().path();
            let _ = std::fs::remove_file(path);
            super::leftovers::unregister(path);
        }
    }
}

/// Start of our temporary file names.
const TEMP_PREFIX: &str = ".affmetrics-";
/// End of our temporary file names.
const TEMP_SUFFIX: &str = ".tmp";

impl Write for AtomicFile {
    fn write(&mut self, buf: &[u8]) -> std::io::Result<usize> {
        match &mut self.sink {
            Sink::Temp(w, _) => w.write(buf),
            Sink::Special(v) => v.write(buf),
        }
    }
    fn flush(&mut self) -> std::io::Result<()> {
        match &mut self.sink {
            Sink::Temp(w, _) => w.flush(),
            Sink::Special(_) => Ok(()),
        }
    }
}

/// Commits several files together: all of them or none. Every temporary
/// file is flushed and synced first (where a full disk shows), then the
/// special files are written, and only then is every temporary file
/// renamed into place (a rename within a folder does not run out of space).
/// On an error, the files not yet renamed are removed and none of the
/// targets changes.
pub fn commit_all(files: Vec<AtomicFile>) -> Result<()> {
    let mut files = files;
    for f in files
        .iter_mut()
        .filter(|f| matches!(f.sink, Sink::Temp(..)))
    {
        f.prepare()?;
    }
    for f in files
        .iter_mut()
        .filter(|f| matches!(f.sink, Sink::Special(..)))
    {
        f.prepare()?;
    }
    for f in files {
        f.commit()?;
    }
    Ok(())
}

/// Writes `bytes` to `target` atomically.
pub fn write_atomic(target: &Path, bytes: &[u8]) -> Result<()> {
    let mut f = AtomicFile::create(target)?;
    f.write_all(bytes).map_err(|e| Error::io(target, e))?;
    f.commit()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn symlinks_are_written_through_and_errors_leave_nothing() {
        let d = tempfile::tempdir().unwrap();
        let real = d.path().join("real.json");
        std::fs::write(&real, "old").unwrap();
        #[cfg(unix)]
        {
            let link = d.path().join("link.json");
            std::os::unix::fs::symlink(&real, &link).unwrap();
            write_atomic(&link, b"new").unwrap();
            assert!(
                std::fs::symlink_metadata(&link)
                    .unwrap()
                    .file_type()
                    .is_symlink()
            );
            assert_eq!(std::fs::read_to_string(&real).unwrap(), "new");
            // A special file is written, not replaced.
            write_atomic(Path::new("/dev/null"), b"x").unwrap();
            assert!(!std::fs::metadata("/dev/null").unwrap().is_file());
        }
        let f = AtomicFile::create(&d.path().join("never.json")).unwrap();
        drop(f);
        let names: Vec<_> = std::fs::read_dir(d.path())
            .unwrap()
            .map(|e| e.unwrap().file_name())
            .collect();
        assert!(!names.iter().any(|n| n.to_string_lossy().contains("never")));
        assert!(
            !names
                .iter()
                .any(|n| n.to_string_lossy().starts_with(".affmetrics-"))
        );
    }
}
