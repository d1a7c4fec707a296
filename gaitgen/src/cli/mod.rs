//! The `gaitgen` command: argument definitions and one module per subcommand. Each subcommand
//! writes its report to the given writer and returns an error value; only `main` prints errors
//! and sets the exit code.

mod check;
mod cycle;
mod describe;
mod fit;
mod generate;
mod id;
mod import;
mod inverse;
mod predict;
mod skeleton;
mod track;

pub use track::{Given, Setup, WeightsArg, setup, underactuated};

use std::fmt;
use std::io::Write;
use std::path::{Path, PathBuf};

use clap::{Parser, Subcommand};

use crate::anthropometry::{Sex, default_skeleton_toml};
use crate::{LoadError, Model, SpecErrors};

#[derive(Parser, Debug)]
#[command(
    name = "gaitgen",
    version,
    about = "Fast inverse dynamics of human walking, generated from a skeleton description"
)]
pub struct Cli {
    #[command(subcommand)]
    pub command: Command,
}

/// Rescale a spec that has a `[body]` to another body.
#[derive(clap::Args, Debug, Clone, Copy)]
pub struct Scale {
    /// Body mass in kg to rescale the model to (needs the spec's `[body]`).
    #[arg(long, value_name = "KG", allow_negative_numbers = true)]
    pub mass: Option<f64>,
    /// Body height in m to rescale the model to (needs the spec's `[body]`).
    #[arg(long, value_name = "M", allow_negative_numbers = true)]
    pub height: Option<f64>,
}

/// The options of `gaitgen fit`.
#[derive(clap::Args, Debug, Clone)]
pub struct FitArgs {
    /// CSV: `time` (s, one cycle from right heel strike) and one column per DOF (rad), named as
    /// the model's DOFs; optionally `ground_angle.<foot>`, `root_pitch`, `root_yaw` (rad).
    #[arg(value_name = "IN.csv")]
    pub input: PathBuf,
    /// Write the cycle to this file (default: standard output).
    #[arg(short, long, value_name = "CYCLE.toml")]
    pub output: Option<PathBuf>,
    /// The model the columns are the DOFs of (default: the default model, `gaitgen skeleton`).
    #[arg(long, value_name = "SPEC.toml")]
    pub model: Option<PathBuf>,
    /// Fit a symmetric cycle: the left side is the right side half a cycle later, mirrored
    /// (both sides' columns are used).
    #[arg(long)]
    pub symmetric: bool,
    /// Harmonics per Fourier series.
    #[arg(long, value_name = "N", default_value_t = 5)]
    pub order: usize,
    /// The period in seconds (default: the time span plus one sample interval).
    #[arg(long, value_name = "SECONDS", allow_negative_numbers = true)]
    pub period: Option<f64>,
    /// Left toe-off, left heel strike and right toe-off, as fractions of the cycle.
    #[arg(long, value_name = "LTO,LHS,RTO", default_value = "0.12,0.5,0.62")]
    pub events: String,
    /// A right-side DOF (e.g. right_ankle_z) found by closing the chain so that the root's
    /// heading follows the column `root_yaw` (0 without it); its own column is not used.
    #[arg(long, value_name = "DOF")]
    pub close_yaw: Option<String>,
    /// The rollover foot that strikes at 0.
    #[arg(long, value_name = "NAME", default_value = "right_foot")]
    pub right_foot: String,
    /// The rollover foot that strikes at the left heel strike.
    #[arg(long, value_name = "NAME", default_value = "left_foot")]
    pub left_foot: String,
}

