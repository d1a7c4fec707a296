//! The main job, `cargo run --release` from the workspace root: runs the embedded default walking
//! cycle (`gaitgen/src/cycle/default_cycle.toml`) through the generated default model, prints
//! peak joint moments, peak ground reactions, the kinematic consistency residuals, the
//! evaluation time per cycle and the agreement with the interpreted reference, compares the
//! sagittal moments with the normative curves they should resemble, and writes the CSV of every
//! sample and SVG plots to `gaitgen-output/` (or the folder given as the first argument).
//!
//! A user's own model and cycle run the same way through `gaitgen cycle SPEC --cycle FILE`.

use std::path::PathBuf;
use std::process::ExitCode;
use std::time::Instant;

use gaitgen::cycle::mirror::Mirror;
use gaitgen::cycle::report::{Summary, write_all};
use gaitgen::cycle::{DEFAULT_CYCLE_PATH, Evaluator, default_cycle};
use gaitgen::dynamics::Reference;
use gaitgen::plot::{Chart, Series, stacked_svg};
use gaitgen::table::output_columns;
use gaitgen_suite::heel_strike::{moment_jumps, sagittal_angle_rms};
use gaitgen_suite::normative::{SAGITTAL_MOMENTS, at_percents, curve, pearson, pearson_where};
use generated_model::Generated;

const SAMPLES: usize = 100;

fn main() -> ExitCode {
    match run() {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {e}");
            ExitCode::from(1)
        }
    }
}

/// Median seconds per call of `f`, over `batches` batches of `per_batch` calls.
fn median_time(batches: usize, per_batch: usize, mut f: impl FnMut()) -> f64 {
    let mut times: Vec<f64> = (0..batches)
        .map(|_| {
            let start = Instant::now();
            for _ in 0..per_batch {
                f();
            }
            start.elapsed().as_secs_f64() / per_batch as f64
        })
        .collect();
    times.sort_by(f64::total_cmp);
    times[times.len() / 2]
}

