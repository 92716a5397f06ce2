//! # slamhdl-cores: the accelerator blocks
//!
//! Each block is a Rust function that describes hardware with the slamhdl DSL
//! for generation-time parameters and returns a checked [`Design`]. The
//! behaviour each block implements is specified in `docs/` and modelled
//! independently in `slamhdl-golden`.
//!
//! [`Design`]: slamhdl_hdl::ir::Design

pub mod control;
pub mod control_axi;
pub mod corner;
pub mod eventor;
pub mod fast;
pub mod frontend;
pub mod kzkt;
pub mod tessellation;
pub mod wrap;
