//! No input makes `gaitgen::load_spec` panic, and whatever loads satisfies the `Model`
//! invariants.
//!
//! Three kinds of input: arbitrary strings; mutations of valid specs (byte ranges deleted,
//! characters inserted, lines duplicated or swapped, numbers and names replaced); and structured
//! random specs (random trees with out-of-range and self parents, random axis strings, masses,
//! inertias, rollover profiles and phases). The runs are deterministic (fixed seed) and persist
//! no failure files.
//!
//! No panic is tolerated: any panic, for any input, fails the property that found it.

use std::panic::{AssertUnwindSafe, catch_unwind};

use gaitgen::Model;
use gaitgen::model::DofOwner;
use proptest::prelude::*;
use proptest::strategy::ValueTree;
use proptest::test_runner::{Config, RngSeed, TestRunner};

fn config(cases: u32) -> Config {
    Config {
        cases,
        failure_persistence: None,
        rng_seed: RngSeed::Fixed(0x6a17_9e4e),
        max_shrink_iters: 2_000,
        ..Config::default()
    }
}

// ---------------------------------------------------------------------------------------------
// The check.

/// The invariants listed on [`Model`].
fn model_invariants(m: &Model) -> Result<(), String> {
    if m.segments.is_empty() {
        return Err("no segments".into());
    }
    if m.segments[0].parent.is_some() {
        return Err("segment 0 has a parent".into());
    }
    if m.segments[0].joint.is_some() {
        return Err("the root has a joint".into());
    }
    for (i, s) in m.segments.iter().enumerate().skip(1) {
        match s.parent {
            Some(p) if p < i => {}
            other => return Err(format!("segment {i} `{}` has parent {other:?}", s.name)),
        }
        if s.joint.is_none() {
            return Err(format!("segment {i} `{}` has no joint", s.name));
        }
    }
    for (i, s) in m.segments.iter().enumerate() {
        for &c in &s.children {
            if m.segments.get(c).and_then(|c| c.parent) != Some(i) {
                return Err(format!("child {c} of {i} does not have {i} as its parent"));
            }
        }
    }
    let joint_dofs: usize = m.joints().map(|(_, j)| j.kind.dof_count()).sum();
    // The rollover DOF, the joints' and a floating base's six.
    let base = if m.floating.is_some() { 6 } else { 0 };
    if m.dofs.len() != 1 + joint_dofs + base {
        return Err(format!(
            "{} DOFs, expected 1 + {joint_dofs} + {base}",
            m.dofs.len()
        ));
    }
    if m.dofs[0].owner != DofOwner::Rollover || m.rollover.dof != 0 {
        return Err("DOF 0 is not the rollover DOF".into());
    }
    let mut next = 1;
    if let Some(f) = &m.floating {
        if f.first_dof != 1
            || (0..6).any(|k| m.dofs[1 + k].owner != DofOwner::Floating { index: k })
        {
            return Err("the floating base's DOFs are not 1 to 6".into());
        }
        next = 7;
    }
    for (i, j) in m.joints() {
        if j.first_dof != next {
            return Err(format!(
                "joint of segment {i} starts at DOF {}",
                j.first_dof
            ));
        }
        next += j.kind.dof_count();
    }
    let mut names: Vec<&str> = m.segments.iter().map(|s| s.name.as_str()).collect();
    names.sort_unstable();
    if names.windows(2).any(|w| w[0] == w[1]) {
        return Err("duplicate segment names".into());
    }
    for p in &m.phases {
        // A floating phase is rooted at the anatomical root; its supports are its loads.
        if p.kind != gaitgen::spec::PhaseKind::Floating && p.supports.first() != Some(&p.stance) {
            return Err(format!("phase `{}`: the stance foot is not first", p.name));
        }
        for &s in &p.supports {
            if !m.segments[s].children.is_empty() || m.rollover.foot_index(s).is_none() {
                return Err(format!("phase `{}`: support {s} is not a foot", p.name));
            }
        }
    }
    Ok(())
}

/// What loading a text gave.
#[derive(Debug, PartialEq, Eq)]
enum Outcome {
    Loaded,
    Rejected,
}

