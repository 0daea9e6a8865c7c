//! Exact rational scale factors and the per-axis geometry of a rescale:
//! resized length, centred pad / crop offset, nearest-neighbour source index.

use std::fmt;
use std::str::FromStr;

/// Largest numerator or denominator of a reduced factor (6 decimals).
const MAX_TERM: u64 = 1_000_000;

/// A scale factor `s = p/q > 0`, kept as a reduced fraction so that `1.5` and
/// `3/2` are the same factor and no floating-point rounding enters the pixel
/// arithmetic.
///
/// Parsed from a decimal (`0.5`, `1.5`, `0.667` = 667/1000, at most 6
/// decimals) or a fraction of two decimals (`2/3`, `3/2`). Numerator and
/// denominator of the reduced fraction are at most 1,000,000.
///
/// ```
/// use affmetrics::Factor;
/// let a: Factor = "1.5".parse().unwrap();
/// let b: Factor = "3/2".parse().unwrap();
/// assert_eq!(a, b);
/// assert_eq!((a.numer(), a.denom()), (3, 2));
/// assert_eq!("0.667".parse::<Factor>().unwrap(), Factor::new(667, 1000).unwrap());
/// assert!("0".parse::<Factor>().is_err() && "-1".parse::<Factor>().is_err());
/// ```
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct Factor {
    p: u64,
    q: u64,
}

fn gcd(mut a: u64, mut b: u64) -> u64 {
    while b != 0 {
        (a, b) = (b, a % b);
    }
    a
}

impl Factor {
    /// The identity factor 1.
    pub const ONE: Factor = Factor { p: 1, q: 1 };

    /// The factor `p/q` (reduced); `None` unless both are positive and the
    /// reduced terms are at most 1,000,000.
    pub fn new(p: u64, q: u64) -> Option<Self> {
        if p == 0 || q == 0 {
            return None;
        }
        let g = gcd(p, q);
        let (p, q) = (p / g, q / g);
        (p <= MAX_TERM && q <= MAX_TERM).then_some(Self { p, q })
    }

    /// Numerator `p` of the reduced fraction.
    pub fn numer(self) -> u64 {
        self.p
    }

    /// Denominator `q` of the reduced fraction.
    pub fn denom(self) -> u64 {
        self.q
    }

    /// The nearest `f64` (for display only; pixel arithmetic never uses it).
    pub fn to_f64(self) -> f64 {
        self.p as f64 / self.q as f64
    }

    /// Whether the factor is exactly 1.
    pub fn is_one(self) -> bool {
        self.p == self.q
    }

    /// The set name `x<F>`: `F` rounded half-up to 3 decimals, trailing zeros
    /// removed; `None` if that rounds to 0.
    ///
    /// ```
    /// use affmetrics::Factor;
    /// let names: Vec<String> = ["0.5", "2/3", "1", "1.5", "2", "1/8"]
    ///     .iter()
    ///     .map(|s| s.parse::<Factor>().unwrap().set_name().unwrap())
    ///     .collect();
    /// assert_eq!(names, ["x0.5", "x0.667", "x1", "x1.5", "x2", "x0.125"]);
    /// ```
    pub fn set_name(self) -> Option<String> {
        let (p, q) = (u128::from(self.p), u128::from(self.q));
        let milli = (2000 * p + q) / (2 * q);
        if milli == 0 {
            return None;
        }
        let (int, frac) = (milli / 1000, milli % 1000);
        if frac == 0 {
            return Some(format!("x{int}"));
        }
        let frac = format!("{frac:03}");
        Some(format!("x{int}.{}", frac.trim_end_matches('0')))
    }

    /// `round(n·s) = floor((2np + q) / 2q)`: the length of an axis of `n`
    /// pixels after resizing (halves round up).
    ///
    /// ```
    /// use affmetrics::Factor;
    /// let s: Factor = "2/3".parse().unwrap();
    /// assert_eq!(s.scaled_len(160), 107); // 106.67
    /// assert_eq!(s.scaled_len(120), 80);
    /// assert_eq!("0.5".parse::<Factor>().unwrap().scaled_len(5), 3); // 2.5 rounds up
    /// ```
    pub fn scaled_len(self, n: usize) -> usize {
        let (n, p, q) = (n as u128, u128::from(self.p), u128::from(self.q));
        ((2 * n * p + q) / (2 * q)) as usize
    }
}

impl fmt::Display for Factor {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        if self.q == 1 {
            write!(f, "{}", self.p)
        } else {
            write!(f, "{}/{}", self.p, self.q)
        }
    }
}

/// Parses a non-negative decimal (`12`, `0.5`, `.5`, `1.`) into `(numerator,
/// power of ten)` exactly.
fn parse_decimal(s: &str) -> Option<(u64, u32)> {
    let (int, frac) = s.split_once('.').unwrap_or((s, ""));
    if (int.is_empty() && frac.is_empty())
        || !int.bytes().chain(frac.bytes()).all(|b| b.is_ascii_digit())
        || frac.len() > 6
        || int.len() > 12
    {
        return None;
    }
    let digits = format!("{int}{frac}");
    Some((digits.parse().ok()?, frac.len() as u32))
}

