//! The joint-space mass matrix of a floating phase by the composite rigid body algorithm,
//! written once over the scalar (the reference runs it in f64, the generator records it).
//!
//! Everything is in the frame of the anatomical root (the mass matrix does not depend on the
//! frame it is computed in, and there the root's pose drops out of every segment's: the
//! segments' rotations and positions relative to the root are shorter products, and the
//! root's joint offsets are constants), spatial quantities about the root's origin. Per
//! segment: its spatial inertia (mass `m`, first moment `h = m c` with `c` the centre of mass,
//! rotational inertia `I_O` about the root's origin), summed over its subtree into the
//! composite inertia. Per DOF `d` its motion subspace `s_d = (w, v)` (the twist of its
//! segment per unit `qd_d`, with `v` the velocity of the body-fixed point at the root's
//! origin): a rotation about the axis `u` through the joint centre `p` is `(u, p x u)`, a
//! rotation of the floating base `(R^T u, 0)` (`R` the base's rotation, `u` its axis in the
//! ground frame), a translation of the base along ground axis `e` is `(0, R^T e)`. The
//! composite inertia `I` of the segment the DOF moves gives the momentum `f_d = I s_d` of the
//! subtree beyond it, `(H, L) = (I_O w + h x v, m v + w x h)` (angular about the origin,
//! linear), and
//!
//! ```text
//! M[d][e] = M[e][d] = s_e . f_d    for e = d and every DOF e nearer the root on d's path
//! ```
//!
//! (zero where neither DOF is on the other's path), each entry computed once. The DOFs of a
//! multi-axis joint are a chain of their own: its earlier axes carry the later ones.
//!
//! General (OpenSim) joints: a DOF's column is the joint's motion subspace column
//! ([`super::joint::GeneralMotion::columns`], the derivative of the child's pose with respect
//! to that DOF: a knee angle that turns the knee and moves it along two splines has one column
//! that combines the three), moved from the parent's frame at the child's origin to the common
//! frame about its origin. A model without a `[floating_base]` whose root has a general joint
//! to the ground (an imported model) has that joint as its floating base: the kinematics at `q`
//! give the segments' poses in the ground frame, spatial quantities are about the root's
//! origin, and the ground joint's own columns are at that origin already. The columns'
//! derivatives (a spline's second derivative times the rate squared) are velocity-product
//! terms: they are in the bias, which is the inverse dynamics at zero acceleration.

use nalgebra::{Matrix3, Vector3};

use super::Real;
use super::joint::rotation_joint;
use super::plan::{Base, Link, PhasePlan};
use super::rnea::{Numbers, State, Workspace, kinematics};
use crate::model::{DofId, Model, SegmentId, Value};

/// The DOFs a floating phase moves, in an order where every DOF's parent comes first, with
/// each DOF's segment and parent: the tree the mass matrix and its factorisation follow.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct DofTree {
    /// The moved DOFs, root first (the floating base's six, then per segment in the
    /// traversal's order its joint's DOFs in axis order). The rollover DOF is not among them.
    pub order: Vec<DofId>,
    /// Per entry of `order`: the index in `order` of the DOF nearer the root that carries it
    /// (the previous axis of its joint, or the last DOF of the parent segment's joint).
    pub parent: Vec<Option<usize>>,
    /// Per entry of `order`: the segment it moves, and its place among that joint's DOFs.
    pub segment: Vec<(SegmentId, usize)>,
}

