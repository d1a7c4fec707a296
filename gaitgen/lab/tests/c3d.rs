//! C3D reader: the shared Vicon trial (facts, ezc3d's numbers, Vicon's own ground reaction),
//! synthetic files written here (processor types, formats, plate conventions), and fuzzing.

#![allow(clippy::needless_range_loop)] // x, y, z loops over several arrays at once

use gaitgen_lab::c3d::{
    C3d, ChannelSign, FrameWindow, Parameter, ParameterData, PlateOptions, Processor,
};
use proptest::prelude::*;
use std::path::PathBuf;
use std::sync::OnceLock;
use std::time::{Duration, Instant};

// ---------------------------------------------------------------------------------------------
// The shared file.

fn shared_path() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../../../shared/data/c3d/vicon_plugingait_4plates.c3d")
}

fn shared_bytes() -> &'static [u8] {
    static BYTES: OnceLock<Vec<u8>> = OnceLock::new();
    BYTES.get_or_init(|| {
        let path = shared_path();
        std::fs::read(&path).unwrap_or_else(|e| {
            panic!(
                "the shared C3D trial is missing at {} ({e}): the tests need shared/ beside the clone \
                 (see shared/data/c3d/README.md)",
                path.display()
            )
        })
    })
}

fn shared() -> &'static C3d {
    static C3D: OnceLock<C3d> = OnceLock::new();
    C3D.get_or_init(
        || match C3d::from_bytes("vicon_plugingait_4plates.c3d", shared_bytes()) {
            Ok(c) => c,
            Err(e) => panic!("{e}"),
        },
    )
}

#[test]
fn shared_trial_points_analog_parameters() {
    let c = shared();
    assert_eq!(c.processor, Processor::Intel);
    assert_eq!(c.points.labels.len(), 191);
    assert_eq!(c.n_frames(), 337);
    assert_eq!(c.first_frame, 249);
    assert_eq!(c.points.rate, 100.0);
    assert_eq!(c.points.units, "mm");
    assert_eq!(c.points.metres_per_unit(), Some(1e-3));
    assert_eq!(c.analog.labels.len(), 42);
    assert_eq!(c.analog.rate, 1000.0);
    assert_eq!(c.analog.samples_per_frame, 10);
    assert!(c.analog.values.iter().all(|ch| ch.len() == 3370));
    assert_eq!(c.analog.labels[2], "Force.Fz1");
    assert_eq!(c.analog.units[3], "Nmm");
    for label in [
        "LASI",
        "RASI",
        "SACR",
        "LKNE",
        "LHipAngles",
        "LGroundReactionForce",
        "CentreOfMass",
    ] {
        assert!(c.points.index(label).is_some(), "no point {label}");
    }
    // Invalid samples are NaN: Vicon's left GRF is only defined while the left foot is on a plate.
    let l = c.points.trajectory("LGroundReactionForce").unwrap();
    assert!(l[93][0].is_nan() && l[146][2] > 9.0);
    let rate = c.parameter_by_path("POINT:RATE").unwrap();
    assert_eq!(rate.data, ParameterData::Float(vec![100.0]));
    assert_eq!(
        c.parameter_by_path("point:units")
            .and_then(Parameter::first_string)
            .as_deref(),
        Some("mm")
    );
    assert_eq!(
        c.parameter("FORCE_PLATFORM", "CHANNEL").unwrap().dimensions,
        vec![6, 4]
    );
    assert!(c.groups.iter().any(|g| g.name == "PROCESSING"));
    assert!((c.body_mass().unwrap() - 63.6).abs() < 1e-4);
    assert_eq!(c.height(), Some(1580.0));
    assert_eq!(c.processing("LLegLength"), Some(850.0));
    assert_eq!(c.processing("NoSuchThing"), None);
}

#[test]
fn shared_trial_events() {
    let c = shared();
    let events = c.events().unwrap();
    assert_eq!(events.len(), 13);
    let count = |context: &str, label: &str| {
        events
            .iter()
            .filter(|e| e.context == context && e.label == label)
            .count()
    };
    assert_eq!(count("Left", "Foot Strike"), 3);
    assert_eq!(count("Right", "Foot Strike"), 3);
    assert_eq!(count("Left", "Foot Off"), 3);
    assert_eq!(count("Right", "Foot Off"), 4);
    let first = &events[0];
    assert_eq!(
        (first.context.as_str(), first.label.as_str()),
        ("Left", "Foot Strike")
    );
    assert!((first.time - 3.42).abs() < 1e-6, "{}", first.time);
    assert!((c.frame_at_time(first.time) - 94.0).abs() < 1e-4);
    assert_eq!(first.subject, "19290829m");
    // Every event lies inside the trial.
    for e in &events {
        let f = c.frame_at_time(e.time);
        assert!((0.0..337.0).contains(&f), "{e:?} at frame {f}");
    }
}

