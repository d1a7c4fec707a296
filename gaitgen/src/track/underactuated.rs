//! Computed torque control of an underactuated model (seed 001, section 6, equations 11-16):
//! actuations `u` at the joints only, none at the floating base.
//!
//! The equations of motion `M qdd + C(q, qd) = B u + Q_r` (11), `B` the selection of the
//! actuated DOFs (every joint DOF: neither the base's six nor the rollover's, which the
//! floating phase does not move), `Q_r` the external loads' generalised forces. The outputs
//! `y1 = D q` are coordinates chosen by name, `D` their selection rows, so `A = dD/dt = 0` in
//! (13) and `yy1dd = D qdd = D M^-1 (B u + Q_r - C)`. With `P = D M^-1 B` the actuations that
//! make the outputs' accelerations the commanded ones
//! `a = y1dd_ref + C_D (y1d_ref - y1d) + C_P (y1_ref - y1)` are
//!
//! * as many outputs as actuators (15): `P u = a - D M^-1 (Q_r - C)`;
//! * more outputs (16): the weighted least squares `(P^T W P) u = P^T W (a - D M^-1 (Q_r -
//!   C))`, `W` diagonal.
//!
//! `M^-1` is applied through the plant's factors of `M` ([`Plant::solve_mass`]): one forward
//! dynamics for `D M^-1 (Q_r - C)` and one solve per actuator for the columns of `M^-1 B`.
//!
//! The external loads here are the ground reactions of the reference's inverse dynamics
//! (section 6.1), applied one of two ways ([`Reactions`]):
//!
//! * at the feet (the default, as the seed): each foot takes the reaction the cycle's stance
//!   phases give it at that instant (force, centre of pressure, free moment; in double stance
//!   the STA share), a fixed function of time, as a load of the floating phase. `Q_r` is then
//!   the loads' generalised forces at the current state, the inverse dynamics at rest without
//!   the loads less that with them: off the reference the moment arms from the centres of
//!   pressure to the joints and the pelvis change with the state, and the joints feel the
//!   reactions;
//! * on the base: the floating phase with no loads puts the whole ground reaction on the base,
//!   so `Q_r` is the reference's inverse-dynamics generalised forces at the base's six DOFs at
//!   the same instant (zero at the joints), whatever the state.
//!
//! At the reference's samples the two give the base the same generalised forces (the reactions
//! are those the motion needs); the joints' actuations differ by the reactions' generalised
//! forces at the joints, which the feet variant includes in `Q_r`.
//!
//! Either way an optional constant force on the base's origin (section 6.2's perturbation;
//! ground frame, N) joins `Q_r`: its generalised forces are the force itself along the base's
//! translations (ground X, Y, Z) and nothing about its rotations (the force acts at the
//! rotations' centre). A model without a `[floating_base]` whose root has a joint to the
//! ground (an imported model, the seed's planar model) has that joint's DOFs as the base; the
//! force's generalised force on each of its translations is then `a . F`, `a` the direction
//! the translation moves the root's origin in the ground frame. The controller knows `Q_r`, the perturbation included, as the seed's
//! adds it to the reactions it imposes.
//!
//! The outputs are a list of [`TrackedOutput`] so that ground-reaction outputs (`y2`, first
//! order, with the gain `K_P`) can join the coordinates.
//!
//! The same solve serves a model with free DOFs, which no actuator drives and no output
//! tracks: a device's bodies (seed 001, section 7.2, "no control was exerted over the degrees
//! of freedom of the orthoses"). With the base actuated besides ([`Underactuated::new`] with
//! `base_actuated`) it is computed torque control of every DOF of the subject, the device left
//! to its own dynamics: as many outputs as actuators, `P = D M^-1 B` the inverse mass matrix's
//! block of the subject's DOFs, positive definite. The ground's push is then the base's
//! actuation, as with full actuation ([`Reactions::None`]).

use std::fmt;

