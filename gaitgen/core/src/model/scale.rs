//! Rescaling a model to another body: masses with body mass, lengths with height.

use std::fmt;

use super::*;

#[derive(Clone, Debug, PartialEq)]
pub enum ScaleError {
    /// The spec has no `[body]`, so there is nothing to scale from.
    NoReferenceBody,
    /// A target or reference mass or height that is not a positive finite number.
    NotPositive { what: &'static str, value: f64 },
}

impl fmt::Display for ScaleError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            ScaleError::NoReferenceBody => write!(
                f,
                "the spec has no `[body]` with the mass and height its values describe, so it cannot be rescaled"
            ),
            ScaleError::NotPositive { what, value } => {
                write!(f, "{what} must be a positive finite number, got {value}")
            }
        }
    }
}

impl std::error::Error for ScaleError {}

fn positive(what: &'static str, value: f64) -> Result<f64, ScaleError> {
    if value.is_finite() && value > 0.0 {
        Ok(value)
    } else {
        Err(ScaleError::NotPositive { what, value })
    }
}

pub(super) fn scaled(model: &Model, mass: f64, height: f64) -> Result<Model, ScaleError> {
    let body = model.body.ok_or(ScaleError::NoReferenceBody)?;
    let km = positive("body mass", mass)? / positive("reference body mass", body.mass)?;
    let kl = positive("height", height)? / positive("reference height", body.height)?;
    let ki = km * kl * kl;
    let s = |v: Value, k: f64| match v {
        Value::Fixed(x) => Value::Fixed(x * k),
        // Runtime parameters are the caller's to set.
        p @ Value::Param(_) => p,
    };
    let s3 = |v: Value3, k: f64| v.map(|x| s(x, k));
    let mut out = model.clone();
    out.body = Some(Body { mass, height });
    for seg in &mut out.segments {
        seg.mass = s(seg.mass, km);
        seg.com = s3(seg.com, kl);
        seg.inertia = seg.inertia.map(|row| s3(row, ki));
        if let Some(j) = &mut seg.joint {
            j.origin = s3(j.origin, kl);
        }
    }
    for foot in &mut out.rollover.feet {
        match &mut foot.profile {
            AnkleProfile::Rocker { radius, centre } => {
                *radius = s(*radius, kl);
                *centre = s3(*centre, kl);
            }
            // Every coefficient is a length per power of the (dimensionless) angle.
            AnkleProfile::Polynomial { coeffs } => {
                for c in coeffs.iter_mut().flatten() {
                    *c = s(*c, kl);
                }
            }
        }
    }
    Ok(out)
}
