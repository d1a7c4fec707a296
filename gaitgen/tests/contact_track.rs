//! Contact models in the tracking loop (seed 001, section 6.3): the feet's reactions from the
//! contact models at the state, their exact Jacobian, the sole's fit to the reference's
//! inverse-dynamics reactions, and short runs of the seed's output strategies on the planar
//! model.

use std::path::PathBuf;
use std::sync::OnceLock;

use gaitgen::contact::{BodyState, Ground, PlanarFoot, PlanarFootParams, total_reaction_errors};
use gaitgen::track::contact::{
    default_spheres, fit_soles, foot_frames, reaction_frames, seed_sole_fit,
};
use gaitgen::track::{
    ContactLoads, Controller, Failure, FootContact, InterpretedPlant, Plant, Reactions,
    ReferenceMotion, TrackOptions, TrackRun, Underactuated, track,
};
use nalgebra::Vector3;

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("..")
}

fn load(model: &str, trial: &str) -> (gaitgen::Model, ReferenceMotion) {
    let model = gaitgen::load_spec_file(root().join("gaitgen/data").join(model)).unwrap();
    let trial = root().join("gaitgen/tests/fixtures").join(trial);
    let reference = ReferenceMotion::from_trial(&model, &trial, Some(6.0)).unwrap();
    (model, reference)
}

fn planar() -> &'static (gaitgen::Model, ReferenceMotion) {
    static CELL: OnceLock<(gaitgen::Model, ReferenceMotion)> = OnceLock::new();
    CELL.get_or_init(|| load("seed_planar.toml", "seed_planar/walk.mot"))
}

/// The sole the command line's fit gives for the planar trial (the default `--fit-swarm
/// 40,200`, seeded), pinned so that the runs below need no fit.
const SOLE: [f64; 10] = [
    0.0, 0.0, -0.0979, -0.0020, 0.0, -0.1089, 0.0, 0.0, -0.0311, 0.0,
];

fn sole() -> PlanarFoot {
    PlanarFoot::new(&SOLE, -0.06, 0.2, PlanarFootParams::seed()).unwrap()
}

fn contact_plant(model: &gaitgen::Model, foot: FootContact) -> InterpretedPlant {
    let contact = ContactLoads::new(model, vec![foot.clone(), foot]);
    InterpretedPlant::new(model)
        .unwrap()
        .with_contact(contact)
        .unwrap()
}

/// A state near the reference's sample `k`, the base lowered by `sink` (m) so that the feet
/// press into the ground, with some velocity off the reference's.
fn state(reference: &ReferenceMotion, k: usize, sink: f64, base_y: usize) -> (Vec<f64>, Vec<f64>) {
    let [q, qd, _] = reference.sample(k);
    let (mut q, mut qd) = (q.to_vec(), qd.to_vec());
    q[base_y] -= sink;
    for (i, v) in qd.iter_mut().enumerate() {
        *v += 0.05 * ((i as f64) * 0.7).sin();
    }
    (q, qd)
}

fn dof(model: &gaitgen::Model, name: &str) -> usize {
    model.dofs.iter().position(|d| d.name == name).unwrap()
}

/// `qdd(q, qd)` under the contact models' loads at `(q, qd)`.
fn accelerations(plant: &mut InterpretedPlant, q: &[f64], qd: &[f64], tau: &[f64]) -> Vec<f64> {
    let mut loads = vec![[0.0; 9]; plant.loads()];
    plant.contact_loads(q, qd, &mut loads);
    let mut qdd = vec![0.0; q.len()];
    plant.forward(q, qd, tau, &loads, &mut qdd);
    qdd
}

