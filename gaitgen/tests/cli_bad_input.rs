//! Bad input to the `gaitgen` command never costs the user: sizes and numbers out of range are
//! errors with their place, outputs are checked before the work, inputs are never overwritten,
//! a failed prediction is a failure, and the messages say what is wrong.

mod common;

use common::{default_spec, gaitgen, root, scratch, text};

fn fails_with(args: &[&str], expected: &str) -> String {
    let out = gaitgen(args);
    let stderr = text(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{args:?}: {stderr}");
    assert!(stderr.contains(expected), "{args:?}: {stderr}");
    stderr
}

#[test]
fn sample_counts_out_of_range_are_errors_not_panics() {
    let dir = scratch("samples");
    let dir = dir.to_str().unwrap();
    for n in ["18446744073709551615", "4294967296", "100001", "1"] {
        fails_with(
            &["cycle", "--samples", n, "-o", dir],
            "--samples must be from 2 to 100000",
        );
        fails_with(
            &["predict", "--samples", n, "-o", dir],
            "--samples must be from 4 to 10000",
        );
    }
}

#[test]
fn negative_body_numbers_are_read_as_numbers() {
    let stderr = fails_with(&["check", &default_spec(), "--mass", "-75"], "body mass");
    assert!(!stderr.contains("unexpected argument"), "{stderr}");
    fails_with(&["skeleton", "--height", "-1.7"], "height");
}

#[test]
fn counts_of_one_are_singular() {
    let pendulum = root().join("tests/models/pendulum.toml");
    let out = gaitgen(&["check", pendulum.to_str().unwrap()]);
    let stdout = text(&out.stdout);
    assert!(out.status.success(), "{}", text(&out.stderr));
    assert!(
        stdout.contains("1 segment, 1 DOF, 1 phase (1 single stance, 0 double stance)"),
        "{stdout}"
    );
}

#[test]
fn the_default_cycle_on_another_model_says_to_give_a_cycle() {
    let pendulum = root().join("tests/models/pendulum.toml");
    let dir = scratch("other-model");
    let stderr = fails_with(
        &[
            "cycle",
            pendulum.to_str().unwrap(),
            "-o",
            dir.to_str().unwrap(),
        ],
        "the embedded default cycle does not fit this model",
    );
    assert!(stderr.contains("--cycle FILE"), "{stderr}");
    assert!(!stderr.contains("default_cycle.toml:"), "{stderr}");
    assert_eq!(stderr.lines().count(), 1, "{stderr}");
}

#[test]
fn a_cycle_with_too_few_samples_prints_no_infinite_clearance() {
    let dir = scratch("two-samples");
    let out = gaitgen(&["cycle", "--samples", "2", "-o", dir.to_str().unwrap()]);
    let stdout = text(&out.stdout);
    assert!(out.status.success(), "{}", text(&out.stderr));
    assert!(!stdout.contains("inf"), "{stdout}");
    let csv = std::fs::read_to_string(dir.join("cycle.csv")).unwrap();
    assert!(!csv.contains("inf") && !csv.contains("NaN"), "{csv}");
}

/// The default cycle file with one line replaced.
fn default_cycle_with(from: &str, to: &str) -> String {
    let path = root().join("gaitgen/src/cycle/default_cycle.toml");
    let good = std::fs::read_to_string(path).unwrap();
    let bad = good.replacen(from, to, 1);
    assert_ne!(bad, good, "`{from}` is not in the default cycle");
    bad
}

#[test]
fn cycle_files_with_numbers_out_of_range_are_errors_at_their_place() {
    let dir = scratch("cycle-numbers");
    std::fs::create_dir_all(&dir).unwrap();
    let coefficient = {
        let good =
            std::fs::read_to_string(root().join("gaitgen/src/cycle/default_cycle.toml")).unwrap();
        let at = good.find("a0 = ").expect("a series") + "a0 = ".len();
        let end = at + good[at..].find([',', ' ', '}']).unwrap();
        format!("{}1e308{}", &good[..at], &good[end..])
    };
    for (text_in, expected) in [
        (
            default_cycle_with("period = 1.1", "period = 1e-300"),
            ":29:10: the period must be from 0.1 to 100 seconds",
        ),
        (
            coefficient,
            "has the coefficient 1e308; coefficients are angles in rad, at most 10",
        ),
    ] {
        let file = dir.join("bad.toml");
        std::fs::write(&file, &text_in).unwrap();
        let out_dir = dir.join("out");
        let stderr = fails_with(
            &[
                "cycle",
                "--cycle",
                file.to_str().unwrap(),
                "-o",
                out_dir.to_str().unwrap(),
            ],
            expected,
        );
        assert!(stderr.contains(&format!("{}:", file.display())), "{stderr}");
        assert!(!out_dir.join("cycle.csv").exists());
    }
}

#[test]
fn fit_refuses_a_period_out_of_range_and_times_out_of_order() {
    let input = scratch("fit-times.csv");
    std::fs::write(
        &input,
        "time,right_hip_x\n0.0,0.1\n0.02,0.2\n0.02,0.3\n0.04,0.2\n",
    )
    .unwrap();
    fails_with(
        &["fit", input.to_str().unwrap(), "--period", "1e-300"],
        "--period: the period must be from 0.1 to 100 seconds",
    );
    fails_with(
        &["fit", input.to_str().unwrap()],
        "line 4, column `time`: `0.02` is not after the time 0.02 of line 3",
    );
    // A stray quote would swallow the rows after it.
    std::fs::write(
        &input,
        "time,right_hip_x,note\n0.0,0.1,ok\n0.02,0.2,\"copied\n0.04,0.3,ok\n0.06,0.2,ok\n",
    )
    .unwrap();
    fails_with(&["fit", input.to_str().unwrap()], "line 3");
}

/// The default cycle's angles as `gaitgen fit` reads them (`time` and a column per DOF), with
/// `edit(row, column, value)` applied to each cell.
fn sampled_angles(dir: &std::path::Path, edit: impl Fn(usize, &str, f64) -> f64) -> String {
    let out = gaitgen(&["cycle", "-o", dir.to_str().unwrap()]);
    assert!(out.status.success(), "{}", text(&out.stderr));
    let csv = std::fs::read_to_string(dir.join("cycle.csv")).unwrap();
    let mut lines = csv.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    let keep: Vec<(usize, String)> = header
        .iter()
        .enumerate()
        .filter_map(|(i, h)| match *h {
            "time" => Some((i, "time".to_string())),
            h => h.strip_prefix("q.").map(|n| (i, n.to_string())),
        })
        .collect();
    let mut text = keep
        .iter()
        .map(|(_, n)| n.as_str())
        .collect::<Vec<_>>()
        .join(",");
    text.push('\n');
    for (row, line) in lines.enumerate() {
        let cells: Vec<&str> = line.split(',').collect();
        let values: Vec<String> = keep
            .iter()
            .map(|(i, n)| format!("{:e}", edit(row, n, cells[*i].parse::<f64>().unwrap())))
            .collect();
        text.push_str(&values.join(","));
        text.push('\n');
    }
    text
}

#[test]
fn fit_writes_no_cycle_the_cycle_file_refuses() {
    let dir = scratch("fit-range");
    std::fs::create_dir_all(&dir).unwrap();
    let output = dir.join("fitted.toml");
    let output_s = output.to_str().unwrap();
    // As sampled, the angles fit and the file reads back.
    let plain = dir.join("plain.csv");
    std::fs::write(&plain, sampled_angles(&dir.join("a"), |_, _, x| x)).unwrap();
    let out = gaitgen(&["fit", plain.to_str().unwrap(), "-o", output_s]);
    assert!(out.status.success(), "{}", text(&out.stderr));
    let out = gaitgen(&[
        "cycle",
        "--cycle",
        output_s,
        "-o",
        dir.join("b").to_str().unwrap(),
    ]);
    assert!(out.status.success(), "{}", text(&out.stderr));
    std::fs::remove_file(&output).unwrap();
    // An angle of 1e300 rad, and times in picoseconds (the period derived from them).
    let huge = dir.join("huge.csv");
    let edited = sampled_angles(&dir.join("c"), |row, name, x| {
        if row == 6 && name == "left_hip_y" {
            1e300
        } else {
            x
        }
    });
    std::fs::write(&huge, edited).unwrap();
    fails_with(
        &["fit", huge.to_str().unwrap(), "-o", output_s],
        "nothing was written",
    );
    let tiny = dir.join("tiny.csv");
    let edited = sampled_angles(
        &dir.join("d"),
        |_, name, x| {
            if name == "time" { x * 1e-12 } else { x }
        },
    );
    std::fs::write(&tiny, edited).unwrap();
    let e = fails_with(
        &["fit", tiny.to_str().unwrap(), "-o", output_s],
        "the period",
    );
    assert!(e.contains("Nothing was written"), "{e}");
    assert!(!output.exists());
}

#[test]
fn no_command_overwrites_its_input() {
    let dir = scratch("clobber");
    std::fs::create_dir_all(&dir).unwrap();
    let spec = dir.join("spec.toml");
    let original = std::fs::read_to_string(default_spec()).unwrap();
    std::fs::write(&spec, &original).unwrap();
    let spec_s = spec.to_str().unwrap();
    fails_with(&["generate", spec_s, "-o", spec_s], "would replace it");
    assert_eq!(std::fs::read_to_string(&spec).unwrap(), original);

    let input = dir.join("angles.csv");
    let csv = "time,right_hip_x\n0.0,0.1\n0.5,0.2\n";
    std::fs::write(&input, csv).unwrap();
    let input_s = input.to_str().unwrap();
    fails_with(&["fit", input_s, "-o", input_s], "would replace it");
    assert_eq!(std::fs::read_to_string(&input).unwrap(), csv);

    // An input in the output folder under the name of a file the command writes there: a
    // reference `states.sto` (as the README suggests, an earlier run's), a device file, a
    // prediction's starting cycle, a spec named like the sampled cycle.
    let folder = dir.join("out");
    std::fs::create_dir_all(&folder).unwrap();
    let folder_s = folder.to_str().unwrap();
    let named = |name: &str, contents: &str| {
        let path = folder.join(name);
        std::fs::write(&path, contents).unwrap();
        path.to_str().unwrap().to_string()
    };
    let states = named("states.sto", "reference");
    fails_with(
        &["track", "--reference", &states, "-o", folder_s],
        "would replace the input",
    );
    let device = named("tracking.csv", "device");
    fails_with(
        &["track", "--orthosis", &device, "-o", folder_s],
        "choose another folder with -o",
    );
    let start = named("unconverged_cycle.toml", "start");
    fails_with(
        &["predict", "--from", &start, "-o", folder_s],
        "would replace the input",
    );
    let cycle_spec = named("cycle.csv", &original);
    fails_with(
        &["cycle", &cycle_spec, "-o", folder_s],
        "would replace the input",
    );
    for (path, contents) in [
        (&states, "reference"),
        (&device, "device"),
        (&start, "start"),
        (&cycle_spec, original.as_str()),
    ] {
        assert_eq!(&std::fs::read_to_string(path).unwrap(), contents);
    }
    assert_eq!(
        std::fs::read_dir(&folder).unwrap().count(),
        4,
        "nothing written"
    );
}

#[cfg(unix)]
#[test]
fn an_output_that_is_a_pipe_is_refused_and_a_link_is_written_through() {
    let dir = scratch("special");
    std::fs::create_dir_all(&dir).unwrap();
    let spec = default_spec();
    let spec = spec.as_str();
    let pipe = dir.join("pipe.rs");
    let made = std::process::Command::new("mkfifo").arg(&pipe).status();
    if made.is_ok_and(|s| s.success()) {
        fails_with(
            &["generate", spec, "-o", pipe.to_str().unwrap()],
            "is not a regular file",
        );
        use std::os::unix::fs::FileTypeExt;
        assert!(
            std::fs::symlink_metadata(&pipe)
                .unwrap()
                .file_type()
                .is_fifo()
        );
    }
    let target = dir.join("target.rs");
    std::fs::write(&target, "old").unwrap();
    let link = dir.join("link.rs");
    std::os::unix::fs::symlink(&target, &link).unwrap();
    let out = gaitgen(&["generate", spec, "-o", link.to_str().unwrap()]);
    assert!(out.status.success(), "{}", text(&out.stderr));
    assert!(
        std::fs::symlink_metadata(&link)
            .unwrap()
            .file_type()
            .is_symlink()
    );
    assert!(std::fs::read_to_string(&target).unwrap().contains("pub fn"));
}

#[test]
fn predict_checks_its_output_folder_before_solving() {
    let file = scratch("afile");
    std::fs::write(&file, "keep").unwrap();
    let out = gaitgen(&[
        "predict",
        "-o",
        file.to_str().unwrap(),
        "--time-limit",
        "600",
    ]);
    assert_eq!(out.status.code(), Some(1));
    let stderr = text(&out.stderr);
    assert!(stderr.contains("is a file"), "{stderr}");
    assert!(
        text(&out.stdout).is_empty(),
        "it started: {}",
        text(&out.stdout)
    );
    assert_eq!(std::fs::read_to_string(&file).unwrap(), "keep");
}

#[test]
fn predict_refuses_targets_out_of_range() {
    let dir = scratch("targets");
    let dir = dir.to_str().unwrap();
    fails_with(
        &["predict", "--speed", "1e9", "-o", dir],
        "--speed must be from 0.1 to 5",
    );
    fails_with(
        &["predict", "--stride", "-1", "-o", dir],
        "--stride must be from 0.1 to 4",
    );
}

#[test]
fn a_failed_prediction_is_a_failure_and_saves_no_prediction() {
    let dir = scratch("failed-prediction");
    let _ = std::fs::remove_dir_all(&dir);
    // One outer iteration from standing cannot meet the constraints.
    let out = gaitgen(&[
        "predict",
        "--iterations",
        "1",
        "--samples",
        "20",
        "--time-limit",
        "3",
        "-o",
        dir.to_str().unwrap(),
    ]);
    let stderr = text(&out.stderr);
    assert_eq!(
        out.status.code(),
        Some(1),
        "{}\n{stderr}",
        text(&out.stdout)
    );
    assert!(stderr.contains("the prediction failed"), "{stderr}");
    assert!(!dir.join("predicted_cycle.toml").exists());
    let saved = std::fs::read_to_string(dir.join("unconverged_cycle.toml")).unwrap();
    assert!(saved.contains("NOT a prediction"), "{saved}");
}

#[test]
fn predict_refuses_bad_tracking_before_solving() {
    let dir = scratch("bad-tracking");
    let dir = dir.to_str().unwrap();
    let csv = std::env::temp_dir().join("gaitgen-bad-tracking.csv");
    std::fs::write(&csv, "percent,right_kne_x\n0,0\n50,1\n").unwrap();
    let csv = csv.to_str().unwrap().to_string();
    for (args, why) in [
        (
            vec!["--track-weight", "0.1"],
            "--track-weight 0.1 needs --track normative or --track FILE.csv".to_string(),
        ),
        (
            vec!["--track", "normative", "--track-weight", "-1"],
            "--track-weight must be a finite number of at least 0, not -1".to_string(),
        ),
        (
            vec!["--track", "/no/such/curves.csv"],
            "--track: cannot read /no/such/curves.csv".to_string(),
        ),
        (
            vec!["--track", &csv],
            format!("{csv}: line 1, column 2: `right_kne_x` is neither a DOF"),
        ),
    ] {
        let mut all = vec!["predict", "--time-limit", "1", "-o", dir];
        all.extend(args);
        let out = gaitgen(&all);
        assert_eq!(out.status.code(), Some(1));
        let stderr = text(&out.stderr);
        assert!(stderr.contains(&why), "{all:?}: {stderr}");
    }
}
