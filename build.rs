//! Generates, for the workspace tests and benchmarks: the small test models of `tests/models/`
//! (compared with the reference solver in `tests/generated.rs`, the floating one in
//! `tests/generated_floating.rs`), and the default model once more with library trigonometry
//! (`salehi2017_library_trig.rs`) and once written for f64 alone (`salehi2017_f64.rs`), for the
//! benchmarks that show what the built-in sine-cosine kernel is worth and that genericity costs
//! nothing; and the OpenSim test models imported (`tests/opensim/specs/`).

fn main() {
    let models = [
        "pendulum",
        "double_pendulum",
        "every_axis",
        "floating_leg",
        "general_legs",
    ]
    .map(|name| {
        gaitgen_core::Builder::new(format!("tests/models/{name}.toml"))
            .out_file(format!("{name}.rs"))
    });
    let library_trig = gaitgen_core::Builder::new("generated-model/skeleton.toml")
        .out_file("salehi2017_library_trig.rs")
        .fast_trig(false);
    let only_f64 = gaitgen_core::Builder::new("generated-model/skeleton.toml")
        .out_file("salehi2017_f64.rs")
        .concrete_scalar("f64");
    // The default skeleton (its floating phase included) with every optional function, for
    // the benchmarks of the measured method and of the forward dynamics, and the tests of the
    // floating phase's generated functions (the shipped model generates only some of them).
    let floating = gaitgen_core::Builder::new("generated-model/skeleton.toml")
        .out_file("salehi2017_floating.rs")
        .every_function(true);
    // The OpenSim test models as `gaitgen import` writes them (tests/opensim_generated.rs).
    let opensim = [
        "chain_custom",
        "chain_joints_a",
        "chain_joints_b",
        "osim3_chain",
        "gait23",
    ]
    .map(|name| {
        gaitgen_core::Builder::new(format!("tests/opensim/specs/{name}.toml"))
            .out_file(format!("opensim_{name}.rs"))
    });
    for builder in models
        .into_iter()
        .chain([library_trig, only_f64, floating])
        .chain(opensim)
    {
        if let Err(e) = builder.generate() {
            e.report_to_cargo();
            std::process::exit(1);
        }
    }
}
