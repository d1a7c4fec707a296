//! A general constrained nonlinear-programming solver for gait prediction.
//!
//! [`solve`] minimises f(x) subject to c_E(x) = 0 and c_I(x) >= 0 by the augmented Lagrangian
//! method in its Powell-Hestenes-Rockafellar form, without bounds. Each outer iteration
//! minimises over x, unconstrained,
//!
//! L(x) = f + sum_E c (lambda + rho c / 2) + sum_I (max(0, mu - rho c)^2 - mu^2) / (2 rho)
//!
//! by L-BFGS (the `argmin` crate) with a strong-Wolfe line search of our own that backs off
//! from points where the problem is not finite. The multipliers then take their first-order
//! update (lambda + rho c_E, max(0, mu - rho c_I)), safeguarded to a box; the penalty rho grows
//! only when infeasibility and complementarity did not fall enough; the inner tolerance starts
//! loose and tightens tenfold per outer iteration.
//!
//! References: A. R. Conn, N. I. M. Gould, Ph. L. Toint (1991), *A globally convergent
//! augmented Lagrangian algorithm for optimization with general constraints and simple bounds*,
//! SIAM J. Numer. Anal. 28; E. G. Birgin, J. M. Martinez (2014), *Practical Augmented
//! Lagrangian Methods for Constrained Optimization*, SIAM (algorithm 4.1, whose penalty,
//! safeguard and first penalty rules are followed); J. Nocedal, S. J. Wright (2006),
//! *Numerical Optimization*, algorithms 3.5-3.6; W. W. Hager, H. Zhang (2005), SIAM J. Optim.
//! 16 (the approximate Wolfe conditions).

use std::cell::RefCell;
use std::fmt;
use std::time::{Duration, Instant};

use argmin::core::{
    CostFunction, Error, Gradient, IterState, KV, LineSearch, Problem, Solver, State,
    TerminationReason,
};
use argmin::solver::quasinewton::LBFGS;

/// A nonlinear program: an objective and constraints, with the gradient of a weighted sum.
///
/// [`solve`] calls `gradient` only at the x of the most recent `evaluate` call, so an
/// implementation may reuse the forward pass of `evaluate` (one reverse-mode pass per gradient).
pub trait Nlp {
    /// Number of variables.
    fn dim(&self) -> usize;
    /// Number of equality constraints c_j(x) = 0 (they come first in `c`).
    fn equalities(&self) -> usize;
    /// Number of inequality constraints c_j(x) >= 0 (after the equalities).
    fn inequalities(&self) -> usize;
    /// The objective at x, writing the constraints (equalities, then inequalities) into `c`.
    fn evaluate(&mut self, x: &[f64], c: &mut [f64]) -> f64;
    /// Writes into `grad` the gradient at x of  `f(x) + sum_j y[j] c_j(x)`.
    fn gradient(&mut self, x: &[f64], y: &[f64], grad: &mut [f64]);
}

/// The settings of [`solve`]; the defaults suit constraints scaled to order one.
#[derive(Clone, Debug, PartialEq)]
pub struct Options {
    /// Largest accepted violation max(|c_E|, max(0, -c_I)), absolute; it also bounds the
    /// complementarity measure |min(c_I, mu / rho)|. Default 1e-6.
    pub constraint_tolerance: f64,
    /// Final tolerance on the infinity norm of the augmented Lagrangian's gradient; the first
    /// inner solve uses its square root, each next one a tenth of the previous. Default 1e-6.
    pub optimality_tolerance: f64,
    /// The first penalty; `None` (default) takes Birgin and Martinez's automatic choice
    /// 10 max(1, |f|) / max(1, |violation|^2 / 2) at the start, clamped to [1e-8, 1e8].
    pub initial_penalty: Option<f64>,
    /// Factor by which the penalty grows when the violation did not fall enough. Default 10.
    pub penalty_growth: f64,
    /// The penalty grows unless the violation fell below this fraction of the previous outer
    /// iteration's. Default 0.25.
    pub violation_decrease: f64,
    /// Most outer (multiplier) iterations. Default 50.
    pub max_outer_iterations: usize,
    /// Most L-BFGS iterations per outer iteration. Default 1000.
    pub max_inner_iterations: usize,
    /// Most `evaluate` calls in all. Default 100 000.
    pub max_evaluations: usize,
    /// Optional wall-time limit, checked before every evaluation. Default none.
    pub time_limit: Option<Duration>,
    /// Number of correction pairs L-BFGS keeps. Default 10.
    pub lbfgs_memory: usize,
    /// The subproblems' multipliers are clamped to |lambda| <= this, 0 <= mu <= this
    /// (ALGENCAN's 1e20 by default).
    pub multiplier_bound: f64,
}

impl Default for Options {
    fn default() -> Self {
        Options {
            constraint_tolerance: 1e-6,
            optimality_tolerance: 1e-6,
            initial_penalty: None,
            penalty_growth: 10.0,
            violation_decrease: 0.25,
            max_outer_iterations: 50,
            max_inner_iterations: 1000,
            max_evaluations: 100_000,
            time_limit: None,
            lbfgs_memory: 10,
            multiplier_bound: 1e20,
        }
    }
}

impl Options {
    /// Names the first setting that makes no sense, if any.
    fn check(&self) -> Result<(), SolveError> {
        let positive = |v: f64| v.is_finite() && v > 0.0;
        let rules = [
            (
                positive(self.constraint_tolerance),
                "constraint_tolerance must be positive",
            ),
            (
                positive(self.optimality_tolerance),
                "optimality_tolerance must be positive",
            ),
            (
                self.initial_penalty.is_none_or(positive),
                "initial_penalty must be positive",
            ),
            (
                positive(self.penalty_growth - 1.0),
                "penalty_growth must be greater than 1",
            ),
            (
                positive(self.violation_decrease),
                "violation_decrease must be in (0, 1)",
            ),
            (
                self.violation_decrease < 1.0,
                "violation_decrease must be in (0, 1)",
            ),
            (
                self.max_outer_iterations > 0,
                "max_outer_iterations must be at least 1",
            ),
            (
                self.max_inner_iterations > 0,
                "max_inner_iterations must be at least 1",
            ),
            (
                self.max_evaluations > 0,
                "max_evaluations must be at least 1",
            ),
            (self.lbfgs_memory > 0, "lbfgs_memory must be at least 1"),
            (
                positive(self.multiplier_bound),
                "multiplier_bound must be positive",
            ),
        ];
        match rules.iter().find(|(ok, _)| !ok) {
            Some((_, what)) => Err(SolveError::InvalidOptions(what.to_string())),
            None => Ok(()),
        }
    }
}

