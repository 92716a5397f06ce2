//! Error type of the crate.

use std::path::PathBuf;

/// Everything that can go wrong while preparing, building or running a
/// co-simulation.  A *failing simulation* (mismatch, timeout) is not an
/// error: it is a [`crate::verilator::StreamOutcome`] /
/// [`crate::verilator::CycleOutcome`].
#[derive(Debug, thiserror::Error)]
pub enum CosimError {
    /// The testbench spec is inconsistent (bad identifier, width, ...).
    #[error("invalid testbench spec: {0}")]
    Spec(String),

    /// A vector file (or vector data handed to a writer) is malformed.
    #[error("vector file {}: line {line}: {msg}", .path.display())]
    Vector {
        path: PathBuf,
        /// 1-based line number; 0 when the problem is not tied to a line.
        line: usize,
        msg: String,
    },

    /// File system trouble.
    #[error("I/O error on {}: {source}", .path.display())]
    Io {
        path: PathBuf,
        #[source]
        source: std::io::Error,
    },

    /// `verilator` (or `make`) could not be started.
    #[error("{tool} is not available ({detail}); run scripts/setup to install Verilator 5, g++ and make")]
    ToolMissing { tool: String, detail: String },

    /// Verilating or compiling the harness failed.
    #[error("build of the simulation of `{top}` failed (full log: {}):\n{tail}", .log.display())]
    Build {
        top: String,
        /// The complete build log (kept in `<cache_root>/.failed-<key>/`).
        log: PathBuf,
        /// The last lines of the log.
        tail: String,
    },

    /// The harness executable ended abnormally (bad arguments, unreadable
    /// vectors, crash) instead of reporting PASS or a failure.
    #[error("harness {} ended abnormally ({status}):\n{output}", .exe.display())]
    Run {
        exe: PathBuf,
        status: String,
        /// Tail of stderr and stdout.
        output: String,
    },

    /// The harness printed something this crate cannot interpret.
    #[error("cannot interpret harness output: {0}")]
    Parse(String),
}

impl CosimError {
    pub(crate) fn io(path: impl Into<PathBuf>, source: std::io::Error) -> Self {
        CosimError::Io {
            path: path.into(),
            source,
        }
    }
}
