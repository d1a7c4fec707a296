//! A cycle bound to a model: the trajectory of every DOF, and the phase, STA and state at any
//! time.
//!
//! Sides pair by name: a DOF `right_X` and a DOF `left_X` of the model are the two sides of one
//! DOF; every other DOF is on the midline. In a symmetric cycle the left DOF is the right one
//! half a cycle later, mirrored in the sagittal plane: a rotation about X (flexion, tilt) keeps
//! its sign, one about Y or Z (ab/adduction, axial rotation) changes it. A midline DOF of a
//! symmetric cycle repeats every step, `q(t + T/2) = q(t)` for X and `-q(t)` for Y and Z, so it
//! has only even or only odd harmonics. The left foot's ground angle is the right foot's half a
//! cycle later.

use std::fmt;

use super::description::{Cycle, CycleSpans};
use super::events::{CyclePhase, Events, EventsError, PhaseMap};
use super::fourier::{Fourier, Sample};
use crate::diagnostics::{Diagnostic, SpecErrors, closest};
use crate::model::{Axis, DofId, DofOwner, GroundFrame, JointKind, Model};

/// How one DOF moves: `sign * series(t + shift * period)`.
#[derive(Clone, Debug, PartialEq)]
pub struct Track {
    pub series: Fourier,
    /// Fraction of the cycle: 0 or 0.5 (the evaluator's basis assumes one of these).
    pub shift: f64,
    /// 1 or -1.
    pub sign: f64,
}

impl Track {
    /// The factor the half-cycle shift gives harmonic `k` (`k >= 1`): `(-1)^k` for a shift of
    /// 0.5, else 1 (a track's shift is 0 or 0.5).
    pub fn shift_sign(&self, k: usize) -> f64 {
        if self.shift != 0.0 && k % 2 == 1 {
            -1.0
        } else {
            1.0
        }
    }

    pub fn at(&self, t: f64) -> Sample {
        let s = self.series.at(t + self.shift * self.series.period);
        Sample {
            q: self.sign * s.q,
            qd: self.sign * s.qd,
            qdd: self.sign * s.qdd,
        }
    }
}

/// A cycle ready to run on a model.
#[derive(Clone, Debug, PartialEq)]
pub struct Motion {
    pub period: f64,
    pub events: Events,
    /// The model's phase for each part of the cycle.
    pub phases: PhaseMap,
    /// Per model DOF; `None` for the rollover DOF, which takes the stance foot's ground angle,
    /// and for a floating base's DOFs the cycle leaves out (zero).
    pub dofs: Vec<Option<Track>>,
    /// The ground angles of the right and the left foot.
    pub ground: [Track; 2],
    /// The right and left foot: indices into the model's rollover feet.
    pub feet: [usize; 2],
    pub rollover: DofId,
    /// From a symmetric cycle: the second half is the first mirrored.
    pub symmetric: bool,
}

/// A cycle that does not fit a model. `entry` indices refer to `Cycle::dofs` or
/// `Cycle::ground_angles`.
#[derive(Clone, Debug, PartialEq)]
pub enum BindError {
    UnknownDof {
        entry: usize,
        name: String,
        hint: Option<String>,
    },
    /// The rollover DOF's motion is the ground angle of the stance foot.
    RolloverDof {
        entry: usize,
        name: String,
    },
    /// A left-side DOF in a symmetric cycle.
    LeftOfSymmetric {
        entry: usize,
        name: String,
        right: String,
    },
    /// DOFs the cycle does not give.
    MissingDofs(Vec<String>),
    /// A midline DOF of a symmetric cycle with a harmonic that changes from step to step.
    Asymmetric {
        entry: usize,
        name: String,
        harmonic: usize,
        keeps: &'static str,
    },
    /// `right_foot` or `left_foot` (the field) is not a rollover foot of the model.
    UnknownFoot {
        field: &'static str,
        name: String,
    },
    SameFoot(String),
    UnknownGroundAngle {
        entry: usize,
        name: String,
    },
    /// A foot's ground angle is missing.
    MissingGroundAngle(String),
    /// A left foot's ground angle in a symmetric cycle.
    LeftGroundAngle {
        entry: usize,
        name: String,
    },
    /// The model lacks a phase the cycle passes through.
    Phases(EventsError),
    /// The model's ground frame is not gaitgen's, which cycles (their ground angles, the
    /// clearance and the mirror image) are written in.
    GroundFrame(&'static str),
}

impl fmt::Display for BindError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            BindError::UnknownDof { name, .. } => write!(f, "the model has no DOF `{name}`"),
            BindError::RolloverDof { name, .. } => write!(
                f,
                "`{name}` is the rollover DOF: its motion is the stance foot's ground angle, given under [ground_angles]"
            ),
            BindError::LeftOfSymmetric { name, right, .. } => write!(
                f,
                "a symmetric cycle gives `{name}` as `{right}` half a cycle later; remove it or set symmetric = false"
            ),
            BindError::MissingDofs(names) => write!(
                f,
                "the cycle gives no series for {}: `{}`",
                if names.len() == 1 { "DOF" } else { "DOFs" },
                names.join("`, `")
            ),
            BindError::Asymmetric {
                name,
                harmonic,
                keeps,
                ..
            } => write!(
                f,
                "`{name}` is on the midline of a symmetric cycle, so it has {keeps} harmonics only; {} is not zero",
                if *harmonic == 0 {
                    "its constant (harmonic 0, `a0`)".to_string()
                } else {
                    format!("harmonic {harmonic}")
                }
            ),
            BindError::UnknownFoot { field, name } => {
                write!(f, "{field} `{name}` is not a rollover foot of the model")
            }
            BindError::SameFoot(name) => {
                write!(f, "right_foot and left_foot are both `{name}`")
            }
            BindError::UnknownGroundAngle { name, .. } => write!(
                f,
                "`{name}` is neither the right nor the left foot of the cycle"
            ),
            BindError::MissingGroundAngle(name) => {
                write!(f, "the cycle gives no ground angle for `{name}`")
            }
            BindError::LeftGroundAngle { name, .. } => write!(
                f,
                "a symmetric cycle gives the ground angle of `{name}` as the right foot's half a cycle later; remove it"
            ),
            BindError::Phases(e) => e.fmt(f),
            BindError::GroundFrame(frame) => write!(
                f,
                "the model's ground frame is {frame}'s; a cycle needs gaitgen's (X right, Y forward, Z up)"
            ),
        }
    }
}

