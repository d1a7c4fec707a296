//! What an evaluated cycle shows: a summary table (peak loads, consistency residuals), the CSV of
//! every sample, and SVG plots against % of the gait cycle.

use std::fmt::Write as _;
use std::io::Write;
use std::path::{Path, PathBuf};

use super::evaluate::Evaluator;
use super::motion::Motion;
use crate::model::Model;
use crate::plot::{Chart, Marker, PlotError, Series, stacked_svg};
use crate::table::output_columns;

/// Peak loads of one joint over the cycle.
#[derive(Clone, Debug, PartialEq)]
pub struct JointPeak {
    pub name: String,
    /// Largest |moment| (Nm).
    pub moment: f64,
    /// Largest and smallest moment about the joint's X axis (sagittal; Nm).
    pub moment_x: [f64; 2],
}

/// Peak ground reactions of one foot (N): vertical; fore-aft (Y) and lateral (X) extremes.
#[derive(Clone, Debug, PartialEq)]
pub struct FootPeak {
    pub name: String,
    pub vertical: f64,
    pub y: [f64; 2],
    pub x: [f64; 2],
}

/// The figures of an evaluated cycle.
#[derive(Clone, Debug, PartialEq)]
pub struct Summary {
    pub mass: f64,
    pub samples: usize,
    /// Body weight (N).
    pub weight: f64,
    pub period: f64,
    pub joints: Vec<JointPeak>,
    pub feet: Vec<FootPeak>,
    /// Mean total vertical ground reaction over the samples (N).
    pub mean_vertical: f64,
    /// Lowest height of the swing foot in single stance (m).
    pub min_swing_clearance: f64,
    /// Largest |height| of the foot that does not root the kinematics in double stance (m):
    /// it stands on the ground, so this is a residual.
    pub double_stance_gap: f64,
    pub transitions: [super::Transition; 2],
    /// Mean walking speed implied by the steps (stride length / period, m/s).
    pub speed: f64,
}

/// Index of a named output among `cols` (`table::output_columns`).
fn column(cols: &[String], name: &str) -> Option<usize> {
    cols.iter().position(|c| c == name)
}

impl Summary {
    pub fn of(model: &Model, ev: &Evaluator) -> Summary {
        let mass = model.total_mass();
        let weight = mass * -model.gravity[2];
        let n = ev.samples();
        let cols = output_columns(model);
        let at = |name: &str| column(&cols, name);
        let joints = model
            .joints()
            .map(|(_, j)| {
                let [x, y, z] = ["x", "y", "z"].map(|a| at(&format!("moment.{}.{a}", j.name)));
                let mut p = JointPeak {
                    name: j.name.clone(),
                    moment: 0.0,
                    moment_x: [f64::NEG_INFINITY, f64::INFINITY],
                };
                for i in 0..n {
                    let l = ev.sample_loads(i);
                    let v = [x, y, z].map(|c| c.map_or(0.0, |c| l[c]));
                    p.moment = p.moment.max(v.iter().map(|a| a * a).sum::<f64>().sqrt());
                    p.moment_x = [p.moment_x[0].max(v[0]), p.moment_x[1].min(v[0])];
                }
                p
            })
            .collect();
        let feet: Vec<FootPeak> = model
            .foot_names()
            .into_iter()
            .map(|foot| {
                let [x, y, z] = ["x", "y", "z"].map(|a| at(&format!("grf.{foot}.{a}")));
                let mut p = FootPeak {
                    name: foot.to_string(),
                    vertical: 0.0,
                    y: [f64::NEG_INFINITY, f64::INFINITY],
                    x: [f64::NEG_INFINITY, f64::INFINITY],
                };
                for i in 0..n {
                    let l = ev.sample_loads(i);
                    let v = [x, y, z].map(|c| c.map_or(0.0, |c| l[c]));
                    p.vertical = p.vertical.max(v[2]);
                    p.y = [p.y[0].max(v[1]), p.y[1].min(v[1])];
                    p.x = [p.x[0].max(v[0]), p.x[1].min(v[0])];
                }
                p
            })
            .collect();
        let verticals: Vec<usize> = model
            .foot_names()
            .iter()
            .filter_map(|f| at(&format!("grf.{f}.z")))
            .collect();
        let mean_vertical = (0..n)
            .map(|i| {
                verticals
                    .iter()
                    .map(|&c| ev.sample_loads(i)[c])
                    .sum::<f64>()
            })
            .sum::<f64>()
            / n.max(1) as f64;
        let (mut swing, mut gap) = (f64::INFINITY, 0.0f64);
        for i in 0..n {
            if ev.part[i].kind() == crate::spec::PhaseKind::SingleStance {
                swing = swing.min(ev.clearance[i]);
            } else {
                gap = gap.max(ev.clearance[i].abs());
            }
        }
        let stride = ev.transitions[0].step[1] + ev.transitions[1].step[1];
        let period = ev.period;
        Summary {
            mass,
            samples: n,
            weight,
            period,
            joints,
            feet,
            mean_vertical,
            min_swing_clearance: swing,
            double_stance_gap: gap,
            transitions: ev.transitions,
            speed: if period > 0.0 { stride / period } else { 0.0 },
        }
    }

