//! No input makes `gaitgen::cycle::load` panic or hang, its errors say where they are, and every
//! cycle it admits evaluates to finite numbers.
//!
//! Three kinds of input:
//!
//! * arbitrary text (lossy UTF-8 of arbitrary bytes, arbitrary strings, TOML-like lines with the
//!   cycle file's keys): the reader never panics, answers each within 2 s, and every error's
//!   `Display` is `error: ORIGIN:LINE:COLUMN: message` for a diagnostic with a span (which lies
//!   in the text, on character boundaries) and `error: ORIGIN: message` for the few that concern
//!   the whole file (DOFs or ground angles missing, phases the model lacks);
//! * mutations of the default cycle (a number replaced by a wide range of numbers and non-numbers
//!   including `1e308`, `-1e-300`, `nan`, `inf`; lines deleted, duplicated, swapped; the text
//!   truncated): never a panic, and whatever loads evaluates (10 to 100 samples, through the
//!   reference) to finite q, qd, qdd, STA, loads, times and clearances;
//! * cycles drawn within the reader's bounds (periods in `PERIOD_RANGE` with both ends, up to
//!   `MAX_HARMONICS` harmonics, coefficients up to `MAX_COEFFICIENT` in magnitude with both
//!   extremes), written with `Cycle::to_toml`: they load, read back exactly, and evaluate to
//!   finite numbers. This is the claim behind the bounds: every admissible cycle is numerically
//!   safe.
//!
//! The runs are deterministic (fixed seed) and persist no failure files.

use std::panic::{AssertUnwindSafe, catch_unwind};
use std::sync::OnceLock;
use std::time::{Duration, Instant};

use gaitgen::Model;
use gaitgen::cycle::description::{MAX_COEFFICIENT, MAX_HARMONICS, PERIOD_RANGE};
use gaitgen::cycle::motion::{midline_keeps, mirror_sign, other_side};
use gaitgen::cycle::{Cycle, DEFAULT_CYCLE_TOML, Evaluator, Events, Motion, Series};
use gaitgen::dynamics::Reference;
use gaitgen::table::output_columns;
use proptest::prelude::*;
use proptest::sample::Index;
use proptest::test_runner::{Config, RngSeed};

const ORIGIN: &str = "fuzz/cycle.toml";
/// The longest a load may take, whatever the input.
const LOAD_TIME: Duration = Duration::from_secs(2);

fn config(cases: u32) -> Config {
    Config {
        cases,
        failure_persistence: None,
        rng_seed: RngSeed::Fixed(0x0c7c_1e5f),
        max_shrink_iters: 4_000,
        ..Config::default()
    }
}

/// The default model (`generated-model/skeleton.toml`), loaded once.
fn model() -> &'static Model {
    static MODEL: OnceLock<Model> = OnceLock::new();
    MODEL.get_or_init(|| {
        let path = concat!(env!("CARGO_MANIFEST_DIR"), "/generated-model/skeleton.toml");
        gaitgen::load_spec_file(path).unwrap_or_else(|e| panic!("{e}"))
    })
}

fn panic_message(p: &(dyn std::any::Any + Send)) -> String {
    p.downcast_ref::<&str>()
        .map(|s| s.to_string())
        .or_else(|| p.downcast_ref::<String>().cloned())
        .unwrap_or_else(|| "(not a string)".to_string())
}

// ---------------------------------------------------------------------------------------------
// Loading and its errors.

/// The line and column (from 1; the column in characters) of a byte offset.
fn line_col(text: &str, offset: usize) -> (usize, usize) {
    let before = &text[..offset];
    let line = before.matches('\n').count() + 1;
    let column = before.rsplit('\n').next().unwrap_or("").chars().count() + 1;
    (line, column)
}

/// The diagnostics that may lack a span: they concern the whole file, not a place in it.
fn whole_file_message(message: &str) -> bool {
    message.starts_with("the cycle gives no series for ")
        || message.starts_with("the cycle gives no ground angle for ")
        || message.starts_with("the model has no ") && message.contains(" phase standing on ")
}

