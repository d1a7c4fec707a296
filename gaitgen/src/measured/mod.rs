//! Inverse dynamics of a measured trial (`gaitgen id`): the lab chain in one call, from the
//! files of a gait lab to joint loads and residuals, through a spec's floating phase (the
//! anatomical root on a free six-DOF base, the measured loads as external wrenches, the base's
//! six generalised forces the residuals).
//!
//! The chain, one module per step:
//!
//! 1. [`trial`]: a trial's signals, source-independent ([`Signals`]: times, named columns, the
//!    file line of each row). Read today from OpenSim `.mot` / `.sto` files
//!    ([`Signals::read_storage`], through `gaitgen_lab::storage`); a C3D reader will produce the
//!    same [`Signals`] (points as coordinates after a model fit is not in scope; its force
//!    plates as force sets). The sample rate is checked to be uniform ([`Signals::rate`]).
//! 2. [`coordinates`]: the columns of the coordinates file mapped to the model's DOFs, by name
//!    or by a coordinate map (TOML, [`CoordinateMap`]); degrees to radians; the floating
//!    translations from the lab frame to gaitgen's ([`Frame`]).
//! 3. [`loads`]: the force sets of an OpenSim external-loads file and the segments they act on
//!    (a loads TOML, [`LoadsFile`], or the phase's loaded segments by side); each set as a
//!    force and a moment about the ground origin in gaitgen's frame.
//! 4. [`process`]: zero-lag Butterworth low-pass of the coordinates and the loads (force and
//!    moment about the origin), velocities and accelerations by 6th-order differences, the
//!    loads interpolated to the coordinates' times.
//! 5. [`solve`]: the reference solver on the floating phase at every frame within
//!    `--from`/`--to`; a result that is not finite is an error naming the frame and the column.
//!    With `--method distributed` ([`distribute`]) the loads applied are instead the total the
//!    motion needs, shared between the loaded sets as measured.
//! 6. [`results`]: `inverse_dynamics.sto`, `joint_loads.csv`, `residuals.csv` and the summary.
//!
//! # Frames
//!
//! gaitgen's ground frame is X right, Y forward, Z up. OpenSim's lab frame is X forward, Y up,
//! Z right. With [`Frame::OpenSim`] every vector read from the files is mapped as
//! `gaitgen (x, y, z) = OpenSim (z, x, y)` (a proper rotation: signs are kept): the forces,
//! points of application and torques of the loads, and the floating base's translations. For
//! the translations, the columns that map to the base's first, second and third DOF (by name,
//! or by the coordinate map) are read as the file frame's x, y and z; so with the default
//! names `pelvis_tx|ty|tz`, the model's `pelvis_tx` (gaitgen X, right) takes the file's
//! `pelvis_tz` (OpenSim Z, right), `pelvis_ty` (forward) takes `pelvis_tx` and `pelvis_tz`
//! (up) takes `pelvis_ty`. Nothing else is mapped: the base's rotations are the spec's axis
//! sequence about gaitgen's axes (for an OpenSim pelvis, tilt about Z_os, list about X_os and
//! rotation about Y_os are, in that order, gaitgen's X, Y, Z: the default skeleton's `XYZ`
//! sequence with the DOFs `pelvis_tilt`, `pelvis_list`, `pelvis_rotation`), and joint angles
//! are the model's (give signs and offsets in the coordinate map where the conventions
//! differ). [`Frame::Gaitgen`] reads everything as it is. The outputs are in gaitgen's frame
//! and the model's DOFs.

pub mod batch;
pub mod c3d;
pub mod coordinates;
pub mod distribute;
pub mod external_loads;
pub mod loads;
pub mod plots;
pub mod process;
pub mod results;
pub mod solve;
pub mod trial;

use std::fmt;

pub use coordinates::{ColumnMap, CoordinateMap, Coordinates};
pub use loads::{Assignment, ForceSet, LoadSeries, LoadsFile};
pub use process::Kinematics;
pub use results::{Files, Summary};
pub use solve::Results;
pub use trial::Signals;

