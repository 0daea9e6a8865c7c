//! Label-mask decoding: 8/16-bit grayscale PNG, palette PNG (as indices), NPY.

use std::fs::File;
use std::io::{BufRead, BufReader, Seek};
use std::path::Path;

use ndarray::Array2;
use png::{BitDepth, ColorType, Transformations};

use super::encode::{MaskFormat, PngMaskFormat};
use crate::error::{Error, Result};

/// A label mask: `H × W` (rows × columns) class ids.
pub type Mask = Array2<u16>;

/// Extensions read as masks (lower case).
const MASK_EXTENSIONS: [&str; 2] = ["png", "npy"];

/// Whether `path` has an extension affmetrics reads as a mask (`.png`, `.npy`,
/// any case).
pub fn is_mask_file(path: &Path) -> bool {
    path.extension()
        .and_then(|e| e.to_str())
        .is_some_and(|e| MASK_EXTENSIONS.iter().any(|m| e.eq_ignore_ascii_case(m)))
}

/// Reads one label mask, dispatching on the file extension.
///
/// * PNG: 1/2/4/8/16-bit grayscale; palette (indexed) PNGs are read as their
///   palette **indices**, never as colours. RGB, RGBA and gray+alpha images are
///   refused: a label mask has one channel.
/// * NPY: a 2-D array of `u1`, `u2`, `u4`, `i1`, `i2`, `i4`, `i8` or `u8`
///   (either byte order, C or Fortran order) whose values fit in `0..=65535`.
///
/// Convenience wrapper around [`MaskReader::read`]; use a `MaskReader` per
/// thread to reuse its decode buffer.
pub fn read_mask(path: &Path) -> Result<Mask> {
    MaskReader::default().read(path)
}

/// Decodes masks, reusing one scratch buffer across calls.
///
/// A mask whose header claims more than [`MaskReader::max_pixels`] pixels
/// (default [`DEFAULT_MAX_PIXELS`](super::DEFAULT_MAX_PIXELS)) is refused
/// before its pixels are allocated, so a lying 69-byte header cannot take
/// gigabytes of memory.
#[derive(Debug)]
pub struct MaskReader {
    buf: Vec<u8>,
    max_pixels: u64,
}

impl Default for MaskReader {
    fn default() -> Self {
        Self::with_max_pixels(super::DEFAULT_MAX_PIXELS)
    }
}

impl MaskReader {
    /// A reader with an empty scratch buffer and the default pixel limit.
    pub fn new() -> Self {
        Self::default()
    }

    /// A reader that refuses masks of more than `max_pixels` pixels.
    ///
    /// ```
    /// let mut r = affmetrics::MaskReader::with_max_pixels(4);
    /// use affmetrics::{io::PngMaskFormat, io::encode_png_mask};
    /// let format = PngMaskFormat { bit_depth: 8, palette: None, trns: None };
    /// let png = encode_png_mask(ndarray::Array2::zeros((3, 3)).view(), &format).unwrap();
    /// let err = r.decode_with_format(std::path::Path::new("big.png"), &png).unwrap_err();
    /// assert!(err.to_string().contains("--max-pixels"));
    /// ```
    pub fn with_max_pixels(max_pixels: u64) -> Self {
        Self {
            buf: Vec::new(),
            max_pixels,
        }
    }

    /// Fills the scratch buffer with `len` bytes of garbage (for tests that
    /// check a reused reader decodes like a fresh one).
    #[doc(hidden)]
    pub fn poison_scratch(&mut self, len: usize) {
        self.buf.clear();
        self.buf.resize(len, 0xA5);
    }

    /// The scanline buffer, shared by the decoders of this module.
    pub(super) fn scratch(&mut self) -> &mut Vec<u8> {
        &mut self.buf
    }

    /// The largest mask (in pixels) this reader decodes.
    pub fn max_pixels(&self) -> u64 {
        self.max_pixels
    }

    /// Reads the mask at `path` (see [`read_mask`] for the formats).
    pub fn read(&mut self, path: &Path) -> Result<Mask> {
        let ext = path
            .extension()
            .and_then(|e| e.to_str())
            .map(|e| e.to_ascii_lowercase());
        match ext.as_deref() {
            Some("png") => self.read_png(path),
            Some("npy") => {
                let bytes = super::read_limited(path, self.max_pixels)?;
                super::npy::parse_npy_limited(&bytes, self.max_pixels)
                    .map(|(mask, _)| mask)
                    .map_err(|reason| Error::decode(path, reason))
            }
            _ => Err(Error::decode(
                path,
                "unsupported mask format (expected .png or .npy)",
            )),
        }
    }

    /// Reads the mask at `path` together with how it is stored (bit depth
    /// and palette of a PNG, dtype and order of an NPY), so that a derived
    /// mask can be written back the same way with
    /// [`encode_mask`](super::encode_mask). Decoding is the same as
    /// [`MaskReader::read`].
    pub fn read_with_format(&mut self, path: &Path) -> Result<(Mask, MaskFormat)> {
        let bytes = super::read_limited(path, self.max_pixels)?;
        self.decode_with_format(path, &bytes)
    }

