//! The parts of the generated file around the phase functions, mostly fixed text: the
//! `Scalar` trait, the model's constants and index modules, the `Output`, `Phase`, `Frame(s)`
//! and cotangent types, and the functions that dispatch on a phase.

use proc_macro2::{Ident, Literal, TokenStream};
use quote::{format_ident, quote};

use crate::emit::record::{LOAD_VALUE_NAMES, LOAD_VALUES, PhaseGraph};
use crate::emit::{Options, names};
use crate::model::{DofOwner, GroundFrame, JointKind, Model};
use crate::spec::PhaseKind;

/// `<S: Scalar>` for generic code, nothing for code written for one scalar type.
pub(super) fn generic_param(options: &Options) -> TokenStream {
    match options.concrete_scalar {
        None => quote!(<S: Scalar>),
        Some(_) => quote!(),
    }
}

/// The `Scalar` trait the phase functions compute in.
pub(super) fn scalar_trait(model: &Model) -> TokenStream {
    let spline = if model.splines.is_empty() {
        quote!()
    } else {
        quote! {
            /// Derivative `order` (0 to 3) at `x` of the spline with knots `knots` and per-knot
            /// cubic coefficients `[y, b, c, d]` (OpenSim's `SimmSpline`): one interval search
            /// and a cubic, linear outside the knots.
            fn spline(x: Self, knots: &[f64], coeffs: &[[f64; 4]], order: u8) -> Self;
        }
    };
    quote! {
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
            #spline
        }
    }
}

