//! The functions of each phase, in a module of their own: the inverse dynamics, the frames,
//! and the vector-Jacobian product of each; a floating phase's also the names of its loaded
//! segments (`<PHASE>_LOADS`).

use proc_macro2::{Literal, TokenStream};
use quote::{format_ident, quote};

use super::body::{InputNames, Operand, function_body};
use crate::emit::names;
use crate::emit::record::{FrameIds, FramesGraph, LOAD_VALUES, OutputIds, PhaseGraph, VjpGraph};
use crate::expr::analysis::live_nodes;
use crate::expr::{Graph, Id, OpCounts};
use crate::model::{Model, SegmentId};
use crate::spec::PhaseKind;

/// What the phase functions are written with, and the labels of the section markers they
/// write (see [`super::format()`]).
pub(super) struct PhaseWriter<'a> {
    pub(super) model: &'a Model,
    /// `<S: Scalar>`, or nothing for code written for one scalar type.
    pub(super) generic: TokenStream,
    /// The names of the values of `Output::values` and `Frames::values`, in order.
    output_names: Vec<String>,
    frame_names: Vec<String>,
    pub(super) labels: Vec<String>,
}

/// The recorded graphs of one phase; `None` for an optional function the phase does not
/// generate (its spec's `generate` list).
pub(super) struct PhaseGraphs<'a> {
    pub(super) phase: &'a PhaseGraph,
    pub(super) frames: Option<&'a FramesGraph>,
    pub(super) vjp: Option<&'a VjpGraph>,
    pub(super) frames_vjp: Option<&'a VjpGraph>,
    pub(super) counts: &'a OpCounts,
    /// A floating phase's distributed method and its vector-Jacobian product.
    pub(super) distributed: Option<&'a PhaseGraph>,
    pub(super) distributed_vjp: Option<&'a VjpGraph>,
}

