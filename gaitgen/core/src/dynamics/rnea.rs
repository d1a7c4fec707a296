//! The recursive Newton-Euler algorithm on the anatomical tree re-rooted at the stance foot.
//!
//! Symbols, per segment `b` (vectors in b's frame unless said otherwise): `R` the joint rotation
//! (parent <- child), `P` the child's origin in the parent frame, `w_j`, `dw_j` the joint's
//! relative angular velocity and acceleration in the parent frame; `w`, `dw` the segment's
//! angular velocity and acceleration, `a` its origin's acceleration minus gravity (the root is
//! given the acceleration `-g`, so every force carries weight), `c` its centre of mass.
//!
//! Kinematics, outwards from the root across each joint:
//!
//! ```text
//! parent -> child:  w_d  = R^T (w_p + w_j)
//!                   dw_d = R^T (dw_p + w_p x w_j + dw_j)
//!                   a_d  = R^T (a_p + dw_p x P + w_p x (w_p x P))
//! child -> parent:  w_p  = R w_d - w_j
//!                   dw_p = R dw_d - (R w_d) x w_j - dw_j
//!                   a_p  = R a_d - dw_p x P - w_p x (w_p x P)
//! ```
//!
//! Kinetics, inwards to the root: each segment's Newton and Euler equations (about its origin,
//! `m a_C` and `I dw + w x I w + c x m a_C`) minus the known loads on it give the one unknown
//! load, at the joint towards the root.
//!
//! Double stance: the inward pass runs to the anatomical root with no ground reaction; what the
//! root's balance leaves is the total ground reaction, which STA shares between the feet in the
//! ground frame. Each share goes back out along its leg (`f_d = R^T f_p`,
//! `n_d = R^T (n_p - P x f_p)`) and is taken off the loads of the joints it passes.

use nalgebra::{Matrix3, Vector3};

use super::Real;
use super::joint::{JointMotion, general_joint, rotation_joint};
use super::plan::{Base, Link, PhasePlan, Share, Traversal};
use super::rollover::{AnklePath, Profile};
use crate::model::{AnkleProfile, CopRule, GroundFrame, JointKind, Model, SegmentId, Value};

/// The model's numbers in the scalar type, per segment (index = segment id).
#[derive(Clone, Debug, PartialEq)]
pub struct Numbers<S: Real> {
    pub gravity: Vector3<S>,
    pub mass: Vec<S>,
    pub com: Vec<Vector3<S>>,
    pub inertia: Vec<Matrix3<S>>,
    /// Joint origin in the parent frame (zero for the root).
    pub origin: Vec<Vector3<S>>,
    /// Per rollover foot, in gaitgen's axes (X right, Y forward, Z up; see
    /// [`GroundFrame::axes`]): the rollover's geometry is written once, for those.
    pub profiles: Vec<Profile<S>>,
}

impl<S: Real> Numbers<S> {
    /// Every [`Value`] of the model through `value` (a constant, or a runtime parameter).
    pub fn new(model: &Model, value: impl Fn(Value) -> S) -> Numbers<S> {
        let v3 = |v: [Value; 3]| Vector3::new(value(v[0]), value(v[1]), value(v[2]));
        // A foot-frame vector's components along gaitgen's axes.
        let ax = model.ground_frame.axes();
        let segs = &model.segments;
        Numbers {
            gravity: Vector3::new(
                S::from_f64(model.gravity[0]),
                S::from_f64(model.gravity[1]),
                S::from_f64(model.gravity[2]),
            ),
            mass: segs.iter().map(|s| value(s.mass)).collect(),
            com: segs.iter().map(|s| v3(s.com)).collect(),
            inertia: segs
                .iter()
                .map(|s| Matrix3::from_fn(|i, j| value(s.inertia[i][j])))
                .collect(),
            origin: segs
                .iter()
                .map(|s| {
                    s.joint
                        .as_ref()
                        .map_or_else(Vector3::zeros, |j| v3(j.origin))
                })
                .collect(),
            profiles: model
                .rollover
                .feet
                .iter()
                .map(|f| match &f.profile {
                    AnkleProfile::Rocker { radius, centre } => Profile::Rocker {
                        radius: value(*radius),
                        centre: v3(ax.map(|a| centre[a])),
                    },
                    AnkleProfile::Polynomial { coeffs } => Profile::Polynomial {
                        coeffs: ax.map(|a| coeffs[a].iter().map(|&c| value(c)).collect()),
                    },
                })
                .collect(),
        }
    }
}

/// A segment's motion.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BodyMotion<S: Real> {
    /// Ground <- segment.
    pub rotation: Matrix3<S>,
    /// The origin in the ground frame.
    pub position: Vector3<S>,
    /// Angular velocity and acceleration, in the segment frame.
    pub w: Vector3<S>,
    pub dw: Vector3<S>,
    /// The origin's velocity, and its acceleration minus gravity, in the segment frame.
    pub v: Vector3<S>,
    pub a: Vector3<S>,
}

