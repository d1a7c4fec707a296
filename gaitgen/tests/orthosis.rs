//! Orthoses embedded in the legs (`gaitgen::device`, seed 001 section 7.1): the parts' inertia
//! against the parallel-axis theorem and against the parts as bodies of their own, a
//! spring-damper against the closed-form damped oscillator, the plant's Jacobian with the
//! elements, tracking with the shipped KAFO (controller + device against the reference's
//! inverse dynamics), and bad device files reported at their place.

mod common;

use common::{Lcg, assert_tangent_is_the_jacobian, jacobian_against_differences, splice};
use gaitgen::cycle::default_cycle;
use gaitgen::device::{Device, Engagement, JointElement, JointElements, RigidPart, combine};
use gaitgen::dynamics::{Forward, Reference};
use gaitgen::integrate::{Integrator, Method, System};
use gaitgen::model::Model;
use gaitgen::track::{
    Controller, InterpretedPlant, Plant, ReferenceMotion, TrackOptions, TrackRun, Underactuated,
    default_floating_model, track,
};
use nalgebra::{Matrix3, Vector3};
use proptest::prelude::*;

const KAFO: &str = include_str!("../data/kafo.toml");
const HINGE: &str = include_str!("../../tests/models/hinge.toml");

fn kafo(model: &Model) -> Device {
    Device::parse("kafo.toml", KAFO, model).unwrap_or_else(|e| panic!("{e}"))
}

fn dof(model: &Model, name: &str) -> usize {
    model
        .dof_id(name)
        .unwrap_or_else(|| panic!("no DOF {name}"))
}

// ---------------------------------------------------------------------------------------------
// The parts' inertia.

#[test]
fn a_part_joins_its_segment_by_the_parallel_axis_theorem() {
    // By hand: a body of 3 kg with its centre at z = -0.1 and a part of 1 kg at y = 0.04,
    // z = -0.3. Together 4 kg, centre (0, 0.01, -0.15); the offsets from it d1 = (0, -0.01,
    // 0.05), d2 = (0, 0.03, -0.15), so I gains 3 (|d1|^2 E - d1 d1^T) + 1 (|d2|^2 E - d2 d2^T):
    // xx 3 (0.0026) + 0.0234 = 0.0312, yy 3 (0.0025) + 0.0225 = 0.03, zz 3 (0.0001) + 0.0009 =
    // 0.0012, yz -3 (-0.0005) - (-0.0045) = 0.006.
    let body = RigidPart {
        mass: 3.0,
        com: [0.0, 0.0, -0.1],
        inertia: [
            [0.04, 0.001, 0.0],
            [0.001, 0.05, -0.002],
            [0.0, -0.002, 0.01],
        ],
    };
    let part = RigidPart {
        mass: 1.0,
        com: [0.0, 0.04, -0.3],
        inertia: [
            [0.006, 0.0, 0.0005],
            [0.0, 0.005, 0.0],
            [0.0005, 0.0, 0.002],
        ],
    };
    let both = combine(&body, &part);
    assert_eq!(both.mass, 4.0);
    let com = [0.0, 0.01, -0.15];
    for (got, expected) in both.com.iter().zip(com) {
        assert!((got - expected).abs() < 1e-15, "{:?}", both.com);
    }
    let gained = [[0.0312, 0.0, 0.0], [0.0, 0.03, 0.006], [0.0, 0.006, 0.0012]];
    for (i, row) in gained.iter().enumerate() {
        for (j, g) in row.iter().enumerate() {
            let expected = body.inertia[i][j] + part.inertia[i][j] + g;
            assert!(
                (both.inertia[i][j] - expected).abs() < 1e-15,
                "I[{i}][{j}] = {} against {expected}",
                both.inertia[i][j]
            );
            // Symmetric to the bit.
            assert_eq!(both.inertia[i][j], both.inertia[j][i]);
        }
    }
    // The inertia about any point is the sum of the two bodies' about it.
    let p = [0.02, -0.05, 0.1];
    let (a, b, c) = (
        body.inertia_about(p),
        part.inertia_about(p),
        both.inertia_about(p),
    );
    for i in 0..3 {
        for j in 0..3 {
            assert!((c[i][j] - a[i][j] - b[i][j]).abs() < 1e-15);
        }
    }
}

