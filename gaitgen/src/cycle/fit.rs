//! A cycle fitted to sampled joint angles: least-squares Fourier coefficients per DOF, and the
//! ground angle of each foot.
//!
//! Input: sample times (one cycle from right heel strike; the period is given or taken as the
//! time span plus one sample interval) and columns named after the model's DOFs, in radians.
//! A column `ground_angle.<foot>` gives a foot's ground angle; without it the angle is found
//! at every sample so that, with that foot rooting the kinematics, the anatomical root's pitch
//! (the elevation of its forward, Y, axis) follows the column `root_pitch` (0 without it): the
//! sagittal chain closes through the stance leg.
//!
//! Symmetric fits use both sides' data: a left column's samples enter the right series half a
//! cycle earlier, mirrored; midline DOFs keep only the harmonics of their parity.

use std::fmt;

use super::description::{Cycle, Series};
use super::events::{CyclePhase, Events, PhaseMap};
use super::fourier::{FitError, Fourier};
use super::motion::{Motion, midline_keeps, mirror_sign, other_side};
use crate::dynamics::Reference;
use crate::model::{DofOwner, Model};

#[derive(Clone, Debug, PartialEq)]
pub struct FitOptions {
    /// Harmonics per series (the seed's 5 by default).
    pub order: usize,
    pub symmetric: bool,
    pub events: Events,
    /// Seconds; `None`: the time span plus one sample interval.
    pub period: Option<f64>,
    pub right_foot: String,
    pub left_foot: String,
    /// A right-side DOF (e.g. `right_ankle_z`) found, like the ground angle, by closing the
    /// chain: it turns the root's heading to follow the column `root_yaw` (0 without it). Its
    /// own column, if any, is not used; the left side's is the mirrored DOF.
    pub close_yaw: Option<String>,
}

impl Default for FitOptions {
    fn default() -> FitOptions {
        FitOptions {
            order: 5,
            symmetric: false,
            events: Events::NORMAL_WALKING,
            period: None,
            right_foot: "right_foot".into(),
            left_foot: "left_foot".into(),
            close_yaw: None,
        }
    }
}

/// The RMS residual of every fitted series (radians).
#[derive(Clone, Debug, PartialEq)]
pub struct FitReport {
    /// (series name, RMS residual); ground angles as `ground_angle.<foot>`.
    pub rms: Vec<(String, f64)>,
    /// Columns not used (neither a DOF nor a ground angle nor `root_pitch`).
    pub unused: Vec<String>,
}

#[derive(Clone, Debug, PartialEq)]
pub enum FitCycleError {
    /// Fewer than two samples, or times not increasing.
    Times(String),
    /// A DOF without a column (a symmetric fit needs the right side or the left).
    MissingColumn(String),
    /// `close_yaw` names no DOF of the model.
    UnknownDof(String),
    /// A column whose length differs from the times'.
    ColumnLength {
        column: String,
        expected: usize,
        found: usize,
    },
    Fit {
        series: String,
        error: FitError,
    },
    /// The fitted cycle does not fit the model (a bug or unusual model).
    Bind(String),
    /// No ground angle closes the chain at this time.
    Closure {
        foot: String,
        time: f64,
    },
}

impl fmt::Display for FitCycleError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            FitCycleError::Times(m) => f.write_str(m),
            FitCycleError::MissingColumn(c) => write!(f, "no column for DOF `{c}`"),
            FitCycleError::UnknownDof(c) => write!(f, "the model has no DOF `{c}`"),
            FitCycleError::ColumnLength {
                column,
                expected,
                found,
            } => write!(
                f,
                "column `{column}` has {found} values for {expected} times"
            ),
            FitCycleError::Fit { series, error } => write!(f, "fitting `{series}`: {error}"),
            FitCycleError::Bind(m) => write!(f, "the fitted cycle does not fit the model: {m}"),
            FitCycleError::Closure { foot, time } => write!(
                f,
                "no ground angle of `{foot}` levels the root at t = {time} s (is the leg too bent?)"
            ),
        }
    }
}

impl std::error::Error for FitCycleError {}

