//! Underactuated computed torque control (seed 001, section 6, eq. 11-16) on the default
//! skeleton with a floating pelvis and the default cycle, the ground reactions from the
//! reference's inverse dynamics at the feet (the default) or on the base: the two agree at the
//! reference, the reactions' generalised forces against their power, the solve against the
//! commanded accelerations and the least squares' optimality, the Jacobian against
//! differences, the base never actuated, and the findings of sections 6.1 and 6.2 (the drifts
//! of the uncontrolled coordinates), each pinned with the centre of mass's closed-form drift
//! under the constant perturbing force.

use gaitgen::cycle::default_cycle;
use gaitgen::dynamics::{Input, Reference};
use gaitgen::integrate::System;
use gaitgen::model::{DofId, Model};
use gaitgen::spec::PhaseKind;
use gaitgen::track::{
    Controller, InterpretedPlant, Plant, Reactions, ReferenceMotion, TrackOptions, TrackRun,
    Tracking, Underactuated, default_floating_model, joint_dofs, track,
};
use nalgebra::Vector3;
use std::sync::OnceLock;

fn setup(samples: usize) -> (Model, ReferenceMotion) {
    let model = default_floating_model().unwrap_or_else(|e| panic!("{e}"));
    let (_, motion) = default_cycle(&model).unwrap_or_else(|e| panic!("{e}"));
    let reference =
        ReferenceMotion::from_cycle(&model, &motion, samples).unwrap_or_else(|e| panic!("{e}"));
    (model, reference)
}

fn dof(model: &Model, name: &str) -> DofId {
    model
        .dofs
        .iter()
        .position(|d| d.name == name)
        .unwrap_or_else(|| panic!("no DOF {name}"))
}

fn names(model: &Model, dofs: &[DofId]) -> Vec<String> {
    dofs.iter().map(|&d| model.dofs[d].name.clone()).collect()
}

/// The joint DOFs as outputs, `out` replaced by `inn` (the section 6.2 swap).
fn swapped(model: &Model, out: &str, inn: &str) -> Vec<String> {
    names(model, &joint_dofs(model))
        .into_iter()
        .map(|n| if n == out { inn.to_string() } else { n })
        .collect()
}

/// The 1 N push along the walking direction (ground Y).
const PUSH: [f64; 3] = [0.0, 1.0, 0.0];

/// A state near the reference at `t`: offsets of a few hundredths.
fn perturbed(reference: &ReferenceMotion, t: f64, n: usize) -> (Vec<f64>, Vec<f64>) {
    let (mut q, mut qd, mut qdd) = (vec![0.0; n], vec![0.0; n], vec![0.0; n]);
    reference.at(t, &mut q, &mut qd, &mut qdd);
    for d in 0..n {
        q[d] += 0.02 * ((d as f64 + 1.0) * 0.7).sin();
        qd[d] += 0.1 * ((d as f64 + 2.0) * 1.3).cos();
    }
    (q, qd)
}

/// The commanded accelerations of the coordinates `outputs` at `(t, q, qd)`.
fn commanded(
    reference: &ReferenceMotion,
    cp: f64,
    t: f64,
    q: &[f64],
    qd: &[f64],
    outputs: &[DofId],
) -> Vec<f64> {
    let n = q.len();
    let (mut rq, mut rqd, mut rqdd) = (vec![0.0; n], vec![0.0; n], vec![0.0; n]);
    reference.at(t, &mut rq, &mut rqd, &mut rqdd);
    let cd = 2.0 * cp.sqrt();
    outputs
        .iter()
        .map(|&d| rqdd[d] + cd * (rqd[d] - qd[d]) + cp * (rq[d] - q[d]))
        .collect()
}

