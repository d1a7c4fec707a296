//! The mass matrix, bias and forward dynamics of a floating phase rooted at a general joint to
//! the ground (an imported OpenSim model: every joint general, offset frames, oblique axes,
//! knee translations that are splines of the knee angle), reference and generated, on
//! `tests/opensim/specs/gait23.toml` (the root's six-step `ground_pelvis`) and
//! `tests/opensim/specs/chain_custom.toml` (a three-DOF ground joint, a spline knee, an ankle
//! with a spline, a translation DOF and a fixed rotation), the other imported test models
//! (`chain_joints_a`, `chain_joints_b`, `osim3_chain`: OpenSim's other joint types, child
//! frames, linear and polynomial functions), and on `tests/models/general_legs.toml` given a
//! `[floating_base]` (ZXY) and a floating phase (general joints on a letter-axis base):
//!
//! * `M` against the inverse dynamics with unit accelerations, column by column (1e-12);
//! * `M` symmetric (to the bit) and positive definite on the moved DOFs, zero on the idle one;
//! * `0.5 qd^T M qd` against the segments' kinetic energies, summed here from the reference
//!   kinematics' segment velocities (1e-12);
//! * the bias is the inverse dynamics at zero acceleration, and the inverse dynamics of the
//!   forward result give back `tau` (1e-10);
//! * gait23's generated functions against the reference;
//! * gait23 against Pinocchio (CRBA through the chain rule for the coupled knees, RNEA, kinetic
//!   energy, forward dynamics): `tests/fixtures/pinocchio_gait23_forward.json`.
//!
//! The knees' splines are only smooth inside their knots: a DOF that drives a spline is drawn
//! within its splines' knots and within [-1.5, -0.1] rad (the knee angles' walking range).

mod common;

use common::{Rng, error, kinetic_energy, tau_of, wrenches};
use gaitgen::Model;
use gaitgen::dynamics::{Forward, Reference};
use gaitgen::model::{Amount, Function, JointKind};
use nalgebra::DMatrix;

mod gait23 {
    #![allow(dead_code, clippy::all)]
    include!(concat!(env!("OUT_DIR"), "/opensim_gait23.rs"));
}

const STATES: usize = 100;

fn spec(name: &str) -> Model {
    let path = format!(
        "{}/tests/opensim/specs/{name}.toml",
        env!("CARGO_MANIFEST_DIR")
    );
    gaitgen::load_spec_file(&path).unwrap_or_else(|e| panic!("{e}"))
}

/// `tests/models/general_legs.toml` (general joints under a free root, stance phases only)
/// with a `[floating_base]` and a floating phase appended: a letter-axis base carrying general
/// joints.
fn general_legs_floating() -> Model {
    let text = format!(
        "{}{}",
        include_str!("models/general_legs.toml"),
        r#"
[floating_base]
name = "ground_link1"
translations = ["link1_tx", "link1_ty", "link1_tz"]
axes = "ZXY"
rotations = ["link1_rz", "link1_rx", "link1_ry"]

[[phase]]
name = "floating"
kind = "floating"
loads = ["link3b", "link3"]
"#
    );
    gaitgen::load_spec("general_legs+floating", &text).unwrap_or_else(|e| panic!("{e}"))
}

fn models() -> Vec<(&'static str, Model)> {
    vec![
        ("gait23", spec("gait23")),
        ("chain_custom", spec("chain_custom")),
        ("chain_joints_a", spec("chain_joints_a")),
        ("chain_joints_b", spec("chain_joints_b")),
        ("osim3_chain", spec("osim3_chain")),
        ("general_legs+floating", general_legs_floating()),
    ]
}