/// Loads `text`: no panic, within [`LOAD_TIME`], and an error says where each problem is.
fn load(text: &str) -> Result<Option<(Cycle, Motion)>, TestCaseError> {
    let start = Instant::now();
    let result = catch_unwind(AssertUnwindSafe(|| {
        gaitgen::cycle::load(ORIGIN, text, model())
    }));
    let elapsed = start.elapsed();
    let result = result.map_err(|p| {
        TestCaseError::fail(format!(
            "load panicked: {}\n--- input ---\n{text}",
            panic_message(&*p)
        ))
    })?;
    prop_assert!(
        elapsed < LOAD_TIME,
        "load took {elapsed:?}\n--- input ---\n{text}"
    );
    let e = match result {
        Ok(loaded) => return Ok(Some(loaded)),
        Err(e) => e,
    };
    let shown = e.to_string();
    prop_assert!(!shown.is_empty());
    prop_assert!(
        !e.diagnostics.is_empty(),
        "an error without diagnostics: {e:?}"
    );
    prop_assert_eq!(&e.origin, ORIGIN);
    prop_assert_eq!(&e.text, text);
    let n = e.diagnostics.len();
    let tail = format!("{n} error{} in {ORIGIN}", if n == 1 { "" } else { "s" });
    prop_assert!(shown.ends_with(&tail), "{shown}");
    for d in &e.diagnostics {
        prop_assert!(!d.message.trim().is_empty(), "an empty message: {e:?}");
        let head = match d.span {
            Some(span) => {
                prop_assert!(
                    span.start <= span.end
                        && span.end <= text.len()
                        && text.is_char_boundary(span.start)
                        && text.is_char_boundary(span.end),
                    "span {span:?} is not a range of the text ({} bytes): {}\n--- input ---\n{text}",
                    text.len(),
                    d.message
                );
                let (line, column) = line_col(text, span.start);
                format!("error: {ORIGIN}:{line}:{column}: {}\n", d.message)
            }
            None => {
                prop_assert!(
                    whole_file_message(&d.message),
                    "a diagnostic without a place: {:?}\n--- input ---\n{text}",
                    d.message
                );
                format!("error: {ORIGIN}: {}\n", d.message)
            }
        };
        prop_assert!(
            shown.contains(&head),
            "`{}` not in the display:\n{shown}",
            head.trim_end()
        );
    }
    Ok(None)
}

// ---------------------------------------------------------------------------------------------
// Evaluation.

/// Evaluates `motion` at `samples` samples through the reference; the first value that is not
/// finite, if any.
fn non_finite(motion: &Motion, samples: usize) -> Result<Option<String>, TestCaseError> {
    let model = model();
    let mut ev = Evaluator::new(model, samples, motion.max_order());
    catch_unwind(AssertUnwindSafe(|| {
        ev.run(motion, &mut Reference::new(model));
    }))
    .map_err(|p| TestCaseError::fail(format!("evaluation panicked: {}", panic_message(&*p))))?;
    let columns = output_columns(model);
    let outputs = columns.len();
    prop_assert_eq!(ev.loads.len(), samples * outputs);
    for i in 0..samples {
        let (q, qd, qdd) = ev.state(i);
        for (what, values) in [("q", q), ("qd", qd), ("qdd", qdd)] {
            if let Some(d) = values.iter().position(|x| !x.is_finite()) {
                return Ok(Some(format!(
                    "sample {i}: {what} of `{}` is {}",
                    model.dofs[d].name, values[d]
                )));
            }
        }
        for (what, x) in [
            ("time", ev.time[i]),
            ("sta", ev.sta[i]),
            ("clearance", ev.clearance[i]),
        ] {
            if !x.is_finite() {
                return Ok(Some(format!("sample {i}: {what} is {x}")));
            }
        }
        let loads = &ev.loads[i * outputs..(i + 1) * outputs];
        if let Some(k) = loads.iter().position(|x| !x.is_finite()) {
            return Ok(Some(format!(
                "sample {i}: load `{}` is {}",
                columns[k], loads[k]
            )));
        }
    }
    Ok(None)
}

// ---------------------------------------------------------------------------------------------
// Mutations of the default cycle.

