//! A gait cycle as a file: period, gait events, one Fourier series per DOF and one per foot's
//! ground angle, optionally symmetric. Saved and loaded as TOML:
//!
//! ```toml
//! period = 1.1          # s
//! symmetric = true      # the left side is the right side half a cycle later
//! right_foot = "right_foot"
//! left_foot = "left_foot"
//!
//! [events]              # fractions of the cycle; right heel strike is at 0
//! left_toe_off = 0.12
//! left_heel_strike = 0.5
//! right_toe_off = 0.62
//!
//! [dofs]                # rad: q(t) = a0 + sum_k a[k] cos(k w t) + b[k] sin(k w t)
//! right_hip_x = { a0 = 0.2, a = [0.3, 0.0], b = [-0.1, 0.02] }
//!
//! [ground_angles]       # rad, used while the foot roots the kinematics
//! right_foot = { a0 = 0.0, a = [0.1, 0.0], b = [0.2, 0.0] }
//! ```
//!
//! [`Cycle::from_toml`] checks the file on its own (syntax, keys, numbers, event order);
//! [`super::Motion::bind`] checks it against a model.

use std::fmt::Write as _;

use serde::Deserialize;
use toml::Spanned;

use super::events::Events;
use super::fourier::Fourier;
use crate::diagnostics::{Diagnostic, Span, SpecErrors};

/// The coefficients of one Fourier series (its period is the cycle's).
#[derive(Clone, Debug, PartialEq)]
pub struct Series {
    pub a0: f64,
    /// Cosine coefficients of harmonics 1..=N.
    pub a: Vec<f64>,
    /// Sine coefficients of harmonics 1..=N.
    pub b: Vec<f64>,
}

impl Series {
    pub fn constant(value: f64, order: usize) -> Series {
        Series {
            a0: value,
            a: vec![0.0; order],
            b: vec![0.0; order],
        }
    }

    pub fn order(&self) -> usize {
        self.a.len()
    }

    pub fn fourier(&self, period: f64) -> Fourier {
        Fourier {
            period,
            a0: self.a0,
            a: self.a.clone(),
            b: self.b.clone(),
        }
    }

    pub fn of(f: &Fourier) -> Series {
        Series {
            a0: f.a0,
            a: f.a.clone(),
            b: f.b.clone(),
        }
    }
}

/// A gait cycle.
#[derive(Clone, Debug, PartialEq)]
pub struct Cycle {
    /// Seconds.
    pub period: f64,
    pub events: Events,
    /// Only the right side's and the midline DOFs (and the right foot's ground angle) are given;
    /// the left side is the right side half a cycle later, mirrored.
    pub symmetric: bool,
    /// The rollover feet that strike at 0 (right) and at `events.left_heel_strike` (left).
    pub right_foot: String,
    pub left_foot: String,
    /// Per DOF name, in file order.
    pub dofs: Vec<(String, Series)>,
    /// Per foot name, in file order.
    pub ground_angles: Vec<(String, Series)>,
}

