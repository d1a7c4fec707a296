//! `gaitgen id SPEC --coordinates TRIAL.(mot|c3d) [--grf GRF.(mot|c3d)]
//! [--loads LOADS.(toml|xml)] [--coordinate-map MAP.toml] [--phase NAME] [--cutoff HZ|none]
//! [--from S --to S] [--frame opensim|gaitgen|walk+x|...] [-o DIR]`: inverse dynamics of a
//! measured trial ([`crate::measured`]).
//!
//! The output folder is checked before any work; the files (three tables, two plots) are
//! rendered in full before the first is written, each written atomically, so an error leaves
//! none of them behind. A progress bar runs on stderr for trials of at least
//! [`PROGRESS_FRAMES`] frames, only when stderr is a terminal.

use std::io::{IsTerminal, Write};
use std::path::Path;

use indicatif::{ProgressBar, ProgressStyle};

use super::{CliError, IdArgs, load, message, write_err};
use crate::LoadError;
use crate::measured::{self, Frame, IdError, Method, Request, results};
use crate::output::{check_dir, create_dir, write_atomic};

fn cli_error(e: IdError) -> CliError {
    match e {
        IdError::Message(m) => message(m),
        IdError::Located(e) => CliError::Load(LoadError::Spec(e)),
    }
}

/// `none`, or a frequency in Hz.
pub(super) fn parse_cutoff(text: &str) -> Result<Option<f64>, CliError> {
    if text.trim().eq_ignore_ascii_case("none") {
        return Ok(None);
    }
    match text.trim().parse::<f64>() {
        Ok(c) if c.is_finite() && c > 0.0 => Ok(Some(c)),
        _ => Err(message(format!(
            "--cutoff `{text}`: give a frequency in Hz above 0 (e.g. 6), or `none` to skip \
             filtering"
        ))),
    }
}

/// Trials of at least this many frames get a progress bar (on a terminal).
pub const PROGRESS_FRAMES: usize = 2000;

/// The frame asked for; `None`: the default for the coordinates' kind of file (OpenSim's for
/// `.mot` / `.sto`, the walked lab's for a C3D).
fn frame(asked: Option<&str>) -> Result<Option<Frame>, CliError> {
    match asked {
        None => Ok(None),
        Some(text) => Frame::parse(text).map(Some).ok_or_else(|| {
            message(format!(
                "--frame `{text}`: give `opensim` (X forward, Y up, Z right), `gaitgen` (X \
                 right, Y forward, Z up), or for a Z-up lab the axis walked along: `walk+x`, \
                 `walk-x`, `walk+y`, `walk-y`"
            ))
        }),
    }
}

/// The names of the files one trial writes.
const OUTPUTS: [&str; 5] = [
    results::INVERSE_DYNAMICS,
    results::JOINT_LOADS,
    results::RESIDUALS,
    measured::plots::SAGITTAL_MOMENTS,
    measured::plots::GROUND_REACTIONS,
];

/// An error if one of a trial's outputs in `dir` would replace one of `inputs` (e.g. a
/// coordinates file named inverse_dynamics.sto in the output folder).
fn check_outputs(dir: &Path, inputs: &[&Path]) -> Result<(), CliError> {
    Ok(crate::output::check_outputs(dir, &OUTPUTS, inputs)?)
}

/// Writes a trial's files into `dir` (created if needed), each atomically, none if one would
/// replace one of `inputs`; their paths.
fn write_files(
    dir: &Path,
    files: &results::Files,
    inputs: &[&Path],
) -> Result<Vec<String>, CliError> {
    let mut written: Vec<(&str, &String)> = vec![
        (results::INVERSE_DYNAMICS, &files.inverse_dynamics),
        (results::JOINT_LOADS, &files.joint_loads),
        (results::RESIDUALS, &files.residuals),
    ];
    written.extend(files.plots.iter().map(|(n, t)| (n.as_str(), t)));
    Ok(crate::output::write_files(dir, &written, inputs)?
        .iter()
        .map(|p| p.display().to_string())
        .collect())
}

pub(super) fn run(args: &IdArgs, out: &mut dyn Write) -> Result<(), CliError> {
    let cutoff = parse_cutoff(&args.cutoff)?;
    let frame = frame(args.frame.as_deref())?;
    let method = Method::parse(&args.method).ok_or_else(|| {
        message(format!(
            "--method `{}`: give `measured` or `distributed`",
            args.method
        ))
    })?;
    if args.coordinates.is_none() && args.batch.is_none() {
        return Err(message(
            "give the trial's --coordinates (or a folder of trials with --batch)",
        ));
    }
    let mut inputs = vec![args.spec.as_path()];
    inputs.extend(args.coordinates.as_deref());
    inputs.extend(args.batch.as_deref());
    inputs.extend(args.grf.as_deref());
    inputs.extend(args.loads.as_deref());
    inputs.extend(args.coordinate_map.as_deref());
    check_dir(&args.output, &inputs)?;
    let model = load(&args.spec, args.scale)?;
    let request = Request {
        spec: args.spec.display().to_string(),
        coordinates: args.coordinates.clone().unwrap_or_default(),
        grf: args.grf.clone(),
        loads: args.loads.clone(),
        coordinate_map: args.coordinate_map.clone(),
        phase: args.phase.clone(),
        cutoff,
        from: args.from,
        to: args.to,
        frame,
        method,
    };
    if let Some(dir) = &args.batch {
        return run_batch(&model, dir, &request, &args.output, &inputs, out);
    }
    check_outputs(&args.output, &inputs)?;
    let terminal = std::io::stderr().is_terminal();
    let mut bar: Option<ProgressBar> = None;
    let mut progress = |done: usize, all: usize| {
        if !terminal || all < PROGRESS_FRAMES {
            return;
        }
        let bar = bar.get_or_insert_with(|| {
            let bar = ProgressBar::new(all as u64);
            if let Ok(style) = ProgressStyle::with_template("{bar:30} {pos}/{len} frames {eta}") {
                bar.set_style(style);
            }
            bar
        });
        bar.set_position(done as u64);
    };
    let result = measured::run_with_progress(&model, &request, &mut progress);
    if let Some(bar) = &bar {
        bar.finish_and_clear();
    }
    let measured::Analysis { files, summary, .. } = result.map_err(cli_error)?;
    let paths = write_files(&args.output, &files, &inputs)?;
    write!(out, "{summary}").map_err(write_err)?;
    writeln!(out, "wrote {}", paths.join(", ")).map_err(write_err)
}