use crate::diagnostics::SpecErrors;
use crate::model::{GroundFrame, Model};
use crate::spec::PhaseKind;

/// Why the chain stopped: a message that names the file and the place, or every problem of a
/// TOML file (loads, coordinate map) with its line and column.
#[derive(Debug)]
pub enum IdError {
    Message(String),
    Located(SpecErrors),
}

impl fmt::Display for IdError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            IdError::Message(m) => write!(f, "{m}"),
            IdError::Located(e) => write!(f, "{e}"),
        }
    }
}

impl std::error::Error for IdError {}

/// `x` with at most `decimals` decimals, without trailing zeros.
pub(crate) fn trimmed(x: f64, decimals: usize) -> String {
    let text = format!("{x:.decimals$}");
    let text = if text.contains('.') {
        text.trim_end_matches('0').trim_end_matches('.').to_string()
    } else {
        text
    };
    if text == "-0" { "0".to_string() } else { text }
}

pub(crate) fn fail<T>(m: impl Into<String>) -> Result<T, IdError> {
    Err(IdError::Message(m.into()))
}

/// The lab frame the files' vectors are in (see the module's documentation).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Frame {
    /// X forward, Y up, Z right: mapped as gaitgen `(x, y, z)` = OpenSim `(z, x, y)`.
    OpenSim,
    /// X right, Y forward, Z up: read as it is.
    Gaitgen,
    /// A lab with Z up whose subject walks along its X axis (`along_y` false) or its Y axis,
    /// in the positive direction (`forward`) or the negative one: gaitgen's Y is the walking
    /// direction, Z the lab's Z, X = Y x Z (to the right). `walk+x`: gaitgen `(x, y, z)` = lab
    /// `(-y, x, z)`; `walk-x`: `(y, -x, z)`; `walk+y`: `(x, y, z)`; `walk-y`: `(-x, -y, z)`.
    /// C3D files (Vicon: X or Y along the walkway, Z up) are read so, the direction found from
    /// the base's motion.
    Walking { along_y: bool, forward: bool },
}

impl Frame {
    /// `opensim` or `gaitgen`.
    pub fn parse(text: &str) -> Option<Frame> {
        let walking = |along_y, forward| Some(Frame::Walking { along_y, forward });
        match text.to_ascii_lowercase().as_str() {
            "opensim" => Some(Frame::OpenSim),
            "gaitgen" => Some(Frame::Gaitgen),
            "walk+x" => walking(false, true),
            "walk-x" => walking(false, false),
            "walk+y" => walking(true, true),
            "walk-y" => walking(true, false),
            _ => None,
        }
    }

    pub fn name(self) -> &'static str {
        match self {
            Frame::OpenSim => "opensim",
            Frame::Gaitgen => "gaitgen",
            Frame::Walking {
                along_y: false,
                forward: true,
            } => "walk+x",
            Frame::Walking {
                along_y: false,
                forward: false,
            } => "walk-x",
            Frame::Walking {
                along_y: true,
                forward: true,
            } => "walk+y",
            Frame::Walking {
                along_y: true,
                forward: false,
            } => "walk-y",
        }
    }

    /// A vector of the file's frame in gaitgen's.
    pub fn to_gaitgen(self, [x, y, z]: [f64; 3]) -> [f64; 3] {
        match self {
            Frame::OpenSim => [z, x, y],
            Frame::Gaitgen => [x, y, z],
            Frame::Walking { along_y, forward } => match (along_y, forward) {
                (false, true) => [-y, x, z],
                (false, false) => [y, -x, z],
                (true, true) => [x, y, z],
                (true, false) => [-x, -y, z],
            },
        }
    }

    /// A vector of gaitgen's frame in the file's (the inverse of [`Frame::to_gaitgen`]).
    pub fn from_gaitgen(self, [x, y, z]: [f64; 3]) -> [f64; 3] {
        match self {
            Frame::OpenSim => [y, z, x],
            Frame::Gaitgen => [x, y, z],
            Frame::Walking { along_y, forward } => match (along_y, forward) {
                (false, true) => [y, -x, z],
                (false, false) => [-y, x, z],
                (true, true) => [x, y, z],
                (true, false) => [-x, -y, z],
            },
        }
    }
}

