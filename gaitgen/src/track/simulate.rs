//! A tracking simulation: the plant's forward dynamics driven by a controller that follows a
//! reference motion, integrated at a fixed step, with the errors in the form of seed 001's
//! Table 4.

use std::fmt;

use super::controller::Controller;
use super::plant::{Load, Plant};
use super::reference::ReferenceMotion;
use super::underactuated::{Reactions, Solver};
use crate::integrate::{IntegrateError, Integrator, Method, System};
use crate::model::{DofOwner, Model};

/// How a simulation runs.
#[derive(Clone, Debug, PartialEq)]
pub struct TrackOptions {
    pub method: Method,
    /// The fixed step (s).
    pub step: f64,
    /// Seconds simulated from the reference's start (at most its span).
    pub duration: f64,
    /// The simulation has lost the reference when a base translation is this far from it (m)
    /// ...
    pub lost_translation: f64,
    /// ... or an angle this far (rad).
    pub lost_angle: f64,
}

impl TrackOptions {
    /// The steps a run along `reference` takes: its duration, at most the reference's span,
    /// in whole steps.
    pub fn steps(&self, reference: &ReferenceMotion) -> usize {
        let span = reference.end() - reference.start();
        ((self.duration.min(span) / self.step) + 1e-9).floor() as usize
    }

    /// The trapezoidal rule at `step` over the whole reference; lost at 0.1 m or 0.5 rad.
    pub fn new(reference: &ReferenceMotion, step: f64) -> TrackOptions {
        TrackOptions {
            method: Method::Trapezoidal,
            step,
            duration: reference.end() - reference.start(),
            lost_translation: 0.1,
            lost_angle: 0.5,
        }
    }
}

/// How a simulation ended early.
#[derive(Clone, Debug, PartialEq)]
pub enum Failure {
    /// The state left the finite numbers, or the implicit rule did not converge, in the step
    /// from `time`.
    Diverged { time: f64 },
    /// DOF `dof` (named `name`) was `error` from the reference at `time`.
    Lost {
        time: f64,
        dof: usize,
        name: String,
        error: f64,
    },
}

impl Failure {
    pub fn time(&self) -> f64 {
        match self {
            Failure::Diverged { time } | Failure::Lost { time, .. } => *time,
        }
    }
}

impl fmt::Display for Failure {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Failure::Diverged { time } => write!(f, "failed at t = {time:.3} s (diverged)"),
            Failure::Lost {
                time, name, error, ..
            } => write!(
                f,
                "failed at t = {time:.3} s (lost the reference: {name} off by {error:.3})"
            ),
        }
    }
}

/// Root-mean-square errors against the reference over the simulated samples, grouped as the
/// seed's Table 4: the base's translations (m), every angle (rad), the base's generalised
/// forces along its translations (the ground reaction's force, N) and about its rotations
/// (its moment, Nm), and the joint torques (Nm).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct TrackErrors {
    pub translation: f64,
    pub angle: f64,
    pub force: f64,
    pub moment: f64,
    pub torque: f64,
}

impl TrackErrors {
    pub const HEADERS: [&'static str; 5] = [
        "trans. coord. (m)",
        "ang. coord. (rad)",
        "react. forces (N)",
        "react. mom. (Nm)",
        "drive torq. (Nm)",
    ];

    pub fn values(&self) -> [f64; 5] {
        [
            self.translation,
            self.angle,
            self.force,
            self.moment,
            self.torque,
        ]
    }
}