/// Per DOF the range it is drawn from: within the knots of the splines it drives (and
/// [-1.5, -0.1]), translations within 0.5 m (the ground joint's within 1 m), every other angle
/// within 1.2 rad (the ground joint's Euler angles stay away from their singularity at pi/2).
fn ranges(model: &Model) -> Vec<(f64, f64)> {
    let mut r: Vec<(f64, f64)> = (0..model.dofs.len())
        .map(|d| {
            if model.is_translational(d) {
                (-0.5, 0.5)
            } else {
                (-1.2, 1.2)
            }
        })
        .collect();
    if let Some(j) = model.ground_joint() {
        for d in j.dofs().filter(|&d| model.is_translational(d)) {
            r[d] = (-1.0, 1.0);
        }
    }
    for (_, j) in model.joints() {
        let JointKind::General { index, .. } = j.kind else {
            continue;
        };
        for step in &model.general_joints[index].steps {
            if let Amount::Dof {
                dof,
                function: Function::Spline { index, .. },
            } = &step.amount
            {
                let x = &model.splines[*index].x;
                let d = j.first_dof + dof;
                let (lo, hi) = if r[d] == (-1.2, 1.2) {
                    (-1.5, -0.1)
                } else {
                    r[d]
                };
                r[d] = (lo.max(x[0] + 0.05), hi.min(x[x.len() - 1] - 0.05));
                assert!(r[d].0 < r[d].1, "{}: no range", model.dofs[d].name);
            }
        }
    }
    r
}

/// A random state: coordinates by [`ranges`], rates within 3 per s, accelerations within 20
/// per s^2.
fn random_state(model: &Model, rng: &mut Rng) -> (Vec<f64>, Vec<f64>, Vec<f64>) {
    let q = ranges(model)
        .into_iter()
        .map(|(a, b)| rng.uniform(a, b))
        .collect();
    let n = model.dofs.len();
    (q, rng.vector(n, -3.0, 3.0), rng.vector(n, -20.0, 20.0))
}

/// Random loads: forces up to 800 N, points within 1 m, torques up to 20 N m.
fn random_loads(rng: &mut Rng, n: usize) -> Vec<[f64; 9]> {
    (0..n)
        .map(|_| {
            std::array::from_fn(|c| match c / 3 {
                0 => rng.uniform(-800.0, 800.0),
                1 => rng.uniform(-1.0, 1.0),
                _ => rng.uniform(-20.0, 20.0),
            })
        })
        .collect()
}

#[test]
fn the_forward_dynamics_are_those_of_the_root_joint_to_the_ground() {
    let model = spec("gait23");
    let forward = Forward::new(&model).expect("gait23 has forward dynamics");
    let ground: Vec<usize> = model.ground_joint().unwrap().dofs().collect();
    assert_eq!(
        &forward.tree().order[..6],
        ground.as_slice(),
        "the ground joint's six DOFs come first"
    );
    assert_eq!(
        forward.tree().len(),
        model.dofs.len() - 1,
        "all but the rollover"
    );
    assert!(!forward.tree().order.contains(&model.rollover.dof));
}

