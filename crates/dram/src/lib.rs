//! slamhdl-dram (crate doc written below).

pub mod check;
pub mod counters;
pub mod ffi;
pub mod image;
pub mod library;
pub mod model;
pub mod options;
mod rng;
pub mod signals;
pub mod vpi;

pub use check::{Rule, Violation};
pub use counters::{Counters, PortCounters};
pub use image::{Difference, MemImage};
pub use library::{include_dir, library, vpi_module_dir, VPI_MODULE};
pub use model::{Dram, RunResult};
pub use options::DramOptions;
pub use signals::{Channel, MasterOut, SlaveOut};

/// Errors outside the simulated protocol (those are `Violation`s).
#[derive(Debug, thiserror::Error)]
pub enum DramError {
    #[error("DRAM options: {0}")]
    Options(String),
    #[error("memory image: {0}")]
    Image(String),
    #[error("{path}: {message}")]
    Io { path: String, message: String },
    #[error("building the slamhdl-dram library: {0}")]
    Build(String),
}

/// Opens a model from an options JSON file (`None`: the defaults) and an
/// image file: what the C ABI and the VPI tasks do.
pub fn open_files(
    options: Option<&std::path::Path>,
    image: &std::path::Path,
) -> Result<Dram, DramError> {
    let opts = match options {
        Some(p) => DramOptions::from_json_file(p)?,
        None => DramOptions::default(),
    };
    Dram::new(opts, MemImage::load(image)?)
}

/// Writes the result JSON (`Dram::result`, pretty-printed) to `result`, the
/// final image to `final_image` and compares it with the `expected` image
/// file, each if given; returns the result.
pub fn close_files(
    dram: &Dram,
    result: Option<&std::path::Path>,
    final_image: Option<&std::path::Path>,
    expected: Option<&std::path::Path>,
) -> Result<RunResult, DramError> {
    let exp = expected.map(MemImage::load).transpose()?;
    let r = dram.result(exp.as_ref());
    if let Some(p) = final_image {
        dram.image().save(p)?;
    }
    if let Some(p) = result {
        let text = serde_json::to_string_pretty(&r).expect("result serializes") + "\n";
        std::fs::write(p, text).map_err(|e| DramError::Io {
            path: p.display().to_string(),
            message: e.to_string(),
        })?;
    }
    Ok(r)
}
