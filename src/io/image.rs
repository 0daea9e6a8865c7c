//! Reading and writing colour (or gray) images — the inputs a rescaled test
//! set needs next to its masks — as `H × W × C` arrays, keeping the format.

use std::path::Path;

use ndarray::Array3;
use png::{BitDepth, Transformations};
use zune_core::bytestream::ZCursor;
use zune_core::colorspace::ColorSpace;
use zune_core::options::DecoderOptions;

use crate::error::{Error, Result};

/// Extensions read as images (lower case).
const IMAGE_EXTENSIONS: [&str; 3] = ["png", "jpg", "jpeg"];

/// Whether `path` has an extension affmetrics reads as an image (`.png`,
/// `.jpg`, `.jpeg`, any case).
///
/// ```
/// use std::path::Path;
/// assert!(affmetrics::io::is_image_file(Path::new("a/0001_rgb.JPG")));
/// assert!(!affmetrics::io::is_image_file(Path::new("a/0001.npy")));
/// ```
pub fn is_image_file(path: &Path) -> bool {
    path.extension()
        .and_then(|e| e.to_str())
        .is_some_and(|e| IMAGE_EXTENSIONS.iter().any(|m| e.eq_ignore_ascii_case(m)))
}

/// The pixels of an image: `H × W × C` samples, `C` = 1 (gray), 2 (gray +
/// alpha), 3 (RGB) or 4 (RGBA).
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum ImagePixels {
    /// 8-bit samples.
    U8(Array3<u8>),
    /// 16-bit samples (16-bit PNGs).
    U16(Array3<u16>),
}

impl ImagePixels {
    /// `(width, height)`.
    pub fn size(&self) -> (usize, usize) {
        let (h, w, _) = match self {
            ImagePixels::U8(a) => a.dim(),
            ImagePixels::U16(a) => a.dim(),
        };
        (w, h)
    }
}

/// The container an image was read from.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ImageFormat {
    /// PNG (lossless).
    Png,
    /// JPEG (lossy: writing it again re-encodes).
    Jpeg,
}

/// Decodes an image file's `bytes`; `path` names it in errors and its
/// extension decides the codec. Palette and low-bit-depth PNGs are expanded to
/// 8-bit gray / RGB(A).
pub fn decode_image(path: &Path, bytes: &[u8]) -> Result<(ImagePixels, ImageFormat)> {
    decode_image_limited(path, bytes, super::DEFAULT_MAX_PIXELS)
}

/// [`decode_image`] refusing, from the header alone, an image of more than
/// `max_pixels` pixels (before its pixels are allocated).
pub fn decode_image_limited(
    path: &Path,
    bytes: &[u8],
    max_pixels: u64,
) -> Result<(ImagePixels, ImageFormat)> {
    let ext = path
        .extension()
        .and_then(|e| e.to_str())
        .map(|e| e.to_ascii_lowercase());
    let decoded = match ext.as_deref() {
        Some("png") => decode_png(bytes, max_pixels).map(|p| (p, ImageFormat::Png)),
        Some("jpg" | "jpeg") => decode_jpeg(bytes, max_pixels).map(|p| (p, ImageFormat::Jpeg)),
        _ => {
            return Err(Error::decode(
                path,
                "unsupported image format (expected .png, .jpg or .jpeg)",
            ));
        }
    };
    decoded.map_err(|failure| match failure {
        ImageFailure::TooLarge(w, h) => {
            Error::decode(path, super::too_many_pixels(w, h, max_pixels))
        }
        ImageFailure::Invalid(reason) => {
            Error::decode(path, format!("cannot decode image: {reason}"))
        }
    })
}

/// Why an image could not be decoded.
enum ImageFailure {
    /// The header claims `(width, height)`: more pixels than allowed.
    TooLarge(usize, usize),
    /// Anything else, as a sentence.
    Invalid(String),
}

fn invalid(e: impl std::fmt::Display) -> ImageFailure {
    ImageFailure::Invalid(e.to_string())
}