/// Loads `text`: it must not panic, and what loads must be a sound model,
/// what is rejected must say why.
fn check(text: &str) -> Result<Outcome, TestCaseError> {
    let result = catch_unwind(AssertUnwindSafe(|| gaitgen::load_spec("fuzz.toml", text)));
    match result {
        Err(_) => Err(TestCaseError::fail(format!(
            "load_spec panicked on:\n{text}"
        ))),
        Ok(Ok(model)) => {
            model_invariants(&model).map_err(|e| {
                TestCaseError::fail(format!("{e}\nmodel: {model:#?}\ntext:\n{text}"))
            })?;
            Ok(Outcome::Loaded)
        }
        Ok(Err(errors)) => {
            prop_assert!(
                !errors.diagnostics.is_empty(),
                "rejected without a diagnostic:\n{text}"
            );
            // Rendering must not panic either, and every span lies in the text.
            let shown = errors.to_string();
            prop_assert!(shown.contains("error: fuzz.toml"), "{shown}");
            for d in &errors.diagnostics {
                if let Some(s) = d.span {
                    prop_assert!(
                        s.start <= s.end && s.end <= text.len(),
                        "span {s:?} outside the text of {} bytes: {}",
                        text.len(),
                        d.message
                    );
                }
            }
            Ok(Outcome::Rejected)
        }
    }
}

// ---------------------------------------------------------------------------------------------
// Valid specs to mutate.

const WALKER: &str = r#"name = "walker"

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
inertia = [[0.12, 0.0, 0.001], [0.0, 0.1, 0.0], [0.001, 0.0, 0.03]]

[segment.joint]
name = "l_hip"
axes = "XY"
origin = [-0.1, 0.0, -0.1]
dofs = ["l_hip_x", "l_hip_y"]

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

const VALID: [&str; 5] = [
    WALKER,
    include_str!("models/pendulum.toml"),
    include_str!("models/double_pendulum.toml"),
    include_str!("models/every_axis.toml"),
    include_str!("../generated-model/skeleton.toml"),
];

#[test]
fn the_specs_to_mutate_are_valid() {
    for text in VALID {
        assert_eq!(check(text).unwrap(), Outcome::Loaded, "{text}");
    }
}

/// The largest char boundary of `s` not after `i`.
fn floor_boundary(s: &str, i: usize) -> usize {
    let mut i = i.min(s.len());
    while !s.is_char_boundary(i) {
        i -= 1;
    }
    i
}

/// Byte ranges of number-like tokens (a digit, with the characters numbers are made of).
fn number_tokens(s: &str) -> Vec<(usize, usize)> {
    let b = s.as_bytes();
    let is_num = |c: u8| c.is_ascii_digit() || b"+-._eE".contains(&c);
    let mut out = Vec::new();
    let mut i = 0;
    while i < b.len() {
        if is_num(b[i]) && (i == 0 || !b[i - 1].is_ascii_alphanumeric() && b[i - 1] != b'_') {
            let start = i;
            while i < b.len() && is_num(b[i]) {
                i += 1;
            }
            if b[start..i].iter().any(u8::is_ascii_digit) {
                out.push((start, i));
            }
        } else {
            i += 1;
        }
    }
    out
}

/// Byte ranges of the insides of double-quoted strings without escapes.
fn quoted_names(s: &str) -> Vec<(usize, usize)> {
    let mut out = Vec::new();
    let mut open = None;
    for (i, c) in s.char_indices() {
        match (c, open) {
            ('"', None) => open = Some(i + 1),
            ('"', Some(start)) => {
                out.push((start, i));
                open = None;
            }
            ('\n', Some(_)) => open = None,
            _ => {}
        }
    }
    out
}

fn number_text() -> impl Strategy<Value = String> {
    prop_oneof![
        3 => prop::sample::select(vec![
            "nan", "+nan", "-nan", "inf", "+inf", "-inf", "-0.0", "0.0", "0", "-0", "1e308",
            "-1e308", "1e-320", "1e400", "5e-324", "1_000.5", "0x1F", "0o17", "0b101", "1.", ".5",
            "1e", "--1", "9223372036854775808", "-9223372036854775809", "\"1.0\"", "true", "[]",
        ])
        .prop_map(String::from),
        2 => any::<f64>().prop_map(|x| format!("{x:?}")),
        2 => (-1.0e3f64..1.0e3).prop_map(|x| format!("{x}")),
        1 => any::<i64>().prop_map(|n| n.to_string()),
    ]
}