/// The byte ranges of the number tokens of a cycle file (outside comments).
fn number_tokens(text: &str) -> Vec<(usize, usize)> {
    let b = text.as_bytes();
    let mut tokens = Vec::new();
    let mut i = 0;
    let mut comment = false;
    while i < b.len() {
        let c = b[i];
        if c == b'\n' {
            comment = false;
        } else if c == b'#' {
            comment = true;
        }
        let word_before = i > 0 && (b[i - 1].is_ascii_alphanumeric() || b[i - 1] == b'_');
        let starts = c.is_ascii_digit()
            || (c == b'-' || c == b'+') && b.get(i + 1).is_some_and(u8::is_ascii_digit);
        if comment || word_before || !starts {
            i += 1;
            continue;
        }
        let start = i;
        i += 1;
        while i < b.len() {
            let c = b[i];
            let exponent_sign = (c == b'-' || c == b'+') && matches!(b[i - 1], b'e' | b'E');
            if c.is_ascii_digit() || matches!(c, b'.' | b'e' | b'E' | b'_') || exponent_sign {
                i += 1;
            } else {
                break;
            }
        }
        tokens.push((start, i));
    }
    tokens
}

/// What may replace a number: special values in TOML's and Rust's spellings, every kind of
/// f64, huge and tiny magnitudes, integers, the bounds and their neighbours, non-numbers.
fn number_text() -> impl Strategy<Value = String> {
    const SPECIAL: &[&str] = &[
        "1e308",
        "-1e-300",
        "nan",
        "inf",
        "-inf",
        "+inf",
        "-nan",
        "+nan",
        "NaN",
        "1e309",
        "-1e308",
        "1.7976931348623157e308",
        "5e-324",
        "-5e-324",
        "2.2250738585072014e-308",
        "0",
        "0.0",
        "-0.0",
        "10.0",
        "-10.0",
        "10.000000000000002",
        "-10.000000000000002",
        "9.999999999999998",
        "0.1",
        "0.09999999999999999",
        "100.0",
        "100.00000000000001",
        "100",
        "1",
        "-1",
        "0.9999999999999999",
        "1e-320",
        "99999999999999999999",
        "-9223372036854775808",
        "0x7f",
        "1_000.5",
        "1e",
        ".5",
        "\"1.0\"",
        "[1.0]",
        "true",
        "{}",
        "",
    ];
    prop_oneof![
        4 => prop::sample::select(SPECIAL).prop_map(String::from),
        2 => any::<f64>().prop_map(|x| format!("{x:?}")),
        2 => (-1.0e3..1.0e3f64).prop_map(|x| format!("{x:?}")),
        2 => (-MAX_COEFFICIENT..=MAX_COEFFICIENT).prop_map(|x| format!("{x:?}")),
        2 => (any::<bool>(), 1u32..10, -330i32..330)
            .prop_map(|(neg, m, e)| format!("{}{m}e{e}", if neg { "-" } else { "" })),
        1 => any::<i64>().prop_map(|i| i.to_string()),
    ]
}

#[derive(Clone, Debug)]
enum Mutation {
    Number { which: Index, with: String },
    DeleteLine(Index),
    DuplicateLine(Index),
    SwapLines(Index, Index),
    Truncate(Index),
}

fn mutation() -> impl Strategy<Value = Mutation> {
    prop_oneof![
        6 => (any::<Index>(), number_text()).prop_map(|(which, with)| Mutation::Number { which, with }),
        1 => any::<Index>().prop_map(Mutation::DeleteLine),
        1 => any::<Index>().prop_map(Mutation::DuplicateLine),
        1 => (any::<Index>(), any::<Index>()).prop_map(|(a, b)| Mutation::SwapLines(a, b)),
        1 => any::<Index>().prop_map(Mutation::Truncate),
    ]
}

fn apply(text: &str, m: &Mutation) -> String {
    let lines = || -> Vec<&str> { text.split_inclusive('\n').collect() };
    match m {
        Mutation::Number { which, with } => {
            let tokens = number_tokens(text);
            if tokens.is_empty() {
                return text.to_string();
            }
            let (a, b) = tokens[which.index(tokens.len())];
            format!("{}{with}{}", &text[..a], &text[b..])
        }
        Mutation::DeleteLine(i) => {
            let mut l = lines();
            if !l.is_empty() {
                l.remove(i.index(l.len()));
            }
            l.concat()
        }
        Mutation::DuplicateLine(i) => {
            let mut l = lines();
            if !l.is_empty() {
                let k = i.index(l.len());
                l.insert(k, l[k]);
            }
            l.concat()
        }
        Mutation::SwapLines(i, j) => {
            let mut l = lines();
            if !l.is_empty() {
                let (i, j) = (i.index(l.len()), j.index(l.len()));
                l.swap(i, j);
            }
            l.concat()
        }
        Mutation::Truncate(i) => {
            let mut at = i.index(text.len() + 1);
            while !text.is_char_boundary(at) {
                at -= 1;
            }
            text[..at].to_string()
        }
    }
}

