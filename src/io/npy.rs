//! A reader for 2-D NumPy `.npy` arrays of integer class ids.
//!
//! Format: magic `\x93NUMPY`, version byte pair, header length (u16 for
//! version 1, u32 for versions 2 and 3), a Python dict literal with `descr`,
//! `fortran_order` and `shape`, then the raw little- or big-endian data.

use ndarray::{Array2, ShapeBuilder};

/// Parses an NPY file's bytes into a mask of `u16` class ids.
///
/// Accepts 2-D arrays of `bool`, `i1`, `u1`, `i2`, `u2`, `i4`, `u4`, `i8`,
/// `u8` in either byte order and either memory order. Values must lie in
/// `0..=65535`; the error says which value does not.
///
/// ```
/// // A 1×2 little-endian uint8 array [[3, 4]] as NumPy writes it.
/// let mut bytes = b"\x93NUMPY\x01\x00".to_vec();
/// let mut header = "{'descr': '|u1', 'fortran_order': False, 'shape': (1, 2), }".to_string();
/// while (10 + header.len() + 1) % 64 != 0 { header.push(' '); }
/// header.push('\n');
/// bytes.extend((header.len() as u16).to_le_bytes());
/// bytes.extend(header.as_bytes());
/// bytes.extend([3u8, 4]);
/// let mask = affmetrics::io::parse_npy(&bytes).unwrap();
/// assert_eq!(mask, ndarray::array![[3u16, 4]]);
/// ```
pub fn parse_npy(bytes: &[u8]) -> Result<Array2<u16>, String> {
    parse_npy_with_format(bytes).map(|(mask, _)| mask)
}

/// The storage layout of an NPY mask, kept so that a rescaled mask can be
/// written back the way it was read (see [`encode_npy`](super::encode_npy)).
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct NpyFormat {
    /// The dtype string, e.g. `<u2`, `|u1`, `>i8`, `|b1` (`=` read as `<`).
    pub descr: String,
    /// Whether the data is stored column-major.
    pub fortran_order: bool,
}

/// [`parse_npy`], also returning the dtype and memory order of the file.
///
/// ```
/// let mut bytes = b"\x93NUMPY\x01\x00".to_vec();
/// let mut header = "{'descr': '<i8', 'fortran_order': False, 'shape': (1, 1), }".to_string();
/// while (10 + header.len() + 1) % 64 != 0 { header.push(' '); }
/// header.push('\n');
/// bytes.extend((header.len() as u16).to_le_bytes());
/// bytes.extend(header.as_bytes());
/// bytes.extend(7i64.to_le_bytes());
/// let (mask, format) = affmetrics::io::parse_npy_with_format(&bytes).unwrap();
/// assert_eq!(mask, ndarray::array![[7u16]]);
/// assert_eq!((format.descr.as_str(), format.fortran_order), ("<i8", false));
/// ```
pub fn parse_npy_with_format(bytes: &[u8]) -> Result<(Array2<u16>, NpyFormat), String> {
    parse_npy_limited(bytes, u64::MAX)
}

