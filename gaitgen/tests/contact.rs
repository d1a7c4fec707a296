//! The contact models against closed forms: a sphere at rest at Hertz's depth, the restitution
//! of a Hunt-Crossley impact (exact, from the phase-plane integral), the penetration area and
//! centroid of planar soles, and the friction laws' directions and limits. The motions are
//! integrated here, by a classical Runge-Kutta step of the test's own.

use gaitgen::contact::{
    BodyState, Bristle, BristleState, Contact, Friction, Ground, HuntCrossley, PlanarFoot,
    PlanarFootParams, Sphere, Swarm, total_wrench,
};
use gaitgen::dynamics::Wrench;
use gaitgen::nalgebra::{Matrix3, Vector3};
use proptest::prelude::*;

const G: f64 = 9.81;

fn body_at(position: Vector3<f64>, velocity: Vector3<f64>) -> BodyState {
    BodyState {
        velocity,
        ..BodyState::at_rest(position)
    }
}

/// One RK4 step of a point mass (position, velocity) under `accel(position, velocity)`.
fn rk4(
    x: Vector3<f64>,
    v: Vector3<f64>,
    dt: f64,
    accel: impl Fn(Vector3<f64>, Vector3<f64>) -> Vector3<f64>,
) -> (Vector3<f64>, Vector3<f64>) {
    let a1 = accel(x, v);
    let (x2, v2) = (x + v * (dt / 2.0), v + a1 * (dt / 2.0));
    let a2 = accel(x2, v2);
    let (x3, v3) = (x + v2 * (dt / 2.0), v + a2 * (dt / 2.0));
    let a3 = accel(x3, v3);
    let (x4, v4) = (x + v3 * dt, v + a3 * dt);
    let a4 = accel(x4, v4);
    (
        x + (v + v2 * 2.0 + v3 * 2.0 + v4) * (dt / 6.0),
        v + (a1 + a2 * 2.0 + a3 * 2.0 + a4) * (dt / 6.0),
    )
}

fn ball(stiffness: f64, exponent: f64, dissipation: f64, radius: f64) -> Sphere {
    let normal = HuntCrossley::new(stiffness, exponent, dissipation).expect("valid");
    Sphere::new(Vector3::zeros(), radius, normal, Friction::Frictionless).expect("valid")
}

#[test]
fn a_dropped_sphere_comes_to_rest_carrying_its_weight_at_hertz_depth() {
    let (mass, radius) = (2.0, 0.05);
    let sphere = ball(1e6, 1.5, 5.0, radius);
    let ground = Ground::default();
    // Dropped from 1 mm above the ground; 1 s is tens of the contact's damping times.
    let (mut x, mut v) = (Vector3::new(0.0, 0.0, radius + 1e-3), Vector3::zeros());
    let accel = |x: Vector3<f64>, v: Vector3<f64>| {
        let c = sphere.contact(&body_at(x, v), &ground);
        c.force / mass - Vector3::new(0.0, 0.0, G)
    };
    for _ in 0..20_000 {
        (x, v) = rk4(x, v, 5e-5, accel);
    }
    let depth = radius - x.z;
    let expected = (mass * G / 1e6).powf(1.0 / 1.5);
    assert!(
        ((depth - expected) / expected).abs() < 1e-6,
        "{depth} vs {expected}"
    );
    assert!(v.norm() < 1e-6, "{v}");
    let c = sphere.contact(&body_at(x, v), &ground);
    assert!(
        (c.normal - mass * G).abs() < 1e-4 * mass * G,
        "{}",
        c.normal
    );
    assert_eq!(sphere.normal.rest_depth(mass * G), expected);
}

