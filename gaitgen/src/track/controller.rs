//! The controllers of seed 001's section 5, every DOF actuated (the base's included), the
//! reference a motion with its inverse dynamics `Q_m`:
//!
//! * computed feedforward (eq. 6): `Q_u = Q_m`;
//! * PD with computed feedforward (eq. 7): `Q_u = Q_m + K_D (qd_ref - qd) + K_P (q_ref - q)`,
//!   gains after the seed's Table 1;
//! * computed torque control (eq. 8): `Q_u = M (qdd_ref + C_D (qd_ref - qd) + C_P (q_ref - q))
//!   - Q_r`, with `c_D = 2 sqrt(c_P)` (eq. 9, critical damping), computed as the inverse
//!   dynamics at the commanded acceleration, without forming `M`;
//! * and section 6's underactuated computed torque control ([`super::underactuated`]): the
//!   joints actuated, the base not.

use std::fmt;

use super::underactuated::Underactuated;
use crate::model::{DofOwner, Model};

/// A tracking controller: full actuation, or the underactuated computed torque control.
#[derive(Clone, Debug, PartialEq)]
pub enum Controller {
    Feedforward,
    /// Per-DOF gains (model DOF order).
    Pd {
        kp: Vec<f64>,
        kd: Vec<f64>,
    },
    /// One proportional and one derivative gain for every DOF (1/s², 1/s).
    ComputedTorque {
        cp: f64,
        cd: f64,
    },
    /// Actuation at the joints only (seed 001, eq. 11-16).
    Underactuated(Underactuated),
}

impl Controller {
    /// Computed torque control with `c_P = cp` and the critically damped `c_D = 2 sqrt(c_P)`.
    pub fn computed_torque(cp: f64) -> Controller {
        Controller::ComputedTorque {
            cp,
            cd: 2.0 * cp.sqrt(),
        }
    }

    /// PD with feedforward, gains as the seed's Table 1 from the basic `kp` and `kd` (350 and
    /// 1 there). The seed's 3D model's axes are x forward, y lateral, z up (its section 2.1);
    /// here X is lateral, Y forward and Z up, so the base's translation gains per unit mass are
    /// X `6 kp, kd`, Y `kp, kd`, Z `8 kp, 8 kd`, times the body's total mass (the mass the translations carry); each
    /// rotation's are `0.009 kp, 0.003 kd` times the mass of the segment it turns (the pelvis
    /// for the base's rotations). A model without a `[floating_base]` whose root has a
    /// (general) joint to the ground has that joint as its base: a translation of it along a
    /// ground axis takes that axis's gains.
    pub fn seed_pd(model: &Model, kp: f64, kd: f64) -> Controller {
        let total = model.total_mass();
        let root = model.root();
        let mass = |s: usize| model.segments[s].mass.nominal(model);
        let translation = |axis: usize| match axis {
            0 => (6.0 * kp * total, kd * total),
            1 => (kp * total, kd * total),
            _ => (8.0 * kp * total, 8.0 * kd * total),
        };
        let (mut p, mut d) = (vec![0.0; model.dofs.len()], vec![0.0; model.dofs.len()]);
        for (i, dof) in model.dofs.iter().enumerate() {
            (p[i], d[i]) = match dof.owner {
                DofOwner::Rollover => (0.0, 0.0),
                DofOwner::Floating { index } if index < 3 => translation(index),
                DofOwner::Floating { .. } => (0.009 * kp * mass(root), 0.003 * kd * mass(root)),
                DofOwner::Joint { segment, axis } => match ground_translation(model, segment, axis)
                {
                    Some(k) => translation(k),
                    None => (0.009 * kp * mass(segment), 0.003 * kd * mass(segment)),
                },
            };
        }
        Controller::Pd { kp: p, kd: d }
    }

    /// The short name used on the command line: `ff`, `pd` or `ctc` (the underactuated
    /// control is `ctc` with `--actuation joints`).
    pub fn short_name(&self) -> &'static str {
        match self {
            Controller::Feedforward => "ff",
            Controller::Pd { .. } => "pd",
            Controller::ComputedTorque { .. } | Controller::Underactuated(_) => "ctc",
        }
    }
}

/// For DOF `k` of the joint of `segment`: if that is the root's general joint to the ground
/// (no `[floating_base]`) and the DOF translates the root along a ground axis by its own step,
/// that axis among gaitgen's (0 lateral, 1 forward, 2 up; [`crate::model::GroundFrame::axes`]).
fn ground_translation(model: &Model, segment: usize, k: usize) -> Option<usize> {
    use crate::model::{Amount, Function, JointKind, StepKind};
    if model.floating.is_some() || model.segments[segment].parent.is_some() {
        return None;
    }
    let JointKind::General { index, .. } = model.segments[segment].joint.as_ref()?.kind else {
        return None;
    };
    let joint = &model.general_joints[index];
    let r = joint.parent_frame.rotation;
    // Translation steps before the first rotation step are along the parent frame's axes.
    for step in &joint.steps {
        match (&step.kind, &step.amount) {
            (StepKind::Rotation, _) => return None,
            (
                StepKind::Translation,
                Amount::Dof {
                    dof,
                    function: Function::Identity,
                },
            ) if *dof == k => {
                let u: [f64; 3] =
                    std::array::from_fn(|i| (0..3).map(|j| r[i][j] * step.axis[j]).sum());
                let c = (0..3).find(|&c| (u[c] - 1.0).abs() < 1e-12)?;
                if (0..3).any(|o| o != c && u[o].abs() > 1e-12) {
                    return None;
                }
                return model.ground_frame.axes().iter().position(|&a| a == c);
            }
            _ => {}
        }
    }
    None
}

impl fmt::Display for Controller {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Controller::Feedforward => write!(f, "computed feedforward"),
            Controller::Pd { .. } => write!(f, "PD with computed feedforward"),
            Controller::ComputedTorque { cp, cd } => {
                write!(f, "computed torque control (c_P = {cp}, c_D = {cd:.4})")
            }
            Controller::Underactuated(u) => write!(f, "{u}"),
        }
    }
}
