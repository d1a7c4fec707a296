//! The resolved model as JSON, for tools built on gaitgen (`gaitgen describe SPEC --json`).
//!
//! Layout (documented in the README): `name`, `gravity`, `ground_frame` (`gaitgen` or
//! `opensim`), `body`, `total_mass`, `segments` in
//! canonical topological order (the ground is not one), each with `name`, `parent`, `children`,
//! `mass`, `com`, `inertia` (3x3) and `joint` {`name`, `axes`, `origin`, `dofs`} (null for the
//! root); `rollover` {`dof`, `feet`: [{`segment`, `rocker` {`radius`, `centre`} or `polynomial`
//! {`x`, `y`, `z`}}]}; `dofs` in order, each {`name`, `joint`, `axis`} (null joint and axis for
//! the rollover DOF); `phases`, each {`name`, `kind`, `stance`, `support`, `heel_strike`}.
//! A number that is a runtime parameter is written `{"param": NAME}`.

use serde_json::{Value as Json, json};

use crate::model::{AnkleProfile, DofOwner, JointKind, Model, Value};
use crate::spec::PhaseKind;

pub fn to_json(model: &Model) -> Json {
    let num = |v: &Value| match v {
        Value::Fixed(x) => json!(x),
        Value::Param(p) => json!({ "param": model.params[*p].name }),
    };
    let num3 = |v: &[Value; 3]| Json::Array(v.iter().map(num).collect());
    let name = |s: usize| json!(model.segments[s].name);
    let segments: Vec<Json> = model
        .segments
        .iter()
        .map(|s| {
            let joint = s.joint.as_ref().map(|j| {
                let dofs = j
                    .dofs()
                    .map(|d| json!(model.dofs[d].name))
                    .collect::<Vec<_>>();
                match j.kind {
                    JointKind::Rotation(axes) => json!({
                        "name": j.name,
                        "axes": axes.to_string(),
                        "origin": num3(&j.origin),
                        "dofs": dofs,
                    }),
                    JointKind::General { index, .. } => {
                        json!({
                            "name": j.name,
                            "general": general_json(&model.general_joints[index], model),
                            "dofs": dofs,
                        })
                    }
                }
            });
            json!({
                "name": s.name,
                "parent": s.parent.map(name),
                "children": s.children.iter().map(|&c| name(c)).collect::<Vec<_>>(),
                "mass": num(&s.mass),
                "com": num3(&s.com),
                "inertia": s.inertia.iter().map(num3).collect::<Vec<_>>(),
                "joint": joint,
            })
        })
        .collect();
    let feet: Vec<Json> = model
        .rollover
        .feet
        .iter()
        .map(|f| match &f.profile {
            AnkleProfile::Rocker { radius, centre } => json!({
                "segment": name(f.segment),
                "rocker": { "radius": num(radius), "centre": num3(centre) },
            }),
            AnkleProfile::Polynomial { coeffs } => {
                let list = |k: usize| coeffs[k].iter().map(num).collect::<Vec<_>>();
                json!({
                    "segment": name(f.segment),
                    "polynomial": { "x": list(0), "y": list(1), "z": list(2) },
                })
            }
        })
        .collect();
    let dofs: Vec<Json> = model
        .dofs
        .iter()
        .map(|d| match d.owner {
            DofOwner::Rollover => json!({ "name": d.name, "joint": null, "axis": null }),
            DofOwner::Joint { segment, axis } => {
                let j = model.segments[segment]
                    .joint
                    .as_ref()
                    .expect("a DOF's segment has a joint");
                match j.kind {
                    JointKind::Rotation(axes) => json!({
                        "name": d.name,
                        "joint": j.name,
                        "axis": axes.axes()[axis].letter().to_string(),
                    }),
                    JointKind::General { index, .. } => json!({
                        "name": d.name,
                        "joint": j.name,
                        "axis": null,
                        "translational": model.general_joints[index].is_translational(axis),
                    }),
                }
            }
            DofOwner::Floating { index } => {
                let base = model.floating.as_ref().expect("a floating DOF has a base");
                let (kind, axis) = match index.checked_sub(3) {
                    None => ("translation", ["X", "Y", "Z"][index].to_string()),
                    Some(k) => ("rotation", base.rotation.axes()[k].letter().to_string()),
                };
                json!({
                    "name": d.name,
                    "joint": base.name,
                    "axis": axis,
                    "floating": kind,
                })
            }
        })
        .collect();
    let phases: Vec<Json> = model
        .phases
        .iter()
        .map(|p| {
            json!({
                "name": p.name,
                "kind": match p.kind {
                    PhaseKind::SingleStance => "single_stance",
                    PhaseKind::DoubleStance => "double_stance",
                    PhaseKind::Floating => "floating",
                },
                "stance": name(p.stance),
                "support": p.supports.iter().map(|&s| name(s)).collect::<Vec<_>>(),
                "heel_strike": p.heel_strike.map(name),
            })
        })
        .collect();
    json!({
        "name": model.name,
        "gravity": model.gravity,
        "ground_frame": model.ground_frame.name(),
        "body": model.body.map(|b| json!({ "mass": b.mass, "height": b.height })),
        "total_mass": model.total_mass(),
        "segments": segments,
        "rollover": { "dof": model.dofs[model.rollover.dof].name, "feet": feet },
        "dofs": dofs,
        "phases": phases,
    })
}

/// A general joint as JSON: its frames (rotation rows, origin) and steps.
fn general_json(g: &crate::model::GeneralJoint, model: &Model) -> Json {
    use crate::model::{Amount, Function, StepKind};
    let frame = |f: &crate::model::Frame| json!({ "rotation": f.rotation, "origin": f.origin });
    let steps: Vec<Json> = g
        .steps
        .iter()
        .map(|s| {
            let kind = match s.kind {
                StepKind::Rotation => "rotation",
                StepKind::Translation => "translation",
            };
            let amount = match &s.amount {
                Amount::Constant(c) => json!({ "constant": c }),
                Amount::Dof { dof, function } => {
                    let f = match function {
                        Function::Identity => json!("identity"),
                        Function::Linear { slope, intercept } => {
                            json!({ "linear": [slope, intercept] })
                        }
                        Function::Polynomial(c) => json!({ "polynomial": c }),
                        Function::Spline { index, scale } => {
                            let sp = &model.splines[*index];
                            let y: Vec<f64> = sp.coeffs.iter().map(|c| c[0]).collect();
                            json!({ "spline": { "x": sp.x, "y": y }, "scale": scale })
                        }
                    };
                    json!({ "dof": dof, "function": f })
                }
            };
            json!({ "kind": kind, "axis": s.axis, "amount": amount })
        })
        .collect();
    json!({
        "parent_frame": frame(&g.parent_frame),
        "child_frame": frame(&g.child_frame),
        "steps": steps,
    })
}