#[test]
fn the_kafo_changes_only_its_segments_and_adds_its_mass() {
    let subject = default_floating_model().unwrap();
    let device = kafo(&subject);
    assert_eq!(device.attachments.len(), 6);
    assert!((device.mass() - 2.8).abs() < 1e-12);
    let model = device.apply(&subject);
    assert!((model.total_mass() - subject.total_mass() - 2.8).abs() < 1e-12);
    for (b, (s, m)) in subject.segments.iter().zip(&model.segments).enumerate() {
        let parts: Vec<&RigidPart> = device
            .attachments
            .iter()
            .filter(|a| a.segment == b)
            .map(|a| &a.part)
            .collect();
        if parts.is_empty() {
            assert_eq!(s, m, "segment {} changed", s.name);
            continue;
        }
        // Each leg segment carries one part: the closed form once more, written out.
        assert_eq!(parts.len(), 1, "{}", s.name);
        let (p, seg) = (parts[0], RigidPart::of_segment(&subject, b));
        let mass = seg.mass + p.mass;
        let c: Vector3<f64> =
            (Vector3::from(seg.com) * seg.mass + Vector3::from(p.com) * p.mass) / mass;
        let shift = |m: f64, at: [f64; 3]| {
            let d = Vector3::from(at) - c;
            (Matrix3::identity() * d.norm_squared() - d * d.transpose()) * m
        };
        let expected = Matrix3::from_fn(|i, j| seg.inertia[i][j] + p.inertia[i][j])
            + shift(seg.mass, seg.com)
            + shift(p.mass, p.com);
        let got = RigidPart::of_segment(&model, b);
        assert!((got.mass - mass).abs() < 1e-14, "{}", s.name);
        for i in 0..3 {
            assert!((got.com[i] - c[i]).abs() < 1e-15, "{}", s.name);
            for j in 0..3 {
                assert!(
                    (got.inertia[i][j] - expected[(i, j)]).abs() < 1e-15,
                    "{} I[{i}][{j}]",
                    s.name
                );
            }
        }
    }
}

#[test]
fn the_combined_mass_matrix_is_the_subject_s_plus_the_parts_as_bodies_of_their_own() {
    // M(q) of the model with the parts, from the CRBA, against the subject's M(q) plus the
    // parts' own: each part a rigid body moving with its segment, whose velocity per unit
    // rate of DOF i is the subject's kinematics at qd = e_i. M_parts[i][j] = sum over parts
    // of m (v_i . v_j) + w_i . I w_j, v the part's centre's velocity. Also the kinetic energy
    // 0.5 qd^T M qd against the subject's plus the parts' at random rates.
    let subject = default_floating_model().unwrap();
    let device = kafo(&subject);
    let model = device.apply(&subject);
    let n = model.dofs.len();
    let mut with = Forward::new(&model).unwrap();
    let mut without = Forward::new(&subject).unwrap();
    let phase = without.phase();
    let mut kinematics = Reference::new(&subject);
    let mut rng = Lcg(7);
    let mut worst = 0.0f64;
    let mut worst_energy = 0.0f64;
    for _ in 0..20 {
        let q: Vec<f64> = (0..n).map(|_| 1.2 * rng.next()).collect();
        let m_with = with.mass_matrix(&q).unwrap().to_vec();
        let m_without = without.mass_matrix(&q).unwrap().to_vec();
        // The parts' velocities per unit rate of each DOF.
        let mut columns: Vec<Vec<(Vector3<f64>, Vector3<f64>)>> = Vec::with_capacity(n);
        for i in 0..n {
            let mut qd = vec![0.0; n];
            qd[i] = 1.0;
            let ws = kinematics.kinematics(phase, &q, &qd).unwrap();
            columns.push(
                device
                    .attachments
                    .iter()
                    .map(|a| {
                        let m = &ws.motion[a.segment];
                        let c = Vector3::from(a.part.com);
                        // In the segment frame: the centre's velocity and the angular velocity.
                        (m.v + m.w.cross(&c), m.w)
                    })
                    .collect(),
            );
        }
        let scale = m_with.iter().fold(0.0f64, |a, x| a.max(x.abs()));
        for i in 0..n {
            for j in 0..n {
                let parts: f64 = device
                    .attachments
                    .iter()
                    .enumerate()
                    .map(|(k, a)| {
                        let (vi, wi) = columns[i][k];
                        let (vj, wj) = columns[j][k];
                        let inertia = Matrix3::from_fn(|r, c| a.part.inertia[r][c]);
                        a.part.mass * vi.dot(&vj) + wi.dot(&(inertia * wj))
                    })
                    .sum();
                let e = (m_with[i * n + j] - m_without[i * n + j] - parts).abs() / scale;
                worst = worst.max(e);
            }
        }
        // The kinetic energy at random rates.
        let qd: Vec<f64> = (0..n).map(|_| 2.0 * rng.next()).collect();
        let quad = |m: &[f64]| -> f64 {
            0.5 * (0..n)
                .map(|i| (0..n).map(|j| qd[i] * m[i * n + j] * qd[j]).sum::<f64>())
                .sum::<f64>()
        };
        let ws = kinematics.kinematics(phase, &q, &qd).unwrap();
        let parts: f64 = device
            .attachments
            .iter()
            .map(|a| {
                let m = &ws.motion[a.segment];
                let v = m.v + m.w.cross(&Vector3::from(a.part.com));
                let inertia = Matrix3::from_fn(|r, c| a.part.inertia[r][c]);
                0.5 * a.part.mass * v.norm_squared() + 0.5 * m.w.dot(&(inertia * m.w))
            })
            .sum();
        let total = quad(&m_with);
        let e = (total - quad(&m_without) - parts).abs() / total;
        worst_energy = worst_energy.max(e);
    }
    assert!(worst < 1e-13, "M: {worst:e}");
    assert!(worst_energy < 1e-13, "kinetic energy: {worst_energy:e}");
}

