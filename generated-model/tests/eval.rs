//! The `eval` binary has the interface of `gaitgen inverse`: the same arguments (clap), the same
//! checks, and the same bytes out, the sign of zero included, on the shipped sample and on random
//! states of every phase at STA 0, 1 and in between.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

use clap::Parser;
use gaitgen::dynamics::{Input, Reference};
use gaitgen::table::{output_columns, output_values, read_input};

const SAMPLE: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/data/sample_cycle.csv");

fn scratch(test: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("gaitgen-eval-test-{}-{test}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

fn eval(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_eval"))
        .args(args)
        .output()
        .unwrap()
}

fn text(bytes: &[u8]) -> String {
    String::from_utf8_lossy(bytes).into_owned()
}

fn eval_file(input: &Path, output: &Path) -> Output {
    eval(&[
        "--input",
        input.to_str().unwrap(),
        "--output",
        output.to_str().unwrap(),
    ])
}

/// `gaitgen inverse` on the shipped skeleton, in this process.
fn gaitgen_inverse(input: &Path, output: &Path) {
    let cli = gaitgen::cli::Cli::try_parse_from([
        "gaitgen",
        "inverse",
        generated_model::SKELETON_PATH,
        "--input",
        input.to_str().unwrap(),
        "--output",
        output.to_str().unwrap(),
    ])
    .unwrap();
    gaitgen::cli::run(cli, &mut Vec::new()).unwrap_or_else(|e| panic!("{e}"));
}

/// Both tools on `input`; their outputs must be the same bytes.
fn same_bytes(dir: &Path, input: &Path) -> usize {
    let (by_eval, by_inverse) = (dir.join("eval.csv"), dir.join("inverse.csv"));
    let run = eval_file(input, &by_eval);
    assert!(run.status.success(), "{}", text(&run.stderr));
    gaitgen_inverse(input, &by_inverse);
    let (a, b) = (
        std::fs::read_to_string(&by_eval).unwrap(),
        std::fs::read_to_string(&by_inverse).unwrap(),
    );
    let header: Vec<&str> = a.lines().next().unwrap().split(',').collect();
    for (k, (la, lb)) in a.lines().zip(b.lines()).enumerate() {
        for (c, (x, y)) in la.split(',').zip(lb.split(',')).enumerate() {
            assert_eq!(x, y, "line {}, column `{}`", k + 1, header[c]);
        }
    }
    assert_eq!(a, b);
    a.lines().count() - 1
}

#[test]
fn eval_writes_what_the_reference_computes() {
    let dir = scratch("reference");
    let output = dir.join("out.csv");
    let run = eval_file(Path::new(SAMPLE), &output);
    assert!(run.status.success(), "{}", text(&run.stderr));

    let model = generated_model::model().unwrap();
    let table = read_input(&model, None, std::fs::File::open(SAMPLE).unwrap()).unwrap();
    let written = std::fs::read_to_string(&output).unwrap();
    let mut lines = written.lines();
    let header: Vec<String> = lines
        .next()
        .unwrap()
        .split(',')
        .map(str::to_string)
        .collect();
    let expected: Vec<String> = table
        .passthrough_names
        .iter()
        .cloned()
        .chain(output_columns(&model))
        .collect();
    assert_eq!(header, expected);
    let mut reference = Reference::new(&model);
    let mut values = Vec::new();
    let mut rows = 0;
    for (line, row) in lines.zip(&table.rows) {
        let out = reference
            .solve(
                row.phase,
                &Input {
                    q: &row.q,
                    qd: &row.qd,
                    qdd: &row.qdd,
                    sta: row.sta,
                    external: None,
                },
            )
            .unwrap();
        output_values(&model, out, &mut values);
        let cells: Vec<f64> = line
            .split(',')
            .skip(table.passthrough_names.len())
            .map(|c| c.parse().unwrap())
            .collect();
        assert_eq!(cells.len(), values.len());
        for (c, v) in cells.iter().zip(&values) {
            // The same number; a zero is written `0.0` whatever its sign.
            assert!(
                c == v && c.to_bits() != (-0.0f64).to_bits(),
                "line {}: {c} vs {v}",
                row.line
            );
        }
        rows += 1;
    }
    assert_eq!(rows, 100);

    let bad = eval(&[
        "--phase",
        "flying",
        "--input",
        SAMPLE,
        "--output",
        output.to_str().unwrap(),
    ]);
    assert_eq!(bad.status.code(), Some(1));
    assert!(text(&bad.stderr).contains("no phase `flying`; the phases are: right_double_stance"));
}

#[test]
fn eval_and_inverse_write_the_same_bytes_on_the_sample() {
    let dir = scratch("sample");
    assert_eq!(same_bytes(&dir, Path::new(SAMPLE)), 100);
}

#[test]
fn eval_and_inverse_write_the_same_bytes_on_random_states_of_every_phase() {
    let model = generated_model::model().unwrap();
    let mut seed = 0x2545_f491_4f6c_dd1du64;
    let mut uniform = |a: f64, b: f64| {
        seed ^= seed << 13;
        seed ^= seed >> 7;
        seed ^= seed << 17;
        a + (b - a) * ((seed >> 11) as f64 / (1u64 << 53) as f64)
    };
    let dofs: Vec<&str> = model.dofs.iter().map(|d| d.name.as_str()).collect();
    let mut csv = String::from("phase,sta");
    for prefix in ["q", "qd", "qdd"] {
        for d in &dofs {
            csv += &format!(",{prefix}.{d}");
        }
    }
    csv.push('\n');
    let mut rows = 0;
    for phase in generated_model::PHASE_NAMES {
        for k in 0..60 {
            let sta = [0.0, 1.0, uniform(0.0, 1.0)][k % 3];
            csv += &format!("{phase},{sta:?}");
            for (lo, hi) in [(-1.2, 1.2), (-4.0, 4.0), (-30.0, 30.0)] {
                for _ in &dofs {
                    csv += &format!(",{:?}", uniform(lo, hi));
                }
            }
            csv.push('\n');
            rows += 1;
        }
    }
    let dir = scratch("random");
    let input = dir.join("states.csv");
    std::fs::write(&input, csv).unwrap();
    assert_eq!(same_bytes(&dir, &input), rows);
}

#[test]
fn eval_has_the_arguments_of_gaitgen_inverse() {
    let help = eval(&["--help"]);
    assert_eq!(help.status.code(), Some(0), "{}", text(&help.stderr));
    let usage = text(&help.stdout);
    for flag in ["--phase", "--input", "--output"] {
        assert!(usage.contains(flag), "{usage}");
    }

    let dir = scratch("args");
    let output = dir.join("out.csv");
    let out = output.to_str().unwrap();
    for (args, expected) in [
        (
            vec!["--input", SAMPLE, "--input", SAMPLE, "--output", out],
            "cannot be used multiple times",
        ),
        (vec!["--input", SAMPLE], "--output"),
        (vec!["--input", SAMPLE, "--output", out, "--fast"], "--fast"),
    ] {
        let run = eval(&args);
        assert_eq!(
            run.status.code(),
            Some(2),
            "{args:?}: {}",
            text(&run.stderr)
        );
        assert!(
            text(&run.stderr).contains(expected),
            "{}",
            text(&run.stderr)
        );
        assert!(!output.exists());
    }
}

#[test]
fn eval_never_replaces_its_input_and_writes_nothing_on_an_error() {
    let dir = scratch("safe");
    let input = dir.join("mine.csv");
    let sample = std::fs::read_to_string(SAMPLE).unwrap();
    std::fs::write(&input, &sample).unwrap();
    let run = eval_file(&input, &dir.join(".").join("mine.csv"));
    assert_eq!(run.status.code(), Some(1));
    assert!(
        text(&run.stderr).contains("would replace it"),
        "{}",
        text(&run.stderr)
    );
    assert_eq!(std::fs::read_to_string(&input).unwrap(), sample);

    // A cell beyond the accepted range on line 50: no output, an old one left as it was.
    let mut lines: Vec<String> = sample.lines().map(str::to_string).collect();
    let col = lines[0]
        .split(',')
        .position(|h| h == "qd.right_knee_x")
        .unwrap();
    let mut cells: Vec<&str> = lines[49].split(',').collect();
    cells[col] = "1e200";
    lines[49] = cells.join(",");
    std::fs::write(&input, lines.join("\n")).unwrap();
    let output = dir.join("out.csv");
    std::fs::write(&output, "old\n").unwrap();
    let run = eval_file(&input, &output);
    assert_eq!(run.status.code(), Some(1));
    assert!(
        text(&run.stderr).contains("line 50, column `qd.right_knee_x`: `1e200` is outside"),
        "{}",
        text(&run.stderr)
    );
    assert_eq!(std::fs::read_to_string(&output).unwrap(), "old\n");
    assert_eq!(
        std::fs::read_dir(&dir).unwrap().count(),
        2,
        "a file was left"
    );
}
