//! The SVG plots of `gaitgen id` (through [`crate::plot`]):
//!
//! * `sagittal_moments.svg`: a panel per sagittal joint (the `_x` DOFs of the hips, knees and
//!   ankles, or every joint DOF of a model without them), the right and the left side's
//!   generalised force in Nm/kg (the DOF's own sign: for the default skeleton, hip flexor,
//!   knee extensor and ankle dorsiflexor moments are positive);
//! * `ground_reactions.svg`: three panels, the loads on each loaded segment along gaitgen's X
//!   (right), Y (forward) and Z (up), in N/kg.
//!
//! Each side is drawn over its own gait cycle, 0-100 % from a foot strike to the next of the
//! same foot: the trial's events (a C3D file's `EVENT` foot strikes) where there are some,
//! else the strikes the vertical force of the side's loads shows (20 N); the first cycle
//! within the frames solved. A side without a whole cycle is left out; with neither side's the
//! plots run over the frames' time.

use gaitgen_lab::signal::{GaitCycle, normalize_cycles};

use super::loads::{LoadSeries, side};
use super::results::peak_dofs;
use super::solve::Results;
use super::{IdError, trimmed};
use crate::model::Model;
use crate::plot::{Chart, Series, stacked_svg};

pub const SAGITTAL_MOMENTS: &str = "sagittal_moments.svg";
pub const GROUND_REACTIONS: &str = "ground_reactions.svg";

/// A panel: its joint, and its series (label, values).
/// Labelled curves over the cycle.
type Curves = Vec<(String, Vec<f64>)>;

type Panel = (String, Curves);

/// Foot strikes (s) of the right and the left side.
#[derive(Clone, Debug, Default)]
pub struct Strikes {
    pub right: Vec<f64>,
    pub left: Vec<f64>,
    /// Where they come from, for the summary.
    pub source: String,
}

/// The first cycle (consecutive strikes) within `[t0, t1]`.
fn first_cycle(strikes: &[f64], t0: f64, t1: f64) -> Option<GaitCycle> {
    let mut s: Vec<f64> = strikes
        .iter()
        .copied()
        .filter(|t| *t >= t0 && *t <= t1)
        .collect();
    s.sort_by(f64::total_cmp);
    s.windows(2).find(|w| w[1] > w[0]).map(|w| GaitCycle {
        start_s: w[0],
        end_s: w[1],
    })
}

/// The cycles the plots use: right, left.
pub fn cycles(strikes: &Strikes, results: &Results) -> [Option<GaitCycle>; 2] {
    let (t0, t1) = match (results.time.first(), results.time.last()) {
        (Some(a), Some(b)) => (*a, *b),
        _ => return [None, None],
    };
    [
        first_cycle(&strikes.right, t0, t1),
        first_cycle(&strikes.left, t0, t1),
    ]
}