impl DofTree {
    /// The DOF tree of a floating phase's plan; `None` for a stance phase. The root's DOFs
    /// are the floating base's, or those of the root's (general) joint to the ground.
    pub fn of(model: &Model, plan: &PhasePlan) -> Option<DofTree> {
        if plan.base != Base::Floating {
            return None;
        }
        let root_dofs = match (&model.floating, &model.segments[plan.stance].joint) {
            (Some(base), _) => base.dofs(),
            (None, Some(j)) => j.dofs(),
            (None, None) => return None,
        };
        let mut tree = DofTree {
            order: Vec::with_capacity(model.dofs.len()),
            parent: Vec::with_capacity(model.dofs.len()),
            segment: Vec::with_capacity(model.dofs.len()),
        };
        // The last DOF (index in `order`) of each segment's joint.
        let mut last: Vec<Option<usize>> = vec![None; model.segments.len()];
        for step in &plan.kinematics.steps {
            let b = step.segment;
            let (dofs, mut parent) = match step.link {
                Link::Root => (root_dofs.clone(), None),
                Link::FromParent => {
                    let p = model.segments[b].parent?;
                    (model.segments[b].joint.as_ref()?.dofs(), last[p])
                }
                // A floating phase is rooted at the anatomical root: every step is outwards.
                Link::FromChild(_) => return None,
            };
            for (k, d) in dofs.enumerate() {
                tree.order.push(d);
                tree.parent.push(parent);
                tree.segment.push((b, k));
                parent = Some(tree.order.len() - 1);
            }
            last[b] = parent;
        }
        Some(tree)
    }

    pub fn len(&self) -> usize {
        self.order.len()
    }

    pub fn is_empty(&self) -> bool {
        self.order.is_empty()
    }

    /// The indices (in `order`) of DOF `i` and of every DOF nearer the root on its path.
    pub fn path(&self, i: usize) -> impl Iterator<Item = usize> + '_ {
        std::iter::successors(Some(i), |&j| self.parent[j])
    }
}

/// A spatial inertia in the ground frame about the ground origin.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SpatialInertia<S: Real> {
    pub mass: S,
    /// Mass times the centre of mass.
    pub first_moment: Vector3<S>,
    /// About the ground origin.
    pub rotational: Matrix3<S>,
}

impl<S: Real> SpatialInertia<S> {
    fn zero() -> SpatialInertia<S> {
        SpatialInertia {
            mass: S::zero(),
            first_moment: Vector3::zeros(),
            rotational: Matrix3::zeros(),
        }
    }

    fn add(&mut self, other: &SpatialInertia<S>) {
        self.mass += other.mass;
        self.first_moment += other.first_moment;
        self.rotational += other.rotational;
    }

    /// The momentum `(angular about the origin, linear)` of a twist `(w, v)`.
    fn momentum(&self, w: &Vector3<S>, v: &Vector3<S>) -> (Vector3<S>, Vector3<S>) {
        let h = &self.first_moment;
        (self.rotational * w + h.cross(v), v * self.mass + w.cross(h))
    }
}

/// The coordinates of a `[floating_base]`'s six rows and columns of the mass matrix.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum BaseCoordinates {
    /// The base's DOFs: translations along the ground axes, the rotation sequence's angles.
    Dofs,
    /// The root's twist in its own frame about its origin, linear then angular components:
    /// `y = J qd` for the base's DOFs, `J` = [`BaseMap`]. The base's columns are unit twists,
    /// so its rows of `M` are the momenta `f_d` themselves and its block the whole body's
    /// composite inertia: `M_twist = J^-T M J^-1`, fewer operations than `M`.
    Twist,
}

/// The map `J` from a `[floating_base]`'s DOF rates to the root's twist in its own frame
/// (linear, angular): block diagonal, `T` (columns `R^T e_k`, the translations) over `E`
/// (columns `R^T u_k`, the rotation axes), kept with `E`'s adjugate rows and `1 / det E`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BaseMap<S: Real> {
    /// `T`, orthonormal: `T^-1 = T^T`.
    pub translations: Matrix3<S>,
    /// `E`, by columns.
    pub rotations: Matrix3<S>,
    /// Rows of `det(E) E^-1`: `e_2 x e_3`, `e_3 x e_1`, `e_1 x e_2`.
    pub adjugate: [Vector3<S>; 3],
    pub inv_det: S,
}

