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

/// The default skeleton, with its floating pelvis and a floating phase whose measured loads
/// act on the feet: `generated-model/skeleton.toml`.
pub fn floating_spec_text() -> String {
    std::fs::read_to_string(root().join("generated-model/skeleton.toml")).unwrap()
}

/// The default skeleton without its floating pelvis and floating phase (cut before
/// `[floating_base]`, which ends the file): a spec with stance phases only.
pub fn stance_only_spec_text() -> String {
    let text = floating_spec_text();
    let at = text
        .find("[floating_base]")
        .expect("the default skeleton ends with its floating base");
    text[..at].to_string()
}

/// [`floating_spec_text`] written into `dir` as `floating.toml`.
pub fn write_floating_spec(dir: &Path) -> PathBuf {
    let path = dir.join("floating.toml");
    std::fs::write(&path, floating_spec_text()).unwrap();
    path
}

/// A path as a command-line argument.
pub fn s(p: &Path) -> &str {
    p.to_str().unwrap()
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

/// A small deterministic generator of numbers in [-1, 1).
pub struct Lcg(pub u64);

impl Lcg {
    pub fn next(&mut self) -> f64 {
        self.0 = self
            .0
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        ((self.0 >> 11) as f64 / (1u64 << 53) as f64) * 2.0 - 1.0
    }
}

/// `text` with the `len` bytes from `cut` (both moved back to character boundaries, within the
/// text) replaced by `insert`: a fuzzer's edit of a shipped file.
pub fn splice(text: &str, cut: usize, len: usize, insert: &str) -> String {
    let mut text = text.to_string();
    let mut at = cut.min(text.len());
    while !text.is_char_boundary(at) {
        at -= 1;
    }
    let mut end = (at + len).min(text.len());
    while !text.is_char_boundary(end) {
        end -= 1;
    }
    text.replace_range(at..end, insert);
    text
}

/// The largest difference, relative to `1 + |difference|`, over the plant's moved DOFs, between
/// its Jacobians `jq`, `jqd` (row-major `n x n`, row: the acceleration) and central differences
/// of its forward dynamics at step `h`, at `(q, qd)` under `tau` and no loads.
pub fn jacobian_against_differences(
    plant: &mut impl gaitgen::track::Plant,
    (q, qd, tau): (&[f64], &[f64], &[f64]),
    (jq, jqd): (&[f64], &[f64]),
    h: f64,
) -> f64 {
    let n = q.len();
    let moved = plant.moved().to_vec();
    let (mut up, mut down) = (vec![0.0; n], vec![0.0; n]);
    let mut worst = 0.0f64;
    for &j in &moved {
        for (wrt, jac) in [(0, jq), (1, jqd)] {
            let (mut qp, mut qm, mut vp, mut vm) =
                (q.to_vec(), q.to_vec(), qd.to_vec(), qd.to_vec());
            if wrt == 0 {
                qp[j] += h;
                qm[j] -= h;
            } else {
                vp[j] += h;
                vm[j] -= h;
            }
            plant.forward(&qp, &vp, tau, &[], &mut up);
            plant.forward(&qm, &vm, tau, &[], &mut down);
            for &i in &moved {
                let numeric = (up[i] - down[i]) / (2.0 * h);
                worst = worst.max((jac[i * n + j] - numeric).abs() / (1.0 + numeric.abs()));
            }
        }
    }
    worst
}

/// Asserts that the plant's tangent along `(dq, dqd)` at `(q, qd)` under `tau` is its
/// Jacobians `jq`, `jqd` times the direction, within 1e-9 of `1 + |product|` on the moved DOFs.
pub fn assert_tangent_is_the_jacobian(
    plant: &mut impl gaitgen::track::Plant,
    (q, qd, tau): (&[f64], &[f64], &[f64]),
    (jq, jqd): (&[f64], &[f64]),
    (dq, dqd): (&[f64], &[f64]),
) {
    let n = q.len();
    let zeros = vec![0.0; n];
    let mut tangent = vec![0.0; n];
    plant.forward_tangent(q, qd, tau, &[], dq, dqd, &zeros, &mut tangent);
    for &i in plant.moved() {
        let expected: f64 = (0..n)
            .map(|j| jq[i * n + j] * dq[j] + jqd[i * n + j] * dqd[j])
            .sum();
        assert!(
            (tangent[i] - expected).abs() < 1e-9 * (1.0 + expected.abs()),
            "row {i}: {} against {expected}",
            tangent[i]
        );
    }
}
