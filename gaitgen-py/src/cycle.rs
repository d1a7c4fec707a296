//! `gaitgen.Cycle` (a cycle file's Fourier trajectories), its evaluation over a model, the
//! gradient of a function of the results (the reverse pass), and `fit_cycle`.

use std::path::PathBuf;

use gaitgen::cycle::MAX_SAMPLES;
use gaitgen::cycle::report::first_non_finite;
use gaitgen::cycle::{Evaluator, FitOptions, Interpreted, MotionGradient, Seed};
use gaitgen::optimise::Parameters;
use pyo3::prelude::*;
use pyo3::types::PyDict;

use crate::arrays::{self, array};
use crate::error;
use crate::model::Model;

/// A gait cycle: per DOF and foot ground angle a Fourier series, the period and the events.
/// It is checked against a model when evaluated.
#[pyclass(module = "gaitgen", name = "Cycle", frozen)]
pub struct Cycle {
    origin: String,
    text: String,
    cycle: gaitgen::cycle::Cycle,
}

impl Cycle {
    fn new(origin: &str, text: &str) -> PyResult<Cycle> {
        let (cycle, _) =
            gaitgen::cycle::Cycle::from_toml(origin, text).map_err(|e| error(e.to_string()))?;
        Ok(Cycle {
            origin: origin.to_string(),
            text: text.to_string(),
            cycle,
        })
    }

    /// The cycle bound to a model's DOFs and phases (errors located in the cycle's text).
    /// Where it was read from and its TOML text.
    pub fn source(&self) -> (String, String) {
        (self.origin.clone(), self.text.clone())
    }

    pub fn motion(&self, model: &gaitgen::Model) -> PyResult<gaitgen::cycle::Motion> {
        gaitgen::cycle::load(&self.origin, &self.text, model)
            .map(|(_, motion)| motion)
            .map_err(|e| error(e.to_string()))
    }
}

#[pymethods]
impl Cycle {
    /// Reads a cycle file (TOML, as `gaitgen fit` writes).
    #[staticmethod]
    fn from_file(path: PathBuf) -> PyResult<Cycle> {
        let shown = path.display().to_string();
        let text = std::fs::read_to_string(&path)
            .map_err(|e| error(format!("cannot read {shown}: {e}")))?;
        Cycle::new(&shown, &text)
    }

    /// A cycle given as TOML text; `origin` names it in messages.
    #[staticmethod]
    #[pyo3(signature = (text, origin="<string>"))]
    fn from_toml(text: &str, origin: &str) -> PyResult<Cycle> {
        Cycle::new(origin, text)
    }

    /// The embedded default cycle (the default model's normal walking).
    #[staticmethod]
    fn default() -> PyResult<Cycle> {
        Cycle::new(
            gaitgen::cycle::DEFAULT_CYCLE_PATH,
            gaitgen::cycle::DEFAULT_CYCLE_TOML,
        )
    }

    /// The cycle file's text.
    fn to_toml(&self) -> &str {
        &self.text
    }

    /// Seconds.
    #[getter]
    fn period(&self) -> f64 {
        self.cycle.period
    }

    #[getter]
    fn symmetric(&self) -> bool {
        self.cycle.symmetric
    }

    /// The DOFs the cycle gives series for, in file order.
    #[getter]
    fn dofs(&self) -> Vec<String> {
        self.cycle.dofs.iter().map(|(n, _)| n.clone()).collect()
    }

    #[getter]
    fn coefficient_count(&self) -> usize {
        self.cycle.coefficient_count()
    }

    fn __repr__(&self) -> String {
        format!(
            "gaitgen.Cycle(from {}: period {} s, {} Fourier coefficients{})",
            self.origin,
            self.cycle.period,
            self.cycle.coefficient_count(),
            if self.cycle.symmetric {
                ", symmetric"
            } else {
                ""
            }
        )
    }
}

fn check_samples(samples: usize) -> PyResult<()> {
    if !(2..=MAX_SAMPLES).contains(&samples) {
        return Err(error(format!(
            "samples = {samples}: give 2 to {MAX_SAMPLES}"
        )));
    }
    Ok(())
}