/// The default cycle without its comment header (the mutations land on the cycle itself).
fn default_body() -> &'static str {
    let start = DEFAULT_CYCLE_TOML
        .find("period")
        .expect("the default cycle has a period");
    &DEFAULT_CYCLE_TOML[start..]
}

fn mutated_default_cycle() -> impl Strategy<Value = String> {
    prop::collection::vec(mutation(), 1..=3).prop_map(|ms| {
        ms.iter()
            .fold(default_body().to_string(), |text, m| apply(&text, m))
    })
}

// ---------------------------------------------------------------------------------------------
// Cycles drawn within the bounds.

/// One series to overwrite: which entry (DOFs, then ground angles), how many harmonics, and
/// `1 + 2 MAX_HARMONICS` coefficients (`a0`, then the `a`, then the `b`; the unused ignored).
#[derive(Clone, Debug)]
struct Pick {
    entry: Index,
    order: usize,
    coefficients: Vec<f64>,
}

#[derive(Clone, Debug)]
struct Drawn {
    period: f64,
    events: [f64; 3],
    symmetric: bool,
    picks: Vec<Pick>,
    samples: usize,
}

fn period() -> impl Strategy<Value = f64> {
    let [lo, hi] = PERIOD_RANGE;
    prop_oneof![
        2 => Just(lo),
        2 => Just(hi),
        1 => Just(1.1),
        2 => lo..=hi,
        2 => (lo.log10()..=hi.log10()).prop_map(move |e| 10f64.powf(e).clamp(lo, hi)),
    ]
}

fn coefficient() -> impl Strategy<Value = f64> {
    prop_oneof![
        2 => Just(MAX_COEFFICIENT),
        2 => Just(-MAX_COEFFICIENT),
        1 => Just(0.0),
        3 => -MAX_COEFFICIENT..=MAX_COEFFICIENT,
    ]
}

fn events() -> impl Strategy<Value = [f64; 3]> {
    let n = Events::NORMAL_WALKING;
    prop_oneof![
        3 => Just([n.left_toe_off, n.left_heel_strike, n.right_toe_off]),
        // The shortest double stances the reader admits.
        1 => Just([5e-324, 0.5, 0.5 + f64::EPSILON / 2.0]),
        1 => Just([f64::EPSILON, 2.0 * f64::EPSILON, 1.0 - f64::EPSILON / 2.0]),
        2 => (0.0..1.0f64, 0.0..1.0f64, 0.0..1.0f64).prop_filter_map("unordered events", |(a, b, c)| {
            let mut e = [a, b, c];
            e.sort_by(f64::total_cmp);
            Events::new(e[0], e[1], e[2]).ok().map(|_| e)
        }),
    ]
}

fn drawn() -> impl Strategy<Value = Drawn> {
    let pick = (
        any::<Index>(),
        prop_oneof![2 => Just(MAX_HARMONICS), 1 => Just(0usize), 3 => 0..=MAX_HARMONICS],
        prop::collection::vec(coefficient(), 1 + 2 * MAX_HARMONICS),
    )
        .prop_map(|(entry, order, coefficients)| Pick {
            entry,
            order,
            coefficients,
        });
    (
        period(),
        events(),
        any::<bool>(),
        prop::collection::vec(pick, 1..=4),
        10usize..=100,
    )
        .prop_map(|(period, events, symmetric, picks, samples)| Drawn {
            period,
            events,
            symmetric,
            picks,
            samples,
        })
}

