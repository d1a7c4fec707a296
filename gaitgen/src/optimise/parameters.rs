//! The decision variables of a gait optimisation: the free Fourier coefficients of a cycle, as
//! one flat vector.
//!
//! Per series of the cycle file (its DOFs in file order, then its ground angles), the constant,
//! the cosine coefficients and the sine coefficients of each harmonic: `a0, a1..aN, b1..bN`,
//! less the harmonics a midline DOF of a symmetric cycle cannot have (they stay zero). One
//! series can drive two tracks (a symmetric cycle's right and left side); its gradient is the
//! sum of theirs.

use crate::cycle::gradient::{MotionGradient, SeriesGradient};
use crate::cycle::motion::{midline_keeps, mirror_sign, other_side};
use crate::cycle::{Cycle, Fourier, Motion};
use crate::model::Model;

/// A track of a motion: a model DOF's or a foot's ground angle (0 right, 1 left).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum TrackRef {
    Dof(usize),
    Ground(usize),
}

/// One series of the cycle file and the tracks it drives.
#[derive(Clone, Debug, PartialEq)]
struct Entry {
    name: String,
    ground: bool,
    /// Index into `Cycle::dofs` or `Cycle::ground_angles`.
    index: usize,
    tracks: Vec<TrackRef>,
    order: usize,
    /// Per coefficient `a0, a1..aN, b1..bN`: whether it is free.
    free: Vec<bool>,
}

/// The free coefficients of a cycle bound to a model.
#[derive(Clone, Debug, PartialEq)]
pub struct Parameters {
    entries: Vec<Entry>,
    len: usize,
}

fn coefficient(f: &Fourier, c: usize) -> f64 {
    let n = f.order();
    match c {
        0 => f.a0,
        c if c <= n => f.a[c - 1],
        c => f.b[c - n - 1],
    }
}

fn coefficient_mut(f: &mut Fourier, c: usize) -> &mut f64 {
    let n = f.order();
    match c {
        0 => &mut f.a0,
        c if c <= n => &mut f.a[c - 1],
        c => &mut f.b[c - n - 1],
    }
}

fn gradient_of(g: &SeriesGradient, c: usize) -> f64 {
    let n = g.a.len();
    match c {
        0 => g.a0,
        c if c <= n => g.a[c - 1],
        c => g.b[c - n - 1],
    }
}

impl Parameters {
    /// The free coefficients of `cycle` on `model`, for the motion [`Motion::bind`] makes of
    /// them (series of DOFs the model lacks are left out).
    pub fn new(cycle: &Cycle, model: &Model) -> Parameters {
        let mut entries = Vec::new();
        for (index, (name, series)) in cycle.dofs.iter().enumerate() {
            let Some(d) = model.dof_id(name) else {
                continue;
            };
            let partner = other_side(name).and_then(|o| model.dof_id(&o));
            let mut tracks = vec![TrackRef::Dof(d)];
            if cycle.symmetric
                && let Some(p) = partner
            {
                tracks.push(TrackRef::Dof(p));
            }
            let order = series.order();
            let sign = mirror_sign(model, d);
            let midline = cycle.symmetric && partner.is_none();
            let free = (0..=2 * order)
                .map(|c| {
                    let k = if c > order { c - order } else { c };
                    !midline || midline_keeps(sign, k)
                })
                .collect();
            entries.push(Entry {
                name: name.clone(),
                ground: false,
                index,
                tracks,
                order,
                free,
            });
        }
        for (index, (name, series)) in cycle.ground_angles.iter().enumerate() {
            let side = usize::from(*name != cycle.right_foot);
            let mut tracks = vec![TrackRef::Ground(side)];
            if cycle.symmetric {
                tracks.push(TrackRef::Ground(1));
            }
            let order = series.order();
            entries.push(Entry {
                name: name.clone(),
                ground: true,
                index,
                tracks,
                order,
                free: vec![true; 2 * order + 1],
            });
        }
        let len = entries
            .iter()
            .map(|e| e.free.iter().filter(|&&f| f).count())
            .sum();
        Parameters { entries, len }
    }

