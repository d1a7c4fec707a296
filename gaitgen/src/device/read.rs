//! The device file's reader: toml's spanned document walked by hand, so that one pass reports
//! every unknown or missing key, mistyped or out-of-range value and unknown name, each with
//! its place (the spec's reader does the same). Nothing here panics, whatever the text.
//!
//! The top level holds `name`, `ground_frame` (checked against the model's), `[[attachment]]`,
//! `[[joint_element]]`, `[[body]]` and `[[spring]]`. Bodies are read first, against the model; the
//! model with the bodies is then what joint elements and springs name their DOFs and segments in.

use toml::de::{DeTable, DeValue};

use super::bodies::{DeviceBody, Pose, append, carry_point, zero_pose};
use super::{
    Attachment, Device, Engagement, JointElement, JointElements, PointSpring, RigidPart, located,
};
use crate::SpecErrors;
use crate::diagnostics::{Diagnostic, Span, closest};
use crate::model::{GroundFrame, InertiaFault, Model, SegmentId, inertia_fault};
use crate::toml_values::{LocatedValues, Table, Value, span_of};
use crate::track::joint_dofs;

/// The largest magnitudes accepted.
const MASS_MAX: f64 = 1e3;
const COM_MAX: f64 = 10.0;
const INERTIA_MAX: f64 = 1e3;
const STIFFNESS_MAX: f64 = 1e7;
const DAMPING_MAX: f64 = 1e5;
const COORDINATE_MAX: f64 = 1e3;
const TRANSITION_MAX: f64 = 10.0;
const DEFAULT_TRANSITION: f64 = 0.02;

const TOP: &[&str] = &[
    "name",
    "ground_frame",
    "attachment",
    "joint_element",
    "body",
    "spring",
];
const ATTACHMENT: &[&str] = &["name", "segment", "mass", "com", "inertia"];
const BODY: &[&str] = &[
    "name", "dof", "parent", "beside", "joint", "axis", "mass", "com", "inertia",
];
const SPRING: &[&str] = &["name", "between", "point", "stiffness", "damping"];
/// The shortest axis accepted before it is made a unit vector.
const AXIS_MIN: f64 = 1e-6;
const ELEMENT: &[&str] = &[
    "name",
    "dof",
    "stiffness",
    "damping",
    "rest",
    "engage_above",
    "engage_below",
    "transition",
];