/// Fits a cycle to sampled angles; see the module documentation.
pub fn fit_cycle(
    model: &Model,
    times: &[f64],
    columns: &[(String, Vec<f64>)],
    options: &FitOptions,
) -> Result<(Cycle, FitReport), FitCycleError> {
    if times.len() < 2
        || times
            .windows(2)
            .any(|w| w[1].partial_cmp(&w[0]) != Some(std::cmp::Ordering::Greater))
    {
        return Err(FitCycleError::Times(
            "the times must be at least two, finite and increasing".into(),
        ));
    }
    for (name, values) in columns {
        if values.len() != times.len() {
            return Err(FitCycleError::ColumnLength {
                column: name.clone(),
                expected: times.len(),
                found: values.len(),
            });
        }
    }
    let t0 = times[0];
    let span = times[times.len() - 1] - t0;
    let period = options
        .period
        .unwrap_or(span + span / (times.len() - 1) as f64);
    let rel: Vec<f64> = times.iter().map(|t| t - t0).collect();
    let column = |name: &str| columns.iter().find(|(n, _)| n == name).map(|(_, v)| v);
    let mut used: Vec<String> = Vec::new();
    let mut rms = Vec::new();
    let mut dofs = Vec::new();
    let fit = |series: &str, t: &[f64], v: &[f64]| {
        Fourier::fit(period, options.order, t, v).map_err(|error| FitCycleError::Fit {
            series: series.to_string(),
            error,
        })
    };
    for d in &model.dofs {
        // The rollover's angle is the feet's; a floating base is idle in a cycle's phases.
        if matches!(d.owner, DofOwner::Rollover | DofOwner::Floating { .. }) {
            continue;
        }
        let name = d.name.as_str();
        let partner = other_side(name).filter(|o| model.dof_id(o).is_some());

        if options.symmetric && name.starts_with("left_") && partner.is_some() {
            continue;
        }
        let closes_yaw = options
            .close_yaw
            .as_deref()
            .is_some_and(|y| y == name || other_side(y).as_deref() == Some(name));
        if closes_yaw {
            // Found by closure below.
            dofs.push((name.to_string(), Series::constant(0.0, options.order)));
            continue;
        }
        let sign = model.dof_id(name).map_or(1.0, |d| mirror_sign(model, d));
        let (mut t, mut v) = (Vec::new(), Vec::new());
        if let Some(values) = column(name) {
            used.push(name.to_string());
            t.extend_from_slice(&rel);
            v.extend_from_slice(values);
        }
        if options.symmetric
            && let Some(p) = &partner
            && let Some(values) = column(p)
        {
            used.push(p.clone());
            // left(t) = sign * right(t + T/2), so right(s) = sign * left(s - T/2).
            t.extend(rel.iter().map(|x| x - period / 2.0));
            v.extend(values.iter().map(|x| sign * x));
        }
        if t.is_empty() {
            return Err(FitCycleError::MissingColumn(name.to_string()));
        }
        let (mut f, _) = fit(name, &t, &v)?;
        if options.symmetric && partner.is_none() {
            if !midline_keeps(sign, 0) {
                f.a0 = 0.0;
            }
            for k in 1..=f.order() {
                if !midline_keeps(sign, k) {
                    (f.a[k - 1], f.b[k - 1]) = (0.0, 0.0);
                }
            }
        }
        rms.push((name.to_string(), rms_of(&f, &t, &v)));
        dofs.push((name.to_string(), Series::of(&f)));
    }
    // Ground angles: given, or closing the chain.
    let mut cycle = Cycle {
        period,
        events: options.events,
        symmetric: options.symmetric,
        right_foot: options.right_foot.clone(),
        left_foot: options.left_foot.clone(),
        dofs,
        ground_angles: Vec::new(),
    };
    let feet: Vec<&String> = if options.symmetric {
        vec![&options.right_foot]
    } else {
        vec![&options.right_foot, &options.left_foot]
    };
    let targets = [column("root_pitch"), column("root_yaw")].map(|c| c.map(|v| v.as_slice()));
    if let Some(y) = &options.close_yaw
        && model.dof_id(y).is_none()
    {
        return Err(FitCycleError::UnknownDof(y.clone()));
    }
    for (side, foot) in feet.into_iter().enumerate() {
        let key = format!("ground_angle.{foot}");
        let yaw_dof = options.close_yaw.as_ref().map(|y| {
            if side == 0 {
                y.clone()
            } else {
                other_side(y).unwrap_or_else(|| y.clone())
            }
        });
        let closed = match (column(&key), &yaw_dof) {
            (Some(v), None) => {
                used.push(key.clone());
                (v.clone(), None)
            }
            _ => {
                used.push("root_pitch".to_string());
                if yaw_dof.is_some() {
                    used.push("root_yaw".to_string());
                }
                closing_angles(model, &cycle, side, &rel, targets, yaw_dof.as_deref())?
            }
        };
        let (f, r) = fit(&key, &rel, &closed.0)?;
        rms.push((key, r));
        cycle.ground_angles.push((foot.clone(), Series::of(&f)));
        if let (Some(values), Some(name)) = (closed.1, yaw_dof) {
            let (f, r) = fit(&name, &rel, &values)?;
            rms.push((name.clone(), r));
            if let Some(slot) = cycle.dofs.iter_mut().find(|(n, _)| *n == name) {
                slot.1 = Series::of(&f);
            }
        }
    }
    let unused = columns
        .iter()
        .map(|(n, _)| n.clone())
        .filter(|n| !used.contains(n))
        .collect();
    // The cycle must load: feet and phases are checked only by binding.
    Motion::bind(&cycle, model).map_err(|e| {
        FitCycleError::Bind(
            e.iter()
                .map(ToString::to_string)
                .collect::<Vec<_>>()
                .join("; "),
        )
    })?;
    Ok((cycle, FitReport { rms, unused }))
}

