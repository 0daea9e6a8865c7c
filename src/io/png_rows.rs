//! Decoding a PNG's pixels row by row, so that memory follows the data the
//! file actually delivers: a header may claim 100000 × 100000 pixels (under
//! a raised `--max-pixels`), but nothing the size of the image is allocated
//! before its rows have been inflated. A truncated or lying file fails at
//! the first missing row, having cost one row plus the rows it held.

use std::io::{BufRead, Seek};
use std::path::Path;

use png::{Adam7Info, InterlaceInfo};

use crate::error::{Error, Result};

/// Images whose decoded frame is at most this many bytes (64 MiB: a
/// 5792 × 5792 16-bit mask) are decoded whole, in one call, as fast as the
/// decoder goes; larger ones row by row. A header that lies about its size
/// therefore costs at most this much before its data is found missing.
pub(super) const WHOLE_FRAME_BYTES: usize = 64 << 20;

/// The Adam7 passes: (x offset, y offset, x step, y step).
const PASSES: [(usize, usize, usize, usize); 7] = [
    (0, 0, 8, 8),
    (4, 0, 8, 8),
    (0, 4, 4, 8),
    (2, 0, 4, 4),
    (0, 2, 2, 4),
    (1, 0, 2, 2),
    (0, 1, 1, 2),
];

/// How many of `n` positions a pass starting at `offset` with `step` visits.
fn count(n: usize, offset: usize, step: usize) -> usize {
    n.saturating_sub(offset).div_ceil(step)
}

/// Reads every row of the opened PNG `reader` (`width × height` pixels of
/// `channels` samples each, as the reader outputs them) into `out`,
/// row-major, through `unpack` (one scanline into its samples). `scratch` holds one scanline. `out` grows as rows arrive
/// (its capacity is reused across calls); an interlaced image's passes are
/// gathered as they arrive and placed once every pass has been read.
pub(super) fn read_rows<R: BufRead + Seek, T: Copy + Default>(
    reader: &mut png::Reader<R>,
    path: &Path,
    (width, height, channels): (usize, usize, usize),
    interlaced: bool,
    scratch: &mut Vec<u8>,
    out: &mut Vec<T>,
    unpack: impl Fn(&[u8], &mut [T]),
) -> Result<()> {
    let line = u32::try_from(width)
        .ok()
        .and_then(|w| reader.output_line_size(w))
        .ok_or_else(|| Error::decode(path, "image too large"))?;
    scratch.clear();
    scratch.resize(line, 0);
    out.clear();
    let bad =
        |e: png::DecodingError| Error::decode(path, format!("corrupt or truncated PNG data: {e}"));
    let missing = |rows: String| {
        Error::decode(
            path,
            format!(
                "truncated PNG data: the header claims {width}x{height} pixels but the image data ends after {rows}"
            ),
        )
    };
    if !interlaced {
        for y in 0..height {
            if reader.read_row(scratch).map_err(bad)?.is_none() {
                return Err(missing(format!("{y} rows")));
            }
            let start = out.len();
            out.resize(start + width * channels, T::default());
            unpack(&scratch[..line], &mut out[start..]);
        }
    } else {
        read_passes(
            reader,
            path,
            (width, height, channels),
            scratch,
            out,
            &unpack,
        )?;
    }
    // The end of the image data (checks the rest of the stream).
    match reader.read_row(scratch).map_err(bad)? {
        None => Ok(()),
        Some(_) => Err(Error::decode(path, "more PNG rows than the header claims")),
    }
}

/// [`read_rows`] for scanlines that are the samples themselves (8-bit,
/// one channel): each row is inflated straight into `out`, no copy.
pub(super) fn read_rows_u8<R: BufRead + Seek>(
    reader: &mut png::Reader<R>,
    path: &Path,
    (width, height): (usize, usize),
    interlaced: bool,
    scratch: &mut Vec<u8>,
    out: &mut Vec<u8>,
) -> Result<()> {
    let copy = |row: &[u8], dst: &mut [u8]| dst.copy_from_slice(&row[..dst.len()]);
    let line = u32::try_from(width)
        .ok()
        .and_then(|w| reader.output_line_size(w));
    if interlaced || line != Some(width) {
        return read_rows(
            reader,
            path,
            (width, height, 1),
            interlaced,
            scratch,
            out,
            copy,
        );
    }
    let bad =
        |e: png::DecodingError| Error::decode(path, format!("corrupt or truncated PNG data: {e}"));
    out.clear();
    for y in 0..height {
        let start = out.len();
        out.resize(start + width, 0);
        if reader.read_row(&mut out[start..]).map_err(bad)?.is_none() {
            return Err(Error::decode(
                path,
                format!(
                    "truncated PNG data: the header claims {width}x{height} pixels but the image data ends after {y} rows"
                ),
            ));
        }
    }
    scratch.clear();
    scratch.resize(width, 0);
    match reader.read_row(scratch).map_err(bad)? {
        None => Ok(()),
        Some(_) => Err(Error::decode(path, "more PNG rows than the header claims")),
    }
}