impl FromStr for Factor {
    type Err = String;

    fn from_str(s: &str) -> Result<Self, String> {
        let text = s.trim();
        let bad = || {
            format!(
                "bad scale factor {s:?}: expected a positive decimal (0.5, 1.5) or fraction (2/3) \
                 with at most 6 decimals"
            )
        };
        let (num, den) = text.split_once('/').unwrap_or((text, "1"));
        let (a, ea) = parse_decimal(num.trim()).ok_or_else(bad)?;
        let (b, eb) = parse_decimal(den.trim()).ok_or_else(bad)?;
        if b == 0 {
            return Err(format!(
                "bad scale factor {s:?}: the denominator is 0 (a fraction such as 2/3)"
            ));
        }
        if a == 0 {
            return Err(format!("bad scale factor {s:?}: it must be greater than 0"));
        }
        // a/10^ea ÷ b/10^eb = a·10^eb / (b·10^ea)
        let p = u128::from(a) * 10u128.pow(eb);
        let q = u128::from(b) * 10u128.pow(ea);
        let g = {
            let (mut x, mut y) = (p, q);
            while y != 0 {
                (x, y) = (y, x % y);
            }
            x
        };
        let (p, q) = (p / g, q / g);
        if p > u128::from(MAX_TERM) || q > u128::from(MAX_TERM) {
            return Err(format!(
                "scale factor {s:?} = {p}/{q} is too large or too precise (numerator and \
                 denominator at most {MAX_TERM})"
            ));
        }
        Factor::new(p as u64, q as u64).ok_or_else(bad)
    }
}

/// Which source pixel nearest-neighbour resizing reads.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum NearestConvention {
    /// Pixel centres (PIL, scikit-image): output `d` reads
    /// `min(floor((d + ½)/s), n−1) = min(floor((2d+1)·q / 2p), n−1)`.
    #[default]
    PixelCentre,
    /// OpenCV's `INTER_NEAREST`: output `d` reads `min(floor(d/s), n−1) =
    /// min(floor(d·q/p), n−1)` (half a pixel towards the top-left).
    OpenCv,
}

impl Factor {
    /// The source pixel that resized pixel `d` reads on an axis of `n` source
    /// pixels, under `convention`.
    ///
    /// ```
    /// use affmetrics::{Factor, rescale::NearestConvention::*};
    /// let s: Factor = "1.5".parse().unwrap();
    /// // (d + 0.5) / 1.5 for d = 0..6: 0.33, 1, 1.67, 2.33, 3, 3.67
    /// let centre: Vec<usize> = (0..6).map(|d| s.nearest_source(d, 4, PixelCentre)).collect();
    /// assert_eq!(centre, [0, 1, 1, 2, 3, 3]);
    /// let opencv: Vec<usize> = (0..6).map(|d| s.nearest_source(d, 4, OpenCv)).collect();
    /// assert_eq!(opencv, [0, 0, 1, 2, 2, 3]);
    /// ```
    pub fn nearest_source(self, d: usize, n: usize, convention: NearestConvention) -> usize {
        let (d, p, q) = (d as u128, u128::from(self.p), u128::from(self.q));
        let i = match convention {
            NearestConvention::PixelCentre => (2 * d + 1) * q / (2 * p),
            NearestConvention::OpenCv => d * q / p,
        };
        (i as usize).min(n.saturating_sub(1))
    }
}

/// The geometry of one axis: output pixel `x` (in `0..n`) shows resized pixel
/// `x + shift` when that lies in `0..resized`, and the pad value otherwise.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Axis {
    /// Source (and output) length `n`.
    pub len: usize,
    /// Resized length `round(n·s)`.
    pub resized: usize,
    /// `floor((resized − n)/2)` when zooming in (crop offset), minus
    /// `floor((n − resized)/2)` when zooming out (pad offset).
    pub shift: isize,
}

impl Axis {
    /// The geometry of an axis of `n` pixels scaled by `s`.
    ///
    /// ```
    /// use affmetrics::{rescale::Axis, Factor};
    /// let a = Axis::new(160, "0.5".parse::<Factor>().unwrap());
    /// assert_eq!((a.resized, a.shift, a.valid()), (80, -40, 40..120));
    /// let b = Axis::new(120, "1.5".parse::<Factor>().unwrap());
    /// assert_eq!((b.resized, b.shift, b.valid()), (180, 30, 0..120));
    /// ```
    pub fn new(n: usize, s: Factor) -> Self {
        let resized = s.scaled_len(n);
        let shift = if resized >= n {
            ((resized - n) / 2) as isize
        } else {
            -(((n - resized) / 2) as isize)
        };
        Self {
            len: n,
            resized,
            shift,
        }
    }

    /// The output pixels that show resized content (the rest is padding).
    pub fn valid(&self) -> std::ops::Range<usize> {
        let start = (-self.shift).max(0) as usize;
        let end = (self.resized as isize - self.shift).clamp(0, self.len as isize) as usize;
        start.min(end)..end
    }

    /// The resized coordinate shown by output pixel `x` (which must lie in
    /// [`Axis::valid`]).
    pub fn resized_index(&self, x: usize) -> usize {
        (x as isize + self.shift) as usize
    }
}
