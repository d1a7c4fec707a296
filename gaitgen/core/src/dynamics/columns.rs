//! The names and values of a phase function's outputs, in one flat order: the columns of the
//! CSV interface (`tau.<dof>`, `force.<joint>.x|y|z`, `moment.<joint>.x|y|z`,
//! `grf.<foot>.x|y|z`, `grm.<foot>.x|y|z`, `cop.<foot>.x|y` (`x|z` in OpenSim's ground
//! frame), `free_moment.<foot>`) and of the generated code's `Output::values`.

use crate::dynamics::Output;
use crate::model::Model;

/// The output column names, in order.
pub fn output_columns(model: &Model) -> Vec<String> {
    let mut cols: Vec<String> = model
        .dofs
        .iter()
        .map(|d| format!("tau.{}", d.name))
        .collect();
    for kind in ["force", "moment"] {
        for (_, j) in model.joints() {
            cols.extend(["x", "y", "z"].map(|a| format!("{kind}.{}.{a}", j.name)));
        }
    }
    let feet: Vec<&str> = model.foot_names();
    for kind in ["grf", "grm"] {
        for foot in &feet {
            cols.extend(["x", "y", "z"].map(|a| format!("{kind}.{foot}.{a}")));
        }
    }
    for foot in &feet {
        let plane = model.ground_frame.plane();
        cols.extend(plane.map(|a| format!("cop.{foot}.{a}")));
    }
    cols.extend(feet.iter().map(|foot| format!("free_moment.{foot}")));
    cols
}

/// The output values in the order of [`output_columns`].
pub fn output_values(model: &Model, out: &Output<f64>, values: &mut Vec<f64>) {
    values.clear();
    values.resize(output_count(model), 0.0);
    output_values_into(model, out, values);
}

/// The number of output values (and columns) of a model.
pub fn output_count(model: &Model) -> usize {
    let (joints, feet) = (model.joints().count(), model.rollover.feet.len());
    model.dofs.len() + 6 * joints + 9 * feet
}

/// The output values written into `values` (of length [`output_count`]; extra slots are left
/// alone, missing ones dropped), allocating nothing.
pub fn output_values_into(model: &Model, out: &Output<f64>, values: &mut [f64]) {
    let all = out
        .tau
        .iter()
        .copied()
        .chain(
            model
                .joints()
                .flat_map(|(b, _)| out.joint_force[b].iter().copied()),
        )
        .chain(
            model
                .joints()
                .flat_map(|(b, _)| out.joint_moment[b].iter().copied()),
        )
        .chain(out.ground.iter().flat_map(|g| g.force.iter().copied()))
        .chain(out.ground.iter().flat_map(|g| g.moment.iter().copied()))
        .chain(out.ground.iter().flat_map(|g| g.cop))
        .chain(out.ground.iter().map(|g| g.free_moment));
    for (slot, x) in values.iter_mut().zip(all) {
        *slot = x;
    }
}
