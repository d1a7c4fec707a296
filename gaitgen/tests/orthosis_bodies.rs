//! Orthoses as bodies of their own (`gaitgen::device`'s `[[body]]` and `[[spring]]`, seed 001
//! section 7.2): the bodies placed beside their segments at the zero pose; with the anatomical
//! axes, the aligned angles the joints' own, negated (a closed form); the springs' generalised
//! forces against the gradient of their energy and their damping against its dissipation; the
//! plant's Jacobian with the springs against central differences; the energy of a free,
//! undamped device-and-subject system kept by the integration; tracking with the shipped
//! KAFO, fully actuated and joints only, the device left free; bad files at their places.

mod common;

use common::{Lcg, assert_tangent_is_the_jacobian, jacobian_against_differences, splice};
use gaitgen::cycle::default_cycle;
use gaitgen::device::bodies::{Kinematics, zero_pose};
use gaitgen::device::springs::interaction;
use gaitgen::device::{Aligner, Device};
use gaitgen::model::Model;
use gaitgen::track::{
    Controller, InterpretedPlant, Plant, ReferenceMotion, TrackOptions, TrackRun, Underactuated,
    default_floating_model, track,
};
use proptest::prelude::*;

const KAFO_BODIES: &str = include_str!("../data/kafo_bodies.toml");

/// A KAFO on the right leg with the anatomical axes: the lower link on the ankle's X axis, the
/// upper on the knee's, cuffed below the knee and on the thigh; no joint elements unless
/// `elements`.
fn anatomical(elements: bool, damping: f64) -> String {
    let mut text = format!(
        r#"
[[body]]
name = "lower"
parent = "right_foot"
beside = "right_shank"
joint = [0.0, 0.0, -0.4362435381964388]
axis = [1.0, 0.0, 0.0]
mass = 0.5
com = [0.01, 0.02, -0.20]
inertia = [0.0058, 0.0059, 0.0015]

[[body]]
name = "upper"
parent = "lower"
beside = "right_thigh"
joint = [0.0, 0.0, -0.4243825387708213]
axis = [1.0, 0.0, 0.0]
mass = 0.6
com = [0.0, -0.01, -0.26]
inertia = [0.006, 0.0059, 0.0029]

[[spring]]
name = "knee_cuff"
between = ["right_shank", "lower"]
point = [0.0, 0.04, -0.06]
stiffness = 1e4
damping = {damping}

[[spring]]
name = "hip_cuff"
between = ["right_thigh", "upper"]
point = [0.02, 0.05, -0.10]
stiffness = 2e4
damping = {damping}
"#
    );
    if elements {
        text.push_str(
            "\n[[joint_element]]\ndof = \"upper_angle\"\nstiffness = 50.0\ndamping = 1.0\n\
             engage_above = 0.35\n\n[[joint_element]]\ndof = \"lower_angle\"\nstiffness = \
             30.0\ndamping = 0.2\n",
        );
    }
    text
}

fn device(text: &str, model: &Model) -> Device {
    Device::parse("device.toml", text, model).unwrap_or_else(|e| panic!("{e}"))
}

fn dof(model: &Model, name: &str) -> usize {
    model
        .dof_id(name)
        .unwrap_or_else(|| panic!("no DOF {name}"))
}

/// The springs' potential energy `sum k |d|^2 / 2` at `q`, from the misalignments alone.
fn spring_energy(model: &Model, device: &Device, q: &[f64]) -> f64 {
    let zeros = vec![0.0; q.len()];
    let rows = interaction(model, &device.springs, q, &zeros).unwrap();
    rows.iter()
        .zip(&device.springs)
        .map(|(r, s)| 0.5 * s.stiffness * r[0] * r[0])
        .sum()
}

/// The misalignment vectors `d` of the springs at `q` (ground frame).
fn misalignments(model: &Model, device: &Device, q: &[f64]) -> Vec<[f64; 3]> {
    let mut kinematics = Kinematics::new(model, |x| x).unwrap();
    let zeros = vec![0.0; q.len()];
    let motion = kinematics.motion(q, &zeros);
    device
        .springs
        .iter()
        .map(|s| {
            let (d, ..) = s.state(motion);
            [d.x, d.y, d.z]
        })
        .collect()
}