/// The exact Jacobian of the contact plant (duals through the kinematics, the contact model
/// and the recursion) against central differences, at states with both contact models in
/// contact: the volumetric planar foot and the spheres. The Jacobian with the contact loads
/// held is far from the differences: the contact's own derivative is what makes them agree.
#[test]
fn the_contact_plant_jacobian_is_the_derivative() {
    let (model, reference) = planar();
    let n = model.dofs.len();
    let ty = dof(model, "hip_ty");
    for (foot, sink) in [
        (FootContact::Planar(sole()), 0.02),
        (FootContact::Spheres(default_spheres().unwrap()), 0.06),
    ] {
        let mut plant = contact_plant(model, foot);
        let (q, qd) = state(reference, 40, sink, ty);
        let mut loads = vec![[0.0; 9]; 2];
        plant.contact_loads(&q, &qd, &mut loads);
        let vertical = loads.iter().map(|l| l[1]).sum::<f64>();
        assert!(vertical > 200.0, "the feet carry load: {vertical} N");
        let tau: Vec<f64> = (0..n).map(|i| 3.0 * ((i as f64) * 1.3).cos()).collect();
        let (zeros, mut jq, mut jqd) = (vec![0.0; n], vec![0.0; n * n], vec![0.0; n * n]);
        plant.contact_jacobian(&q, &qd, &tau, &zeros, &zeros, &mut jq, &mut jqd);
        let (mut hq, mut hqd) = (vec![0.0; n * n], vec![0.0; n * n]);
        plant.forward_jacobian(&q, &qd, &tau, &loads, &zeros, &zeros, &mut hq, &mut hqd);
        let moved = plant.moved().to_vec();
        let h = 1e-7;
        let (mut worst, mut held_worst, mut scale) = (0.0f64, 0.0f64, 0.0f64);
        for (wrt, jac, held) in [(0, &jq, &hq), (1, &jqd, &hqd)] {
            for &j in &moved {
                let (mut qp, mut qdp) = (q.clone(), qd.clone());
                let (mut qm, mut qdm) = (q.clone(), qd.clone());
                if wrt == 0 {
                    qp[j] += h;
                    qm[j] -= h;
                } else {
                    qdp[j] += h;
                    qdm[j] -= h;
                }
                let fp = accelerations(&mut plant, &qp, &qdp, &tau);
                let fm = accelerations(&mut plant, &qm, &qdm, &tau);
                for &i in &moved {
                    let d = (fp[i] - fm[i]) / (2.0 * h);
                    scale = scale.max(d.abs());
                    worst = worst.max((jac[i * n + j] - d).abs());
                    held_worst = held_worst.max((held[i * n + j] - d).abs());
                }
            }
        }
        assert!(
            worst < 1e-5 * scale.max(1.0),
            "the Jacobian is off the differences by {worst} (scale {scale})"
        );
        assert!(
            held_worst > 1e-2 * scale,
            "the held loads' Jacobian should miss the contact's derivative: {held_worst}"
        );
    }
}

/// The contact models evaluated in the loop (any scalar, OpenSim's frame turned into
/// gaitgen's) give the contact module's own forces and points.
#[test]
fn the_loop_s_contact_loads_are_the_contact_module_s() {
    let (model, reference) = planar();
    let ty = dof(model, "hip_ty");
    let spheres = default_spheres().unwrap();
    for (foot, sink) in [
        (FootContact::Planar(sole()), 0.02),
        (FootContact::Spheres(spheres.clone()), 0.06),
    ] {
        let mut plant = contact_plant(model, foot.clone());
        let (q, qd) = state(reference, 40, sink, ty);
        let mut loads = vec![[0.0; 9]; 2];
        plant.contact_loads(&q, &qd, &mut loads);
        let motions = plant.loaded_motions(&q, &qd);
        let contact = plant.contact().unwrap().clone();
        let mut touching = 0;
        for (m, load) in motions.iter().zip(&loads) {
            let body: BodyState = contact.body_state(m);
            // The model's frame is OpenSim's: gaitgen's X, Y, Z are its Z, X, Y.
            let ours = |v: [f64; 3]| Vector3::new(v[2], v[0], v[1]);
            let force = ours([load[0], load[1], load[2]]);
            let moment =
                ours([load[3], load[4], load[5]]).cross(&force) + ours([load[6], load[7], load[8]]);
            let (f, mo) = match &foot {
                FootContact::Planar(p) => {
                    let c = p.contact(&body, &Ground::default());
                    (c.force, c.point.cross(&c.force))
                }
                FootContact::Spheres(s) => {
                    s.iter()
                        .fold((Vector3::zeros(), Vector3::zeros()), |acc, s| {
                            let c = s.contact(&body, &Ground::default());
                            (acc.0 + c.force, acc.1 + c.point.cross(&c.force))
                        })
                }
            };
            if f.norm() > 1.0 {
                touching += 1;
            }
            assert!(
                (force - f).norm() < 1e-9 * (1.0 + f.norm()),
                "{force} against {f}"
            );
            assert!(
                (moment - mo).norm() < 1e-9 * (1.0 + mo.norm()),
                "{moment} against {mo}"
            );
        }
        assert!(touching > 0, "a foot is in contact");
    }
}