/// The exit speed of a Hunt-Crossley impact without gravity, exactly: along the impact
/// `m v dv/dd = -d^n (k + lambda v)` with `lambda = 3/2 alpha k`, so
/// `G(v) = v/lambda - k/lambda^2 ln(k + lambda v)` takes the same value at entry and exit
/// (the integral of `d^n` over the impact vanishes), whatever the mass and the exponent.
fn exit_speed(k: f64, alpha: f64, entry: f64) -> f64 {
    let lambda = 1.5 * alpha * k;
    let g = |v: f64| v / lambda - k / (lambda * lambda) * (k + lambda * v).ln();
    let target = g(entry);
    // G falls from +inf at v = -k/lambda to its least value at 0.
    let (mut lo, mut hi) = (-k / lambda * (1.0 - 1e-15), 0.0);
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if g(mid) > target {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    -0.5 * (lo + hi)
}

#[test]
fn the_restitution_of_an_impact_is_hunt_and_crossleys() {
    for (exponent, alpha, entry) in [(1.5, 0.3, 0.5), (1.0, 0.8, 0.3), (1.5, 0.05, 2.0)] {
        let (mass, radius, k) = (1.0, 0.05, 1e5);
        let sphere = ball(k, exponent, alpha, radius);
        let ground = Ground::default();
        let accel =
            |x: Vector3<f64>, v: Vector3<f64>| sphere.contact(&body_at(x, v), &ground).force / mass;
        let (mut x, mut v) = (
            Vector3::new(0.0, 0.0, radius),
            Vector3::new(0.0, 0.0, -entry),
        );
        let dt = 1e-6;
        let mut steps = 0;
        // Through the impact until the sphere leaves the ground.
        loop {
            let (x1, v1) = rk4(x, v, dt, accel);
            steps += 1;
            assert!(steps < 10_000_000, "no rebound");
            if steps > 10 && x1.z >= radius {
                // The speed where the sphere crosses the surface (linear in between).
                let t = (radius - x.z) / (x1.z - x.z);
                v = v + (v1 - v) * t;
                break;
            }
            (x, v) = (x1, v1);
        }
        let restitution = v.z / entry;
        let expected = exit_speed(k, alpha, entry) / entry;
        assert!(
            (restitution - expected).abs() < 1e-6,
            "n {exponent} alpha {alpha} v {entry}: {restitution} vs {expected}"
        );
        // And the low-speed rule of thumb, roughly.
        if alpha * entry < 0.2 {
            assert!(
                (restitution - (1.0 - alpha * entry)).abs() < 0.02,
                "{restitution}"
            );
        }
    }
}

#[test]
fn a_sphere_above_the_ground_feels_nothing_and_never_pulls() {
    let sphere = ball(1e5, 1.5, 2.0, 0.05);
    let ground = Ground { height: 0.1 };
    let above = sphere.contact(
        &body_at(Vector3::new(0.0, 0.0, 0.1501), Vector3::zeros()),
        &ground,
    );
    assert_eq!(above, Contact::none());
    // Leaving fast: the damping term would pull; the force is zero instead.
    let leaving = sphere.contact(
        &body_at(Vector3::new(0.0, 0.0, 0.149), Vector3::new(0.0, 0.0, 10.0)),
        &ground,
    );
    assert_eq!(leaving.normal, 0.0);
    assert!(leaving.in_contact());
    // The point is on the ground below the centre, the moment that of the force there.
    let c = sphere.contact(
        &body_at(Vector3::new(0.3, -0.2, 0.149), Vector3::zeros()),
        &ground,
    );
    assert_eq!(c.point, Vector3::new(0.3, -0.2, 0.1));
    let w = c.wrench();
    assert_eq!(w.moment, c.point.cross(&c.force));
}

#[test]
fn a_sphere_on_a_rotating_body_slips_with_its_lowest_point() {
    let normal = HuntCrossley::new(1e5, 1.5, 0.0).expect("valid");
    let friction = Friction::coulomb(0.5, 0.01).expect("valid");
    // A heel sphere 0.1 m behind the foot origin; the foot turns about X and moves forward.
    let sphere = Sphere::new(Vector3::new(0.0, -0.1, 0.0), 0.03, normal, friction).expect("valid");
    let body = BodyState {
        rotation: Matrix3::identity(),
        position: Vector3::new(0.0, 0.0, 0.029),
        velocity: Vector3::new(0.0, 1.0, 0.0),
        angular_velocity: Vector3::new(2.0, 0.0, 0.0),
    };
    let c = sphere.contact(&body, &Ground::default());
    // The lowest point is r = (0, -0.1, -0.03) from the origin and moves at
    // v + w x r = (0, 1 + 2 * 0.03, -2 * 0.1).
    assert!(
        (c.slip - Vector3::new(0.0, 1.06, -0.2)).norm() < 1e-12,
        "{}",
        c.slip
    );
    // Sliding fast: Coulomb's full force, backwards.
    assert!((c.force.y + 0.5 * c.normal).abs() < 1e-9 * c.normal);
    assert_eq!(c.force.x, 0.0);
}

#[test]
fn friction_laws_oppose_the_slip_within_their_limits() {
    let seed = Friction::seed();
    let normal = 800.0;
    for slip in [
        Vector3::new(0.3, -0.4, 0.7),
        Vector3::new(-1e-4, 0.0, 0.0),
        Vector3::new(0.0, 50.0, 0.0),
    ] {
        let f = seed.force(normal, &slip);
        let t = Vector3::new(slip.x, slip.y, 0.0);
        assert_eq!(f.z, 0.0);
        assert!(f.dot(&t) < 0.0, "{f} against {t}");
        assert!((f.normalize() + t.normalize()).norm() < 1e-12);
        let mu = 0.34 * (t.norm() / 0.034).atan();
        assert!((f.norm() - mu * normal).abs() < 1e-9 * normal);
        assert!(f.norm() < 0.34 * std::f64::consts::FRAC_PI_2 * normal);
    }
    assert_eq!(
        seed.force(normal, &Vector3::new(0.0, 0.0, -3.0)),
        Vector3::zeros()
    );
    assert_eq!(
        seed.force(0.0, &Vector3::new(1.0, 0.0, 0.0)),
        Vector3::zeros()
    );
    let coulomb = Friction::coulomb(0.6, 0.1).expect("valid");
    let half = coulomb.force(100.0, &Vector3::new(0.05, 0.0, 0.0));
    assert!((half.x + 30.0).abs() < 1e-12, "{half}");
    let full = coulomb.force(100.0, &Vector3::new(0.0, -7.0, 0.0));
    assert!((full.y - 60.0).abs() < 1e-12, "{full}");
}

/// A sphere resting on the ground, pushed sideways by `push` (N) for 0.5 s, with a bristle:
/// how far it went, and how fast it went after 0.25 s and at the end.
fn pushed(push: f64) -> (f64, f64, f64) {
    let (mass, radius) = (10.0, 0.05);
    let sphere = ball(1e6, 1.5, 0.0, radius);
    let bristle = Bristle::new(1e5, 600.0, 0.5).expect("valid");
    let ground = Ground::default();
    let depth = sphere.normal.rest_depth(mass * G);
    let mut state = BristleState::default();
    // Held at its rest depth: only the sideways motion is integrated.
    let (mut y, mut vy) = (0.0, 0.0);
    let dt = 1e-5;
    let contact = |y: f64, vy: f64| {
        let b = body_at(
            Vector3::new(0.0, y, radius - depth),
            Vector3::new(0.0, vy, 0.0),
        );
        sphere.contact(&b, &ground)
    };
    let mut halfway = 0.0;
    for step in 0..50_000 {
        if step == 25_000 {
            halfway = vy;
        }
        let accel = |y: f64, vy: f64| {
            let c = bristle.apply(&state, &contact(y, vy));
            (push + c.force.y) / mass
        };
        // Semi-implicit Euler with the state held over the step.
        vy += accel(y, vy) * dt;
        y += vy * dt;
        bristle.update(&mut state, &contact(y, vy));
    }
    (y, halfway, vy)
}

#[test]
fn a_bristle_holds_below_the_friction_limit_and_slides_above_it() {
    // Limit: 0.5 * 98.1 N.
    let (y, _, v) = pushed(30.0);
    assert!(
        (y - 30.0 / 1e5).abs() < 1e-8,
        "stuck at the spring's stretch: {y}"
    );
    assert!(v.abs() < 1e-8, "{v}");
    let (y, halfway, v) = pushed(60.0);
    // Sliding: accelerated by what the limit leaves, (60 - 49.05) / 10 m/s^2.
    let a = (60.0 - 0.5 * 10.0 * G) / 10.0;
    assert!(
        ((v - halfway) / 0.25 - a).abs() < 1e-3 * a,
        "{} vs {a}",
        (v - halfway) / 0.25
    );
    assert!(y > a * 0.125, "{y}");
}

fn flat_foot(height: f64) -> PlanarFoot {
    // A flat sole 0.25 m long, from 0.05 m behind the ankle, `height` below it.
    PlanarFoot::new(&[-height; 10], -0.05, 0.2, PlanarFootParams::seed()).expect("valid")
}

#[test]
fn a_flat_sole_in_the_ground_has_the_rectangles_area_and_centroid() {
    let foot = flat_foot(0.06);
    let ground = Ground::default();
    let sunk = 0.004;
    let body = body_at(Vector3::new(0.1, 1.0, 0.06 - sunk), Vector3::zeros());
    let (area, centroid) = foot.penetration(&body, &ground).expect("in contact");
    assert!((area - 0.25 * sunk).abs() < 1e-15, "{area}");
    assert!(
        (centroid - Vector3::new(0.1, 1.075, -sunk / 2.0)).norm() < 1e-15,
        "{centroid}"
    );
    let c = foot.contact(&body, &ground);
    let expected = 1e5 * (0.25 * sunk).powf(0.79);
    assert!((c.normal - expected).abs() < 1e-9 * expected);
    assert_eq!(c.force, Vector3::new(0.0, 0.0, c.normal));
    assert!((c.penetration - sunk).abs() < 1e-15);
    // Sinking at 0.1 m/s adds a_h A v; moving forward brings friction backwards.
    let moving = body_at(body.position, Vector3::new(0.0, 0.5, -0.1));
    let c = foot.contact(&moving, &ground);
    let damped = expected + 2e6 * 0.25 * sunk * 0.1;
    assert!((c.normal - damped).abs() < 1e-9 * damped);
    let mu = 0.34 * (0.5f64 / 0.034).atan();
    assert!((c.force.y + mu * damped).abs() < 1e-9 * damped);
    let w = total_wrench(&[c, c]);
    assert!((w.moment - c.point.cross(&c.force) * 2.0).norm() < 1e-9);
}

#[test]
fn a_tilted_sole_touching_at_the_heel_has_the_triangles_area_and_centroid() {
    let foot = flat_foot(0.0);
    let ground = Ground::default();
    // Toe up by a small angle about X; the heel 2 mm into the ground.
    let angle: f64 = 0.1;
    let (s, c) = angle.sin_cos();
    let rotation = Matrix3::new(1.0, 0.0, 0.0, 0.0, c, -s, 0.0, s, c);
    let heel_local = Vector3::new(0.0, -0.05, 0.0);
    let depth = 0.002;
    let position = Vector3::new(0.0, 0.0, -depth) - rotation * heel_local;
    let body = BodyState {
        rotation,
        ..BodyState::at_rest(position)
    };
    let (area, centroid) = foot.penetration(&body, &ground).expect("in contact");
    // The triangle of the ground, the sole and the vertical at the heel: legs `depth` and
    // `depth / tan(angle)`.
    let base = depth / angle.tan();
    assert!((area - 0.5 * depth * base).abs() < 1e-15, "{area}");
    let heel = body.point(&heel_local);
    assert!((centroid.y - (heel.y + base / 3.0)).abs() < 1e-12);
    assert!((centroid.z + depth / 3.0).abs() < 1e-12);
}

#[test]
fn a_curved_sole_integrates_as_a_fine_sum_does() {
    let heights = [
        -0.02, -0.045, -0.055, -0.06, -0.06, -0.058, -0.055, -0.05, -0.045, -0.03,
    ];
    let foot = PlanarFoot::with_segments(&heights, -0.06, 0.18, PlanarFootParams::seed(), 4000)
        .expect("valid");
    let coarse = PlanarFoot::new(&heights, -0.06, 0.18, PlanarFootParams::seed()).expect("valid");
    let ground = Ground::default();
    let angle: f64 = -0.05;
    let (s, c) = angle.sin_cos();
    let rotation = Matrix3::new(1.0, 0.0, 0.0, 0.0, c, -s, 0.0, s, c);
    let body = BodyState {
        rotation,
        ..BodyState::at_rest(Vector3::new(0.0, 0.3, 0.057))
    };
    let (area, centroid) = foot.penetration(&body, &ground).expect("in contact");
    // A midpoint sum over the world Y axis of the depth below the sole's vertices, read off
    // the fine polyline by a search of its own.
    let sole: Vec<Vector3<f64>> = foot.sole().iter().map(|p| body.point(p)).collect();
    let (y0, y1) = (sole[0].y, sole[sole.len() - 1].y);
    let n = 200_000;
    let (mut a, mut ay) = (0.0, 0.0);
    let mut k = 0;
    for i in 0..n {
        let y = y0 + (y1 - y0) * (i as f64 + 0.5) / n as f64;
        while sole[k + 1].y < y {
            k += 1;
        }
        let t = (y - sole[k].y) / (sole[k + 1].y - sole[k].y);
        let z = sole[k].z + (sole[k + 1].z - sole[k].z) * t;
        let e = (-z).max(0.0);
        let dy = (y1 - y0) / n as f64;
        a += e * dy;
        ay += e * y * dy;
    }
    assert!(((area - a) / a).abs() < 1e-6, "{area} vs {a}");
    assert!(
        (centroid.y - ay / a).abs() < 1e-6,
        "{} vs {}",
        centroid.y,
        ay / a
    );
    // The default 64 pieces are within 0.2 % of 4000, and the error falls as the square of
    // the pieces' length.
    let (coarse_area, _) = coarse.penetration(&body, &ground).expect("in contact");
    let finer = PlanarFoot::with_segments(&heights, -0.06, 0.18, PlanarFootParams::seed(), 128)
        .expect("valid");
    let (finer_area, _) = finer.penetration(&body, &ground).expect("in contact");
    let (e64, e128) = (
        (coarse_area - area).abs() / area,
        (finer_area - area).abs() / area,
    );
    assert!(e64 < 2e-3, "{coarse_area} vs {area}");
    assert!(e128 < e64 / 3.0 && e128 > e64 / 5.0, "{e64} then {e128}");
}

#[test]
fn parameters_out_of_range_are_errors_naming_them() {
    let e = HuntCrossley::new(-1.0, 1.5, 0.1).expect_err("negative stiffness");
    assert_eq!(e.parameter, "stiffness");
    assert!(e.to_string().contains("`stiffness` is -1"), "{e}");
    assert_eq!(
        HuntCrossley::new(1.0, f64::NAN, 0.1)
            .expect_err("nan")
            .parameter,
        "exponent"
    );
    let n = HuntCrossley::new(1.0, 1.5, 0.1).expect("valid");
    let e = Sphere::new(
        Vector3::new(0.0, f64::INFINITY, 0.0),
        0.1,
        n,
        Friction::Frictionless,
    )
    .expect_err("infinite centre");
    assert_eq!(e.parameter, "centre");
    assert_eq!(
        Friction::arctangent(0.3, 0.0)
            .expect_err("zero v_s")
            .parameter,
        "v_s"
    );
    assert_eq!(
        Bristle::new(0.0, 1.0, 0.5)
            .expect_err("zero stiffness")
            .parameter,
        "stiffness"
    );
    let p = PlanarFootParams::seed();
    assert_eq!(
        PlanarFoot::new(&[0.0], 0.0, 0.1, p)
            .expect_err("one")
            .parameter,
        "heights"
    );
    assert_eq!(
        PlanarFoot::new(&[0.0, 0.0], 0.1, 0.1, p)
            .expect_err("empty")
            .parameter,
        "toe"
    );
    assert_eq!(
        PlanarFoot::new(&[0.0, f64::NAN], 0.0, 0.1, p)
            .expect_err("nan")
            .parameter,
        "heights"
    );
    assert_eq!(
        PlanarFoot::with_segments(&[0.0, 0.0], 0.0, 0.1, p, 0)
            .expect_err("none")
            .parameter,
        "segments"
    );
    let bad = PlanarFootParams {
        damping: -1.0,
        ..PlanarFootParams::seed()
    };
    assert_eq!(
        PlanarFoot::new(&[0.0, 0.0], 0.0, 0.1, bad)
            .expect_err("damping")
            .parameter,
        "damping"
    );
}

fn vector(range: f64) -> impl Strategy<Value = Vector3<f64>> {
    prop::array::uniform3(-range..range).prop_map(Vector3::from)
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(300))]
    /// Any finite state within a kilometre and a kilometre per second gives finite forces.
    #[test]
    fn every_state_gives_a_finite_contact(
        position in vector(1e3), velocity in vector(1e3), omega in vector(1e3),
        axis in vector(1.0), angle in -10.0f64..10.0,
    ) {
        let rotation = gaitgen::nalgebra::Rotation3::from_scaled_axis(axis.normalize() * angle);
        let rotation = if axis.norm() > 1e-6 { *rotation.matrix() } else { Matrix3::identity() };
        let body = BodyState { rotation, position, velocity, angular_velocity: omega };
        let ground = Ground::default();
        let foot = PlanarFoot::new(&[-0.05, -0.06, -0.05], -0.05, 0.2, PlanarFootParams::seed()).expect("valid");
        let sphere = ball(1e6, 1.5, 1.0, 0.03);
        for c in [foot.contact(&body, &ground), sphere.contact(&body, &ground)] {
            prop_assert!(c.force.iter().all(|x| x.is_finite()), "{:?}", c);
            prop_assert!(c.point.iter().all(|x| x.is_finite()), "{:?}", c);
            prop_assert!(c.normal >= 0.0);
        }
    }
}

