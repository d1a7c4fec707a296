//! The rollover joint: the stance foot rotates about the ground X axis by the angle `t`, and its
//! origin (the ankle) follows the foot's profile `A(t)`.

use nalgebra::Vector3;

use super::Real;

/// A profile with its numbers in the scalar type.
#[derive(Clone, Debug, PartialEq)]
pub enum Profile<S: Real> {
    /// `A(t) = (0, -r t, r) - R_X(t) c`.
    Rocker { radius: S, centre: Vector3<S> },
    /// `A(t)_k = sum_i coeffs[k][i] t^i`.
    Polynomial { coeffs: [Vec<S>; 3] },
}

/// The ankle position and its first and second derivatives with respect to the angle.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct AnklePath<S: Real> {
    pub position: Vector3<S>,
    pub d1: Vector3<S>,
    pub d2: Vector3<S>,
}

/// Value, first and second derivative of a polynomial (Horner), coefficients constant first.
fn polynomial<S: Real>(coeffs: &[S], t: S) -> (S, S, S) {
    let (mut p, mut d1, mut d2) = (S::zero(), S::zero(), S::zero());
    for &c in coeffs.iter().rev() {
        d2 = d2 * t + d1 + d1;
        d1 = d1 * t + p;
        p = p * t + c;
    }
    (p, d1, d2)
}

impl<S: Real> Profile<S> {
    pub fn ankle(&self, t: S, sin_cos: (S, S)) -> AnklePath<S> {
        match self {
            Profile::Rocker { radius, centre } => {
                let (s, c) = sin_cos;
                let r = *radius;
                // R_X(t) centre and its derivatives.
                let ry = c * centre.y - s * centre.z;
                let rz = s * centre.y + c * centre.z;
                AnklePath {
                    position: Vector3::new(-centre.x, -(r * t) - ry, r - rz),
                    d1: Vector3::new(S::zero(), rz - r, -ry),
                    d2: Vector3::new(S::zero(), ry, rz),
                }
            }
            Profile::Polynomial { coeffs } => {
                let [x, y, z] = [0, 1, 2].map(|k| polynomial(&coeffs[k], t));
                AnklePath {
                    position: Vector3::new(x.0, y.0, z.0),
                    d1: Vector3::new(x.1, y.1, z.1),
                    d2: Vector3::new(x.2, y.2, z.2),
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn fd_check(p: &Profile<f64>) {
        for t in [-0.6, -0.1, 0.0, 0.25, 0.9] {
            let h = 1e-5;
            let path = |t: f64| p.ankle(t, t.sin_cos());
            let (a, ap, am) = (path(t), path(t + h), path(t - h));
            assert!(((ap.position - am.position) / (2.0 * h) - a.d1).abs().max() < 1e-8);
            assert!(((ap.d1 - am.d1) / (2.0 * h) - a.d2).abs().max() < 1e-8);
        }
    }

    #[test]
    fn rocker_rolls_without_slip() {
        let centre = Vector3::new(0.01, 0.05, 0.22);
        let p = Profile::Rocker {
            radius: 0.3,
            centre,
        };
        fd_check(&p);
        // The rocker centre sits at height r above the ground, and moves back by r t.
        for t in [-0.4, 0.0, 0.3] {
            let a = p.ankle(t, f64::sin_cos(t)).position;
            let (s, c) = f64::sin_cos(t);
            let rc = Vector3::new(
                centre.x,
                c * centre.y - s * centre.z,
                s * centre.y + c * centre.z,
            );
            let centre_ground = a + rc;
            assert!((centre_ground - Vector3::new(0.0, -0.3 * t, 0.3)).norm() < 1e-15);
        }
    }

    #[test]
    fn polynomial_derivatives() {
        let p = Profile::Polynomial {
            coeffs: [
                vec![0.1],
                vec![0.02, -0.3, 0.05],
                vec![0.08, 0.0, 0.1, -0.2],
            ],
        };
        fd_check(&p);
        let a = p.ankle(2.0, (0.0, 0.0));
        let near = |u: Vector3<f64>, v: Vector3<f64>| (u - v).abs().max() < 1e-14;
        assert!(near(
            a.position,
            Vector3::new(0.1, 0.02 - 0.6 + 0.2, 0.08 + 0.4 - 1.6)
        ));
        assert!(near(a.d1, Vector3::new(0.0, -0.3 + 0.2, 0.4 - 2.4)));
        assert!(near(a.d2, Vector3::new(0.0, 0.1, 0.2 - 2.4)));
    }
}
