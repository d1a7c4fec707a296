//! Whole gait cycles of the default model: one 100-sample cycle of the default walking cycle,
//! trajectories (Fourier series and their derivatives) included, through the generated code
//! four samples at a time (`wide::f64x4`), one sample at a time, and through the interpreted
//! reference; half the cycle evaluated and mirrored (a symmetric cycle on a mirror-symmetric
//! model); the trajectories alone; the cycle with its consistency residuals (root and feet
//! frames at every sample and at the heel strikes); and a population of 64 cycles on all cores
//! (rayon) against one core.

use std::hint::black_box;

use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use gaitgen::cycle::parallel::evaluate_all;
use gaitgen::cycle::{CycleModel, Evaluator, Frame, Motion, MotionGradient, Seed, default_cycle};
use gaitgen::dynamics::Reference;
use generated_model::Generated;

const SAMPLES: usize = 100;

/// A model that computes nothing: what is left of a run is the trajectories.
#[derive(Clone)]
struct Trajectories(gaitgen::Model);

impl CycleModel for Trajectories {
    fn model(&self) -> &gaitgen::Model {
        &self.0
    }
    fn loads(&mut self, _: usize, q: &[f64], _: &[f64], _: &[f64], _: f64, out: &mut [f64]) {
        out[0] = q[0];
    }
    fn frames(&mut self, _: usize, _: &[f64], _: &[f64], _: &mut [Frame]) {}
}

/// The default cycle with every coefficient scaled by `1 + small`: a population of nearby
/// cycles.
fn population(model: &gaitgen::Model, n: usize) -> Vec<Motion> {
    let (cycle, _) = default_cycle(model).unwrap_or_else(|e| panic!("{e}"));
    (0..n)
        .map(|k| {
            let mut c = cycle.clone();
            let f = 1.0 + 0.02 * ((k as f64 * 0.7).sin());
            for (_, s) in &mut c.dofs {
                s.a.iter_mut().chain(&mut s.b).for_each(|x| *x *= f);
            }
            Motion::bind(&c, model).unwrap_or_else(|e| panic!("{e:?}"))
        })
        .collect()
}

fn cycles(c: &mut Criterion) {
    let model = generated_model::model().unwrap_or_else(|e| panic!("{e}"));
    let (_, motion) = default_cycle(&model).unwrap_or_else(|e| panic!("{e}"));
    let generated = Generated::new().unwrap_or_else(|e| panic!("{e}"));
    let mut batched = generated.clone().with_lanes(4);
    let mut scalar = generated.clone().with_lanes(1);
    let mut reference = Reference::new(&model);
    let mut nothing = Trajectories(model.clone());
    let mut ev = Evaluator::new(&model, SAMPLES, 5).with_residuals(false);

    let mut group = c.benchmark_group("cycle");
    group.bench_function("generated_f64x4", |b| {
        b.iter(|| {
            ev.run(black_box(&motion), &mut batched);
            black_box(ev.loads[0])
        })
    });
    let mirror = gaitgen::cycle::mirror::Mirror::of(&mut batched).unwrap_or_else(|e| panic!("{e}"));
    let mut mirrored = ev.clone().with_mirror(mirror);
    group.bench_function("generated_f64x4_mirrored_half", |b| {
        b.iter(|| {
            mirrored.run(black_box(&motion), &mut batched);
            black_box(mirrored.loads[0])
        })
    });
    group.bench_function("generated_scalar", |b| {
        b.iter(|| {
            ev.run(black_box(&motion), &mut scalar);
            black_box(ev.loads[0])
        })
    });
    group.bench_function("reference", |b| {
        b.iter(|| {
            ev.run(black_box(&motion), &mut reference);
            black_box(ev.loads[0])
        })
    });
    group.bench_function("trajectories_only", |b| {
        b.iter(|| {
            ev.run(black_box(&motion), &mut nothing);
            black_box(ev.loads[0])
        })
    });
    let mut full = Evaluator::new(&model, SAMPLES, 5);
    group.bench_function("generated_f64x4_with_residuals", |b| {
        b.iter(|| {
            full.run(black_box(&motion), &mut batched);
            black_box(full.transitions[0].step[2])
        })
    });
    group.finish();

    let motions = population(&model, 64);
    let mut group = c.benchmark_group("population_64_cycles");
    group.throughput(Throughput::Elements(motions.len() as u64));
    group.bench_function("all_cores", |b| {
        b.iter(|| black_box(evaluate_all(&generated, &ev, &motions, |ev| ev.loads[0])))
    });
    let mut one = generated.clone();
    group.bench_function("one_core", |b| {
        b.iter(|| {
            let mut last = 0.0;
            for m in &motions {
                ev.run(m, &mut one);
                last = ev.loads[0];
            }
            black_box(last)
        })
    });
    group.finish();
}

/// The gradient of the effort `J = sum of tau^2` over the default cycle with respect to every
/// Fourier coefficient, against the evaluation of the cycle (the target: at most ten
/// times as long): the run with `2 tau` seeded and pulled back, and the pullback alone.
fn gradient(c: &mut Criterion) {
    let model = generated_model::model().unwrap_or_else(|e| panic!("{e}"));
    let (_, motion) = default_cycle(&model).unwrap_or_else(|e| panic!("{e}"));
    let mut batched = Generated::new()
        .unwrap_or_else(|e| panic!("{e}"))
        .with_lanes(4);
    let mut ev = Evaluator::new(&model, SAMPLES, 5).with_residuals(false);
    let (n, outputs) = (model.dofs.len(), gaitgen::table::output_count(&model));
    let mut seed = Seed::new(&model, SAMPLES);
    let mut grad = MotionGradient::zeros(&motion);
    let seed_effort = |ev: &Evaluator, seed: &mut Seed| {
        for i in 0..SAMPLES {
            let (tau, bar) = (
                &ev.sample_loads(i)[..n],
                &mut seed.loads[i * outputs..i * outputs + n],
            );
            for (b, t) in bar.iter_mut().zip(tau) {
                *b = 2.0 * t;
            }
        }
    };

    let mut group = c.benchmark_group("gradient");
    group.bench_function("evaluate_f64x4", |b| {
        b.iter(|| {
            ev.run(black_box(&motion), &mut batched);
            black_box(ev.loads[0])
        })
    });
    group.bench_function("effort_gradient", |b| {
        b.iter(|| {
            ev.run(black_box(&motion), &mut batched);
            seed_effort(&ev, &mut seed);
            ev.pullback(&motion, &mut batched, &seed, &mut grad);
            black_box(grad.ground[0].a0)
        })
    });
    ev.run(&motion, &mut batched);
    seed_effort(&ev, &mut seed);
    group.bench_function("pullback_only", |b| {
        b.iter(|| {
            ev.pullback(black_box(&motion), &mut batched, &seed, &mut grad);
            black_box(grad.ground[0].a0)
        })
    });
    group.finish();
}

criterion_group!(benches, cycles, gradient);
criterion_main!(benches);
