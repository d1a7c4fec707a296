//! The `gaitgen` command end to end: exit codes, summaries, error locations, JSON, CSV.

mod common;

use common::{default_spec, gaitgen, root, scratch, text};

#[test]
fn check_summarises_the_default_model() {
    let out = gaitgen(&["check", &default_spec()]);
    assert!(out.status.success(), "{}", text(&out.stderr));
    let stdout = text(&out.stdout);
    assert_eq!(stdout.lines().count(), 1, "{stdout}");
    assert!(
        stdout.contains(
            "13 segments, 31 DOFs, 5 phases (2 single stance, 2 double stance, 1 floating)"
        ),
        "{stdout}"
    );
    assert!(stdout.contains("total mass 75 kg"), "{stdout}");
}

#[test]
fn check_rescales_with_mass_and_height() {
    let out = gaitgen(&["check", &default_spec(), "--mass", "82.5"]);
    assert!(out.status.success());
    assert!(
        text(&out.stdout).contains("total mass 82.5 kg"),
        "{}",
        text(&out.stdout)
    );
    let out = gaitgen(&["check", &default_spec(), "--mass=-3"]);
    assert_eq!(out.status.code(), Some(1));
    assert!(
        text(&out.stderr).contains("body mass must be a positive finite number"),
        "{}",
        text(&out.stderr)
    );
}

#[test]
fn check_reports_every_error_with_its_place_and_exits_1() {
    let spec = scratch("bad.toml");
    let good = std::fs::read_to_string(default_spec()).unwrap();
    let bad = good.replacen("axes = \"XZ\"", "axes = \"XQ\"", 1).replacen(
        "mass = 8.3775",
        "mass = -8.3775",
        1,
    );
    assert_ne!(bad, good);
    std::fs::write(&spec, &bad).unwrap();
    let out = gaitgen(&["check", spec.to_str().unwrap()]);
    assert_eq!(out.status.code(), Some(1));
    let stderr = text(&out.stderr);
    let errors: Vec<&str> = stderr
        .lines()
        .filter(|l| l.starts_with("error: "))
        .collect();
    assert_eq!(errors.len(), 2, "{stderr}");
    let line_of = |needle: &str| bad.lines().position(|l| l.contains(needle)).unwrap() + 1;
    let q_line = line_of("axes = \"XQ\"");
    let q_col = bad.lines().nth(q_line - 1).unwrap().find("XQ").unwrap() + 2;
    assert!(
        errors.iter().any(|e| e.starts_with(&format!(
            "error: {}:{q_line}:{q_col}: unknown axis letter `Q`",
            spec.display()
        ))),
        "{stderr}"
    );
    let m_line = line_of("mass = -8.3775");
    assert!(
        errors
            .iter()
            .any(|e| e.contains(&format!(":{m_line}:")) && e.contains("is negative")),
        "{stderr}"
    );
}

#[test]
fn a_missing_spec_file_is_a_clear_error() {
    let out = gaitgen(&["check", "/nonexistent/spec.toml"]);
    assert_eq!(out.status.code(), Some(1));
    assert!(
        text(&out.stderr).starts_with("error: cannot read /nonexistent/spec.toml"),
        "{}",
        text(&out.stderr)
    );
}

