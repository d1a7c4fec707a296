//! `gait_model! { ... }` with the skeleton written inline: the same model as a spec file gives the
//! same code's numbers as the build script's generation of that file (letter-axis joints, a
//! floating base, and general joints: frames, steps, functions).

#[allow(dead_code)]
mod inline {
    gaitgen_macros::gait_model! {
        name: double_pendulum,
        gravity: [0.0, 0.0, -9.81],

        segment upper {
            mass: 3.0,
            com: [0.0, 0.05, 0.3],
            inertia: [0.09, 0.08, 0.01],
        }
        segment lower: upper {
            mass: 1.5,
            com: [0.0, -0.02, -0.25],
            inertia: [0.03, 0.027, 0.004],
            joint knee: X at [0.0, 0.04, -0.1] (knee_x),
        }
        rollover ankle {
            lower: rocker { radius: 0.0, centre: [0.0, 0.03, -0.5] },
        }
        phase standing: single_stance on lower, support [lower];
    }
}

#[allow(dead_code)]
mod from_file {
    include!(concat!(env!("OUT_DIR"), "/double_pendulum.rs"));
}

/// `tests/models/floating_leg.toml` inline: a floating base with a rotation sequence that is
/// not X-Y-Z, and a floating phase whose loads are listed in the reverse of the foot order.
#[allow(dead_code)]
mod floating_inline {
    gaitgen_macros::gait_model! {
        name: floating_leg,
        gravity: [0.2, -0.3, -9.79],
        floating_base ground_pelvis {
            translations: [pelvis_tx, pelvis_ty, pelvis_tz],
            axes: ZXY,
            rotations: [pelvis_rotation, pelvis_tilt, pelvis_list],
        }
        segment pelvis {
            mass: 11.0,
            com: [0.0, 0.01, 0.04],
            inertia: [[0.1, 0.003, -0.002], [0.003, 0.09, 0.001], [-0.002, 0.001, 0.11]],
        }
        segment r_thigh: pelvis {
            mass: 8.0,
            com: [0.005, 0.01, -0.19],
            inertia: [0.12, 0.11, 0.025],
            joint r_hip: ZXY at [0.09, -0.01, -0.07] (r_hip_z, r_hip_x, r_hip_y),
        }
        segment r_shank: r_thigh {
            mass: 3.4,
            com: [0.0, -0.01, -0.2],
            inertia: [0.05, 0.048, 0.005],
            joint r_knee: X at [0.0, 0.0, -0.42] (r_knee_x),
        }
        segment l_thigh: pelvis {
            mass: 8.0,
            com: [-0.005, 0.01, -0.19],
            inertia: [0.12, 0.11, 0.025],
            joint l_hip: XY at [-0.09, -0.01, -0.07] (l_hip_x, l_hip_y),
        }
        segment l_shank: l_thigh {
            mass: 3.4,
            com: [0.0, -0.01, -0.2],
            inertia: [0.05, 0.048, 0.005],
            joint l_knee: X at [0.0, 0.0, -0.42] (l_knee_x),
        }
        rollover rollover {
            r_shank: rocker { radius: 0.25, centre: [0.0, 0.05, -0.2] },
            l_shank: rocker { radius: 0.25, centre: [0.0, 0.05, -0.2] },
        }
        phase right_single_stance: single_stance on r_shank, support [r_shank];
        phase double_stance: double_stance on r_shank, support [r_shank, l_shank], heel_strike l_shank;
        phase floating: floating, loads [r_shank, l_shank];
        phase left_single_stance: single_stance on l_shank, support [l_shank];
    }
}

#[allow(dead_code)]
mod floating_from_file {
    include!(concat!(env!("OUT_DIR"), "/floating_leg.rs"));
}

#[test]
fn the_inline_model_is_the_spec_file_model() {
    assert_eq!(inline::DOF_NAMES, from_file::DOF_NAMES);
    let mut x = 0.3f64;
    for _ in 0..200 {
        let mut next = || {
            x = (x * 3.7 + 0.11).fract();
            (x - 0.5) * 8.0
        };
        let (q, qd, qdd) = ([next(), next()], [next(), next()], [next(), next()]);
        let a = inline::standing(&q, &qd, &qdd).values();
        let b = from_file::standing(&q, &qd, &qdd).values();
        assert_eq!(a, b);
    }
}