#[derive(Subcommand, Debug)]
pub enum Command {
    /// Validate a spec; print a one-line summary, or every error with its place.
    Check {
        spec: PathBuf,
        #[command(flatten)]
        scale: Scale,
    },
    /// Print the resolved model (after scaling).
    Describe {
        spec: PathBuf,
        /// As JSON (the layout is documented in the README).
        #[arg(long)]
        json: bool,
        #[command(flatten)]
        scale: Scale,
    },
    /// Run the reference inverse dynamics of one phase over the rows of a CSV file.
    Inverse {
        spec: PathBuf,
        /// The gait phase of every row, by name; without it, the input's `phase` column names
        /// each row's phase.
        #[arg(long)]
        phase: Option<String>,
        /// CSV with columns q.DOF, qd.DOF, qdd.DOF (and sta in double stance); other
        /// columns are copied to the output.
        #[arg(long, value_name = "IN.csv")]
        input: PathBuf,
        /// CSV to write: tau.*, force.*, moment.*, grf.*, grm.*, cop.*, free_moment.*.
        #[arg(long, value_name = "OUT.csv")]
        output: PathBuf,
        #[command(flatten)]
        scale: Scale,
    },
    /// Generate the Rust code of every phase (as build.rs does), or print its operation counts.
    Generate {
        spec: PathBuf,
        /// Write the code to this file (default: standard output, unless --stats).
        #[arg(short, long, value_name = "FILE.rs")]
        output: Option<PathBuf>,
        /// Print the operation counts of each phase function.
        #[arg(long)]
        stats: bool,
        /// Use the libm crate for trigonometry, for a no_std crate.
        #[arg(long)]
        no_std: bool,
        #[command(flatten)]
        scale: Scale,
    },
    /// Print the default skeleton (de Leva 1996 segment parameters) for a body as a spec.
    Skeleton {
        /// male or female.
        #[arg(long, default_value = "male")]
        sex: String,
        /// Body mass in kg.
        #[arg(long, default_value_t = 75.0, allow_negative_numbers = true)]
        mass: f64,
        /// Body height in m.
        #[arg(long, default_value_t = 1.75, allow_negative_numbers = true)]
        height: f64,
        /// Write to this file instead of standard output.
        #[arg(short, long, value_name = "FILE")]
        output: Option<PathBuf>,
    },
    /// Import an OpenSim model (.osim, 4.x or 3.x) as a spec: its joints as general joints, a
    /// floating phase rooted at the body on the ground, measured loads on the feet.
    Import {
        /// The OpenSim model file.
        #[arg(value_name = "MODEL.osim")]
        model: PathBuf,
        /// Write the spec to this file (default: standard output).
        #[arg(short, long, value_name = "SPEC.toml")]
        output: Option<PathBuf>,
        /// The bodies the measured loads act on (default: calcn_r,calcn_l when present).
        #[arg(long, value_name = "RIGHT,LEFT")]
        feet: Option<String>,
    },
    /// Fit a cycle (Fourier series) to sampled joint angles; print the RMS residuals.
    Fit(FitArgs),
    /// Run a whole cycle through the reference solver: summary, CSV of every sample, plots.
    Cycle {
        /// The model (default: the default model, `gaitgen skeleton`).
        #[arg(value_name = "SPEC.toml")]
        spec: Option<PathBuf>,
        /// The cycle file (default: the embedded default cycle).
        #[arg(long, value_name = "CYCLE.toml")]
        cycle: Option<PathBuf>,
        /// The folder to write cycle.csv and the plots into (created if needed).
        #[arg(short, long, value_name = "DIR", default_value = "gaitgen-output")]
        output: PathBuf,
        /// Evenly spaced samples per cycle, from right heel strike.
        #[arg(long, value_name = "N", default_value_t = 100)]
        samples: usize,
    },
    /// Predict a walking cycle: least effort at a given speed and stride, physically
    /// consistent; writes the cycle file, its CSV and plots.
    Predict(PredictArgs),
    /// Inverse dynamics of a measured trial (OpenSim .mot/.sto or C3D coordinates and ground
    /// reactions) through the spec's floating phase: joint loads, residuals and plots.
    Id(IdArgs),
    /// Forward dynamics of the floating phase tracking a gait cycle with every DOF actuated
    /// (computed feedforward, PD with feedforward, or computed torque control): RMS errors as
    /// seed 001's Table 4, the simulated states, plots.
    Track(Box<TrackArgs>),
}

