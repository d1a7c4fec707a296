//! Assistive devices embedded in the model (seed 001, section 7.1: orthoses fused with the
//! legs): rigid parts fixed to segments, whose inertia joins the segment's, and passive
//! spring-dampers on DOFs, whose generalised forces act in the forward dynamics beside the
//! controller's.
//!
//! A device file is TOML:
//!
//! ```toml
//! name = "kafo"                      # optional
//! ground_frame = "gaitgen"           # its numbers' frames, the model's; default "gaitgen"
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
//! Parts may instead be bodies of their own (seed 001, section 7.2: orthoses as independent
//! bodies), each on a revolute joint about a given axis, joined to the limb by point-to-point
//! spring-dampers:
//!
//! ```toml
//! [[body]]                           # a rigid body on a revolute joint of its own
//! name = "right_kafo_lower"
//! dof = "right_kafo_ankle"           # its joint's DOF; default "<name>_angle"
//! parent = "right_foot"              # a segment, or an earlier body
//! beside = "right_shank"             # the segment whose frame (at the zero pose) the numbers
//!                                    # below are in, and which the body runs along
//! joint = [0.0, 0.0, -0.436]         # the joint's centre, m
//! axis = [1.0, 0.05, 0.0]            # its axis (made a unit vector)
//! mass = 0.5                         # kg; com (m) and inertia (kg m^2) as for an attachment
//! com = [0.0, 0.0, -0.2]
//! inertia = [0.0059, 0.0059, 0.0015]
//!
//! [[spring]]                         # a point-to-point spring-damper, zero rest length
//! name = "right_knee_cuff"           # optional
//! between = ["right_shank", "right_kafo_lower"]
//! point = [0.0, 0.0, -0.05]          # on the first, in its frame at the zero pose; the second's
//!                                    # point is the one there at the zero pose
//! stiffness = 2e4                    # N/m
//! damping = 50.0                     # N s/m; default 0
//! ```
//!
//! Joint elements may act on the bodies' DOFs (the orthotic knee's lock, the ankle's spring).
//!
//! * [`attach`]: the parts' mass, centre of mass and inertia combined with their segments'
//!   (the parallel-axis theorem, in the segment frame);
//! * [`bodies`]: the bodies appended to the model as segments, and their angles aligned with
//!   the limb;
//! * [`springs`]: the point-to-point spring-dampers' forces as external wrenches;
//! * [`elements`]: the spring-dampers' generalised forces and their derivatives;
//! * [`read`]: the file's reader, every problem reported with its place.

pub mod attach;
pub mod bodies;
pub mod elements;
pub mod read;
pub mod springs;

use std::path::Path;

pub use attach::{RigidPart, combine};
pub use bodies::{Aligner, DeviceBody};
pub use elements::{Engagement, JointElement, JointElements};
pub use springs::PointSpring;

