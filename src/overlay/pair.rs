//! One pair of files to one overlay: read, validate, count, draw.

use std::path::Path;

use super::{OverlayOptions, Picture, render_overlay};
use crate::dataset::Pair;
use crate::error::{Error, Result};
use crate::evaluate::{EvalScratch, Evaluator, ImageRecord};
use crate::io::{ImagePixels, decode_image_limited};

/// Reads the pair (and its RGB `image`, when given), checks labels and
/// sizes as `score` does, and draws its overlay. The record holds the
/// pair's measures (those `evaluator` computes; counts are needed, so its
/// options must include the Jaccard family).
///
/// # Errors
/// A file that cannot be read or decoded, labels out of range, or sizes
/// that differ (the message names both files).
pub fn overlay_pair(
    pair: &Pair,
    image: Option<&Path>,
    evaluator: &Evaluator,
    opts: &OverlayOptions,
    scratch: &mut EvalScratch,
) -> Result<(Picture, ImageRecord)> {
    let record = evaluator.evaluate_pair(pair, scratch)?;
    let max_pixels = evaluator.options().max_pixels;
    let pixels: Option<ImagePixels> = match image {
        Some(path) => {
            let bytes = crate::io::read_limited(path, max_pixels)?;
            let (px, _) = decode_image_limited(path, &bytes, max_pixels)?;
            if px.size() != record.size {
                let ((w, h), (gw, gh)) = (px.size(), record.size);
                return Err(Error::format(
                    path,
                    format!(
                        "the image is {w}×{h} pixels but its annotation {} is {gw}×{gh}",
                        pair.gt.display()
                    ),
                ));
            }
            Some(px)
        }
        None => None,
    };
    let (pred, gt) = scratch.masks();
    let counts = record.counts.as_deref().unwrap_or(&[]);
    let picture = render_overlay(pred.view(), gt.view(), pixels.as_ref(), counts, opts)
        .map_err(|e| Error::Config(format!("{}: {e}", pair.gt.display())))?;
    Ok((picture, record))
}