// ---------------------------------------------------------------------------------------------
// A spring-damper on a hinge in zero gravity: `I qdd = -k q - c qd`.

fn hinge() -> Model {
    gaitgen::load_spec("hinge.toml", HINGE).unwrap_or_else(|e| panic!("{e}"))
}

/// The arm's moment of inertia about the hinge (the ground's X axis through the origin).
fn hinge_inertia(model: &Model) -> f64 {
    let arm = RigidPart::of_segment(model, model.segment_id("arm").unwrap());
    arm.inertia[0][0] + arm.mass * (arm.com[1].powi(2) + arm.com[2].powi(2))
}

/// The free plant, no controller: the integrator's system.
struct Free<'a>(&'a mut InterpretedPlant);

impl System for Free<'_> {
    fn dofs(&self) -> usize {
        self.0.dofs()
    }
    fn acceleration(&mut self, _: f64, q: &[f64], qd: &[f64], qdd: &mut [f64]) {
        let zeros = vec![0.0; q.len()];
        self.0.forward(q, qd, &zeros, &[], qdd);
    }
    fn jacobian(&mut self, _: f64, q: &[f64], qd: &[f64], dq: &mut [f64], dqd: &mut [f64]) {
        let zeros = vec![0.0; q.len()];
        self.0
            .forward_jacobian(q, qd, &zeros, &[], &zeros, &zeros, dq, dqd);
    }
}

/// Integrates the hinge's plant with `element` from `(q0, qd0)` for `duration` s at `step`;
/// the times and the hinge angles and rates.
fn ring(
    element: JointElement,
    q0: f64,
    qd0: f64,
    duration: f64,
    step: f64,
    method: Method,
) -> (Vec<f64>, Vec<f64>, Vec<f64>) {
    let model = hinge();
    let mut plant = InterpretedPlant::new(&model)
        .unwrap()
        .with_elements(JointElements::new(vec![element]))
        .unwrap();
    let n = model.dofs.len();
    let d = element.dof;
    let (mut q, mut qd) = (vec![0.0; n], vec![0.0; n]);
    q[d] = q0;
    qd[d] = qd0;
    let mut integrator = Integrator::new(method, step, n).unwrap();
    let mut system = Free(&mut plant);
    let steps = (duration / step).round() as usize;
    let (mut ts, mut qs, mut rates) = (vec![0.0], vec![q0], vec![qd0]);
    for k in 0..steps {
        let t = k as f64 * step;
        integrator.step(&mut system, t, &mut q, &mut qd).unwrap();
        ts.push(t + step);
        qs.push(q[d]);
        rates.push(qd[d]);
    }
    (ts, qs, rates)
}