#[test]
fn the_inline_floating_model_is_the_spec_file_model() {
    use floating_from_file as b;
    use floating_inline as a;
    assert_eq!(a::DOF_NAMES, b::DOF_NAMES);
    assert_eq!(a::PHASE_NAMES, b::PHASE_NAMES);
    assert_eq!(a::FLOATING_LOADS, b::FLOATING_LOADS);
    let mut x = 0.3f64;
    let mut next = || {
        x = (x * 3.7 + 0.11).fract();
        x - 0.5
    };
    for _ in 0..100 {
        let q: [f64; a::DOFS] = std::array::from_fn(|_| next());
        let qd: [f64; a::DOFS] = std::array::from_fn(|_| 4.0 * next());
        let qdd: [f64; a::DOFS] = std::array::from_fn(|_| 20.0 * next());
        let loads: [[f64; 9]; 2] = std::array::from_fn(|_| std::array::from_fn(|_| 300.0 * next()));
        let (fa, fb) = (
            a::floating(&q, &qd, &qdd, &loads).values(),
            b::floating(&q, &qd, &qdd, &loads).values(),
        );
        assert_eq!(fa, fb);
        assert!(
            fa.iter().any(|v| v.abs() > 1.0),
            "a comparison of something"
        );
        let sta = next() + 0.5;
        for (pa, pb) in a::Phase::ALL.into_iter().zip(b::Phase::ALL) {
            if pa.name() == "floating" {
                continue;
            }
            assert_eq!(
                a::inverse_dynamics(pa, &q, &qd, &qdd, sta).values(),
                b::inverse_dynamics(pb, &q, &qd, &qdd, sta).values(),
                "{}",
                pa.name()
            );
        }
    }
}

/// A phase's `generate` list in the inline form: the double pendulum with a phase that
/// generates only its frames and one that generates nothing optional. The dispatchers of the
/// functions some phase leaves out return `Option` (and `None` for that phase); the functions
/// left out do not exist (a call would not compile).
#[allow(dead_code)]
mod restricted {
    gaitgen_macros::gait_model! {
        name: restricted_pendulum,
        gravity: [0.0, 0.0, -9.81],

        segment upper {
            mass: 3.0,
            com: [0.0, 0.05, 0.3],
            inertia: [0.09, 0.08, 0.01],
        }
        segment lower: upper {
            mass: 1.5,
            com: [0.0, -0.02, -0.25],
            inertia: [0.03, 0.027, 0.004],
            joint knee: X at [0.0, 0.04, -0.1] (knee_x),
        }
        rollover ankle {
            lower: rocker { radius: 0.0, centre: [0.0, 0.03, -0.5] },
        }
        phase standing: single_stance on lower, support [lower], generate [frames];
        phase bare: single_stance on lower, support [lower], generate [];
        phase full: single_stance on lower, support [lower];
    }
}

#[test]
fn a_generate_list_leaves_functions_out_and_the_dispatchers_say_so() {
    use restricted::*;
    let (q, qd, qdd) = ([0.2, -0.4], [0.3, 1.1], [-2.0, 0.7]);
    let bar = [1.0; OUTPUT_VALUES];
    let frame_bar = [1.0; FRAME_VALUES];
    // The phase functions are all there, and agree with the full model's.
    let full = from_file::standing(&q, &qd, &qdd).values();
    assert_eq!(standing(&q, &qd, &qdd).values(), full);
    assert_eq!(bare(&q, &qd, &qdd).values(), full);
    // Frames: in `standing` and `full`, not in `bare`.
    let f: Option<Frames<f64>> = frames(Phase::Standing, &q, &qd);
    assert_eq!(f, Some(standing_frames(&q, &qd)));
    let g = from_file::standing_frames(&q, &qd);
    let same = Frames {
        root: frame_of(g.root),
        feet: g.feet.map(frame_of),
    };
    assert_eq!(f, Some(same));
    assert_eq!(frames(Phase::Bare, &q, &qd), None);
    assert!(frames(Phase::Full, &q, &qd).is_some());
    // The products: only in `full`.
    assert_eq!(
        inverse_dynamics_vjp(Phase::Standing, &q, &qd, &qdd, 0.0, &bar),
        None
    );
    assert_eq!(
        inverse_dynamics_vjp(Phase::Bare, &q, &qd, &qdd, 0.0, &bar),
        None
    );
    assert_eq!(
        inverse_dynamics_vjp(Phase::Full, &q, &qd, &qdd, 0.0, &bar),
        Some(full_vjp(&q, &qd, &qdd, &bar))
    );
    assert_eq!(frames_vjp(Phase::Standing, &q, &qd, &frame_bar), None);
    assert_eq!(
        frames_vjp(Phase::Full, &q, &qd, &frame_bar),
        Some(full_frames_vjp(&q, &qd, &frame_bar))
    );
}