/// The splines of the model's general joints as constants (`SPLINE_<i>_X`, the knots, and
/// `SPLINE_<i>_C`, per knot `[y, b, c, d]`) and the kernel, for models that have any.
pub(super) fn splines(model: &Model) -> TokenStream {
    if model.splines.is_empty() {
        return quote!();
    }
    let kernel: syn::File = syn::parse_str(crate::model::spline::KERNEL)
        .expect("the spline kernel parses: it compiles in gaitgen");
    let tables = model.splines.iter().enumerate().map(|(i, s)| {
        let x_name = format_ident!("SPLINE_{}_X", i);
        let c_name = format_ident!("SPLINE_{}_C", i);
        let n = Literal::usize_unsuffixed(s.x.len());
        let xs = s.x.iter().map(|&v| super::body::float_literal(v));
        let cs = s.coeffs.iter().map(|c| {
            let c = c.iter().map(|&v| super::body::float_literal(v));
            quote!([#(#c),*])
        });
        // Knots are the model's numbers: one near pi/3 is not meant as pi/3.
        quote! {
            #[allow(clippy::approx_constant)]
            const #x_name: [f64; #n] = [#(#xs),*];
            #[allow(clippy::approx_constant)]
            const #c_name: [[f64; 4]; #n] = [#(#cs),*];
        }
    });
    quote! {
        #kernel
        #(#tables)*
    }
}

/// `pub type S = <type>;` for code written for one scalar type, else nothing.
pub(super) fn concrete_alias(options: &Options) -> TokenStream {
    match &options.concrete_scalar {
        Some(ty) => {
            let ty: syn::Type = syn::parse_str(ty).expect("checked by emit::generate");
            quote! {
                /// The one scalar this code is written for.
                pub type S = #ty;
            }
        }
        None => quote!(),
    }
}

/// `MODEL`, the numbers of DOFs, joints, feet and phases, `MIN_LOAD_FOR_COP`, and the names.
pub(super) fn constants(model: &Model) -> TokenStream {
    let model_name = &model.name;
    let dof_names: Vec<&str> = model.dofs.iter().map(|d| d.name.as_str()).collect();
    let joints = joint_names(model);
    let feet = model.foot_names();
    let phase_names = phase_names(model);
    let lit = Literal::usize_unsuffixed;
    let [n, nj, nf, np] = [dof_names.len(), joints.len(), feet.len(), phase_names.len()].map(lit);
    let min_load = Literal::f64_unsuffixed(crate::dynamics::MIN_LOAD_FOR_COP);
    quote! {
        /// The model this code was generated from.
        pub const MODEL: &str = #model_name;
        /// Number of DOFs: the length of `q`, `qd`, `qdd` and `Output::tau`.
        pub const DOFS: usize = #n;
        /// Number of joints with loads in `Output::joint_force` and `joint_moment`.
        pub const JOINTS: usize = #nj;
        /// Number of feet with ground reactions in `Output`.
        pub const FEET: usize = #nf;
        /// Number of gait phases.
        pub const PHASES: usize = #np;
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
    }
}

fn joint_names(model: &Model) -> Vec<&str> {
    model.joints().map(|(_, j)| j.name.as_str()).collect()
}

fn phase_names(model: &Model) -> Vec<&str> {
    model.phases.iter().map(|p| p.name.as_str()).collect()
}

/// The modules `dof`, `joint` and `foot`: a constant per name, its index.
pub(super) fn index_modules(model: &Model) -> TokenStream {
    // The DOF indices are written suffixed (`0usize`), the others not, as they always were.
    let dofs = model.dofs.iter().enumerate().map(|(i, d)| {
        index_const(
            &d.name,
            &dof_doc(model, &d.owner),
            Literal::usize_suffixed(i),
        )
    });
    let named = |names: Vec<&str>| -> Vec<TokenStream> {
        let doc = |name: &str| format!(" `{name}`");
        let index = Literal::usize_unsuffixed;
        let consts = names.iter().enumerate();
        consts
            .map(|(i, name)| index_const(name, &doc(name), index(i)))
            .collect()
    };
    let (joints, feet) = (named(joint_names(model)), named(model.foot_names()));
    let load = load_module(model);
    quote! {
        /// DOF indices into `q`, `qd`, `qdd` and `Output::tau`.
        pub mod dof {
            #(#dofs)*
        }

        /// Joint indices into `Output::joint_force` and `Output::joint_moment`.
        pub mod joint {
            #(#joints)*
        }

        /// Foot indices into the ground-reaction fields of `Output`.
        pub mod foot {
            #(#feet)*
        }

        #load
    }
}

/// Whether the model has a floating phase (whose functions read measured loads).
fn has_floating(model: &Model) -> bool {
    model.phases.iter().any(|p| p.kind == PhaseKind::Floating)
}

/// The module `load`, the indices into a measured load of a floating phase; nothing for a
/// model without floating phases.
fn load_module(model: &Model) -> TokenStream {
    if !has_floating(model) {
        return quote!();
    }
    let consts = LOAD_VALUE_NAMES.iter().enumerate().map(|(i, value)| {
        let (what, axis) = value.split_once('_').expect("`<what>_<axis>`");
        let what = match what {
            "force" => "The force along",
            "point" => "The force's point of application on",
            _ => "The free torque about",
        };
        let unit = ["N", "m", "N m"][i / 3];
        let doc = format!(
            " {what} the ground's {} ({unit}).",
            axis.to_ascii_uppercase()
        );
        index_const(value, &doc, Literal::usize_unsuffixed(i))
    });
    let values = Literal::usize_unsuffixed(LOAD_VALUES);
    quote! {
        /// Indices into a measured load of a floating phase (`loads[i]` of its function): the
        /// force, its point of application and a free torque, all in the ground frame, as
        /// OpenSim's `ExternalForce` takes them.
        pub mod load {
            #(#consts)*
            /// The number of values of a load.
            pub const VALUES: usize = #values;
        }
    }
}

/// `/// <doc>` `pub const <NAME>: usize = <index>;`
fn index_const(name: &str, doc: &str, index: Literal) -> TokenStream {
    let id = format_ident!("{}", names::constant(name));
    quote!(#[doc = #doc] pub const #id: usize = #index;)
}

/// What a DOF is: the rollover angle, or which rotation of which joint.
fn dof_doc(model: &Model, owner: &DofOwner) -> String {
    match *owner {
        DofOwner::Rollover => " The stance foot's ground angle (rollover joint).".to_string(),
        DofOwner::Joint { segment, axis } => {
            let j = model.segments[segment]
                .joint
                .as_ref()
                .expect("a joint DOF has a joint");
            match j.kind {
                JointKind::Rotation(axes) => format!(
                    " Joint `{}`, rotation about {} (axis {} of `{axes}`).",
                    j.name,
                    axes.axes()[axis].letter(),
                    axis + 1
                ),
                JointKind::General { index, .. } => {
                    let what = if model.general_joints[index].is_translational(axis) {
                        "translational"
                    } else {
                        "rotational"
                    };
                    format!(" Joint `{}`, DOF {} ({what}).", j.name, axis + 1)
                }
            }
        }
        DofOwner::Floating { index } => {
            let base = model.floating.as_ref().expect("a floating DOF has a base");
            match index {
                0..3 => format!(
                    " Floating base `{}`: the root's translation along the ground's {}.",
                    base.name,
                    ["X", "Y", "Z"][index]
                ),
                _ => format!(
                    " Floating base `{}`, rotation about {} (axis {} of `{}`).",
                    base.name,
                    base.rotation.axes()[index - 3].letter(),
                    index - 2,
                    base.rotation
                ),
            }
        }
    }
}

/// `Output<S>`, the results of one evaluation, with `OUTPUT_VALUES` and `Output::values`.
pub(super) fn output_type() -> TokenStream {
    quote! {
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
    }
}

/// The `Phase` enum: its variants, `ALL`, names and which phases are double stance.
pub(super) fn phase_enum(model: &Model, phases: &[PhaseGraph]) -> TokenStream {
    let variants = variants(model);
    let docs = model.phases.iter().map(|p| format!(" `{}`", p.name));
    let doubles = phases.iter().map(|pg| pg.double_stance);
    let floating = phase_enum_floating(model, phases);
    quote! {
        /// The gait phases.
        #[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
        #[allow(clippy::enum_variant_names)]
        pub enum Phase {
            #(#[doc = #docs] #variants),*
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

            #floating
        }
    }
}

/// `Phase::is_floating` and `Phase::loads`, for a model with floating phases; else nothing.
fn phase_enum_floating(model: &Model, phases: &[PhaseGraph]) -> TokenStream {
    if !has_floating(model) {
        return quote!();
    }
    let floating = phases.iter().map(PhaseGraph::floating);
    let loads = model
        .phases
        .iter()
        .zip(phases)
        .map(|(p, pg)| match pg.loads {
            Some(_) => {
                let name = names::loads_const(&p.name);
                quote!(&#name)
            }
            None => quote!(&[]),
        });
    quote! {
        /// Whether the phase is floating: the anatomical root on the floating base, measured
        /// loads as inputs of its function ([`inverse_dynamics`] evaluates it with zero loads).
        pub fn is_floating(self) -> bool {
            [#(#floating),*][self as usize]
        }

        /// The segments a floating phase's measured loads act on, in the order of its
        /// `loads`; empty for a stance phase.
        pub fn loads(self) -> &'static [&'static str] {
            const LOADS: [&[&str]; PHASES] = [#(#loads),*];
            LOADS[self as usize]
        }
    }
}

/// The `Phase` variant of each phase, in model order.
fn variants(model: &Model) -> Vec<Ident> {
    model
        .phases
        .iter()
        .map(|p| names::variant(&p.name))
        .collect()
}

/// `match phase { Phase::<P> => <function of P>(<arguments of P>)<then of P>, .. }`, the
/// function `name` gives for each phase; `args` gives the arguments and what follows the call.
fn dispatch(
    model: &Model,
    phases: &[PhaseGraph],
    name: fn(&str) -> Ident,
    args: impl Fn(&PhaseGraph) -> (TokenStream, TokenStream),
) -> TokenStream {
    let variants = variants(model);
    let calls = model.phases.iter().zip(phases).map(|(p, pg)| {
        let (f, (args, then)) = (name(&p.name), args(pg));
        quote!(#f(#args) #then)
    });
    quote! {
        match phase {
            #(Phase::#variants => #calls,)*
        }
    }
}

/// [`dispatch`] for an optional function of the phases (`has` says which phases generate it):
/// as [`dispatch`] when every phase does; else each arm wraps its call in `Some`, and a phase
/// without it gives `None`. Also returns the return type, `ty` or `Option<ty>`, and the
/// sentence of the docs on `None`.
fn dispatch_optional(
    model: &Model,
    phases: &[PhaseGraph],
    name: fn(&str) -> Ident,
    has: impl Fn(&crate::model::PhaseFunctions) -> bool,
    args: impl Fn(&PhaseGraph) -> (TokenStream, TokenStream),
    ty: TokenStream,
) -> (TokenStream, TokenStream, Option<String>) {
    if model.phases.iter().all(|p| has(&p.functions)) {
        return (dispatch(model, phases, name, args), ty, None);
    }
    let variants = variants(model);
    let mut without = Vec::new();
    let calls: Vec<TokenStream> = model
        .phases
        .iter()
        .zip(phases)
        .map(|(p, pg)| {
            if !has(&p.functions) {
                without.push(format!("`{}`", p.name));
                return quote!(None);
            }
            let (f, (args, then)) = (name(&p.name), args(pg));
            quote!(Some(#f(#args) #then))
        })
        .collect();
    let doc = format!(
        " `None` in a phase that does not generate the function (the `generate` list of its spec): {}.",
        without.join(", ")
    );
    let body = quote! {
        match phase {
            #(Phase::#variants => #calls,)*
        }
    };
    (body, quote!(Option<#ty>), Some(doc))
}

/// Arguments of a call with nothing after it, for [`dispatch`].
fn plain(args: TokenStream) -> (TokenStream, TokenStream) {
    (args, quote!())
}

/// The arguments of a phase function that reads `sta` in double stance: `q, qd, qdd, sta`
/// and then `rest`, without `sta` in single stance, with zero loads in a floating phase.
fn with_sta(pg: &PhaseGraph, rest: TokenStream) -> TokenStream {
    if pg.double_stance {
        quote!(q, qd, qdd, sta #rest)
    } else if let Some(loaded) = &pg.loads {
        if loaded.is_empty() {
            // No loads: an empty array (a zero-length repeat of a call is a lint in users'
            // crates).
            return quote!(q, qd, qdd, &[] #rest);
        }
        let len = Literal::usize_unsuffixed(loaded.len());
        quote!(q, qd, qdd, &[[S::from_f64(0.0); 9]; #len] #rest)
    } else {
        quote!(q, qd, qdd #rest)
    }
}

/// The sentence on floating phases of a dispatcher's docs, for a model that has them.
fn zero_loads_doc(model: &Model) -> Option<String> {
    has_floating(model).then(|| {
        " A floating phase is evaluated with zero measured loads (its base's `tau` is then the whole demand of the motion on the base); call the phase's own function to give the loads.".to_string()
    })
}

/// `inverse_dynamics`, the phase functions by a `Phase`.
pub(super) fn inverse_dynamics(
    model: &Model,
    phases: &[PhaseGraph],
    generic: &TokenStream,
) -> TokenStream {
    let body = dispatch(model, phases, names::function, |pg| {
        plain(with_sta(pg, quote!()))
    });
    let floating = zero_loads_doc(model).map(|d| quote!(#[doc = ""] #[doc = #d]));
    quote! {
        /// The inverse dynamics of any phase; `sta` is ignored in single stance.
        #floating
        #[allow(unused_variables)]
        pub fn inverse_dynamics #generic(phase: Phase, q: &[S; DOFS], qd: &[S; DOFS], qdd: &[S; DOFS], sta: S) -> Output<S> {
            #body
        }
    }
}

/// `Frame<S>` and `Frames<S>`, the frames of the root and the feet, with `FRAME_VALUES`,
/// `Frames::values` ([`frame_values`]) and `frames`, the frames functions by a `Phase`.
pub(super) fn frames(model: &Model, phases: &[PhaseGraph], generic: &TokenStream) -> TokenStream {
    let root_doc = format!(
        " The anatomical root, `{}`.",
        model.segments[model.root()].name
    );
    let (body, ret, none_doc) = dispatch_optional(
        model,
        phases,
        names::frames_function,
        |f| f.frames,
        |_| plain(quote!(q, qd)),
        quote!(Frames<S>),
    );
    let none_doc = none_doc.map(|d| quote!(#[doc = ""] #[doc = #d] #[allow(unused_variables)]));
    let values = frame_values();
    let axes = match model.ground_frame {
        GroundFrame::Gaitgen => "X right, Y forward, Z up",
        GroundFrame::OpenSim => "X forward, Y up, Z right",
    };
    let frame_doc = [
        " A segment frame in the ground frame of a phase (origin where the stance foot's rollover"
            .to_string(),
        format!(" starts, axes {axes})."),
    ];
    quote! {
        #(#[doc = #frame_doc])*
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
        #none_doc
        pub fn frames #generic(phase: Phase, q: &[S; DOFS], qd: &[S; DOFS]) -> #ret {
            #body
        }

        #values
    }
}

/// `FRAME_VALUES` and `Frames::values`.
fn frame_values() -> TokenStream {
    quote! {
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
    }
}

/// `Cotangents<S>` and `FrameCotangents<S>`, and `inverse_dynamics_vjp` and `frames_vjp`,
/// the vector-Jacobian products by a `Phase`.
pub(super) fn cotangents(
    model: &Model,
    phases: &[PhaseGraph],
    generic: &TokenStream,
) -> TokenStream {
    let (vjp, vjp_ret, vjp_none) = dispatch_optional(
        model,
        phases,
        names::vjp_function,
        |f| f.vjp,
        |pg| {
            let then = if pg.floating() { quote!(.0) } else { quote!() };
            (with_sta(pg, quote!(, bar)), then)
        },
        quote!(Cotangents<S>),
    );
    let (frames_vjp, frames_vjp_ret, frames_vjp_none) = dispatch_optional(
        model,
        phases,
        names::frames_vjp_function,
        |f| f.frames_vjp,
        |_| plain(quote!(q, qd, bar)),
        quote!(FrameCotangents<S>),
    );
    let vjp_none = vjp_none.map(|d| quote!(#[doc = ""] #[doc = #d]));
    let frames_vjp_none =
        frames_vjp_none.map(|d| quote!(#[doc = ""] #[doc = #d] #[allow(unused_variables)]));
    let floating = zero_loads_doc(model).map(|d| {
        let d = format!("{d} The cotangents of the loads are left out.");
        quote!(#[doc = ""] #[doc = #d])
    });
    quote! {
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
        #floating
        #vjp_none
        #[allow(unused_variables)]
        pub fn inverse_dynamics_vjp #generic(phase: Phase, q: &[S; DOFS], qd: &[S; DOFS], qdd: &[S; DOFS], sta: S, bar: &[S; OUTPUT_VALUES]) -> #vjp_ret {
            #vjp
        }

        /// The vector-Jacobian product of [`frames`] in any phase: cotangents of `q` and `qd`
        /// from cotangents `bar` of [`Frames::values`].
        #frames_vjp_none
        pub fn frames_vjp #generic(phase: Phase, q: &[S; DOFS], qd: &[S; DOFS], bar: &[S; FRAME_VALUES]) -> #frames_vjp_ret {
            #frames_vjp
        }
    }
}
