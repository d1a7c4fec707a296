//! The evaluation of a whole cycle: samples, the phase of each, the loads from a model's phase
//! functions, and the kinematic consistency residuals an optimiser constrains.
//!
//! The trajectories are evaluated for all samples at once as a product of a fixed basis (the
//! cosines and sines of every harmonic at every sample, computed once per sample grid) with the
//! coefficients (scaled for the derivatives, signed and shifted for the mirrored side): no trig
//! call per sample and, after [`Evaluator::new`], no heap allocation at all.
//!
//! Residuals, at each heel strike (the stance foot changes): the anatomical root's frame computed
//! from the old stance foot and from the new one. With both feet on the ground the two ground
//! frames differ by a horizontal translation, the step; so the root positions differ by the step
//! (its vertical part is a residual), and orientations, velocities and angular velocities agree.
//! Along the cycle: the height above the ground of the foot that does not root the kinematics
//! (positive in swing, zero in double stance when consistent).

use nalgebra::{Matrix3, Vector3};

use super::events::CyclePhase;
use super::mirror::Mirror;
use super::motion::Motion;
use crate::dynamics::rollover::Profile;
use crate::dynamics::{Numbers, Reference};
use crate::model::Model;
use crate::table::{output_count, output_values_into};

/// Columns of trajectories evaluated together (one 4-lane register each)...
const BLOCK: usize = 4;
/// ...for this many samples at once: 12 independent sums in registers, each coefficient load
/// serving four samples.
const SAMPLES_TOGETHER: usize = 4;

/// Columns `cols..cols + BLOCK` of each row of a `width`-wide matrix.
fn block_rows(m: &[f64], width: usize, cols: usize) -> impl Iterator<Item = &[f64]> {
    m.chunks_exact(width).map(move |r| &r[cols..cols + BLOCK])
}

/// `a * b + c`: fused (one rounding) where the target has FMA instructions, a product and a
/// sum where it has not (a library `fma` call per term would cost more than it saves).
#[inline(always)]
fn multiply_add(a: f64, b: f64, c: f64) -> f64 {
    #[cfg(target_feature = "fma")]
    {
        a.mul_add(b, c)
    }
    #[cfg(not(target_feature = "fma"))]
    {
        a * b + c
    }
}

/// A segment frame in the ground frame of a phase.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Frame {
    /// The segment origin.
    pub position: Vector3<f64>,
    /// Ground <- segment.
    pub rotation: Matrix3<f64>,
    pub velocity: Vector3<f64>,
    pub angular_velocity: Vector3<f64>,
}

impl Frame {
    pub const REST: Frame = Frame {
        position: Vector3::new(0.0, 0.0, 0.0),
        rotation: Matrix3::new(1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0),
        velocity: Vector3::new(0.0, 0.0, 0.0),
        angular_velocity: Vector3::new(0.0, 0.0, 0.0),
    };
}

/// A model the cycle evaluator can run: the interpreted [`Reference`], or generated code
/// through an adapter (`generated_model::Generated`).
pub trait CycleModel {
    fn model(&self) -> &Model;

    /// The loads of one sample of `phase` in the order of [`crate::table::output_columns`]
    /// (`out.len()` = [`output_count`]).
    fn loads(
        &mut self,
        phase: usize,
        q: &[f64],
        qd: &[f64],
        qdd: &[f64],
        sta: f64,
        out: &mut [f64],
    );

    /// The loads of `count` samples of one phase: sample `s` reads `q[s * stride..][..DOFs]`
    /// (likewise `qd`, `qdd`) and `sta[s]`, and writes `out[s * outputs..][..outputs]`. Batched
    /// implementations evaluate several samples at once.
    #[allow(clippy::too_many_arguments)]
    fn loads_many(
        &mut self,
        phase: usize,
        count: usize,
        stride: usize,
        q: &[f64],
        qd: &[f64],
        qdd: &[f64],
        sta: &[f64],
        out: &mut [f64],
    ) {
        let n = self.model().dofs.len();
        let m = output_count(self.model());
        for s in 0..count {
            let r = s * stride..s * stride + n;
            self.loads(
                phase,
                &q[r.clone()],
                &qd[r.clone()],
                &qdd[r],
                sta[s],
                &mut out[s * m..(s + 1) * m],
            );
        }
    }

