//! Reading soft maps and annotations: grayscale PNG (1 to 16 bits) and NPY.

use std::path::Path;

use ndarray::{Array, Array2, ArrayView, ArrayView2, Dimension};

use super::npy::{NpyKind, parse_npy_f64};
use crate::error::{Error, Result};
use crate::io::{MaskFormat, MaskReader};

/// Reads predictions as maps in `[0, 1]` and annotations as foreground
/// masks, reusing one decode buffer; refuses files of more than its pixel
/// limit from their headers. A colour PNG is read when its red, green and
/// blue are equal everywhere (and it is opaque), and refused otherwise.
#[derive(Debug, Default)]
pub struct SoftReader {
    masks: MaskReader,
    /// The last PNG file's bytes, their allocation kept for the next.
    bytes: Vec<u8>,
    /// Level buffers given back, decoded into by the next PNGs.
    spare_levels: Vec<Array2<u16>>,
    /// A foreground buffer given back, filled by the next annotation.
    spare_foreground: Option<Array2<bool>>,
}

/// Level buffers kept for reuse (a prediction's and an annotation's).
const SPARE_LEVELS: usize = 2;

/// A prediction as read: integer levels `0..=max`, or a float map in `[0, 1]`.
pub(crate) enum Prediction {
    /// A PNG's levels, or an NPY of bools, `u1` or `u2`.
    Levels {
        /// The levels.
        values: Array2<u16>,
        /// The largest level of the format (`2^d − 1`).
        max: u16,
    },
    /// A float NPY.
    Map(Array2<f64>),
}

/// A file's values with the largest value of its format.
enum Levels {
    /// Integer levels `0..=max` (a PNG of that bit depth, or an NPY of
    /// bools, `u1`, `u2` or other integers).
    Integer {
        values: Array2<u16>,
        max: u16,
        npy_other: bool,
    },
    /// Float NPY values, as stored.
    Float(Array2<f64>),
}

impl SoftReader {
    /// A reader that refuses files of more than `max_pixels` pixels.
    pub fn with_max_pixels(max_pixels: u64) -> Self {
        Self {
            masks: MaskReader::with_max_pixels(max_pixels),
            ..Self::default()
        }
    }

    fn levels(&mut self, path: &Path) -> Result<Levels> {
        let is_npy = path
            .extension()
            .is_some_and(|e| e.eq_ignore_ascii_case("npy"));
        if is_npy {
            let max = self.masks.max_pixels();
            let bytes = crate::io::read_limited(path, max)?;
            let (map, kind) = parse_npy_f64(&bytes, max).map_err(|r| Error::decode(path, r))?;
            let int = |max: u16, other: bool| Levels::Integer {
                values: map.mapv(|v| v as u16),
                max,
                npy_other: other,
            };
            return Ok(match kind {
                NpyKind::Float => Levels::Float(map),
                NpyKind::Bool => int(1, false),
                NpyKind::U8 => int(255, false),
                NpyKind::U16 => int(u16::MAX, false),
                NpyKind::OtherInt => int(u16::MAX, true),
            });
        }
        crate::io::read_limited_into(path, self.masks.max_pixels(), &mut self.bytes)?;
        let bytes = &self.bytes;
        let mut values = self
            .spare_levels
            .pop()
            .unwrap_or_else(|| Array2::zeros((0, 0)));
        let format = match self.masks.decode_into_with_format(path, bytes, &mut values) {
            Ok(format) => format,
            Err(e) => return gray_from_colour(path, bytes, self.masks.max_pixels()).ok_or(e)?,
        };
        match format {
            // A palette of grays reads as its gray levels.
            MaskFormat::Png(f) if f.palette.is_some() => {
                gray_from_colour(path, bytes, self.masks.max_pixels()).unwrap_or_else(|| {
                    Err(Error::decode(
                        path,
                        "is a palette PNG that cannot be decoded",
                    ))
                })
            }
            MaskFormat::Png(f) => Ok(Levels::Integer {
                values,
                max: ((1u32 << f.bit_depth) - 1) as u16,
                npy_other: false,
            }),
            MaskFormat::Npy(_) => Err(Error::decode(path, "unexpected NPY format")),
        }
    }

    /// Reads a prediction as a map in `[0, 1]`: a PNG of bit depth `d`
    /// divided by `2^d − 1` (255 at 8 bits, 65535 at 16), an NPY of `u1` by
    /// 255, of `u2` by 65535, of bools as 0/1, of floats as stored (every
    /// value must lie in `[0, 1]`; NaN and values outside are refused).
    pub fn read_prediction(&mut self, path: &Path) -> Result<Array2<f64>> {
        Ok(match self.read_prediction_levels(path)? {
            Prediction::Levels { values, max } => {
                let scale = f64::from(max);
                values.mapv(|v| f64::from(v) / scale)
            }
            Prediction::Map(map) => map,
        })
    }

    /// [`SoftReader::read_prediction`] before the division: the integer
    /// levels and their largest value, or the float map (checked).
    pub(crate) fn read_prediction_levels(&mut self, path: &Path) -> Result<Prediction> {
        match self.levels(path)? {
            Levels::Integer {
                npy_other: true, ..
            } => Err(Error::decode(
                path,
                "an integer NPY prediction must be uint8 (divided by 255) or uint16 (by 65535); \
                 save other maps as float in [0, 1]",
            )),
            Levels::Integer { values, max, .. } => Ok(Prediction::Levels { values, max }),
            Levels::Float(map) => {
                if let Some(((r, c), v)) =
                    map.indexed_iter().find(|(_, v)| !(0.0..=1.0).contains(*v))
                {
                    return Err(Error::decode(
                        path,
                        format!(
                            "holds {v} at row {r}, column {c}: a float prediction must lie in [0, 1] \
                             (apply the sigmoid or softmax first; NaN is not a score)"
                        ),
                    ));
                }
                Ok(Prediction::Map(map))
            }
        }
    }