/// One edit of a text.
#[derive(Clone, Debug)]
enum Mutation {
    Delete {
        at: prop::sample::Index,
        len: usize,
    },
    Insert {
        at: prop::sample::Index,
        what: String,
    },
    DuplicateLine {
        line: prop::sample::Index,
    },
    SwapLines {
        a: prop::sample::Index,
        b: prop::sample::Index,
    },
    Number {
        which: prop::sample::Index,
        text: String,
    },
    Name {
        which: prop::sample::Index,
        with: prop::sample::Index,
    },
}

fn mutation() -> impl Strategy<Value = Mutation> {
    let index = any::<prop::sample::Index>;
    prop_oneof![
        (index(), 0usize..60).prop_map(|(at, len)| Mutation::Delete { at, len }),
        (
            index(),
            "[\\[\\]{}=\",.#\n a-zA-Z0-9_\\-+é\u{0}\t\r\\\\']{1,12}"
        )
            .prop_map(|(at, what)| Mutation::Insert { at, what }),
        index().prop_map(|line| Mutation::DuplicateLine { line }),
        (index(), index()).prop_map(|(a, b)| Mutation::SwapLines { a, b }),
        (index(), number_text()).prop_map(|(which, text)| Mutation::Number { which, text }),
        (index(), index()).prop_map(|(which, with)| Mutation::Name { which, with }),
    ]
}

fn apply(text: &str, m: &Mutation) -> String {
    match m {
        Mutation::Delete { at, len } => {
            if text.is_empty() {
                return String::new();
            }
            let start = floor_boundary(text, at.index(text.len()));
            let end = floor_boundary(text, start + len);
            format!("{}{}", &text[..start], &text[end..])
        }
        Mutation::Insert { at, what } => {
            let i = floor_boundary(text, at.index(text.len() + 1));
            format!("{}{what}{}", &text[..i], &text[i..])
        }
        Mutation::DuplicateLine { line } => {
            let mut lines: Vec<&str> = text.split('\n').collect();
            let i = line.index(lines.len());
            lines.insert(i, lines[i]);
            lines.join("\n")
        }
        Mutation::SwapLines { a, b } => {
            let mut lines: Vec<&str> = text.split('\n').collect();
            let (i, j) = (a.index(lines.len()), b.index(lines.len()));
            lines.swap(i, j);
            lines.join("\n")
        }
        Mutation::Number { which, text: new } => {
            let tokens = number_tokens(text);
            if tokens.is_empty() {
                return text.to_string();
            }
            let (s, e) = tokens[which.index(tokens.len())];
            format!("{}{new}{}", &text[..s], &text[e..])
        }
        Mutation::Name { which, with } => {
            let names = quoted_names(text);
            if names.is_empty() {
                return text.to_string();
            }
            let (s, e) = names[which.index(names.len())];
            let (ws, we) = names[with.index(names.len())];
            format!("{}{}{}", &text[..s], &text[ws..we], &text[e..])
        }
    }
}

fn mutated_spec() -> impl Strategy<Value = String> {
    (
        prop::sample::select(VALID.to_vec()),
        prop::collection::vec(mutation(), 1..5),
    )
        .prop_map(|(base, ms)| ms.iter().fold(base.to_string(), |t, m| apply(&t, m)))
}

#[test]
fn the_mutation_helpers_find_numbers_and_names() {
    let t = "mass = -1.5e3\nname = \"r_foot\"\nx = [0, 2]\nname2 = \"a\"";
    let nums: Vec<&str> = number_tokens(t).iter().map(|&(s, e)| &t[s..e]).collect();
    assert_eq!(nums, ["-1.5e3", "0", "2"]);
    let names: Vec<&str> = quoted_names(t).iter().map(|&(s, e)| &t[s..e]).collect();
    assert_eq!(names, ["r_foot", "a"]);
}

