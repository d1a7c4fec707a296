//! Whole gait cycles (`gaitgen::cycle`) against independent truths: trajectories summed
//! directly from the cycle's coefficients, the generated code against the reference, the
//! sagittal mirror image of a symmetric cycle, closed forms of standing still, the file format's
//! round trip, bind errors with their places, fits that recover known cycles and close the
//! chain, closed forms of the foot height, and no heap allocation per evaluated cycle.
//!
//! The binary installs a counting global allocator (per thread), so the allocation test lives
//! here with the rest.

mod common;

use gaitgen::cycle::description::MAX_COEFFICIENT;
#[path = "common/counting.rs"]
mod counting;

use std::f64::consts::TAU;

use common::{Rng, model};
use counting::allocations;
use gaitgen::Model;
use gaitgen::cycle::{
    Cycle, CyclePhase, DEFAULT_CYCLE_PATH, DEFAULT_CYCLE_TOML, Evaluator, Events, FitOptions,
    Frame, Motion, Series, Transition, default_cycle, fit_cycle, foot_height, load,
};
use gaitgen::dynamics::rollover::Profile;
use gaitgen::dynamics::{Input, Reference};
use gaitgen::model::{Axis, DofOwner, JointKind};
use generated_model::Generated;
use nalgebra::{Matrix3, Vector3};

// ---------------------------------------------------------------------------------------------
// Independent helpers: the cycle's meaning computed from its coefficients and the model's
// numbers, not through `Motion`.

fn default_model() -> Model {
    model("default")
}

/// The axis of a joint DOF (None for the rollover DOF).
fn axis_of(model: &Model, d: usize) -> Option<Axis> {
    match model.dofs[d].owner {
        DofOwner::Rollover => None,
        DofOwner::Joint { segment, axis } => {
            let JointKind::Rotation(axes) = model.segments[segment].joint.as_ref().unwrap().kind
            else {
                unreachable!("the default model has rotation joints")
            };
            Some(axes.axes()[axis])
        }
        DofOwner::Floating { index } => {
            let base = model.floating.as_ref().unwrap();
            index.checked_sub(3).map(|k| base.rotation.axes()[k])
        }
    }
}

/// The sign a sagittal mirror image (x -> -x) gives a rotation about `axis`.
fn mirror(axis: Option<Axis>) -> f64 {
    match axis {
        Some(Axis::Y | Axis::Z) => -1.0,
        _ => 1.0,
    }
}

/// The other side's name (`right_` <-> `left_`), if any.
fn other_side(name: &str) -> Option<String> {
    if let Some(rest) = name.strip_prefix("right_") {
        Some(format!("left_{rest}"))
    } else {
        name.strip_prefix("left_").map(|r| format!("right_{r}"))
    }
}

/// A series and its two derivatives at `t`, each harmonic from its own `sin_cos` (std).
fn series_at(s: &Series, period: f64, t: f64) -> [f64; 3] {
    let w = TAU / period;
    let (mut q, mut qd, mut qdd) = (s.a0, 0.0, 0.0);
    for k in 1..=s.order() {
        let kw = k as f64 * w;
        let (sn, cs) = (kw * t).sin_cos();
        let (a, b) = (s.a[k - 1], s.b[k - 1]);
        q += a * cs + b * sn;
        qd += kw * (b * cs - a * sn);
        qdd -= kw * kw * (a * cs + b * sn);
    }
    [q, qd, qdd]
}

/// The size of a series' value and derivatives (the sum of the coefficients' magnitudes, times
/// the frequencies), against which rounding errors are measured.
fn series_scale(s: &Series, period: f64) -> [f64; 3] {
    let w = TAU / period;
    let mut out = [s.a0.abs(), 0.0, 0.0];
    for k in 1..=s.order() {
        let m = s.a[k - 1].abs() + s.b[k - 1].abs();
        let kw = k as f64 * w;
        out[0] += m;
        out[1] += kw * m;
        out[2] += kw * kw * m;
    }
    out
}

/// Whether the right foot roots the kinematics at fraction `f` of the cycle.
fn right_stance(events: &Events, f: f64) -> bool {
    f.rem_euclid(1.0) < events.left_heel_strike
}

/// Every model DOF's value and derivatives at `t` (with scales), from the cycle's coefficients:
/// the symmetric rule (left = mirror sign x right half a cycle later; the left ground angle is
/// the right one half a cycle later) and the rollover DOF as the stance foot's ground angle.
fn expected_state(model: &Model, cycle: &Cycle, t: f64, right: bool) -> Vec<([f64; 3], [f64; 3])> {
    let p = cycle.period;
    let of = |s: &Series, t: f64| (series_at(s, p, t), series_scale(s, p));
    (0..model.dofs.len())
        .map(|d| {
            let name = &model.dofs[d].name;
            if matches!(model.dofs[d].owner, DofOwner::Floating { .. }) {
                // The floating base, idle in the stance phases a cycle runs through.
                return ([0.0; 3], [0.0; 3]);
            }
            if matches!(model.dofs[d].owner, DofOwner::Rollover) {
                return if right {
                    of(cycle.ground_angle(&cycle.right_foot).unwrap(), t)
                } else if cycle.symmetric {
                    of(cycle.ground_angle(&cycle.right_foot).unwrap(), t + p / 2.0)
                } else {
                    of(cycle.ground_angle(&cycle.left_foot).unwrap(), t)
                };
            }
            if let Some(s) = cycle.dof(name) {
                return of(s, t);
            }
            assert!(cycle.symmetric, "{name} is missing");
            let right_name = other_side(name).unwrap();
            let s = cycle.dof(&right_name).unwrap();
            let ([q, qd, qdd], scale) = of(s, t + p / 2.0);
            let sign = mirror(axis_of(model, d));
            ([sign * q, sign * qd, sign * qdd], scale)
        })
        .collect()
}

/// A random series of `order` harmonics, amplitudes decaying with the harmonic.
fn random_series(rng: &mut Rng, order: usize, amplitude: f64) -> Series {
    Series {
        a0: rng.uniform(-amplitude, amplitude),
        a: (1..=order)
            .map(|k| rng.uniform(-amplitude, amplitude) / k as f64)
            .collect(),
        b: (1..=order)
            .map(|k| rng.uniform(-amplitude, amplitude) / k as f64)
            .collect(),
    }
}

/// A random cycle for the default model. Non-symmetric: every DOF and both ground angles, each
/// of an order drawn from `orders`. Symmetric: the right side and the midline (with only the
/// harmonics of its parity, and no constant for Y and Z), and the right ground angle.
fn random_cycle(
    model: &Model,
    rng: &mut Rng,
    symmetric: bool,
    orders: std::ops::RangeInclusive<usize>,
    amplitude: f64,
) -> Cycle {
    let order = |rng: &mut Rng| {
        let (lo, hi) = (*orders.start(), *orders.end());
        lo + (rng.next_u64() % (hi - lo + 1) as u64) as usize
    };
    let mut dofs = Vec::new();
    for d in 0..model.dofs.len() {
        let name = model.dofs[d].name.clone();
        // The rollover's angle is the feet's; the floating base is idle in a cycle.
        if matches!(
            model.dofs[d].owner,
            DofOwner::Rollover | DofOwner::Floating { .. }
        ) {
            continue;
        }
        let partner = other_side(&name).filter(|o| model.dof_id(o).is_some());
        if symmetric && name.starts_with("left_") && partner.is_some() {
            continue;
        }
        let n = order(rng);
        let mut s = random_series(rng, n, amplitude);
        if symmetric && partner.is_none() {
            let keeps_even = mirror(axis_of(model, d)) > 0.0;
            if !keeps_even {
                s.a0 = 0.0;
            }
            for k in 1..=n {
                if (k % 2 == 0) != keeps_even {
                    (s.a[k - 1], s.b[k - 1]) = (0.0, 0.0);
                }
            }
        }
        dofs.push((name, s));
    }
    let n = order(rng);
    let mut ground_angles = vec![("right_foot".to_string(), random_series(rng, n, amplitude))];
    if !symmetric {
        let n = order(rng);
        ground_angles.push(("left_foot".to_string(), random_series(rng, n, amplitude)));
    }
    let lto = rng.uniform(0.05, 0.2);
    let lhs = rng.uniform(0.4, 0.6);
    let rto = lhs + rng.uniform(0.05, 0.2);
    Cycle {
        period: rng.uniform(0.8, 1.4),
        events: Events::new(lto, lhs, rto).unwrap(),
        symmetric,
        right_foot: "right_foot".into(),
        left_foot: "left_foot".into(),
        dofs,
        ground_angles,
    }
}

fn bind(cycle: &Cycle, model: &Model) -> Motion {
    Motion::bind(cycle, model).unwrap_or_else(|e| panic!("{e:?}"))
}

/// The name of the model phase a part of the cycle of the default model runs.
fn phase_name(part: CyclePhase) -> &'static str {
    match part {
        CyclePhase::RightDoubleStance => "right_double_stance",
        CyclePhase::RightSingleStance => "right_single_stance",
        CyclePhase::LeftDoubleStance => "left_double_stance",
        CyclePhase::LeftSingleStance => "left_single_stance",
    }
}

/// The part of the cycle and STA at fraction `f`, from the events' definitions; within 1e-9
/// of an event both neighbours are accepted (the fraction's rounding decides).
fn check_part(events: &Events, f: f64, part: CyclePhase, sta: f64) -> Result<(), String> {
    use CyclePhase::*;
    let e = events;
    // (start, end, part, sta at start, sta at end)
    let parts = [
        (0.0, e.left_toe_off, RightDoubleStance, 0.0, 1.0),
        (
            e.left_toe_off,
            e.left_heel_strike,
            RightSingleStance,
            0.0,
            0.0,
        ),
        (
            e.left_heel_strike,
            e.right_toe_off,
            LeftDoubleStance,
            0.0,
            1.0,
        ),
        (e.right_toe_off, 1.0, LeftSingleStance, 0.0, 0.0),
    ];
    let ok = parts.iter().any(|&(a, b, p, s0, s1)| {
        let expected = (s0 + (s1 - s0) * (f - a) / (b - a)).clamp(0.0, 1.0);
        p == part && f >= a - 1e-9 && f <= b + 1e-9 && (sta - expected).abs() < 1e-9
    });
    if ok {
        Ok(())
    } else {
        Err(format!("fraction {f}: {part:?} with STA {sta}"))
    }
}