/// A stance of 0.6 s: the foot rolls from heel strike (toe up 0.3 rad) to push-off (toe down
/// 0.5 rad) while the ankle moves forward, its lowest sole point `depth` into the ground.
fn stance(foot: &PlanarFoot, frames: usize, depth: f64) -> Vec<gaitgen::contact::FootFrame> {
    let angle = |t: f64| 0.3 - 0.8 * t / 0.6;
    let rotation = |a: f64| {
        let (s, c) = a.sin_cos();
        Matrix3::new(1.0, 0.0, 0.0, 0.0, c, -s, 0.0, s, c)
    };
    let position = |t: f64| {
        let r = rotation(angle(t));
        let lowest = foot
            .sole()
            .iter()
            .map(|p| (r * p).z)
            .fold(f64::INFINITY, f64::min);
        Vector3::new(0.0, 0.2 * t, -lowest - depth)
    };
    (0..frames)
        .map(|i| {
            let t = 0.6 * i as f64 / (frames - 1) as f64;
            let h = 1e-6;
            let state = BodyState {
                rotation: rotation(angle(t)),
                position: position(t),
                velocity: (position(t + h) - position(t - h)) / (2.0 * h),
                angular_velocity: Vector3::new(-0.8 / 0.6, 0.0, 0.0),
            };
            let reaction = foot.contact(&state, &Ground::default()).wrench();
            gaitgen::contact::FootFrame { state, reaction }
        })
        .collect()
}

