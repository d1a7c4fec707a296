//! Tests of `gaitgen_lab::signal`: the SciPy fixture, the filter's response, derivatives
//! against closed forms, resampling, gait events, normalisation, errors, and a property
//! test that nothing panics.

use std::f64::consts::PI;

use gaitgen_lab::signal::{
    Accuracy, Butterworth, Contact, ContactOptions, CubicSpline, CutoffConvention, Derivative,
    GaitCycle, GaitEvent, MAX_OUTPUT_LEN, Side, SignalError, acceleration, contact_events, cycles,
    cycles_of_side, derivative, derivative_into, detect_contacts, downsample_mean, interpolate,
    low_pass_filtfilt, mean_sd, normalize_cycle, normalize_cycles, resample, velocity,
};
use proptest::prelude::*;

/// The fixture's values, read with serde_json.
trait Fixture {
    fn field(&self, key: &str) -> &serde_json::Value;
    fn num(&self) -> f64;
    fn nums(&self) -> Vec<f64>;
}

impl Fixture for serde_json::Value {
    fn field(&self, key: &str) -> &serde_json::Value {
        self.get(key)
            .unwrap_or_else(|| panic!("the fixture has no `{key}`"))
    }
    fn num(&self) -> f64 {
        self.as_f64().expect("a number")
    }
    fn nums(&self) -> Vec<f64> {
        self.as_array()
            .expect("an array")
            .iter()
            .map(Fixture::num)
            .collect()
    }
}

fn max_abs(x: &[f64]) -> f64 {
    x.iter().fold(0.0, |m, v| m.max(v.abs()))
}

/// Least-squares fit of `a sin(ωt) + b cos(ωt)` to `y` over samples `range`: (amplitude,
/// phase) with `y ≈ A sin(ωt + φ)`.
fn fit_sine(y: &[f64], rate: f64, freq: f64, range: std::ops::Range<usize>) -> (f64, f64) {
    let (mut ss, mut sc, mut cc, mut ys, mut yc) = (0.0, 0.0, 0.0, 0.0, 0.0);
    for i in range {
        let t = i as f64 / rate;
        let (s, c) = (2.0 * PI * freq * t).sin_cos();
        ss += s * s;
        sc += s * c;
        cc += c * c;
        ys += y[i] * s;
        yc += y[i] * c;
    }
    let det = ss * cc - sc * sc;
    let a = (ys * cc - yc * sc) / det;
    let b = (yc * ss - ys * sc) / det;
    (a.hypot(b), b.atan2(a))
}

fn sine(freq: f64, rate: f64, n: usize) -> Vec<f64> {
    (0..n)
        .map(|i| (2.0 * PI * freq * i as f64 / rate).sin())
        .collect()
}

/// Deterministic standard normal samples (xorshift + Box–Muller).
struct Noise(u64);

impl Noise {
    fn uniform(&mut self) -> f64 {
        self.0 ^= self.0 << 13;
        self.0 ^= self.0 >> 7;
        self.0 ^= self.0 << 17;
        ((self.0 >> 11) as f64 + 0.5) / (1u64 << 53) as f64
    }
    fn normal(&mut self) -> f64 {
        let (u1, u2) = (self.uniform(), self.uniform());
        (-2.0 * u1.ln()).sqrt() * (2.0 * PI * u2).cos()
    }
}

// ---------------------------------------------------------------------------------------
// Filter.

#[test]
fn matches_scipy_fixture() {
    let text = include_str!("fixtures/butterworth_scipy.json");
    let root: serde_json::Value = serde_json::from_str(text).expect("the fixture is JSON");
    let cases = root.field("cases").as_array().expect("cases");
    assert_eq!(cases.len(), 4);
    for case in cases {
        let name = case.field("name").as_str().expect("a name");
        let rate = case.field("rate_hz").num();
        let cutoff = case.field("cutoff_hz").num();
        let pad = case.field("padlen").num() as usize;
        let f = Butterworth::low_pass(cutoff, rate)
            .unwrap()
            .with_pad_len(pad);
        for (got, want, what) in [
            (f.b().to_vec(), case.field("b").nums(), "b"),
            (f.a().to_vec(), case.field("a").nums(), "a"),
            (f.zi().to_vec(), case.field("zi").nums(), "zi"),
        ] {
            let scale = max_abs(&want);
            for (g, w) in got.iter().zip(&want) {
                assert!(
                    (g - w).abs() <= 1e-12 * scale,
                    "{name}: {what} {g} vs SciPy {w}"
                );
            }
        }
        let x = case.field("x").nums();
        let want = case.field("y").nums();
        let scale = max_abs(&want);
        let y = f.filtfilt(&x).unwrap();
        assert_eq!(y.len(), want.len());
        for (i, (g, w)) in y.iter().zip(&want).enumerate() {
            assert!(
                (g - w).abs() <= 1e-12 * scale,
                "{name}: sample {i}: {g} vs SciPy {w}"
            );
        }
        // The in-place and into-buffer variants give the same result.
        let mut z = x.clone();
        f.filtfilt_in_place(&mut z).unwrap();
        assert_eq!(z, y, "{name}: in place");
        let mut buf = vec![1.0; 3];
        f.filtfilt_into(&x, &mut buf).unwrap();
        assert_eq!(buf, y, "{name}: into");
        if pad == 9 {
            assert_eq!(low_pass_filtfilt(&x, cutoff, rate).unwrap(), y);
        }
    }
    // The shortest case is the minimum length: one sample fewer is refused.
    assert_eq!(Butterworth::low_pass(10.0, 100.0).unwrap().min_len(), 10);
}

