//! Reading and writing colour (or gray) images — the inputs a rescaled test
//! set needs next to its masks — as `H × W × C` arrays, keeping the format.

use std::io::Cursor;
use std::path::Path;

use image::{DynamicImage, ImageFormat as Codec};
use ndarray::Array3;

use crate::error::{Error, Result};

/// Extensions read as images (lower case).
const IMAGE_EXTENSIONS: [&str; 3] = ["png", "jpg", "jpeg"];

/// Whether `path` has an extension affmetrics reads as an image (`.png`,
/// `.jpg`, `.jpeg`, any case).
///
/// ```
/// use std::path::Path;
/// assert!(affmetrics::is_image_file(Path::new("a/0001_rgb.JPG")));
/// assert!(!affmetrics::is_image_file(Path::new("a/0001.npy")));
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
    let (codec, format) = match ext.as_deref() {
        Some("png") => (Codec::Png, ImageFormat::Png),
        Some("jpg" | "jpeg") => (Codec::Jpeg, ImageFormat::Jpeg),
        _ => {
            return Err(Error::decode(
                path,
                "unsupported image format (expected .png, .jpg or .jpeg)",
            ));
        }
    };
    let bad_image = |e: image::ImageError| Error::decode(path, format!("cannot decode image: {e}"));
    let mut reader = image::ImageReader::with_format(Cursor::new(bytes), codec);
    let mut limits = image::Limits::default();
    // 8 bytes per pixel (RGBA, 16 bits) plus the decoder's own buffers.
    limits.max_alloc = Some(max_pixels.saturating_mul(8).saturating_add(1 << 20));
    reader.limits(limits);
    let decoder = reader.into_decoder().map_err(bad_image)?;
    let (w, h) = image::ImageDecoder::dimensions(&decoder);
    if u64::from(w) * u64::from(h) > max_pixels {
        return Err(Error::decode(
            path,
            super::too_many_pixels(w as usize, h as usize, max_pixels),
        ));
    }
    let img = DynamicImage::from_decoder(decoder).map_err(bad_image)?;
    let (w, h) = (img.width() as usize, img.height() as usize);
    let shape = |c: usize| (h, w, c);
    let bad = |e: ndarray::ShapeError| Error::decode(path, e.to_string());
    let pixels = match img {
        DynamicImage::ImageLuma8(b) => {
            ImagePixels::U8(Array3::from_shape_vec(shape(1), b.into_raw()).map_err(bad)?)
        }
        DynamicImage::ImageLumaA8(b) => {
            ImagePixels::U8(Array3::from_shape_vec(shape(2), b.into_raw()).map_err(bad)?)
        }
        DynamicImage::ImageRgb8(b) => {
            ImagePixels::U8(Array3::from_shape_vec(shape(3), b.into_raw()).map_err(bad)?)
        }
        DynamicImage::ImageRgba8(b) => {
            ImagePixels::U8(Array3::from_shape_vec(shape(4), b.into_raw()).map_err(bad)?)
        }
        DynamicImage::ImageLuma16(b) => {
            ImagePixels::U16(Array3::from_shape_vec(shape(1), b.into_raw()).map_err(bad)?)
        }
        DynamicImage::ImageLumaA16(b) => {
            ImagePixels::U16(Array3::from_shape_vec(shape(2), b.into_raw()).map_err(bad)?)
        }
        DynamicImage::ImageRgb16(b) => {
            ImagePixels::U16(Array3::from_shape_vec(shape(3), b.into_raw()).map_err(bad)?)
        }
        DynamicImage::ImageRgba16(b) => {
            ImagePixels::U16(Array3::from_shape_vec(shape(4), b.into_raw()).map_err(bad)?)
        }
        other => {
            return Err(Error::decode(
                path,
                format!("unsupported pixel type {:?}", other.color()),
            ));
        }
    };
    Ok((pixels, format))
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
/// use affmetrics::{ImageFormat, ImagePixels, decode_image, encode_image};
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
    let (w32, h32) = (w as u32, h as u32);
    let wrong = || "image buffer has the wrong size".to_string();
    // One `DynamicImage` variant per sample type and channel count.
    macro_rules! image_of {
        ($a:expr, $gray:ident, $gray_alpha:ident, $rgb:ident, $rgba:ident) => {{
            let raw = $a
                .as_standard_layout()
                .into_owned()
                .into_raw_vec_and_offset()
                .0;
            macro_rules! buffer {
                () => {
                    image::ImageBuffer::from_raw(w32, h32, raw).ok_or_else(wrong)?
                };
            }
            match $a.dim().2 {
                1 => DynamicImage::$gray(buffer!()),
                2 => DynamicImage::$gray_alpha(buffer!()),
                3 => DynamicImage::$rgb(buffer!()),
                4 => DynamicImage::$rgba(buffer!()),
                c => return Err(format!("cannot write an image with {c} channels")),
            }
        }};
    }
    let img = match pixels {
        ImagePixels::U8(a) => image_of!(a, ImageLuma8, ImageLumaA8, ImageRgb8, ImageRgba8),
        ImagePixels::U16(a) => image_of!(a, ImageLuma16, ImageLumaA16, ImageRgb16, ImageRgba16),
    };
    let mut out = Cursor::new(Vec::new());
    let result = match format {
        ImageFormat::Png => {
            img.write_with_encoder(image::codecs::png::PngEncoder::new_with_quality(
                &mut out,
                image::codecs::png::CompressionType::Fast,
                image::codecs::png::FilterType::Adaptive,
            ))
        }
        ImageFormat::Jpeg => {
            img.write_with_encoder(image::codecs::jpeg::JpegEncoder::new_with_quality(
                &mut out,
                jpeg_quality.clamp(1, 100),
            ))
        }
    };
    result.map_err(|e| format!("cannot encode image: {e}"))?;
    Ok(out.into_inner())
}