#[test]
fn shared_trial_force_platforms() {
    let c = shared();
    let plates = c.force_platforms().unwrap();
    assert_eq!(plates.len(), 4);
    assert!(
        plates
            .iter()
            .all(|p| p.plate_type == 2 && p.channels.len() == 6 && p.cal_matrix.is_none())
    );
    assert_eq!(plates[1].channels, vec![7, 8, 9, 10, 11, 12]);
    assert!((plates[0].origin[2] - 42.926).abs() < 1e-3);
    assert!((plates[3].corners[0][0] - 1005.819).abs() < 1e-3);
}

/// The subject's weight comes out upward (+Z, the lab's vertical) with the default sign, and
/// downward when the channels are declared to be the load on the plate.
#[test]
fn shared_trial_weight_is_upward() {
    let c = shared();
    let w = c.plate_wrench(0, &PlateOptions::default()).unwrap();
    let f = w.force[93];
    assert!(f[2] > 600.0 && f[2] > 5.0 * f[0].abs(), "{f:?}");
    let load = c
        .plate_wrench(
            0,
            &PlateOptions {
                sign: ChannelSign::Load,
                ..Default::default()
            },
        )
        .unwrap();
    assert_eq!(load.force[93], [-f[0], -f[1], -f[2]]);
    assert_eq!(load.cop[93], w.cop[93]);
    // Loaded: the COP is on the plate's surface (z = 0 in the lab) and inside its corners.
    let cop = w.cop[93];
    assert!(
        cop[2].abs() < 1e-9 && (-0.508..0.0).contains(&cop[0]) && (0.0..0.4636).contains(&cop[1]),
        "{cop:?}"
    );
    // Unloaded (frame 35, 0 N): COP and free moment undefined, force as measured.
    assert!(w.cop[35][0].is_nan() && w.free_moment[35][2].is_nan());
    assert!(w.force[35].iter().all(|v| v.is_finite()));
    // Plate 2 is never stepped on but reads about -31 N: above 20 N the COP is computed, a
    // higher threshold removes it.
    let strict = c
        .plate_wrench(
            2,
            &PlateOptions {
                cop_threshold: 50.0,
                ..Default::default()
            },
        )
        .unwrap();
    assert!(strict.cop.iter().all(|p| p[0].is_nan()));
    assert!(c.plate_wrench(2, &PlateOptions::default()).unwrap().cop[35][0].is_finite());
    assert!(c.plate_wrench(4, &PlateOptions::default()).is_err());
}

/// Vicon's own `LGroundReactionForce` / `RGroundReactionForce` points (Plug-in Gait: the ground
/// reaction on the foot, lab frame, N per kg of `PROCESSING:Bodymass`, one plate per foot) against
/// our plates. The plate of each loaded frame is given to the foot whose heel/toe/ankle markers
/// are nearest its COP (independent of Vicon's own assignment). With the centred window (Vicon's)
/// they agree to float precision; with the frame's own samples (4.5 ms late) they do not.
#[test]
fn shared_trial_agrees_with_vicon_ground_reaction() {
    let c = shared();
    let mass = c.body_mass().unwrap();
    let grf = |side: &str| {
        c.points
            .trajectory(&format!("{side}GroundReactionForce"))
            .unwrap()
    };
    let foot = |side: &str, f: usize| {
        let ms: Vec<[f64; 3]> = ["HEE", "TOE", "ANK"]
            .iter()
            .map(|m| c.points.trajectory(&format!("{side}{m}")).unwrap()[f])
            .collect();
        [0, 1].map(|k| ms.iter().map(|p| p[k]).sum::<f64>() / 3.0 * 1e-3)
    };
    let compare = |window: FrameWindow| {
        let wrenches = c
            .plate_wrenches(&PlateOptions {
                window,
                ..Default::default()
            })
            .unwrap();
        let (mut worst, mut n, mut sides) = (0.0f64, 0, std::collections::BTreeSet::new());
        for (plate, w) in wrenches.iter().enumerate() {
            for f in 0..c.n_frames() {
                if w.force[f][2] < 50.0 {
                    continue;
                }
                let cop = w.cop[f];
                let dist = |side: &str| {
                    let p = foot(side, f);
                    (p[0] - cop[0]).hypot(p[1] - cop[1])
                };
                let side = if dist("L") < dist("R") { "L" } else { "R" };
                let vicon = grf(side)[f];
                if vicon[0].is_nan() {
                    continue;
                }
                sides.insert((plate, side));
                for k in 0..3 {
                    worst = worst.max((w.force[f][k] / mass - vicon[k]).abs());
                }
                n += 1;
            }
        }
        (worst, n, sides)
    };
    let (worst, n, sides) = compare(FrameWindow::Centred);
    assert!(n >= 180, "only {n} loaded frames compared");
    assert_eq!(
        sides.into_iter().collect::<Vec<_>>(),
        vec![(0, "R"), (1, "L"), (3, "R")]
    );
    eprintln!("Vicon GRF: {n} loaded plate frames, max abs difference {worst} N/kg");
    // Measured: 1.4e-6 N/kg (the points are stored as f32).
    assert!(worst < 1e-5, "max |ours - Vicon| = {worst} N/kg");
    let (worst_own, _, _) = compare(FrameWindow::Own);
    assert!(
        worst_own > 0.5,
        "the frame's own samples should lag Vicon: {worst_own} N/kg"
    );
}

