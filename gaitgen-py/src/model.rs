//! `gaitgen.Model`: a validated skeleton and the inverse dynamics of its phases.
//!
//! The default model runs the generated code (`generated-model`, four samples per call);
//! any other model runs the interpreted reference solver, and its gradients the recorded
//! vector-Jacobian tapes. Both give the numbers `gaitgen inverse` and `gaitgen cycle` give.

use std::path::PathBuf;
use std::sync::{Mutex, MutexGuard};

use gaitgen::cycle::{CycleModel, Interpreted};
use gaitgen::dynamics::columns::{output_columns, output_count, output_values_into};
use gaitgen::dynamics::{Input, Reference, Wrench};
use gaitgen::nalgebra::Vector3;
use gaitgen::spec::PhaseKind;
use gaitgen::table::{FORCE_LIMIT, POINT_LIMIT, Q_LIMIT, QD_LIMIT, QDD_LIMIT};
use generated_model::{Generated, LoadRows};
use numpy::ndarray::IxDyn;
use numpy::{PyArrayDyn, PyArrayMethods, PyReadwriteArrayDyn};
use pyo3::prelude::*;
use pyo3::types::PyDict;

use crate::arrays::{self, Limit, Rows, lead};
use crate::cycle::Cycle;
use crate::error;

/// The solvers of one model, behind a lock: the generated code for the default model, the
/// reference solver for every model (and for external loads), and the gradient tapes once
/// asked for.
pub struct Engine {
    pub generated: Option<Generated>,
    pub reference: Reference,
    pub interpreted: Option<Interpreted>,
    /// The outputs of a block of states.
    pub scratch: Vec<f64>,
}

/// A validated gaitgen model (a skeleton spec): its DOFs, phases and inverse dynamics.
#[pyclass(module = "gaitgen", name = "Model", frozen)]
pub struct Model {
    pub model: gaitgen::Model,
    /// Where the spec came from, for messages.
    pub origin: String,
    pub engine: Mutex<Engine>,
    /// Whether the engine has the generated code (known without taking its lock).
    pub generated: bool,
}

impl Model {
    pub fn new(model: gaitgen::Model, origin: String) -> PyResult<Model> {
        let generated = Generated::new()
            .map_err(|e| error(e.to_string()))?
            .with_lanes(4);
        let generated = (*CycleModel::model(&generated) == model).then_some(generated);
        Ok(Model {
            generated: generated.is_some(),
            engine: Mutex::new(Engine {
                generated,
                reference: Reference::new(&model),
                interpreted: None,
                scratch: Vec::new(),
            }),
            model,
            origin,
        })
    }