use super::TrackError;
use super::plant::Plant;
use crate::integrate::{lu_factor, lu_solve, off_diagonal};
use crate::model::{DofId, DofOwner, Model};

/// Where the reference's ground reactions act.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Reactions {
    /// On the feet, as the floating phase's loads (the seed's section 6.1).
    Feet,
    /// On the base, as the reference's inverse-dynamics generalised forces at its six DOFs.
    Base,
    /// From the plant's contact models at the current state, at the feet (section 6.3).
    Contact,
    /// None: the base is actuated, and its actuation is the ground's push.
    None,
}

impl Reactions {
    /// `feet` or `base`.
    pub fn parse(text: &str) -> Option<Reactions> {
        match text {
            "feet" => Some(Reactions::Feet),
            "base" => Some(Reactions::Base),
            _ => None,
        }
    }
}

/// A base DOF a force on the base's origin moves, and the direction `a` (ground frame) that
/// makes its generalised force `a . F`.
type Push = (DofId, [f64; 3]);

/// One tracked output.
#[derive(Clone, Debug, PartialEq)]
pub enum TrackedOutput {
    /// A coordinate (`y1` row: the DOF's selection row of `D`).
    Coordinate(DofId),
    /// A ground reaction component of a loaded segment's contact model (`y2(q, qd)`, first
    /// order, seed eq. 12-16): `component` 0 the normal force, 1 the tangential force, 2 the
    /// sagittal moment about the segment's origin ([`super::ContactLoads::reaction`]). Its
    /// reference is the contact model's reaction along the reference motion (a trial carries
    /// no split of the reaction between the feet), tracked with the gain `K_P`.
    Reaction { load: usize, component: usize },
}

/// Underactuated computed torque control: actuated DOFs, outputs, their weights and gains,
/// and the constant perturbing force on the base.
#[derive(Clone, Debug, PartialEq)]
pub struct Underactuated {
    /// The base's DOFs: a floating base's translations along ground X, Y, Z, then its
    /// rotations; or the DOFs of the root's joint to the ground, in the joint's order.
    base: Vec<DofId>,
    /// Per base DOF moved by the perturbing force: the DOF and the direction `a` in the ground
    /// frame that makes its generalised force `a . F` (the base's origin moves along `a` per
    /// unit of the DOF).
    push: Vec<Push>,
    actuated: Vec<DofId>,
    /// The DOFs neither actuated nor tracked (a device's bodies').
    free: Vec<DofId>,
    /// Whether the base's DOFs are among the actuated.
    base_actuated: bool,
    outputs: Vec<TrackedOutput>,
    weights: Vec<f64>,
    cp: f64,
    cd: f64,
    perturbation: [f64; 3],
    reactions: Reactions,
    /// `K_P` of the reaction outputs.
    kp: f64,
}

/// The joint DOFs of a model (owned by a joint between two segments: neither the base's, a
/// floating base's or the root's joint to the ground, nor the rollover's), in model order.
pub fn joint_dofs(model: &Model) -> Vec<DofId> {
    let root = model.root();
    (0..model.dofs.len())
        .filter(
            |&d| matches!(model.dofs[d].owner, DofOwner::Joint { segment, .. } if segment != root),
        )
        .collect()
}

