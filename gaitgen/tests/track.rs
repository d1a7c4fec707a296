//! Tracking an acquired gait with full actuation (`gaitgen::track`) on the default skeleton
//! with a floating pelvis and the default cycle: the reference against the stance phases and
//! against its own derivatives, the closed loop's Jacobians against dual-number columns and
//! differences, and the findings of seed 001's section 5, each pinned.

use gaitgen::cycle::default_cycle;
use gaitgen::dynamics::{Input, Reference};
use gaitgen::integrate::{Method, System};
use gaitgen::model::{DofId, Model};
use gaitgen::spec::PhaseKind;
use gaitgen::track::{
    Controller, InterpretedPlant, Load, Plant, ReferenceMotion, TrackOptions, TrackRun, Tracking,
    default_floating_model, track,
};

fn setup(samples: usize) -> (Model, ReferenceMotion) {
    let model = default_floating_model().unwrap_or_else(|e| panic!("{e}"));
    let (_, motion) = default_cycle(&model).unwrap_or_else(|e| panic!("{e}"));
    let reference =
        ReferenceMotion::from_cycle(&model, &motion, samples).unwrap_or_else(|e| panic!("{e}"));
    (model, reference)
}

fn base_translations(model: &Model) -> [DofId; 3] {
    let b = model.floating.as_ref().expect("a floating base").first_dof;
    [b, b + 1, b + 2]
}

#[test]
fn the_base_carries_the_stance_phases_ground_reactions() {
    // The floating phase with no loads puts the whole ground reaction on the base: its
    // generalised forces along the ground axes equal the total ground force the stance phases
    // compute, rooted at the foot, at the same instant (outside the double stance after left
    // heel strike, where the cycle's inconsistency at the strike is faded out).
    let model = default_floating_model().unwrap();
    let (_, motion) = default_cycle(&model).unwrap();
    let reference = ReferenceMotion::from_cycle(&model, &motion, 100).unwrap();
    let mut plant = InterpretedPlant::new(&model).unwrap();
    let mut stance = Reference::new(&model);
    let n = model.dofs.len();
    let weight = model.total_mass() * 9.81;
    let (mut q, mut qd, mut qdd) = (vec![0.0; n], vec![0.0; n], vec![0.0; n]);
    let mut tau = vec![0.0; n];
    let mut worst = 0.0f64;
    let fade = [
        motion.events.left_heel_strike * motion.period,
        motion.events.right_toe_off * motion.period,
    ];
    let mut compared = 0;
    for (k, &t) in reference.times.iter().enumerate() {
        // Where the join's inconsistency fades out, the base is not the stance kinematics'.
        if t >= fade[0] && t < fade[1] {
            continue;
        }
        compared += 1;
        let [rq, rqd, rqdd] = reference.sample(k);
        plant.inverse(rq, rqd, rqdd, &[], &mut tau);
        let (phase, sta) = motion.state(
            t.min(motion.period * (1.0 - 1e-12)),
            &mut q,
            &mut qd,
            &mut qdd,
        );
        assert_ne!(model.phases[phase].kind, PhaseKind::Floating);
        let input = Input {
            q: &q,
            qd: &qd,
            qdd: &qdd,
            sta,
            external: None,
        };
        let out = stance.solve(phase, &input).unwrap();
        let total = out
            .ground
            .iter()
            .fold(nalgebra::Vector3::zeros(), |s, g| s + g.force);
        for (axis, &d) in base_translations(&model).iter().enumerate() {
            worst = worst.max((tau[d] - total[axis]).abs() / weight);
        }
    }
    assert!(compared > 80, "{compared} samples compared");
    assert!(
        worst < 1e-9,
        "worst base force against the ground reaction: {worst:e} BW"
    );
}

