//! The seed paper's 25-DOF walking model (Salehi, Ren & Howard), generated at build time from
//! `skeleton.toml` by `gaitgen::Builder` (see `build.rs`): one straight-line, allocation-free
//! function per gait phase, generic over [`Scalar`].
//!
//! ```
//! use generated_model::{DOFS, Phase, dof, inverse_dynamics, right_single_stance};
//!
//! let mut q = [0.0f64; DOFS];
//! q[dof::RIGHT_KNEE_X] = -0.2; // knee flexed
//! let (qd, qdd) = ([0.0; DOFS], [0.0; DOFS]);
//! let out = right_single_stance(&q, &qd, &qdd);
//! assert!(out.ground_force[generated_model::foot::RIGHT_FOOT][2] > 700.0); // carries the weight
//! assert_eq!(out, inverse_dynamics(Phase::RightSingleStance, &q, &qd, &qdd, 0.0));
//! ```
//!
//! Without the default `std` feature the crate is `no_std`.
#![cfg_attr(not(feature = "std"), no_std)]

include!(concat!(env!("OUT_DIR"), "/salehi2017.rs"));

#[cfg(feature = "simd")]
mod simd;

#[cfg(feature = "std")]
pub mod cycle;
#[cfg(feature = "std")]
pub use cycle::{Generated, LoadRows};

/// The skeleton description, as shipped.
#[cfg(feature = "std")]
pub const SKELETON_TOML: &str = include_str!("../skeleton.toml");

/// The path of `skeleton.toml`, for messages and tools.
pub const SKELETON_PATH: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/skeleton.toml");

/// The validated model the code was generated from (for the reference solver and tools). The
/// build already validated it, so this returns an error only if the file changed since.
#[cfg(feature = "std")]
pub fn model() -> Result<gaitgen::Model, gaitgen::SpecErrors> {
    gaitgen::load_spec("generated-model/skeleton.toml", SKELETON_TOML)
}

#[cfg(all(test, feature = "std"))]
mod tests {
    #[test]
    fn the_shipped_skeleton_is_valid_and_has_31_dofs() {
        let m = super::model().unwrap_or_else(|e| panic!("{e}"));
        assert_eq!(m.dofs.len(), 31); // 25 and the floating pelvis's 6
        assert_eq!(m.dofs.len(), super::DOFS);
        assert_eq!(m.segments.len(), 13);
        assert_eq!(m.phases.len(), super::PHASES);
        let names: Vec<&str> = m.dofs.iter().map(|d| d.name.as_str()).collect();
        assert_eq!(names, super::DOF_NAMES);
    }
}