#[test]
fn dc_gain_is_one() {
    for (fc, fs) in [(6.0, 100.0), (15.0, 1000.0), (45.0, 100.0), (0.5, 2000.0)] {
        let f = Butterworth::low_pass(fc, fs).unwrap();
        let (b, a) = (f.b(), f.a());
        let dc = b.iter().sum::<f64>() / a.iter().sum::<f64>();
        // sum(a) = 4K²/D is a difference of numbers of order 1: at 0.5 Hz / 2000 Hz it is
        // 2.5e-6, so the ratio of the rounded coefficients is 1 only to ~1e-10.
        let tol = if fc / fs < 1e-3 { 1e-9 } else { 1e-12 };
        assert!((dc - 1.0).abs() < tol, "{fc}/{fs}: {dc}");
        assert!((f.gain(0.0) - 1.0).abs() < 1e-15);
        let x = vec![3.7; 200];
        for y in [f.filtfilt(&x).unwrap(), f.filter(&x).unwrap()] {
            for v in y {
                assert!((v - 3.7).abs() < tol * 3.7, "{fc}/{fs}: {v}");
            }
        }
        // A ramp passes unchanged through the zero-phase pair away from the ends; at the ends
        // the 9-sample padding leaves a start-up transient (steady state of a constant, not
        // of a ramp), which a padding several time constants long removes.
        let n = (40.0 * fs / fc).max(300.0) as usize;
        let ramp: Vec<f64> = (0..n).map(|i| 0.5 + 0.01 * i as f64 / fs).collect();
        let tol = tol * 1e3;
        let y = f.filtfilt(&ramp).unwrap();
        for (v, r) in y.iter().zip(&ramp).skip(n / 4).take(n / 2) {
            assert!((v - r).abs() < tol, "{fc}/{fs}: ramp {v} vs {r}");
        }
        let y = f.with_pad_len(n - 1).filtfilt(&ramp).unwrap();
        for (v, r) in y.iter().zip(&ramp) {
            assert!((v - r).abs() < tol, "{fc}/{fs}: ramp, long pad {v} vs {r}");
        }
    }
}

#[test]
fn gain_at_cutoff() {
    let (fs, fc) = (100.0, 6.0);
    let n = 2000;
    let x = sine(fc, fs, n);
    let mid = 500..1500;
    let db = |g: f64| 20.0 * g.log10();

    // Single pass: −3.01 dB at the cut-off.
    let single = Butterworth::low_pass(fc, fs).unwrap();
    let (g1, _) = fit_sine(&single.filter(&x).unwrap(), fs, fc, mid.clone());
    assert!(
        (g1 - 1.0 / 2f64.sqrt()).abs() < 1e-6,
        "single pass gain {g1}"
    );
    assert!((db(g1) + 3.0103).abs() < 1e-3);
    assert!((single.gain(fc) - 1.0 / 2f64.sqrt()).abs() < 1e-14);

    // Double pass, single-pass convention: −6.02 dB at the cut-off, −3.01 dB at the
    // corrected frequency (0.802 fc in the pre-warped scale).
    let (g2, _) = fit_sine(&single.filtfilt(&x).unwrap(), fs, fc, mid.clone());
    assert!((g2 - 0.5).abs() < 1e-6, "double pass gain {g2}");
    assert!((db(g2) + 6.0206).abs() < 1e-3);
    let f3 = ((PI * fc / fs).tan() * gaitgen_lab::signal::DOUBLE_PASS_CORRECTION).atan() * fs / PI;
    // In Hz the ratio is 0.802 only to first order in fc / fs: 4.835 / 6 = 0.806 here.
    assert!((f3 / fc - 0.802).abs() < 5e-3, "{f3}");
    let (g3, _) = fit_sine(
        &single.filtfilt(&sine(f3, fs, n)).unwrap(),
        fs,
        f3,
        mid.clone(),
    );
    assert!((g3 - 1.0 / 2f64.sqrt()).abs() < 1e-6, "{g3}");

    // Double-pass convention: the pair has −3.01 dB at the cut-off given.
    let corrected = Butterworth::low_pass_with(fc, fs, CutoffConvention::DoublePass).unwrap();
    // 7.43 Hz, against Winter's 6 / 0.802 = 7.48 Hz.
    let fd = corrected.design_cutoff_hz();
    assert!(fd > fc / 0.81 && fd < fc / 0.80, "{fd}");
    let (g4, _) = fit_sine(&corrected.filtfilt(&x).unwrap(), fs, fc, mid);
    assert!(
        (g4 - 1.0 / 2f64.sqrt()).abs() < 1e-6,
        "double-pass convention gain {g4}"
    );
}

#[test]
fn zero_phase() {
    let (fs, fc) = (100.0, 6.0);
    let f = Butterworth::low_pass(fc, fs).unwrap();
    for freq in [1.0, 2.5, 5.0, 9.0] {
        let x = sine(freq, fs, 1000);
        let y = f.filtfilt(&x).unwrap();
        let (_, phase) = fit_sine(&y, fs, freq, 200..800);
        assert!(phase.abs() < 1e-9, "{freq} Hz: phase {phase} rad");
        // Pointwise: the output is the input scaled by the pair's gain, without lag.
        let g = f.gain(freq).powi(2);
        for i in 200..800 {
            assert!((y[i] - g * x[i]).abs() < 1e-9, "{freq} Hz, sample {i}");
        }
    }
    // The single pass does lag.
    let x = sine(2.5, fs, 1000);
    let (_, phase) = fit_sine(&f.filter(&x).unwrap(), fs, 2.5, 200..800);
    assert!(phase < -0.3, "single pass phase {phase}");
}

// ---------------------------------------------------------------------------------------
// Derivatives.