// ---------------------------------------------------------------------------------------------
// Structured random specs.

#[derive(Clone, Debug)]
enum Inertia {
    Principal([f64; 3]),
    Full([[f64; 3]; 3]),
}

#[derive(Clone, Debug)]
struct Seg {
    /// Index of the parent among the segments (may be out of range or the segment itself).
    parent: Option<usize>,
    mass: f64,
    inertia: Inertia,
    /// Axes and DOF count of the joint, if any.
    joint: Option<(String, usize)>,
}

#[derive(Clone, Debug)]
enum Profile {
    Rocker(f64),
    Polynomial(Vec<f64>, Vec<f64>, Vec<f64>),
    Both,
    Neither,
}

#[derive(Clone, Debug)]
struct Phase {
    kind: &'static str,
    stance: usize,
    support: Vec<usize>,
    heel: Option<usize>,
}

#[derive(Clone, Debug)]
struct RandomSpec {
    segments: Vec<Seg>,
    rollover: Option<Vec<(usize, Profile)>>,
    phases: Vec<Phase>,
    dof_clash: bool,
}

fn moment() -> impl Strategy<Value = f64> {
    prop_oneof![
        8 => 0.01f64..1.0,
        1 => Just(0.0),
        1 => -1.0f64..0.0,
        1 => prop::sample::select(vec![1e308, 1e-320, 5e-324, 1e-9]),
    ]
}

fn inertia() -> impl Strategy<Value = Inertia> {
    prop_oneof![
        4 => [0.05f64..0.1, 0.05f64..0.1, 0.05f64..0.1].prop_map(Inertia::Principal),
        2 => [moment(), moment(), moment()].prop_map(Inertia::Principal),
        1 => (
            [0.05f64..0.2, 0.05f64..0.2, 0.05f64..0.2],
            [-0.05f64..0.05, -0.05f64..0.05, -0.05f64..0.05],
            any::<bool>(),
        )
            .prop_map(|(d, o, symmetric)| {
                let below = if symmetric { o } else { [o[0] + 0.01, o[1], o[2]] };
                Inertia::Full([
                    [d[0], o[0], o[1]],
                    [below[0], d[1], o[2]],
                    [below[1], below[2], d[2]],
                ])
            }),
    ]
}

fn axes() -> impl Strategy<Value = String> {
    prop_oneof![
        12 => prop::sample::select(vec!["X", "Y", "Z", "XY", "ZX", "XYZ", "ZXY", "XYX"])
            .prop_map(String::from),
        1 => "[XYZxq]{0,5}",
    ]
}

fn segment(n: usize) -> impl Strategy<Value = Seg> {
    (
        prop_oneof![
            1 => Just(None),
            6 => (0..n + 2).prop_map(Some),
        ],
        prop_oneof![20 => 0.1f64..20.0, 1 => Just(0.0), 1 => -5.0f64..0.0],
        inertia(),
        prop_oneof![
            1 => Just(None),
            8 => (axes(), 0usize..4).prop_map(Some),
        ],
        prop::bool::weighted(0.95),
    )
        .prop_map(|(parent, mass, inertia, joint, dofs_match)| {
            let joint = joint.map(|(a, k)| {
                let k = if dofs_match { a.chars().count() } else { k };
                (a, k)
            });
            Seg {
                parent,
                mass,
                inertia,
                joint,
            }
        })
}

fn profile() -> impl Strategy<Value = Profile> {
    let coeffs = || {
        prop_oneof![
            1 => Just(Vec::new()),
            8 => prop::collection::vec(-0.5f64..0.5, 1..4),
        ]
    };
    prop_oneof![
        8 => prop_oneof![8 => 0.0f64..0.5, 1 => -0.5f64..0.0].prop_map(Profile::Rocker),
        4 => (coeffs(), coeffs(), coeffs()).prop_map(|(x, y, z)| Profile::Polynomial(x, y, z)),
        1 => Just(Profile::Both),
        1 => Just(Profile::Neither),
    ]
}

