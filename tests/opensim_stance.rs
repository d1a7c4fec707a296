//! The stance phases `gaitgen import` writes for an OpenSim model (`tests/opensim/specs/
//! gait23.toml`, in OpenSim's ground frame: Y up, the rollover about Z), checked against the
//! same model's floating phase, whose agreement with OpenSim itself is checked in
//! `opensim_fixtures.rs`: a stance state's pelvis motion turned into the floating base's
//! coordinates, with the stance phase's ground reactions as the measured loads, leaves no
//! residual and the same generalised forces. Also: static standing puts each centre of pressure
//! under the centre of mass on the Y = 0 plane, and joint power is the rate of change of energy.

mod common;

use common::*;
use gaitgen::Model;
use gaitgen::dynamics::{Input, Reference, Wrench};
use gaitgen::model::GroundFrame;
use gaitgen::spec::PhaseKind;
use nalgebra::{Matrix3, Vector3};

fn spec_text() -> String {
    let path = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/tests/opensim/specs/gait23.toml"
    );
    std::fs::read_to_string(path).unwrap()
}

/// gait23 with the floating phase's loads on the rollover feet (the toes), where the stance
/// phases' ground reactions act.
fn gait23_loaded_at_the_toes() -> Model {
    let text = spec_text().replace(
        "loads = [\"calcn_r\", \"calcn_l\"]",
        "loads = [\"toes_r\", \"toes_l\"]",
    );
    gaitgen::load_spec("gait23", &text).unwrap_or_else(|e| panic!("{e}"))
}

/// A state within the knee splines' knots and the joints' usual range.
fn state(model: &Model, rng: &mut Rng) -> (Vec<f64>, Vec<f64>, Vec<f64>) {
    let n = model.dofs.len();
    let mut q = rng.vector(n, -0.4, 0.4);
    for (d, dof) in model.dofs.iter().enumerate() {
        if dof.name.starts_with("knee_angle") {
            q[d] = rng.uniform(-1.5, -0.1);
        }
    }
    (q, rng.vector(n, -2.0, 2.0), rng.vector(n, -8.0, 8.0))
}

fn rz(a: f64) -> Matrix3<f64> {
    let (s, c) = a.sin_cos();
    Matrix3::new(c, -s, 0.0, s, c, 0.0, 0.0, 0.0, 1.0)
}
fn rx(a: f64) -> Matrix3<f64> {
    let (s, c) = a.sin_cos();
    Matrix3::new(1.0, 0.0, 0.0, 0.0, c, -s, 0.0, s, c)
}
fn ry(a: f64) -> Matrix3<f64> {
    let (s, c) = a.sin_cos();
    Matrix3::new(c, 0.0, s, 0.0, 1.0, 0.0, -s, 0.0, c)
}

/// The pelvis's motion (ground <- pelvis rotation `r`, origin `p`, and in the pelvis frame the
/// angular velocity `w` and acceleration `dw`, the origin's velocity `v` and acceleration
/// minus gravity `a`) as the coordinates of gait23's `ground_pelvis`: translations along the
/// ground axes, then `R = Rz(tilt) Rx(list) Ry(rotation)`. Returns (q, qd, qdd) of
/// [tilt, list, rotation, tx, ty, tz].
fn ground_pelvis(
    m: &gaitgen::dynamics::rnea::BodyMotion<f64>,
    gravity: Vector3<f64>,
) -> ([f64; 6], [f64; 6], [f64; 6]) {
    let r = m.rotation;
    // R = Rz(a) Rx(b) Ry(c): row Z is (-cb sc, sb, cb cc); R01 = -sa cb, R11 = ca cb.
    let b = r[(2, 1)].asin();
    let c = (-r[(2, 0)]).atan2(r[(2, 2)]);
    let a = (-r[(0, 1)]).atan2(r[(1, 1)]);
    assert!(
        (rz(a) * rx(b) * ry(c) - r).norm() < 1e-13,
        "angles of the pelvis"
    );
    let (sb, cb) = b.sin_cos();
    let (sc, cc) = c.sin_cos();
    // Body angular velocity w = E [da, db, dc]: the columns Ry^T Rx^T ez, Ry^T ex, ey.
    let e = Matrix3::new(-sc * cb, cc, 0.0, sb, 0.0, 1.0, cc * cb, sc, 0.0);
    let rates = e.try_inverse().expect("away from gimbal lock") * m.w;
    let (da, db, dc) = (rates[0], rates[1], rates[2]);
    // dw = E dd + (dE/dt) d.
    let de_col_a = Vector3::new(
        -cc * cb * dc + sc * sb * db,
        cb * db,
        -sc * cb * dc - cc * sb * db,
    );
    let de_col_b = Vector3::new(-sc * dc, 0.0, cc * dc);
    let acc = e.try_inverse().unwrap() * (m.dw - de_col_a * da - de_col_b * db);
    let v = r * m.v;
    let dv = r * m.a + gravity;
    (
        [a, b, c, m.position.x, m.position.y, m.position.z],
        [da, db, dc, v.x, v.y, v.z],
        [acc[0], acc[1], acc[2], dv.x, dv.y, dv.z],
    )
}

