//! The floating phase at every frame: the reference solver with the measured loads as external
//! wrenches (ground frame, moment about the ground origin; sets on one segment add up).

use super::Method;
use super::distribute::{LOADED, Sharing};
use super::loads::LoadSeries;
use super::process::Kinematics;
use super::trial::Signals;
use super::{IdError, fail};
use crate::dynamics::{Input, Reference, Wrench};
use crate::model::Model;
use crate::nalgebra::Vector3;

/// The results of every frame solved.
#[derive(Clone, Debug)]
pub struct Results {
    /// The frames' rows in the trial, and their times.
    pub rows: Vec<usize>,
    pub time: Vec<f64>,
    /// `tau[frame][dof]`: generalised forces (the floating base's six are the residuals).
    pub tau: Vec<Vec<f64>>,
    /// `joint_force[frame][segment]`, `joint_moment[frame][segment]`: what the parent exerts
    /// on the segment at its origin, in its frame (as `gaitgen inverse`).
    pub joint_force: Vec<Vec<Vector3<f64>>>,
    pub joint_moment: Vec<Vec<Vector3<f64>>>,
    /// The distributed method: what sharing did at each frame (empty for the measured method).
    pub sharing: Vec<Sharing>,
    /// `applied[frame][segment]`: the external loads applied (ground frame, moment about the
    /// ground origin): the measured ones, or the distributed method's shares.
    pub applied: Vec<Vec<Wrench<f64>>>,
}

/// The rows of the trial within `[from, to]` (s; either end open).
pub fn select_rows(
    signals: &Signals,
    from: Option<f64>,
    to: Option<f64>,
) -> Result<Vec<usize>, IdError> {
    if let (Some(a), Some(b)) = (from, to)
        && a > b
    {
        return fail(format!("--from {a} s is after --to {b} s"));
    }
    for (flag, v) in [("--from", from), ("--to", to)] {
        if let Some(v) = v
            && !v.is_finite()
        {
            return fail(format!("{flag} {v}: not a finite time"));
        }
    }
    let h = signals
        .time
        .windows(2)
        .map(|w| w[1] - w[0])
        .fold(f64::INFINITY, f64::min);
    let slack = if h.is_finite() { 1e-6 * h } else { 0.0 };
    let rows: Vec<usize> = (0..signals.time.len())
        .filter(|&i| {
            let t = signals.time[i];
            from.is_none_or(|a| t >= a - slack) && to.is_none_or(|b| t <= b + slack)
        })
        .collect();
    if rows.is_empty() {
        let (first, last) = (signals.time[0], signals.time[signals.time.len() - 1]);
        return fail(format!(
            "{}: no frame within --from {} --to {}: the trial runs from {first} s to {last} s",
            signals.origin,
            from.map_or("(start)".to_string(), |v| format!("{v} s")),
            to.map_or("(end)".to_string(), |v| format!("{v} s")),
        ));
    }
    Ok(rows)
}

/// The name of DOF `d`'s generalised force in `inverse_dynamics.sto`: `<dof>_force` for the
/// floating base's translations and a general joint's translational DOFs (OpenSim's names),
/// `<dof>_moment` for every other DOF.
pub fn tau_label(model: &Model, d: usize) -> String {
    let translation = model
        .floating
        .as_ref()
        .is_some_and(|b| (b.first_dof..b.first_dof + 3).contains(&d))
        || model.is_translational(d);
    let kind = if translation { "force" } else { "moment" };
    format!("{}_{kind}", model.dofs[d].name)
}

