//! Spec -> model: every check, every problem reported in one pass with its place and a hint.
//!
//! Where the reader left a placeholder (a `None`, or a name starting with `<`), the checks that
//! depend on it are skipped: the reader has reported the problem, and saying it again in other
//! words would only bury it.
//!
//! Every check is linear (or n log n) in the size of the spec, whatever the shape of the tree:
//! children lists are built once, traversals are iterative (no recursion, so a chain of 100 000
//! segments does not overflow the stack), cycles are found by one walk up the parents that
//! visits every segment once, and the "did you mean" searches share a budget.

use std::collections::{HashMap, HashSet};

use super::axes::AxisSeqError;
use super::*;
use crate::diagnostics::{Diagnostic, Span, closest};
use crate::spec::limits::{self, Range};
use crate::spec::{
    AnkleProfileSpec, FloatingBaseSpec, InertiaSpec, JointSpec, PhaseKind, PhaseSpec, SegmentSpec,
    Spanned, Spec, Vec3, is_placeholder,
};

/// The segment name reserved for the ground.
pub const GROUND: &str = "ground";

pub(super) fn validate(spec: &Spec) -> Result<Model, Vec<Diagnostic>> {
    let mut v = Validator {
        triangle_inequality: spec.triangle_inequality.as_ref().is_none_or(|t| t.value),
        ..Validator::default()
    };
    let checked = v.check(spec);
    match checked {
        Some(tree) if v.diagnostics.is_empty() && !spec.incomplete => Ok(build(spec, &tree)),
        _ => Err(v.diagnostics),
    }
}

struct Validator {
    diagnostics: Vec<Diagnostic>,
    /// Whether inertias must satisfy the triangle inequality (the spec may say not).
    triangle_inequality: bool,
    /// What the "did you mean" searches may still cost, in pairs of characters compared: a
    /// spec with thousands of misspelled names among thousands of segments stays fast (the later
    /// ones get the list of names instead of a suggestion).
    suggestion_budget: usize,
}

impl Default for Validator {
    fn default() -> Validator {
        Validator {
            diagnostics: Vec::new(),
            triangle_inequality: true,
            suggestion_budget: SUGGESTION_BUDGET,
        }
    }
}

/// The total work of the "did you mean" searches of one validation (about 0.1 s).
const SUGGESTION_BUDGET: usize = 50_000_000;

/// How many names a hint lists at most.
const LISTED_NAMES: usize = 20;

/// What the checks resolved, for building the model.
struct Resolved {
    parent: Vec<Option<usize>>,
    root: usize,
    profiles: HashMap<usize, AnkleProfile>,
    phases: Vec<ResolvedPhase>,
}

struct ResolvedPhase {
    kind: PhaseKind,
    stance: usize,
    supports: Vec<usize>,
    heel_strike: Option<usize>,
    cop: CopRule,
}

/// Rust's keywords (strict and reserved, edition 2024), which generated code cannot use as names.
const RUST_KEYWORDS: &[&str] = &[
    "abstract", "as", "async", "await", "become", "box", "break", "const", "continue", "crate",
    "do", "dyn", "else", "enum", "extern", "false", "final", "fn", "for", "gen", "if", "impl",
    "in", "let", "loop", "macro", "match", "mod", "move", "mut", "override", "priv", "pub", "ref",
    "return", "self", "Self", "static", "struct", "super", "trait", "true", "try", "type",
    "typeof", "unsafe", "unsized", "use", "virtual", "where", "while", "yield",
];

fn is_identifier(s: &str) -> bool {
    let mut chars = s.chars();
    matches!(chars.next(), Some(c) if c.is_ascii_alphabetic() || c == '_')
        && chars.all(|c| c.is_ascii_alphanumeric() || c == '_')
        && s != "_"
        && !RUST_KEYWORDS.contains(&s)
}

fn plural(n: usize, one: &str, many: &str) -> String {
    format!("{n} {}", if n == 1 { one } else { many })
}

/// The first few of `names`, and how many more there are.
fn list_names(names: &[&str]) -> String {
    if names.len() <= LISTED_NAMES {
        names.join(", ")
    } else {
        format!(
            "{}, and {} more",
            names[..LISTED_NAMES].join(", "),
            names.len() - LISTED_NAMES
        )
    }
}

impl Validator {
    fn error(&mut self, span: Span, message: impl Into<String>, hint: impl Into<String>) {
        self.diagnostics
            .push(Diagnostic::new(span, message).with_hint(hint));
    }

    /// "did you mean" the closest of `candidates`, or else the list of them (`what` names them).
    fn did_you_mean(&mut self, word: &str, candidates: &[&str], what: &str) -> String {
        let cost: usize = candidates
            .iter()
            .map(|c| (c.len() + 1).saturating_mul(word.len() + 1))
            .fold(0, usize::saturating_add);
        let suggestion = if cost <= self.suggestion_budget {
            self.suggestion_budget -= cost;
            closest(word, candidates.iter().copied())
        } else {
            None
        };
        match suggestion {
            Some(c) => format!("did you mean `{c}`?"),
            None => format!("the {what} are: {}", list_names(candidates)),
        }
    }

    /// Reports `x` unless it lies in `range`; `what` names the value ("mass of segment `x`").
    /// Returns whether it lies in the range.
    fn in_range(&mut self, x: f64, span: Span, what: impl Fn() -> String, range: Range) -> bool {
        if range.contains(x) {
            return true;
        }
        self.error(
            span,
            format!(
                "{} is {} {}, outside {range}",
                what(),
                limits::number(x),
                range.unit
            ),
            format!(
                "it must lie in {range}: a value outside describes no human body, and could make the loads overflow"
            ),
        );
        false
    }

    /// [`Validator::in_range`] for each component of a vector written as one value.
    fn in_range3(&mut self, v: &Spanned<Vec3>, what: &str, owner: &str, range: Range) -> bool {
        let mut ok = true;
        for (k, &x) in v.value.iter().enumerate() {
            ok &= self.in_range(x, v.span, || format!("`{what}[{k}]` of {owner}"), range);
        }
        ok
    }

    fn identifier(&mut self, name: &Spanned<String>, what: &str) {
        if is_placeholder(&name.value) {
            return;
        }
        if !is_identifier(&name.value) {
            self.error(
                name.span,
                format!("{what} name `{}` is not an identifier", name.value),
                "names become Rust identifiers and CSV columns: use letters, digits and `_`, not starting with a digit, and no Rust keyword",
            );
        }
    }

