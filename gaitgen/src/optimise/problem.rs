//! Gait optimisation as a nonlinear program: an objective over a cycle, constraints as
//! residual vectors, and exact gradients of both with respect to the cycle's free Fourier
//! coefficients ([`super::parameters::Parameters`]).
//!
//! Every value is a function of the evaluated cycle (per-sample loads, states and frames, and
//! the frames at the heel strikes). Each objective term and each constraint row knows its
//! partial derivatives with respect to those results; the gradient of any combination
//! `f + sum_j y_j c_j` is then one reverse pass ([`crate::cycle::Evaluator::pullback`]), which
//! is what the augmented-Lagrangian solver asks for.
//!
//! Constraints are divided by their tolerances, so a scaled violation below 1 is within
//! tolerance for every kind.

use nalgebra::Vector3;

use super::parameters::Parameters;
use super::solver::Nlp;
use super::tracking::{Tracked, Tracking, heading, pitch};
use crate::cycle::evaluate::foot_height_partials;
use crate::cycle::gradient::{
    FRAME_VALUES_PER_FRAME, MotionGradient, Seed, frame_value_count, pull_track,
};
use crate::cycle::motion::dof_axis;
use crate::cycle::{CycleGradient, CyclePhase, Evaluator, Frame, Motion};
use crate::dynamics::Numbers;
use crate::dynamics::rollover::Profile;
use crate::model::{DofOwner, Model};
use crate::table::output_count;

/// Standard gravity (m/s^2), for body weights.
const G: f64 = 9.81;

/// Power (W/kg) below which the work terms are smoothed: `max(p, 0)` becomes
/// `(p + sqrt(p^2 + e^2) - e) / 2` and `|p|` becomes `sqrt(p^2 + e^2) - e`, so that their
/// gradients exist where a joint's power changes sign (or stays zero, as for a joint that does
/// not move).
pub const WORK_SMOOTHING: f64 = 1e-3;

/// A joint power's work rate (smoothed, see [`WORK_SMOOTHING`]) and its derivative.
fn smooth_work(p: f64, positive: bool) -> (f64, f64) {
    let e = WORK_SMOOTHING;
    let r = (p * p + e * e).sqrt();
    if positive {
        (0.5 * (p + r - e), 0.5 * (1.0 + p / r))
    } else {
        (r - e, p / r)
    }
}

/// One sample as a user-defined objective sees it.
#[derive(Clone, Copy, Debug)]
pub struct SampleView<'a> {
    /// Seconds into the cycle.
    pub time: f64,
    /// The model's phase.
    pub phase: usize,
    pub q: &'a [f64],
    pub qd: &'a [f64],
    pub qdd: &'a [f64],
    /// In the order of [`crate::table::output_columns`].
    pub loads: &'a [f64],
}

/// Where a user-defined objective writes its partial derivatives for one sample (added to;
/// the same layouts as [`SampleView`]).
#[derive(Debug)]
pub struct SamplePartials<'a> {
    pub q: &'a mut [f64],
    pub qd: &'a mut [f64],
    pub qdd: &'a mut [f64],
    pub loads: &'a mut [f64],
}

/// A user-defined objective: a sum over samples of a function of each sample, with its exact
/// partial derivatives. The cycle's objective adds `dt * cost` per sample (an integral over
/// the cycle).
pub trait SampleCost {
    /// The cost of one sample; adds its partial derivatives into `partials` (or leaves them if
    /// `partials` is `None`).
    fn cost(&self, sample: &SampleView<'_>, partials: Option<&mut SamplePartials<'_>>) -> f64;
}

/// A closure `|sample, partials| -> cost` is a [`SampleCost`].
impl<F> SampleCost for F
where
    F: Fn(&SampleView<'_>, Option<&mut SamplePartials<'_>>) -> f64,
{
    fn cost(&self, sample: &SampleView<'_>, partials: Option<&mut SamplePartials<'_>>) -> f64 {
        self(sample, partials)
    }
}

/// One term of an objective. Integrals over the cycle are sums over samples times the sample
/// interval; loads enter per kilogram of body mass (Nm/kg, W/kg), so the figures compare across
/// bodies.
pub enum Term {
    /// `integral sum_d w_d (tau_d / m)^2 dt`, weights per DOF (`None`: 1 for every joint DOF,
    /// 0 for the rollover DOF, whose generalised force no muscle supplies).
    SquaredTorques(Option<Vec<f64>>),
    /// `integral sum_j w_j |M_j / m|^2 dt` over the 3D joint moments (weights per joint).
    SquaredJointMoments(Option<Vec<f64>>),
    /// `integral sum_d max(tau_d qd_d, 0) / m dt`: positive mechanical work of the joints (J/kg;
    /// smoothed, [`WORK_SMOOTHING`]).
    PositiveWork,
    /// `integral sum_d |tau_d qd_d| / m dt`: total absolute work of the joints (J/kg; smoothed).
    AbsoluteWork,
    /// The largest total vertical ground reaction over the cycle, in body weights.
    PeakGroundReaction,
    /// Squared deviations from reference curves, averaged over the cycle
    /// ([`super::tracking`]): joint angles, loads, the pelvis's orientation.
    Tracking(Tracking),
    /// A user-defined cost per sample.
    Custom(Box<dyn SampleCost + Send + Sync>),
}

