//! What a tracking simulation drives: a floating phase's inverse and forward dynamics, with
//! the phase's measured loads on its loaded segments (the feet) or none (then the ground's
//! push appears as the base's generalised forces, as with the pelvis as base body in seed 001's
//! section 4), and the forward dynamics' directional derivative for the implicit integrator's
//! Jacobian.
//!
//! A load is [`LOAD_VALUES`] numbers in the ground frame (force, its point of application,
//! a free torque), as the floating phase's `loads` and the generated floating functions take
//! them. Loads given to the methods are functions of time, not of the state: the derivatives
//! with respect to `q` and `qd` carry how their generalised forces change with the loaded
//! segments' pose, exactly. A plant with contact models ([`InterpretedPlant::with_contact`])
//! also gives the loads as functions of the state ([`Plant::contact_loads`]) and the Jacobian
//! with their own derivatives ([`Plant::contact_jacobian`], seed 001 section 6.3).
//!
//! A plant may carry passive elements (a device's spring-dampers on DOFs,
//! [`InterpretedPlant::with_elements`], and its point-to-point springs between segments,
//! [`InterpretedPlant::with_springs`], the latter as external wrenches on their two segments):
//! their generalised forces `Q_p(q, qd)` act in the forward dynamics at every evaluation
//! beside the given ones, and its derivatives (the tangent, the Jacobians) include theirs
//! exactly. The inverse dynamics stays the rigid bodies'
//! (what the joints carry in all, the elements' share included): a controller that wants the
//! accelerations `a` supplies `inverse(q, qd, a) - Q_p(q, qd)` ([`Plant::passive`]).
//!
//! [`InterpretedPlant`] runs any model with a floating base through the interpreted recursion
//! (f64, and [`Dual`] for the derivatives); generated code implements the same trait in a few
//! lines (see `benches/forward.rs`).

use super::TrackError;
use super::contact::ContactLoads;
use crate::device::springs::add_wrenches;
use crate::device::{JointElements, PointSpring};
use crate::dynamics::crba::DofTree;
use crate::dynamics::forward::{ForwardPlan, ForwardWorkspace, floating_plan, solve_factored};
use crate::dynamics::plan::PhasePlan;
use crate::dynamics::rnea::{
    BodyMotion, LOAD_VALUES, State, Wrench, inverse_dynamics, kinematics, measured_wrenches_into,
};
use crate::dynamics::{Dual, ForwardError, Numbers, Output, Real, Workspace};
use crate::model::{DofId, Model, SegmentId, Value};

/// One load: force (N), point of application (m), free torque (N m), all in the ground frame.
pub type Load = [f64; LOAD_VALUES];

/// A floating phase's dynamics under its measured loads. Slices have the model's DOF count;
/// `loads` is empty (no loads) or holds a load per loaded segment ([`Plant::loads`], in the
/// phase's order); missing ones are taken as zero, extra ones ignored.
pub trait Plant {
    /// The number of DOFs (the model's, the rollover's included).
    fn dofs(&self) -> usize;
    /// The DOFs the forward dynamics move (all but the rollover's).
    fn moved(&self) -> &[DofId];
    /// The number of loaded segments the floating phase takes loads on.
    fn loads(&self) -> usize;
    /// The generalised forces `tau = M qdd + C(q, qd) - Q(q, loads)` (gravity in `C`, `Q` the
    /// loads' generalised forces).
    fn inverse(&mut self, q: &[f64], qd: &[f64], qdd: &[f64], loads: &[Load], tau: &mut [f64]);
    /// The accelerations `qdd = M^-1 (tau + Q_p(q, qd) + Q(q, loads) - C(q, qd))`, `Q_p` the
    /// passive elements' generalised forces ([`Plant::passive`]; none by default).
    fn forward(&mut self, q: &[f64], qd: &[f64], tau: &[f64], loads: &[Load], qdd: &mut [f64]);