#[test]
fn the_square_solve_makes_the_commanded_output_accelerations() {
    // Eq. 15: D qdd = y1dd_cmd, with qdd the plant's own forward dynamics (a second plant)
    // given the controller's B u plus Q_r, for the joint outputs and for the swap (pelvis_ty
    // in, lumbosacral_x out); the controller's forces at the base exactly zero, the closed
    // loop's accelerations those of the forward dynamics.
    let (model, reference) = setup(100);
    let n = model.dofs.len();
    let base: Vec<DofId> = model.floating.as_ref().unwrap().dofs().collect();
    let joints = names(&model, &joint_dofs(&model));
    let swap = swapped(&model, "lumbosacral_x", "pelvis_ty");
    let mut judge = InterpretedPlant::new(&model).unwrap();
    for outputs in [joints, swap] {
        let c = Underactuated::joints(&model, Some(&outputs), None, 1e3, PUSH).unwrap();
        assert!(c.square());
        let ids: Vec<DofId> = outputs.iter().map(|o| dof(&model, o)).collect();
        let controller = Controller::Underactuated(c);
        let mut plant = InterpretedPlant::new(&model).unwrap();
        let mut s = Tracking::new(&mut plant, &reference, &controller);
        let mut worst = [0.0f64; 2];
        for k in 0..10 {
            let t = 0.1 * k as f64 + 0.05;
            let (q, qd) = perturbed(&reference, t, n);
            let mut closed = vec![0.0; n];
            s.acceleration(t, &q, &qd, &mut closed);
            let (tau, external) = s.forces(t, &q, &qd);
            for &d in &base {
                assert_eq!(tau[d], 0.0, "{} actuated", model.dofs[d].name);
            }
            assert!(tau.iter().any(|&x| x != 0.0));
            let applied: Vec<f64> = tau.iter().zip(external).map(|(a, b)| a + b).collect();
            let mut qdd = vec![0.0; n];
            judge.forward(&q, &qd, &applied, &[], &mut qdd);
            let a = commanded(&reference, 1e3, t, &q, &qd, &ids);
            for (&d, a) in ids.iter().zip(&a) {
                worst[0] = worst[0].max((qdd[d] - a).abs() / (1.0 + a.abs()));
            }
            for d in 0..n {
                worst[1] = worst[1].max((qdd[d] - closed[d]).abs() / (1.0 + qdd[d].abs()));
            }
        }
        assert!(
            worst[0] < 1e-9,
            "{:?}: outputs {:e}",
            &outputs[..2],
            worst[0]
        );
        assert!(
            worst[1] < 1e-9,
            "{:?}: closed loop {:e}",
            &outputs[..2],
            worst[1]
        );
    }
}

#[test]
fn the_least_squares_solve_minimises_the_weighted_output_error() {
    // Eq. 16 with every coordinate an output (30 outputs, 24 actuators) and uneven weights:
    // the actuations minimise sum w (D qdd - a)^2 over u, the plant's forward dynamics
    // judging: a step of either sign along any actuator raises the cost.
    let (model, reference) = setup(100);
    let n = model.dofs.len();
    let moved: Vec<DofId> = (0..n).filter(|&d| d != model.rollover.dof).collect();
    let outputs = names(&model, &moved);
    let weights: Vec<f64> = (0..moved.len()).map(|i| 0.5 + (i % 4) as f64).collect();
    let c = Underactuated::joints(&model, Some(&outputs), Some(&weights), 1e3, [0.0; 3]).unwrap();
    assert!(!c.square());
    let actuated = c.actuated().to_vec();
    let controller = Controller::Underactuated(c);
    let t = 0.43;
    let (q, qd) = perturbed(&reference, t, n);
    let a = commanded(&reference, 1e3, t, &q, &qd, &moved);
    // The generalised forces applied: the controller's B u plus Q_r.
    let mut plant = InterpretedPlant::new(&model).unwrap();
    let applied: Vec<f64> = {
        let mut s = Tracking::new(&mut plant, &reference, &controller);
        let (tau, external) = s.forces(t, &q, &qd);
        tau.iter().zip(external).map(|(a, b)| a + b).collect()
    };
    let cost = |plant: &mut InterpretedPlant, tau: &[f64]| -> f64 {
        let mut x = vec![0.0; n];
        plant.forward(&q, &qd, tau, &[], &mut x);
        moved
            .iter()
            .zip(&a)
            .zip(&weights)
            .map(|((&d, a), w)| w * (x[d] - a).powi(2))
            .sum()
    };
    let best = cost(&mut plant, &applied);
    assert!(best > 1e-6, "the outputs cannot all be met: {best:e}");
    for &j in &actuated {
        for step in [1e-3, -1e-3] {
            let mut tau = applied.clone();
            tau[j] += step;
            let other = cost(&mut plant, &tau);
            assert!(
                other > best,
                "{}: {other:e} against {best:e}",
                model.dofs[j].name
            );
        }
    }
}