/// Largest errors (interior, 5 samples at each end) of the velocity and acceleration of
/// `sin(2π f t)` at 100 Hz for 2 s, relative to `2πf` and `(2πf)²`.
fn derivative_errors(f: f64, accuracy: Accuracy) -> [f64; 4] {
    let fs = 100.0;
    let n = 201;
    let w = 2.0 * PI * f;
    let x = sine(f, fs, n);
    let v = derivative(&x, fs, Derivative::First, accuracy).unwrap();
    let a = derivative(&x, fs, Derivative::Second, accuracy).unwrap();
    let mut e = [0.0f64; 4];
    for i in 0..n {
        let t = i as f64 / fs;
        let ev = (v[i] - w * (w * t).cos()).abs() / w;
        let ea = (a[i] + w * w * (w * t).sin()).abs() / (w * w);
        let end = i < 5 || i >= n - 5;
        let (kv, ka) = if end { (1, 3) } else { (0, 2) };
        e[kv] = e[kv].max(ev);
        e[ka] = e[ka].max(ea);
    }
    e
}

#[test]
fn derivatives_of_sines_within_measured_bounds() {
    // Measured (order 6): [velocity interior, velocity ends, acceleration interior,
    // acceleration ends] for f = 1..6 Hz; the bounds are 1.5 times these.
    let measured = [
        [4.4e-10, 8.7e-9, 1.1e-10, 7.6e-9],
        [2.8e-8, 5.3e-7, 7.0e-9, 9.6e-7],
        [3.2e-7, 5.6e-6, 8.0e-8, 1.6e-5],
        [1.8e-6, 2.8e-5, 4.4e-7, 1.1e-4],
        [6.7e-6, 9.1e-5, 1.7e-6, 5.0e-4],
        [2.0e-5, 2.2e-4, 5.0e-6, 1.6e-3],
    ];
    for (k, m) in measured.iter().enumerate() {
        let f = (k + 1) as f64;
        let e = derivative_errors(f, Accuracy::Sixth);
        for j in 0..4 {
            assert!(
                e[j] <= 1.5 * m[j],
                "{f} Hz, column {j}: {:e} > 1.5 × {:e}",
                e[j],
                m[j]
            );
            // ...and not far below either: the figures in the doc are the real ones.
            assert!(
                e[j] >= m[j] / 1.5,
                "{f} Hz, column {j}: {:e} ≪ {:e}",
                e[j],
                m[j]
            );
        }
    }
    // Orders 4 and 8 at 6 Hz.
    let e4 = derivative_errors(6.0, Accuracy::Fourth);
    let e8 = derivative_errors(6.0, Accuracy::Eighth);
    for (e, m) in [
        (e4, [6.6e-4, 3.2e-3, 2.2e-4, 1.1e-2]),
        (e8, [6.2e-7, 9.2e-6, 1.3e-7, 2.2e-4]),
    ] {
        for j in 0..4 {
            assert!(
                e[j] <= 1.5 * m[j] && e[j] >= m[j] / 1.5,
                "{:e} vs {:e}",
                e[j],
                m[j]
            );
        }
    }
    // The defaults are order 6.
    let x = sine(3.0, 100.0, 150);
    assert_eq!(
        velocity(&x, 100.0).unwrap(),
        derivative(&x, 100.0, Derivative::First, Accuracy::Sixth).unwrap()
    );
    assert_eq!(
        acceleration(&x, 100.0).unwrap(),
        derivative(&x, 100.0, Derivative::Second, Accuracy::Sixth).unwrap()
    );
}

/// Prints the error table of the module doc (`cargo test -- --ignored --nocapture`).
#[test]
#[ignore = "prints the figures of the module doc"]
fn print_derivative_errors() {
    for acc in [
        Accuracy::Second,
        Accuracy::Fourth,
        Accuracy::Sixth,
        Accuracy::Eighth,
    ] {
        for f in 1..=6 {
            let e = derivative_errors(f as f64, acc);
            println!(
                "order {} f {f}: v {:.1e} / {:.1e}  a {:.1e} / {:.1e}",
                acc.order(),
                e[0],
                e[1],
                e[2],
                e[3]
            );
        }
    }
}

#[test]
fn derivatives_exact_for_polynomials() {
    let fs = 100.0;
    for acc in [
        Accuracy::Second,
        Accuracy::Fourth,
        Accuracy::Sixth,
        Accuracy::Eighth,
    ] {
        let p = acc.order();
        // Degree p: exact for both derivatives, ends included. Coefficients and a shift
        // keep values of order 1 over t in [0, 1].
        let c: Vec<f64> = (0..=p).map(|k| 1.0 / (k as f64 + 1.0)).collect();
        let poly = |t: f64, d: usize| -> f64 {
            let s = t - 0.4;
            (d..=p)
                .map(|k| {
                    let fall: f64 = (0..d).map(|j| (k - j) as f64).product();
                    c[k] * fall * s.powi((k - d) as i32)
                })
                .sum()
        };
        let x: Vec<f64> = (0..101).map(|i| poly(i as f64 / fs, 0)).collect();
        let v = derivative(&x, fs, Derivative::First, acc).unwrap();
        let mut a = Vec::new();
        derivative_into(&x, fs, Derivative::Second, acc, &mut a).unwrap();
        for i in 0..x.len() {
            let t = i as f64 / fs;
            let (ve, ae) = (poly(t, 1), poly(t, 2));
            assert!(
                (v[i] - ve).abs() < 1e-8 * (1.0 + ve.abs()),
                "order {p}, {i}: v {} vs {ve}",
                v[i]
            );
            assert!(
                (a[i] - ae).abs() < 1e-5 * (1.0 + ae.abs()),
                "order {p}, {i}: a {} vs {ae}",
                a[i]
            );
        }
        // One degree more is no longer exact at the ends (the order is p, not more).
        let y: Vec<f64> = (0..101)
            .map(|i| (i as f64 / fs).powi(p as i32 + 2))
            .collect();
        let v = derivative(&y, fs, Derivative::First, acc).unwrap();
        let exact = (p + 2) as f64 * 0f64.powi(p as i32 + 1);
        assert!((v[0] - exact).abs() > 1e-12, "order {p}");
    }
}