/// The axis a DOF rotates about, if it is a rotation of a joint or of the floating base.
pub fn dof_axis(model: &Model, d: DofId) -> Option<Axis> {
    match model.dofs[d].owner {
        DofOwner::Rollover => None,
        DofOwner::Joint { segment, axis } => match model.segments[segment].joint.as_ref()?.kind {
            JointKind::Rotation(axes) => Some(axes.axes()[axis]),
            JointKind::General { .. } => None,
        },
        DofOwner::Floating { index } => index
            .checked_sub(3)
            .and_then(|k| Some(model.floating.as_ref()?.rotation.axes()[k])),
    }
}

/// The sign a mirror image in the sagittal plane gives DOF `d`: +1 for a rotation about X (and
/// the rollover DOF, a rotation about X), -1 about Y or Z; for the floating base's
/// translations -1 along X (lateral), +1 along Y and Z.
pub fn mirror_sign(model: &Model, d: DofId) -> f64 {
    if let DofOwner::Floating { index: 0 } = model.dofs[d].owner {
        return -1.0;
    }
    match dof_axis(model, d) {
        Some(Axis::Y | Axis::Z) => -1.0,
        _ => 1.0,
    }
}

/// Whether harmonic `k` (0: the constant) of a midline DOF with mirror sign `sign` stays in a
/// symmetric cycle: a midline DOF repeats each step, `q(t + T/2) = sign q(t)`, so with sign +1
/// (rotations about X) only even harmonics, with -1 (about Y or Z) only odd ones.
pub fn midline_keeps(sign: f64, k: usize) -> bool {
    k.is_multiple_of(2) == (sign > 0.0)
}

/// The other side's name of a DOF or foot, if it starts with `right_` or `left_`.
pub fn other_side(name: &str) -> Option<String> {
    if let Some(rest) = name.strip_prefix("right_") {
        Some(format!("left_{rest}"))
    } else {
        name.strip_prefix("left_")
            .map(|rest| format!("right_{rest}"))
    }
}

