//! Forward dynamics of a floating phase, `qdd = M^-1 (tau - bias)`, written once over the
//! scalar: the bias is the inverse dynamics at zero acceleration with the measured loads
//! (`C(q, qd)`, gravity, less the loads' generalised forces), `M` the composite rigid body
//! algorithm's ([`super::crba`]), factorised along the tree as `M = L^T D L` (Featherstone's
//! LTDL: `L` unit lower triangular with the sparsity of the DOF tree, no fill-in) and solved
//! by one pass inwards and one outwards.
//!
//! A `[floating_base]`'s rows and columns are taken in the coordinates of the root's twist
//! ([`BaseCoordinates::Twist`]): with `y = J qdd` (`J` block diagonal, [`BaseMap`](super::crba::BaseMap)),
//! `M = J^T M_twist J`, so `M qdd = b` is `M_twist y = J^-T b`. The base's entries of
//! `M_twist` are the subtree momenta the other entries need anyway, where `M`'s cost six dot
//! products per DOF; `J^-T` and `J^-1` are applied once each.
//!
//! [`Forward`] runs it interpreted in f64 (the reference); the generator records the same
//! functions.

use std::fmt;

use super::Real;
use super::crba::{BaseCoordinates, CrbaWorkspace, DofTree, mass_matrix};
use super::plan::PhasePlan;
use super::reference::{InputError, check_arrays, check_external};
use super::rnea::{Numbers, Output, State, Workspace, Wrench, inverse_dynamics};
use crate::model::{Model, Value};
use crate::spec::PhaseKind;

/// `M = L^T D L` in place, on the tree's DOFs: `h` holds `M` in the tree's order (row-major,
/// `k x k` for the tree's `k` DOFs; entry `[i][j]` read and written only for `j` on `i`'s path),
/// and leaves `L` below the diagonal (entry `[i][j]`, `j` a proper ancestor of `i`), `D` on it.
/// `inv_d` receives `1 / D`.
pub fn ltdl<S: Real>(tree: &DofTree, h: &mut [S], inv_d: &mut [S]) {
    let k = tree.len();
    for i in (0..k).rev() {
        let inv = S::one() / h[i * k + i];
        inv_d[i] = inv;
        let mut a_at = tree.parent[i];
        while let Some(a) = a_at {
            let l = h[i * k + a] * inv;
            let mut b_at = Some(a);
            while let Some(b) = b_at {
                let x = h[a * k + b] - l * h[i * k + b];
                h[a * k + b] = x;
                b_at = tree.parent[b];
            }
            h[i * k + a] = l;
            a_at = tree.parent[a];
        }
    }
}

/// Solves `L^T D L x = x` in place (the factors of [`ltdl`], `x` in the tree's order).
pub fn ltdl_solve<S: Real>(tree: &DofTree, h: &[S], inv_d: &[S], x: &mut [S]) {
    let k = tree.len();
    // L^T y = b, from the leaves inwards.
    for i in (0..k).rev() {
        let xi = x[i];
        for a in tree.path(i).skip(1) {
            x[a] -= h[i * k + a] * xi;
        }
    }
    for i in 0..k {
        x[i] *= inv_d[i];
    }
    // L x = z, from the root outwards.
    for i in 0..k {
        let mut xi = x[i];
        for a in tree.path(i).skip(1) {
            xi -= h[i * k + a] * x[a];
        }
        x[i] = xi;
    }
}

/// Solves `M x = b` in place on `fw.x` (the tree's order) with the factors the last
/// [`ForwardPlan::forward_dynamics`] left in `fw`: through the root's twist for a
/// `[floating_base]` (`x = J^-1 M_twist^-1 J^-T b`; the base's DOFs are the tree's first six),
/// else directly.
pub fn solve_factored<S: Real>(tree: &DofTree, fw: &mut ForwardWorkspace<S>) {
    let map = fw.crba.base_map;
    if let Some(map) = &map {
        map.forces_to_twist(&mut fw.x);
    }
    ltdl_solve(tree, &fw.factors, &fw.inv_d, &mut fw.x);
    if let Some(map) = &map {
        map.twist_to_rates(&mut fw.x);
    }
}

/// The scratch space of the forward dynamics.
#[derive(Clone, Debug, PartialEq)]
pub struct ForwardWorkspace<S: Real> {
    pub rnea: Workspace<S>,
    pub output: Output<S>,
    pub crba: CrbaWorkspace<S>,
    /// The mass matrix (`n x n`, model DOF order).
    pub mass: Vec<S>,
    /// Its factors in the tree's order, and `1 / D`.
    pub factors: Vec<S>,
    pub inv_d: Vec<S>,
    /// The right-hand side and solution in the tree's order.
    pub x: Vec<S>,
    /// Zero velocities and accelerations.
    pub zeros: Vec<S>,
}

