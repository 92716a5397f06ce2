//! Diagnostics: every problem found in a config, each pointing at its source.

use std::fmt;
use std::path::{Path, PathBuf};

/// A position in a config file. `line` and `column` are 1-based; `column`
/// counts Unicode characters (a tab is one column), like most compilers.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub struct Location {
    /// 1-based line number.
    pub line: usize,
    /// 1-based column, in characters.
    pub column: usize,
    /// 0-based byte offset into the file.
    pub offset: usize,
}

/// What kind of problem a [`Diagnostic`] reports (for programs and tests; the
/// message says the same thing in words).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum DiagnosticKind {
    /// The file or directory could not be read.
    Io,
    /// The file is not valid UTF-8.
    Utf8,
    /// The file is not valid TOML.
    Syntax,
    /// Valid TOML, but neither a hardware config (`[design]`) nor a scene (`[scene]`).
    NotHardware,
    /// A scene description was given where a hardware config is needed.
    NotHardwareScene,
    /// A required table is absent.
    MissingTable,
    /// A required field is absent.
    MissingField,
    /// A table that the schema does not know.
    UnknownTable,
    /// A field that the schema does not know.
    UnknownField,
    /// A value of the wrong TOML type.
    WrongType,
    /// A number outside its allowed range.
    OutOfRange,
    /// A value of the right type that is not allowed for another reason
    /// (a malformed name, a keyword, an unknown core).
    InvalidValue,
    /// Values that are each allowed but not together (too many tiles for
    /// the image, a design without any output).
    Conflict,
}

/// One problem in one file: `PATH:LINE:COL: message`, or `PATH: message`
/// when there is no position (unreadable file, not UTF-8, a missing table).
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Diagnostic {
    /// The file, as given by the caller.
    pub path: PathBuf,
    /// Where in the file, if the problem has a position.
    pub location: Option<Location>,
    /// What kind of problem it is.
    pub kind: DiagnosticKind,
    /// The dotted field path (`fast.threshold`) or table name (`image`) concerned, if any.
    pub field: Option<String>,
    /// The message, without the `PATH:LINE:COL: ` prefix.
    pub message: String,
}

impl fmt::Display for Diagnostic {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self.location {
            Some(loc) => write!(
                f,
                "{}:{}:{}: {}",
                self.path.display(),
                loc.line,
                loc.column,
                self.message
            ),
            None => write!(f, "{}: {}", self.path.display(), self.message),
        }
    }
}

/// All the problems found in a config file (never empty). Displays one
/// diagnostic per line, in file order, without a trailing newline.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("{}", render(.diagnostics, ""))]
pub struct ConfigError {
    diagnostics: Vec<Diagnostic>,
}

fn render(diags: &[Diagnostic], prefix: &str) -> String {
    let mut out = String::new();
    for (i, d) in diags.iter().enumerate() {
        if i > 0 {
            out.push('\n');
        }
        out.push_str(prefix);
        out.push_str(&d.to_string());
    }
    out
}

impl ConfigError {
    /// An error made of these diagnostics, sorted into file order (those
    /// without a position last). An empty list is a bug in the caller; it
    /// becomes a single "unknown error" diagnostic rather than a panic.
    pub(crate) fn new(mut diagnostics: Vec<Diagnostic>) -> Self {
        if diagnostics.is_empty() {
            diagnostics.push(Diagnostic {
                path: PathBuf::new(),
                location: None,
                kind: DiagnosticKind::InvalidValue,
                field: None,
                message: "unknown error".to_string(),
            });
        }
        // Stable: diagnostics at the same place keep the order they were found in.
        diagnostics.sort_by_key(|d| match d.location {
            Some(l) => (0, l.offset),
            None => (1, 0),
        });
        ConfigError { diagnostics }
    }

    /// A single diagnostic without a position.
    pub(crate) fn single(
        path: &Path,
        kind: DiagnosticKind,
        field: Option<String>,
        message: impl Into<String>,
    ) -> Self {
        ConfigError::new(vec![Diagnostic {
            path: path.to_path_buf(),
            location: None,
            kind,
            field,
            message: message.into(),
        }])
    }

    /// The diagnostics, in file order.
    pub fn diagnostics(&self) -> &[Diagnostic] {
        &self.diagnostics
    }

    /// Consumes the error, giving its diagnostics.
    pub fn into_diagnostics(self) -> Vec<Diagnostic> {
        self.diagnostics
    }

    /// Every diagnostic on its own line, each preceded by `prefix`, e.g.
    /// `err.render_prefixed("error: ")` gives
    /// `error: configs/fast_vga.toml:7:14: field ...` lines for a CLI.
    pub fn render_prefixed(&self, prefix: &str) -> String {
        render(&self.diagnostics, prefix)
    }

    /// Merges the diagnostics of several errors (e.g. one per config file).
    pub fn merge(errors: impl IntoIterator<Item = ConfigError>) -> Option<ConfigError> {
        let diagnostics: Vec<Diagnostic> = errors.into_iter().flat_map(|e| e.diagnostics).collect();
        if diagnostics.is_empty() {
            None
        } else {
            // Keep per-file order; do not re-sort across files.
            Some(ConfigError { diagnostics })
        }
    }
}
