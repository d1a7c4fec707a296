//! `gaitgen inverse` on bad input: every problem is an error at its line and column, nothing is
//! written then (no half file, no NaN, an existing output left as it was), and the input is
//! never replaced. The CSV reader is fuzzed with arbitrary bytes and mutated valid files.

use std::path::Path;
use std::process::Output;
use std::time::{Duration, Instant};

use proptest::prelude::*;

mod common;

use common::{default_spec as spec, gaitgen, root, scratch_dir as scratch, text};

fn sample() -> String {
    std::fs::read_to_string(root().join("generated-model/data/sample_cycle.csv")).unwrap()
}

/// The header and the first `rows` rows of the shipped sample, as cells.
fn sample_rows(rows: usize) -> Vec<Vec<String>> {
    sample()
        .lines()
        .take(rows + 1)
        .map(|l| l.split(',').map(str::to_string).collect())
        .collect()
}

fn join(rows: &[Vec<String>]) -> String {
    rows.iter().map(|r| r.join(",") + "\n").collect()
}

fn col(rows: &[Vec<String>], name: &str) -> usize {
    rows[0].iter().position(|h| h == name).unwrap()
}

fn inverse(input: &Path, output: &Path) -> Output {
    gaitgen(&[
        "inverse",
        &spec(),
        "--input",
        input.to_str().unwrap(),
        "--output",
        output.to_str().unwrap(),
    ])
}

