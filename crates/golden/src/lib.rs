//! `slamhdl-golden`: the independent golden (reference) models of slamhdl.
//!
//! Generated RTL is checked bit-exactly against these models, so they are
//! written directly from the specifications (`docs/fast.md` and the rules
//! stated in each module) in plain Rust, aiming to be obviously correct rather
//! than fast or clever. This crate deliberately depends on no other slamhdl
//! crate, in particular not on the hardware DSL: a bug there cannot leak into
//! the reference it is checked against.
//!
//! * [`pgm`]: strict binary PGM (`P5`, maxval 255) reading and writing.
//! * [`fast`]: FAST-N/16 corner detection with the score of equation 5
//!   (Piat et al. 2018, section 6.1.1), pixel by pixel.
//! * [`fast_stream`]: the detector's AXI4-Stream behaviour, beat by beat:
//!   framing, aborts, the framing error counter, run-time threshold.
//! * [`fixed`]: fixed-point rounding, overflow and format conversion.
//! * [`float32`]: binary32 multiply, add and subtract in IEEE and
//!   flush-to-zero modes, every NaN the quiet NaN (the EKF update's PEs).
//! * [`kzkt`]: the EKF covariance update `P - K Z K^T` in binary32, in the
//!   PE array's order of operations (section 6.2).
//! * [`tessellation`]: the best corner per tile (section 6.1.2,
//!   `docs/tessellation.md`), whole-frame and beat by beat.
//! * [`brief`]: 128-bit BRIEF descriptors over the 9 x 9 patch, their seeded
//!   test pairs and the Hamming distance (section 6.3, `docs/brief.md`).
//! * [`correlator`]: the correlator cores (best descriptor match in a ROI)
//!   and the reference selection of `slamhdl match`.

pub mod brief;
pub mod correlator;
pub mod fast;
pub mod fast_stream;
pub mod fixed;
pub mod float32;
pub mod kzkt;
pub mod pgm;
mod splitmix;
pub mod tessellation;

pub use fast::{Corner, FastParams, PixelResult};
pub use fast_stream::{InBeat, OutBeat, StreamResult};
pub use fixed::{Overflow, Round};
pub use pgm::{parse_pgm, read_pgm, write_pgm, GrayImage, PgmError};
pub use tessellation::{Grid, TileBeat, TileLayout, TileParams, TileResult};