#[test]
fn the_imported_spec_has_stance_phases_in_opensims_frame() {
    let model = gait23_loaded_at_the_toes();
    assert_eq!(model.ground_frame, GroundFrame::OpenSim);
    let kinds: Vec<(&str, PhaseKind)> = model
        .phases
        .iter()
        .map(|p| (p.name.as_str(), p.kind))
        .collect();
    assert_eq!(
        kinds,
        [
            ("floating", PhaseKind::Floating),
            ("right_double_stance", PhaseKind::DoubleStance),
            ("right_single_stance", PhaseKind::SingleStance),
            ("left_double_stance", PhaseKind::DoubleStance),
            ("left_single_stance", PhaseKind::SingleStance),
        ]
    );
    let cop: Vec<String> = gaitgen::dynamics::columns::output_columns(&model)
        .into_iter()
        .filter(|c| c.starts_with("cop.toes_r"))
        .collect();
    assert_eq!(cop, ["cop.toes_r.x", "cop.toes_r.z"]);
}

#[test]
fn stance_phases_equal_the_floating_phase_loaded_with_their_ground_reactions() {
    let model = gait23_loaded_at_the_toes();
    let g = Vector3::from(model.gravity);
    let weight = model.total_mass() * g.norm();
    let pelvis: Vec<usize> = [
        "pelvis_tilt",
        "pelvis_list",
        "pelvis_rotation",
        "pelvis_tx",
        "pelvis_ty",
        "pelvis_tz",
    ]
    .map(|n| model.dof_id(n).unwrap())
    .to_vec();
    let floating = model.phase_id("floating").unwrap();
    let mut stance = Reference::new(&model);
    let mut float = Reference::new(&model);
    let mut rng = Rng::new(23);
    let (mut worst_tau, mut worst_residual) = (0.0f64, 0.0f64);
    for (p, phase) in model.phases.iter().enumerate() {
        if phase.kind == PhaseKind::Floating {
            continue;
        }
        for _ in 0..40 {
            let (q, qd, qdd) = state(&model, &mut rng);
            let sta = if phase.kind == PhaseKind::DoubleStance {
                rng.uniform(0.0, 1.0)
            } else {
                0.0
            };
            let input = Input {
                q: &q,
                qd: &qd,
                qdd: &qdd,
                sta,
                external: None,
            };
            let out = stance.solve(p, &input).unwrap().clone();
            for &d in &pelvis {
                assert_eq!(
                    out.tau[d], 0.0,
                    "a stance phase leaves the ground joint idle"
                );
            }
            let root = model.root();
            let (pq, pqd, pqdd) = ground_pelvis(&stance.workspace().motion[root], g);
            let (mut fq, mut fqd, mut fqdd) = (q.clone(), qd.clone(), qdd.clone());
            for (k, &d) in pelvis.iter().enumerate() {
                (fq[d], fqd[d], fqdd[d]) = (pq[k], pqd[k], pqdd[k]);
            }
            let mut loads = vec![Wrench::zero(); model.segments.len()];
            for &s in &phase.supports {
                let gr = &out.ground[model.rollover.foot_index(s).unwrap()];
                loads[s] = Wrench {
                    force: gr.force,
                    moment: gr.moment,
                };
            }
            let back = float
                .solve(
                    floating,
                    &Input {
                        q: &fq,
                        qd: &fqd,
                        qdd: &fqdd,
                        sta: 0.0,
                        external: Some(&loads),
                    },
                )
                .unwrap();
            let scale = out.tau.iter().fold(1.0f64, |m, t| m.max(t.abs()));
            for (d, dof) in model.dofs.iter().enumerate() {
                if pelvis.contains(&d) {
                    // The residuals: forces (N) and moments (Nm), against body weight.
                    let r = back.tau[d].abs() / weight;
                    worst_residual = worst_residual.max(r);
                    assert!(
                        r < 1e-11,
                        "{}: residual {} {}",
                        phase.name,
                        dof.name,
                        back.tau[d]
                    );
                } else if d != model.rollover.dof {
                    let e = (back.tau[d] - out.tau[d]).abs() / scale;
                    worst_tau = worst_tau.max(e);
                    assert!(
                        e < 1e-11,
                        "{}: {} stance {} floating {}",
                        phase.name,
                        dof.name,
                        out.tau[d],
                        back.tau[d]
                    );
                }
            }
        }
    }
    println!("worst: tau {worst_tau:e} of the largest, residual {worst_residual:e} BW");
}

