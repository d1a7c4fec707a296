//! Velocities and accelerations of uniformly sampled (filtered) coordinates by high-order
//! finite differences. The choice and the measured errors are in [`crate::signal`]'s doc.

use super::error::{
    Result, SignalError, check_finite, check_len, check_out_len, check_output, check_rate,
};

/// Order of accuracy of the finite-difference formulas: the error is `O(hᵖ)` for a sample
/// interval `h`, at every sample, the ends included. [`Accuracy::Sixth`] is the default.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Accuracy {
    /// Second order: 3-point central differences.
    Second,
    /// Fourth order: 5-point central differences.
    Fourth,
    /// Sixth order: 7-point central differences. The default.
    #[default]
    Sixth,
    /// Eighth order: 9-point central differences.
    Eighth,
}

impl Accuracy {
    /// The order `p` as a number (2, 4, 6 or 8).
    pub fn order(self) -> usize {
        match self {
            Self::Second => 2,
            Self::Fourth => 4,
            Self::Sixth => 6,
            Self::Eighth => 8,
        }
    }
}

/// Which derivative.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Derivative {
    /// First derivative (velocity).
    First,
    /// Second derivative (acceleration).
    Second,
}

impl Derivative {
    /// 1 or 2.
    pub fn order(self) -> usize {
        match self {
            Self::First => 1,
            Self::Second => 2,
        }
    }

    /// Points of the one-sided (end) stencils for accuracy `p`: `p + 1` for the first
    /// derivative, `p + 2` for the second (a non-centred stencil of `m` points is accurate to
    /// order `m − d` for the `d`-th derivative; the central one gains an order by symmetry).
    fn end_width(self, accuracy: Accuracy) -> usize {
        accuracy.order() + self.order()
    }
}

/// The shortest signal [`derivative`] accepts: `p + 1` samples for the first derivative and
/// `p + 2` for the second, `p` the order of accuracy (so 7 and 8 by default).
pub fn min_len(derivative: Derivative, accuracy: Accuracy) -> usize {
    derivative.end_width(accuracy)
}

/// Velocity `dx/dt` of `x` sampled at `rate_hz`, by sixth-order finite differences
/// ([`Accuracy::Sixth`]; see [`derivative`]).
///
/// # Errors
/// As [`derivative`]; at least 7 samples.
pub fn velocity(x: &[f64], rate_hz: f64) -> Result<Vec<f64>> {
    derivative(x, rate_hz, Derivative::First, Accuracy::Sixth)
}

/// Acceleration `d²x/dt²` of `x` sampled at `rate_hz`, by sixth-order finite differences
/// ([`Accuracy::Sixth`]; see [`derivative`]).
///
/// # Errors
/// As [`derivative`]; at least 8 samples.
pub fn acceleration(x: &[f64], rate_hz: f64) -> Result<Vec<f64>> {
    derivative(x, rate_hz, Derivative::Second, Accuracy::Sixth)
}

/// First or second derivative of `x`, uniformly sampled at `rate_hz`, at every sample.
///
/// Interior samples use the central stencil of `p + 1` points; the `p / 2` samples at each
/// end use the `p + 1` (first derivative) or `p + 2` (second) samples nearest the end, with
/// the weights of the same order `p` (Fornberg's algorithm), so the order holds up to the
/// ends; only the constant grows (see the figures in [`crate::signal`]).
///
/// # Errors
/// [`SignalError::InvalidRate`], [`SignalError::TooShort`] (below [`min_len`]),
/// [`SignalError::NonFinite`] with the index of the first NaN or infinite sample,
/// [`SignalError::Overflow`] if a result is not finite (huge samples or rate).
pub fn derivative(
    x: &[f64],
    rate_hz: f64,
    derivative: Derivative,
    accuracy: Accuracy,
) -> Result<Vec<f64>> {
    let mut out = Vec::new();
    derivative_into(x, rate_hz, derivative, accuracy, &mut out)?;
    Ok(out)
}