/// Checks every sample of an evaluated cycle: its time, part, phase and STA against the events
/// and `Motion::phase_at`, and its state against `Motion::state` and against the coefficients.
/// Returns the worst error relative to the series' scale.
fn check_trajectories(model: &Model, cycle: &Cycle, motion: &Motion, ev: &Evaluator) -> f64 {
    let n = model.dofs.len();
    let samples = ev.samples();
    assert_eq!(ev.time.len(), samples);
    let (mut q, mut qd, mut qdd) = (vec![0.0; n], vec![0.0; n], vec![0.0; n]);
    let mut worst: f64 = 0.0;
    for i in 0..samples {
        let f = i as f64 / samples as f64;
        let t = ev.time[i];
        assert!(
            (t - f * cycle.period).abs() <= 1e-15 * cycle.period,
            "time of sample {i}: {t}"
        );
        assert_eq!(
            motion.phase_at(t),
            (ev.part[i], ev.phase[i], ev.sta[i]),
            "sample {i}"
        );
        check_part(&cycle.events, f, ev.part[i], ev.sta[i]).unwrap();
        assert_eq!(model.phases[ev.phase[i]].name, phase_name(ev.part[i]));
        let (phase, sta) = motion.state(t, &mut q, &mut qd, &mut qdd);
        assert_eq!((phase, sta), (ev.phase[i], ev.sta[i]));
        let expected = expected_state(model, cycle, t, ev.part[i].right_stance());
        assert_eq!(
            ev.part[i].right_stance(),
            right_stance(&cycle.events, t / cycle.period)
        );
        let (eq, eqd, eqdd) = ev.state(i);
        for d in 0..n {
            let (want, scale) = expected[d];
            let got = [eq[d], eqd[d], eqdd[d]];
            let via_motion = [q[d], qd[d], qdd[d]];
            for k in 0..3 {
                let s = scale[k].max(1e-300);
                let e1 = (got[k] - want[k]).abs() / s;
                let e2 = (got[k] - via_motion[k]).abs() / s;
                worst = worst.max(e1).max(e2);
                assert!(
                    e1 <= 1e-12 && e2 <= 1e-12,
                    "sample {i}, {} derivative {k}: evaluator {}, motion {}, coefficients {} (scale {s})",
                    model.dofs[d].name,
                    got[k],
                    via_motion[k],
                    want[k]
                );
            }
        }
    }
    worst
}

fn worst_relative(a: &[f64], b: &[f64], columns: usize) -> (f64, usize) {
    // Per column, relative to that column's largest magnitude (at least 1).
    let mut scale = vec![1.0f64; columns];
    for (k, x) in a.iter().enumerate() {
        scale[k % columns] = scale[k % columns].max(x.abs());
    }
    let mut worst: (f64, usize) = (0.0, 0);
    for (k, (x, y)) in a.iter().zip(b).enumerate() {
        let e = (x - y).abs() / scale[k % columns];
        if e > worst.0 || e.is_nan() {
            worst = (e, k);
        }
    }
    worst
}

// ---------------------------------------------------------------------------------------------
// 1. Trajectories.

#[test]
fn default_cycle_trajectories_are_the_motion_and_the_coefficients_at_every_sample() {
    let model = default_model();
    let (cycle, motion) = default_cycle(&model).unwrap_or_else(|e| panic!("{e}"));
    assert!(cycle.symmetric);
    let mut ev = Evaluator::new(&model, 100, 5);
    ev.run(&motion, &mut Reference::new(&model));
    let worst = check_trajectories(&model, &cycle, &motion, &ev);
    assert!(worst < 1e-12, "{worst}");
}

#[test]
fn trajectories_of_random_cycles_with_odd_sample_counts_and_mixed_orders() {
    let model = default_model();
    let mut rng = Rng::new(11);
    for (round, samples) in [37usize, 1, 2, 64, 101].into_iter().enumerate() {
        for symmetric in [false, true] {
            // Orders from 0 to 7; the evaluator starts with fewer harmonics and grows.
            let cycle = random_cycle(&model, &mut rng, symmetric, 0..=7, 0.3);
            let motion = bind(&cycle, &model);
            let mut ev = Evaluator::new(&model, samples, round % 3);
            ev.run(&motion, &mut Reference::new(&model));
            check_trajectories(&model, &cycle, &motion, &ev);
        }
    }
}

#[test]
fn an_evaluator_reused_for_a_lower_order_cycle_keeps_nothing_of_the_previous_one() {
    let model = default_model();
    let mut rng = Rng::new(12);
    let high = random_cycle(&model, &mut rng, false, 6..=8, 0.3);
    let low = random_cycle(&model, &mut rng, true, 1..=2, 0.3);
    let (mh, ml) = (bind(&high, &model), bind(&low, &model));
    let mut reference = Reference::new(&model);
    let mut reused = Evaluator::new(&model, 37, 1);
    reused.run(&mh, &mut reference);
    reused.run(&ml, &mut reference);
    check_trajectories(&model, &low, &ml, &reused);
    let mut fresh = Evaluator::new(&model, 37, 2);
    fresh.run(&ml, &mut reference);
    assert_eq!(reused.loads, fresh.loads);
    assert_eq!(reused.clearance, fresh.clearance);
    assert_eq!(reused.transitions, fresh.transitions);
    // Residuals off: the same loads, nothing else computed.
    let mut bare = Evaluator::new(&model, 37, 2).with_residuals(false);
    bare.run(&ml, &mut reference);
    assert_eq!(bare.loads, fresh.loads);
    assert!(bare.clearance.iter().all(|&c| c == 0.0));
    assert_eq!(bare.transitions, [Transition::default(); 2]);
}

// ---------------------------------------------------------------------------------------------
// 2. Generated code against the reference, and the evaluator's loads against per-sample solves.

fn compare_models(cycle_motion: &Motion, samples: usize) {
    let model = default_model();
    let mut reference = Reference::new(&model);
    let mut a = Evaluator::new(&model, samples, 5);
    a.run(cycle_motion, &mut reference);
    for lanes in [4, 1] {
        let mut generated = Generated::new()
            .unwrap_or_else(|e| panic!("{e}"))
            .with_lanes(lanes);
        let mut b = Evaluator::new(&model, samples, 5);
        b.run(cycle_motion, &mut generated);
        compare_runs(&model, &a, &b, lanes);
    }
    check_direct(&model, &a, samples);
}

/// Two evaluations of one cycle, reference (`a`) and generated with `lanes` lanes (`b`).
fn compare_runs(model: &gaitgen::Model, a: &Evaluator, b: &Evaluator, lanes: usize) {
    // The generated code is the reference's recursion recorded: the same numbers to the last
    // bit (f64 equality: only the sign of a zero may differ).
    let m = gaitgen::table::output_count(model);
    let columns = gaitgen::table::output_columns(model);
    if let Some(k) = (0..a.loads.len()).find(|&k| a.loads[k] != b.loads[k]) {
        let (worst, _) = worst_relative(&a.loads, &b.loads, m);
        panic!(
            "generated ({lanes} lanes) vs reference at sample {}, {}: {} vs {} (worst relative {worst:e})",
            k / m,
            columns[k % m],
            a.loads[k],
            b.loads[k]
        );
    }
    assert_eq!(a.clearance, b.clearance);
    assert_eq!(a.transitions, b.transitions);
}

/// Every sample's loads are those of its own state, solved one by one.
fn check_direct(model: &gaitgen::Model, a: &Evaluator, samples: usize) {
    let model = model.clone();
    let mut direct = Reference::new(&model);
    let mut values = Vec::new();
    for i in 0..samples {
        let (q, qd, qdd) = a.state(i);
        let out = direct
            .solve(
                a.phase[i],
                &Input {
                    q,
                    qd,
                    qdd,
                    sta: a.sta[i],
                    external: None,
                },
            )
            .unwrap()
            .clone();
        gaitgen::table::output_values(&model, &out, &mut values);
        assert_eq!(
            values.as_slice(),
            a.sample_loads(i),
            "reference, sample {i}"
        );
        let arr = |x: &[f64]| -> [f64; generated_model::DOFS] { x.try_into().unwrap() };
        let g = generated_model::inverse_dynamics(
            generated_model::Phase::ALL[a.phase[i]],
            &arr(q),
            &arr(qd),
            &arr(qdd),
            a.sta[i],
        )
        .values();
        let m = gaitgen::table::output_count(&model);
        let (w, _) = worst_relative(&values, &g, m);
        assert!(w <= 1e-12, "scalar generated, sample {i}: {w:e}");
    }
}

#[test]
fn generated_loads_clearance_and_transitions_equal_the_reference_on_the_default_cycle() {
    let model = default_model();
    let (_, motion) = default_cycle(&model).unwrap_or_else(|e| panic!("{e}"));
    compare_models(&motion, 100);
    // Phases whose runs of samples are not multiples of the four lanes.
    compare_models(&motion, 37);
}

#[test]
fn generated_equals_the_reference_on_a_random_non_symmetric_cycle() {
    let model = default_model();
    let mut rng = Rng::new(21);
    let cycle = random_cycle(&model, &mut rng, false, 2..=6, 0.25);
    compare_models(&bind(&cycle, &model), 53);
}

// ---------------------------------------------------------------------------------------------
// 3. The symmetric cycle's second half is the mirror image of its first.

/// For an output column, the column that holds its mirror image and the sign: vectors (forces)
/// flip x; pseudo-vectors (moments) keep x and flip y and z; a generalised force has its axis's
/// sign; the centre of pressure flips x; the free moment (a z moment) flips.
fn mirror_column(model: &Model, columns: &[String], c: &str) -> (usize, f64) {
    let swap = |name: &str| other_side(name).unwrap_or_else(|| name.to_string());
    let parts: Vec<&str> = c.split('.').collect();
    let (name, sign) = match parts.as_slice() {
        ["tau", dof] => {
            let d = model.dof_id(dof).unwrap();
            (format!("tau.{}", swap(dof)), mirror(axis_of(model, d)))
        }
        [kind @ ("force" | "grf"), body, axis] => (
            format!("{kind}.{}.{axis}", swap(body)),
            if *axis == "x" { -1.0 } else { 1.0 },
        ),
        [kind @ ("moment" | "grm"), body, axis] => (
            format!("{kind}.{}.{axis}", swap(body)),
            if *axis == "x" { 1.0 } else { -1.0 },
        ),
        ["cop", foot, axis] => (
            format!("cop.{}.{axis}", swap(foot)),
            if *axis == "x" { -1.0 } else { 1.0 },
        ),
        ["free_moment", foot] => (format!("free_moment.{}", swap(foot)), -1.0),
        _ => panic!("unexpected column {c}"),
    };
    (columns.iter().position(|x| *x == name).unwrap(), sign)
}

fn mirror_part(p: CyclePhase) -> CyclePhase {
    match p {
        CyclePhase::RightDoubleStance => CyclePhase::LeftDoubleStance,
        CyclePhase::RightSingleStance => CyclePhase::LeftSingleStance,
        CyclePhase::LeftDoubleStance => CyclePhase::RightDoubleStance,
        CyclePhase::LeftSingleStance => CyclePhase::RightSingleStance,
    }
}