/// A PNG expanded to 8-bit gray / RGB(A) (palette, low bit depths, tRNS) or
/// kept at 16 bits.
fn decode_png(bytes: &[u8], max_pixels: u64) -> std::result::Result<ImagePixels, ImageFailure> {
    // 8 bytes per pixel (RGBA, 16 bits) plus the decoder's own buffers.
    let limits = png::Limits {
        bytes: usize::try_from(max_pixels.saturating_mul(8).saturating_add(1 << 20))
            .unwrap_or(usize::MAX),
    };
    let mut decoder = png::Decoder::new_with_limits(std::io::Cursor::new(bytes), limits);
    decoder.set_transformations(Transformations::EXPAND);
    let mut reader = decoder.read_info().map_err(invalid)?;
    let (w, h) = reader.info().size();
    let (w, h) = (w as usize, h as usize);
    if w as u64 * h as u64 > max_pixels {
        return Err(ImageFailure::TooLarge(w, h));
    }
    let (color, depth) = reader.output_color_type();
    let interlaced = reader.info().interlaced;
    let mut buf: Vec<u8> = Vec::new();
    let channels = color.samples() * if depth == BitDepth::Sixteen { 2 } else { 1 };
    let size = reader.output_buffer_size();
    if let Some(size) = size.filter(|&s| s <= super::png_rows::WHOLE_FRAME_BYTES) {
        buf.resize(size, 0);
        let frame = reader.next_frame(&mut buf).map_err(invalid)?;
        buf.truncate(frame.buffer_size());
    } else {
        // Row by row: memory follows the data the file delivers, whatever its
        // header claims.
        super::png_rows::read_rows(
            &mut reader,
            Path::new(""),
            (w, h, channels),
            interlaced,
            &mut Vec::new(),
            &mut buf,
            |row, dst| dst.copy_from_slice(&row[..dst.len()]),
        )
        .map_err(|e| match e {
            Error::Decode { reason, .. } => invalid(reason),
            other => invalid(other),
        })?;
    }
    let shape = (h, w, color.samples());
    if depth == BitDepth::Sixteen {
        let samples = buf
            .chunks_exact(2)
            .map(|b| u16::from_be_bytes([b[0], b[1]]))
            .collect();
        Array3::from_shape_vec(shape, samples)
            .map(ImagePixels::U16)
            .map_err(invalid)
    } else {
        Array3::from_shape_vec(shape, buf)
            .map(ImagePixels::U8)
            .map_err(invalid)
    }
}

/// A JPEG as 8-bit gray, gray + alpha, RGB or RGBA (other colour spaces, such
/// as CMYK, converted to RGB).
fn decode_jpeg(bytes: &[u8], max_pixels: u64) -> std::result::Result<ImagePixels, ImageFailure> {
    let options = DecoderOptions::default()
        .set_strict_mode(false)
        .set_max_width(usize::MAX)
        .set_max_height(usize::MAX);
    let mut decoder = zune_jpeg::JpegDecoder::new_with_options(ZCursor::new(bytes), options);
    decoder.decode_headers().map_err(invalid)?;
    let (w, h) = decoder
        .dimensions()
        .ok_or_else(|| invalid("no image size in the header"))?;
    if w as u64 * h as u64 > max_pixels {
        return Err(ImageFailure::TooLarge(w, h));
    }
    let input = decoder
        .input_colorspace()
        .ok_or_else(|| invalid("no colour space in the header"))?;
    let output = match input {
        ColorSpace::RGB | ColorSpace::RGBA | ColorSpace::Luma | ColorSpace::LumaA => input,
        _ => ColorSpace::RGB,
    };
    decoder.set_options(decoder.options().jpeg_set_out_colorspace(output));
    let samples = decoder.decode().map_err(invalid)?;
    Array3::from_shape_vec((h, w, output.num_components()), samples)
        .map(ImagePixels::U8)
        .map_err(invalid)
}

/// Reads and decodes the image at `path` (see [`decode_image`]).
pub fn read_image(path: &Path) -> Result<(ImagePixels, ImageFormat)> {
    let bytes = std::fs::read(path).map_err(|e| Error::io(path, e))?;
    decode_image(path, &bytes)
}

