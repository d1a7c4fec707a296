//! Reading a [`Spec`] from TOML text, reporting every problem with its place.
//!
//! The text is parsed into toml's spanned document tree and then walked by hand rather than
//! through serde, so that one pass reports every unknown key, missing key and mistyped value
//! (serde stops at the first). Where a value is wrong, a harmless placeholder takes its place so
//! that validation can go on without repeating the same problem in other words.

use ::toml::de::{DeTable, DeValue};

use super::*;
use crate::diagnostics::{Diagnostic, Span};
use crate::toml_values::{LocatedValues, Table, Value, span_of, type_name};

/// Reads a spec from TOML text. Returns the spec (absent only when the text is not TOML at all)
/// and every problem found while reading it. Validation problems are found later, by
/// [`crate::model::Model::from_spec`].
pub fn from_toml(text: &str) -> (Option<Spec>, Vec<Diagnostic>) {
    let (doc, errors) = DeTable::parse_recoverable(text);
    if let Some(first) = errors.first() {
        // Later syntax errors are mostly echoes of the first one (even duplicate keys: the keys
        // of a table opened twice are duplicates too).
        let d = duplicate_key(text, first).unwrap_or_else(|| {
            Diagnostic::new(
                first.span().map(Span::from),
                format!("invalid TOML: {}", first.message()),
            )
            .with_hint("fix this syntax error first; the spec is checked once it parses")
        });
        return (None, vec![d]);
    }
    let mut reader = Reader::default();
    let doc_span = Span::new(0, 0);
    let mut spec = reader.spec(doc.get_ref(), doc_span);
    spec.incomplete = !reader.diagnostics.is_empty();
    (Some(spec), reader.diagnostics)
}

fn is_duplicate_key(e: &::toml::de::Error) -> bool {
    e.message().starts_with("duplicate key")
}

/// A duplicate-key error named: the key, at its second occurrence, with a note at the first.
fn duplicate_key(text: &str, e: &::toml::de::Error) -> Option<Diagnostic> {
    if !is_duplicate_key(e) {
        return None;
    }
    let range = e.span().filter(|r| {
        r.start < r.end && text.is_char_boundary(r.start) && text.is_char_boundary(r.end)
    })?;
    let span = Span::from(range.clone());
    let written = &text[range.clone()];
    let first = first_occurrence(text, range);
    let name = match &first {
        Some((name, _)) => name.clone(),
        None => written.to_string(),
    };
    let shown = if name
        .chars()
        .all(|c| c.is_ascii_alphanumeric() || c == '_' || c == '-')
    {
        format!("`{name}`")
    } else {
        format!("`{name:?}`")
    };
    let d = Diagnostic::new(span, format!("invalid TOML: duplicate key {shown}")).with_hint(
        "a key appears once in its table, and a table is opened once: keep one of the two (each \
         segment, foot or phase has its own `[[segment]]`, `[[rollover.foot]]` or `[[phase]]`)",
    );
    Some(match first {
        Some((_, at)) => d.with_note(at, "first used here"),
        None => d,
    })
}

/// The name and place of the first occurrence of the duplicated key at `dup`: the text is parsed
/// again with the duplicate renamed to a key of the same length, so that it lands, without
/// error, in the table the duplicate belongs to; that table's key of the same name is the first
/// occurrence.
fn first_occurrence(text: &str, dup: std::ops::Range<usize>) -> Option<(String, Span)> {
    for fill in ['_', '-'] {
        let stand_in: String = std::iter::repeat_n(fill, dup.end - dup.start).collect();
        let renamed = format!("{}{stand_in}{}", &text[..dup.start], &text[dup.end..]);
        let (doc, _) = DeTable::parse_recoverable(&renamed);
        let Some(table) = table_with_key(doc.get_ref(), &stand_in, &dup) else {
            continue;
        };
        let original = parse_key(&text[dup.clone()])?;
        return table
            .iter()
            .find(|(k, _)| k.get_ref().as_ref() == original && k.span().start < dup.start)
            .map(|(k, _)| (original.clone(), span_of(k)));
    }
    None
}

/// The table (at any depth) that has the key `name` at `at`.
fn table_with_key<'t, 'i>(
    doc: &'t Table<'i>,
    name: &str,
    at: &std::ops::Range<usize>,
) -> Option<&'t Table<'i>> {
    let mut stack = vec![doc];
    while let Some(t) = stack.pop() {
        for (k, v) in t.iter() {
            if k.span() == *at && k.get_ref().as_ref() == name {
                return Some(t);
            }
            let mut values = vec![v];
            while let Some(v) = values.pop() {
                match v.get_ref() {
                    DeValue::Table(t) => stack.push(t),
                    DeValue::Array(items) => values.extend(items.iter()),
                    _ => {}
                }
            }
        }
    }
    None
}

