//! `gaitgen import` then `gaitgen id` on an OpenSim trial, held to OpenSim's own inverse
//! dynamics tool: `tests/opensim/trial/` (written by `tools/opensim/make_trial.py` with
//! OpenSim 4.6) holds a 1 s, 100 Hz trial of `tests/opensim/models/gait23.osim` in OpenSim's
//! formats (coordinates `.mot` in degrees, both feet's ground reactions `.mot`, the
//! `ExternalLoads` XML that applies them to `calcn_r` / `calcn_l`) and `id_tool.sto`, what
//! OpenSim's `InverseDynamicsTool` wrote for them without filtering.
//!
//! The trial's coordinates are quadratics in time: OpenSim's tool differentiates them with
//! interpolating quintic GCV splines and gaitgen with sixth-order differences, and both are
//! exact on a quadratic, so both sides compute with the same velocities and accelerations
//! (the script measured the tool against OpenSim's solver fed the exact ones: 5.1e-11) and
//! the comparison is of everything else: reading the files, degrees, the loads' columns and
//! bodies, the model, the names of the outputs. No Python runs here.

mod common;

use std::path::{Path, PathBuf};

use common::{gaitgen, root, s, scratch_dir, text};
use gaitgen_lab::storage::Storage;

fn trial(name: &str) -> PathBuf {
    root().join("tests/opensim/trial").join(name)
}

/// `gaitgen import tests/opensim/models/gait23.osim -o DIR/gait23.toml`.
fn import(dir: &Path) -> PathBuf {
    let spec = dir.join("gait23.toml");
    let model = root().join("tests/opensim/models/gait23.osim");
    let o = gaitgen(&["import", s(&model), "-o", s(&spec)]);
    assert!(o.status.success(), "{}", text(&o.stderr));
    spec
}

/// Runs `gaitgen id SPEC` with the trial's files and `extra`, into `out`; the .sto it wrote
/// and its stdout.
fn id(spec: &Path, out: &Path, extra: &[&str]) -> (Storage, String) {
    let (coordinates, grf, loads) = (
        trial("coordinates.mot"),
        trial("grf.mot"),
        trial("grf_loads.xml"),
    );
    let mut args = vec![
        "id",
        s(spec),
        "--coordinates",
        s(&coordinates),
        "--loads",
        s(&loads),
        "--cutoff",
        "none",
        "-o",
        s(out),
    ];
    if !extra.contains(&"--no-grf") {
        args.extend(["--grf", s(&grf)]);
    }
    args.extend(extra.iter().filter(|a| **a != "--no-grf"));
    let o = gaitgen(&args);
    assert!(o.status.success(), "{}", text(&o.stderr));
    (
        Storage::read_file(out.join("inverse_dynamics.sto")).unwrap(),
        text(&o.stdout),
    )
}

/// The largest difference of `got` from `want`, column by column by name, at each frame
/// relative to the larger of 1 and that frame's largest |value| in `want` (the columns of
/// both must be the same set, the times the same); and the column and time where it is.
fn agreement(got: &Storage, want: &Storage) -> (f64, String, f64) {
    let mut a: Vec<&String> = got.labels().iter().collect();
    let mut b: Vec<&String> = want.labels().iter().collect();
    a.sort();
    b.sort();
    assert_eq!(a, b, "the columns differ");
    assert_eq!(got.time().len(), want.time().len());
    let mut worst = (0.0f64, String::new(), 0.0);
    for (f, (&tg, &tw)) in got.time().iter().zip(want.time()).enumerate() {
        assert!((tg - tw).abs() < 1e-12, "times {tg} and {tw}");
        let scale = want.columns().iter().fold(1.0f64, |m, c| m.max(c[f].abs()));
        for (label, column) in want.labels().iter().zip(want.columns()) {
            let d = (got.column(label).unwrap()[f] - column[f]).abs() / scale;
            if d > worst.0 {
                worst = (d, label.clone(), tw);
            }
        }
    }
    worst
}

/// Asked for: OpenSim's and gaitgen's generalised forces equal to 1e-9 relative. Measured:
/// 1.0e-10, at the last frame, where gaitgen's one-sided differences amplify the inputs' last
/// digit (against the exact kinematics 1.0e-10 there, 5.9e-12 inside); 5.2e-11 six frames
/// from either end aside, the tool's splines' own error (5.1e-11 against the exact
/// kinematics) and its 8 written decimals (5e-9 N m of the largest 175 N m: 3e-11).
const TOLERANCE: f64 = 1e-9;

