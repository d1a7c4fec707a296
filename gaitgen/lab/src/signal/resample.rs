//! Resampling to a common rate and interpolation at given times.

use super::error::{
    MAX_OUTPUT_LEN, Result, SignalError, check_finite, check_len, check_out_len, check_output,
    check_rate,
};

/// Relative tolerance under which `rate_in / rate_out` counts as an integer in [`resample`].
const RATIO_TOLERANCE: f64 = 1e-9;

/// Tolerance, in sample intervals, for times just outside a signal's span (rounding of
/// `k / rate`): such times are clamped to the span instead of refused.
pub const TIME_TOLERANCE_SAMPLES: f64 = 1e-6;

/// Down-samples by an integer `factor` by averaging over each output sample's interval.
///
/// Output sample `k` is at the time of input sample `k · factor` (so a C3D frame and the
/// first analog sample of that frame coincide) and is the mean of the input over the interval
/// of one output period centred on it: for an odd `factor`, the `factor` samples
/// `k·factor − (factor−1)/2 ..= k·factor + (factor−1)/2`; for an even one, the `factor + 1`
/// samples `k·factor ± factor/2` with half weight for the two at the interval's ends (the
/// boxcar of width exactly one output period, by the trapezoidal rule). Being centred, it adds
/// no delay (a block mean of samples `k·factor .. (k+1)·factor` would delay by
/// `(factor − 1)/2` input samples, 4.5 ms from 1000 Hz to 100 Hz). At the signal's ends the
/// interval is cut to the samples that exist and the mean taken over those. The boxcar is a
/// mild anti-alias filter (nulls at multiples of the output rate, −13 dB first side lobe):
/// low-pass the signal first ([`crate::signal::Butterworth`]) if it has power above half the
/// output rate. There are `(len − 1) / factor + 1` outputs (every output time within the
/// input's span). `factor == 1` copies.
///
/// # Errors
/// [`SignalError::InvalidParameter`] for `factor == 0`, [`SignalError::TooShort`] for an
/// empty signal, [`SignalError::NonFinite`], [`SignalError::Overflow`].
pub fn downsample_mean(x: &[f64], factor: usize) -> Result<Vec<f64>> {
    if factor == 0 {
        return Err(SignalError::InvalidParameter {
            name: "factor",
            value: 0.0,
            expected: "an integer of at least 1",
        });
    }
    check_len(x, 1)?;
    check_finite(x)?;
    let n = x.len();
    let count = (n - 1) / factor + 1;
    let mut out = Vec::with_capacity(count);
    let half = factor / 2;
    let even = factor.is_multiple_of(2);
    for k in 0..count {
        let c = k * factor;
        let lo = c.saturating_sub(half);
        let hi = (c + half).min(n - 1);
        let mut sum = 0.0;
        let mut weight = 0.0;
        for (j, &v) in x.iter().enumerate().take(hi + 1).skip(lo) {
            let w = if even && (j + half == c || j == c + half) {
                0.5
            } else {
                1.0
            };
            sum += w * v;
            weight += w;
        }
        out.push(if weight > 0.0 { sum / weight } else { 0.0 });
    }
    check_output(&out)?;
    Ok(out)
}

/// Resamples `x`, uniformly sampled at `rate_in_hz`, to `rate_out_hz`.
///
/// Output sample `k` is at time `k / rate_out_hz` after the first input sample, for every
/// such time within the input's span. When `rate_in_hz / rate_out_hz` is an integer `f ≥ 2`
/// (to a relative 1e-9; e.g. 1000 Hz analog to 100 Hz frames) it is [`downsample_mean`]
/// (zero-delay mean over each output interval); for equal rates a copy; for any other ratio
/// (up-sampling, or 150 Hz to 100 Hz) the not-a-knot cubic spline of [`CubicSpline`]
/// (exact for cubics, error `O(h⁴)`). Non-integer down-sampling by the spline does no
/// anti-aliasing: low-pass first.
///
/// # Errors
/// [`SignalError::InvalidRate`] for either rate, [`SignalError::TooShort`] for an empty
/// signal, [`SignalError::NonFinite`], [`SignalError::TooLarge`] beyond
/// [`MAX_OUTPUT_LEN`] outputs, [`SignalError::Overflow`].
pub fn resample(x: &[f64], rate_in_hz: f64, rate_out_hz: f64) -> Result<Vec<f64>> {
    check_rate(rate_in_hz)?;
    check_rate(rate_out_hz)?;
    check_len(x, 1)?;
    check_finite(x)?;
    let ratio = rate_in_hz / rate_out_hz;
    let rounded = ratio.round();
    if ratio.is_finite() && rounded >= 1.0 && (ratio - rounded).abs() <= RATIO_TOLERANCE * ratio {
        if rounded as usize > x.len() {
            // Only the first sample's time is within the span.
            return downsample_mean(x, x.len().max(1));
        }
        return downsample_mean(x, rounded as usize);
    }
    let span = (x.len() - 1) as f64 / rate_in_hz;
    let count_f = (span * rate_out_hz * (1.0 + 1e-12)).floor() + 1.0;
    if !(count_f.is_finite() && count_f <= MAX_OUTPUT_LEN as f64) {
        return Err(SignalError::TooLarge {
            len: if count_f.is_finite() {
                count_f as usize
            } else {
                usize::MAX
            },
            max: MAX_OUTPUT_LEN,
        });
    }
    let count = count_f as usize;
    check_out_len(count)?;
    let spline = CubicSpline::new(x, rate_in_hz, 0.0)?;
    let mut out = Vec::with_capacity(count);
    for k in 0..count {
        out.push(spline.eval_clamped((k as f64 / rate_out_hz) * rate_in_hz));
    }
    check_output(&out)?;
    Ok(out)
}