impl<S: Real> BaseMap<S> {
    fn new(translations: Matrix3<S>, rotations: Matrix3<S>) -> BaseMap<S> {
        let e = |k: usize| rotations.column(k).into_owned();
        let adjugate = [e(1).cross(&e(2)), e(2).cross(&e(0)), e(0).cross(&e(1))];
        let inv_det = S::one() / e(0).dot(&adjugate[0]);
        BaseMap {
            translations,
            rotations,
            adjugate,
            inv_det,
        }
    }

    /// Generalised forces of the base's DOFs (`b[0..6]`) to the twist's, in place:
    /// `J^-T b`.
    pub fn forces_to_twist(&self, b: &mut [S]) {
        let t = Vector3::new(b[0], b[1], b[2]);
        let r = Vector3::new(b[3], b[4], b[5]);
        let lin = self.translations * t;
        let ang = (self.adjugate[0] * r[0] + self.adjugate[1] * r[1] + self.adjugate[2] * r[2])
            * self.inv_det;
        b[..3].copy_from_slice(lin.as_slice());
        b[3..6].copy_from_slice(ang.as_slice());
    }

    /// Twist components (`y[0..6]`) to the base's DOF rates, in place: `J^-1 y`.
    pub fn twist_to_rates(&self, y: &mut [S]) {
        let lin = Vector3::new(y[0], y[1], y[2]);
        let ang = Vector3::new(y[3], y[4], y[5]);
        let t = self.translations.transpose() * lin;
        for k in 0..3 {
            y[k] = t[k];
            y[3 + k] = self.adjugate[k].dot(&ang) * self.inv_det;
        }
    }
}

/// The scratch space of the mass matrix: per segment its composite inertia, per DOF of the
/// tree its motion subspace, and the coordinates with the floating base at rest.
#[derive(Clone, Debug, PartialEq)]
pub struct CrbaWorkspace<S: Real> {
    pub composite: Vec<SpatialInertia<S>>,
    /// Per entry of the tree's `order`: `(w, v)`.
    pub subspace: Vec<(Vector3<S>, Vector3<S>)>,

    /// `q` with the floating base's DOFs zero: the kinematics in the root's frame.
    pub q_root: Vec<S>,
    /// The `[floating_base]`'s map to the root's twist at the last `q` (none for a general
    /// ground joint).
    pub base_map: Option<BaseMap<S>>,
}

impl<S: Real> CrbaWorkspace<S> {
    pub fn new(model: &Model, tree: &DofTree) -> CrbaWorkspace<S> {
        CrbaWorkspace {
            composite: vec![SpatialInertia::zero(); model.segments.len()],
            subspace: vec![(Vector3::zeros(), Vector3::zeros()); tree.len()],

            q_root: vec![S::zero(); model.dofs.len()],
            base_map: None,
        }
    }
}