#[test]
fn shared_trial_agrees_with_ezc3d() {
    let c = shared();
    let text = std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/tests/fixtures/vicon_4plates_ezc3d.json"
    ))
    .expect("fixture vicon_4plates_ezc3d.json");
    let fixture: serde_json::Value = serde_json::from_str(&text).unwrap();
    let num = |v: &serde_json::Value| v.as_f64().unwrap_or(f64::NAN);
    let vec3 = |v: &serde_json::Value| [0, 1, 2].map(|k| num(&v[k]));
    assert_eq!(fixture["n_points"], 191);
    assert_eq!(fixture["n_frames"].as_u64(), Some(c.n_frames() as u64));
    for p in fixture["points"].as_array().unwrap() {
        let ours = c.points.trajectory(p["label"].as_str().unwrap()).unwrap()
            [p["frame"].as_u64().unwrap() as usize];
        let theirs = vec3(&p["xyz"]);
        for k in 0..3 {
            // Both read the same f32; the JSON text round trip costs a few ulps.
            let same = (ours[k] - theirs[k]).abs() <= 1e-12 * theirs[k].abs().max(1.0);
            assert!(
                same || (ours[k].is_nan() && theirs[k].is_nan()),
                "{p}: {ours:?}"
            );
        }
    }
    for a in fixture["analog"].as_array().unwrap() {
        let ours = c.analog.values[a["channel"].as_u64().unwrap() as usize]
            [a["sample"].as_u64().unwrap() as usize];
        assert!(
            (ours - num(&a["value"])).abs() <= 1e-12 * ours.abs().max(1.0),
            "{a}: {ours}"
        );
    }
    let options = PlateOptions {
        window: FrameWindow::Instant,
        ..Default::default()
    };
    let wrenches = c.plate_wrenches(&options).unwrap();
    let (mut force_err, mut cop_err, mut tz_err, mut moment_err, mut n) =
        (0.0f64, 0.0f64, 0.0f64, 0.0f64, 0);
    for p in fixture["plates"].as_array().unwrap() {
        let w = &wrenches[p["plate"].as_u64().unwrap() as usize];
        let f = p["frame"].as_u64().unwrap() as usize;
        let (force, cop, tz, m) = (
            vec3(&p["force"]),
            vec3(&p["cop_mm"]),
            vec3(&p["tz_nmm"]),
            vec3(&p["moment_at_centre_nmm"]),
        );
        for k in 0..3 {
            force_err = force_err.max((w.force[f][k] - force[k]).abs());
            moment_err = moment_err.max((w.moment_at_centre[f][k] * 1e3 - m[k]).abs());
        }
        if w.force[f][2].abs() >= 20.0 {
            n += 1;
            for k in 0..3 {
                cop_err = cop_err.max((w.cop[f][k] * 1e3 - cop[k]).abs());
            }
            tz_err = tz_err.max((w.free_moment[f][2] * 1e3 - tz[2]).abs());
        } else {
            assert!(w.cop[f][0].is_nan());
        }
    }
    assert!(n >= 8, "{n} loaded samples");
    // Measured: force 1e-12 N, moment 1e-9 N mm, COP 1e-12 mm, free moment 1e-9 N mm.
    eprintln!(
        "ezc3d: force {force_err} N, moment {moment_err} N mm, COP {cop_err} mm, Tz {tz_err} N mm"
    );
    assert!(force_err < 1e-6, "force {force_err} N");
    assert!(moment_err < 1e-4, "moment {moment_err} N mm");
    assert!(cop_err < 1e-6, "COP {cop_err} mm");
    assert!(tz_err < 1e-4, "free moment {tz_err} N mm");
}

// ---------------------------------------------------------------------------------------------
// Synthetic files.

/// A parameter to write: group, name, type (-1, 1, 2, 4), dimensions, values as raw bytes.
struct P {
    group: &'static str,
    name: &'static str,
    kind: i8,
    dims: Vec<u8>,
    data: Vec<u8>,
}

fn enc16(processor: Processor, v: u16) -> [u8; 2] {
    if processor == Processor::Mips {
        v.to_be_bytes()
    } else {
        v.to_le_bytes()
    }
}

