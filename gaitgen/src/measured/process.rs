//! Filtering, differentiation and alignment, through `gaitgen_lab::signal`.
//!
//! * Coordinates: each measured DOF low-passed by the zero-lag Butterworth filter (second-order
//!   section run forward and backward; the cut-off is that of the single pass, the literature's
//!   usual convention: see `gaitgen_lab::signal`), or not at all; velocities and
//!   accelerations by sixth-order finite differences at the file's uniform rate. DOFs held
//!   fixed (and the rollover DOF) have zero velocity and acceleration.
//! * Loads: each set's force and moment about the ground origin filtered at the same cut-off
//!   at the GRF file's own rate (the wrench, not the point of application, which is undefined
//!   while a foot is in the air), then taken at the coordinates' times: directly when the two
//!   files share their times, otherwise by the not-a-knot cubic spline of
//!   `gaitgen_lab::signal::interpolate`.

use gaitgen_lab::signal::{Butterworth, SignalError, acceleration, interpolate, velocity};

use super::coordinates::{Coordinates, Source};
use super::loads::LoadSeries;
use super::trial::Signals;
use super::{IdError, fail, trimmed};

/// Coordinates, velocities and accelerations per DOF (`q[dof][row]`) at the trial's times.
#[derive(Clone, Debug)]
pub struct Kinematics {
    pub rate: f64,
    pub time: Vec<f64>,
    pub q: Vec<Vec<f64>>,
    pub qd: Vec<Vec<f64>>,
    pub qdd: Vec<Vec<f64>>,
}

fn filter_for(
    cutoff: Option<f64>,
    rate: f64,
    origin: &str,
) -> Result<Option<Butterworth>, IdError> {
    match cutoff {
        None => Ok(None),
        Some(fc) => Butterworth::low_pass(fc, rate).map(Some).map_err(|e| {
            IdError::Message(match e {
                SignalError::InvalidCutoff { nyquist_hz, .. } => format!(
                    "--cutoff {fc} Hz: {origin} is sampled at {} Hz; the cut-off must lie \
                     between 0 and its Nyquist frequency, {} Hz",
                    trimmed(rate, 6),
                    trimmed(nyquist_hz, 6)
                ),
                SignalError::CutoffTooLow { .. } => format!(
                    "--cutoff: {origin} is sampled at {} Hz; the {e}",
                    trimmed(rate, 6)
                ),
                e => format!("{origin}: {e}"),
            })
        }),
    }
}

fn signal_error(origin: &str, what: &str, e: SignalError) -> IdError {
    IdError::Message(match e {
        SignalError::TooShort { len, min } => {
            format!("{origin}: {len} rows; filtering and differentiating need at least {min}")
        }
        e => format!("{origin}: {what}: {e}"),
    })
}

/// Filters (with `cutoff` Hz, or not) and differentiates the coordinates.
pub fn kinematics(
    coordinates: &Coordinates,
    signals: &Signals,
    cutoff: Option<f64>,
) -> Result<Kinematics, IdError> {
    let rate = signals.rate()?;
    let filter = filter_for(cutoff, rate, &signals.origin)?;
    let rows = signals.time.len();
    let n = coordinates.q.len();
    let mut k = Kinematics {
        rate,
        time: signals.time.clone(),
        q: coordinates.q.clone(),
        qd: vec![vec![0.0; rows]; n],
        qdd: vec![vec![0.0; rows]; n],
    };
    for d in 0..n {
        let Source::Column(name) = &coordinates.sources[d] else {
            continue;
        };
        let what = format!("column `{name}`");
        if let Some(f) = &filter {
            k.q[d] = f
                .filtfilt(&coordinates.q[d])
                .map_err(|e| signal_error(&signals.origin, &what, e))?;
        }
        k.qd[d] = velocity(&k.q[d], rate).map_err(|e| signal_error(&signals.origin, &what, e))?;
        k.qdd[d] =
            acceleration(&k.q[d], rate).map_err(|e| signal_error(&signals.origin, &what, e))?;
    }
    Ok(k)
}

/// The loads filtered at `cutoff` (or not) and taken at `times` (which must lie within the GRF
/// file's span).
pub fn loads_at(
    series: &[LoadSeries],
    grf: &Signals,
    cutoff: Option<f64>,
    times: &[f64],
) -> Result<Vec<LoadSeries>, IdError> {
    if series.is_empty() {
        return Ok(Vec::new());
    }
    let rate = grf.rate()?;
    let filter = filter_for(cutoff, rate, &grf.origin)?;
    let h = 1.0 / rate;
    let start = grf.time[0];
    let end = grf.time[grf.time.len() - 1];
    if let (Some(&first), Some(&last)) = (times.first(), times.last())
        && (first < start - 0.5 * h || last > end + 0.5 * h)
    {
        return fail(format!(
            "{}: the loads run from {start} s to {end} s; the frames asked for run from {first} s \
             to {last} s: choose frames within both files with --from and --to",
            grf.origin
        ));
    }
    // The same times: pick the rows.
    let same: Option<Vec<usize>> = times
        .iter()
        .map(|&t| {
            let i = ((t - start) * rate).round();
            (i >= 0.0 && (i as usize) < grf.time.len())
                .then_some(i as usize)
                .filter(|&i| (grf.time[i] - t).abs() <= 1e-6 * h)
        })
        .collect();
    let mut out = Vec::new();
    for s in series {
        let mut taken = s.clone();
        for (k, component) in s.force.iter().chain(&s.moment).enumerate() {
            let what = format!("force set `{}`", s.name);
            let filtered = match &filter {
                Some(f) => f
                    .filtfilt(component)
                    .map_err(|e| signal_error(&grf.origin, &what, e))?,
                None => component.clone(),
            };
            let at = match &same {
                Some(rows) => rows.iter().map(|&i| filtered[i]).collect(),
                None => interpolate(&filtered, rate, start, times)
                    .map_err(|e| signal_error(&grf.origin, &what, e))?,
            };
            if k < 3 {
                taken.force[k] = at;
            } else {
                taken.moment[k - 3] = at;
            }
        }
        out.push(taken);
    }
    Ok(out)
}