impl Motion {
    /// Checks a cycle against a model and resolves every DOF's trajectory; every problem found
    /// is returned.
    pub fn bind(cycle: &Cycle, model: &Model) -> Result<Motion, Vec<BindError>> {
        if model.ground_frame != GroundFrame::Gaitgen {
            return Err(vec![BindError::GroundFrame(model.ground_frame.name())]);
        }
        let mut errors = Vec::new();
        let foot = |field: &'static str, name: &str| {
            model
                .segment_id(name)
                .and_then(|s| model.rollover.foot_index(s))
                .ok_or(BindError::UnknownFoot {
                    field,
                    name: name.to_string(),
                })
        };
        let right = foot("right_foot", &cycle.right_foot).map_err(|e| errors.push(e));
        let left = foot("left_foot", &cycle.left_foot).map_err(|e| errors.push(e));
        if cycle.right_foot == cycle.left_foot && right.is_ok() {
            errors.push(BindError::SameFoot(cycle.right_foot.clone()));
        }
        let phases = PhaseMap::new(model, &cycle.right_foot, &cycle.left_foot);
        if let (Ok(_), Ok(_), Err(e)) = (&right, &left, &phases) {
            errors.push(BindError::Phases(e.clone()));
        }
        let mirrored = |d: DofId| -> Option<DofId> {
            other_side(&model.dofs[d].name).and_then(|o| model.dof_id(&o))
        };
        let mut dofs: Vec<Option<Track>> = vec![None; model.dofs.len()];
        for (entry, (name, series)) in cycle.dofs.iter().enumerate() {
            let Some(d) = model.dof_id(name) else {
                let names = model.dofs.iter().map(|d| d.name.as_str());
                errors.push(BindError::UnknownDof {
                    entry,
                    name: name.clone(),
                    hint: closest(name, names).map(|c| format!("did you mean `{c}`?")),
                });
                continue;
            };
            if d == model.rollover.dof {
                errors.push(BindError::RolloverDof {
                    entry,
                    name: name.clone(),
                });
                continue;
            }
            let partner = mirrored(d);
            if cycle.symmetric && name.starts_with("left_") && partner.is_some() {
                errors.push(BindError::LeftOfSymmetric {
                    entry,
                    name: name.clone(),
                    right: other_side(name).unwrap_or_default(),
                });
                continue;
            }
            let mut series = series.fourier(cycle.period);
            let sign = mirror_sign(model, d);
            if cycle.symmetric && partner.is_none() {
                let keeps = if sign > 0.0 { "even" } else { "odd" };
                for k in 0..=series.order() {
                    if midline_keeps(sign, k) {
                        continue;
                    }
                    let (a, b) = if k == 0 {
                        (&mut series.a0, None)
                    } else {
                        (&mut series.a[k - 1], Some(&mut series.b[k - 1]))
                    };
                    if a.abs() > 1e-12 || b.as_ref().is_some_and(|b| b.abs() > 1e-12) {
                        errors.push(BindError::Asymmetric {
                            entry,
                            name: name.clone(),
                            harmonic: k,
                            keeps,
                        });
                        // The constant is reported on its own; of the harmonics, the first.
                        if k > 0 {
                            break;
                        }
                    }
                    *a = 0.0;
                    if let Some(b) = b {
                        *b = 0.0;
                    }
                }
            }
            if cycle.symmetric
                && let Some(p) = partner
            {
                dofs[p] = Some(Track {
                    series: series.clone(),
                    shift: 0.5,
                    sign: mirror_sign(model, p),
                });
            }
            dofs[d] = Some(Track {
                series,
                shift: 0.0,
                sign: 1.0,
            });
        }
        // A floating base is idle in the stance phases a cycle runs through: its DOFs may be
        // left out (they stay at zero).
        let base: Vec<DofId> = model.floating.iter().flat_map(|b| b.dofs()).collect();
        let missing: Vec<String> = (0..model.dofs.len())
            .filter(|&d| d != model.rollover.dof && !base.contains(&d) && dofs[d].is_none())
            .filter(|&d| {
                let name = &model.dofs[d].name;
                let given_as_left = errors
                    .iter()
                    .any(|e| matches!(e, BindError::LeftOfSymmetric { name: n, .. } if n == name));
                // A symmetric cycle's left DOF is missing because its right one is.
                let follows_right = cycle.symmetric
                    && name.starts_with("left_")
                    && mirrored(d).is_some_and(|p| dofs[p].is_none());
                !given_as_left && !follows_right
            })
            .map(|d| model.dofs[d].name.clone())
            .collect();
        if !missing.is_empty() {
            errors.push(BindError::MissingDofs(missing));
        }
        let mut ground: [Option<Track>; 2] = [None, None];
        for (entry, (name, series)) in cycle.ground_angles.iter().enumerate() {
            let side = if *name == cycle.right_foot {
                0
            } else if *name == cycle.left_foot {
                if cycle.symmetric {
                    errors.push(BindError::LeftGroundAngle {
                        entry,
                        name: name.clone(),
                    });
                    continue;
                }
                1
            } else {
                errors.push(BindError::UnknownGroundAngle {
                    entry,
                    name: name.clone(),
                });
                continue;
            };
            ground[side] = Some(Track {
                series: series.fourier(cycle.period),
                shift: 0.0,
                sign: 1.0,
            });
        }
        if cycle.symmetric
            && let Some(r) = &ground[0]
        {
            ground[1] = Some(Track {
                shift: 0.5,
                ..r.clone()
            });
        }
        for (side, name) in [(0, &cycle.right_foot), (1, &cycle.left_foot)] {
            if ground[side].is_none() && !(cycle.symmetric && side == 1) {
                errors.push(BindError::MissingGroundAngle(name.clone()));
            }
        }
        match (right, left, phases, ground) {
            (Ok(r), Ok(l), Ok(phases), [Some(gr), Some(gl)]) if errors.is_empty() => Ok(Motion {
                period: cycle.period,
                events: cycle.events,
                phases,
                dofs,
                ground: [gr, gl],
                feet: [r, l],
                rollover: model.rollover.dof,
                symmetric: cycle.symmetric,
            }),
            _ => Err(errors),
        }
    }

    /// The two heel strikes, where the stance foot changes: the right one at 0 and the left
    /// one, each as (fraction of the cycle, the part before, the part after).
    pub fn heel_strikes(&self) -> [(f64, CyclePhase, CyclePhase); 2] {
        [
            (
                0.0,
                CyclePhase::LeftSingleStance,
                CyclePhase::RightDoubleStance,
            ),
            (
                self.events.left_heel_strike,
                CyclePhase::RightSingleStance,
                CyclePhase::LeftDoubleStance,
            ),
        ]
    }

    /// The part of the cycle, the model's phase and the STA at time `t` (s, modulo the period).
    pub fn phase_at(&self, t: f64) -> (CyclePhase, usize, f64) {
        let instant = self.events.at(t / self.period);
        (instant.phase, self.phases.phase(instant.phase), instant.sta)
    }

    /// The model's state at time `t`: fills `q`, `qd`, `qdd` (length = DOFs) and returns the
    /// model's phase and the STA.
    pub fn state(&self, t: f64, q: &mut [f64], qd: &mut [f64], qdd: &mut [f64]) -> (usize, f64) {
        let (part, phase, sta) = self.phase_at(t);
        self.state_in(part, t, q, qd, qdd);
        (phase, sta)
    }

    /// The state at `t` with the kinematics rooted as in `part` of the cycle (the rollover DOF
    /// is that part's stance foot's ground angle).
    pub fn state_in(
        &self,
        part: CyclePhase,
        t: f64,
        q: &mut [f64],
        qd: &mut [f64],
        qdd: &mut [f64],
    ) {
        for (d, track) in self.dofs.iter().enumerate() {
            let s = match track {
                Some(track) => track.at(t),
                None if d == self.rollover => self.ground[usize::from(!part.right_stance())].at(t),
                // A floating base's DOF the cycle leaves out.
                None => Sample {
                    q: 0.0,
                    qd: 0.0,
                    qdd: 0.0,
                },
            };
            (q[d], qd[d], qdd[d]) = (s.q, s.qd, s.qdd);
        }
    }

    /// The highest harmonic of any trajectory.
    pub fn max_order(&self) -> usize {
        self.dofs
            .iter()
            .flatten()
            .chain(&self.ground)
            .map(|t| t.series.order())
            .max()
            .unwrap_or(0)
    }
}