fn encf(processor: Processor, v: f32) -> [u8; 4] {
    match processor {
        Processor::Intel => v.to_le_bytes(),
        Processor::Mips => v.to_be_bytes(),
        Processor::Dec => {
            if v == 0.0 {
                return [0; 4];
            }
            let [i0, i1, i2, i3] = (v * 4.0).to_le_bytes();
            [i2, i3, i0, i1]
        }
    }
}

fn pf(processor: Processor, group: &'static str, name: &'static str, dims: &[u8], v: &[f32]) -> P {
    P {
        group,
        name,
        kind: 4,
        dims: dims.to_vec(),
        data: v.iter().flat_map(|&x| encf(processor, x)).collect(),
    }
}
fn pi(processor: Processor, group: &'static str, name: &'static str, dims: &[u8], v: &[i16]) -> P {
    P {
        group,
        name,
        kind: 2,
        dims: dims.to_vec(),
        data: v.iter().flat_map(|&x| enc16(processor, x as u16)).collect(),
    }
}
fn pc(group: &'static str, name: &'static str, width: usize, v: &[&str]) -> P {
    let mut data = Vec::new();
    for s in v {
        let mut b = s.as_bytes().to_vec();
        b.resize(width, b' ');
        data.extend(b);
    }
    let dims = if v.len() == 1 {
        vec![width as u8]
    } else {
        vec![width as u8, v.len() as u8]
    };
    P {
        group,
        name,
        kind: -1,
        dims,
        data,
    }
}

/// A C3D file: header, parameters, and frames of `points` (x, y, z, residual word per point)
/// and `analog` (samples × channels, raw) values, as floats (`float`) or int16.
struct File {
    processor: Processor,
    float: bool,
    scale: f32,
    n_points: u16,
    analog_per_frame: u16,
    rate: f32,
    params: Vec<P>,
    frames: Vec<Vec<f32>>,
}

impl File {
    fn bytes(&self) -> Vec<u8> {
        let pr = self.processor;
        let mut section = vec![1u8, 0x50, 0, 83 + pr_code(pr)];
        let mut groups: Vec<&str> = Vec::new();
        for p in &self.params {
            if !groups.contains(&p.group) {
                groups.push(p.group);
            }
        }
        for (gi, g) in groups.iter().enumerate() {
            section.push(g.len() as u8);
            section.push((-(gi as i8 + 1)) as u8);
            section.extend(g.as_bytes());
            section.extend(enc16(pr, 3));
            section.push(0);
        }
        for p in &self.params {
            let gi = groups.iter().position(|g| *g == p.group).unwrap() as i8 + 1;
            section.push(p.name.len() as u8);
            section.push(gi as u8);
            section.extend(p.name.as_bytes());
            let len = 2 + 1 + 1 + p.dims.len() + p.data.len() + 1;
            section.extend(enc16(pr, len as u16));
            section.push(p.kind as u8);
            section.push(p.dims.len() as u8);
            section.extend(&p.dims);
            section.extend(&p.data);
            section.push(0);
        }
        section.extend([0, 0]);
        let blocks = section.len().div_ceil(512);
        section[2] = blocks as u8;
        section.resize(blocks * 512, 0);
        let data_block = 2 + blocks as u16 + 1 - 1 + 1; // header block 1, params from block 2
        let mut header = vec![0u8; 512];
        header[0] = 2;
        header[1] = 0x50;
        let n_frames = self.frames.len() as u16;
        let words = [
            (2, self.n_points),
            (3, self.analog_per_frame),
            (4, 1),
            (5, n_frames.max(1)),
            (9, data_block),
            (10, if self.n_points > 0 { 1 } else { 0 }),
        ];
        for (w, v) in words {
            header[2 * (w - 1)..2 * w].copy_from_slice(&enc16(pr, v));
        }
        header[12..16].copy_from_slice(&encf(
            pr,
            if self.float {
                -self.scale.abs()
            } else {
                self.scale
            },
        ));
        header[20..24].copy_from_slice(&encf(pr, self.rate));
        let mut out = header;
        out.extend(section);
        out.resize((usize::from(data_block) - 1) * 512, 0);
        for frame in &self.frames {
            for &v in frame {
                if self.float {
                    out.extend(encf(pr, v));
                } else {
                    out.extend(enc16(pr, v as i16 as u16));
                }
            }
        }
        out
    }
}

fn pr_code(p: Processor) -> u8 {
    match p {
        Processor::Intel => 1,
        Processor::Dec => 2,
        Processor::Mips => 3,
    }
}

