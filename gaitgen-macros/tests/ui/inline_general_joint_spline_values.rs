// gait_model! with an inline general joint whose spline has fewer values than knots: the
// validation's error is under the values, with the TOML form's message.
mod model {
    gaitgen_macros::gait_model! {
            name: general_knee,

            segment upper {
                mass: 3.0,
                com: [0.0, 0.05, 0.3],
                inertia: [0.09, 0.08, 0.01],
            }
            segment lower: upper {
                mass: 1.5,
                com: [0.0, -0.02, -0.25],
                inertia: [0.03, 0.027, 0.004],
                joint knee {
                    dofs: [knee_angle],
                    step {
                        translate: [1.0, 0.0, 0.0],
                        dof: knee_angle,
                        spline: { x: [-1.0, 0.0, 1.0], y: [0.0, 0.01] },
                    },
                    step { rotate: [1.0, 0.0, 0.0], dof: knee_angle },
                },
            }
            rollover ankle {
                lower: rocker { radius: 0.0, centre: [0.0, 0.03, -0.5] },
            }
            phase standing: single_stance on lower, support [lower];
    }
}

fn main() {}
