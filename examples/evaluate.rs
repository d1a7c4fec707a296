//! Runs one phase of the default model N times, by the reference solver or the generated code,
//! for instruction counts under `valgrind --tool=callgrind` (repeatable where timings are not):
//!
//! `cargo build --release --example evaluate && valgrind --tool=callgrind target/release/examples/evaluate generated 1000 [PHASE]`
//!
//! (`PHASE` one of the model's phase names, `right_single_stance` by default; double stance
//! runs at STA 0.4.)

use std::hint::black_box;

use gaitgen::dynamics::{Input, Reference};
use generated_model::{DOFS, Phase, inverse_dynamics};

fn main() {
    let mut args = std::env::args().skip(1);
    let which = args.next().unwrap_or_else(|| "generated".into());
    let n: usize = args.next().and_then(|a| a.parse().ok()).unwrap_or(1000);
    let phase = match args.next() {
        Some(name) => Phase::ALL
            .into_iter()
            .find(|p| p.name() == name)
            .unwrap_or_else(|| panic!("no phase `{name}`")),
        None => Phase::RightSingleStance,
    };
    let sta = 0.4;
    let f = |k: usize, a: f64| a * ((k as f64 + 1.0) * 0.37).sin();
    let q: [f64; DOFS] = std::array::from_fn(|k| f(k, 0.6));
    let qd: [f64; DOFS] = std::array::from_fn(|k| f(k + 7, 3.0));
    let qdd: [f64; DOFS] = std::array::from_fn(|k| f(k + 13, 20.0));
    let model = generated_model::model().unwrap_or_else(|e| panic!("{e}"));
    let mut solver = Reference::new(&model);
    let mut sum = 0.0;
    for _ in 0..n {
        sum += match which.as_str() {
            "reference" => {
                let input = Input {
                    q: black_box(&q),
                    qd: &qd,
                    qdd: &qdd,
                    sta,
                    external: None,
                };
                solver
                    .solve(phase as usize, &input)
                    .map(|o| o.tau[0])
                    .unwrap_or(f64::NAN)
            }
            _ => inverse_dynamics(phase, black_box(&q), &qd, &qdd, sta).tau[0],
        };
    }
    println!(
        "{which}: {n} evaluations of {}, sum of tau[0] {sum}",
        phase.name()
    );
}