#[test]
fn imported_gait23_equals_opensims_inverse_dynamics_tool() {
    let dir = scratch_dir("id-opensim");
    let spec = import(&dir);
    let expected = Storage::read_file(trial("id_tool.sto")).unwrap();
    assert_eq!(expected.labels().len(), 23);
    assert_eq!(expected.time().len(), 101);

    // The command a user types: the .mot files are OpenSim's, and so is the imported model.
    let out = dir.join("out");
    let (got, stdout) = id(&spec, &out, &[]);
    let (worst, column, time) = agreement(&got, &expected);
    eprintln!("gaitgen id vs OpenSim's InverseDynamicsTool: {worst:.2e} ({column} at {time} s)");
    assert!(
        worst < TOLERANCE,
        "{worst:e} at {column}, {time} s\n{stdout}"
    );
    assert!(
        stdout.contains("frame: opensim, the model's own"),
        "{stdout}"
    );
    assert!(stdout.contains("rotations in degrees"), "{stdout}");
    assert!(
        stdout.contains("calcn_r <- `r_ground_force_v`")
            && stdout.contains("calcn_l <- `l_ground_force_v`"),
        "{stdout}"
    );
    // The residuals are the ground joint's: its translations' forces, its rotations' moments.
    assert!(stdout.contains("F_pelvis_ty"), "{stdout}");
    let residuals = std::fs::read_to_string(out.join("residuals.csv")).unwrap();
    assert!(
        residuals.starts_with(
            "time,F_pelvis_tx,F_pelvis_ty,F_pelvis_tz,M_pelvis_tilt,M_pelvis_list,\
             M_pelvis_rotation,"
        ),
        "{residuals}"
    );
    let ty = got.column("pelvis_ty_force").unwrap();
    let first = residuals.lines().nth(1).unwrap();
    let cell: f64 = first.split(',').nth(2).unwrap().parse().unwrap();
    assert_eq!(cell, ty[0]);
    // The contacts are found on the model's vertical (Y): both feet loaded throughout.
    assert!(
        stdout.contains("`r_ground_force_v`: strike before the start, off after the end"),
        "{stdout}"
    );
    // The sagittal DOFs by OpenSim's names.
    assert!(
        stdout.contains("knee_angle_r") && !stdout.contains("  subtalar_angle_r "),
        "{stdout}"
    );

    // --frame opensim said, and the ground reactions found through the XML's <datafile>:
    // the same file.
    let sto = std::fs::read_to_string(out.join("inverse_dynamics.sto")).unwrap();
    for (k, extra) in [
        &["--frame", "opensim"][..],
        &["--no-grf"][..],
        &["--phase", "floating"][..],
    ]
    .iter()
    .enumerate()
    {
        let again = dir.join(format!("again{k}"));
        id(&spec, &again, extra);
        assert_eq!(
            std::fs::read_to_string(again.join("inverse_dynamics.sto")).unwrap(),
            sto,
            "{extra:?}"
        );
    }
    std::fs::remove_dir_all(&dir).ok();
}

/// `--method distributed` on the imported model: the loads the motion needs, shared between
/// the feet as measured, leave no residual, with the vertical the model's Y.
#[test]
fn distributed_on_the_imported_model_leaves_no_residual() {
    let dir = scratch_dir("id-opensim-distributed");
    let spec = import(&dir);
    let out = dir.join("out");
    let (got, stdout) = id(&spec, &out, &["--method", "distributed"]);
    let weight = 75.1646 * 9.80665;
    let mut worst = 0.0f64;
    for label in ["pelvis_tx_force", "pelvis_ty_force", "pelvis_tz_force"] {
        for v in got.column(label).unwrap() {
            worst = worst.max(v.abs() / weight);
        }
    }
    for label in [
        "pelvis_tilt_moment",
        "pelvis_list_moment",
        "pelvis_rotation_moment",
    ] {
        for v in got.column(label).unwrap() {
            worst = worst.max(v.abs() / (weight * 1.0));
        }
    }
    eprintln!("distributed: residuals {worst:.2e} body weights (m)");
    assert!(worst < 1e-9, "{worst:e}\n{stdout}");
    assert!(stdout.contains("centre-of-pressure correction"), "{stdout}");
    // The joint moments differ from the measured method's (the loads are not the measured).
    let (measured, _) = id(&spec, &dir.join("measured"), &[]);
    let a = got.column("hip_flexion_r_moment").unwrap();
    let b = measured.column("hip_flexion_r_moment").unwrap();
    assert!(a.iter().zip(b).any(|(x, y)| (x - y).abs() > 1e-3));
    std::fs::remove_dir_all(&dir).ok();
}

