//! `gaitgen cycle [SPEC] [--cycle CYCLE.toml] [-o DIR] [--samples N]`: a whole cycle through the
//! reference solver, its summary, CSV and plots.

use std::io::Write;
use std::path::Path;
use std::time::Instant;

use super::{CliError, DEFAULT_MODEL, count, load_or_default, message, write_err};
use crate::cycle::report::{Summary, first_non_finite, write_all};
use crate::cycle::{DEFAULT_CYCLE_PATH, Evaluator, MAX_SAMPLES, default_cycle};
use crate::dynamics::Reference;

/// Timed evaluations: at most this many, and no more once this many seconds have passed.
const TIMED_RUNS: usize = 5;
const TIMING_BUDGET: f64 = 0.5;

pub(super) fn run(
    spec: Option<&Path>,
    cycle_file: Option<&Path>,
    dir: &Path,
    samples: usize,
    out: &mut dyn Write,
) -> Result<(), CliError> {
    super::check_samples(samples, 2, MAX_SAMPLES)?;
    let inputs: Vec<&Path> = spec.into_iter().chain(cycle_file).collect();
    crate::output::check_dir(dir, &inputs)?;
    crate::output::check_outputs(dir, &[crate::cycle::report::CYCLE_CSV], &inputs)?;
    let model = load_or_default(spec)?;
    let (origin, (cycle, motion)) = match cycle_file {
        Some(path) => {
            let shown = path.display().to_string();
            let text = std::fs::read_to_string(path)
                .map_err(|e| message(format!("cannot read {shown}: {e}")))?;
            let loaded = crate::cycle::load(&shown, &text, &model)?;
            (shown, loaded)
        }
        None => match (spec, default_cycle(&model)) {
            (_, Ok(loaded)) => (DEFAULT_CYCLE_PATH.to_string(), loaded),
            (None, Err(e)) => return Err(e.into()),
            (Some(path), Err(e)) => {
                return Err(message(format!(
                    "{}: the embedded default cycle does not fit this model ({} problem{}, the first: {}); \
                     give the model's own cycle with --cycle FILE (`gaitgen fit` makes one from sampled angles)",
                    path.display(),
                    e.diagnostics.len(),
                    if e.diagnostics.len() == 1 { "" } else { "s" },
                    e.diagnostics
                        .first()
                        .map_or(String::new(), |d| d.message.clone()),
                )));
            }
        },
    };
    writeln!(
        out,
        "model `{}` ({}): {}, {}, {}, {:.1} kg",
        model.name,
        spec.map_or(DEFAULT_MODEL.to_string(), |p| p.display().to_string()),
        count(model.segments.len(), "segment"),
        count(model.dofs.len(), "DOF"),
        count(model.phases.len(), "phase"),
        model.total_mass()
    )
    .map_err(write_err)?;
    writeln!(
        out,
        "cycle {origin}: period {} s, {} Fourier coefficients{}, {samples} samples, reference solver\n",
        cycle.period,
        cycle.coefficient_count(),
        if cycle.symmetric { " (symmetric)" } else { "" }
    )
    .map_err(write_err)?;

    let mut reference = Reference::new(&model);
    let mut ev = Evaluator::new(&model, samples, motion.max_order());
    // Every run gives the same numbers; the median time is reported.
    let mut times = Vec::with_capacity(TIMED_RUNS);
    let start = Instant::now();
    while times.is_empty()
        || (times.len() < TIMED_RUNS && start.elapsed().as_secs_f64() < TIMING_BUDGET)
    {
        let t = Instant::now();
        ev.run(&motion, &mut reference);
        times.push(t.elapsed().as_secs_f64());
    }
    times.sort_by(f64::total_cmp);
    let seconds = times[times.len() / 2];

    if let Some((i, column)) = first_non_finite(&model, &ev) {
        return Err(message(format!(
            "{origin}: the cycle's {column} at sample {i} is not finite (are the cycle's \
             coefficients and period within range?); nothing was written"
        )));
    }
    let summary = Summary::of(&model, &ev);
    out.write_all(summary.table(&model, Some(seconds)).as_bytes())
        .map_err(write_err)?;
    let written = write_all(dir, &model, &motion, &ev, &inputs).map_err(message)?;
    writeln!(out).map_err(write_err)?;
    for path in written {
        writeln!(out, "wrote {}", path.display()).map_err(write_err)?;
    }
    Ok(())
}
