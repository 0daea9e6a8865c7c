//! Reading label masks (PNG, NPY) and images (PNG, JPEG), writing them back in
//! the same format, and writing output files atomically.

mod atomic;
mod encode;
mod guard;
mod image;
mod leftovers;
mod mask;
mod narrow;
mod npy;
mod png_rows;
mod table;

pub use atomic::{AtomicFile, commit_all, write_atomic};
pub use encode::{MaskFormat, PngMaskFormat, encode_mask, encode_npy, encode_png_mask};
pub use guard::{Overlap, check_inputs_exist, check_outputs, input_reach, overlap};
pub use image::{
    ImageFormat, ImagePixels, decode_image, decode_image_limited, encode_image, is_image_file,
    read_image,
};
pub use leftovers::{host_tag, remove_temporaries, write_in_temporary};
pub(crate) use leftovers::{owned_prefix, register, remove_stale, unregister};
pub use mask::{Mask, MaskReader, is_mask_file, read_mask};
pub(crate) use narrow::LabelMask;
pub use npy::{NpyFormat, parse_npy, parse_npy_with_format};
pub(crate) use npy::{NpyHeader, parse_npy_header};

#[cfg(test)]
pub(crate) use table::text_file;
pub(crate) use table::{CsvTable, table_number};

/// The default largest mask or image, in pixels, that is decoded: 2^28
/// (e.g. 16384 × 16384), 512 MiB as 16-bit labels. A header that claims more
/// is refused before anything is allocated; `--max-pixels` raises it.
pub const DEFAULT_MAX_PIXELS: u64 = 1 << 28;

/// The message for a mask or image over the pixel limit.
pub(crate) fn too_many_pixels(width: usize, height: usize, max_pixels: u64) -> String {
    format!(
        "is {width}x{height} = {} pixels, more than the limit of {max_pixels} pixels per mask \
         (a corrupt header, or a real image that big: raise the limit with --max-pixels N)",
        width as u128 * height as u128
    )
}

/// Reads a whole mask or image file, refusing one larger than any file of
/// at most `max_pixels` pixels can be (8 bytes per pixel, 16-bit RGBA, plus
/// 16 MiB of headers and chunks): a huge file is not read into memory.
pub(crate) fn read_limited(
    path: &std::path::Path,
    max_pixels: u64,
) -> crate::error::Result<Vec<u8>> {
    let len = std::fs::metadata(path)
        .map_err(|e| crate::error::Error::io(path, e))?
        .len();
    check_file_len(path, len, max_pixels)?;
    std::fs::read(path).map_err(|e| crate::error::Error::io(path, e))
}

/// Refuses a file of `len` bytes larger than any of at most `max_pixels`
/// pixels can be (see [`read_limited`]).
fn check_file_len(path: &std::path::Path, len: u64, max_pixels: u64) -> crate::error::Result<()> {
    let cap = max_pixels.saturating_mul(8).saturating_add(16 << 20);
    if len > cap {
        return Err(crate::error::Error::decode(
            path,
            format!(
                "is {len} bytes, more than a file of at most {max_pixels} pixels holds \
                 (raise the limit with --max-pixels N)"
            ),
        ));
    }
    Ok(())
}

/// [`read_limited`] into `bytes`, reusing its allocation (its old contents
/// are dropped; on error it holds unspecified bytes).
pub(crate) fn read_limited_into(
    path: &std::path::Path,
    max_pixels: u64,
    bytes: &mut Vec<u8>,
) -> crate::error::Result<()> {
    use std::io::Read;
    let io = |e| crate::error::Error::io(path, e);
    let mut file = std::fs::File::open(path).map_err(io)?;
    let len = file.metadata().map_err(io)?.len();
    check_file_len(path, len, max_pixels)?;
    bytes.clear();
    file.read_to_end(bytes).map_err(io)?;
    Ok(())
}

/// Reads a text file of at most `max_bytes` (a saved state, a JSON summary):
/// a larger file, or an endless one such as `/dev/zero`, is an error naming
/// it, after at most `max_bytes + 1` bytes were read.
#[doc(hidden)]
pub fn read_text_limited(path: &std::path::Path, max_bytes: u64) -> crate::error::Result<String> {
    use std::io::Read;
    let file = std::fs::File::open(path).map_err(|e| crate::error::Error::io(path, e))?;
    let mut bytes = Vec::new();
    file.take(max_bytes.saturating_add(1))
        .read_to_end(&mut bytes)
        .map_err(|e| crate::error::Error::io(path, e))?;
    if bytes.len() as u64 > max_bytes {
        return Err(crate::error::Error::format(
            path,
            format!("is larger than {max_bytes} bytes: not a file affmetrics wrote"),
        ));
    }
    String::from_utf8(bytes).map_err(|_| {
        crate::error::Error::format(path, "is not UTF-8 text: not a file affmetrics wrote")
    })
}