/// The groups of [`TrackErrors`] a DOF belongs to: (coordinate group, force group), `None`
/// for the rollover DOF. Coordinates: 0 translation, 1 angle; forces: 0 force, 1 moment, 2
/// torque. A model without a `[floating_base]` whose root has a (general) joint to the ground
/// (an imported model) has that joint as its base: its translations and rotations group as
/// the floating base's. A general joint's translational DOF elsewhere is a translation whose
/// force counts with the drive torques.
fn groups(model: &Model, d: usize) -> Option<(usize, usize)> {
    match model.dofs[d].owner {
        DofOwner::Rollover => None,
        DofOwner::Floating { index } if index < 3 => Some((0, 0)),
        DofOwner::Floating { .. } => Some((1, 1)),
        DofOwner::Joint { segment, .. }
            if model.floating.is_none() && model.segments[segment].parent.is_none() =>
        {
            Some(if model.is_translational(d) {
                (0, 0)
            } else {
                (1, 1)
            })
        }
        DofOwner::Joint { .. } if model.is_translational(d) => Some((0, 2)),
        DofOwner::Joint { .. } => Some((1, 2)),
    }
}

/// A simulation's record: a row of every DOF per sample (the start included).
#[derive(Clone, Debug, PartialEq)]
pub struct TrackRun {
    pub times: Vec<f64>,
    pub q: Vec<f64>,
    pub qd: Vec<f64>,
    pub q_ref: Vec<f64>,
    /// The controller's generalised forces `Q_u` (underactuated: `B u`, zero at the base),
    /// and the reference's `Q_m`.
    pub tau: Vec<f64>,
    pub tau_ref: Vec<f64>,
    /// The external loads' generalised forces the plant is driven with besides the
    /// controller's (underactuated: the reference's ground reactions, at the feet or at the
    /// base, and the perturbation; zero with full actuation). The errors in forces are of
    /// `tau + external + device` against `tau_ref`.
    pub external: Vec<f64>,
    /// The plant's passive elements' generalised forces (a device's spring-dampers,
    /// [`Plant::passive`]; zero without them).
    pub device: Vec<f64>,
    pub errors: TrackErrors,
    pub failure: Option<Failure>,
}

impl TrackRun {
    /// Keeps the first `rows` samples of every recorded series (`n` values a sample).
    fn truncate(&mut self, rows: usize, n: usize) {
        self.times.truncate(rows);
        for values in [
            &mut self.q,
            &mut self.qd,
            &mut self.q_ref,
            &mut self.tau,
            &mut self.tau_ref,
            &mut self.external,
            &mut self.device,
        ] {
            values.truncate(rows * n);
        }
    }
}

/// The closed loop: plant, controller and reference, as a second-order system. The reference
/// and a PD controller's gains have the plant's DOFs ([`track`] checks it).
pub struct Tracking<'a, P: Plant> {
    plant: &'a mut P,
    reference: &'a ReferenceMotion,
    controller: &'a Controller,
    r: [Vec<f64>; 3],
    tau_m: Vec<f64>,
    tau_u: Vec<f64>,
    /// The external generalised forces, and `tau_u` plus them (what the plant is given).
    external: Vec<f64>,
    applied: Vec<f64>,
    /// The plant's passive forces at the state, and along the reference (what feedforward
    /// leaves to them).
    device: Vec<f64>,
    device_ref: Vec<f64>,
    /// The reference's reactions at the feet as the plant's loads, and the time they are of.
    loads: Vec<Load>,
    loads_at: Option<f64>,
    /// Zeros (the state at rest), a scratch row, and the generalised forces held with the
    /// loads for the Jacobian (`tau_u` and the perturbation's).
    rest: Vec<f64>,
    scratch: Vec<f64>,
    held: Vec<f64>,
    a: Vec<f64>,
    /// The underactuated controller's solver.
    solver: Option<Solver>,
    /// The controller's own derivatives, for the Jacobian.
    seed: [Vec<f64>; 2],
    /// The times `r` and `tau_m` hold (an implicit step evaluates one time several times).
    r_at: Option<f64>,
    tau_m_at: Option<f64>,
}