    /// The passive elements' generalised forces `Q_p(q, qd)` into `out` (zero without them,
    /// the default).
    fn passive(&mut self, q: &[f64], qd: &[f64], out: &mut [f64]) {
        let _ = (q, qd);
        out.fill(0.0);
    }

    /// `x <- M(q)^-1 x` on the moved DOFs (model order; the rollover's entry ignored and left
    /// 0). By default one forward dynamics at rest, `M^-1 ((x + g - Q_p) + Q_p - g)` with `g`
    /// the generalised forces of gravity at `q` and `Q_p` the passive ones at rest; a plant
    /// that keeps its factors of `M` solves with them.
    fn solve_mass(&mut self, q: &[f64], x: &mut [f64]) {
        let n = q.len();
        let (zeros, mut g, mut out) = (vec![0.0; n], vec![0.0; n], vec![0.0; n]);
        self.inverse(q, &zeros, &zeros, &[], &mut g);
        self.passive(q, &zeros, &mut out);
        for ((gi, xi), pi) in g.iter_mut().zip(x.iter()).zip(&out) {
            *gi += xi - pi;
        }
        self.forward(q, &zeros, &g, &[], &mut out);
        x.copy_from_slice(&out);
    }
    /// Whether the plant has contact models at its loaded segments ([`Plant::contact_loads`]).
    fn has_contact(&self) -> bool {
        false
    }

    /// The loads of the plant's contact models at `(q, qd)` into `loads` (one per loaded
    /// segment): the ground's reactions as functions of the state (seed 001, section 6.3).
    /// Without contact models (the default) all zero.
    fn contact_loads(&mut self, q: &[f64], qd: &[f64], loads: &mut [Load]) {
        let _ = (q, qd);
        loads.fill([0.0; LOAD_VALUES]);
    }

    /// Each loaded segment's contact reaction components at `(q, qd)` (normal and tangential
    /// force, sagittal moment about the segment's origin: [`ContactLoads::reaction`]) into
    /// `values`, and their derivative along `(dq, dqd)` into `tangents`. Without contact
    /// models (the default) all zero.
    fn contact_reactions(
        &mut self,
        q: &[f64],
        qd: &[f64],
        dq: &[f64],
        dqd: &[f64],
        values: &mut [[f64; 3]],
        tangents: &mut [[f64; 3]],
    ) {
        let _ = (q, qd, dq, dqd);
        values.fill([0.0; 3]);
        tangents.fill([0.0; 3]);
    }

    /// As [`Plant::forward_jacobian`] with the loads those of the contact models at `(q, qd)`
    /// ([`Plant::contact_loads`]), their change with the state included. By default the
    /// contact loads held (their own derivatives left out): a plant with contact models
    /// overrides it.
    #[allow(clippy::too_many_arguments)]
    fn contact_jacobian(
        &mut self,
        q: &[f64],
        qd: &[f64],
        tau: &[f64],
        kq: &[f64],
        kqd: &[f64],
        jq: &mut [f64],
        jqd: &mut [f64],
    ) {
        let mut loads = vec![[0.0; LOAD_VALUES]; self.loads()];
        self.contact_loads(q, qd, &mut loads);
        self.forward_jacobian(q, qd, tau, &loads, kq, kqd, jq, jqd);
    }

    /// The forward dynamics' derivative along `(dq, dqd, dtau)` at `(q, qd, tau)` under
    /// `loads` (held: functions of time), into `dqdd` (exact: forward-mode duals through the
    /// recursion), the passive forces' change along `(dq, dqd)` included.
    #[allow(clippy::too_many_arguments)]
    fn forward_tangent(
        &mut self,
        q: &[f64],
        qd: &[f64],
        tau: &[f64],
        loads: &[Load],
        dq: &[f64],
        dqd: &[f64],
        dtau: &[f64],
        dqdd: &mut [f64],
    );

