//! Reverse-mode gradients of whole cycles (`Evaluator::pullback`) against central finite
//! differences, through the interpreted tapes and through the generated vector-Jacobian
//! products; and the two against each other.

mod common;

use common::Rng;
use gaitgen::cycle::gradient::{frame_value_count, frame_values};
use gaitgen::cycle::{
    CycleGradient, CyclePhase, Evaluator, Frame, Interpreted, Motion, MotionGradient, Seed,
    default_cycle,
};
use gaitgen::table::output_count;
use generated_model::Generated;

const SAMPLES: usize = 20;

/// A random linear functional of every result the seed can weigh: loads, states and frames
/// of every sample, and the frames at both heel strikes.
fn random_seed(model: &gaitgen::Model, rng: &mut Rng) -> Seed {
    let mut seed = Seed::new(model, SAMPLES);
    let scale = |v: &mut Vec<f64>, rng: &mut Rng, s: f64| {
        for x in v.iter_mut() {
            *x = rng.uniform(-s, s);
        }
    };
    scale(&mut seed.loads, rng, 1e-3);
    scale(&mut seed.q, rng, 1.0);
    scale(&mut seed.qd, rng, 1.0);
    scale(&mut seed.qdd, rng, 0.1);
    scale(&mut seed.frames, rng, 1.0);
    for t in seed.transitions.iter_mut().flatten() {
        scale(t, rng, 1.0);
    }
    seed
}

/// The functional's value at the motion.
fn functional(model: &mut impl CycleGradient, motion: &Motion, seed: &Seed) -> f64 {
    let mut ev = Evaluator::new(model.model(), SAMPLES, 5);
    ev.run(motion, model);
    let m = model.model().clone();
    let (n, o, f) = (m.dofs.len(), output_count(&m), frame_value_count(&m));
    let mut frames = vec![Frame::REST; 1 + m.rollover.feet.len()];
    let mut values = vec![0.0; f];
    let mut sum = 0.0;
    for i in 0..SAMPLES {
        let (q, qd, qdd) = ev.state(i);
        let dot = |a: &[f64], b: &[f64]| a.iter().zip(b).map(|(x, y)| x * y).sum::<f64>();
        sum += dot(ev.sample_loads(i), &seed.loads[i * o..(i + 1) * o]);
        sum += dot(q, &seed.q[i * n..(i + 1) * n]);
        sum += dot(qd, &seed.qd[i * n..(i + 1) * n]);
        sum += dot(qdd, &seed.qdd[i * n..(i + 1) * n]);
        model.frames(ev.phase[i], q, qd, &mut frames);
        frame_values(&frames, &mut values);
        sum += dot(&values, &seed.frames[i * f..(i + 1) * f]);
    }
    let strikes = [
        (
            0.0,
            [CyclePhase::LeftSingleStance, CyclePhase::RightDoubleStance],
        ),
        (
            motion.events.left_heel_strike,
            [CyclePhase::RightSingleStance, CyclePhase::LeftDoubleStance],
        ),
    ];
    let (mut q, mut qd, mut qdd) = (vec![0.0; n], vec![0.0; n], vec![0.0; n]);
    for (k, (fraction, parts)) in strikes.into_iter().enumerate() {
        for (side, part) in parts.into_iter().enumerate() {
            motion.state_in(part, fraction * motion.period, &mut q, &mut qd, &mut qdd);
            model.frames(motion.phases.phase(part), &q, &qd, &mut frames);
            frame_values(&frames, &mut values);
            sum += values
                .iter()
                .zip(&seed.transitions[k][side])
                .map(|(x, y)| x * y)
                .sum::<f64>();
        }
    }
    sum
}

fn pullback(model: &mut impl CycleGradient, motion: &Motion, seed: &Seed) -> MotionGradient {
    let mut ev = Evaluator::new(model.model(), SAMPLES, 5);
    ev.run(motion, model);
    let mut grad = MotionGradient::zeros(motion);
    ev.pullback(motion, model, seed, &mut grad);
    grad
}

