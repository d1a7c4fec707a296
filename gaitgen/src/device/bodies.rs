//! Device parts as bodies of their own (seed 001, section 7.2: orthoses as independent bodies):
//! each on a revolute joint, about an axis the device file gives, to a segment of the model or
//! to an earlier body, so that a knee-ankle-foot orthosis is a two-link chain hung from the
//! foot at the orthotic ankle, its upper link on the orthotic knee.
//!
//! A body is described beside a segment of the model (`beside`, the limb segment it runs
//! along): its joint's centre and axis, its centre of mass and its inertia are given in that
//! segment's frame as the model stands at its zero pose (every coordinate 0). At its own angle
//! 0 the body's frame is the `beside` segment's at the zero pose; the joint then moves it
//! about the axis through the centre. So where the device's axes are the anatomical ones, the
//! body follows its segment exactly when its angle is the anatomical joint's, negated (a body
//! hung from the foot turns with the shank relative to the foot); where they are not, the
//! connecting springs ([`super::springs`]) take up the difference, as the seed's misalignment.
//!
//! The bodies join the model as segments with one-DOF general joints (a rotation step about
//! the unit axis), appended after the model's segments and DOFs, so every index of the model
//! keeps its meaning.

use nalgebra::{Matrix3, Vector3};

use super::RigidPart;
use crate::dynamics::forward::floating_plan;
use crate::dynamics::plan::PhasePlan;
use crate::dynamics::rnea::{BodyMotion, State, kinematics};
use crate::dynamics::{Dual, Numbers, Real, Workspace};
use crate::model::{
    Amount, DofOwner, Frame, Function, GeneralJoint, Joint, JointKind, Model, Segment, SegmentId,
    Step, StepKind, Value,
};

/// A rigid body of a device on a revolute joint of its own.
#[derive(Clone, Debug, PartialEq)]
pub struct DeviceBody {
    /// The body's (segment's) name.
    pub name: String,
    /// The name of its joint's DOF (the joint's name too).
    pub dof: String,
    /// What it hangs from: a segment of the model, or (an index past the model's segments) an
    /// earlier body, numbered as the model with the bodies has it.
    pub parent: SegmentId,
    /// The segment of the model its geometry is given beside.
    pub beside: SegmentId,
    /// The joint's centre and unit axis, in the `beside` segment's frame at the zero pose.
    pub joint: [f64; 3],
    pub axis: [f64; 3],
    /// Its mass, centre of mass and inertia, in the same frame.
    pub part: RigidPart,
}

/// A segment's pose at the zero pose: ground <- segment rotation, origin in the ground frame.
pub type Pose = (Matrix3<f64>, Vector3<f64>);

/// A model's floating-phase kinematics in the scalar `S`: every segment's motion at a state,
/// the accelerations zero (what the device's placement, alignment and springs need).
pub struct Kinematics<'m, S: Real> {
    model: &'m Model,
    plan: PhasePlan,
    numbers: Numbers<S>,
    ws: Workspace<S>,
    zeros: Vec<S>,
}

impl<'m, S: Real> Kinematics<'m, S> {
    /// `value` makes the model's numbers scalars; `None` without a floating phase.
    pub fn new(model: &'m Model, value: impl Fn(f64) -> S) -> Option<Kinematics<'m, S>> {
        let (_, plan, _) = floating_plan(model).ok()?;
        Some(Kinematics {
            numbers: Numbers::new(model, |v: Value| value(v.nominal(model))),
            ws: Workspace::new(model),
            zeros: vec![S::zero(); model.dofs.len()],
            model,
            plan,
        })
    }

    /// Every segment's motion at `(q, qd)` (model DOF order).
    pub fn motion(&mut self, q: &[S], qd: &[S]) -> &[BodyMotion<S>] {
        let st = State {
            q,
            qd,
            qdd: &self.zeros,
            sta: S::zero(),
            external: None,
        };
        kinematics(self.model, &self.numbers, &self.plan, &st, &mut self.ws);
        &self.ws.motion
    }
}

/// Every segment's pose with every coordinate 0 (the floating phase's kinematics); `None`
/// without a floating phase.
pub fn zero_pose(model: &Model) -> Option<Vec<Pose>> {
    let mut k = Kinematics::new(model, |x| x)?;
    let zeros = vec![0.0; model.dofs.len()];
    let motion = k.motion(&zeros, &zeros);
    Some(motion.iter().map(|m| (m.rotation, m.position)).collect())
}

/// `point` (in segment `from`'s frame) in segment `to`'s frame, at the zero pose.
pub fn carry_point(pose: &[Pose], from: SegmentId, to: SegmentId, point: [f64; 3]) -> [f64; 3] {
    let (ra, pa) = pose[from];
    let (rb, pb) = pose[to];
    let world = pa + ra * Vector3::from(point);
    let local = rb.transpose() * (world - pb);
    [local.x, local.y, local.z]
}

/// `model` with `bodies` appended as segments (in order, each after its parent), their
/// joints' DOFs after the model's. `pose` is the model's [`zero_pose`].
pub fn append(model: &Model, pose: &[Pose], bodies: &[DeviceBody]) -> Model {
    let mut out = model.clone();
    // The bodies' frames at the zero pose: their `beside` segments'.
    let mut frames: Vec<Pose> = pose.to_vec();
    for body in bodies {
        let id = out.segments.len();
        let (rp, pp) = frames[body.parent];
        let (rb, pb) = pose[body.beside];
        let centre = pb + rb * Vector3::from(body.joint);
        let rotation = rp.transpose() * rb;
        let origin = rp.transpose() * (centre - pp);
        let general = GeneralJoint {
            parent_frame: Frame {
                rotation: std::array::from_fn(|i| std::array::from_fn(|j| rotation[(i, j)])),
                origin: [origin.x, origin.y, origin.z],
            },
            child_frame: Frame {
                rotation: Frame::IDENTITY.rotation,
                origin: body.joint,
            },
            steps: vec![Step {
                kind: StepKind::Rotation,
                axis: body.axis,
                amount: Amount::Dof {
                    dof: 0,
                    function: Function::Identity,
                },
            }],
            dofs: 1,
        };
        let index = out.general_joints.len();
        out.general_joints.push(general);
        let first_dof = out.dofs.len();
        out.dofs.push(crate::model::Dof {
            name: body.dof.clone(),
            owner: DofOwner::Joint {
                segment: id,
                axis: 0,
            },
        });
        let span = out.segments[body.parent].span;
        out.segments[body.parent].children.push(id);
        out.segments.push(Segment {
            name: body.name.clone(),
            parent: Some(body.parent),
            children: Vec::new(),
            mass: Value::Fixed(body.part.mass),
            com: body.part.com.map(Value::Fixed),
            inertia: body.part.inertia.map(|row| row.map(Value::Fixed)),
            joint: Some(Joint {
                name: body.dof.clone(),
                kind: JointKind::General { index, dofs: 1 },
                origin: [Value::Fixed(0.0); 3],
                first_dof,
            }),
            span,
        });
        frames.push((rb, pb));
    }
    out
}

/// The bodies as rigid parts of their `beside` segments, as they lie at the zero pose (what
/// the device weighs on the limb when it follows it exactly: the model with the device
/// embedded, seed 001's section 7.1, which the reference's inverse dynamics is of).
pub fn as_parts(bodies: &[DeviceBody]) -> Vec<super::Attachment> {
    bodies
        .iter()
        .map(|b| super::Attachment {
            segment: b.beside,
            part: b.part,
        })
        .collect()
}

/// The bodies' angles that align a device with the limb: at each pose of the model, those that
/// minimise the connecting springs' potential energy `sum k |d|^2 / 2` (Gauss-Newton on the
/// residuals `sqrt(k) d`, the Jacobian from forward-mode duals through the kinematics). They
/// are the pose a massless device would take; a device's reference motion.
pub struct Aligner<'m> {
    kinematics: Kinematics<'m, Dual>,
    springs: &'m [super::PointSpring],
    dofs: Vec<crate::model::DofId>,
    /// The coordinates and rates as duals (the rates zero).
    q: Vec<Dual>,
    qd: Vec<Dual>,
}

