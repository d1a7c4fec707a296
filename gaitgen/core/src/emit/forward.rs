//! The mass matrix, bias and forward dynamics of a floating phase, run symbolically: the same
//! generic functions the reference runs in f64 ([`crate::dynamics::forward`]), recorded.
//!
//! Inputs as in [`InputRef`](crate::emit::record::InputRef): `q`, `qd`, the measured loads; the forward dynamics' generalised
//! forces `tau` take the places of `qdd` (emitted as the argument `tau`).

use crate::dynamics::Real;
use crate::dynamics::crba::DofTree;
use crate::dynamics::forward::{ForwardPlan, ForwardWorkspace};
use crate::dynamics::plan::PhasePlan;
use crate::expr::{Expr, Graph, Id, Recording};
use crate::model::Model;

use super::record::{RecordError, inputs, measured_loads, numbers};

/// One recorded function: its graph and its outputs in order.
#[derive(Clone, Debug)]
pub struct Recorded {
    pub graph: Graph,
    pub outputs: Vec<Id>,
}

/// The three recorded functions of a floating phase.
#[derive(Clone, Debug)]
pub struct ForwardGraphs {
    /// `M(q)`, row-major over the model's DOFs.
    pub mass_matrix: Recorded,
    /// The bias `tau` of the inverse dynamics at zero acceleration with the loads, per DOF.
    pub bias: Recorded,
    /// `qdd` per DOF.
    pub forward: Recorded,
    /// The number of measured loads.
    pub loads: usize,
}

/// What the three functions record, to pick in [`record`].
#[derive(Clone, Copy, PartialEq, Eq)]
enum What {
    MassMatrix,
    Bias,
    Forward,
}

fn record(model: &Model, phase: usize, what: What) -> Result<Recorded, RecordError> {
    let rec = Recording::start().expect("the generator records one function at a time per thread");
    let i = inputs(&rec, model, false);
    let nums = numbers(model)?;
    let plan = PhasePlan::new(model, phase);
    let tree =
        DofTree::of(model, &plan).expect("record_forward is called for floating phases only");
    let fp = ForwardPlan {
        model,
        nums: &nums,
        plan: &plan,
        tree: &tree,
    };
    let mut fw: ForwardWorkspace<Expr> = ForwardWorkspace::new(model, &tree);
    let external = (what != What::MassMatrix).then(|| measured_loads(&rec, model, &plan.loaded));
    let outputs: Vec<Expr> = match what {
        What::MassMatrix => {
            fp.mass_matrix(&i.q, &mut fw);
            fw.mass.clone()
        }
        What::Bias => {
            fp.bias(&i.q, &i.qd, external.as_deref(), &mut fw);
            fw.output.tau.clone()
        }
        What::Forward => {
            let mut qdd = vec![Expr::from_f64(0.0); model.dofs.len()];
            fp.forward_dynamics(&i.q, &i.qd, &i.qdd, external.as_deref(), &mut fw, &mut qdd);
            qdd
        }
    };
    Ok(Recorded {
        outputs: outputs.iter().map(|e| e.0).collect(),
        graph: rec.finish(),
    })
}

/// Records the mass matrix, bias and forward dynamics of floating phase `phase`.
pub fn record_forward(model: &Model, phase: usize) -> Result<ForwardGraphs, RecordError> {
    Ok(ForwardGraphs {
        mass_matrix: record(model, phase, What::MassMatrix)?,
        bias: record(model, phase, What::Bias)?,
        forward: record(model, phase, What::Forward)?,
        loads: model.phases[phase].supports.len(),
    })
}