#[test]
fn a_spring_damper_on_a_hinge_rings_at_its_closed_form_frequency_and_damping() {
    let model = hinge();
    let d = dof(&model, "hinge_x");
    let inertia = hinge_inertia(&model);
    let (k, c) = (25.0, 0.08);
    let omega = (k / inertia).sqrt();
    let zeta = c / (2.0 * (k * inertia).sqrt());
    let omega_d = omega * (1.0 - zeta * zeta).sqrt();
    let element = JointElement {
        dof: d,
        stiffness: k,
        damping: c,
        engagement: Engagement::Always { rest: 0.1 },
    };
    // Released at rest from 0.4 rad: x = q - rest = 0.3 e^{-zeta omega t} (cos omega_d t +
    // zeta omega / omega_d sin omega_d t). RK4 follows it to its own error; the trapezoidal
    // rule (the default, Newton with the plant's Jacobian) lags by its phase error
    // omega^3 h^2 t / 12 = 2.5e-4 rad at the end.
    let (x0, duration, step) = (0.3, 3.0, 1e-3);
    let exact = |t: f64| {
        x0 * (-zeta * omega * t).exp()
            * ((omega_d * t).cos() + zeta * omega / omega_d * (omega_d * t).sin())
    };
    let off = |ts: &[f64], qs: &[f64]| {
        ts.iter()
            .zip(qs)
            .map(|(&t, &q)| (q - 0.1 - exact(t)).abs())
            .fold(0.0f64, f64::max)
            / x0
    };
    let (ts, qs, _) = ring(element, 0.4, 0.0, duration, step, Method::Rk4);
    let worst = off(&ts, &qs);
    assert!(
        worst < 1e-8,
        "RK4: trajectory off by {worst:e} of the amplitude"
    );
    let (ts, qs, _) = ring(element, 0.4, 0.0, duration, step, Method::Trapezoidal);
    let worst = off(&ts, &qs);
    assert!(
        worst < 3e-4,
        "trapezoidal: trajectory off by {worst:e} of the amplitude"
    );
    // The measured period (upward zero crossings, interpolated) and the logarithmic decrement
    // of successive maxima.
    let x: Vec<f64> = qs.iter().map(|q| q - 0.1).collect();
    let crossings: Vec<f64> = (1..x.len())
        .filter(|&i| x[i - 1] < 0.0 && x[i] >= 0.0)
        .map(|i| ts[i - 1] + step * x[i - 1] / (x[i - 1] - x[i]))
        .collect();
    assert!(crossings.len() >= 3, "{crossings:?}");
    let period = (crossings[crossings.len() - 1] - crossings[0]) / (crossings.len() - 1) as f64;
    let measured_omega_d = 2.0 * std::f64::consts::PI / period;
    assert!(
        (measured_omega_d / omega_d - 1.0).abs() < 1e-4,
        "omega_d {measured_omega_d} against {omega_d}"
    );
    let peaks: Vec<f64> = (1..x.len() - 1)
        .filter(|&i| x[i] > x[i - 1] && x[i] >= x[i + 1] && x[i] > 0.0)
        .map(|i| x[i])
        .collect();
    assert!(peaks.len() >= 3, "{peaks:?}");
    let delta = (peaks[0] / peaks[peaks.len() - 1]).ln() / (peaks.len() - 1) as f64;
    let measured_zeta = delta / (4.0 * std::f64::consts::PI.powi(2) + delta * delta).sqrt();
    assert!(
        (measured_zeta / zeta - 1.0).abs() < 1e-2,
        "zeta {measured_zeta} against {zeta}"
    );
}

#[test]
fn a_one_sided_stop_returns_the_arm_after_half_a_period() {
    // A stop above 0.1 rad, spring alone: the arm coasts at 0.5 rad/s (zero gravity), meets
    // the stop at 0.2 s, stays engaged for half a period pi sqrt(I / k) and leaves at -0.5
    // rad/s; below the stop nothing acts.
    let model = hinge();
    let d = dof(&model, "hinge_x");
    let inertia = hinge_inertia(&model);
    let k = 10.0;
    let element = JointElement {
        dof: d,
        stiffness: k,
        damping: 0.0,
        engagement: Engagement::Beyond {
            below: None,
            above: Some(0.1),
            transition: 0.02,
        },
    };
    let step = 1e-4;
    let (ts, qs, rates) = ring(element, 0.0, 0.5, 1.0, step, Method::Trapezoidal);
    let engaged: Vec<usize> = (0..qs.len()).filter(|&i| qs[i] > 0.1).collect();
    let (first, last) = (engaged[0], engaged[engaged.len() - 1]);
    let contact = ts[last] - ts[first];
    let half_period = std::f64::consts::PI * (inertia / k).sqrt();
    assert!(
        (contact - half_period).abs() < 3.0 * step,
        "engaged for {contact} s, half a period {half_period} s"
    );
    assert!((ts[first] - 0.2).abs() < 2.0 * step, "met at {}", ts[first]);
    let out = rates[rates.len() - 1];
    assert!((out + 0.5).abs() < 1e-4, "leaves at {out} rad/s");
    // Free before and after: the rate constant.
    assert!(rates[..first].iter().all(|r| (r - 0.5).abs() < 1e-12));
    assert!(rates[last + 2..].iter().all(|r| (r - out).abs() < 1e-12));
}