/// As [`derivative`], into `out` (cleared and refilled; left empty on error).
///
/// # Errors
/// As [`derivative`].
pub fn derivative_into(
    x: &[f64],
    rate_hz: f64,
    derivative: Derivative,
    accuracy: Accuracy,
    out: &mut Vec<f64>,
) -> Result<()> {
    out.clear();
    check_rate(rate_hz)?;
    check_len(x, min_len(derivative, accuracy))?;
    check_finite(x)?;
    check_out_len(x.len())?;
    let n = x.len();
    let d = derivative.order();
    let half = accuracy.order() / 2;
    let width = derivative.end_width(accuracy);
    let scale = rate_hz.powi(d as i32);
    if !scale.is_finite() {
        return Err(SignalError::Overflow);
    }
    let central_offsets: Vec<f64> = (0..=2 * half).map(|k| k as f64 - half as f64).collect();
    let central = fd_weights(&central_offsets, d);
    // Stencils of the `half` samples at each end: the `width` samples nearest that end.
    let head: Vec<Vec<f64>> = (0..half)
        .map(|i| {
            let offsets: Vec<f64> = (0..width).map(|j| j as f64 - i as f64).collect();
            fd_weights(&offsets, d)
        })
        .collect();
    let tail: Vec<Vec<f64>> = (0..half)
        .map(|back| {
            // Sample n − 1 − back, window [n − width, n).
            let offsets: Vec<f64> = (0..width)
                .map(|j| j as f64 - (width - 1 - back) as f64)
                .collect();
            fd_weights(&offsets, d)
        })
        .collect();
    let dot = |lo: usize, w: &[f64]| -> f64 {
        let window = x.get(lo..lo + w.len()).unwrap_or(&[]);
        window.iter().zip(w).map(|(v, c)| v * c).sum::<f64>() * scale
    };
    out.reserve(n);
    // n ≥ width ≥ 2·half + 1: the head, interior and tail do not overlap.
    for w in &head {
        out.push(dot(0, w));
    }
    for i in half..n.saturating_sub(half) {
        out.push(dot(i - half, &central));
    }
    for w in tail.iter().rev() {
        out.push(dot(n - width, w));
    }
    let r = check_output(out);
    if r.is_err() {
        out.clear();
    }
    r
}

/// Finite-difference weights for the `m`-th derivative at 0 from samples at `offsets`
/// (Fornberg, *Generation of finite difference formulas on arbitrarily spaced grids*,
/// Math. Comp. 51, 1988). Offsets are distinct small integers here.
#[allow(clippy::needless_range_loop)]
fn fd_weights(offsets: &[f64], m: usize) -> Vec<f64> {
    let n = offsets.len();
    if n == 0 {
        return Vec::new();
    }
    let mut c = vec![vec![0.0_f64; m + 1]; n];
    let mut c1 = 1.0;
    let mut c4 = offsets[0];
    c[0][0] = 1.0;
    for i in 1..n {
        let mn = i.min(m);
        let mut c2 = 1.0;
        let c5 = c4;
        c4 = offsets[i];
        for j in 0..i {
            let c3 = offsets[i] - offsets[j];
            c2 *= c3;
            if j == i - 1 {
                for k in (1..=mn).rev() {
                    c[i][k] = c1 * (k as f64 * c[i - 1][k - 1] - c5 * c[i - 1][k]) / c2;
                }
                c[i][0] = -c1 * c5 * c[i - 1][0] / c2;
            }
            for k in (1..=mn).rev() {
                c[j][k] = (c4 * c[j][k] - k as f64 * c[j][k - 1]) / c3;
            }
            c[j][0] = c4 * c[j][0] / c3;
        }
        c1 = c2;
    }
    c.iter().map(|row| row[m]).collect()
}

#[cfg(test)]
mod tests {
    use super::fd_weights;

    #[test]
    fn fornberg_known_weights() {
        let w = fd_weights(&[-1.0, 0.0, 1.0], 1);
        assert!((w[0] + 0.5).abs() < 1e-15 && w[1].abs() < 1e-15 && (w[2] - 0.5).abs() < 1e-15);
        let w = fd_weights(&[-1.0, 0.0, 1.0], 2);
        assert!((w[0] - 1.0).abs() < 1e-15 && (w[1] + 2.0).abs() < 1e-15);
        let w = fd_weights(&[0.0, 1.0, 2.0], 1);
        assert!((w[0] + 1.5).abs() < 1e-15 && (w[1] - 2.0).abs() < 1e-15);
    }
}
