//! Force platforms: the `FORCE_PLATFORM` group, and the ground reaction (force, centre of
//! pressure, free moment) of each plate in the lab frame.
//!
//! Conventions, all explicit:
//!
//! * **Plate frame** from `CORNERS` (four corners, lab frame, numbered by the plate's quadrants
//!   +x+y, −x+y, −x−y, +x−y): x along corner 1 − corner 2, y along corner 1 − corner 4 (made
//!   orthogonal to x), z = x × y. For the usual corner order z points *down*, into the plate.
//!   The plate's surface centre is the mean of the corners.
//! * **`ORIGIN`** (plate frame, point units): taken as the vector between the transducer
//!   origin and the surface centre, with the sign chosen so that the surface lies on the plate
//!   frame's −z side of the transducer: r = ORIGIN if its z ≤ 0, else −ORIGIN (Vicon writes
//!   z > 0, the C3D/AMTI documents z < 0; this rule, the same as ezc3d's, reads both). The moment
//!   about the surface centre is then M_c = M_o + F × r. For type 3 (Kistler), ORIGIN holds the
//!   sensor offsets a, b and az0, with the same sign rule for az0.
//! * **Types**: 2 (Fx Fy Fz Mx My Mz); 4 (the same six channels through the 6×6 `CAL_MATRIX`,
//!   element (i, j) at `i + 6 j` of the plate's 36 values); 3 (Kistler: fx12 fx34 fy14 fy23
//!   fz1 fz2 fz3 fz4, moments from a, b). `CHANNEL` gives 1-based analog channel numbers.
//!   Type 1 and others are refused with an error.
//! * **Sign**: [`ChannelSign`] says what the channels are. The default,
//!   [`ChannelSign::Reaction`], takes them as the force of the plate on the body (the ground
//!   reaction), which is what Vicon Nexus writes (under a standing subject its Fz, plate z down,
//!   is negative) and what ezc3d reports: with it, the shared trial's subject's weight comes
//!   out +Z, upward. [`ChannelSign::Load`] is for files whose channels are the load on the
//!   plate: the reaction is then their negative.
//! * **Rate**: one value per point frame: the channels are averaged over a window of analog
//!   samples ([`FrameWindow`]) and the force, moment, COP and free moment are computed from the
//!   averages (force and moment are linear in the channels, so they are the window's mean; the
//!   COP is the one of the mean wrench). The default, [`FrameWindow::Centred`], averages the
//!   `n + 1` samples (n analog samples per frame, n even; n samples for n odd) centred on the
//!   frame's instant — analog sample `k n` is simultaneous with point frame `k` — and reproduces
//!   Vicon's own `GroundReactionForce` outputs of the shared trial to float precision.
//!   [`FrameWindow::Own`] averages the n samples stored with the frame (they follow its instant:
//!   a lag of (n − 1)/2 samples); [`FrameWindow::Instant`] takes the one sample at the frame's
//!   instant.
//! * **Units**: force in N, COP in m, moments in N·m (moment channels in `Nmm` or `Nm` by
//!   `ANALOG:UNITS`, lengths in `POINT:UNITS`).
//! * **Threshold**: where the plate's vertical force is below [`PlateOptions::cop_threshold`]
//!   (default 20 N) the COP and the free moment are undefined: NaN. The force and the moment
//!   about the surface centre are given as measured.

use super::{C3d, C3dError, Place, length_unit};

/// What the force-platform channels of a file are.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum ChannelSign {
    /// The channels are the force (and moment) of the plate on the body: the ground reaction.
    #[default]
    Reaction,
    /// The channels are the load of the body on the plate: the reaction is their negative.
    Load,
}

/// Which analog samples make the value of a point frame `k` (n analog samples per frame).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum FrameWindow {
    /// The mean of the samples from `k n − n/2` to `k n + n/2` (integer division; clipped at the
    /// ends of the trial): centred on the frame's instant. What Vicon Nexus does.
    #[default]
    Centred,
    /// The mean of the n samples stored with frame `k` (`k n` to `k n + n − 1`).
    Own,
    /// The one sample `k n`, simultaneous with the frame.
    Instant,
}

/// Options of the plate processing.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PlateOptions {
    /// Vertical force (N) below which the COP and free moment are NaN. Default 20 N.
    pub cop_threshold: f64,
    /// What the channels are. Default [`ChannelSign::Reaction`].
    pub sign: ChannelSign,
    /// Which analog samples make a point frame's value. Default [`FrameWindow::Centred`].
    pub window: FrameWindow,
}