impl<S: Real> BodyMotion<S> {
    fn rest() -> BodyMotion<S> {
        BodyMotion {
            rotation: Matrix3::identity(),
            position: Vector3::zeros(),
            w: Vector3::zeros(),
            dw: Vector3::zeros(),
            v: Vector3::zeros(),
            a: Vector3::zeros(),
        }
    }
}

/// A force and a moment. As an input or a ground reaction: in the ground frame, the moment
/// about the ground origin.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Wrench<S: Real> {
    pub force: Vector3<S>,
    pub moment: Vector3<S>,
}

impl<S: Real> Wrench<S> {
    pub fn zero() -> Wrench<S> {
        Wrench {
            force: Vector3::zeros(),
            moment: Vector3::zeros(),
        }
    }

    /// A force applied at a point, with a free torque (all in one frame), as OpenSim's
    /// `ExternalForce` gives a load: its wrench about the frame's origin,
    /// `point x force + torque`.
    pub fn applied(force: Vector3<S>, point: Vector3<S>, torque: Vector3<S>) -> Wrench<S> {
        Wrench {
            force,
            moment: point.cross(&force) + torque,
        }
    }
}

/// The values of one measured load of a floating phase, all in the ground frame: the force
/// (x, y, z; N), its point of application (x, y, z; m) and a free torque (x, y, z; N m).
pub const LOAD_VALUES: usize = 9;

/// The external wrenches of measured loads, one per segment of the model (`segments` of
/// them): load `i` ([`LOAD_VALUES`] values: force, point, torque) on segment `loaded[i]`, as
/// [`Wrench::applied`], summed where a segment takes several; zero on every other segment.
pub fn measured_wrenches<S: Real>(
    segments: usize,
    loaded: &[SegmentId],
    loads: &[[S; LOAD_VALUES]],
) -> Vec<Wrench<S>> {
    let mut external = vec![Wrench::zero(); segments];
    measured_wrenches_into(loaded, loads, |x| x, &mut external);
    external
}

/// [`measured_wrenches`] into `external` (one per segment, all overwritten), each load value
/// taken into the scalar type by `value`; allocates nothing.
pub fn measured_wrenches_into<S: Real, T: Copy>(
    loaded: &[SegmentId],
    loads: &[[T; LOAD_VALUES]],
    value: impl Fn(T) -> S,
    external: &mut [Wrench<S>],
) {
    external.fill(Wrench::zero());
    for (&b, v) in loaded.iter().zip(loads) {
        let v3 = |i: usize| Vector3::new(value(v[i]), value(v[i + 1]), value(v[i + 2]));
        let load = Wrench::applied(v3(0), v3(3), v3(6));
        let w = &mut external[b];
        w.force += load.force;
        w.moment += load.moment;
    }
}

/// The ground's load on one foot, in the ground frame.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct GroundReaction<S: Real> {
    pub force: Vector3<S>,
    /// About the ground origin.
    pub moment: Vector3<S>,
    /// Centre of pressure on the ground plane (x, y); zero for an unloaded foot.
    pub cop: [S; 2],
    /// The vertical moment about the centre of pressure.
    pub free_moment: S,
}

impl<S: Real> GroundReaction<S> {
    fn zero() -> GroundReaction<S> {
        GroundReaction {
            force: Vector3::zeros(),
            moment: Vector3::zeros(),
            cop: [S::zero(); 2],
            free_moment: S::zero(),
        }
    }

    /// The centre of pressure on the ground plane of `frame` (through the origin, normal to
    /// its up axis), its coordinates in the order of [`GroundFrame::plane`].
    fn from_wrench(w: Wrench<S>, frame: GroundFrame) -> GroundReaction<S> {
        let ax = frame.axes();
        // In gaitgen's axes (a permutation: no arithmetic).
        let (f, m) = (ax.map(|a| w.force[a]), ax.map(|a| w.moment[a]));
        // Moment about (x, y, 0): m - (x, y, 0) x f; its horizontal part vanishes at the COP.
        let x = -S::div_if_loaded(m[1], f[2]);
        let y = S::div_if_loaded(m[0], f[2]);
        GroundReaction {
            force: w.force,
            moment: w.moment,
            cop: if ax[0] < ax[1] { [x, y] } else { [y, x] },
            free_moment: m[2] - (x * f[1] - y * f[0]),
        }
    }
}

/// The results of one evaluation.
#[derive(Clone, Debug, PartialEq)]
pub struct Output<S: Real> {
    /// Per segment: the force and moment its anatomical parent exerts on it at its origin, in
    /// its frame (zero for the root).
    pub joint_force: Vec<Vector3<S>>,
    pub joint_moment: Vec<Vector3<S>>,
    /// Per rollover foot; zero for a foot not on the ground.
    pub ground: Vec<GroundReaction<S>>,
    /// Generalised force per DOF.
    pub tau: Vec<S>,
    /// Double stance: what the anatomical root's Newton and Euler equations leave over (force and
    /// moment about its origin, in its frame); zero up to rounding. Zero in single stance.
    pub residual: Wrench<S>,
}

