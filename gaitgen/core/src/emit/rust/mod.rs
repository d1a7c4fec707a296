//! Rust emission: straight-line `let` bindings per phase, formatted with prettyplease.
//!
//! * `file`: the parts of the file around the phase functions (the `Scalar` trait, constants
//!   and index modules, `Output`, `Phase` and the dispatch on it, frames, cotangents);
//! * `trig`: the `Scalar` impls for `f64` and `f32` and the sine-cosine kernel;
//! * `phase`: each phase's module of functions;
//! * `forward`: a floating phase's mass matrix, bias and forward dynamics;
//! * `body`: a function's body, the bindings of its expression graph.
//!
//! Comments cannot travel through a token stream, so sections are emitted as marker statements
//! (`__gaitgen_section!(<index>);`) and turned into `// <label>` lines by [`format()`].

mod body;
mod file;
mod forward;
mod phase;
mod trig;

use proc_macro2::TokenStream;
use quote::quote;

use super::Options;
use super::forward::ForwardGraphs;
use super::record::{FramesGraph, PhaseGraph, VjpGraph};
use crate::expr::OpCounts;
use crate::model::Model;
use phase::{PhaseGraphs, PhaseWriter};

/// The macro name of the section markers.
const SECTION_MARKER: &str = "__gaitgen_section";

/// A floating phase's distributed method and its vector-Jacobian product, where generated.
#[derive(Clone, Debug, Default)]
pub struct Distributed {
    pub function: Option<PhaseGraph>,
    pub vjp: Option<VjpGraph>,
}

/// The whole file before formatting, and the labels of its section markers.
#[allow(clippy::too_many_arguments)] // one slice per kind of function, all per phase
pub fn file_tokens(
    model: &Model,
    phases: &[PhaseGraph],
    frames: &[Option<FramesGraph>],
    vjps: &[(Option<VjpGraph>, Option<VjpGraph>)],
    counts: &[OpCounts],
    forward: &[Option<ForwardGraphs>],
    distributed: &[Distributed],
    options: &Options,
) -> (TokenStream, Vec<String>) {
    let generic = file::generic_param(options);
    let mut writer = PhaseWriter::new(model, generic.clone());
    let phase_mods: Vec<TokenStream> = (0..model.phases.len())
        .map(|p| {
            let graphs = PhaseGraphs {
                phase: &phases[p],
                frames: frames[p].as_ref(),
                vjp: vjps[p].0.as_ref(),
                frames_vjp: vjps[p].1.as_ref(),
                counts: &counts[p],
                distributed: distributed[p].function.as_ref(),
                distributed_vjp: distributed[p].vjp.as_ref(),
            };
            let module = writer.module(p, &graphs);
            let forward = forward
                .get(p)
                .and_then(Option::as_ref)
                .map(|fg| writer.forward_module(p, fg, &phases[p]));
            quote!(#module #forward)
        })
        .collect();
    let items = [
        file::scalar_trait(model),
        trig::impls(&options.trig, options.fast_trig, !model.splines.is_empty()),
        file::splines(model),
        file::concrete_alias(options),
        file::constants(model),
        file::index_modules(model),
        file::output_type(),
        file::phase_enum(model, phases),
        file::inverse_dynamics(model, phases, &generic),
        file::frames(model, phases, &generic),
        file::cotangents(model, phases, &generic),
    ];
    (quote!(#(#items)* #(#phase_mods)*), writer.labels)
}

/// Formats the tokens and turns section markers into comments.
pub fn format(tokens: TokenStream, labels: &[String]) -> Result<String, syn::Error> {
    let file: syn::File = syn::parse2(tokens)?;
    let text = prettyplease::unparse(&file);
    let marker = format!("{SECTION_MARKER}!(");
    let mut out = String::with_capacity(text.len());
    for line in text.lines() {
        let trimmed = line.trim_start();
        let label = trimmed
            .strip_prefix(&marker)
            .and_then(|rest| rest.strip_suffix(");"))
            .and_then(|index| index.parse::<usize>().ok())
            .and_then(|index| labels.get(index));
        match label {
            Some(label) => {
                let indent = &line[..line.len() - trimmed.len()];
                out.push('\n');
                out.push_str(indent);
                out.push_str("// ");
                out.push_str(label);
            }
            None => out.push_str(line),
        }
        out.push('\n');
    }
    Ok(out)
}
