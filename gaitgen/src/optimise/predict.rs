//! Gait prediction: from a standing posture (or any cycle), the cycle that walks at a given
//! speed and stride length with the least effort while staying physically consistent.
//!
//! The decision variables are the free Fourier coefficients of the start cycle, whose period
//! becomes stride / speed (a standing start is a symmetric cycle with the normal-walking
//! events; a given cycle keeps its events and symmetry); the objective and constraints are
//! those of [`super::problem`], solved by the augmented-Lagrangian method of
//! [`super::solver`].

use std::fmt;

use super::parameters::Parameters;
use super::problem::{Constraints, GaitProblem, Objective, ProblemError, Row};
use super::solver::{self, Nlp, Progress, Solution, SolveError};
use crate::cycle::motion::other_side;
use crate::cycle::{Cycle, CycleGradient, Events, Motion, Series};
use crate::model::{DofOwner, Model};

/// Where a prediction starts.
#[derive(Clone, Debug, PartialEq)]
pub enum Start {
    /// Standing still in the model's zero pose (upright, feet flat): every coefficient but the
    /// constants zero.
    Standing,
    /// A given cycle (its period is replaced by stride / speed).
    Cycle(Box<Cycle>),
}

/// What to predict.
#[derive(Debug)]
pub struct PredictOptions {
    /// m/s.
    pub speed: f64,
    /// m: the two steps together.
    pub stride: f64,
    pub start: Start,
    /// Harmonics per series of a standing start.
    pub order: usize,
    /// Samples per cycle.
    pub samples: usize,
    pub objective: Objective,
    /// The constraints; `stride` is set from the options (with the tolerance given here, if
    /// any).
    pub constraints: Constraints,
    pub solver: solver::Options,
}

impl PredictOptions {
    /// Walking at `speed` with strides of `stride` from a standing start: effort (squared joint
    /// torques per kilogram), every default constraint, 100 samples, 5 harmonics.
    pub fn new(speed: f64, stride: f64) -> PredictOptions {
        PredictOptions {
            speed,
            stride,
            start: Start::Standing,
            order: 5,
            samples: 100,
            objective: Objective::effort(),
            constraints: Constraints {
                stride: Some((stride, 0.01)),
                ..Constraints::default()
            },
            solver: solver::Options {
                // The constraints are divided by their tolerances.
                constraint_tolerance: 1.0,
                optimality_tolerance: 1e-4,
                ..solver::Options::default()
            },
        }
    }
}

/// A prediction's result.
#[derive(Clone, Debug)]
pub struct Prediction {
    /// The predicted cycle, ready to save ([`Cycle::to_toml`]).
    pub cycle: Cycle,
    pub solution: Solution,
    /// The worst constraint row and its violation in units of its tolerance.
    pub worst: Option<(Row, f64)>,
    /// Constraint rows, equalities and inequalities.
    pub rows: (usize, usize),
    pub variables: usize,
}

#[derive(Clone, Debug, PartialEq)]
pub enum PredictError {
    /// Speed or stride not a positive finite number.
    Target(&'static str, f64),
    /// The start cycle does not fit the model.
    Bind(String),
    Problem(ProblemError),
    Solve(SolveError),
}

impl fmt::Display for PredictError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            PredictError::Target(what, v) => {
                write!(f, "the {what} must be a positive finite number, not {v}")
            }
            PredictError::Bind(e) => write!(f, "the start cycle does not fit the model: {e}"),
            PredictError::Problem(e) => e.fmt(f),
            PredictError::Solve(e) => e.fmt(f),
        }
    }
}

impl std::error::Error for PredictError {}

/// `cycle` bound to `model`, every problem in one message.
fn bind(cycle: &Cycle, model: &Model) -> Result<Motion, PredictError> {
    // A hand-built cycle may not have gone through `Cycle::from_toml`'s checks.
    let uneven = cycle
        .dofs
        .iter()
        .chain(&cycle.ground_angles)
        .find(|(_, series)| series.a.len() != series.b.len());
    if let Some((name, series)) = uneven {
        return Err(PredictError::Bind(format!(
            "the series of `{name}` has {} cosine and {} sine coefficients",
            series.a.len(),
            series.b.len()
        )));
    }
    Motion::bind(cycle, model).map_err(|errors| {
        PredictError::Bind(
            errors
                .iter()
                .map(ToString::to_string)
                .collect::<Vec<_>>()
                .join("; "),
        )
    })
}

/// A symmetric cycle of the model standing still in its zero pose: the right side's and the
/// midline DOFs and the right foot's ground angle, all constant zero, with `order` harmonics.
pub fn standing_cycle(model: &Model, period: f64, order: usize) -> Option<Cycle> {
    let feet = model.foot_names();
    let right = feet.iter().find(|f| f.starts_with("right"))?.to_string();
    let left = other_side(&right).filter(|l| feet.contains(&l.as_str()))?;
    let dofs = model
        .dofs
        .iter()
        .enumerate()
        .filter(|(d, _)| *d != model.rollover.dof)
        // A floating base is idle in the stance phases a cycle runs through.
        .filter(|(_, dof)| !matches!(dof.owner, DofOwner::Floating { .. }))
        .filter(|(_, dof)| {
            // A left DOF with a right partner follows it.
            !(dof.name.starts_with("left_")
                && other_side(&dof.name).is_some_and(|r| model.dof_id(&r).is_some()))
        })
        .map(|(_, dof)| (dof.name.clone(), Series::constant(0.0, order)))
        .collect();
    Some(Cycle {
        period,
        events: Events::NORMAL_WALKING,
        symmetric: true,
        right_foot: right.clone(),
        left_foot: left,
        dofs,
        ground_angles: vec![(right, Series::constant(0.0, order))],
    })
}

