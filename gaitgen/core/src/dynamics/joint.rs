//! Joint formulas derived from the axis sequence.
//!
//! For `R = R_a1(q1) R_a2(q2) R_a3(q3)` (intrinsic rotations, `R` maps child-frame vectors to
//! the parent frame), with `C_k = R_a1 ... R_ak` and `u_k = C_(k-1) e_ak` the k-th axis in the
//! parent frame:
//!
//! ```text
//! w_j  = sum_k u_k dq_k
//! dw_j = sum_k u_k ddq_k + sum_k (sum_(i<k) u_i dq_i) x u_k dq_k
//! ```
//!
//! The appendix of Salehi, Ren & Howard (X, XY, XZ, XYZ), corrected, falls out as special cases
//! (see the tests).

use nalgebra::{Matrix3, Vector3};

use super::Real;
use crate::model::{Axis, AxisSeq};

/// The elementary rotation about one axis.
pub fn axis_rotation<S: Real>(axis: Axis, angle: S) -> Matrix3<S> {
    let (s, c) = angle.sin_cos();
    let (o, l) = (S::zero(), S::one());
    match axis {
        Axis::X => Matrix3::new(l, o, o, o, c, -s, o, s, c),
        Axis::Y => Matrix3::new(c, o, s, o, l, o, -s, o, c),
        Axis::Z => Matrix3::new(c, -s, o, s, c, o, o, o, l),
    }
}

pub fn unit<S: Real>(axis: Axis) -> Vector3<S> {
    let mut v = Vector3::zeros();
    v[axis.index()] = S::one();
    v
}

/// The rotation, angular velocity and angular acceleration of a rotation joint.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct JointMotion<S: Real> {
    /// Parent <- child.
    pub rotation: Matrix3<S>,
    /// Angular velocity of the child relative to the parent, in the parent frame.
    pub w: Vector3<S>,
    /// Its derivative in the parent frame.
    pub dw: Vector3<S>,
    /// Each joint axis in the parent frame (`u_k`; unused entries zero): the generalised
    /// forces are the joint moment's components along them.
    pub axes: [Vector3<S>; 3],
}

/// The axes of a joint in the parent frame (`u_k`), and the joint rotation.
pub fn axes_in_parent<S: Real>(axes: &AxisSeq, q: &[S]) -> ([Vector3<S>; 3], Matrix3<S>) {
    let mut u = [Vector3::zeros(); 3];
    let mut c = Matrix3::identity();
    for (k, (&axis, &qk)) in axes.axes().iter().zip(q).enumerate() {
        u[k] = c * unit::<S>(axis);
        c *= axis_rotation(axis, qk);
    }
    (u, c)
}

pub fn rotation_joint<S: Real>(axes: &AxisSeq, q: &[S], qd: &[S], qdd: &[S]) -> JointMotion<S> {
    let (u, rotation) = axes_in_parent(axes, q);
    let mut w = Vector3::zeros();
    let mut dw = Vector3::zeros();
    for k in 0..axes.len() {
        let uk_dq = u[k] * qd[k];
        dw += u[k] * qdd[k] + w.cross(&uk_dq);
        w += uk_dq;
    }
    JointMotion {
        rotation,
        w,
        dw,
        axes: u,
    }
}

#[cfg(test)]
mod tests {
    //! The corrected appendix formulas of seed 000, written out by hand, against the derivation
    //! from the axis sequence; and `[w]x = dR/dt R^T` checked by finite differences.
    use super::*;

    fn seq(s: &str) -> AxisSeq {
        AxisSeq::parse(s).unwrap()
    }

    const STATES: [[f64; 9]; 3] = [
        [0.3, -0.7, 1.1, 0.9, -1.3, 0.4, 2.0, 0.5, -1.7],
        [-2.5, 1.4, -0.2, -0.6, 0.8, 1.9, -0.3, 1.2, 0.7],
        [3.0, -3.0, 2.2, 1.5, 0.1, -2.1, 0.9, -0.4, 0.05],
    ];

    fn close(a: &Matrix3<f64>, b: &Matrix3<f64>) -> bool {
        (a - b).abs().max() < 1e-14
    }

    fn closev(a: &Vector3<f64>, b: &Vector3<f64>) -> bool {
        (a - b).abs().max() < 1e-13
    }

    #[test]
    fn appendix_a_single_axis_x() {
        for s in STATES {
            let (a, da, dda) = (s[0], s[3], s[6]);
            let m = rotation_joint(&seq("X"), &[a], &[da], &[dda]);
            let r = Matrix3::new(1.0, 0.0, 0.0, 0.0, a.cos(), -a.sin(), 0.0, a.sin(), a.cos());
            assert!(close(&m.rotation, &r));
            assert!(closev(&m.w, &Vector3::new(da, 0.0, 0.0)));
            assert!(closev(&m.dw, &Vector3::new(dda, 0.0, 0.0)));
        }
    }

