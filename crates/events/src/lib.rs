//! Event-camera input for slamhdl.
//!
//! * [`text`]: the Event Camera Dataset's text formats (`events.txt`,
//!   `groundtruth.txt`, `calib.txt`), readers with `PATH:LINE: message`
//!   errors, and writers that round-trip exactly.
//! * [`pose`]: pose samples and the [`Trajectory`], interpolated on SE(3).
//! * [`calib`]: intrinsics, radial-tangential distortion and the per-pixel
//!   rectification table.
//! * [`packets`]: packets of 1024 events with the pose at their event 512.
//! * [`scene`]: scene descriptions (TOML) and an ESIM-like event simulator
//!   that writes a dataset directory with the ground-truth depth.

pub mod calib;
pub mod error;
pub mod packets;
pub mod pose;
pub mod scene;
pub mod text;

pub use calib::{Calib, RectLut};
pub use error::{InputError, InputErrorKind};
pub use packets::{make_packets, Packet, PacketOptions, SkipStats};
pub use pose::{interpolate_se3, PoseSample, Trajectory};
pub use text::{
    parse_calib, parse_events, parse_trajectory, read_calib, read_events, read_trajectory, write_calib,
    write_events, write_trajectory,
};

/// One event: at time `t` (seconds) the log intensity at pixel (x, y)
/// changed by a contrast threshold, up (`polarity == true`, ON) or down.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Event {
    /// Time in seconds.
    pub t: f64,
    /// Pixel column (sensor, distorted coordinates).
    pub x: u16,
    /// Pixel row.
    pub y: u16,
    /// `true` for ON (brighter), `false` for OFF.
    pub polarity: bool,
}
