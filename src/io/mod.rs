//! Reading label masks (PNG, NPY) and images (PNG, JPEG), writing them back in
//! the same format, and writing output files atomically.

mod atomic;
mod encode;
mod image;
mod leftovers;
mod mask;
mod npy;

pub use atomic::{AtomicFile, write_atomic};
pub use encode::{MaskFormat, PngMaskFormat, encode_mask, encode_npy, encode_png_mask};
pub use image::{
    ImageFormat, ImagePixels, decode_image, decode_image_limited, encode_image, is_image_file,
    read_image,
};
pub use leftovers::{host_tag, remove_temporaries};
pub(crate) use leftovers::{owned_prefix, register, remove_stale, unregister};
pub use mask::{Mask, MaskReader, is_mask_file, read_mask};
pub use npy::{NpyFormat, parse_npy, parse_npy_with_format};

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
pub(crate) fn read_limited(path: &std::path::Path, max_pixels: u64) -> crate::Result<Vec<u8>> {
    let len = std::fs::metadata(path)
        .map_err(|e| crate::Error::io(path, e))?
        .len();
    let cap = max_pixels.saturating_mul(8).saturating_add(16 << 20);
    if len > cap {
        return Err(crate::Error::decode(
            path,
            format!(
                "is {len} bytes, more than a file of at most {max_pixels} pixels holds \
                 (raise the limit with --max-pixels N)"
            ),
        ));
    }
    std::fs::read(path).map_err(|e| crate::Error::io(path, e))
}
