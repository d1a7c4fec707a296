// gait_model! with an inline skeleton and a key the syntax does not have: the error is under the offending token.
mod model {
    gaitgen_macros::gait_model! {
            name: double_pendulum,
            gravity: [0.0, 0.0, -9.81],

            segment upper {
                mass: 3.0,
                colour: 1,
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

fn main() {}