    /// The Jacobians `jq = d qdd / d q`, `jqd = d qdd / d qd` (row-major `n x n`, row: the
    /// acceleration) of `qdd = M^-1 (tau(q, qd) + Q_p(q, qd) + Q(q, loads) - C(q, qd))` at
    /// `(q, qd)` (the passive forces' derivatives included), the
    /// loads held (functions of time; their generalised forces' change with `q` included),
    /// for generalised forces whose own derivatives are diagonal: `d tau_i / d q_i = kq[i]`,
    /// `d tau_i / d qd_i = kqd[i]`. By default a column per [`Plant::forward_tangent`].
    #[allow(clippy::too_many_arguments)]
    fn forward_jacobian(
        &mut self,
        q: &[f64],
        qd: &[f64],
        tau: &[f64],
        loads: &[Load],
        kq: &[f64],
        kqd: &[f64],
        jq: &mut [f64],
        jqd: &mut [f64],
    ) {
        let n = q.len();
        jq.fill(0.0);
        jqd.fill(0.0);
        let moved = self.moved().to_vec();
        let (mut sq, mut sqd, mut stau, mut column) =
            (vec![0.0; n], vec![0.0; n], vec![0.0; n], vec![0.0; n]);
        for (wrt, jac, k) in [(0, &mut *jq, kq), (1, &mut *jqd, kqd)] {
            for &j in &moved {
                sq.fill(0.0);
                sqd.fill(0.0);
                stau.fill(0.0);
                [&mut sq, &mut sqd][wrt][j] = 1.0;
                stau[j] = k[j];
                self.forward_tangent(q, qd, tau, loads, &sq, &sqd, &stau, &mut column);
                for i in 0..n {
                    jac[i * n + j] = column[i];
                }
            }
        }
    }
}

/// The wrenches of `loads` on the segments `loaded` into `external`
/// ([`measured_wrenches_into`]); `false` (and `external` untouched) when there are no loads.
fn load_wrenches<S: Real>(
    loaded: &[SegmentId],
    loads: &[Load],
    value: impl Fn(f64) -> S,
    external: &mut [Wrench<S>],
) -> bool {
    if loads.is_empty() {
        return false;
    }
    measured_wrenches_into(loaded, loads, value, external);
    true
}

/// The floating phase of a model through the interpreted recursion.
#[derive(Clone, Debug)]
pub struct InterpretedPlant {
    model: Model,
    plan: PhasePlan,
    tree: DofTree,
    numbers: Numbers<f64>,
    duals: Numbers<Dual>,
    rnea: Workspace<f64>,
    output: Output<f64>,
    work: ForwardWorkspace<f64>,
    dual_work: ForwardWorkspace<Dual>,
    dual: [Vec<Dual>; 4],
    /// The accelerations the Jacobian is taken at.
    accelerations: Vec<f64>,
    /// The coordinates the factors of `M` in `work` are of, if any.
    factored: Option<Vec<f64>>,
    /// The loads' wrenches per segment, in f64 and as constant duals.
    external: Vec<Wrench<f64>>,
    dual_external: Vec<Wrench<Dual>>,
    /// The loaded segments' contact models, if any.
    contact: Option<ContactLoads>,
    /// The passive elements (empty without a device), and scratch rows for their forces and
    /// their derivatives: the given forces with theirs, and the diagonal gains with theirs.
    elements: JointElements,
    with_passive: Vec<f64>,
    passive_kq: Vec<f64>,
    passive_kqd: Vec<f64>,
    /// The point-to-point springs (empty without a device's), the held loads' wrenches as
    /// constant duals (for the Jacobian's columns), and rows of zeros.
    springs: Vec<PointSpring>,
    dual_held: Vec<Wrench<Dual>>,
    zeros: Vec<f64>,
    dual_zeros: Vec<Dual>,
}

