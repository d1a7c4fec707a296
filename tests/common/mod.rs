//! Shared by the workspace tests: models, a small deterministic random generator, smooth
//! trajectories, and mechanical quantities computed from segment motions.
#![allow(dead_code)]

pub mod dual;
pub mod pinocchio;

use gaitgen::Model;
use gaitgen::dynamics::{Input, Reference, Workspace, Wrench};
use nalgebra::Vector3;

/// The reference's external wrenches of a floating phase's measured loads (force, point,
/// torque; the generated functions' layout): on each loaded segment the force, with the moment
/// `point x force + torque` about the ground origin; zero on every other segment. Written out
/// here, not through `gaitgen::dynamics::measured_wrenches`, which the generated code records:
/// the tests hold the library's conversion against this one.
pub fn wrenches(model: &Model, phase: usize, loads: &[[f64; 9]]) -> Vec<Wrench<f64>> {
    let mut external = vec![Wrench::zero(); model.segments.len()];
    for (&b, l) in model.phases[phase].supports.iter().zip(loads) {
        let v = |i: usize| Vector3::new(l[i], l[i + 1], l[i + 2]);
        let (force, point, torque) = (v(0), v(3), v(6));
        external[b].force += force;
        external[b].moment += point.cross(&force) + torque;
    }
    external
}

/// The default skeleton with its floating pelvis and floating phase, as shipped
/// (`generated-model/skeleton.toml`).
pub fn default_floating() -> Model {
    generated_model::model().unwrap_or_else(|e| panic!("{e}"))
}

/// `|a - b|` relative to the larger of 1 and `|b|`: the agreement the tests ask for.
pub fn error(a: f64, b: f64) -> f64 {
    (a - b).abs() / b.abs().max(1.0)
}

/// A fixture's JSON array of numbers.
pub fn numbers(v: &serde_json::Value) -> Vec<f64> {
    v.as_array()
        .expect("an array")
        .iter()
        .map(|x| x.as_f64().expect("a number"))
        .collect()
}

/// A model from `tests/models/NAME.toml`, or the default model for `"default"`.
pub fn model(name: &str) -> Model {
    if name == "default" {
        return generated_model::model().unwrap_or_else(|e| panic!("{e}"));
    }
    let path = format!("{}/tests/models/{name}.toml", env!("CARGO_MANIFEST_DIR"));
    gaitgen::load_spec_file(&path).unwrap_or_else(|e| panic!("{e}"))
}

/// SplitMix64: deterministic, dependency-free, good enough to draw test states.
pub struct Rng(u64);

impl Rng {
    pub fn new(seed: u64) -> Rng {
        Rng(seed)
    }
    pub fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9e37_79b9_7f4a_7c15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        z ^ (z >> 31)
    }
    /// Uniform in [a, b).
    pub fn uniform(&mut self, a: f64, b: f64) -> f64 {
        a + (b - a) * ((self.next_u64() >> 11) as f64 / (1u64 << 53) as f64)
    }
    pub fn vector(&mut self, n: usize, a: f64, b: f64) -> Vec<f64> {
        (0..n).map(|_| self.uniform(a, b)).collect()
    }
}

/// A random state: angles over the full circle, velocities and accelerations of the size seen
/// in walking and running.
pub fn random_state(model: &Model, rng: &mut Rng) -> (Vec<f64>, Vec<f64>, Vec<f64>) {
    let n = model.dofs.len();
    let pi = std::f64::consts::PI;
    (
        rng.vector(n, -pi, pi),
        rng.vector(n, -6.0, 6.0),
        rng.vector(n, -40.0, 40.0),
    )
}

/// `q_i(t) = c_i + a_i sin(w_i t + p_i) + b_i sin(2 w_i t + r_i)`, with exact derivatives.
pub struct Trajectory {
    c: Vec<f64>,
    a: Vec<f64>,
    b: Vec<f64>,
    w: Vec<f64>,
    p: Vec<f64>,
    r: Vec<f64>,
}

impl Trajectory {
    pub fn random(model: &Model, rng: &mut Rng) -> Trajectory {
        let n = model.dofs.len();
        Trajectory {
            c: rng.vector(n, -1.0, 1.0),
            a: rng.vector(n, -0.8, 0.8),
            b: rng.vector(n, -0.3, 0.3),
            w: rng.vector(n, 2.0, 9.0),
            p: rng.vector(n, 0.0, 6.0),
            r: rng.vector(n, 0.0, 6.0),
        }
    }

    pub fn at(&self, t: f64) -> (Vec<f64>, Vec<f64>, Vec<f64>) {
        let n = self.c.len();
        let mut q = vec![0.0; n];
        let mut qd = vec![0.0; n];
        let mut qdd = vec![0.0; n];
        for i in 0..n {
            let (s1, c1) = (self.w[i] * t + self.p[i]).sin_cos();
            let (s2, c2) = (2.0 * self.w[i] * t + self.r[i]).sin_cos();
            let (w, w2) = (self.w[i], 2.0 * self.w[i]);
            q[i] = self.c[i] + self.a[i] * s1 + self.b[i] * s2;
            qd[i] = self.a[i] * w * c1 + self.b[i] * w2 * c2;
            qdd[i] = -self.a[i] * w * w * s1 - self.b[i] * w2 * w2 * s2;
        }
        (q, qd, qdd)
    }
}

