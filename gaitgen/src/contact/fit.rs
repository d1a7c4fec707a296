//! Fitting contact models to the ground reactions of a recorded motion, before a forward
//! simulation (seed 001, sections 6.3.1 and 7): a planar foot's sole heights, or a set of
//! spheres' centres, radii and force parameters, are the design variables, the cost the discrepancy between the model's reactions and the recorded
//! ones under the same foot motion, with a global optimiser that needs no initial guess (the
//! seed used a genetic algorithm; here argmin's particle swarm, already the solver crate of
//! gait prediction).

use std::fmt;

use argmin::core::{CostFunction, Error as ArgminError, Executor};
use argmin::solver::particleswarm::ParticleSwarm;
use rand::SeedableRng;
use rand::rngs::StdRng;

use nalgebra::Vector3;

use super::{
    BodyState, Contact, ContactError, Friction, Ground, HuntCrossley, PlanarFoot, PlanarFootParams,
    Sphere, check, total_wrench,
};
use crate::dynamics::Wrench;

/// One frame of a recorded foot motion and the ground's reaction on the foot then (from the
/// inverse dynamics or a force plate): a wrench about the ground origin, ground frame.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FootFrame {
    pub state: BodyState,
    pub reaction: Wrench<f64>,
}

/// One frame of a recorded motion of several bodies (the feet) and the whole ground reaction
/// on them then (a wrench about the ground origin, ground frame): for a fit to reactions that
/// are not split between the bodies (a trial's inverse dynamics in double stance).
#[derive(Clone, Debug, PartialEq)]
pub struct FeetFrame {
    pub states: Vec<BodyState>,
    pub reaction: Wrench<f64>,
}

/// How long and how wide the particle swarm searches, and the cost's moment weight.
#[derive(Clone, Debug, PartialEq)]
pub struct Swarm {
    /// Scale of the moment's error in the cost (the seed's 100, for N against N m).
    pub moment_weight: f64,
    /// 2 to 10 000.
    pub particles: usize,
    /// 1 to 1 000 000.
    pub iterations: u64,
    /// The swarm's random seed: the same seed gives the same fit.
    pub seed: u64,
}

impl Default for Swarm {
    fn default() -> Swarm {
        Swarm {
            moment_weight: 100.0,
            particles: 40,
            iterations: 200,
            seed: 1,
        }
    }
}

/// What to fit of a planar foot: its sole heights.
#[derive(Clone, Debug, PartialEq)]
pub struct SoleFit {
    /// The sole's extent along the foot's Y axis from the ankle (m).
    pub heel: f64,
    pub toe: f64,
    /// How many equally spaced heights (the seed's 10).
    pub points: usize,
    /// The range of every height (m, foot frame): the search space.
    pub lowest: f64,
    pub highest: f64,
    pub params: PlanarFootParams,
    pub swarm: Swarm,
}

impl Default for SoleFit {
    fn default() -> SoleFit {
        SoleFit {
            heel: -0.06,
            toe: 0.2,
            points: 10,
            lowest: -0.12,
            highest: 0.0,
            params: PlanarFootParams::seed(),
            swarm: Swarm::default(),
        }
    }
}

/// The RMS differences between a foot model's reactions and the recorded ones: normal and
/// tangential force (N), sagittal moment about the ankle (N m).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ReactionErrors {
    pub normal: f64,
    pub tangential: f64,
    pub moment: f64,
}

/// The fitted foot, its sole heights, and how well it reproduces the recorded reactions.
#[derive(Clone, Debug, PartialEq)]
pub struct FittedSole {
    pub foot: PlanarFoot,
    pub heights: Vec<f64>,
    /// The least cost found: the mean over the frames of the squared normal and tangential
    /// errors and the squared weighted moment error.
    pub cost: f64,
    pub errors: ReactionErrors,
}

/// Why a fit did not run.
#[derive(Clone, Debug, PartialEq)]
pub enum FitError {
    /// A setting out of its range.
    Setting(ContactError),
    /// A frame with a value that is not finite (its index).
    Frame(usize),
    /// The optimiser failed.
    Solver(String),
}