/// The worst mirror mismatch of an evaluated symmetric cycle of an even sample count, relative
/// to each column's scale: (state, loads, clearance, transitions).
fn mirror_mismatch(model: &Model, ev: &Evaluator) -> [f64; 4] {
    let samples = ev.samples();
    assert_eq!(samples % 2, 0);
    let half = samples / 2;
    let columns = gaitgen::table::output_columns(model);
    let m = columns.len();
    let mirrored: Vec<(usize, f64)> = columns
        .iter()
        .map(|c| mirror_column(model, &columns, c))
        .collect();
    let mut scale = vec![1.0f64; m];
    for (k, x) in ev.loads.iter().enumerate() {
        scale[k % m] = scale[k % m].max(x.abs());
    }
    let n = model.dofs.len();
    let dof_mirror: Vec<(usize, f64)> = (0..n)
        .map(|d| {
            let name = &model.dofs[d].name;
            let p = other_side(name).and_then(|o| model.dof_id(&o)).unwrap_or(d);
            (p, mirror(axis_of(model, d)))
        })
        .collect();
    let mut worst = [0.0f64; 4];
    for i in 0..samples {
        let j = (i + half) % samples;
        assert_eq!(ev.part[j], mirror_part(ev.part[i]), "samples {i}, {j}");
        assert!((ev.sta[j] - ev.sta[i]).abs() < 1e-12, "STA {i}, {j}");
        let (a, b) = (ev.state(i), ev.state(j));
        for (d, &(p, sign)) in dof_mirror.iter().enumerate() {
            for (x, y) in [(a.0, b.0), (a.1, b.1), (a.2, b.2)] {
                let e = (y[p] - sign * x[d]).abs() / x[d].abs().max(1.0);
                worst[0] = worst[0].max(e);
            }
        }
        let (la, lb) = (ev.sample_loads(i), ev.sample_loads(j));
        for (k, &(p, sign)) in mirrored.iter().enumerate() {
            worst[1] = worst[1].max((lb[p] - sign * la[k]).abs() / scale[k]);
        }
        worst[2] = worst[2].max((ev.clearance[j] - ev.clearance[i]).abs());
    }
    // Right heel strike mirrored is left heel strike.
    let (r, l) = (&ev.transitions[0], &ev.transitions[1]);
    let flip = |v: [f64; 3], s: [f64; 3]| [v[0] * s[0], v[1] * s[1], v[2] * s[2]];
    let (vector, pseudo) = ([-1.0, 1.0, 1.0], [1.0, -1.0, -1.0]);
    let pairs = [
        (flip(r.step, vector), l.step),
        (flip(r.orientation, pseudo), l.orientation),
        (flip(r.velocity, vector), l.velocity),
        (flip(r.angular_velocity, pseudo), l.angular_velocity),
    ];
    for (x, y) in pairs {
        worst[3] = worst[3].max(common::max_diff(&x, &y));
    }
    worst
}

/// Evaluates a symmetric cycle of the default model at 100 samples (reference) and checks that
/// sample i + 50 is the mirror image of sample i.
fn check_default_mirror(cycle: &Cycle) {
    let model = default_model();
    assert!(cycle.symmetric && cycle.events.left_heel_strike == 0.5);
    assert!(
        (cycle.events.right_toe_off - 0.5 - cycle.events.left_toe_off).abs() < 1e-12,
        "the events are symmetric"
    );
    let motion = bind(cycle, &model);
    let mut ev = Evaluator::new(&model, 100, 5);
    ev.run(&motion, &mut Reference::new(&model));
    // Spot checks of the rule on named DOFs (X keeps its sign, Y and Z change it).
    let id = |n: &str| model.dof_id(n).unwrap();
    for i in [0, 7, 23, 49] {
        let (a, b) = (ev.state(i).0, ev.state(i + 50).0);
        for (right, left, sign) in [
            ("right_hip_x", "left_hip_x", 1.0),
            ("right_knee_x", "left_knee_x", 1.0),
            ("right_hip_y", "left_hip_y", -1.0),
            ("right_hip_z", "left_hip_z", -1.0),
            ("right_ankle_z", "left_ankle_z", -1.0),
            ("right_shoulder_x", "left_shoulder_x", 1.0),
        ] {
            assert!(
                (b[id(left)] - sign * a[id(right)]).abs() < 1e-13,
                "{left} at {} vs {right} at {i}",
                i + 50
            );
            assert!((a[id(left)] - sign * b[id(right)]).abs() < 1e-13);
        }
    }
    // Rounding only: the basis of sample i + 50 is computed apart from sample i's.
    let worst = mirror_mismatch(&model, &ev);
    assert!(worst[0] < 1e-12, "state: {worst:?}");
    assert!(worst[1] < 1e-11, "loads: {worst:?}");
    assert!(worst[2] < 1e-13, "clearance: {worst:?}");
    assert!(worst[3] < 1e-13, "transitions: {worst:?}");
}

/// The shipped default cycle says it is symmetric, so its second half must be the mirror image
/// of its first.
#[test]
fn the_symmetric_default_cycle_is_its_own_mirror_image_half_a_cycle_later() {
    let model = default_model();
    let (cycle, _) = default_cycle(&model).unwrap_or_else(|e| panic!("{e}"));
    check_default_mirror(&cycle);
}

#[test]
fn random_symmetric_cycles_are_mirror_images_half_a_cycle_later() {
    let model = default_model();
    let mut rng = Rng::new(31);
    for _ in 0..3 {
        let mut cycle = random_cycle(&model, &mut rng, true, 1..=5, 0.2);
        // Symmetric events.
        cycle.events = Events::new(0.1, 0.5, 0.6).unwrap();
        let motion = bind(&cycle, &model);
        for model_kind in 0..2 {
            let mut ev = Evaluator::new(&model, 64, 5);
            if model_kind == 0 {
                ev.run(&motion, &mut Reference::new(&model));
            } else {
                ev.run(&motion, &mut Generated::new().unwrap());
            }
            let worst = mirror_mismatch(&model, &ev);
            assert!(
                worst[0] < 1e-12 && worst[1] < 1e-10 && worst[2] < 1e-12 && worst[3] < 1e-12,
                "{worst:?}"
            );
        }
    }
}

/// A symmetric cycle's midline DOF about Y or Z must change sign every step, so its constant
/// term must be zero like its even harmonics; a constant lean is not symmetric.
#[test]
fn a_constant_sideways_lean_is_not_a_symmetric_cycle() {
    let model = default_model();
    let (mut cycle, _) = default_cycle(&model).unwrap_or_else(|e| panic!("{e}"));
    let s = cycle
        .dofs
        .iter_mut()
        .find(|(n, _)| n == "lumbosacral_y")
        .unwrap();
    s.1.a0 = 0.1;
    if let Ok(motion) = Motion::bind(&cycle, &model) {
        // What an accepted cycle does: its halves are not mirror images.
        let mut ev = Evaluator::new(&model, 100, 5);
        ev.run(&motion, &mut Reference::new(&model));
        let worst = mirror_mismatch(&model, &ev);
        panic!("accepted; mirror mismatch of state and loads: {worst:?}");
    }
    // In a file: reported at the DOF's key.
    let text = edit(
        &cycle_text(&model, true),
        "neck_y =",
        "neck_y = { a0 = -0.02, a = [0.1, 0.0], b = [0.0, 0.0] }",
    );
    let lines = load_errors(&text, &model).summary_lines();
    assert_eq!(lines.len(), 1, "{lines:?}");
    let prefix = format!(
        "c.toml:{}: `neck_y` is on the midline of a symmetric cycle, so it has odd harmonics only;",
        at(&text, "neck_y =")
    );
    assert!(lines[0].starts_with(&prefix), "{lines:?}");
    assert!(lines[0].contains("a0"), "{lines:?}");
}

// ---------------------------------------------------------------------------------------------
// 4. Standing still.

/// A cycle of constant joint angles (all zero) and constant ground angles `g`.
fn standing_cycle(model: &Model, order: usize, g: f64) -> Cycle {
    Cycle {
        period: 1.0,
        events: Events::NORMAL_WALKING,
        symmetric: false,
        right_foot: "right_foot".into(),
        left_foot: "left_foot".into(),
        dofs: model
            .dofs
            .iter()
            .filter(|d| !matches!(d.owner, DofOwner::Rollover))
            .map(|d| (d.name.clone(), Series::constant(0.0, order)))
            .collect(),
        ground_angles: vec![
            ("right_foot".into(), Series::constant(g, order)),
            ("left_foot".into(), Series::constant(g, 0)),
        ],
    }
}

/// A segment's origin relative to the pelvis in the zero pose (sum of the joint origins).
fn zero_pose_origin(model: &Model, mut b: usize) -> Vector3<f64> {
    let mut p = Vector3::zeros();
    while let Some(j) = &model.segments[b].joint {
        p += Vector3::from(j.origin.map(|v| v.nominal(model)));
        b = model.segments[b].parent.unwrap();
    }
    p
}

#[test]
fn standing_still_carries_the_weight_with_consistent_steps_and_feet_on_the_ground() {
    let model = default_model();
    let weight = model.total_mass() * 9.81;
    let columns = gaitgen::table::output_columns(&model);
    let col = |c: &str| columns.iter().position(|x| x == c).unwrap();
    let (rf, lf) = (
        model.segment_id("right_foot").unwrap(),
        model.segment_id("left_foot").unwrap(),
    );
    // The skeleton's numbers: the ankles are the hip offsets (+-0.0892 m) apart in x, and level.
    let step = zero_pose_origin(&model, rf) - zero_pose_origin(&model, lf);
    let hip_x = 0.08916049195054578;
    assert!((step - Vector3::new(2.0 * hip_x, 0.0, 0.0)).norm() < 1e-15);
    // The body's centre of mass relative to the pelvis, zero pose.
    let com_from_pelvis: Vector3<f64> = (0..model.segments.len())
        .map(|b| {
            let s = &model.segments[b];
            (zero_pose_origin(&model, b) + Vector3::from(s.com.map(|v| v.nominal(&model))))
                * s.mass.nominal(&model)
        })
        .sum::<Vector3<f64>>()
        / model.total_mass();
    // Both feet roll on the same rocker (skeleton.toml).
    let gaitgen::model::AnkleProfile::Rocker { radius, centre } = &model.rollover.feet[0].profile
    else {
        panic!("a rocker")
    };
    assert_eq!(
        model.rollover.feet[0].profile,
        model.rollover.feet[1].profile
    );
    let radius = radius.nominal(&model);
    let centre = Vector3::from(centre.map(|v| v.nominal(&model)));
    assert_eq!(radius, 0.27866282309017804);
    assert_eq!(
        centre,
        Vector3::new(0.0, 0.06712493617971792, 0.21041282309017806)
    );
    for (order, g) in [(0, 0.0), (3, 0.0), (2, 0.15), (1, -0.2)] {
        let cycle = standing_cycle(&model, order, g);
        let motion = bind(&cycle, &model);
        // The stance ankle at ground angle g (rocker), the pelvis above it, the CoM in the
        // stance foot's ground frame (the whole body turned by R_X(g)).
        let rx = Matrix3::new(1.0, 0.0, 0.0, 0.0, g.cos(), -g.sin(), 0.0, g.sin(), g.cos());
        let ankle = Vector3::new(0.0, -radius * g, radius) - rx * centre;
        for (samples, use_generated) in [(50, false), (37, true)] {
            let mut ev = Evaluator::new(&model, samples, 3);
            if use_generated {
                ev.run(&motion, &mut Generated::new().unwrap());
            } else {
                ev.run(&motion, &mut Reference::new(&model));
            }
            for i in 0..samples {
                let (q, qd, qdd) = ev.state(i);
                assert!(qd.iter().chain(qdd).all(|&x| x == 0.0), "sample {i}");
                assert!(
                    q.iter()
                        .enumerate()
                        .all(|(d, &x)| x == if d == model.rollover.dof { g } else { 0.0 })
                );
                let l = ev.sample_loads(i);
                let (zr, zl) = (l[col("grf.right_foot.z")], l[col("grf.left_foot.z")]);
                assert!(
                    (zr + zl - weight).abs() <= 1e-9 * weight,
                    "sample {i}: {zr} + {zl} vs {weight}"
                );
                for c in ["x", "y"] {
                    let h = l[col(&format!("grf.right_foot.{c}"))]
                        + l[col(&format!("grf.left_foot.{c}"))];
                    assert!(h.abs() <= 1e-9 * weight, "sample {i}: horizontal {c} {h}");
                }
                // The shares: the heel-strike foot STA, the other 1 - STA; one foot in single
                // stance.
                let sta = ev.sta[i];
                let right_share = match ev.part[i] {
                    CyclePhase::RightDoubleStance => sta,
                    CyclePhase::RightSingleStance => 1.0,
                    CyclePhase::LeftDoubleStance => 1.0 - sta,
                    CyclePhase::LeftSingleStance => 0.0,
                };
                assert!(
                    (zr - right_share * weight).abs() <= 1e-9 * weight,
                    "sample {i}: {zr} vs {right_share} W"
                );
                // Centre of pressure under the centre of mass (stance foot's ground frame).
                let pelvis = ankle
                    - rx * zero_pose_origin(
                        &model,
                        if ev.part[i].right_stance() { rf } else { lf },
                    );
                let com = pelvis + rx * com_from_pelvis;
                for (foot, z) in [("right_foot", zr), ("left_foot", zl)] {
                    if z > 1e-6 {
                        let cop = [
                            l[col(&format!("cop.{foot}.x"))],
                            l[col(&format!("cop.{foot}.y"))],
                        ];
                        assert!(
                            (cop[0] - com.x).abs() < 1e-9 && (cop[1] - com.y).abs() < 1e-9,
                            "sample {i}, {foot}: cop {cop:?} vs com {com:?}"
                        );
                    }
                }
                assert!(
                    ev.clearance[i].abs() < 1e-12,
                    "sample {i}: {}",
                    ev.clearance[i]
                );
            }
            // At right heel strike the new ground frame is the right foot's; at left heel
            // strike the left's: the step is the vector between the ankles, turned by R_X(g)
            // (which keeps a vector along X).
            for (k, sign) in [(0, 1.0), (1, -1.0)] {
                let t = &ev.transitions[k];
                let expected = rx * step * sign;
                let got = Vector3::from(t.step);
                assert!((got - expected).norm() < 1e-12, "step {k}: {got:?}");
                let [z, o, v, w] = t.norms();
                assert!(
                    z < 1e-12 && o < 1e-12 && v == 0.0 && w == 0.0,
                    "transition {k}: {t:?}"
                );
            }
            assert_eq!(ev.transitions[0].fraction, 0.0);
            assert_eq!(ev.transitions[1].fraction, 0.5);
            assert_eq!(ev.transitions[1].time, 0.5 * cycle.period);
        }
    }
}

