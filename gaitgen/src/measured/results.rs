//! What `gaitgen id` writes and prints.
//!
//! * `inverse_dynamics.sto` (OpenSim's layout, through `gaitgen_lab::storage`, `inDegrees=no`):
//!   `time`, then per DOF but the rollover DOF its generalised force, named as OpenSim's
//!   inverse dynamics tool names them: `<dof>_force` (N) for the floating base's
//!   translations, `<dof>_moment` (Nm) for the rotations (the base's, then every joint DOF's).
//!   The base's six are the residuals; its forces are along gaitgen's ground axes.
//! * `joint_loads.csv`: `time`, `force.<joint>.x|y|z` (N) for every joint, then
//!   `moment.<joint>.x|y|z` (Nm): what the parent segment exerts on the child at the joint
//!   centre, in the child's frame (the columns of `gaitgen inverse`).
//! * `residuals.csv`: `time`, `F_x`, `F_y`, `F_z` (N: the base's translation DOFs, gaitgen's
//!   ground X right, Y forward, Z up), `M_<a>` (Nm: its rotation DOFs, named by the axes of
//!   its sequence, e.g. `M_x`, `M_y`, `M_z` for `XYZ`), then the same as percentages:
//!   `F_*_percent_bw` (of body weight, total mass x |gravity|) and, when the spec has a
//!   `[body]` height, `M_*_percent_bw_height` (of body weight x height).
//!
//! Numbers are written in the shortest form that reads back to the same f64; a zero as `0.0`.

use gaitgen_lab::signal::Contact;
use gaitgen_lab::storage::Storage;

use super::solve::{Results, tau_label};
use super::{Frame, IdError, Method, trimmed};
use crate::model::Model;

/// The texts of the three output files.
#[derive(Clone, Debug)]
pub struct Files {
    pub inverse_dynamics: String,
    pub joint_loads: String,
    pub residuals: String,
    /// The SVG plots ([`super::plots`]): file name, text.
    pub plots: Vec<(String, String)>,
}

pub const INVERSE_DYNAMICS: &str = "inverse_dynamics.sto";
pub const JOINT_LOADS: &str = "joint_loads.csv";
pub const RESIDUALS: &str = "residuals.csv";

fn csv(header: &[String], rows: impl Iterator<Item = Vec<f64>>) -> String {
    use std::fmt::Write;
    let mut text = header.join(",");
    text.push('\n');
    for row in rows {
        for (k, x) in row.into_iter().enumerate() {
            if k > 0 {
                text.push(',');
            }
            // Zeros as 0.0 whatever their sign; writing to a String cannot fail.
            let x = if x == 0.0 { 0.0 } else { x };
            let _ = write!(text, "{x:?}");
        }
        text.push('\n');
    }
    text
}

/// The residual columns' names: forces, moments (by the base's axis letters).
pub fn residual_names(model: &Model) -> [String; 6] {
    if model.floating.is_none()
        && let Some(dofs) = super::residual_dofs(model)
    {
        // The root's general joint (an imported OpenSim model's): by its DOFs.
        return std::array::from_fn(|k| {
            format!(
                "{}_{}",
                if k < 3 { "F" } else { "M" },
                model.dofs[dofs[k]].name
            )
        });
    }
    let axes: Vec<char> = model.floating.as_ref().map_or(vec!['x', 'y', 'z'], |b| {
        b.rotation
            .axes()
            .iter()
            .map(|a| a.letter().to_ascii_lowercase())
            .collect()
    });
    let m = |k: usize| format!("M_{}", axes.get(k).copied().unwrap_or('?'));
    [
        "F_x".to_string(),
        "F_y".to_string(),
        "F_z".to_string(),
        m(0),
        m(1),
        m(2),
    ]
}

/// The residual DOFs ([`super::residual_dofs`]); a model with neither a floating base nor a
/// six-DOF general root joint reports its first six DOFs.
fn residual_dofs(model: &Model) -> [usize; 6] {
    super::residual_dofs(model).unwrap_or(std::array::from_fn(|k| k.min(model.dofs.len() - 1)))
}

/// Body weight (N): total mass times the magnitude of gravity.
pub fn body_weight(model: &Model) -> f64 {
    let g = model.gravity;
    model.total_mass() * (g[0] * g[0] + g[1] * g[1] + g[2] * g[2]).sqrt()
}