/// Runs `phase` at each of `rows`; `loads` are at the times of `rows`, in order; `progress`
/// is told after each frame (frames done, frames in all). With
/// [`Method::Distributed`] the loads applied are the total the motion needs, shared as
/// `loads` are ([`super::distribute`]).
#[allow(clippy::too_many_arguments)] // the chain's parts, each of its own step
pub fn solve_frames(
    model: &Model,
    phase: usize,
    kinematics: &Kinematics,
    loads: &[LoadSeries],
    rows: &[usize],
    trial: &Signals,
    method: Method,
    progress: &mut dyn FnMut(usize, usize),
) -> Result<Results, IdError> {
    let n = model.dofs.len();
    let mut solver = Reference::new(model);
    let mut results = Results {
        rows: rows.to_vec(),
        time: rows.iter().map(|&i| kinematics.time[i]).collect(),
        tau: Vec::with_capacity(rows.len()),
        joint_force: Vec::with_capacity(rows.len()),
        joint_moment: Vec::with_capacity(rows.len()),
        sharing: Vec::new(),
        applied: Vec::with_capacity(rows.len()),
    };
    let frame = super::model_frame(model);
    let (mut q, mut qd, mut qdd) = (vec![0.0; n], vec![0.0; n], vec![0.0; n]);
    let mut external = vec![Wrench::zero(); model.segments.len()];
    for (f, &i) in rows.iter().enumerate() {
        for d in 0..n {
            q[d] = kinematics.q[d][i];
            qd[d] = kinematics.qd[d][i];
            qdd[d] = kinematics.qdd[d][i];
        }
        let place = || format!("{} (frame at {} s)", trial.place(i), kinematics.time[i]);
        external.fill(Wrench::zero());
        let up = |v: Vector3<f64>| frame.to_gaitgen([v.x, v.y, v.z])[2];
        let mut loaded = false;
        for s in loads {
            let force = Vector3::new(s.force[0][f], s.force[1][f], s.force[2][f]);
            // The distributed method shares only between sets that are on their plates.
            if method == Method::Distributed && up(force) <= LOADED {
                continue;
            }
            loaded = true;
            let w = &mut external[s.segment];
            w.force += force;
            w.moment += Vector3::new(s.moment[0][f], s.moment[1][f], s.moment[2][f]);
        }
        let input = Input {
            q: &q,
            qd: &qd,
            qdd: &qdd,
            sta: 0.0,
            external: (!loads.is_empty()).then_some(external.as_slice()),
        };
        match method {
            Method::Measured => solver.solve(phase, &input),
            Method::Distributed => solver.solve_distributed(phase, &input),
        }
        .map_err(|e| IdError::Message(format!("{}: {e}", place())))?;
        results.applied.push(match method {
            Method::Measured => external.clone(),
            Method::Distributed => solver.workspace().shared.clone(),
        });
        if method == Method::Distributed {
            let shared = &solver.workspace().shared;
            let force_change = external
                .iter()
                .zip(shared)
                .filter(|(m, _)| m.force != Vector3::zeros())
                .map(|(m, s)| (s.force - m.force).norm())
                .fold(0.0, f64::max);
            let c = solver.workspace().correction;
            let d = frame.to_gaitgen([c.x, c.y, c.z]);
            results.sharing.push(Sharing {
                correction: loaded.then_some([d[0], d[1]]),
                force_change,
            });
        }
        let out = solver.output();
        let not_finite = |column: String, value: f64| {
            fail(format!(
                "{}: the result `{column}` is {value}, not a finite number (the measured state \
                 is beyond what the model computes in f64); nothing was written",
                place()
            ))
        };
        for d in 0..n {
            if !out.tau[d].is_finite() {
                return not_finite(tau_label(model, d), out.tau[d]);
            }
        }
        for (b, j) in model.joints() {
            for (kind, v) in [
                ("force", out.joint_force[b]),
                ("moment", out.joint_moment[b]),
            ] {
                for (k, axis) in ["x", "y", "z"].iter().enumerate() {
                    if !v[k].is_finite() {
                        return not_finite(format!("{kind}.{}.{axis}", j.name), v[k]);
                    }
                }
            }
        }
        results.tau.push(out.tau.clone());
        results.joint_force.push(out.joint_force.clone());
        results.joint_moment.push(out.joint_moment.clone());
        progress(f + 1, rows.len());
    }
    Ok(results)
}
