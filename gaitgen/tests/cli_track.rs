//! `gaitgen track`: the report and the files of a run on the default model and cycle, a
//! failing controller reported as a result, and bad input refused with what is wrong.

mod common;

use common::{gaitgen, s, scratch_dir, text};
use gaitgen_lab::storage::Storage;

#[test]
fn computed_torque_control_tracks_the_default_cycle_and_writes_its_files() {
    let dir = scratch_dir("track-ctc");
    let out_dir = dir.join("out");
    let out = gaitgen(&[
        "track",
        "--controller",
        "ctc",
        "--step",
        "0.01",
        "-o",
        s(&out_dir),
    ]);
    let report = text(&out.stdout);
    assert!(out.status.success(), "{}{}", report, text(&out.stderr));
    assert!(
        report.contains("computed torque control (c_P = 1000"),
        "{report}"
    );
    assert!(report.contains("RMS error"), "{report}");
    assert!(report.contains("react. forces (N)"), "{report}");
    assert!(report.contains("completed 1.100 s"), "{report}");
    for name in [
        "states.sto",
        "tracking.csv",
        "coordinates.svg",
        "torques.svg",
    ] {
        assert!(out_dir.join(name).is_file(), "{name}");
    }
    // The simulated coordinates, OpenSim's storage format: 111 rows (the start and 110 steps)
    // of the 30 moved DOFs, ending near the reference (the last row of tracking.csv).
    let states = Storage::read_file(out_dir.join("states.sto")).unwrap();
    assert_eq!(states.n_rows(), 111);
    assert_eq!(states.labels().len(), 30);
    assert_eq!(states.in_degrees, Some(false));
    let csv = std::fs::read_to_string(out_dir.join("tracking.csv")).unwrap();
    let header: Vec<&str> = csv.lines().next().unwrap().split(',').collect();
    let last: Vec<f64> = csv
        .lines()
        .last()
        .unwrap()
        .split(',')
        .map(|x| x.parse().unwrap())
        .collect();
    let tilt = header.iter().position(|h| *h == "pelvis_tilt").unwrap();
    assert_eq!(header[tilt + 1], "pelvis_tilt.reference");
    let simulated = states.column("pelvis_tilt").unwrap()[110];
    assert_eq!(simulated, last[tilt]);
    assert!(
        (simulated - last[tilt + 1]).abs() < 1e-2,
        "{simulated} against {}",
        last[tilt + 1]
    );
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn a_controller_that_loses_the_reference_is_reported_with_the_time() {
    let dir = scratch_dir("track-ff");
    let out = gaitgen(&[
        "track",
        "--controller",
        "ff",
        "--step",
        "0.01",
        "-o",
        s(&dir.join("out")),
    ]);
    let report = text(&out.stdout);
    assert!(out.status.success(), "{}{}", report, text(&out.stderr));
    assert!(report.contains("failed at t = 0."), "{report}");
    assert!(report.contains("lost the reference"), "{report}");
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn loads_that_overflow_end_the_run_as_a_divergence_and_nothing_written_is_infinite() {
    // A gain of 1e300 keeps the states finite for a step or two while the actuation
    // overflows: the run ends there, reported, and its files hold finite numbers only.
    let dir = scratch_dir("track-overflow");
    let out_dir = dir.join("out");
    let out = gaitgen(&[
        "track",
        "--controller",
        "pd",
        "--kp",
        "1e300",
        "--integrator",
        "euler",
        "--duration",
        "0.2",
        "-o",
        s(&out_dir),
    ]);
    let report = text(&out.stdout);
    assert!(out.status.success(), "{}{}", report, text(&out.stderr));
    assert!(report.contains("(diverged)"), "{report}");
    assert!(
        !report.contains("inf") && !report.contains("NaN"),
        "{report}"
    );
    for name in ["states.sto", "tracking.csv"] {
        let written = std::fs::read_to_string(out_dir.join(name)).unwrap();
        assert!(
            !written.contains("inf") && !written.contains("NaN"),
            "{name} holds a value that is not finite"
        );
    }
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn bad_arguments_say_what_is_wrong() {
    let dir = scratch_dir("track-bad");
    let out_dir = dir.join("out");
    let o = s(&out_dir);
    let bad_cycle = dir.join("bad_cycle.toml");
    std::fs::write(&bad_cycle, "period = 1.1\n[dof.nonesuch]\na0 = 0.0\n").unwrap();
    // A spec without a floating base.
    let spec = dir.join("stance_only.toml");
    std::fs::write(&spec, common::stance_only_spec_text()).unwrap();
    let spec = s(&spec).to_string();
    let gait23 = common::root()
        .join("tests/opensim/specs/gait23.toml")
        .display()
        .to_string();
    let trial = common::root()
        .join("tests/opensim/trial/coordinates.mot")
        .display()
        .to_string();
    let file = dir.join("a_file");
    std::fs::write(&file, "x").unwrap();
    let cases: Vec<(Vec<&str>, &str)> = vec![
        (vec!["--controller", "lqr", "-o", o], "--controller `lqr`"),
        (
            vec!["--step", "0", "-o", o],
            "--step must be a positive finite number",
        ),
        (
            vec!["--step=-1e-3", "-o", o],
            "--step must be a positive finite number",
        ),
        (
            vec!["--integrator", "leapfrog", "-o", o],
            "--integrator `leapfrog`",
        ),
        (
            vec!["--cp", "nan", "-o", o],
            "--cp must be a positive finite number",
        ),
        (
            vec!["--duration", "0", "-o", o],
            "--duration must be a positive finite number",
        ),
        (
            vec!["--duration", "2", "-o", o],
            "--duration 2 s: longer than the reference, which spans 1.1 s",
        ),
        (vec!["--samples", "1", "-o", o], "--samples must be from 2"),
        (vec!["--reference", s(&dir), "-o", o], "a folder"),
        (
            vec!["--reference", s(&bad_cycle), "-o", o],
            "bad_cycle.toml",
        ),
        (vec!["-o", s(&file)], "a_file"),
        (
            vec!["--mass=-3", "-o", o],
            "body mass must be a positive finite number",
        ),
        (vec![&spec, "-o", o], "`[floating_base]`"),
        (
            vec![
                &gait23,
                "--reference",
                &trial,
                "--actuation",
                "joints",
                "-o",
                o,
            ],
            // An imported model's base is its root's joint to the ground, which the
            // underactuated control takes; a trial carries no reactions for the feet.
            "carry no ground reactions to apply at the feet; give its measured reactions with --grf, or `--reactions base`",
        ),
        (
            vec!["--actuation", "pelvis", "-o", o],
            "--actuation `pelvis`",
        ),
        (
            vec!["--outputs", "pelvis_ty", "-o", o],
            "--outputs applies to `--actuation joints` only",
        ),
        (
            vec!["--perturbation", "0,1,0", "-o", o],
            "--perturbation applies to `--actuation joints` only",
        ),
        (
            vec!["--reactions", "base", "-o", o],
            "--reactions applies to `--actuation joints` only",
        ),
        (
            vec!["--actuation", "joints", "--reactions", "hands", "-o", o],
            "--reactions `hands`: give `feet`",
        ),
        (
            vec!["--actuation", "joints", "--controller", "pd", "-o", o],
            "give `--controller ctc`",
        ),
        (
            vec![
                "--actuation",
                "joints",
                "--outputs",
                "joints,nonesuch",
                "-o",
                o,
            ],
            "no DOF `nonesuch`",
        ),
        (
            vec![
                "--actuation",
                "joints",
                "--outputs",
                "joints,-pelvis_ty",
                "-o",
                o,
            ],
            "`-pelvis_ty` leaves out a DOF not listed",
        ),
        (
            vec![
                "--actuation",
                "joints",
                "--outputs",
                "joints,-neck_x",
                "-o",
                o,
            ],
            "23 outputs for 24 actuated joint DOFs",
        ),
        (
            vec![
                "--actuation",
                "joints",
                "--outputs",
                "joints,,pelvis_ty",
                "-o",
                o,
            ],
            "an empty entry",
        ),
        (
            vec![
                "--actuation",
                "joints",
                "--outputs",
                "pelvis_ty,pelvis_ty",
                "-o",
                o,
            ],
            "`pelvis_ty` is listed twice",
        ),
        (
            vec!["--actuation", "joints", "--weights", "pelvis_ty=2", "-o", o],
            "`pelvis_ty` is not one of the outputs",
        ),
        (
            vec!["--actuation", "joints", "--weights", "0", "-o", o],
            "`0` is not a positive finite number",
        ),
        (
            vec!["--actuation", "joints", "--perturbation", "0,1", "-o", o],
            "--perturbation `0,1`: give three finite numbers",
        ),
        (
            vec![
                "--actuation",
                "joints",
                "--perturbation",
                "0,inf,0",
                "-o",
                o,
            ],
            "give three finite numbers",
        ),
        (
            vec!["--actuation", "joints", "--cp", "-1", "-o", o],
            "--cp must be a positive finite number",
        ),
    ];
    for (args, expected) in cases {
        let mut all = vec!["track"];
        all.extend(&args);
        let out = gaitgen(&all);
        let err = text(&out.stderr);
        assert!(!out.status.success(), "{args:?} succeeded");
        assert!(err.contains(expected), "{args:?}: {err}");
        assert!(!err.contains("panicked"), "{args:?}: {err}");
        assert!(!out_dir.exists(), "{args:?} wrote the output");
    }
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn a_run_s_states_are_a_trial_reference_for_the_next() {
    // states.sto is written as `gaitgen id` reads coordinates (the base's translations in
    // OpenSim's frame): tracked again at 1 ms, the first run's motion is followed as closely as
    // the cycle was.
    let dir = scratch_dir("track-trial");
    let first = dir.join("first");
    let out = gaitgen(&["track", "--step", "0.005", "-o", s(&first)]);
    assert!(out.status.success(), "{}", text(&out.stderr));
    let states = first.join("states.sto");
    let second = dir.join("second");
    let out = gaitgen(&[
        "track",
        "--reference",
        s(&states),
        "--cutoff",
        "none",
        "-o",
        s(&second),
    ]);
    let report = text(&out.stdout);
    assert!(out.status.success(), "{report}{}", text(&out.stderr));
    assert!(report.contains("completed 1.100 s"), "{report}");
    let errors: Vec<f64> = report
        .lines()
        .nth(2)
        .unwrap()
        .split_whitespace()
        .map(|x| x.parse().unwrap())
        .collect();
    assert!(errors[0] < 1e-6 && errors[1] < 1e-5, "{report}");
    // A trial that lacks a DOF's column is refused, naming it.
    let text_of = std::fs::read_to_string(&states).unwrap();
    let cut: String = text_of
        .lines()
        .map(|l| {
            let cells: Vec<&str> = l.split('\t').collect();
            if cells.len() > 2 {
                let mut kept = cells.clone();
                kept.remove(2);
                kept.join("\t")
            } else {
                l.replace("nColumns=31", "nColumns=30")
            }
        })
        .collect::<Vec<_>>()
        .join("\n");
    let lacking = dir.join("lacking.mot");
    std::fs::write(&lacking, cut).unwrap();
    let out = gaitgen(&[
        "track",
        "--reference",
        s(&lacking),
        "-o",
        s(&dir.join("third")),
    ]);
    let err = text(&out.stderr);
    assert!(!out.status.success());
    assert!(err.contains("pelvis_ty"), "{err}");
    assert!(!dir.join("third").exists());
    // A trial carries no ground reactions to apply at the feet: refused, naming the way out.
    let out = gaitgen(&[
        "track",
        "--reference",
        s(&states),
        "--actuation",
        "joints",
        "-o",
        s(&dir.join("fourth")),
    ]);
    let err = text(&out.stderr);
    assert!(!out.status.success());
    assert!(
        err.contains("carry no ground reactions") && err.contains("--reactions base"),
        "{err}"
    );
    assert!(!dir.join("fourth").exists());
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn joints_actuated_a_push_drifts_the_base_and_the_swap_moves_it_to_the_trunk() {
    // `--actuation joints` over 0.1 s at 1 ms: the base never actuated (tau.* zero at its six
    // DOFs, the push and the reactions in ext.*), the pelvis's forward position running ahead
    // with the joints tracked; with the swap of outputs the pelvis follows and the trunk
    // flexion is the one that drifts, forward (negative). The reactions at the feet (default)
    // and, for the push, on the base: the same drifts.
    let dir = scratch_dir("track-joints");
    let last_row = |out_dir: &std::path::Path| -> (Vec<String>, Vec<f64>) {
        let csv = std::fs::read_to_string(out_dir.join("tracking.csv")).unwrap();
        let header = csv.lines().next().unwrap().split(',').map(String::from);
        let last = csv.lines().last().unwrap().split(',');
        (header.collect(), last.map(|x| x.parse().unwrap()).collect())
    };
    let error = |header: &[String], row: &[f64], name: &str| -> f64 {
        let k = header.iter().position(|h| h == name).unwrap();
        assert_eq!(header[k + 1], format!("{name}.reference"));
        row[k] - row[k + 1]
    };
    let mut drifts = Vec::new();
    for (label, outputs, reactions) in [
        ("push", "joints", "feet"),
        ("swap", "joints,-lumbosacral_x,pelvis_ty", "feet"),
        ("push-base", "joints", "base"),
    ] {
        let out_dir = dir.join(label);
        let mut args = vec![
            "track",
            "--actuation",
            "joints",
            "--outputs",
            outputs,
            "--perturbation",
            "0,1,0",
            "--duration",
            "0.1",
            "-o",
            s(&out_dir),
        ];
        if reactions == "base" {
            args.extend(["--reactions", "base"]);
        }
        let out = gaitgen(&args);
        let report = text(&out.stdout);
        assert!(out.status.success(), "{}{}", report, text(&out.stderr));
        assert!(
            report.contains(
                "underactuated computed torque control (24 joint actuators, 24 outputs, square"
            ),
            "{report}"
        );
        assert!(report.contains("perturbing force (0, 1, 0) N"), "{report}");
        let place = if reactions == "feet" {
            "the reactions at the feet"
        } else {
            "the reactions on the base"
        };
        assert!(report.contains(place), "{report}");
        assert!(report.contains("completed 0.100 s"), "{report}");
        let (header, row) = last_row(&out_dir);
        for base in [
            "pelvis_tx",
            "pelvis_ty",
            "pelvis_tz",
            "pelvis_tilt",
            "pelvis_list",
            "pelvis_rotation",
        ] {
            let k = header
                .iter()
                .position(|h| *h == format!("tau.{base}"))
                .unwrap();
            assert_eq!(row[k], 0.0, "{label}: tau.{base}");
        }
        let k = header.iter().position(|h| h == "ext.pelvis_ty").unwrap();
        let reaction = header
            .iter()
            .position(|h| h == "tau.pelvis_ty.reference")
            .unwrap();
        // On the base the reaction is imposed as it is; at the feet its total force is the
        // interpolated loads', the reference's to a few hundredths of a newton.
        let tolerance = if reactions == "feet" { 5e-2 } else { 1e-9 };
        let push = row[k] - row[reaction];
        assert!((push - 1.0).abs() < tolerance, "{label}: {push}");
        drifts.push((
            error(&header, &row, "pelvis_ty"),
            error(&header, &row, "lumbosacral_x"),
            error(&header, &row, "right_knee_x"),
        ));
    }
    // The centre of mass ahead by t^2 / (2 m) = 0.01 / 150 m at 0.1 s.
    let closed = 0.01 / 150.0;
    for drift in [drifts[0], drifts[2]] {
        let (ty, lx, knee) = drift;
        assert!(
            ty > 0.5 * closed && lx.abs() < 1e-5 && knee.abs() < 1e-5,
            "{drift:?}"
        );
    }
    let (ty, lx, knee) = drifts[1];
    assert!(
        ty.abs() < 1e-6 && lx < -1e-4 && knee.abs() < 1e-5,
        "{:?}",
        drifts[1]
    );
    let _ = std::fs::remove_dir_all(&dir);
}

/// An imported OpenSim model (`tests/opensim/specs/gait23.toml`: general joints, the root's
/// six-DOF joint to the ground as its base, ground frame `opensim`) tracks the trial's
/// coordinates (OpenSim's rows, rotations in degrees) with computed torque control: the run
/// completes, `states.sto` has the trial's coordinate names and starts at its values (in
/// radians and metres, the pelvis at its measured height: the base's vertical is OpenSim's
/// Y), the base's vertical force in the reference's inverse dynamics is near the weight
/// (75.1646 kg, 737.1 N), and the simulation stays on the reference.
#[test]
fn an_imported_model_tracks_the_trial_with_computed_torque_control() {
    let dir = scratch_dir("track-gait23");
    let out_dir = dir.join("out");
    let spec = common::root().join("tests/opensim/specs/gait23.toml");
    let trial = common::root().join("tests/opensim/trial/coordinates.mot");
    let out = gaitgen(&[
        "track",
        s(&spec),
        "--reference",
        s(&trial),
        "--controller",
        "ctc",
        "--duration",
        "0.02",
        "-o",
        s(&out_dir),
    ]);
    let report = text(&out.stdout);
    assert!(out.status.success(), "{}{}", report, text(&out.stderr));
    assert!(report.contains("20 steps of 0.001 s"), "{report}");
    assert!(report.contains("completed 0.020 s"), "{report}");
    let states = Storage::read_file(out_dir.join("states.sto")).unwrap();
    let measured = Storage::read_file(&trial).unwrap();
    assert_eq!(states.n_rows(), 21);
    let mut names = states.labels().to_vec();
    let mut trial_names = measured.labels().to_vec();
    names.sort();
    trial_names.sort();
    assert_eq!(names, trial_names, "the trial's coordinates, each once");
    assert_eq!(states.time()[0], measured.time()[0]);
    for (name, degrees) in [
        ("pelvis_ty", false),
        ("pelvis_tx", false),
        ("pelvis_tilt", true),
        ("knee_angle_r", true),
    ] {
        let start = states.column(name).unwrap()[0];
        let raw = measured.column(name).unwrap()[0];
        let raw = if degrees { raw.to_radians() } else { raw };
        // The reference is the trial filtered: its start within a millimetre or a milliradian.
        assert!((start - raw).abs() < 1e-3, "{name}: {start} against {raw}");
    }
    let csv = std::fs::read_to_string(out_dir.join("tracking.csv")).unwrap();
    let header: Vec<&str> = csv.lines().next().unwrap().split(',').collect();
    let column = |name: &str| header.iter().position(|h| *h == name).unwrap();
    let weight = 75.1646 * 9.80665;
    for line in csv.lines().skip(1) {
        let row: Vec<f64> = line.split(',').map(|x| x.parse().unwrap()).collect();
        let vertical = row[column("tau.pelvis_ty.reference")];
        assert!(
            (vertical - weight).abs() < 0.2 * weight,
            "the base's vertical force {vertical} N against the weight {weight} N"
        );
        for name in [
            "pelvis_ty",
            "pelvis_tilt",
            "knee_angle_r",
            "lumbar_extension",
        ] {
            let (q, q_ref) = (row[column(name)], row[column(&format!("{name}.reference"))]);
            assert!((q - q_ref).abs() < 1e-6, "{name}: {q} against {q_ref}");
        }
    }
    let _ = std::fs::remove_dir_all(&dir);
}

/// `--contact planar` on the seed's planar model: the reactions from the volumetric feet at
/// the simulated state (seed 6.3), the sole given (`--sole`) or fitted first (reported);
/// the bad combinations of the contact options refused before anything is written.
#[test]
fn contact_models_in_the_loop_run_and_bad_combinations_are_refused() {
    let dir = scratch_dir("track-contact");
    let spec = common::root().join("gaitgen/data/seed_planar.toml");
    let trial = common::root().join("gaitgen/tests/fixtures/seed_planar/walk.mot");
    let (spec, trial) = (s(&spec), s(&trial));
    let sole = "--sole=0,0,-0.0979,-0.0020,0,-0.1089,0,0,-0.0311,0";
    let given = dir.join("given");
    let out = gaitgen(&[
        "track",
        spec,
        "--reference",
        trial,
        "--actuation",
        "joints",
        "--contact",
        "planar",
        sole,
        "--duration",
        "0.02",
        "-o",
        s(&given),
    ]);
    let stdout = text(&out.stdout);
    assert!(out.status.success(), "{}", text(&out.stderr));
    assert!(
        stdout.contains("the reactions from the contact models"),
        "{stdout}"
    );
    assert!(stdout.contains("react. forces (N)"), "{stdout}");
    assert!(stdout.contains("completed 0.020 s"), "{stdout}");
    assert!(!stdout.contains("fitted sole"), "{stdout}");
    let fitted = dir.join("fitted");
    let out = gaitgen(&[
        "track",
        spec,
        "--reference",
        trial,
        "--actuation",
        "joints",
        "--contact",
        "planar",
        "--fit-swarm",
        "4,2",
        "--duration",
        "0.005",
        "-o",
        s(&fitted),
    ]);
    let stdout = text(&out.stdout);
    assert!(out.status.success(), "{}", text(&out.stderr));
    assert!(
        stdout.contains("fitted sole (both feet; 37 frames, swarm 4x2): heights"),
        "{stdout}"
    );
    let spheres = dir.join("spheres");
    let out = gaitgen(&[
        "track",
        spec,
        "--reference",
        trial,
        "--actuation",
        "joints",
        "--contact",
        "spheres",
        "--fit-swarm",
        "4,2",
        "--duration",
        "0.005",
        "-o",
        s(&spheres),
    ]);
    let stdout = text(&out.stdout);
    assert!(out.status.success(), "{}", text(&out.stderr));
    assert!(
        stdout.contains("the reactions from the contact models"),
        "{stdout}"
    );
    assert!(
        stdout.contains("fitted spheres (both feet; 37 frames, swarm 4x2): centres and radii"),
        "{stdout}"
    );
    assert!(stdout.contains("completed 0.005 s"), "{stdout}");
    let out = gaitgen(&[
        "track",
        spec,
        "--reference",
        trial,
        "--actuation",
        "joints",
        "--contact",
        "spheres",
        "--given-spheres",
        "--duration",
        "0.005",
        "-o",
        s(&spheres),
    ]);
    let stdout = text(&out.stdout);
    assert!(out.status.success(), "{}", text(&out.stderr));
    assert!(!stdout.contains("fitted spheres"), "{stdout}");
    assert!(stdout.contains("completed 0.005 s"), "{stdout}");
    // The default cycle carries each foot's reaction: each foot gets a sole of its own.
    let out = gaitgen(&[
        "track",
        "--actuation",
        "joints",
        "--contact",
        "planar",
        "--fit-swarm",
        "4,2",
        "--duration",
        "0.005",
        "-o",
        s(&dir.join("per-foot")),
    ]);
    let stdout = text(&out.stdout);
    assert!(out.status.success(), "{}", text(&out.stderr));
    assert!(
        stdout.contains(
            "fitted sole (each foot to its own reaction; 34 frames, swarm 4x2): right_foot: heights"
        ) && stdout.contains("; left_foot: heights"),
        "{stdout}"
    );
    let case3 = dir.join("case3");
    let out = gaitgen(&[
        "track",
        spec,
        "--reference",
        trial,
        "--actuation",
        "joints",
        "--contact",
        "planar",
        sole,
        "--outputs",
        "all,reactions",
        "--duration",
        "0.005",
        "-o",
        s(&case3),
    ]);
    let stdout = text(&out.stdout);
    assert!(out.status.success(), "{}", text(&out.stderr));
    assert!(
        stdout.contains("20 outputs, weighted least squares"),
        "{stdout}"
    );
    assert!(
        stdout.contains("K_P = 1000 on the ground reactions"),
        "{stdout}"
    );
    let out_dir = dir.join("out");
    let o = s(&out_dir);
    let joints = ["track", spec, "--reference", trial, "--actuation", "joints"];
    let cases: Vec<(Vec<&str>, &str)> = vec![
        (
            vec!["track", spec, "--reference", trial, "--contact", "planar"],
            "--contact applies to `--actuation joints` only",
        ),
        (
            vec!["--contact", "boxes"],
            "--contact `boxes`: give `planar`",
        ),
        (
            vec!["--contact", "planar", "--reactions", "base"],
            "--reactions and --contact both say where",
        ),
        (vec![sole], "--sole applies to `--contact planar` only"),
        (
            vec!["--fit-swarm", "4,2"],
            "--fit-swarm applies to `--contact planar|spheres` only",
        ),
        (
            vec!["--contact", "spheres", sole],
            "--sole applies to `--contact planar` only",
        ),
        (
            vec!["--given-spheres"],
            "--given-spheres applies to `--contact spheres` only",
        ),
        (
            vec!["--contact", "planar", "--given-spheres"],
            "--given-spheres applies to `--contact spheres` only",
        ),
        (
            vec![
                "--contact",
                "spheres",
                "--given-spheres",
                "--fit-swarm",
                "4,2",
            ],
            "which --given-spheres skips: give one",
        ),
        (
            vec!["--contact", "planar", "--sole=-0.05"],
            "--sole `-0.05`: give at least two heights",
        ),
        (
            vec!["--contact", "planar", "--sole=-0.05,nan"],
            "give finite heights",
        ),
        (
            vec!["--contact", "planar", sole, "--fit-swarm", "4,2"],
            "which --sole skips: give one",
        ),
        (
            vec!["--contact", "planar", "--fit-swarm", "1,2"],
            "--fit-swarm `1,2`: give PARTICLES (2 to 10 000)",
        ),
        (
            vec!["--contact", "planar", "--fit-swarm", "4"],
            "--fit-swarm `4`: give PARTICLES,ITERATIONS",
        ),
        (vec!["--outputs", "all,reactions"], "give --contact"),
        (
            vec!["--reaction-gain", "5"],
            "--reaction-gain applies to `reactions` among --outputs only",
        ),
        (
            vec![
                "track",
                spec,
                "--reference",
                trial,
                "--reaction-weights",
                "1,1,1",
            ],
            "--reaction-weights applies to `--actuation joints` only",
        ),
        (
            vec!["--contact", "planar", sole, "--outputs", "reactions"],
            "give the coordinates too",
        ),
        (
            vec![
                "--contact",
                "planar",
                sole,
                "--outputs",
                "all,reactions",
                "--reaction-weights",
                "1,2",
            ],
            "--reaction-weights `1,2`: give three positive finite numbers",
        ),
        (
            vec![
                "--contact",
                "planar",
                sole,
                "--outputs",
                "all,reactions",
                "--reaction-gain",
                "0",
            ],
            "--reaction-gain must be a positive finite number",
        ),
    ];
    for (args, expected) in cases {
        let mut all: Vec<&str> = if args[0] == "track" {
            Vec::new()
        } else {
            joints.to_vec()
        };
        all.extend(&args);
        all.extend(["-o", o]);
        let out = gaitgen(&all);
        let err = text(&out.stderr);
        assert!(!out.status.success(), "{args:?} succeeded");
        assert!(err.contains(expected), "{args:?}: {err}");
        assert!(!err.contains("panicked"), "{args:?}: {err}");
        assert!(!out_dir.exists(), "{args:?} wrote the output");
    }
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn an_orthosis_as_bodies_reports_its_cuffs_and_is_left_free() {
    // The shipped KAFO as bodies of their own, both actuations: the summary and the CSV carry
    // the cuffs' misalignments and forces, interaction.svg draws them, the orthoses' DOFs are
    // in the states with no controller torque; feedforward, which would drive them, is refused.
    let dir = scratch_dir("track-orthosis-bodies");
    let kafo = common::root().join("gaitgen/data/kafo_bodies.toml");
    for actuation in ["full", "joints"] {
        let out_dir = dir.join(actuation);
        let out = gaitgen(&[
            "track",
            "--orthosis",
            s(&kafo),
            "--actuation",
            actuation,
            "--duration",
            "0.05",
            "-o",
            s(&out_dir),
        ]);
        let report = text(&out.stdout);
        assert!(out.status.success(), "{}{}", report, text(&out.stderr));
        assert!(
            report.contains("4 bodies of its own on 4 springs") && report.contains("4 free DOFs"),
            "{report}"
        );
        assert!(
            report.contains("limb/device interaction per spring"),
            "{report}"
        );
        for name in [
            "right_knee_cuff",
            "right_hip_cuff",
            "left_knee_cuff",
            "left_hip_cuff",
        ] {
            let row = report
                .lines()
                .find(|l| l.trim_start().starts_with(name))
                .unwrap_or_else(|| panic!("no row of {name} in\n{report}"));
            // name, RMS mm, max mm, RMS N, max N
            let cells: Vec<&str> = row.split_whitespace().collect();
            assert_eq!(cells.len(), 9, "{row}");
            let rms: f64 = cells[1].parse().unwrap();
            assert!(rms > 0.0 && rms < 50.0, "{row}");
        }
        let svg = std::fs::read_to_string(out_dir.join("interaction.svg")).unwrap();
        assert!(svg.contains("misalignment") && svg.contains("right_hip_cuff"));
        let csv = std::fs::read_to_string(out_dir.join("tracking.csv")).unwrap();
        let header: Vec<&str> = csv.lines().next().unwrap().split(',').collect();
        let col = |h: &str| {
            header
                .iter()
                .position(|x| *x == h)
                .unwrap_or_else(|| panic!("no column {h}"))
        };
        let rows: Vec<Vec<f64>> = csv
            .lines()
            .skip(1)
            .map(|l| l.split(',').map(|x| x.parse().unwrap()).collect())
            .collect();
        assert_eq!(rows.len(), 51);
        for r in &rows {
            assert_eq!(r[col("tau.right_kafo_knee")], 0.0);
            assert!(r[col("spring.right_knee_cuff.force")] > 0.0);
        }
        // The device acts across the ankles and knees.
        assert!(header.contains(&"device.right_ankle_x") && header.contains(&"device.left_knee_x"));
        let states = std::fs::read_to_string(out_dir.join("states.sto")).unwrap();
        assert!(states.contains("right_kafo_ankle"));
    }
    let out_dir = dir.join("ff");
    let out = gaitgen(&[
        "track",
        "--orthosis",
        s(&kafo),
        "--controller",
        "ff",
        "-o",
        s(&out_dir),
    ]);
    assert!(!out.status.success());
    assert!(
        text(&out.stderr).contains("a device's bodies are left to their own dynamics"),
        "{}",
        text(&out.stderr)
    );
    assert!(!out_dir.exists());
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn an_orthosis_reports_its_torques_apart_and_a_bad_device_file_is_refused() {
    let dir = scratch_dir("track-orthosis");
    let kafo = common::root().join("gaitgen/data/kafo.toml");
    for actuation in ["full", "joints"] {
        let out_dir = dir.join(actuation);
        let out = gaitgen(&[
            "track",
            "--orthosis",
            s(&kafo),
            "--actuation",
            actuation,
            "--duration",
            "0.05",
            "-o",
            s(&out_dir),
        ]);
        let report = text(&out.stdout);
        assert!(out.status.success(), "{}{}", report, text(&out.stderr));
        assert!(
            report.contains("with the device `kafo` (2.800 kg in 6 parts, 4 joint elements)"),
            "{report}"
        );
        assert!(report.contains("device torques per DOF"), "{report}");
        for name in [
            "right_knee_x",
            "left_knee_x",
            "right_ankle_x",
            "left_ankle_x",
        ] {
            let row = report
                .lines()
                .find(|l| l.trim_start().starts_with(name))
                .unwrap_or_else(|| panic!("no row of {name} in\n{report}"));
            // device, controller, reference, their error, the share
            let cells: Vec<&str> = row.split_whitespace().collect();
            assert_eq!(cells.len(), 7, "{row}");
            let error: f64 = cells[4].parse().unwrap();
            assert!(error < 0.02, "{row}");
        }
        let svg = std::fs::read_to_string(out_dir.join("orthosis.svg")).unwrap();
        for label in [
            "device",
            "controller",
            "total (device + controller)",
            "inverse dynamics (reference)",
        ] {
            assert!(svg.contains(label), "{label}");
        }
        // tracking.csv: `device.NAME` beside the controller's, only at the device's DOFs; the
        // controller's, the external and the device's forces add up to the reference's.
        let csv = std::fs::read_to_string(out_dir.join("tracking.csv")).unwrap();
        let header: Vec<&str> = csv.lines().next().unwrap().split(',').collect();
        assert_eq!(
            header.iter().filter(|h| h.starts_with("device.")).count(),
            4
        );
        let last: Vec<f64> = csv
            .lines()
            .last()
            .unwrap()
            .split(',')
            .map(|x| x.parse().unwrap())
            .collect();
        let col = |h: &str| header.iter().position(|x| *x == h).unwrap();
        let ankle = |h: &str| last[col(&h.replace("NAME", "right_ankle_x"))];
        let external = if actuation == "joints" {
            ankle("ext.NAME")
        } else {
            0.0
        };
        let total = ankle("tau.NAME") + external + ankle("device.NAME");
        assert!(
            (total - ankle("tau.NAME.reference")).abs() < 0.05,
            "{total} against {}",
            ankle("tau.NAME.reference")
        );
        assert!(ankle("device.NAME").abs() > 0.0);
    }
    // A bad device file: its errors at their places, nothing written.
    let bad = dir.join("bad.toml");
    std::fs::write(
        &bad,
        "[[joint_element]]\ndof = \"right_kne_x\"\nstiffness = 40.0\n",
    )
    .unwrap();
    let out_dir = dir.join("bad");
    let out = gaitgen(&["track", "--orthosis", s(&bad), "-o", s(&out_dir)]);
    let err = text(&out.stderr);
    assert!(!out.status.success());
    assert!(
        err.contains("bad.toml:2:7: the model has no DOF `right_kne_x`"),
        "{err}"
    );
    assert!(err.contains("did you mean `right_knee_x`?"), "{err}");
    assert!(!out_dir.exists());
    let out = gaitgen(&[
        "track",
        "--orthosis",
        s(&dir.join("missing.toml")),
        "-o",
        s(&out_dir),
    ]);
    assert!(!out.status.success());
    assert!(
        text(&out.stderr).contains("missing.toml"),
        "{}",
        text(&out.stderr)
    );
}
