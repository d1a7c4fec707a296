// gait_model! on a spec file with a mistake: the error names the file, line and column.
mod model {
    gaitgen_macros::gait_model!(path = "../../../../gaitgen-macros/tests/ui/specs/bad_axis_letter.toml");
}

fn main() {}
