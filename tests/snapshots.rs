//! Snapshots of the generated code: the complete code of two small models, and the operation
//! counts of the default model. A change to the generator shows here as a reviewable diff
//! (`cargo insta review`, or `INSTA_UPDATE=always cargo test --test snapshots` to accept).

mod common;

use gaitgen::emit::{Options, generate};

fn code(name: &str) -> String {
    let options = Options {
        spec_name: format!("tests/models/{name}.toml"),
        ..Options::default()
    };
    generate(&common::model(name), &options).unwrap().code
}

#[test]
fn pendulum_code() {
    insta::assert_snapshot!("pendulum", code("pendulum"));
}

#[test]
fn double_pendulum_code() {
    insta::assert_snapshot!("double_pendulum", code("double_pendulum"));
}

#[test]
fn default_model_operation_counts() {
    let generated = generate(&common::model("default"), &Options::default()).unwrap();
    let table = generated.counts_table();
    insta::assert_snapshot!("default_operation_counts", table);
}

/// The default skeleton with every optional function of its floating phase generated (as
/// `Builder::every_function` makes it for the benchmarks): its phases, and the floating phase's
/// VJP, mass matrix, bias and forward dynamics (the same table as for the default skeleton with
/// the floating part appended before the shipped skeleton had it).
#[test]
fn floating_model_operation_counts() {
    let mut model = common::model("default");
    for p in &mut model.phases {
        p.functions = gaitgen::model::PhaseFunctions::ALL;
    }
    let generated = generate(&model, &Options::default()).unwrap();
    insta::assert_snapshot!("floating_operation_counts", generated.counts_table());
}