    /// The frames of the anatomical root (`out[0]`) and of every rollover foot (`out[1 + f]`)
    /// in `phase`, from `q` and `qd`.
    fn frames(&mut self, phase: usize, q: &[f64], qd: &[f64], out: &mut [Frame]);
}

impl CycleModel for Reference {
    fn model(&self) -> &Model {
        Reference::model(self)
    }

    fn loads(
        &mut self,
        phase: usize,
        q: &[f64],
        qd: &[f64],
        qdd: &[f64],
        sta: f64,
        out: &mut [f64],
    ) {
        let input = crate::dynamics::Input {
            q,
            qd,
            qdd,
            sta,
            external: None,
        };
        if self.solve(phase, &input).is_err() {
            out.fill(f64::NAN);
            return;
        }
        output_values_into(Reference::model(self), self.output(), out);
    }

    fn frames(&mut self, phase: usize, q: &[f64], qd: &[f64], out: &mut [Frame]) {
        if self.kinematics(phase, q, qd).is_err() {
            out.fill(Frame {
                position: Vector3::repeat(f64::NAN),
                ..Frame::REST
            });
            return;
        }
        let (model, ws) = (Reference::model(self), self.workspace());
        let frame = |b: usize| {
            let m = &ws.motion[b];
            Frame {
                position: m.position,
                rotation: m.rotation,
                velocity: m.rotation * m.v,
                angular_velocity: m.rotation * m.w,
            }
        };
        let segments =
            std::iter::once(model.root()).chain(model.rollover.feet.iter().map(|f| f.segment));
        for (slot, b) in out.iter_mut().zip(segments) {
            *slot = frame(b);
        }
    }
}

/// The consistency of the kinematics at one heel strike.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Transition {
    /// Seconds into the cycle, and the fraction.
    pub time: f64,
    pub fraction: f64,
    /// The model's phases before and after.
    pub from: usize,
    pub to: usize,
    /// Root position from the old stance foot minus from the new: the step from the old ground
    /// frame to the new (x: step width, y: step length; z should be 0).
    pub step: [f64; 3],
    /// The skew part of `R_old^T R_new` for the root, as a vector (sine of the angle between the
    /// two orientations times the axis, in the root frame); zero when consistent.
    pub orientation: [f64; 3],
    /// Root velocity and angular velocity, old minus new; zero when consistent.
    pub velocity: [f64; 3],
    pub angular_velocity: [f64; 3],
}

