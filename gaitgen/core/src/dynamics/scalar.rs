//! The scalar the recursion is written over: f64 for the reference, an expression for the
//! generator, a dual number for gradients.

use nalgebra::{ClosedAddAssign, ClosedMulAssign, ClosedSubAssign, Scalar};
use num_traits::{One, Zero};
use std::ops::{Div, Neg};

/// Vertical ground-reaction force (N) below which a foot has no centre of pressure.
pub const MIN_LOAD_FOR_COP: f64 = 1e-9;

pub trait Real:
    Scalar
    + Copy
    + Zero
    + One
    + ClosedAddAssign
    + ClosedSubAssign
    + ClosedMulAssign
    + Neg<Output = Self>
    + Div<Output = Self>
{
    fn from_f64(x: f64) -> Self;
    fn sin_cos(self) -> (Self, Self);
    /// `num / den` where `|den| > MIN_LOAD_FOR_COP`, else zero (the centre of pressure of an
    /// unloaded foot).
    fn div_if_loaded(num: Self, den: Self) -> Self;
    /// Derivative `order` (0 to 3) at `x` of the model's spline number `index` (`spline` is
    /// it): one interval search and a cubic ([`crate::model::spline`]).
    fn spline(x: Self, index: usize, spline: &crate::model::Spline, order: u8) -> Self;
    /// Marks the start of a named part of the computation; a recording scalar turns it into a
    /// comment of the generated code. Numeric scalars ignore it.
    fn section(_label: impl FnOnce() -> String) {}
}

impl Real for f64 {
    fn from_f64(x: f64) -> f64 {
        x
    }
    fn sin_cos(self) -> (f64, f64) {
        // The kernel the generated code uses too: the comparison is of the code, not of trig
        // libraries (it agrees with std to 1 ulp).
        crate::trig::sin_cos(self)
    }
    fn div_if_loaded(num: f64, den: f64) -> f64 {
        if den.abs() > MIN_LOAD_FOR_COP {
            num / den
        } else {
            0.0
        }
    }
    fn spline(x: f64, _: usize, spline: &crate::model::Spline, order: u8) -> f64 {
        spline.eval(x, order)
    }
}

impl Real for f32 {
    fn from_f64(x: f64) -> f32 {
        x as f32
    }
    fn sin_cos(self) -> (f32, f32) {
        f32::sin_cos(self)
    }
    fn div_if_loaded(num: f32, den: f32) -> f32 {
        if f64::from(den.abs()) > MIN_LOAD_FOR_COP {
            num / den
        } else {
            0.0
        }
    }
    fn spline(x: f32, _: usize, spline: &crate::model::Spline, order: u8) -> f32 {
        spline.eval(f64::from(x), order) as f32
    }
}

/// A forward-mode dual number `value + derivative ε` (`ε² = 0`): the recursion run on it gives
/// a result and its directional derivative exactly, for the Jacobians of the implicit
/// integrators and of the controllers.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Dual(pub f64, pub f64);

impl Dual {
    /// A constant: derivative zero.
    pub const fn constant(x: f64) -> Dual {
        Dual(x, 0.0)
    }
}

impl std::ops::Add for Dual {
    type Output = Dual;
    fn add(self, b: Dual) -> Dual {
        Dual(self.0 + b.0, self.1 + b.1)
    }
}
impl std::ops::Sub for Dual {
    type Output = Dual;
    fn sub(self, b: Dual) -> Dual {
        Dual(self.0 - b.0, self.1 - b.1)
    }
}
impl std::ops::Mul for Dual {
    type Output = Dual;
    fn mul(self, b: Dual) -> Dual {
        Dual(self.0 * b.0, self.1 * b.0 + self.0 * b.1)
    }
}
impl std::ops::Div for Dual {
    type Output = Dual;
    fn div(self, b: Dual) -> Dual {
        Dual(self.0 / b.0, (self.1 * b.0 - self.0 * b.1) / (b.0 * b.0))
    }
}
impl std::ops::Neg for Dual {
    type Output = Dual;
    fn neg(self) -> Dual {
        Dual(-self.0, -self.1)
    }
}
impl std::ops::AddAssign for Dual {
    fn add_assign(&mut self, b: Dual) {
        *self = *self + b;
    }
}
impl std::ops::SubAssign for Dual {
    fn sub_assign(&mut self, b: Dual) {
        *self = *self - b;
    }
}
impl std::ops::MulAssign for Dual {
    fn mul_assign(&mut self, b: Dual) {
        *self = *self * b;
    }
}
impl Zero for Dual {
    fn zero() -> Dual {
        Dual(0.0, 0.0)
    }
    fn is_zero(&self) -> bool {
        self.0 == 0.0 && self.1 == 0.0
    }
}
impl One for Dual {
    fn one() -> Dual {
        Dual(1.0, 0.0)
    }
}

impl Real for Dual {
    fn from_f64(x: f64) -> Dual {
        Dual(x, 0.0)
    }
    fn sin_cos(self) -> (Dual, Dual) {
        let (s, c) = crate::trig::sin_cos(self.0);
        (Dual(s, c * self.1), Dual(c, -s * self.1))
    }
    fn div_if_loaded(num: Dual, den: Dual) -> Dual {
        if den.0.abs() > MIN_LOAD_FOR_COP {
            num / den
        } else {
            Dual(0.0, 0.0)
        }
    }
    fn spline(x: Dual, _: usize, spline: &crate::model::Spline, order: u8) -> Dual {
        Dual(spline.eval(x.0, order), spline.eval(x.0, order + 1) * x.1)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn dual_numbers_carry_the_derivative() {
        // d/dx [sin(x) x / (1 + x)] at x = 0.7.
        let x = Dual(0.7, 1.0);
        let (s, _) = x.sin_cos();
        let y = s * x / (Dual::one() + x);
        let f = |x: f64| x.sin() * x / (1.0 + x);
        let df = (0.7f64.cos() * 0.7 + 0.7f64.sin()) / 1.7 - 0.7f64.sin() * 0.7 / (1.7 * 1.7);
        assert!((y.0 - f(0.7)).abs() < 1e-15);
        assert!((y.1 - df).abs() < 1e-14, "{} vs {df}", y.1);
    }
}
