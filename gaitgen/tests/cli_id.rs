//! `gaitgen id` end to end, on a trial made here with the library: a smooth motion of the
//! default skeleton with a floating pelvis, its ground reactions computed by a double-stance
//! phase, written as OpenSim files (coordinates and external loads), and run through the
//! floating phase. The residuals must vanish and the joint moments equal the stance phase's
//! (to the error of differentiating positions at the file's rate); the OpenSim frame and units
//! must give the same results; filtering must reduce the error of noisy data.

mod common;

use std::path::{Path, PathBuf};

use common::{floating_spec_text, gaitgen, s, scratch_dir, text};
use gaitgen::Model;
use gaitgen::dynamics::{Input, Reference};
use gaitgen::measured::coordinates::tait_bryan;
use gaitgen::nalgebra::Vector3;
use gaitgen_lab::storage::Storage;

fn write_spec(dir: &Path) -> (PathBuf, Model) {
    let text = floating_spec_text();
    let path = dir.join("floating.toml");
    std::fs::write(&path, &text).unwrap();
    (path, gaitgen::load_spec("floating.toml", &text).unwrap())
}

/// SplitMix64, for the motion's coefficients and the noise.
struct Rng(u64);

impl Rng {
    fn uniform(&mut self, a: f64, b: f64) -> f64 {
        self.0 = self.0.wrapping_add(0x9e37_79b9_7f4a_7c15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        z ^= z >> 31;
        a + (b - a) * ((z >> 11) as f64 / (1u64 << 53) as f64)
    }
    /// Roughly normal, unit variance (sum of 12 uniforms).
    fn normal(&mut self) -> f64 {
        (0..12).map(|_| self.uniform(0.0, 1.0)).sum::<f64>() - 6.0
    }
}

/// `q(t) = c + a sin(2 pi f t + p)` per DOF, with exact derivatives: slow and small, as walking
/// is, so that the feet stay loaded and the pelvis far from gimbal lock.
struct Motion {
    c: Vec<f64>,
    a: Vec<f64>,
    w: Vec<f64>,
    p: Vec<f64>,
}

impl Motion {
    fn new(n: usize, rng: &mut Rng) -> Motion {
        let mut v = |lo: f64, hi: f64| (0..n).map(|_| rng.uniform(lo, hi)).collect::<Vec<_>>();
        Motion {
            c: v(-0.1, 0.1),
            a: v(-0.15, 0.15),
            w: v(0.4, 1.0)
                .into_iter()
                .map(|f| 2.0 * std::f64::consts::PI * f)
                .collect(),
            p: v(0.0, 6.0),
        }
    }
    fn at(&self, t: f64) -> (Vec<f64>, Vec<f64>, Vec<f64>) {
        let n = self.c.len();
        let (mut q, mut qd, mut qdd) = (vec![0.0; n], vec![0.0; n], vec![0.0; n]);
        for i in 0..n {
            let (s, c) = (self.w[i] * t + self.p[i]).sin_cos();
            q[i] = self.c[i] + self.a[i] * s;
            qd[i] = self.a[i] * self.w[i] * c;
            qdd[i] = -self.a[i] * self.w[i] * self.w[i] * s;
        }
        (q, qd, qdd)
    }
}

/// A trial: per frame the model's coordinates (the floating base's from the root's pose), the
/// stance phase's generalised forces and joint loads, and per foot the ground reaction as
/// force, centre of pressure and free moment (gaitgen's frame).
struct Trial {
    time: Vec<f64>,
    q: Vec<Vec<f64>>,
    tau: Vec<Vec<f64>>,
    joint_force: Vec<Vec<Vector3<f64>>>,
    joint_moment: Vec<Vec<Vector3<f64>>>,
    /// `[frame][foot]`: force, point, torque.
    grf: Vec<Vec<[[f64; 3]; 3]>>,
}

const FEET: [&str; 2] = ["right_foot", "left_foot"];

fn make_trial(model: &Model, rate: f64, seconds: f64) -> Trial {
    make_trial_in(model, rate, seconds, "right_double_stance")
}

fn make_trial_in(model: &Model, rate: f64, seconds: f64, phase: &str) -> Trial {
    let base = model.floating.clone().unwrap();
    let stance = model.phase_id(phase).unwrap();
    let supports = model.phases[stance].supports.clone();
    let root = model.root();
    let mut rng = Rng(2024);
    let motion = Motion::new(model.dofs.len(), &mut rng);
    let mut r = Reference::new(model);
    let frames = (seconds * rate).round() as usize + 1;
    let mut trial = Trial {
        time: Vec::new(),
        q: Vec::new(),
        tau: Vec::new(),
        joint_force: Vec::new(),
        joint_moment: Vec::new(),
        grf: Vec::new(),
    };
    for i in 0..frames {
        let t = i as f64 / rate;
        let (mut q, qd, qdd) = motion.at(t);
        // The share of the right foot moves smoothly between 0.3 and 0.7.
        let sta = 0.5 + 0.2 * (2.0 * std::f64::consts::PI * 0.7 * t).sin();
        let out = r
            .solve(
                stance,
                &Input {
                    q: &q,
                    qd: &qd,
                    qdd: &qdd,
                    sta,
                    external: None,
                },
            )
            .unwrap()
            .clone();
        let m = r.workspace().motion[root];
        let angles = tait_bryan(&m.rotation, [0, 1, 2]).expect("distinct axes");
        assert!(
            angles.iter().all(|a| a.abs() < 1.2),
            "pelvis angles {angles:?}"
        );
        let floating = [
            m.position.x,
            m.position.y,
            m.position.z,
            angles[0],
            angles[1],
            angles[2],
        ];
        for (k, d) in base.dofs().enumerate() {
            q[d] = floating[k];
        }
        q[model.rollover.dof] = 0.0;
        let mut grf = Vec::new();
        for foot in FEET {
            let s = model.segment_id(foot).unwrap();
            let g = out.ground[model.rollover.foot_index(s).unwrap()];
            if supports.contains(&s) {
                assert!(g.force.z > 50.0, "{foot} unloaded at {t}: {}", g.force.z);
            }
            grf.push([
                [g.force.x, g.force.y, g.force.z],
                [g.cop[0], g.cop[1], 0.0],
                [0.0, 0.0, g.free_moment],
            ]);
        }
        trial.time.push(t);
        trial.q.push(q);
        trial.tau.push(out.tau.clone());
        trial.joint_force.push(out.joint_force.clone());
        trial.joint_moment.push(out.joint_moment.clone());
        trial.grf.push(grf);
    }
    trial
}

/// How the trial is written: OpenSim's frame and degrees, or gaitgen's frame and radians.
#[derive(Clone, Copy, PartialEq)]
enum Layout {
    Gaitgen,
    OpenSim,
}

fn os(v: [f64; 3]) -> [f64; 3] {
    // gaitgen (x, y, z) = OpenSim (z, x, y), so OpenSim (x, y, z) = gaitgen (y, z, x).
    [v[1], v[2], v[0]]
}

/// Writes the coordinates file. In the OpenSim layout the rotations are in degrees
/// (`inDegrees=yes`), the floating translations in OpenSim's frame, and the right knee is the
/// column `knee_angle_r` with the opposite sign (mapped back by a coordinate map).
fn write_coordinates(
    model: &Model,
    trial: &Trial,
    layout: Layout,
    path: &Path,
    noise: Option<(&mut Rng, f64)>,
) {
    let base = model.floating.clone().unwrap();
    let t0 = base.first_dof;
    let mut labels = Vec::new();
    let mut columns = Vec::new();
    let mut noise = noise;
    for (d, dof) in model.dofs.iter().enumerate() {
        if d == model.rollover.dof {
            continue;
        }
        let mut column: Vec<f64> = trial
            .q
            .iter()
            .map(|q| {
                let translation = base.dofs().contains(&d) && d < t0 + 3;
                match layout {
                    Layout::Gaitgen => q[d],
                    Layout::OpenSim if translation => os([q[t0], q[t0 + 1], q[t0 + 2]])[d - t0],
                    Layout::OpenSim => q[d].to_degrees(),
                }
            })
            .collect();
        if let Some((rng, sigma)) = noise.as_mut() {
            for x in column.iter_mut() {
                *x += *sigma * rng.normal();
            }
        }
        let mut name = dof.name.clone();
        if layout == Layout::OpenSim && name == "right_knee_x" {
            name = "knee_angle_r".to_string();
            column.iter_mut().for_each(|x| *x = -*x);
        }
        labels.push(name);
        columns.push(column);
    }
    let mut s = Storage::new("coordinates", labels, trial.time.clone(), columns).unwrap();
    s.in_degrees = Some(layout == Layout::OpenSim);
    s.write_file(path).unwrap();
}

/// Writes the loads: one set per foot, prefixed `r_`/`l_` (found by side), or OpenSim's
/// ordinal prefixes (empty and `1_`, applied by a loads file).
fn write_grf(
    trial: &Trial,
    layout: Layout,
    ordinal: bool,
    path: &Path,
    noise: Option<(&mut Rng, f64)>,
) {
    let mut labels = Vec::new();
    let prefixes = if ordinal { ["", "1_"] } else { ["r_", "l_"] };
    for p in prefixes {
        for kind in ["ground_force_v", "ground_force_p", "ground_torque_"] {
            labels.extend(["x", "y", "z"].map(|a| format!("{p}{kind}{a}")));
        }
    }
    let mut columns = vec![Vec::new(); labels.len()];
    let mut noise = noise;
    for frame in &trial.grf {
        let mut j = 0;
        for foot in frame {
            for (k, v) in foot.iter().enumerate() {
                let v = if layout == Layout::OpenSim {
                    os(*v)
                } else {
                    *v
                };
                for x in v {
                    let n = match noise.as_mut() {
                        Some((rng, sigma)) if k == 0 => *sigma * rng.normal(),
                        _ => 0.0,
                    };
                    columns[j].push(x + n);
                    j += 1;
                }
            }
        }
    }
    Storage::new("external loads", labels, trial.time.clone(), columns)
        .unwrap()
        .write_file(path)
        .unwrap();
}

const LOADS_ORDINAL: &str = r#"
[[load]]
segment = "right_foot"
force = "ground_force_v"
point = "ground_force_p"
torque = "ground_torque_"

[[load]]
segment = "left_foot"
force = "1_ground_force_v"
point = "1_ground_force_p"
torque = "1_ground_torque_"
"#;

const KNEE_MAP: &str = r#"
[columns]
"knee_angle_r" = { dof = "right_knee_x", sign = -1.0 }
"#;

/// What `gaitgen id` wrote.
struct Written {
    time: Vec<f64>,
    /// The .sto's columns by label.
    sto: Storage,
    joints: (Vec<String>, Vec<Vec<f64>>),
    residuals: (Vec<String>, Vec<Vec<f64>>),
    stdout: String,
}

fn read_csv(path: &Path) -> (Vec<String>, Vec<Vec<f64>>) {
    let text = std::fs::read_to_string(path).unwrap();
    let mut lines = text.lines();
    let header = lines.next().unwrap().split(',').map(String::from).collect();
    let rows = lines
        .map(|l| l.split(',').map(|c| c.parse().unwrap()).collect())
        .collect();
    (header, rows)
}

fn run_id(args: &[&str], dir: &Path) -> Written {
    let out = gaitgen(args);
    assert!(
        out.status.success(),
        "gaitgen {}\n{}",
        args.join(" "),
        text(&out.stderr)
    );
    let sto = Storage::read_file(dir.join("inverse_dynamics.sto")).unwrap();
    Written {
        time: sto.time().to_vec(),
        sto,
        joints: read_csv(&dir.join("joint_loads.csv")),
        residuals: read_csv(&dir.join("residuals.csv")),
        stdout: text(&out.stdout),
    }
}

/// The largest |residual force| / BW, |residual moment| / (BW x 1 m), and |joint DOF moment
/// error| / (BW x 1 m) over the frames whose index is within `[skip, len - skip)`.
fn errors(model: &Model, trial: &Trial, w: &Written, stride: usize, skip: usize) -> [f64; 3] {
    let base = model.floating.clone().unwrap();
    let weight = model.total_mass() * 9.81;
    let mut worst = [0.0f64; 3];
    let n = w.time.len();
    for f in skip..n - skip {
        let truth = &trial.tau[f * stride];
        assert!((trial.time[f * stride] - w.time[f]).abs() < 1e-9);
        for (d, dof) in model.dofs.iter().enumerate() {
            if d == model.rollover.dof {
                continue;
            }
            let label = if base.dofs().contains(&d) && d < base.first_dof + 3 {
                format!("{}_force", dof.name)
            } else {
                format!("{}_moment", dof.name)
            };
            let got = w.sto.column(&label).unwrap_or_else(|| panic!("{label}"))[f];
            let k = if !base.dofs().contains(&d) {
                2
            } else if d < base.first_dof + 3 {
                0
            } else {
                1
            };
            let want = if k == 2 { truth[d] } else { 0.0 };
            worst[k] = worst[k].max((got - want).abs() / weight);
        }
    }
    worst
}

/// RMS error of the sagittal moments (hips, knees, ankles `_x`) in Nm/kg over the frames from
/// 0.1 s to 0.9 s.
fn sagittal_rms(model: &Model, trial: &Trial, w: &Written, stride: usize) -> f64 {
    let dofs: Vec<usize> = ["right_hip_x", "right_knee_x", "right_ankle_x", "left_hip_x"]
        .iter()
        .chain(&["left_knee_x", "left_ankle_x"])
        .map(|n| model.dof_id(n).unwrap())
        .collect();
    let mass = model.total_mass();
    let (mut sum, mut count) = (0.0, 0);
    for (f, &t) in w.time.iter().enumerate() {
        if !(0.1..=0.9).contains(&t) {
            continue;
        }
        for &d in &dofs {
            let label = format!("{}_moment", model.dofs[d].name);
            let e = (w.sto.column(&label).unwrap()[f] - trial.tau[f * stride][d]) / mass;
            sum += e * e;
            count += 1;
        }
    }
    (sum / count as f64).sqrt()
}

#[test]
fn a_synthetic_trial_leaves_no_residual_and_the_stance_phase_moments() {
    let dir = scratch_dir("id-synthetic");
    let (spec, model) = write_spec(&dir);
    let trial = make_trial(&model, 1000.0, 1.0);
    let (coords, grf, out) = (dir.join("trial.mot"), dir.join("grf.mot"), dir.join("out"));
    write_coordinates(&model, &trial, Layout::Gaitgen, &coords, None);
    write_grf(&trial, Layout::Gaitgen, false, &grf, None);
    let w = run_id(
        &[
            "id",
            s(&spec),
            "--coordinates",
            s(&coords),
            "--grf",
            s(&grf),
            "--cutoff",
            "none",
            "--frame",
            "gaitgen",
            "-o",
            s(&out),
        ],
        &out,
    );
    assert_eq!(w.time.len(), 1001);
    let all = errors(&model, &trial, &w, 1, 0);
    let interior = errors(&model, &trial, &w, 1, 5);
    println!(
        "1000 Hz, no filter: residual forces {:.2e} BW (all frames {:.2e}), residual moments \
         {:.2e} BW m ({:.2e}), joint DOF moments {:.2e} BW m ({:.2e})",
        interior[0], all[0], interior[1], all[1], interior[2], all[2]
    );
    // The brief's bound is 1e-6 BW; measured 1.8e-10 BW (forces), 7.9e-12 BW m (moments),
    // 9.8e-12 BW m (joint DOFs).
    assert!(interior[0] < 1e-8 && interior[1] < 1e-8, "{interior:?}");
    assert!(interior[2] < 1e-8, "{interior:?}");
    assert!(all.iter().all(|e| *e < 1e-3), "{all:?}");

    // The joint loads are the stance phase's, per joint (N, Nm, child frame).
    let (header, rows) = &w.joints;
    let weight = model.total_mass() * 9.81;
    let mut worst = 0.0f64;
    for (f, row) in rows.iter().enumerate().skip(5).take(rows.len() - 10) {
        for (b, j) in model.joints() {
            for (kind, truth) in [
                ("force", &trial.joint_force[f][b]),
                ("moment", &trial.joint_moment[f][b]),
            ] {
                for (k, a) in ["x", "y", "z"].iter().enumerate() {
                    let name = format!("{kind}.{}.{a}", j.name);
                    let at = header.iter().position(|h| *h == name).unwrap();
                    worst = worst.max((row[at] - truth[k]).abs() / weight);
                }
            }
        }
    }
    println!("joint loads: {worst:.2e} BW (BW m)");
    assert!(worst < 1e-8, "{worst:e}");

    // The residuals file: the six DOFs in N and Nm and as percentages.
    let (header, rows) = &w.residuals;
    assert_eq!(
        header[..7],
        ["time", "F_x", "F_y", "F_z", "M_x", "M_y", "M_z"]
    );
    assert!(header.contains(&"F_z_percent_bw".to_string()));
    assert!(header.contains(&"M_x_percent_bw_height".to_string()));
    assert_eq!(rows.len(), 1001);
    let fz = header.iter().position(|h| h == "F_z").unwrap();
    let pct = header.iter().position(|h| h == "F_z_percent_bw").unwrap();
    for row in rows {
        assert!((row[pct] - 100.0 * row[fz] / weight).abs() < 1e-12);
    }

    // The summary.
    let out_text = &w.stdout;
    for needed in [
        "1001 frames from 0 s to 1 s (1000 Hz)",
        "cut-off: none",
        "right_foot <- `r_`",
        "left_foot <- `l_`",
        "peak joint moments (Nm/kg)",
        "right_knee_x",
        "residuals (RMS)",
        "% of body weight x height (1.75 m)",
        "events (vertical force through 20 N): `r_`: strike before the start, off after the end",
        "inverse_dynamics.sto",
    ] {
        assert!(out_text.contains(needed), "`{needed}` in:\n{out_text}");
    }
    println!("{out_text}");

    // --from/--to select frames.
    let part = dir.join("part");
    let w = run_id(
        &[
            "id",
            s(&spec),
            "--coordinates",
            s(&coords),
            "--grf",
            s(&grf),
            "--cutoff",
            "none",
            "--frame",
            "gaitgen",
            "--from",
            "0.25",
            "--to",
            "0.5",
            "-o",
            s(&part),
        ],
        &part,
    );
    assert_eq!(w.time.len(), 251);
    assert!((w.time[0] - 0.25).abs() < 1e-12 && (w.time[250] - 0.5).abs() < 1e-12);
}

#[test]
fn the_opensim_frame_degrees_a_coordinate_map_and_a_loads_file_give_the_same_results() {
    let dir = scratch_dir("id-opensim");
    let (spec, model) = write_spec(&dir);
    let trial = make_trial(&model, 1000.0, 1.0);
    let (coords, grf) = (dir.join("trial.mot"), dir.join("grf.mot"));
    write_coordinates(&model, &trial, Layout::Gaitgen, &coords, None);
    write_grf(&trial, Layout::Gaitgen, false, &grf, None);
    let (os_coords, os_grf) = (dir.join("os_trial.mot"), dir.join("os_grf.mot"));
    write_coordinates(&model, &trial, Layout::OpenSim, &os_coords, None);
    write_grf(&trial, Layout::OpenSim, true, &os_grf, None);
    let (loads, map) = (dir.join("loads.toml"), dir.join("map.toml"));
    std::fs::write(&loads, LOADS_ORDINAL).unwrap();
    std::fs::write(&map, KNEE_MAP).unwrap();
    let (a, b) = (dir.join("a"), dir.join("b"));
    let wa = run_id(
        &[
            "id",
            s(&spec),
            "--coordinates",
            s(&coords),
            "--grf",
            s(&grf),
            "--frame",
            "gaitgen",
            "-o",
            s(&a),
        ],
        &a,
    );
    // OpenSim is the default frame of .mot files.
    let wb = run_id(
        &[
            "id",
            s(&spec),
            "--coordinates",
            s(&os_coords),
            "--grf",
            s(&os_grf),
            "--loads",
            s(&loads),
            "--coordinate-map",
            s(&map),
            "-o",
            s(&b),
        ],
        &b,
    );
    assert!(wb.stdout.contains("frame: opensim"), "{}", wb.stdout);
    assert!(wb.stdout.contains("cut-off: 6 Hz"), "{}", wb.stdout);
    let weight = model.total_mass() * 9.81;
    let mut worst = 0.0f64;
    assert_eq!(wa.sto.labels(), wb.sto.labels());
    for label in wa.sto.labels() {
        let (x, y) = (wa.sto.column(label).unwrap(), wb.sto.column(label).unwrap());
        for (p, q) in x.iter().zip(y) {
            worst = worst.max((p - q).abs() / weight);
        }
    }
    println!("opensim vs gaitgen layout (6 Hz filter): largest difference {worst:.2e} BW (m)");
    assert!(worst < 1e-9, "{worst:e}");
    assert_eq!(wa.joints.1.len(), wb.joints.1.len());
}

#[test]
fn filtering_reduces_the_error_of_noisy_data() {
    let dir = scratch_dir("id-noise");
    let (spec, model) = write_spec(&dir);
    let trial = make_trial(&model, 100.0, 1.0);
    let mut rng = Rng(7);
    let (coords, grf) = (dir.join("noisy.mot"), dir.join("noisy_grf.mot"));
    // 0.001 rad (0.057 deg) and 1 mm of noise on the coordinates, 2 N on the forces.
    write_coordinates(
        &model,
        &trial,
        Layout::Gaitgen,
        &coords,
        Some((&mut rng, 1e-3)),
    );
    write_grf(&trial, Layout::Gaitgen, false, &grf, Some((&mut rng, 2.0)));
    let mut figures = Vec::new();
    for cutoff in ["none", "6"] {
        let out = dir.join(format!("out-{cutoff}"));
        let w = run_id(
            &[
                "id",
                s(&spec),
                "--coordinates",
                s(&coords),
                "--grf",
                s(&grf),
                "--frame",
                "gaitgen",
                "--cutoff",
                cutoff,
                "-o",
                s(&out),
            ],
            &out,
        );
        figures.push(sagittal_rms(&model, &trial, &w, 1));
    }
    // Without noise, the filter's own error.
    let (clean, clean_grf) = (dir.join("clean.mot"), dir.join("clean_grf.mot"));
    write_coordinates(&model, &trial, Layout::Gaitgen, &clean, None);
    write_grf(&trial, Layout::Gaitgen, false, &clean_grf, None);
    let out = dir.join("out-clean");
    let w = run_id(
        &[
            "id",
            s(&spec),
            "--coordinates",
            s(&clean),
            "--grf",
            s(&clean_grf),
            "--frame",
            "gaitgen",
            "-o",
            s(&out),
        ],
        &out,
    );
    let clean_filtered = sagittal_rms(&model, &trial, &w, 1);
    println!(
        "100 Hz with noise, RMS error of the sagittal moments 0.1-0.9 s: no filter {:.4} Nm/kg, \
         6 Hz {:.4} Nm/kg; noise-free at 6 Hz {:.5} Nm/kg",
        figures[0], figures[1], clean_filtered
    );
    assert!(figures[1] < figures[0] / 5.0, "{figures:?}");
}

fn args(v: &[String]) -> Vec<&str> {
    v.iter().map(String::as_str).collect()
}

/// The error of a run that must fail, and that nothing was written into `out`.
fn fails(args: &[&str], out: &Path) -> String {
    let o = gaitgen(args);
    assert_eq!(o.status.code(), Some(1), "{}", text(&o.stdout));
    assert!(
        !out.join("inverse_dynamics.sto").exists() && !out.join("residuals.csv").exists(),
        "wrote output"
    );
    text(&o.stderr)
}

#[test]
fn bad_inputs_are_errors_that_name_the_file_and_the_place() {
    let dir = scratch_dir("id-errors");
    let (spec, model) = write_spec(&dir);
    let trial = make_trial(&model, 100.0, 0.3);
    let (coords, grf, out) = (dir.join("trial.mot"), dir.join("grf.mot"), dir.join("out"));
    write_coordinates(&model, &trial, Layout::Gaitgen, &coords, None);
    write_grf(&trial, Layout::Gaitgen, false, &grf, None);
    let base = |c: &Path, g: &Path, o: &Path| -> Vec<String> {
        [
            "id",
            s(&spec),
            "--coordinates",
            s(c),
            "--grf",
            s(g),
            "--frame",
            "gaitgen",
            "-o",
            s(o),
        ]
        .map(String::from)
        .to_vec()
    };

    // A missing DOF column, named, with the columns there and a suggestion.
    let misspelt = dir.join("misspelt.mot");
    let text_of = std::fs::read_to_string(&coords).unwrap();
    std::fs::write(&misspelt, text_of.replace("right_knee_x", "right_kne_x")).unwrap();
    let e = fails(&args(&base(&misspelt, &grf, &out)), &out);
    let misspelt_text = std::fs::read_to_string(&misspelt).unwrap();
    let (line, at) = misspelt_text
        .lines()
        .enumerate()
        .find_map(|(i, l)| l.find("right_kne_x").map(|c| (i + 1, c + 1)))
        .unwrap();
    assert!(
        e.contains(&format!("{}:{line}:{at}: ", misspelt.display())),
        "{e}"
    );
    assert!(
        e.contains("no column for the DOF `right_knee_x` (did you mean `right_kne_x`?)"),
        "{e}"
    );
    assert!(e.contains("the file's columns are: pelvis_tx"), "{e}");

    // Loads whose rows are not uniformly sampled: the file and the lines.
    let uneven = dir.join("uneven.mot");
    let grf_text = std::fs::read_to_string(&grf).unwrap();
    let lines: Vec<&str> = grf_text.lines().collect();
    let header_end = lines.iter().position(|l| *l == "endheader").unwrap();
    let row = header_end + 2 + 10; // the 11th data row (t = 0.1 s)
    let mut changed: Vec<String> = lines.iter().map(|l| l.to_string()).collect();
    let rest = changed[row].split_once('\t').unwrap().1.to_string();
    changed[row] = format!("0.1035\t{rest}");
    std::fs::write(&uneven, changed.join("\n") + "\n").unwrap();
    let e = fails(&args(&base(&coords, &uneven, &out)), &out);
    assert!(
        e.contains(&format!("{}:{}:1:", uneven.display(), row + 1)),
        "{e}"
    );
    assert!(e.contains("not sampled at a uniform rate"), "{e}");
    assert!(e.contains(&format!("to line {}", row + 1)), "{e}");

    // The output folder is a file.
    let file = dir.join("a-file");
    std::fs::write(&file, "x").unwrap();
    let e = fails(&args(&base(&coords, &grf, &file)), &out);
    assert!(e.contains("a-file") && e.contains("is a file"), "{e}");
    assert_eq!(std::fs::read_to_string(&file).unwrap(), "x");

    // A spec without a floating phase.
    let plain = dir.join("plain.toml");
    std::fs::write(&plain, common::stance_only_spec_text()).unwrap();
    let mut v = base(&coords, &grf, &out);
    v[1] = s(&plain).to_string();
    let e = fails(&args(&v), &out);
    assert!(
        e.contains("plain.toml") && e.contains("no floating phase"),
        "{e}"
    );

    // A loads file naming a column that is not there: its line and column.
    let loads = dir.join("bad_loads.toml");
    std::fs::write(&loads, LOADS_ORDINAL).unwrap();
    let mut v = base(&coords, &grf, &out);
    v.extend(["--loads".to_string(), s(&loads).to_string()]);
    let e = fails(&args(&v), &out);
    assert!(e.contains(&format!("{}:4:9:", loads.display())), "{e}");
    assert!(e.contains("has no column `ground_force_vx`"), "{e}");

    // Ordinal force sets without a loads file: ask for one, and show it.
    let ordinal = dir.join("ordinal.mot");
    write_grf(&trial, Layout::Gaitgen, true, &ordinal, None);
    let e = fails(&args(&base(&coords, &ordinal, &out)), &out);
    assert!(
        e.contains("--loads") && e.contains("force = \"1_ground_force_v\""),
        "{e}"
    );

    // A bad cut-off, a bad frame.
    let mut v = base(&coords, &grf, &out);
    v.extend(["--cutoff".to_string(), "60".to_string()]);
    let e = fails(&args(&v), &out);
    assert!(e.contains("Nyquist") && e.contains("50"), "{e}");
    let mut v = base(&coords, &grf, &out);
    v[7] = "lab".to_string();
    let e = fails(&args(&v), &out);
    assert!(e.contains("--frame `lab`"), "{e}");
}

/// The largest |difference| / BW between two runs' generalised forces.
fn largest_difference(model: &Model, a: &Written, b: &Written) -> f64 {
    let weight = model.total_mass() * 9.81;
    let mut worst = 0.0f64;
    for label in a.sto.labels() {
        let (x, y) = (a.sto.column(label).unwrap(), b.sto.column(label).unwrap());
        for (p, q) in x.iter().zip(y) {
            worst = worst.max((p - q).abs() / weight);
        }
    }
    worst
}

#[test]
fn the_distributed_method_needs_no_residual_and_in_single_stance_is_the_measured_one() {
    let dir = scratch_dir("id-distributed");
    let (spec, model) = write_spec(&dir);
    let run = |trial: &Trial, name: &str, method: &str, bias: bool| -> Written {
        let (coords, grf) = (
            dir.join(format!("{name}.mot")),
            dir.join(format!("{name}_grf.mot")),
        );
        write_coordinates(&model, trial, Layout::Gaitgen, &coords, None);
        if bias {
            // A plate calibration error: forces 5 % high, points 2 cm forward.
            let mut biased = Trial {
                time: trial.time.clone(),
                q: Vec::new(),
                tau: Vec::new(),
                joint_force: Vec::new(),
                joint_moment: Vec::new(),
                grf: trial.grf.clone(),
            };
            for frame in biased.grf.iter_mut() {
                for foot in frame.iter_mut() {
                    foot[0].iter_mut().for_each(|x| *x *= 1.05);
                    foot[1][1] += 0.02;
                }
            }
            write_grf(&biased, Layout::Gaitgen, false, &grf, None);
        } else {
            write_grf(trial, Layout::Gaitgen, false, &grf, None);
        }
        let out = dir.join(format!("{name}-{method}"));
        run_id(
            &[
                "id",
                s(&spec),
                "--coordinates",
                s(&coords),
                "--grf",
                s(&grf),
                "--frame",
                "gaitgen",
                "--cutoff",
                "none",
                "--method",
                method,
                "-o",
                s(&out),
            ],
            &out,
        )
    };
    // Single stance: all of the load on the stance foot, as measured.
    let single = make_trial_in(&model, 1000.0, 0.5, "right_single_stance");
    let (m, d) = (
        run(&single, "single", "measured", false),
        run(&single, "single", "distributed", false),
    );
    let same = largest_difference(&model, &m, &d);
    assert!(d.stdout.contains("method: distributed"), "{}", d.stdout);
    // Double stance with biased plates: the measured method leaves residuals, the distributed
    // one none.
    let double = make_trial(&model, 1000.0, 0.5);
    let (m, d) = (
        run(&double, "double", "measured", true),
        run(&double, "double", "distributed", true),
    );
    let weight = model.total_mass() * 9.81;
    let largest = |w: &Written| {
        let (header, rows) = &w.residuals;
        let fz = header.iter().position(|h| h == "F_z").unwrap();
        let my = header.iter().position(|h| h == "M_x").unwrap();
        rows.iter()
            .skip(5)
            .take(rows.len() - 10)
            .map(|r| (r[fz].abs() / weight).max(r[my].abs() / weight))
            .fold(0.0, f64::max)
    };
    let (rm, rd) = (largest(&m), largest(&d));
    let error_m = sagittal_rms(&model, &double, &m, 1);
    let error_d = sagittal_rms(&model, &double, &d, 1);
    println!(
        "distributed: single stance vs measured {same:.2e} BW (m); biased double stance: \
         residual F_z, M_x {rm:.3} BW (m) measured, {rd:.2e} distributed; sagittal moment \
         error {error_m:.4} Nm/kg measured, {error_d:.2e} Nm/kg distributed\n{}",
        d.stdout
    );
    assert!(same < 1e-8, "{same:e}");
    assert!(rm > 0.04, "{rm}");
    assert!(rd < 1e-8, "{rd:e}");
    // The stance phase shares its total as the distributed method does (in proportion, about
    // a common centre-of-pressure shift), so scaled and shifted plates are fully corrected.
    assert!(error_m > 0.05 && error_d < 1e-6, "{error_m} {error_d}");
    assert!(
        d.stdout.contains("correction RMS 20.000 mm"),
        "{}",
        d.stdout
    );
}
