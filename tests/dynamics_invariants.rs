//! Checks of the reference solver that need no second implementation (method notes, last
//! section): static standing, momentum balance, power balance, kinematics against finite
//! differences, and double stance against single stance at STA = 0 and 1.

mod common;

use common::*;
use gaitgen::dynamics::plan::{PhasePlan, Traversal};
use gaitgen::dynamics::rnea::{State, inverse_dynamics};
use gaitgen::dynamics::{Input, Numbers, Output, Reference, Workspace, Wrench};
use gaitgen::spec::PhaseKind;
use nalgebra::Vector3;

const MODELS: [&str; 4] = ["every_axis", "default", "general_legs", "general_legs_poly"];

fn sta_for(kind: PhaseKind, rng: &mut Rng) -> f64 {
    match kind {
        PhaseKind::SingleStance | PhaseKind::Floating => 0.0,
        PhaseKind::DoubleStance => rng.uniform(0.0, 1.0),
    }
}

fn total_ground(out: &Output<f64>) -> (Vector3<f64>, Vector3<f64>) {
    out.ground
        .iter()
        .fold((Vector3::zeros(), Vector3::zeros()), |(f, m), g| {
            (f + g.force, m + g.moment)
        })
}

#[test]
fn static_standing_carries_the_weight_under_the_centre_of_mass() {
    for name in MODELS {
        let model = model(name);
        let g = Vector3::from(model.gravity);
        let weight = -g * model.total_mass();
        let mut r = Reference::new(&model);
        let mut rng = Rng::new(1);
        let zeros = vec![0.0; model.dofs.len()];
        for (p, phase) in model.phases.iter().enumerate() {
            // A floating phase's ground reactions are its measured loads (tests/floating.rs).
            if phase.kind == PhaseKind::Floating {
                continue;
            }
            for _ in 0..50 {
                let q: Vec<f64> = rng.vector(model.dofs.len(), -1.2, 1.2);
                let sta = sta_for(phase.kind, &mut rng);
                let out = solve(&mut r, p, &q, &zeros, &zeros, sta);
                let (f, _) = total_ground(&out);
                let rel = (f - weight).norm() / weight.norm();
                assert!(
                    rel < 1e-12,
                    "{name}/{}: ground force {f} vs weight {weight}: {rel:e}",
                    phase.name
                );
                // The weight's line of action meets the ground plane at the centre of pressure.
                let c = body_com(&model, r.workspace());
                let expected = c - g * (c.z / g.z);
                for &s in &phase.supports {
                    let gr = &out.ground[model.rollover.foot_index(s).unwrap()];
                    if gr.force.z.abs() < 1e-6 {
                        continue; // a foot with (almost) no share has no centre of pressure
                    }
                    let err = (gr.cop[0] - expected.x).hypot(gr.cop[1] - expected.y);
                    assert!(
                        err < 1e-11,
                        "{name}/{}: COP {:?} vs {expected}: {err:e}",
                        phase.name,
                        gr.cop
                    );
                }
            }
        }
    }
}

/// Along smooth trajectories: the total ground reaction plus weight equals the rate of change
/// of linear momentum, and its moment (about the ground origin) plus the weight's equals the
/// rate of change of angular momentum; momenta from positions and velocities, their rates by
/// finite differences. With an external wrench on one segment too.
#[test]
fn ground_reactions_balance_the_rate_of_change_of_momentum() {
    for name in MODELS {
        let model = model(name);
        let n_seg = model.segments.len();
        let g = Vector3::from(model.gravity);
        let mut r = Reference::new(&model);
        let mut rng = Rng::new(2);
        for (p, phase) in model.phases.iter().enumerate() {
            // A floating phase's ground reactions are its measured loads (tests/floating.rs).
            if phase.kind == PhaseKind::Floating {
                continue;
            }
            for trial in 0..6 {
                let traj = Trajectory::random(&model, &mut rng);
                let sta = sta_for(phase.kind, &mut rng);
                let mut external = vec![Wrench::zero(); n_seg];
                if trial % 2 == 1 {
                    let b = trial % n_seg;
                    external[b].force = Vector3::from_vec(rng.vector(3, -50.0, 50.0));
                    external[b].moment = Vector3::from_vec(rng.vector(3, -20.0, 20.0));
                }
                let mut momenta = |t: f64| {
                    let (q, qd, qdd) = traj.at(t);
                    r.solve(
                        p,
                        &Input {
                            q: &q,
                            qd: &qd,
                            qdd: &qdd,
                            sta,
                            external: Some(&external),
                        },
                    )
                    .unwrap();
                    let ws = r.workspace();
                    (linear_momentum(&model, ws), angular_momentum(&model, ws))
                };
                // The general-joint models move faster (lighter, with translations): a smaller
                // step keeps the differences' truncation below the tolerance.
                let h = if name.starts_with("general_legs") {
                    2.5e-4
                } else {
                    1e-3
                };
                let dl = derivative(h, |t| momenta(t).0);
                let dh = derivative(h, |t| momenta(t).1);
                let (q, qd, qdd) = traj.at(0.0);
                let out = r
                    .solve(
                        p,
                        &Input {
                            q: &q,
                            qd: &qd,
                            qdd: &qdd,
                            sta,
                            external: Some(&external),
                        },
                    )
                    .unwrap()
                    .clone();
                let (f, m) = total_ground(&out);
                let mut weight_moment = Vector3::zeros();
                for b in 0..n_seg {
                    let mass = model.segments[b].mass.nominal(&model);
                    weight_moment += segment_com(&model, r.workspace(), b).cross(&(g * mass));
                }
                let (fe, me) = external
                    .iter()
                    .fold((Vector3::zeros(), Vector3::zeros()), |(a, b), w| {
                        (a + w.force, b + w.moment)
                    });
                let force_err =
                    (f + g * model.total_mass() + fe - dl).norm() / dl.norm().max(f.norm());
                let moment_err = (m + weight_moment + me - dh).norm() / dh.norm().max(m.norm());
                // A cubic spline is twice differentiable only: its third derivative jumps at
                // the knots, and central differences across a knot are good to O(h), not
                // O(h^2); the same model with polynomials instead of splines holds to 1e-7.
                let tol = if name == "general_legs" { 2e-6 } else { 1e-7 };
                assert!(
                    force_err < tol,
                    "{name}/{}: force balance {force_err:e}",
                    phase.name
                );
                assert!(
                    moment_err < tol,
                    "{name}/{}: moment balance {moment_err:e}",
                    phase.name
                );
            }
        }
    }
}

