//! `gaitgen predict [SPEC] --speed V --stride L [--from START] [--track NORMATIVE|CSV
//! --track-weight W] [-o DIR]`: a predicted cycle through the interpreted model (reference
//! values, tape gradients), with a progress bar; the objective is the effort, plus the tracking
//! of reference curves when asked.

use std::io::Write;
use std::time::Duration;

use indicatif::{ProgressBar, ProgressStyle};

use super::{CliError, DEFAULT_MODEL, PredictArgs, load_or_default, message, write_err};
use std::path::Path;

/// The most samples per predicted cycle: each evaluation and gradient runs over all of them.
const MAX_SAMPLES: usize = 10_000;
/// Walking speeds a prediction is asked for, m/s (the fastest walking is about 2.5 m/s).
const SPEED_RANGE: [f64; 2] = [0.1, 5.0];
/// Stride lengths, both steps, m.
const STRIDE_RANGE: [f64; 2] = [0.1, 4.0];
/// The file of a prediction that ended within the constraint tolerances, and of one that did
/// not (written so that the work is not lost, under a name that says what it is).
const PREDICTED: &str = "predicted_cycle.toml";
const UNCONVERGED: &str = "unconverged_cycle.toml";
use crate::cycle::report::{Summary, write_all};
use crate::cycle::{Evaluator, Interpreted, Motion, default_cycle};
use crate::optimise::predict::default_effort_at;
use crate::optimise::{
    NormativeWeights, Objective, PredictOptions, Progress, Start, Term, Tracking, predict,
};

/// The tracking weight when `--track` is given without `--track-weight`.
const TRACK_WEIGHT: f64 = 0.1;

/// The objective: the effort, plus `--track-weight` times the tracking of `--track`.
fn objective(args: &PredictArgs, model: &crate::Model) -> Result<Objective, CliError> {
    let Some(track) = &args.track else {
        if let Some(w) = args.track_weight {
            return Err(message(format!(
                "--track-weight {w} needs --track normative or --track FILE.csv"
            )));
        }
        return Ok(Objective::effort());
    };
    let weight = args.track_weight.unwrap_or(TRACK_WEIGHT);
    if !(weight.is_finite() && weight >= 0.0) {
        return Err(message(format!(
            "--track-weight must be a finite number of at least 0, not {weight}"
        )));
    }
    let tracking = if track.eq_ignore_ascii_case("normative") {
        Tracking::normative(model, NormativeWeights::default())
            .map_err(|e| message(format!("--track normative: {e}")))?
    } else {
        let text = std::fs::read_to_string(track)
            .map_err(|e| message(format!("--track: cannot read {track}: {e}")))?;
        Tracking::from_csv(model, track, &text).map_err(|e| message(format!("--track {e}")))?
    };
    Ok(Objective::effort().with(weight, Term::Tracking(tracking)))
}