impl InterpretedPlant {
    /// The model's first floating phase; the model needs a floating base, or a root with a
    /// (general) joint to the ground, and a floating phase.
    pub fn new(model: &Model) -> Result<InterpretedPlant, TrackError> {
        let (_, plan, tree) = floating_plan(model).map_err(|e| match e {
            ForwardError::NoFloatingPhase => TrackError::NoFloatingBase,
        })?;
        let n = model.dofs.len();
        Ok(InterpretedPlant {
            numbers: Numbers::new(model, |v: Value| v.nominal(model)),
            duals: Numbers::new(model, |v: Value| Dual::constant(v.nominal(model))),
            rnea: Workspace::new(model),
            output: Output::new(model),
            work: ForwardWorkspace::new(model, &tree),
            dual_work: ForwardWorkspace::new(model, &tree),
            dual: std::array::from_fn(|_| vec![Dual::default(); n]),
            accelerations: vec![0.0; n],
            factored: None,
            external: vec![Wrench::zero(); model.segments.len()],
            dual_external: vec![Wrench::zero(); model.segments.len()],
            contact: None,
            elements: JointElements::default(),
            with_passive: vec![0.0; n],
            passive_kq: vec![0.0; n],
            passive_kqd: vec![0.0; n],
            springs: Vec::new(),
            dual_held: vec![Wrench::zero(); model.segments.len()],
            zeros: vec![0.0; n],
            dual_zeros: vec![Dual::constant(0.0); n],
            model: model.clone(),
            plan,
            tree,
        })
    }

    pub fn model(&self) -> &Model {
        &self.model
    }

    /// The same plant with contact models at its loaded segments (one per load, in the
    /// floating phase's order): [`Plant::contact_loads`] evaluates them.
    pub fn with_contact(mut self, contact: ContactLoads) -> Result<InterpretedPlant, TrackError> {
        if contact.feet().len() != self.plan.loaded.len() {
            return Err(TrackError::Model(format!(
                "{} contact models for the floating phase's {} loaded segments",
                contact.feet().len(),
                self.plan.loaded.len()
            )));
        }
        self.contact = Some(contact);
        Ok(self)
    }

    pub fn contact(&self) -> Option<&ContactLoads> {
        self.contact.as_ref()
    }

    /// The same plant with passive elements on its DOFs (a device's spring-dampers,
    /// [`crate::device`]): their generalised forces join the forward dynamics'. Refused for a
    /// DOF the forward dynamics does not move (the rollover's) or that the model lacks.
    pub fn with_elements(
        mut self,
        elements: JointElements,
    ) -> Result<InterpretedPlant, TrackError> {
        let n = self.model.dofs.len();
        if let Some(e) = elements
            .elements
            .iter()
            .find(|e| e.dof >= n || !self.tree.order.contains(&e.dof))
        {
            return Err(TrackError::Model(format!(
                "a passive element on DOF {} of {n}, which the forward dynamics does not move",
                e.dof
            )));
        }
        self.elements = elements;
        Ok(self)
    }

    /// The passive elements (empty without a device).
    pub fn elements(&self) -> &JointElements {
        &self.elements
    }

    /// The same plant with point-to-point spring-dampers between its segments (a device's,
    /// [`crate::device::springs`]): their wrenches join the forward dynamics'. Refused for a
    /// segment the model lacks.
    pub fn with_springs(
        mut self,
        springs: Vec<PointSpring>,
    ) -> Result<InterpretedPlant, TrackError> {
        let segments = self.model.segments.len();
        if let Some(s) = springs
            .iter()
            .find(|s| s.between.iter().any(|&b| b >= segments))
        {
            return Err(TrackError::Model(format!(
                "the spring `{}` joins a segment the model (of {segments}) lacks",
                s.name
            )));
        }
        self.springs = springs;
        Ok(self)
    }

    /// The point-to-point springs (empty without a device's).
    pub fn springs(&self) -> &[PointSpring] {
        &self.springs
    }