/// [`parse_npy_with_format`] refusing, from the header alone, an array of
/// more than `max_pixels` elements (before anything is allocated).
pub(crate) fn parse_npy_limited(
    bytes: &[u8],
    max_pixels: u64,
) -> Result<(Array2<u16>, NpyFormat), String> {
    let NpyHeader {
        descr,
        fortran,
        dims,
        data_start,
    } = parse_npy_header(bytes)?;
    let descr = descr.as_str();
    if dims.len() != 2 {
        return Err(format!(
            "NPY array has shape ({}), a label mask must be 2-D (height, width){}",
            dims.iter()
                .map(|d| d.to_string())
                .collect::<Vec<_>>()
                .join(", "),
            if dims.len() == 3 && (dims[0] == 1 || dims[2] == 1) {
                "; squeeze the channel axis before saving"
            } else {
                ""
            }
        ));
    }
    let (h, w) = (dims[0], dims[1]);
    if h == 0 || w == 0 {
        return Err(format!(
            "NPY array has shape ({h}, {w}): an empty mask has no pixels to score"
        ));
    }
    let (order, kind, size) = parse_descr(descr)?;
    let n = h.checked_mul(w).ok_or("NPY shape too large")?;
    if n as u64 > max_pixels {
        return Err(super::too_many_pixels(w, h, max_pixels));
    }
    let data = &bytes[data_start..];
    let needed = n.checked_mul(size).ok_or("NPY shape too large")?;
    if data.len() < needed {
        return Err(format!(
            "truncated NPY data: shape ({h}, {w}) of {descr} needs {needed} bytes, file holds {}",
            data.len()
        ));
    }
    let boolean = descr == "|b1";
    let mut values = Vec::with_capacity(n);
    for chunk in data[..needed].chunks_exact(size) {
        let v = decode_value(chunk, order, kind);
        if boolean && v > 1 {
            return Err(format!(
                "NPY bool array holds the byte {v}, which is neither False (0) nor True (1): the file is corrupt"
            ));
        }
        if !(0..=i128::from(u16::MAX)).contains(&v) {
            return Err(format!(
                "NPY value {v} is not a class id in 0..=65535 (remap ignore labels such as -1 to e.g. 255)"
            ));
        }
        values.push(v as u16);
    }
    let shape = if fortran {
        (h, w).f()
    } else {
        (h, w).into_shape_with_order()
    };
    let array = Array2::from_shape_vec(shape, values).map_err(|e| e.to_string())?;
    // Normalise to standard (C) layout so downstream code can use slices.
    let array = if fortran {
        array.as_standard_layout().into_owned()
    } else {
        array
    };
    // `=` (native) and no mark are read as little-endian above; say so
    // explicitly (one byte needs no order: `|`).
    let descr = match descr.strip_prefix('=') {
        Some(rest) => format!("<{rest}"),
        None if descr.starts_with(['u', 'i']) => {
            format!("{}{descr}", if descr.ends_with('1') { '|' } else { '<' })
        }
        None => descr.to_string(),
    };
    Ok((
        array,
        NpyFormat {
            descr,
            fortran_order: fortran,
        },
    ))
}

/// The parts of an NPY header both readers need: the dtype as written,
/// the order, the shape, and where the data start.
pub(crate) struct NpyHeader {
    /// `descr`, quotes removed (`<u2`, `|b1`, …).
    pub descr: String,
    /// Whether the data are in column-major (Fortran) order.
    pub fortran: bool,
    /// The shape, as listed.
    pub dims: Vec<usize>,
    /// The offset of the first data byte.
    pub data_start: usize,
}

/// Parses the magic, version and header dict of an NPY file: a key named
/// twice and a `fortran_order` other than `True`/`False` are refused.
pub(crate) fn parse_npy_header(bytes: &[u8]) -> Result<NpyHeader, String> {
    const MAGIC: &[u8] = b"\x93NUMPY";
    if bytes.len() < 10 || &bytes[..6] != MAGIC {
        return Err("not an NPY file (missing the \\x93NUMPY magic)".into());
    }
    let major = bytes[6];
    let (header_len, start) = match major {
        1 => (usize::from(u16::from_le_bytes([bytes[8], bytes[9]])), 10),
        2 | 3 => {
            if bytes.len() < 12 {
                return Err("truncated NPY header".into());
            }
            let n = u32::from_le_bytes([bytes[8], bytes[9], bytes[10], bytes[11]]);
            (n as usize, 12)
        }
        v => return Err(format!("unsupported NPY format version {v}")),
    };
    let header = bytes
        .get(start..start + header_len)
        .ok_or("truncated NPY header")?;
    let header = std::str::from_utf8(header).map_err(|_| "NPY header is not text")?;
    // NumPy's header is a Python dict literal, whose last repeated key wins;
    // a header that names a key twice is refused rather than guessed.
    for key in ["descr", "fortran_order", "shape"] {
        let times = header.matches(&format!("'{key}'")).count()
            + header.matches(&format!("\"{key}\"")).count();
        if times > 1 {
            return Err(format!(
                "NPY header names '{key}' {times} times (NumPy would take the last, we would take the first): the file is corrupt"
            ));
        }
    }
    let descr = dict_value(header, "descr").ok_or("NPY header has no 'descr'")?;
    let descr = descr.trim_matches(|c| c == '\'' || c == '"');
    let fortran = dict_value(header, "fortran_order").ok_or("NPY header has no 'fortran_order'")?;
    let fortran = match fortran.trim() {
        "True" => true,
        "False" => false,
        other => return Err(format!("bad fortran_order {other:?} in NPY header")),
    };
    let shape = dict_value(header, "shape").ok_or("NPY header has no 'shape'")?;
    let dims: Vec<usize> = shape
        .trim_matches(|c| c == '(' || c == ')')
        .split(',')
        .map(str::trim)
        .filter(|s| !s.is_empty())
        .map(|s| {
            s.parse::<usize>()
                .map_err(|_| format!("bad shape {shape:?}"))
        })
        .collect::<Result<_, _>>()?;
    Ok(NpyHeader {
        descr: descr.to_string(),
        fortran,
        dims,
        data_start: start + header_len,
    })
}