impl std::fmt::Debug for Term {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Term::SquaredTorques(w) => write!(f, "SquaredTorques({w:?})"),
            Term::SquaredJointMoments(w) => write!(f, "SquaredJointMoments({w:?})"),
            Term::PositiveWork => write!(f, "PositiveWork"),
            Term::AbsoluteWork => write!(f, "AbsoluteWork"),
            Term::PeakGroundReaction => write!(f, "PeakGroundReaction"),
            Term::Tracking(t) => write!(f, "Tracking({} targets)", t.targets.len()),
            Term::Custom(_) => write!(f, "Custom(..)"),
        }
    }
}

/// A weighted sum of terms.
#[derive(Debug, Default)]
pub struct Objective {
    pub terms: Vec<(f64, Term)>,
}

impl Objective {
    /// The effort measure of the seed papers: the integral of the squared joint torques.
    pub fn effort() -> Objective {
        Objective {
            terms: vec![(1.0, Term::SquaredTorques(None))],
        }
    }

    pub fn with(mut self, weight: f64, term: Term) -> Objective {
        self.terms.push((weight, term));
        self
    }
}

/// Which constraints hold, and their tolerances (each residual is divided by its tolerance).
#[derive(Clone, Debug, PartialEq)]
pub struct Constraints {
    /// At both heel strikes the root's frame from the old and the new stance foot agrees:
    /// height of the step (m), orientation (rad), velocity (m/s), angular velocity (rad/s).
    pub consistency: Option<[f64; 4]>,
    /// In double stance the foot that does not root the kinematics is on the ground (its
    /// height, m).
    pub contact: Option<f64>,
    /// The swing foot's height: at least 0 all along the swing, and at least `min` in the
    /// middle half of it: `(min, tolerance)` in m.
    pub clearance: Option<(f64, f64)>,
    /// Every foot on the ground is pressed onto it: vertical reaction at least 0 (tolerance in
    /// N).
    pub unilateral: Option<f64>,
    /// The ground reaction stays in the friction cone: `mu fz - |f_horizontal| >= 0`
    /// (`(mu, tolerance in N)`).
    pub friction: Option<(f64, f64)>,
    /// Stride length, the sum of both steps (`(m, tolerance m)`).
    pub stride: Option<(f64, f64)>,
    /// Walking speed, stride over period (`(m/s, tolerance m/s)`).
    pub speed: Option<(f64, f64)>,
    /// Step width at both heel strikes (the new stance foot lies this far to its side of the
    /// old one, or more): `(m, tolerance m)`.
    pub step_width: Option<(f64, f64)>,
    /// Every joint DOF stays within its range of motion at every sample.
    pub range_of_motion: Option<RangeOfMotion>,
    /// At both heel strikes the total ground reaction is the same computed from the old stance
    /// (single stance) and from the new (double stance at STA 0): its force and its moment
    /// about the root's origin (`(tolerance N, tolerance N m)`). Consistency of positions and
    /// velocities leaves the accelerations free; this holds them, since the whole body's
    /// momentum rate is its (positive definite) composite inertia times the root's
    /// acceleration, so no joint load jumps at heel strike.
    pub strike_reaction: Option<(f64, f64)>,
}

/// Joint ranges of motion, as limits on each joint DOF's angle from the zero (standing) pose:
/// by the axis a DOF turns about, and per DOF by name where given.
#[derive(Clone, Debug, PartialEq)]
pub struct RangeOfMotion {
    /// `(lowest, highest)` angle (rad) about X, Y and Z.
    pub by_axis: [(f64, f64); 3],
    /// Per DOF name: `(lowest, highest)` (rad), instead of its axis's.
    pub dofs: Vec<(String, f64, f64)>,
    /// rad.
    pub tolerance: f64,
}

impl RangeOfMotion {
    /// For walking: by axis, +-90 degrees about X (flexion and extension), +-25 degrees about Y
    /// and Z (ab/adduction, axial rotation; normal walking uses about half of that); and, for
    /// DOFs named `*hip_x`, `*knee_x` and `*ankle_x` (the convention of the default model:
    /// positive X turns a segment's forward axis up), the anatomical ranges: hip flexion to 120
    /// and extension to 30 degrees, knee flexion to 140 and extension to 5, ankle dorsiflexion
    /// to 20 and plantarflexion to 50. Without limits an effort-minimal gait walks by twisting
    /// its hips and trunk, or by hyperextending its knees, far beyond what joints allow.
    pub fn walking() -> RangeOfMotion {
        let deg = f64::to_radians;
        let (x, yz) = (deg(90.0), deg(25.0));
        RangeOfMotion {
            by_axis: [(-x, x), (-yz, yz), (-yz, yz)],
            dofs: vec![
                ("*hip_x".into(), deg(-30.0), deg(120.0)),
                ("*knee_x".into(), deg(-140.0), deg(5.0)),
                ("*ankle_x".into(), deg(-50.0), deg(20.0)),
            ],
            tolerance: 0.01,
        }
    }

    /// Per model DOF, its limits (`None` for the rollover DOF). A name in `dofs` starting with
    /// `*` matches every DOF whose name ends with the rest.
    pub fn limits(&self, model: &Model) -> Vec<Option<(f64, f64)>> {
        (0..model.dofs.len())
            .map(|d| {
                // A floating base is idle in a cycle's phases: no limits to keep.
                if matches!(model.dofs[d].owner, DofOwner::Floating { .. }) {
                    return None;
                }
                let axis = dof_axis(model, d)?;
                let name = &model.dofs[d].name;
                let named = self
                    .dofs
                    .iter()
                    .find(|(n, _, _)| match n.strip_prefix('*') {
                        Some(suffix) => name.ends_with(suffix),
                        None => n == name,
                    });
                Some(match named {
                    Some(&(_, lo, hi)) => (lo, hi),
                    None => self.by_axis[axis as usize],
                })
            })
            .collect()
    }
}

