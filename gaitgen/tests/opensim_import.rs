//! `gaitgen::opensim::import` on bad input: the model whose every element is unsupported
//! fails naming each element and its line; mangled `.osim` text never panics (every outcome
//! is an import, whose spec then loads or is refused, or a list of located errors).

use gaitgen::opensim::{ImportOptions, import};

fn model(name: &str) -> String {
    let path = format!(
        "{}/../tests/opensim/models/{name}.osim",
        env!("CARGO_MANIFEST_DIR")
    );
    std::fs::read_to_string(path).unwrap()
}

#[test]
fn an_unsupported_model_fails_naming_every_element_and_its_line() {
    let text = model("unsupported_exotic");
    let errors = import(&text, &ImportOptions::default()).unwrap_err().0;
    let line_of = |needle: &str| {
        text.lines()
            .position(|l| l.contains(needle))
            .map(|i| i as u32 + 1)
            .unwrap()
    };
    for (element, needle) in [
        ("<EllipsoidJoint name=\"ellipsoid\">", "<EllipsoidJoint"),
        (
            "<ConstantCurvatureJoint name=\"ccjoint\">",
            "<ConstantCurvatureJoint",
        ),
        ("<ExpressionBasedFunction", "<ExpressionBasedFunction"),
        (
            "<CoordinateCouplerConstraint",
            "<CoordinateCouplerConstraint",
        ),
    ] {
        let e = errors
            .iter()
            .find(|e| e.element.starts_with(element))
            .unwrap_or_else(|| panic!("no error names {element}: {errors:?}"));
        assert_eq!(e.line, line_of(needle), "{element}");
        assert!(e.message.contains("not supported"), "{}", e.message);
    }
    let coupler = import(&model("unsupported_coupler"), &ImportOptions::default())
        .unwrap_err()
        .0;
    assert_eq!(coupler.len(), 1);
    assert!(coupler[0].element.contains("CoordinateCouplerConstraint"));
}

#[test]
fn a_negative_mass_is_refused_at_its_line_in_the_model() {
    let text = model("chain_custom");
    let at = text.find("<mass>").expect("a body's mass");
    let end = at + text[at..].find("</mass>").unwrap();
    let bad = format!("{}<mass>-1{}", &text[..at], &text[end..]);
    let line = bad[..at].lines().count() as u32;
    let errors = import(&bad, &ImportOptions::default()).unwrap_err().0;
    assert_eq!(errors.len(), 1, "{errors:?}");
    assert_eq!(errors[0].line, line);
    assert!(errors[0].element.starts_with("<mass>"), "{:?}", errors[0]);
    assert_eq!(errors[0].message, "a negative mass (-1 kg)");
}

#[test]
fn muscles_and_markers_are_left_out_with_one_note() {
    let text = model("chain_joints_a").replace(
        "<ForceSet name=\"forceset\">",
        "<MarkerSet name=\"markerset\"><objects><Marker name=\"m1\"/><Marker name=\"m2\"/></objects></MarkerSet><ForceSet name=\"forceset\">",
    );
    let imported = import(&text, &ImportOptions::default()).unwrap();
    assert!(
        imported.skipped.contains("2 in <MarkerSet>"),
        "{}",
        imported.skipped
    );
    assert!(imported.toml.contains("# Left out"), "{}", imported.toml);
}

#[test]
fn feet_that_are_not_bodies_are_errors() {
    let options = ImportOptions {
        feet: Some(vec!["nope".into()]),
    };
    let errors = import(&model("gait23"), &options).unwrap_err().0;
    assert!(
        errors[0].message.contains("`nope` is not a body"),
        "{errors:?}"
    );
}