/// Where the entries of a cycle file are, for errors found when binding it to a model.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct CycleSpans {
    pub right_foot: Option<Span>,
    pub left_foot: Option<Span>,
    pub events: Option<Span>,
    pub symmetric: Option<Span>,
    /// Per entry of `dofs` / `ground_angles`: the key's span.
    pub dofs: Vec<Span>,
    pub ground_angles: Vec<Span>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct EventsFile {
    left_toe_off: f64,
    left_heel_strike: f64,
    right_toe_off: f64,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct SeriesFile {
    a0: f64,
    #[serde(default)]
    a: Vec<f64>,
    #[serde(default)]
    b: Vec<f64>,
}

/// The periods a cycle may have, in seconds: human gait cycles last about 0.8 to 2 s; the
/// bounds keep the velocities and accelerations of any admissible series finite.
pub const PERIOD_RANGE: [f64; 2] = [0.1, 100.0];
/// The largest magnitude of a Fourier coefficient, in rad (573 degrees): joint and ground
/// angles are far below it, and with [`MAX_HARMONICS`] and the shortest period the
/// accelerations stay below about 2e9 rad/s^2 and the loads of the default model below about
/// 1.5e16 (measured on the extreme admissible cycle, `tests/cycle_fuzz.rs`): finite.
pub const MAX_COEFFICIENT: f64 = 10.0;
/// The most harmonics per series.
pub const MAX_HARMONICS: usize = 50;

/// Why a period is not admissible, or `None`.
pub fn period_problem(period: f64) -> Option<String> {
    let [lo, hi] = PERIOD_RANGE;
    (!(lo..=hi).contains(&period))
        .then(|| format!("the period must be from {lo} to {hi} seconds, not {period:?}"))
}

/// The file as serde reads it; the order of the series in the text is recovered from the spans.
#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct CycleFile {
    period: Spanned<f64>,
    #[serde(default)]
    symmetric: Option<Spanned<bool>>,
    right_foot: Option<Spanned<String>>,
    left_foot: Option<Spanned<String>>,
    events: Spanned<EventsFile>,
    #[serde(default)]
    dofs: std::collections::BTreeMap<Spanned<String>, Spanned<SeriesFile>>,
    #[serde(default)]
    ground_angles: std::collections::BTreeMap<Spanned<String>, Spanned<SeriesFile>>,
}

impl Cycle {
    /// Reads a cycle from TOML; `origin` names it in errors (every problem found, each with
    /// line and column).
    pub fn from_toml(origin: &str, text: &str) -> Result<(Cycle, CycleSpans), SpecErrors> {
        let errors = |diagnostics| SpecErrors {
            origin: origin.to_string(),
            text: text.to_string(),
            diagnostics,
        };
        let file: CycleFile = toml::from_str(text).map_err(|e| {
            errors(vec![Diagnostic::new(
                e.span().map(Span::from),
                e.message().trim_end().to_string(),
            )])
        })?;
        let mut diags = Vec::new();
        let period = *file.period.get_ref();
        if let Some(problem) = period_problem(period) {
            diags.push(Diagnostic::new(Span::from(file.period.span()), problem));
        }
        let e = file.events.get_ref();
        let events = Events::new(e.left_toe_off, e.left_heel_strike, e.right_toe_off)
            .map_err(|err| {
                diags.push(Diagnostic::new(
                    Span::from(file.events.span()),
                    err.to_string(),
                ));
            })
            .unwrap_or(Events::NORMAL_WALKING);
        let mut series =
            |table: std::collections::BTreeMap<Spanned<String>, Spanned<SeriesFile>>,
             what: &str| {
                let mut entries: Vec<(Span, String, Series)> = table
                    .into_iter()
                    .map(|(k, v)| {
                        let span = Span::from(k.span());
                        let name = k.into_inner();
                        let value_span = Span::from(v.span());
                        let s = v.into_inner();
                        if s.a.len() != s.b.len() {
                            diags.push(
                                Diagnostic::new(
                                    value_span,
                                    format!(
                                        "`{what}.{name}` has {} cosine and {} sine coefficients; \
                                     give both for every harmonic",
                                        s.a.len(),
                                        s.b.len()
                                    ),
                                )
                                .with_hint("write a zero for a missing coefficient"),
                            );
                        }
                        let all = std::iter::once(&s.a0).chain(&s.a).chain(&s.b);
                        if let Some(x) = all
                            .clone()
                            .find(|x| x.is_nan() || x.abs() > MAX_COEFFICIENT)
                        {
                            diags.push(Diagnostic::new(
                                value_span,
                                format!(
                                    "`{what}.{name}` has the coefficient {x:?}; coefficients are \
                                     angles in rad, at most {MAX_COEFFICIENT} in magnitude"
                                ),
                            ));
                        }
                        if s.a.len().max(s.b.len()) > MAX_HARMONICS {
                            diags.push(Diagnostic::new(
                                value_span,
                                format!(
                                    "`{what}.{name}` has {} harmonics; at most {MAX_HARMONICS}",
                                    s.a.len().max(s.b.len())
                                ),
                            ));
                        }
                        (
                            span,
                            name,
                            Series {
                                a0: s.a0,
                                a: s.a,
                                b: s.b,
                            },
                        )
                    })
                    .collect();
                entries.sort_by_key(|(span, _, _)| span.start);
                entries
            };
        let dofs = series(file.dofs, "dofs");
        let ground = series(file.ground_angles, "ground_angles");
        if !diags.is_empty() {
            diags.sort_by_key(|d| d.span.map_or(0, |s| s.start));
            return Err(errors(diags));
        }
        let name = |s: &Option<Spanned<String>>, default: &str| {
            s.as_ref()
                .map_or(default.to_string(), |s| s.get_ref().clone())
        };
        let spans = CycleSpans {
            right_foot: file.right_foot.as_ref().map(|s| Span::from(s.span())),
            left_foot: file.left_foot.as_ref().map(|s| Span::from(s.span())),
            events: Some(Span::from(file.events.span())),
            symmetric: file.symmetric.as_ref().map(|s| Span::from(s.span())),
            dofs: dofs.iter().map(|(s, _, _)| *s).collect(),
            ground_angles: ground.iter().map(|(s, _, _)| *s).collect(),
        };
        let cycle = Cycle {
            period,
            events,
            symmetric: file.symmetric.is_some_and(|s| *s.get_ref()),
            right_foot: name(&file.right_foot, "right_foot"),
            left_foot: name(&file.left_foot, "left_foot"),
            dofs: dofs.into_iter().map(|(_, n, s)| (n, s)).collect(),
            ground_angles: ground.into_iter().map(|(_, n, s)| (n, s)).collect(),
        };
        Ok((cycle, spans))
    }