impl<'a, P: Plant> Tracking<'a, P> {
    pub fn new(
        plant: &'a mut P,
        reference: &'a ReferenceMotion,
        controller: &'a Controller,
    ) -> Tracking<'a, P> {
        let (n, loads) = (plant.dofs(), plant.loads());
        let zeros = || vec![0.0; n];
        Tracking {
            plant,
            reference,
            controller,
            r: [zeros(), zeros(), zeros()],
            tau_m: zeros(),
            tau_u: zeros(),
            external: zeros(),
            applied: zeros(),
            device: zeros(),
            device_ref: zeros(),
            loads: vec![[0.0; 9]; loads],
            loads_at: None,
            rest: zeros(),
            scratch: zeros(),
            held: zeros(),
            a: zeros(),
            solver: match controller {
                Controller::Underactuated(c) => Some(Solver::new(n, c)),
                _ => None,
            },
            seed: [zeros(), zeros()],
            r_at: None,
            tau_m_at: None,
        }
    }

    /// The reference at `t` into `self.r`.
    fn motion_at(&mut self, t: f64) {
        if self.r_at != Some(t) {
            let [q, qd, qdd] = &mut self.r;
            self.reference.at(t, q, qd, qdd);
            self.r_at = Some(t);
        }
    }

    /// The controller's generalised forces at `(t, q, qd)` and the external ones the plant is
    /// driven with besides (underactuated: the reference's ground reactions' generalised
    /// forces, at the feet or at the base, and the perturbation's; zero with full actuation).
    pub fn forces(&mut self, t: f64, q: &[f64], qd: &[f64]) -> (&[f64], &[f64]) {
        self.actuation(t, q, qd);
        (&self.tau_u, &self.external)
    }

    /// The plant's passive generalised forces at `(q, qd)` (a device's; zero without one).
    pub fn device_forces(&mut self, t: f64, q: &[f64], qd: &[f64]) -> &[f64] {
        self.actuation(t, q, qd);
        &self.device
    }

    /// The reference at `t` into `self.r`, its inverse dynamics `Q_m` into `self.tau_m` and
    /// the plant's passive forces along it into `self.device_ref`.
    fn reference_at(&mut self, t: f64) {
        self.motion_at(t);
        if self.tau_m_at != Some(t) {
            let [q, qd, qdd] = &self.r;
            self.plant.inverse(q, qd, qdd, &[], &mut self.tau_m);
            self.plant.passive(q, qd, &mut self.device_ref);
            self.tau_m_at = Some(t);
        }
    }

    /// The controller's `Q_u` at `(t, q, qd)` into `self.tau_u`, the external forces into
    /// `self.external`, their sum into `self.applied` (and, but for computed torque control,
    /// `Q_m` into `self.tau_m`).
    fn actuation(&mut self, t: f64, q: &[f64], qd: &[f64]) {
        self.controller_forces(t, q, qd);
        // Computed torque control has them already.
        if !matches!(self.controller, Controller::ComputedTorque { .. }) {
            self.plant.passive(q, qd, &mut self.device);
        }
        for i in 0..q.len() {
            self.applied[i] = self.tau_u[i] + self.external[i];
        }
    }

    fn controller_forces(&mut self, t: f64, q: &[f64], qd: &[f64]) {
        match self.controller {
            // Feedforward leaves to the passive elements what they give along the reference.
            Controller::Feedforward => {
                self.reference_at(t);
                for i in 0..q.len() {
                    self.tau_u[i] = self.tau_m[i] - self.device_ref[i];
                }
            }
            Controller::Pd { kp, kd } => {
                self.reference_at(t);
                let [rq, rqd, _] = &self.r;
                for i in 0..q.len() {
                    self.tau_u[i] = self.tau_m[i] - self.device_ref[i]
                        + kd[i] * (rqd[i] - qd[i])
                        + kp[i] * (rq[i] - q[i]);
                }
            }
            // The inverse dynamics at the commanded accelerations less the passive forces at
            // the state: `M^-1 (ID(a) - Q_p + Q_p - C) = a` still.
            Controller::ComputedTorque { cp, cd } => {
                self.motion_at(t);
                let [rq, rqd, rqdd] = &self.r;
                for i in 0..q.len() {
                    self.a[i] = rqdd[i] + cd * (rqd[i] - qd[i]) + cp * (rq[i] - q[i]);
                }
                self.plant.inverse(q, qd, &self.a, &[], &mut self.tau_u);
                self.plant.passive(q, qd, &mut self.device);
                for (u, p) in self.tau_u.iter_mut().zip(&self.device) {
                    *u -= p;
                }
            }
            Controller::Underactuated(c) => {
                self.reference_at(t);
                match c.reactions() {
                    Reactions::Base => Solver::external(c, &self.tau_m, &mut self.external),
                    Reactions::None => {
                        self.external.fill(0.0);
                        Solver::push(c, &mut self.external);
                    }
                    reactions @ (Reactions::Feet | Reactions::Contact) => {
                        if reactions == Reactions::Contact {
                            // Functions of the state: evaluated afresh.
                            self.plant.contact_loads(q, qd, &mut self.loads);
                            self.loads_at = None;
                        } else if self.loads_at != Some(t) {
                            self.reference.loads_at(t, &mut self.loads);
                            self.loads_at = Some(t);
                        }
                        // The loads' generalised forces at q: the inverse dynamics at rest
                        // without them less that with them.
                        let (rest, scratch) = (&self.rest, &mut self.scratch);
                        self.plant.inverse(q, rest, rest, &[], scratch);
                        let external = &mut self.external;
                        self.plant.inverse(q, rest, rest, &self.loads, external);
                        for (e, s) in external.iter_mut().zip(scratch.iter()) {
                            *e = s - *e;
                        }
                        Solver::push(c, external);
                    }
                }
                if let Some(solver) = &mut self.solver {
                    solver.actuation(
                        self.plant,
                        c,
                        q,
                        qd,
                        &self.r,
                        &self.external,
                        &mut self.tau_u,
                    );
                }
            }
        }
    }
}