impl<S: Real> ForwardWorkspace<S> {
    pub fn new(model: &Model, tree: &DofTree) -> ForwardWorkspace<S> {
        let (n, k) = (model.dofs.len(), tree.len());
        ForwardWorkspace {
            rnea: Workspace::new(model),
            output: Output::new(model),
            crba: CrbaWorkspace::new(model, tree),
            mass: vec![S::zero(); n * n],
            factors: vec![S::zero(); k * k],
            inv_d: vec![S::zero(); k],
            x: vec![S::zero(); k],
            zeros: vec![S::zero(); n],
        }
    }
}

/// What the forward dynamics of a floating phase are computed from: the model's numbers, the
/// phase's plan and its DOF tree.
#[derive(Clone, Debug)]
pub struct ForwardPlan<'a, S: Real> {
    pub model: &'a Model,
    pub nums: &'a Numbers<S>,
    pub plan: &'a PhasePlan,
    pub tree: &'a DofTree,
}

impl<S: Real> ForwardPlan<'_, S> {
    /// The mass matrix at `q` into `fw.mass` (row-major, model DOF order; the rollover's row
    /// and column zero).
    pub fn mass_matrix(&self, q: &[S], fw: &mut ForwardWorkspace<S>) {
        self.mass_matrix_in(BaseCoordinates::Dofs, q, fw);
    }

    fn mass_matrix_in(&self, coordinates: BaseCoordinates, q: &[S], fw: &mut ForwardWorkspace<S>) {
        let st = State {
            q,
            qd: &fw.zeros,
            qdd: &fw.zeros,
            sta: S::zero(),
            external: None,
        };
        mass_matrix(
            self.model,
            self.nums,
            self.plan,
            self.tree,
            coordinates,
            &st,
            &mut fw.rnea,
            &mut fw.crba,
            &mut fw.mass,
        );
    }

    /// The bias at `q`, `qd` with external wrenches (ground frame, about the ground origin,
    /// per segment) into `fw.output.tau`: the inverse dynamics at zero acceleration, `C(q, qd)`
    /// with gravity less the external wrenches' generalised forces.
    pub fn bias(
        &self,
        q: &[S],
        qd: &[S],
        external: Option<&[Wrench<S>]>,
        fw: &mut ForwardWorkspace<S>,
    ) {
        let st = State {
            q,
            qd,
            qdd: &fw.zeros,
            sta: S::zero(),
            external,
        };
        inverse_dynamics(
            self.model,
            self.nums,
            self.plan,
            &st,
            &mut fw.rnea,
            &mut fw.output,
        );
    }

    /// `qdd = M^-1 (tau - bias)` into `qdd` (model DOF order; the rollover's 0, its `tau`
    /// ignored).
    pub fn forward_dynamics(
        &self,
        q: &[S],
        qd: &[S],
        tau: &[S],
        external: Option<&[Wrench<S>]>,
        fw: &mut ForwardWorkspace<S>,
        qdd: &mut [S],
    ) {
        self.bias(q, qd, external, fw);
        S::section(|| "forward dynamics: generalised forces less the bias".to_string());
        for (i, &d) in self.tree.order.iter().enumerate() {
            fw.x[i] = tau[d] - fw.output.tau[d];
        }
        self.mass_matrix_in(BaseCoordinates::Twist, q, fw);
        let (n, k) = (self.model.dofs.len(), self.tree.len());
        for i in 0..k {
            for j in self.tree.path(i) {
                let (di, dj) = (self.tree.order[i], self.tree.order[j]);
                fw.factors[i * k + j] = fw.mass[di * n + dj];
            }
        }
        S::section(|| "forward dynamics: M = L^T D L along the tree".to_string());
        ltdl(self.tree, &mut fw.factors, &mut fw.inv_d);
        S::section(|| "forward dynamics: the solve, inwards then outwards".to_string());
        solve_factored(self.tree, fw);
        for x in qdd.iter_mut() {
            *x = S::zero();
        }
        for (i, &d) in self.tree.order.iter().enumerate() {
            qdd[d] = fw.x[i];
        }
    }
}

/// Why a model has no forward dynamics here.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum ForwardError {
    /// The model has no floating phase (the forward dynamics are of the floating base, or of
    /// the root's joint to the ground).
    NoFloatingPhase,
}