/// Reads a device file for `model`.
pub(super) fn parse(origin: &str, text: &str, model: &Model) -> Result<Device, SpecErrors> {
    let (doc, errors) = DeTable::parse_recoverable(text);
    if let Some(first) = errors.first() {
        let d = Diagnostic::new(
            first.span().map(Span::from),
            format!("invalid TOML: {}", first.message().trim_end()),
        )
        .with_hint(
            "a device file is a `name`, a `ground_frame` (`gaitgen` unless said), \
             `[[attachment]]` tables (segment, mass, com, inertia), \
             `[[joint_element]]` tables (dof, stiffness, damping, rest or engage_above / \
             engage_below), `[[body]]` tables (name, parent, beside, joint, axis, mass, com, \
             inertia) and `[[spring]]` tables (between, point, stiffness, damping)",
        );
        return Err(located(origin, text, vec![d]));
    }
    let mut r = Reader {
        model,
        diagnostics: Vec::new(),
    };
    let doc = doc.get_ref();
    let top = Cx {
        table: doc,
        span: Span::new(0, 0),
        what: "the device file".to_string(),
    };
    r.unknown_keys(&top, TOP);
    let name = match doc.get("name") {
        Some(v) => r.string_value(v, "name").unwrap_or_default(),
        None => origin.to_string(),
    };
    r.ground_frame(doc.get("ground_frame"));
    // The bodies, against the model; then the model with them.
    let pose = zero_pose(model);
    let mut bodies: Vec<DeviceBody> = Vec::new();
    for cx in tables_of(&mut r, doc, "body") {
        if let Some(b) = r.body(&cx, &bodies, pose.as_deref()) {
            bodies.push(b);
        }
    }
    let mut attachments = Vec::new();
    for cx in tables_of(&mut r, doc, "attachment") {
        if let Some(a) = r.attachment(&cx) {
            attachments.push(a);
        }
    }
    let (with_bodies, with_pose) = match &pose {
        Some(pose) if !bodies.is_empty() && r.diagnostics.is_empty() => {
            let m = append(model, pose, &bodies);
            let p = zero_pose(&m);
            (Some(m), p)
        }
        _ => (None, None),
    };
    let mut r = Reader {
        model: with_bodies.as_ref().unwrap_or(model),
        diagnostics: r.diagnostics,
    };
    let mut elements = Vec::new();
    for cx in tables_of(&mut r, doc, "joint_element") {
        if let Some(e) = r.element(&cx) {
            elements.push(e);
        }
    }
    let mut springs = Vec::new();
    for (k, cx) in tables_of(&mut r, doc, "spring").into_iter().enumerate() {
        let pose = with_pose.as_deref().or(pose.as_deref());
        if let Some(s) = r.spring(&cx, k, pose) {
            springs.push(s);
        }
    }
    if r.diagnostics.is_empty()
        && attachments.is_empty()
        && elements.is_empty()
        && bodies.is_empty()
    {
        r.diagnostics.push(
            Diagnostic::new(
                None,
                "the device has no `[[attachment]]`, no `[[joint_element]]` and no `[[body]]`",
            )
            .with_hint(
                "[[attachment]]\nsegment = \"right_shank\"\nmass = 0.5\ncom = [0.0, 0.0, \
                     -0.2]\ninertia = [0.006, 0.006, 0.0015]\n\n[[joint_element]]\ndof = \
                     \"right_knee_x\"\nstiffness = 40.0\ndamping = 0.5",
            ),
        );
    }
    if !r.diagnostics.is_empty() {
        return Err(located(origin, text, r.diagnostics));
    }
    Ok(Device {
        name,
        attachments,
        elements: JointElements::new(elements),
        bodies,
        springs,
        pose: pose.unwrap_or_default(),
        first_body_dof: model.dofs.len(),
    })
}

/// The tables of the document's array of tables `key` (none without it; a mistyped one
/// reported), each with its place and its name in messages ("`[[body]]` 2").
fn tables_of<'t, 'i>(r: &mut Reader<'_>, doc: &'t Table<'i>, key: &str) -> Vec<Cx<'t, 'i>> {
    let Some(v) = doc.get(key) else {
        return Vec::new();
    };
    r.tables(v, key)
        .into_iter()
        .enumerate()
        .map(|(k, (table, span))| Cx {
            table,
            span,
            what: format!("`[[{key}]]` {}", k + 1),
        })
        .collect()
}

/// One table being read.
struct Cx<'t, 'i> {
    table: &'t Table<'i>,
    /// Where errors about the whole table point.
    span: Span,
    /// What it is, for messages.
    what: String,
}

struct Reader<'m> {
    model: &'m Model,
    diagnostics: Vec<Diagnostic>,
}

impl LocatedValues for Reader<'_> {
    fn diagnostics(&mut self) -> &mut Vec<Diagnostic> {
        &mut self.diagnostics
    }
}

