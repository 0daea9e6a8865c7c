//! The Gaussian kernel of MATLAB's `fspecial('gaussian', n, σ)` and
//! 'same'-size convolution with zero padding (docs/metrics.md §2 step 4).
//!
//! Zero padding is MATLAB `imfilter`'s default and SciPy's
//! `convolve2d(…, mode='same')`: pixels outside the map count as 0. The
//! direct 2-D convolution is the reference; [`GaussianFilter`] uses the
//! separable form `K = k ⊗ k` when the kernel allows it (n + n taps per pixel
//! instead of n²), which agrees with the direct one to a few ulps.

use ndarray::{Array2, ArrayView2};

use super::errors::MeasureError;

/// `f64` machine epsilon, MATLAB's `eps`.
const EPS: f64 = f64::EPSILON;

/// The unnormalised `exp(−(x² + y²) / 2σ²)` on the `n × n` grid centred on 0.
fn raw_kernel(size: usize, sigma: f64) -> Array2<f64> {
    let half = (size as f64 - 1.0) / 2.0;
    Array2::from_shape_fn((size, size), |(i, j)| {
        let (y, x) = (i as f64 - half, j as f64 - half);
        (-(x * x + y * y) / (2.0 * sigma * sigma)).exp()
    })
}

/// The `size × size` Gaussian kernel exactly as MATLAB's
/// `fspecial('gaussian', size, sigma)` builds it:
/// `h(x, y) = exp(−(x² + y²) / 2σ²)` for `x, y ∈ {−(n−1)/2, …, (n−1)/2}`,
/// entries below `eps · max(h)` set to 0, then `h / Σh` (summed in MATLAB's
/// column-major order).
///
/// ```
/// let k = affmetrics::metrics::gaussian_kernel(3, 1.0).unwrap();
/// let (e1, e2) = ((-0.5f64).exp(), (-1.0f64).exp());
/// let sum = 1.0 + 4.0 * e1 + 4.0 * e2;
/// assert!((k[[1, 1]] - 1.0 / sum).abs() < 1e-16);
/// assert!((k[[0, 1]] - e1 / sum).abs() < 1e-16);
/// assert!((k[[0, 0]] - e2 / sum).abs() < 1e-16);
/// assert!((k.sum() - 1.0).abs() < 1e-15);
/// ```
///
/// A side outside `1..=1001` or a σ that is
/// not positive and finite is an error.
pub fn gaussian_kernel(size: usize, sigma: f64) -> Result<Array2<f64>, MeasureError> {
    check_kernel(size, sigma, false)?;
    Ok(kernel_of(size, sigma))
}

/// [`gaussian_kernel`] of checked parameters.
pub(crate) fn kernel_of(size: usize, sigma: f64) -> Array2<f64> {
    let mut h = raw_kernel(size, sigma);
    let max = h.iter().copied().fold(0.0, f64::max);
    h.map_inplace(|v| {
        if *v < EPS * max {
            *v = 0.0;
        }
    });
    let sum: f64 = h.t().iter().sum(); // column-major, as MATLAB's sum(h(:))
    if sum != 0.0 {
        h.map_inplace(|v| *v /= sum);
    }
    h
}

/// The normalised 1-D factor `k` of the Gaussian kernel
/// (`k(x) = exp(−x² / 2σ²) / Σ`), such that `k ⊗ k` equals
/// [`gaussian_kernel`] up to rounding, or `None` when the `eps · max`
/// cut-off zeroed an entry of the 2-D kernel (which is then not separable).
///
/// ```
/// let k = affmetrics::metrics::gaussian_factor(7, 5.0).unwrap().unwrap();
/// let k2 = affmetrics::metrics::gaussian_kernel(7, 5.0).unwrap();
/// assert!((k[0] * k[6] - k2[[0, 6]]).abs() < 1e-17);
/// assert_eq!(affmetrics::metrics::gaussian_factor(41, 1.0), Ok(None));
/// ```
///
/// The errors of [`gaussian_kernel`].
pub fn gaussian_factor(size: usize, sigma: f64) -> Result<Option<Vec<f64>>, MeasureError> {
    check_kernel(size, sigma, false)?;
    Ok(factor_of(size, sigma))
}

/// [`gaussian_factor`] of checked parameters.
fn factor_of(size: usize, sigma: f64) -> Option<Vec<f64>> {
    let h = raw_kernel(size, sigma);
    let max = h.iter().copied().fold(0.0, f64::max);
    if h.iter().any(|&v| v < EPS * max) {
        return None;
    }
    let half = (size as f64 - 1.0) / 2.0;
    let g: Vec<f64> = (0..size)
        .map(|i| {
            let x = i as f64 - half;
            (-(x * x) / (2.0 * sigma * sigma)).exp()
        })
        .collect();
    let sum: f64 = g.iter().sum();
    Some(g.into_iter().map(|v| v / sum).collect())
}

