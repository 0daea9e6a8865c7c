//! NPY arrays as soft maps: float (`f4`, `f8`) values as they are, integer
//! and bool arrays by value, with the kind of the array kept so that the
//! reader can scale it.

use ndarray::{Array2, ShapeBuilder};

/// What an NPY array holds.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum NpyKind {
    /// `f4` or `f8`.
    Float,
    /// `b1`.
    Bool,
    /// `u1`.
    U8,
    /// `u2`.
    U16,
    /// Another integer type (values `0..=65535`).
    OtherInt,
}

/// Parses a 2-D NPY array of floats, bools or integers into `f64` values
/// and its kind, refusing (from the header alone) more than `max_pixels`
/// elements. Float values are returned as stored (NaN included: the caller
/// judges them).
///
/// ```
/// let mut bytes = b"\x93NUMPY\x01\x00".to_vec();
/// let mut header = "{'descr': '<f8', 'fortran_order': False, 'shape': (1, 2), }".to_string();
/// while (10 + header.len() + 1) % 64 != 0 { header.push(' '); }
/// header.push('\n');
/// bytes.extend((header.len() as u16).to_le_bytes());
/// bytes.extend(header.as_bytes());
/// bytes.extend(0.25f64.to_le_bytes());
/// bytes.extend(1.0f64.to_le_bytes());
/// let (map, kind) = affmetrics::sod::parse_npy_f64(&bytes, 1 << 20).unwrap();
/// assert_eq!(map, ndarray::array![[0.25, 1.0]]);
/// assert_eq!(kind, affmetrics::sod::NpyKind::Float);
/// ```
pub fn parse_npy_f64(bytes: &[u8], max_pixels: u64) -> Result<(Array2<f64>, NpyKind), String> {
    let header = Header::parse(bytes)?;
    let n = header
        .h
        .checked_mul(header.w)
        .ok_or("NPY shape too large")?;
    if n as u64 > max_pixels {
        return Err(crate::io::too_many_pixels(header.w, header.h, max_pixels));
    }
    let descr = header.descr.as_str();
    let float = match descr.trim_start_matches(['<', '>', '=', '|']) {
        "f4" => Some(4),
        "f8" => Some(8),
        _ => None,
    };
    let Some(size) = float else {
        let (mask, format) = crate::io::parse_npy_with_format(bytes)?;
        let kind = match format.descr.trim_start_matches(['<', '>', '|']) {
            "b1" => NpyKind::Bool,
            "u1" => NpyKind::U8,
            "u2" => NpyKind::U16,
            _ => NpyKind::OtherInt,
        };
        return Ok((mask.mapv(f64::from), kind));
    };
    let big = descr.starts_with('>');
    let data = &bytes[header.data_start..];
    let needed = n * size;
    if data.len() < needed {
        return Err(format!(
            "truncated NPY data: shape ({}, {}) of {descr} needs {needed} bytes, file holds {}",
            header.h,
            header.w,
            data.len()
        ));
    }
    let values: Vec<f64> = data[..needed]
        .chunks_exact(size)
        .map(|c| decode_float(c, big))
        .collect();
    let shape = if header.fortran {
        (header.h, header.w).f()
    } else {
        (header.h, header.w).into_shape_with_order()
    };
    let array = Array2::from_shape_vec(shape, values).map_err(|e| e.to_string())?;
    Ok((array.as_standard_layout().into_owned(), NpyKind::Float))
}

fn decode_float(c: &[u8], big: bool) -> f64 {
    match (c.len(), big) {
        (4, false) => f64::from(f32::from_le_bytes([c[0], c[1], c[2], c[3]])),
        (4, true) => f64::from(f32::from_be_bytes([c[0], c[1], c[2], c[3]])),
        (_, false) => f64::from_le_bytes(c.try_into().unwrap_or([0; 8])),
        (_, true) => f64::from_be_bytes(c.try_into().unwrap_or([0; 8])),
    }
}

/// The parts of an NPY header a soft map needs.
struct Header {
    descr: String,
    fortran: bool,
    h: usize,
    w: usize,
    data_start: usize,
}

impl Header {
    fn parse(bytes: &[u8]) -> Result<Self, String> {
        let crate::io::NpyHeader {
            descr,
            fortran,
            dims,
            data_start,
        } = crate::io::parse_npy_header(bytes)?;
        let shape = format!(
            "({})",
            dims.iter()
                .map(usize::to_string)
                .collect::<Vec<_>>()
                .join(", ")
        );
        let [h, w] = dims[..] else {
            return Err(format!(
                "NPY array has shape {shape}: a soft map must be 2-D (height, width)"
            ));
        };
        if h == 0 || w == 0 {
            return Err(format!(
                "NPY array has shape ({h}, {w}): no pixels to score"
            ));
        }
        Ok(Self {
            descr,
            fortran,
            h,
            w,
            data_start,
        })
    }
}