impl<P: Plant> System for Tracking<'_, P> {
    fn dofs(&self) -> usize {
        self.plant.dofs()
    }

    /// The plant's forward dynamics under the controller's and the external forces; for the
    /// underactuated control from the solve's own parts, `M^-1 (Q_r - C) + (M^-1 B) u` (the
    /// same forward dynamics, without a second mass matrix).
    fn acceleration(&mut self, t: f64, q: &[f64], qd: &[f64], qdd: &mut [f64]) {
        self.actuation(t, q, qd);
        match (self.controller, &self.solver) {
            (Controller::Underactuated(c), Some(solver)) => solver.accelerations(c, qdd),
            _ => self.plant.forward(q, qd, &self.applied, &[], qdd),
        }
    }

    /// Computed torque control: the closed loop's accelerations are the commanded ones
    /// identically (`M^-1 (M a + C - C) = a` on the moved DOFs), so the Jacobians are `-C_P`
    /// and `-C_D` exactly. Otherwise the plant's forward-dynamics Jacobian with the
    /// controller's own derivatives (`-K_P`, `-K_D` for PD, none for feedforward); for the
    /// underactuated control, that at fixed forces corrected for the actuations' change
    /// (exact for the square solve, see [`super::underactuated`]), the reactions at the feet
    /// held as loads (functions of time) so that their generalised forces' change with the
    /// state is in it.
    fn jacobian(&mut self, t: f64, q: &[f64], qd: &[f64], dq: &mut [f64], dqd: &mut [f64]) {
        let n = q.len();
        dq.fill(0.0);
        dqd.fill(0.0);
        if let Controller::ComputedTorque { cp, cd } = self.controller {
            for &d in self.plant.moved() {
                dq[d * n + d] = -cp;
                dqd[d * n + d] = -cd;
            }
            return;
        }
        self.actuation(t, q, qd);
        let [kq, kqd] = &mut self.seed;
        match self.controller {
            Controller::Pd { kp, kd } => {
                for i in 0..n {
                    (kq[i], kqd[i]) = (-kp[i], -kd[i]);
                }
            }
            _ => {
                kq.fill(0.0);
                kqd.fill(0.0);
            }
        }
        if let Controller::Underactuated(c) = self.controller
            && c.reactions() == Reactions::Contact
        {
            // The contact loads differentiated with the state.
            self.held.fill(0.0);
            Solver::push(c, &mut self.held);
            for (h, u) in self.held.iter_mut().zip(&self.tau_u) {
                *h += u;
            }
            self.plant
                .contact_jacobian(q, qd, &self.held, kq, kqd, dq, dqd);
            if let Some(solver) = &mut self.solver {
                let moved = self.plant.moved().to_vec();
                solver.jacobian(self.plant, c, q, qd, &moved, dq, dqd);
            }
            return;
        }
        let loads: &[Load] = match self.controller {
            Controller::Underactuated(c) if c.reactions() == Reactions::Feet => {
                self.held.fill(0.0);
                Solver::push(c, &mut self.held);
                for (h, u) in self.held.iter_mut().zip(&self.tau_u) {
                    *h += u;
                }
                &self.loads
            }
            _ => {
                self.held.copy_from_slice(&self.applied);
                &[]
            }
        };
        self.plant
            .forward_jacobian(q, qd, &self.held, loads, kq, kqd, dq, dqd);
        if let (Controller::Underactuated(c), Some(solver)) = (self.controller, &mut self.solver) {
            let moved = self.plant.moved().to_vec();
            solver.jacobian(self.plant, c, q, qd, &moved, dq, dqd);
        }
    }
}