#[test]
fn a_sole_fitted_to_a_stance_reproduces_its_reactions() {
    use gaitgen::contact::{SoleFit, fit_planar_sole, reaction_errors};
    let truth = [
        -0.035, -0.055, -0.062, -0.064, -0.063, -0.061, -0.058, -0.055, -0.05, -0.04,
    ];
    let fit = SoleFit {
        swarm: Swarm {
            particles: 20,
            iterations: 100,
            ..Swarm::default()
        },
        ..SoleFit::default()
    };
    let foot = PlanarFoot::new(&truth, fit.heel, fit.toe, fit.params).expect("valid");
    let frames = stance(&foot, 20, 0.004);
    let mean_normal = frames.iter().map(|f| f.reaction.force.z).sum::<f64>() / 20.0;
    assert!(mean_normal > 100.0, "{mean_normal}");
    // A flat sole at the middle of the search range reproduces the reactions badly.
    let flat = PlanarFoot::new(&[-0.06; 10], fit.heel, fit.toe, fit.params).expect("valid");
    let before = reaction_errors(&flat, &frames, &Ground::default());
    let fitted = fit_planar_sole(&frames, &Ground::default(), &fit).expect("fits");
    let after = fitted.errors;
    eprintln!(
        "flat {before:?}\nfitted {after:?}\nheights {:?}",
        fitted.heights
    );
    assert!(
        after.normal < 0.2 * mean_normal,
        "{after:?} against {mean_normal} N"
    );
    assert!(
        after.normal < 0.15 * before.normal,
        "{after:?} vs {before:?}"
    );
    assert!(
        after.tangential < 0.15 * before.tangential,
        "{after:?} vs {before:?}"
    );
    assert!(
        after.moment < 0.05 * before.moment,
        "{after:?} vs {before:?}"
    );
    let cost = |e: gaitgen::contact::ReactionErrors| {
        e.normal.powi(2) + e.tangential.powi(2) + (100.0 * e.moment).powi(2)
    };
    assert!((fitted.cost - cost(after)).abs() < 1e-9 * fitted.cost);
}