/// One point, two frames (the second invalid), two analog channels of two samples per frame.
fn small_file(processor: Processor, float: bool) -> File {
    let scale = 0.5;
    let params = vec![
        pi(processor, "POINT", "USED", &[], &[1]),
        pf(
            processor,
            "POINT",
            "SCALE",
            &[],
            &[if float { -scale } else { scale }],
        ),
        pf(processor, "POINT", "RATE", &[], &[50.0]),
        pi(processor, "POINT", "FRAMES", &[], &[2]),
        pc("POINT", "LABELS", 4, &["HEEL"]),
        pc("POINT", "UNITS", 2, &["mm"]),
        pi(processor, "ANALOG", "USED", &[], &[2]),
        pf(processor, "ANALOG", "RATE", &[], &[100.0]),
        pf(processor, "ANALOG", "SCALE", &[2], &[2.0, -1.0]),
        pi(processor, "ANALOG", "OFFSET", &[2], &[10, 0]),
        pf(processor, "ANALOG", "GEN_SCALE", &[], &[0.5]),
        pc("ANALOG", "LABELS", 3, &["EMG", "FSW"]),
        pc("ANALOG", "UNITS", 1, &["V", "V"]),
        pi(processor, "EVENT", "USED", &[], &[1]),
        pc("EVENT", "CONTEXTS", 5, &["Left"]),
        pc("EVENT", "LABELS", 11, &["Foot Strike"]),
        pf(processor, "EVENT", "TIMES", &[2, 1], &[1.0, 2.5]),
        pf(processor, "PROCESSING", "Bodymass", &[], &[70.5]),
    ];
    // Integer format: coordinates stored as counts of `scale`.
    let c = |v: f32| if float { v } else { v / scale };
    let frames = vec![
        vec![c(100.0), c(-200.0), c(300.5), 3.0, 30.0, 4.0, 12.0, -6.0],
        vec![0.0, 0.0, 0.0, -1.0, 10.0, 0.0, 14.0, 8.0],
    ];
    File {
        processor,
        float,
        scale,
        n_points: 1,
        analog_per_frame: 4,
        rate: 50.0,
        params,
        frames,
    }
}

#[test]
fn synthetic_files_all_processors_and_formats() {
    for processor in [Processor::Intel, Processor::Dec, Processor::Mips] {
        for float in [true, false] {
            let bytes = small_file(processor, float).bytes();
            let c = C3d::from_bytes("small.c3d", &bytes)
                .unwrap_or_else(|e| panic!("{processor:?} {float}: {e}"));
            let what = format!("{processor:?} float={float}");
            assert_eq!(c.processor, processor);
            assert_eq!(c.n_frames(), 2, "{what}");
            assert_eq!(c.points.labels, vec!["HEEL"], "{what}");
            assert_eq!(c.points.rate, 50.0);
            assert_eq!(c.points.positions[0][0], [100.0, -200.0, 300.5], "{what}");
            assert_eq!(c.points.residuals[0][0], 1.5, "{what}");
            assert!(
                c.points.positions[0][1].iter().all(|v| v.is_nan()),
                "{what}"
            );
            assert!(c.points.residuals[0][1].is_nan());
            // (raw - offset) * scale * gen_scale; samples of a frame interleave the channels.
            assert_eq!(c.analog.values[0], vec![20.0, 2.0, 0.0, 4.0], "{what}");
            assert_eq!(c.analog.values[1], vec![-2.0, 3.0, 0.0, -4.0], "{what}");
            assert_eq!(c.analog.labels, vec!["EMG", "FSW"]);
            assert_eq!(c.analog.samples_per_frame, 2);
            let events = c.events().unwrap();
            assert_eq!(events.len(), 1);
            assert_eq!(events[0].time, 62.5, "{what}");
            assert_eq!(c.body_mass(), Some(70.5), "{what}");
        }
    }
}

#[test]
fn synthetic_unsigned_analog_and_missing_labels() {
    let mut f = small_file(Processor::Intel, false);
    f.params
        .retain(|p| !(p.group == "POINT" && p.name == "LABELS"));
    f.params.push(pc("ANALOG", "FORMAT", 8, &["UNSIGNED"]));
    f.frames[0][4] = -1.0; // 0xFFFF: 65535 unsigned
    let c = C3d::from_bytes("u.c3d", &f.bytes()).unwrap();
    assert_eq!(c.points.labels, vec!["POINT1"]);
    assert_eq!(c.analog.values[0][0], (65535.0 - 10.0) * 2.0 * 0.5);
}

#[test]
fn dec_float_reference_values() {
    // DEC F floats as stored (bytes 0..3): 1.0 is 0x4080 0x0000, -2.5 is 0xC120 0x0000.
    let mut f = small_file(Processor::Dec, true);
    f.params = vec![P {
        group: "G",
        name: "X",
        kind: 4,
        dims: vec![2],
        data: vec![0x80, 0x40, 0, 0, 0x20, 0xC1, 0, 0],
    }];
    f.n_points = 0;
    f.analog_per_frame = 0;
    f.frames.clear();
    let c = C3d::from_bytes("dec.c3d", &f.bytes()).unwrap();
    assert_eq!(c.parameter("G", "X").unwrap().floats(), vec![1.0, -2.5]);
}

