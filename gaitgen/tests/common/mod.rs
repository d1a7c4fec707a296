//! What the command-line tests share: running the command, the repository's files, scratch
//! space.

#![allow(dead_code)]

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

/// Runs `gaitgen` with these arguments.
pub fn gaitgen(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_gaitgen"))
        .args(args)
        .output()
        .expect("runs")
}

/// The workspace root.
pub fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .parent()
        .unwrap()
        .to_path_buf()
}

/// The default model's spec, `generated-model/skeleton.toml`.
pub fn default_spec() -> String {
    root()
        .join("generated-model/skeleton.toml")
        .display()
        .to_string()
}

/// A path in this test run's scratch folder.
pub fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("gaitgen-cli-test-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    dir.join(name)
}

/// A fresh, empty folder of its own for one test.
pub fn scratch_dir(test: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("gaitgen-cli-{}-{test}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// Output as text.
pub fn text(bytes: &[u8]) -> String {
    String::from_utf8_lossy(bytes).into_owned()
}