impl Transition {
    /// The largest of the residuals that should vanish: |step z| (m), |orientation| (rad),
    /// |velocity| (m/s) and |angular velocity| (rad/s), each as a norm.
    pub fn norms(&self) -> [f64; 4] {
        let n = |v: &[f64; 3]| (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt();
        [
            self.step[2].abs(),
            n(&self.orientation),
            n(&self.velocity),
            n(&self.angular_velocity),
        ]
    }
}

/// The state and loads of every sample of one cycle, and its residuals.
#[derive(Clone, Debug)]
pub struct Evaluator {
    pub(super) samples: usize,
    pub(super) n: usize,
    pub(super) outputs: usize,
    /// Harmonics the basis holds.
    pub(super) order: usize,
    /// Per sample: `[1, cos(k theta), sin(k theta) for k = 1..=order]`, theta = 2 pi i/samples.
    pub(super) basis: Vec<f64>,
    /// Per coefficient row `j` (as in the basis), per track (DOFs, then the two ground
    /// angles): q, qd and qdd coefficients.
    pub(super) coef: [Vec<f64>; 3],
    pub(super) width: usize,
    /// The period of the last cycle run (s).
    pub period: f64,
    /// Per sample.
    pub time: Vec<f64>,
    pub part: Vec<CyclePhase>,
    pub phase: Vec<usize>,
    pub sta: Vec<f64>,
    /// Per sample, `width` values (DOFs, then the right and left ground angle).
    pub(super) q: Vec<f64>,
    pub(super) qd: Vec<f64>,
    pub(super) qdd: Vec<f64>,
    /// Per sample, `outputs` values in the order of [`crate::table::output_columns`].
    pub loads: Vec<f64>,
    /// Per sample: the height of the foot that does not root the kinematics.
    pub clearance: Vec<f64>,
    /// Per sample: the anatomical root's frame (in the ground frame of the sample's stance foot).
    pub root: Vec<Frame>,
    /// Right heel strike (at 0 = the period) and left heel strike.
    pub transitions: [Transition; 2],
    /// Per heel strike: the frames (root, then every foot) before (`[0]`) and after (`[1]`)
    /// it, each in its own phase, as the transitions compare them.
    pub strike_frames: [[Vec<Frame>; 2]; 2],
    /// Per side (right, left): the lowest and highest ground angle of its foot while it roots
    /// the kinematics (the part of the sole the clearance is measured on; `[inf, -inf]` for a
    /// side that never roots), and the samples where they are.
    pub rolling_range: [[f64; 2]; 2],
    pub rolling_samples: [[Option<usize>; 2]; 2],
    profiles: Vec<Profile<f64>>,
    frames: Vec<Frame>,
    frames_new: Vec<Frame>,
    pub(super) scratch: [Vec<f64>; 3],
    /// For [`Evaluator::pullback`]: per sample, the state cotangents (`width` values each),
    /// and per basis row, their basis-weighted sums.
    pub(super) scratch_bar: [Vec<f64>; 3],
    pub(super) basis_sums: [Vec<f64>; 3],
    residuals: bool,
    mirror: Option<Mirror>,
}

impl Evaluator {
    /// An evaluator of `samples` evenly spaced samples (from right heel strike, the last one
    /// before the next) for trajectories of up to `order` harmonics (more grow it on use).
    pub fn new(model: &Model, samples: usize, order: usize) -> Evaluator {
        let n = model.dofs.len();
        // DOFs, two ground angles, padding to whole blocks.
        let width = (n + 2).div_ceil(BLOCK) * BLOCK;
        let numbers = Numbers::new(model, |v| v.nominal(model));
        let mut e = Evaluator {
            samples,
            n,
            outputs: output_count(model),
            order: 0,
            basis: Vec::new(),
            coef: [Vec::new(), Vec::new(), Vec::new()],
            width,
            period: 0.0,
            time: vec![0.0; samples],
            part: vec![CyclePhase::RightDoubleStance; samples],
            phase: vec![0; samples],
            sta: vec![0.0; samples],
            q: vec![0.0; samples * width],
            qd: vec![0.0; samples * width],
            qdd: vec![0.0; samples * width],
            loads: vec![0.0; samples * output_count(model)],
            clearance: vec![0.0; samples],
            root: vec![Frame::REST; samples],
            transitions: [Transition::default(); 2],
            strike_frames: [0, 1]
                .map(|_| [0, 1].map(|_| vec![Frame::REST; 1 + model.rollover.feet.len()])),
            rolling_range: [[f64::INFINITY, f64::NEG_INFINITY]; 2],
            rolling_samples: [[None; 2]; 2],
            profiles: numbers.profiles,
            frames: vec![Frame::REST; 1 + model.rollover.feet.len()],
            frames_new: vec![Frame::REST; 1 + model.rollover.feet.len()],
            scratch: [vec![0.0; n], vec![0.0; n], vec![0.0; n]],
            scratch_bar: [0, 1, 2].map(|_| vec![0.0; samples * width]),
            basis_sums: [Vec::new(), Vec::new(), Vec::new()],
            residuals: true,
            mirror: None,
        };
        e.grow(order);
        e
    }

    /// Whether [`Evaluator::run`] computes the residuals (on by default); without them a run is
    /// the trajectories and the loads alone.
    pub fn with_residuals(mut self, on: bool) -> Evaluator {
        self.residuals = on;
        self
    }

    /// With a model's mirror image ([`Mirror::of`]), a symmetric cycle with an even number of
    /// samples evaluates its first half and mirrors it into the second: half the work, the
    /// same results up to rounding (the second half's states come from the first's, not from
    /// their own series). Other cycles run in full.
    pub fn with_mirror(mut self, mirror: Mirror) -> Evaluator {
        self.mirror = Some(mirror);
        self
    }

    pub fn samples(&self) -> usize {
        self.samples
    }

