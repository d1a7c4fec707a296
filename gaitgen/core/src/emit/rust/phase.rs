//! The functions of each phase, in a module of their own: the inverse dynamics, the frames,
//! and the vector-Jacobian product of each.

use proc_macro2::TokenStream;
use quote::{format_ident, quote};

use super::body::{Operand, function_body};
use crate::emit::names;
use crate::emit::record::{FrameIds, FramesGraph, OutputIds, PhaseGraph, VjpGraph};
use crate::expr::analysis::live_nodes;
use crate::expr::{Graph, Id, OpCounts};
use crate::model::Model;

/// What the phase functions are written with, and the labels of the section markers they
/// write (see [`super::format()`]).
pub(super) struct PhaseWriter<'a> {
    model: &'a Model,
    /// `<S: Scalar>`, or nothing for code written for one scalar type.
    generic: TokenStream,
    /// The names of the values of `Output::values` and `Frames::values`, in order.
    output_names: Vec<String>,
    frame_names: Vec<String>,
    pub(super) labels: Vec<String>,
}

/// The recorded graphs of one phase.
pub(super) struct PhaseGraphs<'a> {
    pub(super) phase: &'a PhaseGraph,
    pub(super) frames: &'a FramesGraph,
    pub(super) vjp: &'a VjpGraph,
    pub(super) frames_vjp: &'a VjpGraph,
    pub(super) counts: &'a OpCounts,
}

impl<'a> PhaseWriter<'a> {
    pub(super) fn new(model: &'a Model, generic: TokenStream) -> PhaseWriter<'a> {
        PhaseWriter {
            model,
            generic,
            output_names: crate::dynamics::columns::output_columns(model),
            frame_names: crate::emit::record::frame_value_names(model),
            labels: Vec::new(),
        }
    }

    /// `pub use phase_<name>::{..}; mod phase_<name> { use super::*; <its four functions> }`.
    /// The compiler's code-generation units follow modules, so the phases compile in parallel.
    pub(super) fn module(&mut self, phase: usize, graphs: &PhaseGraphs) -> TokenStream {
        let name = &self.model.phases[phase].name;
        let module = format_ident!("phase_{}", name);
        let fns = [
            names::function(name),
            names::frames_function(name),
            names::vjp_function(name),
            names::frames_vjp_function(name),
        ];
        let f = self.phase_fn(phase, graphs.phase, graphs.counts);
        let ff = self.frames_fn(phase, graphs.frames);
        let v = self.phase_vjp_fn(phase, graphs.vjp, graphs.phase.double_stance);
        let fv = self.frames_vjp_fn(phase, graphs.frames_vjp);
        quote! {
            pub use #module::{#(#fns),*};
            mod #module {
                use super::*;
                #f
                #ff
                #v #fv
            }
        }
    }

    /// The statements of a function computing `outputs` of `g`, and how each node is read.
    fn body(&mut self, g: &Graph, outputs: &[Id], bar_names: &[String]) -> Body {
        let (stmts, operand) = function_body(self.model, g, outputs, bar_names, &mut self.labels);
        Body { stmts, operand }
    }

