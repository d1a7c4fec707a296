//! The skeleton description as the user wrote it, with the place of every value.
//!
//! A [`Spec`] holds no judgement: names may be unknown, masses negative, the tree may have a
//! cycle. [`crate::model::Model::from_spec`] checks it and builds the validated model. Spec
//! values come from a TOML file ([`from_toml`]) or from the inline form of `gait_model!`
//! (`crate::macro_input`).
//!
//! # The ranges of numbers
//!
//! Every number that enters a spec must be finite (the reader checks) and lie in a range that
//! is physically meaningful for a human-sized skeleton and numerically safe for the dynamics
//! (validation checks, [`limits`]); an error names the value's place and its range.
//!
//! | value | range | why |
//! |---|---|---|
//! | segment `mass` | (0, 1e4] kg | positive; 10 t is far above any body segment |
//! | total of the segment masses | at most 1e6 kg | bounds every force; the segment count is bounded too |
//! | `com`, joint `origin`, rocker `centre` (each component) | [-1e3, 1e3] m | a kilometre is far beyond any body |
//! | rocker `radius` | [0, 1e3] m | a length; 0 is a pivot |
//! | `inertia` entries | [-1e6, 1e6] kg m^2 | 1e4 kg at 10 m; also symmetric and positive definite |
//! | `gravity` (each component) | [-1e3, 1e3] m/s^2 | 100 g |
//! | `[body] mass` | (0, 1e4] kg | as a segment |
//! | `[body] height` | (0, 10] m | |
//! | polynomial coefficients | [-1e6, 1e6] m/rad^i, at most 16 per coordinate | higher-order coefficients of a fitted profile multiply powers of a small angle, so they may exceed a length, but not without bound |
//! | segments | at most 100 000 | |
//! | phases | at most 1 000 | every phase has its own plan over all the segments |
//!
//! Within these ranges the reference solver gives finite loads for any joint angles and
//! rollover angles up to 1e3 rad, velocities up to 1e3 rad/s and accelerations up to
//! 1e5 rad/s^2: at the extremes of every range the largest load is about 1e110, far from the
//! 1.8e308 where f64 overflows.

mod toml_reader;

pub use toml_reader::from_toml;

/// The ranges every number of a spec must lie in, and the bounds on its size (see the
/// [module docs](self)). Validation ([`crate::model::Model::from_spec`]) checks them.
pub mod limits {
    use std::fmt;

    /// A closed interval, or half-open at the bottom (`(0, max]`).
    #[derive(Clone, Copy, Debug, PartialEq)]
    pub struct Range {
        pub min: f64,
        /// Whether `min` itself is excluded.
        pub min_excluded: bool,
        pub max: f64,
        pub unit: &'static str,
    }

    impl Range {
        pub fn contains(&self, x: f64) -> bool {
            let above = if self.min_excluded {
                x > self.min
            } else {
                x >= self.min
            };
            above && x <= self.max
        }
    }

    /// A number written short: `1e4` rather than `10000`, `1e308` rather than 309 digits.
    pub fn number(x: f64) -> String {
        let a = x.abs();
        if a != 0.0 && !(1e-3..1e3).contains(&a) {
            format!("{x:e}")
        } else {
            format!("{x}")
        }
    }

    impl fmt::Display for Range {
        fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
            let open = if self.min_excluded { '(' } else { '[' };
            write!(
                f,
                "{open}{}, {}] {}",
                number(self.min),
                number(self.max),
                self.unit
            )
        }
    }

    const fn closed(min: f64, max: f64, unit: &'static str) -> Range {
        Range {
            min,
            min_excluded: false,
            max,
            unit,
        }
    }

    /// A segment's mass.
    pub const SEGMENT_MASS: Range = Range {
        min: 0.0,
        min_excluded: true,
        max: 1e4,
        unit: "kg",
    };
    /// The sum of the segment masses, at most.
    pub const MAX_TOTAL_MASS: f64 = 1e6;
    /// Each component of a centre of mass, joint origin or rocker centre.
    pub const LENGTH: Range = closed(-1e3, 1e3, "m");
    /// A rocker radius.
    pub const RADIUS: Range = closed(0.0, 1e3, "m");
    /// Each entry of an inertia tensor (or principal moment).
    pub const INERTIA: Range = closed(-1e6, 1e6, "kg m^2");
    /// Each component of gravity.
    pub const GRAVITY: Range = closed(-1e3, 1e3, "m/s^2");
    /// The `[body]` mass.
    pub const BODY_MASS: Range = SEGMENT_MASS;
    /// The `[body]` height.
    pub const BODY_HEIGHT: Range = Range {
        min: 0.0,
        min_excluded: true,
        max: 10.0,
        unit: "m",
    };
    /// Each coefficient of a polynomial ankle profile (m per rad^i).
    pub const POLYNOMIAL_COEFFICIENT: Range = closed(-1e6, 1e6, "m/rad^i");
    /// Coefficients per coordinate of a polynomial ankle profile, at most (degree 15).
    pub const MAX_POLYNOMIAL_COEFFICIENTS: usize = 16;
    /// Components of a general joint's step axes (before normalisation).
    pub const AXIS_COMPONENT: Range = closed(-1e3, 1e3, "");
    /// A frame's orientation angles, a constant rotation step.
    pub const ANGLE: Range = closed(-1e3, 1e3, "rad");
    /// Knots and values of a spline, linear and polynomial coefficients, scale factors.
    pub const FUNCTION_NUMBER: Range = closed(-1e6, 1e6, "");
    pub const MAX_SPLINE_KNOTS: usize = 10_000;
    /// Segments of a spec, at most.
    pub const MAX_SEGMENTS: usize = 100_000;
    /// Phases of a spec, at most.
    pub const MAX_PHASES: usize = 1_000;
}

