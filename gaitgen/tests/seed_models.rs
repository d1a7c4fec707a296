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