/// A frame of the file model as one of the restricted model (the same fields).
fn frame_of(f: from_file::Frame<f64>) -> restricted::Frame<f64> {
    restricted::Frame {
        position: f.position,
        rotation: f.rotation,
        velocity: f.velocity,
        angular_velocity: f.angular_velocity,
    }
}

/// `tests/models/general_legs.toml` inline: general joints with frames, spline translations
/// (one scaled), oblique axes, a translational DOF and a constant rotation, crossed in both
/// directions by the stance phases.
#[allow(dead_code)]
mod general_inline {
    gaitgen_macros::gait_model! {
        name: general_legs,
        gravity: [0.0, -9.80665, 0.0],
        segment link1 {
            mass: 3.2,
            com: [0.021, -0.18, 0.012],
            inertia: [[0.051, 0.0021, -0.0013], [0.0021, 0.012, 0.0017], [-0.0013, 0.0017, 0.047]],
        }
        segment link2: link1 {
            mass: 2.1,
            com: [-0.011, -0.16, 0.008],
            inertia: [[0.031, -0.0011, 0.0007], [-0.0011, 0.006, 0.0009], [0.0007, 0.0009, 0.029]],
            joint knee {
                dofs: [knee_angle],
                frame: { origin: [0.0, -0.02, 0.005], orientation: [0.0, 0.0, 0.05] },
                child_frame: { origin: [0.0, 0.0, 0.0], orientation: [0.03, -0.02, 0.0] },
                step {
                    translate: [1.0, 0.0, 0.0],
                    dof: knee_angle,
                    spline: {
                        x: [-3.0, -2.0944, -1.74533, -1.39626, -1.0472, -0.698132, -0.349066, -0.174533, 0.197344, 3.0],
                        y: [-0.0032, -0.0032, 0.00179, 0.00411, 0.0041, 0.00212, -0.001, -0.0031, -0.005227, -0.005227],
                    },
                },
                step {
                    translate: [0.0, 1.0, 0.0],
                    dof: knee_angle,
                    spline: {
                        x: [-3.0, -2.0944, -1.22173, -0.523599, -0.349066, -0.174533, 0.159149, 3.0],
                        y: [-0.4226, -0.4226, -0.4082, -0.399, -0.3976, -0.3966, -0.395264, -0.395264],
                    },
                    scale: 1.05,
                },
                step { rotate: [0.0, 0.0, 1.0], dof: knee_angle },
            },
        }
        segment link3: link2 {
            mass: 0.9,
            com: [0.06, -0.02, -0.015],
            inertia: [[0.0021, 0.0004, -0.0003], [0.0004, 0.0052, 0.0006], [-0.0003, 0.0006, 0.0047]],
            joint ankle {
                dofs: [ankle_angle, ankle_slide],
                frame: { origin: [0.0, -0.41, 0.0], orientation: [0.05, 0.0, -0.03] },
                child_frame: { origin: [-0.05, 0.03, 0.0], orientation: [0.0, 0.09999999999999999, 0.0] },
                step {
                    translate: [1.0, 0.0, 0.0],
                    dof: ankle_angle,
                    spline: {
                        x: [-3.0, -0.8, -0.4, 0.0, 0.3, 0.7, 3.0],
                        y: [0.001, 0.001, -0.002, 0.0, 0.004, 0.002, 0.002],
                    },
                },
                step { translate: [0.2, 1.0, 0.1], dof: ankle_slide },
                step { rotate: [-0.10501355, -0.17402245, 0.97912632], dof: ankle_angle },
                step { rotate: [1.0, 0.0, 0.0], value: 0.15 },
            },
        }
        segment link2b: link1 {
            mass: 2.1,
            com: [-0.011, -0.16, 0.008],
            inertia: [[0.031, -0.0011, 0.0007], [-0.0011, 0.006, 0.0009], [0.0007, 0.0009, 0.029]],
            joint knee_b {
                dofs: [knee_angle_b],
                frame: { origin: [0.15, -0.02, 0.005], orientation: [0.0, 0.0, 0.05] },
                child_frame: { origin: [0.0, 0.0, 0.0], orientation: [0.03, -0.02, 0.0] },
                step {
                    translate: [1.0, 0.0, 0.0],
                    dof: knee_angle_b,
                    spline: {
                        x: [-3.0, -2.0944, -1.74533, -1.39626, -1.0472, -0.698132, -0.349066, -0.174533, 0.197344, 3.0],
                        y: [-0.0032, -0.0032, 0.00179, 0.00411, 0.0041, 0.00212, -0.001, -0.0031, -0.005227, -0.005227],
                    },
                },
                step {
                    translate: [0.0, 1.0, 0.0],
                    dof: knee_angle_b,
                    spline: {
                        x: [-3.0, -2.0944, -1.22173, -0.523599, -0.349066, -0.174533, 0.159149, 3.0],
                        y: [-0.4226, -0.4226, -0.4082, -0.399, -0.3976, -0.3966, -0.395264, -0.395264],
                    },
                    scale: 1.05,
                },
                step { rotate: [0.0, 0.0, 1.0], dof: knee_angle_b },
            },
        }
        segment link3b: link2b {
            mass: 0.9,
            com: [0.06, -0.02, -0.015],
            inertia: [[0.0021, 0.0004, -0.0003], [0.0004, 0.0052, 0.0006], [-0.0003, 0.0006, 0.0047]],
            joint ankle_b {
                dofs: [ankle_angle_b, ankle_slide_b],
                frame: { origin: [0.0, -0.41, 0.0], orientation: [0.05, 0.0, -0.03] },
                child_frame: { origin: [-0.05, 0.03, 0.0], orientation: [0.0, 0.09999999999999999, 0.0] },
                step {
                    translate: [1.0, 0.0, 0.0],
                    dof: ankle_angle_b,
                    spline: {
                        x: [-3.0, -0.8, -0.4, 0.0, 0.3, 0.7, 3.0],
                        y: [0.001, 0.001, -0.002, 0.0, 0.004, 0.002, 0.002],
                    },
                },
                step { translate: [0.2, 1.0, 0.1], dof: ankle_slide_b },
                step { rotate: [-0.10501355, -0.17402245, 0.97912632], dof: ankle_angle_b },
                step { rotate: [1.0, 0.0, 0.0], value: 0.15 },
            },
        }
        rollover rollover {
            link3: rocker { radius: 0.05, centre: [0.02, -0.03, 0.01] },
            link3b: polynomial { x: [0.01, 0.02], y: [-0.01, -0.05, 0.01], z: [0.04, 0.0, 0.02] },
        }
        phase a_double_stance: double_stance on link3, support [link3, link3b], heel_strike link3;
        phase a_single_stance: single_stance on link3, support [link3];
        phase b_single_stance: single_stance on link3b, support [link3b];
    }
}