    /// Reads an annotation as its foreground: values above `threshold` on
    /// the 8-bit scale ([`gt_foreground`]); float NPY values (in `[0, 1]`)
    /// above `threshold / 255`, other integer NPY values above `threshold`.
    pub fn read_annotation(&mut self, path: &Path, threshold: u8) -> Result<Array2<bool>> {
        match self.levels(path)? {
            Levels::Integer {
                values,
                npy_other: true,
                ..
            } => Ok(values.mapv(|v| v > u16::from(threshold))),
            Levels::Integer { values, max, .. } => {
                let out = self.spare_foreground.take().unwrap_or_default();
                let fg = foreground_into(values.view(), max, threshold, out);
                self.give_back(Some(values), None);
                Ok(fg)
            }
            Levels::Float(map) => {
                if let Some(((r, c), v)) = map.indexed_iter().find(|(_, v)| !v.is_finite()) {
                    return Err(Error::decode(
                        path,
                        format!("holds {v} at row {r}, column {c}: an annotation must be finite"),
                    ));
                }
                let t = f64::from(threshold) / 255.0;
                Ok(map.mapv(|v| v > t))
            }
        }
    }
}

impl SoftReader {
    /// Gives back a prediction's levels and an annotation's foreground once
    /// measured: the next reads decode into them (no allocation once they
    /// have grown). What they hold never changes what is read.
    pub(crate) fn give_back(&mut self, levels: Option<Array2<u16>>, fg: Option<Array2<bool>>) {
        if let Some(levels) = levels.filter(|_| self.spare_levels.len() < SPARE_LEVELS) {
            self.spare_levels.push(levels);
        }
        if fg.is_some() {
            self.spare_foreground = fg;
        }
    }
}

/// [`gt_foreground`] of a 2-D array into the allocation of `out`.
fn foreground_into(
    values: ArrayView2<u16>,
    max: u16,
    threshold: u8,
    out: Array2<bool>,
) -> Array2<bool> {
    let (t, max32) = (u32::from(threshold), u32::from(max));
    let (mut cells, _) = out.into_raw_vec_and_offset();
    cells.clear();
    let above = |&v: &u16| u32::from(v) * 255 > t * max32;
    // A slice's iterator knows its length: one vector loop, no growth checks.
    match values.as_slice() {
        Some(v) => cells.extend(v.iter().map(above)),
        None => cells.extend(values.iter().map(above)),
    }
    Array2::from_shape_vec(values.dim(), cells)
        .unwrap_or_else(|_| gt_foreground(values, max, threshold))
}

/// The foreground of an annotation of levels `0..=max`: on the 8-bit
/// scale, values above `threshold` (PySODMetrics' `gt > 128`). Levels of
/// fewer bits are scaled up exactly (`max` 1, 3 or 15: × 255, 85 or 17, as
/// PNG decoders expand them); a 16-bit value `v` is foreground where
/// `v > 257 · threshold`, i.e. `v / 65535 > threshold / 255`.
///
/// ```
/// use ndarray::array;
/// use affmetrics::sod::gt_foreground;
/// assert_eq!(gt_foreground(array![[128u16, 129, 255]].view(), 255, 128), array![[false, true, true]]);
/// assert_eq!(gt_foreground(array![[32896u16, 32897]].view(), 65535, 128), array![[false, true]]);
/// assert_eq!(gt_foreground(array![[0u16, 1]].view(), 1, 128), array![[false, true]]);
/// ```
pub fn gt_foreground<D: Dimension>(
    values: ArrayView<u16, D>,
    max: u16,
    threshold: u8,
) -> Array<bool, D> {
    // v / max > t / 255 without rounding: v · 255 > t · max.
    let (t, max) = (u32::from(threshold), u32::from(max));
    values.mapv(|v| u32::from(v) * 255 > t * max)
}

/// A colour PNG whose channels are all equal (a gray map saved as RGB, as
/// some tools write them) as its gray levels; `None` when it is not a
/// decodable colour image, an error when its channels differ or it is
/// transparent.
fn gray_from_colour(path: &Path, bytes: &[u8], max_pixels: u64) -> Option<Result<Levels>> {
    let (pixels, _) = crate::io::decode_image_limited(path, bytes, max_pixels).ok()?;
    let refuse = |what: &str| {
        Some(Err(Error::decode(
            path,
            format!("is a colour or palette PNG {what}: save the map as 8- or 16-bit grayscale"),
        )))
    };
    let (values, max) = match pixels {
        crate::io::ImagePixels::U8(a) => (a.mapv(u16::from), 255),
        crate::io::ImagePixels::U16(a) => (a, u16::MAX),
    };
    let channels = values.dim().2;
    if channels < 3 {
        return None;
    }
    let gray = values.index_axis(ndarray::Axis(2), 0).to_owned();
    for c in 1..3 {
        if values.index_axis(ndarray::Axis(2), c) != gray {
            return refuse("whose red, green and blue differ");
        }
    }
    if channels == 4
        && values
            .index_axis(ndarray::Axis(2), 3)
            .iter()
            .any(|&a| a != max)
    {
        return refuse("with transparent pixels");
    }
    Some(Ok(Levels::Integer {
        values: gray,
        max,
        npy_other: false,
    }))
}