/// Rocking in place: every joint at zero and both feet at the same ground angle, a series of
/// half the period (so each foot passes through every angle while it roots). The body rolls
/// rigidly on two identical rockers side by side: the kinematics from either foot is the same
/// motion, so the heel-strike residuals vanish although the body moves, the step is the
/// distance between the ankles, and the other foot never leaves the ground.
#[test]
fn rocking_on_both_feet_is_consistent_at_every_heel_strike() {
    let model = default_model();
    let (rf, lf) = (
        model.segment_id("right_foot").unwrap(),
        model.segment_id("left_foot").unwrap(),
    );
    let step = zero_pose_origin(&model, rf) - zero_pose_origin(&model, lf);
    let mut cycle = standing_cycle(&model, 2, 0.0);
    cycle.period = 1.2;
    cycle.events = Events::new(0.1, 0.5, 0.6).unwrap();
    let rocking = Series {
        a0: 0.05,
        a: vec![0.0, 0.12, 0.0, -0.03],
        b: vec![0.0, 0.04, 0.0, 0.02],
    };
    cycle.ground_angles = vec![
        ("right_foot".into(), rocking.clone()),
        ("left_foot".into(), rocking),
    ];
    let motion = bind(&cycle, &model);
    for use_generated in [false, true] {
        let mut ev = Evaluator::new(&model, 60, 4);
        if use_generated {
            ev.run(&motion, &mut Generated::new().unwrap());
        } else {
            ev.run(&motion, &mut Reference::new(&model));
        }
        for (k, sign) in [(0, 1.0), (1, -1.0)] {
            let t = &ev.transitions[k];
            let [z, o, v, w] = t.norms();
            assert!(
                z < 1e-12 && o < 1e-12 && v < 1e-12 && w < 1e-12,
                "transition {k}: {t:?}"
            );
            assert!(
                (Vector3::from(t.step) - sign * step).norm() < 1e-12,
                "{t:?}"
            );
        }
        for i in 0..ev.samples() {
            assert!(
                ev.clearance[i].abs() < 1e-12,
                "sample {i}: {}",
                ev.clearance[i]
            );
        }
    }
    // The body does move: the root's velocity at the heel strikes.
    let n = model.dofs.len();
    let (mut q, mut qd, mut qdd) = (vec![0.0; n], vec![0.0; n], vec![0.0; n]);
    let mut r = Reference::new(&model);
    for (t, part) in [
        (0.0, CyclePhase::RightDoubleStance),
        (0.6, CyclePhase::LeftDoubleStance),
    ] {
        motion.state_in(part, t, &mut q, &mut qd, &mut qdd);
        let phase = model.phase_id(phase_name(part)).unwrap();
        let ws = r.kinematics(phase, &q, &qd).unwrap();
        let root = &ws.motion[model.root()];
        assert!((root.rotation * root.v).norm() > 0.05, "{t}");
        assert!((root.rotation * root.w).norm() > 0.1, "{t}");
    }
}

/// The residuals of a random cycle by their definitions: at each heel strike the root's frame
/// from the old stance foot and from the new one (reference kinematics, `Motion::state_in`);
/// along the cycle the height of the foot that does not root, over the ground angles that foot
/// takes while it roots.
#[test]
fn residuals_of_a_random_cycle_are_their_definitions() {
    let model = default_model();
    let mut rng = Rng::new(41);
    let cycle = random_cycle(&model, &mut rng, false, 2..=5, 0.2);
    let motion = bind(&cycle, &model);
    let samples = 45;
    let mut ev = Evaluator::new(&model, samples, 5);
    ev.run(&motion, &mut Reference::new(&model));
    assert_eq!(ev.period, cycle.period);
    let n = model.dofs.len();
    let (mut q, mut qd, mut qdd) = (vec![0.0; n], vec![0.0; n], vec![0.0; n]);
    let mut r = Reference::new(&model);
    let phase = |p: CyclePhase| model.phase_id(phase_name(p)).unwrap();
    let strikes = [
        (
            0.0,
            CyclePhase::LeftSingleStance,
            CyclePhase::RightDoubleStance,
        ),
        (
            cycle.events.left_heel_strike,
            CyclePhase::RightSingleStance,
            CyclePhase::LeftDoubleStance,
        ),
    ];
    for (k, (fraction, old, new)) in strikes.into_iter().enumerate() {
        let t = fraction * cycle.period;
        let mut root = |part: CyclePhase| {
            motion.state_in(part, t, &mut q, &mut qd, &mut qdd);
            let ws = r.kinematics(phase(part), &q, &qd).unwrap();
            let m = &ws.motion[model.root()];
            (m.position, m.rotation, m.rotation * m.v, m.rotation * m.w)
        };
        let (p0, r0, v0, w0) = root(old);
        let (p1, r1, v1, w1) = root(new);
        let rel = r0.transpose() * r1;
        let skew = Vector3::new(
            rel[(2, 1)] - rel[(1, 2)],
            rel[(0, 2)] - rel[(2, 0)],
            rel[(1, 0)] - rel[(0, 1)],
        ) / 2.0;
        let tr = &ev.transitions[k];
        assert_eq!((tr.from, tr.to), (phase(old), phase(new)));
        assert_eq!((tr.time, tr.fraction), (t, fraction));
        for (got, want) in [
            (tr.step, p0 - p1),
            (tr.orientation, skew),
            (tr.velocity, v0 - v1),
            (tr.angular_velocity, w0 - w1),
        ] {
            assert!(
                (Vector3::from(got) - want).norm() < 1e-12,
                "{k}: {got:?} vs {want:?}"
            );
        }
        // A random cycle is not consistent: the residuals are there to be seen.
        assert!(tr.norms().iter().all(|&x| x > 1e-4), "{tr:?}");
    }
    // Clearance: the other foot's frame, and the range of its ground angle while it roots.
    let mut range = [[f64::INFINITY, f64::NEG_INFINITY]; 2];
    for i in 0..samples {
        let side = usize::from(!ev.part[i].right_stance());
        let angle = ev.state(i).0[model.rollover.dof];
        range[side] = [range[side][0].min(angle), range[side][1].max(angle)];
    }
    let profile = |foot: usize| match &model.rollover.feet[foot].profile {
        gaitgen::model::AnkleProfile::Rocker { radius, centre } => Profile::Rocker {
            radius: radius.nominal(&model),
            centre: Vector3::from(centre.map(|v| v.nominal(&model))),
        },
        gaitgen::model::AnkleProfile::Polynomial { .. } => unreachable!(),
    };
    let mut swing_heights = Vec::new();
    for i in 0..samples {
        let (q, qd, _) = ev.state(i);
        let other_side = usize::from(ev.part[i].right_stance());
        let name = ["right_foot", "left_foot"][other_side];
        let segment = model.segment_id(name).unwrap();
        let foot = model.rollover.foot_index(segment).unwrap();
        let ws = r.kinematics(ev.phase[i], q, qd).unwrap();
        let m = &ws.motion[segment];
        let frame = Frame {
            position: m.position,
            rotation: m.rotation,
            velocity: m.rotation * m.v,
            angular_velocity: m.rotation * m.w,
        };
        let h = foot_height(&profile(foot), &frame, range[other_side]);
        // The root's frame of the sample, from the same kinematics.
        let m = &ws.motion[model.root()];
        let root = &ev.root[i];
        assert!((root.position - m.position).norm() < 1e-12, "sample {i}");
        assert!((root.rotation - m.rotation).norm() < 1e-12, "sample {i}");
        assert!(
            (root.velocity - m.rotation * m.v).norm() < 1e-12,
            "sample {i}"
        );
        assert!(
            (root.angular_velocity - m.rotation * m.w).norm() < 1e-12,
            "sample {i}"
        );
        assert!(
            (ev.clearance[i] - h).abs() < 1e-12,
            "sample {i}: {} vs {h}",
            ev.clearance[i]
        );
        swing_heights.push(h);
    }
    assert!(swing_heights.iter().any(|h| h.abs() > 1e-3));
}

// ---------------------------------------------------------------------------------------------
// 5. The file format's round trip.

