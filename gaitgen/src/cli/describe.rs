//! `gaitgen describe SPEC [--json]`: the resolved model.

use std::io::Write;
use std::path::Path;

use super::{CliError, Scale, load, write_err};
use crate::model::{JointKind, Model};

pub(super) fn run(
    spec: &Path,
    json: bool,
    scale: Scale,
    out: &mut dyn Write,
) -> Result<(), CliError> {
    let model = load(spec, scale)?;
    if json {
        let text = serde_json::to_string_pretty(&crate::describe::to_json(&model))
            .map_err(|e| super::message(format!("cannot format JSON: {e}")))?;
        writeln!(out, "{text}").map_err(write_err)
    } else {
        tree(&model, out).map_err(write_err)
    }
}

/// The anatomical tree, one segment a line, indented by depth.
fn tree(model: &Model, out: &mut dyn Write) -> std::io::Result<()> {
    writeln!(
        out,
        "model `{}`, total mass {:.3} kg, gravity {:?}, ground frame {}",
        model.name,
        model.total_mass(),
        model.gravity,
        model.ground_frame.name()
    )?;
    let mut stack = vec![(0usize, 0usize)];
    while let Some((s, depth)) = stack.pop() {
        let seg = &model.segments[s];
        let joint = match &seg.joint {
            Some(j) => {
                let dofs: Vec<&str> = j.dofs().map(|d| model.dofs[d].name.as_str()).collect();
                let kind = match j.kind {
                    JointKind::Rotation(axes) => axes.to_string(),
                    JointKind::General { index, .. } => {
                        format!("general, {} steps", model.general_joints[index].steps.len())
                    }
                };
                format!("  joint `{}` {kind} ({})", j.name, dofs.join(", "))
            }
            None => "  (root)".into(),
        };
        writeln!(
            out,
            "{}{}  {:.4} kg{}",
            "  ".repeat(depth),
            seg.name,
            seg.mass.nominal(model),
            joint
        )?;
        stack.extend(seg.children.iter().rev().map(|&c| (c, depth + 1)));
    }
    let feet: Vec<&str> = model.foot_names();
    writeln!(
        out,
        "rollover DOF `{}` for {}",
        model.dofs[model.rollover.dof].name,
        feet.join(", ")
    )?;
    for p in &model.phases {
        let supports: Vec<&str> = p
            .supports
            .iter()
            .map(|&s| model.segments[s].name.as_str())
            .collect();
        writeln!(
            out,
            "phase `{}`: stance {}, support [{}]",
            p.name,
            model.segments[p.stance].name,
            supports.join(", ")
        )?;
    }
    Ok(())
}