/// Interpolating cubic spline through a uniformly sampled signal, with not-a-knot ends (as
/// SciPy's `CubicSpline` default): C², exact for cubic polynomials, error `O(h⁴)` up to the
/// ends. Built in `O(n)` (one tridiagonal solve for the slopes); evaluation is local.
/// Signals of 1, 2 or 3 samples give the constant, the line and the parabola through them.
#[derive(Debug, Clone, PartialEq)]
pub struct CubicSpline {
    y: Vec<f64>,
    /// Slopes per sample interval (dy/du, u the sample index).
    s: Vec<f64>,
    rate_hz: f64,
    start_s: f64,
}

impl CubicSpline {
    /// The spline through `x`, sample `i` at time `start_s + i / rate_hz`.
    ///
    /// # Errors
    /// [`SignalError::InvalidRate`], [`SignalError::InvalidParameter`] for a non-finite
    /// `start_s`, [`SignalError::TooShort`] for an empty signal, [`SignalError::NonFinite`],
    /// [`SignalError::Overflow`] (samples near `f64::MAX`).
    pub fn new(x: &[f64], rate_hz: f64, start_s: f64) -> Result<Self> {
        check_rate(rate_hz)?;
        if !start_s.is_finite() {
            return Err(SignalError::InvalidParameter {
                name: "start_s",
                value: start_s,
                expected: "a finite time in seconds",
            });
        }
        check_len(x, 1)?;
        check_finite(x)?;
        let s = slopes(x);
        check_output(&s)?;
        Ok(Self {
            y: x.to_vec(),
            s,
            rate_hz,
            start_s,
        })
    }

    /// Time of the first sample, in seconds.
    pub fn start_s(&self) -> f64 {
        self.start_s
    }

    /// Time of the last sample, in seconds.
    pub fn end_s(&self) -> f64 {
        self.start_s + (self.y.len().saturating_sub(1)) as f64 / self.rate_hz
    }

    /// The sample rate, in Hz.
    pub fn rate_hz(&self) -> f64 {
        self.rate_hz
    }

    /// Value at time `t_s`.
    ///
    /// # Errors
    /// [`SignalError::TimeOutOfRange`] (index 0) if `t_s` is NaN or outside
    /// [`start_s`](Self::start_s)..=[`end_s`](Self::end_s) by more than
    /// [`TIME_TOLERANCE_SAMPLES`] sample intervals; [`SignalError::Overflow`] if the value is
    /// not finite.
    pub fn eval(&self, t_s: f64) -> Result<f64> {
        let u = self.index_of(t_s, 0)?;
        let v = self.eval_clamped(u);
        if v.is_finite() {
            Ok(v)
        } else {
            Err(SignalError::Overflow)
        }
    }

    /// Values at each of `times_s`.
    ///
    /// # Errors
    /// As [`eval`](Self::eval), with the index of the first offending time;
    /// [`SignalError::TooLarge`] beyond [`MAX_OUTPUT_LEN`] times.
    pub fn eval_many(&self, times_s: &[f64]) -> Result<Vec<f64>> {
        let mut out = Vec::new();
        self.eval_into(times_s, &mut out)?;
        Ok(out)
    }

    /// As [`eval_many`](Self::eval_many), into `out` (cleared and refilled; empty on error).
    ///
    /// # Errors
    /// As [`eval_many`](Self::eval_many).
    pub fn eval_into(&self, times_s: &[f64], out: &mut Vec<f64>) -> Result<()> {
        out.clear();
        check_out_len(times_s.len())?;
        out.reserve(times_s.len());
        for (i, &t) in times_s.iter().enumerate() {
            match self.index_of(t, i) {
                Ok(u) => out.push(self.eval_clamped(u)),
                Err(e) => {
                    out.clear();
                    return Err(e);
                }
            }
        }
        let r = check_output(out);
        if r.is_err() {
            out.clear();
        }
        r
    }