#[test]
fn a_one_sided_element_is_continuous_at_its_threshold_and_its_derivatives_are_exact() {
    let e = JointElement {
        dof: 1,
        stiffness: 50.0,
        damping: 1.0,
        engagement: Engagement::Beyond {
            below: Some(-0.35),
            above: Some(0.2),
            transition: 0.02,
        },
    };
    for qd in [-3.0, 0.0, 2.0] {
        for threshold in [-0.35, 0.2] {
            let (a, _, _) = e.force(threshold - 1e-12, qd);
            let (b, _, _) = e.force(threshold + 1e-12, qd);
            assert!((a - b).abs() < 1e-9, "jump {a} -> {b} at {threshold}");
        }
        // Inside: nothing; beyond: a push back, its derivatives those of the formula.
        assert_eq!(e.force(0.0, qd), (0.0, 0.0, 0.0));
        for q in [-0.6, -0.36, 0.21, 0.5] {
            let (f, dq, dqd) = e.force(q, qd);
            let h = 1e-7;
            let num_q = (e.force(q + h, qd).0 - e.force(q - h, qd).0) / (2.0 * h);
            let num_qd = (e.force(q, qd + h).0 - e.force(q, qd - h).0) / (2.0 * h);
            assert!((dq - num_q).abs() < 1e-5, "q {q}: {dq} against {num_q}");
            assert!((dqd - num_qd).abs() < 1e-6, "q {q}: {dqd} against {num_qd}");
            if qd == 0.0 {
                assert!(f * q < 0.0, "q {q}: {f} does not push back");
            }
        }
    }
}

// ---------------------------------------------------------------------------------------------
// The plant with the KAFO.

#[test]
fn the_plant_s_jacobian_includes_the_elements_exactly() {
    // With the knee lock engaged (beyond its transition) and the ankle spring, the Jacobian's
    // columns of the knee and ankle differ from those without the elements by exactly
    // M^-1 e_d (-k) in q and M^-1 e_d (-c) in qd; the whole Jacobian agrees with central
    // differences of the forward dynamics, and with the tangent.
    let subject = default_floating_model().unwrap();
    let device = kafo(&subject);
    let model = device.apply(&subject);
    let n = model.dofs.len();
    let mut bare = InterpretedPlant::new(&model).unwrap();
    let mut plant = InterpretedPlant::new(&model)
        .unwrap()
        .with_elements(device.elements.clone())
        .unwrap();
    let mut rng = Lcg(3);
    let mut q: Vec<f64> = (0..n).map(|_| 0.3 * rng.next()).collect();
    let qd: Vec<f64> = (0..n).map(|_| rng.next()).collect();
    let tau: Vec<f64> = (0..n).map(|_| 5.0 * rng.next()).collect();
    let (knee, ankle) = (dof(&model, "right_knee_x"), dof(&model, "right_ankle_x"));
    q[knee] = -0.7;
    q[dof(&model, "left_knee_x")] = -0.36; // within the lock's transition
    q[ankle] = -0.2;
    let zeros = vec![0.0; n];
    let (mut jq, mut jqd) = (vec![0.0; n * n], vec![0.0; n * n]);
    let (mut bq, mut bqd) = (vec![0.0; n * n], vec![0.0; n * n]);
    plant.forward_jacobian(&q, &qd, &tau, &[], &zeros, &zeros, &mut jq, &mut jqd);
    // Without the elements, at the same forces as with them (so the accelerations agree).
    let mut passive = vec![0.0; n];
    plant.passive(&q, &qd, &mut passive);
    let total: Vec<f64> = (0..n).map(|i| tau[i] + passive[i]).collect();
    bare.forward_jacobian(&q, &qd, &total, &[], &zeros, &zeros, &mut bq, &mut bqd);
    for (d, k, c) in [(knee, 50.0, 1.0), (ankle, 30.0, 0.2)] {
        for (j, b, gain) in [(&jq, &bq, -k), (&jqd, &bqd, -c)] {
            let mut column = vec![0.0; n];
            column[d] = gain;
            bare.solve_mass(&q, &mut column);
            for i in 0..n {
                let e = (j[i * n + d] - b[i * n + d] - column[i]).abs();
                assert!(
                    e < 1e-10 * (1.0 + column[i].abs()),
                    "row {i} of DOF {d}: {e:e}"
                );
            }
        }
    }
    // Central differences of the forward dynamics.
    let at = (&q[..], &qd[..], &tau[..]);
    let worst = jacobian_against_differences(&mut plant, at, (&jq, &jqd), 1e-6);
    assert!(worst < 1e-5, "against central differences: {worst:e}");
    // The tangent along a direction equals the Jacobian times it.
    let dq: Vec<f64> = (0..n).map(|_| rng.next()).collect();
    let dqd: Vec<f64> = (0..n).map(|_| rng.next()).collect();
    assert_tangent_is_the_jacobian(&mut plant, at, (&jq, &jqd), (&dq, &dqd));
}

fn setup_with_kafo() -> (Model, Model, Device, ReferenceMotion) {
    let subject = default_floating_model().unwrap();
    let device = kafo(&subject);
    let model = device.apply(&subject);
    let (_, motion) = default_cycle(&model).unwrap();
    let reference = ReferenceMotion::from_cycle(&model, &motion, 100).unwrap();
    (subject, model, device, reference)
}

