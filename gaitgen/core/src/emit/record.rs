//! The recursion of a phase, run symbolically: the expression graph of its inverse dynamics.

use crate::dynamics::Real;
use crate::dynamics::plan::PhasePlan;
pub use crate::dynamics::rnea::LOAD_VALUES;
use crate::dynamics::rnea::{
    Numbers, Output, Solver, State, Workspace, Wrench, inverse_dynamics,
    inverse_dynamics_distributed, kinematics, measured_wrenches,
};
use crate::expr::{Expr, Graph, Id, Recording};
use crate::model::{Model, SegmentId, Value};
use crate::spec::PhaseKind;

/// The names of the values of a measured load, in order (`force_x` .. `torque_z`).
pub const LOAD_VALUE_NAMES: [&str; LOAD_VALUES] = [
    "force_x", "force_y", "force_z", "point_x", "point_y", "point_z", "torque_x", "torque_y",
    "torque_z",
];

/// An input of a phase function. Input number `k` of the graph is, for `n` DOFs: `q[k]` for
/// `k < n`, `qd[k - n]`, `qdd[k - 2n]`, then `sta` (`k = 3n`), then the values of the measured
/// loads of a floating phase (`Load(k - 3n - 1)`, `9 L` numbers for the model's largest load
/// count `L` over its floating phases, see [`max_loads`]; none for a model without floating
/// phases), then the cotangents of the outputs of a vector-Jacobian product
/// (`bar[k - 3n - 1 - 9 L]`).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum InputRef {
    Q(usize),
    Qd(usize),
    Qdd(usize),
    Sta,
    /// Value `j % 9` (in the order of [`LOAD_VALUE_NAMES`]) of measured load `j / 9` of a
    /// floating phase (its `j / 9`-th loaded segment).
    Load(usize),
    Cotangent(usize),
}

/// The largest number of measured loads of the model's floating phases (0 without any).
pub fn max_loads(model: &Model) -> usize {
    model
        .phases
        .iter()
        .filter(|p| p.kind == PhaseKind::Floating)
        .map(|p| p.supports.len())
        .max()
        .unwrap_or(0)
}

impl InputRef {
    pub fn number(self, model: &Model) -> u32 {
        let n = model.dofs.len();
        let loads = LOAD_VALUES * max_loads(model);
        (match self {
            InputRef::Q(d) => d,
            InputRef::Qd(d) => n + d,
            InputRef::Qdd(d) => 2 * n + d,
            InputRef::Sta => 3 * n,
            InputRef::Load(j) => 3 * n + 1 + j,
            InputRef::Cotangent(j) => 3 * n + 1 + loads + j,
        }) as u32
    }

    pub fn of_number(model: &Model, k: u32) -> InputRef {
        let (n, k) = (model.dofs.len(), k as usize);
        let loads = LOAD_VALUES * max_loads(model);
        match k / n.max(1) {
            0 => InputRef::Q(k),
            1 => InputRef::Qd(k - n),
            2 => InputRef::Qdd(k - 2 * n),
            _ if k == 3 * n => InputRef::Sta,
            _ if k < 3 * n + 1 + loads => InputRef::Load(k - 3 * n - 1),
            _ => InputRef::Cotangent(k - 3 * n - 1 - loads),
        }
    }
}

/// The output nodes of a phase, laid out like the generated `Output`: per DOF, per joint (in
/// segment order), per rollover foot.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct OutputIds {
    pub tau: Vec<Id>,
    pub joint_force: Vec<[Id; 3]>,
    pub joint_moment: Vec<[Id; 3]>,
    pub ground_force: Vec<[Id; 3]>,
    pub ground_moment: Vec<[Id; 3]>,
    pub cop: Vec<[Id; 2]>,
    pub free_moment: Vec<Id>,
}

impl OutputIds {
    pub fn all(&self) -> impl Iterator<Item = Id> + '_ {
        let flat3 = |v: &'_ Vec<[Id; 3]>| v.iter().flatten().copied().collect::<Vec<_>>();
        self.tau
            .iter()
            .copied()
            .chain(flat3(&self.joint_force))
            .chain(flat3(&self.joint_moment))
            .chain(flat3(&self.ground_force))
            .chain(flat3(&self.ground_moment))
            .chain(self.cop.iter().flatten().copied())
            .chain(self.free_moment.iter().copied())
    }
}