impl<S: Real> Output<S> {
    pub fn new(model: &Model) -> Output<S> {
        let n = model.segments.len();
        Output {
            joint_force: vec![Vector3::zeros(); n],
            joint_moment: vec![Vector3::zeros(); n],
            ground: vec![GroundReaction::zero(); model.rollover.feet.len()],
            tau: vec![S::zero(); model.dofs.len()],
            residual: Wrench::zero(),
        }
    }
}

/// Joint and segment state of one evaluation, kept for the outputs and for inspection.
#[derive(Clone, Debug, PartialEq)]
pub struct Workspace<S: Real> {
    /// Per segment (the root's is the identity at rest).
    pub joints: Vec<JointMotion<S>>,

    pub motion: Vec<BodyMotion<S>>,
    /// The stance foot's ankle path at the current angle.
    pub ankle: AnklePath<S>,
    /// Per segment: what its Newton and Euler equations demand of the loads on it, less the
    /// external and known ground loads (force; moment about its origin; segment frame).
    pub demand: Vec<(Vector3<S>, Vector3<S>)>,
    /// The distributed method ([`inverse_dynamics_distributed`]): per segment, the share of
    /// the total external load it was given (ground frame, moment about the ground origin).
    pub shared: Vec<Wrench<S>>,
    /// The distributed method: the common correction of the centres of pressure (ground
    /// frame, on the ground plane).
    pub correction: Vector3<S>,
}

impl<S: Real> Workspace<S> {
    pub fn new(model: &Model) -> Workspace<S> {
        let n = model.segments.len();
        let rest = JointMotion::rest();
        Workspace {
            joints: vec![rest; n],
            motion: vec![BodyMotion::rest(); n],
            ankle: AnklePath {
                position: Vector3::zeros(),
                d1: Vector3::zeros(),
                d2: Vector3::zeros(),
            },
            demand: vec![(Vector3::zeros(), Vector3::zeros()); n],
            shared: vec![Wrench::zero(); n],
            correction: Vector3::zeros(),
        }
    }
}

/// The motion of the model: generalised coordinates, velocities and accelerations (index = DOF),
/// the STA of double stance, and optional external wrenches per segment (ground frame, moment
/// about the ground origin).
#[derive(Clone, Copy, Debug)]
pub struct State<'a, S: Real> {
    pub q: &'a [S],
    pub qd: &'a [S],
    pub qdd: &'a [S],
    pub sta: S,
    pub external: Option<&'a [Wrench<S>]>,
}

/// Joint motions, then segment motions outwards from the stance foot.
pub fn kinematics<S: Real>(
    model: &Model,
    nums: &Numbers<S>,
    plan: &PhasePlan,
    st: &State<'_, S>,
    ws: &mut Workspace<S>,
) {
    let trav: &Traversal = &plan.kinematics;
    let rollover = match plan.base {
        Base::Rollover { foot } => Some(rollover_ankle(model, nums, plan.stance, foot, st, ws)),
        Base::Floating => None,
    };
    for step in &trav.steps {
        let b = step.segment;
        // The joint crossed, computed where it is used (every joint is crossed once).
        let crossed = match step.link {
            Link::Root => None,
            Link::FromParent => Some(b),
            Link::FromChild(k) => Some(k),
        };
        if let Some(j) = crossed {
            joint_motion(model, nums, j, st, ws);
        }
        S::section(|| format!("kinematics: `{}`", model.segments[b].name));
        ws.motion[b] = match step.link {
            Link::Root => match rollover {
                Some(sin_cos) => rollover_root(model, nums, sin_cos, st, ws),
                None => floating_root(model, nums, b, st, ws),
            },
            Link::FromParent => {
                let p = ws.motion[model.segments[b].parent.expect("has a parent")];
                let jm = &ws.joints[b];
                let pos = jm.position;
                let rt = jm.rotation.transpose();
                // In the order of the fields (the generated code's order follows it).
                let rotation = p.rotation * jm.rotation;
                let position = p.position + p.rotation * pos;
                let w = rt * (p.w + jm.w);
                let dw = rt * (p.dw + p.w.cross(&jm.w) + jm.dw);
                let mut v = p.v + p.w.cross(&pos);
                if let Some(g) = &jm.general {
                    // The origin's own motion in the parent.
                    v += g.v;
                }
                let v = rt * v;
                let mut a = p.a + p.dw.cross(&pos) + p.w.cross(&p.w.cross(&pos));
                if let Some(g) = &jm.general {
                    // Its acceleration, and the Coriolis term.
                    a += p.w.cross(&g.v) * S::from_f64(2.0) + g.a;
                }
                BodyMotion {
                    rotation,
                    position,
                    w,
                    dw,
                    v,
                    a: rt * a,
                }
            }
            Link::FromChild(k) => {
                let d = ws.motion[k];
                let jm = &ws.joints[k];
                let pos = jm.position;
                let rot = jm.rotation;
                let rwd = rot * d.w;
                let w = rwd - jm.w;
                let dw = rot * d.dw - rwd.cross(&jm.w) - jm.dw;
                let rotation = d.rotation * rot.transpose();
                let position = d.position - rotation * pos;
                let mut v = rot * d.v - w.cross(&pos);
                if let Some(g) = &jm.general {
                    v -= g.v;
                }
                let mut a = rot * d.a - dw.cross(&pos) - w.cross(&w.cross(&pos));
                if let Some(g) = &jm.general {
                    a -= w.cross(&g.v) * S::from_f64(2.0) + g.a;
                }
                BodyMotion {
                    rotation,
                    position,
                    w,
                    dw,
                    v,
                    a,
                }
            }
        };
    }
}

