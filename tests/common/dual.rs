//! A forward-mode dual number for the tests that run generated code on it, and the `Scalar`
//! impl for it in a generated module (`dual_scalar!(module)`).

/// A forward-mode dual number: value and derivative. The library has the same number
/// (`gaitgen::dynamics::Dual`, for the interpreted recursion); this one is the tests' own so
/// that they may implement `generated_model::Scalar`, a trait of another crate, for it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Dual(pub f64, pub f64);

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
/// `Scalar` for the dual number in a generated module (the default model's and the test
/// models'). Sine and cosine from the kernel the generated f64 code uses, so that the values
/// agree to the bit.
#[macro_export]
macro_rules! dual_scalar {
    ($m:ident) => {
        impl $m::Scalar for $crate::common::dual::Dual {
            fn from_f64(x: f64) -> Self {
                Self(x, 0.0)
            }
            fn sin_cos(self) -> (Self, Self) {
                let (s, c) = gaitgen::trig::sin_cos(self.0);
                (Self(s, c * self.1), Self(c, -s * self.1))
            }
            fn div_if_loaded(num: Self, den: Self) -> Self {
                if den.0.abs() > $m::MIN_LOAD_FOR_COP {
                    num / den
                } else {
                    Self(0.0, 0.0)
                }
            }
        }
    };
}

/// [`dual_scalar!`] for a generated module whose model has splines: the spline's value and,
/// as the derivative, its next derivative times the dual part (through gaitgen's kernel).
#[macro_export]
macro_rules! dual_scalar_with_splines {
    ($m:ident) => {
        impl $m::Scalar for $crate::common::dual::Dual {
            fn from_f64(x: f64) -> Self {
                Self(x, 0.0)
            }
            fn sin_cos(self) -> (Self, Self) {
                let (s, c) = gaitgen::trig::sin_cos(self.0);
                (Self(s, c * self.1), Self(c, -s * self.1))
            }
            fn div_if_loaded(num: Self, den: Self) -> Self {
                if den.0.abs() > $m::MIN_LOAD_FOR_COP {
                    num / den
                } else {
                    Self(0.0, 0.0)
                }
            }
            fn spline(x: Self, knots: &[f64], coeffs: &[[f64; 4]], order: u8) -> Self {
                let f = |o| gaitgen::model::spline::eval(knots, coeffs, x.0, o);
                Self(f(order), f(order + 1) * x.1)
            }
        }
    };
}