fn rms_of(f: &Fourier, t: &[f64], v: &[f64]) -> f64 {
    let ss: f64 = t
        .iter()
        .zip(v)
        .map(|(&t, &v)| (f.at(t).q - v).powi(2))
        .sum();
    (ss / t.len() as f64).sqrt()
}

/// The ground angle of foot `side` (0 right, 1 left) at each time that makes the root's pitch
/// (elevation of its Y axis) the target, and with `yaw_dof` also that DOF's angle making the
/// root's heading the target; Newton's method on the reference kinematics.
fn closing_angles(
    model: &Model,
    cycle: &Cycle,
    side: usize,
    times: &[f64],
    targets: [Option<&[f64]>; 2],
    yaw_dof: Option<&str>,
) -> Result<(Vec<f64>, Option<Vec<f64>>), FitCycleError> {
    // The joint trajectories are known; bind with a placeholder ground angle.
    let mut probe = cycle.clone();
    probe.ground_angles = vec![(cycle.right_foot.clone(), Series::constant(0.0, 0))];
    if !cycle.symmetric {
        probe
            .ground_angles
            .push((cycle.left_foot.clone(), Series::constant(0.0, 0)));
    }
    let motion = Motion::bind(&probe, model).map_err(|e| {
        FitCycleError::Bind(
            e.iter()
                .map(ToString::to_string)
                .collect::<Vec<_>>()
                .join("; "),
        )
    })?;
    let map = PhaseMap::new(model, &cycle.right_foot, &cycle.left_foot)
        .map_err(|e| FitCycleError::Bind(e.to_string()))?;
    let part = if side == 0 {
        CyclePhase::RightSingleStance
    } else {
        CyclePhase::LeftSingleStance
    };
    let phase = map.phase(part);
    let foot = if side == 0 {
        &cycle.right_foot
    } else {
        &cycle.left_foot
    };
    let yaw = yaw_dof.and_then(|y| model.dof_id(y));
    let mut reference = Reference::new(model);
    let n = model.dofs.len();
    let (mut q, mut qd, mut qdd) = (vec![0.0; n], vec![0.0; n], vec![0.0; n]);
    let root = model.root();
    let mut angles = Vec::with_capacity(times.len());
    let mut yaws = Vec::with_capacity(times.len());
    let mut guess = [0.0, 0.0];
    for (i, &t) in times.iter().enumerate() {
        motion.state_in(part, t, &mut q, &mut qd, &mut qdd);
        qd.fill(0.0);
        let target = targets.map(|c| c.map_or(0.0, |p| p[i]));
        // Residuals: pitch and heading of the root less their targets.
        let mut residual = |x: [f64; 2], q: &mut Vec<f64>| -> [f64; 2] {
            q[motion.rollover] = x[0];
            if let Some(d) = yaw {
                q[d] = x[1];
            }
            match reference.kinematics(phase, q, &qd) {
                Ok(ws) => {
                    let r = &ws.motion[root].rotation;
                    [
                        r[(2, 1)].clamp(-1.0, 1.0).asin() - target[0],
                        (-r[(0, 1)]).atan2(r[(1, 1)]) - target[1],
                    ]
                }
                Err(_) => [f64::NAN; 2],
            }
        };
        let mut x = guess;
        let mut solved = false;
        for _ in 0..40 {
            let h = 1e-7;
            let f = residual(x, &mut q);
            let f0 = residual([x[0] + h, x[1]], &mut q);
            let (dx, finite) = if yaw.is_some() {
                let f1 = residual([x[0], x[1] + h], &mut q);
                let j = [
                    [(f0[0] - f[0]) / h, (f1[0] - f[0]) / h],
                    [(f0[1] - f[1]) / h, (f1[1] - f[1]) / h],
                ];
                let det = j[0][0] * j[1][1] - j[0][1] * j[1][0];
                let dx = [
                    (j[1][1] * f[0] - j[0][1] * f[1]) / det,
                    (j[0][0] * f[1] - j[1][0] * f[0]) / det,
                ];
                (dx, det.abs() > 1e-12)
            } else {
                let slope = (f0[0] - f[0]) / h;
                ([f[0] / slope, 0.0], slope.abs() > 1e-9)
            };
            if !finite || !dx.iter().all(|v| v.is_finite()) {
                break;
            }
            x = [x[0] - dx[0], x[1] - dx[1]];
            if dx[0].abs().max(dx[1].abs()) < 1e-12 {
                solved = true;
                break;
            }
        }
        if !solved {
            return Err(FitCycleError::Closure {
                foot: foot.clone(),
                time: t,
            });
        }
        guess = x;
        angles.push(x[0]);
        yaws.push(x[1]);
    }
    Ok((angles, yaw.map(|_| yaws)))
}
