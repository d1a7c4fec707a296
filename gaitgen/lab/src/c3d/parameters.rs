//! The parameter section: groups and parameters.

use super::binary::Bytes;
use super::error::{C3dError, Place};

/// The values of a parameter, by its C3D type.
#[derive(Debug, Clone, PartialEq)]
pub enum ParameterData {
    /// Type −1: characters (bytes as stored).
    Char(Vec<u8>),
    /// Type 1: bytes.
    Byte(Vec<u8>),
    /// Type 2: 16-bit integers.
    Int16(Vec<i16>),
    /// Type 4: floats.
    Float(Vec<f32>),
}

/// One parameter of the parameter section.
#[derive(Debug, Clone, PartialEq)]
pub struct Parameter {
    /// The group's name (upper case as in the file), or `#id` for a group id without group.
    pub group: String,
    /// The parameter's name.
    pub name: String,
    /// The "locked" flag (negative name length in the file).
    pub locked: bool,
    /// Dimensions, first varying fastest (Fortran order); empty for a scalar.
    pub dimensions: Vec<usize>,
    /// The values.
    pub data: ParameterData,
    /// The description.
    pub description: String,
    /// Byte offset of the parameter's record in the file.
    pub byte: usize,
}

impl Parameter {
    /// The numeric values as f64 (int16 signed, bytes unsigned); empty for characters.
    pub fn floats(&self) -> Vec<f64> {
        match &self.data {
            ParameterData::Char(_) => Vec::new(),
            ParameterData::Byte(v) => v.iter().map(|&x| f64::from(x)).collect(),
            ParameterData::Int16(v) => v.iter().map(|&x| f64::from(x)).collect(),
            ParameterData::Float(v) => v.iter().map(|&x| f64::from(x)).collect(),
        }
    }

    /// The first numeric value, if any.
    pub fn first_float(&self) -> Option<f64> {
        self.floats().first().copied()
    }

    /// The numeric values as counts: int16 read as unsigned 16-bit (C3D stores counts above
    /// 32767 so), bytes unsigned, floats when they are non-negative whole numbers (others are
    /// left out); empty for characters.
    pub fn counts(&self) -> Vec<u32> {
        match &self.data {
            ParameterData::Char(_) => Vec::new(),
            ParameterData::Byte(v) => v.iter().map(|&x| u32::from(x)).collect(),
            ParameterData::Int16(v) => v.iter().map(|&x| u32::from(x as u16)).collect(),
            ParameterData::Float(v) => v
                .iter()
                .filter(|x| x.is_finite() && **x >= 0.0 && x.fract() == 0.0 && **x < 4.0e9)
                .map(|&x| x as u32)
                .collect(),
        }
    }

    /// The first count ([`Parameter::counts`]), if any.
    pub fn first_count(&self) -> Option<u32> {
        self.counts().first().copied()
    }

    /// Character values as strings: one per column of the first dimension (a `[len, n]`
    /// parameter gives `n` strings, a `[len]` or scalar one gives one), trailing spaces and NULs
    /// removed. Empty for non-character parameters.
    pub fn strings(&self) -> Vec<String> {
        let ParameterData::Char(bytes) = &self.data else {
            return Vec::new();
        };
        let width = match self.dimensions.first() {
            Some(&w) if w > 0 && self.dimensions.len() > 1 => w,
            _ => bytes.len().max(1),
        };
        bytes
            .chunks(width)
            .map(|c| {
                String::from_utf8_lossy(c)
                    .trim_end_matches([' ', '\0'])
                    .to_string()
            })
            .collect()
    }

    /// The first string ([`Parameter::strings`]), if any.
    pub fn first_string(&self) -> Option<String> {
        self.strings().into_iter().next()
    }
}

/// A group of the parameter section.
#[derive(Debug, Clone, PartialEq)]
pub struct Group {
    /// The group id (positive).
    pub id: u8,
    /// The group's name.
    pub name: String,
    /// The "locked" flag.
    pub locked: bool,
    /// The description.
    pub description: String,
}