/// The cycle to use: the given one, or the default cycle.
fn cycle_or_default<'py>(
    py: Python<'py>,
    cycle: Option<&Bound<'py, Cycle>>,
) -> PyResult<Bound<'py, Cycle>> {
    match cycle {
        Some(c) => Ok(c.clone()),
        None => Bound::new(py, Cycle::default()?),
    }
}

pub fn evaluate_cycle<'py>(
    model: &Model,
    py: Python<'py>,
    cycle: Option<&Bound<'py, Cycle>>,
    samples: usize,
) -> PyResult<Bound<'py, PyDict>> {
    check_samples(samples)?;
    let cycle = cycle_or_default(py, cycle)?;
    let motion = cycle.get().motion(&model.model)?;
    let ev = py.detach(|| {
        let mut ev = Evaluator::new(&model.model, samples, motion.max_order());
        let mut engine = model.engine();
        let engine = &mut *engine;
        match &mut engine.generated {
            Some(g) => ev.run(&motion, g),
            None => ev.run(&motion, &mut engine.reference),
        }
        ev
    });
    if let Some((i, column)) = first_non_finite(&model.model, &ev) {
        return Err(error(format!(
            "the cycle's `{column}` is not finite at sample {i} (t = {} s)",
            ev.time[i]
        )));
    }
    let n = model.model.dofs.len();
    let dict = model.loads_dict(py, &ev.loads, samples, false)?;
    let mut state = [Vec::new(), Vec::new(), Vec::new()];
    for i in 0..samples {
        let (q, qd, qdd) = ev.state(i);
        state[0].extend_from_slice(q);
        state[1].extend_from_slice(qd);
        state[2].extend_from_slice(qdd);
    }
    for (name, values) in ["q", "qd", "qdd"].into_iter().zip(state) {
        dict.set_item(name, array(py, vec![samples, n], values)?)?;
    }
    dict.set_item("time", array(py, vec![samples], ev.time.clone())?)?;
    dict.set_item("sta", array(py, vec![samples], ev.sta.clone())?)?;
    dict.set_item(
        "phase",
        numpy::PyArray1::from_vec(py, ev.phase.iter().map(|&p| p as i64).collect()),
    )?;
    dict.set_item("clearance", array(py, vec![samples], ev.clearance.clone())?)?;
    let transitions = ev
        .transitions
        .iter()
        .map(|t| {
            let d = PyDict::new(py);
            d.set_item("time", t.time)?;
            d.set_item("fraction", t.fraction)?;
            d.set_item("from_phase", t.from)?;
            d.set_item("to_phase", t.to)?;
            d.set_item("step", array(py, vec![3], t.step.to_vec())?)?;
            d.set_item("orientation", array(py, vec![3], t.orientation.to_vec())?)?;
            d.set_item("velocity", array(py, vec![3], t.velocity.to_vec())?)?;
            d.set_item(
                "angular_velocity",
                array(py, vec![3], t.angular_velocity.to_vec())?,
            )?;
            d.set_item("norms", array(py, vec![4], t.norms().to_vec())?)?;
            Ok(d)
        })
        .collect::<PyResult<Vec<_>>>()?;
    dict.set_item("transitions", transitions)?;
    Ok(dict)
}