impl Reader<'_> {
    fn report(&mut self, span: Span, message: impl Into<String>, hint: Option<String>) {
        match hint {
            Some(h) => self.error_hint(span, message, h),
            None => self.error(span, message),
        }
    }

    /// `ground_frame`: the frame convention the file's numbers are written in (its segments'
    /// frames at the zero pose are the ground's), `gaitgen` unless it says otherwise, which
    /// must be the model's: a com, axis or point written with Z up means something else on a
    /// model whose segments have Y up.
    fn ground_frame(&mut self, v: Option<&Value<'_>>) {
        let (frame, span, said) = match v {
            None => (GroundFrame::Gaitgen, Span::new(0, 0), false),
            Some(v) => {
                let Some(name) = self.string_value(v, "ground_frame") else {
                    return;
                };
                match GroundFrame::parse(&name) {
                    Some(frame) => (frame, span_of(v), true),
                    None => {
                        self.error_hint(
                            span_of(v),
                            format!("unknown `ground_frame` \"{name}\""),
                            GroundFrame::HINT,
                        );
                        return;
                    }
                }
            }
        };
        let model = self.model.ground_frame;
        if frame == model {
            return;
        }
        let whose = if said {
            format!("the `{}` ground frame's", frame.name())
        } else {
            format!(
                "the `{}` ground frame's (the default: the file has no `ground_frame`)",
                frame.name()
            )
        };
        self.error_hint(
            span,
            format!(
                "the device's numbers are in {whose} segment frames, and model `{}` has the \
                 `{}` ground frame: its coms, axes and points would point the wrong way",
                self.model.name,
                model.name()
            ),
            format!(
                "write the device's numbers in the model's segment frames and say so with \
                 `ground_frame = \"{}\"`; {}",
                model.name(),
                GroundFrame::HINT
            ),
        );
    }

    fn unknown_keys(&mut self, cx: &Cx<'_, '_>, known: &[&str]) {
        self.unknown_keys_of(cx.table, known, &cx.what);
    }

    fn missing(&mut self, cx: &Cx<'_, '_>, key: &str, hint: &str) {
        self.error_hint(cx.span, format!("{} has no `{key}`", cx.what), hint);
    }

    /// A number within `[min, max]` (`min` excluded when `open`), with its span.
    fn number_in(
        &mut self,
        v: &Value<'_>,
        key: &str,
        (min, open, max): (f64, bool, f64),
        unit: &str,
    ) -> Option<f64> {
        let x = self.number_value(v, key)?;
        let above = if open { x > min } else { x >= min };
        if above && x <= max {
            return Some(x);
        }
        let range = if open {
            format!("above {min} and at most {max:e} {unit}")
        } else {
            format!("from {min} to {max:e} {unit}")
        };
        self.report(
            span_of(v),
            format!("`{key}` = {x} is out of range: it must be {range}"),
            None,
        );
        None
    }

    /// `inertia`: principal moments `[Ixx, Iyy, Izz]` or the full symmetric tensor.
    fn inertia(&mut self, v: &Value<'_>) -> Option<[[f64; 3]; 3]> {
        let DeValue::Array(items) = v.get_ref() else {
            self.wrong_type(v, "inertia", "an array");
            return None;
        };
        let rows_are_arrays = items
            .iter()
            .any(|i| matches!(i.get_ref(), DeValue::Array(_)));
        let m = if !rows_are_arrays {
            let [a, b, c] = self.vec3_value(v, "inertia")?;
            [[a, 0.0, 0.0], [0.0, b, 0.0], [0.0, 0.0, c]]
        } else {
            if items.len() != 3 {
                self.report(
                    span_of(v),
                    format!(
                        "a full `inertia` matrix must have 3 rows, found {}",
                        items.len()
                    ),
                    Some(
                        "write [[Ixx, Ixy, Ixz], [Ixy, Iyy, Iyz], [Ixz, Iyz, Izz]] or \
                         principal moments [Ixx, Iyy, Izz]"
                            .to_string(),
                    ),
                );
                return None;
            }
            let mut rows = [[0.0; 3]; 3];
            let mut ok = true;
            for (row, item) in rows.iter_mut().zip(items.iter()) {
                match self.vec3_value(item, "inertia") {
                    Some(r) => *row = r,
                    None => ok = false,
                }
            }
            if !ok {
                return None;
            }
            rows
        };
        let span = span_of(v);
        if let Some(x) = m.iter().flatten().find(|x| x.abs() > INERTIA_MAX) {
            self.report(
                span,
                format!(
                    "an `inertia` entry of {x} kg m^2 is out of range (at most {INERTIA_MAX:e})"
                ),
                None,
            );
            return None;
        }
        match inertia_fault(&m, true) {
            // Worded with the lower entry first, as read.
            Some(InertiaFault::Asymmetric { i, j }) => self.report(
                span,
                format!(
                    "the `inertia` is not symmetric: I[{j}][{i}] = {} but I[{i}][{j}] = {}",
                    m[j][i], m[i][j]
                ),
                Some("an inertia tensor is symmetric: I[i][j] = I[j][i]".to_string()),
            ),
            Some(InertiaFault::NotPositiveDefinite { moments }) => self.report(
                span,
                format!("the `inertia` is not positive definite (principal moments {moments:?})"),
                Some("every principal moment of inertia must be positive, in kg m^2".to_string()),
            ),
            Some(InertiaFault::Triangle { moments: [a, b, c] }) => self.report(
                span,
                format!(
                    "the `inertia` breaks the triangle inequality: principal moment {c} exceeds \
                     {a} + {b}"
                ),
                Some(
                    "no rigid body has one principal moment larger than the sum of the other two"
                        .to_string(),
                ),
            ),
            None => return Some(m),
        }
        None
    }

    /// A segment of the model named by the string `v` (`key`).
    fn segment(&mut self, v: &Value<'_>, key: &str) -> Option<SegmentId> {
        let name = self.string_value(v, key)?;
        let found = self.model.segment_id(&name);
        if found.is_none() {
            let names = self.model.segments.iter().map(|s| s.name.as_str());
            let hint = match closest(&name, names) {
                Some(c) => format!("did you mean `{c}`?"),
                None => format!(
                    "the model's segments are: {}",
                    self.model
                        .segments
                        .iter()
                        .map(|s| s.name.as_str())
                        .collect::<Vec<_>>()
                        .join(", ")
                ),
            };
            self.report(
                span_of(v),
                format!("the model has no segment `{name}`"),
                Some(hint),
            );
        }
        found
    }

    /// A point within [`COM_MAX`] of a frame's origin.
    fn point(&mut self, v: &Value<'_>, key: &str) -> Option<[f64; 3]> {
        let c = self.vec3_value(v, key)?;
        if c.iter().all(|x| x.abs() <= COM_MAX) {
            Some(c)
        } else {
            self.report(
                span_of(v),
                format!("`{key}` {c:?} is out of range: each coordinate within {COM_MAX} m"),
                None,
            );
            None
        }
    }

    /// `mass`, `com` and `inertia` of a rigid part (`frame` names the frame they are in).
    fn rigid_part(&mut self, cx: &Cx<'_, '_>, frame: &str) -> Option<RigidPart> {
        let t = cx.table;
        let mass = match t.get("mass") {
            Some(v) => self.number_in(v, "mass", (0.0, true, MASS_MAX), "kg"),
            None => {
                self.missing(cx, "mass", "the part's mass in kg: `mass = 0.5`");
                None
            }
        };
        let com = match t.get("com") {
            Some(v) => self.point(v, "com"),
            None => {
                self.missing(
                    cx,
                    "com",
                    &format!("the part's centre of mass in {frame}, m: `com = [0.0, 0.0, -0.2]`"),
                );
                None
            }
        };
        let inertia = match t.get("inertia") {
            Some(v) => self.inertia(v),
            None => {
                self.missing(
                    cx,
                    "inertia",
                    &format!(
                        "the part's inertia about its centre of mass along the axes of {frame}, \
                         kg m^2: principal moments `inertia = [0.006, 0.006, 0.0015]` or the \
                         full tensor"
                    ),
                );
                None
            }
        };
        Some(RigidPart {
            mass: mass?,
            com: com?,
            inertia: inertia?,
        })
    }

    fn attachment(&mut self, cx: &Cx<'_, '_>) -> Option<Attachment> {
        self.unknown_keys(cx, ATTACHMENT);
        let t = cx.table;
        if let Some(v) = t.get("name") {
            self.string_value(v, "name");
        }
        let segment = match t.get("segment") {
            Some(v) => self.segment(v, "segment"),
            None => {
                self.missing(
                    cx,
                    "segment",
                    "the segment the part is fixed to: `segment = \"right_shank\"`",
                );
                None
            }
        };
        let part = self.rigid_part(cx, "the segment frame");
        Some(Attachment {
            segment: segment?,
            part: part?,
        })
    }

    /// A `[[body]]`: `earlier` the bodies read before it, `pose` the model's zero pose
    /// (`None`: the model has no floating phase).
    fn body(
        &mut self,
        cx: &Cx<'_, '_>,
        earlier: &[DeviceBody],
        pose: Option<&[Pose]>,
    ) -> Option<DeviceBody> {
        self.unknown_keys(cx, BODY);
        let t = cx.table;
        let taken = |r: &Self, name: &str| {
            r.model.segment_id(name).is_some() || earlier.iter().any(|b| b.name == name)
        };
        let name = match t.get("name") {
            Some(v) => self.string_value(v, "name").and_then(|name| {
                if name.is_empty() {
                    self.report(span_of(v), "a body's `name` is empty", None);
                    None
                } else if taken(self, &name) {
                    self.report(
                        span_of(v),
                        format!("a segment or an earlier body is already named `{name}`"),
                        Some("give each body a name of its own".to_string()),
                    );
                    None
                } else {
                    Some(name)
                }
            }),
            None => {
                self.missing(cx, "name", "the body's name: `name = \"right_kafo_lower\"`");
                None
            }
        };
        let dof = match (t.get("dof"), &name) {
            (Some(v), _) => self.string_value(v, "dof").map(|d| (d, Some(span_of(v)))),
            (None, Some(name)) => Some((format!("{name}_angle"), None)),
            (None, None) => None,
        };
        let dof = dof.and_then(|(d, span)| {
            let clash = self.model.dof_id(&d).is_some() || earlier.iter().any(|b| b.dof == d);
            if clash || d.is_empty() {
                self.report(
                    span.unwrap_or(cx.span),
                    format!("the body's DOF `{d}` is empty or already a DOF's name"),
                    Some("name it with `dof = \"...\"`".to_string()),
                );
                None
            } else {
                Some(d)
            }
        });
        let parent = match t.get("parent") {
            Some(v) => match self.string_value(v, "parent") {
                Some(p) => match earlier.iter().position(|b| b.name == p) {
                    Some(i) => Some(self.model.segments.len() + i),
                    None => self.segment(v, "parent"),
                },
                None => None,
            },
            None => {
                self.missing(
                    cx,
                    "parent",
                    "what the body hangs from, a segment or an earlier body: `parent = \
                     \"right_foot\"`",
                );
                None
            }
        };
        let beside = match t.get("beside") {
            Some(v) => self.segment(v, "beside"),
            None => {
                self.missing(
                    cx,
                    "beside",
                    "the segment the body runs along, whose frame (at the zero pose) its \
                     numbers are in: `beside = \"right_shank\"`",
                );
                None
            }
        };
        let joint = match t.get("joint") {
            Some(v) => self.point(v, "joint"),
            None => {
                self.missing(
                    cx,
                    "joint",
                    "the revolute joint's centre in the `beside` segment's frame, m: `joint = \
                     [0.0, 0.0, -0.43]`",
                );
                None
            }
        };
        let axis = match t.get("axis") {
            Some(v) => self.vec3_value(v, "axis").and_then(|a| {
                let norm = (a[0] * a[0] + a[1] * a[1] + a[2] * a[2]).sqrt();
                if (AXIS_MIN..=COORDINATE_MAX).contains(&norm) {
                    Some(a.map(|x| x / norm))
                } else {
                    self.report(
                        span_of(v),
                        format!("`axis` {a:?} has no direction (or is absurdly long)"),
                        Some("the joint's axis in the `beside` segment's frame: `axis = [1.0, 0.0, 0.0]`".to_string()),
                    );
                    None
                }
            }),
            None => {
                self.missing(
                    cx,
                    "axis",
                    "the revolute joint's axis in the `beside` segment's frame: `axis = [1.0, \
                     0.0, 0.0]`",
                );
                None
            }
        };
        let part = self.rigid_part(cx, "the `beside` segment's frame");
        if pose.is_none() {
            self.report(
                cx.span,
                "a device's bodies need the model's floating phase (the zero pose that places \
                 them, and the forward dynamics that moves them)",
                None,
            );
            return None;
        }
        Some(DeviceBody {
            name: name?,
            dof: dof?,
            parent: parent?,
            beside: beside?,
            joint: joint?,
            axis: axis?,
            part: part?,
        })
    }

    /// A `[[spring]]` (`k` its index): its second point is the first carried to the second
    /// segment at the zero pose `pose` (the model's with the bodies).
    fn spring(&mut self, cx: &Cx<'_, '_>, k: usize, pose: Option<&[Pose]>) -> Option<PointSpring> {
        self.unknown_keys(cx, SPRING);
        let t = cx.table;
        let name = match t.get("name") {
            Some(v) => self.string_value(v, "name"),
            None => Some(format!("spring_{}", k + 1)),
        };
        let between = match t.get("between") {
            Some(v) => match v.get_ref() {
                DeValue::Array(items) if items.len() == 2 => {
                    let a = self.segment(&items[0], "between");
                    let b = self.segment(&items[1], "between");
                    match (a, b) {
                        (Some(a), Some(b)) if a == b => {
                            self.report(span_of(v), "a spring joins two different segments", None);
                            None
                        }
                        (Some(a), Some(b)) => Some([a, b]),
                        _ => None,
                    }
                }
                _ => {
                    self.report(
                        span_of(v),
                        "`between` must be two segment names",
                        Some("`between = [\"right_shank\", \"right_kafo_lower\"]`".to_string()),
                    );
                    None
                }
            },
            None => {
                self.missing(
                    cx,
                    "between",
                    "the two segments (or bodies) it joins: `between = [\"right_shank\", \
                     \"right_kafo_lower\"]`",
                );
                None
            }
        };
        let point = match t.get("point") {
            Some(v) => self.point(v, "point"),
            None => {
                self.missing(
                    cx,
                    "point",
                    "where it joins the first segment, in its frame at the zero pose, m: \
                     `point = [0.0, 0.0, -0.05]`",
                );
                None
            }
        };
        let stiffness = match t.get("stiffness") {
            Some(v) => self.number_in(v, "stiffness", (0.0, true, STIFFNESS_MAX), "N/m"),
            None => {
                self.missing(cx, "stiffness", "its stiffness, N/m: `stiffness = 2e4`");
                None
            }
        };
        let damping = match t.get("damping") {
            Some(v) => self.number_in(v, "damping", (0.0, false, DAMPING_MAX), "N s/m"),
            None => Some(0.0),
        };
        let Some(pose) = pose else {
            self.report(
                cx.span,
                "a device's springs need the model's floating phase (the zero pose that places \
                 their points, and the forward dynamics they act in)",
                None,
            );
            return None;
        };
        let (between, point) = (between?, point?);
        Some(PointSpring {
            name: name?,
            between,
            points: [point, carry_point(pose, between[0], between[1], point)],
            stiffness: stiffness?,
            damping: damping?,
        })
    }

    fn element(&mut self, cx: &Cx<'_, '_>) -> Option<JointElement> {
        self.unknown_keys(cx, ELEMENT);
        let t = cx.table;
        if let Some(v) = t.get("name") {
            self.string_value(v, "name");
        }
        let joints = joint_dofs(self.model);
        let dof = match t.get("dof") {
            Some(v) => self.string_value(v, "dof").and_then(|name| {
                let found = self.model.dof_id(&name);
                match found {
                    Some(d) if joints.contains(&d) => Some(d),
                    _ => {
                        let names: Vec<&str> = joints
                            .iter()
                            .map(|&d| self.model.dofs[d].name.as_str())
                            .collect();
                        let message = match found {
                            Some(_) => format!(
                                "`{name}` is not a joint DOF: an element acts between a segment \
                                 and its parent (not on the floating base or the rollover)"
                            ),
                            None => format!("the model has no DOF `{name}`"),
                        };
                        let hint = match closest(&name, names.iter().copied()) {
                            Some(c) if found.is_none() => format!("did you mean `{c}`?"),
                            _ => format!("the model's joint DOFs are: {}", names.join(", ")),
                        };
                        self.report(span_of(v), message, Some(hint));
                        None
                    }
                }
            }),
            None => {
                self.missing(cx, "dof", "the DOF it acts on: `dof = \"right_knee_x\"`");
                None
            }
        };
        let unit = |rate: bool| -> &'static str {
            let translational = dof.is_some_and(|d| self.model.is_translational(d));
            match (translational, rate) {
                (true, false) => "N/m",
                (true, true) => "N s/m",
                (false, false) => "N m/rad",
                (false, true) => "N m s/rad",
            }
        };
        let (stiffness_unit, damping_unit) = (unit(false), unit(true));
        let stiffness = match t.get("stiffness") {
            Some(v) => self.number_in(v, "stiffness", (0.0, false, STIFFNESS_MAX), stiffness_unit),
            None => {
                self.missing(
                    cx,
                    "stiffness",
                    "the spring's stiffness, N m/rad (N/m on a translational DOF; 0 for a \
                     damper alone): `stiffness = 40.0`",
                );
                None
            }
        };
        let damping = match t.get("damping") {
            Some(v) => self.number_in(v, "damping", (0.0, false, DAMPING_MAX), damping_unit),
            None => Some(0.0),
        };
        let coordinate = |r: &mut Self, key: &str| -> Option<Option<f64>> {
            match t.get(key) {
                Some(v) => r
                    .number_in(v, key, (-COORDINATE_MAX, false, COORDINATE_MAX), "rad or m")
                    .map(Some),
                None => Some(None),
            }
        };
        let rest = coordinate(self, "rest");
        let above = coordinate(self, "engage_above");
        let below = coordinate(self, "engage_below");
        let transition = match t.get("transition") {
            Some(v) => self
                .number_in(v, "transition", (0.0, true, TRANSITION_MAX), "rad or m")
                .map(Some),
            None => Some(None),
        };
        let (rest, above, below, transition) = (rest?, above?, below?, transition?);
        let one_sided = above.is_some() || below.is_some();
        if one_sided && let Some(v) = t.get("rest") {
            self.report(
                span_of(v),
                "`rest` beside `engage_above` / `engage_below`: a one-sided element's spring is \
                 zero at its threshold",
                Some("give `rest` for an element acting everywhere, or the thresholds".to_string()),
            );
            return None;
        }
        if !one_sided && let Some(v) = t.get("transition") {
            self.report(
                span_of(v),
                "`transition` belongs to a one-sided element (with `engage_above` or \
                 `engage_below`)",
                None,
            );
            return None;
        }
        if let (Some(a), Some(b)) = (above, below)
            && b >= a
            && let Some(v) = t.get("engage_below")
        {
            self.report(
                span_of(v),
                format!(
                    "`engage_below` = {b} is not below `engage_above` = {a}: the element acts \
                     outside [engage_below, engage_above]"
                ),
                None,
            );
            return None;
        }
        let (stiffness, damping) = (stiffness?, damping?);
        if stiffness == 0.0 && damping == 0.0 {
            self.report(
                cx.span,
                format!(
                    "{} has neither stiffness nor damping: it does nothing",
                    cx.what
                ),
                None,
            );
            return None;
        }
        let engagement = if one_sided {
            Engagement::Beyond {
                below,
                above,
                transition: transition.unwrap_or(DEFAULT_TRANSITION),
            }
        } else {
            Engagement::Always {
                rest: rest.unwrap_or(0.0),
            }
        };
        Some(JointElement {
            dof: dof?,
            stiffness,
            damping,
            engagement,
        })
    }
}
