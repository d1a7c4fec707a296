//! gaitgen: fast inverse dynamics of human walking, generated from a skeleton description.
//!
//! The generator itself (spec, model, dynamics, expressions, emission, the build-script
//! [`Builder`] and what `gait_model!` does) is the crate `gaitgen-core`, re-exported here
//! module by module, so `gaitgen::spec` and `gaitgen_core::spec` are the same. This crate adds
//! what runs after generation:
//!
//! * [`contact`]: foot-ground contact models (force elements) for forward simulations;
//! * [`cycle`]: whole gait cycles: Fourier trajectories, cycle files, evaluation, reports;
//! * [`device`]: assistive devices embedded in the model (orthoses' parts and spring-dampers);
//! * [`integrate`]: fixed-step integrators (semi-implicit Euler, RK4, implicit trapezoidal);
//! * [`optimise`]: objectives, constraints and the solver of gait prediction;
//! * [`output`]: output paths checked before the work, files written atomically;
//! * [`table`]: the CSV interface of the inverse dynamics;
//! * [`track`]: forward dynamics that tracks a gait with full actuation (controllers, reference);
//! * [`plot`]: line charts as SVG;
//! * [`describe`]: the resolved model as JSON;
//! * [`cli`]: the `gaitgen` command, one module per subcommand.
//!
//! From the generator: [`spec`], [`model`], [`dynamics`], [`expr`], [`emit`],
//! [`macro_input`], [`anthropometry`], [`trig`], [`diagnostics`].

pub mod cli;
pub mod contact;
pub mod cycle;
pub mod describe;
pub mod device;
pub mod integrate;
pub mod measured;
pub mod opensim;
pub mod optimise;
pub mod output;
pub mod plot;
pub mod table;
pub mod track;

pub use gaitgen_core::{
    BuildError, Builder, LoadError, Model, SpecErrors, anthropometry, diagnostics, dynamics, emit,
    expr, load_spec, load_spec_file, macro_input, model, nalgebra, spec, toml_values, trig,
};