#[test]
fn at_the_zero_pose_each_body_lies_in_the_frame_of_the_segment_it_runs_beside() {
    let subject = default_floating_model().unwrap();
    let device = device(&anatomical(false, 0.0), &subject);
    let model = device.apply(&subject);
    assert_eq!(model.dofs.len(), subject.dofs.len() + 2);
    assert_eq!(
        device.body_dofs(),
        vec![subject.dofs.len(), subject.dofs.len() + 1]
    );
    let pose = zero_pose(&model).unwrap();
    for (body, beside) in [("lower", "right_shank"), ("upper", "right_thigh")] {
        let (b, s) = (
            model.segment_id(body).unwrap(),
            model.segment_id(beside).unwrap(),
        );
        let dr = (pose[b].0 - pose[s].0).abs().max();
        let dp = (pose[b].1 - pose[s].1).abs().max();
        assert!(dr < 1e-14 && dp < 1e-14, "{body}: {dr:e} {dp:e}");
    }
    // The springs' points meet there.
    let zeros = vec![0.0; model.dofs.len()];
    for d in misalignments(&model, &device, &zeros) {
        assert!(d.iter().all(|x| x.abs() < 1e-14), "{d:?}");
    }
    // The bodies weigh what the file says, as bodies and embedded alike.
    let total = subject.total_mass() + 1.1;
    assert!((model.total_mass() - total).abs() < 1e-12);
    assert!((device.embedded(&subject).total_mass() - total).abs() < 1e-12);
    assert_eq!(device.embedded(&subject).dofs.len(), subject.dofs.len());
}

#[test]
fn with_the_anatomical_axes_the_aligned_angles_are_the_joints_own_negated() {
    // The lower link hangs from the foot on the ankle's X axis, the upper from it on the
    // knee's: with the foot not turned about the shank (ankle_z = 0) the links follow the
    // shank and the thigh exactly at the angles -ankle_x and -knee_x, where the springs are
    // slack; the alignment must find them from 0 whatever the rest of the pose.
    let subject = default_floating_model().unwrap();
    let device = device(&anatomical(false, 0.0), &subject);
    let model = device.apply(&subject);
    let n = model.dofs.len();
    let (ax, az, knee) = (
        dof(&model, "right_ankle_x"),
        dof(&model, "right_ankle_z"),
        dof(&model, "right_knee_x"),
    );
    let [lower, upper] = [n - 2, n - 1];
    let mut aligner = Aligner::new(&model, &device.springs, device.body_dofs()).unwrap();
    let mut rng = Lcg(11);
    for _ in 0..40 {
        let mut q: Vec<f64> = (0..n).map(|_| 0.5 * rng.next()).collect();
        q[az] = 0.0;
        q[knee] = -0.6 + 0.6 * rng.next();
        q[lower] = 0.0;
        q[upper] = 0.0;
        aligner.align(&mut q);
        assert!((q[lower] + q[ax]).abs() < 1e-10, "{} {}", q[lower], q[ax]);
        assert!(
            (q[upper] + q[knee]).abs() < 1e-10,
            "{} {}",
            q[upper],
            q[knee]
        );
        for d in misalignments(&model, &device, &q) {
            assert!(d.iter().all(|x| x.abs() < 1e-10), "{d:?}");
        }
    }
}