    /// Reports every name seen before in `names`, at the later places, with a note at the first.
    fn unique<'a>(&mut self, names: impl IntoIterator<Item = &'a Spanned<String>>, what: &str) {
        let mut seen: HashMap<&str, Span> = HashMap::new();
        for n in names {
            if is_placeholder(&n.value) {
                continue;
            }
            match seen.get(n.value.as_str()) {
                Some(&first) => self.diagnostics.push(
                    Diagnostic::new(n.span, format!("duplicate {what} name `{}`", n.value))
                        .with_hint(format!("every {what} needs its own name"))
                        .with_note(first, "first used here"),
                ),
                None => {
                    seen.insert(&n.value, n.span);
                }
            }
        }
    }

    fn check(&mut self, spec: &Spec) -> Option<Resolved> {
        self.identifier(&spec.name, "model");
        let segs = &spec.segments;
        if segs.is_empty() {
            if !spec.incomplete {
                self.error(
                    spec.span,
                    "the spec has no segments",
                    "declare the segments with `[[segment]]` tables",
                );
            }
            return None;
        }
        if segs.len() > limits::MAX_SEGMENTS {
            // Checking more would cost the user time for a spec that cannot be used anyway.
            self.error(
                segs[limits::MAX_SEGMENTS].span,
                format!(
                    "the spec has {} segments, more than the {} allowed",
                    segs.len(),
                    limits::MAX_SEGMENTS
                ),
                format!(
                    "a skeleton has at most {} segments; this is the first one too many",
                    limits::MAX_SEGMENTS
                ),
            );
            return None;
        }
        if spec.phases.len() > limits::MAX_PHASES {
            self.error(
                spec.phases[limits::MAX_PHASES].span,
                format!(
                    "the spec has {} phases, more than the {} allowed",
                    spec.phases.len(),
                    limits::MAX_PHASES
                ),
                "every phase has its own plan and generated function over all the segments; a gait cycle has a handful",
            );
        }
        self.numbers(spec);
        self.names(spec);
        let names: Vec<&str> = segs.iter().map(|s| s.name.value.as_str()).collect();
        let index: HashMap<&str, usize> = names
            .iter()
            .enumerate()
            .rev() // the first of duplicates wins
            .map(|(i, s)| (*s, i))
            .collect();
        let parent = self.tree(spec, &names, &index);
        for s in segs {
            self.segment_values(s);
            let known_parent = s
                .parent
                .as_ref()
                .is_some_and(|p| index.contains_key(p.value.as_str()));
            self.joint(s, known_parent);
        }
        let Tree { parent, root } = parent;
        let mut has_children = vec![false; segs.len()];
        for &p in parent.iter().flatten() {
            has_children[p] = true;
        }
        let leaves: Vec<&str> = (0..segs.len())
            .filter(|&i| !has_children[i])
            .map(|i| names[i])
            .collect();
        let is_leaf = |i: usize| !has_children[i];
        let feet = self.rollover(spec, &index, &leaves, &is_leaf);
        if spec.phases.is_empty() && !spec.incomplete {
            self.error(
                spec.span,
                "the spec has no phases",
                "add at least one `[[phase]]` with its stance foot",
            );
        }
        if let Some(b) = &spec.floating_base {
            self.floating_base(b);
            if let Some(j) = root.and_then(|r| segs[r].joint.as_ref()) {
                self.error(
                    j.span,
                    "the root segment has a joint to the ground and the spec a `[floating_base]`",
                    "the root has one joint to the ground: keep the `[floating_base]` or the root's general joint",
                );
            }
        }
        let cx = PhaseCx {
            index: &index,
            leaves: &leaves,
            is_leaf: &is_leaf,
            feet: &feet,
            segments: &names,
            floating: spec.floating_base.is_some(),
            ground_joint: root.is_some_and(|r| segs[r].joint.is_some()),
            root,
        };
        let phases: Vec<Option<ResolvedPhase>> =
            spec.phases.iter().map(|p| self.phase(p, &cx)).collect();
        Some(Resolved {
            parent,
            root: root?,
            profiles: feet.profiles,
            phases: phases.into_iter().collect::<Option<Vec<_>>>()?,
        })
    }

    /// The ranges of the numbers that are not checked with the segment, joint or foot they
    /// belong to: gravity, the `[body]`, and the total mass.
    fn numbers(&mut self, spec: &Spec) {
        if let Some(g) = &spec.gravity {
            self.in_range3(g, "gravity", "the spec", limits::GRAVITY);
        }
        if let Some(b) = &spec.body {
            self.in_range(
                b.mass.value,
                b.mass.span,
                || "the `[body]` mass".into(),
                limits::BODY_MASS,
            );
            self.in_range(
                b.height.value,
                b.height.span,
                || "the `[body]` height".into(),
                limits::BODY_HEIGHT,
            );
        }
        // Each mass is checked with its segment; the total of those in range (at most
        // 1e4 kg x 1e5 segments, so finite) is checked here, at the mass that takes it over.
        let mut total = 0.0;
        for s in &spec.segments {
            if !limits::SEGMENT_MASS.contains(s.mass.value) {
                continue;
            }
            total += s.mass.value;
            if total > limits::MAX_TOTAL_MASS {
                let total: f64 = spec
                    .segments
                    .iter()
                    .map(|s| s.mass.value)
                    .filter(|&m| limits::SEGMENT_MASS.contains(m))
                    .sum();
                self.error(
                    s.mass.span,
                    format!(
                        "the total mass of the segments is {} kg, more than {} kg (it passes the limit at segment `{}`)",
                        limits::number(total),
                        limits::number(limits::MAX_TOTAL_MASS),
                        s.name.value
                    ),
                    format!(
                        "the segment masses add up to at most {} kg",
                        limits::number(limits::MAX_TOTAL_MASS)
                    ),
                );
                break;
            }
        }
    }

    fn names(&mut self, spec: &Spec) {
        let segs = &spec.segments;
        for s in segs {
            self.identifier(&s.name, "segment");
            if s.name.value == GROUND {
                self.error(
                    s.name.span,
                    "the segment name `ground` is reserved",
                    "the ground is implicit; rename this segment",
                );
            }
        }
        self.unique(segs.iter().map(|s| &s.name), "segment");
        let joints: Vec<&JointSpec> = segs.iter().filter_map(|s| s.joint.as_ref()).collect();
        for j in &joints {
            self.identifier(&j.name, "joint");
        }
        let base = spec.floating_base.as_ref();
        if let Some(b) = base {
            self.identifier(&b.name, "floating base");
        }
        self.unique(
            joints.iter().map(|j| &j.name).chain(base.map(|b| &b.name)),
            "joint",
        );
        let mut dof_names: Vec<&Spanned<String>> = Vec::new();
        if let Some(r) = &spec.rollover {
            dof_names.push(&r.dof);
        }
        if let Some(b) = base {
            for list in [&b.translations, &b.rotations].into_iter().flatten() {
                dof_names.extend(list.value.iter());
            }
        }
        for j in &joints {
            dof_names.extend(j.dofs.iter().flat_map(|d| d.value.iter()));
        }
        dof_names.sort_by_key(|d| d.span.start); // "first" is first in the file
        for d in &dof_names {
            self.identifier(d, "DOF");
        }
        self.unique(dof_names.iter().copied(), "DOF");
        for p in &spec.phases {
            self.identifier(&p.name, "phase");
        }
        self.unique(spec.phases.iter().map(|p| &p.name), "phase");
    }

    /// Parents, roots and cycles. The root is `None` when the tree is not sound.
    fn tree(&mut self, spec: &Spec, names: &[&str], index: &HashMap<&str, usize>) -> Tree {
        let segs = &spec.segments;
        let mut parent: Vec<Option<usize>> = vec![None; segs.len()];
        let mut sound = true;
        // Segments whose parent the reader could not read: neither roots nor children.
        let mut unread = vec![false; segs.len()];
        for (i, s) in segs.iter().enumerate() {
            let Some(p) = &s.parent else { continue };
            if is_placeholder(&p.value) {
                unread[i] = true;
                sound = false;
                continue;
            }
            match index.get(p.value.as_str()) {
                Some(&pi) if pi == i => {
                    self.error(
                        p.span,
                        format!("segment `{}` is its own parent", s.name.value),
                        "name the anatomically proximal segment",
                    );
                    sound = false;
                }
                Some(&pi) => parent[i] = Some(pi),
                None => {
                    let hint = if p.value == GROUND {
                        "the root segment has no parent: the ground is joined to the stance foot by the rollover".to_string()
                    } else {
                        self.did_you_mean(&p.value, names, "segments")
                    };
                    self.error(
                        p.span,
                        format!("unknown parent `{}` of segment `{}`", p.value, s.name.value),
                        hint,
                    );
                    sound = false;
                }
            }
        }
        let roots: Vec<usize> = (0..segs.len())
            .filter(|&i| segs[i].parent.is_none() && !unread[i])
            .collect();
        match roots.len() {
            0 if sound => {
                self.error(
                    spec.span,
                    "the segments have no root: every segment has a parent",
                    "exactly one segment (e.g. the pelvis) has no `parent`",
                );
                sound = false;
            }
            0 | 1 => {}
            _ => {
                for &r in &roots[1..] {
                    self.error(
                        segs[r].name.span,
                        format!(
                            "segment `{}` is a second root (`{}` is the first)",
                            segs[r].name.value, segs[roots[0]].name.value
                        ),
                        "exactly one segment has no `parent`; give this one its anatomical parent",
                    );
                }
                sound = false;
            }
        }
        // Cycles: walk up the parents from every segment not yet visited, stopping at the first
        // segment visited before; each segment is visited once. A walk that meets itself has
        // found a cycle, reported once, at its first member (in file order).
        const UNVISITED: u8 = 0;
        const ON_WALK: u8 = 1;
        const DONE: u8 = 2;
        let mut state = vec![UNVISITED; segs.len()];
        let mut cycles: Vec<Vec<usize>> = Vec::new();
        let mut walk = Vec::new();
        for start in 0..segs.len() {
            walk.clear();
            let mut cur = Some(start);
            while let Some(c) = cur {
                match state[c] {
                    UNVISITED => {
                        state[c] = ON_WALK;
                        walk.push(c);
                        cur = parent[c];
                    }
                    ON_WALK => {
                        let at = walk.iter().position(|&w| w == c).expect("on this walk");
                        let members = &walk[at..];
                        let first = members
                            .iter()
                            .enumerate()
                            .min_by_key(|&(_, &m)| m)
                            .map_or(0, |(k, _)| k);
                        let mut cycle = members[first..].to_vec();
                        cycle.extend_from_slice(&members[..first]);
                        cycles.push(cycle);
                        break;
                    }
                    _ => break, // reached from an earlier walk: nothing new above
                }
            }
            for &w in &walk {
                state[w] = DONE;
            }
        }
        cycles.sort_by_key(|c| c[0]);
        for cycle in &cycles {
            let start = cycle[0];
            // A long cycle is shown by its ends (a cycle of 50 000 segments is not a message).
            let shown = |ms: &[usize]| ms.iter().map(|&m| names[m].to_string()).collect();
            let mut chain: Vec<String> = if cycle.len() > 2 * LISTED_NAMES {
                let ends = LISTED_NAMES / 2;
                let mut c: Vec<String> = shown(&cycle[..ends]);
                c.push(format!("({} more)", cycle.len() - 2 * ends));
                c.extend(shown(&cycle[cycle.len() - ends..]));
                c
            } else {
                shown(cycle)
            };
            chain.push(names[start].to_string());
            let at = segs[start]
                .parent
                .as_ref()
                .map_or(segs[start].span, |p| p.span);
            self.error(
                at,
                format!("the parents form a cycle: {}", chain.join(" -> ")),
                "the anatomical tree must be a tree: break the cycle",
            );
            sound = false;
        }
        Tree {
            root: (sound && roots.len() == 1).then(|| roots[0]),
            parent,
        }
    }

    fn segment_values(&mut self, s: &SegmentSpec) {
        let name = &s.name.value;
        let m = s.mass.value;
        let mass_hint = || {
            format!(
                "a segment's mass must be positive, in kg: it lies in {}",
                limits::SEGMENT_MASS
            )
        };
        if m == 0.0 {
            self.error(
                s.mass.span,
                format!("mass of segment `{name}` is zero"),
                mass_hint(),
            );
        } else if m < 0.0 {
            self.error(
                s.mass.span,
                format!(
                    "mass of segment `{name}` is negative ({})",
                    limits::number(m)
                ),
                mass_hint(),
            );
        } else {
            self.in_range(
                m,
                s.mass.span,
                || format!("mass of segment `{name}`"),
                limits::SEGMENT_MASS,
            );
        }
        let owner = format!("segment `{name}`");
        self.in_range3(&s.com, "com", &owner, limits::LENGTH);
        let inertia = inertia_matrix(&s.inertia.value);
        let mut in_range = true;
        match s.inertia.value {
            InertiaSpec::Principal(v) => {
                in_range = self.in_range3(
                    &Spanned::new(v, s.inertia.span),
                    "inertia",
                    &owner,
                    limits::INERTIA,
                );
            }
            InertiaSpec::Full(rows) => {
                for (i, row) in rows.iter().enumerate() {
                    for (j, &x) in row.iter().enumerate() {
                        in_range &= self.in_range(
                            x,
                            s.inertia.span,
                            || format!("`inertia[{i}][{j}]` of {owner}"),
                            limits::INERTIA,
                        );
                    }
                }
            }
        }
        if !in_range {
            return; // symmetry and definiteness of such numbers say nothing more
        }
        match inertia_fault(&inertia, self.triangle_inequality) {
            Some(InertiaFault::Asymmetric { i, j }) => self.error(
                s.inertia.span,
                format!("inertia of segment `{name}` is not symmetric: I[{i}][{j}] = {} but I[{j}][{i}] = {}", inertia[i][j], inertia[j][i]),
                "an inertia tensor is symmetric: I[i][j] = I[j][i]",
            ),
            Some(InertiaFault::NotPositiveDefinite { moments }) => self.error(
                s.inertia.span,
                format!("inertia of segment `{name}` is not positive definite (principal moments {moments:?})"),
                "every principal moment of inertia must be positive, in kg m^2",
            ),
            Some(InertiaFault::Triangle { moments: [a, b, c] }) => self.error(
                s.inertia.span,
                format!("inertia of segment `{name}` breaks the triangle inequality: principal moment {c} exceeds {a} + {b}"),
                "no rigid body has one principal moment larger than the sum of the other two",
            ),
            None => {}
        }
    }

    fn joint(&mut self, s: &SegmentSpec, known_parent: bool) {
        let name = &s.name.value;
        match (&s.parent, &s.joint) {
            (Some(p), None) if known_parent => self.error(
                s.span,
                format!("segment `{name}` has a parent (`{}`) but no joint", p.value),
                "add `joint = { name = \"..\", axes = \"X\", origin = [x, y, z], dofs = [\"..\"] }`",
            ),
            (None, Some(j)) if j.general.is_none() => self.error(
                j.span,
                format!("the root segment `{name}` has a joint"),
                "the root is moved by the stance foot's chain; remove its `joint` or give it a `parent` (a general joint, with `step`s, is the root's joint to the ground)",
            ),
            _ => {}
        }
        let Some(j) = &s.joint else { return };
        let owner = if is_placeholder(&j.name.value) {
            format!("the joint of segment `{name}`")
        } else {
            format!("joint `{}`", j.name.value)
        };
        if let Some(g) = &j.general {
            self.general_joint(j, g, &owner);
            return;
        }
        self.in_range3(&j.origin, "origin", &owner, limits::LENGTH);
        let Some(axes) = &j.axes else { return };
        let text = &axes.value;
        let jname = &j.name.value;
        match AxisSeq::parse(text) {
            Ok(seq) => {
                if let Some(dofs) = &j.dofs {
                    let n = dofs.value.len();
                    if n != seq.len() {
                        self.error(
                            dofs.span,
                            format!(
                                "joint `{jname}` has {} (`{seq}`) but {}",
                                plural(seq.len(), "axis", "axes"),
                                plural(n, "DOF name", "DOF names")
                            ),
                            "give one DOF name per axis, in the order of the axes",
                        );
                    }
                }
            }
            Err(errors) => {
                for e in errors {
                    let (span, message, hint) = match e {
                        AxisSeqError::Empty => (axes.span, format!("joint `{jname}` has no axes"), "give 1 to 3 of X, Y, Z, e.g. `XZ`".to_string()),
                        AxisSeqError::UnknownLetter { at, letter } => (
                            letter_span(axes, at),
                            format!("unknown axis letter `{letter}` in `{text}` of joint `{jname}`"),
                            "axes are the upper-case letters X, Y and Z".to_string(),
                        ),
                        AxisSeqError::TooMany { count } => {
                            (axes.span, format!("joint `{jname}` has {count} axes; at most 3 are allowed"), "three Euler angles describe any orientation".to_string())
                        }
                        AxisSeqError::Repeated { at, axis } => (
                            letter_span(axes, at),
                            format!("axis {} twice in a row in `{text}` of joint `{jname}`", axis.letter()),
                            "two rotations about the same axis in a row are one rotation: merge them".to_string(),
                        ),
                    };
                    self.error(span, message, hint);
                }
            }
        }
    }

    fn rollover(
        &mut self,
        spec: &Spec,
        index: &HashMap<&str, usize>,
        leaves: &[&str],
        is_leaf: &dyn Fn(usize) -> bool,
    ) -> Feet {
        let mut feet = Feet {
            declared: HashMap::new(),
            profiles: HashMap::new(),
            complete: true,
        };
        let Some(r) = &spec.rollover else {
            feet.complete = false; // reported by the reader, or no rollover at all: below
            if !spec.incomplete {
                self.error(
                    spec.span,
                    "the spec has no `[rollover]`",
                    "the stance foot is joined to the ground by a rollover joint: add `[rollover]` with `dof` and a `[[rollover.foot]]` per foot",
                );
            }
            return feet;
        };
        if r.feet.is_empty() && spec.incomplete {
            feet.complete = false; // the reader reported the missing feet
        }
        for f in &r.feet {
            let Some(&fi) = index.get(f.segment.value.as_str()) else {
                feet.complete = false;
                if !is_placeholder(&f.segment.value) {
                    let hint = self.did_you_mean(&f.segment.value, leaves, "leaf segments");
                    self.error(
                        f.segment.span,
                        format!("rollover for unknown segment `{}`", f.segment.value),
                        hint,
                    );
                }
                continue;
            };
            if !is_leaf(fi) {
                self.error(
                    f.segment.span,
                    format!("rollover segment `{}` is not a leaf", f.segment.value),
                    "only a most distal segment (a foot) can stand on the ground",
                );
            }
            if let Some(&first) = feet.declared.get(&fi) {
                self.diagnostics.push(
                    Diagnostic::new(
                        f.segment.span,
                        format!("segment `{}` has two rollover profiles", f.segment.value),
                    )
                    .with_hint("keep one `[[rollover.foot]]` per foot")
                    .with_note(first, "first used here"),
                );
                continue;
            }
            feet.declared.insert(fi, f.segment.span);
            if let Some(p) = f
                .profile
                .as_ref()
                .and_then(|p| self.profile(p, &f.segment.value))
            {
                feet.profiles.insert(fi, p);
            }
        }
        feet
    }

    fn profile(&mut self, p: &Spanned<AnkleProfileSpec>, foot: &str) -> Option<AnkleProfile> {
        match &p.value {
            AnkleProfileSpec::Rocker { radius, centre } => {
                if radius.value < 0.0 {
                    self.error(
                        radius.span,
                        format!(
                            "rocker radius is negative ({})",
                            limits::number(radius.value)
                        ),
                        "the radius is a length in m; 0 makes the rocker a pivot",
                    );
                    return None;
                }
                let owner = format!("the rocker of `{foot}`");
                let ok = self.in_range(
                    radius.value,
                    radius.span,
                    || format!("the radius of {owner}"),
                    limits::RADIUS,
                );
                if !(self.in_range3(centre, "centre", &owner, limits::LENGTH) && ok) {
                    return None;
                }
                Some(AnkleProfile::Rocker {
                    radius: Value::Fixed(radius.value),
                    centre: fixed3(centre.value),
                })
            }
            AnkleProfileSpec::Polynomial { x, y, z } => {
                let mut ok = true;
                for (c, axis) in [(x, 'x'), (y, 'y'), (z, 'z')] {
                    if c.value.is_empty() {
                        self.error(
                            c.span,
                            format!("polynomial `{axis}` has no coefficients"),
                            "give at least the constant term, e.g. `[0.08]`",
                        );
                        ok = false;
                    } else if c.value.len() > limits::MAX_POLYNOMIAL_COEFFICIENTS {
                        self.error(
                            c.span,
                            format!(
                                "polynomial `{axis}` of the rollover of `{foot}` has {} coefficients, more than {}",
                                c.value.len(),
                                limits::MAX_POLYNOMIAL_COEFFICIENTS
                            ),
                            format!(
                                "an ankle profile is a polynomial of degree at most {}",
                                limits::MAX_POLYNOMIAL_COEFFICIENTS - 1
                            ),
                        );
                        ok = false;
                    }
                    for (i, &x) in c.value.iter().enumerate() {
                        ok &= self.in_range(
                            x,
                            c.span,
                            || format!("coefficient `{axis}[{i}]` of the rollover of `{foot}`"),
                            limits::POLYNOMIAL_COEFFICIENT,
                        );
                    }
                }
                ok.then(|| AnkleProfile::Polynomial {
                    coeffs: [x, y, z].map(|c| c.value.iter().copied().map(Value::Fixed).collect()),
                })
            }
        }
    }

    /// `[floating_base]`: three translation DOFs, three rotation axes, one DOF per axis.
    /// A general joint: frames, steps, their DOFs and functions.
    fn general_joint(&mut self, j: &JointSpec, g: &crate::spec::GeneralJointSpec, owner: &str) {
        use crate::spec::FunctionSpec;
        let max = crate::dynamics::joint::MAX_GENERAL_STEPS;
        for (key, f) in [("frame", &g.frame), ("child_frame", &g.child_frame)] {
            if let Some(f) = f {
                self.in_range3(&f.origin, &format!("{key}.origin"), owner, limits::LENGTH);
                self.in_range3(
                    &f.orientation,
                    &format!("{key}.orientation"),
                    owner,
                    limits::ANGLE,
                );
            }
        }
        let names: Vec<&str> = j
            .dofs
            .iter()
            .flat_map(|d| d.value.iter())
            .map(|d| d.value.as_str())
            .collect();
        if let Some(d) = &j.dofs
            && d.value.len() > max
        {
            self.error(
                d.span,
                format!("{owner} has {} DOFs, more than {max}", d.value.len()),
                "a rigid joint has at most six degrees of freedom",
            );
        }
        if g.steps.len() > max {
            self.error(
                g.steps[max].span,
                format!("{owner} has {} steps, more than {max}", g.steps.len()),
                "three rotations and three translations describe any joint: merge constant steps into `frame` or `child_frame`",
            );
        }
        let mut used = vec![false; names.len()];
        for st in &g.steps {
            let what = |k: &str| format!("`{k}` of a step of {owner}");
            let mut ok = true;
            for (k, &x) in st.axis.value.iter().enumerate() {
                ok &= self.in_range(
                    x,
                    st.axis.span,
                    || format!("component {k} of the axis of a step of {owner}"),
                    limits::AXIS_COMPONENT,
                );
            }
            let a = st.axis.value;
            if ok && (a[0] * a[0] + a[1] * a[1] + a[2] * a[2]).sqrt() < 1e-9 {
                self.error(
                    st.axis.span,
                    format!("the axis of a step of {owner} is zero"),
                    "give the direction of the axis, e.g. `[0.0, 0.0, 1.0]`; its length does not matter",
                );
            }
            if let Some(s) = &st.scale {
                self.in_range(s.value, s.span, || what("scale"), limits::FUNCTION_NUMBER);
            }
            match (&st.dof, &st.value) {
                (Some(d), _) if is_placeholder(&d.value) => {}
                (Some(d), Some(v)) => self.error(
                    v.span,
                    format!("a step of {owner} has both `dof = \"{}\"` and `value`", d.value),
                    "a step moves by a DOF (through its function) or by a constant `value`: keep one",
                ),
                (Some(d), None) => match names.iter().position(|n| *n == d.value) {
                    Some(k) => used[k] = true,
                    None => {
                        let hint = if names.is_empty() {
                            "list the joint's DOFs in `dofs`".to_string()
                        } else {
                            self.did_you_mean(&d.value, &names, "DOFs of the joint")
                        };
                        self.error(
                            d.span,
                            format!("`{}` is not a DOF of {owner}", d.value),
                            hint,
                        );
                    }
                },
                (None, v) => {
                    if let Some(f) = &st.function {
                        self.error(
                            f.span,
                            format!("a step of {owner} has a function but no `dof`"),
                            "name the DOF the function is of: `dof = \"knee_angle\"`",
                        );
                    }
                    if let Some(v) = v {
                        let range = match st.kind {
                            crate::spec::StepKindSpec::Rotate => limits::ANGLE,
                            crate::spec::StepKindSpec::Translate => limits::LENGTH,
                        };
                        self.in_range(v.value, v.span, || what("value"), range);
                    }
                }
            }
            let Some(f) = &st.function else { continue };
            let numbers = |v: &mut Validator, xs: &[f64], span: Span, key: &str| {
                xs.iter().enumerate().all(|(i, &x)| {
                    v.in_range(
                        x,
                        span,
                        || format!("`{key}[{i}]` of a step of {owner}"),
                        limits::FUNCTION_NUMBER,
                    )
                })
            };
            match &f.value {
                FunctionSpec::Linear(c) => {
                    if c.len() != 2 {
                        self.error(
                            f.span,
                            format!("`linear` of a step of {owner} has {} numbers", c.len()),
                            "write `linear = [slope, intercept]`",
                        );
                    }
                    numbers(self, c, f.span, "linear");
                }
                FunctionSpec::Polynomial(c) => {
                    if c.is_empty() || c.len() > limits::MAX_POLYNOMIAL_COEFFICIENTS {
                        self.error(
                            f.span,
                            format!(
                                "`polynomial` of a step of {owner} has {} coefficients",
                                c.len()
                            ),
                            format!(
                                "give 1 to {} coefficients, constant term first",
                                limits::MAX_POLYNOMIAL_COEFFICIENTS
                            ),
                        );
                    }
                    numbers(self, c, f.span, "polynomial");
                }
                FunctionSpec::Spline { x, y } => {
                    let ok =
                        numbers(self, &x.value, x.span, "x") & numbers(self, &y.value, y.span, "y");
                    let n = x.value.len();
                    if !(2..=limits::MAX_SPLINE_KNOTS).contains(&n) {
                        self.error(
                            x.span,
                            format!("the spline of a step of {owner} has {n} knots"),
                            format!("give 2 to {} knots", limits::MAX_SPLINE_KNOTS),
                        );
                    } else if y.value.len() != n {
                        self.error(
                            y.span,
                            format!(
                                "the spline of a step of {owner} has {n} knots `x` but {} values `y`",
                                y.value.len()
                            ),
                            "give one value per knot",
                        );
                    } else if ok
                        && let Some(i) = x
                            .value
                            .windows(2)
                            .position(|w| w[1] <= w[0] || w[1].is_nan())
                    {
                        self.error(
                            x.span,
                            format!(
                                "the knots of the spline of a step of {owner} do not increase at `x[{}]`",
                                i + 1
                            ),
                            "the knots `x` must increase strictly",
                        );
                    }
                }
            }
        }
        if let Some(d) = &j.dofs {
            for (k, n) in d.value.iter().enumerate() {
                if !used.get(k).copied().unwrap_or(true) && !is_placeholder(&n.value) {
                    self.error(
                        n.span,
                        format!("DOF `{}` of {owner} moves no step", n.value),
                        "give it a step (`dof = \"..\"`), or remove it",
                    );
                }
            }
        }
    }

    fn floating_base(&mut self, b: &FloatingBaseSpec) {
        let name = &b.name.value;
        if let Some(t) = &b.translations
            && t.value.len() != 3
        {
            self.error(
                t.span,
                format!(
                    "floating base `{name}` has {}",
                    plural(t.value.len(), "translation DOF", "translation DOFs")
                ),
                "give three, along the ground's X, Y and Z, in that order",
            );
        }
        let Some(axes) = &b.axes else { return };
        match AxisSeq::parse(&axes.value) {
            Ok(seq) if seq.len() != 3 => self.error(
                axes.span,
                format!(
                    "floating base `{name}` has {} (`{seq}`)",
                    plural(seq.len(), "rotation axis", "rotation axes")
                ),
                "a free joint turns about three axes, e.g. `XYZ`",
            ),
            Ok(_) => {
                if let Some(r) = &b.rotations
                    && r.value.len() != 3
                {
                    self.error(
                        r.span,
                        format!(
                            "floating base `{name}` has three rotation axes but {}",
                            plural(r.value.len(), "rotation DOF", "rotation DOFs")
                        ),
                        "give one DOF name per axis, in the order of the axes",
                    );
                }
            }
            Err(_) => self.error(
                axes.span,
                format!(
                    "`{}` of floating base `{name}` is not a rotation sequence",
                    axes.value
                ),
                "three of the upper-case letters X, Y, Z, no axis twice in a row, e.g. `XYZ`",
            ),
        }
    }

    /// A floating phase: the spec has a floating base; its loads are segments, each once.
    fn floating_phase(&mut self, p: &PhaseSpec, cx: &PhaseCx<'_>) -> Option<ResolvedPhase> {
        let pname = &p.name.value;
        let before = self.diagnostics.len();
        if !cx.floating && !cx.ground_joint {
            self.error(
                p.span,
                format!("floating phase `{pname}` needs a floating base"),
                "add `[floating_base]` with `name`, `translations`, `axes` and `rotations`",
            );
        }
        let mut loads = Vec::new();
        let mut seen: HashMap<usize, Span> = HashMap::new();
        for s in p.support.iter().flat_map(|l| l.value.iter()) {
            if is_placeholder(&s.value) {
                continue;
            }
            let Some(&i) = cx.index.get(s.value.as_str()) else {
                let hint = self.did_you_mean(&s.value, cx.segments, "segments");
                self.error(
                    s.span,
                    format!(
                        "load segment `{}` of phase `{pname}` is not a segment",
                        s.value
                    ),
                    hint,
                );
                continue;
            };
            if let Some(&first) = seen.get(&i) {
                self.diagnostics.push(
                    Diagnostic::new(
                        s.span,
                        format!(
                            "segment `{}` is listed twice in the loads of `{pname}`",
                            s.value
                        ),
                    )
                    .with_hint("list each segment once; loads on one segment add up")
                    .with_note(first, "first listed here"),
                );
                continue;
            }
            seen.insert(i, s.span);
            loads.push(i);
        }
        if self.diagnostics.len() != before {
            return None;
        }
        Some(ResolvedPhase {
            kind: PhaseKind::Floating,
            stance: cx.root?,
            supports: loads,
            heel_strike: None,
            cop: CopRule::Total,
        })
    }

    /// A phase's `generate` list: each function once; `forward_dynamics` only in a floating
    /// phase.
    fn generate_list(&mut self, p: &PhaseSpec) {
        let Some(list) = &p.generate else { return };
        let pname = &p.name.value;
        let floating = p
            .kind
            .as_ref()
            .is_some_and(|k| k.value == PhaseKind::Floating);
        let mut seen: HashMap<PhaseFunction, Span> = HashMap::new();
        for f in &list.value {
            if let Some(&first) = seen.get(&f.value) {
                self.diagnostics.push(
                    Diagnostic::new(
                        f.span,
                        format!(
                            "`{}` is listed twice in the `generate` list of phase `{pname}`",
                            f.value.name()
                        ),
                    )
                    .with_hint("list each generated function once")
                    .with_note(first, "first listed here"),
                );
                continue;
            }
            seen.insert(f.value, f.span);
            if f.value.floating_only() && !floating && p.kind.is_some() {
                let what = match f.value {
                    PhaseFunction::ForwardDynamics => "forward dynamics",
                    _ => "distributed method",
                };
                self.error(
                    f.span,
                    format!("stance phase `{pname}` has no {what} to generate"),
                    "the mass matrix, bias, forward dynamics and distributed method belong to a floating phase; a stance phase's optional functions are `vjp`, `frames` and `frames_vjp`",
                );
            }
        }
    }

    fn phase(&mut self, p: &PhaseSpec, cx: &PhaseCx<'_>) -> Option<ResolvedPhase> {
        self.generate_list(p);
        if p.kind
            .as_ref()
            .is_some_and(|k| k.value == PhaseKind::Floating)
        {
            return self.floating_phase(p, cx);
        }
        let pname = &p.name.value;
        let before = self.diagnostics.len();
        // A foot of the phase: exists, is a leaf, is declared in the rollover. Each name is
        // judged once per phase, at its first place.
        let mut judged: HashMap<String, Option<usize>> = HashMap::new();
        let mut foot = |v: &mut Validator, s: &Spanned<String>, role: &str| -> Option<usize> {
            if is_placeholder(&s.value) {
                return None;
            }
            if let Some(&known) = judged.get(&s.value) {
                return known;
            }
            let result = (|| {
                let Some(&i) = cx.index.get(s.value.as_str()) else {
                    let hint = v.did_you_mean(&s.value, cx.leaves, "leaf segments");
                    v.error(
                        s.span,
                        format!("{role} `{}` of phase `{pname}` is not a segment", s.value),
                        hint,
                    );
                    return None;
                };
                if !(cx.is_leaf)(i) {
                    v.error(
                        s.span,
                        format!("{role} `{}` of phase `{pname}` is not a leaf", s.value),
                        "only a most distal segment (a foot) can stand on the ground",
                    );
                    return None;
                }
                if cx.feet.complete && !cx.feet.declared.contains_key(&i) {
                    v.error(
                        s.span,
                        format!(
                            "{role} `{}` of phase `{pname}` has no rollover profile",
                            s.value
                        ),
                        format!("add a `[[rollover.foot]]` with `segment = \"{}\"`", s.value),
                    );
                    return None;
                }
                Some(i)
            })();
            judged.insert(s.value.clone(), result);
            result
        };
        let stance = foot(self, &p.stance, "stance foot");
        let mut supports = Vec::new();
        let mut listed = HashSet::new();
        let mut supports_resolved = p.support.is_some();
        for s in p.support.iter().flat_map(|s| s.value.iter()) {
            match foot(self, s, "supporting foot") {
                Some(i) if !listed.insert(i) => {
                    self.error(
                        s.span,
                        format!(
                            "supporting foot `{}` is listed twice in phase `{pname}`",
                            s.value
                        ),
                        "list each supporting foot once",
                    );
                }
                Some(i) => supports.push(i),
                None => supports_resolved = false,
            }
        }
        // The heel-strike foot is one of the supports: judged as such, not again on its own.
        let heel = p.heel_strike.as_ref().and_then(|h| {
            let listed = p
                .support
                .iter()
                .flat_map(|s| s.value.iter())
                .any(|s| s.value == h.value);
            if listed {
                foot(self, h, "heel-strike foot")
            } else {
                None
            }
        });
        if let (Some(support), Some(_)) = (&p.support, stance)
            && supports_resolved
            && !support.value.is_empty()
            && !support.value.iter().any(|s| s.value == p.stance.value)
        {
            self.error(
                support.span,
                format!(
                    "the stance foot `{}` of phase `{pname}` is not among its supports",
                    p.stance.value
                ),
                "the foot that roots the kinematics is on the ground: list it in `support`",
            );
        }
        if let (Some(kind), Some(support)) = (&p.kind, &p.support) {
            let n = support.value.len();
            match kind.value {
                PhaseKind::SingleStance => {
                    if n != 1 {
                        self.error(
                            support.span,
                            format!("single-stance phase `{pname}` has {}", plural(n, "supporting foot", "supporting feet")),
                            "a single-stance phase has exactly one supporting foot, its stance foot",
                        );
                    }
                    if let Some(h) = &p.heel_strike {
                        self.error(h.span, format!("single-stance phase `{pname}` has a `heel_strike`"), "only a double-stance phase shares the ground reaction between two feet");
                    }
                    if let Some(c) = &p.cop {
                        self.error(c.span, format!("single-stance phase `{pname}` has a `cop` rule"), "only a double-stance phase shares the ground reaction between two feet; its stance foot takes it all");
                    }
                }
                PhaseKind::DoubleStance => {
                    if n != 2 {
                        self.error(
                            support.span,
                            format!(
                                "double-stance phase `{pname}` has {}, not two",
                                plural(n, "supporting foot", "supporting feet")
                            ),
                            "list both feet: `support = [\"right_foot\", \"left_foot\"]`",
                        );
                    }
                    match &p.heel_strike {
                        None => self.error(
                            p.span,
                            format!("double-stance phase `{pname}` has no `heel_strike`"),
                            "name the foot that has just landed; its share of the ground reaction rises with STA",
                        ),
                                                Some(h) if supports_resolved && !is_placeholder(&h.value) && !support.value.iter().any(|s| s.value == h.value) => self.error(
                            h.span,
                            format!("heel-strike foot `{}` of phase `{pname}` is not among its supports", h.value),
                            {
                                let names: Vec<&str> = support.value.iter().map(|s| s.value.as_str()).collect();
                                match closest(&h.value, names.iter().copied()) {
                                    Some(c) => format!("did you mean `{c}`? the heel-strike foot is one of the supporting feet"),
                                    None => "the heel-strike foot is one of the supporting feet".to_string(),
                                }
                            },
                        ),
                        Some(_) => {}
                    }
                }
                PhaseKind::Floating => unreachable!("judged by floating_phase"),
            }
        }
        if let Some(c) = p.cop.as_ref().filter(|c| c.value == CopRule::ContactPoints) {
            // Each foot's contact point is its rocker's lowest point.
            for &s in &supports {
                if let Some(AnkleProfile::Polynomial { .. }) = cx.feet.profiles.get(&s) {
                    self.error(
                        c.span,
                        format!(
                            "`cop = \"contact_points\"` in phase `{pname}` needs a rocker under each foot; `{}` has a polynomial profile",
                            cx.segments[s]
                        ),
                        "a foot's contact point is its rocker's lowest point: give it `rocker = { radius, centre }`, or use `cop = \"total\"`",
                    );
                }
            }
        }
        if self.diagnostics.len() != before {
            return None;
        }
        let stance = stance?;
        supports.sort_by_key(|&s| s != stance); // the stance foot first
        Some(ResolvedPhase {
            kind: p.kind.as_ref()?.value,
            stance,
            supports,
            heel_strike: heel,
            cop: p.cop.as_ref().map_or(CopRule::Total, |c| c.value),
        })
    }
}