    /// The springs' wrenches at `(q, qd)` added to `self.external` (the kinematics in
    /// `self.rnea`; `zeros` a row of zeros).
    fn add_spring_wrenches(&mut self, q: &[f64], qd: &[f64], zeros: &[f64]) {
        let st = State {
            q,
            qd,
            qdd: zeros,
            sta: 0.0,
            external: None,
        };
        kinematics(&self.model, &self.numbers, &self.plan, &st, &mut self.rnea);
        add_wrenches(&self.springs, &self.rnea.motion, &mut self.external);
    }

    /// The springs' generalised forces at `(q, qd)` added to `out`: the inverse dynamics at
    /// rest without their wrenches less that with them.
    fn add_spring_forces(&mut self, q: &[f64], qd: &[f64], out: &mut [f64]) {
        if self.springs.is_empty() {
            return;
        }
        let zeros = std::mem::take(&mut self.zeros);
        self.rigid_inverse(q, qd, &zeros, false);
        for (o, w) in out.iter_mut().zip(&self.output.tau) {
            *o += w;
        }
        self.external.fill(Wrench::zero());
        self.add_spring_wrenches(q, qd, &zeros);
        self.rigid_inverse(q, qd, &zeros, true);
        for (o, w) in out.iter_mut().zip(&self.output.tau) {
            *o -= w;
        }
        self.zeros = zeros;
    }

    /// The rigid bodies' inverse dynamics at `(q, qd, qdd)` into `self.output`, under the
    /// wrenches in `self.external` when `external`.
    fn rigid_inverse(&mut self, q: &[f64], qd: &[f64], qdd: &[f64], external: bool) {
        let st = State {
            q,
            qd,
            qdd,
            sta: 0.0,
            external: external.then_some(&self.external[..]),
        };
        inverse_dynamics(
            &self.model,
            &self.numbers,
            &self.plan,
            &st,
            &mut self.rnea,
            &mut self.output,
        );
    }

    /// The diagonal gains `kq`, `kqd` plus the passive forces' derivatives at `(q, qd)` into
    /// `self.passive_kq`, `self.passive_kqd` (the forces themselves left in
    /// `self.with_passive`).
    fn passive_gains(&mut self, q: &[f64], qd: &[f64], kq: &[f64], kqd: &[f64]) {
        self.passive_kq.copy_from_slice(kq);
        self.passive_kqd.copy_from_slice(kqd);
        self.elements.forces_and_derivatives(
            q,
            qd,
            &mut self.with_passive,
            &mut self.passive_kq,
            &mut self.passive_kqd,
        );
    }

    /// The loaded segments' motions at `(q, qd)` (the accelerations zero), in the floating
    /// phase's order.
    pub fn loaded_motions(&mut self, q: &[f64], qd: &[f64]) -> Vec<BodyMotion<f64>> {
        let zeros = vec![0.0; q.len()];
        let st = State {
            q,
            qd,
            qdd: &zeros,
            sta: 0.0,
            external: None,
        };
        kinematics(&self.model, &self.numbers, &self.plan, &st, &mut self.rnea);
        self.plan
            .loaded
            .iter()
            .map(|&b| self.rnea.motion[b])
            .collect()
    }