/// In single stance the generalised forces of all DOFs, the rollover's included, deliver the
/// rate of change of kinetic plus potential energy.
#[test]
fn joint_power_equals_the_rate_of_change_of_energy_in_single_stance() {
    for name in MODELS {
        let model = model(name);
        let mut r = Reference::new(&model);
        let mut rng = Rng::new(3);
        for (p, phase) in model.phases.iter().enumerate() {
            if phase.kind != PhaseKind::SingleStance {
                continue;
            }
            for _ in 0..10 {
                let traj = Trajectory::random(&model, &mut rng);
                let de = derivative(2.5e-4, |t| {
                    let (q, qd, qdd) = traj.at(t);
                    solve(&mut r, p, &q, &qd, &qdd, 0.0);
                    energy(&model, r.workspace())
                });
                let (q, qd, qdd) = traj.at(0.0);
                let out = solve(&mut r, p, &q, &qd, &qdd, 0.0);
                let power: f64 = out.tau.iter().zip(&qd).map(|(t, v)| t * v).sum();
                let scale: f64 = out.tau.iter().zip(&qd).map(|(t, v)| (t * v).abs()).sum();
                let err = (power - de).abs() / scale;
                assert!(
                    err < 1e-8,
                    "{name}/{}: power {power} vs dE/dt {de}: {err:e}",
                    phase.name
                );
            }
        }
    }
}

/// Segment velocities and accelerations are the time derivatives of positions and orientations.
#[test]
fn segment_motions_are_the_derivatives_of_segment_poses() {
    for name in MODELS {
        let model = model(name);
        let g = Vector3::from(model.gravity);
        let mut r = Reference::new(&model);
        let mut rng = Rng::new(4);
        for p in 0..model.phases.len() {
            let traj = Trajectory::random(&model, &mut rng);
            let mut at = |t: f64| {
                let (q, qd, qdd) = traj.at(t);
                solve(&mut r, p, &q, &qd, &qdd, 0.5);
                r.workspace().motion.clone()
            };
            let now = at(0.0);
            // Fourth-order differences: h^4 times the fifth derivative of a random trajectory,
            // and rounding of about 1e-16 / h.
            let h = 5e-4;
            for (b, m) in now.iter().enumerate() {
                let dpos = derivative(h, |t| at(t)[b].position);
                let drot = derivative(h, |t| at(t)[b].rotation);
                let dvel = derivative(h, |t| {
                    let m = at(t)[b];
                    m.rotation * m.v
                });
                let dw = derivative(h, |t| at(t)[b].w);
                let wx = m.rotation.transpose() * drot; // [w]x in the segment frame
                let w_fd = Vector3::new(wx[(2, 1)], wx[(0, 2)], wx[(1, 0)]);
                let tol = 1e-8 * (1.0 + m.w.norm() + m.v.norm());
                assert!((m.rotation * m.v - dpos).norm() < tol, "{name}: v of {b}");
                assert!(
                    (w_fd - m.w).norm() < tol,
                    "{name}: w of {b} in phase {p}: {} against {}",
                    m.w,
                    w_fd
                );
                let tol = 1e-7 * (1.0 + m.a.norm() + m.dw.norm());
                assert!(
                    (m.rotation * m.a + g - dvel).norm() < tol,
                    "{name}: a of {b}"
                );
                assert!((dw - m.dw).norm() < tol, "{name}: dw of {b}");
            }
        }
    }
}