    /// Decodes a mask file's `bytes` (`path` names it in errors and decides
    /// the format by its extension), with its storage format.
    pub fn decode_with_format(&mut self, path: &Path, bytes: &[u8]) -> Result<(Mask, MaskFormat)> {
        let ext = path
            .extension()
            .and_then(|e| e.to_str())
            .map(|e| e.to_ascii_lowercase());
        match ext.as_deref() {
            Some("png") => {
                let (mask, format) = self.decode_png(path, std::io::Cursor::new(bytes))?;
                Ok((mask, MaskFormat::Png(format)))
            }
            Some("npy") => super::npy::parse_npy_limited(bytes, self.max_pixels)
                .map(|(mask, format)| (mask, MaskFormat::Npy(format)))
                .map_err(|reason| Error::decode(path, reason)),
            _ => Err(Error::decode(
                path,
                "unsupported mask format (expected .png or .npy)",
            )),
        }
    }

    /// Decodes a mask file's `bytes` into `out`, reusing its allocation
    /// (`path` names the file in errors and decides the format by its
    /// extension). The result is the same as a fresh
    /// [`MaskReader::decode_with_format`], whatever `out` and the scratch
    /// buffer held before.
    pub fn decode_into(&mut self, path: &Path, bytes: &[u8], out: &mut Mask) -> Result<()> {
        if is_png(path) {
            self.decode_png_into(path, std::io::Cursor::new(bytes), out)?;
        } else {
            *out = self.decode_with_format(path, bytes)?.0;
        }
        Ok(())
    }

    /// [`MaskReader::decode_into`] with the storage format, as
    /// [`MaskReader::decode_with_format`] gives it.
    pub(crate) fn decode_into_with_format(
        &mut self,
        path: &Path,
        bytes: &[u8],
        out: &mut Mask,
    ) -> Result<MaskFormat> {
        if is_png(path) {
            let format = self.decode_png_into(path, std::io::Cursor::new(bytes), out)?;
            return Ok(MaskFormat::Png(format));
        }
        let (mask, format) = self.decode_with_format(path, bytes)?;
        *out = mask;
        Ok(format)
    }

    /// Reads the mask at `path` into `out`, reusing its allocation (the hot
    /// path of an evaluation: no allocation per image once the buffers have
    /// grown). On error `out` holds unspecified labels.
    pub fn read_into(&mut self, path: &Path, out: &mut Mask) -> Result<()> {
        if is_png(path) {
            let file = File::open(path).map_err(|e| Error::io(path, e))?;
            self.decode_png_into(path, BufReader::new(file), out)?;
        } else {
            *out = self.read(path)?;
        }
        Ok(())
    }

    fn read_png(&mut self, path: &Path) -> Result<Mask> {
        let file = File::open(path).map_err(|e| Error::io(path, e))?;
        self.decode_png(path, BufReader::new(file))
            .map(|(mask, _)| mask)
    }

    fn decode_png<R: BufRead + Seek>(
        &mut self,
        path: &Path,
        source: R,
    ) -> Result<(Mask, PngMaskFormat)> {
        let mut out = Mask::zeros((0, 0));
        let format = self.decode_png_into(path, source, &mut out)?;
        Ok((out, format))
    }

    /// Reads and checks a PNG mask's header: its reader, storage format,
    /// width, height, bit depth and whether it is interlaced.
    pub(super) fn open_png<R: BufRead + Seek>(&self, path: &Path, source: R) -> Result<OpenPng<R>> {
        // The decoder's own allocations (scanline buffers, ancillary chunks)
        // stay within what a mask of the limit's size needs at 16 bits.
        let limits = png::Limits {
            bytes: usize::try_from(self.max_pixels.saturating_mul(2).saturating_add(1 << 20))
                .unwrap_or(usize::MAX),
        };
        let mut decoder = png::Decoder::new_with_limits(source, limits);
        // Identity: palette images keep their indices, 16-bit stays 16-bit.
        decoder.set_transformations(Transformations::IDENTITY);
        decoder.set_ignore_text_chunk(true);
        let bad = |e: png::DecodingError| Error::decode(path, format!("not a valid PNG file: {e}"));
        let reader = decoder.read_info().map_err(bad)?;
        let info = reader.info();
        let (width, height) = (info.width as usize, info.height as usize);
        if width == 0 || height == 0 {
            return Err(Error::decode(
                path,
                format!("is {width}x{height}: an empty mask has no pixels to score"),
            ));
        }
        // Checked from the header, before the pixels are allocated.
        if width as u64 * height as u64 > self.max_pixels {
            return Err(Error::decode(
                path,
                super::too_many_pixels(width, height, self.max_pixels),
            ));
        }
        let interlaced = info.interlaced;
        let (color, depth) = (info.color_type, info.bit_depth);
        let format = PngMaskFormat {
            bit_depth: depth as u8,
            palette: (color == ColorType::Indexed)
                .then(|| info.palette.as_ref().map(|p| p.to_vec()))
                .flatten(),
            trns: info.trns.as_ref().map(|t| t.to_vec()),
        };
        match color {
            ColorType::Grayscale | ColorType::Indexed => {}
            ColorType::Rgb | ColorType::Rgba => {
                return Err(Error::decode(
                    path,
                    format!(
                        "is a colour image ({}, no palette), not a label mask: save one channel of \
                         class ids as a grayscale or palette PNG (e.g. PIL: Image.fromarray(labels.astype('uint8')), \
                         or an indexed image with mode 'P'), or convert colours to ids first",
                        if color == ColorType::Rgb {
                            "RGB"
                        } else {
                            "RGBA"
                        }
                    ),
                ));
            }
            ColorType::GrayscaleAlpha => {
                return Err(Error::decode(
                    path,
                    "is a grayscale+alpha image, not a label mask: save a single-channel grayscale or palette PNG",
                ));
            }
        }
        Ok(OpenPng {
            reader,
            format,
            width,
            height,
            depth,
            interlaced,
        })
    }

