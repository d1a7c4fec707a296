//! Forward mode as a check of reverse mode: dual numbers (a value and one tangent) through the
//! scalar-generic generated code give the derivative of a whole cycle's objective along one
//! Fourier coefficient; `Evaluator::pullback` gives all of them at once. Both are exact, so
//! they agree to rounding; central finite differences agree with both to their truncation.
//!
//! The objective is the effort of the default cycle on the default model, 100 samples:
//! `J = sum_i sum_d tau_d(i)^2`, the generalised forces being the first `DOFS` outputs.

use gaitgen::cycle::{Evaluator, Motion, MotionGradient, Seed, Track, default_cycle};
use gaitgen::table::output_count;
use generated_model::{DOFS, Generated, MIN_LOAD_FOR_COP, Phase, Scalar, inverse_dynamics};

const SAMPLES: usize = 100;
const ORDER: usize = 5;

/// A forward-mode dual number: a value and its derivative along one direction.
#[derive(Clone, Copy, Debug, PartialEq)]
struct Dual {
    v: f64,
    t: f64,
}

impl Dual {
    fn new(v: f64, t: f64) -> Dual {
        Dual { v, t }
    }
}

impl std::ops::Add for Dual {
    type Output = Dual;
    fn add(self, b: Dual) -> Dual {
        Dual::new(self.v + b.v, self.t + b.t)
    }
}

impl std::ops::Sub for Dual {
    type Output = Dual;
    fn sub(self, b: Dual) -> Dual {
        Dual::new(self.v - b.v, self.t - b.t)
    }
}

impl std::ops::Mul for Dual {
    type Output = Dual;
    fn mul(self, b: Dual) -> Dual {
        Dual::new(self.v * b.v, self.t * b.v + self.v * b.t)
    }
}

impl std::ops::Div for Dual {
    type Output = Dual;
    fn div(self, b: Dual) -> Dual {
        let v = self.v / b.v;
        Dual::new(v, (self.t - v * b.t) / b.v)
    }
}

impl std::ops::Neg for Dual {
    type Output = Dual;
    fn neg(self) -> Dual {
        Dual::new(-self.v, -self.t)
    }
}

impl Scalar for Dual {
    fn from_f64(x: f64) -> Dual {
        Dual::new(x, 0.0)
    }
    fn sin_cos(self) -> (Dual, Dual) {
        // The f64 kernel of the generated code, so the value part is the f64 evaluation.
        let (s, c) = <f64 as Scalar>::sin_cos(self.v);
        (Dual::new(s, c * self.t), Dual::new(c, -s * self.t))
    }
    fn div_if_loaded(num: Dual, den: Dual) -> Dual {
        // The branch is taken on the value, as the f64 code takes it.
        if den.v.abs() > MIN_LOAD_FOR_COP {
            num / den
        } else {
            Dual::new(0.0, 0.0)
        }
    }
}

/// A coefficient of a series: the constant, or harmonic `k`'s cosine or sine coefficient.
#[derive(Clone, Copy, Debug)]
enum Coef {
    A0,
    A(usize),
    B(usize),
}

/// Whose series: a DOF's track (by name) or a foot's ground angle (0 right, 1 left).
#[derive(Clone, Copy, Debug)]
enum Of {
    Dof(&'static str),
    Ground(usize),
}

/// The directions checked: DOFs on both sides (a left track of the symmetric cycle has a
/// shift of half a cycle, and its Y and Z DOFs a sign of -1), the midline, the arms, a DOF
/// whose series is zero, the constant and every harmonic as cosine and sine, and both ground
/// angles (which move the rollover DOF only while their foot stands).
const DIRECTIONS: [(Of, Coef); 22] = [
    (Of::Dof("right_hip_x"), Coef::A0),
    (Of::Dof("right_hip_x"), Coef::A(1)),
    (Of::Dof("right_hip_x"), Coef::B(2)),
    (Of::Dof("left_knee_x"), Coef::A(1)),
    (Of::Dof("left_knee_x"), Coef::B(3)),
    (Of::Dof("right_knee_x"), Coef::B(5)),
    (Of::Dof("right_ankle_x"), Coef::B(1)),
    (Of::Dof("left_ankle_z"), Coef::A(2)),
    (Of::Dof("left_hip_y"), Coef::B(1)),
    (Of::Dof("right_hip_z"), Coef::A(4)),
    (Of::Dof("lumbosacral_x"), Coef::A(2)),
    (Of::Dof("lumbosacral_y"), Coef::B(3)),
    (Of::Dof("neck_z"), Coef::B(1)),
    (Of::Dof("right_shoulder_x"), Coef::A(1)),
    (Of::Dof("left_elbow_x"), Coef::A0),
    (Of::Ground(0), Coef::A0),
    (Of::Ground(0), Coef::A(1)),
    (Of::Ground(0), Coef::B(2)),
    (Of::Ground(1), Coef::A0),
    (Of::Ground(1), Coef::B(1)),
    (Of::Ground(1), Coef::A(3)),
    (Of::Ground(1), Coef::B(5)),
];

fn dof(model: &gaitgen::Model, name: &str) -> usize {
    model
        .dof_id(name)
        .unwrap_or_else(|| panic!("`{name}` is not a DOF of the default model"))
}

fn track<'a>(model: &gaitgen::Model, motion: &'a Motion, of: Of) -> &'a Track {
    match of {
        Of::Dof(name) => motion.dofs[dof(model, name)]
            .as_ref()
            .expect("a DOF with its own track"),
        Of::Ground(side) => &motion.ground[side],
    }
}