/// The largest side of a Gaussian kernel (a bound that keeps the 2-D
/// kernel's allocation small whatever a caller asks).
pub const MAX_KERNEL_SIZE: usize = 1001;

/// The Gaussian kernel's domain: a side in `1..=MAX_KERNEL_SIZE` (odd when
/// `odd`: a filter needs a centre), σ positive and finite.
pub(crate) fn check_kernel(size: usize, sigma: f64, odd: bool) -> Result<(), MeasureError> {
    let max = MAX_KERNEL_SIZE;
    if size == 0 || size > max || (odd && size % 2 == 0) {
        let parity = if odd { "odd, " } else { "" };
        return Err(MeasureError::invalid(format!(
            "kernel size {size}: it must be {parity}from 1 to {max}"
        )));
    }
    if !(sigma.is_finite() && sigma > 0.0) {
        return Err(MeasureError::invalid(format!(
            "sigma must be positive and finite, not {sigma}"
        )));
    }
    Ok(())
}

fn odd_kernel(len: usize) -> Result<(), MeasureError> {
    if len % 2 == 1 {
        Ok(())
    } else {
        Err(MeasureError::invalid(format!(
            "a kernel of side {len}: the side must be odd (a kernel needs a centre)"
        )))
    }
}

/// Direct 2-D convolution with zero padding, output the size of the input:
/// `out(r, c) = Σ_{i,j} K(i, j) · in(r + R − i, c + R − j)`, `R = (n−1)/2`,
/// terms outside the input being 0 (SciPy `convolve2d(in, K, mode='same')`).
/// The reference for [`GaussianFilter`]; `n²` multiplications per pixel.
///
/// ```
/// use ndarray::array;
/// let k = array![[0.0, 0.0, 0.0], [1.0, 2.0, 3.0], [0.0, 0.0, 0.0]];
/// let x = array![[1.0, 0.0, 0.0]];
/// // A true convolution (the kernel flipped), as SciPy's convolve2d.
/// assert_eq!(affmetrics::metrics::convolve_same(x.view(), k.view()), Ok(array![[2.0, 3.0, 0.0]]));
/// ```
///
/// A kernel that is not square with an odd side is an error.
pub fn convolve_same(
    input: ArrayView2<f64>,
    kernel: ArrayView2<f64>,
) -> Result<Array2<f64>, MeasureError> {
    let (n, m) = kernel.dim();
    if n != m {
        return Err(MeasureError::invalid(format!(
            "a {n}x{m} kernel: the kernel must be square"
        )));
    }
    odd_kernel(n)?;
    Ok(convolve(input, kernel))
}

/// [`convolve_same`] with a square kernel of odd side.
pub(crate) fn convolve(input: ArrayView2<f64>, kernel: ArrayView2<f64>) -> Array2<f64> {
    let n = kernel.nrows();
    let half = n / 2;
    let (rows, cols) = input.dim();
    Array2::from_shape_fn((rows, cols), |(r, c)| {
        let mut acc = 0.0;
        for i in 0..n {
            let Some(sr) = (r + half).checked_sub(i).filter(|&v| v < rows) else {
                continue;
            };
            for j in 0..n {
                let Some(sc) = (c + half).checked_sub(j).filter(|&v| v < cols) else {
                    continue;
                };
                acc += kernel[[i, j]] * input[[sr, sc]];
            }
        }
        acc
    })
}

/// `out[c] += k[t] · inp[c + R − t]` for every tap `t` in order, over the
/// outputs whose input lies inside: one tap at a time keeps each output's
/// summation order fixed (taps ascending, taps outside skipped) while the
/// inner loop vectorises.
#[inline]
fn correlate_line_into(out: &mut [f64], inp: &[f64], k: &[f64]) {
    let len = out.len();
    let half = k.len() / 2;
    out.fill(0.0);
    for (t, &kt) in k.iter().enumerate() {
        // Valid c: 0 ≤ c + half − t < len.
        let lo = t.saturating_sub(half);
        let hi = (len + t).saturating_sub(half).min(len);
        if lo >= hi {
            continue;
        }
        let src = &inp[lo + half - t..hi + half - t];
        for (o, &v) in out[lo..hi].iter_mut().zip(src) {
            *o += kt * v;
        }
    }
}