fn run_with(
    model: &Model,
    device: Option<&Device>,
    reference: &ReferenceMotion,
    controller: &Controller,
    duration: f64,
) -> TrackRun {
    let mut plant = InterpretedPlant::new(model).unwrap();
    if let Some(d) = device {
        plant = plant.with_elements(d.elements.clone()).unwrap();
    }
    let mut options = TrackOptions::new(reference, 1e-3);
    options.duration = duration;
    track(model, &mut plant, reference, controller, &options, |_| {}).unwrap()
}

/// RMS over the run of a DOF's values of `f(row index)`.
fn rms(run: &TrackRun, f: impl Fn(usize) -> f64) -> f64 {
    let rows = run.times.len();
    ((0..rows).map(|r| f(r).powi(2)).sum::<f64>() / rows as f64).sqrt()
}

#[test]
fn computed_torque_control_with_the_kafo_gives_controller_plus_device_the_reference_torques() {
    // The default cycle at 1 ms, c_P = 1e3: the errors those of computed torque control
    // without the device (tests/track.rs: below 1e-6 m, 1e-5 rad, 0.1 N, 0.05 Nm, 0.01 Nm),
    // and at each DOF of the device the controller's torque plus the device's equal to the
    // reference's inverse dynamics (of the subject with the parts) within the same 0.01 Nm.
    let (_, model, device, reference) = setup_with_kafo();
    let n = model.dofs.len();
    let run = run_with(
        &model,
        Some(&device),
        &reference,
        &Controller::computed_torque(1e3),
        2.0,
    );
    assert!(run.failure.is_none(), "{:?}", run.failure);
    let e = run.errors;
    assert!(e.translation < 1e-6 && e.angle < 1e-5, "{e:?}");
    assert!(e.force < 0.1 && e.moment < 0.05 && e.torque < 0.01, "{e:?}");
    for d in device.elements.dofs() {
        let name = &model.dofs[d].name;
        let k = |r: usize| r * n + d;
        let error = rms(&run, |r| {
            run.tau[k(r)] + run.device[k(r)] - run.tau_ref[k(r)]
        });
        let device_rms = rms(&run, |r| run.device[k(r)]);
        assert!(
            error < 0.01,
            "{name}: controller + device off by {error:e} Nm"
        );
        // The device does carry torque, which the controller's alone would miss.
        assert!(device_rms > 1.0, "{name}: the device's RMS {device_rms} Nm");
        let alone = rms(&run, |r| run.tau[k(r)] - run.tau_ref[k(r)]);
        assert!(alone > 100.0 * error, "{name}: {alone} against {error}");
    }
    // The device acts only at its DOFs.
    for r in 0..run.times.len() {
        for d in 0..n {
            if !device.elements.dofs().contains(&d) {
                assert_eq!(run.device[r * n + d], 0.0);
            }
        }
    }
}

#[test]
fn the_reference_s_inverse_dynamics_is_that_of_the_subject_with_the_parts() {
    // The reference's torques at the knees differ from the subject's alone by the parts'
    // inertia: the same motion, a heavier shank and foot.
    let (subject, model, _, reference) = setup_with_kafo();
    let n = model.dofs.len();
    let (mut with, mut without) = (
        InterpretedPlant::new(&model).unwrap(),
        InterpretedPlant::new(&subject).unwrap(),
    );
    let knee = dof(&model, "right_knee_x");
    let (mut a, mut b) = (vec![0.0; n], vec![0.0; n]);
    let mut worst = 0.0f64;
    for k in 0..reference.times.len() {
        let [q, qd, qdd] = reference.sample(k);
        with.inverse(q, qd, qdd, &[], &mut a);
        without.inverse(q, qd, qdd, &[], &mut b);
        worst = worst.max((a[knee] - b[knee]).abs());
    }
    assert!(
        worst > 1.0,
        "the parts change the knee torque by {worst} Nm at most"
    );
}

