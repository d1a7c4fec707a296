//! The reference a tracking simulation follows: a motion of a floating-base model (coordinates,
//! velocities and accelerations of every DOF, the base's included), sampled, and interpolated
//! to any time by quintic Hermite pieces (each through both ends' value, velocity and
//! acceleration, so the interpolant is twice continuously differentiable and exact at the
//! samples).
//!
//! From a gait cycle: a cycle's stance phases root the kinematics at the stance foot, each in
//! its own ground frame, so the pelvis pose comes from the stance kinematics and the ground
//! frames are joined at the left heel strike by the step between them.
//!
//! A reference from a cycle also carries the ground reactions of the stance phases' inverse
//! dynamics on each of the floating phase's loaded segments (the feet): each foot's
//! `Output.ground` (force, and moment about the origin: the centre of pressure and free
//! moment), both feet in double stance by the STA share, zero on a swing foot, in the joined
//! ground frame (the left foot's points shifted by the step). They are interpolated as the
//! motion is, by quintic Hermite pieces, with each piece's end derivatives from one-sided
//! differences along the cycle inside the piece's part of it, so that between samples they
//! stay those the interpolated motion needs (within 3e-4 of the body weight on the default
//! cycle at 100 samples). Where the reference fades out the cycle's inconsistency at the join
//! (the double stance after left heel strike), the wrench the fade itself needs is added,
//! shared between the feet as the phase shares the reactions.

use nalgebra::{Matrix3, Vector3};

use super::TrackError;
use crate::cycle::{CyclePhase, Motion};
use crate::dynamics::joint::rotation_joint;
use crate::dynamics::rnea::Wrench;
use crate::dynamics::{Input, Reference};
use crate::measured::coordinates::tait_bryan;
use crate::model::{AxisSeq, Model};
use crate::spec::PhaseKind;

/// A sampled motion of a model's DOFs: `q`, `qd`, `qdd` row-major, a row per sample.
#[derive(Clone, Debug, PartialEq)]
pub struct ReferenceMotion {
    dofs: usize,
    /// Sample times, increasing.
    pub times: Vec<f64>,
    pub q: Vec<f64>,
    pub qd: Vec<f64>,
    pub qdd: Vec<f64>,
    /// The ground reactions on the floating phase's loaded segments ([`ReferenceMotion::loads`]
    /// of them, in the phase's order) as wrenches (force, then moment about the ground origin;
    /// ground frame, the frame of the base's translations), a quintic Hermite piece per
    /// interval and load (row-major): the value, first and second derivative at the
    /// interval's start, then at its end. Empty for a reference without reactions.
    pieces: Vec<[[f64; 6]; 6]>,
    loads: usize,
}

impl ReferenceMotion {
    /// A motion from its samples (`times.len()` rows of `dofs` values each). The times must
    /// increase and every value be finite.
    pub fn new(
        dofs: usize,
        times: Vec<f64>,
        q: Vec<f64>,
        qd: Vec<f64>,
        qdd: Vec<f64>,
    ) -> Result<ReferenceMotion, TrackError> {
        let rows = times.len();
        if rows < 2 {
            return Err(TrackError::Reference(format!(
                "a reference needs at least 2 samples, not {rows}"
            )));
        }
        for (name, v) in [("q", &q), ("qd", &qd), ("qdd", &qdd)] {
            if v.len() != rows * dofs {
                return Err(TrackError::Reference(format!(
                    "{name} has {} values; {rows} samples of {dofs} DOFs are {}",
                    v.len(),
                    rows * dofs
                )));
            }
            if let Some(k) = v.iter().position(|x| !x.is_finite()) {
                return Err(TrackError::Reference(format!(
                    "{name} of sample {} (DOF {}) is not finite",
                    k / dofs,
                    k % dofs
                )));
            }
        }
        if let Some(k) = times
            .windows(2)
            .position(|w| !(w[0].is_finite() && w[1].is_finite() && w[1] > w[0]))
        {
            return Err(TrackError::Reference(format!(
                "the sample times must increase: sample {} at {} s, sample {} at {} s",
                k,
                times[k],
                k + 1,
                times[k + 1]
            )));
        }
        Ok(ReferenceMotion {
            dofs,
            times,
            q,
            qd,
            qdd,
            pieces: Vec::new(),
            loads: 0,
        })
    }