/// A key as written: bare, or a literal or basic string without escapes.
fn parse_key(written: &str) -> Option<String> {
    let quoted = |q: char| {
        written
            .strip_prefix(q)
            .and_then(|s| s.strip_suffix(q))
            .filter(|s| !s.contains('\\'))
    };
    match quoted('"').or_else(|| quoted('\'')) {
        Some(inner) => Some(inner.to_string()),
        None if written.starts_with(['"', '\'']) => None,
        None => Some(written.to_string()),
    }
}

#[derive(Default)]
struct Reader {
    diagnostics: Vec<Diagnostic>,
    /// Counter for the names of placeholders standing in for missing names.
    placeholders: usize,
}

/// One table being read: which keys it has, which were asked for.
struct TableCx<'t, 'i> {
    table: &'t Table<'i>,
    /// The span errors about the whole table point at (its header, or its opening brace).
    span: Span,
    /// What the table is, for messages: "segment `thigh`", "the document".
    what: String,
    known: &'static [&'static str],
}

impl<'t, 'i> TableCx<'t, 'i> {
    fn get(&self, key: &str) -> Option<&'t Value<'i>> {
        debug_assert!(self.known.contains(&key), "key {key} not declared known");
        self.table.get(key)
    }
}

impl LocatedValues for Reader {
    fn diagnostics(&mut self) -> &mut Vec<Diagnostic> {
        &mut self.diagnostics
    }
}

impl Reader {
    /// A placeholder for a missing or mistyped name (see [`crate::spec::is_placeholder`]).
    fn placeholder_name(&mut self, key: &str) -> String {
        self.placeholders += 1;
        let what = if key == "name" { "unnamed" } else { key };
        format!("<{what} #{}>", self.placeholders)
    }

    /// An optional string key: absent is `None`; present but mistyped is reported and becomes a
    /// placeholder, so that it is not also taken as absent.
    fn opt_string_or_placeholder(
        &mut self,
        cx: &TableCx<'_, '_>,
        key: &str,
    ) -> Option<Spanned<String>> {
        match (cx.get(key), self.opt_string(cx, key)) {
            (Some(v), None) => Some(Spanned::new(self.placeholder_name(key), span_of(v))),
            (_, s) => s,
        }
    }

    /// Reports every key of the table that is not among the known ones.
    fn unknown_keys(&mut self, cx: &TableCx<'_, '_>) {
        self.unknown_keys_of(cx.table, cx.known, &cx.what);
    }

    fn missing(&mut self, cx: &TableCx<'_, '_>, key: &str, hint: &str) {
        self.error_hint(
            cx.span,
            format!("{} has no `{key}`", cx.what),
            hint.to_string(),
        );
    }

    fn opt_string(&mut self, cx: &TableCx<'_, '_>, key: &str) -> Option<Spanned<String>> {
        let v = cx.get(key)?;
        match v.get_ref() {
            DeValue::String(s) => Some(Spanned::new(s.to_string(), span_of(v))),
            _ => {
                self.wrong_type(v, key, "a string");
                None
            }
        }
    }

    fn string(&mut self, cx: &TableCx<'_, '_>, key: &str, hint: &str) -> Spanned<String> {
        let present = cx.get(key).is_some();
        match self.opt_string(cx, key) {
            Some(s) => s,
            None => {
                if !present {
                    self.missing(cx, key, hint);
                }
                let name = self.placeholder_name(key);
                Spanned::new(name, cx.span)
            }
        }
    }

    fn number(
        &mut self,
        cx: &TableCx<'_, '_>,
        key: &str,
        fallback: f64,
        hint: &str,
    ) -> Spanned<f64> {
        match cx.get(key) {
            Some(v) => Spanned::new(self.number_value(v, key).unwrap_or(fallback), span_of(v)),
            None => {
                self.missing(cx, key, hint);
                Spanned::new(fallback, cx.span)
            }
        }
    }

    fn vec3(
        &mut self,
        cx: &TableCx<'_, '_>,
        key: &str,
        fallback: Vec3,
        hint: &str,
    ) -> Spanned<Vec3> {
        match cx.get(key) {
            Some(v) => Spanned::new(self.vec3_value(v, key).unwrap_or(fallback), span_of(v)),
            None => {
                self.missing(cx, key, hint);
                Spanned::new(fallback, cx.span)
            }
        }
    }

    /// A list of strings; `None` (reported) when missing or when any item is not a string.
    fn string_list(
        &mut self,
        cx: &TableCx<'_, '_>,
        key: &str,
        hint: &str,
    ) -> Option<Spanned<Vec<Spanned<String>>>> {
        let Some(v) = cx.get(key) else {
            self.missing(cx, key, hint);
            return None;
        };
        let DeValue::Array(items) = v.get_ref() else {
            self.wrong_type(v, key, "an array of strings");
            return None;
        };
        let mut out = Vec::new();
        let mut ok = true;
        for item in items.iter() {
            match item.get_ref() {
                DeValue::String(s) => out.push(Spanned::new(s.to_string(), span_of(item))),
                _ => {
                    self.wrong_type(item, key, "an array of strings");
                    ok = false;
                }
            }
        }
        ok.then(|| Spanned::new(out, span_of(v)))
    }

