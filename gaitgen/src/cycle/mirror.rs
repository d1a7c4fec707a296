//! The mirror image of a model in its sagittal plane, for evaluating half of a symmetric cycle.
//!
//! A symmetric cycle's second half is its first half mirrored: sample `i + N/2` of an `N`-sample
//! cycle has the mirrored state of sample `i`, and, if the model is its own mirror image, the
//! mirrored loads. [`Mirror::of`] builds the maps (DOFs, output columns, phases) from the
//! `right_`/`left_` names and the axes, and checks numerically that the model is its own mirror
//! image; [`super::Evaluator::with_mirror`] then evaluates only the first half.
//!
//! Mirroring `x -> -x`: a rotation about X keeps its sign, one about Y or Z changes it; a force
//! (or velocity) changes its x component, a moment (or angular velocity) its y and z; a centre of
//! pressure its x; a free moment its sign.

use std::fmt;

use super::evaluate::CycleModel;
use super::motion::{mirror_sign, other_side};
use crate::model::Model;
use crate::table::output_columns;

/// The maps of a model's mirror image.
#[derive(Clone, Debug, PartialEq)]
pub struct Mirror {
    /// Per DOF: the mirrored DOF and the sign.
    pub dof: Vec<(usize, f64)>,
    /// Per output column (`table::output_columns`): the mirrored column and the sign.
    pub output: Vec<(usize, f64)>,
    /// Per phase: the mirrored phase.
    pub phase: Vec<usize>,
    /// `dof` and `output` as separate index and sign arrays, for the copying loops.
    dof_src: Vec<u32>,
    dof_sign: Vec<f64>,
    output_src: Vec<u32>,
    output_sign: Vec<f64>,
}

#[derive(Clone, Debug, PartialEq)]
pub enum MirrorError {
    /// A name's other side is missing (e.g. `right_knee_x` without `left_knee_x` of the same
    /// kind), or a phase has no mirrored phase.
    Unpaired(String),
    /// The loads of a state and of its mirror image differ: the model is not symmetric.
    NotSymmetric {
        phase: String,
        column: String,
        value: f64,
        mirrored: f64,
    },
}

impl fmt::Display for MirrorError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            MirrorError::Unpaired(what) => write!(f, "no mirror image of {what}"),
            MirrorError::NotSymmetric {
                phase,
                column,
                value,
                mirrored,
            } => write!(
                f,
                "the model is not its own mirror image: in phase `{phase}`, `{column}` is {value} but {mirrored} in the mirrored state"
            ),
        }
    }
}

impl std::error::Error for MirrorError {}

fn mirrored_name(name: &str, exists: impl Fn(&str) -> bool) -> Result<String, MirrorError> {
    match other_side(name) {
        Some(o) if exists(&o) => Ok(o),
        Some(_) => Err(MirrorError::Unpaired(format!("`{name}`"))),
        None => Ok(name.to_string()),
    }
}

/// `out[j] = sign[j] * x[src[j]]`.
#[inline]
fn gather(x: &[f64], src: &[u32], sign: &[f64], out: &mut [f64]) {
    for ((o, &p), &s) in out.iter_mut().zip(src).zip(sign) {
        *o = s * x.get(p as usize).copied().unwrap_or(f64::NAN);
    }
}

