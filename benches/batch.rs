//! 10 000 states of right single stance through the generated code four at a time, as
//! `gaitgen.Model.inverse` runs them for the default model (which calls
//! `Generated::loads_many_into`: the same phase functions and field-by-field writes, into its
//! seven arrays instead of one): the Rust side of the Python package's per-call overhead
//! (`gaitgen-py/bench_overhead.py` times the same states from Python and runs this). A file of
//! its own, so that building it does not build the other benchmarks' generated variants.

use std::hint::black_box;

use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use gaitgen::cycle::CycleModel;
use generated_model::{DOFS, Phase};

/// Row `i` of the batch (as `bench_overhead.py` makes it): `a sin((k + s + 1) seed)` per
/// DOF `k`, with `seed = 0.37 + 1e-4 i`.
fn state(seed: f64) -> ([f64; DOFS], [f64; DOFS], [f64; DOFS]) {
    let f = |k: usize, a: f64| a * ((k as f64 + 1.0) * seed).sin();
    (
        std::array::from_fn(|k| f(k, 0.6)),
        std::array::from_fn(|k| f(k + 7, 3.0)),
        std::array::from_fn(|k| f(k + 13, 20.0)),
    )
}

/// The states of a batch.
const BATCH: usize = 10_000;

fn batch(c: &mut Criterion) {
    let mut generated = generated_model::Generated::new()
        .unwrap_or_else(|e| panic!("{e}"))
        .with_lanes(4);
    let (mut q, mut qd, mut qdd) = (Vec::new(), Vec::new(), Vec::new());
    for i in 0..BATCH {
        let (a, b, c) = state(0.37 + 1e-4 * i as f64);
        q.extend(a);
        qd.extend(b);
        qdd.extend(c);
    }
    let sta = vec![0.0; BATCH];
    let outputs = gaitgen::dynamics::columns::output_count(CycleModel::model(&generated));
    let mut out = vec![0.0; BATCH * outputs];
    let phase = Phase::RightSingleStance as usize;
    let mut group = c.benchmark_group("batch_10000");
    group.throughput(Throughput::Elements(BATCH as u64));
    group.bench_function("loads_many", |b| {
        b.iter(|| {
            generated.loads_many(
                phase,
                BATCH,
                DOFS,
                black_box(&q),
                black_box(&qd),
                black_box(&qdd),
                &sta,
                &mut out,
            );
            black_box(out[0])
        })
    });
    group.finish();
}

criterion_group!(benches, batch);
criterion_main!(benches);
