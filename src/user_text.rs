//! Reading the small text files a user writes by hand (label maps, class
//! name lists): regular files only, bounded in size, UTF-8 with an optional
//! byte-order mark (as Excel and Notepad save them).

use std::io::Read;
use std::path::Path;

use crate::error::{Error, Result};

/// Reads the user-written text file `path` (`what` names its role in
/// messages, e.g. "label map"): a directory, a FIFO, a device or a socket is
/// refused before anything is read, a file larger than `max_bytes` is
/// refused after at most `max_bytes + 1` bytes were read, and a leading
/// UTF-8 byte-order mark is dropped.
///
pub(crate) fn read_user_text(path: &Path, max_bytes: u64, what: &str) -> Result<String> {
    let meta = std::fs::metadata(path).map_err(|e| Error::io(path, e))?;
    if meta.is_dir() {
        return Err(Error::format(
            path,
            format!("is a directory: the {what} must be a file"),
        ));
    }
    if !meta.is_file() {
        return Err(Error::format(
            path,
            format!("is not a regular file (a FIFO, device or socket): the {what} must be a file"),
        ));
    }
    if meta.len() > max_bytes {
        return Err(too_large(path, max_bytes, what));
    }
    let file = std::fs::File::open(path).map_err(|e| Error::io(path, e))?;
    let mut bytes = Vec::new();
    // A file that grows while it is read (or a /proc file whose size says
    // 0) still stops at the bound.
    file.take(max_bytes.saturating_add(1))
        .read_to_end(&mut bytes)
        .map_err(|e| Error::io(path, e))?;
    if bytes.len() as u64 > max_bytes {
        return Err(too_large(path, max_bytes, what));
    }
    let body = bytes.strip_prefix(b"\xEF\xBB\xBF").unwrap_or(&bytes);
    match std::str::from_utf8(body) {
        Ok(s) if s.contains('\0') => Err(Error::format(
            path,
            format!("holds a NUL byte: the {what} must be plain text"),
        )),
        Ok(s) => Ok(s.to_string()),
        Err(e) => Err(Error::format(
            path,
            format!(
                "is not UTF-8 text (invalid byte at offset {}): save the {what} as UTF-8",
                e.valid_up_to() + (bytes.len() - body.len())
            ),
        )),
    }
}

fn too_large(path: &Path, max_bytes: u64, what: &str) -> Error {
    Error::format(
        path,
        format!("is larger than {max_bytes} bytes, more than any {what} needs"),
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn non_regular_files_and_endless_streams_are_refused_by_name() {
        let e = read_user_text(Path::new("/dev/zero"), 100, "label map")
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("/dev/zero") && e.contains("not a regular file"),
            "{e}"
        );
        let d = tempfile::tempdir().unwrap();
        let e = read_user_text(d.path(), 100, "label map")
            .unwrap_err()
            .to_string();
        assert!(e.contains("is a directory"), "{e}");
        let big = d.path().join("big.csv");
        std::fs::write(&big, vec![b'1'; 101]).unwrap();
        let e = read_user_text(&big, 100, "label map")
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("big.csv") && e.contains("larger than 100"),
            "{e}"
        );
        let nul = d.path().join("nul.csv");
        std::fs::write(&nul, b"7,0\n\0\n").unwrap();
        let e = read_user_text(&nul, 100, "label map")
            .unwrap_err()
            .to_string();
        assert!(e.contains("NUL"), "{e}");
        let bom = d.path().join("bom.txt");
        std::fs::write(&bom, "\u{feff}bg\ncup\n").unwrap();
        assert_eq!(
            read_user_text(&bom, 100, "class name file").unwrap(),
            "bg\ncup\n"
        );
        let latin = d.path().join("latin.txt");
        std::fs::write(&latin, b"caf\xe9\n").unwrap();
        let e = read_user_text(&latin, 100, "class name file")
            .unwrap_err()
            .to_string();
        assert!(e.contains("not UTF-8") && e.contains("offset 3"), "{e}");
    }
}