/// Where the solver is: given to the progress callback after every inner (L-BFGS) iteration
/// and at the end of every outer iteration.
#[derive(Clone, Debug, PartialEq)]
pub struct Progress {
    /// The outer iteration, from 1.
    pub outer_iteration: usize,
    /// L-BFGS iterations so far, all outer iterations together.
    pub inner_iterations: usize,
    /// `evaluate` calls so far.
    pub evaluations: usize,
    /// `gradient` calls so far.
    pub gradients: usize,
    /// The objective at the current point.
    pub objective: f64,
    /// The largest constraint violation at the current point.
    pub max_violation: f64,
    /// Infinity norm of the augmented Lagrangian's gradient at the current point.
    pub optimality: f64,
    /// The penalty rho.
    pub penalty: f64,
    /// Wall time since the start of [`solve`].
    pub elapsed: Duration,
}

/// How a solve ended.
#[derive(Clone, Debug, PartialEq)]
pub enum Status {
    /// Feasible and complementary within `constraint_tolerance`, stationary within
    /// `optimality_tolerance`.
    Converged,
    /// `max_outer_iterations` ran out.
    MaxIterations,
    /// `max_evaluations` ran out.
    MaxEvaluations,
    /// `time_limit` passed.
    TimeLimit,
    /// The progress callback returned false.
    Stopped,
    /// Twice in a row, with the same penalty, L-BFGS could not move (argmin's message).
    InnerFailed(String),
}

impl fmt::Display for Status {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Status::Converged => write!(f, "converged"),
            Status::MaxIterations => write!(f, "maximum number of outer iterations reached"),
            Status::MaxEvaluations => write!(f, "maximum number of evaluations reached"),
            Status::TimeLimit => write!(f, "time limit reached"),
            Status::Stopped => write!(f, "stopped by the progress callback"),
            Status::InnerFailed(message) => write!(f, "inner solve failed: {message}"),
        }
    }
}

/// The outcome of [`solve`]: the last accepted point, however the solve ended.
#[derive(Clone, Debug, PartialEq)]
pub struct Solution {
    /// The point.
    pub x: Vec<f64>,
    /// The objective at x.
    pub objective: f64,
    /// The constraints at x, equalities then inequalities.
    pub constraints: Vec<f64>,
    /// max(|c_E|, max(0, -c_I)) at x.
    pub max_violation: f64,
    /// Multiplier estimates y in the convention of [`Nlp::gradient`]: at a KKT point the
    /// gradient of f + sum_j y_j c_j vanishes, and y_j <= 0 for inequalities.
    pub multipliers: Vec<f64>,
    /// The final penalty rho.
    pub penalty: f64,
    /// Outer iterations done.
    pub outer_iterations: usize,
    /// L-BFGS iterations done, in all.
    pub inner_iterations: usize,
    /// `evaluate` calls made.
    pub evaluations: usize,
    /// `gradient` calls made.
    pub gradients: usize,
    /// Wall time of the solve.
    pub elapsed: Duration,
    /// How it ended.
    pub status: Status,
}

/// Why [`solve`] could not start.
#[derive(Clone, Debug, PartialEq)]
pub enum SolveError {
    /// The starting point's length is not the problem's dimension.
    WrongLength {
        /// The problem's dimension.
        expected: usize,
        /// The starting point's length.
        got: usize,
    },
    /// The starting point, or the objective, a constraint or the gradient there, is not finite;
    /// the text says which.
    NonFiniteStart(String),
    /// A setting of [`Options`] makes no sense; the text says which.
    InvalidOptions(String),
}

impl fmt::Display for SolveError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            SolveError::WrongLength { expected, got } => {
                write!(
                    f,
                    "the starting point has {got} values but the problem has {expected} variables"
                )
            }
            SolveError::NonFiniteStart(what) => {
                write!(f, "not finite at the starting point: {what}")
            }
            SolveError::InvalidOptions(what) => write!(f, "invalid solver options: {what}"),
        }
    }
}

impl std::error::Error for SolveError {}

/// A point with its objective and constraints.
#[derive(Clone, Debug)]
struct Point {
    x: Vec<f64>,
    f: f64,
    c: Vec<f64>,
}

impl Point {
    fn finite(&self) -> bool {
        self.f.is_finite() && self.c.iter().all(|c| c.is_finite())
    }

    /// max(|c_E|, max(0, -c_I)).
    fn violation(&self, equalities: usize) -> f64 {
        let (ce, ci) = self.c.split_at(equalities);
        let eq = ce.iter().fold(0.0f64, |a, c| a.max(c.abs()));
        ci.iter().fold(eq, |a, c| a.max(-c))
    }
}

/// The problem, the point it last evaluated (a one-point cache), the last accepted point, the
/// counters and the limits.
struct Evaluator<'a, P: ?Sized> {
    nlp: &'a mut P,
    last: Point,
    kept: Point,
    evaluations: usize,
    gradients: usize,
    options: &'a Options,
    start: Instant,
    /// Set when a limit refused an evaluation (argmin then reports our error).
    stop: Option<Status>,
}

