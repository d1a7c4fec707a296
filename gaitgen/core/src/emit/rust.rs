//! Rust emission: straight-line `let` bindings per phase, formatted with prettyplease.
//!
//! Comments cannot travel through a token stream, so sections are emitted as marker statements
//! (`__gaitgen_section!("...");`) and turned into `// ...` lines after formatting.

use proc_macro2::{Ident, Literal, TokenStream};
use quote::{format_ident, quote};

use super::record::{FrameIds, FramesGraph, InputRef, OutputIds, PhaseGraph, VjpGraph};
use super::{Options, TrigSource, names};
use crate::expr::analysis::live_nodes;
use crate::expr::{Graph, Id, Node, OpCounts};
use crate::model::{DofOwner, Model};

const SECTION_MARKER: &str = "__gaitgen_section";

/// How a node is referred to in code.
#[derive(Clone)]
enum Operand {
    /// A `let` binding.
    Bound(Ident),
    /// A constant, written in place.
    Const(f64),
    /// The `sta` argument.
    Sta,
}

impl Operand {
    fn tokens(&self) -> TokenStream {
        match self {
            Operand::Bound(id) => quote!(#id),
            Operand::Const(x) => {
                let lit = float_literal(*x);
                quote!(S::from_f64(#lit))
            }
            Operand::Sta => quote!(sta),
        }
    }
}

/// A float literal that reads back to the same f64 (Rust prints the shortest such form).
fn float_literal(x: f64) -> TokenStream {
    let lit = Literal::f64_unsuffixed(x.abs());
    if x.is_sign_negative() && x != 0.0 {
        quote!(-#lit)
    } else {
        quote!(#lit)
    }
}

/// One binding of the body: what it defines, which nodes it reads, its tokens.
struct Binding {
    defines: Vec<(Id, Ident)>,
    reads: Vec<Id>,
    tokens: TokenStream,
}

/// One phase function's body: the bindings of the live nodes in id order, grouped in one block
/// per section of the recursion. Each block hands on, as a tuple, only the values later code
/// reads; keeping the nesting of `let` scopes shallow keeps debug builds (debug info) cheap.
///
/// `bar_names` names the cotangent inputs of a vector-Jacobian product (`bar[j]`, bound as
/// `bar_<name>`, names unique); empty for a forward function.
fn phase_body(
    model: &Model,
    g: &Graph,
    outputs: &[Id],
    bar_names: &[String],
    labels: &mut Vec<String>,
) -> (Vec<TokenStream>, Vec<Operand>) {
    let live = live_nodes(g, outputs.iter().copied());
    let mut operand: Vec<Option<Operand>> = vec![None; g.len()];
    // Bindings per section; section 0 holds the inputs.
    let mut groups: Vec<(Option<String>, Vec<Binding>)> = vec![(None, Vec::new())];
    let mut sections = g.sections().iter().peekable();
    let mut counter = 0usize;
    // sin and cos of an angle are bound together at the first of them.
    let mut trig_bound: Vec<bool> = vec![false; g.len()];
    let mut trig_of: std::collections::HashMap<Id, (Option<Id>, Option<Id>)> =
        std::collections::HashMap::new();
    for (i, node) in g.nodes().iter().enumerate() {
        match *node {
            Node::Sin(a) if live[i] => trig_of.entry(a).or_default().0 = Some(Id(i as u32)),
            Node::Cos(a) if live[i] => trig_of.entry(a).or_default().1 = Some(Id(i as u32)),
            _ => {}
        }
    }
    for (i, node) in g.nodes().iter().enumerate() {
        while let Some((start, label)) = sections.peek() {
            if start.index() > i {
                break;
            }
            if groups.last().is_some_and(|(_, b)| b.is_empty()) && groups.len() > 1 {
                groups.last_mut().expect("non-empty").0 = Some(label.clone());
            } else {
                groups.push((Some(label.clone()), Vec::new()));
            }
            sections.next();
        }
        if !live[i] {
            continue;
        }
        let op = |id: Id| {
            operand[id.index()]
                .clone()
                .expect("operands come first")
                .tokens()
        };
        let id = Id(i as u32);
        let binding = match *node {
            Node::Const(bits) => {
                operand[i] = Some(Operand::Const(f64::from_bits(bits)));
                continue;
            }
            Node::Input(k) => {
                let (array, prefix, d) = match InputRef::of_number(model, k) {
                    InputRef::Sta => {
                        operand[i] = Some(Operand::Sta);
                        continue;
                    }
                    InputRef::Cotangent(j) => {
                        let stem = bar_names
                            .get(j)
                            .map_or_else(|| format!("{j}"), |name| name.replace('.', "_"));
                        let name = format_ident!("bar_{}", stem);
                        let index = Literal::usize_unsuffixed(j);
                        operand[i] = Some(Operand::Bound(name.clone()));
                        groups[0].1.push(Binding {
                            tokens: quote!(let #name = bar[#index];),
                            defines: vec![(id, name)],
                            reads: vec![],
                        });
                        continue;
                    }
                    InputRef::Q(d) => (quote!(q), "q", d),
                    InputRef::Qd(d) => (quote!(qd), "qd", d),
                    InputRef::Qdd(d) => (quote!(qdd), "qdd", d),
                };
                let name = format_ident!("{}_{}", prefix, model.dofs[d].name);
                let index = format_ident!("{}", names::constant(&model.dofs[d].name));
                operand[i] = Some(Operand::Bound(name.clone()));
                // Inputs are read at the top, outside every block.
                groups[0].1.push(Binding {
                    tokens: quote!(let #name = #array[dof::#index];),
                    defines: vec![(id, name)],
                    reads: vec![],
                });
                continue;
            }
            Node::Sin(a) | Node::Cos(a) => {
                if trig_bound[i] {
                    continue;
                }
                let stem = match g.node(a) {
                    Node::Input(k) if matches!(InputRef::of_number(model, k), InputRef::Q(_)) => {
                        model.dofs[k as usize].name.clone()
                    }
                    _ => {
                        counter += 1;
                        format!("a{counter}")
                    }
                };
                let (sin, cos) = trig_of[&a];
                let s_name = format_ident!("s_{}", stem);
                let c_name = format_ident!("c_{}", stem);
                let s_pat = if sin.is_some() {
                    quote!(#s_name)
                } else {
                    quote!(_)
                };
                let c_pat = if cos.is_some() {
                    quote!(#c_name)
                } else {
                    quote!(_)
                };
                let angle = op(a);
                let mut defines = Vec::new();
                for (id, name) in [(sin, s_name), (cos, c_name)] {
                    if let Some(id) = id {
                        trig_bound[id.index()] = true;
                        operand[id.index()] = Some(Operand::Bound(name.clone()));
                        defines.push((id, name));
                    }
                }
                Binding {
                    tokens: quote!(let (#s_pat, #c_pat) = S::sin_cos(#angle);),
                    defines,
                    reads: vec![a],
                }
            }
            _ => {
                let value = match *node {
                    Node::Add(a, b) => {
                        let (a, b) = (op(a), op(b));
                        quote!(#a + #b)
                    }
                    Node::Sub(a, b) => {
                        let (a, b) = (op(a), op(b));
                        quote!(#a - #b)
                    }
                    Node::Mul(a, b) => {
                        let (a, b) = (op(a), op(b));
                        quote!(#a * #b)
                    }
                    Node::Div(a, b) => {
                        let (a, b) = (op(a), op(b));
                        quote!(#a / #b)
                    }
                    Node::Neg(a) => {
                        let a = op(a);
                        quote!(-#a)
                    }
                    Node::DivIfLoaded(a, b) => {
                        let (a, b) = (op(a), op(b));
                        quote!(S::div_if_loaded(#a, #b))
                    }
                    Node::Const(_) | Node::Input(_) | Node::Sin(_) | Node::Cos(_) => {
                        unreachable!("handled above")
                    }
                };
                counter += 1;
                let name = format_ident!("x{}", counter);
                operand[i] = Some(Operand::Bound(name.clone()));
                Binding {
                    tokens: quote!(let #name = #value;),
                    defines: vec![(id, name)],
                    reads: node.operands().collect(),
                }
            }
        };
        groups.last_mut().expect("a group").1.push(binding);
    }
    // Which group reads each node last (outputs count as after every group).
    let mut defined_in = vec![usize::MAX; g.len()];
    let mut last_read = vec![0usize; g.len()];
    for (k, (_, bindings)) in groups.iter().enumerate() {
        for b in bindings {
            for (id, _) in &b.defines {
                defined_in[id.index()] = k;
            }
            for r in &b.reads {
                last_read[r.index()] = last_read[r.index()].max(k);
            }
        }
    }
    for id in outputs {
        last_read[id.index()] = usize::MAX;
    }
    let marker = format_ident!("{}", SECTION_MARKER);
    let mut stmts = Vec::new();
    for (k, (label, bindings)) in groups.into_iter().enumerate() {
        if bindings.is_empty() {
            continue;
        }
        let inner: Vec<TokenStream> = bindings.iter().map(|b| b.tokens.clone()).collect();
        if k == 0 {
            stmts.extend(inner);
            continue;
        }
        let single = bindings.len() == 1;
        if let Some(label) = label {
            let index = Literal::usize_unsuffixed(labels.len());
            labels.push(label);
            stmts.push(quote!(#marker!(#index);));
        }
        let exports: Vec<&Ident> = bindings
            .iter()
            .flat_map(|b| b.defines.iter())
            .filter(|(id, _)| defined_in[id.index()] == k && last_read[id.index()] > k)
            .map(|(_, name)| name)
            .collect();
        stmts.push(match exports.as_slice() {
            // A block of one binding would only repeat it.
            _ if single => quote!(#(#inner)*),
            [] => quote!({ #(#inner)* }),
            [one] => quote!(let #one = { #(#inner)* #one };),
            many => quote!(let (#(#many),*) = { #(#inner)* (#(#many),*) };),
        });
    }
    (
        stmts,
        operand
            .into_iter()
            .map(|o| o.unwrap_or(Operand::Const(0.0)))
            .collect(),
    )
}

fn output_struct(pg: &PhaseGraph, operand: &[Operand]) -> TokenStream {
    let o = |id: &Id| operand[id.index()].tokens();
    let o3 = |v: &[Id; 3]| {
        let [a, b, c] = v.map(|id| o(&id));
        quote!([#a, #b, #c])
    };
    let OutputIds {
        tau,
        joint_force,
        joint_moment,
        ground_force,
        ground_moment,
        cop,
        free_moment,
    } = &pg.outputs;
    let tau = tau.iter().map(o);
    let jf = joint_force.iter().map(o3);
    let jm = joint_moment.iter().map(o3);
    let gf = ground_force.iter().map(o3);
    let gm = ground_moment.iter().map(o3);
    let cop = cop.iter().map(|[x, y]| {
        let (x, y) = (o(x), o(y));
        quote!([#x, #y])
    });
    let fm = free_moment.iter().map(o);
    quote! {
        Output {
            tau: [#(#tau),*],
            joint_force: [#(#jf),*],
            joint_moment: [#(#jm),*],
            ground_force: [#(#gf),*],
            ground_moment: [#(#gm),*],
            cop: [#(#cop),*],
            free_moment: [#(#fm),*],
        }
    }
}

/// `<S: Scalar>` for generic code, nothing for code written for one scalar type.
fn generic_param(options: &Options) -> TokenStream {
    match options.concrete_scalar {
        None => quote!(<S: Scalar>),
        Some(_) => quote!(),
    }
}

fn phase_fn(
    model: &Model,
    phase: usize,
    pg: &PhaseGraph,
    counts: &OpCounts,
    labels: &mut Vec<String>,
    generic: &TokenStream,
) -> TokenStream {
    let ph = &model.phases[phase];
    let name = names::function(&ph.name);
    let stance = &model.segments[ph.stance].name;
    let outputs: Vec<Id> = pg.outputs.all().collect();
    let (stmts, operand) = phase_body(model, &pg.graph, &outputs, &[], labels);
    let output = output_struct(pg, &operand);
    let what = if pg.double_stance {
        let heel = ph
            .heel_strike
            .map(|h| model.segments[h].name.as_str())
            .unwrap_or(stance);
        format!(
            " Double stance rooted at `{stance}`; `sta` is the share of the ground reaction taken by `{heel}`, from 0 to 1."
        )
    } else {
        format!(" Single stance on `{stance}`.")
    };
    let doc1 = format!(" Inverse dynamics of phase `{}`.", ph.name);
    let doc2 = format!(" Operation counts: {counts}.");
    let sta = if pg.double_stance {
        quote!(, sta: S)
    } else {
        quote!()
    };
    quote! {
        #[doc = #doc1]
        #[doc = ""]
        #[doc = #what]
        #[doc = ""]
        #[doc = #doc2]
        #[allow(unused_variables, clippy::too_many_lines, clippy::similar_names, clippy::let_and_return)]
        pub fn #name #generic(q: &[S; DOFS], qd: &[S; DOFS], qdd: &[S; DOFS] #sta) -> Output<S> {
            #(#stmts)*
            #output
        }
    }
}

fn frame_struct(f: &FrameIds, operand: &[Operand]) -> TokenStream {
    let o = |id: &Id| operand[id.index()].tokens();
    let o3 = |v: &[Id; 3]| {
        let [a, b, c] = v.map(|id| o(&id));
        quote!([#a, #b, #c])
    };
    let (p, v, w) = (o3(&f.position), o3(&f.velocity), o3(&f.angular_velocity));
    let r = f.rotation.iter().map(o3);
    quote! {
        Frame {
            position: #p,
            rotation: [#(#r),*],
            velocity: #v,
            angular_velocity: #w,
        }
    }
}

fn frames_fn(
    model: &Model,
    phase: usize,
    fg: &FramesGraph,
    labels: &mut Vec<String>,
    generic: &TokenStream,
) -> TokenStream {
    let ph = &model.phases[phase];
    let name = names::frames_function(&ph.name);
    let stance = &model.segments[ph.stance].name;
    let (stmts, operand) = phase_body(model, &fg.graph, &fg.outputs(), &[], labels);
    let root = frame_struct(&fg.root, &operand);
    let feet = fg.feet.iter().map(|f| frame_struct(f, &operand));
    let live = live_nodes(&fg.graph, fg.outputs());
    let counts = OpCounts::of(&fg.graph, &live);
    let doc1 = format!(
        " Frames of the anatomical root and of every foot in phase `{}`: the kinematics rooted at `{stance}`, in its ground frame.",
        ph.name
    );
    let doc2 = format!(" Operation counts: {counts}.");
    quote! {
        #[doc = #doc1]
        #[doc = ""]
        #[doc = #doc2]
        #[allow(unused_variables, clippy::too_many_lines, clippy::similar_names, clippy::let_and_return)]
        pub fn #name #generic(q: &[S; DOFS], qd: &[S; DOFS]) -> Frames<S> {
            #(#stmts)*
            Frames {
                root: #root,
                feet: [#(#feet),*],
            }
        }
    }
}

/// `[a, b, ...]` of the nodes' operands.
fn array_of(ids: &[Id], operand: &[Operand]) -> TokenStream {
    let items = ids.iter().map(|id| operand[id.index()].tokens());
    quote!([#(#items),*])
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

/// The vector-Jacobian product of a phase function (`with_qdd`) or of a frames function.
#[allow(clippy::too_many_arguments)]
fn vjp_fn(
    model: &Model,
    phase: usize,
    vg: &VjpGraph,
    bar_names: &[String],
    double_stance: bool,
    labels: &mut Vec<String>,
    generic: &TokenStream,
    frames: bool,
) -> TokenStream {
    let ph = &model.phases[phase];
    let stems = cotangent_stems(bar_names);
    let (stmts, operand) = phase_body(model, &vg.graph, &vg.outputs(), &stems, labels);
    let (q, qd) = (array_of(&vg.q, &operand), array_of(&vg.qd, &operand));
    let live = live_nodes(&vg.graph, vg.outputs());
    let counts = OpCounts::of(&vg.graph, &live);
    let doc2 = format!(" Operation counts: {counts}.");
    let allow = quote!(#[allow(unused_variables, clippy::too_many_lines, clippy::similar_names, clippy::let_and_return)]);
    if frames {
        let name = names::frames_vjp_function(&ph.name);
        let forward = names::frames_function(&ph.name).to_string();
        let doc1 = format!(
            " The vector-Jacobian product of [`{forward}`]: the cotangents of `q` and `qd` for cotangents `bar` of its values (in the order of [`Frames::values`])."
        );
        quote! {
            #[doc = #doc1]
            #[doc = ""]
            #[doc = #doc2]
            #allow
            pub fn #name #generic(q: &[S; DOFS], qd: &[S; DOFS], bar: &[S; FRAME_VALUES]) -> FrameCotangents<S> {
                #(#stmts)*
                FrameCotangents { q: #q, qd: #qd }
            }
        }
    } else {
        let name = names::vjp_function(&ph.name);
        let forward = names::function(&ph.name).to_string();
        let qdd = array_of(&vg.qdd, &operand);
        let doc1 = format!(
            " The vector-Jacobian product of [`{forward}`]: the cotangents of `q`, `qd` and `qdd` for cotangents `bar` of its outputs (in the order of [`Output::values`]); `sta` is held fixed."
        );
        let sta = if double_stance {
            quote!(sta: S,)
        } else {
            quote!()
        };
        quote! {
            #[doc = #doc1]
            #[doc = ""]
            #[doc = #doc2]
            #allow
            pub fn #name #generic(q: &[S; DOFS], qd: &[S; DOFS], qdd: &[S; DOFS], #sta bar: &[S; OUTPUT_VALUES]) -> Cotangents<S> {
                #(#stmts)*
                Cotangents { q: #q, qd: #qd, qdd: #qdd }
            }
        }
    }
}

fn trig_impls(trig: &TrigSource, fast: bool) -> TokenStream {
    let std_f64 = quote!(f64::sin_cos(x));
    let std_f32 = quote!(f32::sin_cos(x));
    let libm_f64 = quote!((libm::sin(x), libm::cos(x)));
    let libm_f32 = quote!((libm::sinf(x), libm::cosf(x)));
    let body = |s: TokenStream, l: TokenStream| match trig {
        TrigSource::Std => s,
        TrigSource::Libm => l,
        TrigSource::StdIfFeature(feature) => quote! {
            #[cfg(feature = #feature)]
            { #s }
            #[cfg(not(feature = #feature))]
            { #l }
        },
    };
    let (f64_library, f32_library) = (body(std_f64, libm_f64), body(std_f32, libm_f32));
    let (f64_body, f32_body, kernel) = if fast {
        let kernel: syn::File =
            syn::parse_str(crate::trig::KERNEL).expect("the kernel parses: it compiles in gaitgen");
        (
            quote!(sin_cos_f64(self)),
            quote! {
                let (s, c) = sin_cos_f64(f64::from(self));
                (s as f32, c as f32)
            },
            quote! {
                #kernel

                /// Sine and cosine of angles beyond the kernel's reduction.
                #[cold]
                fn large_sin_cos(x: f64) -> (f64, f64) {
                    #f64_library
                }
            },
        )
    } else {
        (
            quote!({ let x = self; #f64_library }),
            quote!({ let x = self; #f32_library }),
            quote!(),
        )
    };
    quote! {
        #kernel
        impl Scalar for f64 {
            #[inline(always)]
            fn from_f64(x: f64) -> f64 {
                x
            }
            #[inline(always)]
            fn sin_cos(self) -> (f64, f64) {
                #f64_body
            }
            #[inline(always)]
            fn div_if_loaded(num: f64, den: f64) -> f64 {
                if den.abs() > MIN_LOAD_FOR_COP { num / den } else { 0.0 }
            }
        }

        impl Scalar for f32 {
            #[inline(always)]
            #[allow(clippy::cast_possible_truncation)]
            fn from_f64(x: f64) -> f32 {
                x as f32
            }
            #[inline(always)]
            #[allow(clippy::cast_possible_truncation)]
            fn sin_cos(self) -> (f32, f32) {
                #f32_body
            }
            #[inline(always)]
            fn div_if_loaded(num: f32, den: f32) -> f32 {
                if f64::from(den.abs()) > MIN_LOAD_FOR_COP { num / den } else { 0.0 }
            }
        }
    }
}

/// The whole file, before formatting.
/// The whole file before formatting, and the labels of its section markers.
#[allow(clippy::too_many_lines)]
pub fn file_tokens(
    model: &Model,
    phases: &[PhaseGraph],
    frames: &[FramesGraph],
    vjps: &[(VjpGraph, VjpGraph)],
    counts: &[OpCounts],
    options: &Options,
) -> (TokenStream, Vec<String>) {
    let n = model.dofs.len();
    let joints: Vec<&str> = model.joints().map(|(_, j)| j.name.as_str()).collect();
    let feet: Vec<&str> = model.foot_names();
    let (nj, nf, np) = (joints.len(), feet.len(), model.phases.len());
    let lit = Literal::usize_unsuffixed;
    let (n_lit, nj_lit, nf_lit, np_lit) = (lit(n), lit(nj), lit(nf), lit(np));
    let dof_names: Vec<&str> = model.dofs.iter().map(|d| d.name.as_str()).collect();
    let phase_names: Vec<&str> = model.phases.iter().map(|p| p.name.as_str()).collect();
    let model_name = &model.name;
    let consts = |names: &[&str]| -> Vec<TokenStream> {
        names
            .iter()
            .enumerate()
            .map(|(i, name)| {
                let id = format_ident!("{}", names::constant(name));
                let doc = format!(" `{name}`");
                let i = Literal::usize_unsuffixed(i);
                quote!(#[doc = #doc] pub const #id: usize = #i;)
            })
            .collect()
    };
    let dof_docs: Vec<String> = model
        .dofs
        .iter()
        .map(|d| match d.owner {
            DofOwner::Rollover => " The stance foot's ground angle (rollover joint).".to_string(),
            DofOwner::Joint { segment, axis } => {
                let j = model.segments[segment]
                    .joint
                    .as_ref()
                    .expect("a joint DOF has a joint");
                let crate::model::JointKind::Rotation(axes) = j.kind;
                format!(
                    " Joint `{}`, rotation about {} (axis {} of `{axes}`).",
                    j.name,
                    axes.axes()[axis].letter(),
                    axis + 1
                )
            }
        })
        .collect();
    let dof_consts = dof_names
        .iter()
        .zip(&dof_docs)
        .enumerate()
        .map(|(i, (name, doc))| {
            let id = format_ident!("{}", names::constant(name));
            quote!(#[doc = #doc] pub const #id: usize = #i;)
        });
    let joint_consts = consts(&joints);
    let foot_consts = consts(&feet);
    let generic = generic_param(options);
    let mut labels = Vec::new();
    let fns: Vec<TokenStream> = (0..np)
        .map(|p| phase_fn(model, p, &phases[p], &counts[p], &mut labels, &generic))
        .collect();
    let frame_fns: Vec<TokenStream> = (0..np)
        .map(|p| frames_fn(model, p, &frames[p], &mut labels, &generic))
        .collect();
    let output_names = crate::dynamics::columns::output_columns(model);
    let frame_names = super::record::frame_value_names(model);
    let vjp_fns: Vec<TokenStream> = (0..np)
        .map(|p| {
            let (phase, frames) = &vjps[p];
            let d = phases[p].double_stance;
            let a = vjp_fn(
                model,
                p,
                phase,
                &output_names,
                d,
                &mut labels,
                &generic,
                false,
            );
            let b = vjp_fn(
                model,
                p,
                frames,
                &frame_names,
                d,
                &mut labels,
                &generic,
                true,
            );
            quote!(#a #b)
        })
        .collect();
    // Each phase's functions in a module of their own: the compiler's code-generation units
    // follow modules, so the phases compile in parallel.
    let phase_mods: Vec<TokenStream> = (0..np)
        .map(|p| {
            let module = format_ident!("phase_{}", phase_names[p]);
            let names = [
                names::function(phase_names[p]),
                names::frames_function(phase_names[p]),
                names::vjp_function(phase_names[p]),
                names::frames_vjp_function(phase_names[p]),
            ];
            let (f, ff, v) = (&fns[p], &frame_fns[p], &vjp_fns[p]);
            quote! {
                pub use #module::{#(#names),*};
                mod #module {
                    use super::*;
                    #f
                    #ff
                    #v
                }
            }
        })
        .collect();
    let vjp_calls = phases.iter().zip(&phase_names).map(|(pg, p)| {
        let f = names::vjp_function(p);
        if pg.double_stance {
            quote!(#f(q, qd, qdd, sta, bar))
        } else {
            quote!(#f(q, qd, qdd, bar))
        }
    });
    let frames_vjp_names: Vec<Ident> = phase_names
        .iter()
        .map(|p| names::frames_vjp_function(p))
        .collect();
    let frame_fn_names: Vec<Ident> = phase_names
        .iter()
        .map(|p| names::frames_function(p))
        .collect();
    let root_name = &model.segments[model.root()].name;
    let root_doc = format!(" The anatomical root, `{root_name}`.");
    let variants: Vec<Ident> = phase_names.iter().map(|p| names::variant(p)).collect();
    let phase_docs: Vec<String> = phase_names.iter().map(|p| format!(" `{p}`")).collect();
    let fn_names: Vec<Ident> = phase_names.iter().map(|p| names::function(p)).collect();
    let calls = phases.iter().zip(&fn_names).map(|(pg, f)| {
        if pg.double_stance {
            quote!(#f(q, qd, qdd, sta))
        } else {
            quote!(#f(q, qd, qdd))
        }
    });
    let doubles: Vec<bool> = phases.iter().map(|pg| pg.double_stance).collect();
    let trig = trig_impls(&options.trig, options.fast_trig);
    let concrete_alias = match &options.concrete_scalar {
        Some(ty) => {
            let ty: syn::Type = syn::parse_str(ty).expect("checked by emit::generate");
            quote! {
                /// The one scalar this code is written for.
                pub type S = #ty;
            }
        }
        None => quote!(),
    };
    let min_load = Literal::f64_unsuffixed(crate::dynamics::MIN_LOAD_FOR_COP);
    let tokens = quote! {
        /// The scalar the phase functions compute in. Implemented here for `f64` and `f32`;
        /// implement it for a dual number or a SIMD lane type to differentiate or batch.
        pub trait Scalar:
            Copy
            + core::ops::Add<Output = Self>
            + core::ops::Sub<Output = Self>
            + core::ops::Mul<Output = Self>
            + core::ops::Div<Output = Self>
            + core::ops::Neg<Output = Self>
        {
            /// A constant of the model.
            fn from_f64(x: f64) -> Self;
            /// Sine and cosine of an angle.
            fn sin_cos(self) -> (Self, Self);
            /// `num / den` if `|den| > MIN_LOAD_FOR_COP`, else zero (the centre of pressure of
            /// an unloaded foot).
            fn div_if_loaded(num: Self, den: Self) -> Self;
        }

        #trig

        #concrete_alias

        /// The model this code was generated from.
        pub const MODEL: &str = #model_name;
        /// Number of DOFs: the length of `q`, `qd`, `qdd` and `Output::tau`.
        pub const DOFS: usize = #n_lit;
        /// Number of joints with loads in `Output::joint_force` and `joint_moment`.
        pub const JOINTS: usize = #nj_lit;
        /// Number of feet with ground reactions in `Output`.
        pub const FEET: usize = #nf_lit;
        /// Number of gait phases.
        pub const PHASES: usize = #np_lit;
        /// Vertical ground-reaction force (N) below which a foot has no centre of pressure.
        pub const MIN_LOAD_FOR_COP: f64 = #min_load;
        /// DOF names, in index order.
        pub const DOF_NAMES: [&str; DOFS] = [#(#dof_names),*];
        /// Joint names, in index order.
        pub const JOINT_NAMES: [&str; JOINTS] = [#(#joints),*];
        /// Foot names, in index order.
        pub const FOOT_NAMES: [&str; FEET] = [#(#feet),*];
        /// Phase names, in the order of [`Phase::ALL`].
        pub const PHASE_NAMES: [&str; PHASES] = [#(#phase_names),*];

        /// DOF indices into `q`, `qd`, `qdd` and `Output::tau`.
        pub mod dof {
            #(#dof_consts)*
        }

        /// Joint indices into `Output::joint_force` and `Output::joint_moment`.
        pub mod joint {
            #(#joint_consts)*
        }

        /// Foot indices into the ground-reaction fields of `Output`.
        pub mod foot {
            #(#foot_consts)*
        }

        /// The results of one evaluation (conventions: see the gaitgen README).
        #[derive(Clone, Copy, Debug, PartialEq)]
        pub struct Output<S> {
            /// Generalised force per DOF (power-conjugate to `qd`).
            pub tau: [S; DOFS],
            /// Per joint: the force the proximal segment exerts on the distal one at the joint
            /// centre, in the distal segment's frame.
            pub joint_force: [[S; 3]; JOINTS],
            /// Per joint: the moment, likewise.
            pub joint_moment: [[S; 3]; JOINTS],
            /// Per foot: the ground's force on it, in the ground frame (zero off the ground).
            pub ground_force: [[S; 3]; FEET],
            /// Per foot: the ground's moment on it about the ground origin, ground frame.
            pub ground_moment: [[S; 3]; FEET],
            /// Per foot: the centre of pressure (x, y) on the ground plane.
            pub cop: [[S; 2]; FEET],
            /// Per foot: the vertical moment about the centre of pressure.
            pub free_moment: [S; FEET],
        }

        /// The number of values of [`Output::values`].
        pub const OUTPUT_VALUES: usize = DOFS + 6 * JOINTS + 9 * FEET;

        impl<S: Copy> Output<S> {
            /// Every output in one array, in the column order of the CSV interface: `tau`, joint
            /// forces, joint moments, ground forces, ground moments, centres of pressure, free
            /// moments.
            pub fn values(&self) -> [S; OUTPUT_VALUES] {
                let mut v = [self.tau[0]; OUTPUT_VALUES];
                self.for_each_value(|k, x| v[k] = x);
                v
            }

            /// Calls `f(k, value)` for every output in the order of [`Output::values`],
            /// without building the array.
            #[inline]
            pub fn for_each_value(&self, mut f: impl FnMut(usize, S)) {
                let mut k = 0;
                let mut put = |x: S| {
                    f(k, x);
                    k += 1;
                };
                self.tau.iter().for_each(|&x| put(x));
                for a in &self.joint_force { a.iter().for_each(|&x| put(x)); }
                for a in &self.joint_moment { a.iter().for_each(|&x| put(x)); }
                for a in &self.ground_force { a.iter().for_each(|&x| put(x)); }
                for a in &self.ground_moment { a.iter().for_each(|&x| put(x)); }
                for a in &self.cop { a.iter().for_each(|&x| put(x)); }
                self.free_moment.iter().for_each(|&x| put(x));
            }
        }

        /// The gait phases.
        #[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
        #[allow(clippy::enum_variant_names)]
        pub enum Phase {
            #(#[doc = #phase_docs] #variants),*
        }

        impl Phase {
            /// Every phase, in spec order.
            pub const ALL: [Phase; PHASES] = [#(Phase::#variants),*];

            /// The phase's name in the spec.
            pub fn name(self) -> &'static str {
                PHASE_NAMES[self as usize]
            }

            /// The phase of a name in the spec.
            pub fn from_name(name: &str) -> Option<Phase> {
                Phase::ALL.into_iter().find(|p| p.name() == name)
            }

            /// Whether the phase shares the ground reaction between two feet (and reads `sta`).
            pub fn is_double_stance(self) -> bool {
                [#(#doubles),*][self as usize]
            }
        }

        /// The inverse dynamics of any phase; `sta` is ignored in single stance.
        #[allow(unused_variables)]
        pub fn inverse_dynamics #generic(phase: Phase, q: &[S; DOFS], qd: &[S; DOFS], qdd: &[S; DOFS], sta: S) -> Output<S> {
            match phase {
                #(Phase::#variants => #calls,)*
            }
        }

        /// A segment frame in the ground frame of a phase (origin where the stance foot's rollover
        /// starts, axes X right, Y forward, Z up).
        #[derive(Clone, Copy, Debug, PartialEq)]
        pub struct Frame<S> {
            /// The segment origin (its proximal joint centre).
            pub position: [S; 3],
            /// Ground <- segment, by rows: `rotation[i][j]` is ground axis `i` of segment axis `j`.
            pub rotation: [[S; 3]; 3],
            /// The origin's velocity.
            pub velocity: [S; 3],
            /// The segment's angular velocity.
            pub angular_velocity: [S; 3],
        }

        /// The frames the kinematic consistency of a gait cycle is judged on.
        #[derive(Clone, Copy, Debug, PartialEq)]
        pub struct Frames<S> {
            #[doc = #root_doc]
            pub root: Frame<S>,
            /// Per foot, in the order of [`FOOT_NAMES`].
            pub feet: [Frame<S>; FEET],
        }

        /// The frames of the root and the feet in any phase, from `q` and `qd`.
        pub fn frames #generic(phase: Phase, q: &[S; DOFS], qd: &[S; DOFS]) -> Frames<S> {
            match phase {
                #(Phase::#variants => #frame_fn_names(q, qd),)*
            }
        }

        /// The number of values of [`Frames::values`]: 18 per frame.
        pub const FRAME_VALUES: usize = 18 * (1 + FEET);

        impl<S: Copy> Frames<S> {
            /// Every value in one array: per frame (the root, then each foot) the position, the
            /// rotation by rows, the velocity and the angular velocity.
            pub fn values(&self) -> [S; FRAME_VALUES] {
                let mut v = [self.root.position[0]; FRAME_VALUES];
                let mut k = 0;
                let mut put = |f: &Frame<S>| {
                    let rows = &f.rotation;
                    for x in f.position.iter().chain(rows[0].iter()).chain(rows[1].iter()).chain(rows[2].iter()).chain(f.velocity.iter()).chain(f.angular_velocity.iter()) {
                        v[k] = *x;
                        k += 1;
                    }
                };
                put(&self.root);
                for f in &self.feet {
                    put(f);
                }
                v
            }
        }

        /// The cotangents of the inputs of a phase function (a vector-Jacobian product).
        #[derive(Clone, Copy, Debug, PartialEq)]
        pub struct Cotangents<S> {
            pub q: [S; DOFS],
            pub qd: [S; DOFS],
            pub qdd: [S; DOFS],
        }

        /// The cotangents of the inputs of a frames function.
        #[derive(Clone, Copy, Debug, PartialEq)]
        pub struct FrameCotangents<S> {
            pub q: [S; DOFS],
            pub qd: [S; DOFS],
        }

        /// The vector-Jacobian product of [`inverse_dynamics`] in any phase: cotangents of `q`,
        /// `qd` and `qdd` from cotangents `bar` of the outputs (in the order of
        /// [`Output::values`]), `sta` held fixed.
        #[allow(unused_variables)]
        pub fn inverse_dynamics_vjp #generic(phase: Phase, q: &[S; DOFS], qd: &[S; DOFS], qdd: &[S; DOFS], sta: S, bar: &[S; OUTPUT_VALUES]) -> Cotangents<S> {
            match phase {
                #(Phase::#variants => #vjp_calls,)*
            }
        }

        /// The vector-Jacobian product of [`frames`] in any phase: cotangents of `q` and `qd`
        /// from cotangents `bar` of [`Frames::values`].
        pub fn frames_vjp #generic(phase: Phase, q: &[S; DOFS], qd: &[S; DOFS], bar: &[S; FRAME_VALUES]) -> FrameCotangents<S> {
            match phase {
                #(Phase::#variants => #frames_vjp_names(q, qd, bar),)*
            }
        }

        #(#phase_mods)*
    };
    (tokens, labels)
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