/// The pre-process: frames from the reference's inverse dynamics, the whole reaction carrying
/// the weight on average; the seeded fit gives the same sole twice, within its search range,
/// and a better match than a sole that does not reach the ground.
#[test]
fn the_sole_fit_is_deterministic_and_beats_no_contact() {
    let (model, reference) = planar();
    let mut plant = InterpretedPlant::new(model).unwrap();
    let c = Underactuated::joints(model, None, None, 1e3, [0.0; 3]).unwrap();
    let probe = ContactLoads::new(model, Vec::new());
    let frames = reaction_frames(&mut plant, &probe, c.base(), reference, 20).unwrap();
    assert_eq!(frames.len(), reference.samples().div_ceil(20));
    let mean = frames.iter().map(|f| f.reaction.force.z).sum::<f64>() / frames.len() as f64;
    let weight = 84.0 * 9.81;
    assert!(
        (mean - weight).abs() < 0.1 * weight,
        "mean vertical reaction {mean} N"
    );
    let quick = seed_sole_fit(6, 3);
    let (a, b) = (fit_soles(&frames, &quick), fit_soles(&frames, &quick));
    assert_eq!(a.unwrap().heights, b.unwrap().heights);
    let fit = seed_sole_fit(20, 25);
    let a = fit_soles(&frames, &fit).unwrap();
    assert!(
        a.heights
            .iter()
            .all(|h| (fit.lowest..=fit.highest).contains(h))
    );
    // A sole at the ankle's height never reaches the ground: no reactions at all.
    let none = PlanarFoot::new(&[0.0; 10], -0.06, 0.2, PlanarFootParams::seed()).unwrap();
    let e = total_reaction_errors(&none, &frames, &Ground::default());
    let w = fit.swarm.moment_weight;
    let cost = e.normal.powi(2) + e.tangential.powi(2) + (w * e.moment).powi(2);
    assert!(a.cost < cost, "{} against {cost}", a.cost);
}

/// A reference with each foot's reaction (the default cycle's stance phases) gives each foot
/// its own frames; at every sample the feet's reactions add up to the whole reaction found
/// from the base's generalised forces (an independent route). A trial without reactions gives
/// none.
#[test]
fn each_foot_s_frames_carry_its_share_of_the_whole_reaction() {
    let model = gaitgen::track::default_floating_model().unwrap();
    let (_, motion) = gaitgen::cycle::default_cycle(&model).unwrap();
    let reference = ReferenceMotion::from_cycle(&model, &motion, 100).unwrap();
    let mut plant = InterpretedPlant::new(&model).unwrap();
    let c = Underactuated::joints(&model, None, None, 1e3, [0.0; 3]).unwrap();
    let probe = ContactLoads::new(&model, Vec::new());
    let feet = foot_frames(&mut plant, &probe, &reference, 3).expect("the cycle's reactions");
    let whole = reaction_frames(&mut plant, &probe, c.base(), &reference, 3).unwrap();
    assert_eq!(feet.len(), 2);
    let weight = model.total_mass() * 9.81;
    let mut loaded = [0usize; 2];
    for (k, w) in whole.iter().enumerate() {
        let (mut force, mut moment) = (Vector3::zeros(), Vector3::zeros());
        for (f, frames) in feet.iter().enumerate() {
            let r = &frames[k].reaction;
            force += r.force;
            moment += r.moment;
            if r.force.z > 20.0 {
                loaded[f] += 1;
            }
            // The state is the foot's, as the whole reaction's frames have it.
            assert_eq!(frames[k].state, w.states[f]);
        }
        let err = (force - w.reaction.force).norm() / weight;
        let err_m = (moment - w.reaction.moment).norm() / weight;
        assert!(err < 1e-6 && err_m < 1e-6, "sample {k}: {err:e} {err_m:e}");
    }
    // Both feet are loaded for some of the cycle, neither all of it.
    for n in loaded {
        assert!(n > 0 && n < whole.len(), "{loaded:?} of {}", whole.len());
    }
    let (model, trial) = planar();
    let mut plant = InterpretedPlant::new(model).unwrap();
    let probe = ContactLoads::new(model, Vec::new());
    assert!(foot_frames(&mut plant, &probe, trial, 3).is_none());
}