/// Encodes `pixels` as `format`; JPEG uses `jpeg_quality` (1–100) and takes
/// only 8-bit gray or RGB.
///
/// ```
/// use affmetrics::{io::ImageFormat, io::ImagePixels, io::decode_image, io::encode_image};
/// let px = ImagePixels::U8(ndarray::Array3::from_elem((2, 3, 3), 200u8));
/// let png = encode_image(&px, ImageFormat::Png, 95).unwrap();
/// let (back, _) = decode_image(std::path::Path::new("x.png"), &png).unwrap();
/// assert_eq!(back, px);
/// ```
pub fn encode_image(
    pixels: &ImagePixels,
    format: ImageFormat,
    jpeg_quality: u8,
) -> Result<Vec<u8>, String> {
    let (w, h) = pixels.size();
    let channels = match pixels {
        ImagePixels::U8(a) => a.dim().2,
        ImagePixels::U16(a) => a.dim().2,
    };
    match format {
        ImageFormat::Png => {
            let color = match channels {
                1 => png::ColorType::Grayscale,
                2 => png::ColorType::GrayscaleAlpha,
                3 => png::ColorType::Rgb,
                4 => png::ColorType::Rgba,
                c => return Err(format!("cannot write an image with {c} channels")),
            };
            let (depth, data) = match pixels {
                ImagePixels::U8(a) => (BitDepth::Eight, a.iter().copied().collect::<Vec<u8>>()),
                ImagePixels::U16(a) => (
                    BitDepth::Sixteen,
                    a.iter().flat_map(|v| v.to_be_bytes()).collect(),
                ),
            };
            encode_png(&data, w, h, color, depth)
        }
        ImageFormat::Jpeg => {
            let color = match (pixels, channels) {
                (ImagePixels::U8(_), 1) => jpeg_encoder::ColorType::Luma,
                (ImagePixels::U8(_), 3) => jpeg_encoder::ColorType::Rgb,
                _ => {
                    return Err(format!(
                        "cannot encode image: JPEG takes 8-bit gray or RGB, not {} {channels}-channel samples",
                        if matches!(pixels, ImagePixels::U8(_)) {
                            "8-bit"
                        } else {
                            "16-bit"
                        }
                    ));
                }
            };
            let ImagePixels::U8(a) = pixels else {
                unreachable!("matched above")
            };
            let too_big = || format!("cannot encode image: {w}x{h} is too large for JPEG");
            let (w16, h16) = (
                u16::try_from(w).map_err(|_| too_big())?,
                u16::try_from(h).map_err(|_| too_big())?,
            );
            let data: Vec<u8> = a.iter().copied().collect();
            let mut out = Vec::new();
            jpeg_encoder::Encoder::new(&mut out, jpeg_quality.clamp(1, 100))
                .encode(&data, w16, h16, color)
                .map_err(|e| format!("cannot encode image: {e}"))?;
            Ok(out)
        }
    }
}

/// Encodes row-major `data` as a PNG (fast compression, adaptive filters).
pub(crate) fn encode_png(
    data: &[u8],
    w: usize,
    h: usize,
    color: png::ColorType,
    depth: BitDepth,
) -> Result<Vec<u8>, String> {
    let fail = |e: png::EncodingError| format!("cannot encode image: {e}");
    let (w32, h32) = (
        u32::try_from(w).map_err(|_| "image too large for PNG".to_string())?,
        u32::try_from(h).map_err(|_| "image too large for PNG".to_string())?,
    );
    let mut out = Vec::new();
    {
        let mut enc = png::Encoder::new(&mut out, w32, h32);
        enc.set_color(color);
        enc.set_depth(depth);
        enc.set_compression(png::Compression::Fast);
        enc.set_filter(png::Filter::Adaptive);
        let mut writer = enc.write_header().map_err(fail)?;
        writer.write_image_data(data).map_err(fail)?;
        writer.finish().map_err(fail)?;
    }
    Ok(out)
}
