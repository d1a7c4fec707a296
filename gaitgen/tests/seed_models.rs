//! The seed's two models as shipped specs (`gaitgen/data/seed_planar.toml`,
//! `gaitgen/data/seed_3d.toml`): each file is what its function in `gaitgen::anthropometry`
//! writes (set `GAITGEN_REGENERATE=1` to rewrite them), loads and validates, and has the seed's
//! segments, DOFs and body mass.

use gaitgen::anthropometry::{SEED_3D_BODY, SEED_PLANAR_BODY, seed_3d_toml, seed_planar_toml};

fn shipped(name: &str, text: &str) -> String {
    let path = format!("{}/data/{name}", env!("CARGO_MANIFEST_DIR"));
    if std::env::var_os("GAITGEN_REGENERATE").is_some() {
        std::fs::write(&path, text).unwrap();
    }
    std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{path}: {e}"))
}

#[test]
fn the_shipped_files_are_the_functions_output() {
    let (m, h) = SEED_PLANAR_BODY;
    let planar = seed_planar_toml(m, h).unwrap();
    assert_eq!(
        shipped("seed_planar.toml", &planar),
        planar,
        "seed_planar.toml"
    );
    let (m, h) = SEED_3D_BODY;
    let three = seed_3d_toml(m, h).unwrap();
    assert_eq!(shipped("seed_3d.toml", &three), three, "seed_3d.toml");
}

mod common;

use common::{gaitgen, root, s, scratch_dir, text};
use gaitgen::track::Underactuated;

fn load(name: &str) -> gaitgen::Model {
    let path = root().join("gaitgen/data").join(name);
    gaitgen::load_spec_file(&path).unwrap_or_else(|e| panic!("{e}"))
}

#[test]
fn the_shipped_models_load_with_the_seeds_counts() {
    for (file, segments, dofs, mass) in [
        ("seed_planar.toml", 12, 14, 84.0),
        ("seed_3d.toml", 18, 57, 85.0),
    ] {
        let model = load(file);
        assert_eq!(model.segments.len(), segments, "{file}");
        // The rollover DOF besides, which the floating phase leaves idle.
        assert_eq!(model.dofs.len(), dofs + 1, "{file}");
        assert!((model.total_mass() - mass).abs() < 1e-12 * mass, "{file}");
        let phases: Vec<&str> = model.phases.iter().map(|p| p.name.as_str()).collect();
        assert_eq!(phases[0], "floating", "{file}");
        assert_eq!(
            phases.len(),
            5,
            "{file}: the floating phase and four stance phases"
        );
        assert_eq!(
            model.phases[0].supports.len(),
            2,
            "{file}: loads on both feet"
        );
    }
}

/// The underactuated control takes a root's joint to the ground as the base: the planar
/// model's hip coordinates and trunk angle; a force on the trunk's origin has the hip's
/// translations as its generalised forces. A base whose translations are not along fixed
/// directions (chain_custom's: a polynomial and an offset child frame) takes no perturbation.
#[test]
fn the_underactuated_control_takes_a_ground_joint_as_the_base() {
    let model = load("seed_planar.toml");
    let c = Underactuated::joints(&model, None, None, 1e3, [1.0, 2.0, 3.0]).unwrap();
    let names = |dofs: &[usize]| -> Vec<String> {
        dofs.iter().map(|&d| model.dofs[d].name.clone()).collect()
    };
    assert_eq!(names(c.base()), ["hip_tx", "hip_ty", "trunk_angle"]);
    assert_eq!(c.actuated().len(), 11);
    assert!(c.actuated().iter().all(|d| !c.base().contains(d)));
    let custom = gaitgen::load_spec_file(root().join("tests/opensim/specs/chain_custom.toml"))
        .unwrap_or_else(|e| panic!("{e}"));
    let err = Underactuated::joints(&custom, None, None, 1e3, [0.0, 1.0, 0.0]).unwrap_err();
    assert!(
        err.to_string()
            .contains("needs the base's translations along fixed directions"),
        "{err}"
    );
    let c = Underactuated::joints(&custom, None, None, 1e3, [0.0; 3]).unwrap();
    assert_eq!(c.base().len(), 3);
}