/// The drawn cycle: a symmetric one is the default cycle with the picked series replaced (the
/// harmonics a midline DOF may not have zeroed); another gives every DOF (zero unless picked)
/// and both feet's ground angles.
fn build(d: &Drawn) -> Cycle {
    let model = model();
    let (default, _) = Cycle::from_toml("default", DEFAULT_CYCLE_TOML).expect("the default cycle");
    let mut cycle = if d.symmetric {
        default
    } else {
        let dofs = model
            .dofs
            .iter()
            .enumerate()
            .filter(|&(i, _)| i != model.rollover.dof)
            .map(|(_, dof)| (dof.name.clone(), Series::constant(0.0, 0)))
            .collect();
        let ground_angles = [&default.right_foot, &default.left_foot]
            .map(|f| (f.clone(), Series::constant(0.0, 0)))
            .into();
        Cycle {
            symmetric: false,
            dofs,
            ground_angles,
            ..default
        }
    };
    cycle.period = d.period;
    let [lto, lhs, rto] = d.events;
    cycle.events = Events::new(lto, lhs, rto).expect("drawn events are ordered");
    let entries = cycle.dofs.len() + cycle.ground_angles.len();
    for p in &d.picks {
        let e = p.entry.index(entries);
        let n = p.order;
        let c = &p.coefficients;
        let mut series = Series {
            a0: c[0],
            a: c[1..=n].to_vec(),
            b: c[1 + MAX_HARMONICS..1 + MAX_HARMONICS + n].to_vec(),
        };
        if e < cycle.dofs.len() {
            let name = &cycle.dofs[e].0;
            let dof = model.dof_id(name).expect("a DOF of the model");
            let midline = other_side(name).and_then(|o| model.dof_id(&o)).is_none();
            if cycle.symmetric && midline {
                let sign = mirror_sign(model, dof);
                if !midline_keeps(sign, 0) {
                    series.a0 = 0.0;
                }
                for k in 1..=n {
                    if !midline_keeps(sign, k) {
                        series.a[k - 1] = 0.0;
                        series.b[k - 1] = 0.0;
                    }
                }
            }
            cycle.dofs[e].1 = series;
        } else {
            cycle.ground_angles[e - cycle.dofs.len()].1 = series;
        }
    }
    cycle
}

/// What a drawn cycle changed, for failure messages: period, events and each picked series'
/// name and harmonic count.
fn summary(d: &Drawn, cycle: &Cycle) -> String {
    let entries: Vec<&str> = cycle
        .dofs
        .iter()
        .chain(&cycle.ground_angles)
        .map(|(n, _)| n.as_str())
        .collect();
    let picks: Vec<String> = d
        .picks
        .iter()
        .map(|p| {
            format!(
                "{} ({} harmonics)",
                entries[p.entry.index(entries.len())],
                p.order
            )
        })
        .collect();
    format!(
        "period {:?}, events {:?}, symmetric {}, {} samples, series: {}",
        d.period,
        d.events,
        d.symmetric,
        d.samples,
        picks.join(", ")
    )
}

// ---------------------------------------------------------------------------------------------
// The properties.

/// Lines with the cycle file's keys (and some that are not) and values of every kind, in any
/// order: text that gets past the TOML syntax to the checks of the reader and of the binding.
const CYCLE_LIKE: &str = concat!(
    // Mostly a period and events, so that the series lines reach the checks.
    r"(period = [0-9]\.[0-9]{1,2}\n",
    r"\[events\]\nleft_toe_off = 0\.[0-9]{1,2}\nleft_heel_strike = 0\.[0-9]{1,2}\n",
    r"right_toe_off = 0\.[0-9]{1,2}\n\[(dofs|ground_angles)\]\n)?",
    "(",
    // Series, twice as often as the other lines.
    r"((right_hip_x|right_knee_x|neck_y|lumbosacral_x|left_hip_x|rollover|right_foot|left_foot)",
    r" = \{ a0 = -?[1-9]?[0-9]\.[0-9]{1,2}",
    r"(, a = \[(-?[1-9]?[0-9]\.[0-9](, -?[0-9]\.[0-9]){0,2})?\]",
    r", b = \[(-?[1-9]?[0-9]\.[0-9](, -?[0-9]\.[0-9]){0,2})?\])? \}\n){1,2}",
    r"|(period|symmetric|right_foot|left_foot|left_toe_off|left_heel_strike|right_toe_off",
    r"|right_hip_x|a0|a|b) = ",
    r#"("(right_foot|left_foot|right_hand|[a-z_]{0,8})""#,
    r"|-?[0-9]{1,3}(\.[0-9]{1,3})?(e-?[0-9]{1,3})?|[+-]?(nan|inf)|true|false",
    r"|\[(-?[0-9]\.[0-9]{1,2}(, -?[0-9]\.[0-9]{1,2}){0,3})?\])\n",
    r"|\[(events|dofs|ground_angles)\]\n",
    "){0,6}"
);