impl fmt::Display for FitError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            FitError::Setting(e) => write!(f, "{e}"),
            FitError::Frame(i) => write!(
                f,
                "frame {i} of the recorded motion has a value that is not finite"
            ),
            FitError::Solver(m) => write!(f, "the sole fit failed: {m}"),
        }
    }
}

impl std::error::Error for FitError {}

impl From<ContactError> for FitError {
    fn from(e: ContactError) -> FitError {
        FitError::Setting(e)
    }
}

/// Which parts of the reactions a model is held to: a planar model only to the sagittal ones
/// (vertical and forward force, moment about X).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Plane {
    Sagittal,
    Spatial,
}

/// The model's errors against the recorded reactions over the frames: the sums of squares of
/// the normal, tangential and moment differences, moments about the ankle (the body origin).
fn squared_errors(
    frames: &[FootFrame],
    plane: Plane,
    model: impl Fn(&BodyState) -> Wrench<f64>,
) -> [f64; 3] {
    let mut sums = [0.0; 3];
    for frame in frames {
        let ankle = frame.state.position;
        let about_ankle = |w: &Wrench<f64>| w.moment - ankle.cross(&w.force);
        let m = model(&frame.state);
        let r = &frame.reaction;
        add_errors(
            &mut sums,
            plane,
            m.force - r.force,
            about_ankle(&m) - about_ankle(r),
        );
    }
    sums
}

fn rms(sums: [f64; 3], frames: usize) -> ReactionErrors {
    let n = frames.max(1) as f64;
    ReactionErrors {
        normal: (sums[0] / n).sqrt(),
        tangential: (sums[1] / n).sqrt(),
        moment: (sums[2] / n).sqrt(),
    }
}

/// How well a planar foot reproduces the recorded reactions (sagittal components).
pub fn reaction_errors(foot: &PlanarFoot, frames: &[FootFrame], ground: &Ground) -> ReactionErrors {
    let sums = squared_errors(frames, Plane::Sagittal, |s| {
        foot.contact(s, ground).wrench()
    });
    rms(sums, frames.len())
}

/// How well a set of spheres on one body reproduces the recorded reactions (all components;
/// tangential and moment errors are vector norms).
pub fn sphere_errors(spheres: &[Sphere], frames: &[FootFrame], ground: &Ground) -> ReactionErrors {
    let sums = squared_errors(frames, Plane::Spatial, |s| {
        sphere_wrench(spheres, s, ground)
    });
    rms(sums, frames.len())
}

fn sphere_wrench(spheres: &[Sphere], state: &BodyState, ground: &Ground) -> Wrench<f64> {
    let contacts: Vec<Contact> = spheres.iter().map(|s| s.contact(state, ground)).collect();
    total_wrench(&contacts)
}

fn cost(sums: [f64; 3], frames: usize, swarm: &Swarm) -> f64 {
    let w = swarm.moment_weight;
    (sums[0] + sums[1] + w * w * sums[2]) / frames as f64
}

/// The cost of a design vector, for argmin.
struct Problem<F: Fn(&[f64]) -> f64> {
    cost: F,
}

impl<F: Fn(&[f64]) -> f64> CostFunction for Problem<F> {
    type Param = Vec<f64>;
    type Output = f64;

    fn cost(&self, x: &Vec<f64>) -> Result<f64, ArgminError> {
        Ok((self.cost)(x))
    }
}

/// Checks the frames and the swarm's settings.
fn check_inputs(frames: &[FootFrame], swarm: &Swarm) -> Result<(), FitError> {
    if frames.is_empty() {
        return Err(FitError::Setting(ContactError {
            parameter: "frames".to_string(),
            value: 0.0,
            expected: "at least one frame",
        }));
    }
    for (i, f) in frames.iter().enumerate() {
        let s = &f.state;
        let mut values = s
            .rotation
            .iter()
            .chain(s.position.iter())
            .chain(s.velocity.iter())
            .chain(s.angular_velocity.iter())
            .chain(f.reaction.force.iter())
            .chain(f.reaction.moment.iter());
        if values.any(|x| !x.is_finite()) {
            return Err(FitError::Frame(i));
        }
    }
    check("moment_weight", swarm.moment_weight, 0.0, false)?;
    in_range("particles", swarm.particles, 2..=10_000)?;
    in_range("iterations", swarm.iterations as usize, 1..=1_000_000)?;
    Ok(())
}

