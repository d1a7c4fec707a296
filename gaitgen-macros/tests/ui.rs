//! Compile-fail tests of `gait_model!`: each mistake gives a compile error at the right place
//! (`file:line:column` of the spec, or the offending token). The expected compiler output is
//! committed beside each case; `TRYBUILD=overwrite cargo test --test ui` rewrites it.

#[test]
fn gait_model_errors() {
    let cases = trybuild::TestCases::new();
    cases.compile_fail("tests/ui/*.rs");
}
