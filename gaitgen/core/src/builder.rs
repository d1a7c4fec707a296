//! Generating a model from a build script (like `prost-build`):
//!
//! ```text
//! // build.rs
//! fn main() {
//!     if let Err(e) = gaitgen::Builder::new("skeleton.toml").generate() {
//!         e.report_to_cargo();
//!         std::process::exit(1);
//!     }
//! }
//!
//! // src/lib.rs
//! include!(concat!(env!("OUT_DIR"), "/salehi2017.rs"));
//! ```
//!
//! The spec path is relative to the crate (`CARGO_MANIFEST_DIR`). The code lands in `OUT_DIR`
//! as `<model name>.rs` unless [`Builder::out_file`] says otherwise. As build-script helpers do,
//! [`Builder::generate`] prints `cargo::rerun-if-changed` for the spec, so editing the spec is
//! all a user does to regenerate.

use std::fmt;
use std::path::{Path, PathBuf};

use crate::emit::{Generated, Options, TrigSource, generate};
use crate::{LoadError, load_spec_file};

#[derive(Clone, Debug)]
pub struct Builder {
    spec: PathBuf,
    out_dir: Option<PathBuf>,
    out_file: Option<String>,
    trig: TrigSource,
    fast_trig: bool,
    concrete_scalar: Option<String>,
    cargo_directives: bool,
    every_function: bool,
}

/// Why a build-script generation failed.
#[derive(Debug)]
pub enum BuildError {
    /// The spec could not be read, or is invalid: every problem with its place.
    Spec(LoadError),
    /// The model cannot be generated.
    Generate {
        spec: String,
        error: crate::emit::GenerateError,
    },
    /// No `OUT_DIR` (not run by cargo) and none given.
    NoOutDir,
    Write {
        path: String,
        error: std::io::Error,
    },
}

impl fmt::Display for BuildError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            BuildError::Spec(e) => e.fmt(f),
            BuildError::Generate { spec, error } => write!(f, "error: {spec}: {error}"),
            BuildError::NoOutDir => write!(
                f,
                "error: OUT_DIR is not set: run from a build script, or give Builder::out_dir"
            ),
            BuildError::Write { path, error } => write!(f, "error: cannot write {path}: {error}"),
        }
    }
}

impl std::error::Error for BuildError {}

impl BuildError {
    /// Prints the error as `cargo::error=` lines, which cargo shows as the build's error.
    pub fn report_to_cargo(&self) {
        for line in self.to_string().lines() {
            println!("cargo::error={line}");
        }
    }
}

impl Builder {
    pub fn new(spec: impl AsRef<Path>) -> Builder {
        Builder {
            spec: spec.as_ref().to_path_buf(),
            out_dir: None,
            out_file: None,
            trig: TrigSource::Std,
            fast_trig: true,
            concrete_scalar: None,
            cargo_directives: true,
            every_function: false,
        }
    }

    /// Generate every optional function of every phase, whatever the spec's `generate` lists
    /// say (default: no; as the spec says), e.g. for benchmarks of functions a shipped model
    /// leaves out.
    pub fn every_function(mut self, on: bool) -> Builder {
        self.every_function = on;
        self
    }

    /// Where to write (default: `OUT_DIR`).
    pub fn out_dir(mut self, dir: impl AsRef<Path>) -> Builder {
        self.out_dir = Some(dir.as_ref().to_path_buf());
        self
    }

    /// The file name (default: `<model name>.rs`).
    pub fn out_file(mut self, name: impl Into<String>) -> Builder {
        self.out_file = Some(name.into());
        self
    }

    /// Where the trigonometry of the `f64`/`f32` scalars comes from (default: std).
    pub fn trig(mut self, trig: TrigSource) -> Builder {
        self.trig = trig;
        self
    }

    /// Sine and cosine by the built-in kernel, with the library of [`Builder::trig`] only for
    /// huge angles (default: yes); `false` calls the library for every angle.
    pub fn fast_trig(mut self, on: bool) -> Builder {
        self.fast_trig = on;
        self
    }

    /// Write the phase functions for one scalar type (e.g. `"f64"`) instead of generic ones.
    pub fn concrete_scalar(mut self, ty: impl Into<String>) -> Builder {
        self.concrete_scalar = Some(ty.into());
        self
    }

    /// Whether to print `cargo::rerun-if-changed` (default: yes).
    pub fn cargo_directives(mut self, on: bool) -> Builder {
        self.cargo_directives = on;
        self
    }

    /// Reads, validates and generates; writes the file and returns its path and the code.
    pub fn generate(self) -> Result<(PathBuf, Generated), BuildError> {
        let manifest = std::env::var_os("CARGO_MANIFEST_DIR").map(PathBuf::from);
        let spec_path = match (&manifest, self.spec.is_relative()) {
            (Some(dir), true) => dir.join(&self.spec),
            _ => self.spec.clone(),
        };
        if self.cargo_directives {
            println!("cargo::rerun-if-changed={}", spec_path.display());
        }
        let mut model = load_spec_file(&spec_path).map_err(BuildError::Spec)?;
        if self.every_function {
            for p in &mut model.phases {
                p.functions = crate::model::PhaseFunctions::ALL;
            }
        }
        let shown = self.spec.display().to_string();
        let options = Options {
            spec_name: shown.clone(),
            trig: self.trig,
            fast_trig: self.fast_trig,
            concrete_scalar: self.concrete_scalar,
        };
        let generated = generate(&model, &options)
            .map_err(|error| BuildError::Generate { spec: shown, error })?;
        let dir = match self.out_dir {
            Some(d) => d,
            None => std::env::var_os("OUT_DIR")
                .map(PathBuf::from)
                .ok_or(BuildError::NoOutDir)?,
        };
        let path = dir.join(
            self.out_file
                .unwrap_or_else(|| format!("{}.rs", model.name)),
        );
        // Rewrite only on change, so that an unchanged spec does not rebuild the including crate.
        let unchanged = std::fs::read_to_string(&path).is_ok_and(|old| old == generated.code);
        if !unchanged {
            std::fs::write(&path, &generated.code).map_err(|error| BuildError::Write {
                path: path.display().to_string(),
                error,
            })?;
        }
        Ok((path, generated))
    }
}
