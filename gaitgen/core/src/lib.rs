//! The generator of gaitgen: a skeleton description in, straight-line inverse-dynamics Rust out.
//!
//! Gait prediction optimises a walking motion, and every iteration runs the inverse dynamics
//! of a whole gait cycle. This crate writes that inverse dynamics for one skeleton: it reads
//! the skeleton's spec (segments, joint axis sequences, the stance foot of each gait phase),
//! validates it, records the Newton-Euler recursion of each gait phase symbolically (joint
//! formulas specialised per axis sequence, the calculation rooted at the stance foot, after
//! Salehi, Ren & Howard), simplifies the expressions, and emits one fully unrolled,
//! allocation-free function per phase, generic over a small scalar trait (f64, f32, dual
//! numbers, SIMD lanes), with its vector-Jacobian product beside it.
//!
//! This is what a build script or `gait_model!` compiles, and nothing more: the command line,
//! whole-cycle evaluation, plots and gait prediction are in the `gaitgen` crate, which
//! re-exports everything here.
//!
//! # Two ways to use it
//!
//! **The macro** (crate `gaitgen-macros`, a shim over [`macro_input`]), from a spec file or
//! with the skeleton written inline; every problem of the spec is a compile error at its place:
//!
//! ```ignore
//! mod model {
//!     gaitgen_macros::gait_model!(path = "skeleton.toml"); // relative to CARGO_MANIFEST_DIR
//! }
//! let out = model::right_single_stance(&q, &qd, &qdd);
//! ```
//!
//! **A build script** with [`Builder`] (as `prost-build` does), which writes a formatted file
//! into `OUT_DIR` that a reader can open:
//!
//! ```no_run
//! // build.rs, in `fn main`:
//! if let Err(e) = gaitgen_core::Builder::new("skeleton.toml").generate() {
//!     e.report_to_cargo(); // cargo::error lines with file:line:column
//!     std::process::exit(1);
//! }
//! // src/lib.rs: include!(concat!(env!("OUT_DIR"), "/<model name>.rs"));
//! ```
//!
//! Both give the same code (a test compares them), and both rebuild when the spec changes.
//! To check a spec without generating, [`load_spec`] or [`load_spec_file`]; the reference
//! solver ([`dynamics::Reference`]) interprets the same recursion at run time and is what the
//! generated code is tested against.
//!
//! # The spec
//!
//! A TOML file (or the inline macro syntax with the same content):
//!
//! ```
//! let spec = r#"
//! name = "pendulum"
//!
//! [[segment]]
//! name = "leg"                          # the root: no parent, no joint
//! mass = 4.0                            # kg
//! com = [0.0, 0.0, 0.5]                 # m, in the segment frame
//! inertia = [0.1, 0.1, 0.01]            # kg m^2 about the CoM, principal, or the full tensor
//!
//! [rollover]
//! dof = "rollover"                      # the stance foot's ground angle
//! [[rollover.foot]]
//! segment = "leg"
//! rocker = { radius = 0.0, centre = [0.0, 0.0, 0.0] }
//!
//! [[phase]]
//! name = "standing"
//! kind = "single_stance"                # or "double_stance", with a `heel_strike` foot
//! stance = "leg"
//! support = ["leg"]
//! "#;
//! let model = gaitgen_core::load_spec("pendulum.toml", spec).expect("a valid spec");
//! assert_eq!(model.dofs.len(), 1);
//! ```
//!
//! Non-root segments have `parent` and `joint = { name, axes = "XYZ", origin = [..], dofs =
//! [..] }` (one to three of X, Y, Z, rotations applied in that order). Validation reports
//! every problem in one pass with `file:line:column` and a hint ([`SpecErrors`]). The
//! [`anthropometry`] module writes the default 25-DOF skeleton for any body mass and height.
//!
//! # Conventions
//!
//! * Ground frame: X to the right, Y forward (walking direction), Z up; gravity
//!   `(0, 0, -9.81)` unless the spec says otherwise. `ground_frame = "opensim"` (what
//!   `gaitgen import` writes) takes OpenSim's X forward, Y up, Z right instead: the rollover
//!   then turns about Z and rolls on Y = 0.
//! * Each segment frame has its origin at its proximal joint centre and is parallel to the
//!   ground frame in the zero pose. A joint with axes `a1 a2 a3` has
//!   `R = R_a1(q1) R_a2(q2) R_a3(q3)` (intrinsic), mapping distal-frame vectors into the
//!   proximal frame; positive angles by the right-hand rule.
//! * The stance foot is the root of the calculation, joined to the ground by the one-DOF
//!   rollover joint; the anatomical tree (pelvis most proximal) never changes.
//! * Joint loads: force and moment of the proximal segment on the distal one at the joint
//!   centre, in the distal frame. Ground reactions: on each foot, in the ground frame, moment
//!   about the ground origin. Generalised forces are power-conjugate to the DOFs.
//! * Double stance: the heel-strike foot takes the share STA of the total ground reaction,
//!   the other foot `1 - STA`; both at the total's centre of pressure, or with `cop =
//!   "contact_points"` each at its own contact point plus the common offset.
//! * DOF 0 is the rollover DOF, then the joints' DOFs in canonical segment order (depth first
//!   from the root, children by name), whatever the order in the file.
//!
//! # The pipeline
//!
//! One module per stage:
//!
//! * [`spec`]: the skeleton description as written (TOML), with the place of every value;
//! * [`model`]: the validated model, built by [`model::Model::from_spec`];
//! * [`dynamics`]: the re-rooting Newton-Euler recursion over a scalar type, and the
//!   interpreted reference solver built on it;
//! * [`expr`]: the expression graph the generator records the recursion into, and its
//!   simplification;
//! * [`emit`]: straight-line Rust per phase from the recorded graphs;
//! * [`macro_input`]: what `gait_model!` does, file and inline forms;
//! * [`Builder`]: generation from a build script;
//! * [`anthropometry`]: published segment parameters, scaled to a body;
//! * [`trig`]: sine and cosine, shared by the reference and the generated code;
//! * [`diagnostics`]: errors with file, line and column.
//!
//! Load a spec with [`load_spec`] (from text) or [`load_spec_file`].

pub mod anthropometry;
mod builder;
pub mod diagnostics;
pub mod dynamics;
pub mod emit;
pub mod expr;
pub mod macro_input;
pub mod model;
pub mod spec;
pub mod toml_values;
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