/// Predicts a cycle of `model` (an evaluable, differentiable model: generated code or
/// [`crate::cycle::Interpreted`]); `progress` sees the solver after every iteration and can
/// stop it.
pub fn predict<M: CycleGradient>(
    model: M,
    options: PredictOptions,
    progress: &mut dyn FnMut(&Progress) -> bool,
) -> Result<Prediction, PredictError> {
    for (what, v) in [("speed", options.speed), ("stride", options.stride)] {
        if !(v.is_finite() && v > 0.0) {
            return Err(PredictError::Target(what, v));
        }
    }
    let period = options.stride / options.speed;
    let m = model.model().clone();
    let mut cycle = match &options.start {
        Start::Standing => standing_cycle(&m, period, options.order).ok_or_else(|| {
            PredictError::Bind("the model has no right_/left_ pair of rollover feet".into())
        })?,
        Start::Cycle(c) => (**c).clone(),
    };
    cycle.period = period;
    let motion = bind(&cycle, &m)?;
    let parameters = Parameters::new(&cycle, &m);
    let x0 = parameters.values(&motion);
    let mut constraints = options.constraints;
    let tol = constraints.stride.map_or(0.01, |s| s.1);
    constraints.stride = Some((options.stride, tol));
    let mut problem = GaitProblem::new(
        model,
        motion,
        parameters.clone(),
        options.objective,
        constraints,
        options.samples,
    )
    .map_err(PredictError::Problem)?;
    let solution =
        solver::solve(&mut problem, &x0, &options.solver, progress).map_err(PredictError::Solve)?;
    let worst = worst_row(&mut problem, &solution.x);
    Ok(Prediction {
        cycle: parameters.cycle(&solution.x, &cycle),
        worst,
        rows: (problem.equalities(), problem.inequalities()),
        variables: problem.dim(),
        solution,
    })
}

/// The row with the largest violation at `x` (in units of its tolerance).
pub fn worst_row<M: CycleGradient>(problem: &mut GaitProblem<M>, x: &[f64]) -> Option<(Row, f64)> {
    let mut c = vec![0.0; problem.equalities() + problem.inequalities()];
    problem.evaluate(x, &mut c);
    problem
        .rows()
        .iter()
        .zip(&c)
        .map(|((row, _), &v)| {
            let violation = if row.is_equality() {
                v.abs()
            } else {
                (-v).max(0.0)
            };
            (*row, violation)
        })
        .max_by(|a, b| a.1.total_cmp(&b.1))
}

/// The effort ([`Objective::effort`]) of a cycle on a model, at `samples` samples: what a
/// prediction's objective compares with (e.g. the default cycle with its period set for the
/// same speed).
pub fn effort_of<M: CycleGradient>(
    model: M,
    cycle: &Cycle,
    samples: usize,
) -> Result<f64, PredictError> {
    let m = model.model().clone();
    let motion = bind(cycle, &m)?;
    let parameters = Parameters::new(cycle, &m);
    let x = parameters.values(&motion);
    let none = Constraints::none();
    let mut p = GaitProblem::new(
        model,
        motion,
        parameters,
        Objective::effort(),
        none,
        samples,
    )
    .map_err(PredictError::Problem)?;
    Ok(p.evaluate(&x, &mut []))
}

/// The effort of the default cycle ([`crate::cycle::default_cycle`]) with its period set for
/// `speed` (its stride unchanged): what a prediction at that speed is compared with. Returns
/// the default cycle's stride and that effort.
pub fn default_effort_at<M: CycleGradient>(
    mut model: M,
    speed: f64,
    samples: usize,
) -> Result<(f64, f64), PredictError> {
    let m = model.model().clone();
    let (mut cycle, motion) =
        crate::cycle::default_cycle(&m).map_err(|e| PredictError::Bind(e.to_string()))?;
    let mut ev = crate::cycle::Evaluator::new(&m, samples.max(4), motion.max_order());
    ev.run(&motion, &mut model);
    let stride = ev.transitions[0].step[1] + ev.transitions[1].step[1];
    cycle.period = stride / speed;
    Ok((stride, effort_of(model, &cycle, samples)?))
}

impl Prediction {
    /// The prediction's figures, a few lines of text.
    pub fn report(&self) -> String {
        let s = &self.solution;
        let worst = match &self.worst {
            Some((row, v)) => format!("{v:.3} of its tolerance ({})", row.describe()),
            None => "none (no constraints)".into(),
        };
        format!(
            "{}: objective {:.4} over {} coefficients\n\
             largest constraint violation: {worst}; {} equality and {} inequality rows\n\
             {} outer and {} inner iterations, {} evaluations and {} gradients in {:.1} s\n",
            s.status,
            s.objective,
            self.variables,
            self.rows.0,
            self.rows.1,
            s.outer_iterations,
            s.inner_iterations,
            s.evaluations,
            s.gradients,
            s.elapsed.as_secs_f64()
        )
    }
}