/// The base of a model without a `[floating_base]`: the root's joint to the ground (a general
/// joint), its DOFs, and for each DOF a force on the root's origin moves, the direction that
/// gives its generalised force (`None` when the force's generalised forces depend on the
/// state: a translation after a rotation or through a nonlinear function, a child frame
/// offset from the root's origin).
fn ground_joint_base(model: &Model) -> Option<(Vec<DofId>, Option<Vec<Push>>)> {
    use crate::model::{Amount, Function, JointKind, StepKind};
    let joint = model.ground_joint()?;
    let dofs: Vec<DofId> = joint.dofs().collect();
    let JointKind::General { index, .. } = joint.kind else {
        return Some((dofs, None));
    };
    let general = &model.general_joints[index];
    let mut push: Vec<Push> = Vec::new();
    let mut linear = general.child_frame.origin == [0.0; 3];
    let mut rotated = false;
    let r = general.parent_frame.rotation;
    for step in &general.steps {
        match (&step.kind, &step.amount) {
            (StepKind::Rotation, _) => rotated = true,
            (StepKind::Translation, Amount::Constant(_)) => {}
            (StepKind::Translation, Amount::Dof { dof, function }) => {
                let slope = match function {
                    Function::Identity => 1.0,
                    Function::Linear { slope, .. } => *slope,
                    _ => {
                        linear = false;
                        continue;
                    }
                };
                if rotated {
                    linear = false;
                    continue;
                }
                let a = step.axis;
                let along: [f64; 3] = std::array::from_fn(|i| {
                    slope * (r[i][0] * a[0] + r[i][1] * a[1] + r[i][2] * a[2])
                });
                let d = joint.first_dof + dof;
                match push.iter_mut().find(|(e, _)| *e == d) {
                    Some((_, v)) => (0..3).for_each(|i| v[i] += along[i]),
                    None => push.push((d, along)),
                }
            }
        }
    }
    Some((dofs, linear.then_some(push)))
}

impl Underactuated {
    /// Actuation at every joint DOF of `model` (which needs a floating base, or a root with a
    /// joint to the ground: the base is then that joint's DOFs), the coordinates
    /// `outputs` tracked (DOF names; `None`: every joint DOF, the square solve of eq. 15) with
    /// the diagonal weights `weights` (one per output, positive; `None`: all 1; they matter only
    /// when the outputs outnumber the actuators), gains `C_P = cp` and `C_D = 2 sqrt(cp)`, and
    /// `perturbation` a constant force on the base's origin (ground frame, N).
    ///
    /// Refused: an unknown or repeated name, the rollover DOF, fewer outputs than actuators
    /// (the actuations would not be determined), weights of another count or not positive
    /// and finite, a gain or perturbation not finite, a nonzero perturbation on a ground joint
    /// whose translations are not along fixed directions (one after a rotation or through a
    /// nonlinear function, or a child frame off the root's origin).
    pub fn joints(
        model: &Model,
        outputs: Option<&[String]>,
        weights: Option<&[f64]>,
        cp: f64,
        perturbation: [f64; 3],
    ) -> Result<Underactuated, TrackError> {
        Underactuated::new(model, false, &[], outputs, weights, cp, perturbation)
    }