/// Every coefficient of a few tracks (a hip, the pelvis-side midline, a left DOF of the
/// symmetric cycle, both ground angles) against central differences.
fn check_against_differences(model: &mut impl CycleGradient) {
    let m = model.model().clone();
    let (_, motion) = default_cycle(&m).unwrap_or_else(|e| panic!("{e}"));
    let mut rng = Rng::new(7);
    let seed = random_seed(&m, &mut rng);
    let grad = pullback(model, &motion, &seed);
    let mut worst = 0.0f64;
    let dofs = [
        "right_hip_x",
        "left_knee_x",
        "lumbosacral_y",
        "right_ankle_z",
    ];
    let mut checked = 0;
    for name in dofs {
        let d = m.dof_id(name).expect("a DOF of the default model");
        let order = motion.dofs[d].as_ref().expect("a track").series.order();
        for c in 0..=2 * order {
            let exact = {
                let g = grad.dofs[d].as_ref().expect("a gradient");
                match c {
                    0 => g.a0,
                    c if c <= order => g.a[c - 1],
                    c => g.b[c - order - 1],
                }
            };
            let mut at = |h: f64| {
                let mut moved = motion.clone();
                let t = moved.dofs[d].as_mut().expect("a track");
                match c {
                    0 => t.series.a0 += h,
                    c if c <= order => t.series.a[c - 1] += h,
                    c => t.series.b[c - order - 1] += h,
                }
                functional(model, &moved, &seed)
            };
            let h = 1e-6;
            let fd = (at(h) - at(-h)) / (2.0 * h);
            let err = (fd - exact).abs() / exact.abs().max(1.0);
            worst = worst.max(err);
            checked += 1;
            assert!(err < 1e-6, "{name} coefficient {c}: {exact} vs {fd}");
        }
    }
    for side in 0..2 {
        let order = motion.ground[side].series.order();
        for k in 0..order {
            let exact = grad.ground[side].b[k];
            let mut at = |h: f64| {
                let mut moved = motion.clone();
                moved.ground[side].series.b[k] += h;
                functional(model, &moved, &seed)
            };
            let fd = (at(1e-6) - at(-1e-6)) / 2e-6;
            let err = (fd - exact).abs() / exact.abs().max(1.0);
            worst = worst.max(err);
            checked += 1;
            assert!(err < 1e-6, "ground {side} coefficient {k}: {exact} vs {fd}");
        }
    }
    eprintln!("{checked} coefficients, worst relative error {worst:.1e}");
}

#[test]
fn interpreted_gradients_match_finite_differences() {
    let model = common::model("default");
    let mut interpreted = Interpreted::new(&model).unwrap_or_else(|e| panic!("{e}"));
    check_against_differences(&mut interpreted);
}

#[test]
fn generated_gradients_match_finite_differences() {
    check_against_differences(&mut Generated::new().unwrap_or_else(|e| panic!("{e}")));
}

#[test]
fn generated_and_interpreted_gradients_agree_to_the_bit() {
    let model = common::model("default");
    let (_, motion) = default_cycle(&model).unwrap_or_else(|e| panic!("{e}"));
    let mut rng = Rng::new(11);
    let seed = random_seed(&model, &mut rng);
    let mut interpreted = Interpreted::new(&model).unwrap_or_else(|e| panic!("{e}"));
    let a = pullback(&mut interpreted, &motion, &seed);
    let b = pullback(
        &mut Generated::new()
            .unwrap_or_else(|e| panic!("{e}"))
            .with_lanes(1),
        &motion,
        &seed,
    );
    assert_eq!(a, b);
    // Four samples per call of the phase functions and of their products (runs of any length,
    // the last call of a run with spare lanes), and samples without load cotangents skipped.
    let mut sparse = seed.clone();
    let m = sparse.loads.len() / SAMPLES;
    for i in [0, 1, 7, 8, 9, 15, 19] {
        sparse.loads[i * m..(i + 1) * m].fill(0.0);
    }
    let generated = &mut Generated::new().unwrap_or_else(|e| panic!("{e}"));
    for seed in [&seed, &sparse] {
        assert_eq!(
            pullback(&mut interpreted, &motion, seed),
            pullback(generated, &motion, seed)
        );
    }
}

/// Pulling back a mirrored run (half the cycle evaluated, the rest its mirror image) gives the
/// gradient of the full run: the mirrored states equal the direct ones.
#[test]
fn a_mirrored_run_pulls_back_like_a_full_one() {
    let model = common::model("default");
    let (_, motion) = default_cycle(&model).unwrap_or_else(|e| panic!("{e}"));
    let mut generated = Generated::new().unwrap_or_else(|e| panic!("{e}"));
    let mirror =
        gaitgen::cycle::mirror::Mirror::of(&mut generated).unwrap_or_else(|e| panic!("{e}"));
    let seed = random_seed(&model, &mut Rng::new(13));
    let mut full = Evaluator::new(&model, SAMPLES, 5);
    let mut half = Evaluator::new(&model, SAMPLES, 5).with_mirror(mirror);
    let (mut a, mut b) = (
        MotionGradient::zeros(&motion),
        MotionGradient::zeros(&motion),
    );
    full.run(&motion, &mut generated);
    full.pullback(&motion, &mut generated, &seed, &mut a);
    half.run(&motion, &mut generated);
    half.pullback(&motion, &mut generated, &seed, &mut b);
    let flat = |g: &MotionGradient| -> Vec<f64> {
        g.dofs
            .iter()
            .flatten()
            .chain(&g.ground)
            .flat_map(|s| std::iter::once(s.a0).chain(s.a.clone()).chain(s.b.clone()))
            .collect()
    };
    let (a, b) = (flat(&a), flat(&b));
    let scale = a.iter().fold(0.0f64, |m, x| m.max(x.abs()));
    let worst = a
        .iter()
        .zip(&b)
        .fold(0.0f64, |m, (x, y)| m.max((x - y).abs()));
    assert!(worst <= 1e-12 * scale, "worst {worst:e} of {scale:e}");
}

