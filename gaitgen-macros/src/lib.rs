//! `gait_model!`: a gait model's phase functions, generated at compile time from a spec file or
//! from a skeleton written inline. A thin shim over `gaitgen`, which does all the work
//! (`gaitgen::macro_input`), as `pest_derive` is over `pest_generator`.
//!
//! # From a spec file
//!
//! ```ignore
//! mod model {
//!     gaitgen_macros::gait_model!(path = "skeleton.toml"); // relative to CARGO_MANIFEST_DIR
//! }
//! ```
//!
//! The expansion includes the spec with `include_str!`, so cargo rebuilds the crate when the
//! file changes. Every problem of the spec is a compile error naming `file:line:column`.
//!
//! # Inline
//!
//! The same content as a spec file, in a syntax that follows the seed paper's description of a
//! model: segments with their anatomical parent, joints with their axis sequence, the rollover
//! profile of each stance foot, the gait phases.
//!
//! ```
//! mod pendulum {
//!     gaitgen_macros::gait_model! {
//!         name: double_pendulum,
//!         gravity: [0.0, 0.0, -9.81],            // optional; this is the default
//!         // body: { mass: 75.0, height: 1.75 }, // optional: what the values describe
//!
//!         segment upper {                        // the root: no parent
//!             mass: 3.0,                         // kg
//!             com: [0.0, 0.05, 0.3],             // m, in the segment frame
//!             inertia: [0.09, 0.08, 0.01],       // kg m^2 about the CoM; or [[..], [..], [..]]
//!         }
//!         segment lower: upper {                 // `: parent`
//!             mass: 1.5,
//!             com: [0.0, -0.02, -0.25],
//!             inertia: [0.03, 0.027, 0.004],
//!             // joint NAME: AXES at ORIGIN-IN-PARENT (one DOF name per axis)
//!             joint knee: X at [0.0, 0.04, -0.1] (knee_x),
//!             // or a general (OpenSim) joint, the spec file's keys: joint NAME { dofs: [..],
//!             //     frame: { origin: [..], orientation: [..] }, child_frame: { .. },
//!             //     step { rotate: [x, y, z], dof: NAME, spline: { x: [..], y: [..] } }, .. }
//!         }
//!         rollover ankle {                       // the rollover DOF, then a profile per foot
//!             lower: rocker { radius: 0.0, centre: [0.0, 0.03, -0.5] },
//!             // or: FOOT: polynomial { x: [..], y: [..], z: [..] },
//!         }
//!         phase standing: single_stance on lower, support [lower];
//!         // phase NAME: double_stance on FOOT, support [FOOT, OTHER], heel_strike FOOT;
//!     }
//! }
//!
//! let q = [0.1f64, -0.2]; // the DOFs: pendulum::DOF_NAMES == ["ankle", "knee_x"]
//! let out = pendulum::standing(&q, &[0.0; 2], &[0.0; 2]);
//! assert!((out.ground_force[0][2] - 4.5 * 9.81).abs() < 1e-9); // at rest: the weight
//! println!("ankle {:.3} Nm, knee {:.3} Nm", out.tau[0], out.tau[1]);
//! ```
//!
//! Mistakes are compile errors under the offending token (an unknown axis letter, an unknown
//! parent, a negative mass, ...), several at once where possible.
//!
//! # What it expands to
//!
//! The same code `gaitgen::Builder` writes from a build script: a `Scalar` trait (f64, f32),
//! `DOFS`, `dof::*`, `joint::*`, `foot::*`, `Output`, `Phase`, one function per phase and
//! `inverse_dynamics` for any phase. Invoke it inside a module of its own.

use proc_macro::TokenStream;

/// Generates a gait model's phase functions; see the crate documentation.
#[proc_macro]
pub fn gait_model(input: TokenStream) -> TokenStream {
    gaitgen_core::macro_input::expand(input.into()).into()
}