    /// As [`Underactuated::joints`], with the DOFs `free` neither actuated nor tracked (a
    /// device's bodies'), and with `base_actuated` the base's DOFs actuated too (computed
    /// torque control of the rest, the ground's push the base's actuation:
    /// [`Reactions::None`]). A free DOF named as an output is refused, as is a free DOF
    /// the model lacks or the base's.
    pub fn new(
        model: &Model,
        base_actuated: bool,
        free: &[DofId],
        outputs: Option<&[String]>,
        weights: Option<&[f64]>,
        cp: f64,
        perturbation: [f64; 3],
    ) -> Result<Underactuated, TrackError> {
        let bad = |why: String| Err(TrackError::Controller(why));
        let (base, push) = match &model.floating {
            Some(floating) => {
                let base: Vec<DofId> = floating.dofs().collect();
                let push = (0..3)
                    .map(|i| {
                        let mut a = [0.0; 3];
                        a[i] = 1.0;
                        (floating.first_dof + i, a)
                    })
                    .collect();
                (base, push)
            }
            // An imported model's base is its root's joint to the ground: its DOFs are the
            // base's, whatever they are, and a perturbing force on the root's origin needs
            // its translations along fixed directions.
            None => match ground_joint_base(model) {
                None => return Err(TrackError::NoFloatingBase),
                Some((base, Some(push))) => (base, push),
                Some((base, None)) => {
                    if perturbation != [0.0; 3] {
                        let name = model.ground_joint().map_or("", |j| j.name.as_str());
                        return bad(format!(
                            "a perturbing force needs the base's translations along fixed \
                             directions; the root's joint to the ground `{name}` translates \
                             after a rotation, through a nonlinear function or off the root's \
                             origin"
                        ));
                    }
                    (base, Vec::new())
                }
            },
        };
        let joints = joint_dofs(model);
        if let Some(&d) = free.iter().find(|d| !joints.contains(d)) {
            return bad(format!(
                "DOF {d} cannot be free: only a joint DOF of the model is left to its own \
                 dynamics"
            ));
        }
        let mut actuated: Vec<DofId> = joints.into_iter().filter(|d| !free.contains(d)).collect();
        if actuated.is_empty() {
            return bad("the model has no joint DOFs to actuate".to_string());
        }
        if base_actuated {
            actuated.extend(&base);
            actuated.sort_unstable();
        }
        let dofs: Vec<DofId> = match outputs {
            None => actuated.clone(),
            Some(names) => {
                let mut dofs = Vec::with_capacity(names.len());
                for name in names {
                    let Some(d) = model.dofs.iter().position(|dof| dof.name == *name) else {
                        return bad(format!(
                            "output `{name}`: the model has no DOF of that name"
                        ));
                    };
                    if d == model.rollover.dof {
                        return bad(format!(
                            "output `{name}`: the rollover DOF does not move in the floating \
                             phase"
                        ));
                    }
                    if dofs.contains(&d) {
                        return bad(format!("output `{name}` is listed twice"));
                    }
                    if free.contains(&d) {
                        return bad(format!(
                            "output `{name}` is a device's DOF, left to its own dynamics"
                        ));
                    }
                    dofs.push(d);
                }
                dofs
            }
        };
        if dofs.len() < actuated.len() {
            return bad(format!(
                "{} outputs for {} actuated joint DOFs: give at least as many outputs as \
                 actuators",
                dofs.len(),
                actuated.len()
            ));
        }
        let weights = match weights {
            None => vec![1.0; dofs.len()],
            Some(w) => {
                if w.len() != dofs.len() {
                    return bad(format!("{} weights for {} outputs", w.len(), dofs.len()));
                }
                if let Some(x) = w.iter().find(|x| !(x.is_finite() && **x > 0.0)) {
                    return bad(format!("the weight {x} is not a positive finite number"));
                }
                w.to_vec()
            }
        };
        if !(cp.is_finite() && cp > 0.0) {
            return bad(format!("c_P = {cp} is not a positive finite number"));
        }
        if perturbation.iter().any(|x| !x.is_finite()) {
            return bad(format!("the perturbation {perturbation:?} is not finite"));
        }
        let mut free = free.to_vec();
        free.sort_unstable();
        free.dedup();
        Ok(Underactuated {
            base,
            push,
            actuated,
            free,
            base_actuated,
            outputs: dofs.into_iter().map(TrackedOutput::Coordinate).collect(),
            weights,
            cp,
            cd: 2.0 * cp.sqrt(),
            perturbation,
            reactions: if base_actuated {
                Reactions::None
            } else {
                Reactions::Feet
            },
            kp: 0.0,
        })
    }