impl Default for Constraints {
    fn default() -> Constraints {
        Constraints {
            consistency: Some([1e-3, 0.01, 0.01, 0.02]),
            contact: Some(2e-3),
            clearance: Some((0.01, 1e-3)),
            unilateral: Some(1.0),
            friction: Some((0.8, 1.0)),
            stride: None,
            speed: None,
            step_width: Some((0.1, 5e-3)),
            range_of_motion: Some(RangeOfMotion::walking()),
            strike_reaction: Some((5.0, 1.0)),
        }
    }
}

impl Constraints {
    /// No constraints at all.
    pub fn none() -> Constraints {
        Constraints {
            consistency: None,
            contact: None,
            clearance: None,
            unilateral: None,
            friction: None,
            stride: None,
            speed: None,
            step_width: None,
            range_of_motion: None,
            strike_reaction: None,
        }
    }
}

/// One side of a heel strike: the state in the phase before or after, its loads, and the
/// cotangents of those loads.
#[derive(Clone, Debug, Default)]
struct StrikeSide {
    phase: usize,
    part: Option<CyclePhase>,
    q: Vec<f64>,
    qd: Vec<f64>,
    qdd: Vec<f64>,
    loads: Vec<f64>,
    bar: Vec<f64>,
}

/// What one constraint row is.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Row {
    /// Heel strike `k` (0 right, 1 left): step height.
    StepHeight(usize),
    /// Heel strike `k`, axis: orientation, velocity, angular velocity differences.
    Orientation(usize, usize),
    Velocity(usize, usize),
    AngularVelocity(usize, usize),
    Stride,
    Speed,
    /// Sample `i`: the height of the foot that does not root the kinematics, in double stance.
    Contact(usize),
    /// Sample `i`: the swing foot's height above `min` (m).
    Clearance(usize, f64),
    /// Sample `i`, foot `f`: vertical ground reaction.
    Unilateral(usize, usize),
    /// Sample `i`, foot `f`: friction cone.
    Friction(usize, usize, f64),
    /// Heel strike `k`: step width above the minimum (m).
    StepWidth(usize, f64),
    /// Sample `i`, DOF `d`: distance to its lower (`false`) or upper (`true`) limit (rad).
    Range(usize, usize, bool, f64),
    /// Heel strike `k`, axis: the total ground reaction force, old stance minus new (N).
    StrikeForce(usize, usize),
    /// Heel strike `k`, axis: its moment about the root's origin, old minus new (N m).
    StrikeMoment(usize, usize),
}

impl Row {
    pub fn is_equality(&self) -> bool {
        matches!(
            self,
            Row::StepHeight(_)
                | Row::Orientation(..)
                | Row::Velocity(..)
                | Row::AngularVelocity(..)
                | Row::Stride
                | Row::Speed
                | Row::Contact(_)
                | Row::StrikeForce(..)
                | Row::StrikeMoment(..)
        )
    }

    /// A short description, for reports: `"orientation x at left heel strike"`.
    pub fn describe(&self) -> String {
        let strike = |k: usize| if k == 0 { "right" } else { "left" };
        let axis = |a: usize| ["x", "y", "z"][a.min(2)];
        match *self {
            Row::StepHeight(k) => format!("step height at {} heel strike", strike(k)),
            Row::Orientation(k, a) => {
                format!("orientation {} at {} heel strike", axis(a), strike(k))
            }
            Row::Velocity(k, a) => format!("velocity {} at {} heel strike", axis(a), strike(k)),
            Row::AngularVelocity(k, a) => {
                format!("angular velocity {} at {} heel strike", axis(a), strike(k))
            }
            Row::Stride => "stride length".into(),
            Row::Speed => "walking speed".into(),
            Row::Contact(i) => format!("ground contact at sample {i}"),
            Row::Clearance(i, _) => format!("swing clearance at sample {i}"),
            Row::Unilateral(i, f) => format!("vertical reaction of foot {f} at sample {i}"),
            Row::Friction(i, f, _) => format!("friction cone of foot {f} at sample {i}"),
            Row::StepWidth(k, _) => format!("step width at {} heel strike", strike(k)),
            Row::StrikeForce(k, a) => {
                format!(
                    "ground reaction {} jump at {} heel strike",
                    axis(a),
                    strike(k)
                )
            }
            Row::StrikeMoment(k, a) => format!(
                "ground reaction moment {} jump at {} heel strike",
                axis(a),
                strike(k)
            ),
            Row::Range(i, d, upper, _) => format!(
                "{} limit of DOF {d} at sample {i}",
                if upper { "upper" } else { "lower" }
            ),
        }
    }
}

/// A gait optimisation over the free coefficients of a cycle.
pub struct GaitProblem<M: CycleGradient> {
    model: M,
    motion: Motion,
    parameters: Parameters,
    objective: Objective,
    constraints: Constraints,
    /// Runs with residuals: its heel-strike frames and rolling ranges feed the constraints.
    evaluator: Evaluator,
    rows: Vec<(Row, f64)>,
    equalities: usize,
    profiles: Vec<Profile<f64>>,
    mass: f64,
    seed: Seed,
    grad: MotionGradient,
    frames: Vec<Frame>,
    /// A user-defined cost's partials of one sample: q, qd, qdd, loads.
    partials: [Vec<f64>; 4],
    /// Per heel strike, before and after: the state at the strike (q, qd, qdd), its loads and
    /// their cotangents (for [`Constraints::strike_reaction`]).
    strikes: [[StrikeSide; 2]; 2],
    /// Where the last evaluation was, and its objective.
    at: Vec<f64>,
    objective_value: f64,
    evaluations: usize,
}

