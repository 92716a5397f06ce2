//! [`InputError`]: every problem found while reading an input file.

use std::path::{Path, PathBuf};

/// What kind of problem an [`InputError`] reports (for programs and tests;
/// the message says the same in words).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum InputErrorKind {
    /// The file could not be read (or written).
    Io,
    /// The file is not valid UTF-8.
    Utf8,
    /// A line has the wrong number of fields.
    FieldCount,
    /// A field is not a number of the expected kind.
    Malformed,
    /// A number is NaN or infinite.
    NonFinite,
    /// A polarity other than 0, 1, -1 or +1.
    Polarity,
    /// Timestamps go backwards (events), or do not increase (trajectory).
    Unsorted,
    /// An event outside the sensor.
    OutsideSensor,
    /// A value of the right form that is not allowed (a non-positive focal
    /// length, a quaternion far from unit norm, a zero sensor size).
    InvalidValue,
    /// The file holds no data lines (or too few: a trajectory needs two samples).
    Empty,
}

/// A problem in one input file. Displays as `PATH:LINE: message` (LINE is
/// 1-based) or `PATH: message` when it concerns no single line.
#[derive(Debug, thiserror::Error)]
pub enum InputError {
    /// The file could not be read or written.
    #[error("{}: {message}", path.display())]
    Io {
        /// The file.
        path: PathBuf,
        /// What failed, with the system's reason.
        message: String,
        /// The underlying error.
        #[source]
        source: std::io::Error,
    },
    /// A problem on one line.
    #[error("{}:{line}: {message}", path.display())]
    Line {
        /// The file, as given by the caller.
        path: PathBuf,
        /// 1-based line number.
        line: usize,
        /// What kind of problem.
        kind: InputErrorKind,
        /// The message, without the `PATH:LINE: ` prefix.
        message: String,
    },
    /// A problem of the whole file (empty, too few samples, not UTF-8).
    #[error("{}: {message}", path.display())]
    File {
        /// The file, as given by the caller.
        path: PathBuf,
        /// What kind of problem.
        kind: InputErrorKind,
        /// The message, without the `PATH: ` prefix.
        message: String,
    },
}

impl InputError {
    pub(crate) fn line(path: &Path, line: usize, kind: InputErrorKind, message: impl Into<String>) -> Self {
        InputError::Line {
            path: path.to_path_buf(),
            line,
            kind,
            message: message.into(),
        }
    }

    pub(crate) fn file(path: &Path, kind: InputErrorKind, message: impl Into<String>) -> Self {
        InputError::File {
            path: path.to_path_buf(),
            kind,
            message: message.into(),
        }
    }

    pub(crate) fn io(path: &Path, what: &str, source: std::io::Error) -> Self {
        InputError::Io {
            path: path.to_path_buf(),
            message: format!("{what}: {source}"),
            source,
        }
    }

    /// The kind of problem.
    pub fn kind(&self) -> InputErrorKind {
        match self {
            InputError::Io { .. } => InputErrorKind::Io,
            InputError::Line { kind, .. } | InputError::File { kind, .. } => *kind,
        }
    }

    /// The file concerned.
    pub fn path(&self) -> &Path {
        match self {
            InputError::Io { path, .. } | InputError::Line { path, .. } | InputError::File { path, .. } => path,
        }
    }

    /// The 1-based line, if the problem is on one line.
    pub fn line_number(&self) -> Option<usize> {
        match self {
            InputError::Line { line, .. } => Some(*line),
            _ => None,
        }
    }
}