/// The frame of the model's own ground: the spec's `ground_frame` (without one, told by the
/// gravity: straight down OpenSim's -Y, as `gaitgen import` keeps an OpenSim model's ground and
/// gravity, is [`Frame::OpenSim`]; any other, [`Frame::Gaitgen`], X right, Y forward, Z up).
pub fn model_frame(model: &Model) -> Frame {
    match model.ground_frame {
        GroundFrame::OpenSim => Frame::OpenSim,
        GroundFrame::Gaitgen => Frame::Gaitgen,
    }
}

/// The index (0, 1, 2) of the model's vertical axis, in its ground frame (Y for a model in
/// OpenSim's frame, else Z).
pub fn up_axis(model: &Model) -> usize {
    match model_frame(model) {
        Frame::OpenSim => 1,
        _ => 2,
    }
}

/// A vector of the files' `frame` in the ground frame `model` (the model's,
/// [`model_frame`]): to gaitgen's, then from gaitgen's to the model's. For an imported
/// OpenSim model and OpenSim's files this is the identity.
pub fn to_model(frame: Frame, model: Frame, v: [f64; 3]) -> [f64; 3] {
    model.from_gaitgen(frame.to_gaitgen(v))
}

/// The six DOFs whose generalised forces are the residuals, forces first: the floating base's
/// (its three translations, then its three rotations), or, for a model whose root has a
/// general joint to the ground of three translational and three rotational DOFs (an
/// imported OpenSim model's `ground_pelvis`), that joint's translational DOFs in order, then
/// its rotational ones. `None` when the model has neither.
pub fn residual_dofs(model: &Model) -> Option<[usize; 6]> {
    if let Some(b) = &model.floating {
        return Some(std::array::from_fn(|k| b.first_dof + k));
    }
    let joint = model.segments[model.root()].joint.as_ref()?;
    if !matches!(joint.kind, crate::model::JointKind::General { .. }) {
        return None;
    }
    let (forces, moments): (Vec<usize>, Vec<usize>) =
        joint.dofs().partition(|&d| model.is_translational(d));
    if forces.len() != 3 || moments.len() != 3 {
        return None;
    }
    Some(std::array::from_fn(|k| {
        if k < 3 { forces[k] } else { moments[k - 3] }
    }))
}

/// How the measured loads are used.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Method {
    /// As measured: the floating base's generalised forces are the residuals.
    Measured,
    /// The total the motion needs, shared between the loaded sets in the proportion of their
    /// measured vertical forces ([`distribute`]): no residuals.
    Distributed,
}

impl Method {
    /// `measured` or `distributed`.
    pub fn parse(text: &str) -> Option<Method> {
        match text.to_ascii_lowercase().as_str() {
            "measured" => Some(Method::Measured),
            "distributed" => Some(Method::Distributed),
            _ => None,
        }
    }
}

