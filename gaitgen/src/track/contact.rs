//! Contact models in the tracking loop (seed 001, section 6.3): the loaded segments' ground
//! reactions as functions of the state, evaluated from each foot's pose and velocity by a
//! contact model ([`FootContact`]: the seed's volumetric [`PlanarFoot`] of eq. 18, or a set
//! of Hunt-Crossley [`Sphere`]s), instead of the reference's reactions held as functions of
//! time.
//!
//! [`ContactLoads`] evaluates the models on any scalar of the recursion ([`ContactScalar`]:
//! `f64`, and [`Dual`] for the exact Jacobians the implicit integrator uses), from a
//! segment's [`BodyMotion`] as the kinematics give it. The contact models work in gaitgen's
//! ground frame (X right, Y forward, Z up, the ground the plane `z = 0`); a model in
//! OpenSim's frame (X forward, Y up, Z right: the seed's planar model) has its segments'
//! poses and the forces turned by the permutation of [`crate::model::GroundFrame::axes`], the
//! foot frames too (a foot's Y forward and Z up are its X and Y there).
//!
//! The pre-process ([`reaction_frames`], [`fit_soles`]): the reference's feet may penetrate
//! or float relative to a sole, so the sole is fitted first to the reactions of the
//! reference's inverse dynamics (the seed's pre-process), here to the whole ground reaction
//! the motion needs (the base's inverse-dynamics generalised forces turned into the wrench
//! that gives them), both feet sharing one sole: a trial carries no split of the reaction
//! between the feet in double stance.

use nalgebra::{Matrix3, Vector3};

use super::TrackError;
use super::plant::{InterpretedPlant, Plant};
use super::reference::ReferenceMotion;
use crate::contact::{
    BodyState, FeetFrame, FittedSole, FootFrame, Friction, Ground, PlanarFoot, SoleFit, Sphere,
    SphereFit, fit_planar_soles,
};
use crate::dynamics::rnea::BodyMotion;
use crate::dynamics::{Dual, Real, Wrench};
use crate::integrate::{lu_factor, lu_solve, off_diagonal};
use crate::model::Model;

/// The scalars a contact model is evaluated on: the recursion's, with what the force laws
/// need besides.
pub trait ContactScalar: Real {
    /// The value (the derivative dropped): what the laws' branches compare.
    fn value(self) -> f64;
    fn powf(self, p: f64) -> Self;
    fn atan(self) -> Self;
    fn sqrt(self) -> Self;
}

impl ContactScalar for f64 {
    fn value(self) -> f64 {
        self
    }
    fn powf(self, p: f64) -> f64 {
        f64::powf(self, p)
    }
    fn atan(self) -> f64 {
        f64::atan(self)
    }
    fn sqrt(self) -> f64 {
        f64::sqrt(self)
    }
}

impl ContactScalar for Dual {
    fn value(self) -> f64 {
        self.0
    }
    fn powf(self, p: f64) -> Dual {
        Dual(self.0.powf(p), p * self.0.powf(p - 1.0) * self.1)
    }
    fn atan(self) -> Dual {
        Dual(self.0.atan(), self.1 / (1.0 + self.0 * self.0))
    }
    fn sqrt(self) -> Dual {
        let s = self.0.sqrt();
        Dual(s, self.1 / (2.0 * s))
    }
}

/// One loaded segment's contact model.
#[derive(Clone, Debug, PartialEq)]
pub enum FootContact {
    /// The seed's volumetric planar foot (the model walks in gaitgen's Y-Z plane).
    Planar(PlanarFoot),
    /// Spheres fixed to the segment, their forces summed.
    Spheres(Vec<Sphere>),
}

/// The contact models of a plant's loaded segments, one per segment in the floating phase's
/// order, against the ground plane through the origin.
#[derive(Clone, Debug, PartialEq)]
pub struct ContactLoads {
    feet: Vec<FootContact>,
    /// The model's ground axes that play gaitgen's X, Y and Z.
    axes: [usize; 3],
    ground: Ground,
}

/// A body's pose and velocity (gaitgen's frame) on any scalar.
struct Body<S> {
    rotation: Matrix3<S>,
    position: Vector3<S>,
    velocity: Vector3<S>,
    angular: Vector3<S>,
}

impl<S: ContactScalar> Body<S> {
    fn point(&self, local: &Vector3<f64>) -> Vector3<S> {
        self.position + self.rotation * local.map(S::from_f64)
    }