#[allow(dead_code)]
mod general_from_file {
    include!(concat!(env!("OUT_DIR"), "/general_legs.rs"));
}

/// `tests/opensim/specs/chain_custom.toml` (what `gaitgen import` writes) inline: the root's
/// general joint to the ground, with a constant translation, a polynomial and a linear
/// function, roots the floating phase.
#[allow(dead_code)]
mod custom_inline {
    gaitgen_macros::gait_model! {
        name: chain_custom,
        gravity: [0.0, -9.80665, 0.0],
        segment link1 {
            mass: 3.2,
            com: [0.021, -0.18, 0.012],
            inertia: [[0.051, 0.0021, -0.0013], [0.0021, 0.012, 0.0017], [-0.0013, 0.0017, 0.047]],
            joint hip {
                dofs: [hip_flex, hip_add, hip_rot],
                frame: { origin: [0.1, 1.0, -0.05], orientation: [0.2, -0.09999999999999999, 0.3] },
                child_frame: { origin: [0.02, 0.3, 0.01], orientation: [-0.1, 0.049999999999999996, 0.2] },
                step { translate: [1.0, 0.0, 0.0], value: 0.01 },
                step { translate: [0.0, 1.0, 0.0], dof: hip_flex, polynomial: [0.02, -0.01, 0.003] },
                step { rotate: [0.3, 0.2, 1.0], dof: hip_flex },
                step { rotate: [1.0, 0.1, -0.2], dof: hip_add, linear: [0.8, 0.1] },
                step { rotate: [0.1, 1.0, 0.2], dof: hip_rot },
            },
        }
        segment link2: link1 {
            mass: 2.1,
            com: [-0.011, -0.16, 0.008],
            inertia: [[0.031, -0.0011, 0.0007], [-0.0011, 0.006, 0.0009], [0.0007, 0.0009, 0.029]],
            joint knee {
                dofs: [knee_angle],
                frame: { origin: [0.0, -0.02, 0.005], orientation: [0.0, 0.0, 0.05] },
                child_frame: { origin: [0.0, 0.0, 0.0], orientation: [0.03, -0.02, 0.0] },
                step {
                    translate: [1.0, 0.0, 0.0],
                    dof: knee_angle,
                    spline: {
                        x: [-2.0944, -1.74533, -1.39626, -1.0472, -0.698132, -0.349066, -0.174533, 0.197344],
                        y: [-0.0032, 0.00179, 0.00411, 0.0041, 0.00212, -0.001, -0.0031, -0.005227],
                    },
                },
                step {
                    translate: [0.0, 1.0, 0.0],
                    dof: knee_angle,
                    spline: {
                        x: [-2.0944, -1.22173, -0.523599, -0.349066, -0.174533, 0.159149],
                        y: [-0.4226, -0.4082, -0.399, -0.3976, -0.3966, -0.395264],
                    },
                    scale: 1.05,
                },
                step { rotate: [0.0, 0.0, 1.0], dof: knee_angle },
            },
        }
        segment link3: link2 {
            mass: 0.9,
            com: [0.06, -0.02, -0.015],
            inertia: [[0.0021, 0.0004, -0.0003], [0.0004, 0.0052, 0.0006], [-0.0003, 0.0006, 0.0047]],
            joint ankle {
                dofs: [ankle_angle, ankle_slide],
                frame: { origin: [0.0, -0.41, 0.0], orientation: [0.05, 0.0, -0.03] },
                child_frame: { origin: [-0.05, 0.03, 0.0], orientation: [0.0, 0.09999999999999999, 0.0] },
                step {
                    translate: [1.0, 0.0, 0.0],
                    dof: ankle_angle,
                    spline: {
                        x: [-0.8, -0.4, 0.0, 0.3, 0.7],
                        y: [0.001, -0.002, 0.0, 0.004, 0.002],
                    },
                },
                step { translate: [0.2, 1.0, 0.1], dof: ankle_slide },
                step { rotate: [-0.10501355, -0.17402245, 0.97912632], dof: ankle_angle },
                step { rotate: [1.0, 0.0, 0.0], value: 0.15 },
            },
        }
        rollover rollover {
            link3: rocker { radius: 0.0, centre: [0.0, 0.0, 0.0] },
        }
        phase floating: floating, loads [];
    }
}

