//! Whether a 3x3 matrix can be a rigid body's inertia about its centre of mass: symmetric,
//! positive definite, and no principal moment larger than the sum of the other two. One
//! judgement for the spec's segments and a device's parts; each reader words its own message.

use nalgebra::{Matrix3, SymmetricEigen};

/// The relative tolerance of the symmetry and of the triangle inequality.
pub const INERTIA_TOL: f64 = 1e-9;

/// Why a matrix is no rigid body's inertia.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum InertiaFault {
    /// `I[i][j] != I[j][i]` beyond the tolerance (relative to the largest entry); the first
    /// such pair in row-major order, `i < j`.
    Asymmetric { i: usize, j: usize },
    /// A principal moment (they are given sorted) is not positive.
    NotPositiveDefinite { moments: [f64; 3] },
    /// The largest principal moment exceeds the sum of the other two (sorted moments).
    Triangle { moments: [f64; 3] },
}

/// The first fault of `m` as an inertia tensor (`None`: it is one); the triangle inequality
/// only when `triangle`.
pub fn inertia_fault(m: &[[f64; 3]; 3], triangle: bool) -> Option<InertiaFault> {
    let scale = m.iter().flatten().fold(0.0f64, |a, x| a.max(x.abs()));
    let tol = INERTIA_TOL * scale.max(f64::MIN_POSITIVE);
    let asymmetric = (0..3)
        .flat_map(|i| (i + 1..3).map(move |j| (i, j)))
        .find(|&(i, j)| (m[i][j] - m[j][i]).abs() > tol);
    if let Some((i, j)) = asymmetric {
        return Some(InertiaFault::Asymmetric { i, j });
    }
    let mut eig: Vec<f64> = SymmetricEigen::new(Matrix3::from_fn(|i, j| m[i][j]))
        .eigenvalues
        .iter()
        .copied()
        .collect();
    eig.sort_by(f64::total_cmp);
    let moments = [eig[0], eig[1], eig[2]];
    if eig[0] <= 0.0 {
        Some(InertiaFault::NotPositiveDefinite { moments })
    } else if triangle && eig[2] > (eig[0] + eig[1]) * (1.0 + INERTIA_TOL) {
        Some(InertiaFault::Triangle { moments })
    } else {
        None
    }
}
