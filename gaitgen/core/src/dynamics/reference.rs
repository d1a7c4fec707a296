//! The interpreted reference solver: runtime loops over the validated model in f64.
//!
//! It defines what a spec means, is the oracle the generated code is checked against, and is the
//! general-purpose baseline the generated code must beat. Set-up allocates; an evaluation does
//! not.

use std::fmt;

use super::plan::PhasePlan;
use super::rnea::{
    Numbers, Output, Solver, State, Workspace, Wrench, inverse_dynamics,
    inverse_dynamics_distributed, kinematics,
};
use crate::model::{Model, Value};

/// The motion to evaluate: per DOF (in [`Model::dofs`] order) the coordinate, velocity and
/// acceleration; the STA of double stance (ignored in single stance); optional external wrenches
/// per segment (ground frame, moment about the ground origin).
#[derive(Clone, Copy, Debug)]
pub struct Input<'a> {
    pub q: &'a [f64],
    pub qd: &'a [f64],
    pub qdd: &'a [f64],
    pub sta: f64,
    pub external: Option<&'a [Wrench<f64>]>,
}

#[derive(Clone, Debug, PartialEq)]
pub enum InputError {
    UnknownPhase {
        index: usize,
        phases: usize,
    },
    Length {
        what: &'static str,
        expected: usize,
        found: usize,
    },
    NotFinite {
        what: &'static str,
        index: usize,
        value: f64,
    },
    StaOutOfRange(f64),
}

impl fmt::Display for InputError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            InputError::UnknownPhase { index, phases } => {
                write!(
                    f,
                    "phase index {index} is out of range: the model has {phases} phases"
                )
            }
            InputError::Length {
                what,
                expected,
                found,
            } => {
                write!(f, "`{what}` has {found} values; the model needs {expected}")
            }
            InputError::NotFinite { what, index, value } => {
                write!(
                    f,
                    "`{what}[{index}]` is {value}; every input must be finite"
                )
            }
            InputError::StaOutOfRange(s) => write!(f, "sta is {s}; it must lie within [0, 1]"),
        }
    }
}

impl std::error::Error for InputError {}

/// The reference solver of one model: its numbers, a plan per phase, and the scratch space and
/// outputs of an evaluation.
#[derive(Clone, Debug)]
pub struct Reference {
    model: Model,
    numbers: Numbers<f64>,
    plans: Vec<PhasePlan>,
    workspace: Workspace<f64>,
    output: Output<f64>,
    /// Accelerations for a kinematics-only evaluation.
    zeros: Vec<f64>,
}

impl Reference {
    /// Runtime parameters take their defaults.
    pub fn new(model: &Model) -> Reference {
        Reference {
            numbers: Numbers::new(model, |v: Value| v.nominal(model)),
            plans: (0..model.phases.len())
                .map(|p| PhasePlan::new(model, p))
                .collect(),
            workspace: Workspace::new(model),
            output: Output::new(model),
            zeros: vec![0.0; model.dofs.len()],
            model: model.clone(),
        }
    }

    pub fn model(&self) -> &Model {
        &self.model
    }

    pub fn plan(&self, phase: usize) -> Option<&PhasePlan> {
        self.plans.get(phase)
    }

    /// The outputs of the last evaluation.
    pub fn output(&self) -> &Output<f64> {
        &self.output
    }

    /// The segment motions and other intermediate results of the last evaluation.
    pub fn workspace(&self) -> &Workspace<f64> {
        &self.workspace
    }

    /// Inverse dynamics of one phase (index into [`Model::phases`]).
    pub fn solve(&mut self, phase: usize, input: &Input<'_>) -> Result<&Output<f64>, InputError> {
        self.run(phase, input, inverse_dynamics)
    }

