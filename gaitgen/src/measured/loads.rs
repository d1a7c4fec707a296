//! Measured loads: the force sets of an OpenSim external-loads file and the segments they act
//! on.
//!
//! A force set is nine columns, as OpenSim writes them and its `ExternalForce` reads them: the
//! force `<prefix>ground_force_vx|vy|vz` (N), its point of application
//! `<prefix>ground_force_px|py|pz` (m) and a free torque `<prefix>ground_torque_x|y|z` (Nm;
//! optional: zero without it), all in the lab frame. The prefix names the set: `r_`, `l_`,
//! `1_`, `2_`, or empty (OpenSim numbers the plates by an empty prefix, then `1_`, ...). The
//! moment of a set about the ground origin is `point x force + torque`.
//!
//! Which segment a set acts on is given by a loads file (TOML), one `[[load]]` per set, whose
//! `force`, `point` and `torque` are the column prefixes that `x`, `y`, `z` complete (the
//! fields `force_identifier`, `point_identifier`, `torque_identifier` of OpenSim's
//! `ExternalForce`):
//!
//! ```toml
//! [[load]]
//! segment = "right_foot"
//! force = "r_ground_force_v"     # r_ground_force_vx, r_ground_force_vy, r_ground_force_vz
//! point = "r_ground_force_p"     # r_ground_force_px, ...
//! torque = "r_ground_torque_"    # optional: r_ground_torque_x, ...
//! ```
//!
//! Several sets may act on one segment (two plates under a foot): their wrenches add up.
//! Without a loads file, each of the floating phase's loaded segments (its `loads`, e.g.
//! `right_foot`, `left_foot`) takes the one force set on its side: a segment is on the right
//! when a word of its name (split at `_` and other non-alphanumerics, any case) is `r` or
//! `right`, on the left for `l` or `left`, and so is a set by the words of its prefix (`r_`,
//! `right_`, `R`). Anything else (a segment or a set without a side, no set or two sets on
//! one side, ordinal prefixes such as `1_`) is an error that asks for a loads file and shows
//! one for the sets found: gaitgen does not guess which plate a foot stepped on.

use std::path::Path;

use serde::Deserialize;
use toml::Spanned;

use super::coordinates::toml_errors;
use super::trial::Signals;
use super::{Frame, IdError, fail};
use crate::diagnostics::{Diagnostic, Span, closest};
use crate::model::{Model, SegmentId};
use crate::table::{FORCE_LIMIT, POINT_LIMIT};

/// A force set: its name (the prefix, or the load's force prefix) and its columns.
#[derive(Clone, Debug, PartialEq)]
pub struct ForceSet {
    pub name: String,
    pub force: [String; 3],
    pub point: [String; 3],
    pub torque: Option<[String; 3]>,
}

/// A set applied to a segment.
#[derive(Clone, Debug, PartialEq)]
pub struct Assignment {
    pub segment: SegmentId,
    pub set: ForceSet,
}

/// The loads file: one entry per set, with the places of its fields.
#[derive(Clone, Debug)]
pub struct LoadsFile {
    pub origin: String,
    pub text: String,
    pub loads: Vec<LoadEntry>,
    /// OpenSim body -> segment (`[bodies]` of a TOML that names an `external_loads` XML).
    pub bodies: Vec<(String, String)>,
    /// The ground reactions' file an `ExternalLoads` XML names (`<datafile>`), if any.
    pub datafile: Option<std::path::PathBuf>,
}

