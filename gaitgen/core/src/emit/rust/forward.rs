//! A floating phase's mass matrix, bias and forward dynamics, in a module of their own
//! (`forward_<phase>`).

use proc_macro2::TokenStream;
use quote::{format_ident, quote};

use super::body::InputNames;
use super::phase::{PhaseWriter, array_of, counts_doc, counts_of, function, loads_param};
use crate::emit::forward::ForwardGraphs;
use crate::emit::names;
use crate::emit::record::PhaseGraph;

impl PhaseWriter<'_> {
    /// `pub use forward_<phase>::{..}; mod forward_<phase> { use super::*; <three functions> }`.
    pub(super) fn forward_module(
        &mut self,
        phase: usize,
        fg: &ForwardGraphs,
        pg: &PhaseGraph,
    ) -> TokenStream {
        let name = self.model.phases[phase].name.clone();
        let module = format_ident!("forward_{}", name);
        let fns = [
            names::mass_matrix_function(&name),
            names::bias_function(&name),
            names::forward_function(&name),
        ];
        let loads = loads_param(pg).unwrap_or_default();
        let constant = names::loads_const(&name);
        let stems = self.load_stems(pg);
        let inverse = names::function(&name).to_string();
        let ground_joint = self
            .model
            .floating
            .is_none()
            .then(|| self.model.ground_joint());
        let base = match (&self.model.floating, ground_joint.flatten()) {
            (Some(b), _) => format!("floating base `{}`", b.name),
            (None, Some(j)) => format!("joint `{}` to the ground", j.name),
            (None, None) => "floating base".to_string(),
        };
        // Generalised forces: the base's forces and moments, or (general joints) each DOF's
        // power-conjugate force.
        let units = if self.model.has_general_joints() {
            "a translational DOF's force in N, a rotational DOF's moment in N m"
        } else {
            "the base's forces in N along the ground axes and moments in N m, the joints' moments"
        };
        let rollover = &self.model.dofs[self.model.rollover.dof].name;
        let generic = self.generic.clone();
        let [mass_name, bias_name, forward_name] = fns.clone();

        let m = &fg.mass_matrix;
        let docs = [
            format!(
                " The joint-space mass matrix `M(q)` of phase `{name}` (the anatomical root on the {base}), by the composite rigid body algorithm: `M[i][j]` is the generalised force of DOF `i` per unit acceleration of DOF `j` (indexed by [`dof`]), symmetric, each entry computed once; `0.5 qd^T M qd` is the kinetic energy."
            ),
            format!(
                " `q` as for [`{inverse}`]; the row and column of `{rollover}`, which the phase leaves idle, are zero."
            ),
            counts_doc(&counts_of(&m.graph, m.outputs.clone())),
        ];
        let body = self.body(&m.graph, &m.outputs, InputNames::default());
        let rows = m
            .outputs
            .chunks(self.model.dofs.len().max(1))
            .map(|row| array_of(row, &body.operand));
        let mass = function(
            &docs,
            quote!(#mass_name #generic(q: &[S; DOFS]) -> [[S; DOFS]; DOFS]),
            body.stmts,
            quote!([#(#rows),*]),
        );

        let b = &fg.bias;
        let docs = [
            format!(
                " The bias of phase `{name}`: the generalised forces of [`{inverse}`] at zero acceleration, `C(q, qd) qd` with gravity less the generalised forces of the measured loads, so that `tau = M(q) qdd + bias` (per DOF, indexed by [`dof`]; `{rollover}`'s 0)."
            ),
            format!(
                " `q`, `qd` and `loads` (on the segments of [`{constant}`]) as for [`{inverse}`]."
            ),
            counts_doc(&counts_of(&b.graph, b.outputs.clone())),
        ];
        let inputs = InputNames {
            bar: &[],
            loads: &stems,
            qdd: None,
        };
        let body = self.body(&b.graph, &b.outputs, inputs);
        let bias = function(
            &docs,
            quote!(#bias_name #generic(q: &[S; DOFS], qd: &[S; DOFS], #loads) -> [S; DOFS]),
            body.stmts,
            array_of(&b.outputs, &body.operand),
        );

        let f = &fg.forward;
        let docs = [
            format!(
                " The forward dynamics of phase `{name}`: the accelerations `qdd = M^-1 (tau - bias)` for generalised forces `tau` (per DOF, indexed by [`dof`]: {units}), with the measured `loads`, so that the `tau` of [`{inverse}`] at these accelerations is `tau` again. `{rollover}`'s `tau` is ignored and its acceleration 0."
            ),
            format!(
                " `M` is factorised along the tree as `L^T D L` (Featherstone's LTDL: `L` has the sparsity of the DOF tree, no fill-in) and solved inwards then outwards. `q`, `qd` and `loads` as for [`{inverse}`]."
            ),
            counts_doc(&counts_of(&f.graph, f.outputs.clone())),
        ];
        let inputs = InputNames {
            bar: &[],
            loads: &stems,
            qdd: Some("tau"),
        };
        let body = self.body(&f.graph, &f.outputs, inputs);
        let forward = function(
            &docs,
            quote!(#forward_name #generic(q: &[S; DOFS], qd: &[S; DOFS], tau: &[S; DOFS], #loads) -> [S; DOFS]),
            body.stmts,
            array_of(&f.outputs, &body.operand),
        );
        quote! {
            #[allow(unused_imports)]
            pub use #module::{#(#fns),*};
            mod #module {
                use super::*;
                #mass
                #bias
                #forward
            }
        }
    }
}