    /// The Jacobians of [`Plant::forward_jacobian`], the loads `loads` held or (`contact`)
    /// those of the contact models, differentiated with the state.
    #[allow(clippy::too_many_arguments)]
    fn jacobian_with(
        &mut self,
        q: &[f64],
        qd: &[f64],
        tau: &[f64],
        loads: &[Load],
        contact: bool,
        kq: &[f64],
        kqd: &[f64],
        jq: &mut [f64],
        jqd: &mut [f64],
    ) {
        let n = q.len();
        let mut f = std::mem::take(&mut self.accelerations);
        // Leaves M's factors in the workspace (the passive forces included).
        self.forward(q, qd, tau, loads, &mut f);
        // The passive forces' own derivatives join the given forces'.
        self.passive_gains(q, qd, kq, kqd);
        let (kq, kqd) = (
            std::mem::take(&mut self.passive_kq),
            std::mem::take(&mut self.passive_kqd),
        );
        let held = load_wrenches(
            &self.plan.loaded,
            loads,
            Dual::constant,
            &mut self.dual_held,
        );
        let springs = !self.springs.is_empty();
        let contact = if contact { self.contact.as_ref() } else { None };
        let loaded = held || springs || contact.is_some();
        if !held {
            self.dual_held.fill(Wrench::zero());
        }
        let mut dual_loads = vec![[Dual::default(); LOAD_VALUES]; self.plan.loaded.len()];
        let [xq, xqd, xqdd, _] = &mut self.dual;
        for i in 0..n {
            xq[i] = Dual::constant(q[i]);
            xqd[i] = Dual::constant(qd[i]);
            xqdd[i] = Dual::constant(f[i]);
        }
        jq.fill(0.0);
        jqd.fill(0.0);
        let k = self.tree.len();
        for (wrt, jac, gain) in [(0, &mut *jq, &kq), (1, &mut *jqd, &kqd)] {
            for c in 0..k {
                let j = self.tree.order[c];
                if wrt == 0 {
                    xq[j].1 = 1.0;
                } else {
                    xqd[j].1 = 1.0;
                }
                if contact.is_some() || springs {
                    // The contact loads and the springs on duals: their change along the
                    // column's direction.
                    let st = State {
                        q: xq,
                        qd: xqd,
                        qdd: xqdd,
                        sta: Dual::constant(0.0),
                        external: None,
                    };
                    let ws = &mut self.dual_work.rnea;
                    kinematics(&self.model, &self.duals, &self.plan, &st, ws);
                    match contact {
                        Some(contact) => {
                            contact.loads_into(&self.plan.loaded, &ws.motion, &mut dual_loads);
                            measured_wrenches_into(
                                &self.plan.loaded,
                                &dual_loads,
                                |x| x,
                                &mut self.dual_external,
                            );
                        }
                        None => self.dual_external.copy_from_slice(&self.dual_held),
                    }
                    add_wrenches(&self.springs, &ws.motion, &mut self.dual_external);
                } else if held {
                    self.dual_external.copy_from_slice(&self.dual_held);
                }
                let st = State {
                    q: xq,
                    qd: xqd,
                    qdd: xqdd,
                    sta: Dual::constant(0.0),
                    external: loaded.then_some(&self.dual_external[..]),
                };
                inverse_dynamics(
                    &self.model,
                    &self.duals,
                    &self.plan,
                    &st,
                    &mut self.dual_work.rnea,
                    &mut self.dual_work.output,
                );
                xq[j].1 = 0.0;
                xqd[j].1 = 0.0;
                for (i, &d) in self.tree.order.iter().enumerate() {
                    let own = if d == j { gain[j] } else { 0.0 };
                    self.work.x[i] = own - self.dual_work.output.tau[d].1;
                }
                solve_factored(&self.tree, &mut self.work);
                for (i, &d) in self.tree.order.iter().enumerate() {
                    jac[d * n + j] = self.work.x[i];
                }
            }
        }
        self.accelerations = f;
        (self.passive_kq, self.passive_kqd) = (kq, kqd);
    }
}

impl Plant for InterpretedPlant {
    fn dofs(&self) -> usize {
        self.model.dofs.len()
    }

    fn moved(&self) -> &[DofId] {
        &self.tree.order
    }

    fn loads(&self) -> usize {
        self.plan.loaded.len()
    }

