//! Tangential contact forces: stateless laws of the slip velocity ([`Friction`]) and a
//! stick-slip bristle with a state ([`Bristle`]).

use nalgebra::Vector3;

use super::{Contact, ContactError, check};

/// A friction law: the tangential force from the normal force and the slip velocity (the
/// tangential velocity of the body's material point at the contact), against the slip.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Friction {
    /// No tangential force.
    Frictionless,
    /// The seed's equation 18: `|f_t| = mu_f atan(|v_t| / v_s) f_n` (so at most
    /// `mu_f pi/2 f_n`); `v_s` (m/s) sets how fast it rises from zero slip.
    Arctangent { mu_f: f64, v_s: f64 },
    /// Coulomb's law made continuous: `|f_t| = mu f_n min(1, |v_t| / v_s)`.
    Coulomb { mu: f64, v_s: f64 },
}

impl Friction {
    /// The seed's law with its Table 2 values: `mu_f` 0.34, `v_s` 0.034 m/s.
    pub fn seed() -> Friction {
        Friction::Arctangent {
            mu_f: 0.34,
            v_s: 0.034,
        }
    }

    /// [`Friction::Arctangent`], checked: `mu_f` not negative, `v_s` positive, both finite.
    pub fn arctangent(mu_f: f64, v_s: f64) -> Result<Friction, ContactError> {
        Ok(Friction::Arctangent {
            mu_f: check("mu_f", mu_f, 0.0, false)?,
            v_s: check("v_s", v_s, 0.0, true)?,
        })
    }

    /// [`Friction::Coulomb`], checked: `mu` not negative, `v_s` positive, both finite.
    pub fn coulomb(mu: f64, v_s: f64) -> Result<Friction, ContactError> {
        Ok(Friction::Coulomb {
            mu: check("mu", mu, 0.0, false)?,
            v_s: check("v_s", v_s, 0.0, true)?,
        })
    }

    /// The tangential force for a normal force `normal` (N, not negative) and a slip velocity
    /// `slip` (its vertical component is ignored).
    pub fn force(&self, normal: f64, slip: &Vector3<f64>) -> Vector3<f64> {
        let tangential = Vector3::new(slip.x, slip.y, 0.0);
        let speed = tangential.norm();
        if normal <= 0.0 || speed == 0.0 || !speed.is_finite() {
            return Vector3::zeros();
        }
        let coefficient = match *self {
            Friction::Frictionless => 0.0,
            Friction::Arctangent { mu_f, v_s } => mu_f * (speed / v_s).atan(),
            Friction::Coulomb { mu, v_s } => mu * (speed / v_s).min(1.0),
        };
        tangential * (-coefficient * normal / speed)
    }
}

/// A stick-slip bristle (after Gonthier et al. 2004 and Dopico et al. 2011, the seed's
/// reference 21): while the contact sticks, a tangential spring-damper holds the contact
/// point to an anchor on the ground; when the spring would pull harder than `mu` times the
/// normal force, the force is that limit and the anchor slides along. At rest under a
/// horizontal load below the limit the body does not creep, which a law of the slip velocity
/// alone cannot give.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Bristle {
    /// N/m.
    pub stiffness: f64,
    /// N s/m.
    pub damping: f64,
    pub mu: f64,
}

/// Where a [`Bristle`] is anchored: `None` out of contact.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct BristleState {
    pub anchor: Option<Vector3<f64>>,
}

impl Bristle {
    /// Checked: stiffness positive, damping and `mu` not negative, all finite.
    pub fn new(stiffness: f64, damping: f64, mu: f64) -> Result<Bristle, ContactError> {
        Ok(Bristle {
            stiffness: check("stiffness", stiffness, 0.0, true)?,
            damping: check("damping", damping, 0.0, false)?,
            mu: check("mu", mu, 0.0, false)?,
        })
    }

    /// The bristle's tangential force on a contact (for its point, slip velocity and normal
    /// force); the state is not changed, so that an integrator may evaluate a step's stages
    /// from the same state. Without an anchor (the first instant of contact) the anchor is
    /// the contact point itself.
    pub fn force(&self, state: &BristleState, contact: &Contact) -> Vector3<f64> {
        if !contact.in_contact() || contact.normal <= 0.0 {
            return Vector3::zeros();
        }
        let anchor = state.anchor.unwrap_or(contact.point);
        let stretch = tangential(contact.point - anchor);
        let f = -(stretch * self.stiffness + tangential(contact.slip) * self.damping);
        let limit = self.mu * contact.normal;
        let norm = f.norm();
        if norm > limit && norm > 0.0 {
            f * (limit / norm)
        } else {
            f
        }
    }

    /// The contact with the bristle's force added to its tangential force.
    pub fn apply(&self, state: &BristleState, contact: &Contact) -> Contact {
        let mut c = *contact;
        c.force += self.force(state, contact);
        c
    }

    /// After an accepted step: out of contact the anchor is released; at the start of contact
    /// it is set at the contact point; where the spring alone would exceed the limit, the
    /// anchor slides to where it equals the limit.
    pub fn update(&self, state: &mut BristleState, contact: &Contact) {
        if !contact.in_contact() {
            state.anchor = None;
            return;
        }
        let anchor = state.anchor.unwrap_or(contact.point);
        let stretch = tangential(contact.point - anchor);
        let limit = self.mu * contact.normal.max(0.0) / self.stiffness;
        let norm = stretch.norm();
        state.anchor = Some(if norm > limit {
            contact.point - stretch * (limit / norm)
        } else {
            anchor
        });
    }
}

fn tangential(v: Vector3<f64>) -> Vector3<f64> {
    Vector3::new(v.x, v.y, 0.0)
}