#[test]
fn cycles_with_random_coefficients_read_back_equal() {
    let model = default_model();
    let mut rng = Rng::new(51);
    for round in 0..20 {
        let mut cycle = random_cycle(&model, &mut rng, round % 2 == 0, 0..=6, 0.5);
        // Numbers that stress the shortest round-trip form (within the coefficients' range).
        let extremes = [
            1e-300,
            -5e-324,
            1.0 / 3.0,
            -0.0,
            9.876543210123457,
            -MAX_COEFFICIENT,
            f64::MIN_POSITIVE,
            0.1 + 0.2,
        ];
        let s = &mut cycle.dofs[round % 5].1;
        s.a0 = extremes[round % extremes.len()];
        if s.order() > 0 {
            s.b[0] = extremes[(round + 3) % extremes.len()];
        }
        // Periods across the admissible range, [0.1, 100] s.
        cycle.period = rng.uniform(1.0, 2.0) * 10f64.powi(round as i32 % 3 - 1);
        let text = cycle.to_toml(if round % 3 == 0 { "" } else { "header\n\nmore" });
        let (back, spans) = Cycle::from_toml("c.toml", &text).unwrap_or_else(|e| panic!("{e}"));
        assert_eq!(back, cycle, "{text}");
        // Bit for bit (PartialEq would accept -0.0 for 0.0).
        let bits = |c: &Cycle| -> Vec<u64> {
            let mut v = vec![c.period.to_bits()];
            for (_, s) in c.dofs.iter().chain(&c.ground_angles) {
                v.extend(
                    std::iter::once(&s.a0)
                        .chain(&s.a)
                        .chain(&s.b)
                        .map(|x| x.to_bits()),
                );
            }
            v
        };
        assert_eq!(bits(&back), bits(&cycle));
        assert_eq!(spans.dofs.len(), cycle.dofs.len());
        for (span, (name, _)) in spans.dofs.iter().zip(&cycle.dofs) {
            assert_eq!(&text[span.start..span.end], name);
        }
        // And binds to the same motion as the original.
        assert_eq!(bind(&back, &model), bind(&cycle, &model));
    }
}

/// A cycle file may quote its keys (TOML allows any string as a key); writing the cycle back
/// must give a file that reads back to the same cycle.
#[test]
fn names_that_need_quotes_read_back() {
    let text = "period = 1.0\nleft_foot = \"left foot\"\n\n[events]\nleft_toe_off = 0.1\n\
                left_heel_strike = 0.5\nright_toe_off = 0.6\n\n[dofs]\n\"hip x\" = { a0 = 0.1 }\n\
                \"a.b\" = { a0 = 0.2 }\n\n[ground_angles]\n\"left foot\" = { a0 = 0.0 }\n";
    let (cycle, _) = Cycle::from_toml("c.toml", text).unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(cycle.dofs[0].0, "hip x");
    let written = cycle.to_toml("");
    let back = Cycle::from_toml("back.toml", &written)
        .unwrap_or_else(|e| panic!("{written}\n{:?}", e.summary_lines()));
    assert_eq!(back.0, cycle);
    let mut control = cycle.clone();
    control.right_foot = "foot\u{7f}".into();
    let written = control.to_toml("");
    let back = Cycle::from_toml("back.toml", &written)
        .unwrap_or_else(|e| panic!("{written}\n{:?}", e.summary_lines()));
    assert_eq!(back.0, control);
}

#[test]
fn the_default_cycle_file_is_exactly_what_it_writes() {
    let (cycle, _) =
        Cycle::from_toml(DEFAULT_CYCLE_PATH, DEFAULT_CYCLE_TOML).unwrap_or_else(|e| panic!("{e}"));
    // The header is the file's leading comment block.
    let header: Vec<&str> = DEFAULT_CYCLE_TOML
        .lines()
        .take_while(|l| l.starts_with('#'))
        .map(|l| l.strip_prefix("# ").unwrap_or(&l[1..]))
        .collect();
    assert_eq!(cycle.to_toml(&header.join("\n")), DEFAULT_CYCLE_TOML);
    let model = default_model();
    let (c2, m2) = load("x.toml", DEFAULT_CYCLE_TOML, &model).unwrap();
    let (c1, m1) = default_cycle(&model).unwrap();
    assert_eq!((c1, m1), (c2, m2));
}

// ---------------------------------------------------------------------------------------------
// 6. Bind errors, with their places.

/// A cycle file for the default model: every DOF (the right side and the midline if symmetric)
/// with a one-harmonic series, and the ground angles.
fn cycle_text(model: &Model, symmetric: bool) -> String {
    let mut t = format!(
        "period = 1.1\nsymmetric = {symmetric}\nright_foot = \"right_foot\"\nleft_foot = \"left_foot\"\n\n\
         [events]\nleft_toe_off = 0.12\nleft_heel_strike = 0.5\nright_toe_off = 0.62\n\n[dofs]\n"
    );
    for d in 0..model.dofs.len() {
        let name = &model.dofs[d].name;
        // The rollover's angle is the feet's; the floating base is idle in a cycle.
        if matches!(
            model.dofs[d].owner,
            DofOwner::Rollover | DofOwner::Floating { .. }
        ) {
            continue;
        }
        let partner = other_side(name).filter(|o| model.dof_id(o).is_some());
        if symmetric && name.starts_with("left_") && partner.is_some() {
            continue;
        }
        // Midline harmonics of the right parity: X even, Y and Z odd.
        let (a, b) = if partner.is_some() {
            ("[0.1, 0.02]", "[0.05, 0.0]")
        } else if mirror(axis_of(model, d)) > 0.0 {
            ("[0.0, 0.02]", "[0.0, 0.01]")
        } else {
            ("[0.03, 0.0]", "[0.01, 0.0]")
        };
        t.push_str(&format!("{name} = {{ a0 = 0.0, a = {a}, b = {b} }}\n"));
    }
    t.push_str("\n[ground_angles]\nright_foot = { a0 = 0.0, a = [0.1], b = [0.2] }\n");
    if !symmetric {
        t.push_str("left_foot = { a0 = 0.0, a = [0.1], b = [0.2] }\n");
    }
    t
}

/// `line:column` of the first occurrence of `needle` (columns in characters, from 1); a `|` in
/// the needle marks the place within it (`left_foot = |"x"`: the quote).
fn at(text: &str, needle: &str) -> String {
    let (head, tail) = needle.split_once('|').unwrap_or(("", needle));
    let whole = format!("{head}{tail}");
    let offset = text
        .find(&whole)
        .unwrap_or_else(|| panic!("{whole:?} not in the text"))
        + head.len();
    let before = &text[..offset];
    let line = before.matches('\n').count() + 1;
    let line_start = before.rfind('\n').map_or(0, |i| i + 1);
    format!("{line}:{}", before[line_start..].chars().count() + 1)
}

/// The first line of `text` that starts with `prefix`, replaced by `with` (removed if empty).
fn edit(text: &str, prefix: &str, with: &str) -> String {
    let mut found = false;
    let out: Vec<&str> = text
        .lines()
        .filter_map(|l| {
            if !found && l.starts_with(prefix) {
                found = true;
                (!with.is_empty()).then_some(with)
            } else {
                Some(l)
            }
        })
        .collect();
    assert!(found, "no line {prefix}");
    out.join("\n") + "\n"
}

fn load_errors(text: &str, model: &Model) -> gaitgen::SpecErrors {
    match load("c.toml", text, model) {
        Ok(_) => panic!("loaded:\n{text}"),
        Err(e) => e,
    }
}

#[test]
fn the_generated_cycle_texts_load() {
    let model = default_model();
    for symmetric in [false, true] {
        let text = cycle_text(&model, symmetric);
        let (cycle, _) = load("c.toml", &text, &model).unwrap_or_else(|e| panic!("{e}"));
        assert_eq!(cycle.symmetric, symmetric);
        // The positions helper agrees with a hand count.
        assert_eq!(at(&text, "period"), "1:1");
        assert_eq!(at(&text, "[events]"), "6:1");
        assert_eq!(at(&text, "\"left_foot\""), "4:13");
    }
}

#[test]
fn an_unknown_dof_is_reported_where_it_is_with_a_hint() {
    let model = default_model();
    let text = cycle_text(&model, false);
    let bad = edit(
        &text,
        "right_knee_x =",
        "right_kne_x = { a0 = 0.0, a = [0.1], b = [0.0] }",
    );
    let e = load_errors(&bad, &model);
    assert_eq!(
        e.summary_lines(),
        [
            format!(
                "c.toml:{}: the model has no DOF `right_kne_x`",
                at(&bad, "right_kne_x")
            ),
            "c.toml: the cycle gives no series for DOF: `right_knee_x`".to_string(),
        ]
    );
    assert_eq!(
        e.diagnostics[0].hint.as_deref(),
        Some("did you mean `right_knee_x`?")
    );
    // Nothing close: no hint.
    let bad = edit(&text, "neck_z =", "elbow_flexion = { a0 = 0.0 }");
    let e = load_errors(&bad, &model);
    assert_eq!(
        e.summary_lines(),
        [
            format!(
                "c.toml:{}: the model has no DOF `elbow_flexion`",
                at(&bad, "elbow_flexion")
            ),
            "c.toml: the cycle gives no series for DOF: `neck_z`".to_string(),
        ]
    );
    assert_eq!(e.diagnostics[0].hint, None);
}

#[test]
fn the_rollover_dof_under_dofs_is_an_error() {
    let model = default_model();
    let text = cycle_text(&model, false);
    let bad = text.replace(
        "[ground_angles]",
        "rollover = { a0 = 0.1 }\n\n[ground_angles]",
    );
    assert_eq!(
        load_errors(&bad, &model).summary_lines(),
        [format!(
            "c.toml:{}: `rollover` is the rollover DOF: its motion is the stance foot's ground angle, given under [ground_angles]",
            at(&bad, "rollover =")
        )]
    );
}

#[test]
fn a_left_dof_in_a_symmetric_cycle_is_an_error() {
    let model = default_model();
    let text = cycle_text(&model, true);
    let bad = text.replace(
        "[ground_angles]",
        "left_hip_y = { a0 = 0.0, a = [0.1], b = [0.0] }\n\n[ground_angles]",
    );
    assert_eq!(
        load_errors(&bad, &model).summary_lines(),
        [format!(
            "c.toml:{}: a symmetric cycle gives `left_hip_y` as `right_hip_y` half a cycle later; remove it or set symmetric = false",
            at(&bad, "left_hip_y")
        )]
    );
    // The same file, not symmetric: the left DOF is fine, and the rest of the left side is
    // missing (in model order).
    let asym = bad.replace("symmetric = true", "symmetric = false");
    let e = load_errors(&asym, &model);
    let missing: Vec<&str> = model
        .dofs
        .iter()
        .map(|d| d.name.as_str())
        .filter(|n| n.starts_with("left_") && *n != "left_hip_y")
        .collect();
    assert_eq!(
        e.summary_lines(),
        [
            format!(
                "c.toml: the cycle gives no series for DOFs: `{}`",
                missing.join("`, `")
            ),
            "c.toml: the cycle gives no ground angle for `left_foot`".to_string(),
        ]
    );
}

