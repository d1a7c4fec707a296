//! Fixed-step integrators of second-order systems `qdd = f(t, q, qd)`: semi-implicit
//! (symplectic) Euler, the classical fourth-order Runge-Kutta, and the implicit trapezoidal
//! rule solved by Newton iterations on the step's residual with the system's exact Jacobians.
//!
//! A step that leaves the finite numbers, or whose Newton iterations do not converge, is
//! reported as [`IntegrateError::Diverged`] with the time it started at; nothing panics.

use std::fmt;

/// A second-order system: its accelerations and, for the implicit rule, their exact
/// derivatives.
pub trait System {
    /// The number of coordinates.
    fn dofs(&self) -> usize;
    /// `qdd = f(t, q, qd)` into `qdd`.
    fn acceleration(&mut self, t: f64, q: &[f64], qd: &[f64], qdd: &mut [f64]);
    /// `df/dq` and `df/dqd` at `(t, q, qd)`, row-major `n x n` (row: the acceleration,
    /// column: the coordinate). Exact derivatives (by hand, or forward-mode duals through
    /// generic code), not differences.
    fn jacobian(&mut self, t: f64, q: &[f64], qd: &[f64], dq: &mut [f64], dqd: &mut [f64]);
}

/// Which rule a step takes.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Method {
    /// `qd += h f(t, q, qd); q += h qd` (velocity first: symplectic for a conservative `f`).
    SemiImplicitEuler,
    /// The classical fourth-order Runge-Kutta on `(q, qd)`.
    Rk4,
    /// `q1 = q0 + h/2 (qd0 + qd1)`, `qd1 = qd0 + h/2 (f0 + f1)`, solved for `qd1` by Newton
    /// iterations with the exact Jacobian, formed once a step unless the iterations stall.
    Trapezoidal,
}

impl Method {
    /// `trapezoidal`, `rk4` or `euler` (the semi-implicit rule), as the command names them.
    pub fn parse(text: &str) -> Option<Method> {
        match text {
            "trapezoidal" => Some(Method::Trapezoidal),
            "rk4" => Some(Method::Rk4),
            "euler" => Some(Method::SemiImplicitEuler),
            _ => None,
        }
    }
}

#[derive(Clone, Debug, PartialEq)]
pub enum IntegrateError {
    /// The state left the finite numbers, or the implicit rule's iterations did not converge,
    /// in the step from `time`.
    Diverged { time: f64 },
    /// `q` and `qd` do not have the system's length.
    Length { expected: usize, found: usize },
    /// The step is not a positive finite number.
    Step(f64),
}

impl fmt::Display for IntegrateError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            IntegrateError::Diverged { time } => write!(f, "failed at t = {time} s"),
            IntegrateError::Length { expected, found } => {
                write!(f, "the state has {found} values; the system has {expected}")
            }
            IntegrateError::Step(h) => write!(f, "the step {h} is not a positive finite number"),
        }
    }
}

impl std::error::Error for IntegrateError {}

/// Newton iterations of one implicit step at most, and the tolerance on the acceleration's
/// update relative to its size.
const NEWTON_ITERATIONS: usize = 20;
const NEWTON_TOLERANCE: f64 = 1e-12;
/// The implicit rule's iteration matrix is formed anew at least every this many steps.
const REFORM_STEPS: usize = 50;

/// A fixed-step integrator with its scratch space (allocated once).
#[derive(Clone, Debug)]
pub struct Integrator {
    method: Method,
    h: f64,
    n: usize,
    k: Vec<Vec<f64>>,
    jq: Vec<f64>,
    jqd: Vec<f64>,
    matrix: Vec<f64>,
    pivots: Vec<usize>,
    /// Per column of the factors, whether it has entries below and above the diagonal.
    columns: Vec<[bool; 2]>,
    /// Whether `matrix` holds a factored iteration matrix, and the steps since it was formed.
    factored: bool,
    age: usize,
    /// The end time of the last converged implicit step (its state and accelerations are in
    /// `k`).
    last_time: Option<f64>,
}

impl Integrator {
    pub fn new(method: Method, h: f64, n: usize) -> Result<Integrator, IntegrateError> {
        if !(h.is_finite() && h > 0.0) {
            return Err(IntegrateError::Step(h));
        }
        Ok(Integrator {
            method,
            h,
            n,
            k: vec![vec![0.0; n]; 10],
            jq: vec![0.0; n * n],
            jqd: vec![0.0; n * n],
            matrix: vec![0.0; n * n],
            pivots: vec![0; n],
            columns: vec![[true; 2]; n],
            factored: false,
            age: 0,
            last_time: None,
        })
    }