/// A symmetric cycle gives a right DOF's series to the left DOF too (shifted, and signed),
/// but each track holds its own copy; as in `MotionGradient`, a direction moves one track's.
fn track_mut<'a>(model: &gaitgen::Model, motion: &'a mut Motion, of: Of) -> &'a mut Track {
    match of {
        Of::Dof(name) => motion.dofs[dof(model, name)]
            .as_mut()
            .expect("a DOF with its own track"),
        Of::Ground(side) => &mut motion.ground[side],
    }
}

fn coefficient(track: &mut Track, c: Coef) -> &mut f64 {
    let s = &mut track.series;
    match c {
        Coef::A0 => &mut s.a0,
        Coef::A(k) => &mut s.a[k - 1],
        Coef::B(k) => &mut s.b[k - 1],
    }
}

fn gradient(model: &gaitgen::Model, grad: &MotionGradient, of: Of, c: Coef) -> f64 {
    let g = match of {
        Of::Dof(name) => grad.dofs[dof(model, name)].as_ref().expect("a gradient"),
        Of::Ground(side) => &grad.ground[side],
    };
    match c {
        Coef::A0 => g.a0,
        Coef::A(k) => g.a[k - 1],
        Coef::B(k) => g.b[k - 1],
    }
}

/// The derivative of `track`'s `(q, qd, qdd)` at time `t` with respect to coefficient `c`:
/// `q(t) = sign * (a0 + sum_k a_k cos(k w u) + b_k sin(k w u))`, `u = t + shift * period`.
fn track_tangent(track: &Track, c: Coef, t: f64) -> [f64; 3] {
    let period = track.series.period;
    let u = t + track.shift * period;
    let s = track.sign;
    let basis = |k: usize, sine: bool| {
        let kw = k as f64 * std::f64::consts::TAU / period;
        let (sn, cs) = (kw * u).sin_cos();
        if sine {
            [sn, kw * cs, -kw * kw * sn]
        } else {
            [cs, -kw * sn, -kw * kw * cs]
        }
    };
    let b = match c {
        Coef::A0 => [1.0, 0.0, 0.0],
        Coef::A(k) => basis(k, false),
        Coef::B(k) => basis(k, true),
    };
    b.map(|x| s * x)
}

/// `J` of a motion through the generated code (the evaluator's own run).
fn objective(ev: &mut Evaluator, model: &mut Generated, motion: &Motion) -> f64 {
    ev.run(motion, model);
    (0..SAMPLES)
        .map(|i| {
            ev.sample_loads(i)[..DOFS]
                .iter()
                .map(|x| x * x)
                .sum::<f64>()
        })
        .sum()
}

/// `dJ/dc` by forward mode, from the evaluator's last run of `motion`; also the largest
/// relative difference between the dual numbers' values and the evaluator's generalised
/// forces.
fn forward(ev: &Evaluator, model: &gaitgen::Model, motion: &Motion, of: Of, c: Coef) -> (f64, f64) {
    let perturbed = track(model, motion, of);
    let (mut dj, mut value_error) = (0.0, 0.0f64);
    for i in 0..SAMPLES {
        let (q, qd, qdd) = ev.state(i);
        let mut x = [[Dual::new(0.0, 0.0); DOFS]; 3];
        for d in 0..DOFS {
            x[0][d] = Dual::new(q[d], 0.0);
            x[1][d] = Dual::new(qd[d], 0.0);
            x[2][d] = Dual::new(qdd[d], 0.0);
        }
        // The one DOF the coefficient moves at this sample, if any: the rollover DOF takes
        // the stance foot's ground angle.
        let moves = match of {
            Of::Dof(name) => Some(dof(model, name)),
            Of::Ground(side) => {
                let stance = usize::from(!ev.part[i].right_stance());
                (stance == side).then_some(motion.rollover)
            }
        };
        if let Some(d) = moves {
            let t = track_tangent(perturbed, c, ev.time[i]);
            for k in 0..3 {
                x[k][d].t = t[k];
            }
        }
        let out = inverse_dynamics(
            Phase::ALL[ev.phase[i]],
            &x[0],
            &x[1],
            &x[2],
            Dual::new(ev.sta[i], 0.0),
        );
        for (tau, f64_tau) in out.tau.iter().zip(&ev.sample_loads(i)[..DOFS]) {
            dj += 2.0 * tau.v * tau.t;
            let scale = f64_tau.abs().max(1.0);
            value_error = value_error.max((tau.v - f64_tau).abs() / scale);
        }
    }
    (dj, value_error)
}

