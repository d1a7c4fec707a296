//! The coordinates file's columns as the model's DOFs.
//!
//! By default a column maps to the DOF of the same name. A coordinate map (TOML) maps columns
//! whose names differ, with a sign, an offset and their unit, and can hold DOFs the trial does
//! not have at a fixed value:
//!
//! ```toml
//! [columns]
//! # q(dof) = sign * value + offset, in the column's units; then degrees to radians when the
//! # column is in degrees (`degrees`, default: the file's `inDegrees`).
//! "hip_flexion_r" = { dof = "right_hip_x", sign = 1.0, offset = 0.0, degrees = true }
//! "knee_angle_r" = { dof = "right_knee_x", sign = -1.0 }
//!
//! [fixed]
//! # DOFs the trial does not measure, held at a value (rad, or m for translations).
//! neck_x = 0.0
//! ```
//!
//! `sign` defaults to 1 and `offset` to 0. A column named in `[columns]` is used only as it
//! says; the other columns still map by name, and columns that map to no DOF are ignored
//! (the summary lists them). Every DOF but the rollover DOF (0: it is idle in a floating
//! phase) must get a column or a fixed value. Rotational coordinates are in degrees when the
//! file's header says `inDegrees=yes`; the floating base's translations (its first three DOFs,
//! m) are never converted, and are mapped from the file's frame to gaitgen's
//! ([`super::Frame`]).

use std::collections::BTreeMap;
use std::path::Path;

use serde::Deserialize;
use toml::Spanned;

use super::trial::Signals;
use super::{Frame, IdError, fail};
use crate::diagnostics::{Diagnostic, Span, SpecErrors, closest};
use crate::model::{DofOwner, Model};

/// One column of a coordinate map.
#[derive(Clone, Debug, PartialEq)]
pub struct ColumnMap {
    pub column: String,
    pub dof: String,
    pub sign: f64,
    pub offset: f64,
    /// `None`: as the file's header says.
    pub degrees: Option<bool>,
    /// Where the column's key and its `dof` stand in the map's text.
    pub column_span: Span,
    pub dof_span: Span,
}