// ---------------------------------------------------------------------------------------
// Resampling and interpolation.

#[test]
fn downsample_by_mean() {
    // 1000 Hz to 100 Hz: factor 10 (even), a line is reproduced where the whole interval
    // exists (the centred mean adds no delay).
    let line: Vec<f64> = (0..1001).map(|i| 2.0 + 0.3 * i as f64 / 1000.0).collect();
    let y = resample(&line, 1000.0, 100.0).unwrap();
    assert_eq!(y.len(), 101);
    assert_eq!(y, downsample_mean(&line, 10).unwrap());
    for (k, v) in y.iter().enumerate().skip(1).take(99) {
        let t = k as f64 / 100.0;
        assert!((v - (2.0 + 0.3 * t)).abs() < 1e-13, "{k}: {v}");
    }
    // Ends: the cut interval's mean (samples 0..=5, the last at half weight).
    let want0 = (0..=5)
        .map(|j| if j == 5 { 0.5 } else { 1.0 } * line[j])
        .sum::<f64>()
        / 5.5;
    assert!((y[0] - want0).abs() < 1e-14);
    // Odd factor 3 on a sine: the mean over the interval is sin scaled by the boxcar's
    // response sin(3ωh/2) / (3 sin(ωh/2)), without delay.
    let (fs, f) = (300.0, 7.0);
    let x = sine(f, fs, 901);
    let y = downsample_mean(&x, 3).unwrap();
    assert_eq!(y.len(), 301);
    let wh = 2.0 * PI * f / fs;
    let g = (1.5 * wh).sin() / (3.0 * (0.5 * wh).sin());
    for (k, v) in y.iter().enumerate().skip(1).take(299) {
        let want = g * (2.0 * PI * f * k as f64 / 100.0).sin();
        assert!((v - want).abs() < 1e-12, "{k}");
    }
    // Factor 1 and equal rates copy.
    assert_eq!(downsample_mean(&x, 1).unwrap(), x);
    assert_eq!(resample(&x, 300.0, 300.0).unwrap(), x);
    // Length for a span that is not a multiple: (n − 1) / factor + 1.
    assert_eq!(
        downsample_mean(&x[..905.min(x.len())][..899], 10)
            .unwrap()
            .len(),
        90
    );
}

#[test]
fn cubic_resampling_and_interpolation() {
    let cubic = |t: f64| 0.5 - 1.2 * t + 0.7 * t * t - 0.25 * t * t * t;
    // 150 Hz to 100 Hz and 100 Hz to 250 Hz: the not-a-knot spline is exact for cubics.
    for (rin, rout, n) in [(150.0, 100.0, 451), (100.0, 250.0, 301), (100.0, 60.0, 17)] {
        let x: Vec<f64> = (0..n).map(|i| cubic(i as f64 / rin)).collect();
        let y = resample(&x, rin, rout).unwrap();
        let span = (n - 1) as f64 / rin;
        assert_eq!(
            y.len(),
            (span * rout + 1e-9).floor() as usize + 1,
            "{rin} -> {rout}"
        );
        for (k, v) in y.iter().enumerate() {
            let t = k as f64 / rout;
            assert!(
                (v - cubic(t)).abs() < 1e-12,
                "{rin} -> {rout}, {k}: {v} vs {}",
                cubic(t)
            );
        }
    }
    // A sine at 100 Hz, interpolated at 1000 Hz times (aligning a .mot with forces): error
    // O(h⁴) — below 1e-6 in the interior and 1e-5 at the ends for 2 Hz.
    let (fs, f, start) = (100.0, 2.0, 0.35);
    let x: Vec<f64> = (0..201)
        .map(|i| (2.0 * PI * f * (start + i as f64 / fs)).sin())
        .collect();
    let times: Vec<f64> = (0..2001).map(|k| start + k as f64 / 1000.0).collect();
    let y = interpolate(&x, fs, start, &times).unwrap();
    for (k, (&t, v)) in times.iter().zip(&y).enumerate() {
        let err = (v - (2.0 * PI * f * t).sin()).abs();
        let bound = if !(50..=1950).contains(&k) {
            1e-5
        } else {
            1e-6
        };
        assert!(err < bound, "{t}: {err:e}");
    }
    // Small signals: constant, line and parabola through 1, 2 and 3 samples.
    let s = CubicSpline::new(&[4.0], 10.0, 1.0).unwrap();
    assert_eq!(s.eval(1.0).unwrap(), 4.0);
    let s = CubicSpline::new(&[1.0, 3.0], 10.0, 0.0).unwrap();
    assert!((s.eval(0.05).unwrap() - 2.0).abs() < 1e-15);
    let s = CubicSpline::new(&[0.0, 1.0, 4.0], 1.0, 0.0).unwrap();
    assert!((s.eval(1.5).unwrap() - 2.25).abs() < 1e-14);
    let s = CubicSpline::new(&[0.0, 1.0, 8.0, 27.0], 1.0, 0.0).unwrap();
    assert!((s.eval(2.5).unwrap() - 15.625).abs() < 1e-12);
    assert!((s.end_s() - 3.0).abs() < 1e-15);
    // A time a rounding error past the end is clamped; a sample beyond, refused.
    assert_eq!(s.eval(3.0 + 1e-9).unwrap(), 27.0);
    assert!(matches!(
        s.eval(3.1),
        Err(SignalError::TimeOutOfRange { index: 0, .. })
    ));
    assert!(matches!(
        s.eval_many(&[0.0, 1.0, -0.5]),
        Err(SignalError::TimeOutOfRange { index: 2, .. })
    ));
}

