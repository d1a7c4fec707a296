//! `gaitgen generate SPEC [-o FILE.rs] [--stats]`: the generated Rust code of a spec.

use std::io::Write;
use std::path::Path;

use super::{CliError, Scale, load, message, write_err};
use crate::emit::{Options, TrigSource, generate};

pub(super) fn run(
    spec: &Path,
    output: Option<&Path>,
    stats: bool,
    no_std: bool,
    scale: Scale,
    out: &mut dyn Write,
) -> Result<(), CliError> {
    if let Some(path) = output {
        crate::output::check_file(path, &[spec])?;
    }
    let model = load(spec, scale)?;
    let options = Options {
        spec_name: spec.display().to_string(),
        trig: if no_std {
            TrigSource::Libm
        } else {
            TrigSource::Std
        },
        ..Options::default()
    };
    let generated =
        generate(&model, &options).map_err(|e| message(format!("{}: {e}", spec.display())))?;
    if stats {
        out.write_all(generated.counts_table().as_bytes())
            .map_err(write_err)?;
    }
    match output {
        Some(path) => Ok(crate::output::write_atomic(
            path,
            generated.code.as_bytes(),
        )?),
        None if stats => Ok(()),
        None => out.write_all(generated.code.as_bytes()).map_err(write_err),
    }
}