/// The floating phase to run: `name`, or the model's only floating phase. `spec` names the
/// model in messages.
pub fn floating_phase(model: &Model, spec: &str, name: Option<&str>) -> Result<usize, IdError> {
    let floating: Vec<usize> = (0..model.phases.len())
        .filter(|&p| model.phases[p].kind == PhaseKind::Floating)
        .collect();
    let names = |ps: &[usize]| {
        ps.iter()
            .map(|&p| format!("`{}`", model.phases[p].name))
            .collect::<Vec<_>>()
            .join(", ")
    };
    if let Some(name) = name {
        let Some(p) = model.phase_id(name) else {
            let all: Vec<usize> = (0..model.phases.len()).collect();
            let hint =
                crate::diagnostics::closest(name, model.phases.iter().map(|p| p.name.as_str()))
                    .map_or(String::new(), |c| format!(" (did you mean `{c}`?)"));
            return fail(format!(
                "{spec}: no phase `{name}`{hint}; the phases are: {}",
                names(&all)
            ));
        };
        if model.phases[p].kind != PhaseKind::Floating {
            return fail(format!(
                "{spec}: phase `{name}` is not floating (measured inverse dynamics runs a phase \
                 of kind `floating`); {}",
                if floating.is_empty() {
                    "the spec has none".to_string()
                } else {
                    format!("its floating phases: {}", names(&floating))
                }
            ));
        }
        return Ok(p);
    }
    match floating.as_slice() {
        [p] => Ok(*p),
        [] => fail(format!(
            "{spec}: the spec has no floating phase; measured inverse dynamics needs a \
             `[floating_base]` and a `[[phase]]` of kind `floating` whose `loads` name the \
             segments the measured loads act on"
        )),
        _ => fail(format!(
            "{spec}: the spec has {} floating phases ({}); choose one with --phase",
            floating.len(),
            names(&floating)
        )),
    }
}

/// What `gaitgen id` is asked to do (the files are read by [`run`]).
#[derive(Clone, Debug)]
pub struct Request {
    /// The spec's name in messages.
    pub spec: String,
    /// An OpenSim `.mot` / `.sto`, or a C3D file (its points).
    pub coordinates: std::path::PathBuf,
    /// An OpenSim external-loads `.mot`, or a C3D file (its force plates).
    pub grf: Option<std::path::PathBuf>,
    /// A loads TOML, or OpenSim's `ExternalLoads` XML.
    pub loads: Option<std::path::PathBuf>,
    pub coordinate_map: Option<std::path::PathBuf>,
    pub phase: Option<String>,
    /// Low-pass cut-off (Hz) of coordinates and loads; `None`: no filtering.
    pub cutoff: Option<f64>,
    pub from: Option<f64>,
    pub to: Option<f64>,
    /// `None`: OpenSim's for `.mot` / `.sto` coordinates; for a C3D, the Z-up lab walked along
    /// the axis the base's origin point moves along ([`c3d::walking_frame`]).
    pub frame: Option<Frame>,
    pub method: Method,
}

/// What one trial's inverse dynamics gives: the output files' texts, the summary printed, and
/// the numbers the files hold.
#[derive(Clone, Debug)]
pub struct Analysis {
    pub files: Files,
    pub summary: Summary,
    pub results: solve::Results,
}

/// The whole chain ([`run_with_progress`] without progress).
pub fn run(model: &Model, request: &Request) -> Result<Analysis, IdError> {
    run_with_progress(model, request, &mut |_, _| {})
}