/// A phase's graph and outputs.
#[derive(Clone, Debug)]
pub struct PhaseGraph {
    pub graph: Graph,
    pub outputs: OutputIds,
    pub double_stance: bool,
    /// A floating phase: the segments that take measured loads, in the order of its `loads`
    /// (its inputs [`InputRef::Load`]); `None` for a stance phase.
    pub loads: Option<Vec<SegmentId>>,
}

impl PhaseGraph {
    /// Whether the phase is floating (and reads measured loads).
    pub fn floating(&self) -> bool {
        self.loads.is_some()
    }
}

/// Why a model cannot be generated (yet).
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum RecordError {
    /// Runtime parameters are designed into the model but not yet into generated code.
    RuntimeParameter(String),
}

/// The symbolic inputs of a phase function, in the layout of [`InputRef`] (`sta` is the
/// constant 0 outside double stance).
pub(super) struct Inputs {
    pub(super) q: Vec<Expr>,
    pub(super) qd: Vec<Expr>,
    pub(super) qdd: Vec<Expr>,
    pub(super) sta: Expr,
}

/// The external wrenches of a floating phase, per segment: for each loaded segment (its
/// `i`-th), `Wrench { force, moment: point x force + torque }` of the inputs `Load(9 i ..)`;
/// constant zeros, which fold away, for every other segment.
pub(super) fn measured_loads(
    rec: &Recording,
    model: &Model,
    loaded: &[SegmentId],
) -> Vec<Wrench<Expr>> {
    let values: Vec<[Expr; LOAD_VALUES]> = (0..loaded.len())
        .map(|i| {
            std::array::from_fn(|c| rec.input(InputRef::Load(LOAD_VALUES * i + c).number(model)))
        })
        .collect();
    Expr::section(|| "measured loads: moments about the ground origin".to_string());
    measured_wrenches(model.segments.len(), loaded, &values)
}

pub(super) fn inputs(rec: &Recording, model: &Model, double_stance: bool) -> Inputs {
    let n = model.dofs.len();
    let of = |f: fn(usize) -> InputRef| -> Vec<Expr> {
        (0..n).map(|d| rec.input(f(d).number(model))).collect()
    };
    Inputs {
        q: of(InputRef::Q),
        qd: of(InputRef::Qd),
        qdd: of(InputRef::Qdd),
        sta: if double_stance {
            rec.input(InputRef::Sta.number(model))
        } else {
            Expr::from_f64(0.0)
        },
    }
}

pub(super) fn numbers(model: &Model) -> Result<Numbers<Expr>, RecordError> {
    if let Some(p) = model.params.first() {
        return Err(RecordError::RuntimeParameter(p.name.clone()));
    }
    Ok(Numbers::new(model, |v| match v {
        Value::Fixed(x) => Expr::from_f64(x),
        Value::Param(_) => unreachable!("rejected above"),
    }))
}

fn v3(v: &nalgebra::Vector3<Expr>) -> [Id; 3] {
    [v.x.0, v.y.0, v.z.0]
}

/// Records the inverse dynamics of `phase` (an index into the model's phases).
pub fn record_phase(model: &Model, phase: usize) -> Result<PhaseGraph, RecordError> {
    record(model, phase, inverse_dynamics)
}

/// Records a floating phase by the distributed method: the same inputs and outputs as
/// [`record_phase`], the measured loads shared as
/// [`inverse_dynamics_distributed`] says.
pub fn record_distributed(model: &Model, phase: usize) -> Result<PhaseGraph, RecordError> {
    record(model, phase, inverse_dynamics_distributed)
}

