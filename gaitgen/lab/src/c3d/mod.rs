//! C3D files: 3D points, analog channels, parameters, events, subject data and force
//! platforms.
//!
//! **Our own reader, not a registry crate.** We evaluated `c3dio` 0.8, the maintained C3D crate
//! of the Rust registry: it reads the shared Vicon trial correctly (191 points, 337 frames, 42
//! analog channels, four type-2 plates), but fed truncated or random bytes it panicked in about
//! one case in five (an unchecked subtraction in its header parsing, and an index in its event
//! parsing), which breaks our rule that no input makes the library panic. Its force-platform
//! helpers use `f32`, take one analog sample per frame instead of the frame's samples, and give
//! no lab-frame centre of pressure or free moment, so we would have rewritten that part anyway.
//! A reader for what gait analysis needs is a few hundred lines of checked, bounded code, which
//! we fuzz ourselves (tests/c3d.rs); writing C3D is not needed.
//!
//! What is read: the header, the parameter section (groups, parameters of every type, any
//! number of dimensions, locked flags) for processor types Intel, DEC and MIPS; the 3D points
//! (float or scaled-integer, residual word, `POINT:SCALE`, `POINT:RATE`, `POINT:FRAMES` and the
//! `TRIAL:ACTUAL_START_FIELD`/`ACTUAL_END_FIELD` fallback beyond 65535 frames, `POINT:LABELS`
//! (and `LABELS2`, ...), `POINT:UNITS`); the analog channels (`ANALOG:USED`, `RATE`, `SCALE`,
//! `OFFSET`, `GEN_SCALE`, `FORMAT` signed or unsigned, `LABELS`, `UNITS`); events; the
//! `PROCESSING` group; force platforms (see [`plates`]).
//!
//! Every read is bounds-checked, every size product is checked and compared with the file's
//! real length before anything is allocated: no input makes the reader panic; errors
//! ([`C3dError`]) name the file and the place (byte offset, parameter, frame, plate, channel).

mod binary;
mod error;
mod parameters;
pub mod plates;

pub use binary::Processor;
pub use error::{C3dError, Place};
pub use parameters::{Group, Parameter, ParameterData};
pub use plates::{ChannelSign, ForcePlatform, FrameWindow, PlateOptions, PlateWrench};

use binary::Bytes;
use std::path::Path;

/// The 3D points of a C3D file.
#[derive(Debug, Clone, PartialEq)]
pub struct Points {
    /// One label per point (`POINT:LABELS`, then `LABELS2`, ...; `POINTn` where missing).
    pub labels: Vec<String>,
    /// `POINT:UNITS` (e.g. `mm`), empty if absent.
    pub units: String,
    /// Frames per second (`POINT:RATE`, else the header's rate).
    pub rate: f64,
    /// `positions[p][f]`: x, y, z of point `p` at frame `f`, in [`Points::units`]; NaN where the
    /// point is invalid (residual word negative).
    pub positions: Vec<Vec<[f64; 3]>>,
    /// `residuals[p][f]`: the residual (low byte of the residual word × |scale|), NaN where
    /// invalid.
    pub residuals: Vec<Vec<f64>>,
}

impl Points {
    /// The index of the point labelled `label`, if any.
    pub fn index(&self, label: &str) -> Option<usize> {
        self.labels.iter().position(|l| l == label)
    }

    /// The trajectory of the point labelled `label`, if any.
    pub fn trajectory(&self, label: &str) -> Option<&[[f64; 3]]> {
        self.positions.get(self.index(label)?).map(Vec::as_slice)
    }

    /// Metres per unit of [`Points::units`] (`mm`, `cm`, `m`), if known.
    pub fn metres_per_unit(&self) -> Option<f64> {
        length_unit(&self.units)
    }
}

/// The analog channels of a C3D file.
#[derive(Debug, Clone, PartialEq)]
pub struct Analog {
    /// One label per channel (`ANALOG:LABELS`, ...; `CHANNELn` where missing).
    pub labels: Vec<String>,
    /// One unit per channel (`ANALOG:UNITS`), empty where missing.
    pub units: Vec<String>,
    /// Samples per second (`ANALOG:RATE`, else point rate × samples per frame).
    pub rate: f64,
    /// Analog samples per channel in each point frame.
    pub samples_per_frame: usize,
    /// `values[c][s]`: channel `c`, sample `s`, scaled: (raw − `OFFSET`) × `SCALE` × `GEN_SCALE`.
    pub values: Vec<Vec<f64>>,
}