    /// The same control with the contact models' reaction components of `loads` loaded
    /// segments as outputs besides (seed 6.3.1 case 3): per segment the normal force, the
    /// tangential force and the sagittal moment, with the weights `weights` (in that order)
    /// and the gain `K_P = kp`. Needs the reactions from the contact models
    /// ([`Reactions::Contact`]); refused otherwise, and for weights or a gain that are not
    /// positive and finite, or no loads.
    pub fn with_reaction_outputs(
        mut self,
        loads: usize,
        weights: [f64; 3],
        kp: f64,
    ) -> Result<Underactuated, TrackError> {
        let bad = |why: String| Err(TrackError::Controller(why));
        if self.reactions != Reactions::Contact {
            return bad(
                "ground-reaction outputs need the reactions from contact models".to_string(),
            );
        }
        if loads == 0 {
            return bad("ground-reaction outputs need loaded segments".to_string());
        }
        if let Some(x) = weights.iter().find(|x| !(x.is_finite() && **x > 0.0)) {
            return bad(format!("the weight {x} is not a positive finite number"));
        }
        if !(kp.is_finite() && kp > 0.0) {
            return bad(format!("K_P = {kp} is not a positive finite number"));
        }
        for load in 0..loads {
            for (component, w) in weights.iter().enumerate() {
                self.outputs
                    .push(TrackedOutput::Reaction { load, component });
                self.weights.push(*w);
            }
        }
        self.kp = kp;
        Ok(self)
    }

    /// `K_P` of the reaction outputs (zero without them).
    pub fn reaction_gain(&self) -> f64 {
        self.kp
    }

    /// The number of loaded segments the reaction outputs name (zero without them).
    pub(crate) fn reaction_loads(&self) -> usize {
        self.outputs
            .iter()
            .filter_map(|o| match o {
                TrackedOutput::Reaction { load, .. } => Some(load + 1),
                TrackedOutput::Coordinate(_) => None,
            })
            .max()
            .unwrap_or(0)
    }

    /// The same control with the reactions applied as `reactions` says (default: at the
    /// feet).
    pub fn with_reactions(mut self, reactions: Reactions) -> Underactuated {
        self.reactions = reactions;
        self
    }

    /// Where the reactions act.
    pub fn reactions(&self) -> Reactions {
        self.reactions
    }

    /// The base's DOFs (a floating base's translations along ground X, Y, Z, then its
    /// rotations; or the DOFs of the root's joint to the ground).
    pub fn base(&self) -> &[DofId] {
        &self.base
    }

    /// The actuated DOFs (the columns of `B`).
    pub fn actuated(&self) -> &[DofId] {
        &self.actuated
    }

    /// The DOFs neither actuated nor tracked (a device's bodies').
    pub fn free(&self) -> &[DofId] {
        &self.free
    }

    /// Whether the base is actuated (the subject fully actuated, the free DOFs not).
    pub fn base_actuated(&self) -> bool {
        self.base_actuated
    }

    pub fn outputs(&self) -> &[TrackedOutput] {
        &self.outputs
    }

    pub fn weights(&self) -> &[f64] {
        &self.weights
    }

    pub fn gains(&self) -> (f64, f64) {
        (self.cp, self.cd)
    }

    pub fn perturbation(&self) -> [f64; 3] {
        self.perturbation
    }

    /// Whether the outputs are as many as the actuators (eq. 15) rather than more (eq. 16).
    pub fn square(&self) -> bool {
        self.outputs.len() == self.actuated.len()
    }

    /// The largest DOF index it names (for the check against a plant's DOFs).
    pub(crate) fn max_dof(&self) -> DofId {
        let outputs = self.outputs.iter().filter_map(|o| match o {
            TrackedOutput::Coordinate(d) => Some(*d),
            TrackedOutput::Reaction { .. } => None,
        });
        self.actuated
            .iter()
            .chain(&self.base)
            .copied()
            .chain(outputs)
            .max()
            .unwrap_or(0)
    }
}