/// The mass matrix at `st.q` into `m` (row-major, `n x n` for the model's `n` DOFs; the rows
/// and columns of DOFs outside the tree, the rollover's, are zero), a `[floating_base]`'s
/// rows and columns in `coordinates` (a general ground joint's are its DOFs'). `st.qd` and
/// `st.qdd` should be zero: the kinematics run with them, and only positions are read. Leaves
/// the base's map to the root's twist in `cw.base_map`.
#[allow(clippy::too_many_arguments)]
pub fn mass_matrix<S: Real>(
    model: &Model,
    nums: &Numbers<S>,
    plan: &PhasePlan,
    tree: &DofTree,
    coordinates: BaseCoordinates,
    st: &State<'_, S>,
    ws: &mut Workspace<S>,
    cw: &mut CrbaWorkspace<S>,
    m: &mut [S],
) {
    for x in m.iter_mut() {
        *x = S::zero();
    }
    cw.base_map = None;
    let Some(base) = &model.floating else {
        if model.segments[plan.stance].joint.is_some() {
            mass_matrix_ground_joint(model, nums, plan, tree, st, ws, cw, m);
        }
        return;
    };
    // The floating base's rotation (ground <- root) and axes, then the kinematics with the
    // base at rest: every segment's pose in the root's frame.
    let r = base.first_dof + 3..base.first_dof + 6;
    let zeros = [S::zero(); 3];
    S::section(|| "mass matrix: the floating base's rotation".to_string());
    let base_motion = rotation_joint(
        &base.rotation,
        Vector3::zeros(),
        &st.q[r.clone()],
        &zeros,
        &zeros,
    );
    cw.q_root.copy_from_slice(st.q);
    for d in base.dofs() {
        cw.q_root[d] = S::zero();
    }
    let at_rest = State {
        q: &cw.q_root,
        ..*st
    };
    kinematics(model, nums, plan, &at_rest, ws);
    S::section(|| "mass matrix: segment inertias about the root's origin".to_string());
    for step in &plan.kinematics.steps {
        let b = step.segment;
        let motion = &ws.motion[b];
        let r = &motion.rotation;
        let c = motion.position + r * nums.com[b];
        cw.composite[b] = segment_inertia(model, nums, b, c, r);
    }
    composite_inertias(model, plan, cw);
    S::section(|| "mass matrix: motion subspaces".to_string());
    let rt = base_motion.rotation.transpose();
    let map = BaseMap::new(rt, Matrix3::from_columns(&base_motion.axes.map(|u| rt * u)));
    cw.base_map = Some(map);
    let unit = |k: usize| Vector3::from_fn(|i, _| if i == k { S::one() } else { S::zero() });
    for (i, &(b, k)) in tree.segment.iter().enumerate() {
        let motion = &ws.motion[b];
        cw.subspace[i] = match (model.segments[b].parent, coordinates) {
            // The floating base: translations along the ground axes, then rotations about
            // the axes through the root's origin, in the root's frame; or the twist's unit
            // columns.
            (None, BaseCoordinates::Dofs) if k < 3 => {
                (Vector3::zeros(), map.translations.column(k).into_owned())
            }
            (None, BaseCoordinates::Dofs) => {
                (map.rotations.column(k - 3).into_owned(), Vector3::zeros())
            }
            (None, BaseCoordinates::Twist) if k < 3 => (Vector3::zeros(), unit(k)),
            (None, BaseCoordinates::Twist) => (unit(k - 3), Vector3::zeros()),
            (Some(p), _) => match &ws.joints[b].general {
                None => {
                    let u = ws.motion[p].rotation * ws.joints[b].axes[k];
                    (u, motion.position.cross(&u))
                }
                Some(g) => general_column(&ws.motion[p].rotation, motion.position, g.columns[k]),
            },
        };
    }
    entries(model, tree, cw, m);
}

/// Segment `b`'s spatial inertia about the common origin: its centre of mass at `c` there, its
/// frame's axes `r` (ground <- segment).
fn segment_inertia<S: Real>(
    model: &Model,
    nums: &Numbers<S>,
    b: SegmentId,
    c: Vector3<S>,
    r: &Matrix3<S>,
) -> SpatialInertia<S> {
    let mass = nums.mass[b];
    let h = c * mass;
    let hc = h.dot(&c);
    let inertia = &nums.inertia[b];
    let given = &model.segments[b].inertia;
    let principal = (0..3).all(|i| (0..3).all(|j| i == j || given[i][j] == Value::Fixed(0.0)));
    // Principal moments `I_k` about the segment's axes: `r I r^T = I_a 1 + sum over the other
    // two axes of (I_k - I_a) r_k r_k^T` (`r` orthonormal), with `a` an axis whose moment
    // another axis shares if one does (a symmetric segment's term then vanishes).
    let a = [(0, 1), (1, 2), (0, 2)]
        .into_iter()
        .find(|&(i, j)| given[i][i] == given[j][j])
        .map_or(0, |(i, _)| i);
    let others =
        [(a + 1) % 3, (a + 2) % 3].map(|k| (k, r.column(k) * (inertia[(k, k)] - inertia[(a, a)])));
    let ri = (!principal).then(|| r * inertia);
    // `r I r^T + m (c.c 1 - c c^T)`, symmetric: each entry above the diagonal computed once
    // and mirrored (so that the composite sums share them too); `m c = h`.
    let mut rotational = Matrix3::zeros();
    for i in 0..3 {
        for j in i..3 {
            let spin = if let Some(ri) = &ri {
                let x = ri.row(i).dot(&r.row(j));
                if i == j { x + hc } else { x }
            } else {
                let mut x =
                    others[0].1[i] * r[(j, others[0].0)] + others[1].1[i] * r[(j, others[1].0)];
                if i == j {
                    x += inertia[(a, a)] + hc;
                }
                x
            };
            let x = spin - h[i] * c[j];
            rotational[(i, j)] = x;
            rotational[(j, i)] = x;
        }
    }
    SpatialInertia {
        mass,
        first_moment: h,
        rotational,
    }
}