pub fn cycle_gradient<'py>(
    model: &Model,
    py: Python<'py>,
    cycle: Option<&Bound<'py, Cycle>>,
    samples: usize,
    [loads_bar, q_bar, qd_bar, qdd_bar]: [Option<&Bound<'py, PyAny>>; 4],
) -> PyResult<Bound<'py, PyDict>> {
    check_samples(samples)?;
    let cycle = cycle_or_default(py, cycle)?;
    let motion = cycle.get().motion(&model.model)?;
    let n = model.model.dofs.len();
    let mut seed = Seed::new(&model.model, samples);
    let outputs = gaitgen::dynamics::columns::output_columns(&model.model);
    let dofs = model.dof_names();
    for (name, value, width, labels, slot) in [
        (
            "loads_bar",
            loads_bar,
            outputs.len(),
            &outputs,
            &mut seed.loads,
        ),
        ("q_bar", q_bar, n, &dofs, &mut seed.q),
        ("qd_bar", qd_bar, n, &dofs, &mut seed.qd),
        ("qdd_bar", qdd_bar, n, &dofs, &mut seed.qdd),
    ] {
        let Some(value) = value else { continue };
        let rows = arrays::rows(name, value, &[width], labels, arrays::FINITE)?;
        if rows.single || rows.rows != samples {
            return Err(error(format!(
                "`{name}` has {} rows for {samples} samples",
                rows.rows
            )));
        }
        slot.copy_from_slice(rows.values());
    }
    let grad = py.detach(|| -> PyResult<MotionGradient> {
        let mut engine = model.engine();
        let mut ev = Evaluator::new(&model.model, samples, motion.max_order());
        let mut grad = MotionGradient::zeros(&motion);
        if let Some(g) = &mut engine.generated {
            ev.run(&motion, g);
            ev.pullback(&motion, g, &seed, &mut grad);
        } else {
            let tapes = match &mut engine.interpreted {
                Some(tapes) => tapes,
                slot @ None => {
                    slot.insert(Interpreted::new(&model.model).map_err(|e| error(e.to_string()))?)
                }
            };
            ev.run(&motion, tapes);
            ev.pullback(&motion, tapes, &seed, &mut grad);
        }
        Ok(grad)
    })?;
    let parameters = Parameters::new(&cycle.get().cycle, &model.model);
    let mut values = vec![0.0; parameters.len()];
    parameters.gradient(&grad, &mut values);
    if let Some(k) = values.iter().position(|x| !x.is_finite()) {
        return Err(error(format!(
            "the gradient is not finite at `{}`",
            parameters.names()[k]
        )));
    }
    let dict = PyDict::new(py);
    dict.set_item("names", parameters.names())?;
    dict.set_item("gradient", array(py, vec![values.len()], values)?)?;
    Ok(dict)
}

/// Fits a cycle to sampled joint angles, as `gaitgen fit` does: `time` (s, one cycle from
/// right heel strike) and `columns`, a dict of arrays (rad) named after the model's DOFs
/// (optionally `ground_angle.<foot>`, `root_pitch`, `root_yaw`). Returns the cycle and a dict
/// of each series' RMS residual (rad) and the columns not used.
#[pyfunction]
#[pyo3(signature = (model, time, columns, order=5, symmetric=false, period=None))]
pub fn fit_cycle<'py>(
    py: Python<'py>,
    model: &Model,
    time: &Bound<'py, PyAny>,
    columns: &Bound<'py, PyDict>,
    order: usize,
    symmetric: bool,
    period: Option<f64>,
) -> PyResult<(Cycle, Bound<'py, PyDict>)> {
    let times = arrays::rows("time", time, &[], &[], arrays::FINITE)?;
    let times = times.values().to_vec();
    let mut data = Vec::new();
    for (key, value) in columns.iter() {
        let name: String = key.extract()?;
        let values = arrays::rows(
            &format!("columns['{name}']"),
            &value,
            &[],
            &[],
            arrays::FINITE,
        )?;
        data.push((name, values.values().to_vec()));
    }
    let options = FitOptions {
        order,
        symmetric,
        period,
        ..FitOptions::default()
    };
    let (cycle, report) = py
        .detach(|| gaitgen::cycle::fit_cycle(&model.model, &times, &data, &options))
        .map_err(|e| error(e.to_string()))?;
    let text = cycle.to_toml("fitted by gaitgen.fit_cycle (Python)");
    let fitted = Cycle::new("<fit_cycle>", &text)?;
    let result = PyDict::new(py);
    let rms = PyDict::new(py);
    for (name, value) in &report.rms {
        rms.set_item(name, value)?;
    }
    result.set_item("rms", rms)?;
    result.set_item("unused", report.unused.clone())?;
    Ok((fitted, result))
}