/// Which of a floating phase's two inverse dynamics a function is.
#[derive(Clone, Copy, PartialEq, Eq)]
enum Method {
    /// The measured loads applied as they are (the phase function).
    Measured,
    /// The loads the motion needs, shared as the measured ones (`<phase>_distributed`).
    Distributed,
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
        let mut fns = vec![names::function(name)];
        fns.extend(graphs.frames.map(|_| names::frames_function(name)));
        fns.extend(graphs.vjp.map(|_| names::vjp_function(name)));
        fns.extend(graphs.frames_vjp.map(|_| names::frames_vjp_function(name)));
        // No dispatcher calls the distributed method: its names are re-exported apart, so that
        // a crate that includes the file in a private module and leaves them unused is not
        // warned.
        let mut distributed_fns = Vec::new();
        distributed_fns.extend(
            graphs
                .distributed
                .map(|_| names::distributed_function(name)),
        );
        distributed_fns.extend(
            graphs
                .distributed_vjp
                .map(|_| names::distributed_vjp_function(name)),
        );
        let distributed_use = (!distributed_fns.is_empty()).then(|| {
            quote! {
                #[allow(unused_imports)]
                pub use #module::{#(#distributed_fns),*};
            }
        });
        let f = self.phase_fn(phase, graphs.phase, graphs.counts, Method::Measured);
        let ff = graphs.frames.map(|g| self.frames_fn(phase, g));
        let v = graphs
            .vjp
            .map(|g| self.phase_vjp_fn(phase, g, graphs.phase, Method::Measured));
        let fv = graphs.frames_vjp.map(|g| self.frames_vjp_fn(phase, g));
        let d = graphs.distributed.map(|g| {
            let counts = counts_of(&g.graph, g.outputs.all().collect());
            self.phase_fn(phase, g, &counts, Method::Distributed)
        });
        let dv = graphs
            .distributed_vjp
            .map(|g| self.phase_vjp_fn(phase, g, graphs.phase, Method::Distributed));
        let loads = graphs
            .phase
            .loads
            .as_ref()
            .map(|l| self.loads_const(phase, l));
        quote! {
            #loads
            pub use #module::{#(#fns),*};
            #distributed_use
            mod #module {
                use super::*;
                #f
                #ff
                #v #fv
                #d #dv
            }
        }
    }

    /// The statements of a function computing `outputs` of `g`, and how each node is read.
    pub(super) fn body(&mut self, g: &Graph, outputs: &[Id], names: InputNames<'_>) -> Body {
        let (stmts, operand) = function_body(self.model, g, outputs, names, &mut self.labels);
        Body { stmts, operand }
    }

    /// `pub const <PHASE>_LOADS: [&str; L]`, the segments a floating phase's `loads` act on.
    fn loads_const(&self, phase: usize, loaded: &[SegmentId]) -> TokenStream {
        let ph = &self.model.phases[phase];
        let name = names::loads_const(&ph.name);
        let segments = loaded.iter().map(|&b| self.model.segments[b].name.as_str());
        let len = Literal::usize_unsuffixed(loaded.len());
        let doc = format!(
            " The segments the measured loads of phase `{}` act on, in the order of its `loads`.",
            ph.name
        );
        quote! {
            #[doc = #doc]
            pub const #name: [&str; #len] = [#(#segments),*];
        }
    }

    /// `<phase>(q, qd, qdd[, sta | , loads]) -> Output<S>`, the inverse dynamics of a phase;
    /// `<phase>_distributed(q, qd, qdd, loads)` by the distributed method.
    fn phase_fn(
        &mut self,
        phase: usize,
        pg: &PhaseGraph,
        counts: &OpCounts,
        method: Method,
    ) -> TokenStream {
        let ph = &self.model.phases[phase];
        let name = match method {
            Method::Measured => names::function(&ph.name),
            Method::Distributed => names::distributed_function(&ph.name),
        };
        let outputs: Vec<Id> = pg.outputs.all().collect();
        let stems = self.load_stems(pg);
        let inputs = InputNames {
            bar: &[],
            loads: &stems,
            qdd: None,
        };
        let body = self.body(&pg.graph, &outputs, inputs);
        let output = output_struct(&pg.outputs, &body.operand);
        let mut docs = vec![match method {
            Method::Measured => format!(" Inverse dynamics of phase `{}`.", ph.name),
            Method::Distributed => format!(
                " Inverse dynamics of phase `{}` by the distributed method (seed 001, section 4): the external loads the motion needs, shared between the loaded segments as the measured `loads` are, so that no residual is left.",
                ph.name
            ),
        }];
        match (&pg.loads, method) {
            (Some(loaded), Method::Measured) => docs.extend(self.floating_docs(phase, loaded)),
            (Some(loaded), Method::Distributed) => {
                docs.extend(self.floating_docs(phase, loaded).into_iter().take(2));
                docs.push(distributed_doc(&names::function(&ph.name).to_string()));
            }
            (None, _) => docs.push(self.stance_doc(phase, pg.double_stance)),
        }
        docs.push(counts_doc(counts));
        let extra = if pg.double_stance {
            quote!(, sta: S)
        } else if let Some(loads) = loads_param(pg) {
            quote!(, #loads)
        } else {
            quote!()
        };
        let generic = &self.generic;
        function(
            &docs,
            quote!(#name #generic(q: &[S; DOFS], qd: &[S; DOFS], qdd: &[S; DOFS] #extra) -> Output<S>),
            body.stmts,
            output,
        )
    }

    /// The Rust stems of a floating phase's loads (the segment names; with the load's index
    /// for a segment loaded twice); empty for a stance phase.
    pub(super) fn load_stems(&self, pg: &PhaseGraph) -> Vec<String> {
        let loaded = pg.loads.as_deref().unwrap_or_default();
        loaded
            .iter()
            .enumerate()
            .map(|(i, &b)| {
                let name = &self.model.segments[b].name;
                if loaded.iter().filter(|&&c| c == b).count() > 1 {
                    format!("{name}_{i}")
                } else {
                    name.clone()
                }
            })
            .collect()
    }

    /// The doc paragraphs of a floating phase's function: the base, the loads, the outputs.
    fn floating_docs(&self, phase: usize, loaded: &[SegmentId]) -> Vec<String> {
        let model = self.model;
        let ph = &model.phases[phase];
        let root = &model.segments[ph.stance].name;
        let list = |names: Vec<String>| match names.len() {
            0 => "none".to_string(),
            _ => names.join(", "),
        };
        let quoted = |b: &SegmentId| format!("`{}`", model.segments[*b].name);
        let base = model.floating.as_ref();
        let base_dofs: Vec<String> = base.map_or_else(Vec::new, |f| {
            f.dofs()
                .map(|d| format!("`{}`", model.dofs[d].name))
                .collect()
        });
        let base_name = base.map_or("floating base", |f| f.name.as_str());
        let constant = names::loads_const(&ph.name);
        vec![
            format!(
                " Floating base `{base_name}`: the kinematics and kinetics rooted at the anatomical root `{root}`, placed in the ground frame by the base's six DOFs, with measured external loads on {} (in the order of [`{constant}`]) instead of ground contact.",
                list(loaded.iter().map(quoted).collect())
            ),
            " `loads[i]` is the load on segment `i` of that list, as OpenSim's `ExternalForce` takes it, all in the ground frame: the force (x, y, z; N), its point of application (x, y, z; m) and a free torque (x, y, z; N m), indexed by the constants of [`load`]. Its wrench is the force with the moment `point x force + torque` about the ground origin.".to_string(),
            format!(
                " The outputs: the `tau` of the base's DOFs ({}) are the residuals, what the base must add to the measured loads for the motion (forces along the ground X, Y, Z in N; moments about the root's origin on the rotation axes in N m; zero for consistent data); the rollover DOF's `tau` is 0; the ground reactions of a loaded foot are its measured load (centre of pressure and free moment from it), of the other feet zero.",
                list(base_dofs)
            ),
        ]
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
        let rooted = match (ph.kind, &self.model.floating) {
            (PhaseKind::Floating, Some(base)) => format!(
                "the kinematics rooted at `{stance}` through the floating base `{}`, in the ground frame",
                base.name
            ),
            _ => format!("the kinematics rooted at `{stance}`, in its ground frame"),
        };
        let docs = [
            format!(
                " Frames of the anatomical root and of every foot in phase `{}`: {rooted}.",
                ph.name
            ),
            counts_doc(&counts_of(&fg.graph, fg.outputs())),
        ];
        let body = self.body(&fg.graph, &fg.outputs(), InputNames::default());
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
    /// a phase function; of a floating phase `<phase>_vjp(q, qd, qdd, loads, bar) ->
    /// (Cotangents<S>, [[S; 9]; L])`, with the cotangents of the loads.
    fn phase_vjp_fn(
        &mut self,
        phase: usize,
        vg: &VjpGraph,
        pg: &PhaseGraph,
        method: Method,
    ) -> TokenStream {
        let ph = &self.model.phases[phase];
        let (name, forward) = match method {
            Method::Measured => (names::vjp_function(&ph.name), names::function(&ph.name)),
            Method::Distributed => (
                names::distributed_vjp_function(&ph.name),
                names::distributed_function(&ph.name),
            ),
        };
        let forward = forward.to_string();
        let what = if pg.floating() {
            "the cotangents of `q`, `qd`, `qdd` and, second, of `loads` (in the layout of `loads`) for cotangents `bar` of its outputs (in the order of [`Output::values`])"
        } else {
            "the cotangents of `q`, `qd` and `qdd` for cotangents `bar` of its outputs (in the order of [`Output::values`]); `sta` is held fixed"
        };
        let docs = [
            format!(" The vector-Jacobian product of [`{forward}`]: {what}."),
            counts_doc(&counts_of(&vg.graph, vg.outputs())),
        ];
        let stems = cotangent_stems(&self.output_names);
        let load_stems = self.load_stems(pg);
        let inputs = InputNames {
            bar: &stems,
            loads: &load_stems,
            qdd: None,
        };
        let body = self.body(&vg.graph, &vg.outputs(), inputs);
        let [q, qd, qdd] = [&vg.q, &vg.qd, &vg.qdd].map(|ids| array_of(ids, &body.operand));
        let cotangents = quote!(Cotangents { q: #q, qd: #qd, qdd: #qdd });
        let generic = &self.generic;
        let (extra, returns, value) = if let Some(loads) = loads_param(pg) {
            let len = Literal::usize_unsuffixed(vg.loads.len() / LOAD_VALUES);
            let per_load = vg
                .loads
                .chunks(LOAD_VALUES)
                .map(|c| array_of(c, &body.operand));
            (
                quote!(#loads,),
                quote!((Cotangents<S>, [[S; 9]; #len])),
                quote!((#cotangents, [#(#per_load),*])),
            )
        } else if pg.double_stance {
            (quote!(sta: S,), quote!(Cotangents<S>), cotangents)
        } else {
            (quote!(), quote!(Cotangents<S>), cotangents)
        };
        function(
            &docs,
            quote!(#name #generic(q: &[S; DOFS], qd: &[S; DOFS], qdd: &[S; DOFS], #extra bar: &[S; OUTPUT_VALUES]) -> #returns),
            body.stmts,
            value,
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
        let inputs = InputNames {
            bar: &stems,
            loads: &[],
            qdd: None,
        };
        let body = self.body(&vg.graph, &vg.outputs(), inputs);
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

/// The doc paragraph of a distributed method's rule and outputs.
fn distributed_doc(measured: &str) -> String {
    format!(
        " The rule (`gaitgen`'s README, \"Measured gait\"): the inverse dynamics without the loads leaves at the base the total external force `F` and moment `M` the motion needs; with `L` the sum of the loads' vertical forces, each loaded segment takes the force `s F`, `s` its vertical force over `L`, at its measured centre of pressure moved by one correction common to all (so that the moments add up to `M`), and the share `s` of the total's free moment. A set that does not count as loaded is passed as zero (`gaitgen id`: 20 N or less); with no vertical load at all nothing is applied and the residuals stay. The outputs are as [`{measured}`]'s: the base's `tau` are zero but for rounding, and a loaded foot's ground reaction is its share."
    )
}

/// `loads: &[[S; 9]; L]`, the measured-loads parameter of a floating phase's functions.
pub(super) fn loads_param(pg: &PhaseGraph) -> Option<TokenStream> {
    let len = Literal::usize_unsuffixed(pg.loads.as_ref()?.len());
    Some(quote!(loads: &[[S; 9]; #len]))
}

/// A function's statements and how its nodes are read.
pub(super) struct Body {
    pub(super) stmts: Vec<TokenStream>,
    pub(super) operand: Vec<Operand>,
}

/// A generated function: its doc paragraphs, the lints its straight-line code trips,
/// `pub fn <signature> { <statements> <value> }`.
pub(super) fn function(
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
pub(super) fn counts_of(g: &Graph, outputs: Vec<Id>) -> OpCounts {
    OpCounts::of(g, &live_nodes(g, outputs))
}

/// The doc line ` Operation counts: <counts>.`
pub(super) fn counts_doc(counts: &OpCounts) -> String {
    format!(" Operation counts: {counts}.")
}

/// `[a, b, ...]` of the nodes' operands.
pub(super) fn array_of(ids: &[Id], operand: &[Operand]) -> TokenStream {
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