/// Separable convolution with zero padding, output the size of the input:
/// first along rows with `row_kernel`, then along columns with `col_kernel`
/// (`K = col_kernel ⊗ row_kernel`). Each pass sums the taps in ascending order,
/// skipping those outside the input.
///
/// ```
/// use ndarray::array;
/// let k = [0.25, 0.5, 0.25];
/// let x = array![[0.0, 0.0, 0.0], [0.0, 16.0, 0.0], [0.0, 0.0, 0.0]];
/// let y = affmetrics::metrics::convolve_same_separable(x.view(), &k, &k).unwrap();
/// assert_eq!(y, array![[1.0, 2.0, 1.0], [2.0, 4.0, 2.0], [1.0, 2.0, 1.0]]);
/// ```
///
/// A kernel of even length is an error.
pub fn convolve_same_separable(
    input: ArrayView2<f64>,
    col_kernel: &[f64],
    row_kernel: &[f64],
) -> Result<Array2<f64>, MeasureError> {
    odd_kernel(col_kernel.len())?;
    odd_kernel(row_kernel.len())?;
    let (rows, cols) = input.dim();
    let flat: Vec<f64> = input.iter().copied().collect();
    let mut tmp = Vec::new();
    let mut out = Vec::new();
    separable_into(
        &flat, rows, cols, col_kernel, row_kernel, &mut tmp, &mut out,
    );
    Ok(Array2::from_shape_vec((rows, cols), out).unwrap_or_else(|_| unreachable!()))
}

fn separable_into(
    input: &[f64],
    rows: usize,
    cols: usize,
    col_kernel: &[f64],
    row_kernel: &[f64],
    tmp: &mut Vec<f64>,
    out: &mut Vec<f64>,
) {
    assert!(
        col_kernel.len() % 2 == 1 && row_kernel.len() % 2 == 1,
        "kernels must have an odd length"
    );
    assert_eq!(input.len(), rows * cols, "input is not rows × cols");
    let n = rows * cols;
    tmp.resize(n, 0.0);
    out.resize(n, 0.0);
    if n == 0 {
        return;
    }
    for (t, i) in tmp.chunks_exact_mut(cols).zip(input.chunks_exact(cols)) {
        correlate_line_into(t, i, row_kernel);
    }
    // Columns, a whole row of outputs at a time: out(r) = Σ_t k[t] · tmp(r + R − t).
    let half = col_kernel.len() / 2;
    for (r, o) in out.chunks_exact_mut(cols).enumerate() {
        o.fill(0.0);
        for (t, &kt) in col_kernel.iter().enumerate() {
            let Some(sr) = (r + half).checked_sub(t).filter(|&v| v < rows) else {
                continue;
            };
            for (ov, &tv) in o.iter_mut().zip(&tmp[sr * cols..(sr + 1) * cols]) {
                *ov += kt * tv;
            }
        }
    }
}

/// A reusable 'same'-size, zero-padded Gaussian filter (the `EA = Et ∗ K`
/// of weighted F-beta): separable when [`gaussian_factor`] allows it,
/// otherwise the direct 2-D convolution. Keeps its scratch buffer between
/// calls.
///
/// ```
/// use affmetrics::metrics::GaussianFilter;
/// let mut f = GaussianFilter::new(3, 1.0).unwrap();
/// assert!(f.is_separable());
/// let mut out = Vec::new();
/// // A single 1 in a 1×3 map: only the middle row of the kernel meets it.
/// f.apply(&[0.0, 1.0, 0.0], 1, 3, &mut out).unwrap();
/// let k = affmetrics::metrics::gaussian_kernel(3, 1.0).unwrap();
/// assert!((out[1] - k[[1, 1]]).abs() < 1e-16 && (out[0] - k[[1, 0]]).abs() < 1e-16);
/// ```
#[derive(Debug, Clone)]
pub struct GaussianFilter {
    size: usize,
    sigma: f64,
    kernel: Array2<f64>,
    factor: Option<Vec<f64>>,
    tmp: Vec<f64>,
}

impl GaussianFilter {
    /// The filter of [`gaussian_kernel`]`(size, sigma)`; an even side is an
    /// error too.
    pub fn new(size: usize, sigma: f64) -> Result<Self, MeasureError> {
        check_kernel(size, sigma, true)?;
        Ok(Self::build(size, sigma))
    }

    /// [`GaussianFilter::new`] of checked parameters.
    pub(crate) fn build(size: usize, sigma: f64) -> Self {
        Self {
            size,
            sigma,
            kernel: kernel_of(size, sigma),
            factor: factor_of(size, sigma),
            tmp: Vec::new(),
        }
    }

    /// Whether this filter was built for `(size, sigma)`.
    pub fn matches(&self, size: usize, sigma: f64) -> bool {
        self.size == size && self.sigma.to_bits() == sigma.to_bits()
    }

