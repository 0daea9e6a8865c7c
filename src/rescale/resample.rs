//! The resampling kernels behind [`rescale_mask`](super::rescale_mask) and
//! [`rescale_image`](super::rescale_image): nearest neighbour (index tables),
//! bilinear and area (exact integer weights, rounded once).

use ndarray::{Array2, Array3, ArrayView2, ArrayView3};

use super::factor::{Axis, Factor, NearestConvention};

mod sealed {
    pub trait Sealed {}
    impl Sealed for u8 {}
    impl Sealed for u16 {}
}

/// A pixel sample type of an image: `u8` or `u16`.
pub trait Sample: sealed::Sealed + Copy + Default + Send + Sync + 'static {
    /// The value as an integer.
    fn to_u64(self) -> u64;
    /// Back from an integer that is known to fit.
    fn from_u64(v: u64) -> Self;
}

impl Sample for u8 {
    fn to_u64(self) -> u64 {
        u64::from(self)
    }
    fn from_u64(v: u64) -> Self {
        v.min(u64::from(u8::MAX)) as u8
    }
}

impl Sample for u16 {
    fn to_u64(self) -> u64 {
        u64::from(self)
    }
    fn from_u64(v: u64) -> Self {
        v.min(u64::from(u16::MAX)) as u16
    }
}

/// For every output pixel of [`Axis::valid`], the source index nearest
/// neighbour reads.
pub(super) fn nearest_table(axis: &Axis, s: Factor, conv: NearestConvention) -> Vec<usize> {
    axis.valid()
        .map(|x| s.nearest_source(axis.resized_index(x), axis.len, conv))
        .collect()
}

/// Nearest-neighbour rescale of a 2-D array; pixels outside the resized
/// content get `pad`.
pub(super) fn nearest_2d<T: Copy>(
    src: ArrayView2<T>,
    s: Factor,
    conv: NearestConvention,
    pad: T,
) -> Array2<T> {
    let (h, w) = src.dim();
    let (ay, ax) = (Axis::new(h, s), Axis::new(w, s));
    let (ys, xs) = (nearest_table(&ay, s, conv), nearest_table(&ax, s, conv));
    let (vy, vx) = (ay.valid(), ax.valid());
    let mut out = Array2::from_elem((h, w), pad);
    for (y, &sy) in vy.zip(&ys) {
        let row = src.row(sy);
        let mut dst = out.row_mut(y);
        for (x, &sx) in vx.clone().zip(&xs) {
            dst[x] = row[sx];
        }
    }
    out
}

/// Nearest-neighbour rescale of an `H × W × C` image, padding with zeros.
pub(super) fn nearest_3d<T: Sample>(
    src: ArrayView3<T>,
    s: Factor,
    conv: NearestConvention,
) -> Array3<T> {
    let (h, w, c) = src.dim();
    let (ay, ax) = (Axis::new(h, s), Axis::new(w, s));
    let (ys, xs) = (nearest_table(&ay, s, conv), nearest_table(&ax, s, conv));
    let (vy, vx) = (ay.valid(), ax.valid());
    resample_3d(src, |src, dst| {
        for (y, &sy) in vy.zip(&ys) {
            for (x, &sx) in vx.clone().zip(&xs) {
                let (o, i) = ((y * w + x) * c, (sy * w + sx) * c);
                dst[o..o + c].copy_from_slice(&src[i..i + c]);
            }
        }
    })
}

/// A zeroed output of the shape of `src`, filled by `fill(source, output)`
/// over both as row-major `H·W·C` slices.
fn resample_3d<T: Sample>(src: ArrayView3<T>, fill: impl FnOnce(&[T], &mut [T])) -> Array3<T> {
    let src = src.as_standard_layout();
    let mut out = Array3::<T>::default(src.dim());
    if let (Some(s), Some(d)) = (src.as_slice(), out.as_slice_mut()) {
        fill(s, d);
    }
    out
}

/// Per-output-sample source taps with integer weights: sample `k` is
/// `Σ_i w[off_k + i] · src[start_k + i] / den_k`.
#[derive(Debug, Default)]
struct Taps {
    start: Vec<usize>,
    off: Vec<usize>,
    w: Vec<u64>,
    den: Vec<u64>,
}

impl Taps {
    fn push(&mut self, start: usize, weights: &[u64], den: u64) {
        if self.off.is_empty() {
            self.off.push(0);
        }
        self.start.push(start);
        self.w.extend_from_slice(weights);
        self.off.push(self.w.len());
        self.den.push(den);
    }

    fn get(&self, k: usize) -> (usize, &[u64], u64) {
        (
            self.start[k],
            &self.w[self.off[k]..self.off[k + 1]],
            self.den[k],
        )
    }