#[test]
fn describe_json_lists_the_resolved_model() {
    let out = gaitgen(&["describe", &default_spec(), "--json", "--height", "1.925"]);
    assert!(out.status.success(), "{}", text(&out.stderr));
    let json: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(json["gravity"], serde_json::json!([0.0, 0.0, -9.81]));
    let segments = json["segments"].as_array().unwrap();
    assert_eq!(segments.len(), 13);
    assert_eq!(segments[0]["name"], "pelvis");
    assert!(segments[0]["parent"].is_null() && segments[0]["joint"].is_null());
    // Topological order: every parent comes before its child.
    for (i, s) in segments.iter().enumerate().skip(1) {
        let parent = s["parent"].as_str().unwrap();
        assert!(
            segments[..i].iter().any(|p| p["name"] == parent),
            "{parent} after {}",
            s["name"]
        );
        let joint = &s["joint"];
        assert_eq!(
            joint["dofs"].as_array().unwrap().len(),
            joint["axes"].as_str().unwrap().len()
        );
        assert_eq!(s["inertia"].as_array().unwrap().len(), 3);
    }
    let dofs = json["dofs"].as_array().unwrap();
    assert_eq!(dofs.len(), 31);
    assert_eq!(dofs[0]["name"], "rollover");
    // The floating pelvis's DOFs are named like any others, with their joint, the base.
    let base: Vec<&str> = dofs[1..7]
        .iter()
        .map(|d| d["name"].as_str().unwrap())
        .collect();
    assert_eq!(
        base,
        [
            "pelvis_tx",
            "pelvis_ty",
            "pelvis_tz",
            "pelvis_tilt",
            "pelvis_list",
            "pelvis_rotation"
        ]
    );
    for (k, d) in dofs[1..7].iter().enumerate() {
        assert_eq!(d["joint"], "ground_pelvis", "{d}");
        let kind = if k < 3 { "translation" } else { "rotation" };
        assert_eq!(d["floating"], kind, "{d}");
    }
    let phases = json["phases"].as_array().unwrap();
    assert_eq!(phases.len(), 5);
    assert_eq!(phases[4]["name"], "floating");
    assert_eq!(json["body"]["height"], 1.925);
    // Scaling by height 1.1: lengths x1.1, so the knee origin (thigh length) too.
    let unscaled: serde_json::Value =
        serde_json::from_slice(&gaitgen(&["describe", &default_spec(), "--json"]).stdout).unwrap();
    let knee_z = |j: &serde_json::Value| {
        j["segments"]
            .as_array()
            .unwrap()
            .iter()
            .find(|s| s["name"] == "right_shank")
            .unwrap()["joint"]["origin"][2]
            .as_f64()
            .unwrap()
    };
    assert!((knee_z(&json) / knee_z(&unscaled) - 1.1).abs() < 1e-12);
}

fn sample_csv() -> String {
    root()
        .join("generated-model/data/sample_cycle.csv")
        .display()
        .to_string()
}

#[test]
fn inverse_writes_every_output_column_with_round_trip_numbers() {
    let output = scratch("out.csv");
    let out = gaitgen(&[
        "inverse",
        &default_spec(),
        "--input",
        &sample_csv(),
        "--output",
        output.to_str().unwrap(),
    ]);
    assert!(out.status.success(), "{}", text(&out.stderr));
    let written = std::fs::read_to_string(&output).unwrap();
    let mut lines = written.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    assert_eq!(&header[..3], &["time", "percent", "phase"]);
    for col in [
        "tau.rollover",
        "tau.right_knee_x",
        "force.right_knee.z",
        "moment.lumbosacral.y",
        "grf.left_foot.z",
        "grm.right_foot.x",
        "cop.left_foot.y",
        "free_moment.right_foot",
    ] {
        assert!(header.contains(&col), "missing {col}");
    }
    // 3 pass-through + 31 tau (25 + the floating pelvis's 6, which the input leaves out: zero)
    // + 12 joints x 6 + 2 feet x 9.
    assert_eq!(header.len(), 3 + 31 + 72 + 18);
    assert_eq!(lines.clone().count(), 100);
    for line in lines {
        for cell in line.split(',').skip(3) {
            let x: f64 = cell.parse().unwrap();
            assert!(x.is_finite());
            assert_eq!(format!("{x:?}"), cell, "not the round-trip form");
        }
    }
}

