//! The generated code as a [`CycleModel`], for [`gaitgen::cycle::Evaluator`]: whole cycles
//! through the generated phase functions, four samples at a time with the `simd` feature.

use gaitgen::cycle::{CycleGradient, CycleModel, Frame};
use gaitgen::nalgebra::{Matrix3, Vector3};

use crate::{
    DOFS, FEET, FRAME_VALUES, Frames, OUTPUT_VALUES, PHASES, Phase, frames, frames_vjp,
    inverse_dynamics, inverse_dynamics_vjp,
};

/// The generated model with the validated model it came from.
#[derive(Clone, Debug)]
pub struct Generated {
    model: gaitgen::Model,
    lanes: usize,
}

impl Generated {
    /// Loads the shipped skeleton (see [`crate::model`]).
    pub fn new() -> Result<Generated, gaitgen::SpecErrors> {
        Ok(Generated {
            model: crate::model()?,
            lanes: 4,
        })
    }

    /// How many samples of one phase go through one call of a phase function: 4 (`f64x4`, the
    /// default; any number from 4 up) or 1. Without the `simd` feature, always 1. The
    /// vector-Jacobian products of the loads go four samples per call with `simd` whatever
    /// this says (a lone sample in a call of its own). (Eight lanes,
    /// `wide::f64x8`, ran no faster here and doubled the build time of this crate; the
    /// generated functions take `f64x8` directly for who wants them.)
    pub fn with_lanes(mut self, lanes: usize) -> Generated {
        self.lanes = lanes;
        self
    }
}

/// The first `N` values of `x` (zeros past its end).
fn array<const N: usize>(x: &[f64]) -> [f64; N] {
    let mut a = [0.0; N];
    for (slot, v) in a.iter_mut().zip(x) {
        *slot = *v;
    }
    a
}

/// A dispatcher's result as an `Option`: the dispatchers of the optional functions (`frames`,
/// `frames_vjp`, `inverse_dynamics_vjp`) return one when some phase's `generate` list leaves
/// the function out (`None` for that phase), the plain value otherwise; this adapter takes
/// either, so editing the lists in `skeleton.toml` needs no edit here.
trait MaybeGenerated<T> {
    fn generated(self) -> Option<T>;
}

impl<T> MaybeGenerated<T> for Option<T> {
    fn generated(self) -> Option<T> {
        self
    }
}

impl<S> MaybeGenerated<Frames<S>> for Frames<S> {
    fn generated(self) -> Option<Frames<S>> {
        Some(self)
    }
}

impl<S> MaybeGenerated<crate::FrameCotangents<S>> for crate::FrameCotangents<S> {
    fn generated(self) -> Option<crate::FrameCotangents<S>> {
        Some(self)
    }
}

impl<S> MaybeGenerated<crate::Cotangents<S>> for crate::Cotangents<S> {
    fn generated(self) -> Option<crate::Cotangents<S>> {
        Some(self)
    }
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
        let Some(p) = phase(phase_index) else {
            out.fill(f64::NAN);
            return;
        };
        let mut s = 0;
        // Four samples per call while four remain.
        while self.lanes >= 4 && s + 4 <= count {
            let lanes = |x: &[f64]| gather(x, stride, |l| s + l);
            let [sta] = gather(sta, 1, |l| s + l);
            let o = inverse_dynamics(p, &lanes(q), &lanes(qd), &lanes(qdd), sta);
            let rows = &mut out[s * OUTPUT_VALUES..(s + 4) * OUTPUT_VALUES];
            o.for_each_value(|k, x| {
                for (l, lane) in x.to_array().into_iter().enumerate() {
                    rows[l * OUTPUT_VALUES + k] = lane;
                }
            });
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
        // An unknown phase, or one without generated frames (the floating phase, which no
        // cycle runs through): NaN, as for any value the adapter cannot give.
        let f: Option<Frames<f64>> =
            phase(phase_index).and_then(|p| frames(p, &array(q), &array(qd)).generated());
        let Some(f) = f else {
            out.fill(Frame {
                position: Vector3::repeat(f64::NAN),
                ..Frame::REST
            });
            return;
        };
        let all = core::iter::once(&f.root)
            .chain(f.feet.iter())
            .take(1 + FEET);
        for (slot, x) in out.iter_mut().zip(all) {
            *slot = frame(x);
        }
    }
}

/// Four lanes of `N` values each: value `k` of lane `l` is `x[sample(l) * stride + k]`.
#[cfg(feature = "simd")]
fn gather<const N: usize>(
    x: &[f64],
    stride: usize,
    sample: impl Fn(usize) -> usize,
) -> [wide::f64x4; N] {
    core::array::from_fn(|k| wide::f64x4::new(core::array::from_fn(|l| x[sample(l) * stride + k])))
}