impl fmt::Display for Underactuated {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let what = if self.base_actuated {
            "computed torque control of the subject's DOFs, the base's included"
        } else {
            "underactuated computed torque control"
        };
        let actuators = if self.base_actuated {
            "actuators"
        } else {
            "joint actuators"
        };
        write!(
            f,
            "{what} ({} {actuators}, {} outputs{}, c_P = {}, c_D = {:.4}",
            self.actuated.len(),
            self.outputs.len(),
            if self.square() {
                ", square"
            } else {
                ", weighted least squares"
            },
            self.cp,
            self.cd
        )?;
        if !self.free.is_empty() {
            write!(f, ", {} free DOFs", self.free.len())?;
        }
        if self.kp > 0.0 {
            write!(f, ", K_P = {} on the ground reactions", self.kp)?;
        }
        write!(
            f,
            ", the reactions {}",
            match self.reactions {
                Reactions::Feet => "at the feet",
                Reactions::Base => "on the base",
                Reactions::Contact => "from the contact models",
                Reactions::None => "the base's actuation",
            }
        )?;
        if self.perturbation != [0.0; 3] {
            let [x, y, z] = self.perturbation;
            write!(f, ", perturbing force ({x}, {y}, {z}) N on the base")?;
        }
        write!(f, ")")
    }
}

/// The scratch space of the solve, and the last solve's factors (for the Jacobian).
#[derive(Clone, Debug)]
pub(crate) struct Solver {
    /// `M^-1 B`, row-major `n x m` (`m` actuators).
    cols: Vec<f64>,
    /// `M^-1 (Q_r - C)`.
    drift: Vec<f64>,
    /// The factored square matrix (`P`, or `P^T W P`), `m x m`, its pivots and columns.
    lu: Vec<f64>,
    pivots: Vec<usize>,
    columns: Vec<[bool; 2]>,
    /// `P`, row-major `outputs x m`.
    p: Vec<f64>,
    /// Whether the last factorisation succeeded.
    ok: bool,
    /// Scratch: a column of the model's length, the outputs' right-hand side, `m` values.
    column: Vec<f64>,
    rhs: Vec<f64>,
    u: Vec<f64>,
    /// The reaction outputs' values and tangents (one per loaded segment), and a zero row.
    values: Vec<[f64; 3]>,
    tangents: Vec<[f64; 3]>,
    reference: [Vec<[f64; 3]>; 2],
    along: Vec<Vec<[f64; 3]>>,
    zeros: Vec<f64>,
}

impl Solver {
    pub(crate) fn new(n: usize, c: &Underactuated) -> Solver {
        let (m, k) = (c.actuated.len(), c.outputs.len());
        Solver {
            cols: vec![0.0; n * m],
            drift: vec![0.0; n],
            lu: vec![0.0; m * m],
            pivots: vec![0; m],
            columns: vec![[true; 2]; m],
            p: vec![0.0; k * m],
            ok: false,
            column: vec![0.0; n],
            rhs: vec![0.0; k],
            u: vec![0.0; m],
            values: vec![[0.0; 3]; c.reaction_loads()],
            tangents: vec![[0.0; 3]; c.reaction_loads()],
            reference: std::array::from_fn(|_| vec![[0.0; 3]; c.reaction_loads()]),
            along: vec![vec![[0.0; 3]; c.reaction_loads()]; m],
            zeros: vec![0.0; n],
        }
    }

    /// The external generalised forces `Q_r` of the base variant into `external`: the
    /// reference's inverse-dynamics forces `tau_m` at the base, the perturbation on its
    /// translations.
    pub(crate) fn external(c: &Underactuated, tau_m: &[f64], external: &mut [f64]) {
        external.fill(0.0);
        for &d in &c.base {
            external[d] = tau_m[d];
        }
        Solver::push(c, external);
    }

    /// Adds the perturbation's generalised forces to `external`.
    pub(crate) fn push(c: &Underactuated, external: &mut [f64]) {
        let f = c.perturbation;
        for &(d, a) in &c.push {
            external[d] += a[0] * f[0] + a[1] * f[1] + a[2] * f[2];
        }
    }