#[test]
fn inverse_names_the_row_and_column_of_a_bad_cell() {
    let input = scratch("bad_in.csv");
    let sample = std::fs::read_to_string(sample_csv()).unwrap();
    let mut lines: Vec<String> = sample.lines().map(str::to_string).collect();
    let col = lines[0]
        .split(',')
        .position(|h| h == "qd.right_knee_x")
        .unwrap();
    let mut cells: Vec<&str> = lines[4].split(',').collect();
    cells[col] = "fast";
    lines[4] = cells.join(",");
    std::fs::write(&input, lines.join("\n")).unwrap();
    let output = scratch("bad_out.csv");
    let out = gaitgen(&[
        "inverse",
        &default_spec(),
        "--input",
        input.to_str().unwrap(),
        "--output",
        output.to_str().unwrap(),
    ]);
    assert_eq!(out.status.code(), Some(1));
    let stderr = text(&out.stderr);
    assert!(
        stderr.contains("line 5, column `qd.right_knee_x`: `fast` is not a number"),
        "{stderr}"
    );

    let no_col = lines[0].replace("qdd.neck_y", "qdd.neck_why");
    std::fs::write(&input, [no_col.as_str(), lines[1].as_str()].join("\n")).unwrap();
    let out = gaitgen(&[
        "inverse",
        &default_spec(),
        "--input",
        input.to_str().unwrap(),
        "--output",
        output.to_str().unwrap(),
    ]);
    assert!(
        text(&out.stderr).contains("missing column `qdd.neck_y`"),
        "{}",
        text(&out.stderr)
    );

    let mut cells: Vec<&str> = lines[1].split(',').collect();
    cells[col] = "inf";
    let inf = lines[0].clone() + "\n" + &cells.join(",");
    std::fs::write(&input, inf).unwrap();
    let out = gaitgen(&[
        "inverse",
        &default_spec(),
        "--input",
        input.to_str().unwrap(),
        "--output",
        output.to_str().unwrap(),
    ]);
    assert!(
        text(&out.stderr)
            .contains("line 2, column `qd.right_knee_x`: `inf` is not a finite number"),
        "{}",
        text(&out.stderr)
    );
}

#[test]
fn inverse_with_a_phase_checks_the_phase_column_and_needs_sta_in_double_stance() {
    let output = scratch("phase_out.csv");
    let out = gaitgen(&[
        "inverse",
        &default_spec(),
        "--phase",
        "right_single_stance",
        "--input",
        &sample_csv(),
        "--output",
        output.to_str().unwrap(),
    ]);
    assert_eq!(out.status.code(), Some(1));
    assert!(
        text(&out.stderr).contains(
            "line 2, column `phase`: `right_double_stance` disagrees with the phase asked for"
        ),
        "{}",
        text(&out.stderr)
    );
    let out = gaitgen(&[
        "inverse",
        &default_spec(),
        "--phase",
        "walking",
        "--input",
        &sample_csv(),
        "--output",
        output.to_str().unwrap(),
    ]);
    assert!(
        text(&out.stderr).contains("no phase `walking`; the phases are: right_double_stance"),
        "{}",
        text(&out.stderr)
    );

    let input = scratch("no_sta.csv");
    let sample = std::fs::read_to_string(sample_csv()).unwrap();
    let no_sta: String = sample
        .lines()
        .map(|l| l.rsplit_once(',').unwrap().0.to_string() + "\n")
        .collect();
    std::fs::write(&input, no_sta).unwrap();
    let out = gaitgen(&[
        "inverse",
        &default_spec(),
        "--input",
        input.to_str().unwrap(),
        "--output",
        output.to_str().unwrap(),
    ]);
    assert!(
        text(&out.stderr).contains("missing column `sta`"),
        "{}",
        text(&out.stderr)
    );
}

#[test]
fn skeleton_prints_the_shipped_default_model() {
    let out = gaitgen(&["skeleton"]);
    assert!(out.status.success());
    let shipped = std::fs::read_to_string(default_spec()).unwrap();
    assert_eq!(
        text(&out.stdout),
        shipped,
        "regenerate with `cargo run -p gaitgen -- skeleton -o generated-model/skeleton.toml`"
    );
    let out = gaitgen(&["skeleton", "--sex", "robot"]);
    assert_eq!(out.status.code(), Some(1));
}