#[test]
fn the_reference_velocities_and_accelerations_are_its_derivatives() {
    // 2000 samples: central differences of the sampled coordinates against the sampled
    // velocities (the base's from the stance kinematics, joined at left heel strike), and of
    // the interpolated velocities against the accelerations between the samples.
    let (model, reference) = setup(2000);
    let n = model.dofs.len();
    let dt = reference.times[1] - reference.times[0];
    let mut worst = [0.0f64; 2];
    for k in 1..reference.times.len() - 1 {
        let ([q0, _, _], [_, v, _], [q2, _, _]) = (
            reference.sample(k - 1),
            reference.sample(k),
            reference.sample(k + 1),
        );
        for d in 0..n {
            let fd = (q2[d] - q0[d]) / (2.0 * dt);
            let e = (fd - v[d]).abs() / (1.0 + v[d].abs());
            if e > 1e-4 {
                eprintln!(
                    "k {k} t {} dof {} fd {fd} v {}",
                    reference.times[k], model.dofs[d].name, v[d]
                );
            }
            worst[0] = worst[0].max(e);
        }
        let t = reference.times[k] + 0.3 * dt;
        let h = 1e-5;
        let (mut x, mut vp, mut vm, mut acc) =
            (vec![0.0; n], vec![0.0; n], vec![0.0; n], vec![0.0; n]);
        reference.at(t + h, &mut x, &mut vp, &mut acc);
        reference.at(t - h, &mut x, &mut vm, &mut acc);
        reference.at(t, &mut x, &mut vec![0.0; n], &mut acc);
        for d in 0..n {
            let fd = (vp[d] - vm[d]) / (2.0 * h);
            worst[1] = worst[1].max((fd - acc[d]).abs() / (1.0 + acc[d].abs()));
        }
    }
    assert!(worst[0] < 1e-4, "velocities: {:e}", worst[0]);
    assert!(worst[1] < 1e-5, "accelerations: {:e}", worst[1]);
}

/// The interpreted plant with the trait's default Jacobian (a dual column per DOF through the
/// whole forward dynamics) in place of its own.
struct Columns(InterpretedPlant);

impl Plant for Columns {
    fn dofs(&self) -> usize {
        self.0.dofs()
    }
    fn moved(&self) -> &[DofId] {
        self.0.moved()
    }
    fn loads(&self) -> usize {
        self.0.loads()
    }
    fn inverse(&mut self, q: &[f64], qd: &[f64], qdd: &[f64], loads: &[Load], tau: &mut [f64]) {
        self.0.inverse(q, qd, qdd, loads, tau)
    }
    fn forward(&mut self, q: &[f64], qd: &[f64], tau: &[f64], loads: &[Load], qdd: &mut [f64]) {
        self.0.forward(q, qd, tau, loads, qdd)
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
        self.0
            .forward_tangent(q, qd, tau, loads, dq, dqd, dtau, dqdd)
    }
}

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

#[test]
fn the_closed_loop_jacobians_are_the_derivatives() {
    let (model, reference) = setup(100);
    let n = model.dofs.len();
    let t = 0.37;
    let (q, qd) = perturbed(&reference, t, n);
    let pd = Controller::seed_pd(&model, 350.0, 1.0);
    for controller in [Controller::Feedforward, pd] {
        let mut fast = InterpretedPlant::new(&model).unwrap();
        let mut columns = Columns(InterpretedPlant::new(&model).unwrap());
        let (mut a, mut b) = (
            [vec![0.0; n * n], vec![0.0; n * n]],
            [vec![0.0; n * n], vec![0.0; n * n]],
        );
        {
            let mut s = Tracking::new(&mut fast, &reference, &controller);
            let [aq, aqd] = &mut a;
            s.jacobian(t, &q, &qd, aq, aqd);
        }
        {
            let mut s = Tracking::new(&mut columns, &reference, &controller);
            let [bq, bqd] = &mut b;
            s.jacobian(t, &q, &qd, bq, bqd);
        }
        // Central differences of the closed loop's accelerations.
        let mut plant = InterpretedPlant::new(&model).unwrap();
        let mut s = Tracking::new(&mut plant, &reference, &controller);
        let h = 1e-6;
        let mut worst = [0.0f64; 2];
        for (wrt, (fast, cols)) in a.iter().zip(&b).enumerate() {
            for j in 0..n {
                for i in 0..n {
                    let (x, y) = (fast[i * n + j], cols[i * n + j]);
                    worst[0] = worst[0].max((x - y).abs() / (1.0 + y.abs()));
                }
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
                    let x = fast[i * n + j];
                    worst[1] = worst[1].max((fd - x).abs() / (1.0 + x.abs()));
                }
            }
        }
        assert!(
            worst[0] < 1e-9,
            "{controller}: fast against columns {:e}",
            worst[0]
        );
        assert!(
            worst[1] < 1e-4,
            "{controller}: against differences {:e}",
            worst[1]
        );
    }
}