    /// `<phase>(q, qd, qdd[, sta]) -> Output<S>`, the inverse dynamics of a phase.
    fn phase_fn(&mut self, phase: usize, pg: &PhaseGraph, counts: &OpCounts) -> TokenStream {
        let ph = &self.model.phases[phase];
        let name = names::function(&ph.name);
        let outputs: Vec<Id> = pg.outputs.all().collect();
        let body = self.body(&pg.graph, &outputs, &[]);
        let output = output_struct(&pg.outputs, &body.operand);
        let docs = [
            format!(" Inverse dynamics of phase `{}`.", ph.name),
            self.stance_doc(phase, pg.double_stance),
            counts_doc(counts),
        ];
        let sta = if pg.double_stance {
            quote!(, sta: S)
        } else {
            quote!()
        };
        let generic = &self.generic;
        function(
            &docs,
            quote!(#name #generic(q: &[S; DOFS], qd: &[S; DOFS], qdd: &[S; DOFS] #sta) -> Output<S>),
            body.stmts,
            output,
        )
    }

    /// The phase's stance in its function's docs: the stance foot, or the root and the share
    /// `sta` in double stance.
    fn stance_doc(&self, phase: usize, double_stance: bool) -> String {
        let ph = &self.model.phases[phase];
        let stance = &self.model.segments[ph.stance].name;
        if !double_stance {
            return format!(" Single stance on `{stance}`.");
        }
        let heel = ph
            .heel_strike
            .map(|h| self.model.segments[h].name.as_str())
            .unwrap_or(stance);
        format!(
            " Double stance rooted at `{stance}`; `sta` is the share of the ground reaction taken by `{heel}`, from 0 to 1."
        )
    }

    /// `frames_<phase>(q, qd) -> Frames<S>`, the frames of the root and the feet in a phase.
    fn frames_fn(&mut self, phase: usize, fg: &FramesGraph) -> TokenStream {
        let ph = &self.model.phases[phase];
        let name = names::frames_function(&ph.name);
        let stance = &self.model.segments[ph.stance].name;
        let docs = [
            format!(
                " Frames of the anatomical root and of every foot in phase `{}`: the kinematics rooted at `{stance}`, in its ground frame.",
                ph.name
            ),
            counts_doc(&counts_of(&fg.graph, fg.outputs())),
        ];
        let body = self.body(&fg.graph, &fg.outputs(), &[]);
        let root = frame_struct(&fg.root, &body.operand);
        let feet = fg.feet.iter().map(|f| frame_struct(f, &body.operand));
        let generic = &self.generic;
        function(
            &docs,
            quote!(#name #generic(q: &[S; DOFS], qd: &[S; DOFS]) -> Frames<S>),
            body.stmts,
            quote! {
                Frames {
                    root: #root,
                    feet: [#(#feet),*],
                }
            },
        )
    }

    /// `<phase>_vjp(q, qd, qdd[, sta], bar) -> Cotangents<S>`, the vector-Jacobian product of
    /// a phase function.
    fn phase_vjp_fn(&mut self, phase: usize, vg: &VjpGraph, double_stance: bool) -> TokenStream {
        let ph = &self.model.phases[phase];
        let name = names::vjp_function(&ph.name);
        let forward = names::function(&ph.name).to_string();
        let docs = [
            format!(
                " The vector-Jacobian product of [`{forward}`]: the cotangents of `q`, `qd` and `qdd` for cotangents `bar` of its outputs (in the order of [`Output::values`]); `sta` is held fixed."
            ),
            counts_doc(&counts_of(&vg.graph, vg.outputs())),
        ];
        let stems = cotangent_stems(&self.output_names);
        let body = self.body(&vg.graph, &vg.outputs(), &stems);
        let [q, qd, qdd] = [&vg.q, &vg.qd, &vg.qdd].map(|ids| array_of(ids, &body.operand));
        let sta = if double_stance {
            quote!(sta: S,)
        } else {
            quote!()
        };
        let generic = &self.generic;
        function(
            &docs,
            quote!(#name #generic(q: &[S; DOFS], qd: &[S; DOFS], qdd: &[S; DOFS], #sta bar: &[S; OUTPUT_VALUES]) -> Cotangents<S>),
            body.stmts,
            quote!(Cotangents { q: #q, qd: #qd, qdd: #qdd }),
        )
    }

    /// `frames_<phase>_vjp(q, qd, bar) -> FrameCotangents<S>`, the vector-Jacobian product of
    /// a frames function.
    fn frames_vjp_fn(&mut self, phase: usize, vg: &VjpGraph) -> TokenStream {
        let ph = &self.model.phases[phase];
        let name = names::frames_vjp_function(&ph.name);
        let forward = names::frames_function(&ph.name).to_string();
        let docs = [
            format!(
                " The vector-Jacobian product of [`{forward}`]: the cotangents of `q` and `qd` for cotangents `bar` of its values (in the order of [`Frames::values`])."
            ),
            counts_doc(&counts_of(&vg.graph, vg.outputs())),
        ];
        let stems = cotangent_stems(&self.frame_names);
        let body = self.body(&vg.graph, &vg.outputs(), &stems);
        let [q, qd] = [&vg.q, &vg.qd].map(|ids| array_of(ids, &body.operand));
        let generic = &self.generic;
        function(
            &docs,
            quote!(#name #generic(q: &[S; DOFS], qd: &[S; DOFS], bar: &[S; FRAME_VALUES]) -> FrameCotangents<S>),
            body.stmts,
            quote!(FrameCotangents { q: #q, qd: #qd }),
        )
    }
}

/// A function's statements and how its nodes are read.
struct Body {
    stmts: Vec<TokenStream>,
    operand: Vec<Operand>,
}

/// A generated function: its doc paragraphs, the lints its straight-line code trips,
/// `pub fn <signature> { <statements> <value> }`.
fn function(
    docs: &[String],
    signature: TokenStream,
    stmts: Vec<TokenStream>,
    value: TokenStream,
) -> TokenStream {
    let (first, rest) = docs.split_first().expect("a function has docs");
    quote! {
        #[doc = #first]
        #(
            #[doc = ""]
            #[doc = #rest]
        )*
        #[allow(unused_variables, clippy::too_many_lines, clippy::similar_names, clippy::let_and_return)]
        pub fn #signature {
            #(#stmts)*
            #value
        }
    }
}

/// The operation counts of the live part of a graph.
fn counts_of(g: &Graph, outputs: Vec<Id>) -> OpCounts {
    OpCounts::of(g, &live_nodes(g, outputs))
}

/// The doc line ` Operation counts: <counts>.`
fn counts_doc(counts: &OpCounts) -> String {
    format!(" Operation counts: {counts}.")
}

/// `[a, b, ...]` of the nodes' operands.
fn array_of(ids: &[Id], operand: &[Operand]) -> TokenStream {
    let items = ids.iter().map(|id| operand[id.index()].tokens());
    quote!([#(#items),*])
}

/// The `Output { .. }` literal of a phase function's outputs.
fn output_struct(outputs: &OutputIds, operand: &[Operand]) -> TokenStream {
    let OutputIds {
        tau,
        joint_force,
        joint_moment,
        ground_force,
        ground_moment,
        cop,
        free_moment,
    } = outputs;
    let scalars = |ids: &[Id]| array_of(ids, operand);
    let arrays = |vs: Vec<TokenStream>| quote!([#(#vs),*]);
    let vectors = |vs: &[[Id; 3]]| arrays(vs.iter().map(|v| scalars(v)).collect());
    let (tau, fm) = (scalars(tau), scalars(free_moment));
    let (jf, jm) = (vectors(joint_force), vectors(joint_moment));
    let (gf, gm) = (vectors(ground_force), vectors(ground_moment));
    let cop = arrays(cop.iter().map(|c| scalars(c)).collect());
    quote! {
        Output {
            tau: #tau,
            joint_force: #jf,
            joint_moment: #jm,
            ground_force: #gf,
            ground_moment: #gm,
            cop: #cop,
            free_moment: #fm,
        }
    }
}

/// The `Frame { .. }` literal of a frame's values.
fn frame_struct(f: &FrameIds, operand: &[Operand]) -> TokenStream {
    let [p, v, w] =
        [&f.position, &f.velocity, &f.angular_velocity].map(|ids| array_of(ids, operand));
    let r = f.rotation.iter().map(|row| array_of(row, operand));
    quote! {
        Frame {
            position: #p,
            rotation: [#(#r),*],
            velocity: #v,
            angular_velocity: #w,
        }
    }
}

/// Rust stems of the cotangent inputs: the value names with `.` as `_`, and the index added to
/// any that would come out the same (`a.angular_velocity.x` and `a_angular.velocity.x`).
fn cotangent_stems(names: &[String]) -> Vec<String> {
    let plain: Vec<String> = names.iter().map(|n| n.replace('.', "_")).collect();
    plain
        .iter()
        .enumerate()
        .map(|(j, p)| {
            if plain.iter().filter(|q| *q == p).count() > 1 {
                format!("{p}_{j}")
            } else {
                p.clone()
            }
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::cotangent_stems;

    #[test]
    fn cotangent_names_that_would_clash_get_their_index() {
        let names = ["a.angular_velocity.x", "a_angular.velocity.x", "tau.knee"].map(String::from);
        assert_eq!(
            cotangent_stems(&names),
            [
                "a_angular_velocity_x_0",
                "a_angular_velocity_x_1",
                "tau_knee"
            ]
        );
    }
}