proptest! {
    #![proptest_config(config(1000))]

    #[test]
    fn arbitrary_bytes_as_text_load_or_fail_with_located_errors(
        bytes in prop::collection::vec(any::<u8>(), 0..400)
    ) {
        load(&String::from_utf8_lossy(&bytes))?;
    }

    #[test]
    fn arbitrary_strings_load_or_fail_with_located_errors(text in ".*") {
        load(&text)?;
    }

    #[test]
    fn cycle_like_strings_load_or_fail_with_located_errors(
        text in CYCLE_LIKE
    ) {
        load(&text)?;
    }
}

proptest! {
    #![proptest_config(config(200))]

    /// Whatever survives the mutations and loads evaluates to finite numbers.
    #[test]
    fn mutated_default_cycles_load_or_fail_and_what_loads_is_finite(
        text in mutated_default_cycle(),
        samples in 10usize..=100,
    ) {
        if let Some((_, motion)) = load(&text)?
            && let Some(bad) = non_finite(&motion, samples)?
        {
            return Err(TestCaseError::fail(format!(
                "{bad} ({samples} samples)\n--- input ---\n{text}"
            )));
        }
    }
}

proptest! {
    #![proptest_config(config(80))]

    /// The bounds of the reader make every admissible cycle numerically safe.
    #[test]
    fn cycles_within_the_bounds_load_exactly_and_evaluate_to_finite_numbers(d in drawn()) {
        let cycle = build(&d);
        let text = cycle.to_toml("drawn within the bounds");
        let what = summary(&d, &cycle);
        let Some((back, motion)) = load(&text)? else {
            let e = gaitgen::cycle::load(ORIGIN, &text, model()).unwrap_err();
            return Err(TestCaseError::fail(format!("{what}: rejected:\n{e}\n--- input ---\n{text}")));
        };
        prop_assert_eq!(&back, &cycle, "{}: does not read back exactly", what);
        if let Some(bad) = non_finite(&motion, d.samples)? {
            return Err(TestCaseError::fail(format!("{what}: {bad}\n--- input ---\n{text}")));
        }
    }
}

/// The largest admissible cycle in every way at once: the shortest period, every DOF and both
/// ground angles with the most harmonics, every coefficient at the largest magnitude (all of
/// one sign, so that the harmonics add up at the start of the cycle).
#[test]
fn the_extreme_admissible_cycle_evaluates_to_finite_numbers() {
    let model = model();
    let (default, _) = Cycle::from_toml("default", DEFAULT_CYCLE_TOML).expect("the default cycle");
    let extreme = Series {
        a0: MAX_COEFFICIENT,
        a: vec![MAX_COEFFICIENT; MAX_HARMONICS],
        b: vec![MAX_COEFFICIENT; MAX_HARMONICS],
    };
    let dofs: Vec<(String, Series)> = model
        .dofs
        .iter()
        .enumerate()
        .filter(|&(i, _)| i != model.rollover.dof)
        .map(|(_, dof)| (dof.name.clone(), extreme.clone()))
        .collect();
    let ground_angles: Vec<(String, Series)> = [&default.right_foot, &default.left_foot]
        .map(|f| (f.clone(), extreme.clone()))
        .into();
    for period in PERIOD_RANGE {
        let cycle = Cycle {
            period,
            symmetric: false,
            dofs: dofs.clone(),
            ground_angles: ground_angles.clone(),
            ..default.clone()
        };
        let text = cycle.to_toml("");
        let (_, motion) =
            gaitgen::cycle::load(ORIGIN, &text, model).unwrap_or_else(|e| panic!("{e}"));
        for samples in [10, 100] {
            let bad = non_finite(&motion, samples).unwrap_or_else(|e| panic!("{e}"));
            assert!(
                bad.is_none(),
                "period {period}, {samples} samples: {}",
                bad.unwrap_or_default()
            );
        }
        let mut ev = Evaluator::new(model, 100, MAX_HARMONICS);
        ev.run(&motion, &mut Reference::new(model));
        let largest = |v: &mut dyn Iterator<Item = f64>| v.fold(0.0f64, |m, x| m.max(x.abs()));
        let qdd = largest(&mut (0..100).flat_map(|i| ev.state(i).2.to_vec()));
        let loads = largest(&mut ev.loads.iter().copied());
        eprintln!("period {period}: largest |qdd| {qdd:.3e} rad/s^2, largest |load| {loads:.3e}");
    }
}

