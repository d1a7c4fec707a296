//! Zero-lag low-pass Butterworth filter (second-order section, forward and backward).

use super::error::{
    MIN_CUTOFF_FRACTION, Result, SignalError, check_finite, check_len, check_output, check_rate,
};

/// Winter's correction for two passes of a second-order Butterworth filter:
/// `(√2 − 1)^(1/4) = 0.80225…`. Running the filter forward and backward squares its gain, so
/// the −3 dB point of the pair lies at this fraction of the single pass's cut-off (exactly, in
/// the pre-warped frequency `tan(π f / f_s)`; to first order in `f / f_s`, in Hz). Winter
/// (*Biomechanics and Motor Control of Human Movement*) rounds it to 0.802.
pub const DOUBLE_PASS_CORRECTION: f64 = 0.802_243_262_923_150_2;

/// What the cut-off given to [`Butterworth::low_pass_with`] means.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum CutoffConvention {
    /// The cut-off is that of **one pass** (gain `1/√2`, −3.01 dB); the forward-backward pair
    /// then has gain 1/2 (−6.02 dB) at the cut-off and its −3 dB point at
    /// [`DOUBLE_PASS_CORRECTION`] times it. This is what "filtered with a zero-lag 2nd-order
    /// Butterworth at 6 Hz" means in most of the biomechanics literature, and what SciPy's
    /// `filtfilt(*butter(2, fc / (fs / 2)), x)` and MATLAB's `filtfilt` give. The default.
    #[default]
    SinglePass,
    /// The cut-off is that of the **forward-backward pair**: the single pass is designed at a
    /// higher cut-off (Winter's correction, `fc / 0.802`, applied exactly in the pre-warped
    /// frequency) so that the pair has gain `1/√2` (−3.01 dB) at the cut-off given.
    DoublePass,
}

/// A second-order low-pass Butterworth section, designed by the bilinear transform with
/// pre-warping, and run forward then backward ([`Butterworth::filtfilt`]) for zero phase.
///
/// Design: with `K = tan(π f_c / f_s)` (the pre-warped cut-off),
/// `b = K²/D · [1, 2, 1]`, `a = [1, 2(K² − 1)/D, (1 − √2 K + K²)/D]`, `D = 1 + √2 K + K²`,
/// the same coefficients as SciPy's `butter(2, f_c / (f_s / 2))`. The single pass's gain is
/// exactly `1/√2` at `f_c` and 1 at DC.
///
/// Forward-backward run: as SciPy's `filtfilt(b, a, x, padtype='odd')`: the signal is extended
/// at each end by [`pad_len`](Self::pad_len) samples of its odd reflection about the end sample
/// (`2 x[0] − x[k]`, which continues the end's value and slope), the forward pass starts from
/// the steady state of a step to the first padded value (`lfilter_zi · x_pad[0]`), the
/// backward pass likewise from its own first value, and the padding is cut off. The default
/// pad length is SciPy's, `3 · max(len(a), len(b)) = 9` samples: the tests compare the output
/// with SciPy's to 1e-12. A longer pad does not help: on a smooth random movement sampled at
/// 100 Hz and filtered at 6 Hz, the error of the first 5 samples against the same movement
/// filtered as part of a longer recording was (median over 36 windows, relative to the
/// range) 1.5 % with 9 samples of padding, 1.9 % with 20, 50 or 100: the end error is that of
/// the linear extrapolation, not a start-up transient, which the steady-state initial
/// conditions mostly remove (only for a pure ramp does a pad of several time constants,
/// `≈ 0.23 f_s / f_c` samples each, visibly help: the steady state assumed is that of a
/// constant). [`with_pad_len`](Self::with_pad_len) changes it.
///
/// The shortest signal accepted is `pad_len + 1` samples (10 by default), as in SciPy.
///
/// Precision: the direct form loses digits when the cut-off is a small fraction of the rate
/// (`1 + a1 + a2 = 4K²/D` is a difference of numbers of order 1). Down to `f_c / f_s = 1e-3`
/// the DC gain is 1 to 1e-12; at 0.5 Hz and 2000 Hz only to ~1e-10 (SciPy's is off by as
/// much). Resample before filtering at very low cut-offs.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Butterworth {
    b: [f64; 3],
    a: [f64; 3],
    zi: [f64; 2],
    pad_len: usize,
    cutoff_hz: f64,
    design_cutoff_hz: f64,
    rate_hz: f64,
    convention: CutoffConvention,
}