impl Analog {
    /// The index of the channel labelled `label`, if any.
    pub fn index(&self, label: &str) -> Option<usize> {
        self.labels.iter().position(|l| l == label)
    }

    /// The samples of the channel labelled `label`, if any.
    pub fn channel(&self, label: &str) -> Option<&[f64]> {
        self.values.get(self.index(label)?).map(Vec::as_slice)
    }
}

/// An event of the `EVENT` group.
#[derive(Debug, Clone, PartialEq)]
pub struct Event {
    /// `EVENT:CONTEXTS` (e.g. `Left`).
    pub context: String,
    /// `EVENT:LABELS` (e.g. `Foot Strike`).
    pub label: String,
    /// `EVENT:TIMES` as seconds (minutes × 60 + seconds), on the clock of the capture: frame
    /// `first_frame` (1-based) is at `(first_frame − 1) / rate`.
    pub time: f64,
    /// `EVENT:SUBJECTS`, empty where missing.
    pub subject: String,
}

/// A C3D file read into memory.
#[derive(Debug, Clone, PartialEq)]
pub struct C3d {
    /// The origin (file name) given to the reader.
    pub origin: String,
    /// The processor type of the file.
    pub processor: Processor,
    /// The 1-based number of the first frame (header, or `TRIAL:ACTUAL_START_FIELD`).
    pub first_frame: u32,
    /// The groups of the parameter section.
    pub groups: Vec<Group>,
    /// The parameters, in file order.
    pub parameters: Vec<Parameter>,
    /// The 3D points.
    pub points: Points,
    /// The analog channels.
    pub analog: Analog,
}

impl C3d {
    /// Reads the file at `path` ([`C3d::from_bytes`] with the path as the origin).
    pub fn read_file(path: impl AsRef<Path>) -> Result<Self, C3dError> {
        let path = path.as_ref();
        let origin = path.display().to_string();
        let bytes =
            std::fs::read(path).map_err(|e| C3dError::new(&origin, Place::File, e.to_string()))?;
        Self::from_bytes(&origin, &bytes)
    }

