//! The error of the text readers and the writer: what went wrong, in which file, where.

use std::fmt;

/// What is wrong with a text file (or with a table about to be written).
#[derive(Debug, Clone, PartialEq)]
#[non_exhaustive]
pub enum StorageErrorKind {
    /// The header has no `endheader` line.
    MissingEndheader,
    /// The file ends before the named part (header row, marker-name row, ...).
    MissingLine(&'static str),
    /// A header value that should be a count or a number is not one.
    BadHeaderValue {
        /// The header key, e.g. `nRows`.
        key: String,
        /// The text found.
        value: String,
    },
    /// A row has another number of cells than the header row.
    CellCount {
        /// Cells expected.
        expected: usize,
        /// Cells found.
        found: usize,
    },
    /// A cell is not a number.
    NotANumber(String),
    /// A cell is a number but not a finite one (NaN, inf, or out of the f64 range).
    NonFinite(String),
    /// A header count (`nRows`, `nColumns`, `NumFrames`, `NumMarkers`) disagrees with the content.
    CountMismatch {
        /// The header key.
        key: String,
        /// The count the header declares.
        declared: usize,
        /// The count found in the content.
        found: usize,
    },
    /// Two columns (or markers) have the same name.
    DuplicateColumn(String),
    /// A column name is empty or holds a tab or a line break (cannot be written).
    BadColumnName(String),
    /// Time does not strictly increase from one row to the next.
    TimeNotIncreasing {
        /// The time of the previous row.
        previous: f64,
        /// The time of this row.
        value: f64,
    },
    /// The header row has no column at all, or the table has no time column.
    NoColumns,
    /// The table handed to the writer is not rectangular.
    Shape(String),
    /// A value to write is NaN or infinite: `row` (0-based data row) and `column` (its name).
    NonFiniteValue {
        /// The 0-based row.
        row: usize,
        /// The column's name.
        column: String,
        /// The value.
        value: f64,
    },
    /// An input/output error (reading or writing the file).
    Io(String),
}

/// An error of the `.mot`/`.sto`/`.trc` readers or of the writer: the file (`origin`), the place
/// (`line` and `column`, both 1-based; `column` counts characters and points at the start of the
/// offending cell) when there is one, and what is wrong.
#[derive(Debug, Clone, PartialEq)]
pub struct StorageError {
    /// The file name (or whatever the caller passed as the origin of the text).
    pub origin: String,
    /// 1-based line and character column of the problem, when it has a place in the text.
    pub place: Option<(usize, usize)>,
    /// What is wrong.
    pub kind: StorageErrorKind,
}

impl StorageError {
    /// An error at `line:column` (1-based) of `origin`.
    pub fn at(origin: &str, line: usize, column: usize, kind: StorageErrorKind) -> Self {
        Self {
            origin: origin.to_string(),
            place: Some((line, column)),
            kind,
        }
    }

    /// An error of `origin` without a place in the text.
    pub fn whole(origin: &str, kind: StorageErrorKind) -> Self {
        Self {
            origin: origin.to_string(),
            place: None,
            kind,
        }
    }

    /// The 1-based line of the problem, if it has one.
    pub fn line(&self) -> Option<usize> {
        self.place.map(|p| p.0)
    }

    /// The 1-based character column of the problem, if it has one.
    pub fn column(&self) -> Option<usize> {
        self.place.map(|p| p.1)
    }
}

impl fmt::Display for StorageErrorKind {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        use StorageErrorKind as K;
        match self {
            K::MissingEndheader => write!(f, "no `endheader` line"),
            K::MissingLine(what) => write!(f, "the file ends before the {what}"),
            K::BadHeaderValue { key, value } => {
                write!(
                    f,
                    "header `{key}` has the value {value:?}, not a valid number"
                )
            }
            K::CellCount { expected, found } => {
                write!(f, "{found} cells on the row, the header row has {expected}")
            }
            K::NotANumber(cell) => write!(f, "{cell:?} is not a number"),
            K::NonFinite(cell) => write!(f, "{cell:?} is not a finite number"),
            K::CountMismatch {
                key,
                declared,
                found,
            } => {
                write!(f, "header `{key}` says {declared}, the content has {found}")
            }
            K::DuplicateColumn(name) => write!(f, "column {name:?} appears twice"),
            K::BadColumnName(name) => {
                write!(
                    f,
                    "column name {name:?} is empty or holds a tab or a line break"
                )
            }
            K::TimeNotIncreasing { previous, value } => {
                write!(f, "time {value} does not increase after {previous}")
            }
            K::NoColumns => write!(f, "no columns (the first one must be time)"),
            K::Shape(what) => write!(f, "table not rectangular: {what}"),
            K::NonFiniteValue { row, column, value } => {
                write!(
                    f,
                    "value {value} at data row {row}, column {column:?} is not finite"
                )
            }
            K::Io(message) => write!(f, "{message}"),
        }
    }
}

impl fmt::Display for StorageError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self.place {
            Some((line, column)) => write!(f, "{}:{line}:{column}: {}", self.origin, self.kind),
            None => write!(f, "{}: {}", self.origin, self.kind),
        }
    }
}

impl std::error::Error for StorageError {}