/// SciPy's default pad length for a second-order section: `3 · max(len(a), len(b))`.
pub const DEFAULT_PAD_LEN: usize = 9;

impl Butterworth {
    /// A low-pass filter with the cut-off of a single pass ([`CutoffConvention::SinglePass`]).
    ///
    /// # Errors
    /// [`SignalError::InvalidRate`] unless `rate_hz` is finite and above 0;
    /// [`SignalError::InvalidCutoff`] unless `0 < cutoff_hz < rate_hz / 2`;
    /// [`SignalError::CutoffTooLow`] below [`MIN_CUTOFF_FRACTION`] of the rate.
    pub fn low_pass(cutoff_hz: f64, rate_hz: f64) -> Result<Self> {
        Self::low_pass_with(cutoff_hz, rate_hz, CutoffConvention::SinglePass)
    }

    /// A low-pass filter, the cut-off read by `convention`.
    ///
    /// # Errors
    /// As [`low_pass`](Self::low_pass).
    pub fn low_pass_with(
        cutoff_hz: f64,
        rate_hz: f64,
        convention: CutoffConvention,
    ) -> Result<Self> {
        check_rate(rate_hz)?;
        let nyquist_hz = rate_hz / 2.0;
        if !(cutoff_hz.is_finite() && cutoff_hz > 0.0 && cutoff_hz < nyquist_hz) {
            return Err(SignalError::InvalidCutoff {
                cutoff_hz,
                nyquist_hz,
            });
        }
        if cutoff_hz < MIN_CUTOFF_FRACTION * rate_hz {
            return Err(SignalError::CutoffTooLow { cutoff_hz, rate_hz });
        }
        let warped = (std::f64::consts::PI * cutoff_hz / rate_hz).tan();
        let k = match convention {
            CutoffConvention::SinglePass => warped,
            CutoffConvention::DoublePass => warped / DOUBLE_PASS_CORRECTION,
        };
        if !(k.is_finite() && k > 0.0) {
            // Cannot happen for 0 < cutoff < Nyquist in f64, but stays an error, not a panic.
            return Err(SignalError::InvalidCutoff {
                cutoff_hz,
                nyquist_hz,
            });
        }
        let design_cutoff_hz = k.atan() * rate_hz / std::f64::consts::PI;
        let sqrt2 = std::f64::consts::SQRT_2;
        let k2 = k * k;
        let d = 1.0 + sqrt2 * k + k2;
        let b0 = k2 / d;
        let b = [b0, 2.0 * b0, b0];
        let a = [1.0, 2.0 * (k2 - 1.0) / d, (1.0 - sqrt2 * k + k2) / d];
        // Steady state of the transposed direct form II for a unit step (SciPy's lfilter_zi):
        // y = g = sum(b) / sum(a) = 1; z1 = b2 − a2 g; z0 = g − b0.
        let g = (b[0] + b[1] + b[2]) / (a[0] + a[1] + a[2]);
        let zi = [b[1] - a[1] * g + (b[2] - a[2] * g), b[2] - a[2] * g];
        Ok(Self {
            b,
            a,
            zi,
            pad_len: DEFAULT_PAD_LEN,
            cutoff_hz,
            design_cutoff_hz,
            rate_hz,
            convention,
        })
    }

