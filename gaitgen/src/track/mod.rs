//! Forward dynamics that tracks a gait (seed 001, sections 5 and 6): every DOF actuated, the
//! base's included, or the joints only, by a controller that follows a reference motion.
//!
//! * [`mod@reference`]: the reference motion, sampled and interpolated to the step; from a gait
//!   cycle through the stance kinematics;
//! * [`controller`]: computed feedforward, PD with feedforward (the seed's Table 1 gains),
//!   computed torque control;
//! * [`plant`]: the floating phase's inverse and forward dynamics, with its loads on the feet,
//!   that the controllers drive, the interpreted one for any model with a floating base; with
//!   a device's spring-dampers ([`crate::device`]) as passive forces in its forward dynamics;
//! * [`underactuated`]: section 6's computed torque control with the joints actuated and the
//!   base not (eq. 11-16), the ground reactions from the reference's inverse dynamics at the
//!   feet (or on the base);
//! * [`contact`]: contact models at the feet in the loop (section 6.3), the reactions
//!   functions of the state, and the sole fitted to the reference's reactions first;
//! * [`simulate`]: the closed loop integrated at a fixed step, and its errors in the form of
//!   the seed's Table 4.

pub mod contact;
pub mod controller;
pub mod plant;
pub mod reference;
pub mod simulate;
pub mod underactuated;

use std::fmt;

pub use contact::{ContactLoads, ContactScalar, FootContact};
pub use controller::Controller;
pub use plant::{InterpretedPlant, Load, Plant};
pub use reference::ReferenceMotion;
pub use simulate::{Failure, TrackErrors, TrackOptions, TrackRun, Tracking, track};
pub use underactuated::{Reactions, TrackedOutput, Underactuated, joint_dofs};

use crate::anthropometry::{Sex, default_skeleton_toml};
use crate::dynamics::ForwardError;
use crate::{Model, SpecErrors};

/// The default skeleton (`gaitgen skeleton`: male, 75 kg, 1.75 m), whose floating pelvis and
/// floating phase stand beside its stance phases.
pub fn default_floating_model() -> Result<Model, TrackError> {
    let text = default_skeleton_toml(Sex::Male, 75.0, 1.75)
        .map_err(|e| TrackError::Model(e.to_string()))?;
    crate::load_spec(DEFAULT_FLOATING, &text)
        .map_err(|e: SpecErrors| TrackError::Model(e.to_string()))
}

/// The most steps a run may take (each recorded row holds every DOF four times).
pub const MAX_STEPS: usize = 10_000_000;

/// How messages name [`default_floating_model`].
pub const DEFAULT_FLOATING: &str = "the default model with a floating base";

/// Why a tracking simulation cannot be set up.
#[derive(Clone, Debug, PartialEq)]
pub enum TrackError {
    /// The model has no floating base and floating phase.
    NoFloatingBase,
    /// The model's forward dynamics are not available.
    Forward(ForwardError),
    /// The reference motion is unusable: why.
    Reference(String),
    /// The model could not be made: why.
    Model(String),
    /// The controller's settings are unusable for the model: why.
    Controller(String),
}

impl fmt::Display for TrackError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            TrackError::NoFloatingBase => write!(
                f,
                "tracking needs a model with a `[floating_base]` (or a root with a joint to the \
                 ground, as an imported model has) and a `[[phase]]` of kind `floating` (as \
                 the default skeleton, `gaitgen skeleton`, has)"
            ),
            TrackError::Forward(e) => write!(f, "{e}"),
            TrackError::Reference(why) | TrackError::Model(why) | TrackError::Controller(why) => {
                write!(f, "{why}")
            }
        }
    }
}

impl std::error::Error for TrackError {}