#[test]
fn the_square_closed_loop_jacobian_is_the_derivative() {
    // With the reactions at the feet the Jacobian holds the loads (functions of time) and
    // carries their generalised forces' change with the state: exact, as on the base.
    let (model, reference) = setup(100);
    let n = model.dofs.len();
    let t = 0.37;
    let (q, qd) = perturbed(&reference, t, n);
    for controller in variants(&model, None, PUSH) {
        let mut plant = InterpretedPlant::new(&model).unwrap();
        let mut s = Tracking::new(&mut plant, &reference, &controller);
        let (mut jq, mut jqd) = (vec![0.0; n * n], vec![0.0; n * n]);
        s.jacobian(t, &q, &qd, &mut jq, &mut jqd);
        let h = 1e-6;
        let mut worst = 0.0f64;
        for (wrt, jac) in [&jq, &jqd].into_iter().enumerate() {
            for j in 0..n {
                if j == model.rollover.dof {
                    continue;
                }
                let (mut up, mut down) = (vec![0.0; n], vec![0.0; n]);
                let shift = |sign: f64| {
                    let (mut q, mut qd) = (q.clone(), qd.clone());
                    [&mut q, &mut qd][wrt][j] += sign * h;
                    (q, qd)
                };
                let (qa, qda) = shift(1.0);
                s.acceleration(t, &qa, &qda, &mut up);
                let (qb, qdb) = shift(-1.0);
                s.acceleration(t, &qb, &qdb, &mut down);
                for i in 0..n {
                    let fd = (up[i] - down[i]) / (2.0 * h);
                    let x = jac[i * n + j];
                    worst = worst.max((fd - x).abs() / (1.0 + x.abs()));
                }
            }
        }
        assert!(worst < 1e-5, "{controller}: against differences {worst:e}");
    }
}

/// The whole body's centre of mass at `q` (the floating phase's kinematics).
fn centre_of_mass(model: &Model, solver: &mut Reference, q: &[f64]) -> Vector3<f64> {
    let phase = model
        .phases
        .iter()
        .position(|p| p.kind == PhaseKind::Floating)
        .expect("a floating phase");
    let zeros = vec![0.0; q.len()];
    let input = Input {
        q,
        qd: &zeros,
        qdd: &zeros,
        sta: 0.0,
        external: None,
    };
    solver.solve(phase, &input).unwrap();
    let mut sum = Vector3::zeros();
    for (s, segment) in model.segments.iter().enumerate() {
        let m = solver.workspace().motion[s];
        let com = Vector3::from(segment.com.map(|v| v.nominal(model)));
        sum += segment.mass.nominal(model) * (m.position + m.rotation * com);
    }
    sum / model.total_mass()
}

fn run(model: &Model, reference: &ReferenceMotion, c: Underactuated, duration: f64) -> TrackRun {
    let mut plant = InterpretedPlant::new(model).unwrap();
    let mut options = TrackOptions::new(reference, 1e-3);
    options.duration = duration;
    track(
        model,
        &mut plant,
        reference,
        &Controller::Underactuated(c),
        &options,
        |_| {},
    )
    .unwrap()
}

/// DOF `d`'s error (simulated less reference) at row `r`.
fn error(run: &TrackRun, n: usize, r: usize, d: DofId) -> f64 {
    run.q[r * n + d] - run.q_ref[r * n + d]
}

/// The RMS error of the DOFs `dofs` over the run.
fn rms(run: &TrackRun, n: usize, dofs: &[DofId]) -> f64 {
    let mut sum = 0.0;
    for r in 0..run.times.len() {
        for &d in dofs {
            sum += error(run, n, r, d).powi(2);
        }
    }
    (sum / (run.times.len() * dofs.len()) as f64).sqrt()
}