    /// The cycle as TOML, one line per series, numbers written to read back exactly; `header`
    /// lines become comments at the top.
    pub fn to_toml(&self, header: &str) -> String {
        let mut t = String::new();
        for line in header.lines() {
            t.push_str(if line.is_empty() { "#" } else { "# " });
            t.push_str(line);
            t.push('\n');
        }
        if !header.is_empty() {
            t.push('\n');
        }
        let _ = writeln!(t, "period = {:?}", self.period);
        let _ = writeln!(t, "symmetric = {}", self.symmetric);
        let _ = writeln!(t, "right_foot = {}", toml_string(&self.right_foot));
        let _ = writeln!(t, "left_foot = {}", toml_string(&self.left_foot));
        let e = &self.events;
        let _ = writeln!(
            t,
            "\n[events]\nleft_toe_off = {:?}\nleft_heel_strike = {:?}\nright_toe_off = {:?}",
            e.left_toe_off, e.left_heel_strike, e.right_toe_off
        );
        let table = |t: &mut String, title: &str, entries: &[(String, Series)]| {
            let _ = writeln!(t, "\n[{title}]");
            for (name, s) in entries {
                let list = |v: &[f64]| {
                    v.iter()
                        .map(|x| format!("{x:?}"))
                        .collect::<Vec<_>>()
                        .join(", ")
                };
                let _ = writeln!(
                    t,
                    "{} = {{ a0 = {:?}, a = [{}], b = [{}] }}",
                    toml_key(name),
                    s.a0,
                    list(&s.a),
                    list(&s.b)
                );
            }
        };
        table(&mut t, "dofs", &self.dofs);
        table(&mut t, "ground_angles", &self.ground_angles);
        t
    }

    /// The series of a DOF, if the cycle gives it.
    pub fn dof(&self, name: &str) -> Option<&Series> {
        self.dofs.iter().find(|(n, _)| n == name).map(|(_, s)| s)
    }

    /// The ground-angle series of a foot, if the cycle gives it.
    pub fn ground_angle(&self, foot: &str) -> Option<&Series> {
        self.ground_angles
            .iter()
            .find(|(n, _)| n == foot)
            .map(|(_, s)| s)
    }

    /// The number of coefficients the cycle is described by (period and events excluded).
    pub fn coefficient_count(&self) -> usize {
        self.dofs
            .iter()
            .chain(&self.ground_angles)
            .map(|(_, s)| 1 + 2 * s.order())
            .sum()
    }
}

