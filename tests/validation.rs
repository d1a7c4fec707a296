//! Validation of skeleton specs: every structural mistake is reported once, at its place, with a
//! hint, and every mistake of a file is reported in one pass.
//!
//! Each test starts from `BASE`, a valid minimal walker (a pelvis with two legs of thigh and
//! foot, a rollover section with both feet, one double- and one single-stance phase), makes
//! exactly one mistake by replacing one unique piece of text, and checks the diagnostics: how
//! many, their messages, their hints and the line and column of their spans. Expected places are
//! computed from the text itself (by finding the offending token), independently of the library's
//! own line/column code, and a few are also written out literally.
//!
//! A diagnostic about a duplicated name points at the later place and carries a note at the
//! first; every other diagnostic carries no note, and `check` verifies both.

use gaitgen::SpecErrors;
use gaitgen::diagnostics::Diagnostic;

const ORIGIN: &str = "spec.toml";

const BASE: &str = r#"name = "walker"

[[segment]]
name = "pelvis"
mass = 10.0
com = [0.0, 0.0, 0.1]
inertia = [0.1, 0.09, 0.08]

[[segment]]
name = "r_thigh"
parent = "pelvis"
mass = 7.0
com = [0.0, 0.0, -0.2]
inertia = [0.11, 0.1, 0.02]
joint = { name = "r_hip", axes = "XYZ", origin = [0.1, 0.0, -0.1], dofs = ["r_hip_x", "r_hip_y", "r_hip_z"] }

[[segment]]
name = "r_foot"
parent = "r_thigh"
mass = 1.0
com = [0.0, 0.05, -0.03]
inertia = [0.004, 0.001, 0.0042]
joint = { name = "r_ankle", axes = "X", origin = [0.0, 0.0, -0.8], dofs = ["r_ankle_x"] }

[[segment]]
name = "l_thigh"
parent = "pelvis"
mass = 7.1
com = [0.0, 0.0, -0.21]
inertia = [0.12, 0.1, 0.03]
joint = { name = "l_hip", axes = "XY", origin = [-0.1, 0.0, -0.1], dofs = ["l_hip_x", "l_hip_y"] }

[[segment]]
name = "l_foot"
parent = "l_thigh"
mass = 1.1
com = [0.0, 0.06, -0.03]
inertia = [0.005, 0.002, 0.0051]
joint = { name = "l_ankle", axes = "ZX", origin = [0.0, 0.0, -0.81], dofs = ["l_ankle_z", "l_ankle_x"] }

[rollover]
dof = "roll"

[[rollover.foot]]
segment = "r_foot"
rocker = { radius = 0.3, centre = [0.0, 0.05, 0.2] }

[[rollover.foot]]
segment = "l_foot"
polynomial = { x = [0.0], y = [0.0, -0.3], z = [0.08, 0.01] }

[[phase]]
name = "double"
kind = "double_stance"
stance = "r_foot"
support = ["r_foot", "l_foot"]
heel_strike = "r_foot"

[[phase]]
name = "single"
kind = "single_stance"
stance = "r_foot"
support = ["r_foot"]
"#;

/// A third leaf hanging on the pelvis, without a rollover profile; inserted by `with_cane`.
const CANE: &str = r#"[[segment]]
name = "cane"
parent = "pelvis"
mass = 0.5
com = [0.0, 0.0, -0.4]
inertia = [0.01, 0.01, 0.001]
joint = { name = "grip", axes = "Y", origin = [0.2, 0.0, 0.0], dofs = ["grip_y"] }

"#;

// ---------------------------------------------------------------------------------------------
// Helpers.

/// `text` with the one occurrence of `from` replaced by `to`; fails if `from` is not unique.
fn edit(text: &str, from: &str, to: &str) -> String {
    let n = text.matches(from).count();
    assert_eq!(n, 1, "`{from}` occurs {n} times in the text to edit");
    text.replacen(from, to, 1)
}

/// `BASE` with one edit.
fn base_with(from: &str, to: &str) -> String {
    edit(BASE, from, to)
}

/// `text` with more segments declared just before `[rollover]`.
fn with_segments(text: &str, segments: &str) -> String {
    edit(text, "[rollover]\n", &format!("{segments}[rollover]\n"))
}

/// `BASE` with the `cane` segment.
fn with_cane() -> String {
    with_segments(BASE, CANE)
}

/// `text` with a rollover foot entry added after the existing ones (before the phases).
fn with_foot(text: &str, foot: &str) -> String {
    let at = text.find("[[phase]]").expect("the text has phases");
    format!("{}{foot}\n{}", &text[..at], &text[at..])
}

/// The line and column (from 1, columns in characters) of a byte offset, computed here without
/// the library.
fn line_col(text: &str, offset: usize) -> (usize, usize) {
    let before = &text[..offset];
    let line = 1 + before.bytes().filter(|&b| b == b'\n').count();
    let line_start = before.rfind('\n').map_or(0, |i| i + 1);
    (line, 1 + before[line_start..].chars().count())
}

/// `spec.toml:LINE:COL` of a byte offset.
fn place(text: &str, offset: usize) -> String {
    let (l, c) = line_col(text, offset);
    format!("{ORIGIN}:{l}:{c}")
}

/// The byte offset of the `n`-th (from 0) occurrence of `needle`.
fn find_nth(text: &str, needle: &str, n: usize) -> usize {
    text.match_indices(needle)
        .nth(n)
        .unwrap_or_else(|| panic!("`{needle}` does not occur {} times", n + 1))
        .0
}

/// The byte offset of the only occurrence of `needle`.
fn find1(text: &str, needle: &str) -> usize {
    let n = text.matches(needle).count();
    assert_eq!(n, 1, "`{needle}` occurs {n} times; make the needle unique");
    find_nth(text, needle, 0)
}

/// `spec.toml:L:C` of the only occurrence of `needle`.
fn at(text: &str, needle: &str) -> String {
    place(text, find1(text, needle))
}

/// `spec.toml:L:C` of the `n`-th occurrence of `needle`.
fn at_nth(text: &str, needle: &str, n: usize) -> String {
    place(text, find_nth(text, needle, n))
}

/// `spec.toml:L:C` of byte `k` inside the `n`-th occurrence of `needle`.
fn at_nth_in(text: &str, needle: &str, n: usize, k: usize) -> String {
    place(text, find_nth(text, needle, n) + k)
}

/// `spec.toml:L:C` of byte `k` inside the only occurrence of `needle`.
fn at_in(text: &str, needle: &str, k: usize) -> String {
    place(text, find1(text, needle) + k)
}