use crate::SpecErrors;
use crate::diagnostics::Diagnostic;
use crate::model::{DofId, Model, SegmentId};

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
    /// Bodies of its own, and the springs that join them to the limb.
    pub bodies: Vec<DeviceBody>,
    pub springs: Vec<PointSpring>,
    /// The zero pose of the model it was read for, which places the bodies.
    pose: Vec<bodies::Pose>,
    /// The DOF count of the model it was read for: the bodies' DOFs follow.
    first_body_dof: DofId,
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

    /// `model` (the one it was read for) with the parts' inertia combined into their
    /// segments' ([`combine`]), in the segment frames, the segments' values taken at their
    /// nominal numbers and fixed; and the bodies appended as segments on joints of their own
    /// ([`bodies::append`]), their DOFs after the model's ([`Device::body_dofs`]). The joint
    /// elements and springs are not part of the model: a plant applies them
    /// ([`crate::track::InterpretedPlant::with_elements`],
    /// [`crate::track::InterpretedPlant::with_springs`]).
    pub fn apply(&self, model: &Model) -> Model {
        let attached = attach::apply(model, &self.attachments);
        if self.bodies.is_empty() {
            return attached;
        }
        bodies::append(&attached, &self.pose, &self.bodies)
    }

    /// `model` with the parts and the bodies all embedded: each body a rigid part of the
    /// segment it runs beside, as it lies at the zero pose (seed 001's section 7.1 model, which
    /// a reference's inverse dynamics is of when the device follows the limb). Without bodies,
    /// [`Device::apply`].
    pub fn embedded(&self, model: &Model) -> Model {
        let mut parts = self.attachments.clone();
        parts.extend(bodies::as_parts(&self.bodies));
        attach::apply(model, &parts)
    }

    /// The bodies' DOFs in the model [`Device::apply`] makes.
    pub fn body_dofs(&self) -> Vec<DofId> {
        (0..self.bodies.len())
            .map(|i| self.first_body_dof + i)
            .collect()
    }

    /// `reference` (a motion of the model it was read for, or of [`Device::embedded`]) as a
    /// motion of `with_bodies` (the model [`Device::apply`] makes): at each sample the bodies'
    /// angles aligned with the limb ([`Aligner`]: the springs' potential energy least; each
    /// sample's search starts from the previous one's angles, the first from 0), their rates
    /// from the samples ([`crate::track::ReferenceMotion::with_dofs`]).
    pub fn reference(
        &self,
        with_bodies: &Model,
        reference: crate::track::ReferenceMotion,
    ) -> Result<crate::track::ReferenceMotion, crate::track::TrackError> {
        use crate::track::TrackError;
        let k = self.bodies.len();
        if k == 0 {
            return Ok(reference);
        }
        let n = reference.dofs();
        if n != self.first_body_dof || with_bodies.dofs.len() != n + k {
            return Err(TrackError::Reference(format!(
                "a reference of {n} DOFs for a device read for a model of {} DOFs ({} with its \
                 bodies)",
                self.first_body_dof,
                with_bodies.dofs.len()
            )));
        }
        let mut aligner = Aligner::new(with_bodies, &self.springs, self.body_dofs())
            .ok_or(TrackError::NoFloatingBase)?;
        let mut q = vec![0.0; n + k];
        let mut angles = Vec::with_capacity(reference.samples() * k);
        for s in 0..reference.samples() {
            q[..n].copy_from_slice(reference.sample(s)[0]);
            aligner.align(&mut q);
            angles.extend_from_slice(&q[n..]);
        }
        reference.with_dofs(k, &angles)
    }

    /// The model's joint DOFs the device acts across, in model order: those of its joint
    /// elements, and where it has bodies the joints its springs close a loop over (each
    /// spring's two segments joined through the tree: for an orthosis hung from the foot and
    /// cuffed to the shank and thigh, the ankle's and the knee's). `with_bodies` is the model
    /// [`Device::apply`] makes; the bodies' own DOFs are left out.
    pub fn spanned_dofs(&self, with_bodies: &Model) -> Vec<DofId> {
        let ancestors = |mut s: SegmentId| {
            let mut path = vec![s];
            while let Some(p) = with_bodies.segments[s].parent {
                path.push(p);
                s = p;
            }
            path
        };
        let bodies = self.body_dofs();
        let mut dofs: Vec<DofId> = self.elements.dofs();
        for spring in &self.springs {
            let [a, b] = spring.between.map(ancestors);
            for s in a
                .iter()
                .filter(|s| !b.contains(s))
                .chain(b.iter().filter(|s| !a.contains(s)))
            {
                if let Some(j) = &with_bodies.segments[*s].joint {
                    dofs.extend(j.dofs());
                }
            }
        }
        dofs.retain(|d| !bodies.contains(d));
        dofs.sort_unstable();
        dofs.dedup();
        dofs
    }

    /// The total mass of the parts and the bodies (kg).
    pub fn mass(&self) -> f64 {
        let bodies: f64 = self.bodies.iter().map(|b| b.part.mass).sum();
        self.attachments.iter().map(|a| a.part.mass).sum::<f64>() + bodies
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