/// Runs `controller` on `plant` along `reference` from the reference's start, recording every
/// step, until the duration, a divergence or the loss of the reference. `progress(fraction)`
/// is called after each step. A reference or PD gains of another length than the plant's
/// DOFs are an [`IntegrateError::Length`], and so is, with the reactions at the feet, a
/// reference carrying reactions for another number of loads than the plant's (none, from a
/// trial: see [`ReferenceMotion::loads`]).
pub fn track<P: Plant>(
    model: &Model,
    plant: &mut P,
    reference: &ReferenceMotion,
    controller: &Controller,
    options: &TrackOptions,
    mut progress: impl FnMut(f64),
) -> Result<TrackRun, IntegrateError> {
    let n = plant.dofs();
    // The reference and a PD controller's gains must have the plant's DOFs.
    let mut lengths = vec![reference.dofs()];
    if let Controller::Pd { kp, kd } = controller {
        lengths.extend([kp.len(), kd.len()]);
    }
    // An underactuated controller's DOFs must be the plant's.
    if let Controller::Underactuated(c) = controller
        && c.max_dof() >= n
    {
        lengths.push(c.max_dof() + 1);
    }
    // With the reactions at the feet, the reference carries one per load of the plant.
    if let Controller::Underactuated(c) = controller
        && c.reactions() == Reactions::Feet
        && reference.loads() != plant.loads()
    {
        return Err(IntegrateError::Length {
            expected: plant.loads(),
            found: reference.loads(),
        });
    }
    if let Some(&found) = lengths.iter().find(|&&l| l != n) {
        return Err(IntegrateError::Length { expected: n, found });
    }
    // A device's bodies' DOFs are left to their own dynamics: neither lost nor in the errors.
    let free: Vec<usize> = match controller {
        Controller::Underactuated(c) => c.free().to_vec(),
        _ => Vec::new(),
    };
    let steps = options.steps(reference);
    let mut integrator = Integrator::new(options.method, options.step, n)?;
    let mut system = Tracking::new(plant, reference, controller);
    let t0 = reference.start();
    let (mut q, mut qd, mut qdd) = (vec![0.0; n], vec![0.0; n], vec![0.0; n]);
    reference.at(t0, &mut q, &mut qd, &mut qdd);
    // Room for the rows up front, within reason (a run may end early).
    let rows = (steps + 1).min(1 << 16);
    let mut run = TrackRun {
        times: Vec::with_capacity(rows),
        q: Vec::with_capacity(rows * n),
        qd: Vec::with_capacity(rows * n),
        q_ref: Vec::with_capacity(rows * n),
        tau: Vec::with_capacity(rows * n),
        tau_ref: Vec::with_capacity(rows * n),
        external: Vec::with_capacity(rows * n),
        device: Vec::with_capacity(rows * n),
        errors: TrackErrors::default(),
        failure: None,
    };
    let record =
        |system: &mut Tracking<'_, P>, run: &mut TrackRun, t: f64, q: &[f64], qd: &[f64]| {
            system.actuation(t, q, qd);
            if matches!(controller, Controller::ComputedTorque { .. }) {
                system.reference_at(t);
            }
            run.times.push(t);
            run.q.extend_from_slice(q);
            run.qd.extend_from_slice(qd);
            run.q_ref.extend_from_slice(&system.r[0]);
            run.tau.extend_from_slice(&system.tau_u);
            run.tau_ref.extend_from_slice(&system.tau_m);
            run.external.extend_from_slice(&system.external);
            run.device.extend_from_slice(&system.device);
        };
    record(&mut system, &mut run, t0, &q, &qd);
    for k in 0..steps {
        let t = t0 + k as f64 * options.step;
        if let Err(e) = integrator.step(&mut system, t, &mut q, &mut qd) {
            match e {
                IntegrateError::Diverged { time } => {
                    run.failure = Some(Failure::Diverged { time });
                    break;
                }
                other => return Err(other),
            }
        }
        let t1 = t + options.step;
        record(&mut system, &mut run, t1, &q, &qd);
        let row = run.times.len() - 1;
        // The state is finite (the integrator sees to that), but the loads recorded with it
        // need not be: a gain of 1e300 overflows the actuation. Such a row is not kept.
        let recorded = [&run.tau, &run.tau_ref, &run.external, &run.device];
        if recorded
            .iter()
            .any(|values| values[row * n..].iter().any(|x| !x.is_finite()))
        {
            run.truncate(row, n);
            run.failure = Some(Failure::Diverged { time: t1 });
            break;
        }
        let lost = (0..n).find_map(|d| {
            if free.contains(&d) {
                return None;
            }
            let (c, _) = groups(model, d)?;
            let error = (run.q[row * n + d] - run.q_ref[row * n + d]).abs();
            let limit = [options.lost_translation, options.lost_angle][c];
            (error > limit).then_some((d, error))
        });
        if let Some((dof, error)) = lost {
            run.failure = Some(Failure::Lost {
                time: t1,
                dof,
                name: model.dofs[dof].name.clone(),
                error,
            });
            break;
        }
        progress((k + 1) as f64 / steps as f64);
    }
    run.errors = errors(model, &run, &free);
    Ok(run)
}