fn phase(n: usize) -> impl Strategy<Value = Phase> {
    (
        prop::sample::select(vec![
            "single_stance",
            "single_stance",
            "single_stance",
            "double_stance",
            "double_stance",
            "double_stance",
            "swing",
        ]),
        0..n + 1,
        prop::collection::vec(0..n + 1, 0..4),
        prop::option::of(0..n + 1),
        prop::bool::weighted(0.85),
    )
        .prop_map(|(kind, stance, mut support, heel, tidy)| {
            if tidy {
                // Mostly well-formed: the stance first, the right number of supports.
                support.retain(|&s| s != stance);
                support.insert(0, stance);
                let want = if kind == "double_stance" { 2 } else { 1 };
                support.truncate(want);
            }
            let heel = if tidy && kind == "single_stance" {
                None
            } else if tidy {
                heel.or(Some(stance))
            } else {
                heel
            };
            Phase {
                kind,
                stance,
                support,
                heel,
            }
        })
}

fn random_spec() -> impl Strategy<Value = RandomSpec> {
    (1usize..=8)
        .prop_flat_map(|n| {
            (
                prop::collection::vec(segment(n), n),
                prop::option::weighted(0.9, prop::collection::vec((0..n + 1, profile()), 0..4)),
                prop::collection::vec(phase(n), 0..4),
                prop::bool::weighted(0.1),
                any::<bool>(),
            )
        })
        .prop_map(
            |(mut segments, mut rollover, mut phases, dof_clash, tree)| {
                if tree {
                    // Half of the specs are a proper tree, segment 0 the root and every other one
                    // under an earlier one, with the rollover and the phases on its leaves; the
                    // other values stay random.
                    for (i, s) in segments.iter_mut().enumerate() {
                        if i == 0 {
                            s.parent = None;
                            s.joint = None;
                        } else {
                            s.parent = Some(s.parent.unwrap_or(0) % i);
                            if s.joint.is_none() {
                                s.joint = Some(("X".into(), 1));
                            }
                        }
                    }
                    let leaves: Vec<usize> = (0..segments.len())
                        .filter(|&i| !segments.iter().any(|s| s.parent == Some(i)))
                        .collect();
                    let leaf = |i: usize| leaves[i % leaves.len()];
                    let mut feet: Vec<(usize, Profile)> = Vec::new();
                    for (seg, p) in rollover.take().unwrap_or_default() {
                        if !feet.iter().any(|(f, _)| *f == leaf(seg)) {
                            feet.push((leaf(seg), p));
                        }
                    }
                    for &l in &leaves {
                        if !feet.iter().any(|(f, _)| *f == l) {
                            feet.push((l, Profile::Rocker(0.2)));
                        }
                    }
                    rollover = Some(feet);
                    for p in &mut phases {
                        p.stance = leaf(p.stance);
                        p.support.iter_mut().for_each(|s| *s = leaf(*s));
                        p.heel = p.heel.map(leaf);
                    }
                    if phases.is_empty() {
                        phases.push(Phase {
                            kind: "single_stance",
                            stance: leaves[0],
                            support: vec![leaves[0]],
                            heel: None,
                        });
                    }
                }
                RandomSpec {
                    segments,
                    rollover,
                    phases,
                    dof_clash,
                }
            },
        )
}

fn list(xs: &[f64]) -> String {
    let items: Vec<String> = xs.iter().map(|x| format!("{x:?}")).collect();
    format!("[{}]", items.join(", "))
}

