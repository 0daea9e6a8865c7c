//! Reading label masks (PNG, NPY) and images (PNG, JPEG), writing them back in
//! the same format, and writing output files atomically.

mod atomic;
mod encode;
mod image;
mod mask;
mod npy;

pub use atomic::{AtomicFile, write_atomic};
pub use encode::{MaskFormat, PngMaskFormat, encode_mask, encode_npy, encode_png_mask};
pub use image::{ImageFormat, ImagePixels, decode_image, encode_image, is_image_file, read_image};
pub use mask::{Mask, MaskReader, is_mask_file, read_mask};
pub use npy::{NpyFormat, parse_npy, parse_npy_with_format};