/// The interlaced case of [`read_rows`]: the samples of each pass, in the
/// order the decoder delivers them (checked against the Adam7 order), then
/// placed into the image.
fn read_passes<R: BufRead + Seek, T: Copy + Default>(
    reader: &mut png::Reader<R>,
    path: &Path,
    (width, height, channels): (usize, usize, usize),
    scratch: &mut [u8],
    out: &mut Vec<T>,
    unpack: &impl Fn(&[u8], &mut [T]),
) -> Result<()> {
    let bad =
        |e: png::DecodingError| Error::decode(path, format!("corrupt or truncated PNG data: {e}"));
    // Gathered as delivered: never more than the rows read so far.
    let mut gathered: Vec<T> = Vec::new();
    for (pass, &(x0, y0, dx, dy)) in PASSES.iter().enumerate() {
        let (samples, lines) = (count(width, x0, dx), count(height, y0, dy));
        if samples == 0 {
            continue;
        }
        for l in 0..lines {
            let info = reader.read_row(scratch).map_err(bad)?.ok_or_else(|| {
                Error::decode(
                    path,
                    format!(
                        "truncated PNG data: the header claims {width}x{height} pixels but the interlaced data ends in pass {}",
                        pass + 1
                    ),
                )
            })?;
            let expected = Adam7Info::new(pass as u8 + 1, l as u32, width as u32);
            if !matches!(info, InterlaceInfo::Adam7(i) if i == expected) {
                return Err(Error::decode(
                    path,
                    "unexpected order of interlaced PNG rows",
                ));
            }
            let start = gathered.len();
            gathered.resize(start + samples * channels, T::default());
            unpack(scratch, &mut gathered[start..]);
        }
    }
    // Every pass is in: now the image is allocated (its size is what the
    // file delivered).
    let stride = width * channels;
    out.resize(stride * height, T::default());
    let mut next = gathered.chunks_exact(channels);
    for &(x0, y0, dx, dy) in &PASSES {
        if count(width, x0, dx) == 0 {
            continue;
        }
        for y in (y0..height).step_by(dy) {
            let row = &mut out[y * stride..(y + 1) * stride];
            for x in (x0..width).step_by(dx) {
                if let Some(px) = next.next() {
                    row[x * channels..(x + 1) * channels].copy_from_slice(px);
                }
            }
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Decodes `path` row by row, as a header too large for the whole-frame
    /// path would be.
    fn by_rows(path: &Path) -> (Vec<u16>, Vec<u8>) {
        let bytes = std::fs::read(path).unwrap();
        let open = |b: &[u8]| {
            let mut d = png::Decoder::new(std::io::Cursor::new(b.to_vec()));
            d.set_transformations(png::Transformations::IDENTITY);
            d.read_info().unwrap()
        };
        let mut reader = open(&bytes);
        let info = reader.info();
        let (w, h) = (info.width as usize, info.height as usize);
        let (depth, interlaced) = (info.bit_depth, info.interlaced);
        let (mut wide, mut scratch) = (Vec::new(), Vec::new());
        read_rows(
            &mut reader,
            path,
            (w, h, 1),
            interlaced,
            &mut scratch,
            &mut wide,
            |row, dst| super::super::mask::unpack_row(row, depth, dst),
        )
        .unwrap();
        let mut narrow = Vec::new();
        if depth == png::BitDepth::Eight {
            let mut reader = open(&bytes);
            read_rows_u8(
                &mut reader,
                path,
                (w, h),
                interlaced,
                &mut scratch,
                &mut narrow,
            )
            .unwrap();
        }
        (wide, narrow)
    }

    #[test]
    fn row_by_row_decodes_every_depth_and_interlace_like_the_whole_frame() {
        let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("fixtures/png-depths");
        let mut seen = 0;
        for entry in std::fs::read_dir(&dir).unwrap() {
            let path = entry.unwrap().path();
            if path.extension().is_none_or(|e| e != "png") {
                continue;
            }
            let whole = crate::io::MaskReader::new().read(&path).unwrap();
            let (wide, narrow) = by_rows(&path);
            assert_eq!(wide, whole.iter().copied().collect::<Vec<_>>(), "{path:?}");
            if !narrow.is_empty() {
                let as_u8: Vec<u8> = whole.iter().map(|&v| v as u8).collect();
                assert_eq!(narrow, as_u8, "{path:?}");
            }
            seen += 1;
        }
        assert!(seen >= 20, "only {seen} fixtures");
    }
}