#[derive(Clone, Debug)]
pub struct LoadEntry {
    pub segment: Spanned<String>,
    pub force: Spanned<String>,
    pub point: Spanned<String>,
    pub torque: Option<Spanned<String>>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct File {
    #[serde(default)]
    load: Vec<Entry>,
    #[serde(default)]
    external_loads: Option<Spanned<String>>,
    #[serde(default)]
    bodies: std::collections::BTreeMap<String, String>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct Entry {
    segment: Spanned<String>,
    force: Spanned<String>,
    point: Spanned<String>,
    #[serde(default)]
    torque: Option<Spanned<String>>,
}

impl LoadsFile {
    /// A TOML loads file, or OpenSim's `ExternalLoads` XML (by the extension `.xml`).
    pub fn read_file(path: &Path) -> Result<LoadsFile, IdError> {
        let xml = path
            .extension()
            .and_then(|e| e.to_str())
            .is_some_and(|e| e.eq_ignore_ascii_case("xml"));
        if xml {
            return super::external_loads::read_file(path);
        }
        let origin = path.display().to_string();
        let text = std::fs::read_to_string(path)
            .map_err(|e| IdError::Message(format!("cannot read {origin}: {e}")))?;
        LoadsFile::parse_in(&origin, &text, path.parent())
    }

    pub fn parse(origin: &str, text: &str) -> Result<LoadsFile, IdError> {
        LoadsFile::parse_in(origin, text, None)
    }

    /// `folder`: where the file is, for an `external_loads` XML it names.
    pub fn parse_in(origin: &str, text: &str, folder: Option<&Path>) -> Result<LoadsFile, IdError> {
        let file: File = toml::from_str(text).map_err(|e| {
            toml_errors(
                origin,
                text,
                vec![
                    Diagnostic::new(e.span().map(Span::from), e.message().trim_end()).with_hint(
                        "a loads file is `[[load]]` tables of `segment`, `force`, `point` and \
                         optionally `torque` (column prefixes completed by x, y, z)",
                    ),
                ],
            )
        })?;
        if let Some(xml) = &file.external_loads {
            if !file.load.is_empty() {
                return Err(toml_errors(
                    origin,
                    text,
                    vec![Diagnostic::new(
                        Span::from(xml.span()),
                        "`external_loads` and `[[load]]` both given: the XML's ExternalForces \
                         are the loads",
                    )],
                ));
            }
            let path = match folder {
                Some(f) if Path::new(xml.get_ref()).is_relative() => f.join(xml.get_ref()),
                _ => Path::new(xml.get_ref()).to_path_buf(),
            };
            if !path.is_file() {
                return Err(toml_errors(
                    origin,
                    text,
                    vec![Diagnostic::new(
                        Span::from(xml.span()),
                        format!("no file {} (relative to the loads file)", path.display()),
                    )],
                ));
            }
            let mut loads = super::external_loads::read_file(&path)?;
            loads.bodies = file.bodies.into_iter().collect();
            return Ok(loads);
        }
        if !file.bodies.is_empty() {
            return Err(toml_errors(
                origin,
                text,
                vec![Diagnostic::new(
                    None,
                    "`[bodies]` maps the OpenSim bodies of an `external_loads` XML: name the \
                     XML, or give the segments in `[[load]]`",
                )],
            ));
        }
        if file.load.is_empty() {
            return Err(toml_errors(
                origin,
                text,
                vec![
                    Diagnostic::new(None, "the loads file has no `[[load]]`").with_hint(
                        "[[load]]\nsegment = \"right_foot\"\nforce = \"r_ground_force_v\"\n\
                         point = \"r_ground_force_p\"\ntorque = \"r_ground_torque_\"",
                    ),
                ],
            ));
        }
        Ok(LoadsFile {
            origin: origin.to_string(),
            text: text.to_string(),
            bodies: Vec::new(),
            datafile: None,
            loads: file
                .load
                .into_iter()
                .map(|e| LoadEntry {
                    segment: e.segment,
                    force: e.force,
                    point: e.point,
                    torque: e.torque,
                })
                .collect(),
        })
    }
}

const FORCE: &str = "ground_force_v";
const POINT: &str = "ground_force_p";
const TORQUE: &str = "ground_torque_";

fn xyz(prefix: &str) -> [String; 3] {
    ["x", "y", "z"].map(|a| format!("{prefix}{a}"))
}

/// The force sets of an OpenSim external-loads file, in the order of their columns.
pub fn find_sets(signals: &Signals) -> Result<Vec<ForceSet>, IdError> {
    let has = |c: &str| signals.labels.iter().any(|l| l == c);
    let mut sets = Vec::new();
    for label in &signals.labels {
        let Some(prefix) = label.strip_suffix(&format!("{FORCE}x")) else {
            continue;
        };
        let force = xyz(&format!("{prefix}{FORCE}"));
        let point = xyz(&format!("{prefix}{POINT}"));
        let torque = xyz(&format!("{prefix}{TORQUE}"));
        let missing: Vec<&String> = force.iter().chain(&point).filter(|c| !has(c)).collect();
        let torques = torque.iter().filter(|c| has(c)).count();
        if !missing.is_empty() || torques == 1 || torques == 2 {
            let mut all: Vec<String> = missing.iter().map(|c| format!("`{c}`")).collect();
            if torques % 3 != 0 {
                all.extend(torque.iter().filter(|c| !has(c)).map(|c| format!("`{c}`")));
            }
            return fail(format!(
                "{}:{}: the force set `{prefix}` (column `{label}`) lacks the column{} {}: a \
                 set is {prefix}{FORCE}x|y|z, {prefix}{POINT}x|y|z and optionally \
                 {prefix}{TORQUE}x|y|z",
                signals.origin,
                signals.header_line,
                if all.len() == 1 { "" } else { "s" },
                all.join(", ")
            ));
        }
        sets.push(ForceSet {
            name: prefix.to_string(),
            force,
            point,
            torque: (torques == 3).then_some(torque),
        });
    }
    Ok(sets)
}

/// Right (`Some(true)`), left (`Some(false)`) or neither, by the words of a name.
pub(crate) fn side(name: &str) -> Option<bool> {
    let lower = name.to_ascii_lowercase();
    let words: Vec<&str> = lower
        .split(|c: char| !c.is_ascii_alphanumeric())
        .filter(|w| !w.is_empty())
        .collect();
    let right = words.iter().any(|w| *w == "r" || *w == "right");
    let left = words.iter().any(|w| *w == "l" || *w == "left");
    match (right, left) {
        (true, false) => Some(true),
        (false, true) => Some(false),
        _ => None,
    }
}

fn shown(prefix: &str) -> String {
    if prefix.is_empty() {
        "(empty prefix)".to_string()
    } else {
        format!("`{prefix}`")
    }
}

/// A loads file for `sets` on `segments`, in order, as an example.
fn example(sets: &[ForceSet], segments: &[&str]) -> String {
    let mut text = String::new();
    for (i, set) in sets.iter().enumerate() {
        if i > 0 {
            text.push('\n');
        }
        let segment = segments.get(i).copied().unwrap_or("SEGMENT");
        text += &format!(
            "[[load]]\nsegment = \"{segment}\"\nforce = \"{}{FORCE}\"\npoint = \"{}{POINT}\"\n",
            set.name, set.name
        );
        if set.torque.is_some() {
            text += &format!("torque = \"{}{TORQUE}\"\n", set.name);
        }
    }
    text
}

/// Without a loads file: each loaded segment of the phase takes the one set on its side.
pub fn assign_by_side(
    model: &Model,
    phase: usize,
    sets: &[ForceSet],
    grf: &str,
) -> Result<Vec<Assignment>, IdError> {
    let segments = &model.phases[phase].supports;
    let names: Vec<&str> = segments
        .iter()
        .map(|&s| model.segments[s].name.as_str())
        .collect();
    let ask = |why: String| {
        fail(format!(
            "{grf}: {why}; say which set acts on which segment with --loads FILE.toml, e.g.\n{}",
            example(sets, &names)
        ))
    };
    if sets.is_empty() {
        return fail(format!(
            "{grf}: no force set (columns <prefix>{FORCE}x|y|z, <prefix>{POINT}x|y|z, \
             <prefix>{TORQUE}x|y|z); name other columns with --loads FILE.toml"
        ));
    }
    if segments.is_empty() {
        return ask(format!(
            "the floating phase `{}` lists no loaded segments",
            model.phases[phase].name
        ));
    }
    let mut out = Vec::new();
    for (&s, name) in segments.iter().zip(&names) {
        let Some(right) = side(name) else {
            return ask(format!(
                "the loaded segment `{name}` has no side (a word `r`, `right`, `l` or `left` in \
                 its name)"
            ));
        };
        let matching: Vec<&ForceSet> = sets
            .iter()
            .filter(|x| side(&x.name) == Some(right))
            .collect();
        match matching.as_slice() {
            [one] => out.push(Assignment {
                segment: s,
                set: (*one).clone(),
            }),
            [] => {
                let all: Vec<String> = sets.iter().map(|x| shown(&x.name)).collect();
                return ask(format!(
                    "no force set on the {} side for `{name}` (the sets' prefixes: {})",
                    if right { "right" } else { "left" },
                    all.join(", ")
                ));
            }
            many => {
                let all: Vec<String> = many.iter().map(|x| shown(&x.name)).collect();
                return ask(format!(
                    "{} force sets on the {} side for `{name}`: {}",
                    many.len(),
                    if right { "right" } else { "left" },
                    all.join(", ")
                ));
            }
        }
    }
    Ok(out)
}

/// With a loads file: its entries, checked against the model and the GRF file's columns
/// (errors at their places in the loads file).
pub fn assign_from_file(
    model: &Model,
    file: &LoadsFile,
    signals: &Signals,
) -> Result<Vec<Assignment>, IdError> {
    let mut diags = Vec::new();
    let mut out = Vec::new();
    let column_hint = |c: &str| {
        closest(c, signals.labels.iter().map(String::as_str))
            .map(|s| format!("did you mean `{s}`?"))
    };
    for e in &file.loads {
        let name = e.segment.get_ref();
        let segment = model.segment_id(name).or_else(|| {
            let mapped = file.bodies.iter().find(|(b, _)| b == name).map(|(_, s)| s);
            match mapped {
                Some(s) => model.segment_id(s),
                None => super::external_loads::OPENSIM_FEET
                    .iter()
                    .find(|(b, _)| b == name)
                    .and_then(|(_, s)| model.segment_id(s)),
            }
        });
        if segment.is_none() {
            let mapped = file.bodies.iter().find(|(b, _)| b == name).map(|(_, s)| s);
            let mut d = Diagnostic::new(
                Span::from(e.segment.span()),
                match mapped {
                    Some(s) => format!(
                        "the model has no segment `{s}` (`[bodies]` maps the OpenSim body \
                         `{name}` to it)"
                    ),
                    None => format!("the model has no segment `{name}`"),
                },
            );
            let guess = closest(
                mapped.unwrap_or(name),
                model.segments.iter().map(|s| s.name.as_str()),
            );
            let mut hint = guess.map_or(String::new(), |c| format!("did you mean `{c}`? "));
            if mapped.is_none() {
                hint += &format!(
                    "(an OpenSim body maps to a segment through a TOML loads file: \
                     external_loads = \"FILE.xml\" and [bodies] {name} = \"{}\")",
                    guess.unwrap_or("SEGMENT")
                );
            }
            if !hint.is_empty() {
                d = d.with_hint(hint.trim_end().to_string());
            }
            diags.push(d);
        }
        let mut columns = |field: &Spanned<String>, what: &str| -> Option<[String; 3]> {
            let cols = xyz(field.get_ref());
            let absent: Vec<&String> = cols
                .iter()
                .filter(|c| !signals.labels.contains(c))
                .collect();
            if absent.is_empty() {
                return Some(cols);
            }
            let mut d = Diagnostic::new(
                Span::from(field.span()),
                format!(
                    "{} has no column `{}` (the {what} prefix `{}` completed by x, y, z)",
                    signals.origin,
                    absent[0],
                    field.get_ref()
                ),
            );
            if let Some(h) = column_hint(absent[0]) {
                d = d.with_hint(h);
            }
            diags.push(d);
            None
        };
        let force = columns(&e.force, "force");
        let point = columns(&e.point, "point");
        let torque = e.torque.as_ref().map(|t| columns(t, "torque"));
        if let (Some(segment), Some(force), Some(point)) = (segment, force, point) {
            match torque {
                Some(None) => {}
                torque => out.push(Assignment {
                    segment,
                    set: ForceSet {
                        name: e.force.get_ref().clone(),
                        force,
                        point,
                        torque: torque.flatten(),
                    },
                }),
            }
        }
    }
    if !diags.is_empty() {
        return Err(toml_errors(&file.origin, &file.text, diags));
    }
    Ok(out)
}

/// One set's load over the GRF file's rows, in the model's ground frame (gaitgen's, or
/// OpenSim's for an imported model: [`super::model_frame`]): force (N), moment about the
/// ground origin (Nm).
#[derive(Clone, Debug)]
pub struct LoadSeries {
    pub segment: SegmentId,
    pub name: String,
    pub force: [Vec<f64>; 3],
    pub moment: [Vec<f64>; 3],
}

/// The wrench of each assigned set at every row of `signals`, whose vectors are in `frame`,
/// in the model's ground frame `model`.
pub fn load_series(
    assignments: &[Assignment],
    signals: &Signals,
    frame: Frame,
    model: Frame,
) -> Result<Vec<LoadSeries>, IdError> {
    let rows = signals.time.len();
    let mut out = Vec::new();
    for a in assignments {
        let get = |cols: &[String; 3]| -> [&[f64]; 3] {
            [0, 1, 2].map(|k| signals.column(&cols[k]).unwrap_or(&[]))
        };
        let (f, p) = (get(&a.set.force), get(&a.set.point));
        let t = a.set.torque.as_ref().map(get);
        let mut series = LoadSeries {
            segment: a.segment,
            name: a.set.name.clone(),
            force: [vec![0.0; rows], vec![0.0; rows], vec![0.0; rows]],
            moment: [vec![0.0; rows], vec![0.0; rows], vec![0.0; rows]],
        };
        for i in 0..rows {
            let at = |c: [&[f64]; 3]| [0, 1, 2].map(|k| c[k].get(i).copied().unwrap_or(0.0));
            let check = |v: [f64; 3], cols: &[String; 3], limit: f64, unit: &str| match (0..3)
                .find(|&k| v[k].abs() > limit)
            {
                Some(k) => fail(format!(
                    "{}: column `{}` is {} {unit}, beyond the {limit:e} {unit} a load may be",
                    signals.place(i),
                    cols[k],
                    v[k]
                )),
                None => Ok(()),
            };
            let (fv, pv) = (at(f), at(p));
            check(fv, &a.set.force, FORCE_LIMIT, "N")?;
            check(pv, &a.set.point, POINT_LIMIT, "m")?;
            let tv = match (&t, &a.set.torque) {
                (Some(t), Some(cols)) => {
                    let tv = at(*t);
                    check(tv, cols, FORCE_LIMIT, "Nm")?;
                    tv
                }
                _ => [0.0; 3],
            };
            let [fx, fy, fz] = super::to_model(frame, model, fv);
            let [px, py, pz] = super::to_model(frame, model, pv);
            let [tx, ty, tz] = super::to_model(frame, model, tv);
            let m = [
                py * fz - pz * fy + tx,
                pz * fx - px * fz + ty,
                px * fy - py * fx + tz,
            ];
            for k in 0..3 {
                series.force[k][i] = [fx, fy, fz][k];
                series.moment[k][i] = m[k];
            }
        }
        out.push(series);
    }
    Ok(out)
}
