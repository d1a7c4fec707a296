//! A short gait prediction from a standing start through the generated model: the violation
//! falls, the result is a cycle file that reads back and binds; and bad targets are errors.

use gaitgen::cycle::{Cycle, Motion};
use gaitgen::optimise::predict::worst_row;
use gaitgen::optimise::{
    Constraints, GaitProblem, Objective, Parameters, PredictError, PredictOptions, Progress,
    predict, standing_cycle,
};
use generated_model::Generated;

#[test]
fn a_short_prediction_reduces_the_violation_and_saves_a_cycle() {
    let model = generated_model::model().unwrap_or_else(|e| panic!("{e}"));
    let mut options = PredictOptions::new(1.1, 1.2);
    options.samples = 24;
    options.solver.max_evaluations = 1500;
    // The violation at the standing start, from the same problem posed directly.
    let standing = standing_cycle(&model, 1.2 / 1.1, 5).expect("left and right feet");
    let motion = Motion::bind(&standing, &model).unwrap_or_else(|e| panic!("{e:?}"));
    let parameters = Parameters::new(&standing, &model);
    let x0 = parameters.values(&motion);
    let mut start_problem = GaitProblem::new(
        Generated::new().unwrap_or_else(|e| panic!("{e}")),
        motion,
        parameters,
        Objective::effort(),
        Constraints {
            stride: Some((1.2, 0.01)),
            ..Constraints::default()
        },
        24,
    )
    .unwrap_or_else(|e| panic!("{e}"));
    let (_, start) = worst_row(&mut start_problem, &x0).expect("constraints");
    assert!(start_problem.evaluations() > 0);
    let mut calls = 0;
    let result = predict(
        Generated::new().unwrap_or_else(|e| panic!("{e}")),
        options,
        &mut |_: &Progress| {
            calls += 1;
            true
        },
    )
    .unwrap_or_else(|e| panic!("{e}"));
    let end = result.solution.max_violation;
    eprintln!("{}", result.report());
    assert!(calls > 10);
    // The standing start misses the stride by 1.2 m (120 tolerances); 1500 evaluations cut
    // the worst violation at least tenfold.
    assert!((start - 120.0).abs() < 1.0, "start violation {start}");
    assert!(end < start / 10.0, "{start} -> {end}");
    let text = result.cycle.to_toml("predicted");
    let (back, _) = Cycle::from_toml("predicted", &text).unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(back, result.cycle);
    Motion::bind(&back, &model).unwrap_or_else(|e| panic!("{e:?}"));
    assert!((back.period - 1.2 / 1.1).abs() < 1e-15);
    assert_eq!(result.variables, 144);
    // The worst row reported is the solution's largest violation.
    let (_, worst) = result.worst.expect("constraints");
    assert!(
        (worst - end).abs() <= 1e-12 * end.max(1.0),
        "{worst} vs {end}"
    );
}

#[test]
fn the_standing_cycle_is_symmetric_and_still() {
    let model = generated_model::model().unwrap_or_else(|e| panic!("{e}"));
    let cycle = standing_cycle(&model, 1.0, 5).expect("left and right feet");
    assert!(cycle.symmetric);
    // The right side's and the midline DOFs: 9 + 6.
    assert_eq!(cycle.dofs.len(), 15);
    assert!(
        cycle
            .dofs
            .iter()
            .all(|(_, s)| s.a0 == 0.0 && s.a.iter().all(|&a| a == 0.0))
    );
    Motion::bind(&cycle, &model).unwrap_or_else(|e| panic!("{e:?}"));
}

#[test]
fn bad_targets_are_errors() {
    for (speed, stride, what) in [(0.0, 1.2, "speed"), (1.1, f64::NAN, "stride")] {
        let err = predict(
            Generated::new().unwrap_or_else(|e| panic!("{e}")),
            PredictOptions::new(speed, stride),
            &mut |_: &Progress| true,
        )
        .expect_err("a bad target");
        assert!(matches!(err, PredictError::Target(w, _) if w == what));
        assert!(err.to_string().contains("must be a positive finite number"));
    }
}