/// The DOFs `inverse_dynamics.sto` has a column for, in order: every DOF but the idle
/// rollover DOF.
pub fn stored_dofs(model: &Model) -> Vec<usize> {
    (0..model.dofs.len())
        .filter(|&d| d != model.rollover.dof)
        .collect()
}

/// Renders the three files.
pub fn render(model: &Model, results: &Results) -> Result<Files, IdError> {
    let dofs = stored_dofs(model);
    let labels: Vec<String> = dofs.iter().map(|&d| tau_label(model, d)).collect();
    let columns: Vec<Vec<f64>> = dofs
        .iter()
        .map(|&d| results.tau.iter().map(|t| t[d]).collect())
        .collect();
    let mut storage = Storage::new("Inverse Dynamics", labels, results.time.clone(), columns)
        .map_err(|e| IdError::Message(format!("{INVERSE_DYNAMICS}: {e}")))?;
    storage.in_degrees = Some(false);
    storage.metadata.push((
        "generator".to_string(),
        format!("gaitgen id {}", env!("CARGO_PKG_VERSION")),
    ));
    let inverse_dynamics = storage
        .to_text()
        .map_err(|e| IdError::Message(format!("{INVERSE_DYNAMICS}: {e}")))?;

    let mut header = vec!["time".to_string()];
    for kind in ["force", "moment"] {
        for (_, j) in model.joints() {
            header.extend(["x", "y", "z"].map(|a| format!("{kind}.{}.{a}", j.name)));
        }
    }
    let joints: Vec<usize> = model.joints().map(|(b, _)| b).collect();
    let joint_loads = csv(
        &header,
        (0..results.time.len()).map(|f| {
            let mut row = vec![results.time[f]];
            for loads in [&results.joint_force[f], &results.joint_moment[f]] {
                for &b in &joints {
                    row.extend(loads[b].iter().copied());
                }
            }
            row
        }),
    );

    let names = residual_names(model);
    let weight = body_weight(model);
    let height = model.body.as_ref().map(|b| b.height);
    let mut header = vec!["time".to_string()];
    header.extend(names.iter().cloned());
    header.extend(names[..3].iter().map(|n| format!("{n}_percent_bw")));
    if height.is_some() {
        header.extend(names[3..].iter().map(|n| format!("{n}_percent_bw_height")));
    }
    let dofs = residual_dofs(model);
    let residuals = csv(
        &header,
        (0..results.time.len()).map(|f| {
            let r: [f64; 6] = dofs.map(|d| results.tau[f][d]);
            let r = &r[..];
            let mut row = vec![results.time[f]];
            row.extend_from_slice(r);
            row.extend(r[..3].iter().map(|x| 100.0 * x / weight));
            if let Some(h) = height {
                row.extend(r[3..].iter().map(|x| 100.0 * x / (weight * h)));
            }
            row
        }),
    );
    Ok(Files {
        inverse_dynamics,
        joint_loads,
        residuals,
        plots: Vec::new(),
    })
}

/// A DOF's extreme generalised forces per body mass.
#[derive(Clone, Debug)]
pub struct Peak {
    pub dof: String,
    pub max: (f64, f64),
    pub min: (f64, f64),
}

/// What `gaitgen id` prints.
#[derive(Clone, Debug)]
pub struct Summary {
    pub trial: String,
    pub spec: String,
    pub phase: String,
    pub frames: usize,
    pub span: (f64, f64),
    pub rate: f64,
    pub cutoff: Option<f64>,
    pub frame: Frame,
    /// The model's own ground frame ([`super::model_frame`]).
    pub model_frame: Frame,
    pub in_degrees: bool,
    /// (segment, set, GRF file).
    pub loads: Vec<(String, String, String)>,
    pub unused: Vec<String>,
    pub peaks: Vec<Peak>,
    pub residual_names: [String; 6],
    /// RMS over the frames: forces in % of body weight; moments in % of body weight x height
    /// when `height` is known, else in Nm.
    pub residual_rms: [f64; 6],
    pub height: Option<f64>,
    /// Per force set: the contacts its vertical force shows (threshold 20 N).
    pub events: Vec<(String, Vec<Contact>)>,
    pub method: Method,
    /// The distributed method: frames shared, RMS and largest centre-of-pressure correction
    /// (m), largest change of a set's force (N).
    pub sharing: Option<SharingFigures>,
    /// Lines printed last (the plots' cycles, the subject of a C3D file, ...).
    pub notes: Vec<String>,
}

