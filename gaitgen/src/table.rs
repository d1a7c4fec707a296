//! The CSV interface of the inverse dynamics (`gaitgen inverse`, and the generated model's
//! `eval`): input columns `q.<dof>`, `qd.<dof>`, `qdd.<dof>` and, in double stance, `sta`;
//! the phase is given by the caller or, per row, by a `phase` column; a floating base's DOFs,
//! idle in the stance phases, may be left out of a table without floating-phase rows (zero);
//! output columns `tau.<dof>`, `force.<joint>.x|y|z`, `moment.<joint>.x|y|z`,
//! `grf.<foot>.x|y|z`, `grm.<foot>.x|y|z`, `cop.<foot>.x|y`, `free_moment.<foot>`. Other input
//! columns (`time`, `frame`, ...) are copied to the front of the output. Numbers are written in
//! the shortest form that reads back to the same f64, a zero always as `0.0` (never `-0.0`).
//!
//! Bad input is an error naming its line (the header is line 1) and column, never a guess:
//!
//! * the file is read as comma-separated UTF-8 text; an empty file, or a header of one column
//!   that holds `;`, a tab or `|` (another separator), says so;
//! * a quoted cell must close on its own line: a quote `"` that opens a cell and is not closed
//!   before the end of the line is an error where it opens (a quoted cell running over lines
//!   would swallow the rows after it); a quote inside a cell is text;
//! * every header name appears once, and none is one of the model's result columns (an earlier
//!   output as the input would otherwise get its results twice, under the same names);
//! * every row has as many cells as the header;
//! * state cells are finite numbers within [`Q_LIMIT`], [`QD_LIMIT`], [`QDD_LIMIT`] (bounds
//!   well inside what the model computes in f64 without overflow, and below the angle where
//!   the shared sine-cosine kernel hands over to the library's), `sta` within [0, 1];
//! * every result must be finite ([`OutputWriter::row`]), or it is an error naming the input
//!   line and the result column.
//!
//! External loads (measured ground reactions, or any load on a segment; in every phase, and
//! what the floating phase is for): columns `ext.<segment>.force.x|y|z` (N),
//! `ext.<segment>.point.x|y|z` (m, the point of application) and, optionally,
//! `ext.<segment>.torque.x|y|z` (Nm, a free torque), all in the ground frame, as OpenSim's
//! `ExternalForce` takes them. A segment's force and point come as all six columns; the
//! numbers lie within [`FORCE_LIMIT`], [`POINT_LIMIT`] and [`FORCE_LIMIT`] (Nm).
//!
//! [`write_results`] writes a whole table through [`crate::output::write_atomic_with`], so
//! that an error leaves no output file, or the one there before as it was.

use std::collections::{HashMap, HashSet};
use std::fmt;
use std::fs::File;
use std::io::{BufWriter, Read, Write};
use std::path::Path;

use crate::dynamics::Wrench;
pub use crate::dynamics::columns::{
    output_columns, output_count, output_values, output_values_into,
};
use crate::model::Model;
use crate::nalgebra::Vector3;
use crate::output::{OutputError, write_atomic_with};
use crate::spec::PhaseKind;

/// The largest accepted |q| (rad): below 2^20 pi/2, where the sine-cosine kernel shared by the
/// reference and the generated code reduces the angle itself.
pub const Q_LIMIT: f64 = 1e6;
/// The largest accepted |qd| (rad/s): products of two velocities stay near 1e8.
pub const QD_LIMIT: f64 = 1e4;
/// The largest accepted |qdd| (rad/s^2).
pub const QDD_LIMIT: f64 = 1e6;
/// The largest magnitude of an external force component (N) or torque component (Nm).
pub const FORCE_LIMIT: f64 = 1e7;
/// The largest magnitude of a coordinate of an external load's point of application (m).
pub const POINT_LIMIT: f64 = 1e3;