    fn point_velocity(&self, point: &Vector3<S>) -> Vector3<S> {
        self.velocity + self.angular.cross(&(point - self.position))
    }
}

impl ContactLoads {
    /// The models `feet` of `model`'s loaded segments (one per load of the floating phase, in
    /// its order: [`InterpretedPlant::with_contact`] checks the count).
    pub fn new(model: &Model, feet: Vec<FootContact>) -> ContactLoads {
        ContactLoads {
            feet,
            axes: model.ground_frame.axes(),
            ground: Ground::default(),
        }
    }

    pub fn feet(&self) -> &[FootContact] {
        &self.feet
    }

    /// A segment's motion (model frame; velocities in the segment frame) in gaitgen's frame,
    /// the segment's own axes permuted as the ground's.
    fn body<S: ContactScalar>(&self, m: &BodyMotion<S>) -> Body<S> {
        let ax = self.axes;
        let v = m.rotation * m.v;
        let w = m.rotation * m.w;
        Body {
            rotation: Matrix3::from_fn(|i, j| m.rotation[(ax[i], ax[j])]),
            position: Vector3::from_fn(|k, _| m.position[ax[k]]),
            velocity: Vector3::from_fn(|k, _| v[ax[k]]),
            angular: Vector3::from_fn(|k, _| w[ax[k]]),
        }
    }

    /// A segment's state for the contact module's fits (gaitgen's frame).
    pub fn body_state(&self, m: &BodyMotion<f64>) -> BodyState {
        let b = self.body(m);
        BodyState {
            rotation: b.rotation,
            position: b.position,
            velocity: b.velocity,
            angular_velocity: b.angular,
        }
    }

    /// The load of foot `foot` (force, point of application, zero free torque; the model's
    /// ground frame) at the segment's motion `m`.
    pub fn load<S: ContactScalar>(&self, foot: usize, m: &BodyMotion<S>) -> [S; 9] {
        let body = self.body(m);
        let h = S::from_f64(self.ground.height);
        let (force, point) = match &self.feet[foot] {
            FootContact::Planar(f) => planar(f, &body, h),
            FootContact::Spheres(spheres) => {
                let mut force = Vector3::zeros();
                let mut moment = Vector3::zeros();
                for s in spheres {
                    let (f, p) = sphere(s, &body, h);
                    force += f;
                    moment += p.cross(&f);
                }
                // One force for all: at the point on the ground whose moment is the sum's
                // horizontal part (the spheres' points are on the ground; the vertical moment
                // left over is carried as a free torque below).
                return self.spheres_load(force, moment);
            }
        };
        let mut load = [S::zero(); 9];
        for k in 0..3 {
            load[self.axes[k]] = force[k];
            load[3 + self.axes[k]] = point[k];
        }
        load
    }

    /// Several spheres' force and moment (about the origin, gaitgen's frame) as one load: the
    /// force at the origin with the moment as the free torque.
    fn spheres_load<S: ContactScalar>(&self, force: Vector3<S>, moment: Vector3<S>) -> [S; 9] {
        let mut load = [S::zero(); 9];
        for k in 0..3 {
            load[self.axes[k]] = force[k];
            load[6 + self.axes[k]] = moment[k];
        }
        load
    }

    /// Foot `foot`'s reaction components at the segment's motion `m` (gaitgen's frame): the
    /// normal force (N, up), the tangential force (N, forward) and the moment about the
    /// lateral axis through the segment's origin (N m, the ankle's sagittal moment): the
    /// seed's ground-reaction outputs of section 6.3.1's case 3.
    pub fn reaction<S: ContactScalar>(&self, foot: usize, m: &BodyMotion<S>) -> [S; 3] {
        let load = self.load(foot, m);
        let ax = self.axes;
        let g = |o: usize| Vector3::new(load[o + ax[0]], load[o + ax[1]], load[o + ax[2]]);
        let (force, point, torque) = (g(0), g(3), g(6));
        let ankle = Vector3::new(m.position[ax[0]], m.position[ax[1]], m.position[ax[2]]);
        let moment = (point - ankle).cross(&force) + torque;
        [force.z, force.y, moment.x]
    }

