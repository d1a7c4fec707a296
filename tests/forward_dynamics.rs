//! The mass matrix, bias and forward dynamics of a floating phase, reference and generated,
//! on the default skeleton's floating phase (generated with every optional function)
//! and on `tests/models/floating_leg.toml` (non-diagonal inertias, tilted gravity, ZXY base):
//!
//! * `M` against the inverse dynamics with unit accelerations, column by column;
//! * `M` symmetric and positive definite (Cholesky) on the moved DOFs, zero on the idle one;
//! * `0.5 qd^T M qd` against the segments' kinetic energies, summed here from their motions;
//! * the bias against the inverse dynamics at zero acceleration;
//! * the inverse dynamics of the forward result give back `tau`;
//! * the generated functions against the reference, and in four lanes to the bit.

mod common;

use common::{Rng, default_floating, error, kinetic_energy, model, random_state, tau_of, wrenches};
use gaitgen::Model;
use gaitgen::dynamics::{Forward, Reference};
use nalgebra::DMatrix;

mod floating {
    #![allow(dead_code)]
    include!(concat!(env!("OUT_DIR"), "/salehi2017_floating.rs"));
}

const STATES: usize = 200;

fn models() -> Vec<(&'static str, Model)> {
    vec![
        ("default+floating", default_floating()),
        ("floating_leg", model("floating_leg")),
    ]
}

/// Random loads: forces up to 1.5 kN, points within 1.5 m, torques up to 40 N m.
fn random_loads(rng: &mut Rng, n: usize) -> Vec<[f64; 9]> {
    (0..n)
        .map(|_| {
            std::array::from_fn(|c| match c / 3 {
                0 => rng.uniform(-1500.0, 1500.0),
                1 => rng.uniform(-1.5, 1.5),
                _ => rng.uniform(-40.0, 40.0),
            })
        })
        .collect()
}

/// A random state with every angle within 1.2 rad of zero: three Euler angles are singular
/// where the middle one is pi/2, and `M` is singular there too.
fn random_floating_state(model: &Model, rng: &mut Rng) -> (Vec<f64>, Vec<f64>, Vec<f64>) {
    let (mut q, qd, qdd) = random_state(model, rng);
    let base = model.floating.as_ref().expect("a floating base");
    for (d, x) in q.iter_mut().enumerate() {
        if !(base.first_dof..base.first_dof + 3).contains(&d) {
            *x = rng.uniform(-1.2, 1.2);
        }
    }
    (q, qd, qdd)
}