    /// One step from `t`: `q` and `qd` are advanced in place.
    pub fn step(
        &mut self,
        system: &mut impl System,
        t: f64,
        q: &mut [f64],
        qd: &mut [f64],
    ) -> Result<(), IntegrateError> {
        let n = self.n;
        for len in [q.len(), qd.len(), system.dofs()] {
            if len != n {
                return Err(IntegrateError::Length {
                    expected: n,
                    found: len,
                });
            }
        }
        let converged = match self.method {
            Method::SemiImplicitEuler => {
                self.euler(system, t, q, qd);
                true
            }
            Method::Rk4 => {
                self.rk4(system, t, q, qd);
                true
            }
            Method::Trapezoidal => self.trapezoidal(system, t, q, qd),
        };
        if converged && q.iter().chain(qd.iter()).all(|x| x.is_finite()) {
            Ok(())
        } else {
            Err(IntegrateError::Diverged { time: t })
        }
    }

    /// Steps from `t0` until `t0 + steps h`, calling `each(t, q, qd)` after every step.
    pub fn run(
        &mut self,
        system: &mut impl System,
        t0: f64,
        steps: usize,
        q: &mut [f64],
        qd: &mut [f64],
        mut each: impl FnMut(f64, &[f64], &[f64]),
    ) -> Result<(), IntegrateError> {
        for i in 0..steps {
            let t = t0 + i as f64 * self.h;
            self.step(system, t, q, qd)?;
            each(t + self.h, q, qd);
        }
        Ok(())
    }

    fn euler(&mut self, system: &mut impl System, t: f64, q: &mut [f64], qd: &mut [f64]) {
        let h = self.h;
        let a = &mut self.k[0];
        system.acceleration(t, q, qd, a);
        for i in 0..self.n {
            qd[i] += h * a[i];
            q[i] += h * qd[i];
        }
    }

    fn rk4(&mut self, system: &mut impl System, t: f64, q: &mut [f64], qd: &mut [f64]) {
        let (h, n) = (self.h, self.n);
        // k[0..4]: accelerations, k[4..8]: velocities of the four stages; k[8], k[9]: the
        // stage's state.
        let (stages, state) = self.k.split_at_mut(8);
        let (sq, sqd) = state.split_at_mut(1);
        let (sq, sqd) = (&mut sq[0], &mut sqd[0]);
        let weights = [0.0, 0.5, 0.5, 1.0];
        for s in 0..4 {
            for i in 0..n {
                let (dq, dqd) = if s == 0 {
                    (0.0, 0.0)
                } else {
                    (stages[4 + s - 1][i], stages[s - 1][i])
                };
                sq[i] = q[i] + weights[s] * h * dq;
                sqd[i] = qd[i] + weights[s] * h * dqd;
            }
            stages[4 + s].copy_from_slice(sqd);
            system.acceleration(t + weights[s] * h, sq, sqd, &mut stages[s]);
        }
        for i in 0..n {
            q[i] +=
                h / 6.0 * (stages[4][i] + 2.0 * stages[5][i] + 2.0 * stages[6][i] + stages[7][i]);
            qd[i] +=
                h / 6.0 * (stages[0][i] + 2.0 * stages[1][i] + 2.0 * stages[2][i] + stages[3][i]);
        }
    }

