//! Double stance with `cop = "contact_points"`: each foot's centre of pressure at its own
//! contact point (its rocker's centre on the ground) plus the common offset, against the
//! default rule's total, on the default skeleton; and the recorded expression graph (what the
//! generated code prints) against the reference.

mod common;

use common::*;
use gaitgen::Model;
use gaitgen::dynamics::{Input, Reference};
use gaitgen::emit::record::{InputRef, record_phase};
use gaitgen::expr::eval::evaluate;
use gaitgen::model::{AnkleProfile, CopRule};
use gaitgen::spec::PhaseKind;
use nalgebra::Vector3;

fn skeleton() -> String {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/generated-model/skeleton.toml");
    std::fs::read_to_string(path).unwrap()
}

/// The default skeleton with both double-stance phases on contact points.
fn contact_points() -> Model {
    let text = skeleton()
        .replace(
            "heel_strike = \"right_foot\"\n",
            "heel_strike = \"right_foot\"\ncop = \"contact_points\"\n",
        )
        .replace(
            "heel_strike = \"left_foot\"\n",
            "heel_strike = \"left_foot\"\ncop = \"contact_points\"\n",
        );
    let model = gaitgen::load_spec("contact_points", &text).unwrap_or_else(|e| panic!("{e}"));
    let rules: Vec<CopRule> = model.phases.iter().map(|p| p.cop).collect();
    assert_eq!(
        rules
            .iter()
            .filter(|&&r| r == CopRule::ContactPoints)
            .count(),
        2
    );
    model
}

/// A foot's contact point from the kinematics: its rocker's centre, dropped to z = 0.
fn contact(model: &Model, ws: &gaitgen::dynamics::Workspace<f64>, foot: usize) -> Vector3<f64> {
    let AnkleProfile::Rocker { centre, .. } = &model.rollover.feet[foot].profile else {
        panic!("the default feet are rockers");
    };
    let m = &ws.motion[model.rollover.feet[foot].segment];
    let c = m.position + m.rotation * Vector3::from(centre.map(|v| v.nominal(model)));
    Vector3::new(c.x, c.y, 0.0)
}

#[test]
fn each_foot_stands_on_its_own_contact_point_and_the_shares_add_up_to_the_total() {
    let model = contact_points();
    let total_rule = gaitgen::load_spec("default", &skeleton()).unwrap();
    let mut r = Reference::new(&model);
    let mut t = Reference::new(&total_rule);
    let mut rng = Rng::new(11);
    let mut checked = 0;
    for (p, phase) in model.phases.iter().enumerate() {
        if phase.kind != PhaseKind::DoubleStance {
            continue;
        }
        for _ in 0..200 {
            let (q, qd, qdd) = random_state(&model, &mut rng);
            let sta = rng.uniform(0.0, 1.0);
            let out = solve(&mut r, p, &q, &qd, &qdd, sta);
            let base = solve(&mut t, p, &q, &qd, &qdd, sta);
            let ws = r.workspace();
            // The same total and the same forces per foot as the default rule.
            let sum = |o: &gaitgen::dynamics::Output<f64>| {
                o.ground
                    .iter()
                    .fold((Vector3::zeros(), Vector3::zeros()), |(f, m), g| {
                        (f + g.force, m + g.moment)
                    })
            };
            let ((f, m), (f0, m0)) = (sum(&out), sum(&base));
            let scale = f0.norm().max(m0.norm()).max(1.0);
            assert!((f - f0).norm() < 1e-11 * scale && (m - m0).norm() < 1e-11 * scale);
            for (g, g0) in out.ground.iter().zip(&base.ground) {
                assert!((g.force - g0.force).norm() < 1e-11 * scale);
            }
            // Each centre of pressure: the foot's contact point plus the offset of the total's
            // centre of pressure (the default rule's, common to both feet) from the shares'
            // mean contact point.
            let feet: Vec<usize> = phase
                .supports
                .iter()
                .map(|&s| model.rollover.foot_index(s).unwrap())
                .collect();
            let share = |s: usize| {
                if Some(s) == phase.heel_strike {
                    sta
                } else {
                    1.0 - sta
                }
            };
            let total_cop = base.ground[feet[0]].cop;
            if base.ground[feet[0]].force.z.abs() < 1e-3
                || base.ground[feet[1]].force.z.abs() < 1e-3
            {
                continue; // a foot with (almost) no share has no centre of pressure
            }
            let mean = phase
                .supports
                .iter()
                .zip(&feet)
                .map(|(&s, &k)| contact(&model, ws, k) * share(s))
                .sum::<Vector3<f64>>();
            for &k in &feet {
                let expected =
                    contact(&model, ws, k) + Vector3::new(total_cop[0], total_cop[1], 0.0) - mean;
                let cop = out.ground[k].cop;
                let err = (cop[0] - expected.x).hypot(cop[1] - expected.y);
                assert!(
                    err < 1e-9,
                    "{}: COP {cop:?} vs {expected}: {err:e}",
                    phase.name
                );
            }
            // The free moments add up to the total's.
            let free: f64 = out.ground.iter().map(|g| g.free_moment).sum();
            let free0: f64 = base.ground.iter().map(|g| g.free_moment).sum();
            assert!((free - free0).abs() < 1e-9 * scale, "{free} vs {free0}");
            checked += 1;
        }
    }
    assert!(checked > 300, "{checked} states checked");
}