#[test]
fn generate_writes_the_code_and_prints_operation_counts() {
    let file = scratch("model.rs");
    let out = gaitgen(&[
        "generate",
        &default_spec(),
        "-o",
        file.to_str().unwrap(),
        "--stats",
    ]);
    assert!(out.status.success(), "{}", text(&out.stderr));
    let stats = text(&out.stdout);
    let rows: Vec<&str> = stats.lines().collect();
    // Each phase function, then each vector-Jacobian product.
    assert_eq!(rows.len(), 10, "{stats}");
    assert!(rows[0].split_whitespace().eq([
        "function", "add", "sub", "mul", "div", "neg", "sin_cos", "total"
    ]));
    for (row, phase) in rows[1..].iter().zip([
        "right_double_stance",
        "right_single_stance",
        "left_double_stance",
        "left_single_stance",
        "floating",
        "right_double_stance_vjp",
        "right_single_stance_vjp",
        "left_double_stance_vjp",
        "left_single_stance_vjp",
    ]) {
        let cells: Vec<&str> = row.split_whitespace().collect();
        assert_eq!(cells[0], phase);
        let n: Vec<usize> = cells[1..].iter().map(|c| c.parse().unwrap()).collect();
        assert_eq!(n[..6].iter().sum::<usize>(), n[6], "{row}");
        // One sin_cos per angle: the stance phases' 25 (rollover included); the floating
        // phase's 24 joint angles and its base's 3 rotations.
        let angles = if phase.starts_with("floating") {
            27
        } else {
            25
        };
        assert_eq!(n[5], angles, "one sin_cos per angle: {row}");
    }
    let code = std::fs::read_to_string(&file).unwrap();
    assert!(
        code.starts_with("// Generated by gaitgen "),
        "{}",
        &code[..80]
    );
    assert!(code.contains("pub fn right_single_stance<S: Scalar>("));
    let again = gaitgen(&["generate", &default_spec()]);
    assert_eq!(
        text(&again.stdout),
        code,
        "stdout and -o give the same code"
    );
    let bad = gaitgen(&["generate", "/nonexistent.toml"]);
    assert_eq!(bad.status.code(), Some(1));
}

/// The default model, as `gaitgen fit` and `gaitgen cycle` use it without a spec.
fn default_model() -> gaitgen::Model {
    let text = gaitgen::anthropometry::default_skeleton_toml(
        gaitgen::anthropometry::Sex::Male,
        75.0,
        1.75,
    )
    .unwrap();
    gaitgen::load_spec("skeleton.toml", &text).unwrap()
}

/// `samples` evenly spaced samples of the default cycle as `gaitgen fit` reads them: `time`,
/// a numeric column `frame` and a text column `note` that are not the model's, every joint DOF
/// of both sides, and both feet's ground angles.
fn default_cycle_csv(samples: usize) -> (gaitgen::cycle::Cycle, String) {
    let model = default_model();
    let (cycle, motion) = gaitgen::cycle::default_cycle(&model).unwrap();
    // Not the floating base's DOFs, idle in a cycle.
    let base: Vec<usize> = model.floating.iter().flat_map(|b| b.dofs()).collect();
    let dofs: Vec<usize> = (0..model.dofs.len())
        .filter(|&d| d != model.rollover.dof && !base.contains(&d))
        .collect();
    let mut csv = String::from("time,frame");
    for &d in &dofs {
        csv.push(',');
        csv.push_str(&model.dofs[d].name);
    }
    csv.push_str(",ground_angle.right_foot,ground_angle.left_foot,note\n");
    let n = model.dofs.len();
    let (mut q, mut qd, mut qdd) = (vec![0.0; n], vec![0.0; n], vec![0.0; n]);
    for i in 0..samples {
        let t = i as f64 / samples as f64 * cycle.period;
        motion.state(t, &mut q, &mut qd, &mut qdd);
        let mut row = vec![format!("{t:?}"), i.to_string()];
        row.extend(dofs.iter().map(|&d| format!("{:?}", q[d])));
        row.extend(motion.ground.iter().map(|g| format!("{:?}", g.at(t).q)));
        row.push("walking".into());
        csv.push_str(&row.join(","));
        csv.push('\n');
    }
    (cycle, csv)
}

fn assert_same_series(name: &str, a: &gaitgen::cycle::Series, b: &gaitgen::cycle::Series) {
    let close = |x: f64, y: f64| (x - y).abs() < 1e-9;
    assert!(close(a.a0, b.a0), "{name}: a0 {} vs {}", a.a0, b.a0);
    let order = a.order().max(b.order());
    let at = |v: &[f64], k: usize| v.get(k).copied().unwrap_or(0.0);
    for k in 0..order {
        assert!(
            close(at(&a.a, k), at(&b.a, k)) && close(at(&a.b, k), at(&b.b, k)),
            "{name}: harmonic {}: {a:?} vs {b:?}",
            k + 1
        );
    }
}