    /// Fractional sample index of time `t_s`, clamped to the span within the tolerance.
    fn index_of(&self, t_s: f64, index: usize) -> Result<f64> {
        let last = self.y.len().saturating_sub(1) as f64;
        let u = (t_s - self.start_s) * self.rate_hz;
        if u.is_nan() || u < -TIME_TOLERANCE_SAMPLES || u > last + TIME_TOLERANCE_SAMPLES {
            return Err(SignalError::TimeOutOfRange {
                index,
                time_s: t_s,
                start_s: self.start_s,
                end_s: self.end_s(),
            });
        }
        Ok(u.clamp(0.0, last))
    }

    /// Value at fractional sample index `u` (clamped to the span; NaN gives the first sample).
    pub(crate) fn eval_clamped(&self, u: f64) -> f64 {
        let n = self.y.len();
        if n < 2 {
            return self.y.first().copied().unwrap_or(0.0);
        }
        let last = (n - 1) as f64;
        let u = if u.is_nan() { 0.0 } else { u.clamp(0.0, last) };
        let i = (u.floor() as usize).min(n - 2);
        let t = u - i as f64;
        let (Some(&y0), Some(&y1), Some(&s0), Some(&s1)) = (
            self.y.get(i),
            self.y.get(i + 1),
            self.s.get(i),
            self.s.get(i + 1),
        ) else {
            return 0.0;
        };
        // Cubic Hermite basis on [0, 1].
        let t2 = t * t;
        let t3 = t2 * t;
        let h00 = 2.0 * t3 - 3.0 * t2 + 1.0;
        let h10 = t3 - 2.0 * t2 + t;
        let h01 = -2.0 * t3 + 3.0 * t2;
        let h11 = t3 - t2;
        h00 * y0 + h10 * s0 + h01 * y1 + h11 * s1
    }
}

/// Not-a-knot slopes (per sample interval) of the cubic spline through `y`.
fn slopes(y: &[f64]) -> Vec<f64> {
    let n = y.len();
    let m: Vec<f64> = y.windows(2).map(|w| w[1] - w[0]).collect();
    match (n, y) {
        (0, _) => Vec::new(),
        (1, _) => vec![0.0],
        (2, _) => vec![m[0]; 2],
        (3, &[y0, y1, y2]) => vec![
            (-3.0 * y0 + 4.0 * y1 - y2) / 2.0,
            (y2 - y0) / 2.0,
            (y0 - 4.0 * y1 + 3.0 * y2) / 2.0,
        ],
        _ => {
            // Rows: s0 + 2 s1 = (5 m0 + m1) / 2;
            //       s_{i−1} + 4 s_i + s_{i+1} = 3 (m_{i−1} + m_i), 0 < i < n − 1;
            //       2 s_{n−2} + s_{n−1} = (m_{n−3} + 5 m_{n−2}) / 2.
            let mut sub = vec![1.0; n];
            let mut diag = vec![4.0; n];
            let mut sup = vec![1.0; n];
            let mut rhs = vec![0.0; n];
            diag[0] = 1.0;
            sup[0] = 2.0;
            rhs[0] = (5.0 * m[0] + m[1]) / 2.0;
            for i in 1..n - 1 {
                rhs[i] = 3.0 * (m[i - 1] + m[i]);
            }
            sub[n - 1] = 2.0;
            diag[n - 1] = 1.0;
            rhs[n - 1] = (m[n - 3] + 5.0 * m[n - 2]) / 2.0;
            thomas(&sub, &mut diag, &sup, &mut rhs);
            rhs
        }
    }
}

/// Solves a tridiagonal system in place (Thomas algorithm); the solution is left in `rhs`.
/// `sub[0]` and `sup[n−1]` are unused. The spline's systems (n ≥ 4) need no pivoting: the
/// pivots are 1, 2, then above 3, and the last at least 3/7.
#[allow(clippy::needless_range_loop)]
fn thomas(sub: &[f64], diag: &mut [f64], sup: &[f64], rhs: &mut [f64]) {
    let n = diag.len();
    for i in 1..n {
        let w = sub[i] / diag[i - 1];
        diag[i] -= w * sup[i - 1];
        rhs[i] -= w * rhs[i - 1];
    }
    if n == 0 {
        return;
    }
    rhs[n - 1] /= diag[n - 1];
    for i in (0..n - 1).rev() {
        rhs[i] = (rhs[i] - sup[i] * rhs[i + 1]) / diag[i];
    }
}

/// Values of `x` (sample `i` at time `start_s + i / rate_hz`) at each of `times_s`, by the
/// not-a-knot cubic spline ([`CubicSpline`]); for aligning signals sampled at different
/// rates (a `.mot` at 100 Hz with ground reaction forces at 1000 Hz). Times within
/// [`TIME_TOLERANCE_SAMPLES`] sample intervals outside the span are clamped to it.
///
/// # Errors
/// Those of [`CubicSpline::new`] and [`CubicSpline::eval_many`].
pub fn interpolate(x: &[f64], rate_hz: f64, start_s: f64, times_s: &[f64]) -> Result<Vec<f64>> {
    CubicSpline::new(x, rate_hz, start_s)?.eval_many(times_s)
}
