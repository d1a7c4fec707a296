//! Generates the phase functions from `skeleton.toml` into `OUT_DIR/salehi2017.rs`.

use gaitgen_core::emit::TrigSource;

fn main() {
    let built = gaitgen_core::Builder::new("skeleton.toml")
        .trig(TrigSource::StdIfFeature("std".into()))
        .generate();
    if let Err(e) = built {
        e.report_to_cargo();
        std::process::exit(1);
    }
}