#[derive(Clone, Copy)]
enum Order {
    Little,
    Big,
}

#[derive(Clone, Copy)]
enum Kind {
    Unsigned,
    Signed,
}

fn parse_descr(descr: &str) -> Result<(Order, Kind, usize), String> {
    let unsupported = || {
        format!(
            "NPY dtype descriptor {descr:?} is not an integer label type: expected a NumPy \
             descriptor such as '|u1', '<u2', '<i4' or '<i8' (save uint8, uint16, int32 or int64 arrays)"
        )
    };
    if descr == "|b1" {
        return Ok((Order::Little, Kind::Unsigned, 1));
    }
    // A descriptor without a byte-order mark (`u1`, `i8`) means native
    // order, which NumPy writes as `<` on every platform it runs on here.
    let descr = match descr.chars().next() {
        Some('u' | 'i') => format!("={descr}"),
        _ => descr.to_string(),
    };
    let mut chars = descr.chars();
    let order = match chars.next() {
        Some('<' | '|' | '=') => Order::Little,
        Some('>') => Order::Big,
        _ => return Err(unsupported()),
    };
    let kind = match chars.next() {
        Some('u') => Kind::Unsigned,
        Some('i') => Kind::Signed,
        _ => return Err(unsupported()),
    };
    let size: usize = chars.as_str().parse().map_err(|_| unsupported())?;
    if ![1, 2, 4, 8].contains(&size) {
        return Err(unsupported());
    }
    Ok((order, kind, size))
}

fn decode_value(chunk: &[u8], order: Order, kind: Kind) -> i128 {
    let mut raw = [0u8; 8];
    let n = chunk.len();
    match order {
        Order::Little => raw[..n].copy_from_slice(chunk),
        Order::Big => {
            for (i, b) in chunk.iter().rev().enumerate() {
                raw[i] = *b;
            }
        }
    }
    let unsigned = u64::from_le_bytes(raw);
    match kind {
        Kind::Unsigned => i128::from(unsigned),
        Kind::Signed => {
            let shift = 64 - 8 * n as u32;
            i128::from(((unsigned << shift) as i64) >> shift)
        }
    }
}

