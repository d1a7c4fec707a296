//! The error type of [`crate::signal`].

use std::fmt;

/// Why a signal-processing function refused its input. Every function of
/// [`crate::signal`] returns this rather than panicking.
#[derive(Debug, Clone, PartialEq)]
#[non_exhaustive]
pub enum SignalError {
    /// A sample rate that is not a finite number above zero.
    InvalidRate {
        /// The rate given, in Hz.
        rate_hz: f64,
    },
    /// A low-pass cut-off that is not strictly between 0 and the Nyquist frequency
    /// (half the sample rate), or not finite.
    InvalidCutoff {
        /// The cut-off given, in Hz.
        cutoff_hz: f64,
        /// Half the sample rate, in Hz.
        nyquist_hz: f64,
    },
    /// A low-pass cut-off so far below the sample rate (under [`MIN_CUTOFF_FRACTION`] of it)
    /// that the filter's coefficients are lost in rounding.
    CutoffTooLow {
        /// The cut-off given, in Hz.
        cutoff_hz: f64,
        /// The sample rate, in Hz.
        rate_hz: f64,
    },
    /// The signal has fewer samples than the operation needs.
    TooShort {
        /// Number of samples given.
        len: usize,
        /// The least number of samples accepted.
        min: usize,
    },
    /// A sample is NaN or infinite.
    NonFinite {
        /// Index of the first such sample.
        index: usize,
        /// Its value.
        value: f64,
    },
    /// The input was finite but the result is not: the samples are too large
    /// (close to `f64::MAX`) for the arithmetic of the operation.
    Overflow,
    /// A parameter outside its domain (named, with what it should be).
    InvalidParameter {
        /// Name of the parameter.
        name: &'static str,
        /// The value given (converted to `f64` for counts).
        value: f64,
        /// What is accepted, in words.
        expected: &'static str,
    },
    /// A time at which a signal is to be evaluated lies outside the signal's span (or is NaN).
    TimeOutOfRange {
        /// Index of the first such time in the list given.
        index: usize,
        /// The time, in seconds.
        time_s: f64,
        /// Time of the first sample, in seconds.
        start_s: f64,
        /// Time of the last sample, in seconds.
        end_s: f64,
    },
    /// The output asked for would have more samples than [`MAX_OUTPUT_LEN`].
    TooLarge {
        /// Number of output samples the request implies (saturated at `usize::MAX`).
        len: usize,
        /// The limit, [`MAX_OUTPUT_LEN`].
        max: usize,
    },
    /// Several signals that should have one length do not.
    LengthMismatch {
        /// Index of the first signal whose length differs from the first one's.
        index: usize,
        /// Length of the first signal.
        expected: usize,
        /// Length of the offending one.
        found: usize,
    },
}

/// The smallest low-pass cut-off, as a fraction of the sample rate, that the filters take
/// (0.01 Hz at 100 Hz): below it the coefficients' `tan(pi f_c / f_s)^2` is lost in rounding
/// against 1 and the filter's output is noise or overflows.
pub const MIN_CUTOFF_FRACTION: f64 = 1e-4;

/// The largest output, in samples, that a function of [`crate::signal`] will allocate
/// (2^28, i.e. 268 435 456 samples, 2 GiB of `f64`): a request for more (e.g. resampling to an
/// absurd rate) is refused with [`SignalError::TooLarge`] instead of aborting on allocation.
pub const MAX_OUTPUT_LEN: usize = 1 << 28;

impl fmt::Display for SignalError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::InvalidRate { rate_hz } => {
                write!(f, "sample rate {rate_hz} Hz is not a finite number above 0")
            }
            Self::InvalidCutoff {
                cutoff_hz,
                nyquist_hz,
            } => write!(
                f,
                "cut-off {cutoff_hz} Hz is not strictly between 0 and the Nyquist frequency {nyquist_hz} Hz"
            ),
            Self::CutoffTooLow { cutoff_hz, rate_hz } => write!(
                f,
                "cut-off {cutoff_hz:e} Hz is below {MIN_CUTOFF_FRACTION:e} of the {rate_hz} Hz \
                 sample rate, where the filter's coefficients are lost in rounding"
            ),
            Self::TooShort { len, min } => {
                write!(f, "signal has {len} samples, at least {min} are needed")
            }
            Self::NonFinite { index, value } => {
                write!(f, "sample {index} is not finite ({value})")
            }
            Self::Overflow => write!(
                f,
                "the result overflowed: samples are too large for the arithmetic"
            ),
            Self::InvalidParameter {
                name,
                value,
                expected,
            } => write!(f, "{name} = {value}: expected {expected}"),
            Self::TimeOutOfRange {
                index,
                time_s,
                start_s,
                end_s,
            } => write!(
                f,
                "time {index} ({time_s} s) is outside the signal's span [{start_s} s, {end_s} s]"
            ),
            Self::TooLarge { len, max } => write!(
                f,
                "the output would have {len} samples, more than the limit of {max}"
            ),
            Self::LengthMismatch {
                index,
                expected,
                found,
            } => write!(
                f,
                "signal {index} has {found} samples where the first has {expected}"
            ),
        }
    }
}

impl std::error::Error for SignalError {}

/// Shorthand for results of [`crate::signal`].
pub type Result<T> = std::result::Result<T, SignalError>;

/// Checks a sample rate.
pub(crate) fn check_rate(rate_hz: f64) -> Result<()> {
    if rate_hz.is_finite() && rate_hz > 0.0 {
        Ok(())
    } else {
        Err(SignalError::InvalidRate { rate_hz })
    }
}

/// Checks that every sample is finite.
pub(crate) fn check_finite(x: &[f64]) -> Result<()> {
    match x.iter().position(|v| !v.is_finite()) {
        None => Ok(()),
        Some(index) => Err(SignalError::NonFinite {
            index,
            value: x.get(index).copied().unwrap_or(f64::NAN),
        }),
    }
}

/// Checks a signal's length.
pub(crate) fn check_len(x: &[f64], min: usize) -> Result<()> {
    if x.len() < min {
        Err(SignalError::TooShort { len: x.len(), min })
    } else {
        Ok(())
    }
}

/// Checks that results are finite (the input was).
pub(crate) fn check_output(y: &[f64]) -> Result<()> {
    if y.iter().all(|v| v.is_finite()) {
        Ok(())
    } else {
        Err(SignalError::Overflow)
    }
}

/// Checks a requested output length against [`MAX_OUTPUT_LEN`].
pub(crate) fn check_out_len(len: usize) -> Result<()> {
    if len > MAX_OUTPUT_LEN {
        Err(SignalError::TooLarge {
            len,
            max: MAX_OUTPUT_LEN,
        })
    } else {
        Ok(())
    }
}
