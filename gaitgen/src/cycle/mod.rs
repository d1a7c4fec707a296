//! Whole gait cycles: Fourier trajectories of the DOFs, gait events and phases, cycle files,
//! and the evaluation of a whole cycle.
//!
//! * [`fourier`]: a Fourier series of order N with exact first and second derivatives, evaluated
//!   with one sine-cosine per sample (the harmonics by recurrence), and its least-squares fit to
//!   sampled data;
//! * [`events`]: gait events as fractions of the cycle, the phase and STA of each instant, and
//!   which of a model's phases each part of the cycle is;
//! * [`description`]: a cycle as a file (TOML): period, events, series per DOF and per foot's
//!   ground angle, the symmetric option;
//! * [`motion`]: a cycle bound to a model: the trajectory of every DOF, the state at any time;
//! * [`fit`]: a cycle fitted to sampled joint angles, ground angles closing the chain;
//! * [`evaluate`]: a whole cycle through a model (reference or generated): per-sample loads,
//!   and the kinematic consistency residuals;
//! * [`gradient`]: exact gradients of a cycle's results with respect to its coefficients, by
//!   reverse mode through the model's vector-Jacobian products;
//! * [`mirror`]: a model's mirror image, for evaluating half of a symmetric cycle;
//! * [`parallel`]: many cycles across cores;
//! * [`report`]: an evaluated cycle's summary table, CSV and SVG plots.

pub mod description;
pub mod evaluate;
pub mod events;
pub mod fit;
pub mod fourier;
pub mod gradient;
pub mod mirror;
pub mod motion;
pub mod parallel;
pub mod report;

pub use description::{Cycle, CycleSpans, Series};
pub use evaluate::{CycleModel, Evaluator, Frame, Transition, foot_height};
pub use events::{CyclePhase, Events, EventsError, Instant, PhaseMap};
pub use fit::{FitCycleError, FitOptions, FitReport, fit_cycle};
pub use fourier::{FitError, Fourier};
pub use gradient::{CycleGradient, Interpreted, MotionGradient, Seed, SeriesGradient};
pub use motion::{BindError, Motion, Track, load};

/// The default walking cycle of the default model (`default_cycle.toml`: fitted to published
/// normal-walking joint angles, see `examples/default_cycle.rs`).
pub const DEFAULT_CYCLE_TOML: &str = include_str!("default_cycle.toml");

/// Where [`DEFAULT_CYCLE_TOML`] is in the repository, for messages.
pub const DEFAULT_CYCLE_PATH: &str = "gaitgen/src/cycle/default_cycle.toml";

/// The most samples one evaluation of a cycle takes (`gaitgen cycle`, the Python package):
/// about 4 KB of results each for the default model.
pub const MAX_SAMPLES: usize = 100_000;

/// The default walking cycle bound to a model (the default model, or one with its DOFs).
pub fn default_cycle(model: &crate::Model) -> Result<(Cycle, Motion), crate::SpecErrors> {
    load(DEFAULT_CYCLE_PATH, DEFAULT_CYCLE_TOML, model)
}
