//! Optimisation: constrained nonlinear programming for gait prediction.
//!
//! * [`parameters`]: a cycle's free Fourier coefficients as one vector;
//! * [`problem`]: objectives and constraints over an evaluated cycle, with exact gradients;
//! * [`solver`]: an augmented-Lagrangian solver (L-BFGS from `argmin` inside);
//! * [`predict`](mod@predict): gait prediction from a standing start or any cycle.

pub mod parameters;
pub mod predict;
pub mod problem;
pub mod solver;

pub use parameters::Parameters;
pub use predict::{PredictError, PredictOptions, Prediction, Start, predict, standing_cycle};
pub use problem::{
    Constraints, GaitProblem, Objective, ProblemError, RangeOfMotion, Row, SampleCost,
    SamplePartials, SampleView, Term,
};
pub use solver::{Nlp, Options, Progress, Solution, SolveError, Status, solve};