    fn spec(&mut self, doc: &Table<'_>, span: Span) -> Spec {
        let cx = TableCx {
            table: doc,
            span,
            what: "the spec".into(),
            known: &[
                "name",
                "gravity",
                "body",
                "segment",
                "rollover",
                "floating_base",
                "phase",
                "triangle_inequality",
                "ground_frame",
            ],
        };
        self.unknown_keys(&cx);
        let ground_frame = cx.get("ground_frame").and_then(|v| match v.get_ref() {
            DeValue::String(name) => match GroundFrame::parse(name) {
                Some(g) => Some(Spanned::new(g, span_of(v))),
                None => {
                    let message = format!("unknown ground frame `{name}`");
                    self.error_hint(span_of(v), message, GroundFrame::HINT);
                    None
                }
            },
            other => {
                let message = format!(
                    "`ground_frame` must be a string, found {}",
                    type_name(other)
                );
                self.error_hint(span_of(v), message, GroundFrame::HINT);
                None
            }
        });
        let triangle_inequality = cx
            .get("triangle_inequality")
            .and_then(|v| match v.get_ref() {
                DeValue::Boolean(b) => Some(Spanned::new(*b, span_of(v))),
                _ => {
                    self.wrong_type(v, "triangle_inequality", "a boolean");
                    None
                }
            });
        let name = self.string(&cx, "name", "give the model a name: `name = \"my_model\"`");
        let gravity = cx.get("gravity").and_then(|v| {
            self.vec3_value(v, "gravity")
                .map(|g| Spanned::new(g, span_of(v)))
        });
        let body = match cx.get("body") {
            Some(v) => match v.get_ref() {
                DeValue::Table(t) => Some(self.body(t, span_of(v))),
                _ => {
                    self.wrong_type(v, "body", "a table");
                    None
                }
            },
            None => None,
        };
        let segments = match cx.get("segment") {
            Some(v) => self
                .tables(v, "segment")
                .into_iter()
                .map(|(t, s)| self.segment(t, s))
                .collect(),
            None => {
                self.missing(
                    &cx,
                    "segment",
                    "declare the segments with `[[segment]]` tables",
                );
                Vec::new()
            }
        };
        let rollover = match cx.get("rollover") {
            Some(v) => match v.get_ref() {
                DeValue::Table(t) => Some(self.rollover(t, span_of(v))),
                _ => {
                    self.wrong_type(v, "rollover", "a table");
                    None
                }
            },
            None => {
                self.missing(
                    &cx,
                    "rollover",
                    "the stance foot is joined to the ground by a rollover joint: add `[rollover]` with `dof` and a `[[rollover.foot]]` per foot",
                );
                None
            }
        };
        let floating_base = match cx.get("floating_base") {
            Some(v) => match v.get_ref() {
                DeValue::Table(t) => Some(self.floating_base(t, span_of(v))),
                _ => {
                    self.wrong_type(v, "floating_base", "a table");
                    None
                }
            },
            None => None,
        };
        let phases = match cx.get("phase") {
            Some(v) => self
                .tables(v, "phase")
                .into_iter()
                .map(|(t, s)| self.phase(t, s))
                .collect(),
            None => {
                self.missing(
                    &cx,
                    "phase",
                    "add at least one `[[phase]]` with its stance foot",
                );
                Vec::new()
            }
        };
        Spec {
            name,
            gravity,
            body,
            segments,
            rollover,
            floating_base,
            phases,
            triangle_inequality,
            ground_frame,
            span,
            incomplete: false,
        }
    }

    fn floating_base(&mut self, t: &Table<'_>, span: Span) -> FloatingBaseSpec {
        let cx = TableCx {
            table: t,
            span,
            what: "`[floating_base]`".into(),
            known: &["name", "translations", "axes", "rotations"],
        };
        self.unknown_keys(&cx);
        let name = self.string(
            &cx,
            "name",
            "name the free joint to the ground: `name = \"ground_pelvis\"`",
        );
        let translations = self.string_list(
            &cx,
            "translations",
            "the root's translation DOFs along the ground's X, Y, Z: `translations = [\"pelvis_tx\", \"pelvis_ty\", \"pelvis_tz\"]`",
        );
        let axes = self.opt_string(&cx, "axes");
        if cx.get("axes").is_none() {
            self.missing(
                &cx,
                "axes",
                "the rotation sequence, three of X, Y, Z: `axes = \"XYZ\"`",
            );
        }
        let rotations = self.string_list(
            &cx,
            "rotations",
            "one DOF name per rotation axis: `rotations = [\"pelvis_tilt\", \"pelvis_list\", \"pelvis_rotation\"]`",
        );
        FloatingBaseSpec {
            name,
            translations,
            axes,
            rotations,
            span,
        }
    }