    /// Every foot's load at the segments' motions `motion` (one per segment of the model),
    /// `loaded` the floating phase's loaded segments.
    pub fn loads_into<S: ContactScalar>(
        &self,
        loaded: &[usize],
        motion: &[BodyMotion<S>],
        loads: &mut [[S; 9]],
    ) {
        for (i, (&b, load)) in loaded.iter().zip(loads.iter_mut()).enumerate() {
            *load = self.load(i, &motion[b]);
        }
    }
}

/// The tangential force of `friction` for the normal force `normal` and the slip `slip`
/// (its horizontal part).
fn friction<S: ContactScalar>(law: &Friction, normal: S, slip: Vector3<S>) -> Vector3<S> {
    let t = Vector3::new(slip.x, slip.y, S::zero());
    let speed2 = t.x * t.x + t.y * t.y;
    if normal.value() <= 0.0 || speed2.value() == 0.0 || !speed2.value().is_finite() {
        return Vector3::zeros();
    }
    let speed = speed2.sqrt();
    let coefficient = match *law {
        Friction::Frictionless => return Vector3::zeros(),
        Friction::Arctangent { mu_f, v_s } => (speed / S::from_f64(v_s)).atan() * S::from_f64(mu_f),
        Friction::Coulomb { mu, v_s } => {
            if speed.value() >= v_s {
                S::from_f64(mu)
            } else {
                speed * S::from_f64(mu / v_s)
            }
        }
    };
    let scale = -(coefficient * normal / speed);
    t * scale
}

/// [`PlanarFoot::contact`] on any scalar: the force and its point (gaitgen's frame).
fn planar<S: ContactScalar>(foot: &PlanarFoot, body: &Body<S>, h: S) -> (Vector3<S>, Vector3<S>) {
    let none = (Vector3::zeros(), Vector3::zeros());
    let (mut area, mut my, mut mx, mut depth) = (S::zero(), S::zero(), S::zero(), S::zero());
    let mut previous: Option<Vector3<S>> = None;
    let two = S::from_f64(2.0);
    let six = S::from_f64(6.0);
    for local in foot.sole() {
        let p = body.point(local);
        if let Some(q) = previous {
            let (ea, eb) = (h - q.z, h - p.z);
            let piece = match (ea.value() > 0.0, eb.value() > 0.0) {
                (false, false) => None,
                (true, true) => Some((q, p, ea, eb)),
                (true, false) => Some((q, q + (p - q) * (ea / (ea - eb)), ea, S::zero())),
                (false, true) => Some((q + (p - q) * (ea / (ea - eb)), p, S::zero(), eb)),
            };
            if let Some((a, b, ea, eb)) = piece {
                let dy = b.y - a.y;
                area += dy * (ea + eb) / two;
                my += dy * (a.y * (two * ea + eb) + b.y * (ea + two * eb)) / six;
                mx += dy * (a.x * (two * ea + eb) + b.x * (ea + two * eb)) / six;
                depth += dy * (ea * ea + ea * eb + eb * eb) / six;
            }
        }
        previous = Some(p);
    }
    if area.value().is_nan() || area.value() <= 0.0 {
        return none;
    }
    let centroid = Vector3::new(mx / area, my / area, h - depth / area);
    if centroid.iter().any(|c| !c.value().is_finite()) {
        return none;
    }
    let slip = body.point_velocity(&centroid);
    let p = &foot.params;
    let mut normal = area.powf(p.exponent) * S::from_f64(p.stiffness)
        + area * (-slip.z) * S::from_f64(p.damping);
    if normal.value() < 0.0 {
        normal = S::zero();
    }
    let forward = Vector3::new(S::zero(), slip.y, S::zero());
    let force = friction(&p.friction, normal, forward) + Vector3::new(S::zero(), S::zero(), normal);
    (force, centroid)
}

/// [`Sphere::contact`] on any scalar: the force and its point (gaitgen's frame).
fn sphere<S: ContactScalar>(s: &Sphere, body: &Body<S>, h: S) -> (Vector3<S>, Vector3<S>) {
    let centre = body.point(&s.centre);
    let radius = S::from_f64(s.radius);
    let depth = radius - (centre.z - h);
    if depth.value().is_nan() || depth.value() <= 0.0 {
        return (Vector3::zeros(), Vector3::zeros());
    }
    let point = Vector3::new(centre.x, centre.y, h);
    let lowest = centre - Vector3::new(S::zero(), S::zero(), radius);
    let slip = body.point_velocity(&lowest);
    let n = &s.normal;
    let elastic = depth.powf(n.exponent) * S::from_f64(n.stiffness);
    let mut normal = elastic * (S::one() + S::from_f64(1.5 * n.dissipation) * (-slip.z));
    if normal.value() < 0.0 {
        normal = S::zero();
    }
    let force = friction(&s.friction, normal, slip) + Vector3::new(S::zero(), S::zero(), normal);
    (force, point)
}