/// The stance foot's rollover angle: its sine and cosine, and the ankle's path at it (kept).
fn rollover_ankle<S: Real>(
    model: &Model,
    nums: &Numbers<S>,
    stance: usize,
    foot: usize,
    st: &State<'_, S>,
    ws: &mut Workspace<S>,
) -> (S, S) {
    let t = st.q[model.rollover.dof];
    S::section(|| format!("rollover: `{}` on the ground", model.segments[stance].name));
    let (s, c) = t.sin_cos();
    let path = nums.profiles[foot].ankle(t, (s, c));
    let ground = |v: Vector3<S>| to_ground_axes(model.ground_frame, v);
    ws.ankle = AnklePath {
        position: ground(path.position),
        d1: ground(path.d1),
        d2: ground(path.d2),
    };
    (s, c)
}

/// A vector of gaitgen's axes in the ground frame's (a permutation: no arithmetic).
fn to_ground_axes<S: Real>(frame: GroundFrame, v: Vector3<S>) -> Vector3<S> {
    let ax = frame.axes();
    let mut w = v;
    for k in 0..3 {
        w[ax[k]] = v[k];
    }
    w
}

/// The stance foot's motion on the ground through its rollover joint: a rotation about the
/// ground's lateral axis (gaitgen's X, OpenSim's Z) by the rollover DOF, the ankle on the
/// foot's profile.
fn rollover_root<S: Real>(
    model: &Model,
    nums: &Numbers<S>,
    (s, c): (S, S),
    st: &State<'_, S>,
    ws: &Workspace<S>,
) -> BodyMotion<S> {
    let dof = model.rollover.dof;
    let (dt, ddt) = (st.qd[dof], st.qdd[dof]);
    let ankle = ws.ankle;
    let (o, l) = (S::zero(), S::one());
    // R_X(t) in gaitgen's axes, moved to the ground's: entry (ax[i], ax[j]) is R_X's (i, j).
    let rx = Matrix3::new(l, o, o, o, c, -s, o, s, c);
    let ax = model.ground_frame.axes();
    let mut rotation = rx;
    for i in 0..3 {
        for j in 0..3 {
            rotation[(ax[i], ax[j])] = rx[(i, j)];
        }
    }
    let rt = rotation.transpose();
    let ex = to_ground_axes(model.ground_frame, Vector3::new(l, o, o));
    BodyMotion {
        rotation,
        position: ankle.position,
        w: ex * dt,
        dw: ex * ddt,
        v: rt * (ankle.d1 * dt),
        a: rt * (ankle.d2 * (dt * dt) + ankle.d1 * ddt - nums.gravity),
    }
}

/// The anatomical root's motion through the floating base: its origin at the three
/// translation DOFs (ground frame), its orientation by the rotation DOFs. The base's rotation
/// and relative motion are kept as the root's joint motion (parent: the ground).
fn floating_root<S: Real>(
    model: &Model,
    nums: &Numbers<S>,
    root: usize,
    st: &State<'_, S>,
    ws: &mut Workspace<S>,
) -> BodyMotion<S> {
    let Some(base) = model.floating.as_ref() else {
        // Validated: without a floating base, the root has a (general) joint to the ground,
        // which stands still with the acceleration -g.
        joint_motion(model, nums, root, st, ws);
        let jm = &ws.joints[root];
        let rt = jm.rotation.transpose();
        let (v, a) = match &jm.general {
            Some(g) => (g.v, g.a),
            None => (Vector3::zeros(), Vector3::zeros()),
        };
        return BodyMotion {
            rotation: jm.rotation,
            position: jm.position,
            w: rt * jm.w,
            dw: rt * jm.dw,
            v: rt * v,
            a: rt * (a - nums.gravity),
        };
    };
    S::section(|| format!("floating base `{}`", base.name));
    let d = base.first_dof;
    let v3 = |x: &[S]| Vector3::new(x[d], x[d + 1], x[d + 2]);
    let r = d + 3..d + 6;
    let jm = rotation_joint(
        &base.rotation,
        Vector3::zeros(),
        &st.q[r.clone()],
        &st.qd[r.clone()],
        &st.qdd[r],
    );
    let rt = jm.rotation.transpose();
    let motion = BodyMotion {
        rotation: jm.rotation,
        position: v3(st.q),
        w: rt * jm.w,
        dw: rt * jm.dw,
        v: rt * v3(st.qd),
        a: rt * (v3(st.qdd) - nums.gravity),
    };
    ws.joints[root] = jm;
    motion
}