/// The options of `gaitgen track`.
#[derive(clap::Args, Debug, Clone)]
pub struct TrackArgs {
    /// The model: a spec with a floating base (or an imported model, whose root's joint to the
    /// ground is its base), a phase of kind `floating` and the stance phases the cycle runs
    /// through (default: the default model, `gaitgen skeleton`, which has a floating pelvis).
    #[arg(value_name = "SPEC.toml")]
    pub spec: Option<PathBuf>,
    /// The motion to track: a cycle file, or a trial's coordinates (OpenSim .mot / .sto, a
    /// column per DOF, as `gaitgen id` reads them; `states.sto` of an earlier run) (default:
    /// the embedded default cycle).
    #[arg(long, value_name = "CYCLE.toml|TRIAL.mot")]
    pub reference: Option<PathBuf>,
    /// A trial reference's low-pass cut-off in Hz (zero-lag Butterworth), or `none`.
    #[arg(long, value_name = "HZ|none", default_value = "6")]
    pub cutoff: String,
    /// With a trial as the reference: its measured ground reactions (OpenSim external loads
    /// `.mot`, as `gaitgen id` reads them), so that the feet carry reactions
    /// (`--reactions feet`): those of the inverse dynamics by the distributed method, the
    /// total the motion needs shared between the feet as measured (seed 001 sections 4 and
    /// 6.1), filtered at `--cutoff`.
    #[arg(long, value_name = "GRF.mot")]
    pub grf: Option<PathBuf>,
    /// With `--grf`: which force set acts on which segment (a loads TOML or OpenSim's
    /// `ExternalLoads` XML; default: each loaded segment takes the set of its side).
    #[arg(long, value_name = "LOADS.(toml|xml)")]
    pub loads: Option<PathBuf>,
    /// `ff` (computed feedforward), `pd` (PD with feedforward, the seed's Table 1 gains) or
    /// `ctc` (computed torque control).
    #[arg(long, value_name = "ff|pd|ctc", default_value = "ctc")]
    pub controller: String,
    /// `full` (every DOF actuated, the base's included) or `joints` (computed torque control
    /// of an underactuated model, seed 001 section 6: the joint DOFs actuated, the base not,
    /// the ground reactions those of the reference's inverse dynamics, see `--reactions`;
    /// needs `--controller ctc`).
    #[arg(long, value_name = "full|joints", default_value = "full")]
    pub actuation: String,
    /// With `--actuation joints`: the coordinates tracked, a comma-separated list of DOF names,
    /// `joints` (every joint DOF) or `all` (every DOF the floating phase moves), and `-NAME` to
    /// leave one out, e.g. `joints,-lumbosacral_x,pelvis_ty`; with `--contact`, `reactions`
    /// adds each foot's normal and tangential force and moment (seed 6.3.1 case 3: see
    /// `--reaction-gain`, `--reaction-weights`). As many as the actuated joint
    /// DOFs: the square solve (eq. 15); more: weighted least squares (eq. 16). Default:
    /// `joints`.
    #[arg(long, value_name = "DOF,DOF,...", allow_hyphen_values = true)]
    pub outputs: Option<String>,
    /// With `--actuation joints`: the least squares' weights, comma-separated `NAME=W` for an
    /// output and a bare `W` for every output not named (default 1).
    #[arg(long, value_name = "W,NAME=W,...", allow_hyphen_values = true)]
    pub weights: Option<String>,
    /// With `--actuation joints`: a constant force on the pelvis's origin, `FX,FY,FZ` in N in
    /// the ground frame (X right, Y forward, Z up), e.g. `0,1,0` (seed 001 section 6.2).
    #[arg(long, value_name = "FX,FY,FZ", allow_hyphen_values = true)]
    pub perturbation: Option<String>,
    /// With `--actuation joints`: where the reference's ground reactions act, `feet` (each
    /// foot's reaction from the stance phases' inverse dynamics applied to it as a load, seed
    /// 001 section 6.1; needs a cycle reference) or `base` (the reference's inverse-dynamics
    /// generalised forces imposed on the base's six DOFs). Default: `feet`.
    #[arg(long, value_name = "feet|base")]
    pub reactions: Option<String>,
    /// With `--actuation joints`: the ground reactions from contact models at the feet,
    /// evaluated at the simulated state (seed 001 section 6.3) instead of the reference's:
    /// `planar` (the seed's volumetric foot of eq. 18 with its Table 2 parameters; the sole
    /// fitted to the reference's inverse-dynamics reactions first unless `--sole` gives it) or
    /// `spheres` (four Hunt-Crossley spheres on each foot, their centres, radii and contact
    /// parameters fitted the same way unless `--given-spheres`). Not with `--reactions`.
    #[arg(long, value_name = "planar|spheres")]
    pub contact: Option<String>,
    /// With `reactions` among `--outputs`: the gain K_P of the ground-reaction outputs (1/s;
    /// default 1000, the seed's).
    #[arg(long, value_name = "K", allow_hyphen_values = true)]
    pub reaction_gain: Option<f64>,
    /// With `reactions` among `--outputs`: the weights of each foot's normal force,
    /// tangential force and moment, `WN,WT,WM` (default the seed's 1e-3,1e-2,1e-2).
    #[arg(long, value_name = "WN,WT,WM")]
    pub reaction_weights: Option<String>,
    /// With `--contact planar`: the sole's heights (m, foot frame: below the ankle is
    /// negative) at equally spaced points from 0.06 m behind the ankle to 0.2 m ahead,
    /// comma-separated (at least two); the fit is skipped.
    #[arg(long, value_name = "H,H,...", allow_hyphen_values = true)]
    pub sole: Option<String>,
    /// With `--contact spheres`: the given spheres (one at the heel, two at the forefoot,
    /// Hunt-Crossley 2e6 N/m^1.5) instead of a fit.
    #[arg(long)]
    pub given_spheres: bool,
    /// With `--contact planar` and no `--sole`, or `--contact spheres` without
    /// `--given-spheres`: the fit's particle swarm, `PARTICLES,ITERATIONS` (seeded: the same
    /// fit every run). Default: 40,200.
    #[arg(long, value_name = "P,I")]
    pub fit_swarm: Option<String>,
    /// Computed torque control's proportional gain c_P (1/s²); c_D = 2 sqrt(c_P).
    #[arg(
        long,
        value_name = "C",
        default_value_t = 1e3,
        allow_hyphen_values = true
    )]
    pub cp: f64,
    /// PD's basic proportional gain k_p (Table 1 scales it per DOF by segment masses).
    #[arg(
        long,
        value_name = "K",
        default_value_t = 350.0,
        allow_hyphen_values = true
    )]
    pub kp: f64,
    /// PD's basic derivative gain k_D.
    #[arg(
        long,
        value_name = "K",
        default_value_t = 1.0,
        allow_hyphen_values = true
    )]
    pub kd: f64,
    /// The fixed time step in seconds.
    #[arg(
        long,
        value_name = "S",
        default_value_t = 1e-3,
        allow_hyphen_values = true
    )]
    pub step: f64,
    /// `trapezoidal` (implicit, Newton with exact Jacobians), `rk4` or `euler` (semi-implicit).
    #[arg(long, value_name = "NAME", default_value = "trapezoidal")]
    pub integrator: String,
    /// Seconds to simulate, at most the reference's span (default: all of it).
    #[arg(long, value_name = "S", allow_hyphen_values = true)]
    pub duration: Option<f64>,
    /// Samples of the reference per cycle (interpolated to the step by quintic pieces).
    #[arg(long, value_name = "N", default_value_t = 100)]
    pub samples: usize,
    /// A device (an orthosis, seed 001 section 7): a TOML file of `[[attachment]]` parts,
    /// whose inertia joins their segments' in the plant and in the reference's inverse
    /// dynamics, `[[joint_element]]` spring-dampers, which act as passive generalised forces
    /// in the plant beside the controller's (e.g. `gaitgen/data/kafo.toml`), and `[[body]]`
    /// bodies of its own on revolute joints, joined to the limb by `[[spring]]`
    /// spring-dampers, left free by the controller (e.g. `gaitgen/data/kafo_bodies.toml`).
    /// Its torques are reported apart from the controller's, its springs' misalignments and
    /// forces besides.
    #[arg(long, value_name = "DEVICE.toml")]
    pub orthosis: Option<PathBuf>,
    /// The folder to write states.sto, tracking.csv and the plots into (created if needed).
    #[arg(short, long, value_name = "DIR", default_value = "gaitgen-track")]
    pub output: PathBuf,
    #[command(flatten)]
    pub scale: Scale,
}