#[test]
fn joints_actuated_with_the_kafo_track_and_nothing_acts_on_the_base_but_the_reactions() {
    // Section 7.1.2 with the reference's reactions at the feet: the first 0.2 s complete, the
    // controller's torque plus the reactions' plus the device's is the reference's, the
    // controller gives the base nothing.
    let (_, model, device, reference) = setup_with_kafo();
    let n = model.dofs.len();
    let c = Underactuated::joints(&model, None, None, 1e3, [0.0; 3]).unwrap();
    let base = c.base().to_vec();
    let run = run_with(
        &model,
        Some(&device),
        &reference,
        &Controller::Underactuated(c),
        0.2,
    );
    assert!(run.failure.is_none(), "{:?}", run.failure);
    let e = run.errors;
    assert!(e.translation < 1e-4 && e.angle < 1e-4, "{e:?}");
    assert!(e.torque < 0.02, "{e:?}");
    for d in device.elements.dofs() {
        let k = |r: usize| r * n + d;
        let error = rms(&run, |r| {
            run.tau[k(r)] + run.external[k(r)] + run.device[k(r)] - run.tau_ref[k(r)]
        });
        assert!(error < 0.02, "{}: {error:e}", model.dofs[d].name);
    }
    for r in 0..run.times.len() {
        for &d in &base {
            assert_eq!(run.tau[r * n + d], 0.0);
        }
    }
}

#[test]
fn pd_with_feedforward_and_the_kafo_completes() {
    // Feedforward leaves to the device what it gives along the reference; the PD terms and the
    // plant's Jacobian (with the elements' -k, -c) keep the loop on the reference.
    let (_, model, device, reference) = setup_with_kafo();
    let pd = Controller::seed_pd(&model, 350.0, 1.0);
    let run = run_with(&model, Some(&device), &reference, &pd, 0.3);
    assert!(run.failure.is_none(), "{:?}", run.failure);
    assert!(run.errors.angle < 1e-3, "{:?}", run.errors);
}

// ---------------------------------------------------------------------------------------------
// Bad files.

fn errors(text: &str) -> String {
    let model = default_floating_model().unwrap();
    match Device::parse("bad.toml", text, &model) {
        Ok(_) => panic!("accepted:\n{text}"),
        Err(e) => e.to_string(),
    }
}

#[test]
fn a_device_in_another_ground_frame_than_the_models_is_refused() {
    // The KAFO's numbers are in the default skeleton's segment frames (Z up); the planar seed
    // model keeps OpenSim's (Y up), where the same com and axes would point elsewhere.
    let planar = gaitgen::load_spec("seed_planar.toml", include_str!("../data/seed_planar.toml"))
        .unwrap_or_else(|e| panic!("{e}"));
    let report = match Device::parse("kafo.toml", KAFO, &planar) {
        Ok(_) => panic!("the KAFO was read for an OpenSim-frame model"),
        Err(e) => e.to_string(),
    };
    for expected in [
        "error: kafo.toml:20:16: the device's numbers are in the `gaitgen` ground frame's \
         segment frames, and model `seed_planar` has the `opensim` ground frame",
        "hint: write the device's numbers in the model's segment frames and say so with \
         `ground_frame = \"opensim\"`",
    ] {
        assert!(
            report.contains(expected),
            "missing `{expected}` in\n{report}"
        );
    }
    // Without the key the file is taken to be in the default skeleton's frames.
    let unsaid = KAFO.replace("ground_frame = \"gaitgen\"\n", "");
    assert_ne!(unsaid, KAFO);
    let report = match Device::parse("kafo.toml", &unsaid, &planar) {
        Ok(_) => panic!("the KAFO was read for an OpenSim-frame model"),
        Err(e) => e.to_string(),
    };
    assert!(
        report.contains(
            "error: kafo.toml:1:1: the device's numbers are in the `gaitgen` ground \
             frame's (the default: the file has no `ground_frame`) segment frames"
        ),
        "{report}"
    );
    let model = default_floating_model().unwrap();
    let device = Device::parse("kafo.toml", &unsaid, &model).unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(device, kafo(&model));
    // Another frame said in the file is refused on the default skeleton, at its key.
    let report = errors(&KAFO.replace("\"gaitgen\"", "\"opensim\""));
    assert!(
        report.contains(
            "error: bad.toml:20:16: the device's numbers are in the `opensim` ground \
             frame's segment frames, and model"
        ),
        "{report}"
    );
    let report = errors(&KAFO.replace("\"gaitgen\"", "\"z-up\""));
    assert!(
        report.contains("error: bad.toml:20:16: unknown `ground_frame` \"z-up\""),
        "{report}"
    );
    assert!(
        report.contains("hint: the ground frames are `gaitgen`"),
        "{report}"
    );
}