/// Reads a cycle file and binds it to a model; every problem is reported with its line and
/// column.
pub fn load(origin: &str, text: &str, model: &Model) -> Result<(Cycle, Motion), SpecErrors> {
    let (cycle, spans) = Cycle::from_toml(origin, text)?;
    Motion::bind(&cycle, model)
        .map(|m| (cycle.clone(), m))
        .map_err(|errors| SpecErrors {
            origin: origin.to_string(),
            text: text.to_string(),
            diagnostics: errors.iter().map(|e| diagnostic(e, &spans)).collect(),
        })
}

fn diagnostic(e: &BindError, spans: &CycleSpans) -> Diagnostic {
    let span = match e {
        BindError::UnknownDof { entry, .. }
        | BindError::RolloverDof { entry, .. }
        | BindError::LeftOfSymmetric { entry, .. }
        | BindError::Asymmetric { entry, .. } => spans.dofs.get(*entry).copied(),
        BindError::UnknownGroundAngle { entry, .. } | BindError::LeftGroundAngle { entry, .. } => {
            spans.ground_angles.get(*entry).copied()
        }
        BindError::UnknownFoot { field, .. } => {
            if *field == "right_foot" {
                spans.right_foot
            } else {
                spans.left_foot
            }
        }
        BindError::SameFoot(_) => spans.left_foot.or(spans.right_foot),
        BindError::MissingDofs(_)
        | BindError::MissingGroundAngle(_)
        | BindError::Phases(_)
        | BindError::GroundFrame(_) => None,
    };
    let d = Diagnostic::new(span, e.to_string());
    match e {
        BindError::UnknownDof {
            hint: Some(hint), ..
        } => d.with_hint(hint.clone()),
        _ => d,
    }
}
