//! Writes the synthetic measured trial of `gaitgen/tests/fixtures/default_cycle/`
//! (`cargo run -p gaitgen --example measured_fixtures`; deterministic, so the committed files
//! are what this writes): the default walking cycle's joint angles on the default skeleton
//! and its floating pelvis, 200 Hz from 0.1 s before right
//! heel strike to 1.2 s after it (261 frames).
//!
//! * The base: the pelvis moves forward at the cycle's speed (1.2 m per 1.1 s) and bobs 2 cm
//!   twice a cycle around 0.95 m, upright (its rotations 0): a smooth motion with exact
//!   derivatives, unlike the stance-rooted pelvis, whose root changes at every heel strike.
//! * The ground reactions: the total external wrench this motion needs (the floating phase's
//!   base forces without loads, inverted through six unit loads as [`total_wrench`] does),
//!   shared between the feet as the default cycle's phases say (single stance: all to
//!   the stance foot; double stance: the heel-strike foot takes STA), each share at the
//!   total's centre of pressure on z = 0, with its share of the free moment.
//! * `coordinates.mot` (gaitgen's frame, radians: `--frame gaitgen`), `grf.mot` (sets `r_`,
//!   `l_` in OpenSim's column names, gaitgen's frame) and `expected.sto`: the joint DOFs'
//!   generalised forces of the floating phase with these loads and the exact derivatives, which
//!   `gaitgen id` must reproduce from the files alone (`gaitgen/tests/cli_id_fixtures.rs`).

use std::path::Path;

use gaitgen::anthropometry::{Sex, default_skeleton_toml};
use gaitgen::cycle::{CyclePhase, default_cycle};
use gaitgen::dynamics::{Input, Reference, Wrench};
use gaitgen::nalgebra::{Matrix6, Vector3, Vector6};
use gaitgen_lab::storage::Storage;

/// The total external wrench `W*` with `r(W*) = 0`, from the base's residuals without loads
/// `r0` and with each unit wrench `r_unit[k]` (force along X, Y, Z, then moment about X, Y,
/// Z): the residuals are affine in a load, `r(W) = r0 - B W`.
fn total_wrench(r0: [f64; 6], r_unit: [[f64; 6]; 6]) -> Option<Wrench<f64>> {
    let b = Matrix6::from_fn(|i, k| r0[i] - r_unit[k][i]);
    let w = b.lu().solve(&Vector6::from_column_slice(&r0))?;
    w.iter().all(|x| x.is_finite()).then(|| Wrench {
        force: Vector3::new(w[0], w[1], w[2]),
        moment: Vector3::new(w[3], w[4], w[5]),
    })
}

const RATE: f64 = 200.0;
const START: f64 = -0.1;
const END: f64 = 1.2;