    /// The same motion carrying ground reactions given at its samples: `reactions` has a row
    /// per sample of `loads` wrenches (force, then moment about the ground origin; ground
    /// frame), every value finite. Interpolated by quintic Hermite pieces whose derivatives at
    /// each sample are those of the parabola through it and its neighbours (at an end, the two
    /// next to it): exact at the samples, continuously differentiable.
    pub fn with_reactions(
        self,
        loads: usize,
        reactions: Vec<[f64; 6]>,
    ) -> Result<ReferenceMotion, TrackError> {
        let rows = self.times.len();
        if reactions.len() != rows * loads {
            return Err(TrackError::Reference(format!(
                "{} reactions; {rows} samples of {loads} loads are {}",
                reactions.len(),
                rows * loads
            )));
        }
        let derivatives = |k: usize, l: usize| -> [[f64; 6]; 3] {
            let w = |j: usize| reactions[j * loads + l];
            let ([j0, j1, j2], d, e) = parabola(&self.times, k);
            let (a, b, c) = (w(j0), w(j1), w(j2));
            [
                w(k),
                std::array::from_fn(|i| d[0] * a[i] + d[1] * b[i] + d[2] * c[i]),
                std::array::from_fn(|i| e[0] * a[i] + e[1] * b[i] + e[2] * c[i]),
            ]
        };
        let mut pieces = Vec::with_capacity((rows - 1) * loads);
        for k in 0..rows - 1 {
            for l in 0..loads {
                let ([p0, m0, c0], [p1, m1, c1]) = if rows == 2 {
                    let (a, b) = (reactions[l], reactions[loads + l]);
                    let h = self.times[1] - self.times[0];
                    let m = std::array::from_fn(|i| (b[i] - a[i]) / h);
                    ([a, m, [0.0; 6]], [b, m, [0.0; 6]])
                } else {
                    (derivatives(k, l), derivatives(k + 1, l))
                };
                pieces.push([p0, m0, c0, p1, m1, c1]);
            }
        }
        self.with_pieces(loads, pieces)
    }

    /// The same motion with `extra` DOFs more, after its own: `q` has a row of `extra` values
    /// per sample; their velocities and accelerations at each sample are those of the
    /// parabola through it and its neighbours (at an end, the two next to it; with two
    /// samples, the line and no acceleration). A device's bodies' reference.
    pub fn with_dofs(self, extra: usize, q: &[f64]) -> Result<ReferenceMotion, TrackError> {
        let rows = self.times.len();
        if q.len() != rows * extra {
            return Err(TrackError::Reference(format!(
                "{} values for {extra} more DOFs over {rows} samples",
                q.len()
            )));
        }
        let n = self.dofs + extra;
        let (mut nq, mut nqd, mut nqdd) = (
            Vec::with_capacity(rows * n),
            Vec::with_capacity(rows * n),
            Vec::with_capacity(rows * n),
        );
        for k in 0..rows {
            let [oq, oqd, oqdd] = self.sample(k);
            nq.extend_from_slice(oq);
            nqd.extend_from_slice(oqd);
            nqdd.extend_from_slice(oqdd);
            let x = |j: usize, i: usize| q[j * extra + i];
            for i in 0..extra {
                nq.push(x(k, i));
                if rows == 2 {
                    nqd.push((x(1, i) - x(0, i)) / (self.times[1] - self.times[0]));
                    nqdd.push(0.0);
                } else {
                    let (j, d, e) = parabola(&self.times, k);
                    nqd.push((0..3).map(|m| d[m] * x(j[m], i)).sum());
                    nqdd.push((0..3).map(|m| e[m] * x(j[m], i)).sum());
                }
            }
        }
        let motion = ReferenceMotion::new(n, self.times, nq, nqd, nqdd)?;
        Ok(ReferenceMotion {
            pieces: self.pieces,
            loads: self.loads,
            ..motion
        })
    }

    /// The same motion carrying reactions as Hermite pieces (see the field `pieces`).
    fn with_pieces(
        mut self,
        loads: usize,
        pieces: Vec<[[f64; 6]; 6]>,
    ) -> Result<ReferenceMotion, TrackError> {
        let intervals = self.times.len() - 1;
        if pieces.len() != intervals * loads {
            return Err(TrackError::Reference(format!(
                "{} reaction pieces; {intervals} intervals of {loads} loads are {}",
                pieces.len(),
                intervals * loads
            )));
        }
        if let Some(k) = pieces
            .iter()
            .position(|p| p.iter().flatten().any(|x| !x.is_finite()))
        {
            return Err(TrackError::Reference(format!(
                "the reaction of interval {} (load {}) is not finite",
                k / loads,
                k % loads
            )));
        }
        self.pieces = pieces;
        self.loads = loads;
        Ok(self)
    }