#[test]
fn fit_recovers_the_series_of_sampled_default_cycle() {
    let (original, csv) = default_cycle_csv(50);
    let input = scratch("fit_in.csv");
    std::fs::write(&input, csv).unwrap();
    let output = scratch("fit_out.toml");
    let out = gaitgen(&[
        "fit",
        input.to_str().unwrap(),
        "-o",
        output.to_str().unwrap(),
        "--symmetric",
    ]);
    assert!(out.status.success(), "{}", text(&out.stderr));
    let stdout = text(&out.stdout);
    // One RMS line per series, each ~0 (the samples are of order-5 series).
    let rms: Vec<(&str, f64)> = stdout
        .lines()
        .filter(|l| l.starts_with("  "))
        .map(|l| {
            let mut cells = l.split_whitespace();
            let name = cells.next().unwrap();
            (name, cells.next().unwrap().parse().unwrap())
        })
        .collect();
    assert_eq!(
        rms.len(),
        original.dofs.len() + original.ground_angles.len(),
        "{stdout}"
    );
    for (name, r) in &rms {
        assert!(*r < 1e-6, "{name}: {r} deg\n{stdout}");
    }
    assert!(rms.iter().any(|(n, _)| *n == "ground_angle.right_foot"));
    assert!(
        stdout.contains("unused columns: frame, ground_angle.left_foot, note"),
        "{stdout}"
    );

    let written = std::fs::read_to_string(&output).unwrap();
    assert!(
        written.starts_with("# Fitted by `gaitgen fit`"),
        "{written}"
    );
    assert!(written.contains("#   right_knee_x: 0.0000\n"), "{written}");
    let (fitted, _) = gaitgen::cycle::Cycle::from_toml("fit_out.toml", &written).unwrap();
    assert!((fitted.period - original.period).abs() < 1e-9);
    assert_eq!(fitted.events, original.events);
    assert!(fitted.symmetric);
    assert_eq!(fitted.dofs.len(), original.dofs.len());
    for (name, series) in &original.dofs {
        let got = fitted
            .dof(name)
            .unwrap_or_else(|| panic!("no series `{name}`"));
        assert_same_series(name, got, series);
    }
    assert_eq!(fitted.ground_angles.len(), 1);
    assert_same_series(
        "right_foot",
        fitted.ground_angle("right_foot").unwrap(),
        original.ground_angle("right_foot").unwrap(),
    );

    // The written cycle runs.
    let dir = scratch("fit_cycle_out");
    let out = gaitgen(&[
        "cycle",
        "--cycle",
        output.to_str().unwrap(),
        "-o",
        dir.to_str().unwrap(),
        "--samples",
        "20",
    ]);
    assert!(out.status.success(), "{}", text(&out.stderr));
}

#[test]
fn fit_without_output_prints_the_cycle_with_its_residuals() {
    let (_, csv) = default_cycle_csv(50);
    let input = scratch("fit_stdout.csv");
    std::fs::write(&input, csv).unwrap();
    // Both sides fitted on their own, with the period given.
    let out = gaitgen(&[
        "fit",
        input.to_str().unwrap(),
        "--period",
        "1.1",
        "--order",
        "6",
    ]);
    assert!(out.status.success(), "{}", text(&out.stderr));
    let toml = text(&out.stdout);
    let (fitted, _) = gaitgen::cycle::Cycle::from_toml("stdout", &toml).unwrap();
    assert!(!fitted.symmetric);
    assert_eq!(fitted.period, 1.1);
    assert_eq!(fitted.dofs.len(), 24);
    assert_eq!(fitted.ground_angles.len(), 2);
    assert!(fitted.dofs.iter().all(|(_, s)| s.order() == 6));
    let rms: Vec<f64> = toml
        .lines()
        .filter_map(|l| l.strip_prefix("#   "))
        .map(|l| l.rsplit_once(": ").unwrap().1.parse().unwrap())
        .collect();
    assert_eq!(rms.len(), 26, "{toml}");
    assert!(rms.iter().all(|&r| r < 1e-6), "{toml}");
    assert!(toml.contains("# Unused columns: frame, note\n"), "{toml}");
}