/// The generators reach what they are for: many mutated default cycles still load (and are
/// evaluated) and many do not; the cycle-like text gets past the TOML syntax to the checks of
/// the reader and the binding.
#[test]
fn the_generators_reach_the_checks_and_the_evaluation() {
    use proptest::strategy::ValueTree;
    use proptest::test_runner::TestRunner;
    let mut runner = TestRunner::new(config(1));
    let loads = |text: &str| gaitgen::cycle::load(ORIGIN, text, model());
    let mutated = mutated_default_cycle();
    let loaded = (0..200)
        .filter(|_| loads(&mutated.new_tree(&mut runner).unwrap().current()).is_ok())
        .count();
    assert!(
        (20..=180).contains(&loaded),
        "{loaded} of 200 mutated cycles load"
    );
    // Past the syntax: an error of serde's (a missing, unknown or mistyped field), or from a
    // check of the reader or of the binding.
    const CHECKS: &[&str] = &[
        "the period must",
        "gait events must",
        "coefficient",
        "harmonics; at most",
        "the model has no",
        "is the rollover DOF",
        "on the midline",
        "neither the right nor",
        "the cycle gives no",
        "a symmetric cycle gives",
        "not a rollover foot",
        "are both",
    ];
    let (mut past_syntax, mut bound) = (0, 0);
    for _ in 0..200 {
        let text = CYCLE_LIKE.new_tree(&mut runner).unwrap().current();
        if let Err(e) = loads(&text) {
            let m = &e.diagnostics[0].message;
            past_syntax += usize::from(
                m.starts_with("missing field")
                    || m.starts_with("unknown field")
                    || m.starts_with("invalid type"),
            );
            bound += usize::from(
                e.diagnostics
                    .iter()
                    .any(|d| CHECKS.iter().any(|c| d.message.contains(c))),
            );
        }
    }
    assert!(
        past_syntax >= 20 && bound >= 20,
        "{past_syntax} past the syntax, {bound} to the checks"
    );
}

/// Large and deeply nested inputs are answered within the time too.
#[test]
fn large_and_deep_inputs_are_answered_in_time() {
    let events = "[events]\nleft_toe_off = 0.12\nleft_heel_strike = 0.5\nright_toe_off = 0.62\n";
    let many = vec!["1.0"; 50_000].join(", ");
    let texts = [
        format!("period = {}1{}\n", "[".repeat(10_000), "]".repeat(10_000)),
        format!(
            "period = {}1{}\n",
            "{ a = ".repeat(20_000),
            " }".repeat(20_000)
        ),
        format!(
            "period = 1.1\n{events}[dofs]\nright_hip_x = {{ a0 = 0.0, a = [{many}], b = [{many}] }}\n"
        ),
        format!(
            "period = 1.1\n{events}[dofs]\n{}",
            (0..2_000)
                .map(|i| format!("d{i} = {{ a0 = 0.0 }}\n"))
                .collect::<String>()
        ),
    ];
    for text in &texts {
        let outcome = load(text).unwrap_or_else(|e| panic!("{e}"));
        assert!(outcome.is_none(), "loaded: {}", &text[..100]);
    }
}

#[test]
fn the_same_foot_twice_is_an_error_at_its_place() {
    // `left_foot` left at its default, `right_foot` set to it: the error stands at
    // `right_foot` (it had no place while it looked only for `left_foot`).
    let text = DEFAULT_CYCLE_TOML
        .replace("right_foot = \"right_foot\"", "right_foot = \"left_foot\"")
        .replace("left_foot = \"left_foot\"\n", "");
    assert_ne!(text, DEFAULT_CYCLE_TOML);
    let err = gaitgen::cycle::load("same.toml", &text, model()).expect_err("the same foot twice");
    let shown = err.to_string();
    assert!(shown.contains("both `left_foot`"), "{shown}");
    assert!(shown.contains("error: same.toml:"), "no place: {shown}");
}