    /// The summary as a text table; `time_per_cycle` (s) is reported if given.
    pub fn table(&self, model: &Model, time_per_cycle: Option<f64>) -> String {
        let mut t = String::new();
        let m = self.mass;
        let _ = writeln!(
            t,
            "{:<18} {:>10} {:>8} {:>21}",
            "joint", "peak |M|", "", "sagittal M_x range"
        );
        let _ = writeln!(t, "{:<18} {:>10} {:>8} {:>21}", "", "Nm", "Nm/kg", "Nm/kg");
        for j in &self.joints {
            let _ = writeln!(
                t,
                "{:<18} {:>10.1} {:>8.3} {:>10.3} .. {:>7.3}",
                j.name,
                j.moment,
                j.moment / m,
                j.moment_x[1] / m,
                j.moment_x[0] / m
            );
        }
        let _ = writeln!(
            t,
            "\n{:<14} {:>9} {:>21} {:>21}",
            "ground (BW)", "vertical", "fore-aft (Y)", "lateral (X)"
        );
        for f in &self.feet {
            let w = self.weight;
            let _ = writeln!(
                t,
                "{:<14} {:>9.3} {:>10.3} .. {:>7.3} {:>10.3} .. {:>7.3}",
                f.name,
                f.vertical / w,
                f.y[1] / w,
                f.y[0] / w,
                f.x[1] / w,
                f.x[0] / w
            );
        }
        let _ = writeln!(
            t,
            "mean total vertical ground reaction: {:.4} BW",
            self.mean_vertical / self.weight
        );
        let _ = writeln!(
            t,
            "\nconsistency at heel strike (old stance foot minus new, root `{}`):",
            model.segments[model.root()].name
        );
        let _ = writeln!(
            t,
            "{:<8} {:>22} {:>10} {:>12} {:>12} {:>12}",
            "at", "step x, y (m)", "z (mm)", "angle (deg)", "|dv| (m/s)", "|dw| (rad/s)"
        );
        for (label, tr) in ["RHS", "LHS"].iter().zip(&self.transitions) {
            let [z, angle, v, w] = tr.norms();
            let _ = writeln!(
                t,
                "{:<8} {:>10.3}, {:>9.3} {:>10.1} {:>12.2} {:>12.3} {:>12.3}",
                format!("{label} {:.0}%", tr.fraction * 100.0),
                tr.step[0],
                tr.step[1],
                z.copysign(tr.step[2]) * 1e3,
                angle.clamp(-1.0, 1.0).asin().to_degrees(),
                v,
                w
            );
        }
        let clearance = if self.min_swing_clearance.is_finite() {
            format!("lowest {:.1} mm", self.min_swing_clearance * 1e3)
        } else {
            "not known (no swing sample whose foot's sole is known: too few samples)".to_string()
        };
        let gap = if self.double_stance_gap.is_finite() {
            format!("up to {:.1} mm", self.double_stance_gap * 1e3)
        } else {
            "not known".to_string()
        };
        let _ = writeln!(
            t,
            "swing foot clearance: {clearance}; grounded foot off the ground in double stance: {gap}"
        );
        let _ = writeln!(
            t,
            "period {:.3} s, stride {:.3} m, speed {:.3} m/s",
            self.period,
            self.speed * self.period,
            self.speed
        );
        if let Some(time) = time_per_cycle {
            let _ = writeln!(
                t,
                "evaluation: {:.1} us per cycle of {} samples",
                time * 1e6,
                self.samples
            );
        }
        t
    }
}

