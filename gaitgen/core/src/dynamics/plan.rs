//! The order and direction in which a phase visits the segments.
//!
//! The anatomical tree never changes; a phase picks the root the kinematics start from (the
//! stance foot) and the root the kinetics end at (the stance foot in single stance, the
//! anatomical root in double stance, whose balance gives the total ground reaction that STA
//! splits between the feet). A [`Traversal`] lists every segment once, root first, each reached
//! from a neighbour nearer the root through one anatomical joint, crossed either
//! proximal-to-distal or back.

use crate::model::{CopRule, Model, SegmentId};
use crate::spec::PhaseKind;

/// How a segment is reached from its neighbour nearer the root.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Link {
    /// The root itself.
    Root,
    /// From its anatomical parent, across its own joint (swing leg, upper body).
    FromParent,
    /// From one of its anatomical children, across that child's joint (stance leg).
    FromChild(SegmentId),
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Step {
    pub segment: SegmentId,
    pub link: Link,
}

/// Every segment once, root first; each step's neighbour nearer the root comes earlier.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Traversal {
    pub steps: Vec<Step>,
}

impl Traversal {
    /// Depth first from `root`: the parent first, then the children in segment order.
    pub fn rooted_at(model: &Model, root: SegmentId) -> Traversal {
        let mut steps = Vec::with_capacity(model.segments.len());
        let mut stack = vec![Step {
            segment: root,
            link: Link::Root,
        }];
        while let Some(step) = stack.pop() {
            let seg = &model.segments[step.segment];
            let came_from = match step.link {
                Link::Root => None,
                Link::FromParent => seg.parent,
                Link::FromChild(c) => Some(c),
            };
            steps.push(step);
            let mut next = Vec::new();
            if let Some(p) = seg.parent.filter(|p| Some(*p) != came_from) {
                next.push(Step {
                    segment: p,
                    link: Link::FromChild(step.segment),
                });
            }
            for &c in seg.children.iter().filter(|c| Some(**c) != came_from) {
                next.push(Step {
                    segment: c,
                    link: Link::FromParent,
                });
            }
            stack.extend(next.into_iter().rev());
        }
        Traversal { steps }
    }

    pub fn root(&self) -> SegmentId {
        self.steps[0].segment
    }
}

/// What joins the kinematic root to the ground.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Base {
    /// The stance foot's rollover joint; the foot's index among the rollover feet.
    Rollover { foot: usize },
    /// The anatomical root's floating base (six DOFs); the measured loads are inputs.
    Floating,
}

/// What a phase computes, in which order.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct PhasePlan {
    /// Rooted at the stance foot (the anatomical root in a floating phase).
    pub kinematics: Traversal,
    /// Rooted at the stance foot (single stance) or the anatomical root (double stance,
    /// floating).
    pub kinetics: Traversal,
    /// The segment the kinematics start from, and what joins it to the ground.
    pub stance: SegmentId,
    pub base: Base,
    /// Floating: the segments that take measured loads, in the phase's order.
    pub loaded: Vec<SegmentId>,
    /// Single stance: the rollover-foot index of the kinetic root, whose ground reaction the
    /// inward pass ends with. `None` in double stance, where the root's equations leave a
    /// residual instead.
    pub kinetic_root_foot: Option<usize>,
    /// Double stance: the feet sharing the ground reaction.
    pub shared: Vec<Share>,
    /// Double stance: where the shares' centres of pressure go.
    pub cop: CopRule,
    /// Floating: per segment, the segments from the anatomical root (excluded) out to it
    /// (included), the joints an external load on it passes through (empty for the root; for
    /// every segment of a stance phase).
    pub paths: Vec<Vec<SegmentId>>,
}

/// A foot that takes a share of the ground reaction in double stance.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Share {
    pub foot: SegmentId,
    /// Its index among the rollover feet.
    pub index: usize,
    /// Whether it takes STA (the heel-strike foot) or 1 - STA.
    pub takes_sta: bool,
    /// The segments from the kinetic root (excluded) out to the foot (included): the joints
    /// whose loads its share passes through.
    pub path: Vec<SegmentId>,
}

impl Share {
    fn new(
        model: &Model,
        root: SegmentId,
        foot: SegmentId,
        index: usize,
        takes_sta: bool,
    ) -> Share {
        Share {
            foot,
            index,
            takes_sta,
            path: path_to(model, root, foot),
        }
    }
}

/// The segments from `root` (excluded) out to `b` (included), `root` an ancestor of `b`.
fn path_to(model: &Model, root: SegmentId, b: SegmentId) -> Vec<SegmentId> {
    let mut path = Vec::new();
    let mut b = b;
    while b != root {
        path.push(b);
        b = model.segments[b]
            .parent
            .expect("validated: the anatomical root is an ancestor of every segment");
    }
    path.reverse();
    path
}

impl PhasePlan {
    pub fn new(model: &Model, phase: usize) -> PhasePlan {
        let ph = &model.phases[phase];
        let foot = |s| {
            model
                .rollover
                .foot_index(s)
                .expect("validated: every support has a profile")
        };
        let kinematics = Traversal::rooted_at(model, ph.stance);
        if ph.kind == PhaseKind::Floating {
            return PhasePlan {
                kinetics: kinematics.clone(),
                kinematics,
                stance: ph.stance,
                base: Base::Floating,
                loaded: ph.supports.clone(),
                kinetic_root_foot: None,
                shared: Vec::new(),
                cop: CopRule::Total,
                paths: (0..model.segments.len())
                    .map(|b| path_to(model, ph.stance, b))
                    .collect(),
            };
        }
        let (kinetics, shared) = match ph.kind {
            PhaseKind::SingleStance | PhaseKind::Floating => (kinematics.clone(), Vec::new()),
            PhaseKind::DoubleStance => {
                let kinetics = Traversal::rooted_at(model, model.root());
                let shared = ph
                    .supports
                    .iter()
                    .map(|&s| {
                        Share::new(
                            model,
                            kinetics.root(),
                            s,
                            foot(s),
                            Some(s) == ph.heel_strike,
                        )
                    })
                    .collect();
                (kinetics, shared)
            }
        };
        let kinetic_root_foot = shared.is_empty().then(|| foot(ph.stance));
        PhasePlan {
            kinematics,
            kinetics,
            stance: ph.stance,
            base: Base::Rollover {
                foot: foot(ph.stance),
            },
            loaded: Vec::new(),
            kinetic_root_foot,
            shared,
            cop: ph.cop,
            paths: vec![Vec::new(); model.segments.len()],
        }
    }
}