/// A gait problem that cannot be posed.
#[derive(Clone, Debug, PartialEq)]
pub enum ProblemError {
    /// The motion was bound to another model (its DOFs, feet or phases do not fit).
    MotionDoesNotFit,
    /// Fewer samples than the four a cycle needs (two per half, for each stance).
    TooFewSamples(usize),
    /// The parameters are of another cycle (their count differs from the motion's tracks).
    ParametersDoNotFit,
}

impl std::fmt::Display for ProblemError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            ProblemError::MotionDoesNotFit => {
                write!(
                    f,
                    "the motion was bound to another model than the problem's"
                )
            }
            ProblemError::TooFewSamples(n) => {
                write!(f, "a cycle needs at least 4 samples, not {n}")
            }
            ProblemError::ParametersDoNotFit => {
                write!(f, "the parameters belong to another cycle than the motion")
            }
        }
    }
}

impl std::error::Error for ProblemError {}

impl<M: CycleGradient> GaitProblem<M> {
    /// A problem over the free coefficients of `parameters` of `motion` (bound to `model`'s
    /// model) with `samples` samples per cycle.
    pub fn new(
        model: M,
        motion: Motion,
        parameters: Parameters,
        objective: Objective,
        constraints: Constraints,
        samples: usize,
    ) -> Result<GaitProblem<M>, ProblemError> {
        let m: Model = model.model().clone();
        if samples < 4 {
            return Err(ProblemError::TooFewSamples(samples));
        }
        let fits = motion.dofs.len() == m.dofs.len()
            && motion.rollover < m.dofs.len()
            && motion.feet.iter().all(|&f| f < m.rollover.feet.len())
            && motion.phases.phases.iter().all(|&p| p < m.phases.len());
        if !fits {
            return Err(ProblemError::MotionDoesNotFit);
        }
        if parameters.values(&motion).iter().any(|v| v.is_nan()) {
            return Err(ProblemError::ParametersDoNotFit);
        }
        let evaluator = Evaluator::new(&m, samples, motion.max_order());
        let frames = vec![Frame::REST; 1 + m.rollover.feet.len()];
        let numbers = Numbers::new(&m, |v| v.nominal(&m));
        let mut p = GaitProblem {
            rows: Vec::new(),
            equalities: 0,
            profiles: numbers.profiles,
            mass: m.total_mass(),
            seed: Seed::new(&m, samples),
            grad: MotionGradient::zeros(&motion),
            frames,
            partials: [
                vec![0.0; m.dofs.len()],
                vec![0.0; m.dofs.len()],
                vec![0.0; m.dofs.len()],
                vec![0.0; output_count(&m)],
            ],
            strikes: Default::default(),
            at: Vec::new(),
            objective_value: f64::NAN,
            evaluations: 0,
            model,
            motion,
            parameters,
            objective,
            constraints,
            evaluator,
        };
        p.evaluator.run(&p.motion, &mut p.model);
        p.run_strikes();
        p.rows = p.make_rows();
        p.equalities = p.rows.iter().filter(|(r, _)| r.is_equality()).count();
        Ok(p)
    }

    /// The evaluated cycle of the last evaluation.
    pub fn evaluator(&self) -> &Evaluator {
        &self.evaluator
    }

    /// The motion at the last evaluation.
    pub fn motion(&self) -> &Motion {
        &self.motion
    }

    pub fn parameters(&self) -> &Parameters {
        &self.parameters
    }

    /// How many times the cycle was run.
    pub fn evaluations(&self) -> usize {
        self.evaluations
    }