    fn inverse(&mut self, q: &[f64], qd: &[f64], qdd: &[f64], loads: &[Load], tau: &mut [f64]) {
        let loaded = load_wrenches(&self.plan.loaded, loads, |x| x, &mut self.external);
        self.rigid_inverse(q, qd, qdd, loaded);
        tau.copy_from_slice(&self.output.tau);
    }

    fn forward(&mut self, q: &[f64], qd: &[f64], tau: &[f64], loads: &[Load], qdd: &mut [f64]) {
        let mut loaded = load_wrenches(&self.plan.loaded, loads, |x| x, &mut self.external);
        if !self.springs.is_empty() {
            if !loaded {
                self.external.fill(Wrench::zero());
                loaded = true;
            }
            let zeros = std::mem::take(&mut self.zeros);
            self.add_spring_wrenches(q, qd, &zeros);
            self.zeros = zeros;
        }
        let tau = if self.elements.is_empty() {
            tau
        } else {
            self.elements.forces(q, qd, &mut self.with_passive);
            for (o, t) in self.with_passive.iter_mut().zip(tau) {
                *o += t;
            }
            &self.with_passive[..]
        };
        let plan = ForwardPlan {
            model: &self.model,
            nums: &self.numbers,
            plan: &self.plan,
            tree: &self.tree,
        };
        let external = loaded.then_some(&self.external[..]);
        plan.forward_dynamics(q, qd, tau, external, &mut self.work, qdd);
        match &mut self.factored {
            Some(at) => at.copy_from_slice(q),
            None => self.factored = Some(q.to_vec()),
        }
    }

    fn passive(&mut self, q: &[f64], qd: &[f64], out: &mut [f64]) {
        self.elements.forces(q, qd, out);
        self.add_spring_forces(q, qd, out);
    }

    /// With the factors of the last forward dynamics when it was at `q` (else one at rest
    /// first).
    fn solve_mass(&mut self, q: &[f64], x: &mut [f64]) {
        if self.factored.as_deref() != Some(q) {
            let n = q.len();
            let (zeros, mut out) = (vec![0.0; n], vec![0.0; n]);
            self.forward(q, &zeros, &zeros, &[], &mut out);
        }
        for (i, &d) in self.tree.order.iter().enumerate() {
            self.work.x[i] = x[d];
        }
        solve_factored(&self.tree, &mut self.work);
        x.fill(0.0);
        for (i, &d) in self.tree.order.iter().enumerate() {
            x[d] = self.work.x[i];
        }
    }

    fn forward_tangent(
        &mut self,
        q: &[f64],
        qd: &[f64],
        tau: &[f64],
        loads: &[Load],
        dq: &[f64],
        dqd: &[f64],
        dtau: &[f64],
        dqdd: &mut [f64],
    ) {
        let mut loaded = load_wrenches(
            &self.plan.loaded,
            loads,
            Dual::constant,
            &mut self.dual_external,
        );
        // The passive forces and their change along (dq, dqd) join tau's.
        let n = q.len();
        self.passive_kq[..n].fill(0.0);
        self.passive_kqd[..n].fill(0.0);
        self.elements.forces_and_derivatives(
            q,
            qd,
            &mut self.with_passive,
            &mut self.passive_kq,
            &mut self.passive_kqd,
        );
        let [xq, xqd, xtau, out] = &mut self.dual;
        for i in 0..n {
            xq[i] = Dual(q[i], dq[i]);
            xqd[i] = Dual(qd[i], dqd[i]);
            let dp = self.passive_kq[i] * dq[i] + self.passive_kqd[i] * dqd[i];
            xtau[i] = Dual(tau[i] + self.with_passive[i], dtau[i] + dp);
        }
        if !self.springs.is_empty() {
            if !loaded {
                self.dual_external.fill(Wrench::zero());
                loaded = true;
            }
            let st = State {
                q: xq,
                qd: xqd,
                qdd: &self.dual_zeros,
                sta: Dual::constant(0.0),
                external: None,
            };
            let ws = &mut self.dual_work.rnea;
            kinematics(&self.model, &self.duals, &self.plan, &st, ws);
            add_wrenches(&self.springs, &ws.motion, &mut self.dual_external);
        }
        let plan = ForwardPlan {
            model: &self.model,
            nums: &self.duals,
            plan: &self.plan,
            tree: &self.tree,
        };
        let external = loaded.then_some(&self.dual_external[..]);
        plan.forward_dynamics(xq, xqd, xtau, external, &mut self.dual_work, out);
        for (d, x) in dqdd.iter_mut().zip(out.iter()) {
            *d = x.1;
        }
    }