#[test]
fn computed_torque_control_makes_the_commanded_acceleration() {
    // M^-1 (ID(q, qd, a) - C) = a on every moved DOF: the identity behind its exact Jacobian.
    let (model, reference) = setup(100);
    let n = model.dofs.len();
    let controller = Controller::computed_torque(1e3);
    let mut plant = InterpretedPlant::new(&model).unwrap();
    let moved = plant.moved().to_vec();
    let mut s = Tracking::new(&mut plant, &reference, &controller);
    let mut worst = 0.0f64;
    for k in 0..10 {
        let t = 0.1 * k as f64 + 0.05;
        let (q, qd) = perturbed(&reference, t, n);
        let (mut rq, mut rqd, mut rqdd) = (vec![0.0; n], vec![0.0; n], vec![0.0; n]);
        reference.at(t, &mut rq, &mut rqd, &mut rqdd);
        let mut qdd = vec![0.0; n];
        s.acceleration(t, &q, &qd, &mut qdd);
        let cd = 2.0 * 1e3f64.sqrt();
        for &d in &moved {
            let a = rqdd[d] + cd * (rqd[d] - qd[d]) + 1e3 * (rq[d] - q[d]);
            worst = worst.max((qdd[d] - a).abs() / (1.0 + a.abs()));
        }
    }
    assert!(worst < 1e-9, "{worst:e}");
}

fn run(controller: &Controller, step: f64, method: Method) -> (Model, TrackRun) {
    let (model, reference) = setup(100);
    let mut plant = InterpretedPlant::new(&model).unwrap();
    let mut options = TrackOptions::new(&reference, step);
    options.method = method;
    let run = track(&model, &mut plant, &reference, controller, &options, |_| {}).unwrap();
    (model, run)
}

/// The largest coordinate error (any DOF) over the samples in `[from, to)` s.
fn worst_error(model: &Model, run: &TrackRun, from: f64, to: f64) -> f64 {
    let n = model.dofs.len();
    let mut worst = 0.0f64;
    for (r, &t) in run.times.iter().enumerate() {
        if t >= from && t < to {
            for d in 0..n {
                worst = worst.max((run.q[r * n + d] - run.q_ref[r * n + d]).abs());
            }
        }
    }
    worst
}

// The seed's findings (section 5), on the default cycle (1.1 s) with the trapezoidal rule.

#[test]
fn feedforward_alone_fails_at_10_ms() {
    let (_, run) = run(&Controller::Feedforward, 0.01, Method::Trapezoidal);
    let failure = run
        .failure
        .expect("feedforward at 10 ms loses the reference");
    assert!(failure.time() < 1.0, "{failure}");
}

#[test]
fn feedforward_alone_drifts_away_at_1_ms() {
    // It completes the cycle within the loss limits, but its error grows exponentially from
    // the integrator's: tenfold from the first half of the cycle to the last tenth, and above
    // 0.05 rad at the end (the seed: drifted away at 90 % of the cycle).
    let (model, run) = run(&Controller::Feedforward, 0.001, Method::Trapezoidal);
    assert!(run.failure.is_none(), "{:?}", run.failure);
    let early = worst_error(&model, &run, 0.0, 0.55);
    let late = worst_error(&model, &run, 0.99, 1.2);
    assert!(
        late > 10.0 * early && late > 0.05,
        "early {early:e}, late {late:e}"
    );
}