    fn grow(&mut self, order: usize) {
        if order <= self.order && !self.basis.is_empty() {
            return;
        }
        self.order = order.max(self.order);
        let rows = 1 + 2 * self.order;
        // Rows past the last sample stay zero (trajectories run whole groups of samples).
        self.basis = vec![0.0; self.samples.div_ceil(SAMPLES_TOGETHER) * SAMPLES_TOGETHER * rows];
        for i in 0..self.samples {
            let theta = std::f64::consts::TAU * i as f64 / self.samples as f64;
            let row = &mut self.basis[i * rows..(i + 1) * rows];
            row[0] = 1.0;
            for k in 1..=self.order {
                let (s, c) = crate::trig::sin_cos(k as f64 * theta);
                row[2 * k - 1] = c;
                row[2 * k] = s;
            }
        }
        for c in self.coef.iter_mut().chain(self.basis_sums.iter_mut()) {
            *c = vec![0.0; rows * self.width];
        }
    }

    /// q, qd and qdd of every sample, as the DOFs of the model (`sample` < samples).
    pub fn state(&self, sample: usize) -> (&[f64], &[f64], &[f64]) {
        let r = sample * self.width..sample * self.width + self.n;
        (&self.q[r.clone()], &self.qd[r.clone()], &self.qdd[r])
    }

    /// The loads of one sample, in the order of [`crate::table::output_columns`].
    pub fn sample_loads(&self, sample: usize) -> &[f64] {
        &self.loads[sample * self.outputs..(sample + 1) * self.outputs]
    }

    /// Evaluates the cycle: trajectories, phases, loads and (if on) residuals.
    ///
    /// A motion bound to another model than the evaluator's (a different number of DOFs or
    /// feet) or a model with other DOFs leaves every result NaN.
    pub fn run(&mut self, motion: &Motion, model: &mut impl CycleModel) {
        let fits = |m: &Model| {
            m.dofs.len() == self.n
                && output_count(m) == self.outputs
                && motion.dofs.len() == self.n
                && motion.rollover < self.n
                && 1 + m.rollover.feet.len() == self.frames.len()
                && motion.feet.iter().all(|&f| f < m.rollover.feet.len())
                && motion.phases.phases.iter().all(|&p| p < m.phases.len())
        };
        if !fits(model.model()) {
            for v in [&mut self.loads, &mut self.q, &mut self.qd, &mut self.qdd] {
                v.fill(f64::NAN);
            }
            self.clearance.fill(f64::NAN);
            self.transitions = [Transition {
                step: [f64::NAN; 3],
                ..Transition::default()
            }; 2];
            return;
        }
        self.grow(motion.max_order());
        self.period = motion.period;
        self.coefficients(motion);
        self.phases(motion);
        let half = self.mirrored_half(motion);
        let count = half.unwrap_or(self.samples);
        self.trajectories(motion, count);
        // Loads: one call per run of samples in the same phase.
        let (w, m) = (self.width, self.outputs);
        let mut start = 0;
        while start < count {
            let phase = self.phase[start];
            let mut end = start + 1;
            while end < count && self.phase[end] == phase {
                end += 1;
            }
            model.loads_many(
                phase,
                end - start,
                w,
                &self.q[start * w..],
                &self.qd[start * w..],
                &self.qdd[start * w..],
                &self.sta[start..end],
                &mut self.loads[start * m..end * m],
            );
            start = end;
        }
        if let Some(h) = half {
            self.mirror_states_and_loads(h);
        }
        if self.residuals {
            self.clearances(motion, model, count);
            if let Some(h) = half {
                self.mirror_frames(h);
            }
            self.transitions(motion, model);
        }
    }

    /// With a mirror: half the samples, if the cycle's second half is its first mirrored
    /// (a symmetric cycle, an even number of samples, each sample of the second half in the
    /// mirrored phase of its partner with the same STA).
    fn mirrored_half(&self, motion: &Motion) -> Option<usize> {
        let mirror = self.mirror.as_ref()?;
        let h = self.samples / 2;
        let fits = motion.symmetric
            && self.samples.is_multiple_of(2)
            && mirror.dof.len() == self.n
            && mirror.output.len() == self.outputs
            && (0..h).all(|i| {
                mirror.phase.get(self.phase[i]) == Some(&self.phase[i + h])
                    && (self.sta[i] - self.sta[i + h]).abs() < 1e-12
            });
        fits.then_some(h)
    }