impl<P: Nlp + ?Sized> Evaluator<'_, P> {
    /// Makes `last` the point x, evaluating unless it is already.
    fn evaluate(&mut self, x: &[f64]) -> Result<(), Error> {
        if self.last.x != x {
            if let Some(status) = self.limit_reached() {
                let error = Error::msg(status.to_string());
                self.stop = Some(status);
                return Err(error);
            }
            self.call(x);
        }
        Ok(())
    }

    /// Evaluates at x, limits or not.
    fn call(&mut self, x: &[f64]) {
        self.last.f = self.nlp.evaluate(x, &mut self.last.c);
        self.last.x = x.to_vec();
        self.evaluations += 1;
    }

    /// Keeps the last point evaluated as the accepted point if it is x (the line search
    /// leaves its result as the last point evaluated).
    fn keep(&mut self, x: &[f64]) {
        if self.last.x == x {
            self.kept = self.last.clone();
        }
    }

    fn limit_reached(&self) -> Option<Status> {
        let limit = self.options.time_limit;
        if self.evaluations >= self.options.max_evaluations {
            Some(Status::MaxEvaluations)
        } else if limit.is_some_and(|t| self.start.elapsed() > t) {
            Some(Status::TimeLimit)
        } else {
            None
        }
    }
}

/// The penalty and the safeguarded multipliers of one subproblem.
struct Weights {
    equalities: usize,
    lambda: Vec<f64>,
    mu: Vec<f64>,
    rho: f64,
}

impl Weights {
    /// The PHR augmented Lagrangian at (f, c).
    fn value(&self, f: f64, c: &[f64]) -> f64 {
        let (ce, ci) = c.split_at(self.equalities);
        let rho = self.rho;
        let eq = ce
            .iter()
            .zip(&self.lambda)
            .map(|(c, l)| c * (l + 0.5 * rho * c));
        let phr = |(c, m): (&f64, &f64)| ((m - rho * c).max(0.0).powi(2) - m * m) / (2.0 * rho);
        f + eq.sum::<f64>() + ci.iter().zip(&self.mu).map(phr).sum::<f64>()
    }

    /// The first-order multiplier estimates y: the gradient of L is that of f + sum y_j c_j.
    fn first_order(&self, c: &[f64]) -> Vec<f64> {
        let y = |(j, c): (usize, &f64)| match j.checked_sub(self.equalities) {
            None => self.lambda[j] + self.rho * c,
            Some(i) => -(self.mu[i] - self.rho * c).max(0.0),
        };
        c.iter().enumerate().map(y).collect()
    }

    /// Birgin and Martinez's infeasibility-and-complementarity measure,
    /// max(|c_E|, |min(c_I, mu / rho)|).
    fn measure(&self, c: &[f64]) -> f64 {
        let (ce, ci) = c.split_at(self.equalities);
        let eq = ce.iter().fold(0.0f64, |a, c| a.max(c.abs()));
        let ineq = ci
            .iter()
            .zip(&self.mu)
            .map(|(c, m)| c.min(m / self.rho).abs());
        ineq.fold(eq, f64::max)
    }

    /// Takes the first-order estimates y, clamped to the box, as the next multipliers.
    fn update(&mut self, y: &[f64], bound: f64) {
        let (ye, yi) = y.split_at(self.equalities);
        self.lambda = ye.iter().map(|y| y.clamp(-bound, bound)).collect();
        self.mu = yi.iter().map(|y| (-y).clamp(0.0, bound)).collect();
    }
}

fn inf_norm(v: &[f64]) -> f64 {
    v.iter().fold(0.0f64, |a, v| a.max(v.abs()))
}

fn dot(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(a, b)| a * b).sum()
}

/// One subproblem as argmin sees it: L, +infinity where the problem is not finite, with the
/// last gradient cached (L-BFGS asks again for the line search's last one).
struct Subproblem<'r, 'a, P: ?Sized> {
    evaluator: &'r RefCell<Evaluator<'a, P>>,
    weights: &'r Weights,
    cache: RefCell<Option<(Vec<f64>, Vec<f64>)>>,
}

impl<P: Nlp + ?Sized> CostFunction for Subproblem<'_, '_, P> {
    type Param = Vec<f64>;
    type Output = f64;

    fn cost(&self, x: &Vec<f64>) -> Result<f64, Error> {
        let mut ev = self.evaluator.borrow_mut();
        ev.evaluate(x)?;
        if !ev.last.finite() {
            return Ok(f64::INFINITY);
        }
        Ok(self.weights.value(ev.last.f, &ev.last.c))
    }
}

impl<P: Nlp + ?Sized> Gradient for Subproblem<'_, '_, P> {
    type Param = Vec<f64>;
    type Gradient = Vec<f64>;

    fn gradient(&self, x: &Vec<f64>) -> Result<Vec<f64>, Error> {
        let mut cache = self.cache.borrow_mut();
        if let Some((at, grad)) = cache.as_ref()
            && at == x
        {
            return Ok(grad.clone());
        }
        let mut ev = self.evaluator.borrow_mut();
        ev.evaluate(x)?;
        let mut grad = vec![f64::NAN; x.len()];
        if ev.last.finite() {
            let y = self.weights.first_order(&ev.last.c);
            ev.nlp.gradient(x, &y, &mut grad);
            ev.gradients += 1;
        }
        *cache = Some((x.clone(), grad.clone()));
        Ok(grad)
    }
}

/// A line search for the strong Wolfe conditions (Nocedal and Wright, algorithms 3.5 and 3.6),
/// or Hager and Zhang's approximate ones where the cost is flat to rounding, that treats a
/// non-finite cost or gradient as too long a step.
#[derive(Clone, Debug, Default)]
struct WolfeSearch {
    direction: Vec<f64>,
    /// Directions received: the first of a fresh L-BFGS is scaled to a step of at most 1.
    searches: usize,
}

const SUFFICIENT_DECREASE: f64 = 1e-4;
const CURVATURE: f64 = 0.9;
/// Hager and Zhang's 2 delta - 1, with delta = 0.1.
const APPROXIMATE: f64 = -0.8;
/// Relative rise of the cost counted as rounding.
const FLAT: f64 = 1e-12;
const MAX_TRIALS: usize = 40;

/// A step along the direction with its cost, point, gradient and slope.
struct Trial {
    step: f64,
    cost: f64,
    x: Vec<f64>,
    grad: Vec<f64>,
    slope: f64,
}