fn main() {
    let skeleton = default_skeleton_toml(Sex::Male, 75.0, 1.75).expect("the default skeleton");
    let plain = gaitgen::load_spec("default", &skeleton).expect("the default model");
    let model = plain.clone();
    let (cycle, motion) = default_cycle(&plain).expect("the default cycle");
    let period = cycle.period;
    let base = model.floating.clone().expect("a floating base");
    let phase = model.phase_id("floating").expect("the floating phase");
    let feet = ["right_foot", "left_foot"].map(|f| model.segment_id(f).expect("a foot"));
    let n = model.dofs.len();
    let speed = 1.2 / period;
    let w = 2.0 * std::f64::consts::TAU / period;
    let mut r = Reference::new(&model);
    let frames = ((END - START) * RATE).round() as usize + 1;
    let mut time = Vec::new();
    let mut q_rows = Vec::new();
    let mut grf_rows = Vec::new();
    let mut tau_rows = Vec::new();
    let (mut pq, mut pqd, mut pqdd) = (
        vec![0.0; plain.dofs.len()],
        vec![0.0; plain.dofs.len()],
        vec![0.0; plain.dofs.len()],
    );
    for i in 0..frames {
        let t = START + i as f64 / RATE;
        let tc = t.rem_euclid(period);
        let (part, _, sta) = motion.phase_at(tc);
        motion.state_in(part, tc, &mut pq, &mut pqd, &mut pqdd);
        let (mut q, mut qd, mut qdd) = (vec![0.0; n], vec![0.0; n], vec![0.0; n]);
        for (d, dof) in model.dofs.iter().enumerate() {
            if let Some(p) = plain.dof_id(&dof.name)
                && p != plain.rollover.dof
            {
                (q[d], qd[d], qdd[d]) = (pq[p], pqd[p], pqdd[p]);
            }
        }
        let t0 = base.first_dof;
        q[t0 + 1] = speed * t;
        qd[t0 + 1] = speed;
        q[t0 + 2] = 0.95 + 0.02 * (w * t).cos();
        qd[t0 + 2] = -0.02 * w * (w * t).sin();
        qdd[t0 + 2] = -0.02 * w * w * (w * t).cos();
        let mut residual = |ext: Option<Wrench<f64>>| -> [f64; 6] {
            let mut all = vec![Wrench::zero(); model.segments.len()];
            if let Some(e) = ext {
                all[feet[0]] = e;
            }
            let out = r
                .solve(
                    phase,
                    &Input {
                        q: &q,
                        qd: &qd,
                        qdd: &qdd,
                        sta: 0.0,
                        external: Some(&all),
                    },
                )
                .expect("a solution");
            std::array::from_fn(|k| out.tau[t0 + k])
        };
        let r0 = residual(None);
        let unit: [[f64; 6]; 6] = std::array::from_fn(|k| {
            let mut e = Wrench::zero();
            if k < 3 {
                e.force[k] = 1.0;
            } else {
                e.moment[k - 3] = 1.0;
            }
            residual(Some(e))
        });
        let total = total_wrench(r0, unit).expect("a total wrench");
        let right = match part {
            CyclePhase::RightSingleStance => 1.0,
            CyclePhase::LeftSingleStance => 0.0,
            CyclePhase::RightDoubleStance => sta,
            CyclePhase::LeftDoubleStance => 1.0 - sta,
        };
        let (f, m) = (total.force, total.moment);
        let p = Vector3::new(-m.y / f.z, m.x / f.z, 0.0);
        let free = m.z - (p.x * f.y - p.y * f.x);
        let mut ext = vec![Wrench::zero(); model.segments.len()];
        let mut row = Vec::new();
        for (foot, share) in feet.iter().zip([right, 1.0 - right]) {
            let force = f * share;
            let torque = Vector3::new(0.0, 0.0, free * share);
            let point = if share > 0.0 { p } else { Vector3::zeros() };
            ext[*foot] = Wrench::applied(force, point, torque);
            row.extend(
                force
                    .iter()
                    .chain(point.iter())
                    .chain(torque.iter())
                    .copied(),
            );
        }
        let out = r
            .solve(
                phase,
                &Input {
                    q: &q,
                    qd: &qd,
                    qdd: &qdd,
                    sta: 0.0,
                    external: Some(&ext),
                },
            )
            .expect("a solution");
        time.push(t);
        q_rows.push(q);
        grf_rows.push(row);
        tau_rows.push(out.tau.clone());
    }
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/fixtures/default_cycle");
    std::fs::create_dir_all(&dir).expect("the fixtures' folder");
    let dofs: Vec<usize> = (0..n).filter(|&d| d != model.rollover.dof).collect();
    let column = |rows: &[Vec<f64>], j: usize| rows.iter().map(|r| r[j]).collect::<Vec<f64>>();
    let labels: Vec<String> = dofs.iter().map(|&d| model.dofs[d].name.clone()).collect();
    let columns: Vec<Vec<f64>> = dofs.iter().map(|&d| column(&q_rows, d)).collect();
    let mut s = Storage::new("coordinates", labels, time.clone(), columns).expect("a table");
    s.in_degrees = Some(false);
    s.write_file(dir.join("coordinates.mot")).expect("written");
    let mut labels = Vec::new();
    for side in ["r_", "l_"] {
        for kind in ["ground_force_v", "ground_force_p", "ground_torque_"] {
            labels.extend(["x", "y", "z"].map(|a| format!("{side}{kind}{a}")));
        }
    }
    let columns: Vec<Vec<f64>> = (0..18).map(|j| column(&grf_rows, j)).collect();
    Storage::new("external loads", labels, time.clone(), columns)
        .expect("a table")
        .write_file(dir.join("grf.mot"))
        .expect("written");
    let joints: Vec<usize> = model.joints().flat_map(|(_, j)| j.dofs()).collect();
    let labels: Vec<String> = joints
        .iter()
        .map(|&d| format!("{}_moment", model.dofs[d].name))
        .collect();
    let columns: Vec<Vec<f64>> = joints.iter().map(|&d| column(&tau_rows, d)).collect();
    Storage::new("expected joint moments", labels, time, columns)
        .expect("a table")
        .write_file(dir.join("expected.sto"))
        .expect("written");
    println!("wrote {}", dir.display());
}
