//! The generated code as a [`CycleModel`], for [`gaitgen::cycle::Evaluator`]: whole cycles
//! through the generated phase functions, four samples at a time with the `simd` feature.

use gaitgen::cycle::{CycleModel, Frame};
use gaitgen::nalgebra::{Matrix3, Vector3};

use crate::{DOFS, FEET, Frames, OUTPUT_VALUES, PHASES, Phase, frames, inverse_dynamics};

/// The generated model with the validated model it came from.
#[derive(Clone, Debug)]
pub struct Generated {
    model: gaitgen::Model,
    batched: bool,
}

impl Generated {
    /// Loads the shipped skeleton (see [`crate::model`]).
    pub fn new() -> Result<Generated, gaitgen::SpecErrors> {
        Ok(Generated {
            model: crate::model()?,
            batched: true,
        })
    }

    /// Whether runs of samples in one phase go four at a time through `wide::f64x4` (with the
    /// `simd` feature; on by default) or one at a time.
    pub fn with_batches(mut self, on: bool) -> Generated {
        self.batched = on;
        self
    }
}

fn array(x: &[f64]) -> [f64; DOFS] {
    let mut a = [0.0; DOFS];
    for (slot, v) in a.iter_mut().zip(x) {
        *slot = *v;
    }
    a
}

fn phase(index: usize) -> Option<Phase> {
    (index < PHASES).then(|| Phase::ALL[index])
}

fn frame(f: &crate::Frame<f64>) -> Frame {
    let v = |a: [f64; 3]| Vector3::new(a[0], a[1], a[2]);
    let r = f.rotation;
    Frame {
        position: v(f.position),
        rotation: Matrix3::new(
            r[0][0], r[0][1], r[0][2], r[1][0], r[1][1], r[1][2], r[2][0], r[2][1], r[2][2],
        ),
        velocity: v(f.velocity),
        angular_velocity: v(f.angular_velocity),
    }
}

impl CycleModel for Generated {
    fn model(&self) -> &gaitgen::Model {
        &self.model
    }

    fn loads(
        &mut self,
        phase_index: usize,
        q: &[f64],
        qd: &[f64],
        qdd: &[f64],
        sta: f64,
        out: &mut [f64],
    ) {
        let Some(p) = phase(phase_index) else {
            out.fill(f64::NAN);
            return;
        };
        let values = inverse_dynamics(p, &array(q), &array(qd), &array(qdd), sta).values();
        for (slot, v) in out.iter_mut().zip(values) {
            *slot = v;
        }
    }

    #[cfg(feature = "simd")]
    fn loads_many(
        &mut self,
        phase_index: usize,
        count: usize,
        stride: usize,
        q: &[f64],
        qd: &[f64],
        qdd: &[f64],
        sta: &[f64],
        out: &mut [f64],
    ) {
        use wide::f64x4;
        let Some(p) = phase(phase_index) else {
            out.fill(f64::NAN);
            return;
        };
        let batched = if self.batched { count - count % 4 } else { 0 };
        let mut s = 0;
        let lanes = |x: &[f64], s: usize| -> [f64x4; DOFS] {
            core::array::from_fn(|d| f64x4::new(core::array::from_fn(|l| x[(s + l) * stride + d])))
        };
        while s < batched {
            let sta4 = f64x4::new(core::array::from_fn(|l| sta[s + l]));
            let v = inverse_dynamics(p, &lanes(q, s), &lanes(qd, s), &lanes(qdd, s), sta4).values();
            for (k, x) in v.iter().enumerate() {
                for (l, lane) in x.to_array().into_iter().enumerate() {
                    out[(s + l) * OUTPUT_VALUES + k] = lane;
                }
            }
            s += 4;
        }
        for s in s..count {
            let r = s * stride..s * stride + DOFS;
            self.loads(
                phase_index,
                &q[r.clone()],
                &qd[r.clone()],
                &qdd[r],
                sta[s],
                &mut out[s * OUTPUT_VALUES..(s + 1) * OUTPUT_VALUES],
            );
        }
    }

    fn frames(&mut self, phase_index: usize, q: &[f64], qd: &[f64], out: &mut [Frame]) {
        let Some(p) = phase(phase_index) else {
            out.fill(Frame {
                position: Vector3::repeat(f64::NAN),
                ..Frame::REST
            });
            return;
        };
        let f: Frames<f64> = frames(p, &array(q), &array(qd));
        let all = core::iter::once(&f.root)
            .chain(f.feet.iter())
            .take(1 + FEET);
        for (slot, x) in out.iter_mut().zip(all) {
            *slot = frame(x);
        }
    }
}