/// The whole chain: reads the files, maps, filters, differentiates, solves every frame
/// (telling `progress` the frames done and in all) and renders the outputs and plots (nothing
/// is written here).
pub fn run_with_progress(
    model: &Model,
    request: &Request,
    progress: &mut dyn FnMut(usize, usize),
) -> Result<Analysis, IdError> {
    use gaitgen_lab::signal::{ContactOptions, detect_contacts};

    let phase = floating_phase(model, &request.spec, request.phase.as_deref())?;
    if let Some(c) = request.cutoff
        && !(c.is_finite() && c > 0.0)
    {
        return fail(format!(
            "--cutoff {c}: give a frequency above 0 Hz, or `none`"
        ));
    }
    let loads_file = request
        .loads
        .as_deref()
        .map(LoadsFile::read_file)
        .transpose()?;
    let grf_path = request.grf.clone().or_else(|| {
        loads_file
            .as_ref()
            .and_then(|l| l.datafile.clone())
            .filter(|p| p.is_file())
    });
    if loads_file.is_some() && grf_path.is_none() {
        return fail(
            "--loads names the force sets of a --grf file: give --grf too (or an ExternalLoads \
             XML whose <datafile> names an existing file)",
        );
    }
    let map = request
        .coordinate_map
        .as_deref()
        .map(CoordinateMap::read_file)
        .transpose()?;
    let coordinates_c3d = c3d::is_c3d(&request.coordinates)
        .then(|| c3d::read(&request.coordinates))
        .transpose()?;
    let trial = match &coordinates_c3d {
        Some(file) => c3d::point_signals(file)?,
        None => Signals::read_storage(&request.coordinates)?,
    };
    let frame = match (request.frame, &coordinates_c3d) {
        (Some(f), _) => f,
        (None, None) => Frame::OpenSim,
        (None, Some(_)) => {
            let Some(base) = map.as_ref().and_then(|m| m.base.as_ref()) else {
                return fail(format!(
                    "{}: a C3D trial's floating base comes from points: give a coordinate map \
                     with `[base]` (e.g. gaitgen/data/plugin_gait.toml for Plug-in Gait's \
                     outputs), or --frame and columns for the base's DOFs",
                    trial.origin
                ));
            };
            if trial.column(&format!("{}.x", base.origin.0)).is_none() {
                // The map's check below names the missing point at its place in the map.
                Frame::Gaitgen
            } else {
                c3d::walking_frame(&trial, &base.origin.0)?
            }
        }
    };
    if model_frame(model) == Frame::OpenSim && frame != Frame::OpenSim {
        return fail(format!(
            "--frame {}: the model {} is in OpenSim's frame (its ground frame is `opensim`, as \
             `gaitgen import` keeps an OpenSim model's ground), so its coordinates, e.g. the \
             pelvis translations, are OpenSim's and the loads must be too: give the files in \
             OpenSim's frame with --frame opensim (the default for .mot / .sto)",
            frame.name(),
            request.spec
        ));
    }
    let coordinates = coordinates::map_coordinates(model, &trial, map.as_ref(), frame)?;
    let kinematics = process::kinematics(&coordinates, &trial, request.cutoff)?;
    let rows = solve::select_rows(&trial, request.from, request.to)?;
    let times: Vec<f64> = rows.iter().map(|&i| trial.time[i]).collect();
    let span = (times[0], times[times.len() - 1]);

    let mut notes = Vec::new();
    let mut loads_used = Vec::new();
    let mut events = Vec::new();
    let mut strikes = plots::Strikes::default();
    if let Some(file) = &coordinates_c3d {
        let c3d_events = file.events().map_err(|e| IdError::Message(e.to_string()))?;
        for e in &c3d_events {
            if !e.label.eq_ignore_ascii_case("foot strike") {
                continue;
            }
            match e.context.to_ascii_lowercase().as_str() {
                "right" => strikes.right.push(e.time),
                "left" => strikes.left.push(e.time),
                _ => {}
            }
        }
        if !strikes.right.is_empty() || !strikes.left.is_empty() {
            strikes.source = format!("{}'s EVENT foot strikes", file.origin);
        }
        // A subject's numbers are noted only where they are numbers a subject has.
        let plausible = |x: Option<f64>| x.filter(|x| x.is_finite() && *x > 0.0);
        if let (Some(mass), Some(height)) = (plausible(file.body_mass()), plausible(file.height()))
        {
            let height = height * file.points.metres_per_unit().unwrap_or(1e-3);
            notes.push(format!(
                "subject (C3D PROCESSING): {} kg, {} m; the model: {} kg{} (rescale it with \
                 --mass and --height)",
                trimmed(mass, 2),
                trimmed(height, 3),
                trimmed(model.total_mass(), 2),
                model
                    .body
                    .as_ref()
                    .map_or(String::new(), |b| format!(", {} m", trimmed(b.height, 3)))
            ));
        }
    }
    let aligned = match &grf_path {
        None => Vec::new(),
        Some(path) => {
            let (grf, assignments) = if c3d::is_c3d(path) {
                let same = coordinates_c3d
                    .as_ref()
                    .filter(|_| path.as_path() == request.coordinates.as_path());
                let owned;
                let file = match same {
                    Some(f) => f,
                    None => {
                        owned = c3d::read(path)?;
                        &owned
                    }
                };
                let (grf, plates) = c3d::plate_signals(file)?;
                let assignments = match &loads_file {
                    Some(l) => loads::assign_from_file(model, l, &grf)?,
                    None => c3d::assign_plates(model, phase, file, &grf, &plates, span)?,
                };
                let unused: Vec<String> = plates
                    .iter()
                    .filter(|p| !assignments.iter().any(|a| a.set.name == p.set.name))
                    .map(|p| format!("`{}`", p.set.name))
                    .collect();
                if !unused.is_empty() {
                    notes.push(format!(
                        "plates not applied (not stepped on within the frames, or not named in \
                         the loads file): {}",
                        unused.join(", ")
                    ));
                }
                (grf, assignments)
            } else {
                let grf = Signals::read_storage(path)?;
                let assignments = match &loads_file {
                    Some(file) => loads::assign_from_file(model, file, &grf)?,
                    None => {
                        loads::assign_by_side(model, phase, &loads::find_sets(&grf)?, &grf.origin)?
                    }
                };
                (grf, assignments)
            };
            let series = loads::load_series(&assignments, &grf, frame, model_frame(model))?;
            let rate = grf.rate()?;
            let up = up_axis(model);
            let from_loads = strikes.source.is_empty();
            for s in &series {
                loads_used.push((
                    model.segments[s.segment].name.clone(),
                    s.name.clone(),
                    grf.origin.clone(),
                ));
                let contacts =
                    detect_contacts(&s.force[up], rate, grf.time[0], &ContactOptions::default())
                        .map_err(|e| {
                            IdError::Message(format!("{}: set `{}`: {e}", grf.origin, s.name))
                        })?;
                if from_loads {
                    let strike_times = contacts.iter().filter_map(|c| c.foot_strike);
                    match loads::side(&model.segments[s.segment].name) {
                        Some(true) => strikes.right.extend(strike_times),
                        Some(false) => strikes.left.extend(strike_times),
                        None => {}
                    }
                }
                events.push((s.name.clone(), contacts));
            }
            if from_loads {
                strikes.source = "foot strikes from the loads' vertical force".to_string();
            }
            process::loads_at(&series, &grf, request.cutoff, &times)?
        }
    };
    if request.method == Method::Distributed && aligned.is_empty() {
        return fail(
            "--method distributed shares the total load between the measured force sets: give \
             --grf (and --loads where needed)",
        );
    }
    let results = solve::solve_frames(
        model,
        phase,
        &kinematics,
        &aligned,
        &rows,
        &trial,
        request.method,
        progress,
    )?;
    let mut files = results::render(model, &results)?;
    if strikes.source.is_empty() {
        strikes.source = "no events".to_string();
    }
    files.plots = plots::render(model, &results, &aligned, kinematics.rate, &strikes)?;
    notes.push(plots::describe(&strikes, &results));
    let summary = Summary {
        trial: trial.origin.clone(),
        spec: request.spec.clone(),
        phase: model.phases[phase].name.clone(),
        frames: rows.len(),
        span,
        rate: kinematics.rate,
        cutoff: request.cutoff,
        frame,
        model_frame: model_frame(model),
        in_degrees: coordinates.in_degrees,
        loads: loads_used,
        unused: coordinates.unused.clone(),
        peaks: results::peaks(model, &results),
        residual_names: results::residual_names(model),
        residual_rms: results::residual_rms(model, &results),
        height: model.body.as_ref().map(|b| b.height),
        events,
        method: request.method,
        sharing: results::sharing_figures(&results),
        notes,
    };
    Ok(Analysis {
        files,
        summary,
        results,
    })
}