    /// A gait cycle of a model with a floating base (XYZ rotations) and its stance phases, as
    /// the floating base's motion: `samples` intervals over one period. `motion` is the cycle
    /// bound to the same model (the base's DOFs left out of the cycle, as the stance phases
    /// leave them idle). The rollover DOF stays at zero.
    pub fn from_cycle(
        model: &Model,
        motion: &Motion,
        samples: usize,
    ) -> Result<ReferenceMotion, TrackError> {
        let base = model.floating.as_ref().ok_or(TrackError::NoFloatingBase)?;
        if base.rotation != xyz() {
            return Err(TrackError::Reference(format!(
                "the floating base `{}` turns in the order {}; a cycle reference needs XYZ",
                base.name, base.rotation
            )));
        }
        if samples < 2 {
            return Err(TrackError::Reference(format!(
                "a cycle reference needs at least 2 sample intervals, not {samples}"
            )));
        }
        let n = model.dofs.len();
        let mut solver = Reference::new(model);
        let period = motion.period;
        let gravity = Vector3::from(model.gravity);
        let (mut q, mut qd, mut qdd) = (vec![0.0; n], vec![0.0; n], vec![0.0; n]);
        // The root's pose, velocity and acceleration at `t` in the kinematics of `part`.
        let mut root = |part: CyclePhase, t: f64| -> Result<RootState, TrackError> {
            motion.state_in(part, t, &mut q, &mut qd, &mut qdd);
            let phase = motion.phases.phase(part);
            let sta = if model.phases[phase].kind == PhaseKind::DoubleStance {
                sta_in(motion, part, t)
            } else {
                0.0
            };
            let input = Input {
                q: &q,
                qd: &qd,
                qdd: &qdd,
                sta,
                external: None,
            };
            solver
                .solve(phase, &input)
                .map_err(|e| TrackError::Reference(format!("the cycle at {t} s: {e}")))?;
            let m = solver.workspace().motion[model.root()];
            let ground = solver
                .output()
                .ground
                .iter()
                .map(|g| Wrench {
                    force: g.force,
                    moment: g.moment,
                })
                .collect();
            Ok(RootState {
                ground,
                joints: [q.clone(), qd.clone(), qdd.clone()],
                rotation: m.rotation,
                position: m.position,
                motion: [m.w, m.dw, m.v, m.a],
            })
        };
        // The step from the right foot's ground frame to the left foot's, at left heel strike.
        let strike = motion.events.left_heel_strike * period;
        let before = root(CyclePhase::RightSingleStance, strike)?;
        let after = root(CyclePhase::LeftDoubleStance, strike)?;
        let step = before.position - after.position;
        let right_toe_off = motion.events.right_toe_off * period;
        let gimbal = |t: f64| {
            TrackError::Reference(format!(
                "the pelvis is at gimbal lock of its XYZ angles at {t} s"
            ))
        };
        // What the cycle leaves inconsistent at left heel strike (the base's coordinates and
        // velocities placed from the right foot less those from the left; a few milliradians
        // of pelvis orientation in the default cycle) is added to the left foot's placing and
        // faded out over the double stance that follows, so the reference has no jump.
        let mut after = after;
        after.position += step;
        let before = base_state(&base.rotation, &before, gravity).ok_or_else(|| gimbal(strike))?;
        let after = base_state(&base.rotation, &after, gravity).ok_or_else(|| gimbal(strike))?;
        let join: [[f64; 6]; 2] =
            [0, 1].map(|o| std::array::from_fn(|i| before[o][i] - after[o][i]));
        // The floating phase's loaded segments as rollover feet (`None`: not a foot, no
        // reaction).
        let feet: Vec<Option<usize>> = model
            .phases
            .iter()
            .find(|p| p.kind == PhaseKind::Floating)
            .map(|p| {
                p.supports
                    .iter()
                    .map(|&s| model.rollover.foot_index(s))
                    .collect()
            })
            .unwrap_or_default();
        let mut times = Vec::with_capacity(samples + 1);
        let (mut rq, mut rqd, mut rqdd) = (Vec::new(), Vec::new(), Vec::new());

        for k in 0..=samples {
            let t = period * k as f64 / samples as f64;
            // The end of the cycle is in its last part, not the first of the next.
            let part = motion.phase_at(t.min(period * (1.0 - 1e-12))).0;
            let mut s = root(part, t)?;
            if !part.right_stance() {
                s.position += step;
            }
            let mut b = base_state(&base.rotation, &s, gravity).ok_or_else(|| gimbal(t))?;
            if part == CyclePhase::LeftDoubleStance && t < right_toe_off {
                fade(&mut b, &join, t - strike, right_toe_off - strike);
            }
            let [bq, bqd, bqdd] = b;
            let [mut jq, mut jqd, mut jqdd] = s.joints;
            for (i, d) in base.dofs().enumerate() {
                (jq[d], jqd[d], jqdd[d]) = (bq[i], bqd[i], bqdd[i]);
            }
            let roll = model.rollover.dof;
            (jq[roll], jqd[roll], jqdd[roll]) = (0.0, 0.0, 0.0);
            times.push(t);
            rq.extend(jq);
            rqd.extend(jqd);
            rqdd.extend(jqdd);
        }
        // The reactions, a quintic piece per interval in the part of the cycle that holds it:
        // each end's value, and its first and second derivatives by one-sided differences
        // from inside the interval along the cycle itself (the reactions' slopes change at
        // the events, which the pieces then meet at their ends when the events fall on
        // samples, as the default cycle's do at 100 samples).
        let mut pieces = Vec::with_capacity(samples * feet.len());
        // Where the join's inconsistency fades out, the base's motion is not the stance
        // kinematics': the wrench its fade needs (the floating phase's inverse dynamics of the
        // faded state less that of the unfaded one, as a total wrench on the ground) is shared
        // between the feet as the phase shares the reactions, so that the reactions stay those
        // the reference's motion needs.
        let floating = model
            .phases
            .iter()
            .position(|p| p.kind == PhaseKind::Floating);
        let mut floating_solver = Reference::new(model);
        let mut fade_wrench = |s: &RootState, t: f64| -> Result<Wrench<f64>, TrackError> {
            let (Some(phase), true) = (floating, feet.iter().any(Option::is_some)) else {
                return Ok(Wrench::zero());
            };
            let mut shifted = RootState {
                ground: Vec::new(),
                joints: s.joints.clone(),
                rotation: s.rotation,
                position: s.position + step,
                motion: s.motion,
            };
            let unfaded = base_state(&base.rotation, &shifted, gravity).ok_or_else(|| gimbal(t))?;
            let mut faded = unfaded;
            fade(&mut faded, &join, t - strike, right_toe_off - strike);
            let mut total = [Wrench::zero(); 2];
            for (w, b) in total.iter_mut().zip([unfaded, faded]) {
                let [jq, jqd, jqdd] = &mut shifted.joints;
                for (i, d) in base.dofs().enumerate() {
                    (jq[d], jqd[d], jqdd[d]) = (b[0][i], b[1][i], b[2][i]);
                }
                let roll = model.rollover.dof;
                (jq[roll], jqd[roll], jqdd[roll]) = (0.0, 0.0, 0.0);
                let input = Input {
                    q: jq,
                    qd: jqd,
                    qdd: jqdd,
                    sta: 0.0,
                    external: None,
                };
                let out = floating_solver
                    .solve(phase, &input)
                    .map_err(|e| TrackError::Reference(format!("the cycle at {t} s: {e}")))?;
                let residual = out.residual;
                let m = floating_solver.workspace().motion[model.root()];
                let force = m.rotation * residual.force;
                *w = Wrench {
                    force,
                    moment: m.rotation * residual.moment + m.position.cross(&force),
                };
            }
            Ok(Wrench {
                force: total[1].force - total[0].force,
                moment: total[1].moment - total[0].moment,
            })
        };
        let left_double = motion.phases.phase(CyclePhase::LeftDoubleStance);
        let heel_strike = model.phases[left_double].heel_strike;
        let mut wrenches = |part: CyclePhase, t: f64| -> Result<Vec<[f64; 6]>, TrackError> {
            let s = root(part, t)?;
            let extra = if part == CyclePhase::LeftDoubleStance && t < right_toe_off {
                Some((fade_wrench(&s, t)?, sta_in(motion, part, t)))
            } else {
                None
            };
            Ok(feet
                .iter()
                .map(
                    |foot| match foot.and_then(|f| s.ground.get(f).map(|g| (f, g))) {
                        Some((f, g)) => {
                            // The left foot's ground frame shifted onto the right's: every point
                            // by the step, so a moment about the origin gains `step x force`.
                            let mut m = if part.right_stance() {
                                g.moment
                            } else {
                                g.moment + step.cross(&g.force)
                            };
                            let mut force = g.force;
                            if let Some((w, sta)) = &extra {
                                let segment = model.rollover.feet[f].segment;
                                let share = if Some(segment) == heel_strike {
                                    *sta
                                } else {
                                    1.0 - sta
                                };
                                force += w.force * share;
                                m += w.moment * share;
                            }
                            [force.x, force.y, force.z, m.x, m.y, m.z]
                        }
                        None => [0.0; 6],
                    },
                )
                .collect())
        };
        for k in 0..samples {
            let (t0, t1) = (times[k], times[k + 1]);
            let part = motion.phase_at(0.5 * (t0 + t1)).0;
            let delta = REACTION_DIFFERENCE.min((t1 - t0) / 8.0);
            let mut ends = [Vec::new(), Vec::new()];
            for (end, (t, sign)) in [(t0, 1.0), (t1, -1.0)].into_iter().enumerate() {
                let mut f = Vec::with_capacity(4);
                for j in 0..4 {
                    f.push(wrenches(part, t + sign * delta * j as f64)?);
                }
                ends[end] = (0..feet.len())
                    .map(|l| {
                        let v = |j: usize, i: usize| f[j][l][i];
                        let d1 = std::array::from_fn(|i| {
                            sign * (-11.0 * v(0, i) + 18.0 * v(1, i) - 9.0 * v(2, i)
                                + 2.0 * v(3, i))
                                / (6.0 * delta)
                        });
                        let d2 = std::array::from_fn(|i| {
                            (2.0 * v(0, i) - 5.0 * v(1, i) + 4.0 * v(2, i) - v(3, i))
                                / (delta * delta)
                        });
                        [f[0][l], d1, d2]
                    })
                    .collect::<Vec<_>>();
            }
            for ([p0, m0, c0], [p1, m1, c1]) in ends[0].iter().zip(&ends[1]) {
                pieces.push([*p0, *m0, *c0, *p1, *m1, *c1]);
            }
        }
        ReferenceMotion::new(n, times, rq, rqd, rqdd)?.with_pieces(feet.len(), pieces)
    }

