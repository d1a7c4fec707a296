//! Reading and validating large specs: `load_spec` of 50 000 segments in one chain (every
//! segment the child of the previous one) and in a flat tree (all children of the root), and
//! the reference solver's set-up (one plan per phase) of the chain. Validation and planning are
//! linear in the number of segments whatever the shape of the tree; most of the time is the TOML
//! parser's.

use std::hint::black_box;
use std::time::Duration;

use criterion::{Criterion, criterion_group, criterion_main};

const SEGMENTS: usize = 50_000;

/// `n` segments with one X joint each, in a chain or all on the root; the last one is the foot
/// of one single-stance phase.
fn spec(n: usize, chain: bool) -> String {
    let mut s = String::from("name = \"big\"\n");
    for i in 0..n {
        s.push_str(&format!("[[segment]]\nname = \"s{i}\"\n"));
        if i > 0 {
            let parent = if chain { i - 1 } else { 0 };
            s.push_str(&format!("parent = \"s{parent}\"\n"));
        }
        s.push_str("mass = 1.0\ncom = [0.0, 0.0, -0.1]\ninertia = [0.01, 0.01, 0.005]\n");
        if i > 0 {
            s.push_str(&format!(
                "joint = {{ name = \"j{i}\", axes = \"X\", origin = [0.0, 0.0, -0.2], dofs = [\"q{i}\"] }}\n"
            ));
        }
    }
    let foot = n - 1;
    s.push_str(&format!(
        "[rollover]\ndof = \"roll\"\n[[rollover.foot]]\nsegment = \"s{foot}\"\n\
         rocker = {{ radius = 0.3, centre = [0.0, 0.0, 0.1] }}\n\
         [[phase]]\nname = \"stand\"\nkind = \"single_stance\"\nstance = \"s{foot}\"\nsupport = [\"s{foot}\"]\n"
    ));
    s
}

fn large_specs(c: &mut Criterion) {
    let mut group = c.benchmark_group("load_spec");
    group
        .sample_size(10)
        .measurement_time(Duration::from_secs(10));
    for (shape, chain) in [("chain", true), ("flat", false)] {
        let text = spec(SEGMENTS, chain);
        group.bench_function(format!("{SEGMENTS}_segments_{shape}"), |b| {
            b.iter(|| gaitgen::load_spec("big.toml", black_box(&text)).expect("valid"))
        });
    }
    group.finish();

    let mut group = c.benchmark_group("reference_new");
    group.sample_size(10);
    let model = gaitgen::load_spec("big.toml", &spec(SEGMENTS, true)).expect("valid");
    group.bench_function(format!("{SEGMENTS}_segments_chain"), |b| {
        b.iter(|| gaitgen::dynamics::Reference::new(black_box(&model)))
    });
    group.finish();
}

criterion_group!(benches, large_specs);
criterion_main!(benches);