// The findings of sections 6.1 and 6.2 at 1 ms, over the first 0.2 s of the default cycle
// (the runs are short for the debug build's time; `gaitgen track --actuation joints` runs the
// whole cycle, and the ignored test below pins it).

const SPAN: f64 = 0.2;

const VARIANTS: [Reactions; 2] = [Reactions::Feet, Reactions::Base];

/// The runs without the push (section 6.1), one per variant, shared by the tests.
fn unpushed(reactions: Reactions) -> &'static (Model, ReferenceMotion, TrackRun) {
    static RUNS: [OnceLock<(Model, ReferenceMotion, TrackRun)>; 2] =
        [OnceLock::new(), OnceLock::new()];
    RUNS[reactions as usize].get_or_init(|| {
        let (model, reference) = setup(100);
        let c = Underactuated::joints(&model, None, None, 1e3, [0.0; 3])
            .unwrap()
            .with_reactions(reactions);
        let run = run(&model, &reference, c, SPAN);
        (model, reference, run)
    })
}

/// The centre of mass's drift at row `r` from that of the run without the push, against the
/// closed form of the push: the total external force on the body is the reactions' (fixed
/// functions of time either way: on the base its generalised forces along the base's
/// translations, which are the force itself; at the feet the loads' forces, wherever the feet
/// are) plus the push, so the push alone changes it, by 1 N forward, and `m dy = t^2 / 2`
/// whatever the controller does.
fn centre_of_mass_drift(
    model: &Model,
    run: &TrackRun,
    reactions: Reactions,
    r: usize,
) -> (Vector3<f64>, f64) {
    let n = model.dofs.len();
    let (_, _, free) = unpushed(reactions);
    let mut solver = Reference::new(model);
    let sim = centre_of_mass(model, &mut solver, &run.q[r * n..(r + 1) * n]);
    let without = centre_of_mass(model, &mut solver, &free.q[r * n..(r + 1) * n]);
    let t = run.times[r] - run.times[0];
    (sim - without, t * t / (2.0 * model.total_mass()))
}

/// The rows at a quarter of the run and at its end.
fn quarter_and_end(run: &TrackRun) -> (usize, usize) {
    let last = run.times.len() - 1;
    (last / 4, last)
}

/// The two variants' controllers (feet, base) with the given outputs and push.
fn variants(model: &Model, outputs: Option<&[String]>, push: [f64; 3]) -> [Controller; 2] {
    VARIANTS.map(|r| {
        Controller::Underactuated(
            Underactuated::joints(model, outputs, None, 1e3, push)
                .unwrap()
                .with_reactions(r),
        )
    })
}

