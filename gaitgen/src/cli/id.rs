//! `gaitgen id SPEC --coordinates TRIAL.mot [--grf GRF.mot] [--loads LOADS.toml]
//! [--coordinate-map MAP.toml] [--phase NAME] [--cutoff HZ|none] [--from S --to S]
//! [--frame opensim|gaitgen] [-o DIR]`: inverse dynamics of a measured trial
//! ([`crate::measured`]).
//!
//! The output folder is checked before any work; the three files are rendered in full before
//! the first is written, each written atomically, so an error leaves none of them behind.

use std::io::Write;
use std::path::Path;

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
fn parse_cutoff(text: &str) -> Result<Option<f64>, CliError> {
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

/// The frame asked for, or the default for the coordinates' kind of file (OpenSim's for
/// `.mot` / `.sto`, the only kind read today).
fn frame(asked: Option<&str>, _coordinates: &Path) -> Result<Frame, CliError> {
    match asked {
        None => Ok(Frame::OpenSim),
        Some(text) => Frame::parse(text).ok_or_else(|| {
            message(format!(
                "--frame `{text}`: give `opensim` (X forward, Y up, Z right) or `gaitgen` (X \
                 right, Y forward, Z up)"
            ))
        }),
    }
}

pub(super) fn run(args: &IdArgs, out: &mut dyn Write) -> Result<(), CliError> {
    let cutoff = parse_cutoff(&args.cutoff)?;
    let frame = frame(args.frame.as_deref(), &args.coordinates)?;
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
    let (files, summary) = measured::run(&model, &request).map_err(cli_error)?;
    create_dir(&args.output)?;
    let written = [
        (results::INVERSE_DYNAMICS, &files.inverse_dynamics),
        (results::JOINT_LOADS, &files.joint_loads),
        (results::RESIDUALS, &files.residuals),
    ];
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
