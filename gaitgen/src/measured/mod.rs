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

pub mod coordinates;
pub mod distribute;
pub mod loads;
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
use crate::model::Model;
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
}

impl Frame {
    /// `opensim` or `gaitgen`.
    pub fn parse(text: &str) -> Option<Frame> {
        match text.to_ascii_lowercase().as_str() {
            "opensim" => Some(Frame::OpenSim),
            "gaitgen" => Some(Frame::Gaitgen),
            _ => None,
        }
    }

    pub fn name(self) -> &'static str {
        match self {
            Frame::OpenSim => "opensim",
            Frame::Gaitgen => "gaitgen",
        }
    }

    /// A vector of the file's frame in gaitgen's.
    pub fn to_gaitgen(self, [x, y, z]: [f64; 3]) -> [f64; 3] {
        match self {
            Frame::OpenSim => [z, x, y],
            Frame::Gaitgen => [x, y, z],
        }
    }

    /// A vector of gaitgen's frame in the file's (the inverse of [`Frame::to_gaitgen`]).
    pub fn from_gaitgen(self, [x, y, z]: [f64; 3]) -> [f64; 3] {
        match self {
            Frame::OpenSim => [y, z, x],
            Frame::Gaitgen => [x, y, z],
        }
    }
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
    pub coordinates: std::path::PathBuf,
    pub grf: Option<std::path::PathBuf>,
    pub loads: Option<std::path::PathBuf>,
    pub coordinate_map: Option<std::path::PathBuf>,
    pub phase: Option<String>,
    /// Low-pass cut-off (Hz) of coordinates and loads; `None`: no filtering.
    pub cutoff: Option<f64>,
    pub from: Option<f64>,
    pub to: Option<f64>,
    pub frame: Frame,
    pub method: Method,
}

/// The whole chain: reads the files, maps, filters, differentiates, solves every frame and
/// renders the outputs (nothing is written here).
pub fn run(model: &Model, request: &Request) -> Result<(Files, Summary), IdError> {
    use gaitgen_lab::signal::{ContactOptions, detect_contacts};

    let phase = floating_phase(model, &request.spec, request.phase.as_deref())?;
    if let Some(c) = request.cutoff
        && !(c.is_finite() && c > 0.0)
    {
        return fail(format!(
            "--cutoff {c}: give a frequency above 0 Hz, or `none`"
        ));
    }
    if request.loads.is_some() && request.grf.is_none() {
        return fail("--loads names the force sets of a --grf file: give --grf too");
    }
    let map = request
        .coordinate_map
        .as_deref()
        .map(CoordinateMap::read_file)
        .transpose()?;
    let trial = Signals::read_storage(&request.coordinates)?;
    let coordinates = coordinates::map_coordinates(model, &trial, map.as_ref(), request.frame)?;
    let kinematics = process::kinematics(&coordinates, &trial, request.cutoff)?;
    let rows = solve::select_rows(&trial, request.from, request.to)?;
    let times: Vec<f64> = rows.iter().map(|&i| trial.time[i]).collect();

    let mut loads_used = Vec::new();
    let mut events = Vec::new();
    let aligned = match &request.grf {
        None => Vec::new(),
        Some(path) => {
            let grf = Signals::read_storage(path)?;
            let assignments = match &request.loads {
                Some(file) => loads::assign_from_file(model, &LoadsFile::read_file(file)?, &grf)?,
                None => loads::assign_by_side(model, phase, &loads::find_sets(&grf)?, &grf.origin)?,
            };
            let series = loads::load_series(&assignments, &grf, request.frame)?;
            let rate = grf.rate()?;
            for s in &series {
                loads_used.push((
                    model.segments[s.segment].name.clone(),
                    s.name.clone(),
                    grf.origin.clone(),
                ));
                let contacts =
                    detect_contacts(&s.force[2], rate, grf.time[0], &ContactOptions::default())
                        .map_err(|e| {
                            IdError::Message(format!("{}: set `{}`: {e}", grf.origin, s.name))
                        })?;
                events.push((s.name.clone(), contacts));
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
    )?;
    let files = results::render(model, &results)?;
    let summary = Summary {
        trial: trial.origin.clone(),
        spec: request.spec.clone(),
        phase: model.phases[phase].name.clone(),
        frames: rows.len(),
        span: (times[0], times[times.len() - 1]),
        rate: kinematics.rate,
        cutoff: request.cutoff,
        frame: request.frame,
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
    };
    Ok((files, summary))
}