/// The RMS errors of a `gaitgen track` report: translations, angles, base forces, base
/// moments, joint torques.
fn rms(report: &str) -> Vec<f64> {
    let mut lines = report.lines().skip_while(|l| !l.starts_with("RMS error"));
    lines.next();
    let row = lines
        .next()
        .unwrap_or_else(|| panic!("no RMS row: {report}"));
    row.split_whitespace()
        .map(|x| x.parse().unwrap_or_else(|_| panic!("{row}")))
        .collect()
}

/// `gaitgen track` on the planar model with the synthetic trial
/// (`gaitgen/tests/fixtures/seed_planar/walk.mot`, `tools/seed_references.py`): fully
/// actuated and at the joints only (the reactions on the base, as a trial has none), computed
/// torque control at 1 ms for 0.3 s, completes on the reference; actuated at the joints, no
/// force reaches the base.
#[test]
fn the_planar_model_is_tracked_fully_and_at_the_joints() {
    let dir = scratch_dir("track-seed-planar");
    let spec = root().join("gaitgen/data/seed_planar.toml");
    let trial = root().join("gaitgen/tests/fixtures/seed_planar/walk.mot");
    for (actuation, bounds) in [
        ("full", [1e-6, 1e-5, 1e-1, 1e-2, 1e-2]),
        ("joints", [1e-5, 1e-5, 0.0, 0.0, 1e-2]),
    ] {
        let out_dir = dir.join(actuation);
        let mut args = vec![
            "track",
            s(&spec),
            "--reference",
            s(&trial),
            "--controller",
            "ctc",
            "--duration",
            "0.3",
            "--actuation",
            actuation,
            "-o",
            s(&out_dir),
        ];
        if actuation == "joints" {
            args.extend(["--reactions", "base"]);
        }
        let out = gaitgen(&args);
        let report = text(&out.stdout);
        assert!(out.status.success(), "{}{}", report, text(&out.stderr));
        assert!(report.contains("completed 0.300 s"), "{report}");
        let errors = rms(&report);
        eprintln!("{actuation}: RMS {errors:?}");
        assert_eq!(errors.len(), 5, "{report}");
        for (e, bound) in errors.iter().zip(bounds) {
            assert!(*e <= bound, "{actuation}: {errors:?} against {bounds:?}");
        }
        let csv = std::fs::read_to_string(out_dir.join("tracking.csv")).unwrap();
        let header: Vec<&str> = csv.lines().next().unwrap().split(',').collect();
        let column = |name: &str| header.iter().position(|h| *h == name).unwrap();
        for line in csv.lines().skip(1) {
            let row: Vec<f64> = line.split(',').map(|x| x.parse().unwrap()).collect();
            if actuation == "joints" {
                for dof in ["hip_tx", "hip_ty", "trunk_angle"] {
                    assert_eq!(row[column(&format!("tau.{dof}"))], 0.0, "{dof}");
                }
            }
            // The reference's base carries the body's weight on average; here its vertical
            // force is within 40 % of it (the hip's oscillation accelerates it).
            let vertical = row[column("tau.hip_ty.reference")];
            assert!(
                (vertical - 84.0 * 9.81).abs() < 0.4 * 84.0 * 9.81,
                "{vertical} N"
            );
        }
    }
    // A 1 N forward push on the trunk's origin: the base's forward coordinate gets it as its
    // generalised force, the vertical and the trunk angle nothing (it acts at the rotation's
    // centre), and the hip runs ahead of the reference.
    let out_dir = dir.join("push");
    let out = gaitgen(&[
        "track",
        s(&spec),
        "--reference",
        s(&trial),
        "--controller",
        "ctc",
        "--duration",
        "0.3",
        "--actuation",
        "joints",
        "--reactions",
        "base",
        "--perturbation",
        "1,0,0",
        "-o",
        s(&out_dir),
    ]);
    assert!(out.status.success(), "{}", text(&out.stderr));
    let csv = std::fs::read_to_string(out_dir.join("tracking.csv")).unwrap();
    let header: Vec<&str> = csv.lines().next().unwrap().split(',').collect();
    let column = |name: &str| header.iter().position(|h| *h == name).unwrap();
    let mut ahead = 0.0;
    for line in csv.lines().skip(1) {
        let row: Vec<f64> = line.split(',').map(|x| x.parse().unwrap()).collect();
        for (dof, push) in [("hip_tx", 1.0), ("hip_ty", 0.0), ("trunk_angle", 0.0)] {
            let imposed = row[column(&format!("ext.{dof}"))];
            let reference = row[column(&format!("tau.{dof}.reference"))];
            assert!(
                (imposed - reference - push).abs() < 1e-9 * reference.abs().max(1.0),
                "{dof}: {imposed} against {reference} + {push}"
            );
        }
        ahead = row[column("hip_tx")] - row[column("hip_tx.reference")];
    }
    // The centre of mass's closed form at 0.3 s is t^2 / (2 m) = 5.4e-4 m.
    eprintln!("pushed: the hip {ahead:.2e} m ahead at 0.3 s");
    assert!(ahead > 2e-4 && ahead < 2e-3, "{ahead} m");
    let _ = std::fs::remove_dir_all(&dir);
}

