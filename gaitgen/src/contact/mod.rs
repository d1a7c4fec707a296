//! Contact models: force elements that give the ground's load on a body from the body's pose
//! and velocity, for forward simulations (seed 001, sections 6.3 and 7).
//!
//! * [`Sphere`]: a sphere fixed to a body (a heel or forefoot contact, a crutch tip) against
//!   the ground plane, with the Hunt-Crossley normal force `k d^n (1 + 3/2 alpha dd)`;
//! * [`PlanarFoot`]: a foot of a planar (sagittal) model whose sole is a cubic spline through
//!   equally spaced points, with the seed's volumetric force (its equation 18)
//!   `f_n = k_h A^h + a_h A v_cn`, `A` the area of the sole below the ground;
//! * [`Friction`]: the tangential force, the seed's `mu_f atan(v_t / v_s)` or a regularised
//!   Coulomb law, and [`Bristle`], a stick-slip bristle with a state of its own;
//! * [`fit_planar_sole`], [`fit_spheres`]: a planar foot's sole, or a set of spheres, fitted
//!   to the reactions of a recorded motion (the seed's pre-process), by argmin's particle
//!   swarm.
//!
//! Frames as everywhere in gaitgen: the ground frame has X to the right, Y forward, Z up; the
//! ground is the plane `z = height` ([`Ground`]). A body's state ([`BodyState`]) is its
//! rotation (ground <- body), its origin, and their velocities, all in the ground frame. A
//! contact's result ([`Contact`]) is the force on the body and the point it acts at, both in
//! the ground frame; [`Contact::wrench`] gives it as the [`Wrench`] the floating phase takes as
//! a measured load.
//!
//! Every constructor checks its parameters and returns a [`ContactError`] naming the one that
//! is out of range; the force evaluations are total: any finite state gives a finite result.

mod fit;
mod friction;
mod planar;
mod sphere;

pub use fit::{
    FeetFrame, FitError, FittedSole, FittedSpheres, FootFrame, ReactionErrors, SoleFit, SphereFit,
    Swarm, fit_feet_spheres, fit_planar_sole, fit_planar_soles, fit_spheres, reaction_errors,
    sphere_errors, total_reaction_errors, total_sphere_errors,
};
pub use friction::{Bristle, BristleState, Friction};
pub use planar::{DEFAULT_SEGMENTS, PlanarFoot, PlanarFootParams};
pub use sphere::{HuntCrossley, Sphere};

use std::fmt;

use nalgebra::{Matrix3, Vector3};

use crate::dynamics::Wrench;

/// A body's pose and velocity, all in the ground frame.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BodyState {
    /// Ground <- body.
    pub rotation: Matrix3<f64>,
    /// The body's origin.
    pub position: Vector3<f64>,
    /// The origin's velocity.
    pub velocity: Vector3<f64>,
    /// The body's angular velocity.
    pub angular_velocity: Vector3<f64>,
}

impl BodyState {
    /// A body at rest at `position`, its axes along the ground's.
    pub fn at_rest(position: Vector3<f64>) -> BodyState {
        BodyState {
            rotation: Matrix3::identity(),
            position,
            velocity: Vector3::zeros(),
            angular_velocity: Vector3::zeros(),
        }
    }

    /// A point given in the body frame, in the ground frame.
    pub fn point(&self, local: &Vector3<f64>) -> Vector3<f64> {
        self.position + self.rotation * local
    }

    /// The velocity of the body's material point that is at `point` (ground frame).
    pub fn point_velocity(&self, point: &Vector3<f64>) -> Vector3<f64> {
        self.velocity + self.angular_velocity.cross(&(point - self.position))
    }
}

/// The ground: the horizontal plane `z = height`, its normal up.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Ground {
    pub height: f64,
}

impl Default for Ground {
    fn default() -> Ground {
        Ground { height: 0.0 }
    }
}

/// What a contact model gives: the ground's force on the body and the point it acts at
/// (ground frame), with what a friction law needs of it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Contact {
    /// The whole force, normal and tangential.
    pub force: Vector3<f64>,
    pub point: Vector3<f64>,
    /// How deep the body is in the ground (m; zero without contact).
    pub penetration: f64,
    /// The normal force (N, along +Z).
    pub normal: f64,
    /// The velocity of the body's material point at `point`.
    pub slip: Vector3<f64>,
}

impl Contact {
    /// No contact.
    pub fn none() -> Contact {
        Contact {
            force: Vector3::zeros(),
            point: Vector3::zeros(),
            penetration: 0.0,
            normal: 0.0,
            slip: Vector3::zeros(),
        }
    }

    pub fn in_contact(&self) -> bool {
        self.penetration > 0.0
    }

    /// The force as a wrench about the ground origin (as the floating phase's measured loads).
    pub fn wrench(&self) -> Wrench<f64> {
        Wrench::applied(self.force, self.point, Vector3::zeros())
    }
}

/// The sum of several contacts' wrenches about the ground origin (a foot of several spheres).
pub fn total_wrench(contacts: &[Contact]) -> Wrench<f64> {
    contacts.iter().fold(Wrench::zero(), |w, c| {
        let cw = c.wrench();
        Wrench {
            force: w.force + cw.force,
            moment: w.moment + cw.moment,
        }
    })
}

/// A contact-model parameter out of its range.
#[derive(Clone, Debug, PartialEq)]
pub struct ContactError {
    /// The parameter, as the constructor names it (`radius`, `stiffness`, ...).
    pub parameter: String,
    pub value: f64,
    /// What it must be.
    pub expected: &'static str,
}

impl fmt::Display for ContactError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "contact parameter `{}` is {}; it must be {}",
            self.parameter, self.value, self.expected
        )
    }
}

impl std::error::Error for ContactError {}

/// Checks that `value` is finite and at least (or above, `strict`) `min`.
fn check(parameter: &str, value: f64, min: f64, strict: bool) -> Result<f64, ContactError> {
    let ok = value.is_finite() && if strict { value > min } else { value >= min };
    if ok {
        Ok(value)
    } else {
        Err(ContactError {
            parameter: parameter.to_string(),
            value,
            expected: match (min == 0.0, strict) {
                (true, true) => "finite and positive",
                (true, false) => "finite and not negative",
                _ => "finite and in its range",
            },
        })
    }
}

/// Checks that every component of a vector is finite.
fn check_vector(parameter: &str, v: &Vector3<f64>) -> Result<Vector3<f64>, ContactError> {
    match v.iter().find(|x| !x.is_finite()) {
        None => Ok(*v),
        Some(&x) => Err(ContactError {
            parameter: parameter.to_string(),
            value: x,
            expected: "finite",
        }),
    }
}