#[test]
fn at_sta_0_and_1_contact_points_change_nothing() {
    let model = contact_points();
    let total_rule = gaitgen::load_spec("default", &skeleton()).unwrap();
    let mut r = Reference::new(&model);
    let mut t = Reference::new(&total_rule);
    let mut rng = Rng::new(12);
    for (p, phase) in model.phases.iter().enumerate() {
        if phase.kind != PhaseKind::DoubleStance {
            continue;
        }
        for sta in [0.0, 1.0] {
            let (q, qd, qdd) = random_state(&model, &mut rng);
            let out = solve(&mut r, p, &q, &qd, &qdd, sta);
            let base = solve(&mut t, p, &q, &qd, &qdd, sta);
            let e = max_diff(&out.tau, &base.tau);
            assert!(e < 1e-9, "{} at STA {sta}: {e:e}", phase.name);
        }
    }
}

#[test]
fn the_recorded_graph_equals_the_reference() {
    let model = contact_points();
    let n = model.dofs.len();
    let mut r = Reference::new(&model);
    let mut rng = Rng::new(13);
    for (p, phase) in model.phases.iter().enumerate() {
        if phase.kind != PhaseKind::DoubleStance {
            continue;
        }
        let pg = record_phase(&model, p).unwrap();
        let outputs: Vec<_> = pg.outputs.all().collect();
        for _ in 0..20 {
            let (q, qd, qdd) = random_state(&model, &mut rng);
            let sta = rng.uniform(0.0, 1.0);
            let mut inputs = vec![0.0; 3 * n + 1];
            for d in 0..n {
                inputs[InputRef::Q(d).number(&model) as usize] = q[d];
                inputs[InputRef::Qd(d).number(&model) as usize] = qd[d];
                inputs[InputRef::Qdd(d).number(&model) as usize] = qdd[d];
            }
            inputs[InputRef::Sta.number(&model) as usize] = sta;
            let values = evaluate(&pg.graph, &inputs);
            let recorded: Vec<f64> = outputs.iter().map(|id| values[id.index()]).collect();
            let out = Input {
                q: &q,
                qd: &qd,
                qdd: &qdd,
                sta,
                external: None,
            };
            let reference = r.solve(p, &out).unwrap();
            let mut expected = Vec::new();
            gaitgen::dynamics::columns::output_values(&model, reference, &mut expected);
            let e = worst_error(&recorded, &expected);
            assert!(e < 1e-12, "{}: {e:e}", phase.name);
        }
    }
}

/// Pearson r of the default cycle's sagittal moments with the normative means (as the main job
/// computes it), under both rules. Single stance is the same under both; the figures of double
/// stance's rule are printed (`-- --nocapture`) and pinned to two decimals.
#[test]
fn the_default_cycles_pearson_r_under_both_rules() {
    use gaitgen::cycle::{Evaluator, default_cycle};
    use gaitgen::table::output_columns;
    use gaitgen_suite::normative::{SAGITTAL_MOMENTS, at_percents, curve, pearson};
    const SAMPLES: usize = 100;
    let rs = |model: &Model| -> (Vec<f64>, Vec<Vec<f64>>) {
        let (_, motion) = default_cycle(model).unwrap();
        let mut ev = Evaluator::new(model, SAMPLES, 5);
        let mut r = Reference::new(model);
        ev.run(&motion, &mut r);
        let cols = output_columns(model);
        let mut out = (Vec::new(), Vec::new());
        for (joint, variable, sign, _) in SAGITTAL_MOMENTS {
            let c = cols
                .iter()
                .position(|c| *c == format!("moment.{joint}.x"))
                .unwrap();
            let ours: Vec<f64> = (0..SAMPLES)
                .map(|i| sign * ev.sample_loads(i)[c] / model.total_mass())
                .collect();
            let norm = curve(variable, "X", 1e-3).unwrap();
            let at = at_percents(&ours, &norm.percent[..50]);
            out.0.push(pearson(&at, &norm.mean[..50]));
            out.1.push(ours);
        }
        out
    };
    let total_rule = gaitgen::load_spec("default", &skeleton()).unwrap();
    let (r_total, m_total) = rs(&total_rule);
    let (r_contact, m_contact) = rs(&contact_points());
    println!("Pearson r (hip, knee, ankle): total {r_total:.3?}, contact points {r_contact:.3?}");
    // The rules differ in double stance only: there some moments differ, elsewhere every one
    // agrees.
    let (_, motion) = default_cycle(&total_rule).unwrap();
    let mut differ = 0;
    for i in 0..SAMPLES {
        let t = i as f64 / SAMPLES as f64 * motion.period;
        let single = motion.phase_at(t).0.kind() == PhaseKind::SingleStance;
        for (a, b) in m_total.iter().zip(&m_contact) {
            if single {
                assert!(
                    (a[i] - b[i]).abs() < 1e-12,
                    "sample {i}: {} vs {}",
                    a[i],
                    b[i]
                );
            } else if (a[i] - b[i]).abs() > 1e-6 {
                differ += 1;
            }
        }
    }
    assert!(differ > 20, "{differ} double-stance values differ");
    let pinned = |r: &[f64], expected: [f64; 3]| {
        for (a, b) in r.iter().zip(expected) {
            assert!((a - b).abs() < 0.005, "{r:.3?} against {expected:?}");
        }
    };
    pinned(&r_total, [0.80, 0.53, 0.93]);
    pinned(&r_contact, [0.90, 0.60, 0.93]);
}