#[test]
fn the_springs_generalised_forces_are_minus_the_gradient_of_their_energy() {
    // At rest (qd = 0) the springs' generalised forces (their wrenches carried through the
    // recursion) against central differences of sum k |d|^2 / 2 (from the misalignments
    // alone), at misaligned poses.
    let subject = default_floating_model().unwrap();
    let device = device(&anatomical(false, 0.0), &subject);
    let model = device.apply(&subject);
    let n = model.dofs.len();
    let mut plant = InterpretedPlant::new(&model)
        .unwrap()
        .with_springs(device.springs.clone())
        .unwrap();
    let mut rng = Lcg(5);
    let zeros = vec![0.0; n];
    let mut worst = 0.0f64;
    let mut largest = 0.0f64;
    for _ in 0..5 {
        let q: Vec<f64> = (0..n).map(|_| 0.4 * rng.next()).collect();
        let mut forces = vec![0.0; n];
        plant.passive(&q, &zeros, &mut forces);
        // (1e-6 leaves the rounding of the energies above 1e-6.)
        let h = 1e-5;
        for &j in plant.moved() {
            let (mut up, mut down) = (q.clone(), q.clone());
            up[j] += h;
            down[j] -= h;
            let numeric = -(spring_energy(&model, &device, &up)
                - spring_energy(&model, &device, &down))
                / (2.0 * h);
            worst = worst.max((forces[j] - numeric).abs() / (1.0 + numeric.abs()));
            largest = largest.max(numeric.abs());
        }
    }
    assert!(largest > 10.0, "the poses load the springs: {largest}");
    assert!(worst < 1e-6, "against the energy's gradient: {worst:e}");
}

#[test]
fn the_springs_damping_dissipates_c_times_the_misalignment_rate_squared() {
    // The damping's share of the generalised forces, dotted with qd, is the power it takes:
    // -sum c |d'|^2, d' from central differences of the misalignments along qd.
    let subject = default_floating_model().unwrap();
    let device = device(&anatomical(false, 80.0), &subject);
    let model = device.apply(&subject);
    let n = model.dofs.len();
    let mut plant = InterpretedPlant::new(&model)
        .unwrap()
        .with_springs(device.springs.clone())
        .unwrap();
    let mut rng = Lcg(7);
    let zeros = vec![0.0; n];
    for _ in 0..5 {
        let q: Vec<f64> = (0..n).map(|_| 0.4 * rng.next()).collect();
        let qd: Vec<f64> = (0..n).map(|_| rng.next()).collect();
        let (mut moving, mut still) = (vec![0.0; n], vec![0.0; n]);
        plant.passive(&q, &qd, &mut moving);
        plant.passive(&q, &zeros, &mut still);
        let power: f64 = (0..n).map(|i| (moving[i] - still[i]) * qd[i]).sum();
        let h = 1e-6;
        let at = |s: f64| -> Vec<f64> { (0..n).map(|i| q[i] + s * qd[i]).collect() };
        let (up, down) = (
            misalignments(&model, &device, &at(h)),
            misalignments(&model, &device, &at(-h)),
        );
        let expected: f64 = -device
            .springs
            .iter()
            .enumerate()
            .map(|(k, s)| {
                let rate: f64 = (0..3)
                    .map(|i| ((up[k][i] - down[k][i]) / (2.0 * h)).powi(2))
                    .sum();
                s.damping * rate
            })
            .sum::<f64>();
        assert!(expected < -1.0, "the motion moves the springs: {expected}");
        assert!(
            (power - expected).abs() < 1e-6 * expected.abs(),
            "{power} against {expected}"
        );
    }
}

#[test]
fn the_plant_s_jacobian_includes_the_springs_exactly() {
    let subject = default_floating_model().unwrap();
    let device = device(&anatomical(true, 60.0), &subject);
    let model = device.apply(&subject);
    let n = model.dofs.len();
    let mut plant = InterpretedPlant::new(&model)
        .unwrap()
        .with_elements(device.elements.clone())
        .and_then(|p| p.with_springs(device.springs.clone()))
        .unwrap();
    let mut rng = Lcg(9);
    let q: Vec<f64> = (0..n).map(|_| 0.3 * rng.next()).collect();
    let qd: Vec<f64> = (0..n).map(|_| rng.next()).collect();
    let tau: Vec<f64> = (0..n).map(|_| 5.0 * rng.next()).collect();
    let zeros = vec![0.0; n];
    let (mut jq, mut jqd) = (vec![0.0; n * n], vec![0.0; n * n]);
    plant.forward_jacobian(&q, &qd, &tau, &[], &zeros, &zeros, &mut jq, &mut jqd);
    // The stiff cuffs make the accelerations large: 1e-6 leaves their rounding above 1e-5.
    let at = (&q[..], &qd[..], &tau[..]);
    let worst = jacobian_against_differences(&mut plant, at, (&jq, &jqd), 1e-5);
    assert!(worst < 1e-5, "against central differences: {worst:e}");
    // The tangent along a direction equals the Jacobian times it.
    let dq: Vec<f64> = (0..n).map(|_| rng.next()).collect();
    let dqd: Vec<f64> = (0..n).map(|_| rng.next()).collect();
    assert_tangent_is_the_jacobian(&mut plant, at, (&jq, &jqd), (&dq, &dqd));
}