/// A problem with a CSV table; `line` is the line in the file (the header is line 1).
#[derive(Debug)]
pub enum TableError {
    Csv(String),
    /// The file holds nothing but white space.
    Empty,
    /// The header is one column that holds another separator.
    Separator {
        header: String,
        separator: &'static str,
    },
    /// A quote opens a cell that is not closed on its line; `column` says which cell.
    Quote {
        line: u64,
        column: String,
        at_end: bool,
    },
    MissingColumn {
        column: String,
        hint: String,
    },
    DuplicateColumn {
        column: String,
    },
    /// The input has columns named as the results (the first few of them, and how many).
    ResultColumns {
        first: Vec<String>,
        count: usize,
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
    /// A result of the row of input line `line` is not finite.
    NotFinite {
        line: u64,
        column: String,
        value: f64,
    },
    /// The solver refused the row of input line `line`.
    Solve {
        line: u64,
        message: String,
    },
    Write(String),
    /// The output file could not be written (it names its path).
    Output(OutputError),
}

impl fmt::Display for TableError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            TableError::Csv(e) => write!(f, "{e}"),
            TableError::Empty => write!(
                f,
                "the file is empty: it needs a header naming the columns and a row per state"
            ),
            TableError::Separator { header, separator } => write!(
                f,
                "the header has one column `{header}`: the file seems to be separated by \
                 {separator}; gaitgen reads comma-separated CSV (with `.` as the decimal mark)"
            ),
            TableError::Quote {
                line,
                column,
                at_end,
            } => {
                let runs = if *at_end {
                    "is not closed before the end of the file"
                } else {
                    "is not closed on its line"
                };
                write!(
                    f,
                    "line {line}, {column}: a quote `\"` opens a quoted cell that {runs}; a \
                     quoted cell must end on its own line (one running on would swallow the rows \
                     after it): remove the quote or close it"
                )
            }
            TableError::MissingColumn { column, hint } => {
                write!(f, "missing column `{column}` ({hint})")
            }
            TableError::DuplicateColumn { column } => {
                write!(f, "column `{column}` appears twice in the header")
            }
            TableError::ResultColumns { first, count } => {
                let named: Vec<String> = first.iter().map(|c| format!("`{c}`")).collect();
                let more = if *count > first.len() {
                    format!(" and {} more ({count} in all)", count - first.len())
                } else {
                    String::new()
                };
                write!(
                    f,
                    "the input has result columns: {}{more}; it seems to be an earlier output \
                     (of `gaitgen inverse` or `gaitgen cycle`), and the new results would be \
                     written beside them under the same names: remove these columns from the \
                     input",
                    named.join(", ")
                )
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
            TableError::NotFinite {
                line,
                column,
                value,
            } => write!(
                f,
                "line {line}: the result `{column}` is {value}, not a finite number (the state \
                 of this row is beyond what the model computes in f64); nothing was written"
            ),
            TableError::Solve { line, message } => write!(f, "line {line}: {message}"),
            TableError::Write(e) => write!(f, "cannot write the output: {e}"),
            TableError::Output(e) => write!(f, "{}: {}", e.path.display(), e.message),
        }
    }
}

impl std::error::Error for TableError {}

impl From<OutputError> for TableError {
    fn from(e: OutputError) -> TableError {
        TableError::Output(e)
    }
}

impl TableError {
    /// The message for a user: the input's path, then the problem; a problem with the output
    /// names the output's path instead.
    pub fn in_file(&self, input: &Path) -> String {
        match self {
            TableError::Output(_) => self.to_string(),
            _ => format!("{}: {self}", input.display()),
        }
    }
}

/// A CSV file read whole and checked (see the module's documentation): its header and rows.
#[derive(Clone, Debug, PartialEq)]
pub struct RawTable {
    pub header: Vec<String>,
    pub rows: Vec<RawRow>,
}

/// One row of a [`RawTable`]: its line in the file and its cells (trimmed), one per column.
#[derive(Clone, Debug, PartialEq)]
pub struct RawRow {
    pub line: u64,
    pub cells: Vec<String>,
}

