//! OpenSim text files: .mot/.sto round trip and rejections with their line:column, .trc
//! reading, and fuzzing of the readers.

use gaitgen_lab::storage::{Storage, StorageError, StorageErrorKind, Trc};
use proptest::prelude::*;
use std::path::PathBuf;

fn temp_dir(name: &str) -> PathBuf {
    let dir =
        std::env::temp_dir().join(format!("gaitgen-lab-storage-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

fn sample() -> Storage {
    let values = [
        0.1,
        -0.0,
        1.0 / 3.0,
        1e-300,
        5e-324,
        f64::MAX,
        f64::MIN_POSITIVE,
        123456789.125,
        -2.5e17,
        1e-5,
    ];
    let time: Vec<f64> = (0..values.len()).map(|i| i as f64 * 0.01).collect();
    let a: Vec<f64> = values.to_vec();
    let b: Vec<f64> = values.iter().rev().map(|v| -v).collect();
    let c: Vec<f64> = values.iter().map(|v| v * 0.7).collect();
    let mut s = Storage::new(
        "walk_ik",
        vec![
            "pelvis_tilt".into(),
            "hip flexion_r".into(),
            "knee_angle_r".into(),
        ],
        time,
        vec![a, b, c],
    )
    .unwrap();
    s.in_degrees = Some(true);
    s.metadata = vec![
        ("DataType".into(), "double".into()),
        ("note".into(), "a = b".into()),
    ];
    s
}

fn bits(v: &[f64]) -> Vec<u64> {
    v.iter().map(|x| x.to_bits()).collect()
}

#[test]
fn round_trip_to_the_bit() {
    let s = sample();
    let dir = temp_dir("round");
    let path = dir.join("walk.mot");
    s.write_file(&path).unwrap();
    let back = Storage::read_file(&path).unwrap();
    assert_eq!(back.name, "walk_ik");
    assert_eq!(back.in_degrees, Some(true));
    assert_eq!(back.metadata, s.metadata);
    assert_eq!(back.labels(), s.labels());
    assert_eq!(bits(back.time()), bits(s.time()));
    for label in s.labels() {
        assert_eq!(
            bits(back.column(label).unwrap()),
            bits(s.column(label).unwrap()),
            "{label}"
        );
    }
    // Nothing left beside the file.
    let names: Vec<_> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().file_name())
        .collect();
    assert_eq!(names, vec![std::ffi::OsString::from("walk.mot")]);
    let text = std::fs::read_to_string(&path).unwrap();
    assert!(
        text.starts_with(
            "walk_ik\nversion=1\nnRows=10\nnColumns=4\ninDegrees=yes\nDataType=double\n"
        ),
        "{text}"
    );
    assert!(text.contains("endheader\ntime\tpelvis_tilt\thip flexion_r\tknee_angle_r\n"));
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn writer_refuses_non_finite_and_leaves_the_old_file() {
    let dir = temp_dir("nan");
    let path = dir.join("out.sto");
    std::fs::write(&path, "old").unwrap();
    let mut columns = vec![vec![1.0, 2.0, 3.0], vec![0.0, f64::NAN, 1.0]];
    let s = Storage::new(
        "x",
        vec!["a".into(), "b".into()],
        vec![0.0, 0.1, 0.2],
        columns.clone(),
    )
    .unwrap();
    let e = s.write_file(&path).unwrap_err();
    assert!(
        matches!(&e.kind, StorageErrorKind::NonFiniteValue { row: 1, column, .. } if column == "b"),
        "{e}"
    );
    assert!(
        e.to_string().contains("out.sto") && e.to_string().contains("row 1"),
        "{e}"
    );
    assert_eq!(std::fs::read_to_string(&path).unwrap(), "old");
    assert_eq!(std::fs::read_dir(&dir).unwrap().count(), 1);
    columns[1][1] = f64::INFINITY;
    let s = Storage::new(
        "x",
        vec!["a".into(), "b".into()],
        vec![0.0, 0.1, 0.2],
        columns,
    )
    .unwrap();
    assert!(s.to_text().is_err());
    let s = Storage::new("x", vec!["a".into()], vec![0.0, 0.0], vec![vec![1.0, 2.0]]).unwrap();
    assert!(matches!(
        s.to_text().unwrap_err().kind,
        StorageErrorKind::TimeNotIncreasing { .. }
    ));
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn new_checks_shape_and_names() {
    assert!(Storage::new("x", vec!["a".into()], vec![0.0], vec![vec![1.0, 2.0]]).is_err());
    assert!(
        Storage::new(
            "x",
            vec!["a".into(), "a".into()],
            vec![0.0],
            vec![vec![1.0], vec![2.0]]
        )
        .is_err()
    );
    assert!(Storage::new("x", vec!["a\tb".into()], vec![0.0], vec![vec![1.0]]).is_err());
    assert!(Storage::new("x", vec!["time".into()], vec![0.0], vec![vec![1.0]]).is_err());
}

const OPENSIM_MOT: &str = "Coordinates\nversion=1\nnRows=3\nnColumns=3\ninDegrees=yes\n\nUnits are S.I. units (second, meters, Newtons, ...)\nIf the header above contains a line with 'inDegrees', this indicates whether rotational values are in degrees (yes) or radians (no).\n\nendheader\ntime\tpelvis_tilt\tknee_angle_r\n     0.00000000\t    -2.5\t  10.0\n     0.01000000\t    -2.4\t  11.0\n     0.02000000\t    -2.3\t  12.5\n";

#[test]
fn reads_an_opensim_mot() {
    let s = Storage::read("ik.mot", OPENSIM_MOT).unwrap();
    assert_eq!(s.name, "Coordinates");
    assert_eq!(s.in_degrees, Some(true));
    assert_eq!(s.n_rows(), 3);
    assert_eq!(s.n_columns(), 3);
    assert_eq!(s.time(), &[0.0, 0.01, 0.02]);
    assert_eq!(s.column("knee_angle_r").unwrap(), &[10.0, 11.0, 12.5]);
    assert_eq!(s.row(1), Some(vec![-2.4, 11.0]));
    assert_eq!(s.column("nope"), None);
    assert_eq!(s.metadata.len(), 2, "{:?}", s.metadata);
}

#[test]
fn reads_the_old_header_and_spaces() {
    let text = "name grf.mot\nnRows=2\nnColumns=3\nendheader\ntime ground_force_vx ground_force_vy\n0 1.5 2\n0.5 -1 3e2\n";
    let s = Storage::read("grf.mot", text).unwrap();
    assert_eq!(s.name, "grf.mot");
    assert_eq!(s.in_degrees, None);
    assert_eq!(s.column("ground_force_vy").unwrap(), &[2.0, 300.0]);
    let old = "old_style\ndatacolumns 2\ndatarows 1\nrange 0 1\nendheader\ntime\tx\n0\t1\n";
    let s = Storage::read("old.sto", old).unwrap();
    assert_eq!(s.name, "old_style");
    assert_eq!(s.metadata, vec![("range".to_string(), "0 1".to_string())]);
}

/// Reads `text`, expects an error at `line:column` of kind `check`.
fn rejects(
    text: &str,
    line: usize,
    column: usize,
    check: impl Fn(&StorageErrorKind) -> bool,
) -> StorageError {
    let e = Storage::read("bad.mot", text).unwrap_err();
    assert_eq!(e.place, Some((line, column)), "{e}");
    assert!(check(&e.kind), "{e}");
    assert!(
        e.to_string()
            .starts_with(&format!("bad.mot:{line}:{column}: ")),
        "{e}"
    );
    e
}

const HEAD: &str = "t\nversion=1\nnRows=2\nnColumns=3\nendheader\ntime\ta\tb\n";

#[test]
fn rejects_too_few_cells() {
    rejects(&format!("{HEAD}0\t1\t2\n0.1\t1\n"), 8, 6, |k| {
        matches!(
            k,
            StorageErrorKind::CellCount {
                expected: 3,
                found: 2
            }
        )
    });
}

#[test]
fn rejects_too_many_cells() {
    rejects(&format!("{HEAD}0\t1\t2\t9\n0.1\t1\t2\n"), 7, 7, |k| {
        matches!(
            k,
            StorageErrorKind::CellCount {
                expected: 3,
                found: 4
            }
        )
    });
}

#[test]
fn rejects_a_cell_that_is_not_a_number() {
    rejects(
        &format!("{HEAD}0\t1\t2\n0.1\t1\tx2\n"),
        8,
        7,
        |k| matches!(k, StorageErrorKind::NotANumber(c) if c == "x2"),
    );
}

#[test]
fn rejects_nan_and_infinite_cells() {
    rejects(&format!("{HEAD}0\tNaN\t2\n0.1\t1\t2\n"), 7, 3, |k| {
        matches!(k, StorageErrorKind::NonFinite(_))
    });
    rejects(&format!("{HEAD}0\t1\t2\n0.1\t1\t-inf\n"), 8, 7, |k| {
        matches!(k, StorageErrorKind::NonFinite(_))
    });
    rejects(&format!("{HEAD}0\t1\t2\n0.1\t1e999\t2\n"), 8, 5, |k| {
        matches!(k, StorageErrorKind::NonFinite(_))
    });
}

#[test]
fn rejects_n_rows_disagreeing() {
    rejects(
        &format!("{HEAD}0\t1\t2\n"),
        3,
        7,
        |k| matches!(k, StorageErrorKind::CountMismatch { key, declared: 2, found: 1 } if key == "nRows"),
    );
}

#[test]
fn rejects_n_columns_disagreeing() {
    let text = "t\nversion=1\nnRows=1\nnColumns=4\nendheader\ntime\ta\tb\n0\t1\t2\n";
    rejects(
        text,
        4,
        10,
        |k| matches!(k, StorageErrorKind::CountMismatch { key, declared: 4, found: 3 } if key == "nColumns"),
    );
}

#[test]
fn rejects_a_missing_endheader() {
    let e = Storage::read("bad.mot", "t\nversion=1\nnRows=1\ntime\ta\n0\t1\n").unwrap_err();
    assert_eq!(e.kind, StorageErrorKind::MissingEndheader);
    assert_eq!(e.place, None);
    assert_eq!(e.to_string(), "bad.mot: no `endheader` line");
}

#[test]
fn rejects_duplicate_column_names() {
    rejects(
        "t\nendheader\ntime\tknee\thip\tknee\n0\t1\t2\t3\n",
        3,
        15,
        |k| matches!(k, StorageErrorKind::DuplicateColumn(n) if n == "knee"),
    );
}

#[test]
fn rejects_non_increasing_time() {
    rejects(&format!("{HEAD}0.1\t1\t2\n0.1\t1\t2\n"), 8, 1, |k| {
        matches!(k, StorageErrorKind::TimeNotIncreasing { .. })
    });
    rejects("t\nendheader\ntime a\n  0.2 1\n  0.1 1\n", 5, 3, |k| {
        matches!(k, StorageErrorKind::TimeNotIncreasing { .. })
    });
}

#[test]
fn rejects_a_bad_header_value() {
    rejects("t\nnRows=two\nendheader\ntime\n", 2, 7, |k| {
        matches!(k, StorageErrorKind::BadHeaderValue { .. })
    });
    rejects("t\ninDegrees=maybe\nendheader\ntime\n", 2, 11, |k| {
        matches!(k, StorageErrorKind::BadHeaderValue { .. })
    });
}

#[test]
fn a_missing_file_names_the_file() {
    let e = Storage::read_file("/nonexistent/x.mot").unwrap_err();
    assert!(e.to_string().starts_with("/nonexistent/x.mot: "), "{e}");
}

// ---------------------------------------------------------------------------------------------
// .trc

fn trc_fixture() -> Trc {
    Trc::read_file(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/tests/fixtures/walk.trc"
    ))
    .unwrap()
}

#[test]
fn reads_a_trc() {
    let t = trc_fixture();
    assert_eq!(t.path_file_type, "4\t(X/Y/Z)\twalk.trc");
    assert_eq!(t.data_rate, 100.0);
    assert_eq!(t.camera_rate, Some(100.0));
    assert_eq!(t.orig_num_frames, Some(4.0));
    assert_eq!(t.units, "mm");
    assert_eq!(t.marker_names, vec!["LASI", "RASI", "LHEE"]);
    assert_eq!(t.n_frames(), 4);
    assert_eq!(t.frame_numbers, vec![1.0, 2.0, 3.0, 4.0]);
    assert_eq!(t.time, vec![0.0, 0.01, 0.02, 0.03]);
    assert_eq!(t.marker("LASI").unwrap()[0], [-661.63, 370.29, 858.25]);
    assert_eq!(t.marker("LHEE").unwrap()[2], [-680.0, 302.0, 44.5]);
    // Empty cells (RASI at frame 2) and a row that stops early (LHEE at frame 4): NaN.
    assert!(t.marker("RASI").unwrap()[1].iter().all(|v| v.is_nan()));
    assert!(t.marker("LHEE").unwrap()[3].iter().all(|v| v.is_nan()));
    assert_eq!(t.marker("RASI").unwrap()[3], [-620.0, 121.5, 861.5]);
    let m = t.to_metres().unwrap();
    assert_eq!(m.units, "m");
    assert!((m.marker("LASI").unwrap()[0][2] - 0.85825).abs() < 1e-12);
    assert!(m.marker("RASI").unwrap()[1][0].is_nan());
}

fn trc_text() -> String {
    std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/tests/fixtures/walk.trc"
    ))
    .unwrap()
}

#[test]
fn trc_rejects_a_bad_cell_with_its_place() {
    let text = trc_text().replace("-640.5", "-64o.5");
    let e = Trc::read("walk.trc", &text).unwrap_err();
    assert_eq!(e.place, Some((9, 8)), "{e}");
    assert!(matches!(e.kind, StorageErrorKind::NotANumber(_)));
}

#[test]
fn trc_rejects_counts_disagreeing() {
    let text = trc_text().replace("100\t100\t4\t3\tmm", "100\t100\t5\t3\tmm");
    let e = Trc::read("walk.trc", &text).unwrap_err();
    assert_eq!(e.place, Some((3, 9)), "{e}");
    assert!(
        matches!(
            e.kind,
            StorageErrorKind::CountMismatch {
                declared: 5,
                found: 4,
                ..
            }
        ),
        "{e}"
    );
    let text = trc_text().replace("100\t100\t4\t3\tmm", "100\t100\t4\t2\tmm");
    let e = Trc::read("walk.trc", &text).unwrap_err();
    assert_eq!(e.place, Some((3, 11)), "{e}");
}

#[test]
fn trc_rejects_infinite_and_time_going_back() {
    let e = Trc::read("walk.trc", &trc_text().replace("-650.00", "inf")).unwrap_err();
    assert!(
        matches!(e.kind, StorageErrorKind::NonFinite(_)) && e.place == Some((8, 8)),
        "{e}"
    );
    let e = Trc::read("walk.trc", &trc_text().replace("3\t0.02", "3\t0.005")).unwrap_err();
    assert!(
        matches!(e.kind, StorageErrorKind::TimeNotIncreasing { .. }) && e.place == Some((9, 3)),
        "{e}"
    );
    let e = Trc::read("walk.trc", "PathFileType\t4\n").unwrap_err();
    assert!(e.to_string().contains("header keys"), "{e}");
}

// ---------------------------------------------------------------------------------------------
// Properties.

fn mutate(text: &str, edits: &[(prop::sample::Index, u8, char)]) -> String {
    let mut chars: Vec<char> = text.chars().collect();
    for (at, op, c) in edits {
        if chars.is_empty() {
            chars.push(*c);
            continue;
        }
        let i = at.index(chars.len());
        match op % 3 {
            0 => chars[i] = *c,
            1 => {
                chars.remove(i);
            }
            _ => chars.insert(i, *c),
        }
    }
    chars.into_iter().collect()
}

fn char_strategy() -> impl Strategy<Value = char> {
    prop_oneof![
        Just('\t'),
        Just('\n'),
        Just(' '),
        Just('='),
        Just('-'),
        Just('.'),
        Just('e'),
        Just('9'),
        any::<char>()
    ]
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 128, failure_persistence: None, ..ProptestConfig::default() })]

    #[test]
    fn round_trip_of_random_tables(
        columns in proptest::collection::vec(proptest::collection::vec(
            any::<f64>().prop_filter("finite", |v| v.is_finite()), 5), 0..4),
    ) {
        let labels: Vec<String> = (0..columns.len()).map(|j| format!("c{j}")).collect();
        let time: Vec<f64> = (0..5).map(|i| f64::from(i) / 3.0).collect();
        let s = Storage::new("t", labels, time, columns.clone()).unwrap();
        let back = Storage::read("t.sto", &s.to_text().unwrap()).unwrap();
        prop_assert_eq!(back.columns().len(), columns.len());
        for (a, b) in back.columns().iter().zip(&columns) {
            prop_assert_eq!(bits(a), bits(b));
        }
        prop_assert_eq!(bits(back.time()), bits(s.time()));
    }

    #[test]
    fn readers_never_panic_on_arbitrary_text(text in "[\\PC\t\n]{0,400}") {
        let _ = Storage::read("fuzz.mot", &text);
        let _ = Trc::read("fuzz.trc", &text);
    }

    #[test]
    fn readers_never_panic_on_mutated_files(
        edits in proptest::collection::vec((any::<prop::sample::Index>(), any::<u8>(), char_strategy()), 1..10),
    ) {
        let mot = mutate(OPENSIM_MOT, &edits);
        let _ = Storage::read("fuzz.mot", &mot);
        let trc = mutate(&trc_text(), &edits);
        if let Ok(t) = Trc::read("fuzz.trc", &trc) {
            let _ = t.to_metres();
        }
    }
}