impl Mirror {
    /// The maps of `model`'s mirror image, checked at three random states per phase (loads of
    /// the mirrored state equal to the mirrored loads within 1e-9 of each state's largest).
    pub fn of(cycle_model: &mut impl CycleModel) -> Result<Mirror, MirrorError> {
        let model: Model = cycle_model.model().clone();
        let sign_of_axis = |d: usize| mirror_sign(&model, d);
        let mut dof = Vec::with_capacity(model.dofs.len());
        for (d, x) in model.dofs.iter().enumerate() {
            let o = mirrored_name(&x.name, |n| model.dof_id(n).is_some())?;
            let p = model.dof_id(&o).unwrap_or(d);
            dof.push((p, sign_of_axis(d)));
        }
        let columns = output_columns(&model);
        let mut output = Vec::with_capacity(columns.len());
        for c in &columns {
            let mut parts = c.split('.');
            let (kind, entity, axis) = (parts.next(), parts.next(), parts.next());
            let (Some(kind), Some(entity)) = (kind, entity) else {
                return Err(MirrorError::Unpaired(format!("output `{c}`")));
            };
            let other = mirrored_name(entity, |n| {
                columns
                    .iter()
                    .any(|c| c.split('.').nth(1) == Some(n) && c.starts_with(kind))
            })?;
            let target = match axis {
                Some(a) => format!("{kind}.{other}.{a}"),
                None => format!("{kind}.{other}"),
            };
            let index = columns
                .iter()
                .position(|x| *x == target)
                .ok_or_else(|| MirrorError::Unpaired(format!("output `{c}`")))?;
            let sign = match (kind, axis) {
                ("tau", _) => {
                    let d = model.dof_id(entity).unwrap_or(0);
                    sign_of_axis(d)
                }
                ("force" | "grf", Some("x")) | ("cop", Some("x")) => -1.0,
                ("moment" | "grm", Some("y" | "z")) => -1.0,
                ("free_moment", _) => -1.0,
                _ => 1.0,
            };
            output.push((index, sign));
        }
        let mut phase = Vec::with_capacity(model.phases.len());
        for p in &model.phases {
            let name = |s: usize| model.segments[s].name.as_str();
            let stance = mirrored_name(name(p.stance), |n| model.segment_id(n).is_some())?;
            let heel = p
                .heel_strike
                .map(|h| mirrored_name(name(h), |n| model.segment_id(n).is_some()))
                .transpose()?;
            let found = model.phases.iter().position(|q| {
                q.kind == p.kind
                    && name(q.stance) == stance
                    && q.heel_strike.map(|h| name(h).to_string()) == heel
            });
            phase.push(found.ok_or_else(|| MirrorError::Unpaired(format!("phase `{}`", p.name)))?);
        }
        // Mirroring pairs entries that share their sign (what `state` and `loads` rely on).
        let paired = |map: &[(usize, f64)]| {
            map.iter()
                .enumerate()
                .all(|(j, &(p, s))| map.get(p).is_some_and(|&(back, t)| back == j && t == s))
        };
        if !paired(&dof) {
            return Err(MirrorError::Unpaired(
                "the DOFs (their partners differ in axis)".into(),
            ));
        }
        if !paired(&output) {
            return Err(MirrorError::Unpaired("the output columns".into()));
        }
        let split = |map: &[(usize, f64)]| -> (Vec<u32>, Vec<f64>) {
            map.iter().map(|&(p, s)| (p as u32, s)).unzip()
        };
        let ((dof_src, dof_sign), (output_src, output_sign)) = (split(&dof), split(&output));
        let mirror = Mirror {
            dof,
            output,
            phase,
            dof_src,
            dof_sign,
            output_src,
            output_sign,
        };
        mirror.check(cycle_model, &model, &columns)?;
        Ok(mirror)
    }

    /// The mirrored state of `x` (per DOF). Mirroring pairs entries (it is its own inverse)
    /// and partners share their sign, so entry `j` of the image is `sign(j) x[partner(j)]`.
    pub fn state(&self, x: &[f64], out: &mut [f64]) {
        gather(x, &self.dof_src, &self.dof_sign, out);
    }

    /// The mirrored loads of `x` (per output column), likewise.
    pub fn loads(&self, x: &[f64], out: &mut [f64]) {
        gather(x, &self.output_src, &self.output_sign, out);
    }

    fn check(
        &self,
        cycle_model: &mut impl CycleModel,
        model: &Model,
        columns: &[String],
    ) -> Result<(), MirrorError> {
        let n = model.dofs.len();
        let m = columns.len();
        let mut seed = 0x2545_f491_4f6c_dd1du64;
        let mut next = move |a: f64| {
            seed ^= seed << 13;
            seed ^= seed >> 7;
            seed ^= seed << 17;
            a * ((seed >> 11) as f64 / (1u64 << 53) as f64 * 2.0 - 1.0)
        };
        let (mut loads, mut mirrored, mut expected) = (vec![0.0; m], vec![0.0; m], vec![0.0; m]);
        let mut state = [vec![0.0; n], vec![0.0; n], vec![0.0; n]];
        let mut image = [vec![0.0; n], vec![0.0; n], vec![0.0; n]];
        for (p, &mp) in self.phase.iter().enumerate() {
            for _ in 0..3 {
                for (x, amp) in state.iter_mut().zip([0.4, 3.0, 20.0]) {
                    x.iter_mut().for_each(|v| *v = next(amp));
                }
                for (x, y) in state.iter().zip(image.iter_mut()) {
                    self.state(x, y);
                }
                let sta = 0.3;
                let [q, qd, qdd] = &state;
                cycle_model.loads(p, q, qd, qdd, sta, &mut loads);
                let [q, qd, qdd] = &image;
                cycle_model.loads(mp, q, qd, qdd, sta, &mut mirrored);
                self.loads(&loads, &mut expected);
                let scale = loads.iter().fold(1.0f64, |a, x| a.max(x.abs()));
                for k in 0..m {
                    let close = (expected[k] - mirrored[k]).abs() <= 1e-9 * scale;
                    if !close {
                        return Err(MirrorError::NotSymmetric {
                            phase: model.phases[mp].name.clone(),
                            column: columns[k].clone(),
                            value: mirrored[k],
                            mirrored: expected[k],
                        });
                    }
                }
            }
        }
        Ok(())
    }
}