// ---------------------------------------------------------------------------------------
// Gait events.

/// A synthetic vertical force at `fs`: stances of 750 N with 60 ms raised-cosine rise and
/// fall, white noise of `sigma` N, and a 40 N knock of 8 ms. Returns (force, true 20 N
/// crossings as (strike, off) pairs).
fn synthetic_force(fs: f64, sigma: f64, seed: u64) -> (Vec<f64>, Vec<(f64, f64)>) {
    let ramp = 0.06;
    let stances = [(0.213, 0.62), (1.337, 0.655), (2.4501, 0.6)];
    let n = (3.3 * fs) as usize;
    let mut noise = Noise(seed);
    let shape = |t: f64| -> f64 {
        for &(ts, dur) in &stances {
            let tau = t - ts;
            if (0.0..=dur).contains(&tau) {
                let edge = tau.min(dur - tau);
                return if edge < ramp {
                    750.0 * (1.0 - (PI * edge / ramp).cos()) / 2.0
                } else {
                    750.0
                };
            }
        }
        if (1.0..1.008).contains(&t) { 40.0 } else { 0.0 }
    };
    let fz: Vec<f64> = (0..n)
        .map(|i| shape(i as f64 / fs) + sigma * noise.normal())
        .collect();
    // 750 (1 − cos(π e / r)) / 2 = 20  ⇔  e = r / π · acos(1 − 40 / 750).
    let e = ramp / PI * (1.0f64 - 40.0 / 750.0).acos();
    let truth = stances
        .iter()
        .map(|&(ts, dur)| (ts + e, ts + dur - e))
        .collect();
    (fz, truth)
}

#[test]
fn contacts_from_noisy_vertical_force() {
    for (fs, sigma, seed) in [
        (1000.0, 2.0, 7),
        (1000.0, 2.0, 99),
        (100.0, 1.0, 3),
        (2000.0, 1.0, 5),
    ] {
        let (fz, truth) = synthetic_force(fs, sigma, seed);
        let contacts = detect_contacts(&fz, fs, 0.0, &ContactOptions::default()).unwrap();
        assert_eq!(contacts.len(), truth.len(), "{fs} Hz: {contacts:?}");
        for (c, &(strike, off)) in contacts.iter().zip(&truth) {
            let s = c.foot_strike.unwrap();
            let o = c.foot_off.unwrap();
            assert!(
                (s - strike).abs() < 1.0 / fs,
                "{fs} Hz: strike {s} vs {strike}"
            );
            assert!((o - off).abs() < 1.0 / fs, "{fs} Hz: off {o} vs {off}");
            assert_eq!((c.start_s, c.end_s), (s, o));
        }
        // Without hysteresis and minimum duration, the knock and the noise show up.
        let loose = ContactOptions {
            hysteresis_n: 0.0,
            min_duration_s: 0.0,
            ..ContactOptions::default()
        };
        let all = detect_contacts(&fz, fs, 0.0, &loose).unwrap();
        assert!(all.len() > truth.len(), "{fs} Hz: the knock is not seen");
    }
    // Noise-free, the sub-sample interpolation is far better than a sample.
    for fs in [100.0, 1000.0] {
        let (fz, truth) = synthetic_force(fs, 0.0, 1);
        let contacts = detect_contacts(&fz, fs, 0.0, &ContactOptions::default()).unwrap();
        for (c, &(strike, off)) in contacts.iter().zip(&truth) {
            let es = (c.foot_strike.unwrap() - strike).abs() * fs;
            let eo = (c.foot_off.unwrap() - off).abs() * fs;
            eprintln!("noise-free {fs} Hz: errors {es:.3} {eo:.3} samples");
            assert!(es < 0.5 && eo < 0.5, "{fs} Hz: {es} {eo} samples");
        }
    }
    // A start time shifts everything; a recording cut in a stance has open ends.
    let (fz, _) = synthetic_force(1000.0, 1.0, 11);
    let cut = &fz[400..1600];
    let c = detect_contacts(cut, 1000.0, 0.4, &ContactOptions::default()).unwrap();
    assert_eq!(c.len(), 2);
    assert_eq!(c[0].foot_strike, None);
    assert_eq!(c[0].start_s, 0.4);
    assert!(c[0].foot_off.is_some());
    assert!(c[1].foot_strike.is_some());
    assert_eq!(c[1].foot_off, None);
    assert!((c[1].end_s - (0.4 + 1199.0 / 1000.0)).abs() < 1e-12);
    let events = contact_events(&c, Side::Right);
    assert_eq!(events.len(), 2);
    assert!(events[0].is_foot_off() && events[1].is_foot_strike());
    assert_eq!(events[0].side(), Some(Side::Right));
    // No force, no contacts; an empty signal is not an error.
    assert!(
        detect_contacts(&[0.0; 100], 1000.0, 0.0, &ContactOptions::default())
            .unwrap()
            .is_empty()
    );
    assert!(
        detect_contacts(&[], 1000.0, 0.0, &ContactOptions::default())
            .unwrap()
            .is_empty()
    );
}