    /// Samples `h..2h` from `0..h`, mirrored: states and loads.
    fn mirror_states_and_loads(&mut self, h: usize) {
        let Some(mirror) = &self.mirror else {
            return;
        };
        let (w, m, n) = (self.width, self.outputs, self.n);
        for x in [&mut self.q, &mut self.qd, &mut self.qdd] {
            let (first, second) = x.split_at_mut(h * w);
            for i in 0..h {
                let (a, b) = (&first[i * w..(i + 1) * w], &mut second[i * w..(i + 1) * w]);
                mirror.state(&a[..n], &mut b[..n]);
                // The ground angles of the right and left foot change places.
                (b[n], b[n + 1]) = (a[n + 1], a[n]);
            }
        }
        let (first, second) = self.loads.split_at_mut(h * m);
        for i in 0..h {
            mirror.loads(&first[i * m..(i + 1) * m], &mut second[i * m..(i + 1) * m]);
        }
    }

    /// Clearance and root frames of samples `h..2h` from `0..h`, mirrored.
    fn mirror_frames(&mut self, h: usize) {
        for i in 0..h {
            self.clearance[i + h] = self.clearance[i];
            let f = self.root[i];
            let r = f.rotation;
            let flip = |v: Vector3<f64>| Vector3::new(-v.x, v.y, v.z);
            self.root[i + h] = Frame {
                position: flip(f.position),
                rotation: Matrix3::from_fn(|a, b| {
                    if (a == 0) != (b == 0) {
                        -r[(a, b)]
                    } else {
                        r[(a, b)]
                    }
                }),
                velocity: flip(f.velocity),
                angular_velocity: -flip(f.angular_velocity),
            };
        }
    }

    /// Coefficient rows: for track `t` with sign `s` and shift 1/2 (harmonic k times (-1)^k),
    /// `q = sum_j basis_j coef_q[j]`, and likewise the derivatives.
    fn coefficients(&mut self, motion: &Motion) {
        let rows = 1 + 2 * self.order;
        for c in &mut self.coef {
            c.fill(0.0);
        }
        let w = std::f64::consts::TAU / motion.period;
        let tracks = motion
            .dofs
            .iter()
            .enumerate()
            .filter_map(|(d, t)| t.as_ref().map(|t| (d, t)))
            .chain([(self.n, &motion.ground[0]), (self.n + 1, &motion.ground[1])]);
        for (col, track) in tracks {
            let f = &track.series;
            let s = track.sign;
            self.coef[0][col] = s * f.a0;
            for k in 1..=f.order() {
                let shift = track.shift_sign(k);
                let (a, b) = (s * shift * f.a[k - 1], s * shift * f.b[k - 1]);
                let kw = k as f64 * w;
                let (rc, rs) = ((2 * k - 1) * self.width + col, 2 * k * self.width + col);
                self.coef[0][rc] = a;
                self.coef[0][rs] = b;
                self.coef[1][rc] = kw * b;
                self.coef[1][rs] = -kw * a;
                self.coef[2][rc] = -kw * kw * a;
                self.coef[2][rs] = -kw * kw * b;
            }
        }
        debug_assert!(self.coef[0].len() == rows * self.width);
    }

    /// Every sample's time, part of the cycle, phase and STA.
    fn phases(&mut self, motion: &Motion) {
        for i in 0..self.samples {
            let fraction = i as f64 / self.samples as f64;
            let t = fraction * motion.period;
            let (part, phase, sta) = motion.phase_at(t);
            self.time[i] = t;
            self.part[i] = part;
            self.phase[i] = phase;
            self.sta[i] = sta;
        }
    }

