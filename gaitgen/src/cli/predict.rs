//! `gaitgen predict [SPEC] --speed V --stride L [--from START] [-o DIR]`: a predicted cycle
//! through the interpreted model (reference values, tape gradients), with a progress bar.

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
use crate::optimise::{PredictOptions, Progress, Start, predict};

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
    let inputs: Vec<&Path> = args.spec.iter().map(|p| p.as_path()).collect();
    crate::output::check_dir(&args.output, &inputs)?;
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
        "predicting a cycle of model `{}` ({}) at {} m/s, stride {} m, from {}",
        model.name,
        args.spec
            .as_ref()
            .map_or(DEFAULT_MODEL.to_string(), |p| p.display().to_string()),
        args.speed,
        args.stride,
        args.from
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
            "effort {:.4}, largest violation {:.3e}",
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
    let path = args
        .output
        .join(if feasible { PREDICTED } else { UNCONVERGED });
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
    crate::output::create_dir(&args.output)?;
    crate::output::write_atomic(&path, result.cycle.to_toml(&header).as_bytes())?;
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
    let written = write_all(&args.output, &model, &motion, &ev).map_err(message)?;
    writeln!(out, "\nwrote {}", path.display()).map_err(write_err)?;
    for p in written {
        writeln!(out, "wrote {}", p.display()).map_err(write_err)?;
    }
    Ok(())
}