fn record(model: &Model, phase: usize, solve: Solver<Expr>) -> Result<PhaseGraph, RecordError> {
    let rec = Recording::start().expect("the generator records one phase at a time per thread");
    let double_stance = model.phases[phase].kind == PhaseKind::DoubleStance;
    let Inputs { q, qd, qdd, sta } = inputs(&rec, model, double_stance);
    let nums = numbers(model)?;
    let plan = PhasePlan::new(model, phase);
    let floating = model.phases[phase].kind == PhaseKind::Floating;
    let loads = floating.then(|| plan.loaded.clone());
    let external = loads.as_ref().map(|l| measured_loads(&rec, model, l));
    let mut ws = Workspace::new(model);
    let mut out: Output<Expr> = Output::new(model);
    let state = State {
        q: &q,
        qd: &qd,
        qdd: &qdd,
        sta,
        external: external.as_deref(),
    };
    solve(model, &nums, &plan, &state, &mut ws, &mut out);
    let joints: Vec<usize> = model.joints().map(|(b, _)| b).collect();
    let outputs = OutputIds {
        tau: out.tau.iter().map(|e| e.0).collect(),
        joint_force: joints.iter().map(|&b| v3(&out.joint_force[b])).collect(),
        joint_moment: joints.iter().map(|&b| v3(&out.joint_moment[b])).collect(),
        ground_force: out.ground.iter().map(|g| v3(&g.force)).collect(),
        ground_moment: out.ground.iter().map(|g| v3(&g.moment)).collect(),
        cop: out
            .ground
            .iter()
            .map(|g| [g.cop[0].0, g.cop[1].0])
            .collect(),
        free_moment: out.ground.iter().map(|g| g.free_moment.0).collect(),
    };
    Ok(PhaseGraph {
        graph: rec.finish(),
        outputs,
        double_stance,
        loads,
    })
}

/// The output nodes of one segment frame, in the ground frame of the phase (origin where the
/// stance foot's rollover starts): origin position, rotation (ground <- segment, by rows),
/// origin velocity, angular velocity.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct FrameIds {
    pub position: [Id; 3],
    pub rotation: [[Id; 3]; 3],
    pub velocity: [Id; 3],
    pub angular_velocity: [Id; 3],
}

impl FrameIds {
    pub fn all(&self) -> impl Iterator<Item = Id> + '_ {
        self.position
            .iter()
            .chain(self.rotation.iter().flatten())
            .chain(&self.velocity)
            .chain(&self.angular_velocity)
            .copied()
    }
}

/// A phase's kinematics graph: the frames of the anatomical root and of every rollover foot.
#[derive(Clone, Debug)]
pub struct FramesGraph {
    pub graph: Graph,
    pub root: FrameIds,
    /// In foot order.
    pub feet: Vec<FrameIds>,
}

impl FramesGraph {
    pub fn outputs(&self) -> Vec<Id> {
        self.root
            .all()
            .chain(self.feet.iter().flat_map(FrameIds::all))
            .collect()
    }
}

/// Records the positions, orientations and velocities of the anatomical root and the feet in
/// `phase` (the kinematic consistency of a cycle is judged on them), from `q` and `qd` alone.
pub fn record_frames(model: &Model, phase: usize) -> Result<FramesGraph, RecordError> {
    let rec = Recording::start().expect("the generator records one phase at a time per thread");
    let Inputs { q, qd, .. } = inputs(&rec, model, false);
    let nums = numbers(model)?;
    let zero = vec![Expr::from_f64(0.0); model.dofs.len()];
    let plan = PhasePlan::new(model, phase);
    let mut ws = Workspace::new(model);
    let state = State {
        q: &q,
        qd: &qd,
        qdd: &zero,
        sta: Expr::from_f64(0.0),
        external: None,
    };
    kinematics(model, &nums, &plan, &state, &mut ws);
    let frame = |b: usize| {
        let m = &ws.motion[b];
        let r = &m.rotation;
        FrameIds {
            position: v3(&m.position),
            rotation: [0, 1, 2].map(|i| [r[(i, 0)].0, r[(i, 1)].0, r[(i, 2)].0]),
            velocity: v3(&(r * m.v)),
            angular_velocity: v3(&(r * m.w)),
        }
    };
    let root = frame(model.root());
    let feet = model
        .rollover
        .feet
        .iter()
        .map(|f| frame(f.segment))
        .collect();
    Ok(FramesGraph {
        graph: rec.finish(),
        root,
        feet,
    })
}