impl fmt::Display for ForwardError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            ForwardError::NoFloatingPhase => write!(
                f,
                "the model has no floating phase: the mass matrix and forward dynamics are those of a floating base"
            ),
        }
    }
}

impl std::error::Error for ForwardError {}

/// A model's first floating phase, its plan and its DOF tree: what the forward dynamics run
/// on. The root moves on the `[floating_base]`, or on its (general) joint to the ground (an
/// imported OpenSim model), whose DOFs are then the tree's first.
pub fn floating_plan(model: &Model) -> Result<(usize, PhasePlan, DofTree), ForwardError> {
    let phase = model
        .phases
        .iter()
        .position(|p| p.kind == PhaseKind::Floating)
        .ok_or(ForwardError::NoFloatingPhase)?;
    let plan = PhasePlan::new(model, phase);
    let tree = DofTree::of(model, &plan).ok_or(ForwardError::NoFloatingPhase)?;
    Ok((phase, plan, tree))
}

/// The interpreted mass matrix, bias and forward dynamics of a model's floating phase in f64,
/// allocation-free per evaluation. Runtime parameters take their defaults.
#[derive(Clone, Debug)]
pub struct Forward {
    model: Model,
    numbers: Numbers<f64>,
    plan: PhasePlan,
    tree: DofTree,
    phase: usize,
    work: ForwardWorkspace<f64>,
    qdd: Vec<f64>,
}

impl Forward {
    /// The forward dynamics of the model's first floating phase.
    pub fn new(model: &Model) -> Result<Forward, ForwardError> {
        let (phase, plan, tree) = floating_plan(model)?;
        Ok(Forward {
            numbers: Numbers::new(model, |v: Value| v.nominal(model)),
            work: ForwardWorkspace::new(model, &tree),
            qdd: vec![0.0; model.dofs.len()],
            model: model.clone(),
            plan,
            tree,
            phase,
        })
    }

    /// The floating phase (an index into the model's phases).
    pub fn phase(&self) -> usize {
        self.phase
    }

    /// The DOFs moved, in the tree's order.
    pub fn tree(&self) -> &DofTree {
        &self.tree
    }

    /// `ForwardPlan` of the fields, borrowed apart from the workspace.
    fn parts(
        &mut self,
    ) -> (
        ForwardPlan<'_, f64>,
        &mut ForwardWorkspace<f64>,
        &mut Vec<f64>,
    ) {
        (
            ForwardPlan {
                model: &self.model,
                nums: &self.numbers,
                plan: &self.plan,
                tree: &self.tree,
            },
            &mut self.work,
            &mut self.qdd,
        )
    }

    /// The mass matrix at `q`: row-major, `n x n` in model DOF order, the rollover DOF's row
    /// and column zero.
    pub fn mass_matrix(&mut self, q: &[f64]) -> Result<&[f64], InputError> {
        self.check(&[("q", q)], None)?;
        let (plan, work, _) = self.parts();
        plan.mass_matrix(q, work);
        Ok(&self.work.mass)
    }

    /// The bias at `q`, `qd` with optional external wrenches per segment (ground frame, moment
    /// about the ground origin): the generalised forces of the inverse dynamics at zero
    /// acceleration.
    pub fn bias(
        &mut self,
        q: &[f64],
        qd: &[f64],
        external: Option<&[Wrench<f64>]>,
    ) -> Result<&[f64], InputError> {
        self.check(&[("q", q), ("qd", qd)], external)?;
        let (plan, work, _) = self.parts();
        plan.bias(q, qd, external, work);
        Ok(&self.work.output.tau)
    }

    /// The accelerations `qdd = M^-1 (tau - bias)` for generalised forces `tau` (the rollover
    /// DOF's ignored, its acceleration 0).
    pub fn forward_dynamics(
        &mut self,
        q: &[f64],
        qd: &[f64],
        tau: &[f64],
        external: Option<&[Wrench<f64>]>,
    ) -> Result<&[f64], InputError> {
        self.check(&[("q", q), ("qd", qd), ("tau", tau)], external)?;
        let (plan, work, qdd) = self.parts();
        plan.forward_dynamics(q, qd, tau, external, work, qdd);
        Ok(&self.qdd)
    }

    fn check(
        &self,
        arrays: &[(&'static str, &[f64])],
        external: Option<&[Wrench<f64>]>,
    ) -> Result<(), InputError> {
        check_arrays(arrays, self.model.dofs.len())?;
        if let Some(ext) = external {
            check_external(ext, self.model.segments.len())?;
        }
        Ok(())
    }
}