impl Default for PlateOptions {
    fn default() -> Self {
        Self {
            cop_threshold: 20.0,
            sign: ChannelSign::Reaction,
            window: FrameWindow::Centred,
        }
    }
}

/// One force platform as the `FORCE_PLATFORM` group describes it.
#[derive(Debug, Clone, PartialEq)]
pub struct ForcePlatform {
    /// `TYPE`.
    pub plate_type: i64,
    /// `CORNERS`: four corners, lab frame, point units.
    pub corners: [[f64; 3]; 4],
    /// `ORIGIN` as written in the file (plate frame, point units).
    pub origin: [f64; 3],
    /// `CHANNEL`: 1-based analog channel numbers (6 for types 2 and 4, 8 for type 3).
    pub channels: Vec<usize>,
    /// `CAL_MATRIX` of the plate (36 values, see the module's doc), if the file has one.
    pub cal_matrix: Option<Vec<f64>>,
}

/// The ground reaction of one plate, lab frame, one value per point frame.
#[derive(Debug, Clone, PartialEq)]
pub struct PlateWrench {
    /// Ground reaction force on the body (N).
    pub force: Vec<[f64; 3]>,
    /// Centre of pressure on the plate's surface (m); NaN below the threshold.
    pub cop: Vec<[f64; 3]>,
    /// Free moment: the moment of the reaction about the COP, along the plate's normal (N·m);
    /// NaN below the threshold.
    pub free_moment: Vec<[f64; 3]>,
    /// The moment of the reaction about the plate's surface centre (N·m).
    pub moment_at_centre: Vec<[f64; 3]>,
}

type V3 = [f64; 3];

fn sub(a: V3, b: V3) -> V3 {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}
fn cross(a: V3, b: V3) -> V3 {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}
fn norm(a: V3) -> f64 {
    (a[0] * a[0] + a[1] * a[1] + a[2] * a[2]).sqrt()
}
fn scale(a: V3, k: f64) -> V3 {
    [a[0] * k, a[1] * k, a[2] * k]
}
fn add(a: V3, b: V3) -> V3 {
    [a[0] + b[0], a[1] + b[1], a[2] + b[2]]
}
/// `axes[0] * v[0] + axes[1] * v[1] + axes[2] * v[2]`: plate frame to lab frame.
fn to_lab(axes: &[V3; 3], v: V3) -> V3 {
    add(
        add(scale(axes[0], v[0]), scale(axes[1], v[1])),
        scale(axes[2], v[2]),
    )
}

impl C3d {
    fn plate_error(&self, plate: usize, channel: Option<usize>, message: String) -> C3dError {
        C3dError::new(&self.origin, Place::Plate { plate, channel }, message)
    }

    fn param_error(&self, name: &str, message: String) -> C3dError {
        let byte = self.parameter_by_path(name).map(|p| p.byte);
        C3dError::new(
            &self.origin,
            Place::Parameter {
                name: name.to_string(),
                byte,
            },
            message,
        )
    }