#[test]
fn the_mass_matrix_is_the_inverse_dynamics_per_unit_acceleration() {
    for (name, model) in models() {
        let mut forward = Forward::new(&model).unwrap();
        let phase = forward.phase();
        let mut reference = Reference::new(&model);
        let n = model.dofs.len();
        let idle = model.rollover.dof;
        let mut rng = Rng::new(17);
        let (mut worst, mut worst_energy, mut smallest) = (0.0f64, 0.0f64, f64::INFINITY);
        for _ in 0..STATES / 2 {
            let (q, qd, _) = random_state(&model, &mut rng);
            let m = forward.mass_matrix(&q).unwrap().to_vec();
            let zero = vec![0.0; n];
            let rest = tau_of(&mut reference, phase, &q, &zero, &zero, None);
            for j in 0..n {
                let mut e = vec![0.0; n];
                e[j] = 1.0;
                let col = tau_of(&mut reference, phase, &q, &zero, &e, None);
                for i in 0..n {
                    let expected = col[i] - rest[i];
                    let err = error(m[i * n + j], expected);
                    assert!(
                        err < 1e-12,
                        "{name}: M[{}][{}] = {} against {expected}",
                        model.dofs[i].name,
                        model.dofs[j].name,
                        m[i * n + j]
                    );
                    worst = worst.max(err);
                    assert_eq!(m[i * n + j], m[j * n + i], "{name}: symmetric");
                }
            }
            assert!((0..n).all(|k| m[idle * n + k] == 0.0), "{name}: idle DOF");
            let moved: Vec<usize> = (0..n).filter(|&d| d != idle).collect();
            let sub = DMatrix::from_fn(moved.len(), moved.len(), |i, j| m[moved[i] * n + moved[j]]);
            assert!(
                sub.clone().cholesky().is_some(),
                "{name}: positive definite"
            );
            let min_eig = sub.symmetric_eigenvalues().min();
            assert!(min_eig > 0.0, "{name}: smallest eigenvalue {min_eig}");
            smallest = smallest.min(min_eig);
            let mut qd_moved = qd.clone();
            qd_moved[idle] = 0.0;
            let mqd: f64 = (0..n)
                .map(|i| {
                    (0..n)
                        .map(|j| qd_moved[i] * m[i * n + j] * qd_moved[j])
                        .sum::<f64>()
                })
                .sum();
            let ke = kinetic_energy(&model, &mut reference, phase, &q, &qd_moved);
            let err = (0.5 * mqd - ke).abs() / ke;
            assert!(
                err < 1e-12,
                "{name}: 0.5 qd^T M qd = {} against {ke}",
                0.5 * mqd
            );
            worst_energy = worst_energy.max(err);
        }
        eprintln!(
            "{name}: M against unit accelerations {worst:.1e}, energy {worst_energy:.1e}, smallest eigenvalue {smallest:.2e}"
        );
    }
}

#[test]
fn the_inverse_dynamics_of_the_forward_dynamics_give_back_tau() {
    for (name, model) in models() {
        let mut forward = Forward::new(&model).unwrap();
        let phase = forward.phase();
        let mut reference = Reference::new(&model);
        let idle = model.rollover.dof;
        let loads_n = model.phases[phase].supports.len();
        let mut rng = Rng::new(23);
        let (mut worst, mut worst_qdd) = (0.0f64, 0.0f64);
        for _ in 0..STATES {
            let (q, qd, qdd_drawn) = random_state(&model, &mut rng);
            let loads = random_loads(&mut rng, loads_n);
            let external = wrenches(&model, phase, &loads);
            let tau = tau_of(&mut reference, phase, &q, &qd, &qdd_drawn, Some(&external));
            let qdd = forward
                .forward_dynamics(&q, &qd, &tau, Some(&external))
                .unwrap()
                .to_vec();
            assert_eq!(qdd[idle], 0.0);
            let back = tau_of(&mut reference, phase, &q, &qd, &qdd, Some(&external));
            for d in (0..model.dofs.len()).filter(|&d| d != idle) {
                let err = error(back[d], tau[d]);
                assert!(
                    err < 1e-10,
                    "{name}: tau of `{}`: {} against {}",
                    model.dofs[d].name,
                    back[d],
                    tau[d]
                );
                worst = worst.max(err);
                worst_qdd = worst_qdd.max(error(qdd[d], qdd_drawn[d]));
            }
            let bias = forward.bias(&q, &qd, Some(&external)).unwrap().to_vec();
            let zero = vec![0.0; model.dofs.len()];
            assert_eq!(
                bias,
                tau_of(&mut reference, phase, &q, &qd, &zero, Some(&external)),
                "{name}: the bias is the inverse dynamics at zero acceleration"
            );
        }
        eprintln!(
            "{name}: ID(FD(tau)) against tau {worst:.1e}; FD(ID(qdd)) against qdd {worst_qdd:.1e}"
        );
        assert!(worst_qdd < 1e-8, "{name}: accelerations {worst_qdd:e}");
    }
}