#[test]
fn pd_with_feedforward_completes_at_1_ms_and_at_10_ms() {
    // The seed's PD failed at 10 ms; here it completes at both steps (see the README's
    // Table 4 comparison for why), its errors falling by two orders from 10 ms to 1 ms.
    let model = default_floating_model().unwrap();
    let pd = Controller::seed_pd(&model, 350.0, 1.0);
    let (_, coarse) = run(&pd, 0.01, Method::Trapezoidal);
    assert!(coarse.failure.is_none(), "{:?}", coarse.failure);
    let (_, fine) = run(&pd, 0.001, Method::Trapezoidal);
    assert!(fine.failure.is_none(), "{:?}", fine.failure);
    let e = fine.errors;
    // The seed: 1e-7 m, 1e-5 rad, 1e-2 N, 1e-4 Nm, 1e-4 Nm.
    assert!(e.translation < 1e-5 && e.angle < 1e-3, "{e:?}");
    assert!(e.force < 1.0 && e.moment < 1e-2 && e.torque < 1e-2, "{e:?}");
    assert!(
        fine.errors.angle < 0.03 * coarse.errors.angle,
        "{:?} against {:?}",
        fine.errors,
        coarse.errors
    );
}

#[test]
fn computed_torque_control_completes_at_10_ms_for_gains_from_0_1_to_1e5() {
    for cp in [1e-1, 1.0, 1e1, 1e2, 1e3, 1e4, 1e5] {
        let (_, run) = run(&Controller::computed_torque(cp), 0.01, Method::Trapezoidal);
        assert!(run.failure.is_none(), "c_P = {cp}: {:?}", run.failure);
        // Small position errors; the errors in force and moment are notable (tens of N, Nm).
        assert!(run.errors.angle < 0.05, "c_P = {cp}: {:?}", run.errors);
    }
}

#[test]
fn computed_torque_control_at_1_ms_tracks_closely() {
    let (_, run) = run(
        &Controller::computed_torque(1e3),
        0.001,
        Method::Trapezoidal,
    );
    assert!(run.failure.is_none(), "{:?}", run.failure);
    let e = run.errors;
    // The seed at c_P = 1e3: 1e-6 m, 1e-4 rad, 1 N, 1e-1 Nm, 1e-1 Nm.
    assert!(e.translation < 1e-6 && e.angle < 1e-5, "{e:?}");
    assert!(e.force < 0.1 && e.moment < 0.05 && e.torque < 0.01, "{e:?}");
}