fn run() -> Result<(), Box<dyn std::error::Error>> {
    let out_dir = PathBuf::from(
        std::env::args()
            .nth(1)
            .unwrap_or_else(|| "gaitgen-output".into()),
    );
    let mut generated = Generated::new()?;
    let model = generated_model::model()?;
    let (cycle, motion) = default_cycle(&model)?;
    println!(
        "default model `{}` ({}): {} segments, {} DOFs, {} phases, {:.1} kg",
        model.name,
        generated_model::SKELETON_PATH,
        model.segments.len(),
        model.dofs.len(),
        model.phases.len(),
        model.total_mass()
    );
    println!(
        "default cycle ({DEFAULT_CYCLE_PATH}): period {} s, {} Fourier coefficients{}, {SAMPLES} samples",
        cycle.period,
        cycle.coefficient_count(),
        if cycle.symmetric { " (symmetric)" } else { "" }
    );

    let mut ev = Evaluator::new(&model, SAMPLES, 5);
    ev.run(&motion, &mut generated);

    // The same cycle through the interpreted reference: the same numbers.
    let mut reference = Reference::new(&model);
    let mut check = Evaluator::new(&model, SAMPLES, 5);
    check.run(&motion, &mut reference);
    let mut largest = 0.0f64;
    for i in 0..SAMPLES {
        for (g, r) in ev.sample_loads(i).iter().zip(check.sample_loads(i)) {
            largest = largest.max((g - r).abs() / r.abs().max(1.0));
        }
    }

    // Rough timings (the benchmarks give the real figures).
    let mut loads_only = Evaluator::new(&model, SAMPLES, 5).with_residuals(false);
    let t_generated = median_time(15, 40, || loads_only.run(&motion, &mut generated));
    let mut half = Evaluator::new(&model, SAMPLES, 5)
        .with_residuals(false)
        .with_mirror(Mirror::of(&mut generated)?);
    let t_half = median_time(15, 40, || half.run(&motion, &mut generated));
    let t_full = median_time(15, 40, || ev.run(&motion, &mut generated));
    let t_reference = median_time(5, 10, || check.run(&motion, &mut reference));

    let summary = Summary::of(&model, &ev);
    println!();
    print!("{}", summary.table(&model, None));

    println!(
        "\nsagittal joint moments against the normative means (Schwartz et al. 2008, free speed):"
    );
    println!(
        "{:<20} {:>12} {:>12} {:>10} {:>22}",
        "", "peak Nm/kg", "normative", "Pearson r", "r outside dbl. stance"
    );
    // The normative percentages (0, 2, ..., 98) outside the model's double stances.
    let single: Vec<bool> = (0..50)
        .map(|j| {
            let (part, _, _) = motion.phase_at(j as f64 / 50.0 * motion.period);
            part.kind() == gaitgen::spec::PhaseKind::SingleStance
        })
        .collect();
    let cols = output_columns(&model);
    let mass = model.total_mass();
    let mut compared = Vec::new();
    for (joint, variable, sign, label) in SAGITTAL_MOMENTS {
        let c = cols
            .iter()
            .position(|c| *c == format!("moment.{joint}.x"))
            .ok_or_else(|| format!("the model has no joint `{joint}`"))?;
        let ours: Vec<f64> = (0..SAMPLES)
            .map(|i| sign * ev.sample_loads(i)[c] / mass)
            .collect();
        let norm = curve(variable, "X", 1e-3)?;
        let at = at_percents(&ours, &norm.percent[..50]);
        let r = pearson(&at, &norm.mean[..50]);
        let r_single = pearson_where(&at, &norm.mean[..50], &single);
        let peak = |v: &[f64]| v.iter().copied().fold(f64::NEG_INFINITY, f64::max);
        println!(
            "{:<20} {:>12.3} {:>12.3} {:>10.3} {:>22.3}",
            label,
            peak(&ours),
            peak(&norm.mean),
            r,
            r_single
        );
        compared.push((label, at_percents(&ours, &norm.percent), norm));
    }
    let rms = sagittal_angle_rms(&model, &ev, &motion)?;
    println!(
        "sagittal angles, RMS deviation from the normative means (deg): {}",
        rms.iter()
            .map(|(name, r)| format!("{name} {:.2}", r.to_degrees()))
            .collect::<Vec<_>>()
            .join(", ")
    );
    let (jumps, grf_jump) = moment_jumps(&model, &motion, &mut generated);
    let largest_jump = |upper: bool| {
        jumps
            .iter()
            .filter(|j| j.upper_body == upper)
            .flat_map(|j| j.at.iter().map(move |v| (*v, j.joint.as_str())))
            .fold((0.0, ""), |a, b| if b.0 > a.0 { b } else { a })
    };
    let ((legs, leg), (upper, top)) = (largest_jump(false), largest_jump(true));
    println!(
        "jumps at heel strike (one-sided values at the strike, old stance minus new): largest \
         joint moment {legs:.3} Nm/kg in the legs ({leg}), {upper:.4} Nm/kg in the upper body \
         ({top}); total ground reaction {:.3} BW at right, {:.3} BW at left heel strike",
        grf_jump[0], grf_jump[1]
    );

    println!(
        "\nevaluation of one {SAMPLES}-sample cycle (trajectories included): generated {:.1} us \
         ({:.1} us evaluating half and mirroring it, {:.1} us with the consistency residuals), \
         reference {:.1} us ({:.1} times slower); largest relative difference generated vs \
         reference {largest:.1e}",
        t_generated * 1e6,
        t_half * 1e6,
        t_full * 1e6,
        t_reference * 1e6,
        t_reference / t_generated
    );
    for path in write_all(&out_dir, &model, &motion, &ev, &[])? {
        println!("wrote {}", path.display());
    }
    // The sagittal moments over the normative mean +- 1 SD.
    let charts: Vec<Chart> = compared
        .iter()
        .map(|(label, ours, norm)| Chart {
            title: label,
            x_label: "gait cycle (%)",
            y_label: "Nm/kg",
            x: &norm.percent,
            series: vec![
                Series {
                    label: "default cycle",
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
    let path = out_dir.join("sagittal_moments_vs_normative.svg");
    std::fs::write(&path, stacked_svg(&charts, 900, 260)?)
        .map_err(|e| format!("cannot write {}: {e}", path.display()))?;
    println!("wrote {}", path.display());
    Ok(())
}
