//! Sine and cosine together: the kernel of `kernel.rs`, used by the reference solver's f64 and
//! emitted verbatim into generated code, so both compute the same trigonometry. One source,
//! compiled and tested here.

include!("kernel.rs");

/// The text of the kernel, for emission.
pub const KERNEL: &str = include_str!("kernel.rs");

/// Here, large angles take std's route (the generated code takes its `TrigSource`'s).
#[cold]
fn large_sin_cos(x: f64) -> (f64, f64) {
    x.sin_cos()
}

/// Sine and cosine of `x`, each within 1 ulp.
#[inline]
pub fn sin_cos(x: f64) -> (f64, f64) {
    sin_cos_f64(x)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Distance in units in the last place between two finite doubles of the same sign.
    fn ulps(a: f64, b: f64) -> u64 {
        if a == b {
            return 0;
        }
        if a.signum() != b.signum() {
            // Both tiny, around zero: count through zero.
            return a.abs().to_bits() + b.abs().to_bits();
        }
        (a.to_bits() as i64 - b.to_bits() as i64).unsigned_abs()
    }

    /// Against std (glibc's correctly-rounded-in-practice sin and cos): within 1 ulp each, so
    /// the two results never differ by more than 2 ulp, over every range the reduction has.
    #[test]
    fn agrees_with_std_within_two_ulps() {
        let mut seed = 0x9e37_79b9_7f4a_7c15u64;
        let mut next = || {
            seed ^= seed << 13;
            seed ^= seed >> 7;
            seed ^= seed << 17;
            (seed >> 11) as f64 / (1u64 << 53) as f64
        };
        let mut worst = 0;
        for range in [1e-9, 0.7, 0.8, 3.2, 7.0, 100.0, 1e4, 1e6, 1e7, 1e12] {
            for _ in 0..20_000 {
                let x = (next() * 2.0 - 1.0) * range;
                let (s, c) = sin_cos(x);
                let (es, ec) = x.sin_cos();
                worst = worst.max(ulps(s, es)).max(ulps(c, ec));
                assert!(
                    ulps(s, es) <= 2 && ulps(c, ec) <= 2,
                    "x = {x:e}: ({s:e}, {c:e}) vs ({es:e}, {ec:e})"
                );
            }
        }
        assert!(worst <= 2);
    }

    #[test]
    fn exact_cases_and_special_values() {
        assert_eq!(sin_cos(0.0), (0.0, 1.0));
        assert_eq!(sin_cos(-0.0).0.to_bits(), (-0.0f64).to_bits());
        let (s, c) = sin_cos(std::f64::consts::FRAC_PI_2);
        assert!((s - 1.0).abs() <= f64::EPSILON && c.abs() < 1e-16);
        // Multiples of pi/2 near which the reduction cancels most.
        for k in [1.0, 2.0, 3.0, 4.0, 1000.0, 123_456.0] {
            let x = k * std::f64::consts::FRAC_PI_2;
            let (s, c) = sin_cos(x);
            let (es, ec) = x.sin_cos();
            assert!(
                (s - es).abs() <= 2.0 * f64::EPSILON * es.abs().max(1e-300) + 1e-300
                    || ulps(s, es) <= 2,
                "{x}"
            );
            assert!(
                ulps(c, ec) <= 2 || (c - ec).abs() < 1e-30,
                "{x}: {c:e} vs {ec:e}"
            );
        }
        let (s, c) = sin_cos(f64::NAN);
        assert!(s.is_nan() && c.is_nan());
        let (s, c) = sin_cos(f64::INFINITY);
        assert!(s.is_nan() && c.is_nan());
    }
}