#[test]
fn at_the_reference_the_reactions_at_the_feet_give_the_base_the_reference_s_forces() {
    // At every sample of the reference the loads on the feet put on the base's six DOFs the
    // generalised forces of the floating phase's inverse dynamics without loads (the stance
    // phases' reactions against the floating phase's: two computations; in the double stance
    // after left heel strike, where the reference fades out the cycle's inconsistency at the
    // join, with the fade's own wrench shared between the feet), within 1e-9 of the body's
    // weight; both variants' total generalised forces B u + Q_r are then the reference's Q_m.
    // At the joints the feet variant's Q_r is the reactions' (the stance ankle's tens of Nm),
    // the base variant's zero. Between samples the reactions are interpolated: the base's
    // forces agree within 5e-4 of the weight there (the most just before left heel strike,
    // where the join leaves the sample's acceleration that of the left foot's kinematics).
    let (model, reference) = setup(100);
    let n = model.dofs.len();
    let weight = model.total_mass() * 9.81;
    let base: Vec<DofId> = model.floating.as_ref().unwrap().dofs().collect();
    let ankle = dof(&model, "right_ankle_x");
    let [feet, on_base] = variants(&model, None, [0.0; 3]);
    let (mut p1, mut p2) = (
        InterpretedPlant::new(&model).unwrap(),
        InterpretedPlant::new(&model).unwrap(),
    );
    let mut judge = InterpretedPlant::new(&model).unwrap();
    let mut s1 = Tracking::new(&mut p1, &reference, &feet);
    let mut s2 = Tracking::new(&mut p2, &reference, &on_base);
    let (mut worst, mut between, mut compared, mut ankle_load) = ([0.0f64; 3], 0.0f64, 0, 0.0f64);
    let times = &reference.times;
    for k in 0..times.len() * 2 - 1 {
        let sample = k % 2 == 0;
        let t = if sample {
            times[k / 2]
        } else {
            0.5 * (times[k / 2] + times[k / 2 + 1])
        };
        let (mut q, mut qd, mut qdd) = (vec![0.0; n], vec![0.0; n], vec![0.0; n]);
        reference.at(t, &mut q, &mut qd, &mut qdd);
        let (u1, e1) = s1.forces(t, &q, &qd);
        let (u1, e1) = (u1.to_vec(), e1.to_vec());
        let (u2, e2) = s2.forces(t, &q, &qd);
        let (u2, e2) = (u2.to_vec(), e2.to_vec());
        let diff = base
            .iter()
            .map(|&d| (e1[d] - e2[d]).abs())
            .fold(0.0, f64::max);
        if !sample {
            between = between.max(diff / weight);
            continue;
        }
        compared += 1;
        worst[0] = worst[0].max(diff / weight);
        let mut tau_m = vec![0.0; n];
        judge.inverse(&q, &qd, &qdd, &[], &mut tau_m);
        for d in 0..n {
            worst[1] = worst[1].max((u1[d] + e1[d] - tau_m[d]).abs() / weight);
            worst[2] = worst[2].max((u2[d] + e2[d] - tau_m[d]).abs() / weight);
        }
        assert_eq!(joint_dofs(&model).iter().map(|&d| e2[d]).sum::<f64>(), 0.0);
        ankle_load = ankle_load.max(e1[ankle].abs());
    }
    assert_eq!(compared, times.len());
    eprintln!(
        "the base's Q_r at the samples {:e}, between {between:e} of the weight; B u + Q_r \
         against Q_m {:e} (feet), {:e} (base); ankle {ankle_load} Nm",
        worst[0], worst[1], worst[2]
    );
    assert!(
        worst[0] < 1e-9,
        "the base's Q_r: {:e} of the weight",
        worst[0]
    );
    assert!(worst[1] < 1e-9 && worst[2] < 1e-9, "B u + Q_r: {worst:?}");
    assert!(ankle_load > 10.0, "{ankle_load}");
    assert!(between < 5e-4, "between samples {between:e}");
}