/// The rotation and relative motion of the joint of segment `b`.
fn joint_motion<S: Real>(
    model: &Model,
    nums: &Numbers<S>,
    b: usize,
    st: &State<'_, S>,
    ws: &mut Workspace<S>,
) {
    let Some(j) = &model.segments[b].joint else {
        return;
    };
    S::section(|| {
        format!(
            "joint `{}`: rotation, relative angular velocity and acceleration",
            j.name
        )
    });
    let r = j.dofs();
    match j.kind {
        JointKind::Rotation(axes) => {
            ws.joints[b] = rotation_joint(
                &axes,
                nums.origin[b],
                &st.q[r.clone()],
                &st.qd[r.clone()],
                &st.qdd[r],
            );
        }
        JointKind::General { index, .. } => {
            ws.joints[b] = general_joint(
                &model.general_joints[index],
                &model.splines,
                &st.q[r.clone()],
                &st.qd[r.clone()],
                &st.qdd[r],
            );
        }
    }
}

/// What segment `b`'s Newton and Euler equations demand of the loads on it, less external
/// wrenches: force, and moment about its origin, in its frame.
fn demand<S: Real>(
    model: &Model,
    nums: &Numbers<S>,
    b: usize,
    st: &State<'_, S>,
    ws: &mut Workspace<S>,
) {
    S::section(|| format!("equations of motion: `{}`", model.segments[b].name));
    let m = &ws.motion[b];
    let c = nums.com[b];
    let ma = (m.a + m.dw.cross(&c) + m.w.cross(&m.w.cross(&c))) * nums.mass[b];
    let i = &nums.inertia[b];
    let mut n = i * m.dw + m.w.cross(&(i * m.w)) + c.cross(&ma);
    let mut f = ma;
    if let Some(ext) = st.external {
        let (fe, ne) = to_segment(m, &ext[b]);
        f -= fe;
        n -= ne;
    }
    ws.demand[b] = (f, n);
}

/// A wrench given in the ground frame about the ground origin, as force and moment about the
/// segment's origin in the segment frame.
fn to_segment<S: Real>(m: &BodyMotion<S>, w: &Wrench<S>) -> (Vector3<S>, Vector3<S>) {
    let rt = m.rotation.transpose();
    (rt * w.force, rt * (w.moment - m.position.cross(&w.force)))
}

/// The inverse: force and moment about the segment origin, in the segment frame, to the ground
/// frame about the ground origin.
fn to_ground<S: Real>(m: &BodyMotion<S>, f: Vector3<S>, n: Vector3<S>) -> Wrench<S> {
    let force = m.rotation * f;
    Wrench {
        force,
        moment: m.rotation * n + m.position.cross(&force),
    }
}

/// Loads inwards to the kinetic root, ground reactions, generalised forces.
///
/// Single stance: the inward pass ends at the stance foot, whose ground reaction is what its
/// balance leaves. Double stance: the inward pass ends at the anatomical root with no ground
/// reaction yet, so what the root's balance leaves is the whole body's demand (the total
/// ground reaction, in the root's frame about its origin); in the ground frame it is shared
/// between the feet by STA, and each foot's share is carried back out along its leg, taken off
/// the loads of the joints between the root and that foot. That is the same as computing each
/// leg upwards from its own foot (the loads are linear in the foot's ground reaction) and
/// needs the world pose of the root alone, not of every segment.
pub fn kinetics<S: Real>(
    model: &Model,
    nums: &Numbers<S>,
    plan: &PhasePlan,
    st: &State<'_, S>,
    ws: &mut Workspace<S>,
    out: &mut Output<S>,
) {
    inward(model, nums, plan, st, ws, out);
    generalised_forces(model, plan, st.external, ws, out);
}

/// The inward pass: every joint's load, the ground reactions of the stance feet, the residual.
fn inward<S: Real>(
    model: &Model,
    nums: &Numbers<S>,
    plan: &PhasePlan,
    st: &State<'_, S>,
    ws: &mut Workspace<S>,
    out: &mut Output<S>,
) {
    for g in out.ground.iter_mut() {
        *g = GroundReaction::zero();
    }
    if plan.base != Base::Floating {
        // The root's joint to the ground, if any, carries nothing in a stance phase.
        let root = model.root();
        out.joint_force[root] = Vector3::zeros();
        out.joint_moment[root] = Vector3::zeros();
    }
    // Inwards: each segment's unknown load is its demand less the loads already known on it.
    for step in plan.kinetics.steps.iter().rev() {
        let b = step.segment;
        let seg = &model.segments[b];
        demand(model, nums, b, st, ws);
        S::section(|| format!("kinetics: balance of `{}`", seg.name));
        let (mut f, mut n) = ws.demand[b];
        if !matches!(step.link, Link::FromParent) && seg.parent.is_some() {
            f -= out.joint_force[b];
            n -= out.joint_moment[b];
        }
        for &c in &seg.children {
            if step.link == Link::FromChild(c) {
                continue;
            }
            let rot = &ws.joints[c].rotation;
            let fc = rot * out.joint_force[c];
            f += fc;
            n += rot * out.joint_moment[c] + ws.joints[c].position.cross(&fc);
        }
        match step.link {
            Link::FromParent => {
                out.joint_force[b] = f;
                out.joint_moment[b] = n;
            }
            Link::FromChild(k) => {
                let rt = ws.joints[k].rotation.transpose();
                out.joint_force[k] = -(rt * f);
                out.joint_moment[k] = rt * (ws.joints[k].position.cross(&f) - n);
            }
            Link::Root => match plan.kinetic_root_foot {
                None if plan.base == Base::Floating => {
                    out.residual = Wrench {
                        force: f,
                        moment: n,
                    };
                    if seg.joint.is_some() {
                        // The root's joint to the ground carries it.
                        out.joint_force[b] = f;
                        out.joint_moment[b] = n;
                    }
                }
                Some(foot) => {
                    out.residual = Wrench::zero();
                    out.ground[foot] = GroundReaction::from_wrench(
                        to_ground(&ws.motion[b], f, n),
                        model.ground_frame,
                    );
                }
                None => {
                    out.residual = Wrench {
                        force: f,
                        moment: n,
                    }
                }
            },
        }
    }
    if !plan.shared.is_empty() {
        share_ground_reaction(model, nums, plan, st, ws, out);
    }
}

