//! The staging directory that makes a whole rescaled set appear at once.

use std::path::{Path, PathBuf};

use crate::error::{Error, Result};

/// A hidden directory inside the output directory that collects a set while
/// it is being made; [`Staging::commit`] moves its files into place, and
/// dropping it uncommitted removes it, so a failed run adds nothing.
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
        let dir = tempfile::Builder::new()
            .prefix(".affmetrics-staging-")
            .tempdir_in(out)
            .map_err(|e| Error::io(out, e))?;
        Ok(Self {
            dir,
            out: out.to_path_buf(),
            created_out,
        })
    }

    /// Where to write.
    pub fn path(&self) -> &Path {
        self.dir.path()
    }

    /// Moves every staged file to the same relative path under the output
    /// directory (replacing a file of that name) and returns how many.
    pub fn commit(self) -> Result<usize> {
        let root = self.dir.path();
        let mut moved = 0;
        for entry in walkdir::WalkDir::new(root).sort_by_file_name() {
            let entry = entry.map_err(|e| Error::io(root, e.into()))?;
            if !entry.file_type().is_file() {
                continue;
            }
            let rel = entry.path().strip_prefix(root).unwrap_or(entry.path());
            let target = self.out.join(rel);
            if let Some(dir) = target.parent() {
                std::fs::create_dir_all(dir).map_err(|e| Error::io(dir, e))?;
            }
            std::fs::rename(entry.path(), &target).map_err(|e| Error::io(&target, e))?;
            moved += 1;
        }
        Ok(moved)
    }

    /// Removes the staged files, and the output directory too if this run
    /// created it and it is empty.
    pub fn abandon(self) {
        let (out, created) = (self.out.clone(), self.created_out);
        drop(self.dir);
        if created {
            let _ = std::fs::remove_dir(&out);
        }
    }
}