#[test]
fn missing_dofs_are_listed_in_model_order() {
    let model = default_model();
    let text = cycle_text(&model, false);
    let bad = edit(&edit(&text, "right_ankle_z =", ""), "lumbosacral_y =", "");
    let bad = edit(&bad, "left_hip_x =", "");
    assert_eq!(
        load_errors(&bad, &model).summary_lines(),
        [
            "c.toml: the cycle gives no series for DOFs: `left_hip_x`, `right_ankle_z`, `lumbosacral_y`"
        ]
    );
    // Model order is canonical: left leg, right leg, torso (children sorted by name).
    let order: Vec<usize> = ["left_hip_x", "right_ankle_z", "lumbosacral_y"]
        .iter()
        .map(|n| model.dof_id(n).unwrap())
        .collect();
    assert!(order.windows(2).all(|w| w[0] < w[1]));
}

/// In a symmetric cycle the file gives the right side only, so a missing right DOF is reported
/// as that DOF alone (naming its left partner would send the user to add a left DOF, itself an
/// error in a symmetric cycle).
#[test]
fn a_symmetric_cycle_missing_a_right_dof_names_only_that_dof() {
    let model = default_model();
    let text = cycle_text(&model, true);
    let bad = edit(&text, "right_knee_x =", "");
    assert_eq!(
        load_errors(&bad, &model).summary_lines(),
        ["c.toml: the cycle gives no series for DOF: `right_knee_x`"]
    );
}

#[test]
fn midline_harmonics_of_the_wrong_parity_are_errors() {
    let model = default_model();
    let text = cycle_text(&model, true);
    // X keeps even harmonics only; here harmonic 3 of lumbosacral_x and harmonic 2 of neck_z.
    let bad = edit(
        &text,
        "lumbosacral_x =",
        "lumbosacral_x = { a0 = 0.3, a = [0.0, 0.2, 0.01], b = [0.0, 0.0, 0.0] }",
    );
    let bad = edit(
        &bad,
        "neck_z =",
        "neck_z = { a0 = 0.0, a = [0.1, 0.0, 0.0], b = [0.0, 0.001, 0.0] }",
    );
    assert_eq!(
        load_errors(&bad, &model).summary_lines(),
        [
            format!(
                "c.toml:{}: `lumbosacral_x` is on the midline of a symmetric cycle, so it has even harmonics only; harmonic 3 is not zero",
                at(&bad, "lumbosacral_x")
            ),
            format!(
                "c.toml:{}: `neck_z` is on the midline of a symmetric cycle, so it has odd harmonics only; harmonic 2 is not zero",
                at(&bad, "neck_z")
            ),
        ]
    );
    // Below 1e-12 a coefficient counts as zero (and is dropped).
    let fine = edit(
        &text,
        "neck_z =",
        "neck_z = { a0 = 0.0, a = [0.1, 1e-13], b = [0.0, -1e-13] }",
    );
    let (_, motion) = load("c.toml", &fine, &model).unwrap_or_else(|e| panic!("{e}"));
    let track = motion.dofs[model.dof_id("neck_z").unwrap()]
        .as_ref()
        .unwrap();
    assert_eq!(track.series.a, [0.1, 0.0]);
    assert_eq!(track.series.b, [0.0, 0.0]);
}

#[test]
fn unknown_and_repeated_feet_are_errors() {
    let model = default_model();
    let text = cycle_text(&model, false);
    let bad = text.replace("right_foot = \"right_foot\"", "right_foot = \"rigth_foot\"");
    let e = load_errors(&bad, &model);
    let lines = e.summary_lines();
    assert_eq!(
        lines[0],
        format!(
            "c.toml:{}: right_foot `rigth_foot` is not a rollover foot of the model",
            at(&bad, "\"rigth_foot\"")
        )
    );
    // The ground angle given for `right_foot` belongs to neither foot of the cycle now, and the
    // cycle's right foot has none.
    assert_eq!(
        lines[1..],
        [
            format!(
                "c.toml:{}: `right_foot` is neither the right nor the left foot of the cycle",
                at(&bad, "right_foot = {")
            ),
            "c.toml: the cycle gives no ground angle for `rigth_foot`".to_string(),
        ]
    );
    // A segment that is not a rollover foot.
    let bad = text.replace("left_foot = \"left_foot\"", "left_foot = \"head\"");
    let lines = load_errors(&bad, &model).summary_lines();
    assert_eq!(
        lines[0],
        format!(
            "c.toml:{}: left_foot `head` is not a rollover foot of the model",
            at(&bad, "\"head\"")
        )
    );
    // Both the same foot.
    let bad = text.replace("left_foot = \"left_foot\"", "left_foot = \"right_foot\"");
    let lines = load_errors(&bad, &model).summary_lines();
    assert_eq!(
        lines[0],
        format!(
            "c.toml:{}: right_foot and left_foot are both `right_foot`",
            at(&bad, "left_foot = |\"right_foot\"")
        )
    );
}

#[test]
fn missing_and_misplaced_ground_angles_are_errors() {
    let model = default_model();
    let text = cycle_text(&model, false);
    let bad = edit(&text, "left_foot = {", "");
    assert_eq!(
        load_errors(&bad, &model).summary_lines(),
        ["c.toml: the cycle gives no ground angle for `left_foot`"]
    );
    let bad = edit(&text, "right_foot = {", "");
    let bad = edit(&bad, "left_foot = {", "");
    assert_eq!(
        load_errors(&bad, &model).summary_lines(),
        [
            "c.toml: the cycle gives no ground angle for `right_foot`",
            "c.toml: the cycle gives no ground angle for `left_foot`"
        ]
    );
    // A symmetric cycle takes the left foot's from the right's.
    let sym = cycle_text(&model, true);
    let bad = format!("{sym}left_foot = {{ a0 = 0.0 }}\n");
    assert_eq!(
        load_errors(&bad, &model).summary_lines(),
        [format!(
            "c.toml:{}: a symmetric cycle gives the ground angle of `left_foot` as the right foot's half a cycle later; remove it",
            at(&bad, "left_foot = {")
        )]
    );
    let bad = edit(&sym, "right_foot = {", "");
    assert_eq!(
        load_errors(&bad, &model).summary_lines(),
        ["c.toml: the cycle gives no ground angle for `right_foot`"]
    );
    // A ground angle for a segment that is no foot of the cycle.
    let bad = format!("{text}head = {{ a0 = 0.0 }}\n");
    assert_eq!(
        load_errors(&bad, &model).summary_lines(),
        [format!(
            "c.toml:{}: `head` is neither the right nor the left foot of the cycle",
            at(&bad, "head =")
        )]
    );
}

#[test]
fn several_problems_are_reported_at_once() {
    let model = default_model();
    let text = cycle_text(&model, true);
    let bad = edit(&text, "right_hip_x =", "right_hip_xx = { a0 = 0.0 }");
    let bad = bad.replace(
        "[ground_angles]",
        "rollover = { a0 = 0.0 }\nleft_knee_x = { a0 = 0.0 }\n\n[ground_angles]",
    );
    let lines = load_errors(&bad, &model).summary_lines();
    assert_eq!(lines.len(), 4, "{lines:#?}");
    assert!(lines[0].starts_with(&format!(
        "c.toml:{}: the model has no DOF `right_hip_xx`",
        at(&bad, "right_hip_xx")
    )));
    assert!(lines[1].starts_with(&format!(
        "c.toml:{}: `rollover` is the rollover DOF",
        at(&bad, "rollover =")
    )));
    assert!(lines[2].starts_with(&format!(
        "c.toml:{}: a symmetric cycle gives `left_knee_x`",
        at(&bad, "left_knee_x")
    )));
    assert!(
        lines[3].starts_with("c.toml: the cycle gives no series for"),
        "{}",
        lines[3]
    );
    assert!(lines[3].contains("`right_hip_x`"));
}

// ---------------------------------------------------------------------------------------------
// 7. Fits.

/// Columns of a cycle's DOFs (every model DOF, both sides) and, if asked, its ground angles,
/// at `times`.
fn sampled_columns(
    model: &Model,
    cycle: &Cycle,
    times: &[f64],
    ground: bool,
) -> Vec<(String, Vec<f64>)> {
    let motion = bind(cycle, model);
    let n = model.dofs.len();
    let mut cols: Vec<(String, Vec<f64>)> = model
        .dofs
        .iter()
        .filter(|d| !matches!(d.owner, DofOwner::Rollover | DofOwner::Floating { .. }))
        .map(|d| (d.name.clone(), Vec::new()))
        .collect();
    let mut feet = vec![(format!("ground_angle.{}", cycle.right_foot), Vec::new())];
    feet.push((format!("ground_angle.{}", cycle.left_foot), Vec::new()));
    let (mut q, mut qd, mut qdd) = (vec![0.0; n], vec![0.0; n], vec![0.0; n]);
    for &t in times {
        let expected_r = expected_state(model, cycle, t, true);
        let expected_l = expected_state(model, cycle, t, false);
        motion.state(t, &mut q, &mut qd, &mut qdd);
        for (name, v) in &mut cols {
            let d = model.dof_id(name).unwrap();
            assert!((expected_r[d].0[0] - q[d]).abs() < 1e-14);
            v.push(expected_r[d].0[0]);
        }
        feet[0].1.push(expected_r[model.rollover.dof].0[0]);
        feet[1].1.push(expected_l[model.rollover.dof].0[0]);
    }
    if ground {
        if cycle.symmetric {
            feet.truncate(1);
        }
        cols.extend(feet);
    }
    cols
}

fn assert_series_close(a: &Series, b: &Series, tol: f64, what: &str) {
    let order = a.order().max(b.order());
    let get = |s: &Series, v: &dyn Fn(&Series) -> &Vec<f64>, k: usize| {
        v(s).get(k).copied().unwrap_or(0.0)
    };
    assert!(
        (a.a0 - b.a0).abs() <= tol,
        "{what} a0: {} vs {}",
        a.a0,
        b.a0
    );
    for k in 0..order {
        let (aa, ab) = (get(a, &|s| &s.a, k), get(b, &|s| &s.a, k));
        let (ba, bb) = (get(a, &|s| &s.b, k), get(b, &|s| &s.b, k));
        assert!(
            (aa - ab).abs() <= tol && (ba - bb).abs() <= tol,
            "{what} harmonic {}: ({aa}, {ba}) vs ({ab}, {bb})",
            k + 1
        );
    }
}

#[test]
fn a_fit_of_a_sampled_cycle_recovers_its_coefficients() {
    let model = default_model();
    let mut rng = Rng::new(71);
    for order in [3, 4, 5] {
        let mut cycle = random_cycle(&model, &mut rng, false, order..=order, 0.1);
        cycle.events = Events::NORMAL_WALKING;
        let times: Vec<f64> = (0..60).map(|i| i as f64 * cycle.period / 60.0).collect();
        let mut columns = sampled_columns(&model, &cycle, &times, true);
        columns.push(("percent".into(), vec![0.0; 60]));
        for period in [Some(cycle.period), None] {
            let options = FitOptions {
                order,
                period,
                ..FitOptions::default()
            };
            let (fitted, report) =
                fit_cycle(&model, &times, &columns, &options).unwrap_or_else(|e| panic!("{e}"));
            assert!((fitted.period - cycle.period).abs() < 1e-12);
            assert!(!fitted.symmetric);
            assert_eq!(fitted.dofs.len(), cycle.dofs.len());
            for (name, s) in &cycle.dofs {
                assert_series_close(fitted.dof(name).unwrap(), s, 1e-9, name);
            }
            for (foot, s) in &cycle.ground_angles {
                assert_series_close(fitted.ground_angle(foot).unwrap(), s, 1e-9, foot);
            }
            assert_eq!(report.rms.len(), cycle.dofs.len() + 2);
            for (name, r) in &report.rms {
                assert!(*r < 1e-12, "{name}: {r}");
            }
            assert_eq!(report.unused, ["percent"]);
        }
    }
}

