//! `gaitgen fit IN.csv [-o CYCLE.toml] [--model SPEC] [--symmetric] [--order N] ...`: a cycle
//! fitted to sampled joint angles.

use std::fmt::Write as _;
use std::fs::File;
use std::io::{BufReader, Read, Write};

use super::{CliError, FitArgs, load_or_default, message, model_name, write_err};
use crate::cycle::description::{MAX_HARMONICS, period_problem};
use crate::cycle::{Events, FitOptions, Motion, fit_cycle};
use crate::diagnostics::closest;
use crate::model::Model;
use crate::table::TableError;

pub(super) fn run(args: &FitArgs, out: &mut dyn Write) -> Result<(), CliError> {
    let events = parse_events(&args.events)?;
    if let Some(problem) = args.period.and_then(period_problem) {
        return Err(message(format!("--period: {problem}")));
    }
    if !(1..=MAX_HARMONICS).contains(&args.order) {
        return Err(message(format!(
            "--order must be from 1 to {MAX_HARMONICS} harmonics, not {}",
            args.order
        )));
    }
    if let Some(path) = &args.output {
        let mut inputs = vec![args.input.as_path()];
        inputs.extend(args.model.as_deref());
        crate::output::check_file(path, &inputs)?;
    }
    let model = load_or_default(args.model.as_deref())?;
    if let Some(y) = &args.close_yaw
        && model.dof_id(y).is_none()
    {
        let hint = closest(y, model.dofs.iter().map(|d| d.name.as_str()))
            .map_or(String::new(), |c| format!("; did you mean `{c}`?"));
        return Err(message(format!(
            "--close-yaw: {} has no DOF `{y}`{hint}",
            model_name(args.model.as_deref())
        )));
    }
    let input = &args.input;
    let file =
        File::open(input).map_err(|e| message(format!("cannot read {}: {e}", input.display())))?;
    let table = read_columns(&model, BufReader::new(file))
        .map_err(|e| message(format!("{}: {e}", input.display())))?;
    let options = FitOptions {
        order: args.order,
        symmetric: args.symmetric,
        events,
        period: args.period,
        right_foot: args.right_foot.clone(),
        left_foot: args.left_foot.clone(),
        close_yaw: args.close_yaw.clone(),
    };
    let (cycle, report) = fit_cycle(&model, &table.times, &table.columns, &options)
        .map_err(|e| message(format!("{}: {e}", input.display())))?;
    // The fit does not bind the cycle when every ground angle is given: check here that the
    // file written loads (feet, phases).
    Motion::bind(&cycle, &model).map_err(|errors| {
        let all: Vec<String> = errors.iter().map(ToString::to_string).collect();
        message(format!(
            "{}: the fitted cycle does not fit the model: {}",
            input.display(),
            all.join("; ")
        ))
    })?;
    let unused: Vec<&str> = table
        .header
        .iter()
        .filter(|h| report.unused.contains(h) || table.skipped.contains(h))
        .map(String::as_str)
        .collect();

    let mut header = format!(
        "Fitted by `gaitgen fit` (gaitgen {}) to {} ({} samples) for {}:\n\
         {} harmonics per series, {}period {} s{}.\n\
         Units: s, fractions of the cycle, rad. Fit residuals (RMS, deg):\n",
        env!("CARGO_PKG_VERSION"),
        input.display(),
        table.times.len(),
        model_name(args.model.as_deref()),
        args.order,
        if args.symmetric { "symmetric, " } else { "" },
        cycle.period,
        if args.period.is_some() {
            ""
        } else {
            " (the time span plus one sample interval)"
        },
    );
    for (name, r) in &report.rms {
        let _ = writeln!(header, "  {name}: {:.4}", r.to_degrees());
    }
    if !unused.is_empty() {
        let _ = writeln!(header, "Unused columns: {}", unused.join(", "));
    }
    let text = cycle.to_toml(header.trim_end());
    // The file must read back under the cycle file's own rules (period, coefficient ranges),
    // as `gaitgen cycle --cycle` reads it: angles of 1e300 rad or times in picoseconds fit to
    // numbers no cycle file may hold, and the residuals to infinity.
    if let Some((name, _)) = report.rms.iter().find(|(_, r)| !r.is_finite()) {
        return Err(message(format!(
            "{}: the fit's residual of `{name}` is not finite (are the angles in rad and \
             finite?); nothing was written",
            input.display()
        )));
    }
    if let Err(e) = crate::cycle::load("the fitted cycle", &text, &model) {
        let first = e
            .diagnostics
            .first()
            .map_or(String::new(), |d| d.message.clone());
        return Err(message(format!(
            "{}: the fitted cycle breaks the cycle file's rules ({first}); are the times in s \
             and the angles in rad? Nothing was written",
            input.display()
        )));
    }
    let Some(path) = &args.output else {
        return out.write_all(text.as_bytes()).map_err(write_err);
    };
    crate::output::write_atomic(path, text.as_bytes())?;
    let width = report.rms.iter().map(|(n, _)| n.len()).max().unwrap_or(0);
    let mut summary = format!(
        "{}: {} samples, period {} s, {} series of {} harmonics{} -> {}\nRMS residual (deg):\n",
        input.display(),
        table.times.len(),
        cycle.period,
        report.rms.len(),
        args.order,
        if args.symmetric { ", symmetric" } else { "" },
        path.display()
    );
    for (name, r) in &report.rms {
        let _ = writeln!(summary, "  {name:<width$}  {:.4}", r.to_degrees());
    }
    if !unused.is_empty() {
        let _ = writeln!(summary, "unused columns: {}", unused.join(", "));
    }
    out.write_all(summary.as_bytes()).map_err(write_err)
}

