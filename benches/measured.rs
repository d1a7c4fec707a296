//! `gaitgen id`'s chain on a 1000-frame trial, end to end (reading the two .mot files,
//! mapping, filtering at 6 Hz, differentiating, solving every frame by the measured method,
//! rendering the three tables and two plots; `gaitgen::measured::run`, nothing written), and
//! the measured method of one frame in the reference solver, which the chain runs per frame.
//! The trial is the committed synthetic one (`gaitgen/tests/fixtures/default_cycle`, 1.3 s)
//! taken at 1000 uniform times by cubic spline.

use std::hint::black_box;
use std::path::Path;

use criterion::{Criterion, criterion_group, criterion_main};
use gaitgen::dynamics::{Input, Reference, Wrench};
use gaitgen::measured::{Frame, Method, Request, run};
use gaitgen_lab::signal::interpolate;
use gaitgen_lab::storage::Storage;

const FRAMES: usize = 1000;

/// The fixture file `name` at `FRAMES` uniform times over its span, written into `dir`.
fn resampled(name: &str, dir: &Path) -> std::path::PathBuf {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("gaitgen/tests/fixtures/default_cycle");
    let s = Storage::read_file(root.join(name)).unwrap_or_else(|e| panic!("{e}"));
    let t = s.time();
    let (t0, t1) = (t[0], t[t.len() - 1]);
    let rate = (t.len() - 1) as f64 / (t1 - t0);
    let times: Vec<f64> = (0..FRAMES)
        .map(|i| t0 + (t1 - t0) * i as f64 / (FRAMES - 1) as f64)
        .collect();
    let columns = s
        .columns()
        .iter()
        .map(|c| interpolate(c, rate, t0, &times).unwrap_or_else(|e| panic!("{e}")))
        .collect();
    let mut out = Storage::new("bench", s.labels().to_vec(), times, columns).unwrap();
    out.in_degrees = s.in_degrees;
    let path = dir.join(name);
    out.write_file(&path).unwrap_or_else(|e| panic!("{e}"));
    path
}

fn measured(c: &mut Criterion) {
    let model = generated_model::model().unwrap_or_else(|e| panic!("{e}"));
    let dir = std::env::temp_dir().join(format!("gaitgen-bench-measured-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let request = Request {
        spec: "floating".to_string(),
        coordinates: resampled("coordinates.mot", &dir),
        grf: Some(resampled("grf.mot", &dir)),
        loads: None,
        coordinate_map: None,
        phase: None,
        cutoff: Some(6.0),
        from: None,
        to: None,
        frame: Some(Frame::Gaitgen),
        method: Method::Measured,
    };
    let mut group = c.benchmark_group("measured");
    group.sample_size(20);
    group.bench_function("id_1000_frames", |b| {
        b.iter(|| black_box(run(&model, black_box(&request)).map(|a| a.files.residuals.len())))
    });
    // One frame of the measured method (the floating phase with both feet's loads).
    let p = model.phase_id("floating").expect("a floating phase");
    let mut solver = Reference::new(&model);
    let n = model.dofs.len();
    let f = |k: usize, a: f64| a * ((k as f64 + 1.0) * 0.37).sin();
    let q: Vec<f64> = (0..n).map(|k| f(k, 0.6)).collect();
    let qd: Vec<f64> = (0..n).map(|k| f(k + 7, 3.0)).collect();
    let qdd: Vec<f64> = (0..n).map(|k| f(k + 13, 20.0)).collect();
    let mut external = vec![Wrench::zero(); model.segments.len()];
    for (foot, z) in [("right_foot", 500.0), ("left_foot", 250.0)] {
        let s = model.segment_id(foot).expect("a foot");
        external[s].force = gaitgen::nalgebra::Vector3::new(10.0, 30.0, z);
        external[s].moment = gaitgen::nalgebra::Vector3::new(0.1 * z, -0.05 * z, 1.0);
    }
    group.sample_size(100);
    group.bench_function("reference_frame", |b| {
        b.iter(|| {
            let input = Input {
                q: black_box(&q),
                qd: black_box(&qd),
                qdd: black_box(&qdd),
                sta: 0.0,
                external: Some(black_box(&external)),
            };
            black_box(
                solver
                    .solve(p, &input)
                    .map(|o| o.tau[1])
                    .unwrap_or(f64::NAN),
            )
        })
    });
    group.finish();
    let _ = std::fs::remove_dir_all(&dir);
}

criterion_group!(benches, measured);
criterion_main!(benches);