#[test]
fn the_reactions_generalised_forces_deliver_the_loads_power() {
    // Off the reference, at states a few hundredths away: the feet variant's Q_r (less the
    // push) is the loads' generalised forces, so its power sum(Q_i qd_i) is that of the loads
    // on the moving feet, sum(F . v_o + M . w) with v_o the velocity of the foot's point at
    // the ground origin (the loads' point of application) and M their moment about it, from
    // the floating phase's kinematics alone; and its part along the base's translations is
    // the loads' total force, as on the reference. The base variant's rotational part differs
    // there (the moment arms have changed).
    let (model, reference) = setup(100);
    let n = model.dofs.len();
    let base: Vec<DofId> = model.floating.as_ref().unwrap().dofs().collect();
    let floating = model
        .phases
        .iter()
        .position(|p| p.kind == PhaseKind::Floating)
        .unwrap();
    let loaded = model.phases[floating].supports.clone();
    let [feet, on_base] = variants(&model, None, [0.0; 3]);
    let (mut p1, mut p2) = (
        InterpretedPlant::new(&model).unwrap(),
        InterpretedPlant::new(&model).unwrap(),
    );
    let mut s1 = Tracking::new(&mut p1, &reference, &feet);
    let mut s2 = Tracking::new(&mut p2, &reference, &on_base);
    let mut solver = Reference::new(&model);
    let (mut worst, mut force, mut moved) = (0.0f64, 0.0f64, 0.0f64);
    for k in 0..8 {
        let t = 0.06 * k as f64 + 0.013;
        let (q, qd) = perturbed(&reference, t, n);
        let e1 = s1.forces(t, &q, &qd).1.to_vec();
        let e2 = s2.forces(t, &q, &qd).1.to_vec();
        let mut loads = vec![[0.0; 9]; reference.loads()];
        reference.loads_at(t, &mut loads);
        let zeros = vec![0.0; n];
        let input = Input {
            q: &q,
            qd: &qd,
            qdd: &zeros,
            sta: 0.0,
            external: None,
        };
        solver.solve(floating, &input).unwrap();
        let mut power = 0.0;
        let mut total = Vector3::zeros();
        for (&b, l) in loaded.iter().zip(&loads) {
            let m = solver.workspace().motion[b];
            let (f, p, torque) = (
                Vector3::new(l[0], l[1], l[2]),
                Vector3::new(l[3], l[4], l[5]),
                Vector3::new(l[6], l[7], l[8]),
            );
            let (w, v) = (m.rotation * m.w, m.rotation * m.v);
            let at = v + w.cross(&(p - m.position));
            power += f.dot(&at) + torque.dot(&w);
            total += f;
        }
        let q_power: f64 = (0..n).map(|d| e1[d] * qd[d]).sum();
        worst = worst.max((q_power - power).abs() / (1.0 + power.abs()));
        for i in 0..3 {
            force = force.max((e1[base[i]] - total[i]).abs());
        }
        moved = moved.max(
            (3..6)
                .map(|i| (e1[base[i]] - e2[base[i]]).abs())
                .fold(0.0, f64::max),
        );
    }
    eprintln!("power {worst:e}, base force {force:e} N, base moments moved {moved} Nm");
    assert!(worst < 1e-9, "power {worst:e}");
    assert!(force < 1e-9, "force {force:e}");
    assert!(
        moved > 1.0,
        "the base's moments moved by {moved} Nm at most"
    );
}

#[test]
fn section_6_1_joints_actuated_with_the_inverse_dynamics_reactions_track() {
    // The joints' 24 angles as outputs (eq. 15), the base free: every coordinate follows (the
    // seed, whole cycle: 6.09e-4 m, 8.87e-4 rad, 1.5e-3 Nm), with the reactions at the feet
    // and on the base.
    for reactions in VARIANTS {
        let (model, _, run) = unpushed(reactions);
        let n = model.dofs.len();
        assert!(run.failure.is_none(), "{:?}", run.failure);
        assert_eq!(run.times.len(), 201);
        let e = run.errors;
        eprintln!("{reactions:?}: {e:?}");
        assert!(
            e.translation < 1e-5 && e.angle < 1e-5,
            "{reactions:?}: {e:?}"
        );
        match reactions {
            // The reactions are imposed: no error in them; the joint torques those of the
            // reference.
            Reactions::Base => assert!(
                e.force == 0.0 && e.moment == 0.0 && e.torque < 1e-3,
                "{e:?}"
            ),
            // Their generalised forces follow the state: small errors in them too.
            Reactions::Feet => assert!(
                e.force < 0.05 && e.moment < 0.05 && e.torque < 1e-2,
                "{e:?}"
            ),
            Reactions::Contact | Reactions::None => {
                unreachable!(
                    "the contact models run in contact_track.rs, the devices in orthosis_bodies.rs"
                )
            }
        }
        let base: Vec<DofId> = model.floating.as_ref().unwrap().dofs().collect();
        assert!(
            run.tau
                .chunks(n)
                .all(|row| base.iter().all(|&d| row[d] == 0.0))
        );
    }
}

