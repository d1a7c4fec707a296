//! `gaitgen skeleton [--sex] [--mass] [--height] [-o FILE]`: the default skeleton for a body.

use std::io::Write;
use std::path::Path;

use super::{CliError, message, write_err};
use crate::anthropometry::{Sex, default_skeleton_toml};

pub(super) fn run(
    sex: &str,
    mass: f64,
    height: f64,
    output: Option<&Path>,
    out: &mut dyn Write,
) -> Result<(), CliError> {
    let sex = match sex {
        "male" => Sex::Male,
        "female" => Sex::Female,
        other => {
            return Err(message(format!(
                "--sex is `male` or `female`, not `{other}`"
            )));
        }
    };
    if let Some(path) = output {
        crate::output::check_file(path, &[])?;
    }
    let text = default_skeleton_toml(sex, mass, height).map_err(|e| message(e.to_string()))?;
    match output {
        Some(path) => Ok(crate::output::write_atomic(path, text.as_bytes())?),
        None => out.write_all(text.as_bytes()).map_err(write_err),
    }
}