struct Tree {
    parent: Vec<Option<usize>>,
    root: Option<usize>,
}

/// The rollover feet: every resolved `[[rollover.foot]]` segment, and the valid profiles.
struct Feet {
    declared: HashMap<usize, Span>,
    profiles: HashMap<usize, AnkleProfile>,
    /// Every entry named a known segment (otherwise phases are not told their feet lack one).
    complete: bool,
}

struct PhaseCx<'a> {
    index: &'a HashMap<&'a str, usize>,
    leaves: &'a [&'a str],
    is_leaf: &'a dyn Fn(usize) -> bool,
    feet: &'a Feet,
    /// Every segment's name, for hints.
    segments: &'a [&'a str],
    /// Whether the spec has a `[floating_base]`.
    floating: bool,
    /// Whether the root segment has a (general) joint to the ground.
    ground_joint: bool,
    root: Option<usize>,
}

/// The model from a spec that passed every check.
fn build(spec: &Spec, r: &Resolved) -> Model {
    let segs = &spec.segments;
    let names: Vec<&str> = segs.iter().map(|s| s.name.value.as_str()).collect();
    let mut children: Vec<Vec<usize>> = vec![Vec::new(); segs.len()];
    for (c, p) in r.parent.iter().enumerate() {
        if let Some(p) = *p {
            children[p].push(c);
        }
    }
    for c in &mut children {
        c.sort_by_key(|&c| names[c]);
    }
    // Canonical order: depth first from the root, children by name (iterative: a chain of any
    // depth does not overflow the stack).
    let mut order = Vec::with_capacity(segs.len());
    let mut stack = vec![r.root];
    while let Some(i) = stack.pop() {
        order.push(i);
        stack.extend(children[i].iter().rev());
    }
    let mut new_id = vec![0; segs.len()];
    for (n, &o) in order.iter().enumerate() {
        new_id[o] = n;
    }
    let rollover_dof = spec
        .rollover
        .as_ref()
        .map(|r| r.dof.value.clone())
        .unwrap_or_default();
    let mut dofs = vec![Dof {
        name: rollover_dof,
        owner: DofOwner::Rollover,
    }];
    let floating = spec.floating_base.as_ref().map(|b| {
        let first_dof = dofs.len();
        let names = [&b.translations, &b.rotations]
            .into_iter()
            .flatten()
            .flat_map(|l| l.value.iter());
        for (index, d) in names.enumerate() {
            dofs.push(Dof {
                name: d.value.clone(),
                owner: DofOwner::Floating { index },
            });
        }
        FloatingBase {
            name: b.name.value.clone(),
            rotation: b
                .axes
                .as_ref()
                .and_then(|a| AxisSeq::parse(&a.value).ok())
                .expect("checked"),
            first_dof,
        }
    });
    let mut segments = Vec::with_capacity(segs.len());
    let mut general_joints = Vec::new();
    let mut splines = Vec::new();
    for (n, &o) in order.iter().enumerate() {
        let s = &segs[o];
        let joint = s.joint.as_ref().map(|j| {
            let first_dof = dofs.len();
            if let Some(g) = &j.general {
                let names: Vec<&str> = j
                    .dofs
                    .iter()
                    .flat_map(|d| d.value.iter())
                    .map(|d| d.value.as_str())
                    .collect();
                for (axis, d) in names.iter().enumerate() {
                    dofs.push(Dof {
                        name: d.to_string(),
                        owner: DofOwner::Joint { segment: n, axis },
                    });
                }
                let index = general_joints.len();
                general_joints.push(general_joint(g, &names, &mut splines));
                return Joint {
                    name: j.name.value.clone(),
                    kind: JointKind::General {
                        index,
                        dofs: names.len(),
                    },
                    origin: fixed3([0.0; 3]),
                    first_dof,
                };
            }
            let axes = j
                .axes
                .as_ref()
                .and_then(|a| AxisSeq::parse(&a.value).ok())
                .expect("checked");
            for (axis, d) in j.dofs.iter().flat_map(|d| d.value.iter()).enumerate() {
                dofs.push(Dof {
                    name: d.value.clone(),
                    owner: DofOwner::Joint { segment: n, axis },
                });
            }
            Joint {
                name: j.name.value.clone(),
                kind: JointKind::Rotation(axes),
                origin: fixed3(j.origin.value),
                first_dof,
            }
        });
        segments.push(Segment {
            name: s.name.value.clone(),
            parent: r.parent[o].map(|p| new_id[p]),
            children: children[o].iter().map(|&c| new_id[c]).collect(),
            mass: Value::Fixed(s.mass.value),
            com: fixed3(s.com.value),
            inertia: inertia_matrix(&s.inertia.value).map(fixed3),
            joint,
            span: s.span,
        });
    }
    let mut feet: Vec<FootRollover> = r
        .profiles
        .iter()
        .map(|(&fi, profile)| FootRollover {
            segment: new_id[fi],
            profile: profile.clone(),
        })
        .collect();
    feet.sort_by_key(|f| f.segment);
    let phases = spec
        .phases
        .iter()
        .zip(&r.phases)
        .map(|(p, rp)| Phase {
            name: p.name.value.clone(),
            kind: rp.kind,
            stance: new_id[rp.stance],
            supports: rp.supports.iter().map(|&s| new_id[s]).collect(),
            heel_strike: rp.heel_strike.map(|h| new_id[h]),
            cop: rp.cop,
            functions: p.generate.as_ref().map_or(PhaseFunctions::ALL, |g| {
                PhaseFunctions::of(g.value.iter().map(|f| f.value))
            }),
        })
        .collect();
    let gravity = spec.gravity.as_ref().map_or([0.0, 0.0, -9.81], |g| g.value);
    Model {
        name: spec.name.value.clone(),
        gravity,
        ground_frame: spec
            .ground_frame
            .as_ref()
            .map_or(GroundFrame::of_gravity(gravity), |g| g.value),
        body: spec.body.as_ref().map(|b| Body {
            mass: b.mass.value,
            height: b.height.value,
        }),
        segments,
        dofs,
        rollover: Rollover { dof: 0, feet },
        floating,
        phases,
        params: Vec::new(),
        general_joints,
        splines,
    }
}