/// Writes the CSV of every sample: `time`, `percent`, `phase`, the input columns of
/// `gaitgen inverse` (`q.*`, `qd.*`, `qdd.*`, `sta`), its output columns (`tau.*`, loads,
/// `grf.<foot>.*` and so on, zero for a foot off the ground), and `clearance` (m). A floating
/// base's DOFs, idle in the stance phases a cycle runs through, are left out (their `q.*`,
/// `qd.*`, `qdd.*` and `tau.*` columns), so a model's cycle reads the same with or without one.
pub fn write_csv(model: &Model, ev: &Evaluator, out: impl Write) -> Result<(), String> {
    let mut w = csv::Writer::from_writer(out);
    let base: Vec<usize> = model.floating.iter().flat_map(|b| b.dofs()).collect();
    let kept_dofs: Vec<usize> = (0..model.dofs.len())
        .filter(|d| !base.contains(d))
        .collect();
    let base_taus: Vec<String> = base
        .iter()
        .map(|&d| format!("tau.{}", model.dofs[d].name))
        .collect();
    let outputs = output_columns(model);
    let kept_outputs: Vec<usize> = (0..outputs.len())
        .filter(|&k| !base_taus.contains(&outputs[k]))
        .collect();
    let mut header: Vec<String> = vec!["time".into(), "percent".into(), "phase".into()];
    for prefix in ["q", "qd", "qdd"] {
        header.extend(
            kept_dofs
                .iter()
                .map(|&d| format!("{prefix}.{}", model.dofs[d].name)),
        );
    }
    header.push("sta".into());
    header.extend(kept_outputs.iter().map(|&k| outputs[k].clone()));
    header.push("clearance".into());
    w.write_record(&header).map_err(|e| e.to_string())?;
    let mut cells: Vec<String> = Vec::with_capacity(header.len());
    for i in 0..ev.samples() {
        cells.clear();
        cells.push(format!("{:?}", ev.time[i]));
        cells.push(format!("{:?}", 100.0 * i as f64 / ev.samples() as f64));
        cells.push(model.phases[ev.phase[i]].name.clone());
        let (q, qd, qdd) = ev.state(i);
        for x in [q, qd, qdd] {
            cells.extend(kept_dofs.iter().map(|&d| format!("{:?}", x[d])));
        }
        cells.push(format!("{:?}", ev.sta[i]));
        let loads = ev.sample_loads(i);
        cells.extend(kept_outputs.iter().map(|&k| format!("{:?}", loads[k])));
        let clearance = ev.clearance[i];
        cells.push(if clearance.is_finite() {
            format!("{clearance:?}")
        } else {
            String::new()
        });
        w.write_record(&cells).map_err(|e| e.to_string())?;
    }
    w.flush().map_err(|e| e.to_string())
}

/// The plots of a cycle as (file name, SVG): joint angles and sagittal joint moments per joint
/// (both sides in one panel), and the ground reaction components of every foot, all against %
/// of the cycle with the gait events marked.
pub fn plots(
    model: &Model,
    motion: &Motion,
    ev: &Evaluator,
) -> Result<Vec<(String, String)>, PlotError> {
    let cols = output_columns(model);
    let n = ev.samples();
    let x: Vec<f64> = (0..n).map(|i| 100.0 * i as f64 / n as f64).collect();
    let e = &motion.events;
    let markers = vec![
        Marker {
            x: 100.0 * e.left_toe_off,
            label: "LTO",
        },
        Marker {
            x: 100.0 * e.left_heel_strike,
            label: "LHS",
        },
        Marker {
            x: 100.0 * e.right_toe_off,
            label: "RTO",
        },
    ];
    // Joints grouped by side pairs (`right_hip` with `left_hip`), in model order.
    let mut groups: Vec<(String, Vec<usize>)> = Vec::new();
    for (b, j) in model.joints() {
        let stem = j
            .name
            .strip_prefix("right_")
            .or_else(|| j.name.strip_prefix("left_"))
            .unwrap_or(&j.name)
            .to_string();
        match groups.iter_mut().find(|(s, _)| *s == stem) {
            Some((_, v)) => v.push(b),
            None => groups.push((stem, vec![b])),
        }
    }
    let mut angle_data: Vec<(String, Curves)> = Vec::new();
    let mut moment_data: Vec<(String, Curves)> = Vec::new();
    let mass = model.total_mass();
    for (stem, segments) in &groups {
        let mut angles = Vec::new();
        let mut moments = Vec::new();
        for &b in segments {
            let j = model.segments[b].joint.as_ref().expect("a joint segment");
            for d in j.dofs() {
                let name = &model.dofs[d].name;
                angles.push((
                    name.clone(),
                    (0..n).map(|i| ev.state(i).0[d].to_degrees()).collect(),
                ));
            }
            if let Some(c) = column(&cols, &format!("moment.{}.x", j.name)) {
                moments.push((
                    j.name.clone(),
                    (0..n).map(|i| ev.sample_loads(i)[c] / mass).collect(),
                ));
            }
        }
        angle_data.push((stem.clone(), angles));
        moment_data.push((stem.clone(), moments));
    }
    let titles: Vec<(String, String)> = groups
        .iter()
        .map(|(s, _)| (format!("{s}: joint angles"), format!("{s}: moment about X")))
        .collect();
    let mut angle_charts = Vec::new();
    let mut moment_charts = Vec::new();
    for (k, ((_, angles), (_, moments))) in angle_data.iter().zip(&moment_data).enumerate() {
        angle_charts.push(Chart {
            title: &titles[k].0,
            x_label: "gait cycle (%)",
            y_label: "deg",
            x: &x,
            series: angles.iter().map(|(l, y)| Series { label: l, y }).collect(),
            markers: markers.clone(),
            bands: Vec::new(),
        });
        if !moments.is_empty() {
            moment_charts.push(Chart {
                title: &titles[k].1,
                x_label: "gait cycle (%)",
                y_label: "Nm/kg",
                x: &x,
                series: moments
                    .iter()
                    .map(|(l, y)| Series { label: l, y })
                    .collect(),
                markers: markers.clone(),
                bands: Vec::new(),
            });
        }
    }
    let weight = mass * -model.gravity[2];
    let feet = model.foot_names();
    let grf: Vec<Curves> = ["x", "y", "z"]
        .iter()
        .map(|a| {
            feet.iter()
                .filter_map(|f| {
                    let c = column(&cols, &format!("grf.{f}.{a}"))?;
                    Some((
                        f.to_string(),
                        (0..n).map(|i| ev.sample_loads(i)[c] / weight).collect(),
                    ))
                })
                .collect()
        })
        .collect();
    let grf_titles = [
        "ground reaction, lateral (X)",
        "ground reaction, fore-aft (Y)",
        "ground reaction, vertical (Z)",
    ];
    let grf_charts: Vec<Chart> = grf
        .iter()
        .zip(grf_titles)
        .map(|(series, title)| Chart {
            title,
            x_label: "gait cycle (%)",
            y_label: "body weights",
            x: &x,
            series: series.iter().map(|(l, y)| Series { label: l, y }).collect(),
            markers: markers.clone(),
            bands: Vec::new(),
        })
        .collect();
    Ok(vec![
        (
            "joint_angles.svg".into(),
            stacked_svg(&angle_charts, 900, 260)?,
        ),
        (
            "joint_moments.svg".into(),
            stacked_svg(&moment_charts, 900, 260)?,
        ),
        (
            "ground_reactions.svg".into(),
            stacked_svg(&grf_charts, 900, 260)?,
        ),
    ])
}

