//! The mass matrix, bias and forward dynamics of the default skeleton with a floating pelvis
//! (`gaitgen/data/floating_base.toml` appended), one evaluation on the same state with measured
//! loads on both feet: the interpreted reference (`gaitgen::dynamics::Forward`) against the
//! generated functions. Pinocchio's CRBA and ABA on the same model are timed by the C++ harness
//! of `../shared/tools/pinref` (README, "Forward dynamics").

use std::hint::black_box;

use criterion::{Criterion, criterion_group, criterion_main};
use gaitgen::dynamics::Forward;

#[allow(dead_code)]
mod floating {
    include!(concat!(env!("OUT_DIR"), "/salehi2017_floating.rs"));
}

fn forward(c: &mut Criterion) {
    let text = format!(
        "{}{}",
        generated_model::SKELETON_TOML,
        include_str!("../gaitgen/data/floating_base.toml")
    );
    let model = gaitgen::load_spec("floating", &text).unwrap_or_else(|e| panic!("{e}"));
    let mut reference = Forward::new(&model).unwrap_or_else(|e| panic!("{e}"));
    let f = |k: usize, a: f64| a * ((k as f64 + 1.0) * 0.37).sin();
    let q: [f64; floating::DOFS] = std::array::from_fn(|k| f(k, 0.6));
    let qd: [f64; floating::DOFS] = std::array::from_fn(|k| f(k + 7, 3.0));
    let tau: [f64; floating::DOFS] = std::array::from_fn(|k| f(k + 13, 20.0));
    let loads = [
        [12.0, 40.0, 500.0, 0.1, 0.3, 0.0, 0.0, 0.0, 2.0],
        [-8.0, -30.0, 250.0, -0.1, -0.2, 0.0, 0.0, 0.0, -1.0],
    ];
    let loaded: Vec<usize> = floating::FLOATING_LOADS
        .iter()
        .map(|segment| model.segment_id(segment).expect("a loaded segment"))
        .collect();
    let external = gaitgen::dynamics::measured_wrenches(model.segments.len(), &loaded, &loads);
    let mut group = c.benchmark_group("forward");
    group.bench_function("mass matrix/reference", |b| {
        b.iter(|| {
            black_box(
                reference
                    .mass_matrix(black_box(&q))
                    .map(|m| m[40])
                    .unwrap_or(f64::NAN),
            )
        })
    });
    group.bench_function("mass matrix/generated", |b| {
        b.iter(|| black_box(floating::floating_mass_matrix(black_box(&q))))
    });
    group.bench_function("bias/reference", |b| {
        b.iter(|| {
            black_box(
                reference
                    .bias(black_box(&q), black_box(&qd), Some(black_box(&external)))
                    .map(|t| t[1])
                    .unwrap_or(f64::NAN),
            )
        })
    });
    group.bench_function("bias/generated", |b| {
        b.iter(|| {
            black_box(floating::floating_bias(
                black_box(&q),
                black_box(&qd),
                black_box(&loads),
            ))
        })
    });
    group.bench_function("forward dynamics/reference", |b| {
        b.iter(|| {
            black_box(
                reference
                    .forward_dynamics(
                        black_box(&q),
                        black_box(&qd),
                        black_box(&tau),
                        Some(black_box(&external)),
                    )
                    .map(|a| a[1])
                    .unwrap_or(f64::NAN),
            )
        })
    });
    group.bench_function("forward dynamics/generated", |b| {
        b.iter(|| {
            black_box(floating::floating_forward_dynamics(
                black_box(&q),
                black_box(&qd),
                black_box(&tau),
                black_box(&loads),
            ))
        })
    });
    group.finish();
}

criterion_group!(benches, forward, integrate);
criterion_main!(benches);

// The tests' dual number and its `Scalar` impl, for the trapezoidal rule's Jacobians.
#[path = "../tests/common/dual.rs"]
mod dual;
/// Where the tests' `dual_scalar!` finds the dual number.
mod common {
    pub(crate) use super::dual;
}
use dual::Dual;
dual_scalar!(floating);

const N: usize = floating::DOFS;

/// The skeleton falling freely through its generated forward dynamics; Jacobians by dual
/// numbers, one coordinate or velocity at a time.
struct FreeFall;

impl gaitgen::integrate::System for FreeFall {
    fn dofs(&self) -> usize {
        N
    }
    fn acceleration(&mut self, _t: f64, q: &[f64], qd: &[f64], qdd: &mut [f64]) {
        let q: &[f64; N] = q.try_into().expect("N values");
        let qd: &[f64; N] = qd.try_into().expect("N values");
        qdd.copy_from_slice(&floating::floating_forward_dynamics(
            q,
            qd,
            &[0.0; N],
            &[[0.0; 9]; 2],
        ));
    }
    fn jacobian(&mut self, _t: f64, q: &[f64], qd: &[f64], dq: &mut [f64], dqd: &mut [f64]) {
        let zero = [Dual(0.0, 0.0); N];
        let loads = [[Dual(0.0, 0.0); 9]; 2];
        for j in 0..2 * N {
            let seed = |i: usize| if i == j { 1.0 } else { 0.0 };
            let qj: [Dual; N] = std::array::from_fn(|i| Dual(q[i], seed(i)));
            let qdj: [Dual; N] = std::array::from_fn(|i| Dual(qd[i], seed(N + i)));
            let a = floating::floating_forward_dynamics(&qj, &qdj, &zero, &loads);
            for i in 0..N {
                if j < N {
                    dq[i * N + j] = a[i].1;
                } else {
                    dqd[i * N + j - N] = a[i].1;
                }
            }
        }
    }
}

/// One step of each integrator on the skeleton's free fall (1 ms).
fn integrate(c: &mut Criterion) {
    use gaitgen::integrate::{Integrator, Method};
    let f = |k: usize, a: f64| a * ((k as f64 + 1.0) * 0.37).sin();
    let mut q: [f64; N] = std::array::from_fn(|k| f(k, 0.4));
    q[3] = 1.0;
    let qd: [f64; N] = std::array::from_fn(|k| f(k + 7, 1.0));
    let mut group = c.benchmark_group("integrate");
    for (name, method) in [
        ("semi-implicit euler", Method::SemiImplicitEuler),
        ("rk4", Method::Rk4),
        ("trapezoidal", Method::Trapezoidal),
    ] {
        let mut it = Integrator::new(method, 1e-3, N).unwrap_or_else(|e| panic!("{e}"));
        group.bench_function(name, |b| {
            b.iter(|| {
                let (mut q, mut qd) = (black_box(q), black_box(qd));
                let ok = it.step(&mut FreeFall, 0.0, &mut q, &mut qd).is_ok();
                black_box((q[1], ok))
            })
        });
    }
    group.finish();
}