/// The whole ground reaction the reference's motion needs at the plant's state `(q, qd,
/// qdd)`: the wrench (force, moment about the origin; the model's ground frame) on the
/// loaded segments whose generalised forces at the base's DOFs `base` are the inverse
/// dynamics' there without loads (the least-norm one where the base moves in fewer than six
/// directions: the planar model's out-of-plane components are zero). `None` when the base
/// does not determine it.
pub fn base_reaction<P: Plant>(
    plant: &mut P,
    base: &[usize],
    q: &[f64],
    qd: &[f64],
    qdd: &[f64],
) -> Option<Wrench<f64>> {
    let n = q.len();
    let loads = plant.loads();
    if loads == 0 || base.is_empty() {
        return None;
    }
    let (zeros, mut free, mut loaded, mut tau) =
        (vec![0.0; n], vec![0.0; n], vec![0.0; n], vec![0.0; n]);
    plant.inverse(q, qd, qdd, &[], &mut tau);
    plant.inverse(q, &zeros, &zeros, &[], &mut free);
    // G: the base's generalised forces of unit wrenches (on the first loaded segment; on the
    // base they do not depend on which).
    let nb = base.len();
    let mut g = vec![0.0; nb * 6];
    let mut unit = vec![[0.0; 9]; loads];
    for c in 0..6 {
        unit[0] = [0.0; 9];
        unit[0][if c < 3 { c } else { 3 + c }] = 1.0;
        plant.inverse(q, &zeros, &zeros, &unit, &mut loaded);
        for (r, &d) in base.iter().enumerate() {
            g[r * 6 + c] = free[d] - loaded[d];
        }
    }
    // w = G^T (G G^T)^-1 tau_b.
    let mut ggt: Vec<f64> = (0..nb * nb)
        .map(|k| {
            (0..6)
                .map(|c| g[(k / nb) * 6 + c] * g[(k % nb) * 6 + c])
                .sum()
        })
        .collect();
    let mut pivots = vec![0; nb];
    if !lu_factor(&mut ggt, &mut pivots, nb) {
        return None;
    }
    let mut columns = vec![[true; 2]; nb];
    off_diagonal(&ggt, nb, &mut columns);
    let mut y: Vec<f64> = base.iter().map(|&d| tau[d]).collect();
    lu_solve(&ggt, &pivots, &columns, &mut y, nb);
    let w: Vec<f64> = (0..6)
        .map(|c| (0..nb).map(|r| g[r * 6 + c] * y[r]).sum())
        .collect();
    w.iter().all(|x| x.is_finite()).then(|| Wrench {
        force: Vector3::new(w[0], w[1], w[2]),
        moment: Vector3::new(w[3], w[4], w[5]),
    })
}

/// The fit's frames from the reference's samples (every `every`-th): each loaded segment's
/// state and the whole ground reaction ([`base_reaction`]), in gaitgen's frame.
pub fn reaction_frames(
    plant: &mut InterpretedPlant,
    contact: &ContactLoads,
    base: &[usize],
    reference: &ReferenceMotion,
    every: usize,
) -> Result<Vec<FeetFrame>, TrackError> {
    let ax = contact.axes;
    let mut frames = Vec::new();
    let rows = reference.samples();
    for k in (0..rows).step_by(every.max(1)) {
        let [q, qd, qdd] = reference.sample(k);
        let Some(w) = base_reaction(plant, base, q, qd, qdd) else {
            return Err(TrackError::Reference(format!(
                "sample {k}: the base's generalised forces do not determine the ground reaction"
            )));
        };
        let motion = plant.loaded_motions(q, qd);
        frames.push(FeetFrame {
            states: motion.iter().map(|m| contact.body_state(m)).collect(),
            reaction: Wrench {
                force: Vector3::from_fn(|i, _| w.force[ax[i]]),
                moment: Vector3::from_fn(|i, _| w.moment[ax[i]]),
            },
        });
    }
    Ok(frames)
}

