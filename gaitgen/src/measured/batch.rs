//! Many trials at once (`gaitgen id SPEC --batch DIR`): the trials of a folder, each run
//! through the whole chain on its own thread (rayon), and one summary row per trial.
//!
//! A folder's trials, in name order:
//!
//! * every C3D file (`NAME.c3d`): its points and its force plates;
//! * every OpenSim coordinates file (`NAME.mot` or `NAME.sto`) that is not itself a ground
//!   reaction file (`*_grf.mot`, `*_grf.sto`), with the ground reactions of
//!   `NAME_grf.mot` (or `.sto`) beside it, where there is one; a coordinates file named
//!   `NAME_ik.mot` (as OpenSim's inverse kinematics names it) takes `NAME_grf.mot`.
//!
//! Every other option (`--loads`, `--coordinate-map`, `--cutoff`, `--phase`, `--frame`,
//! `--method`, `--from`, `--to`) applies to every trial.

use std::path::{Path, PathBuf};

use rayon::prelude::*;

use super::{Analysis, IdError, Request, fail};
use crate::model::Model;

/// One trial of a folder: its name (the file stem), its coordinates and its ground reactions.
#[derive(Clone, Debug, PartialEq)]
pub struct Trial {
    pub name: String,
    pub coordinates: PathBuf,
    pub grf: Option<PathBuf>,
}

fn extension(path: &Path) -> String {
    path.extension()
        .and_then(|e| e.to_str())
        .unwrap_or("")
        .to_ascii_lowercase()
}

fn stem(path: &Path) -> String {
    path.file_stem()
        .and_then(|s| s.to_str())
        .unwrap_or("")
        .to_string()
}

fn is_grf(stem: &str) -> bool {
    stem.to_ascii_lowercase().ends_with("_grf")
}

/// The trials of `dir` (see the module documentation), in name order; an error if the
/// folder cannot be read or holds none.
pub fn find_trials(dir: &Path) -> Result<Vec<Trial>, IdError> {
    let entries = std::fs::read_dir(dir).map_err(|e| {
        IdError::Message(format!(
            "--batch {}: cannot read the folder: {e}",
            dir.display()
        ))
    })?;
    let mut files: Vec<PathBuf> = entries
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.is_file())
        .collect();
    files.sort();
    let grf_of = |base: &str| -> Option<PathBuf> {
        ["mot", "sto"]
            .iter()
            .map(|ext| dir.join(format!("{base}_grf.{ext}")))
            .find(|p| p.is_file())
    };
    let mut trials = Vec::new();
    for path in &files {
        let (ext, name) = (extension(path), stem(path));
        match ext.as_str() {
            "c3d" => trials.push(Trial {
                name,
                coordinates: path.clone(),
                grf: Some(path.clone()),
            }),
            "mot" | "sto" if !is_grf(&name) => trials.push(Trial {
                grf: name
                    .strip_suffix("_ik")
                    .and_then(grf_of)
                    .or_else(|| grf_of(&name)),
                coordinates: path.clone(),
                name,
            }),
            _ => {}
        }
    }
    if trials.is_empty() {
        return fail(format!(
            "--batch {}: no trials (C3D files, or OpenSim .mot / .sto coordinates) in the folder",
            dir.display()
        ));
    }
    Ok(trials)
}

/// Runs every trial through [`super::run`] with the options of `request` (its coordinates
/// and ground reactions replaced by each trial's), across the cores; the results in the
/// order of `trials`.
pub fn run_all(
    model: &Model,
    trials: &[Trial],
    request: &Request,
) -> Vec<Result<Analysis, IdError>> {
    trials
        .par_iter()
        .map(|trial| {
            let request = Request {
                coordinates: trial.coordinates.clone(),
                grf: trial.grf.clone(),
                ..request.clone()
            };
            super::run(model, &request)
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn trials_pair_coordinates_with_their_ground_reactions() {
        let dir = std::env::temp_dir().join(format!("gaitgen-batch-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        for f in [
            "walk1_ik.mot",
            "walk1_grf.mot",
            "walk2.sto",
            "walk2_grf.sto",
            "static.mot",
            "trial3.c3d",
            "notes.txt",
        ] {
            std::fs::write(dir.join(f), "").unwrap();
        }
        let trials = find_trials(&dir).unwrap();
        let got: Vec<(&str, Option<String>)> = trials
            .iter()
            .map(|t| {
                (
                    t.name.as_str(),
                    t.grf
                        .as_ref()
                        .map(|g| g.file_name().unwrap().to_string_lossy().into_owned()),
                )
            })
            .collect();
        assert_eq!(
            got,
            [
                ("static", None),
                ("trial3", Some("trial3.c3d".to_string())),
                ("walk1_ik", Some("walk1_grf.mot".to_string())),
                ("walk2", Some("walk2_grf.sto".to_string())),
            ]
        );
        std::fs::remove_dir_all(&dir).unwrap();
        let empty =
            std::env::temp_dir().join(format!("gaitgen-batch-empty-{}", std::process::id()));
        std::fs::create_dir_all(&empty).unwrap();
        let e = find_trials(&empty).unwrap_err().to_string();
        assert!(e.contains("no trials"), "{e}");
        std::fs::remove_dir_all(&empty).unwrap();
    }
}