/// The options of `gaitgen id`.
#[derive(Debug, clap::Args)]
pub struct IdArgs {
    /// The model: a spec with a floating base and a phase of kind `floating`.
    #[arg(value_name = "SPEC.toml")]
    pub spec: PathBuf,
    /// The coordinates: an OpenSim .mot/.sto with `time` and a column per DOF (by name, or as
    /// --coordinate-map says; `inDegrees=yes` for rotations in degrees), or a C3D whose points
    /// are columns `<label>.x|y|z` for the map (gaitgen/data/plugin_gait.toml for Plug-in Gait).
    #[arg(long, value_name = "TRIAL.mot|TRIAL.c3d")]
    pub coordinates: Option<PathBuf>,
    /// A folder of trials instead, run across the cores: every C3D file, and every OpenSim
    /// .mot / .sto of coordinates with the ground reactions of NAME_grf.mot beside it (the
    /// other options apply to each). Each trial's files go to OUTPUT/NAME/; OUTPUT/
    /// batch_summary.csv has a row per trial.
    #[arg(long, value_name = "DIR", conflicts_with_all = ["coordinates", "grf"])]
    pub batch: Option<PathBuf>,
    /// The measured loads: an OpenSim external-loads .mot (per set
    /// `<prefix>ground_force_vx|vy|vz`, `<prefix>ground_force_px|py|pz`, optionally
    /// `<prefix>ground_torque_x|y|z`), or a C3D (one set `plate<k>_` per force plate).
    #[arg(long, value_name = "GRF.mot|GRF.c3d")]
    pub grf: Option<PathBuf>,
    /// Which force set acts on which segment (TOML `[[load]]` segment, force, point, torque:
    /// column prefixes; or OpenSim's ExternalLoads .xml); without it, the floating phase's
    /// loaded segments take the set on their side (`r_`/`right`, `l_`/`left`), and a C3D's
    /// plates the foot whose markers stand on them.
    #[arg(long, value_name = "LOADS.toml|LOADS.xml")]
    pub loads: Option<PathBuf>,
    /// Columns whose names differ from the DOFs' (TOML `[columns]` "col" = { dof, sign, offset,
    /// degrees }, `[fixed]` dof = value).
    #[arg(long, value_name = "MAP.toml")]
    pub coordinate_map: Option<PathBuf>,
    /// The floating phase to run (default: the spec's only one).
    #[arg(long, value_name = "NAME")]
    pub phase: Option<String>,
    /// Low-pass cut-off in Hz of coordinates and loads (zero-lag Butterworth), or `none`.
    #[arg(long, value_name = "HZ|none", default_value = "6")]
    pub cutoff: String,
    /// The first frame's time (s).
    #[arg(long, value_name = "S", allow_negative_numbers = true)]
    pub from: Option<f64>,
    /// The last frame's time (s).
    #[arg(long, value_name = "S", allow_negative_numbers = true)]
    pub to: Option<f64>,
    /// The files' lab frame: `opensim` (X forward, Y up, Z right; the default for .mot/.sto),
    /// `gaitgen` (X right, Y forward, Z up), or for a C3D (Z up) the axis walked along,
    /// `walk+x|walk-x|walk+y|walk-y` (found from the base's motion by default).
    #[arg(long, value_name = "opensim|gaitgen|walk+x|...")]
    pub frame: Option<String>,
    /// `measured`: the loads as measured, the floating base's forces the residuals;
    /// `distributed`: the total load the motion needs, shared between the loaded force sets in
    /// the proportion of their measured vertical forces (no residuals).
    #[arg(long, value_name = "measured|distributed", default_value = "measured")]
    pub method: String,
    /// The folder to write inverse_dynamics.sto, joint_loads.csv, residuals.csv and the plots
    /// (sagittal_moments.svg, ground_reactions.svg) into.
    #[arg(short, long, value_name = "DIR", default_value = "gaitgen-id")]
    pub output: PathBuf,
    #[command(flatten)]
    pub scale: Scale,
}