    /// The same filter with `pad_len` samples of odd reflection at each end (0: none).
    /// The shortest signal accepted becomes `pad_len + 1`.
    #[must_use]
    pub fn with_pad_len(mut self, pad_len: usize) -> Self {
        self.pad_len = pad_len;
        self
    }

    /// Numerator coefficients `[b0, b1, b2]`.
    pub fn b(&self) -> [f64; 3] {
        self.b
    }

    /// Denominator coefficients `[1, a1, a2]`.
    pub fn a(&self) -> [f64; 3] {
        self.a
    }

    /// Initial state of the transposed direct form II for a unit step in steady state
    /// (SciPy's `lfilter_zi(b, a)`); scaled by the first sample it starts a pass.
    pub fn zi(&self) -> [f64; 2] {
        self.zi
    }

    /// Samples of odd reflection added at each end by [`filtfilt`](Self::filtfilt).
    pub fn pad_len(&self) -> usize {
        self.pad_len
    }

    /// The shortest signal [`filtfilt`](Self::filtfilt) accepts: `pad_len + 1` samples.
    pub fn min_len(&self) -> usize {
        self.pad_len.saturating_add(1)
    }

    /// The cut-off as given, in Hz.
    pub fn cutoff_hz(&self) -> f64 {
        self.cutoff_hz
    }

    /// The cut-off of the single pass actually designed, in Hz: the one given for
    /// [`CutoffConvention::SinglePass`], higher for [`CutoffConvention::DoublePass`].
    pub fn design_cutoff_hz(&self) -> f64 {
        self.design_cutoff_hz
    }

    /// The sample rate, in Hz.
    pub fn rate_hz(&self) -> f64 {
        self.rate_hz
    }

    /// How the cut-off is read.
    pub fn convention(&self) -> CutoffConvention {
        self.convention
    }

    /// Magnitude of the single pass's frequency response at `freq_hz` (the forward-backward
    /// pair's is its square): `1 / √(1 + (tan(π f / f_s) / K)⁴)`. NaN for a NaN frequency.
    pub fn gain(&self, freq_hz: f64) -> f64 {
        let k = (std::f64::consts::PI * self.design_cutoff_hz / self.rate_hz).tan();
        let w = (std::f64::consts::PI * freq_hz / self.rate_hz).tan() / k;
        1.0 / (1.0 + w.powi(4)).sqrt()
    }

    /// One forward pass (causal: it lags), starting in the steady state of the first sample
    /// (`zi · x[0]`), without padding. Mostly for measuring the single pass's response.
    ///
    /// # Errors
    /// [`SignalError::TooShort`] for an empty signal, [`SignalError::NonFinite`] for a NaN or
    /// infinite sample, [`SignalError::Overflow`] if the output is not finite.
    pub fn filter(&self, x: &[f64]) -> Result<Vec<f64>> {
        check_len(x, 1)?;
        check_finite(x)?;
        let mut y = x.to_vec();
        let x0 = y.first().copied().unwrap_or(0.0);
        let mut z = [self.zi[0] * x0, self.zi[1] * x0];
        for v in &mut y {
            *v = self.step(&mut z, *v);
        }
        check_output(&y)?;
        Ok(y)
    }

    /// Zero-phase forward-backward filtering of `x` (see the type's doc), into a new vector.
    ///
    /// # Errors
    /// [`SignalError::TooShort`] for fewer than [`min_len`](Self::min_len) samples,
    /// [`SignalError::NonFinite`] (with the index) for a NaN or infinite sample,
    /// [`SignalError::Overflow`] if the output is not finite (samples near `f64::MAX`).
    pub fn filtfilt(&self, x: &[f64]) -> Result<Vec<f64>> {
        let mut y = Vec::new();
        self.filtfilt_into(x, &mut y)?;
        Ok(y)
    }