fn strategy(outputs: Option<&[String]>, reactions: bool, step: f64, duration: f64) -> TrackRun {
    let (model, reference) = planar();
    let mut plant = contact_plant(model, FootContact::Planar(sole()));
    let mut c = Underactuated::joints(model, outputs, None, 1e3, [0.0; 3])
        .unwrap()
        .with_reactions(Reactions::Contact);
    if reactions {
        c = c.with_reaction_outputs(2, [1e-3, 1e-2, 1e-2], 1e3).unwrap();
    }
    let mut options = TrackOptions::new(reference, step);
    options.duration = duration;
    track(
        model,
        &mut plant,
        reference,
        &Controller::Underactuated(c),
        &options,
        |_| {},
    )
    .unwrap()
}

/// Seed 6.3.1 case 1 (the joints' angles, the square solve) and case 2 (every coordinate,
/// weighted least squares) with the contact in the loop, over the first 60 ms: both
/// complete, the angles held to the reference within 2e-3 rad, the free base drifting a few
/// mm. Case 3 (every coordinate and each foot's three reaction components, the seed's
/// weights and K_P) trades the motion for the reactions, as the seed's: it fails (the
/// implicit step diverges) within 0.1 s, whatever the step: a finding asserted as such.
#[test]
fn cases_1_and_2_track_the_start_and_case_3_falls() {
    let (model, _) = planar();
    let all: Vec<String> = model
        .dofs
        .iter()
        .enumerate()
        .filter(|(d, _)| *d != model.rollover.dof)
        .map(|(_, d)| d.name.clone())
        .collect();
    for (case, outputs) in [(1, None), (2, Some(&all[..]))] {
        let run = strategy(outputs, false, 1e-3, 0.06);
        assert!(run.failure.is_none(), "case {case}: {:?}", run.failure);
        let e = run.errors;
        assert!(e.translation < 5e-3, "case {case}: {e:?}");
        assert!(e.angle < 2e-3, "case {case}: {e:?}");
        assert!(
            e.force > 1.0,
            "case {case}: the contact's reactions differ from the reference's: {e:?}"
        );
    }
    // The fall does not depend on the step (0.086 s at 1 and 2 ms, 0.084 s at 4 ms): 4 ms here.
    let run = strategy(Some(&all[..]), true, 4e-3, 0.1);
    match run.failure {
        Some(Failure::Diverged { time }) => {
            assert!((0.05..0.1).contains(&time), "case 3 failed at {time} s")
        }
        other => panic!("case 3 should fall within 0.1 s: {other:?}"),
    }
}

/// The reaction outputs' rates: the contact models' reaction components differentiated along
/// a direction by duals, against central differences.
#[test]
fn the_reaction_components_tangents_are_the_derivatives() {
    let (model, reference) = planar();
    let ty = dof(model, "hip_ty");
    let n = model.dofs.len();
    let mut plant = contact_plant(model, FootContact::Planar(sole()));
    let (q, qd) = state(reference, 40, 0.02, ty);
    let dq: Vec<f64> = (0..n).map(|i| 0.3 * ((i as f64) * 0.9).sin()).collect();
    let dqd: Vec<f64> = (0..n).map(|i| 0.5 * ((i as f64) * 0.4).cos()).collect();
    let (mut values, mut tangents) = (vec![[0.0; 3]; 2], vec![[0.0; 3]; 2]);
    plant.contact_reactions(&q, &qd, &dq, &dqd, &mut values, &mut tangents);
    assert!(
        values.iter().any(|v| v[0] > 100.0),
        "a foot carries load: {values:?}"
    );
    let h = 1e-7;
    let at = |plant: &mut InterpretedPlant, s: f64| {
        let qs: Vec<f64> = q.iter().zip(&dq).map(|(a, b)| a + s * b).collect();
        let qds: Vec<f64> = qd.iter().zip(&dqd).map(|(a, b)| a + s * b).collect();
        let (mut v, mut t) = (vec![[0.0; 3]; 2], vec![[0.0; 3]; 2]);
        plant.contact_reactions(&qs, &qds, &dq, &dqd, &mut v, &mut t);
        v
    };
    let (p, m) = (at(&mut plant, h), at(&mut plant, -h));
    for f in 0..2 {
        for c in 0..3 {
            let d = (p[f][c] - m[f][c]) / (2.0 * h);
            let t = tangents[f][c];
            assert!(
                (t - d).abs() < 1e-5 * (1.0 + d.abs()),
                "foot {f} component {c}: {t} against {d}"
            );
        }
    }
}