fn in_range(
    parameter: &str,
    value: usize,
    range: std::ops::RangeInclusive<usize>,
) -> Result<(), FitError> {
    if range.contains(&value) {
        Ok(())
    } else {
        Err(FitError::Setting(ContactError {
            parameter: parameter.to_string(),
            value: value as f64,
            expected: "within its range (points 2-1000, spheres 1-100, particles 2-10 000, \
                       iterations 1-1 000 000)",
        }))
    }
}

/// The particle swarm over the box `lower..upper`: the best design vector and its cost.
fn search(
    lower: Vec<f64>,
    upper: Vec<f64>,
    swarm: &Swarm,
    cost: impl Fn(&[f64]) -> f64,
) -> Result<(Vec<f64>, f64), FitError> {
    let solver = ParticleSwarm::new((lower, upper), swarm.particles)
        .with_rng_generator(StdRng::seed_from_u64(swarm.seed));
    let result = Executor::new(Problem { cost }, solver)
        .configure(|state| state.max_iters(swarm.iterations))
        .run()
        .map_err(|e| FitError::Solver(e.to_string()))?;
    let best = result
        .state()
        .best_individual
        .as_ref()
        .ok_or_else(|| FitError::Solver("no particle was evaluated".to_string()))?;
    Ok((best.position.clone(), best.cost))
}

/// Fits the sole heights of a planar foot to a recorded motion and its reactions.
pub fn fit_planar_sole(
    frames: &[FootFrame],
    ground: &Ground,
    fit: &SoleFit,
) -> Result<FittedSole, FitError> {
    check_inputs(frames, &fit.swarm)?;
    fit_sole(fit, frames.len(), |f| {
        squared_errors(frames, Plane::Sagittal, |s| f.contact(s, ground).wrench())
    })
}

/// The search of a sole fit: the sole's bounds checked, then the heights whose foot's summed
/// squared errors `sums` (over `frames` frames) cost least, and that foot's RMS errors.
fn fit_sole(
    fit: &SoleFit,
    frames: usize,
    sums: impl Fn(&PlanarFoot) -> [f64; 3],
) -> Result<FittedSole, FitError> {
    check("lowest", fit.lowest, f64::MIN, false)?;
    check("highest", fit.highest, fit.lowest, true)?;
    in_range("points", fit.points, 2..=1_000)?;
    let foot = |heights: &[f64]| PlanarFoot::new(heights, fit.heel, fit.toe, fit.params);
    // The foot's own settings (heel, toe, params), once before the search.
    foot(&vec![fit.lowest; fit.points])?;
    let (heights, cost_found) = search(
        vec![fit.lowest; fit.points],
        vec![fit.highest; fit.points],
        &fit.swarm,
        |heights| match foot(heights) {
            Ok(f) => cost(sums(&f), frames, &fit.swarm),
            // Inside the finite bounds every foot builds; were one not to, it loses.
            Err(_) => f64::INFINITY,
        },
    )?;
    let foot = foot(&heights)?;
    let errors = rms(sums(&foot), frames);
    Ok(FittedSole {
        foot,
        heights,
        cost: cost_found,
        errors,
    })
}

/// What to fit of a set of spheres on one body (a 3D foot of the seed's section 7: one sphere
/// at the forefoot, three at the hindfoot): each sphere's centre within a box and its radius,
/// and one Hunt-Crossley stiffness and dissipation for all (the stiffness searched on a log
/// scale).
#[derive(Clone, Debug, PartialEq)]
pub struct SphereFit {
    /// 1 to 100.
    pub spheres: usize,
    /// Corners of the box of every centre (m, body frame).
    pub centre_low: Vector3<f64>,
    pub centre_high: Vector3<f64>,
    pub radius_low: f64,
    pub radius_high: f64,
    /// N/m^exponent.
    pub stiffness_low: f64,
    pub stiffness_high: f64,
    pub exponent: f64,
    /// s/m.
    pub dissipation_low: f64,
    pub dissipation_high: f64,
    pub friction: Friction,
    pub swarm: Swarm,
}