    /// Reads a C3D file's bytes; `origin` (the file name) goes into the errors.
    pub fn from_bytes(origin: &str, data: &[u8]) -> Result<Self, C3dError> {
        let at = |byte: usize, m: &str| C3dError::new(origin, Place::Byte(byte), m.to_string());
        if data.len() < 512 {
            return Err(at(data.len(), "file shorter than the 512-byte header"));
        }
        let param_block = usize::from(data.first().copied().unwrap_or(0));
        if param_block == 0 {
            return Err(at(0, "parameter block number is 0"));
        }
        let param_start = (param_block - 1) * 512;
        let code = data
            .get(param_start + 3)
            .copied()
            .ok_or_else(|| at(param_start, "parameter section past the end of the file"))?;
        let processor = Processor::from_code(code).ok_or_else(|| {
            at(
                param_start + 3,
                &format!("processor type {code}, not 84, 85 or 86"),
            )
        })?;
        let bytes = Bytes { data, processor };
        let word = |n: usize| bytes.u16(2 * (n - 1)).unwrap_or(0);
        let header_points = usize::from(word(2));
        let header_analog_total = usize::from(word(3));
        let header_first = u32::from(word(4));
        let header_last = u32::from(word(5));
        let header_scale = bytes.f32(12).map_or(0.0, f64::from);
        let data_block = usize::from(word(9));
        let header_analog_per_frame = usize::from(word(10));
        let header_rate = bytes.f32(20).map_or(0.0, f64::from);

        let (groups, parameters) = parameters::parse(origin, bytes, param_start)?;
        let mut c3d = C3d {
            origin: origin.to_string(),
            processor,
            first_frame: header_first,
            groups,
            parameters,
            points: Points {
                labels: Vec::new(),
                units: String::new(),
                rate: 0.0,
                positions: Vec::new(),
                residuals: Vec::new(),
            },
            analog: Analog {
                labels: Vec::new(),
                units: Vec::new(),
                rate: 0.0,
                samples_per_frame: 0,
                values: Vec::new(),
            },
        };

        // Sizes.
        let scale = c3d.float("POINT", "SCALE").unwrap_or(header_scale);
        let is_float = scale < 0.0;
        let scale = scale.abs();
        let word_size = if is_float { 4usize } else { 2 };
        let rate = c3d
            .float("POINT", "RATE")
            .filter(|r| r.is_finite() && *r > 0.0)
            .unwrap_or(header_rate);
        let data_block = c3d
            .count("POINT", "DATA_START")
            .map_or(data_block, |v| v as usize);
        if data_block == 0 {
            return Err(at(16, "data start block is 0"));
        }
        let data_start = (data_block - 1)
            .checked_mul(512)
            .ok_or_else(|| at(16, "data start block overflows"))?;
        let n_points = header_points;
        let mut n_frames = match c3d.parameter("POINT", "FRAMES") {
            Some(p) => p.first_count().map_or(0, u64::from),
            None if header_last >= header_first => u64::from(header_last - header_first) + 1,
            None => 0,
        };
        if let (Some(s), Some(e)) = (
            c3d.parameter("TRIAL", "ACTUAL_START_FIELD"),
            c3d.parameter("TRIAL", "ACTUAL_END_FIELD"),
        ) {
            let join = |p: &Parameter| {
                let c = p.counts();
                u64::from(c.first().copied().unwrap_or(0))
                    + 65536 * u64::from(c.get(1).copied().unwrap_or(0))
            };
            let (start, end) = (join(s), join(e));
            if n_frames >= 65535 && end >= start && end - start + 1 > n_frames {
                n_frames = end - start + 1;
                c3d.first_frame = u32::try_from(start).unwrap_or(u32::MAX);
            }
        }
        let analog_channels = c3d.count("ANALOG", "USED").map_or(0, |v| v as usize);
        let analog_used_error = |message: String| {
            C3dError::new(
                origin,
                Place::Parameter {
                    name: "ANALOG:USED".into(),
                    byte: c3d.parameter("ANALOG", "USED").map(|p| p.byte),
                },
                message,
            )
        };
        let analog_total = header_analog_total;
        let samples_per_frame = if analog_channels == 0 && analog_total > 0 {
            // The frames hold the header's analog samples; with no channel to put them in,
            // where the points end and the samples begin is anybody's guess.
            return Err(analog_used_error(format!(
                "no analog channels, but the header gives {analog_total} analog samples per frame"
            )));
        } else if analog_channels == 0 {
            0
        } else if header_analog_per_frame > 0
            && header_analog_per_frame * analog_channels == analog_total
        {
            header_analog_per_frame
        } else if analog_total % analog_channels == 0 {
            analog_total / analog_channels
        } else {
            return Err(analog_used_error(format!(
                "{analog_channels} channels do not divide the header's {analog_total} analog samples per frame"
            )));
        };
        let analog_words = if analog_channels == 0 {
            0
        } else {
            analog_total
        };
        let frame_words = n_points
            .checked_mul(4)
            .and_then(|w| w.checked_add(analog_words))
            .ok_or_else(|| at(2, "frame size overflows"))?;
        let frame_bytes = frame_words
            .checked_mul(word_size)
            .ok_or_else(|| at(2, "frame size overflows"))?;
        let n_frames = usize::try_from(n_frames).map_err(|_| at(8, "frame count overflows"))?;
        // A file without points or analog channels has no frames to read.
        let n_frames = if frame_bytes == 0 { 0 } else { n_frames };
        let needed = frame_bytes
            .checked_mul(n_frames)
            .and_then(|n| n.checked_add(data_start));
        match needed {
            Some(n) if n <= data.len() => {}
            _ => {
                let available = data
                    .len()
                    .saturating_sub(data_start)
                    .checked_div(frame_bytes)
                    .unwrap_or(0);
                return Err(C3dError::new(
                    origin,
                    Place::Frame {
                        frame: available,
                        byte: data_start.saturating_add(available.saturating_mul(frame_bytes)),
                    },
                    format!(
                        "data section truncated: {n_frames} frames of {frame_bytes} bytes from byte {data_start}, the file has {} bytes",
                        data.len()
                    ),
                ));
            }
        }

        // The data section, decoded once: `frame_words` values per frame.
        let unsigned = c3d
            .string("ANALOG", "FORMAT")
            .is_some_and(|s| s.trim().eq_ignore_ascii_case("UNSIGNED"));
        let section = data
            .get(data_start..data_start + frame_bytes * n_frames)
            .unwrap_or(&[]);
        let words = decode_words(section, processor, is_float);

        // Points.
        let mut positions = vec![Vec::with_capacity(n_frames); n_points];
        let mut residuals = vec![Vec::with_capacity(n_frames); n_points];
        let point_factor = if is_float { 1.0 } else { scale };
        for frame in words.chunks_exact(frame_words.max(1)).take(n_frames) {
            for ((pos, res), w) in positions
                .iter_mut()
                .zip(residuals.iter_mut())
                .zip(frame.chunks_exact(4))
            {
                let &[x, y, z, residual_word] = w else {
                    continue;
                };
                if residual_word.is_nan() || residual_word < 0.0 {
                    pos.push([f64::NAN; 3]);
                    res.push(f64::NAN);
                } else {
                    pos.push([x * point_factor, y * point_factor, z * point_factor]);
                    res.push(f64::from((residual_word as i64 & 0xff) as u8) * scale);
                }
            }
        }
        c3d.points.positions = positions;
        c3d.points.residuals = residuals;
        c3d.points.rate = rate;
        c3d.points.units = c3d.string("POINT", "UNITS").unwrap_or_default();
        c3d.points.labels = c3d.labels("POINT", n_points, "POINT");

        // Analog.
        let gen_scale = c3d.float("ANALOG", "GEN_SCALE").unwrap_or(1.0);
        let scales = c3d
            .parameter("ANALOG", "SCALE")
            .map(Parameter::floats)
            .unwrap_or_default();
        let offsets: Vec<f64> = match c3d.parameter("ANALOG", "OFFSET") {
            Some(p) if unsigned => p.counts().into_iter().map(f64::from).collect(),
            Some(p) => p.floats(),
            None => Vec::new(),
        };
        let n_samples = n_frames
            .checked_mul(samples_per_frame)
            .ok_or_else(|| at(4, "analog sample count overflows"))?;
        let factors: Vec<(f64, f64)> = (0..analog_channels)
            .map(|c| {
                (
                    offsets.get(c).copied().unwrap_or(0.0),
                    scales.get(c).copied().unwrap_or(1.0) * gen_scale,
                )
            })
            .collect();
        let mut values = vec![Vec::with_capacity(n_samples); analog_channels];
        if analog_channels > 0 {
            for frame in words.chunks_exact(frame_words.max(1)).take(n_frames) {
                let analog = frame.get(n_points * 4..).unwrap_or(&[]);
                for sample in analog.chunks_exact(analog_channels) {
                    for ((channel, &raw), &(offset, k)) in
                        values.iter_mut().zip(sample).zip(&factors)
                    {
                        // Integer words were decoded signed; unsigned format reads them as u16.
                        let raw = if unsigned && !is_float && raw < 0.0 {
                            raw + 65536.0
                        } else {
                            raw
                        };
                        channel.push((raw - offset) * k);
                    }
                }
            }
        }
        c3d.analog.values = values;
        c3d.analog.samples_per_frame = samples_per_frame;
        c3d.analog.rate = c3d
            .float("ANALOG", "RATE")
            .filter(|r| r.is_finite() && *r > 0.0)
            .unwrap_or(rate * samples_per_frame as f64);
        c3d.analog.labels = c3d.labels("ANALOG", analog_channels, "CHANNEL");
        let mut units = c3d
            .parameter("ANALOG", "UNITS")
            .map(Parameter::strings)
            .unwrap_or_default();
        units.resize(analog_channels, String::new());
        c3d.analog.units = units;
        Ok(c3d)
    }