    /// The engine, whether or not a panic poisoned the lock (nothing it guards is left
    /// half-updated between calls).
    pub fn engine(&self) -> MutexGuard<'_, Engine> {
        self.engine.lock().unwrap_or_else(|e| e.into_inner())
    }

    /// A phase given by name or index.
    pub fn phase(&self, phase: &Bound<'_, PyAny>) -> PyResult<usize> {
        let names = || {
            self.model
                .phases
                .iter()
                .map(|p| p.name.as_str())
                .collect::<Vec<_>>()
                .join(", ")
        };
        if let Ok(name) = phase.extract::<String>() {
            return self.model.phase_id(&name).ok_or_else(|| {
                error(format!(
                    "{}: no phase `{name}`; the phases are: {}",
                    self.origin,
                    names()
                ))
            });
        }
        match phase.extract::<usize>() {
            Ok(i) if i < self.model.phases.len() => Ok(i),
            _ => Err(error(format!(
                "phase {phase}: give a phase name or an index below {} ({})",
                self.model.phases.len(),
                names()
            ))),
        }
    }

    pub fn dof_names(&self) -> Vec<String> {
        self.model.dofs.iter().map(|d| d.name.clone()).collect()
    }

    /// The arrays of the loads: (name, values per row, shape of a row), in the order of the
    /// output columns.
    pub fn blocks(&self) -> [(&'static str, usize, Vec<usize>); 7] {
        let (n, joints, feet) = (
            self.model.dofs.len(),
            self.model.joints().count(),
            self.model.rollover.feet.len(),
        );
        [
            ("tau", n, vec![n]),
            ("joint_force", 3 * joints, vec![joints, 3]),
            ("joint_moment", 3 * joints, vec![joints, 3]),
            ("grf", 3 * feet, vec![feet, 3]),
            ("grm", 3 * feet, vec![feet, 3]),
            ("cop", 2 * feet, vec![feet, 2]),
            ("free_moment", feet, vec![feet]),
        ]
    }

    /// The loads of `rows` states (`outputs` values each, in the order of `outputs`) split into
    /// named arrays.
    pub fn loads_dict<'py>(
        &self,
        py: Python<'py>,
        values: &[f64],
        rows: usize,
        single: bool,
    ) -> PyResult<Bound<'py, PyDict>> {
        let (dict, mut arrays) = self.output_arrays(py, rows, single, None)?;
        let mut slices = slices(&mut arrays)?;
        spread(values, 0, &mut slices, &self.widths());
        Ok(dict)
    }

    /// The values per row of each array of [`Model::blocks`].
    fn widths(&self) -> Vec<usize> {
        self.blocks().iter().map(|b| b.1).collect()
    }

    /// The arrays `inverse` writes into: those of `out` (a dict as `inverse` returns, checked
    /// to be float64, C-contiguous, writeable and of the shapes of `rows` states), or new ones.
    fn output_arrays<'py>(
        &self,
        py: Python<'py>,
        rows: usize,
        single: bool,
        out: Option<&Bound<'py, PyDict>>,
    ) -> PyResult<(Bound<'py, PyDict>, Vec<PyReadwriteArrayDyn<'py, f64>>)> {
        let dict = match out {
            Some(d) => d.clone(),
            None => PyDict::new(py),
        };
        let mut arrays = Vec::with_capacity(7);
        for (name, _, inner) in self.blocks() {
            let mut shape = lead(rows, single);
            shape.extend(inner);
            let array = match out {
                None => {
                    let a = PyArrayDyn::<f64>::zeros(py, IxDyn(&shape), false);
                    dict.set_item(name, &a)?;
                    a
                }
                Some(d) => {
                    let what = format!("out['{name}']");
                    let Some(item) = d.get_item(name)? else {
                        return Err(error(format!(
                            "`out` has no `{name}`: give a dict as `inverse` returns"
                        )));
                    };
                    // Shape, dtype and contiguity; its values are to be overwritten.
                    drop(arrays::rows(&what, &item, &shape, &[], None)?);
                    item.cast::<PyArrayDyn<f64>>()
                        .map_err(|e| error(e.to_string()))?
                        .clone()
                }
            };
            let writable = array.try_readwrite().map_err(|e| {
                error(format!(
                    "`out['{name}']` cannot be written ({e}): give arrays of their own, not \
                     read-only ones or the inputs"
                ))
            })?;
            arrays.push(writable);
        }
        Ok((dict, arrays))
    }
}