    /// The number of free coefficients.
    pub fn len(&self) -> usize {
        self.len
    }

    pub fn is_empty(&self) -> bool {
        self.len == 0
    }

    /// Their names: `right_hip_x.a0`, `right_hip_x.b3`, `ground.right_foot.a1` ...
    pub fn names(&self) -> Vec<String> {
        let mut names = Vec::with_capacity(self.len);
        for e in &self.entries {
            let stem = if e.ground {
                format!("ground.{}", e.name)
            } else {
                e.name.clone()
            };
            for (c, _) in e.free.iter().enumerate().filter(|(_, f)| **f) {
                names.push(match c {
                    0 => format!("{stem}.a0"),
                    c if c <= e.order => format!("{stem}.a{c}"),
                    c => format!("{stem}.b{}", c - e.order),
                });
            }
        }
        names
    }

    fn track(motion: &Motion, t: TrackRef) -> Option<&Fourier> {
        match t {
            TrackRef::Dof(d) => motion.dofs.get(d)?.as_ref().map(|t| &t.series),
            TrackRef::Ground(s) => motion.ground.get(s).map(|t| &t.series),
        }
    }

    /// The free coefficients of `motion` (from the first track of each series).
    pub fn values(&self, motion: &Motion) -> Vec<f64> {
        let mut x = Vec::with_capacity(self.len);
        for e in &self.entries {
            let f = Self::track(motion, e.tracks[0]);
            for (c, _) in e.free.iter().enumerate().filter(|(_, f)| **f) {
                x.push(f.map_or(f64::NAN, |f| coefficient(f, c)));
            }
        }
        x
    }

    /// Writes `x` into every track of `motion` it drives.
    pub fn apply(&self, x: &[f64], motion: &mut Motion) {
        let mut k = 0;
        for e in &self.entries {
            for (c, _) in e.free.iter().enumerate().filter(|(_, f)| **f) {
                let v = x.get(k).copied().unwrap_or(f64::NAN);
                k += 1;
                for &t in &e.tracks {
                    let series = match t {
                        TrackRef::Dof(d) => motion
                            .dofs
                            .get_mut(d)
                            .and_then(|t| t.as_mut())
                            .map(|t| &mut t.series),
                        TrackRef::Ground(s) => motion.ground.get_mut(s).map(|t| &mut t.series),
                    };
                    if let Some(f) = series.filter(|f| f.order() == e.order) {
                        *coefficient_mut(f, c) = v;
                    }
                }
            }
        }
    }

    /// The gradient with respect to `x` from the gradient with respect to every track.
    pub fn gradient(&self, grad: &MotionGradient, out: &mut [f64]) {
        let mut k = 0;
        for e in &self.entries {
            for (c, _) in e.free.iter().enumerate().filter(|(_, f)| **f) {
                let mut sum = 0.0;
                for &t in &e.tracks {
                    let g = match t {
                        TrackRef::Dof(d) => grad.dofs.get(d).and_then(|g| g.as_ref()),
                        TrackRef::Ground(s) => grad.ground.get(s),
                    };
                    if let Some(g) = g.filter(|g| g.a.len() == e.order) {
                        sum += gradient_of(g, c);
                    }
                }
                if let Some(slot) = out.get_mut(k) {
                    *slot = sum;
                }
                k += 1;
            }
        }
    }

    /// `cycle` with the coefficients of `x` (to save a result as a cycle file).
    pub fn cycle(&self, x: &[f64], cycle: &Cycle) -> Cycle {
        let mut out = cycle.clone();
        let mut k = 0;
        for e in &self.entries {
            let list = if e.ground {
                &mut out.ground_angles
            } else {
                &mut out.dofs
            };
            let Some((_, series)) = list.get_mut(e.index) else {
                continue;
            };
            for (c, _) in e.free.iter().enumerate().filter(|(_, f)| **f) {
                let v = x.get(k).copied().unwrap_or(f64::NAN);
                k += 1;
                match c {
                    0 => series.a0 = v,
                    c if c <= e.order => series.a[c - 1] = v,
                    c => series.b[c - e.order - 1] = v,
                }
            }
        }
        out
    }
}