/// Each segment's composite inertia: its own plus its subtree's, leaves first.
fn composite_inertias<S: Real>(model: &Model, plan: &PhasePlan, cw: &mut CrbaWorkspace<S>) {
    S::section(|| "mass matrix: composite inertias".to_string());
    for step in plan.kinematics.steps.iter().rev() {
        let b = step.segment;
        if let (Link::FromParent, Some(p)) = (step.link, model.segments[b].parent) {
            let child = cw.composite[b];
            cw.composite[p].add(&child);
        }
    }
}

/// A general joint's motion subspace column `(ang, lin)` (the parent's frame, the child's
/// origin) in the frame of the kinematics about its origin: `rp` the parent's rotation, `x`
/// the child's origin. The body-fixed point at the origin moves at the child origin's
/// velocity plus `w x (0 - x)`.
fn general_column<S: Real>(
    rp: &Matrix3<S>,
    x: Vector3<S>,
    (ang, lin): (Vector3<S>, Vector3<S>),
) -> (Vector3<S>, Vector3<S>) {
    let u = rp * ang;
    (u, rp * lin + x.cross(&u))
}

/// `M[d][e] = M[e][d] = s_e . f_d` for every DOF `d` of the tree and `e` on its path, from the
/// composite inertias and motion subspaces in `cw`.
fn entries<S: Real>(model: &Model, tree: &DofTree, cw: &CrbaWorkspace<S>, m: &mut [S]) {
    let n = model.dofs.len();
    for i in 0..tree.len() {
        let (b, _) = tree.segment[i];
        let d = tree.order[i];
        S::section(|| format!("mass matrix: column `{}`", model.dofs[d].name));
        let (w, v) = cw.subspace[i];
        let (h, f) = cw.composite[b].momentum(&w, &v);
        for j in tree.path(i) {
            let (we, ve) = &cw.subspace[j];
            let x = we.dot(&h) + ve.dot(&f);
            let e = tree.order[j];
            m[d * n + e] = x;
            m[e * n + d] = x;
        }
    }
}