    /// A measured trial's coordinates as `gaitgen id` reads them: an OpenSim `.mot` / `.sto`
    /// with `time` and a column per DOF by name (`inDegrees=yes` for degrees; the floating
    /// base's translations in OpenSim's frame, X forward, Y up, Z right, turned into the
    /// model's), low-passed at `cutoff` Hz (zero-lag Butterworth; `None`: not filtered) and
    /// differentiated by sixth-order differences. The rollover DOF stays at zero.
    pub fn from_trial(
        model: &Model,
        path: &std::path::Path,
        cutoff: Option<f64>,
    ) -> Result<ReferenceMotion, TrackError> {
        use crate::measured::{Frame, coordinates, process, trial::Signals};
        let error = |e: crate::measured::IdError| TrackError::Reference(e.to_string());
        let signals = Signals::read_storage(path).map_err(error)?;
        let mapped =
            coordinates::map_coordinates(model, &signals, None, Frame::OpenSim).map_err(error)?;
        let k = process::kinematics(&mapped, &signals, cutoff).map_err(error)?;
        let n = model.dofs.len();
        let rows = k.time.len();
        let row_major = |v: &[Vec<f64>]| -> Vec<f64> {
            (0..rows)
                .flat_map(|r| (0..n).map(move |d| (d, r)))
                .map(|(d, r)| v[d][r])
                .collect()
        };
        ReferenceMotion::new(
            n,
            k.time.clone(),
            row_major(&k.q),
            row_major(&k.qd),
            row_major(&k.qdd),
        )
        .map_err(|e| TrackError::Reference(format!("{}: {e}", path.display())))
    }