/// The summary table of a batch.
pub const BATCH_SUMMARY: &str = "batch_summary.csv";

/// `--batch DIR`: every trial of the folder across the cores, each into `OUTPUT/NAME/`, and
/// a row per trial in `OUTPUT/batch_summary.csv` and on the screen. A trial that fails does
/// not stop the others; the command fails after writing them if any did.
fn run_batch(
    model: &crate::Model,
    dir: &Path,
    request: &Request,
    output: &Path,
    inputs: &[&Path],
    out: &mut dyn Write,
) -> Result<(), CliError> {
    use measured::batch::{find_trials, run_all};
    let trials = find_trials(dir).map_err(cli_error)?;
    for t in &trials {
        let mut all = inputs.to_vec();
        all.push(&t.coordinates);
        all.extend(t.grf.as_deref());
        check_outputs(&output.join(&t.name), &all)?;
    }
    let threads = rayon::current_num_threads();
    writeln!(
        out,
        "{} trials in {} on {threads} thread{}",
        trials.len(),
        dir.display(),
        if threads == 1 { "" } else { "s" }
    )
    .map_err(write_err)?;
    let started = std::time::Instant::now();
    let analyses = run_all(model, &trials, request);
    let seconds = started.elapsed().as_secs_f64();
    let names = results::residual_names(model);
    let mut header = vec![
        "trial".to_string(),
        "frames".into(),
        "start".into(),
        "end".into(),
    ];
    header.extend(names.iter().map(|n| format!("{n}_rms")));
    // Per trial: its figures (empty for a trial that failed) and the first line of its error
    // (empty for one that did not).
    let mut rows: Vec<(Vec<String>, String)> = Vec::new();
    let mut failed = Vec::new();
    for (trial, analysis) in trials.iter().zip(&analyses) {
        let mut cells = vec![trial.name.clone()];
        let error = match analysis {
            Ok(a) => {
                write_files(&output.join(&trial.name), &a.files, inputs)?;
                let s = &a.summary;
                cells.extend([
                    s.frames.to_string(),
                    format!("{:?}", s.span.0),
                    format!("{:?}", s.span.1),
                ]);
                cells.extend(s.residual_rms.iter().map(|x| format!("{x:.4}")));
                String::new()
            }
            Err(e) => {
                failed.push(trial.name.clone());
                cells.resize(header.len(), String::new());
                e.to_string().lines().next().unwrap_or("").to_string()
            }
        };
        rows.push((cells, error));
    }
    let summary_path = output.join(BATCH_SUMMARY);
    let mut table = csv::Writer::from_writer(Vec::new());
    let written = table
        .write_record(header.iter().chain([&"error".to_string()]))
        .and_then(|()| {
            rows.iter()
                .try_for_each(|(cells, error)| table.write_record(cells.iter().chain([error])))
        });
    let text = written
        .map_err(|e| e.to_string())
        .and_then(|()| table.into_inner().map_err(|e| e.to_string()))
        .map_err(|e| message(format!("{}: {e}", summary_path.display())))?;
    create_dir(output)?;
    write_atomic(&summary_path, &text)?;
    let widths: Vec<usize> = (0..header.len())
        .map(|k| {
            rows.iter()
                .map(|(cells, _)| cells[k].len())
                .chain([header[k].len()])
                .max()
                .unwrap_or(0)
        })
        .collect();
    let line = |cells: &[String], error: &str| -> String {
        let mut text = format!("{:<w$}", cells[0], w = widths[0]);
        for (cell, w) in cells.iter().zip(&widths).skip(1) {
            text.push_str(&format!("  {cell:>w$}"));
        }
        if !error.is_empty() {
            text.push_str("  ");
            text.push_str(error);
        }
        text
    };
    writeln!(out, "{}", line(&header, "")).map_err(write_err)?;
    for (cells, error) in &rows {
        writeln!(out, "{}", line(cells, error)).map_err(write_err)?;
    }
    writeln!(
        out,
        "residuals: RMS over each trial's frames, forces in % of body weight, moments in % of \
         body weight x height (Nm without the spec's height)\n{} trials in {seconds:.2} s; \
         wrote {} and a folder per trial in {}",
        trials.len(),
        summary_path.display(),
        output.display()
    )
    .map_err(write_err)?;
    if failed.is_empty() {
        Ok(())
    } else {
        Err(message(format!(
            "{} of {} trials failed ({}); their errors are in {}",
            failed.len(),
            trials.len(),
            failed.join(", "),
            summary_path.display()
        )))
    }
}