/// Largest error over the outputs, each relative to its own size but at least a thousandth of
/// the largest output (so that values passing through zero are judged against the terms that
/// cancel there).
pub fn worst_error(generated: &[f64], reference: &[f64]) -> f64 {
    let scale = reference.iter().fold(0.0f64, |m, x| m.max(x.abs()));
    generated
        .iter()
        .zip(reference)
        .map(|(g, r)| (g - r).abs() / r.abs().max(1e-3 * scale).max(f64::MIN_POSITIVE))
        .fold(0.0, f64::max)
}

/// Runs a phase and returns a copy of the workspace (segment motions).
pub fn solve(
    r: &mut Reference,
    phase: usize,
    q: &[f64],
    qd: &[f64],
    qdd: &[f64],
    sta: f64,
) -> gaitgen::dynamics::Output<f64> {
    r.solve(
        phase,
        &Input {
            q,
            qd,
            qdd,
            sta,
            external: None,
        },
    )
    .unwrap_or_else(|e| panic!("{e}"))
    .clone()
}

fn num(model: &Model, v: gaitgen::model::Value) -> f64 {
    v.nominal(model)
}

/// Centre of mass of segment `b` in the ground frame.
pub fn segment_com(model: &Model, ws: &Workspace<f64>, b: usize) -> Vector3<f64> {
    let m = &ws.motion[b];
    let c = model.segments[b].com.map(|v| num(model, v));
    m.position + m.rotation * Vector3::from(c)
}

/// Whole-body centre of mass in the ground frame.
pub fn body_com(model: &Model, ws: &Workspace<f64>) -> Vector3<f64> {
    let mut sum = Vector3::zeros();
    for b in 0..model.segments.len() {
        sum += segment_com(model, ws, b) * num(model, model.segments[b].mass);
    }
    sum / model.total_mass()
}

fn inertia(model: &Model, b: usize) -> nalgebra::Matrix3<f64> {
    nalgebra::Matrix3::from_fn(|i, j| num(model, model.segments[b].inertia[i][j]))
}

/// Velocity of segment `b`'s centre of mass, ground frame, from the solver's velocities.
pub fn segment_com_velocity(model: &Model, ws: &Workspace<f64>, b: usize) -> Vector3<f64> {
    let m = &ws.motion[b];
    let c = Vector3::from(model.segments[b].com.map(|v| num(model, v)));
    m.rotation * (m.v + m.w.cross(&c))
}

/// Kinetic plus potential energy (potential zero at the ground origin).
pub fn energy(model: &Model, ws: &Workspace<f64>) -> f64 {
    let g = Vector3::from(model.gravity);
    let mut e = 0.0;
    for b in 0..model.segments.len() {
        let m = num(model, model.segments[b].mass);
        let v = segment_com_velocity(model, ws, b);
        let w = ws.motion[b].w;
        e += 0.5 * m * v.norm_squared() + 0.5 * w.dot(&(inertia(model, b) * w));
        e -= m * g.dot(&segment_com(model, ws, b));
    }
    e
}

/// Angular momentum about the ground origin, ground frame.
pub fn angular_momentum(model: &Model, ws: &Workspace<f64>) -> Vector3<f64> {
    let mut h = Vector3::zeros();
    for b in 0..model.segments.len() {
        let m = num(model, model.segments[b].mass);
        let mo = &ws.motion[b];
        h += segment_com(model, ws, b).cross(&(segment_com_velocity(model, ws, b) * m));
        h += mo.rotation * (inertia(model, b) * mo.w);
    }
    h
}

/// Linear momentum, ground frame.
pub fn linear_momentum(model: &Model, ws: &Workspace<f64>) -> Vector3<f64> {
    (0..model.segments.len())
        .map(|b| segment_com_velocity(model, ws, b) * num(model, model.segments[b].mass))
        .sum()
}

/// The time derivative at 0 of `f` by the fourth-order central difference with step `h`.
pub fn derivative<T>(h: f64, mut f: impl FnMut(f64) -> T) -> T
where
    T: std::ops::Sub<Output = T> + std::ops::Mul<f64, Output = T> + std::ops::Add<Output = T>,
{
    let (m2, m1, p1, p2) = (f(-2.0 * h), f(-h), f(h), f(2.0 * h));
    (m2 - p2 + (p1 - m1) * 8.0) * (1.0 / (12.0 * h))
}

/// Largest absolute difference over paired slices.
pub fn max_diff(a: &[f64], b: &[f64]) -> f64 {
    assert_eq!(a.len(), b.len());
    a.iter()
        .zip(b)
        .map(|(x, y)| (x - y).abs())
        .fold(0.0, f64::max)
}

/// The generalised forces of the reference at one state (`sta` 0).
pub fn tau_of(
    reference: &mut Reference,
    phase: usize,
    q: &[f64],
    qd: &[f64],
    qdd: &[f64],
    external: Option<&[Wrench<f64>]>,
) -> Vec<f64> {
    let input = Input {
        q,
        qd,
        qdd,
        sta: 0.0,
        external,
    };
    reference.solve(phase, &input).unwrap().tau.clone()
}

/// The segments' kinetic energy, from the reference kinematics' segment motions.
pub fn kinetic_energy(
    model: &Model,
    reference: &mut Reference,
    phase: usize,
    q: &[f64],
    qd: &[f64],
) -> f64 {
    let ws = reference.kinematics(phase, q, qd).unwrap().clone();
    (0..model.segments.len())
        .map(|b| {
            let s = &model.segments[b];
            let m = s.mass.nominal(model);
            let i = nalgebra::Matrix3::from_fn(|r, c| s.inertia[r][c].nominal(model));
            let w: Vector3<f64> = ws.motion[b].w;
            let v = segment_com_velocity(model, &ws, b);
            0.5 * m * v.norm_squared() + 0.5 * w.dot(&(i * w))
        })
        .sum()
}