impl Trial {
    fn new(step: f64, cost: f64, x: Vec<f64>, grad: Vec<f64>, direction: &[f64]) -> Self {
        let slope = dot(&grad, direction);
        Trial {
            step,
            cost,
            x,
            grad,
            slope,
        }
    }
}

impl LineSearch<Vec<f64>, f64> for WolfeSearch {
    fn search_direction(&mut self, direction: Vec<f64>) {
        self.direction = direction;
        self.searches += 1;
    }

    fn initial_step_length(&mut self, _step: f64) -> Result<(), Error> {
        Ok(())
    }
}

impl WolfeSearch {
    /// Searches from `lo`, the step 0; the result is the last point evaluated.
    fn search<O>(&self, problem: &mut Problem<O>, mut lo: Trial) -> Result<Trial, Error>
    where
        O: CostFunction<Param = Vec<f64>, Output = f64>
            + Gradient<Param = Vec<f64>, Gradient = Vec<f64>>,
    {
        let d = &self.direction;
        let (cost0, slope0) = (lo.cost, lo.slope);
        if slope0.is_nan() || slope0 >= 0.0 {
            return Err(Error::msg("line search: not a descent direction"));
        }
        let flat = cost0 + FLAT * (1.0 + cost0.abs());
        let scale = inf_norm(d) / inf_norm(&lo.x).max(1.0);
        let first = inf_norm(d).recip().min(1.0);
        let mut step = if self.searches <= 1 { first } else { 1.0 };
        let mut hi = None::<(f64, f64)>;
        for _ in 0..MAX_TRIALS {
            let x: Vec<f64> =
                lo.x.iter()
                    .zip(d)
                    .map(|(x, d)| x + (step - lo.step) * d)
                    .collect();
            let cost = problem.cost(&x)?;
            let armijo = cost <= cost0 + SUFFICIENT_DECREASE * step * slope0 && cost < lo.cost;
            let grad = if armijo || cost <= flat {
                Some(problem.gradient(&x)?)
            } else {
                None
            };
            let grad = grad.filter(|g| g.iter().all(|v| v.is_finite()));
            match grad.map(|grad| Trial::new(step, cost, x, grad, d)) {
                Some(t) if armijo && t.slope.abs() <= -CURVATURE * slope0 => return Ok(t),
                Some(t) if (CURVATURE * slope0..=APPROXIMATE * slope0).contains(&t.slope) => {
                    return Ok(t);
                }
                Some(t) if armijo => {
                    if hi.map_or(t.slope >= 0.0, |(h, _)| t.slope * (h - step) >= 0.0) {
                        hi = Some((lo.step, lo.cost));
                    }
                    lo = t;
                }
                _ => hi = Some((step, cost)),
            }
            step = match hi {
                None => 4.0 * lo.step,
                Some((h, f)) if (h - lo.step).abs() * scale > 1e-16 => interpolate(&lo, h, f),
                Some(_) => break,
            };
        }
        if lo.step > 0.0 && lo.slope > slope0 {
            // Sufficient decrease and positive curvature: a safe L-BFGS pair; evaluated again
            // to be the last point evaluated.
            problem.cost(&lo.x)?;
            return Ok(lo);
        }
        Err(Error::msg("line search: no acceptable step"))
    }
}

/// The next trial between lo and hi: the minimiser of the quadratic through lo's cost and
/// slope and hi's cost, kept inside the middle 80 %; a fifth of the way if hi is not finite.
fn interpolate(lo: &Trial, hi: f64, hi_cost: f64) -> f64 {
    let width = hi - lo.step;
    let curvature = hi_cost - lo.cost - lo.slope * width;
    let t = match hi_cost.is_finite() {
        false => 0.2,
        true if curvature > 0.0 => (-lo.slope * width / (2.0 * curvature)).clamp(0.1, 0.9),
        true => 0.5,
    };
    lo.step + t * width
}

type LbfgsState = IterState<Vec<f64>, Vec<f64>, (), (), (), f64>;
type Lbfgs = LBFGS<WolfeSearch, Vec<f64>, Vec<f64>, f64>;

impl<O> Solver<O, LbfgsState> for WolfeSearch
where
    O: CostFunction<Param = Vec<f64>, Output = f64>
        + Gradient<Param = Vec<f64>, Gradient = Vec<f64>>,
{
    fn name(&self) -> &str {
        "strong Wolfe line search"
    }

    fn next_iter(
        &mut self,
        problem: &mut Problem<O>,
        mut state: LbfgsState,
    ) -> Result<(LbfgsState, Option<KV>), Error> {
        let missing = || Error::msg("line search: no starting point");
        let x = state.take_param().ok_or_else(missing)?;
        let grad = state.take_gradient().ok_or_else(missing)?;
        let end = self.search(
            problem,
            Trial::new(0.0, state.get_cost(), x, grad, &self.direction),
        )?;
        let state = state.param(end.x).cost(end.cost).gradient(end.grad);
        Ok((
            state.terminate_with(TerminationReason::SolverConverged),
            None,
        ))
    }
}

/// How an inner solve ended.
enum InnerEnd {
    Converged,
    IterationLimit,
    /// L-BFGS could not move on (argmin's message); the flag: whether it had moved at all.
    Stalled(String, bool),
    BadGradient,
    Stop(Status),
}

/// The options, the callback and the running totals.
struct Context<'c> {
    options: &'c Options,
    outer: usize,
    inner_total: usize,
    progress: &'c mut dyn FnMut(&Progress) -> bool,
}

impl Context<'_> {
    /// Calls the progress callback at the accepted point; false means stop.
    fn report<P: Nlp + ?Sized>(&mut self, ev: &Evaluator<P>, rho: f64, optimality: f64) -> bool {
        (self.progress)(&Progress {
            outer_iteration: self.outer,
            inner_iterations: self.inner_total,
            evaluations: ev.evaluations,
            gradients: ev.gradients,
            objective: ev.kept.f,
            max_violation: ev.kept.violation(ev.nlp.equalities()),
            optimality,
            penalty: rho,
            elapsed: ev.start.elapsed(),
        })
    }
}