    fn decode_png_into<R: BufRead + Seek>(
        &mut self,
        path: &Path,
        source: R,
        out: &mut Mask,
    ) -> Result<PngMaskFormat> {
        let open = self.open_png(path, source)?;
        self.decode_opened(path, open, out)
    }

    /// Decodes an opened PNG into 16-bit labels.
    pub(super) fn decode_opened<R: BufRead + Seek>(
        &mut self,
        path: &Path,
        open: OpenPng<R>,
        out: &mut Mask,
    ) -> Result<PngMaskFormat> {
        let OpenPng {
            mut reader,
            format,
            width,
            height,
            depth,
            interlaced,
        } = open;
        // Reuse the allocation of `out`: rows are appended as they arrive.
        let (mut samples, _) =
            std::mem::replace(out, Mask::zeros((0, 0))).into_raw_vec_and_offset();
        let size = reader.output_buffer_size();
        if let Some(size) = size.filter(|&s| s <= super::png_rows::WHOLE_FRAME_BYTES) {
            if interlaced {
                // The decoder ORs the pixels of low-bit-depth interlaced passes
                // into the buffer, so a reused buffer must start all zero.
                self.buf.clear();
            }
            self.buf.resize(size, 0);
            let frame = reader
                .next_frame(&mut self.buf)
                .map_err(|e| Error::decode(path, format!("corrupt or truncated PNG data: {e}")))?;
            let line = frame.line_size;
            let data = &self.buf[..frame.buffer_size()];
            samples.resize(width * height, 0);
            for (row, dst) in data
                .chunks_exact(line)
                .zip(samples.chunks_exact_mut(width.max(1)))
            {
                unpack_row(row, depth, dst);
            }
        } else {
            super::png_rows::read_rows(
                &mut reader,
                path,
                (width, height, 1),
                interlaced,
                &mut self.buf,
                &mut samples,
                |row, dst| unpack_row(row, depth, dst),
            )?;
        }
        *out = Array2::from_shape_vec((height, width), samples)
            .map_err(|e| Error::decode(path, format!("bad image shape: {e}")))?;
        Ok(format)
    }
}

/// A PNG mask whose header has been read and checked.
pub(super) struct OpenPng<R: BufRead + Seek> {
    pub(super) reader: png::Reader<R>,
    pub(super) format: PngMaskFormat,
    pub(super) width: usize,
    pub(super) height: usize,
    pub(super) depth: BitDepth,
    pub(super) interlaced: bool,
}

/// Whether `path` has the `.png` extension (any case).
pub(super) fn is_png(path: &Path) -> bool {
    path.extension()
        .and_then(|e| e.to_str())
        .is_some_and(|e| e.eq_ignore_ascii_case("png"))
}

/// Unpacks one PNG scanline of single-channel samples into `dst`.
pub(super) fn unpack_row(row: &[u8], depth: BitDepth, dst: &mut [u16]) {
    match depth {
        BitDepth::Eight => {
            for (d, &s) in dst.iter_mut().zip(row) {
                *d = u16::from(s);
            }
        }
        BitDepth::Sixteen => {
            for (d, s) in dst.iter_mut().zip(row.chunks_exact(2)) {
                *d = u16::from_be_bytes([s[0], s[1]]);
            }
        }
        BitDepth::One | BitDepth::Two | BitDepth::Four => {
            let bits = match depth {
                BitDepth::One => 1,
                BitDepth::Two => 2,
                _ => 4,
            };
            let per_byte = 8 / bits;
            let mask = (1u8 << bits) - 1;
            for (i, d) in dst.iter_mut().enumerate() {
                let byte = row[i / per_byte];
                let shift = 8 - bits * (i % per_byte + 1);
                *d = u16::from((byte >> shift) & mask);
            }
        }
    }
}