#[test]
fn more_than_65535_frames_from_trial_fields() {
    let processor = Processor::Intel;
    let n = 70_000usize;
    let params = vec![
        pi(processor, "POINT", "USED", &[], &[0]),
        pf(processor, "POINT", "SCALE", &[], &[-1.0]),
        pf(processor, "POINT", "RATE", &[], &[100.0]),
        pi(processor, "POINT", "FRAMES", &[], &[-1]), // 65535
        pi(processor, "ANALOG", "USED", &[], &[1]),
        pi(processor, "TRIAL", "ACTUAL_START_FIELD", &[2], &[1, 0]),
        pi(
            processor,
            "TRIAL",
            "ACTUAL_END_FIELD",
            &[2],
            &[(n % 65536) as i16, (n / 65536) as i16],
        ),
    ];
    let frames = (0..n).map(|i| vec![i as f32]).collect();
    let f = File {
        processor,
        float: true,
        scale: 1.0,
        n_points: 0,
        analog_per_frame: 1,
        rate: 100.0,
        params,
        frames,
    };
    let c = C3d::from_bytes("long.c3d", &f.bytes()).unwrap();
    assert_eq!(c.analog.values[0].len(), n);
    assert_eq!(c.analog.values[0][n - 1], (n - 1) as f32 as f64);
}

/// A plate whose transducer origin is 40 mm below its surface (plate z down). A force applied
/// at a known surface point gives channels Fx Fy Fz Mx My Mz (about the transducer origin, force
/// of the plate on the body, N mm); the COP must come back at that point and the free moment at
/// the applied torque, whether ORIGIN is written Vicon's way (z = +40) or AMTI's (z = -40).
fn plate_file(plate_type: i16, origin_z: f32, channels: &[f32], cal: Option<&[f32]>) -> Vec<u8> {
    let pr = Processor::Intel;
    let n_ch = channels.len();
    // A 400 x 600 mm plate centred on (1000, 500, 0) mm, plate x = lab -Y, plate y = lab -X, z down.
    let corners: Vec<f32> = vec![
        800.0, 300.0, 0.0, // +x+y: lab (x small, y small)
        800.0, 700.0, 0.0, // -x+y
        1200.0, 700.0, 0.0, // -x-y
        1200.0, 300.0, 0.0, // +x-y
    ];
    let mut params = vec![
        pi(pr, "POINT", "USED", &[], &[1]),
        pf(pr, "POINT", "SCALE", &[], &[-1.0]),
        pf(pr, "POINT", "RATE", &[], &[100.0]),
        pc("POINT", "UNITS", 2, &["mm"]),
        pi(pr, "ANALOG", "USED", &[], &[n_ch as i16]),
        pc(
            "ANALOG",
            "UNITS",
            3,
            &vec!["N"; 3]
                .into_iter()
                .chain(vec!["Nmm"; n_ch - 3])
                .collect::<Vec<_>>(),
        ),
        pi(pr, "FORCE_PLATFORM", "USED", &[], &[1]),
        pi(pr, "FORCE_PLATFORM", "TYPE", &[1], &[plate_type]),
        pf(pr, "FORCE_PLATFORM", "CORNERS", &[3, 4, 1], &corners),
        pf(
            pr,
            "FORCE_PLATFORM",
            "ORIGIN",
            &[3, 1],
            &if plate_type == 3 {
                [100.0, 150.0, origin_z]
            } else {
                [0.0, 0.0, origin_z]
            },
        ),
        pi(
            pr,
            "FORCE_PLATFORM",
            "CHANNEL",
            &[n_ch as u8, 1],
            &(1..=n_ch as i16).collect::<Vec<_>>(),
        ),
    ];
    if let Some(m) = cal {
        params.push(pf(pr, "FORCE_PLATFORM", "CAL_MATRIX", &[6, 6, 1], m));
    }
    let mut frame = vec![0.0, 0.0, 0.0, 0.0];
    frame.extend(channels);
    File {
        processor: pr,
        float: true,
        scale: 1.0,
        n_points: 1,
        analog_per_frame: n_ch as u16,
        rate: 100.0,
        params,
        frames: vec![frame],
    }
    .bytes()
}

/// Channels (plate frame, about the transducer origin at (0, 0, +40) mm below the surface
/// centre) of a reaction force `f` applied at surface point `(px, py)` (mm) with free torque `tz`.
fn type2_channels(f: [f32; 3], px: f32, py: f32, tz: f32) -> Vec<f32> {
    // Lever from the transducer origin to the point: (px, py, -40) (surface on the -z side).
    let r = [px, py, -40.0];
    let m = [
        r[1] * f[2] - r[2] * f[1],
        r[2] * f[0] - r[0] * f[2],
        r[0] * f[1] - r[1] * f[0] + tz,
    ];
    vec![f[0], f[1], f[2], m[0], m[1], m[2]]
}

