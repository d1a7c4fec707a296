//! gaitgen: fast inverse dynamics of human walking, generated from a skeleton description.
//!
//! The pipeline, one module per stage:
//!
//! * [`spec`]: the skeleton description as written (TOML), with the place of every value;
//! * [`model`]: the validated model, built by [`model::Model::from_spec`];
//! * [`dynamics`]: the re-rooting Newton-Euler recursion over a scalar type, and the
//!   interpreted reference solver built on it;
//! * [`expr`]: the expression graph the generator records the recursion into, and its
//!   simplification;
//! * [`emit`]: straight-line Rust per phase from the recorded graphs;
//! * [`macro_input`]: what `gait_model!` does, file and inline forms;
//! * [`cycle`]: whole gait cycles: Fourier trajectories, cycle files, evaluation, reports;
//! * [`anthropometry`]: published segment parameters, scaled to a body;
//! * [`trig`]: sine and cosine, shared by the reference and the generated code;
//! * [`diagnostics`]: errors with file, line and column;
//! * [`table`]: the CSV interface of the inverse dynamics;
//! * [`plot`]: line charts as SVG;
//! * [`describe`]: the resolved model as JSON;
//! * [`cli`]: the `gaitgen` command, one module per subcommand.
//!
//! Load a spec with [`load_spec`] (from text) or [`load_spec_file`].

pub mod anthropometry;
mod builder;
pub mod cli;
pub mod cycle;
pub mod describe;
pub mod diagnostics;
pub mod dynamics;
pub mod emit;
pub mod expr;
pub mod macro_input;
pub mod model;
pub mod optimise;
pub mod plot;
pub mod spec;
pub mod table;
pub mod trig;

use std::path::Path;

pub use builder::{BuildError, Builder};
pub use diagnostics::SpecErrors;
pub use model::Model;
/// The linear algebra of the public API (frames, wrenches), re-exported so users match versions.
pub use nalgebra;

/// Reads and validates a spec from TOML text; `origin` names it in error messages.
pub fn load_spec(origin: &str, text: &str) -> Result<Model, SpecErrors> {
    let errors = |diagnostics| SpecErrors {
        origin: origin.to_string(),
        text: text.to_string(),
        diagnostics,
    };
    let (spec, mut diagnostics) = spec::from_toml(text);
    let Some(spec) = spec else {
        return Err(errors(diagnostics));
    };
    match Model::from_spec(&spec) {
        Ok(model) => Ok(model),
        Err(more) => {
            diagnostics.extend(more);
            diagnostics.sort_by_key(|d| d.span.map_or(0, |s| s.start));
            Err(errors(diagnostics))
        }
    }
}

/// The error of [`load_spec_file`]: the file could not be read, or the spec is wrong.
#[derive(Debug)]
pub enum LoadError {
    Io { path: String, error: std::io::Error },
    Spec(SpecErrors),
}

impl std::fmt::Display for LoadError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            LoadError::Io { path, error } => write!(f, "error: cannot read {path}: {error}"),
            LoadError::Spec(e) => e.fmt(f),
        }
    }
}

impl std::error::Error for LoadError {}

/// Reads and validates a spec file.
pub fn load_spec_file(path: impl AsRef<Path>) -> Result<Model, LoadError> {
    let path = path.as_ref();
    let shown = path.display().to_string();
    let text = std::fs::read_to_string(path).map_err(|error| LoadError::Io {
        path: shown.clone(),
        error,
    })?;
    load_spec(&shown, &text).map_err(LoadError::Spec)
}