    /// The unknown is the end velocity `v`: `q1 = q0 + h/2 (qd0 + v)`, and the residual
    /// `r(v) = v - qd0 - h/2 (f0 + f(t + h, q1(v), v))`, whose Jacobian is
    /// `I - h/2 (h/2 df/dq + df/dqd)`. Returns whether the iterations converged.
    fn trapezoidal(
        &mut self,
        system: &mut impl System,
        t: f64,
        q: &mut [f64],
        qd: &mut [f64],
    ) -> bool {
        let (h, n) = (self.h, self.n);
        let [f0, v, q1, f1, r, dv, last_q, last_qd, last_f, ..] = &mut self.k[..] else {
            return false;
        };
        // First same as last: a step that starts where the previous one converged takes the
        // accelerations of its last iteration (a state within the tolerance of this one).
        // (The times may differ in the last bits: `t0 + k h` against `t0 + (k - 1) h + h`.)
        let same_time = self
            .last_time
            .is_some_and(|l| (l - t).abs() <= 4.0 * f64::EPSILON * t.abs().max(h));
        if same_time && q == &last_q[..] && qd == &last_qd[..] {
            f0.copy_from_slice(last_f);
        } else {
            system.acceleration(t, q, qd, f0);
        }
        // Start from the explicit Euler guess.
        for i in 0..n {
            v[i] = qd[i] + h * f0[i];
        }
        let mut converged = false;
        // Newton's iteration matrix is formed and factored once and kept, across steps too
        // (the chord method of stiff solvers: each iteration is one evaluation and a
        // back-substitution); it is formed anew at the current iterate when the iterations stop
        // contracting fast, and after `REFORM_STEPS` steps. The converged step is the same to
        // the tolerance.
        if self.age >= REFORM_STEPS {
            self.factored = false;
        }
        self.age += 1;
        let mut factored = self.factored;
        let mut last_update = f64::INFINITY;
        for _ in 0..NEWTON_ITERATIONS {
            for i in 0..n {
                q1[i] = q[i] + 0.5 * h * (qd[i] + v[i]);
            }
            system.acceleration(t + h, q1, v, f1);
            for i in 0..n {
                r[i] = v[i] - qd[i] - 0.5 * h * (f0[i] + f1[i]);
            }
            if !factored {
                system.jacobian(t + h, q1, v, &mut self.jq, &mut self.jqd);
                for i in 0..n {
                    for j in 0..n {
                        let identity = if i == j { 1.0 } else { 0.0 };
                        self.matrix[i * n + j] = identity
                            - 0.5 * h * (0.5 * h * self.jq[i * n + j] + self.jqd[i * n + j]);
                    }
                }
                if !lu_factor(&mut self.matrix, &mut self.pivots, n) {
                    self.factored = false;
                    return false;
                }
                off_diagonal(&self.matrix, n, &mut self.columns);
                factored = true;
                self.age = 0;
            }
            dv.copy_from_slice(r);
            lu_solve(&self.matrix, &self.pivots, &self.columns, dv, n);
            let mut size = 0.0f64;
            let mut update = 0.0f64;
            for i in 0..n {
                v[i] -= dv[i];
                size = size.max(v[i].abs());
                update = update.max(dv[i].abs());
            }
            if !update.is_finite() {
                return false;
            }
            if update <= NEWTON_TOLERANCE * size.max(1.0) {
                converged = true;
                break;
            }
            if update > 0.25 * last_update {
                factored = false;
            }
            last_update = update;
        }
        self.factored = factored && converged;
        for i in 0..n {
            q[i] += 0.5 * h * (qd[i] + v[i]);
        }
        qd.copy_from_slice(v);
        self.last_time = None;
        if converged {
            last_q.copy_from_slice(q);
            last_qd.copy_from_slice(qd);
            last_f.copy_from_slice(f1);
            self.last_time = Some(t + h);
        }
        converged
    }
}

/// Factors `a` (row-major `n x n`) in place as `P a = L U` with partial pivoting, the row
/// swaps in `pivots`; false for a singular matrix.
pub(crate) fn lu_factor(a: &mut [f64], pivots: &mut [usize], n: usize) -> bool {
    for c in 0..n {
        let Some(p) = (c..n).max_by(|&i, &j| a[i * n + c].abs().total_cmp(&a[j * n + c].abs()))
        else {
            return false;
        };
        if a[p * n + c] == 0.0 || !a[p * n + c].is_finite() {
            return false;
        }
        pivots[c] = p;
        if p != c {
            for j in 0..n {
                a.swap(p * n + j, c * n + j);
            }
        }
        for i in c + 1..n {
            let l = a[i * n + c] / a[c * n + c];
            a[i * n + c] = l;
            for j in c + 1..n {
                a[i * n + j] -= l * a[c * n + j];
            }
        }
    }
    true
}

/// Which columns of the factors have entries off the diagonal: `[below in L, above in U]`.
pub(crate) fn off_diagonal(a: &[f64], n: usize, columns: &mut [[bool; 2]]) {
    for (c, flags) in columns.iter_mut().enumerate().take(n) {
        *flags = [
            (c + 1..n).any(|i| a[i * n + c] != 0.0),
            (0..c).any(|i| a[i * n + c] != 0.0),
        ];
    }
}