    /// The force platforms of `FORCE_PLATFORM` (`USED`, `TYPE`, `CORNERS`, `ORIGIN`,
    /// `CHANNEL`, `CAL_MATRIX`); none when the group is absent.
    pub fn force_platforms(&self) -> Result<Vec<ForcePlatform>, C3dError> {
        let Some(used) = self
            .parameter("FORCE_PLATFORM", "USED")
            .and_then(|p| p.first_count())
        else {
            return Ok(Vec::new());
        };
        let used = used as usize;
        let get = |name: &str| {
            self.parameter("FORCE_PLATFORM", name)
                .map(|p| (p.floats(), p.dimensions.clone()))
        };
        let (types, _) =
            get("TYPE").ok_or_else(|| self.param_error("FORCE_PLATFORM:TYPE", "missing".into()))?;
        let (corners, _) = get("CORNERS")
            .ok_or_else(|| self.param_error("FORCE_PLATFORM:CORNERS", "missing".into()))?;
        let (origins, _) = get("ORIGIN")
            .ok_or_else(|| self.param_error("FORCE_PLATFORM:ORIGIN", "missing".into()))?;
        let (channels, channel_dims) = get("CHANNEL")
            .ok_or_else(|| self.param_error("FORCE_PLATFORM:CHANNEL", "missing".into()))?;
        let cal = get("CAL_MATRIX");
        let per_plate_channels = channel_dims.first().copied().unwrap_or(0);
        let mut plates = Vec::with_capacity(used.min(types.len()));
        for i in 0..used {
            let value = |v: &[f64], k: usize, name: &str| {
                v.get(k).copied().ok_or_else(|| {
                    self.param_error(
                        &format!("FORCE_PLATFORM:{name}"),
                        format!("no value for plate {i}"),
                    )
                })
            };
            let plate_type = value(&types, i, "TYPE")? as i64;
            let mut c = [[0.0; 3]; 4];
            for (k, corner) in c.iter_mut().enumerate() {
                for (j, x) in corner.iter_mut().enumerate() {
                    *x = value(&corners, 12 * i + 3 * k + j, "CORNERS")?;
                }
            }
            let mut origin = [0.0; 3];
            for (j, x) in origin.iter_mut().enumerate() {
                *x = value(&origins, 3 * i + j, "ORIGIN")?;
            }
            let n_ch = if plate_type == 3 { 8 } else { 6 };
            if per_plate_channels < n_ch {
                return Err(self.param_error(
                    "FORCE_PLATFORM:CHANNEL",
                    format!(
                        "{per_plate_channels} channels per plate, type {plate_type} needs {n_ch}"
                    ),
                ));
            }
            let mut ch = Vec::with_capacity(n_ch);
            for k in 0..n_ch {
                let v = value(&channels, per_plate_channels * i + k, "CHANNEL")?;
                if !(v >= 1.0 && v.fract() == 0.0 && v < 1e9) {
                    return Err(self.param_error(
                        "FORCE_PLATFORM:CHANNEL",
                        format!("plate {i}: channel {v} is not 1 or more"),
                    ));
                }
                ch.push(v as usize);
            }
            let cal_matrix = cal
                .as_ref()
                .and_then(|(v, _)| v.get(36 * i..36 * i + 36))
                .map(<[f64]>::to_vec);
            plates.push(ForcePlatform {
                plate_type,
                corners: c,
                origin,
                channels: ch,
                cal_matrix,
            });
        }
        Ok(plates)
    }

    /// The ground reaction of every plate ([`C3d::plate_wrench`]).
    pub fn plate_wrenches(&self, options: &PlateOptions) -> Result<Vec<PlateWrench>, C3dError> {
        let n = self.force_platforms()?.len();
        (0..n).map(|i| self.plate_wrench(i, options)).collect()
    }

