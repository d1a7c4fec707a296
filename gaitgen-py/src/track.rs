//! `gaitgen.track`: forward dynamics tracking a gait with every DOF actuated or the joints
//! only, as `gaitgen track` runs it (the interpreted plant of a floating-base model, a
//! controller, a fixed-step rule).

use std::path::PathBuf;

use gaitgen::cli::WeightsArg;
use gaitgen::cycle::{DEFAULT_CYCLE_PATH, DEFAULT_CYCLE_TOML};
use gaitgen::integrate::Method;
use gaitgen::track::{
    Controller, DEFAULT_FLOATING, InterpretedPlant, MAX_STEPS, ReferenceMotion, TrackOptions,
    default_floating_model,
};
use pyo3::prelude::*;
use pyo3::types::PyDict;

use crate::arrays::array;
use crate::cycle::Cycle;
use crate::error;
use crate::model::Model;

fn positive(name: &str, x: f64) -> PyResult<f64> {
    if x.is_finite() && x > 0.0 {
        Ok(x)
    } else {
        Err(error(format!(
            "{name} must be a positive finite number, not {x}"
        )))
    }
}

/// Simulates `model` (default: the default model with a floating pelvis) tracking
/// `reference` (a `Cycle`, default the embedded default cycle, sampled `samples` times per
/// cycle; or the path of a trial's coordinates, `.mot` / `.sto`, low-passed at `cutoff` Hz)
/// with `controller` `ctc` (computed torque, gain `cp`; c_D = 2 sqrt(c_P)), `pd` (the seed's
/// Table 1 gains from `kp`, `kd`) or `ff` (feedforward), at a fixed `step` (s) of `method`
/// (`trapezoidal`, `rk4`, `euler`) for `duration` seconds (default: the reference's span).
///
/// `actuation` `full` (every DOF, the base's included) or `joints` (seed 001 section 6: the
/// joints actuated, the base not; needs `ctc`), and with `joints`, as `gaitgen track`'s
/// options of the same names: `outputs` (a list of DOF names, or the command's text, e.g.
/// `"joints,-lumbosacral_x,pelvis_ty"`; default every joint DOF), `weights` (a list, one per
/// output, or the command's `"W,NAME=W"` text), `perturbation` (a constant force on the
/// pelvis, `(FX, FY, FZ)` N in the ground frame) and `reactions` (`feet`, the default: the
/// reference's ground reactions applied at the feet; `base`: imposed on the base). A trial's
/// coordinates carry no reactions: `grf` (the path of its external loads `.mot`, with `loads`
/// a loads TOML or OpenSim `ExternalLoads` XML where the sets need naming) gives the feet those
/// of `gaitgen.id(..., method="distributed")` on the trial, as `gaitgen track --grf` does.
///
/// Returns a dict: `time` (T,), `q` and `q_ref` (T, DOFs), `tau` (the controller's
/// generalised forces) and `tau_ref` (the reference's) (T, DOFs), `external` (T, DOFs; the
/// external loads' generalised forces with the joints actuated: the reactions' and the
/// perturbation's; zero with full actuation), `errors` (RMS as the seed's Table 4:
/// `translation` m, `angle` rad, `force` N, `moment` Nm, `torque` Nm), `failure` (None, or
/// why and when the run ended early) and `dofs`. The GIL is released while it runs.
#[pyfunction]
#[pyo3(signature = (model=None, reference=None, controller="ctc", cp=1e3, kp=350.0, kd=1.0, step=1e-3, method="trapezoidal", duration=None, samples=100, cutoff=Some(6.0), actuation="full", outputs=None, weights=None, perturbation=None, reactions=None, grf=None, loads=None))]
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
    reactions: Option<&str>,
    grf: Option<PathBuf>,
    loads: Option<PathBuf>,
) -> PyResult<Bound<'py, PyDict>> {
    let (owned, name);
    let model = match model {
        Some(m) => {
            name = m.origin.clone();
            &m.model
        }
        None => {
            owned = default_floating_model().map_err(error)?;
            name = DEFAULT_FLOATING.to_string();
            &owned
        }
    };
    let step = positive("step", step)?;
    let method = Method::parse(method).ok_or_else(|| {
        error(format!(
            "method = '{method}': give 'trapezoidal', 'rk4' or 'euler' (semi-implicit)"
        ))
    })?;
    let controller = match controller {
        "ff" => Controller::Feedforward,
        "pd" => Controller::seed_pd(model, positive("kp", kp)?, positive("kd", kd)?),
        "ctc" => Controller::computed_torque(positive("cp", cp)?),
        other => {
            return Err(error(format!(
                "controller = '{other}': give 'ff' (computed feedforward), 'pd' (PD with \
                 feedforward) or 'ctc' (computed torque control)"
            )));
        }
    };
    let controller = match actuation {
        "full" => {
            let given = [
                ("outputs", outputs.is_some()),
                ("weights", weights.is_some()),
                ("perturbation", perturbation.is_some()),
                ("reactions", reactions.is_some()),
            ];
            if let Some((name, _)) = given.iter().find(|(_, g)| *g) {
                return Err(error(format!(
                    "{name} applies to actuation = 'joints' only"
                )));
            }
            controller
        }
        "joints" => {
            let Controller::ComputedTorque { cp, .. } = controller else {
                return Err(error(
                    "actuation = 'joints' is computed torque control: give controller = 'ctc'"
                        .to_string(),
                ));
            };
            let outputs = outputs.map(names_text).transpose()?;
            let (text, values): (Option<String>, Option<Vec<f64>>) = match weights {
                None => (None, None),
                Some(w) => match w.extract::<String>() {
                    Ok(text) => (Some(text), None),
                    Err(_) => (None, Some(w.extract()?)),
                },
            };
            let weights = match (&text, &values) {
                (Some(t), _) => Some(WeightsArg::Text(t)),
                (_, Some(v)) => Some(WeightsArg::Values(v)),
                _ => None,
            };
            let perturbation = perturbation.map(|[x, y, z]| format!("{x},{y},{z}"));
            let c = gaitgen::cli::underactuated(
                model,
                cp,
                outputs.as_deref(),
                weights,
                perturbation.as_deref(),
                reactions,
                &[],
            )
            .map_err(|e| error(e.to_string().trim_start_matches("error: ").to_string()))?;
            Controller::Underactuated(c)
        }
        other => {
            return Err(error(format!(
                "actuation = '{other}': give 'full' (every DOF, the base's included) or \
                 'joints' (the joint DOFs only)"
            )));
        }
    };
    if let Some(c) = cutoff {
        positive("cutoff", c)?;
    }
    let trial = reference.is_some_and(|r| r.cast::<Cycle>().is_err());
    if grf.is_some() && !trial {
        return Err(error(
            "grf gives a trial's ground reactions: give the trial's coordinates (.mot or .sto) \
             as reference (a cycle carries its own reactions)"
                .to_string(),
        ));
    }
    if loads.is_some() && grf.is_none() {
        return Err(error(
            "loads names the force sets of a grf file: give grf too".to_string(),
        ));
    }
    let mut plant = InterpretedPlant::new(model).map_err(|e| error(format!("{name}: {e}")))?;
    let reference = match reference {
        None => {
            let (_, motion) = gaitgen::cycle::load(DEFAULT_CYCLE_PATH, DEFAULT_CYCLE_TOML, model)
                .map_err(error)?;
            ReferenceMotion::from_cycle(model, &motion, samples)
                .map_err(|e| error(format!("{DEFAULT_CYCLE_PATH}: {e}")))?
        }
        Some(r) => match r.cast::<Cycle>() {
            Ok(cycle) => {
                let motion = cycle.get().motion(model)?;
                ReferenceMotion::from_cycle(model, &motion, samples).map_err(error)?
            }
            Err(_) => {
                let path: PathBuf = r.extract()?;
                let trial = ReferenceMotion::from_trial(model, &path, cutoff).map_err(error)?;
                match &grf {
                    None => trial,
                    Some(grf) => {
                        let request = gaitgen::measured::Request {
                            spec: name.clone(),
                            coordinates: path.clone(),
                            grf: Some(grf.clone()),
                            loads: loads.clone(),
                            coordinate_map: None,
                            phase: None,
                            cutoff,
                            from: None,
                            to: None,
                            frame: None,
                            method: gaitgen::measured::Method::Distributed,
                        };
                        let analysis = py
                            .detach(|| gaitgen::measured::run(model, &request))
                            .map_err(|e| error(e.to_string()))?;
                        trial
                            .with_measured_reactions(model, &analysis.results)
                            .map_err(|e| error(format!("{}: {e}", grf.display())))?
                    }
                }
            }
        },
    };
    let mut options = TrackOptions::new(&reference, step);
    options.method = method;
    if let Some(d) = duration {
        options.duration = positive("duration", d)?;
    }
    let steps = options.steps(&reference);
    if steps == 0 || steps > MAX_STEPS {
        return Err(error(format!(
            "step = {step:e}: {steps} steps; give a step that makes 1 to {MAX_STEPS}"
        )));
    }
    let run = py
        .detach(|| {
            gaitgen::track::track(model, &mut plant, &reference, &controller, &options, |_| {})
        })
        .map_err(error)?;
    let n = model.dofs.len();
    let rows = run.times.len();
    let dict = PyDict::new(py);
    dict.set_item("time", array(py, vec![rows], run.times.clone())?)?;
    for (key, values) in [
        ("q", &run.q),
        ("q_ref", &run.q_ref),
        ("tau", &run.tau),
        ("tau_ref", &run.tau_ref),
        ("external", &run.external),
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
