//! The staging directory that makes a whole rescaled set appear at once.

use std::path::{Path, PathBuf};

use crate::error::{Error, Result};

/// A hidden directory inside the output directory that collects a set while
/// it is being made; [`Staging::commit`] moves its files into place, and
/// dropping it uncommitted removes it, so a failed run adds nothing.
///
/// It is named `.affmetrics-staging-<host>-<pid>-<random>`: one left by a
/// killed run is recognised ([`Staging::remove_stale`]) and removed by the
/// next run into the same folder.
#[derive(Debug)]
pub struct Staging {
    dir: tempfile::TempDir,
    out: PathBuf,
    created_out: bool,
}

impl Staging {
    /// Creates `out` if needed and a staging directory inside it.
    pub fn new(out: &Path) -> Result<Self> {
        let created_out = !out.exists();
        std::fs::create_dir_all(out).map_err(|e| Error::io(out, e))?;
        Self::remove_stale(out)?;
        let dir = tempfile::Builder::new()
            .prefix(&crate::io::owned_prefix(STAGING_PREFIX))
            .tempdir_in(out)
            .map_err(|e| Error::io(out, e))?;
        crate::io::register(dir.path());
        Ok(Self {
            dir,
            out: out.to_path_buf(),
            created_out,
        })
    }

    /// Removes the staging folders in `out` left by runs of this machine
    /// whose process is gone (killed, crashed); returns them.
    pub fn remove_stale(out: &Path) -> Result<Vec<PathBuf>> {
        Ok(crate::io::remove_stale(out, STAGING_PREFIX, ""))
    }

    /// Whether a file name is that of a staging folder (live or stale).
    pub fn is_staging_name(name: &std::ffi::OsStr) -> bool {
        name.to_str().is_some_and(|n| n.starts_with(STAGING_PREFIX))
    }

    /// Where to write.
    pub fn path(&self) -> &Path {
        self.dir.path()
    }

    /// Moves every staged file to the same relative path under the output
    /// directory (replacing a file of that name) and returns how many.
    ///
    /// A folder on the way that is a symbolic link (`OUT/x0.5 -> elsewhere`)
    /// is refused before anything moves: files are never written through a
    /// link, which could lead into the inputs.
    pub fn commit(self) -> Result<usize> {
        let root = self.dir.path();
        let mut files = Vec::new();
        for entry in walkdir::WalkDir::new(root).sort_by_file_name() {
            let entry = entry.map_err(|e| Error::io(root, e.into()))?;
            if entry.file_type().is_file() {
                let rel = entry.path().strip_prefix(root).unwrap_or(entry.path());
                files.push(rel.to_path_buf());
            }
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
        crate::io::unregister(root);
        Ok(moved)
    }

    /// Removes the staged files, and the output directory too if this run
    /// created it and it is empty.
    pub fn abandon(self) {
        let (out, created) = (self.out.clone(), self.created_out);
        crate::io::unregister(self.dir.path());
        drop(self.dir);
        if created {
            let _ = std::fs::remove_dir(&out);
        }
    }
}

/// Start of the staging folders' names.
const STAGING_PREFIX: &str = ".affmetrics-staging-";