/// The RMS errors of a run's samples, grouped as [`TrackErrors`], the DOFs `free` left out.
fn errors(model: &Model, run: &TrackRun, free: &[usize]) -> TrackErrors {
    let n = model.dofs.len();
    // Per group: the largest magnitude and the sum of squares relative to it (as a norm is
    // taken without overflow), so that a run that ends on a huge load still has finite RMS.
    let mut scales = [0.0f64; 5];
    let mut sums = [0.0f64; 5];
    let mut counts = [0usize; 5];
    let mut add = |i: usize, x: f64| {
        counts[i] += 1;
        let a = x.abs();
        if a == 0.0 {
            return;
        }
        if scales[i] < a {
            sums[i] = 1.0 + sums[i] * (scales[i] / a).powi(2);
            scales[i] = a;
        } else {
            sums[i] += (a / scales[i]).powi(2);
        }
    };
    for row in 0..run.times.len() {
        for d in (0..n).filter(|d| !free.contains(d)) {
            let Some((c, f)) = groups(model, d) else {
                continue;
            };
            let k = row * n + d;
            add(c, run.q[k] - run.q_ref[k]);
            add(
                2 + f,
                run.tau[k] + run.external[k] + run.device[k] - run.tau_ref[k],
            );
        }
    }
    let rms = |i: usize| {
        if counts[i] == 0 {
            0.0
        } else {
            scales[i] * (sums[i] / counts[i] as f64).sqrt()
        }
    };
    TrackErrors {
        translation: rms(0),
        angle: rms(1),
        force: rms(2),
        moment: rms(3),
        torque: rms(4),
    }
}
