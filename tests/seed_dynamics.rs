//! The seed's two shipped models (`gaitgen/data/seed_planar.toml`, 12 segments and 14 DOFs;
//! `gaitgen/data/seed_3d.toml`, 18 segments and 57 DOFs) through the interpreted reference
//! (`gaitgen::dynamics`), on random states:
//!
//! * the floating phase's mass matrix is symmetric (to the bit) and positive definite on the
//!   moved DOFs, and `0.5 qd^T M qd` is the sum of the segments' kinetic energies, summed here
//!   from the reference kinematics' segment motions (1e-12);
//! * the inverse dynamics of the forward dynamics give `tau` back (1e-10), with random loads
//!   on the loaded feet;
//! * the planar model keeps everything in its plane: with loads in the plane, every joint's
//!   out-of-plane force (along Z) and moments (about X and Y) are zero, in the floating phase
//!   and in the stance phases, whose ground reactions have no out-of-plane part either;
//! * at rest in the zero pose every stance phase carries the weight.

mod common;

use common::{Rng, error, kinetic_energy, tau_of, wrenches};
use gaitgen::Model;
use gaitgen::dynamics::{Forward, Input, Reference};
use nalgebra::{DMatrix, Vector3};

const STATES: usize = 40;

fn shipped(name: &str) -> Model {
    let path = format!("{}/gaitgen/data/{name}.toml", env!("CARGO_MANIFEST_DIR"));
    gaitgen::load_spec_file(&path).unwrap_or_else(|e| panic!("{e}"))
}

fn models() -> Vec<(&'static str, Model)> {
    vec![
        ("seed_planar", shipped("seed_planar")),
        ("seed_3d", shipped("seed_3d")),
    ]
}

/// Translations within 1 m, angles within 1.2 rad (away from the X-Y-Z angles' singularity),
/// rates within 3 per s, accelerations within 20 per s^2.
fn random_state(model: &Model, rng: &mut Rng) -> (Vec<f64>, Vec<f64>, Vec<f64>) {
    let n = model.dofs.len();
    let q = (0..n)
        .map(|d| {
            let translation = model.is_translational(d)
                || model
                    .floating
                    .as_ref()
                    .is_some_and(|f| (f.first_dof..f.first_dof + 3).contains(&d));
            if translation {
                rng.uniform(-1.0, 1.0)
            } else {
                rng.uniform(-1.2, 1.2)
            }
        })
        .collect();
    (q, rng.vector(n, -3.0, 3.0), rng.vector(n, -20.0, 20.0))
}

/// Random loads (force up to 800 N, point within 1 m, torque up to 20 N m); `planar`: in the
/// X-Y plane (force and point without Z, torque about Z only).
fn random_loads(rng: &mut Rng, n: usize, planar: bool) -> Vec<[f64; 9]> {
    (0..n)
        .map(|_| {
            let mut l: [f64; 9] = std::array::from_fn(|c| match c / 3 {
                0 => rng.uniform(-800.0, 800.0),
                1 => rng.uniform(-1.0, 1.0),
                _ => rng.uniform(-20.0, 20.0),
            });
            if planar {
                for c in [2, 5, 6, 7] {
                    l[c] = 0.0;
                }
            }
            l
        })
        .collect()
}

#[test]
fn the_models_have_the_seeds_segments_dofs_and_mass() {
    for (name, model, segments, dofs, mass) in [
        ("seed_planar", shipped("seed_planar"), 12, 14, 84.0),
        ("seed_3d", shipped("seed_3d"), 18, 57, 85.0),
    ] {
        assert_eq!(model.segments.len(), segments, "{name}: segments");
        let forward = Forward::new(&model).unwrap();
        // Every DOF but the rollover's, which the floating phase leaves idle.
        assert_eq!(model.dofs.len(), dofs + 1, "{name}: DOFs");
        assert_eq!(forward.tree().len(), dofs, "{name}: moved DOFs");
        assert!(!forward.tree().order.contains(&model.rollover.dof));
        let total = model.total_mass();
        assert!((total - mass).abs() < 1e-12 * mass, "{name}: {total} kg");
        eprintln!("{name}: {segments} segments, {dofs} DOFs, {total} kg");
    }
    let planar = shipped("seed_planar");
    let base: Vec<&str> = planar
        .ground_joint()
        .unwrap()
        .dofs()
        .map(|d| planar.dofs[d].name.as_str())
        .collect();
    assert_eq!(base, ["hip_tx", "hip_ty", "trunk_angle"]);
    let three = shipped("seed_3d");
    let f = three.floating.as_ref().unwrap();
    assert_eq!(three.dofs[f.first_dof].name, "pelvis_tx");
    // 17 spherical joints besides the base.
    assert_eq!(
        three
            .joints()
            .filter(|(_, j)| j.dofs().count() == 3)
            .count(),
        17
    );
}

