//! The distributed method (`--method distributed`): the external loads are those the motion
//! needs, shared between the feet as measured.
//!
//! At each frame the floating phase is run without loads: its base's six generalised forces
//! are then what the ground must supply. They depend linearly on an external wrench `W`
//! (ground frame, moment about the origin; applied to any one segment, the base feels all of
//! it): `r(W) = r(0) - B W`, with the columns of `B` found from unit wrenches (six more
//! solves), so the total external wrench the motion needs is `W* = B⁻¹ r(0)`. It is shared
//! between the force sets whose measured vertical force exceeds 20 N, in the proportion `s_i`
//! of their measured vertical forces: force `s_i F*`; centre of pressure (on the ground plane
//! z = 0) the measured one moved by a correction `d` common to all sets, such that the shares'
//! moments add up to `M*`: `d` = (centre of pressure of `W*`) − `Σ s_i c_i`; free moment
//! `s_i T`, `T` the free moment of `W*` about its centre of pressure. With one set loaded
//! (single stance) it takes all of `W*`. With none (flight, or no foot on a plate) no load is
//! applied and the residuals stay. The residuals of the distributed loads vanish by
//! construction; the summary reports the correction `|d|` and how far the shared forces are
//! from the measured ones. For a model in OpenSim's frame (Y up, an imported model) the same
//! rule runs on the vectors seen in gaitgen's axes, so "vertical" is the model's Y and the
//! ground plane its y = 0.

use super::Frame;
use super::loads::LoadSeries;
use crate::dynamics::Wrench;
use crate::nalgebra::{Matrix6, Vector3, Vector6};

/// The vertical force (N) above which a set counts as loaded.
pub const LOADED: f64 = 20.0;

/// The total external wrench `W*` with `r(W*) = 0`, from the residuals without loads `r0` and
/// with each unit wrench `r_unit[k]` (force along X, Y, Z, then moment about X, Y, Z).
pub fn total_wrench(r0: [f64; 6], r_unit: [[f64; 6]; 6]) -> Option<Wrench<f64>> {
    let b = Matrix6::from_fn(|i, k| r0[i] - r_unit[k][i]);
    let w = b.lu().solve(&Vector6::from_column_slice(&r0))?;
    w.iter().all(|x| x.is_finite()).then(|| Wrench {
        force: Vector3::new(w[0], w[1], w[2]),
        moment: Vector3::new(w[3], w[4], w[5]),
    })
}

/// What sharing did at a frame.
#[derive(Clone, Copy, Debug, Default)]
pub struct Sharing {
    /// The common correction of the centres of pressure (m); `None` when nothing was loaded.
    pub correction: Option<[f64; 2]>,
    /// The largest |shared force − measured force| of a set (N).
    pub force_change: f64,
}

/// The wrench of each set at frame `f` (in the order of `series`) sharing `total`; the
/// vectors are in the model's ground frame `frame` ([`super::model_frame`]).
pub fn share(
    total: &Wrench<f64>,
    series: &[LoadSeries],
    f: usize,
    frame: Frame,
) -> (Vec<Wrench<f64>>, Sharing) {
    // In gaitgen's axes (Z up); a proper rotation, so cross products are kept.
    let view = |v: Vector3<f64>| Vector3::from(frame.to_gaitgen([v.x, v.y, v.z]));
    let back = |v: Vector3<f64>| Vector3::from(frame.from_gaitgen([v.x, v.y, v.z]));
    let at = |s: &LoadSeries| {
        let force = Vector3::new(s.force[0][f], s.force[1][f], s.force[2][f]);
        let moment = Vector3::new(s.moment[0][f], s.moment[1][f], s.moment[2][f]);
        (view(force), view(moment))
    };
    let fz: Vec<f64> = series.iter().map(|s| at(s).0.z).collect();
    let loaded: f64 = fz.iter().filter(|&&z| z > LOADED).sum();
    let (big_f, big_m) = (view(total.force), view(total.moment));
    if loaded <= 0.0 || big_f.z.abs() <= 1e-9 {
        return (vec![Wrench::zero(); series.len()], Sharing::default());
    }
    let shares: Vec<f64> = fz
        .iter()
        .map(|&z| if z > LOADED { z / loaded } else { 0.0 })
        .collect();
    // The measured centres of pressure on z = 0, and their mean weighted by the shares.
    let mut mean = [0.0; 2];
    let cops: Vec<[f64; 2]> = series
        .iter()
        .zip(&shares)
        .map(|(s, &k)| {
            if k == 0.0 {
                return [0.0; 2];
            }
            let (force, moment) = at(s);
            let c = [-moment.y / force.z, moment.x / force.z];
            mean[0] += k * c[0];
            mean[1] += k * c[1];
            c
        })
        .collect();
    let cop = [-big_m.y / big_f.z, big_m.x / big_f.z];
    let d = [cop[0] - mean[0], cop[1] - mean[1]];
    let free = big_m.z - (cop[0] * big_f.y - cop[1] * big_f.x);
    let mut change = 0.0f64;
    let wrenches = series
        .iter()
        .zip(&shares)
        .zip(&cops)
        .map(|((s, &k), c)| {
            if k == 0.0 {
                return Wrench::zero();
            }
            let force = big_f * k;
            change = change.max((force - at(s).0).norm());
            let p = Vector3::new(c[0] + d[0], c[1] + d[1], 0.0);
            Wrench {
                force: back(force),
                moment: back(p.cross(&force) + Vector3::new(0.0, 0.0, k * free)),
            }
        })
        .collect();
    (
        wrenches,
        Sharing {
            correction: Some(d),
            force_change: change,
        },
    )
}
