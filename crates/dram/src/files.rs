//! Opening a model from its files and writing its result: what the C ABI
//! and the VPI tasks do.

use crate::{Dram, DramError, DramOptions, MemImage, RunResult};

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

/// Prints a failed run's reasons to stderr (the C ABI's and the VPI tasks'
/// close).
pub fn report(r: &RunResult) {
    if let Some(v) = &r.violation {
        eprintln!("slamhdl-dram: {}", v.message);
    }
    if let Some(i) = r.image.as_ref().filter(|i| !i.equal) {
        eprintln!(
            "slamhdl-dram: final image differs from the expected one: {}",
            i.message
        );
    }
}