use crate::diagnostics::Span;

/// A value and where it stands in the source.
#[derive(Clone, Debug, PartialEq)]
pub struct Spanned<T> {
    pub value: T,
    pub span: Span,
}

impl<T> Spanned<T> {
    pub fn new(value: T, span: Span) -> Spanned<T> {
        Spanned { value, span }
    }
}

pub type Vec3 = [f64; 3];

#[derive(Clone, Debug, PartialEq)]
pub struct Spec {
    pub name: Spanned<String>,
    pub gravity: Option<Spanned<Vec3>>,
    pub body: Option<BodySpec>,
    pub segments: Vec<SegmentSpec>,
    pub rollover: Option<RolloverSpec>,
    /// The anatomical root's free joint to the ground, for floating phases.
    pub floating_base: Option<FloatingBaseSpec>,
    pub phases: Vec<PhaseSpec>,
    /// `triangle_inequality = false`: accept inertias that break the triangle inequality (as
    /// OpenSim does, e.g. gait2354's toes); positive definiteness is still required.
    pub triangle_inequality: Option<Spanned<bool>>,
    /// `ground_frame = "opensim"` or `"gaitgen"`: the axes of the ground frame (see
    /// [`GroundFrame`]); without it, told by the gravity.
    pub ground_frame: Option<Spanned<GroundFrame>>,
    /// The whole document, for errors about what is missing from it.
    pub span: Span,
    /// Reading found problems and put placeholders in their place: validation reports what else
    /// is wrong, but builds no model. A `None` or a name starting with `<` is such a placeholder.
    pub incomplete: bool,
}

/// The axes of a model's ground frame, which fix the ground plane the feet roll on, the axis
/// the rollover turns about and the plane of the centres of pressure.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum GroundFrame {
    /// gaitgen's: X to the right, Y forward, Z up (seed 000).
    Gaitgen,
    /// OpenSim's: X forward, Y up, Z to the right (as `gaitgen import` keeps a model's ground).
    OpenSim,
}

impl GroundFrame {
    /// The names in a spec, with the hint that lists them.
    pub const HINT: &'static str = "the ground frames are `gaitgen` (X right, Y forward, Z up) and `opensim` (X forward, Y up, Z right)";

    pub fn parse(name: &str) -> Option<GroundFrame> {
        match name {
            "gaitgen" => Some(GroundFrame::Gaitgen),
            "opensim" => Some(GroundFrame::OpenSim),
            _ => None,
        }
    }

    pub fn name(self) -> &'static str {
        match self {
            GroundFrame::Gaitgen => "gaitgen",
            GroundFrame::OpenSim => "opensim",
        }
    }

    /// Without a `ground_frame`: OpenSim's if the gravity points straight down its -Y (as an
    /// imported model's does), else gaitgen's.
    pub fn of_gravity([x, y, z]: [f64; 3]) -> GroundFrame {
        if x == 0.0 && z == 0.0 && y < 0.0 {
            GroundFrame::OpenSim
        } else {
            GroundFrame::Gaitgen
        }
    }

    /// The ground axes (0, 1, 2 for X, Y, Z) that play gaitgen's X (right), Y (forward) and Z
    /// (up): a vector `v` of gaitgen's frame is `w[axes[k]] = v[k]` in this one.
    pub fn axes(self) -> [usize; 3] {
        match self {
            GroundFrame::Gaitgen => [0, 1, 2],
            GroundFrame::OpenSim => [2, 0, 1],
        }
    }

    /// The axis names of the ground plane, in order (the centre of pressure's coordinates).
    pub fn plane(self) -> [&'static str; 2] {
        match self {
            GroundFrame::Gaitgen => ["x", "y"],
            GroundFrame::OpenSim => ["x", "z"],
        }
    }
}

