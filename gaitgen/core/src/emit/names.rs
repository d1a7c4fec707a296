//! The Rust names of the model's DOFs, joints, feet and phases in generated code.

use proc_macro2::Ident;
use quote::format_ident;

use super::GenerateError;
use crate::model::Model;
use crate::spec::PhaseKind;

/// `right_knee_x` -> `RIGHT_KNEE_X`.
pub fn constant(name: &str) -> String {
    name.to_ascii_uppercase()
}

/// `right_single_stance` -> `RightSingleStance`.
pub fn variant(name: &str) -> Ident {
    let mut out = String::new();
    let mut upper = true;
    for c in name.chars() {
        if c == '_' {
            upper = true;
        } else if upper {
            out.push(c.to_ascii_uppercase());
            upper = false;
        } else {
            out.push(c);
        }
    }
    if out.is_empty() || out.starts_with(|c: char| c.is_ascii_digit()) {
        out.insert(0, 'P');
    }
    format_ident!("{}", out)
}

/// The phase function's name: the phase name as written.
pub fn function(name: &str) -> Ident {
    format_ident!("{}", name)
}

/// The frames function of a phase: `right_single_stance` -> `right_single_stance_frames`.
pub fn frames_function(name: &str) -> Ident {
    format_ident!("{}_frames", name)
}

/// The vector-Jacobian product of a phase function: `right_single_stance_vjp`.
pub fn vjp_function(name: &str) -> Ident {
    format_ident!("{}_vjp", name)
}

/// The vector-Jacobian product of a frames function: `right_single_stance_frames_vjp`.
pub fn frames_vjp_function(name: &str) -> Ident {
    format_ident!("{}_frames_vjp", name)
}

/// The mass matrix of a floating phase: `floating` -> `floating_mass_matrix`.
pub fn mass_matrix_function(name: &str) -> Ident {
    format_ident!("{}_mass_matrix", name)
}

/// The bias of a floating phase: `floating` -> `floating_bias`.
pub fn bias_function(name: &str) -> Ident {
    format_ident!("{}_bias", name)
}

/// The forward dynamics of a floating phase: `floating` -> `floating_forward_dynamics`.
pub fn forward_function(name: &str) -> Ident {
    format_ident!("{}_forward_dynamics", name)
}

/// The distributed method of a floating phase: `floating` -> `floating_distributed`.
pub fn distributed_function(name: &str) -> Ident {
    format_ident!("{}_distributed", name)
}

/// Its vector-Jacobian product: `floating` -> `floating_distributed_vjp`.
pub fn distributed_vjp_function(name: &str) -> Ident {
    format_ident!("{}_distributed_vjp", name)
}

/// The constant naming a floating phase's loaded segments: `floating` -> `FLOATING_LOADS`.
pub fn loads_const(name: &str) -> Ident {
    format_ident!("{}_LOADS", constant(name))
}

/// Functions every generated file defines besides the phase functions.
const DISPATCHERS: [&str; 4] = [
    "inverse_dynamics",
    "frames",
    "inverse_dynamics_vjp",
    "frames_vjp",
];

/// Names that would collide once made Rust names (validation already made them identifiers,
/// unique and not keywords).
pub fn check(model: &Model) -> Result<(), GenerateError> {
    let clash = |what: &'static str, names: Vec<&str>, rust: &dyn Fn(&str) -> String| {
        for (i, a) in names.iter().enumerate() {
            for b in &names[..i] {
                if rust(a) == rust(b) {
                    return Err(GenerateError::NameClash {
                        what,
                        a: b.to_string(),
                        b: a.to_string(),
                        rust: rust(a),
                    });
                }
            }
        }
        Ok(())
    };
    clash(
        "DOF",
        model.dofs.iter().map(|d| d.name.as_str()).collect(),
        &constant,
    )?;
    clash(
        "joint",
        model.joints().map(|(_, j)| j.name.as_str()).collect(),
        &constant,
    )?;
    let feet = model.foot_names();
    clash("foot", feet, &constant)?;
    clash(
        "phase",
        model.phases.iter().map(|p| p.name.as_str()).collect(),
        &|p| variant(p).to_string(),
    )?;
    // Phase functions, frames functions, the dispatchers and the loads constants of floating
    // phases share the module's namespace.
    let mut functions: Vec<(String, String)> = DISPATCHERS
        .iter()
        .map(|d| (format!("(the generated function) {d}"), d.to_string()))
        .collect();
    for p in &model.phases {
        functions.push((p.name.clone(), function(&p.name).to_string()));
        functions.push((p.name.clone(), frames_function(&p.name).to_string()));
        functions.push((p.name.clone(), vjp_function(&p.name).to_string()));
        functions.push((p.name.clone(), frames_vjp_function(&p.name).to_string()));
        if p.kind == PhaseKind::Floating {
            functions.push((p.name.clone(), loads_const(&p.name).to_string()));
            for f in [
                mass_matrix_function,
                bias_function,
                forward_function,
                distributed_function,
                distributed_vjp_function,
            ] {
                functions.push((p.name.clone(), f(&p.name).to_string()));
            }
        }
    }
    for (i, (a, ra)) in functions.iter().enumerate() {
        if let Some((b, _)) = functions[..i].iter().find(|(_, rb)| rb == ra) {
            return Err(GenerateError::NameClash {
                what: "phase",
                a: b.clone(),
                b: a.clone(),
                rust: ra.clone(),
            });
        }
    }
    Ok(())
}
