//! Point-to-point spring-dampers between two segments (seed 001, section 7.2: the cuffs that
//! join an orthosis to the limb at knee and hip level).
//!
//! A spring joins a point of each segment, points that coincide at the model's zero pose: its
//! rest length is zero, and it is isotropic, so that its force on the first segment is
//! `F = -k d - c v`, `d = p_a - p_b` the misalignment and `v` its rate (ground frame), and the
//! second takes `-F`. With a zero rest length the force has no direction to lose when the
//! points meet; the misalignment's magnitude `|d|` and the force's `|F|` are what the seed's
//! Fig. 21 reports.
//!
//! The forces act as external wrenches on the two segments (ground frame, moment about the
//! ground origin), so the recursion carries them to every DOF, and in dual numbers their
//! change with the state.

use nalgebra::Vector3;

use crate::dynamics::Real;
use crate::dynamics::rnea::{BodyMotion, Wrench};
use crate::model::SegmentId;

/// One spring-damper between a point of each of two segments.
#[derive(Clone, Debug, PartialEq)]
pub struct PointSpring {
    pub name: String,
    pub between: [SegmentId; 2],
    /// The points, each in its segment's frame.
    pub points: [[f64; 3]; 2],
    /// N/m, N s/m.
    pub stiffness: f64,
    pub damping: f64,
}

/// A point's position and velocity in the ground frame, from its segment's motion.
fn point_state<S: Real>(m: &BodyMotion<S>, point: [f64; 3]) -> (Vector3<S>, Vector3<S>) {
    let r = Vector3::new(
        S::from_f64(point[0]),
        S::from_f64(point[1]),
        S::from_f64(point[2]),
    );
    let at = m.position + m.rotation * r;
    let velocity = m.rotation * (m.v + m.w.cross(&r));
    (at, velocity)
}

impl PointSpring {
    /// The misalignment `d = p_a - p_b`, its rate, the force on the first segment `F` and the
    /// first point (all ground frame), from the segments' motions.
    pub fn state<S: Real>(
        &self,
        motion: &[BodyMotion<S>],
    ) -> (Vector3<S>, Vector3<S>, Vector3<S>, Vector3<S>) {
        let [a, b] = self.between;
        let (pa, va) = point_state(&motion[a], self.points[0]);
        let (pb, vb) = point_state(&motion[b], self.points[1]);
        let (d, v) = (pa - pb, va - vb);
        let (k, c) = (S::from_f64(self.stiffness), S::from_f64(self.damping));
        let force = -(d * k + v * c);
        (d, v, force, pa)
    }

    /// The spring's wrenches added to `external` (one per segment; ground frame, moment about
    /// the ground origin): `F` at the first point on the first segment, `-F` at the second
    /// point on the second.
    pub fn add_wrenches<S: Real>(&self, motion: &[BodyMotion<S>], external: &mut [Wrench<S>]) {
        let [a, b] = self.between;
        let (d, _, force, pa) = self.state(motion);
        let pb = pa - d;
        let zero = Vector3::zeros();
        let wa = Wrench::applied(force, pa, zero);
        let wb = Wrench::applied(-force, pb, zero);
        external[a].force += wa.force;
        external[a].moment += wa.moment;
        external[b].force += wb.force;
        external[b].moment += wb.moment;
    }
}

/// Every spring's wrenches added to `external`.
pub fn add_wrenches<S: Real>(
    springs: &[PointSpring],
    motion: &[BodyMotion<S>],
    external: &mut [Wrench<S>],
) {
    for s in springs {
        s.add_wrenches(motion, external);
    }
}

/// Per sample and spring (row-major), the misalignment `|d|` (m) and the force `|F|` (N)
/// along a motion of `model` (`q` and `qd` rows of its DOFs); `None` without a floating phase.
pub fn interaction(
    model: &crate::model::Model,
    springs: &[PointSpring],
    q: &[f64],
    qd: &[f64],
) -> Option<Vec<[f64; 2]>> {
    let mut k = super::bodies::Kinematics::new(model, |x| x)?;
    let n = model.dofs.len();
    let rows = q.len().checked_div(n).unwrap_or(0);
    let mut out = Vec::with_capacity(rows * springs.len());
    for r in 0..rows {
        let motion = k.motion(&q[r * n..(r + 1) * n], &qd[r * n..(r + 1) * n]);
        for s in springs {
            let (d, _, force, _) = s.state(motion);
            out.push([d.norm(), force.norm()]);
        }
    }
    Some(out)
}
