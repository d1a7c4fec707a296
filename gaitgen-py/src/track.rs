//! `gaitgen.track`: forward dynamics tracking a gait with every DOF actuated or the joints
//! only, as `gaitgen track` runs it (the interpreted plant of a floating-base model, a
//! controller, a fixed-step rule).

use std::path::PathBuf;

use gaitgen::cli::{Given, Setup, TrackArgs};
use pyo3::prelude::*;
use pyo3::types::PyDict;

use crate::arrays::array;
use crate::cycle::Cycle;
use crate::error;
use crate::model::Model;

/// A message of the command's set-up in the words of this function's keywords: "`--name
/// value`" and "--name `value`" become "name = 'value'", other "--name" "name" (dashes as
/// underscores; `--integrator` is `method` here).
fn python_words(message: &str) -> String {
    let keyword = |flag: &str| -> String {
        match flag {
            "integrator" => "method".to_string(),
            other => other.replace('-', "_"),
        }
    };
    let flag_end = |t: &str| {
        t.find(|c: char| !(c.is_ascii_lowercase() || c == '-'))
            .unwrap_or(t.len())
    };
    let mut out = String::with_capacity(message.len());
    let mut rest = message;
    while !rest.is_empty() {
        if let Some(after) = rest.strip_prefix("`--") {
            // "`--name value`" or "`--name`".
            if let Some(close) = after.find('`') {
                let inner = &after[..close];
                match inner.split_once(' ') {
                    Some((flag, value)) => out.push_str(&format!("{} = '{value}'", keyword(flag))),
                    None => out.push_str(&keyword(inner)),
                }
                rest = &after[close + 1..];
                continue;
            }
        }
        if let Some(after) = rest.strip_prefix("--") {
            let n = flag_end(after);
            if n > 0 {
                let flag = &after[..n];
                let tail = &after[n..];
                // "--name `value`".
                if let Some(quoted) = tail.strip_prefix(" `")
                    && let Some(close) = quoted.find('`')
                {
                    out.push_str(&format!("{} = '{}'", keyword(flag), &quoted[..close]));
                    rest = &quoted[close + 1..];
                } else {
                    out.push_str(&keyword(flag));
                    rest = tail;
                }
                continue;
            }
        }
        let c = rest.chars().next().unwrap_or_default();
        out.push(c);
        rest = &rest[c.len_utf8()..];
    }
    out
}

/// The command's error as this function's.
fn setup_error(e: gaitgen::cli::CliError) -> PyErr {
    error(python_words(e.to_string().trim_start_matches("error: ")))
}

