//! Inverse dynamics of each phase of the default model, one evaluation on the same state: the
//! interpreted reference solver; the generated code (generic, at f64); the same code written for
//! f64 alone (genericity should cost nothing); and the generated code calling the trigonometry
//! library for every angle instead of the built-in kernel the others use.

use std::hint::black_box;

use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use gaitgen::dynamics::{Input, Reference};
use generated_model::{DOFS, Phase, inverse_dynamics};
use wide::{f64x4, f64x8};

#[allow(dead_code)]
mod only_f64 {
    include!(concat!(env!("OUT_DIR"), "/salehi2017_f64.rs"));
}

#[allow(dead_code)]
mod floating {
    include!(concat!(env!("OUT_DIR"), "/salehi2017_floating.rs"));
}

#[allow(dead_code)]
mod library_trig {
    include!(concat!(env!("OUT_DIR"), "/salehi2017_library_trig.rs"));
}

/// A deterministic state of moderate size (not a special pose: no zeros).
fn state(seed: f64) -> ([f64; DOFS], [f64; DOFS], [f64; DOFS]) {
    let f = |k: usize, a: f64| a * ((k as f64 + 1.0) * seed).sin();
    (
        std::array::from_fn(|k| f(k, 0.6)),
        std::array::from_fn(|k| f(k + 7, 3.0)),
        std::array::from_fn(|k| f(k + 13, 20.0)),
    )
}

fn phases(c: &mut Criterion) {
    let model = generated_model::model().unwrap_or_else(|e| panic!("{e}"));
    let mut solver = Reference::new(&model);
    let (q, qd, qdd) = state(0.37);
    let sta = 0.4;
    for (p, phase) in Phase::ALL.into_iter().enumerate() {
        let mut group = c.benchmark_group(phase.name());
        group.bench_function("reference", |b| {
            b.iter(|| {
                let input = Input {
                    q: black_box(&q),
                    qd: black_box(&qd),
                    qdd: black_box(&qdd),
                    sta,
                    external: None,
                };
                black_box(
                    solver
                        .solve(p, &input)
                        .map(|o| o.tau[0])
                        .unwrap_or(f64::NAN),
                )
            })
        });
        let library_phase = library_trig::Phase::ALL[p];
        group.bench_function("generated_library_trig", |b| {
            b.iter(|| {
                black_box(library_trig::inverse_dynamics(
                    library_phase,
                    black_box(&q),
                    black_box(&qd),
                    black_box(&qdd),
                    black_box(sta),
                ))
            })
        });
        let f64_phase = only_f64::Phase::ALL[p];
        group.bench_function("generated_f64_only", |b| {
            b.iter(|| {
                black_box(only_f64::inverse_dynamics(
                    f64_phase,
                    black_box(&q),
                    black_box(&qd),
                    black_box(&qdd),
                    black_box(sta),
                ))
            })
        });
        group.bench_function("generated", |b| {
            b.iter(|| {
                black_box(inverse_dynamics(
                    phase,
                    black_box(&q),
                    black_box(&qd),
                    black_box(&qdd),
                    black_box(sta),
                ))
            })
        });
        let lanes4 = |x: &[f64; DOFS]| x.map(f64x4::splat);
        let (q4, qd4, qdd4) = (lanes4(&q), lanes4(&qd), lanes4(&qdd));
        group.throughput(Throughput::Elements(4));
        group.bench_function("generated_f64x4", |b| {
            b.iter(|| {
                black_box(inverse_dynamics(
                    phase,
                    black_box(&q4),
                    black_box(&qd4),
                    black_box(&qdd4),
                    black_box(f64x4::splat(sta)),
                ))
            })
        });
        let lanes8 = |x: &[f64; DOFS]| x.map(f64x8::splat);
        let (q8, qd8, qdd8) = (lanes8(&q), lanes8(&qd), lanes8(&qdd));
        group.throughput(Throughput::Elements(8));
        group.bench_function("generated_f64x8", |b| {
            b.iter(|| {
                black_box(inverse_dynamics(
                    phase,
                    black_box(&q8),
                    black_box(&qd8),
                    black_box(&qdd8),
                    black_box(f64x8::splat(sta)),
                ))
            })
        });
        group.finish();
    }
}

/// The measured method, one frame: the default skeleton with a floating base, measured loads
/// on both feet (force, point of application, free torque), the reference against the
/// generated floating function; and the distributed method on the same frame.
fn measured(c: &mut Criterion) {
    let model = generated_model::model().unwrap_or_else(|e| panic!("{e}"));
    let p = model.phase_id("floating").expect("a floating phase");
    let mut solver = Reference::new(&model);
    let f = |k: usize, a: f64| a * ((k as f64 + 1.0) * 0.37).sin();
    let q: [f64; floating::DOFS] = std::array::from_fn(|k| f(k, 0.6));
    let qd: [f64; floating::DOFS] = std::array::from_fn(|k| f(k + 7, 3.0));
    let qdd: [f64; floating::DOFS] = std::array::from_fn(|k| f(k + 13, 20.0));
    let loads = [
        [12.0, 40.0, 500.0, 0.1, 0.3, 0.0, 0.0, 0.0, 2.0],
        [-8.0, -30.0, 250.0, -0.1, -0.2, 0.0, 0.0, 0.0, -1.0],
    ];
    let loaded: Vec<usize> = floating::FLOATING_LOADS
        .iter()
        .map(|segment| model.segment_id(segment).expect("a loaded segment"))
        .collect();
    let external = gaitgen::dynamics::measured_wrenches(model.segments.len(), &loaded, &loads);
    let mut group = c.benchmark_group("floating");
    group.bench_function("reference", |b| {
        b.iter(|| {
            let input = Input {
                q: black_box(&q),
                qd: black_box(&qd),
                qdd: black_box(&qdd),
                sta: 0.0,
                external: Some(black_box(&external)),
            };
            black_box(
                solver
                    .solve(p, &input)
                    .map(|o| o.tau[1])
                    .unwrap_or(f64::NAN),
            )
        })
    });
    group.bench_function("generated", |b| {
        b.iter(|| {
            black_box(floating::floating(
                black_box(&q),
                black_box(&qd),
                black_box(&qdd),
                black_box(&loads),
            ))
        })
    });
    // The distributed method on the same frame: the loads the motion needs, shared as these.
    group.bench_function("distributed_reference", |b| {
        b.iter(|| {
            let input = Input {
                q: black_box(&q),
                qd: black_box(&qd),
                qdd: black_box(&qdd),
                sta: 0.0,
                external: Some(black_box(&external)),
            };
            black_box(
                solver
                    .solve_distributed(p, &input)
                    .map(|o| o.tau[1])
                    .unwrap_or(f64::NAN),
            )
        })
    });
    group.bench_function("distributed_generated", |b| {
        b.iter(|| {
            black_box(floating::floating_distributed(
                black_box(&q),
                black_box(&qd),
                black_box(&qdd),
                black_box(&loads),
            ))
        })
    });
    group.finish();
}

criterion_group!(benches, phases, measured);
criterion_main!(benches);