/// One L-BFGS iteration: the next state, or why there is none (argmin's message).
fn advance<P: Nlp + ?Sized>(
    solver: &mut Lbfgs,
    problem: &mut Problem<Subproblem<P>>,
    state: LbfgsState,
) -> Result<LbfgsState, String> {
    match solver.next_iter(problem, state) {
        Ok((next, _)) if !next.terminated() => Ok(next),
        Ok((next, _)) => Err(match next.get_termination_reason() {
            Some(TerminationReason::SolverExit(message)) => message.clone(),
            other => format!("L-BFGS ended: {other:?}"),
        }),
        Err(e) => Err(e.to_string()),
    }
}

/// Tells the callback of a new iterate, then whether the inner solve ends there, at the
/// gradient norm `norm` after `iterations`.
fn inner_end<P: Nlp + ?Sized>(
    evaluator: &RefCell<Evaluator<P>>,
    (rho, norm, tol, iterations): (f64, f64, f64, usize),
    new_iterate: bool,
    ctx: &mut Context,
) -> Option<InnerEnd> {
    let limit = evaluator.borrow().limit_reached();
    if new_iterate && !ctx.report(&evaluator.borrow(), rho, norm) {
        Some(InnerEnd::Stop(Status::Stopped))
    } else if !norm.is_finite() {
        Some(InnerEnd::BadGradient)
    } else if norm <= tol {
        Some(InnerEnd::Converged)
    } else if let Some(status) = limit {
        Some(InnerEnd::Stop(status))
    } else if iterations >= ctx.options.max_inner_iterations {
        Some(InnerEnd::IterationLimit)
    } else {
        None
    }
}

/// Minimises L from x by L-BFGS to the gradient norm `tol`, restarting it once with an empty
/// memory when its line search fails; returns the last accepted point (also kept in the
/// evaluator), its gradient norm and how it ended.
fn inner_solve<P: Nlp + ?Sized>(
    evaluator: &RefCell<Evaluator<P>>,
    weights: &Weights,
    x: Vec<f64>,
    tol: f64,
    ctx: &mut Context,
) -> (Vec<f64>, f64, InnerEnd) {
    // argmin's L-BFGS drops the problem when its line search fails: then we make a new one.
    let cache = || RefCell::new(None);
    let new_problem = || {
        Problem::new(Subproblem {
            evaluator,
            weights,
            cache: cache(),
        })
    };
    let new_solver = || Lbfgs::new(WolfeSearch::default(), ctx.options.lbfgs_memory);
    let (mut problem, mut solver) = (new_problem(), new_solver());
    let stop_or = |end| {
        evaluator
            .borrow_mut()
            .stop
            .take()
            .map_or(end, InnerEnd::Stop)
    };
    let mut state = match solver.init(&mut problem, LbfgsState::new().param(x.clone())) {
        Ok((state, _)) => state,
        Err(e) => {
            return (
                x,
                f64::INFINITY,
                stop_or(InnerEnd::Stalled(e.to_string(), false)),
            );
        }
    };
    let (mut fresh, mut iterations) = (true, 0);
    loop {
        let (Some(x), Some(grad)) = (state.take_param(), state.take_gradient()) else {
            let x = evaluator.borrow().kept.x.clone();
            return (
                x,
                f64::NAN,
                InnerEnd::Stalled("L-BFGS lost its iterate".into(), true),
            );
        };
        evaluator.borrow_mut().keep(&x);
        let norm = inf_norm(&grad);
        if let Some(end) = inner_end(evaluator, (weights.rho, norm, tol, iterations), !fresh, ctx) {
            return (x, norm, end);
        }
        let cost = state.get_cost();
        match advance(
            &mut solver,
            &mut problem,
            state.param(x.clone()).gradient(grad.clone()),
        ) {
            Ok(next) => {
                (state, fresh, iterations) = (next, false, iterations + 1);
                state.increment_iter();
                ctx.inner_total += 1;
            }
            Err(failure) if fresh || evaluator.borrow().stop.is_some() => {
                return (x, norm, stop_or(InnerEnd::Stalled(failure, iterations > 0)));
            }
            Err(_) => {
                (problem, solver, fresh) = (new_problem(), new_solver(), true);
                state = LbfgsState::new().param(x).cost(cost).gradient(grad);
            }
        }
    }
}

/// Birgin and Martinez's automatic first penalty.
fn automatic_penalty(start: &Point, equalities: usize) -> f64 {
    let (ce, ci) = start.c.split_at(equalities);
    let squares = dot(ce, ce) + ci.iter().map(|c| c.min(0.0).powi(2)).sum::<f64>();
    (10.0 * start.f.abs().max(1.0) / (0.5 * squares).max(1.0)).clamp(1e-8, 1e8)
}

/// Checks the start and evaluates there.
fn start<P: Nlp + ?Sized>(ev: &mut Evaluator<P>, x0: &[f64]) -> Result<(), SolveError> {
    let (expected, got) = (ev.nlp.dim(), x0.len());
    if got != expected {
        return Err(SolveError::WrongLength { expected, got });
    }
    let bad = |what: String| Err(SolveError::NonFiniteStart(what));
    if let Some(i) = x0.iter().position(|v| !v.is_finite()) {
        return bad(format!("x[{i}] = {}", x0[i]));
    }
    ev.call(x0);
    ev.keep(x0);
    if !ev.last.f.is_finite() {
        return bad(format!("the objective is {}", ev.last.f));
    }
    match ev.last.c.iter().position(|c| !c.is_finite()) {
        Some(j) => bad(format!("constraint {j} is {}", ev.last.c[j])),
        None => Ok(()),
    }
}

