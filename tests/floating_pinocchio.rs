//! The floating phase of the default skeleton with a floating pelvis against Pinocchio, an
//! independent rigid-body library: its RNEA with the measured loads as external forces, on
//! random states (`tests/fixtures/pinocchio_floating.json`, written by
//! `tools/pinref/floating_fixture.py`; Pinocchio is not needed to run this test). The
//! generalised forces (the base's six are the residuals) and every joint's load, from the
//! reference solver and from the generated function.

mod common;

use common::pinocchio::fixture;
use common::{default_floating, error, wrenches};
use gaitgen::dynamics::{Input, Reference};

mod floating {
    #![allow(dead_code)]
    include!(concat!(env!("OUT_DIR"), "/salehi2017_floating.rs"));
}

const FIXTURE: &str = include_str!("fixtures/pinocchio_floating.json");

/// Agreement asked for: relative to the larger of 1 and the value (N, Nm). Pinocchio and
/// gaitgen sum in different orders: 1e-12 leaves room for that (6.6e-14 is found) and nothing else.
const TOLERANCE: f64 = 1e-12;

#[test]
fn the_floating_phase_agrees_with_pinocchio() {
    let model = default_floating();
    let (phase, states) = fixture(&model, FIXTURE);
    assert!(states.len() >= 20);
    let base = model.floating.clone().expect("a floating base");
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
        for (d, (&ours, &theirs)) in out.tau.iter().zip(&s.tau).enumerate() {
            let e = error(ours, theirs);
            assert!(
                e < TOLERANCE,
                "tau of `{}`: {ours} against Pinocchio's {theirs}",
                model.dofs[d].name
            );
            worst_tau = worst_tau.max(e);
        }
        // The residuals are far from zero for random loads: the comparison is of something.
        assert!(base.dofs().any(|d| s.tau[d].abs() > 10.0));
        let generated = floating::floating(
            &s.q.clone().try_into().unwrap(),
            &s.qd.clone().try_into().unwrap(),
            &s.qdd.clone().try_into().unwrap(),
            &s.loads.clone().try_into().unwrap(),
        );
        for (&ours, &theirs) in generated.tau.iter().zip(&s.tau) {
            worst_generated = worst_generated.max(error(ours, theirs));
        }
        for (name, theirs) in &s.joint_loads {
            let b = model
                .segments
                .iter()
                .position(|g| g.joint.as_ref().is_some_and(|j| &j.name == name))
                .unwrap_or_else(|| panic!("no joint `{name}`"));
            let j = floating::JOINT_NAMES
                .iter()
                .position(|n| n == name)
                .expect("a generated joint");
            let ours = [out.joint_force[b], out.joint_moment[b]];
            let generated = [generated.joint_force[j], generated.joint_moment[j]];
            for k in 0..6 {
                let (a, g) = (ours[k / 3][k % 3], generated[k / 3][k % 3]);
                let e = error(a, theirs[k]);
                assert!(
                    e < TOLERANCE,
                    "joint `{name}` component {k}: {a} against Pinocchio's {}",
                    theirs[k]
                );
                worst_joint = worst_joint.max(e);
                worst_generated = worst_generated.max(error(g, theirs[k]));
            }
        }
    }
    assert!(
        worst_generated < TOLERANCE,
        "generated: {worst_generated:e}"
    );
    eprintln!(
        "against Pinocchio, {} states: tau {worst_tau:.1e}, joint loads {worst_joint:.1e}, generated {worst_generated:.1e}",
        states.len()
    );
}
