//! The floating phase (the anatomical root on a free six-DOF joint, measured loads as inputs)
//! against what needs no second implementation: the stance phases, whose ground reactions fed
//! back as measured loads leave zero residuals and the same joint loads; and power.

mod common;

use common::{Rng, Trajectory, default_floating, derivative, energy, random_state};
use gaitgen::Model;
use gaitgen::dynamics::{Input, Output, Reference, Wrench};
use gaitgen::spec::PhaseKind;
use gaitgen::track::reference::base_coordinates;
use nalgebra::Vector3;

/// The default skeleton's text cut before its floating base: (the stance-only skeleton, the
/// floating base and floating phase that end it).
fn skeleton_parts() -> (&'static str, &'static str) {
    let text = generated_model::SKELETON_TOML;
    let at = text
        .find("[floating_base]")
        .expect("the default skeleton has a floating base");
    text.split_at(at)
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

/// A random state of stance phase `p` (angles scaled to keep the pelvis away from gimbal
/// lock), the stance phase's outputs, and the state with the floating base's coordinates set
/// to the pose, velocity and acceleration of the root that the stance kinematics give.
fn stance_and_floating(
    model: &Model,
    r: &mut Reference,
    p: usize,
    sta: f64,
    rng: &mut Rng,
) -> (Output<f64>, [Vec<f64>; 3]) {
    let base = model.floating.as_ref().expect("a floating base");
    let (mut q, mut qd, mut qdd) = random_state(model, rng);
    for x in q.iter_mut() {
        *x *= 0.4;
    }
    let stance = solve(r, p, (&q, &qd, &qdd), sta, None);
    let m = r.workspace().motion[model.root()];
    let g = Vector3::from(model.gravity);
    let [fq, fqd, fqdd] = base_coordinates(
        &base.rotation,
        &m.rotation,
        m.position,
        [m.w, m.dw, m.v, m.a],
        g,
    )
    .expect("away from gimbal lock");
    for (k, d) in base.dofs().enumerate() {
        (q[d], qd[d], qdd[d]) = (fq[k], fqd[k], fqdd[k]);
    }
    (stance, [q, qd, qdd])
}

#[test]
fn measured_stance_reactions_leave_no_residual_and_the_same_joint_loads() {
    let model = default_floating();
    let base = model.floating.clone().expect("a floating base");
    let floating = model.phase_id("floating").unwrap();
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
            let sta = if phase.kind == PhaseKind::DoubleStance {
                rng.uniform(0.0, 1.0)
            } else {
                0.0
            };
            let (stance, [q, qd, qdd]) = stance_and_floating(&model, &mut r, p, sta, &mut rng);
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
    let model = default_floating();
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
    let model = default_floating();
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

/// The error messages of a floating spec made from the default skeleton without its floating
/// part and `extra`.
fn errors_of(extra: &str) -> String {
    let text = format!("{}{extra}", skeleton_parts().0);
    match gaitgen::load_spec("f.toml", &text) {
        Ok(_) => panic!("accepted:\n{extra}"),
        Err(e) => e.to_string(),
    }
}

#[test]
fn floating_specs_are_validated_with_their_places() {
    let (stance_only, floating) = skeleton_parts();
    let base = floating.split("[[phase]]").next().unwrap();
    let phase = "\n[[phase]]\nname = \"floating\"\nkind = \"floating\"\n";
    let lines = stance_only.lines().count();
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
    let model = default_floating();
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

/// `gaitgen inverse --phase floating` on a table of measured loads (force, point of
/// application, free torque per foot, in `ext.` columns) made from the stance phases: the
/// floating DOFs' generalised forces, the residuals, vanish and the joint DOFs' are the stance
/// phases'.
#[test]
fn gaitgen_inverse_runs_the_floating_phase_on_measured_loads() {
    use clap::Parser;
    let model = default_floating();
    let base = model.floating.clone().unwrap();
    let g = Vector3::from(model.gravity);
    let mut r = Reference::new(&model);
    let mut rng = Rng::new(13);
    let dir = std::env::temp_dir().join(format!("gaitgen-floating-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let spec = dir.join("floating.toml");
    std::fs::write(&spec, generated_model::SKELETON_TOML).unwrap();
    let feet: Vec<&str> = model.foot_names();
    let mut header = vec!["frame".to_string()];
    for prefix in ["q", "qd", "qdd"] {
        header.extend(model.dofs.iter().map(|d| format!("{prefix}.{}", d.name)));
    }
    for foot in &feet {
        for kind in ["force", "point", "torque"] {
            header.extend(["x", "y", "z"].map(|a| format!("ext.{foot}.{kind}.{a}")));
        }
    }
    let mut csv = header.join(",") + "\n";
    let mut expected = Vec::new();
    let stance_phases: Vec<usize> = (0..model.phases.len())
        .filter(|&p| model.phases[p].kind != PhaseKind::Floating)
        .collect();
    for frame in 0..20 {
        let p = stance_phases[frame % stance_phases.len()];
        let sta = if model.phases[p].kind == PhaseKind::DoubleStance {
            0.4
        } else {
            0.0
        };
        let (stance, [q, qd, qdd]) = stance_and_floating(&model, &mut r, p, sta, &mut rng);
        let mut cells = vec![frame.to_string()];
        cells.extend(q.iter().chain(&qd).chain(&qdd).map(|x| format!("{x:?}")));
        for gr in &stance.ground {
            let loaded = gr.force.z.abs() > 1e-9;
            let point = if loaded {
                [gr.cop[0], gr.cop[1], 0.0]
            } else {
                [0.0; 3]
            };
            let torque = if loaded { gr.free_moment } else { 0.0 };
            let values = [gr.force.x, gr.force.y, gr.force.z]
                .into_iter()
                .chain(point)
                .chain([0.0, 0.0, torque]);
            cells.extend(values.map(|x| format!("{x:?}")));
        }
        csv += &(cells.join(",") + "\n");
        expected.push(stance.tau.clone());
    }
    let (input, output) = (dir.join("trial.csv"), dir.join("loads.csv"));
    std::fs::write(&input, csv).unwrap();
    let args = [
        "gaitgen",
        "inverse",
        spec.to_str().unwrap(),
        "--phase",
        "floating",
        "--input",
        input.to_str().unwrap(),
        "--output",
        output.to_str().unwrap(),
    ];
    let cli = gaitgen::cli::Cli::try_parse_from(args).unwrap();
    gaitgen::cli::run(cli, &mut Vec::new()).unwrap_or_else(|e| panic!("{e}"));
    let text = std::fs::read_to_string(&output).unwrap();
    let mut lines = text.lines();
    let cols: Vec<&str> = lines.next().unwrap().split(',').collect();
    let weight = model.total_mass() * g.norm();
    for (row, tau) in lines.zip(&expected) {
        let cells: Vec<f64> = row.split(',').map(|c| c.parse().unwrap()).collect();
        for (d, dof) in model.dofs.iter().enumerate() {
            let at = cols
                .iter()
                .position(|c| *c == format!("tau.{}", dof.name))
                .unwrap();
            let want = if base.dofs().contains(&d) || d == model.rollover.dof {
                0.0
            } else {
                tau[d]
            };
            assert!(
                (cells[at] - want).abs() < 1e-8 * weight,
                "row {}: tau.{} = {} vs {want}",
                cells[0],
                dof.name,
                cells[at]
            );
        }
    }
}

#[test]
fn external_load_columns_are_checked() {
    let model = default_floating();
    let states: Vec<String> = ["q", "qd", "qdd"]
        .iter()
        .flat_map(|p| model.dofs.iter().map(move |d| format!("{p}.{}", d.name)))
        .collect();
    let zeros = vec!["0"; states.len()].join(",");
    let read = |ext: &str, values: &str| {
        let text = format!("{},{ext}\n{zeros},{values}\n", states.join(","));
        gaitgen::table::read_input(&model, model.phase_id("floating"), text.as_bytes())
    };
    let force = "ext.right_foot.force.x,ext.right_foot.force.y,ext.right_foot.force.z";
    let point = "ext.right_foot.point.x,ext.right_foot.point.y,ext.right_foot.point.z";
    let e = read(force, "0,0,700").unwrap_err().to_string();
    assert!(
        e.contains("ext.right_foot.point.x") && e.contains("point of application"),
        "{e}"
    );
    let e = read("ext.right_fot.force.x", "1").unwrap_err().to_string();
    assert!(e.contains("`right_fot` is not a segment"), "{e}");
    let e = read(&format!("{force},{point}"), "0,0,1e9,0,0,0")
        .unwrap_err()
        .to_string();
    assert!(e.contains("|force| <= 1e7 N"), "{e}");
    let table = read(&format!("{force},{point}"), "1,2,700,0.1,0.2,0").unwrap();
    let w = table.rows[0].external.as_ref().unwrap()[model.segment_id("right_foot").unwrap()];
    // The moment about the ground origin of 700 N up at (0.1, 0.2, 0), plus the horizontal
    // components' moments.
    let expected = Vector3::new(0.1, 0.2, 0.0).cross(&Vector3::new(1.0, 2.0, 700.0));
    assert!((w.moment - expected).norm() < 1e-12, "{}", w.moment);
}

#[test]
fn a_stance_phase_after_a_floating_one_leaves_the_base_idle() {
    let model = default_floating();
    let base = model.floating.clone().unwrap();
    let mut r = Reference::new(&model);
    let mut rng = Rng::new(14);
    let (q, qd, qdd) = random_state(&model, &mut rng);
    let floating = model.phase_id("floating").unwrap();
    let out = solve(&mut r, floating, (&q, &qd, &qdd), 0.0, None);
    assert!(base.dofs().any(|d| out.tau[d] != 0.0));
    let out = solve(&mut r, 1, (&q, &qd, &qdd), 0.0, None);
    for d in base.dofs() {
        assert_eq!(
            out.tau[d], 0.0,
            "{} after a floating solve",
            model.dofs[d].name
        );
    }
}
