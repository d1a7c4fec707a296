//! `gaitgen inverse SPEC --phase NAME --input IN.csv --output OUT.csv`.
//!
//! The output is checked before any work (not the input or the spec, not a folder, in a folder
//! that takes a new file) and written whole or not at all (`table::write_results`).

use std::fs::File;
use std::io::{BufReader, Write};
use std::path::Path;

use super::{CliError, Scale, load, message, write_err};
use crate::dynamics::{Input, Reference};
use crate::output::check_file;
use crate::table::{output_values, read_input, write_results};

pub(super) fn run(
    spec: &Path,
    phase: Option<&str>,
    input: &Path,
    output: &Path,
    scale: Scale,
    out: &mut dyn Write,
) -> Result<(), CliError> {
    check_file(output, &[input, spec])?;
    let model = load(spec, scale)?;
    let p = match phase {
        Some(name) => Some(model.phase_id(name).ok_or_else(|| {
            let names: Vec<&str> = model.phases.iter().map(|p| p.name.as_str()).collect();
            message(format!(
                "{}: no phase `{name}`; the phases are: {}",
                spec.display(),
                names.join(", ")
            ))
        })?),
        None => None,
    };
    let file =
        File::open(input).map_err(|e| message(format!("cannot read {}: {e}", input.display())))?;
    let table =
        read_input(&model, p, BufReader::new(file)).map_err(|e| message(e.in_file(input)))?;
    let mut solver = Reference::new(&model);
    write_results(&model, &table, output, |row, values| {
        let result = solver
            .solve(
                row.phase,
                &Input {
                    q: &row.q,
                    qd: &row.qd,
                    qdd: &row.qdd,
                    sta: row.sta,
                    external: row.external.as_deref(),
                },
            )
            .map_err(|e| e.to_string())?;
        output_values(&model, result, values);
        Ok(())
    })
    .map_err(|e| message(e.in_file(input)))?;
    writeln!(
        out,
        "{}: {} rows -> {}",
        input.display(),
        table.rows.len(),
        output.display()
    )
    .map_err(write_err)
}