/// Named curves, one value per sample.
type Curves = Vec<(String, Vec<f64>)>;

/// The first value of a cycle's samples that is not finite, as (sample, column), in the order
/// of `cycle.csv` (the clearance is left out: it is undefined where the other foot never
/// roots the kinematics, and written as an empty cell there).
pub fn first_non_finite(model: &Model, ev: &Evaluator) -> Option<(usize, String)> {
    let n = model.dofs.len();
    let columns = output_columns(model);
    (0..ev.samples()).find_map(|i| {
        let (q, qd, qdd) = ev.state(i);
        let state =
            [("q", q), ("qd", qd), ("qdd", qdd)]
                .into_iter()
                .find_map(|(prefix, values)| {
                    let k = values.iter().take(n).position(|x| !x.is_finite())?;
                    Some(format!("{prefix}.{}", model.dofs[k].name))
                });
        let name = state
            .or_else(|| (!ev.sta[i].is_finite()).then(|| "sta".to_string()))
            .or_else(|| {
                let k = ev.sample_loads(i).iter().position(|x| !x.is_finite())?;
                Some(
                    columns
                        .get(k)
                        .cloned()
                        .unwrap_or_else(|| format!("output {k}")),
                )
            })?;
        Some((i, name))
    })
}

/// The name of the sampled cycle's table among the files [`write_all`] writes.
pub const CYCLE_CSV: &str = "cycle.csv";

/// Writes `cycle.csv` and the plots into `dir` (created if needed); returns the paths written.
/// Nothing is written if a value is not finite (the error names the sample and the column) or
/// if a file would replace one of `inputs`, and each file is written whole or not at all.
pub fn write_all(
    dir: &Path,
    model: &Model,
    motion: &Motion,
    ev: &Evaluator,
    inputs: &[&Path],
) -> Result<Vec<PathBuf>, String> {
    if let Some((i, column)) = first_non_finite(model, ev) {
        return Err(format!(
            "the cycle's {column} at sample {i} ({:.1} % of the cycle) is not finite; nothing was written",
            100.0 * i as f64 / ev.samples().max(1) as f64
        ));
    }
    let mut csv = Vec::new();
    write_csv(model, ev, &mut csv)?;
    let mut files = vec![(CYCLE_CSV.to_string(), csv)];
    for (name, svg) in plots(model, motion, ev).map_err(|e| format!("plotting: {e}"))? {
        files.push((name, svg.into_bytes()));
    }
    crate::output::write_files(dir, &files, inputs).map_err(|e| e.to_string())
}
