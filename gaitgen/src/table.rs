//! The CSV interface of the inverse dynamics (`gaitgen inverse`, and the generated model's
//! `eval`): input columns `q.<dof>`, `qd.<dof>`, `qdd.<dof>` and, in double stance, `sta`;
//! the phase is given by the caller or, per row, by a `phase` column;
//! output columns `tau.<dof>`, `force.<joint>.x|y|z`, `moment.<joint>.x|y|z`,
//! `grf.<foot>.x|y|z`, `grm.<foot>.x|y|z`, `cop.<foot>.x|y`, `free_moment.<foot>`. Other input
//! columns (`time`, `frame`, ...) are copied to the front of the output. Numbers are written in
//! the shortest form that reads back to the same f64.

use std::fmt;
use std::io::{Read, Write};

pub use crate::dynamics::columns::{
    output_columns, output_count, output_values, output_values_into,
};
use crate::model::Model;
use crate::spec::PhaseKind;

/// A problem with a CSV table; `line` is the line in the file (the header is line 1).
#[derive(Debug)]
pub enum TableError {
    Csv(String),
    MissingColumn {
        column: String,
        hint: String,
    },
    DuplicateColumn {
        column: String,
    },
    BadCell {
        line: u64,
        column: String,
        text: String,
        why: String,
    },
    RowLength {
        line: u64,
        expected: usize,
        found: usize,
    },
    Write(String),
}

impl fmt::Display for TableError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            TableError::Csv(e) => write!(f, "{e}"),
            TableError::MissingColumn { column, hint } => {
                write!(f, "missing column `{column}` ({hint})")
            }
            TableError::DuplicateColumn { column } => {
                write!(f, "column `{column}` appears twice in the header")
            }
            TableError::BadCell {
                line,
                column,
                text,
                why,
            } => {
                write!(f, "line {line}, column `{column}`: `{text}` {why}")
            }
            TableError::RowLength {
                line,
                expected,
                found,
            } => {
                write!(
                    f,
                    "line {line} has {found} cells; the header has {expected}"
                )
            }
            TableError::Write(e) => write!(f, "cannot write the output: {e}"),
        }
    }
}

impl std::error::Error for TableError {}

/// The input of one phase, read from CSV: per row, the state and the columns to pass through.
#[derive(Clone, Debug, PartialEq)]
pub struct InputTable {
    pub passthrough_names: Vec<String>,
    pub rows: Vec<InputRow>,
}

#[derive(Clone, Debug, PartialEq)]
pub struct InputRow {
    pub line: u64,
    /// Index into the model's phases.
    pub phase: usize,
    pub q: Vec<f64>,
    pub qd: Vec<f64>,
    pub qdd: Vec<f64>,
    pub sta: f64,
    pub passthrough: Vec<String>,
}