/// Whether a name is a placeholder the reader put in place of a missing or mistyped one.
pub fn is_placeholder(name: &str) -> bool {
    name.starts_with('<')
}

/// The body that the segment values describe, for rescaling to another body.
#[derive(Clone, Debug, PartialEq)]
pub struct BodySpec {
    pub mass: Spanned<f64>,
    pub height: Spanned<f64>,
    pub span: Span,
}

#[derive(Clone, Debug, PartialEq)]
pub struct SegmentSpec {
    pub name: Spanned<String>,
    pub parent: Option<Spanned<String>>,
    pub mass: Spanned<f64>,
    pub com: Spanned<Vec3>,
    pub inertia: Spanned<InertiaSpec>,
    pub joint: Option<JointSpec>,
    pub span: Span,
}

#[derive(Clone, Debug, PartialEq)]
pub enum InertiaSpec {
    /// Principal moments about the centre of mass, along the segment axes.
    Principal(Vec3),
    /// The full inertia tensor about the centre of mass, in the segment frame.
    Full([Vec3; 3]),
}

#[derive(Clone, Debug, PartialEq)]
pub struct JointSpec {
    pub name: Spanned<String>,
    /// The axis letters as written, e.g. `"XZ"`; checked during validation.
    pub axes: Option<Spanned<String>>,
    pub origin: Spanned<Vec3>,
    pub dofs: Option<Spanned<Vec<Spanned<String>>>>,
    pub span: Span,
    /// A general joint (`step`s, optional `frame` and `child_frame`) instead of `axes` and
    /// `origin`.
    pub general: Option<GeneralJointSpec>,
}

/// A general joint: `frame` (in the parent) . steps . `child_frame`^-1.
#[derive(Clone, Debug, PartialEq)]
pub struct GeneralJointSpec {
    pub frame: Option<FrameSpec>,
    pub child_frame: Option<FrameSpec>,
    pub steps: Vec<StepSpec>,
    /// The `step` key.
    pub span: Span,
}

/// A constant frame: `origin` (m) and `orientation` as body-fixed X-Y-Z angles (rad), as
/// OpenSim writes a frame.
#[derive(Clone, Debug, PartialEq)]
pub struct FrameSpec {
    pub origin: Spanned<Vec3>,
    pub orientation: Spanned<Vec3>,
    pub span: Span,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum StepKindSpec {
    Rotate,
    Translate,
}

/// One step of a general joint: a rotation about `axis` (`rotate = [x, y, z]`) or a
/// translation along it (`translate = ...`), by `value` or by a function of `dof`.
#[derive(Clone, Debug, PartialEq)]
pub struct StepSpec {
    pub kind: StepKindSpec,
    pub axis: Spanned<Vec3>,
    pub dof: Option<Spanned<String>>,
    pub value: Option<Spanned<f64>>,
    pub function: Option<Spanned<FunctionSpec>>,
    pub scale: Option<Spanned<f64>>,
    pub span: Span,
}

#[derive(Clone, Debug, PartialEq)]
pub enum FunctionSpec {
    /// `[slope, intercept]`.
    Linear(Vec<f64>),
    /// Coefficients, constant term first.
    Polynomial(Vec<f64>),
    /// Knots of OpenSim's `SimmSpline`.
    Spline {
        x: Spanned<Vec<f64>>,
        y: Spanned<Vec<f64>>,
    },
}

#[derive(Clone, Debug, PartialEq)]
pub struct RolloverSpec {
    /// The one DOF shared by all feet: the stance foot's ground angle.
    pub dof: Spanned<String>,
    pub feet: Vec<FootRolloverSpec>,
    pub span: Span,
}

#[derive(Clone, Debug, PartialEq)]
pub struct FootRolloverSpec {
    pub segment: Spanned<String>,
    pub profile: Option<Spanned<AnkleProfileSpec>>,
    pub span: Span,
}

/// The ankle position in the ground frame as a function of the foot-ground angle.
#[derive(Clone, Debug, PartialEq)]
pub enum AnkleProfileSpec {
    /// A circular rocker rolling without slip on the ground: radius and centre in the foot frame.
    Rocker {
        radius: Spanned<f64>,
        centre: Spanned<Vec3>,
    },
    /// One polynomial in the angle per ankle coordinate, coefficients from the constant term up.
    Polynomial {
        x: Spanned<Vec<f64>>,
        y: Spanned<Vec<f64>>,
        z: Spanned<Vec<f64>>,
    },
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum PhaseKind {
    SingleStance,
    DoubleStance,
    /// Rooted at the anatomical root through the floating base, with measured loads as inputs.
    Floating,
}

/// `[floating_base]`: the anatomical root's free six-DOF joint to the ground: three
/// translations along the ground's X, Y, Z, then three rotations about `axes` (intrinsic).
#[derive(Clone, Debug, PartialEq)]
pub struct FloatingBaseSpec {
    pub name: Spanned<String>,
    pub translations: Option<Spanned<Vec<Spanned<String>>>>,
    /// The rotation axis letters as written, e.g. `"XYZ"`; checked during validation.
    pub axes: Option<Spanned<String>>,
    pub rotations: Option<Spanned<Vec<Spanned<String>>>>,
    pub span: Span,
}

#[derive(Clone, Debug, PartialEq)]
pub struct PhaseSpec {
    pub name: Spanned<String>,
    pub kind: Option<Spanned<PhaseKind>>,
    /// The stance foot; in a floating phase, which has none, an empty name at the phase.
    pub stance: Spanned<String>,
    /// The supporting feet; in a floating phase, its `loads`: the segments measured loads act
    /// on, in the order the generated function takes them.
    pub support: Option<Spanned<Vec<Spanned<String>>>>,
    pub heel_strike: Option<Spanned<String>>,
    /// Double stance: where each foot's centre of pressure goes (`cop = "contact_points"`).
    pub cop: Option<Spanned<CopRule>>,
    /// `generate = [...]`: which of the phase's optional functions are generated (without it,
    /// all of them).
    pub generate: Option<Spanned<Vec<Spanned<PhaseFunction>>>>,
    pub span: Span,
}

/// A phase's optional generated functions, named in its `generate` list. The phase function
/// itself (the inverse dynamics, with the measured loads of a floating phase) is always
/// generated.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum PhaseFunction {
    /// `<phase>_vjp`, the vector-Jacobian product of the phase function.
    Vjp,
    /// `<phase>_frames`, the frames of the root and the feet.
    Frames,
    /// `<phase>_frames_vjp`, the vector-Jacobian product of the frames function.
    FramesVjp,
    /// A floating phase's `<phase>_mass_matrix`, `<phase>_bias` and
    /// `<phase>_forward_dynamics`.
    ForwardDynamics,
    /// A floating phase's `<phase>_distributed`, its inverse dynamics by the distributed method.
    Distributed,
    /// `<phase>_distributed_vjp`, the vector-Jacobian product of `<phase>_distributed`.
    DistributedVjp,
}

impl PhaseFunction {
    /// Every optional function, in the order the names are listed.
    pub const ALL: [PhaseFunction; 6] = [
        PhaseFunction::Vjp,
        PhaseFunction::Frames,
        PhaseFunction::FramesVjp,
        PhaseFunction::ForwardDynamics,
        PhaseFunction::Distributed,
        PhaseFunction::DistributedVjp,
    ];