/// The loads' vector-Jacobian products of `count` samples (1 to 4) of phase `p` in one call of
/// four lanes: sample `s` reads `state[k][s * stride..][..DOFS]`, `sta[s]` and
/// `bar[s * OUTPUT_VALUES..][..OUTPUT_VALUES]`, and its cotangents go to
/// `out[k][s * stride..][..DOFS]`. Spare lanes repeat the last sample and are not written
/// (lanes equal the f64 code to the bit, so grouping changes no result).
#[cfg(feature = "simd")]
fn loads_vjp_x4(
    p: Phase,
    count: usize,
    stride: usize,
    state: [&[f64]; 3],
    sta: &[f64],
    bar: &[f64],
    out: [&mut [f64]; 3],
) {
    let at = |l: usize| l.min(count - 1);
    let lanes = |x: &[f64]| gather(x, stride, at);
    let bar = gather(bar, OUTPUT_VALUES, at);
    let [sta] = gather(sta, 1, at);
    let [q, qd, qdd] = state;
    let c = inverse_dynamics_vjp(p, &lanes(q), &lanes(qd), &lanes(qdd), sta, &bar).generated();
    let Some(c) = c else {
        // A phase without a generated product (its `generate` list): NaN.
        for out in out {
            for l in 0..count {
                out[l * stride..l * stride + DOFS].fill(f64::NAN);
            }
        }
        return;
    };
    for (out, values) in out.into_iter().zip([&c.q, &c.qd, &c.qdd]) {
        for (d, v) in values.iter().enumerate() {
            for (l, lane) in v.to_array().into_iter().take(count).enumerate() {
                out[l * stride + d] = lane;
            }
        }
    }
}

fn write(out: &mut [f64], values: Option<&[f64; DOFS]>) {
    match values {
        Some(v) => {
            for (slot, x) in out.iter_mut().zip(v) {
                *slot = *x;
            }
        }
        None => out.fill(f64::NAN),
    }
}

impl CycleGradient for Generated {
    fn loads_vjp(
        &mut self,
        phase_index: usize,
        q: &[f64],
        qd: &[f64],
        qdd: &[f64],
        sta: f64,
        bar: &[f64],
        q_bar: &mut [f64],
        qd_bar: &mut [f64],
        qdd_bar: &mut [f64],
    ) {
        // With lanes, one sample in a four-lane call: the f64 instantiation of the (large)
        // products is then not compiled at all, which keeps this crate's build short.
        #[cfg(feature = "simd")]
        let c = phase(phase_index).map(|p| {
            let (q, qd, qdd): ([f64; DOFS], [f64; DOFS], [f64; DOFS]) =
                (array(q), array(qd), array(qdd));
            let bar: [f64; OUTPUT_VALUES] = array(bar);
            let mut c = crate::Cotangents {
                q: [0.0; DOFS],
                qd: [0.0; DOFS],
                qdd: [0.0; DOFS],
            };
            loads_vjp_x4(
                p,
                1,
                DOFS,
                [&q, &qd, &qdd],
                &[sta],
                &bar,
                [&mut c.q, &mut c.qd, &mut c.qdd],
            );
            c
        });
        #[cfg(not(feature = "simd"))]
        let c = phase(phase_index).and_then(|p| {
            let bar: [f64; OUTPUT_VALUES] = array(bar);
            inverse_dynamics_vjp(p, &array(q), &array(qd), &array(qdd), sta, &bar).generated()
        });
        write(q_bar, c.as_ref().map(|c| &c.q));
        write(qd_bar, c.as_ref().map(|c| &c.qd));
        write(qdd_bar, c.as_ref().map(|c| &c.qdd));
    }

    #[cfg(feature = "simd")]
    fn loads_vjp_many(
        &mut self,
        phase_index: usize,
        count: usize,
        stride: usize,
        q: &[f64],
        qd: &[f64],
        qdd: &[f64],
        sta: &[f64],
        bar: &[f64],
        q_bar: &mut [f64],
        qd_bar: &mut [f64],
        qdd_bar: &mut [f64],
    ) {
        let Some(p) = phase(phase_index) else {
            for x in [q_bar, qd_bar, qdd_bar] {
                x.fill(f64::NAN);
            }
            return;
        };
        let n = DOFS;
        for first in (0..count).step_by(4) {
            let taken = (count - first).min(4);
            let r = first * stride..(first + taken - 1) * stride + n;
            let b = first * OUTPUT_VALUES..(first + taken) * OUTPUT_VALUES;
            loads_vjp_x4(
                p,
                taken,
                stride,
                [&q[r.clone()], &qd[r.clone()], &qdd[r.clone()]],
                &sta[first..first + taken],
                &bar[b],
                [
                    &mut q_bar[r.clone()],
                    &mut qd_bar[r.clone()],
                    &mut qdd_bar[r],
                ],
            );
        }
    }

    fn frames_vjp(
        &mut self,
        phase_index: usize,
        q: &[f64],
        qd: &[f64],
        bar: &[f64],
        q_bar: &mut [f64],
        qd_bar: &mut [f64],
    ) {
        let c = phase(phase_index).and_then(|p| {
            let bar: [f64; FRAME_VALUES] = array(bar);
            frames_vjp(p, &array(q), &array(qd), &bar).generated()
        });
        write(q_bar, c.as_ref().map(|c| &c.q));
        write(qd_bar, c.as_ref().map(|c| &c.qd));
    }
}