#[test]
fn a_free_subject_and_device_without_gravity_or_damping_keep_their_energy() {
    // No gravity, no damping, no torques: kinetic energy (qd . M qd / 2, M qd the inverse
    // dynamics at qdd = qd) plus the springs' energy stays what it was; RK4 at 0.1 ms over
    // 0.1 s, the springs ringing (the cuffs' periods are a few tens of ms).
    let mut subject = default_floating_model().unwrap();
    subject.gravity = [0.0; 3];
    let device = device(&anatomical(false, 0.0), &subject);
    let model = device.apply(&subject);
    let n = model.dofs.len();
    let mut plant = InterpretedPlant::new(&model)
        .unwrap()
        .with_springs(device.springs.clone())
        .unwrap();
    let mut rng = Lcg(13);
    let mut q: Vec<f64> = (0..n).map(|_| 0.2 * rng.next()).collect();
    let mut qd: Vec<f64> = (0..n).map(|_| 0.5 * rng.next()).collect();
    q[model.rollover.dof] = 0.0;
    qd[model.rollover.dof] = 0.0;
    let zeros = vec![0.0; n];
    let energy = |plant: &mut InterpretedPlant, q: &[f64], qd: &[f64]| -> f64 {
        let mut mqd = vec![0.0; n];
        plant.inverse(q, &zeros, qd, &[], &mut mqd);
        let kinetic: f64 = 0.5 * (0..n).map(|i| qd[i] * mqd[i]).sum::<f64>();
        kinetic + spring_energy(&model, &device, q)
    };
    let e0 = energy(&mut plant, &q, &qd);
    let potential0 = spring_energy(&model, &device, &q);
    assert!(potential0 > 1.0, "the springs start loaded: {potential0} J");
    let h = 1e-4;
    let tau = vec![0.0; n];
    let f = |plant: &mut InterpretedPlant, q: &[f64], qd: &[f64]| -> Vec<f64> {
        let mut a = vec![0.0; n];
        plant.forward(q, qd, &tau, &[], &mut a);
        a
    };
    for _ in 0..1000 {
        let a1 = f(&mut plant, &q, &qd);
        let step = |x: &[f64], dx: &[f64], s: f64| -> Vec<f64> {
            x.iter().zip(dx).map(|(a, b)| a + s * b).collect()
        };
        let (q2, v2) = (step(&q, &qd, h / 2.0), step(&qd, &a1, h / 2.0));
        let a2 = f(&mut plant, &q2, &v2);
        let (q3, v3) = (step(&q, &v2, h / 2.0), step(&qd, &a2, h / 2.0));
        let a3 = f(&mut plant, &q3, &v3);
        let (q4, v4) = (step(&q, &v3, h), step(&qd, &a3, h));
        let a4 = f(&mut plant, &q4, &v4);
        for i in 0..n {
            q[i] += h / 6.0 * (qd[i] + 2.0 * v2[i] + 2.0 * v3[i] + v4[i]);
            qd[i] += h / 6.0 * (a1[i] + 2.0 * a2[i] + 2.0 * a3[i] + a4[i]);
        }
    }
    let e1 = energy(&mut plant, &q, &qd);
    let moved = (spring_energy(&model, &device, &q) - potential0).abs();
    assert!(
        moved > 0.1,
        "energy passes between the springs and the bodies: {moved} J"
    );
    assert!(
        (e1 - e0).abs() < 1e-7 * e0,
        "energy {e0} J became {e1} J ({:e})",
        (e1 - e0) / e0
    );
}

