//! Writing label masks back in the format they were read in: grayscale PNG
//! (1/2/4/8/16-bit), palette PNG (same palette and transparency) or NPY (same
//! dtype and memory order).

use std::borrow::Cow;

use ndarray::ArrayView2;
use png::{BitDepth, ColorType, Compression};

use super::npy::NpyFormat;

/// How a PNG mask was stored.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct PngMaskFormat {
    /// Bits per sample: 1, 2, 4, 8 or 16.
    pub bit_depth: u8,
    /// The `PLTE` chunk (RGB triples) of a palette PNG; `None` for grayscale.
    pub palette: Option<Vec<u8>>,
    /// The `tRNS` chunk, if any.
    pub trns: Option<Vec<u8>>,
}

/// How a mask file was stored, so that it can be written back the same way.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum MaskFormat {
    /// A grayscale or palette PNG.
    Png(PngMaskFormat),
    /// A NumPy `.npy` array.
    Npy(NpyFormat),
}

impl MaskFormat {
    /// A short description, e.g. `PNG 8-bit gray`, `PNG 8-bit palette`, `NPY <i8`.
    pub fn describe(&self) -> String {
        match self {
            MaskFormat::Png(p) => format!(
                "PNG {}-bit {}",
                p.bit_depth,
                if p.palette.is_some() {
                    "palette"
                } else {
                    "gray"
                }
            ),
            MaskFormat::Npy(n) => format!("NPY {}", n.descr),
        }
    }
}

/// Encodes `mask` in `format`; the error says which value does not fit.
///
/// ```
/// use affmetrics::{io::MaskFormat, io::PngMaskFormat, io::encode_mask};
/// let m = ndarray::array![[0u16, 1], [2, 3]];
/// let gray2 = MaskFormat::Png(PngMaskFormat { bit_depth: 2, palette: None, trns: None });
/// assert!(encode_mask(m.view(), &gray2).is_ok());
/// let gray1 = MaskFormat::Png(PngMaskFormat { bit_depth: 1, palette: None, trns: None });
/// assert!(encode_mask(m.view(), &gray1).unwrap_err().contains("1-bit"));
/// ```
pub fn encode_mask(mask: ArrayView2<u16>, format: &MaskFormat) -> Result<Vec<u8>, String> {
    match format {
        MaskFormat::Png(p) => encode_png_mask(mask, p),
        MaskFormat::Npy(n) => encode_npy(mask, n),
    }
}

/// Encodes `mask` as a grayscale or palette PNG.
pub fn encode_png_mask(mask: ArrayView2<u16>, format: &PngMaskFormat) -> Result<Vec<u8>, String> {
    let (h, w) = mask.dim();
    let depth = match format.bit_depth {
        1 => BitDepth::One,
        2 => BitDepth::Two,
        4 => BitDepth::Four,
        8 => BitDepth::Eight,
        16 => BitDepth::Sixteen,
        b => return Err(format!("unsupported PNG bit depth {b}")),
    };
    let bits = u32::from(format.bit_depth);
    let mut limit = (1u32 << bits) - 1;
    if let Some(pal) = &format.palette {
        let entries = (pal.len() / 3) as u32;
        if entries == 0 {
            return Err("the palette PNG has an empty palette".into());
        }
        limit = limit.min(entries - 1);
    }
    if let Some(&bad) = mask.iter().find(|&&v| u32::from(v) > limit) {
        return Err(match &format.palette {
            Some(pal) => format!(
                "label {bad} is not an index of the file's {}-entry palette",
                pal.len() / 3
            ),
            None => format!("label {bad} does not fit a {bits}-bit grayscale PNG"),
        });
    }
    let row_bytes = (w * bits as usize).div_ceil(8);
    let mut data = vec![0u8; row_bytes * h];
    for (row, dst) in mask
        .rows()
        .into_iter()
        .zip(data.chunks_exact_mut(row_bytes))
    {
        match bits {
            16 => {
                for (d, v) in dst.chunks_exact_mut(2).zip(row) {
                    d.copy_from_slice(&v.to_be_bytes());
                }
            }
            8 => {
                for (d, &v) in dst.iter_mut().zip(row) {
                    *d = v as u8;
                }
            }
            _ => {
                let per_byte = 8 / bits as usize;
                for (i, &v) in row.iter().enumerate() {
                    let shift = 8 - bits as usize * (i % per_byte + 1);
                    dst[i / per_byte] |= (v as u8) << shift;
                }
            }
        }
    }
    let mut out = Vec::new();
    let png_err = |e: png::EncodingError| format!("PNG encoding failed: {e}");
    {
        let mut enc = png::Encoder::new(&mut out, w as u32, h as u32);
        enc.set_depth(depth);
        enc.set_compression(Compression::Fast);
        match &format.palette {
            Some(pal) => {
                enc.set_color(ColorType::Indexed);
                enc.set_palette(Cow::Borrowed(pal.as_slice()));
            }
            None => enc.set_color(ColorType::Grayscale),
        }
        if let Some(t) = &format.trns {
            enc.set_trns(Cow::Borrowed(t.as_slice()));
        }
        let mut writer = enc.write_header().map_err(png_err)?;
        writer.write_image_data(&data).map_err(png_err)?;
        writer.finish().map_err(png_err)?;
    }
    Ok(out)
}

