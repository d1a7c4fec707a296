//! Rigid parts combined with the segments they are fixed to.
//!
//! Two rigid bodies fixed together, masses `m1`, `m2`, centres of mass `c1`, `c2` and inertias
//! `I1`, `I2` about their own centres (all in one frame), are one body of mass `m = m1 + m2`,
//! centre `c = (m1 c1 + m2 c2) / m` and inertia about `c`
//! `I = sum_k I_k + m_k (|d_k|^2 E - d_k d_k^T)`, `d_k = c_k - c` (the parallel-axis theorem).

use super::Attachment;
use crate::model::{Model, Value};

/// A rigid body's mass (kg), centre of mass (m) and inertia about it (kg m^2, symmetric), in
/// the frame of the segment it belongs to.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RigidPart {
    pub mass: f64,
    pub com: [f64; 3],
    pub inertia: [[f64; 3]; 3],
}

impl RigidPart {
    /// A segment's mass, centre of mass and inertia (runtime parameters at their defaults).
    pub fn of_segment(model: &Model, segment: usize) -> RigidPart {
        let s = &model.segments[segment];
        RigidPart {
            mass: s.mass.nominal(model),
            com: s.com.map(|v| v.nominal(model)),
            inertia: s.inertia.map(|row| row.map(|v| v.nominal(model))),
        }
    }

    /// The inertia about `point` (same frame): `I + m (|d|^2 E - d d^T)`, `d = com - point`.
    pub fn inertia_about(&self, point: [f64; 3]) -> [[f64; 3]; 3] {
        let d: [f64; 3] = std::array::from_fn(|i| self.com[i] - point[i]);
        let d2 = d[0] * d[0] + d[1] * d[1] + d[2] * d[2];
        std::array::from_fn(|i| {
            std::array::from_fn(|j| {
                let eye = if i == j { d2 } else { 0.0 };
                self.inertia[i][j] + self.mass * (eye - d[i] * d[j])
            })
        })
    }
}

/// The two bodies fixed together, as one (see the module's formulas).
pub fn combine(a: &RigidPart, b: &RigidPart) -> RigidPart {
    let mass = a.mass + b.mass;
    let com: [f64; 3] = std::array::from_fn(|i| (a.mass * a.com[i] + b.mass * b.com[i]) / mass);
    let (ia, ib) = (a.inertia_about(com), b.inertia_about(com));
    let sum = |i: usize, j: usize| ia[i][j] + ib[i][j];
    // Exactly symmetric, whatever the rounding.
    let inertia = std::array::from_fn(|i| std::array::from_fn(|j| 0.5 * (sum(i, j) + sum(j, i))));
    RigidPart { mass, com, inertia }
}

/// `model` with each attachment combined into its segment, in the order given.
pub(super) fn apply(model: &Model, attachments: &[Attachment]) -> Model {
    let mut out = model.clone();
    for a in attachments {
        let body = combine(&RigidPart::of_segment(&out, a.segment), &a.part);
        let s = &mut out.segments[a.segment];
        s.mass = Value::Fixed(body.mass);
        s.com = body.com.map(Value::Fixed);
        s.inertia = body.inertia.map(|row| row.map(Value::Fixed));
    }
    out
}