fn assert_outputs_equal(a: &Output<f64>, b: &Output<f64>, what: &str) {
    let flat = |o: &Output<f64>| -> Vec<f64> {
        let mut v: Vec<f64> = o.tau.clone();
        for x in o.joint_force.iter().chain(&o.joint_moment) {
            v.extend(x.iter());
        }
        for g in &o.ground {
            v.extend(g.force.iter().chain(g.moment.iter()));
        }
        v
    };
    let (fa, fb) = (flat(a), flat(b));
    let scale = fa.iter().fold(1.0f64, |m, x| m.max(x.abs()));
    let err = max_diff(&fa, &fb) / scale;
    assert!(err < 1e-12, "{what}: relative difference {err:e}");
}

/// At STA = 1 the heel-strike foot carries everything: double stance equals single stance
/// rooted at that foot. At STA = 0 the other foot does: double stance equals the inward pass
/// rooted at the other foot, on the same kinematics.
#[test]
fn double_stance_at_sta_0_and_1_is_single_stance_of_the_loaded_foot() {
    for name in MODELS {
        let model = model(name);
        let nums = Numbers::new(&model, |v| v.nominal(&model));
        let mut rng = Rng::new(5);
        for (p, phase) in model.phases.iter().enumerate() {
            if phase.kind != PhaseKind::DoubleStance {
                continue;
            }
            let heel = phase.heel_strike.unwrap();
            let other = *phase.supports.iter().find(|&&s| s != heel).unwrap();
            let double = PhasePlan::new(&model, p);
            let rooted = |foot: usize| {
                let mut plan = double.clone();
                plan.kinetics = Traversal::rooted_at(&model, foot);
                plan.kinetic_root_foot = model.rollover.foot_index(foot);
                plan.shared.clear();
                plan
            };
            for _ in 0..100 {
                let (q, qd, qdd) = random_state(&model, &mut rng);
                for (sta, foot) in [(1.0, heel), (0.0, other)] {
                    let st = State {
                        q: &q,
                        qd: &qd,
                        qdd: &qdd,
                        sta,
                        external: None,
                    };
                    let mut ws = Workspace::new(&model);
                    let mut a = Output::new(&model);
                    let mut b = Output::new(&model);
                    inverse_dynamics(&model, &nums, &double, &st, &mut ws, &mut a);
                    inverse_dynamics(&model, &nums, &rooted(foot), &st, &mut ws, &mut b);
                    assert_outputs_equal(&a, &b, &format!("{name}/{} at STA {sta}", phase.name));
                }
            }
        }
    }
}

/// In double stance the legs carry their feet's shares upwards; the anatomical root's Newton
/// and Euler equations must then close with the loads of its joints, recomputed here from the
/// outputs: its demand less what its children's joints put on it.
#[test]
fn double_stance_closes_the_balance_of_the_anatomical_root() {
    for name in MODELS {
        let model = model(name);
        let mut r = Reference::new(&model);
        let mut rng = Rng::new(6);
        for (p, phase) in model.phases.iter().enumerate() {
            if phase.kind != PhaseKind::DoubleStance {
                continue;
            }
            for _ in 0..200 {
                let (q, qd, qdd) = random_state(&model, &mut rng);
                let sta = rng.uniform(0.0, 1.0);
                let out = solve(&mut r, p, &q, &qd, &qdd, sta);
                let scale = out
                    .joint_force
                    .iter()
                    .chain(&out.joint_moment)
                    .fold(1.0f64, |m, x| m.max(x.norm()));
                let ws = r.workspace();
                let (mut f, mut n) = ws.demand[0];
                for &c in &model.segments[0].children {
                    let rot = ws.joints[c].rotation;
                    let fc = rot * out.joint_force[c];
                    f += fc;
                    n += rot * out.joint_moment[c] + ws.joints[c].position.cross(&fc);
                }
                let balance = f.norm().max(n.norm()) / scale;
                assert!(
                    balance < 1e-12,
                    "{name}/{}: root balance {balance:e}",
                    phase.name
                );
                let res = out.residual.force.norm().max(out.residual.moment.norm()) / scale;
                assert!(res < 1e-12, "{name}/{}: residual {res:e}", phase.name);
                // The shares: the heel-strike foot carries STA of the total.
                let heel = model
                    .rollover
                    .foot_index(phase.heel_strike.unwrap())
                    .unwrap();
                let (f, _) = total_ground(&out);
                assert!((out.ground[heel].force - f * sta).norm() <= 1e-12 * f.norm());
            }
        }
    }
}
