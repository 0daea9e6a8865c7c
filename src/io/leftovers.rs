//! Temporary files and folders of ours: naming them so that a later run can
//! tell a stale one (its process is gone) from a live one, and a registry of
//! the live ones so that an immediate exit (a second Ctrl-C) still removes
//! them.
//!
//! A temporary name is `<prefix><host>-<pid>-<random><suffix>`. It is stale
//! when `<host>` is this machine and no process `<pid>` runs here: the host
//! part keeps a run on one cluster node from removing the live files of a
//! run on another node writing into the same shared folder.

use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Mutex, PoisonError, RwLock};

/// Live temporary paths of this process (files and folders).
static LIVE: Mutex<Vec<PathBuf>> = Mutex::new(Vec::new());

/// This machine's host name, reduced to characters safe in a file name.
fn host() -> String {
    let raw = std::fs::read_to_string("/proc/sys/kernel/hostname")
        .or_else(|_| std::fs::read_to_string("/etc/hostname"))
        .unwrap_or_default();
    let clean: String = raw
        .trim()
        .chars()
        .map(|c| {
            if c.is_ascii_alphanumeric() || c == '.' {
                c
            } else {
                '_'
            }
        })
        .collect();
    if clean.is_empty() {
        "localhost".into()
    } else {
        clean
    }
}

/// `<prefix><host>-<pid>-`: the start of this process's temporary names.
pub(crate) fn owned_prefix(prefix: &str) -> String {
    format!("{prefix}{}-{}-", host(), std::process::id())
}

/// This machine's name as it appears in temporary names (for tests).
#[doc(hidden)]
pub fn host_tag() -> String {
    host()
}

/// Whether a process with this id runs on this machine. Where that cannot
/// be known, every process counts as running (nothing is removed).
fn running(pid: u32) -> bool {
    if pid == std::process::id() {
        return true;
    }
    if cfg!(target_os = "linux") {
        Path::new("/proc").join(pid.to_string()).exists()
    } else {
        true
    }
}

/// Whether the entry `name` is a temporary of ours (`prefix<host>-<pid>-
/// <random>suffix`, `random` six letters or digits as `tempfile` makes
/// them) left by a process of this machine that no longer runs. Any other
/// name, however close, is not ours and is never removed.
pub(crate) fn is_stale(name: &str, prefix: &str, suffix: &str) -> bool {
    let Some(rest) = name
        .strip_prefix(prefix)
        .and_then(|r| r.strip_suffix(suffix))
    else {
        return false;
    };
    let parts: Vec<&str> = rest.rsplitn(3, '-').collect();
    let [random, pid, host_part] = parts.as_slice() else {
        return false;
    };
    if random.len() != 6 || !random.chars().all(|c| c.is_ascii_alphanumeric()) {
        return false;
    }
    match pid.parse::<u32>() {
        Ok(pid) => *host_part == host() && !running(pid),
        Err(_) => false,
    }
}

/// Removes the stale temporaries (`prefix…suffix`) directly inside `dir`:
/// folders when `folders`, else regular files (a temporary file of ours is
/// never a folder, a staging folder never a file; links are never
/// followed or removed). Returns what was removed. Errors (a folder that
/// cannot be listed) are not reported here: the caller's own write reports
/// them.
pub(crate) fn remove_stale(dir: &Path, prefix: &str, suffix: &str, folders: bool) -> Vec<PathBuf> {
    let Ok(entries) = std::fs::read_dir(dir) else {
        return Vec::new();
    };
    let mut removed = Vec::new();
    for entry in entries.flatten() {
        let name = entry.file_name();
        let Some(name) = name.to_str() else { continue };
        if !is_stale(name, prefix, suffix) {
            continue;
        }
        let path = entry.path();
        let gone = match entry.file_type() {
            Ok(t) if t.is_dir() && folders => std::fs::remove_dir_all(&path).is_ok(),
            Ok(t) if t.is_file() && !folders => std::fs::remove_file(&path).is_ok(),
            _ => false,
        };
        if gone {
            removed.push(path);
        }
    }
    removed
}

/// Records a live temporary path of this process.
pub(crate) fn register(path: &Path) {
    if let Ok(mut live) = LIVE.lock() {
        live.push(path.to_path_buf());
    }
}

/// Forgets a temporary path (committed or removed).
pub(crate) fn unregister(path: &Path) {
    if let Ok(mut live) = LIVE.lock() {
        if let Some(i) = live.iter().rposition(|p| p == path) {
            live.swap_remove(i);
        }
    }
}

/// Held, shared, while a file is written into a temporary folder (see
/// [`write_in_temporary`]); [`remove_temporaries`] takes it alone.
static WRITING: RwLock<()> = RwLock::new(());

/// Set by [`remove_temporaries`]: no more writes into temporary folders.
static CLOSED: AtomicBool = AtomicBool::new(false);

/// Runs `write`, which writes one file into a temporary folder of this
/// process (a staging folder), unless [`remove_temporaries`] ran already
/// (then it is [`Error::Interrupted`](crate::error::Error::Interrupted) and
/// nothing is written). [`remove_temporaries`] waits for writes under way,
/// so no file (nor the parent folders a write creates) can appear in a
/// temporary folder after it was removed.
pub fn write_in_temporary<T>(
    write: impl FnOnce() -> crate::error::Result<T>,
) -> crate::error::Result<T> {
    let _shared = WRITING.read().unwrap_or_else(PoisonError::into_inner);
    if CLOSED.load(Ordering::SeqCst) {
        return Err(crate::error::Error::Interrupted);
    }
    write()
}

/// Removes every live temporary file and folder of this process, after the
/// writes into them under way have ended; later writes through
/// [`write_in_temporary`] are refused. Meant for an exit that skips
/// destructors (a second Ctrl-C or SIGTERM): nothing half-written is
/// left behind.
pub fn remove_temporaries() {
    let _alone = WRITING.write().unwrap_or_else(PoisonError::into_inner);
    CLOSED.store(true, Ordering::SeqCst);
    let paths = match LIVE.lock() {
        Ok(mut live) => std::mem::take(&mut *live),
        Err(_) => return,
    };
    for p in paths {
        match std::fs::symlink_metadata(&p) {
            Ok(m) if m.is_dir() => {
                let _ = std::fs::remove_dir_all(&p);
            }
            Ok(_) => {
                let _ = std::fs::remove_file(&p);
            }
            Err(_) => {}
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn stale_means_this_host_and_a_dead_process() {
        let me = owned_prefix(".affmetrics-");
        assert!(!is_stale(
            &format!("{me}abcdef.tmp"),
            ".affmetrics-",
            ".tmp"
        ));
        // pid 4294967295 never runs.
        let dead = format!(".affmetrics-{}-4294967295-abcdef.tmp", host());
        assert!(is_stale(&dead, ".affmetrics-", ".tmp"));
        // Another machine's file is never ours to remove.
        assert!(!is_stale(
            ".affmetrics-othernode-4294967295-abcdef.tmp",
            ".affmetrics-",
            ".tmp"
        ));
        // Not ours at all.
        assert!(!is_stale("results.json", ".affmetrics-", ".tmp"));
        // Names that only look like ours: never removed.
        assert!(!is_stale(".affmetrics-Ab3dE9.tmp", ".affmetrics-", ".tmp"));
        assert!(!is_stale(".affmetrics-preds.tmp", ".affmetrics-", ".tmp"));
        let long = format!(".affmetrics-{}-4294967295-abcdefg.tmp", host());
        assert!(!is_stale(&long, ".affmetrics-", ".tmp"));
    }
}
