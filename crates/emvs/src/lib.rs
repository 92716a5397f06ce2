//! Event-based multi-view stereo (EMVS, Rebecq et al., IJCV 2018) as
//! Eventor (DAC 2022) reformulates it, in plain Rust: the golden model that
//! the generated RTL will be checked against.
//!
//! ```text
//! events ─► packets (1024, pose at event 512) ─► per packet: H_z0, phi   [geometry]
//!        ─► per event: CP through H, per plane: PP through phi, vote     [dsi, reconstruct]
//!        ─► confidence, adaptive threshold, median, border, depth, cloud [detect]
//!        ─► depth.png, depth_colored.png, confidence.png, mask.png, points.ply, stats.json [output]
//! ```
//!
//! | module | what it holds |
//! | --- | --- |
//! | [`config`] | the `[emvs]` table of `configs/eventor_davis.toml` |
//! | [`geometry`] | `Kv`, depth planes, [`geometry::packet_geometry`] (`H_z0`, `phi`) |
//! | [`dsi`] | the DSI (index `x + dim_x (y + dim_y z)`), nearest and bilinear voting, `.npy` |
//! | [`dsi_memory`] | the DSI in DRAM: bricks of 16 scores in 32-byte blocks ([`dsi_memory::DsiLayout`]), read back and written, the golden model of the vote execute unit |
//! | [`detect`] | the engine-independent detection stage and the point cloud |
//! | [`reconstruct`] | packets, reference views, the `float` engine |
//! | [`output`] | PNG/PLY/JSON writers, AbsRel |
//! | [`quantized`] | the `quantized` engine (Eventor's fixed point, `docs/eventor-quantization.md`) |
//! | [`quantized_views`] | the quantized engine's whole run: per view, its packets quantized, their DSI from a [`vote_engine::VoteEngine`], the detection |
//! | [`packets_file`] | the packets file of `--dump-packets` / `--load-packets` (the RTL benches' contract), its replay |
//! | [`vote_engine`] | [`vote_engine::VoteEngine`]: where a view's DSI is computed from its quantized packets (the quantized engine, or the RTL in `slamhdl-engines`), the hardware statistics |
//! | [`cli`] | `slamhdl emvs` arguments and `run` / `run_with` |
//!
//! The quantized engine ([`quantized`]) plugs in after
//! [`reconstruct::prepare_packets`]: it quantizes each
//! [`geometry::PacketGeometry`] and the events, votes into a `Dsi<u16>` with
//! integers only, and hands its DSI to [`reconstruct::detect_view`].

#![forbid(unsafe_code)]
#![warn(missing_docs)]

pub mod cli;
pub mod config;
pub mod detect;
pub mod dsi;
pub mod dsi_memory;
pub mod geometry;
pub mod output;
pub mod packets_file;
pub mod quantized;
pub mod quantized_views;
pub mod reconstruct;
pub mod vote_engine;

pub use config::{EmvsConfig, Reference, Spacing, Voting};
pub use dsi::{Dsi, DsiShape};
pub use geometry::{packet_geometry, PacketGeometry, VirtualCamera};