/// Solves `a x = b` in place with the factors of [`lu_factor`], column by column, skipping the
/// columns [`off_diagonal`] found empty (a tracking controller's matrix is often diagonal).
pub(crate) fn lu_solve(
    a: &[f64],
    pivots: &[usize],
    columns: &[[bool; 2]],
    b: &mut [f64],
    n: usize,
) {
    // The factors' rows were swapped whole, so the swaps apply to `b` first, in order.
    for (c, &p) in pivots.iter().enumerate().take(n) {
        b.swap(c, p);
    }
    for c in 0..n {
        if columns[c][0] {
            let x = b[c];
            for i in c + 1..n {
                b[i] -= a[i * n + c] * x;
            }
        }
    }
    for c in (0..n).rev() {
        let x = b[c] / a[c * n + c];
        b[c] = x;
        if columns[c][1] {
            for i in 0..c {
                b[i] -= a[i * n + c] * x;
            }
        }
    }
}

#[cfg(test)]
mod tests {
    //! On a pendulum `qdd = -(g/l) sin q`: its period against the closed form
    //! `T = 4 sqrt(l/g) K(sin(q0/2))` (the complete elliptic integral by the
    //! arithmetic-geometric mean), its energy drift per method and step, and divergence.
    use super::*;

    #[test]
    fn the_factors_solve_dense_pivoted_and_diagonal_systems() {
        let n = 6;
        // Zeros on the first two diagonal entries: the factorisation must pivot (condition
        // number 44).
        let dense: Vec<f64> = (0..n * n)
            .map(|k| {
                let (i, j) = ((k / n) as f64, (k % n) as f64);
                if k / n == k % n && k / n < 2 {
                    0.0
                } else {
                    1.0 / (1.0 + i + 2.0 * j) + 0.1 * ((k / n * (k % n) + 3 * (k / n)) % 5) as f64
                }
            })
            .collect();
        let diagonal: Vec<f64> = (0..n * n)
            .map(|k| {
                if k % (n + 1) == 0 {
                    1.0 + k as f64
                } else {
                    0.0
                }
            })
            .collect();
        for a in [dense, diagonal] {
            let x: Vec<f64> = (0..n).map(|i| (i as f64 + 1.0).sin()).collect();
            let mut b: Vec<f64> = (0..n)
                .map(|i| (0..n).map(|j| a[i * n + j] * x[j]).sum())
                .collect();
            let (mut f, mut pivots, mut columns) = (a.clone(), vec![0; n], vec![[true; 2]; n]);
            assert!(lu_factor(&mut f, &mut pivots, n));
            off_diagonal(&f, n, &mut columns);
            lu_solve(&f, &pivots, &columns, &mut b, n);
            for i in 0..n {
                assert!(
                    (b[i] - x[i]).abs() < 1e-12,
                    "{i}: {} against {}",
                    b[i],
                    x[i]
                );
            }
        }
        let mut singular = vec![0.0; n * n];
        assert!(!lu_factor(&mut singular, &mut vec![0; n], n));
    }

    struct Pendulum {
        w2: f64,
    }

    impl System for Pendulum {
        fn dofs(&self) -> usize {
            1
        }
        fn acceleration(&mut self, _t: f64, q: &[f64], _qd: &[f64], qdd: &mut [f64]) {
            qdd[0] = -self.w2 * q[0].sin();
        }
        fn jacobian(&mut self, _t: f64, q: &[f64], _qd: &[f64], dq: &mut [f64], dqd: &mut [f64]) {
            dq[0] = -self.w2 * q[0].cos();
            dqd[0] = 0.0;
        }
    }

    /// `K(k) = pi / (2 AGM(1, sqrt(1 - k^2)))`.
    fn elliptic_k(k: f64) -> f64 {
        let (mut a, mut b) = (1.0f64, (1.0 - k * k).sqrt());
        for _ in 0..30 {
            (a, b) = (0.5 * (a + b), (a * b).sqrt());
        }
        std::f64::consts::PI / (2.0 * a)
    }

    const G_OVER_L: f64 = 9.81;

    /// The time of the first upward zero crossing of `qd` after the start at rest at `q0 > 0`
    /// (a full period), interpolated linearly, and the largest relative energy error.
    fn period_and_drift(method: Method, h: f64, q0: f64) -> (f64, f64) {
        period_and_drift_until(method, h, q0, 5.0)
    }

