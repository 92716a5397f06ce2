//! Source locations of DSL descriptions, for diagnostics (a leaf module:
//! the IR and the diagnostics both use it).

use std::fmt;
use std::panic::Location;

/// Where in the Rust source something was described.
#[derive(Clone, Copy, PartialEq, Eq, Hash, Debug)]
pub struct SrcLoc {
    /// Source file, as rustc reports it.
    pub file: &'static str,
    /// Line, 1-based.
    pub line: u32,
    /// Column, 1-based.
    pub col: u32,
}

impl SrcLoc {
    /// The location of a `#[track_caller]` caller.
    pub fn from_location(l: &'static Location<'static>) -> SrcLoc {
        SrcLoc { file: l.file(), line: l.line(), col: l.column() }
    }
    /// The caller's location.
    #[track_caller]
    pub fn caller() -> SrcLoc {
        SrcLoc::from_location(Location::caller())
    }
}

impl fmt::Display for SrcLoc {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}:{}:{}", self.file, self.line, self.col)
    }
}