/// Generalised forces from the joints' loads; a floating phase's loaded feet report `loads`
/// (per segment) as their ground reactions.
fn generalised_forces<S: Real>(
    model: &Model,
    plan: &PhasePlan,
    loads: Option<&[Wrench<S>]>,
    ws: &Workspace<S>,
    out: &mut Output<S>,
) {
    S::section(|| "generalised forces".to_string());
    // Generalised forces: joint moments on the joint axes; the rollover's from the stance
    // foot's ground reaction, through the ankle's path.
    let ground_joint = model.segments[model.root()]
        .joint
        .is_some()
        .then(|| model.root());
    for (b, j) in model.joints() {
        if Some(b) == ground_joint && plan.base != Base::Floating {
            // A stance phase leaves the root's joint to the ground idle.
            for d in j.dofs() {
                out.tau[d] = S::zero();
            }
            continue;
        }
        let jm = &ws.joints[b];
        let moment_in_parent = jm.rotation * out.joint_moment[b];
        match &jm.general {
            None => {
                for (k, d) in j.dofs().enumerate() {
                    out.tau[d] = jm.axes[k].dot(&moment_in_parent);
                }
            }
            Some(g) => {
                // The motion subspace's columns applied to the joint's wrench at the child's
                // origin, in the parent frame.
                let force_in_parent = jm.rotation * out.joint_force[b];
                for (k, d) in j.dofs().enumerate() {
                    let (ang, lin) = &g.columns[k];
                    out.tau[d] = ang.dot(&moment_in_parent) + lin.dot(&force_in_parent);
                }
            }
        }
    }
    match plan.base {
        Base::Rollover { foot } => {
            // A stance phase leaves the floating base idle.
            if let Some(base) = &model.floating {
                for d in base.dofs() {
                    out.tau[d] = S::zero();
                }
            }
            let g = out.ground[foot];
            let ankle_moment = g.moment - ws.motion[plan.stance].position.cross(&g.force);
            let lateral = model.ground_frame.axes()[0];
            out.tau[model.rollover.dof] = g.force.dot(&ws.ankle.d1) + ankle_moment[lateral];
        }
        Base::Floating => floating_forces(model, plan, loads, ws, out),
    }
}

/// Floating phase: the measured loads on the feet reported as their ground reactions, the
/// rollover DOF idle, and the floating base's generalised forces (the residuals): the load the
/// base supplies to the root, its force along the ground axes and its moment about the root's
/// origin on the rotation axes.
fn floating_forces<S: Real>(
    model: &Model,
    plan: &PhasePlan,
    loads: Option<&[Wrench<S>]>,
    ws: &Workspace<S>,
    out: &mut Output<S>,
) {
    if let Some(ext) = loads {
        for &b in &plan.loaded {
            if let Some(foot) = model.rollover.foot_index(b) {
                out.ground[foot] = GroundReaction::from_wrench(ext[b], model.ground_frame);
            }
        }
    }
    out.tau[model.rollover.dof] = S::zero();
    let Some(base) = &model.floating else {
        return;
    };
    let jm = &ws.joints[plan.stance];
    let force = jm.rotation * out.residual.force;
    let moment = jm.rotation * out.residual.moment;
    let d = base.first_dof;
    for k in 0..3 {
        out.tau[d + k] = force[k];
        out.tau[d + 3 + k] = jm.axes[k].dot(&moment);
    }
}

