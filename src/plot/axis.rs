//! The value axis: its range, tick positions ("nice" steps of 1, 2 and 5
//! times a power of ten) and tick labels.

use super::options::YRange;

/// How a figure wants its automatic range.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Fit {
    /// Bars: the axis includes 0 and has no padding at the baseline.
    Bars,
    /// Curves and boxes: a small margin beyond the outer ticks so markers
    /// and whisker caps on the extreme ticks are not cut by the frame.
    Spread,
}

/// A finished value axis.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct ValueAxis {
    /// Lower end of the drawn range.
    pub lo: f64,
    /// Upper end of the drawn range.
    pub hi: f64,
    /// Tick positions, ascending, all inside `lo..=hi`.
    pub ticks: Vec<f64>,
    /// Digits after the decimal point in tick labels.
    pub decimals: usize,
}

impl ValueAxis {
    /// Builds the axis for data spanning `data_min..=data_max` (finite),
    /// aiming at about `target` ticks. Errors describe a bad fixed range.
    pub(crate) fn new(
        range: YRange,
        fit: Fit,
        (data_min, data_max): (f64, f64),
        target: usize,
    ) -> Result<Self, String> {
        match range {
            YRange::Percent0To100 => {
                let step = if target >= 9 { 10.0 } else { 20.0 };
                let pad = if fit == Fit::Spread { 2.0 } else { 0.0 };
                Ok(Self::with_step(0.0, 100.0, step, -pad, 100.0 + pad))
            }
            YRange::Fixed { min, max } => {
                if !(min.is_finite() && max.is_finite() && min < max) {
                    return Err(format!(
                        "the value axis range {min}..{max} is not an increasing pair of finite numbers"
                    ));
                }
                let step = nice_step(max - min, target);
                let first = (min / step - 1e-9).ceil() * step;
                let last = (max / step + 1e-9).floor() * step;
                Ok(Self::with_step(first, last, step, min, max))
            }
            YRange::Auto => Ok(Self::auto(fit, data_min, data_max, target)),
        }
    }

    fn auto(fit: Fit, data_min: f64, data_max: f64, target: usize) -> Self {
        let (mut lo, mut hi) = (data_min, data_max);
        match fit {
            Fit::Bars => {
                // Headroom, so the tallest bar does not touch the frame.
                lo = (lo * 1.04).min(0.0);
                hi = (hi * 1.04).max(0.0);
            }
            // Percentages near zero read best against a zero origin.
            Fit::Spread if lo >= 0.0 && lo <= 0.25 * hi => lo = 0.0,
            Fit::Spread => {}
        }
        if hi - lo <= f64::EPSILON * hi.abs().max(1.0) {
            let half = (hi.abs() * 0.1).max(1.0);
            if fit == Fit::Bars && lo == 0.0 {
                hi += 2.0 * half;
            } else {
                lo -= half;
                hi += half;
            }
        }
        let step = nice_step(hi - lo, target);
        let mut first = (lo / step + 1e-9).floor() * step;
        let mut last = (hi / step - 1e-9).ceil() * step;
        // Percentages never need an axis past 0 or 100.
        if data_min >= 0.0 && first < 0.0 {
            first = 0.0;
        }
        if data_max <= 100.0 && last > 100.0 {
            last = 100.0;
        }
        let (lo, hi) = match fit {
            Fit::Bars => (first, last),
            Fit::Spread => {
                let pad = 0.03 * (last - first);
                (first - pad, last + pad)
            }
        };
        Self::with_step(first, last, step, lo, hi)
    }

    fn with_step(first: f64, last: f64, step: f64, lo: f64, hi: f64) -> Self {
        let n = ((last - first) / step + 1e-6).floor() as usize;
        let ticks = (0..=n)
            .map(|k| clean(first + k as f64 * step))
            .filter(|t| *t >= lo - 1e-9 && *t <= hi + 1e-9)
            .collect();
        Self {
            lo,
            hi,
            ticks,
            decimals: decimals_for(step),
        }
    }

    /// The label of tick value `v`: fixed decimals, no `-0`.
    pub(crate) fn label(&self, v: f64) -> String {
        let s = format!("{:.*}", self.decimals, v);
        if s.starts_with('-') && s[1..].chars().all(|c| c == '0' || c == '.') {
            s[1..].to_string()
        } else {
            s
        }
    }