/// Whether the byte at `i` ends a line: `\n`, or `\r` not followed by `\n` (as the csv reader
/// ends records: `\n`, `\r\n` or `\r`).
fn breaks_line(bytes: &[u8], i: usize) -> bool {
    match bytes[i] {
        b'\n' => true,
        b'\r' => bytes.get(i + 1) != Some(&b'\n'),
        _ => false,
    }
}

/// The line (from 1) of each record, from its byte offset: the csv reader's own line count is
/// one short after the first line of a file with `\r\n` line ends. Offsets must come in
/// increasing order.
struct Lines<'a> {
    bytes: &'a [u8],
    offset: usize,
    line: u64,
}

impl Lines<'_> {
    fn of(&mut self, offset: usize) -> u64 {
        // A record starts at its first byte that does not end a line.
        let mut start = offset.min(self.bytes.len());
        while start < self.bytes.len() && matches!(self.bytes[start], b'\n' | b'\r') {
            start += 1;
        }
        while self.offset < start {
            if breaks_line(self.bytes, self.offset) {
                self.line += 1;
            }
            self.offset += 1;
        }
        self.line
    }
}

/// Where a quote opens a cell that does not close on its line: the line, the cell's index in
/// its row, and whether the file ends first.
fn unclosed_quote(bytes: &[u8]) -> Option<(u64, usize, bool)> {
    // The quoting rules of the csv crate's reader (RFC 4180): a quote opens a quoted cell only
    // as the cell's first byte; inside, `""` is a quote and a lone `"` closes the quoting.
    #[derive(Clone, Copy, PartialEq)]
    enum State {
        Start,
        Unquoted,
        Quoted,
        QuoteInQuoted,
    }
    let (mut state, mut line, mut field) = (State::Start, 1u64, 0usize);
    let mut opened = (1, 0);
    for (i, &b) in bytes.iter().enumerate() {
        let end_of_line = b == b'\n' || b == b'\r';
        state = match (state, b) {
            (State::Quoted, b'"') => State::QuoteInQuoted,
            (State::Quoted, _) if end_of_line => return Some((opened.0, opened.1, false)),
            (State::Quoted, _) => State::Quoted,
            (State::Start, b'"') => {
                opened = (line, field);
                State::Quoted
            }
            (State::QuoteInQuoted, b'"') => State::Quoted,
            (_, b',') => {
                field += 1;
                State::Start
            }
            (_, _) if end_of_line => {
                field = 0;
                State::Start
            }
            _ => State::Unquoted,
        };
        if breaks_line(bytes, i) {
            line += 1;
        }
    }
    (state == State::Quoted).then_some((opened.0, opened.1, true))
}

/// The other separator a one-column header seems to use.
fn other_separator(header: &[String]) -> Option<&'static str> {
    let [only] = header else { return None };
    [(';', "`;`"), ('\t', "tabs"), ('|', "`|`")]
        .into_iter()
        .find(|(c, _)| only.contains(*c))
        .map(|(_, name)| name)
}