#[test]
fn cycles_from_events() {
    let c = cycles(&[2.3, 0.1, 1.2, 3.4, 1.2]).unwrap();
    assert_eq!(
        c,
        vec![
            GaitCycle {
                start_s: 0.1,
                end_s: 1.2
            },
            GaitCycle {
                start_s: 1.2,
                end_s: 2.3
            },
            GaitCycle {
                start_s: 2.3,
                end_s: 3.4
            },
        ]
    );
    assert!((c[0].duration_s() - 1.1).abs() < 1e-15);
    assert!(cycles(&[1.0]).unwrap().is_empty());
    let events = vec![
        GaitEvent::foot_strike(Side::Left, 0.5),
        GaitEvent::foot_strike(Side::Right, 1.0),
        GaitEvent::foot_off(Side::Left, 1.1),
        GaitEvent {
            label: "foot strike".into(),
            context: " left ".into(),
            time_s: 1.6,
        },
        GaitEvent {
            label: "Foot Strike".into(),
            context: "General".into(),
            time_s: 1.8,
        },
        GaitEvent::foot_strike(Side::Right, 2.1),
        GaitEvent::foot_strike(Side::Left, 2.7),
    ];
    assert_eq!(
        cycles_of_side(&events, Side::Left).unwrap(),
        vec![
            GaitCycle {
                start_s: 0.5,
                end_s: 1.6
            },
            GaitCycle {
                start_s: 1.6,
                end_s: 2.7
            },
        ]
    );
    assert_eq!(
        cycles_of_side(&events, Side::Right).unwrap(),
        vec![GaitCycle {
            start_s: 1.0,
            end_s: 2.1
        }]
    );
    assert_eq!(events[4].side(), None);
    // Events from force-plate contacts round-trip into cycles.
    let contacts = [
        Contact {
            foot_strike: Some(0.2),
            foot_off: Some(0.8),
            start_s: 0.2,
            end_s: 0.8,
        },
        Contact {
            foot_strike: Some(1.3),
            foot_off: None,
            start_s: 1.3,
            end_s: 1.5,
        },
    ];
    let ev = contact_events(&contacts, Side::Left);
    assert_eq!(ev.len(), 3);
    assert_eq!(
        cycles_of_side(&ev, Side::Left).unwrap(),
        vec![GaitCycle {
            start_s: 0.2,
            end_s: 1.3
        }]
    );
    let bad = [
        GaitEvent::foot_strike(Side::Left, 0.0),
        GaitEvent::foot_strike(Side::Left, f64::NAN),
    ];
    assert!(matches!(
        cycles_of_side(&bad, Side::Left),
        Err(SignalError::NonFinite { index: 1, .. })
    ));
}

// ---------------------------------------------------------------------------------------
// Normalisation.

#[test]
fn normalisation_of_known_functions() {
    let fs = 100.0;
    let start = 0.25;
    let g = |t: f64| t * t - 3.0 * t + 0.2 * t * t * t;
    let x: Vec<f64> = (0..501).map(|i| g(start + i as f64 / fs)).collect();
    let cyc = [
        GaitCycle {
            start_s: 1.234,
            end_s: 2.345,
        },
        GaitCycle {
            start_s: 2.345,
            end_s: 3.5,
        },
        GaitCycle {
            start_s: 0.25,
            end_s: 5.25,
        },
    ];
    let norm = normalize_cycles(&x, fs, start, &cyc, gaitgen_lab::signal::DEFAULT_POINTS).unwrap();
    assert_eq!(norm.len(), 3);
    for (c, values) in cyc.iter().zip(&norm) {
        assert_eq!(values.len(), 101);
        for (k, v) in values.iter().enumerate() {
            let t = c.start_s + (c.end_s - c.start_s) * k as f64 / 100.0;
            assert!((v - g(t)).abs() < 1e-11, "{c:?} {k}: {v} vs {}", g(t));
        }
    }
    // A sine whose period is the cycle gives one period at any start.
    let (f, fs) = (1.0 / 1.1, 200.0);
    let s = sine(f, fs, 1000);
    let spline = CubicSpline::new(&s, fs, 0.0).unwrap();
    let cycle = GaitCycle {
        start_s: 0.7,
        end_s: 1.8,
    };
    let y = normalize_cycle(&spline, cycle, 51).unwrap();
    for (k, v) in y.iter().enumerate() {
        let want = (2.0 * PI * (f * 0.7 + k as f64 / 50.0)).sin();
        assert!((v - want).abs() < 1e-7, "{k}");
    }
    // Mean and standard deviation.
    let stats = mean_sd(&[
        vec![1.0, 2.0, 3.0],
        vec![3.0, 4.0, 5.0],
        vec![2.0, 3.0, 4.0],
    ])
    .unwrap();
    assert_eq!(stats.count, 3);
    for (m, want) in stats.mean.iter().zip([2.0, 3.0, 4.0]) {
        assert!((m - want).abs() < 1e-15);
    }
    for s in &stats.sd {
        assert!((s - 1.0).abs() < 1e-15, "{s}");
    }
    let one = mean_sd(&[[5.0, 6.0]]).unwrap();
    assert_eq!((one.mean, one.sd), (vec![5.0, 6.0], vec![0.0, 0.0]));
    let stats = mean_sd(&norm[..2]).unwrap();
    assert_eq!(stats.mean.len(), 101);
}

// ---------------------------------------------------------------------------------------
// Errors.