impl<'m> Aligner<'m> {
    /// For `model` (the model with the bodies), its `springs`, the bodies' DOFs `dofs`; `None`
    /// without a floating phase.
    pub fn new(
        model: &'m Model,
        springs: &'m [super::PointSpring],
        dofs: Vec<crate::model::DofId>,
    ) -> Option<Aligner<'m>> {
        let n = model.dofs.len();
        Some(Aligner {
            kinematics: Kinematics::new(model, Dual::constant)?,
            springs,
            dofs,
            q: vec![Dual::constant(0.0); n],
            qd: vec![Dual::constant(0.0); n],
        })
    }

    /// The springs' residuals `sqrt(k) d` at `q`, and their derivative along DOF `along`.
    fn residuals(&mut self, q: &[f64], along: Option<usize>, out: &mut Vec<[f64; 2]>) {
        for (i, x) in self.q.iter_mut().enumerate() {
            *x = Dual(q[i], if Some(i) == along { 1.0 } else { 0.0 });
        }
        let motion = self.kinematics.motion(&self.q, &self.qd);
        out.clear();
        for s in self.springs {
            let (d, ..) = s.state(motion);
            let w = s.stiffness.sqrt();
            out.extend(d.iter().map(|x| [w * x.0, w * x.1]));
        }
    }

    /// The aligned angles at `q` (the model's coordinates; the bodies' entries are the first
    /// guess, and are overwritten). The iterations stop when a step moves no angle by more
    /// than 1e-12 rad, after at most 50. A body no spring holds keeps its guess.
    pub fn align(&mut self, q: &mut [f64]) {
        let k = self.dofs.len();
        if k == 0 || self.springs.is_empty() {
            return;
        }
        let mut r = Vec::new();
        let mut columns: Vec<Vec<f64>> = vec![Vec::new(); k];
        for _ in 0..50 {
            for (j, column) in columns.iter_mut().enumerate() {
                self.residuals(q, Some(self.dofs[j]), &mut r);
                *column = r.iter().map(|x| x[1]).collect();
            }
            let value: Vec<f64> = r.iter().map(|x| x[0]).collect();
            // The normal equations, a little damped so that a body no spring holds stays put.
            let mut a = nalgebra::DMatrix::<f64>::zeros(k, k);
            let mut b = nalgebra::DVector::<f64>::zeros(k);
            for i in 0..k {
                for j in 0..k {
                    a[(i, j)] = columns[i].iter().zip(&columns[j]).map(|(x, y)| x * y).sum();
                }
                b[i] = -columns[i]
                    .iter()
                    .zip(&value)
                    .map(|(x, y)| x * y)
                    .sum::<f64>();
            }
            let scale = (0..k).map(|i| a[(i, i)]).fold(0.0f64, f64::max);
            for i in 0..k {
                a[(i, i)] += 1e-12 * scale + f64::MIN_POSITIVE;
            }
            let Some(step) = a.cholesky().map(|c| c.solve(&b)) else {
                return;
            };
            let mut largest = 0.0f64;
            for (j, &d) in self.dofs.iter().enumerate() {
                if step[j].is_finite() {
                    q[d] += step[j];
                    largest = largest.max(step[j].abs());
                }
            }
            if largest <= 1e-12 {
                return;
            }
        }
    }
}