/// Each loaded segment's own frames for a fit, from the reference's samples (every
/// `every`-th): its state and the reaction the reference carries for it (a cycle's stance
/// phases', a trial's measured ones shared as `gaitgen id --method distributed` shares them;
/// zero in swing), in gaitgen's frame, moments about the ground origin. `None` when the
/// reference carries no reactions per segment.
pub fn foot_frames(
    plant: &mut InterpretedPlant,
    contact: &ContactLoads,
    reference: &ReferenceMotion,
    every: usize,
) -> Option<Vec<Vec<FootFrame>>> {
    let feet = plant.loads();
    if feet == 0 || reference.loads() != feet {
        return None;
    }
    let ax = contact.axes;
    let mut frames = vec![Vec::new(); feet];
    for k in (0..reference.samples()).step_by(every.max(1)) {
        let [q, qd, _] = reference.sample(k);
        let motion = plant.loaded_motions(q, qd);
        for (l, m) in motion.iter().enumerate() {
            let r = reference.reaction(k, l)?;
            frames[l].push(FootFrame {
                state: contact.body_state(m),
                reaction: Wrench {
                    force: Vector3::from_fn(|i, _| r[ax[i]]),
                    moment: Vector3::from_fn(|i, _| r[3 + ax[i]]),
                },
            });
        }
    }
    Some(frames)
}

/// Fits one sole for every foot to the frames ([`fit_planar_soles`]).
pub fn fit_soles(frames: &[FeetFrame], fit: &SoleFit) -> Result<FittedSole, TrackError> {
    fit_planar_soles(frames, &Ground::default(), fit)
        .map_err(|e| TrackError::Model(format!("the sole fit: {e}")))
}

/// The sole fit the command line runs: the seed's ten heights from 0.06 m behind the ankle to
/// 0.2 m ahead, searched from 0.25 m below the ankle to its height, the seed's Table 2
/// parameters, the moment weighted 10 (the seed's 100 is for a moment about the ankle of one
/// foot; here the whole reaction's about the feet's mid-point), `particles` and
/// `iterations` of the swarm, seed 1.
pub fn seed_sole_fit(particles: usize, iterations: u64) -> SoleFit {
    SoleFit {
        lowest: -0.25,
        highest: 0.0,
        swarm: crate::contact::Swarm {
            moment_weight: 10.0,
            particles,
            iterations,
            seed: 1,
        },
        ..SoleFit::default()
    }
}

/// The spheres' fit the command line runs (the seed's section 7: one sphere at the forefoot,
/// three at the hindfoot, found by a global search): four spheres on each foot, their centres
/// within 0.05 m of the foot's midline, from 0.08 m behind the ankle to 0.2 m ahead and up to
/// 0.25 m below it (the sole fit's range), radii 5 to 50 mm, one Hunt-Crossley stiffness (1e4 to 1e8 N/m^1.5, on a log
/// scale) and dissipation (0 to 5 s/m) for all, the seed's friction; the moment weighted 10
/// as in [`seed_sole_fit`]; `particles` and `iterations` of the swarm, seed 1.
pub fn seed_sphere_fit(particles: usize, iterations: u64) -> SphereFit {
    SphereFit {
        spheres: 4,
        centre_low: Vector3::new(-0.05, -0.08, -0.25),
        centre_high: Vector3::new(0.05, 0.2, 0.0),
        swarm: crate::contact::Swarm {
            moment_weight: 10.0,
            particles,
            iterations,
            seed: 1,
        },
        ..SphereFit::default()
    }
}

/// A 3D foot's spheres (foot frame: X right, Y forward, Z up, origin at the ankle): one at
/// the heel, two at the forefoot, Hunt-Crossley 2e6 N/m^1.5 (a body's weight at about 5 mm),
/// dissipation 1 s/m, the seed's friction.
pub fn default_spheres() -> Result<Vec<Sphere>, crate::contact::ContactError> {
    let normal = crate::contact::HuntCrossley::new(2e6, 1.5, 1.0)?;
    [
        (Vector3::new(0.0, -0.04, -0.045), 0.025),
        (Vector3::new(-0.03, 0.15, -0.05), 0.02),
        (Vector3::new(0.03, 0.15, -0.05), 0.02),
    ]
    .into_iter()
    .map(|(c, r)| Sphere::new(c, r, normal, Friction::seed()))
    .collect()
}