/// What a hint must be.
#[derive(Clone, Copy, Debug)]
enum Hint {
    /// Some hint, whatever it says.
    Present,
    /// A hint containing this text.
    Contains(&'static str),
    /// Exactly this hint.
    Is(&'static str),
    /// Not checked (the reader's type errors carry no hint today).
    Any,
}

/// One expected diagnostic: where it points, words its message contains, and its hint.
#[derive(Clone, Debug)]
struct Expect {
    at: String,
    words: Vec<&'static str>,
    hint: Hint,
    /// `spec.toml:L:C` of the expected note ("first used here"); `None`: the diagnostic has no
    /// note.
    note: Option<String>,
}

fn expect(at: String, words: &[&'static str]) -> Expect {
    Expect {
        at,
        words: words.to_vec(),
        hint: Hint::Present,
        note: None,
    }
}

impl Expect {
    fn hint(mut self, h: &'static str) -> Expect {
        self.hint = Hint::Contains(h);
        self
    }
    fn hint_is(mut self, h: &'static str) -> Expect {
        self.hint = Hint::Is(h);
        self
    }
    fn any_hint(mut self) -> Expect {
        self.hint = Hint::Any;
        self
    }
    /// The diagnostic has the note "first used here" at `at`.
    fn first_used_at(mut self, at: String) -> Expect {
        self.note = Some(at);
        self
    }
}

/// Loads `text`, which must fail.
fn errors(text: &str) -> SpecErrors {
    match gaitgen::load_spec(ORIGIN, text) {
        Ok(_) => panic!("the spec loaded, but it has a mistake:\n{text}"),
        Err(e) => e,
    }
}

fn dump(e: &SpecErrors) -> String {
    let mut out = String::new();
    for (line, d) in e.summary_lines().iter().zip(&e.diagnostics) {
        out.push_str(&format!("  {line}\n      hint: {:?}\n", d.hint));
        if let Some((span, note)) = &d.note {
            out.push_str(&format!(
                "      note: {}: {note}\n",
                e.source().locate(Some(*span))
            ));
        }
    }
    out
}

fn check_one(e: &SpecErrors, i: usize, d: &Diagnostic, x: &Expect) {
    let got_at = e.source().locate(d.span);
    assert_eq!(
        got_at,
        x.at,
        "diagnostic {i} points at the wrong place: `{}`\nall:\n{}",
        d.message,
        dump(e)
    );
    for w in &x.words {
        assert!(
            d.message.contains(w),
            "diagnostic {i} `{}` lacks `{w}`\nall:\n{}",
            d.message,
            dump(e)
        );
    }
    let hint = d.hint.as_deref();
    let ok = match x.hint {
        Hint::Present => hint.is_some_and(|h| !h.trim().is_empty()),
        Hint::Contains(w) => hint.is_some_and(|h| h.contains(w)),
        Hint::Is(w) => hint == Some(w),
        Hint::Any => true,
    };
    assert!(
        ok,
        "diagnostic {i} `{}` has hint {hint:?}, expected {:?}\nall:\n{}",
        d.message,
        x.hint,
        dump(e)
    );
    let note = d
        .note
        .as_ref()
        .map(|(span, text)| (e.source().locate(Some(*span)), text.as_str()));
    let expected_note = x.note.as_ref().map(|at| (at.clone(), "first used here"));
    assert_eq!(
        note,
        expected_note,
        "diagnostic {i} `{}` has the wrong note\nall:\n{}",
        d.message,
        dump(e)
    );
    assert_eq!(
        e.summary_lines()[i],
        format!("{}: {}", x.at, d.message),
        "summary line {i}"
    );
}

/// Loads `text` and checks that exactly the `expected` diagnostics come out, in this order.
fn check(text: &str, expected: &[Expect]) -> SpecErrors {
    let e = errors(text);
    assert_eq!(
        e.diagnostics.len(),
        expected.len(),
        "expected {} diagnostic(s), got:\n{}",
        expected.len(),
        dump(&e)
    );
    for (i, (d, x)) in e.diagnostics.iter().zip(expected).enumerate() {
        check_one(&e, i, d, x);
    }
    e
}

/// Loads `text` and checks that its first diagnostic is `expected` (the exact set is checked by a
/// companion test with `check`).
fn check_first(text: &str, expected: &Expect) -> SpecErrors {
    let e = errors(text);
    let d = e.diagnostics.first().expect("at least one diagnostic");
    check_one(&e, 0, d, expected);
    e
}

fn load_ok(origin: &str, text: &str) -> gaitgen::Model {
    gaitgen::load_spec(origin, text).unwrap_or_else(|e| panic!("{origin} does not load:\n{e}"))
}

// ---------------------------------------------------------------------------------------------
// The valid specs.

#[test]
fn the_base_spec_is_valid() {
    let m = load_ok(ORIGIN, BASE);
    assert_eq!(m.segments.len(), 5);
    // The rollover DOF and 3 + 1 + 2 + 2 joint DOFs.
    assert_eq!(m.dofs.len(), 9);
    assert_eq!(m.phases.len(), 2);
    assert_eq!(m.rollover.feet.len(), 2);
    assert!(load_ok(ORIGIN, &with_cane()).segment_id("cane").is_some());
}

#[test]
fn every_valid_model_in_the_repository_loads_without_diagnostics() {
    let root = env!("CARGO_MANIFEST_DIR");
    let mut paths: Vec<std::path::PathBuf> = std::fs::read_dir(format!("{root}/tests/models"))
        .expect("tests/models exists")
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|x| x == "toml"))
        .collect();
    paths.sort();
    assert!(paths.len() >= 3, "{paths:?}");
    paths.push(format!("{root}/generated-model/skeleton.toml").into());
    for path in paths {
        let text = std::fs::read_to_string(&path).unwrap();
        let shown = path.display().to_string();
        let m = load_ok(&shown, &text);
        assert!(m.segments[0].parent.is_none(), "{shown}");
        let joint_dofs: usize = m.joints().map(|(_, j)| j.kind.dof_count()).sum();
        let floating_dofs = if m.floating.is_some() { 6 } else { 0 };
        assert_eq!(m.dofs.len(), 1 + floating_dofs + joint_dofs, "{shown}");
        assert!(gaitgen::load_spec_file(&path).is_ok(), "{shown}");
    }
}

#[test]
fn the_line_column_helper_agrees_with_the_library() {
    let text = base_with("name = \"pelvis\"\n", "name = \"pelvis\" # Hüfte, bassin\n");
    let src = gaitgen::diagnostics::Source::new(ORIGIN, &text);
    for (offset, _) in text.char_indices() {
        let lc = src.line_col(offset);
        assert_eq!(
            (lc.line, lc.column),
            line_col(&text, offset),
            "offset {offset}"
        );
    }
}

// ---------------------------------------------------------------------------------------------
// Parents and the tree.

#[test]
fn unknown_parent_with_a_typo_suggests_the_segment() {
    let text = base_with(
        r#"parent = "pelvis"
mass = 7.0"#,
        r#"parent = "pelvsi"
mass = 7.0"#,
    );
    check(
        &text,
        &[expect(
            at(&text, r#""pelvsi""#),
            &["unknown parent `pelvsi`", "segment `r_thigh`"],
        )
        .hint_is("did you mean `pelvis`?")],
    );
    // Line 11, column 10: the opening quote of the value.
    assert_eq!(at(&text, r#""pelvsi""#), "spec.toml:11:10");
}

#[test]
fn unknown_parent_far_from_every_name_lists_the_segments() {
    let text = base_with(r#"parent = "r_thigh""#, r#"parent = "shinbone""#);
    check(
        &text,
        &[expect(
            at(&text, r#""shinbone""#),
            &["unknown parent `shinbone`", "segment `r_foot`"],
        )
        .hint_is("the segments are: pelvis, r_thigh, r_foot, l_thigh, l_foot")],
    );
}

#[test]
fn the_ground_as_a_parent_explains_that_the_ground_is_implicit() {
    let text = base_with(r#"parent = "r_thigh""#, r#"parent = "ground""#);
    check(
        &text,
        &[
            expect(at(&text, r#""ground""#), &["unknown parent `ground`"])
                .hint("the root segment has no parent"),
        ],
    );
}

#[test]
fn a_segment_that_is_its_own_parent() {
    let text = base_with(r#"parent = "r_thigh""#, r#"parent = "r_foot""#);
    check(
        &text,
        &[expect(
            at_in(&text, r#"parent = "r_foot""#, 9),
            &["segment `r_foot` is its own parent"],
        )
        .hint("proximal")],
    );
    assert_eq!(at_in(&text, r#"parent = "r_foot""#, 9), "spec.toml:19:10");
}

#[test]
fn a_two_cycle_disconnected_from_the_root() {
    let text = with_segments(
        BASE,
        r#"[[segment]]
name = "a"
parent = "b"
mass = 1.0
com = [0.0, 0.0, 0.0]
inertia = [0.1, 0.1, 0.1]
joint = { name = "ja", axes = "X", origin = [0.0, 0.0, 0.0], dofs = ["qa"] }

[[segment]]
name = "b"
parent = "a"
mass = 1.0
com = [0.0, 0.0, 0.0]
inertia = [0.1, 0.1, 0.1]
joint = { name = "jb", axes = "X", origin = [0.0, 0.0, 0.0], dofs = ["qb"] }

"#,
    );
    check(
        &text,
        &[expect(
            at_in(&text, r#"parent = "b""#, 9),
            &["the parents form a cycle: a -> b -> a"],
        )
        .hint("break the cycle")],
    );
}

#[test]
fn a_three_cycle_is_reported_once() {
    let seg = |name: &str, parent: &str| {
        format!(
            "[[segment]]\nname = \"{name}\"\nparent = \"{parent}\"\nmass = 1.0\ncom = [0.0, 0.0, 0.0]\n\
             inertia = [0.1, 0.1, 0.1]\njoint = {{ name = \"j{name}\", axes = \"Y\", origin = [0.0, 0.0, 0.0], dofs = [\"q{name}\"] }}\n\n"
        )
    };
    let text = with_segments(
        BASE,
        &format!("{}{}{}", seg("a", "b"), seg("b", "c"), seg("c", "a")),
    );
    check(
        &text,
        &[expect(
            at_in(&text, "parent = \"b\"", 9),
            &["the parents form a cycle: a -> b -> c -> a"],
        )
        .hint("break the cycle")],
    );
}

#[test]
fn a_second_root() {
    let text = with_segments(
        BASE,
        "[[segment]]\nname = \"stick\"\nmass = 0.5\ncom = [0.0, 0.0, 0.0]\ninertia = [0.01, 0.01, 0.01]\n\n",
    );
    check(
        &text,
        &[expect(
            at(&text, r#""stick""#),
            &["segment `stick` is a second root", "`pelvis` is the first"],
        )
        .hint("exactly one segment has no `parent`")],
    );
}

#[test]
fn no_root_at_all() {
    // The pelvis hangs on the left thigh: every segment has a parent, and pelvis <-> l_thigh is
    // a cycle.
    let text = base_with(
        "name = \"pelvis\"\n",
        "name = \"pelvis\"\nparent = \"l_thigh\"\njoint = { name = \"lumbar\", axes = \"X\", origin = [0.0, 0.0, 0.0], dofs = [\"lumbar_x\"] }\n",
    );
    check(
        &text,
        &[
            expect(
                "spec.toml:1:1".into(),
                &["no root", "every segment has a parent"],
            )
            .hint("exactly one segment"),
            expect(
                at_nth_in(&text, "parent = \"l_thigh\"", 0, 9),
                &["the parents form a cycle: pelvis -> l_thigh -> pelvis"],
            )
            .hint("break the cycle"),
        ],
    );
}

// ---------------------------------------------------------------------------------------------
// Duplicate names.

#[test]
fn duplicate_segment_names() {
    let text = with_segments(
        BASE,
        "[[segment]]\nname = \"r_thigh\"\nparent = \"pelvis\"\nmass = 0.5\ncom = [0.0, 0.0, 0.0]\n\
         inertia = [0.01, 0.01, 0.01]\njoint = { name = \"extra\", axes = \"Z\", origin = [0.0, 0.0, 0.0], dofs = [\"extra_z\"] }\n\n",
    );
    check(
        &text,
        &[expect(
            at_nth_in(&text, r#"name = "r_thigh""#, 1, 7),
            &["duplicate segment name `r_thigh`"],
        )
        .hint_is("every segment needs its own name")
        .first_used_at(at_nth_in(&text, r#"name = "r_thigh""#, 0, 7))],
    );
}

#[test]
fn duplicate_joint_names() {
    let text = base_with(r#"name = "l_hip""#, r#"name = "r_hip""#);
    check(
        &text,
        &[expect(
            place(&text, find_nth(&text, r#""r_hip""#, 1)),
            &["duplicate joint name `r_hip`"],
        )
        .hint_is("every joint needs its own name")
        .first_used_at(at_nth(&text, r#""r_hip""#, 0))],
    );
}

#[test]
fn duplicate_dof_names() {
    let text = base_with(r#""l_hip_x""#, r#""r_hip_x""#);
    check(
        &text,
        &[expect(
            place(&text, find_nth(&text, r#""r_hip_x""#, 1)),
            &["duplicate DOF name `r_hip_x`"],
        )
        .hint_is("every DOF needs its own name")
        .first_used_at(at_nth(&text, r#""r_hip_x""#, 0))],
    );
}

#[test]
fn a_joint_dof_with_the_name_of_the_rollover_dof() {
    // The DOF names are ordered by their place in the file: the joint's DOF (line 23) comes
    // first, the rollover DOF (line 42) is the duplicate.
    let text = base_with(r#""r_ankle_x""#, r#""roll""#);
    check(
        &text,
        &[expect(
            at_nth(&text, r#""roll""#, 1),
            &["duplicate DOF name `roll`"],
        )
        .hint_is("every DOF needs its own name")
        .first_used_at(at_nth(&text, r#""roll""#, 0))],
    );
    assert_eq!(at_nth(&text, r#""roll""#, 0), "spec.toml:23:76");
    assert_eq!(at_nth(&text, r#""roll""#, 1), "spec.toml:42:7");
}

#[test]
fn a_dof_name_used_three_times_is_reported_at_the_second_and_third() {
    let text = base_with(r#""l_hip_x", "l_hip_y""#, r#""r_hip_x", "r_hip_x""#);
    let first = at_nth(&text, r#""r_hip_x""#, 0);
    check(
        &text,
        &[
            expect(
                at_nth(&text, r#""r_hip_x""#, 1),
                &["duplicate DOF name `r_hip_x`"],
            )
            .first_used_at(first.clone()),
            expect(
                at_nth(&text, r#""r_hip_x""#, 2),
                &["duplicate DOF name `r_hip_x`"],
            )
            .first_used_at(first),
        ],
    );
}

#[test]
fn duplicate_phase_names() {
    let text = base_with(r#"name = "single""#, r#"name = "double""#);
    check(
        &text,
        &[expect(
            place(&text, find_nth(&text, r#""double""#, 1)),
            &["duplicate phase name `double`"],
        )
        .hint_is("every phase needs its own name")
        .first_used_at(at_nth(&text, r#""double""#, 0))],
    );
}

// ---------------------------------------------------------------------------------------------
// Joint axes.

#[test]
fn unknown_axis_letter_points_at_the_letter() {
    let text = base_with(r#"axes = "XY""#, r#"axes = "XQ""#);
    let e = check(
        &text,
        &[expect(
            at_in(&text, r#""XQ""#, 2),
            &["unknown axis letter `Q`", "`XQ`", "joint `l_hip`"],
        )
        .hint("upper-case letters X, Y and Z")],
    );
    assert_eq!(at_in(&text, r#""XQ""#, 2), "spec.toml:31:36");
    // The caret is one character wide, under the Q.
    let shown = e.to_string();
    let line = text.lines().nth(30).unwrap();
    assert!(
        shown.contains(&format!("31 | {line}\n   | {}^\n", " ".repeat(35))),
        "{shown}"
    );
}

#[test]
fn lower_case_axis_letters_are_unknown() {
    let text = base_with(r#"axes = "XY""#, r#"axes = "xY""#);
    check(
        &text,
        &[expect(at_in(&text, r#""xY""#, 1), &["unknown axis letter `x`"]).hint("upper-case")],
    );
}

#[test]
fn axis_letter_columns_count_characters_not_bytes() {
    let text = base_with(r#"axes = "XY""#, r#"axes = "éQ""#);
    check(
        &text,
        &[
            expect(at_in(&text, r#""éQ""#, 1), &["unknown axis letter `é`"]).hint("upper-case"),
            // 'é' is two bytes but one column: the Q is at byte 3 of the value, column 2 after
            // the quote.
            expect(at_in(&text, r#""éQ""#, 3), &["unknown axis letter `Q`"]).hint("upper-case"),
        ],
    );
    assert_eq!(at_in(&text, r#""éQ""#, 3), "spec.toml:31:36");
}

#[test]
fn more_than_three_axes() {
    let text = base_with(r#"axes = "XYZ""#, r#"axes = "XYZX""#);
    check(
        &text,
        &[expect(
            at(&text, r#""XYZX""#),
            &["joint `r_hip` has 4 axes", "at most 3"],
        )
        .hint("three Euler angles")],
    );
}

#[test]
fn the_same_axis_twice_in_a_row_points_at_the_second() {
    let text = base_with(r#"axes = "XYZ""#, r#"axes = "XXZ""#);
    check(
        &text,
        &[expect(
            at_in(&text, r#""XXZ""#, 2),
            &["axis X twice in a row", "`XXZ`", "joint `r_hip`"],
        )
        .hint("merge them")],
    );
    assert_eq!(at_in(&text, r#""XXZ""#, 2), "spec.toml:15:36");
}

#[test]
fn empty_axes() {
    let text = base_with(r#"axes = "X""#, r#"axes = """#);
    check(
        &text,
        &[expect(
            at_in(&text, r#"axes = """#, 7),
            &["joint `r_ankle` has no axes"],
        )
        .hint("1 to 3 of X, Y, Z")],
    );
}

#[test]
fn joint_axes_that_are_not_a_string() {
    let text = base_with(r#"axes = "X""#, "axes = 3");
    check(
        &text,
        &[expect(
            at_in(&text, "axes = 3", 7),
            &["`axes` must be a string, found an integer"],
        )
        .any_hint()],
    );
    assert_eq!(at_in(&text, "axes = 3", 7), "spec.toml:23:36");
}

#[test]
fn too_many_dof_names_for_the_axes() {
    let text = base_with(
        r#"dofs = ["r_ankle_x"]"#,
        r#"dofs = ["r_ankle_x", "r_ankle_y"]"#,
    );
    check(
        &text,
        &[expect(
            at(&text, r#"["r_ankle_x", "r_ankle_y"]"#),
            &["joint `r_ankle` has 1 axis (`X`) but 2 DOF names"],
        )
        .hint("one DOF name per axis")],
    );
}

#[test]
fn wrong_number_of_dof_names_for_the_axes() {
    let text = base_with(
        r#"dofs = ["r_hip_x", "r_hip_y", "r_hip_z"]"#,
        r#"dofs = ["r_hip_x", "r_hip_y"]"#,
    );
    check(
        &text,
        &[expect(
            at(&text, r#"["r_hip_x", "r_hip_y"]"#),
            &["joint `r_hip` has 3 axes (`XYZ`) but 2 DOF names"],
        )
        .hint("one DOF name per axis")],
    );
}

// ---------------------------------------------------------------------------------------------
// Masses.

fn r_foot_mass(value: &str) -> String {
    base_with("mass = 1.0\n", &format!("mass = {value}\n"))
}

#[test]
fn zero_mass() {
    let text = r_foot_mass("0.0");
    check(
        &text,
        &[expect(
            at_in(&text, "mass = 0.0\n", 7),
            &["mass of segment `r_foot` is zero"],
        )
        .hint("must be positive")],
    );
    assert_eq!(at_in(&text, "mass = 0.0\n", 7), "spec.toml:20:8");
}

#[test]
fn negative_mass() {
    let text = r_foot_mass("-1.5");
    check(
        &text,
        &[expect(
            at(&text, "-1.5"),
            &["mass of segment `r_foot` is negative (-1.5)"],
        )
        .hint("must be positive")],
    );
}

#[test]
fn non_finite_masses() {
    for value in ["nan", "+nan", "-nan", "inf", "+inf", "-inf", "1e400"] {
        let text = r_foot_mass(value);
        check(
            &text,
            &[expect(
                at_in(&text, &format!("mass = {value}\n"), 7),
                &["`mass` must be a finite number"],
            )
            .any_hint()],
        );
    }
}

#[test]
fn a_mass_that_is_a_string() {
    let text = r_foot_mass(r#""heavy""#);
    check(
        &text,
        &[expect(
            at(&text, r#""heavy""#),
            &["`mass` must be a number, found a string"],
        )
        .any_hint()],
    );
}

// ---------------------------------------------------------------------------------------------
// Inertias.

fn r_foot_inertia(value: &str) -> String {
    base_with(
        "inertia = [0.004, 0.001, 0.0042]",
        &format!("inertia = {value}"),
    )
}

#[test]
fn inertia_not_symmetric() {
    let m = "[[0.004, 0.0001, 0.0], [0.0, 0.001, 0.0], [0.0, 0.0, 0.0042]]";
    let text = r_foot_inertia(m);
    check(
        &text,
        &[expect(
            at(&text, m),
            &[
                "inertia of segment `r_foot` is not symmetric",
                "I[0][1] = 0.0001",
                "I[1][0] = 0",
            ],
        )
        .hint("symmetric")],
    );
}

#[test]
fn inertia_not_positive_definite() {
    for m in [
        "[0.004, 0.0, 0.0042]",
        "[0.004, -0.001, 0.0042]",
        "[0.0, 0.0, 0.0]",
        // Symmetric with positive diagonal but indefinite: eigenvalues -0.1, 0.1 and 0.3.
        "[[0.1, 0.2, 0.0], [0.2, 0.1, 0.0], [0.0, 0.0, 0.1]]",
    ] {
        let text = r_foot_inertia(m);
        check(
            &text,
            &[expect(
                at(&text, m),
                &["inertia of segment `r_foot` is not positive definite"],
            )
            .hint("must be positive")],
        );
    }
}

#[test]
fn inertia_breaking_the_triangle_inequality() {
    let m = "[0.1, 0.1, 0.5]";
    let text = r_foot_inertia(m);
    check(
        &text,
        &[expect(
            at(&text, m),
            &[
                "inertia of segment `r_foot` breaks the triangle inequality",
                "0.5",
            ],
        )
        .hint("larger than the sum of the other two")],
    );
}

#[test]
fn inertia_with_two_components() {
    let m = "[0.004, 0.001]";
    let text = r_foot_inertia(m);
    check(
        &text,
        &[expect(at(&text, m), &["`inertia` must have 3 components, found 2"]).hint("[x, y, z]")],
    );
}

#[test]
fn inertia_with_two_rows() {
    let m = "[[0.004, 0.0, 0.0], [0.0, 0.001, 0.0]]";
    let text = r_foot_inertia(m);
    check(
        &text,
        &[expect(
            at(&text, m),
            &["a full `inertia` matrix must have 3 rows, found 2"],
        )
        .hint("[[Ixx, Ixy, Ixz]")],
    );
}

#[test]
fn inertia_with_a_short_row() {
    let m = "[[0.004, 0.0, 0.0], [0.0, 0.001], [0.0, 0.0, 0.0042]]";
    let text = r_foot_inertia(m);
    check(
        &text,
        &[expect(
            at(&text, "[0.0, 0.001]"),
            &["`inertia` must have 3 components, found 2"],
        )
        .hint("[x, y, z]")],
    );
}

// ---------------------------------------------------------------------------------------------
// Phases.

#[test]
fn stance_foot_that_is_not_a_segment() {
    let text = base_with(
        "stance = \"r_foot\"\nsupport = [\"r_foot\"]",
        "stance = \"r_fot\"\nsupport = [\"r_foot\"]",
    );
    check(
        &text,
        &[expect(
            at(&text, r#""r_fot""#),
            &["stance foot `r_fot` of phase `single` is not a segment"],
        )
        .hint_is("did you mean `r_foot`?")],
    );
}

#[test]
fn supporting_foot_that_is_not_a_segment() {
    let text = base_with(
        r#"support = ["r_foot", "l_foot"]"#,
        r#"support = ["r_foot", "l_fot"]"#,
    );
    check(
        &text,
        &[expect(
            at(&text, r#""l_fot""#),
            &["supporting foot `l_fot` of phase `double` is not a segment"],
        )
        .hint_is("did you mean `l_foot`?")],
    );
}

#[test]
fn supporting_foot_far_from_every_name_lists_the_leaf_segments() {
    let text = base_with(
        r#"support = ["r_foot", "l_foot"]"#,
        r#"support = ["r_foot", "crutch"]"#,
    );
    check(
        &text,
        &[expect(
            at(&text, r#""crutch""#),
            &["supporting foot `crutch`", "is not a segment"],
        )
        .hint_is("the leaf segments are: r_foot, l_foot")],
    );
}

#[test]
fn stance_foot_far_from_every_name_lists_the_leaf_segments() {
    let text = base_with(
        "stance = \"r_foot\"\nsupport = [\"r_foot\"]",
        "stance = \"crutch\"\nsupport = [\"r_foot\"]",
    );
    check(
        &text,
        &[expect(
            at(&text, r#""crutch""#),
            &["stance foot `crutch` of phase `single` is not a segment"],
        )
        .hint_is("the leaf segments are: r_foot, l_foot")],
    );
}

#[test]
fn a_typo_in_the_single_support_is_reported_once() {
    let text = base_with(r#"support = ["r_foot"]"#, r#"support = ["r_fot"]"#);
    check(
        &text,
        &[expect(
            at(&text, r#""r_fot""#),
            &["supporting foot `r_fot` of phase `single` is not a segment"],
        )
        .hint_is("did you mean `r_foot`?")],
    );
}

#[test]
fn stance_foot_that_is_not_a_leaf() {
    let text = base_with(
        "stance = \"r_foot\"\nsupport = [\"r_foot\"]",
        "stance = \"r_thigh\"\nsupport = [\"r_foot\"]",
    );
    check(
        &text,
        &[expect(
            at(
                &text,
                r#""r_thigh"
support"#,
            ),
            &["stance foot `r_thigh` of phase `single` is not a leaf"],
        )
        .hint("most distal segment")],
    );
}

#[test]
fn supporting_foot_that_is_not_a_leaf() {
    let text = base_with(
        r#"support = ["r_foot", "l_foot"]"#,
        r#"support = ["r_foot", "l_thigh"]"#,
    );
    check(
        &text,
        &[expect(
            at(&text, r#""l_thigh"]"#),
            &["supporting foot `l_thigh` of phase `double` is not a leaf"],
        )
        .hint("most distal segment")],
    );
}

#[test]
fn stance_foot_not_among_the_supports() {
    let text = base_with(r#"support = ["r_foot"]"#, r#"support = ["l_foot"]"#);
    check(
        &text,
        &[expect(
            at(&text, r#"["l_foot"]"#),
            &["the stance foot `r_foot` of phase `single` is not among its supports"],
        )
        .hint("list it in `support`")],
    );
}

#[test]
fn double_stance_with_one_support() {
    let text = base_with(
        r#"support = ["r_foot", "l_foot"]"#,
        r#"support = ["r_foot"]"#,
    );
    check(
        &text,
        &[expect(
            at_nth(&text, r#"["r_foot"]"#, 0),
            &["double-stance phase `double` has 1 supporting", "not two"],
        )
        .hint("list both feet")],
    );
}

#[test]
fn double_stance_with_three_supports() {
    let text = edit(
        &with_foot(
            &with_cane(),
            "[[rollover.foot]]\nsegment = \"cane\"\nrocker = { radius = 0.0, centre = [0.0, 0.0, 0.0] }\n",
        ),
        r#"support = ["r_foot", "l_foot"]"#,
        r#"support = ["r_foot", "l_foot", "cane"]"#,
    );
    check(
        &text,
        &[expect(
            at(&text, r#"["r_foot", "l_foot", "cane"]"#),
            &["double-stance phase `double` has 3 supporting feet, not two"],
        )
        .hint("list both feet")],
    );
}

#[test]
fn a_foot_listed_twice_among_the_supports() {
    let text = base_with(
        r#"support = ["r_foot", "l_foot"]"#,
        r#"support = ["r_foot", "r_foot"]"#,
    );
    check(
        &text,
        &[expect(
            at_in(&text, r#"["r_foot", "r_foot"]"#, 11),
            &["supporting foot `r_foot` is listed twice in phase `double`"],
        )
        .hint("once")],
    );
}

#[test]
fn double_stance_without_heel_strike() {
    let text = base_with("heel_strike = \"r_foot\"\n", "");
    check(
        &text,
        &[expect(
            at_nth(&text, "[[phase]]", 0),
            &["double-stance phase `double` has no `heel_strike`"],
        )
        .hint("just landed")],
    );
    assert_eq!(at_nth(&text, "[[phase]]", 0), "spec.toml:52:1");
}

#[test]
fn heel_strike_not_among_the_supports() {
    let text = base_with(r#"heel_strike = "r_foot""#, r#"heel_strike = "cane""#);
    let text = with_segments(&text, CANE);
    check(
        &text,
        &[expect(
            at_in(&text, "heel_strike = \"cane\"", 14),
            &["heel-strike foot `cane` of phase `double` is not among its supports"],
        )
        .hint_is("the heel-strike foot is one of the supporting feet")],
    );
}

#[test]
fn a_misspelt_heel_strike_suggests_a_support() {
    let text = base_with(r#"heel_strike = "r_foot""#, r#"heel_strike = "l_fot""#);
    check(
        &text,
        &[expect(
            at_in(&text, "heel_strike = \"l_fot\"", 14),
            &["heel-strike foot `l_fot` of phase `double` is not among its supports"],
        )
        .hint_is("did you mean `l_foot`? the heel-strike foot is one of the supporting feet")],
    );
    assert_eq!(
        at_in(&text, "heel_strike = \"l_fot\"", 14),
        "spec.toml:57:15"
    );
}

#[test]
fn heel_strike_that_is_not_a_segment_is_reported_once() {
    // Not also "is not a segment": the heel-strike foot is judged as one of the supports.
    let text = base_with(r#"heel_strike = "r_foot""#, r#"heel_strike = "crutch""#);
    check(
        &text,
        &[expect(
            at(&text, r#""crutch""#),
            &["heel-strike foot `crutch` of phase `double` is not among its supports"],
        )
        .hint_is("the heel-strike foot is one of the supporting feet")],
    );
}

#[test]
fn heel_strike_that_is_not_a_string() {
    let text = base_with(r#"heel_strike = "r_foot""#, "heel_strike = 1");
    check(
        &text,
        &[expect(
            at_in(&text, "heel_strike = 1", 14),
            &["`heel_strike` must be a string, found an integer"],
        )
        .any_hint()],
    );
}

#[test]
fn single_stance_with_two_supports() {
    let text = base_with(
        "support = [\"r_foot\"]\n",
        "support = [\"r_foot\", \"l_foot\"]\n",
    );
    check(
        &text,
        &[expect(
            at_nth(&text, r#"["r_foot", "l_foot"]"#, 1),
            &["single-stance phase `single` has 2 supporting feet"],
        )
        .hint("exactly one supporting foot")],
    );
}

#[test]
fn single_stance_without_supports() {
    let text = base_with("support = [\"r_foot\"]\n", "support = []\n");
    check(
        &text,
        &[expect(
            at(&text, "[]\n"),
            &["single-stance phase `single` has 0 supporting feet"],
        )
        .hint("exactly one supporting foot")],
    );
}

#[test]
fn single_stance_with_a_heel_strike() {
    let text = base_with(
        "support = [\"r_foot\"]\n",
        "support = [\"r_foot\"]\nheel_strike = \"r_foot\"\n",
    );
    check(
        &text,
        &[expect(
            at_nth_in(&text, "heel_strike = \"r_foot\"", 1, 14),
            &["single-stance phase `single` has a `heel_strike`"],
        )
        .hint("double-stance")],
    );
}

#[test]
fn support_that_is_not_a_list() {
    let text = base_with("support = [\"r_foot\"]\n", "support = \"r_foot\"\n");
    check(
        &text,
        &[expect(
            at_in(&text, "support = \"r_foot\"\n", 10),
            &["`support` must be an array of strings, found a string"],
        )
        .any_hint()],
    );
}

#[test]
fn unknown_kind_of_a_one_foot_phase_is_reported_once() {
    let text = base_with(r#"kind = "single_stance""#, r#"kind = "stance""#);
    check(
        &text,
        &[
            expect(at(&text, r#""stance""#), &["unknown phase kind `stance`"])
                .hint_is("`kind = \"single_stance\"`, `\"double_stance\"` or `\"floating\"`"),
        ],
    );
}

#[test]
fn a_phase_kind_that_is_not_a_string() {
    let text = base_with(r#"kind = "single_stance""#, "kind = 1");
    check(
        &text,
        &[expect(
            at_in(&text, "kind = 1", 7),
            &["`kind` must be a string, found an integer"],
        )
        .any_hint()],
    );
}

#[test]
fn unknown_kind_of_a_two_foot_phase_is_reported_once() {
    let text = base_with(r#"kind = "double_stance""#, r#"kind = "double""#);
    check(
        &text,
        &[expect(
            at(
                &text,
                r#""double"
stance"#,
            ),
            &["unknown phase kind `double`"],
        )
        .hint("double_stance")],
    );
}

#[test]
fn stance_foot_without_a_rollover_profile() {
    let text = format!(
        "{}\n[[phase]]\nname = \"hop\"\nkind = \"single_stance\"\nstance = \"cane\"\nsupport = [\"cane\"]\n",
        with_cane()
    );
    check(
        &text,
        &[expect(
            at(&text, "\"cane\"\nsupport"),
            &["stance foot `cane` of phase `hop` has no rollover profile"],
        )
        .hint_is("add a `[[rollover.foot]]` with `segment = \"cane\"`")],
    );
}

#[test]
fn supporting_foot_without_a_rollover_profile() {
    let text = edit(
        &with_cane(),
        r#"support = ["r_foot", "l_foot"]"#,
        r#"support = ["r_foot", "cane"]"#,
    );
    let text = edit(
        &text,
        r#"heel_strike = "r_foot""#,
        r#"heel_strike = "cane""#,
    );
    check(
        &text,
        &[expect(
            at(&text, r#""cane"]"#),
            &["supporting foot `cane` of phase `double` has no rollover profile"],
        )
        .hint("segment = \"cane\"")],
    );
}

#[test]
fn a_spec_without_phases() {
    // No `phase` key at all: the reader says so, and the validator does not say it again.
    let text = BASE[..BASE.find("[[phase]]").unwrap()].to_string();
    check(
        &text,
        &[expect("spec.toml:1:1".into(), &["the spec has no `phase`"])
            .hint_is("add at least one `[[phase]]` with its stance foot")],
    );
}

#[test]
fn an_empty_list_of_phases() {
    // The reader finds a (valid, empty) list: the validator reports that there are no phases.
    let text = format!(
        "name = \"walker\"\nphase = []\n{}",
        &BASE["name = \"walker\"\n".len()..BASE.find("[[phase]]").unwrap()]
    );
    check(
        &text,
        &[expect("spec.toml:1:1".into(), &["the spec has no phases"]).hint("[[phase]]")],
    );
}

#[test]
fn phases_that_are_not_tables() {
    let text = format!(
        "name = \"walker\"\nphase = 3\n{}",
        &BASE["name = \"walker\"\n".len()..BASE.find("[[phase]]").unwrap()]
    );
    check(
        &text,
        &[expect(
            at_in(&text, "phase = 3", 8),
            &["`phase` must be an array of tables (write `[[phase]]`), found an integer"],
        )
        .any_hint()],
    );
}

// ---------------------------------------------------------------------------------------------
// Unknown keys, at every level.

#[test]
fn unknown_key_in_the_document() {
    let text = base_with(
        "name = \"walker\"\n",
        "name = \"walker\"\ngravty = [0.0, 0.0, -9.81]\n",
    );
    check(
        &text,
        &[
            expect(at(&text, "gravty"), &["unknown key `gravty` in the spec"])
                .hint_is("did you mean `gravity`?"),
        ],
    );
    assert_eq!(at(&text, "gravty"), "spec.toml:2:1");
}

#[test]
fn unknown_key_far_from_every_known_key_lists_the_keys() {
    let text = base_with(
        "name = \"walker\"\n",
        "name = \"walker\"\nauthor = \"me\"\n",
    );
    check(
        &text,
        &[
            expect(at(&text, "author"), &["unknown key `author` in the spec"])
                .hint_is("the keys of the spec are: name, gravity, body, segment, rollover, floating_base, phase, triangle_inequality, ground_frame"),
        ],
    );
}

#[test]
fn unknown_ground_frame() {
    let text = base_with(
        "name = \"walker\"\n",
        "name = \"walker\"\nground_frame = \"vicon\"\n",
    );
    check(
        &text,
        &[
            expect(at(&text, "\"vicon\""), &["unknown ground frame `vicon`"])
                .hint_is(gaitgen::spec::GroundFrame::HINT),
        ],
    );
}

#[test]
fn ground_frame_of_the_wrong_type() {
    let text = base_with(
        "name = \"walker\"\n",
        "name = \"walker\"\nground_frame = 3\n",
    );
    check(
        &text,
        &[expect(at(&text, "3\n"), &["ground_frame", "a string"])],
    );
}

#[test]
fn unknown_key_in_a_segment() {
    let text = base_with("mass = 1.0\n", "mass = 1.0\ncomm = [0.0, 0.0, 0.0]\n");
    check(
        &text,
        &[expect(
            at(&text, "comm"),
            &["unknown key `comm` in segment `r_foot`"],
        )
        .hint_is("did you mean `com`?")],
    );
}

#[test]
fn unknown_key_in_a_segment_without_a_close_match() {
    let text = base_with("mass = 1.0\n", "mass = 1.0\ncolour = \"red\"\n");
    check(
        &text,
        &[expect(
            at(&text, "colour"),
            &["unknown key `colour` in segment `r_foot`"],
        )
        .hint_is("the keys of segment `r_foot` are: name, parent, mass, com, inertia, joint")],
    );
}

#[test]
fn unknown_key_in_a_joint() {
    let text = base_with(
        "origin = [0.0, 0.0, -0.8]",
        "origin = [0.0, 0.0, -0.8], orgin = [0.0, 0.0, 0.0]",
    );
    check(
        &text,
        &[expect(
            at(&text, "orgin"),
            &["unknown key `orgin` in joint `r_ankle`"],
        )
        .hint_is("did you mean `origin`?")],
    );
}

#[test]
fn unknown_key_in_the_body() {
    let text = base_with(
        "name = \"walker\"\n",
        "name = \"walker\"\n\n[body]\nmass = 75.0\nheight = 1.75\nheigth = 1.8\n",
    );
    check(
        &text,
        &[
            expect(at(&text, "heigth"), &["unknown key `heigth` in `[body]`"])
                .hint_is("did you mean `height`?"),
        ],
    );
}

#[test]
fn unknown_key_in_the_rollover() {
    let text = base_with("dof = \"roll\"\n", "dof = \"roll\"\ndoff = \"roll2\"\n");
    check(
        &text,
        &[
            expect(at(&text, "doff"), &["unknown key `doff` in `[rollover]`"])
                .hint_is("did you mean `dof`?"),
        ],
    );
}

#[test]
fn unknown_key_in_a_rollover_foot() {
    let text = base_with(
        "segment = \"r_foot\"\n",
        "segment = \"r_foot\"\nsegmnet = \"r_foot\"\n",
    );
    check(
        &text,
        &[expect(
            at(&text, "segmnet"),
            &["unknown key `segmnet` in a `[[rollover.foot]]`"],
        )
        .hint_is("did you mean `segment`?")],
    );
}

#[test]
fn unknown_key_in_a_rocker() {
    let text = base_with("radius = 0.3,", "radius = 0.3, radus = 0.2,");
    check(
        &text,
        &[
            expect(at(&text, "radus"), &["unknown key `radus` in `rocker`"])
                .hint_is("did you mean `radius`?"),
        ],
    );
}

#[test]
fn unknown_key_in_a_polynomial() {
    let text = base_with("z = [0.08, 0.01] }", "z = [0.08, 0.01], w = [0.0] }");
    check(
        &text,
        &[expect(
            at(&text, "w = "),
            &["unknown key `w` in `polynomial`"],
        )],
    );
}

#[test]
fn unknown_key_in_a_phase() {
    let text = base_with(
        "support = [\"r_foot\"]\n",
        "support = [\"r_foot\"]\nstanse = \"r_foot\"\n",
    );
    check(
        &text,
        &[expect(
            at(&text, "stanse"),
            &["unknown key `stanse` in phase `single`"],
        )
        .hint_is("did you mean `stance`?")],
    );
}

// ---------------------------------------------------------------------------------------------
// Missing keys: each reported once, at the table that lacks it.

#[test]
fn missing_model_name() {
    let text = base_with("name = \"walker\"\n", "");
    check(
        &text,
        &[expect("spec.toml:1:1".into(), &["the spec has no `name`"]).hint("name = ")],
    );
}

#[test]
fn missing_segment_name() {
    // The feet are named by the rollover and the phases; a nameless leg segment is the cleanest
    // case: nothing refers to the nameless l_thigh except its own child.
    let text = base_with("name = \"l_thigh\"\n", "");
    let e = errors(&text);
    let header = at_nth(&text, "[[segment]]", 3);
    assert_eq!(header, "spec.toml:25:1");
    let missing: Vec<_> = e
        .diagnostics
        .iter()
        .filter(|d| d.message.contains("has no `name`"))
        .collect();
    assert_eq!(missing.len(), 1, "{}", dump(&e));
    assert_eq!(e.source().locate(missing[0].span), header);
    assert!(missing[0].message.contains("a segment has no `name`"));
    assert!(missing[0].hint.is_some());
    // The only other problem: l_foot's parent `l_thigh` is now unknown.
    assert_eq!(e.diagnostics.len(), 2, "{}", dump(&e));
    assert!(
        e.diagnostics[1]
            .message
            .contains("unknown parent `l_thigh` of segment `l_foot`")
    );
}

#[test]
fn missing_mass() {
    let text = base_with("mass = 1.0\n", "");
    check(
        &text,
        &[expect(
            at_nth(&text, "[[segment]]", 2),
            &["segment `r_foot` has no `mass`"],
        )
        .hint("mass = ")],
    );
    assert_eq!(at_nth(&text, "[[segment]]", 2), "spec.toml:17:1");
}

#[test]
fn missing_com() {
    let text = base_with("com = [0.0, 0.05, -0.03]\n", "");
    check(
        &text,
        &[expect(
            at_nth(&text, "[[segment]]", 2),
            &["segment `r_foot` has no `com`"],
        )
        .hint("centre of mass")],
    );
}

#[test]
fn missing_inertia() {
    let text = base_with("inertia = [0.004, 0.001, 0.0042]\n", "");
    check(
        &text,
        &[expect(
            at_nth(&text, "[[segment]]", 2),
            &["segment `r_foot` has no `inertia`"],
        )
        .hint("principal moments")],
    );
}

#[test]
fn missing_joint_name() {
    let text = base_with("name = \"r_ankle\", ", "");
    check(
        &text,
        &[expect(
            at(&text, "{ axes = \"X\""),
            &["the joint of segment `r_foot` has no `name`"],
        )
        .hint("every joint needs a `name`")],
    );
}

#[test]
fn missing_joint_axes() {
    let text = base_with("axes = \"X\", ", "");
    check(
        &text,
        &[expect(
            at(&text, "{ name = \"r_ankle\""),
            &["joint `r_ankle` has no `axes`"],
        )
        .hint("axes = \"XYZ\"")],
    );
}

#[test]
fn missing_joint_origin() {
    let text = base_with("origin = [0.0, 0.0, -0.8], ", "");
    check(
        &text,
        &[expect(
            at(&text, "{ name = \"r_ankle\""),
            &["joint `r_ankle` has no `origin`"],
        )
        .hint("joint centre")],
    );
}

#[test]
fn missing_joint_dofs() {
    // Missing, not a list, not strings: one reading diagnostic each, nothing about DOF counts.
    let text = base_with(r#", dofs = ["r_ankle_x"]"#, "");
    check(
        &text,
        &[expect(
            at(&text, "{ name = \"r_ankle\""),
            &["joint `r_ankle` has no `dofs`"],
        )
        .hint("one name per axis")],
    );
    let text = base_with(r#"dofs = ["r_ankle_x"]"#, r#"dofs = "x""#);
    check(
        &text,
        &[expect(
            at_in(&text, "dofs = \"x\"", 7),
            &["`dofs` must be an array of strings, found a string"],
        )
        .any_hint()],
    );
    let text = base_with(r#"dofs = ["r_ankle_x"]"#, "dofs = [1]");
    check(
        &text,
        &[expect(
            at_in(&text, "dofs = [1]", 8),
            &["`dofs` must be an array of strings, found an integer"],
        )
        .any_hint()],
    );
    // One wrong item among the right ones: the list is dropped whole, still without a count.
    let text = base_with(
        r#"dofs = ["r_hip_x", "r_hip_y", "r_hip_z"]"#,
        r#"dofs = ["r_hip_x", 2, "r_hip_z"]"#,
    );
    check(
        &text,
        &[expect(
            at_in(&text, "\"r_hip_x\", 2", 11),
            &["`dofs` must be an array of strings, found an integer"],
        )
        .any_hint()],
    );
}

#[test]
fn missing_phase_name() {
    let text = base_with("name = \"single\"\n", "");
    check(
        &text,
        &[
            expect(at_nth(&text, "[[phase]]", 1), &["a phase has no `name`"])
                .hint("every phase needs a `name`"),
        ],
    );
}

#[test]
fn missing_kind_of_a_one_foot_phase() {
    let text = base_with("kind = \"single_stance\"\n", "");
    check(
        &text,
        &[expect(
            at_nth(&text, "[[phase]]", 1),
            &["phase `single` has no `kind`"],
        )
        .hint("single_stance")],
    );
}

#[test]
fn missing_rollover_feet() {
    // `[rollover]` without any `[[rollover.foot]]`: the reader says so; the phases standing on
    // the feet should not each repeat it.
    let a = BASE.find("[[rollover.foot]]").unwrap();
    let b = BASE.find("[[phase]]").unwrap();
    let text = format!("{}{}", &BASE[..a], &BASE[b..]);
    check(
        &text,
        &[
            expect(at(&text, "[rollover]"), &["`[rollover]` has no `foot`"])
                .hint("[[rollover.foot]]"),
        ],
    );
}

#[test]
fn missing_rollover_foot_segment() {
    // The phases standing on r_foot are not also told it has no profile.
    let text = base_with("segment = \"r_foot\"\n", "");
    check(
        &text,
        &[expect(
            at_nth(&text, "[[rollover.foot]]", 0),
            &["a `[[rollover.foot]]` has no `segment`"],
        )
        .hint("segment = ")],
    );
}

#[test]
fn missing_rocker_radius() {
    let text = base_with("radius = 0.3, ", "");
    check(
        &text,
        &[expect(
            at(&text, "{ centre = [0.0, 0.05, 0.2] }"),
            &["`rocker` has no `radius`"],
        )
        .hint("rocker radius")],
    );
}

#[test]
fn missing_polynomial_coefficients() {
    let text = base_with("x = [0.0], ", "");
    check(
        &text,
        &[
            expect(at(&text, "{ y = [0.0, -0.3]"), &["`polynomial` has no `x`"])
                .hint("constant term first"),
        ],
    );
}

#[test]
fn a_nameless_phase_is_not_called_by_a_placeholder() {
    let text = base_with("name = \"single\"\n", "");
    let text = edit(
        &text,
        "support = [\"r_foot\"]\n",
        "support = [\"r_foot\"]\nstanse = 1\n",
    );
    let e = check(
        &text,
        &[
            expect(at_nth(&text, "[[phase]]", 1), &["a phase has no `name`"]),
            expect(at(&text, "stanse"), &["unknown key `stanse` in"])
                .hint_is("did you mean `stance`?"),
        ],
    );
    assert!(!e.to_string().contains("without a name"), "{e}");
}

#[test]
fn missing_kind_of_a_two_foot_phase_is_reported_once() {
    let text = base_with("kind = \"double_stance\"\n", "");
    check(
        &text,
        &[expect(
            at_nth(&text, "[[phase]]", 0),
            &["phase `double` has no `kind`"],
        )
        .hint("double_stance")],
    );
}

#[test]
fn missing_phase_stance() {
    let text = base_with(
        "stance = \"r_foot\"\nsupport = [\"r_foot\"]\n",
        "support = [\"r_foot\"]\n",
    );
    check(
        &text,
        &[expect(
            at_nth(&text, "[[phase]]", 1),
            &["phase `single` has no `stance`"],
        )
        .hint("stance = ")],
    );
}

#[test]
fn missing_phase_support() {
    let text = base_with("support = [\"r_foot\"]\n", "");
    check(
        &text,
        &[expect(
            at_nth(&text, "[[phase]]", 1),
            &["phase `single` has no `support`"],
        )
        .hint("support = ")],
    );
}

#[test]
fn missing_phase_support_is_reported_first() {
    let text = base_with("support = [\"r_foot\"]\n", "");
    check_first(
        &text,
        &expect(
            at_nth(&text, "[[phase]]", 1),
            &["phase `single` has no `support`"],
        )
        .hint("support = "),
    );
}

#[test]
fn missing_rollover_dof() {
    let text = base_with("dof = \"roll\"\n", "");
    check(
        &text,
        &[expect(at(&text, "[rollover]"), &["`[rollover]` has no `dof`"]).hint("dof = ")],
    );
    assert_eq!(at(&text, "[rollover]"), "spec.toml:41:1");
}

#[test]
fn missing_body_height() {
    let text = base_with(
        "name = \"walker\"\n",
        "name = \"walker\"\n\n[body]\nmass = 75.0\n",
    );
    check(
        &text,
        &[expect(at(&text, "[body]"), &["`[body]` has no `height`"]).hint("body height")],
    );
}

/// `BASE` without its `[rollover]` section (and feet).
fn base_without_rollover() -> String {
    let start = BASE.find("[rollover]").unwrap();
    let end = BASE.find("[[phase]]").unwrap();
    let text = format!("{}{}", &BASE[..start], &BASE[end..]);
    assert!(!text.contains("rollover"), "{text}");
    text
}

#[test]
fn missing_rollover_section() {
    let text = base_without_rollover();
    check(
        &text,
        &[
            expect("spec.toml:1:1".into(), &["the spec has no `rollover`"])
                .hint("[[rollover.foot]]"),
        ],
    );
}

#[test]
fn a_rollover_that_is_not_a_table() {
    let text = edit(
        &base_without_rollover(),
        "name = \"walker\"\n",
        "name = \"walker\"\nrollover = 3\n",
    );
    check(
        &text,
        &[expect(
            at_in(&text, "rollover = 3", 11),
            &["`rollover` must be a table, found an integer"],
        )
        .any_hint()],
    );
}

#[test]
fn a_spec_without_a_rollover_from_another_front_end() {
    // The validator's own check, for a front end (the inline macro) whose reader does not
    // report a missing rollover: a spec read from valid TOML with its rollover taken away.
    let (spec, diagnostics) = gaitgen::spec::from_toml(BASE);
    assert!(diagnostics.is_empty(), "{diagnostics:?}");
    let mut spec = spec.expect("BASE parses");
    spec.rollover = None;
    let diagnostics = gaitgen::Model::from_spec(&spec).expect_err("no rollover");
    let e = SpecErrors {
        origin: ORIGIN.into(),
        text: BASE.into(),
        diagnostics,
    };
    // Once: the phases are not also told that their feet have no profile.
    assert_eq!(e.diagnostics.len(), 1, "{}", dump(&e));
    check_one(
        &e,
        0,
        &e.diagnostics[0],
        &expect("spec.toml:1:1".into(), &["the spec has no `[rollover]`"])
            .hint("[[rollover.foot]]"),
    );
}

#[test]
fn missing_segments_are_reported_once() {
    let text = format!(
        "name = \"w\"\n\n{}",
        &BASE[BASE.find("[rollover]").unwrap()..]
    );
    check(
        &text,
        &[expect("spec.toml:1:1".into(), &["the spec has no `segment`"]).hint("[[segment]]")],
    );
}

#[test]
fn an_empty_list_of_segments_is_reported_once() {
    let text = format!(
        "name = \"w\"\nsegment = []\n\n{}",
        &BASE[BASE.find("[rollover]").unwrap()..]
    );
    check(
        &text,
        &[expect("spec.toml:1:1".into(), &["the spec has no segments"]).hint("[[segment]]")],
    );
}

// ---------------------------------------------------------------------------------------------
// Joints and the root.

#[test]
fn a_non_root_segment_without_a_joint() {
    let text = base_with(
        "joint = { name = \"r_ankle\", axes = \"X\", origin = [0.0, 0.0, -0.8], dofs = [\"r_ankle_x\"] }\n",
        "",
    );
    check(
        &text,
        &[expect(
            at_nth(&text, "[[segment]]", 2),
            &["segment `r_foot` has a parent (`r_thigh`) but no joint"],
        )
        .hint("joint = {")],
    );
}

#[test]
fn a_joint_that_is_not_a_table_is_reported_once() {
    let text = base_with(
        "joint = { name = \"r_ankle\", axes = \"X\", origin = [0.0, 0.0, -0.8], dofs = [\"r_ankle_x\"] }",
        "joint = 1",
    );
    check(
        &text,
        &[expect(
            at_in(&text, "joint = 1", 8),
            &["`joint` must be a table, found an integer"],
        )
        .any_hint()],
    );
}

#[test]
fn values_of_the_wrong_type_are_reported_once() {
    // A mistyped value is reported by the reader, once, at the value; nothing that depends on it
    // is reported again. (from, to, the value inside `to`, message)
    let cases = [
        (
            r#"parent = "r_thigh""#,
            "parent = 1",
            "1",
            "`parent` must be a string, found an integer",
        ),
        (
            r#"name = "r_hip", "#,
            "name = 3, ",
            "3",
            "`name` must be a string, found an integer",
        ),
        (
            r#"dof = "roll""#,
            "dof = 1",
            "1",
            "`dof` must be a string, found an integer",
        ),
        (
            "segment = \"r_foot\"\n",
            "segment = 1\n",
            "1",
            "`segment` must be a string, found an integer",
        ),
        (
            R_ROCKER,
            "rocker = 1",
            "1",
            "`rocker` must be a table { radius, centre }, found an integer",
        ),
        (
            "stance = \"r_foot\"\nsupport = [\"r_foot\"]",
            "stance = 1\nsupport = [\"r_foot\"]",
            "1",
            "`stance` must be a string, found an integer",
        ),
        (
            r#"support = ["r_foot", "l_foot"]"#,
            r#"support = ["r_foot", 1]"#,
            "1",
            "`support` must be an array of strings, found an integer",
        ),
        (
            "radius = 0.3",
            "radius = \"big\"",
            "\"big\"",
            "`radius` must be a number, found a string",
        ),
        (
            "mass = 10.0",
            "mass = true",
            "true",
            "`mass` must be a number, found a boolean",
        ),
    ];
    for (from, to, value, message) in cases {
        let text = base_with(from, to);
        let k = to.find(value).unwrap();
        check(&text, &[expect(at_in(&text, to, k), &[message]).any_hint()]);
    }
}

#[test]
fn a_root_segment_with_a_joint() {
    let j = "joint = { name = \"lumbar\", axes = \"X\", origin = [0.0, 0.0, 0.0], dofs = [\"lumbar_x\"] }";
    let text = base_with(
        "inertia = [0.1, 0.09, 0.08]\n",
        &format!("inertia = [0.1, 0.09, 0.08]\n{j}\n"),
    );
    check(
        &text,
        &[expect(
            at(&text, "{ name = \"lumbar\""),
            &["the root segment `pelvis` has a joint"],
        )
        .hint("remove its `joint`")],
    );
}

// ---------------------------------------------------------------------------------------------
// Rollover profiles.

const R_ROCKER: &str = "rocker = { radius = 0.3, centre = [0.0, 0.05, 0.2] }";

#[test]
fn rollover_for_an_unknown_segment_lists_the_leaf_segments() {
    let text = with_foot(
        BASE,
        "[[rollover.foot]]\nsegment = \"stilt\"\nrocker = { radius = 0.1, centre = [0.0, 0.0, 0.0] }\n",
    );
    check(
        &text,
        &[expect(
            at(&text, r#""stilt""#),
            &["rollover for unknown segment `stilt`"],
        )
        .hint_is("the leaf segments are: r_foot, l_foot")],
    );
}

#[test]
fn rollover_for_a_misspelt_foot_is_reported_once() {
    // l_foot has no profile now, but the phases standing on it are not told: the misspelt
    // entry is the one mistake.
    let text = base_with("segment = \"l_foot\"", "segment = \"l_fot\"");
    check(
        &text,
        &[expect(
            at(&text, r#""l_fot""#),
            &["rollover for unknown segment `l_fot`"],
        )
        .hint_is("did you mean `l_foot`?")],
    );
    assert_eq!(at(&text, r#""l_fot""#), "spec.toml:49:11");
}

#[test]
fn rollover_for_a_segment_that_is_not_a_leaf() {
    let text = with_foot(
        BASE,
        "[[rollover.foot]]\nsegment = \"r_thigh\"\nrocker = { radius = 0.1, centre = [0.0, 0.0, 0.0] }\n",
    );
    check(
        &text,
        &[expect(
            at(&text, "\"r_thigh\"\nrocker"),
            &["rollover segment `r_thigh` is not a leaf"],
        )
        .hint("most distal segment")],
    );
}

#[test]
fn two_rollover_profiles_for_one_foot() {
    let text = with_foot(
        BASE,
        "[[rollover.foot]]\nsegment = \"r_foot\"\nrocker = { radius = 0.1, centre = [0.0, 0.0, 0.0] }\n",
    );
    check(
        &text,
        &[expect(
            at_nth_in(&text, "segment = \"r_foot\"", 1, 10),
            &["segment `r_foot` has two rollover profiles"],
        )
        .hint("one `[[rollover.foot]]` per foot")
        .first_used_at(at_nth_in(&text, "segment = \"r_foot\"", 0, 10))],
    );
}

fn both_profiles() -> String {
    base_with(
        R_ROCKER,
        &format!("{R_ROCKER}\npolynomial = {{ x = [0.0], y = [0.0], z = [0.1] }}"),
    )
}

#[test]
fn both_rocker_and_polynomial_is_reported_at_the_polynomial() {
    let text = both_profiles();
    check_first(
        &text,
        &expect(
            at(&text, "{ x = [0.0], y = [0.0], z = [0.1] }"),
            &["the rollover of `r_foot` has both a `rocker` and a `polynomial`"],
        )
        .hint("keep one"),
    );
}

#[test]
fn both_rocker_and_polynomial_is_reported_once() {
    let text = both_profiles();
    check(
        &text,
        &[expect(
            at(&text, "{ x = [0.0], y = [0.0], z = [0.1] }"),
            &["the rollover of `r_foot` has both a `rocker` and a `polynomial`"],
        )
        .hint("keep one")],
    );
}

fn no_profile() -> String {
    base_with(&format!("{R_ROCKER}\n"), "")
}

#[test]
fn neither_rocker_nor_polynomial_is_reported_at_the_foot() {
    let text = no_profile();
    check_first(
        &text,
        &expect(
            at_nth(&text, "[[rollover.foot]]", 0),
            &["the rollover of `r_foot` has no ankle profile"],
        )
        .hint("rocker = {"),
    );
    assert_eq!(at_nth(&text, "[[rollover.foot]]", 0), "spec.toml:44:1");
}

#[test]
fn neither_rocker_nor_polynomial_is_reported_once() {
    let text = no_profile();
    check(
        &text,
        &[expect(
            at_nth(&text, "[[rollover.foot]]", 0),
            &["the rollover of `r_foot` has no ankle profile"],
        )
        .hint("rocker = {")],
    );
}

#[test]
fn negative_rocker_radius_is_reported_at_the_radius() {
    let text = base_with("radius = 0.3", "radius = -0.3");
    check_first(
        &text,
        &expect(
            at_in(&text, "radius = -0.3", 9),
            &["rocker radius is negative (-0.3)"],
        )
        .hint("length in m"),
    );
}

#[test]
fn negative_rocker_radius_is_reported_once() {
    let text = base_with("radius = 0.3", "radius = -0.3");
    check(
        &text,
        &[expect(
            at_in(&text, "radius = -0.3", 9),
            &["rocker radius is negative (-0.3)"],
        )
        .hint("length in m")],
    );
}

#[test]
fn empty_polynomial_coefficients_are_reported_at_the_list() {
    let text = base_with("x = [0.0]", "x = []");
    check_first(
        &text,
        &expect(at(&text, "[]"), &["polynomial `x` has no coefficients"]).hint("constant term"),
    );
}

#[test]
fn empty_polynomial_coefficients_are_reported_once() {
    let text = base_with("x = [0.0]", "x = []");
    check(
        &text,
        &[expect(at(&text, "[]"), &["polynomial `x` has no coefficients"]).hint("constant term")],
    );
}

// ---------------------------------------------------------------------------------------------
// Names.

#[test]
fn a_segment_name_with_a_space() {
    let text = BASE.replace("\"pelvis\"", "\"the pelvis\"");
    check(
        &text,
        &[expect(
            at_in(&text, "name = \"the pelvis\"", 7),
            &["segment name `the pelvis` is not an identifier"],
        )
        .hint("letters, digits and `_`")],
    );
}

#[test]
fn a_dof_name_with_a_leading_digit() {
    let text = base_with("\"r_ankle_x\"", "\"1ankle\"");
    check(
        &text,
        &[expect(
            at(&text, "\"1ankle\""),
            &["DOF name `1ankle` is not an identifier"],
        )
        .hint("not starting with a digit")],
    );
}

#[test]
fn joint_model_and_phase_names_that_are_not_identifiers() {
    for (from, to, words) in [
        (
            "\"r_hip\"",
            "\"r hip\"",
            "joint name `r hip` is not an identifier",
        ),
        (
            "\"walker\"",
            "\"2walker\"",
            "model name `2walker` is not an identifier",
        ),
        (
            "\"single\"",
            "\"single-stance\"",
            "phase name `single-stance` is not an identifier",
        ),
        ("\"r_hip_y\"", "\"\"", "DOF name `` is not an identifier"),
    ] {
        let text = base_with(from, to);
        check(
            &text,
            &[expect(at(&text, to), &[words]).hint("letters, digits and `_`")],
        );
    }
}

#[test]
fn the_reserved_segment_name_ground() {
    let text = BASE.replace("\"pelvis\"", "\"ground\"");
    check(
        &text,
        &[expect(
            at_in(&text, "name = \"ground\"", 7),
            &["the segment name `ground` is reserved"],
        )
        .hint("rename this segment")],
    );
}

// ---------------------------------------------------------------------------------------------
// Syntax errors.

#[test]
fn syntax_errors_give_one_diagnostic_on_the_right_line() {
    let cases: [(&str, &str, usize); 5] = [
        ("mass = 7.0", "mass = = 7.0", 12),
        ("mass = 7.0", "mass = 7.0\nmass = 2.0", 13),
        // The array goes on to the next line, where the parser finds the missing comma.
        ("com = [0.0, 0.0, -0.2]", "com = [0.0, 0.0, -0.2", 14),
        ("name = \"r_thigh\"", "name = \"r_thigh", 10),
        (
            "[[segment]]\nname = \"l_thigh\"",
            "[[segment]\nname = \"l_thigh\"",
            25,
        ),
    ];
    for (from, to, line) in cases {
        let text = base_with(from, to);
        let e = errors(&text);
        assert_eq!(e.diagnostics.len(), 1, "`{to}`:\n{}", dump(&e));
        let d = &e.diagnostics[0];
        assert!(d.message.starts_with("invalid TOML: "), "{}", dump(&e));
        assert!(d.hint.is_some());
        let lc = e
            .source()
            .line_col(d.span.expect("a syntax error has a place").start);
        assert_eq!(lc.line, line, "`{to}`:\n{}", dump(&e));
    }
    let text = base_with("mass = 7.0", "mass = = 7.0");
    check(
        &text,
        &[expect("spec.toml:12:8".into(), &["invalid TOML"]).hint("fix this syntax error first")],
    );
}

// ---------------------------------------------------------------------------------------------
// Many mistakes at once.

#[test]
fn every_mistake_of_a_file_is_reported_in_one_pass_sorted_by_position() {
    let mut text = BASE.to_string();
    for (from, to) in [
        ("mass = 10.0", "mass = -10.0"),
        (
            "parent = \"pelvis\"\nmass = 7.0",
            "parent = \"pelvsi\"\nmass = 7.0",
        ),
        ("mass = 1.0\n", "mass = 1.0\ncolour = \"red\"\n"),
        ("axes = \"XY\"", "axes = \"XQ\""),
        (
            "inertia = [0.005, 0.002, 0.0051]",
            "inertia = [0.005, 0.002]",
        ),
        ("dof = \"roll\"", "dof = \"r_hip_x\""),
        ("kind = \"single_stance\"", "kind = \"single\""),
    ] {
        text = edit(&text, from, to);
    }
    check(
        &text,
        &[
            expect(
                at(&text, "-10.0"),
                &["mass of segment `pelvis` is negative"],
            ),
            expect(at(&text, "\"pelvsi\""), &["unknown parent `pelvsi`"])
                .hint_is("did you mean `pelvis`?"),
            expect(
                at(&text, "colour"),
                &["unknown key `colour` in segment `r_foot`"],
            ),
            expect(at_in(&text, "\"XQ\"", 2), &["unknown axis letter `Q`"]),
            expect(
                at(&text, "[0.005, 0.002]"),
                &["`inertia` must have 3 components, found 2"],
            ),
            // The reader's and the validator's diagnostics are sorted together: the duplicate
            // is the rollover DOF, later in the file than the joint's.
            expect(
                at_nth(&text, "\"r_hip_x\"", 1),
                &["duplicate DOF name `r_hip_x`"],
            )
            .first_used_at(at_nth(&text, "\"r_hip_x\"", 0)),
            expect(
                at(&text, "\"single\"\nstance"),
                &["unknown phase kind `single`"],
            ),
        ],
    );
}

#[test]
fn reading_problems_alone_are_sorted_by_position() {
    let text = base_with("mass = 7.0", "mass = \"heavy\"\ncolour = 1");
    check(
        &text,
        &[
            expect(
                at(&text, "\"heavy\""),
                &["`mass` must be a number, found a string"],
            )
            .any_hint(),
            expect(
                at(&text, "colour"),
                &["unknown key `colour` in segment `r_thigh`"],
            ),
        ],
    );
}

#[test]
fn reading_and_validation_problems_together() {
    // Three reading problems and three validation problems in six different tables.
    let mut text = BASE.to_string();
    for (from, to) in [
        (
            "name = \"walker\"\n",
            "name = \"walker\"\ngravity = \"down\"\n",
        ),
        ("mass = 7.1", "mass = 0"),
        ("com = [0.0, 0.06, -0.03]", "com = [0.0, nan, -0.03]"),
        ("heel_strike = \"r_foot\"\n", ""),
        (
            "segment = \"l_foot\"\npolynomial",
            "segment = \"l_foot\"\nsegmant = 1\npolynomial",
        ),
        (
            "stance = \"r_foot\"\nsupport = [\"r_foot\"]",
            "stance = \"r_foot\"\nsupport = [\"l_foot\"]",
        ),
    ] {
        text = edit(&text, from, to);
    }
    let e = check(
        &text,
        &[
            expect(
                at(&text, "\"down\""),
                &["`gravity` must be an array of numbers, found a string"],
            )
            .any_hint(),
            expect(
                at_in(&text, "mass = 0\n", 7),
                &["mass of segment `l_thigh` is zero"],
            ),
            expect(at(&text, "nan"), &["`com` must be a finite number"]).any_hint(),
            expect(at(&text, "segmant"), &["unknown key `segmant`"])
                .hint_is("did you mean `segment`?"),
            expect(
                at_nth(&text, "[[phase]]", 0),
                &["double-stance phase `double` has no `heel_strike`"],
            ),
            expect(
                at(&text, "[\"l_foot\"]\n"),
                &["the stance foot `r_foot` of phase `single` is not among its supports"],
            ),
        ],
    );
    let starts: Vec<usize> = e
        .diagnostics
        .iter()
        .map(|d| d.span.unwrap().start)
        .collect();
    assert!(starts.windows(2).all(|w| w[0] <= w[1]), "{starts:?}");
}

// ---------------------------------------------------------------------------------------------
// Rendering.

#[test]
fn display_shows_place_source_line_caret_and_hint() {
    let text = base_with(r#"parent = "r_thigh""#, r#"parent = "r_thihg""#);
    let e = errors(&text);
    let shown = e.to_string();
    let expected = "error: spec.toml:19:10: unknown parent `r_thihg` of segment `r_foot`\n   |\n19 | parent = \"r_thihg\"\n   |          ^^^^^^^^^\n  = hint: did you mean `r_thigh`?\n";
    assert!(shown.starts_with(expected), "{shown}");
    assert!(shown.ends_with("1 error in spec.toml"), "{shown}");
    assert_eq!(
        e.summary_lines(),
        vec!["spec.toml:19:10: unknown parent `r_thihg` of segment `r_foot`".to_string()]
    );
}

#[test]
fn display_of_a_duplicate_shows_the_first_place_in_a_note() {
    let text = base_with(r#"name = "single""#, r#"name = "double""#);
    let shown = errors(&text).to_string();
    let expected = "error: spec.toml:60:8: duplicate phase name `double`\n   |\n60 | name = \"double\"\n   |        ^^^^^^^^\n  = hint: every phase needs its own name\n  = note: spec.toml:53:8: first used here\n1 error in spec.toml";
    assert_eq!(shown, expected);
}

#[test]
fn display_of_several_errors_counts_them() {
    let text = base_with("mass = 1.0", "mass = 0.0");
    let text = edit(&text, "mass = 7.1", "mass = -7.1");
    let shown = errors(&text).to_string();
    assert_eq!(shown.matches("error: spec.toml:").count(), 2, "{shown}");
    assert!(
        shown.contains("error: spec.toml:20:8: mass of segment `r_foot` is zero"),
        "{shown}"
    );
    assert!(
        shown.contains("error: spec.toml:28:8: mass of segment `l_thigh` is negative"),
        "{shown}"
    );
    assert_eq!(shown.matches("= hint: ").count(), 2, "{shown}");
    assert!(shown.ends_with("2 errors in spec.toml"), "{shown}");
}

#[test]
fn a_rust_keyword_is_not_a_name() {
    let text = gaitgen::anthropometry::default_skeleton_toml(
        gaitgen::anthropometry::Sex::Male,
        75.0,
        1.75,
    )
    .unwrap()
    .replacen("name = \"right_single_stance\"", "name = \"match\"", 1);
    let errors = gaitgen::load_spec("spec.toml", &text).unwrap_err();
    assert_eq!(errors.diagnostics.len(), 1, "{errors}");
    let d = &errors.diagnostics[0];
    assert_eq!(d.message, "phase name `match` is not an identifier");
    assert!(d.hint.as_deref().unwrap().contains("no Rust keyword"));
    let at = text.find("\"match\"").unwrap();
    assert_eq!(d.span.unwrap().start, at);
}

// ---------------------------------------------------------------------------------------------
// Large specs: validation and planning are linear in the number of segments, whatever the shape
// of the tree, and a deep chain does not overflow the stack.

/// One segment of a generated spec: `s{i}` with one X joint to `s{parent}`.
fn push_segment(out: &mut String, i: usize, parent: Option<usize>) {
    out.push_str(&format!("[[segment]]\nname = \"s{i}\"\n"));
    if let Some(p) = parent {
        out.push_str(&format!("parent = \"s{p}\"\n"));
    }
    out.push_str("mass = 1.0\ncom = [0.0, 0.0, -0.1]\ninertia = [0.01, 0.01, 0.005]\n");
    if parent.is_some() {
        out.push_str(&format!(
            "joint = {{ name = \"j{i}\", axes = \"X\", origin = [0.0, 0.0, -0.2], dofs = [\"q{i}\"] }}\n"
        ));
    }
}

/// `n` segments, each the child of the previous one (`chain`) or all children of `s0`; the last
/// one is the foot of the one single-stance phase.
fn generated_spec(n: usize, chain: bool) -> String {
    let mut s = String::from("name = \"big\"\n");
    for i in 0..n {
        push_segment(&mut s, i, (i > 0).then(|| if chain { i - 1 } else { 0 }));
    }
    let foot = n - 1;
    s.push_str(&format!(
        "[rollover]\ndof = \"roll\"\n[[rollover.foot]]\nsegment = \"s{foot}\"\n\
         rocker = {{ radius = 0.3, centre = [0.0, 0.0, 0.1] }}\n\
         [[phase]]\nname = \"stand\"\nkind = \"single_stance\"\nstance = \"s{foot}\"\nsupport = [\"s{foot}\"]\n"
    ));
    s
}

/// Runs `f` on a thread with the default stack (2 MiB), failing if it takes longer than
/// `seconds` (a quadratic or cubic validation of these sizes would take minutes or hours).
fn within_seconds<T: Send + 'static>(seconds: u64, f: impl FnOnce() -> T + Send + 'static) -> T {
    let (tx, rx) = std::sync::mpsc::channel();
    std::thread::spawn(move || {
        let _ = tx.send(f());
    });
    match rx.recv_timeout(std::time::Duration::from_secs(seconds)) {
        Ok(x) => x,
        Err(std::sync::mpsc::RecvTimeoutError::Timeout) => {
            panic!("not done after {seconds} s: something is not linear")
        }
        Err(e) => panic!("the worker panicked (a stack overflow aborts instead): {e}"),
    }
}

/// Segments of the large-spec tests: 20 000 in a debug build (50 000 in the benchmark,
/// `benches/validation.rs`), 50 000 optimised.
const LARGE: usize = if cfg!(debug_assertions) {
    20_000
} else {
    50_000
};

#[test]
fn a_deep_chain_loads_and_plans_on_a_normal_stack() {
    let (segments, depth, steps) = within_seconds(120, || {
        let text = generated_spec(LARGE, true);
        let model = load_ok("chain.toml", &text);
        // The canonical order of a chain is the chain.
        let depth = (1..model.segments.len())
            .filter(|&i| model.segments[i].parent == Some(i - 1))
            .count();
        let reference = gaitgen::dynamics::Reference::new(&model);
        let plan = reference.plan(0).expect("one phase");
        let steps = plan.kinematics.steps.len();
        assert_eq!(plan.kinematics.root(), LARGE - 1, "rooted at the foot");
        (model.segments.len(), depth, steps)
    });
    assert_eq!(segments, LARGE);
    assert_eq!(depth, LARGE - 1);
    assert_eq!(steps, LARGE);
}

#[test]
fn a_flat_tree_of_many_segments_loads_and_plans() {
    let (segments, children) = within_seconds(120, || {
        let model = load_ok("flat.toml", &generated_spec(LARGE, false));
        let _ = gaitgen::dynamics::Reference::new(&model);
        (model.segments.len(), model.segments[0].children.len())
    });
    assert_eq!((segments, children), (LARGE, LARGE - 1));
}

#[test]
fn a_cycle_in_a_deep_chain_is_found_once_and_fast() {
    // s0 is the root of nothing: it hangs on the last segment, closing a cycle of all of them.
    let n = LARGE;
    let text = generated_spec(n, true).replacen(
        "name = \"s0\"\n",
        &format!("name = \"s0\"\nparent = \"s{}\"\n", n - 1),
        1,
    );
    let text = text.replacen(
        "inertia = [0.01, 0.01, 0.005]\n",
        "inertia = [0.01, 0.01, 0.005]\njoint = { name = \"j0\", axes = \"X\", origin = [0.0, 0.0, 0.0], dofs = [\"q0\"] }\n",
        1,
    );
    let e = within_seconds(120, move || gaitgen::load_spec(ORIGIN, &text).unwrap_err());
    let messages: Vec<&str> = e.diagnostics.iter().map(|d| d.message.as_str()).collect();
    assert!(
        messages.contains(&"the segments have no root: every segment has a parent"),
        "{messages:?}"
    );
    let cycles: Vec<&&str> = messages
        .iter()
        .filter(|m| m.starts_with("the parents form a cycle"))
        .collect();
    // Reported once, at its first member, and shown by its ends.
    let mut shown = vec!["s0".to_string()];
    shown.extend((1..10).map(|k| format!("s{}", n - k)));
    shown.push(format!("({} more)", n - 20));
    shown.extend((1..=10).rev().map(|k| format!("s{k}")));
    shown.push("s0".into());
    let expected = format!("the parents form a cycle: {}", shown.join(" -> "));
    assert_eq!(cycles, [&expected.as_str()]);
    assert_eq!(e.diagnostics.len(), 4, "{messages:?}"); // and the foot is no leaf, twice
}

#[test]
fn thousands_of_errors_are_found_and_shown_fast() {
    // Every parent misspelled (far from every name) and every mass zero: 2 x 4 000 errors, each
    // rendered with its line; the hints list a few names, not all 4 000.
    let n = 4_000;
    let text = generated_spec(n, true)
        .replace("parent = \"s", "parent = \"unknown_parent_s")
        .replace("mass = 1.0\n", "mass = 0.0\n");
    let (shown, lines, longest_hint) = within_seconds(120, move || {
        let e = gaitgen::load_spec(ORIGIN, &text).unwrap_err();
        let longest = e
            .diagnostics
            .iter()
            .filter_map(|d| d.hint.as_ref().map(String::len))
            .max();
        (e.to_string(), e.summary_lines(), longest)
    });
    assert!(lines.len() >= 2 * (n - 1), "{}", lines.len());
    assert!(
        lines.iter().any(|l| l.starts_with("spec.toml:")
            && l.ends_with("unknown parent `unknown_parent_s3998` of segment `s3999`")),
        "{:?}",
        &lines[lines.len() - 3..]
    );
    assert!(shown.contains("and 3980 more"), "the hints list 20 names");
    assert!(longest_hint.unwrap() < 400, "{longest_hint:?}");
}

#[test]
fn more_segments_than_allowed() {
    // Built from a spec value (reading 100 001 segments in a debug build would be slow).
    let (spec, d) = gaitgen::spec::from_toml(BASE);
    assert!(d.is_empty());
    let mut spec = spec.unwrap();
    let extra = spec.segments[4].clone();
    spec.segments.resize(100_001, extra);
    let d = gaitgen::Model::from_spec(&spec).unwrap_err();
    assert_eq!(d.len(), 1, "{d:?}");
    assert_eq!(
        d[0].message,
        "the spec has 100001 segments, more than the 100000 allowed"
    );
    assert!(d[0].hint.is_some());
}

#[test]
fn more_phases_than_allowed() {
    let one = "[[phase]]\nname = \"single\"\nkind = \"single_stance\"\nstance = \"r_foot\"\nsupport = [\"r_foot\"]\n";
    let mut text = BASE.replace(one, "");
    for i in 0..1_001 {
        text.push_str(&one.replace("\"single\"", &format!("\"single_{i}\"")));
    }
    check(
        &text,
        &[expect(
            at(&text, "[[phase]]\nname = \"single_999\""),
            &["the spec has 1002 phases, more than the 1000 allowed"],
        )],
    );
}

// ---------------------------------------------------------------------------------------------
// The ranges of numbers: every number that enters lies in a physically meaningful, numerically
// safe range, and an error names its place and the range.

#[test]
fn a_segment_mass_above_the_range() {
    for (value, shown) in [
        ("1e308", "1e308"),
        ("1.5e4", "1.5e4"),
        ("10000.5", "1.00005e4"),
    ] {
        let text = r_foot_mass(value);
        check(
            &text,
            &[expect(
                at_in(&text, &format!("mass = {value}\n"), 7),
                &[&*format!("mass of segment `r_foot` is {shown} kg, outside (0, 1e4] kg").leak()],
            )
            .hint("(0, 1e4] kg")],
        );
    }
    // The limit itself is allowed.
    load_ok(ORIGIN, &r_foot_mass("1e4"));
}

#[test]
fn a_tiny_positive_mass_is_allowed() {
    load_ok(ORIGIN, &r_foot_mass("5e-324"));
}

#[test]
fn the_total_mass_is_bounded() {
    // 101 segments of 1e4 kg: the 101st (counting the base's five) takes the total over 1e6 kg.
    let mut segments = String::new();
    for i in 0..101 {
        segments.push_str(&format!(
            "[[segment]]\nname = \"rock{i}\"\nparent = \"pelvis\"\nmass = 1e4\ncom = [0.0, 0.0, 0.0]\ninertia = [1.0, 1.0, 1.0]\njoint = {{ name = \"rock_j{i}\", axes = \"X\", origin = [0.0, 0.0, 0.0], dofs = [\"rock_q{i}\"] }}\n\n"
        ));
    }
    let text = with_segments(BASE, &segments);
    let e = check(
        &text,
        &[expect(
            at_in(
                &text,
                "name = \"rock99\"\nparent = \"pelvis\"\nmass = 1e4",
                41,
            ),
            &[
                "the total mass of the segments is 1.0100262e6 kg, more than 1e6 kg",
                "at segment `rock99`",
            ],
        )],
    );
    // Not 309 digits, whatever the masses.
    assert!(e.to_string().len() < 1000);
}

#[test]
fn a_centre_of_mass_out_of_range_names_the_component() {
    let text = base_with("com = [0.0, 0.05, -0.03]", "com = [0.0, 0.05, 1e308]");
    check(
        &text,
        &[expect(
            at(&text, "[0.0, 0.05, 1e308]"),
            &["`com[2]` of segment `r_foot` is 1e308 m, outside [-1e3, 1e3] m"],
        )
        .hint("[-1e3, 1e3] m")],
    );
    load_ok(
        ORIGIN,
        &base_with("com = [0.0, 0.05, -0.03]", "com = [1e3, -1e3, -1e3]"),
    );
}

#[test]
fn a_joint_origin_out_of_range() {
    let text = base_with(
        "origin = [0.0, 0.0, -0.8]",
        "origin = [-1e308, 0.0, -1000.5]",
    );
    check(
        &text,
        &[
            expect(
                at(&text, "[-1e308, 0.0, -1000.5]"),
                &["`origin[0]` of joint `r_ankle` is -1e308 m, outside [-1e3, 1e3] m"],
            ),
            expect(
                at(&text, "[-1e308, 0.0, -1000.5]"),
                &["`origin[2]` of joint `r_ankle` is -1.0005e3 m, outside [-1e3, 1e3] m"],
            ),
        ],
    );
}

#[test]
fn principal_inertias_out_of_range() {
    let text = r_foot_inertia("[1e308, 1e308, 1e308]");
    let e = check(
        &text,
        &[0, 1, 2].map(|k| {
            expect(
                at(&text, "[1e308, 1e308, 1e308]"),
                &[[
                    "`inertia[0]` of segment `r_foot` is 1e308 kg m^2, outside [-1e6, 1e6] kg m^2",
                    "`inertia[1]` of segment `r_foot` is 1e308 kg m^2",
                    "`inertia[2]` of segment `r_foot` is 1e308 kg m^2",
                ][k]],
            )
        }),
    );
    // No word on definiteness or the triangle inequality of such numbers.
    assert!(!e.to_string().contains("definite"));
    load_ok(ORIGIN, &r_foot_inertia("[1e6, 1e6, 1e6]"));
}

#[test]
fn a_full_inertia_entry_out_of_range() {
    let m = "[[0.004, 0.0, 0.0], [0.0, 0.001, -2e6], [0.0, -2e6, 0.0042]]";
    let text = r_foot_inertia(m);
    check(
        &text,
        &[
            expect(
                at(&text, m),
                &["`inertia[1][2]` of segment `r_foot` is -2e6 kg m^2, outside [-1e6, 1e6] kg m^2"],
            ),
            expect(
                at(&text, m),
                &["`inertia[2][1]` of segment `r_foot` is -2e6"],
            ),
        ],
    );
}

#[test]
fn gravity_out_of_range() {
    let text = base_with(
        "name = \"walker\"\n",
        "name = \"walker\"\ngravity = [0.0, 0.0, -1e308]\n",
    );
    check(
        &text,
        &[expect(
            at(&text, "[0.0, 0.0, -1e308]"),
            &["`gravity[2]` of the spec is -1e308 m/s^2, outside [-1e3, 1e3] m/s^2"],
        )],
    );
}

#[test]
fn a_rocker_radius_and_centre_out_of_range() {
    let text = base_with(
        "rocker = { radius = 0.3, centre = [0.0, 0.05, 0.2] }",
        "rocker = { radius = 1e308, centre = [0.0, 2e3, 0.2] }",
    );
    check(
        &text,
        &[
            expect(
                at(&text, "1e308"),
                &["the radius of the rocker of `r_foot` is 1e308 m, outside [0, 1e3] m"],
            ),
            expect(
                at(&text, "[0.0, 2e3, 0.2]"),
                &["`centre[1]` of the rocker of `r_foot` is 2e3 m, outside [-1e3, 1e3] m"],
            ),
        ],
    );
}

#[test]
fn polynomial_coefficients_out_of_range() {
    let text = base_with("z = [0.08, 0.01]", "z = [0.08, 1e308]");
    check(
        &text,
        &[expect(
            at(&text, "[0.08, 1e308]"),
            &[
                "coefficient `z[1]` of the rollover of `l_foot` is 1e308 m/rad^i, outside [-1e6, 1e6] m/rad^i",
            ],
        )],
    );
}

#[test]
fn too_many_polynomial_coefficients() {
    let many = format!("[{}]", vec!["0.01"; 17].join(", "));
    let text = base_with("x = [0.0]", &format!("x = {many}"));
    check(
        &text,
        &[expect(
            at(&text, &many),
            &["polynomial `x` of the rollover of `l_foot` has 17 coefficients, more than 16"],
        )
        .hint("degree at most 15")],
    );
}

fn with_body(body: &str) -> String {
    base_with(
        "name = \"walker\"\n",
        &format!("name = \"walker\"\n\n[body]\n{body}\n"),
    )
}

#[test]
fn a_body_mass_of_zero_or_out_of_range() {
    for (value, shown) in [("0.0", "0"), ("-75.0", "-75"), ("1e308", "1e308")] {
        let text = with_body(&format!("mass = {value}\nheight = 1.75"));
        check(
            &text,
            &[expect(
                at_in(&text, &format!("mass = {value}\nheight"), 7),
                &[&*format!("the `[body]` mass is {shown} kg, outside (0, 1e4] kg").leak()],
            )],
        );
    }
}

#[test]
fn a_body_height_out_of_range() {
    for (value, shown) in [("0.0", "0"), ("10.5", "10.5"), ("-1e308", "-1e308")] {
        let text = with_body(&format!("mass = 75.0\nheight = {value}"));
        check(
            &text,
            &[expect(
                at_in(&text, &format!("height = {value}"), 9),
                &[&*format!("the `[body]` height is {shown} m, outside (0, 10] m").leak()],
            )],
        );
    }
}

#[test]
fn rescaling_beyond_the_ranges_is_an_error() {
    let model = load_ok(ORIGIN, &with_body("mass = 75.0\nheight = 1.75"));
    assert!(model.scaled(80.0, 1.8).is_ok());
    let e = model.scaled(1e308, 1.75).unwrap_err().to_string();
    assert_eq!(e, "the body mass is 1e308 kg, outside (0, 1e4] kg");
    let e = model.scaled(75.0, 20.0).unwrap_err().to_string();
    assert_eq!(e, "the height is 20 m, outside (0, 10] m");
    // A segment of 7.1 kg in a 75 kg body becomes more than 1e4 kg... in a 1e4 kg body it is
    // 946.7 kg, within; a reference body of 1 kg makes it 7.1e4 kg.
    let light = load_ok(ORIGIN, &with_body("mass = 1.0\nheight = 1.75"));
    let e = light.scaled(1e4, 1.75).unwrap_err().to_string();
    assert!(
        e.starts_with("the mass of segment `")
            && e.contains("after rescaling is")
            && e.ends_with("outside (0, 1e4] kg"),
        "{e}"
    );
}

/// A walker at the extremes of every range: two legs of 45 three-DOF segments of 1e4 kg (the
/// total just under 1e6 kg) with centres of mass and joint origins 1e3 m away, inertias with
/// entries of 1e6 kg m^2, gravity of 1e3 m/s^2 on every axis, a rocker foot of radius 1e3 m and
/// centre 1e3 m away, a polynomial foot with 16 coefficients of 1e6, a body of 1e4 kg and 10 m,
/// and one segment of the smallest positive mass.
fn extreme_spec() -> String {
    let mut s = String::from(
        "name = \"extreme\"\ngravity = [1e3, -1e3, -1e3]\n[body]\nmass = 1e4\nheight = 10.0\n\n\
         [[segment]]\nname = \"pelvis\"\nmass = 1e4\ncom = [1e3, 1e3, -1e3]\n\
         inertia = [[1e6, 4e5, -1e5], [4e5, 1e6, 2e5], [-1e5, 2e5, 1e6]]\n\n\
         [[segment]]\nname = \"feather\"\nparent = \"pelvis\"\nmass = 5e-324\ncom = [0.0, 0.0, 0.0]\n\
         inertia = [1e-300, 1e-300, 1e-300]\n\
         joint = { name = \"feather_j\", axes = \"ZXY\", origin = [-1e3, 1e3, 1e3], dofs = [\"fz\", \"fx\", \"fy\"] }\n\n",
    );
    for side in ["r", "l"] {
        for i in 0..45 {
            let parent = if i == 0 {
                "pelvis".to_string()
            } else {
                format!("{side}{}", i - 1)
            };
            let name = if i == 44 {
                format!("{side}_foot")
            } else {
                format!("{side}{i}")
            };
            let sign = if i % 2 == 0 { "" } else { "-" };
            s.push_str(&format!(
                "[[segment]]\nname = \"{name}\"\nparent = \"{parent}\"\nmass = 1e4\n\
                 com = [{sign}1e3, 1e3, -1e3]\ninertia = [1e6, 1e6, 1e6]\n\
                 joint = {{ name = \"{side}j{i}\", axes = \"XYZ\", origin = [1e3, {sign}1e3, -1e3], \
                 dofs = [\"{side}x{i}\", \"{side}y{i}\", \"{side}z{i}\"] }}\n\n"
            ));
        }
    }
    let poly = |sign: &str| {
        let c: Vec<String> = (0..16)
            .map(|i| format!("{}1e6", if i % 2 == 0 { sign } else { "" }))
            .collect();
        format!("[{}]", c.join(", "))
    };
    s.push_str(&format!(
        "[rollover]\ndof = \"roll\"\n\
         [[rollover.foot]]\nsegment = \"r_foot\"\nrocker = {{ radius = 1e3, centre = [1e3, -1e3, 1e3] }}\n\
         [[rollover.foot]]\nsegment = \"l_foot\"\npolynomial = {{ x = {}, y = {}, z = {} }}\n\n\
         [[phase]]\nname = \"double\"\nkind = \"double_stance\"\nstance = \"l_foot\"\n\
         support = [\"r_foot\", \"l_foot\"]\nheel_strike = \"r_foot\"\n\n\
         [[phase]]\nname = \"right\"\nkind = \"single_stance\"\nstance = \"r_foot\"\nsupport = [\"r_foot\"]\n\n\
         [[phase]]\nname = \"left\"\nkind = \"single_stance\"\nstance = \"l_foot\"\nsupport = [\"l_foot\"]\n",
        poly(""),
        poly("-"),
        poly("")
    ));
    s
}

#[test]
fn at_the_extremes_of_every_range_the_loads_are_finite() {
    let model = load_ok("extreme.toml", &extreme_spec());
    assert!(model.total_mass() <= 1e6 && model.total_mass() > 9e5);
    let mut reference = gaitgen::dynamics::Reference::new(&model);
    let n = model.dofs.len();
    // Deterministic states: every sign pattern of the largest velocities and accelerations,
    // angles anywhere in [-1e3, 1e3] rad (the rollover angle too).
    let mut seed = 0x2545_f491_4f6c_dd1du64;
    let mut next = move || {
        seed ^= seed << 13;
        seed ^= seed >> 7;
        seed ^= seed << 17;
        (seed >> 11) as f64 / (1u64 << 53) as f64 * 2.0 - 1.0
    };
    let mut largest = 0.0f64;
    for state in 0..12 {
        let (q, qd, qdd): (Vec<f64>, Vec<f64>, Vec<f64>) = match state {
            0 => (vec![1e3; n], vec![1e3; n], vec![1e5; n]),
            1 => (vec![-1e3; n], vec![-1e3; n], vec![-1e5; n]),
            2 => (vec![0.0; n], vec![1e3; n], vec![-1e5; n]),
            3 => (
                (0..n).map(|i| i as f64 * 0.7).collect(),
                (0..n)
                    .map(|i| if i % 2 == 0 { 1e3 } else { -1e3 })
                    .collect(),
                (0..n)
                    .map(|i| if i % 3 == 0 { 1e5 } else { -1e5 })
                    .collect(),
            ),
            _ => (
                (0..n).map(|_| 1e3 * next()).collect(),
                (0..n).map(|_| 1e3 * next().signum()).collect(),
                (0..n).map(|_| 1e5 * next().signum()).collect(),
            ),
        };
        for phase in 0..model.phases.len() {
            for sta in [0.0, 0.5, 1.0] {
                let input = gaitgen::dynamics::Input {
                    q: &q,
                    qd: &qd,
                    qdd: &qdd,
                    sta,
                    external: None,
                };
                let out = reference.solve(phase, &input).expect("valid input");
                let values = out
                    .joint_force
                    .iter()
                    .chain(&out.joint_moment)
                    .flat_map(|v| v.iter().copied())
                    .chain(out.ground.iter().flat_map(|g| {
                        g.force
                            .iter()
                            .chain(g.moment.iter())
                            .copied()
                            .chain(g.cop)
                            .chain([g.free_moment])
                    }))
                    .chain(out.tau.iter().copied())
                    .chain(out.residual.force.iter().copied())
                    .chain(out.residual.moment.iter().copied());
                for x in values {
                    assert!(
                        x.is_finite(),
                        "state {state}, phase {phase}, sta {sta}: {x}"
                    );
                    largest = largest.max(x.abs());
                }
            }
        }
    }
    // Far from overflow (f64 reaches 1.8e308).
    assert!(largest < 1e150, "{largest:e}");
    println!("largest load at the extremes: {largest:e}");
}

// ---------------------------------------------------------------------------------------------
// Duplicate keys: named, at the second occurrence, with the first.

#[test]
fn a_duplicate_key_in_a_segment_is_named_with_its_first_occurrence() {
    let text = base_with("mass = 1.0\n", "mass = 1.0\nmass = 2.0\n");
    let e = check(
        &text,
        &[expect(
            at(&text, "mass = 2.0"),
            &["invalid TOML: duplicate key `mass`"],
        )
        .first_used_at(at(&text, "mass = 1.0"))],
    );
    assert_eq!(at(&text, "mass = 2.0"), "spec.toml:21:1");
    let shown = e.to_string();
    assert!(
        shown.starts_with("error: spec.toml:21:1: invalid TOML: duplicate key `mass`\n"),
        "{shown}"
    );
    assert!(
        shown.contains("  = note: spec.toml:20:1: first used here\n"),
        "{shown}"
    );
}

#[test]
fn a_table_opened_twice_is_named_with_its_first_header() {
    let text = base_with("[rollover]\n", "[rollover]\ndof = \"roll\"\n\n[rollover]\n");
    let text = edit(
        &text,
        "dof = \"roll\"\n\n[[rollover.foot]]",
        "\n[[rollover.foot]]",
    );
    check(
        &text,
        &[expect(
            at_nth_in(&text, "[rollover]", 1, 1),
            &["invalid TOML: duplicate key `rollover`"],
        )
        .first_used_at(at_nth_in(&text, "[rollover]", 0, 1))],
    );
}

#[test]
fn a_duplicate_key_in_an_inline_table() {
    let text = base_with(
        "joint = { name = \"r_ankle\",",
        "joint = { name = \"r_ankle\", name = \"ankle\",",
    );
    check(
        &text,
        &[expect(
            at(&text, "name = \"ankle\""),
            &["invalid TOML: duplicate key `name`"],
        )
        .first_used_at(at(&text, "name = \"r_ankle\""))],
    );
}

#[test]
fn an_array_of_tables_reopened_as_a_table() {
    let text = base_with(
        "[[segment]]\nname = \"l_foot\"",
        "[segment]\nname = \"l_foot\"",
    );
    check(
        &text,
        &[expect(
            at_in(&text, "[segment]\nname = \"l_foot\"", 1),
            &["invalid TOML: duplicate key `segment`"],
        )
        .first_used_at(at_nth_in(&text, "[[segment]]", 0, 2))],
    );
}

// ---------------------------------------------------------------------------------------------
// General joints (OpenSim's): each mistake at its place.

const GENERAL: &str = include_str!("models/general_legs.toml");

#[test]
fn general_joints_load() {
    let m = load_ok("general_legs.toml", GENERAL);
    assert_eq!(m.general_joints.len(), 4);
    assert_eq!(m.splines.len(), 6);
}

#[test]
fn a_general_joints_mistakes_are_located() {
    // A step's DOF that is not the joint's.
    let t = GENERAL.replacen("dof = \"knee_angle\"", "dof = \"knee_angel\"", 1);
    check(
        &t,
        &[expect(
            at(&t, "\"knee_angel\""),
            &["`knee_angel` is not a DOF of joint `knee`"],
        )
        .hint("did you mean `knee_angle`?")],
    );
    // A zero axis.
    let t = GENERAL.replacen("rotate = [0.0, 0.0, 1.0]", "rotate = [0.0, 0.0, 0.0]", 1);
    check(
        &t,
        &[expect(
            at(&t, "[0.0, 0.0, 0.0]\ndof"),
            &["axis of a step of joint `knee` is zero"],
        )],
    );
    // Knots that do not increase.
    let t = GENERAL.replacen("x = [-3.0, -0.8, -0.4,", "x = [-3.0, -0.8, -0.9,", 1);
    check(
        &t,
        &[expect(
            at(&t, "[-3.0, -0.8, -0.9,"),
            &["do not increase at `x[2]`"],
        )],
    );
    // A function without a DOF, a value with one.
    let t = GENERAL.replacen(
        "rotate = [1.0, 0.0, 0.0]\nvalue = 0.15",
        "rotate = [1.0, 0.0, 0.0]\nlinear = [1.0, 0.0]",
        1,
    );
    check(
        &t,
        &[expect(
            at(&t, "[1.0, 0.0]"),
            &["has a function but no `dof`"],
        )],
    );
    // A DOF no step moves.
    let t = GENERAL.replacen(
        "dofs = [\"knee_angle\"]",
        "dofs = [\"knee_angle\", \"knee_spare\"]",
        1,
    );
    check(
        &t,
        &[expect(
            at(&t, "\"knee_spare\""),
            &["DOF `knee_spare` of joint `knee` moves no step"],
        )],
    );
    // Steps and `origin` together; a root with a letter-axis joint is still refused.
    let t = GENERAL.replacen(
        "dofs = [\"knee_angle\"]",
        "dofs = [\"knee_angle\"]\norigin = [0.0, 0.0, 0.0]",
        1,
    );
    check(
        &t,
        &[expect(
            at(&t, "[0.0, 0.0, 0.0]\nframe"),
            &["joint `knee` has `step`s and `origin`"],
        )],
    );
    // An out-of-range frame.
    let t = GENERAL.replacen(
        "origin = [0.0, -0.02, 0.005]",
        "origin = [0.0, -2e3, 0.005]",
        1,
    );
    check(
        &t,
        &[expect(
            at(&t, "[0.0, -2e3, 0.005]"),
            &["`frame.origin[1]` of joint `knee`", "outside"],
        )],
    );
}

#[test]
fn rescaling_a_model_with_general_joints_is_refused() {
    let t = GENERAL.replacen(
        "gravity = [0.0, -9.80665, 0.0]",
        "gravity = [0.0, -9.80665, 0.0]\n[body]\nmass = 9.2\nheight = 1.0\n",
        1,
    );
    let m = load_ok("general_legs.toml", &t);
    let e = m.scaled(70.0, 1.7).unwrap_err().to_string();
    assert!(e.contains("joint `knee` is a general joint"), "{e}");
}

#[test]
fn contact_points_need_rockers() {
    let text = base_with(
        "heel_strike = \"r_foot\"\n",
        "heel_strike = \"r_foot\"\ncop = \"contact_points\"\n",
    );
    check(
        &text,
        &[expect(
            at(&text, "\"contact_points\""),
            &["`cop = \"contact_points\"` in phase `double` needs a rocker under each foot; `l_foot` has a polynomial profile"],
        )
        .hint("rocker = { radius, centre }")],
    );
}

#[test]
fn a_cop_rule_in_single_stance() {
    let text = base_with(
        "support = [\"r_foot\"]\n",
        "support = [\"r_foot\"]\ncop = \"total\"\n",
    );
    check(
        &text,
        &[expect(
            at(&text, "\"total\""),
            &["single-stance phase `single` has a `cop` rule"],
        )],
    );
}

#[test]
fn unknown_cop_rule() {
    let text = base_with(
        "heel_strike = \"r_foot\"\n",
        "heel_strike = \"r_foot\"\ncop = \"middle\"\n",
    );
    check(
        &text,
        &[expect(
            at(&text, "\"middle\""),
            &["unknown centre-of-pressure rule `middle`"],
        )
        .hint_is(gaitgen::spec::CopRule::HINT)],
    );
}

#[test]
fn a_generate_list_is_read_into_the_model() {
    let text = base_with(
        "support = [\"r_foot\"]\n",
        "support = [\"r_foot\"]\ngenerate = [\"frames\", \"vjp\"]\n",
    );
    let m = load_ok(ORIGIN, &text);
    let (double, single) = (m.phases[0].functions, m.phases[1].functions);
    assert_eq!(double, gaitgen::model::PhaseFunctions::ALL);
    assert!(single.vjp && single.frames && !single.frames_vjp && !single.forward_dynamics);
    let text = base_with(
        "support = [\"r_foot\"]\n",
        "support = [\"r_foot\"]\ngenerate = []\n",
    );
    let m = load_ok(ORIGIN, &text);
    assert_eq!(
        m.phases[1].functions,
        gaitgen::model::PhaseFunctions::of([])
    );
}

#[test]
fn unknown_generated_function() {
    let text = base_with(
        "support = [\"r_foot\"]\n",
        "support = [\"r_foot\"]\ngenerate = [\"vjp\", \"jacobian\"]\n",
    );
    check(
        &text,
        &[expect(
            at(&text, "\"jacobian\""),
            &["unknown generated function `jacobian`"],
        )
        .hint_is(gaitgen::spec::PhaseFunction::HINT)],
    );
}

#[test]
fn a_generate_list_that_is_not_a_list_of_strings() {
    let text = base_with(
        "support = [\"r_foot\"]\n",
        "support = [\"r_foot\"]\ngenerate = \"vjp\"\n",
    );
    check(
        &text,
        &[expect(
            at(&text, "\"vjp\""),
            &["`generate` must be an array of strings"],
        )
        .any_hint()],
    );
}

#[test]
fn a_generated_function_listed_twice() {
    let text = base_with(
        "support = [\"r_foot\"]\n",
        "support = [\"r_foot\"]\ngenerate = [\"vjp\", \"frames\", \"vjp\"]\n",
    );
    let e = errors(&text);
    assert_eq!(e.diagnostics.len(), 1, "{}", dump(&e));
    let d = &e.diagnostics[0];
    assert_eq!(e.source().locate(d.span), at_nth(&text, "\"vjp\"", 1));
    assert!(
        d.message
            .contains("`vjp` is listed twice in the `generate` list of phase `single`"),
        "{}",
        d.message
    );
    let (first, _) = d.note.as_ref().expect("a note at the first");
    assert_eq!(e.source().locate(Some(*first)), at_nth(&text, "\"vjp\"", 0));
}

#[test]
fn forward_dynamics_in_a_stance_phase() {
    let text = base_with(
        "support = [\"r_foot\"]\n",
        "support = [\"r_foot\"]\ngenerate = [\"forward_dynamics\"]\n",
    );
    check(
        &text,
        &[expect(
            at(&text, "\"forward_dynamics\""),
            &["stance phase `single` has no forward dynamics to generate"],
        )
        .hint("belong to a floating phase")],
    );
}

#[test]
fn the_distributed_method_in_a_stance_phase() {
    for name in ["distributed", "distributed_vjp"] {
        let text = base_with(
            "support = [\"r_foot\"]\n",
            &format!("support = [\"r_foot\"]\ngenerate = [\"{name}\"]\n"),
        );
        check(
            &text,
            &[expect(
                at(&text, &format!("\"{name}\"")),
                &["stance phase `single` has no distributed method to generate"],
            )
            .hint("belong to a floating phase")],
        );
    }
}