/// Reads a comma-separated file whole and checks what every table needs: not empty, each
/// quoted cell closed on its line, UTF-8 text, one header name once, every row as long as the
/// header. Cells are trimmed of white space; empty lines are skipped.
pub fn read_table(mut reader: impl Read) -> Result<RawTable, TableError> {
    let mut bytes = Vec::new();
    reader
        .read_to_end(&mut bytes)
        .map_err(|e| TableError::Csv(format!("cannot read: {e}")))?;
    let body = bytes.strip_prefix(b"\xef\xbb\xbf").unwrap_or(&bytes);
    if body.iter().all(u8::is_ascii_whitespace) {
        return Err(TableError::Empty);
    }
    let quote = unclosed_quote(body);
    let mut csv = csv::ReaderBuilder::new()
        .has_headers(false)
        .trim(csv::Trim::All)
        .flexible(true)
        .from_reader(body);
    let mut records = csv.byte_records();
    let mut lines = Lines {
        bytes: body,
        offset: 0,
        line: 1,
    };
    let mut next = || -> Result<Option<(u64, csv::ByteRecord)>, TableError> {
        match records.next() {
            None => Ok(None),
            Some(Err(e)) => Err(TableError::Csv(e.to_string())),
            Some(Ok(r)) => {
                let offset = r.position().map_or(0, |p| p.byte());
                Ok(Some((lines.of(offset as usize), r)))
            }
        }
    };
    let Some((header_line, first)) = next()? else {
        return Err(TableError::Empty);
    };
    if let Some((line, field, at_end)) = quote
        && line <= header_line
    {
        return Err(TableError::Quote {
            line,
            column: format!("cell {} of the header", field + 1),
            at_end,
        });
    }
    let header = first
        .iter()
        .enumerate()
        .map(|(i, cell)| {
            String::from_utf8(cell.to_vec()).map_err(|_| TableError::BadCell {
                line: header_line,
                column: format!("cell {} of the header", i + 1),
                text: String::from_utf8_lossy(cell).into_owned(),
                why: "is not UTF-8 text".into(),
            })
        })
        .collect::<Result<Vec<String>, _>>()?;
    if let Some((line, field, at_end)) = quote {
        let column = match header.get(field) {
            Some(name) => format!("column `{name}`"),
            None => format!("cell {}", field + 1),
        };
        return Err(TableError::Quote {
            line,
            column,
            at_end,
        });
    }
    if let Some(separator) = other_separator(&header) {
        let shown: String = header[0].chars().take(60).collect();
        let dots = if shown.len() < header[0].len() {
            "..."
        } else {
            ""
        };
        return Err(TableError::Separator {
            header: format!("{shown}{dots}"),
            separator,
        });
    }
    let mut seen = HashSet::new();
    if let Some(twice) = header.iter().find(|h| !seen.insert(h.as_str())) {
        return Err(TableError::DuplicateColumn {
            column: twice.clone(),
        });
    }
    let mut rows = Vec::new();
    while let Some((line, record)) = next()? {
        if record.len() != header.len() {
            return Err(TableError::RowLength {
                line,
                expected: header.len(),
                found: record.len(),
            });
        }
        let cells = record
            .iter()
            .enumerate()
            .map(|(i, cell)| {
                String::from_utf8(cell.to_vec()).map_err(|_| TableError::BadCell {
                    line,
                    column: header[i].clone(),
                    text: String::from_utf8_lossy(cell).into_owned(),
                    why: "is not UTF-8 text".into(),
                })
            })
            .collect::<Result<Vec<String>, _>>()?;
        rows.push(RawRow { line, cells });
    }
    Ok(RawTable { header, rows })
}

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
    /// External loads per segment (ground frame, moment about the ground origin), when the
    /// table has `ext.` columns.
    pub external: Option<Vec<Wrench<f64>>>,
    pub passthrough: Vec<String>,
}

/// The columns of one segment's external load: force, point and torque (x, y, z each; no
/// torque columns: none).
struct LoadColumns {
    segment: usize,
    force: [usize; 3],
    point: [usize; 3],
    torque: Option<[usize; 3]>,
}

