//! Generates, for the workspace tests and benchmarks: the small test models of `tests/models/`
//! (compared with the reference solver in `tests/generated.rs`, the floating one in
//! `tests/generated_floating.rs`), and the default model once more with library trigonometry
//! (`salehi2017_library_trig.rs`) and once written for f64 alone (`salehi2017_f64.rs`), for the
//! benchmarks that show what the built-in sine-cosine kernel is worth and that genericity costs
//! nothing.

fn main() {
    let models = ["pendulum", "double_pendulum", "every_axis", "floating_leg"].map(|name| {
        gaitgen_core::Builder::new(format!("tests/models/{name}.toml")).out_file(format!("{name}.rs"))
    });
    let library_trig = gaitgen_core::Builder::new("generated-model/skeleton.toml")
        .out_file("salehi2017_library_trig.rs")
        .fast_trig(false);
    let only_f64 = gaitgen_core::Builder::new("generated-model/skeleton.toml")
        .out_file("salehi2017_f64.rs")
        .concrete_scalar("f64");
    for builder in models.into_iter().chain([library_trig, only_f64]) {
        if let Err(e) = builder.generate() {
            e.report_to_cargo();
            std::process::exit(1);
        }
    }
}