#[test]
fn a_symmetric_fit_of_both_sides_recovers_a_symmetric_cycle() {
    let model = default_model();
    let mut rng = Rng::new(72);
    let order = 4;
    let mut cycle = random_cycle(&model, &mut rng, true, order..=order, 0.1);
    cycle.events = Events::NORMAL_WALKING;
    // Times not starting at zero: the first sample is right heel strike.
    let offset = 3.7;
    let times: Vec<f64> = (0..60).map(|i| i as f64 * cycle.period / 60.0).collect();
    let columns = sampled_columns(&model, &cycle, &times, true);
    let shifted: Vec<f64> = times.iter().map(|t| t + offset).collect();
    let options = FitOptions {
        order,
        symmetric: true,
        period: Some(cycle.period),
        ..FitOptions::default()
    };
    let (fitted, report) =
        fit_cycle(&model, &shifted, &columns, &options).unwrap_or_else(|e| panic!("{e}"));
    assert!(fitted.symmetric);
    assert_eq!(fitted.dofs.len(), cycle.dofs.len());
    for (name, s) in &cycle.dofs {
        assert_series_close(fitted.dof(name).unwrap(), s, 1e-9, name);
    }
    assert_eq!(fitted.ground_angles.len(), 1);
    assert_series_close(
        fitted.ground_angle("right_foot").unwrap(),
        cycle.ground_angle("right_foot").unwrap(),
        1e-9,
        "ground angle",
    );
    assert!(report.rms.iter().all(|(_, r)| *r < 1e-12), "{report:?}");
    assert!(report.unused.is_empty(), "{report:?}");
    // Only the left side: the same.
    let left_only: Vec<(String, Vec<f64>)> = columns
        .iter()
        .filter(|(n, _)| !n.starts_with("right_"))
        .cloned()
        .collect();
    let (fitted, _) =
        fit_cycle(&model, &times, &left_only, &options).unwrap_or_else(|e| panic!("{e}"));
    for (name, s) in &cycle.dofs {
        assert_series_close(fitted.dof(name).unwrap(), s, 1e-9, name);
    }
}

/// A symmetric fit keeps only the harmonics of a midline DOF's parity: for a rotation about Y
/// or Z the odd ones, so not the constant (a constant lean is the same on both steps, not
/// mirrored). Data from a symmetric cycle plus a constant and an even harmonic on
/// `lumbosacral_y` must fit back to the symmetric cycle.
#[test]
fn a_symmetric_fit_drops_the_constant_of_a_midline_rotation_about_y() {
    let model = default_model();
    let mut rng = Rng::new(74);
    let order = 3;
    let mut cycle = random_cycle(&model, &mut rng, true, order..=order, 0.1);
    cycle.events = Events::NORMAL_WALKING;
    let times: Vec<f64> = (0..60).map(|i| i as f64 * cycle.period / 60.0).collect();
    let mut columns = sampled_columns(&model, &cycle, &times, true);
    let w = TAU / cycle.period;
    let lean = columns
        .iter_mut()
        .find(|(n, _)| n == "lumbosacral_y")
        .unwrap();
    for (v, t) in lean.1.iter_mut().zip(&times) {
        *v += 0.05 + 0.02 * (2.0 * w * t).cos();
    }
    let options = FitOptions {
        order,
        symmetric: true,
        period: Some(cycle.period),
        ..FitOptions::default()
    };
    let (fitted, _) =
        fit_cycle(&model, &times, &columns, &options).unwrap_or_else(|e| panic!("{e}"));
    assert_series_close(
        fitted.dof("lumbosacral_y").unwrap(),
        cycle.dof("lumbosacral_y").unwrap(),
        1e-9,
        "lumbosacral_y",
    );
}

/// A Y or Z rotation of a leg joint (hip, ankle).
fn is_leg_yz(name: &str) -> bool {
    ["hip_y", "hip_z", "ankle_z"]
        .iter()
        .any(|j| name == format!("right_{j}") || name == format!("left_{j}"))
}

/// The root's pitch (elevation of its Y axis) with `foot` rooting the kinematics in its single
/// stance, at the fitted cycle's state at `t`.
fn root_pitch_sine(model: &Model, motion: &Motion, right: bool, t: f64) -> f64 {
    let n = model.dofs.len();
    let (mut q, mut qd, mut qdd) = (vec![0.0; n], vec![0.0; n], vec![0.0; n]);
    let part = if right {
        CyclePhase::RightSingleStance
    } else {
        CyclePhase::LeftSingleStance
    };
    motion.state_in(part, t, &mut q, &mut qd, &mut qdd);
    let phase = model.phase_id(phase_name(part)).unwrap();
    qd.fill(0.0);
    let mut r = Reference::new(model);
    let ws = r.kinematics(phase, &q, &qd).unwrap();
    ws.motion[model.root()].rotation[(2, 1)]
}

#[test]
fn ground_angles_fitted_without_columns_close_the_chain_to_the_root_pitch() {
    let model = default_model();
    let mut rng = Rng::new(73);
    let order = 4;
    let mut cycle = random_cycle(&model, &mut rng, false, order..=order, 0.1);
    cycle.events = Events::NORMAL_WALKING;
    let times: Vec<f64> = (0..60).map(|i| i as f64 * cycle.period / 60.0).collect();
    let w = TAU / cycle.period;
    let target: Vec<f64> = times
        .iter()
        .map(|t| 0.05 * (w * t).sin() - 0.02 * (2.0 * w * t).cos() + 0.01)
        .collect();
    let target_series = Series {
        a0: 0.01,
        a: vec![0.0, -0.02, 0.0, 0.0],
        b: vec![0.05, 0.0, 0.0, 0.0],
    };

    // (1) A sagittal stance chain (no Y or Z rotation in either leg): the root's pitch is the
    // ground angle less the ankle, knee and hip X angles, so the closing ground angle is
    // exactly target + ankle_x + knee_x + hip_x, a series of the same order.
    let mut sagittal = cycle.clone();
    for (name, s) in &mut sagittal.dofs {
        if is_leg_yz(name) {
            *s = Series::constant(0.0, order);
        }
    }
    let mut columns = sampled_columns(&model, &sagittal, &times, false);
    columns.push(("root_pitch".into(), target.clone()));
    let options = FitOptions {
        order,
        period: Some(cycle.period),
        ..FitOptions::default()
    };
    let (fitted, report) =
        fit_cycle(&model, &times, &columns, &options).unwrap_or_else(|e| panic!("{e}"));
    assert!(report.unused.is_empty(), "{report:?}");
    for side in ["right", "left"] {
        let mut expected = target_series.clone();
        for joint in ["ankle_x", "knee_x", "hip_x"] {
            let s = sagittal.dof(&format!("{side}_{joint}")).unwrap();
            expected.a0 += s.a0;
            for k in 0..order {
                expected.a[k] += s.a[k];
                expected.b[k] += s.b[k];
            }
        }
        let foot = format!("{side}_foot");
        assert_series_close(fitted.ground_angle(&foot).unwrap(), &expected, 1e-9, &foot);
    }
    let motion = bind(&fitted, &model);
    for (i, &t) in times.iter().enumerate() {
        for right in [true, false] {
            let s = root_pitch_sine(&model, &motion, right, t);
            assert!((s - target[i].sin()).abs() < 1e-10, "{t}: {s}");
        }
    }

    // (2) Legs with small Y and Z rotations: the closing angle is no longer a finite series;
    // the fitted one closes the chain to within the fit's residual, which is of second order
    // in the Y and Z amplitudes.
    let mut fit_rms = Vec::new();
    for scale in [0.3, 0.03] {
        let mut small = cycle.clone();
        for (name, s) in &mut small.dofs {
            if is_leg_yz(name) {
                s.a0 *= scale;
                s.a.iter_mut().chain(&mut s.b).for_each(|x| *x *= scale);
            }
        }
        let mut columns = sampled_columns(&model, &small, &times, false);
        columns.push(("root_pitch".into(), target.clone()));
        let (fitted, report) =
            fit_cycle(&model, &times, &columns, &options).unwrap_or_else(|e| panic!("{e}"));
        let rms: Vec<f64> = ["right_foot", "left_foot"]
            .iter()
            .map(|f| {
                let key = format!("ground_angle.{f}");
                report.rms.iter().find(|(n, _)| *n == key).unwrap().1
            })
            .collect();
        let motion = bind(&fitted, &model);
        let mut worst = [0.0f64; 2];
        let mut sum_sq = [0.0f64; 2];
        for (i, &t) in times.iter().enumerate() {
            for (k, right) in [true, false].into_iter().enumerate() {
                let e = root_pitch_sine(&model, &motion, right, t).asin() - target[i];
                worst[k] = worst[k].max(e.abs());
                sum_sq[k] += e * e;
            }
        }
        for k in 0..2 {
            // The pitch error is the ground angle's fit error (the pitch follows the ground
            // angle about one for one).
            let rms_pitch = (sum_sq[k] / times.len() as f64).sqrt();
            assert!(
                (rms_pitch - rms[k]).abs() <= 0.02 * rms[k],
                "scale {scale}: pitch RMS {rms_pitch} vs ground-angle fit RMS {}",
                rms[k]
            );
            if scale == 0.03 {
                assert!(worst[k] < 1e-6, "scale {scale}: {worst:?}");
            }
        }
        fit_rms.push(rms);
    }
    for k in 0..2 {
        let ratio = fit_rms[0][k] / fit_rms[1][k];
        assert!((70.0..130.0).contains(&ratio), "{fit_rms:?}: not quadratic");
    }
}

#[test]
fn fit_errors_are_reported() {
    let model = default_model();
    let times: Vec<f64> = (0..20).map(|i| i as f64 * 0.05).collect();
    let options = FitOptions::default();
    let e = fit_cycle(&model, &times, &[], &options).unwrap_err();
    assert_eq!(e.to_string(), "no column for DOF `left_hip_x`");
    let e = fit_cycle(&model, &[0.0, 0.0, 0.1], &[], &options).unwrap_err();
    assert!(matches!(e, gaitgen::cycle::FitCycleError::Times(_)), "{e}");
    let e = fit_cycle(
        &model,
        &times,
        &[("right_hip_x".into(), vec![0.0; 3])],
        &options,
    )
    .unwrap_err();
    assert_eq!(
        e.to_string(),
        "column `right_hip_x` has 3 values for 20 times"
    );
}

// ---------------------------------------------------------------------------------------------
// 8. Foot height.

fn rot_x(t: f64) -> Matrix3<f64> {
    let (s, c) = t.sin_cos();
    Matrix3::new(1.0, 0.0, 0.0, 0.0, c, -s, 0.0, s, c)
}

fn frame_at(position: Vector3<f64>, rotation: Matrix3<f64>) -> Frame {
    Frame {
        position,
        rotation,
        ..Frame::REST
    }
}

