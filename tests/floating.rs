//! The floating phase (the anatomical root on a free six-DOF joint, measured loads as inputs)
//! against what needs no second implementation: the stance phases, whose ground reactions fed
//! back as measured loads leave zero residuals and the same joint loads; and power.

mod common;

use common::{Rng, Trajectory, derivative, energy, random_state};
use gaitgen::Model;
use gaitgen::dynamics::joint::rotation_joint;
use gaitgen::dynamics::{Input, Output, Reference, Wrench};
use gaitgen::model::AxisSeq;
use gaitgen::spec::PhaseKind;
use nalgebra::{Matrix3, Vector3};

/// The default skeleton with a floating pelvis and a floating phase whose measured loads act
/// on the feet.
const FLOATING: &str = r#"
[floating_base]
name = "ground_pelvis"
translations = ["pelvis_tx", "pelvis_ty", "pelvis_tz"]
axes = "XYZ"
rotations = ["pelvis_tilt", "pelvis_list", "pelvis_rotation"]

[[phase]]
name = "floating"
kind = "floating"
loads = ["right_foot", "left_foot"]
"#;

fn floating_model() -> Model {
    let text = format!("{}{FLOATING}", generated_model::SKELETON_TOML);
    gaitgen::load_spec("default+floating", &text).unwrap_or_else(|e| panic!("{e}"))
}

fn solve(
    r: &mut Reference,
    phase: usize,
    (q, qd, qdd): (&[f64], &[f64], &[f64]),
    sta: f64,
    external: Option<&[Wrench<f64>]>,
) -> Output<f64> {
    let input = Input {
        q,
        qd,
        qdd,
        sta,
        external,
    };
    r.solve(phase, &input)
        .unwrap_or_else(|e| panic!("{e}"))
        .clone()
}

/// X-Y-Z angles of `R = R_X(a) R_Y(b) R_Z(c)`.
fn xyz_angles(r: &Matrix3<f64>) -> [f64; 3] {
    [
        (-r[(1, 2)]).atan2(r[(2, 2)]),
        r[(0, 2)].clamp(-1.0, 1.0).asin(),
        (-r[(0, 1)]).atan2(r[(0, 0)]),
    ]
}

/// The floating base's coordinates, velocities and accelerations that put the root where the
/// stance kinematics put it: position, rotation, angular velocity and acceleration (root
/// frame), velocity and acceleration less gravity (root frame).
fn floating_state(
    axes: &AxisSeq,
    rotation: &Matrix3<f64>,
    position: Vector3<f64>,
    [w, dw, v, a]: [Vector3<f64>; 4],
    gravity: Vector3<f64>,
) -> [[f64; 6]; 3] {
    let angles = xyz_angles(rotation);
    let at = |qd: [f64; 3], qdd: [f64; 3]| rotation_joint(axes, &angles, &qd, &qdd);
    let jm = at([0.0; 3], [0.0; 3]);
    assert!(
        (jm.rotation - rotation).norm() < 1e-12,
        "the angles rebuild R"
    );
    let basis = Matrix3::from_columns(&jm.axes);
    let rates = basis
        .lu()
        .solve(&(rotation * w))
        .expect("away from gimbal lock");
    let rates = [rates.x, rates.y, rates.z];
    let bias = at(rates, [0.0; 3]).dw;
    let accel = basis
        .lu()
        .solve(&(rotation * dw - bias))
        .expect("away from gimbal lock");
    let (pd, pdd) = (rotation * v, rotation * a + gravity);
    [
        [
            position.x, position.y, position.z, angles[0], angles[1], angles[2],
        ],
        [pd.x, pd.y, pd.z, rates[0], rates[1], rates[2]],
        [pdd.x, pdd.y, pdd.z, accel.x, accel.y, accel.z],
    ]
}