#[test]
fn error_cases() {
    // Cut-off at or above Nyquist, or not positive.
    for fc in [50.0, 60.0, 0.0, -1.0, f64::NAN, f64::INFINITY] {
        let e = Butterworth::low_pass(fc, 100.0).unwrap_err();
        assert!(
            matches!(e, SignalError::InvalidCutoff { nyquist_hz, .. } if nyquist_hz == 50.0),
            "{fc}"
        );
        assert!(e.to_string().contains("Nyquist"));
    }
    assert!(Butterworth::low_pass(49.999, 100.0).is_ok());
    // Far below the rate the coefficients are lost in rounding: refused, not left to
    // overflow in the samples. At the floor the filter still passes a constant exactly.
    for fc in [1e-20, 1e-300, 9.9e-3] {
        let e = Butterworth::low_pass(fc, 100.0).unwrap_err();
        assert!(matches!(e, SignalError::CutoffTooLow { .. }), "{fc}: {e}");
        assert!(e.to_string().contains("lost in rounding"), "{e}");
    }
    let floor = Butterworth::low_pass(1e-2, 100.0).unwrap();
    let steady = floor.filtfilt(&[2.5; 50]).unwrap();
    assert!(
        steady.iter().all(|y| (y - 2.5).abs() < 2.5e-8),
        "{steady:?}"
    );
    // Non-positive or non-finite rate.
    for fs in [0.0, -100.0, f64::NAN, f64::INFINITY] {
        assert!(
            matches!(
                Butterworth::low_pass(6.0, fs),
                Err(SignalError::InvalidRate { .. })
            ),
            "{fs}"
        );
        assert!(matches!(
            velocity(&[0.0; 20], fs),
            Err(SignalError::InvalidRate { .. })
        ));
        assert!(matches!(
            resample(&[0.0; 20], fs, 10.0),
            Err(SignalError::InvalidRate { .. })
        ));
        assert!(matches!(
            resample(&[0.0; 20], 10.0, fs),
            Err(SignalError::InvalidRate { .. })
        ));
    }
    // Too short: filtfilt needs pad_len + 1 = 10 samples.
    let f = Butterworth::low_pass(6.0, 100.0).unwrap();
    let e = f.filtfilt(&[1.0; 9]).unwrap_err();
    assert_eq!(e, SignalError::TooShort { len: 9, min: 10 });
    assert!(e.to_string().contains("at least 10"));
    assert!(f.filtfilt(&[1.0; 10]).is_ok());
    assert_eq!(
        f.with_pad_len(30).filtfilt(&[1.0; 30]).unwrap_err(),
        SignalError::TooShort { len: 30, min: 31 }
    );
    assert!((f.with_pad_len(0).filtfilt(&[2.0]).unwrap()[0] - 2.0).abs() < 1e-12);
    let mut short = [1.0; 5];
    assert!(f.filtfilt_in_place(&mut short).is_err());
    assert_eq!(
        velocity(&[1.0; 6], 100.0).unwrap_err(),
        SignalError::TooShort { len: 6, min: 7 }
    );
    assert_eq!(
        acceleration(&[1.0; 7], 100.0).unwrap_err(),
        SignalError::TooShort { len: 7, min: 8 }
    );
    assert!(velocity(&[1.0; 7], 100.0).is_ok() && acceleration(&[1.0; 8], 100.0).is_ok());
    assert_eq!(
        gaitgen_lab::signal::min_len(Derivative::Second, Accuracy::Second),
        4
    );
    assert!(f.filter(&[]).is_err());
    // Non-finite samples, with the index.
    let mut x = vec![0.5; 40];
    x[17] = f64::NAN;
    let e = f.filtfilt(&x).unwrap_err();
    assert!(matches!(e, SignalError::NonFinite { index: 17, .. }));
    assert!(e.to_string().contains("sample 17"));
    let mut buf = vec![1.0];
    assert!(f.filtfilt_into(&x, &mut buf).is_err() && buf.is_empty());
    x[17] = f64::NEG_INFINITY;
    assert!(matches!(
        velocity(&x, 100.0),
        Err(SignalError::NonFinite { index: 17, .. })
    ));
    assert!(matches!(
        downsample_mean(&x, 2),
        Err(SignalError::NonFinite { index: 17, .. })
    ));
    assert!(matches!(
        interpolate(&x, 100.0, 0.0, &[0.1]),
        Err(SignalError::NonFinite { index: 17, .. })
    ));
    assert!(matches!(
        detect_contacts(&x, 100.0, 0.0, &ContactOptions::default()),
        Err(SignalError::NonFinite { index: 17, .. })
    ));
    assert!(matches!(
        mean_sd(&[vec![1.0, 2.0], vec![3.0, f64::NAN]]),
        Err(SignalError::NonFinite { index: 3, .. })
    ));
    // Overflow of finite samples.
    let huge: Vec<f64> = (0..20)
        .map(|i| if i % 2 == 0 { 1e308 } else { -1e308 })
        .collect();
    assert_eq!(f.filtfilt(&huge).unwrap_err(), SignalError::Overflow);
    assert_eq!(velocity(&huge, 100.0).unwrap_err(), SignalError::Overflow);
    // Outputs too large to allocate.
    assert!(matches!(
        resample(&[1.0; 10], 1.0, 1e300),
        Err(SignalError::TooLarge {
            max: MAX_OUTPUT_LEN,
            ..
        })
    ));
    // Parameters.
    assert!(matches!(
        downsample_mean(&[1.0], 0),
        Err(SignalError::InvalidParameter { name: "factor", .. })
    ));
    let s = CubicSpline::new(&[1.0; 10], 10.0, 0.0).unwrap();
    let cycle = GaitCycle {
        start_s: 0.1,
        end_s: 0.5,
    };
    assert!(matches!(
        normalize_cycle(&s, cycle, 1),
        Err(SignalError::InvalidParameter { name: "points", .. })
    ));
    assert!(
        normalize_cycle(
            &s,
            GaitCycle {
                start_s: 0.5,
                end_s: 0.1
            },
            101
        )
        .is_err()
    );
    assert!(matches!(
        normalize_cycle(
            &s,
            GaitCycle {
                start_s: 0.5,
                end_s: 1.1
            },
            101
        ),
        Err(SignalError::TimeOutOfRange { .. })
    ));
    for opts in [
        ContactOptions {
            threshold_n: f64::NAN,
            ..ContactOptions::default()
        },
        ContactOptions {
            hysteresis_n: -1.0,
            ..ContactOptions::default()
        },
        ContactOptions {
            min_duration_s: f64::INFINITY,
            ..ContactOptions::default()
        },
    ] {
        assert!(matches!(
            detect_contacts(&[0.0; 10], 100.0, 0.0, &opts),
            Err(SignalError::InvalidParameter { .. })
        ));
    }
    assert!(matches!(
        mean_sd(&[vec![1.0, 2.0], vec![3.0]]),
        Err(SignalError::LengthMismatch {
            index: 1,
            expected: 2,
            found: 1
        })
    ));
    assert!(matches!(
        mean_sd::<Vec<f64>>(&[]),
        Err(SignalError::TooShort { .. })
    ));
    // A std::error::Error with a message.
    let boxed: Box<dyn std::error::Error> = Box::new(SignalError::Overflow);
    assert!(!boxed.to_string().is_empty());
}