/// Renders the two plots: (file name, SVG text).
pub fn render(
    model: &Model,
    results: &Results,
    loads: &[LoadSeries],
    rate: f64,
    strikes: &Strikes,
) -> Result<Vec<(String, String)>, IdError> {
    let cycles = cycles(strikes, results);
    let normalised = cycles.iter().any(Option::is_some);
    let start = results.time.first().copied().unwrap_or(0.0);
    let x: Vec<f64> = if normalised {
        (0..101).map(f64::from).collect()
    } else {
        results.time.clone()
    };
    let x_label = if normalised {
        "gait cycle (%)"
    } else {
        "time (s)"
    };
    // A series over the x axis: normalised over the side's cycle, or as it is.
    let over = |values: &[f64], right: bool| -> Result<Option<Vec<f64>>, IdError> {
        if !normalised {
            return Ok(Some(values.to_vec()));
        }
        let Some(cycle) = cycles[usize::from(!right)] else {
            return Ok(None);
        };
        normalize_cycles(values, rate, start, &[cycle], 101)
            .map(|mut v| v.pop())
            .map_err(|e| IdError::Message(format!("plots: {e}")))
    };
    let mass = model.total_mass();
    let side_name = |right: bool| if right { "right" } else { "left" };

    // Sagittal moments: a panel per joint, its sides as series.
    let mut panels: Vec<Panel> = Vec::new();
    for d in peak_dofs(model) {
        let name = &model.dofs[d].name;
        let key = name.replace("right_", "").replace("left_", "");
        // OpenSim's side suffixes (`hip_flexion_r`).
        let key = match key.strip_suffix("_r").or_else(|| key.strip_suffix("_l")) {
            Some(k) => k.to_string(),
            None => key,
        };
        let values: Vec<f64> = results.tau.iter().map(|t| t[d] / mass).collect();
        let label = side(name).map_or(name.clone(), |r| side_name(r).to_string());
        let Some(y) = over(&values, side(name).unwrap_or(true))? else {
            continue;
        };
        match panels.iter_mut().find(|(k, _)| *k == key) {
            Some((_, series)) => series.push((label, y)),
            None => panels.push((key, vec![(label, y)])),
        }
    }
    // Ground reactions: per loaded segment (its sets added), per axis.
    let frames = results.time.len();
    let mut segments: Vec<(usize, [Vec<f64>; 3])> = Vec::new();
    for s in loads {
        let entry = match segments.iter().position(|(g, _)| *g == s.segment) {
            Some(i) => &mut segments[i].1,
            None => {
                segments.push((s.segment, std::array::from_fn(|_| vec![0.0; frames])));
                &mut segments.last_mut().expect("just pushed").1
            }
        };
        for (k, axis) in entry.iter_mut().enumerate() {
            for (f, v) in axis.iter_mut().enumerate() {
                *v += s.force[k].get(f).copied().unwrap_or(0.0) / mass;
            }
        }
    }
    let mut grf: [Curves; 3] = Default::default();
    for (segment, axes) in &segments {
        let name = &model.segments[*segment].name;
        for (k, values) in axes.iter().enumerate() {
            if let Some(y) = over(values, side(name).unwrap_or(true))? {
                grf[k].push((name.clone(), y));
            }
        }
    }

    // One panel per (title, curves), in `y_label`, over the cycle; none if there are no panels.
    let stacked = |panels: Vec<(&str, &Curves)>,
                   y_label: &str,
                   height: u32,
                   file: &str|
     -> Result<Option<(String, String)>, IdError> {
        let charts: Vec<Chart> = panels
            .into_iter()
            .map(|(title, series)| Chart {
                title,
                x_label,
                y_label,
                x: &x,
                series: series
                    .iter()
                    .map(|(label, y)| Series { label, y })
                    .collect(),
                markers: Vec::new(),
                bands: Vec::new(),
            })
            .collect();
        if charts.is_empty() {
            return Ok(None);
        }
        let svg = stacked_svg(&charts, 720, height)
            .map_err(|e| IdError::Message(format!("{file}: {e}")))?;
        Ok(Some((file.to_string(), svg)))
    };
    let titles: Vec<String> = panels
        .iter()
        .map(|(key, _)| format!("{key} (Nm/kg)"))
        .collect();
    let moments = titles
        .iter()
        .zip(&panels)
        .map(|(title, (_, series))| (title.as_str(), series))
        .collect();
    let names = [
        "ground reaction X, right (N/kg)",
        "ground reaction Y, forward (N/kg)",
        "ground reaction Z, up (N/kg)",
    ];
    let reactions = names
        .into_iter()
        .zip(&grf)
        .filter(|(_, series)| !series.is_empty())
        .collect();
    let out = [
        stacked(moments, "Nm/kg", 260, SAGITTAL_MOMENTS)?,
        stacked(reactions, "N/kg", 220, GROUND_REACTIONS)?,
    ];
    Ok(out.into_iter().flatten().collect())
}

/// What the summary says of the plots.
pub fn describe(strikes: &Strikes, results: &Results) -> String {
    let c = cycles(strikes, results);
    let show = |c: &Option<GaitCycle>| {
        c.map_or("no whole cycle".to_string(), |c| {
            format!("{} s to {} s", trimmed(c.start_s, 3), trimmed(c.end_s, 3))
        })
    };
    if c.iter().all(Option::is_none) {
        format!(
            "plots over time: no whole gait cycle within the frames ({})",
            strikes.source
        )
    } else {
        format!(
            "plots over the gait cycle ({}): right {}, left {}",
            strikes.source,
            show(&c[0]),
            show(&c[1])
        )
    }
}