/// `--events LTO,LHS,RTO`.
fn parse_events(text: &str) -> Result<Events, CliError> {
    let bad = |why: String| message(format!("--events `{text}`: {why}"));
    let parts: Vec<&str> = text.split(',').map(str::trim).collect();
    let [lto, lhs, rto] = parts[..] else {
        return Err(bad(
            "give three fractions of the cycle: left toe-off, left heel strike, right toe-off"
                .into(),
        ));
    };
    let number = |s: &str| {
        s.parse::<f64>()
            .map_err(|_| bad(format!("`{s}` is not a number")))
    };
    Events::new(number(lto)?, number(lhs)?, number(rto)?).map_err(|e| bad(e.to_string()))
}

/// The columns of the input, as `fit_cycle` takes them.
struct Columns {
    header: Vec<String>,
    times: Vec<f64>,
    columns: Vec<(String, Vec<f64>)>,
    /// Columns that are not the model's (neither a DOF, a ground angle nor a root angle) and
    /// hold something other than numbers: not passed to the fit.
    skipped: Vec<String>,
}

/// Whether the fit may read a column: every number in it must then be finite.
fn is_known(model: &Model, name: &str) -> bool {
    model.dof_id(name).is_some()
        || matches!(name, "time" | "root_pitch" | "root_yaw")
        || name.starts_with("ground_angle.")
}

fn read_columns(model: &Model, reader: impl Read) -> Result<Columns, TableError> {
    let table = crate::table::read_table(reader)?;
    let header = table.header;
    let time =
        header
            .iter()
            .position(|h| h == "time")
            .ok_or_else(|| TableError::MissingColumn {
                column: "time".into(),
                hint: "seconds, one cycle from right heel strike".into(),
            })?;
    let mut values: Vec<Vec<f64>> = vec![Vec::new(); header.len()];
    let mut skipped = vec![false; header.len()];
    let mut previous: Option<(f64, u64)> = None;
    for row in &table.rows {
        let (line, record) = (row.line, &row.cells);
        if let Some(t) = record.get(time).and_then(|c| c.parse::<f64>().ok())
            && let Some((before, before_line)) = previous.replace((t, line))
            && (t.is_nan() || t <= before)
        {
            return Err(TableError::BadCell {
                line,
                column: "time".into(),
                text: t.to_string(),
                why: format!(
                    "is not after the time {before} of line {before_line}: the rows must be in \
                     increasing time, each time once"
                ),
            });
        }
        for (i, cell) in record.iter().enumerate() {
            if skipped[i] {
                continue;
            }
            let bad = |why: &str| TableError::BadCell {
                line,
                column: header[i].clone(),
                text: cell.to_string(),
                why: why.into(),
            };
            match cell.parse::<f64>() {
                Ok(x) if x.is_finite() => values[i].push(x),
                Ok(_) if is_known(model, &header[i]) => {
                    return Err(bad("is not a finite number"));
                }
                Err(_) if is_known(model, &header[i]) => return Err(bad("is not a number")),
                _ => skipped[i] = true,
            }
        }
    }
    let times = std::mem::take(&mut values[time]);
    let columns = header
        .iter()
        .zip(values)
        .enumerate()
        .filter(|&(i, _)| i != time && !skipped[i])
        .map(|(_, (h, v))| (h.clone(), v))
        .collect();
    let skipped = header
        .iter()
        .zip(&skipped)
        .filter(|&(_, &s)| s)
        .map(|(h, _)| h.clone())
        .collect();
    Ok(Columns {
        header,
        times,
        columns,
        skipped,
    })
}