/// The shipped KAFO as bodies, the plant with its elements and springs, and the reference on
/// the model with the device embedded, the bodies aligned.
fn setup() -> (Model, Device, InterpretedPlant, ReferenceMotion) {
    let subject = default_floating_model().unwrap();
    let device = device(KAFO_BODIES, &subject);
    let model = device.apply(&subject);
    let embedded = device.embedded(&subject);
    let (_, motion) = default_cycle(&embedded).unwrap();
    let reference = ReferenceMotion::from_cycle(&embedded, &motion, 100).unwrap();
    let reference = device.reference(&model, reference).unwrap();
    let plant = InterpretedPlant::new(&model)
        .unwrap()
        .with_elements(device.elements.clone())
        .and_then(|p| p.with_springs(device.springs.clone()))
        .unwrap();
    (model, device, plant, reference)
}

fn run(
    model: &Model,
    plant: &mut InterpretedPlant,
    reference: &ReferenceMotion,
    c: Underactuated,
    duration: f64,
) -> TrackRun {
    let mut options = TrackOptions::new(reference, 1e-3);
    options.duration = duration;
    track(
        model,
        plant,
        reference,
        &Controller::Underactuated(c),
        &options,
        |_| {},
    )
    .unwrap()
}

#[test]
fn the_kafo_as_bodies_is_left_free_while_the_subject_is_tracked_fully_actuated() {
    // Computed torque control of the subject's DOFs, the base's included, the orthoses' four
    // DOFs free: the subject tracks as without a device (tests/orthosis.rs: 1e-6 m, 1e-5 rad),
    // no actuation reaches the orthoses, they stay within a few degrees of the aligned pose,
    // and the cuffs carry force.
    let (model, device, mut plant, reference) = setup();
    let free = device.body_dofs();
    let c = Underactuated::new(&model, true, &free, None, None, 1e3, [0.0; 3]).unwrap();
    assert_eq!(c.actuated().len(), model.dofs.len() - 1 - free.len());
    let r = run(&model, &mut plant, &reference, c, 0.3);
    assert!(r.failure.is_none(), "{:?}", r.failure);
    let e = r.errors;
    assert!(e.translation < 1e-6 && e.angle < 1e-5, "{e:?}");
    let n = model.dofs.len();
    for row in 0..r.times.len() {
        for &d in &free {
            assert_eq!(r.tau[row * n + d], 0.0);
            let off = (r.q[row * n + d] - r.q_ref[row * n + d]).abs();
            assert!(off < 0.1, "{} off by {off} rad", model.dofs[d].name);
        }
    }
    let forces = interaction(&model, &device.springs, &r.q, &r.qd).unwrap();
    let largest = forces.iter().map(|x| x[1]).fold(0.0f64, f64::max);
    assert!(largest > 1.0 && largest.is_finite(), "{largest} N");
}

#[test]
fn the_kafo_as_bodies_with_the_joints_actuated_tracks_under_the_reference_s_reactions() {
    // The base unactuated, the reactions of the embedded model's inverse dynamics at the feet
    // (they carry the device's weight): the reactions are those of the device following the
    // limb rigidly, not of the bodies swinging on their cuffs, and the base, which no
    // actuator holds, drifts with the difference (seed 001's Table 4: 2e-2 m and 5e-3 rad for
    // this case with contact models). Over 0.3 s it stays within 1e-3 m and 1e-3 rad, the
    // orthoses within 0.1 rad of their aligned pose.
    let (model, device, mut plant, reference) = setup();
    let c = Underactuated::new(
        &model,
        false,
        &device.body_dofs(),
        None,
        None,
        1e3,
        [0.0; 3],
    )
    .unwrap();
    assert!(!c.base_actuated());
    let r = run(&model, &mut plant, &reference, c, 0.3);
    assert!(r.failure.is_none(), "{:?}", r.failure);
    let e = r.errors;
    assert!(e.translation < 1e-3 && e.angle < 1e-3, "{e:?}");
    let n = model.dofs.len();
    for row in 0..r.times.len() {
        for d in device.body_dofs() {
            assert_eq!(r.tau[row * n + d], 0.0);
            let off = (r.q[row * n + d] - r.q_ref[row * n + d]).abs();
            assert!(off < 0.1, "{} off by {off} rad", model.dofs[d].name);
        }
    }
}

