// gait_model! with a misspelt argument.
mod model {
    gaitgen_macros::gait_model!(pth = "skeleton.toml");
}

fn main() {}