#[test]
fn type2_origin_sign_and_cop() {
    // The body pushes down and forward: the reaction (plate z down) points up (-z) and back.
    let ch = type2_channels([30.0, -20.0, -700.0], 50.0, -120.0, 900.0);
    for origin_z in [40.0, -40.0] {
        let c = C3d::from_bytes("plate.c3d", &plate_file(2, origin_z, &ch, None)).unwrap();
        let w = c.plate_wrench(0, &PlateOptions::default()).unwrap();
        // Plate (x, y, z) = lab (-Y, -X, -Z): force (30, -20, -700) -> lab (20, -30, 700).
        let f = w.force[0];
        assert!(
            (f[0] - 20.0).abs() < 1e-4 && (f[1] + 30.0).abs() < 1e-4 && (f[2] - 700.0).abs() < 1e-3,
            "{f:?}"
        );
        // COP: centre (1000, 500) mm + (-py, -px) = (1120, 450) mm.
        let cop = w.cop[0];
        assert!(
            (cop[0] - 1.120).abs() < 1e-6 && (cop[1] - 0.450).abs() < 1e-6 && cop[2].abs() < 1e-9,
            "{origin_z}: {cop:?}"
        );
        // Free moment 900 N mm about plate z (down) = -0.9 N m about lab Z.
        assert!(
            (w.free_moment[0][2] + 0.9).abs() < 1e-6,
            "{:?}",
            w.free_moment[0]
        );
    }
    // The wrong sign of the lever would move the COP by 2 * 40 * Fx / Fz: the test can fail.
    let bad = type2_channels([30.0, -20.0, -700.0], 50.0, -120.0, 0.0);
    let mut shifted = bad.clone();
    shifted[4] += 2.0 * 40.0 * 30.0; // as if the surface were on the +z side
    let c = C3d::from_bytes("plate.c3d", &plate_file(2, 40.0, &shifted, None)).unwrap();
    let cop = c.plate_wrench(0, &PlateOptions::default()).unwrap().cop[0];
    assert!((cop[1] - 0.450).abs() > 1e-3, "{cop:?}");
}

#[test]
fn type4_applies_the_calibration_matrix() {
    let target = type2_channels([10.0, 5.0, -500.0], -30.0, 60.0, 0.0);
    // Raw channels = target / 2 with a diagonal calibration of 2 (column-major 6 x 6).
    let raw: Vec<f32> = target.iter().map(|v| v / 2.0).collect();
    let mut cal = vec![0.0f32; 36];
    for i in 0..6 {
        cal[i + 6 * i] = 2.0;
    }
    // And one off-diagonal term: Fx also gets 0.1 * raw Fz; compensate in raw Fx.
    cal[6 * 2] = 0.1;
    let mut raw = raw;
    raw[0] -= 0.1 * raw[2] / 2.0;
    let c = C3d::from_bytes("t4.c3d", &plate_file(4, -40.0, &raw, Some(&cal))).unwrap();
    let w = c.plate_wrench(0, &PlateOptions::default()).unwrap();
    let cop = w.cop[0];
    // COP: centre + (-py, -px) = (940, 530) mm.
    assert!(
        (cop[0] - 0.940).abs() < 1e-6 && (cop[1] - 0.530).abs() < 1e-6,
        "{cop:?}"
    );
    assert!(
        (w.force[0][2] - 500.0).abs() < 1e-3 && (w.force[0][1] + 10.0).abs() < 1e-4,
        "{:?}",
        w.force[0]
    );
    // Without CAL_MATRIX a type-4 plate is an error naming the parameter.
    let e = C3d::from_bytes("t4.c3d", &plate_file(4, -40.0, &raw, None))
        .unwrap()
        .plate_wrench(0, &PlateOptions::default());
    assert!(e.unwrap_err().to_string().contains("CAL_MATRIX"));
}

#[test]
fn type3_kistler() {
    // Vertical load 800 N (reaction, -z) at plate point (px, py) = (20, -40) mm, no shear:
    // sensors at (±a, ±b) = (±100, ±150), numbered 1 (+a,+b), 2 (-a,+b), 3 (-a,-b), 4 (+a,-b).
    let (a, b, px, py, fz) = (100.0f32, 150.0f32, 20.0f32, -40.0f32, -800.0f32);
    let (u, v) = (px / a, py / b);
    let fz1 = fz * (1.0 + u) * (1.0 + v) / 4.0;
    let fz2 = fz * (1.0 - u) * (1.0 + v) / 4.0;
    let fz3 = fz * (1.0 - u) * (1.0 - v) / 4.0;
    let fz4 = fz * (1.0 + u) * (1.0 - v) / 4.0;
    let ch = [0.0, 0.0, 0.0, 0.0, fz1, fz2, fz3, fz4];
    let c = C3d::from_bytes("kistler.c3d", &plate_file(3, -40.0, &ch, None)).unwrap();
    let w = c.plate_wrench(0, &PlateOptions::default()).unwrap();
    // Kistler: Mx = b (fz1 + fz2 - fz3 - fz4) = py Fz, My = a (-fz1 + fz2 + fz3 - fz4) = -px Fz,
    // so ax = -My / Fz = px and ay = Mx / Fz = py; lab = centre + (-py, -px).
    let cop = w.cop[0];
    assert!(
        (cop[0] - 1.040).abs() < 1e-6 && (cop[1] - 0.480).abs() < 1e-6,
        "{cop:?}"
    );
    assert!((w.force[0][2] - 800.0).abs() < 1e-3);
}

