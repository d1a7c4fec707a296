//! `.trc` marker trajectories (read).
//!
//! Layout: a `PathFileType` line; a line of header keys (`DataRate`, `CameraRate`, `NumFrames`,
//! `NumMarkers`, `Units`, `OrigDataRate`, `OrigDataStartFrame`, `OrigNumFrames`) and a line of
//! their values; the marker-name row (`Frame#`, `Time`, then each marker name followed by two
//! empty cells); the `X1 Y1 Z1 X2 ...` row; then one row per frame: frame number, time, and x, y,
//! z of each marker, tab-separated.
//!
//! A marker not seen in a frame is written as empty cells (or `NaN`): it is read as NaN — the one
//! place where NaN is allowed. A row that stops early (its last markers missing) is read the
//! same way. Anything else that is not a finite number is an error with its `line:column`, as
//! are a time that does not strictly increase and `NumFrames` / `NumMarkers` disagreeing with
//! the content.

use super::cells::{Cell, numbered_lines, tab_cells, whitespace_cells};
use super::{StorageError, StorageErrorKind};
use std::path::Path;

/// Marker trajectories read from a `.trc` file, in the file's units ([`Trc::units`]).
#[derive(Debug, Clone, PartialEq)]
pub struct Trc {
    /// The rest of the first line after `PathFileType` (e.g. `4\t(X/Y/Z)\tname.trc`).
    pub path_file_type: String,
    /// `DataRate` (Hz).
    pub data_rate: f64,
    /// `CameraRate` (Hz), if given.
    pub camera_rate: Option<f64>,
    /// `Units` as written (`mm`, `m`, ...).
    pub units: String,
    /// `OrigDataRate` (Hz), if given.
    pub orig_data_rate: Option<f64>,
    /// `OrigDataStartFrame`, if given.
    pub orig_data_start_frame: Option<f64>,
    /// `OrigNumFrames`, if given.
    pub orig_num_frames: Option<f64>,
    /// Marker names in file order.
    pub marker_names: Vec<String>,
    /// The frame number of each row (`Frame#`).
    pub frame_numbers: Vec<f64>,
    /// The time of each row (s).
    pub time: Vec<f64>,
    /// `markers[m][f]`: x, y, z of marker `m` at frame `f`, NaN where the marker was not seen.
    pub markers: Vec<Vec<[f64; 3]>>,
}

impl Trc {
    /// Reads the file at `path` ([`Trc::read`] with the path as the origin).
    pub fn read_file(path: impl AsRef<Path>) -> Result<Self, StorageError> {
        let path = path.as_ref();
        let origin = path.display().to_string();
        let text = std::fs::read_to_string(path)
            .map_err(|e| StorageError::whole(&origin, StorageErrorKind::Io(e.to_string())))?;
        Self::read(&origin, &text)
    }

