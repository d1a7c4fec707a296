//! [`Scalar`] for `wide::f64x4`: four samples per call of a phase function.

use wide::f64x4;

use crate::{MIN_LOAD_FOR_COP, Scalar};

impl Scalar for f64x4 {
    #[inline(always)]
    fn from_f64(x: f64) -> f64x4 {
        f64x4::splat(x)
    }

    /// Lane by lane through the `f64` kernel, so every lane equals the scalar result exactly.
    #[inline(always)]
    fn sin_cos(self) -> (f64x4, f64x4) {
        let [a, b, c, d] = self.to_array().map(<f64 as Scalar>::sin_cos);
        (
            f64x4::new([a.0, b.0, c.0, d.0]),
            f64x4::new([a.1, b.1, c.1, d.1]),
        )
    }

    #[inline(always)]
    fn div_if_loaded(num: f64x4, den: f64x4) -> f64x4 {
        let loaded = den.abs().simd_gt(f64x4::splat(MIN_LOAD_FOR_COP));
        loaded.select(num / den, f64x4::ZERO)
    }
}