#[test]
fn a_fit_refuses_bad_settings_and_frames() {
    use gaitgen::contact::{FitError, SoleFit, fit_planar_sole};
    let fit = SoleFit::default();
    let foot = PlanarFoot::new(&[-0.06; 10], fit.heel, fit.toe, fit.params).expect("valid");
    let mut frames = stance(&foot, 5, 0.003);
    assert!(matches!(
        fit_planar_sole(&[], &Ground::default(), &fit),
        Err(FitError::Setting(e)) if e.parameter == "frames"
    ));
    let inverted = SoleFit {
        highest: -0.2,
        ..SoleFit::default()
    };
    assert!(matches!(
        fit_planar_sole(&frames, &Ground::default(), &inverted),
        Err(FitError::Setting(e)) if e.parameter == "highest"
    ));
    let none = SoleFit {
        swarm: Swarm {
            particles: 0,
            ..Swarm::default()
        },
        ..SoleFit::default()
    };
    assert!(matches!(
        fit_planar_sole(&frames, &Ground::default(), &none),
        Err(FitError::Setting(e)) if e.parameter == "particles"
    ));
    // The same seed, the same fit.
    let short = SoleFit {
        swarm: Swarm {
            particles: 4,
            iterations: 3,
            ..Swarm::default()
        },
        ..SoleFit::default()
    };
    let once = fit_planar_sole(&frames, &Ground::default(), &short).expect("fits");
    let again = fit_planar_sole(&frames, &Ground::default(), &short).expect("fits");
    assert_eq!(once.heights, again.heights);
    frames[3].reaction.force.y = f64::NAN;
    let e = fit_planar_sole(&frames, &Ground::default(), &fit).expect_err("nan");
    assert_eq!(e, FitError::Frame(3));
    assert!(e.to_string().contains("frame 3"), "{e}");
}

