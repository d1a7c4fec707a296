//! Inverse dynamics of a gait phase: the recursive Newton-Euler algorithm on the anatomical tree
//! re-rooted at the stance foot, written once over a scalar type ([`Real`]).
//!
//! * [`joint`]: each joint kind's rotation and relative angular motion;
//! * [`rollover`]: the ankle's path as a function of the foot-ground angle;
//! * [`plan`]: the order and direction in which a phase visits the segments;
//! * [`rnea`]: kinematics outwards from the root, kinetics inwards to it, ground reactions;
//! * [`reference`](mod@reference): the interpreted f64 solver (model, workspace, outputs);
//! * [`crba`], [`forward`](mod@forward): a floating phase's mass matrix (composite rigid
//!   bodies), bias and forward dynamics (LTDL along the tree), and their f64 [`Forward`].
//!
//! Conventions (see the README): ground X right, Y forward, Z up; joint loads are what the
//! anatomical parent exerts on the child at the child's origin, in the child's frame; ground
//! reactions are in the ground frame about its origin.

pub mod columns;
pub mod crba;
pub mod forward;
pub mod joint;
pub mod plan;
pub mod reference;
pub mod rnea;
pub mod rollover;
mod scalar;

pub use forward::{Forward, ForwardError};
pub use reference::{Input, InputError, Reference};
pub use rnea::{
    BodyMotion, GroundReaction, LOAD_VALUES, Numbers, Output, Workspace, Wrench, measured_wrenches,
    measured_wrenches_into,
};
pub use scalar::{Dual, MIN_LOAD_FOR_COP, Real};
