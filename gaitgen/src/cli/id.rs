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
    for name in OUTPUTS {
        let path = dir.join(name);
        let Ok(out) = path.canonicalize() else {
            continue;
        };
        if let Some(input) = inputs
            .iter()
            .find(|i| i.canonicalize().is_ok_and(|c| c == out))
        {
            return Err(message(format!(
                "{}: the output {name} would replace the input {}; choose another folder with -o",
                dir.display(),
                input.display()
            )));
        }
    }
    Ok(())
}

/// Writes a trial's files into `dir` (created if needed), each atomically; their paths.
fn write_files(dir: &Path, files: &results::Files) -> Result<Vec<String>, CliError> {
    create_dir(dir)?;
    let mut written: Vec<(&str, &String)> = vec![
        (results::INVERSE_DYNAMICS, &files.inverse_dynamics),
        (results::JOINT_LOADS, &files.joint_loads),
        (results::RESIDUALS, &files.residuals),
    ];
    written.extend(files.plots.iter().map(|(n, t)| (n.as_str(), t)));
    for (name, text) in &written {
        write_atomic(&dir.join(name), text.as_bytes())?;
    }
    Ok(written
        .iter()
        .map(|(name, _)| dir.join(name).display().to_string())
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
    if args.coordinates.is_none() {
        return Err(message(
            "give the trial's --coordinates (or a folder of trials with --batch)",
        ));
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
    let paths = write_files(&args.output, &files)?;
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
    header.push("error".into());
    let mut rows: Vec<Vec<String>> = Vec::new();
    let mut failed = Vec::new();
    for (trial, analysis) in trials.iter().zip(&analyses) {
        let mut row = vec![trial.name.clone()];
        match analysis {
            Ok(a) => {
                write_files(&output.join(&trial.name), &a.files)?;
                let s = &a.summary;
                row.extend([
                    s.frames.to_string(),
                    format!("{:?}", s.span.0),
                    format!("{:?}", s.span.1),
                ]);
                row.extend(s.residual_rms.iter().map(|x| format!("{x:.4}")));
                row.push(String::new());
            }
            Err(e) => {
                let text = e.to_string();
                let first = text.lines().next().unwrap_or("").replace('"', "'");
                failed.push(trial.name.clone());
                row.extend(std::iter::repeat_n(String::new(), 3 + names.len()));
                row.push(format!("\"{first}\""));
            }
        }
        rows.push(row);
    }
    let mut csv = header.join(",");
    csv.push('\n');
    for row in &rows {
        csv.push_str(&row.join(","));
        csv.push('\n');
    }
    create_dir(output)?;
    let summary_path = output.join(BATCH_SUMMARY);
    write_atomic(&summary_path, csv.as_bytes())?;
    let widths: Vec<usize> = (0..header.len() - 1)
        .map(|k| {
            rows.iter()
                .map(|r| r[k].len())
                .chain([header[k].len()])
                .max()
                .unwrap_or(0)
        })
        .collect();
    let line = |cells: &[String]| -> String {
        let mut text = String::new();
        for (k, w) in widths.iter().enumerate() {
            if k == 0 {
                text.push_str(&format!("{:<w$}", cells[k]));
            } else {
                text.push_str(&format!("  {:>w$}", cells[k]));
            }
        }
        let last = &cells[header.len() - 1];
        if !last.is_empty() {
            text.push_str("  ");
            text.push_str(last.trim_matches('"'));
        }
        text
    };
    writeln!(
        out,
        "{}",
        line(
            &header[..header.len() - 1]
                .iter()
                .cloned()
                .chain([String::new()])
                .collect::<Vec<_>>()
        )
    )
    .map_err(write_err)?;
    for row in &rows {
        writeln!(out, "{}", line(row)).map_err(write_err)?;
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
