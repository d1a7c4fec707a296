//! The validated model: the anatomical tree, its joints and DOFs, the rollover profiles of the
//! feet and the gait phases. Built from a [`Spec`] by [`Model::from_spec`], which is the one
//! place where a spec is judged; everything downstream may rely on the invariants listed on
//! [`Model`].
//!
//! Extension points, designed in: a joint kind is an enum ([`JointKind`]) so a free 6-DOF root
//! joint is one more variant; every inertial and geometric number is a [`Value`], which is either
//! baked in or names a runtime parameter; external wrenches on any segment are an input of the
//! dynamics, not part of the model.

mod axes;
pub mod general;
pub mod inertia;
mod scale;
pub mod spline;
mod validate;

pub use axes::{Axis, AxisSeq};
pub use general::{Amount, Frame, Function, GeneralJoint, Step, StepKind};
pub use inertia::{InertiaFault, inertia_fault};
pub use scale::ScaleError;
pub use spline::Spline;

use crate::diagnostics::Span;
pub use crate::spec::{CopRule, GroundFrame, PhaseFunction};
use crate::spec::{PhaseKind, Spec};

/// Index of a segment in [`Model::segments`] (canonical order, root first).
pub type SegmentId = usize;
/// Index of a DOF in [`Model::dofs`].
pub type DofId = usize;
/// Index of a runtime parameter in [`Model::params`].
pub type ParamId = usize;

/// A number of the model: baked into generated code, or read at run time.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Value {
    Fixed(f64),
    Param(ParamId),
}

impl Value {
    /// The number, with runtime parameters at their defaults.
    pub fn nominal(self, model: &Model) -> f64 {
        match self {
            Value::Fixed(x) => x,
            Value::Param(p) => model.params[p].default,
        }
    }
}

pub type Value3 = [Value; 3];

/// A parameter read at run time instead of baked in (masses, lengths).
#[derive(Clone, Debug, PartialEq)]
pub struct Param {
    pub name: String,
    pub default: f64,
}

/// The reference body the segment values describe (for rescaling).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Body {
    pub mass: f64,
    pub height: f64,
}

/// A validated skeleton.
///
/// Invariants: `segments[0]` is the one root; every other segment has a parent with a smaller
/// index and a joint; `children` lists are sorted by name; names are unique per kind and are
/// identifiers; DOF 0 is the rollover DOF and the joints' DOFs follow in segment order; every
/// phase's stance foot and supports are leaves with a rollover profile.
#[derive(Clone, Debug, PartialEq)]
pub struct Model {
    pub name: String,
    pub gravity: [f64; 3],
    /// The ground's axes: the plane the feet roll on and the axis the rollover turns about.
    pub ground_frame: GroundFrame,
    pub body: Option<Body>,
    pub segments: Vec<Segment>,
    pub dofs: Vec<Dof>,
    pub rollover: Rollover,
    /// The anatomical root's free joint to the ground, which phases of kind `floating` root
    /// the calculation at; `None` for a model with stance phases only.
    pub floating: Option<FloatingBase>,
    pub phases: Vec<Phase>,
    pub params: Vec<Param>,
    /// The general joints ([`JointKind::General`]), in segment order.
    pub general_joints: Vec<GeneralJoint>,
    /// The splines of general joints' steps ([`Function::Spline`]).
    pub splines: Vec<Spline>,
}

/// The free six-DOF joint between the ground and the anatomical root: three translations of
/// the root's origin along the ground's X, Y and Z, then three rotations
/// `R = R_a1(q4) R_a2(q5) R_a3(q6)` (intrinsic, as for every joint), mapping root-frame vectors
/// into the ground frame. Its DOFs are consecutive, right after the rollover DOF.
#[derive(Clone, Debug, PartialEq)]
pub struct FloatingBase {
    pub name: String,
    pub rotation: AxisSeq,
    /// The first translation DOF; the six are `first_dof..first_dof + 6`.
    pub first_dof: DofId,
}

impl FloatingBase {
    pub fn dofs(&self) -> std::ops::Range<DofId> {
        self.first_dof..self.first_dof + 6
    }
}

#[derive(Clone, Debug, PartialEq)]
pub struct Segment {
    pub name: String,
    pub parent: Option<SegmentId>,
    pub children: Vec<SegmentId>,
    pub mass: Value,
    /// Centre of mass in the segment frame.
    pub com: Value3,
    /// Inertia about the centre of mass, in the segment frame (symmetric).
    pub inertia: [Value3; 3],
    /// The joint to the anatomical parent; `None` only for the root.
    pub joint: Option<Joint>,
    /// Where the segment is declared in the spec.
    pub span: Span,
}