#[test]
fn section_6_2_a_push_on_the_uncontrolled_base_drifts_it_ahead() {
    // 1 N forward on the pelvis, the joints' angles the outputs: the base's forward position
    // runs ahead of the reference, growing as t^2 (sixteenfold from a quarter of the run to its
    // end), the centre of mass by the closed form, while the outputs stay tracked as without
    // the push; with the reactions at the feet and on the base.
    for (reactions, c) in
        VARIANTS
            .into_iter()
            .zip(variants(&unpushed(Reactions::Feet).0, None, PUSH))
    {
        let (model, reference, _) = unpushed(reactions);
        let n = model.dofs.len();
        let Controller::Underactuated(c) = c else {
            unreachable!()
        };
        let run = run(model, reference, c, SPAN);
        assert!(run.failure.is_none(), "{:?}", run.failure);
        let ty = dof(model, "pelvis_ty");
        let (quarter, end) = quarter_and_end(&run);
        let (early, late) = (error(&run, n, quarter, ty), error(&run, n, end, ty));
        eprintln!("{reactions:?}: pelvis_ty {early:e} then {late:e}");
        assert!(
            early > 0.0 && late > 10.0 * early,
            "{reactions:?}: {early:e} then {late:e}"
        );
        let (drift, closed) = centre_of_mass_drift(model, &run, reactions, end);
        assert!(
            (drift.y - closed).abs() < 1e-5 * closed && drift.x.abs() < 1e-5 * closed,
            "{reactions:?}: {drift:?} against {closed:e}"
        );
        // The base runs ahead by about as much as the centre of mass.
        assert!(
            (late - closed).abs() < 0.1 * closed,
            "{reactions:?}: {late:e} against {closed:e}"
        );
        let joints = rms(&run, n, &joint_dofs(model));
        assert!(joints < 1e-5, "{reactions:?}: {joints:e}");
        // The base is never actuated; the push is on the external side, on top of the
        // reactions (the loads' total force at the feet: the reference's between samples within
        // 5e-4 of the weight).
        let base: Vec<DofId> = model.floating.as_ref().unwrap().dofs().collect();
        let weight = model.total_mass() * 9.81;
        for r in 0..run.times.len() {
            for &d in &base {
                assert_eq!(run.tau[r * n + d], 0.0);
            }
            let push = run.external[r * n + ty] - run.tau_ref[r * n + ty];
            assert!((push - 1.0).abs() < 5e-4 * weight, "{reactions:?}: {push}");
        }
    }
}

#[test]
fn section_6_2_swapping_the_outputs_moves_the_drift_to_the_trunk() {
    // The pelvis's forward position in the outputs, the pelvis-trunk flexion out: the base
    // follows, and the centre of mass, still carried ahead by the push (the closed form holds
    // whatever the controller), gets there by the trunk leaning forward (a negative rotation
    // about the lateral X axis), the lean growing about as t^2; with the reactions at the feet
    // and on the base.
    let model = &unpushed(Reactions::Feet).0;
    let outputs = swapped(model, "lumbosacral_x", "pelvis_ty");
    for (reactions, c) in VARIANTS
        .into_iter()
        .zip(variants(model, Some(&outputs), PUSH))
    {
        let (model, reference, _) = unpushed(reactions);
        let n = model.dofs.len();
        let Controller::Underactuated(c) = c else {
            unreachable!()
        };
        let run = run(model, reference, c, SPAN);
        assert!(run.failure.is_none(), "{:?}", run.failure);
        let (ty, lx) = (dof(model, "pelvis_ty"), dof(model, "lumbosacral_x"));
        let (quarter, end) = quarter_and_end(&run);
        let (early, late) = (error(&run, n, quarter, lx), error(&run, n, end, lx));
        eprintln!("{reactions:?}: lumbosacral_x {early:e} then {late:e}");
        assert!(
            early < 0.0 && late < 10.0 * early,
            "{reactions:?}: {early:e} then {late:e}"
        );
        let (drift, closed) = centre_of_mass_drift(model, &run, reactions, end);
        assert!(
            (drift.y - closed).abs() < 1e-5 * closed,
            "{reactions:?}: {drift:?} against {closed:e}"
        );
        let base = rms(&run, n, &[ty]);
        assert!(
            base < 1e-6 && base < 1e-3 * closed,
            "{reactions:?}: {base:e}"
        );
        let ids: Vec<DofId> = outputs.iter().map(|o| dof(model, o)).collect();
        let tracked = rms(&run, n, &ids);
        assert!(tracked < 1e-5, "{reactions:?}: {tracked:e}");
    }
}