    fn body(&mut self, t: &Table<'_>, span: Span) -> BodySpec {
        let cx = TableCx {
            table: t,
            span,
            what: "`[body]`".into(),
            known: &["mass", "height"],
        };
        self.unknown_keys(&cx);
        BodySpec {
            mass: self.number(
                &cx,
                "mass",
                1.0,
                "the body mass in kg that the segment values describe",
            ),
            height: self.number(
                &cx,
                "height",
                1.0,
                "the body height in m that the segment values describe",
            ),
            span,
        }
    }

    fn segment(&mut self, t: &Table<'_>, span: Span) -> SegmentSpec {
        let mut cx = TableCx {
            table: t,
            span,
            what: "a segment".into(),
            known: &["name", "parent", "mass", "com", "inertia", "joint"],
        };
        let name = self.string(&cx, "name", "every segment needs a `name`");
        cx.what = format!("segment `{}`", name.value);
        self.unknown_keys(&cx);
        let parent = self.opt_string_or_placeholder(&cx, "parent");
        let mass = self.number(&cx, "mass", 1.0, "the segment mass in kg: `mass = 7.5`");
        let com = self.vec3(
            &cx,
            "com",
            [0.0; 3],
            "the centre of mass in the segment frame, in m: `com = [0.0, 0.0, -0.18]`",
        );
        let inertia = match cx.get("inertia") {
            Some(v) => {
                let value = self.inertia(v).unwrap_or(InertiaSpec::Principal([1.0; 3]));
                Spanned::new(value, span_of(v))
            }
            None => {
                self.missing(
                    &cx,
                    "inertia",
                    "principal moments about the centre of mass in kg m^2, `inertia = [0.1, 0.1, 0.02]`, or a full symmetric 3x3 matrix",
                );
                Spanned::new(InertiaSpec::Principal([1.0; 3]), span)
            }
        };
        let joint = match cx.get("joint") {
            Some(v) => match v.get_ref() {
                DeValue::Table(jt) => Some(self.joint(jt, span_of(v), &name.value)),
                _ => {
                    self.wrong_type(v, "joint", "a table");
                    // Not absent: a joint of which nothing could be read.
                    let name = Spanned::new(self.placeholder_name("joint"), span_of(v));
                    let origin = Spanned::new([0.0; 3], span_of(v));
                    Some(JointSpec {
                        name,
                        axes: None,
                        origin,
                        dofs: None,
                        span: span_of(v),
                        general: None,
                    })
                }
            },
            None => None,
        };
        SegmentSpec {
            name,
            parent,
            mass,
            com,
            inertia,
            joint,
            span,
        }
    }