    /// Position of `v` between `lo` (0.0) and `hi` (1.0).
    pub(crate) fn fraction(&self, v: f64) -> f64 {
        (v - self.lo) / (self.hi - self.lo)
    }
}

/// The smallest step of 1, 2 or 5 times a power of ten that splits `span`
/// into at most `target` intervals (no 2.5: labels keep fewer decimals).
pub(crate) fn nice_step(span: f64, target: usize) -> f64 {
    let raw = span / target.max(1) as f64;
    let mag = 10f64.powf(raw.log10().floor());
    [1.0, 2.0, 5.0, 10.0]
        .into_iter()
        .map(|m| m * mag)
        .find(|s| *s >= raw * (1.0 - 1e-9))
        .unwrap_or(10.0 * mag)
}

fn decimals_for(step: f64) -> usize {
    let mut d = 0;
    while d < 6
        && ((step * 10f64.powi(d as i32)).round() - step * 10f64.powi(d as i32)).abs() > 1e-6
    {
        d += 1;
    }
    d
}

/// Removes floating-point dust such as 0.30000000000000004.
fn clean(v: f64) -> f64 {
    let r = (v * 1e9).round() / 1e9;
    if r == 0.0 { 0.0 } else { r }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn nice_steps() {
        assert_eq!(nice_step(100.0, 5), 20.0);
        assert_eq!(nice_step(37.0, 8), 5.0);
        assert_eq!(nice_step(1.0, 4), 0.5);
        assert_eq!(nice_step(0.7, 7), 0.1);
    }

    #[test]
    fn percent_axis() {
        let a = ValueAxis::new(YRange::Percent0To100, Fit::Bars, (3.0, 70.0), 6).unwrap();
        assert_eq!(a.ticks, vec![0.0, 20.0, 40.0, 60.0, 80.0, 100.0]);
        assert_eq!((a.lo, a.hi), (0.0, 100.0));
        assert_eq!(a.label(40.0), "40");
    }

    #[test]
    fn auto_occupancy_starts_at_zero() {
        let a = ValueAxis::new(YRange::Auto, Fit::Spread, (0.4, 36.2), 8).unwrap();
        assert_eq!(a.ticks.first(), Some(&0.0));
        assert_eq!(a.ticks.last(), Some(&40.0));
        assert!(a.lo < 0.0 && a.hi > 40.0);
    }

    #[test]
    fn auto_close_values_fit_the_data() {
        let a = ValueAxis::new(YRange::Auto, Fit::Spread, (71.2, 74.9), 6).unwrap();
        assert!(a.ticks[0] <= 71.2 && *a.ticks.last().unwrap() >= 74.9);
        assert!(a.ticks[0] >= 70.0);
        assert_eq!(a.decimals, 0);
    }

    #[test]
    fn constant_data_still_has_a_range() {
        let a = ValueAxis::new(YRange::Auto, Fit::Bars, (0.0, 0.0), 5).unwrap();
        assert!(a.hi > a.lo);
        let b = ValueAxis::new(YRange::Auto, Fit::Spread, (50.0, 50.0), 5).unwrap();
        assert!(b.lo < 50.0 && b.hi > 50.0);
    }

    #[test]
    fn fixed_range_and_labels() {
        let a = ValueAxis::new(
            YRange::Fixed {
                min: 20.0,
                max: 100.0,
            },
            Fit::Bars,
            (0.0, 1.0),
            5,
        )
        .unwrap();
        assert_eq!(a.ticks, vec![20.0, 40.0, 60.0, 80.0, 100.0]);
        assert!(
            ValueAxis::new(
                YRange::Fixed { min: 5.0, max: 5.0 },
                Fit::Bars,
                (0.0, 1.0),
                5
            )
            .is_err()
        );
        let b = ValueAxis::new(
            YRange::Fixed {
                min: -0.5,
                max: 0.5,
            },
            Fit::Spread,
            (0.0, 0.0),
            4,
        )
        .unwrap();
        assert_eq!(b.ticks, vec![-0.5, 0.0, 0.5]);
        assert_eq!(b.label(-0.5), "-0.5");
        assert_eq!(b.label(-0.0001), "0.0");
    }
}