#[test]
#[ignore = "the whole cycle, both variants: about 90 s in a debug build"]
fn the_whole_cycle_with_and_without_the_push() {
    let (model, reference) = setup(100);
    let n = model.dofs.len();
    let joints = joint_dofs(&model);
    let ty = dof(&model, "pelvis_ty");
    let lx = dof(&model, "lumbosacral_x");
    let outputs = swapped(&model, "lumbosacral_x", "pelvis_ty");
    for reactions in VARIANTS {
        let with = |outputs: Option<&[String]>, push| {
            Underactuated::joints(&model, outputs, None, 1e3, push)
                .unwrap()
                .with_reactions(reactions)
        };
        let free = run(&model, &reference, with(None, [0.0; 3]), 1.1);
        assert!(free.failure.is_none(), "{:?}", free.failure);
        let pushed = run(&model, &reference, with(None, PUSH), 1.1);
        assert!(pushed.failure.is_none(), "{:?}", pushed.failure);
        let (quarter, end) = quarter_and_end(&pushed);
        let (early, late) = (error(&pushed, n, quarter, ty), error(&pushed, n, end, ty));
        let swap = run(&model, &reference, with(Some(&outputs), PUSH), 1.1);
        assert!(swap.failure.is_none(), "{:?}", swap.failure);
        let (swap_early, swap_late) = (error(&swap, n, quarter, lx), error(&swap, n, end, lx));
        eprintln!(
            "{reactions:?}: free {:?}; pushed: pelvis_ty {early:e} then {late:e} m, joints \
             {:e} rad; swap: lumbosacral_x {swap_early:e} then {swap_late:e} rad, pelvis_ty \
             {:e} m",
            free.errors,
            rms(&pushed, n, &joints),
            rms(&swap, n, &[ty])
        );
        // At the feet the base follows the reactions, which match the interpolated motion
        // to 3e-4 of the weight between samples: a little more error than on the base.
        assert!(
            free.errors.translation < 1e-5 && free.errors.angle < 2e-5,
            "{reactions:?}: {:?}",
            free.errors
        );
        assert!(
            early > 0.0 && late > 10.0 * early,
            "{reactions:?}: {early:e} then {late:e}"
        );
        assert!(rms(&pushed, n, &joints) < 1e-5);
        assert!(
            swap_early < 0.0 && swap_late < 10.0 * swap_early,
            "{reactions:?}: {swap_early:e} then {swap_late:e}"
        );
        assert!(rms(&swap, n, &[ty]) < 1e-6);
    }
}

#[test]
fn unusable_settings_are_refused_with_the_reason() {
    let (model, _) = setup(10);
    let joints = names(&model, &joint_dofs(&model));
    let with = |extra: &[&str]| -> Vec<String> {
        joints
            .iter()
            .cloned()
            .chain(extra.iter().map(|s| s.to_string()))
            .collect()
    };
    let roll = model.dofs[model.rollover.dof].name.clone();
    /// Outputs, weights, c_P, push, and what the refusal says.
    type Case<'a> = (Vec<String>, Option<Vec<f64>>, f64, [f64; 3], &'a str);
    let cases: Vec<Case<'_>> = vec![
        (
            with(&["nonesuch"]),
            None,
            1e3,
            [0.0; 3],
            "no DOF of that name",
        ),
        (with(&[&roll]), None, 1e3, [0.0; 3], "the rollover DOF"),
        (with(&["neck_x"]), None, 1e3, [0.0; 3], "listed twice"),
        (
            joints[1..].to_vec(),
            None,
            1e3,
            [0.0; 3],
            "23 outputs for 24",
        ),
        (
            joints.clone(),
            Some(vec![1.0; 3]),
            1e3,
            [0.0; 3],
            "3 weights for 24",
        ),
        (
            joints.clone(),
            Some(vec![-1.0; 24]),
            1e3,
            [0.0; 3],
            "the weight -1",
        ),
        (joints.clone(), None, f64::NAN, [0.0; 3], "c_P = NaN"),
        (
            joints.clone(),
            None,
            1e3,
            [0.0, f64::INFINITY, 0.0],
            "not finite",
        ),
    ];
    for (outputs, weights, cp, push, expected) in cases {
        let e = Underactuated::joints(&model, Some(&outputs), weights.as_deref(), cp, push)
            .unwrap_err()
            .to_string();
        assert!(e.contains(expected), "{e}");
    }
}