    /// The ground reaction of plate `index` (0-based) in the lab frame, at the point rate, with
    /// the conventions of the module's doc.
    pub fn plate_wrench(
        &self,
        index: usize,
        options: &PlateOptions,
    ) -> Result<PlateWrench, C3dError> {
        let plates = self.force_platforms()?;
        let plate = plates.get(index).ok_or_else(|| {
            self.plate_error(
                index,
                None,
                format!("no such plate ({} in the file)", plates.len()),
            )
        })?;
        if ![2, 3, 4].contains(&plate.plate_type) {
            return Err(self.plate_error(
                index,
                None,
                format!("type {} is not supported (2, 3, 4 are)", plate.plate_type),
            ));
        }
        let length = length_unit(&self.points.units).unwrap_or(1e-3);
        // Axes of the plate frame in the lab.
        let [c1, c2, _c3, c4] = plate.corners;
        let x = sub(c1, c2);
        let y0 = sub(c1, c4);
        let z = cross(x, y0);
        let y = cross(z, x);
        let (nx, ny, nz) = (norm(x), norm(y), norm(z));
        if !(nx > 0.0 && ny > 0.0 && nz > 0.0 && nx.is_finite() && ny.is_finite() && nz.is_finite())
        {
            return Err(self.param_error(
                "FORCE_PLATFORM:CORNERS",
                format!("plate {index}: corners do not span a plane"),
            ));
        }
        let axes = [scale(x, 1.0 / nx), scale(y, 1.0 / ny), scale(z, 1.0 / nz)];
        let centre = scale(
            add(
                add(plate.corners[0], plate.corners[1]),
                add(plate.corners[2], plate.corners[3]),
            ),
            0.25,
        );
        let r = if plate.origin[2] > 0.0 {
            scale(plate.origin, -1.0)
        } else {
            plate.origin
        };

        // The channels, averaged per point frame.
        let spf = self.analog.samples_per_frame;
        let n_frames = self.n_frames();
        let mut channels: Vec<&[f64]> = Vec::with_capacity(plate.channels.len());
        for &c in &plate.channels {
            let values = self.analog.values.get(c - 1).ok_or_else(|| {
                self.plate_error(
                    index,
                    Some(c),
                    format!("the file has {} analog channels", self.analog.values.len()),
                )
            })?;
            if spf == 0 || values.len() < n_frames.saturating_mul(spf) {
                return Err(self.plate_error(
                    index,
                    Some(c),
                    "fewer analog samples than point frames".into(),
                ));
            }
            channels.push(values.as_slice());
        }
        // Moment channels' unit, in metres per unit of length: Nmm or Nm.
        let moment_length = if plate.plate_type == 3 {
            length
        } else {
            let unit = plate
                .channels
                .get(3)
                .and_then(|&c| self.analog.units.get(c - 1))
                .map(String::as_str)
                .unwrap_or("");
            match unit
                .trim()
                .to_ascii_lowercase()
                .replace(['.', ' ', '*', '·'], "")
                .as_str()
            {
                "nm" => 1.0,
                "nmm" => 1e-3,
                _ => length,
            }
        };
        let sign = match options.sign {
            ChannelSign::Reaction => 1.0,
            ChannelSign::Load => -1.0,
        };
        let cal = if plate.plate_type == 4 {
            Some(plate.cal_matrix.as_ref().ok_or_else(|| {
                self.param_error(
                    "FORCE_PLATFORM:CAL_MATRIX",
                    format!("missing for type-4 plate {index}"),
                )
            })?)
        } else {
            None
        };

        let mut out = PlateWrench {
            force: Vec::with_capacity(n_frames),
            cop: Vec::with_capacity(n_frames),
            free_moment: Vec::with_capacity(n_frames),
            moment_at_centre: Vec::with_capacity(n_frames),
        };
        let mut ch = vec![0.0; channels.len()];
        let n_samples = n_frames * spf;
        for f in 0..n_frames {
            let (from, to) = match options.window {
                FrameWindow::Centred => (
                    (f * spf).saturating_sub(spf / 2),
                    (f * spf + spf / 2 + 1).min(n_samples),
                ),
                FrameWindow::Own => (f * spf, (f + 1) * spf),
                FrameWindow::Instant => (f * spf, f * spf + 1),
            };
            for (slot, values) in ch.iter_mut().zip(&channels) {
                let samples = values.get(from..to).unwrap_or(&[]);
                *slot = samples.iter().sum::<f64>() / samples.len().max(1) as f64;
            }
            let g = |k: usize| ch.get(k).copied().unwrap_or(0.0);
            // Force (N) and moment about the transducer origin (N·m), plate frame.
            let (force, moment_o) = match plate.plate_type {
                3 => {
                    let (a, b) = (plate.origin[0] * length, plate.origin[1] * length);
                    let f = [g(0) + g(1), g(2) + g(3), g(4) + g(5) + g(6) + g(7)];
                    let m = [
                        b * (g(4) + g(5) - g(6) - g(7)),
                        a * (-g(4) + g(5) + g(6) - g(7)),
                        b * (-g(0) + g(1)) + a * (g(2) - g(3)),
                    ];
                    (f, m)
                }
                _ => {
                    let raw: [f64; 6] = [g(0), g(1), g(2), g(3), g(4), g(5)];
                    let v = match cal {
                        Some(m) => {
                            let mut v = [0.0; 6];
                            for (i, out) in v.iter_mut().enumerate() {
                                *out = (0..6)
                                    .map(|j| m.get(i + 6 * j).copied().unwrap_or(0.0) * raw[j])
                                    .sum();
                            }
                            v
                        }
                        None => raw,
                    };
                    (
                        [v[0], v[1], v[2]],
                        [
                            v[3] * moment_length,
                            v[4] * moment_length,
                            v[5] * moment_length,
                        ],
                    )
                }
            };
            let force = scale(force, sign);
            let moment_o = scale(moment_o, sign);
            let r_m = if plate.plate_type == 3 {
                [0.0, 0.0, r[2] * length]
            } else {
                scale(r, length)
            };
            let moment_c = add(moment_o, cross(force, r_m));
            out.force.push(to_lab(&axes, force));
            out.moment_at_centre.push(to_lab(&axes, moment_c));
            if force[2].abs() >= options.cop_threshold && force[2].is_finite() {
                let p = [-moment_c[1] / force[2], moment_c[0] / force[2], 0.0];
                let tz = moment_c[2] - (p[0] * force[1] - p[1] * force[0]);
                out.cop.push(add(scale(centre, length), to_lab(&axes, p)));
                out.free_moment.push(to_lab(&axes, [0.0, 0.0, tz]));
            } else {
                out.cop.push([f64::NAN; 3]);
                out.free_moment.push([f64::NAN; 3]);
            }
        }
        Ok(out)
    }
}