    /// The actuations `B u` into `tau` (zero but at the actuated DOFs) at `(q, qd)`, for the
    /// reference `r = [q, qd, qdd]` and the external forces `external`. A singular `P` (or
    /// `P^T W P`) gives NaN actuations, which the integrator reports as a divergence.
    #[allow(clippy::too_many_arguments)]
    pub(crate) fn actuation<P: Plant>(
        &mut self,
        plant: &mut P,
        c: &Underactuated,
        q: &[f64],
        qd: &[f64],
        r: &[Vec<f64>; 3],
        external: &[f64],
        tau: &mut [f64],
    ) {
        let n = q.len();
        let m = c.actuated.len();
        // M^-1 (Q_r - C), leaving the plant's factors of M at q.
        plant.forward(q, qd, external, &[], &mut self.drift);
        for (j, &a) in c.actuated.iter().enumerate() {
            self.column.fill(0.0);
            self.column[a] = 1.0;
            plant.solve_mass(q, &mut self.column);
            for i in 0..n {
                self.cols[i * m + j] = self.column[i];
            }
        }
        let [rq, rqd, rqdd] = r;
        if !self.values.is_empty() {
            // y2 and its rate at the reference, y2 and `J2q qd + J2qd drift` here, and
            // `J2qd (M^-1 B)_j` per actuator: directional derivatives of the contact models.
            let [ref_values, ref_rates] = &mut self.reference;
            plant.contact_reactions(rq, rqd, rqd, rqdd, ref_values, ref_rates);
            plant.contact_reactions(q, qd, qd, &self.drift, &mut self.values, &mut self.tangents);
            let mut scratch = vec![[0.0; 3]; self.values.len()];
            for j in 0..m {
                for i in 0..n {
                    self.column[i] = self.cols[i * m + j];
                }
                plant.contact_reactions(
                    q,
                    qd,
                    &self.zeros,
                    &self.column,
                    &mut scratch,
                    &mut self.along[j],
                );
            }
        }
        for (o, output) in c.outputs.iter().enumerate() {
            match *output {
                TrackedOutput::Coordinate(d) => {
                    self.p[o * m..(o + 1) * m].copy_from_slice(&self.cols[d * m..(d + 1) * m]);
                    let a = rqdd[d] + c.cd * (rqd[d] - qd[d]) + c.cp * (rq[d] - q[d]);
                    self.rhs[o] = a - self.drift[d];
                }
                TrackedOutput::Reaction { load, component } => {
                    for j in 0..m {
                        self.p[o * m + j] = self.along[j][load][component];
                    }
                    let [ref_values, ref_rates] = &self.reference;
                    let rate = ref_rates[load][component]
                        + c.kp * (ref_values[load][component] - self.values[load][component]);
                    self.rhs[o] = rate - self.tangents[load][component];
                }
            }
        }
        self.factor(c);
        self.solve(c);
        tau.fill(0.0);
        for (j, &a) in c.actuated.iter().enumerate() {
            tau[a] = self.u[j];
        }
    }

    /// The accelerations of the last [`Solver::actuation`]: `M^-1 (Q_r - C) + (M^-1 B) u`.
    pub(crate) fn accelerations(&self, c: &Underactuated, qdd: &mut [f64]) {
        let m = c.actuated.len();
        for (i, x) in qdd.iter_mut().enumerate() {
            *x = self.drift[i]
                + (0..m)
                    .map(|j| self.cols[i * m + j] * self.u[j])
                    .sum::<f64>();
        }
    }

    /// Factors `P` (square) or `P^T W P`.
    fn factor(&mut self, c: &Underactuated) {
        let m = c.actuated.len();
        if c.square() {
            self.lu.copy_from_slice(&self.p);
        } else {
            for i in 0..m {
                for j in 0..m {
                    self.lu[i * m + j] = (0..c.outputs.len())
                        .map(|o| self.p[o * m + i] * c.weights[o] * self.p[o * m + j])
                        .sum();
                }
            }
        }
        self.ok = lu_factor(&mut self.lu, &mut self.pivots, m);
        if self.ok {
            off_diagonal(&self.lu, m, &mut self.columns);
        }
    }