#[test]
fn fit_reports_bad_input_with_the_file_line_and_column() {
    let (_, csv) = default_cycle_csv(20);
    let lines: Vec<&str> = csv.lines().collect();
    let input = scratch("fit_bad.csv");
    let shown = input.display().to_string();
    let fit = |content: &str, extra: &[&str]| {
        std::fs::write(&input, content).unwrap();
        let mut args = vec!["fit", input.to_str().unwrap()];
        args.extend_from_slice(extra);
        let out = gaitgen(&args);
        assert_eq!(out.status.code(), Some(1), "{}", text(&out.stdout));
        assert!(out.stdout.is_empty());
        text(&out.stderr)
    };

    let no_time = csv.replacen("time,", "t,", 1);
    let stderr = fit(&no_time, &[]);
    assert!(
        stderr.starts_with(&format!("error: {shown}: missing column `time`")),
        "{stderr}"
    );

    let col = lines[0]
        .split(',')
        .position(|h| h == "right_knee_x")
        .unwrap();
    let mut bad: Vec<String> = lines.iter().map(|l| l.to_string()).collect();
    let mut cells: Vec<&str> = lines[3].split(',').collect();
    cells[col] = "fast";
    bad[3] = cells.join(",");
    let stderr = fit(&bad.join("\n"), &[]);
    assert!(
        stderr.contains(&format!(
            "{shown}: line 4, column `right_knee_x`: `fast` is not a number"
        )),
        "{stderr}"
    );

    let no_dof = csv.replacen(",neck_y,", ",neck_why,", 1);
    let stderr = fit(&no_dof, &[]);
    assert!(
        stderr.contains(&format!("{shown}: no column for DOF `neck_y`")),
        "{stderr}"
    );

    let stderr = fit(&csv, &["--events", "0.5,0.12,0.62"]);
    assert!(
        stderr.contains("--events `0.5,0.12,0.62`: gait events must satisfy"),
        "{stderr}"
    );

    let stderr = fit(&csv, &["--close-yaw", "right_ankel_z"]);
    assert!(
        stderr.contains(
            "the default model has no DOF `right_ankel_z`; did you mean `right_ankle_z`?"
        ),
        "{stderr}"
    );

    let out = gaitgen(&["fit", "/nonexistent/angles.csv"]);
    assert_eq!(out.status.code(), Some(1));
    assert!(
        text(&out.stderr).starts_with("error: cannot read /nonexistent/angles.csv"),
        "{}",
        text(&out.stderr)
    );
}

#[test]
fn cycle_runs_the_default_cycle_and_writes_csv_and_plots() {
    let dir = scratch("cycle_out");
    let out = gaitgen(&["cycle", "-o", dir.to_str().unwrap()]);
    assert!(out.status.success(), "{}", text(&out.stderr));
    let stdout = text(&out.stdout);
    assert!(
        stdout.contains("cycle gaitgen/src/cycle/default_cycle.toml: period 1.1 s"),
        "{stdout}"
    );
    assert!(stdout.contains("consistency at heel strike"), "{stdout}");
    assert!(stdout.contains("us per cycle of 100 samples"), "{stdout}");
    let csv = std::fs::read_to_string(dir.join("cycle.csv")).unwrap();
    assert_eq!(csv.lines().count(), 101);
    assert!(csv.starts_with("time,percent,phase,q."), "{}", &csv[..60]);
    for name in [
        "cycle.csv",
        "joint_angles.svg",
        "joint_moments.svg",
        "ground_reactions.svg",
    ] {
        let path = dir.join(name);
        assert!(
            stdout.contains(&format!("wrote {}\n", path.display())),
            "{stdout}"
        );
        if name.ends_with(".svg") {
            assert!(std::fs::read_to_string(&path).unwrap().contains("<svg"));
        }
    }
}

