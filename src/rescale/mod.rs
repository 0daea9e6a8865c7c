//! Zoom-in / zoom-out of images and label masks by an exact rational factor
//! (docs/metrics.md §4): resize the content to `round(W·s) × round(H·s)`, then
//! centre-pad (s < 1) or centre-crop (s > 1) back to `W × H`.
//!
//! Everything is integer arithmetic on `s = p/q`: the resized length is
//! `floor((2np + q) / 2q)`, the pad offset `floor((W − w')/2)`, the crop
//! offset `floor((w' − W)/2)`, and nearest neighbour reads source pixel
//! `min(floor((2d+1)·q / 2p), n−1)` for resized pixel `d`. Zoom-in computes
//! only the cropped window. Masks are resampled with nearest neighbour only,
//! so a rescaled mask holds no class id that the input lacks, except the pad
//! label.
//!
//! [`batch`] builds whole rescaled test sets on disk.

/// Writing whole rescaled sets (what `affmetrics rescale` does): listing,
/// staging, parallel processing. Used by the command line; not a stable API.
#[doc(hidden)]
pub mod batch;
mod factor;
mod resample;
mod sources;
mod staging;
#[cfg(test)]
mod tests;

use ndarray::{Array3, ArrayView2, ArrayView3};

use crate::io::Mask;

pub use factor::{Axis, Factor, NearestConvention};
pub use resample::Sample;

/// How masks are rescaled.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct MaskOptions {
    /// Label of the pixels outside the shrunk content (zoom-out): the
    /// background id by default, or e.g. the ignore id.
    pub pad_label: u16,
    /// Which source pixel nearest neighbour reads.
    pub nearest: NearestConvention,
}

/// The image resampling filter.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Interpolation {
    /// Nearest neighbour (with [`ImageOptions::nearest`]'s convention).
    Nearest,
    /// Bilinear, pixel-centre aligned: resized pixel `d` samples the source
    /// at `(d + ½)/s − ½`, clamped to the image (OpenCV's `INTER_LINEAR`; no
    /// anti-aliasing when shrinking).
    #[default]
    Bilinear,
    /// Area (box) average: resized pixel `d` averages the source interval
    /// `[d/s, (d+1)/s)` weighted by overlap (OpenCV's `INTER_AREA` when
    /// shrinking); the right choice for zoom-out.
    Area,
}

/// How images are rescaled.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct ImageOptions {
    /// The resampling filter.
    pub interp: Interpolation,
    /// The nearest-neighbour convention, for [`Interpolation::Nearest`].
    pub nearest: NearestConvention,
}

/// Rescales a label mask by `s` with nearest neighbour and returns it at the
/// input size (docs/metrics.md §4).
///
/// Output pixel `(y, x)` inside the resized content shows resized pixel
/// `(y + oy, x + ox)` (`o` = crop offset, or minus the pad offset), which reads
/// source pixel `min(floor((2d+1)·q / 2p), n−1)` on each axis
/// ([`NearestConvention::OpenCv`]: `min(floor(d·q/p), n−1)`); every other pixel
/// is [`MaskOptions::pad_label`]. `s = 1` returns an exact copy.
///
/// ```
/// use ndarray::array;
/// use affmetrics::{Factor, rescale::MaskOptions, rescale_mask};
///
/// let m = array![[1u16, 1, 2, 2], [1, 1, 2, 2], [3, 3, 4, 4], [3, 3, 4, 4]];
/// let half: Factor = "0.5".parse().unwrap();
/// // 2×2 content (source rows/cols 1 and 3), centred with offset 1.
/// assert_eq!(
///     rescale_mask(m.view(), half, &MaskOptions::default()),
///     array![[0, 0, 0, 0], [0, 1, 2, 0], [0, 3, 4, 0], [0, 0, 0, 0]]
/// );
/// let opts = MaskOptions { pad_label: 255, ..Default::default() };
/// let triple: Factor = "3".parse().unwrap();
/// // 12×12, crop offset 4: resized 4..8 reads source floor((2d+1)/6) = 1, 1, 2, 2.
/// assert_eq!(rescale_mask(m.view(), triple, &opts), array![[1, 1, 2, 2], [1, 1, 2, 2], [3, 3, 4, 4], [3, 3, 4, 4]]);
/// ```
pub fn rescale_mask(mask: ArrayView2<u16>, s: Factor, opts: &MaskOptions) -> Mask {
    if s.is_one() {
        return mask.to_owned();
    }
    resample::nearest_2d(mask, s, opts.nearest, opts.pad_label)
}

/// Rescales an `H × W × C` image (`u8` or `u16` samples) by `s` and returns
/// it at the input size, padded with 0 (black) when zooming out (docs/metrics.md
/// §4).
///
/// Bilinear and area weights are exact integers (bilinear: `(2p − r, r)/2p`
/// per axis, `r` the remainder of the sample position `((2d+1)q − p)/2p`;
/// area: the overlaps of `[dq, (d+1)q)` with `[ip, (i+1)p)`), and each output
/// sample is rounded half up once. `s = 1` returns an exact copy.
///
/// ```
/// use ndarray::array;
/// use affmetrics::{Factor, rescale::ImageOptions, rescale::Interpolation, rescale::rescale_image};
///
/// // A 1×2 gray image [0, 100] zoomed 2×: the centre window of [0, 25, 75, 100].
/// let img = array![[[0u8], [100]]];
/// let two: Factor = "2".parse().unwrap();
/// let out = rescale_image(img.view(), two, &ImageOptions::default());
/// assert_eq!(out, array![[[25u8], [75]]]);
/// // Area average at 0.5: [0, 100, 50, 50] → [50, 50], centred on black.
/// let img = array![[[0u8], [100], [50], [50]]];
/// let opts = ImageOptions { interp: Interpolation::Area, ..Default::default() };
/// let half: Factor = "1/2".parse().unwrap();
/// assert_eq!(rescale_image(img.view(), half, &opts), array![[[0u8], [50], [50], [0]]]);
/// ```
pub fn rescale_image<T: Sample>(image: ArrayView3<T>, s: Factor, opts: &ImageOptions) -> Array3<T> {
    if s.is_one() {
        return image.to_owned();
    }
    match opts.interp {
        Interpolation::Nearest => resample::nearest_3d(image, s, opts.nearest),
        Interpolation::Bilinear => resample::smooth_3d(image, s, resample::Smooth::Bilinear),
        Interpolation::Area => resample::smooth_3d(image, s, resample::Smooth::Area),
    }
}