/// Encodes `mask` as an NPY (version 1.0) file with the given dtype and
/// memory order.
///
/// ```
/// use affmetrics::{io::NpyFormat, io::encode_npy, io::parse_npy_with_format};
/// let m = ndarray::array![[0u16, 1, 2], [3, 4, 5]];
/// let f = NpyFormat { descr: ">i4".into(), fortran_order: true };
/// let bytes = encode_npy(m.view(), &f).unwrap();
/// assert_eq!(parse_npy_with_format(&bytes).unwrap(), (m, f));
/// ```
pub fn encode_npy(mask: ArrayView2<u16>, format: &NpyFormat) -> Result<Vec<u8>, String> {
    let d = format.descr.as_str();
    let (big, kind, size) = match d.as_bytes() {
        [
            o @ (b'<' | b'>' | b'|'),
            k @ (b'u' | b'i' | b'b'),
            rest @ ..,
        ] => {
            let size: usize = std::str::from_utf8(rest)
                .ok()
                .and_then(|s| s.parse().ok())
                .ok_or_else(|| format!("unsupported NPY dtype {d:?}"))?;
            (*o == b'>', *k, size)
        }
        _ => return Err(format!("unsupported NPY dtype {d:?}")),
    };
    if ![1, 2, 4, 8].contains(&size) || (kind == b'b' && size != 1) {
        return Err(format!("unsupported NPY dtype {d:?}"));
    }
    let max: u64 = match (kind, size) {
        (b'b', _) => 1,
        (b'u', 1) => 0xff,
        (b'i', 1) => 0x7f,
        (b'i', 2) => 0x7fff,
        _ => 0xffff,
    };
    if let Some(&bad) = mask.iter().find(|&&v| u64::from(v) > max) {
        return Err(format!("label {bad} does not fit the file's NPY dtype {d}"));
    }
    let (h, w) = mask.dim();
    let mut header = format!(
        "{{'descr': '{d}', 'fortran_order': {}, 'shape': ({h}, {w}), }}",
        if format.fortran_order {
            "True"
        } else {
            "False"
        }
    );
    while (10 + header.len() + 1) % 64 != 0 {
        header.push(' ');
    }
    header.push('\n');
    let mut out = Vec::with_capacity(10 + header.len() + h * w * size);
    out.extend_from_slice(b"\x93NUMPY\x01\x00");
    out.extend_from_slice(&(header.len() as u16).to_le_bytes());
    out.extend_from_slice(header.as_bytes());
    let mut push = |v: u16| {
        let le = u64::from(v).to_le_bytes();
        if big {
            out.extend(le[..size].iter().rev());
        } else {
            out.extend_from_slice(&le[..size]);
        }
    };
    if format.fortran_order {
        mask.t().iter().for_each(|&v| push(v));
    } else {
        mask.iter().for_each(|&v| push(v));
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use std::path::Path;

    use super::*;
    use crate::io::MaskReader;

    fn roundtrip(name: &str, m: &ndarray::Array2<u16>, f: &MaskFormat) {
        let bytes = encode_mask(m.view(), f).unwrap();
        let (back, format) = MaskReader::new()
            .decode_with_format(Path::new(name), &bytes)
            .unwrap();
        assert_eq!(&back, m, "{name}");
        assert_eq!(&format, f, "{name}");
    }

    #[test]
    fn every_format_round_trips() {
        let m = ndarray::Array2::from_shape_fn((5, 7), |(y, x)| ((3 * y + x) % 4) as u16);
        for bits in [2u8, 4, 8, 16] {
            let f = PngMaskFormat {
                bit_depth: bits,
                palette: None,
                trns: None,
            };
            roundtrip("m.png", &m, &MaskFormat::Png(f));
        }
        let palette = PngMaskFormat {
            bit_depth: 8,
            palette: Some((0..12).map(|i| i * 20).collect()),
            trns: Some(vec![0, 255, 255, 128]),
        };
        roundtrip("m.png", &m, &MaskFormat::Png(palette.clone()));
        let bits1 = m.mapv(|v| v % 2);
        let f = PngMaskFormat {
            bit_depth: 1,
            palette: None,
            trns: None,
        };
        roundtrip("m.png", &bits1, &MaskFormat::Png(f));
        for descr in ["|u1", "<u2", ">u2", "<i4", ">i8", "<u8", "|i1", "|b1"] {
            for fortran_order in [false, true] {
                let f = NpyFormat {
                    descr: descr.into(),
                    fortran_order,
                };
                let mm = if descr == "|b1" { &bits1 } else { &m };
                roundtrip("m.npy", mm, &MaskFormat::Npy(f));
            }
        }
        // A value beyond a 4-entry palette, or beyond int8, is refused.
        let mut big = m.clone();
        big[(0, 0)] = 200;
        assert!(encode_mask(big.view(), &MaskFormat::Png(palette)).is_err());
        let i1 = NpyFormat {
            descr: "|i1".into(),
            fortran_order: false,
        };
        assert!(
            encode_mask(big.view(), &MaskFormat::Npy(i1))
                .unwrap_err()
                .contains("200")
        );
    }
}