/// What the distributed method changed, over the frames.
#[derive(Clone, Copy, Debug)]
pub struct SharingFigures {
    pub frames: usize,
    pub correction_rms: f64,
    pub correction_max: f64,
    pub force_change_max: f64,
}

pub fn sharing_figures(results: &Results) -> Option<SharingFigures> {
    if results.sharing.is_empty() {
        return None;
    }
    let d: Vec<f64> = results
        .sharing
        .iter()
        .filter_map(|s| s.correction.map(|[x, y]| x.hypot(y)))
        .collect();
    let frames = d.len();
    Some(SharingFigures {
        frames,
        correction_rms: (d.iter().map(|x| x * x).sum::<f64>() / frames.max(1) as f64).sqrt(),
        correction_max: d.iter().copied().fold(0.0, f64::max),
        force_change_max: results
            .sharing
            .iter()
            .map(|s| s.force_change)
            .fold(0.0, f64::max),
    })
}

/// The sagittal DOFs (`_x` of the hips, knees, ankles; OpenSim's `hip_flexion_*`,
/// `knee_angle_*`, `ankle_angle_*`) if the model has them, else every joint DOF.
pub fn peak_dofs(model: &Model) -> Vec<usize> {
    let joint_dofs: Vec<usize> = model.joints().flat_map(|(_, j)| j.dofs()).collect();
    let sagittal: Vec<usize> = joint_dofs
        .iter()
        .copied()
        .filter(|&d| {
            let n = &model.dofs[d].name;
            (n.ends_with("_x") && ["hip", "knee", "ankle"].iter().any(|j| n.contains(j)))
                || ["hip_flexion", "knee_angle", "ankle_angle"]
                    .iter()
                    .any(|j| n.starts_with(j))
        })
        .collect();
    if sagittal.is_empty() {
        joint_dofs
    } else {
        sagittal
    }
}

pub fn peaks(model: &Model, results: &Results) -> Vec<Peak> {
    let mass = model.total_mass();
    peak_dofs(model)
        .into_iter()
        .map(|d| {
            let mut max = (f64::NEG_INFINITY, 0.0);
            let mut min = (f64::INFINITY, 0.0);
            for (f, tau) in results.tau.iter().enumerate() {
                let v = tau[d] / mass;
                if v > max.0 {
                    max = (v, results.time[f]);
                }
                if v < min.0 {
                    min = (v, results.time[f]);
                }
            }
            Peak {
                dof: model.dofs[d].name.clone(),
                max,
                min,
            }
        })
        .collect()
}

pub fn residual_rms(model: &Model, results: &Results) -> [f64; 6] {
    let dofs = residual_dofs(model);
    let weight = body_weight(model);
    let height = model.body.as_ref().map(|b| b.height);
    let frames = results.tau.len().max(1) as f64;
    std::array::from_fn(|k| {
        let rms = (results
            .tau
            .iter()
            .map(|t| t[dofs[k]] * t[dofs[k]])
            .sum::<f64>()
            / frames)
            .sqrt();
        match (k < 3, height) {
            (true, _) => 100.0 * rms / weight,
            (false, Some(h)) => 100.0 * rms / (weight * h),
            (false, None) => rms,
        }
    })
}

fn short(x: f64) -> String {
    if x == 0.0 {
        "0".to_string()
    } else if x.abs() >= 1e-2 && x.abs() < 1e5 {
        format!("{x:.3}")
    } else {
        format!("{x:.2e}")
    }
}

