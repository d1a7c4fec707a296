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
//! For a C3D trial (points as columns `<label>.x|y|z`), `[base]` takes the floating base's pose
//! from three points, as Plug-in Gait writes each segment (an origin and a point on each of its
//! anterior, left and proximal axes):
//!
//! ```toml
//! [base]
//! origin = "PELO"        # the pelvis frame's origin (Plug-in Gait: between the hip centres)
//! anterior = "PELA"      # a point on its anterior axis: the root's Y
//! proximal = "PELP"      # a point on its proximal axis: the root's Z (Y made orthogonal to it)
//! at_joints = ["right_hip", "left_hip"]   # the model's point placed at `origin`: the mean of
//! # these joints' centres (root frame); or `at = [x, y, z]` (m); default the root's origin
//! ```
//!
//! The root's X is Y x Z (to the right); the rotation is decomposed in the base's axis sequence
//! (three distinct axes; angles unwrapped over the trial), the translation is the root's
//! origin, in gaitgen's frame (the lab's points mapped by the frame), in the file's length
//! unit (`POINT:UNITS`) converted to m.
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
use crate::nalgebra::{Matrix3, Vector3};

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
    /// The floating base's pose from points (`[base]`), if the map gives it.
    pub base: Option<BaseMap>,
}

/// `[base]`: the floating base's six coordinates from three points of the trial (columns
/// `<point>.x|y|z`, lab frame, the file's length unit; see the module's documentation).
#[derive(Clone, Debug, PartialEq)]
pub struct BaseMap {
    /// Point names and the spans of their values.
    pub origin: (String, Span),
    pub anterior: (String, Span),
    pub proximal: (String, Span),
    /// The root-frame point (m) placed at `origin`.
    pub at: BaseAt,
    /// The `[base]` table's span.
    pub span: Span,
}