/// Simulates `model` (default: the default model with a floating pelvis) tracking
/// `reference` (a `Cycle`, default the embedded default cycle, sampled `samples` times per
/// cycle; or the path of a trial's coordinates, `.mot` / `.sto`, low-passed at `cutoff` Hz)
/// with `controller` `ctc` (computed torque, gain `cp`; c_D = 2 sqrt(c_P)), `pd` (the seed's
/// Table 1 gains from `kp`, `kd`) or `ff` (feedforward), at a fixed `step` (s) of `method`
/// (`trapezoidal`, `rk4`, `euler`) for `duration` seconds (default: the reference's span).
/// It is `gaitgen track`'s set-up and run, every keyword its option of the same name.
///
/// `actuation` `full` (every DOF, the base's included) or `joints` (seed 001 section 6: the
/// joints actuated, the base not; needs `ctc`), and with `joints`: `outputs` (a list of DOF
/// names, or the command's text, e.g. `"joints,-lumbosacral_x,pelvis_ty"`, `"all,reactions"`;
/// default every joint DOF), `weights` (a list, one per output, or the command's `"W,NAME=W"`
/// text), `perturbation` (a constant force on the pelvis, `(FX, FY, FZ)` N in the ground
/// frame), and where the ground reactions come from: `reactions` (`feet`, the default: the
/// reference's applied at the feet; `base`: imposed on the base) or `contact` (`planar` or
/// `spheres`: contact models at the feet, fitted to the reference's reactions first, by a
/// particle swarm of `fit_swarm = (particles, iterations)`; `sole`, a list of the planar
/// foot's heights, or `given_spheres=True` instead of the fit), with `reaction_gain` and
/// `reaction_weights` `(WN, WT, WM)` for `reactions` among the outputs. A trial's coordinates
/// carry no reactions: `grf` (the path of its external loads `.mot`, with `loads` a loads TOML
/// or OpenSim `ExternalLoads` XML where the sets need naming) gives the feet those of
/// `gaitgen.id(..., method="distributed")` on the trial. `orthosis`, the path of a device
/// file (embedded parts and joint elements, or bodies of their own on springs, as
/// `gaitgen/data/kafo.toml` and `kafo_bodies.toml`).
///
/// Returns a dict: `time` (T,), `q`, `qd` and `q_ref` (T, DOFs), `tau` (the controller's
/// generalised forces) and `tau_ref` (the reference's) (T, DOFs), `external` (T, DOFs; the
/// external loads' generalised forces with the joints actuated: the reactions' and the
/// perturbation's; zero with full actuation), `device` (T, DOFs; a device's passive
/// generalised forces, zero without one), `errors` (RMS as the seed's Table 4: `translation`
/// m, `angle` rad, `force` N, `moment` Nm, `torque` Nm), `failure` (None, or why and when the
/// run ended early), `dofs` (the names; a device's bodies' DOFs after the model's), `note`
/// (the contact models' fit, or None), and with a device's springs `springs` (their names) and
/// `interaction` (T, springs, 2: misalignment m, force N). The GIL is released while it runs.
#[pyfunction]
#[pyo3(signature = (model=None, reference=None, controller="ctc", cp=1e3, kp=350.0, kd=1.0, step=1e-3, method="trapezoidal", duration=None, samples=100, cutoff=Some(6.0), actuation="full", outputs=None, weights=None, perturbation=None, reactions=None, grf=None, loads=None, contact=None, sole=None, given_spheres=false, fit_swarm=None, reaction_gain=None, reaction_weights=None, orthosis=None))]
#[allow(clippy::too_many_arguments)]
pub fn track<'py>(
    py: Python<'py>,
    model: Option<&Model>,
    reference: Option<&Bound<'py, PyAny>>,
    controller: &str,
    cp: f64,
    kp: f64,
    kd: f64,
    step: f64,
    method: &str,
    duration: Option<f64>,
    samples: usize,
    cutoff: Option<f64>,
    actuation: &str,
    outputs: Option<&Bound<'py, PyAny>>,
    weights: Option<&Bound<'py, PyAny>>,
    perturbation: Option<[f64; 3]>,
    reactions: Option<String>,
    grf: Option<PathBuf>,
    loads: Option<PathBuf>,
    contact: Option<String>,
    sole: Option<Vec<f64>>,
    given_spheres: bool,
    fit_swarm: Option<(usize, u64)>,
    reaction_gain: Option<f64>,
    reaction_weights: Option<[f64; 3]>,
    orthosis: Option<PathBuf>,
) -> PyResult<Bound<'py, PyDict>> {
    let join = |v: &[f64]| {
        v.iter()
            .map(|x| x.to_string())
            .collect::<Vec<_>>()
            .join(",")
    };
    let mut given = Given {
        model: model.map(|m| (m.model.clone(), m.origin.clone())),
        ..Given::default()
    };
    let mut reference_path = None;
    if let Some(r) = reference {
        match r.cast::<Cycle>() {
            Ok(cycle) => given.cycle = Some(cycle.get().source()),
            Err(_) => reference_path = Some(r.extract::<PathBuf>()?),
        }
    }
    let mut weights_text = None;
    if let Some(w) = weights {
        match w.extract::<String>() {
            Ok(text) => weights_text = Some(text),
            Err(_) => given.weights = Some(w.extract()?),
        }
    }
    let args = TrackArgs {
        spec: None,
        reference: reference_path,
        cutoff: cutoff.map_or("none".to_string(), |c| c.to_string()),
        grf,
        loads,
        controller: controller.to_string(),
        actuation: actuation.to_string(),
        outputs: outputs.map(names_text).transpose()?,
        weights: weights_text,
        perturbation: perturbation.map(|p| join(&p)),
        reactions,
        contact,
        reaction_gain,
        reaction_weights: reaction_weights.map(|w| join(&w)),
        sole: sole.map(|h| join(&h)),
        given_spheres,
        fit_swarm: fit_swarm.map(|(p, i)| format!("{p},{i}")),
        cp,
        kp,
        kd,
        step,
        integrator: method.to_string(),
        duration,
        samples,
        orthosis,
        output: PathBuf::new(),
        scale: gaitgen::cli::Scale {
            mass: None,
            height: None,
        },
    };
    let Setup {
        model,
        mut plant,
        reference,
        controller,
        options,
        device,
        note,
        ..
    } = py
        .detach(|| gaitgen::cli::setup(&args, given))
        .map_err(setup_error)?;
    let run = py
        .detach(|| {
            gaitgen::track::track(
                &model,
                &mut plant,
                &reference,
                &controller,
                &options,
                |_| {},
            )
        })
        .map_err(error)?;
    let n = model.dofs.len();
    let rows = run.times.len();
    let dict = PyDict::new(py);
    dict.set_item("time", array(py, vec![rows], run.times.clone())?)?;
    for (key, values) in [
        ("q", &run.q),
        ("qd", &run.qd),
        ("q_ref", &run.q_ref),
        ("tau", &run.tau),
        ("tau_ref", &run.tau_ref),
        ("external", &run.external),
        ("device", &run.device),
    ] {
        dict.set_item(key, array(py, vec![rows, n], values.clone())?)?;
    }
    let e = &run.errors;
    let errors = PyDict::new(py);
    for (key, value) in [
        ("translation", e.translation),
        ("angle", e.angle),
        ("force", e.force),
        ("moment", e.moment),
        ("torque", e.torque),
    ] {
        errors.set_item(key, value)?;
    }
    dict.set_item("errors", errors)?;
    dict.set_item("failure", run.failure.as_ref().map(|f| f.to_string()))?;
    let dofs: Vec<String> = model.dofs.iter().map(|d| d.name.clone()).collect();
    dict.set_item("dofs", dofs)?;
    dict.set_item("note", note)?;
    if let Some(device) = device.filter(|d| !d.springs.is_empty()) {
        let springs = &device.springs;
        let interaction = gaitgen::device::springs::interaction(&model, springs, &run.q, &run.qd)
            .unwrap_or_default();
        let names: Vec<String> = springs.iter().map(|s| s.name.clone()).collect();
        dict.set_item("springs", names)?;
        let flat: Vec<f64> = interaction.iter().flatten().copied().collect();
        dict.set_item(
            "interaction",
            array(py, vec![rows, springs.len(), 2], flat)?,
        )?;
    }
    Ok(dict)
}

/// Names as a text in the command's syntax, or a list of them (joined by commas, as the
/// command would read them).
fn names_text(value: &Bound<'_, PyAny>) -> PyResult<String> {
    if let Ok(text) = value.extract::<String>() {
        return Ok(text);
    }
    let names: Vec<String> = value.extract()?;
    Ok(names.join(","))
}