impl Default for SphereFit {
    fn default() -> SphereFit {
        SphereFit {
            spheres: 4,
            centre_low: Vector3::new(-0.04, -0.08, -0.08),
            centre_high: Vector3::new(0.04, 0.2, 0.0),
            radius_low: 0.005,
            radius_high: 0.05,
            stiffness_low: 1e4,
            stiffness_high: 1e8,
            exponent: 1.5,
            dissipation_low: 0.0,
            dissipation_high: 5.0,
            friction: Friction::seed(),
            swarm: Swarm::default(),
        }
    }
}

/// The fitted spheres and how well they reproduce the recorded reactions.
#[derive(Clone, Debug, PartialEq)]
pub struct FittedSpheres {
    pub spheres: Vec<Sphere>,
    pub cost: f64,
    pub errors: ReactionErrors,
}

/// The spheres of a design vector: per sphere centre x, y, z and radius, then log10 of the
/// stiffness and the dissipation.
fn spheres_of(x: &[f64], fit: &SphereFit) -> Result<Vec<Sphere>, ContactError> {
    let n = fit.spheres;
    let normal = HuntCrossley::new(10f64.powf(x[4 * n]), fit.exponent, x[4 * n + 1])?;
    (0..n)
        .map(|i| {
            let c = Vector3::new(x[4 * i], x[4 * i + 1], x[4 * i + 2]);
            Sphere::new(c, x[4 * i + 3], normal, fit.friction)
        })
        .collect()
}

/// Fits a set of spheres on one body to a recorded motion and its reactions.
pub fn fit_spheres(
    frames: &[FootFrame],
    ground: &Ground,
    fit: &SphereFit,
) -> Result<FittedSpheres, FitError> {
    check_inputs(frames, &fit.swarm)?;
    fit_sphere_set(fit, frames.len(), |spheres| {
        squared_errors(frames, Plane::Spatial, |s| {
            sphere_wrench(spheres, s, ground)
        })
    })
}

/// Fits one set of spheres, the same on every body (both feet), to frames of several bodies
/// and their whole reaction (all components; moments about the mean of the bodies' origins):
/// the 3D counterpart of [`fit_planar_soles`].
pub fn fit_feet_spheres(
    frames: &[FeetFrame],
    ground: &Ground,
    fit: &SphereFit,
) -> Result<FittedSpheres, FitError> {
    check_inputs(&single_frames(frames), &fit.swarm)?;
    fit_sphere_set(fit, frames.len(), |spheres| {
        total_errors(frames, Plane::Spatial, |s| {
            sphere_wrench(spheres, s, ground)
        })
    })
}

/// How well one set of spheres on every body of the frames reproduces their whole reactions
/// (all components).
pub fn total_sphere_errors(
    spheres: &[Sphere],
    frames: &[FeetFrame],
    ground: &Ground,
) -> ReactionErrors {
    rms(
        total_errors(frames, Plane::Spatial, |s| {
            sphere_wrench(spheres, s, ground)
        }),
        frames.len(),
    )
}

