//! `gaitgen cycle [SPEC] [--cycle CYCLE.toml] [-o DIR] [--samples N]`: a whole cycle through the
//! reference solver, its summary, CSV and plots.

use std::io::Write;
use std::path::Path;
use std::time::Instant;

use super::{CliError, DEFAULT_MODEL, load_or_default, message, write_err};
use crate::cycle::report::{Summary, write_all};
use crate::cycle::{DEFAULT_CYCLE_PATH, Evaluator, default_cycle};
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
    if samples < 2 {
        return Err(message(format!(
            "--samples must be at least 2, not {samples}"
        )));
    }
    let model = load_or_default(spec)?;
    let (origin, (cycle, motion)) = match cycle_file {
        Some(path) => {
            let shown = path.display().to_string();
            let text = std::fs::read_to_string(path)
                .map_err(|e| message(format!("cannot read {shown}: {e}")))?;
            let loaded = crate::cycle::load(&shown, &text, &model)?;
            (shown, loaded)
        }
        None => (DEFAULT_CYCLE_PATH.to_string(), default_cycle(&model)?),
    };
    writeln!(
        out,
        "model `{}` ({}): {} segments, {} DOFs, {} phases, {:.1} kg",
        model.name,
        spec.map_or(DEFAULT_MODEL.to_string(), |p| p.display().to_string()),
        model.segments.len(),
        model.dofs.len(),
        model.phases.len(),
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

    let summary = Summary::of(&model, &ev);
    out.write_all(summary.table(&model, Some(seconds)).as_bytes())
        .map_err(write_err)?;
    let written = write_all(dir, &model, &motion, &ev).map_err(message)?;
    writeln!(out).map_err(write_err)?;
    for path in written {
        writeln!(out, "wrote {}", path.display()).map_err(write_err)?;
    }
    Ok(())
}