    /// The state of samples `0..count` (the basis times the coefficients).
    fn trajectories(&mut self, motion: &Motion, count: usize) {
        const G: usize = SAMPLES_TOGETHER;
        let rows = 1 + 2 * self.order;
        let w = self.width;
        let [cq, cqd, cqdd] = &self.coef;
        for first in (0..count).step_by(G) {
            let taken = (count - first).min(G);
            let basis = &self.basis[first * rows..(first + G) * rows];
            // Per block of BLOCK columns, G samples times three sums: independent chains
            // accumulated in registers over the basis.
            for cols in (0..w).step_by(BLOCK) {
                let mut acc = [[[0.0; BLOCK]; 3]; G];
                let coefs = block_rows(cq, w, cols)
                    .zip(block_rows(cqd, w, cols))
                    .zip(block_rows(cqdd, w, cols));
                for (j, ((xq, xd), xdd)) in coefs.enumerate() {
                    for (g, sums) in acc.iter_mut().enumerate() {
                        let bj = basis[g * rows + j];
                        for (sum, xs) in sums.iter_mut().zip([xq, xd, xdd]) {
                            for (a, &x) in sum.iter_mut().zip(xs) {
                                *a = multiply_add(bj, x, *a);
                            }
                        }
                    }
                }
                for (g, [aq, ad, add]) in acc.iter().enumerate().take(taken) {
                    let at = (first + g) * w + cols;
                    self.q[at..at + BLOCK].copy_from_slice(aq);
                    self.qd[at..at + BLOCK].copy_from_slice(ad);
                    self.qdd[at..at + BLOCK].copy_from_slice(add);
                }
            }
        }
        // The rollover DOF is the stance foot's ground angle.
        for i in 0..count {
            let ground = i * w + self.n + usize::from(!self.part[i].right_stance());
            let rollover = i * w + motion.rollover;
            self.q[rollover] = self.q[ground];
            self.qd[rollover] = self.qd[ground];
            self.qdd[rollover] = self.qdd[ground];
        }
    }

    /// The height of the foot that does not root the kinematics, at every sample: the lowest
    /// point of the part of its sole the cycle rolls on (its ground angles while it roots).
    fn clearances(&mut self, motion: &Motion, model: &mut impl CycleModel, count: usize) {
        let w = self.width;
        let mut best: [[Option<(f64, usize)>; 2]; 2] = [[None; 2]; 2];
        for i in 0..self.samples {
            let side = usize::from(!self.part[i].right_stance());
            let angle = self.q[i * w + motion.rollover];
            let [lo, hi] = &mut best[side];
            if lo.is_none_or(|(a, _)| angle < a) {
                *lo = Some((angle, i));
            }
            if hi.is_none_or(|(a, _)| angle > a) {
                *hi = Some((angle, i));
            }
        }
        self.rolling_samples = best.map(|b| b.map(|x| x.map(|(_, i)| i)));
        self.rolling_range = best.map(|[lo, hi]| match (lo, hi) {
            (Some(lo), Some(hi)) => [lo.0, hi.0],
            _ => [f64::INFINITY, f64::NEG_INFINITY],
        });
        let range = self.rolling_range;
        for i in 0..count {
            let r = i * w..i * w + self.n;
            model.frames(
                self.phase[i],
                &self.q[r.clone()],
                &self.qd[r],
                &mut self.frames,
            );
            self.root[i] = self.frames[0];
            let other = usize::from(self.part[i].right_stance());
            let foot = motion.feet[other];
            self.clearance[i] =
                foot_height(&self.profiles[foot], &self.frames[1 + foot], range[other]);
        }
    }