fn relative(a: f64, b: f64) -> f64 {
    (a - b).abs() / a.abs().max(b.abs()).max(1.0)
}

#[test]
fn forward_mode_reverse_mode_and_differences_agree_on_the_effort_gradient() {
    let model = generated_model::model().unwrap_or_else(|e| panic!("{e}"));
    let (_, motion) = default_cycle(&model).unwrap_or_else(|e| panic!("{e}"));
    let mut generated = Generated::new().unwrap_or_else(|e| panic!("{e}"));
    let mut ev = Evaluator::new(&model, SAMPLES, ORDER).with_residuals(false);
    let outputs = output_count(&model);
    assert_eq!(outputs, generated_model::OUTPUT_VALUES);

    // Reverse mode: one pullback of the seed 2 tau.
    let j = objective(&mut ev, &mut generated, &motion);
    let mut seed = Seed::new(&model, SAMPLES);
    for i in 0..SAMPLES {
        for (d, tau) in ev.sample_loads(i)[..DOFS].iter().enumerate() {
            seed.loads[i * outputs + d] = 2.0 * tau;
        }
    }
    let mut grad = MotionGradient::zeros(&motion);
    ev.pullback(&motion, &mut generated, &seed, &mut grad);

    // Each ground angle moves the rollover DOF in some samples and not in others.
    let right = (0..SAMPLES).filter(|&i| ev.part[i].right_stance()).count();
    assert!(0 < right && right < SAMPLES, "{right} right-stance samples");

    // Differences run elsewhere: `ev` keeps the unperturbed run forward mode reads.
    let mut moved_ev = ev.clone();
    let (mut worst_fr, mut worst_fd, mut worst_value) = (0.0f64, 0.0f64, 0.0f64);
    eprintln!("J = {j:.6e}");
    eprintln!(
        "{:<28} {:>16} {:>10} {:>10}",
        "coefficient", "dJ/dc (forward)", "fwd/rev", "fd/rev"
    );
    for (of, c) in DIRECTIONS {
        let (fwd, value_error) = forward(&ev, &model, &motion, of, c);
        let rev = gradient(&model, &grad, of, c);
        let h = 1e-6;
        // The generalised forces of the moved cycle.
        let mut at = |step: f64| {
            let mut moved = motion.clone();
            *coefficient(track_mut(&model, &mut moved, of), c) += step;
            moved_ev.run(&moved, &mut generated);
            (0..SAMPLES)
                .flat_map(|i| moved_ev.sample_loads(i)[..DOFS].to_vec())
                .collect::<Vec<f64>>()
        };
        let (plus, minus) = (at(h), at(-h));
        // J(+h) - J(-h) summed as sum (tau+ - tau-)(tau+ + tau-): the same difference
        // without the cancellation of two sums of 2500 squares (which costs the small
        // gradients a few times the accuracy).
        let fd = plus
            .iter()
            .zip(&minus)
            .map(|(p, m)| (p - m) * (p + m))
            .sum::<f64>()
            / (2.0 * h);
        let (e_fr, e_fd, e_ffd) = (relative(fwd, rev), relative(fd, rev), relative(fd, fwd));
        let name = format!("{of:?} {c:?}");
        eprintln!("{name:<28} {fwd:>16.9e} {e_fr:>10.1e} {e_fd:>10.1e}");
        assert!(e_fr < 1e-9, "{name}: forward {fwd:e}, reverse {rev:e}");
        assert!(e_fd < 1e-6, "{name}: differences {fd:e}, reverse {rev:e}");
        assert!(e_ffd < 1e-6, "{name}: differences {fd:e}, forward {fwd:e}");
        assert!(
            value_error < 1e-12,
            "{name}: dual values off by {value_error:e}"
        );
        worst_fr = worst_fr.max(e_fr);
        worst_fd = worst_fd.max(e_fd).max(e_ffd);
        worst_value = worst_value.max(value_error);
    }
    eprintln!(
        "{} coefficients: worst relative error forward/reverse {worst_fr:.1e}, \
         differences/exact {worst_fd:.1e}; dual values vs the evaluator's {worst_value:.1e}",
        DIRECTIONS.len()
    );
}
