//! The mass matrix, bias and forward dynamics of the default skeleton's floating phase
//! (generated for the benchmarks with every optional function), one evaluation on the same state with measured
//! loads on both feet: the interpreted reference (`gaitgen::dynamics::Forward`) against the
//! generated functions. Pinocchio's CRBA and ABA on the same model are timed by the C++ harness
//! of `../shared/tools/pinref` (README, "Forward dynamics"). Then one step of each integrator,
//! and one tracked gait cycle (`gaitgen::track`).

use std::hint::black_box;

use criterion::{Criterion, criterion_group, criterion_main};
use gaitgen::dynamics::Forward;

#[allow(dead_code)]
mod floating {
    include!(concat!(env!("OUT_DIR"), "/salehi2017_floating.rs"));
}

fn forward(c: &mut Criterion) {
    let model = generated_model::model().unwrap_or_else(|e| panic!("{e}"));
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

criterion_group!(benches, forward, integrate, tracking);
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

/// The generated floating phase as a tracking plant: inverse and forward dynamics with the
/// loads on the feet, the forward dynamics' tangent by dual numbers.
struct GeneratedPlant {
    moved: Vec<usize>,
}

/// The plant's loads as the generated functions take them (missing ones zero).
fn feet(loads: &[gaitgen::track::Load]) -> [[f64; 9]; 2] {
    std::array::from_fn(|i| loads.get(i).copied().unwrap_or([0.0; 9]))
}

impl gaitgen::track::Plant for GeneratedPlant {
    fn dofs(&self) -> usize {
        N
    }
    fn moved(&self) -> &[usize] {
        &self.moved
    }
    fn loads(&self) -> usize {
        2
    }
    fn inverse(
        &mut self,
        q: &[f64],
        qd: &[f64],
        qdd: &[f64],
        loads: &[gaitgen::track::Load],
        tau: &mut [f64],
    ) {
        let a = |x: &[f64]| -> [f64; N] { x.try_into().expect("N values") };
        let out = floating::floating(&a(q), &a(qd), &a(qdd), &feet(loads));
        tau.copy_from_slice(&out.tau);
    }
    fn forward(
        &mut self,
        q: &[f64],
        qd: &[f64],
        tau: &[f64],
        loads: &[gaitgen::track::Load],
        qdd: &mut [f64],
    ) {
        let a = |x: &[f64]| -> [f64; N] { x.try_into().expect("N values") };
        qdd.copy_from_slice(&floating::floating_forward_dynamics(
            &a(q),
            &a(qd),
            &a(tau),
            &feet(loads),
        ));
    }
    fn forward_tangent(
        &mut self,
        q: &[f64],
        qd: &[f64],
        tau: &[f64],
        loads: &[gaitgen::track::Load],
        dq: &[f64],
        dqd: &[f64],
        dtau: &[f64],
        dqdd: &mut [f64],
    ) {
        let d = |x: &[f64], dx: &[f64]| -> [Dual; N] { std::array::from_fn(|i| Dual(x[i], dx[i])) };
        let a = floating::floating_forward_dynamics(
            &d(q, dq),
            &d(qd, dqd),
            &d(tau, dtau),
            &feet(loads).map(|l| l.map(|x| Dual(x, 0.0))),
        );
        for (o, x) in dqdd.iter_mut().zip(a) {
            *o = x.1;
        }
    }
}

/// One gait cycle (the default cycle, 1.1 s) tracked at 1 ms with every DOF actuated: computed
/// torque control (c_P = 1e3) with the trapezoidal rule and with RK4, and PD with feedforward
/// (trapezoidal, its Jacobians by duals), through the generated floating phase; computed
/// torque control through the interpreted one.
fn tracking(c: &mut Criterion) {
    use gaitgen::integrate::Method;
    use gaitgen::track::{
        Controller, InterpretedPlant, ReferenceMotion, TrackOptions, default_floating_model, track,
    };
    let model = default_floating_model().unwrap_or_else(|e| panic!("{e}"));
    let (_, motion) = gaitgen::cycle::default_cycle(&model).unwrap_or_else(|e| panic!("{e}"));
    let reference =
        ReferenceMotion::from_cycle(&model, &motion, 100).unwrap_or_else(|e| panic!("{e}"));
    let moved: Vec<usize> = (0..N).filter(|&d| d != model.rollover.dof).collect();
    let mut generated = GeneratedPlant { moved };
    let mut interpreted = InterpretedPlant::new(&model).unwrap_or_else(|e| panic!("{e}"));
    let ctc = Controller::computed_torque(1e3);
    let pd = Controller::seed_pd(&model, 350.0, 1.0);
    let options = |method| {
        let mut o = TrackOptions::new(&reference, 1e-3);
        o.method = method;
        o
    };
    let mut group = c.benchmark_group("track");
    group.sample_size(10);
    let cases = [
        ("ctc trapezoidal/generated", &ctc, Method::Trapezoidal),
        ("ctc rk4/generated", &ctc, Method::Rk4),
        ("pd trapezoidal/generated", &pd, Method::Trapezoidal),
    ];
    for (name, controller, method) in cases {
        let o = options(method);
        group.bench_function(format!("cycle at 1 ms, {name}"), |b| {
            b.iter(|| {
                let run = track(&model, &mut generated, &reference, controller, &o, |_| {});
                black_box(run.map(|r| r.errors.angle).unwrap_or(f64::NAN))
            })
        });
    }
    let o = options(Method::Trapezoidal);
    group.bench_function("cycle at 1 ms, ctc trapezoidal/interpreted", |b| {
        b.iter(|| {
            let run = track(&model, &mut interpreted, &reference, &ctc, &o, |_| {});
            black_box(run.map(|r| r.errors.angle).unwrap_or(f64::NAN))
        })
    });
    group.finish();
}