    /// The constraint rows with their tolerances, equalities first. Which samples are in
    /// swing or double stance follows from the events, which the optimisation does not move.
    fn make_rows(&self) -> Vec<(Row, f64)> {
        let c = &self.constraints;
        let ev = &self.evaluator;
        let mut rows = Vec::new();
        if let Some([step, orientation, velocity, angular]) = c.consistency {
            for k in 0..2 {
                rows.push((Row::StepHeight(k), step));
                for a in 0..3 {
                    rows.push((Row::Orientation(k, a), orientation));
                    rows.push((Row::Velocity(k, a), velocity));
                    rows.push((Row::AngularVelocity(k, a), angular));
                }
            }
        }
        if let Some((force, moment)) = c.strike_reaction {
            for k in 0..2 {
                rows.extend((0..3).map(|a| (Row::StrikeForce(k, a), force)));
                rows.extend((0..3).map(|a| (Row::StrikeMoment(k, a), moment)));
            }
        }
        if let Some((_, tol)) = c.stride {
            rows.push((Row::Stride, tol));
        }
        if let Some((_, tol)) = c.speed {
            rows.push((Row::Speed, tol));
        }
        if let Some((min, tol)) = c.step_width {
            rows.extend([0, 1].map(|k| (Row::StepWidth(k, min), tol)));
        }
        if let Some(rom) = &c.range_of_motion {
            let limits = rom.limits(self.model.model());
            for i in 0..ev.samples() {
                for (d, limits) in limits.iter().enumerate() {
                    if let Some((lo, hi)) = *limits
                        && d != self.motion.rollover
                    {
                        rows.push((Row::Range(i, d, false, lo), rom.tolerance));
                        rows.push((Row::Range(i, d, true, hi), rom.tolerance));
                    }
                }
            }
        }
        let samples = ev.samples();
        let double = |i: usize| {
            matches!(
                ev.part[i],
                CyclePhase::RightDoubleStance | CyclePhase::LeftDoubleStance
            )
        };
        if let Some(tol) = c.contact {
            rows.extend(
                (0..samples)
                    .filter(|&i| double(i))
                    .map(|i| (Row::Contact(i), tol)),
            );
        }
        if let Some((min, tol)) = c.clearance {
            // Each run of swing samples; the middle half of it must clear `min`.
            let mut i = 0;
            while i < samples {
                if double(i) {
                    i += 1;
                    continue;
                }
                let start = i;
                while i < samples && !double(i) && ev.part[i] == ev.part[start] {
                    i += 1;
                }
                let len = i - start;
                for j in start..i {
                    let middle = (j - start) * 4 >= len && (j - start) * 4 < 3 * len;
                    rows.push((Row::Clearance(j, if middle { min } else { 0.0 }), tol));
                }
            }
        }
        let motion = &self.motion;
        for i in 0..samples {
            let feet: &[usize] = if double(i) {
                &motion.feet
            } else if ev.part[i].right_stance() {
                &motion.feet[..1]
            } else {
                &motion.feet[1..]
            };
            for &f in feet {
                if let Some(tol) = c.unilateral {
                    rows.push((Row::Unilateral(i, f), tol));
                }
                if let Some((mu, tol)) = c.friction {
                    rows.push((Row::Friction(i, f, mu), tol));
                }
            }
        }
        rows.sort_by_key(|(r, _)| !r.is_equality());
        rows
    }

    /// The constraint rows and their tolerances, in the order of the constraint vector.
    pub fn rows(&self) -> &[(Row, f64)] {
        &self.rows
    }

    fn dt(&self) -> f64 {
        self.motion.period / self.evaluator.samples() as f64
    }

    fn grf_index(&self, foot: usize, axis: usize) -> usize {
        let m = self.model.model();
        m.dofs.len() + 6 * m.joints().count() + 3 * foot + axis
    }

    /// Runs the cycle at `x` (with its residuals: the frames at the heel strikes and the
    /// rolling ranges the constraints read).
    fn run(&mut self, x: &[f64]) {
        self.parameters.apply(x, &mut self.motion);
        self.evaluator.run(&self.motion, &mut self.model);
        self.run_strikes();
        self.at = x.to_vec();
        self.evaluations += 1;
    }

    /// The states and loads on both sides of both heel strikes (when the strike reaction is
    /// constrained).
    fn run_strikes(&mut self) {
        if self.constraints.strike_reaction.is_none() {
            return;
        }
        let model = self.model.model();
        let (n, m) = (model.dofs.len(), output_count(model));
        for (k, (fraction, old, new)) in self.motion.heel_strikes().into_iter().enumerate() {
            let t = fraction * self.motion.period;
            for (side, part) in [old, new].into_iter().enumerate() {
                let s = &mut self.strikes[k][side];
                for v in [&mut s.q, &mut s.qd, &mut s.qdd] {
                    v.resize(n, 0.0);
                }
                s.loads.resize(m, 0.0);
                s.bar.resize(m, 0.0);
                s.part = Some(part);
                s.phase = self.motion.phases.phase(part);
                self.motion
                    .state_in(part, t, &mut s.q, &mut s.qd, &mut s.qdd);
                // The new stance's share starts at 0 (double stance at STA 0).
                self.model
                    .loads(s.phase, &s.q, &s.qd, &s.qdd, 0.0, &mut s.loads);
            }
        }
    }

    /// The total ground reaction force and its moment about the root's origin, on one side of
    /// heel strike `k`.
    fn strike_wrench(&self, k: usize, side: usize) -> (Vector3<f64>, Vector3<f64>) {
        let feet = self.model.model().rollover.feet.len();
        let loads = &self.strikes[k][side].loads;
        let (mut f, mut g) = (Vector3::zeros(), Vector3::zeros());
        for foot in 0..feet {
            for a in 0..3 {
                f[a] += loads[self.grf_index(foot, a)];
                g[a] += loads[self.grf_index(foot, a) + 3 * feet];
            }
        }
        let p = self.evaluator.strike_frames[k][side][0].position;
        (f, g - p.cross(&f))
    }