    pub const HINT: &'static str = "the optional functions are `vjp`, `frames`, `frames_vjp` and (floating phases) `forward_dynamics` (its mass matrix, bias and forward dynamics), `distributed` and `distributed_vjp` (the distributed method and its vector-Jacobian product); the phase function is always generated";

    /// Whether only a floating phase has the function.
    pub fn floating_only(self) -> bool {
        matches!(
            self,
            PhaseFunction::ForwardDynamics
                | PhaseFunction::Distributed
                | PhaseFunction::DistributedVjp
        )
    }

    pub fn parse(name: &str) -> Option<PhaseFunction> {
        PhaseFunction::ALL.into_iter().find(|f| f.name() == name)
    }

    pub fn name(self) -> &'static str {
        match self {
            PhaseFunction::Vjp => "vjp",
            PhaseFunction::Frames => "frames",
            PhaseFunction::FramesVjp => "frames_vjp",
            PhaseFunction::ForwardDynamics => "forward_dynamics",
            PhaseFunction::Distributed => "distributed",
            PhaseFunction::DistributedVjp => "distributed_vjp",
        }
    }
}

/// Double stance: how the total ground reaction, shared by STA, is placed on the two feet.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum CopRule {
    /// Seed 000's rule: each foot takes its share of the total force and of its moment about
    /// the ground origin, so both feet have the total's centre of pressure.
    #[default]
    Total,
    /// Each foot takes its share of the force at its own contact point (its rocker's lowest
    /// point) moved by the common offset that makes the feet's wrenches add up to the total.
    ContactPoints,
}

impl CopRule {
    pub const HINT: &'static str = "`cop = \"total\"` (both feet at the total's centre of pressure, the default) or `\"contact_points\"` (each foot at its own contact point plus the common offset)";

    pub fn parse(name: &str) -> Option<CopRule> {
        match name {
            "total" => Some(CopRule::Total),
            "contact_points" => Some(CopRule::ContactPoints),
            _ => None,
        }
    }

    pub fn name(self) -> &'static str {
        match self {
            CopRule::Total => "total",
            CopRule::ContactPoints => "contact_points",
        }
    }
}
