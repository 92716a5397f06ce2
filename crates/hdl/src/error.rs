//! Elaboration diagnostics: every error names the place in the Rust source
//! where the offending value, signal or assignment was described.

use crate::loc::SrcLoc;
use std::fmt;

/// One elaboration error.
#[derive(Clone, PartialEq, Eq, Debug)]
pub struct Diagnostic {
    /// Module being elaborated.
    pub module: String,
    /// Primary location (where the error was made).
    pub loc: SrcLoc,
    /// What is wrong.
    pub message: String,
    /// Related locations with a note each (e.g. where a value was built).
    pub notes: Vec<(SrcLoc, String)>,
    /// A warning (the design is still built) rather than an error.
    pub warning: bool,
}

impl Diagnostic {
    /// A diagnostic without notes.
    pub fn new(module: &str, loc: SrcLoc, message: impl Into<String>) -> Diagnostic {
        Diagnostic { module: module.to_string(), loc, message: message.into(), notes: vec![], warning: false }
    }
    /// The same as a warning.
    pub fn as_warning(mut self) -> Diagnostic {
        self.warning = true;
        self
    }
    /// Add a note.
    pub fn note(mut self, loc: SrcLoc, text: impl Into<String>) -> Diagnostic {
        self.notes.push((loc, text.into()));
        self
    }
}

impl fmt::Display for Diagnostic {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let kind = if self.warning { "warning" } else { "error" };
        write!(f, "{}: {kind} in module `{}`: {}", self.loc, self.module, self.message)?;
        for (loc, text) in &self.notes {
            write!(f, "\n  {loc}: note: {text}")?;
        }
        Ok(())
    }
}

/// All errors of one elaboration.
#[derive(Clone, PartialEq, Eq, Debug, thiserror::Error)]
pub struct ElabError {
    /// The diagnostics, in the order they were found.
    pub diagnostics: Vec<Diagnostic>,
}

impl fmt::Display for ElabError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        for (i, d) in self.diagnostics.iter().enumerate() {
            if i > 0 {
                writeln!(f)?;
            }
            write!(f, "{d}")?;
        }
        Ok(())
    }
}

impl From<Diagnostic> for ElabError {
    fn from(d: Diagnostic) -> ElabError {
        ElabError { diagnostics: vec![d] }
    }
}

impl From<Vec<Diagnostic>> for ElabError {
    fn from(diagnostics: Vec<Diagnostic>) -> ElabError {
        ElabError { diagnostics }
    }
}