    /// `u` from `rhs` (the outputs' commanded accelerations less the drift's) with the
    /// factors: `P^-1 rhs`, or `(P^T W P)^-1 P^T W rhs`.
    fn solve(&mut self, c: &Underactuated) {
        let m = c.actuated.len();
        if !self.ok {
            self.u.fill(f64::NAN);
            return;
        }
        if c.square() {
            self.u.copy_from_slice(&self.rhs);
        } else {
            for j in 0..m {
                self.u[j] = (0..c.outputs.len())
                    .map(|o| self.p[o * m + j] * c.weights[o] * self.rhs[o])
                    .sum();
            }
        }
        lu_solve(&self.lu, &self.pivots, &self.columns, &mut self.u, m);
    }

    /// The closed loop's Jacobians from the plant's at fixed generalised forces (`jq`, `jqd`
    /// hold `d qdd / d x` with `B u + Q_r` held, on entry) and the last
    /// [`Solver::actuation`]'s factors: `d qdd / d x = J0 + M^-1 B du/dx` with
    /// `du/dx = G (d a / d x - D J0)`, `G = P^-1` (square: exact, as `D qdd = a` holds
    /// identically) or `(P^T W P)^-1 P^T W` with `P` held (least squares: the derivatives of `P`
    /// left out, an approximation that leaves the implicit rule's converged step unchanged).
    #[allow(clippy::too_many_arguments)]
    pub(crate) fn jacobian<P: Plant>(
        &mut self,
        plant: &mut P,
        c: &Underactuated,
        q: &[f64],
        qd: &[f64],
        moved: &[DofId],
        jq: &mut [f64],
        jqd: &mut [f64],
    ) {
        let n = self.drift.len();
        let m = c.actuated.len();
        // The actuations stay those of the last solve.
        let actuations = self.u.clone();
        let loads = self.values.len();
        let (mut unit, mut direction) = (vec![0.0; n], vec![0.0; n]);
        let (mut values, mut dy_dq, mut dy_dqd, mut dy_j0) = (
            vec![[0.0; 3]; loads],
            vec![[0.0; 3]; loads],
            vec![[0.0; 3]; loads],
            vec![[0.0; 3]; loads],
        );
        for (wrt, jac) in [(0, &mut *jq), (1, &mut *jqd)] {
            let gain = if wrt == 0 { c.cp } else { c.cd };
            for &j in moved {
                if loads > 0 {
                    // The reaction rows: `y2d = J2q qd + J2qd qdd` held to
                    // `y2d_ref + K_P (y2_ref - y2)`, differentiated to first order (the second
                    // derivatives of the contact left out).
                    unit.fill(0.0);
                    unit[j] = 1.0;
                    for i in 0..n {
                        direction[i] = jac[i * n + j];
                    }
                    let zeros = &self.zeros;
                    plant.contact_reactions(q, qd, &unit, zeros, &mut values, &mut dy_dq);
                    plant.contact_reactions(q, qd, zeros, &unit, &mut values, &mut dy_dqd);
                    plant.contact_reactions(q, qd, zeros, &direction, &mut values, &mut dy_j0);
                }
                for (o, output) in c.outputs.iter().enumerate() {
                    match *output {
                        TrackedOutput::Coordinate(d) => {
                            let own = if d == j { -gain } else { 0.0 };
                            self.rhs[o] = own - jac[d * n + j];
                        }
                        TrackedOutput::Reaction { load, component } => {
                            let k = (load, component);
                            self.rhs[o] = if wrt == 0 {
                                -c.kp * dy_dq[k.0][k.1] - dy_j0[k.0][k.1]
                            } else {
                                -c.kp * dy_dqd[k.0][k.1] - dy_dq[k.0][k.1] - dy_j0[k.0][k.1]
                            };
                        }
                    }
                }
                self.solve(c);
                for i in 0..n {
                    let du: f64 = (0..m).map(|k| self.cols[i * m + k] * self.u[k]).sum();
                    jac[i * n + j] += du;
                }
            }
        }
        self.u = actuations;
    }
}