/// The imported model is in OpenSim's frame: files in another frame are refused before
/// anything is written.
#[test]
fn another_frame_for_the_imported_model_is_an_error() {
    let dir = scratch_dir("id-opensim-frame");
    let spec = import(&dir);
    let out = dir.join("out");
    let (coordinates, grf) = (trial("coordinates.mot"), trial("grf.mot"));
    let o = gaitgen(&[
        "id",
        s(&spec),
        "--coordinates",
        s(&coordinates),
        "--grf",
        s(&grf),
        "--frame",
        "gaitgen",
        "-o",
        s(&out),
    ]);
    assert_eq!(o.status.code(), Some(1));
    let stderr = text(&o.stderr);
    assert!(
        stderr.contains("--frame gaitgen: the model")
            && stderr.contains("is in OpenSim's frame")
            && stderr.contains("--frame opensim"),
        "{stderr}"
    );
    assert!(!out.exists());
    std::fs::remove_dir_all(&dir).ok();
}

/// `--batch`: a folder of three trials (two copies of the trial under OpenSim's names, one
/// broken file) runs each; the good ones write exactly what a single run writes, the summary
/// has a row per trial, and the command fails naming the broken one.
#[test]
fn a_batch_runs_every_trial_of_a_folder() {
    let dir = scratch_dir("id-batch");
    let spec = import(&dir);
    let single = dir.join("single");
    id(&spec, &single, &[]);
    let trials = dir.join("trials");
    std::fs::create_dir_all(&trials).unwrap();
    for (name, grf) in [
        ("walk1_ik.mot", "walk1_grf.mot"),
        ("walk2.mot", "walk2_grf.mot"),
    ] {
        std::fs::copy(trial("coordinates.mot"), trials.join(name)).unwrap();
        std::fs::copy(trial("grf.mot"), trials.join(grf)).unwrap();
    }
    std::fs::write(trials.join("broken.mot"), "not a storage\n").unwrap();
    let out = dir.join("batch");
    let loads = trial("grf_loads.xml");
    let o = gaitgen(&[
        "id",
        s(&spec),
        "--batch",
        s(&trials),
        "--loads",
        s(&loads),
        "--cutoff",
        "none",
        "-o",
        s(&out),
    ]);
    let (stdout, stderr) = (text(&o.stdout), text(&o.stderr));
    assert!(!o.status.success(), "{stdout}");
    assert!(stderr.contains("1 of 3 trials failed (broken)"), "{stderr}");
    assert!(stdout.starts_with("3 trials in "), "{stdout}");
    for name in ["walk1_ik", "walk2"] {
        for file in ["inverse_dynamics.sto", "joint_loads.csv", "residuals.csv"] {
            assert_eq!(
                std::fs::read(out.join(name).join(file)).unwrap(),
                std::fs::read(single.join(file)).unwrap(),
                "{name}/{file}"
            );
        }
    }
    assert!(!out.join("broken").exists());
    let summary = std::fs::read_to_string(out.join("batch_summary.csv")).unwrap();
    let lines: Vec<&str> = summary.lines().collect();
    assert_eq!(lines.len(), 4, "{summary}");
    assert!(lines[0].starts_with("trial,frames,start,end,"), "{summary}");
    assert!(
        lines[1].starts_with("broken,,,,") && lines[1].contains("broken.mot"),
        "{summary}"
    );
    assert!(lines[2].starts_with("walk1_ik,101,0.0,1.0,"), "{summary}");
    assert!(lines[3].starts_with("walk2,101,"), "{summary}");

    // --batch takes no --coordinates, and without either the command says what to give.
    let o = gaitgen(&["id", s(&spec), "-o", s(&dir.join("none"))]);
    assert!(!o.status.success());
    assert!(
        text(&o.stderr).contains("--coordinates"),
        "{}",
        text(&o.stderr)
    );
    std::fs::remove_dir_all(&dir).unwrap();
}