    /// Bilinear, pixel-centre aligned: resized `d` samples the source at
    /// `(d + ½)/s − ½ = ((2d+1)q − p) / 2p`, clamped to `[0, n−1]`; the
    /// weights are `(2p − r, r) / 2p` with `r` the remainder.
    fn bilinear(axis: &Axis, s: Factor) -> Self {
        let (p, q) = (i128::from(s.numer()), i128::from(s.denom()));
        let n = axis.len;
        let two_p = (2 * p) as u64;
        let mut t = Taps::default();
        for x in axis.valid() {
            let d = axis.resized_index(x) as i128;
            let num = (2 * d + 1) * q - p;
            if num <= 0 {
                t.push(0, &[two_p], two_p);
                continue;
            }
            let (i0, r) = ((num / (2 * p)) as usize, (num % (2 * p)) as u64);
            if i0 + 1 >= n {
                t.push(n - 1, &[two_p], two_p);
            } else if r == 0 {
                t.push(i0, &[two_p], two_p);
            } else {
                t.push(i0, &[two_p - r, r], two_p);
            }
        }
        t
    }

    /// Area (box average): resized `d` covers `[d/s, (d+1)/s)` of the source;
    /// in units of `1/p` that is `[dq, (d+1)q)` and source pixel `i` is
    /// `[ip, (i+1)p)`, so the weights are the integer overlaps (the last
    /// sample is clipped to the source).
    fn area(axis: &Axis, s: Factor) -> Self {
        let (p, q) = (s.numer() as u128, s.denom() as u128);
        let end = axis.len as u128 * p;
        let mut t = Taps::default();
        let mut w = Vec::new();
        for x in axis.valid() {
            let d = axis.resized_index(x) as u128;
            let (lo, hi) = (d * q, ((d + 1) * q).min(end));
            let (first, last) = (lo / p, (hi - 1) / p);
            w.clear();
            for i in first..=last {
                w.push((hi.min((i + 1) * p) - lo.max(i * p)) as u64);
            }
            t.push(first as usize, &w, (hi - lo) as u64);
        }
        t
    }
}

/// The smooth kernels.
#[derive(Debug, Clone, Copy)]
pub(super) enum Smooth {
    Bilinear,
    Area,
}

/// Separable exact-integer resampling of an `H × W × C` image with the given
/// kernel; each output sample is `Σ wy·wx·v / (den_y·den_x)` rounded half up.
pub(super) fn smooth_3d<T: Sample>(src: ArrayView3<T>, s: Factor, kernel: Smooth) -> Array3<T> {
    let (h, w, c) = src.dim();
    let (ay, ax) = (Axis::new(h, s), Axis::new(w, s));
    let (ty, tx) = match kernel {
        Smooth::Bilinear => (Taps::bilinear(&ay, s), Taps::bilinear(&ax, s)),
        Smooth::Area => (Taps::area(&ay, s), Taps::area(&ax, s)),
    };
    let (vy, vx) = (ay.valid(), ax.valid());
    resample_3d(src, |src, dst| {
        smooth_fill(src, dst, (h, w, c), (&ty, &tx), vy, vx)
    })
}

/// The body of [`smooth_3d`] over row-major slices.
fn smooth_fill<T: Sample>(
    src: &[T],
    dst: &mut [T],
    (h, w, c): (usize, usize, usize),
    (ty, tx): (&Taps, &Taps),
    vy: std::ops::Range<usize>,
    vx: std::ops::Range<usize>,
) {
    let row_len = vx.len() * c;
    // Horizontal passes of source rows, computed once and dropped when no
    // later output row needs them (the taps' starts never decrease).
    let mut cache: Vec<Option<Vec<u64>>> = vec![None; h];
    let mut dropped = 0;
    let mut acc = vec![0u64; row_len];
    for (k, y) in vy.enumerate() {
        let (sy, wy, dy) = ty.get(k);
        for row in &mut cache[dropped.min(sy)..sy] {
            *row = None;
        }
        dropped = dropped.max(sy);
        acc.iter_mut().for_each(|a| *a = 0);
        for (j, &wj) in wy.iter().enumerate() {
            let r = sy + j;
            let hrow = cache[r].get_or_insert_with(|| {
                horizontal(&src[r * w * c..(r + 1) * w * c], tx, c, row_len)
            });
            for (a, &v) in acc.iter_mut().zip(hrow.iter()) {
                *a += wj * v;
            }
        }
        let base = (y * w + vx.start) * c;
        for (kx, chunk) in acc.chunks_exact(c).enumerate() {
            let den = dy * tx.den[kx];
            let o = base + kx * c;
            for (ch, &a) in chunk.iter().enumerate() {
                dst[o + ch] = T::from_u64((2 * a + den) / (2 * den));
            }
        }
    }
}

/// `Σ_i wx_i · row[start + i]` for every valid output column and channel.
fn horizontal<T: Sample>(row: &[T], tx: &Taps, c: usize, row_len: usize) -> Vec<u64> {
    let mut out = vec![0u64; row_len];
    for (k, o) in out.chunks_exact_mut(c).enumerate() {
        let (sx, wx, _) = tx.get(k);
        for (i, &wi) in wx.iter().enumerate() {
            let px = &row[(sx + i) * c..(sx + i + 1) * c];
            for (a, v) in o.iter_mut().zip(px) {
                *a += wi * v.to_u64();
            }
        }
    }
    out
}