fn render(spec: &RandomSpec) -> String {
    let n = spec.segments.len();
    let name = |i: usize| {
        if i < n {
            format!("s{i}")
        } else {
            "nowhere".to_string()
        }
    };
    let mut t = String::from("name = \"random\"\n");
    for (i, s) in spec.segments.iter().enumerate() {
        t.push_str(&format!("\n[[segment]]\nname = \"{}\"\n", name(i)));
        if let Some(p) = s.parent {
            t.push_str(&format!("parent = \"{}\"\n", name(p)));
        }
        t.push_str(&format!("mass = {:?}\ncom = [0.0, 0.01, -0.1]\n", s.mass));
        match &s.inertia {
            Inertia::Principal(p) => t.push_str(&format!("inertia = {}\n", list(p))),
            Inertia::Full(m) => t.push_str(&format!(
                "inertia = [{}, {}, {}]\n",
                list(&m[0]),
                list(&m[1]),
                list(&m[2])
            )),
        }
        if let Some((axes, k)) = &s.joint {
            let dofs: Vec<String> = (0..*k)
                .map(|d| {
                    if spec.dof_clash && d == 0 {
                        "\"q\"".to_string()
                    } else {
                        format!("\"q{i}_{d}\"")
                    }
                })
                .collect();
            t.push_str(&format!(
                "joint = {{ name = \"j{i}\", axes = \"{axes}\", origin = [0.0, 0.0, -0.3], dofs = [{}] }}\n",
                dofs.join(", ")
            ));
        }
    }
    if let Some(feet) = &spec.rollover {
        t.push_str(&format!(
            "\n[rollover]\ndof = \"{}\"\n",
            if spec.dof_clash { "q" } else { "roll" }
        ));
        for (seg, profile) in feet {
            t.push_str(&format!(
                "\n[[rollover.foot]]\nsegment = \"{}\"\n",
                name(*seg)
            ));
            let rocker = "rocker = { radius = 0.2, centre = [0.0, 0.0, 0.1] }\n";
            match profile {
                Profile::Rocker(r) => t.push_str(&format!(
                    "rocker = {{ radius = {r:?}, centre = [0.0, 0.05, 0.2] }}\n"
                )),
                Profile::Polynomial(x, y, z) => t.push_str(&format!(
                    "polynomial = {{ x = {}, y = {}, z = {} }}\n",
                    list(x),
                    list(y),
                    list(z)
                )),
                Profile::Both => {
                    t.push_str(rocker);
                    t.push_str("polynomial = { x = [0.0], y = [0.0], z = [0.1] }\n");
                }
                Profile::Neither => {}
            }
        }
    }
    for (k, p) in spec.phases.iter().enumerate() {
        let support: Vec<String> = p
            .support
            .iter()
            .map(|&s| format!("\"{}\"", name(s)))
            .collect();
        t.push_str(&format!(
            "\n[[phase]]\nname = \"p{k}\"\nkind = \"{}\"\nstance = \"{}\"\nsupport = [{}]\n",
            p.kind,
            name(p.stance),
            support.join(", ")
        ));
        if let Some(h) = p.heel {
            t.push_str(&format!("heel_strike = \"{}\"\n", name(h)));
        }
    }
    t
}

/// A spec that is valid by construction: a chain or a branching tree with feet at its leaves.
fn valid_random_spec() -> impl Strategy<Value = String> {
    (
        2usize..=8,
        prop::collection::vec(any::<prop::sample::Index>(), 8),
        axes(),
    )
        .prop_map(|(n, parents, first_axes)| {
            let axes_ok = first_axes.chars().all(|c| "XYZ".contains(c))
                && !first_axes.is_empty()
                && first_axes.chars().count() <= 3
                && !first_axes.as_bytes().windows(2).any(|w| w[0] == w[1]);
            let mut segments = Vec::new();
            for (i, p) in parents.iter().enumerate().take(n) {
                let parent = (i > 0).then(|| p.index(i));
                let joint = (i > 0).then(|| {
                    if axes_ok && i == 1 {
                        (first_axes.clone(), first_axes.chars().count())
                    } else {
                        ("YZ".to_string(), 2)
                    }
                });
                segments.push(Seg {
                    parent,
                    mass: 1.0 + i as f64,
                    inertia: Inertia::Principal([0.1, 0.1, 0.05]),
                    joint,
                });
            }
            let leaves: Vec<usize> = (0..n)
                .filter(|&i| !segments.iter().any(|s| s.parent == Some(i)))
                .collect();
            let feet = leaves.iter().map(|&l| (l, Profile::Rocker(0.25))).collect();
            let mut phases = vec![Phase {
                kind: "single_stance",
                stance: leaves[0],
                support: vec![leaves[0]],
                heel: None,
            }];
            if leaves.len() > 1 {
                phases.push(Phase {
                    kind: "double_stance",
                    stance: leaves[1],
                    support: vec![leaves[1], leaves[0]],
                    heel: Some(leaves[0]),
                });
            }
            render(&RandomSpec {
                segments,
                rollover: Some(feet),
                phases,
                dof_clash: false,
            })
        })
}