/// A vector-Jacobian product as a graph: the forward nodes it needs and the adjoints of the
/// inputs, for cotangents of the outputs given as inputs ([`InputRef::Cotangent`], one per
/// output in the order of the forward function's outputs).
#[derive(Clone, Debug)]
pub struct VjpGraph {
    pub graph: Graph,
    /// Per DOF: the cotangents of `q`, `qd` and (of a phase function) `qdd`.
    pub q: Vec<Id>,
    pub qd: Vec<Id>,
    pub qdd: Vec<Id>,
    /// Of a floating phase's function: the cotangents of its measured loads, per load its
    /// [`LOAD_VALUES`] values (the inputs [`InputRef::Load`] in order); empty otherwise.
    pub loads: Vec<Id>,
}

impl VjpGraph {
    /// The cotangents of `q`, `qd`, `qdd`, then of the measured loads (if any).
    pub fn outputs(&self) -> Vec<Id> {
        self.q
            .iter()
            .chain(&self.qd)
            .chain(&self.qdd)
            .chain(&self.loads)
            .copied()
            .collect()
    }

    /// `x̄ = J^T bar` of the `outputs` of `graph` with respect to `q`, `qd`, if `with_qdd`
    /// `qdd`, and the first `load_values` values of the measured loads.
    fn of(
        model: &Model,
        mut graph: Graph,
        outputs: &[Id],
        with_qdd: bool,
        load_values: usize,
    ) -> VjpGraph {
        let seeds: Vec<Id> = (0..outputs.len())
            .map(|j| graph.input(InputRef::Cotangent(j).number(model)))
            .collect();
        let n = model.dofs.len();
        let refs: [fn(usize) -> InputRef; 3] = [InputRef::Q, InputRef::Qd, InputRef::Qdd];
        let kinds = if with_qdd { 3 } else { 2 };
        let wrt: Vec<Id> = refs[..kinds]
            .iter()
            .flat_map(|f| (0..n).map(f))
            .chain((0..load_values).map(InputRef::Load))
            .map(|r| graph.input(r.number(model)))
            .collect();
        let mut bars = crate::expr::reverse::adjoints(&mut graph, outputs, &seeds, &wrt);
        let loads = bars.split_off(kinds * n);
        let mut chunks = bars.chunks(n.max(1)).map(<[Id]>::to_vec);
        let (q, qd) = (
            chunks.next().unwrap_or_default(),
            chunks.next().unwrap_or_default(),
        );
        VjpGraph {
            graph,
            q,
            qd,
            qdd: chunks.next().unwrap_or_default(),
            loads,
        }
    }
}

/// The vector-Jacobian product of a phase function: cotangents of `q`, `qd`, `qdd` (and of a
/// floating phase's measured loads) from cotangents of its outputs (in the order of
/// [`OutputIds::all`]).
pub fn record_phase_vjp(pg: &PhaseGraph, model: &Model) -> VjpGraph {
    let outputs: Vec<Id> = pg.outputs.all().collect();
    let load_values = pg.loads.as_ref().map_or(0, |l| LOAD_VALUES * l.len());
    VjpGraph::of(model, pg.graph.clone(), &outputs, true, load_values)
}

/// The vector-Jacobian product of a frames function: cotangents of `q` and `qd` from
/// cotangents of its outputs (in the order of [`FramesGraph::outputs`]).
pub fn record_frames_vjp(fg: &FramesGraph, model: &Model) -> VjpGraph {
    VjpGraph::of(model, fg.graph.clone(), &fg.outputs(), false, 0)
}

/// The names of the values of the frames functions, in the order of [`FramesGraph::outputs`]:
/// per frame (the anatomical root, then each foot, by segment name) `position.x`,
/// `rotation.xy` (ground axis x of segment axis y), `velocity.z`, `angular_velocity.x` ...
pub fn frame_value_names(model: &Model) -> Vec<String> {
    let axes = ["x", "y", "z"];
    let segments =
        std::iter::once(model.root()).chain(model.rollover.feet.iter().map(|f| f.segment));
    let mut names = Vec::new();
    for b in segments {
        let s = &model.segments[b].name;
        names.extend(axes.map(|a| format!("{s}.position.{a}")));
        for i in axes {
            names.extend(axes.map(|j| format!("{s}.rotation.{i}{j}")));
        }
        names.extend(axes.map(|a| format!("{s}.velocity.{a}")));
        names.extend(axes.map(|a| format!("{s}.angular_velocity.{a}")));
    }
    names
}