#[test]
fn errors_name_the_place() {
    let mut bytes = small_file(Processor::Intel, true).bytes();
    let n = bytes.len();
    bytes.truncate(n - 4);
    let e = C3d::from_bytes("cut.c3d", &bytes).unwrap_err();
    let text = e.to_string();
    assert!(text.starts_with("cut.c3d: frame 1 (byte "), "{text}");
    assert!(text.contains("truncated"), "{text}");
    let mut bytes = small_file(Processor::Intel, true).bytes();
    bytes[512 + 3] = 99;
    let e = C3d::from_bytes("proc.c3d", &bytes).unwrap_err().to_string();
    assert!(
        e.contains("byte 515") && e.contains("processor type 99"),
        "{e}"
    );
    let e = C3d::from_bytes("short.c3d", &[0u8; 100])
        .unwrap_err()
        .to_string();
    assert!(e.contains("short.c3d") && e.contains("512"), "{e}");
    // ANALOG:USED set to 0 in the shared trial, whose header keeps its 420 analog samples per
    // frame: the frames' layout is contradicted, said at the parameter, not read as points.
    let used = shared()
        .parameters
        .iter()
        .find(|p| p.group == "ANALOG" && p.name == "USED")
        .expect("the trial's ANALOG:USED");
    let count = used.counts()[0] as i16;
    let mut bytes = shared_bytes().to_vec();
    let at = (used.byte..used.byte + 64)
        .find(|&i| i16::from_le_bytes([bytes[i], bytes[i + 1]]) == count)
        .expect("the count's bytes in its record");
    bytes[at..at + 2].copy_from_slice(&0i16.to_le_bytes());
    let e = C3d::from_bytes("used0.c3d", &bytes)
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("ANALOG:USED")
            && e.contains("no analog channels, but the header gives 420 analog samples per frame"),
        "{e}"
    );
    let e = C3d::read_file("/nonexistent/x.c3d")
        .unwrap_err()
        .to_string();
    assert!(e.starts_with("/nonexistent/x.c3d: file:"), "{e}");
}

// ---------------------------------------------------------------------------------------------
// Fuzzing: no input panics, each case within a bounded time.

fn exercise(bytes: &[u8]) {
    let start = Instant::now();
    if let Ok(c) = C3d::from_bytes("fuzz.c3d", bytes) {
        let _ = c.events();
        let _ = c.n_frames();
        let _ = c.plate_wrenches(&PlateOptions::default());
        let _ = c.plate_wrenches(&PlateOptions {
            window: FrameWindow::Own,
            ..Default::default()
        });
        for p in &c.parameters {
            let _ = (p.strings(), p.floats(), p.counts());
        }
    }
    assert!(
        start.elapsed() < Duration::from_secs(2),
        "case took {:?}",
        start.elapsed()
    );
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 64, failure_persistence: None, ..ProptestConfig::default() })]

    #[test]
    fn fuzz_arbitrary_bytes(mut bytes in proptest::collection::vec(any::<u8>(), 0..4096), proc in 84u8..87) {
        if bytes.len() > 520 {
            bytes[0] = 2;
            bytes[1] = 0x50;
            bytes[512 + 3] = proc;
        }
        exercise(&bytes);
    }

    #[test]
    fn fuzz_truncated_shared_file(cut in 0usize..1_640_064) {
        let b = shared_bytes();
        exercise(&b[..cut.min(b.len())]);
    }

    #[test]
    fn fuzz_bit_flips_in_header_and_parameters(flips in proptest::collection::vec((0usize..44_544, 0u8..8), 1..6)) {
        let mut b = shared_bytes().to_vec();
        for (at, bit) in flips {
            b[at] ^= 1 << bit;
        }
        exercise(&b);
    }

    #[test]
    fn fuzz_small_synthetic_file(flips in proptest::collection::vec((any::<prop::sample::Index>(), any::<u8>()), 1..8)) {
        let mut b = plate_file(2, 40.0, &type2_channels([1.0, 2.0, -300.0], 5.0, 5.0, 0.0), None);
        for (at, v) in flips {
            let i = at.index(b.len());
            b[i] = v;
        }
        exercise(&b);
    }
}