    /// The objective of the last run; with `seed`, its partials are added into it.
    fn objective_of_run(&mut self, weight: f64, mut seed: Option<&mut Seed>) -> f64 {
        let ev = &self.evaluator;
        let model = self.model.model();
        let (n, m) = (model.dofs.len(), output_count(model));
        let (dt, mass) = (self.dt(), self.mass);
        let rollover = self.motion.rollover;
        let mut total = 0.0;
        for (w, term) in &self.objective.terms {
            let w = w * weight;
            let mut value = 0.0;
            match term {
                Term::SquaredTorques(weights) => {
                    for i in 0..ev.samples() {
                        let loads = ev.sample_loads(i);
                        for (d, load) in loads.iter().enumerate().take(n) {
                            let wd = match weights {
                                Some(v) => v.get(d).copied().unwrap_or(0.0),
                                None => f64::from(u8::from(d != rollover)),
                            };
                            let tau = load / mass;
                            value += wd * tau * tau * dt;
                            if let Some(s) = seed.as_deref_mut() {
                                s.loads[i * m + d] += w * 2.0 * wd * tau * dt / mass;
                            }
                        }
                    }
                }
                Term::SquaredJointMoments(weights) => {
                    let joints = model.joints().count();
                    let base = n + 3 * joints;
                    for i in 0..ev.samples() {
                        let loads = ev.sample_loads(i);
                        for j in 0..joints {
                            let wj = weights
                                .as_ref()
                                .map_or(1.0, |v| v.get(j).copied().unwrap_or(0.0));
                            for a in 0..3 {
                                let k = base + 3 * j + a;
                                let x = loads[k] / mass;
                                value += wj * x * x * dt;
                                if let Some(s) = seed.as_deref_mut() {
                                    s.loads[i * m + k] += w * 2.0 * wj * x * dt / mass;
                                }
                            }
                        }
                    }
                }
                Term::PositiveWork | Term::AbsoluteWork => {
                    let positive = matches!(term, Term::PositiveWork);
                    for i in 0..ev.samples() {
                        let (_, qd, _) = ev.state(i);
                        let loads = ev.sample_loads(i);
                        for d in (0..n).filter(|&d| d != rollover) {
                            let p = loads[d] * qd[d] / mass;
                            let (v, slope) = smooth_work(p, positive);
                            value += v * dt;
                            if let Some(s) = seed.as_deref_mut() {
                                s.loads[i * m + d] += w * slope * qd[d] * dt / mass;
                                s.qd[i * n + d] += w * slope * loads[d] * dt / mass;
                            }
                        }
                    }
                }
                Term::PeakGroundReaction => {
                    let weight_n = mass * G;
                    let feet = model.rollover.feet.len();
                    let mut best = (f64::NEG_INFINITY, 0);
                    for i in 0..ev.samples() {
                        let loads = ev.sample_loads(i);
                        let fz: f64 = (0..feet).map(|f| loads[self.grf_index(f, 2)]).sum();
                        if fz > best.0 {
                            best = (fz, i);
                        }
                    }
                    value = best.0 / weight_n;
                    if let Some(s) = seed.as_deref_mut() {
                        for f in 0..feet {
                            s.loads[best.1 * m + self.grf_index(f, 2)] += w / weight_n;
                        }
                    }
                }
                Term::Tracking(tracking) => {
                    let fv = frame_value_count(model);
                    let samples = ev.samples();
                    let per = 1.0 / samples as f64;
                    for i in 0..samples {
                        let f = ev.time[i] / self.motion.period;
                        let (q, _, _) = ev.state(i);
                        let loads = ev.sample_loads(i);
                        let r = &ev.root[i].rotation;
                        for t in &tracking.targets {
                            let x = match t.tracked {
                                Tracked::Angle(d) => q[d],
                                Tracked::Load { column, scale } => loads[column] * scale,
                                Tracked::RootPitch => pitch(r[(2, 1)]).0,
                                Tracked::RootHeading => heading(r[(0, 1)], r[(1, 1)]).0,
                            };
                            let e = x - t.reference.at(f);
                            value += t.weight * e * e * per;
                            let Some(s) = seed.as_deref_mut() else {
                                continue;
                            };
                            let g = w * 2.0 * t.weight * e * per;
                            // Rotation entry (row, column) of the root's frame values.
                            let at = |row: usize, col: usize| i * fv + 3 + 3 * row + col;
                            match t.tracked {
                                Tracked::Angle(d) => s.q[i * n + d] += g,
                                Tracked::Load { column, scale } => {
                                    s.loads[i * m + column] += g * scale;
                                }
                                Tracked::RootPitch => s.frames[at(2, 1)] += g * pitch(r[(2, 1)]).1,
                                Tracked::RootHeading => {
                                    let (_, [d01, d11]) = heading(r[(0, 1)], r[(1, 1)]);
                                    s.frames[at(0, 1)] += g * d01;
                                    s.frames[at(1, 1)] += g * d11;
                                }
                            }
                        }
                    }
                }
                Term::Custom(cost) => {
                    for i in 0..ev.samples() {
                        let (q, qd, qdd) = ev.state(i);
                        let view = SampleView {
                            time: ev.time[i],
                            phase: ev.phase[i],
                            q,
                            qd,
                            qdd,
                            loads: ev.sample_loads(i),
                        };
                        let c = match seed.as_deref_mut() {
                            Some(s) => {
                                // The cost's partials into scratch, then scaled by w dt.
                                let [pq, pqd, pqdd, pl] = &mut self.partials;
                                for v in [&mut *pq, &mut *pqd, &mut *pqdd, &mut *pl] {
                                    v.fill(0.0);
                                }
                                let c = cost.cost(
                                    &view,
                                    Some(&mut SamplePartials {
                                        q: pq,
                                        qd: pqd,
                                        qdd: pqdd,
                                        loads: pl,
                                    }),
                                );
                                let pairs = [
                                    (&mut s.q[i * n..(i + 1) * n], &*pq),
                                    (&mut s.qd[i * n..(i + 1) * n], &*pqd),
                                    (&mut s.qdd[i * n..(i + 1) * n], &*pqdd),
                                    (&mut s.loads[i * m..(i + 1) * m], &*pl),
                                ];
                                for (dst, src) in pairs {
                                    for (a, b) in dst.iter_mut().zip(src) {
                                        *a += w * dt * b;
                                    }
                                }
                                c
                            }
                            None => cost.cost(&view, None),
                        };
                        value += c * dt;
                    }
                }
            }
            total += w * value;
        }
        total
    }