#[derive(Clone, Debug, PartialEq)]
pub struct Joint {
    pub name: String,
    pub kind: JointKind,
    /// The joint centre (the segment's origin) in the parent's frame.
    pub origin: Value3,
    /// The joint's first DOF; its DOFs are consecutive.
    pub first_dof: DofId,
}

/// How a joint moves; each kind owns its formulas (`crate::dynamics::joint`).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum JointKind {
    /// Intrinsic rotations about the moving frame's axes: `R = R_a1(q1) R_a2(q2) R_a3(q3)`.
    Rotation(AxisSeq),
    /// A general joint (OpenSim's): [`Model::general_joints`]`[index]`, with `dofs` DOFs. Its
    /// `origin` is zero: the frames and steps place the child.
    General { index: usize, dofs: usize },
}

impl JointKind {
    pub fn dof_count(&self) -> usize {
        match self {
            JointKind::Rotation(axes) => axes.len(),
            JointKind::General { dofs, .. } => *dofs,
        }
    }
}

impl Joint {
    pub fn dofs(&self) -> std::ops::Range<DofId> {
        self.first_dof..self.first_dof + self.kind.dof_count()
    }
}

#[derive(Clone, Debug, PartialEq)]
pub struct Dof {
    pub name: String,
    pub owner: DofOwner,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum DofOwner {
    /// The stance foot's ground angle.
    Rollover,
    /// Axis `axis` (0-based) of the joint of `segment`.
    Joint { segment: SegmentId, axis: usize },
    /// DOF `index` of the floating base: 0 to 2 the translations along ground X, Y, Z, 3 to 5
    /// the rotations.
    Floating { index: usize },
}

/// The rollover joint between the stance foot and the ground: a rotation about the ground X axis
/// by the DOF's angle, with the ankle (the foot's origin) moving along the foot's profile.
#[derive(Clone, Debug, PartialEq)]
pub struct Rollover {
    pub dof: DofId,
    /// The feet that can stand on the ground, in segment order.
    pub feet: Vec<FootRollover>,
}

impl Rollover {
    /// The index in `feet` of a foot segment.
    pub fn foot_index(&self, segment: SegmentId) -> Option<usize> {
        self.feet.iter().position(|f| f.segment == segment)
    }
}

#[derive(Clone, Debug, PartialEq)]
pub struct FootRollover {
    pub segment: SegmentId,
    pub profile: AnkleProfile,
}

/// The ankle position in the ground frame as a function of the foot's ground angle `t`.
#[derive(Clone, Debug, PartialEq)]
pub enum AnkleProfile {
    /// A circle of the foot (centre `centre` in the foot frame) rolling without slip on the
    /// ground plane: `ankle(t) = (0, -radius t, radius) - R_X(t) centre`. Radius 0 is a pivot.
    Rocker { radius: Value, centre: Value3 },
    /// `ankle(t)_k = sum_i coeffs[k][i] t^i` for k = x, y, z.
    Polynomial { coeffs: [Vec<Value>; 3] },
}

#[derive(Clone, Debug, PartialEq)]
pub struct Phase {
    pub name: String,
    pub kind: PhaseKind,
    /// The segment the kinematics start from: the stance foot (through the rollover joint),
    /// or in a floating phase the anatomical root (through the floating base).
    pub stance: SegmentId,
    /// The feet on the ground, the stance foot first; in a floating phase, the segments that
    /// take measured external loads (in the order of the generated function's `loads`).
    pub supports: Vec<SegmentId>,
    /// Double stance: the foot whose share of the ground reaction is STA.
    pub heel_strike: Option<SegmentId>,
    /// Double stance: where the feet's centres of pressure go ([`CopRule::Total`] otherwise).
    pub cop: CopRule,
    /// Which of the phase's optional functions the generator writes (the spec's `generate`).
    pub functions: PhaseFunctions,
}

/// Which of a phase's optional functions are generated (`generate = [...]` in the spec; all of
/// them without it). `forward_dynamics`, `distributed` and `distributed_vjp` mean nothing to a
/// stance phase (validation refuses them in a stance phase's list).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct PhaseFunctions {
    /// `<phase>_vjp`.
    pub vjp: bool,
    /// `<phase>_frames`.
    pub frames: bool,
    /// `<phase>_frames_vjp`.
    pub frames_vjp: bool,
    /// A floating phase's `<phase>_mass_matrix`, `<phase>_bias` and `<phase>_forward_dynamics`.
    pub forward_dynamics: bool,
    /// A floating phase's `<phase>_distributed`.
    pub distributed: bool,
    /// A floating phase's `<phase>_distributed_vjp`.
    pub distributed_vjp: bool,
}