/// Reads the states of a table. With `phase` given, every row is of that phase (a `phase`
/// column, if present, must agree); without, the table needs a `phase` column naming each row's
/// phase. `sta` is required where a row is of a double-stance phase.
pub fn read_input(
    model: &Model,
    phase: Option<usize>,
    reader: impl Read,
) -> Result<InputTable, TableError> {
    let mut csv = csv::ReaderBuilder::new()
        .trim(csv::Trim::All)
        .flexible(true)
        .from_reader(reader);
    let header: Vec<String> = csv
        .headers()
        .map_err(|e| TableError::Csv(format!("cannot read the header: {e}")))?
        .iter()
        .map(str::to_string)
        .collect();
    for (i, h) in header.iter().enumerate() {
        if header[..i].contains(h) {
            return Err(TableError::DuplicateColumn { column: h.clone() });
        }
    }
    let find = |name: &str| header.iter().position(|h| h == name);
    let n = model.dofs.len();
    let mut state_cols = [vec![0; n], vec![0; n], vec![0; n]];
    for (k, prefix) in ["q", "qd", "qdd"].iter().enumerate() {
        for (d, dof) in model.dofs.iter().enumerate() {
            let column = format!("{prefix}.{}", dof.name);
            state_cols[k][d] = find(&column).ok_or_else(|| TableError::MissingColumn {
                column,
                hint: format!(
                    "the input needs `q.`, `qd.` and `qdd.` columns for each of the {n} DOFs"
                ),
            })?;
        }
    }
    let phase_col = find("phase");
    if phase.is_none() && phase_col.is_none() {
        return Err(TableError::MissingColumn {
            column: "phase".into(),
            hint: "name the phase of the whole table (`--phase NAME`) or of each row (a `phase` column)".into(),
        });
    }
    let needs_sta = |p: usize| model.phases[p].kind == PhaseKind::DoubleStance;
    let may_need_sta = match phase {
        Some(p) => needs_sta(p),
        None => model
            .phases
            .iter()
            .any(|p| p.kind == PhaseKind::DoubleStance),
    };
    let sta_col = find("sta");
    if may_need_sta && sta_col.is_none() && phase.is_some() {
        return Err(TableError::MissingColumn {
            column: "sta".into(),
            hint: "a double-stance phase needs the share of the heel-strike foot, from 0 to 1"
                .into(),
        });
    }
    let is_state = |h: &str| {
        h == "sta"
            || ["q.", "qd.", "qdd."]
                .iter()
                .any(|p| h.strip_prefix(p).is_some_and(|d| model.dof_id(d).is_some()))
    };
    let passthrough_cols: Vec<usize> = (0..header.len())
        .filter(|&i| !is_state(&header[i]))
        .collect();
    let phase_names: Vec<&str> = model.phases.iter().map(|p| p.name.as_str()).collect();
    let mut rows = Vec::new();
    for record in csv.records() {
        let record = record.map_err(|e| TableError::Csv(e.to_string()))?;
        let line = record.position().map_or(0, |p| p.line());
        if record.len() != header.len() {
            return Err(TableError::RowLength {
                line,
                expected: header.len(),
                found: record.len(),
            });
        }
        let bad = |i: usize, why: String| TableError::BadCell {
            line,
            column: header[i].clone(),
            text: record[i].to_string(),
            why,
        };
        let cell = |i: usize| -> Result<f64, TableError> {
            let x: f64 = record[i]
                .parse()
                .map_err(|_| bad(i, "is not a number".into()))?;
            if x.is_finite() {
                Ok(x)
            } else {
                Err(bad(i, "is not a finite number".into()))
            }
        };
        let read = |cols: &[usize]| {
            cols.iter()
                .map(|&i| cell(i))
                .collect::<Result<Vec<f64>, _>>()
        };
        let row_phase = match (phase, phase_col) {
            (given, Some(i)) => {
                let named = phase_names
                    .iter()
                    .position(|p| *p == &record[i])
                    .ok_or_else(|| {
                        bad(
                            i,
                            format!("is not a phase; the phases are: {}", phase_names.join(", ")),
                        )
                    })?;
                match given {
                    Some(g) if g != named => {
                        return Err(bad(
                            i,
                            format!("disagrees with the phase asked for, `{}`", phase_names[g]),
                        ));
                    }
                    _ => named,
                }
            }
            (Some(g), None) => g,
            (None, None) => unreachable!("checked above"),
        };
        let sta = if needs_sta(row_phase) {
            let i = sta_col.ok_or_else(|| TableError::MissingColumn {
                column: "sta".into(),
                hint: format!("line {line} is of the double-stance phase `{}`, which needs the share of the heel-strike foot", phase_names[row_phase]),
            })?;
            let s = cell(i)?;
            if !(0.0..=1.0).contains(&s) {
                return Err(bad(i, "is outside [0, 1]".into()));
            }
            s
        } else {
            0.0
        };
        rows.push(InputRow {
            line,
            phase: row_phase,
            q: read(&state_cols[0])?,
            qd: read(&state_cols[1])?,
            qdd: read(&state_cols[2])?,
            sta,
            passthrough: passthrough_cols
                .iter()
                .map(|&i| record[i].to_string())
                .collect(),
        });
    }
    Ok(InputTable {
        passthrough_names: passthrough_cols
            .iter()
            .map(|&i| header[i].clone())
            .collect(),
        rows,
    })
}

/// Writes CSV rows: pass-through cells, then numbers in round-trip form.
pub struct OutputWriter<W: Write> {
    csv: csv::Writer<W>,
    cells: Vec<String>,
}

impl<W: Write> OutputWriter<W> {
    pub fn new(
        model: &Model,
        passthrough_names: &[String],
        writer: W,
    ) -> Result<OutputWriter<W>, TableError> {
        let mut csv = csv::Writer::from_writer(writer);
        let header: Vec<String> = passthrough_names
            .iter()
            .cloned()
            .chain(output_columns(model))
            .collect();
        csv.write_record(&header)
            .map_err(|e| TableError::Write(e.to_string()))?;
        Ok(OutputWriter {
            csv,
            cells: Vec::new(),
        })
    }

    pub fn row(&mut self, passthrough: &[String], values: &[f64]) -> Result<(), TableError> {
        self.cells.clear();
        self.cells.extend(passthrough.iter().cloned());
        self.cells.extend(values.iter().map(|x| format!("{x:?}")));
        self.csv
            .write_record(&self.cells)
            .map_err(|e| TableError::Write(e.to_string()))
    }

    pub fn finish(mut self) -> Result<(), TableError> {
        self.csv
            .flush()
            .map_err(|e| TableError::Write(e.to_string()))
    }
}