    /// The root's frames before and after heel strike `k`.
    fn strike_roots(&self, k: usize) -> [&Frame; 2] {
        let f = &self.evaluator.strike_frames[k];
        [&f[0][0], &f[1][0]]
    }

    /// The scaled value of every row of the last run; with `seed` and multipliers `y`, adds
    /// `sum_j y_j dc_j` into the seed.
    fn constraints_of_run(&mut self, c: &mut [f64], mut seed: Option<(&mut Seed, &[f64])>) {
        let model = self.model.model();
        let (n, m, fv) = (
            model.dofs.len(),
            output_count(model),
            frame_value_count(model),
        );
        let period = self.motion.period;
        for (j, &(row, tol)) in self.rows.iter().enumerate() {
            let y = seed
                .as_ref()
                .map_or(0.0, |(_, y)| y.get(j).copied().unwrap_or(0.0));
            let scale = 1.0 / tol;
            let value = match row {
                Row::StepHeight(k) | Row::Velocity(k, _) | Row::AngularVelocity(k, _) => {
                    let (base, a) = match row {
                        Row::StepHeight(_) => (0, 2),
                        Row::Velocity(_, a) => (12, a),
                        Row::AngularVelocity(_, a) => (15, a),
                        _ => unreachable!("matched above"),
                    };
                    let [old, new] = self.strike_roots(k);
                    let pick = |f: &Frame| match base {
                        0 => f.position[a],
                        12 => f.velocity[a],
                        _ => f.angular_velocity[a],
                    };
                    if let Some((s, _)) = seed.as_mut() {
                        s.transitions[k][0][base + a] += y * scale;
                        s.transitions[k][1][base + a] -= y * scale;
                    }
                    pick(old) - pick(new)
                }
                Row::Orientation(k, a) => {
                    // skew(A^T B) / 2, rel_ij = sum_r A_ri B_rj.
                    let [old, new] = self.strike_roots(k);
                    let (ra, rb) = (old.rotation, new.rotation);
                    let (i1, j1) = [(2, 1), (0, 2), (1, 0)][a];
                    let rel =
                        |i: usize, j: usize| (0..3).map(|r| ra[(r, i)] * rb[(r, j)]).sum::<f64>();
                    if let Some((s, _)) = seed.as_mut() {
                        for r in 0..3 {
                            // d rel_ij / dA_ri = B_rj, / dB_rj = A_ri; the skew is
                            // (rel_{i1 j1} - rel_{j1 i1}) / 2.
                            let g = 0.5 * y * scale;
                            s.transitions[k][0][3 + 3 * r + i1] += g * rb[(r, j1)];
                            s.transitions[k][1][3 + 3 * r + j1] += g * ra[(r, i1)];
                            s.transitions[k][0][3 + 3 * r + j1] -= g * rb[(r, i1)];
                            s.transitions[k][1][3 + 3 * r + i1] -= g * ra[(r, j1)];
                        }
                    }
                    0.5 * (rel(i1, j1) - rel(j1, i1))
                }
                Row::Stride | Row::Speed => {
                    let target = match row {
                        Row::Stride => self.constraints.stride.map_or(0.0, |s| s.0),
                        _ => self.constraints.speed.map_or(0.0, |s| s.0),
                    };
                    let per = if row == Row::Stride {
                        1.0
                    } else {
                        1.0 / period
                    };
                    let mut stride = 0.0;
                    for k in 0..2 {
                        let [old, new] = self.strike_roots(k);
                        stride += old.position.y - new.position.y;
                        if let Some((s, _)) = seed.as_mut() {
                            s.transitions[k][0][1] += y * scale * per;
                            s.transitions[k][1][1] -= y * scale * per;
                        }
                    }
                    stride * per - target
                }
                Row::Contact(i) | Row::Clearance(i, _) => {
                    let ev = &self.evaluator;
                    let (q, qd, _) = ev.state(i);
                    self.model.frames(ev.phase[i], q, qd, &mut self.frames);
                    let other = usize::from(ev.part[i].right_stance());
                    let foot = self.motion.feet[other];
                    let rs = ev.rolling_samples[other];
                    let range = ev.rolling_range[other];
                    let (h, d_frame, d_range) =
                        foot_height_partials(&self.profiles[foot], &self.frames[1 + foot], range);
                    if let Some((s, _)) = seed.as_mut() {
                        let g = y * scale;
                        let at = i * fv + (1 + foot) * FRAME_VALUES_PER_FRAME;
                        for (k, d) in d_frame.iter().enumerate() {
                            s.frames[at + k] += g * d;
                        }
                        for (sample, d) in rs.iter().zip(d_range) {
                            if let Some(sample) = sample {
                                s.q[sample * n + self.motion.rollover] += g * d;
                            }
                        }
                    }
                    match row {
                        Row::Clearance(_, min) => h - min,
                        _ => h,
                    }
                }
                Row::StepWidth(k, min) => {
                    // Right heel strike: the right foot lies to the right (+x) of the left.
                    let side = if k == 0 { 1.0 } else { -1.0 };
                    let [old, new] = self.strike_roots(k);
                    if let Some((s, _)) = seed.as_mut() {
                        s.transitions[k][0][0] += y * scale * side;
                        s.transitions[k][1][0] -= y * scale * side;
                    }
                    side * (old.position.x - new.position.x) - min
                }
                Row::StrikeForce(k, a) | Row::StrikeMoment(k, a) => {
                    let moment = matches!(row, Row::StrikeMoment(..));
                    let mut value = 0.0;
                    for side in 0..2 {
                        let sign = if side == 0 { 1.0 } else { -1.0 };
                        let (f, mo) = self.strike_wrench(k, side);
                        value += sign * if moment { mo[a] } else { f[a] };
                        let Some((s, _)) = seed.as_mut() else {
                            continue;
                        };
                        let g = y * scale * sign;
                        if g == 0.0 {
                            continue;
                        }
                        // M = G - p x F: dM_a/dG = e_a, d(e_a . M)/dp = -(F x e_a),
                        // d(e_a . M)/dF = p x e_a.
                        let feet = self.model.model().rollover.feet.len();
                        let mut e = Vector3::zeros();
                        e[a] = g;
                        let (df, dp) = if moment {
                            let p = self.evaluator.strike_frames[k][side][0].position;
                            (p.cross(&e), -f.cross(&e))
                        } else {
                            (e, Vector3::zeros())
                        };
                        let first = self.grf_index(0, 0);
                        let bar = &mut self.strikes[k][side].bar;
                        for foot in 0..feet {
                            for b in 0..3 {
                                let c = first + 3 * foot + b;
                                bar[c] += df[b];
                                if moment && b == a {
                                    bar[c + 3 * feet] += g;
                                }
                            }
                        }
                        for b in 0..3 {
                            s.transitions[k][side][b] += dp[b];
                        }
                    }
                    value
                }
                Row::Range(i, d, upper, bound) => {
                    let q = self.evaluator.state(i).0[d];
                    let sign = if upper { -1.0 } else { 1.0 };
                    if let Some((s, _)) = seed.as_mut() {
                        s.q[i * n + d] += y * scale * sign;
                    }
                    sign * (q - bound)
                }
                Row::Unilateral(i, f) => {
                    let k = self.grf_index(f, 2);
                    if let Some((s, _)) = seed.as_mut() {
                        s.loads[i * m + k] += y * scale;
                    }
                    self.evaluator.sample_loads(i)[k]
                }
                Row::Friction(i, f, mu) => {
                    let loads = self.evaluator.sample_loads(i);
                    let [kx, ky, kz] = [0, 1, 2].map(|a| self.grf_index(f, a));
                    let h = Vector3::new(loads[kx], loads[ky], 0.0);
                    let norm = h.norm();
                    if let Some((s, _)) = seed.as_mut() {
                        let g = y * scale;
                        s.loads[i * m + kz] += g * mu;
                        if norm > 0.0 {
                            s.loads[i * m + kx] -= g * h.x / norm;
                            s.loads[i * m + ky] -= g * h.y / norm;
                        }
                    }
                    mu * loads[kz] - norm
                }
            };
            c[j] = value * scale;
        }
    }
}