    /// The same trial carrying, on each of the floating phase's loaded segments, the loads
    /// `gaitgen id` applied at its frames (`results`, of the same trial: the distributed
    /// method's shares are consistent with the motion), as [`ReferenceMotion::with_reactions`]
    /// interpolates them.
    pub fn with_measured_reactions(
        self,
        model: &Model,
        results: &crate::measured::solve::Results,
    ) -> Result<ReferenceMotion, TrackError> {
        let phase = model
            .phases
            .iter()
            .position(|p| p.kind == crate::spec::PhaseKind::Floating)
            .ok_or_else(|| TrackError::Model("no floating phase".to_string()))?;
        let loaded = &model.phases[phase].supports;
        if results.applied.len() != self.times.len()
            || results
                .time
                .iter()
                .zip(&self.times)
                .any(|(a, b)| (a - b).abs() > 1e-9 * (1.0 + b.abs()))
        {
            return Err(TrackError::Reference(format!(
                "the ground reactions' {} frames are not the trial's {} samples",
                results.applied.len(),
                self.times.len()
            )));
        }
        let reactions = results
            .applied
            .iter()
            .flat_map(|frame| {
                loaded.iter().map(|&b| {
                    let w = &frame[b];
                    [
                        w.force.x, w.force.y, w.force.z, w.moment.x, w.moment.y, w.moment.z,
                    ]
                })
            })
            .collect();
        self.with_reactions(loaded.len(), reactions)
    }

    /// The number of samples.
    pub fn samples(&self) -> usize {
        self.times.len()
    }

    pub fn dofs(&self) -> usize {
        self.dofs
    }

    pub fn start(&self) -> f64 {
        self.times[0]
    }

