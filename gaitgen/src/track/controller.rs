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
    /// 1 there). The seed's axes are x forward, y up, z lateral; here X is lateral, Y forward
    /// and Z up, so the base's translation gains per unit mass are X `8 kp, 8 kd`, Y `kp, kd`,
    /// Z `6 kp, kd`, times the body's total mass (the mass the translations carry); each
    /// rotation's are `0.009 kp, 0.003 kd` times the mass of the segment it turns (the pelvis
    /// for the base's rotations).
    pub fn seed_pd(model: &Model, kp: f64, kd: f64) -> Controller {
        let total = model.total_mass();
        let root = model.root();
        let mass = |s: usize| model.segments[s].mass.nominal(model);
        let (mut p, mut d) = (vec![0.0; model.dofs.len()], vec![0.0; model.dofs.len()]);
        for (i, dof) in model.dofs.iter().enumerate() {
            (p[i], d[i]) = match dof.owner {
                DofOwner::Rollover => (0.0, 0.0),
                DofOwner::Floating { index: 0 } => (8.0 * kp * total, 8.0 * kd * total),
                DofOwner::Floating { index: 1 } => (kp * total, kd * total),
                DofOwner::Floating { index: 2 } => (6.0 * kp * total, kd * total),
                DofOwner::Floating { .. } => (0.009 * kp * mass(root), 0.003 * kd * mass(root)),
                DofOwner::Joint { segment, .. } => {
                    (0.009 * kp * mass(segment), 0.003 * kd * mass(segment))
                }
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
