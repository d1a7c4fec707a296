//! The generated code as a [`CycleModel`], for [`gaitgen::cycle::Evaluator`]: whole cycles
//! through the generated phase functions, four samples at a time with the `simd` feature.

use gaitgen::cycle::{CycleGradient, CycleModel, Frame};
use gaitgen::nalgebra::{Matrix3, Vector3};

use crate::{
    DOFS, FEET, FRAME_VALUES, Frames, JOINTS, OUTPUT_VALUES, Output, PHASES, Phase, Scalar, frames,
    frames_vjp, inverse_dynamics, inverse_dynamics_vjp,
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

/// The loads of many samples split by kind, one row-major array each (as the Python package
/// returns them), in the order of the output columns: sample `s` is row `s` of every array.
/// Values per row: `tau` [`DOFS`], `joint_force` and `joint_moment` 3 [`JOINTS`],
/// `ground_force` and `ground_moment` 3 [`FEET`], `cop` 2 [`FEET`], `free_moment` [`FEET`].
#[derive(Debug)]
pub struct LoadRows<'a> {
    pub tau: &'a mut [f64],
    pub joint_force: &'a mut [f64],
    pub joint_moment: &'a mut [f64],
    pub ground_force: &'a mut [f64],
    pub ground_moment: &'a mut [f64],
    pub cop: &'a mut [f64],
    pub free_moment: &'a mut [f64],
}

impl<'a> LoadRows<'a> {
    /// The values per row of each array, in the order of the fields.
    pub const WIDTHS: [usize; 7] = [
        DOFS,
        3 * JOINTS,
        3 * JOINTS,
        3 * FEET,
        3 * FEET,
        2 * FEET,
        FEET,
    ];

    /// The arrays in the order of the fields (and of the output columns).
    pub fn new(
        [
            tau,
            joint_force,
            joint_moment,
            ground_force,
            ground_moment,
            cop,
            free_moment,
        ]: [&'a mut [f64]; 7],
    ) -> LoadRows<'a> {
        LoadRows {
            tau,
            joint_force,
            joint_moment,
            ground_force,
            ground_moment,
            cop,
            free_moment,
        }
    }

    /// Rows `rows` of every array.
    pub fn rows(&mut self, rows: core::ops::Range<usize>) -> LoadRows<'_> {
        let mut widths = Self::WIDTHS.into_iter();
        LoadRows::new(self.arrays().map(|a| {
            let w = widths.next().unwrap_or(0);
            &mut a[rows.start * w..rows.end * w]
        }))
    }

    /// The arrays in the order of the fields.
    pub fn arrays(&mut self) -> [&mut [f64]; 7] {
        [
            &mut *self.tau,
            &mut *self.joint_force,
            &mut *self.joint_moment,
            &mut *self.ground_force,
            &mut *self.ground_moment,
            &mut *self.cop,
            &mut *self.free_moment,
        ]
    }

    /// Writes the outputs of `L` samples (one [`Output`] of `L` lanes, `lane` giving them)
    /// into rows `first..first + L`. Returns, per lane, the OR (`or`, on the bits) of `x * 0`
    /// over every output `x`: a signed zero exactly when `x` is finite, NaN otherwise.
    #[inline(always)]
    fn put<S: Scalar, const L: usize>(
        &mut self,
        first: usize,
        o: &Output<S>,
        lane: impl Fn(S) -> [f64; L],
        or: impl Fn(S, S) -> S,
    ) -> S {
        let zero = S::from_f64(0.0);
        let mut finite = zero;
        let mut f = |out: &mut [f64], values: &[S]| {
            put(out, values.len(), 0, first, values, &lane);
            for &x in values {
                finite = or(finite, x * zero);
            }
        };
        f(self.tau, &o.tau);
        f(self.joint_force, o.joint_force.as_flattened());
        f(self.joint_moment, o.joint_moment.as_flattened());
        f(self.ground_force, o.ground_force.as_flattened());
        f(self.ground_moment, o.ground_moment.as_flattened());
        f(self.cop, o.cop.as_flattened());
        f(self.free_moment, &o.free_moment);
        finite
    }
}

/// Writes `values`, `L` samples of outputs (`lane` gives them), as columns `offset..` of rows
/// `first..first + L` of `out` (`width` values per row): the values of one sample are stored
/// one by one.
#[inline(always)]
fn put<S: Scalar, const L: usize>(
    out: &mut [f64],
    width: usize,
    offset: usize,
    first: usize,
    values: &[S],
    lane: &impl Fn(S) -> [f64; L],
) {
    let rows = &mut out[first * width..(first + L) * width];
    for (k, &x) in values.iter().enumerate() {
        for (l, v) in lane(x).into_iter().enumerate() {
            rows[l * width + offset + k] = v;
        }
    }
}

/// Writes the outputs of `L` samples into rows `first..first + L` of `out`, [`OUTPUT_VALUES`]
/// per row in the order of [`Output::values`].
#[cfg(feature = "simd")]
#[inline(always)]
fn put_rows<S: Scalar, const L: usize>(
    out: &mut [f64],
    first: usize,
    o: &Output<S>,
    lane: impl Fn(S) -> [f64; L],
) {
    let mut offset = 0;
    let mut f = |values: &[S]| {
        put(out, OUTPUT_VALUES, offset, first, values, &lane);
        offset += values.len();
    };
    f(&o.tau);
    f(o.joint_force.as_flattened());
    f(o.joint_moment.as_flattened());
    f(o.ground_force.as_flattened());
    f(o.ground_moment.as_flattened());
    f(o.cop.as_flattened());
    f(&o.free_moment);
}