/// A validated general joint's model: frames, unit axes, functions (splines into `splines`).
fn general_joint(
    g: &crate::spec::GeneralJointSpec,
    dofs: &[&str],
    splines: &mut Vec<Spline>,
) -> GeneralJoint {
    use crate::spec::{FunctionSpec, StepKindSpec};
    let frame = |f: &Option<crate::spec::FrameSpec>| {
        f.as_ref().map_or(Frame::IDENTITY, |f| {
            Frame::from_xyz_angles(f.origin.value, f.orientation.value)
        })
    };
    let steps = g
        .steps
        .iter()
        .map(|st| {
            let a = st.axis.value;
            let norm = (a[0] * a[0] + a[1] * a[1] + a[2] * a[2]).sqrt();
            let axis = if norm == 1.0 { a } else { a.map(|x| x / norm) };
            let scale = st.scale.as_ref().map_or(1.0, |s| s.value);
            let amount = match &st.dof {
                None => Amount::Constant(st.value.as_ref().map_or(0.0, |v| v.value) * scale),
                Some(d) => {
                    let dof = dofs.iter().position(|n| *n == d.value).expect("checked");
                    let function = match st.function.as_ref().map(|f| &f.value) {
                        None if scale == 1.0 => Function::Identity,
                        None => Function::Linear {
                            slope: scale,
                            intercept: 0.0,
                        },
                        Some(FunctionSpec::Linear(c)) => Function::Linear {
                            slope: c[0] * scale,
                            intercept: c[1] * scale,
                        },
                        Some(FunctionSpec::Polynomial(c)) => {
                            Function::Polynomial(c.iter().map(|x| x * scale).collect())
                        }
                        Some(FunctionSpec::Spline { x, y }) => {
                            splines.push(Spline::new(&x.value, &y.value).expect("checked"));
                            Function::Spline {
                                index: splines.len() - 1,
                                scale,
                            }
                        }
                    };
                    Amount::Dof { dof, function }
                }
            };
            Step {
                kind: match st.kind {
                    StepKindSpec::Rotate => StepKind::Rotation,
                    StepKindSpec::Translate => StepKind::Translation,
                },
                axis,
                amount,
            }
        })
        .collect();
    GeneralJoint {
        parent_frame: frame(&g.frame),
        child_frame: frame(&g.child_frame),
        steps,
        dofs: dofs.len(),
    }
}

fn fixed3(v: [f64; 3]) -> Value3 {
    v.map(Value::Fixed)
}

/// The span of the `at`-th character inside a string value (after its opening quote), when the
/// string is written literally; otherwise the whole value.
fn letter_span(s: &Spanned<String>, at: usize) -> Span {
    let start = s.span.start + 1 + s.value.chars().take(at).map(char::len_utf8).sum::<usize>();
    let len = s.value.chars().nth(at).map_or(1, char::len_utf8);
    // Written literally between two quotes: escapes would make the source longer.
    if s.span.end - s.span.start == s.value.len() + 2 {
        Span::new(start, start + len)
    } else {
        s.span
    }
}

fn inertia_matrix(i: &InertiaSpec) -> [[f64; 3]; 3] {
    match *i {
        InertiaSpec::Principal([a, b, c]) => [[a, 0.0, 0.0], [0.0, b, 0.0], [0.0, 0.0, c]],
        InertiaSpec::Full(m) => m,
    }
}