/// A reader that fails once a line grows past `max_line` bytes: CSV readers
/// hold a whole record in memory, so an endless line (a file of zeros,
/// `/dev/zero`) must end in an error, not in all of the memory.
#[derive(Debug)]
#[doc(hidden)]
pub struct LineLimited<R> {
    inner: R,
    max_line: usize,
    current: usize,
    total: u64,
    max_total: u64,
}

impl<R> LineLimited<R> {
    /// Wraps `inner`; lines may be at most `max_line` bytes long, and the
    /// whole stream at most [`MAX_CSV_BYTES`].
    pub fn new(inner: R, max_line: usize) -> Self {
        Self::with_total(inner, max_line, MAX_CSV_BYTES)
    }

    /// Wraps `inner` with both limits given.
    pub fn with_total(inner: R, max_line: usize, max_total: u64) -> Self {
        Self {
            inner,
            max_line,
            current: 0,
            total: 0,
            max_total,
        }
    }
}

/// The largest CSV file the readers take (1 GiB: the long per-image layout
/// of some 2.5 million images of 8 classes); an endless stream of ordinary
/// lines ends there instead of in all of the memory.
#[doc(hidden)]
pub const MAX_CSV_BYTES: u64 = 1 << 30;

impl<R: std::io::Read> std::io::Read for LineLimited<R> {
    fn read(&mut self, buf: &mut [u8]) -> std::io::Result<usize> {
        let n = self.inner.read(buf)?;
        self.total += n as u64;
        if self.total > self.max_total {
            return Err(std::io::Error::new(
                std::io::ErrorKind::InvalidData,
                format!(
                    "more than {} bytes: larger than any per-image or summary CSV affmetrics reads",
                    self.max_total
                ),
            ));
        }
        for &b in &buf[..n] {
            if b == b'\n' {
                self.current = 0;
            } else {
                self.current += 1;
                if self.current > self.max_line {
                    return Err(std::io::Error::new(
                        std::io::ErrorKind::InvalidData,
                        format!(
                            "a line longer than {} bytes: not a CSV file affmetrics or the paper's evaluator wrote",
                            self.max_line
                        ),
                    ));
                }
            }
        }
        Ok(n)
    }
}

/// The longest line the CSV readers accept (16 MiB: a legacy row of 1,024
/// classes is about 200 kB).
#[doc(hidden)]
pub const MAX_CSV_LINE: usize = 16 << 20;

/// `p` made absolute with every symbolic link resolved, as far as the path
/// exists: a link that is the last component is followed too (also when it
/// dangles), so the result is the file a write to `p` would change.
pub fn resolved(p: &std::path::Path) -> std::path::PathBuf {
    let mut abs = std::path::absolute(p).unwrap_or_else(|_| p.to_path_buf());
    // Follow a chain of links in the last component (bounded: a loop of
    // links is left as it is; opening it fails later with a clear error).
    for _ in 0..40 {
        match std::fs::read_link(&abs) {
            Ok(target) => {
                let base = abs
                    .parent()
                    .map(std::path::Path::to_path_buf)
                    .unwrap_or_default();
                abs = base.join(target);
            }
            Err(_) => break,
        }
    }
    let mut existing = abs.as_path();
    let mut rest = Vec::new();
    while existing.canonicalize().is_err() {
        match (existing.parent(), existing.file_name()) {
            (Some(parent), Some(name)) => {
                rest.push(name.to_owned());
                existing = parent;
            }
            _ => break,
        }
    }
    let mut out = existing
        .canonicalize()
        .unwrap_or_else(|_| existing.to_path_buf());
    for name in rest.iter().rev() {
        out.push(name);
    }
    // Lexically remove `.` and `..` left in the part that does not exist.
    let mut clean = std::path::PathBuf::new();
    for c in out.components() {
        match c {
            std::path::Component::CurDir => {}
            std::path::Component::ParentDir => {
                clean.pop();
            }
            other => clean.push(other),
        }
    }
    clean
}

#[cfg(test)]
mod tests {
    use super::LineLimited;
    use std::io::Read;

    /// An endless stream of ordinary lines.
    struct Endless;
    impl Read for Endless {
        fn read(&mut self, buf: &mut [u8]) -> std::io::Result<usize> {
            for (i, b) in buf.iter_mut().enumerate() {
                *b = if i % 32 == 31 { b'\n' } else { b'1' };
            }
            Ok(buf.len())
        }
    }

    #[test]
    fn an_endless_stream_of_short_lines_stops_at_the_total_cap() {
        let mut r = LineLimited::with_total(Endless, 1 << 10, 1 << 20);
        let mut sink = Vec::new();
        let e = r.read_to_end(&mut sink).unwrap_err();
        assert!(e.to_string().contains("more than 1048576 bytes"), "{e}");
        assert!(sink.len() <= (1 << 20) + (1 << 16));
    }

    #[test]
    fn a_line_without_end_stops_at_the_line_cap() {
        let mut r = LineLimited::with_total(std::io::repeat(b'x'), 100, 1 << 30);
        let e = r.read_to_end(&mut Vec::new()).unwrap_err();
        assert!(
            e.to_string().contains("a line longer than 100 bytes"),
            "{e}"
        );
    }
}