/// The `ext.<segment>.<force|point|torque>.<x|y|z>` columns of a header, checked.
fn load_columns(model: &Model, header: &[String]) -> Result<Vec<LoadColumns>, TableError> {
    let mut found: Vec<(usize, [[Option<usize>; 3]; 3])> = Vec::new();
    for (i, h) in header.iter().enumerate() {
        let Some(rest) = h.strip_prefix("ext.") else {
            continue;
        };
        let bad = |hint: String| TableError::MissingColumn {
            column: h.clone(),
            hint,
        };
        let parts: Vec<&str> = rest.rsplitn(3, '.').collect();
        let [axis, kind, segment] = parts[..] else {
            return Err(bad(
                "an external load column is `ext.<segment>.<force|point|torque>.<x|y|z>`".into(),
            ));
        };
        let Some(b) = model.segment_id(segment) else {
            let names: Vec<&str> = model.segments.iter().map(|s| s.name.as_str()).collect();
            return Err(bad(format!(
                "`{segment}` is not a segment; the segments are: {}",
                names.join(", ")
            )));
        };
        let k = ["force", "point", "torque"].iter().position(|x| *x == kind);
        let a = ["x", "y", "z"].iter().position(|x| *x == axis);
        let (Some(k), Some(a)) = (k, a) else {
            return Err(bad(
                "an external load column is `ext.<segment>.<force|point|torque>.<x|y|z>`".into(),
            ));
        };
        let entry = match found.iter().position(|(s, _)| *s == b) {
            Some(e) => e,
            None => {
                found.push((b, [[None; 3]; 3]));
                found.len() - 1
            }
        };
        found[entry].1[k][a] = Some(i);
    }
    found
        .into_iter()
        .map(|(segment, cols)| {
            let name = &model.segments[segment].name;
            let all = |k: usize| -> Option<[usize; 3]> {
                Some([cols[k][0]?, cols[k][1]?, cols[k][2]?])
            };
            let need = |k: usize, what: &str| {
                all(k).ok_or_else(|| {
                    let axis = (0..3).find(|&a| cols[k][a].is_none()).unwrap_or(0);
                    TableError::MissingColumn {
                        column: format!("ext.{name}.{what}.{}", ["x", "y", "z"][axis]),
                        hint: format!("the external load on `{name}` needs its force and point of application, x, y and z each"),
                    }
                })
            };
            let torque = if cols[2].iter().any(Option::is_some) {
                Some(need(2, "torque")?)
            } else {
                None
            };
            Ok(LoadColumns {
                segment,
                force: need(0, "force")?,
                point: need(1, "point")?,
                torque,
            })
        })
        .collect()
}

