//! Passive spring-dampers on DOFs: torsional on a rotational DOF (N m/rad, N m s/rad), linear
//! on a translational one (N/m, N s/m).
//!
//! An element acting everywhere ([`Engagement::Always`]) gives the generalised force
//! `Q = -k (q - rest) - c qd`, so `dQ/dq = -k` and `dQ/dqd = -c`.
//!
//! A one-sided element ([`Engagement::Beyond`]: a lock or a stop) acts only beyond a coordinate:
//! above `above`, below `below`, or outside `[below, above]` with both. Its depth of engagement
//! is `d = q - above` above, `d = below - q` below (zero in between), and
//! `Q = -s k d - c r(d) qd` with `s = +1` above and `-1` below (the spring pushes back towards
//! the free range) and `r(d) = min(d / w, 1)`: the damping comes in linearly over the first `w`
//! (the transition) of the engagement. So `Q` is continuous in `q` and `qd` (zero at the
//! threshold, whatever the speed), which the integrators need; its derivatives jump at the
//! threshold and at `d = w`, and are those of the side the state is on.

use crate::model::DofId;

/// Where an element acts.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Engagement {
    /// Everywhere, the spring's zero at `rest`.
    Always { rest: f64 },
    /// Only above `above` and/or below `below` (`below < above` with both), the damping
    /// coming in over the first `transition` of the engagement.
    Beyond {
        below: Option<f64>,
        above: Option<f64>,
        transition: f64,
    },
}

/// One spring-damper on a DOF.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct JointElement {
    pub dof: DofId,
    pub stiffness: f64,
    pub damping: f64,
    pub engagement: Engagement,
}

impl JointElement {
    /// The generalised force at `(q, qd)` (the DOF's coordinate and rate) and its derivatives
    /// `(Q, dQ/dq, dQ/dqd)`.
    pub fn force(&self, q: f64, qd: f64) -> (f64, f64, f64) {
        let (k, c) = (self.stiffness, self.damping);
        match self.engagement {
            Engagement::Always { rest } => (-k * (q - rest) - c * qd, -k, -c),
            Engagement::Beyond {
                below,
                above,
                transition,
            } => {
                // (depth, the spring's sign, d depth / dq)
                let (depth, sign) = match (below, above) {
                    (_, Some(a)) if q > a => (q - a, 1.0),
                    (Some(b), _) if q < b => (b - q, -1.0),
                    _ => return (0.0, 0.0, 0.0),
                };
                let ddepth = sign;
                let (ramp, dramp) = if depth < transition {
                    (depth / transition, ddepth / transition)
                } else {
                    (1.0, 0.0)
                };
                let f = -sign * k * depth - c * ramp * qd;
                (f, -sign * k * ddepth - c * dramp * qd, -c * ramp)
            }
        }
    }
}

/// A device's spring-dampers; several on one DOF add up.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct JointElements {
    pub elements: Vec<JointElement>,
}

impl JointElements {
    pub fn new(elements: Vec<JointElement>) -> JointElements {
        JointElements { elements }
    }

    pub fn is_empty(&self) -> bool {
        self.elements.is_empty()
    }

    /// The DOFs they act on, each once, in model order.
    pub fn dofs(&self) -> Vec<DofId> {
        let mut dofs: Vec<DofId> = self.elements.iter().map(|e| e.dof).collect();
        dofs.sort_unstable();
        dofs.dedup();
        dofs
    }

    /// Their generalised forces at `(q, qd)` into `out` (zero on the other DOFs).
    pub fn forces(&self, q: &[f64], qd: &[f64], out: &mut [f64]) {
        out.fill(0.0);
        for e in &self.elements {
            out[e.dof] += e.force(q[e.dof], qd[e.dof]).0;
        }
    }

    /// Their generalised forces into `out`, and their derivatives, which are diagonal, added
    /// to `kq` (`dQ_i/dq_i`) and `kqd` (`dQ_i/dqd_i`).
    pub fn forces_and_derivatives(
        &self,
        q: &[f64],
        qd: &[f64],
        out: &mut [f64],
        kq: &mut [f64],
        kqd: &mut [f64],
    ) {
        out.fill(0.0);
        for e in &self.elements {
            let (f, dq, dqd) = e.force(q[e.dof], qd[e.dof]);
            out[e.dof] += f;
            kq[e.dof] += dq;
            kqd[e.dof] += dqd;
        }
    }
}