    /// Reads a `.trc` text; `origin` (the file name) goes into the errors.
    pub fn read(origin: &str, text: &str) -> Result<Self, StorageError> {
        let mut lines = numbered_lines(text);
        let mut next = |what: &'static str| -> Result<(usize, &str), StorageError> {
            lines
                .next()
                .ok_or_else(|| StorageError::whole(origin, StorageErrorKind::MissingLine(what)))
        };
        let (n1, first) = next("PathFileType line")?;
        let Some(path_file_type) = first.trim_start().strip_prefix("PathFileType") else {
            return Err(StorageError::at(
                origin,
                n1,
                1,
                StorageErrorKind::BadHeaderValue {
                    key: "PathFileType".into(),
                    value: first.to_string(),
                },
            ));
        };
        let path_file_type = path_file_type.trim().to_string();
        let (_, keys_line) = next("line of header keys")?;
        let (n3, values_line) = next("line of header values")?;
        let keys = split(keys_line);
        let values = split(values_line);
        let value_of = |key: &str| -> Option<Cell<'_>> {
            let i = keys.iter().position(|k| k.text.eq_ignore_ascii_case(key))?;
            values.get(i).copied()
        };
        let number = |key: &str, required: bool| -> Result<Option<(f64, usize)>, StorageError> {
            match value_of(key) {
                None if required => Err(StorageError::at(
                    origin,
                    n3,
                    1,
                    StorageErrorKind::BadHeaderValue {
                        key: key.into(),
                        value: String::new(),
                    },
                )),
                None => Ok(None),
                Some(cell) => match cell.text.parse::<f64>() {
                    Ok(v) if v.is_finite() => Ok(Some((v, cell.column))),
                    _ => Err(StorageError::at(
                        origin,
                        n3,
                        cell.column,
                        StorageErrorKind::BadHeaderValue {
                            key: key.into(),
                            value: cell.text.to_string(),
                        },
                    )),
                },
            }
        };
        let data_rate = number("DataRate", true)?.map_or(0.0, |v| v.0);
        let camera_rate = number("CameraRate", false)?.map(|v| v.0);
        let num_frames = number("NumFrames", true)?;
        let num_markers = number("NumMarkers", true)?;
        let orig_data_rate = number("OrigDataRate", false)?.map(|v| v.0);
        let orig_data_start_frame = number("OrigDataStartFrame", false)?.map(|v| v.0);
        let orig_num_frames = number("OrigNumFrames", false)?.map(|v| v.0);
        let units = value_of("Units")
            .map(|c| c.text.to_string())
            .unwrap_or_default();

        let (n4, names_line) = next("marker-name row")?;
        let names = split(names_line);
        let mut marker_names: Vec<String> = Vec::new();
        for cell in names.iter().skip(2).filter(|c| !c.text.is_empty()) {
            if marker_names.iter().any(|m| m == cell.text) {
                return Err(StorageError::at(
                    origin,
                    n4,
                    cell.column,
                    StorageErrorKind::DuplicateColumn(cell.text.to_string()),
                ));
            }
            marker_names.push(cell.text.to_string());
        }
        if let Some((declared, column)) = num_markers
            && declared != marker_names.len() as f64
        {
            return Err(StorageError::at(
                origin,
                n3,
                column,
                StorageErrorKind::CountMismatch {
                    key: "NumMarkers".into(),
                    declared: declared.max(0.0) as usize,
                    found: marker_names.len(),
                },
            ));
        }
        let _xyz_row = next("X1 Y1 Z1 row")?;

        let n_markers = marker_names.len();
        let width = 2 + 3 * n_markers;
        let mut frame_numbers = Vec::new();
        let mut time: Vec<f64> = Vec::new();
        let mut markers: Vec<Vec<[f64; 3]>> = vec![Vec::new(); n_markers];
        for (n, line) in lines {
            if line.trim().is_empty() {
                continue;
            }
            let cells = split(line);
            if let Some(extra) = cells.iter().skip(width).find(|c| !c.text.is_empty()) {
                return Err(StorageError::at(
                    origin,
                    n,
                    extra.column,
                    StorageErrorKind::CellCount {
                        expected: width,
                        found: cells.len(),
                    },
                ));
            }
            let end = line.chars().count() + 1;
            let required = |i: usize| -> Result<f64, StorageError> {
                match cells.get(i) {
                    Some(cell) if !cell.text.is_empty() => super::parse_number(origin, n, cell),
                    Some(cell) => Err(StorageError::at(
                        origin,
                        n,
                        cell.column,
                        StorageErrorKind::NotANumber(String::new()),
                    )),
                    None => Err(StorageError::at(
                        origin,
                        n,
                        end,
                        StorageErrorKind::CellCount {
                            expected: width,
                            found: cells.len(),
                        },
                    )),
                }
            };
            let frame = required(0)?;
            let t = required(1)?;
            if let Some(&previous) = time.last()
                && t <= previous
            {
                let column = cells.get(1).map_or(1, |c| c.column);
                return Err(StorageError::at(
                    origin,
                    n,
                    column,
                    StorageErrorKind::TimeNotIncreasing { previous, value: t },
                ));
            }
            frame_numbers.push(frame);
            time.push(t);
            for (m, trajectory) in markers.iter_mut().enumerate() {
                let mut p = [f64::NAN; 3];
                for (k, slot) in p.iter_mut().enumerate() {
                    let Some(cell) = cells.get(2 + 3 * m + k) else {
                        continue;
                    };
                    if cell.text.is_empty() || cell.text.eq_ignore_ascii_case("nan") {
                        continue;
                    }
                    *slot = super::parse_number(origin, n, cell)?;
                }
                trajectory.push(p);
            }
        }
        if let Some((declared, column)) = num_frames
            && declared != time.len() as f64
        {
            return Err(StorageError::at(
                origin,
                n3,
                column,
                StorageErrorKind::CountMismatch {
                    key: "NumFrames".into(),
                    declared: declared.max(0.0) as usize,
                    found: time.len(),
                },
            ));
        }
        Ok(Self {
            path_file_type,
            data_rate,
            camera_rate,
            units,
            orig_data_rate,
            orig_data_start_frame,
            orig_num_frames,
            marker_names,
            frame_numbers,
            time,
            markers,
        })
    }

    /// The number of frames (rows).
    pub fn n_frames(&self) -> usize {
        self.time.len()
    }

    /// The trajectory of marker `name` (x, y, z per frame; NaN where not seen), if there is one.
    pub fn marker(&self, name: &str) -> Option<&[[f64; 3]]> {
        let m = self.marker_names.iter().position(|n| n == name)?;
        self.markers.get(m).map(Vec::as_slice)
    }

    /// Metres per unit of [`Trc::units`] (`mm`, `cm`, `m`, case-insensitive), or `None` for
    /// another unit.
    pub fn metres_per_unit(&self) -> Option<f64> {
        match self.units.trim().to_ascii_lowercase().as_str() {
            "mm" => Some(1e-3),
            "cm" => Some(1e-2),
            "m" => Some(1.0),
            _ => None,
        }
    }

    /// A copy with the coordinates in metres and [`Trc::units`] `m`, or `None` if the unit is
    /// not one [`Trc::metres_per_unit`] knows.
    pub fn to_metres(&self) -> Option<Self> {
        let k = self.metres_per_unit()?;
        let mut out = self.clone();
        for p in out.markers.iter_mut().flatten() {
            for c in p.iter_mut() {
                *c *= k;
            }
        }
        out.units = "m".into();
        Some(out)
    }
}

/// Tab-separated cells when the line has tabs (empty cells kept), otherwise whitespace-separated.
fn split(line: &str) -> Vec<Cell<'_>> {
    if line.contains('\t') {
        tab_cells(line)
    } else {
        whitespace_cells(line)
    }
}