#[test]
fn measured_stance_reactions_leave_no_residual_and_the_same_joint_loads() {
    let model = floating_model();
    let base = model.floating.clone().expect("a floating base");
    let floating = model.phase_id("floating").unwrap();
    let root = model.root();
    let g = Vector3::from(model.gravity);
    let weight = model.total_mass() * g.norm();
    let mut r = Reference::new(&model);
    let mut rng = Rng::new(11);
    let mut worst = [0.0f64; 3];
    for (p, phase) in model.phases.iter().enumerate() {
        if phase.kind == PhaseKind::Floating {
            continue;
        }
        for _ in 0..40 {
            let (mut q, mut qd, mut qdd) = random_state(&model, &mut rng);
            // Keep the pelvis's pitch and roll away from gimbal lock by bounded angles.
            for x in q.iter_mut() {
                *x *= 0.4;
            }
            let sta = if phase.kind == PhaseKind::DoubleStance {
                rng.uniform(0.0, 1.0)
            } else {
                0.0
            };
            let stance = solve(&mut r, p, (&q, &qd, &qdd), sta, None);
            let m = r.workspace().motion[root];
            let [fq, fqd, fqdd] = floating_state(
                &base.rotation,
                &m.rotation,
                m.position,
                [m.w, m.dw, m.v, m.a],
                g,
            );
            for (k, d) in base.dofs().enumerate() {
                (q[d], qd[d], qdd[d]) = (fq[k], fqd[k], fqdd[k]);
            }
            let mut external = vec![Wrench::zero(); model.segments.len()];
            for (i, foot) in model.rollover.feet.iter().enumerate() {
                external[foot.segment] = Wrench {
                    force: stance.ground[i].force,
                    moment: stance.ground[i].moment,
                };
            }
            let out = solve(&mut r, floating, (&q, &qd, &qdd), 0.0, Some(&external));
            // The residuals: forces in N, moments in Nm about the pelvis, per body weight
            // (moments per body weight times a metre).
            let residual = base.dofs().map(|d| out.tau[d].abs()).fold(0.0, f64::max) / weight;
            worst[0] = worst[0].max(residual);
            assert!(residual < 1e-9, "{}: residual {residual:e} BW", phase.name);
            let scale = stance
                .joint_force
                .iter()
                .chain(&stance.joint_moment)
                .map(|v| v.norm())
                .fold(weight, f64::max);
            for (b, j) in model.joints() {
                let e = (out.joint_force[b] - stance.joint_force[b])
                    .norm()
                    .max((out.joint_moment[b] - stance.joint_moment[b]).norm())
                    / scale;
                worst[1] = worst[1].max(e);
                assert!(e < 1e-9, "{}: joint {}: {e:e}", phase.name, j.name);
                for d in j.dofs() {
                    let e = (out.tau[d] - stance.tau[d]).abs() / scale;
                    worst[2] = worst[2].max(e);
                    assert!(
                        e < 1e-9,
                        "{}: tau {}: {e:e}",
                        phase.name,
                        model.dofs[d].name
                    );
                }
            }
            // The measured loads come out as the feet's ground reactions.
            for (a, b) in out.ground.iter().zip(&stance.ground) {
                assert!((a.force - b.force).norm() <= 1e-12 * weight);
            }
        }
    }
    println!(
        "worst: residual {:e} BW, joint loads {:e}, tau {:e}",
        worst[0], worst[1], worst[2]
    );
}

#[test]
fn power_of_the_floating_phase_equals_the_rate_of_change_of_energy() {
    let model = floating_model();
    let floating = model.phase_id("floating").unwrap();
    let mut r = Reference::new(&model);
    let mut rng = Rng::new(12);
    for _ in 0..10 {
        let traj = Trajectory::random(&model, &mut rng);
        let de = derivative(2.5e-4, |t| {
            let (q, qd, qdd) = traj.at(t);
            solve(&mut r, floating, (&q, &qd, &qdd), 0.0, None);
            energy(&model, r.workspace())
        });
        let (q, qd, qdd) = traj.at(0.0);
        let out = solve(&mut r, floating, (&q, &qd, &qdd), 0.0, None);
        assert_eq!(out.tau[model.rollover.dof], 0.0, "the rollover DOF is idle");
        let power: f64 = out.tau.iter().zip(&qd).map(|(t, v)| t * v).sum();
        let scale: f64 = out.tau.iter().zip(&qd).map(|(t, v)| (t * v).abs()).sum();
        let err = (power - de).abs() / scale;
        assert!(err < 1e-8, "power {power} vs dE/dt {de}: {err:e}");
    }
}

