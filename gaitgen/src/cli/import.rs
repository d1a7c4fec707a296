//! `gaitgen import MODEL.osim [-o SPEC.toml] [--feet RIGHT,LEFT]`: an OpenSim model as a spec.

use std::io::Write;
use std::path::Path;

use super::{CliError, message, write_err};
use crate::opensim::{ImportOptions, import};

pub(super) fn run(
    model: &Path,
    output: Option<&Path>,
    feet: Option<&str>,
    out: &mut dyn Write,
) -> Result<(), CliError> {
    if let Some(path) = output {
        crate::output::check_file(path, &[model])?;
    }
    let shown = model.display().to_string();
    let text =
        std::fs::read_to_string(model).map_err(|e| message(format!("cannot read {shown}: {e}")))?;
    let feet = match feet {
        None => None,
        Some(f) => {
            let names: Vec<String> = f.split(',').map(|s| s.trim().to_string()).collect();
            if names.iter().any(String::is_empty) {
                return Err(message(format!(
                    "--feet is a comma-separated list of body names, not `{f}`"
                )));
            }
            Some(names)
        }
    };
    let imported = import(&text, &ImportOptions { feet }).map_err(|errors| {
        let lines: Vec<String> = errors.0.iter().map(|e| format!("{shown}:{e}")).collect();
        message(lines.join("\nerror: "))
    })?;
    // The spec must load: what the generator refuses is said now, at the import.
    let origin = output.map_or_else(
        || "<imported spec>".to_string(),
        |p| format!("{} (not written)", p.display()),
    );
    let model = crate::load_spec(&origin, &imported.toml).map_err(|e| {
        message(format!(
            "{shown}: the imported spec does not validate:\n{e}"
        ))
    })?;
    match output {
        Some(path) => {
            crate::output::write_atomic(path, imported.toml.as_bytes())?;
            let stance = model
                .phases
                .iter()
                .filter(|p| p.kind != crate::spec::PhaseKind::Floating)
                .count();
            let rollover = if stance == 0 {
                "the idle rollover".to_string()
            } else {
                format!("the rollover of {stance} stance phases")
            };
            writeln!(
                out,
                "{}: model `{}`: {} segments, {} DOFs ({} of the model and {rollover}), total mass {} kg",
                path.display(),
                model.name,
                model.segments.len(),
                model.dofs.len(),
                model.dofs.len() - 1,
                model.total_mass()
            )
            .map_err(write_err)?;
            if !imported.skipped.is_empty() {
                writeln!(out, "note: {}", imported.skipped).map_err(write_err)?;
            }
            Ok(())
        }
        None => out.write_all(imported.toml.as_bytes()).map_err(write_err),
    }
}