/// gait23's generated `floating_mass_matrix`, `floating_bias` and `floating_forward_dynamics`
/// against the reference.
#[test]
fn the_generated_functions_agree_with_the_reference() {
    const N: usize = gait23::DOFS;
    let model = spec("gait23");
    let mut forward = Forward::new(&model).unwrap();
    let phase = forward.phase();
    assert_eq!(model.phases[phase].name, "floating");
    let n = model.dofs.len();
    assert_eq!(n, N);
    let mut rng = Rng::new(29);
    let (mut worst_m, mut worst_b, mut worst_f) = (0.0f64, 0.0f64, 0.0f64);
    for _ in 0..STATES {
        let (q, qd, _) = random_state(&model, &mut rng);
        let tau = rng.vector(n, -100.0, 100.0);
        let loads = random_loads(&mut rng, 2);
        let external = wrenches(&model, phase, &loads);
        let arr = |v: &[f64]| -> [f64; N] { v.try_into().unwrap() };
        let (qa, qda, taua) = (arr(&q), arr(&qd), arr(&tau));
        let la: [[f64; 9]; 2] = loads.clone().try_into().unwrap();
        let m = gait23::floating_mass_matrix(&qa);
        let reference_m = forward.mass_matrix(&q).unwrap().to_vec();
        let scale = reference_m.iter().fold(1.0f64, |s, x| s.max(x.abs()));
        for i in 0..n {
            for j in 0..n {
                worst_m = worst_m.max((m[i][j] - reference_m[i * n + j]).abs() / scale);
            }
        }
        let b = gait23::floating_bias(&qa, &qda, &la);
        let reference_b = forward.bias(&q, &qd, Some(&external)).unwrap().to_vec();
        for d in 0..n {
            worst_b = worst_b.max(error(b[d], reference_b[d]));
        }
        let f = gait23::floating_forward_dynamics(&qa, &qda, &taua, &la);
        let reference_f = forward
            .forward_dynamics(&q, &qd, &tau, Some(&external))
            .unwrap()
            .to_vec();
        for d in 0..n {
            worst_f = worst_f.max(error(f[d], reference_f[d]));
        }
    }
    eprintln!(
        "gait23 generated against reference: M {worst_m:.1e}, bias {worst_b:.1e}, forward {worst_f:.1e}"
    );
    assert!(worst_m < 1e-13, "M {worst_m:e}");
    assert!(worst_b < 1e-12, "bias {worst_b:e}");
    assert!(worst_f < 1e-10, "forward {worst_f:e}");
}