    fn period_and_drift_until(method: Method, h: f64, q0: f64, end: f64) -> (f64, f64) {
        let mut p = Pendulum { w2: G_OVER_L };
        let mut it = Integrator::new(method, h, 1).unwrap();
        let energy = |q: f64, qd: f64| 0.5 * qd * qd + G_OVER_L * (1.0 - q.cos());
        let e0 = energy(q0, 0.0);
        let (mut q, mut qd) = ([q0], [0.0]);
        let (mut t, mut drift, mut crossings, mut period) = (0.0, 0.0f64, 0, f64::NAN);
        let mut last_qd = 0.0;
        while t < end {
            it.step(&mut p, t, &mut q, &mut qd).unwrap();
            t += h;
            drift = drift.max((energy(q[0], qd[0]) - e0).abs() / e0);
            // qd goes negative first, then positive, then negative again at a full period.
            if last_qd > 0.0 && qd[0] <= 0.0 && crossings == 0 {
                let frac = last_qd / (last_qd - qd[0]);
                period = t - h + frac * h;
                crossings = 1;
            }
            last_qd = qd[0];
        }
        (period, drift)
    }

    #[test]
    fn pendulum_period_and_energy_against_the_closed_form() {
        let q0: f64 = 1.0;
        let exact = 4.0 / G_OVER_L.sqrt() * elliptic_k((0.5 * q0).sin());
        for (method, h, period_tol, drift_tol) in [
            (Method::Rk4, 1e-3, 1e-9, 1e-11),
            (Method::Rk4, 1e-2, 1e-6, 1e-7),
            (Method::Trapezoidal, 1e-3, 2e-6, 1e-6),
            (Method::Trapezoidal, 1e-2, 2e-4, 1e-4),
            (Method::SemiImplicitEuler, 1e-3, 1e-6, 3e-3),
            (Method::SemiImplicitEuler, 1e-2, 1e-4, 3e-2),
        ] {
            let (period, drift) = period_and_drift(method, h, q0);
            let err = (period - exact).abs() / exact;
            eprintln!("{method:?} h = {h}: period error {err:.1e}, energy drift {drift:.1e}");
            assert!(
                err < period_tol,
                "{method:?} h={h}: period {period} against {exact}"
            );
            assert!(
                drift < drift_tol,
                "{method:?} h={h}: energy drift {drift:e}"
            );
        }
        // The trapezoidal rule is second order: ten times the step, a hundred times the error.
        let coarse = (period_and_drift(Method::Trapezoidal, 1e-2, q0).0 - exact).abs();
        let fine = (period_and_drift(Method::Trapezoidal, 1e-3, q0).0 - exact).abs();
        assert!(
            (50.0..200.0).contains(&(coarse / fine)),
            "order: {}",
            coarse / fine
        );
        // Semi-implicit Euler's energy error stays bounded (first order, no drift): the
        // error over 5 s is what it is over the first period.
        let (_, one) = period_and_drift_until(Method::SemiImplicitEuler, 1e-3, q0, 2.2);
        let (_, five) = period_and_drift(Method::SemiImplicitEuler, 1e-3, q0);
        assert!(five < 1.1 * one, "drift {one:e} -> {five:e}");
    }

    #[test]
    fn divergence_is_reported_with_its_time() {
        // A stiff unstable system: qdd = 1e8 q runs away.
        struct Away;
        impl System for Away {
            fn dofs(&self) -> usize {
                1
            }
            fn acceleration(&mut self, _t: f64, q: &[f64], _qd: &[f64], qdd: &mut [f64]) {
                qdd[0] = 1e8 * q[0] * q[0].abs().max(1.0);
            }
            fn jacobian(&mut self, _t: f64, q: &[f64], _: &[f64], dq: &mut [f64], dqd: &mut [f64]) {
                dq[0] = 2e8 * q[0].abs().max(1.0);
                dqd[0] = 0.0;
            }
        }
        for method in [Method::SemiImplicitEuler, Method::Rk4, Method::Trapezoidal] {
            let mut it = Integrator::new(method, 1e-2, 1).unwrap();
            let (mut q, mut qd) = ([1.0], [0.0]);
            let err = it.run(&mut Away, 0.0, 100_000, &mut q, &mut qd, |_, _, _| {});
            match err {
                Err(IntegrateError::Diverged { time }) => {
                    assert!((0.0..1.0).contains(&time), "{method:?}: {time}")
                }
                other => panic!("{method:?}: {other:?}"),
            }
        }
        assert!(Integrator::new(Method::Rk4, 0.0, 1).is_err());
        assert!(Integrator::new(Method::Rk4, f64::NAN, 1).is_err());
    }
}
