//! The imported full-body OpenSim model (`tests/opensim/specs/gait23.toml`, which `gaitgen
//! import` writes from `tests/opensim/models/gait23.osim`) against Pinocchio, an independent
//! rigid-body library: its RNEA with the floating phase's measured loads on `calcn_r` and
//! `calcn_l` as external forces, on random states (`tests/fixtures/pinocchio_gait23.json`,
//! written by `tools/pinref/imported_fixture.py` from `gaitgen describe --json` of the spec;
//! Pinocchio is not needed to run this test). There every step of a general joint is a
//! Pinocchio joint of its own, and the knees' spline translations are coupled to the knee
//! angle by virtual work. The generalised forces (the ground joint's six are the residuals)
//! and every joint's load, from the reference solver and from the generated function.

mod common;

use common::pinocchio::fixture;
use common::wrenches;
use gaitgen::dynamics::{Input, Reference};

mod gait23 {
    #![allow(dead_code, clippy::all)]
    include!(concat!(env!("OUT_DIR"), "/opensim_gait23.rs"));
}

const FIXTURE: &str = include_str!("fixtures/pinocchio_gait23.json");
const SPEC: &str = concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/tests/opensim/specs/gait23.toml"
);

/// Agreement asked for: relative to the larger of 1 and the state's largest value of the kind
/// compared (generalised forces; joint loads), N and Nm. Both sides sum in different orders and
/// Pinocchio's spline is a different formula for the same cubic: the measured differences are
/// near 1e-15 (printed), 1e-12 leaves room for rounding and nothing else.
const TOLERANCE: f64 = 1e-12;

/// The largest `|x|` of `values`, at least 1.
fn scale<'a>(values: impl IntoIterator<Item = &'a f64>) -> f64 {
    values.into_iter().fold(1.0f64, |m, x| m.max(x.abs()))
}

#[test]
fn the_imported_full_body_model_agrees_with_pinocchio() {
    let model = gaitgen::load_spec_file(SPEC).unwrap_or_else(|e| panic!("{e}"));
    let (phase, states) = fixture(&model, FIXTURE);
    assert!(states.len() >= 20);
    assert_eq!(
        states[0].joint_loads.len(),
        model.joints().count(),
        "a load per joint"
    );
    let knees: Vec<usize> = ["knee_angle_r", "knee_angle_l"]
        .iter()
        .map(|n| model.dof_id(n).expect("a knee"))
        .collect();
    assert_eq!(model.splines.len(), 4, "two spline translations per knee");
    let knots = model
        .splines
        .iter()
        .fold((f64::MIN, f64::MAX), |(lo, hi), s| {
            (lo.max(s.x[0]), hi.min(s.x[s.x.len() - 1]))
        });
    let ground = model.segments[model.root()]
        .joint
        .as_ref()
        .expect("the ground joint");
    let mut reference = Reference::new(&model);
    let (mut worst_tau, mut worst_joint, mut worst_generated) = (0.0f64, 0.0f64, 0.0f64);
    for s in &states {
        let external = wrenches(&model, phase, &s.loads);
        let input = Input {
            q: &s.q,
            qd: &s.qd,
            qdd: &s.qdd,
            sta: 0.0,
            external: Some(&external),
        };
        let out = reference.solve(phase, &input).unwrap().clone();
        let tau_scale = scale(&s.tau);
        for (d, (&ours, &theirs)) in out.tau.iter().zip(&s.tau).enumerate() {
            let e = (ours - theirs).abs() / tau_scale;
            assert!(
                e < TOLERANCE,
                "tau of `{}`: {ours} against Pinocchio's {theirs} (relative {e:e})",
                model.dofs[d].name
            );
            worst_tau = worst_tau.max(e);
        }
        // The comparison is of something: the residuals are far from zero for random loads,
        // and the knee angles lie inside the knots of the splines they drive.
        assert!(ground.dofs().any(|d| s.tau[d].abs() > 10.0));
        assert!(knees.iter().all(|&d| s.q[d] > knots.0 && s.q[d] < knots.1));
        let generated = gait23::floating(
            &s.q.clone().try_into().unwrap(),
            &s.qd.clone().try_into().unwrap(),
            &s.qdd.clone().try_into().unwrap(),
            &s.loads.clone().try_into().unwrap(),
        );
        for (&ours, &theirs) in generated.tau.iter().zip(&s.tau) {
            worst_generated = worst_generated.max((ours - theirs).abs() / tau_scale);
        }
        let joint_scale = scale(s.joint_loads.iter().flat_map(|(_, w)| w));
        for (name, theirs) in &s.joint_loads {
            let b = model
                .segments
                .iter()
                .position(|g| g.joint.as_ref().is_some_and(|j| &j.name == name))
                .unwrap_or_else(|| panic!("no joint `{name}`"));
            let j = gait23::JOINT_NAMES
                .iter()
                .position(|n| n == name)
                .expect("a generated joint");
            let ours = [out.joint_force[b], out.joint_moment[b]];
            let generated = [generated.joint_force[j], generated.joint_moment[j]];
            for k in 0..6 {
                let (a, g) = (ours[k / 3][k % 3], generated[k / 3][k % 3]);
                let e = (a - theirs[k]).abs() / joint_scale;
                assert!(
                    e < TOLERANCE,
                    "joint `{name}` component {k}: {a} against Pinocchio's {} (relative {e:e})",
                    theirs[k]
                );
                worst_joint = worst_joint.max(e);
                worst_generated = worst_generated.max((g - theirs[k]).abs() / joint_scale);
            }
        }
    }
    assert!(
        worst_generated < TOLERANCE,
        "generated: {worst_generated:e}"
    );
    eprintln!(
        "gait23 against Pinocchio, {} states: tau {worst_tau:.1e}, joint loads {worst_joint:.1e}, generated {worst_generated:.1e}",
        states.len()
    );
}
