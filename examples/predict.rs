//! Gait prediction from a standing start: `cargo run --release --example predict [SECONDS]`.
use std::time::Duration;

use gaitgen::cycle::{CycleModel, Evaluator, default_cycle};
use gaitgen::optimise::{self, GaitProblem, Nlp, Parameters, PredictOptions, predict};
use generated_model::Generated;

fn main() {
    let seconds: f64 = std::env::args()
        .nth(1)
        .and_then(|s| s.parse().ok())
        .unwrap_or(60.0);
    let (speed, stride) = (1.1, 1.2);
    let mut options = PredictOptions::new(speed, stride);
    options.solver.time_limit = Some(Duration::from_secs_f64(seconds));
    let model = Generated::new().expect("the shipped model");
    let m = model.model().clone();
    let mut last = std::time::Instant::now();
    let result = predict(model, options, &mut |p: &optimise::Progress| {
        if last.elapsed().as_secs_f64() > 1.0 {
            last = std::time::Instant::now();
            eprintln!(
                "outer {:3} inner {:6} evals {:7} f {:10.4} viol {:10.3e} rho {:8.1e} {:6.1}s",
                p.outer_iteration,
                p.inner_iterations,
                p.evaluations,
                p.objective,
                p.max_violation,
                p.penalty,
                p.elapsed.as_secs_f64()
            );
        }
        true
    })
    .expect("a prediction");
    let s = &result.solution;
    println!(
        "{}: f {:.4}, violation {:.3} ({:?}), {} outer, {} inner, {} evaluations, {:.1} s",
        s.status,
        s.objective,
        s.max_violation,
        result.worst,
        s.outer_iterations,
        s.inner_iterations,
        s.evaluations,
        s.elapsed.as_secs_f64()
    );
    // The default cycle at the same speed.
    let (mut cycle, _) = default_cycle(&m).expect("default");
    let mut ev = Evaluator::new(&m, 100, 5);
    let (_, motion) = default_cycle(&m).expect("default");
    let mut g = Generated::new().expect("model");
    ev.run(&motion, &mut g);
    let summary = gaitgen::cycle::report::Summary::of(&m, &ev);
    let default_stride = summary.speed * summary.period;
    println!("default stride {default_stride:.3}");
    cycle.period = default_stride / speed;
    let motion = gaitgen::cycle::Motion::bind(&cycle, &m).expect("bind");
    let params = Parameters::new(&cycle, &m);
    let x = params.values(&motion);
    let mut p = GaitProblem::new(
        g,
        motion,
        params,
        optimise::Objective::effort(),
        optimise::Constraints::default(),
        100,
    );
    let mut c = vec![0.0; p.equalities() + p.inequalities()];
    println!("default scaled objective {:.4}", p.evaluate(&x, &mut c));
    std::fs::write("/tmp/predicted.toml", result.cycle.to_toml("predicted")).expect("write");
}