    #[test]
    fn appendix_b_xy() {
        for s in STATES {
            let (a, b, da, db, dda, ddb) = (s[0], s[1], s[3], s[4], s[6], s[7]);
            let (sa, ca, sb, cb) = (a.sin(), a.cos(), b.sin(), b.cos());
            let m = rotation_joint(&seq("XY"), &[a, b], &[da, db], &[dda, ddb]);
            let r = Matrix3::new(cb, 0.0, sb, sb * sa, ca, -sa * cb, -ca * sb, sa, cb * ca);
            assert!(close(&m.rotation, &r));
            assert!(closev(&m.w, &Vector3::new(da, ca * db, sa * db)));
            let dw = Vector3::new(dda, ca * ddb - sa * da * db, sa * ddb + ca * da * db);
            assert!(closev(&m.dw, &dw));
        }
    }

    #[test]
    fn appendix_c_xz_with_the_corrected_third_column() {
        for s in STATES {
            let (a, g, da, dg, dda, ddg) = (s[0], s[2], s[3], s[5], s[6], s[8]);
            let (sa, ca, sg, cg) = (a.sin(), a.cos(), g.sin(), g.cos());
            let m = rotation_joint(&seq("XZ"), &[a, g], &[da, dg], &[dda, ddg]);
            // Third column (0, -sin a, cos a): the transcription's is wrong.
            let r = Matrix3::new(cg, -sg, 0.0, sg * ca, ca * cg, -sa, sa * sg, sa * cg, ca);
            assert!(close(&m.rotation, &r));
            assert!(closev(&m.w, &Vector3::new(da, -sa * dg, ca * dg)));
            let dw = Vector3::new(dda, -ca * da * dg - sa * ddg, -sa * da * dg + ca * ddg);
            assert!(closev(&m.dw, &dw));
        }
    }

    #[test]
    fn appendix_d_xyz_with_the_duplicate_term_removed() {
        for s in STATES {
            let [a, b, g, da, db, dg, dda, ddb, ddg] = s;
            let (sa, ca, sb, cb, sg, cg) = (a.sin(), a.cos(), b.sin(), b.cos(), g.sin(), g.cos());
            let m = rotation_joint(&seq("XYZ"), &[a, b, g], &[da, db, dg], &[dda, ddb, ddg]);
            let r = Matrix3::new(
                cb * cg,
                -cb * sg,
                sb,
                sa * sb * cg + ca * sg,
                -sa * sb * sg + ca * cg,
                -sa * cb,
                -ca * sb * cg + sa * sg,
                ca * sb * sg + sa * cg,
                ca * cb,
            );
            assert!(close(&m.rotation, &r));
            let w = Vector3::new(da + sb * dg, ca * db - cb * sa * dg, sa * db + ca * cb * dg);
            assert!(closev(&m.w, &w));
            // The y component lists `cos a * ddb` once.
            let dw = Vector3::new(
                dda + cb * db * dg + sb * ddg,
                -sa * da * db + ca * ddb - ca * cb * da * dg + sa * sb * db * dg - sa * cb * ddg,
                ca * da * db - sa * cb * da * dg + sa * ddb - ca * sb * db * dg + ca * cb * ddg,
            );
            assert!(closev(&m.dw, &dw));
        }
    }

    /// For any sequence: `[w]x = dR/dt R^T`, and `dw` is the time derivative of `w`, both by
    /// central differences along `q(t) = q0 + qd t + qdd t^2 / 2`.
    #[test]
    fn every_sequence_matches_the_derivatives_of_its_rotation() {
        let letters = ["X", "Y", "Z"];
        let mut seqs: Vec<String> = Vec::new();
        for a in letters {
            seqs.push(a.into());
            for b in letters.iter().filter(|b| **b != a) {
                seqs.push(format!("{a}{b}"));
                for c in letters.iter().filter(|c| *c != b) {
                    seqs.push(format!("{a}{b}{c}"));
                }
            }
        }
        assert_eq!(seqs.len(), 3 + 6 + 12);
        for name in &seqs {
            let axes = seq(name);
            for s in STATES {
                let (q0, qd, qdd) = (&s[0..3], &s[3..6], &s[6..9]);
                let at = |t: f64| -> Vec<f64> {
                    (0..3)
                        .map(|k| q0[k] + qd[k] * t + 0.5 * qdd[k] * t * t)
                        .collect()
                };
                let vel = |t: f64| -> Vec<f64> { (0..3).map(|k| qd[k] + qdd[k] * t).collect() };
                let h = 1e-5;
                let m = rotation_joint(&axes, q0, qd, qdd);
                let rp = rotation_joint(&axes, &at(h), &vel(h), qdd);
                let rm = rotation_joint(&axes, &at(-h), &vel(-h), qdd);
                let rdot = (rp.rotation - rm.rotation) / (2.0 * h);
                let wx = rdot * m.rotation.transpose();
                let w_fd = Vector3::new(wx[(2, 1)], wx[(0, 2)], wx[(1, 0)]);
                assert!(
                    (w_fd - m.w).abs().max() < 1e-8,
                    "{name}: w {w_fd} vs {}",
                    m.w
                );
                assert!((wx + wx.transpose()).abs().max() < 1e-8, "{name}: not skew");
                let dw_fd = (rp.w - rm.w) / (2.0 * h);
                assert!(
                    (dw_fd - m.dw).abs().max() < 1e-7,
                    "{name}: dw {dw_fd} vs {}",
                    m.dw
                );
            }
        }
    }
}