#[test]
fn the_mass_matrix_is_symmetric_positive_definite_and_gives_the_kinetic_energy() {
    for (name, model) in models() {
        let mut forward = Forward::new(&model).unwrap();
        let phase = forward.phase();
        let mut reference = Reference::new(&model);
        let n = model.dofs.len();
        let idle = model.rollover.dof;
        let moved: Vec<usize> = (0..n).filter(|&d| d != idle).collect();
        let mut rng = Rng::new(31);
        let (mut worst_energy, mut smallest) = (0.0f64, f64::INFINITY);
        for _ in 0..STATES {
            let (q, mut qd, _) = random_state(&model, &mut rng);
            qd[idle] = 0.0;
            let m = forward.mass_matrix(&q).unwrap().to_vec();
            for i in 0..n {
                for j in 0..n {
                    assert_eq!(m[i * n + j], m[j * n + i], "{name}: symmetric");
                }
            }
            let sub = DMatrix::from_fn(moved.len(), moved.len(), |i, j| m[moved[i] * n + moved[j]]);
            assert!(
                sub.clone().cholesky().is_some(),
                "{name}: positive definite"
            );
            let min_eig = sub.symmetric_eigenvalues().min();
            assert!(min_eig > 0.0, "{name}: smallest eigenvalue {min_eig}");
            smallest = smallest.min(min_eig);
            let mqd: f64 = (0..n)
                .map(|i| (0..n).map(|j| qd[i] * m[i * n + j] * qd[j]).sum::<f64>())
                .sum();
            let ke = kinetic_energy(&model, &mut reference, phase, &q, &qd);
            let err = (0.5 * mqd - ke).abs() / ke;
            assert!(
                err < 1e-12,
                "{name}: 0.5 qd^T M qd = {} against {ke}",
                0.5 * mqd
            );
            worst_energy = worst_energy.max(err);
        }
        eprintln!("{name}: energy {worst_energy:.1e}, smallest eigenvalue {smallest:.2e}");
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
        let mut rng = Rng::new(37);
        let (mut worst, mut worst_qdd) = (0.0f64, 0.0f64);
        for _ in 0..STATES {
            let (q, qd, qdd_drawn) = random_state(&model, &mut rng);
            let loads = random_loads(&mut rng, loads_n, false);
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
        }
        eprintln!("{name}: ID(FD(tau)) against tau {worst:.1e}; qdd {worst_qdd:.1e}");
        assert!(worst_qdd < 1e-8, "{name}: accelerations {worst_qdd:e}");
    }
}

/// The largest out-of-plane joint load (force along Z, moments about X and Y, in each
/// segment's frame, which turns about Z only) and ground reaction (force along Z, moments
/// about X and Y), relative to the largest in-plane one.
fn out_of_plane(model: &Model, output: &gaitgen::dynamics::Output<f64>) -> f64 {
    let (mut out, mut scale) = (0.0f64, 1.0f64);
    let loads = output
        .joint_force
        .iter()
        .zip(&output.joint_moment)
        .map(|(f, m)| (*f, *m))
        .chain(output.ground.iter().map(|g| (g.force, g.moment)));
    for (f, m) in loads {
        out = out.max(f.z.abs()).max(m.x.abs()).max(m.y.abs());
        scale = scale.max(f.x.abs()).max(f.y.abs()).max(m.z.abs());
    }
    assert_eq!(output.tau.len(), model.dofs.len());
    out / scale
}

#[test]
fn the_planar_model_stays_in_its_plane() {
    let model = shipped("seed_planar");
    let mut reference = Reference::new(&model);
    let mut rng = Rng::new(41);
    let mut worst = 0.0f64;
    for (phase, p) in model.phases.iter().enumerate() {
        for _ in 0..STATES / 4 {
            let (q, qd, qdd) = random_state(&model, &mut rng);
            let external = (p.name == "floating").then(|| {
                let loads = random_loads(&mut rng, p.supports.len(), true);
                wrenches(&model, phase, &loads)
            });
            let input = Input {
                q: &q,
                qd: &qd,
                qdd: &qdd,
                sta: rng.uniform(0.0, 1.0),
                external: external.as_deref(),
            };
            let output = reference.solve(phase, &input).unwrap().clone();
            let err = out_of_plane(&model, &output);
            assert!(err < 1e-13, "{}: out of the plane {err:e}", p.name);
            worst = worst.max(err);
        }
    }
    eprintln!("seed_planar: out-of-plane loads {worst:.1e} of the in-plane ones");
}

/// Standing still in the zero pose, in every stance phase (any STA), the feet's ground
/// reactions add up to the weight, straight up.
#[test]
fn at_rest_the_stance_phases_carry_the_weight() {
    for (name, model) in models() {
        let mut reference = Reference::new(&model);
        let n = model.dofs.len();
        let zero = vec![0.0; n];
        let g = Vector3::from(model.gravity);
        let weight = -g * model.total_mass();
        for (phase, p) in model.phases.iter().enumerate() {
            if p.name == "floating" {
                continue;
            }
            for sta in [0.0, 0.3, 1.0] {
                let input = Input {
                    q: &zero,
                    qd: &zero,
                    qdd: &zero,
                    sta,
                    external: None,
                };
                let output = reference.solve(phase, &input).unwrap();
                let total: Vector3<f64> = output.ground.iter().map(|r| r.force).sum();
                assert!(
                    (total - weight).norm() < 1e-12 * weight.norm(),
                    "{name}, {}: {total:?} against {weight:?}",
                    p.name
                );
            }
        }
    }
}