#[test]
fn a_floating_model_at_rest_needs_its_weight_from_the_base() {
    let model = floating_model();
    let base = model.floating.clone().unwrap();
    let floating = model.phase_id("floating").unwrap();
    let mut r = Reference::new(&model);
    let n = model.dofs.len();
    let mut q = vec![0.0; n];
    q[base.first_dof + 2] = 1.0; // the pelvis a metre up
    let zeros = vec![0.0; n];
    let out = solve(&mut r, floating, (&q, &zeros, &zeros), 0.0, None);
    let weight = model.total_mass() * 9.81;
    let d = base.first_dof;
    assert!(
        (out.tau[d + 2] - weight).abs() < 1e-9 * weight,
        "{}",
        out.tau[d + 2]
    );
    assert!(out.tau[d].abs() < 1e-9 && out.tau[d + 1].abs() < 1e-9);
}

/// The error messages of a floating spec made from the default skeleton and `extra`.
fn errors_of(extra: &str) -> String {
    let text = format!("{}{extra}", generated_model::SKELETON_TOML);
    match gaitgen::load_spec("f.toml", &text) {
        Ok(_) => panic!("accepted:\n{extra}"),
        Err(e) => e.to_string(),
    }
}

#[test]
fn floating_specs_are_validated_with_their_places() {
    let base = FLOATING.split("[[phase]]").next().unwrap();
    let phase = "\n[[phase]]\nname = \"floating\"\nkind = \"floating\"\n";
    let lines = generated_model::SKELETON_TOML.lines().count();
    for (extra, expected) in [
        (
            format!("{phase}loads = [\"right_foot\"]\n"),
            "floating phase `floating` needs a floating base".to_string(),
        ),
        (
            format!("{base}{phase}loads = [\"right_foot\"]\nstance = \"right_foot\"\n"),
            "floating phase `floating` has a `stance`".to_string(),
        ),
        (
            format!("{base}{phase}loads = [\"right_fot\"]\n"),
            "load segment `right_fot` of phase `floating` is not a segment".to_string(),
        ),
        (
            format!("{base}{phase}loads = [\"pelvis\", \"pelvis\"]\n"),
            "segment `pelvis` is listed twice in the loads of `floating`".to_string(),
        ),
        (
            format!("{}{phase}loads = []\n", base.replace("\"pelvis_tz\"", "")),
            "floating base `ground_pelvis` has 2 translation DOFs".to_string(),
        ),
        (
            format!("{}{phase}loads = []\n", base.replace("\"XYZ\"", "\"XY\"")),
            "floating base `ground_pelvis` has 2 rotation axes (`XY`)".to_string(),
        ),
        (
            format!(
                "{}{phase}loads = []\n",
                base.replace("pelvis_list", "right_hip_x")
            ),
            "duplicate DOF name `right_hip_x`".to_string(),
        ),
    ] {
        let shown = errors_of(&extra);
        assert!(
            shown.contains(&expected),
            "expected `{expected}` in:\n{shown}"
        );
        // Every error stands in the appended text, after the default skeleton's lines.
        let line: usize = shown
            .split("f.toml:")
            .nth(1)
            .and_then(|rest| rest.split(':').next())
            .and_then(|l| l.parse().ok())
            .unwrap_or_else(|| panic!("no place in:\n{shown}"));
        assert!(line > lines || expected.contains("duplicate"), "{shown}");
    }
    // `loads` belongs to floating phases.
    let stance = generated_model::SKELETON_TOML.replacen(
        "support = [\"right_foot\"]\n",
        "support = [\"right_foot\"]\nloads = [\"right_foot\"]\n",
        1,
    );
    let shown = gaitgen::load_spec("s.toml", &stance)
        .unwrap_err()
        .to_string();
    assert!(
        shown.contains("is not floating: it has no measured loads"),
        "{shown}"
    );
}

#[test]
fn the_floating_dofs_follow_the_rollover_dof() {
    let model = floating_model();
    let base = model.floating.as_ref().unwrap();
    assert_eq!(base.first_dof, 1);
    let names: Vec<&str> = base.dofs().map(|d| model.dofs[d].name.as_str()).collect();
    assert_eq!(
        names,
        [
            "pelvis_tx",
            "pelvis_ty",
            "pelvis_tz",
            "pelvis_tilt",
            "pelvis_list",
            "pelvis_rotation"
        ]
    );
    assert_eq!(model.dofs.len(), 31);
    let phase = &model.phases[model.phase_id("floating").unwrap()];
    assert_eq!(phase.stance, model.root());
    let loads: Vec<&str> = phase
        .supports
        .iter()
        .map(|&s| model.segments[s].name.as_str())
        .collect();
    assert_eq!(loads, ["right_foot", "left_foot"]);
}
