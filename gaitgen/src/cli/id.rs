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

pub(super) fn run(args: &IdArgs, out: &mut dyn Write) -> Result<(), CliError> {
    let cutoff = parse_cutoff(&args.cutoff)?;
    let frame = frame(args.frame.as_deref())?;
    let method = Method::parse(&args.method).ok_or_else(|| {
        message(format!(
            "--method `{}`: give `measured` or `distributed`",
            args.method
        ))
    })?;
    let mut inputs = vec![args.spec.as_path(), args.coordinates.as_path()];
    inputs.extend(args.grf.as_deref());
    inputs.extend(args.loads.as_deref());
    inputs.extend(args.coordinate_map.as_deref());
    check_dir(&args.output, &inputs)?;
    // No output may replace an input (e.g. a coordinates file named inverse_dynamics.sto in
    // the output folder).
    let outputs = [
        results::INVERSE_DYNAMICS,
        results::JOINT_LOADS,
        results::RESIDUALS,
        measured::plots::SAGITTAL_MOMENTS,
        measured::plots::GROUND_REACTIONS,
    ];
    for name in outputs {
        let path = args.output.join(name);
        let Ok(out) = path.canonicalize() else {
            continue;
        };
        if let Some(input) = inputs
            .iter()
            .find(|i| i.canonicalize().is_ok_and(|c| c == out))
        {
            return Err(message(format!(
                "{}: the output {name} would replace the input {}; choose another folder with -o",
                args.output.display(),
                input.display()
            )));
        }
    }
    let model = load(&args.spec, args.scale)?;
    let request = Request {
        spec: args.spec.display().to_string(),
        coordinates: args.coordinates.clone(),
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
    create_dir(&args.output)?;
    let mut written: Vec<(&str, &String)> = vec![
        (results::INVERSE_DYNAMICS, &files.inverse_dynamics),
        (results::JOINT_LOADS, &files.joint_loads),
        (results::RESIDUALS, &files.residuals),
    ];
    written.extend(files.plots.iter().map(|(n, t)| (n.as_str(), t)));
    for (name, text) in &written {
        write_atomic(&args.output.join(name), text.as_bytes())?;
    }
    write!(out, "{summary}").map_err(write_err)?;
    let paths: Vec<String> = written
        .iter()
        .map(|(name, _)| args.output.join(name).display().to_string())
        .collect();
    writeln!(out, "wrote {}", paths.join(", ")).map_err(write_err)
}