/// Three spheres (two at the heel, one under the forefoot) and 24 states of a foot rolling
/// forward over them (heel, flat, forefoot), sinking 3 mm under the lowest sphere, moving
/// forward and a little sideways, `side` metres to the right.
fn rolling_foot(side: f64) -> (Vec<Sphere>, Vec<BodyState>) {
    let normal = HuntCrossley::new(2e6, 1.5, 1.0).expect("valid");
    let at = |x: f64, y: f64, z: f64, r: f64| {
        Sphere::new(Vector3::new(x, y, z), r, normal, Friction::seed()).expect("valid")
    };
    let truth = vec![
        at(0.02, -0.04, -0.05, 0.02),
        at(-0.02, -0.04, -0.05, 0.02),
        at(0.0, 0.15, -0.06, 0.015),
    ];
    let states = (0..24)
        .map(|i| {
            let t = i as f64 / 23.0;
            let angle: f64 = 0.25 - 0.6 * t;
            let (s, c) = angle.sin_cos();
            let rotation = Matrix3::new(1.0, 0.0, 0.0, 0.0, c, -s, 0.0, s, c);
            let lowest = truth
                .iter()
                .map(|b| (rotation * b.centre).z - b.radius)
                .fold(f64::INFINITY, f64::min);
            BodyState {
                rotation,
                position: Vector3::new(side + 0.01 * t, 0.15 * t, -lowest - 0.003),
                velocity: Vector3::new(0.01, 0.15, 0.02),
                angular_velocity: Vector3::new(-0.6, 0.0, 0.0),
            }
        })
        .collect();
    (truth, states)
}