impl std::fmt::Display for Summary {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        writeln!(
            f,
            "{}: {} frames from {} s to {} s ({} Hz), floating phase `{}` of {}",
            self.trial,
            self.frames,
            trimmed(self.span.0, 4),
            trimmed(self.span.1, 4),
            trimmed(self.rate, 3),
            self.phase,
            self.spec
        )?;
        match self.cutoff {
            Some(c) => writeln!(
                f,
                "cut-off: {c} Hz (zero-lag 2nd-order Butterworth, forward and backward; \
                 coordinates and loads)"
            )?,
            None => writeln!(f, "cut-off: none (no filtering)")?,
        }
        let degrees = if self.in_degrees {
            "degrees"
        } else {
            "radians"
        };
        match (self.model_frame, self.frame) {
            (Frame::OpenSim, Frame::OpenSim) => writeln!(
                f,
                "frame: opensim, the model's own (its ground frame is OpenSim's, as \
                 imported): loads read as they are; rotations in {degrees}"
            )?,
            (_, Frame::OpenSim) => writeln!(
                f,
                "frame: opensim (loads and floating translations as gaitgen (x, y, z) = \
                 OpenSim (z, x, y)); rotations in {}",
                if self.in_degrees {
                    "degrees"
                } else {
                    "radians"
                }
            )?,
            (_, Frame::Walking { .. }) => writeln!(
                f,
                "frame: {} (a Z-up lab, walking along {}; loads and points as gaitgen (x, y, z) \
                 = lab {})",
                self.frame.name(),
                &self.frame.name()[4..],
                match self.frame.name() {
                    "walk+x" => "(-y, x, z)",
                    "walk-x" => "(y, -x, z)",
                    "walk+y" => "(x, y, z)",
                    _ => "(-x, -y, z)",
                }
            )?,
            (_, Frame::Gaitgen) => writeln!(
                f,
                "frame: gaitgen (read as it is); rotations in {}",
                if self.in_degrees {
                    "degrees"
                } else {
                    "radians"
                }
            )?,
        }
        if self.loads.is_empty() {
            writeln!(f, "loads: none")?;
        } else {
            let all: Vec<String> = self
                .loads
                .iter()
                .map(|(s, set, file)| format!("{s} <- `{set}` ({file})"))
                .collect();
            writeln!(f, "loads: {}", all.join(", "))?;
        }
        if self.method == Method::Distributed {
            match &self.sharing {
                Some(s) => writeln!(
                    f,
                    "method: distributed (the total load the motion needs, shared as measured): \
                     {} of {} frames shared; centre-of-pressure correction RMS {} mm, largest \
                     {} mm; largest change of a set's force {} N",
                    s.frames,
                    self.frames,
                    short(1000.0 * s.correction_rms),
                    short(1000.0 * s.correction_max),
                    short(s.force_change_max)
                )?,
                None => writeln!(f, "method: distributed")?,
            }
        }
        if self.unused.len() > 24 {
            writeln!(f, "columns not used: {}", self.unused.len())?;
        } else if !self.unused.is_empty() {
            writeln!(f, "columns not used: {}", self.unused.join(", "))?;
        }
        writeln!(f, "peak joint moments (Nm/kg):")?;
        let width = self.peaks.iter().map(|p| p.dof.len()).max().unwrap_or(0);
        for p in &self.peaks {
            writeln!(
                f,
                "  {:width$}  max {:>7.3} at {:.3} s  min {:>7.3} at {:.3} s",
                p.dof, p.max.0, p.max.1, p.min.0, p.min.1
            )?;
        }
        let n = &self.residual_names;
        let r = &self.residual_rms;
        let unit = match self.height {
            Some(h) => format!("% of body weight x height ({h} m)"),
            None => "Nm".to_string(),
        };
        writeln!(
            f,
            "residuals (RMS): {} {}, {} {}, {} {} % of body weight; {} {}, {} {}, {} {} {unit}",
            n[0],
            short(r[0]),
            n[1],
            short(r[1]),
            n[2],
            short(r[2]),
            n[3],
            short(r[3]),
            n[4],
            short(r[4]),
            n[5],
            short(r[5]),
        )?;
        if !self.events.is_empty() {
            let all: Vec<String> = self
                .events
                .iter()
                .map(|(set, contacts)| {
                    if contacts.is_empty() {
                        return format!("`{set}`: no contact");
                    }
                    let each: Vec<String> = contacts
                        .iter()
                        .map(|c| {
                            let strike = c
                                .foot_strike
                                .map_or("before the start".to_string(), |t| format!("{t:.3} s"));
                            let off = c
                                .foot_off
                                .map_or("after the end".to_string(), |t| format!("{t:.3} s"));
                            format!("strike {strike}, off {off}")
                        })
                        .collect();
                    format!("`{set}`: {}", each.join("; "))
                })
                .collect();
            writeln!(
                f,
                "events (vertical force through 20 N): {}",
                all.join("; ")
            )?;
        }
        for note in &self.notes {
            writeln!(f, "{note}")?;
        }
        Ok(())
    }
}