#[test]
fn static_standing_puts_each_centre_of_pressure_under_the_centre_of_mass() {
    let model = gait23_loaded_at_the_toes();
    let g = Vector3::from(model.gravity);
    let zeros = vec![0.0; model.dofs.len()];
    let mut r = Reference::new(&model);
    let mut rng = Rng::new(5);
    for (p, phase) in model.phases.iter().enumerate() {
        if phase.kind == PhaseKind::Floating {
            continue;
        }
        for _ in 0..20 {
            let (q, _, _) = state(&model, &mut rng);
            let sta = rng.uniform(0.0, 1.0);
            let out = solve(&mut r, p, &q, &zeros, &zeros, sta);
            // The weight's line of action meets the ground plane Y = 0 at (x, z).
            let c = body_com(&model, r.workspace());
            let expected = c - g * (c.y / g.y);
            let total: Vector3<f64> = out.ground.iter().map(|gr| gr.force).sum();
            assert!((total + g * model.total_mass()).norm() < 1e-9, "{total}");
            for &s in &phase.supports {
                let gr = &out.ground[model.rollover.foot_index(s).unwrap()];
                if gr.force.y.abs() < 1e-6 {
                    continue;
                }
                let err = (gr.cop[0] - expected.x).hypot(gr.cop[1] - expected.z);
                assert!(
                    err < 1e-11,
                    "{}: COP {:?} vs {expected}",
                    phase.name,
                    gr.cop
                );
            }
        }
    }
}

#[test]
fn joint_power_equals_the_rate_of_change_of_energy_in_single_stance() {
    let model = gait23_loaded_at_the_toes();
    let mut r = Reference::new(&model);
    let mut rng = Rng::new(6);
    for (p, phase) in model.phases.iter().enumerate() {
        if phase.kind != PhaseKind::SingleStance {
            continue;
        }
        for _ in 0..10 {
            // q(t) = q0 + v t + a t^2 / 2 about t = 0, within the splines' knots.
            let (q0, v, a) = state(&model, &mut rng);
            let at = |t: f64| -> (Vec<f64>, Vec<f64>, Vec<f64>) {
                let q = (0..q0.len()).map(|i| q0[i] + v[i] * t + 0.5 * a[i] * t * t);
                let qd = (0..q0.len()).map(|i| v[i] + a[i] * t);
                (q.collect(), qd.collect(), a.clone())
            };
            let de = derivative(1e-4, |t| {
                let (q, qd, qdd) = at(t);
                solve(&mut r, p, &q, &qd, &qdd, 0.0);
                energy(&model, r.workspace())
            });
            let out = solve(&mut r, p, &q0, &v, &a, 0.0);
            let power: f64 = out.tau.iter().zip(&v).map(|(t, v)| t * v).sum();
            let scale: f64 = out.tau.iter().zip(&v).map(|(t, v)| (t * v).abs()).sum();
            let err = (power - de).abs() / scale;
            assert!(
                err < 1e-7,
                "{}: power {power} vs dE/dt {de}: {err:e}",
                phase.name
            );
        }
    }
}

/// In OpenSim's frame the stance foot turns about the ground's Z by the rollover angle, and its
/// rocker rolls without slip on Y = 0: the rocker's centre at height r, moved by -r t along X.
#[test]
fn the_stance_foot_rolls_about_z_on_its_rocker() {
    use gaitgen::model::AnkleProfile;
    let model = gait23_loaded_at_the_toes();
    let mut r = Reference::new(&model);
    let mut rng = Rng::new(7);
    for (p, phase) in model.phases.iter().enumerate() {
        if phase.kind == PhaseKind::Floating {
            continue;
        }
        let foot = model.rollover.foot_index(phase.stance).unwrap();
        let AnkleProfile::Rocker { radius, centre } = &model.rollover.feet[foot].profile else {
            panic!("the importer writes rockers");
        };
        let radius = radius.nominal(&model);
        let centre = Vector3::from(centre.map(|c| c.nominal(&model)));
        for _ in 0..10 {
            let (mut q, qd, _) = state(&model, &mut rng);
            let t = rng.uniform(-0.5, 0.5);
            q[model.rollover.dof] = t;
            let ws = r.kinematics(p, &q, &qd).unwrap();
            let m = &ws.motion[phase.stance];
            assert!((m.rotation - rz(t)).norm() < 1e-15, "{}", phase.name);
            let c = m.position + m.rotation * centre;
            assert!(
                (c - Vector3::new(-radius * t, radius, 0.0)).norm() < 1e-15,
                "{c}"
            );
            // The contact point, under the centre, does not slip: the foot's velocity there is 0.
            let contact = c - Vector3::new(0.0, radius, 0.0);
            let w = m.rotation * m.w;
            let v = m.rotation * m.v + w.cross(&(contact - m.position));
            assert!(
                v.norm() < 1e-12 * (1.0 + w.norm()),
                "{}: slips at {v}",
                phase.name
            );
        }
    }
}