    /// The parameter `group:name` (case-insensitive), if any.
    pub fn parameter(&self, group: &str, name: &str) -> Option<&Parameter> {
        self.parameters
            .iter()
            .find(|p| p.group.eq_ignore_ascii_case(group) && p.name.eq_ignore_ascii_case(name))
    }

    /// The parameter named `"GROUP:NAME"` (case-insensitive), if any.
    pub fn parameter_by_path(&self, path: &str) -> Option<&Parameter> {
        let (group, name) = path.split_once(':')?;
        self.parameter(group, name)
    }

    /// The first numeric value of `group:name`, if any.
    pub fn float(&self, group: &str, name: &str) -> Option<f64> {
        self.parameter(group, name)?.first_float()
    }

    /// The first string of `group:name`, if any.
    pub fn string(&self, group: &str, name: &str) -> Option<String> {
        self.parameter(group, name)?.first_string()
    }

    fn count(&self, group: &str, name: &str) -> Option<u32> {
        self.parameter(group, name)?.first_count()
    }

    /// `n` labels from `group:LABELS`, `LABELS2`, ..., padded with `{fallback}{i}` (1-based).
    fn labels(&self, group: &str, n: usize, fallback: &str) -> Vec<String> {
        let mut labels = Vec::with_capacity(n);
        for k in 1..=99 {
            if labels.len() >= n {
                break;
            }
            let name = if k == 1 {
                "LABELS".to_string()
            } else {
                format!("LABELS{k}")
            };
            match self.parameter(group, &name) {
                Some(p) => labels.extend(p.strings()),
                None if k > 1 => break,
                None => {}
            }
        }
        labels.truncate(n);
        while labels.len() < n {
            labels.push(format!("{fallback}{}", labels.len() + 1));
        }
        labels
    }

