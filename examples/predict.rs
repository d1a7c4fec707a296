//! Gait prediction from a standing start through the generated model:
//!
//! ```text
//! cargo run --release --example predict -- [SECONDS] [DIR] [OUTER_ITERATIONS] [TRACK_WEIGHT]
//! ```
//!
//! Walks at 1.1 m/s with 1.2 m strides, with the least effort (squared joint torques per
//! kilogram) under every default constraint, plus TRACK_WEIGHT times the tracking of the
//! normative joint angles and pelvis tilt (`Tracking::normative`) if given; prints the solver's progress and figures and the
//! effort of the default cycle at the same speed, and writes `predicted_cycle.toml`, its CSV
//! and plots into DIR (default `gaitgen-prediction`). SECONDS (default 600) limits the run.

use std::time::{Duration, Instant};

use gaitgen::cycle::report::{Summary, write_all};
use gaitgen::cycle::{CycleModel, Evaluator, Motion};
use gaitgen::optimise::predict::default_effort_at;
use gaitgen::optimise::{NormativeWeights, PredictOptions, Progress, Term, Tracking, predict};
use generated_model::Generated;

fn main() {
    let mut args = std::env::args().skip(1);
    let seconds: f64 = args.next().and_then(|s| s.parse().ok()).unwrap_or(600.0);
    let dir = std::path::PathBuf::from(args.next().unwrap_or("gaitgen-prediction".into()));
    let outer: Option<usize> = args.next().and_then(|s| s.parse().ok());
    let track: Option<f64> = args.next().and_then(|s| s.parse().ok());
    let (speed, stride) = (1.1, 1.2);
    let mut options = PredictOptions::new(speed, stride);
    if let Some(w) = track {
        let model = generated_model::model().expect("the shipped model is valid");
        let tracking = Tracking::normative(&model, NormativeWeights::default())
            .expect("the default model has the normative joints");
        options.objective = options.objective.with(w, Term::Tracking(tracking));
    }
    options.solver.time_limit = Some(Duration::from_secs_f64(seconds));
    if let Some(outer) = outer {
        options.solver.max_outer_iterations = outer;
    }
    let generated = Generated::new().expect("the shipped model is valid");
    let model = generated.model().clone();
    let mut shown = Instant::now();
    let result = predict(generated, options, &mut |p: &Progress| {
        if shown.elapsed() > Duration::from_secs(2) {
            shown = Instant::now();
            eprintln!(
                "{:6.1} s  outer {:3}  evaluations {:7}  effort {:.4}  largest violation {:.3e}",
                p.elapsed.as_secs_f64(),
                p.outer_iteration,
                p.evaluations,
                p.objective,
                p.max_violation
            );
        }
        true
    })
    .expect("a prediction");
    print!("{}", result.report());

    let generated = Generated::new().expect("the shipped model is valid");
    let (default_stride, effort) =
        default_effort_at(generated, speed, 100).expect("the default cycle binds");
    println!(
        "effort of the default cycle at {speed} m/s (stride {default_stride:.3} m): {effort:.4}; predicted {:.4}",
        gaitgen::optimise::predict::effort_of(
            Generated::new().expect("the shipped model is valid"),
            &result.cycle,
            100
        )
        .expect("the prediction binds")
    );

    std::fs::create_dir_all(&dir).expect("the output folder");
    let path = dir.join("predicted_cycle.toml");
    let header = format!(
        "Predicted by examples/predict.rs: {speed} m/s, stride {stride} m, from standing{}.",
        track.map_or(String::new(), |w| format!(
            ", effort plus {w} times the normative tracking"
        ))
    );
    std::fs::write(&path, result.cycle.to_toml(&header)).expect("the cycle file");
    let motion = Motion::bind(&result.cycle, &model).expect("the prediction binds");
    let mut ev = Evaluator::new(&model, 100, motion.max_order());
    ev.run(
        &motion,
        &mut Generated::new().expect("the shipped model is valid"),
    );
    println!();
    print!("{}", Summary::of(&model, &ev).table(&model, None));
    println!("\nwrote {}", path.display());
    for p in write_all(&dir, &model, &motion, &ev, &[]).expect("the plots") {
        println!("wrote {}", p.display());
    }
    let path = dir.join("sagittal_vs_normative.svg");
    std::fs::write(&path, against_normative(&model, &motion, &ev)).expect("the plot");
    println!("wrote {}", path.display());
}

