//! The Pinocchio fixtures' layout (`tools/pinref/floating_fixture.py`,
//! `tools/pinref/imported_fixture.py`): a floating phase's states with measured loads, and
//! Pinocchio's generalised forces and joint loads for each.

use gaitgen::Model;
use serde_json::Value;

use super::numbers;

pub struct State {
    pub q: Vec<f64>,
    pub qd: Vec<f64>,
    pub qdd: Vec<f64>,
    pub loads: Vec<[f64; 9]>,
    pub tau: Vec<f64>,
    /// Per joint name: force then moment.
    pub joint_loads: Vec<(String, [f64; 6])>,
}

/// The fixture `text` of `model`: its phase's index and its states. Checks that the fixture's
/// DOFs are the model's, in order, and its loaded segments the phase's.
pub fn fixture(model: &Model, text: &str) -> (usize, Vec<State>) {
    let f: Value = serde_json::from_str(text).expect("the fixture is JSON");
    if let Some(name) = f["model"].as_str() {
        assert_eq!(name, model.name, "the fixture's model");
    }
    let strings = |v: &Value| -> Vec<String> {
        v.as_array()
            .unwrap()
            .iter()
            .map(|d| d.as_str().unwrap().to_string())
            .collect()
    };
    let names: Vec<String> = model.dofs.iter().map(|d| d.name.clone()).collect();
    assert_eq!(
        strings(&f["dofs"]),
        names,
        "the fixture's DOFs are the model's, in order"
    );
    let phase = model
        .phase_id(f["phase"].as_str().unwrap())
        .expect("the fixture's phase");
    let supports: Vec<String> = model.phases[phase]
        .supports
        .iter()
        .map(|&b| model.segments[b].name.clone())
        .collect();
    assert_eq!(
        strings(&f["loaded_segments"]),
        supports,
        "loads in the phase's order"
    );
    let states = f["states"]
        .as_array()
        .unwrap()
        .iter()
        .map(|s| State {
            q: numbers(&s["q"]),
            qd: numbers(&s["qd"]),
            qdd: numbers(&s["qdd"]),
            loads: s["loads"]
                .as_array()
                .unwrap()
                .iter()
                .map(|l| numbers(l).try_into().expect("nine values per load"))
                .collect(),
            tau: numbers(&s["tau"]),
            joint_loads: s["joint_loads"]
                .as_object()
                .unwrap()
                .iter()
                .map(|(k, v)| (k.clone(), numbers(v).try_into().expect("six values")))
                .collect(),
        })
        .collect();
    (phase, states)
}