/// The search of [`fit_spheres`] and [`fit_feet_spheres`], the squared errors of a set of
/// spheres (normal, tangential, moment) summed over `frames` frames by `sums`.
fn fit_sphere_set(
    fit: &SphereFit,
    frames: usize,
    sums: impl Fn(&[Sphere]) -> [f64; 3],
) -> Result<FittedSpheres, FitError> {
    in_range("spheres", fit.spheres, 1..=100)?;
    for k in 0..3 {
        check("centre_low", fit.centre_low[k], f64::MIN, false)?;
        check("centre_high", fit.centre_high[k], fit.centre_low[k], true)?;
    }
    check("radius_low", fit.radius_low, 0.0, false)?;
    check("radius_high", fit.radius_high, fit.radius_low, true)?;
    check("stiffness_low", fit.stiffness_low, 0.0, true)?;
    check(
        "stiffness_high",
        fit.stiffness_high,
        fit.stiffness_low,
        true,
    )?;
    check("exponent", fit.exponent, 0.0, true)?;
    check("dissipation_low", fit.dissipation_low, 0.0, false)?;
    check(
        "dissipation_high",
        fit.dissipation_high,
        fit.dissipation_low,
        true,
    )?;
    let (mut lower, mut upper) = (Vec::new(), Vec::new());
    for _ in 0..fit.spheres {
        lower.extend(fit.centre_low.iter().chain([&fit.radius_low]));
        upper.extend(fit.centre_high.iter().chain([&fit.radius_high]));
    }
    lower.extend([fit.stiffness_low.log10(), fit.dissipation_low]);
    upper.extend([fit.stiffness_high.log10(), fit.dissipation_high]);
    let (best, cost_found) = search(lower, upper, &fit.swarm, |x| match spheres_of(x, fit) {
        Ok(spheres) => cost(sums(&spheres), frames, &fit.swarm),
        Err(_) => f64::INFINITY,
    })?;
    let spheres = spheres_of(&best, fit)?;
    let errors = rms(sums(&spheres), frames);
    Ok(FittedSpheres {
        spheres,
        cost: cost_found,
        errors,
    })
}

/// The errors of the summed contact wrenches of several bodies against the whole reaction
/// (as [`squared_errors`]), moments about the mean of the bodies' origins.
fn total_errors(
    frames: &[FeetFrame],
    plane: Plane,
    model: impl Fn(&BodyState) -> Wrench<f64>,
) -> [f64; 3] {
    let mut sums = [0.0; 3];
    for frame in frames {
        let count = frame.states.len().max(1) as f64;
        let centre = frame
            .states
            .iter()
            .fold(Vector3::zeros(), |c, s| c + s.position)
            / count;
        let about = |w: &Wrench<f64>| w.moment - centre.cross(&w.force);
        let m = frame.states.iter().fold(Wrench::zero(), |w, s| {
            let c = model(s);
            Wrench {
                force: w.force + c.force,
                moment: w.moment + c.moment,
            }
        });
        let r = &frame.reaction;
        add_errors(&mut sums, plane, m.force - r.force, about(&m) - about(r));
    }
    sums
}

/// A frame's force and moment differences into the sums of squares (normal, tangential,
/// moment) the plane counts.
fn add_errors(sums: &mut [f64; 3], plane: Plane, df: Vector3<f64>, dm: Vector3<f64>) {
    sums[0] += df.z * df.z;
    match plane {
        Plane::Sagittal => {
            sums[1] += df.y * df.y;
            sums[2] += dm.x * dm.x;
        }
        Plane::Spatial => {
            sums[1] += df.x * df.x + df.y * df.y;
            sums[2] += dm.norm_squared();
        }
    }
}

/// Each body of each frame as a frame of its own with the whole reaction (for the checks).
fn single_frames(frames: &[FeetFrame]) -> Vec<FootFrame> {
    frames
        .iter()
        .flat_map(|f| {
            f.states.iter().map(|s| FootFrame {
                state: *s,
                reaction: f.reaction,
            })
        })
        .collect()
}

/// How well one planar foot on every body of the frames reproduces their whole reactions
/// (sagittal components, moments about the mean of the bodies' origins).
pub fn total_reaction_errors(
    foot: &PlanarFoot,
    frames: &[FeetFrame],
    ground: &Ground,
) -> ReactionErrors {
    rms(
        total_errors(frames, Plane::Sagittal, |s| {
            foot.contact(s, ground).wrench()
        }),
        frames.len(),
    )
}

/// Fits one sole, the same for every body (both feet), to frames of several bodies and their
/// whole reaction: the seed's pre-process where the reactions are not split between the feet.
pub fn fit_planar_soles(
    frames: &[FeetFrame],
    ground: &Ground,
    fit: &SoleFit,
) -> Result<FittedSole, FitError> {
    check_inputs(&single_frames(frames), &fit.swarm)?;
    fit_sole(fit, frames.len(), |f| {
        total_errors(frames, Plane::Sagittal, |s| f.contact(s, ground).wrench())
    })
}