/// Prints how the prediction's sagittal angles and moments compare with the normative means
/// (RMS deviation, Pearson r, peaks) and plots them over the normative mean +- 1 SD.
fn against_normative(model: &gaitgen::Model, motion: &Motion, ev: &Evaluator) -> String {
    use gaitgen::optimise::tracking::normative_curve;
    use gaitgen::plot::{Chart, Series, stacked_svg};
    use gaitgen_suite::normative::{SAGITTAL_MOMENTS, at_percents, curve, pearson};
    let deg = std::f64::consts::PI / 180.0;
    let rms = gaitgen_suite::heel_strike::sagittal_angle_rms(model, ev, motion).expect("normative");
    println!(
        "sagittal angles, RMS deviation from the normative means (deg): {}",
        rms.iter()
            .map(|(n, r)| format!("{n} {:.1}", r.to_degrees()))
            .collect::<Vec<_>>()
            .join(", ")
    );
    let cols = gaitgen::table::output_columns(model);
    let mass = model.total_mass();
    let column = |name: &str| -> Vec<f64> {
        let c = cols.iter().position(|c| c == name).expect("a column");
        (0..ev.samples()).map(|i| ev.sample_loads(i)[c]).collect()
    };
    let angle = |name: &str| -> Vec<f64> {
        let d = model.dof_id(name).expect("a DOF");
        (0..ev.samples()).map(|i| ev.state(i).0[d]).collect()
    };
    let extreme = |v: &[f64], f: fn(f64, f64) -> f64| v.iter().copied().reduce(f).unwrap_or(0.0);
    let knee: Vec<f64> = angle("right_knee_x").iter().map(|q| -q / deg).collect();
    let hip_z: Vec<f64> = angle("right_hip_z").iter().map(|q| q / deg).collect();
    println!(
        "knee flexion {:.1} to {:.1} deg (normative about 5 to 60); hip rotation {:.1} to {:.1} deg",
        extreme(&knee, f64::min),
        extreme(&knee, f64::max),
        extreme(&hip_z, f64::min),
        extreme(&hip_z, f64::max)
    );
    // Plug-in Gait angles (deg) and the Schwartz moments (Nm/kg).
    let mut panels: Vec<(String, Vec<f64>, gaitgen_suite::normative::Curve)> = Vec::new();
    let mean_tilt = {
        let (t, _) = normative_curve("PelvisAngles", "X", 1.0).expect("normative");
        t.value.iter().sum::<f64>() / t.value.len() as f64
    };
    for (label, variable, dof, sign, offset) in [
        (
            "hip flexion (deg)",
            "HipAngles",
            "right_hip_x",
            1.0,
            mean_tilt,
        ),
        (
            "knee flexion (deg)",
            "KneeAngles",
            "right_knee_x",
            -1.0,
            0.0,
        ),
        (
            "ankle dorsiflexion (deg)",
            "AnkleAngles",
            "right_ankle_x",
            1.0,
            0.0,
        ),
    ] {
        let ours: Vec<f64> = angle(dof).iter().map(|q| sign * q / deg + offset).collect();
        let norm = curve(variable, "X", 1.0).expect("normative");
        panels.push((label.into(), at_percents(&ours, &norm.percent), norm));
    }
    for (joint, variable, sign, label) in SAGITTAL_MOMENTS {
        let ours: Vec<f64> = column(&format!("moment.{joint}.x"))
            .iter()
            .map(|m| sign * m / mass)
            .collect();
        let norm = curve(variable, "X", 1e-3).expect("normative");
        let r = pearson(&at_percents(&ours, &norm.percent[..50]), &norm.mean[..50]);
        println!(
            "{label}: peak {:.2} Nm/kg (normative {:.2}), Pearson r {r:.2}",
            extreme(&ours, f64::max),
            extreme(&norm.mean, f64::max)
        );
        panels.push((
            format!("{label} moment (Nm/kg)"),
            at_percents(&ours, &norm.percent),
            norm,
        ));
    }
    let charts: Vec<Chart> = panels
        .iter()
        .map(|(label, ours, norm)| Chart {
            title: label,
            x_label: "gait cycle (%)",
            y_label: label,
            x: &norm.percent,
            series: vec![
                Series {
                    label: "prediction",
                    y: ours,
                },
                Series {
                    label: "Schwartz et al. 2008 (mean, +-1 SD)",
                    y: &norm.mean,
                },
            ],
            markers: Vec::new(),
            bands: vec![(1, &norm.lower, &norm.upper)],
        })
        .collect();
    stacked_svg(&charts, 900, 220).expect("the charts")
}