    /// The 2-D kernel.
    pub fn kernel(&self) -> ArrayView2<'_, f64> {
        self.kernel.view()
    }

    /// Whether [`apply`](Self::apply) uses the separable form.
    pub fn is_separable(&self) -> bool {
        self.factor.is_some()
    }

    /// Filters the row-major `rows × cols` map `input` into `out` (resized to
    /// `rows × cols`); an `input` of another length is an error.
    pub fn apply(
        &mut self,
        input: &[f64],
        rows: usize,
        cols: usize,
        out: &mut Vec<f64>,
    ) -> Result<(), MeasureError> {
        if rows.checked_mul(cols) != Some(input.len()) {
            return Err(MeasureError::invalid(format!(
                "an input of {} values is not {rows} rows × {cols} columns",
                input.len()
            )));
        }
        self.apply_into(input, rows, cols, out);
        Ok(())
    }

    /// [`GaussianFilter::apply`] of an input of `rows × cols` values.
    pub(crate) fn apply_into(
        &mut self,
        input: &[f64],
        rows: usize,
        cols: usize,
        out: &mut Vec<f64>,
    ) {
        match &self.factor {
            Some(k) => separable_into(input, rows, cols, k, k, &mut self.tmp, out),
            None => {
                let view = ArrayView2::from_shape((rows, cols), input)
                    .unwrap_or_else(|_| panic!("input is not rows × cols"));
                let full = convolve(view, self.kernel.view());
                out.clear();
                out.extend(full.iter());
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn lcg(seed: &mut u64) -> f64 {
        *seed = seed
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        (*seed >> 11) as f64 / (1u64 << 53) as f64
    }

    #[test]
    fn fspecial_7_5_values() {
        let k = gaussian_kernel(7, 5.0).unwrap();
        // NumPy: exp(-(x²+y²)/50) / sum → centre 0.023835778808354184,
        // corner 0.016629658588054284.
        assert!((k[[3, 3]] - 0.023_835_778_808_354_184).abs() < 1e-16);
        assert!((k[[0, 0]] - 0.016_629_658_588_054_284).abs() < 1e-16);
        assert!((k.sum() - 1.0).abs() < 1e-15);
        assert_eq!(k, k.t());
    }

    #[test]
    fn cut_off_makes_kernel_non_separable() {
        let k = gaussian_kernel(21, 1.5).unwrap();
        assert_eq!(k[[0, 0]], 0.0);
        assert!(k[[10, 0]] > 0.0);
        assert!(gaussian_factor(21, 1.5).unwrap().is_none());
        assert!(!GaussianFilter::new(21, 1.5).unwrap().is_separable());
        assert!(GaussianFilter::new(7, 5.0).unwrap().is_separable());
    }

    #[test]
    fn separable_equals_direct() {
        let mut seed = 7;
        let mut f = GaussianFilter::new(7, 5.0).unwrap();
        let mut out = Vec::new();
        for (rows, cols) in [
            (1, 1),
            (1, 9),
            (9, 1),
            (2, 3),
            (6, 6),
            (7, 7),
            (13, 29),
            (40, 33),
        ] {
            for density in [0.0, 0.1, 0.5, 1.0] {
                let x = Array2::from_shape_fn((rows, cols), |_| {
                    if lcg(&mut seed) < density {
                        lcg(&mut seed)
                    } else {
                        0.0
                    }
                });
                let direct = convolve_same(x.view(), f.kernel()).unwrap();
                let flat: Vec<f64> = x.iter().copied().collect();
                f.apply(&flat, rows, cols, &mut out).unwrap();
                for (a, b) in direct.iter().zip(&out) {
                    assert!((a - b).abs() <= 1e-12, "{rows}x{cols}: {a} vs {b}");
                }
                let k = gaussian_factor(7, 5.0).unwrap().unwrap();
                let sep = convolve_same_separable(x.view(), &k, &k).unwrap();
                assert_eq!(sep.as_slice().unwrap(), &out[..]);
            }
        }
    }

    #[test]
    fn non_separable_filter_is_the_direct_one() {
        let mut f = GaussianFilter::new(5, 0.3).unwrap();
        let x = Array2::from_shape_fn((6, 8), |(r, c)| ((r * 3 + c) % 4) as f64);
        let mut out = Vec::new();
        f.apply(x.as_slice().unwrap(), 6, 8, &mut out).unwrap();
        let direct = convolve_same(x.view(), f.kernel()).unwrap();
        assert_eq!(direct.as_slice().unwrap(), &out[..]);
    }
}