/// The lowest point of the rocker's arc over foot angles in `[lo, hi]`, by dense sampling.
fn lowest_rim_point(radius: f64, centre: Vector3<f64>, foot: &Frame, lo: f64, hi: f64) -> f64 {
    let n = 20000;
    (0..=n)
        .map(|k| {
            let phi = lo + (hi - lo) * k as f64 / n as f64;
            let rim = centre + radius * Vector3::new(0.0, -phi.sin(), -phi.cos());
            (foot.position + foot.rotation * rim).z
        })
        .fold(f64::INFINITY, f64::min)
}

#[test]
fn the_height_of_a_rocker_foot_is_its_lowest_rim_point_within_the_range() {
    let (radius, centre) = (0.28, Vector3::new(0.01, 0.067, 0.21));
    let profile = Profile::Rocker { radius, centre };
    let range = [-0.3, 0.5];
    let mut rng = Rng::new(81);
    for _ in 0..50 {
        let t = rng.uniform(-0.8, 1.0);
        let position = Vector3::new(
            rng.uniform(-1.0, 1.0),
            rng.uniform(-1.0, 1.0),
            rng.uniform(0.0, 0.3),
        );
        let foot = frame_at(position, rot_x(t));
        let h = foot_height(&profile, &foot, range);
        // Closed form: the rim point below the centre when the pitch is within the range, the
        // range's nearer end's rim point otherwise.
        let c = position + rot_x(t) * centre;
        let expected = if (range[0]..=range[1]).contains(&t) {
            position.z + (rot_x(t) * centre).z - radius
        } else {
            let end = t.clamp(range[0], range[1]);
            c.z - radius * (t - end).cos()
        };
        assert!((h - expected).abs() < 1e-14, "pitch {t}: {h} vs {expected}");
        let sampled = lowest_rim_point(radius, centre, &foot, range[0], range[1]);
        assert!(
            (h - sampled).abs() < 1e-9,
            "pitch {t}: {h} vs sampled {sampled}"
        );
    }
    // Any orientation (the rim circle tilted): against the sampled arc.
    for _ in 0..50 {
        let axis = Vector3::new(
            rng.uniform(-1.0, 1.0),
            rng.uniform(-1.0, 1.0),
            rng.uniform(-1.0, 1.0),
        );
        let rotation =
            *nalgebra::Rotation3::from_scaled_axis(axis.normalize() * rng.uniform(0.0, 0.7))
                .matrix();
        let foot = frame_at(Vector3::new(0.0, 0.0, 0.1), rotation);
        let h = foot_height(&profile, &foot, range);
        let sampled = lowest_rim_point(radius, centre, &foot, range[0], range[1]);
        assert!(
            (h - sampled).abs() < 1e-9,
            "{rotation}: {h} vs sampled {sampled}"
        );
    }
    // A foot placed by its rollover joint at an angle within the range touches the ground.
    for t in [-0.3, -0.1, 0.0, 0.2, 0.5] {
        let ankle = profile.ankle(t, t.sin_cos()).position;
        let h = foot_height(&profile, &frame_at(ankle, rot_x(t)), range);
        assert!(h.abs() < 1e-15, "{t}: {h}");
    }
    // An empty range (a foot that never roots): the foot-flat rim point.
    let foot = frame_at(Vector3::new(0.0, 0.0, 0.2), rot_x(0.4));
    let h = foot_height(&profile, &foot, [f64::INFINITY, f64::NEG_INFINITY]);
    let c = foot.position + rot_x(0.4) * centre;
    assert!((h - (c.z - radius * 0.4f64.cos())).abs() < 1e-15);
}

#[test]
fn the_height_of_a_polynomial_foot_is_its_ankle_above_the_profile() {
    let profile = Profile::Polynomial {
        coeffs: [
            vec![0.0],
            vec![-0.06, -0.25, 0.02],
            vec![0.07, 0.01, 0.12, -0.05],
        ],
    };
    let pz = |t: f64| 0.07 + 0.01 * t + 0.12 * t * t - 0.05 * t * t * t;
    let range = [-0.4, 0.6];
    for t in [-0.9, -0.4, -0.2, 0.0, 0.3, 0.6, 1.1] {
        for lift in [0.0, 0.05, -0.01] {
            let position = Vector3::new(0.1, -0.3, pz(t) + lift);
            let h = foot_height(&profile, &frame_at(position, rot_x(t)), range);
            let expected = position.z - pz(t.clamp(range[0], range[1]));
            assert!(
                (h - expected).abs() < 1e-15,
                "pitch {t}, lift {lift}: {h} vs {expected}"
            );
            if (range[0]..=range[1]).contains(&t) {
                assert!((h - lift).abs() < 1e-15);
            }
        }
    }
}

// ---------------------------------------------------------------------------------------------
// 9. No allocation per evaluated cycle.

#[test]
fn evaluating_a_cycle_again_allocates_nothing() {
    let model = default_model();
    let (_, default_motion) = default_cycle(&model).unwrap_or_else(|e| panic!("{e}"));
    let mut rng = Rng::new(91);
    let other = bind(&random_cycle(&model, &mut rng, false, 2..=7, 0.2), &model);
    let mut reference = Reference::new(&model);
    let mut generated = Generated::new().unwrap();
    for motion in [&default_motion, &other] {
        for residuals in [true, false] {
            for samples in [100, 37] {
                // Set up with fewer harmonics than the motion: the first run grows the basis.
                let mut ev = Evaluator::new(&model, samples, 1).with_residuals(residuals);
                ev.run(motion, &mut reference);
                let before = allocations();
                ev.run(motion, &mut reference);
                let reference_allocations = allocations() - before;
                ev.run(motion, &mut generated);
                let before = allocations();
                ev.run(motion, &mut generated);
                let generated_allocations = allocations() - before;
                std::hint::black_box(&ev.loads);
                assert_eq!(
                    (reference_allocations, generated_allocations),
                    (0, 0),
                    "allocations (reference, generated), {samples} samples, residuals {residuals}"
                );
            }
        }
    }
}

#[test]
fn a_motion_of_another_model_leaves_nan_and_does_not_panic() {
    let model = default_model();
    let (_, motion) = default_cycle(&model).unwrap_or_else(|e| panic!("{e}"));
    let pendulum = gaitgen::load_spec(
        "pendulum.toml",
        &std::fs::read_to_string(concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/tests/models/pendulum.toml"
        ))
        .unwrap(),
    )
    .unwrap_or_else(|e| panic!("{e}"));
    // The evaluator and the solver of the pendulum, the motion of the walker.
    let mut ev = Evaluator::new(&pendulum, 10, 5);
    ev.run(&motion, &mut Reference::new(&pendulum));
    assert!(ev.loads.iter().all(|x| x.is_nan()));
    assert!(ev.transitions[0].step[0].is_nan());
    // The walker's evaluator, the pendulum's solver.
    let mut ev = Evaluator::new(&model, 10, 5);
    ev.run(&motion, &mut Reference::new(&pendulum));
    assert!(ev.loads.iter().all(|x| x.is_nan()));
}

#[test]
fn half_a_symmetric_cycle_mirrored_equals_the_whole_cycle() {
    let model = default_model();
    let (_, motion) = default_cycle(&model).unwrap_or_else(|e| panic!("{e}"));
    let mut generated = Generated::new().unwrap_or_else(|e| panic!("{e}"));
    let mirror =
        gaitgen::cycle::mirror::Mirror::of(&mut generated).unwrap_or_else(|e| panic!("{e}"));
    for samples in [100, 64, 37] {
        let mut full = Evaluator::new(&model, samples, 5);
        let mut half = Evaluator::new(&model, samples, 5).with_mirror(mirror.clone());
        full.run(&motion, &mut generated);
        half.run(&motion, &mut generated);
        let m = gaitgen::table::output_count(&model);
        let (worst, _) = worst_relative(&full.loads, &half.loads, m);
        assert!(worst < 1e-12, "{samples} samples: loads {worst:e}");
        for i in 0..samples {
            let (a, b) = (full.state(i), half.state(i));
            for (x, y) in [(a.0, b.0), (a.1, b.1), (a.2, b.2)] {
                for (u, v) in x.iter().zip(y) {
                    assert!((u - v).abs() <= 1e-12 * u.abs().max(1.0), "sample {i}");
                }
            }
            assert!((full.clearance[i] - half.clearance[i]).abs() < 1e-12);
            let (ra, rb) = (&full.root[i], &half.root[i]);
            assert!((ra.position - rb.position).norm() < 1e-12, "sample {i}");
            assert!((ra.rotation - rb.rotation).norm() < 1e-12, "sample {i}");
            assert!((ra.velocity - rb.velocity).norm() < 1e-12, "sample {i}");
            assert!(
                (ra.angular_velocity - rb.angular_velocity).norm() < 1e-12,
                "sample {i}"
            );
        }
        assert_eq!(full.transitions, half.transitions);
    }
}

#[test]
fn a_model_that_is_not_its_own_mirror_image_is_refused() {
    let text = std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/generated-model/skeleton.toml"
    ))
    .unwrap();
    // A heavier left shank.
    let at = text.find("name = \"left_shank\"").unwrap();
    let mut lopsided = text.clone();
    let mass = at + text[at..].find("mass = ").unwrap();
    lopsided.replace_range(mass..mass + "mass = 3.2475".len(), "mass = 4.0");
    let model = gaitgen::load_spec("lopsided.toml", &lopsided).unwrap_or_else(|e| panic!("{e}"));
    let err = gaitgen::cycle::mirror::Mirror::of(&mut Reference::new(&model)).unwrap_err();
    assert!(
        err.to_string()
            .starts_with("the model is not its own mirror image: in phase"),
        "{err}"
    );
    // The default model is.
    assert!(gaitgen::cycle::mirror::Mirror::of(&mut Reference::new(&default_model())).is_ok());
    // A model without sides maps onto itself, and is its mirror image only if its midline
    // segments are: the pendulum's bob has products of inertia Ixy and Ixz.
    let pendulum =
        gaitgen::load_spec("pendulum.toml", &pendulum_text()).unwrap_or_else(|e| panic!("{e}"));
    let err = gaitgen::cycle::mirror::Mirror::of(&mut Reference::new(&pendulum)).unwrap_err();
    assert!(
        matches!(&err, gaitgen::cycle::mirror::MirrorError::NotSymmetric { phase, .. } if phase == "hanging"),
        "{err}"
    );
    let symmetric = pendulum_text().replace(
        "inertia = [[0.05, 0.01, -0.002], [0.01, 0.04, 0.003], [-0.002, 0.003, 0.03]]",
        "inertia = [[0.05, 0.0, 0.0], [0.0, 0.04, 0.003], [0.0, 0.003, 0.03]]",
    );
    let pendulum =
        gaitgen::load_spec("symmetric.toml", &symmetric).unwrap_or_else(|e| panic!("{e}"));
    let mirror = gaitgen::cycle::mirror::Mirror::of(&mut Reference::new(&pendulum))
        .unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(mirror.phase, [0]);
    assert!(mirror.dof.iter().enumerate().all(|(d, &(p, _))| p == d));
}

fn pendulum_text() -> String {
    std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/tests/models/pendulum.toml"
    ))
    .unwrap()
}