fn spheres_wrench(spheres: &[Sphere], state: &BodyState) -> Wrench<f64> {
    let contacts: Vec<Contact> = spheres
        .iter()
        .map(|b| b.contact(state, &Ground::default()))
        .collect();
    total_wrench(&contacts)
}

#[test]
fn spheres_fitted_to_a_stance_reproduce_its_reactions() {
    use gaitgen::contact::{FootFrame, SphereFit, fit_spheres, sphere_errors};
    let ground = Ground::default();
    let (truth, states) = rolling_foot(0.0);
    let frames: Vec<FootFrame> = states
        .into_iter()
        .map(|state| FootFrame {
            state,
            reaction: spheres_wrench(&truth, &state),
        })
        .collect();
    let mean_normal = frames.iter().map(|f| f.reaction.force.z).sum::<f64>() / 24.0;
    assert!(mean_normal > 100.0, "{mean_normal}");
    let fit = SphereFit {
        spheres: 3,
        swarm: Swarm {
            particles: 30,
            iterations: 150,
            ..Swarm::default()
        },
        ..SphereFit::default()
    };
    // Spheres at the middle of the search box, for scale.
    let middle: Vec<Sphere> = (0..3)
        .map(|_| {
            let n = HuntCrossley::new(1e6, 1.5, 2.5).expect("valid");
            Sphere::new(Vector3::new(0.0, 0.06, -0.04), 0.0275, n, Friction::seed()).expect("valid")
        })
        .collect();
    let before = sphere_errors(&middle, &frames, &ground);
    let fitted = fit_spheres(&frames, &ground, &fit).expect("fits");
    let after = fitted.errors;
    eprintln!(
        "mean normal {mean_normal} N\nmiddle {before:?}\nfitted {after:?}\nspheres {:?}",
        fitted.spheres
    );
    assert!(
        after.normal < 0.2 * mean_normal,
        "{after:?} against {mean_normal} N"
    );
    assert!(
        after.normal < 0.2 * before.normal,
        "{after:?} vs {before:?}"
    );
    assert!(
        after.moment < 0.2 * before.moment,
        "{after:?} vs {before:?}"
    );
    assert_eq!(fitted.spheres.len(), 3);
}