/// Mangled text: deletions, duplications, truncations, numbers replaced by non-numbers or
/// huge ones, tags renamed. Nothing panics; what imports is a spec that loads or is refused
/// with errors.
#[test]
fn mangled_models_never_panic() {
    let originals: Vec<String> = [
        "chain_custom",
        "chain_joints_a",
        "chain_joints_b",
        "osim3_chain",
        "gait23",
        "unsupported_exotic",
    ]
    .iter()
    .map(|m| model(m))
    .collect();
    let mut state: u64 = 0x9E37_79B9_7F4A_7C15;
    let mut next = move |n: usize| -> usize {
        state = state
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        ((state >> 33) as usize) % n.max(1)
    };
    let replacements = [
        "",
        "nan",
        "inf",
        "-1e308",
        "1e400",
        "0",
        "-",
        "<",
        ">",
        "</",
        "&amp;",
        "x y z",
        "1 2",
        "WeldJoint",
        "FreeJoint",
        "ground",
        "/bodyset/",
        "SimmSpline",
        "true",
        "1e-300",
    ];
    let (mut imported, mut loaded) = (0, 0);
    for round in 0..600 {
        let mut text = originals[round % originals.len()].clone();
        for _ in 0..1 + next(4) {
            let len = text.len();
            let at = next(len);
            let at = (0..=at)
                .rev()
                .find(|&i| text.is_char_boundary(i))
                .unwrap_or(0);
            let end = (at + 1 + next(40)).min(len);
            let end = (end..=len)
                .find(|&i| text.is_char_boundary(i))
                .unwrap_or(len);
            match next(5) {
                0 => text.replace_range(at..end, ""),
                1 => {
                    let piece = text[at..end].to_string();
                    text.insert_str(at, &piece);
                }
                2 => text.truncate(at),
                _ => text.replace_range(at..end, replacements[next(replacements.len())]),
            }
        }
        match import(&text, &ImportOptions::default()) {
            Ok(i) => {
                imported += 1;
                if gaitgen::load_spec("mangled", &i.toml).is_ok() {
                    loaded += 1;
                }
            }
            Err(errors) => assert!(!errors.0.is_empty()),
        }
    }
    eprintln!("600 mangled models: {imported} imported, {loaded} of them loaded");
}

/// `gaitgen import` end to end: the spec written with a summary, or on stdout; an
/// unsupported model exits 1 with every element at `file:line:column`, and writes nothing.
#[test]
fn the_import_command() {
    let bin = env!("CARGO_BIN_EXE_gaitgen");
    let models = format!("{}/../tests/opensim/models", env!("CARGO_MANIFEST_DIR"));
    let dir = std::env::temp_dir().join(format!("gaitgen-import-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let spec = dir.join("gait23.toml");
    let out = std::process::Command::new(bin)
        .args(["import", &format!("{models}/gait23.osim"), "-o"])
        .arg(&spec)
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(stdout.contains("12 segments, 24 DOFs"), "{stdout}");
    let written = std::fs::read_to_string(&spec).unwrap();
    let text = std::fs::read_to_string(format!("{models}/gait23.osim")).unwrap();
    assert_eq!(
        written,
        import(&text, &ImportOptions::default()).unwrap().toml
    );
    let out = std::process::Command::new(bin)
        .args(["import", &format!("{models}/osim3_chain.osim")])
        .output()
        .unwrap();
    assert!(out.status.success());
    assert!(String::from_utf8_lossy(&out.stdout).contains("name = \"osim3_chain\""));
    let bad = dir.join("bad.toml");
    let out = std::process::Command::new(bin)
        .args(["import", &format!("{models}/unsupported_exotic.osim"), "-o"])
        .arg(&bad)
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(1));
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(
        stderr.matches("unsupported_exotic.osim:").count(),
        4,
        "{stderr}"
    );
    assert!(
        stderr.contains(":68:5: <EllipsoidJoint name=\"ellipsoid\">"),
        "{stderr}"
    );
    assert!(!bad.exists());
    let out = std::process::Command::new(bin)
        .args([
            "import",
            &format!("{models}/gait23.osim"),
            "--feet",
            "calcn_r,",
        ])
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(1));
    std::fs::remove_dir_all(&dir).ok();
}