/// Parses the parameter section starting at byte `start` (its 4-byte header included).
pub(crate) fn parse(
    origin: &str,
    bytes: Bytes<'_>,
    start: usize,
) -> Result<(Vec<Group>, Vec<Parameter>), C3dError> {
    let err = |at: usize, message: String| C3dError::new(origin, Place::Byte(at), message);
    // The records chain through their own offsets (writers often get the section's block count
    // wrong), so the only bound is the file's length; `pos` strictly increases.
    let end = bytes.len();
    let mut groups: Vec<Group> = Vec::new();
    let mut raw: Vec<(i8, Parameter)> = Vec::new();
    let mut pos = start.saturating_add(4);
    while pos.saturating_add(2) <= end {
        let (Some(len_byte), Some(id_byte)) = (bytes.u8(pos), bytes.u8(pos + 1)) else {
            break;
        };
        let name_len = (len_byte as i8).unsigned_abs() as usize;
        let id = id_byte as i8;
        if name_len == 0 || id == 0 {
            break;
        }
        let locked = (len_byte as i8) < 0;
        let name_at = pos + 2;
        let name_bytes = bytes
            .slice(name_at, name_len)
            .ok_or_else(|| err(name_at, "parameter section ends inside a name".into()))?;
        let name = String::from_utf8_lossy(name_bytes)
            .trim()
            .to_ascii_uppercase();
        let offset_at = name_at + name_len;
        let next_offset = bytes
            .u16(offset_at)
            .ok_or_else(|| err(offset_at, "parameter section ends inside a record".into()))?;
        let content = offset_at + 2;
        if id < 0 {
            let description = read_description(bytes, content);
            groups.push(Group {
                id: id.unsigned_abs(),
                name,
                locked,
                description,
            });
        } else {
            let here = |m: String| {
                C3dError::new(
                    origin,
                    Place::Parameter {
                        name: format!("#{id}:{name}"),
                        byte: Some(pos),
                    },
                    m,
                )
            };
            let kind = bytes
                .u8(content)
                .ok_or_else(|| here("record ends before its type".into()))?
                as i8;
            let n_dims = usize::from(
                bytes
                    .u8(content + 1)
                    .ok_or_else(|| here("record ends before its dimensions".into()))?,
            );
            let dims_bytes = bytes
                .slice(content + 2, n_dims)
                .ok_or_else(|| here("record ends inside its dimensions".into()))?;
            let dimensions: Vec<usize> = dims_bytes.iter().map(|&d| usize::from(d)).collect();
            let count = dimensions
                .iter()
                .try_fold(1usize, |acc, &d| acc.checked_mul(d))
                .ok_or_else(|| here("dimensions overflow".into()))?;
            let size = match kind {
                -1 | 1 => 1usize,
                2 => 2,
                4 => 4,
                other => return Err(here(format!("unknown parameter type {other}"))),
            };
            let n_bytes = count
                .checked_mul(size)
                .ok_or_else(|| here("size overflows".into()))?;
            let data_at = content + 2 + n_dims;
            let raw_data = bytes.slice(data_at, n_bytes).ok_or_else(|| {
                here(format!(
                    "{n_bytes} bytes of values run past the end of the file"
                ))
            })?;
            let data = match kind {
                -1 => ParameterData::Char(raw_data.to_vec()),
                1 => ParameterData::Byte(raw_data.to_vec()),
                2 => ParameterData::Int16(
                    (0..count)
                        .filter_map(|i| bytes.i16(data_at + 2 * i))
                        .collect(),
                ),
                _ => ParameterData::Float(
                    (0..count)
                        .filter_map(|i| bytes.f32(data_at + 4 * i))
                        .collect(),
                ),
            };
            let description = read_description(bytes, data_at + n_bytes);
            raw.push((
                id,
                Parameter {
                    group: String::new(),
                    name,
                    locked,
                    dimensions,
                    data,
                    description,
                    byte: pos,
                },
            ));
        }
        if next_offset == 0 || next_offset as i16 <= 0 {
            break;
        }
        pos = offset_at + usize::from(next_offset);
    }
    let parameters = raw
        .into_iter()
        .map(|(id, mut p)| {
            p.group = groups
                .iter()
                .find(|g| i16::from(g.id) == i16::from(id))
                .map_or_else(|| format!("#{id}"), |g| g.name.clone());
            p
        })
        .collect();
    Ok((groups, parameters))
}

fn read_description(bytes: Bytes<'_>, at: usize) -> String {
    let n = usize::from(bytes.u8(at).unwrap_or(0));
    bytes
        .slice(at + 1, n)
        .map(|s| String::from_utf8_lossy(s).trim_end().to_string())
        .unwrap_or_default()
}