/// One set of spheres fitted to two feet and their summed reaction (the pre-process of
/// `gaitgen track --contact spheres`): both feet carry the same three spheres, the one foot
/// rolling 0.2 m to the right of the other and half a cycle behind it; the fit reproduces the
/// whole reaction to a fifth of the normal force's error of spheres in the middle of the
/// search box (the swarm stops short of the exact spheres), and its reported errors are those
/// of its spheres.
#[test]
fn spheres_fitted_to_two_feet_reproduce_their_whole_reaction() {
    use gaitgen::contact::{FeetFrame, SphereFit, fit_feet_spheres, total_sphere_errors};
    let ground = Ground::default();
    let (truth, right) = rolling_foot(0.1);
    let (_, left) = rolling_foot(-0.1);
    let frames: Vec<FeetFrame> = (0..right.len())
        .map(|i| {
            let states = vec![right[i], left[(i + 12) % left.len()]];
            let reaction = states.iter().fold(Wrench::zero(), |w, s| {
                let c = spheres_wrench(&truth, s);
                Wrench {
                    force: w.force + c.force,
                    moment: w.moment + c.moment,
                }
            });
            FeetFrame { states, reaction }
        })
        .collect();
    let mean_normal = frames.iter().map(|f| f.reaction.force.z).sum::<f64>() / 24.0;
    let fit = SphereFit {
        spheres: 3,
        swarm: Swarm {
            particles: 30,
            iterations: 150,
            ..Swarm::default()
        },
        ..SphereFit::default()
    };
    let fitted = fit_feet_spheres(&frames, &ground, &fit).expect("fits");
    let again = total_sphere_errors(&fitted.spheres, &frames, &ground);
    assert_eq!(fitted.errors, again);
    // The truth itself has no error; the middle of the box, for scale, a large one.
    let exact = total_sphere_errors(&truth, &frames, &ground);
    assert!(exact.normal < 1e-9 && exact.moment < 1e-9, "{exact:?}");
    let middle: Vec<Sphere> = (0..3)
        .map(|_| {
            let n = HuntCrossley::new(1e6, 1.5, 2.5).expect("valid");
            Sphere::new(Vector3::new(0.0, 0.06, -0.04), 0.0275, n, Friction::seed()).expect("valid")
        })
        .collect();
    let before = total_sphere_errors(&middle, &frames, &ground);
    eprintln!(
        "mean normal {mean_normal} N\nmiddle {before:?}\nfitted {:?}",
        fitted.errors
    );
    assert!(
        fitted.errors.normal < 0.2 * mean_normal,
        "{:?}",
        fitted.errors
    );
    assert!(
        fitted.errors.normal < 0.2 * before.normal,
        "{:?} vs {before:?}",
        fitted.errors
    );
    // The moments are about the feet's mid-point, 0.1 m from each: a force error there
    // carries a moment error with it.
    assert!(
        fitted.errors.tangential < 0.3 * before.tangential,
        "{:?} vs {before:?}",
        fitted.errors
    );
    assert!(
        fitted.errors.moment < 0.5 * before.moment,
        "{:?} vs {before:?}",
        fitted.errors
    );
}