// ---------------------------------------------------------------------------------------------
// The properties.

proptest! {
    #![proptest_config(config(3000))]

    #[test]
    fn arbitrary_strings_do_not_panic(text in ".*") {
        check(&text)?;
    }

    #[test]
    fn arbitrary_bytes_as_text_do_not_panic(bytes in prop::collection::vec(any::<u8>(), 0..300)) {
        check(&String::from_utf8_lossy(&bytes))?;
    }

    #[test]
    fn toml_like_strings_do_not_panic(
        text in "([a-z_]{1,8} = (\"[a-zA-Z_ ]{0,6}\"|-?[0-9]{1,3}(\\.[0-9]{1,3})?|\\[[0-9., \"a-z]{0,12}\\]|\\{[a-z =0-9,\"]{0,16}\\})\n|\\[\\[?(segment|phase|rollover|rollover\\.foot|body|segment\\.joint)\\]\\]?\n){0,24}"
    ) {
        check(&text)?;
    }
}

proptest! {
    #![proptest_config(config(3000))]

    #[test]
    fn mutated_valid_specs_do_not_panic(text in mutated_spec()) {
        check(&text)?;
    }
}

proptest! {
    #![proptest_config(config(3000))]

    #[test]
    fn structured_random_specs_do_not_panic(spec in random_spec()) {
        check(&render(&spec))?;
    }

    #[test]
    fn valid_random_specs_load_as_sound_models(text in valid_random_spec()) {
        prop_assert_eq!(check(&text)?, Outcome::Loaded, "{}", text);
    }
}

/// The structured generator is useful only if some of its specs load and many do not.
#[test]
fn structured_random_specs_are_sometimes_valid() {
    let mut runner = TestRunner::new(config(1));
    let strategy = random_spec();
    let (mut loaded, mut rejected) = (0, 0);
    for _ in 0..400 {
        let spec = strategy.new_tree(&mut runner).unwrap().current();
        match check(&render(&spec)).unwrap() {
            Outcome::Loaded => loaded += 1,
            Outcome::Rejected => rejected += 1,
        }
    }
    // About 2.5% load with the fixed seed; most specs exercise the error paths.
    assert!(loaded >= 5, "only {loaded} of 400 random specs loaded");
    assert!(
        rejected >= 100,
        "only {rejected} of 400 random specs were rejected"
    );
}

/// Mutations mostly make a spec invalid, yet some leave it loadable (e.g. swapping two lines of
/// one table); both kinds are exercised.
#[test]
fn mutated_specs_are_sometimes_still_valid() {
    let mut runner = TestRunner::new(config(1));
    let strategy = mutated_spec();
    let (mut loaded, mut rejected) = (0, 0);
    for _ in 0..400 {
        let text = strategy.new_tree(&mut runner).unwrap().current();
        match check(&text).unwrap() {
            Outcome::Loaded => loaded += 1,
            Outcome::Rejected => rejected += 1,
        }
    }
    assert!(loaded >= 5, "only {loaded} of 400 mutated specs loaded");
    assert!(
        rejected >= 100,
        "only {rejected} of 400 mutated specs were rejected"
    );
}

/// A joint without `axes`, or with `axes` that are not a string (both once a panic), is
/// rejected with one diagnostic.
#[test]
fn a_joint_without_axes_is_rejected() {
    for to in ["", "axes = 3, ", "axes = [\"X\"], "] {
        let text = WALKER.replacen("axes = \"X\", ", to, 1);
        assert_ne!(text, WALKER);
        assert_eq!(check(&text).unwrap(), Outcome::Rejected);
        let errors = gaitgen::load_spec("fuzz.toml", &text).unwrap_err();
        assert_eq!(errors.diagnostics.len(), 1, "{errors}");
    }
}