#[test]
fn the_mass_matrix_is_the_inverse_dynamics_per_unit_acceleration() {
    for (name, model) in models() {
        let mut forward = Forward::new(&model).unwrap();
        let phase = forward.phase();
        let mut reference = Reference::new(&model);
        let n = model.dofs.len();
        let idle = model.rollover.dof;
        let mut rng = Rng::new(7);
        let (mut worst, mut worst_energy) = (0.0f64, 0.0f64);
        for _ in 0..STATES / 4 {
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
            // Positive definite on the moved DOFs.
            let moved: Vec<usize> = (0..n).filter(|&d| d != idle).collect();
            let sub = DMatrix::from_fn(moved.len(), moved.len(), |i, j| m[moved[i] * n + moved[j]]);
            assert!(
                sub.clone().cholesky().is_some(),
                "{name}: positive definite"
            );
            let min_eig = sub.symmetric_eigenvalues().min();
            assert!(min_eig > 0.0, "{name}: smallest eigenvalue {min_eig}");
            // Kinetic energy.
            let mqd: f64 = (0..n)
                .map(|i| (0..n).map(|j| qd[i] * m[i * n + j] * qd[j]).sum::<f64>())
                .sum();
            let mut qd_moved = qd.clone();
            qd_moved[idle] = 0.0;
            let ke = kinetic_energy(&model, &mut reference, phase, &q, &qd_moved);
            let mqd_moved: f64 = (0..n)
                .map(|i| {
                    (0..n)
                        .map(|j| qd_moved[i] * m[i * n + j] * qd_moved[j])
                        .sum::<f64>()
                })
                .sum();
            assert_eq!(mqd, mqd_moved, "the idle DOF carries no energy");
            let err = (0.5 * mqd - ke).abs() / ke;
            assert!(
                err < 1e-12,
                "{name}: 0.5 qd^T M qd = {} against {ke}",
                0.5 * mqd
            );
            worst_energy = worst_energy.max(err);
        }
        eprintln!("{name}: M against unit accelerations {worst:.1e}, energy {worst_energy:.1e}");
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
        let mut rng = Rng::new(11);
        let (mut worst, mut biggest, mut worst_qdd) = (0.0f64, 0.0f64, 0.0f64);
        for _ in 0..STATES {
            // Generalised forces of a random motion (accelerations up to 40 rad/s^2 or m/s^2),
            // which load every DOF as walking and running do; random forces of one size on
            // every DOF would accelerate the lightest segments by 1e8.
            let (q, qd, qdd_drawn) = random_floating_state(&model, &mut rng);
            let loads = random_loads(&mut rng, loads_n);
            let external = wrenches(&model, phase, &loads);
            let tau = tau_of(&mut reference, phase, &q, &qd, &qdd_drawn, Some(&external));
            let qdd = forward
                .forward_dynamics(&q, &qd, &tau, Some(&external))
                .unwrap()
                .to_vec();
            assert_eq!(qdd[idle], 0.0);
            biggest = biggest.max(qdd.iter().fold(0.0f64, |m, x| m.max(x.abs())));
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
                worst_qdd = worst_qdd.max(error(qdd[d], qdd_drawn[d]));
                worst = worst.max(err);
            }
            // The bias is the inverse dynamics at zero acceleration.
            let bias = forward.bias(&q, &qd, Some(&external)).unwrap().to_vec();
            let zero = vec![0.0; model.dofs.len()];
            assert_eq!(
                bias,
                tau_of(&mut reference, phase, &q, &qd, &zero, Some(&external))
            );
        }
        eprintln!(
            "{name}: ID(FD(tau)) against tau {worst:.1e}; FD(ID(qdd)) against qdd {worst_qdd:.1e} (largest |qdd| {biggest:.1e})"
        );
        // The accelerations only to the condition of M (light distal segments on a heavy trunk).
        assert!(worst_qdd < 1e-8, "{name}: accelerations {worst_qdd:e}");
    }
}

#[test]
fn the_reference_refuses_bad_input_and_models_without_a_floating_phase() {
    // A model without a floating phase: the default skeleton before its floating part.
    let text = generated_model::SKELETON_TOML;
    let stance_only = &text[..text.find("[floating_base]").expect("a floating base")];
    let stance_only = gaitgen::load_spec("stance_only", stance_only).unwrap();
    assert!(Forward::new(&stance_only).is_err());
    let model = default_floating();
    let mut forward = Forward::new(&model).unwrap();
    let n = model.dofs.len();
    assert!(forward.mass_matrix(&vec![0.0; n - 1]).is_err());
    let mut q = vec![0.0; n];
    q[3] = f64::NAN;
    assert!(forward.mass_matrix(&q).is_err());
    let ok = vec![0.0; n];
    assert!(forward.forward_dynamics(&ok, &ok, &q, None).is_err());
    assert!(forward.bias(&ok, &ok, Some(&[])).is_err());
}

/// The generated functions of the default skeleton with a floating pelvis against the
/// reference.
#[test]
fn the_generated_functions_agree_with_the_reference() {
    let model = default_floating();
    let mut forward = Forward::new(&model).unwrap();
    let phase = forward.phase();
    let n = model.dofs.len();
    let mut rng = Rng::new(3);
    let (mut worst_m, mut worst_b, mut worst_f) = (0.0f64, 0.0f64, 0.0f64);
    for _ in 0..STATES {
        let (q, qd, _) = random_state(&model, &mut rng);
        let tau = rng.vector(n, -300.0, 300.0);
        let loads = random_loads(&mut rng, 2);
        let external = wrenches(&model, phase, &loads);
        let (qa, qda, taua): (
            [f64; floating::DOFS],
            [f64; floating::DOFS],
            [f64; floating::DOFS],
        ) = (
            q.clone().try_into().unwrap(),
            qd.clone().try_into().unwrap(),
            tau.clone().try_into().unwrap(),
        );
        let la: [[f64; 9]; 2] = loads.clone().try_into().unwrap();
        let m = floating::floating_mass_matrix(&qa);
        let reference_m = forward.mass_matrix(&q).unwrap().to_vec();
        let scale = reference_m.iter().fold(1.0f64, |s, x| s.max(x.abs()));
        for i in 0..n {
            for j in 0..n {
                worst_m = worst_m.max((m[i][j] - reference_m[i * n + j]).abs() / scale);
            }
        }
        let b = floating::floating_bias(&qa, &qda, &la);
        let reference_b = forward.bias(&q, &qd, Some(&external)).unwrap().to_vec();
        for d in 0..n {
            worst_b = worst_b.max(error(b[d], reference_b[d]));
        }
        let f = floating::floating_forward_dynamics(&qa, &qda, &taua, &la);
        let reference_f = forward
            .forward_dynamics(&q, &qd, &tau, Some(&external))
            .unwrap()
            .to_vec();
        for d in 0..n {
            worst_f = worst_f.max(error(f[d], reference_f[d]));
        }
    }
    eprintln!(
        "generated against reference: M {worst_m:.1e}, bias {worst_b:.1e}, forward {worst_f:.1e}"
    );
    assert!(worst_m < 1e-13, "M {worst_m:e}");
    assert!(worst_b < 1e-12, "bias {worst_b:e}");
    assert!(worst_f < 1e-10, "forward {worst_f:e}");
}

