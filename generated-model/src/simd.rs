//! [`Scalar`] for `wide::f64x4` and `wide::f64x8`: four or eight samples per call of a phase
//! function.

use wide::{f64x4, f64x8};

use crate::{MIN_LOAD_FOR_COP, Scalar};

macro_rules! lanes {
    ($t:ident) => {
        impl Scalar for $t {
            #[inline(always)]
            fn from_f64(x: f64) -> $t {
                $t::splat(x)
            }

            /// Lane by lane through the `f64` kernel, so every lane equals the scalar result
            /// exactly.
            #[inline(always)]
            fn sin_cos(self) -> ($t, $t) {
                let sc = self.to_array().map(<f64 as Scalar>::sin_cos);
                ($t::new(sc.map(|p| p.0)), $t::new(sc.map(|p| p.1)))
            }

            #[inline(always)]
            fn div_if_loaded(num: $t, den: $t) -> $t {
                let loaded = den.abs().simd_gt($t::splat(MIN_LOAD_FOR_COP));
                loaded.select(num / den, $t::ZERO)
            }
        }
    };
}

lanes!(f64x4);
lanes!(f64x8);