/// Double stance, after the inward pass: the root's residual (the whole body's demand) to the
/// ground frame, shared by STA, each share carried out along its leg to its foot. The root's
/// residual keeps what the shares leave of the demand (zero but for rounding).
///
/// [`CopRule::Total`]: each foot takes its share `s_i` of the total force `F` and of its moment
/// `M` about the ground origin, so both have the total's centre of pressure. `ContactPoints`:
/// foot `i` takes `s_i (M + d_i x F)` with `d_0 = s_1 (p_0 - p_1)`, `d_1 = s_0 (p_1 - p_0)`,
/// `p_i` its contact point (its rocker's centre on the ground plane), so its centre of pressure
/// is `p_i` plus the common offset of the total's from `s_0 p_0 + s_1 p_1`, and the shares
/// still add up to the total (`s_0 d_0 + s_1 d_1 = 0`).
fn share_ground_reaction<S: Real>(
    model: &Model,
    nums: &Numbers<S>,
    plan: &PhasePlan,
    st: &State<'_, S>,
    ws: &Workspace<S>,
    out: &mut Output<S>,
) {
    let root = plan.kinetics.root();
    S::section(|| "double stance: total ground reaction, shared by STA".to_string());
    let m = &ws.motion[root];
    let total = to_ground(m, out.residual.force, out.residual.moment);
    let share_of = |foot: &Share| {
        if foot.takes_sta {
            st.sta
        } else {
            S::one() - st.sta
        }
    };
    // Contact points: each share's arm from the common centre of pressure to its own.
    let arms = match (plan.cop, plan.shared.as_slice()) {
        (CopRule::ContactPoints, [a, b]) => {
            S::section(|| "double stance: the feet's contact points".to_string());
            let delta = contact_point(model, nums, ws, a) - contact_point(model, nums, ws, b);
            Some([delta * share_of(b), -(delta * share_of(a))])
        }
        _ => None,
    };
    for (k, foot) in plan.shared.iter().enumerate() {
        let share = share_of(foot);
        let moment = match &arms {
            None => total.moment,
            Some(d) => total.moment + d[k].cross(&total.force),
        };
        let g = Wrench {
            force: total.force * share,
            moment: moment * share,
        };
        out.ground[foot.index] = GroundReaction::from_wrench(g, model.ground_frame);
        S::section(|| {
            format!(
                "double stance: the share of `{}` out along its leg",
                model.segments[foot.foot].name
            )
        });
        // The share on the root, then at each joint out to the foot (force, and moment about
        // the segment's origin, in its frame): the part of the joint's load the foot carries.
        carry_out(m, &g, &foot.path, ws, out);
    }
}

/// An external load `w` (ground frame, moment about the ground origin) on the segment at the
/// end of `path` (the segments from the kinetic root, whose motion is `m`, out to it), taken
/// off the root's residual and off the load of every joint it passes: the part of each joint's
/// load the external one carries.
fn carry_out<S: Real>(
    m: &BodyMotion<S>,
    w: &Wrench<S>,
    path: &[SegmentId],
    ws: &Workspace<S>,
    out: &mut Output<S>,
) {
    let (mut f, mut n) = to_segment(m, w);
    out.residual.force -= f;
    out.residual.moment -= n;
    for &b in path {
        let rt = ws.joints[b].rotation.transpose();
        n = rt * (n - ws.joints[b].position.cross(&f));
        f = rt * f;
        out.joint_force[b] -= f;
        out.joint_moment[b] -= n;
    }
}

/// A supporting foot's contact point: its rocker's centre, on the ground plane (up = 0). (A
/// polynomial profile, which validation refuses with contact points, gives its origin's.)
fn contact_point<S: Real>(
    model: &Model,
    nums: &Numbers<S>,
    ws: &Workspace<S>,
    foot: &Share,
) -> Vector3<S> {
    let m = &ws.motion[foot.foot];
    let mut c = match &nums.profiles[foot.index] {
        Profile::Rocker { centre, .. } => {
            m.position + m.rotation * to_ground_axes(model.ground_frame, *centre)
        }
        Profile::Polynomial { .. } => m.position,
    };
    c[model.ground_frame.axes()[2]] = S::zero();
    c
}

/// A floating phase by the distributed method (seed 001, section 4, after its reference 11,
/// Lugris et al. 2013): the external loads the motion needs, shared between the segments in
/// the proportion of the measured loads `st.external` (per segment; ground frame, moment about
/// the ground origin).
///
/// The inward pass without external loads leaves at the root the total external wrench the
/// motion needs, `F` and `M` (about the ground origin). Let `f_b`, `m_b` be segment `b`'s
/// measured load and `L = Σ_b f_b·up` the measured vertical force. Segment `b` takes the force
/// `s_b F`, `s_b = f_b·up / L`; its centre of pressure (on the ground plane) is its measured one
/// `c_b = up × m_b / (f_b·up)` moved by a correction `d` common to all, chosen so that the
/// moments add up to `M`: `d = c - Σ_b s_b c_b`, `c = up × M / (F·up)` the total's centre of
/// pressure; and it takes the share `s_b T` of the total's free moment `T = up·(M - c × F)`.
/// (`s_b c_b = up × m_b / L` needs no division by a segment's own force, so a segment without a
/// load, `f_b = m_b = 0`, takes nothing.) Each share is carried out along the joints from the
/// root to its segment, and the residual (the base's six generalised forces) is what the
/// shares leave of the total: zero but for rounding. With no vertical load measured (`L` = 0)
/// nothing is applied and the residuals stay. A set that counts as unloaded (`gaitgen id`: a
/// vertical force of 20 N or less) is passed as zero.
///
/// The shares are in [`Workspace::shared`], `d` in [`Workspace::correction`]; a loaded foot's
/// ground reaction is its share.
pub fn inverse_dynamics_distributed<S: Real>(
    model: &Model,
    nums: &Numbers<S>,
    plan: &PhasePlan,
    st: &State<'_, S>,
    ws: &mut Workspace<S>,
    out: &mut Output<S>,
) {
    kinematics(model, nums, plan, st, ws);
    let unloaded = State {
        external: None,
        ..*st
    };
    inward(model, nums, plan, &unloaded, ws, out);
    let mut shared = std::mem::take(&mut ws.shared);
    match (plan.base, st.external) {
        (Base::Floating, Some(measured)) => {
            distribute(model, plan, measured, ws, &mut shared, out);
        }
        _ => {
            shared.fill(Wrench::zero());
            ws.correction = Vector3::zeros();
        }
    }
    generalised_forces(model, plan, Some(&shared), ws, out);
    ws.shared = shared;
}