#[test]
fn a_bad_device_file_is_reported_at_its_places() {
    let text = r#"name = "bad"
colour = "red"

[[attachment]]
segment = "right_shank"
mass = -0.5
com = [0.0, 0.0, -0.2]
inertia = [0.006, 0.006, 0.0015]

[[attachment]]
segment = "right_foot"
mass = 0.3
com = [0.0, 0.06, -0.06]
inertia = [0.001, 0.001, 0.003]

[[attachment]]
segment = "left_foot"
mass = 0.3
com = [0.0, 0.06, -0.06]
inertia = [[0.001, 0.002, 0.0], [0.002, 0.001, 0.0], [0.0, 0.0, 0.001]]

[[joint_element]]
dof = "right_kne_x"
stiffness = 40.0

[[joint_element]]
dof = "left_knee_x"
stifness = 40.0
"#;
    let report = errors(text);
    for expected in [
        "error: bad.toml:2:1: unknown key `colour` in the device file",
        "error: bad.toml:6:8: `mass` = -0.5 is out of range",
        "error: bad.toml:14:11: the `inertia` breaks the triangle inequality",
        "error: bad.toml:20:11: the `inertia` is not positive definite",
        "error: bad.toml:23:7: the model has no DOF `right_kne_x`",
        "hint: did you mean `right_knee_x`?",
        "error: bad.toml:28:1: unknown key `stifness` in `[[joint_element]]` 2",
        "hint: did you mean `stiffness`?",
        "error: bad.toml:26:1: `[[joint_element]]` 2 has no `stiffness`",
        "7 errors in bad.toml",
    ] {
        assert!(
            report.contains(expected),
            "missing `{expected}` in\n{report}"
        );
    }
}

#[test]
fn other_mistakes_are_refused_with_the_reason() {
    for (text, expected) in [
        (
            "[[attachment]]\nsegment = \"thigh\"\nmass = 1.0\ncom = [0.0, 0.0, 0.0]\ninertia = [0.1, 0.1, 0.1]\n",
            "the model has no segment `thigh`",
        ),
        (
            "[[joint_element]]\ndof = \"pelvis_tx\"\nstiffness = 1.0\n",
            "`pelvis_tx` is not a joint DOF",
        ),
        (
            "[[joint_element]]\ndof = \"rollover\"\nstiffness = 1.0\n",
            "`rollover` is not a joint DOF",
        ),
        (
            "[[joint_element]]\ndof = \"right_knee_x\"\nstiffness = 1.0\nrest = 0.1\nengage_below = -0.3\n",
            "`rest` beside `engage_above`",
        ),
        (
            "[[joint_element]]\ndof = \"right_knee_x\"\nstiffness = 1.0\nengage_below = 0.3\nengage_above = 0.1\n",
            "is not below `engage_above`",
        ),
        (
            "[[joint_element]]\ndof = \"right_knee_x\"\nstiffness = 1.0\ntransition = 0.1\n",
            "`transition` belongs to a one-sided element",
        ),
        (
            "[[joint_element]]\ndof = \"right_knee_x\"\nstiffness = 1.0\nengage_below = 0.3\ntransition = 0.0\n",
            "`transition` = 0 is out of range",
        ),
        (
            "[[joint_element]]\ndof = \"right_knee_x\"\nstiffness = 0.0\n",
            "neither stiffness nor damping",
        ),
        (
            "[[joint_element]]\ndof = \"right_knee_x\"\nstiffness = -3.0\n",
            "`stiffness` = -3 is out of range",
        ),
        (
            "[[joint_element]]\ndof = \"right_knee_x\"\nstiffness = nan\n",
            "`stiffness` must be a finite number",
        ),
        (
            "[[joint_element]]\ndof = 3\nstiffness = 1.0\n",
            "`dof` must be a string, found an integer",
        ),
        (
            "joint_element = 3\n",
            "`joint_element` must be an array of tables",
        ),
        (
            "[[attachment]]\nsegment = \"right_foot\"\nmass = 1.0\ncom = [0.0, 0.0, 0.0]\ninertia = [[0.1, 0.0], [0.0, 0.1]]\n",
            "a full `inertia` matrix must have 3 rows, found 2",
        ),
        (
            "[[attachment]]\nsegment = \"right_foot\"\nmass = 1.0\ncom = [0.0, 0.0, 50.0]\ninertia = [0.1, 0.1, 0.1]\n",
            "`com` [0.0, 0.0, 50.0] is out of range",
        ),
        (
            "name = \"nothing\"\n",
            "the device has no `[[attachment]]`, no `[[joint_element]]` and no `[[body]]`",
        ),
        ("[[attachment]\n", "invalid TOML"),
    ] {
        let report = errors(text);
        assert!(report.contains(expected), "`{expected}` not in\n{report}");
        assert!(report.contains("bad.toml"), "{report}");
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(300))]

    /// Whatever is cut out of the shipped file or put into it, reading it does not panic.
    #[test]
    fn no_text_makes_the_reader_panic(cut in 0usize..3000, len in 0usize..40, insert in ".{0,12}") {
        let model = default_floating_model().unwrap();
        let text = splice(KAFO, cut, len, &insert);
        let _ = Device::parse("fuzz.toml", &text, &model);
    }
}
