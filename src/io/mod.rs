//! Reading label masks (PNG, NPY) and writing output files atomically.

mod atomic;
mod mask;
mod npy;

pub use atomic::{AtomicFile, write_atomic};
pub use mask::{Mask, MaskReader, is_mask_file, read_mask};
pub use npy::parse_npy;