#[allow(dead_code)]
mod custom_from_file {
    include!(concat!(env!("OUT_DIR"), "/opensim_chain_custom.rs"));
}

#[test]
fn the_inline_general_joint_model_is_the_spec_file_model() {
    use general_from_file as b;
    use general_inline as a;
    assert_eq!(a::DOF_NAMES, b::DOF_NAMES);
    assert_eq!(a::PHASE_NAMES, b::PHASE_NAMES);
    let mut x = 0.7f64;
    let mut next = || {
        x = (x * 3.7 + 0.13).fract();
        x - 0.5
    };
    let mut compared = 0;
    for _ in 0..100 {
        // Angles within the splines' knots (-3 to 3 rad), as the file's comment asks.
        let q: [f64; a::DOFS] = std::array::from_fn(|_| 4.0 * next());
        let qd: [f64; a::DOFS] = std::array::from_fn(|_| 4.0 * next());
        let qdd: [f64; a::DOFS] = std::array::from_fn(|_| 20.0 * next());
        let sta = next() + 0.5;
        for (pa, pb) in a::Phase::ALL.into_iter().zip(b::Phase::ALL) {
            assert_eq!(pa.name(), pb.name());
            let (va, vb) = (
                a::inverse_dynamics(pa, &q, &qd, &qdd, sta).values(),
                b::inverse_dynamics(pb, &q, &qd, &qdd, sta).values(),
            );
            assert_eq!(va, vb, "{}", pa.name());
            assert!(va.iter().all(|v| v.is_finite()));
            compared += usize::from(va.iter().any(|v| v.abs() > 1.0));
        }
    }
    assert!(compared > 100, "a comparison of something: {compared}");
}

#[test]
fn the_inline_root_general_joint_model_is_the_spec_file_model() {
    use custom_from_file as b;
    use custom_inline as a;
    assert_eq!(a::DOF_NAMES, b::DOF_NAMES);
    assert_eq!(a::PHASE_NAMES, b::PHASE_NAMES);
    let mut x = 0.4f64;
    let mut next = || {
        x = (x * 3.7 + 0.17).fract();
        x - 0.5
    };
    for _ in 0..100 {
        let q: [f64; a::DOFS] = std::array::from_fn(|_| 3.0 * next());
        let qd: [f64; a::DOFS] = std::array::from_fn(|_| 4.0 * next());
        let qdd: [f64; a::DOFS] = std::array::from_fn(|_| 20.0 * next());
        let (fa, fb) = (
            a::floating(&q, &qd, &qdd, &[]).values(),
            b::floating(&q, &qd, &qdd, &[]).values(),
        );
        assert_eq!(fa, fb);
        assert!(
            fa.iter().any(|v| v.abs() > 1.0),
            "a comparison of something"
        );
    }
}