/// The values of arrays borrowed for writing.
fn slices<'a>(arrays: &'a mut [PyReadwriteArrayDyn<'_, f64>]) -> PyResult<Vec<&'a mut [f64]>> {
    arrays
        .iter_mut()
        .map(|a| a.as_slice_mut().map_err(|e| error(e.to_string())))
        .collect()
}

/// Spreads rows of outputs (in the order of the output columns) over the arrays `outs`
/// (`widths` values per row each), from row `first` on.
fn spread(rows: &[f64], first: usize, outs: &mut [&mut [f64]], widths: &[usize]) {
    let m: usize = widths.iter().sum();
    for (i, row) in rows.chunks_exact(m).enumerate() {
        let mut from = 0;
        for (out, &w) in outs.iter_mut().zip(widths) {
            out[(first + i) * w..(first + i + 1) * w].copy_from_slice(&row[from..from + w]);
            from += w;
        }
    }
}

/// How many states go through the solvers at a time: their outputs are checked while they
/// are in cache.
const BLOCK: usize = 16;

/// The outputs of `rows` states into the arrays `outs` (row-major, `widths` values per row
/// each); or the message of the first state that failed or gave a value that is not finite,
/// or `None` where a state's value is beyond `bounds` (the bounds on `q`, `qd` and `qdd`,
/// checked here only where given and the generated code runs).
#[allow(clippy::too_many_arguments)]
fn solve_rows(
    engine: &mut Engine,
    model: &gaitgen::Model,
    phase: usize,
    state: [&[f64]; 3],
    sta: &[f64],
    external: Option<&[f64]>,
    outs: &mut [&mut [f64]],
    widths: &[usize],
    bounds: Option<[f64; 3]>,
) -> Result<(), Option<String>> {
    if let (Some(g), None) = (&mut engine.generated, external)
        && let [a, b, c, d, e, f, h] = outs
    {
        let mut outs = LoadRows::new([a, b, c, d, e, f, h].map(|x| &mut **x));
        return solve_generated(g, model, phase, state, sta, &mut outs, bounds);
    }
    let [q, qd, qdd] = state;
    let (n, m, segments) = (model.dofs.len(), output_count(model), model.segments.len());
    let rows = sta.len();
    let mut scratch = std::mem::take(&mut engine.scratch);
    scratch.resize(BLOCK * m, 0.0);
    let mut wrenches = vec![Wrench::zero(); segments];
    let mut start = 0;
    let mut result = Ok(());
    while start < rows && result.is_ok() {
        let count = BLOCK.min(rows - start);
        let block = &mut scratch[..count * m];
        for i in 0..count {
            let r = start + i;
            let at = r * n..(r + 1) * n;
            if let Some(e) = external {
                for (s, w) in wrenches.iter_mut().enumerate() {
                    let v = &e[(r * segments + s) * 6..(r * segments + s + 1) * 6];
                    w.force = Vector3::new(v[0], v[1], v[2]);
                    w.moment = Vector3::new(v[3], v[4], v[5]);
                }
            }
            let input = Input {
                q: &q[at.clone()],
                qd: &qd[at.clone()],
                qdd: &qdd[at],
                sta: sta[r],
                external: external.map(|_| wrenches.as_slice()),
            };
            match engine.reference.solve(phase, &input) {
                Ok(o) => output_values_into(model, o, &mut block[i * m..(i + 1) * m]),
                Err(e) => {
                    result = Err(format!("row {r}: {e}"));
                    break;
                }
            }
        }
        if result.is_ok() && !arrays::within(block, f64::MAX) {
            let k = block.iter().position(|x| !x.is_finite()).unwrap_or(0);
            result = Err(not_finite(model, start + k / m, k % m, block[k]));
        }
        spread(block, start, outs, widths);
        start += count;
    }
    engine.scratch = scratch;
    result.map_err(Some)
}

/// The generated code's outputs of `sta.len()` states, written straight into `outs` a block
/// of states at a time; its outputs are checked to be finite by the generated code as it
/// writes them, and the block's states against `bounds` (where given) right after, while
/// they are in cache (checked before, they would be read from memory twice, and the scan
/// would wait for them where the phase functions' work hides it). A block that fails gives
/// `None` for a state beyond the bounds, or else the first output that is not finite.
fn solve_generated(
    g: &mut Generated,
    model: &gaitgen::Model,
    phase: usize,
    state: [&[f64]; 3],
    sta: &[f64],
    outs: &mut LoadRows<'_>,
    bounds: Option<[f64; 3]>,
) -> Result<(), Option<String>> {
    let [q, qd, qdd] = state;
    let n = model.dofs.len();
    let rows = sta.len();
    let mut start = 0;
    while start < rows {
        let count = BLOCK.min(rows - start);
        let states = start * n..(start + count) * n;
        let mut block = outs.rows(start..start + count);
        let finite = g.loads_many_into(
            phase,
            count,
            n,
            &q[states.clone()],
            &qd[states.clone()],
            &qdd[states.clone()],
            &sta[start..start + count],
            &mut block,
        );
        if let Some(bounds) = bounds
            && !state
                .iter()
                .zip(bounds)
                .all(|(x, b)| arrays::within(&x[states.clone()], b))
        {
            return Err(None);
        }
        if !finite {
            // The first value that is not finite, in the order of the output columns.
            let arrays = block.arrays();
            for i in 0..count {
                let mut column = 0;
                for (a, w) in arrays.iter().zip(LoadRows::WIDTHS) {
                    if let Some(c) = a[i * w..(i + 1) * w].iter().position(|x| !x.is_finite()) {
                        return Err(Some(not_finite(model, start + i, column + c, a[i * w + c])));
                    }
                    column += w;
                }
            }
        }
        start += count;
    }
    Ok(())
}

/// The message of output `column` of row `row`, `x`, which is not finite.
fn not_finite(model: &gaitgen::Model, row: usize, column: usize, x: f64) -> String {
    format!(
        "row {row}: output `{}` is not finite ({x}); the state is outside what the model can \
         evaluate",
        output_columns(model)[column]
    )
}

#[pymethods]
impl Model {
    /// Reads and validates a spec file (TOML); `mass` (kg) and `height` (m) rescale it as
    /// `--mass` and `--height` do (the spec needs `[body]`).
    #[staticmethod]
    #[pyo3(signature = (path, mass=None, height=None))]
    fn from_spec(path: PathBuf, mass: Option<f64>, height: Option<f64>) -> PyResult<Model> {
        let shown = path.display().to_string();
        let model = gaitgen::load_spec_file(&path).map_err(|e| error(e.to_string()))?;
        Model::new(scaled(model, &shown, mass, height)?, shown)
    }

    /// Validates a spec given as TOML text; `origin` names it in messages.
    #[staticmethod]
    #[pyo3(signature = (text, origin="<string>", mass=None, height=None))]
    fn from_toml(
        text: &str,
        origin: &str,
        mass: Option<f64>,
        height: Option<f64>,
    ) -> PyResult<Model> {
        let model = gaitgen::load_spec(origin, text).map_err(|e| error(e.to_string()))?;
        Model::new(scaled(model, origin, mass, height)?, origin.to_string())
    }

    /// The default model (`gaitgen skeleton`: the seed paper's 25 DOFs and a floating pelvis,
    /// 31 in all), which runs the generated code.
    #[staticmethod]
    fn default() -> PyResult<Model> {
        let model = generated_model::model().map_err(|e| error(e.to_string()))?;
        Model::new(model, "the default model".to_string())
    }

    /// The resolved model as `gaitgen describe --json` writes it.
    fn describe<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let text = gaitgen::describe::to_json(&self.model).to_string();
        py.import("json")?.call_method1("loads", (text,))
    }

    #[getter]
    fn name(&self) -> &str {
        &self.model.name
    }

    /// Where the spec came from.
    #[getter]
    fn origin(&self) -> &str {
        &self.origin
    }

    /// The DOF names, in the order of the state arrays' columns.
    #[getter]
    fn dofs(&self) -> Vec<String> {
        self.dof_names()
    }

    /// The phase names, in index order.
    #[getter]
    fn phases(&self) -> Vec<String> {
        self.model.phases.iter().map(|p| p.name.clone()).collect()
    }

    /// The segment names (the rows of `external`).
    #[getter]
    fn segments(&self) -> Vec<String> {
        self.model.segments.iter().map(|s| s.name.clone()).collect()
    }

    /// The joint names (the rows of `joint_force` and `joint_moment`).
    #[getter]
    fn joints(&self) -> Vec<String> {
        self.model.joints().map(|(_, j)| j.name.clone()).collect()
    }

    /// The rollover feet (the rows of `grf`, `grm`, `cop` and `free_moment`).
    #[getter]
    fn feet(&self) -> Vec<String> {
        self.model
            .foot_names()
            .into_iter()
            .map(str::to_string)
            .collect()
    }

    /// The output columns of `gaitgen inverse`, in the order of the flat outputs.
    #[getter]
    fn outputs(&self) -> Vec<String> {
        output_columns(&self.model)
    }

    /// Total mass in kg.
    #[getter]
    fn total_mass(&self) -> f64 {
        self.model.total_mass()
    }

    /// Whether this model runs generated code (the default model) rather than the
    /// interpreted reference solver.
    #[getter]
    fn generated(&self) -> bool {
        self.generated
    }

    fn __repr__(&self) -> String {
        format!(
            "gaitgen.Model('{}' from {}: {} segments, {} DOFs, {} phases, {:.1} kg)",
            self.model.name,
            self.origin,
            self.model.segments.len(),
            self.model.dofs.len(),
            self.model.phases.len(),
            self.model.total_mass()
        )
    }

    /// Inverse dynamics of states in one phase.
    ///
    /// `q`, `qd`, `qdd`: float64 arrays of shape (N, DOFs), or (DOFs,) for one state.
    /// `sta`: the fraction of double stance (a number or one per row; needed in double
    /// stance). `external`: wrenches on the segments, shape (N, segments, 6) or
    /// (segments, 6): force (N) then moment about the ground origin (Nm), in the ground frame.
    /// Returns a dict of arrays: `tau` (N, DOFs), `joint_force` and `joint_moment`
    /// (N, joints, 3), `grf` and `grm` (N, feet, 3), `cop` (N, feet, 2), `free_moment`
    /// (N, feet); without the N axis for one state. `out`, such a dict from an earlier call of
    /// the same shapes, is written into and returned instead (no allocation: for loops that
    /// call this many times; after an error its arrays may hold part of the results). The
    /// lock on the model is taken and the GIL released while it runs.
    #[pyo3(signature = (phase, q, qd, qdd, sta=None, external=None, out=None))]
    #[allow(clippy::too_many_arguments)]
    fn inverse<'py>(
        &self,
        py: Python<'py>,
        phase: &Bound<'py, PyAny>,
        q: &Bound<'py, PyAny>,
        qd: &Bound<'py, PyAny>,
        qdd: &Bound<'py, PyAny>,
        sta: Option<&Bound<'py, PyAny>>,
        external: Option<&Bound<'py, PyAny>>,
        out: Option<&Bound<'py, PyDict>>,
    ) -> PyResult<Bound<'py, PyDict>> {
        let p = self.phase(phase)?;
        let names = self.dof_names();
        let n = names.len();
        let limits = [
            ("q", Limit(Q_LIMIT, "|q| <= 1e6 rad")),
            ("qd", Limit(QD_LIMIT, "|qd| <= 1e4 rad/s")),
            ("qdd", Limit(QDD_LIMIT, "|qdd| <= 1e6 rad/s^2")),
        ];
        // The states' values are checked after their shapes: here before the work, or, on
        // the generated code's path, by the solver a block of states at a time, while the
        // block is in cache (one pass over the inputs instead of two). Either way the error
        // is the one of checking the arguments in order: the first bad value of `q`, then of
        // `qd`, then of `qdd`, before whatever is wrong with the arguments after them.
        let bad_state = |states: &[Rows<'_>]| {
            states.iter().zip(&limits).find_map(|(s, (name, limit))| {
                arrays::scan(name, &s.shape, &names, limit, s.values())
            })
        };
        let after = |states: &[Rows<'_>], e: PyErr| bad_state(states).map_or(e, error);
        let mut states: Vec<Rows<'py>> = Vec::with_capacity(3);
        for ((name, _), value) in limits.iter().zip([q, qd, qdd]) {
            match arrays::rows(name, value, &[n], &names, None) {
                Ok(s) => states.push(s),
                Err(e) => return Err(after(&states, e)),
            }
        }
        let (rows, single) = (states[0].rows, states[0].single);
        for (name, s) in ["qd", "qdd"].iter().zip(&states[1..]) {
            if s.rows != rows || s.single != single {
                return Err(after(
                    &states,
                    error(format!(
                        "`{name}` has {} rows and `q` {rows}: give the same number of states",
                        if s.single { 1 } else { s.rows }
                    )),
                ));
            }
        }
        let kind = self.model.phases[p].kind;
        let sta = match sta {
            Some(s) => arrays::per_row("sta", s, rows, single).map_err(|e| after(&states, e))?,
            None if kind == PhaseKind::DoubleStance => {
                return Err(after(
                    &states,
                    error(format!(
                        "phase `{}` is a double stance: give `sta`, the fraction of it (0 to 1) \
                         each state is at",
                        self.model.phases[p].name
                    )),
                ));
            }
            None => vec![0.0; rows],
        };
        if let Some((r, s)) = sta
            .iter()
            .enumerate()
            .find(|(_, s)| !(0.0..=1.0).contains(*s))
        {
            return Err(after(
                &states,
                error(format!("`sta` is {s} (row {r}); it must lie within [0, 1]")),
            ));
        }
        let segments: Vec<String> = self.model.segments.iter().map(|s| s.name.clone()).collect();
        let external = external
            .map(|e| {
                let labels: Vec<String> = ["fx", "fy", "fz", "mx", "my", "mz"]
                    .map(String::from)
                    .to_vec();
                let limit = Limit(
                    FORCE_LIMIT * POINT_LIMIT,
                    "forces and moments of magnitude <= 1e10",
                );
                arrays::rows("external", e, &[segments.len(), 6], &labels, Some(limit))
            })
            .transpose()
            .map_err(|e| after(&states, e))?;
        if let Some(e) = &external
            && (e.rows != rows || e.single != single)
        {
            return Err(after(
                &states,
                error(format!(
                    "`external` has {} rows and `q` {rows}: give one set of wrenches per state",
                    if e.single { 1 } else { e.rows }
                )),
            ));
        }
        let (dict, mut arrays) = self
            .output_arrays(py, rows, single, out)
            .map_err(|e| after(&states, e))?;
        let widths = self.widths();
        let mut slices = slices(&mut arrays)?;
        // The solver checks the states' values where it runs the generated code.
        let deferred = external.is_none() && self.generated;
        if !deferred && let Some(message) = bad_state(&states) {
            return Err(error(message));
        }
        let state = [states[0].values(), states[1].values(), states[2].values()];
        let shapes = [0, 1, 2].map(|i| states[i].shape.clone());
        let bounds = limits.each_ref().map(|(_, l)| l.0.min(f64::MAX));
        let external_values = external.as_ref().map(|e| e.values());
        let model = &self.model;
        py.detach(|| {
            let mut engine = self.engine();
            solve_rows(
                &mut engine,
                model,
                p,
                state,
                &sta,
                external_values,
                &mut slices,
                &widths,
                deferred.then_some(bounds),
            )
            .map_err(|message| {
                // A bad input value is reported first, as if checked before the work.
                let first = || {
                    let mut all = state.iter().zip(&shapes).zip(&limits);
                    all.find_map(|((v, shape), (name, limit))| {
                        arrays::scan(name, shape, &names, limit, v)
                    })
                };
                deferred
                    .then(first)
                    .flatten()
                    .or(message)
                    .unwrap_or_else(|| "an input is out of bounds".to_string())
            })
        })
        .map_err(error)?;
        Ok(dict)
    }

    /// Evaluates a cycle (default: the embedded default cycle) at `samples` evenly spaced
    /// samples from right heel strike, as `gaitgen cycle` does. Returns a dict: `time` (s),
    /// `phase` (the model's phase index per sample), `sta`, `q`, `qd`, `qdd`
    /// (samples, DOFs), the loads as `inverse` returns them, `clearance` (m, the swing foot's
    /// height), and `transitions`: per heel strike (right, left) a dict of the kinematic
    /// residuals there (`step`, `orientation`, `velocity`, `angular_velocity`, `norms`).
    #[pyo3(signature = (cycle=None, samples=100))]
    fn evaluate_cycle<'py>(
        &self,
        py: Python<'py>,
        cycle: Option<&Bound<'py, Cycle>>,
        samples: usize,
    ) -> PyResult<Bound<'py, PyDict>> {
        crate::cycle::evaluate_cycle(self, py, cycle, samples)
    }

    /// The gradient, with respect to the cycle's Fourier coefficients, of a scalar function
    /// of `evaluate_cycle`'s results whose partial derivatives are given: `loads_bar`
    /// (samples, outputs) in the order of `Model.outputs`, and `q_bar`, `qd_bar`, `qdd_bar`
    /// (samples, DOFs); any left out is zero. One reverse pass (the generated
    /// vector-Jacobian products for the default model, the recorded tapes otherwise).
    /// Returns a dict: `names`, the cycle file's free coefficients (`right_hip_x.a0`,
    /// `right_hip_x.b3`, `ground.right_foot.a1`, ...: per series in file order the constant,
    /// the cosine and the sine coefficients; a symmetric cycle's series drives both sides),
    /// and `gradient`, the derivative with respect to each.
    #[pyo3(signature = (cycle=None, samples=100, loads_bar=None, q_bar=None, qd_bar=None, qdd_bar=None))]
    #[allow(clippy::too_many_arguments)]
    fn cycle_gradient<'py>(
        &self,
        py: Python<'py>,
        cycle: Option<&Bound<'py, Cycle>>,
        samples: usize,
        loads_bar: Option<&Bound<'py, PyAny>>,
        q_bar: Option<&Bound<'py, PyAny>>,
        qd_bar: Option<&Bound<'py, PyAny>>,
        qdd_bar: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyDict>> {
        crate::cycle::cycle_gradient(
            self,
            py,
            cycle,
            samples,
            [loads_bar, q_bar, qd_bar, qdd_bar],
        )
    }
}

/// A model rescaled to `mass` and `height` (either may be left out), as the command's
/// `--mass` and `--height` do.
fn scaled(
    model: gaitgen::Model,
    origin: &str,
    mass: Option<f64>,
    height: Option<f64>,
) -> PyResult<gaitgen::Model> {
    if mass.is_none() && height.is_none() {
        return Ok(model);
    }
    let Some(body) = model.body else {
        return Err(error(format!(
            "{origin}: mass and height need the spec's `[body]` (the mass and height its values \
             describe)"
        )));
    };
    model
        .scaled(mass.unwrap_or(body.mass), height.unwrap_or(body.height))
        .map_err(|e| error(format!("{origin}: {e}")))
}