/// Where `origin` is in the root segment's frame.
#[derive(Clone, Debug, PartialEq)]
pub enum BaseAt {
    /// A point (m) of the root's frame (`at = [x, y, z]`; default the root's origin).
    Point([f64; 3]),
    /// The mean of these joints' centres, each a child of the root (`at_joints = [...]`).
    Joints(Vec<String>, Span),
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct MapFile {
    #[serde(default)]
    columns: BTreeMap<Spanned<String>, Spanned<ColumnFile>>,
    #[serde(default)]
    fixed: BTreeMap<Spanned<String>, Spanned<f64>>,
    #[serde(default)]
    base: Option<Spanned<BaseFile>>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct BaseFile {
    origin: Spanned<String>,
    anterior: Spanned<String>,
    proximal: Spanned<String>,
    #[serde(default)]
    at: Option<Spanned<[f64; 3]>>,
    #[serde(default)]
    at_joints: Option<Spanned<Vec<String>>>,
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
        let base = file.base.map(|b| {
            let span = Span::from(b.span());
            let b = b.into_inner();
            let named = |s: Spanned<String>| (s.get_ref().clone(), Span::from(s.span()));
            let at = match (b.at, b.at_joints) {
                (Some(at), Some(j)) => {
                    diags.push(
                        Diagnostic::new(Span::from(j.span()), "`at` and `at_joints` both given")
                            .with_note(Span::from(at.span()), "`at` is here")
                            .with_hint("give one: a point of the root's frame, or joints"),
                    );
                    BaseAt::Point([0.0; 3])
                }
                (Some(at), None) => {
                    if at
                        .get_ref()
                        .iter()
                        .any(|x| !(x.is_finite() && x.abs() <= 100.0))
                    {
                        diags.push(Diagnostic::new(
                            Span::from(at.span()),
                            "`at` must be three finite numbers within 100 m",
                        ));
                    }
                    BaseAt::Point(at.into_inner())
                }
                (None, Some(j)) => {
                    let span = Span::from(j.span());
                    if j.get_ref().is_empty() {
                        diags.push(Diagnostic::new(span, "`at_joints` names no joint"));
                    }
                    BaseAt::Joints(j.into_inner(), span)
                }
                (None, None) => BaseAt::Point([0.0; 3]),
            };
            BaseMap {
                origin: named(b.origin),
                anterior: named(b.anterior),
                proximal: named(b.proximal),
                at,
                span,
            }
        });
        if !diags.is_empty() {
            return Err(toml_errors(origin, text, diags));
        }
        Ok(CoordinateMap {
            origin: origin.to_string(),
            text: text.to_string(),
            columns,
            fixed,
            base,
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
    /// The floating base's pose from points (`[base]`; the origin point's name).
    Base(String),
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
        Base(usize),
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
    if let Some(base) = &map.base {
        match &model.floating {
            None => diags.push(Diagnostic::new(
                base.span,
                "`[base]` gives the floating base's pose, but the model has no `[floating_base]`",
            )),
            Some(fb) => {
                for (name, span) in [&base.origin, &base.anterior, &base.proximal] {
                    if signals.column(&format!("{name}.x")).is_none() {
                        let points: Vec<&str> = signals
                            .labels
                            .iter()
                            .filter_map(|l| l.strip_suffix(".x"))
                            .collect();
                        let mut d = Diagnostic::new(
                            *span,
                            format!(
                                "{} has no point `{name}` (columns `{name}.x`, `.y`, `.z`)",
                                signals.origin
                            ),
                        );
                        if let Some(c) = closest(name, points.iter().copied()) {
                            d = d.with_hint(format!("did you mean `{c}`?"));
                        }
                        diags.push(d);
                    }
                }
                if let BaseAt::Joints(names, span) = &base.at {
                    let root = model.root();
                    for name in names {
                        let ok = model.joints().any(|(s, j)| {
                            j.name == *name && model.segments[s].parent == Some(root)
                        });
                        if !ok {
                            let children = model
                                .joints()
                                .filter(|(s, _)| model.segments[*s].parent == Some(root))
                                .map(|(_, j)| format!("`{}`", j.name))
                                .collect::<Vec<_>>()
                                .join(", ");
                            diags.push(Diagnostic::new(
                                *span,
                                format!(
                                    "`{name}` is not a joint of the root segment `{}` (its joints: \
                                     {children})",
                                    model.segments[root].name
                                ),
                            ));
                        }
                    }
                }
                for k in 0..6 {
                    claim(
                        fb.first_dof + k,
                        Take::Base(k),
                        base.span,
                        &mut diags,
                        "[base]",
                    );
                }
            }
        }
    }
    if !diags.is_empty() {
        return Err(toml_errors(&map.origin, &map.text, diags));
    }
    let pose = match &map.base {
        Some(base) => Some(base_pose(model, signals, base, frame)?),
        None => None,
    };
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
                // Translations (m) are never in degrees: the floating base's and a general
                // joint's (an imported OpenSim model's `pelvis_tx`, a knee's slide).
                let degrees =
                    !translations.contains(&d) && !model.is_translational(d) && file_degrees;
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
                for (i, (slot, &x)) in q[d].iter_mut().zip(&signals.columns[*j]).enumerate() {
                    if !x.is_finite() {
                        return fail(invalid(signals, i, &signals.labels[*j]));
                    }
                    let v = sign * x + offset;
                    *slot = if *degrees { v.to_radians() } else { v };
                }
                sources[d] = Source::Column(signals.labels[*j].clone());
            }
            Some((Take::Base(k), _)) => {
                if let (Some(pose), Some(base)) = (&pose, &map.base) {
                    q[d].clone_from(&pose[*k]);
                    sources[d] = Source::Base(base.origin.0.clone());
                }
            }
        }
    }
    if let Some(base) = &map.base {
        for name in [&base.origin.0, &base.anterior.0, &base.proximal.0] {
            for (j, l) in signals.labels.iter().enumerate() {
                if l.strip_prefix(name.as_str())
                    .is_some_and(|r| [".x", ".y", ".z"].contains(&r))
                {
                    used[j] = true;
                }
            }
        }
    }
    if !translations.is_empty() && map.base.is_none() {
        let t0 = translations.start;
        let file: [Vec<f64>; 3] = [q[t0].clone(), q[t0 + 1].clone(), q[t0 + 2].clone()];
        let src: [Source; 3] = [
            sources[t0].clone(),
            sources[t0 + 1].clone(),
            sources[t0 + 2].clone(),
        ];
        let model_frame = super::model_frame(model);
        for i in 0..rows {
            let g = super::to_model(frame, model_frame, [file[0][i], file[1][i], file[2][i]]);
            for k in 0..3 {
                q[t0 + k][i] = g[k];
            }
        }
        // Which file component each DOF took (1-based, so that a sign flip shows).
        let order = super::to_model(frame, model_frame, [1.0, 2.0, 3.0]);
        for k in 0..3 {
            sources[t0 + k] = src[order[k].abs() as usize - 1].clone();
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

/// The message for a value that is not finite: a gap in a C3D point, or NaN in a text file.
fn invalid(signals: &Signals, i: usize, column: &str) -> String {
    match (signals.first_frame, column.rsplit_once('.')) {
        (Some(_), Some((point, _))) => format!(
            "{}: point `{point}` is invalid (a gap) at frame {} (time {} s); fill the gap, or \
             choose frames without it with --from and --to",
            signals.origin,
            signals.place(i).rsplit("frame ").next().unwrap_or(""),
            signals.time[i]
        ),
        _ => format!(
            "{}: column `{column}` is not a finite number",
            signals.place(i)
        ),
    }
}

/// The angles `[a, b, c]` of `R = R_i(a) R_j(b) R_k(c)` for three distinct axes `i, j, k`
/// (0, 1, 2 for X, Y, Z), `b` within +-90 degrees; `None` for a sequence that repeats an axis.
pub fn tait_bryan(r: &Matrix3<f64>, [i, j, k]: [usize; 3]) -> Option<[f64; 3]> {
    if i == j || j == k || i == k || i > 2 || j > 2 || k > 2 {
        return None;
    }
    let e = if j == (i + 1) % 3 { 1.0 } else { -1.0 };
    Some([
        (-e * r[(j, k)]).atan2(r[(k, k)]),
        (e * r[(i, k)]).clamp(-1.0, 1.0).asin(),
        (-e * r[(i, j)]).atan2(r[(i, i)]),
    ])
}

/// `x` made continuous: jumps of more than pi between rows taken as wraps of 2 pi.
fn unwrap(x: &mut [f64]) {
    let tau = std::f64::consts::TAU;
    let mut shift = 0.0;
    for i in 1..x.len() {
        let previous = x[i - 1];
        let mut v = x[i] + shift;
        while v - previous > std::f64::consts::PI {
            v -= tau;
            shift -= tau;
        }
        while v - previous < -std::f64::consts::PI {
            v += tau;
            shift += tau;
        }
        x[i] = v;
    }
}

/// The floating base's six coordinates from `[base]`'s points: the root frame's Z along
/// `proximal - origin`, its Y along `anterior - origin` made orthogonal to Z, X = Y x Z; its
/// origin such that the root-frame point `at` lies at `origin`; the rotation decomposed in the
/// base's axis sequence.
fn base_pose(
    model: &Model,
    signals: &Signals,
    base: &BaseMap,
    frame: Frame,
) -> Result<[Vec<f64>; 6], IdError> {
    let Some(fb) = &model.floating else {
        return fail("[base] needs a floating base");
    };
    let axes: Vec<usize> = fb.rotation.axes().iter().map(|a| a.index()).collect();
    let sequence: [usize; 3] = match axes.as_slice() {
        [a, b, c] => [*a, *b, *c],
        _ => [0, 0, 0],
    };
    let at = match &base.at {
        BaseAt::Point(p) => Vector3::from(*p),
        BaseAt::Joints(names, _) => {
            let mut sum = Vector3::zeros();
            for (_, j) in model.joints().filter(|(_, j)| names.contains(&j.name)) {
                sum += Vector3::from(j.origin.map(|v| v.nominal(model)));
            }
            sum / names.len().max(1) as f64
        }
    };
    let unit = signals.length_unit.unwrap_or(1.0);
    let point = |name: &str| -> [&[f64]; 3] {
        ["x", "y", "z"].map(|a| signals.column(&format!("{name}.{a}")).unwrap_or(&[]))
    };
    let (o, a, p) = (
        point(&base.origin.0),
        point(&base.anterior.0),
        point(&base.proximal.0),
    );
    let rows = signals.time.len();
    let mut out: [Vec<f64>; 6] = std::array::from_fn(|_| Vec::with_capacity(rows));
    for i in 0..rows {
        let mut v = [Vector3::zeros(); 3];
        for (slot, (track, name)) in v.iter_mut().zip([
            (o, &base.origin.0),
            (a, &base.anterior.0),
            (p, &base.proximal.0),
        ]) {
            let raw = [0, 1, 2].map(|k| track[k].get(i).copied().unwrap_or(f64::NAN) * unit);
            if raw.iter().any(|x| !x.is_finite()) {
                return fail(invalid(signals, i, &format!("{name}.x")));
            }
            *slot = Vector3::from(frame.to_gaitgen(raw));
        }
        let z = v[2] - v[0];
        let forward = v[1] - v[0];
        let y = forward - z * (forward.dot(&z) / z.norm_squared().max(f64::MIN_POSITIVE));
        let (zn, yn) = (z.norm(), y.norm());
        if !(zn > 1e-9 && yn > 1e-9) {
            return fail(format!(
                "{}: points `{}`, `{}` and `{}` do not span a frame (two coincide or are in \
                 line)",
                signals.place(i),
                base.origin.0,
                base.anterior.0,
                base.proximal.0
            ));
        }
        let (z, y) = (z / zn, y / yn);
        let r = Matrix3::from_columns(&[y.cross(&z), y, z]);
        let Some(angles) = tait_bryan(&r, sequence) else {
            return fail(format!(
                "the floating base's rotations `{}` repeat an axis: [base] decomposes three \
                 distinct axes only",
                axes.iter().map(|&k| ['X', 'Y', 'Z'][k]).collect::<String>()
            ));
        };
        let position = v[0] - r * at;
        for k in 0..3 {
            out[k].push(position[k]);
            out[3 + k].push(angles[k]);
        }
    }
    for series in &mut out[3..] {
        unwrap(series);
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::nalgebra::Rotation3;

    #[test]
    fn tait_bryan_inverts_every_sequence_of_three_distinct_axes() {
        let unit = [Vector3::x_axis(), Vector3::y_axis(), Vector3::z_axis()];
        let angles = [0.3, -0.7, 1.9];
        for seq in [
            [0, 1, 2],
            [0, 2, 1],
            [1, 0, 2],
            [1, 2, 0],
            [2, 0, 1],
            [2, 1, 0],
        ] {
            let r = Rotation3::from_axis_angle(&unit[seq[0]], angles[0])
                * Rotation3::from_axis_angle(&unit[seq[1]], angles[1])
                * Rotation3::from_axis_angle(&unit[seq[2]], angles[2]);
            let got = tait_bryan(r.matrix(), seq).unwrap();
            for k in 0..3 {
                assert!((got[k] - angles[k]).abs() < 1e-12, "{seq:?}: {got:?}");
            }
        }
        assert!(tait_bryan(&Matrix3::identity(), [0, 1, 0]).is_none());
    }

    #[test]
    fn unwrap_removes_jumps_of_two_pi() {
        let mut x = vec![3.0, 3.1, -3.1, -3.0, 3.1];
        unwrap(&mut x);
        let tau = std::f64::consts::TAU;
        let want = [3.0, 3.1, tau - 3.1, tau - 3.0, 3.1];
        for (a, b) in x.iter().zip(want) {
            assert!((a - b).abs() < 1e-12, "{x:?}");
        }
    }
}