/// The mass matrix of a floating phase rooted at the root's (general) joint to the ground, a
/// model without a `[floating_base]` (an imported OpenSim model): the kinematics at `q` give
/// every segment's pose in the ground frame; spatial quantities are taken about the root's
/// origin `o` there (so that the inertias do not carry the root's distance from the ground
/// origin). The root's own DOFs are general-joint DOFs whose parent is the ground: their
/// columns are the joint's, at the root's origin already.
#[allow(clippy::too_many_arguments)]
fn mass_matrix_ground_joint<S: Real>(
    model: &Model,
    nums: &Numbers<S>,
    plan: &PhasePlan,
    tree: &DofTree,
    st: &State<'_, S>,
    ws: &mut Workspace<S>,
    cw: &mut CrbaWorkspace<S>,
    m: &mut [S],
) {
    let root = plan.stance;
    kinematics(model, nums, plan, st, ws);
    let o = ws.motion[root].position;
    S::section(|| "mass matrix: segment inertias about the root's origin".to_string());
    // Each segment's origin relative to the root's (the root's own is zero).
    let relative = |b: SegmentId, ws: &Workspace<S>| (b != root).then(|| ws.motion[b].position - o);
    for step in &plan.kinematics.steps {
        let b = step.segment;
        let r = &ws.motion[b].rotation;
        let rc = r * nums.com[b];
        let c = match relative(b, ws) {
            Some(x) => x + rc,
            None => rc,
        };
        cw.composite[b] = segment_inertia(model, nums, b, c, r);
    }
    composite_inertias(model, plan, cw);
    S::section(|| "mass matrix: motion subspaces".to_string());
    for (i, &(b, k)) in tree.segment.iter().enumerate() {
        let jm = &ws.joints[b];
        cw.subspace[i] = match (model.segments[b].parent, relative(b, ws), &jm.general) {
            // The ground joint: its columns are in the ground frame at the root's origin.
            (None, _, Some(g)) => g.columns[k],
            (Some(p), Some(x), Some(g)) => general_column(&ws.motion[p].rotation, x, g.columns[k]),
            (Some(p), Some(x), None) => {
                let u = ws.motion[p].rotation * jm.axes[k];
                (u, x.cross(&u))
            }
            // Validated: the root's joint to the ground is a general joint.
            _ => (Vector3::zeros(), Vector3::zeros()),
        };
    }
    entries(model, tree, cw, m);
}

#[cfg(test)]
mod tests {
    use nalgebra::{Matrix3, Rotation3, Vector3};

    use super::BaseMap;

    /// `J` of a base map, 6 x 6 (rows: twist linear then angular; columns: translations then
    /// rotations), applied to `x`.
    fn j_times(map: &BaseMap<f64>, x: &[f64; 6]) -> [f64; 6] {
        let t = map.translations * Vector3::new(x[0], x[1], x[2]);
        let r = map.rotations * Vector3::new(x[3], x[4], x[5]);
        [t[0], t[1], t[2], r[0], r[1], r[2]]
    }

    fn jt_times(map: &BaseMap<f64>, y: &[f64; 6]) -> [f64; 6] {
        let t = map.translations.transpose() * Vector3::new(y[0], y[1], y[2]);
        let r = map.rotations.transpose() * Vector3::new(y[3], y[4], y[5]);
        [t[0], t[1], t[2], r[0], r[1], r[2]]
    }

    #[test]
    fn the_base_map_inverts_j_and_its_transpose() {
        // A rotation and the axes of a ZXY sequence in the root's frame: not orthogonal.
        let (a, b, c) = (0.7, -0.4, 1.1);
        let rz = Rotation3::from_axis_angle(&Vector3::z_axis(), a);
        let rx = Rotation3::from_axis_angle(&Vector3::x_axis(), b);
        let ry = Rotation3::from_axis_angle(&Vector3::y_axis(), c);
        let r = (rz * rx * ry).into_inner();
        let rt = r.transpose();
        let axes = [Vector3::z(), rz * Vector3::x(), (rz * rx) * Vector3::y()];
        let e = Matrix3::from_columns(&axes.map(|u| rt * u));
        let map = BaseMap::new(rt, e);
        let x = [0.3, -1.2, 2.5, 0.8, -0.6, 1.9];
        let mut back = j_times(&map, &x);
        map.twist_to_rates(&mut back);
        let mut forces = jt_times(&map, &x);
        map.forces_to_twist(&mut forces);
        for k in 0..6 {
            assert!((back[k] - x[k]).abs() < 1e-14, "J^-1 J x, {k}: {back:?}");
            assert!(
                (forces[k] - x[k]).abs() < 1e-14,
                "J^-T J^T x, {k}: {forces:?}"
            );
        }
    }
}