/// After the inward pass without loads: the total shared as [`inverse_dynamics_distributed`]
/// says into `shared`, each share carried out along its path.
fn distribute<S: Real>(
    model: &Model,
    plan: &PhasePlan,
    measured: &[Wrench<S>],
    ws: &mut Workspace<S>,
    shared: &mut [Wrench<S>],
    out: &mut Output<S>,
) {
    let root = plan.kinetics.root();
    S::section(|| "distributed: the total external load the motion needs".to_string());
    let total = to_ground(&ws.motion[root], out.residual.force, out.residual.moment);
    // In gaitgen's axes (x lateral, y forward, z up): a permutation that keeps cross products.
    let ax = model.ground_frame.axes();
    let view = |v: &Vector3<S>| ax.map(|a| v[a]);
    let back = |v: [S; 3]| {
        let mut w = Vector3::zeros();
        for (j, &a) in ax.iter().enumerate() {
            w[a] = v[j];
        }
        w
    };
    let (big_f, big_m) = (view(&total.force), view(&total.moment));
    let load = measured
        .iter()
        .fold(S::zero(), |sum, w| sum + view(&w.force)[2]);
    // Per segment its share `s_b` and `s_b c_b`, and their sum.
    let mut mean = [S::zero(), S::zero()];
    for (b, w) in measured.iter().enumerate() {
        let (f, m) = (view(&w.force), view(&w.moment));
        let share = S::div_if_loaded(f[2], load);
        let arm = [-S::div_if_loaded(m[1], load), S::div_if_loaded(m[0], load)];
        mean = [mean[0] + arm[0], mean[1] + arm[1]];
        shared[b] = Wrench {
            force: Vector3::new(share, arm[0], arm[1]),
            moment: Vector3::zeros(),
        };
    }
    let cop = [
        -S::div_if_loaded(big_m[1], big_f[2]),
        S::div_if_loaded(big_m[0], big_f[2]),
    ];
    let d = [cop[0] - mean[0], cop[1] - mean[1]];
    let free = big_m[2] - (cop[0] * big_f[1] - cop[1] * big_f[0]);
    ws.correction = back([d[0], d[1], S::zero()]);
    let m = ws.motion[root];
    for (b, w) in shared.iter_mut().enumerate() {
        S::section(|| {
            format!(
                "distributed: the share of `{}` out along its joints",
                model.segments[b].name
            )
        });
        let (share, arm) = (w.force[0], [w.force[1], w.force[2]]);
        // `s_b (c_b + d)` x `F`, plus the share of the free moment, about the ground origin.
        let p = [arm[0] + d[0] * share, arm[1] + d[1] * share];
        let force = [big_f[0] * share, big_f[1] * share, big_f[2] * share];
        let moment = [
            p[1] * big_f[2],
            -(p[0] * big_f[2]),
            p[0] * big_f[1] - p[1] * big_f[0] + share * free,
        ];
        *w = Wrench {
            force: back(force),
            moment: back(moment),
        };
        carry_out(&m, w, &plan.paths[b], ws, out);
    }
    if model.segments[root].joint.is_some() {
        // The root's joint to the ground carries the residual.
        out.joint_force[root] = out.residual.force;
        out.joint_moment[root] = out.residual.moment;
    }
}

/// An inverse dynamics of a phase: [`inverse_dynamics`], [`inverse_dynamics_distributed`].
pub type Solver<S> =
    fn(&Model, &Numbers<S>, &PhasePlan, &State<'_, S>, &mut Workspace<S>, &mut Output<S>);

/// Kinematics then kinetics.
pub fn inverse_dynamics<S: Real>(
    model: &Model,
    nums: &Numbers<S>,
    plan: &PhasePlan,
    st: &State<'_, S>,
    ws: &mut Workspace<S>,
    out: &mut Output<S>,
) {
    kinematics(model, nums, plan, st, ws);
    kinetics(model, nums, plan, st, ws, out);
}