// ---------------------------------------------------------------------------------------
// No panic on any input.

fn wild_f64() -> impl Strategy<Value = f64> {
    prop_oneof![
        4 => -1000.0..1000.0f64,
        1 => any::<f64>(),
        1 => prop_oneof![
            Just(f64::NAN),
            Just(f64::INFINITY),
            Just(f64::NEG_INFINITY),
            Just(f64::MAX),
            Just(-f64::MAX),
            Just(1e308),
            Just(0.0),
            Just(f64::MIN_POSITIVE),
            Just(5e-324),
        ],
    ]
}

fn rate() -> impl Strategy<Value = f64> {
    prop_oneof![4 => 1.0..3000.0f64, 1 => wild_f64()]
}

fn check<T: std::fmt::Debug>(
    r: Result<Vec<T>, SignalError>,
    finite: impl Fn(&T) -> bool,
) -> Result<(), TestCaseError> {
    match r {
        Ok(v) => prop_assert!(v.iter().all(finite), "non-finite output {v:?}"),
        Err(e) => prop_assert!(!e.to_string().is_empty()),
    }
    Ok(())
}

fn all_finite(v: &f64) -> bool {
    v.is_finite()
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 256, ..ProptestConfig::default() })]

    #[test]
    fn no_panic_and_finite_or_error(
        x in prop_oneof![
            prop::collection::vec(-1000.0..1000.0f64, 0..60),
            prop::collection::vec(wild_f64(), 0..60),
        ],
        fs in rate(),
        fc in prop_oneof![3 => 0.1..600.0f64, 1 => wild_f64()],
        fs2 in rate(),
        pad in 0usize..40,
        factor in 0usize..25,
        times in prop::collection::vec(wild_f64(), 0..10),
        t0 in wild_f64(),
        thr in wild_f64(),
        hys in wild_f64(),
        min_dur in wild_f64(),
        points in 0usize..150,
    ) {
        for conv in [CutoffConvention::SinglePass, CutoffConvention::DoublePass] {
            match Butterworth::low_pass_with(fc, fs, conv) {
                Ok(f) => {
                    let f = f.with_pad_len(pad);
                    check(f.filtfilt(&x), all_finite)?;
                    check(f.filter(&x), all_finite)?;
                    let mut y = x.clone();
                    if f.filtfilt_in_place(&mut y).is_ok() {
                        prop_assert!(y.iter().all(|v| v.is_finite()));
                    }
                    prop_assert!(f.b().iter().chain(&f.a()).all(|v| v.is_finite()));
                }
                Err(e) => prop_assert!(!e.to_string().is_empty()),
            }
        }
        check(low_pass_filtfilt(&x, fc, fs), all_finite)?;
        for acc in [Accuracy::Second, Accuracy::Fourth, Accuracy::Sixth, Accuracy::Eighth] {
            check(derivative(&x, fs, Derivative::First, acc), all_finite)?;
            check(derivative(&x, fs, Derivative::Second, acc), all_finite)?;
        }
        check(downsample_mean(&x, factor), all_finite)?;
        check(resample(&x, fs, fs2), all_finite)?;
        check(interpolate(&x, fs, t0, &times), all_finite)?;
        let opts = ContactOptions { threshold_n: thr, hysteresis_n: hys, min_duration_s: min_dur };
        check(detect_contacts(&x, fs, t0, &opts), |c: &Contact| {
            c.start_s.is_finite()
                && c.end_s.is_finite()
                && c.foot_strike.is_none_or(f64::is_finite)
                && c.foot_off.is_none_or(f64::is_finite)
        })?;
        check(detect_contacts(&x, fs, 0.0, &ContactOptions::default()), |c: &Contact| c.start_s.is_finite() && c.end_s.is_finite())?;
        let cyc = cycles(&times);
        check(cyc.clone(), |c: &GaitCycle| c.start_s.is_finite() && c.end_s.is_finite())?;
        if let Ok(cyc) = cyc {
            check(normalize_cycles(&x, fs, t0, &cyc, points), |v: &Vec<f64>| v.iter().all(|x| x.is_finite()))?;
        }
        let chunks: Vec<&[f64]> = x.chunks(points.max(1)).collect();
        match mean_sd(&chunks) {
            Ok(s) => prop_assert!(s.mean.iter().chain(&s.sd).all(|v| v.is_finite())),
            Err(e) => prop_assert!(!e.to_string().is_empty()),
        }
    }
}