/// A TOML basic string.
fn toml_string(s: &str) -> String {
    let mut out = String::with_capacity(s.len() + 2);
    out.push('"');
    for c in s.chars() {
        match c {
            '"' => out.push_str("\\\""),
            '\\' => out.push_str("\\\\"),
            c if c.is_control() => out.push_str(&format!("\\u{:04X}", c as u32)),
            c => out.push(c),
        }
    }
    out.push('"');
    out
}

/// A TOML key: bare if it can be, else quoted.
fn toml_key(s: &str) -> String {
    let bare = !s.is_empty()
        && s.chars()
            .all(|c| c.is_ascii_alphanumeric() || c == '_' || c == '-');
    if bare { s.to_string() } else { toml_string(s) }
}

#[cfg(test)]
mod tests {
    use super::*;

    const TEXT: &str = r#"period = 1.1
symmetric = true

[events]
left_toe_off = 0.12
left_heel_strike = 0.5
right_toe_off = 0.62

[dofs]
right_hip_x = { a0 = 0.2, a = [0.3, 0.0], b = [-0.1, 0.02] }
lumbosacral_x = { a0 = 0.0 }

[ground_angles]
right_foot = { a0 = 0.0, a = [0.1, 0.0], b = [0.2, 0.0] }
"#;

    #[test]
    fn reads_and_writes_back_exactly() {
        let (c, spans) = Cycle::from_toml("c.toml", TEXT).unwrap();
        assert_eq!(c.period, 1.1);
        assert!(c.symmetric);
        assert_eq!(c.right_foot, "right_foot");
        assert_eq!(c.dofs[0].0, "right_hip_x");
        assert_eq!(c.dofs[1].1, Series::constant(0.0, 0));
        assert_eq!(c.dof("right_hip_x").unwrap().b, vec![-0.1, 0.02]);
        assert_eq!(spans.dofs.len(), 2);
        assert_eq!(&TEXT[spans.dofs[0].start..spans.dofs[0].end], "right_hip_x");
        let text = c.to_toml("a header\n\nsecond line");
        assert!(text.starts_with("# a header\n#\n# second line\n\nperiod = 1.1\n"));
        let (back, _) = Cycle::from_toml("back.toml", &text).unwrap();
        assert_eq!(back, c);
        assert_eq!(c.coefficient_count(), 5 + 1 + 5);
    }

    fn errors(text: &str) -> Vec<String> {
        Cycle::from_toml("c.toml", text)
            .unwrap_err()
            .summary_lines()
    }

    #[test]
    fn problems_are_reported_where_they_are() {
        let bad = TEXT.replace("period = 1.1", "period = -1.0");
        assert_eq!(
            errors(&bad),
            ["c.toml:1:10: the period must be from 0.1 to 100 seconds, not -1.0"]
        );
        let bad = TEXT.replace("left_heel_strike = 0.5", "left_heel_strike = 0.7");
        let e = errors(&bad);
        assert_eq!(e.len(), 1);
        assert!(
            e[0].starts_with("c.toml:4:1: gait events must satisfy"),
            "{e:?}"
        );
        let bad = TEXT.replace("b = [-0.1, 0.02]", "b = [-0.1]");
        assert_eq!(
            errors(&bad),
            [
                "c.toml:10:15: `dofs.right_hip_x` has 2 cosine and 1 sine coefficients; give both for every harmonic"
            ]
        );
        let bad = TEXT.replace("symmetric = true", "symetric = true");
        let e = errors(&bad);
        assert!(
            e[0].starts_with("c.toml:2:1: unknown field `symetric`"),
            "{e:?}"
        );
        let bad = TEXT.replace("a0 = 0.2", "a0 = \"x\"");
        let e = errors(&bad);
        assert!(e[0].starts_with("c.toml:10:"), "{e:?}");
        let bad = TEXT.replace("[events]", "[event]");
        assert!(!errors(&bad).is_empty());
    }
}