impl<M: CycleGradient> GaitProblem<M> {
    /// Adds to the gradient the pullback of the heel strikes' load cotangents, through the
    /// model's vector-Jacobian product at each side's state and the series at the strike.
    fn pull_strikes(&mut self) {
        let n = self.model.model().dofs.len();
        let (mut qb, mut qdb, mut qddb) = (vec![0.0; n], vec![0.0; n], vec![0.0; n]);
        for (k, (fraction, _, _)) in self.motion.heel_strikes().into_iter().enumerate() {
            let t = fraction * self.motion.period;
            for side in 0..2 {
                let s = &self.strikes[k][side];
                let Some(part) = s.part else { continue };
                if s.bar.iter().all(|&x| x == 0.0) {
                    continue;
                }
                self.model.loads_vjp(
                    s.phase, &s.q, &s.qd, &s.qdd, 0.0, &s.bar, &mut qb, &mut qdb, &mut qddb,
                );
                for d in 0..n {
                    let (track, g) = match (&self.motion.dofs[d], self.grad.dofs[d].as_mut()) {
                        (Some(track), Some(g)) => (track, g),
                        _ => {
                            // The rollover DOF is the stance foot's ground angle.
                            let foot = usize::from(!part.right_stance());
                            (&self.motion.ground[foot], &mut self.grad.ground[foot])
                        }
                    };
                    pull_track(track, t, [qb[d], qdb[d], qddb[d]], g);
                }
            }
        }
    }
}

impl<M: CycleGradient> Nlp for GaitProblem<M> {
    fn dim(&self) -> usize {
        self.parameters.len()
    }

    fn equalities(&self) -> usize {
        self.equalities
    }

    fn inequalities(&self) -> usize {
        self.rows.len() - self.equalities
    }

    fn evaluate(&mut self, x: &[f64], c: &mut [f64]) -> f64 {
        self.run(x);
        self.objective_value = self.objective_of_run(1.0, None);
        self.constraints_of_run(c, None);
        self.objective_value
    }

    fn gradient(&mut self, x: &[f64], y: &[f64], grad: &mut [f64]) {
        if self.at != x {
            self.run(x);
        }
        let mut seed = std::mem::replace(&mut self.seed, Seed::new(self.model.model(), 0));
        seed.clear();
        for s in self.strikes.iter_mut().flatten() {
            s.bar.fill(0.0);
        }
        self.objective_of_run(1.0, Some(&mut seed));
        let mut c = vec![0.0; self.rows.len()];
        self.constraints_of_run(&mut c, Some((&mut seed, y)));
        self.evaluator
            .pullback(&self.motion, &mut self.model, &seed, &mut self.grad);
        self.pull_strikes();
        self.parameters.gradient(&self.grad, grad);
        self.seed = seed;
    }
}