/// `gaitgen track` on the 3D model with its synthetic trial
/// (`gaitgen/tests/fixtures/seed_3d/walk.mot`, the planar trial's sagittal motion on the
/// lateral axes): computed torque control at 1 ms for 0.1 s, fully actuated and at the 51
/// joint DOFs only, completes on the reference, the trial's translations (OpenSim's frame)
/// taken into gaitgen's: the lumbar joint 1.11 m up (Z), moving forward (Y).
#[test]
fn the_3d_model_is_tracked_fully_and_at_the_joints() {
    let dir = scratch_dir("track-seed-3d");
    let spec = root().join("gaitgen/data/seed_3d.toml");
    let trial = root().join("gaitgen/tests/fixtures/seed_3d/walk.mot");
    for (actuation, bounds) in [
        ("full", [1e-6, 1e-5, 1e-1, 1e-2, 1e-2]),
        ("joints", [1e-5, 1e-5, 0.0, 0.0, 1e-2]),
    ] {
        let out_dir = dir.join(actuation);
        let mut args = vec![
            "track",
            s(&spec),
            "--reference",
            s(&trial),
            "--controller",
            "ctc",
            "--duration",
            "0.1",
            "--actuation",
            actuation,
            "-o",
            s(&out_dir),
        ];
        if actuation == "joints" {
            args.extend(["--reactions", "base"]);
        }
        let out = gaitgen(&args);
        let report = text(&out.stdout);
        assert!(out.status.success(), "{}{}", report, text(&out.stderr));
        assert!(report.contains("completed 0.100 s"), "{report}");
        if actuation == "joints" {
            assert!(report.contains("51 joint actuators"), "{report}");
        }
        let errors = rms(&report);
        eprintln!("{actuation}: RMS {errors:?}");
        for (e, bound) in errors.iter().zip(bounds) {
            assert!(*e <= bound, "{actuation}: {errors:?} against {bounds:?}");
        }
        let csv = std::fs::read_to_string(out_dir.join("tracking.csv")).unwrap();
        let header: Vec<&str> = csv.lines().next().unwrap().split(',').collect();
        let column = |name: &str| header.iter().position(|h| *h == name).unwrap();
        let (first, last) = (csv.lines().nth(1).unwrap(), csv.lines().last().unwrap());
        let row =
            |line: &str| -> Vec<f64> { line.split(',').map(|x| x.parse().unwrap()).collect() };
        let (first, last) = (row(first), row(last));
        assert!((first[column("pelvis_tz")] - 1.11).abs() < 1e-2);
        assert!(first[column("pelvis_tx")].abs() < 1e-3);
        assert!(last[column("pelvis_ty")] - first[column("pelvis_ty")] > 0.1);
        if actuation == "joints" {
            for line in csv.lines().skip(1) {
                let r = row(line);
                for dof in ["pelvis_tx", "pelvis_ty", "pelvis_tz", "pelvis_tilt"] {
                    assert_eq!(r[column(&format!("tau.{dof}"))], 0.0, "{dof}");
                }
            }
        }
    }
    let _ = std::fs::remove_dir_all(&dir);
}