    /// The number of point frames.
    pub fn n_frames(&self) -> usize {
        self.points.positions.first().map_or_else(
            || {
                self.analog.values.first().map_or(0, |c| {
                    c.len()
                        .checked_div(self.analog.samples_per_frame)
                        .unwrap_or(0)
                })
            },
            Vec::len,
        )
    }

    /// The events of the `EVENT` group (`USED`, `CONTEXTS`, `LABELS`, `TIMES`, `SUBJECTS`), in
    /// file order; none when the group is absent. Fails when `EVENT:TIMES` has fewer than
    /// 2 × `USED` values.
    pub fn events(&self) -> Result<Vec<Event>, C3dError> {
        let Some(used) = self.count("EVENT", "USED") else {
            return Ok(Vec::new());
        };
        let used = used as usize;
        let times = self
            .parameter("EVENT", "TIMES")
            .map(Parameter::floats)
            .unwrap_or_default();
        if times.len() < used.saturating_mul(2) {
            return Err(C3dError::new(
                &self.origin,
                Place::Parameter {
                    name: "EVENT:TIMES".into(),
                    byte: self.parameter("EVENT", "TIMES").map(|p| p.byte),
                },
                format!(
                    "{} values for {used} events (minutes, seconds each)",
                    times.len()
                ),
            ));
        }
        let strings = |name: &str| {
            self.parameter("EVENT", name)
                .map(Parameter::strings)
                .unwrap_or_default()
        };
        let (contexts, labels, subjects) =
            (strings("CONTEXTS"), strings("LABELS"), strings("SUBJECTS"));
        Ok((0..used)
            .map(|i| Event {
                context: contexts.get(i).cloned().unwrap_or_default(),
                label: labels.get(i).cloned().unwrap_or_default(),
                time: times.get(2 * i).copied().unwrap_or(0.0) * 60.0
                    + times.get(2 * i + 1).copied().unwrap_or(0.0),
                subject: subjects.get(i).cloned().unwrap_or_default(),
            })
            .collect())
    }

    /// The 0-based frame of the data (fractional) at capture time `time` (s): `time × rate −
    /// (first_frame − 1)`; an [`Event::time`] maps to its frame so.
    pub fn frame_at_time(&self, time: f64) -> f64 {
        time * self.points.rate - (f64::from(self.first_frame) - 1.0)
    }

    /// The first value of the float parameter `PROCESSING:name` (e.g. `Bodymass`, `Height`,
    /// `LLegLength`), if any.
    pub fn processing(&self, name: &str) -> Option<f64> {
        self.float("PROCESSING", name)
    }

    /// `PROCESSING:Bodymass` (kg), if any.
    pub fn body_mass(&self) -> Option<f64> {
        self.processing("Bodymass")
    }

    /// `PROCESSING:Height` (in the file's unit, mm for Vicon), if any.
    pub fn height(&self) -> Option<f64> {
        self.processing("Height")
    }
}

/// The words of the data section as f64: 4-byte floats, or 16-bit signed integers.
fn decode_words(section: &[u8], processor: Processor, is_float: bool) -> Vec<f64> {
    let mut out = Vec::with_capacity(section.len() / if is_float { 4 } else { 2 });
    if is_float {
        let mut chunks = section.chunks_exact(4);
        let decode: fn([u8; 4]) -> f32 = match processor {
            Processor::Intel => f32::from_le_bytes,
            Processor::Mips => f32::from_be_bytes,
            Processor::Dec => binary::dec_to_f32,
        };
        for c in &mut chunks {
            if let Ok(b) = <[u8; 4]>::try_from(c) {
                out.push(f64::from(decode(b)));
            }
        }
    } else {
        let decode: fn([u8; 2]) -> i16 = match processor {
            Processor::Mips => i16::from_be_bytes,
            _ => i16::from_le_bytes,
        };
        for c in section.chunks_exact(2) {
            if let Ok(b) = <[u8; 2]>::try_from(c) {
                out.push(f64::from(decode(b)));
            }
        }
    }
    out
}

/// Metres per unit for a length unit (`mm`, `cm`, `m`), if known.
pub(crate) fn length_unit(unit: &str) -> Option<f64> {
    match unit.trim().to_ascii_lowercase().as_str() {
        "mm" => Some(1e-3),
        "cm" => Some(1e-2),
        "m" => Some(1.0),
        _ => None,
    }
}
