//! Gait prediction from a standing start through the generated model:
//!
//! ```text
//! cargo run --release --example predict -- [SECONDS] [DIR] [OUTER_ITERATIONS]
//! ```
//!
//! Walks at 1.1 m/s with 1.2 m strides, with the least effort (squared joint torques per
//! kilogram) under every default constraint; prints the solver's progress and figures and the
//! effort of the default cycle at the same speed, and writes `predicted_cycle.toml`, its CSV
//! and plots into DIR (default `gaitgen-prediction`). SECONDS (default 600) limits the run.

use std::time::{Duration, Instant};

use gaitgen::cycle::report::{Summary, write_all};
use gaitgen::cycle::{CycleModel, Evaluator, Motion};
use gaitgen::optimise::predict::default_effort_at;
use gaitgen::optimise::{PredictOptions, Progress, predict};
use generated_model::Generated;

fn main() {
    let mut args = std::env::args().skip(1);
    let seconds: f64 = args.next().and_then(|s| s.parse().ok()).unwrap_or(600.0);
    let dir = std::path::PathBuf::from(args.next().unwrap_or("gaitgen-prediction".into()));
    let outer: Option<usize> = args.next().and_then(|s| s.parse().ok());
    let (speed, stride) = (1.1, 1.2);
    let mut options = PredictOptions::new(speed, stride);
    options.solver.time_limit = Some(Duration::from_secs_f64(seconds));
    if let Some(outer) = outer {
        options.solver.max_outer_iterations = outer;
    }
    let generated = Generated::new().expect("the shipped model is valid");
    let model = generated.model().clone();
    let mut shown = Instant::now();
    let result = predict(generated, options, &mut |p: &Progress| {
        if shown.elapsed() > Duration::from_secs(2) {
            shown = Instant::now();
            eprintln!(
                "{:6.1} s  outer {:3}  evaluations {:7}  effort {:.4}  largest violation {:.3e}",
                p.elapsed.as_secs_f64(),
                p.outer_iteration,
                p.evaluations,
                p.objective,
                p.max_violation
            );
        }
        true
    })
    .expect("a prediction");
    print!("{}", result.report());

    let generated = Generated::new().expect("the shipped model is valid");
    let (default_stride, effort) =
        default_effort_at(generated, speed, 100).expect("the default cycle binds");
    println!(
        "effort of the default cycle at {speed} m/s (stride {default_stride:.3} m): {effort:.4}; predicted {:.4}",
        result.solution.objective
    );

    std::fs::create_dir_all(&dir).expect("the output folder");
    let path = dir.join("predicted_cycle.toml");
    let header =
        format!("Predicted by examples/predict.rs: {speed} m/s, stride {stride} m, from standing.");
    std::fs::write(&path, result.cycle.to_toml(&header)).expect("the cycle file");
    let motion = Motion::bind(&result.cycle, &model).expect("the prediction binds");
    let mut ev = Evaluator::new(&model, 100, motion.max_order());
    ev.run(
        &motion,
        &mut Generated::new().expect("the shipped model is valid"),
    );
    println!();
    print!("{}", Summary::of(&model, &ev).table(&model, None));
    println!("\nwrote {}", path.display());
    for p in write_all(&dir, &model, &motion, &ev).expect("the plots") {
        println!("wrote {}", p.display());
    }
}