    /// `d qdd / d x = M^-1 (d tau / d x - d ID(q, qd, qdd) / d x)` with `qdd` held: one dual
    /// inverse dynamics and one solve with the factors of `M` per column, instead of the
    /// forward dynamics (mass matrix and factorisation) on duals.
    fn forward_jacobian(
        &mut self,
        q: &[f64],
        qd: &[f64],
        tau: &[f64],
        loads: &[Load],
        kq: &[f64],
        kqd: &[f64],
        jq: &mut [f64],
        jqd: &mut [f64],
    ) {
        self.jacobian_with(q, qd, tau, loads, false, kq, kqd, jq, jqd);
    }

    fn has_contact(&self) -> bool {
        self.contact.is_some()
    }

    /// From the kinematics at `(q, qd)` and the contact models; zero without them.
    fn contact_loads(&mut self, q: &[f64], qd: &[f64], loads: &mut [Load]) {
        loads.fill([0.0; LOAD_VALUES]);
        if self.contact.is_none() {
            return;
        }
        let motion = self.loaded_motions(q, qd);
        if let Some(contact) = &self.contact {
            for (i, (m, load)) in motion.iter().zip(loads.iter_mut()).enumerate() {
                *load = contact.load(i, m);
            }
        }
    }

    /// One dual kinematics along `(dq, dqd)` and the contact models on its duals.
    fn contact_reactions(
        &mut self,
        q: &[f64],
        qd: &[f64],
        dq: &[f64],
        dqd: &[f64],
        values: &mut [[f64; 3]],
        tangents: &mut [[f64; 3]],
    ) {
        values.fill([0.0; 3]);
        tangents.fill([0.0; 3]);
        let Some(contact) = &self.contact else {
            return;
        };
        let [xq, xqd, xqdd, _] = &mut self.dual;
        for i in 0..q.len() {
            xq[i] = Dual(q[i], dq[i]);
            xqd[i] = Dual(qd[i], dqd[i]);
            xqdd[i] = Dual::constant(0.0);
        }
        let st = State {
            q: xq,
            qd: xqd,
            qdd: xqdd,
            sta: Dual::constant(0.0),
            external: None,
        };
        let ws = &mut self.dual_work.rnea;
        kinematics(&self.model, &self.duals, &self.plan, &st, ws);
        for (i, &b) in self.plan.loaded.iter().enumerate().take(values.len()) {
            let r = contact.reaction(i, &ws.motion[b]);
            values[i] = r.map(|x| x.0);
            tangents[i] = r.map(|x| x.1);
        }
    }

    /// Each column's dual inverse dynamics under the contact loads evaluated on the same
    /// duals (the kinematics once more, then the contact models): exact, the contact force's
    /// change with the feet's pose and velocity included.
    fn contact_jacobian(
        &mut self,
        q: &[f64],
        qd: &[f64],
        tau: &[f64],
        kq: &[f64],
        kqd: &[f64],
        jq: &mut [f64],
        jqd: &mut [f64],
    ) {
        let mut loads = vec![[0.0; LOAD_VALUES]; self.plan.loaded.len()];
        self.contact_loads(q, qd, &mut loads);
        let contact = self.contact.is_some();
        self.jacobian_with(q, qd, tau, &loads, contact, kq, kqd, jq, jqd);
    }
}