/// Against Pinocchio (`tests/fixtures/pinocchio_gait23_forward.json`, written by
/// `tools/pinref/imported_forward_fixture.py` from `gaitgen describe --json` of gait23; Pinocchio
/// is not needed to run this test): its CRBA through the chain rule `M = J^T M_pin J` (every
/// step a Pinocchio joint, the knees' spline translations driven by the knee angle, `J` the
/// steps' slopes), its RNEA at zero acceleration through `J^T` (the bias, with the measured
/// loads), its kinetic energy, and the forward dynamics solved from those; the reference and the
/// generated functions.
#[test]
fn the_mass_matrix_bias_and_forward_dynamics_agree_with_pinocchio() {
    const N: usize = gait23::DOFS;
    let model = spec("gait23");
    let f: serde_json::Value =
        serde_json::from_str(include_str!("fixtures/pinocchio_gait23_forward.json")).unwrap();
    assert_eq!(f["model"], "gait23");
    let names: Vec<&str> = model.dofs.iter().map(|d| d.name.as_str()).collect();
    let dofs: Vec<&str> = f["dofs"]
        .as_array()
        .unwrap()
        .iter()
        .map(|d| d.as_str().unwrap())
        .collect();
    assert_eq!(dofs, names, "the fixture's DOFs are the model's, in order");
    let mut forward = Forward::new(&model).unwrap();
    let phase = forward.phase();
    assert_eq!(f["phase"], model.phases[phase].name.as_str());
    let n = model.dofs.len();
    let (mut worst_m, mut worst_b, mut worst_e, mut worst_f, mut worst_g) =
        (0.0f64, 0.0f64, 0.0f64, 0.0f64, 0.0f64);
    let states = f["states"].as_array().unwrap();
    assert!(states.len() >= 20);
    let knee = model.dof_id("knee_angle_r").unwrap();
    let mut coupled = 0.0f64;
    for s in states {
        let (q, qd, tau) = (
            common::numbers(&s["q"]),
            common::numbers(&s["qd"]),
            common::numbers(&s["tau"]),
        );
        let loads: Vec<[f64; 9]> = s["loads"]
            .as_array()
            .unwrap()
            .iter()
            .map(|l| common::numbers(l).try_into().unwrap())
            .collect();
        let external = wrenches(&model, phase, &loads);
        let theirs_m: Vec<f64> = s["mass_matrix"]
            .as_array()
            .unwrap()
            .iter()
            .flat_map(common::numbers)
            .collect();
        let m = forward.mass_matrix(&q).unwrap().to_vec();
        let scale = theirs_m.iter().fold(1.0f64, |a, x| a.max(x.abs()));
        for (k, (&ours, &theirs)) in m.iter().zip(&theirs_m).enumerate() {
            let e = (ours - theirs).abs() / scale;
            assert!(
                e < 1e-12,
                "M[{}][{}] = {ours} against Pinocchio's {theirs}",
                names[k / n],
                names[k % n]
            );
            worst_m = worst_m.max(e);
        }
        // The knee's diagonal entry carries the splines' slopes: the comparison covers them.
        coupled = coupled.max(m[knee * n + knee]);
        let mqd: f64 = (0..n)
            .map(|i| (0..n).map(|j| qd[i] * m[i * n + j] * qd[j]).sum::<f64>())
            .sum();
        let ke = s["kinetic_energy"].as_f64().unwrap();
        worst_e = worst_e.max((0.5 * mqd - ke).abs() / ke);
        let theirs_b = common::numbers(&s["bias"]);
        let b = forward.bias(&q, &qd, Some(&external)).unwrap().to_vec();
        let scale = theirs_b.iter().fold(1.0f64, |a, x| a.max(x.abs()));
        for (d, (&ours, &theirs)) in b.iter().zip(&theirs_b).enumerate() {
            let e = (ours - theirs).abs() / scale;
            assert!(e < 1e-12, "bias of `{}`: {ours} against {theirs}", names[d]);
            worst_b = worst_b.max(e);
        }
        let theirs_f = common::numbers(&s["qdd"]);
        let qdd = forward
            .forward_dynamics(&q, &qd, &tau, Some(&external))
            .unwrap()
            .to_vec();
        let scale = theirs_f.iter().fold(1.0f64, |a, x| a.max(x.abs()));
        for (d, (&ours, &theirs)) in qdd.iter().zip(&theirs_f).enumerate() {
            let e = (ours - theirs).abs() / scale;
            assert!(e < 1e-9, "qdd of `{}`: {ours} against {theirs}", names[d]);
            worst_f = worst_f.max(e);
        }
        let arr = |v: &[f64]| -> [f64; N] { v.try_into().unwrap() };
        let la: [[f64; 9]; 2] = loads.clone().try_into().unwrap();
        let generated = gait23::floating_forward_dynamics(&arr(&q), &arr(&qd), &arr(&tau), &la);
        for (&ours, &theirs) in generated.iter().zip(&theirs_f) {
            worst_g = worst_g.max((ours - theirs).abs() / scale);
        }
    }
    assert!(coupled > 0.0);
    assert!(worst_e < 1e-12, "kinetic energy {worst_e:e}");
    assert!(worst_g < 1e-9, "generated forward dynamics {worst_g:e}");
    eprintln!(
        "gait23 against Pinocchio, {} states: M {worst_m:.1e}, bias {worst_b:.1e}, kinetic energy {worst_e:.1e}, qdd {worst_f:.1e} (generated {worst_g:.1e})",
        states.len()
    );
}