/// Reads the states of a table (checked as the module's documentation says). With `phase`
/// given, every row is of that phase (a `phase` column, if present, must agree); without, the
/// table needs a `phase` column naming each row's phase. `sta` is required where a row is of a
/// double-stance phase.
pub fn read_input(
    model: &Model,
    phase: Option<usize>,
    reader: impl Read,
) -> Result<InputTable, TableError> {
    let RawTable { header, rows: raw } = read_table(reader)?;
    let index: HashMap<&str, usize> = header
        .iter()
        .enumerate()
        .map(|(i, h)| (h.as_str(), i))
        .collect();
    let find = |name: &str| index.get(name).copied();
    let results: HashSet<String> = output_columns(model).into_iter().collect();
    let stale: Vec<&String> = header.iter().filter(|h| results.contains(*h)).collect();
    if !stale.is_empty() {
        return Err(TableError::ResultColumns {
            first: stale.iter().take(3).map(|s| s.to_string()).collect(),
            count: stale.len(),
        });
    }
    let n = model.dofs.len();
    // A floating base's DOFs are idle in the stance phases: their columns may be left out
    // (zero), unless a row is of a floating phase.
    let base: Vec<usize> = model.floating.iter().flat_map(|b| b.dofs()).collect();
    let mut state_cols = [vec![None; n], vec![None; n], vec![None; n]];
    let mut base_missing: Option<String> = None;
    for (k, prefix) in ["q", "qd", "qdd"].iter().enumerate() {
        for (d, dof) in model.dofs.iter().enumerate() {
            let column = format!("{prefix}.{}", dof.name);
            state_cols[k][d] = find(&column);
            if state_cols[k][d].is_some() {
                continue;
            }
            if base.contains(&d) {
                base_missing.get_or_insert(column);
                continue;
            }
            let hint = if base.is_empty() {
                format!("the input needs `q.`, `qd.` and `qdd.` columns for each of the {n} DOFs")
            } else {
                format!(
                    "the input needs `q.`, `qd.` and `qdd.` columns for each of the {n} DOFs \
                     (the floating base's may be left out in stance phases)"
                )
            };
            return Err(TableError::MissingColumn { column, hint });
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
    let sta_col = find("sta");
    if phase.is_some_and(needs_sta) && sta_col.is_none() {
        return Err(TableError::MissingColumn {
            column: "sta".into(),
            hint: "a double-stance phase needs the share of the heel-strike foot, from 0 to 1"
                .into(),
        });
    }
    let loads = load_columns(model, &header)?;
    let is_state = |h: &str| {
        h == "sta"
            || h.starts_with("ext.")
            || ["q.", "qd.", "qdd."]
                .iter()
                .any(|p| h.strip_prefix(p).is_some_and(|d| model.dof_id(d).is_some()))
    };
    let passthrough_cols: Vec<usize> = (0..header.len())
        .filter(|&i| !is_state(&header[i]))
        .collect();
    let phase_names: Vec<&str> = model.phases.iter().map(|p| p.name.as_str()).collect();
    let mut rows = Vec::with_capacity(raw.len());
    for RawRow { line, cells } in raw {
        let bad = |i: usize, why: String| TableError::BadCell {
            line,
            column: header[i].clone(),
            text: cells[i].clone(),
            why,
        };
        // A finite number within `limit` (`what` names the bound in messages).
        let cell = |i: usize, limit: f64, what: &str| -> Result<f64, TableError> {
            let x: f64 = cells[i]
                .parse()
                .map_err(|_| bad(i, "is not a number".into()))?;
            if !x.is_finite() {
                Err(bad(i, "is not a finite number".into()))
            } else if x.abs() > limit {
                Err(bad(
                    i,
                    format!(
                        "is outside the accepted range, {what} (beyond it the results \
                         overflow or lose their meaning)"
                    ),
                ))
            } else {
                Ok(x)
            }
        };
        let read = |cols: &[usize], limit: f64, what: &str| {
            cols.iter()
                .map(|&i| cell(i, limit, what))
                .collect::<Result<Vec<f64>, _>>()
        };
        let row_phase = match (phase, phase_col) {
            (given, Some(i)) => {
                let named = phase_names
                    .iter()
                    .position(|p| *p == cells[i])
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
        if let Some(column) = &base_missing
            && model.phases[row_phase].kind == PhaseKind::Floating
        {
            return Err(TableError::MissingColumn {
                column: column.clone(),
                hint: format!(
                    "line {line} is of the floating phase `{}`, which moves the floating base: \
                     give `q.`, `qd.` and `qdd.` columns for each of its DOFs",
                    phase_names[row_phase]
                ),
            });
        }
        // A state, with zero for a floating base's DOF the table leaves out.
        let state = |cols: &[Option<usize>], limit: f64, what: &str| {
            cols.iter()
                .map(|c| c.map_or(Ok(0.0), |i| cell(i, limit, what)))
                .collect::<Result<Vec<f64>, _>>()
        };
        let q = state(&state_cols[0], Q_LIMIT, "|q| <= 1e6 rad")?;
        let qd = state(&state_cols[1], QD_LIMIT, "|qd| <= 1e4 rad/s")?;
        let qdd = state(&state_cols[2], QDD_LIMIT, "|qdd| <= 1e6 rad/s^2")?;
        let sta = if needs_sta(row_phase) {
            let i = sta_col.ok_or_else(|| TableError::MissingColumn {
                column: "sta".into(),
                hint: format!("line {line} is of the double-stance phase `{}`, which needs the share of the heel-strike foot", phase_names[row_phase]),
            })?;
            let s = cell(i, f64::INFINITY, "")?;
            if !(0.0..=1.0).contains(&s) {
                return Err(bad(i, "is outside [0, 1]".into()));
            }
            s
        } else {
            0.0
        };
        let external = if loads.is_empty() {
            None
        } else {
            let mut ext = vec![Wrench::zero(); model.segments.len()];
            for l in &loads {
                let v = |cols: [usize; 3],
                         limit: f64,
                         what: &str|
                 -> Result<Vector3<f64>, TableError> {
                    let r = read(&cols, limit, what)?;
                    Ok(Vector3::new(r[0], r[1], r[2]))
                };
                let force = v(l.force, FORCE_LIMIT, "|force| <= 1e7 N")?;
                let point = v(l.point, POINT_LIMIT, "|point| <= 1e3 m")?;
                let torque = match l.torque {
                    Some(t) => v(t, FORCE_LIMIT, "|torque| <= 1e7 Nm")?,
                    None => Vector3::zeros(),
                };
                let load = Wrench::applied(force, point, torque);
                let w = &mut ext[l.segment];
                w.force += load.force;
                w.moment += load.moment;
            }
            Some(ext)
        };
        let passthrough = passthrough_cols.iter().map(|&i| cells[i].clone()).collect();
        rows.push(InputRow {
            line,
            phase: row_phase,
            q,
            qd,
            qdd,
            sta,
            external,
            passthrough,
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
    columns: Vec<String>,
    cells: Vec<String>,
}

impl<W: Write> OutputWriter<W> {
    pub fn new(
        model: &Model,
        passthrough_names: &[String],
        writer: W,
    ) -> Result<OutputWriter<W>, TableError> {
        let mut csv = csv::Writer::from_writer(writer);
        let columns = output_columns(model);
        let header: Vec<&String> = passthrough_names.iter().chain(&columns).collect();
        csv.write_record(&header)
            .map_err(|e| TableError::Write(e.to_string()))?;
        Ok(OutputWriter {
            csv,
            columns,
            cells: Vec::new(),
        })
    }

    /// Writes the row of input line `line`. Every value must be finite (otherwise an error
    /// naming the line and the result column, before anything of the row is written); a zero
    /// is written `0.0` whatever its sign, so that tools whose arithmetic differs only in the
    /// sign of zero write the same bytes.
    pub fn row(
        &mut self,
        line: u64,
        passthrough: &[String],
        values: &[f64],
    ) -> Result<(), TableError> {
        if values.len() != self.columns.len() {
            return Err(TableError::Write(format!(
                "line {line}: {} results for {} columns",
                values.len(),
                self.columns.len()
            )));
        }
        if let Some((column, &value)) = self
            .columns
            .iter()
            .zip(values)
            .find(|(_, x)| !x.is_finite())
        {
            return Err(TableError::NotFinite {
                line,
                column: column.clone(),
                value,
            });
        }
        self.cells.clear();
        self.cells.extend(passthrough.iter().cloned());
        self.cells.extend(values.iter().map(|&x| {
            let x = if x == 0.0 { 0.0 } else { x };
            format!("{x:?}")
        }));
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

/// Writes the results of every row of `table` to `output`, whole or not at all (through
/// [`write_atomic_with`]): `solve` puts a row's results into the vector, in the order of
/// [`output_columns`], or says why it cannot. On any error (a refused row, a result that is
/// not finite, a failed write) no output file appears, and one there before is left as it was.
pub fn write_results(
    model: &Model,
    table: &InputTable,
    output: &Path,
    mut solve: impl FnMut(&InputRow, &mut Vec<f64>) -> Result<(), String>,
) -> Result<(), TableError> {
    write_atomic_with(output, |sink: &mut BufWriter<File>| {
        let mut writer = OutputWriter::new(model, &table.passthrough_names, sink)?;
        let mut values = Vec::with_capacity(output_count(model));
        for row in &table.rows {
            values.clear();
            solve(row, &mut values).map_err(|message| TableError::Solve {
                line: row.line,
                message,
            })?;
            writer.row(row.line, &row.passthrough, &values)?;
        }
        writer.finish()
    })
}