/// Finds the text of `key`'s value in a Python dict literal (values here are
/// a quoted string, `True`/`False`, or a parenthesised tuple).
pub(crate) fn dict_value<'a>(header: &'a str, key: &str) -> Option<&'a str> {
    let pos = header
        .find(&format!("'{key}'"))
        .or_else(|| header.find(&format!("\"{key}\"")))?;
    let rest = &header[pos + key.len() + 2..];
    let rest = rest.trim_start().strip_prefix(':')?.trim_start();
    let end = if rest.starts_with('(') {
        rest.find(')')? + 1
    } else if let Some(q) = rest.chars().next().filter(|c| *c == '\'' || *c == '"') {
        rest[1..].find(q)? + 2
    } else {
        rest.find([',', '}'])?
    };
    Some(&rest[..end])
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_header_key_given_twice_is_refused() {
        let file = |header: &str| {
            let mut header = header.to_string();
            while (10 + header.len() + 1) % 64 != 0 {
                header.push(' ');
            }
            header.push('\n');
            let mut bytes = b"\x93NUMPY\x01\x00".to_vec();
            bytes.extend((header.len() as u16).to_le_bytes());
            bytes.extend(header.as_bytes());
            bytes.extend([3u8, 4]);
            bytes
        };
        let ok = file("{'descr': '|u1', 'fortran_order': False, 'shape': (1, 2), }");
        assert!(parse_npy_with_format(&ok).is_ok());
        for (header, key) in [
            (
                "{'descr': '|u1', 'fortran_order': False, 'shape': (1, 1), 'shape': (1, 2), }",
                "'shape' 2 times",
            ),
            (
                "{\"descr\": '<u2', 'descr': '|u1', 'fortran_order': False, 'shape': (1, 2), }",
                "'descr' 2 times",
            ),
            (
                "{'descr': '|u1', 'fortran_order': True, 'fortran_order': False, 'shape': (1, 2), }",
                "'fortran_order' 2 times",
            ),
        ] {
            let e = parse_npy_with_format(&file(header)).unwrap_err();
            assert!(e.contains(key), "{header}: {e}");
        }
    }

    fn npy(descr: &str, shape: &str, fortran: bool, data: &[u8]) -> Vec<u8> {
        let mut header = format!(
            "{{'descr': '{descr}', 'fortran_order': {}, 'shape': {shape}, }}",
            if fortran { "True" } else { "False" }
        );
        while (10 + header.len() + 1) % 64 != 0 {
            header.push(' ');
        }
        header.push('\n');
        let mut bytes = b"\x93NUMPY\x01\x00".to_vec();
        bytes.extend((header.len() as u16).to_le_bytes());
        bytes.extend(header.as_bytes());
        bytes.extend(data);
        bytes
    }

    #[test]
    fn reads_int64_and_big_endian_and_fortran() {
        let data: Vec<u8> = [1i64, 2, 3, 4, 5, 6]
            .iter()
            .flat_map(|v| v.to_le_bytes())
            .collect();
        let m = parse_npy(&npy("<i8", "(2, 3)", false, &data)).unwrap();
        assert_eq!(m, ndarray::array![[1u16, 2, 3], [4, 5, 6]]);
        let data: Vec<u8> = [1u16, 2, 3, 4]
            .iter()
            .flat_map(|v| v.to_be_bytes())
            .collect();
        let m = parse_npy(&npy(">u2", "(2, 2)", false, &data)).unwrap();
        assert_eq!(m, ndarray::array![[1u16, 2], [3, 4]]);
        // Fortran order: column-major data [[1, 2], [3, 4]] is stored 1, 3, 2, 4.
        let data: Vec<u8> = [1i32, 3, 2, 4]
            .iter()
            .flat_map(|v| v.to_le_bytes())
            .collect();
        let m = parse_npy(&npy("<i4", "(2, 2)", true, &data)).unwrap();
        assert_eq!(m, ndarray::array![[1u16, 2], [3, 4]]);
    }

    #[test]
    fn refuses_bad_arrays() {
        let data: Vec<u8> = [-1i32, 0].iter().flat_map(|v| v.to_le_bytes()).collect();
        let e = parse_npy(&npy("<i4", "(1, 2)", false, &data)).unwrap_err();
        assert!(e.contains("-1"), "{e}");
        let e = parse_npy(&npy("<f4", "(1, 1)", false, &[0; 4])).unwrap_err();
        assert!(e.contains("not an integer"), "{e}");
        let e = parse_npy(&npy("|u1", "(1, 2, 3)", false, &[0; 6])).unwrap_err();
        assert!(e.contains("2-D"), "{e}");
        let e = parse_npy(&npy("|u1", "(4, 4)", false, &[0; 3])).unwrap_err();
        assert!(e.contains("truncated"), "{e}");
        assert!(parse_npy(b"hello world").is_err());
    }
}