    /// A floating phase by the distributed method: the external loads the motion needs,
    /// shared between the segments as `input.external` (the measured loads) is
    /// ([`inverse_dynamics_distributed`]); the shares and the correction of the centres of
    /// pressure are then in [`Reference::workspace`]. A stance phase is solved as by
    /// [`Reference::solve`].
    pub fn solve_distributed(
        &mut self,
        phase: usize,
        input: &Input<'_>,
    ) -> Result<&Output<f64>, InputError> {
        let floating = self
            .plans
            .get(phase)
            .is_some_and(|p| p.base == super::plan::Base::Floating);
        if floating {
            self.run(phase, input, inverse_dynamics_distributed)
        } else {
            self.run(phase, input, inverse_dynamics)
        }
    }

    /// `solve` of one phase after the input's checks.
    fn run(
        &mut self,
        phase: usize,
        input: &Input<'_>,
        solve: Solver<f64>,
    ) -> Result<&Output<f64>, InputError> {
        self.check(phase, input)?;
        let state = State {
            q: input.q,
            qd: input.qd,
            qdd: input.qdd,
            sta: input.sta,
            external: input.external,
        };
        solve(
            &self.model,
            &self.numbers,
            &self.plans[phase],
            &state,
            &mut self.workspace,
            &mut self.output,
        );
        Ok(&self.output)
    }

    /// Positions, orientations and velocities of every segment in `phase` (rooted at its stance
    /// foot, in its ground frame), accelerations left at zero: [`Workspace::motion`].
    pub fn kinematics(
        &mut self,
        phase: usize,
        q: &[f64],
        qd: &[f64],
    ) -> Result<&Workspace<f64>, InputError> {
        let zeros = std::mem::take(&mut self.zeros);
        let input = Input {
            q,
            qd,
            qdd: &zeros,
            sta: 0.0,
            external: None,
        };
        let checked = self.check(phase, &input);
        if checked.is_ok() {
            let state = State {
                q,
                qd,
                qdd: &zeros,
                sta: 0.0,
                external: None,
            };
            kinematics(
                &self.model,
                &self.numbers,
                &self.plans[phase],
                &state,
                &mut self.workspace,
            );
        }
        self.zeros = zeros;
        checked.map(|()| &self.workspace)
    }

    fn check(&self, phase: usize, input: &Input<'_>) -> Result<(), InputError> {
        let phases = self.plans.len();
        if phase >= phases {
            return Err(InputError::UnknownPhase {
                index: phase,
                phases,
            });
        }
        check_arrays(
            &[("q", input.q), ("qd", input.qd), ("qdd", input.qdd)],
            self.model.dofs.len(),
        )?;
        if !(0.0..=1.0).contains(&input.sta) {
            return Err(InputError::StaOutOfRange(input.sta));
        }
        if let Some(ext) = input.external {
            check_external(ext, self.model.segments.len())?;
        }
        Ok(())
    }
}

/// Per-DOF input arrays: `n` values each, every one finite.
pub(crate) fn check_arrays(arrays: &[(&'static str, &[f64])], n: usize) -> Result<(), InputError> {
    for &(what, xs) in arrays {
        if xs.len() != n {
            return Err(InputError::Length {
                what,
                expected: n,
                found: xs.len(),
            });
        }
        if let Some((index, &value)) = xs.iter().enumerate().find(|(_, x)| !x.is_finite()) {
            return Err(InputError::NotFinite { what, index, value });
        }
    }
    Ok(())
}

/// External wrenches as an input: one per segment, every number finite.
pub(crate) fn check_external(ext: &[Wrench<f64>], segments: usize) -> Result<(), InputError> {
    if ext.len() != segments {
        return Err(InputError::Length {
            what: "external",
            expected: segments,
            found: ext.len(),
        });
    }
    let flat = ext
        .iter()
        .flat_map(|w| w.force.iter().chain(w.moment.iter()));
    if let Some((index, &value)) = flat.enumerate().find(|(_, x)| !x.is_finite()) {
        return Err(InputError::NotFinite {
            what: "external",
            index,
            value,
        });
    }
    Ok(())
}