impl Generated {
    /// [`CycleModel::loads_many`] with the outputs written straight into the arrays of `out`
    /// (rows `0..count` of each), with no row of all outputs in between: the same phase
    /// functions, four samples per call, and the same values to the bit. Returns whether
    /// every output is finite, checked on the values as they are written.
    #[allow(clippy::too_many_arguments)]
    pub fn loads_many_into(
        &mut self,
        phase_index: usize,
        count: usize,
        stride: usize,
        q: &[f64],
        qd: &[f64],
        qdd: &[f64],
        sta: &[f64],
        out: &mut LoadRows<'_>,
    ) -> bool {
        let Some(p) = phase(phase_index) else {
            for a in out.arrays() {
                a.fill(f64::NAN);
            }
            return count == 0;
        };
        // The OR of the bits of `x * 0` over the outputs `x`: zero but for the sign bits
        // where every `x` is finite (a signed zero), a NaN's exponent bits otherwise.
        const MAGNITUDE: u64 = !(1 << 63);
        let mut finite = true;
        #[cfg_attr(not(feature = "simd"), allow(unused_mut))]
        let mut s = 0;
        // Four samples per call while four remain.
        #[cfg(feature = "simd")]
        while self.lanes >= 4 && s + 4 <= count {
            use wide::{f64x4, u64x4};
            let lanes = |x: &[f64]| gather(x, stride, |l| s + l);
            let [sta] = gather(sta, 1, |l| s + l);
            let o = inverse_dynamics(p, &lanes(q), &lanes(qd), &lanes(qdd), sta);
            let bits = out.put(s, &o, f64x4::to_array, |a, b| a | b);
            finite &= (bits.to_bits() & u64x4::splat(MAGNITUDE)) == u64x4::ZERO;
            s += 4;
        }
        for (s, &sta) in sta.iter().enumerate().take(count).skip(s) {
            let r = s * stride..s * stride + DOFS;
            let o = inverse_dynamics(
                p,
                &array(&q[r.clone()]),
                &array(&qd[r.clone()]),
                &array(&qdd[r]),
                sta,
            );
            let or = |a: f64, b: f64| f64::from_bits(a.to_bits() | b.to_bits());
            finite &= out.put(s, &o, |x| [x], or).to_bits() & MAGNITUDE == 0;
        }
        finite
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
            put_rows(out, s, &o, wide::f64x4::to_array);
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

#[cfg(test)]
mod tests {
    use super::*;

    /// `count` states of `DOFS` values each, of magnitude up to `scale`.
    fn states(count: usize, scale: f64) -> Vec<f64> {
        (0..count * DOFS)
            .map(|i| scale * (0.37 + 1e-3 * i as f64).sin())
            .collect()
    }

    #[test]
    fn loads_many_into_writes_what_loads_many_writes_to_the_bit() {
        for lanes in [4, 1] {
            let mut g = Generated::new()
                .unwrap_or_else(|e| panic!("{e}"))
                .with_lanes(lanes);
            for phase in 0..PHASES {
                // Runs that end on a whole group of four lanes and runs that do not.
                for count in [0, 1, 3, 4, 5, 8, 11] {
                    let (q, qd, qdd) =
                        (states(count, 0.6), states(count, 3.0), states(count, 20.0));
                    let sta: Vec<f64> = (0..count).map(|s| s as f64 / 11.0).collect();
                    let mut rows = vec![0.0; count * OUTPUT_VALUES];
                    g.loads_many(phase, count, DOFS, &q, &qd, &qdd, &sta, &mut rows);
                    let mut arrays = LoadRows::WIDTHS.map(|w| vec![f64::NAN; count * w]);
                    let [a, b, c, d, e, f, h] = &mut arrays;
                    let mut out = LoadRows::new([a, b, c, d, e, f, h].map(|x| x.as_mut_slice()));
                    let finite =
                        g.loads_many_into(phase, count, DOFS, &q, &qd, &qdd, &sta, &mut out);
                    assert!(finite, "phase {phase}, {count} states");
                    for s in 0..count {
                        let split: Vec<u64> = arrays
                            .iter()
                            .zip(LoadRows::WIDTHS)
                            .flat_map(|(a, w)| a[s * w..(s + 1) * w].iter().map(|x| x.to_bits()))
                            .collect();
                        let row: Vec<u64> = rows[s * OUTPUT_VALUES..(s + 1) * OUTPUT_VALUES]
                            .iter()
                            .map(|x| x.to_bits())
                            .collect();
                        assert_eq!(
                            split, row,
                            "phase {phase}, state {s} of {count}, {lanes} lanes"
                        );
                    }
                }
            }
        }
    }

    #[test]
    fn loads_many_into_tells_of_outputs_that_are_not_finite() {
        let mut g = Generated::new().unwrap_or_else(|e| panic!("{e}"));
        let phase = Phase::RightSingleStance as usize;
        // A state of NaNs in a group of four, and after the groups.
        for (count, bad) in [(8, 6), (5, 4)] {
            let (mut q, qd, qdd) = (states(count, 0.6), states(count, 3.0), states(count, 20.0));
            let sta = vec![0.0; count];
            let mut arrays = LoadRows::WIDTHS.map(|w| vec![0.0; count * w]);
            let mut run = |q: &[f64]| {
                let [a, b, c, d, e, f, h] = &mut arrays;
                let mut out = LoadRows::new([a, b, c, d, e, f, h].map(|x| x.as_mut_slice()));
                g.loads_many_into(phase, count, DOFS, q, &qd, &qdd, &sta, &mut out)
            };
            assert!(run(&q));
            q[bad * DOFS..(bad + 1) * DOFS].fill(f64::NAN);
            assert!(!run(&q));
            assert!(
                arrays[0][bad * DOFS..(bad + 1) * DOFS]
                    .iter()
                    .any(|x| x.is_nan())
            );
        }
    }
}
