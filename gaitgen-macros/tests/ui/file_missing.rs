// gait_model! on a spec file that does not exist.
mod model {
    gaitgen_macros::gait_model!(path = "../../../../gaitgen-macros/tests/ui/specs/no_such_spec.toml");
}

fn main() {}