#[derive(Debug, clap::Args)]
pub struct PredictArgs {
    /// The model (default: the default model).
    #[arg(value_name = "SPEC.toml")]
    pub spec: Option<PathBuf>,
    /// Walking speed (m/s).
    #[arg(long, default_value_t = 1.1, allow_negative_numbers = true)]
    pub speed: f64,
    /// Stride length, both steps (m).
    #[arg(long, default_value_t = 1.2, allow_negative_numbers = true)]
    pub stride: f64,
    /// Where to start: `standing`, `default` (the default cycle) or a cycle file.
    #[arg(long, value_name = "START", default_value = "standing")]
    pub from: String,
    /// Stop after this many seconds (the point reached is written).
    #[arg(
        long,
        value_name = "SECONDS",
        default_value_t = 600.0,
        allow_negative_numbers = true
    )]
    pub time_limit: f64,
    /// At most this many outer (multiplier) iterations.
    #[arg(long, value_name = "N", default_value_t = 50)]
    pub iterations: usize,
    /// Samples per cycle.
    #[arg(long, value_name = "N", default_value_t = 100)]
    pub samples: usize,
    /// Pull the gait towards reference curves: `normative` (the joint angles and pelvis tilt of
    /// Schwartz et al. 2008, for the default model's joints) or a CSV file (`percent`, then a
    /// column per DOF angle in rad or per load column, e.g. `moment.right_knee.x` in Nm/kg).
    #[arg(long, value_name = "NORMATIVE|CSV")]
    pub track: Option<String>,
    /// The tracking term's weight against the effort (default 0.1 with --track).
    #[arg(long, value_name = "W", allow_negative_numbers = true)]
    pub track_weight: Option<f64>,
    /// The folder to write predicted_cycle.toml, cycle.csv and the plots into.
    #[arg(short, long, value_name = "DIR", default_value = "gaitgen-prediction")]
    pub output: PathBuf,
}

