//! The error of the C3D reader: the file, the place, and what is wrong.

use std::fmt;

/// Where in a C3D file a problem is.
#[derive(Debug, Clone, PartialEq)]
#[non_exhaustive]
pub enum Place {
    /// The file as a whole (e.g. it cannot be read).
    File,
    /// A byte offset from the start of the file.
    Byte(usize),
    /// A parameter, `GROUP:NAME`, with the byte offset of its record when known.
    Parameter {
        /// `GROUP:NAME`.
        name: String,
        /// Byte offset of the parameter's record, if known.
        byte: Option<usize>,
    },
    /// A frame of the data section (0-based) and the byte offset where it starts.
    Frame {
        /// 0-based frame in the file's data section.
        frame: usize,
        /// Byte offset of the frame.
        byte: usize,
    },
    /// A force platform (0-based) and the analog channel (1-based) concerned, if any.
    Plate {
        /// 0-based force platform.
        plate: usize,
        /// 1-based analog channel, if the problem is one channel.
        channel: Option<usize>,
    },
}

/// An error reading a C3D file or processing its force platforms.
#[derive(Debug, Clone, PartialEq)]
pub struct C3dError {
    /// The file name (or whatever the caller passed as the origin of the bytes).
    pub origin: String,
    /// Where the problem is.
    pub place: Place,
    /// What is wrong.
    pub message: String,
}

impl C3dError {
    pub(crate) fn new(origin: &str, place: Place, message: impl Into<String>) -> Self {
        Self {
            origin: origin.to_string(),
            place,
            message: message.into(),
        }
    }
}

impl fmt::Display for Place {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Place::File => write!(f, "file"),
            Place::Byte(b) => write!(f, "byte {b}"),
            Place::Parameter {
                name,
                byte: Some(b),
            } => write!(f, "parameter {name} (byte {b})"),
            Place::Parameter { name, byte: None } => write!(f, "parameter {name}"),
            Place::Frame { frame, byte } => write!(f, "frame {frame} (byte {byte})"),
            Place::Plate {
                plate,
                channel: Some(c),
            } => write!(f, "force platform {plate}, analog channel {c}"),
            Place::Plate {
                plate,
                channel: None,
            } => write!(f, "force platform {plate}"),
        }
    }
}

impl fmt::Display for C3dError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}: {}: {}", self.origin, self.place, self.message)
    }
}

impl std::error::Error for C3dError {}
