//! Code generation: each phase's recursion recorded as an expression graph, emitted as
//! straight-line, allocation-free Rust generic over a small scalar trait.
//!
//! * [`forward`](mod@forward): a floating phase's mass matrix, bias and forward dynamics,
//!   recorded from [`crate::dynamics::forward`];
//! * [`record`]: the symbolic run of a phase (a floating phase's measured loads are inputs
//!   too, [`record::InputRef::Load`]);
//! * [`rust`]: tokens and formatting;
//! * [`names`]: the Rust names of DOFs, joints, feet and phases.
//!
//! [`generate`] makes the whole file; [`crate::Builder`] runs it from a build script.

pub mod forward;
pub mod names;
pub mod record;
pub mod rust;

use std::fmt;

use crate::expr::{OpCounts, live_nodes};
use crate::model::Model;

/// Where the generated `f64`/`f32` trigonometry comes from: the library behind the built-in
/// kernel (for angles beyond 2^20 pi/2), or behind every call without it.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum TrigSource {
    /// `f64::sin_cos` (needs std).
    Std,
    /// The `libm` crate (for `no_std`; the including crate depends on `libm`).
    Libm,
    /// std when the including crate's feature of this name is on, libm otherwise.
    StdIfFeature(String),
}

#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Options {
    /// How the header names the spec (a path relative to the workspace reads best).
    pub spec_name: String,
    pub trig: TrigSource,
    /// Sine and cosine by the built-in kernel (`crate::trig`, within 1 ulp, inlined, one
    /// reduction for both) instead of a library call per angle.
    pub fast_trig: bool,
    /// Write the phase functions for this one scalar type (e.g. `"f64"`) instead of generic
    /// over `Scalar`; for the benchmark that shows genericity costs nothing.
    pub concrete_scalar: Option<String>,
}

impl Default for Options {
    fn default() -> Options {
        Options {
            spec_name: "<spec>".into(),
            trig: TrigSource::Std,
            fast_trig: true,
            concrete_scalar: None,
        }
    }
}

/// The generated code and what it costs.
#[derive(Clone, Debug, PartialEq)]
pub struct Generated {
    pub code: String,
    /// Per phase, in model order: (name, operation counts).
    pub counts: Vec<(String, OpCounts)>,
    /// Per phase that generates it: (name, operation counts of its vector-Jacobian product
    /// `<phase>_vjp`).
    pub vjp_counts: Vec<(String, OpCounts)>,
    /// Per floating phase: (function name, operation counts) of its mass matrix, bias and
    /// forward dynamics (`<phase>_mass_matrix`, `<phase>_bias`, `<phase>_forward_dynamics`).
    pub forward_counts: Vec<(String, OpCounts)>,
    /// Per floating phase that generates them: (function name, operation counts) of its
    /// distributed method and its vector-Jacobian product (`<phase>_distributed`,
    /// `<phase>_distributed_vjp`).
    pub distributed_counts: Vec<(String, OpCounts)>,
}

impl Generated {
    /// The operation counts as a table, a function a row (`gaitgen generate --stats`): each
    /// phase function, then each vector-Jacobian product.
    pub fn counts_table(&self) -> String {
        let rows: Vec<(String, &OpCounts)> = self
            .counts
            .iter()
            .map(|(n, c)| (n.clone(), c))
            .chain(self.vjp_counts.iter().map(|(n, c)| (format!("{n}_vjp"), c)))
            .chain(self.forward_counts.iter().map(|(n, c)| (n.clone(), c)))
            .chain(self.distributed_counts.iter().map(|(n, c)| (n.clone(), c)))
            .collect();
        let width = rows.iter().map(|(n, _)| n.len()).max().unwrap_or(0).max(5);
        // A `spline` column only for models that have splines (the others' table is as it was).
        let splines = rows.iter().any(|(_, c)| c.splines > 0);
        let mut t = format!(
            "{:<width$} {:>6} {:>6} {:>6} {:>5} {:>5} {:>8}",
            "function", "add", "sub", "mul", "div", "neg", "sin_cos"
        );
        if splines {
            t.push_str(&format!(" {:>6}", "spline"));
        }
        t.push_str(&format!(" {:>7}\n", "total"));
        for (name, c) in rows {
            t.push_str(&format!(
                "{name:<width$} {:>6} {:>6} {:>6} {:>5} {:>5} {:>8}",
                c.adds, c.subs, c.muls, c.divs, c.negs, c.sin_cos,
            ));
            if splines {
                t.push_str(&format!(" {:>6}", c.splines));
            }
            t.push_str(&format!(" {:>7}\n", c.total()));
        }
        t
    }
}