/// `gaitgen track` with a trial and its measured reactions (`--grf`): the feet carry the
/// inverse dynamics' reactions by the distributed method, which are consistent with the
/// motion, so at every sample the floating phase with them as loads needs nothing of the base;
/// the underactuated run at the feet completes with no force on the base.
#[test]
fn a_trial_tracked_with_its_measured_reactions_at_the_feet() {
    use gaitgen::dynamics::{Input, Reference, Wrench};
    use gaitgen::measured::{Method, Request, run};
    use gaitgen::track::ReferenceMotion;
    let dir = scratch_dir("track-opensim-grf");
    let spec = import(&dir);
    let model = gaitgen::load_spec_file(&spec).unwrap();
    let (coordinates, grf) = (trial("coordinates.mot"), trial("grf.mot"));
    let request = Request {
        spec: "gait23".to_string(),
        coordinates: coordinates.clone(),
        grf: Some(grf.clone()),
        loads: None,
        coordinate_map: None,
        phase: None,
        cutoff: Some(6.0),
        from: None,
        to: None,
        frame: None,
        method: Method::Distributed,
    };
    let analysis = run(&model, &request).unwrap();
    let reference = ReferenceMotion::from_trial(&model, &coordinates, Some(6.0))
        .unwrap()
        .with_measured_reactions(&model, &analysis.results)
        .unwrap();
    let phase = model.phase_id("floating").unwrap();
    let loaded = model.phases[phase].supports.clone();
    assert_eq!(reference.loads(), loaded.len());
    let weight = model.total_mass() * 9.80665;
    let mut solver = Reference::new(&model);
    let mut worst = 0.0f64;
    let mut carried = 0.0f64;
    for k in 0..reference.samples() {
        let [q, qd, qdd] = reference.sample(k);
        let mut external = vec![Wrench::zero(); model.segments.len()];
        for (l, &b) in loaded.iter().enumerate() {
            let r = reference.reaction(k, l).unwrap();
            external[b].force = gaitgen::nalgebra::Vector3::new(r[0], r[1], r[2]);
            external[b].moment = gaitgen::nalgebra::Vector3::new(r[3], r[4], r[5]);
            carried = carried.max(r[1].abs() / weight);
        }
        let input = Input {
            q,
            qd,
            qdd,
            sta: 0.0,
            external: Some(&external),
        };
        let out = solver.solve(phase, &input).unwrap();
        // The root's joint to the ground is the base: its six DOFs are the first.
        for d in 0..6 {
            worst = worst.max(out.tau[d].abs() / weight);
        }
    }
    eprintln!("reactions at the feet: base residual {worst:e} BW, vertical up to {carried} BW");
    assert!(worst < 1e-9, "{worst:e}");
    assert!(carried > 0.5, "the feet carry the body: {carried}");

    let out = dir.join("out");
    let o = gaitgen(&[
        "track",
        s(&spec),
        "--reference",
        s(&coordinates),
        "--grf",
        s(&grf),
        "--actuation",
        "joints",
        "--duration",
        "0.05",
        "-o",
        s(&out),
    ]);
    let stdout = text(&o.stdout);
    assert!(o.status.success(), "{}{stdout}", text(&o.stderr));
    assert!(stdout.contains("the reactions at the feet"), "{stdout}");
    assert!(stdout.contains("completed 0.050 s"), "{stdout}");
    // Refused: reactions of a trial for a cycle; loads without reactions.
    for (extra, expected) in [
        (
            vec!["track", "--grf", s(&grf)],
            "--grf gives a trial's ground reactions",
        ),
        (
            vec![
                "track",
                s(&spec),
                "--reference",
                s(&coordinates),
                "--loads",
                s(&grf),
            ],
            "--loads names the force sets of a --grf file: give --grf too",
        ),
    ] {
        let o = gaitgen(&extra);
        assert!(!o.status.success());
        assert!(text(&o.stderr).contains(expected), "{}", text(&o.stderr));
    }
    std::fs::remove_dir_all(&dir).ok();
}