    pub fn end(&self) -> f64 {
        self.times[self.times.len() - 1]
    }

    /// Sample `k`'s coordinates, velocities and accelerations.
    pub fn sample(&self, k: usize) -> [&[f64]; 3] {
        let r = k * self.dofs..(k + 1) * self.dofs;
        [&self.q[r.clone()], &self.qd[r.clone()], &self.qdd[r]]
    }

    /// The number of loads whose reactions the reference carries (the floating phase's loaded
    /// segments; 0 without reactions).
    pub fn loads(&self) -> usize {
        self.loads
    }

    /// Sample `k`'s reaction on load `load`: force, then moment about the ground origin.
    pub fn reaction(&self, k: usize, load: usize) -> Option<[f64; 6]> {
        if load >= self.loads || k >= self.times.len() {
            return None;
        }
        let last = self.times.len() - 1;
        Some(if k < last {
            self.pieces[k * self.loads + load][0]
        } else {
            self.pieces[(last - 1) * self.loads + load][3]
        })
    }

    /// The reactions at `t` (clamped to the samples' span) as the floating phase's loads
    /// (force, point of application, free torque; ground frame): the wrenches interpolated by
    /// their quintic Hermite pieces and applied at the ground origin with their moment as the
    /// torque (the same load as the force at the centre of pressure with the free moment, and
    /// defined where the force vanishes, on a swing foot). Loads past those carried are left
    /// untouched.
    pub fn loads_at(&self, t: f64, loads: &mut [[f64; 9]]) {
        if self.loads == 0 {
            return;
        }
        let (k, h, s) = self.interval(t);
        let b = quintic_basis(s);
        let h2 = h * h;
        for (l, load) in loads.iter_mut().enumerate().take(self.loads) {
            let [p0, m0, c0, p1, m1, c1] = &self.pieces[k * self.loads + l];
            let w: [f64; 6] = std::array::from_fn(|i| {
                b[0] * p0[i]
                    + b[1] * m0[i] * h
                    + b[2] * c0[i] * h2
                    + b[3] * p1[i]
                    + b[4] * m1[i] * h
                    + b[5] * c1[i] * h2
            });
            *load = [w[0], w[1], w[2], 0.0, 0.0, 0.0, w[3], w[4], w[5]];
        }
    }

    /// The interval `[k, k + 1]` holding `t` (clamped to the samples' span), its length and
    /// `t`'s place in it from 0 to 1.
    fn interval(&self, t: f64) -> (usize, f64, f64) {
        let last = self.times.len() - 1;
        let t = t.clamp(self.times[0], self.times[last]);
        let k = match self.times.partition_point(|&x| x <= t) {
            0 => 0,
            p => (p - 1).min(last - 1),
        };
        let h = self.times[k + 1] - self.times[k];
        (k, h, (t - self.times[k]) / h)
    }

    /// The motion at `t` (clamped to the samples' span) into `q`, `qd`, `qdd`.
    pub fn at(&self, t: f64, q: &mut [f64], qd: &mut [f64], qdd: &mut [f64]) {
        let (k, h, s) = self.interval(t);
        let [b0, b1, b2, b3, b4, b5] = quintic_basis(s);
        let [d0, d1, d2, d3, d4, d5] = quintic_basis_d1(s);
        let [e0, e1, e2, e3, e4, e5] = quintic_basis_d2(s);
        let [q0, v0, a0] = self.sample(k);
        let [q1, v1, a1] = self.sample(k + 1);
        let h2 = h * h;
        for i in 0..self.dofs {
            let (p0, m0, c0) = (q0[i], v0[i] * h, a0[i] * h2);
            let (p1, m1, c1) = (q1[i], v1[i] * h, a1[i] * h2);
            q[i] = b0 * p0 + b1 * m0 + b2 * c0 + b3 * p1 + b4 * m1 + b5 * c1;
            qd[i] = (d0 * p0 + d1 * m0 + d2 * c0 + d3 * p1 + d4 * m1 + d5 * c1) / h;
            qdd[i] = (e0 * p0 + e1 * m0 + e2 * c0 + e3 * p1 + e4 * m1 + e5 * c1) / h2;
        }
    }
}