/// Runs `inverse` on `csv`, expecting exit 1 with every one of `expected` in the message, no
/// output file and no file left behind beside the input.
fn refused(test: &str, csv: &str, expected: &[&str]) -> String {
    let dir = scratch(test);
    let input = dir.join("in.csv");
    std::fs::write(&input, csv).unwrap();
    let output = dir.join("out.csv");
    let out = inverse(&input, &output);
    let stderr = text(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{stderr}{}", text(&out.stdout));
    for e in expected {
        assert!(stderr.contains(e), "expected `{e}` in: {stderr}");
    }
    assert!(!stderr.contains("panicked"), "{stderr}");
    assert!(!output.exists(), "an output was written: {stderr}");
    assert_eq!(
        std::fs::read_dir(&dir).unwrap().count(),
        1,
        "a file was left"
    );
    stderr
}

#[test]
fn a_huge_cell_is_refused_at_its_line_and_column_and_nothing_is_written() {
    let mut rows = sample_rows(5);
    let qdd = col(&rows, "qdd.rollover");
    rows[3][qdd] = "1e308".into();
    refused(
        "huge_qdd",
        &join(&rows),
        &["line 4, column `qdd.rollover`: `1e308`", "1e6"],
    );

    let mut rows = sample_rows(5);
    let qd = col(&rows, "qd.left_knee_x");
    rows[5][qd] = "1e200".into();
    refused(
        "huge_qd",
        &join(&rows),
        &["line 6, column `qd.left_knee_x`: `1e200`", "1e4"],
    );

    let mut rows = sample_rows(5);
    let q = col(&rows, "q.right_hip_z");
    rows[2][q] = "-2e6".into();
    refused(
        "huge_q",
        &join(&rows),
        &["line 3, column `q.right_hip_z`: `-2e6`", "1e6"],
    );

    // At the bounds the results are finite and written.
    let mut rows = sample_rows(5);
    for (name, x) in [
        ("q.right_hip_z", "1e6"),
        ("qd.left_knee_x", "-1e4"),
        ("qdd.rollover", "1e6"),
    ] {
        let c = col(&rows, name);
        rows[2][c] = x.into();
    }
    let dir = scratch("bounds");
    let (input, output) = (dir.join("in.csv"), dir.join("out.csv"));
    std::fs::write(&input, join(&rows)).unwrap();
    let out = inverse(&input, &output);
    assert!(out.status.success(), "{}", text(&out.stderr));
    let written = std::fs::read_to_string(&output).unwrap();
    assert_eq!(written.lines().count(), 6);
    for cell in written.lines().skip(1).flat_map(|l| l.split(',').skip(3)) {
        assert!(cell.parse::<f64>().unwrap().is_finite(), "{cell}");
    }
}

#[test]
fn a_failed_run_leaves_an_existing_output_as_it_was() {
    let dir = scratch("keep");
    let (input, output) = (dir.join("in.csv"), dir.join("out.csv"));
    std::fs::write(&output, "what was there\n").unwrap();
    let mut rows = sample_rows(5);
    let c = col(&rows, "qd.right_knee_x");
    rows[5][c] = "fast".into();
    std::fs::write(&input, join(&rows)).unwrap();
    let out = inverse(&input, &output);
    assert_eq!(out.status.code(), Some(1));
    assert!(
        text(&out.stderr).contains("line 6, column `qd.right_knee_x`: `fast` is not a number"),
        "{}",
        text(&out.stderr)
    );
    assert_eq!(
        std::fs::read_to_string(&output).unwrap(),
        "what was there\n"
    );
    assert_eq!(
        std::fs::read_dir(&dir).unwrap().count(),
        2,
        "a file was left"
    );
}

#[test]
fn a_stray_quote_is_an_error_where_it_opens() {
    // A quote that a later quote closes would swallow the rows between.
    let mut rows = sample_rows(5);
    rows[0].insert(0, "note".into());
    for r in &mut rows[1..] {
        r.insert(0, "ok".into());
    }
    rows[2][0] = "\"rough".into();
    rows[4][0] = "patch\"".into();
    refused(
        "quote_closed_later",
        &join(&rows),
        &["line 3, column `note`", "quote", "not closed on its line"],
    );

    // Never closed: to the end of the file, with and without a last line break.
    let mut rows = sample_rows(5);
    let time = col(&rows, "time");
    rows[4][time] = "\"0.033".into();
    let csv = join(&rows);
    refused(
        "quote_to_eof",
        &csv,
        &["line 5, column `time`", "quote", "not closed"],
    );
    let mut rows = sample_rows(5);
    rows[5][time] = "\"0.044".into();
    let csv = join(&rows);
    refused(
        "quote_at_eof",
        csv.trim_end(),
        &["line 6, column `time`", "quote", "not closed"],
    );

    // A quote inside a cell, or a whole quoted cell, is text as before.
    let mut rows = sample_rows(3);
    rows[0].insert(0, "note".into());
    rows[1].insert(0, "he said \"hi".into());
    rows[2].insert(0, "\"quoted, with a comma\"".into());
    rows[3].insert(0, "plain".into());
    let dir = scratch("quote_ok");
    let (input, output) = (dir.join("in.csv"), dir.join("out.csv"));
    std::fs::write(&input, join(&rows)).unwrap();
    let out = inverse(&input, &output);
    assert!(out.status.success(), "{}", text(&out.stderr));
    assert!(
        text(&out.stdout).contains("3 rows"),
        "{}",
        text(&out.stdout)
    );
}

#[test]
fn an_empty_or_semicolon_file_says_what_is_wrong() {
    let stderr = refused("empty", "", &["is empty"]);
    assert!(!stderr.contains("missing column"), "{stderr}");
    refused("blank", "\n\n  \n", &["is empty"]);

    let semi: String = sample_rows(3).iter().map(|r| r.join(";") + "\n").collect();
    let stderr = refused(
        "semicolon",
        &semi,
        &[
            "the header has one column `time;percent;phase;q.rollover",
            "separated by `;`",
            "comma-separated",
        ],
    );
    assert!(!stderr.contains("missing column"), "{stderr}");
    let tabs: String = sample_rows(3).iter().map(|r| r.join("\t") + "\n").collect();
    refused("tabs", &tabs, &["separated by tabs", "comma-separated"]);
}

#[test]
fn the_input_or_the_spec_is_never_the_output() {
    let dir = scratch("same");
    let input = dir.join("mine.csv");
    let csv = join(&sample_rows(5));
    std::fs::write(&input, &csv).unwrap();
    let out = inverse(&input, &dir.join(".").join("mine.csv"));
    assert_eq!(out.status.code(), Some(1));
    assert!(
        text(&out.stderr).contains("would replace it"),
        "{}",
        text(&out.stderr)
    );
    assert_eq!(std::fs::read_to_string(&input).unwrap(), csv);

    let spec_copy = dir.join("model.toml");
    std::fs::copy(spec(), &spec_copy).unwrap();
    let before = std::fs::read_to_string(&spec_copy).unwrap();
    let out = gaitgen(&[
        "inverse",
        spec_copy.to_str().unwrap(),
        "--input",
        input.to_str().unwrap(),
        "--output",
        spec_copy.to_str().unwrap(),
    ]);
    assert_eq!(out.status.code(), Some(1));
    assert_eq!(std::fs::read_to_string(&spec_copy).unwrap(), before);

    let out = inverse(&input, &dir);
    assert_eq!(out.status.code(), Some(1));
    assert!(
        text(&out.stderr).contains("is a folder"),
        "{}",
        text(&out.stderr)
    );
    let out = inverse(&input, &dir.join("missing").join("out.csv"));
    assert_eq!(out.status.code(), Some(1));
    assert!(
        text(&out.stderr).contains("does not exist"),
        "{}",
        text(&out.stderr)
    );
}

#[test]
fn results_in_the_input_are_an_error_naming_them() {
    // A previous output beside its input (as `gaitgen cycle` writes them) as the input.
    let dir = scratch("stale");
    let (input, first) = (dir.join("in.csv"), dir.join("first.csv"));
    let rows = sample_rows(4);
    std::fs::write(&input, join(&rows)).unwrap();
    let out = inverse(&input, &first);
    assert!(out.status.success(), "{}", text(&out.stderr));
    let results: Vec<Vec<String>> = std::fs::read_to_string(&first)
        .unwrap()
        .lines()
        .map(|l| l.split(',').skip(3).map(str::to_string).collect())
        .collect();
    let both: Vec<Vec<String>> = rows
        .iter()
        .zip(&results)
        .map(|(a, b)| a.iter().chain(b).cloned().collect())
        .collect();
    let stderr = refused(
        "stale_run",
        &join(&both),
        &["`tau.rollover`, `tau.pelvis_tx`, `tau.pelvis_ty`", "remove"],
    );
    assert!(stderr.contains("118 more"), "{stderr}");

    let mut rows = sample_rows(2);
    rows[0][1] = "time".into();
    refused("duplicate", &join(&rows), &["column `time` appears twice"]);
}

#[test]
fn line_numbers_hold_with_any_line_end_and_blank_lines() {
    let mut rows = sample_rows(5);
    let c = col(&rows, "qd.right_knee_x");
    rows[3][c] = "fast".into();
    let lf = join(&rows);
    for (test, csv) in [
        ("crlf", format!("\u{feff}{}", lf.replace('\n', "\r\n"))),
        ("cr", lf.replace('\n', "\r")),
        ("blank_lines", lf.replacen('\n', "\n\n\r\n", 1)),
    ] {
        let line = if test == "blank_lines" { 6 } else { 4 };
        refused(
            test,
            &csv,
            &[&format!(
                "line {line}, column `qd.right_knee_x`: `fast` is not a number"
            )],
        );
    }
}

#[test]
fn a_header_only_file_gives_a_header_only_output() {
    let dir = scratch("header_only");
    let (input, output) = (dir.join("in.csv"), dir.join("out.csv"));
    std::fs::write(&input, join(&sample_rows(0))).unwrap();
    let out = inverse(&input, &output);
    assert!(out.status.success(), "{}", text(&out.stderr));
    assert!(
        text(&out.stdout).contains("0 rows"),
        "{}",
        text(&out.stdout)
    );
    assert_eq!(std::fs::read_to_string(&output).unwrap().lines().count(), 1);
}

#[test]
fn a_result_that_is_not_finite_is_an_error_and_nothing_is_written() {
    use gaitgen::table::{OutputWriter, TableError, output_count, read_input, write_results};
    let model = default_model();
    let n = output_count(&model);
    let mut sink = Vec::new();
    let mut writer = OutputWriter::new(&model, &[], &mut sink).unwrap();
    let mut values = vec![1.0; n];
    values[12] = f64::NAN; // tau.left_ankle_z, after the rollover and the floating pelvis
    let e = writer.row(12, &[], &values).unwrap_err();
    assert!(
        matches!(&e, TableError::NotFinite { line: 12, column, .. } if column == "tau.left_ankle_z"),
        "{e}"
    );
    assert!(
        e.to_string()
            .contains("line 12: the result `tau.left_ankle_z` is NaN"),
        "{e}"
    );
    values[12] = -0.0;
    writer.row(13, &[], &values).unwrap();
    writer.finish().unwrap();
    let written = String::from_utf8(sink).unwrap();
    assert_eq!(written.lines().count(), 2, "the refused row was written");
    assert!(!written.contains("-0.0"), "{written}");

    // Through write_results: an infinite result on the third row, nothing written.
    let dir = scratch("not_finite");
    let output = dir.join("out.csv");
    std::fs::write(&output, "old\n").unwrap();
    let table = read_input(&model, None, join(&sample_rows(5)).as_bytes()).unwrap();
    let e = write_results(&model, &table, &output, |row, values| {
        values.resize(n, 1.0);
        if row.line == 4 {
            values[n - 1] = f64::INFINITY;
        }
        Ok(())
    })
    .unwrap_err();
    assert!(
        e.to_string()
            .contains("line 4: the result `free_moment.right_foot` is inf"),
        "{e}"
    );
    assert_eq!(std::fs::read_to_string(&output).unwrap(), "old\n");
    assert_eq!(
        std::fs::read_dir(&dir).unwrap().count(),
        1,
        "a file was left"
    );
}

fn default_model() -> gaitgen::Model {
    let path = root().join("generated-model/skeleton.toml");
    gaitgen::load_spec_file(&path).unwrap()
}

/// Checks one input: no panic, a bounded time, and either an error or rows whose every state
/// value is finite and within the accepted ranges.
fn read_is_safe(model: &gaitgen::Model, bytes: &[u8]) -> Result<(), TestCaseError> {
    let start = Instant::now();
    let read = std::panic::catch_unwind(|| gaitgen::table::read_input(model, None, bytes));
    let took = start.elapsed();
    prop_assert!(took < Duration::from_secs(2), "took {took:?}");
    let Ok(read) = read else {
        return Err(TestCaseError::fail("read_input panicked"));
    };
    if let Ok(table) = read {
        for row in &table.rows {
            for (values, bound) in [(&row.q, 1e6), (&row.qd, 1e4), (&row.qdd, 1e6)] {
                prop_assert_eq!(values.len(), model.dofs.len());
                for x in values {
                    prop_assert!(
                        x.is_finite() && x.abs() <= bound,
                        "{} at line {}",
                        x,
                        row.line
                    );
                }
            }
            prop_assert!((0.0..=1.0).contains(&row.sta));
            prop_assert_eq!(row.passthrough.len(), table.passthrough_names.len());
        }
    }
    Ok(())
}

/// A mutation of a valid file: one of a few edits likely to confuse a reader.
#[derive(Debug, Clone)]
enum Edit {
    Insert(usize, Vec<u8>),
    Delete(usize, usize),
    Replace(usize, u8),
    Cell(usize, usize, String),
}

fn edit() -> impl Strategy<Value = Edit> {
    let bytes = prop::sample::select(vec![
        b"\"".to_vec(),
        b",".to_vec(),
        b"\n".to_vec(),
        b"\r".to_vec(),
        b";".to_vec(),
        b"\xef\xbb\xbf".to_vec(),
        b"\xff".to_vec(),
        b"\"\"".to_vec(),
        b"tau.rollover,".to_vec(),
    ]);
    let cells = prop::sample::select(vec![
        "",
        "nan",
        "inf",
        "-inf",
        "1e308",
        "-1e200",
        "1e6",
        "1.0000001e6",
        "1e4",
        "1e-320",
        "-0.0",
        "0x10",
        "1,5",
        "\"1\"",
        "\"",
        "right_double_stance",
        "left_single_stance",
        "2",
        "-1",
        "   ",
        "1e",
        "١",
    ]);
    prop_oneof![
        (any::<usize>(), bytes).prop_map(|(at, b)| Edit::Insert(at, b)),
        (any::<usize>(), 1..40usize).prop_map(|(at, n)| Edit::Delete(at, n)),
        (any::<usize>(), any::<u8>()).prop_map(|(at, b)| Edit::Replace(at, b)),
        (0..6usize, any::<usize>(), cells).prop_map(|(r, c, s)| Edit::Cell(r, c, s.into())),
    ]
}

fn apply(rows: &[Vec<String>], edits: &[Edit]) -> Vec<u8> {
    let mut rows = rows.to_vec();
    for e in edits {
        if let Edit::Cell(r, c, s) = e {
            let r = r % rows.len();
            let c = c % rows[r].len();
            rows[r][c] = s.clone();
        }
    }
    let mut bytes = join(&rows).into_bytes();
    for e in edits {
        let n = bytes.len().max(1);
        match e {
            Edit::Insert(at, b) => {
                let at = at % n;
                bytes.splice(at.min(bytes.len())..at.min(bytes.len()), b.iter().copied());
            }
            Edit::Delete(at, len) => {
                let at = (at % n).min(bytes.len());
                let end = (at + len).min(bytes.len());
                bytes.drain(at..end);
            }
            Edit::Replace(at, b) => {
                if !bytes.is_empty() {
                    bytes[at % n] = *b;
                }
            }
            Edit::Cell(..) => {}
        }
    }
    bytes
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 256, .. ProptestConfig::default() })]

    #[test]
    fn arbitrary_bytes_never_panic(bytes in prop::collection::vec(any::<u8>(), 0..2000)) {
        let model = default_model();
        read_is_safe(&model, &bytes)?;
        // Behind a valid header too, where the rows are read.
        let mut with_header = join(&sample_rows(0)).into_bytes();
        with_header.extend(&bytes);
        read_is_safe(&model, &with_header)?;
    }

    #[test]
    fn mutated_valid_files_never_panic(edits in prop::collection::vec(edit(), 1..6)) {
        let model = default_model();
        let rows = sample_rows(5);
        read_is_safe(&model, &apply(&rows, &edits))?;
    }
}