/// Why a command failed; `main` prints it and exits with status 1.
#[derive(Debug)]
pub enum CliError {
    /// The spec could not be read or is invalid (every problem, with its place).
    Load(LoadError),
    /// Anything else, as a message that names the file and what is wrong.
    Message(String),
}

impl fmt::Display for CliError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            CliError::Load(e) => e.fmt(f),
            CliError::Message(m) => write!(f, "error: {m}"),
        }
    }
}

impl std::error::Error for CliError {}

impl From<LoadError> for CliError {
    fn from(e: LoadError) -> CliError {
        CliError::Load(e)
    }
}

impl From<SpecErrors> for CliError {
    fn from(e: SpecErrors) -> CliError {
        CliError::Load(LoadError::Spec(e))
    }
}

impl From<crate::output::OutputError> for CliError {
    fn from(e: crate::output::OutputError) -> CliError {
        CliError::Message(e.to_string())
    }
}

pub(crate) fn message(m: impl Into<String>) -> CliError {
    CliError::Message(m.into())
}

/// Loads a spec and applies `--mass` / `--height` (either alone keeps the other at the spec's
/// reference value).
pub(crate) fn load(spec: &Path, scale: Scale) -> Result<Model, CliError> {
    let model = crate::load_spec_file(spec)?;
    if scale.mass.is_none() && scale.height.is_none() {
        return Ok(model);
    }
    let body = model.body.ok_or_else(|| {
        message(format!(
            "{}: --mass and --height need the spec's `[body]` (the mass and height its values describe)",
            spec.display()
        ))
    })?;
    let mass = scale.mass.unwrap_or(body.mass);
    let height = scale.height.unwrap_or(body.height);
    model
        .scaled(mass, height)
        .map_err(|e| message(format!("{}: {e}", spec.display())))
}