/// The generated functions in four lanes (`wide::f64x4`, sine and cosine lane by lane through
/// the scalar kernel) equal four scalar calls to the bit.
impl floating::Scalar for wide::f64x4 {
    fn from_f64(x: f64) -> wide::f64x4 {
        wide::f64x4::splat(x)
    }
    fn sin_cos(self) -> (wide::f64x4, wide::f64x4) {
        let pairs = self.to_array().map(<f64 as floating::Scalar>::sin_cos);
        (
            wide::f64x4::from(pairs.map(|p| p.0)),
            wide::f64x4::from(pairs.map(|p| p.1)),
        )
    }
    fn div_if_loaded(num: wide::f64x4, den: wide::f64x4) -> wide::f64x4 {
        let (n, d) = (num.to_array(), den.to_array());
        wide::f64x4::from(std::array::from_fn::<f64, 4, _>(|k| {
            <f64 as floating::Scalar>::div_if_loaded(n[k], d[k])
        }))
    }
}

#[test]
fn four_lanes_equal_four_scalar_calls_to_the_bit() {
    use wide::f64x4;
    const N: usize = floating::DOFS;
    let model = default_floating();
    let mut rng = Rng::new(5);
    let mut states = Vec::new();
    for _ in 0..4 {
        let (q, qd, _) = random_floating_state(&model, &mut rng);
        let tau = rng.vector(N, -50.0, 50.0);
        let loads: [[f64; 9]; 2] = random_loads(&mut rng, 2).try_into().unwrap();
        states.push((q, qd, tau, loads));
    }
    let lanes = |f: &dyn Fn(usize) -> f64| f64x4::from([f(0), f(1), f(2), f(3)]);
    let q: [f64x4; N] = std::array::from_fn(|d| lanes(&|k| states[k].0[d]));
    let qd: [f64x4; N] = std::array::from_fn(|d| lanes(&|k| states[k].1[d]));
    let tau: [f64x4; N] = std::array::from_fn(|d| lanes(&|k| states[k].2[d]));
    let loads: [[f64x4; 9]; 2] =
        std::array::from_fn(|l| std::array::from_fn(|c| lanes(&|k| states[k].3[l][c])));
    let m = floating::floating_mass_matrix(&q);
    let b = floating::floating_bias(&q, &qd, &loads);
    let a = floating::floating_forward_dynamics(&q, &qd, &tau, &loads);
    for (k, (q, qd, tau, l)) in states.iter().enumerate() {
        let (q, qd, tau): ([f64; N], [f64; N], [f64; N]) = (
            q.clone().try_into().unwrap(),
            qd.clone().try_into().unwrap(),
            tau.clone().try_into().unwrap(),
        );
        let ms = floating::floating_mass_matrix(&q);
        let bs = floating::floating_bias(&q, &qd, l);
        let as_ = floating::floating_forward_dynamics(&q, &qd, &tau, l);
        for i in 0..N {
            assert_eq!(b[i].to_array()[k].to_bits(), bs[i].to_bits());
            assert_eq!(a[i].to_array()[k].to_bits(), as_[i].to_bits());
            for j in 0..N {
                assert_eq!(m[i][j].to_array()[k].to_bits(), ms[i][j].to_bits());
            }
        }
    }
}