    /// The residuals at right and left heel strike.
    fn transitions(&mut self, motion: &Motion, model: &mut impl CycleModel) {
        for (k, (fraction, old, new)) in motion.heel_strikes().into_iter().enumerate() {
            let t = fraction * motion.period;
            let [q, qd, qdd] = &mut self.scratch;
            motion.state_in(old, t, q, qd, qdd);
            let (from, to) = (motion.phases.phase(old), motion.phases.phase(new));
            model.frames(from, q, qd, &mut self.frames);
            motion.state_in(new, t, q, qd, qdd);
            model.frames(to, q, qd, &mut self.frames_new);
            self.strike_frames[k][0].copy_from_slice(&self.frames);
            self.strike_frames[k][1].copy_from_slice(&self.frames_new);
            let (a, b) = (&self.frames[0], &self.frames_new[0]);
            let rel = a.rotation.transpose() * b.rotation;
            let skew = Vector3::new(
                rel[(2, 1)] - rel[(1, 2)],
                rel[(0, 2)] - rel[(2, 0)],
                rel[(1, 0)] - rel[(0, 1)],
            ) * 0.5;
            let arr = |v: Vector3<f64>| [v.x, v.y, v.z];
            self.transitions[k] = Transition {
                time: t,
                fraction,
                from,
                to,
                step: arr(a.position - b.position),
                orientation: arr(skew),
                velocity: arr(a.velocity - b.velocity),
                angular_velocity: arr(a.angular_velocity - b.angular_velocity),
            };
        }
    }
}

/// The height above the ground of the part of a foot's rollover profile it rolls on at ground
/// angles within `range` (`[min, max]`, rad): for a rocker, the lowest point of that arc of its
/// circle; for a polynomial profile, the ankle height less the profile's ankle height at the
/// foot's pitch (clamped to the range).
pub fn foot_height(profile: &Profile<f64>, foot: &Frame, range: [f64; 2]) -> f64 {
    let r = &foot.rotation;
    let (lo, hi) = if range[0] <= range[1] {
        (range[0], range[1])
    } else {
        (0.0, 0.0)
    };
    match profile {
        Profile::Rocker { radius, centre } => {
            // The rim point at foot angle phi is centre + radius (0, -sin phi, -cos phi); its
            // height is lowest where phi follows the foot's pitch in the ground frame.
            let c = foot.position + r * centre;
            let (r21, r22) = (r[(2, 1)], r[(2, 2)]);
            let phi = r21.atan2(r22).clamp(lo, hi);
            let (s, co) = phi.sin_cos();
            c.z - radius * (r21 * s + r22 * co)
        }
        Profile::Polynomial { .. } => {
            let pitch = r[(2, 1)].atan2(r[(2, 2)]).clamp(lo, hi);
            let path = profile.ankle(pitch, pitch.sin_cos());
            foot.position.z - path.position.z
        }
    }
}

/// [`foot_height`] and its partial derivatives: with respect to the foot frame's values (in
/// the order of [`super::gradient::frame_values`]: position, rotation by rows, ...) and to the
/// two ends of `range` (non-zero only where the foot's pitch is clamped to one).
pub fn foot_height_partials(
    profile: &Profile<f64>,
    foot: &Frame,
    range: [f64; 2],
) -> (
    f64,
    [f64; super::gradient::FRAME_VALUES_PER_FRAME],
    [f64; 2],
) {
    let h = foot_height(profile, foot, range);
    let mut d_frame = [0.0; super::gradient::FRAME_VALUES_PER_FRAME];
    let mut d_range = [0.0; 2];
    let r = &foot.rotation;
    let (lo, hi) = if range[0] <= range[1] {
        (range[0], range[1])
    } else {
        (0.0, 0.0)
    };
    let ordered = range[0] <= range[1];
    let (r21, r22) = (r[(2, 1)], r[(2, 2)]);
    let free = r21.atan2(r22);
    let angle = free.clamp(lo, hi);
    // Where the angle is clamped, it moves with the end of the range it sits on.
    let mut d_angle_to_range = |d: f64| {
        if ordered && angle != free {
            d_range[usize::from(angle == hi && free > hi)] += d;
        }
    };
    // Rows 2 of the rotation, and the position's z.
    let (i_p, i_r2) = (2, 9);
    d_frame[i_p] = 1.0;
    match profile {
        Profile::Rocker { radius, centre } => {
            let (s, co) = angle.sin_cos();
            for j in 0..3 {
                d_frame[i_r2 + j] += centre[j];
            }
            d_frame[i_r2 + 1] -= radius * s;
            d_frame[i_r2 + 2] -= radius * co;
            // At the free angle the height is stationary in it (the lowest rim point).
            d_angle_to_range(-radius * (r21 * co - r22 * s));
        }
        Profile::Polynomial { .. } => {
            let path = profile.ankle(angle, angle.sin_cos());
            let dh = -path.d1.z;
            if angle == free {
                let n2 = r21 * r21 + r22 * r22;
                if n2 > 0.0 {
                    d_frame[i_r2 + 1] += dh * r22 / n2;
                    d_frame[i_r2 + 2] -= dh * r21 / n2;
                }
            } else {
                d_angle_to_range(dh);
            }
        }
    }
    (h, d_frame, d_range)
}