/// Solves the nonlinear program from x0 by the safeguarded augmented Lagrangian method (see
/// the module documentation), calling `progress` after every inner iteration and at the end of
/// every outer iteration; its returning false stops the solve with [`Status::Stopped`].
///
/// Errors only for bad input (the length or finiteness of the start, the options); every other
/// ending, limits and failures included, is a [`Solution`] with its [`Status`].
pub fn solve<P: Nlp + ?Sized>(
    nlp: &mut P,
    x0: &[f64],
    options: &Options,
    progress: &mut dyn FnMut(&Progress) -> bool,
) -> Result<Solution, SolveError> {
    options.check()?;
    let (equalities, m) = (nlp.equalities(), nlp.equalities() + nlp.inequalities());
    let empty = Point {
        x: vec![],
        f: f64::NAN,
        c: vec![0.0; m],
    };
    let (last, kept, stop) = (empty.clone(), empty, None);
    let (evaluations, gradients, start_time) = (0, 0, Instant::now());
    let mut ev = Evaluator {
        nlp,
        last,
        kept,
        evaluations,
        gradients,
        options,
        start: start_time,
        stop,
    };
    start(&mut ev, x0)?;
    let rho = options
        .initial_penalty
        .unwrap_or_else(|| automatic_penalty(&ev.kept, equalities));
    let (lambda, mu) = (vec![0.0; equalities], vec![0.0; m - equalities]);
    let mut weights = Weights {
        equalities,
        lambda,
        mu,
        rho,
    };
    let evaluator = RefCell::new(ev);
    let mut ctx = Context {
        options,
        outer: 0,
        inner_total: 0,
        progress,
    };
    let opt_tol = options.optimality_tolerance;
    let mut tol = if m == 0 {
        opt_tol
    } else {
        opt_tol.sqrt().max(opt_tol)
    };
    let (mut x, mut y, mut previous, mut idle) = (x0.to_vec(), vec![], f64::INFINITY, 0);
    let status = loop {
        if ctx.outer == options.max_outer_iterations {
            break Status::MaxIterations;
        }
        ctx.outer += 1;
        let (next, norm, end) = inner_solve(&evaluator, &weights, x, tol, &mut ctx);
        x = next;
        let c = evaluator.borrow().kept.c.clone();
        let measure = weights.measure(&c);
        // The penalty grows only while the constraints are not yet met and did not improve
        // enough; once feasible, the multipliers alone carry on.
        let grow = measure > options.constraint_tolerance
            && measure > options.violation_decrease * previous;
        y = weights.first_order(&c);
        let converged = measure <= options.constraint_tolerance && norm <= opt_tol;
        if let Some(status) = verdict(end, converged, grow, &mut idle, ctx.inner_total == 0)? {
            break status;
        }
        if grow {
            weights.rho = (weights.rho * options.penalty_growth).min(1e20);
        }
        (previous, tol) = (measure, (0.1 * tol).max(opt_tol));
        weights.update(&y, options.multiplier_bound);
        if !ctx.report(&evaluator.borrow(), weights.rho, norm) {
            break Status::Stopped;
        }
    };
    let ev = evaluator.into_inner();
    Ok(Solution {
        x,
        objective: ev.kept.f,
        max_violation: ev.kept.violation(equalities),
        constraints: ev.kept.c,
        multipliers: y,
        penalty: weights.rho,
        outer_iterations: ctx.outer,
        inner_iterations: ctx.inner_total,
        evaluations: ev.evaluations,
        gradients: ev.gradients,
        elapsed: ev.start.elapsed(),
        status,
    })
}