/// A coordinate map file, read and checked for its own consistency (the model and the trial
/// are checked by [`map_coordinates`]).
#[derive(Clone, Debug, Default)]
pub struct CoordinateMap {
    pub origin: String,
    pub text: String,
    pub columns: Vec<ColumnMap>,
    /// DOF, value (rad or m), the span of its key.
    pub fixed: Vec<(String, f64, Span)>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct MapFile {
    #[serde(default)]
    columns: BTreeMap<Spanned<String>, Spanned<ColumnFile>>,
    #[serde(default)]
    fixed: BTreeMap<Spanned<String>, Spanned<f64>>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct ColumnFile {
    dof: Spanned<String>,
    #[serde(default)]
    sign: Option<Spanned<f64>>,
    #[serde(default)]
    offset: Option<Spanned<f64>>,
    #[serde(default)]
    degrees: Option<bool>,
}

pub(crate) fn toml_errors(origin: &str, text: &str, diagnostics: Vec<Diagnostic>) -> IdError {
    IdError::Located(SpecErrors {
        origin: origin.to_string(),
        text: text.to_string(),
        diagnostics,
    })
}

impl CoordinateMap {
    pub fn read_file(path: &Path) -> Result<CoordinateMap, IdError> {
        let origin = path.display().to_string();
        let text = std::fs::read_to_string(path)
            .map_err(|e| IdError::Message(format!("cannot read {origin}: {e}")))?;
        CoordinateMap::parse(&origin, &text)
    }

    pub fn parse(origin: &str, text: &str) -> Result<CoordinateMap, IdError> {
        let file: MapFile = toml::from_str(text).map_err(|e| {
            toml_errors(
                origin,
                text,
                vec![
                    Diagnostic::new(e.span().map(Span::from), e.message().trim_end()).with_hint(
                        "a coordinate map has `[columns]` (\"column\" = { dof = \"...\", \
                         sign = 1.0, offset = 0.0, degrees = true }) and `[fixed]` (dof = value)",
                    ),
                ],
            )
        })?;
        let mut diags = Vec::new();
        let mut columns: Vec<ColumnMap> = file
            .columns
            .into_iter()
            .map(|(k, v)| {
                let column_span = Span::from(k.span());
                let c = v.into_inner();
                let dof_span = Span::from(c.dof.span());
                for (what, value) in [("sign", &c.sign), ("offset", &c.offset)] {
                    if let Some(x) = value
                        && !(x.get_ref().is_finite() && x.get_ref().abs() <= 1e6)
                    {
                        diags.push(Diagnostic::new(
                            Span::from(x.span()),
                            format!("`{what}` must be a finite number within 1e6"),
                        ));
                    }
                }
                if let Some(s) = &c.sign
                    && *s.get_ref() == 0.0
                {
                    diags.push(
                        Diagnostic::new(Span::from(s.span()), "`sign` is 0")
                            .with_hint("use `[fixed]` to hold a DOF at a value"),
                    );
                }
                ColumnMap {
                    column: k.into_inner(),
                    dof: c.dof.into_inner(),
                    sign: c.sign.map_or(1.0, |s| s.into_inner()),
                    offset: c.offset.map_or(0.0, |s| s.into_inner()),
                    degrees: c.degrees,
                    column_span,
                    dof_span,
                }
            })
            .collect();
        columns.sort_by_key(|c| c.column_span.start);
        let mut fixed: Vec<(String, f64, Span)> = file
            .fixed
            .into_iter()
            .map(|(k, v)| {
                let span = Span::from(k.span());
                if !(v.get_ref().is_finite() && v.get_ref().abs() <= 1e6) {
                    diags.push(Diagnostic::new(
                        Span::from(v.span()),
                        "a fixed value must be a finite number within 1e6",
                    ));
                }
                (k.into_inner(), v.into_inner(), span)
            })
            .collect();
        fixed.sort_by_key(|f| f.2.start);
        if !diags.is_empty() {
            return Err(toml_errors(origin, text, diags));
        }
        Ok(CoordinateMap {
            origin: origin.to_string(),
            text: text.to_string(),
            columns,
            fixed,
        })
    }
}

/// Where a DOF's values come from.
#[derive(Clone, Debug, PartialEq)]
pub enum Source {
    /// A column of the file (its name).
    Column(String),
    /// A fixed value of the coordinate map.
    Fixed(f64),
    /// The rollover DOF: 0.
    Idle,
}

/// The model's coordinates over the trial: `q[dof][row]` (rad, m; gaitgen's frame).
#[derive(Clone, Debug)]
pub struct Coordinates {
    pub q: Vec<Vec<f64>>,
    pub sources: Vec<Source>,
    /// The file's columns no DOF took.
    pub unused: Vec<String>,
    /// Whether rotational columns were read in degrees (the header's `inDegrees`).
    pub in_degrees: bool,
}

/// The coordinates of every DOF of `model` from `signals`, by name or by `map`.
pub fn map_coordinates(
    model: &Model,
    signals: &Signals,
    map: Option<&CoordinateMap>,
    frame: Frame,
) -> Result<Coordinates, IdError> {
    let empty = CoordinateMap::default();
    let map = map.unwrap_or(&empty);
    let n = model.dofs.len();
    let rows = signals.time.len();
    let file_degrees = signals.in_degrees == Some(true);
    let translations = model
        .floating
        .as_ref()
        .map_or(0..0, |b| b.first_dof..b.first_dof + 3);
    let mut diags = Vec::new();
    // Per DOF: (column index, sign, offset, degrees) or a fixed value.
    enum Take {
        Column(usize, f64, f64, bool),
        Fixed(f64),
    }
    let mut takes: Vec<Option<(Take, Option<Span>)>> = (0..n).map(|_| None).collect();
    let dof_hint = |name: &str| {
        closest(name, model.dofs.iter().map(|d| d.name.as_str()))
            .map_or(String::new(), |c| format!("did you mean `{c}`?"))
    };
    let mut claim = |d: usize, take: Take, span: Span, diags: &mut Vec<Diagnostic>, what: &str| {
        if d == model.rollover.dof {
            diags.push(
                Diagnostic::new(
                    span,
                    format!(
                        "`{}` is the rollover DOF, idle in a floating phase (always 0)",
                        model.dofs[d].name
                    ),
                )
                .with_hint(format!("remove this {what}")),
            );
            return;
        }
        match &takes[d] {
            Some((_, Some(first))) => diags.push(
                Diagnostic::new(span, format!("DOF `{}` is given twice", model.dofs[d].name))
                    .with_note(*first, "first given here"),
            ),
            _ => takes[d] = Some((take, Some(span))),
        }
    };
    for c in &map.columns {
        let Some(j) = signals.labels.iter().position(|l| *l == c.column) else {
            let mut d = Diagnostic::new(
                c.column_span,
                format!("{} has no column `{}`", signals.origin, c.column),
            );
            if let Some(s) = closest(&c.column, signals.labels.iter().map(String::as_str)) {
                d = d.with_hint(format!("did you mean `{s}`?"));
            }
            diags.push(d);
            continue;
        };
        let Some(d) = model.dof_id(&c.dof) else {
            let mut diag = Diagnostic::new(c.dof_span, format!("the model has no DOF `{}`", c.dof));
            let hint = dof_hint(&c.dof);
            if !hint.is_empty() {
                diag = diag.with_hint(hint);
            }
            diags.push(diag);
            continue;
        };
        let translation = translations.contains(&d);
        if translation && c.degrees == Some(true) {
            diags.push(Diagnostic::new(
                c.dof_span,
                format!(
                    "`{}` is a translation of the floating base (m): it has no degrees",
                    c.dof
                ),
            ));
            continue;
        }
        let degrees = !translation && c.degrees.unwrap_or(file_degrees);
        claim(
            d,
            Take::Column(j, c.sign, c.offset, degrees),
            c.dof_span,
            &mut diags,
            "column",
        );
    }
    for (name, value, span) in &map.fixed {
        let Some(d) = model.dof_id(name) else {
            let mut diag = Diagnostic::new(*span, format!("the model has no DOF `{name}`"));
            let hint = dof_hint(name);
            if !hint.is_empty() {
                diag = diag.with_hint(hint);
            }
            diags.push(diag);
            continue;
        };
        claim(d, Take::Fixed(*value), *span, &mut diags, "fixed value");
    }
    if !diags.is_empty() {
        return Err(toml_errors(&map.origin, &map.text, diags));
    }
    // By name: the columns the map does not name.
    let mapped: Vec<&str> = map.columns.iter().map(|c| c.column.as_str()).collect();
    let mut missing = Vec::new();
    for (d, take) in takes.iter_mut().enumerate() {
        if d == model.rollover.dof || take.is_some() {
            continue;
        }
        let name = &model.dofs[d].name;
        match signals
            .labels
            .iter()
            .position(|l| l == name && !mapped.contains(&l.as_str()))
        {
            Some(j) => {
                let degrees = !translations.contains(&d) && file_degrees;
                *take = Some((Take::Column(j, 1.0, 0.0, degrees), None));
            }
            None => missing.push(d),
        }
    }
    if let Some(&first) = missing.first() {
        let candidates = || {
            signals
                .labels
                .iter()
                .map(String::as_str)
                .filter(|l| !mapped.contains(l))
        };
        let named: Vec<String> = missing
            .iter()
            .map(|&d| {
                let name = &model.dofs[d].name;
                match closest(name, candidates()) {
                    Some(c) => format!("`{name}` (did you mean `{c}`?)"),
                    None => format!("`{name}`"),
                }
            })
            .collect();
        // Point at the column the first missing DOF's name resembles, if any.
        let column = closest(&model.dofs[first].name, candidates())
            .and_then(|c| signals.labels.iter().position(|l| l == c))
            .and_then(|j| signals.label_columns.get(j).copied())
            .unwrap_or(1);
        return fail(format!(
            "{}:{}:{column}: no column for the DOF{} {} of the model; the file's columns are: \
             {}. Name the columns as the model's DOFs, or map them with --coordinate-map \
             (`[columns]` \"column\" = {{ dof = \"...\" }}, or `[fixed]` dof = value for a DOF \
             not measured)",
            signals.origin,
            signals.header_line,
            if missing.len() == 1 { "" } else { "s" },
            named.join(", "),
            signals.labels.join(", ")
        ));
    }
    let mut q = vec![vec![0.0; rows]; n];
    let mut sources = vec![Source::Idle; n];
    let mut used = vec![false; signals.labels.len()];
    for d in 0..n {
        match &takes[d] {
            None => {}
            Some((Take::Fixed(v), _)) => {
                q[d].fill(*v);
                sources[d] = Source::Fixed(*v);
            }
            Some((Take::Column(j, sign, offset, degrees), _)) => {
                used[*j] = true;
                for (slot, &x) in q[d].iter_mut().zip(&signals.columns[*j]) {
                    let v = sign * x + offset;
                    *slot = if *degrees { v.to_radians() } else { v };
                }
                sources[d] = Source::Column(signals.labels[*j].clone());
            }
        }
    }
    if !translations.is_empty() {
        let t0 = translations.start;
        let file: [Vec<f64>; 3] = [q[t0].clone(), q[t0 + 1].clone(), q[t0 + 2].clone()];
        let src: [Source; 3] = [
            sources[t0].clone(),
            sources[t0 + 1].clone(),
            sources[t0 + 2].clone(),
        ];
        for i in 0..rows {
            let g = frame.to_gaitgen([file[0][i], file[1][i], file[2][i]]);
            for k in 0..3 {
                q[t0 + k][i] = g[k];
            }
        }
        let order = frame.to_gaitgen([0usize, 1, 2].map(|k| k as f64));
        for k in 0..3 {
            sources[t0 + k] = src[order[k] as usize].clone();
        }
    }
    for (dof, values) in model.dofs.iter().zip(q.iter_mut()) {
        if let DofOwner::Rollover = dof.owner {
            values.fill(0.0);
        }
    }
    let unused = signals
        .labels
        .iter()
        .zip(&used)
        .filter(|(_, u)| !**u)
        .map(|(l, _)| l.clone())
        .collect();
    Ok(Coordinates {
        q,
        sources,
        unused,
        in_degrees: file_degrees,
    })
}
