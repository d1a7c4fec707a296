//! Optimisation: constrained nonlinear programming for gait prediction.

pub mod parameters;
pub mod predict;
pub mod problem;
pub mod solver;

pub use parameters::Parameters;
pub use predict::{PredictError, PredictOptions, Prediction, Start, predict, standing_cycle};
pub use problem::{
    Constraints, GaitProblem, Objective, Row, SampleCost, SamplePartials, SampleView, Term,
};
pub use solver::{Nlp, Options, Progress, Solution, SolveError, Status, solve};