/// What the end of an inner solve means for the outer loop: a final status, or none to go on.
/// `idle` counts the outer iterations in a row where L-BFGS could not move with the penalty
/// unchanged; two are a failure.
fn verdict(
    end: InnerEnd,
    converged: bool,
    grow: bool,
    idle: &mut usize,
    at_start: bool,
) -> Result<Option<Status>, SolveError> {
    Ok(match end {
        InnerEnd::Stop(status) => Some(status),
        InnerEnd::BadGradient if at_start => {
            return Err(SolveError::NonFiniteStart("the gradient".into()));
        }
        InnerEnd::BadGradient => Some(Status::InnerFailed("the gradient is not finite".into())),
        InnerEnd::Stalled(message, moved) => {
            *idle = if moved || grow { 0 } else { *idle + 1 };
            (*idle >= 2).then_some(Status::InnerFailed(message))
        }
        InnerEnd::Converged if converged => Some(Status::Converged),
        InnerEnd::Converged | InnerEnd::IterationLimit => {
            *idle = 0;
            None
        }
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::{DMatrix, DVector};

    type Objective = fn(&[f64], &mut [f64]) -> f64;
    type WeightedGradient = fn(&[f64], &[f64], &mut [f64]);

    /// A test problem that counts its calls and the gradients asked away from the point
    /// evaluated last, and the non-finite objectives it returned.
    struct Counted {
        sizes: (usize, usize, usize),
        f: Objective,
        g: WeightedGradient,
        calls: (usize, usize, usize, usize),
        last: Vec<f64>,
    }

    fn counted(sizes: (usize, usize, usize), f: Objective, g: WeightedGradient) -> Counted {
        Counted {
            sizes,
            f,
            g,
            calls: (0, 0, 0, 0),
            last: vec![],
        }
    }

    impl Nlp for Counted {
        fn dim(&self) -> usize {
            self.sizes.0
        }
        fn equalities(&self) -> usize {
            self.sizes.1
        }
        fn inequalities(&self) -> usize {
            self.sizes.2
        }
        fn evaluate(&mut self, x: &[f64], c: &mut [f64]) -> f64 {
            self.last = x.to_vec();
            let f = (self.f)(x, c);
            self.calls.0 += 1;
            self.calls.3 += usize::from(!f.is_finite());
            f
        }
        fn gradient(&mut self, x: &[f64], y: &[f64], grad: &mut [f64]) {
            self.calls.1 += 1;
            self.calls.2 += usize::from(x != self.last);
            (self.g)(x, y, grad)
        }
    }

    /// Solves; checks the counters against the problem's; prints the figures; returns the
    /// solution and its largest error in x against `exact`.
    fn run(nlp: &mut Counted, x0: &[f64], options: Options, exact: &[f64]) -> (Solution, f64) {
        let s = solve(nlp, x0, &options, &mut |_| true).expect("valid input");
        assert_eq!(
            (s.evaluations, s.gradients, nlp.calls.2),
            (nlp.calls.0, nlp.calls.1, 0)
        );
        let error =
            s.x.iter()
                .zip(exact)
                .fold(0.0f64, |m, (a, b)| m.max((a - b).abs()));
        let (o, i, e, g, v) = (
            s.outer_iterations,
            s.inner_iterations,
            s.evaluations,
            s.gradients,
            s.max_violation,
        );
        eprintln!(
            "{:?}: {o} outer, {i} inner, {e} evaluations, {g} gradients, violation {v:.1e}, x error {error:.1e}, f {:.10}",
            s.status, s.objective
        );
        (s, error)
    }

    /// 1/2 x'Qx + g'x subject to Ax = b: (Q, g, A, b).
    fn quadratic() -> (DMatrix<f64>, DVector<f64>, DMatrix<f64>, DVector<f64>) {
        let m = DMatrix::from_fn(5, 5, |i, j| ((i * 7 + j * 3) % 5) as f64 - 2.0);
        let q = m.transpose() * &m + DMatrix::identity(5, 5);
        let g = DVector::from_column_slice(&[1.0, -2.0, 0.5, 3.0, -1.0]);
        let a = DMatrix::from_row_slice(2, 5, &[1.0, 1.0, 1.0, 1.0, 1.0, 1.0, -1.0, 2.0, 0.0, 1.0]);
        (q, g, a, DVector::from_column_slice(&[1.0, 2.0]))
    }

    #[test]
    fn equality_constrained_quadratic_matches_kkt_solution() {
        let (q, g, a, b) = quadratic();
        let mut kkt = DMatrix::zeros(7, 7);
        kkt.view_mut((0, 0), (5, 5)).copy_from(&q);
        kkt.view_mut((0, 5), (5, 2)).copy_from(&a.transpose());
        kkt.view_mut((5, 0), (2, 5)).copy_from(&a);
        let rhs = DVector::from_iterator(7, (-&g).iter().chain(b.iter()).copied());
        let exact = kkt.lu().solve(&rhs).expect("regular KKT matrix");
        let f = |x: &[f64], c: &mut [f64]| {
            let ((q, g, a, b), x) = (quadratic(), DVector::from_column_slice(x));
            c.copy_from_slice((&a * &x - &b).as_slice());
            0.5 * x.dot(&(&q * &x)) + g.dot(&x)
        };
        let grad = |x: &[f64], y: &[f64], out: &mut [f64]| {
            let (q, g, a, _) = quadratic();
            let (x, y) = (DVector::from_column_slice(x), DVector::from_column_slice(y));
            out.copy_from_slice((&q * &x + &g + a.transpose() * y).as_slice());
        };
        let (s, error) = run(
            &mut counted((5, 2, 0), f, grad),
            &[0.0; 5],
            Options::default(),
            &exact.as_slice()[..5],
        );
        assert_eq!(s.status, Status::Converged);
        assert!(error < 1e-5 && s.max_violation <= 1e-6, "{s:?}");
        let y_error = s
            .multipliers
            .iter()
            .zip(&exact.as_slice()[5..])
            .map(|(a, b)| (a - b).abs());
        assert!(
            y_error.fold(0.0, f64::max) < 1e-4,
            "{:?} {exact}",
            s.multipliers
        );
    }

    #[test]
    fn hock_schittkowski_71() {
        // Its bounds 1 <= x <= 5 as eight inequalities after x1 x2 x3 x4 >= 25.
        let f = |x: &[f64], c: &mut [f64]| {
            c[0] = dot(x, x) - 40.0;
            c[1] = x.iter().product::<f64>() - 25.0;
            for i in 0..4 {
                (c[2 + i], c[6 + i]) = (x[i] - 1.0, 5.0 - x[i]);
            }
            x[0] * x[3] * (x[0] + x[1] + x[2]) + x[2]
        };
        let grad = |x: &[f64], y: &[f64], out: &mut [f64]| {
            let s = x[0] + x[1] + x[2];
            let df = [x[3] * (s + x[0]), x[0] * x[3], x[0] * x[3] + 1.0, x[0] * s];
            for i in 0..4 {
                let others: f64 = (0..4).filter(|&k| k != i).map(|k| x[k]).product();
                out[i] = df[i] + 2.0 * y[0] * x[i] + y[1] * others + y[2 + i] - y[6 + i];
            }
        };
        let exact = [1.0, 4.7429994, 3.8211503, 1.3794082];
        let (s, error) = run(
            &mut counted((4, 1, 9), f, grad),
            &[1.0, 5.0, 5.0, 1.0],
            Options::default(),
            &exact,
        );
        assert_eq!(s.status, Status::Converged);
        assert!(
            (s.objective - 17.0140173).abs() < 1e-6 && error < 1e-5,
            "{s:?}"
        );
        assert!(s.max_violation <= 1e-6);
    }

    fn rosenbrock(x: &[f64], c: &mut [f64]) -> f64 {
        c[0] = 1.0 - x[0] * x[0] - x[1] * x[1];
        (1.0 - x[0]).powi(2) + 100.0 * (x[1] - x[0] * x[0]).powi(2)
    }

    fn rosenbrock_gradient(x: &[f64], y: &[f64], out: &mut [f64]) {
        let r = x[1] - x[0] * x[0];
        out[0] = -2.0 * (1.0 - x[0]) - 400.0 * x[0] * r - 2.0 * y[0] * x[0];
        out[1] = 200.0 * r - 2.0 * y[0] * x[1];
    }

    #[test]
    fn rosenbrock_inside_the_unit_disk() {
        // The constraint is active: golden-section search over the unit circle gives the
        // optimum to rounding, (0.78641515408, 0.61769831264), f = 0.04567480872.
        let on_circle = |t: f64| rosenbrock(&[t.cos(), t.sin()], &mut [0.0]);
        let (mut a, mut b, golden) = (0.5f64, 1.0f64, (5f64.sqrt() - 1.0) / 2.0);
        for _ in 0..100 {
            let (c, d) = (b - golden * (b - a), a + golden * (b - a));
            (a, b) = if on_circle(c) < on_circle(d) {
                (a, d)
            } else {
                (c, b)
            };
        }
        let t = 0.5 * (a + b);
        let mut nlp = counted((2, 0, 1), rosenbrock, rosenbrock_gradient);
        let (s, error) = run(
            &mut nlp,
            &[0.0, 0.0],
            Options::default(),
            &[t.cos(), t.sin()],
        );
        assert_eq!(s.status, Status::Converged);
        assert!(
            error < 1e-6 && (s.objective - on_circle(t)).abs() < 1e-7,
            "{s:?}"
        );
        // The published optimum: x to its 6 digits; its f = 0.045678 is 3e-6 high.
        assert!((s.x[0] - 0.786415).abs() < 1e-6 && (s.x[1] - 0.617698).abs() < 1e-6);
        assert!((s.objective - 0.045678).abs() < 4e-6);
        assert!(s.max_violation <= 1e-6 && s.multipliers[0] < 0.0);
    }

    /// min (x - 1)^2 + (y + 2)^2 subject to 10 - x^2 - y^2 >= 0, inactive at (1, -2).
    fn inactive_disk() -> Counted {
        let f = |x: &[f64], c: &mut [f64]| {
            c[0] = 10.0 - dot(x, x);
            (x[0] - 1.0).powi(2) + (x[1] + 2.0).powi(2)
        };
        let grad = |x: &[f64], y: &[f64], out: &mut [f64]| {
            out[0] = 2.0 * (x[0] - 1.0) - 2.0 * y[0] * x[0];
            out[1] = 2.0 * (x[1] + 2.0) - 2.0 * y[0] * x[1];
        };
        counted((2, 0, 1), f, grad)
    }

    #[test]
    fn inactive_inequality_and_infeasible_start() {
        for start in [[0.0, 0.0], [5.0, 5.0]] {
            let (s, error) = run(
                &mut inactive_disk(),
                &start,
                Options::default(),
                &[1.0, -2.0],
            );
            assert!(
                s.status == Status::Converged && error < 1e-6 && s.multipliers[0] == 0.0,
                "{s:?}"
            );
        }
    }

    #[test]
    fn callback_limits_and_bad_input() {
        let (mut calls, mut nlp) = (0, counted((2, 0, 1), rosenbrock, rosenbrock_gradient));
        let mut stop_at_three = |p: &Progress| {
            calls += 1;
            p.inner_iterations < 3
        };
        let s = solve(
            &mut nlp,
            &[0.0, 0.0],
            &Options::default(),
            &mut stop_at_three,
        )
        .unwrap();
        assert_eq!(
            (s.status, s.inner_iterations, calls),
            (Status::Stopped, 3, 3)
        );
        assert_eq!((s.evaluations, s.gradients), (nlp.calls.0, nlp.calls.1));

        let rosen = || counted((2, 0, 1), rosenbrock, rosenbrock_gradient);
        let few = Options {
            max_evaluations: 7,
            ..Options::default()
        };
        let (s, _) = run(&mut rosen(), &[0.0, 0.0], few, &[]);
        assert_eq!((s.status, s.evaluations), (Status::MaxEvaluations, 7));
        let no_time = Options {
            time_limit: Some(Duration::ZERO),
            ..Options::default()
        };
        assert_eq!(
            run(&mut rosen(), &[0.0, 0.0], no_time, &[]).0.status,
            Status::TimeLimit
        );

        let fail = |nlp: &mut Counted, x0: &[f64], options: Options| {
            let e = solve(nlp, x0, &options, &mut |_| true).unwrap_err();
            (e.clone(), e.to_string())
        };
        let (e, text) = fail(&mut rosen(), &[0.0; 3], Options::default());
        assert_eq!(
            e,
            SolveError::WrongLength {
                expected: 2,
                got: 3
            }
        );
        assert_eq!(
            text,
            "the starting point has 3 values but the problem has 2 variables"
        );
        let (_, text) = fail(&mut rosen(), &[f64::NAN, 1.0], Options::default());
        assert_eq!(text, "not finite at the starting point: x[0] = NaN");
        let log = |x: &[f64], c: &mut [f64]| x[0].ln() + c.len() as f64;
        let (_, text) = fail(
            &mut counted((2, 0, 1), log, rosenbrock_gradient),
            &[-1.0, 0.0],
            Options::default(),
        );
        assert_eq!(
            text,
            "not finite at the starting point: the objective is NaN"
        );
        let (_, text) = fail(
            &mut rosen(),
            &[0.0; 2],
            Options {
                penalty_growth: 1.0,
                ..Options::default()
            },
        );
        assert_eq!(
            text,
            "invalid solver options: penalty_growth must be greater than 1"
        );
    }

    /// min (x - 3)^2 subject to 1.5 - x >= 0, the objective NaN beyond x = 2.
    fn nan_beyond_two(x: &[f64], c: &mut [f64]) -> f64 {
        c[0] = 1.5 - x[0];
        if x[0] > 2.0 {
            f64::NAN
        } else {
            (x[0] - 3.0).powi(2)
        }
    }

    #[test]
    fn nan_trial_points_are_backed_off_from() {
        let grad = |x: &[f64], y: &[f64], out: &mut [f64]| out[0] = 2.0 * (x[0] - 3.0) - y[0];
        for initial_penalty in [None, Some(0.1)] {
            let mut nlp = counted((1, 0, 1), nan_beyond_two, grad);
            let (s, error) = run(
                &mut nlp,
                &[0.0],
                Options {
                    initial_penalty,
                    ..Options::default()
                },
                &[1.5],
            );
            eprintln!("  {} NaN objectives", nlp.calls.3);
            assert_eq!(s.status, Status::Converged);
            assert!(
                error < 1e-6 && (s.multipliers[0] + 3.0).abs() < 1e-4,
                "{s:?}"
            );
            assert!(initial_penalty.is_none() || nlp.calls.3 > 0);
        }
    }
}