#[test]
fn a_trial_reference_is_read_as_gaitgen_id_reads_coordinates() {
    // The cycle reference at 1 kHz written as an OpenSim coordinates file (the base's
    // translations in OpenSim's frame), read back as a trial: the coordinates equal, the
    // velocities and accelerations from sixth-order differences close to the exact ones.
    use gaitgen::measured::{Frame, model_frame, to_model};
    use gaitgen_lab::storage::Storage;
    let (model, cycle) = setup(1100);
    let (_, motion) = default_cycle(&model).unwrap();
    let strike = motion.events.left_heel_strike * motion.period;
    let n = model.dofs.len();
    let dofs: Vec<usize> = (0..n).filter(|&d| d != model.rollover.dof).collect();
    let rows = cycle.times.len();
    let [b, _, _] = base_translations(&model);
    let value = |r: usize, d: usize| {
        let q = cycle.sample(r)[0];
        if (b..b + 3).contains(&d) {
            to_model(
                model_frame(&model),
                Frame::OpenSim,
                [q[b], q[b + 1], q[b + 2]],
            )[d - b]
        } else {
            q[d]
        }
    };
    let columns: Vec<Vec<f64>> = dofs
        .iter()
        .map(|&d| (0..rows).map(|r| value(r, d)).collect())
        .collect();
    let labels = dofs.iter().map(|&d| model.dofs[d].name.clone()).collect();
    let mut storage = Storage::new("Coordinates", labels, cycle.times.clone(), columns).unwrap();
    storage.in_degrees = Some(false);
    let dir = std::env::temp_dir().join(format!("gaitgen-track-trial-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("coordinates.mot");
    std::fs::write(&path, storage.to_text().unwrap()).unwrap();
    let trial = ReferenceMotion::from_trial(&model, &path, None).unwrap_or_else(|e| panic!("{e}"));
    let _ = std::fs::remove_dir_all(&dir);
    assert_eq!(trial.times.len(), rows);
    let mut worst = [0.0f64; 3];
    for r in 5..rows - 5 {
        let (a, b) = (trial.sample(r), cycle.sample(r));
        for &d in &dofs {
            // The reference's acceleration jumps at left heel strike (the cycle's inconsistency
            // there is faded out in coordinates and velocities, not accelerations): the
            // differences' stencil of 3 ms either side does not hold across it.
            let across = (trial.times[r] - strike).abs() < 0.004;
            for k in 0..3 {
                if k > 0 && across {
                    continue;
                }
                worst[k] = worst[k].max((a[k][d] - b[k][d]).abs() / (1.0 + b[k][d].abs()));
            }
        }
    }
    assert!(worst[0] < 1e-14, "coordinates {:e}", worst[0]);
    assert!(worst[1] < 1e-6, "velocities {:e}", worst[1]);
    assert!(worst[2] < 1e-3, "accelerations {:e}", worst[2]);
}

#[test]
fn gains_or_a_reference_of_another_length_are_errors() {
    let (model, reference) = setup(10);
    let mut plant = InterpretedPlant::new(&model).unwrap();
    let options = TrackOptions::new(&reference, 0.01);
    let short = Controller::Pd {
        kp: vec![1.0; 3],
        kd: vec![1.0; model.dofs.len()],
    };
    let e = track(&model, &mut plant, &reference, &short, &options, |_| {}).unwrap_err();
    assert_eq!(
        e,
        gaitgen::integrate::IntegrateError::Length {
            expected: model.dofs.len(),
            found: 3
        }
    );
    let other =
        ReferenceMotion::new(2, vec![0.0, 1.0], vec![0.0; 4], vec![0.0; 4], vec![0.0; 4]).unwrap();
    let e = track(
        &model,
        &mut plant,
        &other,
        &Controller::Feedforward,
        &options,
        |_| {},
    );
    assert!(e.is_err());
}

/// The seed's PD gains on an imported model (`tests/opensim/specs/gait23.toml`, no
/// `[floating_base]`, the root's general joint to the ground as its base, OpenSim's axes: X
/// forward, Y up, Z lateral): the ground joint's translations take the base's translation
/// gains by the ground axis they move along (lateral 6, forward 1, up 8 for k_p and 1, 1, 8
/// for k_D, times the total mass), its rotations and every joint `0.009 kp` times the mass
/// they turn.
#[test]
fn the_seed_pd_gains_of_an_imported_model_treat_its_ground_joint_as_the_base() {
    let spec = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../tests/opensim/specs/gait23.toml"
    );
    let model = gaitgen::load_spec_file(spec).unwrap_or_else(|e| panic!("{e}"));
    let Controller::Pd { kp, kd } = Controller::seed_pd(&model, 350.0, 1.0) else {
        panic!("a PD controller");
    };
    let total = model.total_mass();
    let dof = |name: &str| model.dof_id(name).unwrap();
    let pelvis = model.segments[model.root()].mass.nominal(&model);
    let femur = model.segments[model.segment_id("femur_r").unwrap()]
        .mass
        .nominal(&model);
    let close = |a: f64, b: f64| (a - b).abs() <= 1e-12 * b.abs();
    for (name, p, d) in [
        ("pelvis_tz", 6.0 * 350.0 * total, total),
        ("pelvis_tx", 350.0 * total, total),
        ("pelvis_ty", 8.0 * 350.0 * total, 8.0 * total),
        ("pelvis_tilt", 0.009 * 350.0 * pelvis, 0.003 * pelvis),
        ("hip_flexion_r", 0.009 * 350.0 * femur, 0.003 * femur),
    ] {
        assert!(
            close(kp[dof(name)], p),
            "{name}: k_p {} against {p}",
            kp[dof(name)]
        );
        assert!(
            close(kd[dof(name)], d),
            "{name}: k_D {} against {d}",
            kd[dof(name)]
        );
    }
}
