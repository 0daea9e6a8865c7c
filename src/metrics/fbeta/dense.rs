//! The dense evaluation: the exact distance transform and the separable
//! Gaussian filter over every pixel of the window.

use super::{FbetaParams, FbetaResult, FbetaScratch, alpha};
use crate::metrics::filter::GaussianFilter;

impl FbetaScratch {
    /// The dense computation on the window: the exact distance transform
    /// and the separable filter over every window pixel.
    pub(super) fn dense_on_window(
        &mut self,
        sum_y: f64,
        h: usize,
        w: usize,
        params: &FbetaParams,
    ) -> FbetaResult {
        self.dt.fill(&self.y, h, w);
        self.full_edt = true;
        // 3. Et
        self.et.clear();
        let (nr, nc) = (self.dt.nearest_rows(), self.dt.nearest_cols());
        for (i, (&y, &e)) in self.y.iter().zip(&self.e).enumerate() {
            let v = if y {
                e
            } else {
                self.e[nr[i] as usize * w + nc[i] as usize]
            };
            self.et.push(f64::from(u8::from(v)));
        }
        // 4. EA
        let filter = match &mut self.filter {
            Some(f) if f.matches(params.kernel_size, params.sigma) => f,
            slot => slot.insert(GaussianFilter::build(params.kernel_size, params.sigma)),
        };
        filter.apply_into(&self.et, h, w, &mut self.ea);
        // 5.–8. E is 0 or 1: Ew = min(1, EA) on Y, B off Y, 0 where E = 0.
        let a = alpha();
        let (fnw, fpw) = self.weighted_errors(
            h,
            w,
            |s, _, _, i| 1.0f64.min(s.ea[i]),
            |s, r, c, _| 2.0 - (a * s.dt.distance(r, c)).exp(),
        );
        FbetaResult::from_weighted_errors(sum_y, fnw, fpw, params)
    }
}