/// A seed of another size gives NaN, not a panic.
#[test]
fn a_seed_of_another_size_gives_nan() {
    let model = common::model("default");
    let (_, motion) = default_cycle(&model).unwrap_or_else(|e| panic!("{e}"));
    let mut generated = Generated::new().unwrap_or_else(|e| panic!("{e}"));
    let mut ev = Evaluator::new(&model, SAMPLES, 5);
    ev.run(&motion, &mut generated);
    let mut grad = MotionGradient::zeros(&motion);
    ev.pullback(
        &motion,
        &mut generated,
        &Seed::new(&model, SAMPLES + 1),
        &mut grad,
    );
    assert!(grad.ground[0].a0.is_nan());
}

/// The clearance's partial derivatives against central differences: rocker and polynomial
/// soles, the pitch free and clamped to either end of the range, and a range never rolled on.
#[test]
fn foot_height_partials_match_finite_differences() {
    use gaitgen::cycle::evaluate::{foot_height, foot_height_partials};
    use gaitgen::dynamics::rollover::Profile;
    use nalgebra::{Matrix3, Rotation3, Vector3};
    let rocker = Profile::Rocker {
        radius: 0.28,
        centre: Vector3::new(0.0, 0.067, 0.21),
    };
    let polynomial = Profile::Polynomial {
        coeffs: [vec![0.0], vec![-0.067, -0.28], vec![0.07, 0.0, 0.1]],
    };
    let frame = |pitch: f64| Frame {
        position: Vector3::new(0.1, 0.3, 0.05),
        rotation: (Rotation3::from_euler_angles(pitch, 0.05, 0.1)).into_inner(),
        ..Frame::REST
    };
    let mut checked = 0;
    for profile in [&rocker, &polynomial] {
        for (pitch, range) in [
            (0.1, [-0.3, 0.4]),  // free
            (-0.5, [-0.3, 0.4]), // clamped at the lower end
            (0.6, [-0.3, 0.4]),  // clamped at the upper end
            (0.1, [f64::INFINITY, f64::NEG_INFINITY]),
        ] {
            let f = frame(pitch);
            let (h, d_frame, d_range) = foot_height_partials(profile, &f, range);
            assert_eq!(h, foot_height(profile, &f, range));
            let mut values = [0.0; 18];
            gaitgen::cycle::gradient::frame_values(&[f], &mut values);
            let of = |v: &[f64; 18], range: [f64; 2]| {
                let g = Frame {
                    position: Vector3::new(v[0], v[1], v[2]),
                    rotation: Matrix3::new(v[3], v[4], v[5], v[6], v[7], v[8], v[9], v[10], v[11]),
                    ..Frame::REST
                };
                foot_height(profile, &g, range)
            };
            let e = 1e-7;
            for k in 0..12 {
                let (mut up, mut down) = (values, values);
                up[k] += e;
                down[k] -= e;
                let fd = (of(&up, range) - of(&down, range)) / (2.0 * e);
                assert!(
                    (fd - d_frame[k]).abs() < 1e-6,
                    "value {k}: {} vs {fd}",
                    d_frame[k]
                );
                checked += 1;
            }
            if range[0] <= range[1] {
                for end in 0..2 {
                    let (mut up, mut down) = (range, range);
                    up[end] += e;
                    down[end] -= e;
                    let fd = (of(&values, up) - of(&values, down)) / (2.0 * e);
                    assert!(
                        (fd - d_range[end]).abs() < 1e-6,
                        "end {end}: {} vs {fd}",
                        d_range[end]
                    );
                }
            } else {
                assert_eq!(d_range, [0.0, 0.0]);
            }
        }
    }
    assert_eq!(checked, 96);
}
