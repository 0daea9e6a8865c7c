//! The staging directory that makes a whole rescaled set appear at once.

use std::path::{Path, PathBuf};

use crate::error::{Error, Result};

/// A hidden directory that collects a set while it is being made;
/// [`Staging::commit`] puts it in place, and dropping it uncommitted removes
/// it, so a failed or interrupted run adds nothing.
///
/// When the output directory does not exist or is empty, the staging
/// directory is made beside it and committed by one `rename`: the whole set
/// appears at once, even if the process is killed at any moment. When it
/// holds files already (`rescale --force`), the staging directory is made
/// inside it and its files are moved into place one by one (each file
/// appears whole).
///
/// It is named `.affmetrics-staging-<host>-<pid>-<random>`: one left by a
/// killed run is recognised ([`Staging::remove_stale`]) and removed by the
/// next run into the same folder.
#[derive(Debug)]
pub struct Staging {
    dir: tempfile::TempDir,
    out: PathBuf,
    /// The staging directory becomes `out` itself (one rename).
    whole: bool,
}

impl Staging {
    /// Prepares staging for the output directory `out` (creating its parent
    /// folders if needed).
    pub fn new(out: &Path) -> Result<Self> {
        let empty = match std::fs::read_dir(out) {
            Ok(mut entries) => entries.next().is_none(),
            Err(_) => !out.exists(),
        };
        let parent = match out.parent() {
            Some(p) if !p.as_os_str().is_empty() => p.to_path_buf(),
            _ => PathBuf::from("."),
        };
        let builder = |dir: &Path| {
            Self::remove_stale(dir)?;
            let made = tempfile::Builder::new()
                .prefix(&crate::io::owned_prefix(STAGING_PREFIX))
                .tempdir_in(dir)
                .map_err(|e| Error::io(dir, e))?;
            crate::io::register(made.path());
            Ok::<_, Error>(made)
        };
        // A link named as OUT would be replaced by the rename, not followed.
        let link = std::fs::symlink_metadata(out).is_ok_and(|m| m.file_type().is_symlink());
        if empty && !link && std::fs::create_dir_all(&parent).is_ok() {
            if let Ok(dir) = builder(&parent) {
                return Ok(Self {
                    dir,
                    out: out.to_path_buf(),
                    whole: true,
                });
            }
        }
        std::fs::create_dir_all(out).map_err(|e| Error::io(out, e))?;
        let dir = builder(out)?;
        Ok(Self {
            dir,
            out: out.to_path_buf(),
            whole: false,
        })
    }

    /// Removes the staging folders directly in `dir` left by runs of this
    /// machine whose process is gone (killed, crashed); returns them.
    pub fn remove_stale(dir: &Path) -> Result<Vec<PathBuf>> {
        Ok(crate::io::remove_stale(dir, STAGING_PREFIX, "", true))
    }

    /// Whether a file name is that of a staging folder (live or stale).
    pub fn is_staging_name(name: &std::ffi::OsStr) -> bool {
        name.to_str().is_some_and(|n| n.starts_with(STAGING_PREFIX))
    }

    /// Where to write.
    pub fn path(&self) -> &Path {
        self.dir.path()
    }

    /// Puts every staged file at the same relative path under the output
    /// directory and returns how many.
    ///
    /// Into a missing or empty output directory this is one rename. Into a
    /// directory that holds files, each file is moved (replacing a file of
    /// that name); a folder on the way that is a symbolic link (`OUT/x0.5 ->
    /// elsewhere`) is refused before anything moves: files are never written
    /// through a link, which could lead into the inputs.
    pub fn commit(self) -> Result<usize> {
        let root = self.dir.path().to_path_buf();
        let mut files = Vec::new();
        for entry in walkdir::WalkDir::new(&root).sort_by_file_name() {
            let entry = entry.map_err(|e| Error::io(&root, e.into()))?;
            if entry.file_type().is_file() {
                let rel = entry.path().strip_prefix(&root).unwrap_or(entry.path());
                files.push(rel.to_path_buf());
            }
        }
        if self.whole {
            // An empty directory is replaced by the rename; one that gained
            // files meanwhile makes the rename fail, and nothing moves.
            std::fs::rename(&root, &self.out).map_err(|e| {
                if matches!(
                    e.kind(),
                    std::io::ErrorKind::DirectoryNotEmpty | std::io::ErrorKind::AlreadyExists
                ) {
                    Error::Config(format!(
                        "the output directory {} was filled by another process while this run worked; nothing was written (run again, with --force to write into it)",
                        self.out.display()
                    ))
                } else {
                    Error::io(&self.out, e)
                }
            })?;
            let _ = self.dir.keep();
            crate::io::unregister(&root);
            return Ok(files.len());
        }
        // Every folder between OUT and a target must be a real folder.
        for rel in &files {
            let mut dir = self.out.clone();
            for part in rel.parent().into_iter().flat_map(Path::components) {
                dir.push(part);
                if std::fs::symlink_metadata(&dir).is_ok_and(|m| m.file_type().is_symlink()) {
                    return Err(Error::Config(format!(
                        "refusing to write {} through the symbolic link {}: remove the link or choose another output directory",
                        self.out.join(rel).display(),
                        dir.display()
                    )));
                }
            }
        }
        let mut moved = 0;
        for rel in &files {
            let target = self.out.join(rel);
            if let Some(dir) = target.parent() {
                std::fs::create_dir_all(dir).map_err(|e| Error::io(dir, e))?;
            }
            std::fs::rename(root.join(rel), &target).map_err(|e| Error::io(&target, e))?;
            moved += 1;
        }
        crate::io::unregister(&root);
        Ok(moved)
    }

    /// Removes the staged files.
    pub fn abandon(self) {
        // Removed before it is forgotten, so that an exit during the
        // removal (a second signal) still finds it registered and finishes.
        let path = self.dir.path().to_path_buf();
        let _ = self.dir.close();
        crate::io::unregister(&path);
    }
}

/// Start of the staging folders' names.
const STAGING_PREFIX: &str = ".affmetrics-staging-";