    /// As [`filtfilt`](Self::filtfilt), into `out` (cleared and refilled, its capacity reused).
    ///
    /// # Errors
    /// As [`filtfilt`](Self::filtfilt); `out` is then left empty.
    pub fn filtfilt_into(&self, x: &[f64], out: &mut Vec<f64>) -> Result<()> {
        out.clear();
        check_len(x, self.min_len())?;
        check_finite(x)?;
        out.extend_from_slice(x);
        let r = self.run_in_place(out);
        if r.is_err() {
            out.clear();
        }
        r
    }

    /// As [`filtfilt`](Self::filtfilt), overwriting `x` with the result. Allocates only the
    /// `pad_len` samples of one end's padding.
    ///
    /// # Errors
    /// As [`filtfilt`](Self::filtfilt). `x` is untouched by the input checks
    /// ([`SignalError::TooShort`], [`SignalError::NonFinite`]); after
    /// [`SignalError::Overflow`] its contents are unspecified (finite or not).
    pub fn filtfilt_in_place(&self, x: &mut [f64]) -> Result<()> {
        check_len(x, self.min_len())?;
        check_finite(x)?;
        self.run_in_place(x)
    }

    /// One sample through the transposed direct form II, in SciPy's order of operations.
    #[inline]
    fn step(&self, z: &mut [f64; 2], x: f64) -> f64 {
        let y = z[0] + self.b[0] * x;
        z[0] = z[1] + x * self.b[1] - y * self.a[1];
        z[1] = x * self.b[2] - y * self.a[2];
        y
    }

    /// The forward-backward pass on a checked signal (finite, `len > pad_len`).
    fn run_in_place(&self, x: &mut [f64]) -> Result<()> {
        let n = x.len();
        let p = self.pad_len;
        if n <= p {
            return Err(SignalError::TooShort {
                len: n,
                min: self.min_len(),
            });
        }
        let (Some(&first), Some(&last)) = (x.first(), x.last()) else {
            return Err(SignalError::TooShort {
                len: n,
                min: self.min_len(),
            });
        };
        // Right padding, from the original samples before they are overwritten:
        // right[j] = 2 x[n−1] − x[n−2−j], j = 0..p.
        let mut right: Vec<f64> = x
            .iter()
            .rev()
            .skip(1)
            .take(p)
            .map(|&v| 2.0 * last - v)
            .collect();
        // Forward pass over the left padding, left[j] = 2 x[0] − x[p−j], j = 0..p, from the
        // steady state of its first value; the outputs are not kept.
        let left = x.get(1..=p).unwrap_or(&[]);
        let start = left.last().map_or(first, |&v| 2.0 * first - v);
        let mut z = [self.zi[0] * start, self.zi[1] * start];
        for &v in left.iter().rev() {
            self.step(&mut z, 2.0 * first - v);
        }
        for v in x.iter_mut() {
            *v = self.step(&mut z, *v);
        }
        for v in &mut right {
            *v = self.step(&mut z, *v);
        }
        // Backward pass from the steady state of the last forward output.
        let y_end = right
            .last()
            .copied()
            .unwrap_or(x.last().copied().unwrap_or(0.0));
        let mut z = [self.zi[0] * y_end, self.zi[1] * y_end];
        for &v in right.iter().rev() {
            self.step(&mut z, v);
        }
        for v in x.iter_mut().rev() {
            *v = self.step(&mut z, *v);
        }
        check_output(x)
    }
}

/// Zero-lag low-pass filtering in one call: [`Butterworth::low_pass`]`(cutoff_hz, rate_hz)`
/// then [`Butterworth::filtfilt`]. The cut-off is that of a single pass
/// ([`CutoffConvention::SinglePass`], the biomechanics convention).
///
/// # Errors
/// Those of [`Butterworth::low_pass`] and [`Butterworth::filtfilt`] (at least 10 samples).
pub fn low_pass_filtfilt(x: &[f64], cutoff_hz: f64, rate_hz: f64) -> Result<Vec<f64>> {
    Butterworth::low_pass(cutoff_hz, rate_hz)?.filtfilt(x)
}
