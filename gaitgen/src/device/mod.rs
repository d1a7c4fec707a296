//! Assistive devices embedded in the model (seed 001, section 7.1: orthoses fused with the
//! legs): rigid parts fixed to segments, whose inertia joins the segment's, and passive
//! spring-dampers on DOFs, whose generalised forces act in the forward dynamics beside the
//! controller's.
//!
//! A device file is TOML:
//!
//! ```toml
//! name = "kafo"                      # optional
//!
//! [[attachment]]                     # a rigid part fixed to a segment
//! segment = "right_shank"
//! mass = 0.5                         # kg
//! com = [0.0, 0.0, -0.2]             # its centre of mass in the segment frame, m
//! inertia = [0.006, 0.006, 0.0015]   # about its centre of mass, along the segment axes, kg m^2
//!                                    # (principal moments, or the full symmetric 3x3 tensor)
//!
//! [[joint_element]]                  # a spring-damper on a DOF
//! dof = "right_ankle_x"
//! stiffness = 30.0                   # N m/rad (N/m for a translational DOF)
//! damping = 0.2                      # N m s/rad (N s/m); default 0
//! rest = 0.0                         # the spring's zero, rad (m); default 0
//!
//! [[joint_element]]                  # one-sided: acts beyond a coordinate only
//! dof = "right_knee_x"
//! stiffness = 40.0
//! damping = 0.5
//! engage_below = -0.35               # acts where q < -0.35 (and/or `engage_above`)
//! transition = 0.02                  # the depth over which the damping comes in; default 0.02
//! ```
//!
//! * [`attach`]: the parts' mass, centre of mass and inertia combined with their segments'
//!   (the parallel-axis theorem, in the segment frame);
//! * [`elements`]: the spring-dampers' generalised forces and their derivatives;
//! * [`read`]: the file's reader, every problem reported with its place.

pub mod attach;
pub mod elements;
pub mod read;

use std::path::Path;

pub use attach::{RigidPart, combine};
pub use elements::{Engagement, JointElement, JointElements};

use crate::SpecErrors;
use crate::diagnostics::Diagnostic;
use crate::model::{Model, SegmentId};

/// A rigid part fixed to a segment.
#[derive(Clone, Debug, PartialEq)]
pub struct Attachment {
    pub segment: SegmentId,
    pub part: RigidPart,
}

/// A device: its parts and its spring-dampers, resolved against a model.
#[derive(Clone, Debug, PartialEq)]
pub struct Device {
    /// The file's `name`, or where it was read from.
    pub name: String,
    pub attachments: Vec<Attachment>,
    pub elements: JointElements,
}

impl Device {
    /// Reads a device file for `model`.
    pub fn read_file(path: &Path, model: &Model) -> Result<Device, DeviceError> {
        let origin = path.display().to_string();
        let text = std::fs::read_to_string(path)
            .map_err(|e| DeviceError::Message(format!("cannot read {origin}: {e}")))?;
        Device::parse(&origin, &text, model).map_err(DeviceError::Located)
    }

    /// A device from its TOML text (`origin` names it in messages), its segment and DOF names
    /// resolved in `model`. Every problem is reported, each at its place.
    pub fn parse(origin: &str, text: &str, model: &Model) -> Result<Device, SpecErrors> {
        read::parse(origin, text, model)
    }

    /// `model` with the parts' inertia combined into their segments' ([`combine`]), in the
    /// segment frames; the segments' values taken at their nominal numbers and fixed. The
    /// joint elements are not part of the model: a plant applies them
    /// ([`crate::track::InterpretedPlant::with_elements`]).
    pub fn apply(&self, model: &Model) -> Model {
        attach::apply(model, &self.attachments)
    }

    /// The total mass of the parts (kg).
    pub fn mass(&self) -> f64 {
        self.attachments.iter().map(|a| a.part.mass).sum()
    }
}

/// Why a device could not be read.
#[derive(Clone, Debug)]
pub enum DeviceError {
    /// The file could not be read.
    Message(String),
    /// Its problems, with their places.
    Located(SpecErrors),
}

impl std::fmt::Display for DeviceError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            DeviceError::Message(m) => write!(f, "{m}"),
            DeviceError::Located(e) => write!(f, "{e}"),
        }
    }
}

impl std::error::Error for DeviceError {}

/// The located errors of a device file.
fn located(origin: &str, text: &str, diagnostics: Vec<Diagnostic>) -> SpecErrors {
    SpecErrors {
        origin: origin.to_string(),
        text: text.to_string(),
        diagnostics,
    }
}