#[derive(Clone, Debug, PartialEq, Eq)]
pub enum GenerateError {
    /// Two names of the model give the same Rust name.
    NameClash {
        what: &'static str,
        a: String,
        b: String,
        rust: String,
    },
    /// The model uses runtime parameters, which the generator does not emit yet.
    RuntimeParameter(String),
    /// The emitted tokens did not parse (a generator bug).
    Internal(String),
}

impl fmt::Display for GenerateError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            GenerateError::NameClash { what, a, b, rust } => write!(
                f,
                "the {what} names `{a}` and `{b}` both become `{rust}` in Rust; rename one of them"
            ),
            GenerateError::RuntimeParameter(p) => {
                write!(
                    f,
                    "runtime parameter `{p}`: the generator does not support runtime parameters yet"
                )
            }
            GenerateError::Internal(e) => write!(f, "internal error of the generator: {e}"),
        }
    }
}

impl std::error::Error for GenerateError {}

impl From<record::RecordError> for GenerateError {
    fn from(e: record::RecordError) -> GenerateError {
        match e {
            record::RecordError::RuntimeParameter(name) => GenerateError::RuntimeParameter(name),
        }
    }
}

/// Generates the Rust code of every phase of a model.
pub fn generate(model: &Model, options: &Options) -> Result<Generated, GenerateError> {
    names::check(model)?;
    if let Some(ty) = &options.concrete_scalar
        && syn::parse_str::<syn::Type>(ty).is_err()
    {
        return Err(GenerateError::Internal(format!(
            "`{ty}` is not a Rust type"
        )));
    }
    let mut phases = Vec::with_capacity(model.phases.len());
    let mut counts = Vec::with_capacity(model.phases.len());
    for p in 0..model.phases.len() {
        let pg = record::record_phase(model, p)?;
        let live = live_nodes(&pg.graph, pg.outputs.all());
        counts.push(OpCounts::of(&pg.graph, &live));
        phases.push(pg);
    }
    // The optional functions each phase generates (its spec's `generate`); the frames are
    // recorded for their vector-Jacobian product too.
    let functions = |p: usize| model.phases[p].functions;
    let frames = (0..model.phases.len())
        .map(|p| {
            let f = functions(p);
            (f.frames || f.frames_vjp)
                .then(|| record::record_frames(model, p))
                .transpose()
        })
        .collect::<Result<Vec<_>, _>>()?;
    let vjps: Vec<(Option<record::VjpGraph>, Option<record::VjpGraph>)> = phases
        .iter()
        .zip(&frames)
        .enumerate()
        .map(|(p, (pg, fg))| {
            let f = functions(p);
            (
                f.vjp.then(|| record::record_phase_vjp(pg, model)),
                fg.as_ref()
                    .filter(|_| f.frames_vjp)
                    .map(|fg| record::record_frames_vjp(fg, model)),
            )
        })
        .collect();
    let frames: Vec<Option<record::FramesGraph>> = frames
        .into_iter()
        .enumerate()
        .map(|(p, fg)| fg.filter(|_| functions(p).frames))
        .collect();
    let vjp_counts: Vec<(String, OpCounts)> = vjps
        .iter()
        .zip(&model.phases)
        .filter_map(|((v, _), ph)| {
            let v = v.as_ref()?;
            let c = OpCounts::of(&v.graph, &live_nodes(&v.graph, v.outputs()));
            Some((ph.name.clone(), c))
        })
        .collect();
    let forward = (0..model.phases.len())
        .map(|p| {
            // Floating phases: rooted at a floating base or at the root's joint to the ground.
            let plan = crate::dynamics::plan::PhasePlan::new(model, p);
            (functions(p).forward_dynamics
                && crate::dynamics::crba::DofTree::of(model, &plan).is_some())
            .then(|| forward::record_forward(model, p))
            .transpose()
        })
        .collect::<Result<Vec<_>, _>>()?;
    let mut forward_counts = Vec::new();
    for (p, fg) in model.phases.iter().zip(&forward) {
        if let Some(fg) = fg {
            let functions = [
                ("mass_matrix", &fg.mass_matrix),
                ("bias", &fg.bias),
                ("forward_dynamics", &fg.forward),
            ];
            for (what, r) in functions {
                let live = live_nodes(&r.graph, r.outputs.iter().copied());
                forward_counts.push((format!("{}_{what}", p.name), OpCounts::of(&r.graph, &live)));
            }
        }
    }
    // Floating phases by the distributed method, and its vector-Jacobian product.
    let distributed = (0..model.phases.len())
        .map(|p| {
            let f = functions(p);
            (phases[p].floating() && (f.distributed || f.distributed_vjp))
                .then(|| record::record_distributed(model, p))
                .transpose()
        })
        .collect::<Result<Vec<_>, _>>()?;
    let distributed: Vec<rust::Distributed> = distributed
        .into_iter()
        .enumerate()
        .map(|(p, dg)| {
            let f = functions(p);
            let vjp = dg
                .as_ref()
                .filter(|_| f.distributed_vjp)
                .map(|dg| record::record_phase_vjp(dg, model));
            rust::Distributed {
                function: dg.filter(|_| f.distributed),
                vjp,
            }
        })
        .collect();
    let mut distributed_counts = Vec::new();
    for (p, d) in model.phases.iter().zip(&distributed) {
        if let Some(dg) = &d.function {
            let live = live_nodes(&dg.graph, dg.outputs.all());
            distributed_counts.push((
                names::distributed_function(&p.name).to_string(),
                OpCounts::of(&dg.graph, &live),
            ));
        }
        if let Some(v) = &d.vjp {
            let live = live_nodes(&v.graph, v.outputs());
            distributed_counts.push((
                names::distributed_vjp_function(&p.name).to_string(),
                OpCounts::of(&v.graph, &live),
            ));
        }
    }
    let (tokens, labels) = rust::file_tokens(
        model,
        &phases,
        &frames,
        &vjps,
        &counts,
        &forward,
        &distributed,
        options,
    );
    let body = rust::format(tokens, &labels).map_err(|e| GenerateError::Internal(e.to_string()))?;
    let mut code = header(model, options, &counts);
    code.push_str(&body);
    let names = || model.phases.iter().map(|p| p.name.clone());
    Ok(Generated {
        code,
        counts: names().zip(counts).collect(),
        vjp_counts,
        forward_counts,
        distributed_counts,
    })
}

fn header(model: &Model, options: &Options, counts: &[OpCounts]) -> String {
    let mut h = format!(
        "// Generated by gaitgen {} from {} (model `{}`): {} segments, {} DOFs, {} phases.\n\
         // Do not edit: edit the spec and rebuild. Conventions: see the gaitgen README.\n//\n\
         // Operation counts per phase function:\n",
        env!("CARGO_PKG_VERSION"),
        options.spec_name,
        model.name,
        model.segments.len(),
        model.dofs.len(),
        model.phases.len(),
    );
    for (p, c) in model.phases.iter().zip(counts) {
        h.push_str(&format!("//   {}: {c}\n", p.name));
    }
    h.push('\n');
    h
}