impl PhaseFunctions {
    /// Every optional function (what a phase without `generate` gets).
    pub const ALL: PhaseFunctions = PhaseFunctions {
        vjp: true,
        frames: true,
        frames_vjp: true,
        forward_dynamics: true,
        distributed: true,
        distributed_vjp: true,
    };

    /// Only the functions listed.
    pub fn of(list: impl IntoIterator<Item = PhaseFunction>) -> PhaseFunctions {
        let mut f = PhaseFunctions {
            vjp: false,
            frames: false,
            frames_vjp: false,
            forward_dynamics: false,
            distributed: false,
            distributed_vjp: false,
        };
        for x in list {
            *f.get_mut(x) = true;
        }
        f
    }

    fn get_mut(&mut self, f: PhaseFunction) -> &mut bool {
        match f {
            PhaseFunction::Vjp => &mut self.vjp,
            PhaseFunction::Frames => &mut self.frames,
            PhaseFunction::FramesVjp => &mut self.frames_vjp,
            PhaseFunction::ForwardDynamics => &mut self.forward_dynamics,
            PhaseFunction::Distributed => &mut self.distributed,
            PhaseFunction::DistributedVjp => &mut self.distributed_vjp,
        }
    }

    /// Whether function `f` is generated.
    pub fn has(self, f: PhaseFunction) -> bool {
        match f {
            PhaseFunction::Vjp => self.vjp,
            PhaseFunction::Frames => self.frames,
            PhaseFunction::FramesVjp => self.frames_vjp,
            PhaseFunction::ForwardDynamics => self.forward_dynamics,
            PhaseFunction::Distributed => self.distributed,
            PhaseFunction::DistributedVjp => self.distributed_vjp,
        }
    }
}

impl Default for PhaseFunctions {
    fn default() -> PhaseFunctions {
        PhaseFunctions::ALL
    }
}

impl Model {
    /// Checks a spec and builds the model, or returns every problem found.
    pub fn from_spec(spec: &Spec) -> Result<Model, Vec<crate::diagnostics::Diagnostic>> {
        validate::validate(spec)
    }

    /// Whether any joint is a general (OpenSim) joint.
    pub fn has_general_joints(&self) -> bool {
        !self.general_joints.is_empty()
    }

    pub fn segment_id(&self, name: &str) -> Option<SegmentId> {
        self.segments.iter().position(|s| s.name == name)
    }

    pub fn dof_id(&self, name: &str) -> Option<DofId> {
        self.dofs.iter().position(|d| d.name == name)
    }

    pub fn phase_id(&self, name: &str) -> Option<usize> {
        self.phases.iter().position(|p| p.name == name)
    }

    /// The joint of the anatomical root to the ground (a general joint), which floating phases
    /// root the calculation at when the model has no `[floating_base]`.
    pub fn ground_joint(&self) -> Option<&Joint> {
        self.segments[self.root()].joint.as_ref()
    }

    /// Whether DOF `d` is a general joint's translational DOF (a length; its generalised
    /// force is a force).
    pub fn is_translational(&self, d: DofId) -> bool {
        match self.dofs[d].owner {
            DofOwner::Joint { segment, axis } => match self.segments[segment].joint.as_ref() {
                Some(Joint {
                    kind: JointKind::General { index, .. },
                    ..
                }) => self.general_joints[*index].is_translational(axis),
                _ => false,
            },
            _ => false,
        }
    }

    /// The anatomical root (the one segment without a parent; the pelvis of a walking model).
    pub fn root(&self) -> SegmentId {
        self.segments
            .iter()
            .position(|s| s.parent.is_none())
            .unwrap_or(0)
    }

    /// The segments that have a joint, in segment order (all but the root).
    pub fn joints(&self) -> impl Iterator<Item = (SegmentId, &Joint)> {
        self.segments
            .iter()
            .enumerate()
            .filter_map(|(i, s)| s.joint.as_ref().map(|j| (i, j)))
    }

    /// The names of the rollover feet, in foot order (the order of ground-reaction outputs).
    pub fn foot_names(&self) -> Vec<&str> {
        self.rollover
            .feet
            .iter()
            .map(|f| self.segments[f.segment].name.as_str())
            .collect()
    }

    /// Total mass with runtime parameters at their defaults.
    pub fn total_mass(&self) -> f64 {
        self.segments.iter().map(|s| s.mass.nominal(self)).sum()
    }

    /// The same model for another body: masses scale with body mass, lengths with height,
    /// inertias with mass times height squared. Needs the spec's `[body]`.
    pub fn scaled(&self, mass: f64, height: f64) -> Result<Model, ScaleError> {
        scale::scaled(self, mass, height)
    }
}
