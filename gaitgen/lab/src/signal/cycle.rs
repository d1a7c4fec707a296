//! Normalisation to 0–100 % of the gait cycle, and statistics across cycles.

use super::error::{Result, SignalError, check_out_len, check_output};
use super::events::GaitCycle;
use super::resample::CubicSpline;

/// Points of a normalised cycle by default: 101, every 1 % from 0 % to 100 %.
pub const DEFAULT_POINTS: usize = 101;

/// The signal of `spline` over `cycle`, at `points` equally spaced times from `cycle.start_s`
/// (0 %) to `cycle.end_s` (100 %) inclusive: point `k` at
/// `start + (end − start) · k / (points − 1)`, by the spline's cubic interpolation
/// (exact for cubics). Build the spline once per signal and call this per cycle.
///
/// # Errors
/// [`SignalError::InvalidParameter`] for `points < 2` or a cycle whose times are not finite
/// with `start_s < end_s`; [`SignalError::TimeOutOfRange`] if the cycle is not within the
/// signal's span; [`SignalError::TooLarge`] beyond [`crate::signal::MAX_OUTPUT_LEN`] points.
pub fn normalize_cycle(spline: &CubicSpline, cycle: GaitCycle, points: usize) -> Result<Vec<f64>> {
    if points < 2 {
        return Err(SignalError::InvalidParameter {
            name: "points",
            value: points as f64,
            expected: "at least 2 points",
        });
    }
    check_out_len(points)?;
    let GaitCycle { start_s, end_s } = cycle;
    if !(start_s.is_finite() && end_s.is_finite() && start_s < end_s) {
        return Err(SignalError::InvalidParameter {
            name: "cycle.end_s",
            value: end_s,
            expected: "finite cycle times with start_s < end_s",
        });
    }
    let last = (points - 1) as f64;
    let times: Vec<f64> = (0..points)
        .map(|k| {
            let frac = k as f64 / last;
            // Written so that the last point is exactly end_s.
            start_s * (1.0 - frac) + end_s * frac
        })
        .collect();
    spline.eval_many(&times)
}

/// [`normalize_cycle`] of `x` (sample `i` at `start_s + i / rate_hz`) for each of `cycles`,
/// at `points` points each ([`DEFAULT_POINTS`] is the usual 101).
///
/// # Errors
/// Those of [`CubicSpline::new`] and [`normalize_cycle`].
pub fn normalize_cycles(
    x: &[f64],
    rate_hz: f64,
    start_s: f64,
    cycles: &[GaitCycle],
    points: usize,
) -> Result<Vec<Vec<f64>>> {
    let spline = CubicSpline::new(x, rate_hz, start_s)?;
    cycles
        .iter()
        .map(|&c| normalize_cycle(&spline, c, points))
        .collect()
}

/// Mean and standard deviation, point by point, of several normalised cycles.
#[derive(Debug, Clone, PartialEq)]
pub struct CycleStats {
    /// Mean at each point.
    pub mean: Vec<f64>,
    /// Sample standard deviation at each point (divisor `count − 1`, as gait reports use;
    /// zeros for a single cycle).
    pub sd: Vec<f64>,
    /// Number of cycles.
    pub count: usize,
}

/// Mean and sample standard deviation across `cycles`, which must all have one length
/// (e.g. from [`normalize_cycles`]). Welford's one-pass update, for accuracy.
///
/// # Errors
/// [`SignalError::TooShort`] for no cycles or empty ones; [`SignalError::LengthMismatch`];
/// [`SignalError::NonFinite`] (the index of the first NaN or infinite value counted across
/// the cycles laid end to end); [`SignalError::Overflow`] if a result is not finite.
pub fn mean_sd<C: AsRef<[f64]>>(cycles: &[C]) -> Result<CycleStats> {
    let Some(first) = cycles.first() else {
        return Err(SignalError::TooShort { len: 0, min: 1 });
    };
    let len = first.as_ref().len();
    if len == 0 {
        return Err(SignalError::TooShort { len: 0, min: 1 });
    }
    let mut mean = vec![0.0; len];
    let mut m2 = vec![0.0; len];
    for (c, cycle) in cycles.iter().enumerate() {
        let cycle = cycle.as_ref();
        if cycle.len() != len {
            return Err(SignalError::LengthMismatch {
                index: c,
                expected: len,
                found: cycle.len(),
            });
        }
        let n = (c + 1) as f64;
        for (k, ((&v, mu), s)) in cycle.iter().zip(&mut mean).zip(&mut m2).enumerate() {
            if !v.is_finite() {
                return Err(SignalError::NonFinite {
                    index: c.saturating_mul(len).saturating_add(k),
                    value: v,
                });
            }
            let delta = v - *mu;
            *mu += delta / n;
            *s += delta * (v - *mu);
        }
    }
    let count = cycles.len();
    let sd: Vec<f64> = if count > 1 {
        m2.iter()
            .map(|s| (s.max(0.0) / (count - 1) as f64).sqrt())
            .collect()
    } else {
        vec![0.0; len]
    };
    check_output(&mean)?;
    check_output(&sd)?;
    Ok(CycleStats { mean, sd, count })
}
