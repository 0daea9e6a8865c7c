//! Downscaling of the supersampled bitmap: a separable triangle (tent)
//! filter whose support spans the source pixels under each output pixel and
//! one on either side, weights renormalised where the window meets the edge.

/// Weights of the source pixels under output pixel `x` of a `src → dst`
/// resize along one axis, as `(first source index, normalised weights)`.
fn tent_weights(x: usize, src: usize, dst: usize) -> (usize, Vec<f32>) {
    let ratio = src as f32 / dst as f32;
    let support = ratio.max(1.0);
    let centre = (x as f32 + 0.5) * ratio;
    let lo = ((centre - support).floor().max(0.0)) as usize;
    let hi = ((centre + support).ceil() as usize).min(src);
    let mut w: Vec<f32> = (lo..hi)
        .map(|i| {
            let t = ((i as f32 + 0.5 - centre) / support).abs();
            (1.0 - t).max(0.0)
        })
        .collect();
    let sum: f32 = w.iter().sum();
    if sum > 0.0 {
        w.iter_mut().for_each(|v| *v /= sum);
    }
    (lo, w)
}

/// Resizes an RGB8 bitmap `sw × sh` (row-major, 3 bytes per pixel) to
/// `dw × dh`: vertically first, then horizontally, rounding once at the end.
pub(crate) fn resize_rgb(src: &[u8], sw: usize, sh: usize, dw: usize, dh: usize) -> Vec<u8> {
    let rows: Vec<(usize, Vec<f32>)> = (0..dh).map(|y| tent_weights(y, sh, dh)).collect();
    let cols: Vec<(usize, Vec<f32>)> = (0..dw).map(|x| tent_weights(x, sw, dw)).collect();
    // Vertical pass: dh × sw × 3 floats.
    let mut mid = vec![0f32; dh * sw * 3];
    for (y, (lo, w)) in rows.iter().enumerate() {
        let out = &mut mid[y * sw * 3..(y + 1) * sw * 3];
        for (k, &wk) in w.iter().enumerate() {
            let row = &src[(lo + k) * sw * 3..(lo + k + 1) * sw * 3];
            for (o, &s) in out.iter_mut().zip(row) {
                *o += wk * f32::from(s);
            }
        }
    }
    let mut dst = vec![0u8; dw * dh * 3];
    for y in 0..dh {
        let line = &mid[y * sw * 3..(y + 1) * sw * 3];
        for (x, (lo, w)) in cols.iter().enumerate() {
            let mut px = [0f32; 3];
            for (k, &wk) in w.iter().enumerate() {
                let s = &line[(lo + k) * 3..(lo + k) * 3 + 3];
                for (p, &v) in px.iter_mut().zip(s) {
                    *p += wk * v;
                }
            }
            let o = &mut dst[(y * dw + x) * 3..(y * dw + x) * 3 + 3];
            for (d, p) in o.iter_mut().zip(px) {
                *d = p.round().clamp(0.0, 255.0) as u8;
            }
        }
    }
    dst
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn halving_averages_with_tent_weights() {
        // One row of 4 pixels → 2: weights 3/7·(.75, .75, .25)… at the edge,
        // (1, 3, 3, 1)/8 inside; a flat image stays flat.
        let flat = vec![100u8; 8 * 6 * 3];
        assert!(resize_rgb(&flat, 8, 6, 4, 3).iter().all(|&v| v == 100));
        let (lo, w) = tent_weights(1, 8, 4);
        assert_eq!(lo, 1);
        assert_eq!(w, vec![0.125, 0.375, 0.375, 0.125]);
        let (lo, w) = tent_weights(0, 8, 4);
        assert_eq!(lo, 0);
        assert!((w[0] - 0.75 / 1.75).abs() < 1e-6 && w.len() == 3);
    }

    #[test]
    fn a_step_is_blurred_not_shifted() {
        // Left half black, right half white, 8 → 4 columns.
        let mut src = vec![0u8; 8 * 2 * 3];
        for r in 0..2 {
            for c in 4..8 {
                src[(r * 8 + c) * 3..(r * 8 + c) * 3 + 3].fill(255);
            }
        }
        let out = resize_rgb(&src, 8, 2, 4, 1);
        let red: Vec<u8> = out.chunks(3).map(|p| p[0]).collect();
        assert_eq!(red, vec![0, 32, 223, 255]);
    }
}
