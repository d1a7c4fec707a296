//! The skeleton description as the user wrote it, with the place of every value.
//!
//! A [`Spec`] holds no judgement: names may be unknown, masses negative, the tree may have a
//! cycle. [`crate::model::Model::from_spec`] checks it and builds the validated model. Spec
//! values come from a TOML file ([`from_toml`]) or from the inline form of `gait_model!`
//! (`crate::macro_input`).

mod toml_reader;

pub use toml_reader::from_toml;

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
    pub phases: Vec<PhaseSpec>,
    /// The whole document, for errors about what is missing from it.
    pub span: Span,
    /// Reading found problems and put placeholders in their place: validation reports what else
    /// is wrong, but builds no model. A `None` or a name starting with `<` is such a placeholder.
    pub incomplete: bool,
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
}

#[derive(Clone, Debug, PartialEq)]
pub struct PhaseSpec {
    pub name: Spanned<String>,
    pub kind: Option<Spanned<PhaseKind>>,
    pub stance: Spanned<String>,
    pub support: Option<Spanned<Vec<Spanned<String>>>>,
    pub heel_strike: Option<Spanned<String>>,
    pub span: Span,
}
