//! `gaitgen.id`: inverse dynamics of a measured trial, as `gaitgen id` runs it, with the
//! results as arrays and column names (a pandas DataFrame each in one line).

use std::path::PathBuf;

use gaitgen::measured::{self, Frame, Method, Request, results};
use pyo3::prelude::*;
use pyo3::types::PyDict;

use crate::arrays::array;
use crate::error;
use crate::model::Model;

/// Inverse dynamics of a measured trial, the chain of `gaitgen id`: `coordinates` (an OpenSim
/// `.mot` / `.sto`, or a C3D file), `grf` (an OpenSim external-loads `.mot`, or a C3D with
/// force plates), `loads` (a loads TOML or OpenSim `ExternalLoads` XML), `coordinate_map`,
/// `phase` (the floating phase), `cutoff` (Hz, or None for no filtering), `start` and `end`
/// (s), `frame` (`opensim` or `gaitgen`; default as the command) and `method` (`measured`
/// or `distributed`).
///
/// Returns a dict: `time` (frames,), `tau` (frames, columns) with `tau_columns` (OpenSim's
/// names, as in `inverse_dynamics.sto`), `joint_force` and `joint_moment` (frames, joints, 3)
/// with `joints`, `residuals` (frames, 6) with `residual_columns`, `residual_rms`, `summary`
/// (the text the command prints) and `files` (the texts of `inverse_dynamics.sto`,
/// `joint_loads.csv` and `residuals.csv`, byte for byte what the command writes).
#[pyfunction]
#[pyo3(signature = (model, coordinates, grf=None, loads=None, coordinate_map=None, phase=None, cutoff=Some(6.0), start=None, end=None, frame=None, method="measured"))]
#[allow(clippy::too_many_arguments)]
pub fn id<'py>(
    py: Python<'py>,
    model: &Model,
    coordinates: PathBuf,
    grf: Option<PathBuf>,
    loads: Option<PathBuf>,
    coordinate_map: Option<PathBuf>,
    phase: Option<String>,
    cutoff: Option<f64>,
    start: Option<f64>,
    end: Option<f64>,
    frame: Option<&str>,
    method: &str,
) -> PyResult<Bound<'py, PyDict>> {
    if let Some(c) = cutoff
        && !(c.is_finite() && c > 0.0)
    {
        return Err(error(format!(
            "cutoff = {c}: give a frequency in Hz above 0 (e.g. 6), or None to skip filtering"
        )));
    }
    let frame = frame
        .map(|f| {
            Frame::parse(f)
                .ok_or_else(|| error(format!("frame = '{f}': give 'opensim' or 'gaitgen'")))
        })
        .transpose()?;
    let method = Method::parse(method).ok_or_else(|| {
        error(format!(
            "method = '{method}': give 'measured' or 'distributed'"
        ))
    })?;
    let request = Request {
        spec: model.origin.clone(),
        coordinates,
        grf,
        loads,
        coordinate_map,
        phase,
        cutoff,
        from: start,
        to: end,
        frame,
        method,
    };
    let m = &model.model;
    let analysis = py
        .detach(|| measured::run(m, &request))
        .map_err(|e| error(e.to_string()))?;
    let r = &analysis.results;
    let frames = r.time.len();
    let dofs = results::stored_dofs(m);
    let dict = PyDict::new(py);
    dict.set_item("time", array(py, vec![frames], r.time.clone())?)?;
    let tau: Vec<f64> = r
        .tau
        .iter()
        .flat_map(|t| dofs.iter().map(|&d| t[d]))
        .collect();
    dict.set_item("tau", array(py, vec![frames, dofs.len()], tau)?)?;
    let labels: Vec<String> = dofs
        .iter()
        .map(|&d| measured::solve::tau_label(m, d))
        .collect();
    dict.set_item("tau_columns", labels)?;
    let joints: Vec<usize> = m.joints().map(|(b, _)| b).collect();
    for (name, loads) in [
        ("joint_force", &r.joint_force),
        ("joint_moment", &r.joint_moment),
    ] {
        let values: Vec<f64> = loads
            .iter()
            .flat_map(|frame| joints.iter().flat_map(|&b| frame[b].iter().copied()))
            .collect();
        dict.set_item(name, array(py, vec![frames, joints.len(), 3], values)?)?;
    }
    let joint_names: Vec<String> = m.joints().map(|(_, j)| j.name.clone()).collect();
    dict.set_item("joints", joint_names)?;
    if let Some(base) = measured::residual_dofs(m) {
        let values: Vec<f64> = r.tau.iter().flat_map(|t| base.map(|d| t[d])).collect();
        dict.set_item("residuals", array(py, vec![frames, 6], values)?)?;
        dict.set_item("residual_columns", results::residual_names(m).to_vec())?;
    }
    let s = &analysis.summary;
    dict.set_item("residual_rms", array(py, vec![6], s.residual_rms.to_vec())?)?;
    dict.set_item("summary", s.to_string())?;
    let files = PyDict::new(py);
    files.set_item(results::INVERSE_DYNAMICS, &analysis.files.inverse_dynamics)?;
    files.set_item(results::JOINT_LOADS, &analysis.files.joint_loads)?;
    files.set_item(results::RESIDUALS, &analysis.files.residuals)?;
    dict.set_item("files", files)?;
    Ok(dict)
}