fn errors(text: &str) -> String {
    let model = default_floating_model().unwrap();
    match Device::parse("bad.toml", text, &model) {
        Ok(_) => panic!("accepted:\n{text}"),
        Err(e) => e.to_string(),
    }
}

#[test]
fn bad_bodies_and_springs_are_reported_at_their_places() {
    let text = r#"[[body]]
name = "right_shank"
parent = "right_fot"
beside = "right_shank"
joint = [0.0, 0.0, -0.4]
axis = [0.0, 0.0, 0.0]
mass = 0.5
com = [0.0, 0.0, -0.2]
inertia = [0.006, 0.006, 0.0015]

[[body]]
name = "link"
dof = "right_knee_x"
parent = "right_foot"
beside = "right_shank"
joint = [0.0, 0.0, -0.4]
axis = [1.0, 0.0, 0.0]
mass = 0.5
com = [0.0, 0.0, -0.2]
inertia = [0.006, 0.006, 0.0015]

[[spring]]
between = ["right_shank", "right_shank"]
point = [0.0, 0.0, 0.0]
stiffness = 1e4

[[spring]]
between = ["right_shank", "nowhere"]
point = [0.0, 0.0]
stiffness = -1.0
"#;
    let report = errors(text);
    for expected in [
        "error: bad.toml:2:8: a segment or an earlier body is already named `right_shank`",
        "error: bad.toml:3:10: the model has no segment `right_fot`",
        "hint: did you mean `right_foot`?",
        "error: bad.toml:6:8: `axis` [0.0, 0.0, 0.0] has no direction",
        "the body's DOF `right_knee_x` is empty or already a DOF's name",
        "error: bad.toml:23:11: a spring joins two different segments",
        "the model has no segment `nowhere`",
        "`point` must have 3 components, found 2",
        "`stiffness` = -1 is out of range",
    ] {
        assert!(
            report.contains(expected),
            "missing `{expected}` in\n{report}"
        );
    }
}

#[test]
fn a_body_s_dof_takes_joint_elements_and_a_spring_may_name_a_body() {
    // The joint elements and springs are read against the model with the bodies: a name of
    // neither is refused with the bodies' names among the hints.
    let subject = default_floating_model().unwrap();
    let d = device(&anatomical(true, 1.0), &subject);
    let model = d.apply(&subject);
    assert_eq!(d.elements.dofs(), d.body_dofs());
    assert_eq!(d.springs[1].between[1], model.segment_id("upper").unwrap());
    // What the device acts across: the loop its springs close, the ankle's and the knee's.
    let spanned: Vec<&str> = d
        .spanned_dofs(&model)
        .into_iter()
        .map(|k| model.dofs[k].name.as_str())
        .collect();
    assert_eq!(spanned, ["right_knee_x", "right_ankle_x", "right_ankle_z"]);
    let report = errors(
        &(anatomical(false, 0.0) + "\n[[joint_element]]\ndof = \"uper_angle\"\nstiffness = 1.0\n"),
    );
    assert!(report.contains("did you mean `upper_angle`?"), "{report}");
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(200))]

    /// Whatever is cut out of the shipped file or put into it, reading it and applying what
    /// it reads does not panic.
    #[test]
    fn no_text_makes_the_reader_panic(cut in 0usize..4400, len in 0usize..40, insert in ".{0,12}") {
        let model = default_floating_model().unwrap();
        let text = splice(KAFO_BODIES, cut, len, &insert);
        if let Ok(device) = Device::parse("fuzz.toml", &text, &model) {
            let with = device.apply(&model);
            let _ = device.spanned_dofs(&with);
            let _ = device.embedded(&model);
        }
    }
}