/// The quintic Hermite basis on `[0, 1]` for `p0, m0, c0, p1, m1, c1` (value, first and second
/// derivative at each end, the derivatives in units of the interval).
/// The parabola through sample `k` of `times` and its neighbours (at an end, the two next to
/// it; three samples at least): the samples, and the weights of their values in its first and
/// second derivatives at `times[k]` (the Lagrange basis's).
fn parabola(times: &[f64], k: usize) -> ([usize; 3], [f64; 3], [f64; 3]) {
    let j1 = k.clamp(1, times.len() - 2);
    let (j0, j2) = (j1 - 1, j1 + 1);
    let [t0, t1, t2, t] = [j0, j1, j2, k].map(|j| times[j]);
    let d = [
        ((t - t1) + (t - t2)) / ((t0 - t1) * (t0 - t2)),
        ((t - t0) + (t - t2)) / ((t1 - t0) * (t1 - t2)),
        ((t - t0) + (t - t1)) / ((t2 - t0) * (t2 - t1)),
    ];
    let e = [
        2.0 / ((t0 - t1) * (t0 - t2)),
        2.0 / ((t1 - t0) * (t1 - t2)),
        2.0 / ((t2 - t0) * (t2 - t1)),
    ];
    ([j0, j1, j2], d, e)
}

fn quintic_basis(s: f64) -> [f64; 6] {
    let (s2, s3) = (s * s, s * s * s);
    let (s4, s5) = (s3 * s, s3 * s2);
    [
        1.0 - 10.0 * s3 + 15.0 * s4 - 6.0 * s5,
        s - 6.0 * s3 + 8.0 * s4 - 3.0 * s5,
        0.5 * s2 - 1.5 * s3 + 1.5 * s4 - 0.5 * s5,
        10.0 * s3 - 15.0 * s4 + 6.0 * s5,
        -4.0 * s3 + 7.0 * s4 - 3.0 * s5,
        0.5 * s3 - s4 + 0.5 * s5,
    ]
}

fn quintic_basis_d1(s: f64) -> [f64; 6] {
    let (s2, s3, s4) = (s * s, s * s * s, s * s * s * s);
    [
        -30.0 * s2 + 60.0 * s3 - 30.0 * s4,
        1.0 - 18.0 * s2 + 32.0 * s3 - 15.0 * s4,
        s - 4.5 * s2 + 6.0 * s3 - 2.5 * s4,
        30.0 * s2 - 60.0 * s3 + 30.0 * s4,
        -12.0 * s2 + 28.0 * s3 - 15.0 * s4,
        1.5 * s2 - 4.0 * s3 + 2.5 * s4,
    ]
}

fn quintic_basis_d2(s: f64) -> [f64; 6] {
    let (s2, s3) = (s * s, s * s * s);
    [
        -60.0 * s + 180.0 * s2 - 120.0 * s3,
        -36.0 * s + 96.0 * s2 - 60.0 * s3,
        1.0 - 9.0 * s + 18.0 * s2 - 10.0 * s3,
        60.0 * s - 180.0 * s2 + 120.0 * s3,
        -24.0 * s + 84.0 * s2 - 60.0 * s3,
        3.0 * s - 12.0 * s2 + 10.0 * s3,
    ]
}

/// Adds to base state `b`, `tau` seconds after the join, the join's offset `[dq, dqd]` (as a
/// line, `dq + dqd tau`) times `1 - w`, `w` the septic smooth step over `span` seconds (its
/// first three derivatives vanish at both ends), with the derivatives by the product rule: at
/// the join the sum is the state before it (value and velocity), after `span` the state is
/// untouched, and in between three times differentiable.
fn fade(b: &mut [[f64; 6]; 3], join: &[[f64; 6]; 2], tau: f64, span: f64) {
    let s = (tau / span).clamp(0.0, 1.0);
    let (s2, r) = (s * s, 1.0 - s);
    let g = 1.0 - s2 * s2 * (35.0 - 84.0 * s + 70.0 * s2 - 20.0 * s2 * s);
    let g1 = -140.0 * s2 * s * r * r * r / span;
    let g2 = -420.0 * s2 * r * r * (1.0 - 2.0 * s) / (span * span);
    for i in 0..6 {
        let (c, c1) = (join[0][i] + join[1][i] * tau, join[1][i]);
        b[0][i] += g * c;
        b[1][i] += g * c1 + g1 * c;
        b[2][i] += 2.0 * g1 * c1 + g2 * c;
    }
}

/// The step of the one-sided differences that give the reactions' derivatives (s).
const REACTION_DIFFERENCE: f64 = 1e-4;

/// The STA of `part` of the cycle at `t`: in double stance rising linearly over the part from 0
/// to 1 (clamped), else 0. Unlike the events' own, it stays the part's at the part's end.
fn sta_in(motion: &Motion, part: CyclePhase, t: f64) -> f64 {
    let e = &motion.events;
    let s = t / motion.period;
    let ramp = |from: f64, to: f64| ((s - from) / (to - from)).clamp(0.0, 1.0);
    match part {
        CyclePhase::RightDoubleStance => ramp(0.0, e.left_toe_off),
        CyclePhase::LeftDoubleStance => ramp(e.left_heel_strike, e.right_toe_off),
        _ => 0.0,
    }
}