/// How messages name the default model.
pub(crate) const DEFAULT_MODEL: &str = "the default model";

/// Loads a spec, or without one the default model: the default skeleton of `gaitgen skeleton`
/// (male, 75 kg, 1.75 m; the same as `generated-model/skeleton.toml`).
pub(crate) fn load_or_default(spec: Option<&Path>) -> Result<Model, CliError> {
    match spec {
        Some(spec) => load(
            spec,
            Scale {
                mass: None,
                height: None,
            },
        ),
        None => {
            let text = default_skeleton_toml(Sex::Male, 75.0, 1.75)
                .map_err(|e| message(format!("{DEFAULT_MODEL}: {e}")))?;
            Ok(crate::load_spec(DEFAULT_MODEL, &text)?)
        }
    }
}

/// How messages name a model: the model of its spec's path, or the default model.
pub(crate) fn model_name(spec: Option<&Path>) -> String {
    spec.map_or(DEFAULT_MODEL.to_string(), |p| {
        format!("the model of {}", p.display())
    })
}

/// `n thing` or `n things`.
pub(crate) fn count(n: usize, thing: &str) -> String {
    if n == 1 {
        format!("1 {thing}")
    } else {
        format!("{n} {thing}s")
    }
}

/// `--samples` within `[min, max]`.
pub(crate) fn check_samples(samples: usize, min: usize, max: usize) -> Result<(), CliError> {
    if (min..=max).contains(&samples) {
        Ok(())
    } else {
        Err(message(format!(
            "--samples must be from {min} to {max}, not {samples}"
        )))
    }
}

pub(crate) fn write_err(e: std::io::Error) -> CliError {
    message(format!("cannot write the output: {e}"))
}

/// Runs a parsed command, writing its report to `out`.
pub fn run(cli: Cli, out: &mut dyn Write) -> Result<(), CliError> {
    match cli.command {
        Command::Check { spec, scale } => check::run(&spec, scale, out),
        Command::Describe { spec, json, scale } => describe::run(&spec, json, scale, out),
        Command::Inverse {
            spec,
            phase,
            input,
            output,
            scale,
        } => inverse::run(&spec, phase.as_deref(), &input, &output, scale, out),
        Command::Generate {
            spec,
            output,
            stats,
            no_std,
            scale,
        } => generate::run(&spec, output.as_deref(), stats, no_std, scale, out),
        Command::Skeleton {
            sex,
            mass,
            height,
            output,
        } => skeleton::run(&sex, mass, height, output.as_deref(), out),
        Command::Import {
            model,
            output,
            feet,
        } => import::run(&model, output.as_deref(), feet.as_deref(), out),
        Command::Fit(args) => fit::run(&args, out),
        Command::Cycle {
            spec,
            cycle,
            output,
            samples,
        } => cycle::run(spec.as_deref(), cycle.as_deref(), &output, samples, out),
        Command::Predict(args) => predict::run(&args, out),
        Command::Id(args) => id::run(&args, out),
        Command::Track(args) => track::run(&args, out),
    }
}