pub(super) fn run(args: &PredictArgs, out: &mut dyn Write) -> Result<(), CliError> {
    if !(args.time_limit.is_finite() && args.time_limit > 0.0) {
        return Err(message(format!(
            "--time-limit must be a positive number of seconds, not {}",
            args.time_limit
        )));
    }
    super::check_samples(args.samples, 4, MAX_SAMPLES)?;
    for (what, value, [lo, hi]) in [
        ("--speed", args.speed, SPEED_RANGE),
        ("--stride", args.stride, STRIDE_RANGE),
    ] {
        if !(lo..=hi).contains(&value) {
            return Err(message(format!(
                "{what} must be from {lo} to {hi}, not {value}"
            )));
        }
    }
    let from = Path::new(&args.from);
    let inputs: Vec<&Path> = args
        .spec
        .iter()
        .map(|p| p.as_path())
        .chain((!matches!(args.from.as_str(), "standing" | "default")).then_some(from))
        .collect();
    crate::output::check_dir(&args.output, &inputs)?;
    crate::output::check_outputs(
        &args.output,
        &[PREDICTED, UNCONVERGED, crate::cycle::report::CYCLE_CSV],
        &inputs,
    )?;
    let model = load_or_default(args.spec.as_deref())?;
    let start = match args.from.as_str() {
        "standing" => Start::Standing,
        "default" => Start::Cycle(Box::new(default_cycle(&model)?.0)),
        path => {
            let text = std::fs::read_to_string(path)
                .map_err(|e| message(format!("cannot read {path}: {e}")))?;
            Start::Cycle(Box::new(crate::cycle::load(path, &text, &model)?.0))
        }
    };
    let interpreted =
        || Interpreted::new(&model).map_err(|e| message(format!("cannot differentiate: {e}")));
    let mut options = PredictOptions::new(args.speed, args.stride);
    options.objective = objective(args, &model)?;
    options.start = start;
    options.samples = args.samples;
    options.solver.time_limit =
        Some(Duration::try_from_secs_f64(args.time_limit).map_err(|_| {
            message(format!(
                "--time-limit {} s is more than this machine can count",
                args.time_limit
            ))
        })?);
    options.solver.max_outer_iterations = args.iterations;
    writeln!(
        out,
        "predicting a cycle of model `{}` ({}) at {} m/s, stride {} m, from {}{}",
        model.name,
        args.spec
            .as_ref()
            .map_or(DEFAULT_MODEL.to_string(), |p| p.display().to_string()),
        args.speed,
        args.stride,
        args.from,
        args.track.as_ref().map_or(String::new(), |t| format!(
            ", tracking {t} (weight {})",
            args.track_weight.unwrap_or(TRACK_WEIGHT)
        ))
    )
    .map_err(write_err)?;
    // The bar runs over the time limit; it draws only on a terminal.
    let bar = ProgressBar::new((args.time_limit * 10.0) as u64);
    if let Ok(style) = ProgressStyle::with_template("{bar:30} {elapsed:>4} outer {prefix} {msg}") {
        bar.set_style(style);
    }
    let result = predict(interpreted()?, options, &mut |p: &Progress| {
        bar.set_position((p.elapsed.as_secs_f64() * 10.0) as u64);
        bar.set_prefix(p.outer_iteration.to_string());
        bar.set_message(format!(
            "objective {:.4}, largest violation {:.3e}",
            p.objective, p.max_violation
        ));
        true
    })
    .map_err(|e| message(e.to_string()))?;
    bar.finish_and_clear();
    out.write_all(result.report().as_bytes())
        .map_err(write_err)?;

    let violation = result.worst.as_ref().map_or(0.0, |(_, v)| *v);
    let feasible = violation <= 1.0;
    let name = if feasible { PREDICTED } else { UNCONVERGED };
    let path = args.output.join(name);
    let header = format!(
        "{} by gaitgen {} for model `{}`: {} m/s, stride {} m, from {}.{}",
        if feasible {
            "Predicted"
        } else {
            "NOT a prediction: unconverged point"
        },
        env!("CARGO_PKG_VERSION"),
        model.name,
        args.speed,
        args.stride,
        args.from,
        if feasible {
            String::new()
        } else {
            format!(" Largest constraint violation {violation:.3} of its tolerance.")
        }
    );
    crate::output::write_files(
        &args.output,
        &[(name, result.cycle.to_toml(&header))],
        &inputs,
    )?;
    if !feasible {
        return Err(message(format!(
            "the prediction failed: it ended ({}) with a constraint violated by {violation:.3} \
             times its tolerance, so the point reached does not walk as asked; it was saved as {} \
             (not a prediction). Try a speed and stride nearer the normal ones, a longer \
             --time-limit or more --iterations",
            result.solution.status,
            path.display()
        )));
    }
    let motion = Motion::bind(&result.cycle, &model)
        .map_err(|_| message("the predicted cycle does not bind (a bug)".to_string()))?;
    let mut ev = Evaluator::new(&model, args.samples, motion.max_order());
    let mut reference = crate::dynamics::Reference::new(&model);
    ev.run(&motion, &mut reference);
    let summary = Summary::of(&model, &ev);
    writeln!(out).map_err(write_err)?;
    out.write_all(summary.table(&model, None).as_bytes())
        .map_err(write_err)?;
    if let Ok((stride, effort)) = default_effort_at(interpreted()?, args.speed, args.samples) {
        writeln!(
            out,
            "effort of the default cycle at {} m/s (stride {stride:.3} m): {effort:.4}",
            args.speed
        )
        .map_err(write_err)?;
    }
    let written = write_all(&args.output, &model, &motion, &ev, &inputs).map_err(message)?;
    writeln!(out, "\nwrote {}", path.display()).map_err(write_err)?;
    for p in written {
        writeln!(out, "wrote {}", p.display()).map_err(write_err)?;
    }
    Ok(())
}