fn xyz() -> AxisSeq {
    AxisSeq::parse("XYZ").expect("XYZ is an axis sequence")
}

/// The root in one phase's kinematics: every DOF's state, and the root's rotation (ground <-
/// root), position (ground frame), and angular velocity, angular acceleration, velocity and
/// acceleration less gravity (root frame).
struct RootState {
    /// Per rollover foot: the stance phase's ground reaction (ground frame, moment about its
    /// origin).
    ground: Vec<Wrench<f64>>,
    joints: [Vec<f64>; 3],
    rotation: Matrix3<f64>,
    position: Vector3<f64>,
    motion: [Vector3<f64>; 4],
}

fn base_state(axes: &AxisSeq, s: &RootState, gravity: Vector3<f64>) -> Option<[[f64; 6]; 3]> {
    base_coordinates(axes, &s.rotation, s.position, s.motion, gravity)
}

/// The floating base's coordinates, velocities and accelerations (translations in the ground
/// frame, then the XYZ rotation angles) that put the root at `position` with `rotation`
/// (ground <- root), angular velocity `w` and acceleration `dw`, velocity `v` and
/// acceleration less gravity `a` (all four in the root frame, as the recursion's
/// `BodyMotion` has them); `None` at gimbal lock, or if `rotation` is not a rotation.
pub fn base_coordinates(
    axes: &AxisSeq,
    rotation: &Matrix3<f64>,
    position: Vector3<f64>,
    [w, dw, v, a]: [Vector3<f64>; 4],
    gravity: Vector3<f64>,
) -> Option<[[f64; 6]; 3]> {
    let rotation = *rotation;
    let angles = tait_bryan(&rotation, [0, 1, 2])?;
    let at =
        |qd: [f64; 3], qdd: [f64; 3]| rotation_joint(axes, Vector3::zeros(), &angles, &qd, &qdd);
    let still = at([0.0; 3], [0.0; 3]);
    if (still.rotation - rotation).norm() > 1e-9 {
        return None;
    }
    let lu = Matrix3::from_columns(&still.axes).lu();
    let rates = lu.solve(&(rotation * w))?;
    let rates = [rates.x, rates.y, rates.z];
    let bias = at(rates, [0.0; 3]).dw;
    let accel = lu.solve(&(rotation * dw - bias))?;
    let (p, pd, pdd) = (position, rotation * v, rotation * a + gravity);
    Some([
        [p.x, p.y, p.z, angles[0], angles[1], angles[2]],
        [pd.x, pd.y, pd.z, rates[0], rates[1], rates[2]],
        [pdd.x, pdd.y, pdd.z, accel.x, accel.y, accel.z],
    ])
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_quintic_pieces_reproduce_a_quintic_exactly() {
        // A quintic through three samples: every piece is exact.
        let f = |t: f64| {
            [
                1.0 - 2.0 * t + 0.5 * t.powi(3) - 0.7 * t.powi(5),
                -2.0 + 1.5 * t * t - 3.5 * t.powi(4),
                3.0 * t - 14.0 * t.powi(3),
            ]
        };
        let times = vec![0.0, 0.4, 1.1];
        let (mut q, mut qd, mut qdd) = (vec![], vec![], vec![]);
        for &t in &times {
            let [a, b, c] = f(t);
            q.push(a);
            qd.push(b);
            qdd.push(c);
        }
        let r = ReferenceMotion::new(1, times, q, qd, qdd).unwrap();
        for k in 0..=50 {
            let t = 1.1 * k as f64 / 50.0;
            let (mut a, mut b, mut c) = ([0.0], [0.0], [0.0]);
            r.at(t, &mut a, &mut b, &mut c);
            let [x, y, z] = f(t);
            assert!((a[0] - x).abs() < 1e-13, "q at {t}");
            assert!((b[0] - y).abs() < 1e-12, "qd at {t}");
            assert!((c[0] - z).abs() < 1e-11, "qdd at {t}");
        }
    }

    #[test]
    fn bad_samples_are_refused_with_the_place() {
        let e = ReferenceMotion::new(1, vec![0.0, 0.0], vec![0.0; 2], vec![0.0; 2], vec![0.0; 2])
            .unwrap_err();
        assert!(e.to_string().contains("must increase"), "{e}");
        let e = ReferenceMotion::new(
            2,
            vec![0.0, 1.0],
            vec![0.0, 0.0, f64::NAN, 0.0],
            vec![0.0; 4],
            vec![0.0; 4],
        )
        .unwrap_err();
        assert!(e.to_string().contains("q of sample 1 (DOF 0)"), "{e}");
    }
}
