//! An evaluation of the reference solver allocates nothing once it is set up. A counting global
//! allocator in its own test binary counts this thread's allocations.

mod common;
#[path = "common/counting.rs"]
mod counting;

use common::*;
use counting::allocations;
use gaitgen::dynamics::{Input, Reference, Wrench};

#[test]
fn reference_evaluations_do_not_allocate() {
    let gait23 = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/tests/opensim/specs/gait23.toml"
    );
    let models = [
        ("default", model("default")),
        ("every_axis", model("every_axis")),
        // General joints with splines, stance phases across them; an imported model.
        ("general_legs", model("general_legs")),
        ("gait23", gaitgen::load_spec_file(gait23).unwrap()),
    ];
    for (name, model) in models {
        let mut r = Reference::new(&model);
        let mut rng = Rng::new(9);
        let states: Vec<_> = (0..20).map(|_| random_state(&model, &mut rng)).collect();
        let external = vec![Wrench::zero(); model.segments.len()];
        let before = allocations();
        for (q, qd, qdd) in &states {
            for phase in 0..model.phases.len() {
                for ext in [None, Some(external.as_slice())] {
                    let input = Input {
                        q,
                        qd,
                        qdd,
                        sta: 0.3,
                        external: ext,
                    };
                    std::hint::black_box(r.solve(phase, &input).unwrap());
                }
            }
        }
        assert_eq!(allocations() - before, 0, "{name}: the reference allocated");
    }
}

#[test]
fn generated_evaluations_do_not_allocate() {
    use generated_model::{DOFS, Phase, inverse_dynamics};
    let model = model("default");
    let mut rng = Rng::new(10);
    let arr = |v: Vec<f64>| -> [f64; DOFS] { v.try_into().unwrap() };
    let states: Vec<_> = (0..20)
        .map(|_| {
            let (q, qd, qdd) = random_state(&model, &mut rng);
            (arr(q), arr(qd), arr(qdd))
        })
        .collect();
    let before = allocations();
    for (q, qd, qdd) in &states {
        for phase in Phase::ALL {
            std::hint::black_box(inverse_dynamics(phase, q, qd, qdd, 0.3));
        }
    }
    assert_eq!(allocations() - before, 0, "the generated code allocated");
}

/// On a letter-axis model with a floating base and on an imported one (general joints, the
/// root's joint to the ground as its base).
#[test]
fn forward_dynamics_evaluations_do_not_allocate() {
    let gait23 = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/tests/opensim/specs/gait23.toml"
    );
    for model in [
        model("floating_leg"),
        gaitgen::load_spec_file(gait23).unwrap(),
    ] {
        let mut forward = gaitgen::dynamics::Forward::new(&model).unwrap();
        let mut rng = Rng::new(11);
        let states: Vec<_> = (0..20).map(|_| random_state(&model, &mut rng)).collect();
        let external = vec![Wrench::zero(); model.segments.len()];
        let before = allocations();
        for (q, qd, tau) in &states {
            std::hint::black_box(forward.mass_matrix(q).unwrap());
            std::hint::black_box(forward.bias(q, qd, Some(&external)).unwrap());
            std::hint::black_box(forward.forward_dynamics(q, qd, tau, None).unwrap());
        }
        assert_eq!(
            allocations() - before,
            0,
            "{}: the forward dynamics' reference allocated",
            model.name
        );
    }
}