    fn inertia(&mut self, v: &Value<'_>) -> Option<InertiaSpec> {
        let DeValue::Array(items) = v.get_ref() else {
            self.wrong_type(v, "inertia", "an array");
            return None;
        };
        let rows_are_arrays = items
            .iter()
            .any(|i| matches!(i.get_ref(), DeValue::Array(_)));
        if !rows_are_arrays {
            return self.vec3_value(v, "inertia").map(InertiaSpec::Principal);
        }
        if items.len() != 3 {
            self.error_hint(
                span_of(v),
                format!("a full `inertia` matrix must have 3 rows, found {}", items.len()),
                "write [[Ixx, Ixy, Ixz], [Ixy, Iyy, Iyz], [Ixz, Iyz, Izz]] or principal moments [Ixx, Iyy, Izz]",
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
        ok.then_some(InertiaSpec::Full(rows))
    }

    fn joint(&mut self, t: &Table<'_>, span: Span, segment: &str) -> JointSpec {
        let mut cx = TableCx {
            table: t,
            span,
            what: format!("the joint of segment `{segment}`"),
            known: &[
                "name",
                "axes",
                "origin",
                "dofs",
                "frame",
                "child_frame",
                "step",
            ],
        };
        let name = self.string(&cx, "name", "every joint needs a `name`");
        cx.what = format!("joint `{}`", name.value);
        self.unknown_keys(&cx);
        if cx.get("step").is_some() {
            return self.general_joint(&cx, name, span);
        }
        for key in ["frame", "child_frame"] {
            if let Some(v) = cx.get(key) {
                self.error_hint(
                    span_of(v),
                    format!("`{key}` of {} belongs to a general joint", cx.what),
                    "a joint with `frame` or `child_frame` moves by its `[[...joint.step]]`s: add them, or use `origin` and `axes`",
                );
            }
        }
        let axes = self.opt_string(&cx, "axes");
        if cx.get("axes").is_none() {
            self.missing(
                &cx,
                "axes",
                "the rotation axis sequence, 1 to 3 of X, Y, Z: `axes = \"XYZ\"`",
            );
        }
        let origin = self.vec3(
            &cx,
            "origin",
            [0.0; 3],
            "the joint centre in the parent segment's frame, in m: `origin = [0.0, 0.0, -0.42]`",
        );
        let dofs = self.string_list(
            &cx,
            "dofs",
            "one name per axis: `dofs = [\"hip_x\", \"hip_y\", \"hip_z\"]`",
        );
        JointSpec {
            name,
            axes,
            origin,
            dofs,
            span,
            general: None,
        }
    }

    /// A joint with `step`s: `frame`, `child_frame`, `dofs` (possibly empty), the steps.
    fn general_joint(
        &mut self,
        cx: &TableCx<'_, '_>,
        name: Spanned<String>,
        span: Span,
    ) -> JointSpec {
        for key in ["axes", "origin"] {
            if let Some(v) = cx.get(key) {
                self.error_hint(
                    span_of(v),
                    format!("{} has `step`s and `{key}`", cx.what),
                    "a general joint places its child by `frame`, its steps and `child_frame`: remove `axes` and `origin`",
                );
            }
        }
        let dofs = self.string_list(
            cx,
            "dofs",
            "the joint's DOFs, in order: `dofs = [\"knee_angle\"]` (`[]` for none)",
        );
        let frame = cx.get("frame").and_then(|v| self.frame(v, "frame"));
        let child_frame = cx
            .get("child_frame")
            .and_then(|v| self.frame(v, "child_frame"));
        let v = cx.get("step").expect("checked by the caller");
        let steps = self
            .tables(v, "step")
            .into_iter()
            .filter_map(|(t, sp)| self.step(t, sp, &name.value))
            .collect();
        JointSpec {
            name,
            axes: None,
            origin: Spanned::new([0.0; 3], span),
            dofs,
            span,
            general: Some(GeneralJointSpec {
                frame,
                child_frame,
                steps,
                span: span_of(v),
            }),
        }
    }

    fn frame(&mut self, v: &Value<'_>, key: &str) -> Option<FrameSpec> {
        let DeValue::Table(t) = v.get_ref() else {
            self.wrong_type(
                v,
                key,
                "a table `{ origin = [x, y, z], orientation = [a, b, c] }`",
            );
            return None;
        };
        let cx = TableCx {
            table: t,
            span: span_of(v),
            what: format!("`{key}`"),
            known: &["origin", "orientation"],
        };
        self.unknown_keys(&cx);
        let mut opt3 = |k: &str| match cx.get(k) {
            Some(x) => Spanned::new(self.vec3_value(x, k).unwrap_or([0.0; 3]), span_of(x)),
            None => Spanned::new([0.0; 3], cx.span),
        };
        let origin = opt3("origin");
        let orientation = opt3("orientation");
        Some(FrameSpec {
            origin,
            orientation,
            span: span_of(v),
        })
    }

    fn step(&mut self, t: &Table<'_>, span: Span, joint: &str) -> Option<StepSpec> {
        let cx = TableCx {
            table: t,
            span,
            what: format!("a step of joint `{joint}`"),
            known: &[
                "rotate",
                "translate",
                "dof",
                "value",
                "linear",
                "polynomial",
                "spline",
                "scale",
            ],
        };
        self.unknown_keys(&cx);
        let (kind, key, axis) = match (cx.get("rotate"), cx.get("translate")) {
            (Some(r), None) => (StepKindSpec::Rotate, "rotate", r),
            (None, Some(t)) => (StepKindSpec::Translate, "translate", t),
            (Some(_), Some(t)) => {
                self.error_hint(
                    span_of(t),
                    format!("{} both rotates and translates", cx.what),
                    "one step is one rotation or one translation: split it in two",
                );
                return None;
            }
            (None, None) => {
                self.missing(
                    &cx,
                    "rotate",
                    "a step is `rotate = [x, y, z]` (an axis) or `translate = [x, y, z]`",
                );
                return None;
            }
        };
        let axis = Spanned::new(self.vec3_value(axis, key)?, span_of(axis));
        let dof = self.opt_string_or_placeholder(&cx, "dof");
        let value = match cx.get("value") {
            Some(v) => Some(Spanned::new(self.number_value(v, "value")?, span_of(v))),
            None => None,
        };
        let scale = match cx.get("scale") {
            Some(v) => Some(Spanned::new(self.number_value(v, "scale")?, span_of(v))),
            None => None,
        };
        let mut function = None;
        let mut ok = true;
        for k in ["linear", "polynomial", "spline"] {
            let Some(v) = cx.get(k) else { continue };
            if function.is_some() {
                self.error_hint(
                    span_of(v),
                    format!("{} has two functions", cx.what),
                    "give one of `linear`, `polynomial`, `spline`",
                );
                ok = false;
                continue;
            }
            let f = match k {
                "linear" => self.numbers_value(v, k).map(FunctionSpec::Linear),
                "polynomial" => self.numbers_value(v, k).map(FunctionSpec::Polynomial),
                _ => self.spline(v),
            };
            match f {
                Some(f) => function = Some(Spanned::new(f, span_of(v))),
                None => ok = false,
            }
        }
        ok.then_some(StepSpec {
            kind,
            axis,
            dof,
            value,
            function,
            scale,
            span,
        })
    }

    fn spline(&mut self, v: &Value<'_>) -> Option<FunctionSpec> {
        let DeValue::Table(t) = v.get_ref() else {
            self.wrong_type(v, "spline", "a table `{ x = [...], y = [...] }`");
            return None;
        };
        let cx = TableCx {
            table: t,
            span: span_of(v),
            what: "`spline`".into(),
            known: &["x", "y"],
        };
        self.unknown_keys(&cx);
        let mut list = |k: &str| -> Option<Spanned<Vec<f64>>> {
            match cx.get(k) {
                Some(x) => Some(Spanned::new(self.numbers_value(x, k)?, span_of(x))),
                None => {
                    self.missing(
                        &cx,
                        k,
                        "a spline has knots `x` and values `y`, as many of each",
                    );
                    None
                }
            }
        };
        let x = list("x");
        let y = list("y");
        Some(FunctionSpec::Spline { x: x?, y: y? })
    }

    fn rollover(&mut self, t: &Table<'_>, span: Span) -> RolloverSpec {
        let cx = TableCx {
            table: t,
            span,
            what: "`[rollover]`".into(),
            known: &["dof", "foot"],
        };
        self.unknown_keys(&cx);
        let dof = self.string(
            &cx,
            "dof",
            "the name of the stance foot's ground-angle DOF: `dof = \"rollover\"`",
        );
        let feet = match cx.get("foot") {
            Some(v) => self
                .tables(v, "foot")
                .into_iter()
                .map(|(t, s)| self.foot(t, s))
                .collect(),
            None => {
                self.missing(
                    &cx,
                    "foot",
                    "give each stance foot's ankle profile in a `[[rollover.foot]]` table",
                );
                Vec::new()
            }
        };
        RolloverSpec { dof, feet, span }
    }

    fn foot(&mut self, t: &Table<'_>, span: Span) -> FootRolloverSpec {
        let cx = TableCx {
            table: t,
            span,
            what: "a `[[rollover.foot]]`".into(),
            known: &["segment", "rocker", "polynomial"],
        };
        self.unknown_keys(&cx);
        let segment = self.string(
            &cx,
            "segment",
            "the foot segment this profile belongs to: `segment = \"right_foot\"`",
        );
        let profile = match (cx.get("rocker"), cx.get("polynomial")) {
            (Some(_), Some(p)) => {
                self.error_hint(
                    span_of(p),
                    format!(
                        "the rollover of `{}` has both a `rocker` and a `polynomial`",
                        segment.value
                    ),
                    "keep one of the two ankle profiles",
                );
                None
            }
            (Some(r), None) => self.rocker(r),
            (None, Some(p)) => self.polynomial(p),
            (None, None) => {
                self.error_hint(
                    span,
                    format!("the rollover of `{}` has no ankle profile", segment.value),
                    "add `rocker = { radius = 0.3, centre = [0.0, 0.05, 0.22] }` or `polynomial = { x = [..], y = [..], z = [..] }`",
                );
                None
            }
        };
        FootRolloverSpec {
            segment,
            profile,
            span,
        }
    }

    fn rocker(&mut self, v: &Value<'_>) -> Option<Spanned<AnkleProfileSpec>> {
        let DeValue::Table(t) = v.get_ref() else {
            self.wrong_type(v, "rocker", "a table { radius, centre }");
            return None;
        };
        let cx = TableCx {
            table: t,
            span: span_of(v),
            what: "`rocker`".into(),
            known: &["radius", "centre"],
        };
        self.unknown_keys(&cx);
        let radius = self.number(&cx, "radius", 1.0, "the rocker radius in m");
        let centre = self.vec3(
            &cx,
            "centre",
            [0.0; 3],
            "the rocker centre in the foot frame, in m",
        );
        Some(Spanned::new(
            AnkleProfileSpec::Rocker { radius, centre },
            span_of(v),
        ))
    }

    fn polynomial(&mut self, v: &Value<'_>) -> Option<Spanned<AnkleProfileSpec>> {
        let DeValue::Table(t) = v.get_ref() else {
            self.wrong_type(v, "polynomial", "a table { x, y, z }");
            return None;
        };
        let cx = TableCx {
            table: t,
            span: span_of(v),
            what: "`polynomial`".into(),
            known: &["x", "y", "z"],
        };
        self.unknown_keys(&cx);
        let mut coeffs = |key: &str| -> Spanned<Vec<f64>> {
            match cx.get(key) {
                Some(c) => Spanned::new(
                    self.numbers_value(c, key).unwrap_or_else(|| vec![0.0]),
                    span_of(c),
                ),
                None => {
                    self.missing(
                        &cx,
                        key,
                        "coefficients of the ankle coordinate in the angle, constant term first",
                    );
                    Spanned::new(vec![0.0], cx.span)
                }
            }
        };
        let (x, y, z) = (coeffs("x"), coeffs("y"), coeffs("z"));
        Some(Spanned::new(
            AnkleProfileSpec::Polynomial { x, y, z },
            span_of(v),
        ))
    }

    fn phase(&mut self, t: &Table<'_>, span: Span) -> PhaseSpec {
        let mut cx = TableCx {
            table: t,
            span,
            what: "a phase".into(),
            known: &[
                "name",
                "kind",
                "stance",
                "support",
                "heel_strike",
                "loads",
                "cop",
                "generate",
            ],
        };
        let name = self.string(&cx, "name", "every phase needs a `name`");
        cx.what = format!("phase `{}`", name.value);
        self.unknown_keys(&cx);
        let kind_hint = "`kind = \"single_stance\"`, `\"double_stance\"` or `\"floating\"`";
        let generate = self.generate(&cx);
        let kind = match self.opt_string(&cx, "kind") {
            Some(k) => match k.value.as_str() {
                "single_stance" => Some(Spanned::new(PhaseKind::SingleStance, k.span)),
                "double_stance" => Some(Spanned::new(PhaseKind::DoubleStance, k.span)),
                "floating" => Some(Spanned::new(PhaseKind::Floating, k.span)),
                other => {
                    self.error_hint(k.span, format!("unknown phase kind `{other}`"), kind_hint);
                    None
                }
            },
            None => {
                if cx.get("kind").is_none() {
                    self.missing(&cx, "kind", kind_hint);
                }
                None
            }
        };
        if kind
            .as_ref()
            .is_some_and(|k| k.value == PhaseKind::Floating)
        {
            return self.floating_phase(&cx, name, kind, generate, span);
        }
        if let Some(v) = cx.get("loads") {
            self.error_hint(
                span_of(v),
                format!("phase `{}` is not floating: it has no measured loads", name.value),
                "`loads` belongs to `kind = \"floating\"`; a stance phase lists its feet in `support`",
            );
        }
        let stance = self.string(
            &cx,
            "stance",
            "the foot that roots the kinematics: `stance = \"right_foot\"`",
        );
        let support = self.string_list(
            &cx,
            "support",
            "the feet on the ground: `support = [\"right_foot\"]`",
        );
        let heel_strike = self.opt_string_or_placeholder(&cx, "heel_strike");
        let cop = self
            .opt_string(&cx, "cop")
            .and_then(|c| match CopRule::parse(&c.value) {
                Some(rule) => Some(Spanned::new(rule, c.span)),
                None => {
                    let message = format!("unknown centre-of-pressure rule `{}`", c.value);
                    self.error_hint(c.span, message, CopRule::HINT);
                    None
                }
            });
        PhaseSpec {
            name,
            kind,
            stance,
            support,
            heel_strike,
            cop,
            generate,
            span,
        }
    }

    /// A phase's `generate` list, the optional functions by name; `None` when absent or
    /// unreadable (reported).
    fn generate(&mut self, cx: &TableCx<'_, '_>) -> Option<Spanned<Vec<Spanned<PhaseFunction>>>> {
        cx.get("generate")?;
        let list = self.string_list(cx, "generate", "")?;
        let mut out = Vec::new();
        for item in &list.value {
            match PhaseFunction::parse(&item.value) {
                Some(f) => out.push(Spanned::new(f, item.span)),
                None => {
                    let message = format!("unknown generated function `{}`", item.value);
                    self.error_hint(item.span, message, PhaseFunction::HINT);
                }
            }
        }
        Some(Spanned::new(out, list.span))
    }

    /// A floating phase: rooted at the floating base, with `loads` (the segments measured
    /// loads act on) and none of a stance phase's keys.
    fn floating_phase(
        &mut self,
        cx: &TableCx<'_, '_>,
        name: Spanned<String>,
        kind: Option<Spanned<PhaseKind>>,
        generate: Option<Spanned<Vec<Spanned<PhaseFunction>>>>,
        span: Span,
    ) -> PhaseSpec {
        for key in ["stance", "support", "heel_strike", "cop"] {
            if let Some(v) = cx.get(key) {
                self.error_hint(
                    span_of(v),
                    format!("floating phase `{}` has a `{key}`", name.value),
                    "a floating phase is rooted at the floating base and takes measured loads: \
                     list the segments they act on in `loads`",
                );
            }
        }
        let loads = self.string_list(
            cx,
            "loads",
            "the segments measured loads act on: `loads = [\"right_foot\", \"left_foot\"]`",
        );
        PhaseSpec {
            name,
            kind,
            stance: Spanned::new(String::new(), span),
            support: loads,
            heel_strike: None,
            cop: None,
            generate,
            span,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn read(text: &str) -> (Spec, Vec<String>) {
        let (spec, diags) = from_toml(text);
        let src = crate::diagnostics::Source::new("t.toml", text);
        let msgs = diags
            .iter()
            .map(|d| format!("{}: {}", src.locate(d.span), d.message))
            .collect();
        (spec.expect("parses"), msgs)
    }

    const MINIMAL: &str = r#"
name = "pendulum"
[[segment]]
name = "base"
mass = 1
com = [0, 0, 0]
inertia = [1, 1, 1]
[[segment]]
name = "link"
parent = "base"
mass = 2.5
com = [0.0, 0.0, -0.5]
inertia = [[0.1, 0.0, 0.0], [0.0, 0.1, 0.0], [0.0, 0.0, 0.01]]
joint = { name = "hinge", axes = "X", origin = [0, 0, 0], dofs = ["q"] }
[rollover]
dof = "r"
[[rollover.foot]]
segment = "link"
rocker = { radius = 0, centre = [0, 0, 0] }
[[phase]]
name = "p"
kind = "single_stance"
stance = "link"
support = ["link"]
"#;

    #[test]
    fn reads_a_minimal_spec_with_integers_as_numbers() {
        let (spec, msgs) = read(MINIMAL);
        assert!(msgs.is_empty(), "{msgs:?}");
        assert_eq!(spec.name.value, "pendulum");
        assert_eq!(spec.segments.len(), 2);
        assert_eq!(spec.segments[0].mass.value, 1.0);
        let link = &spec.segments[1];
        assert_eq!(link.parent.as_ref().unwrap().value, "base");
        assert!(matches!(link.inertia.value, InertiaSpec::Full(m) if m[2][2] == 0.01));
        let joint = link.joint.as_ref().unwrap();
        assert_eq!(joint.axes.as_ref().unwrap().value, "X");
        assert_eq!(joint.dofs.as_ref().unwrap().value[0].value, "q");
    }

    #[test]
    fn reports_every_reading_problem_in_one_pass() {
        let text = MINIMAL
            .replace("mass = 2.5", "mass = \"heavy\"\ncolour = \"red\"")
            .replace("com = [0, 0, 0]", "com = [0, 0]")
            .replace("origin = [0, 0, 0]", "orign = [0, 0, 0]");
        let (_, msgs) = read(&text);
        let joined = msgs.join("\n");
        assert!(
            joined.contains("unknown key `colour` in segment `link`"),
            "{joined}"
        );
        assert!(
            joined.contains("`mass` must be a number, found a string"),
            "{joined}"
        );
        assert!(
            joined.contains("`com` must have 3 components, found 2"),
            "{joined}"
        );
        assert!(
            joined.contains("unknown key `orign` in joint `hinge`"),
            "{joined}"
        );
        assert!(joined.contains("joint `hinge` has no `origin`"), "{joined}");
        assert_eq!(msgs.len(), 5, "{joined}");
    }

    #[test]
    fn unknown_keys_get_a_did_you_mean_hint() {
        let (_, diags) = from_toml(&MINIMAL.replace("parent =", "parnet ="));
        let d = diags
            .iter()
            .find(|d| d.message.contains("parnet"))
            .expect("reported");
        assert_eq!(d.hint.as_deref(), Some("did you mean `parent`?"));
    }

    #[test]
    fn syntax_errors_stop_reading_with_a_location() {
        let (spec, diags) = from_toml("name = \"x\"\nmass = = 3\n");
        assert!(spec.is_none());
        assert_eq!(diags.len(), 1);
        let src = crate::diagnostics::Source::new("t.toml", "name = \"x\"\nmass = = 3\n");
        assert!(
            src.locate(diags[0].span).starts_with("t.toml:2:"),
            "{:?}",
            diags[0]
        );
        assert!(diags[0].message.starts_with("invalid TOML"));
    }

    #[test]
    fn non_finite_numbers_are_rejected() {
        let (_, msgs) = read(
            &MINIMAL
                .replace("mass = 2.5", "mass = nan")
                .replace("com = [0.0, 0.0, -0.5]", "com = [0.0, inf, -0.5]"),
        );
        assert!(
            msgs.iter()
                .any(|m| m.contains("`mass` must be a finite number")),
            "{msgs:?}"
        );
        assert!(
            msgs.iter()
                .any(|m| m.contains("`com` must be a finite number")),
            "{msgs:?}"
        );
    }

    #[test]
    fn integers_in_any_radix_and_with_separators() {
        let (spec, msgs) = read(
            &MINIMAL
                .replace("mass = 1\n", "mass = 0x10\n")
                .replace("mass = 2.5", "mass = 1_000"),
        );
        assert!(msgs.is_empty(), "{msgs:?}");
        assert_eq!(spec.segments[0].mass.value, 16.0);
        assert_eq!(spec.segments[1].mass.value, 1000.0);
    }
}
