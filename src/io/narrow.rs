//! Masks as they are stored: an 8-bit PNG decodes straight into 8-bit
//! labels (what the evaluator measures without widening), anything else
//! into 16-bit labels.

use std::fs::File;
use std::io::BufReader;
use std::path::Path;

use ndarray::Array2;
use png::BitDepth;

use super::mask::{Mask, MaskReader, OpenPng, is_png};
use crate::error::{Error, Result};

impl MaskReader {
    /// Reads the mask at `path` into `out` as it is stored: an 8-bit PNG
    /// (gray or palette) straight into 8-bit labels — no widening, no copy —
    /// anything else as 16-bit labels. Reuses `out`'s allocations.
    pub(crate) fn read_labels_into(&mut self, path: &Path, out: &mut LabelMask) -> Result<()> {
        if !is_png(path) {
            let mut wide = out.take_wide();
            self.read_into(path, &mut wide)?;
            *out = LabelMask::U16(wide);
            return Ok(());
        }
        let file = File::open(path).map_err(|e| Error::io(path, e))?;
        let open = self.open_png(path, BufReader::new(file))?;
        if open.depth != BitDepth::Eight {
            let mut wide = out.take_wide();
            self.decode_opened(path, open, &mut wide)?;
            *out = LabelMask::U16(wide);
            return Ok(());
        }
        let OpenPng {
            mut reader,
            width,
            height,
            interlaced,
            ..
        } = open;
        let (mut samples, _) = out.take_narrow().into_raw_vec_and_offset();
        let size = reader.output_buffer_size();
        if let Some(size) = size.filter(|&s| s <= super::png_rows::WHOLE_FRAME_BYTES) {
            if interlaced {
                // Passes are ORed into the buffer (see `decode_opened`).
                samples.clear();
            }
            samples.resize(size, 0);
            let frame = reader
                .next_frame(&mut samples)
                .map_err(|e| Error::decode(path, format!("corrupt or truncated PNG data: {e}")))?;
            // One byte per pixel: the rows are contiguous, `line == width`.
            if frame.line_size != width {
                return Err(Error::decode(path, "unexpected 8-bit row size"));
            }
            samples.truncate(width * height);
        } else {
            // One byte per pixel: each scanline is the row's labels.
            super::png_rows::read_rows_u8(
                &mut reader,
                path,
                (width, height),
                interlaced,
                self.scratch(),
                &mut samples,
            )?;
        }
        *out = LabelMask::U8(
            Array2::from_shape_vec((height, width), samples)
                .map_err(|e| Error::decode(path, format!("bad image shape: {e}")))?,
        );
        Ok(())
    }
}

/// A decoded mask as it is stored: 8-bit PNGs keep 8-bit labels.
#[derive(Debug)]
pub(crate) enum LabelMask {
    /// From an 8-bit PNG.
    U8(Array2<u8>),
    /// Everything else.
    U16(Mask),
}

impl Default for LabelMask {
    fn default() -> Self {
        LabelMask::U16(Mask::zeros((0, 0)))
    }
}

impl LabelMask {
    /// The 16-bit buffer for reuse (empty if this held 8-bit labels).
    fn take_wide(&mut self) -> Mask {
        match std::mem::take(self) {
            LabelMask::U16(m) => m,
            LabelMask::U8(_) => Mask::zeros((0, 0)),
        }
    }

    /// The 8-bit buffer for reuse (empty if this held 16-bit labels).
    fn take_narrow(&mut self) -> Array2<u8> {
        match std::mem::take(self) {
            LabelMask::U8(m) => m,
            LabelMask::U16(_) => Array2::zeros((0, 0)),
        }
    }

    /// The labels widened into `out` (reusing its allocation).
    pub(crate) fn widen_into(&self, out: &mut Mask) {
        match self {
            LabelMask::U16(m) => out.clone_from(m),
            LabelMask::U8(m) => {
                let (mut v, _) =
                    std::mem::replace(out, Mask::zeros((0, 0))).into_raw_vec_and_offset();
                v.clear();
                v.extend(m.iter().map(|&l| u16::from(l)));
                *out = Array2::from_shape_vec(m.dim(), v).expect("same shape");
            }
        }
    }
}