#[test]
fn cycle_reports_a_bad_cycle_file_with_its_place() {
    let bad_text =
        gaitgen::cycle::DEFAULT_CYCLE_TOML.replacen("\nright_knee_x = ", "\nright_kne_x = ", 1);
    assert_ne!(bad_text, gaitgen::cycle::DEFAULT_CYCLE_TOML);
    let file = scratch("BAD.toml");
    std::fs::write(&file, &bad_text).unwrap();
    let line = bad_text
        .lines()
        .position(|l| l.starts_with("right_kne_x = "))
        .unwrap()
        + 1;
    let dir = scratch("bad_cycle_out");
    let out = gaitgen(&[
        "cycle",
        &default_spec(),
        "--cycle",
        file.to_str().unwrap(),
        "-o",
        dir.to_str().unwrap(),
    ]);
    assert_eq!(out.status.code(), Some(1));
    assert!(out.stdout.is_empty(), "{}", text(&out.stdout));
    let stderr = text(&out.stderr);
    assert!(
        stderr.contains(&format!(
            "error: {}:{line}:1: the model has no DOF `right_kne_x`",
            file.display()
        )),
        "{stderr}"
    );
    assert!(
        stderr.contains("= hint: did you mean `right_knee_x`?"),
        "{stderr}"
    );
    assert!(
        stderr.contains("the cycle gives no series for DOF: `right_knee_x`\n"),
        "{stderr}"
    );
    assert!(!dir.exists());

    let out = gaitgen(&["cycle", "--cycle", "/nonexistent/cycle.toml"]);
    assert_eq!(out.status.code(), Some(1));
    assert!(
        text(&out.stderr).starts_with("error: cannot read /nonexistent/cycle.toml"),
        "{}",
        text(&out.stderr)
    );
    let out = gaitgen(&["cycle", "--samples", "1"]);
    assert_eq!(out.status.code(), Some(1));
}

#[test]
fn predict_writes_the_predicted_cycle_and_its_plots() {
    // From the shipped prediction (feasible), one outer iteration keeps it a prediction.
    let dir = scratch("predict_out");
    let start = root().join("docs/predicted_cycle.toml");
    let out = gaitgen(&[
        "predict",
        "--speed",
        "1.1",
        "--stride",
        "1.2",
        "--from",
        start.to_str().unwrap(),
        "--iterations",
        "1",
        "--time-limit",
        "3",
        "-o",
        dir.to_str().unwrap(),
    ]);
    assert!(out.status.success(), "{}", text(&out.stderr));
    let stdout = text(&out.stdout);
    assert!(
        stdout.starts_with(
            &format!(
                "predicting a cycle of model `salehi2017` (the default model) at 1.1 m/s, stride 1.2 m, from {}\n",
                start.display()
            )
        ),
        "{stdout}"
    );
    assert!(
        stdout.contains("largest constraint violation: "),
        "{stdout}"
    );
    assert!(
        stdout.contains("effort of the default cycle at 1.1 m/s"),
        "{stdout}"
    );
    let model = gaitgen::load_spec_file(default_spec()).unwrap();
    let path = dir.join("predicted_cycle.toml");
    let text_of = std::fs::read_to_string(&path).unwrap();
    let (cycle, _) = gaitgen::cycle::load("predicted", &text_of, &model).unwrap();
    assert!((cycle.period - 1.2 / 1.1).abs() < 1e-12);
    assert!(cycle.symmetric);
    for name in ["cycle.csv", "joint_angles.svg", "ground_reactions.svg"] {
        assert!(
            stdout.contains(&format!("wrote {}\n", dir.join(name).display())),
            "{stdout}"
        );
    }
}

#[test]
fn predict_reports_bad_targets_and_starts() {
    let out = gaitgen(&["predict", "--speed=-1", "--time-limit", "1"]);
    assert_eq!(out.status.code(), Some(1));
    let stderr = text(&out.stderr);
    assert!(
        stderr.contains("--speed must be from 0.1 to 5, not -1"),
        "{stderr}"
    );
    let out = gaitgen(&["predict", "--from", "/no/such/cycle.toml"]);
    assert_eq!(out.status.code(), Some(1));
    assert!(
        text(&out.stderr).contains("cannot read /no/such/cycle.toml"),
        "{}",
        text(&out.stderr)
    );
    let out = gaitgen(&["predict", "--time-limit", "0"]);
    assert_eq!(out.status.code(), Some(1));
    assert!(text(&out.stderr).contains("--time-limit must be a positive number of seconds"));
}
